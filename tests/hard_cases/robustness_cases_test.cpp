// Hard cases that break naive engines outright (docs/numerics.md §3): H1 coincident centres, H3 crowded
// cells against brute force, H4 leaving the box, H9/H12 free fall far from the origin and from
// rest, H10 NaN/inf detection and an unstable run through the `particles` binary.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "hard_cases/hard_support.hpp"
#include "particles/h5md.hpp"

namespace particles::test::hard {
namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// ------------------------------------------------------------------------------------------------
// H1: coincident centres

TEST(HardH01Coincident, PairSeparatesWithinTwentyContactTimesBitIdenticalEverywhere) {
    // h01_coincident_pair.toml. Criterion: no NaN at any step; δ ≤ 1 % R within 20·t_c (ζ = 0.2);
    // bit-identical across repeated runs (and here across every backend × 1…4 threads).
    Snapshot reference;
    double overlap = 0.0;
    for (const BackendConfig& config : allBackendConfigs()) {
        for (int repeat = 0; repeat < 2; ++repeat) {
            TestWorld w = makeHardWorld(hardScene("h01_coincident_pair.toml"), config.backend, config.threads);
            const auto steps = static_cast<std::int64_t>(std::ceil(20.0 * w->timeStepInfo().contact_time / w->dt()));
            Snapshot s;
            for (std::int64_t k = 0; k < steps; ++k) {
                w->advance(1);
                w->snapshot(s);
                ASSERT_TRUE(allFinite(s)) << configName(config) << " step " << k + 1;
            }
            const double d = std::hypot(s.position[2] - s.position[0], s.position[3] - s.position[1]);
            overlap = std::max(overlap, std::max(0.0, 2.0 - d));
            if (reference.position.empty()) {
                reference = s;
                continue;
            }
            EXPECT_TRUE(sameBits(s.position, reference.position)) << configName(config) << " repeat " << repeat;
            EXPECT_TRUE(sameBits(s.velocity, reference.velocity)) << configName(config) << " repeat " << repeat;
        }
    }
    recordFigure("H1", "coincident pair, zeta 0.2: overlap / R after 20 t_c (every backend, bit-identical)", overlap,
                 "<= 0.01");
    EXPECT_LE(overlap, 0.01);
}

TEST(HardH01Coincident, HundredDisksAtOnePointSeparateWithoutNaN) {
    // h01_coincident_100.toml: all 4950 pairs use the fallback normal and start at δ = 2R.
    // Criterion: no NaN at any sample; every overlap ≤ 1 % R by 20·t_c (pair, ζ = 0.2; drag
    // brings the gas to rest); bit-identical on every backend.
    Snapshot reference;
    double worst_overlap = 0.0;
    for (const BackendConfig& config : costlyBackendConfigs()) {
        TestWorld w = makeHardWorld(hardScene("h01_coincident_100.toml"), config.backend, config.threads);
        const auto steps = static_cast<std::int64_t>(std::ceil(20.0 * w->timeStepInfo().contact_time / w->dt()));
        Snapshot s;
        for (std::int64_t k = 0; k < steps; k += 10) {
            w->advance(10);
            w->snapshot(s);
            ASSERT_TRUE(allFinite(s)) << configName(config) << " step " << k + 10;
        }
        worst_overlap = std::max(worst_overlap, s.observables.max_overlap);
        if (reference.position.empty()) {
            reference = s;
        } else {
            EXPECT_TRUE(sameBits(s.position, reference.position)) << configName(config);
        }
    }
    recordFigure("H1", "100 disks at one point: max overlap / R after 20 t_c", worst_overlap, "<= 0.01");
    EXPECT_LE(worst_overlap, 0.01);
}

// ------------------------------------------------------------------------------------------------
// H3: crowded cells against brute force

/// Brute-force O(N²) accelerations of the contact law (k·δ − c·v_n along n, v the velocity the
/// dashpots see: the checkpoint's dashpot_dx/dt with the default extrapolated velocity, else the
/// lagged d/dt), in id order, and the number of touching pairs; walls added the same way.
struct BruteForce {
    std::vector<double> ax, ay;
    std::int64_t pairs = 0;
};

BruteForce bruteForce(const Scene& scene, const Checkpoint& c) {
    const std::size_t n = c.id.size();
    std::vector<double> x(n), y(n), vx(n), vy(n), r(n), im(n);
    const bool extrapolated = !c.dashpot_dx.empty();
    for (std::size_t i = 0; i < n; ++i) {
        const auto id = static_cast<std::size_t>(c.id[i]);
        x[id] = c.x[i], y[id] = c.y[i];
        vx[id] = (extrapolated ? c.dashpot_dx[i] : c.dx[i]) / c.dt;
        vy[id] = (extrapolated ? c.dashpot_dy[i] : c.dy[i]) / c.dt;
        r[id] = c.radius[i], im[id] = c.inv_mass[i];
    }
    BruteForce b;
    b.ax.assign(n, 0.0);
    b.ay.assign(n, 0.0);
    const double k = scene.contacts.stiffness, damp = scene.contacts.damping;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const double rx = x[j] - x[i], ry = y[j] - y[i], S = r[i] + r[j];
            const double d2 = rx * rx + ry * ry;
            if (!(d2 < S * S)) continue;
            ++b.pairs;
            const double d = std::sqrt(d2), nx = rx / d, ny = ry / d;
            const double f = k * (S - d) - damp * ((vx[j] - vx[i]) * nx + (vy[j] - vy[i]) * ny);
            b.ax[i] -= f * nx * im[i], b.ay[i] -= f * ny * im[i];
            b.ax[j] += f * nx * im[j], b.ay[j] += f * ny * im[j];
        }
    }
    if (scene.walls.enabled) {
        const double kw = scene.walls.stiffness, cw = scene.walls.damping, W = scene.world_size[0],
                     H = scene.world_size[1];
        for (std::size_t i = 0; i < n; ++i) {
            if (r[i] > x[i]) b.ax[i] += (kw * (r[i] - x[i]) - cw * vx[i]) * im[i];
            if (r[i] > W - x[i]) b.ax[i] -= (kw * (r[i] - (W - x[i])) + cw * vx[i]) * im[i];
            if (r[i] > y[i]) b.ay[i] += (kw * (r[i] - y[i]) - cw * vy[i]) * im[i];
            if (r[i] > H - y[i]) b.ay[i] -= (kw * (r[i] - (H - y[i])) + cw * vy[i]) * im[i];
        }
    }
    return b;
}

