// Issue 18: a file system that turns read-only while `particles run` writes, and a disk that is
// full before the trajectory's first frame. The first needs root (a loop-mounted ext4) and skips
// with the reason where mount is not permitted; the second runs anywhere (ulimit -f), and on a
// small tmpfs as root.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <string>
#include <thread>

#include "reliability/fault_fixture.hpp"
#include "reliability/scoped_mount.hpp"

namespace particles::test {
namespace {

constexpr int kLongSteps = 6000; // 301 frames of 300 disks: about 6 MB, a second or two of writing

/// `sh -c COMMAND` quietly: true when it exits 0.
bool quietly(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()) == 0; }

// ext4 remounts itself read-only after an I/O error (errors=remount-ro); its `abort` option does
// the same on demand. A plain `mount -o remount,ro` is refused (EBUSY) while a file is open for
// writing, so it cannot happen under a running writer. The run is stopped (SIGSTOP) and the file
// system synced before the abort, so the disk holds the file exactly as the run left it at that
// moment, as a power cut would after the sync; the run then meets EROFS at its next write.
TEST_F(Fault, FileSystemTurnedReadOnlyMidRunStopsTheRunAndResumesBitForBit) {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to loop-mount an ext4 image (CI runs as root)";
    const std::string image = path("fs.img"), mount_point = path("ext4");
    fs::create_directories(mount_point);
    if (!quietly("truncate -s 32M " + shellQuote(image) + " && mkfs.ext4 -q -F " + shellQuote(image)))
        GTEST_SKIP() << "mkfs.ext4 (e2fsprogs) cannot make an image here";
    ownMountNamespace(); // the shell's mount is then in it
    if (!quietly("mount -o loop " + shellQuote(image) + " " + shellQuote(mount_point)))
        GTEST_SKIP() << "mount -o loop is not permitted here (no loop devices in this container?)";
    const ScopedMount unmount(mount_point);
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string hash = reference(scene, kLongSteps);
    const std::string file = mount_point + "/t.h5";
    const pid_t pid = startParticles({"run", scene, "--steps", std::to_string(kLongSteps), "--every", "20", "-o", file,
                                      "--progress-every", "1%"}, path("ro"));
    // A third of the way (about 100 frames): the file's size says little, as the writer reserves
    // eight frames' room ahead of each.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (lastProgressStep(fileText(path("ro.err"))) < kLongSteps / 3 && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_EQ(::kill(pid, SIGSTOP), 0);
    {
        const int folder = ::open(mount_point.c_str(), O_RDONLY | O_DIRECTORY);
        ASSERT_EQ(::syncfs(folder), 0);
        ::close(folder);
    }
    const bool turned = quietly("mount -o remount,abort " + shellQuote(mount_point));
    ::kill(pid, SIGCONT);
    const ChildResult r = waitParticles(pid, path("ro"));
    if (!turned) GTEST_SKIP() << "this kernel's ext4 has no abort option (mount -o remount,abort)";
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'" + file + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--resume continues it"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("time = "), std::string::npos) << "HDF5's raw report, not the reason: " << r.err;

    // Remounted read-write (the journal replayed): the frames synced before are all there.
    ASSERT_TRUE(quietly("umount " + shellQuote(mount_point) + " && mount -o loop " + shellQuote(image) + " " +
                        shellQuote(mount_point)));
    const std::string view = h5pyView(file);
    EXPECT_EQ(view.rfind("error", 0), std::string::npos) << view;
    EXPECT_GE(std::atoi(view.c_str()), 90) << view; // frames 0 … 100 at step 2000
    expectResumesBitForBit(file, kLongSteps, hash);
}

// The disk fills while the file is made or before its first frame: exit 1 saying so, and no file
// left under the trajectory's name (it used to stay: 0 bytes, or metadata that no reader opened
// (HDF5: "addr overflow"), or no frame and no checkpoint while the message promised --resume).
void expectNoTrajectory(const ChildResult& r, const std::string& file, const std::string& reason) {
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no trajectory written: nothing is left under '" + file + "'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(file)) << r.err;
}

TEST_F(Fault, FileSizeLimitBeforeTheFirstFrameLeavesNoTrajectory) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    // In the file's creation (superblock, groups, the checkpoint slots) and in frame 0.
    for (const int kib : {1, 8, 24, 64, 120}) {
        SCOPED_TRACE("ulimit -f " + std::to_string(kib) + " KiB");
        const std::string file = path("first.h5");
        const ChildResult r = shell("ulimit -f " + std::to_string(2 * kib) + "; trap '' XFSZ",
                                    "run " + shellQuote(scene) + " --steps 200 --every 20 -o " + shellQuote(file));
        expectNoTrajectory(r, file, "File too large");
    }
}

TEST_F(Fault, FullTmpfsBeforeTheFirstFrameLeavesNoTrajectory) {
    const std::string mount_point = path("tmpfs");
    fs::create_directories(mount_point);
    const ScopedMount tmpfs = ScopedMount::tmpfs(mount_point, "size=1m");
    if (!tmpfs.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs (CI runs as root)";
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    for (const int free_kib : {0, 8, 40, 120}) {
        SCOPED_TRACE(std::to_string(free_kib) + " KiB free");
        const std::string ballast = mount_point + "/ballast", file = mount_point + "/first.h5";
        fs::remove(ballast);
        {
            std::ofstream out(ballast, std::ios::binary);
            const std::string block(1024, 'x');
            for (int k = 0; k < 1024 - free_kib && out.write(block.data(), 1024); ++k) {
            }
        }
        const ChildResult r = runParticles({"run", scene, "--steps", "200", "--every", "20", "-o", file}, path("first"));
        expectNoTrajectory(r, file, "No space left on device");
    }
}

} // namespace
} // namespace particles::test
