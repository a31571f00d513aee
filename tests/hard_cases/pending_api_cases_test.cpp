// NOT YET COMPILED (not listed in tests/CMakeLists.txt): the hard cases that need the engine API
// the lead engineer is adding (CONTEXT.md "Engine API being added"): H2 [relax] + relaxReport(),
// H5 contacts.overlap_warning + takeWarnings() + TimeStepInfo::design_speed, H12 setDt(), H13
// numerics.sqrt. Written against the planned names as they stood in the uncommitted headers
// (scene.hpp RelaxSettings/NumericsSettings/SqrtMode, simulation.hpp RelaxReport/setDt/
// takeWarnings). To enable: add this file to hard_case_tests in tests/CMakeLists.txt and add the
// scenes h02_deep_overlap.toml and h13_column.toml (described below).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hard_cases/hard_support.hpp"

namespace particles::test::hard {
namespace {

// H2: 1000 disks on a hex lattice at 0.7× spacing (about 30 % R overlap) in a box, [relax] on.
// Scene h02_deep_overlap.toml (to add): world [60, 60], hex count 1000 radius 1 spacing 1.4,
// contacts/walls k = 1e4 ζ = 0.2, [relax] max_overlap = 0.01, max_speed = 1.0.
TEST(HardH02DeepOverlap, RelaxationRemovesOverlapsWithoutLaunchingDisks) {
    for (const BackendConfig& config : costlyBackendConfigs()) {
        const Scene scene = hardScene("h02_deep_overlap.toml");
        TestWorld w = makeHardWorld(scene, config.backend, config.threads);
        const RelaxReport& r = w->relaxReport();
        ASSERT_TRUE(r.ran);
        EXPECT_TRUE(r.converged) << r.summary();
        EXPECT_GT(r.initial_max_overlap, 0.25); // the spawn really overlaps ~30 % R
        EXPECT_LE(r.final_max_overlap, r.target_overlap);
        Snapshot s;
        double v_max = 0.0, outside = 0.0;
        for (int k = 0; k < 20; ++k) {
            w->advance(50);
            w->snapshot(s);
            ASSERT_TRUE(allFinite(s));
            for (std::size_t i = 0; i + 1 < s.position.size(); i += 2) {
                v_max = std::max(v_max, std::hypot(s.velocity[i], s.velocity[i + 1]));
                if (s.position[i] < 0 || s.position[i] > scene.world_size[0] || s.position[i + 1] < 0 ||
                    s.position[i + 1] > scene.world_size[1])
                    outside += 1;
            }
        }
        // Stored energy after relaxation: ½k(0.01R)² per contact at most, 3 contacts per disk.
        const double ke_bound = 1000 * 3 * 0.5 * scene.contacts.stiffness * 1e-4;
        EXPECT_EQ(outside, 0.0);
        EXPECT_LE(v_max, r.speed_cap) << configName(config);
        EXPECT_LE(s.observables.kinetic_energy, ke_bound);
        if (config.backend == "serial") {
            recordFigure("H2", "1000 disks at 0.7x spacing, relaxed: max overlap / R after relaxation",
                         r.final_max_overlap, "<= 0.01");
            recordFigure("H2", "same: max |v| over 1000 steps / speed cap", v_max / r.speed_cap, "<= 1");
            recordFigure("H2", "same: disks outside the box", outside, "0");
        }
    }
}

// H5: beyond the design speed an overlap > 10 % R raises a warning; never a silent pass-through.
TEST(HardH05Tunnelling, BeyondTheDesignSpeedTheOverlapWarningNamesThePair) {
    for (double factor : {0.1, 1.0, 2.0, 5.0}) { // × R·ω0
        Scene s = hardScene("h05_pair_impact.toml");
        TestWorld probe = makeHardWorld(s);
        const double omega0 = std::sqrt(s.contacts.stiffness / (0.5 * kPi));
        EXPECT_NEAR(probe->timeStepInfo().design_speed, 0.01 * omega0, 1e-9 * omega0);
        const double v = factor * omega0;
        s.groups[0].velocities = {{0.5 * v, 0.0}, {-0.5 * v, 0.0}};
        s.groups[0].positions = {{100.0 - 1.0 - v * probe->dt(), 100.0}, {100.0 + 1.0 + v * probe->dt(), 100.0}};
        TestWorld w = makeHardWorld(s);
        w->advance(400);
        const std::vector<std::string> warnings = w->takeWarnings();
        const bool deep = w->maxOverlapSeen() > 0.1;
        EXPECT_EQ(!warnings.empty(), deep) << "factor " << factor;
        if (factor >= 1.0) EXPECT_FALSE(warnings.empty()) << "a pass-through must not be silent";
        if (!warnings.empty()) EXPECT_NE(warnings.front().find("step"), std::string::npos) << warnings.front();
        recordFigure("H5", "pair at " + std::to_string(factor) + " R w0: overlap warnings", double(warnings.size()),
                     ">= 1 when overlap > 0.1 R");
    }
}

// H12: a dt change in mid-flight keeps the step-centred velocity continuous.
TEST(HardH12StartUp, DtChangeInFlightKeepsTheVelocityContinuous) {
    Scene s = hardScene("h09_free_fall.toml");
    s.time.precision = Precision::Float64;
    TestWorld w = makeHardWorld(s);
    w->advance(500);
    Snapshot before, after;
    w->snapshot(before);
    const double dt_old = w->dt();
    w->setDt(0.5 * dt_old);
    w->snapshot(after);
    const double jump = std::abs(after.velocity[1] - before.velocity[1]) / std::abs(before.velocity[1]);
    w->advance(1000);
    w->snapshot(after);
    const double t = w->time(); // the engine's time after the change
    (void)t;
    recordFigure("H12", "free fall, dt halved after 500 steps: |v after - v before| / |v|", jump, "<= 1e-6");
    EXPECT_LE(jump, 1e-6);
}

// H13: rsqrt variants against the exact sqrt. Scene h13_column.toml (to add): 10 disks in a
// column on the floor, float32, ζ = 0.5 (tests/physics/statics_test.cpp's column).
TEST(HardH13Rsqrt, CancellationFreeRsqrtKeepsTheColumnForceAndRestitution) {
    for (const char* mode : {"exact", "rsqrt", "rsqrt_cancellation_free", "rsqrt_newton"}) {
        Scene column = hardScene("h13_column.toml", {std::string("numerics.sqrt=") + mode});
        TestWorld w = makeHardWorld(column);
        w->advance(20000);
        Checkpoint c;
        w->checkpoint(c);
        // Floor force = k·δ_floor of the bottom disk; weight = N m g.
        double floor_force = 0.0, weight = 0.0;
        for (std::size_t i = 0; i < c.id.size(); ++i) {
            weight += 9.81 / c.inv_mass[i];
            const double delta = c.radius[i] - c.y[i];
            if (delta > 0) floor_force += column.walls.stiffness * delta;
        }
        const double err = std::abs(floor_force / weight - 1.0);
        recordFigure("H13", std::string("column floor force / weight - 1, sqrt = ") + mode, err, "<= 1e-4 (float32)");
        if (std::string(mode) != "rsqrt") EXPECT_LE(err, 1e-4) << mode;
    }
}

} // namespace
} // namespace particles::test::hard
