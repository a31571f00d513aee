// `particles info`: the resolved scene, the pipeline, the time step and its margin, memory.

#include <cmath>

#include <fmt/core.h>

#include "commands.hpp"
#include "engine_setup.hpp"

namespace particles::app {

int infoCommand(const InfoArgs& args) {
    const Scene scene = loadScene(args.scene, args.engine.sets);
    auto executor = makeExecutorFromArgs(args.engine);
    std::vector<std::string> warnings;
    auto sim = Simulation::create(scene, *executor, simulationOptions(args.engine), &warnings);
    printWarnings(warnings);

    fmt::print("# resolved scene ({})\n{}\n", args.scene, sceneToToml(scene));
    fmt::print("\n# pipeline (only the effects the scene names)\n");
    for (const auto& line : sim->pipeline()) fmt::print("  {}\n", line);

    const auto& ts = sim->timeStepInfo();
    fmt::print("\n# time step (docs/numerics.md §1)\n");
    fmt::print("  dt                 {:.6g} s ({})\n", ts.dt, ts.dt_auto ? "auto: min(t_c/50, 0.3 dt_crit)" : "set in the scene");
    if (ts.contact_time > 0) {
        fmt::print("  contact time t_c   {:.6g} s ({}, lightest mass {:.6g})\n", ts.contact_time, ts.governing, ts.mass_min);
        fmt::print("  steps per contact  {:.4g}\n", ts.steps_per_contact);
        fmt::print("  dt_crit (pile)     {:.6g} s; dt/dt_crit = {:.3f} (auto stays <= 0.3)\n", ts.dt_critical,
                   ts.dt / ts.dt_critical);
        fmt::print("  design speed       {:.6g} m/s (overlap 1 % of the smallest radius: 0.01·r_min·omega0, docs/numerics.md H5)\n",
                   ts.design_speed);
        fmt::print("  warning speed      {:.6g} m/s (overlap {:.3g} % = contacts.overlap_warning; the run warns)\n",
                   ts.warning_speed, 100.0 * scene.contacts.overlap_warning);
        fmt::print("  pass-through speed {:.6g} m/s (overlap = r_min: faster disks may pass through)\n",
                   ts.design_speed * 100.0);
    } else {
        fmt::print("  no contacts or walls: no stability limit from springs\n");
    }
    fmt::print("  steps              {} (t = {:.6g} s)\n", scene.time.steps, scene.time.steps * ts.dt);
    if (sim->relaxReport().ran) fmt::print("  {}\n", sim->relaxReport().summary());

    const auto grid = sim->gridInfo();
    if (grid.stripes > 0) {
        fmt::print("\n# grid\n  {} x {} cells of {:.6g}; {} stripes of {} columns along {} ({} per colour)\n", grid.cells_x,
                   grid.cells_y, grid.cell_size, grid.stripes, grid.stripe_width, grid.stripe_axis, (grid.stripes + 1) / 2);
    }
    const double bytes = static_cast<double>(sim->memoryBytes());
    fmt::print("\n# memory\n  {} particles, {:.1f} MiB engine state ({:.1f} bytes per particle)\n", sim->particleCount(),
               bytes / 1048576.0, bytes / static_cast<double>(sim->particleCount()));
    return 0;
}

} // namespace particles::app
