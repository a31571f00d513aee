#pragma once
// The end-of-run metrics of a simulation (run_record.hpp lists their meaning): what a sweep run
// records in its metrics.json and `particles run --metrics` in its "metrics" object.

#include <cstdint>

#include "particles/simulation.hpp"
#include "sweep/run_record.hpp"

namespace particles::app::sweep {

/// Fills record.metrics from the state: energies, drift against `first`, overlaps (the peak over
/// the frames: `peak_overlap`), heights, surface profile, speeds, timings.
void finalMetrics(const Simulation& sim, const Observables& first, double peak_overlap, double wall,
                  std::int64_t steps_done, RunRecord& record);

} // namespace particles::app::sweep
