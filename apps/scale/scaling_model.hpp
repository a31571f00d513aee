#pragma once
// The arithmetic of `particles scale`, kept apart from the measuring so it can be tested on
// synthetic numbers with known answers (tests/scale/scaling_model_test.cpp).
//
// Data flow:
//   Measurement (one backend × thread count: wall times of the repeats, PhaseTimes, the engine's
//   ExecutionProfile, the cost of an empty parallel run per task count)
//     ── breakdown() ──▶ Breakdown: seconds per step by phase, min/avg/max over threads (LAMMPS style)
//     ── costModel() ──▶ CostModel: per run site, the work of each task per run; serial parts
//   CostModel + BarrierTable ── predict(P) ──▶ Prediction: time per step on P workers
//
// The phase rows follow the stages the run has (PhaseTimes::phases, keyed by the pipeline's stage
// names; phaseRows()): a new effect gets its own row, prediction row and CSV columns by its name.
//
// The prediction model (README, "particles scale"):
//   T(P) = Σ_sites r_s · (L_s(P) + b_s(P)) + Σ_phases serial + other
// where r_s is how often site s runs per step, L_s(P) the makespan of its measured task costs
// dealt to P workers as the backend deals them (scheduleOf): greedy list scheduling in task order
// for tbb (its work stealing approximated) and std::thread, contiguous chunks of ceil(n/(4P))
// tasks dealt greedily for openmp (libparticles/src/exec/openmp.cpp says why), b_s(P) the measured cost
// of an empty parallel run with the same task count on P threads (held at the largest measured P
// not above the core count when P is larger), and the serial parts (the phases' time outside
// parallel runs, and the step's time outside phases) are constant. Memory bandwidth and cache
// effects are not modelled: per-task costs are those measured at the reference thread count.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "particles/scene.hpp"
#include "particles/simulation.hpp"

