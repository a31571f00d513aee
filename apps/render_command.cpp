// `particles render`: speed-coloured frames drawn offline (OSMesa), written as an H.264 MP4 through
// ffmpeg, as numbered PNG files, or as one still; from a simulation run on the fly or from an
// H5MD trajectory (--from).
//
// Order of work, so that a bad request never leaves a file behind: every option, the scene, the
// trajectory, the output's folder and ffmpeg are checked first; the colour scale is fixed (a
// pre-roll over the first frames, then the simulation is restored bit for bit); only then is the
// output opened. Frames are simulated and drawn on this thread while the sink's thread encodes
// the previous one.

#include <CLI/CLI.hpp>

#include "commands.hpp"

#ifdef PARTICLES_HAVE_RENDER

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/core.h>

#include "engine_setup.hpp"
#include "particles/render.hpp"
#include "terminal.hpp"

namespace particles::app {
namespace {

namespace fs = std::filesystem;

struct RenderArgs {
    std::string scene;
    EngineArgs engine;
    std::string output;
    std::string from;
    std::string still;
    std::optional<std::int64_t> at;
    std::optional<std::int64_t> frames;
    std::optional<std::int64_t> every;
    std::optional<int> width, height;
    double fps = 30.0;
    std::string overlays;
    std::string method = "auto";
    bool no_legend = false;
    bool quiet = false;
};

enum class OutputKind { Video, Sequence, Still };

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

OutputKind classifyOutput(const RenderArgs& args) {
    if (!args.still.empty()) {
        if (lower(fs::path(args.still).extension().string()) != ".png")
            throw ConfigError("--still " + args.still + ": expected a .png file");
        return OutputKind::Still;
    }
    const std::string& out = args.output;
    std::error_code ec;
    if (out.back() == '/' || fs::is_directory(out, ec)) return OutputKind::Sequence;
    const std::string extension = lower(fs::path(out).extension().string());
    if (extension == ".mp4") return OutputKind::Video;
    if (extension == ".png")
        throw ConfigError("-o " + out + ": one picture is --still " + out + "; a PNG sequence is -o DIR/");
    throw ConfigError("-o " + out + ": expected a .mp4 file or a folder (DIR/) for PNG files");
}

/// The nearest existing folder at or above `path`'s parent must be writable (the output is made
/// there). Throws IoError.
void checkWritable(const std::string& path, bool is_folder) {
    std::error_code ec;
    fs::path where = is_folder ? fs::path(path) : fs::path(path).parent_path();
    where = fs::absolute(where.empty() ? fs::path(".") : where, ec);
    while (!fs::exists(where, ec) && where.has_parent_path() && where != where.parent_path()) where = where.parent_path();
    if (!fs::is_directory(where, ec)) throw IoError("cannot write '" + path + "': '" + where.string() + "' is not a folder");
    if (::access(where.c_str(), W_OK) != 0)
        throw IoError("cannot write '" + path + "': the folder '" + where.string() + "' is not writable");
}

std::vector<std::string> parseOverlays(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');) {
        item.erase(0, item.find_first_not_of(' '));
        item.erase(item.find_last_not_of(' ') + 1);
        if (item.empty()) continue;
        if (item == "none") continue;
        if (item != "grid" && item != "outlines" && item != "contacts")
            throw ConfigError("--overlay " + text + ": '" + item + "' is not one of grid, outlines, contacts, none");
        if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
    }
    return out;
}

bool has(const std::vector<std::string>& list, const char* item) {
    return std::find(list.begin(), list.end(), item) != list.end();
}

/// Where the frames come from: a simulation advanced to each frame's step, or a trajectory.
class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual std::int64_t count() const = 0;
    virtual std::int64_t stepOf(std::int64_t frame) const = 0;
    /// Frame `frame`; frames are asked for in increasing order after prepareScale().
    virtual void get(std::int64_t frame, Snapshot& out) = 0;
    /// The automatic colour scale from the first SpeedScale::kAutoScaleFrames frames of the
    /// render (or its video, for a still), leaving the source as it was.
    virtual SpeedScale prepareScale(std::int64_t frames) = 0;
    virtual std::vector<double> radius() const = 0;
    virtual double simulateSeconds() const { return 0.0; }
};

