// particles.Simulation: the engine on one of the library's executors, stepped from Python with the
// GIL released, its state as numpy arrays (copies in id order, or a read-only view of the
// engine's own arrays), edits, checkpoints, and an H5MD trajectory written as it runs.

#include <algorithm>
#include <chrono>
#include <optional>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "particles/errors.hpp"
#include "particles/h5md.hpp"
#include "particles/particles.hpp"
#include "python_simulation.hpp"

namespace py = pybind11;

namespace particles::python {

namespace {

/// A numpy array that owns `values` (moved, not copied): the one copy is the engine's into them.
py::array_t<double> ownedArray(std::vector<double>&& values, std::vector<py::ssize_t> shape) {
    auto* owned = new std::vector<double>(std::move(values));
    py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
    return py::array_t<double>(shape, owned->data(), free_it);
}

/// A read-only numpy array over memory the engine owns; `base` (the Simulation) keeps it alive.
py::array viewArray(const void* data, int bits, std::size_t count, py::handle base) {
    py::array a = bits == 64 ? py::array(py::dtype::of<double>(), {count}, {}, data, base)
                             : py::array(py::dtype::of<float>(), {count}, {}, data, base);
    a.attr("flags").attr("writeable") = false;
    return a;
}

void emitWarnings(const std::vector<std::string>& warnings) {
    for (const auto& w : warnings)
        if (PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 2) != 0) throw py::error_already_set();
}

/// The (N, 2) float64 array a setter takes: its shape checked here, its values by the engine.
std::vector<double> stateArray(const char* what, const py::object& array, std::size_t n) {
    const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
    if (!values)
        throw ConfigError(std::string(what) + ": expected an array of shape (" + std::to_string(n) +
                          ", 2) of numbers, got " + py::repr(array).cast<std::string>().substr(0, 80));
    if (values.ndim() != 2 || values.shape(0) != static_cast<py::ssize_t>(n) || values.shape(1) != 2)
        throw ConfigError(std::string(what) + ": expected an array of shape (" + std::to_string(n) + ", 2), got " +
                          py::str(values.attr("shape")).cast<std::string>());
    return {values.data(), values.data() + values.size()};
}

py::dict observablesDict(const Observables& o) {
    py::dict d;
    d["kinetic_energy"] = o.kinetic_energy;
    d["potential_energy"] = o.potential_energy;
    d["total_energy"] = o.total_energy;
    d["max_overlap"] = o.max_overlap;
    d["contact_count"] = o.contact_count;
    d["outflow"] = o.outflow;
    return d;
}

std::unique_ptr<PySimulation> resumeFrom(const std::string& path, const std::optional<std::string>& backend, int threads) {
    const ResumeData data = readResumeData(path);
    const Scene scene = parseScene(data.parameters.scene_toml, path + ":/parameters/scene");
    return std::make_unique<PySimulation>(scene, backend, threads, false, kParallelGrain, &data.checkpoint);
}

} // namespace

PySimulation::PySimulation(const Scene& scene, const std::optional<std::string>& backend, int threads, bool force_dt,
                           std::size_t grain, const Checkpoint* resume_from) {
    const std::string name = backend ? *backend : availableBackends().front();
    executor = makeExecutor(name, name == "serial" && threads == 0 ? 1 : threads);
    SimulationOptions options;
    options.force_dt = force_dt;
    options.parallel_grain = grain;
    options.frame_loader = [](const std::string& path, FrameFileFormat format) { return readStartingFrame(path, format); };
    options.resume_from = resume_from;
    std::vector<std::string> warnings;
    {
        py::gil_scoped_release unlocked;
        sim = Simulation::create(scene, *executor, options, &warnings);
        if (resume_from) sim->restore(*resume_from);
    }
    emitWarnings(warnings);
}

PySimulation::~PySimulation() {
    try {
        if (trajectory) trajectory->close(*sim);
    } catch (const std::exception&) {
        // A destructor cannot raise: close_trajectory() is the call that reports.
    }
}

std::size_t PySimulation::disks() const { return sim->constants().radius.size(); }

Simulation& PySimulation::engine() const {
    if (running) throw std::runtime_error("the simulation is running (Simulation.run in another thread)");
    return *sim;
}

