// `particles sweep`: not written yet (see the open issue). Registers nothing, so --help does not
// list a command that does not work.
#include "commands.hpp"

namespace particles::app {

Subcommand addSweepCommand(CLI::App&) { return {}; }

} // namespace particles::app
