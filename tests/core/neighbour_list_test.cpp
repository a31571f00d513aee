// The neighbour list (issue 12, grid/neighbour_list.hpp): results depend on the physics only —
// not on the skin, the reorder cadence, the backend or the thread count — and the list never
// misses a contact, checked against a brute-force search of every pair, every step, in scenes
// where disks move fast.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grid/hash_grid.hpp"
#include "grid/neighbour_list.hpp"
#include "support/scene_text.hpp"
#include "support/state_hash_after.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

/// A [contacts] table's extra keys inserted right after its header.
std::string withContactKeys(std::string toml, const std::string& keys) {
    return withLine(std::move(toml), "[contacts]\n", "[contacts]\n" + keys + "\n");
}

/// The list itself against a brute force over every pair: each row holds exactly the disks within
/// (r_i + r_j) + skin, sorted by id; j lists i exactly when i lists j; both entries of a pair name
/// the same pair, numbered once. Random disks of mixed radii, so some pairs sit near the cut-off.
TEST(NeighbourList, RowsAreTheBruteForceSetsSymmetricWithOnePairEach) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> pos(0.0f, 60.0f), rad(0.3f, 0.7f);
    const std::size_t n = 5000;
    std::vector<float> x(n), y(n), r(n);
    std::vector<std::uint32_t> id(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = pos(rng);
        y[i] = pos(rng);
        r[i] = rad(rng);
        id[i] = static_cast<std::uint32_t>((i * 7919) % n); // ids not in slot order
    }
    const float skin = 0.13f;
    auto executor = makeExecutor("serial", 1);
    detail::HashGrid grid;
    grid.configure(60.0, 60.0, (2.0 * 0.7 + skin) * (1.0 + 1e-6), 4 * n);
    grid.build(x.data(), y.data(), n, *executor);
    detail::NeighbourList list;
    list.build(grid, x.data(), y.data(), r.data(), id.data(), n, skin, *executor);
    const std::uint32_t* off = list.offsets();
    const std::uint32_t* partner = list.partners();
    ASSERT_EQ(list.entries() % 2, 0u);
    EXPECT_EQ(list.pairs(), list.entries() / 2);
    EXPECT_GT(list.entries(), 4 * n);
    auto entryOf = [&](std::uint32_t i, std::uint32_t j) -> std::int64_t {
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k)
            if (partner[k] == j) return k;
        return -1;
    };
    for (std::uint32_t i = 0; i < n; ++i) {
        std::vector<std::uint32_t> brute;
        for (std::uint32_t j = 0; j < n; ++j) {
            if (j == i) continue;
            const float rx = x[j] - x[i], ry = y[j] - y[i];
            const float cut = (r[i] + r[j]) + skin;
            if (rx * rx + ry * ry < cut * cut) brute.push_back(j);
        }
        std::vector<std::uint32_t> row(partner + off[i], partner + off[i + 1]);
        ASSERT_TRUE(std::is_sorted(row.begin(), row.end(), [&](std::uint32_t a, std::uint32_t b) { return id[a] < id[b]; }));
        std::sort(row.begin(), row.end());
        ASSERT_EQ(row, brute) << "slot " << i;
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::int64_t back = entryOf(partner[k], i);
            ASSERT_GE(back, 0);
            EXPECT_EQ(list.pairOf()[k], list.pairOf()[back]);
            EXPECT_LT(list.pairOf()[k], list.pairs());
        }
    }
}

