#pragma once
// One sweep process per folder (issue 18): two sweeps resuming the same DIR at once would run the
// same runs twice and write summary.csv over each other. The lock is an flock() on the folder
// itself (no file added to it), held while the process lives: the kernel drops it when the
// process ends, however it ends. Shards of one sweep (Slurm array tasks, --shard I/N with N > 1)
// share a folder by design and take no lock.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "particles/errors.hpp"

namespace particles::app::sweep {

/// Takes the lock of `dir` for the rest of the process; ConfigError (exit 2) when another
/// process holds it.
inline void lockSweepFolder(const std::filesystem::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) throw IoError("cannot open the folder '" + dir.string() + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return; // kept open: the lock lasts as long as the process
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK)
        throw ConfigError("-o " + dir.string() + ": another sweep is running in this folder; wait for it to end, "
                          "or stop it and add --resume");
    if (error != ENOSYS && error != ENOLCK && error != EOPNOTSUPP)
        throw IoError("cannot lock the folder '" + dir.string() + "': " + std::strerror(error));
}

} // namespace particles::app::sweep
