// The default precision computes the right answer far from the origin (issue 12): a pile at
// x ≈ 19,000 m, where a float32 position's spacing (2 mm) is as coarse as the overlaps (about
// 0.4 mm). The default ("mixed": float64 positions) ends with float64's kinetic energy and contact
// count within 1e-3; float32 does not (it feeds energy in: docs/numerics.md H14).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

/// perf/scenes/far_pile.toml (1,000 disks settling 19 km from the origin, 2,000 steps), with
/// `time.precision` as given, or the default for "".
Scene farPile(const std::string& precision) {
    std::vector<std::string> overrides;
    if (!precision.empty()) overrides.push_back("time.precision=" + precision);
    return loadScene(std::string(PARTICLES_SOURCE_DIR) + "/perf/scenes/far_pile.toml", overrides);
}

Observables finalState(const std::string& precision) {
    const Scene scene = farPile(precision);
    auto executor = makeExecutor("serial", 1);
    auto sim = Simulation::create(scene, *executor, {});
    sim->advance(scene.time.steps);
    return sim->observables();
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(DefaultPrecision, ReproducesFloat64FarFromTheOrigin) {
    EXPECT_EQ(farPile("").time.precision, Precision::Mixed);
    const Observables reference = finalState("float64");
    const Observables by_default = finalState("");
    ASSERT_GT(reference.contact_count, 100);
    EXPECT_LT(relative(by_default.kinetic_energy, reference.kinetic_energy), 1e-3)
        << by_default.kinetic_energy << " J against float64's " << reference.kinetic_energy << " J";
    EXPECT_LE(std::abs(by_default.contact_count - reference.contact_count), reference.contact_count / 1000)
        << by_default.contact_count << " contacts against float64's " << reference.contact_count;
    // The test can tell: float32 misses both by far more.
    const Observables f32 = finalState("float32");
    EXPECT_GT(relative(f32.kinetic_energy, reference.kinetic_energy), 0.1) << f32.kinetic_energy;
    EXPECT_GT(relative(static_cast<double>(f32.contact_count), static_cast<double>(reference.contact_count)), 0.1)
        << f32.contact_count;
}

} // namespace
} // namespace particles::test
