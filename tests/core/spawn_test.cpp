// Spawning (core/spawn.cpp) seen through the engine: the positions, velocities, radii and masses
// a scene's groups create at step 0, in id order (scene order), and the errors for what cannot
// be spawned (ConfigError naming the group).
//
// Scenes run in float64 without effects unless said otherwise, so step-0 state is the spawned
// state up to the displacement round trip v·dt/dt.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "core/spawn.hpp"
#include "particles/errors.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string world(double w, double h, const char* precision = "float64") {
    return "[world]\nsize = [" + std::to_string(w) + ", " + std::to_string(h) + "]\n\n[time]\ndt = 1e-3\nprecision = \"" +
           precision + "\"\n\n";
}

struct State {
    Snapshot snapshot;
    ParticleConstants constants;
    std::size_t size() const { return constants.radius.size(); }
    double x(std::size_t i) const { return snapshot.position[2 * i]; }
    double y(std::size_t i) const { return snapshot.position[2 * i + 1]; }
    double vx(std::size_t i) const { return snapshot.velocity[2 * i]; }
    double vy(std::size_t i) const { return snapshot.velocity[2 * i + 1]; }
    double r(std::size_t i) const { return constants.radius[i]; }
    double m(std::size_t i) const { return constants.mass[i]; }
};

State stateOf(Simulation& sim) {
    State s;
    sim.snapshot(s.snapshot);
    s.constants = sim.constants();
    return s;
}

State spawn(const std::string& toml, SimulationOptions options = {}) {
    TestWorld w = makeWorld(toml, "serial", 1, options);
    return stateOf(*w.sim);
}

/// The ConfigError message of building `toml`, or "" when it builds.
std::string spawnError(const std::string& toml, SimulationOptions options = {}) {
    try {
        (void)makeWorld(toml, "serial", 1, options);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

std::string spawnError(const Scene& scene, SimulationOptions options = {}) {
    auto executor = makeExecutor("serial", 1);
    try {
        (void)Simulation::create(scene, *executor, options);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

/// 1-based line of the n-th occurrence of `needle` (n from 1).
int lineOf(const std::string& text, const std::string& needle, int n) {
    std::size_t at = std::string::npos;
    for (int k = 0; k < n; ++k) at = text.find(needle, at == std::string::npos ? 0 : at + 1);
    return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

#define EXPECT_CONTAINS(text, part) \
    EXPECT_NE(std::string(text).find(part), std::string::npos) << "'" << (text) << "' lacks '" << (part) << "'"

// --- lattice and hex --------------------------------------------------------------------------

TEST(Spawn, LatticeRowsFromTheBottomLeftWithTheGivenSpacing) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "lattice"
count = 23
radius = 1.0
density = 2.0
spacing = 10.0
region = [0.0, 20.0, 100.0, 100.0]
)");
    ASSERT_EQ(s.size(), 23u);
    // First site at the region's corner plus one radius; ten sites per row (x = 1 … 91).
    for (std::size_t i = 0; i < s.size(); ++i) {
        SCOPED_TRACE(i);
        const std::size_t row = i / 10, col = i % 10;
        EXPECT_NEAR(s.x(i), 1.0 + 10.0 * col, 1e-12);
        EXPECT_NEAR(s.y(i), 21.0 + 10.0 * row, 1e-12);
        EXPECT_DOUBLE_EQ(s.r(i), 1.0);
        EXPECT_DOUBLE_EQ(s.m(i), 2.0 * kPi);
        EXPECT_EQ(s.vx(i), 0.0);
        EXPECT_EQ(s.vy(i), 0.0);
    }
}

TEST(Spawn, LatticeDefaultSpacingIsTwoPointTwoRadii) {
    // spacing 0 (absent) = 1.1 · the largest diameter.
    const State s = spawn(world(100, 100) + R"(
[[particles]]
count = 5
radius = [1.0, 2.0]
region = [10.0, 10.0, 100.0, 100.0]
)");
    ASSERT_EQ(s.size(), 5u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_NEAR(s.x(i), 12.0 + 4.4 * i, 1e-12) << i;
        EXPECT_NEAR(s.y(i), 12.0, 1e-12) << i;
    }
}

TEST(Spawn, LatticeFillsExactlyToCapacity) {
    // Sites at 1, 3, …, 9: 5 × 5 = 25 fit a 10 × 10 region at spacing 2 with r = 1, 26 do not.
    const std::string head = world(10, 10);
    const std::string group = "\n[[particles]]\nradius = 1.0\nspacing = 2.0\ncount = ";
    const State s = spawn(head + group + "25\n");
    ASSERT_EQ(s.size(), 25u);
    EXPECT_NEAR(s.x(24), 9.0, 1e-12);
    EXPECT_NEAR(s.y(24), 9.0, 1e-12);
    const std::string err = spawnError(head + group + "26\n");
    EXPECT_CONTAINS(err, "do not fit");
    EXPECT_CONTAINS(err, "room for 25");
}

TEST(Spawn, HexOddRowsAreOffsetByHalfASpacing) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "hex"
count = 25
radius = 1.0
spacing = 10.0
region = [0.0, 0.0, 100.0, 100.0]
)");
    ASSERT_EQ(s.size(), 25u);
    const double row_pitch = 10.0 * std::sqrt(3.0) / 2.0;
    // Row 0: x = 1 … 91 (10 sites); row 1: x = 6 … 96 (10, offset 5); row 2: x = 1 … 41 (5).
    for (std::size_t i = 0; i < s.size(); ++i) {
        SCOPED_TRACE(i);
        const std::size_t row = i / 10, col = i % 10;
        const double offset = row % 2 == 1 ? 5.0 : 0.0;
        EXPECT_NEAR(s.x(i), 1.0 + offset + 10.0 * col, 1e-12);
        EXPECT_NEAR(s.y(i), 1.0 + row_pitch * row, 1e-12);
    }
    // Nearest neighbours are one spacing apart, in the row and across rows.
    EXPECT_NEAR(std::hypot(s.x(10) - s.x(0), s.y(10) - s.y(0)), 10.0, 1e-12);
    EXPECT_NEAR(std::hypot(s.x(10) - s.x(1), s.y(10) - s.y(1)), 10.0, 1e-12);
}

TEST(Spawn, HexOffsetRowHoldsOneSiteLessWhenTheRegionIsTight) {
    // Region width 22 with r = 1, spacing 10: row 0 holds x = 1, 11, 21, the offset row only
    // x = 6, 16 (26 would poke out), so rows hold 3, 2, 3, … sites.
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "hex"
count = 7
radius = 1.0
spacing = 10.0
region = [0.0, 0.0, 22.0, 100.0]
)");
    ASSERT_EQ(s.size(), 7u);
    const double expected_x[] = {1, 11, 21, 6, 16, 1, 11};
    const double expected_row[] = {0, 0, 0, 1, 1, 2, 2};
    for (std::size_t i = 0; i < 7; ++i) {
        EXPECT_NEAR(s.x(i), expected_x[i], 1e-12) << i;
        EXPECT_NEAR(s.y(i), 1.0 + expected_row[i] * 10.0 * std::sqrt(3.0) / 2.0, 1e-12) << i;
    }
}

