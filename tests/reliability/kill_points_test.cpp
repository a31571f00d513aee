// Issue 18: 50 SIGKILLs spread over one run with frames and checkpoints (a frame and a checkpoint
// every 20 steps, 300 disks): over its first 4,000 steps, then it is resumed to its end (8,000).
// The run is killed, checked, resumed, killed again, … 50 times. The kill points are fixed by a seed: the step at which each kill is armed
// (read from the run's progress lines), spread evenly over the run, then 0–12 ms more, so that
// kills land in steps, frames, flushes and checkpoints alike.
//
// After each kill: h5py opens the file and its last complete frame equals the uninterrupted run's
// frame of that step, bit for bit. At the end: the resumed run's state hash is the uninterrupted
// run's, and so is every frame of the file, so each of the 50 resumptions continued bit for bit.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <chrono>
#include <csignal>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "reliability/fault_fixture.hpp"

namespace particles::test {
namespace {

constexpr int kKilledSteps = 4000; // the kills are spread over these steps (201 frames of 300 disks)…
constexpr int kTotalSteps = 8000;  // …of a run this long: a kill that comes late (a loaded machine
                                   // lets the run go on after the step that armed it) cannot find it ended
constexpr int kKills = 50;

bool running(pid_t pid) { // without reaping it
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
}

/// Every frame of `file` equals the frame of the same step in `reference`: "" or what differs.
std::string framesDifferingFrom(const std::string& file, const std::string& reference,
                                const std::string& out) {
    const std::string script =
        "import h5py, numpy, sys\n"
        "f, r = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')\n"
        "n = int(f['particles/all'].attrs['frames'])\n"
        "assert n == int(r['particles/all'].attrs['frames']), 'frames: %d' % n\n"
        "for name in ('position', 'velocity'):\n"
        "    a, b = f['particles/all/' + name], r['particles/all/' + name]\n"
        "    assert numpy.array_equal(a['step'][:n], b['step'][:n]), name + ' steps differ'\n"
        "    for k in range(n):\n"
        "        assert numpy.array_equal(a['value'][k], b['value'][k]), '%s of frame %d differs' % (name, k)\n";
    const int status = std::system(("/usr/bin/python3 -c " + shellQuote(script) + " " + shellQuote(file) + " " +
                                    shellQuote(reference) + " > " + shellQuote(out) + " 2>&1").c_str());
    return status == 0 ? "" : fileText(out);
}

/// `particles ARGS` SIGKILLed at its `write`-th pwrite() (kill_at_write.cpp): whether it was.
bool killedAtWrite(const std::vector<std::string>& args, long write, const std::string& log_base) {
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string saved_asan = asan != nullptr ? asan : "";
    ::setenv("LD_PRELOAD", KILL_AT_WRITE_LIBRARY, 1);
    ::setenv("KILL_AT_WRITE", std::to_string(write).c_str(), 1);
    // An AddressSanitizer build refuses to start with a library preloaded before its runtime.
    ::setenv("ASAN_OPTIONS", (saved_asan + (saved_asan.empty() ? "" : ":") + "verify_asan_link_order=0").c_str(), 1);
    const pid_t pid = startParticles(args, log_base);
    ::unsetenv("LD_PRELOAD"); // not into h5py
    ::unsetenv("KILL_AT_WRITE");
    if (asan != nullptr) ::setenv("ASAN_OPTIONS", saved_asan.c_str(), 1);
    else ::unsetenv("ASAN_OPTIONS");
    return pid > 0 && waitParticles(pid, log_base).signal == SIGKILL;
}

/// The files among `files` whose last committed frame does not read with h5py or differs from
/// the frame of its step in `reference`: "" when there is none, else one line for each.
std::string unreadableLastFrames(const std::vector<std::string>& files, const std::string& reference,
                                 const std::string& out) {
    const std::string script =
        "import h5py, numpy, sys\n"
        "r = h5py.File(sys.argv[1], 'r')\n"
        "steps = list(r['particles/all/position/step'][:])\n"
        "for name in sys.argv[2:]:\n"
        "    try:\n"
        "        with h5py.File(name, 'r') as f:\n"
        "            n = int(f['particles/all'].attrs['frames'])\n"
        "            k = steps.index(int(f['particles/all/position/step'][n - 1]))\n"
        "            for s in ('position', 'velocity'):\n"
        "                v = 'particles/all/' + s + '/value'\n"
        "                assert numpy.array_equal(f[v][n - 1], r[v][k]), s + ' differs from the reference'\n"
        "    except Exception as e:\n"
        "        print(name, e)\n";
    std::string command = "/usr/bin/python3 -c " + shellQuote(script) + " " + shellQuote(reference);
    for (const std::string& file : files) command.append(" ").append(shellQuote(file));
    command.append(" > ").append(shellQuote(out)).append(" 2>&1");
    const int status = std::system(command.c_str());
    return status == 0 ? fileText(out) : "h5py failed: " + fileText(out);
}

// A run killed at each write of one frame and its checkpoint (the 46 pwrite() calls from the 400th,
// frame 8), resumed, and killed again at the 80th write of the resumed run, a frame later. HDF5
// (1.10.8) does not write the end of allocation that the resume extends over what the killed
// flush left (H5Fincrement_filesize) to the superblock, and the resumed run put its next frame in
// the space that cutting those rows freed: the writer before the fix left that frame past the
// recorded end at write 405 ("addr overflow", docs/reliability.md). Every file, killed once or
// twice, must read its last committed frame, equal to the uninterrupted run's.
TEST_F(Fault, KillsAtEachWriteOfAFrameAndAfterItsResumeLeaveTheLastFrameReadable) {
    constexpr long kFirstWrite = 400, kWrites = 46, kWriteOfResumedRun = 80;
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    reference(scene, 2000);
    std::vector<std::string> files;
    for (long write = kFirstWrite; write < kFirstWrite + kWrites; ++write) {
        SCOPED_TRACE("killed at write " + std::to_string(write));
        const std::string killed = path("killed_" + std::to_string(write) + ".h5");
        ASSERT_TRUE(killedAtWrite({"run", scene, "--every", "20", "--steps", "2000", "-o", killed}, write,
                                  path("first")));
        const std::string resumed = path("resumed_" + std::to_string(write) + ".h5");
        fs::copy_file(killed, resumed);
        ASSERT_TRUE(killedAtWrite({"run", "--resume", resumed, "--steps", "2000"}, kWriteOfResumedRun,
                                  path("second")));
        files.insert(files.end(), {killed, resumed});
    }
    EXPECT_EQ(unreadableLastFrames(files, path("reference.h5"), path("last_frames.out")), "");
}

TEST_F(Fault, FiftySigkillsOfOneRunEachLeaveAReadableFileThatResumesBitForBit) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string hash = reference(scene, kTotalSteps);
    std::mt19937 random(18);
    std::uniform_int_distribution<int> extra_ms(0, 12);
    std::vector<long> armed_at;
    for (int k = 0; k < kKills; ++k) // evenly spread over 2 % … 98 % of the run, jittered by a frame
        armed_at.push_back(std::lround(kKilledSteps * (0.02 + 0.96 * k / (kKills - 1))) +
                           std::uniform_int_distribution<int>(-10, 10)(random));

