// Tangential friction with history and rotation (contacts.friction, walls.friction;
// physics/tangential_spring.hpp, effects/frictional_contacts.hpp, docs/numerics.md §7). Each test
// has an analytic reference or a bit-for-bit one.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "support/scene_text.hpp"
#include "support/state_hash_after.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kG = 9.81;

/// A disk of radius 1 and mass π resting on the floor (the bottom wall, k = 1e5, normal damping
/// ratio 0.5) under gravity tilted by theta: the floor is an incline of angle theta.
std::string diskOnIncline(double theta, double mu) {
    const double k = 1e5, m = kPi, c = 2.0 * 0.5 * std::sqrt(k * m);
    const double y0 = 1.0 - m * kG * std::cos(theta) / k; // at its equilibrium overlap
    std::ostringstream s;
    s.precision(17);
    s << "[world]\nsize = [400.0, 50.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n"
      << "[[particles]]\nspawn = \"list\"\npositions = [[20.0, " << y0 << "]]\nradius = 1.0\ndensity = 1.0\n"
      << "[gravity]\nacceleration = [" << kG * std::sin(theta) << ", " << -kG * std::cos(theta) << "]\n"
      << "[walls]\nsides = [\"bottom\"]\nstiffness = " << k << "\ndamping = " << c << "\nfriction = " << mu << "\n";
    return s.str();
}

struct Motion {
    double vx, omega;
};
Motion motionAt(TestWorld& w, double t) {
    w->advance(static_cast<std::int64_t>(std::llround((t - w->time()) / w->dt())));
    Snapshot s;
    w->snapshot(s);
    EXPECT_EQ(s.angular_velocity.size(), 1u);
    return {s.velocity[0], s.angular_velocity[0]};
}

TEST(Friction, DiskRollsDownA30DegreeInclineWithoutSlipping) {
    // μ = 0.5 > tan θ / 3: static friction holds, a = (2/3)·g·sin θ (I = ½ m r²) and ω = −v/r.
    const double theta = kPi / 6;
    TestWorld w = makeWorld(diskOnIncline(theta, 0.5));
    const Motion a = motionAt(w, 0.5), b = motionAt(w, 1.5);
    const double expected = 2.0 / 3.0 * kG * std::sin(theta);
    EXPECT_NEAR((b.vx - a.vx) / 1.0 / expected, 1.0, 5e-3);
    EXPECT_NEAR(-b.omega * 1.0 / b.vx, 1.0, 5e-3); // rolls clockwise down the slope (+x)
}

TEST(Friction, DiskSlidesAndSpinsUpBelowTheRollingFriction) {
    // μ = 0.1 < tan θ / 3: it slides, a = g·(sin θ − μ·cos θ), and the friction μ·m·g·cos θ spins
    // it up at α = μ·m·g·cos θ·r / I = 2·μ·g·cos θ / r.
    const double theta = kPi / 6, mu = 0.1;
    TestWorld w = makeWorld(diskOnIncline(theta, mu));
    const Motion a = motionAt(w, 0.5), b = motionAt(w, 1.5);
    EXPECT_NEAR((b.vx - a.vx) / (kG * (std::sin(theta) - mu * std::cos(theta))), 1.0, 5e-3);
    EXPECT_NEAR(-(b.omega - a.omega) / (2.0 * mu * kG * std::cos(theta)), 1.0, 5e-3);
}

/// The same disk on a segment wall inclined at theta (the issue's own incline), released at rest
/// at its equilibrium overlap 250 m up the slope; gravity straight down.
std::string diskOnSegmentIncline(double theta, double mu) {
    const double k = 1e5, m = kPi, c = 2.0 * 0.5 * std::sqrt(k * m);
    const double ex = std::cos(theta), ey = std::sin(theta), delta = m * kG * std::cos(theta) / k;
    const double px = 20.0 + 250.0 * ex, py = 20.0 + 250.0 * ey;
    std::ostringstream s;
    s.precision(17);
    s << "[world]\nsize = [400.0, 200.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n"
      << "[[particles]]\nspawn = \"list\"\npositions = [[" << px - (1.0 - delta) * ey << ", " << py + (1.0 - delta) * ex
      << "]]\nradius = 1.0\ndensity = 1.0\n[gravity]\nacceleration = [0.0, " << -kG << "]\n"
      << "[[segments]]\nfrom = [20.0, 20.0]\nto = [" << 20.0 + 300.0 * ex << ", " << 20.0 + 300.0 * ey
      << "]\nstiffness = " << k << "\ndamping = " << c << "\n";
    s.precision(6);
    s << "friction = " << mu << "\n";
    return s.str();
}

