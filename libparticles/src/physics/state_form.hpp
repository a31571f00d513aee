#pragma once
// State forms: what the state arrays (dx, dy) hold and how one step updates them
// (docs/numerics.md §4.2). One policy type per form; the engine holds a std::variant of them and
// dispatches once per pass (std::visit), so no per-disk branch on the form exists anywhere.
//
//   DisplacementForm  d = x − x_prev, position Verlet (physics/position_verlet.hpp), lagged dashpot
//   AbsoluteForm      x_prev itself, the seed's form (loses digits far from the origin in float32)
//   ExtrapolatedForm  d, and the dashpots see d/dt + ½·a_prev·dt (the default: second order in e, §1.2)
//   SymplecticEuler   v: v += a·dt, x += v·dt
//   VelocityVerlet    v: kick, drift, force, kick
//
// Each form answers the same questions: the velocity an observer is told (step-centred), the
// state that gives a velocity v, the start-up (docs/numerics.md H12), the update of one chunk,
// the rescaling when dt changes, and the velocity the dashpots read (effects/effect.hpp).

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/particle_store.hpp"
#include "effects/effect.hpp"
#include "particles/scene.hpp"
#include "particles/simulation.hpp"
#include "physics/position_verlet.hpp"

namespace particles::detail {

/// The constants of one integrate pass, in the state's precision.
template <class Real>
struct IntegrateParams {
    Real dt, half_dt, dt2, half_dt2;
    Real gx, gy;
    bool has_accel; ///< ax, ay exist (some effect adds force); gravity alone keeps none
    bool threshold; ///< [velocity_threshold]: a disk whose step is shorter than min_step stays
    Real min_step;  ///< min_speed·dt
    IntegrateBounds bounds;
};

/// What every form shares: no extra arrays, nothing to do where a form has nothing to do.
template <class Real, class Pos>
struct FormBase {
    using Store = ParticleStore<Real, Pos>;
    static constexpr bool kSecondKick = false; ///< a pass after the forces (velocity Verlet)
    void resize(std::size_t) {}
    /// The memory of the form's own per-disk arrays (`info`, the memory estimate).
    std::size_t bytes() const { return 0; }
    /// The form's own per-disk arrays, for the reorder by cell.
    template <class F>
    void forEachArray(F&&) {}
    void refresh(Store&, std::size_t, double) {}
    void secondKick(Store&, Executor&, Real, Real, Real, bool) {}
    bool foldsImpulse() const { return false; }
    void foldImpulse(Store&, Executor&) {}
    void save(Checkpoint& c) const {
        c.dashpot_dx.clear();
        c.dashpot_dy.clear();
    }
    bool canRestore(const Checkpoint&, std::size_t) const { return true; }
    void load(const Checkpoint&, std::size_t) {}
};

/// The largest |s|² over slots [begin, end) of the step vectors s_i = (sx[i], sy[i]) · factor:
/// after integrate, the square of the longest step a disk of the chunk just took (the neighbour
/// list's drift bound, core/simulation.cpp).
template <class Real>
Real largestStep2(const Real* sx, const Real* sy, std::size_t begin, std::size_t end, Real factor) {
    Real best = Real(0);
    for (std::size_t i = begin; i < end; ++i) {
        const Real x = sx[i] * factor, y = sy[i] * factor;
        best = std::max(best, x * x + y * y);
    }
    return best;
}

/// The scalar update of the non-default forms (they exist to be measured, not to be fast).
template <class Real, class Pos, class Form>
bool integrateScalar(Form& form, ParticleStore<Real, Pos>& p, std::size_t begin, std::size_t end,
                     const IntegrateParams<Real>& k) {
    // The bounds in Pos, as the default update tests them: the engine's escape and outflow
    // checks (core/simulation.cpp) classify a disk with the same comparison.
    const Pos w = static_cast<Pos>(k.bounds.width), h = static_cast<Pos>(k.bounds.height);
    const Real min_step2 = k.min_step * k.min_step;
    bool ok = true;
    for (std::size_t i = begin; i < end; ++i) {
        const Real ax = (k.has_accel ? p.ax[i] : Real(0)) + k.gx;
        const Real ay = (k.has_accel ? p.ay[i] : Real(0)) + k.gy;
        if (k.has_accel) p.ax[i] = p.ay[i] = Real(0);
        form.update(p, i, ax, ay, k, min_step2);
        ok &= p.x[i] >= Pos(0) && p.x[i] <= w && p.y[i] >= Pos(0) && p.y[i] <= h;
    }
    return ok;
}

template <class Real, class Pos>
struct DisplacementForm : FormBase<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    static constexpr const char* kDescription = "position Verlet, displacement form";

