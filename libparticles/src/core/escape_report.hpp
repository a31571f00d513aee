#pragma once
// The message of a run that went unstable (exit 3): which disk, where, at which step, and the
// likely cause, from the time-step analysis (docs/design.md, "Exit status").

#include <cstdint>

#include "particles/scene.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

/// Throws SimulationError for disk `id` found at (x, y) after step `step` (time `time`): a
/// non-finite position, or one outside the world.
[[noreturn]] void throwEscape(const Scene& scene, const TimeStepInfo& time_step, double dt, std::int64_t id, double x,
                              double y, std::int64_t step, double time);

} // namespace particles::detail
