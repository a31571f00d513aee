// `particles render`: frames coloured by speed (or group, id, force) drawn offline (OSMesa),
// written as an H.264 MP4 through ffmpeg, as numbered PNG files, or as one still; from a
// simulation run on the fly or from an H5MD trajectory (--from).
//
// Order of work, so that a bad request never leaves a file behind: every option, the scene, the
// trajectory, the output's folder and ffmpeg are checked first; the colour scale is fixed (over
// the frames in the first tenth of the video's simulated time, one rule for both sources: a
// pre-roll when simulating, then the simulation is restored bit for bit); only then is the
// output opened. Frames are simulated and drawn on this thread while the sink's thread encodes
// the previous one.

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "resource_limits.hpp"

#ifdef PARTICLES_HAVE_RENDER

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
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
    std::string color_by;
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

/// The frames that set the automatic scales (scaleWindowFrames), for the summary.
struct ScaleWindow {
    std::size_t frames = 0;
    std::int64_t first_step = 0, last_step = 0;
    double first_time = 0.0, last_time = 0.0;
};

/// |ω| per disk of a frame (ColorBy::Spin); empty without friction, which the renderer refuses.
std::vector<double> spinsOf(const Snapshot& s) {
    std::vector<double> out(s.angular_velocity.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::abs(s.angular_velocity[i]);
    return out;
}

/// |F| = |a| / inv_mass of every disk, id order, from the engine's state: a is the acceleration
/// the engine last computed from contacts, walls, drag and the attractor — gravity is added in
/// the update and is not in it (Simulation::checkpoint(), ax, ay).
void forcesOf(const Simulation& sim, Checkpoint& scratch, std::vector<double>& out) {
    sim.checkpoint(scratch);
    out.assign(scratch.id.size(), 0.0);
    for (std::size_t i = 0; i < scratch.id.size(); ++i)
        out[static_cast<std::size_t>(scratch.id[i])] = std::hypot(scratch.ax[i], scratch.ay[i]) / scratch.inv_mass[i];
}

/// Where the frames come from: a simulation advanced to each frame's step, or a trajectory.
class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual std::int64_t count() const = 0;
    virtual std::int64_t stepOf(std::int64_t frame) const = 0;
    /// Frame `frame`, and each disk's |F| when `force` is given; frames are asked for in
    /// increasing order after prepareScales().
    virtual void get(std::int64_t frame, Snapshot& out, std::vector<double>* force) = 0;
    /// The automatic scales over the scale window of the video (for a still, of the video the
    /// same request would give), leaving the source as it was. `force` only when colouring by it.
    virtual ScaleWindow prepareScales(AutoScale& speed, AutoScale* force, AutoScale* spin) = 0;
    virtual std::vector<double> radius() const = 0;
    /// Seconds spent simulating the frames drawn, and the scale window before them.
    virtual double simulateSeconds() const { return 0.0; }
    virtual double preRollSeconds() const { return 0.0; }
};

