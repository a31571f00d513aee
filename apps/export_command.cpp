// `particles export TRAJ.h5 --to FORMAT [-o OUT]`: a trajectory in the files other programs open
// (docs/interop.md). XDMF and the LAMMPS files are written here (particles/export.hpp); GSD by
// Debian's python3-gsd through scripts/export-gsd, the format's reference writer (why: docs/interop.md).
// The trajectory is opened and checked before any output is created; outputs appear whole or not
// at all.

#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "commands.hpp"
#include "particles/errors.hpp"
#include "particles/trajectory_export.hpp"
#include "plot_scripts.hpp"

namespace particles::app {
namespace {

struct ExportArgs {
    std::string input;
    std::string format;
    std::string output;
    std::int64_t frame = -1;
    bool frame_given = false;
};

void writeGsd(const std::string& input, const std::string& output) {
    const auto script = findScript("export-gsd", "PARTICLES_EXPORT_GSD");
    if (script.empty()) throw IoError("export --to gsd: scripts/export-gsd not found (set PARTICLES_EXPORT_GSD)");
    const int status = runShell("/usr/bin/python3 " + shellQuote(script.string()) + " " + shellQuote(input) + " " +
                                shellQuote(output));
    if (status != 0) throw IoError("export --to gsd: '" + output + "' not written (scripts/export-gsd failed)");
}

int exportCommand(const ExportArgs& args) {
    const std::string output = !args.output.empty() ? args.output
                               : args.format == "xdmf" ? xdmfSidecarPath(args.input)
                                                       : std::string();
    if (output.empty()) throw ConfigError("export --to " + args.format + ": give the output file, -o OUT");
    if (args.frame_given && args.format != "lammps-data")
        throw ConfigError("--frame: only --to lammps-data writes one frame");
    std::error_code ec;
    if (std::filesystem::equivalent(args.input, output, ec))
        throw ConfigError("-o " + output + ": is the trajectory being exported");
    const auto trajectory = TrajectoryFrames::open(args.input);
    if (args.format == "xdmf") writeXdmf(*trajectory, output);
    else if (args.format == "lammps-data") writeLammpsData(*trajectory, args.frame, output);
    else if (args.format == "lammps-dump") writeLammpsDump(*trajectory, output);
    else writeGsd(args.input, output);
    const TrajectoryContents& c = trajectory->contents();
    if (args.format == "lammps-data") {
        const std::int64_t k = args.frame < 0 ? c.frames + args.frame : args.frame;
        fmt::print("{}: {} ({} particles, frame {}, step {})\n", args.format, output, c.particles, k,
                   c.steps[static_cast<std::size_t>(k)]);
    } else {
        fmt::print("{}: {} ({} particles, {} frames)\n", args.format, output, c.particles, c.frames);
    }
    return 0;
}

} // namespace

Subcommand addExportCommand(CLI::App& app) {
    auto args = std::make_shared<ExportArgs>();
    auto* cmd = app.add_subcommand("export", "a trajectory as GSD, XDMF, a LAMMPS data file or dump (OVITO, ParaView, LAMMPS)");
    cmd->add_option("trajectory", args->input, "trajectory written by `particles run` (H5MD)")->required();
    cmd->add_option("--to", args->format, "gsd | xdmf | lammps-data | lammps-dump")
        ->required()
        ->check(CLI::IsMember({"gsd", "xdmf", "lammps-data", "lammps-dump"}));
    cmd->add_option("-o,--output", args->output, "output file (xdmf: default TRAJ.xmf beside the trajectory)");
    cmd->add_option("--frame", args->frame, "lammps-data: the frame written, from 0; negative counts from the end (default -1, the last)")
        ->each([args](const std::string&) { args->frame_given = true; });
    return {cmd, [args] { return exportCommand(*args); }};
}

} // namespace particles::app
