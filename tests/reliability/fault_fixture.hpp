#pragma once
// The fixture of the fault-injection tests (Fault.*): the binary run through /bin/sh (ulimit,
// trap), h5py's view of a trajectory, and a resumed run compared with an uninterrupted one.

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "reliability/cli_process.hpp"
#include "reliability/test_scenes.hpp"

namespace particles::test {

namespace fs = std::filesystem;

inline std::string shellQuote(const std::string& s) {
    std::string quoted = "'";
    for (const char c : s) quoted.append(c == '\'' ? std::string("'\\''") : std::string(1, c));
    return quoted.append("'");
}

inline std::string stateHashOf(const std::string& out) {
    std::smatch match;
    return std::regex_search(out, match, std::regex("state hash: ([0-9a-f]+)")) ? match[1].str() : "none";
}

/// The step of the last "progress:" line (`run --progress-every`) in `text`, or −1.
inline long lastProgressStep(const std::string& text) {
    long step = -1;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        std::istringstream fields(line);
        std::string tag;
        long value = 0;
        if (fields >> tag >> value && tag == "progress:") step = value;
    }
    return step;
}

class Fault : public ReliabilityDir {
protected:
    /// `sh -c PREFIX; exec particles ARGS`: status (128 + n for a signal) and stderr.
    ChildResult shell(const std::string& prefix, const std::string& args) const {
        const std::string err = path("shell.err"), out = path("shell.out");
        const std::string command = prefix + "; exec " + shellQuote(PARTICLES_BINARY) + " " + args + " > " +
                                    shellQuote(out) + " 2> " + shellQuote(err) + " < /dev/null";
        const int raw = std::system(("/bin/sh -c " + shellQuote(command)).c_str());
        ChildResult r;
        r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
        r.out = fileText(out);
        r.err = fileText(err);
        return r;
    }

    /// h5py's view of a trajectory: "FRAMES STEP_OF_LAST_FRAME CHECKPOINT_STEP", or the error.
    /// Its last frame must equal, bit for bit, the frame of the same step in reference.h5 when
    /// the test wrote one (reference()): the last complete frame is intact.
    std::string h5pyView(const std::string& file) const {
        const std::string out = path("h5py.out");
        const std::string script =
            "import h5py, numpy, os, sys\n"
            "f = h5py.File(sys.argv[1], 'r')\n"
            "n = int(f['particles/all'].attrs['frames'])\n"
            "p = f['particles/all/position/value'][n - 1]\n"
            "step = int(f['particles/all/position/step'][n - 1])\n"
            "assert numpy.isfinite(p).all()\n"
            "if os.path.exists(sys.argv[2]):\n"
            "    r = h5py.File(sys.argv[2], 'r')\n"
            "    k = list(r['particles/all/position/step'][:]).index(step)\n"
            "    for name in ('position', 'velocity'):\n"
            "        here, there = f['particles/all/' + name + '/value'][n - 1], r['particles/all/' + name + '/value'][k]\n"
            "        assert numpy.array_equal(here, there), name + ' of the last frame differs from the reference'\n"
            "print(n, step, int(f['checkpoint'].attrs['step']))\n";
        const std::string command = "/usr/bin/python3 -c " + shellQuote(script) + " " + shellQuote(file) + " " +
                                    shellQuote(path("reference.h5")) + " > " + shellQuote(out) + " 2>&1";
        const int status = std::system(command.c_str());
        return (status == 0 ? "" : "error: ") + fileText(out);
    }

    /// Resumes `file` to `steps` and expects the reference run's state hash.
    void expectResumesBitForBit(const std::string& file, int steps, const std::string& reference_hash) const {
        const ChildResult resumed =
            runParticles({"run", "--resume", file, "--steps", std::to_string(steps)}, path("resume"));
        EXPECT_EQ(resumed.status, 0) << resumed.err;
        EXPECT_EQ(stateHashOf(resumed.out), reference_hash);
    }

    /// whole_files.py's verdict on `files` (PNG, MP4, CSV, JSON): "" when every one is whole
    /// (its report stays in whole_files.out).
    std::string brokenFiles(const std::vector<std::string>& files) const {
        if (files.empty()) return "";
        std::string command = "/usr/bin/python3 "; // appended piece by piece: GCC 12's -Wrestrict false positive
        command.append(shellQuote(std::string(PARTICLES_SOURCE_DIR) + "/tests/reliability/whole_files.py"));
        for (const std::string& f : files) command.append(" ").append(shellQuote(f));
        const std::string out = path("whole_files.out");
        command.append(" > ").append(shellQuote(out)).append(" 2>&1");
        const int status = std::system(command.c_str());
        return status == 0 ? "" : fileText(out);
    }

    /// The files under `folder` whose names end with `suffix`, sorted; hidden ones included.
    static std::vector<std::string> filesIn(const std::string& folder, const std::string& suffix) {
        std::vector<std::string> found;
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(folder, ec)) {
            const std::string name = entry.path().filename().string();
            if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
                found.push_back(entry.path().string());
        }
        std::sort(found.begin(), found.end());
        return found;
    }

    std::string reference(const std::string& scene, int steps) const {
        const ChildResult r = runParticles({"run", scene, "--steps", std::to_string(steps), "--every", "20", "-o",
                                            path("reference.h5")}, path("reference"));
        EXPECT_EQ(r.status, 0) << r.err;
        return stateHashOf(r.out);
    }
};

} // namespace particles::test
