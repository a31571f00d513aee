#pragma once
/// Tangential friction and rolling resistance settings, shared by [contacts], [walls] and
/// [[segments]] (docs/numerics.md §7).

#include <cmath>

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

    /// Rolling resistance (docs/numerics.md §7), as LAMMPS's `rolling sds` (Ai et al. 2011, model
    /// C): a spring–dashpot–slider on the accumulated rolling displacement, capped by μ_r·|F_n|.
    /// μ_r (dimensionless); 0 = none, and nothing of it runs. Needs `friction` > 0.
    double rolling_friction = 0.0;
    /// k_r (unit: N/m); "auto" = 2.25·μ_r²·k_n, Ai et al.'s k_r = 2.25·k_n·μ_r²·R² (Iwashita & Oda)
    /// in the rolling displacement R·θ this law springs on.
    bool rolling_stiffness_auto = true;
    double rolling_stiffness = 0.0; ///< (unit: N/m) when not auto
    /// c_r (unit: N·s/m); "auto" = c_n·√(k_r/(2 k_n)): the rolling mode of a solid disk on a wall
    /// (I = ½ m r², stiffness 2·k_r, damping 2·c_r on mass m) then has the normal damping ratio.
    bool rolling_damping_auto = true;
    double rolling_damping = 0.0; ///< (unit: N·s/m) when not auto
    SourceLocation rolling_where; ///< where `rolling_friction` came from

    bool enabled() const { return friction > 0.0; } ///< the scene asks for friction
    bool rolling() const { return enabled() && rolling_friction > 0.0; } ///< ... and rolling resistance
    /// k_t for the normal stiffness k_n.
    double stiffnessFor(double k_n) const { return tangential_stiffness_auto ? k_n / 3.0 : tangential_stiffness; }
    /// c_t for the normal damping c_n.
    double dampingFor(double c_n) const { return tangential_damping_auto ? c_n / 3.0 : tangential_damping; }
    /// k_r for the normal stiffness k_n.
    double rollingStiffnessFor(double k_n) const {
        return rolling_stiffness_auto ? 2.25 * rolling_friction * rolling_friction * k_n : rolling_stiffness;
    }
    /// c_r for the normal stiffness k_n and damping c_n.
    double rollingDampingFor(double k_n, double c_n) const {
        return rolling_damping_auto ? c_n * std::sqrt(rollingStiffnessFor(k_n) / (2.0 * k_n)) : rolling_damping;
    }
};

} // namespace particles
