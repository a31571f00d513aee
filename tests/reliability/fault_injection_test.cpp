// Issue 18: faults injected while `particles run` writes its trajectory, and concurrent sweeps.
// After each: the exit status and message say what happened, the file opens with h5py and holds
// its complete frames, and --resume continues it bit for bit (the state hash of an uninterrupted
// run). SIGKILL at random moments is Cli.ResumeAfterRandomSigkillsContinuesBitForBit and
// H5mdTest's kill tests; SIGTERM/SIGINT are Cli.SigtermEndsTheRunCleanly and SweepCli's.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "reliability/fault_fixture.hpp"
#include "reliability/scoped_mount.hpp"

namespace particles::test {
namespace {

constexpr int kSteps = 1200; // 61 frames of 300 disks: 1.27 MB

TEST_F(Fault, FileSizeLimitMidRunKeepsTheFramesAndResumesBitForBit) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string hash = reference(scene, kSteps);
    int survived = 0;
    for (const int kib : {600, 800, 1000, 1200}) { // 4, 16, 29 and 41 of the 61 frames
        SCOPED_TRACE("ulimit -f " + std::to_string(kib));
        const std::string file = path("limited.h5");
        fs::remove(file);
        // SIGXFSZ ignored: the write fails with EFBIG, as on a full disk.
        // POSIX sh counts ulimit -f in blocks of 512 bytes.
        const ChildResult r = shell("ulimit -f " + std::to_string(2 * kib) + "; trap '' XFSZ",
                                    "run " + shellQuote(scene) + " --steps " + std::to_string(kSteps) +
                                        " --every 20 -o " + shellQuote(file));
        EXPECT_EQ(r.status, 1) << r.err;
        EXPECT_NE(r.err.find("cannot write frame"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
        const std::string view = h5pyView(file);
        EXPECT_EQ(view.rfind("error", 0), std::string::npos) << view;
        expectResumesBitForBit(file, kSteps, hash);
        survived += !HasFailure();
    }
    EXPECT_EQ(survived, 4);
}

TEST_F(Fault, FileSizeLimitWithItsSignalEndsTheRunBeforeItWritesAFrame) {
    // SIGXFSZ at its default action: the writer checks the limit before it reserves a frame's
    // blocks (the reservation past the file's size does not), so no write crosses it and the
    // run ends with the full disk's message, not killed by the signal.
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string hash = reference(scene, kSteps);
    const std::string file = path("signalled.h5");
    const ChildResult r = shell("ulimit -f 1400", "run " + shellQuote(scene) + " --steps " + std::to_string(kSteps) +
                                                     " --every 20 -o " + shellQuote(file));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_EQ(r.signal, 0) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--resume continues it"), std::string::npos) << r.err;
    const std::string view = h5pyView(file);
    EXPECT_EQ(view.rfind("error", 0), std::string::npos) << view;
    expectResumesBitForBit(file, kSteps, hash);
}

TEST_F(Fault, FullTmpfsKeepsTheFramesAndResumesBitForBit) {
    const std::string mount_point = path("tmpfs");
    fs::create_directories(mount_point);
    ScopedMount tmpfs = ScopedMount::tmpfs(mount_point, "size=2m");
    if (!tmpfs.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs (CI runs as root)";
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string hash = reference(scene, kSteps);
    // A trajectory larger than the whole (small) file system is refused before it starts (exit 2)...
    const ChildResult refused = runParticles({"run", scene, "--steps", "100000", "--every", "20", "-o",
                                              mount_point + "/big.h5"}, path("big"));
    EXPECT_EQ(refused.status, 2) << refused.err;
    EXPECT_NE(refused.err.find("of the whole file system"), std::string::npos) << refused.err;
    // ...and one that fits when it starts meets a disk that another program fills.
    const std::string file = mount_point + "/full.h5";
    const pid_t pid = startParticles({"run", scene, "--steps", std::to_string(kSteps), "--every", "20", "-o", file},
                                     path("full"));
    // Past the file's creation (a disk that fills during it leaves no trajectory: docs/reliability.md).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    std::error_code ec;
    while ((!fs::exists(file) || fs::file_size(file, ec) < 400000) && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    {
        std::ofstream ballast(mount_point + "/ballast", std::ios::binary);
        const std::string block(4096, 'x');
        while (ballast.write(block.data(), static_cast<std::streamsize>(block.size())) && ballast.flush()) {
        }
    }
    const ChildResult r = waitParticles(pid, path("full"));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    const std::string view = h5pyView(file);
    EXPECT_EQ(view.rfind("error", 0), std::string::npos) << view;
    fs::copy_file(file, path("copied.h5"));
    tmpfs.unmount();
    expectResumesBitForBit(path("copied.h5"), kSteps, hash);
}

TEST_F(Fault, OutputFolderRemovedMidRunStopsTheRunSayingSo) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    fs::create_directories(path("out"));
    const std::string file = path("out") + "/t.h5";
    const pid_t pid = startParticles({"run", scene, "--steps", "2000000", "--every", "20", "-o", file, "-q"}, path("child"));
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!fs::exists(file) && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    fs::remove_all(path("out"));
    const ChildResult r = waitParticles(pid, path("child"));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("was removed or replaced while this run wrote it"), std::string::npos) << r.err;
}

TEST_F(Fault, ClosedPipeOnStdoutEndsQuietly) {
    // `particles info … | head -1` once head has gone: SIGPIPE ends it, with nothing on stderr.
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    for (const char* command : {"info", "run"}) {
        SCOPED_TRACE(command);
        int ends[2];
        ASSERT_EQ(::pipe(ends), 0);
        ::close(ends[0]);
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::dup2(ends[1], 1);
            const int err = ::open(path("pipe.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            ::dup2(err, 2);
            if (std::string(command) == "info")
                ::execl(PARTICLES_BINARY, PARTICLES_BINARY, command, scene.c_str(), static_cast<char*>(nullptr));
            else
                ::execl(PARTICLES_BINARY, PARTICLES_BINARY, command, scene.c_str(), "--steps", "10", static_cast<char*>(nullptr));
            ::_exit(127);
        }
        ::close(ends[1]);
        int raw = 0;
        ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
        EXPECT_TRUE((WIFSIGNALED(raw) && WTERMSIG(raw) == SIGPIPE) || (WIFEXITED(raw) && WEXITSTATUS(raw) == 0)) << raw;
        // Quietly: no error, no exception (progress lines of a run may be there: stderr is open).
        const std::string err = fileText(path("pipe.err"));
        for (const char* noise : {"error", "terminate", "Broken pipe", "Sanitizer"})
            EXPECT_EQ(err.find(noise), std::string::npos) << err;
    }
}

TEST_F(Fault, SecondSweepOnTheSameFolderIsRefused) {
    const std::string scene = writeScene("sweep.toml", smallBlocksScene(40));
    const std::string dir = path("sweep");
    const std::vector<std::string> sweep{"sweep", scene, "--vary", "contacts.damping=1,2", "--set", "time.steps=200",
                                         "-o", dir};
    ASSERT_EQ(runParticles(sweep, path("first")).status, 0);
    // This process holds the folder as a running sweep would.
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    std::vector<std::string> resume = sweep;
    resume.push_back("--resume");
    const ChildResult refused = runParticles(resume, path("second"));
    EXPECT_EQ(refused.status, 2) << refused.err;
    EXPECT_NE(refused.err.find("another sweep is running in this folder"), std::string::npos) << refused.err;
    ::close(fd);
    EXPECT_EQ(runParticles(resume, path("third")).status, 0);
}

} // namespace
} // namespace particles::test
