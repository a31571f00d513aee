// [gravity]: a uniform acceleration; the table's presence enables it.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"acceleration"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "gravity");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    scene.gravity.enabled = true;
    if (const toml::node* n = t.get("acceleration"))
        scene.gravity.acceleration =
            in.numbers<2>(*n, t.path("acceleration"), "an array of 2 numbers");
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.gravity.enabled) return;
    out.header("gravity");
    out.raw("acceleration", TomlWriter::tuple(scene.gravity.acceleration));
}

} // namespace

extern const SceneTable kGravityTable{
    .name = "gravity", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
