// Bitwise determinism (docs/design.md, "Striped grid"): the final state is identical, bit for bit, for
// every backend and thread count, and a run restored from a checkpoint continues exactly as the
// uninterrupted run, in float32 and float64.
//
// The scene is dense on purpose (a pile with many contacts, walls on every side, gravity, drag
// and an attractor sweeping through the pile), large enough for several particle chunks
// (kChunkSize) and many stripes, and reordered by cell every few steps.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grid/hash_grid.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

/// perf/scenes/determinism.toml (4500 disks in two chunks of 4096, blocks thrown at each other, a
/// falling cloud, walls, gravity, drag and an attractor) in the given precision. The same file is
/// perf/hash_matrix.sh's, so the benchmark hashes and these tests are of one scene.
std::string denseScene(const char* precision) {
    std::ifstream in(PARTICLES_SOURCE_DIR "/perf/scenes/determinism.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::string toml = text.str();
    const std::string line = "precision = \"float32\"";
    const std::size_t at = toml.find(line);
    if (at == std::string::npos) ADD_FAILURE() << "perf/scenes/determinism.toml: no " << line;
    else toml.replace(at, line.size(), "precision = \"" + std::string(precision) + "\"");
    return toml;
}

/// The raw bytes of a vector of doubles, compared as such: -0.0 ≠ 0.0 and NaN = NaN here.
template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <class T>
std::size_t firstDifference(const std::vector<T>& a, const std::vector<T>& b) {
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) return i;
    return std::min(a.size(), b.size());
}

#define EXPECT_SAME_BITS(a, b, what)                                                                   \
    EXPECT_TRUE(sameBits(a, b)) << what << " differs (sizes " << (a).size() << ", " << (b).size()   \
                                << "), first at index " << firstDifference(a, b)

void expectSameCheckpoint(const Checkpoint& a, const Checkpoint& b) {
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.dt, &b.dt, sizeof(double)), 0);
    EXPECT_EQ(a.precision_bits, b.precision_bits);
    EXPECT_SAME_BITS(a.id, b.id, "checkpoint id");
    EXPECT_SAME_BITS(a.x, b.x, "checkpoint x");
    EXPECT_SAME_BITS(a.y, b.y, "checkpoint y");
    EXPECT_SAME_BITS(a.dx, b.dx, "checkpoint dx");
    EXPECT_SAME_BITS(a.dy, b.dy, "checkpoint dy");
    EXPECT_SAME_BITS(a.ax, b.ax, "checkpoint ax");
    EXPECT_SAME_BITS(a.ay, b.ay, "checkpoint ay");
    EXPECT_SAME_BITS(a.radius, b.radius, "checkpoint radius");
    EXPECT_SAME_BITS(a.inv_mass, b.inv_mass, "checkpoint inv_mass");
}

void expectSameSnapshot(const Snapshot& a, const Snapshot& b) {
    EXPECT_EQ(a.step, b.step);
    EXPECT_SAME_BITS(a.position, b.position, "snapshot position");
    EXPECT_SAME_BITS(a.velocity, b.velocity, "snapshot velocity");
    const Observables &oa = a.observables, &ob = b.observables;
    EXPECT_EQ(std::memcmp(&oa.kinetic_energy, &ob.kinetic_energy, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&oa.potential_energy, &ob.potential_energy, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&oa.max_overlap, &ob.max_overlap, sizeof(double)), 0);
    EXPECT_EQ(oa.contact_count, ob.contact_count);
}

struct FinalState {
    Snapshot snapshot;
    Checkpoint checkpoint;
};

FinalState runTo(const std::string& toml, const BackendConfig& config, std::int64_t steps, int reorder_every) {
    SimulationOptions options;
    options.reorder_every = reorder_every;
    TestWorld w = makeWorld(toml, config.backend, config.threads, options);
    w->advance(steps);
    FinalState out;
    w->snapshot(out.snapshot);
    w->checkpoint(out.checkpoint);
    return out;
}

std::string label(const BackendConfig& c) { return c.backend + " x " + std::to_string(c.threads); }

TEST(Determinism, SceneIsDenseAndSpansSeveralChunksAndStripes) {
    // Guards the test itself: a sparse or one-chunk scene would make the comparisons below weak.
    TestWorld w = makeWorld(denseScene("float32"));
    EXPECT_GT(w->particleCount(), detail::kChunkSize);
    EXPECT_GE(w->gridInfo().stripes, 8);
    const auto pipeline = w->pipeline();
    ASSERT_EQ(pipeline.size(), 6u) << "integrate, grid, contacts, walls, drag, attractor";
    std::int64_t most = 0;
    for (int k = 0; k < 8; ++k) {
        w->advance(50);
        most = std::max(most, w->observables().contact_count);
    }
    EXPECT_GT(most, static_cast<std::int64_t>(w->particleCount() / 4)) << "the blocks should collide";
    EXPECT_GT(w->observables().max_overlap, 0.0);
}

