// [time]: the step, the run length and the floating-point precision.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"dt", "steps", "precision"};
constexpr std::string_view kPrecisionNames[] = {"float32", "float64", "mixed"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    TimeSettings& time = scene.time;
    const TableRef t = in.table(node, "time");
    time.dt_where = in.locate(nullptr, "time.dt");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    time.dt_where = in.locate(t.table, "time.dt");
    if (const toml::node* n = t.get("dt")) {
        const std::string key = t.path("dt");
        time.dt_where = in.locate(n, key);
        time.dt_auto = in.positiveOrAuto(*n, key, time.dt);
    }
    if (const toml::node* n = t.get("steps")) time.steps = in.integer(*n, t.path("steps"), 0);
    if (const toml::node* n = t.get("precision")) {
        const std::string_view name = in.choice(*n, t.path("precision"), kPrecisionNames);
        time.precision = name == "float64" ? Precision::Float64
                         : name == "mixed" ? Precision::Mixed
                                           : Precision::Float32;
    }
}

void write(TomlWriter& out, const Scene& scene) {
    out.header("time");
    if (scene.time.dt_auto) out.string("dt", "auto");
    else out.real("dt", scene.time.dt);
    out.integer("steps", scene.time.steps);
    out.string("precision", toString(scene.time.precision));
}

} // namespace

extern const SceneTable kTimeTable{.name = "time", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
