// The measuring half of `particles scale` and the engine's opt-in execution profile: every
// backend × thread count listed runs with that many threads; the profile accounts for every
// stripe and chunk; and switching it on changes no bit of the results.

#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <set>

#include "particles/particles.hpp"
#include "scale/scale_runner.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

using namespace particles::app::scale;

/// 10,000 disks in a long strip: 300 columns of cells, 150 stripes (75 even, 75 odd), three
/// chunks of 4096 disks; a pile forming under gravity, with walls, drag and an attractor. Big
/// enough that a task outlasts a worker's wake-up: with tiny tasks oneTBB's calling thread can
/// finish a whole run before a worker joins, and the tool rightly reports fewer threads.
const char* kStrip = R"(
[world]
size = [300.0, 40.0]

[time]
dt = 1e-3

[[particles]]
count = 10000
radius = [0.4, 0.5]
spawn = "hex"
spacing = 1.02
region = [0.0, 0.0, 300.0, 40.0]
velocity = [0.5, 0.0]
seed = 3

[gravity]
acceleration = [0.0, -9.81]

[contacts]
neighbour_list = false   # these tests read the striped path's two colours
stiffness = 2e3
damping = 2.0

[walls]
stiffness = 2e3
damping = 2.0

[drag]
coefficient = 0.1

[attractor]
path = [[0.0, 10.0, 10.0], [1.0, 290.0, 10.0]]
radius = 8.0
strength = 5.0
)";

std::vector<BackendConfig> configs() {
    std::vector<BackendConfig> out;
    for (const auto& b : availableBackends()) {
        if (b == "serial") {
            out.push_back({b, 1});
            continue;
        }
        for (int t : {1, 2, 3}) out.push_back({b, t}); // 3 is oversubscribed on a 2-core machine
    }
    return out;
}

TEST(ScaleRunner, EveryBackendAndThreadCountRunsWithThatManyThreads) {
    const Scene scene = parseScene(kStrip, "strip.toml");
    RunSettings settings;
    settings.steps = 40;
    settings.warmup = 2;
    settings.repeats = 2;
    for (const auto& c : configs()) {
        SCOPED_TRACE(c.backend + " x " + std::to_string(c.threads));
        const Measurement m = measure(scene, c.backend, c.threads, 1, settings);
        EXPECT_EQ(m.threads, c.threads);
        EXPECT_EQ(m.concurrency, c.threads);
        EXPECT_EQ(m.profile.concurrency, c.threads);
        // Distinct threads that ran tasks: all of them, none more. Oversubscribed (more threads
        // than cores), a thread the OS has not scheduled by the time the others finish a run gets
        // no task, so there only the cores' worth is certain; the tool reports what it saw.
        if (c.threads <= availableCores()) {
            EXPECT_EQ(m.threads_seen, c.threads);
        } else {
            EXPECT_GE(m.threads_seen, availableCores());
            EXPECT_LE(m.threads_seen, c.threads);
        }
        EXPECT_EQ(m.repeat_seconds.size(), 2u);
        EXPECT_EQ(m.profile.steps, 40);
        EXPECT_EQ(m.particles, 10000u);
        EXPECT_EQ(m.grid.stripes, 150);
        EXPECT_FALSE(m.barrier.empty());
        for (const auto& [k, seconds] : m.barrier) EXPECT_GE(seconds, 0.0) << k;
        // The engine's stages, each in its own row (walls before integrate); they add up to the total.
        const Breakdown b = breakdown(m);
        std::vector<std::string> names;
        double sum = 0.0;
        for (const auto& r : b.rows) {
            names.push_back(r.name);
            sum += r.wall;
            EXPECT_GT(r.wall + (r.name == "output" || r.name == "other" ? 1.0 : 0.0), 0.0) << r.name;
        }
        EXPECT_EQ(names, (std::vector<std::string>{"grid/sort", "contacts even", "contacts odd", "colour barrier", "walls",
                                                   "integrate", "drag", "attractor", "output", "other"}));
        EXPECT_NEAR(sum, b.total, 1e-9 + 1e-9 * b.total);
        EXPECT_EQ(csvExtraRows({m}), (std::vector<std::string>{"drag", "attractor"}));
    }
}

