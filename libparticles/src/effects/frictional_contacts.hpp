#pragma once
// [contacts] with contacts.friction > 0: the normal spring-dashpot of contacts.hpp and the
// tangential spring with history of physics/tangential_spring.hpp, with the torques they give
// (docs/numerics.md §7). A frictionless scene never builds this effect: its speed and its bits
// are those of contacts.hpp.
//
// Over the neighbour list only: the slip ξ of a pair lives in the list's pair numbering (one slot
// per pair, written by its owner's task), held by particle ids across a rebuild (holdPairState(),
// takePairState()), so it survives the rebuilds, reorders and removals that renumber the pairs.
// The two passes are those of the frictionless listed walk: (1) every pair once, by its owner,
// into the pair buffers; (2) each disk sums its row in partner-id order, skipping pairs that do
// not touch. Results depend on the physics only, not on the skin, cadences or threads.
//
// With contacts.rolling_friction > 0 each pair slot keeps the rolling displacement ξ_r beside ξ
// (held, placed and checkpointed with it), and its torque R_eff·f_r on the owner (−R_eff·f_r on
// the partner) goes through a third pair buffer. Without, none of that exists or runs.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "effects/contacts.hpp"
#include "effects/effect.hpp"
#include "particles/scene.hpp"
#include "physics/spring_damper.hpp"
#include "physics/tangential_spring.hpp"

namespace particles::detail {

/// The per-pair slip and rolling displacement, held by particle ids (owner < partner) while the
/// list is rebuilt.
struct HeldSlip {
    std::uint64_t key; ///< owner id << 32 | partner id
    double slip;       ///< (unit: m)
    double roll;       ///< ξ_r (unit: m); 0 without rolling resistance
    bool operator<(const HeldSlip& o) const { return key < o.key; }
};

/// Puts the held slips (and, with `roll` non-empty, the rolling displacements) onto the pairs of
/// `list` (zero for the rest): each owner's range of `held` (sorted by key) is merged with its
/// owned partners, which are in partner-id order.
template <class Real>
void placeHeldSlips(const std::vector<HeldSlip>& held, const NeighbourList& list, const std::uint32_t* id,
                    std::size_t n, Executor& executor, std::vector<Real>& slip, std::vector<Real>* roll) {
    slip.assign(list.pairs(), Real(0));
    if (roll) roll->assign(list.pairs(), Real(0));
    if (held.empty()) return;
    Real* out = slip.data();
    Real* out_roll = roll ? roll->data() : nullptr;
    forEachSlot(executor, n, [&](std::size_t i) {
        const std::uint32_t q0 = list.pairBegin()[i], q1 = list.pairBegin()[i + 1];
        if (q0 == q1) return;
        const std::uint32_t* owned = list.ownedPartners(i);
        const std::uint64_t owner = std::uint64_t(id[i]) << 32;
        auto h = std::lower_bound(held.begin(), held.end(), HeldSlip{owner, 0.0, 0.0});
        for (std::uint32_t q = q0; q < q1 && h != held.end() && (h->key >> 32) == id[i]; ++q) {
            const std::uint64_t key = owner | id[owned[q - q0]];
            while (h != held.end() && h->key < key) ++h;
            if (h != held.end() && h->key == key) {
                out[q] = static_cast<Real>(h->slip);
                if (out_roll) out_roll[q] = static_cast<Real>(h->roll);
            }
        }
    });
}

template <class Real, class Pos>
class FrictionalContactsEffect final : public Effect<Real, Pos> {
    using Walk = ContactsEffect<Real, Pos, SqrtMode::Exact, false>;

public:
    FrictionalContactsEffect(const ContactSettings& settings, const NumericsSettings& numerics)
        : m_settings(settings), m_numerics(numerics),
          m_law{static_cast<Real>(settings.stiffness), static_cast<Real>(settings.damping), settings.clamp},
          m_tangential{static_cast<Real>(settings.tangential.stiffnessFor(settings.stiffness)),
                       static_cast<Real>(settings.tangential.dampingFor(settings.damping)),
                       static_cast<Real>(settings.tangential.friction)},
          m_rolling(settings.tangential.rolling()),
          m_roll_law(rollingSpring<Real>(settings.tangential, settings.stiffness, settings.damping)) {}

