// The Executor contract (executor.hpp): run() calls fn(i) exactly once for every i in
// [0, task_count) and returns when all calls are done; concurrency() is the thread count asked
// for; makeExecutor() rejects what it cannot make with ConfigError. The parallel backends really
// run tasks on several threads when there is work to share.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "particles/errors.hpp"
#include "particles/executor.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

bool isParallel(const std::string& backend) { return backend != "serial"; }

bool has(const std::string& backend) {
    const auto names = availableBackends();
    return std::find(names.begin(), names.end(), backend) != names.end();
}

std::string label(const BackendConfig& c) { return c.backend + " x " + std::to_string(c.threads); }

TEST(Executor, SerialIsAlwaysAvailableAndListedLast) {
    const auto names = availableBackends();
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.back(), "serial");
    for (const auto& name : names)
        EXPECT_TRUE(name == "serial" || name == "openmp" || name == "tbb" || name == "threads") << name;
}

TEST(Executor, EveryTaskRunsExactlyOnce) {
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        auto executor = makeExecutor(config.backend, config.threads);
        for (int task_count : {0, 1, 2, 3, 7, 64, 1000, 10007}) {
            SCOPED_TRACE("tasks " + std::to_string(task_count));
            std::vector<std::atomic<int>> calls(static_cast<std::size_t>(task_count));
            std::atomic<int> out_of_range{0};
            executor->parallelFor(task_count, [&](int i) {
                if (i < 0 || i >= task_count) {
                    out_of_range.fetch_add(1);
                    return;
                }
                calls[static_cast<std::size_t>(i)].fetch_add(1, std::memory_order_relaxed);
            });
            EXPECT_EQ(out_of_range.load(), 0);
            int wrong = 0;
            for (int i = 0; i < task_count; ++i)
                if (calls[static_cast<std::size_t>(i)].load() != 1) ++wrong;
            EXPECT_EQ(wrong, 0) << wrong << " tasks did not run exactly once";
        }
    }
}

TEST(Executor, ReusedManyTimesStillRunsEveryTaskOnce) {
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        auto executor = makeExecutor(config.backend, config.threads);
        constexpr int kTasks = 37, kRounds = 100;
        std::vector<std::atomic<int>> calls(kTasks);
        for (int round = 0; round < kRounds; ++round)
            executor->parallelFor(kTasks, [&](int i) { calls[static_cast<std::size_t>(i)].fetch_add(1); });
        for (int i = 0; i < kTasks; ++i) EXPECT_EQ(calls[static_cast<std::size_t>(i)].load(), kRounds) << "task " << i;
    }
}

TEST(Executor, RunReturnsOnlyWhenEveryTaskIsDone) {
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        auto executor = makeExecutor(config.backend, config.threads);
        std::atomic<int> done{0};
        constexpr int kTasks = 6;
        executor->parallelFor(kTasks, [&](int i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2 * (i % 3)));
            done.fetch_add(1);
        });
        EXPECT_EQ(done.load(), kTasks);
    }
}

TEST(Executor, TaskFunctionCallsTheWrappedLambdaWithoutCopyingIt) {
    // run() takes a non-owning TaskFunction: state captured by reference is seen by the caller.
    auto executor = makeExecutor("serial", 1);
    int sum = 0;
    auto add = [&sum](int i) { sum += i; };
    executor->run(5, TaskFunction(add));
    EXPECT_EQ(sum, 0 + 1 + 2 + 3 + 4);
}

TEST(Executor, ConcurrencyIsTheRequestedThreadCount) {
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        auto executor = makeExecutor(config.backend, config.threads);
        EXPECT_EQ(executor->concurrency(), config.threads);
        EXPECT_EQ(executor->name(), config.backend);
    }
    // More threads than cores is allowed (oversubscription), and reported as asked.
    for (const auto& name : availableBackends()) {
        if (!isParallel(name)) continue;
        SCOPED_TRACE(name);
        EXPECT_EQ(makeExecutor(name, 16)->concurrency(), 16);
    }
}

TEST(Executor, ZeroThreadsMeansAllHardwareThreads) {
    for (const auto& name : availableBackends()) {
        SCOPED_TRACE(name);
        auto executor = makeExecutor(name, 0);
        if (isParallel(name)) {
            EXPECT_GE(executor->concurrency(), 1);
            const unsigned hw = std::thread::hardware_concurrency();
            // The backend may honour the affinity mask, so at most the machine's thread count.
            if (hw > 0) {
                EXPECT_LE(executor->concurrency(), static_cast<int>(hw));
            }
        } else {
            EXPECT_EQ(executor->concurrency(), 1);
        }
    }
}

