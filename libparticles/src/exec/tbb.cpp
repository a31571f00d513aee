#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "exec/backends.hpp"

namespace particles::detail {
namespace {

class TbbExecutor final : public Executor {
public:
    explicit TbbExecutor(int threads) : m_threads(threads) {
        // oneTBB caps its workers at the core count; asking for more (oversubscription, as the
        // scaling tool allows) needs the global limit raised while this executor lives.
        if (threads > tbb::info::default_concurrency())
            m_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
        m_arena.initialize(threads);
    }
    int concurrency() const override { return m_threads; }
    std::string_view name() const override { return "tbb"; }
    void run(int task_count, TaskFunction fn) override {
#ifdef PARTICLES_FORCE_SERIAL
        for (int i = 0; i < task_count; ++i) fn(i);
#else
        if (task_count == 1 || m_threads == 1) {
            for (int i = 0; i < task_count; ++i) fn(i);
            return;
        }
        m_arena.execute([&] {
            // Tasks are already coarse (stripes, 4096-particle chunks): one TBB task each. The
            // simple partitioner also avoids auto_partitioner's steal flag, which libtbb
            // synchronises out of ThreadSanitizer's sight (a false race report).
            tbb::parallel_for(
                tbb::blocked_range<int>(0, task_count, 1),
                [&](const tbb::blocked_range<int>& r) {
                    for (int i = r.begin(); i != r.end(); ++i) fn(i);
                },
                tbb::simple_partitioner());
        });
#endif
    }

private:
    std::unique_ptr<tbb::global_control> m_limit;
    tbb::task_arena m_arena; // fixes the thread count without touching the global scheduler
    int m_threads;
};

} // namespace

std::unique_ptr<Executor> makeTbbExecutor(int threads) {
    if (threads <= 0) threads = tbb::info::default_concurrency();
    return std::make_unique<TbbExecutor>(threads);
}

} // namespace particles::detail
