#pragma once
// The contact law, written once (in the shape of HOOMD's EvaluatorPair*):
//
//   F = k·δ − c·v_n        along the normal n, positive = repulsive        (LAMMPS gran/hooke)
//
//   k  stiffness (unit: N/m), c  damping (unit: N·s/m), δ  overlap (unit: m),
//   v_n = (v_j − v_i)·n with the lagged velocity v = (x − x_prev)/dt (unit: m/s).
//   With clamp, F = max(F, 0): no attractive tail at the end of a contact (docs/numerics.md §2.2).
//
// Overlap without cancellation (docs/numerics.md H13): δ = (S² − d²)/(S + d) with S = r_i + r_j, not
// S − d: the small difference of two large numbers loses digits; this form keeps a relative error
// of about that of d itself.
//
// Coincident centres (docs/numerics.md H1): below d² = 1e-12·S² the normal n = r/d is 0/0. The pair
// then gets a fixed pseudo-random direction from its two ids (the same every run, on every
// backend), oriented from the lower id to the higher, and δ = S; it separates like any contact.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "particles/scene.hpp"

namespace particles::detail {

/// 1/√x from the bit trick (magic constant, Lomont's for float, its 64-bit analogue for double)
/// and one Newton step: relative error ≤ 1.75e-3, always an underestimate (docs/numerics.md H13).
inline float fastRsqrt(float x) {
    const float y = std::bit_cast<float>(0x5f3759dfu - (std::bit_cast<std::uint32_t>(x) >> 1));
    return y * (1.5f - 0.5f * x * y * y);
}
inline double fastRsqrt(double x) {
    const double y = std::bit_cast<double>(0x5fe6eb50c7b537a9ull - (std::bit_cast<std::uint64_t>(x) >> 1));
    return y * (1.5 - 0.5 * x * y * y);
}

template <class Real>
struct ContactGeometry {
    Real nx, ny; ///< unit normal from i to j
    Real delta;  ///< overlap (unit: m), > 0
};

/// The geometry of a touching pair (d2 < S²). Mode picks how 1/d and δ are computed
/// (NumericsSettings::sqrt); the coincident fallback is the same for every mode.
template <SqrtMode Mode = SqrtMode::Exact, class Real>
inline ContactGeometry<Real> contactGeometry(Real rx, Real ry, Real d2, Real S, std::uint32_t id_i,
                                             std::uint32_t id_j) {
    if (d2 > Real(1e-12) * S * S) [[likely]] {
        if constexpr (Mode == SqrtMode::Exact) {
            const Real d = std::sqrt(d2);
            const Real inv_d = Real(1) / d;
            return {rx * inv_d, ry * inv_d, (S * S - d2) / (S + d)};
        } else {
            Real inv_d = fastRsqrt(d2);
            if constexpr (Mode == SqrtMode::RsqrtNewton) inv_d *= Real(1.5) - Real(0.5) * d2 * inv_d * inv_d;
            const Real d = d2 * inv_d;
            // S − d turns the error η of d into 2R·η of δ; (S² − d²)/(S + d) keeps it near η/2 of δ.
            const Real delta = Mode == SqrtMode::RsqrtCancellationFree ? (S * S - d2) / (S + d) : S - d;
            return {rx * inv_d, ry * inv_d, delta};
        }
    }
    const std::uint32_t lo = std::min(id_i, id_j), hi = std::max(id_i, id_j);
    // Golden-ratio sequences in the two ids: distinct directions for the pairs of a stack.
    const double turns = std::fmod(0.6180339887498949 * (lo + 1.0) + 0.7548776662466927 * (hi + 1.0), 1.0);
    const double angle = 6.283185307179586 * turns;
    const Real sign = id_i < id_j ? Real(1) : Real(-1);
    return {sign * static_cast<Real>(std::cos(angle)), sign * static_cast<Real>(std::sin(angle)), S};
}

template <class Real>
struct SpringDamper {
    Real stiffness; ///< k (unit: N/m)
    Real damping;   ///< c (unit: N·s/m)
    bool clamp;

    /// Normal force magnitude (positive = repulsive) for overlap δ and normal speed v_n.
    Real force(Real delta, Real v_normal) const {
        const Real f = stiffness * delta - damping * v_normal;
        return clamp ? std::max(f, Real(0)) : f;
    }
    /// Energy stored in the spring (unit: J).
    Real energy(Real delta) const { return Real(0.5) * stiffness * delta * delta; }
};

} // namespace particles::detail