TEST(HardH03CellOverflow, ForcesAndContactCountEqualBruteForceOnCrowdedLayouts) {
    // h03_one_cell.toml (60 disks in one cell, 1770 pairs) and h03_polydisperse.toml (radii
    // 0.1–1.0). The grid has no per-cell capacity (counting sort), so nothing can overflow; the
    // check is that no pair is dropped or doubled: the engine's accelerations equal the O(N²)
    // sum to round-off and its contact count equals the brute-force count exactly, after 1 and
    // after 20 steps (the disks move and reorder), on every backend × 1…4 threads. A dropped pair
    // would leave an error of a whole pair force (≥ 1e-3 of the largest here).
    double worst = 0.0;
    std::int64_t pairs_one_cell = 0, pairs_poly = 0;
    for (const char* name : {"h03_one_cell.toml", "h03_polydisperse.toml"}) {
        const Scene scene = hardScene(name);
        for (const BackendConfig& config : allBackendConfigs()) {
            TestWorld w = makeHardWorld(scene, config.backend, config.threads);
            for (int steps : {1, 19}) {
                w->advance(steps);
                Checkpoint c;
                w->checkpoint(c);
                const BruteForce b = bruteForce(scene, c);
                double scale = 0.0, err = 0.0;
                for (std::size_t i = 0; i < c.id.size(); ++i) {
                    const auto id = static_cast<std::size_t>(c.id[i]);
                    scale = std::max(scale, std::hypot(b.ax[id], b.ay[id]));
                    err = std::max(err, std::hypot(c.ax[i] - b.ax[id], c.ay[i] - b.ay[id]));
                }
                ASSERT_GT(scale, 0.0);
                worst = std::max(worst, err / scale);
                EXPECT_EQ(w->observables().contact_count, b.pairs) << name << " " << configName(config);
                if (steps == 1) (std::string(name) == "h03_one_cell.toml" ? pairs_one_cell : pairs_poly) = b.pairs;
                EXPECT_LE(err, 1e-9 * scale) << name << " " << configName(config) << " step " << w->step();
            }
        }
    }
    recordFigure("H3", "60 disks in one cell + radius ratio 10: max |a - a_bruteforce| / max |a|", worst, "<= 1e-9");
    recordFigure("H3", "contact pairs equal brute force (one cell, after step 1)", static_cast<double>(pairs_one_cell),
                 "exact equality");
    recordFigure("H3", "contact pairs equal brute force (polydisperse, after step 1)", static_cast<double>(pairs_poly),
                 "exact equality");
    EXPECT_GT(pairs_one_cell, 1000);
    EXPECT_GT(pairs_poly, 50);
}