    VelocitySource<Real> velocitySource(Store& p, double dt) {
        const Real scale = static_cast<Real>(1.0 / dt);
        return {p.dx.data(), p.dy.data(), scale, true, p.dx.data(), p.dy.data(), scale};
    }
    double velocity(Pos, Real s, double a, double dt) const { return double(s) * (1.0 / dt) + a * (0.5 * dt); }
    void setVelocity(Store& p, std::size_t i, double vx, double vy, double dt) {
        p.dx[i] = static_cast<Real>(vx * dt);
        p.dy[i] = static_cast<Real>(vy * dt);
    }
    /// d_0 = v0·dt − ½·a_0·dt²: x_1 = x_0 + v0·dt + ½·a_0·dt² (H12).
    void startUp(Store& p, std::size_t i, Real ax, Real ay, double dt) {
        p.dx[i] -= ax * static_cast<Real>(0.5 * dt * dt);
        p.dy[i] -= ay * static_cast<Real>(0.5 * dt * dt);
    }
    /// Keeps v = d/dt + ½·(a+g)·dt across a change of dt: d' = (v − ½·a·dt')·dt'.
    void rescale(Store& p, std::size_t i, double vx, double vy, double ax, double ay, double dt) {
        p.dx[i] = static_cast<Real>((vx - 0.5 * ax * dt) * dt);
        p.dy[i] = static_cast<Real>((vy - 0.5 * ay * dt) * dt);
    }
    bool integrate(Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) {
        auto run = [&](auto has_accel, auto threshold) {
            return integrateRange<Real, Pos, decltype(has_accel)::value, decltype(threshold)::value>(
                p.x.data(), p.y.data(), p.dx.data(), p.dy.data(), p.ax.data(), p.ay.data(), begin, end, k.dt2, k.gx,
                k.gy, k.min_step, k.bounds);
        };
        using T = std::true_type;
        using F = std::false_type;
        if (k.has_accel) return k.threshold ? run(T{}, T{}) : run(T{}, F{});
        return k.threshold ? run(F{}, T{}) : run(F{}, F{});
    }
    /// d is the step just taken (zero for a disk the threshold kept still).
    Real maxStep2(const Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>&) const {
        return largestStep2(p.dx.data(), p.dy.data(), begin, end, Real(1));
    }
};

