#pragma once
// The parts of the `particles._particles` extension module, one file per concept; module.cpp
// calls each in turn.

#include <pybind11/pybind11.h>

namespace particles::python {

void bindErrors(pybind11::module_& m);     // errors.cpp: ConfigError → ValueError, …, UnstableError
void bindScene(pybind11::module_& m);      // scene.cpp: Scene from TOML text or a file, to TOML
void bindSimulation(pybind11::module_& m); // simulation.cpp: Simulation, Checkpoint, run, state
void bindRender(pybind11::module_& m);     // render.cpp: render_still, render_video (with the renderer)

/// The Python class particles.UnstableError (a RuntimeError), made by bindErrors().
pybind11::object unstableErrorType();

} // namespace particles::python
