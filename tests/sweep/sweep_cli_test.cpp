// `particles sweep` end to end: the binary run as a user runs it, in a temporary folder per test.
// What the issue asks for: the expected folders and rows, identical physics when repeated (and for
// any jobs × threads split), an unstable run recorded while the others finish, a run killed under
// the sweep recorded as failed, a sweep killed midway and resumed equal to an uninterrupted one,
// shards merged equal to the unsharded sweep, and bad --vary refused (exit 2) before anything runs.
//
// The scene is small (120 disks, float64) and most sweeps run a few hundred steps, so the suite
// takes seconds on two cores; the kill tests use longer runs so that a run is going on when the
// signal comes.

#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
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

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(contains(text, part)) << "lacks '" << (part) << "' in:\n" << (text)

struct Result {
    int status = -1;
    std::string out, err;
    std::string all() const { return "stdout:\n" + out + "\nstderr:\n" + err; }
};

/// A CSV table (summary.csv): header and rows, quoted fields understood.
struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    int column(const std::string& name) const {
        for (std::size_t i = 0; i < header.size(); ++i)
            if (header[i] == name) return static_cast<int>(i);
        return -1;
    }
    std::string at(std::size_t row, const std::string& name) const {
        const int c = column(name);
        return c < 0 || row >= rows.size() ? "<none>" : rows[row][static_cast<std::size_t>(c)];
    }
    /// The table without the machine-dependent columns: what must repeat exactly.
    std::string physics() const {
        std::string text;
        for (std::size_t r = 0; r <= rows.size(); ++r) {
            const auto& row = r == 0 ? header : rows[r - 1];
            for (std::size_t c = 0; c < row.size(); ++c)
                if (header[c] != "wall_s" && header[c] != "particle_steps_per_s") text += row[c] + "|";
            text += "\n";
        }
        return text;
    }
};

Table readCsv(const fs::path& path) {
    Table table;
    std::istringstream in(readText(path));
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
        std::vector<std::string> fields(1);
        bool quoted = false;
        for (std::size_t i = 0; i < line.size(); ++i) {
            const char c = line[i];
            if (quoted) {
                if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') fields.back() += '"', ++i;
                else if (c == '"') quoted = false;
                else fields.back() += c;
            } else if (c == '"') {
                quoted = true;
            } else if (c == ',') {
                fields.emplace_back();
            } else {
                fields.back() += c;
            }
        }
        if (first) table.header = fields;
        else table.rows.push_back(fields);
        first = false;
    }
    return table;
}

/// 120 disks falling in a box: contacts, walls, gravity; float64, `random` spawn (so seeds matter).
const char* kScene = R"([world]
size = [40.0, 30.0]

[time]
dt = "auto"
steps = 300
precision = "float64"

[[particles]]
count = 120
radius = [0.5, 0.7]
spawn = "random"
region = [0.0, 5.0, 40.0, 30.0]
seed = 7

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
)";

class SweepCli : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "particles-sweep-cli-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
        std::ofstream(m_dir / "scene.toml") << kScene;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }

    std::string path(const std::string& name) const { return (m_dir / name).string(); }
    std::string scene() const { return path("scene.toml"); }

    /// Runs `particles ARGS` in the test folder.
    Result run(const std::string& args) const {
        const std::string out = path(".stdout"), err = path(".stderr");
        const std::string command = "cd " + quote(m_dir.string()) + " && " + quote(kBinary) + " " + args + " > " +
                                    quote(out) + " 2> " + quote(err) + " < /dev/null";
        const int raw = std::system(command.c_str());
        Result r;
        if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
        r.out = readText(out);
        r.err = readText(err);
        return r;
    }

    /// Starts `particles ARGV…` in the background (absolute paths only); output to files.
    pid_t start(const std::vector<std::string>& args) const {
        std::vector<std::string> argv = {kBinary};
        argv.insert(argv.end(), args.begin(), args.end());
        std::vector<char*> raw;
        for (auto& a : argv) raw.push_back(a.data());
        raw.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, path(".bg-stdout").c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, path(".bg-stderr").c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        pid_t pid = -1;
        const int rc = posix_spawn(&pid, kBinary.c_str(), &actions, nullptr, raw.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        return rc == 0 ? pid : -1;
    }

    /// Run folders holding a metrics.json (finished runs).
    int finishedRuns(const std::string& sweep_dir) const {
        int n = 0;
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(m_dir / sweep_dir / "runs", ec))
            if (fs::exists(entry.path() / "metrics.json")) ++n;
        return n;
    }

    /// Waits until `sweep_dir` has at least `n` finished runs (true) or `seconds` pass (false).
    bool waitForFinished(const std::string& sweep_dir, int n, double seconds) const {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (std::chrono::steady_clock::now() < end) {
            if (finishedRuns(sweep_dir) >= n) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return false;
    }

    fs::path m_dir;
};

/// Processes whose parent is `pid` (from /proc/<pid>/stat).
std::vector<pid_t> childrenOf(pid_t parent) {
    std::vector<pid_t> children;
    for (const auto& entry : fs::directory_iterator("/proc")) {
        const std::string name = entry.path().filename().string();
        if (name.find_first_not_of("0123456789") != std::string::npos) continue;
        const std::string stat = readText(entry.path() / "stat");
        const std::size_t close = stat.rfind(')');
        if (close == std::string::npos) continue;
        std::istringstream fields(stat.substr(close + 2));
        char state = 0;
        long ppid = 0;
        fields >> state >> ppid;
        if (ppid == parent && state != 'Z') children.push_back(static_cast<pid_t>(std::stol(name)));
    }
    return children;
}

