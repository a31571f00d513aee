// `particles run`: simulate, write an H5MD trajectory, print a summary.

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <fmt/core.h>

#include "build_info.hpp"
#include "commands.hpp"
#include "engine_setup.hpp"
#include "starting_frame.hpp"
#include "particles/trajectory_export.hpp"
#include "particles/h5md.hpp"
#include "progress_log.hpp"
#include "resource_limits.hpp"
#include "run_metrics.hpp"
#include "sweep/final_metrics.hpp"
#include "terminal.hpp"

namespace particles::app {

std::unique_ptr<Executor> makeExecutorFromArgs(const EngineArgs& args) {
    const std::string backend = args.backend.empty() ? availableBackends().front() : args.backend;
    return makeExecutor(backend, backend == "serial" && args.threads == 0 ? 1 : args.threads);
}

SimulationOptions simulationOptions(const EngineArgs& args) {
    SimulationOptions options;
    options.force_dt = args.force;
    options.reorder_every = args.reorder_every;
    options.parallel_grain = args.grain;
    options.frame_loader = [](const std::string& path, FrameFileFormat format) { return loadStartingFrame(path, format); };
    return options;
}

void printWarnings(const std::vector<std::string>& warnings) {
    for (const auto& w : warnings) fmt::print(stderr, "particles: warning: {}\n", w);
}

namespace {

/// The scene as it matters to the physics: output and render settings (which `run` may change,
/// e.g. with --every) and the text's comments are left out of the comparison.
std::string physicsText(Scene scene) {
    scene.output = {};
    scene.render = {};
    scene.source.clear();
    std::istringstream in(sceneToToml(scene));
    std::string text;
    for (std::string line; std::getline(in, line);)
        if (line.empty() || line[0] != '#') text += line + '\n';
    return text;
}

/// The phase table: one row per stage of the pipeline, in step order, named as the engine names
/// them, then output and other (the rest of the wall time).
std::vector<std::pair<std::string, double>> phaseRows(const PhaseTimes& t, double wall, double output_s) {
    std::vector<std::pair<std::string, double>> rows;
    for (const auto& phase : t.phases) rows.emplace_back(phase.name == "grid" ? "grid/sort" : phase.name, phase.seconds);
    rows.emplace_back("output", output_s);
    rows.emplace_back("other", std::max(0.0, wall - (t.sum() + output_s)));
    return rows;
}

void printSummary(const Simulation& sim, const Executor& executor, std::int64_t steps, double wall, double output_s,
                  const std::string& trajectory, std::int64_t frames, std::uint64_t state_hash) {
    const auto& t = sim.phaseTimes();
    const double particle_steps = static_cast<double>(sim.particleCount()) * static_cast<double>(steps);
    fmt::print("particles run: {} particles, {} steps to step {} (t = {:.6g} s), dt = {:.4g} s, {} x {} threads{}\n",
               sim.particleCount(), steps, sim.step(), sim.time(), sim.dt(), executor.name(), executor.concurrency(),
               sim.concurrency() < executor.concurrency() ? " (run on 1: fewer disks than --grain)" : "");
    fmt::print("wall time {:.3f} s, {:.4g} particle-steps/s\n", wall, wall > 0 ? particle_steps / wall : 0.0);
    fmt::print("{:<10} {:>10} {:>7}\n", "phase", "seconds", "%");
    for (const auto& [name, seconds] : phaseRows(t, wall, output_s))
        fmt::print("{:<10} {:>10.4f} {:>6.1f}%\n", name, seconds, wall > 0 ? 100.0 * seconds / wall : 0.0);
    const Observables o = sim.observables();
    fmt::print("final: kinetic energy {:.6g} J, total energy {:.6g} J, max overlap {:.4g} m, {} contacts\n",
               o.kinetic_energy, o.total_energy, o.max_overlap, o.contact_count);
    if (const auto grid = sim.gridInfo(); grid.neighbour_list)
        fmt::print("neighbour list: skin {:.4g} m, {} builds over {} steps, {} entries\n", grid.skin, grid.rebuilds, steps,
                   grid.list_entries);
    if (sim.scene().hasOpenSides())
        fmt::print("outflow: {} of {} disks left through the open sides; {} remain\n", o.outflow,
                   static_cast<std::int64_t>(sim.particleCount()) + o.outflow, sim.particleCount());
    const auto& ts = sim.timeStepInfo();
    if (ts.radius_min > 0 && sim.maxOverlapSeen() > 0)
        fmt::print("deepest overlap of the run: {:.4g} m = {:.3g} % of the smallest radius, at step {} (design speed {:.4g} m/s "
                   "for 1 %)\n",
                   sim.maxOverlapSeen(), 100.0 * sim.maxOverlapSeen() / ts.radius_min, sim.maxOverlapStep(), ts.design_speed);
    if (sim.relaxReport().ran) fmt::print("{}\n", sim.relaxReport().summary());
    fmt::print("state hash: {:016x}\n", state_hash);
    if (!trajectory.empty()) fmt::print("trajectory: {} ({} frames)\n", trajectory, frames);
}

} // namespace

int runCommand(const RunArgs& args) {
    Scene scene;
    ResumeData resume;
    const bool resuming = !args.resume.empty();
    if (resuming) {
        if (!args.engine.sets.empty())
            throw ConfigError("--set cannot change a run being resumed (the physics would no longer match)");
        resume = readResumeData(args.resume);
        scene = parseScene(resume.parameters.scene_toml, args.resume + ":/parameters/scene");
        if (!args.scene.empty()) {
            const Scene given = loadScene(args.scene);
            if (physicsText(given) != physicsText(scene))
                throw ConfigError(args.scene + ": differs from the scene stored in '" + args.resume +
                                  "'; resume with the file alone: particles run --resume " + args.resume);
        }
    } else {
        if (args.scene.empty()) throw ConfigError("run: give a SCENE file (or --resume FILE.h5)");
        scene = loadScene(args.scene, args.engine.sets);
    }
    if (args.every) {
        if (*args.every < 1) throw ConfigError("--every: must be >= 1, got " + std::to_string(*args.every));
        scene.output.every = *args.every;
    }
    const std::string trajectory = resuming ? args.resume : (!args.output.empty() ? args.output : scene.output.trajectory);
    if (args.steps && *args.steps < 0) throw ConfigError("--steps: must be >= 0");
    const ProgressEvery progress_every = parseProgressEvery(args.progress_every);
    if (!args.metrics.empty()) {
        std::error_code ec;
        for (const std::string& other : {args.scene, trajectory})
            if (!other.empty() && (other == args.metrics || std::filesystem::equivalent(other, args.metrics, ec)))
                throw ConfigError("--metrics " + args.metrics + ": is also " +
                                  (other == trajectory ? "the trajectory" : "the scene") + " of this run");
    }

    if (!trajectory.empty() && !resuming) {
        // The output is replaced: it must not be one of this run's own inputs.
        std::vector<std::string> inputs{args.scene};
        for (const auto& g : scene.groups)
            if (g.spawn == SpawnKind::File) inputs.push_back(g.file);
        std::error_code ec;
        for (const auto& input : inputs)
            if (!input.empty() && std::filesystem::equivalent(trajectory, input, ec))
                throw ConfigError("-o " + trajectory + ": is also an input of this run ('" + input +
                                  "'); writing it would destroy it");
    }
    auto executor = makeExecutorFromArgs(args.engine);
    SimulationOptions options = simulationOptions(args.engine);
    if (resuming) options.resume_from = &resume.checkpoint;
    RunMetrics metrics;
    const auto warn = [&metrics](const std::vector<std::string>& warnings) {
        printWarnings(warnings);
        metrics.warnings.insert(metrics.warnings.end(), warnings.begin(), warnings.end());
    };
    warn(resume.warnings); // a damaged checkpoint slot, and the one taken instead
    std::vector<std::string> warnings;
    checkMemoryLimit(scene, args.engine.max_memory);
    auto sim = Simulation::create(scene, *executor, options, &warnings);
    warn(warnings);
    if (sim->relaxReport().ran && !sim->relaxReport().converged) warn({sim->relaxReport().summary()});
    // --steps wins; else time.steps, or time.duration in steps of the dt just resolved.
    const std::int64_t total_steps = args.steps ? *args.steps : scene.time.stepsFor(sim->dt());
    checkRunLength(total_steps, args.steps ? std::string("--steps") : scene.source + ": time.steps");
    if (resuming) {
        sim->restore(resume.checkpoint);
        if (total_steps < sim->step())
            throw ConfigError("--steps " + std::to_string(total_steps) + ": '" + args.resume + "' is already at step " +
                              std::to_string(sim->step()));
    }

    if (!trajectory.empty()) {
        // The first frame, one at every multiple of output.every, and the last step's.
        const std::int64_t every_frame = scene.output.every;
        const std::int64_t frames = (total_steps - sim->step()) / every_frame + 1 + (total_steps % every_frame != 0);
        std::vector<std::string> space;
        checkTrajectorySpace(trajectory, frames, sim->particleCount(), frameStorage(scene.output), space);
        warn(space);
    }
    // Everything is validated: only now is the output file touched.
    std::unique_ptr<H5mdWriter> writer;
    Snapshot snapshot;
    Checkpoint checkpoint;
    const auto start = std::chrono::steady_clock::now();
    double output_s = 0.0;
    struct stat written {}; // the trajectory's inode: the file this run writes
    auto writeFrame = [&] {
        const auto t0 = std::chrono::steady_clock::now();
        sim->snapshot(snapshot);
        try {
            writer->writeFrame(snapshot);
            sim->checkpoint(checkpoint);
            writer->writeCheckpoint(checkpoint);
        } catch (const IoError& e) {
            const std::string said = e.what();
            if (writer->frameCount() == 0 || said.find("--resume") != std::string::npos) throw;
            // A file system turned read-only, an I/O error: what was flushed before stays a trajectory.
            throw IoError(said + " (step " + std::to_string(sim->step()) + "); the file keeps the frames and the checkpoint "
                          "flushed before, and --resume continues it once the file system can be written");
        }
        // A trajectory deleted (or its folder) while the run writes goes on being written to an
        // unlinked file that nobody can open: stop instead of simulating for nothing (issue 18).
        struct stat now {};
        if (written.st_ino == 0) {
            if (::stat(trajectory.c_str(), &written) != 0) written = {};
        } else if (::stat(trajectory.c_str(), &now) != 0 || now.st_ino != written.st_ino || now.st_dev != written.st_dev) {
            throw IoError("'" + trajectory + "' was removed or replaced while this run wrote it (step " +
                          std::to_string(sim->step()) + "): stopping, as nothing written to it can be read");
        }
        output_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    if (!trajectory.empty()) {
        if (resuming) {
            writer = H5mdWriter::openForResume(trajectory);
        } else {
            bool made = false;
            try {
                writer = H5mdWriter::create(trajectory, runParameters(scene, *sim, *executor), sim->constants());
                made = true;
                writeFrame();
            } catch (const IoError& e) {
                // A disk full before the first frame: no file without a frame passes for a trajectory.
                // create() removes what it made; a file it could not open (not ours) is left alone.
                std::error_code removed;
                if (made) {
                    writer.reset();
                    std::filesystem::remove(trajectory, removed);
                }
                std::error_code ignored;
                if (!std::filesystem::exists(trajectory, ignored))
                    throw IoError(std::string(e.what()) + "; no trajectory written: nothing is left under '" + trajectory + "'");
                if (!made) throw;
                throw IoError(std::string(e.what()) + "; no trajectory written: '" + trajectory +
                              "' holds no frame, and removing it failed (" + removed.message() + ")");
            }
        }
    }
    // --metrics: the record a sweep run keeps (sweep/final_metrics.hpp), with the run's own fields.
    const Observables first = args.metrics.empty() ? Observables{} : sim->observables();
    double peak_overlap = first.max_overlap;
    const auto writeMetrics = [&](const std::string& status, int exit_code, const std::string& message, double wall) {
        if (args.metrics.empty()) return;
        metrics.status = status;
        metrics.exit_code = exit_code;
        metrics.message = message;
        metrics.scene_file = resuming ? args.resume : args.scene;
        metrics.scene_toml = sceneToToml(scene);
        metrics.backend = std::string(executor->name());
        metrics.threads = executor->concurrency();
        metrics.dt = sim->dt();
        metrics.last_step = sim->step();
        metrics.target_step = total_steps;
        metrics.trajectory = trajectory;
        metrics.frames = writer ? writer->frameCount() : 0;
        metrics.wall_s = wall;
        metrics.phases = phaseRows(sim->phaseTimes(), wall, output_s);
        metrics.build = programBuildInfo();
        writeRunMetrics(args.metrics, metrics);
    };

    installStopHandlers();
    const std::int64_t first_step = sim->step();
    const std::int64_t every = scene.output.every;
    metrics.first_step = first_step;
    ProgressBar progress("run", total_steps - first_step, !args.quiet && stderrIsTerminal());
    ProgressLog progress_log(progress_every, first_step, total_steps, !args.quiet && !stderrIsTerminal());
    std::int64_t last_frame_step = sim->step();
    try {
        while (sim->step() < total_steps && !stopRequested()) {
            // Advance to the next frame, in blocks short enough to notice Ctrl-C and redraw.
            const std::int64_t next_frame = (sim->step() / every + 1) * every;
            const std::int64_t target = std::min({total_steps, next_frame, sim->step() + 256});
            sim->advance(target - sim->step());
            warn(sim->takeWarnings());
            progress.update(sim->step() - first_step);
            progress_log.update(*sim);
            if (writer && sim->step() % every == 0) {
                writeFrame();
                last_frame_step = sim->step();
            }
            if (!args.metrics.empty() && sim->step() % every == 0) {
                const double overlap = writer ? snapshot.observables.max_overlap : sim->observables().max_overlap;
                peak_overlap = std::max(peak_overlap, overlap);
            }
        }
    } catch (const SimulationError& e) {
        progress.finish();
        warn(sim->takeWarnings());
        if (writer) {
            // Write the last good state: back to the last checkpoint, forward to the step before.
            sim->restore(checkpoint);
            sim->advance(e.step() - 1 - sim->step());
            if (sim->step() > last_frame_step) writeFrame();
            writer->close();
            fmt::print(stderr, "particles: the trajectory '{}' ends with the last good frame, step {}\n", trajectory,
                       sim->step());
        }
        metrics.metrics["unstable_step"] = sweep::numberText(e.step());
        metrics.metrics["unstable_particle"] = sweep::numberText(e.particleId());
        metrics.metrics["steps"] = sweep::numberText(e.step());
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        writeMetrics("unstable", 3, e.what(), wall);
        throw;
    }
    progress.finish();
    if (writer && sim->step() != last_frame_step) writeFrame();
    const std::int64_t frames = writer ? writer->frameCount() : 0;
    if (writer) writer->close();
    if (writer && scene.output.xdmf) {
        // output.xdmf: the sidecar names the frames stored, so it is written once they all are.
        writeXdmf(*TrajectoryFrames::open(trajectory), xdmfSidecarPath(trajectory));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    sim->snapshot(snapshot);
    metrics.state_hash = stateHash(snapshot);
    if (!args.quiet)
        printSummary(*sim, *executor, sim->step() - first_step, wall, output_s, trajectory, frames, metrics.state_hash);
    if (!args.quiet && writer && scene.output.xdmf) fmt::print("xdmf: {}\n", xdmfSidecarPath(trajectory));
    if (!args.metrics.empty()) {
        sweep::RunRecord record;
        sweep::finalMetrics(*sim, first, peak_overlap, wall, sim->step() - first_step, record);
        metrics.metrics = record.metrics;
        metrics.metrics["warnings"] = sweep::numberText(static_cast<std::int64_t>(metrics.warnings.size()));
        metrics.metrics["particles"] = sweep::numberText(static_cast<std::int64_t>(sim->particleCount()));
        metrics.metrics["steps"] = sweep::numberText(sim->step());
        metrics.metrics["dt"] = sweep::numberText(sim->dt());
    }
    if (stopRequested()) {
        writeMetrics("stopped", 128 + stopSignal(), fmt::format("stopped by signal {}", stopSignal()), wall);
        fmt::print(stderr, "particles: stopped by signal {} at step {}{}\n", stopSignal(), sim->step(),
                   writer ? "; continue with: particles run --resume " + trajectory + " --steps " + std::to_string(total_steps)
                          : "");
        return 128 + stopSignal();
    }
    writeMetrics("ok", 0, "", wall);
    return 0;
}

} // namespace particles::app
