// [drag]: linear drag on every disk; the table's presence enables it.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"coefficient"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "drag");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    scene.drag.enabled = true;
    scene.drag.coefficient = in.nonNegative(in.require(t, "coefficient"), t.path("coefficient"));
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.drag.enabled) return;
    out.header("drag");
    out.real("coefficient", scene.drag.coefficient);
}

} // namespace

extern const SceneTable kDragTable{.name = "drag", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