// ------------------------------------------------------------------------------------------------
// H4: leaving the box

std::int64_t countOutside(const Snapshot& s, const Scene& scene) {
    std::int64_t out = 0;
    for (std::size_t i = 0; i + 1 < s.position.size(); i += 2) {
        const double x = s.position[i], y = s.position[i + 1];
        if (!(x >= 0 && x <= scene.world_size[0] && y >= 0 && y <= scene.world_size[1])) ++out;
    }
    return out;
}

TEST(HardH04LeavingTheBox, TenThousandDisksAtTheWallsStayInside) {
    // h04_wall_barrage.toml: 10⁴ disks at 0.2·R·ω0 (wall) into the four walls; in 400 steps the
    // first three columns reach their wall and bounce into the next. Criterion: the count
    // outside the box is 0 at every sample of the run (the engine would also stop).
    const Scene scene = hardScene("h04_wall_barrage.toml");
    const std::int64_t steps = smallRun() ? 200 : 400;
    std::int64_t outside = 0;
    double overlap = 0.0;
    for (const BackendConfig& config : costlyBackendConfigs()) {
        TestWorld w = makeHardWorld(scene, config.backend, config.threads);
        ASSERT_EQ(w->particleCount(), 10000u);
        Snapshot s;
        for (std::int64_t k = 0; k < steps; k += 40) {
            w->advance(40);
            w->snapshot(s);
            outside += countOutside(s, scene);
            overlap = std::max(overlap, s.observables.max_overlap);
        }
    }
    recordFigure("H4", "1e4 disks at 0.2 R w0 into 4 walls: disks outside the box over the run", static_cast<double>(outside),
                 "0");
    recordFigure("H4", "same: max overlap / R", overlap / 0.5, "< 1 (no tunnelling)");
    EXPECT_EQ(outside, 0);
}

TEST(HardH04LeavingTheBox, FarBeyondTheDesignSpeedTheRunStopsNamingTheDisk) {
    // The same scene with --set particles[i].velocity at 5·R·ω0: a penalty wall cannot stop a
    // disk (δ_max ≈ v/ω0 = 5R), so the robust answer is an error within the step the first disk
    // crosses, naming it and the wall, never a silent escape.
    std::vector<std::string> fast = {"particles[0].velocity=[-282.0, 0.0]", "particles[1].velocity=[282.0, 0.0]",
                                     "particles[2].velocity=[0.0, -282.0]", "particles[3].velocity=[0.0, 282.0]"};
    const Scene scene = hardScene("h04_wall_barrage.toml", fast);
    for (const BackendConfig& config : costlyBackendConfigs()) {
        TestWorld w = makeHardWorld(scene, config.backend, config.threads);
        std::int64_t bad_step = -1, bad_id = -1;
        std::string message;
        try {
            w->advance(1000);
        } catch (const SimulationError& e) {
            bad_step = e.step();
            bad_id = e.particleId();
            message = e.what();
        }
        ASSERT_GE(bad_step, 1) << configName(config) << ": no error although disks must cross the walls";
        EXPECT_NE(message.find("went through the"), std::string::npos) << message;
        EXPECT_NE(message.find("particle " + std::to_string(bad_id)), std::string::npos) << message;
        // Within one step: the step before, every disk was inside.
        TestWorld again = makeHardWorld(scene, config.backend, config.threads);
        again->advance(bad_step - 1);
        Snapshot s;
        again->snapshot(s);
        EXPECT_EQ(countOutside(s, scene), 0) << configName(config);
        if (config.backend == "serial")
            recordFigure("H4", "1e4 disks at 5 R w0: steps from the first crossing to the error", 0.0,
                         "0 (error at the crossing step, naming the disk)");
    }
}

