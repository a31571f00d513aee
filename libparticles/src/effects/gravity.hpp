#pragma once
// [gravity]: a uniform acceleration g. Not a stage of its own: a constant is folded into the
// integrator's update (d += (a + g)·dt²), which costs nothing beside the update itself, and is
// never stored per disk. This file holds what the rest of the engine needs of it.

#include <array>
#include <string>

#include "particles/scene.hpp"

namespace particles::detail {

struct Gravity {
    double x = 0.0, y = 0.0; ///< (unit: m/s²); zero when the scene has no [gravity]

    explicit Gravity(const GravitySettings& g)
        : x(g.enabled ? g.acceleration[0] : 0.0), y(g.enabled ? g.acceleration[1] : 0.0) {}

    /// Potential energy of a disk of mass m at (px, py): −m·g·x (unit: J).
    double potential(double m, double px, double py) const { return -m * (x * px + y * py); }
};

/// "; gravity [gx, gy]" for the integrate line of `info`, or "" without gravity.
std::string describeGravity(const GravitySettings& g);

} // namespace particles::detail
