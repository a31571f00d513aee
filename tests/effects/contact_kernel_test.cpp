// The SIMD pair pass of the listed contacts (effects/contact_kernel.hpp): on every instruction set
// this CPU runs, forced one at a time, its output is the scalar loop's bit for bit — the forces,
// the NaN marks of pairs apart and the deepest overlap — and whole runs end in the same state.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "effects/contact_kernel.hpp"
#include "support/scene_text.hpp"
#include "support/state_hash_after.hpp"
#include "support/world_fixture.hpp"

namespace particles::test {
namespace {

using detail::PairKernelInput;

/// Restores the CPU's own target choice and the kernel when a test ends, passed or not.
struct TargetRestore {
    ~TargetRestore() {
        detail::restrictSimdTargets(0);
        detail::useScalarPairForces(false);
    }
};

/// The targets to force: all the kernel runs here, named in the test's output. Called before any
/// restriction (simdTargets() lists the targets the restriction leaves).
std::vector<detail::SimdTarget> targetsToTest() {
    const std::vector<detail::SimdTarget> targets = detail::simdTargets();
    std::cout << "[ targets  ]";
    for (const auto& t : targets) std::cout << ' ' << t.name;
    std::cout << (targets.empty() ? " none (built without Highway)" : "") << std::endl;
    return targets;
}

/// Disks and pairs of every kind: touching (most of a dense packing), apart, coincident and
/// near-coincident (around the d² = 1e-12·S² threshold), with velocities that make some forces
/// attractive (so the clamp acts), at an offset far from the origin (positions in Pos, the
/// difference rounded to float).
template <class Pos>
struct PairSet {
    std::vector<Pos> x, y;
    std::vector<float> radius, vx, vy;
    std::vector<std::uint32_t> id, owner, partner;
};

template <class Pos>
PairSet<Pos> makePairs(unsigned seed, std::size_t n, double spacing) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.05, 0.05), unit(0.0, 1.0);
    std::uniform_real_distribution<float> rad(0.45f, 0.55f), vel(-3.0f, 3.0f);
    PairSet<Pos> s;
    const std::size_t side = static_cast<std::size_t>(std::sqrt(static_cast<double>(n))) + 1;
    for (std::size_t i = 0; i < n; ++i) {
        const double row = static_cast<double>(i / side), col = static_cast<double>(i % side);
        s.x.push_back(static_cast<Pos>(1000.0 + spacing * (col + 0.5 * (i / side % 2)) + jitter(rng)));
        s.y.push_back(static_cast<Pos>(-700.0 + spacing * 0.866 * row + jitter(rng)));
        s.radius.push_back(rad(rng));
        s.vx.push_back(vel(rng));
        s.vy.push_back(vel(rng));
        s.id.push_back(static_cast<std::uint32_t>((i * 7919) % n));
    }
    // Near-coincident partners: a copy of a disk moved by 0, 1e-7, 1e-6 or 1e-3 of a radius.
    for (const double eps : {0.0, 1e-7, 1e-6, 1e-3}) {
        for (int c = 0; c < 3; ++c) {
            const std::size_t i = static_cast<std::size_t>(unit(rng) * static_cast<double>(n - 1));
            s.x.push_back(static_cast<Pos>(s.x[i] + eps));
            s.y.push_back(s.y[i]);
            s.radius.push_back(s.radius[i]);
            s.vx.push_back(vel(rng));
            s.vy.push_back(vel(rng));
            s.id.push_back(static_cast<std::uint32_t>(s.id.size()));
            s.owner.push_back(static_cast<std::uint32_t>(i));
            s.partner.push_back(static_cast<std::uint32_t>(s.x.size() - 1));
        }
    }
    // Neighbours within 1.6 diameters (touching or not) and a few random far pairs, shuffled so
    // that coincident pairs fall in lane blocks of every target.
    const std::size_t m = s.x.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < std::min(n, i + side + 2); ++j) {
            const double dx = static_cast<double>(s.x[j]) - static_cast<double>(s.x[i]);
            const double dy = static_cast<double>(s.y[j]) - static_cast<double>(s.y[i]);
            if (dx * dx + dy * dy < 1.6 * 1.6) {
                s.owner.push_back(static_cast<std::uint32_t>(i));
                s.partner.push_back(static_cast<std::uint32_t>(j));
            }
        }
        if (i % 17 == 0) {
            s.owner.push_back(static_cast<std::uint32_t>(i));
            s.partner.push_back(static_cast<std::uint32_t>(m - 1 - i % 9));
        }
    }
    for (std::size_t k = s.owner.size(); k > 1; --k) {
        const std::size_t r = static_cast<std::size_t>(unit(rng) * static_cast<double>(k));
        std::swap(s.owner[k - 1], s.owner[std::min(r, k - 1)]);
        std::swap(s.partner[k - 1], s.partner[std::min(r, k - 1)]);
    }
    return s;
}

struct PairOutput {
    std::vector<float> fx, fy;
    float deepest = 0.0f;
};

template <class Pos>
PairOutput evaluate(const PairSet<Pos>& s, bool clamp, bool scalar) {
    const PairKernelInput<Pos> in{s.x.data(), s.y.data(), s.radius.data(), s.vx.data(), s.vy.data(),
                                  s.id.data(),  0.5f,       {2.0e4f, 15.0f, clamp}};
    PairOutput out;
    out.fx.assign(s.owner.size(), 0.0f);
    out.fy.assign(s.owner.size(), 0.0f);
    float* fx = out.fx.data();
    float* fy = out.fy.data();
    out.deepest = scalar ? detail::pairForcesScalar(s.owner.data(), s.partner.data(), s.owner.size(), in, fx, fy)
                         : detail::pairForces(s.owner.data(), s.partner.data(), s.owner.size(), in, fx, fy);
    return out;
}

