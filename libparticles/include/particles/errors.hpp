#pragma once
/// Exceptions thrown at the library's API boundary. Parallel tasks never throw: they record
/// conditions that the caller checks after each phase and turns into one of these.
///
/// The command line maps them to exit codes (docs/design.md): ConfigError → 2, SimulationError → 3,
/// IoError and anything else → 1.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "particles/export.hpp"

namespace particles {

/// A bad scene, option or definition. The message names the file, line and key.
class PARTICLES_API ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file that cannot be read or written (HDF5, scene file, output folder).
class PARTICLES_API IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The simulation went unstable: a non-finite value or a particle outside the world.
class PARTICLES_API SimulationError : public std::runtime_error {
public:
    /// `message` names the particle, its position, the step and the likely cause.
    SimulationError(const std::string& message, std::int64_t particle_id, std::int64_t step)
        : std::runtime_error(message), m_particle_id(particle_id), m_step(step) {}
    std::int64_t particleId() const { return m_particle_id; } ///< the id of the particle that failed
    std::int64_t step() const { return m_step; }              ///< the step it failed at

private:
    std::int64_t m_particle_id;
    std::int64_t m_step;
};

} // namespace particles
