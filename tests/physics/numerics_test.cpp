// The engine's method options ([numerics]), the relaxation phase ([relax]), the overlap warning
// and time-corrected dt changes, each against what docs/numerics.md predicts for it.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "particles/particles.hpp"
#include "physics/spring_damper.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadius = 1.0, kDensity = 1.0, kStiffness = 1e5, kSpeed = 1.0;
const double kMass = kDensity * kPi * kRadius * kRadius;
const double kMassEff = 0.5 * kMass;

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    std::string t = s.str();
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
}

double omega0() { return std::sqrt(kStiffness / kMassEff); }
double dampingFor(double zeta) { return 2.0 * zeta * std::sqrt(kStiffness * kMassEff); }
double contactTime(double zeta) { return kPi / (omega0() * std::sqrt(1.0 - zeta * zeta)); }
double restitution(double zeta) { return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)); }

/// Two equal disks head on along x at relative speed kSpeed, gap (2 + phase)·v·dt, at (cx, 100).
std::string pairScene(double zeta, double dt, double phase, const std::string& precision = "float64",
                      double cx = 100.0, double world = 200.0) {
    const double gap = (2.0 + phase) * kSpeed * dt;
    const double half = kRadius + 0.5 * gap;
    std::string t = "[world]\nsize = [" + num(world) + ", 200.0]\n[time]\nprecision = \"" + precision + "\"\ndt = " +
                    num(dt) + "\n";
    t += "[[particles]]\nspawn = \"list\"\nradius = 1.0\ndensity = 1.0\n";
    t += "positions = [[" + num(cx - half) + ", 100.0], [" + num(cx + half) + ", 100.0]]\n";
    t += "velocities = [[" + num(0.5 * kSpeed) + ", 0.0], [" + num(-0.5 * kSpeed) + ", 0.0]]\n";
    t += "[contacts]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(dampingFor(zeta)) + "\n";
    return t;
}

TestWorld world(const std::string& toml, const std::vector<std::string>& sets, const std::string& backend = "serial",
                int threads = 1, SimulationOptions options = {}) {
    TestWorld w;
    w.executor = makeExecutor(backend, threads);
    w.sim = Simulation::create(parseScene(toml, "test.toml", sets), *w.executor, options, &w.warnings);
    return w;
}

/// Restitution of one head-on collision: relative speed after / before.
double pairRestitution(double zeta, double steps_per_contact, double phase, const std::vector<std::string>& sets,
                       const std::string& precision = "float64") {
    const double dt = contactTime(zeta) / steps_per_contact;
    TestWorld w = world(pairScene(zeta, dt, phase, precision), sets);
    Snapshot s;
    bool touched = false;
    for (int k = 0; k < 4 * steps_per_contact + 40; ++k) {
        w->advance(1);
        w->snapshot(s);
        const double gap = s.position[2] - s.position[0] - 2.0 * kRadius;
        if (gap < 0) touched = true;
        if (touched && gap > 0) return (s.velocity[2] - s.velocity[0]) / kSpeed; // they approached at −kSpeed
    }
    ADD_FAILURE() << "the collision did not end";
    return 0.0;
}

double meanRestitutionError(double zeta, double n_c, const std::vector<std::string>& sets) {
    double sum = 0.0;
    const int phases = 8;
    for (int j = 0; j < phases; ++j)
        sum += std::abs(pairRestitution(zeta, n_c, (j + 0.5) / phases, sets) / restitution(zeta) - 1.0);
    return sum / phases;
}

// ------------------------------------------------------------------------------------------------
// Square roots (H13)

TEST(NumericsSqrt, FastRsqrtErrorIsTheQuakeBound) {
    // Lomont: one Newton step after the magic constant leaves |η| ≤ 1.75e-3, always ≤ 0.
    double worst = 0.0;
    for (double x = 0.01; x < 100.0; x *= 1.01) {
        const double eta = detail::fastRsqrt(static_cast<float>(x)) * std::sqrt(x) - 1.0;
        EXPECT_LE(eta, 1e-7);
        worst = std::min(worst, eta);
        const double eta64 = detail::fastRsqrt(x) * std::sqrt(x) - 1.0;
        EXPECT_LE(eta64, 1e-12);
        EXPECT_GT(eta64, -1.8e-3);
    }
    EXPECT_GT(worst, -1.8e-3);
    EXPECT_LT(worst, -1.6e-3); // the bound is reached, so the error is the one docs/numerics.md names
}

