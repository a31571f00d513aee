// End-to-end: the `particles` binary run as a user runs it, checked against docs/design.md's contracts
// (command line, exit codes, messages naming file/line/key, trajectory layout, bit-for-bit
// resume). Every test works in its own temporary folder, removed afterwards.
//
// The scenes are small so the whole suite stays within seconds on two cores; the one scene taken
// from apps/scenes/ (default.toml, 4000 disks) runs only 200 steps.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "particles/h5md.hpp"
#include "particles/particles.hpp"

extern char** environ;

namespace particles::test {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = PARTICLES_BINARY;
const std::string kSourceDir = PARTICLES_SOURCE_DIR;
const std::string kDefaultScene = kSourceDir + "/apps/scenes/default.toml";

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'') out += "'\\''";
        else out += c;
    }
    return out + "'";
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << "cannot write " << path;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(contains(text, part)) << "lacks '" << (part) << "' in:\n" << (text)
#define EXPECT_LACKS(text, part) EXPECT_FALSE(contains(text, part)) << "has '" << (part) << "' in:\n" << (text)

/// 1-based line of the first occurrence of `needle`.
int lineOf(const std::string& text, const std::string& needle) {
    const std::size_t at = text.find(needle);
    return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

struct Result {
    int status = -1;      ///< exit status; -1 when it did not exit normally
    bool signaled = false;
    std::string out, err;
    std::string all() const { return "stdout:\n" + out + "\nstderr:\n" + err; }
};

bool hasTool(const char* path) { return ::access(path, X_OK) == 0; }

/// A fresh folder per test, removed afterwards (also when the test fails).
class Cli : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "particles-cli-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }

public:
    fs::path dir() const { return m_dir; }
    std::string path(const std::string& name) const { return (m_dir / name).string(); }

    /// Runs `particles ARGS` in `cwd` (default: the test folder); stdout and stderr apart.
    Result run(const std::string& args, const std::string& cwd = "") const {
        const std::string out = path(".stdout"), err = path(".stderr");
        const std::string command = "cd " + quote(cwd.empty() ? m_dir.string() : cwd) + " && " + quote(kBinary) + " " +
                                    args + " > " + quote(out) + " 2> " + quote(err) + " < /dev/null";
        const int raw = std::system(command.c_str());
        Result r;
        if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
        // A signal inside the child shows as the shell's 128 + n (the shell runs it last).
        r.signaled = raw == -1 || WIFSIGNALED(raw) || (r.status > 128 && r.status < 160);
        r.out = readText(out);
        r.err = readText(err);
        return r;
    }

    std::string scene(const std::string& name, const std::string& toml) const {
        writeText(m_dir / name, toml);
        return path(name);
    }

private:
    fs::path m_dir;
};

/// A small, fast scene with contacts, walls and gravity: two blocks of disks thrown at each other.
std::string smallScene(int count_each = 250) {
    return R"([world]
size = [60.0, 40.0]

[time]
dt = "auto"
steps = 1000
precision = "float32"

[[particles]]
count = )" + std::to_string(count_each) + R"(
radius = [0.5, 0.7]
spawn = "hex"
region = [0.0, 0.0, 29.5, 40.0]
velocity = [15.0, 0.0]
seed = 2

[[particles]]
count = )" + std::to_string(count_each) + R"(
radius = [0.5, 0.7]
spawn = "hex"
region = [30.5, 0.0, 60.0, 40.0]
velocity = [-15.0, 0.0]
seed = 3

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
)";
}

void expectSameCheckpoint(const Checkpoint& a, const Checkpoint& b) {
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.dt, b.dt);
    EXPECT_EQ(a.precision_bits, b.precision_bits);
    EXPECT_TRUE(a.id == b.id) << "checkpoint id differs";
    EXPECT_TRUE(a.x == b.x) << "checkpoint x differs";
    EXPECT_TRUE(a.y == b.y) << "checkpoint y differs";
    EXPECT_TRUE(a.dx == b.dx) << "checkpoint dx differs";
    EXPECT_TRUE(a.dy == b.dy) << "checkpoint dy differs";
    EXPECT_TRUE(a.ax == b.ax) << "checkpoint ax differs";
    EXPECT_TRUE(a.ay == b.ay) << "checkpoint ay differs";
    EXPECT_TRUE(a.radius == b.radius) << "checkpoint radius differs";
    EXPECT_TRUE(a.inv_mass == b.inv_mass) << "checkpoint inv_mass differs";
    EXPECT_TRUE(a.omega == b.omega) << "checkpoint omega differs";
    EXPECT_TRUE(a.torque == b.torque) << "checkpoint torque differs";
    EXPECT_TRUE(a.wall_slip == b.wall_slip) << "checkpoint wall_slip differs";
    EXPECT_TRUE(a.contact_a == b.contact_a && a.contact_b == b.contact_b) << "checkpoint contacts differ";
    EXPECT_TRUE(a.contact_slip == b.contact_slip) << "checkpoint contact_slip differs";
    EXPECT_TRUE(a.contact_roll == b.contact_roll) << "checkpoint contact_roll differs";
    EXPECT_TRUE(a.wall_roll == b.wall_roll) << "checkpoint wall_roll differs";
    EXPECT_TRUE(a.segment_roll == b.segment_roll) << "checkpoint segment_roll differs";
    EXPECT_TRUE(a.segment_key == b.segment_key && a.segment_slip == b.segment_slip) << "checkpoint segment slips differ";
}

void expectSameLastFrame(const std::string& a_path, const std::string& b_path) {
    const LoadedFrame a = readLastFrame(a_path), b = readLastFrame(b_path);
    ASSERT_FALSE(a.position.empty());
    EXPECT_TRUE(a.position == b.position) << "last positions differ";
    EXPECT_TRUE(a.velocity == b.velocity) << "last velocities differ";
    EXPECT_TRUE(a.radius == b.radius);
    EXPECT_TRUE(a.mass == b.mass);
}

/// Frames in /particles/all/position/value, from h5ls ("{7/Inf, 500, 2}"); -1 without h5ls.
long frameCount(const std::string& file) {
    if (!hasTool("/usr/bin/h5ls")) return -1;
    const std::string command = "/usr/bin/h5ls " + quote(file + "/particles/all/position/value") + " 2>&1";
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) return -1;
    std::string text;
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
    ::pclose(pipe);
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(R"(\{(\d+)/)"))) return -2;
    return std::stol(m[1]);
}

std::string shell(const std::string& command) {
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (pipe == nullptr) return {};
    std::string text;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
    ::pclose(pipe);
    return text;
}

// --- run: the default scene ---------------------------------------------------------------------

TEST_F(Cli, DefaultSceneRunsToItsEndWithoutAWarning) {
    // Issue 13: a newcomer's first run does not warn. The whole run (40,000 steps): the collapse's
    // deepest impact overlaps 7.4 % of a radius, below the 10 % of contacts.overlap_warning.
    const Result r = run("run " + quote(kDefaultScene) + " -o X.h5");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_LACKS(r.all(), "warning");
    EXPECT_CONTAINS(r.out, "40000 steps");
}

