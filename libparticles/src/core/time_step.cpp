#include "core/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "core/text.hpp"
#include "particles/errors.hpp"

namespace particles::detail {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kStepsPerContact = 50.0; // MercuryDPM's t_c/50 (docs/numerics.md §1.4)
constexpr double kCeilingFraction = 0.3;

/// Numbers in the time-step messages: 4 significant digits.
std::string fmt(double v) { return num(v, 4); }
} // namespace

double dampingRatio(double stiffness, double damping, double mass_eff) {
    return damping / (2.0 * std::sqrt(stiffness * mass_eff));
}

double contactTime(double stiffness, double damping, double mass_eff) {
    const double omega0 = std::sqrt(stiffness / mass_eff);
    const double zeta = dampingRatio(stiffness, damping, mass_eff);
    // Overdamped contacts never rebound; the undamped half period is the time scale left.
    if (zeta >= 1.0) return kPi / omega0;
    return kPi / (omega0 * std::sqrt(1.0 - zeta * zeta));
}

std::pair<double, double> stiffestMode(double stiffness, double damping, const FrictionSettings& friction) {
    if (!friction.enabled()) return {stiffness, damping};
    double k_t = 3.0 * friction.stiffnessFor(stiffness), c_t = 3.0 * friction.dampingFor(damping);
    if (friction.rolling()) {
        // The coupled mode: the stiffnesses' sum, at the larger of the two modes' damping ratios
        // (c/√k over the same mass), which gives the smaller stable step.
        const double k_r = 2.0 * friction.rollingStiffnessFor(stiffness);
        const double c_r = 2.0 * friction.rollingDampingFor(stiffness, damping);
        const double ratio = std::max(c_t / std::sqrt(k_t), c_r / std::sqrt(k_r));
        k_t += k_r;
        c_t = ratio * std::sqrt(k_t);
    }
    return k_t > stiffness ? std::pair{k_t, c_t} : std::pair{stiffness, damping};
}

double criticalProduct(double zeta) { return 2.0 * (std::sqrt(1.0 + zeta * zeta) - zeta); }

// The extrapolated velocity's recurrence is of third order (x, d, a_prev); its Jury conditions
// reduce to the lagged limit at twice the damping (docs/numerics.md §1.2).
double criticalProduct(double zeta, bool extrapolated) { return criticalProduct(extrapolated ? 2.0 * zeta : zeta); }

TimeStepInfo analyseTimeStep(const Scene& scene, const std::vector<ObstacleSpring>& obstacles, double mass_min,
                             double radius_min, double radius_max, bool force, std::vector<std::string>* warnings) {
    TimeStepInfo info;
    const bool extrapolated = dashpotExtrapolates(scene.numerics);
    info.mass_min = mass_min;
    info.radius_max = radius_max;
    info.radius_min = radius_min;
    info.dt_auto = scene.time.dt_auto;
    // The contacts' stiffer mode: the normal spring, or with friction the tangential one.
    ContactSettings contacts = scene.contacts;
    std::tie(contacts.stiffness, contacts.damping) = stiffestMode(contacts.stiffness, contacts.damping, contacts.tangential);
    const double inf = std::numeric_limits<double>::infinity();

    double t_c = inf;
    if (contacts.enabled) {
        t_c = contactTime(contacts.stiffness, contacts.damping, 0.5 * mass_min);
        info.governing = "disk pair";
    }
    for (const ObstacleSpring& o : obstacles) {
        const double t_wall = contactTime(o.stiffness, o.damping, mass_min);
        if (t_wall < t_c) {
            t_c = t_wall;
            info.governing = o.governing;
        }
    }

    // Design speed (H5): δ_max ≈ v/ω0, so the stiffest, lightest contact reaches 1 % of R_min at
    // v = 0.01·R_min·ω0 (MercuryDPM's getMaximumVelocity is the same with 100 %).
    double omega0 = 0.0;
    if (contacts.enabled) omega0 = std::sqrt(contacts.stiffness / (0.5 * mass_min));
    for (const ObstacleSpring& o : obstacles) omega0 = std::max(omega0, std::sqrt(o.stiffness / mass_min));
    info.design_speed = 0.01 * radius_min * omega0;
    info.warning_speed = contacts.overlap_warning * radius_min * omega0;

    // With disk contacts, the pile's top mode, a disk against the stiffest obstacle beside it;
    // without, each obstacle on its own, the most restrictive one.
    double dt_crit = inf;
    if (contacts.enabled) {
        const double k = contacts.stiffness;
        double omega2 = 6.0 * k / mass_min;
        for (const ObstacleSpring& o : obstacles) omega2 = std::max(omega2, (3.0 * k + o.stiffness) / mass_min);
        const double omega_pair = std::sqrt(2.0 * k / mass_min);
        const double zeta_top = dampingRatio(k, contacts.damping, 0.5 * mass_min) * std::sqrt(omega2) / omega_pair;
        dt_crit = criticalProduct(zeta_top, extrapolated) / std::sqrt(omega2);
    } else {
        for (const ObstacleSpring& o : obstacles)
            dt_crit = std::min(dt_crit, criticalProduct(dampingRatio(o.stiffness, o.damping, mass_min), extrapolated) /
                                            std::sqrt(o.stiffness / mass_min));
    }
    info.contact_time = std::isfinite(t_c) ? t_c : 0.0;
    info.dt_critical = std::isfinite(dt_crit) ? dt_crit : 0.0;
    info.dt_ceiling = std::isfinite(dt_crit) ? kCeilingFraction * dt_crit : 0.0;

    if (scene.time.dt_auto) {
        if (!std::isfinite(t_c))
            throw ConfigError(scene.time.dt_where.str() +
                              ": dt = \"auto\" needs [contacts], [walls] or [[segments]] to set a time scale; give a number");
        info.dt = std::min(t_c / kStepsPerContact, kCeilingFraction * dt_crit);
    } else {
        info.dt = scene.time.dt;
        if (std::isfinite(dt_crit) && info.dt > dt_crit) {
            const std::string msg = scene.time.dt_where.str() + ": dt = " + fmt(info.dt) +
                                    " s is above the stable limit " + fmt(dt_crit) +
                                    " s of a dense pile with this stiffness, damping and lightest mass " +
                                    fmt(mass_min) + " (docs/numerics.md §1.3); dt = \"auto\" gives " +
                                    fmt(std::min(t_c / kStepsPerContact, kCeilingFraction * dt_crit)) + " s";
            if (!force) throw ConfigError(msg + ", or pass --force to run anyway");
            if (warnings) warnings->push_back(msg + "; running anyway (--force)");
        } else if (warnings && std::isfinite(dt_crit) && info.dt > kCeilingFraction * dt_crit) {
            warnings->push_back("dt = " + fmt(info.dt) + " s is above 0.3 of the dense-pile limit (" +
                                fmt(dt_crit) + " s): contacts opening and closing may pump energy in");
        }
        if (warnings && std::isfinite(t_c) && t_c / info.dt < 10.0)
            warnings->push_back("dt = " + fmt(info.dt) + " s gives only " + fmt(t_c / info.dt) +
                                " steps per contact (t_c = " + fmt(t_c) + " s); restitution will be inaccurate");
    }
    info.steps_per_contact = std::isfinite(t_c) ? t_c / info.dt : 0.0;
    return info;
}

} // namespace particles::detail
