#pragma once
// TaskProfiler: the opt-in execution profile (SimulationOptions::profile, for `particles scale`).
// The engine's stages run their tasks through it when profiling, and through the executor itself
// otherwise: one pointer per stage, nothing per task.

#include <chrono>
#include <cstring>
#include <limits>
#include <thread>
#include <tuple>
#include <vector>

#include "particles/executor.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

/// The opt-in profile (SimulationOptions::profile): an Executor that forwards to the real one and
/// times each task. The engine names the phase before each stage (enter()); the k-th run() after
/// that is site (phase, k). Per-task scratch is indexed by task; the thread that ran a task is
/// recorded with it and mapped to a slot after the run, on the calling thread, so nothing is
/// shared between tasks. Nothing here touches the physics: the tasks and their order are the
/// engine's own.
class TaskProfiler final : public Executor {
    using Clock = std::chrono::steady_clock;
    static double seconds(Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double>(b - a).count();
    }

public:
    explicit TaskProfiler(Executor& inner) : m_inner(inner) { reset(); }

    int concurrency() const override { return m_inner.concurrency(); }
    std::string_view name() const override { return m_inner.name(); }

    /// The stage whose runs follow (a name that outlives the profiler: a literal or an effect's).
    void enter(const char* phase) {
        m_phase = phase;
        m_ordinal = 0;
    }
    void countStep() { ++m_profile.steps; }
    void reset() {
        m_profile = {};
        m_profile.concurrency = m_inner.concurrency();
        m_threads.clear();
        m_site_of.clear();
    }
    const ExecutionProfile& profile() const { return m_profile; }

    void run(int task_count, TaskFunction fn) override {
        if (task_count <= 0) return m_inner.run(task_count, fn);
        m_task_seconds.resize(task_count);
        m_task_end.resize(task_count);
        m_task_thread.resize(task_count);
        const auto start = Clock::now();
        auto timed = [&](int i) {
            const auto a = Clock::now();
            fn(i);
            const auto b = Clock::now();
            m_task_seconds[i] = seconds(a, b);
            m_task_end[i] = b;
            m_task_thread[i] = std::this_thread::get_id();
        };
        m_inner.parallelFor(task_count, timed);
        const auto end = Clock::now();

        TaskRunProfile& site = siteFor(m_phase, m_ordinal++);
        if (site.task_seconds.size() < static_cast<std::size_t>(task_count)) {
            site.task_seconds.resize(task_count, 0.0);
            site.task_min_seconds.resize(task_count, std::numeric_limits<double>::infinity());
        }
        m_run_busy.assign(m_threads.size(), 0.0);
        auto last_end = start;
        std::size_t slot = 0;
        for (int i = 0; i < task_count; ++i) {
            site.task_seconds[i] += m_task_seconds[i];
            site.task_min_seconds[i] = std::min(site.task_min_seconds[i], m_task_seconds[i]);
            last_end = std::max(last_end, m_task_end[i]);
            if (slot >= m_threads.size() || m_threads[slot] != m_task_thread[i]) slot = slotOf(m_task_thread[i]);
            m_run_busy[slot] += m_task_seconds[i];
        }
        if (site.thread_seconds.size() < m_threads.size()) site.thread_seconds.resize(m_threads.size(), 0.0);
        double busiest = 0.0;
        for (std::size_t k = 0; k < m_run_busy.size(); ++k) {
            site.thread_seconds[k] += m_run_busy[k];
            busiest = std::max(busiest, m_run_busy[k]);
        }
        ++site.runs;
        site.wall_seconds += seconds(start, end);
        site.span_seconds += seconds(start, last_end);
        site.busiest_seconds += busiest;
        site.bookkeeping_seconds += seconds(end, Clock::now());
    }

private:
    std::size_t slotOf(std::thread::id id) {
        for (std::size_t k = 0; k < m_threads.size(); ++k)
            if (m_threads[k] == id) return k;
        m_threads.push_back(id);
        m_run_busy.push_back(0.0);
        m_profile.threads_seen = static_cast<int>(m_threads.size());
        return m_threads.size() - 1;
    }

    TaskRunProfile& siteFor(const char* phase, int ordinal) {
        const int index = std::min(ordinal, 1023);
        for (const auto& [name, k, site] : m_site_of)
            if (k == index && std::strcmp(name, phase) == 0) return m_profile.sites[site];
        m_site_of.emplace_back(phase, index, m_profile.sites.size());
        TaskRunProfile& site = m_profile.sites.emplace_back();
        site.phase = phase;
        site.index = ordinal;
        return site;
    }

    Executor& m_inner;
    const char* m_phase = "integrate";
    int m_ordinal = 0;
    ExecutionProfile m_profile;
    std::vector<std::tuple<const char*, int, std::size_t>> m_site_of; // (phase, ordinal, index into sites)
    std::vector<std::thread::id> m_threads;              // slot → thread
    std::vector<double> m_task_seconds;                  // per task of the current run
    std::vector<Clock::time_point> m_task_end;
    std::vector<std::thread::id> m_task_thread;
    std::vector<double> m_run_busy;                      // per slot, the current run
};

} // namespace particles::detail
