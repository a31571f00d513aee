// Simulation::stateView(), setPositions() and setVelocities() (issue 17, the Python module's view
// and setters): the view is the engine's memory in its slot order, an edit reads back, moves the
// disks as the physics says, recomputes the forces, and a bad one changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

const char* kPile = R"(
[world]
size = [60.0, 50.0]
[time]
precision = "PRECISION"
[[particles]]
count = 300
radius = [0.5, 0.8]
spawn = "hex"
region = [1.0, 5.0, 59.0, 49.0]
[gravity]
[contacts]
damping = 5.0
[walls]
)";

std::string pile(const std::string& precision) {
    std::string text = kPile;
    text.replace(text.find("PRECISION"), 9, precision);
    return text;
}

template <class T>
double at(const void* array, std::size_t i) { return static_cast<const T*>(array)[i]; }
double value(const void* array, int bits, std::size_t i) { return bits == 64 ? at<double>(array, i) : at<float>(array, i); }

TEST(StateView, IsTheEnginesMemoryInSlotOrderWithTheIds) {
    for (const std::string precision : {"float32", "float64", "mixed"}) {
        SCOPED_TRACE(precision);
        TestWorld w = makeWorld(pile(precision));
        w->advance(40); // past reorderings by grid cell
        const Simulation::StateView v = w->stateView();
        Snapshot s;
        w->snapshot(s);
        const ParticleConstants c = w->constants();
        ASSERT_EQ(v.count, 300u);
        EXPECT_EQ(v.position_bits, precision == "float32" ? 32 : 64);
        EXPECT_EQ(v.value_bits, precision == "float64" ? 64 : 32);
        std::vector<int> seen(300, 0);
        bool reordered = false;
        for (std::size_t i = 0; i < v.count; ++i) {
            const std::uint32_t id = v.id[i];
            ASSERT_LT(id, 300u);
            ++seen[id];
            reordered |= id != i;
            EXPECT_EQ(value(v.x, v.position_bits, i), s.position[2 * id]);
            EXPECT_EQ(value(v.y, v.position_bits, i), s.position[2 * id + 1]);
            EXPECT_EQ(value(v.radius, v.value_bits, i), c.radius[id]);
        }
        EXPECT_EQ(seen, std::vector<int>(300, 1));
        EXPECT_TRUE(reordered);
    }
}

TEST(SetVelocities, AFreeDiskMovesAtTheVelocitySet) {
    TestWorld w = makeWorld(R"(
[world]
size = [100.0, 100.0]
[time]
dt = 0.01
precision = "float64"
[[particles]]
spawn = "list"
positions = [[50.0, 50.0]]
)");
    w->advance(3);
    w->setVelocities({3.0, -2.0});
    Snapshot s;
    w->snapshot(s);
    EXPECT_DOUBLE_EQ(s.velocity[0], 3.0);
    EXPECT_DOUBLE_EQ(s.velocity[1], -2.0);
    w->advance(10);
    w->snapshot(s);
    EXPECT_NEAR(s.position[0], 50.0 + 10 * 0.01 * 3.0, 1e-12);
    EXPECT_NEAR(s.position[1], 50.0 - 10 * 0.01 * 2.0, 1e-12);
}

TEST(SetPositions, MovesTheDisksAndRecomputesTheForces) {
    // Two disks of radius 1 (mass π) at rest, 3 m apart; moved to 1.9 m: δ = 0.1, a = k·δ/m.
    TestWorld w = makeWorld(R"(
[world]
size = [20.0, 20.0]
[time]
dt = 1e-4
precision = "float64"
[[particles]]
spawn = "list"
positions = [[5.0, 10.0], [8.0, 10.0]]
[contacts]
stiffness = 1000.0
)");
    Checkpoint c;
    w->checkpoint(c);
    EXPECT_EQ(c.ax[0], 0.0);
    w->setPositions({5.0, 10.0, 6.9, 10.0});
    Snapshot s;
    w->snapshot(s);
    EXPECT_EQ(s.position[2], 6.9);
    EXPECT_DOUBLE_EQ(s.velocity[2], 0.0);
    EXPECT_NEAR(s.observables.max_overlap, 0.1, 1e-12);
    w->checkpoint(c);
    const double a = 1000.0 * 0.1 / M_PI;
    for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(c.ax[i], c.id[i] == 0 ? -a : a, 1e-9 * a);
}

TEST(SetPositions, BadInputIsAConfigErrorAndChangesNothing) {
    TestWorld w = makeWorld(pile("mixed"));
    w->advance(20);
    Snapshot before;
    w->snapshot(before);
    std::vector<double> x = before.position;
    const auto refused = [&](const std::vector<double>& bad, bool positions, const std::string& message) {
        try {
            positions ? w->setPositions(bad) : w->setVelocities(bad);
            ADD_FAILURE() << "accepted: " << message;
        } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
        }
        Snapshot after;
        w->snapshot(after);
        EXPECT_EQ(stateHash(after), stateHash(before));
    };
    refused(std::vector<double>(x.begin(), x.end() - 2), true, "setPositions: expected 300 x 2 values, got 598 numbers");
    auto bad = x;
    bad[2 * 7 + 1] = std::numeric_limits<double>::quiet_NaN();
    refused(bad, true, "setPositions: particle 7 at step 20: (");
    bad = x;
    bad[2 * 9] = 61.0;
    refused(bad, true, "is outside the world [0, 60] x [0, 50]");
    bad = before.velocity;
    bad[0] = std::numeric_limits<double>::infinity();
    refused(bad, false, "setVelocities: particle 0 at step 20: (inf");
}

} // namespace
} // namespace particles::test
