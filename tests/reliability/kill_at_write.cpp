// A test helper preloaded into `particles` (LD_PRELOAD): SIGKILLs the process at its
// KILL_AT_WRITE-th pwrite() (counted from 1), before that write is made. HDF5's sec2 driver writes
// every block with pwrite(), so a kill lands at an exact point of a flush, the same point on every
// machine, where a timed kill lands there only by chance (kill_points_test.cpp).

#include <dlfcn.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>

namespace {

using Pwrite = ssize_t (*)(int, const void*, size_t, off_t);

std::atomic<long> g_writes{0};

long killAt() {
    const char* value = std::getenv("KILL_AT_WRITE");
    return value != nullptr ? std::atol(value) : -1;
}

} // namespace

extern "C" ssize_t pwrite(int fd, const void* data, size_t size, off_t offset) {
    static const long kill_at = killAt();
    static const auto real = reinterpret_cast<Pwrite>(::dlsym(RTLD_NEXT, "pwrite"));
    if (++g_writes == kill_at) ::kill(::getpid(), SIGKILL);
    return real(fd, data, size, offset);
}
