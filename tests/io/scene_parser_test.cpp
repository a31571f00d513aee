// Scene parser (libparticles/src/io/scene_parser.cpp): the accepted format, its defaults, the
// round trip through sceneToToml, every class of error message users see, and --set overrides.
#include "io/scene_parser.hpp"

#include "particles/errors.hpp"
#include "particles/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace particles {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

constexpr const char* kMinimal = R"([world]
size = [100.0, 50.0]

[[particles]]
count = 10
)";

/// The message of the ConfigError that parsing `text` throws ("" and a test failure if none).
std::string configError(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
        (void)parseScene(text, "bad.toml", overrides, "/scenes");
    } catch (const ConfigError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected ConfigError, got another exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected ConfigError for:\n" << text;
    return {};
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

#define EXPECT_SAME_DOUBLE(a, b) EXPECT_EQ(bits(a), bits(b)) << #a << " = " << (a) << ", " << #b << " = " << (b)

/// Every value of two scenes, doubles bit for bit; source, base_dir and locations are not compared.
void expectSameScene(const Scene& a, const Scene& b) {
    EXPECT_SAME_DOUBLE(a.world_size[0], b.world_size[0]);
    EXPECT_SAME_DOUBLE(a.world_size[1], b.world_size[1]);

    EXPECT_EQ(a.time.dt_auto, b.time.dt_auto);
    EXPECT_SAME_DOUBLE(a.time.dt, b.time.dt);
    EXPECT_EQ(a.time.steps, b.time.steps);
    EXPECT_EQ(a.time.precision, b.time.precision);

    ASSERT_EQ(a.groups.size(), b.groups.size());
    for (std::size_t i = 0; i < a.groups.size(); ++i) {
        SCOPED_TRACE("group " + std::to_string(i));
        const ParticleGroup& g = a.groups[i];
        const ParticleGroup& h = b.groups[i];
        EXPECT_EQ(g.spawn, h.spawn);
        EXPECT_EQ(g.count, h.count);
        EXPECT_SAME_DOUBLE(g.radius_min, h.radius_min);
        EXPECT_SAME_DOUBLE(g.radius_max, h.radius_max);
        EXPECT_SAME_DOUBLE(g.density, h.density);
        for (std::size_t k = 0; k < 4; ++k) EXPECT_SAME_DOUBLE(g.region[k], h.region[k]);
        for (std::size_t k = 0; k < 2; ++k) EXPECT_SAME_DOUBLE(g.velocity[k], h.velocity[k]);
        EXPECT_SAME_DOUBLE(g.spacing, h.spacing);
        EXPECT_EQ(g.seed, h.seed);
        ASSERT_EQ(g.positions.size(), h.positions.size());
        for (std::size_t k = 0; k < g.positions.size(); ++k) {
            EXPECT_SAME_DOUBLE(g.positions[k][0], h.positions[k][0]);
            EXPECT_SAME_DOUBLE(g.positions[k][1], h.positions[k][1]);
        }
        ASSERT_EQ(g.velocities.size(), h.velocities.size());
        for (std::size_t k = 0; k < g.velocities.size(); ++k) {
            EXPECT_SAME_DOUBLE(g.velocities[k][0], h.velocities[k][0]);
            EXPECT_SAME_DOUBLE(g.velocities[k][1], h.velocities[k][1]);
        }
        ASSERT_EQ(g.radii.size(), h.radii.size());
        for (std::size_t k = 0; k < g.radii.size(); ++k) EXPECT_SAME_DOUBLE(g.radii[k], h.radii[k]);
        EXPECT_EQ(g.file, h.file);
    }

    EXPECT_EQ(a.gravity.enabled, b.gravity.enabled);
    EXPECT_SAME_DOUBLE(a.gravity.acceleration[0], b.gravity.acceleration[0]);
    EXPECT_SAME_DOUBLE(a.gravity.acceleration[1], b.gravity.acceleration[1]);

    EXPECT_EQ(a.contacts.enabled, b.contacts.enabled);
    EXPECT_SAME_DOUBLE(a.contacts.stiffness, b.contacts.stiffness);
    EXPECT_SAME_DOUBLE(a.contacts.damping, b.contacts.damping);
    EXPECT_EQ(a.contacts.clamp, b.contacts.clamp);

    EXPECT_EQ(a.walls.enabled, b.walls.enabled);
    EXPECT_SAME_DOUBLE(a.walls.stiffness, b.walls.stiffness);
    EXPECT_SAME_DOUBLE(a.walls.damping, b.walls.damping);
    EXPECT_EQ(a.walls.clamp, b.walls.clamp);
    EXPECT_EQ(a.walls.sides, b.walls.sides);

    EXPECT_EQ(a.drag.enabled, b.drag.enabled);
    EXPECT_SAME_DOUBLE(a.drag.coefficient, b.drag.coefficient);

    EXPECT_EQ(a.attractor.enabled, b.attractor.enabled);
    ASSERT_EQ(a.attractor.path.size(), b.attractor.path.size());
    for (std::size_t k = 0; k < a.attractor.path.size(); ++k)
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_SAME_DOUBLE(a.attractor.path[k][c], b.attractor.path[k][c]);
    EXPECT_SAME_DOUBLE(a.attractor.radius, b.attractor.radius);
    EXPECT_SAME_DOUBLE(a.attractor.strength, b.attractor.strength);

    EXPECT_EQ(a.velocity_threshold.enabled, b.velocity_threshold.enabled);
    EXPECT_SAME_DOUBLE(a.velocity_threshold.min_speed, b.velocity_threshold.min_speed);

    EXPECT_EQ(a.output.trajectory, b.output.trajectory);
    EXPECT_EQ(a.output.every, b.output.every);

    EXPECT_EQ(a.render.width, b.render.width);
    EXPECT_EQ(a.render.height, b.render.height);
    EXPECT_EQ(a.render.every, b.render.every);
    EXPECT_EQ(a.render.colormap, b.render.colormap);
    EXPECT_EQ(a.render.max_speed_auto, b.render.max_speed_auto);
    EXPECT_SAME_DOUBLE(a.render.max_speed, b.render.max_speed);
    EXPECT_EQ(a.render.overlays, b.render.overlays);
}

// Every table and nearly every key; line numbers matter to the tests below.
constexpr const char* kFull = R"([world]
size = [1000.0, 800.0]

[time]
dt = 1e-4
steps = 20000
precision = "float64"

[[particles]]
count = 200
radius = [1.5, 2.5]
density = 2.0
spawn = "hex"
region = [0.0, 0.0, 1000.0, 500.0]
velocity = [1.0, -2.0]
spacing = 6.0
seed = 7

[[particles]]
spawn = "list"
positions = [[10.0, 500.0], [12.5, 500.0]]
velocities = [[1.0, 0.0], [-1.0, 0.0]]
radii = [1.0, 2]
density = 1.0

[[particles]]
spawn = "file"
file = "init/state.h5"
count = 10

[[particles]]
spawn = "random"
count = 1e3
radius = 0.5

[gravity]
acceleration = [0.0, -981]

[contacts]
stiffness = 1e6
damping = 20.0
clamp = true

[walls]
stiffness = 2e6
damping = 10
sides = ["left", "bottom", "right"]

[drag]
coefficient = 0.1

[attractor]
path = [[0.0, 500.0, 500.0], [2.0, 300.0, 700.0]]
radius = 55.0
strength = -0.005

[velocity_threshold]
min_speed = 0.01

[output]
trajectory = "out.h5"
every = 10

[render]
width = 640
height = 480
every = 5
colormap = "viridis"
max_speed = 3.5
overlays = ["grid", "contacts"]
)";

