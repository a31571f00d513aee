// `particles render` end to end, run as a user runs it: the MP4 (checked with ffprobe: codec,
// pixel format, size, frame count), the PNG sequence and the still, `--from` a trajectory written
// by `particles run` (the same frames as rendering while simulating), the scene's walls in both,
// the automatic scale (the same simulated seconds both ways), --color-by (group and id both ways,
// force while simulating only, with the load a resting disk carries), and the broken requests — odd size (exit 2), no ffmpeg on PATH, ffmpeg dying mid-way, missing or
// non-H5MD trajectory, an output folder that cannot exist (exit 1) — none of which may leave a
// file behind.
//
// Frames are 64 × 48 and the scene has four disks: each render takes well under a second.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "png_reader.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = PARTICLES_BINARY;

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(contains(text, part)) << "lacks '" << (part) << "' in:\n" << (text)

struct Result {
    int status = -1;
    std::string out, err;
    std::string all() const { return "stdout:\n" + out + "\nstderr:\n" + err; }
};

const char* kScene = R"(
[world]
size = [40.0, 30.0]

[time]
dt = 1e-3
steps = 40

[[particles]]
spawn = "list"
positions = [[10.0, 15.0], [20.0, 15.0], [30.0, 15.0], [20.0, 25.0]]
velocities = [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0], [0.0, -2.0]]
radius = 2.0
density = 1.0

[contacts]
stiffness = 1e4
damping = 1.0

[walls]
stiffness = 1e4

[render]
width = 64
height = 48
every = 10
)";

class RenderCli : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "particles-render-cli-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
        std::ofstream(m_dir / "scene.toml") << kScene;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }

public:
    std::string path(const std::string& name) const { return (m_dir / name).string(); }

    /// Runs `[ENV] particles ARGS` in the test folder.
    Result run(const std::string& args, const std::string& env = "") const {
        return shell(env + " " + quote(kBinary) + " " + args);
    }
    Result shell(const std::string& command) const {
        const std::string out = path(".stdout"), err = path(".stderr");
        const std::string line = "cd " + quote(m_dir.string()) + " && " + command + " > " + quote(out) + " 2> " + quote(err) + " < /dev/null";
        const int raw = std::system(line.c_str());
        Result r;
        if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
        r.out = readText(out);
        r.err = readText(err);
        return r;
    }

    /// Files in the test folder (hidden ones too, except the captured output), sorted.
    std::vector<std::string> files(const std::string& sub = "") const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(m_dir / sub)) {
            const std::string name = e.path().filename().string();
            if (name != ".stdout" && name != ".stderr") names.push_back(name);
        }
        std::sort(names.begin(), names.end());
        return names;
    }

    fs::path m_dir;
};

/// ffprobe's codec_name, pix_fmt, width, height and nb_read_frames of the first video stream.
std::string probe(const RenderCli& t, const std::string& file) {
    const Result r = t.shell("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                             "stream=codec_name,pix_fmt,width,height,nb_read_frames -of default=nw=1 " + quote(file));
    return r.out;
}

TEST_F(RenderCli, Mp4HasTheFrameCountSizeAndCodec) {
    if (::access("/usr/bin/ffprobe", X_OK) != 0) GTEST_SKIP() << "no ffprobe";
    const Result r = run("render scene.toml -o out.mp4 --frames 5 --threads 1");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "particles render: 5 frames 64x48 -> out.mp4");
    const std::string p = probe(*this, "out.mp4");
    EXPECT_CONTAINS(p, "codec_name=h264");
    EXPECT_CONTAINS(p, "pix_fmt=yuv420p");
    EXPECT_CONTAINS(p, "width=64");
    EXPECT_CONTAINS(p, "height=48");
    EXPECT_CONTAINS(p, "nb_read_frames=5");
    EXPECT_EQ(files(), (std::vector<std::string>{"out.mp4", "scene.toml"})); // no temporary left
}

TEST_F(RenderCli, PngSequenceHasOneFilePerFrame) {
    // Default frame count: time.steps / every + 1 = 40 / 10 + 1.
    const Result r = run("render scene.toml -o frames/ --threads 1 --overlay outlines,contacts,grid");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_EQ(files("frames"), (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png",
                                                         "frame_000003.png", "frame_000004.png"}));
    const Image last = readPng(path("frames/frame_000004.png"));
    EXPECT_EQ(last.width, 64);
    EXPECT_EQ(last.height, 48);
}

