#include <omp.h>

#include "exec/backends.hpp"

namespace particles::detail {
namespace {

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
        // Dynamic: stripes differ in work (a dense pile's lower stripes hold more contacts).
#pragma omp parallel for schedule(dynamic, 1) num_threads(m_threads)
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