    const char* name() const override { return "contacts"; }
    std::string describe(const HashGrid* grid) const override {
        return describeContacts(m_settings, m_numerics, *grid, true) + "; " +
               describeFriction(m_settings.tangential, m_settings.stiffness, m_settings.damping) +
               ", slip kept per listed pair" + (m_rolling ? " (rolling: R_eff = r_i r_j/(r_i + r_j))" : "");
    }
    double relaxStiffness() const override { return 6.0 * m_settings.stiffness; }
    std::size_t bytes() const override {
        return (m_slip.capacity() + m_pair_fx.capacity() + m_pair_fy.capacity() + m_pair_ft.capacity() +
                m_roll.capacity() + m_pair_tr.capacity()) *
                   sizeof(Real) +
               m_held.capacity() * sizeof(HeldSlip);
    }

    void apply(EffectContext<Real, Pos>& ctx) override {
        const NeighbourList& list = *ctx.neighbours;
        auto& p = ctx.store;
        const Real* vx = ctx.velocity.x;
        const Real* vy = ctx.velocity.y;
        const Real scale = ctx.velocity.scale;
        const Real* ux = ctx.velocity.step_x;
        const Real* uy = ctx.velocity.step_y;
        const Real step_scale = ctx.velocity.step_scale;
        const Real dt = static_cast<Real>(ctx.dt);
        const bool advances = ctx.advances;
        const std::size_t n = p.size();
        const int chunks = std::max(1, chunkCount(n));
        if (m_slip.size() != list.pairs()) m_slip.assign(list.pairs(), Real(0)); // a list no hold preceded
        if (m_rolling && m_roll.size() != list.pairs()) m_roll.assign(list.pairs(), Real(0));
        m_deepest.resize(static_cast<std::size_t>(chunks));
        for (auto* v : {&m_pair_fx, &m_pair_fy, &m_pair_ft}) v->resize(list.pairs());
        if (m_rolling) m_pair_tr.resize(list.pairs());
        Real* __restrict pfx = m_pair_fx.data();
        Real* __restrict pfy = m_pair_fy.data();
        Real* __restrict pft = m_pair_ft.data();
        Real* __restrict ptr = m_pair_tr.data();
        Real* __restrict slip = m_slip.data();
        Real* __restrict roll = m_roll.data();
        const bool rolling = m_rolling;
        const Real* omega = p.omega.data();
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            Real best_delta = Real(0);
            for (std::size_t i = begin; i < end; ++i) {
                const Real vxi = vx[i], vyi = vy[i], uxi = ux[i], uyi = uy[i], spin_i = p.radius[i] * omega[i];
                Walk::forEachOwnedPair(
                    list, i, p,
                    [&](std::uint32_t q, std::uint32_t j, const ContactGeometry<Real>& g) {
                        const Real dvx = (vx[j] - vxi) * scale, dvy = (vy[j] - vyi) * scale;
                        const Real f_n = m_law.force(g.delta, dvx * g.nx + dvy * g.ny);
                        const Real tx = -g.ny, ty = g.nx; // the tangent, n turned by +90°
                        const Real spin = spin_i + p.radius[j] * omega[j];
                        const Real v_t = dvx * tx + dvy * ty - spin;
                        const Real dux = (ux[j] - uxi) * step_scale, duy = (uy[j] - uyi) * step_scale;
                        const Real u_t = dux * tx + duy * ty - spin;
                        const Real f_t = m_tangential.force(slip[q], u_t, v_t, f_n, dt, advances);
                        pfx[q] = f_n * g.nx + f_t * tx; // the force on the partner j
                        pfy[q] = f_n * g.ny + f_t * ty;
                        pft[q] = f_t;
                        if (rolling) {
                            const Real r_i = p.radius[i], r_j = p.radius[j], r_eff = r_i * r_j / (r_i + r_j);
                            const Real v_r = r_eff * (omega[i] - omega[j]);
                            ptr[q] = r_eff * m_roll_law.force(roll[q], v_r, f_n, dt, advances); // on the owner i
                        }
                        best_delta = std::max(best_delta, g.delta);
                    },
                    [&](std::uint32_t q) {
                        pfx[q] = std::numeric_limits<Real>::quiet_NaN();
                        slip[q] = Real(0); // a contact that ended forgets its slip
                        if (rolling) roll[q] = Real(0);
                    });
            }
            m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(best_delta), chunk};
        });
        // depends on: every pair's force from the pass above (a disk's partners are in any chunk)
        const std::uint32_t* offset = list.offsets();
        const std::uint32_t* pair_begin = list.pairBegin();
        const std::uint32_t* __restrict pair_of = list.pairOf();
        Real* __restrict ax = p.ax.data();
        Real* __restrict ay = p.ay.data();
        Real* __restrict torque = p.torque.data();
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i) {
                const std::uint32_t k1 = offset[i + 1];
                const std::uint32_t owned_from = k1 - (pair_begin[i + 1] - pair_begin[i]);
                Real fx = Real(0), fy = Real(0), ft = Real(0);
                for (std::uint32_t k = offset[i]; k < k1; ++k) {
                    const std::uint32_t q = pair_of[k];
                    const Real qx = pfx[q];
                    if (std::isnan(qx)) continue;
                    // The partner's force is the owner's negated; the torque's lever arm turns
                    // with the normal, so both disks feel −r·F_t (docs/numerics.md §7).
                    fx += k >= owned_from ? qx : -qx;
                    fy += k >= owned_from ? pfy[q] : -pfy[q];
                    ft += pft[q];
                }
                ax[i] -= fx * p.inv_mass[i];
                ay[i] -= fy * p.inv_mass[i];
                torque[i] -= ft * p.radius[i];
                if (!rolling) continue;
                Real tr = Real(0); // the rolling torques, +R_eff·f_r on the owner, − on the partner
                for (std::uint32_t k = offset[i]; k < k1; ++k) {
                    const std::uint32_t q = pair_of[k];
                    if (std::isnan(pfx[q])) continue;
                    tr += k >= owned_from ? ptr[q] : -ptr[q];
                }
                torque[i] += tr;
            }
        });
    }

    EnergySums energy(const ObserveContext<Real, Pos>& ctx) const override {
        const SpringDamper<double> law{m_settings.stiffness, m_settings.damping, m_settings.clamp};
        const double k_t = m_settings.tangential.stiffnessFor(m_settings.stiffness);
        const double k_r = m_settings.tangential.rollingStiffnessFor(m_settings.stiffness);
        const std::size_t n = ctx.store.size();
        const bool slips = m_slip.size() == ctx.neighbours->pairs();
        const bool rolls = m_rolling && m_roll.size() == ctx.neighbours->pairs();
        return sumOverTasks(ctx.executor, std::max(1, chunkCount(n)), [&](int chunk) {
            EnergySums e;
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i)
                Walk::template forEachOwnedPair<SqrtMode::Exact>(
                    *ctx.neighbours, i, ctx.store,
                    [&](std::uint32_t q, std::uint32_t, const ContactGeometry<Real>& g) {
                        const double xi = slips ? static_cast<double>(m_slip[q]) : 0.0;
                        e.potential += law.energy(g.delta) + 0.5 * k_t * xi * xi;
                        if (rolls) {
                            const double xi_r = static_cast<double>(m_roll[q]);
                            e.potential += 0.5 * k_r * xi_r * xi_r;
                        }
                        e.max_overlap = std::max(e.max_overlap, static_cast<double>(g.delta));
                        ++e.contacts;
                    },
                    [](std::uint32_t) {});
            return e;
        });
    }

    TaskOverlap takeDeepest() override { return takeDeepestOf(m_deepest); }

    std::string whoOverlaps(const ObserveContext<Real, Pos>& ctx, const TaskOverlap& o) const override {
        return m_walk_names.whoOverlaps(ctx, o);
    }

    void holdPairState(const ObserveContext<Real, Pos>& ctx) override {
        if (m_holding) return;
        m_holding = true;
        m_held.clear();
        collect(ctx, m_held);
    }

    void takePairState(const ObserveContext<Real, Pos>& ctx) override {
        placeHeldSlips(m_held, *ctx.neighbours, ctx.store.id.data(), ctx.store.size(), ctx.executor, m_slip,
                       m_rolling ? &m_roll : nullptr);
        m_held.clear();
        m_holding = false;
    }

    void savePairState(const ObserveContext<Real, Pos>& ctx, Checkpoint& c) const override {
        std::vector<HeldSlip> pairs;
        collect(ctx, pairs);
        c.contact_a.clear();
        c.contact_b.clear();
        c.contact_slip.clear();
        c.contact_roll.clear();
        for (const HeldSlip& h : pairs) {
            c.contact_a.push_back(static_cast<std::int64_t>(h.key >> 32));
            c.contact_b.push_back(static_cast<std::int64_t>(h.key & 0xffffffffu));
            c.contact_slip.push_back(h.slip);
            if (m_rolling) c.contact_roll.push_back(h.roll);
        }
    }

    /// The engine's restore() has checked the ids (distinct pairs of ids a < b of the run).
    void loadPairState(const Checkpoint& c) override {
        m_held.clear();
        for (std::size_t k = 0; k < c.contact_a.size(); ++k)
            m_held.push_back({std::uint64_t(c.contact_a[k]) << 32 | std::uint64_t(c.contact_b[k]), c.contact_slip[k],
                              m_rolling ? c.contact_roll[k] : 0.0});
        std::sort(m_held.begin(), m_held.end());
        m_holding = true;
    }

