// The engine: World (ParticleStore) + Pipeline (only the effects the scene names, core/pipeline.hpp),
// stepped on an Executor. One template per storage precision; the state form
// (physics/state_form.hpp) is a variant visited once per pass.
//
// One step: integrate, then the forces of the new positions (grid, then each effect in order),
// then the checks. Forces are evaluated at the end of a step, so between steps (x, d, a) belong to
// the same instant and observers can report the step-centred velocity d/dt + ½·(a+g)·dt.
//
// The engine keeps the store, the step order, the checks (escapes, overlaps) and the observables'
// one reduction; the physics of each effect lives in its own file under effects/.
//
// Profile (SimulationOptions::profile, for `particles scale`): the stages run their tasks through
// a TaskProfiler, an Executor that forwards to the real one and times every task. Off, the stages
// call the executor itself through the same pointer: one branch per stage, nothing per task.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/escape_report.hpp"
#include "core/friction_state.hpp"
#include "core/overlap_monitor.hpp"
#include "core/particle_store.hpp"
#include "core/pipeline.hpp"
#include "core/spawn.hpp"
#include "core/task_profiler.hpp"
#include "core/text.hpp"
#include "core/time_step.hpp"
#include "effects/gravity.hpp"
#include "grid/hash_grid.hpp"
#include "grid/neighbour_list.hpp"
#include "particles/errors.hpp"
#include "particles/simulation.hpp"
#include "physics/state_form.hpp"

namespace particles {

namespace detail {
namespace {

using Clock = std::chrono::steady_clock;

/// index_of_id of a disk that left through an open side.
constexpr std::uint32_t kAbsent = std::numeric_limits<std::uint32_t>::max();

/// The disks a run started with: a checkpoint written before `total` existed holds all of them.
std::size_t checkpointTotal(const Checkpoint& c) {
    return std::max<std::size_t>(c.total > 0 ? static_cast<std::size_t>(c.total) : 0, c.id.size());
}

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/// The checkpoint's precision_bits: 32, 64, or 3264 for "mixed" (float64 x, y; float32 the rest).
std::string precisionName(int bits) { return bits == 3264 ? "mixed" : "float" + std::to_string(bits); }

/// Real: the state's arithmetic (displacements, forces, radii, masses); Pos: the positions'.
/// Pos = Real except under precision "mixed" (Engine<float, double>).
template <class Real, class Pos = Real>
class Engine final : public Simulation {
    static constexpr bool kMixed = !std::is_same_v<Pos, Real>;
    static constexpr int kPrecisionBits = kMixed ? 3264 : static_cast<int>(sizeof(Real) * 8);
    using Store = ParticleStore<Real, Pos>;

public:
    Engine(const Scene& scene, Executor& executor, const SimulationOptions& options, std::vector<std::string>* warnings)
        : m_scene(scene), m_options(options), m_gravity(scene.gravity) {
        checkMemory(scene);
        SpawnedParticles spawned = options.resume_from ? spawnFromCheckpoint(*options.resume_from)
                                                       : spawnParticles(scene, options.frame_loader);
        const std::size_t n = spawned.size();
        // Below the grain every phase runs on the calling thread (SimulationOptions::parallel_grain):
        // the same results, without the hand-offs that cost more than they give on a small scene.
        if (n < options.parallel_grain && executor.concurrency() > 1) m_inline = makeExecutor("serial", 1);
        m_executor = m_inline ? m_inline.get() : &executor;
        if (options.profile) m_profiler = std::make_unique<TaskProfiler>(*m_executor);
        m_phase_executor = m_profiler ? static_cast<Executor*>(m_profiler.get()) : m_executor;
        double mass_min = std::numeric_limits<double>::infinity(), radius_max = 0.0;
        double radius_min = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i) {
            mass_min = std::min(mass_min, spawned.mass[i]);
            // The stored (Real) radius: a resumed run derives the same grid from its checkpoint.
            radius_max = std::max(radius_max, static_cast<double>(static_cast<Real>(spawned.radius[i])));
            radius_min = std::min(radius_min, static_cast<double>(static_cast<Real>(spawned.radius[i])));
        }
        if (n == 0) radius_min = 0.0;
        m_time_step = analyseTimeStep(scene, obstacleSprings(scene), mass_min, radius_min, radius_max, options.force_dt || options.resume_from,
                                      warnings);
        m_monitor = OverlapMonitor(scene.contacts.overlap_warning, radius_min, m_time_step.design_speed);
        if (options.resume_from) {
            // The stored dt, not one recomputed from float-rounded masses: bit-for-bit continuation.
            m_time_step.dt = options.resume_from->dt;
            if (m_time_step.contact_time > 0) m_time_step.steps_per_contact = m_time_step.contact_time / m_time_step.dt;
        }
        m_dt = m_time_step.dt;
        if (!(m_dt > 0.0) || !std::isfinite(m_dt))
            throw ConfigError(scene.time.dt_where.str() + ": dt must be a finite number > 0");

        checkFriction(scene);
        m_store.rotating = rotates(scene);
        m_store.wall_friction = scene.walls.enabled && scene.walls.tangential.enabled();
        m_store.segment_friction = hasSegmentFriction(scene);
        m_store.wall_rolling = scene.walls.enabled && scene.walls.tangential.rolling();
        m_store.segment_rolling = hasSegmentRolling(scene);
        m_form = makeStateForm<Real, Pos>(scene.numerics);
        m_effects = buildEffects<Real, Pos>(scene);
        m_has_grid = needsGrid(scene);
        m_has_accel = !m_effects.empty();
        m_stages.push_back("integrate");
        if (m_has_grid) m_stages.push_back("grid");
        for (const auto& e : m_effects) m_stages.push_back(e->name());
        resetPhaseTimes(); // the stages' timers exist from here on (relax and the first forces use them)

