// Resource limits checked before allocating (resource_limits.hpp).

#include "resource_limits.hpp"

#include <sys/statvfs.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/core.h>

#include "particles/errors.hpp"
#include "particles/simulation.hpp"

namespace particles::app {
namespace {

std::string gib(double bytes) { return fmt::format("{:.3g} GiB", bytes / 1073741824.0); }

} // namespace

std::uint64_t parseByteSize(const std::string& text, const std::string& option) {
    std::size_t used = 0;
    double value = -1.0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    std::string unit = text.substr(used);
    for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    double scale = 0.0;
    for (const auto& [name, factor] : {std::pair<const char*, double>{"", 1.0}, {"B", 1.0}, {"K", 0x1p10},
                                       {"KB", 0x1p10}, {"KIB", 0x1p10}, {"M", 0x1p20}, {"MB", 0x1p20},
                                       {"MIB", 0x1p20}, {"G", 0x1p30}, {"GB", 0x1p30}, {"GIB", 0x1p30},
                                       {"T", 0x1p40}, {"TB", 0x1p40}, {"TIB", 0x1p40}})
        if (unit == name) scale = factor;
    if (used == 0 || scale == 0.0 || !std::isfinite(value) || value <= 0.0 || value * scale >= 0x1p63)
        throw ConfigError(option + " " + text + ": not a memory size (e.g. 512M, 4G, 1.5GiB)");
    return static_cast<std::uint64_t>(value * scale);
}

std::uint64_t availableMemoryBytes() {
    std::ifstream meminfo("/proc/meminfo");
    for (std::string line; std::getline(meminfo, line);) {
        std::istringstream fields(line);
        std::string key;
        std::uint64_t kib = 0;
        if (fields >> key >> kib && key == "MemAvailable:") return kib * 1024;
    }
    return 0;
}

void checkMemoryLimit(const Scene& scene, const std::string& max_memory_option) {
    const std::uint64_t max_memory = max_memory_option.empty() ? 0 : parseByteSize(max_memory_option, "--max-memory");
    const auto estimate = static_cast<double>(estimateMemoryBytes(scene));
    const std::uint64_t available = max_memory > 0 ? 0 : availableMemoryBytes();
    const std::uint64_t limit = max_memory > 0 ? max_memory : available;
    if (limit == 0 || estimate <= static_cast<double>(limit)) return;
    throw ConfigError(scene.source + ": this scene needs about " + gib(estimate) + " of memory, more than " +
                      (max_memory > 0 ? "--max-memory " + gib(static_cast<double>(limit))
                                      : "the " + gib(static_cast<double>(limit)) + " of memory available on this machine") +
                      "; fewer particles, or --max-memory if the estimate is too careful");
}

void checkRunLength(std::int64_t steps, const std::string& what) {
    if (steps > kMaxRunSteps)
        throw ConfigError(what + ": " + fmt::format("{}", steps) + " steps, more than the limit of 2^53 = " +
                          fmt::format("{}", kMaxRunSteps) + " (beyond it step · dt, each frame's time, is no longer exact)");
}

double trajectoryBytes(std::int64_t frames, std::uint64_t particles, const FrameStorage& storage) {
    const double value = storage.float32 ? 4.0 : 8.0;
    const double components = storage.three_d ? 3.0 : 2.0;
    const double page = 4096.0;
    const double chunk = std::ceil((static_cast<double>(particles) * components * value + 4.0) / page) * page;
    // Position and velocity chunks, then the scalar series (step, time, value of 7 elements).
    return static_cast<double>(frames) * (2.0 * chunk + 7.0 * 3.0 * 8.0);
}

void checkTrajectorySpace(const std::string& trajectory, std::int64_t frames, std::uint64_t particles,
                          const FrameStorage& storage, std::vector<std::string>& warnings) {
    namespace fs = std::filesystem;
    fs::path folder = fs::path(trajectory).parent_path();
    if (folder.empty()) folder = ".";
    struct statvfs space {};
    if (::statvfs(folder.c_str(), &space) != 0) return; // the writer says what is wrong with the folder
    const double block = static_cast<double>(space.f_frsize);
    const double free_bytes = static_cast<double>(space.f_bavail) * block;
    const double capacity = static_cast<double>(space.f_blocks) * block;
    const double needed = trajectoryBytes(frames, particles, storage);
    const std::string what = trajectory + ": the trajectory would take about " + gib(needed) + " (" +
                             fmt::format("{}", frames) + " frames of " + fmt::format("{}", particles) +
                             " particles: the steps / output.every), more than ";
    // Larger than the whole file system: it can never be written. Larger than the space free now:
    // a run stopped before (Ctrl-C, --steps as "until I stop it") may still fit, and one that
    // fills the disk stops with its frames kept (the writer reserves each frame's space).
    if (needed > capacity)
        throw ConfigError(what + "the " + gib(capacity) + " of the whole file system holding " + folder.string() +
                          "; fewer frames (--every, output.every) or another -o");
    if (needed > free_bytes)
        warnings.push_back(what + "the " + gib(free_bytes) + " free in " + folder.string() +
                           ": if the disk fills, the run stops there with its frames kept (exit 1)");
}

} // namespace particles::app
