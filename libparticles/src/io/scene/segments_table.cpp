// [[segments]]: static line-segment walls, one table each (effects/segments.hpp).
#include "io/scene/friction_keys.hpp"
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"from",     "to",       "stiffness",           "damping",
                                      "clamp",    "friction", "tangential_stiffness", "tangential_damping",
                                      "rolling_friction", "rolling_stiffness", "rolling_damping"};

/// An end point: two finite numbers inside the world.
std::array<double, 2> endPoint(const TableReader& in, const TableRef& t, const char* key, const Scene& scene) {
    const toml::node& n = in.require(t, key);
    const auto p = in.numbers<2>(n, t.path(key), "an array of 2 numbers [x, y]");
    const double W = scene.world_size[0], H = scene.world_size[1];
    if (!(p[0] >= 0.0 && p[0] <= W && p[1] >= 0.0 && p[1] <= H))
        in.fail(&n, t.path(key),
                std::string("[") + num(p[0]) + ", " + num(p[1]) + "] is outside the world [0, " + num(W) + "] x [0, " +
                    num(H) + "]");
    return p;
}

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    if (node == nullptr) return;
    const toml::array& entries = *node->as_array(); // the root check: an array of tables
    for (std::size_t i = 0; i < entries.size(); ++i) {
        TableRef t;
        t.table = entries.get(i)->as_table();
        t.name = indexed("segments", i);
        in.checkKeys(t, kKeys);
        SegmentWall s;
        s.where = in.locate(t.table, t.name);
        s.from = endPoint(in, t, "from", scene);
        s.to = endPoint(in, t, "to", scene);
        if (s.from == s.to)
            in.fail(t.get("to"), t.path("to"),
                    std::string("the segment has zero length: from and to are both [") + num(s.to[0]) + ", " +
                        num(s.to[1]) + "]");
        if (const toml::node* n = t.get("stiffness")) s.stiffness = in.positive(*n, t.path("stiffness"));
        if (const toml::node* n = t.get("damping")) s.damping = in.nonNegative(*n, t.path("damping"));
        if (const toml::node* n = t.get("clamp")) s.clamp = in.boolean(*n, t.path("clamp"));
        readFriction(in, t, s.tangential);
        scene.segments.push_back(s);
    }
}

void write(TomlWriter& out, const Scene& scene) {
    for (const SegmentWall& s : scene.segments) {
        out.header("segments", true);
        out.raw("from", TomlWriter::tuple(s.from));
        out.raw("to", TomlWriter::tuple(s.to));
        out.real("stiffness", s.stiffness);
        out.real("damping", s.damping);
        out.boolean("clamp", s.clamp);
        writeFriction(out, s.tangential);
    }
}

} // namespace

// names_home = false: "it belongs in [segments]" would name the wrong header for an array of tables.
extern const SceneTable kSegmentsTable{
    .name = "segments", .keys = kKeys, .read = read, .write = write, .array_of_tables = true, .names_home = false};

} // namespace particles::detail::scene_io
