// The engine: World (ParticleStore) + Pipeline (only the effects the scene names), stepped on an
// Executor. One template per storage precision.
//
// One step, in order (each stage a parallel phase; a phase reads what the previous one wrote):
//   integrate   d += (a + g)·dt², x += d; zero a; check finite and inside the world
//   grid        counting sort into cells; every `reorder_every` steps permute the arrays by cell
//   contacts    two-colour striped pair loop, accumulating into a        depends on: grid
//   walls       per disk, the enabled sides
//   drag        a −= c·d/dt
//   attractor   a += s·(p(t) − x) within its radius
// Forces are evaluated at the end of a step, so between steps (x, d, a) belong to the same
// instant and observers can report the step-centred velocity d/dt + ½·(a+g)·dt.
//
// Profile (SimulationOptions::profile, for `particles scale`): the stages run their tasks through
// a TaskProfiler, an Executor that forwards to the real one and times every task. Off, the stages
// call the executor itself through the same pointer: one branch per stage, nothing per task.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>
#include <type_traits>
#include <unistd.h>

#include "core/particle_store.hpp"
#include "core/spawn.hpp"
#include "core/time_step.hpp"
#include "grid/hash_grid.hpp"
#include "grid/stripe_scheduler.hpp"
#include "particles/errors.hpp"
#include "particles/simulation.hpp"
#include "physics/position_verlet.hpp"
#include "physics/spring_damper.hpp"

namespace particles {

namespace detail {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string num(double v, int precision = 6) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

enum class Stage { Integrate, Grid, Contacts, Walls, Drag, Attractor };

std::size_t physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
}

std::size_t bytesPerParticle(const Scene& scene) {
    const std::size_t real = scene.time.precision == Precision::Float64 ? 8 : 4;
    const std::size_t pos = scene.time.precision == Precision::Float32 ? 4 : 8;
    std::size_t b = 2 * pos + 4 * real + 2 * 4;       // x, y, dx, dy, radius, inv_mass; id maps
    const bool accel = scene.contacts.enabled || scene.walls.enabled || scene.drag.enabled || scene.attractor.enabled;
    if (accel) b += 2 * real;                         // ax, ay
    if (scene.contacts.enabled) b += 4 * 4 + real;    // items, cell_of, bucket, alt; cell_start ≈ 1 per disk
    if (scene.contacts.enabled && pos != real) b += pos; // mixed: the positions' own alt buffer
    return b;
}

SpawnedParticles fromCheckpoint(const Checkpoint& c) {
    SpawnedParticles out;
    const std::size_t n = c.id.size();
    for (auto* v : {&out.x, &out.y, &out.vx, &out.vy, &out.radius, &out.mass}) v->assign(n, 0.0);
    for (std::size_t i = 0; i < n && i < c.x.size() && i < c.radius.size() && i < c.inv_mass.size(); ++i) {
        const auto id = static_cast<std::size_t>(c.id[i]);
        if (id >= n) continue; // restore() reports a bad permutation
        out.x[id] = c.x[i];
        out.y[id] = c.y[i];
        out.radius[id] = c.radius[i];
        out.mass[id] = 1.0 / c.inv_mass[i];
    }
    return out;
}

const char* stageName(Stage stage) {
    switch (stage) {
    case Stage::Integrate: return "integrate";
    case Stage::Grid: return "grid";
    case Stage::Contacts: return "contacts";
    case Stage::Walls: return "walls";
    case Stage::Drag: return "drag";
    case Stage::Attractor: return "attractor";
    }
    return "?";
}

/// The opt-in profile (SimulationOptions::profile): an Executor that forwards to the real one and
/// times each task. The engine names the phase before each stage (enter()); the k-th run() after
/// that is site (phase, k). Per-task scratch is indexed by task; the thread that ran a task is
/// recorded with it and mapped to a slot after the run, on the calling thread, so nothing is
/// shared between tasks. Nothing here touches the physics: the tasks and their order are the
/// engine's own.
class TaskProfiler final : public Executor {
public:
    explicit TaskProfiler(Executor& inner) : m_inner(inner) { reset(); }

    int concurrency() const override { return m_inner.concurrency(); }
    std::string_view name() const override { return m_inner.name(); }

    void enter(Stage stage) {
        m_stage = stage;
        m_ordinal = 0;
    }
    void countStep() { ++m_profile.steps; }
    void reset() {
        m_profile = {};
        m_profile.concurrency = m_inner.concurrency();
        m_threads.clear();
        m_site_of.clear();
    }
    const ExecutionProfile& profile() const { return m_profile; }

    void run(int task_count, TaskFunction fn) override {
        if (task_count <= 0) return m_inner.run(task_count, fn);
        m_task_seconds.resize(task_count);
        m_task_end.resize(task_count);
        m_task_thread.resize(task_count);
        const auto start = Clock::now();
        auto timed = [&](int i) {
            const auto a = Clock::now();
            fn(i);
            const auto b = Clock::now();
            m_task_seconds[i] = seconds(a, b);
            m_task_end[i] = b;
            m_task_thread[i] = std::this_thread::get_id();
        };
        m_inner.parallelFor(task_count, timed);
        const auto end = Clock::now();

        TaskRunProfile& site = siteFor(m_stage, m_ordinal++);
        if (site.task_seconds.size() < static_cast<std::size_t>(task_count)) {
            site.task_seconds.resize(task_count, 0.0);
            site.task_min_seconds.resize(task_count, std::numeric_limits<double>::infinity());
        }
        m_run_busy.assign(m_threads.size(), 0.0);
        auto last_end = start;
        std::size_t slot = 0;
        for (int i = 0; i < task_count; ++i) {
            site.task_seconds[i] += m_task_seconds[i];
            site.task_min_seconds[i] = std::min(site.task_min_seconds[i], m_task_seconds[i]);
            last_end = std::max(last_end, m_task_end[i]);
            if (slot >= m_threads.size() || m_threads[slot] != m_task_thread[i]) slot = slotOf(m_task_thread[i]);
            m_run_busy[slot] += m_task_seconds[i];
        }
        if (site.thread_seconds.size() < m_threads.size()) site.thread_seconds.resize(m_threads.size(), 0.0);
        double busiest = 0.0;
        for (std::size_t k = 0; k < m_run_busy.size(); ++k) {
            site.thread_seconds[k] += m_run_busy[k];
            busiest = std::max(busiest, m_run_busy[k]);
        }
        ++site.runs;
        site.wall_seconds += seconds(start, end);
        site.span_seconds += seconds(start, last_end);
        site.busiest_seconds += busiest;
        site.bookkeeping_seconds += seconds(end, Clock::now());
    }

private:
    std::size_t slotOf(std::thread::id id) {
        for (std::size_t k = 0; k < m_threads.size(); ++k)
            if (m_threads[k] == id) return k;
        m_threads.push_back(id);
        m_run_busy.push_back(0.0);
        m_profile.threads_seen = static_cast<int>(m_threads.size());
        return m_threads.size() - 1;
    }

    TaskRunProfile& siteFor(Stage stage, int ordinal) {
        const int key = static_cast<int>(stage) * 1024 + std::min(ordinal, 1023);
        for (const auto& [k, index] : m_site_of)
            if (k == key) return m_profile.sites[index];
        m_site_of.emplace_back(key, m_profile.sites.size());
        TaskRunProfile& site = m_profile.sites.emplace_back();
        site.phase = stageName(stage);
        site.index = ordinal;
        return site;
    }

