#pragma once
// [contacts]: disk–disk spring-dashpot along the normal (physics/spring_damper.hpp), over the
// pairs the hash grid finds, in the two-colour striped loop (grid/stripe_scheduler.hpp).
//
// Two pair walks, each serving the forces, the energy and the search for the deepest pair that a
// warning names, so the three always agree on which pairs touch and on their overlap:
//   listed   (the default) each disk's row of the neighbour list (grid/neighbour_list.hpp), in
//            partner-id order; a disk sums its own force and writes only its own slot. Results
//            depend on the physics only, not on the skin, cell size, cadences or threads.
//   striped  the grid's half stencil, every step, in the two-colour loop: contacts.neighbour_list
//            = false, and the impulse response (its Gauss–Seidel order needs each pair once).
// Kernel variants (numerics.sqrt, numerics.response) are template parameters chosen once, in
// core/pipeline.hpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "effects/contact_kernel.hpp"
#include "effects/effect.hpp"
#include "grid/stripe_scheduler.hpp"
#include "particles/scene.hpp"
#include "physics/spring_damper.hpp"

namespace particles::detail {

std::string describeContacts(const ContactSettings& c, const NumericsSettings& numerics, const HashGrid& grid, bool listed);

template <class Real, class Pos, SqrtMode Mode, bool Impulse>
class ContactsEffect final : public Effect<Real, Pos> {
public:
    /// listed: the pairs come from the neighbour list (EffectContext::neighbours), not the grid.
    ContactsEffect(const ContactSettings& settings, const NumericsSettings& numerics, bool listed)
        : m_settings(settings), m_numerics(numerics),
          m_law{static_cast<Real>(settings.stiffness), static_cast<Real>(settings.damping), settings.clamp},
          m_listed(listed) {}

    /// Rows of a neighbour list per disk that bytesPerParticle() plans for: the six neighbours of
    /// a dense packing and one in the skin.
    static constexpr std::size_t kPlannedEntries = 7;

    /// Per disk: the grid's item, cell and bucket tables, its reorder buffer and about one cell
    /// start per disk; under mixed precision the positions' own reorder buffer; with the list,
    /// its two row tables, about kPlannedEntries entries (partner and pair) and half as many
    /// pairs (their forces).
    static std::size_t bytesPerParticle(std::size_t real, std::size_t pos, bool listed) {
        const std::size_t list = 2 * 4 + kPlannedEntries * 2 * 4 + (kPlannedEntries * 2 * real + 1) / 2;
        return 4 * 4 + real + (pos != real ? pos : 0) + (listed ? list : 0);
    }

    std::size_t bytes() const override { return (m_pair_fx.capacity() + m_pair_fy.capacity()) * sizeof(Real); }

    const char* name() const override { return "contacts"; }
    std::string describe(const HashGrid* grid) const override {
        return describeContacts(m_settings, m_numerics, *grid, m_listed);
    }
    double relaxStiffness() const override { return 6.0 * m_settings.stiffness; }

    /// visit(i, j, geometry) for every touching pair of stripe s, each pair once. The forces use
    /// the scene's square-root mode; the energy and the warning's search use the exact one, so the
    /// observables measure the state itself, not the kernel's approximation of it.
    template <SqrtMode GeometryMode = Mode, class Store, class Visit>
    static void forEachContact(const HashGrid& grid, int s, const Store& p, Visit&& visit) {
        const std::uint32_t* ids = p.id.data();
        forEachTouchingPairInStripe(grid, s, p.x.data(), p.y.data(), p.radius.data(),
                                    [&](std::uint32_t i, std::uint32_t j, Real rx, Real ry, Real d2, Real S) {
                                        visit(i, j, contactGeometry<GeometryMode>(rx, ry, d2, S, ids[i], ids[j]));
                                    });
    }

    /// Force: accumulate accelerations. Impulse (the seed's response): apply each pair's velocity
    /// change at once, so the pairs after it see the new velocity (Gauss–Seidel, still
    /// deterministic: each stripe walks its pairs in one order, and the colours keep tasks apart).
    /// For each pair slot i owns in the list (partners of higher id, in id order): touch(q, j,
    /// geometry) when it touches, else apart(q); q is the pair's number. The one walk of the
    /// listed pairs: the forces, the energy and the warning's search all take it.
    template <SqrtMode GeometryMode = Mode, class Store, class Touch, class Apart>
    static void forEachOwnedPair(const NeighbourList& list, std::size_t i, const Store& p, Touch&& touch, Apart&& apart) {
        const std::uint32_t q0 = list.pairBegin()[i], q1 = list.pairBegin()[i + 1];
        const std::uint32_t* owned = list.ownedPartners(i);
        const auto xi = p.x[i], yi = p.y[i];
        const Real ri = p.radius[i];
        for (std::uint32_t q = q0; q < q1; ++q) {
            const std::uint32_t j = owned[q - q0];
            const Real rx = static_cast<Real>(p.x[j] - xi), ry = static_cast<Real>(p.y[j] - yi);
            const Real d2 = rx * rx + ry * ry;
            const Real S = ri + p.radius[j];
            if (d2 < S * S)
                touch(q, j, contactGeometry<GeometryMode>(rx, ry, d2, S, p.id[i], p.id[j]));
            else
                apart(q);
        }
    }