namespace particles::app::scale {

// ---- scheduling ---------------------------------------------------------------------------

/// Greedy list scheduling in task order: each task, in index order, goes to the worker that is
/// free first (the lowest-numbered one on a tie); returns the time the last worker finishes.
/// Not LPT: the executors take tasks in index order, they do not sort them by cost.
/// workers < 1 counts as 1.
double listScheduleMakespan(const std::vector<double>& task_seconds, int workers);

/// max(Σ c / P, max c): no schedule of these tasks on P workers can finish earlier.
double makespanLowerBound(const std::vector<double>& task_seconds, int workers);

/// libgomp's schedule(static) without a chunk size: n tasks in P contiguous blocks, worker t
/// takes the t-th; the first n mod P blocks hold ⌊n/P⌋ + 1 tasks, the others ⌊n/P⌋. Returns the
/// largest block's sum. workers < 1 counts as 1.
double staticBlockMakespan(const std::vector<double>& task_seconds, int workers);

/// schedule(dynamic, chunk): the tasks cut into contiguous chunks of `chunk` (the last shorter),
/// the chunks dealt by greedy list scheduling in order. chunk < 1 counts as 1.
double dynamicChunkMakespan(const std::vector<double>& task_seconds, int workers, int chunk);

/// The openmp backend's chunk: ceil(n / (4 P)) tasks (libparticles/src/exec/openmp.cpp, whose
/// kChunksPerThread this mirrors). n, P < 1 count as 1.
int openMpChunk(int task_count, int workers);

/// How a backend deals one parallel run's tasks to its workers.
enum class Schedule {
    Greedy,        ///< each task in index order to the worker free first: the threads backend's
                   ///< shared counter exactly, oneTBB's work stealing approximately
    DynamicChunks, ///< schedule(dynamic, openMpChunk(n, P)) (dynamicChunkMakespan): the openmp backend
    StaticBlocks,  ///< schedule(static) (staticBlockMakespan): no backend; the alternative openmp.cpp
                   ///< rejects, kept to show what it would give
};

/// The schedule of a backend by its name: "openmp" → DynamicChunks, any other → Greedy.
Schedule scheduleOf(const std::string& backend);

/// The makespan of the tasks on P workers under `schedule`.
double scheduleMakespan(const std::vector<double>& task_seconds, int workers, Schedule schedule);

/// A few words for the terminal: how `schedule` deals the tasks.
const char* describe(Schedule schedule);

// ---- speedup and efficiency ---------------------------------------------------------------

/// Strong: S = p_ref·T_ref / T_p, E = S / p (p_ref = 1 gives the usual T1/Tp and T1/(p·Tp)).
/// Weak (the work grows with p): E = T_ref / T_p, S = p·E (scaled speedup).
/// Zero when a time is not positive.
double speedup(double t_ref, int p_ref, double t_p, int p, bool weak);
double efficiency(double t_ref, int p_ref, double t_p, int p, bool weak);

// ---- thread lists and weak scaling --------------------------------------------------------

/// "1,2,4" → {1, 2, 4}. Throws ConfigError naming `option` for an empty list, a value that is
/// not a whole number, or one below `min_value`. Keeps the order given, drops repeats.
std::vector<int> parseThreadList(const std::string& text, const std::string& option, int min_value = 1);

/// 1, 2, 4, … up to `cores`, and `cores` itself when it is not a power of two.
std::vector<int> defaultThreadList(int cores);

/// The axis along which --weak grows a scene: the world's longer one (x on a tie), which is the
/// stripe axis, so stripes per colour grow with the factor while the work per stripe stays.
int weakAxis(const Scene& scene);

/// The scene grown for weak scaling: the world's size along weakAxis() and every group's region
/// along it × factor, every group's count × factor (lattice, hex and random spawns: the same
/// density over a world `factor` times larger). Gravity, walls, contacts, drag and the attractor
/// are left as they are. Throws ConfigError for a list or file group, whose disks are given one
/// by one and cannot be grown.
Scene growScene(const Scene& scene, int factor);

// ---- one measurement ----------------------------------------------------------------------

/// Cost of one empty parallel run (run(k, no-op)) per task count k, at one thread count.
using BarrierTable = std::map<int, double>;

struct Measurement {
    std::string backend;
    int threads = 0;                   ///< asked for
    int concurrency = 0;               ///< Executor::concurrency()
    int cores = 0;                     ///< cores available to this process
    int growth = 1;                    ///< weak: the scene's growth factor; strong: 1
    std::size_t particles = 0;
    std::array<double, 2> world_size{};
    Simulation::GridInfo grid;
    std::int64_t steps = 0;            ///< per repeat
    std::vector<double> repeat_seconds;
    int threads_seen = 0;              ///< distinct threads that ran tasks, the most over the repeats
    int median_repeat = 0;             ///< the repeat of median wall time (lower middle for even R)
    PhaseTimes phases;                 ///< of the median repeat
    ExecutionProfile profile;          ///< of the median repeat
    BarrierTable barrier;              ///< at this thread count

    bool oversubscribed() const { return threads > cores; }
    double medianSeconds() const;
    double minSeconds() const;
    double maxSeconds() const;
};

/// One row of the phase table, seconds per step.
struct PhaseRow {
    std::string name;
    double wall = 0.0;                 ///< time the step spends in it
    double min = 0.0, avg = 0.0, max = 0.0; ///< over threads: the work each thread did in it
                                       ///< (colour barrier: the time each thread waited)
};

struct Breakdown {
    /// phaseRows() of the run's stages; their wall times add up to total.
    std::vector<PhaseRow> rows;
    double total = 0.0;                ///< seconds per step
    int stripes_even = 0, stripes_odd = 0;
    double stripe_imbalance_even = 0.0; ///< max / mean work per stripe (1 = even)
    double stripe_imbalance_odd = 0.0;
    /// The same from each stripe's shortest run: a stripe preempted by the OS on a busy machine
    /// inflates the mean-based figure, not this one (when they differ much, the machine was busy).
    double stripe_imbalance_even_min = 0.0;
    double stripe_imbalance_odd_min = 0.0;
    double thread_imbalance = 0.0;     ///< contacts: busiest thread's work / mean over threads
    double work = 0.0;                 ///< Σ of every task's time, all threads (seconds per step): more
                                       ///< than at 1 thread means contention (memory, caches, SMT)
    double serial = 0.0;               ///< time inside phases outside parallel runs
    double bookkeeping = 0.0;          ///< the profiler's own aggregation (included above)