private:
    /// The pairs of the current list with a non-zero slip or ξ_r, by ids, sorted (zeros are a fresh
    /// contact's).
    void collect(const ObserveContext<Real, Pos>& ctx, std::vector<HeldSlip>& out) const {
        const NeighbourList& list = *ctx.neighbours;
        if (m_slip.size() != list.pairs()) return;
        const bool rolls = m_rolling && m_roll.size() == list.pairs();
        const auto& p = ctx.store;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const std::uint32_t q0 = list.pairBegin()[i], q1 = list.pairBegin()[i + 1];
            const std::uint32_t* owned = list.ownedPartners(i);
            for (std::uint32_t q = q0; q < q1; ++q) {
                const Real xi_r = rolls ? m_roll[q] : Real(0);
                if (m_slip[q] != Real(0) || xi_r != Real(0))
                    out.push_back({std::uint64_t(p.id[i]) << 32 | p.id[owned[q - q0]], static_cast<double>(m_slip[q]),
                                   static_cast<double>(xi_r)});
            }
        }
        std::sort(out.begin(), out.end());
    }

    ContactSettings m_settings;
    NumericsSettings m_numerics;
    SpringDamper<Real> m_law;
    TangentialSpring<Real> m_tangential;
    Walk m_walk_names{m_settings, m_numerics, true}; // the frictionless walk's warning text, shared
    std::vector<TaskOverlap> m_deepest;               // per chunk
    std::vector<Real> m_slip;                         // ξ per listed pair (unit: m)
    std::vector<Real> m_pair_fx, m_pair_fy;           // the force on the partner; NaN: not touching
    std::vector<Real> m_pair_ft;                      // its tangential component along t
    bool m_rolling;                                   // contacts.rolling_friction > 0
    TangentialSpring<Real> m_roll_law;                // the rolling law (physics/tangential_spring.hpp)
    std::vector<Real> m_roll;                         // ξ_r per listed pair (unit: m), with rolling only
    std::vector<Real> m_pair_tr;                      // the rolling torque on the owner, with rolling only
    std::vector<HeldSlip> m_held;                     // by ids, between hold and take
    bool m_holding = false;
};

} // namespace particles::detail
