// `particles scale` end to end: the binary run as a user runs it (tables, CSV, exit codes).

#include <gtest/gtest.h>

#include <unistd.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scale/scaling_model.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = PARTICLES_BINARY;
const std::string kSourceDir = PARTICLES_SOURCE_DIR;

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

/// Splits one CSV line (RFC 4180 quotes).
std::vector<std::string> fields(const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
            else if (c == '"') quoted = false;
            else out.back() += c;
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.emplace_back();
        } else {
            out.back() += c;
        }
    }
    return out;
}

struct Csv {
    std::vector<std::string> header;
    std::vector<std::map<std::string, std::string>> rows;
};

Csv readCsv(const fs::path& path) {
    Csv csv;
    std::istringstream in(readText(path));
    std::string line;
    if (!std::getline(in, line)) return csv;
    csv.header = fields(line);
    while (std::getline(in, line)) {
        const auto f = fields(line);
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < f.size() && i < csv.header.size(); ++i) row[csv.header[i]] = f[i];
        row["#fields"] = std::to_string(f.size());
        csv.rows.push_back(row);
    }
    return csv;
}

struct Result {
    int status = -1;
    std::string out, err;
    std::string all() const { return "stdout:\n" + out + "\nstderr:\n" + err; }
};

class ScaleCli : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "particles-scale-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(m_dir, ec);
    }
    std::string path(const std::string& name) const { return (m_dir / name).string(); }
    std::string scene(const std::string& name, const std::string& toml) const {
        std::ofstream(m_dir / name) << toml;
        return path(name);
    }
    /// Runs `particles ARGS` in the test folder, with `env` ("NAME=value …") before it.
    Result run(const std::string& args, const std::string& env = "") const {
        const std::string command = "cd " + quote(m_dir.string()) + " && " + env + (env.empty() ? "" : " ") + quote(kBinary) +
                                    " " + args + " > .stdout 2> .stderr < /dev/null";
        const int raw = std::system(command.c_str());
        Result r;
        if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
        r.out = readText(m_dir / ".stdout");
        r.err = readText(m_dir / ".stderr");
        return r;
    }

    fs::path m_dir;
};

const char* kSmall = R"(
[world]
size = [400.0, 25.0]

[time]
dt = 1e-3

[[particles]]
count = 8000
radius = 0.45
spawn = "hex"
spacing = 1.0
region = [0.0, 0.0, 400.0, 25.0]

[gravity]
acceleration = [0.0, -9.81]

[contacts]
neighbour_list = false   # these tests read the striped path's two colours
stiffness = 2e3
damping = 2.0

[walls]
stiffness = 2e3
damping = 2.0
)";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(ScaleCli, StrongScalingTableCsvAndPrediction) {
    const std::string s = scene("small.toml", kSmall);
    std::string backends;
    for (const auto& b : particles::availableBackends())
        if (b != "serial") backends += (backends.empty() ? "" : ",") + b;
    if (backends.empty()) GTEST_SKIP() << "no parallel backend compiled in";
    const Result r = run("scale " + quote(s) + " --backend " + backends +
                         " --threads 1,2,3 --steps 15 --repeat 3 --warmup 2 --predict 4,16 -o out.csv");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_TRUE(contains(r.out, "strong scaling")) << r.out;
    EXPECT_TRUE(contains(r.out, "machine: ")) << r.out;
    EXPECT_TRUE(contains(r.out, "colour barrier")) << r.out;
    EXPECT_TRUE(contains(r.out, "stripes per colour")) << r.out;
    EXPECT_TRUE(contains(r.out, "prediction for")) << r.out;

    const Csv csv = readCsv(path("out.csv"));
    EXPECT_EQ(csv.header, particles::app::scale::csvColumns());
    int measured = 0;
    std::map<std::string, int> predicted;
    for (const auto& row : csv.rows) {
        EXPECT_EQ(row.at("#fields"), std::to_string(csv.header.size()));
        EXPECT_EQ(row.at("mode"), "strong");
        EXPECT_EQ(row.at("particles"), "8000");
        if (row.at("kind") == "measured") {
            ++measured;
            // Every backend × thread count listed ran with that many threads (oversubscribed: at
            // least the cores' worth; see ScaleRunner.EveryBackendAndThreadCountRunsWithThatManyThreads).
            const int threads = std::stoi(row.at("threads")), seen = std::stoi(row.at("threads_seen"));
            const int cores = std::stoi(row.at("cores"));
            if (row.at("oversubscribed") == "0") {
                EXPECT_EQ(seen, threads) << row.at("backend");
            } else {
                EXPECT_GE(seen, cores) << row.at("backend");
                EXPECT_LE(seen, threads) << row.at("backend");
                EXPECT_GT(threads, cores);
            }
            EXPECT_EQ(row.at("concurrency"), row.at("threads")) << row.at("backend");
            EXPECT_FALSE(row.at("cpu").empty());
            EXPECT_FALSE(row.at("compiler").empty());
            EXPECT_GT(std::stod(row.at("ms_per_step")), 0.0);
            if (row.at("threads") == "1") {
                EXPECT_EQ(row.at("speedup"), "1");
            }
        } else {
            EXPECT_EQ(row.at("kind"), "predicted");
            ++predicted[row.at("backend")];
            EXPECT_GT(std::stod(row.at("efficiency")), 0.0);
        }
    }
    const int backend_count = static_cast<int>(std::count(backends.begin(), backends.end(), ',')) + 1;
    EXPECT_EQ(measured, 3 * backend_count);
    for (const auto& [backend, n] : predicted) EXPECT_EQ(n, 5) << backend; // 1, 2, 3, 4, 16
}

