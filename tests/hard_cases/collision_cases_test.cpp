// Hard cases of one collision at a time (docs/numerics.md §3): H5 impacts up to the design speed, H6
// extreme mass and size ratios, H9 the S1 collision far from the origin, H11 the attractive
// dashpot tail, H14 a Galilean boost and H15 the wall's m_eff = m. Every run starts from
// h05_pair_impact.toml, h06_mass_ratio.toml or h15_wall_bounce.toml; the tests change speed,
// damping, offset and precision in the Scene, as `--set` would.
//
// Convention (§2.2): "unclamped" compares with §2.1, "clamped" with the closed form of §2.2.
// Timing a contact: between contacts positions move on straight lines, so interpolating the gap
// linearly between the last step outside and the first inside is exact free flight.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "hard_cases/hard_support.hpp"

namespace particles::test::hard {
namespace {

constexpr double kRadius = 1.0;
constexpr double kMass = kPi; // density 1
constexpr double kStiffness = 1e4;

struct Measured {
    double e = 0.0;
    double t_contact = 0.0;
    double max_overlap = 0.0;
    double dt = 0.0;
    bool negative_force = false; ///< an attractive contact force at some step
    bool ended = false;
};

/// A head-on pair along x: disk 0 at the left moving right, disk 1 at the right.
struct PairSetup {
    double zeta = 0.2;
    bool clamp = false;
    double speed = 0.5;          ///< closing speed (unit: m/s)
    double phase = 0.5;          ///< initial gap (2 + phase)·v·dt
    double offset = 0.0;         ///< added to both x (and the world width)
    double boost = 0.0;          ///< whole-scene velocity along x
    bool float32 = false;
    bool mixed = false;          ///< precision "mixed" (float64 positions), overrides float32
    bool lagged = false;         ///< numerics.dashpot_velocity = "lagged" (the default extrapolates)
    double density_light = 1.0;  ///< disk 0
    double density_heavy = 1.0;  ///< disk 1 (h06_mass_ratio.toml)
    double radius_heavy = 1.0;
    bool mass_ratio_scene = false;
};

double massOf(double density, double radius) { return density * kPi * radius * radius; }

Scene pairScene(const PairSetup& p, double gap) {
    Scene s = hardScene(p.mass_ratio_scene ? "h06_mass_ratio.toml" : "h05_pair_impact.toml");
    s.time.precision = p.mixed ? Precision::Mixed : p.float32 ? Precision::Float32 : Precision::Float64;
    s.world_size[0] += p.offset;
    if (p.lagged) s.numerics.dashpot_velocity = DashpotVelocity::Lagged;
    const double m1 = massOf(p.density_light, kRadius), m2 = massOf(p.density_heavy, p.radius_heavy);
    const double m_eff = m1 * m2 / (m1 + m2);
    s.contacts.damping = dampingFor(p.zeta, kStiffness, m_eff);
    s.contacts.clamp = p.clamp;
    // Velocities in the centre-of-mass frame (plus the boost): zero total momentum.
    const double v1 = p.speed * m2 / (m1 + m2), v2 = -p.speed * m1 / (m1 + m2);
    const double cx = 100.0 + p.offset, y = 100.0;
    const double x1 = cx - kRadius - 0.5 * gap, x2 = cx + p.radius_heavy + 0.5 * gap;
    if (p.mass_ratio_scene) {
        s.groups[0].positions = {{x1, y}};
        s.groups[0].velocities = {{v1 + p.boost, 0.0}};
        s.groups[0].density = p.density_light;
        s.groups[1].positions = {{x2, y}};
        s.groups[1].velocities = {{v2 + p.boost, 0.0}};
        s.groups[1].density = p.density_heavy;
        s.groups[1].radius_min = s.groups[1].radius_max = p.radius_heavy;
    } else {
        s.groups[0].positions = {{x1, y}, {x2, y}};
        s.groups[0].velocities = {{v1 + p.boost, 0.0}, {v2 + p.boost, 0.0}};
    }
    return s;
}

double gapOf(const Snapshot& s, double contact_distance) {
    return std::hypot(s.position[2] - s.position[0], s.position[3] - s.position[1]) - contact_distance;
}

Measured runPair(const PairSetup& p, const BackendConfig& config = {"serial", 1}) {
    const double dt = makeHardWorld(pairScene(p, 1.0))->dt(); // "auto": read the engine's choice first
    TestWorld w = makeHardWorld(pairScene(p, (2.0 + p.phase) * p.speed * dt), config.backend, config.threads);
    Measured m;
    m.dt = w->dt();
    const double S = kRadius + p.radius_heavy;
    Snapshot s;
    w->snapshot(s);
    const double v_before = s.velocity[2] - s.velocity[0];
    double g_prev = gapOf(s, S), t_in = -1.0, t_out = -1.0;
    const double t_c = w->timeStepInfo().contact_time > 0 ? w->timeStepInfo().contact_time : 0.05;
    const auto max_steps = static_cast<std::int64_t>(4.0 * t_c / m.dt + 4.0 * S / (p.speed * m.dt) + 100);
    Checkpoint c;
    for (std::int64_t k = 0; k < max_steps; ++k) {
        w->advance(1);
        w->snapshot(s);
        const double g = gapOf(s, S), t = w->time();
        if (t_in < 0 && g < 0) t_in = t - m.dt + m.dt * g_prev / (g_prev - g);
        if (t_in >= 0 && g < 0) {
            m.max_overlap = std::max(m.max_overlap, -g);
            // The contact force on disk 0 points to −x when repulsive: a_x(0) > 0 is attraction.
            w->checkpoint(c);
            for (std::size_t i = 0; i < c.id.size(); ++i)
                if (c.id[i] == 0 && c.ax[i] > 0.0) m.negative_force = true;
        }
        if (t_in >= 0 && g >= 0 && g_prev < 0) {
            t_out = t - m.dt + m.dt * (-g_prev) / (g - g_prev);
            m.e = -(s.velocity[2] - s.velocity[0]) / v_before;
            m.ended = true;
            break;
        }
        g_prev = g;
    }
    m.t_contact = t_out - t_in;
    return m;
}

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }

// ------------------------------------------------------------------------------------------------
// H5: impacts up to the design speed

TEST(HardH05Tunnelling, UpToTheDesignSpeedRestitutionWithinTwoPercentAndOverlapWithinOnePercent) {
    // Design speed v_max = 0.01·R·ω0 (δ_max ≈ v/ω0 = 1 % R, §2.1 with ζ = 0.2 a bit less).
    // ζ = 0.2 unclamped at the default dt (N_c = 50): the lagged dashpot's own error is ≤ 1.4 %.
    const double omega0 = std::sqrt(kStiffness / (0.5 * kMass));
    const double v_max = 0.01 * kRadius * omega0;
    double worst_e = 0.0, worst_overlap = 0.0;
    for (const BackendConfig& config : allBackendConfigs()) {
        for (double fraction : {0.25, 0.5, 1.0}) {
            for (double phase : phases(4)) {
                PairSetup p;
                p.speed = fraction * v_max;
                p.phase = phase;
                const Measured m = runPair(p, config);
                ASSERT_TRUE(m.ended) << configName(config);
                worst_e = std::max(worst_e, rel(m.e, restitution(0.2)));
                worst_overlap = std::max(worst_overlap, m.max_overlap / kRadius);
            }
        }
    }
    recordFigure("H5", "pair at 0.25/0.5/1 x design speed (0.01 R w0), zeta 0.2: max |e - e_ref|/e_ref", worst_e, "<= 0.02");
    recordFigure("H5", "same: max overlap / R", worst_overlap, "<= 0.01");
    EXPECT_LE(worst_e, 0.02);
    EXPECT_LE(worst_overlap, 0.01);
}

// ------------------------------------------------------------------------------------------------
// H6: extreme mass and size ratios

TEST(HardH06MassRatio, LightOnHeavyRestitutionUsesTheReducedMassAndMomentumIsConserved) {
    // A disk of mass π hits one of mass π·10³, π·10⁶ (density) or π·100 (radius 10, equal
    // density). ζ = 0.05 for the true m_eff; dt = "auto" from m_min (its pair assumes m_min/2,
    // so the contact gets more steps than 50, never fewer). Criterion: e within 1 % of §2.1 with
    // m_eff; momentum conserved to 1e-12 (float64) / 1e-6 (float32) relative.
    struct Ratio {
        double density, radius;
        const char* name;
    };
    double worst_e = 0.0, worst_p64 = 0.0, worst_p32 = 0.0;
    for (const Ratio& r : {Ratio{1e3, 1.0, "mass 1e3"}, Ratio{1e6, 1.0, "mass 1e6"}, Ratio{1.0, 10.0, "size 10"}}) {
        for (bool f32 : {false, true}) {
            for (const BackendConfig& config : costlyBackendConfigs()) {
                for (double phase : phases(4)) {
                    PairSetup p;
                    p.mass_ratio_scene = true;
                    p.zeta = 0.05;
                    p.density_heavy = r.density;
                    p.radius_heavy = r.radius;
                    p.float32 = f32;
                    p.phase = phase;
                    const double dt = makeHardWorld(pairScene(p, 1.0))->dt();
                    TestWorld w = makeHardWorld(pairScene(p, (2.0 + phase) * p.speed * dt), config.backend,
                                                config.threads);
                    const ParticleConstants k = w->constants();
                    auto momentum = [&](const Snapshot& s) { return k.mass[0] * s.velocity[0] + k.mass[1] * s.velocity[2]; };
                    Snapshot s;
                    w->snapshot(s);
                    const double p_scale = k.mass[0] * std::abs(s.velocity[0]) + k.mass[1] * std::abs(s.velocity[2]);
                    const double p0 = momentum(s);
                    const Measured m = runPair(p, config);
                    ASSERT_TRUE(m.ended) << r.name;
                    const auto steps = static_cast<std::int64_t>(std::ceil((m.t_contact + 8.0 * m.dt) / m.dt) + 10);
                    w->advance(steps);
                    w->snapshot(s);
                    const double dp = std::abs(momentum(s) - p0) / p_scale;
                    (f32 ? worst_p32 : worst_p64) = std::max(f32 ? worst_p32 : worst_p64, dp);
                    if (!f32) worst_e = std::max(worst_e, rel(m.e, restitution(0.05)));
                }
            }
        }
    }
    recordFigure("H6", "light on heavy (mass 1e3, 1e6; size 10), zeta 0.05: max |e - e_ref(m_eff)|/e_ref", worst_e, "<= 0.01");
    recordFigure("H6", "same: momentum change / sum |m v| (float64)", worst_p64, "<= 1e-12");
    recordFigure("H6", "same: momentum change / sum |m v| (float32)", worst_p32, "<= 1e-6");
    EXPECT_LE(worst_e, 0.01);
    EXPECT_LE(worst_p64, 1e-12);
    EXPECT_LE(worst_p32, 1e-6);
}

TEST(HardH06MassRatio, LightDiskUnderAHeavyPileDoesNotHeatUp) {
    // h06_light_in_heavy_pile.toml: the dt rule takes m_min (the light disk), so its contacts
    // (ω ∝ 1/√m) stay resolved while 40 disks 1000× heavier land on it. "No growth of KE at the
    // code's own dt": every contact and wall is damped, so the total energy (kinetic + springs +
    // gravity) may only fall; an unresolved light contact would pump energy in. Measured: the
    // largest rise of E between samples 50 steps apart, relative to the energy dissipated.
    const std::int64_t total = 10000;
    for (const BackendConfig& config : costlyBackendConfigs()) {
        TestWorld w = makeHardWorld(hardScene("h06_light_in_heavy_pile.toml"), config.backend, config.threads);
        Snapshot s;
        w->snapshot(s);
        const double e0 = s.observables.total_energy;
        double e_prev = e0, worst_rise = 0.0;
        for (std::int64_t done = 0; done < total; done += 50) {
            w->advance(50);
            w->snapshot(s);
            ASSERT_TRUE(allFinite(s)) << configName(config);
            worst_rise = std::max(worst_rise, s.observables.total_energy - e_prev);
            e_prev = s.observables.total_energy;
        }
        const double dissipated = e0 - e_prev;
        ASSERT_GT(dissipated, 0.0) << "the pile must land and lose energy";
        if (config.backend == "serial") {
            recordFigure("H6", "light disk under a 1000x heavier pile: max rise of total energy / energy dissipated",
                         worst_rise / dissipated, "<= 1e-6");
        }
        // Plus the round-off of E itself (gravity makes |E| ~ 1e7 J here).
        EXPECT_LE(worst_rise, 1e-6 * dissipated + 1e-13 * std::abs(e0)) << configName(config);
        EXPECT_GT(w->timeStepInfo().contact_time / w->dt(), 49.9) << "the dt rule must resolve the light disk";
    }
}

// ------------------------------------------------------------------------------------------------
// H9: the S1 collision far from the origin (float32)

TEST(HardH09FarFromOrigin, CollisionRestitutionMatchesTheOriginsInFloat64AndMixedEverywhere) {
    // Offsets 0, 10, 100, 1e3, 1e4 R. The displacement form keeps the velocity in d = x − x_prev,
    // so round-off of x enters only the overlap: at 1e4 the float32 spacing of x (1e-3) is a
    // sixth of δ_max (6e-3 R at v = 0.5), and the spring is resolved in a few levels only.
    // Criterion: e within 1 % of the origin's. Measured per offset. Float32 meets it up to 100 R;
    // at 1e3 R (spacing 6e-5 = 1 % of δ_max) it measured 1.2 %, asserted ≤ 2 % as a guard and
    // reported as not meeting NUMERICS; at 1e4 R the pair never collides (recorded only).
    // Float64 meets it everywhere, and so does precision "mixed" (float64 positions, float32
    // otherwise: the pair's separation is rounded to float32 once, relative to itself).
    enum { F32, F64, MIXED };
    std::vector<double> offsets = {0.0, 10.0, 100.0, 1e3, 1e4};
    double e_origin[3] = {0, 0, 0}, worst32_le100 = 0.0, err32_1e3 = 0.0, worst64 = 0.0, worst_mixed = 0.0, err32_1e4 = 0.0;
    for (double offset : offsets) {
        double e[3] = {0, 0, 0};
        for (int precision : {F32, F64, MIXED}) {
            double mean = 0.0;
            for (double phase : phases(4)) {
                PairSetup p;
                p.offset = offset;
                p.float32 = precision == F32;
                p.mixed = precision == MIXED;
                p.phase = phase;
                const Measured m = runPair(p);
                // At 1e4 R in float32 d = v·dt may sit below half the spacing of x: no collision.
                if (offset <= 1e3 || precision != F32) {
                    ASSERT_TRUE(m.ended) << "offset " << offset << " precision " << precision;
                }
                mean += (m.ended ? m.e : 0.0) / 4.0;
            }
            e[precision] = mean;
        }
        if (offset == 0.0)
            for (int k = 0; k < 3; ++k) e_origin[k] = e[k];
        if (offset <= 100.0) worst32_le100 = std::max(worst32_le100, rel(e[F32], e_origin[F32]));
        else if (offset <= 1e3) err32_1e3 = rel(e[F32], e_origin[F32]);
        else err32_1e4 = rel(e[F32], e_origin[F32]);
        worst64 = std::max(worst64, rel(e[F64], e_origin[F64]));
        worst_mixed = std::max(worst_mixed, rel(e[MIXED], e_origin[MIXED]));
    }
    // Mixed rounds only the separation and the force arithmetic to float32, not x: its e is
    // float64's to float32 round-off (float32 itself at x = 100 is off by its rounding of x).
    const double mixed_vs_float64 = rel(e_origin[MIXED], e_origin[F64]);
    const double float32_vs_float64 = rel(e_origin[F32], e_origin[F64]);
    recordFigure("H9", "pair collision float32 at offsets 0, 10, 100 R: max |e - e(0)|/e(0)", worst32_le100, "<= 0.01");
    recordFigure("H9", "same at 1e3 R (float32 spacing = 1 % of delta_max)", err32_1e3,
                 "<= 0.01: NOT MET in float32 (guard <= 0.02; met by mixed)");
    recordFigure("H9", "same at 1e4 R (d = v dt below half the spacing: no collision; not asserted)", err32_1e4,
                 "<= 0.01: NOT MET in float32 (met by mixed)");
    recordFigure("H9", "same in float64, offsets 0..1e4 R", worst64, "<= 0.01");
    recordFigure("H9", "same in precision mixed (float64 x, float32 otherwise), offsets 0..1e4 R", worst_mixed, "<= 0.01");
    recordFigure("H9", "at the origin (x = 100 R): |e_mixed - e_float64|/e_float64", mixed_vs_float64,
                 "<= 1e-4 (float32 round-off of the separation)");
    recordFigure("H9", "at the origin (x = 100 R): |e_float32 - e_float64|/e_float64", float32_vs_float64,
                 "measured (float32 rounding of x)");
    EXPECT_LE(worst32_le100, 0.01);
    EXPECT_LE(err32_1e3, 0.02);
    EXPECT_LE(worst64, 0.01);
    EXPECT_LE(worst_mixed, 0.01);
    EXPECT_LE(mixed_vs_float64, 1e-4);
}

// ------------------------------------------------------------------------------------------------
// H11: the attractive dashpot tail

TEST(HardH11AttractiveTail, ClampedForceNeverPullsAndRestitutionFollowsEachConvention) {
    // ζ = 0.5 and 0.7, both conventions. Criterion: clamped F_n ≥ 0 at every step and e within
    // 1 % of §2.2; unclamped e within 1 % of §2.1, asserted at N_c = 2000 (dt = t_c/2000 via
    // time.dt). At the default dt ("auto": t_c/50, or less where the stable range of the
    // extrapolated dashpot velocity asks, N_c ≈ 64 at ζ = 0.7) the default is asserted within
    // 1 % unclamped at ζ = 0.5; at ζ = 0.7 and clamped it is not met (guards 3 % and 5 %): the
    // onset, the release and the moment the clamped force reaches zero are resolved to one step,
    // first-order errors of their own that cancel only at a whole number of steps per contact
    // (docs/numerics.md §2.4). The lagged dashpot velocity is recorded beside it.
    const double omega0 = std::sqrt(kStiffness / (0.5 * kMass));
    for (double zeta : {0.5, 0.7}) {
        for (bool clamp : {true, false}) {
            const double e_ref = clamp ? clampedRestitution(zeta, omega0) : restitution(zeta);
            double worst_fine = 0.0, worst_default = 0.0, worst_lagged = 0.0;
            bool pulled = false;
            for (const BackendConfig& config : costlyBackendConfigs()) {
                for (double phase : phases(2)) {
                    PairSetup p;
                    p.zeta = zeta;
                    p.clamp = clamp;
                    p.phase = phase;
                    const Measured def = runPair(p, config);
                    ASSERT_TRUE(def.ended);
                    worst_default = std::max(worst_default, rel(def.e, e_ref));
                    pulled |= def.negative_force;
                    PairSetup first_order = p;
                    first_order.lagged = true;
                    const Measured lag = runPair(first_order, config);
                    ASSERT_TRUE(lag.ended);
                    worst_lagged = std::max(worst_lagged, rel(lag.e, e_ref));
                    if (clamp) pulled |= lag.negative_force;
                    // Fine dt: the same scene with dt = t_c/2000.
                    Scene fine = pairScene(p, 1.0);
                    fine.time.dt_auto = false;
                    fine.time.dt = contactTime(zeta, omega0) / 2000.0;
                    if (config.backend != "serial") continue; // the fine reference runs once
                    Scene s = pairScene(p, (2.0 + phase) * p.speed * fine.time.dt);
                    s.time = fine.time;
                    TestWorld v = makeHardWorld(s);
                    Snapshot snap;
                    v->snapshot(snap);
                    const double v_before = snap.velocity[2] - snap.velocity[0];
                    double g_prev = gapOf(snap, 2.0);
                    bool in = false;
                    Checkpoint c;
                    for (int k = 0; k < 8000; ++k) {
                        v->advance(1);
                        v->snapshot(snap);
                        const double g = gapOf(snap, 2.0);
                        if (g < 0) {
                            in = true;
                            if (clamp) v->checkpoint(c);
                            for (std::size_t i = 0; i < c.id.size(); ++i)
                                if (c.id[i] == 0 && c.ax[i] > 0.0) pulled = pulled || clamp;
                        }
                        if (in && g >= 0 && g_prev < 0) {
                            worst_fine = std::max(worst_fine, rel(-(snap.velocity[2] - snap.velocity[0]) / v_before, e_ref));
                            break;
                        }
                        g_prev = g;
                    }
                    ASSERT_TRUE(in);
                }
            }
            const std::string what = std::string("pair zeta ") + (zeta == 0.5 ? "0.5" : "0.7") +
                                     (clamp ? " clamped (vs §2.2)" : " unclamped (vs §2.1)");
            recordFigure("H11", what + ", N_c = 2000: max |e - e_ref|/e_ref", worst_fine, "<= 0.01");
            const bool met = !clamp && zeta == 0.5;
            recordFigure("H11", what + ", default dt, dashpot_velocity = lagged: max |e - e_ref|/e_ref", worst_lagged,
                         "measured, not asserted (first order)");
            recordFigure("H11", what + ", default dt and dashpot velocity (extrapolated): max |e - e_ref|/e_ref",
                         worst_default,
                         met ? "<= 0.01" : clamp ? "<= 0.01: NOT MET clamped (guard <= 0.05; the release is first order)"
                                              : "<= 0.01: NOT MET at zeta 0.7 (guard <= 0.03; onset and release to a step)");
            EXPECT_LE(worst_fine, 0.01) << what;
            EXPECT_LE(worst_default, met ? 0.01 : clamp ? 0.05 : 0.03) << what;
            if (clamp) {
                EXPECT_FALSE(pulled) << what << ": the clamped force pulled at some step";
            }
        }
    }
}

TEST(HardH11AttractiveTail, UnclampedForcePullsAtTheEnd) {
    // The control: without the clamp the dashpot does pull near the end of the contact at ζ = 0.5,
    // so the F ≥ 0 check above can fail.
    PairSetup p;
    p.zeta = 0.5;
    const Measured m = runPair(p);
    EXPECT_TRUE(m.negative_force);
}

// ------------------------------------------------------------------------------------------------
// H14: Galilean boost

TEST(HardH14GalileanBoost, BoostedCollisionKeepsRestitutionAndContactTime) {
    // U = 10 and 100 × v0 along the collision axis, h05_pair_impact.toml (x ≈ 100, U·t ≲ 10).
    // Criterion: float64 e and t_c identical to 1e-12; float32 |e(U) − e(0)| ≤ 1e-3. Neither is
    // met by absolute positions: x ≈ 100 rounds to 1.4e-14 (float64) and 7.6e-6 (float32) each
    // step, against a relative displacement per step of v0·dt = 4e-4; the overlap inherits that.
    // Measured 1.2e-11 and 8.4e-3; asserted with margin (1e-10, 2e-2) as guards, reported as not
    // meeting NUMERICS (float64 would need pair-relative or double-double positions). Precision
    // "mixed" keeps x in float64, so only d ≈ U·dt rounds in float32: it meets the float32 bound.
    enum { F32, F64, MIXED };
    double worst_e64 = 0.0, worst_t64 = 0.0, worst_e32 = 0.0, worst_mixed = 0.0;
    for (const BackendConfig& config : costlyBackendConfigs()) {
        for (double u_factor : {10.0, 100.0}) {
            for (int precision : {F64, F32, MIXED}) {
                for (double phase : phases(4)) {
                    PairSetup rest;
                    rest.phase = phase;
                    rest.float32 = precision == F32;
                    rest.mixed = precision == MIXED;
                    PairSetup moving = rest;
                    moving.boost = u_factor * rest.speed;
                    const Measured a = runPair(rest, config), b = runPair(moving, config);
                    ASSERT_TRUE(a.ended && b.ended);
                    if (precision == F32) {
                        worst_e32 = std::max(worst_e32, std::abs(b.e - a.e));
                    } else if (precision == MIXED) {
                        worst_mixed = std::max(worst_mixed, std::abs(b.e - a.e));
                    } else {
                        worst_e64 = std::max(worst_e64, std::abs(b.e - a.e));
                        worst_t64 = std::max(worst_t64, std::abs(b.t_contact - a.t_contact) / a.t_contact);
                    }
                }
            }
        }
    }
    recordFigure("H14", "pair boosted by U = 10, 100 v0 (float64): max |e(U) - e(0)|", worst_e64,
                 "<= 1e-12: NOT MET (guard <= 1e-10)");
    recordFigure("H14", "same: max |t_c(U) - t_c(0)|/t_c", worst_t64, "<= 1e-12: NOT MET (guard <= 1e-10)");
    recordFigure("H14", "same in float32: max |e(U) - e(0)|", worst_e32, "<= 1e-3: NOT MET in float32 (guard <= 2e-2)");
    recordFigure("H14", "same in precision mixed (float64 x, float32 otherwise): max |e(U) - e(0)|", worst_mixed,
                 "<= 1e-3 (the float32 bound)");
    EXPECT_LE(worst_e64, 1e-10);
    EXPECT_LE(worst_t64, 1e-10);
    EXPECT_LE(worst_e32, 2e-2);
    EXPECT_LE(worst_mixed, 1e-3);
}

// ------------------------------------------------------------------------------------------------
// H15: wall vs pair

TEST(HardH15WallVsPair, WallBounceMatchesTheFullMassReference) {
    // h15_wall_bounce.toml: g = 0, one wall. Reference §2.1 with m_eff = m: ω0 = √(k/m). The dt
    // rule must see the wall (t_c,wall = √2·t_c,pair for the same k) and give it 50 steps.
    // Criterion: e and t_c within 2 % at the default dt, ζ = 0, 0.05, 0.2 (at 0.5 the lagged
    // dashpot alone is 4–9 % off at N_c = 50, see H11).
    const double omega0 = std::sqrt(kStiffness / kMass);
    double worst_e = 0.0, worst_t = 0.0;
    for (const BackendConfig& config : allBackendConfigs()) {
        for (double zeta : {0.0, 0.05, 0.2}) {
            for (double phase : phases(4)) {
                auto scene = [&](double gap) {
                    Scene s = hardScene("h15_wall_bounce.toml");
                    s.walls.damping = dampingFor(zeta, kStiffness, kMass);
                    s.groups[0].positions = {{kRadius + gap, 50.0}};
                    return s;
                };
                const double dt = makeHardWorld(scene(1.0))->dt();
                TestWorld w = makeHardWorld(scene((2.0 + phase) * 0.5 * dt), config.backend, config.threads);
                ASSERT_EQ(w->timeStepInfo().governing, "wall");
                EXPECT_NEAR(w->timeStepInfo().contact_time / contactTime(zeta, omega0), 1.0, 1e-12);
                Snapshot s;
                w->snapshot(s);
                double g_prev = s.position[0] - kRadius, t_in = -1.0;
                for (int k = 0; k < 1000; ++k) {
                    w->advance(1);
                    w->snapshot(s);
                    const double g = s.position[0] - kRadius, t = w->time();
                    if (t_in < 0 && g < 0) t_in = t - dt + dt * g_prev / (g_prev - g);
                    if (t_in >= 0 && g >= 0 && g_prev < 0) {
                        const double t_out = t - dt + dt * (-g_prev) / (g - g_prev);
                        worst_e = std::max(worst_e, rel(s.velocity[0] / 0.5, restitution(zeta)));
                        worst_t = std::max(worst_t, rel(t_out - t_in, contactTime(zeta, omega0)));
                        break;
                    }
                    g_prev = g;
                }
                ASSERT_GE(t_in, 0.0);
            }
        }
    }
    recordFigure("H15", "wall bounce (g = 0), zeta 0/0.05/0.2, default dt: max |e - e_ref(m_eff = m)|/e_ref", worst_e, "<= 0.02");
    recordFigure("H15", "same: max |t_c - t_c,ref|/t_c,ref", worst_t, "<= 0.02");
    EXPECT_LE(worst_e, 0.02);
    EXPECT_LE(worst_t, 0.02);
}

TEST(HardH15WallVsPair, DtRuleTakesTheWallsLongerContactAsInfiniteMass) {
    // t_c,wall = √2·t_c,pair (undamped, same k): a scene with both must be governed by the pair,
    // and one with walls only by the wall, with t_c from m_eff = m.
    Scene both = hardScene("h05_pair_impact.toml");
    both.contacts.damping = 0.0;
    both.walls.enabled = true;
    both.walls.stiffness = kStiffness;
    TestWorld w = makeHardWorld(both);
    const double t_pair = kPi / std::sqrt(kStiffness / (0.5 * kMass)), t_wall = kPi / std::sqrt(kStiffness / kMass);
    EXPECT_EQ(w->timeStepInfo().governing, "disk pair");
    EXPECT_NEAR(w->timeStepInfo().contact_time / t_pair, 1.0, 1e-12);
    Scene walls = hardScene("h15_wall_bounce.toml");
    walls.walls.damping = 0.0;
    TestWorld v = makeHardWorld(walls);
    EXPECT_NEAR(v->timeStepInfo().contact_time / t_wall, 1.0, 1e-12);
    recordFigure("H15", "t_c,wall / t_c,pair from the dt rule (undamped, same k)",
                 v->timeStepInfo().contact_time / w->timeStepInfo().contact_time, "= sqrt(2) = 1.414");
    EXPECT_NEAR(v->timeStepInfo().contact_time / w->timeStepInfo().contact_time, std::sqrt(2.0), 1e-12);
}

} // namespace
} // namespace particles::test::hard