        // A resumed run may hold fewer disks than it started with (world.open): ids stay 0…total−1.
        m_total = options.resume_from ? checkpointTotal(*options.resume_from) : n;
        resizeStore(n);
        for (std::size_t i = 0; i < n; ++i) {
            m_store.x[i] = static_cast<Pos>(spawned.x[i]);
            m_store.y[i] = static_cast<Pos>(spawned.y[i]);
            m_store.radius[i] = static_cast<Real>(spawned.radius[i]);
            m_store.inv_mass[i] = static_cast<Real>(1.0 / spawned.mass[i]);
            m_store.id[i] = static_cast<std::uint32_t>(i);
            m_store.index_of_id[i] = static_cast<std::uint32_t>(i);
        }
        for (unsigned s = 0; s < 4; ++s) m_open_sides |= scene.open_sides[s] ? 1u << s : 0u;
        m_use_list = usesNeighbourList(scene);
        if (m_use_list) {
            m_skin = neighbourSkin(scene, radius_max);
            // The list's rounding margin (rebuildDue()): below it the skin is all error.
            m_skin_margin = 1e-5 * (2.0 * radius_max + m_skin);
            // Far from the origin a position's own rounding moves it up to half an ulp per step.
            const double extent = std::max(scene.world_size[0], scene.world_size[1]);
            m_step_rounding = 0.5 * extent * static_cast<double>(std::numeric_limits<Pos>::epsilon());
        }
        if (m_has_grid) {
            // Cells near one per disk keep the grid small.
            m_grid.configure(scene.world_size[0], scene.world_size[1], gridCellRange(scene, radius_max),
                             std::max<std::size_t>(4 * n, 1024));
        }
        m_chunk_ok.assign(std::max(1, chunkCount(n)), 1);
        if (scene.relax.enabled && !options.resume_from) relax();
        // The dashpot of the first force evaluation sees v0 (H12).
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < m_store.size(); ++i) {
                const std::size_t id = m_store.id[i];
                form.setVelocity(m_store, i, spawned.vx[id], spawned.vy[id], m_dt);
            }
        });
        computeForces(/*reorder=*/true);
        checkOverlap();
        // A resumed state was watched by the run that wrote it: restore() brings that record.
        if (options.resume_from) static_cast<void>(takeWarnings());
        if (warnings)
            for (auto& w : takeWarnings()) warnings->push_back(std::move(w));
        startUp();
        resetPhaseTimes();
    }

    void advance(std::int64_t steps) override {
        const auto start = Clock::now();
        for (std::int64_t k = 0; k < steps; ++k) stepOnce();
        m_times.total += seconds(start, Clock::now());
    }

    std::int64_t step() const override { return m_step; }
    // step·dt until the first setDt(); from then on, the time of that change plus steps since.
    double time() const override { return m_time0 + static_cast<double>(m_step - m_step0) * m_dt; }

    void setDt(double dt) override {
        if (!(dt > 0.0) || !std::isfinite(dt)) throw ConfigError("setDt: dt must be a finite number > 0, got " + num(dt));
        if (m_time_step.dt_critical > 0 && dt > m_time_step.dt_critical && !m_options.force_dt)
            throw ConfigError("setDt: dt = " + num(dt) + " s is above the stable limit " + num(m_time_step.dt_critical) +
                              " s (docs/numerics.md §1.3)");
        // Keep the step-centred velocity v = d/dt + ½·(a+g)·dt continuous (H12): each form rescales.
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < m_store.size(); ++i) {
                const double ax = accelX(i), ay = accelY(i);
                const double vx = form.velocity(m_store.x[i], m_store.dx[i], ax, m_dt);
                const double vy = form.velocity(m_store.y[i], m_store.dy[i], ay, m_dt);
                form.rescale(m_store, i, vx, vy, ax, ay, dt);
            }
        });
        // ω keeps its step-centred value too: ω' = ω_n − ½·α·dt'.
        for (std::size_t i = 0; i < m_store.size() && m_store.rotating; ++i)
            m_store.omega[i] = static_cast<Real>(spin(i) - 0.5 * double(m_store.torque[i]) * double(inverseInertia(m_store, i)) * dt);
        m_time0 = time();
        m_step0 = m_step;
        m_dt = dt;
        m_time_step.dt = dt;
        if (m_time_step.contact_time > 0) m_time_step.steps_per_contact = m_time_step.contact_time / dt;
    }

    std::vector<std::string> takeWarnings() override { return m_monitor.take(); }
    double maxOverlapSeen() const override { return m_monitor.seen(); }
    std::int64_t maxOverlapStep() const override { return m_monitor.seenStep(); }
    const RelaxReport& relaxReport() const override { return m_relax; }
    double dt() const override { return m_dt; }
    std::size_t particleCount() const override { return m_store.size(); }
    const Scene& scene() const override { return m_scene; }
    const TimeStepInfo& timeStepInfo() const override { return m_time_step; }
    const PhaseTimes& phaseTimes() const override { return m_times; }
    void resetPhaseTimes() override {
        m_times = {};
        for (const char* stage : m_stages) m_times.phases.push_back({stage, 0.0});
        if (m_profiler) m_profiler->reset();
    }
    const ExecutionProfile& executionProfile() const override {
        static const ExecutionProfile empty;
        return m_profiler ? m_profiler->profile() : empty;
    }
    int concurrency() const override { return m_executor->concurrency(); }

    std::vector<std::string> pipeline() const override {
        auto line = [](std::string name, const std::string& text) {
            name.resize(std::max<std::size_t>(name.size() + 1, 12), ' ');
            return name + text;
        };
        std::string integrate = withForm([](const auto& form) { return std::string(form.kDescription); });
        integrate += std::string(", ") + (kMixed ? "mixed (float64 positions, float32 otherwise)"
                                                 : sizeof(Real) == 4 ? "float32" : "float64");
        integrate += describeGravity(m_scene.gravity);
        if (m_scene.velocity_threshold.enabled) integrate += "; velocity threshold " + num(m_scene.velocity_threshold.min_speed);
        if (m_store.rotating) integrate += "; rotation of solid disks (I = m r^2/2), the same scheme";
        std::vector<std::string> lines{line("integrate", integrate)};
        if (m_has_grid && m_use_list)
            lines.push_back(line("grid", "neighbour list, skin " + num(m_skin) + " m, rebuilt when a disk may have moved skin/2 " +
                                             "(counting sort into " + std::to_string(m_grid.cellsX()) + " x " +
                                             std::to_string(m_grid.cellsY()) + " cells of " + num(m_grid.cellSize()) +
                                             "); reorder at a rebuild " + std::to_string(m_options.reorder_every) +
                                             " or more steps after the last"));
        else if (m_has_grid)
            lines.push_back(line("grid", "counting sort into " + std::to_string(m_grid.cellsX()) + " x " +
                                             std::to_string(m_grid.cellsY()) + " cells of " + num(m_grid.cellSize()) +
                                             "; reorder every " + std::to_string(m_options.reorder_every) + " steps"));
        for (const auto& e : m_effects) lines.push_back(line(e->name(), e->describe(m_has_grid ? &m_grid : nullptr)));
        return lines;
    }

    std::size_t memoryBytes() const override {
        std::size_t b = m_store.bytes() + m_grid.bytes() + m_list.bytes() + m_alt_real.capacity() * sizeof(Real) +
                        (kMixed ? m_alt_pos.capacity() * sizeof(Pos) : 0) +
                        m_alt_index.capacity() * sizeof(std::uint32_t);
        if (!m_has_accel) b -= 2 * m_store.size() * sizeof(Real);
        for (const auto& e : m_effects) b += e->bytes();
        return b + withForm([](const auto& form) { return form.bytes(); });
    }

    GridInfo gridInfo() const override {
        GridInfo info;
        if (!m_has_grid) return info;
        info.cells_x = m_grid.cellsX();
        info.cells_y = m_grid.cellsY();
        info.cell_size = m_grid.cellSize();
        info.stripes = m_grid.stripeCount();
        info.stripe_width = m_grid.stripeWidth();
        info.stripe_axis = m_grid.uIsX() ? 'x' : 'y';
        info.neighbour_list = m_use_list;
        info.skin = m_skin;
        info.rebuilds = m_rebuilds;
        info.list_entries = m_use_list ? m_list.entries() : 0;
        return info;
    }

    void snapshot(Snapshot& out) const override {
        const std::size_t n = m_total;
        out.step = m_step;
        out.time = time();
        out.position.resize(2 * n);
        out.velocity.resize(2 * n);
        const bool open = m_open_sides != 0;
        if (open)
            out.present.resize(n);
        else
            out.present.clear();
        out.angular_velocity.resize(m_store.rotating ? n : 0);
        withForm([&](const auto& form) {
            forEachSlot(*m_executor, n, [&](std::size_t id) {
                const std::size_t i = m_store.index_of_id[id];
                if (open) out.present[id] = i != kAbsent;
                if (i == kAbsent) {
                    for (std::size_t c = 2 * id; c < 2 * id + 2; ++c)
                        out.position[c] = out.velocity[c] = std::numeric_limits<double>::quiet_NaN();
                    if (m_store.rotating) out.angular_velocity[id] = std::numeric_limits<double>::quiet_NaN();
                    return;
                }
                if (m_store.rotating) out.angular_velocity[id] = spin(i);
                out.position[2 * id] = m_store.x[i];
                out.position[2 * id + 1] = m_store.y[i];
                out.velocity[2 * id] = form.velocity(m_store.x[i], m_store.dx[i], accelX(i), m_dt);
                out.velocity[2 * id + 1] = form.velocity(m_store.y[i], m_store.dy[i], accelY(i), m_dt);
            });
        });
        out.observables = observables();
    }

    /// Kinetic and gravitational energy per chunk of disks, then each effect's terms, every sum
    /// through sumOverTasks() (task order): the same for any executor.
    Observables observables() const override {
        const std::size_t n = m_store.size();
        EnergySums sums = withForm([&](const auto& form) {
            return sumOverTasks(*m_executor, std::max(1, chunkCount(n)), [&](int chunk) {
                EnergySums e;
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                for (std::size_t i = begin; i < end; ++i) {
                    const double m = 1.0 / static_cast<double>(m_store.inv_mass[i]);
                    const double vx = form.velocity(m_store.x[i], m_store.dx[i], accelX(i), m_dt);
                    const double vy = form.velocity(m_store.y[i], m_store.dy[i], accelY(i), m_dt);
                    e.kinetic += 0.5 * m * (vx * vx + vy * vy);
                    if (m_store.rotating) {
                        const double r = m_store.radius[i], w = spin(i);
                        e.kinetic += 0.25 * m * r * r * w * w; // ½·I·ω², I = ½ m r²
                    }
                    e.potential += m_gravity.potential(m, m_store.x[i], m_store.y[i]);
                }
                return e;
            });
        });
        const ObserveContext<Real, Pos> ctx{m_store, m_has_grid ? &m_grid : nullptr, *m_executor, listOrNull()};
        for (const auto& e : m_effects) sums.add(e->energy(ctx));
        Observables o;
        o.kinetic_energy = sums.kinetic;
        o.potential_energy = sums.potential;
        o.max_overlap = sums.max_overlap;
        o.contact_count = sums.contacts;
        o.outflow = m_outflow;
        o.total_energy = o.kinetic_energy + o.potential_energy;
        return o;
    }

    ParticleConstants constants() const override {
        ParticleConstants c;
        const std::size_t n = m_total;
        // A disk removed before this call (world.open) is not in the store any more: NaN.
        c.radius.assign(n, std::numeric_limits<double>::quiet_NaN());
        c.mass.assign(n, std::numeric_limits<double>::quiet_NaN());
        for (std::size_t id = 0; id < n; ++id) {
            const std::size_t i = m_store.index_of_id[id];
            if (i == kAbsent) continue;
            c.radius[id] = m_store.radius[i];
            c.mass[id] = 1.0 / static_cast<double>(m_store.inv_mass[i]);
        }
        return c;
    }

    void checkpoint(Checkpoint& out) const override {
        const std::size_t n = m_store.size();
        out.step = m_step;
        out.time = time();
        out.dt = m_dt;
        out.precision_bits = kPrecisionBits;
        out.total = static_cast<std::int64_t>(m_total);
        out.id.assign(m_store.id.begin(), m_store.id.end());
        auto copy = [n](const auto& from, std::vector<double>& to) {
            to.assign(n, 0.0);
            for (std::size_t i = 0; i < from.size(); ++i) to[i] = from[i];
        };
        copy(m_store.x, out.x);
        copy(m_store.y, out.y);
        copy(m_store.dx, out.dx);
        copy(m_store.dy, out.dy);
        copy(m_store.ax, out.ax);
        copy(m_store.ay, out.ay);
        copy(m_store.radius, out.radius);
        copy(m_store.inv_mass, out.inv_mass);
        withForm([&](const auto& form) { form.save(out); });
        saveFrictionState(m_store, out);
        out.contact_a.clear();
        out.contact_b.clear();
        out.contact_slip.clear();
        out.contact_roll.clear();
        const ObserveContext<Real, Pos> observe{m_store, m_has_grid ? &m_grid : nullptr, *m_executor, listOrNull()};
        if (m_use_list)
            for (const auto& e : m_effects) e->savePairState(observe, out);
        out.overlap = m_monitor.history();
        out.list_drift = m_drift;
        out.list_last_reorder = m_use_list ? m_last_reorder : -1;
    }

    void restore(const Checkpoint& c) override {
        // The checkpoint's disks: all of the run's, or fewer after some left through an open side.
        const std::size_t n = c.id.size();
        bool sizes_match = checkpointTotal(c) == m_total && n <= m_total;
        for (const auto* v : {&c.x, &c.y, &c.dx, &c.dy, &c.ax, &c.ay, &c.radius, &c.inv_mass}) sizes_match &= v->size() == n;
        if (!sizes_match)
            throw ConfigError("checkpoint holds " + std::to_string(n) + " of " + std::to_string(checkpointTotal(c)) +
                              " particles, the scene " + std::to_string(m_total));
        if (c.precision_bits != kPrecisionBits)
            throw ConfigError("checkpoint was written in " + precisionName(c.precision_bits) + ", the scene runs " +
                              precisionName(kPrecisionBits));
        if (c.dt != m_dt) throw ConfigError("checkpoint dt " + num(c.dt, 17) + " differs from the scene's " + num(m_dt, 17));
        if (!withForm([&](const auto& form) { return form.canRestore(c, n); }))
            throw ConfigError("checkpoint has no dashpot_dx/dashpot_dy, which numerics.dashpot_velocity = \"extrapolated\" "
                              "(the default) needs: the state it holds is of a run with \"lagged\"");
        if (c.list_last_reorder >= 0 && !(std::isfinite(c.list_drift) && c.list_drift >= 0.0))
            throw ConfigError("checkpoint list_drift " + num(c.list_drift) + " is not a length >= 0");
        checkFrictionState(c, m_store, n, m_total, m_scene.segments.size(),
                           m_scene.contacts.enabled && m_scene.contacts.tangential.rolling());
        // Checked before anything changes: a refused checkpoint leaves the state as it was.
        std::vector<bool> seen(m_total, false);
        for (const std::int64_t id : c.id) {
            if (id < 0 || static_cast<std::size_t>(id) >= m_total || seen[id])
                throw ConfigError("checkpoint ids are not distinct ids of 0.." + std::to_string(m_total - 1));
            seen[id] = true;
        }
        resizeStore(n);
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < n; ++i) {
                m_store.id[i] = static_cast<std::uint32_t>(c.id[i]);
                m_store.index_of_id[c.id[i]] = static_cast<std::uint32_t>(i);
                m_store.x[i] = static_cast<Pos>(c.x[i]);
                m_store.y[i] = static_cast<Pos>(c.y[i]);
                m_store.dx[i] = static_cast<Real>(c.dx[i]);
                m_store.dy[i] = static_cast<Real>(c.dy[i]);
                if (m_has_accel) {
                    m_store.ax[i] = static_cast<Real>(c.ax[i]);
                    m_store.ay[i] = static_cast<Real>(c.ay[i]);
                }
                m_store.radius[i] = static_cast<Real>(c.radius[i]);
                m_store.inv_mass[i] = static_cast<Real>(c.inv_mass[i]);
                form.load(c, i);
            }
            for (std::size_t i = 0; i < n; ++i) form.refresh(m_store, i, m_dt);
        });
        loadFrictionState(c, m_store);
        m_step = c.step;
        m_monitor.restore(c.overlap);
        // A checkpoint taken after a setDt() carries a time that is not step·dt.
        if (c.time == static_cast<double>(c.step) * c.dt) {
            m_time0 = 0.0;
            m_step0 = 0;
        } else {
            m_time0 = c.time;
            m_step0 = c.step;
        }
        // The grid and the list are derived state: rebuilt from the restored order. The list's
        // cadence differs from the run that wrote the checkpoint; the results do not depend on it.
        if (m_has_grid) m_grid.build(m_store.x.data(), m_store.y.data(), n, *m_executor);
        if (m_use_list) {
            for (const auto& e : m_effects) e->loadPairState(c);
            buildList(*m_executor);
            takePairState(*m_executor);
            // The writer's schedule (Checkpoint::list_drift): its drift bounds this list's too.
            if (c.list_last_reorder >= 0) {
                m_drift = c.list_drift;
                m_last_reorder = c.list_last_reorder;
            } else {
                m_last_reorder = c.step;
            }
        }
    }

    StateView stateView() const override {
        StateView v;
        v.count = m_store.size();
        v.id = m_store.id.data();
        v.position_bits = static_cast<int>(sizeof(Pos) * 8);
        v.value_bits = static_cast<int>(sizeof(Real) * 8);
        v.x = m_store.x.data();
        v.y = m_store.y.data();
        v.dx = m_store.dx.data();
        v.dy = m_store.dy.data();
        v.radius = m_store.radius.data();
        v.inv_mass = m_store.inv_mass.data();
        return v;
    }

    void setPositions(const std::vector<double>& position) override {
        checkStateArray("setPositions", position, /*inside_world=*/true);
        replaceState(&position, nullptr);
    }

    void setVelocities(const std::vector<double>& velocity) override {
        checkStateArray("setVelocities", velocity, /*inside_world=*/false);
        replaceState(nullptr, &velocity);
    }

