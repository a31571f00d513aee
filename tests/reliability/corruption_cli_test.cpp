// Issue 18: a trajectory damaged after it was written, through each command that reads one.
// render --from (exit 1) and spawn = "file" (exit 2, a bad input of the scene) refuse a damaged
// last frame, naming the file, the dataset and the frame; run --resume takes the other checkpoint slot when the committed one is
// damaged, says so, and ends bit for bit where an uninterrupted run ends.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "reliability/chunk_damage.hpp"
#include "reliability/cli_process.hpp"
#include "reliability/test_scenes.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;

std::string stateHash(const std::string& out) {
    std::smatch match;
    return std::regex_search(out, match, std::regex("state hash: ([0-9a-f]+)")) ? match[1].str() : "none in: " + out;
}

int committedSlot(const std::string& file) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t g = H5Oopen(f, "/checkpoint", H5P_DEFAULT);
    const hid_t a = H5Aopen(g, "slot", H5P_DEFAULT);
    int slot = -1;
    H5Aread(a, H5T_NATIVE_INT, &slot);
    H5Aclose(a);
    H5Oclose(g);
    H5Fclose(f);
    return slot;
}

class ChecksumCli : public ReliabilityDir {};

TEST_F(ChecksumCli, CorruptTrajectoryRefusedByRenderAndSpawnFallenBackByResume) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string reference = path("reference.h5"), damaged = path("damaged.h5");
    const ChildResult full = runParticles({"run", scene, "--steps", "400", "--every", "100", "-o", reference},
                                          path("full"));
    ASSERT_EQ(full.status, 0) << full.err;
    const ChildResult part = runParticles({"run", scene, "--steps", "300", "--every", "100", "-o", damaged},
                                          path("part"));
    ASSERT_EQ(part.status, 0) << part.err;
    fs::copy_file(damaged, path("frame.h5"));

    // The committed checkpoint (step 300) damaged: resume from step 200, to the same end.
    const int slot = committedSlot(damaged);
    ASSERT_TRUE(slot == 0 || slot == 1);
    damageChunk(damaged, "/checkpoint/slot" + std::to_string(slot) + "/x", {0});
    const ChildResult resumed = runParticles({"run", "--resume", damaged, "--steps", "400"}, path("resume"));
    EXPECT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("fails its Fletcher32 checksum"), std::string::npos) << resumed.err;
    EXPECT_NE(resumed.err.find("resuming from the other checkpoint slot, step 200"), std::string::npos) << resumed.err;
    ASSERT_NE(stateHash(full.out).find("none"), 0u) << full.out;
    EXPECT_EQ(stateHash(resumed.out), stateHash(full.out));
    EXPECT_NE(resumed.out.find("(5 frames)"), std::string::npos) << resumed.out;

    // The last stored frame (frame 3, step 300) damaged.
    const std::string frame = path("frame.h5");
    damageChunk(frame, "/particles/all/position/value", {3, 0, 0});
    const ChildResult render = runParticles({"render", "--from", frame, "--still", path("still.png")}, path("render"));
    EXPECT_EQ(render.status, 1) << render.err;
    for (const std::string& part_of : {frame, std::string("/particles/all/position/value frame 3"),
                                       std::string("Fletcher32")})
        EXPECT_NE(render.err.find(part_of), std::string::npos) << render.err;
    EXPECT_FALSE(fs::exists(path("still.png")));

    const std::string spawn = writeScene("spawn.toml", "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = \"auto\"\nsteps = 10\n\n"
                                                       "[[particles]]\nspawn = \"file\"\nfile = \"frame.h5\"\n");
    const ChildResult spawned = runParticles({"run", spawn, "-o", path("spawned.h5"), "-q"}, path("spawn"));
    // Exit 2 as for any unreadable starting file: the scene's line and key come first.
    EXPECT_EQ(spawned.status, 2) << spawned.err;
    EXPECT_NE(spawned.err.find("spawn.toml:8: particles[0].file"), std::string::npos) << spawned.err;
    EXPECT_NE(spawned.err.find("/particles/all/position/value frame 3 fails its Fletcher32 checksum"), std::string::npos)
        << spawned.err;
    EXPECT_FALSE(fs::exists(path("spawned.h5")));
}

