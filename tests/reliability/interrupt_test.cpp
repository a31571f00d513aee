// Issue 18: SIGINT and SIGTERM at ten points of `render` (PNG frames and MP4) and of `sweep`,
// spread over the first 60 % of the command's length (measured first, uninterrupted) by a fixed
// seed. After each: the process ended by itself (never killed by the signal), its exit status says it was stopped
// (128 + the signal), and it left only whole files: PNGs that decode, an MP4 that is complete
// (every frame decodes, as many as it says it holds) or absent, a summary.csv of whole rows and
// metrics.json files that parse; no temporary file. (`run`: Cli.StopBySigterm… and SweepCli's.)

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <functional>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "reliability/fault_fixture.hpp"

namespace particles::test {
namespace {

constexpr int kPoints = 10;

/// One interruption: the command started, the signal sent `after` it.
struct Interrupted {
    ChildResult result;
    int signal = 0;
    bool finished_first = false; ///< it had ended (exit 0) before the signal was due
};

Interrupted interruptAfter(const std::vector<std::string>& args, const std::string& log_base,
                           std::chrono::microseconds after, int signal) {
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = startParticles(args, log_base);
    std::this_thread::sleep_until(start + after);
    Interrupted i;
    i.signal = signal;
    siginfo_t info{};
    const bool running =
        ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
    if (running) ::kill(pid, signal);
    i.result = waitParticles(pid, log_base);
    i.finished_first = !running;
    return i;
}

/// The points: one in each tenth of 60 % of `length`, at a seeded place in it, SIGINT or SIGTERM.
/// 60 %: the length is measured once, and the machine's load (shared, ctest -j2) may then drop.
std::vector<std::pair<std::chrono::microseconds, int>> points(std::chrono::microseconds length, unsigned seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> within(0.0, 1.0);
    std::vector<std::pair<std::chrono::microseconds, int>> out;
    for (int k = 0; k < kPoints; ++k) {
        const double at = 0.6 * (k + within(random)) / kPoints;
        out.emplace_back(std::chrono::microseconds(static_cast<long>(at * static_cast<double>(length.count()))),
                         within(random) < 0.5 ? SIGINT : SIGTERM);
    }
    return out;
}

std::chrono::microseconds timed(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
}

std::string describe(const Interrupted& i, std::chrono::microseconds at) {
    return "signal " + std::to_string(i.signal) + " at " + std::to_string(at.count() / 1000) + " ms; status " +
           std::to_string(i.result.status) + ", killed by " + std::to_string(i.result.signal) + "; stderr: " + i.result.err;
}

/// A signal in the first milliseconds, before the command installs its handlers, ends it with
/// the default action: allowed only when it had written nothing (the shell's $? is 128 + n too).
bool endedBeforeItsHandlers(const Interrupted& i, const std::vector<std::string>& written) {
    if (i.result.signal == 0) return false;
    EXPECT_EQ(i.result.signal, i.signal);
    EXPECT_EQ(written, std::vector<std::string>{}) << "killed by the signal after it had written";
    return true;
}

/// "after N frames" of render's stop message, 0 for "before the first frame", −1 when absent.
long framesSaid(const std::string& err) {
    std::smatch m;
    if (std::regex_search(err, m, std::regex("stopped by signal [0-9]+ after ([0-9]+) frames"))) return std::stol(m[1]);
    return err.find("before the first frame; nothing written") != std::string::npos ? 0 : -1;
}

TEST_F(Fault, SignalsAtTenPointsOfRenderLeaveOnlyWholeFiles) {
    const std::string scene = writeScene("small.toml", smallBlocksScene(150));
    const auto render = [&](const std::string& output) {
        return std::vector<std::string>{"render", scene, "-o", output, "--frames", "150", "--every", "20",
                                        "--width", "320", "--height", "240", "-q"};
    };
    const auto length = timed([&] { EXPECT_EQ(runParticles(render(path("whole.mp4")), path("whole")).status, 0); });
    int interrupted = 0;
    int k = 0;
    for (const auto& [at, signal] : points(length, 18)) {
        const bool video = k++ % 2 == 1;
        const std::string folder = path("out" + std::to_string(k));
        fs::create_directories(folder);
        const std::string output = video ? folder + "/v.mp4" : folder + "/";
        const Interrupted i = interruptAfter(render(output), path("render"), at, signal);
        SCOPED_TRACE((video ? "mp4, " : "png, ") + describe(i, at));
        const std::vector<std::string> files = filesIn(folder, "");
        EXPECT_EQ(brokenFiles(files), "");
        if (endedBeforeItsHandlers(i, files)) {
            ++interrupted;
            continue;
        }
        if (i.finished_first) {
            EXPECT_EQ(i.result.status, 0);
            EXPECT_EQ(files.size(), video ? 1u : 150u);
            continue;
        }
        ++interrupted;
        EXPECT_EQ(i.result.status, 128 + signal);
        const long said = framesSaid(i.result.err);
        EXPECT_GE(said, 0);
        if (video) {
            EXPECT_EQ(files, said == 0 ? std::vector<std::string>{} : std::vector<std::string>{output});
            if (said > 0) { // a complete video of the frames it reports
                EXPECT_EQ(brokenFiles({output}), "");
                const std::string frames = std::string(output).append(" ").append(std::to_string(said)).append(" frames");
                EXPECT_NE(fileText(path("whole_files.out")).find(frames), std::string::npos) << fileText(path("whole_files.out"));
            }
        } else {
            EXPECT_EQ(static_cast<long>(files.size()), said); // frame_000000.png … one per frame it reports
        }
    }
    EXPECT_GE(interrupted, 4) << "points fall inside the render (" << length.count() / 1000 << " ms)";
}

TEST_F(Fault, SignalsAtTenPointsOfSweepLeaveOnlyWholeFiles) {
    const std::string scene = writeScene("sweep.toml", smallBlocksScene(40));
    const auto sweep = [&](const std::string& dir) {
        return std::vector<std::string>{"sweep", scene, "--vary", "contacts.damping=1,2,3,4,5,6,7,8", "--set",
                                        "time.steps=1500", "--jobs", "2", "-q", "-o", dir};
    };
    const auto length = timed([&] { EXPECT_EQ(runParticles(sweep(path("whole")), path("whole")).status, 0); });
    int interrupted = 0, k = 0;
    for (const auto& [at, signal] : points(length, 1818)) {
        const std::string dir = path("sweep" + std::to_string(k++));
        const Interrupted i = interruptAfter(sweep(dir), path("sweep"), at, signal);
        SCOPED_TRACE(describe(i, at));
        std::vector<std::string> files = filesIn(dir, ".csv");
        std::error_code none;
        for (auto entry = fs::recursive_directory_iterator(dir, none); !none && entry != fs::recursive_directory_iterator();
             entry.increment(none)) {
            const std::string name = entry->path().filename().string();
            EXPECT_EQ(name.find(".tmp."), std::string::npos) << entry->path();
            if (name == "metrics.json") files.push_back(entry->path().string());
        }
        EXPECT_EQ(brokenFiles(files), "");
        if (endedBeforeItsHandlers(i, filesIn(dir, ""))) {
            ++interrupted;
            continue;
        }
        if (i.finished_first) {
            EXPECT_EQ(i.result.status, 0);
            continue;
        }
        ++interrupted;
        EXPECT_EQ(i.result.status, 128 + signal);
        EXPECT_NE(i.result.err.find("particles sweep: stopped by signal " + std::to_string(signal)), std::string::npos);
    }
    EXPECT_GE(interrupted, 4) << "points fall inside the sweep (" << length.count() / 1000 << " ms)";
}

} // namespace
} // namespace particles::test