TEST(ScaleProfile, AccountsForEveryStripeAndChunk) {
    for (const auto& c : configs()) {
        SCOPED_TRACE(c.backend + " x " + std::to_string(c.threads));
        SimulationOptions options;
        options.profile = true;
        options.reorder_every = 4;
        auto w = makeWorld(kStrip, c.backend, c.threads, options);
        w->advance(8);
        const ExecutionProfile& p = w->executionProfile();
        EXPECT_EQ(p.steps, 8);
        EXPECT_EQ(p.concurrency, c.threads);
        EXPECT_EQ(w->concurrency(), c.threads);
        std::set<std::pair<std::string, int>> keys;
        for (const auto& s : p.sites) {
            EXPECT_TRUE(keys.insert({s.phase, s.index}).second) << s.phase << s.index;
            // The work of the tasks is the work of the threads.
            const double tasks = std::accumulate(s.task_seconds.begin(), s.task_seconds.end(), 0.0);
            const double threads = std::accumulate(s.thread_seconds.begin(), s.thread_seconds.end(), 0.0);
            EXPECT_NEAR(tasks, threads, 1e-9 + 1e-9 * tasks) << s.phase << s.index;
            EXPECT_LE(s.busiest_seconds, s.wall_seconds + 1e-12);
            EXPECT_LE(s.span_seconds, s.wall_seconds + 1e-12);
            EXPECT_LE(s.thread_seconds.size(), static_cast<std::size_t>(c.threads));
            ASSERT_EQ(s.task_min_seconds.size(), s.task_seconds.size());
            for (std::size_t i = 0; i < s.task_seconds.size(); ++i)
                EXPECT_LE(s.task_min_seconds[i] * static_cast<double>(s.runs), s.task_seconds[i] * (1 + 1e-12));
        }
        auto find = [&](const char* phase, int index) -> const TaskRunProfile* {
            for (const auto& s : p.sites)
                if (s.phase == phase && s.index == index) return &s;
            return nullptr;
        };
        const auto* even = find("contacts", 0);
        const auto* odd = find("contacts", 1);
        ASSERT_TRUE(even && odd);
        EXPECT_EQ(even->task_seconds.size(), 75u);
        EXPECT_EQ(odd->task_seconds.size(), 75u);
        EXPECT_EQ(even->runs, 8);
        EXPECT_EQ(p.stripeSeconds().size(), 150u);
        EXPECT_DOUBLE_EQ(p.stripeSeconds()[2], even->task_seconds[1]);
        EXPECT_DOUBLE_EQ(p.stripeSeconds()[3], odd->task_seconds[1]);
        ASSERT_TRUE(find("integrate", 0));
        EXPECT_EQ(find("integrate", 0)->runs, 8);
        EXPECT_EQ(find("integrate", 0)->task_seconds.size(), 3u); // chunks of 4096
        ASSERT_TRUE(find("grid", 2));
        EXPECT_EQ(find("grid", 2)->task_seconds.size(), 150u); // the per-stripe counting sort
        ASSERT_TRUE(find("grid", 3));
        EXPECT_EQ(find("grid", 3)->runs, 2); // reordered at steps 4 and 8
        ASSERT_TRUE(find("walls", 0));
        ASSERT_TRUE(find("drag", 0));
        ASSERT_TRUE(find("attractor", 0));
        w->resetPhaseTimes();
        EXPECT_EQ(w->executionProfile().steps, 0);
        EXPECT_TRUE(w->executionProfile().sites.empty());
    }
}

TEST(ScaleProfile, OffByDefaultAndEmpty) {
    auto w = makeWorld(kStrip, "serial", 1);
    w->advance(3);
    EXPECT_EQ(w->executionProfile().steps, 0);
    EXPECT_TRUE(w->executionProfile().sites.empty());
    EXPECT_EQ(w->concurrency(), 1);
}

std::vector<double> finalState(const std::string& backend, int threads, bool profile) {
    SimulationOptions options;
    options.profile = profile;
    options.reorder_every = 5;
    auto w = makeWorld(kStrip, backend, threads, options);
    w->advance(40);
    Snapshot s;
    w->snapshot(s);
    std::vector<double> out = s.position;
    out.insert(out.end(), s.velocity.begin(), s.velocity.end());
    return out;
}

TEST(ScaleProfile, ResultsAreBitwiseIdenticalWithTheProfileOn) {
    const std::vector<double> reference = finalState("serial", 1, false);
    for (const auto& c : configs()) {
        SCOPED_TRACE(c.backend + " x " + std::to_string(c.threads));
        const std::vector<double> profiled = finalState(c.backend, c.threads, true);
        ASSERT_EQ(profiled.size(), reference.size());
        EXPECT_EQ(std::memcmp(profiled.data(), reference.data(), reference.size() * sizeof(double)), 0);
    }
}

} // namespace
} // namespace particles::test
