#pragma once
// The measuring half of `particles scale`: one backend × thread count per Trial, each with a
// fresh simulation of the same initial state (results are bitwise identical for every backend
// and thread count, so every trial does exactly the same work), a warm-up, then R timed repeats
// of N steps with the engine's execution profile on. After the repeats, the cost of an empty
// parallel run is measured on the same executor for every task count the profile saw.
//
// Trials can be interleaved (repeat 1 of every trial, then repeat 2, …): on a shared machine a
// slow spell then falls on every thread count alike instead of on one of them.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "particles/particles.hpp"
#include "scale/scaling_model.hpp"

namespace particles::app::scale {

struct RunSettings {
    std::int64_t steps = 200;     ///< per repeat
    std::int64_t warmup = 20;     ///< untimed steps first
    int repeats = 5;
    SimulationOptions options;    ///< profile is forced on
};

/// Cores this process may run on (its CPU affinity), at least 1.
int availableCores();

/// Cost of one run(task_count, no-op) on `executor`: the median over batches of the mean per run.
double emptyRunSeconds(Executor& executor, int task_count);

/// Empty-run costs for every task count the profile's sites used.
BarrierTable measureBarriers(Executor& executor, const ExecutionProfile& profile);

/// One backend × thread count: built and warmed up by the constructor, timed by repeat().
class Trial {
public:
    /// Builds `scene` (already grown for weak scaling by `growth`) on backend × threads and runs
    /// the warm-up. Warnings of the scene (dt) are appended to `warnings`. Throws ConfigError /
    /// SimulationError.
    Trial(const Scene& scene, const std::string& backend, int threads, int growth, const RunSettings& settings,
          std::vector<std::string>* warnings = nullptr);
    /// One timed repeat of settings.steps steps.
    void repeat();
    /// After the repeats: the median repeat's breakdown and profile, and the barrier costs.
    /// Frees the simulation.
    Measurement finish();

private:
    RunSettings m_settings;
    std::unique_ptr<Executor> m_executor;
    std::unique_ptr<Simulation> m_sim;
    Measurement m_measurement;
    std::vector<PhaseTimes> m_phases;
    std::vector<ExecutionProfile> m_profiles;
};

/// Trial + settings.repeats × repeat() + finish(), in a row.
Measurement measure(const Scene& scene, const std::string& backend, int threads, int growth, const RunSettings& settings,
                    std::vector<std::string>* warnings = nullptr);

} // namespace particles::app::scale
