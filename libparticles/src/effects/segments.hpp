#pragma once
// [[segments]]: static line-segment walls (a hopper, a funnel, an incline, a step), with the box
// walls' spring-dashpot law on the disk–segment distance:
//
//   q = a + t·(b − a), t = clamp((x − a)·(b − a)/|b − a|², 0, 1)   the closest point (end caps:
//                                                                   t clamped, a round cap)
//   d = |x − q|, δ = r − d = (r² − d²)/(r + d), n = (x − q)/d        from the wall to the disk
//   F = k·δ − c·(v·n)   along n, on the disk only (the wall has infinite mass)
//
// A disk whose centre lies on the segment (d² ≤ 1e-12·r²) is pushed along the segment's left
// normal, (−e_y, e_x)/|e|: a fixed choice, the same every run.
//
// Found through a grid of its own, built once: each segment is registered in every cell within
// r_max (plus half a cell diagonal) of it, so a disk tests only the segments listed in its own
// cell. The cells are at least 2·r_max wide, at most about 2^20 of them. Each disk sums its
// segments in index order and writes only itself: chunk tasks, deterministic for any executor.
//
// With friction (a segment's `friction` > 0; docs/numerics.md §7) the wall is the second body of
// the tangential law, as the box walls are (walls.hpp): n = −N from the disk to the wall, t =
// (−n_y, n_x), slip speed −v·t − r·ω, the disk feels f_n·N − f_t·t and the torque −r·f_t. Each
// disk keeps the slip of up to kSegmentSlots segments it touches (by segment index); a contact
// beyond them starts afresh each step (a disk touching five segments at once: not in any scene here).
// With rolling resistance (rolling_friction > 0) each slot keeps the rolling displacement too: the
// disk is the first body, R_eff = r, v_r = r·ω, and it feels the torque +r·f_r (walls.hpp).

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "effects/effect.hpp"
#include "particles/segment.hpp"
#include "physics/spring_damper.hpp"
#include "physics/tangential_spring.hpp"

namespace particles::detail {

/// The segments' cell lists (compressed rows: cell c lists items[start[c] … start[c+1]]).
struct SegmentCells {
    double cell = 1.0;
    int nx = 1, ny = 1;
    std::vector<std::uint32_t> start, items;

    SegmentCells(const std::vector<SegmentWall>& segments, std::array<double, 2> world, double radius_max);
    std::size_t cellOf(double x, double y) const {
        const int cx = std::clamp(static_cast<int>(x / cell), 0, nx - 1);
        const int cy = std::clamp(static_cast<int>(y / cell), 0, ny - 1);
        return static_cast<std::size_t>(cx) * ny + cy;
    }
    std::size_t registered() const { return items.size(); }
};

std::string describeSegments(const std::vector<SegmentWall>& segments, const SegmentCells& cells);

template <class Real, class Pos>
class SegmentsEffect final : public Effect<Real, Pos> {
    struct Geometry {
        Pos ax, ay;    // from
        Real ex, ey;   // to − from
        Real inv_len2; // 1/|e|²
        Real lx, ly;   // the left unit normal
    };
    /// The disk's overlap with one segment (delta <= 0: none) and the normal from the wall.
    struct Touch {
        Real delta, nx, ny;
    };

public:
    SegmentsEffect(const std::vector<SegmentWall>& segments, std::array<double, 2> world)
        : m_segments(segments), m_world(world) {
        for (const SegmentWall& s : segments) {
            Geometry g;
            g.ax = static_cast<Pos>(s.from[0]);
            g.ay = static_cast<Pos>(s.from[1]);
            g.ex = static_cast<Real>(s.to[0] - s.from[0]);
            g.ey = static_cast<Real>(s.to[1] - s.from[1]);
            g.inv_len2 = Real(1) / (g.ex * g.ex + g.ey * g.ey);
            const Real len = std::sqrt(g.ex * g.ex + g.ey * g.ey);
            g.lx = -g.ey / len;
            g.ly = g.ex / len;
            m_geometry.push_back(g);
            m_laws.push_back({static_cast<Real>(s.stiffness), static_cast<Real>(s.damping), s.clamp});
            m_tangential.push_back({static_cast<Real>(s.tangential.stiffnessFor(s.stiffness)),
                                    static_cast<Real>(s.tangential.dampingFor(s.damping)),
                                    static_cast<Real>(s.tangential.friction)});
            m_roll.push_back(rollingSpring<Real>(s.tangential, s.stiffness, s.damping));
            m_friction |= s.tangential.enabled();
            m_rolling |= s.tangential.rolling();
            m_k_max = std::max(m_k_max, s.stiffness);
        }
    }

    const char* name() const override { return "segments"; }
    std::string describe(const HashGrid*) const override { return describeSegments(m_segments, cells()); }
    /// A disk in a corner of two segments (a hopper's outlet) feels both.
    double relaxStiffness() const override { return 2.0 * m_k_max; }

