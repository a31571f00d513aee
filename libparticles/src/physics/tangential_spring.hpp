#pragma once
// The tangential contact law with history, written once for disk pairs and walls
// (docs/numerics.md §7; LAMMPS pair gran/hooke/history, Cundall & Strack 1979):
//
//   s   = ξ + u_t·dt                 the slip, accumulated while the contact lasts (unit: m), from
//                                    the slip speed over the last step u_t (the lagged velocities)
//   F_t = −k_t·s − c_t·v_t           along the tangent t, on the second body (j, or the wall), with
//                                    v_t the slip speed the dashpots see (extrapolated by default)
//   |F_t| ≤ μ·|F_n|                  Coulomb: when it slides, F_t is cut to ±μ·|F_n| and the slip
//                                    rescaled to what the cut force implies (LAMMPS's rule),
//                                    s = −(F_t + c_t·v_t)/k_t, so it does not keep winding up.
//
// In 2D the tangent plane of a contact is the line t = (−n_y, n_x): ξ is a scalar along it and
// follows n as the pair turns, with its length kept (LAMMPS's granular pair style rescales to keep
// it too; gran/hooke/history's projection shortens it by cos Δθ, a second-order difference).
// v_t is the slip speed of the contact point of the second body relative to the first along t:
// (v_j − v_i)·t − (r_i·ω_i + r_j·ω_j) for a pair with n from i to j.
//
// Rolling resistance (rollingSpring()) is the same law on the rolling displacement, LAMMPS's
// `rolling sds` (Ai et al. 2011, model C): v_r = R_eff·(ω_i − ω_j), R_eff = r_i·r_j/(r_i + r_j)
// (r for a disk on a wall), F_r = −k_r·ξ_r − c_r·v_r capped at μ_r·|F_n|, and the torques
// +R_eff·F_r on i, −R_eff·F_r on j (in 2D LAMMPS's R_eff·n × F_r is this scalar along z), no force.

#include <cmath>
#include <string>

#include "particles/scene.hpp"

namespace particles::detail {

/// `info`'s words for the tangential law of f over normal stiffness k_n and damping c_n.
std::string describeFriction(const FrictionSettings& f, double stiffness, double damping);

template <class Real>
struct TangentialSpring {
    Real stiffness; ///< k_t (unit: N/m)
    Real damping;   ///< c_t (unit: N·s/m)
    Real friction;  ///< μ

    /// F_t on the second body for the slip ξ of the steps before, the slip speed v_t and the
    /// normal force f_n. With `advance`, ξ becomes this step's slip (a step of the run); without
    /// (a force evaluation that is not a step: the start, relaxation, a state edit) ξ is kept.
    Real force(Real& xi, Real v_t, Real f_n, Real dt, bool advance) const { return force(xi, v_t, v_t, f_n, dt, advance); }
    /// The same with the slip speed over the last step u_t for the slip and v_t for the dashpot:
    /// ξ is then the tangential displacement itself, and an undamped spring stores and returns
    /// its work to the integrator's order whatever velocity the dashpots see.
    Real force(Real& xi, Real u_t, Real v_t, Real f_n, Real dt, bool advance) const {
        Real s = advance ? xi + u_t * dt : xi;
        Real f = -stiffness * s - damping * v_t;
        const Real cap = friction * std::abs(f_n);
        if (std::abs(f) > cap) {
            f = std::copysign(cap, f);
            s = -(f + damping * v_t) / stiffness;
        }
        if (advance) xi = s;
        return f;
    }
    /// Energy stored in the tangential spring (unit: J).
    Real energy(Real xi) const { return Real(0.5) * stiffness * xi * xi; }
};

/// The rolling law of f over normal stiffness k_n and damping c_n: TangentialSpring's slider on
/// ξ_r with k_r, c_r and μ_r.
template <class Real>
TangentialSpring<Real> rollingSpring(const FrictionSettings& f, double k_n, double c_n) {
    return {static_cast<Real>(f.rollingStiffnessFor(k_n)), static_cast<Real>(f.rollingDampingFor(k_n, c_n)),
            static_cast<Real>(f.rolling_friction)};
}

} // namespace particles::detail