TEST(NeighbourList, ResultsDoNotDependOnSkinReorderCadenceBackendOrThreads) {
    // perf/scenes/determinism.toml: 4,500 disks thrown at each other, walls, gravity, drag, an attractor.
    const std::string scene = readFile(PARTICLES_SOURCE_DIR "/perf/scenes/determinism.toml");
    for (const char* precision : {"float32", "mixed", "float64"}) {
        SCOPED_TRACE(precision);
        const std::string toml =
            withLine(scene, "precision = \"float32\"", std::string("precision = \"") + precision + "\"");
        std::int64_t rebuilds_auto = 0, rebuilds_zero = 0;
        const std::uint64_t reference = stateHashAfter(toml, {"serial", 1}, 300, 16, &rebuilds_auto);
        for (const char* skin : {"0.0", "0.02", "0.6"}) {
            for (const int reorder : {1, 7, 0}) {
                SCOPED_TRACE(std::string("skin ") + skin + ", reorder every " + std::to_string(reorder));
                std::int64_t rebuilds = 0;
                EXPECT_EQ(stateHashAfter(withContactKeys(toml, std::string("skin = ") + skin), {"serial", 1}, 300, reorder, &rebuilds),
                          reference);
                if (std::string(skin) == "0.0") rebuilds_zero = rebuilds;
            }
        }
        // Skin 0 rebuilds every step (and once at the start); the automatic skin far less often.
        EXPECT_EQ(rebuilds_zero, 301);
        EXPECT_LT(rebuilds_auto, 150);
        for (const auto& config : allBackendConfigs()) {
            SCOPED_TRACE(config.backend + " x " + std::to_string(config.threads));
            EXPECT_EQ(stateHashAfter(toml, config, 300, 16), reference);
        }
    }
}

/// Touching pairs of the state, by brute force over every pair, in the engine's arithmetic: the
/// difference of positions (Pos) rounded to Real, then d² < (r_i + r_j)² in Real.
template <class Real>
std::int64_t bruteForceContacts(const Snapshot& s, const ParticleConstants& c) {
    const std::size_t n = c.radius.size();
    std::int64_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const Real rx = static_cast<Real>(s.position[2 * j] - s.position[2 * i]);
            const Real ry = static_cast<Real>(s.position[2 * j + 1] - s.position[2 * i + 1]);
            const Real S = static_cast<Real>(c.radius[i]) + static_cast<Real>(c.radius[j]);
            count += rx * rx + ry * ry < S * S ? 1 : 0;
        }
    }
    return count;
}

/// Runs the scene until its disks touch (at most 200,000 steps), then steps it one step at a
/// time and compares the engine's contact count with the brute force every step; returns the
/// largest count seen.
std::int64_t expectNoMissedContact(const std::string& toml, std::int64_t steps, bool mixed) {
    TestWorld w = makeWorld(toml, "serial", 1);
    const ParticleConstants constants = w->constants();
    while (w->observables().contact_count == 0 && w->step() < 200000) w->advance(100);
    std::int64_t most = 0;
    for (std::int64_t k = 0; k < steps; ++k) {
        w->advance(1);
        Snapshot s;
        w->snapshot(s);
        const std::int64_t brute = mixed ? bruteForceContacts<float>(s, constants) : bruteForceContacts<double>(s, constants);
        EXPECT_EQ(s.observables.contact_count, brute) << "step " << w->step();
        if (s.observables.contact_count != brute) break;
        most = std::max(most, brute);
    }
    EXPECT_GT(w->gridInfo().rebuilds, 1);
    return most;
}

TEST(NeighbourList, NeverMissesAContactInAFastGas) {
    for (const char* precision : {"float64", "mixed"}) {
        SCOPED_TRACE(precision);
        EXPECT_GT(expectNoMissedContact(gasScene(precision), 400, std::string(precision) == "mixed"), 20);
    }
}

TEST(NeighbourList, NeverMissesAContactInTheCollapseOrTheDefaultScene) {
    const std::string dam = readFile(PARTICLES_SOURCE_DIR "/perf/scenes/dam_break_250.toml");
    EXPECT_GT(expectNoMissedContact(dam, 4000, /*mixed=*/true), 50);
    // The default scene, a quarter of it (1,000 disks falling into a pile), in float64.
    std::string falling = readFile(PARTICLES_SOURCE_DIR "/apps/scenes/default.toml");
    falling = withLine(falling, "count = 4000", "count = 1000");
    falling = withLine(falling, "precision = \"float32\"", "precision = \"float64\"");
    EXPECT_GT(expectNoMissedContact(falling, 1500, false), 10);
}

