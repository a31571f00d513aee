#pragma once
// `particles accuracy`: the work-precision study (docs/numerics.md §4). Data flow:
//
//   variants (name → --set strings, data below)  ×  scenarios S1–S5 (scenes built in code, each
//   with its metrics and steps-per-contact grid)
//     ── Scenario::measure() ──▶ errors of one (variant, N_c), computed from the simulation
//     ── Scenario::time()    ──▶ wall seconds per simulated second over timed repeats
//     ── runStudy()          ──▶ Row per (scene, variant, N_c) ── report.hpp: CSV, targets
//
// Every variant is a list of scene overrides, so each point of the study is something a user can
// run with `particles run --set …`; the time step is one more override, time.dt = t_c/N_c with
// t_c the scene's analytic contact time (§2.1).

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "particles/particles.hpp"

namespace particles::app::accuracy {

enum class VariantKind {
    Compare,     ///< a way of computing a step, competing on error and cost
    Consistency, ///< an integrator that must give the same positions as `base` (docs/numerics.md §2.4)
    Standalone,  ///< not the engine: the RK4 negative control of S1 (no cost: other code)
};

struct Variant {
    std::string name;
    std::vector<std::string> sets; ///< scene overrides, as `--set`
    VariantKind kind = VariantKind::Compare;
    bool clamp = false;            ///< also cut the attractive tail (the scene names its own key)
    std::string base;              ///< Consistency: the variant whose positions it must reproduce
    std::string note;              ///< one line for --list and the README
};

/// Every variant the study knows, in CSV order.
const std::vector<Variant>& variantCatalogue();
const Variant& findVariant(const std::string& name);

/// The errors of one run, by metric name (the CSV's error_<metric> columns), plus what the plots
/// need besides.
struct Measurement {
    std::map<std::string, double> errors;
    std::int64_t steps = 0;                 ///< steps simulated in the measuring run(s)
    std::vector<std::array<double, 2>> series; ///< (time / t_c, value) for energy.png, or empty
    std::vector<double> trajectory;          ///< positions at every recorded step (consistency checks)
    std::string note;                        ///< what went wrong without an error (a contact that never ended)
};

struct TimingPlan {
    int repeats = 5;                 ///< timed repeats (after one warm-up)
    double min_repeat_seconds = 0.02; ///< a repeat loops its workload until it lasts at least this
};

struct Timing {
    std::vector<double> cost;        ///< per repeat: wall seconds per simulated second
    double particle_steps_per_s = 0.0; ///< of the median repeat
};

/// One scene of §4.3 with its metrics. Implementations in scenarios.cpp.
class Scenario {
public:
    virtual ~Scenario() = default;
    virtual std::string name() const = 0;
    virtual std::string description() const = 0;
    /// Error metrics, the first one the scene's main one (work-precision and convergence plots).
    virtual std::vector<std::string> metrics() const = 0;
    /// Steps per contact to run.
    virtual std::vector<int> grid(bool quick) const = 0;
    /// Variant names run on this scene.
    virtual std::vector<std::string> variants(bool quick) const = 0;
    virtual std::size_t particles() const = 0;
    /// The analytic contact time that defines N_c = t_c/dt (unit: s).
    virtual double contactTime() const = 0;
    /// The overrides of `variant` on this scene (its clamp key added), plus time.dt.
    virtual std::vector<std::string> sets(const Variant& variant) const;
    /// The scene as a user would run it: TOML text built in code, before overrides.
    virtual std::string sceneToml() const = 0;
    /// Runs the scene and returns its errors. Throws SimulationError when it goes unstable.
    virtual Measurement measure(const Variant& variant, int steps_per_contact, Executor& executor) = 0;
    /// Times the scene's workload; throws SimulationError when it goes unstable.
    virtual Timing time(const Variant& variant, int steps_per_contact, Executor& executor, const TimingPlan& plan) = 0;

    /// parseScene(sceneToml(), name(), sets(variant) + time.dt), built on `executor` with
    /// force_dt (the study scans past the warning thresholds on purpose).
    std::unique_ptr<Simulation> build(const Variant& variant, int steps_per_contact, Executor& executor,
                                      const std::vector<std::string>& extra_sets = {}) const;
    double dtFor(int steps_per_contact) const { return contactTime() / steps_per_contact; }
};

/// S1–S5 at the size of the quick or the full study.
std::vector<std::unique_ptr<Scenario>> makeScenarios(bool quick);

/// One (scene, variant, N_c) result.
struct Row {
    std::string scene;
    std::string variant;
    std::string sets;              ///< the overrides, space-separated (time.dt included)
    int steps_per_contact = 0;
    double dt = 0.0;
    std::size_t particles = 0;
    std::int64_t steps = 0;
    std::map<std::string, double> errors;
    double cost_median = 0.0, cost_min = 0.0, cost_max = 0.0; ///< NaN when not timed
    double particle_steps_per_s = 0.0;
    std::string status;            ///< ok, unstable, unavailable, standalone
    std::string message;           ///< why, for unstable/unavailable
    std::vector<std::array<double, 2>> series;
};

struct StudyOptions {
    bool quick = false;
    std::string backend = "serial";
    int threads = 1;
    TimingPlan timing;
    std::vector<std::string> scenes;   ///< empty = all
    std::vector<std::string> variants; ///< empty = all
    /// Called after each row (progress output).
    std::function<void(const Row&)> progress;
};

/// Runs every selected scene × variant × N_c. A variant the engine does not know (its override is
/// refused by the scene parser) gives rows with status "unavailable" and the parser's message.
std::vector<Row> runStudy(const StudyOptions& options);

/// Median, min and max of a non-empty list.
struct Spread {
    double median = 0.0, min = 0.0, max = 0.0;
};
Spread spread(std::vector<double> values);

/// Statistical observables of an ensemble (docs/numerics.md §4.3 (b)): samples[seed][observable].
struct EnsembleStatistics {
    std::vector<double> mean;
    std::vector<double> spread; ///< sample standard deviation over the seeds (n − 1)
};
EnsembleStatistics ensembleStatistics(const std::vector<std::vector<double>>& samples);

/// max over observables of |mean_variant − mean_ref| / spread_ref: ≤ 1 is "within the reference
/// ensemble's spread". An observable the reference does not spread at all counts 0 if the means
/// agree exactly and infinity if not. Also returns which observable was the worst.
struct SigmaGap {
    double sigma = 0.0;
    std::size_t worst = 0;
};
SigmaGap sigmaGap(const EnsembleStatistics& variant, const EnsembleStatistics& reference);

/// "%.17g", always with a decimal point or exponent (a TOML float).
std::string tomlNumber(double value);

} // namespace particles::app::accuracy