    /// visit(slot, segment, touch) for every disk of chunk `chunk` that touches a segment.
    template <class Store, class Visit>
    void forEachTouch(const Store& p, int chunk, Visit&& visit) const {
        const SegmentCells& cells = this->cells();
        const std::size_t begin = chunk * kChunkSize, end = std::min(p.size(), begin + kChunkSize);
        for (std::size_t i = begin; i < end; ++i) {
            const std::size_t c = cells.cellOf(static_cast<double>(p.x[i]), static_cast<double>(p.y[i]));
            for (std::uint32_t k = cells.start[c]; k < cells.start[c + 1]; ++k) {
                const std::uint32_t s = cells.items[k];
                const Touch t = touch(m_geometry[s], p.x[i], p.y[i], p.radius[i]);
                if (t.delta > Real(0)) visit(i, s, t);
            }
        }
    }

    void apply(EffectContext<Real, Pos>& ctx) override {
        auto& p = ctx.store;
        if (!m_cells) {
            // The cell lists need the largest radius, which is the disks' (radii never change):
            // built at the first force evaluation, before any energy or warning asks for them.
            double radius_max = 0.0;
            for (std::size_t i = 0; i < p.size(); ++i) radius_max = std::max(radius_max, static_cast<double>(p.radius[i]));
            m_cells.emplace(m_segments, m_world, radius_max);
        }
        const VelocitySource<Real> v = ctx.velocity;
        const int chunks = std::max(1, chunkCount(p.size()));
        m_deepest.resize(static_cast<std::size_t>(chunks));
        if (m_friction) return applyFrictional(ctx, chunks);
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            Real best = Real(0);
            forEachTouch(p, chunk, [&](std::size_t i, std::uint32_t s, const Touch& t) {
                const Real v_normal = (v.x[i] * t.nx + v.y[i] * t.ny) * v.scale;
                const Real f = m_laws[s].force(t.delta, v_normal) * p.inv_mass[i];
                p.ax[i] += f * t.nx;
                p.ay[i] += f * t.ny;
                best = std::max(best, t.delta);
            });
            m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(best), chunk};
        });
    }

    EnergySums energy(const ObserveContext<Real, Pos>& ctx) const override {
        return sumOverTasks(ctx.executor, std::max(1, chunkCount(ctx.store.size())), [&](int chunk) {
            EnergySums e;
            forEachTouch(ctx.store, chunk, [&](std::size_t i, std::uint32_t s, const Touch& t) {
                const SpringDamper<double> law{m_segments[s].stiffness, m_segments[s].damping, m_segments[s].clamp};
                e.potential += law.energy(static_cast<double>(t.delta));
                if (m_friction) {
                    const auto [xi, xi_r] = held(ctx.store, i, s);
                    const FrictionSettings& f = m_segments[s].tangential;
                    e.potential += 0.5 * f.stiffnessFor(m_segments[s].stiffness) * xi * xi;
                    if (f.rolling()) e.potential += 0.5 * f.rollingStiffnessFor(m_segments[s].stiffness) * xi_r * xi_r;
                }
                e.max_overlap = std::max(e.max_overlap, static_cast<double>(t.delta));
            });
            return e;
        });
    }

    TaskOverlap takeDeepest() override { return takeDeepestOf(m_deepest); }

    std::string whoOverlaps(const ObserveContext<Real, Pos>& ctx, const TaskOverlap& o) const override {
        Real best = Real(-1);
        std::size_t slot = 0;
        std::uint32_t segment = 0;
        forEachTouch(ctx.store, o.task, [&](std::size_t i, std::uint32_t s, const Touch& t) {
            if (t.delta > best) {
                best = t.delta;
                slot = i;
                segment = s;
            }
        });
        return "particle " + std::to_string(ctx.store.id[slot]) + " and segments[" + std::to_string(segment) + "]";
    }

