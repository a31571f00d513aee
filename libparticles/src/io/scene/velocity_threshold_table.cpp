// [velocity_threshold]: the seed's anti-jitter (a disk slower than min_speed does not move that
// step); the table's presence enables it.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"min_speed"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "velocity_threshold");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    scene.velocity_threshold.enabled = true;
    scene.velocity_threshold.min_speed =
        in.nonNegative(in.require(t, "min_speed"), t.path("min_speed"));
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.velocity_threshold.enabled) return;
    out.header("velocity_threshold");
    out.real("min_speed", scene.velocity_threshold.min_speed);
}

} // namespace

extern const SceneTable kVelocityThresholdTable{
    .name = "velocity_threshold", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
