#pragma once
// One run of a sweep, in its own process: `particles sweep --worker RUNDIR` (hidden from --help;
// the sweep starts it as a child of the same binary, so that whatever a run does — go unstable,
// throw, run out of memory, crash — it cannot take the sweep down).
//
// The worker reads RUNDIR/scene.toml (the resolved scene the sweep wrote, every override applied,
// time.steps or time.duration the run's length: TimeSettings::stepsFor of the run's dt), simulates
// it with the library, samples the observables every output.every steps, prints every warning
// to its log and counts them, and writes RUNDIR/metrics.json last (run_record.hpp): status ok (exit 0),
// unstable (exit 3) or error (exit 2 for a scene the engine refuses, 1 otherwise). With
// `trajectory` it writes RUNDIR/trajectory.h5 as `particles run` would. Stopped by SIGINT/SIGTERM
// it exits 130/143 at the next block of steps and writes no metrics.json: the run is unfinished
// and --resume redoes it. It asks the kernel for SIGTERM when its parent dies (PR_SET_PDEATHSIG),
// so a sweep killed with SIGKILL leaves no run going on behind it.

#include <string>

namespace particles::app::sweep {

struct WorkerArgs {
    std::string run_dir;
    std::string backend = "serial";
    int threads = 1;
    bool force = false;        ///< accept a dt above the stable limit
    int reorder_every = 16;
    bool trajectory = false;   ///< write RUNDIR/trajectory.h5
    long parent = 0;           ///< the sweep's pid: exit at once if it is already gone
};

int runWorker(const WorkerArgs& args);

} // namespace particles::app::sweep
