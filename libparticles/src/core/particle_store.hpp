#pragma once
// ParticleStore: the world's state as one contiguous array per component (structure of arrays).
//
// Layout (all arrays have size() entries, indexed by slot `index`):
//   x, y     position (unit: m), of type Pos: Real, or double under precision "mixed" (float32
//            elsewhere), which keeps positions exact far from the origin (docs/numerics.md H9, H14)
//   dx, dy   displacement over the last step, x − x_prev (docs/numerics.md H9: storing x_prev instead
//            loses a·dt² to round-off far from the origin in float32)
//   ax, ay   acceleration from forces (contacts, walls, drag, attractor); gravity is a constant
//            folded into the integrator and is not stored
//   radius, inv_mass
//   id       stable particle id of the slot (0…N−1 in scene order); index_of_id is the inverse
// Only where the scene asks for friction (empty otherwise, so a frictionless run holds none):
//   omega    angular velocity (unit: rad/s), lagged like d/dt: the ω of the step just taken
//   torque   from contacts and walls (unit: N·m), consumed by integrate as ax, ay are
//   wall_slip the tangential slip ξ against each of the four walls (unit: m), walls.friction only
//   segment_key, segment_slip  up to kSegmentSlots segments a disk holds a slip against: the
//            segment's index + 1 (0: free; exact in float below 2^24 segments) and ξ (unit: m)
//   wall_roll, segment_roll  the rolling displacement ξ_r beside wall_slip and segment_slip
//            (unit: m), only where that table has rolling_friction > 0
// The slots are reordered by grid cell now and then for locality; ids never change.
// The kernel data (x…inv_mass) is kept apart from the bookkeeping (id maps), as Box2D keeps its
// b2BodyState apart from b2Body.

#include <array>
#include <cstdint>
#include <vector>

namespace particles::detail {

/// Segment contacts whose slip a disk keeps at once (a hopper's corner is two).
inline constexpr std::size_t kSegmentSlots = 4;

template <class Real, class Pos = Real>
struct ParticleStore {
    std::vector<Pos> x, y;
    std::vector<Real> dx, dy, ax, ay, radius, inv_mass;
    std::vector<std::uint32_t> id;
    std::vector<std::uint32_t> index_of_id;
    std::vector<Real> omega, torque;
    std::array<std::vector<Real>, 4> wall_slip; // left, right, bottom, top
    std::array<std::vector<Real>, kSegmentSlots> segment_key, segment_slip;
    std::array<std::vector<Real>, 4> wall_roll;
    std::array<std::vector<Real>, kSegmentSlots> segment_roll;
    bool rotating = false;         ///< omega and torque exist (friction somewhere)
    bool wall_friction = false;    ///< wall_slip exists
    bool segment_friction = false; ///< segment_key and segment_slip exist
    bool wall_rolling = false;     ///< wall_roll exists
    bool segment_rolling = false;  ///< segment_roll exists

    std::size_t size() const { return x.size(); }

    void resize(std::size_t n) {
        x.assign(n, Pos(0));
        y.assign(n, Pos(0));
        for (auto* v : {&dx, &dy, &ax, &ay, &radius, &inv_mass}) v->assign(n, Real(0));
        id.assign(n, 0);
        index_of_id.assign(n, 0);
        for (auto* v : {&omega, &torque}) v->assign(rotating ? n : 0, Real(0));
        for (auto& v : wall_slip) v.assign(wall_friction ? n : 0, Real(0));
        for (std::size_t k = 0; k < kSegmentSlots; ++k) {
            segment_key[k].assign(segment_friction ? n : 0, Real(0));
            segment_slip[k].assign(segment_friction ? n : 0, Real(0));
            segment_roll[k].assign(segment_rolling ? n : 0, Real(0));
        }
        for (auto& v : wall_roll) v.assign(wall_rolling ? n : 0, Real(0));
    }

    /// f(array) for each per-slot array that exists only with friction (reorder, compaction).
    template <class F>
    void forEachFrictionArray(F&& f) {
        if (rotating) {
            f(omega);
            f(torque);
        }
        if (wall_friction)
            for (auto& v : wall_slip) f(v);
        if (segment_friction)
            for (std::size_t k = 0; k < kSegmentSlots; ++k) {
                f(segment_key[k]);
                f(segment_slip[k]);
            }
        if (wall_rolling)
            for (auto& v : wall_roll) f(v);
        if (segment_rolling)
            for (auto& v : segment_roll) f(v);
    }

    std::size_t bytes() const {
        const std::size_t optional = (rotating ? 2 : 0) + (wall_friction ? 4 : 0) + (segment_friction ? 2 * kSegmentSlots : 0) +
                                     (wall_rolling ? 4 : 0) + (segment_rolling ? kSegmentSlots : 0);
        return size() * (2 * sizeof(Pos) + (6 + optional) * sizeof(Real) + 2 * sizeof(std::uint32_t));
    }
};

} // namespace particles::detail
