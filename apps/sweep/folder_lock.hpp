#pragma once
// One sweep process per folder and shard (issue 18): two sweeps resuming the same DIR at once
// would run the same runs twice and write summary.csv over each other. The lock is an flock()
// on DIR/.sweep-I-of-N.lock, held while the process lives (the kernel drops it when the process
// ends, however it ends), so shards of one sweep (Slurm array tasks) still run side by side.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "particles/errors.hpp"

namespace particles::app::sweep {

/// Takes the lock of shard `index` of `count` in `dir` for the rest of the process; ConfigError
/// (exit 2) when another process holds it.
inline void lockSweepFolder(const std::filesystem::path& dir, int index, int count) {
    const std::string path = (dir / (".sweep-" + std::to_string(index) + "-of-" + std::to_string(count) + ".lock")).string();
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError("cannot create '" + path + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return; // kept open: the lock lasts as long as the process
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK)
        throw ConfigError("-o " + dir.string() + ": another sweep is running in this folder (it holds " + path +
                          "); wait for it to end, or stop it and add --resume");
    if (error != ENOSYS && error != ENOLCK && error != EOPNOTSUPP)
        throw IoError("cannot lock '" + path + "': " + std::strerror(error));
}

} // namespace particles::app::sweep
