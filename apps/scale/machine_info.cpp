#include "scale/machine_info.hpp"

#include <link.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "particles/particles.hpp"
#include "scale/scale_runner.hpp"

// oneTBB exports this from libtbb; weak, so a build without the tbb backend links too.
extern "C" const char* TBB_runtime_version() __attribute__((weak));

namespace particles::app::scale {

namespace {

std::string trim(std::string s) {
    const auto a = s.find_first_not_of(" \t");
    const auto b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string fallback;
    for (std::string line; std::getline(in, line);) {
        const auto colon = line.find(':');
        if (colon == std::string::npos) continue;
        const std::string key = trim(line.substr(0, colon));
        if (key == "model name") return trim(line.substr(colon + 1));
        if (fallback.empty() && (key == "Hardware" || key == "CPU part" || key == "cpu")) fallback = trim(line.substr(colon + 1));
    }
    return fallback.empty() ? "unknown CPU" : fallback;
}

std::string compiler() {
#if defined(__clang__)
    return std::string("clang++ ") + __clang_version__;
#elif defined(__GNUC__)
    return std::string("g++ ") + __VERSION__;
#else
    return "unknown compiler";
#endif
}

/// The build's flags: the exact CMake flags when the build passes them in, else what the
/// predefined macros tell (optimisation on, NDEBUG, the widest vector ISA enabled).
std::string flags() {
#ifdef PARTICLES_BUILD_FLAGS
    return PARTICLES_BUILD_FLAGS;
#else
    std::string f;
    auto add = [&](const char* s) {
        if (!f.empty()) f += ' ';
        f += s;
    };
#ifdef __OPTIMIZE__
    add("optimized (-O1 or higher)");
#else
    add("-O0");
#endif
#ifdef NDEBUG
    add("-DNDEBUG");
#endif
#if defined(__AVX512F__)
    add("avx512f");
#elif defined(__AVX2__)
    add("avx2");
#elif defined(__AVX__)
    add("avx");
#elif defined(__SSE4_2__)
    add("sse4.2");
#elif defined(__x86_64__)
    add("x86-64 baseline (sse2)");
#elif defined(__aarch64__)
    add("aarch64");
#endif
#ifdef __FAST_MATH__
    add("-ffast-math");
#endif
    return f;
#endif
}

/// File name (links resolved) of the first loaded shared library whose name contains `part`.
std::string loadedLibrary(const char* part) {
    struct Search {
        const char* part;
        std::string found;
    } search{part, {}};
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void* data) {
            auto* s = static_cast<Search*>(data);
            if (!info->dlpi_name || !*info->dlpi_name) return 0;
            const std::string name = info->dlpi_name;
            if (std::filesystem::path(name).filename().string().find(s->part) == std::string::npos) return 0;
            char resolved[PATH_MAX];
            s->found = ::realpath(name.c_str(), resolved) ? std::filesystem::path(resolved).filename().string()
                                                          : std::filesystem::path(name).filename().string();
            return 1;
        },
        &search);
    return search.found;
}

bool compiled(const std::string& backend) {
    for (const auto& b : availableBackends())
        if (b == backend) return true;
    return false;
}

} // namespace

MachineInfo machineInfo() {
    MachineInfo m;
    m.cpu = cpuModel();
    m.cores = availableCores();
    m.online = static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
    m.compiler = compiler();
    m.flags = flags();
    if (compiled("tbb")) {
        const std::string lib = loadedLibrary("libtbb.");
        m.tbb = std::string("oneTBB ") + (TBB_runtime_version ? TBB_runtime_version() : "?") + (lib.empty() ? "" : " (" + lib + ")");
    }
    if (compiled("openmp")) {
        std::string lib = loadedLibrary("libgomp");
        if (lib.empty()) lib = loadedLibrary("libomp");
        if (lib.empty()) lib = loadedLibrary("libiomp");
        m.openmp = lib.empty() ? "OpenMP (runtime not found)" : lib;
    }
    if (const char* policy = std::getenv("OMP_WAIT_POLICY")) m.omp_wait_policy = policy;
    std::ifstream load("/proc/loadavg");
    load >> m.load_average;
    return m;
}

} // namespace particles::app::scale
