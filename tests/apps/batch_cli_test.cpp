// End-to-end: what batch jobs and other programs see of `particles` (issue 16): --version and the
// same build info in /h5md/creator and --metrics, the metrics JSON against its schema
// (docs/run-metrics.schema.json, validated by Debian's python3-jsonschema), progress lines when
// stderr is not a terminal, a sweep's params.json, exit 2 for a missing scene, "did you mean" for
// an unknown option, and the generated bash completion.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kBinary = PARTICLES_BINARY;
const std::string kSourceDir = PARTICLES_SOURCE_DIR;

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct Result {
    int status = -1;
    std::string out, err;
};

/// Runs a shell command line in `dir`, stdout and stderr to files (so stderr is not a terminal).
Result shell(const fs::path& dir, const std::string& command) {
    const std::string line = "cd '" + dir.string() + "' && " + command + " >out.txt 2>err.txt";
    const int raw = std::system(line.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = readText(dir / "out.txt");
    r.err = readText(dir / "err.txt");
    return r;
}

int countOf(const std::string& text, const std::string& part) {
    int n = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
    return n;
}

/// "key: value" lines of `particles --version` after the first.
std::map<std::string, std::string> versionFields(const std::string& text) {
    std::map<std::string, std::string> fields;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line))
        if (const auto colon = line.find(": "); colon != std::string::npos)
            fields[line.substr(0, colon)] = line.substr(colon + 2);
    return fields;
}

constexpr const char* kScene = R"([world]
size = [60.0, 40.0]

[time]
steps = 2000

[[particles]]
count = 200
region = [2.0, 2.0, 58.0, 30.0]

[gravity]

[contacts]
damping = 5.0

[walls]
damping = 5.0
)";

class BatchCli : public ::testing::Test {
protected:
    void SetUp() override {
        char pattern[] = "/tmp/particles_batch_XXXXXX";
        ASSERT_NE(mkdtemp(pattern), nullptr);
        m_dir = pattern;
        std::ofstream(m_dir / "scene.toml") << kScene;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }
    Result particles(const std::string& args) const { return shell(m_dir, "'" + kBinary + "' " + args); }
    fs::path m_dir;
};

TEST_F(BatchCli, VersionHasEveryField) {
    const Result r = particles("--version");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "particles 0.1.0");
    const auto f = versionFields(r.out);
    for (const char* key : {"git_commit", "compiler", "build_type", "backends", "simd", "tbb", "openmp", "hdf5", "mesa",
                            "scripts"}) {
        ASSERT_TRUE(f.count(key)) << "no " << key << " in:\n" << r.out;
        EXPECT_FALSE(f.at(key).empty()) << key;
    }
    EXPECT_TRUE(std::regex_match(f.at("git_commit"), std::regex("[0-9a-f]{12}(-dirty)?|unknown"))) << f.at("git_commit");
    EXPECT_TRUE(std::regex_match(f.at("hdf5"), std::regex("[0-9]+\\.[0-9]+\\.[0-9]+"))) << f.at("hdf5");
    EXPECT_NE(f.at("backends").find("serial"), std::string::npos);
    // The contact kernel's Highway targets and this CPU's choice among them, or none.
    EXPECT_TRUE(std::regex_match(f.at("simd"), std::regex("none|[A-Z0-9_]+(,[A-Z0-9_]+)* \\(this CPU: [A-Z0-9_]+\\)")))
        << f.at("simd");
    EXPECT_EQ(f.at("build_type"), PARTICLES_BUILD_TYPE);
    // A build tree finds the source tree's plot scripts (apps/plot_scripts.hpp).
    EXPECT_TRUE(fs::exists(fs::path(f.at("scripts")) / "plot-scaling")) << f.at("scripts");
}

TEST_F(BatchCli, TrajectoryCreatorAndMetricsCarryTheVersionFields) {
    const auto fields = versionFields(particles("--version").out);
    const Result r = particles("run scene.toml --steps 200 -o t.h5 --metrics m.json");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string json = readText(m_dir / "m.json");
    for (const auto& [key, value] : fields) {
        if (key == "scripts") continue; // where this binary finds them, not what it is
        const Result a = shell(m_dir, "h5dump -a /h5md/creator/" + key + " t.h5");
        ASSERT_EQ(a.status, 0) << key << ": " << a.err;
        EXPECT_NE(a.out.find("\"" + value + "\""), std::string::npos) << key << " = " << value << " in:\n" << a.out;
        EXPECT_NE(json.find("\"" + key + "\": \"" + value + "\""), std::string::npos) << key << " in:\n" << json;
    }
}

TEST_F(BatchCli, MetricsFollowTheSchemaAndHoldThePrintedStateHash) {
    const Result r = particles("run scene.toml --threads 2 --metrics m.json");
    ASSERT_EQ(r.status, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("state hash: ([0-9a-f]{16})"))) << r.out;
    const std::string check = "import json, jsonschema, sys\n"
                              "schema = json.load(open(sys.argv[1])); doc = json.load(open(sys.argv[2]))\n"
                              "jsonschema.validate(doc, schema)\n"
                              "print(doc['state_hash'], doc['status'], doc['metrics']['steps'], doc['run']['last_step'],\n"
                              "      [p['name'] for p in doc['phases']][-2:], doc['metrics']['particles'])\n";
    std::ofstream(m_dir / "check.py") << check;
    const Result v = shell(m_dir, "/usr/bin/python3 check.py '" + kSourceDir + "/docs/run-metrics.schema.json' m.json");
    ASSERT_EQ(v.status, 0) << v.err;
    EXPECT_EQ(v.out, m[1].str() + " ok 2000 2000 ['output', 'other'] 200\n");
    // The schema is not a formality: a record without its state hash fails it.
    std::ofstream(m_dir / "broken.py") << "import json; d = json.load(open('m.json')); del d['state_hash'];"
                                          " json.dump(d, open('b.json', 'w'))\n";
    ASSERT_EQ(shell(m_dir, "/usr/bin/python3 broken.py").status, 0);
    EXPECT_NE(shell(m_dir, "/usr/bin/python3 check.py '" + kSourceDir + "/docs/run-metrics.schema.json' b.json").status, 0);
}