int waitExit(pid_t pid) {
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

TEST_F(SweepCli, SmallSweepMakesOneFolderAndOneRowPerRun) {
    const Result r = run("sweep " + quote(scene()) +
                         " --vary contacts.stiffness=1e4,2e4 --vary contacts.damping=lin:1:5:3 --steps 4000 -o out --jobs 2");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "6 runs");
    EXPECT_CONTAINS(r.out, "6 ok, 0 unstable, 0 failed");
    EXPECT_TRUE(fs::exists(m_dir / "out" / "sweep.json"));

    const Table t = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 6u);
    const std::vector<std::string> first = {"index", "run", "contacts.stiffness", "contacts.damping", "seed",
                                            "status", "message", "warnings", "particles", "steps"};
    ASSERT_GE(t.header.size(), first.size());
    EXPECT_EQ(std::vector<std::string>(t.header.begin(), t.header.begin() + 10), first);
    for (const char* metric : {"dt", "sim_time", "kinetic_energy", "total_energy", "energy_drift", "max_overlap",
                               "contact_count", "height_p99", "max_height", "surface_0", "surface_7", "wall_s",
                               "particle_steps_per_s"})
        EXPECT_GE(t.column(metric), 0) << metric;
    const char* stiffness[] = {"1e4", "1e4", "1e4", "2e4", "2e4", "2e4"};
    const char* damping[] = {"1", "3", "5", "1", "3", "5"};
    int folders = 0;
    for (const auto& entry : fs::directory_iterator(m_dir / "out" / "runs")) {
        (void)entry;
        ++folders;
    }
    EXPECT_EQ(folders, 6);
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_EQ(t.at(i, "index"), std::to_string(i));
        EXPECT_EQ(t.at(i, "contacts.stiffness"), stiffness[i]);
        EXPECT_EQ(t.at(i, "contacts.damping"), damping[i]);
        EXPECT_EQ(t.at(i, "seed"), "1");
        EXPECT_EQ(t.at(i, "status"), "ok");
        EXPECT_EQ(t.at(i, "particles"), "120");
        EXPECT_EQ(t.at(i, "steps"), "4000");
        EXPECT_NE(t.at(i, "kinetic_energy"), "");
        const fs::path folder = m_dir / "out" / "runs" / t.at(i, "run");
        EXPECT_EQ(t.at(i, "run").substr(0, 2), std::to_string(i) + "-");
        EXPECT_TRUE(fs::exists(folder / "metrics.json")) << folder;
        EXPECT_TRUE(fs::exists(folder / "log.txt")) << folder;
        EXPECT_FALSE(fs::exists(folder / "trajectory.h5")) << "only with --keep trajectory";
        // The folder's scene is the run: every override applied, the sweep's seed in place.
        const Scene s = loadScene((folder / "scene.toml").string());
        EXPECT_EQ(s.contacts.stiffness, std::stod(stiffness[i]));
        EXPECT_EQ(s.contacts.damping, std::stod(damping[i]));
        EXPECT_EQ(s.groups[0].seed, 1u);
        EXPECT_CONTAINS(readText(folder / "metrics.json"), "\"status\": \"ok\"");
    }
    // The disks have landed by step 4000; damping dissipates: more of it, more energy lost.
    EXPECT_LT(std::stod(t.at(0, "energy_drift")), 0.0);
    EXPECT_LT(std::stod(t.at(2, "energy_drift")), std::stod(t.at(0, "energy_drift")));
    EXPECT_GT(std::stod(t.at(0, "peak_overlap")), 0.0);
}

TEST_F(SweepCli, RepeatedSweepGivesIdenticalPhysicsForAnyJobsAndThreads) {
    const std::string vary = " --vary contacts.damping=1,10 --seeds 2 --steps 500";
    ASSERT_EQ(run("sweep " + quote(scene()) + vary + " -o a --jobs 2 --threads-per-run 1").status, 0);
    const Result b = run("sweep " + quote(scene()) + vary + " -o b --jobs 1 --threads-per-run 2 -q");
    ASSERT_EQ(b.status, 0) << b.all();
    EXPECT_EQ(b.out, "") << "-q prints nothing";
    const Table ta = readCsv(m_dir / "a" / "summary.csv"), tb = readCsv(m_dir / "b" / "summary.csv");
    ASSERT_EQ(ta.rows.size(), 4u);
    EXPECT_EQ(ta.physics(), tb.physics());
    // Seeds: replicate r of every combination gets seed S + r (one group), so rows 0 and 2 start
    // from the same packing, and rows 0 and 1 from different ones.
    EXPECT_EQ(ta.at(0, "seed"), "1");
    EXPECT_EQ(ta.at(1, "seed"), "2");
    EXPECT_EQ(ta.at(2, "seed"), "1");
    EXPECT_NE(ta.at(0, "max_height"), ta.at(1, "max_height"));
    const Result c = run("sweep " + quote(scene()) + vary + " --seed 5 -o c -q");
    ASSERT_EQ(c.status, 0) << c.all();
    EXPECT_EQ(readCsv(m_dir / "c" / "summary.csv").at(1, "seed"), "6");
}