TEST(Friction, DiskRollsDownA30DegreeSegmentWithoutSlipping) {
    // The validation 1 on a segment wall: a = (2/3)·g·sin θ along the slope, ω = v/r
    // (rolling down to the left: counter-clockwise).
    const double theta = kPi / 6;
    TestWorld w = makeWorld(diskOnSegmentIncline(theta, 0.5));
    auto speedAt = [&](double t) {
        w->advance(static_cast<std::int64_t>(std::llround((t - w->time()) / w->dt())));
        Snapshot s;
        w->snapshot(s);
        return std::array<double, 2>{std::hypot(s.velocity[0], s.velocity[1]), s.angular_velocity[0]};
    };
    const auto a = speedAt(0.5), b = speedAt(1.5);
    EXPECT_NEAR((b[0] - a[0]) / (2.0 / 3.0 * kG * std::sin(theta)), 1.0, 5e-3);
    EXPECT_NEAR(b[1] * 1.0 / b[0], 1.0, 5e-3);
    // Frictionless, the same disk slides at g·sin θ and does not turn.
    TestWorld slide = makeWorld(diskOnSegmentIncline(theta, 0.0));
    slide->advance(static_cast<std::int64_t>(std::llround(1.0 / slide->dt())));
    Snapshot s;
    slide->snapshot(s);
    EXPECT_NEAR(std::hypot(s.velocity[0], s.velocity[1]) / (kG * std::sin(theta) * slide->time()), 1.0, 5e-3);
    EXPECT_TRUE(s.angular_velocity.empty());
}

TEST(Friction, FrictionlessWallsLeaveTheDiskWithoutRotation) {
    // friction = 0 is the frictionless scene: no rotation is carried at all, and it slides at
    // g·sin θ.
    const double theta = kPi / 6;
    TestWorld w = makeWorld(diskOnIncline(theta, 0.0));
    w->advance(100);
    Snapshot s;
    w->snapshot(s);
    EXPECT_TRUE(s.angular_velocity.empty());
    Checkpoint c;
    w->checkpoint(c);
    EXPECT_TRUE(c.omega.empty());
    EXPECT_TRUE(c.wall_slip.empty());
}

/// Two equal disks (radius 1, mass π) in an oblique impact: b hits a at rest with offset `b_off`.
std::string obliquePair(double mu, double damping, const std::string& dt) {
    std::ostringstream s;
    s.precision(17);
    s << "[world]\nsize = [100.0, 100.0]\n[time]\ndt = " << dt << "\nprecision = \"float64\"\n"
      << "[[particles]]\nspawn = \"list\"\npositions = [[50.0, 50.0], [46.0, 50.9]]\nvelocities = [[0.0, 0.0], [1.0, 0.0]]\n"
      << "radius = 1.0\ndensity = 1.0\n"
      << "[contacts]\nstiffness = 1e5\ndamping = " << damping << "\n";
    s.precision(6); // friction = 0.4, as a user writes it
    s << "friction = " << mu << "\n";
    return s.str();
}

TEST(Friction, ElasticStickingImpactConservesEnergyToTheIntegratorsOrder) {
    // No damping and μ so large that the contact never slides: the tangential spring stores and
    // returns its energy, so the energy after the impact equals the energy before up to the
    // scheme's error, which falls as dt² (second-order position Verlet).
    auto energyError = [](const std::string& dt) {
        TestWorld w = makeWorld(obliquePair(1e3, 0.0, dt));
        const double before = w->observables().total_energy;
        w->advance(static_cast<std::int64_t>(std::llround(4.0 / w->dt())));
        Snapshot s;
        w->snapshot(s);
        EXPECT_EQ(s.observables.contact_count, 0); // apart again
        EXPECT_NE(s.angular_velocity[0], 0.0);     // and spinning: the tangential force acted
        return std::abs(s.observables.total_energy - before) / before;
    };
    const double coarse = energyError("2e-4"), fine = energyError("1e-4");
    EXPECT_LT(coarse, 1e-3);
    EXPECT_GT(coarse / fine, 3.0); // second order: 4 in the limit
}

