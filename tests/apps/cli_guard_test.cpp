// End-to-end guards of the command line that protect the user's files and the process itself:
// an output that is also an input is refused (it would be truncated), absurd thread counts are
// refused before any thread is made.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Outcome {
    int status = -1;
    std::string output;
};

Outcome runParticles(const std::string& args) {
    Outcome o;
    const std::string command = std::string(PARTICLES_BINARY) + " " + args + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return o;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) o.output += buffer;
    const int raw = pclose(pipe);
    o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return o;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

class CliGuard : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() /
                ("particles_cli_guard_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        std::ofstream(m_dir / "small.toml") << "[world]\nsize = [20.0, 20.0]\n[time]\nsteps = 20\n"
                                               "[[particles]]\ncount = 16\nradius = 0.5\nspawn = \"hex\"\n"
                                               "[gravity]\n[contacts]\n[walls]\n";
    }
    void TearDown() override { fs::remove_all(m_dir); }
    std::string path(const std::string& name) const { return (m_dir / name).string(); }
    fs::path m_dir;
};

TEST_F(CliGuard, OutputThatIsTheSceneFileIsRefusedAndTheSceneKept) {
    const std::string before = slurp(path("small.toml"));
    const Outcome o = runParticles("run " + path("small.toml") + " -o " + path("small.toml"));
    EXPECT_EQ(o.status, 2) << o.output;
    EXPECT_NE(o.output.find("is also an input"), std::string::npos) << o.output;
    EXPECT_EQ(slurp(path("small.toml")), before);
}

TEST_F(CliGuard, OutputThatIsTheSpawnFileIsRefusedAndTheFileKept) {
    ASSERT_EQ(runParticles("run " + path("small.toml") + " -q -o " + path("first.h5")).status, 0);
    std::ofstream(m_dir / "again.toml") << "[world]\nsize = [20.0, 20.0]\n[time]\nsteps = 20\n"
                                           "[[particles]]\nspawn = \"file\"\nfile = \"first.h5\"\n"
                                           "[gravity]\n[contacts]\n[walls]\n";
    const std::string before = slurp(path("first.h5"));
    const Outcome o = runParticles("run " + path("again.toml") + " -o " + path("first.h5"));
    EXPECT_EQ(o.status, 2) << o.output;
    EXPECT_NE(o.output.find("would destroy it"), std::string::npos) << o.output;
    EXPECT_EQ(slurp(path("first.h5")), before);
    // The same scene with another output runs.
    EXPECT_EQ(runParticles("run " + path("again.toml") + " -q -o " + path("second.h5")).status, 0);
}

TEST_F(CliGuard, AbsurdThreadCountIsABadUsageNotACrash) {
    for (const char* backend : {"tbb", "openmp"}) {
        const Outcome o = runParticles(std::string("run ") + path("small.toml") + " --backend " + backend +
                                       " --threads 1000000");
        if (o.output.find("not available in this build") != std::string::npos) continue;
        EXPECT_EQ(o.status, 2) << backend << ": " << o.output;
        EXPECT_NE(o.output.find("--threads 1000000: at most"), std::string::npos) << o.output;
    }
}

} // namespace