TEST(Spawn, GroupsGetIdsInSceneOrder) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
count = 3
radius = 1.0
spacing = 5.0
region = [0.0, 0.0, 100.0, 10.0]

[[particles]]
spawn = "list"
positions = [[50.0, 50.0], [60.0, 50.0]]
radius = 2.0
)");
    ASSERT_EQ(s.size(), 5u);
    EXPECT_NEAR(s.x(2), 11.0, 1e-12);
    EXPECT_DOUBLE_EQ(s.x(3), 50.0);
    EXPECT_DOUBLE_EQ(s.x(4), 60.0);
    EXPECT_DOUBLE_EQ(s.r(3), 2.0);
}

// --- random -----------------------------------------------------------------------------------

const char* kRandomGroup = R"(
[[particles]]
spawn = "random"
count = 400
radius = [0.5, 1.5]
density = 1.0
region = [10.0, 20.0, 90.0, 80.0]
)";

TEST(Spawn, RandomDisksDoNotOverlapAndStayInsideTheRegion) {
    const State s = spawn(world(100, 100) + kRandomGroup + "seed = 11\n");
    ASSERT_EQ(s.size(), 400u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        SCOPED_TRACE(i);
        EXPECT_GE(s.x(i) - s.r(i), 10.0 - 1e-12);
        EXPECT_LE(s.x(i) + s.r(i), 90.0 + 1e-12);
        EXPECT_GE(s.y(i) - s.r(i), 20.0 - 1e-12);
        EXPECT_LE(s.y(i) + s.r(i), 80.0 + 1e-12);
    }
    int overlaps = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            const double d = std::hypot(s.x(j) - s.x(i), s.y(j) - s.y(i));
            if (d < s.r(i) + s.r(j) - 1e-12) ++overlaps;
        }
    EXPECT_EQ(overlaps, 0);
}

