#pragma once
/// Tangential friction settings, shared by [contacts], [walls] and [[segments]]
/// (docs/numerics.md §7).

#include "particles/source_location.hpp"

namespace particles {

/// Tangential friction with history (docs/numerics.md §7), as LAMMPS gran/hooke/history: a
/// tangential spring on the accumulated slip ξ and a dashpot on the slip speed, capped by
/// Coulomb's μ·|F_n|. Off (friction 0) costs nothing: no rotation, no history, today's bits.
struct FrictionSettings {
    double friction = 0.0; ///< μ, Coulomb's coefficient; 0 = frictionless
    /// k_t (unit: N/m); "auto" = k_n/3, which gives a solid disk (I = ½ m r²) the normal
    /// contact's oscillation period in the tangential mode: k_t·(1 + m r²/I) = 3·k_t = k_n.
    bool tangential_stiffness_auto = true;
    double tangential_stiffness = 0.0; ///< (unit: N/m) when not auto
    /// c_t (unit: N·s/m); "auto" = c_n/3: the tangential mode then has the normal damping ratio.
    bool tangential_damping_auto = true;
    double tangential_damping = 0.0; ///< (unit: N·s/m) when not auto
    SourceLocation where;            ///< where `friction` came from, for the checks after parsing

    bool enabled() const { return friction > 0.0; } ///< the scene asks for friction
    /// k_t for the normal stiffness k_n.
    double stiffnessFor(double k_n) const { return tangential_stiffness_auto ? k_n / 3.0 : tangential_stiffness; }
    /// c_t for the normal damping c_n.
    double dampingFor(double c_n) const { return tangential_damping_auto ? c_n / 3.0 : tangential_damping; }
};

} // namespace particles
