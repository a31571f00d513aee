// Open sides (world.open): a disk whose centre crosses an open side is removed and counted as
// outflow; the others go on as if it had never been there, ids stay, and a checkpoint taken after
// removals continues bit for bit. A disk leaving through a closed side is still an error.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

/// Four disks at rest at heights 1, 2, 3, 4 over an open floor, in free fall (no contacts).
std::string fallingDisks(const std::string& extra = "") {
    return R"([world]
size = [10.0, 10.0]
open = ["bottom"]

[time]
dt = 1e-3
precision = "float64"

[[particles]]
spawn = "list"
positions = [[2.0, 1.0], [4.0, 2.0], [6.0, 3.0], [8.0, 4.0]]
radius = 0.1

[gravity]
acceleration = [0.0, -10.0]
)" + extra;
}

TEST(OpenSides, FreeFallLeavesAtTheAnalyticStep) {
    TestWorld w = makeWorld(fallingDisks());
    std::vector<std::int64_t> left_at(4, -1);
    Snapshot s;
    for (int k = 1; k <= 1000; ++k) {
        w->advance(1);
        w->snapshot(s);
        ASSERT_EQ(s.present.size(), 4u);
        std::int64_t gone = 0;
        for (std::size_t id = 0; id < 4; ++id) {
            if (s.present[id]) {
                // The others fall on undisturbed, each in its own id's row: y = y0 − ½·g·t².
                const double t = k * 1e-3;
                EXPECT_NEAR(s.position[2 * id + 1], 1.0 + id - 5.0 * t * t, 1e-9) << "id " << id << " step " << k;
                continue;
            }
            ++gone;
            EXPECT_TRUE(std::isnan(s.position[2 * id]) && std::isnan(s.velocity[2 * id + 1]));
            if (left_at[id] < 0) left_at[id] = k;
        }
        EXPECT_EQ(s.observables.outflow, gone);
        EXPECT_EQ(w->particleCount(), 4u - static_cast<std::size_t>(gone));
    }
    // The first step whose position is below y = 0: k > sqrt(2·y0/g)/dt.
    for (std::size_t id = 0; id < 4; ++id) {
        const double y0 = 1.0 + static_cast<double>(id);
        const auto expected = static_cast<std::int64_t>(std::floor(std::sqrt(2.0 * y0 / 10.0) / 1e-3)) + 1;
        EXPECT_NEAR(static_cast<double>(left_at[id]), static_cast<double>(expected), 1.0) << "id " << id;
    }
    EXPECT_EQ(left_at[0], 448); // sqrt(0.2) s = 447.2 steps
}

TEST(OpenSides, LeavingThroughAClosedSideIsStillAnError) {
    // Open floor, but this disk flies out to the left: no wall there, and that side is not open.
    TestWorld w = makeWorld(R"([world]
size = [10.0, 10.0]
open = ["bottom"]

[time]
dt = 1e-3

[[particles]]
spawn = "list"
positions = [[0.5, 5.0]]
velocities = [[-10.0, 0.0]]
radius = 0.1
)");
    try {
        w->advance(200);
        FAIL() << "no error";
    } catch (const SimulationError& e) {
        EXPECT_NE(std::string(e.what()).find("no wall on the left side"), std::string::npos) << e.what();
        EXPECT_EQ(e.particleId(), 0);
    }
}

/// A cluster of colliding disks near the middle, and (with `with_leaver`) one more disk, the last
/// id, thrown down through the open floor far from them.
std::string clusterScene(bool with_leaver) {
    std::string positions = "[[4.0, 5.0], [5.05, 5.0], [6.1, 5.0], [4.525, 5.95], [5.575, 5.95]]";
    std::string velocities = "[[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0], [0.0, -0.5], [0.3, -0.5]]";
    if (with_leaver) {
        positions.insert(positions.size() - 1, ", [9.0, 1.0]");
        velocities.insert(velocities.size() - 1, ", [0.0, -4.0]");
    }
    return R"([world]
size = [10.0, 10.0]
open = ["bottom", "left"]

[time]
dt = 1e-4
precision = "float32"

[[particles]]
spawn = "list"
positions = )" + positions + R"(
velocities = )" + velocities + R"(
radius = 0.5

[contacts]
stiffness = 1e4
damping = 1.0

[walls]
sides = ["right", "top"]
)";
}

TEST(OpenSides, TheOthersGoOnBitForBitAsIfItHadNeverBeenThere) {
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(config.backend + " x" + std::to_string(config.threads));
        SimulationOptions options;
        options.reorder_every = 7; // reorders before and after the removal
        TestWorld with = makeWorld(clusterScene(true), config.backend, config.threads, options);
        TestWorld without = makeWorld(clusterScene(false), config.backend, config.threads, options);
        with->advance(4000);
        without->advance(4000);
        ASSERT_EQ(with->observables().outflow, 1);
        ASSERT_EQ(with->particleCount(), 5u);
        Snapshot a, b;
        with->snapshot(a);
        without->snapshot(b);
        ASSERT_EQ(a.present, (std::vector<std::uint8_t>{1, 1, 1, 1, 1, 0}));
        for (std::size_t k = 0; k < b.position.size(); ++k) {
            EXPECT_EQ(a.position[k], b.position[k]) << k;
            EXPECT_EQ(a.velocity[k], b.velocity[k]) << k;
        }
        EXPECT_NE(b.velocity[0], 1.0) << "the cluster should have collided";
        EXPECT_EQ(a.observables.contact_count, b.observables.contact_count);
        EXPECT_EQ(a.observables.kinetic_energy, b.observables.kinetic_energy);
    }
}

