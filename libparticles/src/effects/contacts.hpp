#pragma once
// [contacts]: disk–disk spring-dashpot along the normal (physics/spring_damper.hpp), over the
// pairs the hash grid finds, in the two-colour striped loop (grid/stripe_scheduler.hpp).
//
// One pair walk, forEachContact(), serves the forces, the energy and the search for the deepest
// pair that a warning names, so the three always agree on which pairs touch and on their overlap.
// Kernel variants (numerics.sqrt, numerics.response) are template parameters chosen once, in
// core/pipeline.hpp.

#include <algorithm>
#include <string>
#include <vector>

#include "effects/effect.hpp"
#include "grid/stripe_scheduler.hpp"
#include "particles/scene.hpp"
#include "physics/spring_damper.hpp"

namespace particles::detail {

std::string describeContacts(const ContactSettings& c, const NumericsSettings& numerics, const HashGrid& grid);

template <class Real, class Pos, SqrtMode Mode, bool Impulse>
class ContactsEffect final : public Effect<Real, Pos> {
public:
    ContactsEffect(const ContactSettings& settings, const NumericsSettings& numerics)
        : m_settings(settings), m_numerics(numerics),
          m_law{static_cast<Real>(settings.stiffness), static_cast<Real>(settings.damping), settings.clamp} {}

    /// Per disk: the grid's item, cell and bucket tables, its reorder buffer and about one cell
    /// start per disk; under mixed precision the positions' own reorder buffer.
    static std::size_t bytesPerParticle(std::size_t real, std::size_t pos) {
        return 4 * 4 + real + (pos != real ? pos : 0);
    }

    const char* name() const override { return "contacts"; }
    std::string describe(const HashGrid* grid) const override { return describeContacts(m_settings, m_numerics, *grid); }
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
    void apply(EffectContext<Real, Pos>& ctx) override {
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
    ContactSettings m_settings;
    NumericsSettings m_numerics;
    SpringDamper<Real> m_law;
    std::vector<TaskOverlap> m_deepest; // per stripe
};

} // namespace particles::detail