void PySimulation::runTo(std::int64_t target) {
    if (running) throw std::runtime_error("the simulation is running (Simulation.run in another thread)");
    running = true;
    struct Done {
        bool& flag;
        ~Done() { flag = false; }
    } done{running};
    Checkpoint good;
    sim->checkpoint(good);
    std::int64_t block = 1;
    while (sim->step() < target) {
        std::int64_t n = std::min(target - sim->step(), block);
        if (trajectory) n = std::min(n, trajectory->nextFrame(sim->step()) - sim->step());
        const auto t0 = std::chrono::steady_clock::now();
        try {
            py::gil_scoped_release unlocked;
            sim->advance(n);
        } catch (const SimulationError& e) {
            raiseUnstable(e, good);
        }
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (seconds < 0.01 && n == block) block = std::min<std::int64_t>(block * 2, 1 << 20);
        if (seconds > 0.04) block = std::max<std::int64_t>(1, block / 2);
        emitWarnings(sim->takeWarnings());
        if (trajectory) trajectory->atStep(*sim);
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
}

void PySimulation::raiseUnstable(const SimulationError& e, const Checkpoint& good) {
    Snapshot failed;
    sim->snapshot(failed);
    const auto id = static_cast<std::size_t>(e.particleId());
    py::object position = py::none();
    if (2 * id + 1 < failed.position.size())
        position = py::make_tuple(failed.position[2 * id], failed.position[2 * id + 1]);
    sim->takeWarnings();
    sim->restore(good);
    {
        py::gil_scoped_release unlocked;
        sim->advance(e.step() - 1 - sim->step());
    }
    if (trajectory) trajectory->close(*sim);
    trajectory.reset();
    py::object error = unstableErrorType()(e.what());
    error.attr("particle_id") = e.particleId();
    error.attr("step") = e.step();
    error.attr("position") = position;
    PyErr_SetObject(unstableErrorType().ptr(), error.ptr());
    throw py::error_already_set();
}

void bindSimulation(py::module_& m) {
    py::class_<Checkpoint>(m, "Checkpoint", "The exact engine state at one step (Simulation.checkpoint()).")
        .def_readonly("step", &Checkpoint::step)
        .def_readonly("time", &Checkpoint::time)
        .def_readonly("dt", &Checkpoint::dt)
        .def("__repr__", [](const Checkpoint& c) { return "<particles.Checkpoint step " + std::to_string(c.step) + ">"; });

    m.def("available_backends", &availableBackends, "The backends compiled in, the default first.");

    py::class_<PySimulation>(m, "Simulation", "The engine: a scene stepped on one of the library's backends.")
        .def(py::init([](const Scene& scene, std::optional<std::string> backend, int threads, bool force_dt, std::size_t grain) {
                 return std::make_unique<PySimulation>(scene, backend, threads, force_dt, grain, nullptr);
             }),
             py::arg("scene"), py::arg("backend") = py::none(), py::arg("threads") = 0, py::arg("force_dt") = false,
             py::arg("grain") = kParallelGrain)
        .def_static(
            "resume",
            [](py::object source, std::optional<Scene> scene, std::optional<std::string> backend, int threads) {
                if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__"))
                    return resumeFrom(py::str(py::module_::import("os").attr("fspath")(source)), backend, threads);
                if (!scene) throw ConfigError("Simulation.resume(checkpoint): give the scene it was taken from (scene=...)");
                const auto& checkpoint = source.cast<const Checkpoint&>();
                return std::make_unique<PySimulation>(*scene, backend, threads, false, kParallelGrain, &checkpoint);
            },
            py::arg("source"), py::arg("scene") = py::none(), py::arg("backend") = py::none(), py::arg("threads") = 0,
            "From a Checkpoint (with its scene) or a trajectory file written with a checkpoint.")
        .def(
            "run",
            [](PySimulation& s, std::optional<std::int64_t> steps) {
                if (steps && *steps < 0) throw ConfigError("run: steps must be >= 0, got " + std::to_string(*steps));
                s.runTo(steps ? s.engine().step() + *steps : s.engine().scene().time.stepsFor(s.engine().dt()));
            },
            py::arg("steps") = py::none(), "Advances `steps` steps (default: to the scene's run length).")
        .def_property_readonly("step", [](const PySimulation& s) { return s.engine().step(); })
        .def_property_readonly("time", [](const PySimulation& s) { return s.engine().time(); })
        .def_property_readonly("dt", [](const PySimulation& s) { return s.engine().dt(); })
        .def_property_readonly("backend", [](const PySimulation& s) { return std::string(s.executor->name()); })
        .def_property_readonly("threads", [](const PySimulation& s) { return s.executor->concurrency(); })
        .def_property_readonly("scene", [](const PySimulation& s) { return s.engine().scene(); })
        .def("__len__", [](const PySimulation& s) { return s.engine().particleCount(); })
        .def("pipeline", [](const PySimulation& s) { return s.engine().pipeline(); })
        .def("observables", [](const PySimulation& s) { return observablesDict(s.engine().observables()); })
        .def("state_hash",
             [](const PySimulation& s) {
                 Snapshot snapshot;
                 s.engine().snapshot(snapshot);
                 return stateHash(snapshot);
             },
             "The state hash `particles run` prints (as an int; format with :016x).")
        .def("positions",
             [](const PySimulation& s) {
                 Snapshot snapshot;
                 s.engine().snapshot(snapshot);
                 const auto n = static_cast<py::ssize_t>(snapshot.position.size() / 2);
                 return ownedArray(std::move(snapshot.position), {n, 2});
             })
        .def("velocities",
             [](const PySimulation& s) {
                 Snapshot snapshot;
                 s.engine().snapshot(snapshot);
                 const auto n = static_cast<py::ssize_t>(snapshot.velocity.size() / 2);
                 return ownedArray(std::move(snapshot.velocity), {n, 2});
             })
        .def("radii",
             [](const PySimulation& s) {
                 auto c = s.engine().constants();
                 const auto n = static_cast<py::ssize_t>(c.radius.size());
                 return ownedArray(std::move(c.radius), {n});
             })
        .def("masses",
             [](const PySimulation& s) {
                 auto c = s.engine().constants();
                 const auto n = static_cast<py::ssize_t>(c.mass.size());
                 return ownedArray(std::move(c.mass), {n});
             })
        .def(
            "view",
            [](py::object self) {
                const auto& s = self.cast<const PySimulation&>();
                const Simulation::StateView v = s.engine().stateView();
                py::array id(py::dtype::of<std::uint32_t>(), {v.count}, {}, v.id, self);
                id.attr("flags").attr("writeable") = false;
                py::dict d;
                d["id"] = id;
                d["x"] = viewArray(v.x, v.position_bits, v.count, self);
                d["y"] = viewArray(v.y, v.position_bits, v.count, self);
                d["dx"] = viewArray(v.dx, v.value_bits, v.count, self);
                d["dy"] = viewArray(v.dy, v.value_bits, v.count, self);
                d["radius"] = viewArray(v.radius, v.value_bits, v.count, self);
                d["inv_mass"] = viewArray(v.inv_mass, v.value_bits, v.count, self);
                return d;
            },
            "Read-only arrays over the engine's own memory, in memory order, with the ids: invalid after the next "
            "run, restore or set_*.")
        .def("set_positions",
             [](PySimulation& s, const py::object& x) { s.engine().setPositions(stateArray("set_positions", x, s.disks())); },
             "New positions, (N, 2) in id order, inside the world; the velocities are kept.")
        .def("set_velocities",
             [](PySimulation& s, const py::object& v) { s.engine().setVelocities(stateArray("set_velocities", v, s.disks())); },
             "New velocities, (N, 2) in id order.")
        .def("checkpoint",
             [](const PySimulation& s) {
                 Checkpoint c;
                 s.engine().checkpoint(c);
                 return c;
             })
        .def("restore", [](PySimulation& s, const Checkpoint& c) { s.engine().restore(c); })
        .def(
            "write_trajectory",
            [](PySimulation& s, const std::string& path, std::optional<std::int64_t> every, bool append) {
                if (s.trajectory) s.trajectory->close(s.engine());
                s.trajectory.reset();
                s.trajectory.emplace(TrajectoryObserver::open(path, every ? *every : s.engine().scene().output.every, append,
                                                              *s.sim, *s.executor));
            },
            py::arg("path"), py::arg("every") = py::none(), py::arg("append") = false,
            "Writes an H5MD trajectory (with checkpoints) from this step on, a frame every `every` steps.")
        .def("close_trajectory",
             [](PySimulation& s) {
                 if (s.trajectory) s.trajectory->close(s.engine());
                 s.trajectory.reset();
             })
        .def("__enter__", [](py::object self) { return self; })
        .def("__exit__", [](PySimulation& s, py::args) {
            if (s.trajectory) s.trajectory->close(s.engine());
            s.trajectory.reset();
        });
}

} // namespace particles::python
