// `particles accuracy` end to end: the quick study run as CI runs it (CSV with every variant and
// column, PNGs, the printed target table) and bad arguments (exit 2 with a clear message).

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "accuracy/report.hpp"
#include "accuracy/study.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;
using namespace particles::app::accuracy;

const std::string kBinary = PARTICLES_BINARY;

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

struct Result {
    int status = -1;
    std::string output; ///< stdout and stderr
};

Result run(const std::string& args) {
    const fs::path log = fs::temp_directory_path() / ("accuracy_cli_" + std::to_string(::getpid()) + ".log");
    const int raw = std::system((quote(kBinary) + " accuracy " + args + " > " + quote(log.string()) + " 2>&1").c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(log);
    std::ostringstream s;
    s << in.rdbuf();
    r.output = s.str();
    fs::remove(log);
    return r;
}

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

/// The quick study as CI runs it: one run (about 3 s, plus the plots when matplotlib is there),
/// checked whole, since each ctest entry is its own process.
TEST(AccuracyCli, QuickStudyWritesEveryVariantColumnPngAndTheTargetTable) {
    const fs::path dir = fs::temp_directory_path() / ("accuracy_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const bool plots = std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
    const Result result = run("--quick --repeats 5 -o " + quote(dir.string()) + (plots ? "" : " --no-plot"));
    ASSERT_EQ(result.status, 0) << result.output;

    std::ifstream in(dir / "accuracy.csv");
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    const auto header = fields(line);
    EXPECT_EQ(header, csvColumns());
    std::map<std::string, std::set<std::pair<std::string, int>>> seen; // scene → (variant, N_c)
    std::size_t index_status = 0, index_cost = 0;
    for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == "status") index_status = i;
        if (header[i] == "cost_s_per_sim_s") index_cost = i;
    }
    while (std::getline(in, line)) {
        const auto f = fields(line);
        ASSERT_EQ(f.size(), header.size()) << line;
        seen[f[0]].insert({f[1], std::stoi(f[2])});
        if (f[index_status] == "ok") {
            EXPECT_GT(std::stod(f[index_cost]), 0.0) << line;
        }
    }
    // Every scene × variant × N_c of the quick plan is a row.
    for (const auto& s : makeScenarios(true))
        for (const auto& v : s->variants(true))
            for (int n : s->grid(true)) EXPECT_TRUE(seen[s->name()].count({v, n})) << s->name() << " " << v << " " << n;
    EXPECT_GT(fs::file_size(dir / "energy.csv"), 100u);
    EXPECT_TRUE(fs::exists(dir / "targets.md"));
    EXPECT_TRUE(fs::exists(dir / "machine.txt"));

    // The printed answer: the machine and one line per target.
    EXPECT_NE(result.output.find("machine: "), std::string::npos);
    for (const Target& t : targets()) EXPECT_NE(result.output.find(t.label), std::string::npos) << t.label;

    if (plots) {
        for (const char* png : {"work_precision.png", "convergence.png", "energy.png"}) {
            ASSERT_TRUE(fs::exists(dir / png)) << png;
            std::ifstream f(dir / png, std::ios::binary);
            char magic[8] = {};
            f.read(magic, 8);
            EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
            EXPECT_GT(fs::file_size(dir / png), 10000u) << png;
        }
    }
    fs::remove_all(dir);
}

TEST(AccuracyCliArgs, BadArgumentsExitTwoWithAClearMessage) {
    const fs::path file = fs::temp_directory_path() / ("accuracy_not_a_dir_" + std::to_string(::getpid()));
    std::ofstream(file) << "x";
    struct Case {
        std::string args, message;
    };
    for (const Case& c : {Case{"--scenes S9 --no-plot", "unknown scene 'S9'"},
                          Case{"--variants float16 --no-plot", "unknown variant 'float16'"},
                          Case{"--repeats 0", "--repeats"},
                          Case{"--threads -1", "--threads"},
                          Case{"--dpi 5", "--dpi"},
                          Case{"--backend abacus --no-plot", "abacus"},
                          Case{"--no-plot -o " + quote(file.string()), "exists and is not a directory"},
                          Case{"--frobnicate", "frobnicate"}}) {
        const Result r = run(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    }
    fs::remove(file);
}

TEST(AccuracyCliArgs, ListNamesEveryVariantWithItsOverrides) {
    const Result r = run("--list");
    ASSERT_EQ(r.status, 0) << r.output;
    for (const Variant& v : variantCatalogue()) {
        EXPECT_NE(r.output.find(v.name), std::string::npos) << v.name;
        for (const auto& s : v.sets) EXPECT_NE(r.output.find(s), std::string::npos) << s;
    }
}

} // namespace
} // namespace particles::test
