// One collision at a time against the analytic linear spring-dashpot (docs/numerics.md §2): two equal
// disks head on, a disk on a wall, coincident centres (H1) and a Galilean boost (H14).
//
// Conventions, stated as §2.2 asks: "unclamped" compares with §2.1 (the contact ends when the
// overlap returns to 0, the dashpot may pull); "clamped" (F = max(F, 0)) compares with the closed
// form of §2.2, computed below. Both run in float64, g = 0, so e and t_c do not depend on v0.
//
// How the contact is timed: positions between contacts move on straight lines (no force), so the
// linear interpolation of the gap |x2 − x1| − 2R between the last step before and the first step
// inside the contact is exact free flight, and so is the one at the exit (§2.4 "linear
// interpolation of the free-flight crossings").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 1.0;
constexpr double kDensity = 1.0;
constexpr double kMass = kDensity * kPi * kRadius * kRadius; // what the engine computes
constexpr double kStiffness = 1e4;
constexpr double kSpeed = 0.5; // closing speed v0: δ_max ≈ v0/ω0 ≈ 0.6 % R for the pair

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

// ------------------------------------------------------------------------------------------------
// Analytic references (docs/numerics.md §2.1, §2.2)

struct Reference {
    double e;          ///< restitution
    double t_c;  ///< time from δ = 0 at entry to δ = 0 at exit (what the gap measures)
    double t_force;    ///< time the force is non-zero (= t_c unclamped)
};

/// §2.1: e = exp(−πζ/√(1−ζ²)), t_c = π/ω_d.
Reference unclampedReference(double zeta, double omega0) {
    const double omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
    const double t_c = kPi / omega_d;
    return {std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)), t_c, t_c};
}

/// §2.2 with β = ζω0: the force vanishes at ω_d·t_f = π − atan2(2βω_d, ω0² − 2β²), and then
/// e = e^{−βt_f}(β sin ω_d t_f − ω_d cos ω_d t_f)/ω_d. After t_f the disks fly apart unforced
/// while still overlapped; F = 0 there means k·δ(t_f) = c·e·v0, so δ reaches 0 after a further
/// c/k = 2ζ/ω0: t_c = t_f + 2ζ/ω0 [der, this file].
Reference clampedReference(double zeta, double omega0) {
    const double beta = zeta * omega0;
    const double omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
    const double t_f = (kPi - std::atan2(2.0 * beta * omega_d, omega0 * omega0 - 2.0 * beta * beta)) / omega_d;
    const double e =
        std::exp(-beta * t_f) * (beta * std::sin(omega_d * t_f) - omega_d * std::cos(omega_d * t_f)) / omega_d;
    return {e, t_f + 2.0 * zeta / omega0, t_f};
}

Reference reference(double zeta, bool clamp, double omega0) {
    return clamp ? clampedReference(zeta, omega0) : unclampedReference(zeta, omega0);
}

/// c = 2ζ√(k·m_eff).
double dampingFor(double zeta, double stiffness, double mass_eff) { return 2.0 * zeta * std::sqrt(stiffness * mass_eff); }

// ------------------------------------------------------------------------------------------------
// Running one collision

struct Measured {
    double e = 0.0;
    double t_contact = 0.0;
    double max_overlap = 0.0;
    double dt = 0.0;
    int contact_steps = 0;
};

/// Follows the gap of one contact step by step and interpolates its two zero crossings.
/// `gap` and `normal_speed` read the state (normal_speed > 0 = separating).
template <class Gap, class Speed>
Measured follow(TestWorld& w, std::int64_t max_steps, Gap gap, Speed normal_speed) {
    Measured m;
    m.dt = w->dt();
    Snapshot s;
    w->snapshot(s);
    const double v_before = normal_speed(s);
    double g_prev = gap(s);
    EXPECT_GT(g_prev, 0.0) << "the disks must start apart";
    double t_in = -1.0, t_out = -1.0;
    for (std::int64_t k = 0; k < max_steps; ++k) {
        w->advance(1);
        w->snapshot(s);
        const double g = gap(s);
        const double t = w->time();
        if (t_in < 0 && g < 0) t_in = t - m.dt + m.dt * g_prev / (g_prev - g);
        if (t_in >= 0 && g < 0) {
            ++m.contact_steps;
            m.max_overlap = std::max(m.max_overlap, -g);
        }
        if (t_in >= 0 && g >= 0 && g_prev < 0) {
            t_out = t - m.dt + m.dt * (-g_prev) / (g - g_prev);
            // No force at this step (no overlap), so the reported velocity is the free flight's.
            m.e = -normal_speed(s) / v_before;
            break;
        }
        g_prev = g;
    }
    EXPECT_GE(t_in, 0.0) << "no contact began";
    EXPECT_GE(t_out, 0.0) << "the contact did not end within " << max_steps << " steps";
    m.t_contact = t_out - t_in;
    return m;
}

