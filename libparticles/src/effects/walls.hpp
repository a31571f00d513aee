#pragma once
// [walls]: the world's edges as spring-dashpot contacts with infinite mass, on the sides the
// scene names. With a grid (contacts on), only the disks in the outer ring of cells can touch a
// wall (cells are >= 2·r_max), so those cells are visited stripe by stripe; without, every disk,
// chunk by chunk. Each disk is written by one task only.

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "effects/effect.hpp"
#include "particles/scene.hpp"
#include "physics/spring_damper.hpp"
#include "physics/tangential_spring.hpp"

namespace particles::detail {

/// A disk's gaps to the four edges, left, right, bottom, top: {x, W − x, y, H − y}, formed in P
/// and rounded once to T (mixed precision: exact distances to the far walls too). The one place
/// the wall geometry is written.
template <class T, class P>
std::array<T, 4> wallGaps(P x, P y, P width, P height) {
    return {static_cast<T>(x), static_cast<T>(width - x), static_cast<T>(y), static_cast<T>(height - y)};
}

std::string describeWalls(const WallSettings& w);

template <class Real, class Pos>
class WallsEffect final : public Effect<Real, Pos> {
public:
    WallsEffect(const WallSettings& settings, std::array<double, 2> world_size)
        : m_settings(settings), m_world(world_size),
          m_law{static_cast<Real>(settings.stiffness), static_cast<Real>(settings.damping), settings.clamp},
          m_friction(settings.tangential.enabled()),
          m_tangential{static_cast<Real>(settings.tangential.stiffnessFor(settings.stiffness)),
                       static_cast<Real>(settings.tangential.dampingFor(settings.damping)),
                       static_cast<Real>(settings.tangential.friction)},
          m_rolling(settings.tangential.rolling()),
          m_roll(rollingSpring<Real>(settings.tangential, settings.stiffness, settings.damping)) {}

    const char* name() const override { return "walls"; }
    std::string describe(const HashGrid*) const override {
        return describeWalls(m_settings) +
               (m_friction ? "; " + describeFriction(m_settings.tangential, m_settings.stiffness, m_settings.damping) +
                                 ", slip kept per disk and wall" + (m_rolling ? " (rolling: R_eff = r)" : "")
                           : "");
    }
    double relaxStiffness() const override { return m_settings.stiffness; }

    void apply(EffectContext<Real, Pos>& ctx) override {
        auto& p = ctx.store;
        const VelocitySource<Real> source = ctx.velocity;
        const Pos W = static_cast<Pos>(m_world[0]), H = static_cast<Pos>(m_world[1]);
        const auto sides = m_settings.sides;
        const Real dt = static_cast<Real>(ctx.dt);
        const bool advances = ctx.advances;
        auto wall = [&](std::size_t i, Real& best) {
            const Real r = p.radius[i], im = p.inv_mass[i];
            // v_n is the disk's velocity along the wall's inward normal.
            const Real vx = source.x[i] * source.scale, vy = source.y[i] * source.scale;
            const auto gaps = wallGaps<Real>(p.x[i], p.y[i], W, H);
            if (m_friction)
                return frictionalWall(p, i, r, im, vx, vy, source.step_x[i] * source.step_scale,
                                      source.step_y[i] * source.step_scale, gaps, dt, advances, best);
            if (sides[0] && gaps[0] < r) p.ax[i] += m_law.force(r - gaps[0], vx) * im;
            if (sides[1] && gaps[1] < r) p.ax[i] -= m_law.force(r - gaps[1], -vx) * im;
            if (sides[2] && gaps[2] < r) p.ay[i] += m_law.force(r - gaps[2], vy) * im;
            if (sides[3] && gaps[3] < r) p.ay[i] -= m_law.force(r - gaps[3], -vy) * im;
            for (int k = 0; k < 4; ++k)
                if (sides[k]) best = std::max(best, r - gaps[k]);
        };
        const std::size_t n = p.size();
        if (ctx.grid == nullptr) {
            m_deepest.resize(static_cast<std::size_t>(std::max(1, chunkCount(n))));
            ctx.executor.parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                Real best = Real(0);
                for (std::size_t i = begin; i < end; ++i) wall(i, best);
                m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(best), chunk};
            });
            return;
        }
        const HashGrid& grid = *ctx.grid;
        const int nu = grid.nu(), nv = grid.nv();
        const std::uint32_t* start = grid.cellStart();
        const std::uint32_t* items = grid.items();
        m_deepest.resize(static_cast<std::size_t>(std::max(1, grid.stripeCount())));
        ctx.executor.parallelFor(grid.stripeCount(), [&](int s) {
            Real best = Real(0);
            for (int cu = grid.stripeColumnBegin(s); cu < grid.stripeColumnBegin(s + 1); ++cu) {
                const std::size_t column = static_cast<std::size_t>(cu) * nv;
                auto visitCells = [&](std::size_t c0, std::size_t c1) {
                    for (std::uint32_t k = start[c0]; k < start[c1]; ++k) wall(items[k], best);
                };
                if (cu == 0 || cu == nu - 1 || nv <= 2) {
                    visitCells(column, column + nv);
                } else {
                    visitCells(column, column + 1);
                    visitCells(column + nv - 1, column + nv);
                }
            }
            m_deepest[static_cast<std::size_t>(s)] = {static_cast<double>(best), s};
        });
    }

    EnergySums energy(const ObserveContext<Real, Pos>& ctx) const override {
        const SpringDamper<double> law{m_settings.stiffness, m_settings.damping, m_settings.clamp};
        const double k_t = m_settings.tangential.stiffnessFor(m_settings.stiffness);
        const double k_r = m_settings.tangential.rollingStiffnessFor(m_settings.stiffness);
        const std::size_t n = ctx.store.size();
        return sumOverTasks(ctx.executor, std::max(1, chunkCount(n)), [&](int chunk) {
            EnergySums e;
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i) {
                const double r = ctx.store.radius[i];
                const auto gaps = wallGaps<double, double>(ctx.store.x[i], ctx.store.y[i], m_world[0], m_world[1]);
                for (int side = 0; side < 4; ++side) {
                    if (!m_settings.sides[side]) continue;
                    const double delta = r - gaps[side];
                    if (delta > 0) {
                        const double xi = m_friction ? static_cast<double>(ctx.store.wall_slip[side][i]) : 0.0;
                        e.potential += law.energy(delta) + (m_friction ? 0.5 * k_t * xi * xi : 0.0);
                        if (m_rolling) {
                            const double xi_r = static_cast<double>(ctx.store.wall_roll[side][i]);
                            e.potential += 0.5 * k_r * xi_r * xi_r;
                        }
                        e.max_overlap = std::max(e.max_overlap, delta);
                    }
                }
            }
            return e;
        });
    }

    TaskOverlap takeDeepest() override { return takeDeepestOf(m_deepest); }

    /// The disk nearest to passing a wall, found again over every disk (rare: warnings only).
    std::string whoOverlaps(const ObserveContext<Real, Pos>& ctx, const TaskOverlap&) const override {
        const auto& p = ctx.store;
        double best = -1.0;
        std::size_t slot = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double r = p.radius[i];
            const auto gaps = wallGaps<double, double>(p.x[i], p.y[i], m_world[0], m_world[1]);
            for (int k = 0; k < 4; ++k)
                if (m_settings.sides[k] && r - gaps[k] > best) {
                    best = r - gaps[k];
                    slot = i;
                }
        }
        return "particle " + std::to_string(p.id[slot]) + " and a wall";
    }

