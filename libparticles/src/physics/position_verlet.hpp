#pragma once
// Position Verlet in displacement form (docs/numerics.md H9, H12):
//
//   d_{n+1} = d_n + (a_n + g)·dt²,   x_{n+1} = x_n + d_{n+1},   d = x − x_prev
//
// Keeping d instead of x_prev means a·dt² is added to a small number, not to |x|: in float32 a
// resting disk at height 3 with dt = 1e-4 would otherwise never start falling.
// Start-up from a velocity v0 (H12): d_0 = v0·dt − ½·a_0·dt², so x_1 = x_0 + v0·dt + ½·a_0·dt².
// Reported velocity (step-centred, as velocity Verlet's): v_n = d_n/dt + ½·a_n·dt.
// The dashpot and drag see the lagged velocity d_n/dt (docs/numerics.md §2.4: first order in e).

#include <type_traits>
#include <Eigen/Core>
#include <cstdint>

namespace particles::detail {

template <class Real>
using ArrayMap = Eigen::Map<Eigen::Array<Real, Eigen::Dynamic, 1>>;

struct IntegrateBounds {
    double width, height;
};

/// Integrates slots [begin, end). With HasAccel, consumes and zeroes ax, ay (the force phase
/// that follows accumulates into them). With Threshold, a disk whose step is shorter than
/// `min_step` (= min_speed·dt) does not move. Returns true when every position is finite and inside
/// the world. Positions are of type Pos (double under precision "mixed"), the rest Real.
template <class Real, class Pos, bool HasAccel, bool Threshold>
bool integrateRange(Pos* x, Pos* y, Real* dx, Real* dy, Real* ax, Real* ay, std::size_t begin, std::size_t end,
                    Real dt2, Real gx, Real gy, Real min_step, IntegrateBounds bounds) {
    const Eigen::Index n = static_cast<Eigen::Index>(end - begin);
    ArrayMap<Pos> X(x + begin, n), Y(y + begin, n);
    ArrayMap<Real> DX(dx + begin, n), DY(dy + begin, n);
    if constexpr (HasAccel) {
        ArrayMap<Real> AX(ax + begin, n), AY(ay + begin, n);
        DX += (AX + gx) * dt2;
        DY += (AY + gy) * dt2;
        AX.setZero();
        AY.setZero();
    } else {
        DX += gx * dt2;
        DY += gy * dt2;
    }
    if constexpr (Threshold) {
        const auto still = (DX.square() + DY.square()) < min_step * min_step;
        DX = still.select(Real(0), DX);
        DY = still.select(Real(0), DY);
    }
    if constexpr (std::is_same_v<Pos, Real>) {
        X += DX;
        Y += DY;
    } else {
        X += DX.template cast<Pos>();
        Y += DY.template cast<Pos>();
    }
    // NaN compares false, so a non-finite position fails this test too.
    const Pos w = static_cast<Pos>(bounds.width), h = static_cast<Pos>(bounds.height);
    return ((X >= Pos(0)) && (X <= w) && (Y >= Pos(0)) && (Y <= h)).all();
}

} // namespace particles::detail
