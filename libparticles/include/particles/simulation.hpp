#pragma once
/// The simulation facade: a Scene built into a World (structure of arrays) and a Pipeline of only
/// the effects the scene names, stepped on an Executor.
///
/// Observers (H5MD writer, renderer, metrics) read the state through snapshot() and checkpoint():
/// copies in double precision, so they never depend on the engine's storage precision or order.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "particles/executor.hpp"
#include "particles/scene.hpp"

namespace particles {

/// Whole-system observables at one step (docs/design.md, /observables).
struct Observables {
    double kinetic_energy = 0.0;   ///< Σ ½ m v² with the step-centred velocity (unit: J)
    double potential_energy = 0.0; ///< springs of contacts and walls, and gravity (unit: J)
    double total_energy = 0.0;     ///< kinetic + potential (unit: J)
    double max_overlap = 0.0;      ///< largest δ over contacts and walls (unit: m)
    std::int64_t contact_count = 0; ///< disk-disk pairs in contact
    std::int64_t outflow = 0;       ///< disks removed so far through open sides (world.open)
};

/// One frame in particle-id order (ids 0…N−1), double precision.
struct Snapshot {
    std::int64_t step = 0;        ///< the step of this frame
    double time = 0.0;            ///< simulated time (unit: s)
    std::vector<double> position; ///< N × 2, interleaved x, y
    std::vector<double> velocity; ///< N × 2; v_n = (x_n − x_{n−1})/dt + a_n·dt/2
    /// With open sides (world.open) only: 1 for the disks still in the world, 0 for those that
    /// left (their position and velocity are NaN). Empty otherwise: every disk is present.
    std::vector<std::uint8_t> present;
    /// With friction only (contacts.friction or walls.friction > 0): N step-centred angular
    /// velocities ω_n = ω_{n−1/2} + α_n·dt/2 (unit: rad/s, counter-clockwise positive; NaN for
    /// a disk that left). Empty otherwise.
    std::vector<double> angular_velocity;
    Observables observables;      ///< of this step
};

/// FNV-1a (64 bits) over the raw bytes of the snapshot's positions, then its velocities (then
/// its angular velocities, with friction): the
/// "state hash" that `particles run` prints and that perf/hash_matrix.sh compares. Equal hashes
/// mean bitwise-equal states on the same platform.
PARTICLES_API std::uint64_t stateHash(const Snapshot& snapshot);

/// Per-particle constants in id order.
struct ParticleConstants {
    std::vector<double> radius; ///< (unit: m)
    std::vector<double> mass;   ///< (unit: kg)
};

/// What the overlap monitor (docs/numerics.md H5) has recorded since step 0: carried by a
/// checkpoint so that a resumed run reports the deepest overlap of the whole run and raises only
/// the warnings the uninterrupted run would have raised. All zero: nothing recorded (a fresh run,
/// or a trajectory file written before the record was stored).
struct OverlapHistory {
    double deepest = 0.0;          ///< the deepest overlap seen (unit: m)
    std::int64_t deepest_step = 0; ///< the step it was seen at
    double warned = 0.0;           ///< the overlap of the last warning (unit: m); the next warns above twice it
    std::int64_t steps_over = 0;   ///< steps whose deepest overlap was above the warning threshold
};

/// The exact engine state, in memory order, enough to continue bit for bit. Values are stored as
/// double: every float32 value is exactly representable.
struct Checkpoint {
    std::int64_t step = 0;   ///< the step of this state
    double time = 0.0;       ///< simulated time (unit: s)
    double dt = 0.0;         ///< the time step the state was made with (unit: s)
    int precision_bits = 32; ///< 32 float32, 64 float64, 3264 mixed (float64 x, y; float32 the rest)
    /// The disks the run started with (ids 0…total−1); 0 means id.size(). The arrays hold the
    /// disks present, fewer than total after some left through an open side (world.open).
    std::int64_t total = 0;
    std::vector<std::int64_t> id; ///< the particle id of each slot (memory order)
    std::vector<double> x;        ///< position x per slot (unit: m)
    std::vector<double> y;        ///< position y per slot (unit: m)
    std::vector<double> dx;       ///< displacement x − x_prev per slot (unit: m)
    std::vector<double> dy;       ///< displacement y − y_prev per slot (unit: m)
    std::vector<double> ax;       ///< acceleration x per slot (unit: m/s²)
    std::vector<double> ay;       ///< acceleration y per slot (unit: m/s²)
    std::vector<double> radius;   ///< per slot (unit: m)
    std::vector<double> inv_mass; ///< 1/m per slot (unit: 1/kg)
    /// The extrapolated dashpot velocity only (dashpotExtrapolates(), the default): per slot the
    /// displacement its dashpots see next, d + ½·dt²·(a_prev + g) (unit: m); empty otherwise.
    std::vector<double> dashpot_dx;
    std::vector<double> dashpot_dy; ///< the same along y (unit: m)
    /// The overlap monitor's record up to this step; restore() continues from it.
    OverlapHistory overlap;
    /// The neighbour list's schedule: the bound on the disks' drift since its last build (unit:
    /// m), and the step of the last reorder by cell. A restored run then rebuilds and reorders on
    /// the steps the run that wrote it would have: the same slot order, the same bits of each sum.
    double list_drift = 0.0;
    std::int64_t list_last_reorder = -1; ///< -1: not recorded (a file of an earlier version)
    /// With friction only (empty otherwise): the angular velocity ω per slot (unit: rad/s).
    std::vector<double> omega;
    /// With friction only: the torque of the last force evaluation per slot (unit: N·m).
    std::vector<double> torque;
    /// walls.friction only: the tangential slip against the left, right, bottom and top wall,
    /// four per slot (unit: m).
    std::vector<double> wall_slip;
    /// Segment walls with friction only: the segments (index + 1; 0 = none) each slot holds a
    /// slip against, four per slot, and those slips (unit: m).
    std::vector<double> segment_key;
    std::vector<double> segment_slip; ///< the slip against segment_key's segment, four per slot (unit: m)
    /// contacts.friction only: the tangential slip of each disk pair in contact, keyed by the
    /// two particle ids (contact_a < contact_b) (unit: m); pairs of zero slip are left out.
    std::vector<std::int64_t> contact_a;
    std::vector<std::int64_t> contact_b; ///< the partner of contact_a[k], of the higher id
    std::vector<double> contact_slip; ///< the slip of pair (contact_a[k], contact_b[k]) (unit: m)
    /// contacts.rolling_friction only (empty otherwise): the rolling displacement ξ_r of pair
    /// (contact_a[k], contact_b[k]) (unit: m); the pairs are then those of a non-zero slip or ξ_r.
    std::vector<double> contact_roll;
    /// walls.rolling_friction only: ξ_r against each wall, four per slot as wall_slip (unit: m).
    std::vector<double> wall_roll;
    /// A segment wall with rolling_friction only: ξ_r against segment_key's segment, four per slot (unit: m).
    std::vector<double> segment_roll;
};

/// What the relaxation phase ([relax], docs/numerics.md H2) did before step 0.
struct PARTICLES_API RelaxReport {
    bool ran = false;                 ///< the scene has [relax]
    bool converged = false;           ///< the target was reached within max_steps
    std::int64_t steps = 0;           ///< relaxation steps taken
    double initial_max_overlap = 0.0; ///< (unit: m) largest overlap over contacts and walls at spawn
    double final_max_overlap = 0.0;   ///< (unit: m) after relaxation
    double target_overlap = 0.0;      ///< (unit: m) max_overlap × R_min
    double speed_cap = 0.0;           ///< (unit: m/s) displacement cap per step / dt
    std::string summary() const;      ///< one line for the run summary
};

/// What a file spawn needs from a trajectory's last frame (read by particles::h5md, which the core
/// does not link: the application passes a loader in).
struct LoadedFrame {
    std::vector<double> position;  ///< N × 2
    std::vector<double> velocity;  ///< N × 2, or empty
    std::vector<double> radius;    ///< N, or empty (then the group's radius)
    std::vector<double> mass;      ///< N, or empty (then density · π r²)
};
/// Reads the last frame of an H5MD file (readLastFrame() of particles::h5md).
using FrameLoader = std::function<LoadedFrame(const std::string& path, FrameFileFormat format)>;

/// Seconds spent per stage of the step (LAMMPS-style breakdown), keyed by the pipeline's stage
/// names: "integrate" (the update, gravity folded in, and the NaN/escape check), "grid" (cell
/// assignment, counting sort, reordering; with contacts only), then one entry per effect in
/// pipeline order ("contacts", "walls", "drag", "attractor", …). A new effect appears here by its
/// name without any change to this struct.
struct PhaseTimes {
    /// One stage: its name and its seconds.
    struct Phase {
        std::string name;      ///< "integrate", "grid", "contacts", …
        double seconds = 0.0;  ///< wall time summed over the steps (unit: s)
    };
    std::vector<Phase> phases; ///< in step order
    double output = 0.0;       ///< filled by the caller (writer, renderer)
    double total = 0.0;        ///< wall time of advance() calls