    Executor& m_inner;
    Stage m_stage = Stage::Integrate;
    int m_ordinal = 0;
    ExecutionProfile m_profile;
    std::vector<std::pair<int, std::size_t>> m_site_of; // (stage·1024 + ordinal, index into sites)
    std::vector<std::thread::id> m_threads;              // slot → thread
    std::vector<double> m_task_seconds;                  // per task of the current run
    std::vector<Clock::time_point> m_task_end;
    std::vector<std::thread::id> m_task_thread;
    std::vector<double> m_run_busy;                      // per slot, the current run
};

/// The checkpoint's precision_bits: 32, 64, or 3264 for "mixed" (float64 x, y; float32 the rest).
std::string precisionName(int bits) { return bits == 3264 ? "mixed" : "float" + std::to_string(bits); }

/// Real: the state's arithmetic (displacements, forces, radii, masses); Pos: the positions'.
/// Pos = Real except under precision "mixed" (Engine<float, double>).
template <class Real, class Pos = Real>
class Engine final : public Simulation {
    static constexpr bool kMixed = !std::is_same_v<Pos, Real>;
    static constexpr int kPrecisionBits = kMixed ? 3264 : static_cast<int>(sizeof(Real) * 8);

    /// What the state arrays (dx, dy) hold, from NumericsSettings.
    enum class Form { Displacement, Absolute, Extrapolated, SymplecticEuler, VelocityVerlet };
    /// A task's deepest overlap: slots i, j (j = i for a wall).
    struct PairOverlap {
        double delta = 0.0;
        std::uint32_t i = 0, j = 0; // filled by findDeepest() when a warning names them
        int task = -1;              // the stripe (contacts) or task (walls) it was seen in
    };

public:
    Engine(const Scene& scene, Executor& executor, const SimulationOptions& options, std::vector<std::string>* warnings)
        : m_scene(scene), m_executor(executor), m_options(options) {
        if (options.profile) m_profiler = std::make_unique<TaskProfiler>(executor);
        m_phase_executor = m_profiler ? static_cast<Executor*>(m_profiler.get()) : &m_executor;
        const std::size_t estimate = estimateMemoryBytes(scene);
        const std::size_t memory = physicalMemoryBytes();
        if (memory > 0 && estimate > memory)
            throw ConfigError(scene.source + ": this scene needs about " + num(estimate / 1073741824.0, 3) +
                              " GiB, more than this machine's " + num(memory / 1073741824.0, 3) + " GiB");
        SpawnedParticles spawned = options.resume_from ? fromCheckpoint(*options.resume_from)
                                                       : spawnParticles(scene, options.frame_loader);
        const std::size_t n = spawned.size();
        double mass_min = std::numeric_limits<double>::infinity(), radius_max = 0.0;
        double radius_min = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i) {
            mass_min = std::min(mass_min, spawned.mass[i]);
            // The stored (Real) radius: a resumed run derives the same grid from its checkpoint.
            radius_max = std::max(radius_max, static_cast<double>(static_cast<Real>(spawned.radius[i])));
            radius_min = std::min(radius_min, static_cast<double>(static_cast<Real>(spawned.radius[i])));
        }
        if (n == 0) radius_min = 0.0;
        m_time_step = analyseTimeStep(scene, mass_min, radius_min, radius_max, options.force_dt || options.resume_from,
                                      warnings);
        m_overlap_threshold = scene.contacts.overlap_warning * radius_min;
        if (options.resume_from) {
            // The stored dt, not one recomputed from float-rounded masses: bit-for-bit continuation.
            m_time_step.dt = options.resume_from->dt;
            if (m_time_step.contact_time > 0) m_time_step.steps_per_contact = m_time_step.contact_time / m_time_step.dt;
        }
        m_dt = m_time_step.dt;
        if (!(m_dt > 0.0) || !std::isfinite(m_dt))
            throw ConfigError(scene.time.dt_where.str() + ": dt must be a finite number > 0");
        buildPipeline();

