#include <omp.h>

#include "exec/backends.hpp"

namespace particles::detail {
namespace {

/// Chunks per thread of a parallel run; the scaling model's openMpChunk() (apps/scale/) mirrors it.
constexpr int kChunksPerThread = 4;

class OpenMpExecutor final : public Executor {
public:
    explicit OpenMpExecutor(int threads) : m_threads(threads) {}
    int concurrency() const override { return m_threads; }
    std::string_view name() const override { return "openmp"; }
    void run(int task_count, TaskFunction fn) override {
#ifdef PARTICLES_FORCE_SERIAL
        for (int i = 0; i < task_count; ++i) fn(i);
#else
        if (task_count == 1 || m_threads == 1) {
            for (int i = 0; i < task_count; ++i) fn(i);
            return;
        }
        // Dynamic, in contiguous chunks of ceil(n / (4 P)) tasks. Chunks of 1 dealt neighbouring
        // stripes to different threads, so every stripe boundary was shared between cores: 1.36x
        // at 2 threads on the settled dense pile. schedule(static) (P halves) keeps neighbours
        // together (1.80x) but gives one thread all the work of a pile filling part of the
        // width (perf/scenes/uneven_pile.toml). README, "particles scale", has the measurements
        // (this schedule's own speedup is still to be measured on a quiet machine).
        const int chunk = (task_count + kChunksPerThread * m_threads - 1) / (kChunksPerThread * m_threads);
#pragma omp parallel for schedule(dynamic, chunk) num_threads(m_threads)
        for (int i = 0; i < task_count; ++i) fn(i);
#endif
    }

private:
    int m_threads;
};

} // namespace

std::unique_ptr<Executor> makeOpenMpExecutor(int threads) {
    if (threads <= 0) threads = omp_get_num_procs();
    return std::make_unique<OpenMpExecutor>(threads);
}

} // namespace particles::detail
