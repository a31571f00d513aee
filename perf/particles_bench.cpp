// particles_bench: whole-step throughput of a scene over backends and thread counts, and a
// STREAM-style triad measured in the same process for the bandwidth ratio (docs/numerics.md §5).
//
//   particles_bench --scene perf/scenes/dense_pile.toml [--from settled.h5] --backend tbb,openmp
//                   --threads 1,2 --steps 2000 --repeats 5 [--csv out.csv] [--triad]
//
// Each (backend, threads) builds the scene afresh (or restores the settled checkpoint), warms up,
// then times --repeats runs of --steps steps: median, min and max. A state hash of the final
// positions is printed: equal hashes across rows show bitwise-identical results.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <vector>

#include <fmt/core.h>

#include "grid/hash_grid.hpp"
#include "particles/h5md.hpp"
#include "particles/particles.hpp"

using namespace particles;

namespace {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// STREAM triad a[i] = b[i] + s·c[i] in double over arrays ≥ 4× the last-level cache, split into
/// the same fixed chunks as the engine's passes; returns bytes/s counting 24 B per element.
double triadBandwidth(Executor& executor, std::size_t n, int repeats) {
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
    const int chunks = static_cast<int>((n + detail::kChunkSize * 16 - 1) / (detail::kChunkSize * 16));
    const std::size_t chunk = detail::kChunkSize * 16;
    std::vector<double> times;
    for (int r = 0; r < repeats + 1; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        executor.parallelFor(chunks, [&](int k) {
            const std::size_t begin = k * chunk, end = std::min(n, begin + chunk);
            for (std::size_t i = begin; i < end; ++i) a[i] = b[i] + 3.0 * c[i];
        });
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r > 0) times.push_back(t); // the first pass faults the pages in
    }
    if (a[n / 2] != 7.0) std::fprintf(stderr, "triad: wrong result\n");
    return 24.0 * static_cast<double>(n) / median(times);
}

long peakRssKiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss;
}

} // namespace

int main(int argc, char** argv) {
    std::string scene_path, from, csv, backends = "tbb,openmp", threads_list;
    std::vector<std::string> sets;
    std::int64_t steps = 2000;
    int repeats = 5, warmup = 100;
    bool triad = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--scene") scene_path = value();
        else if (a == "--from") from = value();
        else if (a == "--backend") backends = value();
        else if (a == "--threads") threads_list = value();
        else if (a == "--steps") steps = std::stoll(value());
        else if (a == "--repeats") repeats = std::stoi(value());
        else if (a == "--warmup") warmup = std::stoi(value());
        else if (a == "--csv") csv = value();
        else if (a == "--set") sets.push_back(value());
        else if (a == "--triad") triad = true;
        else {
            std::fprintf(stderr, "unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    if (scene_path.empty() && from.empty()) {
        std::fprintf(stderr, "usage: particles_bench --scene FILE [--from settled.h5] [--backend tbb,openmp] "
                             "[--threads 1,2] [--steps N] [--repeats R] [--set K=V] [--csv FILE] [--triad]\n");
        return 2;
    }
    if (threads_list.empty()) threads_list = "1," + std::to_string(std::max(1u, std::thread::hardware_concurrency()));

    try {
        ResumeData settled;
        Scene scene;
        if (!from.empty()) {
            settled = readResumeData(from);
            scene = parseScene(settled.parameters.scene_toml, from);
        } else {
            scene = loadScene(scene_path, sets);
        }
        std::FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
        if (out)
            std::fprintf(out, "scene,backend,threads,particles,steps,repeats,ms_per_step_median,ms_per_step_min,"
                              "ms_per_step_max,particle_steps_per_s,engine_bytes_per_particle,peak_rss_bytes_per_particle,"
                              "triad_gb_per_s,state_hash\n");
        fmt::print("{:<8} {:>7} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10} {:>18}\n", "backend", "threads", "particles",
                   "ms/step med", "min", "max", "p-steps/s", "B/particle", "state hash");
        for (const auto& backend : split(backends)) {
            for (const auto& t : split(threads_list)) {
                const int threads = std::stoi(t);
                auto executor = makeExecutor(backend, threads);
                SimulationOptions options;
                options.frame_loader = [](const std::string& p, FrameFileFormat f) { return readStartingFrame(p, f); };
                if (!from.empty()) options.resume_from = &settled.checkpoint;
                auto sim = Simulation::create(scene, *executor, options);
                if (!from.empty()) sim->restore(settled.checkpoint);
                sim->advance(warmup);
                std::vector<double> ms;
                for (int r = 0; r < repeats; ++r) {
                    const auto t0 = std::chrono::steady_clock::now();
                    sim->advance(steps);
                    ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps);
                }
                Snapshot snap;
                sim->snapshot(snap);
                const double med = median(ms);
                const double n = static_cast<double>(sim->particleCount());
                const double rate = n / (med * 1e-3);
                const double bytes = static_cast<double>(sim->memoryBytes()) / n;
                const double rss = peakRssKiB() * 1024.0 / n;
                double triad_bw = 0.0;
                if (triad) triad_bw = triadBandwidth(*executor, std::max<std::size_t>(1 << 25, 4 * sim->particleCount()), 5);
                const auto hash = stateHash(snap);
                fmt::print("{:<8} {:>7} {:>10} {:>12.4f} {:>12.4f} {:>12.4f} {:>14.4g} {:>10.1f} {:>18x}\n", backend, threads,
                           sim->particleCount(), med, *std::min_element(ms.begin(), ms.end()),
                           *std::max_element(ms.begin(), ms.end()), rate, bytes, hash);
                if (triad) {
                    const double bytes_per_step = 32.0 * n; // float32 gravity step: read x,y,dx,dy; write them
                    fmt::print("         triad {:.3g} GB/s; this scene at 32 B/disk-step moves {:.3g} GB/s = {:.0f} % of triad\n",
                               triad_bw * 1e-9, bytes_per_step / (med * 1e-3) * 1e-9,
                               100.0 * bytes_per_step / (med * 1e-3) / triad_bw);
                }
                if (out)
                    std::fprintf(out, "%s,%s,%d,%zu,%lld,%d,%.6f,%.6f,%.6f,%.6g,%.1f,%.1f,%.3f,%llx\n",
                                 scene_path.empty() ? from.c_str() : scene_path.c_str(), backend.c_str(), threads,
                                 sim->particleCount(), static_cast<long long>(steps), repeats, med,
                                 *std::min_element(ms.begin(), ms.end()), *std::max_element(ms.begin(), ms.end()), rate,
                                 bytes, rss, triad_bw * 1e-9, static_cast<unsigned long long>(hash));
            }
        }
        if (out) std::fclose(out);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "particles_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