    /// Seconds of the named stage; 0 when the pipeline has no such stage.
    double seconds(std::string_view name) const {
        for (const auto& p : phases)
            if (p.name == name) return p.seconds;
        return 0.0;
    }
    /// Σ over the stages (output not included).
    double sum() const {
        double s = 0.0;
        for (const auto& p : phases) s += p.seconds;
        return s;
    }
};

/// Time-step analysis (docs/numerics.md §1).
struct TimeStepInfo {
    double dt = 0.0;                 ///< the step in use
    bool dt_auto = true;             ///< dt chosen by the engine (time.dt = "auto")
    double contact_time = 0.0;       ///< t_c of the stiffest, lightest contact (0: no contacts)
    double steps_per_contact = 0.0;  ///< t_c / dt
    double dt_critical = 0.0;        ///< linear stability limit of a dense pile with damping
    double dt_ceiling = 0.0;         ///< 0.3 · dt_critical, the most "auto" ever picks
    double mass_min = 0.0;           ///< the lightest disk (unit: kg)
    double radius_max = 0.0;         ///< the largest radius (unit: m)
    double radius_min = 0.0;         ///< the smallest radius (unit: m)
    /// Impact speed at which the stiffest, lightest contact overlaps by 1 % of the smallest radius
    /// (δ_max ≈ v/ω0, docs/numerics.md H5): 0.01·R_min·ω0. 0 without contacts or walls.
    double design_speed = 0.0;
    /// The same for contacts.overlap_warning × R_min: faster impacts raise the overlap warning.
    double warning_speed = 0.0;
    std::string governing;           ///< which contact sets t_c ("disk pair" or "wall")
};

/// One parallel run site of the execution profile: the k-th executor run of a phase within a step
/// (the grid phase runs three times per step, plus nine reorder runs every `reorder_every` steps;
/// contacts runs twice, index 0 the even colour and index 1 the odd). Times are summed over
/// every run of the site since the last resetPhaseTimes().
struct TaskRunProfile {
    std::string phase;                   ///< "integrate", "grid", "contacts", "walls", "drag", "attractor"
    int index = 0;                       ///< which run of the phase within one step, in order
    std::int64_t runs = 0;               ///< times this site ran
    std::vector<double> task_seconds;    ///< per task index: work of that task (unit: s); for contacts task t
                                         ///< is stripe 2t + index, for walls and grid run 2 task s is stripe s
    std::vector<double> task_min_seconds; ///< per task index: its shortest run (robust to preemption)
    std::vector<double> thread_seconds;  ///< per thread slot (ExecutionProfile): work that thread did here
    double wall_seconds = 0.0;           ///< run() called → run() returned (unit: s)
    double span_seconds = 0.0;           ///< run() called → the last task's end
    double busiest_seconds = 0.0;        ///< Σ over runs of the busiest thread's work in that run
    double bookkeeping_seconds = 0.0;    ///< the profiler's own aggregation after each run (inside the phase time)
};

/// Opt-in execution profile (SimulationOptions::profile). Every task of every parallel phase is
/// timed with steady_clock; scratch is indexed by task (stripe or chunk), never by thread, and the
/// thread that ran each task is mapped to a slot only after the run, on the calling thread. The
/// physics is untouched: results stay bitwise identical with the profile on or off.
struct PARTICLES_API ExecutionProfile {
    std::int64_t steps = 0;              ///< steps profiled
    int concurrency = 0;                 ///< executor.concurrency(): the threads it was made with
    int threads_seen = 0;                ///< distinct threads that ran at least one task
    std::vector<TaskRunProfile> sites;   ///< in first-run order