TEST_F(SweepCli, UnstableRunIsRecordedAndTheOthersFinish) {
    // One wall only: the disks thrown at 1e4 m/s leave the world at once (exit 3 of that run).
    const Result r = run("sweep " + quote(scene()) +
                         " --vary 'particles.velocity=[0,0],[1e4,0],[1,0]' --set 'walls.sides=[\"bottom\"]' -o out");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "2 ok, 1 unstable, 0 failed");
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 3u);
    EXPECT_EQ(t.at(0, "status"), "ok");
    EXPECT_EQ(t.at(1, "status"), "unstable");
    EXPECT_EQ(t.at(2, "status"), "ok");
    EXPECT_CONTAINS(t.at(1, "message"), "left the world");
    EXPECT_NE(t.at(1, "unstable_step"), "");
    EXPECT_NE(t.at(1, "unstable_particle"), "");
    EXPECT_EQ(t.at(1, "kinetic_energy"), "") << "no physics for a run that blew up";
    EXPECT_CONTAINS(readText(m_dir / "out" / "runs" / t.at(1, "run") / "metrics.json"), "\"exit_code\": 3");
}

TEST_F(SweepCli, RunKilledUnderTheSweepIsAFailedRowAndTheSweepGoesOn) {
    const pid_t sweep = start({"sweep", scene(), "--vary", "contacts.damping=1,2,3", "--steps", "40000", "-o",
                               path("out"), "--jobs", "1"});
    ASSERT_GT(sweep, 0);
    // Kill the first run's process (what a segfault or the OOM killer would do).
    std::vector<pid_t> workers;
    for (int i = 0; i < 2000 && workers.empty(); ++i) {
        workers = childrenOf(sweep);
        if (workers.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_EQ(workers.size(), 1u);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(workers[0], SIGKILL);
    ASSERT_EQ(waitExit(sweep), 0) << readText(path(".bg-stderr"));
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 3u);
    EXPECT_EQ(t.at(0, "status"), "error");
    EXPECT_CONTAINS(t.at(0, "message"), "killed by signal 9");
    EXPECT_EQ(t.at(1, "status"), "ok");
    EXPECT_EQ(t.at(2, "status"), "ok");
}

TEST_F(SweepCli, SweepKilledMidwayAndResumedEqualsAnUninterruptedOne) {
    const std::string vary = "contacts.damping=1,2,3,4";
    const Result whole = run("sweep " + quote(scene()) + " --vary " + vary + " --steps 40000 -o whole -q");
    ASSERT_EQ(whole.status, 0) << whole.all();

    const pid_t sweep = start({"sweep", scene(), "--vary", vary, "--steps", "40000", "-o", path("cut"), "--jobs", "1"});
    ASSERT_GT(sweep, 0);
    ASSERT_TRUE(waitForFinished("cut", 1, 60.0));
    ::kill(sweep, SIGKILL); // no chance to clean up: its running child must stop by itself
    EXPECT_EQ(waitExit(sweep), 128 + SIGKILL);
    const int finished = finishedRuns("cut");
    EXPECT_LT(finished, 4);
    // The orphaned run stopped (PR_SET_PDEATHSIG) and left no result behind.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    EXPECT_EQ(finishedRuns("cut"), finished);

    // Continuing needs --resume; then only the unfinished runs run.
    const Result again = run("sweep " + quote(scene()) + " --vary " + vary + " --steps 40000 -o cut");
    EXPECT_EQ(again.status, 2) << again.all();
    EXPECT_CONTAINS(again.err, "--resume");
    const Result resumed = run("sweep " + quote(scene()) + " --vary " + vary + " --steps 40000 -o cut --resume");
    ASSERT_EQ(resumed.status, 0) << resumed.all();
    EXPECT_CONTAINS(resumed.out, std::to_string(4 - finished) + " to do");
    EXPECT_EQ(readCsv(m_dir / "cut" / "summary.csv").physics(), readCsv(m_dir / "whole" / "summary.csv").physics());
}

TEST_F(SweepCli, SigtermStopsTheRunsAndResumeFinishesThem) {
    const std::string vary = "contacts.damping=1,2,3";
    const pid_t sweep = start({"sweep", scene(), "--vary", vary, "--steps", "40000", "-o", path("out"), "--jobs", "1"});
    ASSERT_GT(sweep, 0);
    for (int i = 0; i < 2000 && childrenOf(sweep).empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(sweep, SIGTERM);
    EXPECT_EQ(waitExit(sweep), 128 + SIGTERM) << readText(path(".bg-stderr"));
    EXPECT_CONTAINS(readText(path(".bg-stderr")), "--resume");
    const Table stopped = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(stopped.rows.size(), 3u) << "summary.csv is whole even when stopped";
    EXPECT_EQ(stopped.at(2, "status"), "pending");
    const Result resumed = run("sweep " + quote(scene()) + " --vary " + vary + " --steps 40000 -o out --resume -q");
    ASSERT_EQ(resumed.status, 0) << resumed.all();
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(t.at(i, "status"), "ok") << i;
}

TEST_F(SweepCli, ShardsMergedEqualTheUnshardedSweep) {
    const std::string args = "sweep " + quote(scene()) + " --vary contacts.damping=1,2,3 --vary contacts.stiffness=1e4,3e4";
    ASSERT_EQ(run(args + " -o whole -q").status, 0);
    const Result s0 = run(args + " -o split --shard 0/3 --resume");
    ASSERT_EQ(s0.status, 0) << s0.all();
    EXPECT_CONTAINS(s0.out, "shard 0/3 has 2");
    // A merge before every shard is done: exit 1, the missing runs pending.
    const Result early = run(args + " -o split --merge");
    EXPECT_EQ(early.status, 1) << early.all();
    EXPECT_CONTAINS(early.err, "4 of 6 runs have no result yet");
    EXPECT_EQ(readCsv(m_dir / "split" / "summary.csv").at(1, "status"), "pending");
    for (const char* shard : {"1/3", "2/3"}) ASSERT_EQ(run(args + " -o split --resume -q --shard " + shard).status, 0);
    const Result merged = run(args + " -o split --merge");
    ASSERT_EQ(merged.status, 0) << merged.all();
    EXPECT_EQ(readCsv(m_dir / "split" / "summary.csv").physics(), readCsv(m_dir / "whole" / "summary.csv").physics());
    // Each shard ran its own runs: j mod 3 = I.
    const Table t = readCsv(m_dir / "split" / "summary.csv");
    for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(t.at(j, "status"), "ok");
}

TEST_F(SweepCli, MergeRebuildsTheSameSummaryFromTheRunFolders) {
    ASSERT_EQ(run("sweep " + quote(scene()) + " --vary contacts.damping=1,2 -o out -q").status, 0);
    const std::string written = readText(m_dir / "out" / "summary.csv");
    fs::remove(m_dir / "out" / "summary.csv");
    const Result merged = run("sweep " + quote(scene()) + " --vary contacts.damping=1,2 -o out --merge");
    ASSERT_EQ(merged.status, 0) << merged.all();
    EXPECT_EQ(readText(m_dir / "out" / "summary.csv"), written);
    // Nothing but the sweep's own files: no temporary left behind.
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(m_dir / "out")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"runs", "summary.csv", "sweep.json"}));
}