private:
    /// The inward normals of the left, right, bottom and top wall.
    static constexpr Real kInward[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

    /// A disk against the walls with friction: the wall is the pair's second body (infinite
    /// mass, at rest), n = −N from the disk to it and t = (−n_y, n_x), so the slip speed is
    /// −v·t − r·ω and the disk feels f_n·N − f_t·t and the torque −r·f_t (docs/numerics.md §7).
    /// With rolling resistance the disk is the first body, R_eff = r: v_r = r·ω, torque +r·f_r.
    /// (vx, vy): the velocity the dashpots see; (ux, uy): over the last step, for the slip.
    void frictionalWall(ParticleStore<Real, Pos>& p, std::size_t i, Real r, Real im, Real vx, Real vy, Real ux, Real uy,
                        const std::array<Real, 4>& gaps, Real dt, bool advances, Real& best) const {
        for (int k = 0; k < 4; ++k) {
            if (!m_settings.sides[k]) continue;
            best = std::max(best, r - gaps[k]);
            Real& slip = p.wall_slip[k][i];
            if (!(gaps[k] < r)) {
                slip = Real(0);
                if (m_rolling) p.wall_roll[k][i] = Real(0);
                continue;
            }
            const Real Nx = kInward[k][0], Ny = kInward[k][1];
            const Real tx = Ny, ty = -Nx;
            const Real f_n = m_law.force(r - gaps[k], vx * Nx + vy * Ny);
            const Real v_t = -(vx * tx + vy * ty) - r * p.omega[i];
            const Real u_t = -(ux * tx + uy * ty) - r * p.omega[i];
            const Real f_t = m_tangential.force(slip, u_t, v_t, f_n, dt, advances);
            p.ax[i] += (f_n * Nx - f_t * tx) * im;
            p.ay[i] += (f_n * Ny - f_t * ty) * im;
            p.torque[i] -= r * f_t;
            if (m_rolling) p.torque[i] += r * m_roll.force(p.wall_roll[k][i], r * p.omega[i], f_n, dt, advances);
        }
    }

    WallSettings m_settings;
    std::array<double, 2> m_world;
    SpringDamper<Real> m_law;
    bool m_friction;
    TangentialSpring<Real> m_tangential;
    bool m_rolling;                // walls.rolling_friction > 0: the store has wall_roll
    TangentialSpring<Real> m_roll; // the rolling law (physics/tangential_spring.hpp)
    std::vector<TaskOverlap> m_deepest; // per stripe (with a grid) or per chunk
};

} // namespace particles::detail