TEST(NumericsSqrt, OverlapErrorAtOnePercentOfTheRadius) {
    // δ = 1 % R of a pair of unit disks: naive S − d makes an error of 2R·η (tens of % of δ);
    // the cancellation-free form keeps about η/2 of δ.
    const double S = 2.0, delta = 0.02;
    double worst_naive = 0, worst_free = 0, worst_newton = 0, worst_exact = 0;
    for (int k = 0; k < 64; ++k) {
        const double angle = 0.1 * k;
        const double d = S - delta;
        const float rx = static_cast<float>(d * std::cos(angle)), ry = static_cast<float>(d * std::sin(angle));
        const float d2 = rx * rx + ry * ry;
        const double exact = S - std::sqrt(static_cast<double>(d2));
        auto err = [&](auto g) { return std::abs(g.delta - exact) / exact; };
        worst_exact = std::max(worst_exact, err(detail::contactGeometry<SqrtMode::Exact>(rx, ry, d2, 2.0f, 0, 1)));
        worst_naive = std::max(worst_naive, err(detail::contactGeometry<SqrtMode::Rsqrt>(rx, ry, d2, 2.0f, 0, 1)));
        worst_free =
            std::max(worst_free, err(detail::contactGeometry<SqrtMode::RsqrtCancellationFree>(rx, ry, d2, 2.0f, 0, 1)));
        worst_newton = std::max(worst_newton, err(detail::contactGeometry<SqrtMode::RsqrtNewton>(rx, ry, d2, 2.0f, 0, 1)));
    }
    EXPECT_LT(worst_exact, 1e-5);
    EXPECT_GT(worst_naive, 0.10); // docs/numerics.md H13: about 35 % at δ = 1 % R
    EXPECT_LT(worst_naive, 0.40);
    EXPECT_LT(worst_free, 1.0e-3);
    EXPECT_LT(worst_newton, 2e-3);
}

TEST(NumericsSqrt, CancellationFreeRsqrtKeepsRestitution) {
    const double zeta = 0.2, n_c = 50;
    const double exact = pairRestitution(zeta, n_c, 0.3, {});
    const double free = pairRestitution(zeta, n_c, 0.3, {"numerics.sqrt=rsqrt_cancellation_free"});
    const double naive = pairRestitution(zeta, n_c, 0.3, {"numerics.sqrt=rsqrt"});
    EXPECT_LT(std::abs(free / exact - 1.0), 5e-3); // H13: within 0.5 % of the exact-sqrt run
    EXPECT_GT(std::abs(naive / exact - 1.0), std::abs(free / exact - 1.0));
}

// ------------------------------------------------------------------------------------------------
// Integrators and state forms (docs/numerics.md §2.4: the same positions)

std::string gasScene(const std::string& precision) {
    return "[world]\nsize = [40.0, 40.0]\n[time]\nprecision = \"" + precision +
           "\"\n[[particles]]\nspawn = \"random\"\ncount = 120\nradius = [0.5, 0.8]\nseed = 7\n"
           "velocity = [3.0, -2.0]\n[contacts]\nstiffness = 1e5\ndamping = 5.0\n[walls]\nstiffness = 1e5\n"
           "[gravity]\nacceleration = [0.0, -9.81]\n";
}

