#pragma once
// The listed contacts' pair pass (pass 1 of ContactsEffect::applyListed) for float32 forces and
// the exact square root, with float or double positions (the float32 and mixed precisions): a
// Google Highway kernel, dispatched at run time to the best instruction set of the CPU (SSE4,
// AVX2, AVX-512, …), or the scalar loop in a build without Highway. float64 stays on the scalar
// code in contacts.hpp.
//
// Every target gives the scalar loop's bits: the same operations in the same order, no fused
// multiply-add (the kernel is built with -ffp-contract=off like the rest), IEEE division and
// square root, the clamp as the scalar std::max. Lanes run over the pairs of one chunk of owners
// (consecutive pair numbers), the owner's and the partner's data gathered by slot; the rare
// coincident-centre pairs (a cos and a sin) go to the scalar code, lane block by lane block.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "grid/neighbour_list.hpp"
#include "physics/spring_damper.hpp"

namespace particles::detail {

/// What the pair pass reads: the state by slot, the velocity's unit and the contact law.
template <class Pos>
struct PairKernelInput {
    const Pos* x;
    const Pos* y;
    const float* radius;
    const float* vx; ///< lagged velocity, in units of scale
    const float* vy;
    const std::uint32_t* id;
    float scale;
    SpringDamper<float> law;
};

/// The pairs k < count, owner[k] and partner[k] (slots): fx[k], fy[k] = f·n from owner to
/// partner where they touch, fx[k] = NaN where they do not (fy[k] is then left unspecified).
/// Returns the deepest overlap among them (0 if none). The dispatched kernel.
float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<float>& in, float* fx, float* fy);
float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<double>& in, float* fx, float* fy);

/// The same in the scalar loop, the reference the kernel must match bit for bit.
float pairForcesScalar(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                       const PairKernelInput<float>& in, float* fx, float* fy);
float pairForcesScalar(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                       const PairKernelInput<double>& in, float* fx, float* fy);

/// Pass 1 for the owners [begin, end) of the list: every pair they own into fx, fy at its pair
/// number. Returns the deepest overlap. Writes nothing but the pairs of those owners.
float listedPairForces(const NeighbourList& list, std::size_t begin, std::size_t end,
                       const PairKernelInput<float>& in, float* fx, float* fy);
float listedPairForces(const NeighbourList& list, std::size_t begin, std::size_t end,
                       const PairKernelInput<double>& in, float* fx, float* fy);

/// An instruction set the kernel was built for and this CPU runs.
struct SimdTarget {
    std::int64_t bits; ///< Highway's target bit
    std::string name;
};

/// The targets the kernel can run here (within restrictSimdTargets()), best first; empty in a
/// build without Highway.
std::vector<SimdTarget> simdTargets();
/// Restricts the dispatch to the given targets (a mask of SimdTarget::bits); 0 restores the
/// CPU's own choice. For tests: it applies to the whole process.
void restrictSimdTargets(std::int64_t bits);
/// The name of the target the next pairForces() call runs ("scalar" without Highway).
std::string activeSimdTarget();
/// The build-info line: the targets compiled in, best first, and the one this CPU runs
/// ("AVX3,AVX2,SSE4,SSSE3,SCALAR (this CPU: AVX3)"); "none" in a build without Highway.
std::string simdBuildInfo();
/// listedPairForces() through pairForcesScalar() instead of the kernel (true) or not: the
/// reference of the whole-run tests. For tests: it applies to the whole process.
void useScalarPairForces(bool scalar);

} // namespace particles::detail