TEST(Spawn, RadiusSpreadStaysWithinMinMaxAndMassFollowsDensity) {
    const State s = spawn(world(100, 100) + kRandomGroup + "seed = 5\n");
    double lo = 1e9, hi = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_GE(s.r(i), 0.5);
        EXPECT_LE(s.r(i), 1.5);
        lo = std::min(lo, s.r(i));
        hi = std::max(hi, s.r(i));
        EXPECT_NEAR(s.m(i), kPi * s.r(i) * s.r(i), 1e-12 * s.m(i));
    }
    // A uniform spread over 400 draws covers most of the interval.
    EXPECT_LT(lo, 0.6);
    EXPECT_GT(hi, 1.4);
}

TEST(Spawn, RandomIsReproducibleBySeed) {
    const State a = spawn(world(100, 100) + kRandomGroup + "seed = 42\n");
    const State b = spawn(world(100, 100) + kRandomGroup + "seed = 42\n");
    const State c = spawn(world(100, 100) + kRandomGroup + "seed = 43\n");
    EXPECT_EQ(a.snapshot.position, b.snapshot.position);
    EXPECT_EQ(a.constants.radius, b.constants.radius);
    EXPECT_NE(a.snapshot.position, c.snapshot.position);
    EXPECT_NE(a.constants.radius, c.constants.radius);
    // On any backend: spawning is serial and seeded, never thread-dependent.
    for (const auto& config : allBackendConfigs()) {
        TestWorld w = makeWorld(world(100, 100) + kRandomGroup + "seed = 42\n", config.backend, config.threads);
        EXPECT_EQ(stateOf(*w.sim).snapshot.position, a.snapshot.position) << config.backend << " x " << config.threads;
    }
}

TEST(Spawn, RandomAvoidsDisksOfEarlierGroups) {
    const State s = spawn(world(60, 60) + R"(
[[particles]]
spawn = "hex"
count = 200
radius = 1.0
spacing = 3.0
region = [0.0, 0.0, 60.0, 60.0]

[[particles]]
spawn = "random"
count = 150
radius = 0.4
region = [0.0, 0.0, 60.0, 60.0]
seed = 9
)");
    ASSERT_EQ(s.size(), 350u);
    int overlaps = 0;
    for (std::size_t i = 0; i < 200; ++i)
        for (std::size_t j = 200; j < s.size(); ++j)
            if (std::hypot(s.x(j) - s.x(i), s.y(j) - s.y(i)) < s.r(i) + s.r(j) - 1e-12) ++overlaps;
    EXPECT_EQ(overlaps, 0);
}

TEST(Spawn, RandomThatCannotPlaceADiskNamesTheGroup) {
    const std::string err = spawnError(world(100, 100) + R"(
[[particles]]
count = 1
radius = 1.0

[[particles]]
spawn = "random"
count = 500
radius = 1.0
region = [0.0, 0.0, 20.0, 20.0]
)");
    EXPECT_CONTAINS(err, "test.toml:");
    EXPECT_CONTAINS(err, "particles[1]");
    EXPECT_CONTAINS(err, "without overlap");
}

// --- list -------------------------------------------------------------------------------------

TEST(Spawn, ListVelocitiesAreTheReportedVelocitiesAtStepZero) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "list"
positions = [[10.0, 50.0], [12.5, 50.0], [40.0, 60.0]]
velocities = [[1.0, 0.0], [-1.0, 0.5], [0.25, -3.0]]
radii = [1.0, 1.5, 0.5]
density = 3.0
)");
    ASSERT_EQ(s.size(), 3u);
    const double px[] = {10.0, 12.5, 40.0}, py[] = {50.0, 50.0, 60.0};
    const double vx[] = {1.0, -1.0, 0.25}, vy[] = {0.0, 0.5, -3.0}, r[] = {1.0, 1.5, 0.5};
    for (std::size_t i = 0; i < 3; ++i) {
        SCOPED_TRACE(i);
        EXPECT_EQ(s.x(i), px[i]);
        EXPECT_EQ(s.y(i), py[i]);
        EXPECT_NEAR(s.vx(i), vx[i], 1e-12);
        EXPECT_NEAR(s.vy(i), vy[i], 1e-12);
        EXPECT_EQ(s.r(i), r[i]);
        EXPECT_NEAR(s.m(i), 3.0 * kPi * r[i] * r[i], 1e-12);
    }
}