TEST(Friction, ImpactConservesAngularMomentumAboutTheOrigin) {
    // Contact forces are equal and opposite and the torques those of forces at the contact point:
    // L = Σ m (x v_y − y v_x) + I ω is kept by the impact, with friction and damping, up to the
    // model's lever arms r_i, r_j (LAMMPS's too), which exceed the centre distance d by the
    // overlap δ: L changes by ∫ δ·F_t dt, of order δ/d ≈ 1e-3 of the pair's spin. A torque of the
    // wrong sign or size would change L by the spin itself.
    TestWorld w = makeWorld(obliquePair(0.3, 5.0, "\"auto\""));
    auto angularMomentum = [&] {
        Snapshot s;
        w->snapshot(s);
        double L = 0.0;
        for (int i = 0; i < 2; ++i)
            L += kPi * (s.position[2 * i] * s.velocity[2 * i + 1] - s.position[2 * i + 1] * s.velocity[2 * i]) +
                 0.5 * kPi * s.angular_velocity[i];
        return L;
    };
    const double before = angularMomentum();
    w->advance(static_cast<std::int64_t>(std::llround(4.0 / w->dt())));
    Snapshot s;
    w->snapshot(s);
    const double spin = 0.5 * kPi * (std::abs(s.angular_velocity[0]) + std::abs(s.angular_velocity[1]));
    EXPECT_GT(spin, 0.1); // friction spun them up (0.93 kg m²/s)
    EXPECT_NEAR(angularMomentum(), before, 1e-2 * spin);
}

std::string frictionalDeterminismScene(const std::string& precision) {
    std::string toml = readFile(PARTICLES_SOURCE_DIR "/perf/scenes/determinism.toml");
    toml = withLine(toml, "precision = \"float32\"", "precision = \"" + precision + "\"");
    toml = withLine(toml, "[contacts]\n", "[contacts]\nfriction = 0.5\n");
    return withLine(toml, "[walls]\n", "[walls]\nfriction = 0.3\n");
}

TEST(Friction, SlipHistorySurvivesRebuildsReordersSkinsAndThreadsBitForBit) {
    // The slip lives in the list's pair numbering: held by ids across every rebuild and reorder.
    // A slip lost or misplaced at a rebuild would make the hash depend on the skin or cadence.
    for (const char* precision : {"mixed", "float64"}) {
        SCOPED_TRACE(precision);
        const std::string toml = frictionalDeterminismScene(precision);
        TestWorld w = makeWorld(toml);
        w->advance(300);
        Checkpoint c;
        w->checkpoint(c);
        Snapshot end;
        w->snapshot(end);
        const std::uint64_t reference = stateHash(end);
        EXPECT_GT(c.contact_a.size(), 1000u); // many contacts hold a slip at the end
        EXPECT_NE(reference, stateHashAfter(withLine(toml, "friction = 0.5\n", ""), {"serial", 1}, 300, 16));
        for (const char* skin : {"0.0", "0.02", "0.6"}) {
            for (const int reorder : {1, 0}) {
                SCOPED_TRACE(std::string("skin ") + skin + ", reorder every " + std::to_string(reorder));
                EXPECT_EQ(stateHashAfter(withLine(toml, "[contacts]\n", std::string("[contacts]\nskin = ") + skin + "\n"),
                                    {"serial", 1}, 300, reorder),
                          reference);
            }
        }
        for (const auto& config : allBackendConfigs()) {
            if (config.threads != 2 && config.threads != 3) continue;
            SCOPED_TRACE(config.backend + " x " + std::to_string(config.threads));
            EXPECT_EQ(stateHashAfter(toml, config, 300, 16), reference);
        }
    }
}

TEST(Friction, CheckpointRestoreContinuesBitForBit) {
    const std::string toml = frictionalDeterminismScene("mixed");
    Checkpoint at_150;
    const std::uint64_t straight = [&] {
        TestWorld w = makeWorld(toml);
        w->advance(150);
        w->checkpoint(at_150);
        w->advance(150);
        Snapshot s;
        w->snapshot(s);
        return stateHash(s);
    }();
    ASSERT_FALSE(at_150.contact_a.empty());
    ASSERT_EQ(at_150.omega.size(), at_150.id.size());
    SimulationOptions resume;
    resume.resume_from = &at_150;
    TestWorld w = makeWorld(toml, "tbb", 2, resume);
    w->restore(at_150);
    w->advance(150);
    Snapshot s;
    w->snapshot(s);
    EXPECT_EQ(stateHash(s), straight);
}