// ------------------------------------------------------------------------------------------------
// Accepted scenes
// ------------------------------------------------------------------------------------------------

TEST(SceneParser, FullSceneParsesToTheWrittenValues) {
    const Scene s = parseScene(kFull, "full.toml", {}, "/data/scenes");
    EXPECT_EQ(s.source, "full.toml");
    EXPECT_EQ(s.base_dir, "/data/scenes");
    EXPECT_EQ(s.world_size, (std::array<double, 2>{1000.0, 800.0}));

    EXPECT_FALSE(s.time.dt_auto);
    EXPECT_EQ(s.time.dt, 1e-4);
    EXPECT_EQ(s.time.steps, 20000);
    EXPECT_EQ(s.time.precision, Precision::Float64);
    EXPECT_EQ(s.time.dt_where.str(), "full.toml:5: time.dt");

    ASSERT_EQ(s.groups.size(), 4u);
    const ParticleGroup& hex = s.groups[0];
    EXPECT_EQ(hex.spawn, SpawnKind::Hex);
    EXPECT_EQ(hex.count, 200);
    EXPECT_EQ(hex.radius_min, 1.5);
    EXPECT_EQ(hex.radius_max, 2.5);
    EXPECT_EQ(hex.density, 2.0);
    EXPECT_EQ(hex.region, (std::array<double, 4>{0.0, 0.0, 1000.0, 500.0}));
    EXPECT_EQ(hex.velocity, (std::array<double, 2>{1.0, -2.0}));
    EXPECT_EQ(hex.spacing, 6.0);
    EXPECT_EQ(hex.seed, 7u);
    EXPECT_EQ(hex.where.file, "full.toml");
    EXPECT_EQ(hex.where.line, 9);
    EXPECT_EQ(hex.where.key, "particles[0]");

    const ParticleGroup& list = s.groups[1];
    EXPECT_EQ(list.spawn, SpawnKind::List);
    EXPECT_EQ(list.count, 2);
    ASSERT_EQ(list.positions.size(), 2u);
    EXPECT_EQ(list.positions[1], (std::array<double, 2>{12.5, 500.0}));
    ASSERT_EQ(list.velocities.size(), 2u);
    EXPECT_EQ(list.velocities[1], (std::array<double, 2>{-1.0, 0.0}));
    EXPECT_EQ(list.radii, (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(list.region, (std::array<double, 4>{0.0, 0.0, 1000.0, 800.0})); // the whole world
    EXPECT_EQ(list.where.str(), "full.toml:19: particles[1]");

    const ParticleGroup& file = s.groups[2];
    EXPECT_EQ(file.spawn, SpawnKind::File);
    EXPECT_EQ(file.file, "/data/scenes/init/state.h5");
    EXPECT_EQ(file.count, 10);
    EXPECT_EQ(file.where.line, 26);

    const ParticleGroup& random = s.groups[3];
    EXPECT_EQ(random.spawn, SpawnKind::Random);
    EXPECT_EQ(random.count, 1000); // count = 1e3
    EXPECT_EQ(random.radius_min, 0.5);
    EXPECT_EQ(random.radius_max, 0.5);

    EXPECT_TRUE(s.gravity.enabled);
    EXPECT_EQ(s.gravity.acceleration, (std::array<double, 2>{0.0, -981.0}));
    EXPECT_TRUE(s.contacts.enabled);
    EXPECT_EQ(s.contacts.stiffness, 1e6);
    EXPECT_EQ(s.contacts.damping, 20.0);
    EXPECT_TRUE(s.contacts.clamp);
    EXPECT_TRUE(s.walls.enabled);
    EXPECT_EQ(s.walls.stiffness, 2e6);
    EXPECT_EQ(s.walls.damping, 10.0);
    EXPECT_FALSE(s.walls.clamp);
    EXPECT_EQ(s.walls.sides, (std::array<bool, 4>{true, true, true, false}));
    EXPECT_TRUE(s.drag.enabled);
    EXPECT_EQ(s.drag.coefficient, 0.1);
    EXPECT_TRUE(s.attractor.enabled);
    ASSERT_EQ(s.attractor.path.size(), 2u);
    EXPECT_EQ(s.attractor.path[1], (std::array<double, 3>{2.0, 300.0, 700.0}));
    EXPECT_EQ(s.attractor.radius, 55.0);
    EXPECT_EQ(s.attractor.strength, -0.005);
    EXPECT_TRUE(s.velocity_threshold.enabled);
    EXPECT_EQ(s.velocity_threshold.min_speed, 0.01);
    EXPECT_EQ(s.output.trajectory, "out.h5");
    EXPECT_EQ(s.output.every, 10);
    EXPECT_EQ(s.render.width, 640);
    EXPECT_EQ(s.render.height, 480);
    EXPECT_EQ(s.render.every, 5);
    EXPECT_EQ(s.render.colormap, "viridis");
    EXPECT_FALSE(s.render.max_speed_auto);
    EXPECT_EQ(s.render.max_speed, 3.5);
    EXPECT_EQ(s.render.overlays, (std::vector<std::string>{"grid", "contacts"}));
}

TEST(SceneParser, ValidateSceneGivesASceneBuiltInCodeTheParsersMessages) {
    Scene scene;
    scene.source = "embed";
    scene.world_size = {100.0, 50.0};
    ParticleGroup group;
    group.count = 10;
    group.region = {0.0, 0.0, 100.0, 50.0};
    scene.groups.push_back(group);
    EXPECT_NO_THROW(validateScene(scene));
    scene.groups[0].radius_min = scene.groups[0].radius_max = -1.0;
    try {
        validateScene(scene);
        FAIL() << "expected ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_THAT(std::string(e.what()), StartsWith("embed:"));
        EXPECT_THAT(std::string(e.what()), HasSubstr(": particles[0].radius: must be > 0, got -1"));
    }
    scene.groups[0].radius_min = scene.groups[0].radius_max = 1.0;
    scene.contacts.enabled = true;
    scene.contacts.stiffness = 0.0;
    EXPECT_THROW(validateScene(scene), ConfigError);
}

TEST(SceneParser, MinimalSceneGetsEveryDefault) {
    const Scene s = parseScene(kMinimal, "min.toml");
    EXPECT_EQ(s.world_size, (std::array<double, 2>{100.0, 50.0}));
    EXPECT_TRUE(s.time.dt_auto);
    EXPECT_EQ(s.time.steps, 1000);
    EXPECT_EQ(s.time.precision, Precision::Mixed);
    EXPECT_EQ(s.time.dt_where.str(), "min.toml: time.dt");

    ASSERT_EQ(s.groups.size(), 1u);
    const ParticleGroup& g = s.groups[0];
    EXPECT_EQ(g.spawn, SpawnKind::Lattice);
    EXPECT_EQ(g.count, 10);
    EXPECT_EQ(g.radius_min, 1.0);
    EXPECT_EQ(g.radius_max, 1.0);
    EXPECT_EQ(g.density, 1.0);
    EXPECT_EQ(g.region, (std::array<double, 4>{0.0, 0.0, 100.0, 50.0}));
    EXPECT_EQ(g.velocity, (std::array<double, 2>{0.0, 0.0}));
    EXPECT_EQ(g.spacing, 0.0);
    EXPECT_EQ(g.seed, 1u);
    EXPECT_TRUE(g.positions.empty());
    EXPECT_EQ(g.where.str(), "min.toml:4: particles[0]");

    EXPECT_FALSE(s.gravity.enabled);
    EXPECT_FALSE(s.contacts.enabled);
    EXPECT_FALSE(s.walls.enabled);
    EXPECT_FALSE(s.drag.enabled);
    EXPECT_FALSE(s.attractor.enabled);
    EXPECT_FALSE(s.velocity_threshold.enabled);
    EXPECT_EQ(s.output.trajectory, "");
    EXPECT_EQ(s.output.every, 100);
    EXPECT_EQ(s.render.width, 1280);
    EXPECT_EQ(s.render.height, 720);
    EXPECT_EQ(s.render.every, 50);
    EXPECT_EQ(s.render.colormap, "heat");
    EXPECT_TRUE(s.render.max_speed_auto);
    EXPECT_TRUE(s.render.overlays.empty());
}

TEST(SceneParser, EmptyEffectTablesEnableTheirEffectWithDefaults) {
    const Scene s = parseScene(std::string(kMinimal) + "[gravity]\n[contacts]\n[walls]\n", "s.toml");
    EXPECT_TRUE(s.gravity.enabled);
    EXPECT_EQ(s.gravity.acceleration, (std::array<double, 2>{0.0, -9.81}));
    EXPECT_TRUE(s.contacts.enabled);
    EXPECT_EQ(s.contacts.stiffness, 1e5);
    EXPECT_EQ(s.contacts.damping, 0.0);
    EXPECT_FALSE(s.contacts.clamp);
    EXPECT_TRUE(s.walls.enabled);
    EXPECT_EQ(s.walls.sides, (std::array<bool, 4>{true, true, true, true}));
}

TEST(SceneParser, AcceptsTheOtherSpellingsOfValues) {
    const Scene s = parseScene(R"([world]
size = [10, 20]          # integers where floats are expected
[time]
dt = "auto"
steps = 0
[[particles]]
spawn = "list"
positions = [[1, 2]]
count = 1.0              # an integral float is an integer
[render]
max_speed = "auto"
)",
                               "s.toml");
    EXPECT_EQ(s.world_size, (std::array<double, 2>{10.0, 20.0}));
    EXPECT_TRUE(s.time.dt_auto);
    EXPECT_EQ(s.time.steps, 0);
    EXPECT_EQ(s.groups[0].count, 1);
    EXPECT_TRUE(s.render.max_speed_auto);
}

TEST(SceneParser, FilePathsResolveAgainstTheBaseDir) {
    const std::string text = std::string(R"([world]
size = [1, 1]
[[particles]]
spawn = "file"
file = "a.h5"
[[particles]]
spawn = "file"
file = "../other/./b.h5"
[[particles]]
spawn = "file"
file = "/abs/c.h5"
)");
    const Scene s = parseScene(text, "s.toml", {}, "/data/scenes");
    EXPECT_EQ(s.groups[0].file, "/data/scenes/a.h5");
    EXPECT_EQ(s.groups[0].count, 0); // 0 = every particle of the file
    EXPECT_EQ(s.groups[1].file, "/data/other/b.h5");
    EXPECT_EQ(s.groups[2].file, "/abs/c.h5");

    // Relative base_dir (the default "."): made absolute against the working directory.
    const Scene t = parseScene(text, "s.toml");
    EXPECT_EQ(t.groups[0].file, (std::filesystem::current_path() / "a.h5").string());
}

// ------------------------------------------------------------------------------------------------
// sceneToToml round trip
// ------------------------------------------------------------------------------------------------

TEST(SceneToToml, RoundTripOfTheFullSceneIsExact) {
    const Scene s = parseScene(kFull, "full.toml", {}, "/data/scenes");
    const std::string text = sceneToToml(s);
    const Scene back = parseScene(text, "resolved.toml", {}, "/somewhere/else");
    expectSameScene(s, back);
    // The file path is absolute, so the text is usable from any folder.
    EXPECT_THAT(text, HasSubstr("\"/data/scenes/init/state.h5\""));
    // A fixed point: writing the reparsed scene gives the same text (up to the comment line).
    const std::string again = sceneToToml(back);
    EXPECT_EQ(text.substr(text.find('\n')), again.substr(again.find('\n')));
}

TEST(SceneToToml, RoundTripOfDefaultsIsExactAndOmitsDisabledEffects) {
    const Scene s = parseScene(kMinimal, "min.toml");
    const std::string text = sceneToToml(s);
    expectSameScene(s, parseScene(text, "resolved.toml"));
    for (const char* header : {"[world]", "[time]", "[[particles]]", "[output]", "[render]"})
        EXPECT_THAT(text, HasSubstr(header));
    for (const char* header : {"[gravity]", "[contacts]", "[walls]", "[drag]", "[attractor]",
                               "[velocity_threshold]"})
        EXPECT_THAT(text, Not(HasSubstr(header)));
    EXPECT_THAT(text, HasSubstr("dt = \"auto\""));
    EXPECT_THAT(text, HasSubstr("region = [0.0, 0.0, 100.0, 50.0]")); // the region is explicit
    EXPECT_THAT(text, HasSubstr("max_speed = \"auto\""));
}

TEST(SceneToToml, RoundTripKeepsAwkwardDoublesBitForBit) {
    Scene s = parseScene(kFull, "full.toml", {}, "/data/scenes");
    s.time.dt = 0.1 + 0.2; // 0.30000000000000004
    s.contacts.stiffness = 1e300;
    s.contacts.damping = 1e-300;
    s.walls.damping = 5e-324; // the smallest subnormal
    s.drag.coefficient = 1.0 / 3.0;
    s.gravity.acceleration = {-0.0, -9.80665};
    s.groups[0].velocity = {-0.0, 123456789.123456789};
    s.groups[0].radius_min = 0.1 + 0.2;
    s.groups[0].radius_max = 0.7;
    s.groups[0].seed = 9223372036854775807u;
    s.groups[0].region = {0.1, 0.2, 999.9, 499.9};
    s.attractor.path = {{0.1, 1e-7, 2.5e-8}, {0.30000000000000004, 999.0, 1.0}};
    s.attractor.strength = -1e-12;
    s.velocity_threshold.min_speed = 0.0;
    s.render.max_speed_auto = false;
    s.render.max_speed = 2.0 / 3.0;
    // A long list is written one entry a line.
    s.groups[1].positions.clear();
    s.groups[1].velocities.clear();
    s.groups[1].radii.clear();
    for (int i = 0; i < 50; ++i) {
        s.groups[1].positions.push_back({0.1 * i + 1e-9, 7.0 / (i + 1)});
        s.groups[1].velocities.push_back({-0.1 * i, 1.0 / 7.0});
        s.groups[1].radii.push_back(0.01 + 0.001 * i);
    }
    s.groups[1].count = 50;

    const std::string text = sceneToToml(s);
    const Scene back = parseScene(text, "resolved.toml");
    expectSameScene(s, back);
    EXPECT_THAT(text, HasSubstr("dt = 0.30000000000000004\n"));
    EXPECT_THAT(text, HasSubstr("damping = 1e-300\n"));
    EXPECT_THAT(text, HasSubstr("coefficient = 0.3333333333333333\n")); // shortest, not 17 digits
    EXPECT_THAT(text, HasSubstr("acceleration = [-0.0, -9.80665]\n"));
}

/// The repository's root (tests/data is PARTICLES_TEST_DATA_DIR).
std::filesystem::path sourceRoot() {
    return std::filesystem::path(PARTICLES_TEST_DATA_DIR).parent_path().parent_path();
}

// The whole text, byte for byte: every table's writer, in the registry's order (scene/
// scene_tables.cpp), with the spellings of numbers, strings and lists. [relax] comes from --set.
TEST(SceneToToml, FullSceneTextIsExact) {
    const Scene s = parseScene(kFull, "full.toml", {"relax.max_speed=2"}, "/data/scenes");
    std::ifstream golden(sourceRoot() / "tests/io/golden/full_scene_resolved.toml", std::ios::binary);
    ASSERT_TRUE(golden) << "tests/io/golden/full_scene_resolved.toml";
    const std::string expected((std::istreambuf_iterator<char>(golden)), std::istreambuf_iterator<char>());
    EXPECT_EQ(sceneToToml(s), expected);
}

/// Every scene file the project ships (apps/, perf/, tests/…/scenes/).
std::vector<std::filesystem::path> committedScenes() {
    const std::filesystem::path root = sourceRoot();
    std::vector<std::filesystem::path> scenes;
    for (const char* dir : {"apps/scenes", "perf/scenes", "tests/hard_cases/scenes"})
        for (const auto& entry : std::filesystem::directory_iterator(root / dir))
            if (entry.path().extension() == ".toml") scenes.push_back(entry.path());
    std::sort(scenes.begin(), scenes.end());
    return scenes;
}

TEST(SceneToToml, EveryCommittedSceneIsAFixedPoint) {
    const auto scenes = committedScenes();
    EXPECT_GE(scenes.size(), 20u);
    for (const auto& path : scenes) {
        SCOPED_TRACE(path.string());
        if (path.filename() == "h04_outside.toml") { // H4: a disk outside the world, refused
            EXPECT_THROW((void)loadScene(path.string()), ConfigError);
            continue;
        }
        Scene s;
        try {
            s = loadScene(path.string());
        } catch (const ConfigError& e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        const std::string text = sceneToToml(s);
        const Scene back = parseScene(text, "resolved.toml");
        expectSameScene(s, back);
        const std::string again = sceneToToml(back);
        EXPECT_EQ(text.substr(text.find('\n')), again.substr(again.find('\n')));
    }
}

TEST(SceneToToml, RoundTripOfStringsWithAwkwardCharacters) {
    Scene s = parseScene(kMinimal, "min.toml");
    s.output.trajectory = "dir with spaces/\"quoted\" \\ tab\there\nnewline 'single' ünïcödé.h5";
    expectSameScene(s, parseScene(sceneToToml(s), "resolved.toml"));
}

TEST(SceneToToml, FileGroupWithoutCountAndRelativePathOfAHandBuiltScene) {
    Scene s = parseScene(kMinimal, "min.toml");
    s.base_dir = "/data/scenes";
    s.groups[0] = ParticleGroup{};
    s.groups[0].spawn = SpawnKind::File;
    s.groups[0].file = "init.h5"; // relative: resolved against base_dir when written
    const std::string text = sceneToToml(s);
    EXPECT_THAT(text, HasSubstr("file = \"/data/scenes/init.h5\""));
    const Scene back = parseScene(text, "resolved.toml");
    EXPECT_EQ(back.groups[0].file, "/data/scenes/init.h5");
    EXPECT_EQ(back.groups[0].count, 0);
}

// ------------------------------------------------------------------------------------------------
// Errors: each names file, line and key
// ------------------------------------------------------------------------------------------------

struct BadScene {
    const char* name;
    std::string text;
    std::vector<std::string> expected; ///< substrings of the message, in any order
};

std::string withWorld(const std::string& rest) { return "[world]\nsize = [100.0, 50.0]\n" + rest; }
std::string withGroup(const std::string& rest) {
    return withWorld("[[particles]]\ncount = 10\n" + rest); // particles[0] header on line 3
}

class SceneParserErrors : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneParserErrors, MessageNamesFileLineAndKey) {
    const BadScene& bad = GetParam();
    const std::string message = configError(bad.text);
    for (const std::string& part : bad.expected) EXPECT_THAT(message, HasSubstr(part)) << bad.text;
}

// clang-format off
const BadScene kBadScenes[] = {
    {"SyntaxError", "[world]\nsize = [1.0, 2.0]\nx = = 3\n",
     {"bad.toml:3:5: TOML syntax error: "}},
    {"SyntaxErrorUnterminatedArray", "[world]\nsize = [1.0,\n",
     {"bad.toml:", "TOML syntax error"}},
    {"DuplicateKey", "[world]\nsize = [1, 1]\nsize = [2, 2]\n",
     {"bad.toml:3:", "TOML syntax error", "size"}},
    {"UnknownKeyDidYouMean", withGroup("[contacts]\nstiffnes = 1e5\n"),
     {"bad.toml:6: contacts.stiffnes: unknown key; did you mean 'stiffness'?"}},
    {"UnknownKeyListsTheValidOnes", withGroup("[drag]\nfoo = 1\n"),
     {"bad.toml:6: drag.foo: unknown key (expected one of: coefficient)"}},
    {"UnknownKeyOfAnotherTable", withGroup("[drag]\ncoefficient = 0.1\ndamping = 2.0\n"),
     {"bad.toml:7: drag.damping: unknown key; it belongs in [contacts] or [walls]"}},
    {"TableKeyInsideAGroup", withGroup("gravity.acceleration = [0.0, -1.0]\n"),
     {"bad.toml:5: particles[0].gravity: unknown key; [gravity] is a table of its own"}},
    {"FirstBadKeyInFileOrder", withGroup("[contacts]\nzeta = 1\nalpha = 2\n"),
     {"bad.toml:6: contacts.zeta: unknown key"}},
    {"UnknownTableDidYouMean", withGroup("[contact]\nstiffness = 1e5\n"),
     {"bad.toml:5: contact: unknown table; did you mean 'contacts'?"}},
    {"UnknownTableListsTheValidOnes", withGroup("[magnetism]\n"),
     {"bad.toml:5: magnetism: unknown table (expected one of: world, time, particles"}},
    {"TopLevelKeyOfAnotherTable", "size = [1, 1]\n" + withGroup(""),
     {"bad.toml:1: size: unknown top-level key; did you mean 'world.size'?"}},
    {"WorldSizeWrongType", "[world]\nsize = \"big\"\n[[particles]]\ncount = 1\n",
     {"bad.toml:2: world.size: expected an array of 2 numbers, got a string"}},
    {"WorldSizeWrongLength", "[world]\nsize = [1, 2, 3]\n[[particles]]\ncount = 1\n",
     {"bad.toml:2: world.size: expected an array of 2 numbers, got an array of 3 elements"}},
    {"WorldSizeElementWrongType", "[world]\nsize = [1, \"2\"]\n[[particles]]\ncount = 1\n",
     {"bad.toml:2: world.size[1]: expected a number, got a string"}},
    {"ZeroSizeWorld", "[world]\nsize = [100, 0]\n[[particles]]\ncount = 1\n",
     {"bad.toml:2: world.size: height must be > 0, got 0"}},
    {"MissingWorld", "[[particles]]\ncount = 1\n",
     {"bad.toml: world: missing required table [world]"}},
    {"MissingWorldSize", "[time]\n[world]\n[[particles]]\ncount = 1\n",
     {"bad.toml:2: world.size: missing required key"}},
    {"WorldNotATable", "world = 5\n",
     {"bad.toml:1: world: expected a table ([world]), got an integer"}},
    {"MissingParticles", withWorld(""),
     {"bad.toml: particles: at least one [[particles]] group is required"}},
    {"ParticlesSingleBrackets", withWorld("[particles]\ncount = 5\n"),
     {"bad.toml:3: particles: expected an array of tables ([[particles]]"}},
    {"NegativeRadius", withGroup("radius = -1\n"),
     {"bad.toml:5: particles[0].radius: must be > 0, got -1"}},
    {"RadiusSpreadReversed", withGroup("radius = [2.0, 1.0]\n"),
     {"bad.toml:5: particles[0].radius: min must be <= max, got [2, 1]"}},
    {"RadiusWrongType", withGroup("radius = \"small\"\n"),
     {"bad.toml:5: particles[0].radius: expected a number > 0 or [min, max], got a string"}},
    {"NaNDensity", withGroup("density = nan\n"),
     {"bad.toml:5: particles[0].density: must be finite, got nan"}},
    {"InfiniteVelocity", withGroup("velocity = [1.0, -inf]\n"),
     {"bad.toml:5: particles[0].velocity[1]: must be finite, got -inf"}},
    {"RegionOutsideWorld", withGroup("region = [0.0, 0.0, 200.0, 50.0]\n"),
     {"bad.toml:5: particles[0].region: must lie inside the world [0, 100] x [0, 50], got [0, 0, 200, 50]"}},
    {"RegionEmpty", withGroup("region = [10.0, 0.0, 10.0, 50.0]\n"),
     {"bad.toml:5: particles[0].region: x0 must be < x1"}},
    {"NonIntegralCount", withWorld("[[particles]]\ncount = 1.5\n"),
     {"bad.toml:4: particles[0].count: must be an integer, got 1.5"}},
    {"ZeroCount", withWorld("[[particles]]\ncount = 0\n"),
     {"bad.toml:4: particles[0].count: must be >= 1, got 0"}},
    {"HugeCount", withWorld("[[particles]]\ncount = 1e30\n"),
     {"bad.toml:4: particles[0].count: is out of range, got 1e+30"}},
    {"MissingCountNamesTheTableLine", withWorld("\n[[particles]]\nradius = 2.0\n"),
     {"bad.toml:4: particles[0].count: missing required key"}},
    {"NegativeSeed", withGroup("seed = -3\n"),
     {"bad.toml:5: particles[0].seed: must be >= 0, got -3"}},
    {"SpawnTypo", withGroup("spawn = \"lattise\"\n"),
     {"bad.toml:5: particles[0].spawn: expected one of \"lattice\", \"hex\", \"random\", \"list\", \"file\", got \"lattise\"; did you mean \"lattice\"?"}},
    {"KeyOfAnotherSpawn", withGroup("positions = [[1.0, 2.0]]\n"),
     {"bad.toml:5: particles[0].positions: not used with spawn = \"lattice\" (the default); it belongs to spawn = \"list\""}},
    {"SpacingWithRandom", withGroup("spawn = \"random\"\nspacing = 2.0\n"),
     {"bad.toml:6: particles[0].spacing: not used with spawn = \"random\"; it belongs to spawn = \"lattice\", \"hex\""}},
    {"UnknownGroupKey", withGroup("denisty = 2.0\n"),
     {"bad.toml:5: particles[0].denisty: unknown key; did you mean 'density'?"}},
    {"SecondGroupIsIndexed", withGroup("[[particles]]\ncount = -2\n"),
     {"bad.toml:6: particles[1].count: must be >= 1, got -2"}},
    {"ListVelocitiesLengthMismatch",
     withWorld("[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0], [2.0, 2.0]]\nvelocities = [[0.0, 0.0]]\n"),
     {"bad.toml:6: particles[0].velocities: has 1 entries but positions has 2"}},
    {"ListRadiiLengthMismatch",
     withWorld("[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0]]\nradii = [1.0, 2.0]\n"),
     {"bad.toml:6: particles[0].radii: has 2 entries but positions has 1"}},
    {"ListCountMismatch",
     withWorld("[[particles]]\nspawn = \"list\"\ncount = 3\npositions = [[1.0, 1.0], [2.0, 2.0]]\n"),
     {"bad.toml:5: particles[0].count: is 3 but positions has 2 entries"}},
    {"ListPositionOutsideWorld",
     withWorld("[[particles]]\nspawn = \"list\"\npositions = [\n  [1.0, 1.0],\n  [1.0, 60.0],\n]\n"),
     {"bad.toml:7: particles[0].positions[1]: [1, 60] is outside the world [0, 100] x [0, 50]"}},
    {"ListPositionNotAPair",
     withWorld("[[particles]]\nspawn = \"list\"\npositions = [[1.0, 1.0, 3.0]]\n"),
     {"bad.toml:5: particles[0].positions[0]: expected an [x, y] pair, got an array of 3 elements"}},
    {"ListWithoutPositions", withWorld("[[particles]]\nspawn = \"list\"\n"),
     {"bad.toml:3: particles[0].positions: missing required key"}},
    {"FileWithoutFile", withWorld("[[particles]]\nspawn = \"file\"\n"),
     {"bad.toml:3: particles[0].file: missing required key"}},
    {"FileWithSpacing", withWorld("[[particles]]\nspawn = \"file\"\nfile = \"a.h5\"\nspacing = 1.0\n"),
     {"bad.toml:6: particles[0].spacing: not used with spawn = \"file\""}},
    {"DtString", withGroup("[time]\ndt = \"fast\"\n"),
     {"bad.toml:6: time.dt: expected a number > 0 or \"auto\", got \"fast\""}},
    {"DtZero", withGroup("[time]\ndt = 0\n"),
     {"bad.toml:6: time.dt: must be > 0, got 0"}},
    {"StepsWrongType", withGroup("[time]\nsteps = true\n"),
     {"bad.toml:6: time.steps: expected an integer, got a boolean"}},
    {"PrecisionTypo", withGroup("[time]\nprecision = \"float46\"\n"),
     {"bad.toml:6: time.precision: expected one of \"float32\", \"float64\", \"mixed\", got \"float46\"; did you mean \"float64\"?"}},
    {"MixedAbsolute", withGroup("[time]\nprecision = \"mixed\"\n[numerics]\nstate = \"absolute\"\n"),
     {"bad.toml:8: numerics.state: \"absolute\" needs time.precision = \"float32\" or \"float64\" (\"mixed\", the default, keeps only x in float64, not x_prev)"}},
    {"EmptyWallSides", withGroup("[walls]\nsides = []\n"),
     {"bad.toml:6: walls.sides: must name at least one side; omit [walls] instead"}},
    {"UnknownWallSide", withGroup("[walls]\nsides = [\"left\", \"up\"]\n"),
     {"bad.toml:6: walls.sides[1]: expected one of \"left\", \"right\", \"bottom\", \"top\", got \"up\""}},
    {"DuplicateWallSide", withGroup("[walls]\nsides = [\"left\", \"left\"]\n"),
     {"bad.toml:6: walls.sides[1]: \"left\" is listed twice"}},
    {"WallClampNotABool", withGroup("[walls]\nclamp = 1\n"),
     {"bad.toml:6: walls.clamp: expected true or false, got an integer"}},
    {"NegativeDamping", withGroup("[contacts]\ndamping = -0.5\n"),
     {"bad.toml:6: contacts.damping: must be >= 0, got -0.5"}},
    {"DragWithoutCoefficientNamesTheTableLine", withGroup("\n[drag]\n"),
     {"bad.toml:6: drag.coefficient: missing required key"}},
    {"AttractorTimesNotIncreasing",
     withGroup("[attractor]\npath = [\n  [0.0, 1.0, 1.0],\n  [2.0, 1.0, 1.0],\n  [2.0, 5.0, 5.0],\n]\n"),
     {"bad.toml:9: attractor.path[2]: times must be strictly increasing, got 2 after 2"}},
    {"AttractorEmptyPath", withGroup("[attractor]\npath = []\n"),
     {"bad.toml:6: attractor.path: must hold at least one [t, x, y] keyframe"}},
    {"AttractorMissingPath", withGroup("[attractor]\nradius = 5.0\n"),
     {"bad.toml:5: attractor.path: missing required key"}},
    {"ThresholdMissingMinSpeed", withGroup("[velocity_threshold]\n"),
     {"bad.toml:5: velocity_threshold.min_speed: missing required key"}},
    {"OutputEveryZero", withGroup("[output]\nevery = 0\n"),
     {"bad.toml:6: output.every: must be >= 1, got 0"}},
    {"OutputTrajectoryNotAString", withGroup("[output]\ntrajectory = 5\n"),
     {"bad.toml:6: output.trajectory: expected a string, got an integer"}},
    {"RenderWidthZero", withGroup("[render]\nwidth = 0\n"),
     {"bad.toml:6: render.width: must be >= 1, got 0"}},
    {"RenderColormapTypo", withGroup("[render]\ncolormap = \"viridus\"\n"),
     {"bad.toml:6: render.colormap: expected one of \"heat\", \"viridis\", got \"viridus\"; did you mean \"viridis\"?"}},
    {"RenderUnknownOverlay", withGroup("[render]\noverlays = [\"grid\", \"vectors\"]\n"),
     {"bad.toml:6: render.overlays[1]: expected one of \"grid\", \"outlines\", \"contacts\", got \"vectors\""}},
    {"RenderMaxSpeedNegative", withGroup("[render]\nmax_speed = -1.0\n"),
     {"bad.toml:6: render.max_speed: must be > 0, got -1"}},
};
// clang-format on

INSTANTIATE_TEST_SUITE_P(BrokenScenes, SceneParserErrors, ::testing::ValuesIn(kBadScenes),
                         [](const ::testing::TestParamInfo<BadScene>& info) {
                             return std::string(info.param.name);
                         });

// The hints look through the registry of tables: a key of any table, written in the wrong one,
// names its home; a [[particles]] key never does (it would say [particles]), except at the top.
TEST(SceneParser, MisplacedKeyNamesItsHomeForEveryTable) {
    const std::pair<const char*, const char*> homes[] = {
        {"size", "[world]"},
        {"precision", "[time] or [output]"},
        {"acceleration", "[gravity]"},
        {"overlap_warning", "[contacts]"},
        {"sides", "[walls]"},
        {"strength", "[attractor]"},
        {"radius", "[attractor]"},
        {"min_speed", "[velocity_threshold]"},
        {"integrator", "[numerics]"},
        {"max_steps", "[relax]"},
        {"trajectory", "[output]"},
        {"overlays", "[render]"},
        {"every", "[output] or [render]"},
    };
    for (const auto& [key, home] : homes)
        EXPECT_EQ(configError(withGroup("[drag]\ncoefficient = 0.1\n" + std::string(key) + " = 1\n")),
                  "bad.toml:7: drag." + std::string(key) + ": unknown key; it belongs in " + home)
            << key;
    EXPECT_EQ(configError(withGroup("[drag]\ncoefficient = 0.1\nspacing = 1\n")),
              "bad.toml:7: drag.spacing: unknown key (expected one of: coefficient)");
    EXPECT_EQ(configError("radius = 1\n" + withGroup("")),
              "bad.toml:1: radius: unknown top-level key; did you mean 'particles.radius'?");
    EXPECT_EQ(configError(withWorld("[particles]\ncount = 1\n")),
              "bad.toml:3: particles: expected an array of tables ([[particles]], double brackets), "
              "got a table");
}

TEST(SceneParser, ErrorMessageHasTheDocumentedShapeExactly) {
    EXPECT_EQ(configError(withGroup("[contacts]\nstiffnes = 1e5\n")),
              "bad.toml:6: contacts.stiffnes: unknown key; did you mean 'stiffness'?");
    EXPECT_EQ(configError(withGroup("radius = -1\n")),
              "bad.toml:5: particles[0].radius: must be > 0, got -1");
}

// ------------------------------------------------------------------------------------------------
// --set overrides
// ------------------------------------------------------------------------------------------------

TEST(SceneOverrides, SetChangesAValueAndCreatesMissingTables) {
    const Scene s = parseScene(kMinimal, "s.toml",
                               {"gravity.acceleration=[0,-1]", "contacts.stiffness=2e5",
                                "world.size=[500,500]"});
    EXPECT_TRUE(s.gravity.enabled);
    EXPECT_EQ(s.gravity.acceleration, (std::array<double, 2>{0.0, -1.0}));
    EXPECT_TRUE(s.contacts.enabled);
    EXPECT_EQ(s.contacts.stiffness, 2e5);
    EXPECT_EQ(s.world_size, (std::array<double, 2>{500.0, 500.0}));
    // The default region follows the overridden world.
    EXPECT_EQ(s.groups[0].region, (std::array<double, 4>{0.0, 0.0, 500.0, 500.0}));
}

TEST(SceneOverrides, CountFromAnIntegralFloatOnTheOnlyGroup) {
    const Scene s = parseScene(kMinimal, "s.toml", {"particles.count=1e6"});
    EXPECT_EQ(s.groups[0].count, 1000000);
}

TEST(SceneOverrides, IndexSyntaxPicksAGroup) {
    const std::string two = std::string(kMinimal) + "[[particles]]\ncount = 20\n";
    const Scene a = parseScene(two, "s.toml", {"particles.1.count=5"});
    EXPECT_EQ(a.groups[0].count, 10);
    EXPECT_EQ(a.groups[1].count, 5);
    const Scene b = parseScene(two, "s.toml", {"particles[0].count=7", "particles[1].radius=[1,2]"});
    EXPECT_EQ(b.groups[0].count, 7);
    EXPECT_EQ(b.groups[1].radius_max, 2.0);
}

TEST(SceneOverrides, SeveralGroupsNeedAnIndex) {
    const std::string three =
        std::string(kMinimal) + "[[particles]]\ncount = 20\n[[particles]]\ncount = 30\n";
    EXPECT_EQ(configError(three, {"particles.count=5"}),
              "--set 'particles.count=5': particles has 3 groups; say particles[i].count");
    EXPECT_THAT(configError(three, {"particles[3].count=5"}),
                HasSubstr("particles has 3 groups; there is no particles[3]"));
}

TEST(SceneOverrides, UnparsableValueIsTakenAsAString) {
    const Scene s = parseScene(kMinimal, "s.toml",
                               {"time.precision=float64", "output.trajectory=runs/a b.h5",
                                "render.colormap=\"viridis\"", "time.dt=auto"});
    EXPECT_EQ(s.time.precision, Precision::Float64);
    EXPECT_EQ(s.output.trajectory, "runs/a b.h5");
    EXPECT_EQ(s.render.colormap, "viridis");
    EXPECT_TRUE(s.time.dt_auto);
}

TEST(SceneOverrides, MalformedOverride) {
    EXPECT_EQ(configError(kMinimal, {"contacts.stiffness"}),
              "--set 'contacts.stiffness': expected KEY=VALUE");
    EXPECT_EQ(configError(kMinimal, {"=5"}), "--set '=5': expected KEY=VALUE");
    EXPECT_THAT(configError(kMinimal, {"contacts..stiffness=5"}), StartsWith("--set 'contacts..stiffness=5': "));
    EXPECT_THAT(configError(kMinimal, {"world.size.x=5"}),
                HasSubstr("'world.size' is an array; say world.size[i]"));
    EXPECT_THAT(configError(kMinimal, {"world.size[0].x=5"}),
                HasSubstr("'world.size[0]' is a float, not a table"));
}

TEST(SceneOverrides, ErrorsInOverriddenValuesNameTheOverride) {
    EXPECT_EQ(configError(kMinimal, {"contacts.stiffness=-1"}),
              "--set contacts.stiffness=-1: contacts.stiffness: must be > 0, got -1");
    EXPECT_EQ(configError(kMinimal, {"contacts.stiffnes=1"}),
              "--set contacts.stiffnes=1: contacts.stiffnes: unknown key; did you mean 'stiffness'?");
    // A table created by --set lacks its required keys: the override is named, not a file line.
    EXPECT_EQ(configError(kMinimal, {"attractor.radius=5"}),
              "--set attractor.radius=5: attractor.path: missing required key");
    EXPECT_EQ(configError(kMinimal, {"magnets.strength=5"}),
              "--set magnets.strength=5: magnets: unknown table (expected one of: world, time, "
              "particles, gravity, contacts, walls, segments, drag, attractor, velocity_threshold, numerics, relax, "
              "output, "
              "render)");
    // An element inside an overridden array.
    EXPECT_EQ(configError(kMinimal, {"world.size=[10, nan]"}),
              "--set world.size=[10, nan]: world.size[1]: must be finite, got nan");
    // An untouched value still names its line.
    EXPECT_THAT(configError(withGroup("[drag]\ncoefficient = -1\n"), {"contacts.stiffness=5"}),
                StartsWith("bad.toml:6: drag.coefficient:"));
}

TEST(SceneOverrides, ReplaceOneArrayElementAndLaterOverridesWin) {
    const Scene s = parseScene(kMinimal, "s.toml",
                               {"world.size[1]=70", "contacts.damping=1", "contacts.damping=2"});
    EXPECT_EQ(s.world_size, (std::array<double, 2>{100.0, 70.0}));
    EXPECT_EQ(s.contacts.damping, 2.0);
}

TEST(SceneOverrides, LocationsOfOverriddenValues) {
    const Scene s = parseScene(kMinimal, "s.toml", {"time.dt=1e-3"});
    EXPECT_EQ(s.time.dt_where.file, "--set time.dt=1e-3");
    EXPECT_EQ(s.time.dt_where.line, 0);
    EXPECT_EQ(s.time.dt_where.str(), "--set time.dt=1e-3: time.dt");
    // A scene with no group gets one from --set.
    const Scene t = parseScene("[world]\nsize = [10, 10]\n", "s.toml", {"particles.count=3"});
    ASSERT_EQ(t.groups.size(), 1u);
    EXPECT_EQ(t.groups[0].count, 3);
    EXPECT_EQ(t.groups[0].where.str(), "--set particles.count=3: particles[0]");
}

// ------------------------------------------------------------------------------------------------
// loadScene
// ------------------------------------------------------------------------------------------------

class SceneFile : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = std::filesystem::temp_directory_path() /
                ("particles_scene_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                 "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::create_directories(m_dir);
    }
    void TearDown() override { std::filesystem::remove_all(m_dir); }
    std::string write(const std::string& name, const std::string& text) {
        const auto path = m_dir / name;
        std::ofstream(path) << text;
        return path.string();
    }
    std::filesystem::path m_dir;
};

