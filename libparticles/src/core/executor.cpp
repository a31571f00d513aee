#include <algorithm>
#include <string>
#include <thread>

#include "exec/backends.hpp"
#include "particles/errors.hpp"

namespace particles {

std::vector<std::string> availableBackends() {
    std::vector<std::string> names;
#ifdef PARTICLES_HAVE_TBB
    names.emplace_back("tbb");
#endif
#ifdef PARTICLES_HAVE_OPENMP
    names.emplace_back("openmp");
#endif
#ifdef PARTICLES_HAVE_STD_THREADS
    names.emplace_back("threads");
#endif
    names.emplace_back("serial");
    return names;
}

std::unique_ptr<Executor> makeExecutor(std::string_view backend, int threads) {
    if (threads < 0) throw ConfigError("--threads: must be >= 0 (0 = all cores), got " + std::to_string(threads));
    // Oversubscription is allowed (the scaling tool flags it), but not so far that creating the
    // threads fails and takes the process down.
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int max_threads = std::max(256, 8 * cores);
    if (threads > max_threads)
        throw ConfigError("--threads " + std::to_string(threads) + ": at most " + std::to_string(max_threads) +
                          " on this machine (" + std::to_string(cores) + " cores)");
    if (backend == "serial") {
        if (threads > 1)
            throw ConfigError("--threads " + std::to_string(threads) + ": the serial backend runs one thread");
        return detail::makeSerialExecutor();
    }
#ifdef PARTICLES_HAVE_TBB
    if (backend == "tbb") return detail::makeTbbExecutor(threads);
#endif
#ifdef PARTICLES_HAVE_OPENMP
    if (backend == "openmp") return detail::makeOpenMpExecutor(threads);
#endif
#ifdef PARTICLES_HAVE_STD_THREADS
    if (backend == "threads") return detail::makeStdThreadExecutor(threads);
#endif
    std::string list;
    for (const auto& name : availableBackends()) list += (list.empty() ? "" : ", ") + name;
    throw ConfigError("--backend '" + std::string(backend) + "': not available in this build (have: " + list + ")");
}

} // namespace particles
