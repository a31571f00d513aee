#pragma once
// "Did you mean" for the command line: an unknown option gets the closest one the (sub)command
// has, as an unknown scene key gets the closest key (docs/design.md, exit status 2).

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace particles::app {

/// For every argument that looks like an option ("-x", "--name", "--name=value") and that
/// `command` does not know, "did you mean --closest?" when one is within two edits (or a third
/// of its length), in argument order.
std::vector<std::string> optionSuggestions(const CLI::App& command, int argc, const char* const* argv);

} // namespace particles::app