TEST_F(ScaleCli, EveryStageHasItsOwnRowAndColumns) {
    // Drag and the attractor: no fixed "effects" row, each its own row, prediction row and columns.
    const std::string s = scene("effects.toml", std::string(kSmall) + R"(
[drag]
coefficient = 0.1

[attractor]
path = [[0.0, 10.0, 10.0], [1.0, 390.0, 10.0]]
radius = 8.0
strength = 5.0
)");
    const Result r = run("scale " + quote(s) + " --threads 1 --steps 5 --repeat 1 --warmup 0 --predict 2 -o stages.csv");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_TRUE(contains(r.out, "\n  drag ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\n  attractor ")) << r.out;
    EXPECT_FALSE(contains(r.out, "\n  effects ")) << r.out;
    const Csv csv = readCsv(path("stages.csv"));
    EXPECT_EQ(csv.header, particles::app::scale::csvColumns({"drag", "attractor"}));
    ASSERT_EQ(csv.rows.size(), 3u); // measured at 1; predicted at 1 and 2
    for (const auto& row : csv.rows) {
        EXPECT_EQ(row.at("#fields"), std::to_string(csv.header.size()));
        EXPECT_GT(std::stod(row.at("drag_ms")), 0.0) << row.at("kind");
        EXPECT_GT(std::stod(row.at("attractor_ms")), 0.0) << row.at("kind");
        EXPECT_GT(std::stod(row.at("walls_ms")), 0.0) << row.at("kind");
    }
    // scripts/plot-scaling takes its phases from the header, the new columns included.
    if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "/usr/bin/python3 has no matplotlib (Debian: python3-matplotlib)";
    const std::string plot = "/usr/bin/python3 " + quote(kSourceDir + "/scripts/plot-scaling") + " " +
                             quote(path("stages.csv")) + " -o " + quote(path("stages.png")) + " > /dev/null";
    ASSERT_EQ(std::system(plot.c_str()), 0);
    EXPECT_EQ(readText(path("stages.png")).substr(1, 3), "PNG");
}

TEST_F(ScaleCli, WeakScalingGrowsTheScene) {
    const std::string s = scene("small.toml", kSmall);
    const Result r = run("scale " + quote(s) + " --weak --threads 1,2 --steps 5 --repeat 1 --warmup 0 -o weak.csv");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_TRUE(contains(r.out, "weak scaling")) << r.out;
    const Csv csv = readCsv(path("weak.csv"));
    ASSERT_EQ(csv.rows.size(), 2u);
    EXPECT_EQ(csv.rows[0].at("particles"), "8000");
    EXPECT_EQ(csv.rows[1].at("particles"), "16000");
    EXPECT_EQ(csv.rows[1].at("growth"), "2");
    EXPECT_EQ(std::stod(csv.rows[1].at("world_w")), 800.0);
    // Twice the columns, give or take the rounding of world / cell size.
    EXPECT_GE(std::stoi(csv.rows[1].at("stripes")), 2 * std::stoi(csv.rows[0].at("stripes")));
    EXPECT_LE(std::stoi(csv.rows[1].at("stripes")), 2 * std::stoi(csv.rows[0].at("stripes")) + 1);
    EXPECT_EQ(csv.rows[1].at("mode"), "weak");
}

TEST_F(ScaleCli, WeakRefusesAListGroup) {
    const std::string s = scene("list.toml", std::string(kSmall) + R"(
[[particles]]
spawn = "list"
positions = [[5.0, 24.0], [7.0, 24.0]]
radius = 0.45
)");
    const Result r = run("scale " + quote(s) + " --weak --threads 1,2 --steps 5 -o never.csv");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_TRUE(contains(r.err, "spawn = \"list\"")) << r.err;
    EXPECT_TRUE(contains(r.err, "particles[1]")) << r.err;
    EXPECT_FALSE(fs::exists(path("never.csv")));
}

TEST_F(ScaleCli, BadUsage) {
    const std::string s = scene("small.toml", kSmall);
    for (const char* args : {"--threads 1,x", "--threads 0", "--backend nope", "--steps 0", "--repeat 0", "--predict 4,a"}) {
        const Result r = run("scale " + quote(s) + " " + args);
        EXPECT_EQ(r.status, 2) << args << "\n" << r.all();
        EXPECT_TRUE(contains(r.err, "particles: error:")) << args << "\n" << r.err;
    }
    const Result missing = run("scale");
    EXPECT_EQ(missing.status, 2);
    const Result overwrite = run("scale " + quote(s) + " -o " + quote(s));
    EXPECT_EQ(overwrite.status, 2) << overwrite.all();
    EXPECT_TRUE(contains(overwrite.err, "is also an input")) << overwrite.err;
}

TEST_F(ScaleCli, SerialRunsOneThreadOnly) {
    const std::string s = scene("small.toml", kSmall);
    const Result r = run("scale " + quote(s) + " --backend serial --threads 1,2 --steps 5 --repeat 1 -o serial.csv");
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_TRUE(contains(r.err, "serial runs one thread")) << r.err;
    EXPECT_EQ(readCsv(path("serial.csv")).rows.size(), 1u);
}

TEST_F(ScaleCli, PlotWritesAPng) {
    if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "/usr/bin/python3 has no matplotlib (Debian: python3-matplotlib)";
    const std::string s = scene("small.toml", kSmall);
    const Result r = run("scale " + quote(s) + " --threads 1,2 --steps 5 --repeat 1 --predict --plot scaling.png",
                         "PARTICLES_PLOT_SCALING=" + quote(kSourceDir + "/scripts/plot-scaling"));
    ASSERT_EQ(r.status, 0) << r.all();
    const std::string png = readText(path("scaling.png"));
    ASSERT_GT(png.size(), 1000u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
}

} // namespace
} // namespace particles::test