/// The seed's form: (x, x_prev), x_new = x + (x − x_prev) + a·dt², all absolute. The dashpots read
/// x − x_prev from arrays of their own, which the impulse response may change in place.
template <class Real, class Pos>
struct AbsoluteForm : FormBase<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    static constexpr const char* kDescription = "position Verlet, absolute form (x, x_prev)";
    std::vector<Real> vx, vy;

    void resize(std::size_t n) {
        vx.assign(n, Real(0));
        vy.assign(n, Real(0));
    }
    std::size_t bytes() const { return (vx.capacity() + vy.capacity()) * sizeof(Real); }
    template <class F>
    void forEachArray(F&& f) {
        f(vx);
        f(vy);
    }
    VelocitySource<Real> velocitySource(Store&, double dt) {
        const Real scale = static_cast<Real>(1.0 / dt);
        return {vx.data(), vy.data(), scale, false, vx.data(), vy.data(), scale};
    }
    double velocity(Pos x, Real s, double a, double dt) const {
        return (double(x) - double(s)) * (1.0 / dt) + a * (0.5 * dt); // s = x_prev
    }
    void setVelocity(Store& p, std::size_t i, double v_x, double v_y, double dt) {
        p.dx[i] = p.x[i] - static_cast<Real>(v_x * dt);
        p.dy[i] = p.y[i] - static_cast<Real>(v_y * dt);
        refresh(p, i, dt);
    }
    void refresh(Store& p, std::size_t i, double) {
        vx[i] = p.x[i] - p.dx[i];
        vy[i] = p.y[i] - p.dy[i];
    }
    /// x_prev = x0 − v0·dt + ½·a0·dt².
    void startUp(Store& p, std::size_t i, Real ax, Real ay, double dt) {
        p.dx[i] += ax * static_cast<Real>(0.5 * dt * dt);
        p.dy[i] += ay * static_cast<Real>(0.5 * dt * dt);
    }
    void rescale(Store& p, std::size_t i, double v_x, double v_y, double ax, double ay, double dt) {
        const Real dx = static_cast<Real>((v_x - 0.5 * ax * dt) * dt), dy = static_cast<Real>((v_y - 0.5 * ay * dt) * dt);
        p.dx[i] = p.x[i] - dx;
        p.dy[i] = p.y[i] - dy;
        refresh(p, i, dt);
    }
    void update(Store& p, std::size_t i, Real ax, Real ay, const IntegrateParams<Real>& k, Real min_step2) {
        const Real nx = p.x[i] + (p.x[i] - p.dx[i]) + ax * k.dt2;
        const Real ny = p.y[i] + (p.y[i] - p.dy[i]) + ay * k.dt2;
        const Real sx = nx - p.x[i], sy = ny - p.y[i];
        p.dx[i] = p.x[i];
        p.dy[i] = p.y[i];
        if (!(k.threshold && sx * sx + sy * sy < min_step2)) {
            p.x[i] = nx;
            p.y[i] = ny;
        }
        vx[i] = p.x[i] - p.dx[i];
        vy[i] = p.y[i] - p.dy[i];
    }
    bool integrate(Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) {
        return integrateScalar(*this, p, begin, end, k);
    }
    /// x − x_prev, as update() left it in vx, vy.
    Real maxStep2(const Store&, std::size_t begin, std::size_t end, const IntegrateParams<Real>&) const {
        return largestStep2(vx.data(), vy.data(), begin, end, Real(1));
    }
    /// The impulse changed x − x_prev in vx, vy: it goes back into x_prev.
    bool foldsImpulse() const { return true; }
    void foldImpulse(Store& p, Executor& executor) {
        forEachSlot(executor, p.size(), [&](std::size_t i) {
            p.dx[i] = p.x[i] - vx[i];
            p.dy[i] = p.y[i] - vy[i];
        });
    }
};