private:
    /// The store and the form's arrays for n present disks of m_total (all ids absent until the
    /// caller fills index_of_id), and the outflow that makes up the difference.
    void resizeStore(std::size_t n) {
        m_store.resize(n);
        m_store.index_of_id.assign(m_total, kAbsent);
        if (!m_has_accel) {
            m_store.ax.clear();
            m_store.ay.clear();
        }
        withForm([&](auto& form) { form.resize(n); });
        m_outflow = static_cast<std::int64_t>(m_total - n);
    }

    const NeighbourList* listOrNull() const { return m_use_list ? &m_list : nullptr; }

    /// The step-centred angular velocity ω_{n−1/2} + ½·α_n·dt of slot i, as velocity() is for v.
    double spin(std::size_t i) const {
        return double(m_store.omega[i]) + 0.5 * double(m_store.torque[i]) * double(inverseInertia(m_store, i)) * m_dt;
    }

    /// The effects keep their per-pair state (the slip) by particle ids: the list's pairs are
    /// about to be renumbered (a rebuild, a removal of disks).
    void holdPairState() {
        if (!m_use_list || !m_list_valid) return;
        const ObserveContext<Real, Pos> observe{m_store, &m_grid, *m_executor, &m_list};
        for (const auto& e : m_effects) e->holdPairState(observe);
    }
    /// ... and put it back onto the list just built.
    void takePairState(Executor& executor) {
        const ObserveContext<Real, Pos> observe{m_store, &m_grid, executor, &m_list};
        for (const auto& e : m_effects) e->takePairState(observe);
    }

    /// The list of the grid just built; the drift since starts from zero.
    void buildList(Executor& executor) {
        m_list.build(m_grid, m_store.x.data(), m_store.y.data(), m_store.radius.data(), m_store.id.data(), m_store.size(),
                     static_cast<Real>(m_skin), executor);
        m_drift = 0.0;
        m_list_valid = true;
        ++m_rebuilds;
    }

    /// A pair outside the list was at least S + skin apart at its build; it can touch now only
    /// when the two disks moved 2·drift > skin between them (less the rounding of the distances:
    /// m_skin_margin). Skin 0: every step.
    bool rebuildDue() const { return !m_list_valid || 2.0 * m_drift >= m_skin - m_skin_margin; }

    /// setPositions() / setVelocities(): N × 2 values in id order, finite for the disks present
    /// (and inside the world for positions), checked before anything changes.
    void checkStateArray(const char* what, const std::vector<double>& v, bool inside_world) const {
        if (v.size() != 2 * m_total)
            throw ConfigError(std::string(what) + ": expected " + std::to_string(m_total) + " x 2 values, got " +
                              std::to_string(v.size()) + " numbers");
        for (std::size_t id = 0; id < m_total; ++id) {
            if (m_store.index_of_id[id] == kAbsent) continue;
            const double a = v[2 * id], b = v[2 * id + 1];
            const std::string at = std::string(what) + ": particle " + std::to_string(id) + " at step " +
                                   std::to_string(m_step) + ": (" + num(a, 17) + ", " + num(b, 17) + ")";
            if (!std::isfinite(a) || !std::isfinite(b)) throw ConfigError(at + " is not finite");
            if (inside_world && !(a >= 0.0 && a <= m_scene.world_size[0] && b >= 0.0 && b <= m_scene.world_size[1]))
                throw ConfigError(at + " is outside the world [0, " + num(m_scene.world_size[0]) + "] x [0, " +
                                  num(m_scene.world_size[1]) + "]");
        }
    }

    /// New positions and/or velocities (id order), the others kept: the step-centred velocity is
    /// set through each form's rescale() (as setDt() does), the forces recomputed for the new
    /// state, and the velocity set again against the new accelerations so that it reads back.
    void replaceState(const std::vector<double>* position, const std::vector<double>* velocity) {
        const std::size_t n = m_store.size();
        std::vector<double> v(2 * n);
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < n; ++i) {
                const std::size_t id = m_store.id[i];
                v[2 * i] = velocity ? (*velocity)[2 * id] : form.velocity(m_store.x[i], m_store.dx[i], accelX(i), m_dt);
                v[2 * i + 1] = velocity ? (*velocity)[2 * id + 1] : form.velocity(m_store.y[i], m_store.dy[i], accelY(i), m_dt);
                if (position) {
                    m_store.x[i] = static_cast<Pos>((*position)[2 * id]);
                    m_store.y[i] = static_cast<Pos>((*position)[2 * id + 1]);
                }
                form.rescale(m_store, i, v[2 * i], v[2 * i + 1], accelX(i), accelY(i), m_dt);
            }
        });
        if (m_has_accel) {
            std::fill(m_store.ax.begin(), m_store.ax.end(), Real(0));
            std::fill(m_store.ay.begin(), m_store.ay.end(), Real(0));
        }
        std::fill(m_store.torque.begin(), m_store.torque.end(), Real(0));
        if (position) m_list_valid = false; // the disks moved without the integrator's drift record
        computeForces(/*reorder=*/false);
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < n; ++i) form.rescale(m_store, i, v[2 * i], v[2 * i + 1], accelX(i), accelY(i), m_dt);
        });
    }

    template <class F>
    decltype(auto) withForm(F&& f) {
        return std::visit(std::forward<F>(f), m_form);
    }
    template <class F>
    decltype(auto) withForm(F&& f) const {
        return std::visit(std::forward<F>(f), m_form);
    }

    double accelX(std::size_t i) const { return (m_has_accel ? double(m_store.ax[i]) : 0.0) + m_gravity.x; }
    double accelY(std::size_t i) const { return (m_has_accel ? double(m_store.ay[i]) : 0.0) + m_gravity.y; }

    /// Start-up (H12): the first step lands on x0 + v0·dt + ½·a0·dt² in every form.
    void startUp() {
        const Real gx = static_cast<Real>(m_gravity.x), gy = static_cast<Real>(m_gravity.y);
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < m_store.size(); ++i) {
                // In Real, as the displacement form always did: a + g, then times ½·dt².
                const Real ax = (m_has_accel ? m_store.ax[i] : Real(0)) + gx;
                const Real ay = (m_has_accel ? m_store.ay[i] : Real(0)) + gy;
                form.startUp(m_store, i, ax, ay, m_dt);
            }
        });
        // ω_{1/2} = ω_0 + ½·α_0·dt after the first update, as d is for the translation.
        if (m_store.rotating)
            for (std::size_t i = 0; i < m_store.size(); ++i)
                m_store.omega[i] -= m_store.torque[i] * inverseInertia(m_store, i) * static_cast<Real>(0.5 * m_dt);
    }

    IntegrateParams<Real> integrateParams() const {
        IntegrateParams<Real> k{};
        k.dt = static_cast<Real>(m_dt);
        k.half_dt = static_cast<Real>(0.5 * m_dt);
        k.dt2 = static_cast<Real>(m_dt * m_dt);
        k.half_dt2 = static_cast<Real>(0.5 * m_dt * m_dt);
        k.gx = static_cast<Real>(m_gravity.x);
        k.gy = static_cast<Real>(m_gravity.y);
        k.has_accel = m_has_accel;
        k.threshold = m_scene.velocity_threshold.enabled;
        k.min_step = static_cast<Real>(m_scene.velocity_threshold.min_speed * m_dt);
        k.bounds = {m_scene.world_size[0], m_scene.world_size[1]};
        return k;
    }

    void enter(const char* stage) {
        if (m_profiler) m_profiler->enter(stage);
    }

    void stepOnce() {
        if (m_profiler) m_profiler->countStep();
        enter("integrate");
        auto t0 = Clock::now();
        integrate();
        m_times.phases[0].seconds += seconds(t0, Clock::now());
        ++m_step;
        m_advancing = true;
        computeForces(!m_use_list && m_options.reorder_every > 0 && m_step % m_options.reorder_every == 0);
        m_advancing = false;
        withForm([&](auto& form) {
            if constexpr (std::decay_t<decltype(form)>::kSecondKick) {
                // Velocity Verlet's second half kick, v_{n+1} = v_{n+1/2} + ½·a_{n+1}·dt (timed as integrate).
                const auto t1 = Clock::now();
                enter("integrate");
                form.secondKick(m_store, phaseExecutor(), static_cast<Real>(0.5 * m_dt), static_cast<Real>(m_gravity.x),
                                static_cast<Real>(m_gravity.y), m_has_accel);
                m_times.phases[0].seconds += seconds(t1, Clock::now());
            }
        });
        checkOverlap();
    }

    void integrate() {
        const std::size_t n = m_store.size();
        const IntegrateParams<Real> k = integrateParams();
        const int chunks = std::max(1, chunkCount(n));
        if (m_use_list) m_chunk_step2.resize(static_cast<std::size_t>(chunks));
        withForm([&](auto& form) {
            phaseExecutor().parallelFor(chunks, [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                m_chunk_ok[chunk] = form.integrate(m_store, begin, end, k);
                if (m_store.rotating) integrateRotation(m_store, begin, end, k.dt);
                // The chunk is in cache: its longest step costs a read of d, for the list's drift.
                if (m_use_list) m_chunk_step2[static_cast<std::size_t>(chunk)] = form.maxStep2(m_store, begin, end, k);
            });
        });
        if (m_use_list) {
            // No per-disk record: the drift is bounded by the sum of each step's longest step.
            Real longest2 = Real(0);
            for (const Real s2 : m_chunk_step2) longest2 = std::max(longest2, s2);
            m_drift += std::sqrt(static_cast<double>(longest2)) * (1.0 + 1e-6) + m_step_rounding;
            if (!std::isfinite(m_drift)) m_list_valid = false; // a disk gone non-finite is reported below
        }
        bool left = false;
        for (int chunk = 0; chunk < chunks; ++chunk) {
            if (m_chunk_ok[chunk]) continue;
            left |= checkLeavers(chunk);
            m_chunk_ok[chunk] = 1;
        }
        if (left) removeLeavers();
    }

    /// The sides a disk's centre is past, as a bit mask (1 left, 2 right, 4 bottom, 8 top), or
    /// kNotFinite; compared in Pos as the update's bounds check is (physics/state_form.hpp).
    static constexpr unsigned kNotFinite = 16;
    unsigned sidesPassed(std::size_t i) const {
        const Pos x = m_store.x[i], y = m_store.y[i];
        if (!std::isfinite(x) || !std::isfinite(y)) return kNotFinite;
        const Pos w = static_cast<Pos>(m_scene.world_size[0]), h = static_cast<Pos>(m_scene.world_size[1]);
        return (x < Pos(0) ? 1u : 0u) | (x > w ? 2u : 0u) | (y < Pos(0) ? 4u : 0u) | (y > h ? 8u : 0u);
    }

    /// A chunk that failed its bounds check: each disk outside left through open sides only
    /// (world.open; marked for removal, true) or is an error (thrown, the first in slot order).
    bool checkLeavers(int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(m_store.size(), begin + kChunkSize);
        bool any = false;
        for (std::size_t i = begin; i < end; ++i) {
            const unsigned passed = sidesPassed(i);
            if (passed == 0) continue;
            if ((passed & ~m_open_sides) != 0)
                throwEscape(m_scene, m_time_step, m_dt, m_store.id[i], m_store.x[i], m_store.y[i], m_step + 1, time() + m_dt);
            if (m_leaving.size() != m_store.size()) m_leaving.assign(m_store.size(), 0);
            m_leaving[i] = 1;
            any = true;
        }
        if (!any) throw SimulationError("a chunk failed its bounds check without a bad particle", -1, m_step + 1);
        return true;
    }

    /// Removes the marked disks (world.open) from every per-slot array, keeping the others' order,
    /// so their state and the pair order that follows are those of the slots they had. Their ids
    /// are not reused: index_of_id says kAbsent from here on.
    void removeLeavers() {
        holdPairState(); // the list's rows name the slots that are about to move
        const std::size_t n = m_store.size();
        std::size_t kept = 0;
        auto compact = [&](auto& array) {
            if (array.empty()) return;
            std::size_t w = 0;
            for (std::size_t i = 0; i < n; ++i)
                if (!m_leaving[i]) array[w++] = array[i];
            array.resize(w);
            kept = w;
        };
        for (std::size_t i = 0; i < n; ++i)
            if (m_leaving[i]) m_store.index_of_id[m_store.id[i]] = kAbsent;
        compact(m_store.x);
        compact(m_store.y);
        for (auto* array : {&m_store.dx, &m_store.dy, &m_store.ax, &m_store.ay, &m_store.radius, &m_store.inv_mass})
            compact(*array);
        withForm([&](auto& form) { form.forEachArray([&](std::vector<Real>& array) { compact(array); }); });
        m_store.forEachFrictionArray([&](std::vector<Real>& array) { compact(array); });
        compact(m_store.id);
        for (std::size_t k = 0; k < kept; ++k) m_store.index_of_id[m_store.id[k]] = static_cast<std::uint32_t>(k);
        m_outflow += static_cast<std::int64_t>(n - kept);
        m_leaving.clear();
        m_list_valid = false; // its rows hold the old slots
    }

    EffectContext<Real, Pos> context() {
        EffectContext<Real, Pos> ctx{m_store, m_has_grid ? &m_grid : nullptr, phaseExecutor(),
                                     withForm([&](auto& form) { return form.velocitySource(m_store, m_dt); }), m_dt,
                                     time(), {}, listOrNull(), m_advancing};
        if (withForm([](const auto& form) { return form.foldsImpulse(); }))
            ctx.velocity_changed = [this] { withForm([&](auto& form) { form.foldImpulse(m_store, phaseExecutor()); }); };
        return ctx;
    }

    /// The forces of the current positions: the grid, then every effect in pipeline order. With
    /// `springs_only` ([relax]), only the effects that relaxation relaxes, untimed.
    /// With the neighbour list the grid is sorted (and the arrays reordered, when `reorder` or
    /// when reorder_every steps have passed since the last) only when the list is rebuilt.
    void computeForces(bool reorder, bool springs_only = false) {
        std::size_t phase = 1;
        if (m_has_grid) {
            enter("grid");
            const auto t0 = Clock::now();
            if (!m_use_list) {
                m_grid.build(m_store.x.data(), m_store.y.data(), m_store.size(), phaseExecutor());
                if (reorder) reorderByCell();
            } else if (rebuildDue()) {
                holdPairState();
                m_grid.build(m_store.x.data(), m_store.y.data(), m_store.size(), phaseExecutor());
                const int every = m_options.reorder_every;
                if (reorder || (every > 0 && m_step - m_last_reorder >= every)) {
                    reorderByCell();
                    m_last_reorder = m_step;
                }
                buildList(phaseExecutor());
                takePairState(phaseExecutor());
            }
            m_times.phases[phase++].seconds += seconds(t0, Clock::now());
        }
        EffectContext<Real, Pos> ctx = context();
        for (const auto& effect : m_effects) {
            const std::size_t stage = phase++;
            if (springs_only && !(effect->relaxStiffness() > 0)) continue;
            enter(effect->name());
            const auto t0 = Clock::now();
            effect->apply(ctx);
            m_times.phases[stage].seconds += seconds(t0, Clock::now());
        }
    }

    /// Permutes every array into cell order (HOOMD's swap-in "_alt" buffers), so the pair loop
    /// walks memory nearly in order. Accelerations are zero here (integrate consumed them) and
    /// are not moved.
    void reorderByCell() {
        const std::size_t n = m_store.size();
        const std::uint32_t* order = m_grid.items();
        const int chunks = std::max(1, chunkCount(n));
        auto gather = [&](auto& array, auto& alt) {
            alt.resize(n);
            phaseExecutor().parallelFor(chunks, [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                for (std::size_t k = begin; k < end; ++k) alt[k] = array[order[k]];
            });
            array.swap(alt);
        };
        if constexpr (kMixed) {
            gather(m_store.x, m_alt_pos);
            gather(m_store.y, m_alt_pos);
        } else {
            gather(m_store.x, m_alt_real);
            gather(m_store.y, m_alt_real);
        }
        for (auto* array : {&m_store.dx, &m_store.dy, &m_store.radius, &m_store.inv_mass}) gather(*array, m_alt_real);
        withForm([&](auto& form) { form.forEachArray([&](std::vector<Real>& array) { gather(array, m_alt_real); }); });
        m_store.forEachFrictionArray([&](std::vector<Real>& array) { gather(array, m_alt_real); });
        gather(m_store.id, m_alt_index);
        forEachSlot(phaseExecutor(), n, [&](std::size_t k) { m_store.index_of_id[m_store.id[k]] = static_cast<std::uint32_t>(k); });
        m_grid.markSorted(phaseExecutor());
    }

    /// The deepest overlap of this step over the effects (the first effect in pipeline order wins
    /// a tie), for the monitor; the warning names the pair only when one is raised (H5).
    void checkOverlap() {
        if (m_relaxing) return;
        TaskOverlap deepest;
        const Effect<Real, Pos>* who = nullptr;
        for (const auto& e : m_effects) {
            const TaskOverlap o = e->takeDeepest();
            if (o.delta > deepest.delta) {
                deepest = o;
                who = e.get();
            }
        }
        if (!m_monitor.observe(deepest.delta, m_step) || who == nullptr) return;
        const ObserveContext<Real, Pos> ctx{m_store, m_has_grid ? &m_grid : nullptr, *m_executor, listOrNull()};
        m_monitor.warn(who->whoOverlaps(ctx, deepest), deepest.delta, m_step, time());
    }

    /// [relax] (H2): overdamped steps on the contact and wall springs alone, x += s with
    /// s = F/(2·Σk) (half the gradient-descent limit: the Hessian's largest eigenvalue is at most
    /// 2·Σk of a disk's springs, effect by effect: six contacts in a dense packing, a wall),
    /// capped at max_speed·dt; no velocities, gravity, drag or attractor. Runs before the
    /// start-up, so step 0 begins from the relaxed positions with the spawned velocities.
    void relax() {
        const RelaxSettings& r = m_scene.relax;
        const std::size_t n = m_store.size();
        const double r_min = m_time_step.radius_min;
        m_relax.ran = true;
        m_relax.target_overlap = r.max_overlap * r_min;
        m_relax.speed_cap = r.max_speed > 0 ? r.max_speed : 0.1 * r_min / m_dt;
        if (!m_has_accel || n == 0) {
            m_relax.converged = true;
            return;
        }
        double k_sum = 0.0;
        for (const auto& e : m_effects) k_sum += e->relaxStiffness();
        const Real step_per_force = static_cast<Real>(1.0 / (2.0 * k_sum));
        const Real cap = static_cast<Real>(m_relax.speed_cap * m_dt);
        const Real cap2 = cap * cap;
        const double W = m_scene.world_size[0], H = m_scene.world_size[1];
        m_relaxing = true;
        withForm([&](auto& form) {
            for (std::size_t i = 0; i < n; ++i) form.setVelocity(m_store, i, 0.0, 0.0, m_dt);
        });
        auto forces = [&](bool reorder) -> double {
            m_list_valid = false; // relaxation moves disks without the integrator's drift record
            computeForces(reorder, /*springs_only=*/true);
            double deepest = 0.0;
            for (const auto& e : m_effects) deepest = std::max(deepest, e->takeDeepest().delta);
            return deepest;
        };
        double deepest = forces(true);
        m_relax.initial_max_overlap = deepest;
        std::int64_t k = 0;
        for (; k < r.max_steps && deepest > m_relax.target_overlap; ++k) {
            auto& p = m_store;
            forEachSlot(phaseExecutor(), n, [&](std::size_t i) {
                const Real m = Real(1) / p.inv_mass[i];
                Real sx = p.ax[i] * m * step_per_force, sy = p.ay[i] * m * step_per_force;
                const Real s2 = sx * sx + sy * sy;
                if (s2 > cap2) {
                    const Real f = cap / std::sqrt(s2);
                    sx *= f;
                    sy *= f;
                }
                p.x[i] += sx;
                p.y[i] += sy;
                p.ax[i] = p.ay[i] = Real(0);
            });
            for (std::size_t i = 0; i < n; ++i) {
                const double x = m_store.x[i], y = m_store.y[i];
                if (!(x >= 0 && x <= W && y >= 0 && y <= H))
                    throw SimulationError("particle " + std::to_string(m_store.id[i]) + " left the world [0, " + num(W) +
                                              "] x [0, " + num(H) + "] at (" + num(x) + ", " + num(y) +
                                              ") during relaxation (relaxation step " + std::to_string(k + 1) +
                                              "); likely cause: no wall on that side to hold the packing",
                                          m_store.id[i], 0);
            }
            deepest = forces((k + 1) % 16 == 0);
        }
        for (std::size_t i = 0; i < n && m_has_accel; ++i) m_store.ax[i] = m_store.ay[i] = Real(0);
        std::fill(m_store.torque.begin(), m_store.torque.end(), Real(0));
        m_relaxing = false;
        m_relax.steps = k;
        m_relax.final_max_overlap = deepest;
        m_relax.converged = deepest <= m_relax.target_overlap;
    }

    /// The executor of the step's phases: the profiler when options.profile, else the executor.
    Executor& phaseExecutor() { return *m_phase_executor; }

    Scene m_scene;
    std::unique_ptr<Executor> m_inline; // the calling thread, below options.parallel_grain
    Executor* m_executor = nullptr;     // the executor given, or m_inline
    std::unique_ptr<TaskProfiler> m_profiler;
    Executor* m_phase_executor = nullptr;
    SimulationOptions m_options;
    Gravity m_gravity;
    TimeStepInfo m_time_step;
    double m_dt = 0.0;
    std::int64_t m_step = 0;
    double m_time0 = 0.0; // time at the last setDt() (0 before any)
    std::int64_t m_step0 = 0;
    FormVariant<Real, Pos> m_form;
    EffectList<Real, Pos> m_effects;
    std::vector<const char*> m_stages; // phase names in step order: integrate, grid, the effects
    bool m_has_grid = false;
    bool m_has_accel = false;
    Store m_store;
    std::size_t m_total = 0;        // disks the run started with: ids 0…m_total−1
    std::int64_t m_outflow = 0;     // of those, removed through open sides (m_total − size())
    unsigned m_open_sides = 0;      // world.open as sidesPassed()'s bits: 1 left, 2 right, 4 bottom, 8 top
    std::vector<char> m_leaving;    // per slot, during a step that removes disks
    HashGrid m_grid;
    NeighbourList m_list;
    bool m_use_list = false;          // usesNeighbourList(scene)
    bool m_list_valid = false;        // the list's rows are this store's slots
    double m_skin = 0.0;              // (unit: m)
    double m_skin_margin = 0.0;       // rounding allowance of rebuildDue() (unit: m)
    double m_step_rounding = 0.0;     // a position's rounding per step, at the world's far edge (unit: m)
    double m_drift = 0.0;             // bound on any disk's displacement since the list's build (unit: m)
    std::int64_t m_rebuilds = 0;
    std::int64_t m_last_reorder = 0;  // step of the last reorder by cell (list path)
    std::vector<Real> m_chunk_step2;  // per chunk: the longest step², from integrate
    std::vector<Real> m_alt_real;
    std::vector<Pos> m_alt_pos; // mixed only: the positions' reorder buffer
    std::vector<std::uint32_t> m_alt_index;
    std::vector<char> m_chunk_ok; // per-task condition records, checked after the phase
    PhaseTimes m_times;
    OverlapMonitor m_monitor;
    bool m_relaxing = false;
    bool m_advancing = false; // inside stepOnce()'s forces: contact histories advance
    RelaxReport m_relax;
};

} // namespace
} // namespace detail

