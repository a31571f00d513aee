// Statics and free flight with exact answers: a resting column (docs/numerics.md §2.6), free fall far
// from the origin in float32 (H9) and the start-up from a velocity (H12).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

constexpr double kPi = std::numbers::pi;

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
// A column of N disks on the floor

constexpr int kColumn = 10;
constexpr double kRadius = 1.0;
constexpr double kMass = kPi * kRadius * kRadius; // density 1
constexpr double kStiffness = 1e4;                // contacts and floor alike
constexpr double kGravity = 10.0;
constexpr double kWeight = kMass * kGravity;       // m·g; one overlap step m·g/k = 3.1e-3 R

std::string columnScene(const std::vector<double>& heights) {
    // ζ = 0.5 for a disk pair (m_eff = m/2) and for the floor (m_eff = m).
    const double c_pair = 2.0 * 0.5 * std::sqrt(kStiffness * 0.5 * kMass);
    const double c_wall = 2.0 * 0.5 * std::sqrt(kStiffness * kMass);
    std::string toml = "[world]\nsize = [10.0, 40.0]\n[time]\ndt = \"auto\"\nprecision = \"float64\"\n";
    toml += "[[particles]]\nspawn = \"list\"\nradius = " + num(kRadius) + "\ndensity = 1.0\npositions = [";
    for (std::size_t i = 0; i < heights.size(); ++i) {
        if (i) toml += ", ";
        toml += pair(5.0, heights[i]);
    }
    toml += "]\n[gravity]\nacceleration = " + pair(0.0, -kGravity) + "\n";
    toml += "[contacts]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c_pair) + "\n";
    toml += "[walls]\nsides = [\"bottom\"]\nstiffness = " + num(kStiffness) + "\ndamping = " + num(c_wall) + "\n";
    return toml;
}

/// Analytic rest state, bottom disk first: the floor carries N·m·g, so its overlap is N·m·g/k;
/// the i-th contact from the top carries the i disks above it: overlap i·m·g/k.
std::vector<double> equilibriumHeights() {
    std::vector<double> y(kColumn);
    y[0] = kRadius - kColumn * kWeight / kStiffness;
    for (int b = 0; b + 1 < kColumn; ++b) y[b + 1] = y[b] + 2.0 * kRadius - (kColumn - 1 - b) * kWeight / kStiffness;
    return y;
}

struct ColumnError {
    double floor = 0.0;    ///< |k·δ_floor / (N·m·g) − 1|
    double contacts = 0.0; ///< max over contacts of |δ_i / (i·m·g/k) − 1|
    double speed = 0.0;    ///< max |v|
};

ColumnError columnError(TestWorld& w) {
    Snapshot s;
    w->snapshot(s);
    ColumnError e;
    const double floor_force = kStiffness * (kRadius - s.position[1]);
    e.floor = std::abs(floor_force / (kColumn * kWeight) - 1.0);
    for (int b = 0; b + 1 < kColumn; ++b) {
        const double overlap = 2.0 * kRadius - (s.position[2 * b + 3] - s.position[2 * b + 1]);
        const int above = kColumn - 1 - b; // disks resting on this contact
        e.contacts = std::max(e.contacts, std::abs(overlap / (above * kWeight / kStiffness) - 1.0));
    }
    for (double v : s.velocity) e.speed = std::max(e.speed, std::abs(v));
    for (int b = 0; b < kColumn; ++b) EXPECT_EQ(s.position[2 * b], 5.0) << "the column stays exactly vertical";
    return e;
}

TEST(Statics, ColumnStartedAtEquilibriumStaysThere) {
    // The analytic rest state is a fixed point of the scheme up to round-off: the residual force
    // is ~k·ulp(y) ≈ 4e-11 N per disk against a weight of 31 N. Relative overlap errors are then
    // ~ulp(20)/δ ≈ 1e-12 (§2.6 [chk]: 1e-10 reachable in float64); the bound is 1e-10.
    TestWorld w = makeWorld(columnScene(equilibriumHeights()));
    w->advance(5000);
    const ColumnError e = columnError(w);
    std::printf("[ figures  ] column at rest, 5000 steps: floor force err %.2e  overlap err %.2e  max |v| %.2e\n",
                e.floor, e.contacts, e.speed);
    EXPECT_LE(e.floor, 1e-10);
    EXPECT_LE(e.contacts, 1e-10);
    EXPECT_LE(e.speed, 1e-9);
}

