// particles: the command line. Subcommands register themselves from their own files; exit codes
// (docs/design.md): 0 done, 2 bad usage or scene, 3 the simulation went unstable, 1 anything else.

#include <cstdio>
#include <cstdlib>
#include <new>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "bash_completion.hpp"
#include "build_info.hpp"
#include "commands.hpp"
#include "option_suggestions.hpp"
#include "particles/particles.hpp"

namespace particles::app {

void addEngineOptions(CLI::App* cmd, EngineArgs& engine) {
    std::string backends;
    for (const auto& b : availableBackends()) backends += (backends.empty() ? "" : "|") + b;
    cmd->add_option("--backend", engine.backend, "parallel backend: " + backends + " (default: " + availableBackends().front() + ")");
    cmd->add_option("--threads", engine.threads, "worker threads (0 = all cores)");
    cmd->add_option("--set", engine.sets, "override a scene value: KEY=VALUE, e.g. contacts.stiffness=2e5 (repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_flag("--force", engine.force, "run even with a dt above the stable limit (with a warning)");
    cmd->add_option("--reorder-every", engine.reorder_every, "steps between sorting the arrays by grid cell (0 = never)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--grain", engine.grain,
                    "scenes of fewer disks run on one thread, where more are slower (0 = always --threads)")
        ->capture_default_str();
    cmd->add_option("--max-memory", engine.max_memory,
                    "refuse a scene whose memory estimate exceeds SIZE (512M, 4G; default: the memory available now)");
}

Subcommand addRunCommand(CLI::App& app) {
    auto args = std::make_shared<RunArgs>();
    auto* cmd = app.add_subcommand("run", "simulate a scene; write an H5MD trajectory; print a summary");
    cmd->add_option("scene", args->scene, "scene file (TOML); optional with --resume");
    addEngineOptions(cmd, args->engine);
    cmd->add_option("--steps", args->steps, "total steps (default: time.steps of the scene)");
    cmd->add_option("-o,--output", args->output, "trajectory file (H5MD); default: output.trajectory");
    cmd->add_option("--every", args->every, "steps between frames (default: output.every)");
    cmd->add_option("--resume", args->resume, "continue the run stored in this trajectory, bit for bit");
    cmd->add_flag("-q,--quiet", args->quiet, "no summary, no progress bar or progress lines");
    cmd->add_option("--metrics", args->metrics, "write the end-of-run record as JSON (docs/run.md)");
    cmd->add_option("--progress-every", args->progress_every,
                    "when stderr is not a terminal: a progress line every N seconds (30s) or K % of the steps (10%)")
        ->capture_default_str();
    return {cmd, [args] { return runCommand(*args); }};
}

Subcommand addInfoCommand(CLI::App& app) {
    auto args = std::make_shared<InfoArgs>();
    auto* cmd = app.add_subcommand("info", "the resolved scene, the effects pipeline, time-step stability, memory");
    cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
    addEngineOptions(cmd, args->engine);
    return {cmd, [args] { return infoCommand(*args); }};
}

} // namespace particles::app

int main(int argc, char** argv) {
    using namespace particles;
    using namespace particles::app;
    CLI::App app{"particles: parallel 2D disk simulations (spring-dashpot contacts on a striped grid)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", [] { return versionText(); },
                         "the version and the build: commit, compiler, backends, libraries");

    const std::vector<Subcommand> subcommands = {
        addRunCommand(app), addInfoCommand(app), addRenderCommand(app), addSweepCommand(app), addScaleCommand(app),
        addAccuracyCommand(app), addExportCommand(app),
    };

    // Hidden: the build writes the installed bash completion with it (apps/bash_completion.hpp).
    app.add_flag_callback("--bash-completion", [&app] { throw CLI::CallForVersion(bashCompletion(app), 0); })
        ->group("");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        const auto chosen = app.get_subcommands();
        for (const auto& hint : optionSuggestions(chosen.empty() ? app : *chosen.back(), argc, argv))
            fmt::print(stderr, "particles: {}\n", hint);
        return 2;
    }

    try {
        for (const auto& sub : subcommands)
            if (sub.command && *sub.command) return sub.run();
    } catch (const ConfigError& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        return 2;
    } catch (const SimulationError& e) {
        fmt::print(stderr, "particles: unstable: {}\n", e.what());
        return 3;
    } catch (const IoError& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        // No exit handlers: HDF5 1.10.8's own (H5_term_library) crashes on a file whose close
        // failed (a write error: full disk, EFBIG), turning exit 1 into a SIGSEGV (issue 18).
        std::fflush(nullptr);
        std::_Exit(1);
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "particles: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        return 1;
    }
    return 1;
}
