#pragma once
// The subcommands of `particles`. Each returns the process exit status (docs/design.md): 0 done,
// 2 bad usage or scene, 3 the simulation went unstable, 1 anything else. Errors are thrown as
// particles::ConfigError / SimulationError / IoError and mapped to those codes in main.cpp.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "particles/simulation.hpp"

namespace CLI {
class App;
}

namespace particles::app {

/// A registered subcommand: main() runs `run` when `command` was chosen on the command line.
/// Each subcommand's file registers its own options (add*Command), so adding one touches
/// main.cpp in one line.
struct Subcommand {
    CLI::App* command = nullptr;
    std::function<int()> run;
};

struct EngineArgs {
    std::string backend;              ///< empty = the first available
    int threads = 0;                  ///< 0 = all cores
    std::vector<std::string> sets;    ///< --set KEY=VALUE
    bool force = false;               ///< accept an unstable dt
    int reorder_every = 16;
    /// --grain: scenes of fewer disks run every phase on one thread (SimulationOptions::parallel_grain).
    std::size_t grain = kParallelGrain;
    std::string max_memory;           ///< --max-memory SIZE: refuse scenes estimated larger ("": available memory)
};

struct RunArgs {
    std::string scene;
    EngineArgs engine;
    std::optional<std::int64_t> steps;
    std::optional<std::int64_t> every;
    std::string output;
    std::string resume;
    bool quiet = false;
    std::string metrics;                 ///< --metrics FILE.json: the end-of-run record
    std::string progress_every = "10%";  ///< --progress-every: seconds ("30s") or percent ("10%")
};
int runCommand(const RunArgs& args);

struct InfoArgs {
    std::string scene;
    EngineArgs engine;
};
int infoCommand(const InfoArgs& args);

/// --backend, --threads, --set, --force, --reorder-every: the options of every command that
/// builds a simulation.
void addEngineOptions(CLI::App* command, EngineArgs& engine);

Subcommand addRunCommand(CLI::App& app);
Subcommand addInfoCommand(CLI::App& app);
Subcommand addRenderCommand(CLI::App& app);
Subcommand addSweepCommand(CLI::App& app);
Subcommand addScaleCommand(CLI::App& app);
Subcommand addAccuracyCommand(CLI::App& app);
Subcommand addExportCommand(CLI::App& app);

} // namespace particles::app