TEST_F(SweepCli, AnotherSweepInTheSameFolderIsRefused) {
    ASSERT_EQ(run("sweep " + quote(scene()) + " --vary contacts.damping=1,2 -o out -q").status, 0);
    for (const char* other : {" --vary contacts.damping=1,3", " --vary contacts.damping=1,2 --steps 10",
                              " --vary contacts.damping=1,2 --seeds 2"}) {
        const Result r = run("sweep " + quote(scene()) + other + " -o out --resume");
        EXPECT_EQ(r.status, 2) << other << "\n" << r.all();
        EXPECT_CONTAINS(r.err, "holds a different sweep");
    }
    const Result none = run("sweep " + quote(scene()) + " --vary contacts.damping=1 -o elsewhere --merge");
    EXPECT_EQ(none.status, 2) << none.all();
    EXPECT_CONTAINS(none.err, "holds no sweep");
    EXPECT_FALSE(fs::exists(m_dir / "elsewhere"));
}

TEST_F(SweepCli, BadVaryIsExit2WithAClearMessageBeforeAnythingRuns) {
    const struct {
        std::string args;
        std::string message;
    } cases[] = {
        {"--vary contacts.stifness=1e4,1e5", "did you mean 'stiffness'"},
        {"--vary contacts.stiffness=1e4,-1", "--vary contacts.stiffness=-1: contacts.stiffness: must be > 0"},
        {"--vary contacts.stiffness=1e4,abc", "--vary contacts.stiffness=abc: contacts.stiffness: expected a number"},
        {"--vary contacts.stiffness=", "the list of values is empty"},
        {"--vary contacts.stiffness=1,,2", "an empty value"},
        {"--vary contacts.stiffness=lin:1:2", "lin:START:STOP:COUNT"},
        {"--vary contacts.stiffness=log:-1:2:3", "START > 0"},
        {"--vary particles.count=lin:10:20:4", "particles.count=13.3333333333333: particles[0].count: must be an integer"},
        {"--vary nosuchtable.key=1", "nosuchtable: unknown"},
        {"--vary contacts.damping=1 --vary contacts.damping=2", "varied twice"},
        {"--vary particles.seed=1,2", "--seeds"},
        {"--vary contacts.damping=1 --set particles.seed=3", "--seeds"},
        {"--vary contacts.damping=1 --set contacts.stifness=3", "did you mean 'stiffness'"},
        {"--vary contacts.damping=1 --shard 2/2", "--shard '2/2'"},
        {"--vary contacts.damping=1 --backend cuda", "--backend cuda"},
        {"--vary contacts.damping=1 --backend serial --threads-per-run 2", "--threads-per-run 2: the serial backend"},
        {"--vary contacts.damping=1 --threads-per-run 100000", "--threads-per-run 100000: at most"},
        {"--vary contacts.damping=1 --steps -1", "--steps: must be >= 0"},
    };
    for (const auto& c : cases) {
        const Result r = run("sweep " + quote(scene()) + " " + c.args + " -o out");
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.all();
        EXPECT_CONTAINS(r.err, c.message);
        EXPECT_FALSE(fs::exists(m_dir / "out")) << c.args << ": refused, yet it wrote " << (m_dir / "out");
    }
}

TEST_F(SweepCli, DryRunListsTheRunsAndWritesNothing) {
    const Result r = run("sweep " + quote(scene()) + " --vary contacts.damping=1,2 --seeds 2 --shard 1/2 -o out --dry-run");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(r.out, "4 runs (2 in shard 1/2)");
    EXPECT_CONTAINS(r.out, "contacts.damping=1 seed=2");
    EXPECT_CONTAINS(r.out, "contacts.damping=2 seed=2");
    EXPECT_FALSE(contains(r.out, "seed=1")) << r.out;
    EXPECT_FALSE(fs::exists(m_dir / "out"));
}

