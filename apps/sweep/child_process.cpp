#include "sweep/child_process.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <pthread.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "particles/errors.hpp"

extern char** environ;

namespace particles::app::sweep {

std::string selfExecutable() {
    std::error_code ec;
    const auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("cannot find this program's path (/proc/self/exe): " + ec.message());
    return path.string();
}

pid_t spawnChild(const std::vector<std::string>& argv, const std::string& log_path) {
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    // Opened here, not by the spawn: a removed run folder is then named, not taken for a missing binary.
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log < 0) {
        const int error = errno;
        posix_spawn_file_actions_destroy(&actions);
        posix_spawnattr_destroy(&attr);
        throw IoError("cannot write '" + log_path + "': " + std::strerror(error));
    }
    posix_spawn_file_actions_adddup2(&actions, log, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, log, STDERR_FILENO);
    // Its own process group; default handlers and an empty mask, whatever the sweep installed.
    sigset_t defaults, empty;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGPIPE);
    sigemptyset(&empty);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setsigmask(&attr, &empty);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);

    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv.front().c_str(), &actions, &attr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    ::close(log);
    if (rc != 0) throw IoError("cannot start '" + argv.front() + "': " + std::strerror(rc));
    return pid;
}

std::optional<ChildExit> pollChild(pid_t pid) {
    int status = 0;
    pid_t got = 0;
    do {
        got = ::waitpid(pid, &status, WNOHANG);
    } while (got < 0 && errno == EINTR);
    if (got == 0) return std::nullopt;
    if (got < 0) return ChildExit{1, 0}; // not our child any more: count it as failed
    if (WIFEXITED(status)) return ChildExit{WEXITSTATUS(status), 0};
    if (WIFSIGNALED(status)) return ChildExit{128 + WTERMSIG(status), WTERMSIG(status)};
    return std::nullopt;
}

void blockChildSignal() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGCHLD);
    ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void waitForChild(int timeout_ms) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGCHLD);
    timespec timeout{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1000000L};
    (void)::sigtimedwait(&set, nullptr, &timeout); // SIGCHLD, EINTR (a stop signal) or EAGAIN
}

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_stop_count = 0;

extern "C" void onSweepStopSignal(int signal) {
    if (g_stop_signal == 0) g_stop_signal = signal;
    if (g_stop_count < 1000) g_stop_count = g_stop_count + 1;
}
} // namespace

void installSweepStopHandlers() {
    struct sigaction action {};
    action.sa_handler = onSweepStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART; // never SA_RESETHAND: a second signal must not kill the sweep
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
}
int sweepStopSignal() { return g_stop_signal; }
int sweepStopCount() { return g_stop_count; }

int usableCpus() {
    if (const char* slurm = std::getenv("SLURM_CPUS_PER_TASK")) {
        const int n = std::atoi(slurm);
        if (n > 0) return n;
    }
    cpu_set_t set;
    CPU_ZERO(&set);
    if (::sched_getaffinity(0, sizeof set, &set) == 0) {
        const int n = CPU_COUNT(&set);
        if (n > 0) return n;
    }
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace particles::app::sweep