TEST(NumericsIntegrator, VelocityVerletAndSymplecticEulerGiveThePositionsOfPositionVerlet) {
    // Against the lagged dashpot velocity: the others' dashpots see the same half-step velocity.
    Snapshot ref, got;
    TestWorld pv = world(gasScene("float64"), {"numerics.dashpot_velocity=lagged"});
    pv->advance(3000);
    pv->snapshot(ref);
    for (const char* integrator : {"velocity_verlet", "symplectic_euler"}) {
        TestWorld w = world(gasScene("float64"), {std::string("numerics.integrator=") + integrator});
        w->advance(3000);
        w->snapshot(got);
        double worst = 0.0, worst_v = 0.0;
        for (std::size_t k = 0; k < ref.position.size(); ++k) {
            worst = std::max(worst, std::abs(got.position[k] - ref.position[k]));
            worst_v = std::max(worst_v, std::abs(got.velocity[k] - ref.velocity[k]));
        }
        // Round-off only, grown by the chaos of 3000 steps of a gas: far below a radius.
        EXPECT_LT(worst, 1e-6) << integrator;
        EXPECT_LT(worst_v, 1e-4) << integrator;
        EXPECT_GT(worst, 0.0) << integrator << ": a different computation should differ in round-off";
    }
}

TEST(NumericsIntegrator, RestitutionIsTheSameForEveryIntegrator) {
    const double e = pairRestitution(0.2, 50, 0.4, {"numerics.dashpot_velocity=lagged"});
    for (const char* integrator : {"velocity_verlet", "symplectic_euler"})
        EXPECT_NEAR(pairRestitution(0.2, 50, 0.4, {std::string("numerics.integrator=") + integrator}), e, 1e-9)
            << integrator;
    EXPECT_NEAR(pairRestitution(0.2, 50, 0.4, {"numerics.state=absolute"}), e, 1e-9);
}

TEST(NumericsState, AbsoluteFloat32SwallowsGravityFarFromTheOrigin) {
    // H9: free fall from rest at y0 = 1000 for 1 s at dt = 1e-4 (a·dt² ≈ 1e-7 < ½ ulp(1000) ≈ 3e-5).
    auto drop = [](const std::string& state) {
        const std::string t = "[world]\nsize = [10.0, 2000.0]\n[time]\ndt = 1e-4\nprecision = \"float32\"\n[[particles]]\nspawn = \"list\"\n"
                              "positions = [[5.0, 1000.0]]\n[gravity]\nacceleration = [0.0, -9.81]\n";
        TestWorld w = world(t, {"numerics.state=" + state});
        w->advance(10000);
        Snapshot s;
        w->snapshot(s);
        return 1000.0 - s.position[1];
    };
    const double want = 0.5 * 9.81 * 1.0 * 1.0;
    EXPECT_NEAR(drop("displacement"), want, 1e-3 * want);
    EXPECT_LT(drop("absolute"), 0.1 * want); // the seed's form: the disk barely moves
}

// ------------------------------------------------------------------------------------------------
// Dashpot velocity (docs/numerics.md §1.2, §2.4)

TEST(NumericsDashpot, ExtrapolatedVelocityIsSecondOrderInRestitution) {
    const double zeta = 0.2;
    const double lagged50 = meanRestitutionError(zeta, 50, {"numerics.dashpot_velocity=lagged"});
    const double extra50 = meanRestitutionError(zeta, 50, {});
    const double extra100 = meanRestitutionError(zeta, 100, {}); // the default
    EXPECT_GT(lagged50, 5e-3); // first order: ≈ 0.63/N_c (measured C, README)
    EXPECT_LT(extra50, 0.2 * lagged50);
    EXPECT_LT(extra100, 0.4 * extra50); // second order: ÷4 when N_c doubles (÷2 would be first)
}

// ------------------------------------------------------------------------------------------------
// Impulse response

std::string pileScene() {
    return "[world]\nsize = [30.0, 30.0]\n[time]\nprecision = \"float32\"\n[[particles]]\nspawn = \"hex\"\ncount = 300\n"
           "radius = 0.5\nregion = [0.0, 0.0, 30.0, 20.0]\nvelocity = [0.5, 0.0]\n[contacts]\nstiffness = 1e4\n"
           "damping = 10.0\n[walls]\nstiffness = 1e4\ndamping = 10.0\n[gravity]\nacceleration = [0.0, -9.81]\n";
}