TEST_F(SweepCli, KeptTrajectoryIsBitForBitTheParticlesRunOfTheRunScene) {
    ASSERT_EQ(run("sweep " + quote(scene()) + " --vary contacts.damping=3 -o out --keep trajectory -q").status, 0);
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    const fs::path folder = m_dir / "out" / "runs" / t.at(0, "run");
    ASSERT_TRUE(fs::exists(folder / "trajectory.h5"));
    const Result r = run("run " + quote((folder / "scene.toml").string()) + " -o again.h5 -q");
    ASSERT_EQ(r.status, 0) << r.all();
    const LoadedFrame a = readLastFrame((folder / "trajectory.h5").string()), b = readLastFrame(path("again.h5"));
    ASSERT_EQ(a.position.size(), 240u);
    EXPECT_TRUE(a.position == b.position);
    EXPECT_TRUE(a.velocity == b.velocity);
}

TEST_F(SweepCli, PlotSweepDrawsAPng) {
    if (::access("/usr/bin/python3", X_OK) != 0 || std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") != 0)
        GTEST_SKIP() << "no /usr/bin/python3 with matplotlib (python3-matplotlib)";
    ASSERT_EQ(run("sweep " + quote(scene()) + " --vary contacts.damping=1,5 --vary contacts.stiffness=1e4,2e4 -o out -q")
                  .status,
              0);
    const std::string plot = quote(kSourceDir + "/scripts/plot-sweep");
    const int rc = std::system((plot + " " + quote(path("out")) + " --x contacts.stiffness --y kinetic_energy "
                                "--hue contacts.damping -o " + quote(path("plot.png")) + " > /dev/null").c_str());
    ASSERT_EQ(rc, 0);
    EXPECT_EQ(readText(path("plot.png")).substr(0, 8), "\x89PNG\r\n\x1a\n");
    const int bad = std::system((plot + " " + quote(path("out")) + " --x nope --y kinetic_energy 2> /dev/null").c_str());
    EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2);
}


// --- issue 14: a fixed simulated time, robust heights, warnings, interrupted sweeps, log axes ----

/// kScene's [time] written with a duration: `steps` lines replaced.
std::string withTime(const std::string& time_lines) {
    std::string scene = kScene;
    const std::string old = "steps = 300\n";
    scene.replace(scene.find(old), old.size(), time_lines);
    return scene;
}

TEST(SceneDuration, StepsAndDurationInOneFileIsAnErrorNamingFileLineAndKey) {
    try {
        (void)parseScene(withTime("steps = 300\nduration = 0.5\n"), "scene.toml");
        FAIL() << "both accepted";
    } catch (const ConfigError& e) {
        EXPECT_STREQ(e.what(), "scene.toml:7: time.duration: give time.steps or time.duration, not both (time.steps "
                               "is at line 6): the run length is a step count or a simulated time");
    }
    // Two overrides of the two keys are the same mistake.
    try {
        (void)parseScene(kScene, "scene.toml", {"time.duration=1", "time.steps=5"});
        FAIL() << "both accepted";
    } catch (const ConfigError& e) {
        EXPECT_TRUE(contains(e.what(), "--set time.duration=1: time.duration: give time.steps or time.duration, not both"))
            << e.what();
    }
    try {
        (void)parseScene(withTime("duration = -1\n"), "scene.toml");
        FAIL() << "a negative duration accepted";
    } catch (const ConfigError& e) {
        EXPECT_STREQ(e.what(), "scene.toml:6: time.duration: must be >= 0, got -1");
    }
}

TEST(SceneDuration, AnOverrideOfOneReplacesTheFilesOther) {
    const Scene by_duration = parseScene(kScene, "scene.toml", {"time.duration=0.5"});
    ASSERT_TRUE(by_duration.time.duration.has_value());
    EXPECT_EQ(*by_duration.time.duration, 0.5);
    const Scene by_steps = parseScene(withTime("duration = 0.5\n"), "scene.toml", {"time.steps=7"});
    EXPECT_FALSE(by_steps.time.duration.has_value());
    EXPECT_EQ(by_steps.time.stepsFor(1e-3), 7);
}

TEST(SceneDuration, ResolvedSceneKeepsTheDurationAndReadsBackTheSame) {
    const Scene scene = parseScene(withTime("duration = 0.25\n"), "scene.toml");
    const std::string text = sceneToToml(scene);
    EXPECT_TRUE(contains(text, "duration = 0.25\n")) << text;
    EXPECT_FALSE(contains(text, "steps =")) << "only one of the two may be in a file:\n" << text;
    EXPECT_EQ(sceneToToml(parseScene(text, "scene.toml")), text);
    // Without a duration, the resolved scene is as before: steps, no duration.
    const std::string plain = sceneToToml(parseScene(kScene, "scene.toml"));
    EXPECT_TRUE(contains(plain, "steps = 300\n")) << plain;
    EXPECT_FALSE(contains(plain, "duration")) << plain;
}

TEST(SceneDuration, StepsForIsTheWholeNumberOfStepsThatCoverTheDuration) {
    TimeSettings time;
    time.steps = 42;
    EXPECT_EQ(time.stepsFor(0.1), 42) << "no duration: the step count";
    time.duration = 0.25;
    EXPECT_EQ(time.stepsFor(0.1), 3) << "2.5 steps: 3, so the run covers the duration";
    time.duration = 0.30000000000000004; // 3 * 0.1 in doubles: 0.30000000000000004 / 0.1 = 3.0000000000000004
    ASSERT_GT(*time.duration / 0.1, 3.0);
    EXPECT_EQ(time.stepsFor(0.1), 3) << "a multiple of dt up to round-off is not one step longer";
    time.duration = 0.0;
    EXPECT_EQ(time.stepsFor(0.1), 0);
    time.duration = 1e300;
    EXPECT_THROW((void)time.stepsFor(1e-6), ConfigError);
}

