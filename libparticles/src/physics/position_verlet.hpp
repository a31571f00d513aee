#pragma once
// Position Verlet in displacement form (docs/numerics.md H9, H12):
//
//   d_{n+1} = d_n + (a_n + g)·dt²,   x_{n+1} = x_n + d_{n+1},   d = x − x_prev
//
// Keeping d instead of x_prev means a·dt² is added to a small number, not to |x|: in float32 a
// resting disk at height 3 with dt = 1e-4 would otherwise never start falling.
// Start-up from a velocity v0 (H12): d_0 = v0·dt − ½·a_0·dt², so x_1 = x_0 + v0·dt + ½·a_0·dt².
// Reported velocity (step-centred, as velocity Verlet's): v_n = d_n/dt + ½·a_n·dt.
// The dashpots see d_n/dt + ½·a_{n−1}·dt by default (integrateExtrapolatedRange(), docs/numerics.md
// §2.4, §2.7), the lagged d_n/dt with numerics.dashpot_velocity = "lagged" (first order in e).

#include <type_traits>
#include <Eigen/Core>
#include <cstdint>

namespace particles::detail {

template <class Real>
using ArrayMap = Eigen::Map<Eigen::Array<Real, Eigen::Dynamic, 1>>;

struct IntegrateBounds {
    double width, height;
};

/// x += d, then whether every position is finite and inside the world (NaN compares false).
template <class Real, class Pos>
bool driftWithinBounds(ArrayMap<Pos>& X, ArrayMap<Pos>& Y, const ArrayMap<Real>& DX, const ArrayMap<Real>& DY,
                       IntegrateBounds bounds) {
    if constexpr (std::is_same_v<Pos, Real>) {
        X += DX;
        Y += DY;
    } else {
        X += DX.template cast<Pos>();
        Y += DY.template cast<Pos>();
    }
    const Pos w = static_cast<Pos>(bounds.width), h = static_cast<Pos>(bounds.height);
    return ((X >= Pos(0)) && (X <= w) && (Y >= Pos(0)) && (Y <= h)).all();
}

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
    return driftWithinBounds<Real, Pos>(X, Y, DX, DY, bounds);
}

/// integrateRange() for the extrapolated dashpot velocity (no threshold): also writes
/// e = d + ½·dt²·(a + g), the displacement the dashpots of the next force phase see.
template <class Real, class Pos, bool HasAccel>
bool integrateExtrapolatedRange(Pos* x, Pos* y, Real* dx, Real* dy, Real* ax, Real* ay, Real* ex, Real* ey,
                                std::size_t begin, std::size_t end, Real dt2, Real half_dt2, Real gx, Real gy,
                                IntegrateBounds bounds) {
    const Eigen::Index n = static_cast<Eigen::Index>(end - begin);
    ArrayMap<Pos> X(x + begin, n), Y(y + begin, n);
    ArrayMap<Real> DX(dx + begin, n), DY(dy + begin, n), EX(ex + begin, n), EY(ey + begin, n);
    if constexpr (HasAccel) {
        ArrayMap<Real> AX(ax + begin, n), AY(ay + begin, n);
        AX += gx;
        AY += gy;
        DX += AX * dt2;
        DY += AY * dt2;
        EX = DX + AX * half_dt2;
        EY = DY + AY * half_dt2;
        AX.setZero();
        AY.setZero();
    } else {
        DX += gx * dt2;
        DY += gy * dt2;
        EX = DX + gx * half_dt2;
        EY = DY + gy * half_dt2;
    }
    return driftWithinBounds<Real, Pos>(X, Y, DX, DY, bounds);
}

} // namespace particles::detail
