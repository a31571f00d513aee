#pragma once
// What `run`, `info` and later subcommands share: executor from the flags, a scene with --set
// applied, and the simulation built with the H5MD frame loader for spawn = "file".

#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "particles/particles.hpp"

namespace particles::app {

std::unique_ptr<Executor> makeExecutorFromArgs(const EngineArgs& args);
SimulationOptions simulationOptions(const EngineArgs& args);
/// Prints warnings to stderr as "particles: warning: …".
void printWarnings(const std::vector<std::string>& warnings);

} // namespace particles::app
