// The sweep's plan (apps/sweep/sweep_plan.hpp) and its records (run_record.hpp), without running
// anything: value lists and ranges, the order of combinations, seeds, names, shards, and the
// metrics.json / summary.csv round trip.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "particles/errors.hpp"
#include "sweep/run_record.hpp"
#include "sweep/sweep_plan.hpp"

namespace particles::test {
namespace {

using namespace particles::app::sweep;
using Strings = std::vector<std::string>;

TEST(SweepValues, ListSplitsAtTopLevelCommasOnly) {
    EXPECT_EQ(parseVary("contacts.stiffness=1e4,1e5, 1e6").values, (Strings{"1e4", "1e5", "1e6"}));
    EXPECT_EQ(parseVary("gravity.acceleration=[0,-1],[0, -9.81]").values, (Strings{"[0,-1]", "[0, -9.81]"}));
    EXPECT_EQ(parseVary("walls.sides=[\"left\",\"right\"],[\"bottom\"]").values,
              (Strings{"[\"left\",\"right\"]", "[\"bottom\"]"}));
    EXPECT_EQ(parseVary("time.precision=\"a,b\",float64").values, (Strings{"\"a,b\"", "float64"}));
    EXPECT_EQ(parseVary("contacts.damping=5").values, (Strings{"5"}));
    const Axis axis = parseVary(" contacts.damping = 1,2 ");
    EXPECT_EQ(axis.key, "contacts.damping");
    EXPECT_EQ(axis.spec, " contacts.damping = 1,2 ");
}

TEST(SweepValues, LinearRangeIncludesBothEndsAndRoundsTo15Digits) {
    EXPECT_EQ(expandItem("lin:0:1:5"), (Strings{"0", "0.25", "0.5", "0.75", "1"}));
    EXPECT_EQ(expandItem("lin:0:1:11")[3], "0.3"); // not 0.30000000000000004
    EXPECT_EQ(expandItem("lin:10:40:4"), (Strings{"10", "20", "30", "40"}));
    EXPECT_EQ(expandItem("lin:1:-1:3"), (Strings{"1", "0", "-1"}));
    EXPECT_EQ(expandItem("lin:2.5:7:1"), (Strings{"2.5"}));
    EXPECT_EQ(expandItem("lin:1e-6:3e-6:3"), (Strings{"1e-06", "2e-06", "3e-06"}));
}

TEST(SweepValues, LogRangeIsEvenInLog10AndWholeNumbersAreIntegers) {
    EXPECT_EQ(expandItem("log:1e4:1e6:3"), (Strings{"10000", "100000", "1000000"}));
    EXPECT_EQ(expandItem("log:100:10000:3"), (Strings{"100", "1000", "10000"})); // can set particles.count
    const Strings v = expandItem("log:1:10:3");
    ASSERT_EQ(v.size(), 3u);
    EXPECT_EQ(v[1], "3.16227766016838");
    EXPECT_EQ(expandItem("log:1e-3:1e-1:3"), (Strings{"0.001", "0.01", "0.1"}));
}

TEST(SweepValues, RangesAndListsMix) {
    EXPECT_EQ(parseVary("contacts.damping=0,lin:1:2:2,log:10:100:2").values, (Strings{"0", "1", "2", "10", "100"}));
}

TEST(SweepValues, BadListsAndRangesAreConfigErrorsNamingTheOption) {
    const auto message = [](const std::string& text) {
        try {
            parseVary(text);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    EXPECT_NE(message("contacts.damping=").find("empty"), std::string::npos);
    EXPECT_NE(message("contacts.damping=1,,2").find("empty value"), std::string::npos);
    EXPECT_NE(message("contacts.damping=1,").find("empty value"), std::string::npos);
    EXPECT_NE(message("=1,2").find("expected KEY="), std::string::npos);
    EXPECT_NE(message("contacts.damping").find("expected KEY="), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:0:1").find("lin:START:STOP:COUNT"), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:0:1:0").find("COUNT"), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:0:1:2.5").find("COUNT"), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:a:1:3").find("START 'a'"), std::string::npos);
    EXPECT_NE(message("contacts.damping=log:0:1:3").find("START > 0"), std::string::npos);
    EXPECT_NE(message("contacts.damping=log:1:-1:3").find("STOP > 0"), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:0:1:5").find("(no error)"), std::string::npos);
    EXPECT_NE(message("contacts.damping=lin:0:1:3").find("(no error)"), std::string::npos);
    EXPECT_NE(message("contacts.damping=log:1:2:3").find("(no error)"), std::string::npos);
    EXPECT_EQ(message("contacts.damping=lin:0:1:0").rfind("--vary 'contacts.damping=lin:0:1:0'", 0), 0u);
}

TEST(SweepPlan, CombinationsAreRowMajorWithSeedsInnermost) {
    const Plan plan = makePlan({parseVary("a.x=1,2,3"), parseVary("b.y=p,q")}, 2, 10, 3);
    ASSERT_EQ(plan.runs.size(), 12u);
    // j = combination · K + r; the first axis varies slowest.
    const std::vector<std::pair<std::string, std::string>> expected = {{"1", "p"}, {"1", "q"}, {"2", "p"},
                                                                       {"2", "q"}, {"3", "p"}, {"3", "q"}};
    for (std::size_t j = 0; j < plan.runs.size(); ++j) {
        const RunSpec& run = plan.runs[j];
        EXPECT_EQ(run.index, static_cast<std::int64_t>(j));
        EXPECT_EQ(run.replicate, static_cast<int>(j % 2));
        EXPECT_EQ(run.values, (Strings{expected[j / 2].first, expected[j / 2].second}));
        // seed = S + r·G (+ g for group g)
        EXPECT_EQ(run.seed, 10 + static_cast<std::int64_t>(j % 2) * 3);
        const std::int64_t s = run.seed;
        EXPECT_EQ(run.overrides, (Strings{"a.x=" + run.values[0], "b.y=" + run.values[1], "particles[0].seed=" +
                                          std::to_string(s), "particles[1].seed=" + std::to_string(s + 1),
                                          "particles[2].seed=" + std::to_string(s + 2)}));
    }
}

TEST(SweepPlan, NamesAreIndexedStableAndUnique) {
    const Plan a = makePlan({parseVary("contacts.damping=lin:0:1:11")}, 1, 1, 1);
    const Plan b = makePlan({parseVary("contacts.damping=lin:0:1:11")}, 1, 1, 1);
    std::set<std::string> names;
    for (std::size_t j = 0; j < a.runs.size(); ++j) {
        EXPECT_EQ(a.runs[j].name, b.runs[j].name);
        EXPECT_TRUE(names.insert(a.runs[j].name).second);
        // "<index, zero-padded to the widest>-<8 hex digits>"
        ASSERT_EQ(a.runs[j].name.size(), 2u + 1u + 8u) << a.runs[j].name;
        EXPECT_EQ(a.runs[j].name.substr(0, 3), (j < 10 ? "0" : "") + std::to_string(j) + "-");
    }
    // The hash follows the parameters, not the position: other values, other names.
    const Plan c = makePlan({parseVary("contacts.damping=5,lin:0:1:11")}, 1, 1, 1);
    EXPECT_NE(c.runs[0].name.substr(3), a.runs[0].name.substr(3));
    EXPECT_EQ(c.runs[1].name.substr(3), a.runs[0].name.substr(3));
    EXPECT_EQ(makePlan({parseVary("contacts.damping=0")}, 1, 1, 1).runs[0].name.substr(2),
              a.runs[0].name.substr(3));
    // And the seed is a parameter.
    EXPECT_NE(makePlan({parseVary("contacts.damping=0")}, 1, 2, 1).runs[0].name,
              makePlan({parseVary("contacts.damping=0")}, 1, 1, 1).runs[0].name);
}

TEST(SweepPlan, NoAxisIsOneCombination) {
    const Plan plan = makePlan({}, 3, 1, 1);
    ASSERT_EQ(plan.runs.size(), 3u);
    EXPECT_EQ(plan.runs[2].seed, 3);
}

TEST(SweepPlan, RefusesDuplicateKeysBadSeedsAndHugePlans) {
    EXPECT_THROW(makePlan({parseVary("a.x=1"), parseVary("a.x=2")}, 1, 1, 1), ConfigError);
    EXPECT_THROW(makePlan({parseVary("a.x=1")}, 0, 1, 1), ConfigError);
    EXPECT_THROW(makePlan({parseVary("a.x=1")}, 1, -1, 1), ConfigError);
    EXPECT_THROW(makePlan({parseVary("a.x=lin:0:1:1000"), parseVary("b.x=lin:0:1:1001")}, 1, 1, 1), ConfigError);
}

TEST(SweepPlan, SeedKeysAreRecognised) {
    EXPECT_TRUE(isSeedKey("particles.seed"));
    EXPECT_TRUE(isSeedKey("particles[1].seed"));
    EXPECT_TRUE(isSeedKey("particles.1.seed"));
    EXPECT_FALSE(isSeedKey("particles.count"));
    EXPECT_FALSE(isSeedKey("contacts.seed"));
}

TEST(SweepShard, ParsesIOverNAndSelectsJModN) {
    const Shard s = parseShard("1/4");
    EXPECT_EQ(s.index, 1);
    EXPECT_EQ(s.count, 4);
    EXPECT_TRUE(s.contains(1));
    EXPECT_TRUE(s.contains(5));
    EXPECT_FALSE(s.contains(4));
    EXPECT_TRUE(parseShard("0/1").contains(7));
    for (const char* bad : {"4/4", "-1/4", "1", "a/b", "1/0", "/4", "1/", "1/4/2"})
        EXPECT_THROW(parseShard(bad), ConfigError) << bad;
}

class SweepRecordTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (std::filesystem::temp_directory_path() / "particles-sweep-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        std::filesystem::remove_all(m_dir, ec);
    }
    std::filesystem::path m_dir;
};

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST_F(SweepRecordTest, MetricsRoundTripExactly) {
    RunRecord r;
    r.run = "03-0badcafe";
    r.status = "unstable";
    r.message = "particle 7 left \"the\" world\\ at (1, 2)\tnow";
    r.exit_code = 3;
    r.backend = "tbb";
    r.threads = 4;
    r.metrics["kinetic_energy"] = numberText(0.1 + 0.2);
    r.metrics["contact_count"] = numberText(std::int64_t{42});
    r.metrics["unstable_step"] = numberText(std::int64_t{-5});
    r.metrics["energy_drift"] = numberText(1e-300);
    const auto path = (m_dir / "metrics.json").string();
    writeRecord(path, r);
    const auto back = readRecord(path);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->run, r.run);
    EXPECT_EQ(back->status, r.status);
    EXPECT_EQ(back->message, r.message);
    EXPECT_EQ(back->exit_code, 3);
    EXPECT_EQ(back->backend, "tbb");
    EXPECT_EQ(back->threads, 4);
    EXPECT_EQ(back->metrics, r.metrics);
    EXPECT_EQ(std::stod(back->metrics.at("kinetic_energy")), 0.1 + 0.2); // shortest text, exact double
    EXPECT_EQ(numberText(std::numeric_limits<double>::quiet_NaN()), "");
    // No temporary file is left behind.
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(m_dir), std::filesystem::directory_iterator()), 1);
}