class SimulationSource final : public FrameSource {
public:
    SimulationSource(Simulation& sim, std::vector<std::int64_t> steps, std::int64_t every)
        : m_sim(sim), m_steps(std::move(steps)), m_every(every) {}
    std::int64_t count() const override { return static_cast<std::int64_t>(m_steps.size()); }
    std::int64_t stepOf(std::int64_t frame) const override { return m_steps[static_cast<std::size_t>(frame)]; }
    void get(std::int64_t frame, Snapshot& out) override {
        advanceTo(stepOf(frame));
        m_sim.snapshot(out);
    }
    SpeedScale prepareScale(std::int64_t frames) override {
        Checkpoint start;
        m_sim.checkpoint(start);
        SpeedScale scale;
        Snapshot s;
        for (std::int64_t k = 0; k < frames; ++k) {
            advanceTo(k * m_every);
            m_sim.snapshot(s);
            scale.add(s);
        }
        m_sim.restore(start); // bit for bit: the render then simulates these steps again
        return scale;
    }
    std::vector<double> radius() const override { return m_sim.constants().radius; }
    double simulateSeconds() const override { return m_simulate; }

private:
    void advanceTo(std::int64_t step) {
        const auto t0 = std::chrono::steady_clock::now();
        while (m_sim.step() < step && !stopRequested()) m_sim.advance(std::min<std::int64_t>(step - m_sim.step(), 256));
        m_simulate += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    Simulation& m_sim;
    std::vector<std::int64_t> m_steps;
    std::int64_t m_every;
    double m_simulate = 0.0;
};

class TrajectorySource final : public FrameSource {
public:
    TrajectorySource(const TrajectoryReader& reader, std::vector<std::int64_t> frames)
        : m_reader(reader), m_frames(std::move(frames)) {}
    std::int64_t count() const override { return static_cast<std::int64_t>(m_frames.size()); }
    std::int64_t stepOf(std::int64_t frame) const override { return m_reader.step(m_frames[static_cast<std::size_t>(frame)]); }
    void get(std::int64_t frame, Snapshot& out) override { m_reader.read(m_frames[static_cast<std::size_t>(frame)], out); }
    SpeedScale prepareScale(std::int64_t frames) override {
        SpeedScale scale;
        Snapshot s;
        for (std::int64_t k = 0; k < std::min<std::int64_t>(frames, static_cast<std::int64_t>(m_all.size())); ++k) {
            m_reader.read(m_all[static_cast<std::size_t>(k)], s);
            scale.add(s);
        }
        return scale;
    }
    std::vector<double> radius() const override { return m_reader.radius(); }
    /// The frames the video would use (a still's scale comes from them).
    void setScaleFrames(std::vector<std::int64_t> all) { m_all = std::move(all); }

private:
    const TrajectoryReader& m_reader;
    std::vector<std::int64_t> m_frames, m_all;
};

int renderCommand(const RenderArgs& args) {
    // --- what is asked -----------------------------------------------------------------------
    if (args.scene.empty() && args.from.empty()) throw ConfigError("render: give a SCENE file, or --from TRAJECTORY.h5");
    if (args.output.empty() == args.still.empty())
        throw ConfigError(args.output.empty() ? "render: give -o OUT.mp4 (or -o DIR/ for PNG files), or --still FILE.png"
                                              : "render: -o and --still exclude each other");
    if (!args.still.empty() && args.frames) throw ConfigError("--frames: not with --still (one picture)");
    if (args.at && args.still.empty()) throw ConfigError("--at: only with --still");
    if (args.frames && *args.frames < 1) throw ConfigError("--frames: must be >= 1, got " + std::to_string(*args.frames));
    if (args.every && *args.every < 1) throw ConfigError("--every: must be >= 1, got " + std::to_string(*args.every));
    if (args.at && *args.at < 0) throw ConfigError("--at: must be >= 0");
    const DiskMethod method = diskMethodFromString(args.method);
    const OutputKind kind = classifyOutput(args);

    std::unique_ptr<TrajectoryReader> trajectory;
    Scene scene;
    if (!args.from.empty()) {
        trajectory = TrajectoryReader::open(args.from);
        if (!args.scene.empty()) {
            scene = loadScene(args.scene, args.engine.sets);
        } else if (!trajectory->sceneToml().empty()) {
            scene = parseScene(trajectory->sceneToml(), args.from + ":/parameters/scene", args.engine.sets);
        } else if (!args.engine.sets.empty()) {
            throw ConfigError("--set: '" + args.from + "' stores no scene to change; give a SCENE for the render settings");
        }
        const auto box = trajectory->box();
        if (box[0] > 0.0 && box[1] > 0.0) scene.world_size = box; // what was simulated
    } else {
        scene = loadScene(args.scene, args.engine.sets);
    }
    RenderSettings& settings = scene.render;
    if (args.width) settings.width = *args.width;
    if (args.height) settings.height = *args.height;
    for (const auto& [name, value] : {std::pair{"--width", settings.width}, std::pair{"--height", settings.height}})
        if (value < 1 || value > 16384) throw ConfigError(std::string(name) + ": must be 1…16384, got " + std::to_string(value));
    if (args.every) settings.every = *args.every;
    if (!args.overlays.empty()) settings.overlays = parseOverlays(args.overlays);

    // --- where it goes -----------------------------------------------------------------------
    const std::string output = kind == OutputKind::Still ? args.still : args.output;
    if (kind == OutputKind::Video && (settings.width % 2 != 0 || settings.height % 2 != 0))
        throw ConfigError("render: an H.264 video (yuv420p) needs an even width and height, got " +
                          std::to_string(settings.width) + " x " + std::to_string(settings.height) + "; use " +
                          std::to_string(settings.width + settings.width % 2) + " x " +
                          std::to_string(settings.height + settings.height % 2) + ", or -o DIR/ for PNG files");
    if (kind == OutputKind::Video && findProgram("ffmpeg").empty())
        throw IoError("ffmpeg not found on PATH (it encodes '" + output +
                      "'): install it (Debian: apt-get install ffmpeg), or write PNG files with -o DIR/");
    checkWritable(output, kind == OutputKind::Sequence);
    for (const std::string& input : {args.scene, args.from}) {
        std::error_code ec;
        if (!input.empty() && fs::equivalent(output, input, ec))
            throw ConfigError("render: the output '" + output + "' is also an input ('" + input + "'); writing it would destroy it");
    }

    // --- the frames --------------------------------------------------------------------------
    std::unique_ptr<Executor> executor;
    std::unique_ptr<Simulation> sim;
    std::unique_ptr<FrameSource> source;
    // The automatic colour scale comes from the first tenth (at least kAutoScaleFrames) of the
    // frames of the video — for a still, of the video the same request would give.
    auto scaleFrames = [](std::int64_t video_frames) {
        return std::min(video_frames, std::max<std::int64_t>(SpeedScale::kAutoScaleFrames, video_frames / 10));
    };
    std::int64_t scale_frames = 0;
    if (trajectory) {
        std::vector<std::int64_t> selected;
        for (std::int64_t k = 0; k < trajectory->frameCount(); ++k)
            if (!args.every || trajectory->step(k) % *args.every == 0) selected.push_back(k);
        if (selected.empty())
            throw ConfigError("--every " + std::to_string(*args.every) + ": no frame of '" + args.from + "' has a step divisible by it");
        std::vector<std::int64_t> frames = selected;
        if (kind == OutputKind::Still) {
            std::int64_t pick = selected.back();
            if (args.at) {
                auto it = std::find_if(selected.begin(), selected.end(), [&](std::int64_t k) { return trajectory->step(k) == *args.at; });
                if (it == selected.end())
                    throw ConfigError("--at " + std::to_string(*args.at) + ": '" + args.from + "' has no frame at that step (frames at steps " +
                                      std::to_string(trajectory->step(selected.front())) + " … " +
                                      std::to_string(trajectory->step(selected.back())) + ")");
                pick = *it;
            }
            frames = {pick};
        } else if (args.frames && *args.frames < static_cast<std::int64_t>(frames.size())) {
            frames.resize(static_cast<std::size_t>(*args.frames));
        }
        const std::vector<std::int64_t>& video = kind == OutputKind::Still ? selected : frames;
        scale_frames = scaleFrames(static_cast<std::int64_t>(video.size()));
        auto t = std::make_unique<TrajectorySource>(*trajectory, frames);
        t->setScaleFrames(video);
        source = std::move(t);
    } else {
        executor = makeExecutorFromArgs(args.engine);
        std::vector<std::string> warnings;
        sim = Simulation::create(scene, *executor, simulationOptions(args.engine), &warnings);
        printWarnings(warnings);
        const std::int64_t every = settings.every;
        std::vector<std::int64_t> steps;
        const std::int64_t frames = args.frames ? *args.frames : scene.time.steps / every + 1;
        if (kind == OutputKind::Still) {
            steps = {args.at ? *args.at : scene.time.steps};
        } else {
            for (std::int64_t k = 0; k < frames; ++k) steps.push_back(k * every);
        }
        scale_frames = scaleFrames(frames);
        source = std::make_unique<SimulationSource>(*sim, std::move(steps), every);
    }

    installStopHandlers();
    double max_speed = settings.max_speed;
    std::string scale_note = "render.max_speed";
    if (settings.max_speed_auto) {
        const SpeedScale scale = source->prepareScale(scale_frames);
        max_speed = scale.value();
        scale_note = "auto: the 99th percentile of speed over the first " + std::to_string(scale.frames()) +
                     " frames; render.max_speed = NUMBER fixes it";
    }

    RenderOptions options;
    options.width = settings.width;
    options.height = settings.height;
    options.colormap = settings.colormap;
    options.max_speed = max_speed;
    options.grid = has(settings.overlays, "grid");
    options.outlines = has(settings.overlays, "outlines");
    options.contacts = has(settings.overlays, "contacts");
    options.legend = !args.no_legend;
    options.method = method;
    RenderSubject subject;
    subject.world_size = scene.world_size;
    subject.radius = source->radius();
    subject.attractor = scene.attractor;
    // The scene's static geometry, from the scene file or, with --from, the scene the
    // trajectory stores (world size from its box): the walls, then the obstacles.
    subject.lines = wallLines(scene);
    for (const auto& s : scene.segments) subject.lines.push_back({s.from[0], s.from[1], s.to[0], s.to[1]});
    auto renderer = FrameRenderer::create(options, std::move(subject));

    // --- draw --------------------------------------------------------------------------------
    // Everything is checked: only now is the output touched.
    std::unique_ptr<FrameSink> sink;
    if (kind == OutputKind::Video) {
        VideoOptions video;
        video.path = output;
        video.width = settings.width;
        video.height = settings.height;
        video.fps = args.fps;
        sink = openVideo(video);
    } else if (kind == OutputKind::Sequence) {
        sink = openPngSequence(output);
    }

    const auto start = std::chrono::steady_clock::now();
    const std::int64_t total = source->count();
    ProgressBar progress("render", total, !args.quiet && stderrIsTerminal());
    Snapshot snapshot;
    Image image;
    RenderTimes drawn;
    std::int64_t done = 0;
    try {
        for (std::int64_t k = 0; k < total && !stopRequested(); ++k) {
            source->get(k, snapshot);
            if (stopRequested()) break;
            renderer->render(snapshot, image);
            drawn.prepare += renderer->times().prepare;
            drawn.draw += renderer->times().draw;
            drawn.legend += renderer->times().legend;
            if (sink) sink->write(image);
            else writePng(output, image, 9);
            ++done;
            progress.update(done);
        }
    } catch (const SimulationError&) {
        progress.finish();
        if (sink && done > 0) {
            sink->finish();
            fmt::print(stderr, "particles: '{}' ends with the last good frame ({} frames)\n", output, done);
        }
        throw;
    }
    progress.finish();
    if (sink && done == 0) sink->abort(); // stopped before the first frame: no empty video
    else if (sink) sink->finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    if (!args.quiet) {
        const double per = done > 0 ? 1000.0 / static_cast<double>(done) : 0.0;
        fmt::print("particles render: {} frame{} {}x{} -> {} ({} disks, {} on {})\n", done, done == 1 ? "" : "s",
                   settings.width, settings.height, output, source->radius().size(),
                   toString(renderer->method()), renderer->glDescription());
        fmt::print("wall {:.2f} s, {:.3g} frames/s; per frame: simulate {:.1f} ms, draw {:.1f} ms (prepare {:.1f}, GL {:.1f}, "
                   "legend {:.1f}), waiting for the encoder {:.1f} ms\n",
                   wall, wall > 0 ? done / wall : 0.0, source->simulateSeconds() * per,
                   (drawn.prepare + drawn.draw + drawn.legend) * per, drawn.prepare * per, drawn.draw * per, drawn.legend * per,
                   sink ? sink->waitSeconds() * per : 0.0);
        fmt::print("colours: {}, 0 to {:g} m/s ({})\n", settings.colormap, max_speed, scale_note);
    }
    if (stopRequested()) {
        if (done == 0) fmt::print(stderr, "particles: stopped by signal {} before the first frame; nothing written\n", stopSignal());
        else fmt::print(stderr, "particles: stopped by signal {} after {} frames; '{}' holds them\n", stopSignal(), done, output);
        return 128 + stopSignal();
    }
    return 0;
}

} // namespace