TEST_F(Cli, RunDefaultSceneWritesSummaryAndH5mdLayout) {
    const Result r = run("run " + quote(kDefaultScene) + " --steps 200 -o X.h5");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_FALSE(r.signaled);
    EXPECT_CONTAINS(r.out, "particle-steps/s");
    EXPECT_CONTAINS(r.out, "4000 particles");
    for (const char* phase : {"phase", "grid/sort", "contacts", "walls", "integrate", "output"})
        EXPECT_CONTAINS(r.out, phase);
    ASSERT_TRUE(fs::exists(path("X.h5")));
    // -o wins over the scene's output.trajectory ("default.h5"): no stray file.
    EXPECT_FALSE(fs::exists(path("default.h5")));

    if (hasTool("/usr/bin/h5ls")) {
        const std::string listing = shell("/usr/bin/h5ls -r " + quote(path("X.h5")));
        for (const char* object :
             {"/h5md ", "/h5md/author ", "/h5md/creator ", "/particles/all/box ", "/particles/all/box/edges ",
              "/particles/all/position/step ", "/particles/all/position/time ", "/particles/all/position/value ",
              "/particles/all/velocity/step ", "/particles/all/velocity/time ", "/particles/all/velocity/value ",
              "/particles/all/id ", "/particles/all/radius ", "/particles/all/mass ",
              "/observables/kinetic_energy/value ", "/observables/potential_energy/value ",
              "/observables/total_energy/value ", "/observables/max_overlap/value ",
              "/observables/contact_count/value ", "/observables/contact_count/step ", "/parameters ",
              "/parameters/scene "})
            EXPECT_CONTAINS(listing, object);
        // [frames, N, 2], extendable along frames; frames at 0 and 200 (every = 500 in the scene).
        EXPECT_CONTAINS(listing, "/particles/all/position/value Dataset {2/Inf, 4000, 2}");
        for (const char* name : {"id", "radius", "mass"})
            EXPECT_TRUE(std::regex_search(listing, std::regex(std::string("/particles/all/") + name + R"(\s+Dataset \{4000\})")))
                << name << " is not a fixed [N] dataset:\n" << listing;
    }
    if (hasTool("/usr/bin/h5dump")) {
        const std::string header = shell("/usr/bin/h5dump -A -H " + quote(path("X.h5")));
        for (const char* attribute : {"ATTRIBUTE \"version\"", "ATTRIBUTE \"name\"", "ATTRIBUTE \"dimension\"",
                                      "ATTRIBUTE \"boundary\""})
            EXPECT_CONTAINS(header, attribute);
        EXPECT_CONTAINS(header, "\"particles\"");
    }

    const LoadedFrame frame = readLastFrame(path("X.h5"));
    EXPECT_EQ(frame.position.size(), 2u * 4000);
    EXPECT_EQ(frame.velocity.size(), 2u * 4000);
    EXPECT_EQ(frame.radius.size(), 4000u);
    EXPECT_EQ(frame.mass.size(), 4000u);
    const ResumeData resume = readResumeData(path("X.h5"));
    EXPECT_EQ(resume.checkpoint.step, 200);
    EXPECT_EQ(resume.checkpoint.id.size(), 4000u);
    EXPECT_EQ(resume.checkpoint.x.size(), 4000u);
    EXPECT_EQ(resume.parameters.box[0], 400.0);
    EXPECT_EQ(resume.parameters.box[1], 105.0);
    EXPECT_CONTAINS(resume.parameters.scene_toml, "[contacts]");
    // The default extrapolated dashpot velocity: the checkpoint carries what --resume needs.
    EXPECT_EQ(resume.checkpoint.dashpot_dx.size(), 4000u);
    EXPECT_EQ(resume.checkpoint.dashpot_dy.size(), 4000u);
    for (double v : frame.position) ASSERT_TRUE(std::isfinite(v));
}

// --- bad input ----------------------------------------------------------------------------------

/// A valid scene; each bad case replaces one line.
const char* kGoodScene = R"([world]
size = [50.0, 50.0]

[time]
dt = "auto"

[[particles]]
count = 100
radius = 0.5
spawn = "hex"

[contacts]
stiffness = 1e4
damping = 1.0

[output]
trajectory = "from_scene.h5"
)";

std::string replaceLine(const std::string& text, const std::string& line, const std::string& with) {
    const std::size_t at = text.find(line);
    if (at == std::string::npos) return text + "\n# replaceLine: '" + line + "' not found\n";
    return text.substr(0, at) + with + text.substr(at + line.size());
}

struct BadCase {
    const char* name;
    const char* line;        ///< line(s) of kGoodScene replaced
    const char* with;        ///< its replacement
    const char* key;         ///< expected in the message ("" when there is none)
    const char* message;     ///< expected in the message
    const char* located_at;  ///< text of the line the message must name (default: `with`)
};

TEST_F(Cli, GoodSceneOfTheBadInputTableRuns) {
    // Guards the table below: with no line replaced, the scene runs and writes its output.
    const std::string file = scene("good.toml", kGoodScene);
    const Result r = run("run " + quote(file) + " --steps 5 -o out.h5 -q");
    EXPECT_EQ(r.status, 0) << r.all();
    EXPECT_TRUE(fs::exists(path("out.h5")));
}

TEST_F(Cli, BadScenesExitTwoNamingFileLineAndKeyAndWriteNothing) {
    const BadCase cases[] = {
        {"toml syntax", "stiffness = 1e4", "stiffness = = 1e4", "", "TOML syntax error", nullptr},
        {"unknown key", "stiffness = 1e4", "stifness = 1e4", "contacts.stifness", "did you mean 'stiffness'", nullptr},
        {"unknown table", "[contacts]", "[contact]", "contact", "did you mean 'contacts'", nullptr},
        {"wrong type", "count = 100", "count = \"many\"", "particles[0].count", "expected an integer", nullptr},
        {"wrong choice", "spawn = \"hex\"", "spawn = \"hexx\"", "particles[0].spawn", "did you mean \"hex\"", nullptr},
        {"negative radius", "radius = 0.5", "radius = -0.5", "particles[0].radius", "must be > 0", nullptr},
        {"zero-size world", "size = [50.0, 50.0]", "size = [0.0, 50.0]", "world.size", "must be > 0", nullptr},
        {"do not fit", "count = 100", "count = 100000", "particles[0]", "do not fit", "[[particles]]"},
        {"nan", "stiffness = 1e4", "stiffness = nan", "contacts.stiffness", "finite", nullptr},
        {"inf", "damping = 1.0", "damping = inf", "contacts.damping", "finite", nullptr},
        {"dt above the stable limit", "dt = \"auto\"", "dt = 0.05", "time.dt", "stable limit", nullptr},
        {"missing spawn file", "count = 100\nradius = 0.5\nspawn = \"hex\"", "spawn = \"file\"\nfile = \"nope.h5\"",
         "particles[0].file", "nope.h5", "[[particles]]"},
        {"zero-length segment", "[contacts]", "[[segments]]\nfrom = [1.0, 1.0]\nto = [1.0, 1.0]\n[contacts]",
         "segments[0].to", "zero length", "to = [1.0, 1.0]"},
        {"nan segment", "[contacts]", "[[segments]]\nfrom = [nan, 1.0]\nto = [9.0, 1.0]\n[contacts]",
         "segments[0].from[0]", "finite", "from = [nan, 1.0]"},
        {"segment outside the world", "[contacts]", "[[segments]]\nfrom = [1.0, 1.0]\nto = [80.0, 1.0]\n[contacts]",
         "segments[0].to", "outside the world", "to = [80.0, 1.0]"},
    };
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string toml = replaceLine(kGoodScene, c.line, c.with);
        const std::string file = scene("bad.toml", toml);
        const Result r = run("run " + quote(file) + " --steps 5 -o out.h5");
        EXPECT_EQ(r.status, 2) << r.all();
        EXPECT_FALSE(r.signaled);
        const int line = lineOf(toml, c.located_at ? c.located_at : c.with);
        ASSERT_GT(line, 0);
        EXPECT_CONTAINS(r.err, file + ":" + std::to_string(line) + ":");
        if (*c.key) {
            EXPECT_CONTAINS(r.err, c.key);
        }
        EXPECT_CONTAINS(r.err, c.message);
        EXPECT_FALSE(fs::exists(path("out.h5"))) << "a failed run left its -o file";
        EXPECT_FALSE(fs::exists(path("from_scene.h5"))) << "a failed run created the scene's trajectory";
        // info refuses the same scenes the same way.
        const Result i = run("info " + quote(file));
        EXPECT_EQ(i.status, 2) << i.all();
        EXPECT_CONTAINS(i.err, file + ":" + std::to_string(line) + ":");
    }
}

TEST_F(Cli, AFailedRunLeavesAnExistingOutputFileAlone) {
    writeText(dir() / "out.h5", "not touched");
    const std::string file = scene("bad.toml", replaceLine(kGoodScene, "radius = 0.5", "radius = -0.5"));
    EXPECT_EQ(run("run " + quote(file) + " -o out.h5").status, 2);
    EXPECT_EQ(run("run " + quote(scene("good.toml", kGoodScene)) + " -o out.h5 --backend nope").status, 2);
    EXPECT_EQ(readText(dir() / "out.h5"), "not touched");
}

