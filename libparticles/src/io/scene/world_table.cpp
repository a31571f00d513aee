// [world]: the box the disks live in (required), and its open sides.
#include "io/scene/scene_tables.hpp"
#include "io/scene/sides.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"size", "open"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "world");
    if (t.table == nullptr) in.fail(nullptr, "world", "missing required table [world]");
    in.checkKeys(t, kKeys);
    const toml::node& size = in.require(t, "size");
    const std::string key = t.path("size");
    scene.world_size = in.numbers<2>(size, key, "an array of 2 numbers");
    const auto& a = *size.as_array();
    if (!(scene.world_size[0] > 0.0))
        in.fail(a.get(0), key, "width must be > 0, got " + num(scene.world_size[0]));
    if (!(scene.world_size[1] > 0.0))
        in.fail(a.get(1), key, "height must be > 0, got " + num(scene.world_size[1]));
    if (const toml::node* n = t.get("open"))
        scene.open_sides = readSides(in, *n, t.path("open"), "must name at least one side; omit world.open instead");
}

void write(TomlWriter& out, const Scene& scene) {
    out.header("world");
    out.raw("size", TomlWriter::tuple(scene.world_size));
    if (scene.hasOpenSides())
        out.list("open", sideNames(scene.open_sides), [](std::string_view s) { return quoteTomlString(s); });
}

} // namespace

extern const SceneTable kWorldTable{.name = "world", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