Subcommand addRenderCommand(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    auto* cmd = app.add_subcommand("render", "draw speed-coloured frames offline (OSMesa): an MP4 through ffmpeg, PNG files, or one still");
    cmd->add_option("scene", args->scene, "scene file (TOML); optional with --from");
    addEngineOptions(cmd, args->engine);
    cmd->add_option("-o,--output", args->output, "OUT.mp4 (H.264, yuv420p, through ffmpeg) or DIR/ (frame_000000.png, …)");
    cmd->add_option("--from", args->from, "draw the frames of this H5MD trajectory instead of simulating");
    cmd->add_option("--still", args->still, "write one picture (PNG) instead");
    cmd->add_option("--at", args->at, "with --still: the step to draw (default: time.steps, or the last stored frame)");
    cmd->add_option("--frames", args->frames, "frames to draw (default: time.steps / every + 1, or every stored frame)");
    cmd->add_option("--every", args->every, "steps between frames (default: render.every; with --from: frames whose step it divides)");
    cmd->add_option("--width", args->width, "frame width in pixels (default: render.width)");
    cmd->add_option("--height", args->height, "frame height in pixels (default: render.height)");
    cmd->add_option("--fps", args->fps, "frames per second of the video (default: 30)");
    cmd->add_option("--overlay", args->overlays, "grid,outlines,contacts (comma-separated) or none (default: render.overlays)");
    cmd->add_option("--method", args->method, "how disks are drawn: auto|points|binned (default: auto)");
    cmd->add_flag("--no-legend", args->no_legend, "no colour bar, no time");
    cmd->add_flag("-q,--quiet", args->quiet, "no summary, no progress bar");
    return {cmd, [args] { return renderCommand(*args); }};
}

} // namespace particles::app

#else // !PARTICLES_HAVE_RENDER

namespace particles::app {

// Built with PARTICLES_WITH_RENDER=OFF: the command is not registered, so --help does not list
// a command that cannot work.
Subcommand addRenderCommand(CLI::App&) { return {}; }

} // namespace particles::app

#endif