    /// The row of that name, or nullptr when the run has no such row.
    const PhaseRow* row(const std::string& name) const;
};

/// The fixed rows' names (phaseRows()).
inline const std::string kRowGrid = "grid/sort";
inline const std::string kRowContactsEven = "contacts even";
inline const std::string kRowContactsOdd = "contacts odd";
inline const std::string kRowBarrier = "colour barrier";
inline const std::string kRowOutput = "output";
inline const std::string kRowOther = "other";

/// The stages of a run, in step order: PhaseTimes::phases' names, then any phase of the profile's
/// sites they lack (in first-run order), without repeats.
std::vector<std::string> stageNames(const PhaseTimes& times, const ExecutionProfile& profile = {});

/// The rows of the phase table for these stages (stage names as the engine gives them):
///   grid/sort, contacts even, contacts odd, colour barrier — when a stage is "contacts" or "grid";
///   walls — when a stage is "walls" (first, as the force stage it is, before integrate);
///   every other stage by its own name, in step order ("integrate", "drag", "attractor", a new
///   effect's name, …);
///   output, other — always.
/// A stage whose column stem would clash with a fixed row's or a lead column's ("work" → work_ms)
/// gets " stage" appended.
/// The CSV's phase columns are these names with spaces and '/' turned into '_' (csvColumnName).
std::vector<std::string> phaseRows(const std::vector<std::string>& stages);

Breakdown breakdown(const Measurement& m);

/// max / mean of the positive-sum vector (0 when empty or all zero).
double maxOverMean(const std::vector<double>& values);

// ---- prediction ---------------------------------------------------------------------------

struct SiteModel {
    std::string phase;                 ///< as in TaskRunProfile
    int index = 0;
    double runs_per_step = 0.0;
    std::vector<double> task_seconds;  ///< work of each task in one run (mean over runs)
};

struct CostModel {
    /// The reference's stages in step order (stageNames): the prediction's rows are
    /// phaseRows() of these (with any phase of `sites` or `serial` they lack added).
    std::vector<std::string> stages;
    std::vector<SiteModel> sites;
    std::map<std::string, double> serial; ///< stage → seconds per step outside its parallel runs
    double other = 0.0;                ///< seconds per step outside every phase
    double measured = 0.0;             ///< the reference's measured seconds per step (median); for
                                       ///< comparison only: predictions' speedups use the model's own T_ref
    int reference_threads = 1;
    std::string backend;
    std::string task_costs;            ///< "mean" or "shortest" (TaskCosts)
    Schedule schedule = Schedule::Greedy; ///< the backend's (scheduleOf)
};

/// How a task's cost per run is taken from the profile.
enum class TaskCosts {
    Mean,     ///< its mean over the runs: exact on a quiet machine
    Shortest, ///< its shortest run, rescaled so that the site's total stays the measured mean total:
              ///< a task preempted by the OS (a busy machine) no longer looks like a heavy stripe,
              ///< while the work stays what was measured. Assumes the work per task changes little
              ///< over the repeat (true of a settled pile; a scene far from steady state: use Mean).
};

/// From a measured profile (normally the 1-thread run: per-task costs without contention).
CostModel costModel(const Measurement& reference, TaskCosts costs = TaskCosts::Shortest);

struct Prediction {
    int threads = 0;
    double seconds = 0.0;              ///< per step
    double bound = 0.0;                ///< the same with every makespan at its lower bound
    double speedup = 0.0, efficiency = 0.0;
    int barrier_threads = 0;           ///< thread count whose empty-run costs were used
    /// Seconds per step by row, in the order of phase_names (phaseRows of the model's stages,
    /// as Breakdown::rows; colour barrier: b of both colours plus the contacts' serial part;
    /// other: the step outside phases).
    std::vector<std::string> phase_names;
    std::vector<double> phase_seconds;