TEST(OpenSides, ACheckpointAfterRemovalsContinuesBitForBit) {
    TestWorld a = makeWorld(fallingDisks());
    a->advance(700); // ids 0 and 1 have left (steps 448 and 633)
    Checkpoint c;
    a->checkpoint(c);
    EXPECT_EQ(c.total, 4);
    ASSERT_EQ(c.id.size(), 2u);
    EXPECT_EQ(c.x.size(), 2u);
    a->advance(150); // id 2 leaves at step 775, id 3 is still falling

    // Into a fresh run of the same scene (4 disks), and as a resumed run's start.
    TestWorld b = makeWorld(fallingDisks());
    b->restore(c);
    EXPECT_EQ(b->particleCount(), 2u);
    EXPECT_EQ(b->observables().outflow, 2);
    SimulationOptions resume;
    resume.resume_from = &c;
    TestWorld r = makeWorld(fallingDisks(), "serial", 1, resume);
    r->restore(c);
    b->advance(150);
    r->advance(150);
    Snapshot sa, sb, sr;
    a->snapshot(sa);
    b->snapshot(sb);
    r->snapshot(sr);
    EXPECT_EQ(sa.present, sb.present);
    EXPECT_EQ(sa.present, sr.present);
    EXPECT_EQ(sa.observables.outflow, 3);
    EXPECT_EQ(sa.present, (std::vector<std::uint8_t>{0, 0, 0, 1}));
    for (std::size_t k = 0; k < sa.position.size(); ++k) {
        if (std::isnan(sa.position[k])) {
            EXPECT_TRUE(std::isnan(sb.position[k]) && std::isnan(sr.position[k]));
            continue;
        }
        EXPECT_EQ(sa.position[k], sb.position[k]);
        EXPECT_EQ(sa.position[k], sr.position[k]);
        EXPECT_EQ(sa.velocity[k], sr.velocity[k]);
    }
}

TEST(OpenSides, ACheckpointOfAnotherRunIsRefused) {
    TestWorld a = makeWorld(fallingDisks());
    Checkpoint c;
    a->checkpoint(c);
    c.total = 5; // not this scene's 4 disks
    TestWorld b = makeWorld(fallingDisks());
    EXPECT_THROW(b->restore(c), ConfigError);
    a->checkpoint(c);
    c.id[1] = c.id[0]; // an id twice
    EXPECT_THROW(b->restore(c), ConfigError);
    // A refused checkpoint changes nothing.
    b->advance(10);
    EXPECT_EQ(b->particleCount(), 4u);
}

TEST(OpenSides, ClosedScenesHaveNoPresenceFlags) {
    TestWorld w = makeWorld(R"([world]
size = [10.0, 10.0]

[time]
dt = 1e-3

[[particles]]
spawn = "list"
positions = [[2.0, 1.0]]
radius = 0.1
)");
    Snapshot s;
    w->snapshot(s);
    EXPECT_TRUE(s.present.empty());
    EXPECT_EQ(s.observables.outflow, 0);
}

const std::string kOneDisk = "\n[[particles]]\nspawn = \"list\"\npositions = [[5.0, 5.0]]\nradius = 0.1\n";

std::string parseError(const std::string& toml) {
    try {
        (void)parseScene(toml + kOneDisk, "open.toml");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(OpenSides, SceneKeyIsValidatedAndRoundTrips) {
    const std::string base = "[world]\nsize = [10.0, 10.0]\n";
    EXPECT_EQ(parseError(base + "open = [\"front\"]\n").rfind("open.toml:3: world.open[0]: ", 0), 0u)
        << parseError(base + "open = [\"front\"]\n");
    EXPECT_NE(parseError(base + "open = [\"top\", \"top\"]\n").find("world.open[1]: \"top\" is listed twice"),
              std::string::npos);
    EXPECT_NE(parseError(base + "open = []\n").find("world.open: must name at least one side"), std::string::npos);
    // A side is open or walled, not both: [walls] on every side by default.
    const std::string both = parseError(base + "open = [\"bottom\"]\n\n[walls]\nstiffness = 1e4\n");
    EXPECT_NE(both.find("open.toml:5: walls.sides: the bottom side is open (world.open) and walled"),
              std::string::npos)
        << both;
    const std::string listed = parseError(base + "open = [\"bottom\"]\n\n[walls]\nsides = [\"left\", \"bottom\"]\n");
    EXPECT_NE(listed.find("open.toml:6: walls.sides: the bottom side is open"), std::string::npos) << listed;

    const Scene scene = parseScene(
        base + "open = [\"top\", \"left\"]\n\n[walls]\nsides = [\"right\", \"bottom\"]\n" + kOneDisk, "open.toml");
    EXPECT_EQ(scene.open_sides, (std::array<bool, 4>{true, false, false, true}));
    const std::string text = sceneToToml(scene);
    EXPECT_NE(text.find("open = [\"left\", \"top\"]"), std::string::npos) << text;
    EXPECT_EQ(parseScene(text, "again.toml").open_sides, scene.open_sides);
    EXPECT_EQ(sceneToToml(parseScene(base + kOneDisk, "closed.toml")).find("open ="), std::string::npos);
}

} // namespace
} // namespace particles::test
