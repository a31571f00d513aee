#pragma once
// The bash completion of `particles`, generated from the command line itself (CLI11's options
// of each subcommand) and the scene schema (sceneKeys(): what `--set` completes), so it cannot
// drift from the program. The build writes it with the hidden `particles --bash-completion`
// and installs it into share/bash-completion/completions/particles (cmake/install.cmake).

#include <string>

namespace CLI {
class App;
}

namespace particles::app {

std::string bashCompletion(const CLI::App& app);

} // namespace particles::app
