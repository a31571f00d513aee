#include "sweep/sweep_worker.hpp"

#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <new>
#include <vector>

#include <fmt/core.h>

#include "build_info.hpp"
#include "engine_setup.hpp"
#include "particles/h5md.hpp"
#include "sweep/final_metrics.hpp"
#include "starting_frame.hpp"
#include "sweep/run_record.hpp"
#include "terminal.hpp"

namespace particles::app::sweep {

namespace {

namespace fs = std::filesystem;

std::string oneLine(std::string text) {
    std::replace(text.begin(), text.end(), '\n', ' ');
    return text;
}

} // namespace

int runWorker(const WorkerArgs& args) {
    // A sweep killed without the chance to stop its runs (SIGKILL, a crash) must not leave them
    // running on: they would race a --resume that redoes them.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (args.parent != 0 && ::getppid() != static_cast<pid_t>(args.parent)) return 128 + SIGTERM;
    installStopHandlers();

    const fs::path dir(args.run_dir);
    const std::string metrics_path = (dir / "metrics.json").string();
    RunRecord record;
    record.run = dir.filename().string();
    record.backend = args.backend;
    record.threads = args.threads;
    // Every warning goes to the log as `particles run` prints it, and is counted; the first is
    // an ok run's message, so a sweep shows that something went wrong without opening the logs.
    std::int64_t warning_count = 0;
    std::string first_warning;
    const auto warn = [&](const std::vector<std::string>& warnings) {
        for (const auto& w : warnings) {
            fmt::print(stderr, "particles: warning: {}\n", w);
            if (warning_count++ == 0) first_warning = oneLine(w);
        }
    };
    const auto fail = [&](const char* status, int code, const std::string& message) {
        record.metrics["warnings"] = numberText(warning_count);
        record.status = status;
        record.exit_code = code;
        record.message = oneLine(message);
        fmt::print(stderr, "particles sweep: run {}: {}: {}\n", record.run, status, record.message);
        writeRecord(metrics_path, record);
        return code;
    };

    std::unique_ptr<Executor> executor;
    std::unique_ptr<Simulation> sim;
    Scene scene;
    std::int64_t total_steps = 0;
    try {
        scene = loadScene((dir / "scene.toml").string());
        executor = makeExecutor(args.backend, args.threads);
        SimulationOptions options;
        options.force_dt = args.force;
        options.reorder_every = args.reorder_every;
        options.parallel_grain = kParallelGrain; // as `particles run` (docs/run.md, --grain)
        options.frame_loader = [](const std::string& path, FrameFileFormat format) { return loadStartingFrame(path, format); };
        std::vector<std::string> warnings;
        sim = Simulation::create(scene, *executor, options, &warnings);
        warn(warnings);
        if (sim->relaxReport().ran && !sim->relaxReport().converged) warn({sim->relaxReport().summary()});
        record.metrics["dt"] = numberText(sim->dt());
        // The run's length is known only now: a time.duration needs the step.
        total_steps = scene.time.stepsFor(sim->dt());
    } catch (const ConfigError& e) {
        return fail("error", 2, e.what());
    } catch (const std::bad_alloc&) {
        return fail("error", 1, "out of memory");
    } catch (const std::exception& e) {
        return fail("error", 1, e.what());
    }

    const std::int64_t every = std::max<std::int64_t>(scene.output.every, 1);
    const std::size_t n = sim->particleCount();
    record.metrics["particles"] = numberText(static_cast<std::int64_t>(n));

    std::unique_ptr<H5mdWriter> writer;
    Snapshot snapshot;
    Checkpoint checkpoint;
    std::int64_t last_frame_step = sim->step();
    const auto writeFrame = [&] {
        sim->snapshot(snapshot);
        writer->writeFrame(snapshot);
        sim->checkpoint(checkpoint);
        writer->writeCheckpoint(checkpoint);
        last_frame_step = sim->step();
    };

    const auto start = std::chrono::steady_clock::now();
    const Observables first = sim->observables();
    double peak_overlap = first.max_overlap;
    try {
        if (args.trajectory) {
            writer = H5mdWriter::create((dir / "trajectory.h5").string(), runParameters(scene, *sim, *executor),
                                        sim->constants());
            writeFrame();
        }
        while (sim->step() < total_steps && !stopRequested()) {
            const std::int64_t next_frame = (sim->step() / every + 1) * every;
            sim->advance(std::min({total_steps, next_frame, sim->step() + 256}) - sim->step());
            warn(sim->takeWarnings());
            if (sim->step() % every == 0) {
                peak_overlap = std::max(peak_overlap, sim->observables().max_overlap);
                if (writer) writeFrame();
            }
        }
        if (writer && sim->step() != last_frame_step) writeFrame();
        if (writer) writer->close();
    } catch (const SimulationError& e) {
        warn(sim->takeWarnings());
        record.metrics["steps"] = numberText(e.step());
        record.metrics["unstable_step"] = numberText(e.step());
        record.metrics["unstable_particle"] = numberText(e.particleId());
        if (writer) {
            try {
                // The trajectory ends with the last good state, as `particles run` leaves it.
                sim->restore(checkpoint);
                sim->advance(e.step() - 1 - sim->step());
                if (sim->step() > last_frame_step) writeFrame();
                writer->close();
            } catch (const std::exception&) {
                // The record below says what matters; the trajectory stays as far as it got.
            }
        }
        return fail("unstable", 3, e.what());
    } catch (const ConfigError& e) {
        return fail("error", 2, e.what());
    } catch (const std::bad_alloc&) {
        return fail("error", 1, "out of memory");
    } catch (const std::exception& e) {
        return fail("error", 1, e.what());
    }
    if (stopRequested()) {
        fmt::print(stderr, "particles sweep: run {}: stopped by signal {} at step {}\n", record.run, stopSignal(),
                   sim->step());
        return 128 + stopSignal();
    }

    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    record.metrics["steps"] = numberText(sim->step());
    finalMetrics(*sim, first, peak_overlap, wall, sim->step(), record);
    record.metrics["warnings"] = numberText(warning_count);
    record.message = first_warning;
    record.status = "ok";
    record.exit_code = 0;
    fmt::print("particles sweep: run {}: ok, {} particles, {} steps, {:.3f} s, {} warning{}\n", record.run, n, sim->step(),
               wall, warning_count, warning_count == 1 ? "" : "s");
    writeRecord(metrics_path, record);
    return 0;
}

} // namespace particles::app::sweep
