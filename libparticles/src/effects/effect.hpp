#pragma once
// Effect: one scene table that adds force, as one stage of the step (docs/design.md, "Pipeline").
//
// The pipeline (core/pipeline.hpp) holds only the effects the scene names, in a fixed order, and
// calls each once per step: virtual dispatch once per stage per step, never per disk or pair. An
// effect's kernels are written for one task at a time (a chunk of slots, or a stripe of grid
// cells) and run through the executor the context gives; none loops over "the whole world" on
// its own, and every global sum (energies, counts, deepest overlap) goes through
// sumOverTasks(), the one reduction, in task order. Ownership today: a chunk task writes only
// its own slots; a stripe task writes its stripe and the first column of the next (the
// two-colour rule of grid/stripe_scheduler.hpp). Between rebuilds of the neighbour list the grid
// is the one of the last rebuild: a disk has moved less than skin/2 since, which keeps the walls'
// boundary cells a superset of the disks that can touch a wall. A domain decomposition (docs/design.md, "Scale
// beyond one machine") adds ghost copies of the neighbours and keeps these kernels.
//
// Why virtual functions and not a compile-time list: the set of effects is the scene's, known at
// run time, and one indirect call per stage per step is free against a stage's work, while a
// type list over every combination of effects would multiply the engine's instantiations.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/particle_store.hpp"
#include "grid/hash_grid.hpp"
#include "grid/neighbour_list.hpp"
#include "particles/executor.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

/// Where dashpots and drag read a disk's velocity: an array pair in displacement units (scale
/// 1/dt) or in velocity units (scale 1), chosen by the state form (physics/state_form.hpp).
template <class Real>
struct VelocitySource {
    Real* x;
    Real* y;
    Real scale;
    /// The arrays are the state's own d = x − x_prev (position Verlet's displacement form): drag
    /// then folds 1/dt into its rate, c/dt·d, as it always has (bit-for-bit defaults).
    bool is_displacement;
    /// The velocity over the last step, (x_n − x_{n−1})/dt: what a friction slip accumulates, so
    /// that a tangential spring holds the displacement the contact went through and gives back
    /// the work it took (energy to the integrator's order). The same arrays and scale as x, y,
    /// scale, except under the extrapolated dashpot velocity.
    Real* step_x;
    Real* step_y;
    Real step_scale;
};

/// The deepest overlap one task saw in the last pass (delta 0: none), for the overlap monitor.
struct TaskOverlap {
    double delta = 0.0;
    int task = -1;
};

/// The deepest of the per-task records (the first task wins a tie), clearing them for the next pass.
inline TaskOverlap takeDeepestOf(std::vector<TaskOverlap>& per_task) {
    TaskOverlap deepest;
    for (auto& o : per_task) {
        if (o.delta > deepest.delta) deepest = o;
        o = {};
    }
    return deepest;
}

/// One task's share of the observables; sumOverTasks() adds them in task order.
struct EnergySums {
    double kinetic = 0.0;     ///< (unit: J)
    double potential = 0.0;   ///< (unit: J)
    double max_overlap = 0.0; ///< (unit: m)
    std::int64_t contacts = 0;

    void add(const EnergySums& o) {
        kinetic += o.kinetic;
        potential += o.potential;
        max_overlap = o.max_overlap > max_overlap ? o.max_overlap : max_overlap;
        contacts += o.contacts;
    }
};

/// The one global reduction: task_sum(t) for t in [0, tasks) in parallel, added in task order, so
/// the result is the same for any executor.
template <class TaskSum>
EnergySums sumOverTasks(Executor& executor, int tasks, TaskSum&& task_sum) {
    std::vector<EnergySums> partial(static_cast<std::size_t>(tasks > 0 ? tasks : 0));
    executor.parallelFor(tasks, [&](int t) { partial[static_cast<std::size_t>(t)] = task_sum(t); });
    EnergySums total;
    for (const auto& p : partial) total.add(p);
    return total;
}