TEST(Spawn, ListVelocitiesHoldUnderForcesAtStepZero) {
    // With gravity and two overlapping disks pushing apart, the step-centred velocity at step 0
    // is still v0 (docs/numerics.md H12: d_0 = v0·dt − ½·a_0·dt²).
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "list"
positions = [[50.0, 50.0], [51.8, 50.0]]
velocities = [[2.0, 1.0], [-2.0, 0.0]]
radius = 1.0

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e3
damping = 1.0
)");
    ASSERT_EQ(s.size(), 2u);
    EXPECT_NEAR(s.vx(0), 2.0, 1e-9);
    EXPECT_NEAR(s.vy(0), 1.0, 1e-9);
    EXPECT_NEAR(s.vx(1), -2.0, 1e-9);
    EXPECT_NEAR(s.vy(1), 0.0, 1e-9);
}

TEST(Spawn, GroupVelocityAppliesToEveryDisk) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
count = 6
radius = 1.0
velocity = [3.0, -4.0]

[[particles]]
spawn = "list"
positions = [[50.0, 50.0]]
velocity = [-1.0, 2.0]
)");
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_NEAR(s.vx(i), 3.0, 1e-12);
        EXPECT_NEAR(s.vy(i), -4.0, 1e-12);
    }
    EXPECT_NEAR(s.vx(6), -1.0, 1e-12);
    EXPECT_NEAR(s.vy(6), 2.0, 1e-12);
}

// --- random initial velocities (issue 14, item 11) ---------------------------------------------

/// The spawned state itself (core/spawn.cpp), before the engine's v·dt/dt round trip.
detail::SpawnedParticles spawned(const std::string& toml) {
    return detail::spawnParticles(parseScene(toml, "spawn.toml"), {});
}

/// Sample mean, standard deviation and kurtosis (E[(x − μ)⁴]/σ⁴, 3 for a Gaussian).
struct Moments {
    double mean = 0.0, sd = 0.0, kurtosis = 0.0;
};
Moments moments(const std::vector<double>& v) {
    Moments m;
    for (double x : v) m.mean += x;
    m.mean /= static_cast<double>(v.size());
    double m2 = 0.0, m4 = 0.0;
    for (double x : v) {
        const double d = (x - m.mean) * (x - m.mean);
        m2 += d;
        m4 += d * d;
    }
    m2 /= static_cast<double>(v.size());
    m4 /= static_cast<double>(v.size());
    m.sd = std::sqrt(m2);
    m.kurtosis = m4 / (m2 * m2);
    return m;
}

constexpr const char* kSpreadGroup = R"(
[[particles]]
count = 20000
radius = 0.45
spacing = 1.0
velocity = [3.0, -4.0]
velocity_spread = 2.0
)";

// velocity_spread = σ: each component is the group's velocity plus a Gaussian of deviation σ,
// independent between components and disks. N = 20000: the bounds are 4 standard errors.
TEST(Spawn, VelocitySpreadGivesEachComponentTheGroupsMeanAndDeviation) {
    const auto p = spawned(world(200, 200) + kSpreadGroup);
    ASSERT_EQ(p.size(), 20000u);
    const double n = static_cast<double>(p.size());
    const Moments x = moments(p.vx), y = moments(p.vy);
    EXPECT_NEAR(x.mean, 3.0, 4 * 2.0 / std::sqrt(n));
    EXPECT_NEAR(y.mean, -4.0, 4 * 2.0 / std::sqrt(n));
    EXPECT_NEAR(x.sd, 2.0, 4 * 2.0 / std::sqrt(2 * n));
    EXPECT_NEAR(y.sd, 2.0, 4 * 2.0 / std::sqrt(2 * n));
    EXPECT_NEAR(x.kurtosis, 3.0, 4 * std::sqrt(24.0 / n)); // Gaussian tails, not uniform (1.8)
    EXPECT_NEAR(y.kurtosis, 3.0, 4 * std::sqrt(24.0 / n));
    double within = 0.0, correlation = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        within += std::abs(p.vx[i] - 3.0) < 2.0 ? 1.0 : 0.0;
        correlation += (p.vx[i] - x.mean) * (p.vy[i] - y.mean);
    }
    EXPECT_NEAR(within / n, 0.682689, 4 * std::sqrt(0.68 * 0.32 / n)); // P(|z| < 1)
    EXPECT_NEAR(correlation / (n * x.sd * y.sd), 0.0, 4 / std::sqrt(n));
    // Neighbours are independent too: no correlation between disk i and disk i + 1.
    double lag = 0.0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) lag += (p.vx[i] - x.mean) * (p.vx[i + 1] - x.mean);
    EXPECT_NEAR(lag / ((n - 1) * x.sd * x.sd), 0.0, 4 / std::sqrt(n));
}