/// d, and the dashpots see d/dt + ½·a_prev·dt: in displacement units e = d + ½·dt²·(a_prev + g),
/// kept in arrays of its own (e is all the dashpots need of a_prev, so a_prev is not kept).
template <class Real, class Pos>
struct ExtrapolatedForm : DisplacementForm<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    static constexpr const char* kDescription = "position Verlet, displacement form, extrapolated dashpot velocity";
    std::vector<Real> ex, ey;

    void resize(std::size_t n) {
        ex.assign(n, Real(0));
        ey.assign(n, Real(0));
    }
    std::size_t bytes() const { return (ex.capacity() + ey.capacity()) * sizeof(Real); }
    template <class F>
    void forEachArray(F&& f) {
        f(ex);
        f(ey);
    }
    VelocitySource<Real> velocitySource(Store& p, double dt) {
        const Real scale = static_cast<Real>(1.0 / dt);
        return {ex.data(), ey.data(), scale, false, p.dx.data(), p.dy.data(), scale};
    }
    /// The first force evaluation sees v0 itself (H12): no a_prev yet.
    void setVelocity(Store& p, std::size_t i, double v_x, double v_y, double dt) {
        DisplacementForm<Real, Pos>::setVelocity(p, i, v_x, v_y, dt);
        ex[i] = p.dx[i];
        ey[i] = p.dy[i];
    }
    void rescale(Store& p, std::size_t i, double v_x, double v_y, double ax, double ay, double dt) {
        DisplacementForm<Real, Pos>::rescale(p, i, v_x, v_y, ax, ay, dt);
        const Real half_dt2 = static_cast<Real>(0.5 * dt * dt);
        ex[i] = p.dx[i] + half_dt2 * static_cast<Real>(ax);
        ey[i] = p.dy[i] + half_dt2 * static_cast<Real>(ay);
    }
    void update(Store& p, std::size_t i, Real ax, Real ay, const IntegrateParams<Real>& k, Real min_step2) {
        p.dx[i] += ax * k.dt2;
        p.dy[i] += ay * k.dt2;
        const Real sx = p.dx[i], sy = p.dy[i];
        if (k.threshold && sx * sx + sy * sy < min_step2) {
            p.dx[i] = p.dy[i] = Real(0);
        } else {
            p.x[i] += sx;
            p.y[i] += sy;
        }
        ex[i] = p.dx[i] + k.half_dt2 * ax;
        ey[i] = p.dy[i] + k.half_dt2 * ay;
    }
    bool integrate(Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) {
        // The threshold's per-disk branch stays scalar; the default path is the vector one.
        if (k.threshold) return integrateScalar(*this, p, begin, end, k);
        return k.has_accel ? integrateExtrapolatedRange<Real, Pos, true>(p.x.data(), p.y.data(), p.dx.data(), p.dy.data(),
                                                                         p.ax.data(), p.ay.data(), ex.data(), ey.data(),
                                                                         begin, end, k.dt2, k.half_dt2, k.gx, k.gy, k.bounds)
                           : integrateExtrapolatedRange<Real, Pos, false>(p.x.data(), p.y.data(), p.dx.data(), p.dy.data(),
                                                                          p.ax.data(), p.ay.data(), ex.data(), ey.data(),
                                                                          begin, end, k.dt2, k.half_dt2, k.gx, k.gy, k.bounds);
    }
    void save(Checkpoint& c) const {
        c.dashpot_dx.assign(ex.begin(), ex.end());
        c.dashpot_dy.assign(ey.begin(), ey.end());
    }
    bool canRestore(const Checkpoint& c, std::size_t n) const { return c.dashpot_dx.size() == n && c.dashpot_dy.size() == n; }
    void load(const Checkpoint& c, std::size_t i) {
        ex[i] = static_cast<Real>(c.dashpot_dx[i]);
        ey[i] = static_cast<Real>(c.dashpot_dy[i]);
    }
};

/// The forms that keep a velocity v in (dx, dy): the dashpots read it as it is (scale 1).
template <class Real, class Pos>
struct VelocityStateForm : FormBase<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    /// x += v·dt, unless the step is below the velocity threshold (then v = 0 and x stays).
    static void driftWithVelocity(Store& p, std::size_t i, const IntegrateParams<Real>& k, Real min_step2) {
        const Real sx = p.dx[i] * k.dt, sy = p.dy[i] * k.dt;
        if (k.threshold && sx * sx + sy * sy < min_step2) {
            p.dx[i] = p.dy[i] = Real(0);
        } else {
            p.x[i] += sx;
            p.y[i] += sy;
        }
    }
    VelocitySource<Real> velocitySource(Store& p, double) {
        return {p.dx.data(), p.dy.data(), Real(1), false, p.dx.data(), p.dy.data(), Real(1)};
    }
    /// The drift x += v·dt (driftWithVelocity), v as it is after the update.
    Real maxStep2(const Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) const {
        return largestStep2(p.dx.data(), p.dy.data(), begin, end, k.dt);
    }
    void setVelocity(Store& p, std::size_t i, double vx, double vy, double) {
        p.dx[i] = static_cast<Real>(vx);
        p.dy[i] = static_cast<Real>(vy);
    }
};

