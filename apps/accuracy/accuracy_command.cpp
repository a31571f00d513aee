// `particles accuracy`: the work-precision study of docs/numerics.md §4 (accuracy/study.hpp).
//
//   particles accuracy [-o DIR] [--quick] [--backend B] [--threads T] [--repeats R]
//                      [--repeat-seconds S] [--scenes S1_pair,…] [--variants float32,…]
//                      [--no-plot] [--dpi N] [--list] [-q]
//
// Writes DIR/accuracy.csv, DIR/energy.csv, DIR/targets.md, DIR/machine.txt and, through
// scripts/plot-accuracy, DIR/work_precision.png, DIR/convergence.png, DIR/energy.png; prints the
// target table.

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "plot_scripts.hpp"
#include "accuracy/report.hpp"
#include "accuracy/study.hpp"
#include "commands.hpp"
#include "particles/particles.hpp"
#include "scale/machine_info.hpp"

namespace particles::app {

namespace {

namespace fs = std::filesystem;
using namespace particles::app::accuracy;

struct AccuracyArgs {
    std::string output = "accuracy";
    bool quick = false;
    std::string backend = "serial";
    int threads = 1;
    int repeats = 5;
    double repeat_seconds = -1.0; // < 0: 0.005 quick, 0.05 full
    std::string scenes;
    std::string variants;
    bool no_plot = false;
    int dpi = 90;
    bool list = false;
    bool quiet = false;
};

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= text.size() && !text.empty()) {
        const std::size_t comma = text.find(',', at);
        std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        at = comma == std::string::npos ? text.size() + 1 : comma + 1;
        if (!item.empty()) out.push_back(item);
    }
    return out;
}

fs::path findPlotScript() { return findScript("plot-accuracy", "PARTICLES_PLOT_ACCURACY"); }

std::string machineLine() {
    const auto m = scale::machineInfo();
    return fmt::format("{}; {} cores available ({} online); {}; {}{}", m.cpu, m.cores, m.online, m.compiler, m.flags,
                       m.load_average.empty() ? "" : "; load average " + m.load_average + " at the start");
}

void printPlan(bool quick) {
    fmt::print("variants (each is a list of --set overrides; time.dt = t_c/N_c is added per point):\n");
    for (const Variant& v : variantCatalogue()) {
        std::string sets;
        for (const auto& s : v.sets) sets += (sets.empty() ? "" : " ") + s;
        if (v.clamp) sets += std::string(sets.empty() ? "" : " ") + "<scene's clamp key>=true";
        fmt::print("  {:<22} {:<70} {}\n", v.name, sets.empty() ? "(engine defaults)" : sets, v.note);
    }
    fmt::print("scenes{}:\n", quick ? " (--quick)" : "");
    for (const auto& s : makeScenarios(quick)) {
        // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "," + to_string(n).
        auto join = [](std::string& list, const std::string& item) {
            if (!list.empty()) list += ',';
            list += item;
        };
        std::string grid, variants, metrics;
        for (int n : s->grid(quick)) join(grid, std::to_string(n));
        for (const auto& v : s->variants(quick)) join(variants, v);
        for (const auto& m : s->metrics()) join(metrics, m);
        fmt::print("  {:<16} {}\n  {:<16} N_c {}; t_c = {:.6g} s; metrics {}\n  {:<16} variants {}\n", s->name(),
                   s->description(), "", grid, s->contactTime(), metrics, "", variants);
    }
}