// temperature = T (k_B = 1): σ = √(T/m) per disk, so that ⟨½ m v_x²⟩ = ½ T for light and heavy
// disks alike (equipartition), whatever the radius spread.
TEST(Spawn, TemperatureGivesEveryDiskTheSameMeanKineticEnergy) {
    const auto p = spawned(world(300, 300) + R"(
[[particles]]
count = 20000
radius = [0.5, 1.0]
spacing = 2.1
density = 2.0
temperature = 5.0
)");
    ASSERT_EQ(p.size(), 20000u);
    std::vector<std::size_t> order(p.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.mass[a] < p.mass[b]; });
    const std::size_t half = order.size() / 2;
    for (const auto& [first, last, name] : {std::tuple{std::size_t{0}, half, "light half"},
                                            std::tuple{half, order.size(), "heavy half"}}) {
        SCOPED_TRACE(name);
        double energy = 0.0, vx = 0.0;
        for (std::size_t k = first; k < last; ++k) {
            const std::size_t i = order[k];
            energy += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
            vx += p.vx[i];
        }
        const double count = static_cast<double>(last - first);
        // Σ of 2·count χ²₁ terms / 2: relative standard error 1/√count.
        EXPECT_NEAR(energy / count, 5.0, 5.0 * 4 / std::sqrt(count));
        EXPECT_NEAR(vx / count, 0.0, 4 * std::sqrt(5.0 / p.mass[order[first]] / count));
    }
    // Disk by disk: v·√(m/T) is a standard normal deviate, so light disks move faster (σ ∝ 1/√m).
    std::vector<double> z;
    for (std::size_t i = 0; i < p.size(); ++i) z.push_back(p.vy[i] * std::sqrt(p.mass[i] / 5.0));
    const Moments m = moments(z);
    const double n = static_cast<double>(z.size());
    EXPECT_NEAR(m.mean, 0.0, 4 / std::sqrt(n));
    EXPECT_NEAR(m.sd, 1.0, 4 / std::sqrt(2 * n));
    EXPECT_NEAR(m.kurtosis, 3.0, 4 * std::sqrt(24.0 / n));
}

// The velocities come from the group's seed on a stream of their own: the same seed gives the same
// velocities bit for bit (on every backend: spawning is serial), another seed others, and turning
// them on moves no disk and changes no radius.
TEST(Spawn, RandomVelocitiesAreReproducibleBySeedAndMoveNoDisk) {
    const std::string group = "[[particles]]\nspawn = \"random\"\ncount = 300\nradius = [0.5, 1.0]\n";
    const auto a = spawned(world(100, 100) + group + "velocity_spread = 1.5\nseed = 42\n");
    const auto b = spawned(world(100, 100) + group + "velocity_spread = 1.5\nseed = 42\n");
    const auto c = spawned(world(100, 100) + group + "velocity_spread = 1.5\nseed = 43\n");
    const auto still = spawned(world(100, 100) + group + "seed = 42\n");
    EXPECT_EQ(a.vx, b.vx);
    EXPECT_EQ(a.vy, b.vy);
    EXPECT_NE(a.vx, c.vx);
    EXPECT_EQ(a.x, still.x);
    EXPECT_EQ(a.y, still.y);
    EXPECT_EQ(a.radius, still.radius);
    EXPECT_EQ(still.vx, std::vector<double>(300, 0.0));
    const State reference = spawn(world(100, 100) + group + "velocity_spread = 1.5\nseed = 42\n");
    for (const auto& config : allBackendConfigs()) {
        TestWorld w = makeWorld(world(100, 100) + group + "velocity_spread = 1.5\nseed = 42\n", config.backend, config.threads);
        EXPECT_EQ(stateOf(*w.sim).snapshot.velocity, reference.snapshot.velocity) << config.backend << " x " << config.threads;
    }
    // In the engine, step 0 reports them (up to the v·dt/dt round trip).
    for (std::size_t i = 0; i < 300; ++i) EXPECT_NEAR(reference.vx(i), a.vx[i], 1e-12);
}