// The per-particle constants were stored without a checksum: in the experiment re-run
// (perf/corruption_experiment.py), spawn = "file" took a damaged /particles/all/mass as it was.
TEST_F(ChecksumCli, DamagedRadiusOrMassIsRefusedByRenderAndSpawn) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const ChildResult made = runParticles({"run", scene, "--steps", "100", "--every", "100", "-o", path("made.h5")},
                                          path("made"));
    ASSERT_EQ(made.status, 0) << made.err;
    const std::string spawn = writeScene("spawn.toml", "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = 1e-4\nsteps = 10\n\n"
                                                       "[[particles]]\nspawn = \"file\"\nfile = \"damaged.h5\"\n");
    for (const std::string dataset : {"/particles/all/radius", "/particles/all/mass"}) {
        SCOPED_TRACE(dataset);
        fs::copy_file(path("made.h5"), path("damaged.h5"), fs::copy_options::overwrite_existing);
        damageChunk(path("damaged.h5"), dataset, {0});
        const ChildResult spawned = runParticles({"run", spawn, "-q"}, path("spawn"));
        EXPECT_EQ(spawned.status, 2) << spawned.err;
        EXPECT_NE(spawned.err.find(dataset + " fails its Fletcher32 checksum"), std::string::npos) << spawned.err;
        if (dataset.find("radius") == std::string::npos) continue; // render draws radii; it reads no mass
        const ChildResult render =
            runParticles({"render", "--from", path("damaged.h5"), "--still", path("still.png")}, path("render"));
        EXPECT_EQ(render.status, 1) << render.err;
        EXPECT_NE(render.err.find(dataset + " fails its Fletcher32 checksum"), std::string::npos) << render.err;
        EXPECT_FALSE(fs::exists(path("still.png")));
    }
}

// A damaged object header (it fails HDF5's own checksum) of an element a reader may do without
// (radius, mass, velocity: another writer's file may have none) was read as absent: spawn =
// "file" then gave the disks the scene's default radius, exit 0 (perf/corruption_experiment.py).
TEST_F(ChecksumCli, DamagedHeaderOfAnOptionalElementIsRefusedNotReadAsAbsent) {
#if H5_VERSION_GE(1, 12, 0)
    GTEST_SKIP() << "finds the header through H5Oget_info2 (HDF5 1.10)";
#else
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const ChildResult made = runParticles({"run", scene, "--steps", "100", "--every", "100", "-o", path("damaged.h5")},
                                          path("made"));
    ASSERT_EQ(made.status, 0) << made.err;
    haddr_t header = HADDR_UNDEF;
    {
        const hid_t f = H5Fopen(path("damaged.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        const hid_t o = H5Oopen(f, "/particles/all/radius", H5P_DEFAULT);
        H5O_info_t info{};
        if (H5Oget_info2(o, &info, H5O_INFO_BASIC) >= 0) header = info.addr;
        H5Oclose(o);
        H5Fclose(f);
    }
    ASSERT_NE(header, HADDR_UNDEF);
    {
        std::fstream io(path("damaged.h5"), std::ios::in | std::ios::out | std::ios::binary);
        io.seekp(static_cast<std::streamoff>(header + 40)); // inside its dataspace message
        io.put('\x5a');
    }
    const std::string spawn = writeScene("spawn.toml", "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = 1e-4\nsteps = 10\n\n"
                                                       "[[particles]]\nspawn = \"file\"\nfile = \"damaged.h5\"\n");
    const ChildResult spawned = runParticles({"run", spawn, "-q"}, path("spawn"));
    EXPECT_EQ(spawned.status, 2) << spawned.err;
    EXPECT_NE(spawned.err.find("cannot open '/particles/all/radius' in '" + path("damaged.h5") + "'"), std::string::npos)
        << spawned.err;
    const ChildResult render =
        runParticles({"render", "--from", path("damaged.h5"), "--still", path("still.png")}, path("render"));
    EXPECT_EQ(render.status, 1) << render.err;
    EXPECT_FALSE(fs::exists(path("still.png")));
#endif
}

} // namespace
} // namespace particles::test