TEST(Executor, UnknownBackendIsAConfigErrorListingTheAvailableOnes) {
    try {
        (void)makeExecutor("nope", 1);
        FAIL() << "no ConfigError";
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("nope"), std::string::npos) << what;
        for (const auto& name : availableBackends()) EXPECT_NE(what.find(name), std::string::npos) << what;
    }
    EXPECT_THROW((void)makeExecutor("", 1), ConfigError);
    EXPECT_THROW((void)makeExecutor("Serial", 1), ConfigError);
    EXPECT_THROW((void)makeExecutor("cuda", 2), ConfigError);
}

TEST(Executor, BackendNotCompiledInIsAConfigError) {
    for (const char* name : {"openmp", "tbb"}) {
        if (has(name)) continue;
        SCOPED_TRACE(name);
        EXPECT_THROW((void)makeExecutor(name, 2), ConfigError);
    }
}

TEST(Executor, SerialWithMoreThanOneThreadIsAConfigError) {
    EXPECT_NO_THROW((void)makeExecutor("serial", 1));
    try {
        (void)makeExecutor("serial", 3);
        FAIL() << "no ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("serial"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)makeExecutor("serial", 2), ConfigError);
}

TEST(Executor, NegativeThreadsIsAConfigError) {
    for (const auto& name : availableBackends()) {
        SCOPED_TRACE(name);
        EXPECT_THROW((void)makeExecutor(name, -1), ConfigError);
        EXPECT_THROW((void)makeExecutor(name, -100), ConfigError);
    }
    EXPECT_THROW((void)makeExecutor("nope", -1), ConfigError);
}

/// Thread ids seen by `tasks` tasks that each sleep for `ms`.
std::set<std::thread::id> threadsUsed(Executor& executor, int tasks, int ms) {
    std::mutex mutex;
    std::set<std::thread::id> ids;
    executor.parallelFor(tasks, [&](int) {
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
        const std::lock_guard<std::mutex> lock(mutex);
        ids.insert(std::this_thread::get_id());
    });
    return ids;
}

TEST(Executor, ParallelBackendsUseSeveralThreadsForLongTasks) {
    // Sleeping tasks leave the cores free, so this holds on a 2-core machine under load too.
    for (const auto& name : availableBackends()) {
        if (!isParallel(name)) continue;
        for (int threads : {2, 3}) {
            SCOPED_TRACE(name + " x " + std::to_string(threads));
            auto executor = makeExecutor(name, threads);
            const auto start = std::chrono::steady_clock::now();
            const auto ids = threadsUsed(*executor, 8, 20);
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            EXPECT_GE(ids.size(), 2u) << "8 tasks of 20 ms ran on one thread";
            EXPECT_LE(ids.size(), static_cast<std::size_t>(threads)) << "more threads than asked for";
            // 8 × 20 ms serially is 160 ms; two threads need at most about 80 ms plus slack.
            EXPECT_LT(seconds, 0.158) << "tasks did not overlap in time (one thread needs >= 0.160 s)";
        }
    }
}

TEST(Executor, OneThreadMeansOneThread) {
    for (const auto& name : availableBackends()) {
        SCOPED_TRACE(name);
        auto executor = makeExecutor(name, 1);
        const auto ids = threadsUsed(*executor, 4, 2);
        EXPECT_EQ(ids.size(), 1u);
    }
}

TEST(Executor, TwoExecutorsOfDifferentSizesCoexist) {
    // TBB arenas and OpenMP thread counts are per executor, not global settings.
    for (const auto& name : availableBackends()) {
        if (!isParallel(name)) continue;
        SCOPED_TRACE(name);
        auto one = makeExecutor(name, 1);
        auto two = makeExecutor(name, 2);
        EXPECT_EQ(threadsUsed(*one, 4, 5).size(), 1u);
        EXPECT_GE(threadsUsed(*two, 8, 20).size(), 2u);
        EXPECT_EQ(threadsUsed(*one, 4, 5).size(), 1u);
        EXPECT_EQ(one->concurrency(), 1);
        EXPECT_EQ(two->concurrency(), 2);
    }
}

} // namespace
} // namespace particles::test