TEST(HardH04LeavingTheBox, DiskPlacedOutsideIsRefusedOrCaughtWithinOneStep) {
    // By hand in the scene (h04_outside.toml): refused at spawn naming the file and key.
    try {
        TestWorld w = makeHardWorld(hardScene("h04_outside.toml"));
        ADD_FAILURE() << "a disk outside the world was accepted";
    } catch (const ConfigError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("h04_outside.toml"), std::string::npos) << m;
        EXPECT_NE(m.find("outside the world"), std::string::npos) << m;
    }
    // By hand in the state (a restored checkpoint): caught at the next step, naming the disk.
    for (const BackendConfig& config : allBackendConfigs()) {
        TestWorld w = makeHardWorld(hardScene("h05_pair_impact.toml"), config.backend, config.threads);
        w->advance(3);
        Checkpoint c;
        w->checkpoint(c);
        for (std::size_t i = 0; i < c.id.size(); ++i)
            if (c.id[i] == 1) c.x[i] = -5.0;
        w->restore(c);
        try {
            w->advance(1);
            ADD_FAILURE() << configName(config) << ": a disk outside the world was not reported";
        } catch (const SimulationError& e) {
            EXPECT_EQ(e.particleId(), 1) << configName(config);
            EXPECT_EQ(e.step(), 4) << configName(config);
        }
    }
}

// ------------------------------------------------------------------------------------------------
// H9 / H12: free fall

struct Fall {
    double drop_error = 0.0; ///< |drop − ½gt²| / ½gt²
};

Fall fall(double y0, double dt, Precision precision, double seconds) {
    Scene s = hardScene("h09_free_fall.toml");
    s.time.precision = precision;
    if (dt > 0) {
        s.time.dt_auto = false;
        s.time.dt = dt;
    }
    s.groups[0].positions = {{50.0, y0}};
    TestWorld w = makeHardWorld(s);
    const auto steps = static_cast<std::int64_t>(std::llround(seconds / w->dt()));
    w->advance(steps);
    Snapshot snap;
    w->snapshot(snap);
    const double t = w->time(), want = 0.5 * 9.81 * t * t;
    return {std::abs((y0 - snap.position[1]) - want) / want};
}

TEST(HardH09FarFromOrigin, Float32FreeFallDropWithinATenthOfAPercentEverywhere) {
    // Heights 1, 10, 100, 1e3, 1e4 R above the floor of h09_free_fall.toml, float32, g = 9.81,
    // 1 s of fall, at dt = 1e-4, 1/480 and "auto" (t_c/50 = 7.9e-4). An x_prev integrator never
    // moves at y ≥ 3 with dt = 1e-4 (§6.1); the displacement form must give the drop within
    // 0.1 % everywhere.
    double worst = 0.0;
    for (double y0 : {1.0, 10.0, 100.0, 1e3, 1e4}) {
        for (double dt : {1e-4, 1.0 / 480.0, 0.0}) {
            const double err = fall(y0 + 10.0, dt, Precision::Float32, 1.0).drop_error;
            worst = std::max(worst, err);
            EXPECT_LE(err, 1e-3) << "y0 " << y0 << " dt " << dt;
        }
    }
    recordFigure("H9", "float32 free fall 1 s at heights 1..1e4 R, dt 1e-4, 1/480, auto: max |drop - g t^2/2|/(g t^2/2)",
                 worst, "<= 1e-3");
}

TEST(HardH12StartUp, FreeFallFromRestIsSecondOrderAtTheDefaultDt) {
    // d_0 = v0·dt − ½a0·dt² makes the fall exact up to round-off; x_prev = x0 would give
    // drop + ½g·dt·t (relative 2·dt/t: 1.6e-3 at t = 1 s, dt = t_c/50). Criterion ≤ 1e-4 at
    // dt = t_c/50, float64 and float32 (near the origin: 100 R).
    const double e64 = fall(100.0, 0.0, Precision::Float64, 1.0).drop_error;
    const double e32 = fall(100.0, 0.0, Precision::Float32, 1.0).drop_error;
    recordFigure("H12", "free fall from rest 1 s at dt = t_c/50 (float64): |drop - g t^2/2|/(g t^2/2)", e64, "<= 1e-4");
    recordFigure("H12", "same in float32 at 100 R", e32, "<= 1e-4");
    EXPECT_LE(e64, 1e-4);
    EXPECT_LE(e32, 1e-4);
}

// ------------------------------------------------------------------------------------------------
// H10: NaN and inf

