// particles.Scene: the C++ Scene, made from a scene file (loadScene) or TOML text (parseScene) and
// written back as the resolved TOML (sceneToToml). The dict forms (from_dict, to_dict) are in
// python/particles/scene.py, through this TOML text: one parser, one set of messages.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "particles/scene.hpp"

namespace py = pybind11;

namespace particles::python {

void bindScene(py::module_& m) {
    py::class_<Scene>(m, "Scene", "A resolved scene (docs/scenes.md): every default filled in.")
        .def_static(
            "_load", [](const std::string& path, const std::vector<std::string>& overrides) { return loadScene(path, overrides); },
            py::arg("path"), py::arg("overrides") = std::vector<std::string>{})
        .def_static(
            "_parse",
            [](const std::string& text, const std::string& source, const std::vector<std::string>& overrides,
               const std::string& base_dir) { return parseScene(text, source, overrides, base_dir); },
            py::arg("text"), py::arg("source"), py::arg("overrides") = std::vector<std::string>{},
            py::arg("base_dir") = ".")
        .def("to_toml", [](const Scene& s) { return sceneToToml(s); }, "The resolved scene as TOML text.")
        .def_property_readonly("source", [](const Scene& s) { return s.source; }, "The file it came from.")
        .def_property_readonly("world_size", [](const Scene& s) { return s.world_size; }, "(width, height) in m.")
        .def("__repr__", [](const Scene& s) {
            return "<particles.Scene " + (s.source.empty() ? std::string("(in code)") : s.source) + ">";
        });
    m.def("scene_keys", &sceneKeys, "Every dotted key a scene file may hold.");
}

} // namespace particles::python