        m_store.resize(n);
        if (!m_has_accel) {
            m_store.ax.clear();
            m_store.ay.clear();
        }
        if (m_form == Form::Absolute || m_form == Form::Extrapolated) {
            m_vx.assign(n, Real(0));
            m_vy.assign(n, Real(0));
        }
        if (m_form == Form::Extrapolated) {
            m_pax.assign(n, Real(0));
            m_pay.assign(n, Real(0));
        }
        for (std::size_t i = 0; i < n; ++i) {
            m_store.x[i] = static_cast<Pos>(spawned.x[i]);
            m_store.y[i] = static_cast<Pos>(spawned.y[i]);
            m_store.radius[i] = static_cast<Real>(spawned.radius[i]);
            m_store.inv_mass[i] = static_cast<Real>(1.0 / spawned.mass[i]);
            m_store.id[i] = static_cast<std::uint32_t>(i);
            m_store.index_of_id[i] = static_cast<std::uint32_t>(i);
        }
        if (m_has_grid) {
            // Largest contact distance is 2·r_max. Cells near one per disk keep the grid small.
            m_grid.configure(scene.world_size[0], scene.world_size[1], 2.0 * radius_max, std::max<std::size_t>(4 * n, 1024));
        }
        m_chunk_ok.assign(std::max(1, chunkCount(n)), 1);
        if (m_has_grid) m_stripe_overlap.assign(std::max(1, m_grid.stripeCount()), {});
        m_wall_overlap.assign(std::max({1, chunkCount(n), m_has_grid ? m_grid.stripeCount() : 0}), {});
        if (scene.relax.enabled && !options.resume_from) relax();
        // The dashpot of the first force evaluation sees v0 (H12).
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t id = m_store.id[i];
            setVelocityState(i, spawned.vx[id], spawned.vy[id]);
        }
        computeForces(/*reorder=*/true);
        checkOverlap();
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
                              " s (NUMERICS.md §1.3)");
        const std::size_t n = m_store.size();
        // Keep v = d/dt + ½·(a+g)·dt: d' = (v − ½·(a+g)·dt')·dt' (velocity Verlet stores v itself).
        for (std::size_t i = 0; i < n; ++i) {
            const double ax = accelX(i), ay = accelY(i);
            const double vx = stepVelocityX(i), vy = stepVelocityY(i);
            switch (m_form) {
            case Form::Displacement:
            case Form::Extrapolated:
                m_store.dx[i] = static_cast<Real>((vx - 0.5 * ax * dt) * dt);
                m_store.dy[i] = static_cast<Real>((vy - 0.5 * ay * dt) * dt);
                if (m_form == Form::Extrapolated) {
                    m_vx[i] = m_store.dx[i] + Real(0.5 * dt * dt) * m_pax[i];
                    m_vy[i] = m_store.dy[i] + Real(0.5 * dt * dt) * m_pay[i];
                }
                break;
            case Form::Absolute: {
                const Real dx = static_cast<Real>((vx - 0.5 * ax * dt) * dt), dy = static_cast<Real>((vy - 0.5 * ay * dt) * dt);
                m_store.dx[i] = m_store.x[i] - dx;
                m_store.dy[i] = m_store.y[i] - dy;
                m_vx[i] = m_store.x[i] - m_store.dx[i];
                m_vy[i] = m_store.y[i] - m_store.dy[i];
                break;
            }
            case Form::SymplecticEuler:
                m_store.dx[i] = static_cast<Real>(vx - 0.5 * ax * dt);
                m_store.dy[i] = static_cast<Real>(vy - 0.5 * ay * dt);
                break;
            case Form::VelocityVerlet: break;
            }
        }
        m_time0 = time();
        m_step0 = m_step;
        m_dt = dt;
        m_time_step.dt = dt;
        if (m_time_step.contact_time > 0) m_time_step.steps_per_contact = m_time_step.contact_time / dt;
    }

    std::vector<std::string> takeWarnings() override {
        std::vector<std::string> out;
        out.swap(m_runtime_warnings);
        return out;
    }
    double maxOverlapSeen() const override { return m_overlap_seen; }
    std::int64_t maxOverlapStep() const override { return m_overlap_seen_step; }
    const RelaxReport& relaxReport() const override { return m_relax; }
    double dt() const override { return m_dt; }
    std::size_t particleCount() const override { return m_store.size(); }
    const Scene& scene() const override { return m_scene; }
    const TimeStepInfo& timeStepInfo() const override { return m_time_step; }
    const PhaseTimes& phaseTimes() const override { return m_times; }
    void resetPhaseTimes() override {
        m_times = {};
        if (m_profiler) m_profiler->reset();
    }
    const ExecutionProfile& executionProfile() const override {
        static const ExecutionProfile empty;
        return m_profiler ? m_profiler->profile() : empty;
    }
    int concurrency() const override { return m_executor.concurrency(); }

    std::vector<std::string> pipeline() const override {
        std::vector<std::string> lines;
        for (Stage stage : m_pipeline) lines.push_back(describe(stage));
        return lines;
    }

    std::size_t memoryBytes() const override {
        std::size_t b = m_store.bytes() + m_grid.bytes() + m_alt_real.capacity() * sizeof(Real) +
                        (kMixed ? m_alt_pos.capacity() * sizeof(Pos) : 0) +
                        m_alt_index.capacity() * sizeof(std::uint32_t);
        if (!m_has_accel) b -= 2 * m_store.size() * sizeof(Real);
        return b;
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
        return info;
    }

    void snapshot(Snapshot& out) const override {
        const std::size_t n = m_store.size();
        out.step = m_step;
        out.time = time();
        out.position.resize(2 * n);
        out.velocity.resize(2 * n);
        m_executor.parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t id = begin; id < end; ++id) {
                const std::size_t i = m_store.index_of_id[id];
                out.position[2 * id] = m_store.x[i];
                out.position[2 * id + 1] = m_store.y[i];
                out.velocity[2 * id] = stepVelocityX(i);
                out.velocity[2 * id + 1] = stepVelocityY(i);
            }
        });
        out.observables = observables();
    }

    Observables observables() const override {
        const std::size_t n = m_store.size();
        const int chunks = std::max(1, chunkCount(n));
        // Partial sums per task, added in task order: deterministic for any executor.
        struct Partial {
            double kinetic = 0, potential = 0, max_overlap = 0;
            std::int64_t contacts = 0;
        };
        std::vector<Partial> per_chunk(chunks);
        const double gx = gravityX(), gy = gravityY();
        const SpringDamper<double> wall{m_scene.walls.stiffness, m_scene.walls.damping, m_scene.walls.clamp};
        const double W = m_scene.world_size[0], H = m_scene.world_size[1];
        const auto& sides = m_scene.walls.sides;
        m_executor.parallelFor(chunks, [&](int chunk) {
            Partial p;
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i) {
                const double m = 1.0 / static_cast<double>(m_store.inv_mass[i]);
                const double vx = stepVelocityX(i), vy = stepVelocityY(i);
                p.kinetic += 0.5 * m * (vx * vx + vy * vy);
                const double x = m_store.x[i], y = m_store.y[i], r = m_store.radius[i];
                p.potential -= m * (gx * x + gy * y);
                if (m_scene.walls.enabled) {
                    const double gaps[4] = {x, W - x, y, H - y};
                    for (int side = 0; side < 4; ++side) {
                        if (!sides[side]) continue;
                        const double delta = r - gaps[side];
                        if (delta > 0) {
                            p.potential += wall.energy(delta);
                            p.max_overlap = std::max(p.max_overlap, delta);
                        }
                    }
                }
            }
            per_chunk[chunk] = p;
        });
        Observables o;
        for (const auto& p : per_chunk) {
            o.kinetic_energy += p.kinetic;
            o.potential_energy += p.potential;
            o.max_overlap = std::max(o.max_overlap, p.max_overlap);
        }
        if (m_has_grid) {
            const int stripes = m_grid.stripeCount();
            std::vector<Partial> per_stripe(stripes);
            const SpringDamper<double> law{m_scene.contacts.stiffness, m_scene.contacts.damping, m_scene.contacts.clamp};
            const Pos* x = m_store.x.data();
            const Pos* y = m_store.y.data();
            const Real* radius = m_store.radius.data();
            const std::uint32_t* ids = m_store.id.data();
            m_executor.parallelFor(stripes, [&](int s) {
                Partial p;
                forEachTouchingPairInStripe(m_grid, s, x, y, radius,
                                            [&](std::uint32_t i, std::uint32_t j, Real rx, Real ry, Real d2, Real S) {
                                                const auto g = contactGeometry(rx, ry, d2, S, ids[i], ids[j]);
                                                p.potential += law.energy(g.delta);
                                                p.max_overlap = std::max(p.max_overlap, static_cast<double>(g.delta));
                                                ++p.contacts;
                                            });
                per_stripe[s] = p;
            });
            for (const auto& p : per_stripe) {
                o.potential_energy += p.potential;
                o.max_overlap = std::max(o.max_overlap, p.max_overlap);
                o.contact_count += p.contacts;
            }
        }
        o.total_energy = o.kinetic_energy + o.potential_energy;
        return o;
    }

    ParticleConstants constants() const override {
        ParticleConstants c;
        const std::size_t n = m_store.size();
        c.radius.resize(n);
        c.mass.resize(n);
        for (std::size_t id = 0; id < n; ++id) {
            const std::size_t i = m_store.index_of_id[id];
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
        out.prev_ax.clear();
        out.prev_ay.clear();
        if (m_form == Form::Extrapolated) {
            copy(m_pax, out.prev_ax);
            copy(m_pay, out.prev_ay);
        }
    }

    void restore(const Checkpoint& c) override {
        const std::size_t n = m_store.size();
        bool sizes_match = c.id.size() == n;
        for (const auto* v : {&c.x, &c.y, &c.dx, &c.dy, &c.ax, &c.ay, &c.radius, &c.inv_mass}) sizes_match &= v->size() == n;
        if (!sizes_match)
            throw ConfigError("checkpoint holds " + std::to_string(c.id.size()) + " particles, the scene " + std::to_string(n));
        if (c.precision_bits != kPrecisionBits)
            throw ConfigError("checkpoint was written in " + precisionName(c.precision_bits) + ", the scene runs " +
                              precisionName(kPrecisionBits));
        if (c.dt != m_dt) throw ConfigError("checkpoint dt " + num(c.dt, 17) + " differs from the scene's " + num(m_dt, 17));
        if (m_form == Form::Extrapolated && (c.prev_ax.size() != n || c.prev_ay.size() != n))
            throw ConfigError("numerics.dashpot_velocity = \"extrapolated\" needs the previous step's accelerations, which "
                              "trajectory files do not store: this run cannot resume from a file");
        std::vector<bool> seen(n, false);
        for (std::size_t i = 0; i < n; ++i) {
            if (c.id[i] < 0 || static_cast<std::size_t>(c.id[i]) >= n || seen[c.id[i]])
                throw ConfigError("checkpoint ids are not a permutation of 0.." + std::to_string(n - 1));
            seen[c.id[i]] = true;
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
            if (m_form == Form::Extrapolated) {
                m_pax[i] = static_cast<Real>(c.prev_ax[i]);
                m_pay[i] = static_cast<Real>(c.prev_ay[i]);
            }
        }
        refreshDashpotScratch();
        m_step = c.step;
        // A checkpoint taken after a setDt() carries a time that is not step·dt.
        if (c.time == static_cast<double>(c.step) * c.dt) {
            m_time0 = 0.0;
            m_step0 = 0;
        } else {
            m_time0 = c.time;
            m_step0 = c.step;
        }
        // The grid is derived state: rebuilt from the restored order, exactly as it was.
        if (m_has_grid) m_grid.build(m_store.x.data(), m_store.y.data(), n, m_executor);
    }

private:
    double gravityX() const { return m_scene.gravity.enabled ? m_scene.gravity.acceleration[0] : 0.0; }
    double gravityY() const { return m_scene.gravity.enabled ? m_scene.gravity.acceleration[1] : 0.0; }
    double accelX(std::size_t i) const { return (m_has_accel ? double(m_store.ax[i]) : 0.0) + gravityX(); }
    double accelY(std::size_t i) const { return (m_has_accel ? double(m_store.ay[i]) : 0.0) + gravityY(); }
    /// The step-centred velocity v_n reported to observers, from whatever the state form keeps.
    double stepVelocity(double x, Real s, double a) const {
        switch (m_form) {
        case Form::Displacement:
        case Form::Extrapolated: return double(s) * (1.0 / m_dt) + a * (0.5 * m_dt);
        case Form::Absolute: return (double(x) - double(s)) * (1.0 / m_dt) + a * (0.5 * m_dt); // s = x_prev
        case Form::SymplecticEuler: return double(s) + 0.5 * a * m_dt;              // s = v_{n-1/2}
        case Form::VelocityVerlet: return double(s);                                // s = v_n
        }
        return 0.0;
    }
    double stepVelocityX(std::size_t i) const { return stepVelocity(m_store.x[i], m_store.dx[i], accelX(i)); }
    double stepVelocityY(std::size_t i) const { return stepVelocity(m_store.y[i], m_store.dy[i], accelY(i)); }

    /// Sets slot i's state so that the next force evaluation's dashpot sees velocity v.
    /// v·dt is formed in double and rounded once, as it always was (bit-for-bit defaults).
    void setVelocityState(std::size_t i, double vx, double vy) {
        switch (m_form) {
        case Form::Displacement:
        case Form::Extrapolated:
            m_store.dx[i] = static_cast<Real>(vx * m_dt);
            m_store.dy[i] = static_cast<Real>(vy * m_dt);
            break;
        case Form::Absolute:
            m_store.dx[i] = m_store.x[i] - static_cast<Real>(vx * m_dt);
            m_store.dy[i] = m_store.y[i] - static_cast<Real>(vy * m_dt);
            break;
        case Form::SymplecticEuler:
        case Form::VelocityVerlet:
            m_store.dx[i] = static_cast<Real>(vx);
            m_store.dy[i] = static_cast<Real>(vy);
            break;
        }
        if (m_form == Form::Extrapolated) {
            m_pax[i] = m_pay[i] = Real(0);
        }
        refreshDashpotScratch(i);
    }

    /// The scratch velocity of the absolute and extrapolated forms, from the state.
    void refreshDashpotScratch(std::size_t i) {
        if (m_form == Form::Absolute) {
            m_vx[i] = m_store.x[i] - m_store.dx[i];
            m_vy[i] = m_store.y[i] - m_store.dy[i];
        } else if (m_form == Form::Extrapolated) {
            const Real half_dt2 = static_cast<Real>(0.5 * m_dt * m_dt);
            m_vx[i] = m_store.dx[i] + half_dt2 * m_pax[i];
            m_vy[i] = m_store.dy[i] + half_dt2 * m_pay[i];
        }
    }
    void refreshDashpotScratch() {
        for (std::size_t i = 0; i < m_store.size(); ++i) refreshDashpotScratch(i);
    }

    /// Start-up (H12): the first step lands on x0 + v0·dt + ½·a0·dt² in every form.
    void startUp() {
        const std::size_t n = m_store.size();
        const double half_dt2 = 0.5 * m_dt * m_dt, half_dt = 0.5 * m_dt;
        const Real gx = static_cast<Real>(gravityX()), gy = static_cast<Real>(gravityY());
        for (std::size_t i = 0; i < n; ++i) {
            // In Real, as the displacement form always did: a + g, then times ½·dt².
            const Real ax = (m_has_accel ? m_store.ax[i] : Real(0)) + gx;
            const Real ay = (m_has_accel ? m_store.ay[i] : Real(0)) + gy;
            switch (m_form) {
            case Form::Displacement:
            case Form::Extrapolated: // d_0 = v0·dt − ½·a_0·dt²
                m_store.dx[i] -= ax * static_cast<Real>(half_dt2);
                m_store.dy[i] -= ay * static_cast<Real>(half_dt2);
                break;
            case Form::Absolute: // x_prev = x0 − v0·dt + ½·a0·dt²
                m_store.dx[i] += ax * static_cast<Real>(half_dt2);
                m_store.dy[i] += ay * static_cast<Real>(half_dt2);
                break;
            case Form::SymplecticEuler: // v_{-1/2} = v0 − ½·a0·dt
                m_store.dx[i] -= ax * static_cast<Real>(half_dt);
                m_store.dy[i] -= ay * static_cast<Real>(half_dt);
                break;
            case Form::VelocityVerlet: break; // keeps v0
            }
        }
    }

    /// Where the dashpots read their velocity: an array in displacement units (scale 1/dt) or in
    /// velocity units (scale 1).
    struct DashpotSource {
        Real* x;
        Real* y;
        Real scale;
    };
    DashpotSource dashpotSource() {
        switch (m_form) {
        case Form::Displacement: return {m_store.dx.data(), m_store.dy.data(), static_cast<Real>(1.0 / m_dt)};
        case Form::Absolute:
        case Form::Extrapolated: return {m_vx.data(), m_vy.data(), static_cast<Real>(1.0 / m_dt)};
        case Form::SymplecticEuler:
        case Form::VelocityVerlet: return {m_store.dx.data(), m_store.dy.data(), Real(1)};
        }
        return {m_store.dx.data(), m_store.dy.data(), static_cast<Real>(1.0 / m_dt)};
    }

    void buildPipeline() {
        const Scene& s = m_scene;
        const NumericsSettings& m = s.numerics;
        if (m.integrator == Integrator::VelocityVerlet) m_form = Form::VelocityVerlet;
        else if (m.integrator == Integrator::SymplecticEuler) m_form = Form::SymplecticEuler;
        else if (m.state == StateForm::Absolute) m_form = Form::Absolute;
        else if (m.dashpot_velocity == DashpotVelocity::Extrapolated) m_form = Form::Extrapolated;
        else m_form = Form::Displacement;
        m_has_grid = s.contacts.enabled;
        m_has_accel = s.contacts.enabled || s.walls.enabled || s.drag.enabled || s.attractor.enabled;
        m_pipeline.push_back(Stage::Integrate);
        if (s.contacts.enabled) {
            m_pipeline.push_back(Stage::Grid);
            m_pipeline.push_back(Stage::Contacts);
        }
        if (s.walls.enabled) m_pipeline.push_back(Stage::Walls);
        if (s.drag.enabled) m_pipeline.push_back(Stage::Drag);
        if (s.attractor.enabled) m_pipeline.push_back(Stage::Attractor);
    }

    std::string describe(Stage stage) const {
        const Scene& s = m_scene;
        switch (stage) {
        case Stage::Integrate: {
            static const char* forms[] = {"position Verlet, displacement form", "position Verlet, absolute form (x, x_prev)",
                                          "position Verlet, displacement form, extrapolated dashpot velocity",
                                          "symplectic Euler (x, v)", "velocity Verlet (x, v)"};
            std::string line = "integrate   " + std::string(forms[static_cast<int>(m_form)]) + ", " +
                               std::string(kMixed ? "mixed (float64 positions, float32 otherwise)"
                                                  : sizeof(Real) == 4 ? "float32" : "float64");
            if (s.gravity.enabled)
                line += "; gravity [" + num(s.gravity.acceleration[0]) + ", " + num(s.gravity.acceleration[1]) + "]";
            if (s.velocity_threshold.enabled) line += "; velocity threshold " + num(s.velocity_threshold.min_speed);
            return line;
        }
        case Stage::Grid:
            return "grid        counting sort into " + std::to_string(m_grid.cellsX()) + " x " +
                   std::to_string(m_grid.cellsY()) + " cells of " + num(m_grid.cellSize()) + "; reorder every " +
                   std::to_string(m_options.reorder_every) + " steps";
        case Stage::Contacts:
            return "contacts    spring-dashpot k = " + num(s.contacts.stiffness) + ", c = " + num(s.contacts.damping) +
                   (s.contacts.clamp ? ", clamped" : "") +
                   (s.numerics.sqrt != SqrtMode::Exact ? std::string(", ") + toString(s.numerics.sqrt) : "") +
                   (s.numerics.response == CollisionResponse::Impulse ? ", impulse response" : "") + "; " + std::to_string(m_grid.stripeCount()) +
                   " stripes of " + std::to_string(m_grid.stripeWidth()) + " columns along " +
                   (m_grid.uIsX() ? "x" : "y") + ", two colours";
        case Stage::Walls: {
            static const char* names[4] = {"left", "right", "bottom", "top"};
            std::string sides;
            for (int k = 0; k < 4; ++k)
                if (s.walls.sides[k]) sides += (sides.empty() ? "" : ",") + std::string(names[k]);
            return "walls       " + sides + ": k = " + num(s.walls.stiffness) + ", c = " + num(s.walls.damping) +
                   (s.walls.clamp ? ", clamped" : "");
        }
        case Stage::Drag: return "drag        a -= " + num(s.drag.coefficient) + " * v";
        case Stage::Attractor:
            return "attractor   " + std::to_string(s.attractor.path.size()) + " keyframes, radius " +
                   num(s.attractor.radius) + ", strength " + num(s.attractor.strength);
        }
        return {};
    }

    void stepOnce() {
        if (m_profiler) {
            m_profiler->countStep();
            m_profiler->enter(Stage::Integrate);
        }
        auto t0 = Clock::now();
        integrate();
        auto t1 = Clock::now();
        m_times.integrate += seconds(t0, t1);
        ++m_step;
        computeForces(m_options.reorder_every > 0 && m_step % m_options.reorder_every == 0);
        if (m_form == Form::VelocityVerlet) secondKick();
        checkOverlap();
    }

    /// Velocity Verlet's second half kick, v_{n+1} = v_{n+1/2} + ½·a_{n+1}·dt (timed as integrate).
    void secondKick() {
        const auto t0 = Clock::now();
        if (m_profiler) m_profiler->enter(Stage::Integrate);
        const Real half_dt = static_cast<Real>(0.5 * m_dt);
        const Real gx = static_cast<Real>(gravityX()), gy = static_cast<Real>(gravityY());
        auto& p = m_store;
        perParticle([&](std::size_t i) {
            p.dx[i] += ((m_has_accel ? p.ax[i] : Real(0)) + gx) * half_dt;
            p.dy[i] += ((m_has_accel ? p.ay[i] : Real(0)) + gy) * half_dt;
        });
        m_times.integrate += seconds(t0, Clock::now());
    }

    void integrate() {
        const std::size_t n = m_store.size();
        const Real dt2 = static_cast<Real>(m_dt * m_dt);
        const Real gx = static_cast<Real>(gravityX()), gy = static_cast<Real>(gravityY());
        const Real min_step = static_cast<Real>(m_scene.velocity_threshold.min_speed * m_dt);
        const IntegrateBounds bounds{m_scene.world_size[0], m_scene.world_size[1]};
        auto& p = m_store;
        const int chunks = std::max(1, chunkCount(n));
        auto run = [&](auto has_accel, auto threshold) {
            phaseExecutor().parallelFor(chunks, [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                m_chunk_ok[chunk] = integrateRange<Real, Pos, decltype(has_accel)::value, decltype(threshold)::value>(
                    p.x.data(), p.y.data(), p.dx.data(), p.dy.data(), p.ax.data(), p.ay.data(), begin, end, dt2, gx, gy,
                    min_step, bounds);
            });
        };
        using T = std::true_type;
        using F = std::false_type;
        const bool threshold = m_scene.velocity_threshold.enabled;
        if (m_form != Form::Displacement) {
            integrateVariant(dt2, gx, gy, min_step, bounds);
        } else if (m_has_accel) {
            threshold ? run(T{}, T{}) : run(T{}, F{});
        } else {
            threshold ? run(F{}, T{}) : run(F{}, F{});
        }
        for (int chunk = 0; chunk < chunks; ++chunk)
            if (!m_chunk_ok[chunk]) reportEscape(chunk);
    }

    /// The other state forms of NumericsSettings (scalar loops: they exist to be measured
    /// against the default, not to be fast).
    void integrateVariant(Real dt2, Real gx, Real gy, Real min_step, IntegrateBounds bounds) {
        const std::size_t n = m_store.size();
        auto& p = m_store;
        const Real dt = static_cast<Real>(m_dt), half_dt = static_cast<Real>(0.5 * m_dt);
        const Real half_dt2 = static_cast<Real>(0.5 * m_dt * m_dt);
        const Real w = static_cast<Real>(bounds.width), h = static_cast<Real>(bounds.height);
        const bool threshold = m_scene.velocity_threshold.enabled;
        const Real min_step2 = min_step * min_step;
        auto body = [&](auto form_tag) {
            constexpr Form form = decltype(form_tag)::value;
            phaseExecutor().parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                bool ok = true;
                for (std::size_t i = begin; i < end; ++i) {
                    const Real ax = (m_has_accel ? p.ax[i] : Real(0)) + gx;
                    const Real ay = (m_has_accel ? p.ay[i] : Real(0)) + gy;
                    if (m_has_accel) p.ax[i] = p.ay[i] = Real(0);
                    Real sx, sy; // this step's displacement
                    if constexpr (form == Form::Absolute) {
                        // The seed's form: x_new = x + (x − x_prev) + a·dt², all absolute.
                        const Real nx = p.x[i] + (p.x[i] - p.dx[i]) + ax * dt2;
                        const Real ny = p.y[i] + (p.y[i] - p.dy[i]) + ay * dt2;
                        sx = nx - p.x[i];
                        sy = ny - p.y[i];
                        if (threshold && sx * sx + sy * sy < min_step2) {
                            p.dx[i] = p.x[i];
                            p.dy[i] = p.y[i];
                        } else {
                            p.dx[i] = p.x[i];
                            p.dy[i] = p.y[i];
                            p.x[i] = nx;
                            p.y[i] = ny;
                        }
                        m_vx[i] = p.x[i] - p.dx[i];
                        m_vy[i] = p.y[i] - p.dy[i];
                    } else {
                        if constexpr (form == Form::Extrapolated) {
                            p.dx[i] += ax * dt2;
                            p.dy[i] += ay * dt2;
                            sx = p.dx[i];
                            sy = p.dy[i];
                        } else if constexpr (form == Form::SymplecticEuler) {
                            p.dx[i] += ax * dt;
                            p.dy[i] += ay * dt;
                            sx = p.dx[i] * dt;
                            sy = p.dy[i] * dt;
                        } else { // velocity Verlet: first half kick, then drift
                            p.dx[i] += ax * half_dt;
                            p.dy[i] += ay * half_dt;
                            sx = p.dx[i] * dt;
                            sy = p.dy[i] * dt;
                        }
                        if (threshold && sx * sx + sy * sy < min_step2) {
                            p.dx[i] = p.dy[i] = Real(0);
                        } else {
                            p.x[i] += sx;
                            p.y[i] += sy;
                        }
                        if constexpr (form == Form::Extrapolated) {
                            // What the dashpot sees: d/dt + ½·a_prev·dt, in displacement units.
                            m_pax[i] = ax;
                            m_pay[i] = ay;
                            m_vx[i] = p.dx[i] + half_dt2 * ax;
                            m_vy[i] = p.dy[i] + half_dt2 * ay;
                        }
                    }
                    ok &= p.x[i] >= Real(0) && p.x[i] <= w && p.y[i] >= Real(0) && p.y[i] <= h;
                }
                m_chunk_ok[chunk] = ok;
            });
        };
        switch (m_form) {
        case Form::Absolute: body(std::integral_constant<Form, Form::Absolute>{}); break;
        case Form::Extrapolated: body(std::integral_constant<Form, Form::Extrapolated>{}); break;
        case Form::SymplecticEuler: body(std::integral_constant<Form, Form::SymplecticEuler>{}); break;
        case Form::VelocityVerlet: body(std::integral_constant<Form, Form::VelocityVerlet>{}); break;
        case Form::Displacement: break;
        }
    }

    [[noreturn]] void reportEscape(int chunk) const {
        const std::size_t n = m_store.size();
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        const double W = m_scene.world_size[0], H = m_scene.world_size[1];
        for (std::size_t i = begin; i < end; ++i) {
            const double x = m_store.x[i], y = m_store.y[i];
            if (x >= 0 && x <= W && y >= 0 && y <= H) continue;
            const std::int64_t id = m_store.id[i];
            const std::int64_t step = m_step + 1;
            std::string what, cause;
            const double dt = m_dt;
            const std::string dt_text = "dt = " + num(dt) + " s" +
                                        (m_time_step.steps_per_contact > 0 ? ", " + num(m_time_step.steps_per_contact, 3) +
                                                                                 " steps per contact"
                                                                           : "") +
                                        (m_time_step.dt_critical > 0 ? ", dt/dt_crit = " + num(dt / m_time_step.dt_critical, 3) : "");
            if (!std::isfinite(x) || !std::isfinite(y)) {
                what = "has a non-finite position (" + num(x) + ", " + num(y) + ")";
                cause = "likely cause: dt too large for the stiffness (" + dt_text + ")";
            } else {
                what = "left the world [0, " + num(W) + "] x [0, " + num(H) + "] at (" + num(x) + ", " + num(y) + ")";
                const int side = x < 0 ? 0 : x > W ? 1 : y < 0 ? 2 : 3;
                static const char* names[4] = {"left", "right", "bottom", "top"};
                if (!m_scene.walls.enabled || !m_scene.walls.sides[side])
                    cause = std::string("likely cause: there is no wall on the ") + names[side] +
                            " side; add [walls] (sides) or make the world larger";
                else
                    cause = std::string("likely cause: it went through the ") + names[side] +
                            " wall: dt too large for walls.stiffness, or faster than the design speed r*sqrt(k/m) (" +
                            dt_text + ")";
            }
            throw SimulationError("particle " + std::to_string(id) + " " + what + " at step " + std::to_string(step) +
                                      " (t = " + num(time() + dt) + " s); " + cause,
                                  id, step);
        }
        throw SimulationError("a chunk failed its bounds check without a bad particle", -1, m_step + 1);
    }

    void computeForces(bool reorder) {
        for (Stage stage : m_pipeline) {
            if (m_profiler) m_profiler->enter(stage);
            const auto t0 = Clock::now();
            switch (stage) {
            case Stage::Integrate: continue; // runs at the start of the next step
            case Stage::Grid:
                m_grid.build(m_store.x.data(), m_store.y.data(), m_store.size(), phaseExecutor());
                if (reorder) reorderByCell();
                m_times.grid += seconds(t0, Clock::now());
                break;
            case Stage::Contacts:
                contacts();
                m_times.contacts += seconds(t0, Clock::now());
                break;
            case Stage::Walls:
                walls();
                m_times.walls += seconds(t0, Clock::now());
                break;
            case Stage::Drag:
                drag();
                m_times.effects += seconds(t0, Clock::now());
                break;
            case Stage::Attractor:
                attractor();
                m_times.effects += seconds(t0, Clock::now());
                break;
            }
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
        for (auto* array : {&m_store.dx, &m_store.dy, &m_store.radius, &m_store.inv_mass, &m_vx, &m_vy, &m_pax, &m_pay})
            if (array->size() == n) gather(*array, m_alt_real);
        gather(m_store.id, m_alt_index);
        phaseExecutor().parallelFor(chunks, [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t k = begin; k < end; ++k) m_store.index_of_id[m_store.id[k]] = static_cast<std::uint32_t>(k);
        });
        m_grid.markSorted(phaseExecutor());
    }

    void contacts() {
        const bool impulse = m_scene.numerics.response == CollisionResponse::Impulse;
        switch (m_scene.numerics.sqrt) {
        case SqrtMode::Exact: return impulse ? contactsWith<SqrtMode::Exact, true>() : contactsWith<SqrtMode::Exact, false>();
        case SqrtMode::Rsqrt: return impulse ? contactsWith<SqrtMode::Rsqrt, true>() : contactsWith<SqrtMode::Rsqrt, false>();
        case SqrtMode::RsqrtCancellationFree:
            return impulse ? contactsWith<SqrtMode::RsqrtCancellationFree, true>()
                           : contactsWith<SqrtMode::RsqrtCancellationFree, false>();
        case SqrtMode::RsqrtNewton:
            return impulse ? contactsWith<SqrtMode::RsqrtNewton, true>() : contactsWith<SqrtMode::RsqrtNewton, false>();
        }
    }

    /// The pair loop. Force: accumulate accelerations. Impulse (the seed's response): apply each
    /// pair's velocity change at once, so the pairs after it see the new velocity (Gauss–Seidel,
    /// still deterministic: each stripe walks its pairs in one order, and the colours keep tasks apart).
    /// Each stripe also records its deepest overlap (H5) for checkOverlap().
    template <SqrtMode Mode, bool Impulse>
    void contactsWith() {
        auto& p = m_store;
        Real* ax = p.ax.data();
        Real* ay = p.ay.data();
        const Pos* x = p.x.data();
        const Pos* y = p.y.data();
        const DashpotSource v = dashpotSource();
        Real* vx = v.x;
        Real* vy = v.y;
        const Real scale = v.scale;
        // A velocity change Δv = a·dt in the source's units: a·dt/scale.
        const Real kick = static_cast<Real>(m_dt) / scale;
        const Real* radius = p.radius.data();
        const Real* inv_mass = p.inv_mass.data();
        const std::uint32_t* ids = p.id.data();
        const SpringDamper<Real> law{static_cast<Real>(m_scene.contacts.stiffness),
                                     static_cast<Real>(m_scene.contacts.damping), m_scene.contacts.clamp};
        PairOverlap* deepest = m_stripe_overlap.data();
        runStriped(phaseExecutor(), m_grid.stripeCount(), [&](int s) {
            // The deepest overlap as a branchless max (a compare-and-store per pair cost 4 % of the
            // dense pile); the pair is looked up again only when a warning needs its ids.
            Real best_delta = Real(0);
            forEachTouchingPairInStripe(m_grid, s, x, y, radius,
                                        [&](std::uint32_t i, std::uint32_t j, Real rx, Real ry, Real d2, Real S) {
                                            const auto g = contactGeometry<Mode>(rx, ry, d2, S, ids[i], ids[j]);
                                            const Real v_normal = ((vx[j] - vx[i]) * g.nx + (vy[j] - vy[i]) * g.ny) * scale;
                                            const Real f = law.force(g.delta, v_normal);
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
            deepest[s] = {static_cast<double>(best_delta), 0, 0, s};
        });
        if constexpr (Impulse) {
            // The absolute form keeps x_prev: the changed x − x_prev goes back into it.
            if (m_form == Form::Absolute)
                perParticle([&](std::size_t i) {
                    p.dx[i] = p.x[i] - m_vx[i];
                    p.dy[i] = p.y[i] - m_vy[i];
                });
        }
    }

    /// The slots of the deepest overlap seen in o.task (a stripe of the pair loop, or a wall task:
    /// a stripe with a grid, a chunk without), found again by walking that task's disks or pairs.
    void findDeepest(PairOverlap& o, bool wall) const {
        const auto& p = m_store;
        double best = -1.0;
        if (wall) {
            const double W = m_scene.world_size[0], H = m_scene.world_size[1];
            const auto& sides = m_scene.walls.sides;
            for (std::size_t i = 0; i < p.size(); ++i) {
                const double x = p.x[i], y = p.y[i], r = p.radius[i];
                const double gaps[4] = {x, W - x, y, H - y};
                for (int k = 0; k < 4; ++k)
                    if (sides[k] && r - gaps[k] > best) {
                        best = r - gaps[k];
                        o.i = o.j = static_cast<std::uint32_t>(i);
                    }
            }
            return;
        }
        forEachTouchingPairInStripe(m_grid, o.task, p.x.data(), p.y.data(), p.radius.data(),
                                    [&](std::uint32_t i, std::uint32_t j, Real rx, Real ry, Real d2, Real S) {
                                        const auto g = contactGeometry(rx, ry, d2, S, p.id[i], p.id[j]);
                                        if (g.delta > best) {
                                            best = g.delta;
                                            o.i = i;
                                            o.j = j;
                                        }
                                    });
    }

    /// Deepest overlap of this step over contacts and walls; warns past contacts.overlap_warning ×
    /// R_min (H5), once and then at every doubling, so a run is never silent about it.
    void checkOverlap() {
        if (m_relaxing) return;
        PairOverlap deepest;
        bool wall = false;
        if (m_has_grid)
            for (const auto& o : m_stripe_overlap)
                if (o.delta > deepest.delta) deepest = o;
        if (m_scene.walls.enabled)
            for (const auto& o : m_wall_overlap)
                if (o.delta > deepest.delta) {
                    deepest = o;
                    wall = true;
                }
        if (m_has_grid) std::fill(m_stripe_overlap.begin(), m_stripe_overlap.end(), PairOverlap{});
        if (m_scene.walls.enabled) std::fill(m_wall_overlap.begin(), m_wall_overlap.end(), PairOverlap{});
        if (deepest.delta > m_overlap_seen) {
            m_overlap_seen = deepest.delta;
            m_overlap_seen_step = m_step;
        }
        if (!(m_overlap_threshold > 0) || deepest.delta <= m_overlap_threshold) return;
        ++m_overlap_steps_over;
        if (deepest.delta <= 2.0 * m_overlap_warned) return;
        m_overlap_warned = deepest.delta;
        findDeepest(deepest, wall);
        const double r_min = m_time_step.radius_min;
        std::string who = wall ? "particle " + std::to_string(m_store.id[deepest.i]) + " and a wall"
                               : "particles " + std::to_string(m_store.id[deepest.i]) + " and " +
                                     std::to_string(m_store.id[deepest.j]);
        std::string msg = (m_step == 0 ? "at spawn, " : "at step " + std::to_string(m_step) + " (t = " + num(time()) + " s), ") +
                          who + " overlap by " + num(deepest.delta, 4) + " = " + num(100.0 * deepest.delta / r_min, 3) +
                          " % of the smallest radius (warning above " + num(100.0 * m_scene.contacts.overlap_warning, 3) +
                          " %)";
        if (m_step == 0)
            msg += ": add [relax] to remove deep overlaps before the run";
        else
            msg += ": impacts faster than the design speed " + num(m_time_step.design_speed, 4) +
                   " m/s (1 % overlap) or a load too heavy for the stiffness; raise the stiffness (k >= m_eff*(v/(0.01*R))^2) "
                   "or lower the speeds";
        m_runtime_warnings.push_back(msg);
    }

    template <class Body>
    void perParticle(Body&& body) {
        const std::size_t n = m_store.size();
        phaseExecutor().parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
            const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
            for (std::size_t i = begin; i < end; ++i) body(i);
        });
    }

    void walls() {
        auto& p = m_store;
        const SpringDamper<Real> law{static_cast<Real>(m_scene.walls.stiffness), static_cast<Real>(m_scene.walls.damping),
                                     m_scene.walls.clamp};
        const DashpotSource source = dashpotSource();
        const Pos W = static_cast<Pos>(m_scene.world_size[0]), H = static_cast<Pos>(m_scene.world_size[1]);
        const auto sides = m_scene.walls.sides;
        PairOverlap* deepest = m_wall_overlap.data();
        auto wall = [&](std::size_t i, Real& best) {
            const Real r = p.radius[i], im = p.inv_mass[i];
            const Real vx = source.x[i] * source.scale, vy = source.y[i] * source.scale;
            // v_n is the disk's velocity along the wall's inward normal.
            // Gaps in Pos, rounded once (mixed: exact distances to the far walls too).
            const Real gaps[4] = {static_cast<Real>(p.x[i]), static_cast<Real>(W - p.x[i]), static_cast<Real>(p.y[i]),
                                  static_cast<Real>(H - p.y[i])};
            if (sides[0] && gaps[0] < r) p.ax[i] += law.force(r - gaps[0], vx) * im;
            if (sides[1] && gaps[1] < r) p.ax[i] -= law.force(r - gaps[1], -vx) * im;
            if (sides[2] && gaps[2] < r) p.ay[i] += law.force(r - gaps[2], vy) * im;
            if (sides[3] && gaps[3] < r) p.ay[i] -= law.force(r - gaps[3], -vy) * im;
            for (int k = 0; k < 4; ++k)
                if (sides[k]) best = std::max(best, r - gaps[k]);
        };
        if (!m_has_grid) {
            const std::size_t n = m_store.size();
            phaseExecutor().parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
                const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
                Real best = Real(0);
                for (std::size_t i = begin; i < end; ++i) wall(i, best);
                deepest[chunk] = {static_cast<double>(best), 0, 0, chunk};
            });
            return;
        }
        // With a grid, only disks in the outer ring of cells can touch a wall (cell >= 2·r_max):
        // visit those cells, stripe by stripe. Each disk is written by one task only.
        const int nu = m_grid.nu(), nv = m_grid.nv();
        const std::uint32_t* start = m_grid.cellStart();
        const std::uint32_t* items = m_grid.items();
        phaseExecutor().parallelFor(m_grid.stripeCount(), [&](int s) {
            Real best = Real(0);
            for (int cu = m_grid.stripeColumnBegin(s); cu < m_grid.stripeColumnBegin(s + 1); ++cu) {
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
            deepest[s] = {static_cast<double>(best), 0, 0, s};
        });
    }

    void drag() {
        auto& p = m_store;
        const Real rate = static_cast<Real>(m_scene.drag.coefficient / m_dt);
        if (m_form == Form::Displacement)
            return perParticle([&](std::size_t i) {
                p.ax[i] -= rate * p.dx[i];
                p.ay[i] -= rate * p.dy[i];
            });
        const DashpotSource v = dashpotSource();
        const Real c = static_cast<Real>(m_scene.drag.coefficient);
        perParticle([&](std::size_t i) {
            p.ax[i] -= c * v.x[i] * v.scale;
            p.ay[i] -= c * v.y[i] * v.scale;
        });
    }

    /// [relax] (H2): overdamped steps on the contact and wall springs alone, x += s with
    /// s = F/(2·(6k + k_wall)) (half the gradient-descent limit: the Hessian's largest eigenvalue is
    /// at most 2·Σk of a disk's contacts, six in a dense packing), capped at max_speed·dt; no
    /// velocities, gravity, drag or attractor. Runs before the start-up, so step 0 begins from the
    /// relaxed positions with the spawned velocities.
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
        const double k_sum = 6.0 * (m_scene.contacts.enabled ? m_scene.contacts.stiffness : 0.0) +
                             (m_scene.walls.enabled ? m_scene.walls.stiffness : 0.0);
        const Real step_per_force = static_cast<Real>(1.0 / (2.0 * k_sum));
        const Real cap = static_cast<Real>(m_relax.speed_cap * m_dt);
        const Real cap2 = cap * cap;
        const double W = m_scene.world_size[0], H = m_scene.world_size[1];
        m_relaxing = true;
        for (std::size_t i = 0; i < n; ++i) setVelocityState(i, 0.0, 0.0);
        auto forces = [&](bool reorder) -> double {
            for (Stage stage : m_pipeline) {
                if (stage == Stage::Grid) {
                    m_grid.build(m_store.x.data(), m_store.y.data(), n, phaseExecutor());
                    if (reorder) reorderByCell();
                } else if (stage == Stage::Contacts) {
                    contacts();
                } else if (stage == Stage::Walls) {
                    walls();
                }
            }
            double deepest = 0.0;
            for (auto* v : {&m_stripe_overlap, &m_wall_overlap})
                for (auto& o : *v) {
                    deepest = std::max(deepest, o.delta);
                    o = {};
                }
            return deepest;
        };
        double deepest = forces(true);
        m_relax.initial_max_overlap = deepest;
        std::int64_t k = 0;
        for (; k < r.max_steps && deepest > m_relax.target_overlap; ++k) {
            auto& p = m_store;
            perParticle([&](std::size_t i) {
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
        m_relaxing = false;
        m_relax.steps = k;
        m_relax.final_max_overlap = deepest;
        m_relax.converged = deepest <= m_relax.target_overlap;
    }

    std::array<double, 2> attractorPosition(double t) const {
        const auto& path = m_scene.attractor.path;
        if (t <= path.front()[0]) return {path.front()[1], path.front()[2]};
        for (std::size_t k = 1; k < path.size(); ++k) {
            if (t <= path[k][0]) {
                const double u = (t - path[k - 1][0]) / (path[k][0] - path[k - 1][0]);
                return {path[k - 1][1] + u * (path[k][1] - path[k - 1][1]), path[k - 1][2] + u * (path[k][2] - path[k - 1][2])};
            }
        }
        return {path.back()[1], path.back()[2]};
    }

    void attractor() {
        auto& p = m_store;
        const auto target = attractorPosition(time());
        const Pos px = static_cast<Pos>(target[0]), py = static_cast<Pos>(target[1]);
        const Real r2 = static_cast<Real>(m_scene.attractor.radius * m_scene.attractor.radius);
        const Real strength = static_cast<Real>(m_scene.attractor.strength);
        perParticle([&](std::size_t i) {
            const Real rx = static_cast<Real>(px - p.x[i]), ry = static_cast<Real>(py - p.y[i]);
            if (rx * rx + ry * ry < r2) {
                p.ax[i] += strength * rx;
                p.ay[i] += strength * ry;
            }
        });
    }

    /// The executor of the step's phases: the profiler when options.profile, else the executor.
    Executor& phaseExecutor() { return *m_phase_executor; }


    Scene m_scene;
    Executor& m_executor;
    std::unique_ptr<TaskProfiler> m_profiler;
    Executor* m_phase_executor = nullptr;
    SimulationOptions m_options;
    TimeStepInfo m_time_step;
    double m_dt = 0.0;
    std::int64_t m_step = 0;
    std::vector<Stage> m_pipeline;
    bool m_has_grid = false;
    bool m_has_accel = false;
    ParticleStore<Real, Pos> m_store;
    HashGrid m_grid;
    std::vector<Real> m_alt_real;
    std::vector<Pos> m_alt_pos; // mixed only: the positions' reorder buffer
    std::vector<std::uint32_t> m_alt_index;
    std::vector<char> m_chunk_ok; // per-task condition records, checked after the phase
    PhaseTimes m_times;
    Form m_form = Form::Displacement;
    // dx, dy hold d = x − x_prev (displacement, extrapolated), x_prev (absolute) or v (the others).
    // The absolute and extrapolated forms keep the dashpot's velocity apart, in displacement units.
    std::vector<Real> m_vx, m_vy;
    std::vector<Real> m_pax, m_pay;   // extrapolated: a_prev + g
    double m_time0 = 0.0;             // time at the last setDt() (0 before any)
    std::int64_t m_step0 = 0;
    std::vector<PairOverlap> m_stripe_overlap, m_wall_overlap;
    double m_overlap_threshold = 0.0; // contacts.overlap_warning × R_min
    double m_overlap_seen = 0.0, m_overlap_warned = 0.0;
    std::int64_t m_overlap_seen_step = 0, m_overlap_steps_over = 0;
    std::vector<std::string> m_runtime_warnings;
    bool m_relaxing = false;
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