    /// Work per stripe of the contact loop summed over both colours, indexed by stripe (empty
    /// without contacts).
    std::vector<double> stripeSeconds() const;
};

/// The grain `particles` runs with (--grain): measured on the 2-core VM, one thread is as fast
/// as two at about 4,000 disks and faster below (docs/performance.md, "Small scenes").
inline constexpr std::size_t kParallelGrain = 4096;

/// How Simulation::create() builds and runs the engine (not physics: results are the same).
struct SimulationOptions {
    bool force_dt = false;           ///< accept a dt above the stable limit (with a warning)
    /// Time every task of every phase (executionProfile()). Off: the hot path is unchanged (one
    /// branch per phase).
    bool profile = false;
    int reorder_every = 16;          ///< steps between reordering the arrays by cell
    /// A scene of fewer disks than this runs every phase on the calling thread, whatever the
    /// executor: below a few thousand disks the threads' hand-offs cost more than they give
    /// (docs/performance.md, "Small scenes"). Results are the same either way, bit for bit.
    /// 0: always the executor (the library's default; `particles` uses kParallelGrain).
    std::size_t parallel_grain = 0;
    FrameLoader frame_loader;        ///< needed only by scenes with spawn = "file"
    /// Build from this state instead of spawning (resume): particles, masses and dt come from it;
    /// call restore() with the same checkpoint afterwards.
    const Checkpoint* resume_from = nullptr;
};

/// The engine: create() it from a Scene and an Executor, advance() it, read it through
/// snapshot() / observables() / checkpoint(). An observer at a cadence (a writer, a renderer) is
/// the caller's loop: advance(K), read, repeat (as `particles run` does every output.every steps).
class PARTICLES_API Simulation {
public:
    virtual ~Simulation() = default;