struct PairRun {
    double zeta = 0.0;
    bool clamp = false;
    double steps_per_contact = 0.0; ///< 0: dt = "auto"
    double phase = 0.0;             ///< in [0, 1): the initial gap is (2 + phase)·v0·dt
    double boost = 0.0;             ///< whole-scene velocity along x
    bool along_y = false;           ///< collision axis y instead of x
    bool lagged = false;            ///< numerics.dashpot_velocity = "lagged" (the default extrapolates)
};

constexpr double kPairMassEff = 0.5 * kMass;

std::string pairScene(const PairRun& r, double gap, double dt) {
    const double c = dampingFor(r.zeta, kStiffness, kPairMassEff);
    const double half = kRadius + 0.5 * gap;
    const double cx = 100.0, cy = 100.0;
    double x1 = cx, y1 = cy, x2 = cx, y2 = cy;
    double u1 = r.boost, w1 = 0.0, u2 = r.boost, w2 = 0.0;
    if (r.along_y) {
        y1 -= half, y2 += half;
        w1 = 0.5 * kSpeed, w2 = -0.5 * kSpeed;
    } else {
        x1 -= half, x2 += half;
        u1 += 0.5 * kSpeed, u2 -= 0.5 * kSpeed;
    }
    std::string toml = "[world]\nsize = [200.0, 200.0]\n[time]\nprecision = \"float64\"\n";
    toml += dt > 0 ? "dt = " + num(dt) + "\n" : "dt = \"auto\"\n";
    toml += "[[particles]]\nspawn = \"list\"\nradius = " + num(kRadius) + "\ndensity = " + num(kDensity) + "\n";
    toml += "positions = [" + pair(x1, y1) + ", " + pair(x2, y2) + "]\n";
    toml += "velocities = [" + pair(u1, w1) + ", " + pair(u2, w2) + "]\n";
    toml += "[contacts]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c) + "\nclamp = " +
            (r.clamp ? "true" : "false") + "\n";
    if (r.lagged) toml += "[numerics]\ndashpot_velocity = \"lagged\"\n";
    return toml;
}

double pairOmega0() { return std::sqrt(kStiffness / kPairMassEff); }

Measured runPair(const PairRun& r) {
    double dt = 0.0;
    if (r.steps_per_contact > 0) dt = unclampedReference(r.zeta, pairOmega0()).t_c / r.steps_per_contact;
    else dt = makeWorld(pairScene(r, 1.0, 0.0))->dt(); // "auto": read the engine's choice first
    TestWorld w = makeWorld(pairScene(r, (2.0 + r.phase) * kSpeed * dt, dt));
    const int ax = r.along_y ? 1 : 0;
    auto gap = [](const Snapshot& s) {
        return std::hypot(s.position[2] - s.position[0], s.position[3] - s.position[1]) - 2.0 * kRadius;
    };
    auto speed = [ax](const Snapshot& s) { return s.velocity[2 + ax] - s.velocity[ax]; };
    const double n_c = unclampedReference(r.zeta, pairOmega0()).t_c / w->dt();
    return follow(w, static_cast<std::int64_t>(2 * n_c) + 20, gap, speed);
}

/// Impact phases (j + ½)/count: the contact starts at a different point within a step each time.
std::vector<double> phases(int count) {
    std::vector<double> p;
    for (int j = 0; j < count; ++j) p.push_back((j + 0.5) / count);
    return p;
}

double relative(double got, double want) { return (got - want) / want; }

// ------------------------------------------------------------------------------------------------