TEST_F(SweepRecordTest, TornOrForeignFilesAreNotResults) {
    const auto path = (m_dir / "metrics.json").string();
    EXPECT_FALSE(readRecord(path).has_value()); // absent
    std::ofstream(path) << "{\n  \"run\": \"x\",\n  \"status\": \"ok\",\n  \"kinetic";
    EXPECT_FALSE(readRecord(path).has_value());
    std::ofstream(path) << "{\"status\": \"pending\"}";
    EXPECT_FALSE(readRecord(path).has_value());
    std::ofstream(path) << "{\"status\": \"ok\"}";
    EXPECT_TRUE(readRecord(path).has_value());
}

TEST_F(SweepRecordTest, ARecordWrittenBeforeTheRenameReadsTopHeightAsMaxHeight) {
    const auto path = (m_dir / "metrics.json").string();
    std::ofstream(path) << "{\"status\": \"ok\", \"top_height\": 98.8, \"particles\": 4000}";
    const auto back = readRecord(path);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->metrics.at("max_height"), "98.8");
    EXPECT_EQ(back->metrics.count("top_height"), 0u) << "no such column any more";
    EXPECT_EQ(back->metrics.count("height_p99"), 0u) << "not measured then: empty, not guessed";
}

TEST_F(SweepRecordTest, SummaryHasOneRowPerRunAndQuotesFields) {
    const Plan plan = makePlan({parseVary("gravity.acceleration=[0,-1],[0,-2]")}, 1, 1, 1);
    std::vector<std::optional<RunRecord>> records(2);
    RunRecord r;
    r.status = "error";
    r.message = "bad \"thing\", twice\nsecond line";
    r.metrics["particles"] = "10";
    records[1] = r;
    const auto path = (m_dir / "summary.csv").string();
    writeSummary(path, plan, records);
    const std::string text = readText(path);
    std::istringstream lines(text);
    std::string header, row0, row1, extra;
    std::getline(lines, header);
    std::getline(lines, row0);
    std::getline(lines, row1);
    EXPECT_FALSE(std::getline(lines, extra));
    EXPECT_EQ(header.rfind("index,run,gravity.acceleration,seed,status,message,warnings,particles,steps,", 0), 0u)
        << header;
    EXPECT_EQ(row0, "0," + plan.runs[0].name + ",\"[0,-1]\",1,pending," + std::string(kMetricColumns.size(), ','));
    EXPECT_EQ(row1.rfind("1," + plan.runs[1].name + ",\"[0,-2]\",1,error,\"bad \"\"thing\"\", twice second line\",,10,", 0),
              0u)
        << row1;
    EXPECT_EQ(csvField("plain"), "plain");
}

} // namespace
} // namespace particles::test
