// Stability hard cases (docs/numerics.md §1, §3): H7 locates the stability limit of one contact and of
// the 6×6 hex box by scanning dt (with force_dt) and compares it with §1.2–1.3; H8 runs a confined
// hex stack undamped for 1e5 steps and lets a damped pile settle under gravity.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "hard_cases/hard_support.hpp"

namespace particles::test::hard {
namespace {

constexpr double kStiffness = 1e4;
constexpr double kMass = kPi;
constexpr double kGravity = 9.81;

/// Deterministic numbers in [−1, 1) (SplitMix64).
struct SplitMix {
    std::uint64_t state;
    double uniform() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return 2.0 * static_cast<double>(z >> 11) * 0x1.0p-53 - 1.0;
    }
};

/// Bisects f in [lo, hi] for the boundary between stable(f) and !stable(f).
template <class Stable>
double locateLimit(Stable stable, double lo, double hi, int iterations) {
    EXPECT_TRUE(stable(lo)) << "must be stable at " << lo << " of the predicted limit";
    EXPECT_FALSE(stable(hi)) << "must diverge at " << hi << " of the predicted limit";
    for (int k = 0; k < iterations; ++k) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

/// Runs `steps` and reports whether the largest deviation from `rest` in the last fifth stays
/// below 100× the deviation after step 1 (a blow-up or escape counts as divergent). Step 1 only:
/// far above the limit the top mode grows 3× per step and would saturate at the box size.
bool staysBounded(TestWorld& w, const std::vector<double>& rest, std::int64_t steps) {
    FpTrapsOff traps; // a diverging run may overflow before the engine stops it
    Snapshot s;
    double early = 0.0, late = 0.0;
    try {
        for (std::int64_t k = 1; k <= steps; ++k) {
            w->advance(1);
            if (k > 1 && k < 4 * steps / 5) continue;
            w->snapshot(s);
            double dev = 0.0;
            for (std::size_t i = 0; i < rest.size(); ++i) dev = std::max(dev, std::abs(s.position[i] - rest[i]));
            if (!std::isfinite(dev)) return false;
            (k == 1 ? early : late) = std::max(k == 1 ? early : late, dev);
        }
    } catch (const SimulationError&) {
        return false;
    }
    return late <= 100.0 * early;
}

// ------------------------------------------------------------------------------------------------
// H7: one contact

TEST(HardH07StiffLimit, SingleContactLimitWithinThreePercentOfTheDampedFormula) {
    // A disk resting on the floor (h15_wall_bounce.toml turned into a floor with gravity), started
    // 1e-3·δ_eq off its rest overlap δ_eq = m·g/k: the contact stays closed until the deviation
    // has grown 1000×, so divergence is judged on the linear contact (a bouncing disk would
    // saturate instead). Wall
    // m_eff = m: ω0 = √(k/m), predicted limit dt = 2(√(1+ζ²) − ζ)/ω0 (§1.2). Criterion: the
    // located limit within ±3 % of it, at ζ = 0, 0.2, 0.5; with the extrapolated dashpot
    // velocity (the default) the limit 2(√(1+4ζ²) − 2ζ)/ω0 of its third-order recurrence.
    const double omega0 = std::sqrt(kStiffness / kMass), delta_eq = kMass * kGravity / kStiffness;
    const std::int64_t steps = smallRun() ? 1000 : 2000;
    double worst = 0.0;
    for (const DashpotVelocity dashpot : {DashpotVelocity::Lagged, DashpotVelocity::Extrapolated})
    for (double zeta : {0.0, 0.2, 0.5}) {
        const bool extrapolated = dashpot == DashpotVelocity::Extrapolated;
        const double predicted = criticalProduct(zeta, extrapolated) / omega0;
        const std::vector<double> rest = {50.0, 1.0 - delta_eq};
        auto stable = [&](double f) {
            Scene s = hardScene("h15_wall_bounce.toml");
            s.walls.sides = {false, false, true, false};
            s.walls.damping = dampingFor(zeta, kStiffness, kMass);
            s.gravity.enabled = true;
            s.gravity.acceleration = {0.0, -kGravity};
            s.groups[0].positions = {{50.0, 1.0 - 0.999 * delta_eq}};
            s.groups[0].velocities = {{0.0, 0.0}};
            s.time.dt_auto = false;
            s.time.dt = f * predicted;
            s.numerics.dashpot_velocity = dashpot;
            SimulationOptions options;
            options.force_dt = true;
            TestWorld w = makeHardWorld(s, "serial", 1, options);
            return staysBounded(w, rest, steps);
        };
        const double located = locateLimit(stable, 0.85, 1.15, 8);
        worst = std::max(worst, std::abs(located - 1.0));
        recordFigure("H7", std::string("disk on a floor, ") + (extrapolated ? "extrapolated" : "lagged") + " dashpot, zeta " +
                               (zeta == 0 ? "0" : zeta == 0.2 ? "0.2" : "0.5") +
                               (extrapolated ? ": located limit / 2(sqrt(1+4z^2)-2z)/w0" : ": located limit / 2(sqrt(1+z^2)-z)/w0"),
                     located, "1 +- 0.03");
        EXPECT_NEAR(located, 1.0, 0.03) << "zeta " << zeta << (extrapolated ? " extrapolated" : " lagged");
    }
    (void)worst;
}

// ------------------------------------------------------------------------------------------------
// H7: the 6×6 hex box

struct BoxEquilibrium {
    std::vector<double> position; ///< N × 2
    double omega_max = 0.0;       ///< top frequency of the closed-contact stiffness (unit: 1/s)
    int contacts = 0;
};

/// Relaxes h07_hex_box.toml to rest (ζ = 0.5 plus drag, which leaves the equilibrium alone),
/// then finds ω_max² = λ_max(K)/m of the normal springs of the closed contacts by power
/// iteration (K: k·n nᵀ per disk pair, k per wall contact).
BoxEquilibrium boxEquilibrium() {
    Scene s = hardScene("h07_hex_box.toml");
    s.contacts.damping = dampingFor(0.5, kStiffness, 0.5 * kMass);
    s.walls.damping = s.contacts.damping;
    s.drag.enabled = true;
    s.drag.coefficient = 20.0;
    TestWorld w = makeHardWorld(s);
    w->advance(6000);
    Snapshot snap;
    w->snapshot(snap);
    BoxEquilibrium eq;
    eq.position = snap.position;
    const std::size_t n = snap.position.size() / 2;
    const double W = s.world_size[0], H = s.world_size[1];
    struct Spring {
        std::size_t i, j; // j == n: a wall
        double nx, ny;
    };
    std::vector<Spring> springs;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = eq.position[2 * i], y = eq.position[2 * i + 1];
        for (std::size_t j = i + 1; j < n; ++j) {
            const double rx = eq.position[2 * j] - x, ry = eq.position[2 * j + 1] - y, d = std::hypot(rx, ry);
            if (d < 2.0) springs.push_back({i, j, rx / d, ry / d});
        }
        if (x < 1.0) springs.push_back({i, n, 1.0, 0.0});
        if (W - x < 1.0) springs.push_back({i, n, 1.0, 0.0});
        if (y < 1.0) springs.push_back({i, n, 0.0, 1.0});
        if (H - y < 1.0) springs.push_back({i, n, 0.0, 1.0});
    }
    eq.contacts = static_cast<int>(springs.size());
    std::vector<double> v(2 * n), kv(2 * n);
    SplitMix rng{7};
    for (double& x : v) x = rng.uniform();
    double lambda = 0.0;
    for (int it = 0; it < 3000; ++it) {
        std::fill(kv.begin(), kv.end(), 0.0);
        for (const Spring& sp : springs) {
            const double ui = v[2 * sp.i] * sp.nx + v[2 * sp.i + 1] * sp.ny;
            const double uj = sp.j < n ? v[2 * sp.j] * sp.nx + v[2 * sp.j + 1] * sp.ny : 0.0;
            const double f = kStiffness * (ui - uj);
            kv[2 * sp.i] += f * sp.nx, kv[2 * sp.i + 1] += f * sp.ny;
            if (sp.j < n) kv[2 * sp.j] -= f * sp.nx, kv[2 * sp.j + 1] -= f * sp.ny;
        }
        double norm = 0.0, dot = 0.0;
        for (std::size_t k = 0; k < v.size(); ++k) norm += kv[k] * kv[k], dot += v[k] * kv[k];
        norm = std::sqrt(norm);
        lambda = dot; // v is unit length: Rayleigh quotient
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = kv[k] / norm;
    }
    eq.omega_max = std::sqrt(lambda / kMass);
    return eq;
}

TEST(HardH07StiffLimit, HexBoxLimitWithinThreePercentAndAutoDtBelowThreeTenths) {
    // The box of §1.3 (33 disks, 4 walls), at rest at its 1 % squeeze, kicked by velocities of
    // 1e-4 m/s (displacements ~1e-6 R, far below every overlap: contacts never switch, the
    // dynamics is linear). Dashpots C = (c/k)·K (walls with the pairs' k and c), so each mode
    // is a §1.2 oscillator and the top one decides: ζ_top = ζ_pair·ω_max/ω_pair, limit
    // dt = 2(√(1+4ζ_top²) − 2ζ_top)/ω_max with the default extrapolated dashpot velocity
    // (§1.2–1.3). Criterion: located within ±3 % at ζ = 0, 0.2, 0.5 (serial bisects; each parallel backend at 2 threads must be stable at 0.97 and
    // diverge at 1.03), and dt = "auto" ≤ 0.3 of the located limit.
    const BoxEquilibrium eq = boxEquilibrium();
    const double omega_pair = std::sqrt(2.0 * kStiffness / kMass);
    recordFigure("H7", "6x6 hex box (33 disks): omega_max^2 m/k of the closed contacts", eq.omega_max * eq.omega_max * kMass / kStiffness,
                 "5.60 (NUMERICS table)");
    EXPECT_NEAR(eq.omega_max * eq.omega_max * kMass / kStiffness, 5.60, 0.1);
    const std::int64_t steps = smallRun() ? 600 : 1000;
    for (double zeta : {0.0, 0.2, 0.5}) {
        const double zeta_top = zeta * eq.omega_max / omega_pair;
        const double predicted = criticalProduct(zeta_top, /*extrapolated=*/true) / eq.omega_max; // the default dashpot
        auto scene = [&](double f) {
            Scene s = hardScene("h07_hex_box.toml");
            s.contacts.damping = dampingFor(zeta, kStiffness, 0.5 * kMass);
            s.walls.damping = s.contacts.damping;
            s.groups[0].positions.clear();
            s.groups[0].velocities.clear();
            SplitMix rng{11};
            for (std::size_t i = 0; i + 1 < eq.position.size(); i += 2) {
                s.groups[0].positions.push_back({eq.position[i], eq.position[i + 1]});
                s.groups[0].velocities.push_back({1e-4 * rng.uniform(), 1e-4 * rng.uniform()});
            }
            if (f > 0) {
                s.time.dt_auto = false;
                s.time.dt = f * predicted;
            }
            return s;
        };
        const std::string z = zeta == 0 ? "0" : zeta == 0.2 ? "0.2" : "0.5";
        for (const BackendConfig& config : costlyBackendConfigs()) {
            auto stable = [&](double f) {
                SimulationOptions options;
                options.force_dt = true;
                TestWorld w = makeHardWorld(scene(f), config.backend, config.threads, options);
                return staysBounded(w, eq.position, steps);
            };
            if (config.backend != "serial") {
                // Parallel backends: the ±3 % bracket itself (the serial run bisects).
                EXPECT_TRUE(stable(0.97)) << "zeta " << zeta << " " << configName(config);
                EXPECT_FALSE(stable(1.03)) << "zeta " << zeta << " " << configName(config);
                continue;
            }
            const double located = locateLimit(stable, 0.85, 1.15, 6);
            EXPECT_NEAR(located, 1.0, 0.03) << "zeta " << zeta << " " << configName(config);
            recordFigure("H7", "hex box, zeta " + z + ": located limit / 2(sqrt(1+4zt^2)-2zt)/w_max", located, "1 +- 0.03");
            TestWorld automatic = makeHardWorld(scene(0.0));
            const double ratio = automatic->dt() / (located * predicted);
            recordFigure("H7", "hex box, zeta " + z + ": dt auto / located limit", ratio, "<= 0.3");
            EXPECT_LE(ratio, 0.3) << "zeta " << zeta;
            // The engine's own dt_critical (the infinite lattice, ω² = 6k/m) must not exceed the
            // box's measured limit: it is meant to be the conservative one.
            EXPECT_LE(automatic->timeStepInfo().dt_critical, located * predicted) << "zeta " << zeta;
        }
    }
}

// ------------------------------------------------------------------------------------------------
// H8: dense pile

TEST(HardH08DensePile, UndampedConfinedHexStackKeepsItsEnergyOver1e5Steps) {
    // h07_hex_box.toml, ζ = 0, every contact squeezed 1 % and shaken by random velocities up to
    // 0.5 m/s (≈ δ·ω0/3: contacts open and close all the time, the §1.3 energy pump). Criterion:
    // |E(t) − E0|/E0 ≤ 1e-3 over 1e5 steps at the default dt. 1e5 steps on serial; each parallel
    // backend (2 threads) runs 1e4 steps and must match serial bit for bit there.
    std::vector<BackendConfig> configs = costlyBackendConfigs();
    std::stable_partition(configs.begin(), configs.end(), [](const BackendConfig& c) { return c.backend == "serial"; });
    const std::int64_t steps = smallRun() ? 10000 : 100000, parallel_steps = 10000;
    double worst = 0.0;
    Snapshot serial_at;
    for (const BackendConfig& config : configs) {
        Scene s = hardScene("h07_hex_box.toml");
        SplitMix rng{5};
        s.groups[0].velocities.clear();
        for (std::size_t i = 0; i < s.groups[0].positions.size(); ++i)
            s.groups[0].velocities.push_back({0.5 * rng.uniform(), 0.5 * rng.uniform()});
        TestWorld w = makeHardWorld(s, config.backend, config.threads);
        const double e0 = w->observables().total_energy;
        double drift = 0.0;
        const std::int64_t n = config.backend == "serial" ? steps : parallel_steps;
        for (std::int64_t k = 0; k < n; k += 100) {
            w->advance(100);
            drift = std::max(drift, std::abs(w->observables().total_energy - e0) / e0);
            if (w->step() == parallel_steps) {
                Snapshot snap;
                w->snapshot(snap);
                if (config.backend == "serial") serial_at = snap;
                else EXPECT_TRUE(snap.position == serial_at.position) << configName(config) << " differs from serial";
            }
        }
        worst = std::max(worst, drift);
        EXPECT_LE(drift, 1e-3) << configName(config);
    }
    recordFigure("H8", std::string("undamped 6x6 hex box shaken, ") + (smallRun() ? "1e4" : "1e5") +
                           " steps at dt auto: max |E - E0|/E0",
                 worst, "<= 1e-3");
}

struct Settled {
    double ke_per_disk = 0.0;     ///< at the end of settling, / (m g R)
    double ke_window_max = 0.0;   ///< max over the further window, / (m g R) per disk
    double ke_window_growth = 0.0; ///< max KE in the window / KE at its start
    double v_max = 0.0;           ///< max |v| at the end, / √(gR)
};

Settled settle(Precision precision, const BackendConfig& config, std::int64_t settle_steps, std::int64_t window) {
    Scene s = hardScene("h08_pile.toml");
    s.time.precision = precision;
    TestWorld w = makeHardWorld(s, config.backend, config.threads);
    const double n = static_cast<double>(w->particleCount()), unit = kMass * kGravity * 1.0;
    w->advance(settle_steps);
    Settled r;
    const double ke0 = w->observables().kinetic_energy;
    r.ke_per_disk = ke0 / n / unit;
    double ke_max = ke0;
    for (std::int64_t k = 0; k < window; k += 100) {
        w->advance(100);
        ke_max = std::max(ke_max, w->observables().kinetic_energy);
    }
    r.ke_window_max = ke_max / n / unit;
    r.ke_window_growth = ke0 > 0 ? ke_max / ke0 : (ke_max > 0 ? INFINITY : 1.0);
    Snapshot snap;
    w->snapshot(snap);
    for (std::size_t i = 0; i + 1 < snap.velocity.size(); i += 2)
        r.v_max = std::max(r.v_max, std::hypot(snap.velocity[i], snap.velocity[i + 1]));
    r.v_max /= std::sqrt(kGravity * 1.0);
    return r;
}

TEST(HardH08DensePile, DampedPileSettlesToRestAndStaysThere) {
    // h08_pile.toml: 28 disks, ζ = 0.5, under gravity. Criterion (float64): after settling,
    // KE per disk < 1e-8·m·g·R and it never grows over 1e4 further steps; max |v| < 1e-6·√(gR).
    // "Never grows" allows round-off: float64 settles to KE ≈ 1e-27 m·g·R per disk, where the
    // sum fluctuates by 1e-5 relative, so growth counts only above 1e-20 m·g·R per disk.
    // Float32: its floor is round-off of x (spacing 1e-6 at y ≈ 10): measured KE per disk
    // 5e-10 m·g·R (meets the 1e-8 bound) and |v| 5e-5·√(gR) (misses 1e-6); asserted: KE < 1e-8,
    // |v| < 5e-4·√(gR) (10× the measured floor). Precision "mixed" (x in float64, the rest
    // float32) removes that floor: it is held to the float64 bounds, with float32's "never grows".
    const std::int64_t settle_steps = smallRun() ? 20000 : 40000, window = 10000;
    for (const BackendConfig& config : costlyBackendConfigs()) {
        const Settled d = settle(Precision::Float64, config, settle_steps, window);
        EXPECT_LT(d.ke_per_disk, 1e-8) << configName(config);
        EXPECT_LT(d.ke_window_max, 1e-8) << configName(config);
        EXPECT_LE(d.ke_window_max, std::max(d.ke_per_disk, 1e-20)) << configName(config) << ": KE grew";
        EXPECT_LT(d.v_max, 1e-6) << configName(config);
        const Settled f = settle(Precision::Float32, config, settle_steps, window);
        EXPECT_LT(f.ke_window_max, 1e-8) << configName(config);
        EXPECT_LT(f.v_max, 5e-4) << configName(config);
        const Settled m = settle(Precision::Mixed, config, settle_steps, window);
        EXPECT_LT(m.ke_per_disk, 1e-8) << configName(config);
        EXPECT_LT(m.ke_window_max, 1e-8) << configName(config);
        EXPECT_LT(m.v_max, 1e-6) << configName(config);
        if (config.backend != "serial") continue;
        recordFigure("H8", "damped pile (28 disks, zeta 0.5) settled, float64: KE per disk / (m g R)", d.ke_per_disk, "< 1e-8");
        recordFigure("H8", "same, max KE over 1e4 further steps / KE at their start", d.ke_window_growth,
                     "<= 1 above the round-off floor 1e-20 m g R");
        recordFigure("H8", "same: max |v| / sqrt(g R)", d.v_max, "< 1e-6");
        recordFigure("H8", "same in float32: max KE per disk / (m g R) over the 1e4 steps", f.ke_window_max,
                     "< 1e-8 (met)");
        recordFigure("H8", "same in float32: max |v| / sqrt(g R)", f.v_max, "< 1e-6: NOT MET in float32 (guard < 5e-4)");
        recordFigure("H8", "same in float32: max KE over the 1e4 steps / KE at their start", f.ke_window_growth,
                     "measured (round-off floor)");
        recordFigure("H8", "same in precision mixed (float64 x): max KE per disk / (m g R) over the 1e4 steps",
                     m.ke_window_max, "< 1e-8");
        recordFigure("H8", "same in precision mixed: max |v| / sqrt(g R)", m.v_max, "< 1e-6");
        recordFigure("H8", "same in precision mixed: max KE over the 1e4 steps / KE at their start", m.ke_window_growth,
                     "measured (round-off floor)");
    }
}

} // namespace
} // namespace particles::test::hard