TEST(CollisionReference, ClampedClosedFormMatchesTheNumericsTable) {
    // docs/numerics.md §2.2 table: e_clamp, t_f/t_c and the plain e, to its 4 printed digits.
    struct Row {
        double zeta, e_clamp, tf_over_tc, e_plain;
    };
    for (const Row& row : {Row{0.05, 0.8588, 0.968, 0.8545}, Row{0.2, 0.5717, 0.872, 0.5266},
                           Row{0.5, 0.2984, 0.667, 0.1630}}) {
        const Reference c = clampedReference(row.zeta, pairOmega0());
        const Reference u = unclampedReference(row.zeta, pairOmega0());
        EXPECT_NEAR(c.e, row.e_clamp, 5e-5) << "zeta " << row.zeta;
        EXPECT_NEAR(c.t_force / u.t_c, row.tf_over_tc, 5e-4) << "zeta " << row.zeta;
        EXPECT_NEAR(u.e, row.e_plain, 5e-5) << "zeta " << row.zeta;
        EXPECT_GT(c.e, u.e) << "cutting the attractive tail must raise e";
    }
    // ζ → 0: both conventions meet at e = 1, t = π/ω0.
    const Reference c0 = clampedReference(0.0, pairOmega0());
    EXPECT_NEAR(c0.e, 1.0, 1e-15);
    EXPECT_NEAR(c0.t_c, kPi / pairOmega0(), 1e-15);
}

// Tolerances from the first-order error of the lagged dashpot (docs/numerics.md §2.4: e and t_c are
// first order at ζ > 0; at ζ = 0 the e error is third order and the t_c error second order,
// 0.41/N_c², i.e. 4.1e-5 at N_c = 100 as the table says). Write each error as C/N_c:
//  - t_c: a clean bias, the same at every impact phase (t_c comes out short). C_t = 0.31 at
//    ζ = 0.2 is the table's 3.1e-3 at N_c = 100.
//  - e: a bias plus a first-order scatter over the impact phase (the dashpot force jumps from 0 to
//    c·v0 when the contact opens, and which fraction of that first step is inside the contact
//    decides the extra impulse). At ζ = 0.2 unclamped the errors are ±0.65/N_c, bimodal, around
//    a mean of −0.2/N_c; the phase mean of |error| is the table's C = 0.63.
// The table's C = 0.039 (ζ = 0.05) and 0.88 (ζ = 0.5) do not match this scheme's unclamped
// errors (0.061 and 2.15 for the phase-mean |error|; 0.88 is close to the *clamped* ζ = 0.5 bias,
// −0.85). The values below were measured over 64 phases at N_c = 50, 100, 200 (constant to ±3 %,
// so first order), by this engine and by an independent 40-line replica of §2.4's scheme, which
// agree to 3 digits. LAMMPS at ζ = 0.56 and t_c/50 (§2.5: −6.0 %) agrees with the larger ζ = 0.5
// figure. Bounds: 1.5·C/N_c plus the ζ = 0 higher-order terms (5e-5 for e, 1.5·0.41/N_c² for t_c).
struct BiasRow {
    double zeta;
    bool clamp;
    double c_e_mean; ///< phase mean of |relative e error| · N_c
    double c_e_max;  ///< largest |relative e error| over the phases · N_c
    double c_t;      ///< |relative t_c error| · N_c
};

constexpr BiasRow kBias[] = {
    {0.0, false, 0.0, 0.0, 0.0},      {0.05, false, 0.061, 0.284, 0.087}, {0.2, false, 0.64, 0.70, 0.32},
    {0.5, false, 2.15, 4.46, 0.63},   {0.0, true, 0.0, 0.0, 0.0},         {0.05, true, 0.086, 0.166, 0.087},
    {0.2, true, 0.35, 0.79, 0.32},    {0.5, true, 1.13, 2.65, 0.81},
};