TEST(Determinism, FinalStateIsBitwiseIdenticalForEveryBackendAndThreadCount) {
    const std::string toml = denseScene("float32");
    constexpr std::int64_t kSteps = 300;
    constexpr int kReorderEvery = 7; // reorders at odd moments, many times over the run
    const FinalState reference = runTo(toml, {"serial", 1}, kSteps, kReorderEvery);
    ASSERT_EQ(reference.snapshot.step, kSteps);
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        const FinalState state = runTo(toml, config, kSteps, kReorderEvery);
        expectSameSnapshot(reference.snapshot, state.snapshot);
        expectSameCheckpoint(reference.checkpoint, state.checkpoint);
    }
}

/// Runs `toml` on every backend and thread count; each final state must equal the serial one.
FinalState expectBitwiseOnEveryBackend(const std::string& toml, std::int64_t steps, int reorder_every) {
    const FinalState reference = runTo(toml, {"serial", 1}, steps, reorder_every);
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        const FinalState state = runTo(toml, config, steps, reorder_every);
        expectSameSnapshot(reference.snapshot, state.snapshot);
        expectSameCheckpoint(reference.checkpoint, state.checkpoint);
    }
    return reference;
}

TEST(Determinism, Float64FinalStateIsBitwiseIdenticalForEveryBackendAndThreadCount) {
    expectBitwiseOnEveryBackend(denseScene("float64"), 200, 5);
}

TEST(Determinism, MixedFinalStateIsBitwiseIdenticalForEveryBackendAndThreadCount) {
    constexpr std::int64_t kSteps = 200;
    const FinalState reference = expectBitwiseOnEveryBackend(denseScene("mixed"), kSteps, 7);
    // Mixed runs float32 forces on float64 positions: close to float32's trajectory, not equal.
    const FinalState f32 = runTo(denseScene("float32"), {"serial", 1}, kSteps, 7);
    double worst = 0.0;
    bool all_equal = true;
    for (std::size_t k = 0; k < f32.snapshot.position.size(); ++k) {
        worst = std::max(worst, std::abs(f32.snapshot.position[k] - reference.snapshot.position[k]));
        all_equal &= f32.snapshot.position[k] == reference.snapshot.position[k];
    }
    EXPECT_FALSE(all_equal) << "mixed must not silently run float32";
    EXPECT_LT(worst, 1e-2);
}

TEST(Determinism, StateHashMatchesEveryStep) {
    const std::string toml = denseScene("float32");
    constexpr std::int64_t kSteps = 60;
    auto hashes = [&](const BackendConfig& config) {
        SimulationOptions options;
        options.reorder_every = 3;
        TestWorld w = makeWorld(toml, config.backend, config.threads, options);
        std::vector<std::uint64_t> out;
        Snapshot s;
        for (std::int64_t k = 0; k <= kSteps; ++k) {
            if (k > 0) w->advance(1);
            w->snapshot(s);
            out.push_back(stateHash(s));
        }
        return out;
    };
    const std::vector<std::uint64_t> reference = hashes({"serial", 1});
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE(label(config));
        const std::vector<std::uint64_t> h = hashes(config);
        ASSERT_EQ(h.size(), reference.size());
        for (std::size_t k = 0; k < h.size(); ++k) ASSERT_EQ(h[k], reference[k]) << "first difference at step " << k;
    }
}

TEST(Determinism, ReorderingDoesNotChangeTheIdOrderedSnapshotMuch) {
    // Reordering changes the memory order, so the contact sums run in another order and the
    // bits may differ; the physics must not. Same run without reorders, compared loosely.
    const std::string toml = denseScene("float64");
    const FinalState reordered = runTo(toml, {"serial", 1}, 50, 4);
    const FinalState plain = runTo(toml, {"serial", 1}, 50, 0);
    ASSERT_EQ(reordered.snapshot.position.size(), plain.snapshot.position.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < plain.snapshot.position.size(); ++k)
        worst = std::max(worst, std::abs(plain.snapshot.position[k] - reordered.snapshot.position[k]));
    EXPECT_LT(worst, 1e-6);
    // The ids in memory did move.
    EXPECT_FALSE(sameBits(reordered.checkpoint.id, plain.checkpoint.id));
}

