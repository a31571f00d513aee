// `particles._particles`: the C++ library through pybind11; python/particles/__init__.py is the
// package users import (docs/python.md).

#include "bindings.hpp"

PYBIND11_MODULE(_particles, m) {
    m.doc() = "particles: 2D disk simulations (the C++ engine; import particles, not this module)";
    particles::python::bindErrors(m);
    particles::python::bindScene(m);
    particles::python::bindSimulation(m);
#ifdef PARTICLES_PYTHON_RENDER
    particles::python::bindRender(m);
#endif
}