// The same on every platform: the deviates are Marsaglia's polar method on splitmix64 with a log
// of IEEE-754 arithmetic only (core/spawn.cpp), no libm transcendental, no std::normal_distribution.
// These bits were printed by this implementation; a platform or a change that gives others fails.
TEST(Spawn, RandomVelocitiesArePinnedBitForBit) {
    const auto p = spawned(world(100, 100) + R"(
[[particles]]
spawn = "list"
positions = [[10.0, 10.0], [20.0, 10.0], [30.0, 10.0], [40.0, 10.0]]
velocities = [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
velocity_spread = 1.0
seed = 1
)");
    ASSERT_EQ(p.size(), 4u);
    // (1, 0) and (0, 1) plus the deviates; disks 2 and 3 have the deviates alone.
    const std::vector<double> vx{0x1.a72bfbad66adfp+0, 0x1.6b3078d71d3c2p+0, -0x1.2e37cbc524a8ep+0, -0x1.45b0255bc9fe5p-2};
    const std::vector<double> vy{0x1.18915a4648bb9p-3, -0x1.2dbf851a7d53ap-1, -0x1.b4613474706dep+0, 0x1.f147c5f93a31ep-1};
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(p.vx[i], vx[i]) << i << ": " << std::hexfloat << p.vx[i];
        EXPECT_EQ(p.vy[i], vy[i]) << i << ": " << std::hexfloat << p.vy[i];
    }
}

TEST(Spawn, VelocitySpreadAndTemperatureAreCheckedByTheParser) {
    const std::string base = world(100, 100) + "[[particles]]\ncount = 4\n";
    auto error = [](const std::string& toml) {
        try {
            (void)parseScene(toml, "scene.toml");
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_CONTAINS(error(base + "velocity_spread = 1.0\ntemperature = 2.0\n"), "particles[0].temperature");
    EXPECT_CONTAINS(error(base + "velocity_spread = 1.0\ntemperature = 2.0\n"), "not both");
    EXPECT_CONTAINS(error(base + "velocity_spread = -1.0\n"), "particles[0].velocity_spread");
    EXPECT_CONTAINS(error(base + "temperature = inf\n"), "must be finite");
    // A file group's velocities are the file's.
    EXPECT_CONTAINS(error(world(100, 100) + "[[particles]]\nspawn = \"file\"\nfile = \"a.h5\"\ntemperature = 1.0\n"),
                    "not used with spawn = \"file\"");
    // The resolved scene writes the one in use, and reads back the same.
    for (const char* key : {"velocity_spread = 0.5\n", "temperature = 0.25\n", ""}) {
        SCOPED_TRACE(key);
        const Scene s = parseScene(base + key, "scene.toml");
        const std::string text = sceneToToml(s);
        const Scene back = parseScene(text, "resolved.toml");
        EXPECT_EQ(back.groups[0].velocity_spread, s.groups[0].velocity_spread);
        EXPECT_EQ(back.groups[0].temperature, s.groups[0].temperature);
        const std::string again = sceneToToml(back);
        EXPECT_EQ(again.substr(again.find('\n')), text.substr(text.find('\n'))); // after the header naming the source
        EXPECT_CONTAINS(text, std::string(*key != '\0' ? key : "velocity_spread = 0.0\n"));
    }
}

// --- what does not fit ------------------------------------------------------------------------

TEST(Spawn, LatticeThatDoesNotFitNamesTheGroup) {
    const std::string toml = world(100, 100) + R"(
[[particles]]
count = 2
radius = 1.0

[[particles]]
spawn = "hex"
count = 100000
radius = 1.0
region = [0.0, 0.0, 50.0, 50.0]
)";
    const std::string err = spawnError(toml);
    // The line of the second [[particles]] header.
    EXPECT_CONTAINS(err, "test.toml:" + std::to_string(lineOf(toml, "[[particles]]", 2)) + ": particles[1]");
    EXPECT_CONTAINS(err, "particles[1]");
    EXPECT_CONTAINS(err, "do not fit");
    EXPECT_CONTAINS(err, "hex");
}

TEST(Spawn, RegionNarrowerThanADiskDoesNotFit) {
    const std::string err = spawnError(world(100, 100) + R"(
[[particles]]
count = 1
radius = 2.0
region = [0.0, 0.0, 3.0, 50.0]
)");
    EXPECT_CONTAINS(err, "particles[0]");
    EXPECT_CONTAINS(err, "do not fit");
}

TEST(Spawn, DiskLargerThanTheWorldDoesNotFit) {
    const std::string err = spawnError(world(10, 100) + R"(
[[particles]]
count = 1
radius = 6.0
)");
    EXPECT_CONTAINS(err, "particles[0].radius");
    EXPECT_CONTAINS(err, "do not fit");
}

TEST(Spawn, ListPositionOutsideTheWorldIsRejected) {
    // By the parser, with the entry's key…
    try {
        (void)parseScene(world(100, 100) + "[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0], [101.0, 5.0]]\n",
                         "test.toml");
        ADD_FAILURE() << "no ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_CONTAINS(e.what(), "particles[0].positions[1]");
        EXPECT_CONTAINS(e.what(), "outside the world");
    }
    // …and by the engine for a scene built in code.
    Scene scene = parseScene(world(100, 100) + "[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0]]\n", "test.toml");
    scene.groups[0].positions.push_back({50.0, -0.5});
    scene.groups[0].count = 2;
    const std::string err = spawnError(scene);
    EXPECT_CONTAINS(err, "particles[0]");
    EXPECT_CONTAINS(err, "outside the world");
}

TEST(Spawn, NonFiniteListVelocityIsRejected) {
    FpTrapsOff traps_off; // the NaN is the input here
    Scene scene = parseScene(world(100, 100) + "[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0]]\n", "test.toml");
    scene.groups[0].velocities = {{std::nan(""), 0.0}};
    const std::string err = spawnError(scene);
    EXPECT_CONTAINS(err, "particles[0]");
    EXPECT_CONTAINS(err, "non-finite");
}

TEST(Spawn, DisksOnTheWorldsEdgeAreInside) {
    const State s = spawn(world(100, 100) + R"(
[[particles]]
spawn = "list"
positions = [[0.0, 0.0], [100.0, 100.0], [0.0, 100.0]]
radius = 1.0
)");
    EXPECT_EQ(s.size(), 3u);
}

// --- file -------------------------------------------------------------------------------------

const char* kFileGroup = R"(
[[particles]]
spawn = "file"
file = "frame.h5"
)";

