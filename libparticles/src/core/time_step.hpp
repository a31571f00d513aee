#pragma once
// Time-step rules of docs/numerics.md §1.
//
//   contact time   t_c = π/ω_d, ω_d = ω0·√(1−ζ²), ω0 = √(k/m_eff), ζ = c/(2√(k·m_eff))
//                  m_eff = m/2 for an equal disk pair, m for a disk on a wall (infinite mass)
//   dense pile     ω_max² = 6k/m (triangular lattice: Σ n nᵀ = 3I over 6 neighbours), and with a
//                  wall beside it max(6k, 3k + k_wall)/m; the dashpots scale with the springs, so
//                  the top mode has ζ_top = ζ_pair·ω_max/ω_pair; stable while
//                  ω_max·dt < 2(√(1+ζ_top²) − ζ_top)  (§1.2, Schur–Cohn for this scheme), and with
//                  the extrapolated dashpot velocity (the default) the same at 2·ζ_top (Jury)
//   friction       the tangential mode of a solid disk (I = ½ m r²) has the stiffness
//                  k_t·(1 + m r²/I) = 3·k_t and the damping 3·c_t (docs/numerics.md §7): the
//                  rules take whichever of it and the normal mode is stiffer (stiffestMode())
//   rolling        the rolling spring adds the mode k_r·r²/I = 2·k_r/m of a disk on a wall (a
//                  pair's is at most that); it acts on the same ω as the tangential spring, so
//                  their coupled mode is bounded by the sum 3·k_t + 2·k_r, taken at the larger of
//                  the two modes' damping ratios (the smaller critical step)
//   auto           dt = min(t_c/50, 0.3·dt_crit)       (§1.4: contact switching pumps energy in
//                  well below the linear limit: 0.3 keeps it within ~1 %)

#include <string>
#include <utility>
#include <vector>

#include "particles/scene.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

double contactTime(double stiffness, double damping, double mass_eff);
double dampingRatio(double stiffness, double damping, double mass_eff);
/// h_crit = ω·dt_crit of the lagged-dashpot position Verlet for damping ratio ζ.
double criticalProduct(double zeta);
/// The same for the dashpot velocity the scene uses: extrapolated, 2(√(1+4ζ²) − 2ζ).
double criticalProduct(double zeta, bool extrapolated);

/// A spring-dashpot against a fixed obstacle (infinite mass: m_eff = m): the box walls, a segment
/// wall. The pipeline lists them (core/pipeline.hpp, obstacleSprings()).
struct ObstacleSpring {
    double stiffness = 0.0; ///< (unit: N/m)
    double damping = 0.0;   ///< (unit: N·s/m)
    const char* governing = "wall"; ///< TimeStepInfo::governing when it sets t_c
};

/// The spring (stiffness, damping) of the stiffer of the normal mode (k, c) and, with friction,
/// the tangential mode (3·k_t, 3·c_t): with the automatic k_t = k/3 and c_t = c/3 the two are equal.
/// With rolling resistance the rotational mode is bounded by the stiffness 3·k_t + 2·k_r at the
/// larger damping ratio of the tangential mode (3·k_t, 3·c_t) and the rolling one (2·k_r, 2·c_r).
std::pair<double, double> stiffestMode(double stiffness, double damping, const FrictionSettings& friction);

/// Fills dt, t_c, steps per contact, dt_crit and the ceiling, from the disk contacts and the
/// obstacles. When the scene's dt is set and above the stable limit, throws ConfigError (unless
/// force) and otherwise appends warnings.
TimeStepInfo analyseTimeStep(const Scene& scene, const std::vector<ObstacleSpring>& obstacles, double mass_min,
                             double radius_min, double radius_max, bool force, std::vector<std::string>* warnings);

} // namespace particles::detail