TEST(HardH10NaN, InjectedNaNPositionAndInfVelocityAreCaughtWithinOneStep) {
    // A NaN position and, separately, an infinite velocity (d = inf) injected through restore()
    // into h03_polydisperse.toml (400 disks in contact: the NaN would reach the neighbours'
    // forces at once). Criterion: detected at the next step, naming the particle; no UB (the
    // sanitizer builds run this too).
    FpTrapsOff traps;
    int detected = 0, cases = 0;
    for (const BackendConfig& config : allBackendConfigs()) {
        for (int kind = 0; kind < 2; ++kind) {
            ++cases;
            TestWorld w = makeHardWorld(hardScene("h03_polydisperse.toml"), config.backend, config.threads);
            w->advance(5);
            Checkpoint c;
            w->checkpoint(c);
            const std::int64_t victim = 123;
            for (std::size_t i = 0; i < c.id.size(); ++i) {
                if (c.id[i] != victim) continue;
                if (kind == 0) c.y[i] = std::nan("");
                else c.dx[i] = INFINITY;
            }
            w->restore(c);
            try {
                w->advance(1);
                ADD_FAILURE() << configName(config) << (kind ? " inf velocity" : " NaN position") << " not caught";
            } catch (const SimulationError& e) {
                EXPECT_EQ(e.particleId(), victim) << configName(config) << " " << e.what();
                EXPECT_EQ(e.step(), 6) << configName(config);
                EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
                if (e.particleId() == victim && e.step() == 6) ++detected;
            }
        }
    }
    recordFigure("H10", "NaN position / inf velocity injected: caught at the next step naming the particle (cases)",
                 static_cast<double>(detected), "all " + std::to_string(cases));
    EXPECT_EQ(detected, cases);
}

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string readAll(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(HardH10NaN, UnstableSceneExitsThreeAndLeavesOnlyGoodFrames) {
    // h10_unstable.toml through the `particles` binary with --force: exit 3, stderr naming the
    // particle, the step and the likely cause; the trajectory is valid and holds only the good
    // frames (every stored position finite and inside the world, checkpoint at the step before).
    namespace fs = std::filesystem;
    if (std::string(PARTICLES_BINARY).empty()) GTEST_SKIP() << "sanitizer build: the particles binary is not built";
    std::string pattern = (fs::temp_directory_path() / "particles-hard-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    const fs::path dir = pattern;
    const std::string out = (dir / "unstable.h5").string(), err = (dir / "stderr.txt").string();
    const std::string command = quote(PARTICLES_BINARY) + " run " + quote(scenePath("h10_unstable.toml")) +
                                " --force -o " + quote(out) + " > /dev/null 2> " + quote(err);
    const int raw = std::system(command.c_str());
    const std::string text = readAll(err);
    ASSERT_TRUE(WIFEXITED(raw)) << text;
    EXPECT_EQ(WEXITSTATUS(raw), 3) << text;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(particle (\d+) .* at step (\d+))"))) << text;
    EXPECT_NE(text.find("likely cause"), std::string::npos) << text;
    const long bad_step = std::stol(m[2]);
    ASSERT_TRUE(fs::exists(out));
    const ResumeData resume = readResumeData(out);
    EXPECT_EQ(resume.checkpoint.step, bad_step - 1);
    const LoadedFrame last = readLastFrame(out);
    ASSERT_EQ(last.position.size(), 400u);
    // Every stored frame, through h5dump (when installed): no nan/inf, all inside [0, 40]².
    long values = 0, bad = 0;
    if (::access("/usr/bin/h5dump", X_OK) == 0) {
        const std::string dump = (dir / "dump.txt").string();
        const std::string cmd = "/usr/bin/h5dump -m %.17g -d /particles/all/position/value " + quote(out) + " > " + quote(dump);
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        std::istringstream in(readAll(dump));
        std::string line;
        bool data = false;
        while (std::getline(in, line)) {
            if (line.find("DATA {") != std::string::npos) data = true;
            if (!data) continue;
            const std::size_t colon = line.find("):");
            if (colon == std::string::npos) continue;
            std::istringstream fields(line.substr(colon + 2));
            std::string field;
            while (std::getline(fields, field, ',')) {
                if (field.find_first_not_of(" \t") == std::string::npos) continue;
                const double v = std::strtod(field.c_str(), nullptr);
                ++values;
                if (field.find("nan") != std::string::npos || field.find("inf") != std::string::npos || !(v >= 0.0) ||
                    !(v <= 40.0))
                    ++bad;
            }
        }
        EXPECT_GT(values, 800) << "at least two frames of 200 disks";
        EXPECT_EQ(bad, 0);
    }
    recordFigure("H10", "h10_unstable.toml (dt = 2.5 dt_crit, --force): exit status", WEXITSTATUS(raw), "3");
    recordFigure("H10", "same: non-finite or escaped values among the stored frames' positions", static_cast<double>(bad),
                 "0 (" + std::to_string(values) + " values read)");
    std::error_code ec;
    fs::remove_all(dir, ec);
}

} // namespace
} // namespace particles::test::hard
