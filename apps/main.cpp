// particles: the command line. Subcommands in their own files; exit codes (DESIGN.md):
// 0 done, 2 bad usage or scene, 3 the simulation went unstable, 1 anything else.

#include <cstdio>
#include <new>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "commands.hpp"
#include "particles/particles.hpp"

namespace {

using namespace particles;
using namespace particles::app;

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
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"particles: parallel 2D disk simulations (spring-dashpot contacts on a striped grid)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string(kVersion));

    RunArgs run;
    auto* run_cmd = app.add_subcommand("run", "simulate a scene; write an H5MD trajectory; print a summary");
    run_cmd->add_option("scene", run.scene, "scene file (TOML); optional with --resume");
    addEngineOptions(run_cmd, run.engine);
    run_cmd->add_option("--steps", run.steps, "total steps (default: time.steps of the scene)");
    run_cmd->add_option("-o,--output", run.output, "trajectory file (H5MD); default: output.trajectory");
    run_cmd->add_option("--every", run.every, "steps between frames (default: output.every)");
    run_cmd->add_option("--resume", run.resume, "continue the run stored in this trajectory, bit for bit");
    run_cmd->add_flag("-q,--quiet", run.quiet, "no summary, no progress bar");

    InfoArgs info;
    auto* info_cmd = app.add_subcommand("info", "the resolved scene, the effects pipeline, time-step stability, memory");
    info_cmd->add_option("scene", info.scene, "scene file (TOML)")->required();
    addEngineOptions(info_cmd, info.engine);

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
        return 2;
    }

    try {
        if (*run_cmd) return runCommand(run);
        if (*info_cmd) return infoCommand(info);
    } catch (const ConfigError& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        return 2;
    } catch (const SimulationError& e) {
        fmt::print(stderr, "particles: unstable: {}\n", e.what());
        return 3;
    } catch (const IoError& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "particles: error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        fmt::print(stderr, "particles: error: {}\n", e.what());
        return 1;
    }
    return 1;
}