TEST_F(RenderCli, StillAtAStep) {
    const Result r = run("render scene.toml --still s.png --at 20 --width 160 --height 120 --set render.colormap=viridis");
    ASSERT_EQ(r.status, 0) << r.all();
    const Image still = readPng(path("s.png"));
    EXPECT_EQ(still.width, 160);
    EXPECT_EQ(still.height, 120);
    EXPECT_CONTAINS(r.out, "colours: viridis");
    const Result jpg = run("render scene.toml --still s.jpg");
    EXPECT_EQ(jpg.status, 2) << jpg.all();
    EXPECT_CONTAINS(jpg.err, "expected a .png file");
}

TEST_F(RenderCli, OddWidthIsAUsageError) {
    const Result r = run("render scene.toml -o out.mp4 --width 63");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_CONTAINS(r.err, "even width and height, got 63 x 48");
    EXPECT_EQ(files(), (std::vector<std::string>{"scene.toml"}));
}

TEST_F(RenderCli, NoFfmpegOnPathIsAClearError) {
    const Result r = run("render scene.toml -o out.mp4", "PATH=/nonexistent");
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_EQ(r.status, 1) << r.all();
    EXPECT_CONTAINS(r.err, "ffmpeg not found on PATH");
    EXPECT_EQ(files(), (std::vector<std::string>{"scene.toml"}));
    // PNG files need no ffmpeg.
    const Result png = run("render scene.toml -o frames/ --frames 2", "PATH=/nonexistent");
    EXPECT_EQ(png.status, 0) << png.all();
    EXPECT_EQ(files("frames").size(), 2u);
}

TEST_F(RenderCli, FfmpegDyingMidwayLeavesNoFile) {
    fs::create_directory(m_dir / "fake");
    {
        std::ofstream out(m_dir / "fake" / "ffmpeg");
        out << "#!/bin/sh\nhead -c 5000 > /dev/null\necho 'Error writing trailer: No space left on device' >&2\nexit 1\n";
    }
    ::chmod(path("fake/ffmpeg").c_str(), 0755);
    const Result r = run("render scene.toml -o out.mp4 --frames 5", "PATH=" + quote(path("fake")) + ":/usr/bin:/bin");
    EXPECT_EQ(r.status, 1) << r.all();
    EXPECT_CONTAINS(r.err, "No space left on device");
    EXPECT_CONTAINS(r.err, "ffmpeg exited with status 1");
    EXPECT_EQ(files(), (std::vector<std::string>{"fake", "scene.toml"}));
}

/// Renders `scene` simulating (into live/) and from the trajectory `traj` (into replay/): the
/// same `frames` PNG files, byte for byte. Returns the live frames' names.
std::vector<std::string> expectSameFramesLiveAndReplayed(const RenderCli& t, const std::string& scene,
                                                         const std::string& traj, std::size_t frames) {
    const Result simulated = t.run("render " + scene + " -o live/ --threads 1");
    EXPECT_EQ(simulated.status, 0) << simulated.all();
    const Result replayed = t.run("render --from " + traj + " -o replay/");
    EXPECT_EQ(replayed.status, 0) << replayed.all();
    const auto names = t.files("live");
    EXPECT_EQ(names.size(), frames);
    EXPECT_EQ(t.files("replay"), names);
    for (const auto& name : names)
        EXPECT_EQ(readBytes(t.path("live/" + name)), readBytes(t.path("replay/" + name))) << name << " differs";
    return names;
}

TEST_F(RenderCli, FromATrajectoryGivesTheSameFramesAsSimulating) {
    const Result run_result = run("run scene.toml -o traj.h5 --every 10 -q --threads 1");
    ASSERT_EQ(run_result.status, 0) << run_result.all();
    expectSameFramesLiveAndReplayed(*this, "scene.toml", "traj.h5", 5);
    // --every picks stored frames; --still --at one of them.
    const Result every = run("render --from traj.h5 -o every/ --every 20");
    ASSERT_EQ(every.status, 0) << every.all();
    EXPECT_EQ(files("every").size(), 3u); // steps 0, 20, 40
    const Result at = run("render --from traj.h5 --still at.png --at 15");
    EXPECT_EQ(at.status, 2) << at.all();
    EXPECT_CONTAINS(at.err, "no frame at that step");
    // The steps it has, with their spacing, and the nearest ones (issue 14).
    EXPECT_CONTAINS(at.err, "5 frames at steps 0, 10, …, 40 (every 10)");
    EXPECT_CONTAINS(at.err, "the nearest are 10 and 20");
}