    void apply(EffectContext<Real, Pos>& ctx) override {
        if constexpr (!Impulse) {
            if (ctx.neighbours) return applyListed(ctx, *ctx.neighbours);
        }
        auto& p = ctx.store;
        const HashGrid& grid = *ctx.grid;
        Real* ax = p.ax.data();
        Real* ay = p.ay.data();
        Real* vx = ctx.velocity.x;
        Real* vy = ctx.velocity.y;
        const Real scale = ctx.velocity.scale;
        // A velocity change Δv = a·dt in the source's units: a·dt/scale.
        const Real kick = static_cast<Real>(ctx.dt) / scale;
        const Real* inv_mass = p.inv_mass.data();
        m_deepest.resize(static_cast<std::size_t>(std::max(1, grid.stripeCount())));
        runStriped(ctx.executor, grid.stripeCount(), [&](int s) {
            // The deepest overlap as a branchless max (a compare-and-store per pair cost 4 % of the
            // dense pile); the pair is looked up again only when a warning needs its ids.
            Real best_delta = Real(0);
            forEachContact(grid, s, p, [&](std::uint32_t i, std::uint32_t j, const ContactGeometry<Real>& g) {
                const Real v_normal = ((vx[j] - vx[i]) * g.nx + (vy[j] - vy[i]) * g.ny) * scale;
                const Real f = m_law.force(g.delta, v_normal);
                const Real fx = f * g.nx, fy = f * g.ny;
                if constexpr (Impulse) {
                    vx[i] -= fx * inv_mass[i] * kick;
                    vy[i] -= fy * inv_mass[i] * kick;
                    vx[j] += fx * inv_mass[j] * kick;
                    vy[j] += fy * inv_mass[j] * kick;
                } else {
                    ax[i] -= fx * inv_mass[i];
                    ay[i] -= fy * inv_mass[i];
                    ax[j] += fx * inv_mass[j];
                    ay[j] += fy * inv_mass[j];
                }
                best_delta = std::max(best_delta, g.delta);
            });
            m_deepest[static_cast<std::size_t>(s)] = {static_cast<double>(best_delta), s};
        });
        if constexpr (Impulse)
            if (ctx.velocity_changed) ctx.velocity_changed();
    }

    EnergySums energy(const ObserveContext<Real, Pos>& ctx) const override {
        const SpringDamper<double> law{m_settings.stiffness, m_settings.damping, m_settings.clamp};
        if (ctx.neighbours) {
            const std::size_t n = ctx.store.size();
            return sumOverTasks(ctx.executor, std::max(1, chunkCount(n)), [&](int chunk) {
                EnergySums e;
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                for (std::size_t i = begin; i < end; ++i)
                    forEachOwnedPair<SqrtMode::Exact>(
                        *ctx.neighbours, i, ctx.store,
                        [&](std::uint32_t, std::uint32_t, const ContactGeometry<Real>& g) {
                            e.potential += law.energy(g.delta);
                            e.max_overlap = std::max(e.max_overlap, static_cast<double>(g.delta));
                            ++e.contacts;
                        },
                        [](std::uint32_t) {});
                return e;
            });
        }
        return sumOverTasks(ctx.executor, ctx.grid->stripeCount(), [&](int s) {
            EnergySums e;
            forEachContact<SqrtMode::Exact>(*ctx.grid, s, ctx.store, [&](std::uint32_t, std::uint32_t, const ContactGeometry<Real>& g) {
                e.potential += law.energy(g.delta);
                e.max_overlap = std::max(e.max_overlap, static_cast<double>(g.delta));
                ++e.contacts;
            });
            return e;
        });
    }

    TaskOverlap takeDeepest() override { return takeDeepestOf(m_deepest); }

