#pragma once
// The disks' friction state in the store (ω, torque, the wall and segment slips: ParticleStore's
// friction arrays) and in a Checkpoint, and the rotation update: the engine's (core/simulation.cpp)
// one place for them. The per-pair slips of the contacts are the effect's (effects/frictional_contacts.hpp).

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "core/particle_store.hpp"
#include "core/text.hpp"
#include "particles/errors.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

/// 1/I of slot i, a solid disk: I = ½ m r².
template <class Real, class Pos>
Real inverseInertia(const ParticleStore<Real, Pos>& p, std::size_t i) {
    const Real r = p.radius[i];
    return Real(2) * p.inv_mass[i] / (r * r);
}

/// ω += τ/I·dt, τ = 0 over slots [begin, end): the lagged update of the translation (the ω of
/// the step just taken).
template <class Real, class Pos>
void integrateRotation(ParticleStore<Real, Pos>& p, std::size_t begin, std::size_t end, Real dt) {
    for (std::size_t i = begin; i < end; ++i) {
        p.omega[i] += p.torque[i] * inverseInertia(p, i) * dt;
        p.torque[i] = Real(0);
    }
}

namespace friction_state {
/// K per-slot arrays as one array of K values per slot (the checkpoint's layout); empty when off.
template <class Arrays>
void interleave(bool on, const Arrays& arrays, std::size_t n, std::vector<double>& to) {
    const std::size_t per = arrays.size();
    to.assign(on ? per * n : 0, 0.0);
    for (std::size_t i = 0; i < n && on; ++i)
        for (std::size_t k = 0; k < per; ++k) to[per * i + k] = arrays[k][i];
}
/// ... and back, into arrays already sized for n slots.
template <class Arrays>
void deinterleave(bool on, const std::vector<double>& from, std::size_t n, Arrays& arrays) {
    const std::size_t per = arrays.size();
    using Real = typename Arrays::value_type::value_type;
    for (std::size_t i = 0; i < n && on; ++i)
        for (std::size_t k = 0; k < per; ++k) arrays[k][i] = static_cast<Real>(from[per * i + k]);
}
} // namespace friction_state

/// The store's friction arrays into the checkpoint (cleared where the scene has none).
template <class Real, class Pos>
void saveFrictionState(const ParticleStore<Real, Pos>& p, Checkpoint& out) {
    const std::size_t n = p.size();
    out.omega.assign(p.omega.begin(), p.omega.end()); // empty without rotation
    out.torque.assign(p.torque.begin(), p.torque.end());
    friction_state::interleave(p.wall_friction, p.wall_slip, n, out.wall_slip);
    friction_state::interleave(p.segment_friction, p.segment_key, n, out.segment_key);
    friction_state::interleave(p.segment_friction, p.segment_slip, n, out.segment_slip);
    friction_state::interleave(p.wall_rolling, p.wall_roll, n, out.wall_roll);
    friction_state::interleave(p.segment_rolling, p.segment_roll, n, out.segment_roll);
}

/// A checkpoint's friction arrays into the store, sized for it (checkFrictionState() passed).
template <class Real, class Pos>
void loadFrictionState(const Checkpoint& c, ParticleStore<Real, Pos>& p) {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n && p.rotating; ++i) {
        p.omega[i] = static_cast<Real>(c.omega[i]);
        p.torque[i] = static_cast<Real>(c.torque[i]);
    }
    friction_state::deinterleave(p.wall_friction, c.wall_slip, n, p.wall_slip);
    friction_state::deinterleave(p.segment_friction, c.segment_key, n, p.segment_key);
    friction_state::deinterleave(p.segment_friction, c.segment_slip, n, p.segment_slip);
    friction_state::deinterleave(p.wall_rolling, c.wall_roll, n, p.wall_roll);
    friction_state::deinterleave(p.segment_rolling, c.segment_roll, n, p.segment_roll);
}

/// A checkpoint's rotation and slip arrays fit a store like `p` of n disks (of total ids, with
/// `segments` segment walls, contact rolling resistance or not); throws ConfigError before
/// anything changes otherwise.
template <class Real, class Pos>
void checkFrictionState(const Checkpoint& c, const ParticleStore<Real, Pos>& p, std::size_t n, std::size_t total,
                        std::size_t segments, bool contact_rolling) {
    const auto expect = [&](const char* what, std::size_t size, std::size_t want) {
        if (size != want)
            throw ConfigError(std::string("checkpoint ") + what + " has " + std::to_string(size) + " values, " +
                              "the scene needs " + std::to_string(want) +
                              (want > 0 && size == 0 ? " (written without friction?)" : ""));
    };
    expect("omega", c.omega.size(), p.rotating ? n : 0);
    expect("torque", c.torque.size(), p.rotating ? n : 0);
    expect("wall_slip", c.wall_slip.size(), p.wall_friction ? 4 * n : 0);
    expect("segment_key", c.segment_key.size(), p.segment_friction ? kSegmentSlots * n : 0);
    expect("segment_slip", c.segment_slip.size(), p.segment_friction ? kSegmentSlots * n : 0);
    expect("wall_roll", c.wall_roll.size(), p.wall_rolling ? 4 * n : 0);
    expect("segment_roll", c.segment_roll.size(), p.segment_rolling ? kSegmentSlots * n : 0);
    for (const double key : c.segment_key)
        if (!(key >= 0.0 && key <= static_cast<double>(segments) && key == std::floor(key)))
            throw ConfigError("checkpoint segment_key " + num(key) + " is not a segment of the scene (1.." +
                              std::to_string(segments) + ") or 0");
    expect("contact_b", c.contact_b.size(), c.contact_a.size());
    expect("contact_slip", c.contact_slip.size(), c.contact_a.size());
    expect("contact_roll", c.contact_roll.size(), contact_rolling ? c.contact_a.size() : 0);
    for (std::size_t k = 0; k < c.contact_a.size(); ++k) {
        const std::int64_t a = c.contact_a[k], b = c.contact_b[k];
        if (!(a >= 0 && a < b && static_cast<std::size_t>(b) < total && std::isfinite(c.contact_slip[k])) ||
            (k > 0 && !(c.contact_a[k - 1] < a || (c.contact_a[k - 1] == a && c.contact_b[k - 1] < b))))
            throw ConfigError("checkpoint contact " + std::to_string(k) + " (" + std::to_string(a) + ", " +
                              std::to_string(b) + ", slip " + num(c.contact_slip[k]) + ") is not a pair of ids a < b of 0.." +
                              std::to_string(total - 1) + " in increasing order with a finite slip");
    }
    for (const auto* v : {&c.omega, &c.torque, &c.wall_slip, &c.segment_slip, &c.wall_roll, &c.segment_roll, &c.contact_roll})
        for (const double x : *v)
            if (!std::isfinite(x)) throw ConfigError("checkpoint rotation or wall slip holds a value that is not finite");
}

} // namespace particles::detail
