#include "scale/scaling_model.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <queue>
#include <set>

#include <fmt/core.h>

#include "particles/errors.hpp"

namespace particles::app::scale {

double listScheduleMakespan(const std::vector<double>& task_seconds, int workers) {
    workers = std::max(1, workers);
    if (task_seconds.empty()) return 0.0;
    // (time the worker is free, worker index): the smallest first, ties to the lowest index.
    using Slot = std::pair<double, int>;
    std::priority_queue<Slot, std::vector<Slot>, std::greater<>> free_at;
    for (int w = 0; w < workers; ++w) free_at.emplace(0.0, w);
    double makespan = 0.0;
    for (double cost : task_seconds) {
        auto [t, w] = free_at.top();
        free_at.pop();
        t += cost;
        makespan = std::max(makespan, t);
        free_at.emplace(t, w);
    }
    return makespan;
}

double makespanLowerBound(const std::vector<double>& task_seconds, int workers) {
    workers = std::max(1, workers);
    if (task_seconds.empty()) return 0.0;
    const double sum = std::accumulate(task_seconds.begin(), task_seconds.end(), 0.0);
    const double longest = *std::max_element(task_seconds.begin(), task_seconds.end());
    return std::max(sum / workers, longest);
}

double staticBlockMakespan(const std::vector<double>& task_seconds, int workers) {
    workers = std::max(1, workers);
    const std::size_t n = task_seconds.size();
    const std::size_t p = static_cast<std::size_t>(workers);
    const std::size_t q = n / p, extra = n % p;
    double makespan = 0.0;
    std::size_t begin = 0;
    for (std::size_t t = 0; t < p && begin < n; ++t) {
        const std::size_t end = begin + q + (t < extra ? 1 : 0);
        makespan = std::max(makespan, std::accumulate(task_seconds.begin() + static_cast<std::ptrdiff_t>(begin),
                                                      task_seconds.begin() + static_cast<std::ptrdiff_t>(end), 0.0));
        begin = end;
    }
    return makespan;
}

double dynamicChunkMakespan(const std::vector<double>& task_seconds, int workers, int chunk) {
    const std::size_t c = static_cast<std::size_t>(std::max(1, chunk));
    std::vector<double> chunks;
    for (std::size_t i = 0; i < task_seconds.size(); i += c)
        chunks.push_back(std::accumulate(task_seconds.begin() + static_cast<std::ptrdiff_t>(i),
                                         task_seconds.begin() + static_cast<std::ptrdiff_t>(std::min(i + c, task_seconds.size())),
                                         0.0));
    return listScheduleMakespan(chunks, workers);
}

int openMpChunk(int task_count, int workers) {
    constexpr int kChunksPerThread = 4; // openmp.cpp's
    const int per_run = kChunksPerThread * std::max(1, workers);
    return (std::max(1, task_count) + per_run - 1) / per_run;
}

Schedule scheduleOf(const std::string& backend) { return backend == "openmp" ? Schedule::DynamicChunks : Schedule::Greedy; }

double scheduleMakespan(const std::vector<double>& task_seconds, int workers, Schedule schedule) {
    switch (schedule) {
    case Schedule::DynamicChunks:
        return dynamicChunkMakespan(task_seconds, workers, openMpChunk(static_cast<int>(task_seconds.size()), workers));
    case Schedule::StaticBlocks: return staticBlockMakespan(task_seconds, workers);
    case Schedule::Greedy: break;
    }
    return listScheduleMakespan(task_seconds, workers);
}

const char* describe(Schedule schedule) {
    switch (schedule) {
    case Schedule::DynamicChunks:
        return "in contiguous chunks of ceil(n/(4P)) tasks, each to the worker free first (schedule(dynamic, chunk))";
    case Schedule::StaticBlocks: return "in P contiguous blocks, one per worker (schedule(static))";
    case Schedule::Greedy: break;
    }
    return "by greedy list scheduling in task order (work stealing approximated)";
}

double speedup(double t_ref, int p_ref, double t_p, int p, bool weak) {
    if (!(t_ref > 0.0) || !(t_p > 0.0) || p < 1 || p_ref < 1) return 0.0;
    return weak ? p * (t_ref / t_p) : p_ref * (t_ref / t_p);
}

double efficiency(double t_ref, int p_ref, double t_p, int p, bool weak) {
    if (p < 1) return 0.0;
    return weak ? speedup(t_ref, p_ref, t_p, p, true) / p : speedup(t_ref, p_ref, t_p, p, false) / p;
}

std::vector<int> parseThreadList(const std::string& text, const std::string& option, int min_value) {
    std::vector<int> out;
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = text.find(',', at);
        const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        at = comma == std::string::npos ? text.size() + 1 : comma + 1;
        if (item.empty()) continue;
        std::size_t used = 0;
        long value = 0;
        try {
            value = std::stol(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != item.size() || used == 0)
            throw ConfigError(option + " " + text + ": '" + item + "' is not a whole number (give a list like 1,2,4)");
        if (value < min_value || value > 1000000)
            throw ConfigError(option + " " + text + ": " + item + " must be >= " + std::to_string(min_value));
        if (std::find(out.begin(), out.end(), static_cast<int>(value)) == out.end()) out.push_back(static_cast<int>(value));
    }
    if (out.empty()) throw ConfigError(option + ": give at least one thread count (a list like 1,2,4)");
    return out;
}

std::vector<int> defaultThreadList(int cores) {
    cores = std::max(1, cores);
    std::vector<int> out;
    for (int p = 1; p <= cores; p *= 2) out.push_back(p);
    if (out.back() != cores) out.push_back(cores);
    return out;
}

int weakAxis(const Scene& scene) { return scene.world_size[0] >= scene.world_size[1] ? 0 : 1; }

Scene growScene(const Scene& scene, int factor) {
    if (factor < 1) throw ConfigError("--weak: growth factor must be >= 1, got " + std::to_string(factor));
    Scene grown = scene;
    const int axis = weakAxis(scene);
    const char* axis_name = axis == 0 ? "x" : "y";
    for (std::size_t gi = 0; gi < grown.groups.size(); ++gi) {
        ParticleGroup& g = grown.groups[gi];
        if (g.spawn == SpawnKind::List || g.spawn == SpawnKind::File) {
            const std::string where = g.where.str().empty() ? "particles[" + std::to_string(gi) + "]" : g.where.str();
            throw ConfigError(where + ": spawn = \"" + toString(g.spawn) +
                              "\" gives every disk one by one, so --weak cannot grow it with the thread count "
                              "(it grows lattice, hex and random groups: count and region x threads along " +
                              axis_name + "); use such a group for weak scaling, or measure strong scaling without --weak");
        }
    }
    if (factor == 1) return grown;
    grown.world_size[axis] *= factor;
    for (ParticleGroup& g : grown.groups) {
        g.count *= factor;
        g.region[axis] *= factor;
        g.region[axis + 2] *= factor;
    }
    return grown;
}

// ---- measurement ----------------------------------------------------------------------------

namespace {

double medianOf(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const TaskRunProfile* findSite(const ExecutionProfile& profile, const std::string& phase, int index) {
    for (const auto& site : profile.sites)
        if (site.phase == phase && site.index == index) return &site;
    return nullptr;
}

/// Σ of the stage's entries (one per stage; a repeated name counts as PhaseTimes::sum() counts it).
double stageSeconds(const PhaseTimes& t, const std::string& name) {
    double s = 0.0;
    for (const auto& p : t.phases)
        if (p.name == name) s += p.seconds;
    return s;
}

std::string g(double v) { return fmt::format("{:.6g}", v); }

const std::vector<std::string> kLeadColumns = {
    "scene",          "mode",          "kind",           "backend",          "threads",
    "concurrency",    "threads_seen",  "oversubscribed", "cores",            "growth",
    "particles",      "world_w",       "world_h",        "cells_x",          "cells_y",
    "stripes",        "stripes_even",  "stripes_odd",    "stripe_axis",      "steps",
    "repeats",        "seconds_median", "seconds_min",   "seconds_max",      "ms_per_step",
    "particle_steps_per_s", "speedup", "efficiency",     "stripe_imbalance_even", "stripe_imbalance_odd",
    "stripe_imbalance_even_min", "stripe_imbalance_odd_min", "thread_imbalance", "work_ms", "serial_ms",
    "bound_ms",       "barrier_threads", "task_costs"};
const std::vector<std::string> kMachineColumns = {"cpu",    "compiler",        "flags",       "tbb",
                                                  "openmp", "omp_wait_policy", "load_average"};
const char* const kPhaseSuffixes[] = {"_ms", "_min_ms", "_avg_ms", "_max_ms"};

/// The table's layout for a run's stages: the rows' names, and the row each part of the step
/// goes to (-1: the run has no such row).
struct RowPlan {
    std::vector<std::string> names;
    std::map<std::string, int> stage_row; ///< every stage but grid and contacts → its row
    int grid = -1, even = -1, odd = -1, barrier = -1, output = -1, other = -1;

    /// The row of a parallel run site (the contact colours to their own rows).
    int rowOfSite(const std::string& phase, int index) const {
        if (phase == "grid") return grid;
        if (phase == "contacts") return index == 0 ? even : odd;
        const auto it = stage_row.find(phase);
        return it == stage_row.end() ? -1 : it->second;
    }
};

RowPlan planRows(const std::vector<std::string>& stages) {
    RowPlan plan;
    const auto has = [&](const char* name) { return std::find(stages.begin(), stages.end(), name) != stages.end(); };
    // Column stems no stage row may take: the fixed rows' (always, so that a name keeps one
    // meaning whether or not the scene has contacts) and the lead columns' "_ms" ones.
    std::set<std::string> taken;
    for (const std::string* fixed : {&kRowGrid, &kRowContactsEven, &kRowContactsOdd, &kRowBarrier, &kRowOutput, &kRowOther})
        taken.insert(csvColumnName(*fixed));
    const auto clashes = [&](const std::string& stem) {
        if (taken.count(stem)) return true;
        for (const char* suffix : kPhaseSuffixes)
            for (const auto* list : {&kLeadColumns, &kMachineColumns})
                if (std::find(list->begin(), list->end(), stem + suffix) != list->end()) return true;
        return false;
    };
    const auto add = [&](const std::string& name) {
        plan.names.push_back(name);
        return static_cast<int>(plan.names.size()) - 1;
    };
    if (has("contacts") || has("grid")) {
        plan.grid = add(kRowGrid);
        plan.even = add(kRowContactsEven);
        plan.odd = add(kRowContactsOdd);
        plan.barrier = add(kRowBarrier);
    }
    const auto addStage = [&](const std::string& stage) {
        if (plan.stage_row.count(stage)) return;
        std::string name = stage;
        while (clashes(csvColumnName(name))) name += " stage";
        taken.insert(csvColumnName(name));
        plan.stage_row[stage] = add(name);
    };
    // walls first, as today's table has it: the force stage next to the contacts, before integrate.
    if (has("walls")) addStage("walls");
    for (const std::string& stage : stages)
        if (stage != "grid" && stage != "contacts") addStage(stage);
    plan.output = add(kRowOutput);
    plan.other = add(kRowOther);
    return plan;
}

struct MinAvgMax {
    double min = 0.0, avg = 0.0, max = 0.0;
};

MinAvgMax stats(const std::vector<double>& v) {
    MinAvgMax s;
    if (v.empty()) return s;
    s.min = *std::min_element(v.begin(), v.end());
    s.max = *std::max_element(v.begin(), v.end());
    s.avg = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    return s;
}

} // namespace

double Measurement::medianSeconds() const { return medianOf(repeat_seconds); }
double Measurement::minSeconds() const {
    return repeat_seconds.empty() ? 0.0 : *std::min_element(repeat_seconds.begin(), repeat_seconds.end());
}
double Measurement::maxSeconds() const {
    return repeat_seconds.empty() ? 0.0 : *std::max_element(repeat_seconds.begin(), repeat_seconds.end());
}

std::vector<std::string> stageNames(const PhaseTimes& times, const ExecutionProfile& profile) {
    std::vector<std::string> out;
    const auto add = [&](const std::string& name) {
        if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    };
    for (const auto& p : times.phases) add(p.name);
    for (const auto& site : profile.sites) add(site.phase);
    return out;
}

std::vector<std::string> phaseRows(const std::vector<std::string>& stages) { return planRows(stages).names; }

const PhaseRow* Breakdown::row(const std::string& name) const {
    for (const auto& r : rows)
        if (r.name == name) return &r;
    return nullptr;
}

double maxOverMean(const std::vector<double>& values) {
    if (values.empty()) return 0.0;
    const double sum = std::accumulate(values.begin(), values.end(), 0.0);
    if (!(sum > 0.0)) return 0.0;
    return *std::max_element(values.begin(), values.end()) / (sum / static_cast<double>(values.size()));
}

Breakdown breakdown(const Measurement& m) {
    Breakdown b;
    const double steps = static_cast<double>(std::max<std::int64_t>(1, m.profile.steps > 0 ? m.profile.steps : m.steps));
    const std::size_t slots = static_cast<std::size_t>(std::max({1, m.concurrency, m.profile.threads_seen}));
    const PhaseTimes& t = m.phases;
    b.total = t.total / steps;
    const RowPlan plan = planRows(stageNames(t, m.profile));
    const std::size_t n = plan.names.size();

    // Work per thread slot, per row (seconds over the whole profile).
    std::vector<std::vector<double>> work(n, std::vector<double>(slots, 0.0));
    std::vector<double> site_wall(n, 0.0); // row → Σ wall of its sites
    for (const auto& site : m.profile.sites) {
        b.bookkeeping += site.bookkeeping_seconds / steps;
        b.work += std::accumulate(site.task_seconds.begin(), site.task_seconds.end(), 0.0) / steps;
        const int row = plan.rowOfSite(site.phase, site.index);
        if (row < 0) continue; // not reached: every site's phase has a row
        for (std::size_t k = 0; k < site.thread_seconds.size() && k < slots; ++k) work[row][k] += site.thread_seconds[k];
        site_wall[row] += site.wall_seconds;
    }
    const TaskRunProfile* even = findSite(m.profile, "contacts", 0);
    const TaskRunProfile* odd = findSite(m.profile, "contacts", 1);
    const double busiest_even = even ? even->busiest_seconds : 0.0;
    const double busiest_odd = odd ? odd->busiest_seconds : 0.0;
    const double contacts = stageSeconds(t, "contacts");

    // Each row's wall time over the profile; every stage's time lands in exactly one row (the
    // contacts' in three), so with `other` the rows add up to the total.
    std::vector<double> wall(n, 0.0);
    if (plan.grid >= 0) wall[plan.grid] = stageSeconds(t, "grid");
    if (plan.barrier >= 0) {
        wall[plan.even] = busiest_even;
        wall[plan.odd] = busiest_odd;
        wall[plan.barrier] = contacts - busiest_even - busiest_odd;
        // Each thread's wait in the contact phase: the phase's wall minus the work it did there.
        for (std::size_t k = 0; k < slots; ++k)
            work[plan.barrier][k] = contacts - work[plan.even][k] - work[plan.odd][k];
    }
    for (const auto& [stage, row] : plan.stage_row) wall[row] = stageSeconds(t, stage);
    wall[plan.output] = 0.0; // the tool writes nothing while it times
    wall[plan.other] = std::max(0.0, t.total - t.sum());

    for (std::size_t r = 0; r < n; ++r) {
        PhaseRow row;
        row.name = plan.names[r];
        row.wall = wall[r] / steps;
        if (static_cast<int>(r) == plan.output || static_cast<int>(r) == plan.other) {
            row.min = row.avg = row.max = row.wall;
        } else {
            const MinAvgMax s = stats(work[r]);
            row.min = s.min / steps;
            row.avg = s.avg / steps;
            row.max = s.max / steps;
        }
        b.rows.push_back(row);
    }
    // Serial: each stage's time outside its parallel runs.
    if (plan.grid >= 0) b.serial += std::max(0.0, wall[plan.grid] - site_wall[plan.grid]) / steps;
    for (const auto& [stage, row] : plan.stage_row) b.serial += std::max(0.0, wall[row] - site_wall[row]) / steps;
    if (plan.barrier >= 0) b.serial += std::max(0.0, contacts - site_wall[plan.even] - site_wall[plan.odd]) / steps;

    b.stripes_even = m.grid.stripes > 0 ? (m.grid.stripes + 1) / 2 : 0;
    b.stripes_odd = m.grid.stripes / 2;
    if (even) b.stripe_imbalance_even = maxOverMean(even->task_seconds);
    if (odd) b.stripe_imbalance_odd = maxOverMean(odd->task_seconds);
    if (even && even->task_min_seconds.size() == even->task_seconds.size())
        b.stripe_imbalance_even_min = maxOverMean(even->task_min_seconds);
    if (odd && odd->task_min_seconds.size() == odd->task_seconds.size())
        b.stripe_imbalance_odd_min = maxOverMean(odd->task_min_seconds);
    if (plan.barrier >= 0) {
        std::vector<double> contact_work(slots, 0.0);
        for (std::size_t k = 0; k < slots; ++k) contact_work[k] = work[plan.even][k] + work[plan.odd][k];
        b.thread_imbalance = maxOverMean(contact_work);
    }
    return b;
}

// ---- prediction -----------------------------------------------------------------------------

CostModel costModel(const Measurement& reference, TaskCosts costs) {
    CostModel model;
    const double steps =
        static_cast<double>(std::max<std::int64_t>(1, reference.profile.steps > 0 ? reference.profile.steps : reference.steps));
    model.backend = reference.backend;
    model.schedule = scheduleOf(reference.backend);
    model.task_costs = costs == TaskCosts::Mean ? "mean" : "shortest";
    model.reference_threads = reference.threads;
    model.measured = reference.phases.total / steps; // the median repeat, as the profile
    model.stages = stageNames(reference.phases, reference.profile);
    std::map<std::string, double> site_wall; // stage → Σ wall of its sites
    for (const auto& site : reference.profile.sites) {
        if (site.runs <= 0) continue;
        SiteModel s;
        s.phase = site.phase;
        s.index = site.index;
        s.runs_per_step = static_cast<double>(site.runs) / steps;
        s.task_seconds.resize(site.task_seconds.size());
        for (std::size_t i = 0; i < site.task_seconds.size(); ++i)
            s.task_seconds[i] = site.task_seconds[i] / static_cast<double>(site.runs);
        const bool have_min = site.task_min_seconds.size() == site.task_seconds.size() &&
                              std::all_of(site.task_min_seconds.begin(), site.task_min_seconds.end(),
                                          [](double v) { return std::isfinite(v) && v >= 0.0; });
        if (costs == TaskCosts::Shortest && have_min) {
            const double mean_total = std::accumulate(s.task_seconds.begin(), s.task_seconds.end(), 0.0);
            const double min_total = std::accumulate(site.task_min_seconds.begin(), site.task_min_seconds.end(), 0.0);
            if (min_total > 0.0)
                for (std::size_t i = 0; i < s.task_seconds.size(); ++i)
                    s.task_seconds[i] = site.task_min_seconds[i] * (mean_total / min_total);
        }
        model.sites.push_back(std::move(s));
        site_wall[site.phase] += site.wall_seconds;
    }
    const PhaseTimes& t = reference.phases;
    for (const std::string& stage : model.stages)
        model.serial[stage] = std::max(0.0, stageSeconds(t, stage) - site_wall[stage]) / steps;
    model.other = std::max(0.0, t.total - t.sum()) / steps;
    return model;
}

double barrierCost(const BarrierTable& table, int task_count) {
    if (table.empty()) return 0.0;
    const auto exact = table.find(task_count);
    if (exact != table.end()) return exact->second;
    auto best = table.begin();
    for (auto it = table.begin(); it != table.end(); ++it)
        if (std::abs(it->first - task_count) < std::abs(best->first - task_count)) best = it;
    return best->second;
}

double Prediction::phase(const std::string& name) const {
    for (std::size_t r = 0; r < phase_names.size() && r < phase_seconds.size(); ++r)
        if (phase_names[r] == name) return phase_seconds[r];
    return 0.0;
}

namespace {

/// predict() without speedup and efficiency.
Prediction predictTime(const CostModel& model, int threads, const std::map<int, BarrierTable>& barriers, int cores,
                       bool weak) {
    Prediction p;
    p.threads = std::max(1, threads);
    const int factor = weak ? p.threads : 1;
    // The barrier table: the largest measured thread count not above min(threads, cores).
    const BarrierTable* table = nullptr;
    const int usable = std::min(p.threads, std::max(1, cores));
    for (const auto& [measured, t] : barriers) // ascending thread counts
        if (measured <= usable) {
            table = &t;
            p.barrier_threads = measured;
        }
    if (!table && !barriers.empty()) {
        table = &barriers.begin()->second;
        p.barrier_threads = barriers.begin()->first;
    }
    static const BarrierTable empty;
    if (!table) table = &empty;

    // The rows: the model's stages, and any a hand-made model names only in its sites or serial parts.
    std::vector<std::string> stages = model.stages;
    const auto add = [&](const std::string& name) {
        if (std::find(stages.begin(), stages.end(), name) == stages.end()) stages.push_back(name);
    };
    for (const SiteModel& s : model.sites) add(s.phase);
    for (const auto& [name, seconds] : model.serial) add(name);
    const RowPlan plan = planRows(stages);

    std::vector<double> rows(plan.names.size(), 0.0), bound_rows(plan.names.size(), 0.0);
    std::vector<double> tasks;
    for (const SiteModel& s : model.sites) {
        tasks.clear();
        for (int k = 0; k < factor; ++k) tasks.insert(tasks.end(), s.task_seconds.begin(), s.task_seconds.end());
        const double critical = scheduleMakespan(tasks, p.threads, model.schedule);
        const double lower = makespanLowerBound(tasks, p.threads);
        const double barrier = barrierCost(*table, static_cast<int>(tasks.size()));
        const int row = plan.rowOfSite(s.phase, s.index);
        if (row < 0) continue; // not reached: every site's phase has a row
        if (s.phase == "contacts") {
            rows[row] += s.runs_per_step * critical;
            bound_rows[row] += s.runs_per_step * lower;
            rows[plan.barrier] += s.runs_per_step * barrier;
            bound_rows[plan.barrier] += s.runs_per_step * barrier;
        } else {
            rows[row] += s.runs_per_step * (critical + barrier);
            bound_rows[row] += s.runs_per_step * (lower + barrier);
        }
    }
    for (const auto& [name, seconds] : model.serial) {
        int row = -1;
        if (name == "grid") row = plan.grid;
        else if (name == "contacts") row = plan.barrier;
        else if (const auto it = plan.stage_row.find(name); it != plan.stage_row.end()) row = it->second;
        if (row < 0) continue;
        rows[row] += seconds * factor;
        bound_rows[row] += seconds * factor;
    }
    rows[plan.other] += model.other;
    bound_rows[plan.other] += model.other;
    p.seconds = std::accumulate(rows.begin(), rows.end(), 0.0);
    p.bound = std::accumulate(bound_rows.begin(), bound_rows.end(), 0.0);
    p.phase_names = plan.names;
    p.phase_seconds = rows;
    return p;
}

} // namespace

Prediction predict(const CostModel& model, int threads, const std::map<int, BarrierTable>& barriers, int cores,
                   bool weak) {
    Prediction p = predictTime(model, threads, barriers, cores, weak);
    // Speedup and efficiency compare the model with itself: its time at the reference thread
    // count, not the measured one. The model leaves out what a parallel run spends beyond its
    // tasks and the empty-run cost b (the executor's own work between tasks, and on a busy machine
    // the OS running something else between two tasks), so its 1-thread time can be well under
    // the measured one; measured T1 over a predicted Tp then gave efficiencies above 100 % at
    // 1 thread (issue 14 saw 127 %). What the model misses stays visible in the printed
    // `error` column (predicted against measured).
    const double reference = predictTime(model, model.reference_threads, barriers, cores, weak).seconds;
    p.speedup = speedup(reference, model.reference_threads, p.seconds, p.threads, weak);
    p.efficiency = efficiency(reference, model.reference_threads, p.seconds, p.threads, weak);
    return p;
}

// ---- CSV ------------------------------------------------------------------------------------

std::string csvColumnName(const std::string& row) {
    std::string out = row;
    for (char& c : out)
        if (c == ' ' || c == '/') c = '_';
    return out;
}

const std::vector<std::string>& csvFixedRows() {
    static const std::vector<std::string> rows = {kRowGrid, kRowContactsEven, kRowContactsOdd, kRowBarrier,
                                                  "walls",  "integrate",      kRowOutput,      kRowOther};
    return rows;
}

std::vector<std::string> csvExtraRows(const std::vector<Measurement>& measurements) {
    const auto& fixed = csvFixedRows();
    std::vector<std::string> out;
    for (const Measurement& m : measurements)
        for (const std::string& row : phaseRows(stageNames(m.phases, m.profile)))
            if (std::find(fixed.begin(), fixed.end(), row) == fixed.end() &&
                std::find(out.begin(), out.end(), row) == out.end())
                out.push_back(row);
    return out;
}

namespace {

void appendMachine(std::vector<std::string>& row, const CsvContext& c) {
    for (const std::string* v : {&c.machine.cpu, &c.machine.compiler, &c.machine.flags, &c.machine.tbb, &c.machine.openmp,
                                 &c.machine.omp_wait_policy, &c.machine.load_average})
        row.push_back(*v);
}

void appendColumns(std::vector<std::string>& columns, const std::vector<std::string>& rows) {
    for (const auto& r : rows)
        for (const char* suffix : kPhaseSuffixes) columns.push_back(csvColumnName(r) + suffix);
}

/// wall, min, avg, max in ms of each named row; 0 for a row the run does not have.
void appendMeasured(std::vector<std::string>& out, const Breakdown& b, const std::vector<std::string>& rows) {
    for (const auto& name : rows) {
        const PhaseRow* r = b.row(name);
        for (double v : {r ? r->wall : 0.0, r ? r->min : 0.0, r ? r->avg : 0.0, r ? r->max : 0.0}) out.push_back(g(1e3 * v));
    }
}

/// The predicted ms of each named row (0 for one the model does not have); min/avg/max empty.
void appendPredicted(std::vector<std::string>& out, const Prediction& p, const std::vector<std::string>& rows) {
    for (const auto& name : rows) out.insert(out.end(), {g(1e3 * p.phase(name)), "", "", ""});
}

} // namespace

std::vector<std::string> csvColumns(const std::vector<std::string>& extra_rows) {
    std::vector<std::string> columns = kLeadColumns;
    appendColumns(columns, csvFixedRows());
    columns.insert(columns.end(), kMachineColumns.begin(), kMachineColumns.end());
    appendColumns(columns, extra_rows);
    return columns;
}

std::vector<std::string> csvMeasuredRow(const CsvContext& c, const Measurement& m, const Measurement& ref,
                                        const std::vector<std::string>& extra_rows) {
    const Breakdown b = breakdown(m);
    const double per_step = m.steps > 0 ? m.medianSeconds() / static_cast<double>(m.steps) : 0.0;
    const double ref_per_step = ref.steps > 0 ? ref.medianSeconds() / static_cast<double>(ref.steps) : 0.0;
    const double rate = per_step > 0 ? static_cast<double>(m.particles) / per_step : 0.0;
    std::vector<std::string> row = {
        c.scene,
        c.weak ? "weak" : "strong",
        "measured",
        m.backend,
        std::to_string(m.threads),
        std::to_string(m.concurrency),
        std::to_string(m.threads_seen),
        m.oversubscribed() ? "1" : "0",
        std::to_string(m.cores),
        std::to_string(m.growth),
        std::to_string(m.particles),
        g(m.world_size[0]),
        g(m.world_size[1]),
        std::to_string(m.grid.cells_x),
        std::to_string(m.grid.cells_y),
        std::to_string(m.grid.stripes),
        std::to_string(b.stripes_even),
        std::to_string(b.stripes_odd),
        m.grid.stripes > 0 ? std::string(1, m.grid.stripe_axis) : "",
        std::to_string(m.steps),
        std::to_string(c.repeats),
        g(m.medianSeconds()),
        g(m.minSeconds()),
        g(m.maxSeconds()),
        g(1e3 * per_step),
        g(rate),
        g(speedup(ref_per_step, ref.threads, per_step, m.threads, c.weak)),
        g(efficiency(ref_per_step, ref.threads, per_step, m.threads, c.weak)),
        g(b.stripe_imbalance_even),
        g(b.stripe_imbalance_odd),
        g(b.stripe_imbalance_even_min),
        g(b.stripe_imbalance_odd_min),
        g(b.thread_imbalance),
        g(1e3 * b.work),
        g(1e3 * b.serial),
        "",
        "",
        "",
    };
    appendMeasured(row, b, csvFixedRows());
    appendMachine(row, c);
    appendMeasured(row, b, extra_rows);
    return row;
}

std::vector<std::string> csvPredictedRow(const CsvContext& c, const CostModel& model, const Prediction& p,
                                         std::size_t particles, const Simulation::GridInfo& grid,
                                         const std::vector<std::string>& extra_rows) {
    const int factor = c.weak ? p.threads : 1;
    const int stripes = grid.stripes * factor;
    const double rate = p.seconds > 0 ? static_cast<double>(particles) * factor / p.seconds : 0.0;
    std::vector<std::string> row = {
        c.scene,
        c.weak ? "weak" : "strong",
        "predicted",
        model.backend,
        std::to_string(p.threads),
        "",
        "",
        "",
        std::to_string(c.machine.cores),
        std::to_string(factor),
        std::to_string(particles * static_cast<std::size_t>(factor)),
        "",
        "",
        "",
        "",
        std::to_string(stripes),
        std::to_string(stripes > 0 ? (stripes + 1) / 2 : 0),
        std::to_string(stripes / 2),
        grid.stripes > 0 ? std::string(1, grid.stripe_axis) : "",
        "",
        "",
        "",
        "",
        "",
        g(1e3 * p.seconds),
        g(rate),
        g(p.speedup),
        g(p.efficiency),
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        g(1e3 * p.bound),
        std::to_string(p.barrier_threads),
        model.task_costs,
    };
    appendPredicted(row, p, csvFixedRows());
    appendMachine(row, c);
    appendPredicted(row, p, extra_rows);
    return row;
}

std::string csvLine(const std::vector<std::string>& fields) {
    std::string line;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        if (i) line += ',';
        const std::string& f = fields[i];
        if (f.find_first_of(",\"\n\r") == std::string::npos) {
            line += f;
            continue;
        }
        line += '"';
        for (char ch : f) {
            if (ch == '"') line += '"';
            line += ch;
        }
        line += '"';
    }
    return line;
}

} // namespace particles::app::scale
