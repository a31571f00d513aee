// [walls]: the world's edges as spring-dashpot contacts, on some or all sides; the table's
// presence enables them.
#include "io/scene/scene_tables.hpp"

#include <algorithm>

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"stiffness", "damping", "clamp", "sides"};
// In the order of WallSettings::sides.
constexpr std::string_view kSideNames[] = {"left", "right", "bottom", "top"};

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
    if (const toml::node* n = t.get("sides")) {
        const std::string key = t.path("sides");
        const toml::array& a =
            in.array(*n, key, "an array of \"left\", \"right\", \"bottom\", \"top\"");
        if (a.empty()) in.fail(n, key, "must name at least one side; omit [walls] instead");
        w.sides = {false, false, false, false};
        for (std::size_t i = 0; i < a.size(); ++i) {
            const std::string ikey = indexed(key, i);
            const std::string_view side = in.choice(*a.get(i), ikey, kSideNames);
            const auto index = static_cast<std::size_t>(
                std::find(std::begin(kSideNames), std::end(kSideNames), side) -
                std::begin(kSideNames));
            if (w.sides[index])
                in.fail(a.get(i), ikey,
                        std::string("\"") + std::string(side) + "\" is listed twice");
            w.sides[index] = true;
        }
    }
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.walls.enabled) return;
    out.header("walls");
    out.real("stiffness", scene.walls.stiffness);
    out.real("damping", scene.walls.damping);
    out.boolean("clamp", scene.walls.clamp);
    std::vector<std::string_view> sides;
    for (std::size_t s = 0; s < 4; ++s)
        if (scene.walls.sides[s]) sides.push_back(kSideNames[s]);
    out.list("sides", sides, [](std::string_view s) { return quoteTomlString(s); });
}

} // namespace

extern const SceneTable kWallsTable{.name = "walls", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