/// (x, v_{n−1/2}): v += a·dt, x += v·dt.
template <class Real, class Pos>
struct SymplecticEulerForm : VelocityStateForm<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    static constexpr const char* kDescription = "symplectic Euler (x, v)";

    double velocity(Pos, Real s, double a, double dt) const { return double(s) + 0.5 * a * dt; }
    /// v_{−1/2} = v0 − ½·a0·dt.
    void startUp(Store& p, std::size_t i, Real ax, Real ay, double dt) {
        p.dx[i] -= ax * static_cast<Real>(0.5 * dt);
        p.dy[i] -= ay * static_cast<Real>(0.5 * dt);
    }
    void rescale(Store& p, std::size_t i, double vx, double vy, double ax, double ay, double dt) {
        p.dx[i] = static_cast<Real>(vx - 0.5 * ax * dt);
        p.dy[i] = static_cast<Real>(vy - 0.5 * ay * dt);
    }
    void update(Store& p, std::size_t i, Real ax, Real ay, const IntegrateParams<Real>& k, Real min_step2) {
        p.dx[i] += ax * k.dt;
        p.dy[i] += ay * k.dt;
        VelocityStateForm<Real, Pos>::driftWithVelocity(p, i, k, min_step2);
    }
    bool integrate(Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) {
        return integrateScalar(*this, p, begin, end, k);
    }
};

/// (x, v_n): the first half kick and the drift here, the second kick after the forces.
template <class Real, class Pos>
struct VelocityVerletForm : VelocityStateForm<Real, Pos> {
    using Store = ParticleStore<Real, Pos>;
    static constexpr const char* kDescription = "velocity Verlet (x, v)";
    static constexpr bool kSecondKick = true;

    double velocity(Pos, Real s, double, double) const { return double(s); }
    void startUp(Store&, std::size_t, Real, Real, double) {} // keeps v0
    void rescale(Store&, std::size_t, double, double, double, double, double) {} // v is stored as it is
    void update(Store& p, std::size_t i, Real ax, Real ay, const IntegrateParams<Real>& k, Real min_step2) {
        p.dx[i] += ax * k.half_dt;
        p.dy[i] += ay * k.half_dt;
        VelocityStateForm<Real, Pos>::driftWithVelocity(p, i, k, min_step2);
    }
    bool integrate(Store& p, std::size_t begin, std::size_t end, const IntegrateParams<Real>& k) {
        return integrateScalar(*this, p, begin, end, k);
    }
    /// v_{n+1} = v_{n+1/2} + ½·a_{n+1}·dt.
    void secondKick(Store& p, Executor& executor, Real half_dt, Real gx, Real gy, bool has_accel) {
        forEachSlot(executor, p.size(), [&](std::size_t i) {
            p.dx[i] += ((has_accel ? p.ax[i] : Real(0)) + gx) * half_dt;
            p.dy[i] += ((has_accel ? p.ay[i] : Real(0)) + gy) * half_dt;
        });
    }
};

template <class Real, class Pos>
using FormVariant = std::variant<DisplacementForm<Real, Pos>, AbsoluteForm<Real, Pos>, ExtrapolatedForm<Real, Pos>,
                               SymplecticEulerForm<Real, Pos>, VelocityVerletForm<Real, Pos>>;

/// The one choice of form from the scene's [numerics].
template <class Real, class Pos>
FormVariant<Real, Pos> makeStateForm(const NumericsSettings& m) {
    if (m.integrator == Integrator::VelocityVerlet) return VelocityVerletForm<Real, Pos>{};
    if (m.integrator == Integrator::SymplecticEuler) return SymplecticEulerForm<Real, Pos>{};
    // Not under mixed precision: stateConflict() refuses that pairing before an engine is built.
    if (m.state == StateForm::Absolute) {
        if constexpr (std::is_same_v<Real, Pos>) return AbsoluteForm<Real, Pos>{};
    }
    if (dashpotExtrapolates(m)) return ExtrapolatedForm<Real, Pos>{};
    return DisplacementForm<Real, Pos>{};
}

} // namespace particles::detail
