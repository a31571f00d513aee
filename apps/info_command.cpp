// `particles info`: the resolved scene, the pipeline, the time step and its margin, memory.
//
// The output is a runnable scene as it is: the resolved scene is TOML (sceneToToml), and every
// line after it is a TOML comment, so `particles info S > resolved.toml; particles run
// resolved.toml` runs what info showed.

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "commands.hpp"
#include "resource_limits.hpp"
#include "engine_setup.hpp"

namespace particles::app {
namespace {

/// Whether `path` is an HDF5 file: its 8-byte signature \x89HDF\r\n\x1a\n at offset 0, or at
/// 512, 1024, 2048, … (a user block before it), as the HDF5 file format specification places it.
bool isHdf5File(const std::string& path) {
    static const char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    for (std::streamoff at = 0; at <= (std::streamoff{1} << 30); at = at == 0 ? 512 : 2 * at) {
        char bytes[8] = {};
        in.seekg(at);
        if (!in.read(bytes, sizeof bytes)) return false;
        if (std::memcmp(bytes, kSignature, sizeof bytes) == 0) return true;
    }
    return false;
}

/// `text` with every line that is not empty or already a comment turned into one ("#" + line).
std::string commented(const std::string& text) {
    std::istringstream in(text);
    std::string out, line;
    while (std::getline(in, line)) out += (line.empty() || line[0] == '#' ? line : "#" + line) + "\n";
    return out;
}

} // namespace

int infoCommand(const InfoArgs& args) {
    if (isHdf5File(args.scene))
        throw ConfigError("'" + args.scene + "' is an HDF5 file (a trajectory?), not a scene: info reads a TOML scene file. " +
                          "The scene a `particles run` stored in it is /parameters/scene (h5dump -d /parameters/scene " +
                          args.scene + "); draw its frames with particles render --from " + args.scene +
                          " --still frame.png; continue the run with particles run --resume " + args.scene);
    const Scene scene = loadScene(args.scene, args.engine.sets);
    auto executor = makeExecutorFromArgs(args.engine);
    std::vector<std::string> warnings;
    checkMemoryLimit(scene, args.engine.max_memory);
    auto sim = Simulation::create(scene, *executor, simulationOptions(args.engine), &warnings);
    printWarnings(warnings);

    // The scene (its own heading comment names the file), then the rest as comments.
    fmt::print("{}\n", sceneToToml(scene));
    std::string rest; // what follows the scene, made comments at the end
    auto print = [&rest](const std::string& text) { rest += text; };
    print("# what info derived from the scene above (comments: this output runs as a scene)\n");
    print("\n# pipeline (only the effects the scene names)\n");
    for (const auto& line : sim->pipeline()) print(fmt::format("  {}\n", line));

    const auto& ts = sim->timeStepInfo();
    print("\n# time step (docs/numerics.md §1)\n");
    print(fmt::format("  dt                 {:.6g} s ({})\n", ts.dt, ts.dt_auto ? "auto: min(t_c/50, 0.3 dt_crit)" : "set in the scene"));
    if (ts.contact_time > 0) {
        print(fmt::format("  contact time t_c   {:.6g} s ({}, lightest mass {:.6g})\n", ts.contact_time, ts.governing, ts.mass_min));
        print(fmt::format("  steps per contact  {:.4g}\n", ts.steps_per_contact));
        print(fmt::format("  dt_crit (pile)     {:.6g} s; dt/dt_crit = {:.3f} (auto stays <= 0.3)\n", ts.dt_critical,
                          ts.dt / ts.dt_critical));
        print(fmt::format("  design speed       {:.6g} m/s (overlap 1 % of the smallest radius: 0.01·r_min·omega0, docs/numerics.md H5)\n",
                          ts.design_speed));
        print(fmt::format("  warning speed      {:.6g} m/s (overlap {:.3g} % = contacts.overlap_warning; the run warns)\n",
                          ts.warning_speed, 100.0 * scene.contacts.overlap_warning));
        print(fmt::format("  pass-through speed {:.6g} m/s (overlap = r_min: faster disks may pass through)\n",
                          ts.design_speed * 100.0));
    } else {
        print("  no contacts or walls: no stability limit from springs\n");
    }
    const std::int64_t steps = scene.time.stepsFor(ts.dt); // time.steps, or time.duration in steps
    print(fmt::format("  steps              {} (t = {:.6g} s)\n", steps, static_cast<double>(steps) * ts.dt));
    if (sim->relaxReport().ran) print(fmt::format("  {}\n", sim->relaxReport().summary()));

    const auto grid = sim->gridInfo();
    if (grid.stripes > 0 && grid.neighbour_list) {
        const double per_disk =
            static_cast<double>(grid.list_entries) / static_cast<double>(std::max<std::size_t>(1, sim->particleCount()));
        print(fmt::format("\n# grid\n  {} x {} cells of {:.6g}, sorted at each build of the neighbour list\n", grid.cells_x,
                          grid.cells_y, grid.cell_size));
        print(fmt::format("  neighbour list: skin {:.6g} m ({}), {} entries ({:.2f} per disk); rebuilt when a disk may have "
                          "moved skin/2\n",
                          grid.skin,
                          scene.contacts.skin_auto ? fmt::format("auto: {:g} of the largest diameter", kAutoSkinDiameters)
                                                   : std::string("contacts.skin"),
                          grid.list_entries, per_disk));
    } else if (grid.stripes > 0) {
        print(fmt::format("\n# grid\n  {} x {} cells of {:.6g}; {} stripes of {} columns along {} ({} per colour)\n", grid.cells_x,
                          grid.cells_y, grid.cell_size, grid.stripes, grid.stripe_width, grid.stripe_axis, (grid.stripes + 1) / 2));
    }
    const double bytes = static_cast<double>(sim->memoryBytes());
    print(fmt::format("\n# memory\n  {} particles, {:.1f} MiB engine state ({:.1f} bytes per particle)\n", sim->particleCount(),
                      bytes / 1048576.0, bytes / static_cast<double>(sim->particleCount())));
    fmt::print("{}", commented(rest));
    return 0;
}

} // namespace particles::app