// Open sides (world.open): the disks that fell out are not drawn, simulating or from the
// trajectory (where their rows are NaN and their presence flag 0), and both give the same frames.
TEST_F(RenderCli, DisksThatLeftThroughAnOpenSideAreNotDrawn) {
    std::ofstream(m_dir / "open.toml") << R"([world]
size = [20.0, 20.0]
open = ["bottom"]

[time]
dt = 1e-3
steps = 400

[[particles]]
count = 60
radius = 0.4
spawn = "lattice"
region = [1.0, 0.5, 19.0, 4.0]

[gravity]
acceleration = [0.0, -50.0]

[contacts]
stiffness = 1e4

[walls]
stiffness = 1e4
sides = ["left", "right", "top"]

[render]
width = 200
height = 200
every = 100
)";
    const Result run_result = run("run open.toml -o open.h5 --every 100 --threads 1");
    ASSERT_EQ(run_result.status, 0) << run_result.all();
    EXPECT_CONTAINS(run_result.out, "outflow: ");
    EXPECT_EQ(run_result.out.find("outflow: 0 of"), std::string::npos) << "no disk left: " << run_result.out;
    const auto names = expectSameFramesLiveAndReplayed(*this, "open.toml", "open.h5", 5);
    ASSERT_EQ(names.size(), 5u);
    EXPECT_NE(readBytes(path("live/" + names.front())), readBytes(path("live/" + names.back())));
}

// Issue 14, item 6: the automatic scale was "0 to 20 m/s" simulating and "0 to 50 m/s" with
// --from, each taking the first tenth of its own frames (every 200 steps against every 1000).
// Both now take the frames in the first tenth of the video's simulated time.
TEST_F(RenderCli, AutomaticScaleIsTheSameSimulatingAndFromATrajectory) {
    const std::string scene = quote(std::string(PARTICLES_SOURCE_DIR) + "/apps/scenes/default.toml");
    const std::string small = " --set particles.count=400 --set time.steps=4000 --threads 1";
    const Result traj = run("run " + scene + small + " -o traj.h5 --every 200 -q");
    ASSERT_EQ(traj.status, 0) << traj.all();
    const Result live = run("render " + scene + small + " --set render.every=50 --still live.png --width 160 --height 90");
    ASSERT_EQ(live.status, 0) << live.all();
    const Result from = run("render --from traj.h5 --still from.png --width 160 --height 90");
    ASSERT_EQ(from.status, 0) << from.all();
    auto scaleLine = [](const std::string& out) {
        const std::size_t at = out.find("colours: ");
        return at == std::string::npos ? std::string() : out.substr(at, out.find(" (", at) - at);
    };
    EXPECT_EQ(scaleLine(live.out), "colours: heat, speed 0 to 1 m/s") << live.out; // 0.062 s of the fall
    EXPECT_EQ(scaleLine(from.out), scaleLine(live.out)) << from.out;
    // Which frames set it: 9 every 50 steps, 3 every 200, over the same steps 0 … 400.
    EXPECT_CONTAINS(live.out, "over 9 frames, steps 0 … 400");
    EXPECT_CONTAINS(from.out, "over 3 frames, steps 0 … 400");
    EXPECT_EQ(readBytes(path("live.png")), readBytes(path("from.png"))); // the same last frame, the same scale
}