void checkRestoreContinuesBitForBit(const char* precision) {
    SCOPED_TRACE(precision);
    const std::string toml = denseScene(precision);
    constexpr std::int64_t kAt = 123; // not a multiple of the reorder period
    constexpr std::int64_t kEnd = 200;
    SimulationOptions options;
    options.reorder_every = 10;

    TestWorld straight = makeWorld(toml, "serial", 1, options);
    straight->advance(kAt);
    Checkpoint at_k;
    straight->checkpoint(at_k);
    const std::string name = precision;
    EXPECT_EQ(at_k.precision_bits, name == "float64" ? 64 : name == "mixed" ? 3264 : 32);
    straight->advance(kEnd - kAt);
    FinalState expected;
    straight->snapshot(expected.snapshot);
    straight->checkpoint(expected.checkpoint);

    // (1) A fresh simulation of the same scene, restored, on another executor.
    for (const auto& config : allBackendConfigs()) {
        SCOPED_TRACE("fresh + restore on " + label(config));
        TestWorld w = makeWorld(toml, config.backend, config.threads, options);
        w->advance(5); // some other state first: restore must replace all of it
        w->restore(at_k);
        EXPECT_EQ(w->step(), kAt);
        w->advance(kEnd - kAt);
        FinalState got;
        w->snapshot(got.snapshot);
        w->checkpoint(got.checkpoint);
        expectSameSnapshot(expected.snapshot, got.snapshot);
        expectSameCheckpoint(expected.checkpoint, got.checkpoint);
    }

    // (2) Built from the checkpoint (what `run --resume` does), then restored.
    {
        SCOPED_TRACE("resume_from");
        SimulationOptions resume = options;
        resume.resume_from = &at_k;
        TestWorld w = makeWorld(toml, "serial", 1, resume);
        w->restore(at_k);
        Checkpoint again;
        w->checkpoint(again);
        expectSameCheckpoint(at_k, again);
        w->advance(kEnd - kAt);
        FinalState got;
        w->snapshot(got.snapshot);
        w->checkpoint(got.checkpoint);
        expectSameSnapshot(expected.snapshot, got.snapshot);
        expectSameCheckpoint(expected.checkpoint, got.checkpoint);
    }

    // (3) The same simulation, rewound: restore after running past the checkpoint.
    {
        SCOPED_TRACE("rewind");
        straight->restore(at_k);
        straight->advance(kEnd - kAt);
        FinalState got;
        straight->snapshot(got.snapshot);
        straight->checkpoint(got.checkpoint);
        expectSameSnapshot(expected.snapshot, got.snapshot);
        expectSameCheckpoint(expected.checkpoint, got.checkpoint);
    }

    // (4) Advancing in uneven blocks equals one advance() call.
    {
        SCOPED_TRACE("blocks");
        TestWorld w = makeWorld(toml, "serial", 1, options);
        for (std::int64_t s : {1, 2, 37, 83}) w->advance(s);
        w->advance(kEnd - kAt);
        FinalState got;
        w->snapshot(got.snapshot);
        w->checkpoint(got.checkpoint);
        expectSameSnapshot(expected.snapshot, got.snapshot);
        expectSameCheckpoint(expected.checkpoint, got.checkpoint);
    }
}

TEST(Determinism, RestoreAtStepKContinuesBitForBitFloat32) { checkRestoreContinuesBitForBit("float32"); }

TEST(Determinism, RestoreAtStepKContinuesBitForBitFloat64) { checkRestoreContinuesBitForBit("float64"); }

TEST(Determinism, RestoreAtStepKContinuesBitForBitMixed) { checkRestoreContinuesBitForBit("mixed"); }

TEST(Determinism, RestoreRejectsACheckpointOfAnotherPrecision) {
    TestWorld f32 = makeWorld(denseScene("float32"));
    TestWorld mixed = makeWorld(denseScene("mixed"));
    Checkpoint c;
    f32->checkpoint(c);
    try {
        mixed->restore(c);
        ADD_FAILURE() << "a float32 checkpoint restored into a mixed run";
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "checkpoint was written in float32, the scene runs mixed");
    }
    mixed->checkpoint(c);
    EXPECT_THROW(f32->restore(c), ConfigError);
}

TEST(Determinism, RestoreRejectsACheckpointOfAnotherScene) {
    TestWorld a = makeWorld(denseScene("float32"));
    Checkpoint c;
    a->checkpoint(c);
    c.id.pop_back();
    EXPECT_THROW(a->restore(c), ConfigError);
}

} // namespace
} // namespace particles::test