    /// Builds the world and pipeline. Throws ConfigError (bad spawn, dt above the stable limit
    /// without force_dt, …). `warnings` collects what the caller should print.
    static std::unique_ptr<Simulation> create(const Scene& scene, Executor& executor,
                                              const SimulationOptions& options,
                                              std::vector<std::string>* warnings = nullptr);

    /// Changes the time step between steps (docs/numerics.md H12, time-corrected Verlet): the state is
    /// rescaled so the step-centred velocity is continuous. Throws ConfigError above the stable
    /// limit unless the simulation was created with force_dt.
    virtual void setDt(double dt) = 0;

    /// Warnings raised while stepping since the last call (an overlap beyond
    /// contacts.overlap_warning × R_min, naming the pair and step), oldest first.
    virtual std::vector<std::string> takeWarnings() = 0;
    /// The largest overlap seen over contacts and walls since step 0 (unit: m), with its step; a
    /// run restored from a checkpoint includes what the checkpoint recorded.
    virtual double maxOverlapSeen() const = 0;
    virtual std::int64_t maxOverlapStep() const = 0;     ///< the step of maxOverlapSeen()
    virtual const RelaxReport& relaxReport() const = 0;  ///< what [relax] did before step 0

    /// Advances `steps` steps. Throws SimulationError naming the particle id, its position, the
    /// step and the likely cause when a value turns non-finite or a disk leaves the world. The
    /// state is then that of the failed step: restore() a checkpoint and advance to the step
    /// before to get the last good state back (what `particles run` does before it exits).
    virtual void advance(std::int64_t steps) = 0;

    virtual std::int64_t step() const = 0;                  ///< steps done since step 0
    virtual double time() const = 0;                        ///< simulated time (unit: s)
    virtual double dt() const = 0;                          ///< the time step (unit: s)
    virtual std::size_t particleCount() const = 0;          ///< the disks
    virtual const Scene& scene() const = 0;                 ///< the scene it was created from
    virtual const TimeStepInfo& timeStepInfo() const = 0;   ///< the time-step analysis

    /// The effects in the pipeline, in execution order, one line each.
    virtual std::vector<std::string> pipeline() const = 0;
    /// Bytes of engine memory per particle and in total (grid included).
    virtual std::size_t memoryBytes() const = 0;

    virtual void snapshot(Snapshot& out) const = 0;         ///< the frame of this step, id order
    virtual Observables observables() const = 0;            ///< the observables of this step
    virtual ParticleConstants constants() const = 0;        ///< radii and masses, id order
    virtual void checkpoint(Checkpoint& out) const = 0;     ///< the exact state, for restore()
    /// Replaces the state, and the overlap monitor's record (warnings not yet taken are dropped),
    /// by a checkpoint of the same scene. Throws ConfigError on a mismatch.
    virtual void restore(const Checkpoint& checkpoint) = 0;

