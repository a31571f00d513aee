#pragma once
// Resource limits checked before anything is allocated or written (issue 18, docs/reliability.md):
// the engine's memory against --max-memory or the memory this machine has available, the run
// length, and the trajectory's size against the file system of its folder. Each refusal is a
// ConfigError (exit 2) that names the limit and the estimate.

#include <cstdint>
#include <string>
#include <vector>

#include "particles/h5md.hpp"
#include "particles/scene.hpp"

namespace particles::app {

/// The longest run: 2^53 steps. Beyond it a step count is no longer exact as a double, and
/// step · dt, the time of every frame, would skip values.
inline constexpr std::int64_t kMaxRunSteps = std::int64_t{1} << 53;

/// Bytes of a --max-memory SIZE: a number with an optional K, M, G or T (powers of 1024,
/// optionally followed by "iB" or "B"). ConfigError naming `option` otherwise.
std::uint64_t parseByteSize(const std::string& text, const std::string& option);

/// MemAvailable of /proc/meminfo (what can be allocated without swapping), 0 when unknown.
std::uint64_t availableMemoryBytes();

/// Refuses a scene whose memory estimate (estimateMemoryBytes) exceeds --max-memory
/// (`max_memory_option`, a SIZE), or when that is empty the memory available now.
void checkMemoryLimit(const Scene& scene, const std::string& max_memory_option);

/// Refuses a run of more than kMaxRunSteps steps; `what` names where the count came from.
void checkRunLength(std::int64_t steps, const std::string& what);

/// Bytes of a trajectory of `frames` frames of `particles` disks stored as `storage` says (an
/// upper estimate: uncompressed, each per-particle chunk padded to a 4 KiB page).
double trajectoryBytes(std::int64_t frames, std::uint64_t particles, const FrameStorage& storage);

/// Refuses a trajectory of `frames` frames larger than the whole file system of its folder; one
/// larger than its free space gets a warning in `warnings`.
void checkTrajectorySpace(const std::string& trajectory, std::int64_t frames, std::uint64_t particles,
                          const FrameStorage& storage, std::vector<std::string>& warnings);

} // namespace particles::app
