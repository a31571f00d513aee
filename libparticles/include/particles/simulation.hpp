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
#include <vector>

#include "particles/executor.hpp"
#include "particles/scene.hpp"

namespace particles {

/// Whole-system observables at one step (DESIGN.md, /observables).
struct Observables {
    double kinetic_energy = 0.0;   ///< Σ ½ m v² with the step-centred velocity (unit: J)
    double potential_energy = 0.0; ///< springs of contacts and walls, and gravity (unit: J)
    double total_energy = 0.0;
    double max_overlap = 0.0;      ///< largest δ over contacts and walls (unit: m)
    std::int64_t contact_count = 0; ///< disk-disk pairs in contact
};

/// One frame in particle-id order (ids 0…N−1), double precision.
struct Snapshot {
    std::int64_t step = 0;
    double time = 0.0;
    std::vector<double> position; ///< N × 2, interleaved x, y
    std::vector<double> velocity; ///< N × 2; v_n = (x_n − x_{n−1})/dt + a_n·dt/2
    Observables observables;
};

/// Per-particle constants in id order.
struct ParticleConstants {
    std::vector<double> radius;
    std::vector<double> mass;
};

/// The exact engine state, in memory order, enough to continue bit for bit. Values are stored as
/// double: every float32 value is exactly representable.
struct Checkpoint {
    std::int64_t step = 0;
    double time = 0.0;
    double dt = 0.0;
    int precision_bits = 32;
    std::vector<std::int64_t> id;
    std::vector<double> x, y, dx, dy, ax, ay, radius, inv_mass;
};

/// What a file spawn needs from a trajectory's last frame (read by particles::h5md, which the core
/// does not link: the application passes a loader in).
struct LoadedFrame {
    std::vector<double> position;  ///< N × 2
    std::vector<double> velocity;  ///< N × 2, or empty
    std::vector<double> radius;    ///< N, or empty (then the group's radius)
    std::vector<double> mass;      ///< N, or empty (then density · π r²)
};
using FrameLoader = std::function<LoadedFrame(const std::string& path)>;

/// Seconds spent per phase (LAMMPS-style breakdown).
struct PhaseTimes {
    double grid = 0.0;       ///< cell assignment, counting sort, reordering
    double contacts = 0.0;   ///< disk-disk pair loop (both colours)
    double walls = 0.0;
    double integrate = 0.0;  ///< position Verlet update and the NaN/escape check
    double effects = 0.0;    ///< gravity is folded into integrate; drag, attractor, threshold
    double output = 0.0;     ///< filled by the caller (writer, renderer)
    double total = 0.0;      ///< wall time of advance() calls
};

/// Time-step analysis (NUMERICS.md §1).
struct TimeStepInfo {
    double dt = 0.0;                 ///< the step in use
    bool dt_auto = true;
    double contact_time = 0.0;       ///< t_c of the stiffest, lightest contact (0: no contacts)
    double steps_per_contact = 0.0;  ///< t_c / dt
    double dt_critical = 0.0;        ///< linear stability limit of a dense pile with damping
    double dt_ceiling = 0.0;         ///< 0.3 · dt_critical, the most "auto" ever picks
    double mass_min = 0.0;
    double radius_max = 0.0;
    std::string governing;           ///< which contact sets t_c ("disk pair" or "wall")
};

struct SimulationOptions {
    bool force_dt = false;           ///< accept a dt above the stable limit (with a warning)
    int reorder_every = 16;          ///< steps between reordering the arrays by cell
    FrameLoader frame_loader;        ///< needed only by scenes with spawn = "file"
    /// Build from this state instead of spawning (resume): particles, masses and dt come from it;
    /// call restore() with the same checkpoint afterwards.
    const Checkpoint* resume_from = nullptr;
};

class Simulation {
public:
    virtual ~Simulation() = default;

    /// Builds the world and pipeline. Throws ConfigError (bad spawn, dt above the stable limit
    /// without force_dt, …). `warnings` collects what the caller should print.
    static std::unique_ptr<Simulation> create(const Scene& scene, Executor& executor,
                                              const SimulationOptions& options,
                                              std::vector<std::string>* warnings = nullptr);

    /// Advances `steps` steps. Throws SimulationError naming the particle id, its position, the
    /// step and the likely cause when a value turns non-finite or a disk leaves the world. The
    /// state is then that of the failed step: restore() a checkpoint and advance to the step
    /// before to get the last good state back (what `particles run` does before it exits).
    virtual void advance(std::int64_t steps) = 0;

    virtual std::int64_t step() const = 0;
    virtual double time() const = 0;
    virtual double dt() const = 0;
    virtual std::size_t particleCount() const = 0;
    virtual const Scene& scene() const = 0;
    virtual const TimeStepInfo& timeStepInfo() const = 0;

    /// The effects in the pipeline, in execution order, one line each.
    virtual std::vector<std::string> pipeline() const = 0;
    /// Bytes of engine memory per particle and in total (grid included).
    virtual std::size_t memoryBytes() const = 0;

    virtual void snapshot(Snapshot& out) const = 0;
    virtual Observables observables() const = 0;
    virtual ParticleConstants constants() const = 0;
    virtual void checkpoint(Checkpoint& out) const = 0;
    /// Replaces the state by a checkpoint of the same scene. Throws ConfigError on a mismatch.
    virtual void restore(const Checkpoint& checkpoint) = 0;

    virtual const PhaseTimes& phaseTimes() const = 0;
    virtual void resetPhaseTimes() = 0;

    /// Grid layout, for `info` and the scaling tool (0 when the scene has no contacts).
    struct GridInfo {
        int cells_x = 0, cells_y = 0;
        double cell_size = 0.0;
        int stripes = 0;
        int stripe_width = 0;
        char stripe_axis = 'x';
    };
    virtual GridInfo gridInfo() const = 0;
};

/// Estimates engine memory for a scene before building it (for `info` and a refusal to start a
/// run that cannot fit).
std::size_t estimateMemoryBytes(const Scene& scene);

} // namespace particles