TEST(NumericsResponse, ImpulseIsBitIdenticalOnEveryBackend) {
    Snapshot ref, got;
    TestWorld r = world(pileScene(), {"numerics.response=impulse"});
    r->advance(600);
    r->snapshot(ref);
    for (const auto& c : allBackendConfigs()) {
        TestWorld w = world(pileScene(), {"numerics.response=impulse"}, c.backend, c.threads);
        w->advance(600);
        w->snapshot(got);
        EXPECT_EQ(got.position, ref.position) << c.backend << " x " << c.threads;
    }
    // And it is another method: the force form's positions differ.
    TestWorld f = world(pileScene(), {});
    f->advance(600);
    f->snapshot(got);
    EXPECT_NE(got.position, ref.position);
}

TEST(NumericsResponse, ImpulseConservesMomentumOfAPair) {
    const double dt = contactTime(0.2) / 50;
    TestWorld w = world(pairScene(0.2, dt, 0.3), {"numerics.response=impulse"});
    Snapshot s;
    for (int k = 0; k < 200; ++k) {
        w->advance(1);
        w->snapshot(s);
        EXPECT_NEAR(s.velocity[0] + s.velocity[2], 0.0, 1e-12);
    }
    EXPECT_LT(s.velocity[0], 0.0); // rebounded
}

// ------------------------------------------------------------------------------------------------
// Every method option resumes bit for bit and runs alike on every backend

TEST(NumericsForms, CheckpointRestoreContinuesBitForBit) {
    for (const char* set : {"numerics.state=displacement", "numerics.state=absolute",
                            "numerics.dashpot_velocity=extrapolated", "numerics.integrator=velocity_verlet",
                            "numerics.integrator=symplectic_euler", "numerics.response=impulse"}) {
        TestWorld a = world(pileScene(), {set});
        a->advance(300);
        TestWorld b = world(pileScene(), {set});
        b->advance(150);
        Checkpoint c;
        b->checkpoint(c);
        TestWorld d = world(pileScene(), {set});
        d->restore(c);
        d->advance(150);
        Snapshot sa, sd;
        a->snapshot(sa);
        d->snapshot(sd);
        EXPECT_EQ(sa.position, sd.position) << set;
        EXPECT_EQ(sa.velocity, sd.velocity) << set;
    }
}

TEST(NumericsForms, EveryFormIsBitIdenticalAcrossBackends) {
    for (const char* set : {"numerics.state=absolute", "numerics.dashpot_velocity=extrapolated",
                            "numerics.integrator=velocity_verlet", "numerics.sqrt=rsqrt"}) {
        Snapshot ref, got;
        TestWorld r = world(pileScene(), {set});
        r->advance(200);
        r->snapshot(ref);
        for (const auto& c : allBackendConfigs()) {
            if (c.threads != 2 && c.backend != "serial") continue;
            TestWorld w = world(pileScene(), {set}, c.backend, c.threads);
            w->advance(200);
            w->snapshot(got);
            EXPECT_EQ(got.position, ref.position) << set << " on " << c.backend;
        }
    }
}

TEST(NumericsDashpot, DefaultIsExtrapolatedWhereTheMethodAllowsIt) {
    // Position Verlet's displacement form with the force response: extrapolated by default;
    // the others have no a_prev to extrapolate from and keep the lagged velocity unless told.
    const std::string t = pairScene(0.2, 1e-4, 0.0);
    EXPECT_EQ(parseScene(t, "s.toml").numerics.dashpot_velocity, DashpotVelocity::Extrapolated);
    EXPECT_TRUE(dashpotExtrapolates(parseScene(t, "s.toml").numerics));
    for (const char* other : {"numerics.integrator=velocity_verlet", "numerics.integrator=symplectic_euler",
                              "numerics.state=absolute", "numerics.response=impulse"}) {
        const Scene s = parseScene(t, "s.toml", {other, "time.precision=float64"});
        EXPECT_EQ(s.numerics.dashpot_velocity, DashpotVelocity::Lagged) << other;
        EXPECT_FALSE(dashpotExtrapolates(s.numerics)) << other;
    }
    try {
        (void)parseScene(t, "s.toml", {"time.precision=float64", "numerics.state=absolute",
                                       "numerics.dashpot_velocity=extrapolated"});
        FAIL() << "accepted";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("numerics.dashpot_velocity"), std::string::npos) << e.what();
    }
}

