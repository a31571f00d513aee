// Issue 18: scenes and options that would need more than the machine has are refused before
// anything is allocated: exit 2, a message naming the limit, and a child whose peak resident
// memory (wait4's ru_maxrss) stays that of a small run.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "reliability/cli_process.hpp"
#include "reliability/test_scenes.hpp"

namespace particles::test {
namespace {

/// Peak RSS of a refused command: the program and its libraries (about 60 MiB, measured), no more.
constexpr long kRefusedPeakKib = 200 * 1024;

std::string disks(const std::string& count, const std::string& radius, const std::string& size = "[100.0, 100.0]",
                  const std::string& time = "dt = 1e-4\nsteps = 10\n") {
    return "[world]\nsize = " + size + "\n\n[time]\n" + time + "\n[[particles]]\ncount = " + count +
           "\nradius = " + radius + "\nspawn = \"random\"\nseed = 1\n";
}

class ResourceLimit : public ReliabilityDir {
protected:
    /// Runs `particles ARGS` and expects exit 2 with every one of `parts` in its message.
    void expectRefused(const std::vector<std::string>& args, const std::vector<std::string>& parts) {
        const ChildResult r = runParticles(args, path("child"));
        EXPECT_EQ(r.status, 2) << r.err;
        for (const std::string& part : parts) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
        EXPECT_LT(r.peak_rss_kib, kRefusedPeakKib) << "peak RSS of the refused run";
        EXPECT_FALSE(std::filesystem::exists(path("out.h5"))) << "a refused run wrote its trajectory";
    }
};

TEST_F(ResourceLimit, HugeParticleCountIsRefusedWithTheEstimate) {
    const std::string scene = writeScene("huge.toml", disks("1000000000000", "0.01"));
    expectRefused({"run", scene, "-o", path("out.h5")}, {"huge.toml: this scene needs about", "GiB of memory, more than"});
    expectRefused({"info", scene}, {"huge.toml: this scene needs about"});
}

TEST_F(ResourceLimit, MaxMemoryOptionIsTheLimit) {
    // 200,000 disks: about 8 MiB of engine state by the estimate, over a limit of 4 MiB.
    const std::string scene = writeScene("mid.toml", disks("200000", "0.01", "[1000.0, 1000.0]"));
    expectRefused({"run", scene, "--max-memory", "4M", "-o", path("out.h5")}, {"more than --max-memory 0.00391 GiB"});
    expectRefused({"run", scene, "--max-memory", "lots", "-o", path("out.h5")}, {"--max-memory lots: not a memory size"});
    const ChildResult fits = runParticles({"info", scene, "--max-memory", "1G"}, path("fits"));
    EXPECT_EQ(fits.status, 0) << fits.err;
}

TEST_F(ResourceLimit, GridOfTinyRadiiInAHugeWorldStaysSmall) {
    // Cells of the disks' diameter would number 2.5e25; the grid keeps about 4 per disk instead.
    const std::string scene = writeScene("sparse.toml", disks("100", "1e-6", "[1e7, 1e7]"));
    const ChildResult r = runParticles({"run", scene, "-o", path("sparse.h5"), "-q"}, path("child"));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_LT(r.peak_rss_kib, kRefusedPeakKib);
}

TEST_F(ResourceLimit, RunLengthBeyondTwoToThe53IsRefused) {
    const std::string scene = writeScene("long.toml", disks("100", "0.5", "[100.0, 100.0]", "dt = 1e-4\nsteps = 1000000000000000000\n"));
    expectRefused({"run", scene, "-o", path("out.h5")}, {"long.toml:", "time.steps", "9007199254740992"});
    const std::string short_scene = writeScene("short.toml", disks("100", "0.5"));
    expectRefused({"run", short_scene, "--steps", "1000000000000000000", "-o", path("out.h5")},
                  {"--steps: 1000000000000000000 steps, more than the limit of 2^53"});
}

TEST_F(ResourceLimit, TrajectoryLargerThanTheFileSystemIsRefused) {
    // 10^9 frames of 100 disks: 7.8 TB, more than any test machine's whole disk.
    const std::string scene = writeScene("frames.toml", disks("100", "0.5", "[100.0, 100.0]", "dt = 1e-4\nsteps = 1000000000\n") +
                                                           "\n[output]\nevery = 1\n");
    expectRefused({"run", scene, "-o", path("out.h5")},
                  {"out.h5: the trajectory would take about", "1000000001 frames of 100 particles", "of the whole file system"});
}

TEST_F(ResourceLimit, HugeRenderIsRefusedNamingTheLimit) {
    const std::string scene = writeScene("still.toml", disks("100", "0.5"));
    expectRefused({"render", scene, "--set", "render.width=100000", "--set", "render.height=100000", "--still",
                   path("out.png")},
                  {"render.width: must be <= 16384, got 100000"});
}

} // namespace
} // namespace particles::test