TEST(Friction, RestoreRefusesAContactHistoryThatDoesNotFit) {
    const std::string toml = frictionalDeterminismScene("mixed");
    TestWorld w = makeWorld(toml);
    w->advance(50);
    Checkpoint c;
    w->checkpoint(c);
    ASSERT_FALSE(c.contact_a.empty());
    Checkpoint swapped = c;
    std::swap(swapped.contact_a[0], swapped.contact_b[0]);
    EXPECT_THROW(w->restore(swapped), ConfigError);
    Checkpoint no_spin = c;
    no_spin.omega.clear();
    EXPECT_THROW(w->restore(no_spin), ConfigError);
    // A refused checkpoint leaves the state as it was: the run goes on from step 50.
    EXPECT_EQ(w->step(), 50);
}

std::string parseError(const std::string& toml) {
    try {
        TestWorld w = makeWorld(toml);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(Friction, SceneKeysAndTheSettingsFrictionCannotRunWith) {
    const std::string base = obliquePair(0.4, 1.0, "\"auto\"");
    const Scene s = parseScene(base, "test.toml");
    EXPECT_EQ(s.contacts.tangential.friction, 0.4);
    EXPECT_DOUBLE_EQ(s.contacts.tangential.stiffnessFor(s.contacts.stiffness), 1e5 / 3.0);
    EXPECT_DOUBLE_EQ(s.contacts.tangential.dampingFor(s.contacts.damping), 1.0 / 3.0);
    // The resolved TOML carries the keys and reads back the same.
    const Scene again = parseScene(sceneToToml(s), "resolved.toml");
    EXPECT_EQ(again.contacts.tangential.friction, 0.4);
    EXPECT_TRUE(again.contacts.tangential.tangential_stiffness_auto);
    EXPECT_EQ(parseScene(withLine(base, "friction = 0.4\n", "friction = 0.4\ntangential_stiffness = 2e4\n"), "t.toml")
                  .contacts.tangential.stiffnessFor(1e5),
              2e4);

    EXPECT_EQ(parseError(withLine(base, "friction = 0.4", "friction = -1")), "test.toml:15: contacts.friction: must be >= 0, got -1");
    EXPECT_EQ(parseError(withLine(base, "friction = 0.4\n", "friction = 0.4\ntangential_stiffness = 0\n")),
              "test.toml:16: contacts.tangential_stiffness: must be > 0 (a tangential spring of zero stiffness holds nothing)");
    EXPECT_NE(parseError(withLine(base, "[contacts]\n", "[numerics]\nintegrator = \"velocity_verlet\"\n[contacts]\n"))
                  .find("test.toml:17: contacts.friction: friction needs numerics.integrator"),
              std::string::npos);
    EXPECT_NE(parseError(withLine(base, "friction = 0.4\n", "friction = 0.4\nneighbour_list = false\n"))
                  .find("test.toml:15: contacts.friction: friction keeps each contact's slip in the neighbour list"),
              std::string::npos);
}

TEST(Friction, DefaultTangentialSpringKeepsTheTimeStepOfTheNormalOne) {
    // k_t = k/3 gives the tangential mode 3·k_t = k: dt "auto" is the frictionless one. A
    // stiffer tangential spring (k_t = k) makes the tangential mode govern: dt shrinks by √3.
    const std::string frictionless = obliquePair(0.0, 1.0, "\"auto\"");
    const double dt0 = makeWorld(frictionless)->dt();
    EXPECT_EQ(makeWorld(obliquePair(0.4, 1.0, "\"auto\""))->dt(), dt0);
    const double dt_stiff =
        makeWorld(withLine(obliquePair(0.4, 0.0, "\"auto\""), "friction = 0.4\n", "friction = 0.4\ntangential_stiffness = 1e5\n"))
            ->dt();
    EXPECT_NEAR(makeWorld(obliquePair(0.0, 0.0, "\"auto\""))->dt() / dt_stiff, std::sqrt(3.0), 1e-9);
}

} // namespace
} // namespace particles::test