TEST_F(Cli, DtAboveTheLimitNamesTheLimitAndForceRunsWithAWarning) {
    const std::string toml = replaceLine(kGoodScene, "dt = \"auto\"", "dt = 0.05");
    const std::string file = scene("fast.toml", toml);
    const Result r = run("run " + quote(file) + " --steps 5 -o out.h5");
    ASSERT_EQ(r.status, 2) << r.all();
    EXPECT_CONTAINS(r.err, "time.dt");
    EXPECT_CONTAINS(r.err, "stable limit");
    EXPECT_CONTAINS(r.err, "--force");
    EXPECT_CONTAINS(r.err, "auto");
    // The limit itself, as a number in seconds: "above the stable limit 0.00… s".
    EXPECT_TRUE(std::regex_search(r.err, std::regex(R"(stable limit [0-9.e+-]+ s)"))) << r.err;
    EXPECT_FALSE(fs::exists(path("out.h5")));

    // The disks stand still apart from each other: nothing goes unstable in 5 steps.
    const Result forced = run("run " + quote(file) + " --steps 5 -o out.h5 --force");
    EXPECT_EQ(forced.status, 0) << forced.all();
    EXPECT_CONTAINS(forced.err, "warning");
    EXPECT_CONTAINS(forced.err, "stable limit");
    EXPECT_TRUE(fs::exists(path("out.h5")));
}

TEST_F(Cli, SetOverrideErrorsNameTheOverride) {
    const std::string file = scene("good.toml", kGoodScene);
    const Result r = run("run " + quote(file) + " --set contacts.stiffness=-1 -o out.h5");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_CONTAINS(r.err, "contacts.stiffness");
    EXPECT_CONTAINS(r.err, "--set");
    EXPECT_FALSE(fs::exists(path("out.h5")));
}

TEST_F(Cli, BadUsageExitsTwoAndWritesNothing) {
    const std::string file = scene("good.toml", kGoodScene);
    struct Usage {
        std::string args, expected;
    };
    const Usage usages[] = {
        {"run " + quote(file) + " --steps 5 -o out.h5 --bogus", "--bogus"},
        {"run " + quote(file) + " --steps 5 -o out.h5 --backend nope", "nope"},
        {"run " + quote(file) + " --steps 5 -o out.h5 --every 0", "--every"},
        {"run " + quote(file) + " --steps 5 -o out.h5 --threads -1", "threads"},
        {"run " + quote(file) + " --steps -5 -o out.h5", "steps"},
        {"run " + quote(file) + " --steps 5 -o out.h5 --backend serial --threads 3", "serial"},
        {"run -o out.h5", "SCENE"},
        {"frobnicate " + quote(file), "subcommand"},
        {"", ""},
    };
    for (const Usage& u : usages) {
        SCOPED_TRACE(u.args);
        const Result r = run(u.args);
        EXPECT_EQ(r.status, 2) << r.all();
        EXPECT_FALSE(r.signaled);
        EXPECT_CONTAINS(r.out + r.err, u.expected);
        EXPECT_FALSE(fs::exists(path("out.h5")));
        EXPECT_FALSE(fs::exists(path("from_scene.h5")));
    }
}

TEST_F(Cli, MissingSceneFileIsAnErrorNamingIt) {
    const Result r = run("run " + quote(path("absent.toml")) + " -o out.h5");
    EXPECT_TRUE(r.status == 1 || r.status == 2) << r.all();
    EXPECT_CONTAINS(r.err, "absent.toml");
    EXPECT_FALSE(fs::exists(path("out.h5")));
}

// --- unstable -----------------------------------------------------------------------------------

const char* kUnstableScene = R"([world]
size = [40.0, 40.0]

[time]
dt = 0.05

[[particles]]
count = 200
radius = 0.5
spawn = "hex"
spacing = 1.05
velocity = [0.0, -5.0]

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4

[walls]
stiffness = 1e4
)";

void checkUnstableRun(const Result& r, const std::string& trajectory) {
    EXPECT_EQ(r.status, 3) << r.all();
    EXPECT_FALSE(r.signaled);
    EXPECT_CONTAINS(r.err, "particle ");
    EXPECT_CONTAINS(r.err, "step ");
    EXPECT_CONTAINS(r.err, "likely cause");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex(R"(particle (\d+) .* at step (\d+))"))) << r.err;
    const long bad_step = std::stol(m[2]);
    EXPECT_GE(bad_step, 1);

    // The file ends with the last good state: the step before the failure, finite, inside.
    ASSERT_TRUE(fs::exists(trajectory));
    const LoadedFrame frame = readLastFrame(trajectory);
    ASSERT_FALSE(frame.position.empty());
    int bad = 0;
    for (std::size_t k = 0; k < frame.position.size(); ++k) {
        const double v = frame.position[k];
        if (!std::isfinite(v) || v < 0.0 || v > 40.0) ++bad;
    }
    for (double v : frame.velocity)
        if (!std::isfinite(v)) ++bad;
    EXPECT_EQ(bad, 0) << "the last frame holds non-finite or escaped values";
    const ResumeData resume = readResumeData(trajectory);
    EXPECT_EQ(resume.checkpoint.step, bad_step - 1);
}

TEST_F(Cli, UnstableRunExitsThreeNamingParticleStepAndCause) {
    const std::string file = scene("unstable.toml", kUnstableScene);
    for (const char* every : {"1", "7"}) {
        SCOPED_TRACE(std::string("--every ") + every);
        const std::string out = path(std::string("U") + every + ".h5");
        const Result r = run("run " + quote(file) + " --force --steps 5000 --every " + every + " -o " + quote(out));
        checkUnstableRun(r, out);
        EXPECT_CONTAINS(r.err, "last good frame");
    }
}

TEST_F(Cli, UnstableRunWithoutOutputStillExitsThree) {
    std::string toml = kUnstableScene;
    const std::string file = scene("unstable.toml", toml);
    const Result r = run("run " + quote(file) + " --force --steps 5000");
    EXPECT_EQ(r.status, 3) << r.all();
    EXPECT_CONTAINS(r.err, "likely cause");
}

// --- resume -------------------------------------------------------------------------------------

std::string parallelBackend() {
    for (const auto& name : availableBackends())
        if (name != "serial") return name;
    return "serial";
}

void checkResumeContinuesBitForBit(const Cli& cli, const std::string& file, const std::string& set) {
    auto path = [&cli](const std::string& name) { return cli.path(name); };
    // A on one backend, B and its continuation on others: the contract holds across them too.
    const Result a = cli.run("run " + quote(file) + set + " --steps 600 --every 100 -o A.h5 --backend serial");
    ASSERT_EQ(a.status, 0) << a.all();
    const std::string threads = parallelBackend() == "serial" ? "" : " --threads 2";
    const Result b = cli.run("run " + quote(file) + set + " --steps 300 --every 100 -o B.h5 --backend " +
                             parallelBackend() + threads + " -q");
    ASSERT_EQ(b.status, 0) << b.all();
    EXPECT_EQ(readResumeData(path("B.h5")).checkpoint.step, 300);
    const Result c = cli.run("run --resume B.h5 --steps 600 -q");
    ASSERT_EQ(c.status, 0) << c.all();

    expectSameLastFrame(path("A.h5"), path("B.h5"));
    const ResumeData ra = readResumeData(path("A.h5")), rb = readResumeData(path("B.h5"));
    EXPECT_EQ(ra.checkpoint.step, 600);
    expectSameCheckpoint(ra.checkpoint, rb.checkpoint);
    // Frames 0, 100, …, 600 in both, and the same values in every frame.
    EXPECT_EQ(frameCount(path("A.h5")), frameCount(path("B.h5")));
    if (hasTool("/usr/bin/h5ls")) {
        EXPECT_EQ(frameCount(path("A.h5")), 7);
    }
    if (hasTool("/usr/bin/h5dump")) {
        for (const char* dataset : {"/particles/all/position/value", "/particles/all/velocity/value",
                                    "/particles/all/position/step", "/observables/total_energy/value",
                                    "/particles/all/present/value", "/observables/outflow/value"}) {
            SCOPED_TRACE(dataset);
            const std::string options = std::string(" -m %.17g -d ") + dataset + " ";
            std::string da = shell("/usr/bin/h5dump" + options + quote(path("A.h5")));
            std::string db = shell("/usr/bin/h5dump" + options + quote(path("B.h5")));
            da = da.substr(da.find('\n') + 1); // the first line names the file
            db = db.substr(db.find('\n') + 1);
            EXPECT_TRUE(da == db) << "the stored history differs";
        }
    }
    // The blocks really collided: this is not a trivially reproducible free flight.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(a.out, m, std::regex(R"((\d+) contacts)"))) << a.out;
    EXPECT_GT(std::stol(m[1]), 100) << a.out;
}

