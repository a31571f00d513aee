// [time]: the step, the run length (a step count or a simulated duration) and the floating-point
// precision.
#include "io/scene/scene_tables.hpp"

#include <algorithm>
#include <cmath>

#include "particles/errors.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"dt", "steps", "duration", "precision"};
constexpr std::string_view kPrecisionNames[] = {"float32", "float64", "mixed"};

/// The run length is `steps` or `duration`, never both. In one file (or in two --set overrides)
/// both is an error naming where each is. A --set of one over a file that holds the other
/// replaces it: `--set time.duration=5` (or `sweep --vary time.duration=…`) on a scene written
/// with `steps` is the user saying which length they mean, as any other --set is.
void readLength(const TableReader& in, const TableRef& t, TimeSettings& time) {
    const toml::node* steps = t.get("steps");
    const toml::node* duration = t.get("duration");
    if (steps != nullptr && duration != nullptr) {
        const SourceLocation at_steps = in.locate(steps, t.path("steps"));
        const SourceLocation at_duration = in.locate(duration, t.path("duration"));
        const bool steps_set = at_steps.line == 0, duration_set = at_duration.line == 0;
        if (steps_set == duration_set) {
            // Report at the later of the two, naming the other.
            const bool duration_later = duration_set ? true : at_duration.line >= at_steps.line;
            const SourceLocation& other = duration_later ? at_steps : at_duration;
            const std::string other_where =
                other.line > 0 ? "line " + std::to_string(other.line) : other.file;
            in.fail(duration_later ? duration : steps, duration_later ? t.path("duration") : t.path("steps"),
                    "give time.steps or time.duration, not both (" + other.key + " is at " + other_where +
                        "): the run length is a step count or a simulated time");
        }
        if (steps_set) duration = nullptr; // the override wins over the file's other key
        else steps = nullptr;
    }
    // At most 2^53: beyond it a step count is not exact as a double (step · dt, a frame's time).
    if (steps != nullptr) time.steps = in.integer(*steps, t.path("steps"), 0, std::int64_t{1} << 53);
    if (duration != nullptr) time.duration = in.nonNegative(*duration, t.path("duration"));
}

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
    readLength(in, t, time);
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
    // One of the two, as the file may hold only one: the resolved scene reads back the same.
    if (scene.time.duration) out.real("duration", *scene.time.duration);
    else out.integer("steps", scene.time.steps);
    out.string("precision", toString(scene.time.precision));
}

} // namespace

extern const SceneTable kTimeTable{.name = "time", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io

namespace particles {

std::int64_t TimeSettings::stepsFor(double step) const {
    if (!duration) return steps;
    if (!(step > 0.0) || !std::isfinite(step)) throw ConfigError("time.duration: the time step must be > 0");
    const double n = std::ceil(*duration / step - 1e-9);
    if (!(n <= 4.611686018427387904e18)) // 2^62: far beyond any run, and exact in a double
        throw ConfigError("time.duration = " + detail::scene_io::num(*duration) + " s: " + detail::scene_io::num(n) +
                          " steps of dt = " + detail::scene_io::num(step) + " s is too many");
    return std::max<std::int64_t>(0, static_cast<std::int64_t>(n));
}

} // namespace particles
