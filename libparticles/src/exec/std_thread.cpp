// A plain std::thread pool: for sanitizer builds (ThreadSanitizer sees every synchronisation here,
// while Debian's libtbb and libgomp are not instrumented and show their own handoffs as races)
// and for platforms with neither oneTBB nor OpenMP. Compiled with PARTICLES_WITH_STD_THREADS.

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "exec/backends.hpp"

namespace particles::detail {
namespace {

class StdThreadExecutor final : public Executor {
public:
    explicit StdThreadExecutor(int threads) : m_threads(threads) {
        for (int t = 1; t < threads; ++t) m_workers.emplace_back([this] { workerLoop(); });
    }
    ~StdThreadExecutor() override {
        {
            std::lock_guard lock(m_mutex);
            m_quit = true;
        }
        m_wake.notify_all();
        for (auto& w : m_workers) w.join();
    }
    int concurrency() const override { return m_threads; }
    std::string_view name() const override { return "threads"; }

    void run(int task_count, TaskFunction fn) override {
        if (task_count <= 1 || m_threads == 1) {
            for (int i = 0; i < task_count; ++i) fn(i);
            return;
        }
        {
            std::lock_guard lock(m_mutex);
            m_fn = &fn;
            m_task_count = task_count;
            m_next.store(0);
            m_busy = static_cast<int>(m_workers.size());
            ++m_generation;
        }
        m_wake.notify_all();
        drain(fn, task_count);
        std::unique_lock lock(m_mutex);
        m_done.wait(lock, [this] { return m_busy == 0; });
        m_fn = nullptr;
    }

private:
    void drain(TaskFunction fn, int task_count) {
        for (int i = m_next.fetch_add(1); i < task_count; i = m_next.fetch_add(1)) fn(i);
    }

    void workerLoop() {
        std::uint64_t seen = 0;
        for (;;) {
            TaskFunction* fn = nullptr;
            int task_count = 0;
            {
                std::unique_lock lock(m_mutex);
                m_wake.wait(lock, [&] { return m_quit || m_generation != seen; });
                if (m_quit) return;
                seen = m_generation;
                fn = m_fn;
                task_count = m_task_count;
            }
            drain(*fn, task_count);
            {
                std::lock_guard lock(m_mutex);
                --m_busy;
            }
            m_done.notify_one();
        }
    }

    int m_threads;
    std::vector<std::thread> m_workers;
    std::mutex m_mutex;
    std::condition_variable m_wake, m_done;
    TaskFunction* m_fn = nullptr;
    int m_task_count = 0;
    int m_busy = 0;
    std::uint64_t m_generation = 0;
    bool m_quit = false;
    std::atomic<int> m_next{0};
};

} // namespace

std::unique_ptr<Executor> makeStdThreadExecutor(int threads) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return std::make_unique<StdThreadExecutor>(threads);
}

} // namespace particles::detail