class SimulationSource final : public FrameSource {
public:
    /// `steps`: the frames drawn; `video`: the steps of the video the scale window is cut from.
    SimulationSource(Simulation& sim, std::vector<std::int64_t> steps, std::vector<std::int64_t> video)
        : m_sim(sim), m_steps(std::move(steps)), m_video(std::move(video)) {}
    std::int64_t count() const override { return static_cast<std::int64_t>(m_steps.size()); }
    std::int64_t stepOf(std::int64_t frame) const override { return m_steps[static_cast<std::size_t>(frame)]; }
    void get(std::int64_t frame, Snapshot& out, std::vector<double>* force) override {
        advanceTo(stepOf(frame));
        m_sim.snapshot(out);
        if (force) forcesOf(m_sim, m_scratch, *force);
    }
    ScaleWindow prepareScales(AutoScale& speed, AutoScale* force, AutoScale* spin) override {
        // The frames' times as the engine computes them (step · dt), as a trajectory stores them.
        std::vector<double> times;
        for (std::int64_t step : m_video) times.push_back(static_cast<double>(step) * m_sim.dt());
        ScaleWindow w;
        w.frames = scaleWindowFrames(times);
        Checkpoint start;
        m_sim.checkpoint(start);
        Snapshot s;
        std::vector<double> f;
        for (std::size_t k = 0; k < w.frames && !stopRequested(); ++k) {
            advanceTo(m_video[k]);
            m_sim.snapshot(s);
            speed.addSpeeds(s);
            if (force) {
                forcesOf(m_sim, m_scratch, f);
                force->add(f);
            }
            if (spin) spin->add(spinsOf(s));
        }
        m_sim.restore(start); // bit for bit: the render then simulates these steps again
        m_pre_roll = m_simulate;
        m_simulate = 0.0;
        if (w.frames > 0) {
            w.first_step = m_video.front();
            w.last_step = m_video[w.frames - 1];
            w.first_time = times.front();
            w.last_time = times[w.frames - 1];
        }
        return w;
    }
    std::vector<double> radius() const override { return m_sim.constants().radius; }
    double simulateSeconds() const override { return m_simulate; }
    double preRollSeconds() const override { return m_pre_roll; }

private:
    void advanceTo(std::int64_t step) {
        const auto t0 = std::chrono::steady_clock::now();
        while (m_sim.step() < step && !stopRequested()) m_sim.advance(std::min<std::int64_t>(step - m_sim.step(), 256));
        m_simulate += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    Simulation& m_sim;
    std::vector<std::int64_t> m_steps, m_video;
    Checkpoint m_scratch;
    double m_simulate = 0.0, m_pre_roll = 0.0;
};

class TrajectorySource final : public FrameSource {
public:
    /// `frames`: the stored frames drawn; `video`: those the scale window is cut from.
    TrajectorySource(const TrajectoryReader& reader, std::vector<std::int64_t> frames, std::vector<std::int64_t> video)
        : m_reader(reader), m_frames(std::move(frames)), m_video(std::move(video)) {}
    std::int64_t count() const override { return static_cast<std::int64_t>(m_frames.size()); }
    std::int64_t stepOf(std::int64_t frame) const override { return m_reader.step(m_frames[static_cast<std::size_t>(frame)]); }
    void get(std::int64_t frame, Snapshot& out, std::vector<double>*) override {
        m_reader.read(m_frames[static_cast<std::size_t>(frame)], out);
    }
    ScaleWindow prepareScales(AutoScale& speed, AutoScale*, AutoScale* spin) override {
        std::vector<double> times;
        for (std::int64_t k : m_video) times.push_back(m_reader.time(k));
        ScaleWindow w;
        w.frames = scaleWindowFrames(times);
        Snapshot s;
        for (std::size_t k = 0; k < w.frames; ++k) {
            m_reader.read(m_video[k], s);
            speed.addSpeeds(s);
            if (spin) spin->add(spinsOf(s));
        }
        if (w.frames > 0) {
            w.first_step = m_reader.step(m_video.front());
            w.last_step = m_reader.step(m_video[w.frames - 1]);
            w.first_time = times.front();
            w.last_time = times[w.frames - 1];
        }
        return w;
    }
    std::vector<double> radius() const override { return m_reader.radius(); }

private:
    const TrajectoryReader& m_reader;
    std::vector<std::int64_t> m_frames, m_video;
};

/// "41 frames at steps 0, 1000, …, 40000 (every 1000)", or the first and last few when the
/// spacing varies; for the error of an --at the trajectory lacks.
std::string describeSteps(const std::vector<std::int64_t>& steps) {
    std::string out = std::to_string(steps.size()) + (steps.size() == 1 ? " frame at step " : " frames at steps ");
    if (steps.size() <= 4) {
        for (std::size_t k = 0; k < steps.size(); ++k) out += (k ? ", " : "") + std::to_string(steps[k]);
        return out;
    }
    const std::int64_t spacing = steps[1] - steps[0];
    bool even = true;
    for (std::size_t k = 1; k < steps.size(); ++k) even = even && steps[k] - steps[k - 1] == spacing;
    if (even)
        return out + std::to_string(steps[0]) + ", " + std::to_string(steps[1]) + ", …, " + std::to_string(steps.back()) +
               " (every " + std::to_string(spacing) + ")";
    return out + std::to_string(steps[0]) + ", " + std::to_string(steps[1]) + ", " + std::to_string(steps[2]) + ", …, " +
           std::to_string(steps[steps.size() - 2]) + ", " + std::to_string(steps.back()) + " (unevenly spaced)";
}

/// The stored steps nearest to `step` below and above it: "1000 and 2000", or one of them.
std::string nearestSteps(const std::vector<std::int64_t>& steps, std::int64_t step) {
    const auto above = std::lower_bound(steps.begin(), steps.end(), step);
    std::string out;
    if (above != steps.begin()) out = std::to_string(*(above - 1));
    if (above != steps.end()) out += (out.empty() ? "" : " and ") + std::to_string(*above);
    return out;
}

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
    if (!args.color_by.empty()) settings.color_by = args.color_by;
    const ColorBy color_by = colorByFromString(settings.color_by, args.color_by.empty() ? "render.color_by" : "--color-by");
    if (trajectory && color_by == ColorBy::Force)
        throw ConfigError("render --from: color_by = force needs each disk's force, and a trajectory stores positions and "
                          "velocities only; draw it while simulating instead: particles render SCENE --color-by force");
    // Each disk's group: ids are given group by group in scene order, so the scene (the file's
    // own, with --from) tells; the live path checks the sizes once the disks are spawned.
    std::vector<std::uint32_t> groups;
    if (color_by == ColorBy::Group && trajectory) {
        if (args.scene.empty() && trajectory->sceneToml().empty())
            throw ConfigError("render --from: color_by = group needs the scene's groups, and '" + args.from +
                              "' stores no scene (/parameters/scene); give the SCENE it was run with");
        groups = groupOfEachDisk(scene, trajectory->particleCount());
    }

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
    // The automatic scales come from the same simulated seconds whichever way the frames come:
    // the first tenth of the video's time span (scaleWindowFrames) — for a still, of the video
    // the same request would give.
    std::unique_ptr<Executor> executor;
    std::unique_ptr<Simulation> sim;
    std::unique_ptr<FrameSource> source;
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
                if (it == selected.end()) {
                    std::vector<std::int64_t> steps;
                    for (std::int64_t k : selected) steps.push_back(trajectory->step(k));
                    throw ConfigError("--at " + std::to_string(*args.at) + ": '" + args.from + "' has no frame at that step; its " +
                                      describeSteps(steps) + "; the nearest are " + nearestSteps(steps, *args.at));
                }
                pick = *it;
            }
            frames = {pick};
        } else if (args.frames && *args.frames < static_cast<std::int64_t>(frames.size())) {
            frames.resize(static_cast<std::size_t>(*args.frames));
        }
        std::vector<std::int64_t> video = kind == OutputKind::Still ? selected : frames;
        source = std::make_unique<TrajectorySource>(*trajectory, std::move(frames), std::move(video));
    } else {
        executor = makeExecutorFromArgs(args.engine);
        std::vector<std::string> warnings;
        checkMemoryLimit(scene, args.engine.max_memory);
        sim = Simulation::create(scene, *executor, simulationOptions(args.engine), &warnings);
        printWarnings(warnings);
        if (color_by == ColorBy::Group) groups = groupOfEachDisk(scene, sim->particleCount());
        const std::int64_t every = settings.every;
        const std::int64_t run_steps = scene.time.stepsFor(sim->dt()); // time.steps, or time.duration in steps
        std::vector<std::int64_t> video;
        const std::int64_t frames = args.frames ? *args.frames : run_steps / every + 1;
        for (std::int64_t k = 0; k < frames; ++k) video.push_back(k * every);
        std::vector<std::int64_t> steps = video;
        if (kind == OutputKind::Still) steps = {args.at ? *args.at : run_steps};
        source = std::make_unique<SimulationSource>(*sim, std::move(steps), std::move(video));
    }

    installStopHandlers();
    // The tops of the scales (1 for the one not shown, or not yet measured).
    double max_speed = settings.max_speed_auto ? 1.0 : settings.max_speed;
    double max_force = settings.max_force_auto ? 1.0 : settings.max_force;
    double max_spin = settings.max_spin_auto ? 1.0 : settings.max_spin;
    const bool speed_auto = color_by == ColorBy::Speed && settings.max_speed_auto;
    const bool force_auto = color_by == ColorBy::Force && settings.max_force_auto;
    const bool spin_auto = color_by == ColorBy::Spin && settings.max_spin_auto;
    std::string scale_note;
    if (speed_auto || force_auto || spin_auto) {
        AutoScale speed, force, spin;
        const ScaleWindow w = source->prepareScales(speed, force_auto ? &force : nullptr, spin_auto ? &spin : nullptr);
        if (speed_auto) max_speed = speed.value();
        if (force_auto) max_force = force.value();
        if (spin_auto) max_spin = spin.value();
        const std::string key = speed_auto ? "render.max_speed" : force_auto ? "render.max_force" : "render.max_spin";
        scale_note = fmt::format("auto: the 99th percentile of {} over {} frame{}, steps {} … {}, t = {:.4g} … {:.4g} s: the "
                                 "first tenth of the video's simulated time, at least {} frames; {} = NUMBER fixes it",
                                 toString(color_by), w.frames, w.frames == 1 ? "" : "s", w.first_step, w.last_step,
                                 w.first_time, w.last_time, kAutoScaleMinFrames, key);
    } else if (color_by == ColorBy::Speed) {
        scale_note = "render.max_speed";
    } else if (color_by == ColorBy::Force) {
        scale_note = "render.max_force";
    } else if (color_by == ColorBy::Spin) {
        scale_note = "render.max_spin";
    }

    RenderOptions options;
    options.width = settings.width;
    options.height = settings.height;
    options.colormap = settings.colormap;
    options.color_by = color_by;
    options.max_speed = max_speed;
    options.max_force = max_force;
    options.max_spin = max_spin;
    options.grid = has(settings.overlays, "grid");
    options.outlines = has(settings.overlays, "outlines");
    options.contacts = has(settings.overlays, "contacts");
    options.legend = !args.no_legend;
    options.method = method;
    RenderSubject subject;
    subject.world_size = scene.world_size;
    subject.radius = source->radius();
    subject.attractor = scene.attractor;
    subject.group = groups;
    double radius_max = 0.0;
    for (const double r : subject.radius) radius_max = std::isfinite(r) ? std::max(radius_max, r) : radius_max;
    subject.cell_range = scene.contacts.enabled ? gridCellRange(scene, radius_max) : 0.0;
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
    std::vector<double> force;
    Image image;
    RenderTimes drawn;
    std::int64_t done = 0;
    try {
        for (std::int64_t k = 0; k < total && !stopRequested(); ++k) {
            source->get(k, snapshot, color_by == ColorBy::Force ? &force : nullptr);
            if (stopRequested()) break;
            renderer->render(snapshot, image, force);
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
        const std::string pre_roll = source->preRollSeconds() > 0.0
                                         ? fmt::format(" (after {:.2f} s simulating the scale's window)", source->preRollSeconds())
                                         : std::string();
        fmt::print("wall {:.2f} s{}, {:.3g} frames/s; per frame: simulate {:.1f} ms, draw {:.1f} ms (prepare {:.1f}, GL {:.1f}, "
                   "legend {:.1f}), waiting for the encoder {:.1f} ms\n",
                   wall, pre_roll, wall > 0 ? done / wall : 0.0, source->simulateSeconds() * per,
                   (drawn.prepare + drawn.draw + drawn.legend) * per, drawn.prepare * per, drawn.draw * per, drawn.legend * per,
                   sink ? sink->waitSeconds() * per : 0.0);
        switch (color_by) {
        case ColorBy::Speed: fmt::print("colours: {}, speed 0 to {:g} m/s ({})\n", settings.colormap, max_speed, scale_note); break;
        case ColorBy::Force: fmt::print("colours: {}, force 0 to {:g} N ({})\n", settings.colormap, max_force, scale_note); break;
        case ColorBy::Spin: fmt::print("colours: {}, spin |omega| 0 to {:g} rad/s ({})\n", settings.colormap, max_spin, scale_note); break;
        case ColorBy::Id:
            fmt::print("colours: {}, id 0 to {}\n", settings.colormap, source->radius().size() - 1);
            break;
        case ColorBy::Group: {
            std::uint32_t n = 0;
            for (std::uint32_t g : groups) n = std::max(n, g + 1);
            fmt::print("colours: {}, group 0 to {} (particles[0] … particles[{}])\n", settings.colormap, n - 1, n - 1);
            break;
        }
        }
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
    cmd->add_option("--color-by", args->color_by, "what the colours show: speed|group|id|force (default: render.color_by)");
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
