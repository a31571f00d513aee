// [walls]: the world's edges as spring-dashpot contacts, on some or all sides; the table's
// presence enables them.
#include "io/scene/friction_keys.hpp"
#include "io/scene/scene_tables.hpp"
#include "io/scene/sides.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"stiffness", "damping", "clamp", "sides",
                                      "friction",  "tangential_stiffness", "tangential_damping",
                                      "rolling_friction", "rolling_stiffness", "rolling_damping"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "walls");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    WallSettings& w = scene.walls;
    w.enabled = true;
    if (const toml::node* n = t.get("stiffness"))
        w.stiffness = in.positive(*n, t.path("stiffness"));
    if (const toml::node* n = t.get("damping")) w.damping = in.nonNegative(*n, t.path("damping"));
    if (const toml::node* n = t.get("clamp")) w.clamp = in.boolean(*n, t.path("clamp"));
    if (const toml::node* n = t.get("sides"))
        w.sides = readSides(in, *n, t.path("sides"), "must name at least one side; omit [walls] instead");
    readFriction(in, t, w.tangential);
    // A side is a wall or open (world.open), not both: world is read first (scene_tables.cpp).
    for (std::size_t s = 0; s < 4; ++s) {
        if (!(w.sides[s] && scene.open_sides[s])) continue;
        const toml::node* at = t.get("sides");
        in.fail(at ? at : t.table, t.path("sides"),
                std::string("the ") + std::string(kSideNames[s]) + " side is open (world.open) and walled; " +
                    (at ? "remove it from one of the two" : "list the walled sides in walls.sides"));
    }
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.walls.enabled) return;
    out.header("walls");
    out.real("stiffness", scene.walls.stiffness);
    out.real("damping", scene.walls.damping);
    out.boolean("clamp", scene.walls.clamp);
    out.list("sides", sideNames(scene.walls.sides), [](std::string_view s) { return quoteTomlString(s); });
    writeFriction(out, scene.walls.tangential);
}

} // namespace

extern const SceneTable kWallsTable{.name = "walls", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
