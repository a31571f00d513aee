// [output]: the H5MD trajectory and its frame interval.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"trajectory", "every"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "output");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    if (const toml::node* n = t.get("trajectory"))
        scene.output.trajectory = in.string(*n, t.path("trajectory"));
    if (const toml::node* n = t.get("every"))
        scene.output.every = in.integer(*n, t.path("every"), 1);
}

void write(TomlWriter& out, const Scene& scene) {
    out.header("output");
    out.string("trajectory", scene.output.trajectory);
    out.integer("every", scene.output.every);
}

} // namespace

extern const SceneTable kOutputTable{.name = "output", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