    std::string whoOverlaps(const ObserveContext<Real, Pos>& ctx, const TaskOverlap& o) const override {
        double best = -1.0;
        std::uint32_t bi = 0, bj = 0;
        if (ctx.neighbours) {
            // o.task is a chunk of slots here.
            const std::size_t n = ctx.store.size(), begin = static_cast<std::size_t>(o.task) * kChunkSize;
            for (std::size_t i = begin; i < std::min(n, begin + kChunkSize); ++i)
                forEachOwnedPair<SqrtMode::Exact>(
                    *ctx.neighbours, i, ctx.store,
                    [&](std::uint32_t, std::uint32_t j, const ContactGeometry<Real>& g) {
                        if (g.delta > best) {
                            best = g.delta;
                            bi = static_cast<std::uint32_t>(i);
                            bj = j;
                        }
                    },
                    [](std::uint32_t) {});
            return "particles " + std::to_string(ctx.store.id[bi]) + " and " + std::to_string(ctx.store.id[bj]);
        }
        forEachContact<SqrtMode::Exact>(*ctx.grid, o.task, ctx.store, [&](std::uint32_t i, std::uint32_t j, const ContactGeometry<Real>& g) {
            if (g.delta > best) {
                best = g.delta;
                bi = i;
                bj = j;
            }
        });
        return "particles " + std::to_string(ctx.store.id[bi]) + " and " + std::to_string(ctx.store.id[bj]);
    }

private:
    /// The listed force passes, each one task per chunk of slots: (1) every pair once, by its
    /// owner (the lower id), into the pair buffers; (2) each disk sums its row in partner-id order
    /// through NeighbourList::pairOf(): the owner adds the pair's f·n, the partner its negative,
    /// bit for bit what the partner would compute itself (x_i − x_j = −(x_j − x_i), and the rest
    /// follows), so the sum is that of each disk evaluating its own row, at half the square roots.
    void applyListed(EffectContext<Real, Pos>& ctx, const NeighbourList& list) {
        auto& p = ctx.store;
        const Real* vx = ctx.velocity.x;
        const Real* vy = ctx.velocity.y;
        const Real scale = ctx.velocity.scale;
        const std::size_t n = p.size();
        const int chunks = std::max(1, chunkCount(n));
        const std::uint32_t* offset = list.offsets();
        const std::uint32_t* pair_begin = list.pairBegin();
        m_deepest.resize(static_cast<std::size_t>(chunks));
        m_pair_fx.resize(list.pairs());
        m_pair_fy.resize(list.pairs());
        // Restrict: the pair buffers alias none of the state.
        Real* __restrict pfx = m_pair_fx.data();
        Real* __restrict pfy = m_pair_fy.data();
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            if constexpr (std::is_same_v<Real, float> && Mode == SqrtMode::Exact) {
                // The SIMD kernel (effects/contact_kernel.hpp): the same bits as the loop below.
                const PairKernelInput<Pos> in{p.x.data(), p.y.data(), p.radius.data(), vx, vy, p.id.data(), scale, m_law};
                m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(listedPairForces(list, begin, end, in, pfx, pfy)), chunk};
                return;
            }
            Real best_delta = Real(0);
            for (std::size_t i = begin; i < end; ++i) {
                const Real vxi = vx[i], vyi = vy[i];
                forEachOwnedPair(
                    list, i, p,
                    [&](std::uint32_t q, std::uint32_t j, const ContactGeometry<Real>& g) {
                        const Real v_normal = ((vx[j] - vxi) * g.nx + (vy[j] - vyi) * g.ny) * scale;
                        const Real f = m_law.force(g.delta, v_normal);
                        pfx[q] = f * g.nx;
                        pfy[q] = f * g.ny;
                        best_delta = std::max(best_delta, g.delta);
                    },
                    // A pair that does not touch is marked by a NaN force, which the sum skips.
                    [&](std::uint32_t q) { pfx[q] = std::numeric_limits<Real>::quiet_NaN(); });
            }
            m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(best_delta), chunk};
        });
        // depends on: every pair's force from the pass above (a disk's partners are in any chunk)
        Real* __restrict ax = p.ax.data();
        Real* __restrict ay = p.ay.data();
        const Real* __restrict inv_mass = p.inv_mass.data();
        const std::uint32_t* __restrict pair_of = list.pairOf();
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i) {
                const std::uint32_t k1 = offset[i + 1];
                const std::uint32_t owned_from = k1 - (pair_begin[i + 1] - pair_begin[i]);
                Real fx = Real(0), fy = Real(0);
                for (std::uint32_t k = offset[i]; k < k1; ++k) {
                    const std::uint32_t q = pair_of[k];
                    const Real qx = pfx[q];
                    if (std::isnan(qx)) continue; // not touching: skipped, never added as zero
                    const Real qy = pfy[q];
                    fx += k >= owned_from ? qx : -qx;
                    fy += k >= owned_from ? qy : -qy;
                }
                ax[i] -= fx * inv_mass[i];
                ay[i] -= fy * inv_mass[i];
            }
        });
    }

    ContactSettings m_settings;
    NumericsSettings m_numerics;
    SpringDamper<Real> m_law;
    bool m_listed;
    std::vector<TaskOverlap> m_deepest; // per stripe, or per chunk when listed
    std::vector<Real> m_pair_fx, m_pair_fy; // listed: each pair's f·n from owner to partner; NaN: not touching
};

} // namespace particles::detail
