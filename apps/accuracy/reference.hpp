#pragma once
// Analytic references of one linear spring-dashpot contact (docs/numerics.md §2.1, §2.2), computed from
// the formulas, never typed in, and a standalone RK4 of the same head-on collision: the negative
// control of §2.4 (a 4th-order method loses its order at the contact's kink).

namespace particles::app::accuracy {

/// What one collision should give, for closing speed v0 = 1 (the overlap scales with v0).
struct CollisionReference {
    double restitution = 0.0;   ///< e
    double contact_time = 0.0;  ///< from δ = 0 at entry to δ = 0 at exit (what the gap measures)
    double max_overlap = 0.0;   ///< δ_max / v0 (unit: s)
};

/// §2.1, unclamped: e = exp(−πζ/√(1−ζ²)), t_c = π/ω_d, δ_max = (v0/ω0)·exp(−ζ/√(1−ζ²)·atan(√(1−ζ²)/ζ)).
/// omega0 = √(k/m_eff); 0 ≤ ζ < 1.
CollisionReference unclampedReference(double zeta, double omega0);

/// §2.2, clamped (F = max(F, 0)): with β = ζω0 the force vanishes at
/// ω_d·t_f = π − atan2(2βω_d, ω0² − 2β²) and e = e^{−βt_f}(β sin ω_d t_f − ω_d cos ω_d t_f)/ω_d.
/// After t_f the disks fly apart unforced while still overlapped (k·δ = c·e·v0), so the gap closes
/// c/k = 2ζ/ω0 later: contact_time = t_f + 2ζ/ω0. δ_max is the unclamped one (the clamp acts only
/// after the maximum).
CollisionReference clampedReference(double zeta, double omega0);

/// c = 2ζ√(k·m_eff).
double dampingFor(double zeta, double stiffness, double mass_eff);

/// The §2.4 measurement on one standalone 1D collision: the gap g (< 0 in contact) and the
/// separation speed u, integrated by classical RK4 with the force F = k·δ − c·u (clamped:
/// max(F, 0)) acting on m_eff while g < 0. Starts at gap g0 > 0 closing at v0; the entry and exit
/// times are the free-flight lines' crossings of g = 0.
struct StandaloneCollision {
    double restitution = 0.0;
    double contact_time = 0.0;
    double max_overlap = 0.0;
    long steps = 0;
};
StandaloneCollision rk4Collision(double stiffness, double damping, double mass_eff, bool clamp, double v0, double g0,
                                 double dt);

} // namespace particles::app::accuracy