TEST_F(Cli, ResumeContinuesBitForBit) {
    checkResumeContinuesBitForBit(*this, scene("small.toml", smallScene()), "");
}

TEST_F(Cli, ResumeContinuesBitForBitInFloat64) {
    const std::string file = scene("small.toml", smallScene());
    checkResumeContinuesBitForBit(*this, file, " --set time.precision=float64");
    EXPECT_EQ(readResumeData(path("B.h5")).checkpoint.precision_bits, 64);
}

TEST_F(Cli, ResumeWithFrictionContinuesBitForBit) {
    // ω, torques, the walls' slips and the contacts' slips go through the file's checkpoint
    // (io/checkpoint_friction.hpp): without any of them the resumed run would part from A.
    const std::string file = scene("small.toml", smallScene());
    checkResumeContinuesBitForBit(*this, file, " --set contacts.friction=0.5 --set walls.friction=0.3");
    const Checkpoint c = readResumeData(path("B.h5")).checkpoint;
    EXPECT_EQ(c.omega.size(), c.id.size());
    EXPECT_EQ(c.wall_slip.size(), 4 * c.id.size());
    EXPECT_GT(c.contact_a.size(), 100u);
}

/// A packed block dropped onto a tilted segment floor (frictionless: the tests set the keys).
std::string inclineScene() {
    return R"([world]
size = [30.0, 20.0]

[[particles]]
count = 200
radius = [0.4, 0.5]
spawn = "hex"
spacing = 0.95
region = [2.0, 2.0, 28.0, 10.0]
velocity = [0.0, -5.0]
seed = 4

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0

[[segments]]
from = [0.0, 1.0]
to = [30.0, 1.5]
stiffness = 1e4
damping = 2.0
)";
}

TEST_F(Cli, ResumeOfTheFrictionalInclineContinuesBitForBit) {
    // A packed block dropped onto a tilted segment floor, with friction on the disks, the box
    // walls and the segment: the segment slips (segment_key, segment_slip) go through the file's
    // checkpoint too.
    const std::string file = scene("incline.toml", inclineScene());
    checkResumeContinuesBitForBit(*this, file,
                                  " --set contacts.friction=0.5 --set walls.friction=0.5 --set segments[0].friction=0.5");
    const Checkpoint c = readResumeData(path("B.h5")).checkpoint;
    EXPECT_EQ(c.segment_key.size(), 4 * c.id.size());
    EXPECT_NE(std::count_if(c.segment_key.begin(), c.segment_key.end(), [](double k) { return k == 1.0; }), 0);
    EXPECT_TRUE(c.contact_roll.empty() && c.wall_roll.empty() && c.segment_roll.empty()); // no rolling resistance
}

TEST_F(Cli, ResumeWithRollingResistanceContinuesBitForBit) {
    // The same with rolling_friction everywhere: the rolling displacements (contact_roll,
    // wall_roll, segment_roll) go through the file's checkpoint beside the slips.
    const std::string file = scene("incline.toml", inclineScene());
    checkResumeContinuesBitForBit(*this, file,
                                  " --set contacts.friction=0.5 --set walls.friction=0.5 --set segments[0].friction=0.5"
                                  " --set contacts.rolling_friction=0.1 --set walls.rolling_friction=0.1"
                                  " --set segments[0].rolling_friction=0.1");
    const Checkpoint c = readResumeData(path("B.h5")).checkpoint;
    EXPECT_EQ(c.contact_roll.size(), c.contact_a.size());
    EXPECT_NE(std::count_if(c.contact_roll.begin(), c.contact_roll.end(), [](double x) { return x != 0.0; }), 0);
    EXPECT_EQ(c.wall_roll.size(), 4 * c.id.size());
    EXPECT_NE(std::count_if(c.segment_roll.begin(), c.segment_roll.end(), [](double x) { return x != 0.0; }), 0);
}

// `run SCENE --resume FILE` is accepted when SCENE is the scene stored in FILE: run_command.cpp
// compares the physics of the two (comments, output and render settings left out, so a first run
// with --every K resumes with its scene) and refuses a different one.
TEST_F(Cli, ResumeWithTheSameSceneFileIsAccepted) {
    const std::string file = scene("small.toml", smallScene(50));
    ASSERT_EQ(run("run " + quote(file) + " --steps 100 -o B.h5 -q").status, 0);
    const Result r = run("run " + quote(file) + " --resume B.h5 --steps 200 -q");
    EXPECT_EQ(r.status, 0) << r.all();
    // A different scene is refused, and says why.
    const std::string other = scene("other.toml", smallScene(60));
    const Result o = run("run " + quote(other) + " --resume B.h5 --steps 200 -q");
    EXPECT_EQ(o.status, 2) << o.all();
    EXPECT_CONTAINS(o.err, "differs");
}

TEST_F(Cli, ResumeWithTheSameSceneAndEveryIsAccepted) {
    const std::string file = scene("small.toml", smallScene(50));
    ASSERT_EQ(run("run " + quote(file) + " --steps 100 --every 50 -o B.h5 -q").status, 0);
    const Result r = run("run " + quote(file) + " --resume B.h5 --steps 200 --every 50 -q");
    EXPECT_EQ(r.status, 0) << r.all();
}

TEST_F(Cli, ResumeRejectsChangesAndGoingBackwards) {
    const std::string file = scene("small.toml", smallScene(50));
    ASSERT_EQ(run("run " + quote(file) + " --steps 100 --every 50 -o B.h5 -q").status, 0);
    const Result back = run("run --resume B.h5 --steps 50 -q");
    EXPECT_EQ(back.status, 2) << back.all();
    EXPECT_CONTAINS(back.err, "already at step 100");
    const Result set = run("run --resume B.h5 --steps 200 --set contacts.stiffness=2e4 -q");
    EXPECT_EQ(set.status, 2) << set.all();
    EXPECT_CONTAINS(set.err, "--set");
    EXPECT_EQ(readResumeData(path("B.h5")).checkpoint.step, 100) << "a refused resume changed the file";
    const Result missing = run("run --resume nope.h5 --steps 200 -q");
    EXPECT_NE(missing.status, 0);
    EXPECT_FALSE(missing.signaled);
    EXPECT_CONTAINS(missing.err, "nope.h5");
}

