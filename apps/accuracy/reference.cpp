#include "accuracy/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace particles::app::accuracy {

namespace {
constexpr double kPi = std::numbers::pi;
}

CollisionReference unclampedReference(double zeta, double omega0) {
    const double s = std::sqrt(1.0 - zeta * zeta);
    const double omega_d = omega0 * s;
    CollisionReference r;
    r.contact_time = kPi / omega_d;
    r.restitution = std::exp(-kPi * zeta / s);
    // atan2(s, ζ) = atan(s/ζ), and π/2 at ζ = 0, where the factor is exactly 1.
    r.max_overlap = std::exp(-zeta / s * std::atan2(s, zeta)) / omega0;
    return r;
}

CollisionReference clampedReference(double zeta, double omega0) {
    const double beta = zeta * omega0;
    const double omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
    const double t_f = (kPi - std::atan2(2.0 * beta * omega_d, omega0 * omega0 - 2.0 * beta * beta)) / omega_d;
    CollisionReference r = unclampedReference(zeta, omega0);
    r.restitution = std::exp(-beta * t_f) * (beta * std::sin(omega_d * t_f) - omega_d * std::cos(omega_d * t_f)) / omega_d;
    r.contact_time = t_f + 2.0 * zeta / omega0;
    return r;
}

double dampingFor(double zeta, double stiffness, double mass_eff) { return 2.0 * zeta * std::sqrt(stiffness * mass_eff); }

StandaloneCollision rk4Collision(double stiffness, double damping, double mass_eff, bool clamp, double v0, double g0,
                                 double dt) {
    // State (g, u): g' = u, u' = F/m_eff with F the repulsive contact force while g < 0.
    auto accel = [&](double g, double u) {
        if (g >= 0.0) return 0.0;
        double f = stiffness * (-g) - damping * u;
        if (clamp) f = std::max(f, 0.0);
        return f / mass_eff;
    };
    StandaloneCollision out;
    double g = g0, u = -v0, t = 0.0;
    double t_in = -1.0;
    const long max_steps = static_cast<long>(4.0 * g0 / (v0 * dt)) + 100000;
    for (long n = 0; n < max_steps; ++n) {
        const double k1g = u, k1u = accel(g, u);
        const double k2g = u + 0.5 * dt * k1u, k2u = accel(g + 0.5 * dt * k1g, u + 0.5 * dt * k1u);
        const double k3g = u + 0.5 * dt * k2u, k3u = accel(g + 0.5 * dt * k2g, u + 0.5 * dt * k2u);
        const double k4g = u + dt * k3u, k4u = accel(g + dt * k3g, u + dt * k3u);
        const double g_prev = g;
        g += dt / 6.0 * (k1g + 2.0 * k2g + 2.0 * k3g + k4g);
        u += dt / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        t += dt;
        ++out.steps;
        // Entry: the previous state was in free flight at speed v0, so the line from it is exact.
        if (t_in < 0.0 && g < 0.0) t_in = (t - dt) + g_prev / v0;
        if (t_in >= 0.0) out.max_overlap = std::max(out.max_overlap, -g);
        if (t_in >= 0.0 && g >= 0.0 && u > 0.0) {
            // Exit: from here the flight is free; extend its line back to g = 0.
            out.contact_time = (t - g / u) - t_in;
            out.restitution = u / v0;
            return out;
        }
    }
    out.restitution = out.contact_time = std::nan("");
    return out;
}

} // namespace particles::app::accuracy
