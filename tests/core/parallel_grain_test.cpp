// The grain (issue 12, small scenes): a scene of fewer disks than SimulationOptions::parallel_grain
// runs every phase on the calling thread whatever the executor, and computes the same bits.
#include <gtest/gtest.h>

#include <string>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

/// perf/scenes/determinism.toml (4,500 disks: contacts, walls, gravity, drag), which the
/// determinism test runs on every backend.
Scene determinismScene() { return loadScene(std::string(PARTICLES_SOURCE_DIR) + "/perf/scenes/determinism.toml"); }

/// TestWorld of a Scene (makeWorld takes TOML text).
TestWorld worldOf(const Scene& scene, const std::string& backend, int threads, const SimulationOptions& options) {
    TestWorld w;
    w.executor = makeExecutor(backend, threads);
    w.sim = Simulation::create(scene, *w.executor, options, &w.warnings);
    return w;
}

TEST(ParallelGrain, BelowItThePhasesRunOnOneThreadWithTheSameBits) {
    for (const auto& backend : availableBackends()) {
        if (backend == "serial") continue;
        SCOPED_TRACE(backend);
        const Scene scene = determinismScene();
        SimulationOptions parallel, grained;
        grained.parallel_grain = 5000;
        TestWorld a = worldOf(scene, backend, 2, parallel);
        TestWorld b = worldOf(scene, backend, 2, grained);
        EXPECT_EQ(a->concurrency(), 2);
        EXPECT_EQ(b->concurrency(), 1);
        a->advance(400);
        b->advance(400);
        Snapshot sa, sb;
        a->snapshot(sa);
        b->snapshot(sb);
        EXPECT_EQ(stateHash(sa), stateHash(sb));
        EXPECT_EQ(sa.position, sb.position);
        EXPECT_GT(sa.observables.contact_count, 100);
        // At or above the grain, the executor's threads.
        SimulationOptions at;
        at.parallel_grain = 4500;
        EXPECT_EQ(worldOf(scene, backend, 2, at)->concurrency(), 2);
    }
}

} // namespace
} // namespace particles::test