int accuracyCommand(const AccuracyArgs& args) {
    if (args.list) {
        printPlan(args.quick);
        return 0;
    }
    StudyOptions options;
    options.quick = args.quick;
    options.backend = args.backend;
    options.threads = args.threads;
    options.timing.repeats = args.repeats;
    options.timing.min_repeat_seconds = args.repeat_seconds >= 0 ? args.repeat_seconds : (args.quick ? 0.005 : 0.05);
    options.scenes = splitList(args.scenes);
    options.variants = splitList(args.variants);
    for (const auto& v : options.variants) (void)findVariant(v);
    (void)makeExecutor(options.backend, options.threads); // a bad backend fails before any work

    const fs::path dir = args.output;
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw ConfigError("-o " + args.output + ": exists and is not a directory");
    fs::path plot_script;
    if (!args.no_plot) {
        plot_script = findPlotScript();
        if (plot_script.empty())
            throw IoError("scripts/plot-accuracy not found (set PARTICLES_PLOT_ACCURACY to its path, or pass --no-plot)");
        if (runShell("/usr/bin/python3 " + shellQuote(plot_script.string()) + " --check") != 0)
            throw IoError(plot_script.string() +
                          " --check failed: it needs /usr/bin/python3 with matplotlib (Debian: python3-matplotlib), or pass --no-plot");
    }
    fs::create_directories(dir, ec);
    if (ec) throw IoError("-o " + args.output + ": cannot create the folder: " + ec.message());

    const std::string machine = machineLine();
    const auto started = std::chrono::steady_clock::now();
    fmt::print("particles accuracy{}: {} x {} thread{}, {} timed repeats (each >= {} s) after a warm-up\nmachine: {}\n",
               args.quick ? " --quick" : "", options.backend, options.threads, options.threads == 1 ? "" : "s",
               options.timing.repeats, options.timing.min_repeat_seconds, machine);
    std::fflush(stdout);
    options.progress = [&](const Row& r) {
        if (args.quiet) return;
        std::string errors;
        for (const auto& [k, v] : r.errors) errors += fmt::format(" {}={:.3g}", k, v);
        fmt::print("  {:<16} {:<22} N_c {:>4}  {:<11}{}{}\n", r.scene, r.variant, r.steps_per_contact, r.status, errors,
                   std::isnan(r.cost_median) ? std::string() : fmt::format("  cost {:.3g} s/s", r.cost_median));
        std::fflush(stdout);
    };
    const std::vector<Row> rows = runStudy(options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    const fs::path csv = dir / "accuracy.csv", energy = dir / "energy.csv", table = dir / "targets.md";
    auto open = [](const fs::path& p) {
        std::ofstream f(p);
        if (!f) throw IoError(p.string() + ": cannot write");
        return f;
    };
    {
        auto f = open(csv);
        writeCsv(f, rows, options.backend, options.threads);
    }
    {
        auto f = open(energy);
        writeEnergyCsv(f, rows);
    }
    const auto results = evaluateTargets(rows);
    {
        auto f = open(table);
        f << targetTable(results, true);
    }
    {
        auto f = open(dir / "machine.txt");
        f << "machine: " << machine << "\nbackend: " << options.backend << " x " << options.threads
          << (options.threads == 1 ? " thread" : " threads") << "\nrepeats: " << options.timing.repeats << " (each >= " << options.timing.min_repeat_seconds
          << " s)\nstudy: " << (args.quick ? "quick" : "full") << ", " << fmt::format("{:.1f}", seconds) << " s\n";
    }
    int unavailable = 0;
    for (const Row& r : rows) unavailable += r.status == "unavailable";
    fmt::print("\nwhat accuracy costs (cheapest variant meeting each target; cost = wall seconds per simulated second, "
               "median (min-max) of {} repeats):\n{}",
               options.timing.repeats, targetTable(results, false));
    if (unavailable > 0)
        fmt::print("{} rows unavailable: the engine refused their overrides (see the CSV's message column)\n", unavailable);
    fmt::print("wrote {} ({} rows), {}, {} in {:.1f} s\n", csv.string(), rows.size(), energy.string(), table.string(), seconds);
    if (!args.no_plot) {
        const int status = runShell("/usr/bin/python3 " + shellQuote(plot_script.string()) + " " + shellQuote(csv.string()) +
                                    " --energy " + shellQuote(energy.string()) + " -o " + shellQuote(dir.string()) +
                                    " --dpi " + std::to_string(args.dpi));
        if (status != 0) throw IoError(plot_script.string() + " failed (exit " + std::to_string(status) + ")");
        fmt::print("plots: {}, {}, {}\n", (dir / "work_precision.png").string(), (dir / "convergence.png").string(),
                   (dir / "energy.png").string());
    }
    return 0;
}

} // namespace

Subcommand addAccuracyCommand(CLI::App& app) {
    auto args = std::make_shared<AccuracyArgs>();
    auto* cmd = app.add_subcommand("accuracy", "work-precision study: error against cost of each way of computing a step");
    cmd->add_option("-o,--output", args->output, "output folder (default: accuracy)");
    cmd->add_flag("--quick", args->quick, "reduced grid, well under a minute (CI)");
    std::string backends;
    for (const auto& b : availableBackends()) backends += (backends.empty() ? "" : "|") + b;
    cmd->add_option("--backend", args->backend, "parallel backend: " + backends + " (default: serial)");
    cmd->add_option("--threads", args->threads, "worker threads (default: 1)")->check(CLI::PositiveNumber);
    cmd->add_option("--repeats", args->repeats, "timed repeats after the warm-up (default: 5)")->check(CLI::PositiveNumber);
    cmd->add_option("--repeat-seconds", args->repeat_seconds,
                    "shortest timed repeat: the workload loops until it lasts this long (default: 0.005 quick, 0.05 full)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--scenes", args->scenes, "comma-separated scenes to run (default: all; see --list)");
    cmd->add_option("--variants", args->variants, "comma-separated variants to run (default: all; see --list)");
    cmd->add_flag("--no-plot", args->no_plot, "write the CSV files only");
    cmd->add_option("--dpi", args->dpi, "resolution of the PNG files (default: 90)")->check(CLI::Range(20, 600));
    cmd->add_flag("--list", args->list, "print the variants (their --set overrides) and scenes, and exit");
    cmd->add_flag("-q,--quiet", args->quiet, "no line per point");
    return {cmd, [args] { return accuracyCommand(*args); }};
}

} // namespace particles::app