TEST_F(SweepCli, RunWithADurationStopsAtTheFirstStepAtOrPastIt) {
    std::ofstream(path("timed.toml")) << withTime("duration = 0.1\n");
    const Result r = run("run timed.toml -q -o timed.h5");
    ASSERT_EQ(r.status, 0) << r.all();
    const Scene scene = loadScene(path("timed.toml"));
    const ResumeData stored = readResumeData(path("timed.h5"));
    const double dt = stored.parameters.dt;
    const std::int64_t want = static_cast<std::int64_t>(std::ceil(0.1 / dt - 1e-9));
    EXPECT_EQ(stored.checkpoint.step, want);
    EXPECT_EQ(scene.time.stepsFor(dt), want);
    EXPECT_GE(want * dt, 0.1 - 1e-12);
    EXPECT_LT((want - 1) * dt, 0.1);
    // --steps wins over the duration.
    const Result fixed = run("run timed.toml --steps 7 -o fixed.h5");
    ASSERT_EQ(fixed.status, 0) << fixed.all();
    EXPECT_CONTAINS(fixed.out, "7 steps to step 7");
}

TEST_F(SweepCli, SweepWithADurationEndsEveryRunAtTheSameTimeAndAFixedStepCountWarnsOnce) {
    // The scene says steps = 300; --set time.duration replaces it in every run.
    const std::string vary = " --vary contacts.stiffness=1e4,4e4,1.6e5";
    const Result timed = run("sweep " + quote(scene()) + vary + " --set time.duration=0.05 -o timed");
    ASSERT_EQ(timed.status, 0) << timed.all();
    EXPECT_FALSE(contains(timed.err, "different simulated times")) << timed.err;
    const Table t = readCsv(m_dir / "timed" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 3u);
    std::set<std::string> steps;
    for (std::size_t i = 0; i < 3; ++i) {
        const double dt = std::stod(t.at(i, "dt")), sim_time = std::stod(t.at(i, "sim_time"));
        EXPECT_GE(sim_time, 0.05 - 1e-12) << i;
        EXPECT_LT(sim_time, 0.05 + dt) << i;
        EXPECT_EQ(t.at(i, "steps"), std::to_string(static_cast<std::int64_t>(std::ceil(0.05 / dt - 1e-9)))) << i;
        steps.insert(t.at(i, "steps"));
        const Scene s = loadScene((m_dir / "timed" / "runs" / t.at(i, "run") / "scene.toml").string());
        EXPECT_EQ(s.time.duration.value_or(-1.0), 0.05) << "the run's scene holds the duration";
    }
    EXPECT_EQ(steps.size(), 3u) << "each stiffness has its own dt, hence its own step count";

    // The same sweep with a fixed step count: the runs end at different times; said once.
    const Result fixed = run("sweep " + quote(scene()) + vary + " --steps 300 -o fixed --jobs 1");
    ASSERT_EQ(fixed.status, 0) << fixed.all();
    const std::string warning = "particles sweep: warning: the runs end at different simulated times";
    EXPECT_CONTAINS(fixed.err, warning);
    EXPECT_EQ(fixed.err.find(warning), fixed.err.rfind(warning)) << "once:\n" << fixed.err;
    EXPECT_CONTAINS(fixed.err, "time.duration");
    const Table f = readCsv(m_dir / "fixed" / "summary.csv");
    EXPECT_NE(f.at(0, "sim_time"), f.at(2, "sim_time"));
    // --merge says it too.
    const Result merged = run("sweep " + quote(scene()) + vary + " --steps 300 -o fixed --merge");
    ASSERT_EQ(merged.status, 0) << merged.all();
    EXPECT_CONTAINS(merged.err, warning);
    // A sweep of the length itself ends at different times on purpose: no warning.
    const Result lengths = run("sweep " + quote(scene()) + " --vary time.duration=0.02,0.05 -o lengths");
    ASSERT_EQ(lengths.status, 0) << lengths.all();
    EXPECT_FALSE(contains(lengths.err, "different simulated times")) << lengths.err;
    const Table l = readCsv(m_dir / "lengths" / "summary.csv");
    EXPECT_LT(std::stod(l.at(0, "sim_time")), 0.03);
    EXPECT_GE(std::stod(l.at(1, "sim_time")), 0.05 - 1e-12);
}

/// A pile (a lattice of 320 disks on the floor) and one disk high above it.
const char* kPileAndFlyer = R"([world]
size = [40.0, 30.0]

[time]
dt = "auto"
steps = 50
precision = "float64"

[[particles]]
count = 320
radius = 0.5
spawn = "lattice"
region = [0.0, 0.0, 40.0, 10.0]

[[particles]]
spawn = "list"
positions = [[22.0, 25.0]]
radius = 0.5

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
)";

