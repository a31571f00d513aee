// Issue 18: faults while writing what is not the trajectory: `render`'s PNG frames and MP4,
// `sweep`'s summary.csv, the run metrics file. A full disk (ulimit -f with SIGXFSZ ignored:
// EFBIG; a small tmpfs as root: ENOSPC) and the output folder removed while it is written. Each:
// exit 1, a message naming the file and the system's reason, and nothing torn left under a final
// name (every file is written to a temporary name and renamed: render/output_file.hpp,
// sweep::writeFileAtomically), nor a temporary file.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "reliability/fault_fixture.hpp"
#include "reliability/scoped_mount.hpp"

namespace particles::test {
namespace {

const std::string kFrames = " --every 20 --width 320 --height 240 -q";

/// Every file under `folder`, at any depth, whose name holds `part` (temporary files: "partial", "tmp").
std::vector<std::string> leftovers(const std::string& folder, const std::string& part) {
    std::vector<std::string> found;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
        if (it->path().filename().string().find(part) != std::string::npos) found.push_back(it->path().string());
    return found;
}

/// Removes `folder` again and again until `pid` has ended (a writer may recreate files in it
/// while it is removed); returns how it ended.
ChildResult removeWhileRunning(pid_t pid, const std::string& log_base, const std::string& folder,
                               std::chrono::milliseconds after) {
    std::this_thread::sleep_for(after);
    siginfo_t info{};
    do {
        std::error_code ec;
        fs::remove_all(folder, ec);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        info = {};
    } while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0);
    return waitParticles(pid, log_base);
}

TEST_F(Fault, PngFramesOnAFullDiskEndWithWholeFramesOnly) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    // ulimit -f below one frame (about 8 KiB): the first frame fails, and nothing is left.
    const std::string frames = path("limited");
    const ChildResult limited = shell("ulimit -f 8; trap '' XFSZ",
                                      "render " + shellQuote(scene) + " -o " + shellQuote(frames + "/") + " --frames 30" + kFrames);
    EXPECT_EQ(limited.status, 1) << limited.err;
    EXPECT_NE(limited.err.find("cannot write '" + frames + "/frame_000000.png': File too large"), std::string::npos)
        << limited.err;
    EXPECT_EQ(filesIn(frames, ""), std::vector<std::string>{});
    // A tmpfs that fills after some frames: those are whole, the one that did not fit is absent.
    const std::string mount_point = path("tmpfs");
    fs::create_directories(mount_point);
    ScopedMount tmpfs = ScopedMount::tmpfs(mount_point, "size=96k");
    if (!tmpfs.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs (CI runs as root)";
    const ChildResult full = runParticles({"render", scene, "-o", mount_point + "/", "--frames", "60", "--every", "20",
                                           "--width", "320", "--height", "240", "-q"}, path("full"));
    const std::vector<std::string> written = filesIn(mount_point, ".png");
    const std::vector<std::string> hidden = filesIn(mount_point, "");
    const std::string broken = brokenFiles(written);
    tmpfs.unmount();
    EXPECT_EQ(full.status, 1) << full.err;
    EXPECT_NE(full.err.find("No space left on device"), std::string::npos) << full.err;
    ASSERT_FALSE(written.empty()) << full.err;
    EXPECT_LT(written.size(), 60u);
    EXPECT_NE(full.err.find("frame_" + std::string(6 - std::to_string(written.size()).size(), '0') +
                            std::to_string(written.size()) + ".png"), std::string::npos)
        << "the message names the frame that did not fit: " << full.err;
    EXPECT_EQ(hidden.size(), written.size()) << "a temporary file was left";
    EXPECT_EQ(broken, "");
}

TEST_F(Fault, VideoOnAFullDiskIsAbsentNotTruncated) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    fs::create_directories(path("out"));
    const std::string video = path("out") + "/v.mp4";
    // 64 KiB: ffmpeg fails part way (a 200-frame video is about 200 KiB here).
    const ChildResult r = shell("ulimit -f 128; trap '' XFSZ",
                                "render " + shellQuote(scene) + " -o " + shellQuote(video) + " --frames 200" + kFrames);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("while writing '" + video + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_EQ(filesIn(path("out"), ""), std::vector<std::string>{}) << "no video, no temporary file";
}

TEST_F(Fault, RenderOutputFolderRemovedMidRenderSaysWhichFile) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    for (const std::string output : {"frames/", "v.mp4"}) {
        SCOPED_TRACE(output);
        const std::string folder = path("out");
        fs::create_directories(folder);
        const pid_t pid = startParticles({"render", scene, "-o", folder + "/" + output, "--frames", "3000", "--every",
                                          "20", "--width", "320", "--height", "240", "-q"}, path("render"));
        const ChildResult r = removeWhileRunning(pid, path("render"), folder, std::chrono::milliseconds(600));
        EXPECT_EQ(r.status, 1) << r.err;
        EXPECT_NE(r.err.find("'" + folder + "/" + (output == "v.mp4" ? output : "frames/frame_")), std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
    }
}

TEST_F(Fault, RunMetricsOnAFullDiskOrARemovedFolderIsNeverTorn) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const std::string metrics = path("m.json");
    // 1 KiB: the record (the resolved scene in it) is larger. No trajectory: only the metrics.
    const ChildResult limited = shell("ulimit -f 2; trap '' XFSZ",
                                      "run " + shellQuote(scene) + " --steps 100 -q --metrics " + shellQuote(metrics));
    EXPECT_EQ(limited.status, 1) << limited.err;
    EXPECT_NE(limited.err.find("cannot write '" + metrics + "': File too large"), std::string::npos) << limited.err;
    EXPECT_FALSE(fs::exists(metrics));
    EXPECT_EQ(leftovers(m_dir.string(), "tmp"), std::vector<std::string>{});