    virtual const PhaseTimes& phaseTimes() const = 0;       ///< seconds per stage since the last reset
    /// Clears phaseTimes() and the execution profile.
    virtual void resetPhaseTimes() = 0;
    /// The execution profile since the last resetPhaseTimes(); empty unless options.profile.
    virtual const ExecutionProfile& executionProfile() const = 0;
    /// The threads the phases run on: the executor's worker count (Executor::concurrency()), or 1
    /// when the scene is below SimulationOptions::parallel_grain.
    virtual int concurrency() const = 0;

    /// Grid layout, for `info` and the scaling tool (0 when the scene has no contacts).
    struct GridInfo {
        int cells_x = 0;              ///< cells along x
        int cells_y = 0;              ///< cells along y
        double cell_size = 0.0;       ///< (unit: m)
        int stripes = 0;              ///< stripes of cell columns (or rows)
        int stripe_width = 0;         ///< cells per stripe across
        char stripe_axis = 'x';       ///< 'x': stripes of columns; 'y': of rows
        bool neighbour_list = false;  ///< the contacts' pairs come from a Verlet list with a skin
        double skin = 0.0;            ///< the list's margin beyond contact (unit: m)
        std::int64_t rebuilds = 0;    ///< list builds since the engine was made (the first included)
        std::size_t list_entries = 0; ///< entries of the current list (twice its candidate pairs)
    };
    virtual GridInfo gridInfo() const = 0; ///< the grid of the contact search

    /// Read-only pointers to the engine's own arrays, in memory order (slot i holds particle
    /// id[i]; the order changes as the engine reorders by grid cell), for a caller that must not
    /// copy a large state (the Python module's view). Valid until the next advance(), restore(),
    /// setDt(), setPositions() or setVelocities(): any of them may move or reorder the arrays.
    struct StateView {
        std::size_t count = 0;               ///< slots: the disks present
        const std::uint32_t* id = nullptr;   ///< the particle id of each slot
        int position_bits = 64;              ///< 64: x and y are double; 32: float
        const void* x = nullptr;             ///< position x per slot (unit: m)
        const void* y = nullptr;             ///< position y per slot (unit: m)
        int value_bits = 64;                 ///< 64: the arrays below are double; 32: float
        /// The state form's second component per slot (numerics.state and numerics.integrator:
        /// the displacement x − x_prev by default; see Checkpoint::dx).
        const void* dx = nullptr;
        const void* dy = nullptr;            ///< see dx
        const void* radius = nullptr;        ///< per slot (unit: m)
        const void* inv_mass = nullptr;      ///< 1/m per slot (unit: 1/kg)
    };
    /// The view of this step's arrays (see StateView).
    virtual StateView stateView() const = 0;

    /// Replaces every present disk's position (N × 2, id order, N the disks the run started with;
    /// rows of disks that left through an open side are ignored), keeping the velocities; the
    /// forces are then recomputed for the new positions. Throws ConfigError naming the particle
    /// for a wrong size, a non-finite value or a position outside the world, before anything
    /// changes.
    virtual void setPositions(const std::vector<double>& position) = 0;
    /// Replaces every present disk's step-centred velocity (as Snapshot::velocity, N × 2, id
    /// order), then recomputes the forces (the dashpots see the new velocities). Throws
    /// ConfigError naming the particle for a wrong size or a non-finite value, before anything
    /// changes.
    virtual void setVelocities(const std::vector<double>& velocity) = 0;
};

/// The smallest cell side of the contact grid the engine builds for disks of largest radius
/// radius_max (unit: m): 2·radius_max, plus the neighbour list's skin (and a hair, against the
/// rounding of x / cell) when the scene's contacts use the list. The renderer's grid overlay
/// draws the same cells.
PARTICLES_API double gridCellRange(const Scene& scene, double radius_max);

/// Estimates engine memory for a scene before building it (for `info` and a refusal to start a
/// run that cannot fit).
PARTICLES_API std::size_t estimateMemoryBytes(const Scene& scene);

} // namespace particles
