#pragma once
// The host program's own thread pool, lent to particles through its Executor interface (as
// Box2D lets a host plug in enqueueTask/finishTask): the library never starts a thread here.

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include <particles/executor.hpp>

class HostPool final : public particles::Executor {
public:
    explicit HostPool(int threads) {
        for (int t = 1; t < threads; ++t) m_workers.emplace_back([this] { work(); });
    }
    ~HostPool() override {
        {
            std::lock_guard lock(m_mutex);
            m_quit = true;
        }
        m_wake.notify_all();
        for (auto& w : m_workers) w.join();
    }

    int concurrency() const override { return static_cast<int>(m_workers.size()) + 1; }
    std::string_view name() const override { return "host-pool"; }

    /// Every task index exactly once, the calling thread helping; returns when all are done.
    void run(int task_count, particles::TaskFunction fn) override {
        {
            std::unique_lock lock(m_mutex);
            // A worker still inside the last run's drain() would claim from the new counter.
            m_idle.wait(lock, [this] { return m_busy == 0; });
            m_fn = &fn;
            m_count = task_count;
            m_next = 0;
            m_left = task_count;
            ++m_generation;
        }
        m_wake.notify_all();
        drain();
        std::unique_lock lock(m_mutex);
        m_done.wait(lock, [this] { return m_left == 0; });
    }

private:
    void drain() {
        int finished = 0;
        for (int i = m_next++; i < m_count; i = m_next++) {
            (*m_fn)(i);
            ++finished;
        }
        if (finished == 0) return;
        std::lock_guard lock(m_mutex);
        if ((m_left -= finished) == 0) m_done.notify_all();
    }
    void work() {
        unsigned seen = 0;
        while (true) {
            {
                std::unique_lock lock(m_mutex);
                m_wake.wait(lock, [&] { return m_quit || m_generation != seen; });
                if (m_quit) return;
                seen = m_generation;
                ++m_busy;
            }
            drain();
            std::lock_guard lock(m_mutex);
            if (--m_busy == 0) m_idle.notify_all();
        }
    }

    std::vector<std::thread> m_workers;
    std::mutex m_mutex;
    std::condition_variable m_wake, m_done, m_idle;
    const particles::TaskFunction* m_fn = nullptr;
    int m_count = 0;
    std::atomic<int> m_next{0};
    int m_left = 0;
    int m_busy = 0; ///< workers inside drain()
    unsigned m_generation = 0;
    bool m_quit = false;
};
