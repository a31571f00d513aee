// A disk gas in a box (docs/numerics.md §4.3 S3, H8): undamped it keeps its energy over 1e5 steps at
// the default dt; damped it loses it; and every backend × thread count gives the same bits.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

std::string num(double v) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    std::string s(buffer);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // a TOML float, not an integer
    return s;
}

std::string pair(double a, double b) {
    std::string s = "[";
    s += num(a);
    s += ", ";
    s += num(b);
    s += "]";
    return s; // appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "[" + ...
}

/// SplitMix64: the same numbers on every platform (std:: distributions are not specified bit for
/// bit).
struct SplitMix {
    std::uint64_t state;
    double uniform() { // in [−1, 1)
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return 2.0 * static_cast<double>(z >> 11) * 0x1.0p-53 - 1.0;
    }
};

constexpr int kSide = 10;           // 10 × 10 = 100 disks
constexpr double kBox = 40.0;       // area fraction 100π/1600 ≈ 20 %
constexpr double kStiffness = 1e4;  // with m = π: R·ω0 ≈ 80 (pair), 56 (wall)

/// Disks of radius 1 on a lattice of pitch 4, velocities uniform in [−1, 1]²: relative speeds up
/// to ~3, overlaps up to ~4 % R. ζ applies to contacts (m_eff = m/2) and walls (m_eff = m).
std::string gasScene(double zeta, const char* precision = "float64") {
    constexpr double mass = 3.141592653589793;
    SplitMix rng{12345};
    std::string positions, velocities;
    for (int i = 0; i < kSide; ++i) {
        for (int j = 0; j < kSide; ++j) {
            const bool first = positions.empty();
            if (!first) positions += ", ", velocities += ", ";
            positions += pair(2.0 + 4.0 * i, 2.0 + 4.0 * j);
            const double vx = rng.uniform(), vy = rng.uniform();
            velocities += pair(vx, vy);
        }
    }
    const double c_pair = 2.0 * zeta * std::sqrt(kStiffness * 0.5 * mass);
    const double c_wall = 2.0 * zeta * std::sqrt(kStiffness * mass);
    return "[world]\nsize = " + pair(kBox, kBox) + "\n[time]\ndt = \"auto\"\nprecision = \"" + precision +
           "\"\n[[particles]]\nspawn = \"list\"\nradius = 1.0\ndensity = 1.0\npositions = [" + positions +
           "]\nvelocities = [" + velocities + "]\n[contacts]\nstiffness = " + num(kStiffness) +
           "\ndamping = " + num(c_pair) + "\n[walls]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c_wall) +
           "\n";
}

struct EnergyTrace {
    double e0 = 0.0;
    double worst = 0.0; ///< max |E − E0|/E0 over the samples
    double last = 0.0;  ///< (E − E0)/E0 at the end
    double max_overlap = 0.0;
    std::int64_t contacts_seen = 0;
};

EnergyTrace trace(TestWorld& w, std::int64_t steps, std::int64_t every) {
    EnergyTrace t;
    t.e0 = w->observables().total_energy;
    for (std::int64_t k = 0; k < steps; k += every) {
        w->advance(every);
        const Observables o = w->observables();
        const double rel = (o.total_energy - t.e0) / t.e0;
        t.worst = std::max(t.worst, std::abs(rel));
        t.last = rel;
        t.max_overlap = std::max(t.max_overlap, o.max_overlap);
        t.contacts_seen += o.contact_count;
    }
    return t;
}

TEST(Energy, UndampedGasConservesEnergyOver1e5Steps) {
    // ζ = 0 everywhere: position Verlet is symplectic between contact switches, and at t_c/50
    // (0.054·dt_crit of the pile) switching pumps in little (§1.3 [chk]: 1.5e-4 over 1e4 steps
    // for 64 disks). Criterion H8: |E − E0|/E0 ≤ 1e-3 over 1e5 steps at the production dt.
    TestWorld w = makeWorld(gasScene(0.0));
    ASSERT_NEAR(w->timeStepInfo().steps_per_contact, 50.0, 1e-9);
    const auto start = std::chrono::steady_clock::now();
    const EnergyTrace t = trace(w, 100000, 100);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Disk-disk collisions ≈ (contacts open at a sample) × (steps per sample) / (steps per contact).
    const double collisions = static_cast<double>(t.contacts_seen) * 100.0 / 50.0;
    std::printf("[ figures  ] undamped gas, 100 disks, 1e5 steps (%.0f s simulated, %.2f s wall): "
                "max |dE|/E0 %.2e, final %+.2e, max overlap %.3f R, ~%.0f pair collisions\n",
                100000 * w->dt(), seconds, t.worst, t.last, t.max_overlap, collisions);
    EXPECT_LE(t.worst, 1e-3);
    EXPECT_GT(collisions, 500.0) << "the gas must actually collide";
    EXPECT_LT(t.max_overlap, 0.1);
}

TEST(Energy, DampedGasLosesEnergy) {
    // The control that gives the test above its teeth: with ζ = 0.2 each collision keeps only
    // e² ≈ 28 % of the normal relative kinetic energy, so 1e4 steps (~8 s, hundreds of
    // collisions) must lose far more than 1 %.
    TestWorld w = makeWorld(gasScene(0.2));
    const EnergyTrace t = trace(w, 10000, 100);
    std::printf("[ figures  ] damped gas (zeta 0.2), 1e4 steps: energy change %+.3e\n", t.last);
    EXPECT_LT(t.last, -0.01);
    EXPECT_GE(w->observables().total_energy, 0.0);
}

TEST(Energy, GasIsBitIdenticalOnEveryBackendAndThreadCount) {
    // Pair forces are accumulated in a fixed order (two-colour stripes, per-task partial sums),
    // whatever the executor: 2000 steps (~30 collisions per disk) must agree bit for bit.
    for (const char* precision : {"float64", "float32"}) {
        Snapshot reference;
        std::string reference_name;
        for (const BackendConfig& config : allBackendConfigs()) {
            TestWorld w = makeWorld(gasScene(0.1, precision), config.backend, config.threads);
            w->advance(2000);
            Snapshot s;
            w->snapshot(s);
            const std::string name = config.backend + " x" + std::to_string(config.threads) + " " + precision;
            if (reference_name.empty()) {
                reference = s;
                reference_name = name;
                EXPECT_GT(s.observables.kinetic_energy, 0.0);
                continue;
            }
            ASSERT_EQ(s.position.size(), reference.position.size());
            EXPECT_EQ(0, std::memcmp(s.position.data(), reference.position.data(), s.position.size() * sizeof(double)))
                << name << " differs from " << reference_name;
            EXPECT_EQ(0, std::memcmp(s.velocity.data(), reference.velocity.data(), s.velocity.size() * sizeof(double)))
                << name << " differs from " << reference_name;
            EXPECT_EQ(s.observables.total_energy, reference.observables.total_energy) << name;
        }
        std::printf("[ figures  ] %s: %zu backend configs compared with %s\n", precision, allBackendConfigs().size(),
                    reference_name.c_str());
    }
}

} // namespace
} // namespace particles::test