/// fx bit for bit everywhere (NaN marks included), fy where the pair touches, the deepest overlap.
void expectSameBits(const PairOutput& got, const PairOutput& want) {
    ASSERT_EQ(got.fx.size(), want.fx.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < want.fx.size(); ++k) {
        const bool apart = std::isnan(want.fx[k]);
        if (std::bit_cast<std::uint32_t>(got.fx[k]) != std::bit_cast<std::uint32_t>(want.fx[k]) ||
            (!apart && std::bit_cast<std::uint32_t>(got.fy[k]) != std::bit_cast<std::uint32_t>(want.fy[k]))) {
            if (++differ <= 5) ADD_FAILURE() << "pair " << k << ": " << got.fx[k] << ", " << got.fy[k] << " against " << want.fx[k] << ", " << want.fy[k];
        }
    }
    EXPECT_EQ(differ, 0u);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(got.deepest), std::bit_cast<std::uint32_t>(want.deepest));
}

template <class Pos>
void expectEveryTargetMatchesScalar(const char* what, double spacing) {
    SCOPED_TRACE(what);
    TargetRestore restore;
    const std::vector<detail::SimdTarget> targets = targetsToTest();
    const PairSet<Pos> s = makePairs<Pos>(11, 3000, spacing);
    // Some forces are attractive, so the clamp acts on them.
    const PairOutput clamped = evaluate(s, true, true), free = evaluate(s, false, true);
    std::size_t clamped_to_zero = 0;
    for (std::size_t k = 0; k < free.fx.size(); ++k) clamped_to_zero += clamped.fx[k] != free.fx[k] && clamped.fx[k] == 0.0f;
    EXPECT_GT(clamped_to_zero, 0u);
    for (const bool clamp : {true, false}) {
        const PairOutput want = evaluate(s, clamp, true);
        // The set holds pairs apart and touching, not only one kind.
        std::size_t apart = 0;
        for (const float f : want.fx) apart += std::isnan(f) ? 1 : 0;
        const std::size_t touching = want.fx.size() - apart;
        EXPECT_GT(apart, 100u);
        EXPECT_GT(touching, 1000u);
        EXPECT_GT(want.deepest, 0.8f); // a coincident pair's δ = S: the scalar fallback ran
        for (const auto& t : targets) {
            SCOPED_TRACE(t.name + (clamp ? ", clamped" : ", not clamped"));
            detail::restrictSimdTargets(t.bits);
            EXPECT_EQ(detail::activeSimdTarget(), t.name);
            expectSameBits(evaluate(s, clamp, false), want);
        }
    }
}

TEST(ContactKernel, EveryTargetGivesTheScalarBitsInMixedPrecision) {
    expectEveryTargetMatchesScalar<double>("loose", 1.02);
    expectEveryTargetMatchesScalar<double>("dense", 0.93);
}

TEST(ContactKernel, EveryTargetGivesTheScalarBitsInFloat32) {
    expectEveryTargetMatchesScalar<float>("loose", 1.02);
    expectEveryTargetMatchesScalar<float>("dense", 0.93);
}

/// Whole runs: the scalar loop's state hash on every target, at 1 and 2 threads, with another
/// skin and reorder cadence too; and on each other backend at 2 threads under the CPU's own choice.
void expectTheScalarStateOnEveryTarget(const std::string& toml) {
    TargetRestore restore;
    const std::vector<detail::SimdTarget> targets = targetsToTest();
    const std::int64_t steps = 150;
    detail::useScalarPairForces(true);
    const std::uint64_t reference = stateHashAfter(toml, {"serial", 1}, steps, 16);
    detail::useScalarPairForces(false);
    const std::vector<std::string> backends = availableBackends();
    const std::string parallel = *std::find_if(backends.begin(), backends.end(), [](const std::string& b) { return b != "serial"; });
    const std::string other_skin = withLine(toml, "[contacts]\n", "[contacts]\nskin = 0.02\n");
    for (const auto& t : targets) {
        SCOPED_TRACE(t.name);
        detail::restrictSimdTargets(t.bits);
        EXPECT_EQ(stateHashAfter(toml, {"serial", 1}, steps, 16), reference);
        EXPECT_EQ(stateHashAfter(other_skin, {"serial", 1}, steps, 1), reference);
        EXPECT_EQ(stateHashAfter(toml, {parallel, 2}, steps, 7), reference) << parallel;
    }
    detail::restrictSimdTargets(0);
    for (const auto& backend : backends) {
        if (backend == "serial") continue;
        EXPECT_EQ(stateHashAfter(toml, {backend, 2}, steps, 16), reference) << backend;
    }
}

std::string determinismScene(const char* precision) {
    return withLine(readFile(PARTICLES_SOURCE_DIR "/perf/scenes/determinism.toml"), "precision = \"float32\"",
                    std::string("precision = \"") + precision + "\"");
}

// The determinism scene: a pile hit by two blocks and an attractor, contacts opening and closing.
TEST(ContactKernel, DeterminismSceneGivesTheScalarStateOnEveryTargetInMixedPrecision) {
    expectTheScalarStateOnEveryTarget(determinismScene("mixed"));
}
TEST(ContactKernel, DeterminismSceneGivesTheScalarStateOnEveryTargetInFloat32) {
    expectTheScalarStateOnEveryTarget(determinismScene("float32"));
}
TEST(ContactKernel, FastGasGivesTheScalarStateOnEveryTargetInMixedPrecision) {
    expectTheScalarStateOnEveryTarget(gasScene("mixed"));
}
TEST(ContactKernel, FastGasGivesTheScalarStateOnEveryTargetInFloat32) {
    expectTheScalarStateOnEveryTarget(gasScene("float32"));
}

} // namespace
} // namespace particles::test