LoadedFrame threeDisks() {
    LoadedFrame f;
    f.position = {10.0, 20.0, 30.0, 40.0, 55.5, 60.25};
    f.velocity = {1.0, 2.0, -3.0, 0.5, 0.0, -1.0};
    f.radius = {1.0, 2.0, 0.5};
    f.mass = {7.0, 8.0, 9.0};
    return f;
}

TEST(Spawn, FileGroupTakesEverythingFromTheFrame) {
    std::string asked;
    SimulationOptions options;
    options.frame_loader = [&asked](const std::string& path, FrameFileFormat) {
        asked = path;
        return threeDisks();
    };
    const State s = spawn(world(100, 100) + kFileGroup, options);
    // The path is resolved against the scene's folder and made absolute.
    EXPECT_TRUE(asked.size() > 9 && asked.substr(asked.size() - 9) == "/frame.h5") << asked;
    EXPECT_EQ(asked.front(), '/');
    const LoadedFrame f = threeDisks();
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s.snapshot.position, f.position);
    for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(s.snapshot.velocity[k], f.velocity[k], 1e-12) << k;
    EXPECT_EQ(s.constants.radius, f.radius);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(s.m(i), f.mass[i], 1e-12 * f.mass[i]);
}

// Issue 15: `format` says what the file is when its extension does not (default "auto").
TEST(Spawn, FileGroupPassesItsFormatToTheLoader) {
    std::vector<FrameFileFormat> asked;
    SimulationOptions options;
    options.frame_loader = [&asked](const std::string&, FrameFileFormat format) {
        asked.push_back(format);
        return threeDisks();
    };
    (void)spawn(world(100, 100) + kFileGroup, options);
    (void)spawn(world(100, 100) + kFileGroup + "format = \"lammps-data\"\n", options);
    (void)spawn(world(100, 100) + kFileGroup + "format = \"gsd\"\n", options);
    EXPECT_EQ(asked, (std::vector<FrameFileFormat>{FrameFileFormat::Auto, FrameFileFormat::LammpsData,
                                                   FrameFileFormat::Gsd}));
    const Scene scene = parseScene(world(100, 100) + kFileGroup + "format = \"h5md\"\n", "test.toml");
    EXPECT_NE(sceneToToml(scene).find("format = \"h5md\""), std::string::npos);
    EXPECT_EQ(sceneToToml(parseScene(world(100, 100) + kFileGroup, "test.toml")).find("format ="), std::string::npos);
    const std::string bad = spawnError(world(100, 100) + kFileGroup + "format = \"xyz\"\n");
    EXPECT_NE(bad.find("particles[0].format: expected one of \"auto\", \"h5md\", \"lammps-data\", \"gsd\""),
              std::string::npos)
        << bad;
}