// Issue 14, item 9: --color-by (render.color_by) and what each needs.
TEST_F(RenderCli, ColorByGroupIdAndForce) {
    const Result traj = run("run scene.toml -o traj.h5 --every 10 -q --threads 1");
    ASSERT_EQ(traj.status, 0) << traj.all();
    const Result id = run("render scene.toml --still id.png --at 0 --color-by id --threads 1");
    ASSERT_EQ(id.status, 0) << id.all();
    EXPECT_CONTAINS(id.out, "colours: heat, id 0 to 3");
    // The disks' colours: ids 0 … 3 along the map. Disk 0 is at (10, 15): pixel (16, 24).
    const Image image = readPng(path("id.png"));
    const Colormap& heat = Colormap::byName("heat");
    EXPECT_EQ(image.at(16, 24), heat.at(0.0));
    EXPECT_EQ(image.at(48, 24), heat.at(2.0 / 3.0)); // disk 2 at (30, 15)
    // group, live and --from (the stored scene's groups): the same picture.
    ASSERT_EQ(run("render scene.toml --still g-live.png --at 40 --color-by group --threads 1").status, 0);
    const Result group = run("render --from traj.h5 --still g-from.png --at 40 --set render.color_by=group");
    ASSERT_EQ(group.status, 0) << group.all();
    EXPECT_CONTAINS(group.out, "colours: heat, group 0 to 0");
    EXPECT_EQ(readBytes(path("g-live.png")), readBytes(path("g-from.png")));
    // force needs the engine's accelerations: simulating only.
    const Result force = run("render scene.toml --still f.png --color-by force --threads 1");
    ASSERT_EQ(force.status, 0) << force.all();
    EXPECT_CONTAINS(force.out, "colours: heat, force 0 to ");
    const Result refused = run("render --from traj.h5 --still f2.png --color-by force");
    EXPECT_EQ(refused.status, 2) << refused.all();
    EXPECT_CONTAINS(refused.err, "a trajectory stores positions and velocities only");
    const Result bad = run("render scene.toml --still b.png --color-by torque");
    EXPECT_EQ(bad.status, 2) << bad.all();
    EXPECT_CONTAINS(bad.err, "--color-by torque: expected speed, group, id, force or spin");
    // spin needs the disks' rotation, which a frictionless scene has not.
    const Result no_spin = run("render scene.toml --still b.png --color-by spin --threads 1");
    EXPECT_EQ(no_spin.status, 2) << no_spin.all();
    EXPECT_CONTAINS(no_spin.err, "color_by = spin needs each disk's angular velocity");
    EXPECT_FALSE(fs::exists(path("f2.png")));
    EXPECT_FALSE(fs::exists(path("b.png")));
}

/// Where on the map `colour` is, as a fraction of the scale: of the samples with that colour, the
/// one nearest mid-scale (the map repeats a colour over neighbouring samples); -1 if none has it.
double midScaleFraction(const Colormap& map, Rgba8 colour) {
    int best = -1;
    for (int k = 0; k < Colormap::kSamples; ++k)
        if (map.samples()[k] == colour) best = best < 0 || std::abs(k - 511) < std::abs(best - 511) ? k : best;
    return best < 0 ? -1.0 : best / double(Colormap::kSamples - 1);
}

// The spin colours (issue 13): a disk rolling down the floor under gravity tilted by 30° (an
// incline, walls.friction = 0.5) turns at ω = −v/r with v = ⅔·g·sin 30°·t; one in free fall does
// not turn. With render.max_spin = 2|ω| at t = 0.3 s the rolling disk sits mid-scale, drawn live
// and from the trajectory's /particles/all/angular_velocity alike.
TEST_F(RenderCli, SpinColoursShowARollingDisk) {
    std::ofstream(m_dir / "roll.toml") << R"(
[world]
size = [40.0, 30.0]

[time]
dt = 1e-4
steps = 3000
precision = "float64"

[[particles]]
spawn = "list"
positions = [[10.0, 0.999733], [30.0, 25.0]]
radius = 1.0
density = 1.0

[gravity]
acceleration = [4.905, -8.49571]

[walls]
sides = ["bottom"]
stiffness = 1e5
damping = 300.0
friction = 0.5

[render]
width = 80
height = 60
)";
    const double max_spin = 2.0 * (2.0 / 3.0) * 4.905 * 0.3; // 2|ω| of the rolling disk at t = 0.3 s
    const std::string set = " --set render.max_spin=" + std::to_string(max_spin);
    const Result live = run("render roll.toml --still live.png --color-by spin --threads 1" + set);
    ASSERT_EQ(live.status, 0) << live.all();
    EXPECT_CONTAINS(live.out, "colours: heat, spin |omega| 0 to ");
    ASSERT_EQ(run("run roll.toml -o roll.h5 --every 1000 -q --threads 1").status, 0);
    const Result from = run("render --from roll.h5 --still from.png --color-by spin" + set);
    ASSERT_EQ(from.status, 0) << from.all();
    EXPECT_EQ(readBytes(path("live.png")), readBytes(path("from.png")));
    const Image image = readPng(path("live.png"));
    const Colormap& heat = Colormap::byName("heat");
    // The rolling disk: about (10.15, 1) after 0.3 s, pixel (20, 57); the map's colour at 0.5 ± 2 %.
    EXPECT_NEAR(midScaleFraction(heat, image.at(20, 57)), 0.5, 0.02);
    // The falling disk, at about (30.2, 24.6): pixel (60, 11), no spin.
    EXPECT_EQ(image.at(60, 11), heat.at(0.0));
}

