// `particles scale`: strong and weak scaling of a scene over backends × thread counts, with a
// LAMMPS-style per-phase breakdown (min/avg/max over threads), the load balance of the stripes,
// and a prediction for core counts this machine does not have (scale/scaling_model.hpp).
//
//   particles scale SCENE [--threads 1,2,4] [--backend tbb,openmp] [--weak] [--steps N] [--repeat R]
//                   [--warmup W] [--sequential] [--predict [4,8,16,64,128]] [--task-costs shortest|mean]
//                   [-o FILE.csv] [--plot FILE.png] [--set K=V]… [--force] [--reorder-every K]

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "plot_scripts.hpp"
#include "commands.hpp"
#include "engine_setup.hpp"
#include "scale/machine_info.hpp"
#include "scale/scale_runner.hpp"
#include "scale/scaling_model.hpp"
#include "terminal.hpp"

namespace particles::app {

namespace {

namespace fs = std::filesystem;
using namespace particles::app::scale;

struct ScaleArgs {
    std::string scene;
    std::string threads;
    std::string backends;
    bool weak = false;
    bool sequential = false;
    std::int64_t steps = 200;
    int repeat = 5;
    std::int64_t warmup = 20;
    std::string predict;
    bool predict_given = false;
    std::string task_costs = "shortest";
    std::string output;
    std::string plot;
    EngineArgs engine; // --set, --force, --reorder-every (backend and threads are lists here)
};

const char* kDefaultPredict = "4,8,16,64,128";

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = text.find(',', at);
        std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        at = comma == std::string::npos ? text.size() + 1 : comma + 1;
        if (!item.empty() && std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
    }
    return out;
}

fs::path findPlotScript() { return findScript("plot-scaling", "PARTICLES_PLOT_SCALING"); }

std::string percent(double fraction) { return fmt::format("{:.1f} %", 100.0 * fraction); }

void printBreakdown(const Measurement& m) {
    const Breakdown b = breakdown(m);
    const int slots = std::max({1, m.concurrency, m.threads_seen});
    fmt::print("\n{} x {} thread{}{}: ms per step by phase; min/avg/max over the {} thread{} of the work each did in it "
               "(colour barrier: the time each waited)\n",
               m.backend, m.threads, m.threads == 1 ? "" : "s", m.oversubscribed() ? " (oversubscribed)" : "", slots,
               slots == 1 ? "" : "s");
    // One row per stage the run has (a new effect by its own name), in phaseRows() order.
    std::size_t width = 16;
    for (const PhaseRow& r : b.rows) width = std::max(width, r.name.size());
    fmt::print("  {:<{}} {:>9} {:>8} {:>9} {:>9} {:>9}\n", "phase", width, "wall", "%total", "min", "avg", "max");
    for (const PhaseRow& r : b.rows) {
        fmt::print("  {:<{}} {:>9.4f} {:>7.1f}% {:>9.4f} {:>9.4f} {:>9.4f}\n", r.name, width, 1e3 * r.wall,
                   b.total > 0 ? 100.0 * r.wall / b.total : 0.0, 1e3 * r.min, 1e3 * r.avg, 1e3 * r.max);
    }
    fmt::print("  {:<{}} {:>9.4f} {:>7.1f}%\n", "total", width, 1e3 * b.total, 100.0);
    if (m.grid.stripes > 0)
        fmt::print("  stripes per colour: {} even, {} odd; work per stripe max/mean {:.3f} (even), {:.3f} (odd), from each "
                   "stripe's shortest run {:.3f}, {:.3f}; contact work per thread max/mean {:.3f}\n",
                   b.stripes_even, b.stripes_odd, b.stripe_imbalance_even, b.stripe_imbalance_odd,
                   b.stripe_imbalance_even_min, b.stripe_imbalance_odd_min, b.thread_imbalance);
    fmt::print("  serial part of the phases {:.4f} ms; profiler bookkeeping {:.4f} ms (included)\n", 1e3 * b.serial,
               1e3 * b.bookkeeping);
}

void printPrediction(const CostModel& model, const std::vector<Prediction>& predictions,
                     const std::map<int, const Measurement*>& measured, bool weak, int cores, const std::string& task_costs) {
    int held = 0;
    for (const auto& p : predictions) held = std::max(held, p.barrier_threads);
    fmt::print("\nprediction for {} ({} scaling): the measured per-task costs of the {}-thread run ({}) dealt to P workers "
               "{}, per parallel run plus the cost of an empty run with as many "
               "tasks (measured on this machine up to {} threads, held beyond); serial parts constant{}; memory "
               "bandwidth not modelled\n",
               model.backend, weak ? "weak" : "strong", model.reference_threads,
               task_costs == "mean" ? "each task's mean" : "each task's shortest run, rescaled to the measured total",
               describe(model.schedule), held, weak ? " per unit of work (x P)" : "");
    const Measurement* reference = measured.count(model.reference_threads) ? measured.at(model.reference_threads) : nullptr;
    // Per unit of work: a weak run's scene is `growth` times the reference's.
    const double reference_work = reference ? breakdown(*reference).work / reference->growth : 0.0;
    fmt::print("  {:>7} {:>10} {:>10} {:>8} {:>10} {:>9} {:>9} {:>9} {:>10} {:>8} {:>7}\n", "threads", "ms/step", "bound",
               "speedup", "efficiency", "contacts", "barrier", "rest", "measured", "error", "work x");
    for (const auto& p : predictions) {
        const double contacts = p.phase(kRowContactsEven) + p.phase(kRowContactsOdd);
        const double barrier = p.phase(kRowBarrier);
        const double rest = p.seconds - contacts - barrier;
        std::string meas, error, work;
        if (const auto it = measured.find(p.threads); it != measured.end()) {
            const double t = it->second->medianSeconds() / static_cast<double>(std::max<std::int64_t>(1, it->second->steps));
            meas = fmt::format("{:.4f}", 1e3 * t);
            error = t > 0 ? fmt::format("{:+.1f} %", 100.0 * (p.seconds - t) / t) : "";
            if (it->second->oversubscribed()) meas += "*";
            if (reference_work > 0)
                work = fmt::format("{:.3f}", breakdown(*it->second).work / it->second->growth / reference_work);
        }
        fmt::print("  {:>7} {:>10.4f} {:>10.4f} {:>8.2f} {:>10} {:>9.4f} {:>9.4f} {:>9.4f} {:>10} {:>8} {:>7}\n",
                   fmt::format("{}{}", p.threads, p.threads > cores ? "+" : ""), 1e3 * p.seconds, 1e3 * p.bound,
                   p.speedup, percent(p.efficiency), 1e3 * contacts, 1e3 * barrier, 1e3 * rest, meas, error, work);
    }
    fmt::print("  (+ more threads than this machine's {} cores: predicted only; * measured oversubscribed; error = "
               "predicted/measured - 1; work x = the tasks' total time against the {}-thread run's, which the model "
               "takes as fixed: above 1 is contention it leaves out)\n",
               cores, model.reference_threads);
}

int scaleCommand(const ScaleArgs& args) {
    const Scene base = loadScene(args.scene, args.engine.sets);
    if (args.steps < 1) throw ConfigError("--steps: must be >= 1, got " + std::to_string(args.steps));
    if (args.repeat < 1) throw ConfigError("--repeat: must be >= 1, got " + std::to_string(args.repeat));
    if (args.warmup < 0) throw ConfigError("--warmup: must be >= 0, got " + std::to_string(args.warmup));

    const int cores = availableCores();
    std::vector<std::string> backends = args.backends.empty() ? std::vector<std::string>{availableBackends().front()}
                                                              : splitList(args.backends);
    if (backends.empty()) throw ConfigError("--backend: give at least one backend");
    for (const auto& b : backends) {
        const auto have = availableBackends();
        if (std::find(have.begin(), have.end(), b) == have.end()) {
            std::string list;
            for (const auto& h : have) list += (list.empty() ? "" : ", ") + h;
            throw ConfigError("--backend '" + b + "': not available in this build (have: " + list + ")");
        }
    }
    std::vector<int> threads = args.threads.empty() ? defaultThreadList(cores) : parseThreadList(args.threads, "--threads");
    std::vector<int> predict_threads;
    if (args.predict_given) {
        predict_threads = parseThreadList(args.predict.empty() ? kDefaultPredict : args.predict, "--predict");
        if (std::find(threads.begin(), threads.end(), 1) == threads.end()) {
            threads.insert(threads.begin(), 1);
            fmt::print(stderr, "particles: note: --predict needs the 1-thread costs: thread count 1 added\n");
        }
    }
    std::sort(threads.begin(), threads.end());
    // Everything is made (and refused) before the first measurement: executors' limits, the
    // grown scenes of --weak, the outputs.
    for (const auto& backend : backends)
        for (int t : threads)
            if (backend != "serial" || t == 1) (void)makeExecutor(backend, t); // throws for an absurd count
    std::map<int, Scene> scenes;
    for (int t : threads) scenes[t] = args.weak ? growScene(base, t) : base;

    std::vector<std::string> inputs{args.scene};
    for (const auto& grp : base.groups)
        if (grp.spawn == SpawnKind::File) inputs.push_back(grp.file);
    for (const std::string* out : {&args.output, &args.plot}) {
        if (out->empty()) continue;
        std::error_code ec;
        for (const auto& input : inputs)
            if (fs::equivalent(*out, input, ec))
                throw ConfigError(*out + ": is also an input of this run ('" + input + "'); writing it would destroy it");
    }
    if (!args.output.empty() && args.output == args.plot)
        throw ConfigError("-o and --plot name the same file '" + args.output + "'");
    fs::path plot_script;
    if (!args.plot.empty()) {
        plot_script = findPlotScript();
        if (plot_script.empty())
            throw IoError("--plot: scripts/plot-scaling not found (set PARTICLES_PLOT_SCALING to its path)");
        if (runShell("/usr/bin/python3 " + shellQuote(plot_script.string()) + " --check") != 0)
            throw IoError("--plot: " + plot_script.string() +
                          " --check failed: it needs /usr/bin/python3 with matplotlib (Debian: python3-matplotlib)");
    }

    RunSettings settings;
    settings.steps = args.steps;
    settings.warmup = args.warmup;
    settings.repeats = args.repeat;
    settings.options = simulationOptions(args.engine);
    // scale measures the threads' scaling: the grain, which runs small scenes on one thread in
    // `run`, is off here (docs/scale.md).
    settings.options.parallel_grain = 0;

    const MachineInfo machine = machineInfo();
    fmt::print("particles scale: {} scaling of {}, {} steps x {} repeats after {} warm-up steps\n", args.weak ? "weak" : "strong",
               args.scene, args.steps, args.repeat, args.warmup);
    fmt::print("machine: {}; {} cores available ({} online); {}; {}{}{}{}{}\n", machine.cpu, machine.cores, machine.online,
               machine.compiler, machine.flags, machine.tbb.empty() ? "" : "; " + machine.tbb,
               machine.openmp.empty() ? "" : "; " + machine.openmp,
               machine.omp_wait_policy.empty() ? "" : "; OMP_WAIT_POLICY=" + machine.omp_wait_policy,
               machine.load_average.empty() ? "" : "; load average " + machine.load_average);
    if (args.weak)
        fmt::print("weak: the world and every group's region and count grown x threads along {}\n",
                   weakAxis(base) == 0 ? "x" : "y");

    // The plan: every backend × thread count (serial: one thread only).
    struct Planned {
        std::string backend;
        int threads;
    };
    std::vector<Planned> plan;
    for (const auto& backend : backends)
        for (int t : threads) {
            if (backend == "serial" && t != 1) {
                fmt::print(stderr, "particles: note: serial runs one thread: --threads {} skipped for it\n", t);
                continue;
            }
            plan.push_back({backend, t});
        }
    // Interleaved repeats keep every trial's simulation alive at once: only when they all fit.
    bool interleave = !args.sequential && plan.size() > 1;
    if (interleave) {
        double bytes = 0.0;
        for (const auto& p : plan) bytes += static_cast<double>(estimateMemoryBytes(scenes.at(p.threads)));
        const double physical = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
        if (physical > 0 && bytes > 0.5 * physical) {
            interleave = false;
            fmt::print(stderr, "particles: note: the {} trials need {:.3g} GiB together: measured one after another\n",
                       plan.size(), bytes / 1073741824.0);
        }
    }
    fmt::print("{}\n", interleave ? "repeats interleaved: repeat 1 of every backend x threads, then repeat 2, ..."
                                  : "each backend x threads measured in turn");
    const bool progress = stderrIsTerminal();
    auto note = [&](const std::string& what) {
        if (progress) fmt::print(stderr, "\x1b[2Kscale: {}\r", what);
    };
    std::vector<std::string> warnings;
    std::vector<Measurement> results;
    if (interleave) {
        std::vector<std::unique_ptr<Trial>> trials;
        for (std::size_t i = 0; i < plan.size(); ++i) {
            note(fmt::format("building and warming up {} x {}", plan[i].backend, plan[i].threads));
            trials.push_back(std::make_unique<Trial>(scenes.at(plan[i].threads), plan[i].backend, plan[i].threads,
                                                     args.weak ? plan[i].threads : 1, settings, i == 0 ? &warnings : nullptr));
        }
        for (int r = 0; r < args.repeat; ++r)
            for (std::size_t i = 0; i < plan.size(); ++i) {
                note(fmt::format("repeat {}/{}: {} x {}", r + 1, args.repeat, plan[i].backend, plan[i].threads));
                trials[i]->repeat();
            }
        for (auto& trial : trials) {
            results.push_back(trial->finish());
            trial.reset();
        }
    } else {
        for (std::size_t i = 0; i < plan.size(); ++i) {
            note(fmt::format("measuring {} x {}", plan[i].backend, plan[i].threads));
            results.push_back(measure(scenes.at(plan[i].threads), plan[i].backend, plan[i].threads,
                                      args.weak ? plan[i].threads : 1, settings, i == 0 ? &warnings : nullptr));
        }
    }
    if (progress) fmt::print(stderr, "\x1b[2K");
    printWarnings(warnings);

    std::map<std::string, std::size_t> reference; // backend → index of its first (smallest) measurement
    for (std::size_t i = 0; i < results.size(); ++i)
        if (!reference.count(results[i].backend)) reference[results[i].backend] = i;
    if (!results.empty()) {
        const Measurement& first = results.front();
        const auto& g = first.grid;
        if (g.stripes > 0)
            fmt::print("scene{}: {} particles; {} x {} cells of {:.6g}; {} stripes of {} columns along {} "
                       "({} even + {} odd: the parallelism of each colour)\n",
                       args.weak ? " at 1 thread" : "", first.particles, g.cells_x, g.cells_y, g.cell_size, g.stripes,
                       g.stripe_width, g.stripe_axis, (g.stripes + 1) / 2, g.stripes / 2);
        else
            fmt::print("scene{}: {} particles; no contacts (no grid)\n", args.weak ? " at 1 thread" : "", first.particles);
    }
    fmt::print("\n{:<8} {:>7} {:>5} {:>10} {:>10} {:>10} {:>10} {:>12} {:>8} {:>10}{}\n", "backend", "threads", "seen",
               "median s", "min s", "max s", "ms/step", "p-steps/s", "speedup", "efficiency", args.weak ? "   particles" : "");
    for (const Measurement& m : results) {
        const Measurement& ref = results[reference[m.backend]];
        const double per_step = m.medianSeconds() / static_cast<double>(m.steps);
        const double ref_step = ref.medianSeconds() / static_cast<double>(ref.steps);
        fmt::print("{:<8} {:>7} {:>5} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>12.4g} {:>8.2f} {:>10}{}{}\n", m.backend,
                   fmt::format("{}{}", m.threads, m.oversubscribed() ? "*" : ""), m.threads_seen, m.medianSeconds(),
                   m.minSeconds(), m.maxSeconds(), 1e3 * per_step,
                   per_step > 0 ? static_cast<double>(m.particles) / per_step : 0.0,
                   speedup(ref_step, ref.threads, per_step, m.threads, args.weak),
                   percent(efficiency(ref_step, ref.threads, per_step, m.threads, args.weak)),
                   args.weak ? fmt::format("{:>12}", m.particles) : "",
                   m.threads_seen < m.threads ? fmt::format("  (only {} of {} threads took tasks)", m.threads_seen, m.threads)
                                              : "");
    }
    if (std::any_of(results.begin(), results.end(), [](const Measurement& m) { return m.oversubscribed(); }))
        fmt::print("(* oversubscribed: more threads than the {} cores available)\n", cores);
    fmt::print("speedup and efficiency against each backend's {}-thread run{}\n", threads.front(),
               args.weak ? " (weak: efficiency T_ref/T_p, speedup p x efficiency)" : " (strong: T_ref/(p T_p))");

    for (const auto& m : results) printBreakdown(m);

    CsvContext context;
    context.scene = args.scene;
    context.weak = args.weak;
    context.repeats = args.repeat;
    context.machine = machine;
    // The CSV's phase columns: today's stages always, then one group per further stage of these runs
    // (the predictions' rows come from the same runs' stages).
    const std::vector<std::string> extra_rows = csvExtraRows(results);
    std::vector<std::vector<std::string>> rows;
    for (const auto& m : results) rows.push_back(csvMeasuredRow(context, m, results[reference[m.backend]], extra_rows));

    if (args.predict_given) {
        for (const auto& backend : backends) {
            if (backend == "serial" || !reference.count(backend)) continue;
            const Measurement& ref = results[reference[backend]];
            const CostModel model = costModel(ref, args.task_costs == "mean" ? TaskCosts::Mean : TaskCosts::Shortest);
            std::map<int, BarrierTable> barriers;
            std::map<int, const Measurement*> measured;
            for (const auto& m : results)
                if (m.backend == backend) {
                    barriers[m.threads] = m.barrier;
                    measured[m.threads] = &m;
                }
            std::vector<int> ps = threads;
            ps.insert(ps.end(), predict_threads.begin(), predict_threads.end());
            std::sort(ps.begin(), ps.end());
            ps.erase(std::unique(ps.begin(), ps.end()), ps.end());
            std::vector<Prediction> predictions;
            for (int p : ps) {
                predictions.push_back(predict(model, p, barriers, cores, args.weak));
                rows.push_back(csvPredictedRow(context, model, predictions.back(), ref.particles, ref.grid, extra_rows));
            }
            printPrediction(model, predictions, measured, args.weak, cores, args.task_costs);
        }
    }

    // The outputs, only now that every measurement is done.
    std::string csv_path = args.output;
    std::string temp_csv;
    if (csv_path.empty() && !args.plot.empty()) {
        std::string pattern = (fs::temp_directory_path() / "particles-scale-XXXXXX").string();
        const int fd = ::mkstemp(pattern.data());
        if (fd < 0) throw IoError("cannot create a temporary file for the plot's CSV");
        ::close(fd);
        csv_path = temp_csv = pattern;
    }
    if (!csv_path.empty()) {
        std::ofstream out(csv_path, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("-o " + csv_path + ": cannot write");
        out << csvLine(csvColumns(extra_rows)) << '\n';
        for (const auto& row : rows) out << csvLine(row) << '\n';
        out.close();
        if (!out) throw IoError("-o " + csv_path + ": write failed");
        if (!args.output.empty()) fmt::print("\ncsv: {} ({} rows)\n", args.output, rows.size());
    }
    if (!args.plot.empty()) {
        const int status = runShell("/usr/bin/python3 " + shellQuote(plot_script.string()) + " " + shellQuote(csv_path) +
                                    " -o " + shellQuote(args.plot));
        if (!temp_csv.empty()) ::unlink(temp_csv.c_str());
        if (status != 0) throw IoError("--plot: " + plot_script.string() + " failed (exit " + std::to_string(status) + ")");
        fmt::print("plot: {}\n", args.plot);
    }
    return 0;
}

} // namespace

Subcommand addScaleCommand(CLI::App& app) {
    auto args = std::make_shared<ScaleArgs>();
    auto* cmd = app.add_subcommand("scale", "strong/weak scaling: per-phase and per-stripe timings, and a prediction for more cores");
    cmd->add_option("scene", args->scene, "scene file (TOML)")->required();
    std::string backends;
    for (const auto& b : availableBackends()) backends += (backends.empty() ? "" : ",") + b;
    cmd->add_option("--backend", args->backends,
                    "backends to measure, comma-separated, from " + backends + " (default: " + availableBackends().front() + ")");
    cmd->add_option("--threads", args->threads, "thread counts, comma-separated (default: 1, 2, 4, ... up to the cores)");
    cmd->add_flag("--weak", args->weak, "weak scaling: the world, regions and counts grown x threads");
    cmd->add_option("--steps", args->steps, "timed steps per repeat (default 200)");
    cmd->add_option("--repeat", args->repeat, "timed repeats per backend x threads; median, min, max (default 5)");
    cmd->add_option("--warmup", args->warmup, "untimed steps before the repeats (default 20)");
    cmd->add_flag("--sequential", args->sequential,
                  "measure each backend x threads in turn (default: repeats interleaved across them)");
    cmd->add_option("--predict", args->predict,
                    std::string("predict time and efficiency for these thread counts (default ") + kDefaultPredict + ")")
        ->expected(0, 1);
    cmd->add_option("--task-costs", args->task_costs,
                    "per-task costs of the prediction: shortest (each task's shortest run, rescaled to the measured "
                    "total: robust on a busy machine; default) or mean (exact on a quiet one)")
        ->check(CLI::IsMember({"shortest", "mean"}));
    cmd->add_option("-o,--output", args->output, "write the table as CSV");
    cmd->add_option("--plot", args->plot, "write a PNG (speedup, efficiency, phase bars) with scripts/plot-scaling");
    cmd->add_option("--set", args->engine.sets, "override a scene value: KEY=VALUE (repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_flag("--force", args->engine.force, "run even with a dt above the stable limit (with a warning)");
    cmd->add_option("--reorder-every", args->engine.reorder_every, "steps between sorting the arrays by grid cell (0 = never)")
        ->check(CLI::NonNegativeNumber);
    auto* predict = cmd->get_option("--predict");
    return {cmd, [args, predict] {
                args->predict_given = predict->count() > 0;
                return scaleCommand(*args);
            }};
}

} // namespace particles::app
