// particles.render_still(sim, "frame.png", …) and particles.render_video("traj.h5", "out.mp4", …):
// the renderer of `particles render` (OSMesa, no display) on a live simulation's present frame or
// on a trajectory's frames. Compiled only where particles::render is built.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "particles/errors.hpp"
#include "particles/render.hpp"
#include "python_simulation.hpp"

namespace py = pybind11;

namespace particles::python {

namespace {

/// What both draw: the scene's walls and obstacles, its attractor and groups; the scale of the
/// colours given, or (0) the automatic one of the frames in `scale_frames`.
struct Look {
    int width = 1280;
    int height = 720;
    std::string colormap = "heat";
    std::string color_by = "speed";
    double max_speed = 0.0;
    std::vector<std::string> overlays;
};

std::unique_ptr<FrameRenderer> makeRenderer(const Look& look, const Scene& scene, const std::vector<double>& radius,
                                            double max_speed) {
    RenderOptions options;
    options.width = look.width;
    options.height = look.height;
    options.colormap = look.colormap;
    options.color_by = colorByFromString(look.color_by, "color_by");
    if (options.color_by == ColorBy::Force) throw ConfigError("color_by: 'force' is not offered here; use speed, group or id");
    options.max_speed = max_speed;
    for (const auto& overlay : look.overlays) {
        if (overlay == "grid") options.grid = true;
        else if (overlay == "outlines") options.outlines = true;
        else if (overlay == "contacts") options.contacts = true;
        else throw ConfigError("overlays: '" + overlay + "' is not one of grid, outlines, contacts");
    }
    RenderSubject subject;
    subject.world_size = scene.world_size;
    subject.radius = radius;
    subject.attractor = scene.attractor;
    if (options.color_by == ColorBy::Group) subject.group = groupOfEachDisk(scene, radius.size());
    subject.lines = wallLines(scene);
    for (const auto& s : scene.segments) subject.lines.push_back({s.from[0], s.from[1], s.to[0], s.to[1]});
    return FrameRenderer::create(options, std::move(subject));
}

Look lookFrom(int width, int height, std::string colormap, std::string color_by, double max_speed,
              std::vector<std::string> overlays) {
    if (width < 1 || width > 16384 || height < 1 || height > 16384)
        throw ConfigError("width, height: must be 1…16384, got " + std::to_string(width) + " x " + std::to_string(height));
    if (!(max_speed >= 0.0)) throw ConfigError("max_speed: must be > 0 (or 0 for automatic)");
    return {width, height, std::move(colormap), std::move(color_by), max_speed, std::move(overlays)};
}

void renderStill(const Simulation& sim, const std::string& path, const Look& look) {
    Snapshot snapshot;
    sim.snapshot(snapshot);
    double max_speed = look.max_speed;
    if (max_speed == 0.0) {
        AutoScale scale;
        scale.addSpeeds(snapshot);
        max_speed = scale.value();
    }
    auto renderer = makeRenderer(look, sim.scene(), sim.constants().radius, max_speed);
    Image image;
    renderer->render(snapshot, image);
    writePng(path, image, 9);
}

std::int64_t renderVideo(const std::string& trajectory, const std::string& path, const Look& look, double fps) {
    auto reader = TrajectoryReader::open(trajectory);
    if (reader->frameCount() == 0) throw ConfigError(trajectory + ": holds no frames");
    if (look.width % 2 != 0 || look.height % 2 != 0)
        throw ConfigError("render_video: an H.264 video (yuv420p) needs an even width and height, got " +
                          std::to_string(look.width) + " x " + std::to_string(look.height));
    Scene scene;
    if (!reader->sceneToml().empty()) scene = parseScene(reader->sceneToml(), trajectory + ":/parameters/scene");
    scene.world_size = reader->box();
    Snapshot snapshot;
    double max_speed = look.max_speed;
    if (max_speed == 0.0) {
        // The first tenth of the video's simulated time, as `particles render --from` judges it.
        std::vector<double> times;
        for (std::int64_t k = 0; k < reader->frameCount(); ++k) times.push_back(reader->time(k));
        AutoScale scale;
        for (std::size_t k = 0; k < scaleWindowFrames(times); ++k) {
            reader->read(static_cast<std::int64_t>(k), snapshot);
            scale.addSpeeds(snapshot);
        }
        max_speed = scale.value();
    }
    auto renderer = makeRenderer(look, scene, reader->radius(), max_speed);
    VideoOptions video;
    video.path = path;
    video.width = look.width;
    video.height = look.height;
    video.fps = fps;
    auto sink = openVideo(video);
    Image image;
    for (std::int64_t k = 0; k < reader->frameCount(); ++k) {
        reader->read(k, snapshot);
        renderer->render(snapshot, image);
        sink->write(image);
        if (PyErr_CheckSignals() != 0) throw py::error_already_set(); // the sink's destructor removes the file
    }
    sink->finish();
    return reader->frameCount();
}

} // namespace

void bindRender(py::module_& m) {
    m.def(
        "_render_still",
        [](const PySimulation& sim, const std::string& path, int width, int height, std::string colormap, std::string color_by,
           double max_speed, std::vector<std::string> overlays) {
            renderStill(sim.engine(), path, lookFrom(width, height, std::move(colormap), std::move(color_by), max_speed, std::move(overlays)));
        },
        py::arg("sim"), py::arg("path"), py::arg("width"), py::arg("height"), py::arg("colormap"), py::arg("color_by"),
        py::arg("max_speed"), py::arg("overlays"));
    m.def(
        "render_video",
        [](const std::string& trajectory, const std::string& path, int width, int height, double fps, std::string colormap,
           std::string color_by, double max_speed, std::vector<std::string> overlays) {
            return renderVideo(trajectory, path,
                               lookFrom(width, height, std::move(colormap), std::move(color_by), max_speed, std::move(overlays)), fps);
        },
        py::arg("trajectory"), py::arg("path"), py::arg("width") = 1280, py::arg("height") = 720, py::arg("fps") = 30.0,
        py::arg("colormap") = "heat", py::arg("color_by") = "speed", py::arg("max_speed") = 0.0,
        py::arg("overlays") = std::vector<std::string>{},
        "Draws every frame of an H5MD trajectory into an MP4 (ffmpeg); returns the frames written. max_speed 0: automatic.");
}

} // namespace particles::python