// The force colours: a disk resting on the floor carries its weight m·g (here π · 9.81 N), one in
// free fall nothing. With render.max_force = 2 m g the resting disk sits mid-scale.
TEST_F(RenderCli, ForceColoursShowTheLoadADiskCarries) {
    std::ofstream(m_dir / "rest.toml") << R"(
[world]
size = [40.0, 30.0]

[time]
dt = 1e-4
steps = 3000

[[particles]]
spawn = "list"
positions = [[10.0, 1.0], [30.0, 25.0]]
radius = 1.0
density = 1.0

[gravity]
acceleration = [0.0, -9.81]

[walls]
stiffness = 1e5
damping = 300.0

[render]
width = 80
height = 60
)";
    const Result r = run("render rest.toml --still f.png --color-by force --set render.max_force=61.6460 --threads 1");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "force 0 to 61.646 N (render.max_force)");
    const Image image = readPng(path("f.png"));
    const Colormap& heat = Colormap::byName("heat");
    // Resting disk at (10, 1): pixel (20, 57); its colour is the map's at 0.5 ± 1 %.
    EXPECT_NEAR(midScaleFraction(heat, image.at(20, 57)), 0.5, 0.01);
    // Falling disk, at about (30, 24.6) after 0.3 s: pixel (60, 11).
    EXPECT_EQ(image.at(60, 11), heat.at(0.0));
}

TEST_F(RenderCli, TheScenesWallsAreDrawnLiveAndFromATrajectory) {
    // 40 × 30 world in 64 × 48 pixels (scale 1.6), walls on all four sides, lines 1 px wide.
    const Rgba8 kLineColour = Colormap::byName("heat").palette().line;
    const Rgba8 kBackgroundColour = Colormap::byName("heat").palette().background;
    auto expectWalls = [&](const Image& image, bool right, const std::string& what) {
        const Rgba8 right_colour = right ? kLineColour : kBackgroundColour;
        EXPECT_EQ(image.at(0, 24), kLineColour) << what << ": left";
        EXPECT_EQ(image.at(63, 24), right_colour) << what << ": right";
        EXPECT_EQ(image.at(32, 47), kLineColour) << what << ": bottom";
        EXPECT_EQ(image.at(32, 0), kLineColour) << what << ": top";
        EXPECT_EQ(image.at(1, 24), kBackgroundColour) << what << ": inside the left wall";
        EXPECT_EQ(image.at(5, 5), kBackgroundColour) << what;
    };
    const Result live = run("render scene.toml --still live.png --at 0 --threads 1");
    ASSERT_EQ(live.status, 0) << live.all();
    expectWalls(readPng(path("live.png")), true, "simulated");
    // --from takes the walls from the scene the trajectory stores (/parameters/scene), --set too.
    const Result run_result = run("run scene.toml -o traj.h5 --every 10 -q --threads 1");
    ASSERT_EQ(run_result.status, 0) << run_result.all();
    const Result replay = run("render --from traj.h5 --still replay.png --at 0");
    ASSERT_EQ(replay.status, 0) << replay.all();
    expectWalls(readPng(path("replay.png")), true, "--from");
    EXPECT_EQ(readBytes(path("live.png")), readBytes(path("replay.png")));
    const Result sides = run("render --from traj.h5 --still sides.png --at 0 --set 'walls.sides=[\"left\", \"bottom\", \"top\"]'");
    ASSERT_EQ(sides.status, 0) << sides.all();
    expectWalls(readPng(path("sides.png")), false, "--from, no right wall");
}