std::string RelaxReport::summary() const {
    if (!ran) return "relaxation: off";
    return "relaxation: " + std::to_string(steps) + " steps, max overlap " + detail::num(initial_max_overlap, 4) + " -> " +
           detail::num(final_max_overlap, 4) + " m (target " + detail::num(target_overlap, 4) + ", displacement cap " +
           detail::num(speed_cap, 4) + " m/s x dt)" + (converged ? "" : "; NOT converged: raise relax.max_steps");
}

std::vector<double> ExecutionProfile::stripeSeconds() const {
    std::vector<double> out;
    for (const auto& site : sites) {
        if (site.phase != "contacts" || site.index > 1) continue;
        for (std::size_t t = 0; t < site.task_seconds.size(); ++t) {
            const std::size_t stripe = 2 * t + static_cast<std::size_t>(site.index);
            if (out.size() <= stripe) out.resize(stripe + 1, 0.0);
            out[stripe] += site.task_seconds[t];
        }
    }
    return out;
}

double gridCellRange(const Scene& scene, double radius_max) {
    // Largest contact distance is 2·r_max; with the list, plus the skin, and a hair more, so that a
    // pair at the cut-off never spans two cells by a rounding of x / cell.
    if (!detail::usesNeighbourList(scene)) return 2.0 * radius_max;
    return (2.0 * radius_max + detail::neighbourSkin(scene, radius_max)) * (1.0 + 1e-6);
}

std::size_t estimateMemoryBytes(const Scene& scene) {
    return detail::countParticles(scene) * detail::bytesPerParticle(scene) + (1u << 16);
}

std::unique_ptr<Simulation> Simulation::create(const Scene& scene, Executor& executor, const SimulationOptions& options,
                                               std::vector<std::string>* warnings) {
    if (scene.time.precision == Precision::Float64)
        return std::make_unique<detail::Engine<double>>(scene, executor, options, warnings);
    if (const std::string why = stateConflict(scene.time.precision, scene.numerics.state); !why.empty())
        throw ConfigError(scene.source + ": numerics.state: " + why);
    if (scene.time.precision == Precision::Mixed)
        return std::make_unique<detail::Engine<float, double>>(scene, executor, options, warnings);
    return std::make_unique<detail::Engine<float>>(scene, executor, options, warnings);
}

} // namespace particles