    /// Seconds per step of the named row; 0 when there is no such row.
    double phase(const std::string& name) const;
};

/// Predicted time on `threads` workers. `barriers` maps measured thread counts to their empty-run
/// tables; the largest measured count ≤ min(threads, cores) is used (the smallest if none is).
/// Weak: every site's task table is repeated `threads` times (the scene grown × threads) and the
/// serial parts scale with it. Speedup and efficiency are against the model's own time at
/// reference_threads (so 1 and 100 % there), not against CostModel::measured: the model misses
/// part of a run's dispatch, and mixing a measured T1 with a predicted Tp showed it as
/// efficiency above 100 %.
Prediction predict(const CostModel& model, int threads, const std::map<int, BarrierTable>& barriers, int cores,
                   bool weak);

/// b(k) from a table: the entry for k, else the nearest measured task count (0 for an empty table).
double barrierCost(const BarrierTable& table, int task_count);

// ---- CSV ----------------------------------------------------------------------------------

struct MachineInfo {
    std::string cpu;
    int cores = 0;                     ///< available to this process (affinity)
    int online = 0;                    ///< online CPUs
    std::string compiler;
    std::string flags;
    std::string tbb;                   ///< runtime version, or empty when not compiled in
    std::string openmp;                ///< runtime library, or empty
    std::string omp_wait_policy;       ///< OMP_WAIT_POLICY as set, or empty
    std::string load_average;          ///< /proc/loadavg's 1-minute value when the measuring began
};

struct CsvContext {
    std::string scene;
    bool weak = false;
    int repeats = 0;
    MachineInfo machine;
};

/// A phase row's column stem: spaces and '/' turned into '_' ("grid/sort" → "grid_sort").
std::string csvColumnName(const std::string& row);

/// The phase rows every CSV has columns for, whatever the scene (0 where a run lacks the row), so
/// that files of different scenes line up: grid/sort, contacts even, contacts odd, colour barrier,
/// walls, integrate, output, other.
const std::vector<std::string>& csvFixedRows();

/// The rows of these measurements' breakdowns beyond csvFixedRows() ("drag", "attractor", a new
/// effect's name, …), in first-seen order: each gets a column group at the end of the header.
std::vector<std::string> csvExtraRows(const std::vector<Measurement>& measurements);

/// The CSV header: the lead columns, `<row>_ms, <row>_min_ms, <row>_avg_ms, <row>_max_ms` for each
/// of csvFixedRows(), the machine columns, then the same four for each of `extra_rows`. Every row
/// written with the same `extra_rows` has these columns in this order.
std::vector<std::string> csvColumns(const std::vector<std::string>& extra_rows = {});
/// A measured row; `ref` is the same backend's reference measurement (speedup, efficiency).
std::vector<std::string> csvMeasuredRow(const CsvContext& context, const Measurement& m, const Measurement& ref,
                                        const std::vector<std::string>& extra_rows = {});
/// A predicted row (measured-only columns empty).
std::vector<std::string> csvPredictedRow(const CsvContext& context, const CostModel& model, const Prediction& p,
                                         std::size_t particles, const Simulation::GridInfo& grid,
                                         const std::vector<std::string>& extra_rows = {});
/// Joins fields with commas, quoting those with a comma, quote or newline (RFC 4180).
std::string csvLine(const std::vector<std::string>& fields);

} // namespace particles::app::scale