TEST_F(RenderCli, SegmentWallsAreDrawnLiveAndFromATrajectory) {
    // A horizontal segment in empty space at y = 4.6875: its 1 px band is centred on pixel row 40
    // (48 − 1.6·y = 40.5, the row's centre), from column 3 to 61.
    const Rgba8 kLineColour = Colormap::byName("heat").palette().line;
    const Rgba8 kBackgroundColour = Colormap::byName("heat").palette().background;
    std::ofstream(m_dir / "segment.toml") << kScene << "\n[[segments]]\nfrom = [2.0, 4.6875]\nto = [38.0, 4.6875]\n";
    auto expectSegment = [&](const Image& image, const std::string& what) {
        for (int x : {8, 32, 56}) EXPECT_EQ(image.at(x, 40), kLineColour) << what << ": on the segment at column " << x;
        EXPECT_EQ(image.at(32, 36), kBackgroundColour) << what << ": above it";
        EXPECT_EQ(image.at(32, 44), kBackgroundColour) << what << ": below it";
    };
    const Result live = run("render segment.toml --still live.png --at 0 --threads 1");
    ASSERT_EQ(live.status, 0) << live.all();
    expectSegment(readPng(path("live.png")), "simulated");
    const Result without = run("render scene.toml --still without.png --at 0 --threads 1");
    ASSERT_EQ(without.status, 0) << without.all();
    EXPECT_EQ(readPng(path("without.png")).at(32, 40), kBackgroundColour) << "no segment, no line";
    const Result run_result = run("run segment.toml -o traj.h5 --every 10 -q --threads 1");
    ASSERT_EQ(run_result.status, 0) << run_result.all();
    const Result replay = run("render --from traj.h5 --still replay.png --at 0");
    ASSERT_EQ(replay.status, 0) << replay.all();
    expectSegment(readPng(path("replay.png")), "--from");
    EXPECT_EQ(readBytes(path("live.png")), readBytes(path("replay.png")));
}

TEST_F(RenderCli, CtrlCFinishesTheVideoWithTheFramesSoFar) {
    if (::access("/usr/bin/ffprobe", X_OK) != 0 || ::access("/usr/bin/timeout", X_OK) != 0) GTEST_SKIP() << "no ffprobe/timeout";
    // 4,000 disks, 201 frames: far longer than the 3 s before SIGINT, sent to `particles` only
    // (--foreground: without it timeout signals its process group too, and when the two SIGINTs
    // do not merge the second is the "I mean it" that ends particles at once, leaving ffmpeg's
    // partial file: seen once in about 20 runs, exit 130 with nothing printed).
    const std::string scene = std::string(PARTICLES_SOURCE_DIR) + "/apps/scenes/default.toml";
    const Result r = shell("timeout --foreground --preserve-status -s INT 3 " + quote(kBinary) + " render " + quote(scene) +
                           " -o out.mp4 --every 200 --width 64 --height 48 --threads 1");
    EXPECT_EQ(r.status, 130) << r.all();
    const auto names = files();
    if (names == std::vector<std::string>{"scene.toml"}) {
        EXPECT_CONTAINS(r.err, "before the first frame; nothing written"); // a very slow machine
        return;
    }
    ASSERT_EQ(names, (std::vector<std::string>{"out.mp4", "scene.toml"})) << r.all();
    EXPECT_CONTAINS(r.err, "'out.mp4' holds them");
    const std::string p = probe(*this, "out.mp4");
    EXPECT_CONTAINS(p, "codec_name=h264");
    const auto at = p.find("nb_read_frames=");
    ASSERT_NE(at, std::string::npos) << p;
    const int frames = std::atoi(p.c_str() + at + 15);
    EXPECT_GE(frames, 1);
    EXPECT_LT(frames, 201);
}

TEST_F(RenderCli, BrokenInputsAndOutputs) {
    const Result missing = run("render --from missing.h5 -o out/");
    EXPECT_EQ(missing.status, 1) << missing.all();
    EXPECT_CONTAINS(missing.err, "missing.h5");
    EXPECT_CONTAINS(missing.err, "no such file");
    std::ofstream(m_dir / "text.h5") << "not a trajectory\n";
    const Result text = run("render --from text.h5 -o out/");
    EXPECT_EQ(text.status, 1) << text.all();
    EXPECT_CONTAINS(text.err, "not an HDF5 file");
    const Result folder = run("render scene.toml -o text.h5/sub/frames/");
    EXPECT_EQ(folder.status, 1) << folder.all();
    EXPECT_CONTAINS(folder.err, "is not a folder");
    const Result extension = run("render scene.toml -o out.avi");
    EXPECT_EQ(extension.status, 2) << extension.all();
    const Result nothing = run("render scene.toml");
    EXPECT_EQ(nothing.status, 2) << nothing.all();
    EXPECT_EQ(files(), (std::vector<std::string>{"scene.toml", "text.h5"}));
}

TEST_F(RenderCli, HelpListsRender) {
    const Result r = run("--help");
    EXPECT_EQ(r.status, 0);
    EXPECT_CONTAINS(r.out, "render");
    const Result sub = run("render --help");
    EXPECT_CONTAINS(sub.out, "--from");
    EXPECT_CONTAINS(sub.out, "--still");
}

} // namespace
} // namespace particles::test