    fs::create_directories(path("out"));
    const std::string gone = path("out") + "/m.json";
    const pid_t pid = startParticles({"run", scene, "--steps", "30000", "-q", "--metrics", gone}, path("gone"));
    const ChildResult removed = removeWhileRunning(pid, path("gone"), path("out"), std::chrono::milliseconds(100));
    EXPECT_EQ(removed.status, 1) << removed.err;
    EXPECT_NE(removed.err.find("cannot write '" + gone + "': No such file or directory"), std::string::npos)
        << removed.err;
}

TEST_F(Fault, SweepSummaryOnAFullDiskStaysWholeAndTheSweepResumes) {
    const std::string scene = writeScene("sweep.toml", smallBlocksScene(40));
    const std::string dir = path("sweep");
    const std::string sweep = "sweep " + shellQuote(scene) + " --vary contacts.damping=1,2,3,4 --set time.steps=200 -q -o " +
                              shellQuote(dir);
    // 2 KiB: summary.csv with its four pending rows fits, the rows with results do not.
    const ChildResult limited = shell("ulimit -f 4; trap '' XFSZ", sweep);
    EXPECT_EQ(limited.status, 1) << limited.err;
    EXPECT_NE(limited.err.find("cannot write '" + dir + "/summary.csv': File too large"), std::string::npos)
        << limited.err;
    EXPECT_EQ(brokenFiles({dir + "/summary.csv"}), "");
    EXPECT_EQ(leftovers(dir, ".tmp."), std::vector<std::string>{});
    // Room again: --resume finishes it.
    const ChildResult resumed = shell("true", sweep + " --resume");
    EXPECT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_EQ(brokenFiles({dir + "/summary.csv"}), "");
    EXPECT_EQ(fileText(dir + "/summary.csv").find("pending"), std::string::npos);

    // The sweep folder removed while it runs.
    const pid_t pid = startParticles({"sweep", scene, "--vary", "contacts.damping=1,2,3,4,5,6,7,8,9,10,11,12", "--set",
                                      "time.steps=3000", "-q", "-o", path("gone")}, path("gone"));
    const ChildResult removed = removeWhileRunning(pid, path("gone"), path("gone"), std::chrono::milliseconds(300));
    EXPECT_EQ(removed.status, 1) << removed.err;
    EXPECT_NE(removed.err.find("cannot write '" + path("gone") + "/"), std::string::npos) << removed.err;
    EXPECT_NE(removed.err.find("No such file or directory"), std::string::npos) << removed.err;
}

} // namespace
} // namespace particles::test