TEST_F(BatchCli, MetricsThatWouldReplaceTheSceneAreRefused) {
    const Result r = particles("run scene.toml --metrics scene.toml");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--metrics scene.toml: is also the scene of this run"), std::string::npos) << r.err;
    EXPECT_NE(readText(m_dir / "scene.toml").find("[world]"), std::string::npos);
}

TEST_F(BatchCli, ProgressLinesWhenStderrIsNotATerminalAndNoneWithQuiet) {
    Result r = particles("run scene.toml --progress-every 25%");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(countOf(r.err, "progress:"), 5) << r.err; // the header, then 25, 50, 75, 100 %
    EXPECT_NE(r.err.find("steps_per_s"), std::string::npos) << r.err;
    EXPECT_TRUE(std::regex_search(r.err, std::regex("progress: +1000 +50\\.0 "))) << r.err;
    r = particles("run scene.toml --progress-every 25% -q");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(countOf(r.err, "progress:"), 0) << r.err;
    // By wall time: a run of about two seconds (the pile forming: its first steps of free fall
    // are fast with the neighbour list), a line every 0.2 s.
    r = particles("run '" + kSourceDir + "/apps/scenes/default.toml' --steps 30000 --threads 2 --progress-every 0.2s");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_GE(countOf(r.err, "progress:"), 3) << r.err;
    r = particles("run scene.toml --progress-every 10");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--progress-every 10: give seconds (30s) or a percentage"), std::string::npos) << r.err;
}

TEST_F(BatchCli, SweepWritesParamsJsonPerRun) {
    const Result r = particles("sweep scene.toml --vary contacts.stiffness=1e4,2e4 --vary time.precision=float32 "
                               "--seeds 2 --steps 50 -o sw");
    ASSERT_EQ(r.status, 0) << r.err;
    int folders = 0;
    for (const auto& run : fs::directory_iterator(m_dir / "sw" / "runs")) {
        ++folders;
        const std::string params = readText(run.path() / "params.json");
        EXPECT_TRUE(std::regex_search(params, std::regex("\"contacts.stiffness\": (10000|20000)\\.0,"))) << params;
        EXPECT_NE(params.find("\"time.precision\": \"float32\","), std::string::npos) << params;
        EXPECT_TRUE(std::regex_search(params, std::regex("\"seed\": [0-9]+\n}"))) << params;
    }
    EXPECT_EQ(folders, 4);
}

TEST_F(BatchCli, MissingSceneIsBadUsage) {
    for (const char* command : {"run", "info", "sweep"}) {
        const std::string extra = std::string(command) == "sweep" ? " --vary contacts.stiffness=1 -o out" : "";
        const Result r = particles(std::string(command) + " nope.toml" + extra);
        EXPECT_EQ(r.status, 2) << command << ": " << r.err;
        EXPECT_NE(r.err.find("nope.toml: no such scene file"), std::string::npos) << command << ": " << r.err;
    }
}

TEST_F(BatchCli, UnknownOptionSuggestsTheClosest) {
    Result r = particles("run scene.toml --stepz 10");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("particles: --stepz: did you mean --steps?"), std::string::npos) << r.err;
    r = particles("info scene.toml --thread=2");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("particles: --thread: did you mean --threads?"), std::string::npos) << r.err;
    r = particles("run scene.toml --zzzzzzzzzz");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err; // nothing close
}

/// COMPREPLY of the generated completion for the words of `line` (the last one being completed).
std::string complete(const fs::path& dir, const std::string& line) {
    std::ofstream(dir / "complete.sh") << "source '" << fs::path(kBinary).parent_path().string()
                                       << "/particles.bash-completion'\n"
                                       << "COMP_WORDS=(" << line << ")\nCOMP_CWORD=$((${#COMP_WORDS[@]} - 1))\n"
                                       << "_particles\necho \"${COMPREPLY[*]}\"\n";
    return shell(dir, "bash complete.sh").out;
}

TEST_F(BatchCli, BashCompletionKnowsSubcommandsOptionsAndSceneKeys) {
    EXPECT_EQ(complete(m_dir, "particles sw"), "sweep\n");
    EXPECT_EQ(complete(m_dir, "particles run scene.toml --ste"), "--steps\n");
    EXPECT_NE(complete(m_dir, "particles run --me").find("--metrics"), std::string::npos);
    EXPECT_EQ(complete(m_dir, "particles run --set contacts.sti"), "contacts.stiffness=\n");
    EXPECT_NE(complete(m_dir, "particles sweep x.toml --vary particles.").find("particles.count="), std::string::npos);
    EXPECT_EQ(complete(m_dir, "particles sweep --wor"), "\n"); // the hidden worker mode is not offered
}

} // namespace