/// Runs body(i) for every slot, in fixed chunks of kChunkSize (task boundaries follow n only).
template <class Body>
void forEachSlot(Executor& executor, std::size_t n, Body&& body) {
    executor.parallelFor(std::max(1, chunkCount(n)), [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        for (std::size_t i = begin; i < end; ++i) body(i);
    });
}

/// What a stage sees: the state, the grid (null without contacts), the executor of this stage
/// (the profiler's when profiling), the dashpots' velocity source, the step's dt and time.
template <class Real, class Pos>
struct EffectContext {
    ParticleStore<Real, Pos>& store;
    const HashGrid* grid;
    Executor& executor;
    VelocitySource<Real> velocity;
    double dt;
    double time;
    /// The impulse response changed the velocity source in place: the state form folds it back
    /// into the state (the absolute form's x_prev). Empty when there is nothing to fold.
    std::function<void()> velocity_changed;
    /// The contacts' Verlet list (grid/neighbour_list.hpp), current for these positions; null
    /// when the contacts walk the grid itself (contacts.neighbour_list = false, impulse response).
    const NeighbourList* neighbours = nullptr;
    /// This force evaluation ends a step of the run: contact histories (the tangential slip)
    /// advance. False for the start, relaxation and a state edit, which evaluate the forces of a
    /// state without time passing (LAMMPS's setup, shearupdate = 0).
    bool advances = false;
};

/// What observables and diagnostics see: the same, read-only.
template <class Real, class Pos>
struct ObserveContext {
    const ParticleStore<Real, Pos>& store;
    const HashGrid* grid;
    Executor& executor;
    const NeighbourList* neighbours = nullptr; ///< as EffectContext::neighbours
};

template <class Real, class Pos>
class Effect {
public:
    virtual ~Effect() = default;

    /// The stage's name in phase timings, profiles and `info` ("contacts", "walls", …).
    virtual const char* name() const = 0;
    /// `info`'s pipeline line after the name column.
    virtual std::string describe(const HashGrid* grid) const = 0;
    /// Adds this effect's accelerations to store.ax, ay: one stage of the step.
    virtual void apply(EffectContext<Real, Pos>& ctx) = 0;

    /// Potential energy, deepest overlap and contact count of the current state.
    virtual EnergySums energy(const ObserveContext<Real, Pos>&) const { return {}; }

    /// The stiffness a disk feels from this effect in [relax]'s step bound (docs/numerics.md
    /// H2): contacts 6k (six neighbours in a dense packing), a wall k; 0 = not relaxed.
    virtual double relaxStiffness() const { return 0.0; }

    /// Memory the effect holds for its passes (unit: bytes), for Simulation::memoryBytes().
    virtual std::size_t bytes() const { return 0; }

    /// The deepest overlap of the last apply() and the task that saw it; resets the record.
    virtual TaskOverlap takeDeepest() { return {}; }
    /// Names what overlaps in o for the warning: "particles 3 and 7", "particle 3 and a wall".
    virtual std::string whoOverlaps(const ObserveContext<Real, Pos>&, const TaskOverlap&) const { return {}; }

    // --- state kept per listed pair (the tangential slip), carried across list rebuilds
    /// The neighbour list is about to be rebuilt, or the slots to change (a removal): keep the
    /// per-pair state by particle ids. A second call before takePairState() keeps the first.
    virtual void holdPairState(const ObserveContext<Real, Pos>&) {}
    /// The list was rebuilt: put the held state onto its pairs (zero for the pairs not held).
    virtual void takePairState(const ObserveContext<Real, Pos>&) {}
    /// The per-pair state of the current list, by particle ids, into a checkpoint.
    virtual void savePairState(const ObserveContext<Real, Pos>&, Checkpoint&) const {}
    /// A checkpoint's per-pair state, held for the takePairState() after the restore's rebuild.
    virtual void loadPairState(const Checkpoint&) {}
};

} // namespace particles::detail