    const std::string file = path("killed.h5");
    const std::vector<std::string> tail{"--steps", std::to_string(kTotalSteps), "--progress-every", "0.25%"};
    int survived = 0;
    long previous_checkpoint = -1;
    for (int k = 0; k < kKills; ++k) {
        SCOPED_TRACE("kill " + std::to_string(k) + ", armed at step " + std::to_string(armed_at[k]));
        std::vector<std::string> args = k == 0 ? std::vector<std::string>{"run", scene, "--every", "20", "-o", file}
                                               : std::vector<std::string>{"run", "--resume", file};
        args.insert(args.end(), tail.begin(), tail.end());
        const pid_t pid = startParticles(args, path("segment"));
        ASSERT_GT(pid, 0);
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (running(pid) && lastProgressStep(fileText(path("segment.err"))) < armed_at[k] &&
               std::chrono::steady_clock::now() < give_up)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        std::this_thread::sleep_for(std::chrono::milliseconds(extra_ms(random)));
        ::kill(pid, SIGKILL);
        const ChildResult r = waitParticles(pid, path("segment"));
        ASSERT_EQ(r.signal, SIGKILL) << "the run ended by itself (status " << r.status << "): " << r.err << r.out;
        const std::string view = h5pyView(file); // "FRAMES STEP CHECKPOINT_STEP"
        EXPECT_EQ(view.rfind("error", 0), std::string::npos) << view;
        std::istringstream fields(view);
        long frames = 0, step = 0, checkpoint = 0;
        fields >> frames >> step >> checkpoint;
        EXPECT_EQ(checkpoint % 20, 0) << view;
        EXPECT_GE(checkpoint, previous_checkpoint) << view; // a resumption never loses what a kill kept
        previous_checkpoint = checkpoint;
        survived += !HasFailure();
    }
    EXPECT_EQ(survived, kKills);
    expectResumesBitForBit(file, kTotalSteps, hash);
    EXPECT_EQ(framesDifferingFrom(file, path("reference.h5"), path("frames.out")), "");
}

} // namespace
} // namespace particles::test
