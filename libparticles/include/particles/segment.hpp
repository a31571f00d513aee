#pragma once
/// A static line-segment wall ([[segments]] in the scene): an obstacle of infinite mass from
/// `from` to `to`, with the box walls' spring-dashpot law on the disk–segment distance (end caps
/// included), so a hopper, a funnel, an inclined plane or a step can be built from straight pieces.

#include <array>

#include "particles/friction.hpp"
#include "particles/source_location.hpp"

namespace particles {

/// One [[segments]] entry.
struct SegmentWall {
    std::array<double, 2> from{0.0, 0.0}; ///< (unit: m) one end, inside the world
    std::array<double, 2> to{0.0, 0.0};   ///< (unit: m) the other end; length > 0
    double stiffness = 1e5;               ///< (unit: N/m), as [walls]
    double damping = 0.0;                 ///< (unit: N·s/m)
    bool clamp = false;                   ///< no attractive tail (docs/numerics.md §2.2)
    FrictionSettings tangential;          ///< friction, tangential_*, rolling_*, as [walls]
    SourceLocation where;                 ///< the entry's table, for messages after parsing
};

} // namespace particles