private:
    const SegmentCells& cells() const { return *m_cells; }

    /// The slip and the rolling displacement disk i holds against segment s (0 when it holds none;
    /// ξ_r 0 without segment_roll).
    template <class Store>
    static std::array<Real, 2> held(const Store& p, std::size_t i, std::uint32_t s) {
        for (std::size_t k = 0; k < kSegmentSlots; ++k)
            if (p.segment_key[k][i] == static_cast<Real>(s + 1))
                return {p.segment_slip[k][i], p.segment_rolling ? p.segment_roll[k][i] : Real(0)};
        return {Real(0), Real(0)};
    }

    /// The force pass with friction: each disk's touching segments in index order, each with the
    /// slip it held against that segment; the slots are then rewritten with this step's contacts.
    void applyFrictional(EffectContext<Real, Pos>& ctx, int chunks) {
        auto& p = ctx.store;
        const VelocitySource<Real> v = ctx.velocity;
        const Real dt = static_cast<Real>(ctx.dt);
        const bool advances = ctx.advances;
        ctx.executor.parallelFor(chunks, [&](int chunk) {
            Real best = Real(0);
            std::size_t current = static_cast<std::size_t>(-1), used = 0;
            std::array<Real, kSegmentSlots> keys{}, slips{}, rolls{};
            const bool rolling = m_rolling;
            const auto finish = [&](std::size_t i) {
                if (i == static_cast<std::size_t>(-1) || !advances) return;
                for (std::size_t k = 0; k < kSegmentSlots; ++k) {
                    p.segment_key[k][i] = k < used ? keys[k] : Real(0);
                    p.segment_slip[k][i] = k < used ? slips[k] : Real(0);
                    if (rolling) p.segment_roll[k][i] = k < used ? rolls[k] : Real(0);
                }
            };
            const auto clearUntouched = [&](std::size_t from, std::size_t to) {
                for (std::size_t i = from; i < to && advances; ++i)
                    for (std::size_t k = 0; k < kSegmentSlots; ++k) {
                        p.segment_key[k][i] = p.segment_slip[k][i] = Real(0);
                        if (rolling) p.segment_roll[k][i] = Real(0);
                    }
            };
            const std::size_t begin = chunk * kChunkSize, end = std::min(p.size(), begin + kChunkSize);
            std::size_t next = begin; // the first disk not yet visited
            forEachTouch(p, chunk, [&](std::size_t i, std::uint32_t s, const Touch& t) {
                if (i != current) {
                    finish(current);
                    clearUntouched(next, i);
                    current = i;
                    next = i + 1;
                    used = 0;
                }
                const Real N_x = t.nx, N_y = t.ny, tx = N_y, ty = -N_x;
                const Real vx = v.x[i] * v.scale, vy = v.y[i] * v.scale, r = p.radius[i];
                const Real f_n = m_laws[s].force(t.delta, vx * N_x + vy * N_y);
                auto [slip, roll] = held(p, i, s);
                const Real v_t = -(vx * tx + vy * ty) - r * p.omega[i];
                const Real ux = v.step_x[i] * v.step_scale, uy = v.step_y[i] * v.step_scale;
                const Real u_t = -(ux * tx + uy * ty) - r * p.omega[i];
                const Real f_t = m_tangential[s].force(slip, u_t, v_t, f_n, dt, advances);
                p.ax[i] += (f_n * N_x - f_t * tx) * p.inv_mass[i];
                p.ay[i] += (f_n * N_y - f_t * ty) * p.inv_mass[i];
                p.torque[i] -= r * f_t;
                if (rolling && m_segments[s].tangential.rolling())
                    p.torque[i] += r * m_roll[s].force(roll, r * p.omega[i], f_n, dt, advances);
                if (used < kSegmentSlots) {
                    keys[used] = static_cast<Real>(s + 1);
                    rolls[used] = roll;
                    slips[used++] = slip;
                }
                best = std::max(best, t.delta);
            });
            finish(current);
            clearUntouched(next, end);
            m_deepest[static_cast<std::size_t>(chunk)] = {static_cast<double>(best), chunk};
        });
    }

    static Touch touch(const Geometry& g, Pos x, Pos y, Real r) {
        // Relative to the segment's start in Pos, rounded once (mixed: exact far from the origin).
        const Real px = static_cast<Real>(x - g.ax), py = static_cast<Real>(y - g.ay);
        const Real t = std::clamp((px * g.ex + py * g.ey) * g.inv_len2, Real(0), Real(1));
        const Real qx = px - t * g.ex, qy = py - t * g.ey;
        const Real d2 = qx * qx + qy * qy;
        if (!(d2 < r * r)) return {Real(0), Real(0), Real(0)};
        if (d2 > Real(1e-12) * r * r) [[likely]] {
            const Real d = std::sqrt(d2);
            return {(r * r - d2) / (r + d), qx / d, qy / d};
        }
        return {r, g.lx, g.ly};
    }

    std::vector<SegmentWall> m_segments;
    std::array<double, 2> m_world;
    std::optional<SegmentCells> m_cells; // built by the first apply()
    std::vector<Geometry> m_geometry;
    std::vector<SpringDamper<Real>> m_laws;
    std::vector<TangentialSpring<Real>> m_tangential;
    std::vector<TangentialSpring<Real>> m_roll; // the rolling laws (used where rolling_friction > 0)
    bool m_friction = false; // some segment has friction: applyFrictional()
    bool m_rolling = false;  // some segment has rolling resistance: the store has segment_roll
    double m_k_max = 0.0;
    std::vector<TaskOverlap> m_deepest; // per chunk
};

} // namespace particles::detail
