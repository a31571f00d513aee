#pragma once
// Spawning: the scene's particle groups turned into initial positions, velocities, radii and
// masses, in scene order (these become ids 0…N−1).

#include <vector>

#include "particles/scene.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

struct SpawnedParticles {
    std::vector<double> x, y, vx, vy, radius, mass;
    std::size_t size() const { return x.size(); }
};

/// Throws ConfigError naming the group (file, line, key) when disks do not fit, a random spawn
/// cannot place a disk without overlap, a file cannot be read, or a disk lies outside the world.
SpawnedParticles spawnParticles(const Scene& scene, const FrameLoader& loader);

/// The particles of a checkpoint (resume) in its slot order; velocities are left zero (restore()
/// sets the state, ids included, and reports bad ids).
SpawnedParticles spawnFromCheckpoint(const Checkpoint& checkpoint);

/// Number of disks the scene will create, without spawning (file groups: their `count`, or 0).
std::size_t countParticles(const Scene& scene);

} // namespace particles::detail
