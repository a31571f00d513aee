#pragma once
// Runs the `particles` binary as a child process for the reliability tests: its exit status or
// signal, stdout, stderr, and its peak resident memory (getrusage of the child, through wait4).

#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace particles::test {

/// How a child ended.
struct ChildResult {
    int status = -1;          ///< exit status, or -1 when a signal ended it
    int signal = 0;           ///< the signal that ended it, or 0
    long peak_rss_kib = 0;    ///< ru_maxrss of the child
    std::string out, err;     ///< what it wrote
};

inline std::string fileText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

/// Starts `particles ARGS…` with stdout and stderr into `log_base`.out/.err; returns its pid.
inline pid_t startParticles(const std::vector<std::string>& args, const std::string& log_base) {
    std::vector<std::string> argv_text{PARTICLES_BINARY};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, (log_base + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (log_base + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // SIGINT and SIGTERM at their defaults in the child: a test run from a background shell job
    // inherits them ignored, and a signal sent before the program's handlers exist would then be
    // lost instead of ending it.
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    posix_spawnattr_setsigdefault(&attributes, &defaults);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
    pid_t pid = -1;
    if (posix_spawn(&pid, PARTICLES_BINARY, &actions, &attributes, argv.data(), environ) != 0) pid = -1;
    posix_spawnattr_destroy(&attributes);
    posix_spawn_file_actions_destroy(&actions);
    return pid;
}

/// Waits for `pid` started by startParticles(`log_base`).
inline ChildResult waitParticles(pid_t pid, const std::string& log_base) {
    ChildResult result;
    int raw = 0;
    struct rusage usage {};
    if (pid > 0 && ::wait4(pid, &raw, 0, &usage) == pid) {
        if (WIFEXITED(raw)) result.status = WEXITSTATUS(raw);
        if (WIFSIGNALED(raw)) result.signal = WTERMSIG(raw);
        result.peak_rss_kib = usage.ru_maxrss;
    }
    result.out = fileText(log_base + ".out");
    result.err = fileText(log_base + ".err");
    return result;
}

/// Runs `particles ARGS…` to its end.
inline ChildResult runParticles(const std::vector<std::string>& args, const std::string& log_base) {
    return waitParticles(startParticles(args, log_base), log_base);
}

} // namespace particles::test