TEST(Collision, HeadOnPairRestitutionAndContactTimeMatchTheory) {
    constexpr int kPhases = 16;
    for (const BiasRow& row : kBias) {
        const Reference ref = reference(row.zeta, row.clamp, pairOmega0());
        double worst_e = 0.0, worst_t = 0.0, mean_abs_e = 0.0, mean_e = 0.0, n_c = 0.0;
        for (double phase : phases(kPhases)) {
            PairRun run;
            run.zeta = row.zeta;
            run.clamp = row.clamp;
            run.phase = phase;
            const Measured m = runPair(run);
            n_c = unclampedReference(row.zeta, pairOmega0()).t_c / m.dt;
            const double de = relative(m.e, ref.e), dt_c = relative(m.t_contact, ref.t_c);
            mean_e += de / kPhases;
            mean_abs_e += std::abs(de) / kPhases;
            worst_e = std::max(worst_e, std::abs(de));
            worst_t = std::max(worst_t, std::abs(dt_c));
            EXPECT_LT(m.max_overlap, 0.01 * kRadius) << "v0 is meant to stay far below the design speed";
        }
        EXPECT_NEAR(n_c, 50.0, 1e-9) << "dt = \"auto\" should be t_c/50 for this pair";
        std::printf("[ figures  ] pair zeta %.2f %-9s N_c %.0f: e_ref %.6f  e err mean %+.2e |mean| %.2e max %.2e  "
                    "t_ref %.6f t_c err max %.2e\n",
                    row.zeta, row.clamp ? "clamped" : "unclamped", n_c, ref.e, mean_e, mean_abs_e, worst_e, ref.t_c,
                    worst_t);
        const std::string what = "zeta " + std::to_string(row.zeta) + (row.clamp ? " clamped" : " unclamped");
        EXPECT_LE(mean_abs_e, 1.5 * row.c_e_mean / n_c + 5e-5) << what;
        EXPECT_LE(worst_e, 1.5 * row.c_e_max / n_c + 5e-5) << what;
        EXPECT_LE(worst_t, 1.5 * row.c_t / n_c + 1.5 * 0.41 / (n_c * n_c)) << what;
        // By design the lagged dashpot over-damps on average (§2.4): e comes out low.
        if (row.zeta >= 0.2) {
            EXPECT_LT(mean_e, 0.0) << what;
        }
    }
}

