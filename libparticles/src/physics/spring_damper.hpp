#pragma once
// The contact law, written once (in the shape of HOOMD's EvaluatorPair*):
//
//   F = k·δ − c·v_n        along the normal n, positive = repulsive        (LAMMPS gran/hooke)
//
//   k  stiffness (unit: N/m), c  damping (unit: N·s/m), δ  overlap (unit: m),
//   v_n = (v_j − v_i)·n with the lagged velocity v = (x − x_prev)/dt (unit: m/s).
//   With clamp, F = max(F, 0): no attractive tail at the end of a contact (NUMERICS.md §2.2).
//
// Overlap without cancellation (NUMERICS.md H13): δ = (S² − d²)/(S + d) with S = r_i + r_j, not
// S − d: the small difference of two large numbers loses digits; this form keeps a relative error
// of about that of d itself.
//
// Coincident centres (NUMERICS.md H1): below d² = 1e-12·S² the normal n = r/d is 0/0. The pair
// then gets a fixed pseudo-random direction from its two ids (the same every run, on every
// backend), oriented from the lower id to the higher, and δ = S; it separates like any contact.

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace particles::detail {

template <class Real>
struct ContactGeometry {
    Real nx, ny; ///< unit normal from i to j
    Real delta;  ///< overlap (unit: m), > 0
};

template <class Real>
inline ContactGeometry<Real> contactGeometry(Real rx, Real ry, Real d2, Real S, std::uint32_t id_i,
                                             std::uint32_t id_j) {
    if (d2 > Real(1e-12) * S * S) [[likely]] {
        const Real d = std::sqrt(d2);
        const Real inv_d = Real(1) / d;
        return {rx * inv_d, ry * inv_d, (S * S - d2) / (S + d)};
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
