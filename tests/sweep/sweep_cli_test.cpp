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
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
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
                                            "status", "message", "particles", "steps"};
    ASSERT_GE(t.header.size(), first.size());
    EXPECT_EQ(std::vector<std::string>(t.header.begin(), t.header.begin() + 9), first);
    for (const char* metric : {"kinetic_energy", "total_energy", "energy_drift", "max_overlap", "contact_count",
                               "top_height", "wall_s", "particle_steps_per_s"})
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
    EXPECT_NE(ta.at(0, "top_height"), ta.at(1, "top_height"));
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

} // namespace
} // namespace particles::test
