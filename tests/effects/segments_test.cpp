// [[segments]] (effects/segments.hpp): static line-segment walls with the box walls' law on the
// disk–segment distance. Each test has an analytic reference or a brute-force one.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = 3.141592653589793;

std::string segment(double x0, double y0, double x1, double y1, double k, double c) {
    std::ostringstream s;
    s.precision(17);
    s << "[[segments]]\nfrom = [" << x0 << ", " << y0 << "]\nto = [" << x1 << ", " << y1 << "]\nstiffness = " << k
      << "\ndamping = " << c << "\n";
    return s.str();
}

/// One disk of radius 1 and mass π (density 1) at (x, y) with velocity (vx, vy), in float64.
std::string oneDisk(double x, double y, double vx, double vy) {
    std::ostringstream s;
    s.precision(17);
    s << "[world]\nsize = [100.0, 100.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n"
      << "[[particles]]\nspawn = \"list\"\npositions = [[" << x << ", " << y << "]]\nvelocities = [[" << vx << ", "
      << vy << "]]\nradius = 1.0\ndensity = 1.0\n";
    return s.str();
}

std::array<double, 2> positionOf(Simulation& sim, std::size_t id = 0) {
    Snapshot s;
    sim.snapshot(s);
    return {s.position[2 * id], s.position[2 * id + 1]};
}

TEST(Segments, DiskAtRestOnAHorizontalSegmentCarriesItsWeight) {
    // Dropped from just above the equilibrium and damped (ζ ≈ 0.5): at rest, k·δ = m·g.
    const double k = 1e5, m = kPi, g = 9.81;
    const double c = 2.0 * 0.5 * std::sqrt(k * m);
    auto w = makeWorld(oneDisk(50.0, 21.0, 0.0, 0.0) + "[gravity]\nacceleration = [0.0, -9.81]\n" +
                       segment(10.0, 20.0, 90.0, 20.0, k, c));
    w->advance(static_cast<std::int64_t>(2.0 / w->dt()));
    const Observables o = w->observables();
    EXPECT_NEAR(k * o.max_overlap / (m * g), 1.0, 1e-9);
    EXPECT_NEAR(positionOf(*w.sim)[1], 21.0 - m * g / k, 1e-9);
    EXPECT_NEAR(positionOf(*w.sim)[0], 50.0, 1e-12); // a horizontal floor pushes straight up
}

TEST(Segments, FrictionlessDiskSlidesDownA30DegreeInclineAtGSin30) {
    // The incline runs down to the right; the disk starts at rest at its normal equilibrium
    // overlap, so it slides without bouncing: s(t) = ½·g·sin θ·t².
    const double k = 1e6, m = kPi, g = 9.81, theta = kPi / 6.0;
    const double ex = std::cos(theta), ey = -std::sin(theta); // down the slope
    const double nx = -ey, ny = ex;                            // the upper side's normal
    const double x0 = 10.0, y0 = 80.0, length = 90.0;
    const double delta = m * g * std::cos(theta) / k;
    const double px = x0 + 10.0 * ex + (1.0 - delta) * nx, py = y0 + 10.0 * ey + (1.0 - delta) * ny;
    auto w = makeWorld(oneDisk(px, py, 0.0, 0.0) + "[gravity]\nacceleration = [0.0, -9.81]\n" +
                       segment(x0, y0, x0 + length * ex, y0 + length * ey, k, 50.0));
    const std::int64_t steps = static_cast<std::int64_t>(std::llround(1.0 / w->dt()));
    w->advance(steps);
    const double t = static_cast<double>(steps) * w->dt();
    const auto p = positionOf(*w.sim);
    const double along = (p[0] - px) * ex + (p[1] - py) * ey;
    const double across = (p[0] - px) * nx + (p[1] - py) * ny;
    const double expected = 0.5 * g * std::sin(theta) * t * t;
    EXPECT_NEAR(along / expected, 1.0, 0.005) << "slid " << along << " m, expected " << expected;
    EXPECT_NEAR(across, 0.0, 1e-3 * delta + 1e-9) << "left the surface";
}

