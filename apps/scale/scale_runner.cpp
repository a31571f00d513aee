#include "scale/scale_runner.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <thread>

namespace particles::app::scale {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
} // namespace

int availableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

double emptyRunSeconds(Executor& executor, int task_count) {
    auto nothing = [](int) {};
    executor.parallelFor(task_count, nothing); // wake the workers
    // Batches of at least 2 ms (and 20 runs): the median of their means is steady on a busy machine.
    std::vector<double> means;
    for (int batch = 0; batch < 7; ++batch) {
        const auto t0 = Clock::now();
        int runs = 0;
        do {
            executor.parallelFor(task_count, nothing);
            ++runs;
        } while (runs < 20 || since(t0) < 2e-3);
        means.push_back(since(t0) / runs);
    }
    std::sort(means.begin(), means.end());
    return means[means.size() / 2];
}

BarrierTable measureBarriers(Executor& executor, const ExecutionProfile& profile) {
    std::set<int> counts;
    for (const auto& site : profile.sites) counts.insert(static_cast<int>(site.task_seconds.size()));
    BarrierTable table;
    for (int k : counts)
        if (k > 0) table[k] = emptyRunSeconds(executor, k);
    return table;
}

Trial::Trial(const Scene& scene, const std::string& backend, int threads, int growth, const RunSettings& settings,
             std::vector<std::string>* warnings)
    : m_settings(settings) {
    m_executor = makeExecutor(backend, threads);
    SimulationOptions options = settings.options;
    options.profile = true;
    m_sim = Simulation::create(scene, *m_executor, options, warnings);

    Measurement& m = m_measurement;
    m.backend = backend;
    m.threads = threads;
    m.concurrency = m_sim->concurrency();
    m.cores = availableCores();
    m.growth = growth;
    m.particles = m_sim->particleCount();
    m.world_size = scene.world_size;
    m.grid = m_sim->gridInfo();
    m.steps = settings.steps;
    m_sim->advance(settings.warmup);
}

void Trial::repeat() {
    m_sim->resetPhaseTimes();
    const auto t0 = Clock::now();
    m_sim->advance(m_settings.steps);
    m_measurement.repeat_seconds.push_back(since(t0));
    m_phases.push_back(m_sim->phaseTimes());
    m_profiles.push_back(m_sim->executionProfile());
    m_measurement.threads_seen = std::max(m_measurement.threads_seen, m_profiles.back().threads_seen);
}

Measurement Trial::finish() {
    Measurement& m = m_measurement;
    const int repeats = static_cast<int>(m.repeat_seconds.size());
    if (repeats > 0) {
        // The breakdown and the cost model come from one repeat, the median one, so that they add
        // up to the median time the table shows (a slow repeat on a busy machine does not leak in).
        std::vector<int> order(repeats);
        for (int r = 0; r < repeats; ++r) order[r] = r;
        std::sort(order.begin(), order.end(), [&](int a, int b) { return m.repeat_seconds[a] < m.repeat_seconds[b]; });
        m.median_repeat = order[(repeats - 1) / 2];
        m.phases = m_phases[m.median_repeat];
        m.profile = std::move(m_profiles[m.median_repeat]);
        m.barrier = measureBarriers(*m_executor, m.profile);
    }
    m_sim.reset();
    m_profiles.clear();
    return std::move(m);
}

Measurement measure(const Scene& scene, const std::string& backend, int threads, int growth, const RunSettings& settings,
                    std::vector<std::string>* warnings) {
    Trial trial(scene, backend, threads, growth, settings, warnings);
    for (int r = 0; r < settings.repeats; ++r) trial.repeat();
    return trial.finish();
}

} // namespace particles::app::scale