TEST_F(SceneFile, LoadResolvesPathsAgainstTheScenesFolder) {
    const std::string path = write("scene.toml", "[world]\nsize = [1, 1]\n[[particles]]\nspawn = \"file\"\nfile = \"init.h5\"\n");
    const Scene s = loadScene(path, {"particles.count=4"});
    EXPECT_EQ(s.source, path);
    EXPECT_EQ(std::filesystem::path(s.base_dir), m_dir);
    EXPECT_EQ(s.groups[0].file, (m_dir / "init.h5").string());
    EXPECT_EQ(s.groups[0].count, 4);
    EXPECT_EQ(s.groups[0].where.str(), path + ":3: particles[0]");
}

TEST_F(SceneFile, ErrorsNameThePathAsGiven) {
    const std::string path = write("bad.toml", "[world]\nsize = [1, -1]\n[[particles]]\ncount = 1\n");
    try {
        (void)loadScene(path);
        FAIL() << "expected ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), path + ":2: world.size: height must be > 0, got -1");
    }
}

TEST_F(SceneFile, MissingFileIsAConfigErrorAndAFolderAnIoError) {
    // A missing scene is bad usage (exit 2, issue 16); a file that exists but cannot be read is
    // a failure of the machine (exit 1).
    const std::string path = (m_dir / "nope.toml").string();
    try {
        (void)loadScene(path);
        FAIL() << "expected ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), path + ": no such scene file");
    }
    EXPECT_THROW((void)loadScene((m_dir / "nope" / "scene.toml").string()), ConfigError);
    EXPECT_THROW((void)loadScene(m_dir.string()), IoError); // a folder
}