TEST(NumericsScene, ConflictingOptionsAreRefusedWithTheKey) {
    const std::string t = pairScene(0.2, 1e-4, 0.0);
    try {
        (void)parseScene(t + "[numerics]\nintegrator = \"velocity_verlet\"\nstate = \"absolute\"\n", "s.toml");
        FAIL() << "accepted";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("s.toml:"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("numerics.state"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)parseScene(t, "s.toml", {"numerics.sqrt=fast"}), ConfigError);
    EXPECT_THROW((void)parseScene(t, "s.toml", {"numerics.response=impulse", "numerics.dashpot_velocity=extrapolated"}),
                 ConfigError);
    // Round trip of every option through the resolved scene.
    const Scene s = parseScene(t, "s.toml", {"numerics.sqrt=rsqrt_newton", "numerics.response=impulse",
                                             "numerics.integrator=symplectic_euler", "relax.max_overlap=0.02"});
    const Scene back = parseScene(sceneToToml(s), "back.toml");
    EXPECT_EQ(back.numerics.sqrt, SqrtMode::RsqrtNewton);
    EXPECT_EQ(back.numerics.response, CollisionResponse::Impulse);
    EXPECT_EQ(back.numerics.integrator, Integrator::SymplecticEuler);
    EXPECT_TRUE(back.relax.enabled);
    EXPECT_EQ(back.relax.max_overlap, 0.02);
}

TEST(NumericsScene, MixedPrecisionRefusesTheAbsoluteFormAlsoForASceneBuiltInCode) {
    // The parser refuses it with the key; a Scene assembled in code meets the same rule at create().
    Scene s = parseScene(pairScene(0.2, 1e-4, 0.0, "mixed"), "s.toml");
    s.numerics.state = StateForm::Absolute;
    auto executor = makeExecutor("serial", 1);
    try {
        (void)Simulation::create(s, *executor, {});
        FAIL() << "accepted";
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "s.toml: numerics.state: " + stateConflict(Precision::Mixed, StateForm::Absolute));
    }
    EXPECT_TRUE(stateConflict(Precision::Float32, StateForm::Absolute).empty());
    EXPECT_TRUE(stateConflict(Precision::Mixed, StateForm::Displacement).empty());
}

// ------------------------------------------------------------------------------------------------
// Time-corrected dt change (H12)

TEST(NumericsDtChange, VelocityIsContinuousAndTheFallStaysExact) {
    for (const char* integrator : {"position_verlet", "velocity_verlet", "symplectic_euler"}) {
        const std::string t = "[world]\nsize = [10.0, 200.0]\n[time]\nprecision = \"float64\"\ndt = 1e-3\n"
                              "[[particles]]\nspawn = \"list\"\npositions = [[5.0, 100.0]]\n"
                              "velocities = [[0.0, 2.0]]\n[gravity]\nacceleration = [0.0, -9.81]\n";
        TestWorld w = world(t, {std::string("numerics.integrator=") + integrator});
        w->advance(500);
        Snapshot before, after;
        w->snapshot(before);
        w->setDt(2.5e-4);
        w->snapshot(after);
        EXPECT_NEAR(after.velocity[1], before.velocity[1], 1e-6) << integrator;
        EXPECT_EQ(after.time, before.time);
        w->advance(2000); // 0.5 s more
        w->snapshot(after);
        const double t_end = 1.0;
        EXPECT_NEAR(after.time, t_end, 1e-12);
        const double y = 100.0 + 2.0 * t_end - 0.5 * 9.81 * t_end * t_end;
        EXPECT_NEAR(after.position[1], y, 1e-9) << integrator; // constant a: Verlet is exact
        EXPECT_NEAR(after.velocity[1], 2.0 - 9.81 * t_end, 1e-9) << integrator;
    }
}

TEST(NumericsDtChange, RefusesAStepAboveTheLimit) {
    TestWorld w = world(pairScene(0.2, 1e-4, 0.0), {});
    EXPECT_THROW(w->setDt(10.0 * w->timeStepInfo().dt_critical), ConfigError);
    EXPECT_THROW(w->setDt(-1.0), ConfigError);
}