TEST(Segments, DiskCannotPassThroughAnEndCap) {
    // A vertical segment from (50, 10) to (50, 50); disks fall onto its top end cap, head on and
    // off centre, at 5 m/s (the design speed is about 1.8 m/s here: overlaps near 3 % of R).
    for (const double offset : {0.0, 0.05, 0.3, 0.9}) {
        auto w = makeWorld(oneDisk(50.0 + offset, 54.0, 0.0, -5.0) + segment(50.0, 10.0, 50.0, 50.0, 1e5, 0.0));
        double min_distance = 1e9; // from the disk's centre to the segment
        bool crossed = false;
        for (int s = 0; s < 4000; ++s) {
            w->advance(1);
            const auto p = positionOf(*w.sim);
            min_distance = std::min(min_distance, std::hypot(p[0] - 50.0, std::max(0.0, p[1] - 50.0)));
            // Beside the segment, the disk stays on the side it came from (head on: on the line).
            if (p[1] < 50.0 && (offset == 0.0 ? p[0] != 50.0 : p[0] < 50.0)) crossed = true;
        }
        EXPECT_FALSE(crossed) << "offset " << offset;
        EXPECT_GT(min_distance, 0.9) << "offset " << offset << ": overlap beyond 10 % of the radius";
        Snapshot s;
        w->snapshot(s);
        if (offset == 0.0) {
            EXPECT_GT(s.velocity[1], 4.99) << "head on: bounces straight back, elastic";
        }
    }
}

/// Σ over every segment (no grid) of the force on each disk, in double: the reference for the
/// grid's cell lists.
TEST(Segments, TheCellListsFindWhatBruteForceFinds) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> ux(0.0, 200.0), uy(0.0, 150.0), angle(0.0, 2 * kPi), len(0.5, 60.0);
    struct Seg {
        double x0, y0, x1, y1;
    };
    std::vector<Seg> segs;
    std::string toml = "[world]\nsize = [200.0, 150.0]\n[time]\ndt = 1e-4\nprecision = \"float64\"\n";
    while (segs.size() < 40) {
        const double x0 = ux(rng), y0 = uy(rng), a = angle(rng), l = len(rng);
        const double x1 = x0 + l * std::cos(a), y1 = y0 + l * std::sin(a);
        if (x1 < 0 || x1 > 200 || y1 < 0 || y1 > 150) continue;
        segs.push_back({x0, y0, x1, y1});
        toml += segment(x0, y0, x1, y1, 1e4, 0.0);
    }
    std::ostringstream group;
    group.precision(17);
    group << "[[particles]]\nspawn = \"list\"\nradius = 0.7\ndensity = 1.0\npositions = [";
    std::vector<std::array<double, 2>> disks;
    for (int i = 0; i < 3000; ++i) {
        disks.push_back({ux(rng), uy(rng)});
        group << (i ? ", " : "") << "[" << disks.back()[0] << ", " << disks.back()[1] << "]";
    }
    group << "]\n";
    auto w = makeWorld(toml + group.str());
    Checkpoint c;
    w->checkpoint(c);
    const double r = 0.7, m = kPi * r * r;
    int touching = 0;
    for (std::size_t slot = 0; slot < c.id.size(); ++slot) {
        const auto& d = disks[static_cast<std::size_t>(c.id[slot])];
        double fx = 0, fy = 0;
        for (const Seg& s : segs) {
            const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
            const double t = std::clamp(((d[0] - s.x0) * ex + (d[1] - s.y0) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
            const double qx = d[0] - (s.x0 + t * ex), qy = d[1] - (s.y0 + t * ey), dist = std::hypot(qx, qy);
            if (dist >= r) continue;
            fx += 1e4 * (r - dist) * qx / dist;
            fy += 1e4 * (r - dist) * qy / dist;
            ++touching;
        }
        EXPECT_NEAR(c.ax[slot], fx / m, 1e-9 * (1.0 + std::abs(fx / m))) << "disk " << c.id[slot];
        EXPECT_NEAR(c.ay[slot], fy / m, 1e-9 * (1.0 + std::abs(fy / m))) << "disk " << c.id[slot];
    }
    EXPECT_GT(touching, 30) << "the test needs disks that touch segments";
}

TEST(Segments, SameBitsOnEveryBackendAndThreadCount) {
    const std::string toml = R"(
[world]
size = [60.0, 60.0]
[time]
dt = "auto"
[[particles]]
count = 1500
radius = [0.3, 0.4]
spawn = "hex"
region = [2.0, 35.0, 58.0, 58.0]
[gravity]
acceleration = [0.0, -9.81]
[contacts]
stiffness = 1e5
damping = 20.0
[walls]
stiffness = 1e5
damping = 20.0
[[segments]]
from = [1.0, 34.0]
to = [28.0, 20.0]
damping = 20.0
[[segments]]
from = [59.0, 34.0]
to = [32.0, 20.0]
damping = 20.0
)";
    std::vector<double> reference;
    for (const auto& config : allBackendConfigs()) {
        auto w = makeWorld(toml, config.backend, config.threads);
        w->advance(600);
        Snapshot s;
        w->snapshot(s);
        if (reference.empty()) {
            reference = s.position;
            continue;
        }
        ASSERT_EQ(s.position.size(), reference.size());
        EXPECT_EQ(std::memcmp(s.position.data(), reference.data(), reference.size() * sizeof(double)), 0)
            << config.backend << " x " << config.threads;
    }
}

