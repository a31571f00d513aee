#pragma once
// The sweep's child processes: posix_spawn of this same binary, output to a log file, in a
// process group of its own (so a Ctrl-C at the terminal reaches only the sweep, which then stops
// its runs once, cleanly), and a non-blocking wait.

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace particles::app::sweep {

/// The path of the running executable (/proc/self/exe resolved). Throws IoError.
std::string selfExecutable();

/// Starts `argv[0]` with `argv`, stdin from /dev/null, stdout and stderr to `log_path`
/// (truncated). Throws IoError when it cannot start.
pid_t spawnChild(const std::vector<std::string>& argv, const std::string& log_path);

/// How a child ended.
struct ChildExit {
    int code = 0;       ///< exit status, or 128 + signal
    int signal = 0;     ///< the signal that killed it, 0 if it exited
};
/// nullopt while the child runs; its exit once it has ended (reaped).
std::optional<ChildExit> pollChild(pid_t pid);

/// Blocks SIGCHLD in this thread so that waitForChild() can wait for it (call once, before the
/// first spawnChild; the children get an empty signal mask).
void blockChildSignal();
/// Returns when a child may have ended, a signal handler ran (Ctrl-C), or after `timeout_ms`.
void waitForChild(int timeout_ms);

/// The sweep's own SIGINT/SIGTERM handling (the parent's; a worker uses terminal.hpp's, as `run`
/// does). `run`'s handler kills the process at the second signal; for the sweep that was a race:
/// `timeout -s INT` signals the sweep twice (the process, then its process group), as does a
/// second Ctrl-C, and when the second was handled apart from the first the sweep died before it
/// wrote the final summary.csv or said it was stopped: a run reported done on stdout could be
/// `pending` in the file. These handlers only count: the first signal stops the sweep (its runs
/// get SIGTERM), a second one hurries it (its runs get SIGKILL), and the sweep always writes the
/// summary and says why it stopped. Install before anything that a Ctrl-C should interrupt.
void installSweepStopHandlers();
/// The first stop signal received (SIGINT or SIGTERM), 0 while none.
int sweepStopSignal();
/// How many stop signals have been received.
int sweepStopCount();

/// Number of CPUs this process may use: SLURM_CPUS_PER_TASK when Slurm sets it, else the
/// affinity mask (a container's or a batch system's limit), else the hardware.
int usableCpus();

} // namespace particles::app::sweep