/// Starts `particles ARGS…` in the background (stdout/stderr to files); returns its pid.
pid_t spawnBackground(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(kBinary.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, kBinary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? pid : -1;
}

// SIGKILL at an arbitrary moment: the file reads back up to its last complete frame, with a
// checkpoint of a complete step (h5md_writer.cpp: two checkpoint slots, committed after they are
// flushed; a frame count written after each frame), and the resumed run ends bit for bit where a
// straight run ends. Once failed about one run in four: the checkpoint was overwritten in place
// (a kill in between mixed two steps), and a kill between two flushes could leave the file
// unreadable ("HDF5: addr overflow … eoa").
void killAfter(const Cli& cli, const std::vector<std::string>& args, std::chrono::milliseconds delay,
               const std::string& tag, const std::string& created = "");

TEST_F(Cli, ResumeAfterSigkillContinuesBitForBit) {
    const std::string file = scene("small.toml", smallScene(150));
    const std::string killed = path("K.h5");
    // A second after the file appears: on a loaded machine the start alone may take longer.
    killAfter(*this, {"run", file, "--steps", "100000000", "--every", "50", "-o", killed}, std::chrono::milliseconds(1000),
              "K", killed);
    if (HasFatalFailure()) return;

    // Readable up to its last frame, with a checkpoint at a frame step.
    const ResumeData at_kill = readResumeData(killed);
    const std::int64_t k = at_kill.checkpoint.step;
    EXPECT_EQ(k % 50, 0);
    const LoadedFrame frame = readLastFrame(killed);
    EXPECT_EQ(frame.position.size(), 2u * 300);
    const std::int64_t target = (k / 50 + 4) * 50;

    const Result resumed = run("run --resume K.h5 --steps " + std::to_string(target) + " -q");
    ASSERT_EQ(resumed.status, 0) << resumed.all();
    const Result straight = run("run " + quote(file) + " --steps " + std::to_string(target) + " --every 50 -o S.h5 -q");
    ASSERT_EQ(straight.status, 0) << straight.all();

    expectSameLastFrame(path("S.h5"), killed);
    const ResumeData rs = readResumeData(path("S.h5")), rk = readResumeData(killed);
    EXPECT_EQ(rs.checkpoint.step, target);
    expectSameCheckpoint(rs.checkpoint, rk.checkpoint);
    // Any frame written after the checkpoint by the killed run is dropped: one frame per 50 steps.
    if (hasTool("/usr/bin/h5ls")) {
        EXPECT_EQ(frameCount(killed), target / 50 + 1);
        EXPECT_EQ(frameCount(path("S.h5")), target / 50 + 1);
    }
}

/// Runs `particles ARGS…` in the background and kills it with SIGKILL `delay` after it started,
/// or after it created `created` when one is named (a loaded machine may take long to get
/// there); fails the test if it ended by itself. Its stdout and stderr go to TAG.out and TAG.err.
void killAfter(const Cli& cli, const std::vector<std::string>& args, std::chrono::milliseconds delay,
               const std::string& tag, const std::string& created) {
    const pid_t pid = spawnBackground(args, cli.path(tag + ".out"), cli.path(tag + ".err"));
    ASSERT_GT(pid, 0);
    auto running = [pid] { // without reaping it
        siginfo_t info{};
        return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
    };
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!created.empty() && !fs::exists(created) && running() && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(delay);
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == 0) {
        ASSERT_EQ(::kill(pid, SIGKILL), 0);
    }
    ASSERT_EQ(done == 0 ? ::waitpid(pid, &status, 0) : done, pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the background run ended by itself (status " << status << "):\n" << readText(cli.path(tag + ".err"));
}

/// One trial of the test below: a run killed after `first`, its resumption killed after `second`,
/// then resumed three frames on and compared with a straight run.
void checkKilledTwiceResumesBitForBit(const Cli& cli, const std::string& scene_file, std::int64_t every,
                                      std::chrono::milliseconds first, std::chrono::milliseconds second) {
    const std::string killed = cli.path("K.h5");
    std::error_code ignored;
    fs::remove(killed, ignored);
    killAfter(cli, {"run", scene_file, "--steps", "100000000", "--every", std::to_string(every), "-o", killed, "-q"},
              first, "K", killed);
    if (::testing::Test::HasFatalFailure()) return;
    const ResumeData at_kill = readResumeData(killed);
    EXPECT_EQ(at_kill.checkpoint.step % every, 0);
    EXPECT_EQ(readLastFrame(killed).position.size(), 2u * 300);

    killAfter(cli, {"run", "--resume", killed, "--steps", "100000000", "-q"}, second, "R");
    if (::testing::Test::HasFatalFailure()) return;
    const std::int64_t k = readResumeData(killed).checkpoint.step;
    EXPECT_EQ(k % every, 0);
    EXPECT_GE(k, at_kill.checkpoint.step);
    const std::int64_t target = k + 3 * every;
    const Result resumed = cli.run("run --resume K.h5 --steps " + std::to_string(target) + " -q");
    ASSERT_EQ(resumed.status, 0) << resumed.all();
    const Result straight =
        cli.run("run " + quote(scene_file) + " --steps " + std::to_string(target) + " --every 1000000000 -o S.h5 -q");
    ASSERT_EQ(straight.status, 0) << straight.all();
    expectSameLastFrame(cli.path("S.h5"), killed);
    expectSameCheckpoint(readResumeData(cli.path("S.h5")).checkpoint, readResumeData(killed).checkpoint);
    if (hasTool("/usr/bin/h5ls")) {
        EXPECT_EQ(frameCount(killed), target / every + 1);
    }
}

// The same, again and again at random moments, and the resumed run killed once more before it is
// resumed to the end: 300 disks and a frame every 20 steps, so that the run spends about half its
// time writing and the kills land in steps, frames, flushes and checkpoints alike. The straight
// run writes no frames in between (the state does not depend on when frames are written), which
// keeps it short. The delays are random; a failure names the seed and the delays.
TEST_F(Cli, ResumeAfterRandomSigkillsContinuesBitForBit) {
    const std::string file = scene("small.toml", smallScene(150));
    const unsigned seed = std::random_device{}();
    std::mt19937 random(seed);
    std::uniform_int_distribution<int> delay_ms(100, 600);
    constexpr int kTrials = 12;
    for (int trial = 0; trial < kTrials && !HasFailure(); ++trial) {
        const int first = delay_ms(random), second = delay_ms(random);
        SCOPED_TRACE("seed " + std::to_string(seed) + ", trial " + std::to_string(trial) + ": killed after " +
                     std::to_string(first) + " ms, its resumption after " + std::to_string(second) + " ms");
        try { // an IoError from a reader fails this trial, under its trace
            checkKilledTwiceResumesBitForBit(*this, file, 20, std::chrono::milliseconds(first),
                                             std::chrono::milliseconds(second));
        } catch (const std::exception& error) {
            ADD_FAILURE() << error.what();
        }
    }
}

TEST_F(Cli, StopBySigtermLeavesAResumableFile) {
    // SIGTERM (and SIGINT) end the run cleanly at the next block: exit 128 + 15, a final frame
    // and checkpoint at that step, and a hint how to continue.
    const std::string file = scene("small.toml", smallScene(150));
    const std::string stopped = path("T.h5");
    const pid_t pid = spawnBackground({"run", file, "--steps", "100000000", "--every", "50", "-o", stopped},
                                      path("T.out"), path("T.err"));
    ASSERT_GT(pid, 0);
    // The stop handlers are installed once the first frame and checkpoint are written: wait for
    // them (a fixed delay lost the race on a loaded machine and killed the run during start-up).
    for (int tries = 0; tries < 400; ++tries) {
        try {
            if (readResumeData(stopped).checkpoint.step >= 0) break;
        } catch (const std::exception&) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ASSERT_EQ(::waitpid(pid, nullptr, WNOHANG), 0) << "the background run ended by itself:\n" << readText(path("T.err"));
    ASSERT_EQ(::kill(pid, SIGTERM), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal instead of exiting";
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
    const std::string err = readText(path("T.err"));
    EXPECT_CONTAINS(err, "--resume");

    const std::int64_t k = readResumeData(stopped).checkpoint.step;
    const std::int64_t target = (k / 50 + 3) * 50;
    const Result resumed = run("run --resume T.h5 --steps " + std::to_string(target) + " -q");
    ASSERT_EQ(resumed.status, 0) << resumed.all();
    const Result straight = run("run " + quote(file) + " --steps " + std::to_string(target) + " --every 50 -o S.h5 -q");
    ASSERT_EQ(straight.status, 0) << straight.all();
    expectSameLastFrame(path("S.h5"), stopped);
    expectSameCheckpoint(readResumeData(path("S.h5")).checkpoint, readResumeData(stopped).checkpoint);
}

// --- spawn = "file" -----------------------------------------------------------------------------

TEST_F(Cli, SpawnFileReadsBackWhatRunWrote) {
    const std::string old_scene = scene("old.toml", smallScene(100));
    ASSERT_EQ(run("run " + quote(old_scene) + " --steps 150 --every 50 -o old.h5 -q").status, 0);
    // Relative to the scene's folder, not the working directory: run it from elsewhere.
    fs::create_directories(dir() / "sub");
    const std::string new_scene = scene("new.toml", R"([world]
size = [60.0, 40.0]

[time]
dt = "auto"
precision = "float32"

[[particles]]
spawn = "file"
file = "old.h5"

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
)");
    const Result r = run("run " + quote(new_scene) + " --steps 0 -o new.h5 -q", path("sub"));
    ASSERT_EQ(r.status, 0) << r.all();
    const LoadedFrame old_frame = readLastFrame(path("old.h5"));
    const LoadedFrame new_frame = readLastFrame(path("sub/new.h5"));
    ASSERT_EQ(new_frame.position.size(), 2u * 200);
    EXPECT_TRUE(new_frame.position == old_frame.position) << "step-0 positions differ from the old last frame";
    EXPECT_TRUE(new_frame.radius == old_frame.radius);
    EXPECT_TRUE(new_frame.mass == old_frame.mass);
    ASSERT_EQ(new_frame.velocity.size(), old_frame.velocity.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < old_frame.velocity.size(); ++k)
        worst = std::max(worst, std::abs(new_frame.velocity[k] - old_frame.velocity[k]) /
                                    std::max(1.0, std::abs(old_frame.velocity[k])));
    EXPECT_LT(worst, 1e-3) << "step-0 velocities should be the old file's";
    // And it runs on from there.
    EXPECT_EQ(run("run " + quote(new_scene) + " --steps 20 -o sub/more.h5 -q").status, 0);
}

// Issue 12, small scenes: fewer disks than --grain (default 4096) run on one thread, where two
// are slower, and compute the same bits; --grain 0 gives them the threads asked for.
TEST_F(Cli, SmallScenesRunOnOneThreadBelowTheGrainWithTheSameState) {
    const std::string file = scene("small.toml", smallScene());
    const Result grained = run("run " + quote(file) + " --steps 300 --backend " + parallelBackend() + " --threads 2");
    ASSERT_EQ(grained.status, 0) << grained.all();
    const Result threaded =
        run("run " + quote(file) + " --steps 300 --backend " + parallelBackend() + " --threads 2 --grain 0");
    ASSERT_EQ(threaded.status, 0) << threaded.all();
    if (parallelBackend() != "serial") {
        EXPECT_CONTAINS(grained.out, "x 2 threads (run on 1: fewer disks than --grain)");
    }
    EXPECT_EQ(threaded.out.find("run on 1"), std::string::npos) << threaded.out;
    std::smatch a, b;
    ASSERT_TRUE(std::regex_search(grained.out, a, std::regex("state hash: ([0-9a-f]+)")));
    ASSERT_TRUE(std::regex_search(threaded.out, b, std::regex("state hash: ([0-9a-f]+)")));
    EXPECT_EQ(a[1].str(), b[1].str());
}

/// smallScene() with an open floor: the bottom rows fall out of the world while the blocks collide.
std::string openFloorScene() {
    std::string text = smallScene();
    text.replace(text.find("size = [60.0, 40.0]\n"), 20, "size = [60.0, 40.0]\nopen = [\"bottom\"]\n");
    text += "sides = [\"left\", \"right\", \"top\"]\n";
    return text;
}

TEST_F(Cli, OpenSideRunCountsOutflowAndResumesBitForBit) {
    const std::string file = scene("open.toml", openFloorScene());
    checkResumeContinuesBitForBit(*this, file, "");
    const ResumeData resume = readResumeData(path("A.h5"));
    EXPECT_EQ(resume.checkpoint.total, 500);
    const auto present = static_cast<std::int64_t>(resume.checkpoint.id.size());
    EXPECT_GT(present, 0);
    EXPECT_LT(present, 500) << "no disk left through the open floor";
    // The summary counts them; the trajectory has the presence flags and the outflow series.
    const Result r = run("run " + quote(file) + " --steps 600 -o C.h5");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "outflow: " + std::to_string(500 - present) + " of 500 disks left through the open sides; " +
                               std::to_string(present) + " remain");
    if (hasTool("/usr/bin/h5dump")) {
        const std::string flags = shell("/usr/bin/h5dump -H -d /particles/all/present/value " + quote(path("C.h5")));
        EXPECT_CONTAINS(flags, "H5T_STD_U8LE");
        const std::string outflow = shell("/usr/bin/h5dump -d /observables/outflow/value " + quote(path("C.h5")));
        EXPECT_CONTAINS(outflow, std::to_string(500 - present)) << outflow;
    }
    // A file spawn of that trajectory takes the disks still present, and nothing else.
    const LoadedFrame last = readLastFrame(path("A.h5"));
    ASSERT_EQ(last.position.size(), 2u * static_cast<std::size_t>(present));
    for (double v : last.position) EXPECT_TRUE(std::isfinite(v));
    const std::string again = scene("again.toml", "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = 1e-3\n\n"
                                                  "[[particles]]\nspawn = \"file\"\nfile = \"A.h5\"\n");
    const Result i = run("info " + quote(again));
    ASSERT_EQ(i.status, 0) << i.all();
    EXPECT_CONTAINS(i.all(), std::to_string(present) + " particles");
    // The exports (docs/interop.md) list the disks present; the XDMF sidecar flags them.
    const Result data = run("export A.h5 --to lammps-data -o a.data");
    ASSERT_EQ(data.status, 0) << data.all();
    EXPECT_CONTAINS(readText(path("a.data")), "\n" + std::to_string(present) + " atoms\n");
    const Result dump = run("export A.h5 --to lammps-dump -o a.dump");
    ASSERT_EQ(dump.status, 0) << dump.all();
    const std::string dumped = readText(path("a.dump"));
    EXPECT_CONTAINS(dumped.substr(dumped.rfind("ITEM: NUMBER OF ATOMS")), "ITEM: NUMBER OF ATOMS\n" + std::to_string(present) + "\n");
    EXPECT_EQ(dumped.find("nan"), std::string::npos);
    const Result xmf = run("export A.h5 --to xdmf -o a.xmf");
    ASSERT_EQ(xmf.status, 0) << xmf.all();
    EXPECT_CONTAINS(readText(path("a.xmf")), "<Attribute Name=\"present\"");
    if (shell("/usr/bin/python3 -c 'import gsd.hoomd' && echo gsd-ok").find("gsd-ok") != std::string::npos) {
        const Result gsd = run("export A.h5 --to gsd -o a.gsd");
        ASSERT_EQ(gsd.status, 0) << gsd.all();
        const std::string last = shell("/usr/bin/python3 -c \"import gsd.hoomd; t = gsd.hoomd.open('" + path("a.gsd") +
                                       "', 'rb'); f = t[len(t) - 1]; print('N', f.particles.N, len(f.log['particles/id']))\"");
        EXPECT_CONTAINS(last, "N " + std::to_string(present) + " " + std::to_string(present));
    }
    // A file spawn reads the data file back: by its extension, or by `format` when it has none.
    fs::copy_file(path("a.data"), path("init.txt"));
    const std::string by_format = "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = 1e-3\n\n"
                                  "[[particles]]\nspawn = \"file\"\nfile = \"init.txt\"\n";
    const Result lammps = run("info " + quote(scene("by_format.toml", by_format + "format = \"lammps-data\"\n")));
    ASSERT_EQ(lammps.status, 0) << lammps.all();
    EXPECT_CONTAINS(lammps.all(), std::to_string(present) + " particles");
    const Result as_h5md = run("info " + quote(scene("no_format.toml", by_format)));
    EXPECT_EQ(as_h5md.status, 2) << as_h5md.all();
    EXPECT_CONTAINS(as_h5md.err, "init.txt");
}

// --- info ---------------------------------------------------------------------------------------

/// The lines of info's pipeline section, trimmed (without the '#' that makes them TOML comments).
std::vector<std::string> pipelineLines(const std::string& info) {
    std::vector<std::string> lines;
    const std::size_t at = info.find("# pipeline");
    if (at == std::string::npos) return lines;
    std::istringstream in(info.substr(at));
    std::string line;
    std::getline(in, line); // the heading
    while (std::getline(in, line) && line.rfind("#  ", 0) == 0) {
        const std::size_t first = line.find_first_not_of(" #");
        if (first == std::string::npos) break;
        lines.push_back(line.substr(first));
    }
    return lines;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST_F(Cli, InfoShowsPipelineAndTimeStep) {
    const Result r = run("info " + quote(kDefaultScene));
    ASSERT_EQ(r.status, 0) << r.all();
    const auto lines = pipelineLines(r.out);
    ASSERT_FALSE(lines.empty()) << r.out;
    auto has = [&](const char* stage) {
        return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return startsWith(l, stage); });
    };
    EXPECT_TRUE(has("integrate"));
    EXPECT_TRUE(has("grid"));
    EXPECT_TRUE(has("contacts"));
    EXPECT_TRUE(has("walls"));
    EXPECT_FALSE(has("drag"));
    EXPECT_FALSE(has("attractor"));
    EXPECT_CONTAINS(r.out, "dt ");
    EXPECT_CONTAINS(r.out, "steps per contact");
    EXPECT_CONTAINS(r.out, "4000 particles");
    EXPECT_FALSE(fs::exists(path("default.h5"))) << "info must not write the trajectory";
}

// Issue 14: `info S > resolved.toml; run resolved.toml` failed on the pipeline lines (not TOML)
// and the header came twice. Everything after the resolved scene is a comment now: the output
// runs as it is, and is a fixed point of info.
TEST_F(Cli, InfoOutputIsARunnableScene) {
    const Result info = run("info " + quote(kDefaultScene) + " --set particles.count=300 --set time.steps=40");
    ASSERT_EQ(info.status, 0) << info.all();
    writeText(dir() / "resolved.toml", info.out);
    EXPECT_GT(std::count(info.out.begin(), info.out.end(), '\n'), 40);
    EXPECT_EQ(lineOf(info.out, "resolved scene"), 1) << info.out;
    const std::size_t second = info.out.find("resolved scene", info.out.find("resolved scene") + 1);
    EXPECT_EQ(second, std::string::npos) << "the heading twice:\n" << info.out;
    const Result ran = run("run resolved.toml -o resolved.h5 -q");
    ASSERT_EQ(ran.status, 0) << ran.all() << "\n--- resolved.toml:\n" << info.out;
    EXPECT_TRUE(fs::exists(path("resolved.h5")));
    const Result again = run("info resolved.toml");
    ASSERT_EQ(again.status, 0) << again.all();
    // The same scene and the same derived lines; only the heading's file name differs.
    auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
    EXPECT_EQ(body(again.out), body(info.out));
}

// Issue 14: `info live.h5` said "invalid utf-8 sequence". An HDF5 file is recognised by its
// signature and refused as what it is, with what to do instead.
TEST_F(Cli, InfoOfAnHdf5FileSaysSo) {
    scene("small.toml", smallScene(20));
    ASSERT_EQ(run("run small.toml --steps 10 -o live.h5 -q").status, 0);
    const Result r = run("info live.h5");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_CONTAINS(r.err, "'live.h5' is an HDF5 file");
    EXPECT_CONTAINS(r.err, "particles render --from live.h5");
    EXPECT_LACKS(r.err, "utf-8");
}

TEST_F(Cli, InfoOfAGravityOnlySceneHasNoGridContactsOrWalls) {
    const std::string file = scene("fall.toml", R"([world]
size = [100.0, 100.0]

[time]
dt = 1e-3

[[particles]]
count = 50
radius = 1.0

[gravity]
acceleration = [0.0, -9.81]
)");
    const Result r = run("info " + quote(file));
    ASSERT_EQ(r.status, 0) << r.all();
    const auto lines = pipelineLines(r.out);
    ASSERT_EQ(lines.size(), 1u) << r.out;
    EXPECT_TRUE(startsWith(lines[0], "integrate")) << lines[0];
    EXPECT_CONTAINS(lines[0], "gravity");
    for (const auto& l : lines)
        for (const char* absent : {"grid", "contacts", "walls"}) EXPECT_FALSE(startsWith(l, absent)) << l;
    EXPECT_LACKS(r.out, "# grid");
    EXPECT_LACKS(r.out, "steps per contact");
}

TEST_F(Cli, SetShowsInInfosResolvedScene) {
    const Result r = run("info " + quote(kDefaultScene) + " --set contacts.stiffness=2e5");
    ASSERT_EQ(r.status, 0) << r.all();
    // The [contacts] table of the resolved scene holds the new stiffness.
    const std::size_t table = r.out.find("\n[contacts]\n");
    ASSERT_NE(table, std::string::npos) << r.out;
    const std::size_t key = r.out.find("stiffness = ", table);
    ASSERT_NE(key, std::string::npos);
    const double value = std::strtod(r.out.c_str() + key + 12, nullptr);
    EXPECT_EQ(value, 2e5);
    EXPECT_CONTAINS(r.out, "k = 200000");
    // Only contacts changed: the walls keep the scene's 3e5.
    const std::size_t walls = r.out.find("\n[walls]\n");
    ASSERT_NE(walls, std::string::npos);
    EXPECT_EQ(std::strtod(r.out.c_str() + r.out.find("stiffness = ", walls) + 12, nullptr), 3e5);
}

TEST_F(Cli, SetWithATypoSuggestsTheKey) {
    const Result r = run("info " + quote(kDefaultScene) + " --set contacts.stiffnes=1");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_CONTAINS(r.err, "did you mean");
    EXPECT_CONTAINS(r.err, "stiffness");
    EXPECT_CONTAINS(r.err, "contacts.stiffnes");
    const Result run_typo = run("run " + quote(kDefaultScene) + " --set contacts.stiffnes=1 -o out.h5");
    EXPECT_EQ(run_typo.status, 2) << run_typo.all();
    EXPECT_CONTAINS(run_typo.err, "did you mean");
    EXPECT_FALSE(fs::exists(path("out.h5")));
}

// --- issue 14: resumed runs keep the overlap monitor's record; live files; frame storage -------

/// Two disks bouncing between the walls of a box, each impact deeper than the warning threshold
/// (10 % of a radius), the deepest in the first 10000 steps, later ones shallower (damping).
std::string bounceScene() {
    return R"([world]
size = [40.0, 40.0]

[time]
dt = "auto"
steps = 20000

[[particles]]
spawn = "list"
positions = [[10.0, 20.0], [30.0, 12.0]]
velocities = [[0.0, -10.0], [7.0, 9.0]]
radius = 1.0

[contacts]
stiffness = 1e4
damping = 1.0

[walls]
stiffness = 1e4
damping = 1.0
)";
}