/// Least-squares slope of log(err) against log(N).
double logLogSlope(const std::vector<double>& n, const std::vector<double>& err) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double k = static_cast<double>(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
        const double x = std::log(n[i]), y = std::log(err[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

TEST(Collision, ConvergenceOrderMatchesTheDashpotVelocity) {
    // Lagged, the dashpot sees (x_n − x_{n−1})/dt, half a step old: e is first order at ζ > 0
    // and low on average over the impact phases (§2.4). The default adds ½·a_prev·dt, which
    // makes it second order. The phase mean of |error| is fitted. At ζ = 0 there is no dashpot
    // and t_c is second order.
    const std::vector<double> steps = {25, 50, 100, 200};
    constexpr int kPhases = 8;
    for (const bool lagged : {true, false}) {
        std::vector<double> e_err, t_err;
        for (double n_c : steps) {
            double sum_e = 0.0, sum_t = 0.0, signed_e = 0.0;
            for (double phase : phases(kPhases)) {
                PairRun damped{0.2, false, n_c, phase};
                damped.lagged = lagged;
                const Measured m = runPair(damped);
                const double de = relative(m.e, unclampedReference(0.2, pairOmega0()).e);
                sum_e += std::abs(de) / kPhases;
                signed_e += de / kPhases;

                PairRun elastic{0.0, false, n_c, phase};
                elastic.lagged = lagged;
                const Measured m0 = runPair(elastic);
                sum_t += std::abs(relative(m0.t_contact, unclampedReference(0.0, pairOmega0()).t_c)) / kPhases;
            }
            if (lagged) {
                EXPECT_LT(signed_e, 0.0) << "the lagged dashpot over-damps on average: e comes out low (N_c " << n_c << ")";
            }
            e_err.push_back(sum_e);
            t_err.push_back(sum_t);
            std::printf("[ figures  ] %s N_c %5.0f: zeta 0.2 e err %.3e (C = %.3f)   zeta 0 t_c err %.3e\n",
                        lagged ? "lagged      " : "extrapolated", n_c, sum_e, sum_e * n_c, sum_t);
        }
        const double slope_e = -logLogSlope(steps, e_err), slope_t = -logLogSlope(steps, t_err);
        std::printf("[ figures  ] %s order: zeta 0.2 e %.3f   zeta 0 t_c %.3f\n", lagged ? "lagged      " : "extrapolated",
                    slope_e, slope_t);
        EXPECT_GE(slope_e, lagged ? 0.8 : 1.8) << (lagged ? "lagged" : "extrapolated");
        EXPECT_LE(slope_e, lagged ? 1.2 : 2.2) << (lagged ? "lagged" : "extrapolated");
        EXPECT_GE(slope_t, 1.8);
    }
}

TEST(Collision, GalileanBoostLeavesRestitutionAndContactTimeUnchanged) {
    // H14: the force law uses relative positions and velocities only. In float64 a boost of
    // U = 10·v0 shows up through round-off alone (x ≈ 100 + U·t: ~1e-14 absolute per step).
    constexpr double kBoost = 10.0 * kSpeed;
    for (bool along_y : {false, true}) {
        double worst_e = 0.0, worst_t = 0.0;
        for (double phase : phases(8)) {
            PairRun rest{0.2, false, 0.0, phase, 0.0, along_y};
            PairRun moving = rest;
            moving.boost = kBoost;
            const Measured a = runPair(rest), b = runPair(moving);
            worst_e = std::max(worst_e, std::abs(b.e - a.e));
            worst_t = std::max(worst_t, std::abs(b.t_contact - a.t_contact) / a.t_contact);
            EXPECT_EQ(a.contact_steps, b.contact_steps);
        }
        std::printf("[ figures  ] boost U = %.1f %s the collision axis: |de| %.2e  |dt_c|/t_c %.2e\n", kBoost,
                    along_y ? "across" : "along", worst_e, worst_t);
        EXPECT_LE(worst_e, 1e-10);
        EXPECT_LE(worst_t, 1e-10);
    }
}

// ------------------------------------------------------------------------------------------------
// H1: coincident centres

std::string stackScene(int count, double x, double y, double world, bool walls, double zeta) {
    const double c = dampingFor(zeta, kStiffness, kPairMassEff);
    std::string toml = "[world]\nsize = " + pair(world, world) + "\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n";
    toml += "[[particles]]\nspawn = \"list\"\nradius = " + num(kRadius) + "\ndensity = " + num(kDensity) +
            "\npositions = [";
    for (int i = 0; i < count; ++i) {
        if (i) toml += ", ";
        toml += pair(x, y);
    }
    toml += "]\n[contacts]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c) + "\n";
    if (walls) {
        // All pairs start at δ = 2R: 190 × ½k(2R)² ≈ 4e6 J become speeds of a few hundred, several
        // times R·ω0. Walls 400× stiffer keep that inside the box (wall overlap v/ω_wall < R).
        const double k_wall = 400.0 * kStiffness;
        toml += "[walls]\nstiffness = " + num(k_wall) + "\ndamping = " + num(dampingFor(zeta, k_wall, kMass)) + "\n";
        // A freely cooling inelastic gas slows only as 1/t (Haff's law); linear drag (velocity
        // e-folding time 0.1 s ≈ 2.5·t_c) gives it a settling time.
        toml += "[drag]\ncoefficient = 10.0\n";
    }
    return toml;
}

void expectFinite(const Snapshot& s) {
    for (double v : s.position) ASSERT_TRUE(std::isfinite(v));
    for (double v : s.velocity) ASSERT_TRUE(std::isfinite(v));
}

TEST(Collision, CoincidentPairSeparatesDeterministically) {
    // The fallback normal (a fixed direction from the two ids) lets the pair separate like any
    // contact: δ = 2R at the start, no 0/0. Criterion H1: δ ≤ 1 % R within 20·t_c, no NaN.
    auto run = [](std::vector<double>& positions) {
        TestWorld w = makeWorld(stackScene(2, 100.0, 100.0, 200.0, false, 0.2));
        const double t_c = w->timeStepInfo().contact_time;
        const auto steps = static_cast<std::int64_t>(std::ceil(20.0 * t_c / w->dt()));
        Snapshot s;
        for (std::int64_t k = 0; k < steps; ++k) {
            w->advance(1);
            w->snapshot(s);
            expectFinite(s);
        }
        // Newton's third law: the pair's momentum stays zero.
        EXPECT_NEAR(s.velocity[0] + s.velocity[2], 0.0, 1e-12 * std::abs(s.velocity[0]));
        EXPECT_NEAR(s.velocity[1] + s.velocity[3], 0.0, 1e-12 * std::abs(s.velocity[1]));
        const double d = std::hypot(s.position[2] - s.position[0], s.position[3] - s.position[1]);
        std::printf("[ figures  ] coincident pair after 20 t_c: distance %.3f (overlap %.3e)\n", d,
                    std::max(0.0, 2.0 * kRadius - d));
        EXPECT_LE(2.0 * kRadius - d, 0.01 * kRadius);
        EXPECT_LE(s.observables.max_overlap, 0.01 * kRadius);
        positions = s.position;
    };
    std::vector<double> first, second;
    run(first);
    run(second);
    ASSERT_EQ(first.size(), second.size());
    EXPECT_EQ(0, std::memcmp(first.data(), second.data(), first.size() * sizeof(double)))
        << "two runs of the same scene must agree bit for bit";
}

TEST(Collision, TwentyDisksAtOnePointSettleInABox) {
    // H1 with many pairs: every pair of 20 disks at one point gets its own fallback direction,
    // and all 190 pairs start at δ = 2R. After 20·t_c (pair) the overlaps must be back to ≤ 1 % R.
    auto run = [](std::vector<double>& positions) {
        TestWorld w = makeWorld(stackScene(20, 20.0, 20.0, 40.0, true, 0.2));
        const double t_c = unclampedReference(0.2, pairOmega0()).t_c;
        const auto steps = static_cast<std::int64_t>(std::ceil(20.0 * t_c / w->dt()));
        Snapshot s;
        double overlap_late = 0.0;
        for (std::int64_t k = 0; k < 2 * steps; k += 10) {
            w->advance(10);
            w->snapshot(s);
            expectFinite(s);
            if (k >= steps) overlap_late = std::max(overlap_late, s.observables.max_overlap);
        }
        std::printf("[ figures  ] 20 coincident disks: max overlap over 20..40 t_c %.3e R, KE %.3e\n",
                    overlap_late / kRadius, s.observables.kinetic_energy);
        EXPECT_LE(overlap_late, 0.01 * kRadius);
        positions = s.position;
    };
    std::vector<double> first, second;
    run(first);
    run(second);
    EXPECT_EQ(0, std::memcmp(first.data(), second.data(), first.size() * sizeof(double)));
}

// ------------------------------------------------------------------------------------------------
// H15: a wall contact has m_eff = m

TEST(Collision, WallBounceUsesTheFullMass) {
    // A disk moving at −v0 onto the left wall (g = 0, the only wall). Reference: §2.1 with
    // m_eff = m, so ω0 = √(k/m) and c = 2ζ√(k·m). With m/2 (the pair's law) t_c would be off by
    // √2 and the e exponent too; criterion H15: within 2 % at the default dt. The scheme's own
    // error at N_c = 50 (see kBias; the same for a wall: only m_eff changes) is at most 0.6 % at
    // ζ = 0.05 and 1.4 % at ζ = 0.2, so those fit; at ζ = 0.5 it is 4–9 % (N_c ≈ 220 would be
    // needed for 2 %), so ζ = 0.5 is left to the pair test's own bound.
    const double omega0 = std::sqrt(kStiffness / kMass);
    for (double zeta : {0.0, 0.05, 0.2}) {
        const Reference ref = unclampedReference(zeta, omega0);
        const double c = dampingFor(zeta, kStiffness, kMass);
        double worst_e = 0.0, worst_t = 0.0;
        for (double phase : phases(8)) {
            auto scene = [&](double gap) {
                return "[world]\nsize = [100.0, 100.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n"
                       "[[particles]]\nspawn = \"list\"\nradius = " + num(kRadius) + "\ndensity = " + num(kDensity) +
                       "\npositions = [" + pair(kRadius + gap, 50.0) + "]\nvelocities = [" + pair(-kSpeed, 0.0) +
                       "]\n[walls]\nsides = [\"left\"]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c) + "\n";
            };
            const double dt = makeWorld(scene(1.0))->dt();
            TestWorld w = makeWorld(scene((2.0 + phase) * kSpeed * dt));
            EXPECT_EQ(w->timeStepInfo().governing, "wall");
            EXPECT_NEAR(w->timeStepInfo().contact_time / ref.t_c, 1.0, 1e-12) << "t_c of a wall uses m_eff = m";
            auto gap = [](const Snapshot& s) { return s.position[0] - kRadius; };
            auto speed = [](const Snapshot& s) { return s.velocity[0]; };
            const Measured m = follow(w, static_cast<std::int64_t>(2 * ref.t_c / dt) + 20, gap, speed);
            worst_e = std::max(worst_e, std::abs(relative(m.e, ref.e)));
            worst_t = std::max(worst_t, std::abs(relative(m.t_contact, ref.t_c)));
        }
        std::printf("[ figures  ] wall zeta %.2f: e_ref %.6f e err max %.3e  t_c err max %.3e\n", zeta, ref.e,
                    worst_e, worst_t);
        EXPECT_LE(worst_e, 0.02) << "zeta " << zeta;
        EXPECT_LE(worst_t, 0.02) << "zeta " << zeta;
    }
}

} // namespace
} // namespace particles::test
