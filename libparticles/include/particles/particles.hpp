#pragma once
/// @file
/// Umbrella header of particles::core: scenes, the simulation, executors, errors, build info.
///
/// @mainpage particles: the library
///
/// A host program builds a Scene (from a TOML file with loadScene(), or in code: the structs of
/// scene.hpp, every field with its default), creates a Simulation on an Executor (one of
/// makeExecutor()'s backends, or the host's own thread pool implementing Executor), advances it,
/// and reads the state through snapshot() (positions and velocities in id order) and
/// checkpoint() (the exact state, for restore()). particles::h5md writes and reads H5MD
/// trajectories (h5md.hpp); particles::render draws frames (render.hpp). `examples/embed/` in the
/// source tree is a complete program built against an installed particles (docs/library.md).
///
/// @section stability What is stable
/// Stable within a minor version (0.1.x), and changed only with a line in docs/design.md's
/// "Contract changes": everything declared in these headers outside `namespace detail`, namely
/// the Scene structs and their defaults, loadScene() / parseScene() / sceneToToml() and the
/// text of their messages ("<file>:<line>: <key>: <what>"), Simulation and its options, the
/// Executor interface and its threading contract, Snapshot / Checkpoint / Observables,
/// stateHash(), the H5MD layout, the exceptions. A Scene built in code gets the parser's checks
/// and messages from validateScene(); Simulation::create() alone makes only the engine's own
/// (dt, spawn, placement). The libraries export exactly these declarations (PARTICLES_API): in a
/// shared build nothing else is visible. Not stable: the execution profile's fields
/// (ExecutionProfile, TaskRunProfile), which follow the engine's phases.
#include "particles/build_info.hpp"
#include "particles/errors.hpp"
#include "particles/executor.hpp"
#include "particles/scene.hpp"
#include "particles/simulation.hpp"
#include "particles/version.hpp"