/// The lines of `text` that start with `prefix`, in order.
std::vector<std::string> linesStartingWith(const std::string& text, const std::string& prefix) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(prefix, 0) == 0) lines.push_back(line);
    return lines;
}

// Issue 14, item 5: a run stopped half way and resumed reports what the uninterrupted run reports:
// the same deepest overlap of the run (its depth and step, from the first half) and the same
// warnings, none more. The checkpoint carries the monitor's record. Before, the resumed run began
// from zero: a warning at step 12348 the straight run never printed, and "deepest overlap of the
// run: 0.1734 m … at step 12369" instead of 0.1765 m at step 2448.
TEST_F(Cli, AResumedRunReportsTheWholeRunsDeepestOverlapAndWarnings) {
    const std::string file = scene("bounce.toml", bounceScene());
    const Result straight = run("run " + quote(file) + " --steps 20000 --every 500 -o S.h5");
    ASSERT_EQ(straight.status, 0) << straight.all();
    const Result first = run("run " + quote(file) + " --steps 10000 --every 500 -o R.h5");
    ASSERT_EQ(first.status, 0) << first.all();
    const Result second = run("run --resume R.h5 --steps 20000");
    ASSERT_EQ(second.status, 0) << second.all();

    const auto deepest = linesStartingWith(straight.out, "deepest overlap of the run:");
    ASSERT_EQ(deepest.size(), 1u) << straight.all();
    std::smatch m;
    ASSERT_TRUE(std::regex_search(deepest[0], m, std::regex(R"(at step (\d+))"))) << deepest[0];
    EXPECT_LT(std::stol(m[1]), 10000) << "the scene's deepest overlap must come before the stop";
    EXPECT_EQ(linesStartingWith(second.out, "deepest overlap of the run:"), deepest) << second.all();

    const auto warnings = linesStartingWith(straight.err, "particles: warning:");
    ASSERT_FALSE(warnings.empty()) << "the scene must warn: " << straight.all();
    std::vector<std::string> interrupted = linesStartingWith(first.err, "particles: warning:");
    for (const auto& w : linesStartingWith(second.err, "particles: warning:")) interrupted.push_back(w);
    EXPECT_EQ(interrupted, warnings) << "first half:\n" << first.err << "\nresumed:\n" << second.err;
    // The physics resumed bit for bit, as before.
    expectSameCheckpoint(readResumeData(path("S.h5")).checkpoint, readResumeData(path("R.h5")).checkpoint);
    EXPECT_EQ(readResumeData(path("R.h5")).checkpoint.overlap.deepest,
              readResumeData(path("S.h5")).checkpoint.overlap.deepest);
}