// ------------------------------------------------------------------------------------------------
// Helpers
// ------------------------------------------------------------------------------------------------

TEST(SceneHelpers, EditDistanceAndSuggestions) {
    EXPECT_EQ(detail::editDistance("stiffness", "stiffness"), 0);
    EXPECT_EQ(detail::editDistance("stiffnes", "stiffness"), 1);
    EXPECT_EQ(detail::editDistance("stiffenss", "stiffness"), 1); // a swap costs 1
    EXPECT_EQ(detail::editDistance("Stiffness", "stiffness"), 0);
    EXPECT_EQ(detail::editDistance("", "abc"), 3);
    EXPECT_EQ(detail::closestName("damp", {"stiffness", "damping"}), "");
    EXPECT_EQ(detail::closestName("dampng", {"stiffness", "damping"}), "damping");
    EXPECT_EQ(detail::closestName("x", {"dt", "steps"}), ""); // too short to be a typo of "dt"
    EXPECT_EQ(detail::closestName("DT", {"dt", "steps"}), "dt");
}

TEST(SceneHelpers, FloatsAreShortestAndAlwaysTomlFloats) {
    EXPECT_EQ(detail::formatTomlFloat(1.0), "1.0");
    EXPECT_EQ(detail::formatTomlFloat(0.1), "0.1");
    EXPECT_EQ(detail::formatTomlFloat(-0.0), "-0.0");
    EXPECT_EQ(detail::formatTomlFloat(1e20), "1e+20");
    EXPECT_EQ(detail::formatTomlFloat(1e-300), "1e-300");
    EXPECT_EQ(detail::formatTomlFloat(0.1 + 0.2), "0.30000000000000004");
    EXPECT_EQ(detail::quoteTomlString("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\n\\u0001\"");
}

TEST(SceneHelpers, LocationsAndNames) {
    EXPECT_EQ((SourceLocation{"s.toml", 12, "particles[1].file"}.str()), "s.toml:12: particles[1].file");
    EXPECT_EQ((SourceLocation{"s.toml", 0, "time.dt"}.str()), "s.toml: time.dt");
    EXPECT_EQ((SourceLocation{"s.toml", 3, ""}.str()), "s.toml:3");
    EXPECT_STREQ(toString(SpawnKind::Lattice), "lattice");
    EXPECT_STREQ(toString(SpawnKind::Hex), "hex");
    EXPECT_STREQ(toString(SpawnKind::Random), "random");
    EXPECT_STREQ(toString(SpawnKind::List), "list");
    EXPECT_STREQ(toString(SpawnKind::File), "file");
    EXPECT_STREQ(toString(Precision::Float32), "float32");
    EXPECT_STREQ(toString(Precision::Float64), "float64");
    EXPECT_STREQ(toString(Precision::Mixed), "mixed");
}

} // namespace
} // namespace particles