TEST(Spawn, FileGroupWithoutRadiiAndMassesUsesTheGroup) {
    Scene scene = parseScene(world(100, 100) + kFileGroup, "test.toml");
    scene.groups[0].radius_min = scene.groups[0].radius_max = 0.75;
    scene.groups[0].density = 2.0;
    scene.groups[0].velocity = {4.0, -1.0};
    SimulationOptions options;
    options.frame_loader = [](const std::string&, FrameFileFormat) {
        LoadedFrame f;
        f.position = {10.0, 20.0, 30.0, 40.0};
        return f;
    };
    auto executor = makeExecutor("serial", 1);
    auto sim = Simulation::create(scene, *executor, options);
    const State s = stateOf(*sim);
    ASSERT_EQ(s.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(s.r(i), 0.75);
        EXPECT_NEAR(s.m(i), 2.0 * kPi * 0.75 * 0.75, 1e-12);
        EXPECT_NEAR(s.vx(i), 4.0, 1e-12);
        EXPECT_NEAR(s.vy(i), -1.0, 1e-12);
    }
    EXPECT_EQ(s.x(1), 30.0);
    EXPECT_EQ(s.y(1), 40.0);
}

TEST(Spawn, FileGroupInFloat32RoundsPositionsOnce) {
    SimulationOptions options;
    options.frame_loader = [](const std::string&, FrameFileFormat) {
        LoadedFrame f;
        f.position = {10.1, 20.2};
        return f;
    };
    const State s = spawn(world(100, 100, "float32") + kFileGroup, options);
    EXPECT_EQ(s.x(0), static_cast<double>(10.1f));
    EXPECT_EQ(s.y(0), static_cast<double>(20.2f));
}

TEST(Spawn, FileGroupCountMustMatchTheFrame) {
    SimulationOptions options;
    options.frame_loader = [](const std::string&, FrameFileFormat) { return threeDisks(); };
    const std::string err = spawnError(world(100, 100) + kFileGroup + "count = 4\n", options);
    EXPECT_CONTAINS(err, "particles[0].count");
    EXPECT_CONTAINS(err, "holds 3");
    EXPECT_EQ(spawnError(world(100, 100) + kFileGroup + "count = 3\n", options), "");
}

TEST(Spawn, FileThatCannotBeReadIsAConfigErrorNamingTheKey) {
    SimulationOptions options;
    options.frame_loader = [](const std::string& path, FrameFileFormat) -> LoadedFrame { throw IoError("cannot open '" + path + "'"); };
    const std::string err = spawnError(world(100, 100) + kFileGroup, options);
    EXPECT_CONTAINS(err, "test.toml:");
    EXPECT_CONTAINS(err, "particles[0].file");
    EXPECT_CONTAINS(err, "frame.h5");
}

TEST(Spawn, FileWithoutALoaderIsAConfigError) {
    const std::string err = spawnError(world(100, 100) + kFileGroup);
    EXPECT_CONTAINS(err, "particles[0]");
    EXPECT_CONTAINS(err, "file");
}

TEST(Spawn, FileDiskOutsideTheWorldOrWithBadMassIsRejected) {
    SimulationOptions options;
    options.frame_loader = [](const std::string&, FrameFileFormat) {
        LoadedFrame f = threeDisks();
        f.position[2] = 130.0; // disk 1 at x = 130 in a 100-wide world
        return f;
    };
    std::string err = spawnError(world(100, 100) + kFileGroup, options);
    EXPECT_CONTAINS(err, "particles[0]");
    EXPECT_CONTAINS(err, "disk 1");
    EXPECT_CONTAINS(err, "outside the world");

    options.frame_loader = [](const std::string&, FrameFileFormat) {
        LoadedFrame f = threeDisks();
        f.mass[2] = 0.0;
        return f;
    };
    err = spawnError(world(100, 100) + kFileGroup, options);
    EXPECT_CONTAINS(err, "particles[0].file");
    EXPECT_CONTAINS(err, "disk 2");
}

TEST(Spawn, FileGroupAfterALatticeGroupKeepsSceneOrder) {
    SimulationOptions options;
    options.frame_loader = [](const std::string&, FrameFileFormat) { return threeDisks(); };
    const State s = spawn(world(100, 100) + "[[particles]]\ncount = 2\nradius = 1.0\n" + kFileGroup, options);
    ASSERT_EQ(s.size(), 5u);
    EXPECT_EQ(s.x(2), 10.0);
    EXPECT_EQ(s.r(4), 0.5);
}

} // namespace
} // namespace particles::test