Scene parse(const std::string& segments) {
    return parseScene("[world]\nsize = [100.0, 50.0]\n[[particles]]\ncount = 1\n" + segments, "scene.toml");
}

std::string errorOf(const std::string& segments) {
    try {
        parse(segments);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(SegmentsScene, ReadsEveryKeyAndRoundTrips) {
    const Scene s = parse("[[segments]]\nfrom = [1, 2]\nto = [30.5, 2]\nstiffness = 2e5\ndamping = 3\nclamp = true\n"
                          "[[segments]]\nfrom = [5, 5]\nto = [6, 7]\n");
    ASSERT_EQ(s.segments.size(), 2u);
    EXPECT_EQ(s.segments[0].from, (std::array<double, 2>{1.0, 2.0}));
    EXPECT_EQ(s.segments[0].to, (std::array<double, 2>{30.5, 2.0}));
    EXPECT_EQ(s.segments[0].stiffness, 2e5);
    EXPECT_EQ(s.segments[0].damping, 3.0);
    EXPECT_TRUE(s.segments[0].clamp);
    EXPECT_EQ(s.segments[1].stiffness, 1e5); // [walls]' defaults
    EXPECT_EQ(s.segments[1].damping, 0.0);
    EXPECT_FALSE(s.segments[1].clamp);
    const Scene back = parseScene(sceneToToml(s), "resolved.toml");
    ASSERT_EQ(back.segments.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(back.segments[i].from, s.segments[i].from);
        EXPECT_EQ(back.segments[i].to, s.segments[i].to);
        EXPECT_EQ(back.segments[i].stiffness, s.segments[i].stiffness);
        EXPECT_EQ(back.segments[i].damping, s.segments[i].damping);
        EXPECT_EQ(back.segments[i].clamp, s.segments[i].clamp);
    }
}

TEST(SegmentsScene, BadEntriesNameTheEntryAndLine) {
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [1, 2]\nto = [30, 2]\n[[segments]]\nfrom = [4, 4]\nto = [4, 4]\n"),
              "scene.toml:10: segments[1].to: the segment has zero length: from and to are both [4, 4]");
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [nan, 2]\nto = [30, 2]\n"),
              "scene.toml:6: segments[0].from[0]: must be finite, got nan");
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [1, 2]\nto = [130, 2]\n"),
              "scene.toml:7: segments[0].to: [130, 2] is outside the world [0, 100] x [0, 50]");
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [1, 2]\n"), "scene.toml:5: segments[0].to: missing required key");
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [1, 2]\nto = [3, 4]\nstifness = 1\n"),
              "scene.toml:8: segments[0].stifness: unknown key; did you mean 'stiffness'?");
    EXPECT_EQ(errorOf("[[segments]]\nfrom = [1, 2]\nto = [3, 4]\nstiffness = -1\n"),
              "scene.toml:8: segments[0].stiffness: must be > 0, got -1");
    EXPECT_EQ(errorOf("[segments]\nfrom = [1, 2]\nto = [3, 4]\n"),
              "scene.toml:5: segments: expected an array of tables ([[segments]], double brackets), got a table");
}

} // namespace
} // namespace particles::test