// ------------------------------------------------------------------------------------------------
// Overlap warning (H5) and relaxation (H2)

TEST(NumericsOverlap, WarnsBeyondTheDesignSpeedOnlyThen) {
    const double dt = contactTime(0.0) / 50;
    auto run = [&](double speed) {
        std::string t = pairScene(0.0, dt, 0.5);
        const std::string slow = "velocities = [[" + num(0.5 * kSpeed) + ", 0.0], [" + num(-0.5 * kSpeed) + ", 0.0]]";
        t.replace(t.find(slow), slow.size(),
                  "velocities = [[" + num(0.5 * speed) + ", 0.0], [" + num(-0.5 * speed) + ", 0.0]]");
        TestWorld w = world(t, {});
        w->advance(200);
        return std::make_pair(w->takeWarnings(), w->maxOverlapSeen());
    };
    TestWorld probe = world(pairScene(0.0, dt, 0.5), {});
    const double v_design = probe->timeStepInfo().design_speed;
    EXPECT_NEAR(v_design, 0.01 * kRadius * omega0(), 1e-12);
    const auto [quiet, overlap_slow] = run(v_design);
    EXPECT_TRUE(quiet.empty());
    EXPECT_NEAR(overlap_slow, 0.01 * kRadius, 0.001 * kRadius); // δ_max = v/ω0 at the design speed
    const auto [loud, overlap_fast] = run(20.0 * v_design);      // δ ≈ 20 % R
    ASSERT_FALSE(loud.empty());
    EXPECT_GT(overlap_fast, 0.1 * kRadius);
    EXPECT_NE(loud.front().find("particles 0 and 1"), std::string::npos) << loud.front();
    EXPECT_NE(loud.front().find("design speed"), std::string::npos) << loud.front();
}

TEST(NumericsRelax, DeepOverlapsAtSpawnAreRelaxedBeforeStepZero) {
    // 400 disks on a hex lattice at 0.7 x the diameter: about 30 % R overlap, in a box with room.
    const std::string t = "[world]\nsize = [60.0, 60.0]\n[[particles]]\nspawn = \"hex\"\ncount = 400\nradius = 0.5\n"
                          "spacing = 0.7\nregion = [15.0, 15.0, 45.0, 45.0]\n[contacts]\nstiffness = 1e4\ndamping = 5.0\n"
                          "[walls]\nstiffness = 1e4\n[relax]\nmax_overlap = 0.01\n";
    TestWorld raw = world(t, {"relax.max_steps=1"});
    EXPECT_GT(raw->relaxReport().initial_max_overlap, 0.25 * 0.5);
    for (const auto& c : allBackendConfigs()) {
        if (c.threads > 2) continue;
        TestWorld w = world(t, {}, c.backend, c.threads);
        const RelaxReport& r = w->relaxReport();
        EXPECT_TRUE(r.ran);
        EXPECT_TRUE(r.converged) << r.summary();
        EXPECT_LE(r.final_max_overlap, 0.01 * 0.5);
        Observables o = w->observables();
        EXPECT_LE(o.max_overlap, 0.01 * 0.5 * 1.0001);
        EXPECT_LT(o.kinetic_energy, 1e-15); // spawned at rest: round-off of the start-up only
        w->advance(2000);
        o = w->observables();
        // The springs held at most ½k(0.01R)² each: the gas that follows stays that cold.
        EXPECT_LT(o.kinetic_energy, 400 * 3 * 0.5 * 1e4 * std::pow(0.005, 2));
        EXPECT_TRUE(w->takeWarnings().empty());
    }
    // Without [relax]: the same spawn warns at step 0 and names the fix.
    std::string bare = t.substr(0, t.find("[relax]"));
    TestWorld b = world(bare, {});
    bool warned = false;
    for (const auto& m : b.warnings) warned |= m.find("at spawn") != std::string::npos && m.find("[relax]") != std::string::npos;
    EXPECT_TRUE(warned);
}

} // namespace
} // namespace particles::test