TEST_F(SweepCli, HeightsAreRobustToOneFlyingDiskAndTheSurfaceIsProfiled) {
    std::ofstream(path("pile.toml")) << kPileAndFlyer;
    const Result r = run("sweep pile.toml --vary contacts.damping=2 -o out -q");
    ASSERT_EQ(r.status, 0) << r.all();
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 1u);
    EXPECT_EQ(t.column("top_height"), -1) << "renamed max_height";
    // The flyer sets the maximum; the 99th percentile is the pile's top (9 rows of pitch 1.1).
    const double max_height = std::stod(t.at(0, "max_height")), p99 = std::stod(t.at(0, "height_p99"));
    EXPECT_GT(max_height, 25.0);
    EXPECT_LT(p99, 10.5);
    EXPECT_GT(p99, 9.0);
    // Eight bins of 5 m: every one holds pile, the flyer's (x = 22: bin 4) also the flyer; with
    // about 40 disks a bin the 99th percentile is the bin's highest, so it shows there.
    for (int b = 0; b < 8; ++b) {
        const std::string column = "surface_" + std::to_string(b);
        ASSERT_NE(t.at(0, column), "") << column;
        const double h = std::stod(t.at(0, column));
        if (b == 4) EXPECT_GT(h, 25.0) << column;
        else EXPECT_LT(h, 10.5) << column;
        EXPECT_GT(h, 8.0) << column; // the lattice's last row ends short of the right wall
    }
    EXPECT_EQ(t.column("surface_8"), -1);
}

TEST_F(SweepCli, WarningsAreCountedTheFirstIsTheMessageAndAllAreInTheLog) {
    // At 30 m/s the disks hit the floor far beyond the 10 % overlap warning (design speed ~0.6 m/s).
    const Result r = run("sweep " + quote(scene()) + " --vary 'particles.velocity=[0,0],[0,-30]' --steps 1000 -o out");
    ASSERT_EQ(r.status, 0) << r.all();
    const Table t = readCsv(m_dir / "out" / "summary.csv");
    ASSERT_EQ(t.rows.size(), 2u);
    EXPECT_EQ(t.at(0, "status"), "ok");
    EXPECT_EQ(t.at(0, "warnings"), "0");
    EXPECT_EQ(t.at(0, "message"), "");
    EXPECT_EQ(t.at(1, "status"), "ok");
    ASSERT_NE(t.at(1, "warnings"), "");
    const int warnings = std::stoi(t.at(1, "warnings"));
    EXPECT_GE(warnings, 1);
    EXPECT_CONTAINS(t.at(1, "message"), "overlap by");
    const fs::path folder = m_dir / "out" / "runs" / t.at(1, "run");
    EXPECT_CONTAINS(readText(folder / "metrics.json"), "\"warnings\": " + std::to_string(warnings) + ",");
    // Every warning is in the run's log, the first one being the message.
    std::istringstream log(readText(folder / "log.txt"));
    int in_log = 0;
    std::string first;
    for (std::string line; std::getline(log, line);)
        if (line.rfind("particles: warning: ", 0) == 0 && in_log++ == 0) first = line.substr(20);
    EXPECT_EQ(in_log, warnings);
    EXPECT_EQ(first, t.at(1, "message"));
    EXPECT_CONTAINS(r.out, std::to_string(warnings) + " warning");
}

/// The per-run lines of a sweep's stdout: run name → status.
std::map<std::string, std::string> reportedRuns(const std::string& out) {
    std::map<std::string, std::string> runs;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] != '[') continue;
        std::istringstream words(line);
        std::string counter, name, status;
        words >> counter >> name >> status;
        runs[name] = status;
    }
    return runs;
}

/// 6,000 disks settling: a block of 256 steps takes about 0.1 s, so a run takes that long to stop.
const char* kHeavyScene = R"([world]
size = [200.0, 100.0]

[time]
dt = "auto"
steps = 2000

[[particles]]
count = 6000
radius = 0.5
spawn = "hex"
region = [0.0, 0.0, 200.0, 60.0]

[gravity]
acceleration = [0.0, -9.81]

[contacts]
stiffness = 1e4
damping = 2.0

[walls]
stiffness = 1e4
damping = 2.0
)";