TEST(Statics, ColumnDroppedFromAboveSettlesToTheAnalyticState) {
    // Start with gaps of 0.02 R under every disk and let the dashpots settle it. The slowest mode
    // of the chain (ω ≈ 0.15·√(k/m)) has ζ ≈ 0.05 and decays as e^{−0.45 t}; 60 s of simulated
    // time takes the 0.02 R start-up error well below 1e-10 of the smallest overlap.
    std::vector<double> y(kColumn);
    for (int b = 0; b < kColumn; ++b) y[b] = kRadius + 0.02 + b * (2.0 * kRadius + 0.02);
    TestWorld w = makeWorld(columnScene(y));
    const auto steps = static_cast<std::int64_t>(60.0 / w->dt());
    w->advance(steps);
    const ColumnError e = columnError(w);
    std::printf("[ figures  ] column dropped, %lld steps (%.0f s): floor force err %.2e  overlap err %.2e  "
                "max |v| %.2e\n",
                static_cast<long long>(steps), steps * w->dt(), e.floor, e.contacts, e.speed);
    EXPECT_LE(e.floor, 1e-10);
    EXPECT_LE(e.contacts, 1e-10);
    EXPECT_LE(e.speed, 1e-9);
}

// ------------------------------------------------------------------------------------------------
// H9: float32 far from the origin

std::string fallScene(double y0, double g, double dt, const char* precision, double vx = 0.0, double vy = 0.0) {
    return "[world]\nsize = [100.0, 10000.0]\n[time]\ndt = " + num(dt) + "\nprecision = \"" + precision +
           "\"\n[[particles]]\nspawn = \"list\"\nradius = 1.0\ndensity = 1.0\npositions = [" + pair(50.0, y0) +
           "]\nvelocities = [" + pair(vx, vy) + "]\n[gravity]\nacceleration = " + pair(0.0, -g) + "\n";
}

/// The same fall with x_prev stored instead of the displacement (x+ = 2x − x− + g·dt², every
/// operation rounded to float32): what the engine would do without the D-form.
double dropWithPreviousPosition(double y0, double g, double dt, int steps) {
    const float gdt2 = static_cast<float>(-g) * static_cast<float>(dt * dt);
    float y = static_cast<float>(y0);
    float y_prev = y - static_cast<float>(0.5 * g * dt * dt); // x_{−1} = x0 − v0·dt + ½g·dt²
    for (int k = 0; k < steps; ++k) {
        const float next = (2.0f * y - y_prev) + gdt2;
        y_prev = y;
        y = next;
    }
    return y0 - static_cast<double>(y);
}

TEST(Statics, Float32FreeFallFarFromTheOriginMatchesHalfGTSquared) {
    // A world 1e4 tall, dt = 1e-4, gravity only. At y0 = 5000 float32 spacing is 4.9e-4; with
    // g = 9.81 one step's g·dt² = 9.8e-8 is far below half of it, so an x_prev integrator never
    // moves (§6.1). The D-form accumulates the displacement, whose rounding then enters x only
    // as a bounded sawtooth: error ≲ ulp²/(8·g·dt²), 3e-3 for g = 981 at y0 = 5000. With g = 981
    // (DESIGN's example units) the drop is resolved after 1000 steps; with g = 9.81 after 10⁴
    // (NUMERICS H9 [chk]: 4.905 at t = 1 s). Bound 1e-3 (H9 asks 0.1 %).
    struct Case {
        double y0, g;
        int steps;
    };
    for (const Case& c : {Case{100.0, 981.0, 1000}, Case{1000.0, 981.0, 1000}, Case{5000.0, 981.0, 1000},
                          Case{9000.0, 981.0, 1000}, Case{5000.0, 9.81, 10000}, Case{9000.0, 9.81, 10000}}) {
        constexpr double dt = 1e-4;
        TestWorld w = makeWorld(fallScene(c.y0, c.g, dt, "float32"));
        w->advance(c.steps);
        Snapshot s;
        w->snapshot(s);
        const double t = c.steps * dt;
        const double want = 0.5 * c.g * t * t;
        const double drop = c.y0 - s.position[1];
        const double naive = dropWithPreviousPosition(c.y0, c.g, dt, c.steps);
        std::printf("[ figures  ] float32 fall y0 %5.0f g %6.2f %5d steps: drop %.6f want %.6f rel err %+.2e "
                    "(x_prev form: %+.2e)\n",
                    c.y0, c.g, c.steps, drop, want, drop / want - 1.0, naive / want - 1.0);
        EXPECT_NEAR(drop / want, 1.0, 1e-3) << "y0 " << c.y0 << ", g " << c.g;
        EXPECT_EQ(s.position[0], 50.0);
        // The check has teeth: the x_prev form misses the drop entirely (or by > 10 %) here.
        EXPECT_GT(std::abs(naive / want - 1.0), 0.1) << "y0 " << c.y0 << ", g " << c.g;
    }
}

