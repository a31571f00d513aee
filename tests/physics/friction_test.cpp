// Tangential friction with history and rotation (contacts.friction, walls.friction;
// physics/tangential_spring.hpp, effects/frictional_contacts.hpp, docs/numerics.md §7). Each test
// has an analytic reference or a bit-for-bit one.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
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
/// ratio 0.5) under gravity tilted by theta: the floor is an incline of angle theta. With mu_r > 0
/// the floor has rolling resistance; v0 is the disk's initial speed along the floor.
std::string diskOnIncline(double theta, double mu, double mu_r = 0.0, double v0 = 0.0) {
    const double k = 1e5, m = kPi, c = 2.0 * 0.5 * std::sqrt(k * m);
    const double y0 = 1.0 - m * kG * std::cos(theta) / k; // at its equilibrium overlap
    std::ostringstream s;
    s.precision(17);
    s << "[world]\nsize = [400.0, 50.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n"
      << "[[particles]]\nspawn = \"list\"\npositions = [[20.0, " << y0 << "]]\nvelocities = [[" << v0
      << ", 0.0]]\nradius = 1.0\ndensity = 1.0\n"
      << "[gravity]\nacceleration = [" << kG * std::sin(theta) << ", " << -kG * std::cos(theta) << "]\n"
      << "[walls]\nsides = [\"bottom\"]\nstiffness = " << k << "\ndamping = " << c << "\nfriction = " << mu << "\n";
    if (mu_r > 0.0) s << "rolling_friction = " << mu_r << "\n";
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

/// The same with a frictional segment wall across the falling cloud and rolling resistance μ_r on
/// the contacts, the walls and the segment (none for mu_r = 0).
std::string rollingDeterminismScene(const std::string& precision, double mu_r) {
    std::string toml = frictionalDeterminismScene(precision) +
                       "\n[[segments]]\nfrom = [20.0, 100.0]\nto = [70.0, 80.0]\nstiffness = 2e4\ndamping = 2.0\n"
                       "friction = 0.4\n";
    if (mu_r == 0.0) return toml;
    const std::string roll = "rolling_friction = " + std::to_string(mu_r) + "\n";
    toml = withLine(toml, "friction = 0.5\n", "friction = 0.5\n" + roll);
    toml = withLine(toml, "friction = 0.3\n", "friction = 0.3\n" + roll);
    return withLine(toml, "friction = 0.4\n", "friction = 0.4\n" + roll);
}

/// Expects the state hash `reference` from `toml` after 300 steps for each skin, reorder cadences
/// 1 and never (serial), and every backend at 2 and 3 threads.
void expectOneHashForSkinsCadencesAndThreads(const std::string& toml, std::uint64_t reference,
                                             std::initializer_list<const char*> skins) {
    for (const char* skin : skins) {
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

/// The checkpoint of `toml` after 300 serial steps, and its state hash in `hash`.
Checkpoint checkpointAfter300(const std::string& toml, std::uint64_t& hash) {
    TestWorld w = makeWorld(toml);
    w->advance(300);
    Checkpoint c;
    w->checkpoint(c);
    Snapshot end;
    w->snapshot(end);
    hash = stateHash(end);
    return c;
}

/// The state hash of `toml` after 300 serial steps, with its checkpoint at step 150 in `at_150`.
std::uint64_t hashOfAStraightRun(const std::string& toml, Checkpoint& at_150) {
    TestWorld w = makeWorld(toml);
    w->advance(150);
    w->checkpoint(at_150);
    w->advance(150);
    Snapshot s;
    w->snapshot(s);
    return stateHash(s);
}

/// A fresh run of `toml` (tbb × 2) resumed from `at_150`: its state hash 150 steps on.
std::uint64_t hashAfterResuming(const std::string& toml, const Checkpoint& at_150) {
    SimulationOptions resume;
    resume.resume_from = &at_150;
    TestWorld w = makeWorld(toml, "tbb", 2, resume);
    w->restore(at_150);
    w->advance(150);
    Snapshot s;
    w->snapshot(s);
    return stateHash(s);
}

TEST(Friction, SlipHistorySurvivesRebuildsReordersSkinsAndThreadsBitForBit) {
    // The slip lives in the list's pair numbering: held by ids across every rebuild and reorder.
    // A slip lost or misplaced at a rebuild would make the hash depend on the skin or cadence.
    for (const char* precision : {"mixed", "float64"}) {
        SCOPED_TRACE(precision);
        const std::string toml = frictionalDeterminismScene(precision);
        std::uint64_t reference = 0;
        const Checkpoint c = checkpointAfter300(toml, reference);
        EXPECT_GT(c.contact_a.size(), 1000u); // many contacts hold a slip at the end
        EXPECT_NE(reference, stateHashAfter(withLine(toml, "friction = 0.5\n", ""), {"serial", 1}, 300, 16));
        expectOneHashForSkinsCadencesAndThreads(toml, reference, {"0.0", "0.02", "0.6"});
    }
}

TEST(Friction, CheckpointRestoreContinuesBitForBit) {
    const std::string toml = frictionalDeterminismScene("mixed");
    Checkpoint at_150;
    const std::uint64_t straight = hashOfAStraightRun(toml, at_150);
    ASSERT_FALSE(at_150.contact_a.empty());
    ASSERT_EQ(at_150.omega.size(), at_150.id.size());
    EXPECT_EQ(hashAfterResuming(toml, at_150), straight);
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

// --- rolling resistance (contacts/walls/segments rolling_friction; docs/numerics.md §7) -------

TEST(FrictionRolling, DiskRollingOnAFloorDeceleratesAtTwoThirdsMuRG) {
    // Thrown at 2 m/s, it slides until it rolls (t = v0/(3μg) = 0.14 s), then rolls with the
    // rolling spring sliding: m a = F_t, I α = −F_t r − μ_r m g r, v = −ω r give a = −(2/3) μ_r g.
    const double mu_r = 0.1;
    TestWorld w = makeWorld(diskOnIncline(0.0, 0.5, mu_r, 2.0));
    const Motion a = motionAt(w, 0.5), b = motionAt(w, 1.5);
    EXPECT_NEAR((b.vx - a.vx) / 1.0 / (-2.0 / 3.0 * mu_r * kG), 1.0, 5e-3);
    EXPECT_NEAR(-b.omega * 1.0 / b.vx, 1.0, 5e-3); // still rolling without slipping
    // Without rolling resistance the same disk rolls on at constant speed.
    TestWorld free = makeWorld(diskOnIncline(0.0, 0.5, 0.0, 2.0));
    const Motion fa = motionAt(free, 0.5), fb = motionAt(free, 1.5);
    EXPECT_NEAR(fb.vx - fa.vx, 0.0, 1e-3);
}

TEST(FrictionRolling, DiskOnAnInclineStaysBelowMuRAndRollsAbove) {
    // Static while tan θ < μ_r: the rolling torque μ_r·m g cos θ·r can balance F_t·r = m g sin θ·r.
    // It creeps by the rolling spring's ξ_r = m g sin θ/k_r (0.7 mm here) and rings down; the
    // bound 1e-3 m/s is 1/600 of the 0.65 m/s it reaches in 2 s without rolling resistance.
    const double mu_r = 0.1;
    TestWorld rest = makeWorld(diskOnIncline(std::atan(0.05), 0.5, mu_r));
    const Motion m = motionAt(rest, 2.0);
    EXPECT_LT(std::abs(m.vx), 1e-3);
    Snapshot s;
    rest->snapshot(s);
    EXPECT_LT(std::abs(s.position[0] - 20.0), 5e-3);
    // Above, it rolls at a = (2/3)·g·(sin θ − μ_r cos θ).
    const double theta = std::atan(0.15);
    TestWorld rolls = makeWorld(diskOnIncline(theta, 0.5, mu_r));
    const Motion a = motionAt(rolls, 0.5), b = motionAt(rolls, 1.5);
    EXPECT_NEAR((b.vx - a.vx) / (2.0 / 3.0 * kG * (std::sin(theta) - mu_r * std::cos(theta))), 1.0, 5e-3);
    // The same on a segment wall inclined at θ (its rolling_friction): at rest below, rolling above.
    for (const double tan_theta : {0.05, 0.15}) {
        const double t = std::atan(tan_theta);
        TestWorld seg = makeWorld(diskOnSegmentIncline(t, 0.5) + "rolling_friction = 0.1\n");
        auto speedAt = [&](double time) {
            seg->advance(static_cast<std::int64_t>(std::llround((time - seg->time()) / seg->dt())));
            Snapshot sn;
            seg->snapshot(sn);
            return std::hypot(sn.velocity[0], sn.velocity[1]);
        };
        const double v1 = speedAt(0.5), v2 = speedAt(1.5);
        if (tan_theta < mu_r)
            EXPECT_LT(v2, 1e-3);
        else
            EXPECT_NEAR((v2 - v1) / (2.0 / 3.0 * kG * (std::sin(t) - mu_r * std::cos(t))), 1.0, 5e-3);
    }
}

/// Two disks of radii 1 and 0.5 (density 1) in an oblique impact, undamped; rolling keys `rolling`.
std::string unequalPair(const std::string& rolling) {
    return "[world]\nsize = [100.0, 100.0]\n[time]\ndt = 1e-4\nprecision = \"float64\"\n"
           "[[particles]]\nspawn = \"list\"\npositions = [[50.0, 50.0]]\nradius = 1.0\ndensity = 1.0\n"
           "[[particles]]\nspawn = \"list\"\npositions = [[47.0, 50.6]]\nvelocities = [[1.0, 0.0]]\nradius = 0.5\n"
           "density = 1.0\n[contacts]\nstiffness = 1e5\ndamping = 0.0\nfriction = 1000.0\n" +
           rolling;
}

TEST(FrictionRolling, UndampedRollingSpringCreatesNoEnergy) {
    // Sticking tangential spring; the rolling spring sticks too (μ_r = 1000: while in contact the
    // energy, its spring's ½·k_r·ξ_r² included, is kept up to the scheme's error) or slides
    // (μ_r = 0.02). Either way the energy after the impact is at most the energy before: a
    // contact that ends forgets its ξ_r (as LAMMPS's history), and sliding only takes energy out.
    // Disks of unequal radii spin at different rates, so the rolling spring works.
    struct Run {
        double before, after, worst_in_contact, spin;
    };
    auto run = [](const std::string& rolling) {
        TestWorld w = makeWorld(unequalPair(rolling));
        Run r{w->observables().total_energy, 0.0, 0.0, 0.0};
        for (int k = 0; k < 4000; ++k) {
            w->advance(10);
            const Observables o = w->observables();
            if (o.contact_count > 0) r.worst_in_contact = std::max(r.worst_in_contact, std::abs(o.total_energy - r.before));
        }
        Snapshot s;
        w->snapshot(s);
        EXPECT_EQ(s.observables.contact_count, 0);
        r.after = s.observables.total_energy;
        r.spin = s.angular_velocity[0] - s.angular_velocity[1];
        return r;
    };
    const Run free = run(""), stick = run("rolling_friction = 1000.0\nrolling_stiffness = 1e4\n"),
              slide = run("rolling_friction = 0.02\nrolling_stiffness = 1e4\n");
    EXPECT_GT(stick.worst_in_contact, 0.0);
    EXPECT_LT(stick.worst_in_contact, 1e-3 * stick.before);
    EXPECT_LT(stick.after, stick.before * (1.0 + 1e-6));
    EXPECT_LT(slide.after, slide.before * (1.0 + 1e-6));
    // And the rolling spring acted: the relative spin differs from the run without it.
    EXPECT_GT(std::abs(stick.spin - free.spin), 1e-2 * std::abs(free.spin));
    EXPECT_GT(std::abs(slide.spin - free.spin), 1e-3 * std::abs(free.spin));
}

TEST(FrictionRolling, ZeroRollingFrictionKeepsTheBitsOfBefore) {
    // a377e8eba9dee968: this scene's state hash after 300 serial steps on main at aa3ab17, before
    // rolling resistance existed (`particles run … --steps 300` of that build); 67f12d520e208ce8
    // at 7d89007, before the extrapolated dashpot velocity became the default, which "lagged"
    // still gives.
    const std::string toml = rollingDeterminismScene("mixed", 0.0);
    EXPECT_EQ(stateHashAfter(toml, {"serial", 1}, 300, 16), 0xa377e8eba9dee968u);
    EXPECT_EQ(stateHashAfter(withLine(toml, "[contacts]\n", "[numerics]\ndashpot_velocity = \"lagged\"\n[contacts]\n"),
                             {"serial", 1}, 300, 16),
              0x67f12d520e208ce8u);
    std::string zero = withLine(toml, "friction = 0.5\n", "friction = 0.5\nrolling_friction = 0.0\n");
    zero = withLine(zero, "friction = 0.3\n", "friction = 0.3\nrolling_friction = 0\n");
    EXPECT_EQ(stateHashAfter(zero, {"serial", 1}, 300, 16), 0xa377e8eba9dee968u);
    EXPECT_EQ(sceneToToml(parseScene(zero, "t.toml")).find("rolling"), std::string::npos);
    EXPECT_NE(stateHashAfter(rollingDeterminismScene("mixed", 0.1), {"serial", 1}, 300, 16), 0xa377e8eba9dee968u);
}

TEST(FrictionRolling, RollingHistorySurvivesRebuildsReordersSkinsAndThreadsBitForBit) {
    // ξ_r is held, placed and reordered with the slip: misplaced, the hash would follow the skin.
    const std::string toml = rollingDeterminismScene("mixed", 0.1);
    std::uint64_t reference = 0;
    const Checkpoint c = checkpointAfter300(toml, reference);
    ASSERT_EQ(c.contact_roll.size(), c.contact_a.size());
    EXPECT_GT(std::count_if(c.contact_roll.begin(), c.contact_roll.end(), [](double x) { return x != 0.0; }), 1000);
    EXPECT_EQ(c.wall_roll.size(), 4 * c.id.size());
    EXPECT_EQ(c.segment_roll.size(), 4 * c.id.size());
    EXPECT_NE(std::count_if(c.segment_roll.begin(), c.segment_roll.end(), [](double x) { return x != 0.0; }), 0);
    expectOneHashForSkinsCadencesAndThreads(toml, reference, {"0.0", "0.6"});
}

TEST(FrictionRolling, CheckpointRestoreContinuesBitForBitAndRefusesAMissingRoll) {
    const std::string toml = rollingDeterminismScene("mixed", 0.1);
    Checkpoint at_150;
    const std::uint64_t straight = hashOfAStraightRun(toml, at_150);
    ASSERT_FALSE(at_150.contact_roll.empty());
    TestWorld w = makeWorld(toml);
    for (auto field : {&Checkpoint::contact_roll, &Checkpoint::wall_roll, &Checkpoint::segment_roll}) {
        Checkpoint without = at_150;
        (without.*field).clear();
        EXPECT_THROW(w->restore(without), ConfigError);
    }
    EXPECT_EQ(hashAfterResuming(toml, at_150), straight);
}

TEST(FrictionRolling, SceneKeysAndTheirErrors) {
    const std::string base = obliquePair(0.4, 1.0, "\"auto\"");
    const std::string rolling = withLine(base, "friction = 0.4\n", "friction = 0.4\nrolling_friction = 0.1\n");
    const Scene s = parseScene(rolling, "test.toml");
    EXPECT_EQ(s.contacts.tangential.rolling_friction, 0.1);
    EXPECT_DOUBLE_EQ(s.contacts.tangential.rollingStiffnessFor(1e5), 2.25 * 0.01 * 1e5);
    EXPECT_DOUBLE_EQ(s.contacts.tangential.rollingDampingFor(1e5, 1.0), std::sqrt(2.25 * 0.01 / 2.0));
    const Scene again = parseScene(sceneToToml(s), "resolved.toml");
    EXPECT_EQ(again.contacts.tangential.rolling_friction, 0.1);
    EXPECT_TRUE(again.contacts.tangential.rolling_stiffness_auto && again.contacts.tangential.rolling_damping_auto);
    const Scene set = parseScene(withLine(rolling, "rolling_friction = 0.1\n",
                                          "rolling_friction = 0.1\nrolling_stiffness = 2e3\nrolling_damping = 0.5\n"),
                                 "t.toml");
    EXPECT_EQ(parseScene(sceneToToml(set), "r.toml").contacts.tangential.rollingStiffnessFor(1e5), 2e3);
    EXPECT_EQ(parseScene(sceneToToml(set), "r.toml").contacts.tangential.rollingDampingFor(1e5, 1.0), 0.5);

    EXPECT_EQ(parseError(withLine(rolling, "rolling_friction = 0.1", "rolling_friction = -0.1")),
              "test.toml:16: contacts.rolling_friction: must be >= 0, got -0.1");
    EXPECT_EQ(parseError(withLine(base, "friction = 0.4\n", "friction = 0.0\nrolling_friction = 0.1\n")),
              "test.toml:16: contacts.rolling_friction: needs friction > 0 in the same table (rolling resists the "
              "rotation that friction gives the disks)");
    EXPECT_EQ(parseError(withLine(rolling, "rolling_friction = 0.1\n", "rolling_friction = 0.1\nrolling_stiffness = 0\n")),
              "test.toml:17: contacts.rolling_stiffness: must be > 0 (a rolling spring of zero stiffness holds nothing)");
    EXPECT_NE(parseError(withLine(rolling, "rolling_friction = 0.1\n", "rolling_friction = 0.1\nrolling_damping = \"x\"\n"))
                  .find("test.toml:17: contacts.rolling_damping: expected a number >= 0 or \"auto\""),
              std::string::npos);
    EXPECT_NE(parseError(diskOnIncline(0.0, 0.5) + "rolling_friction = true\n").find("walls.rolling_friction"),
              std::string::npos);
}

TEST(FrictionRolling, TheTimeStepBoundsTheRotationalModeOfBothSprings) {
    // dt "auto" scales as 1/√k of the stiffest mode at a given damping ratio: with rolling it is
    // 3·k_t + 2·k_r = k·(1 + 4.5·μ_r²) for the automatic springs, whose modes all have the normal
    // damping ratio, so dt shrinks by √1.045 at μ_r = 0.1, damped or not (a damping that grew
    // with the sum of the dashpots would lengthen the contact time instead).
    for (const double damping : {0.0, 100.0}) {
        SCOPED_TRACE(damping);
        const std::string plain = obliquePair(0.4, damping, "\"auto\"");
        const double dt0 = makeWorld(plain)->dt();
        const double dt_r = makeWorld(withLine(plain, "friction = 0.4\n", "friction = 0.4\nrolling_friction = 0.1\n"))->dt();
        EXPECT_NEAR(dt0 / dt_r, std::sqrt(1.045), 1e-9);
    }
}

} // namespace
} // namespace particles::test
