// The library's exceptions as Python's: ConfigError (a bad scene or input, exit 2 on the command
// line) → ValueError, IoError → OSError, SimulationError → particles.UnstableError, a
// RuntimeError carrying the particle id, its position and the step (raised by Simulation.run,
// which knows the position; see simulation.cpp).

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "particles/errors.hpp"

namespace py = pybind11;

namespace particles::python {

namespace {
PyObject* g_unstable = nullptr; // owned by the module (a module attribute), alive as long as it is
} // namespace

py::object unstableErrorType() { return py::reinterpret_borrow<py::object>(g_unstable); }

void bindErrors(py::module_& m) {
    g_unstable = PyErr_NewExceptionWithDoc(
        "particles.UnstableError",
        "The simulation went unstable: a non-finite value or a disk outside the world. Attributes: "
        "particle_id, position (x, y), step.",
        PyExc_RuntimeError, nullptr);
    m.attr("UnstableError") = py::reinterpret_borrow<py::object>(g_unstable);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ConfigError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const IoError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        } catch (const SimulationError& e) {
            // Without the engine at hand (the position): Simulation.run raises the full one.
            py::object error = unstableErrorType()(e.what());
            error.attr("particle_id") = e.particleId();
            error.attr("step") = e.step();
            error.attr("position") = py::none();
            PyErr_SetObject(g_unstable, error.ptr());
        }
    });
}

} // namespace particles::python