TEST(Statics, Float32DiskAtRestAtHeightThreeFalls) {
    // NUMERICS §6.1: g·dt² = 9.8e-8 is below half the float32 spacing at 3 (1.2e-7): an x_prev
    // integrator leaves the disk hanging forever. The D-form lets it fall as ½gt².
    constexpr double dt = 1e-4, g = 9.81, y0 = 3.0;
    TestWorld w = makeWorld(fallScene(y0, g, dt, "float32"));
    Snapshot s;
    w->advance(10);
    w->snapshot(s);
    EXPECT_LT(s.position[1], y0) << "the disk must have moved within 10 steps";
    w->advance(990);
    w->snapshot(s);
    const double want = 0.5 * g * 0.1 * 0.1;
    std::printf("[ figures  ] float32 fall y0 3 g 9.81: drop %.8f want %.8f rel err %+.2e (x_prev form drop %.3g)\n",
                y0 - s.position[1], want, (y0 - s.position[1]) / want - 1.0,
                dropWithPreviousPosition(y0, g, dt, 1000));
    EXPECT_NEAR((y0 - s.position[1]) / want, 1.0, 1e-3);
    EXPECT_EQ(dropWithPreviousPosition(y0, g, dt, 1000), 0.0) << "the x_prev form does not move at all";
}

// ------------------------------------------------------------------------------------------------
// H12: start-up from a velocity

TEST(Statics, ThrownDiskFollowsTheParabolaFromStepOne) {
    // d_0 = v0·dt − ½g·dt² makes x_n = x0 + v0·t + ½g·t² exact in exact arithmetic (a sum of
    // (v0 + (k − ½)g·dt)·dt); in float64 only the n additions of x += d round: ≲ n·ulp(x).
    // Without the ½g·dt² term the drop would be off by ½g·dt·t (relative dt/t: 1e-3 at n = 1000).
    constexpr double dt = 1e-3, g = 9.81, x0 = 50.0, y0 = 50.0, vx = 3.0, vy = 4.0;
    TestWorld w = makeWorld(fallScene(y0, g, dt, "float64", vx, vy));
    Snapshot s;
    w->snapshot(s);
    EXPECT_NEAR(s.velocity[0], vx, 1e-15 * vx);
    EXPECT_NEAR(s.velocity[1], vy, 4e-15 * vy) << "the reported velocity at step 0 is v0";
    double worst = 0.0;
    for (int n : {1, 2, 10, 100, 1000}) {
        w->advance(n - w->step());
        w->snapshot(s);
        const double t = n * dt;
        const double want_x = x0 + vx * t, want_y = y0 + vy * t - 0.5 * g * t * t;
        const double scale = std::hypot(vx * t, vy * t - 0.5 * g * t * t); // the displacement
        const double err = std::hypot(s.position[0] - want_x, s.position[1] - want_y) / scale;
        worst = std::max(worst, err);
        EXPECT_LE(err, 1e-12) << "step " << n;
        EXPECT_NEAR(s.velocity[1], vy - g * t, 1e-12 * std::abs(vy)) << "step " << n;
    }
    std::printf("[ figures  ] thrown disk float64: max relative displacement error %.2e\n", worst);
}

TEST(Statics, ReportedStartVelocityIsExactlyV0) {
    // With a power-of-two dt and dyadic v0, g every operation of the start-up is exact, so the
    // reported v = d_0/dt + ½g·dt must give back v0 bit for bit (also in float32: d_0 needs 18
    // bits), and in float64 x_1 = x0 + v0·dt − ½g·dt² exactly.
    constexpr double dt = 1.0 / 1024.0, g = 9.8125, vx = 3.0, vy = 4.0;
    for (const char* precision : {"float64", "float32"}) {
        TestWorld w = makeWorld(fallScene(50.0, g, dt, precision, vx, vy));
        Snapshot s;
        w->snapshot(s);
        EXPECT_EQ(s.velocity[0], vx) << precision;
        EXPECT_EQ(s.velocity[1], vy) << precision;
        w->advance(1);
        w->snapshot(s);
        if (std::string(precision) == "float64") {
            EXPECT_EQ(s.position[1], 50.0 + vy * dt - 0.5 * g * dt * dt);
        }
        EXPECT_EQ(s.velocity[1], vy - g * dt) << precision;
    }
}

} // namespace
} // namespace particles::test
