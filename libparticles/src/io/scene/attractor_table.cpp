// [attractor]: a point moving along keyframes that pulls every disk within a radius (the seed's
// mouse drag, scripted); the table's presence enables it.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"path", "radius", "strength"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "attractor");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    AttractorSettings& a = scene.attractor;
    a.enabled = true;
    const toml::node& pn = in.require(t, "path");
    const std::string key = t.path("path");
    a.path = in.tuples<3>(pn, key, "an array of [t, x, y] keyframes", "a [t, x, y] keyframe");
    if (a.path.empty()) in.fail(&pn, key, "must hold at least one [t, x, y] keyframe");
    for (std::size_t i = 1; i < a.path.size(); ++i)
        if (!(a.path[i][0] > a.path[i - 1][0]))
            in.fail(pn.as_array()->get(i), indexed(key, i),
                    "times must be strictly increasing, got " + num(a.path[i][0]) + " after " +
                        num(a.path[i - 1][0]));
    if (const toml::node* n = t.get("radius")) a.radius = in.positive(*n, t.path("radius"));
    if (const toml::node* n = t.get("strength")) a.strength = in.number(*n, t.path("strength"));
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.attractor.enabled) return;
    out.header("attractor");
    out.list("path", scene.attractor.path,
             [](const std::array<double, 3>& v) { return TomlWriter::tuple(v); });
    out.real("radius", scene.attractor.radius);
    out.real("strength", scene.attractor.strength);
}

} // namespace

extern const SceneTable kAttractorTable{
    .name = "attractor", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
