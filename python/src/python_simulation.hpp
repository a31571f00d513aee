#pragma once
// What a particles.Simulation object holds (simulation.cpp binds it; render.cpp draws it).

#include <memory>
#include <optional>
#include <string>

#include "particles/particles.hpp"
#include "trajectory_observer.hpp"

namespace particles::python {

struct PySimulation {
    std::unique_ptr<Executor> executor;
    std::unique_ptr<Simulation> sim;
    std::optional<TrajectoryObserver> trajectory; ///< write_trajectory()
    /// run() is stepping, with the GIL released: another thread must not touch the engine.
    bool running = false;

    /// The engine on backend (None: the first available) × threads (0: all), with the GIL
    /// released while it is built; resume_from as SimulationOptions::resume_from, then restored.
    PySimulation(const Scene& scene, const std::optional<std::string>& backend, int threads, bool force_dt,
                 std::size_t grain, const Checkpoint* resume_from);
    ~PySimulation();
    PySimulation(const PySimulation&) = delete;
    PySimulation& operator=(const PySimulation&) = delete;

    /// The engine, for the bindings; RuntimeError while run() steps it in another thread.
    Simulation& engine() const;
    /// The disks the run started with (ids 0…N−1), present or not.
    std::size_t disks() const;
    /// Advances to step `target` in blocks of about 20 ms, the GIL released in each; between
    /// them the trajectory is written at its cadence and Ctrl-C checked (KeyboardInterrupt at a
    /// whole step).
    void runTo(std::int64_t target);
    /// Raises UnstableError with the failing disk's position, the simulation put back at the last
    /// good step (the step before), as `particles run` leaves its trajectory.
    [[noreturn]] void raiseUnstable(const SimulationError& e, const Checkpoint& good);
};

} // namespace particles::python