/// One disk shot along x through a row of cells at another at rest, with a skin of most of a
/// diameter: the rebuild must fire before the gap closes, and the run must equal skin 0's (a
/// rebuild every step) bit for bit.
TEST(NeighbourList, RebuildFiresBeforeAFastDiskReachesAnother) {
    const std::string scene = R"([world]
size = [40.0, 20.0]
[time]
dt = 1e-3
steps = 1
precision = "mixed"
[[particles]]
spawn = "list"
count = 2
radius = 0.5
positions = [[5.0, 10.0], [25.0, 10.0]]
velocities = [[40.0, 0.0], [0.0, 0.0]]
[contacts]
stiffness = 1e5
)";
    const std::string big_skin = withContactKeys(scene, "skin = 0.3");
    const std::string no_skin = withContactKeys(scene, "skin = 0.0");
    std::int64_t rebuilds_big = 0, rebuilds_none = 0;
    // 0.04 m per step, 35 cells of 1.3 m: the gap of 19 m closes at step 475; 700 steps see the
    // rebound too.
    EXPECT_EQ(stateHashAfter(big_skin, {"serial", 1}, 700, 16, &rebuilds_big), stateHashAfter(no_skin, {"serial", 1}, 700, 16, &rebuilds_none));
    EXPECT_EQ(rebuilds_none, 701);
    // About every fourth step (0.04 m per step against skin/2 = 0.15 m).
    EXPECT_LT(rebuilds_big, 250);
    EXPECT_GT(rebuilds_big, 150);
    TestWorld w = makeWorld(big_skin);
    w->advance(700);
    Snapshot s;
    w->snapshot(s);
    // The collision passed the momentum on (the pair's forces are equal and opposite):
    // the first disk nearly stopped, the second moves (restitution near 1 at 6 steps per contact).
    EXPECT_NEAR(s.velocity[0] + s.velocity[2], 40.0, 1e-5); // float32 velocities
    EXPECT_NEAR(s.velocity[0], 0.0, 1.0);
}

TEST(NeighbourList, AtRestTheListIsBuiltOnce) {
    const std::string lattice = R"([world]
size = [50.0, 50.0]
[time]
dt = 1e-4
steps = 1
[[particles]]
spawn = "hex"
count = 400
radius = 0.5
spacing = 1.0
region = [5.0, 5.0, 45.0, 45.0]
[contacts]
stiffness = 1e5
)";
    TestWorld w = makeWorld(lattice);
    w->advance(500);
    const auto grid = w->gridInfo();
    EXPECT_TRUE(grid.neighbour_list);
    EXPECT_EQ(grid.rebuilds, 1);
    EXPECT_NEAR(grid.skin, 0.15, 1e-12); // auto: 0.15 of the largest diameter
    // A hex lattice of touching disks: six neighbours inside, fewer at the rim.
    EXPECT_GT(grid.list_entries, 5u * 400u);
    EXPECT_LE(grid.list_entries, 6u * 400u);
}

TEST(NeighbourList, TheGridPathStaysOneOptionAway) {
    const std::string toml = withContactKeys(gasScene("mixed"), "neighbour_list = false");
    TestWorld w = makeWorld(toml);
    w->advance(50);
    EXPECT_FALSE(w->gridInfo().neighbour_list);
    EXPECT_EQ(w->gridInfo().rebuilds, 0);
    bool striped = false;
    for (const auto& line : w->pipeline()) striped |= line.find("two colours") != std::string::npos;
    EXPECT_TRUE(striped);
}

TEST(NeighbourList, SceneKeysAreCheckedAndRoundTrip) {
    const std::string base = gasScene("mixed");
    auto error = [&](const std::string& keys) {
        try {
            parseScene(withContactKeys(base, keys), "test.toml");
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(error("skin = -0.1"), "test.toml:16: contacts.skin: must be >= 0, got -0.1");
    EXPECT_EQ(error("skin = \"wide\""), "test.toml:16: contacts.skin: expected a length >= 0 in m or \"auto\", got a string");
    EXPECT_EQ(error("neighbour_list = 1"), "test.toml:16: contacts.neighbour_list: expected true or false, got an integer");
    const Scene s = parseScene(withContactKeys(base, "skin = 0.25\nneighbour_list = false"), "test.toml");
    EXPECT_FALSE(s.contacts.skin_auto);
    EXPECT_EQ(s.contacts.skin, 0.25);
    const Scene again = parseScene(sceneToToml(s), "again.toml");
    EXPECT_FALSE(again.contacts.skin_auto);
    EXPECT_EQ(again.contacts.skin, 0.25);
    EXPECT_FALSE(again.contacts.neighbour_list);
    EXPECT_TRUE(parseScene(base, "test.toml").contacts.skin_auto);
}

} // namespace
} // namespace particles::test