// Issue 14, item 14: an overlap just past the threshold reads as past it ("10.03 %", not "10 %
// (warning above 10 %)").
TEST_F(Cli, AnOverlapWarningShowsTheDigitsThatPutItAboveTheThreshold) {
    const Result r = run("run " + quote(scene("bounce.toml", bounceScene())) + " --steps 3000 -q --set time.precision=float32");
    ASSERT_EQ(r.status, 0) << r.all();
    const auto warnings = linesStartingWith(r.err, "particles: warning:");
    ASSERT_FALSE(warnings.empty()) << r.all();
    for (const auto& w : warnings) {
        std::smatch m;
        ASSERT_TRUE(std::regex_search(w, m, std::regex(R"(= ([0-9.]+) % of the smallest radius \(warning above ([0-9.]+) %\))")))
            << w;
        EXPECT_GT(std::stod(m[1]), std::stod(m[2])) << w;
    }
    EXPECT_CONTAINS(warnings[0], "= 10.03 % of the smallest radius (warning above 10 %)");
}

// Issue 14, item 10: a trajectory can be read while `particles run` writes it. Before, every
// reader's open failed with "unable to lock file, errno = 11" (HDF5 locks a file it writes).
TEST_F(Cli, ATrajectoryIsReadableWhileTheRunWritesIt) {
    const std::string live = path("live.h5");
    const pid_t pid = spawnBackground({"run", kDefaultScene, "--steps", "100000000", "--every", "100", "-o", live, "-q"},
                                      path("live.out"), path("live.err"));
    ASSERT_GT(pid, 0);
    auto running = [pid] {
        siginfo_t info{};
        return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
    };
    // The library's reader (spawn = "file", and what render --from shares), then h5py, then render.
    std::vector<std::vector<double>> frames;
    std::string failure;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (frames.size() < 3 && running() && std::chrono::steady_clock::now() < give_up) {
        try {
            if (fs::exists(live)) {
                LoadedFrame frame = readLastFrame(live);
                if (frame.position.size() != 2u * 4000) failure = "a frame of " + std::to_string(frame.position.size() / 2) + " disks";
                if (frames.empty() || frame.position != frames.back()) frames.push_back(std::move(frame.position));
            }
        } catch (const std::exception& error) {
            // Before the first frame is complete the file holds none; later every read must succeed.
            if (!frames.empty()) failure = error.what();
        }
        if (!failure.empty()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::string h5py_out, render_out;
    const bool h5py = hasTool("/usr/bin/python3") && shell("/usr/bin/python3 -c 'import h5py'").empty();
    if (h5py && failure.empty()) {
        // h5py's plain open (default locking), twice: the count of frames grows in between.
        const std::string script = "import h5py, time\n"
                                   "def frames():\n"
                                   "    for attempt in range(50):\n"
                                   "        try:\n"
                                   "            with h5py.File('" + live + "', 'r') as f:\n"
                                   "                return int(f['particles/all'].attrs['frames'])\n"
                                   "        except OSError as error:\n"
                                   "            if 'lock' in str(error) and 'sblock' not in str(error): raise\n"
                                   "            time.sleep(0.02)\n"
                                   "a = frames(); time.sleep(1.0); b = frames()\n"
                                   "print('frames', a, b)\n";
        writeText(dir() / "follow.py", script);
        h5py_out = shell("/usr/bin/python3 " + quote(path("follow.py")));
    }
    const bool render = run("render --help").status == 0;
    if (render && failure.empty()) render_out = run("render --from " + quote(live) + " --still live.png -q").all();
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);

    EXPECT_TRUE(failure.empty()) << failure;
    EXPECT_GE(frames.size(), 3u) << "the frames read did not change while the run wrote:\n" << readText(path("live.err"));
    if (h5py) {
        std::smatch m;
        ASSERT_TRUE(std::regex_search(h5py_out, m, std::regex(R"(frames (\d+) (\d+))"))) << h5py_out;
        EXPECT_GT(std::stol(m[2]), std::stol(m[1])) << h5py_out;
    }
    if (render) {
        EXPECT_TRUE(fs::exists(path("live.png"))) << render_out;
    }
}

// Issue 14, item 12: output.compression = "deflate" and output.precision = "float32". The frames
// read back (float32: rounded once from what the float64 file stores), the checkpoint stays
// float64 so --resume continues bit for bit, and the file is smaller.
TEST_F(Cli, DeflatedFloat32FramesReadBackAndResumeBitForBit) {
    const std::string file = scene("small.toml", smallScene());
    const std::string storage = " --set output.compression=deflate --set output.precision=float32";
    ASSERT_EQ(run("run " + quote(file) + " --steps 600 --every 20 -o A.h5 -q").status, 0);
    const Result b = run("run " + quote(file) + storage + " --steps 300 --every 20 -o B.h5 -q");
    ASSERT_EQ(b.status, 0) << b.all();
    const Result c = run("run --resume B.h5 --steps 600 -q");
    ASSERT_EQ(c.status, 0) << c.all();

    expectSameCheckpoint(readResumeData(path("A.h5")).checkpoint, readResumeData(path("B.h5")).checkpoint);
    const LoadedFrame a = readLastFrame(path("A.h5")), f = readLastFrame(path("B.h5"));
    ASSERT_EQ(a.position.size(), f.position.size());
    for (std::size_t i = 0; i < a.position.size(); ++i) {
        ASSERT_EQ(f.position[i], static_cast<double>(static_cast<float>(a.position[i]))) << i;
        ASSERT_EQ(f.velocity[i], static_cast<double>(static_cast<float>(a.velocity[i]))) << i;
    }
    EXPECT_EQ(frameCount(path("B.h5")), frameCount(path("A.h5")));
    // 500 disks: frames of 8 KiB and 4 KiB of float64 and float32 pairs, on pages of 4 KiB (h5md_writer.cpp).
    EXPECT_LT(fs::file_size(path("B.h5")), 3 * fs::file_size(path("A.h5")) / 4);
    // The resolved scene stored in the file says how it stores its frames.
    const ResumeData stored = readResumeData(path("B.h5"));
    EXPECT_CONTAINS(stored.parameters.scene_toml, "compression = \"deflate\"");
    EXPECT_CONTAINS(stored.parameters.scene_toml, "precision = \"float32\"");
    const std::string check = kSourceDir + "/scripts/check_h5md.py";
    if (hasTool("/usr/bin/python3") && shell("/usr/bin/python3 -c 'import h5py'").empty()) {
        EXPECT_EQ(shell("/usr/bin/python3 " + quote(check) + " " + quote(path("B.h5"))), "");
    }
}

} // namespace
} // namespace particles::test