TEST_F(SweepCli, InterruptedSweepsSummaryHoldsEveryRunReportedDoneAndSaysItStopped) {
    // SIGINT at several moments, once or twice (as `timeout -s INT` sends it: to the process, then
    // to its group; or a second Ctrl-C while the runs stop): the sweep must end by itself (exit
    // 130, never killed by the signal), say it was stopped, and list in summary.csv exactly the
    // runs its stdout reported done.
    std::ofstream(path("heavy.toml")) << kHeavyScene;
    const std::vector<std::string> args = {"sweep", path("heavy.toml"), "--vary", "contacts.damping=1,2,3,4,5,6",
                                           "--jobs", "2", "--threads-per-run", "1"};
    const struct {
        int after_ms;   ///< after the header line
        int signals;
        int gap_ms;     ///< between the two
    } moments[] = {{0, 2, 0},     {0, 2, 20},   {0, 1, 0},    {300, 2, 20}, {900, 2, 20},
                   {1000, 1, 0},  {1100, 2, 20}, {1600, 2, 0}, {2600, 1, 0}};
    int index = 0;
    for (const auto& moment : moments) {
        const std::string out = "cut" + std::to_string(index++);
        std::vector<std::string> argv = args;
        argv.insert(argv.end(), {"-o", path(out)});
        const pid_t sweep = start(argv);
        ASSERT_GT(sweep, 0);
        // After the header: the sweep has checked everything and is about to start runs.
        for (int i = 0; i < 4000 && !contains(readText(path(".bg-stdout")), "to do"); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        std::this_thread::sleep_for(std::chrono::milliseconds(moment.after_ms));
        for (int k = 0; k < moment.signals; ++k) {
            if (k > 0) std::this_thread::sleep_for(std::chrono::milliseconds(moment.gap_ms));
            ::kill(sweep, SIGINT);
        }
        int status = 0;
        ASSERT_EQ(::waitpid(sweep, &status, 0), sweep);
        const std::string err = readText(path(".bg-stderr")), stdout_text = readText(path(".bg-stdout"));
        const std::string what = "SIGINT x" + std::to_string(moment.signals) + " " + std::to_string(moment.after_ms) +
                                 " ms after the header\nstdout:\n" + stdout_text + "stderr:\n" + err;
        ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << "; " << what;
        const Table t = readCsv(m_dir / out / "summary.csv");
        ASSERT_EQ(t.rows.size(), 6u) << what;
        std::map<std::string, std::string> in_summary;
        for (std::size_t i = 0; i < t.rows.size(); ++i)
            if (t.at(i, "status") != "pending") in_summary[t.at(i, "run")] = t.at(i, "status");
        EXPECT_EQ(in_summary, reportedRuns(stdout_text)) << what;
        if (WEXITSTATUS(status) == 130) {
            EXPECT_CONTAINS(err, "particles sweep: stopped by signal 2;");
            EXPECT_CONTAINS(err, std::to_string(6 - in_summary.size()) + " runs unfinished");
            for (const auto& [run, status_text] : in_summary) EXPECT_EQ(status_text, "ok") << run << "; " << what;
        } else {
            EXPECT_EQ(WEXITSTATUS(status), 0) << what;
            EXPECT_EQ(in_summary.size(), 6u) << "exit 0 only when every run is done; " << what;
        }
    }
}

/// Runs scripts/plot-sweep with matplotlib's savefig watched; returns "<xscale>\n<title>".
std::string plotAxes(const std::string& args, const std::string& folder) {
    const std::string check = folder + "/check_axes.py";
    std::ofstream(check) << R"(import runpy, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.figure
seen = []
save = matplotlib.figure.Figure.savefig
def watched(self, *args, **kwargs):
    seen.append((self.axes[0].get_xscale(), self.axes[0].get_title()))
    return save(self, *args, **kwargs)
matplotlib.figure.Figure.savefig = watched
script = sys.argv[1]
sys.argv = [script] + sys.argv[2:]
try:
    runpy.run_path(script, run_name="__main__")
except SystemExit as e:
    if e.code:
        raise
with open(sys.stdout.fileno(), "w", closefd=False) as out:
    out.write(seen[0][0] + "\n" + seen[0][1] + "\n" if seen else "no figure\n")
)";
    const std::string command = "/usr/bin/python3 " + quote(check) + " " + quote(kSourceDir + "/scripts/plot-sweep") +
                                " " + args + " 2>&1";
    std::string text;
    if (FILE* pipe = ::popen(command.c_str(), "r")) {
        char buffer[4096];
        while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
        ::pclose(pipe);
    }
    // Drop the line with the PNG's path that plot-sweep prints first.
    const std::size_t png = text.find(".png\n");
    return png == std::string::npos ? text : text.substr(png + 5);
}

TEST_F(SweepCli, PlotSweepUsesALogAxisForLogSpacedValuesAndNotesUnequalSimTimes) {
    if (::access("/usr/bin/python3", X_OK) != 0 || std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") != 0)
        GTEST_SKIP() << "no /usr/bin/python3 with matplotlib (python3-matplotlib)";
    const auto csv = [&](const std::string& name, const std::vector<std::string>& x, const std::vector<std::string>& t) {
        std::ofstream f(path(name));
        f << "index,run,k,seed,status,message,dt,sim_time,kinetic_energy\n";
        for (std::size_t i = 0; i < x.size(); ++i)
            f << i << ",r" << i << "," << x[i] << ",1,ok,,0.001," << t[i] << "," << i + 1 << "\n";
        return path(name);
    };
    const std::vector<std::string> same = {"2", "2.0005", "2", "2"};
    // Ratios of 2 over less than a decade: log-spaced, yet under the old "two decades" rule.
    std::string axes = plotAxes(quote(csv("geometric.csv", {"1", "2", "4", "8"}, same)) + " --x k --y kinetic_energy -o " +
                                           quote(path("a.png")), m_dir.string());
    EXPECT_EQ(axes.substr(0, 4), "log\n") << axes;
    EXPECT_FALSE(contains(axes, "different times")) << "within one dt: " << axes;
    axes = plotAxes(quote(csv("linear.csv", {"1", "2", "3", "4"}, same)) + " --x k --y kinetic_energy -o " +
                               quote(path("b.png")), m_dir.string());
    EXPECT_EQ(axes.substr(0, 7), "linear\n") << axes;
    axes = plotAxes(quote(csv("linear.csv", {"1", "2", "4", "8"}, same)) + " --x k --y kinetic_energy --linx -o " +
                               quote(path("c.png")), m_dir.string());
    EXPECT_EQ(axes.substr(0, 7), "linear\n") << "--linx wins: " << axes;
    // Runs that end at different times: the title says so, with the range.
    axes = plotAxes(quote(csv("times.csv", {"1", "2", "3"}, {"7.31", "4.99", "5.38"})) +
                               " --x k --y kinetic_energy -o " + quote(path("d.png")), m_dir.string());
    EXPECT_CONTAINS(axes, "runs end at different times: sim_time 4.99 to 7.31 s");

    // A sweep's log: range of two values (no ratio to see): sweep.json says it.
    ASSERT_EQ(run("sweep " + quote(scene()) + " --vary contacts.stiffness=log:1e4:3e4:2 --steps 50 -o out -q").status, 0);
    axes = plotAxes(quote(path("out")) + " --x contacts.stiffness --y kinetic_energy", m_dir.string());
    EXPECT_EQ(axes.substr(0, 4), "log\n") << axes;
}

} // namespace
} // namespace particles::test
