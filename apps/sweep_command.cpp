// `particles sweep`: every combination of --vary values, each run in a child process of this
// binary (sweep/sweep_worker.hpp), one folder per run, DIR/summary.csv.
//
//   DIR/sweep.json                 the sweep's identity (a hash of every run's name and resolved
//                                  scene): a resume, shard or merge of another sweep is refused
//   DIR/runs/<j>-<hash>/scene.toml the run's resolved scene (`particles run` of it is the run)
//                       metrics.json  the result, written last: the run's complete marker
//                       log.txt       the worker's output; trajectory.h5 with --keep trajectory
//   DIR/summary.csv                one row per run (pending until it has a result), rewritten
//                                  through a temporary file and a rename
//
// Everything is validated before anything runs or any file is written: every --vary value is
// parsed into the scene as an override, then every combination, so a typo is exit 2 at once, not
// after an hour of runs. A run that goes unstable or fails is a row like any other; the sweep's
// own exit status says only whether the sweep did its job (0), was refused (2), could not write
// (1), or was stopped (130/143, and --resume continues it).

#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "commands.hpp"
#include "particles/particles.hpp"
#include "sweep/child_process.hpp"
#include "sweep/folder_lock.hpp"
#include "sweep/run_record.hpp"
#include "sweep/sweep_plan.hpp"
#include "sweep/sweep_worker.hpp"
#include "terminal.hpp"

namespace particles::app {

namespace {

namespace fs = std::filesystem;
using namespace sweep;

struct SweepArgs {
    std::string scene;
    std::vector<std::string> vary;
    std::string output;
    int seeds = 1;
    std::int64_t seed = 1;
    int jobs = 0;               ///< 0 = fill the machine
    int threads_per_run = 0;    ///< 0 = what is left per job
    std::string backend;        ///< empty: serial for one thread, else the first available
    std::vector<std::string> sets;
    bool force = false;
    int reorder_every = 16;
    std::optional<std::int64_t> steps;
    std::vector<std::string> keep;
    std::string shard;
    bool resume = false;
    bool merge = false;
    bool dry_run = false;
    bool quiet = false;
    // The hidden worker mode: one run, in the child.
    std::string worker;
    long parent = 0;
};

std::string readSceneText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        // As loadScene(): no such file is bad usage (exit 2), an unreadable one a failure (exit 1).
        if (errno == ENOENT || errno == ENOTDIR) throw ConfigError(path + ": no such scene file");
        throw IoError("cannot read scene file '" + path + "': " + std::strerror(errno));
    }
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The scene's folder, as loadScene() resolves relative paths against it.
std::string sceneDir(const std::string& path) {
    std::error_code ec;
    fs::path dir = fs::absolute(path, ec).parent_path();
    if (ec) dir = fs::path(path).parent_path();
    return dir.empty() ? std::string(".") : dir.string();
}

/// A ConfigError of an override, restated as the --vary value it came from.
ConfigError varyError(const std::string& key, const std::string& value, const std::string& message) {
    const std::string set_prefix = "--set ";
    std::string what = message;
    if (what.rfind(set_prefix, 0) == 0) what = "--vary " + what.substr(set_prefix.size());
    else what = "--vary " + key + "=" + value + ": " + what;
    return ConfigError(what);
}

/// Everything the sweep knows before it runs: the plan, and how to write each run's scene.
struct Prepared {
    Plan plan;
    std::string identity;            ///< hash of every run's name and resolved scene
    Shard shard;
    std::string scene_path, scene_text, scene_dir;
    std::vector<std::string> sets;
    std::optional<std::int64_t> steps;

    /// The run's resolved scene as TOML (what RUNDIR/scene.toml holds). Computed again when a
    /// run starts rather than kept: a million-run sweep would hold a million scenes.
    std::string sceneText(const RunSpec& run) const {
        std::vector<std::string> overrides = sets;
        overrides.insert(overrides.end(), run.overrides.begin(), run.overrides.end());
        Scene scene;
        try {
            scene = parseScene(scene_text, scene_path, overrides, scene_dir);
        } catch (const ConfigError& e) {
            // Each value was fine alone; together they are not (e.g. two sizes that no longer fit).
            std::string values;
            for (std::size_t a = 0; a < run.values.size(); ++a)
                values += (a ? " " : "") + plan.axes[a].key + "=" + run.values[a];
            throw ConfigError("--vary: run " + std::to_string(run.index) + " (" + values + "): " + e.what());
        }
        if (steps) { // --steps wins over the scene's time.steps and time.duration
            scene.time.steps = *steps;
            scene.time.duration.reset();
        }
        scene.output.trajectory.clear(); // the worker writes RUNDIR/trajectory.h5, nowhere else
        return sceneToToml(scene);
    }
};

Prepared prepare(const SweepArgs& args) {
    if (args.scene.empty()) throw ConfigError("sweep: give a SCENE file");
    for (const auto& s : args.sets)
        if (isSeedKey(s.substr(0, s.find('='))))
            throw ConfigError("--set " + s + ": the sweep sets the groups' seeds itself (--seed S, --seeds K)");
    if (!args.backend.empty()) {
        const auto backends = availableBackends();
        if (std::find(backends.begin(), backends.end(), args.backend) == backends.end()) {
            std::string list;
            for (const auto& b : backends) list += (list.empty() ? "" : ", ") + b;
            throw ConfigError("--backend " + args.backend + ": not compiled in (available: " + list + ")");
        }
    }
    if (args.steps && *args.steps < 0) throw ConfigError("--steps: must be >= 0");

    const std::string text = readSceneText(args.scene);
    const std::string dir = sceneDir(args.scene);
    const Scene base = parseScene(text, args.scene, args.sets, dir);

    std::vector<Axis> axes;
    for (const std::string& spec : args.vary) {
        Axis axis = parseVary(spec);
        if (isSeedKey(axis.key))
            throw ConfigError("--vary " + axis.key + ": the sweep sets the groups' seeds itself; use --seeds K "
                              "(and --seed S) to repeat each combination with K seeds");
        for (const std::string& value : axis.values) {
            std::vector<std::string> overrides = args.sets;
            overrides.push_back(axis.key + "=" + value);
            try {
                (void)parseScene(text, args.scene, overrides, dir);
            } catch (const ConfigError& e) {
                throw varyError(axis.key, value, e.what());
            }
        }
        axes.push_back(std::move(axis));
    }

    Prepared p;
    p.shard = args.shard.empty() ? Shard{} : parseShard(args.shard);
    p.plan = makePlan(std::move(axes), args.seeds, args.seed, static_cast<int>(base.groups.size()));
    p.scene_path = args.scene;
    p.scene_text = text;
    p.scene_dir = dir;
    p.sets = args.sets;
    p.steps = args.steps;
    // Every combination is parsed now, before anything runs; the hash of all of them is the
    // sweep's identity, so a resume, shard or merge of a different sweep is caught.
    std::uint64_t hash = fnv1a("particles sweep 1\n");
    for (const RunSpec& run : p.plan.runs) {
        if (sweepStopCount() > 0) break; // Ctrl-C while a big plan is checked: the caller stops
        hash = fnv1a(run.name + "\n" + p.sceneText(run) + "\n", hash);
    }
    p.identity = fmt::format("{:016x}", hash);
    return p;
}

std::string describeRun(const Plan& plan, const RunSpec& run) {
    std::string text;
    for (std::size_t a = 0; a < run.values.size(); ++a) text += plan.axes[a].key + "=" + run.values[a] + " ";
    return text + fmt::format("seed={}", run.seed);
}

/// DIR/sweep.json against this sweep: true when DIR holds it already (resume, shard, merge),
/// false when DIR holds no sweep; refused (ConfigError) when it holds another, or this one
/// without --resume. Writes nothing.
bool checkFolder(const SweepArgs& args, const Prepared& p, const fs::path& dir) {
    const fs::path path = dir / "sweep.json";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
        if (args.merge) throw ConfigError("--merge: " + args.output + " holds no sweep (no sweep.json)");
        return false;
    }
    const auto fields = readFlatJson(path.string());
    std::optional<std::string> plan;
    if (fields)
        if (const auto it = fields->find("plan"); it != fields->end()) plan = it->second;
    if (!plan) throw ConfigError(path.string() + ": not a sweep record; choose another -o DIR");
    if (*plan != p.identity)
        throw ConfigError("-o " + args.output + ": holds a different sweep (other scene, values, seeds or "
                          "--steps); choose another -o DIR, or repeat the command that made it");
    if (!args.resume && !args.merge)
        throw ConfigError("-o " + args.output + ": already holds this sweep; add --resume to continue it (finished "
                          "runs are kept), or --merge to rebuild summary.csv");
    return true;
}

void writeSweepRecord(const SweepArgs& args, const Prepared& p, const fs::path& dir) {
    std::string text = "{\n";
    text += "  \"plan\": " + jsonQuoted(p.identity) + ",\n";
    text += fmt::format("  \"runs\": {},\n", p.plan.runs.size());
    text += fmt::format("  \"seeds\": {},\n  \"seed\": {},\n", p.plan.seeds, p.plan.seed);
    text += "  \"scene\": " + jsonQuoted(args.scene) + ",\n";
    std::string vary;
    for (const auto& a : p.plan.axes) vary += (vary.empty() ? "" : " ") + a.spec;
    text += "  \"vary\": " + jsonQuoted(vary) + ",\n";
    text += "  \"program_version\": " + jsonQuoted(kVersion) + "\n}\n";
    writeFileAtomically((dir / "sweep.json").string(), text);
}

const char* signalName(int signal) {
    const char* name = ::sigdescr_np(signal);
    return name != nullptr ? name : "unknown signal";
}

/// The last non-empty line of a log, for a run that died without a word.
std::string lastLine(const fs::path& path) {
    std::ifstream in(path);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last.size() > 300 ? last.substr(0, 300) + "…" : last;
}

/// Whether the finished runs end at different simulated times: a fixed step count with a dt of
/// their own (dt = "auto" follows the stiffness). Two ok runs differ when their sim_time is further
/// apart than the largest dt among the runs (runs of one time.duration end within a step of it,
/// ceil(duration/dt) steps, so they never count), unless the sweep varies the length itself.
/// Returns the warning's text, "" when they agree.
std::string simTimeSpread(const Plan& plan, const std::vector<std::optional<RunRecord>>& records) {
    for (const Axis& axis : plan.axes)
        if (axis.key == "time.duration" || axis.key == "time.steps") return ""; // the point of the sweep
    const auto value = [](const RunRecord& r, const char* key) -> std::optional<double> {
        const auto it = r.metrics.find(key);
        if (it == r.metrics.end()) return std::nullopt;
        return std::strtod(it->second.c_str(), nullptr);
    };
    std::optional<std::size_t> low, high;
    double largest_dt = 0.0;
    for (std::size_t i = 0; i < records.size(); ++i) {
        if (!records[i] || records[i]->status != "ok") continue;
        const auto t = value(*records[i], "sim_time");
        if (!t) continue;
        largest_dt = std::max(largest_dt, value(*records[i], "dt").value_or(0.0));
        if (!low || *t < *value(*records[*low], "sim_time")) low = i;
        if (!high || *t > *value(*records[*high], "sim_time")) high = i;
    }
    if (!low) return "";
    const double t0 = *value(*records[*low], "sim_time"), t1 = *value(*records[*high], "sim_time");
    if (!(t1 - t0 > largest_dt)) return "";
    return fmt::format("the runs end at different simulated times: sim_time {:.6g} s (run {}) to {:.6g} s (run {}); "
                       "with a fixed step count each run's dt sets its end (dt = \"auto\" follows the stiffness). "
                       "Compare like with like: give the length as time.duration (e.g. --set time.duration={:.6g})",
                       t0, plan.runs[*low].name, t1, plan.runs[*high].name, t0);
}

/// The sweep's own progress line on stderr (a terminal only): runs done, failed, time left.
class SweepProgress {
public:
    /// `already`: runs finished before this process started (a resume), left out of the rate.
    SweepProgress(std::int64_t total, std::int64_t already, bool enabled)
        : m_total(total), m_already(already), m_enabled(enabled && total > 0) {}
    void draw(std::int64_t done, std::int64_t failed, std::int64_t running, bool force = false) {
        if (!m_enabled) return;
        const auto now = std::chrono::steady_clock::now();
        if (!force && m_drawn && now - m_last < std::chrono::milliseconds(200)) return;
        m_last = now;
        m_drawn = true;
        const double elapsed = std::chrono::duration<double>(now - m_start).count();
        const std::int64_t now_done = done - m_already;
        const double left =
            now_done > 0 ? elapsed / static_cast<double>(now_done) * static_cast<double>(m_total - done) : 0.0;
        constexpr int kWidth = 30;
        std::string bar(static_cast<std::size_t>(kWidth * done / m_total), '#');
        bar.resize(kWidth, '.');
        fmt::print(stderr, "\rsweep [{}] {}/{} runs, {} failed, {} running, {} left\033[K", bar, done, m_total,
                   failed, running, now_done > 0 ? fmt::format("{:.0f} s", left) : std::string("?"));
        std::fflush(stderr);
    }
    /// Clears the line so that a message can be printed in its place.
    void clear() {
        if (m_enabled && m_drawn) fmt::print(stderr, "\r\033[K");
    }
    void finish() {
        if (m_enabled && m_drawn) fmt::print(stderr, "\n");
        m_drawn = false;
    }

private:
    std::int64_t m_total, m_already;
    bool m_enabled;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now(), m_last = m_start;
};

int sweepCommand(const SweepArgs& args) {
    if (!args.worker.empty()) {
        WorkerArgs worker;
        worker.run_dir = args.worker;
        worker.backend = args.backend.empty() ? "serial" : args.backend;
        worker.threads = std::max(1, args.threads_per_run);
        worker.force = args.force;
        worker.reorder_every = args.reorder_every;
        worker.trajectory = std::find(args.keep.begin(), args.keep.end(), "trajectory") != args.keep.end();
        worker.parent = args.parent;
        return runWorker(worker);
    }
    // First of all, so that a Ctrl-C is never the default's instant death (child_process.hpp).
    installSweepStopHandlers();
    const auto stopping = [] { return sweepStopCount() > 0; };
    const auto stopped = [](const std::string& what) {
        fmt::print(stderr, "particles sweep: stopped by signal {}{}\n", sweepStopSignal(), what);
        return 128 + sweepStopSignal();
    };
    if (args.merge && args.dry_run) throw ConfigError("--merge and --dry-run: give one of them");
    if (args.merge && !args.shard.empty()) throw ConfigError("--merge gathers every shard: leave --shard out");
    if (args.jobs < 0) throw ConfigError("--jobs: must be >= 1");
    if (args.threads_per_run < 0) throw ConfigError("--threads-per-run: must be >= 1");

    const Prepared p = prepare(args);
    if (stopping()) return stopped(" before anything was written");
    if (args.threads_per_run > 0) {
        // What every run will ask for: refused here, before any file is written, not once per run.
        const std::string backend = !args.backend.empty()          ? args.backend
                                    : args.threads_per_run == 1 ? std::string("serial")
                                                                : availableBackends().front();
        try {
            (void)makeExecutor(backend, args.threads_per_run);
        } catch (const ConfigError& e) {
            std::string what = e.what();
            if (what.rfind("--threads", 0) == 0) what.replace(0, std::string("--threads").size(), "--threads-per-run");
            throw ConfigError(what);
        }
    }
    const Plan& plan = p.plan;
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < plan.runs.size(); ++i)
        if (p.shard.contains(plan.runs[i].index)) mine.push_back(i);

    if (args.dry_run) {
        fmt::print("particles sweep: {} runs{}\n", plan.runs.size(),
                   p.shard.count > 1 ? fmt::format(" ({} in shard {}/{})", mine.size(), p.shard.index, p.shard.count)
                                     : std::string());
        for (std::size_t i : mine) fmt::print("{}  {}\n", plan.runs[i].name, describeRun(plan, plan.runs[i]));
        return 0;
    }
    if (args.output.empty()) throw ConfigError("sweep: give the output folder with -o DIR");

    const fs::path dir(args.output);
    const fs::path runs_dir = dir / "runs";
    // A folder being swept by another process is refused before it is read.
    const bool lock = p.shard.count == 1, locked = lock && fs::is_directory(dir);
    if (locked) lockSweepFolder(dir);
    const bool existing = checkFolder(args, p, dir);
    {
        std::error_code ec;
        fs::create_directories(runs_dir, ec);
        if (ec) throw IoError("cannot create '" + runs_dir.string() + "': " + ec.message());
    }
    if (lock && !locked) lockSweepFolder(dir); // a new folder: once (flock is per open file)
    if (!existing) writeSweepRecord(args, p, dir);
    const std::string summary = (dir / "summary.csv").string();

    std::vector<std::optional<RunRecord>> records(plan.runs.size());
    const auto loadRecords = [&] {
        for (std::size_t i = 0; i < plan.runs.size(); ++i)
            records[i] = readRecord((runs_dir / plan.runs[i].name / "metrics.json").string());
    };
    loadRecords();

    if (args.merge) {
        writeSummary(summary, plan, records);
        if (const std::string spread = simTimeSpread(plan, records); !spread.empty())
            fmt::print(stderr, "particles sweep: warning: {}\n", spread);
        std::vector<std::string> missing;
        for (std::size_t i = 0; i < plan.runs.size(); ++i)
            if (!records[i]) missing.push_back(plan.runs[i].name);
        if (!missing.empty()) {
            std::string some;
            for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 5); ++i) some += " " + missing[i];
            fmt::print(stderr, "particles sweep: {} of {} runs have no result yet:{}{}; summary.csv lists them as pending\n",
                       missing.size(), plan.runs.size(), some, missing.size() > 5 ? " …" : "");
            return 1;
        }
        if (!args.quiet) fmt::print("particles sweep: {} runs merged into {}\n", plan.runs.size(), summary);
        return 0;
    }

    std::vector<std::size_t> todo;
    for (std::size_t i : mine)
        if (!records[i]) todo.push_back(i);

    const int cpus = usableCpus();
    int jobs = args.jobs, threads = args.threads_per_run;
    const int pending = static_cast<int>(std::max<std::size_t>(todo.size(), 1));
    if (jobs == 0 && threads == 0) jobs = std::min(cpus, pending);
    if (jobs == 0) jobs = std::max(1, std::min(pending, cpus / threads));
    if (threads == 0) threads = std::max(1, cpus / jobs);
    const std::string backend =
        !args.backend.empty() ? args.backend : (threads == 1 ? std::string("serial") : availableBackends().front());
    if (backend == "serial" && args.threads_per_run == 0) threads = 1;

    if (!args.quiet) {
        fmt::print("particles sweep: {} runs{}{}, {} to do, {} at once x {} {} thread{} -> {}\n", plan.runs.size(),
                   plan.seeds > 1 ? fmt::format(" ({} combinations x {} seeds)",
                                                plan.runs.size() / static_cast<std::size_t>(plan.seeds), plan.seeds)
                                  : std::string(),
                   p.shard.count > 1 ? fmt::format(", shard {}/{} has {}", p.shard.index, p.shard.count, mine.size())
                                     : std::string(),
                   todo.size(), jobs, threads, backend, threads == 1 ? "" : "s", dir.string());
        std::fflush(stdout);
    }

    const std::string exe = selfExecutable();
    blockChildSignal();
    struct Running {
        pid_t pid;
        std::size_t run;
    };
    std::vector<Running> running;
    std::size_t next = 0;
    std::int64_t done = static_cast<std::int64_t>(mine.size() - todo.size()), failed = 0;
    for (std::size_t i : mine)
        if (records[i] && records[i]->status != "ok") ++failed;
    int forwarded = 0; // stop signals passed on to the runs: 1 = SIGTERM, 2 = SIGKILL
    SweepProgress progress(static_cast<std::int64_t>(mine.size()), done, !args.quiet && stderrIsTerminal());
    writeSummary(summary, plan, records); // there from the start: finished runs, the rest pending
    auto last_summary = std::chrono::steady_clock::now();
    bool summary_stale = false;
    // A run's line goes to stdout only once summary.csv holds its result: whenever the sweep
    // ends (a signal, a kill -9), stdout never claims a run that the file lists as pending.
    std::vector<std::string> unprinted;
    const auto printLines = [&] {
        if (unprinted.empty()) return;
        progress.clear();
        for (const auto& line : unprinted) fmt::print("{}", line);
        std::fflush(stdout);
        unprinted.clear();
    };
    bool warned_sim_time = false;
    const auto checkSimTime = [&] {
        if (warned_sim_time) return;
        if (const std::string spread = simTimeSpread(plan, records); !spread.empty()) {
            progress.clear();
            fmt::print(stderr, "particles sweep: warning: {}\n", spread);
            warned_sim_time = true;
        }
    };
    checkSimTime(); // a resume: the runs it keeps

    while (true) {
        if (stopping() && forwarded < std::min(sweepStopCount(), 2)) {
            // The first signal lets each run stop at its next block of steps; a second one means
            // now. Either way the runs are unfinished and --resume redoes them.
            forwarded = std::min(sweepStopCount(), 2);
            for (const auto& r : running) ::kill(r.pid, forwarded == 1 ? SIGTERM : SIGKILL);
        }
        while (!stopping() && next < todo.size() && static_cast<int>(running.size()) < jobs) {
            const std::size_t i = todo[next++];
            const fs::path run_dir = runs_dir / plan.runs[i].name;
            std::error_code ec;
            fs::remove_all(run_dir, ec); // what an interrupted attempt left
            fs::create_directories(run_dir, ec);
            if (ec) throw IoError("cannot create '" + run_dir.string() + "': " + ec.message());
            writeFileAtomically((run_dir / "scene.toml").string(), p.sceneText(plan.runs[i]));
            writeFileAtomically((run_dir / "params.json").string(), paramsJson(plan, plan.runs[i]));
            std::vector<std::string> argv = {exe,
                                             "sweep",
                                             "--worker",
                                             run_dir.string(),
                                             "--backend",
                                             backend,
                                             "--threads-per-run",
                                             std::to_string(threads),
                                             "--reorder-every",
                                             std::to_string(args.reorder_every),
                                             "--parent",
                                             std::to_string(::getpid())};
            if (args.force) argv.push_back("--force");
            for (const auto& k : args.keep) argv.insert(argv.end(), {"--keep", k});
            running.push_back({spawnChild(argv, (run_dir / "log.txt").string()), i});
        }
        if (running.empty()) break;

        for (std::size_t k = 0; k < running.size();) {
            const auto exit = pollChild(running[k].pid);
            if (!exit) {
                ++k;
                continue;
            }
            const std::size_t i = running[k].run;
            running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
            const RunSpec& run = plan.runs[i];
            const fs::path run_dir = runs_dir / run.name;
            auto record = readRecord((run_dir / "metrics.json").string());
            if (!record) {
                // Stopped by the sweep (SIGTERM, or SIGKILL at a second signal; also one that
                // crashed meanwhile): unfinished, --resume redoes it.
                if (stopping()) continue;
                // It died without a result (a crash, the OOM killer, someone's kill): a failed run.
                RunRecord r;
                r.run = run.name;
                r.status = "error";
                r.exit_code = exit->code;
                r.backend = backend;
                r.threads = threads;
                r.message = exit->signal != 0
                                ? fmt::format("killed by signal {} ({})", exit->signal, signalName(exit->signal))
                                : fmt::format("ended with exit status {} and no result", exit->code);
                if (const std::string last = lastLine(run_dir / "log.txt"); !last.empty()) r.message += "; log: " + last;
                writeRecord((run_dir / "metrics.json").string(), r);
                record = std::move(r);
            }
            ++done;
            if (record->status != "ok") ++failed;
            if (!args.quiet) {
                const auto wall = record->metrics.find("wall_s");
                const auto warnings = record->metrics.find("warnings");
                const bool warned = warnings != record->metrics.end() && warnings->second != "0";
                std::string note;
                if (record->status != "ok") note = "\n    " + record->message;
                else if (warned) note = fmt::format("\n    {} warning{}, the first: {}", warnings->second,
                                                    warnings->second == "1" ? "" : "s", record->message);
                unprinted.push_back(fmt::format(
                    "[{}/{}] {} {}{}  {}{}\n", done, mine.size(), run.name, record->status,
                    wall != record->metrics.end() ? fmt::format(" {:.2f} s", std::stod(wall->second)) : "",
                    describeRun(plan, run), note));
            }
            records[i] = std::move(record);
            summary_stale = true;
        }
        // Keep summary.csv current, but at most once a second (a big sweep of short runs); the
        // lines of the runs it now holds follow it.
        if (summary_stale && std::chrono::steady_clock::now() - last_summary > std::chrono::seconds(1)) {
            writeSummary(summary, plan, records);
            last_summary = std::chrono::steady_clock::now();
            summary_stale = false;
            printLines();
            checkSimTime();
        }
        progress.draw(done, failed, static_cast<std::int64_t>(running.size()));
        if (!running.empty()) waitForChild(200);
    }
    progress.finish();

    // Other shards write into the same folder: take their results too.
    if (p.shard.count > 1) loadRecords();
    writeSummary(summary, plan, records);
    printLines();
    checkSimTime();

    std::int64_t ok = 0, unstable = 0, errors = 0, left = 0;
    for (std::size_t i : mine) {
        if (!records[i]) ++left;
        else if (records[i]->status == "ok") ++ok;
        else if (records[i]->status == "unstable") ++unstable;
        else ++errors;
    }
    if (stopping()) return stopped(fmt::format("; {} runs unfinished; continue with --resume", left));
    if (!args.quiet)
        fmt::print("particles sweep: {} ok, {} unstable, {} failed; {}\n", ok, unstable, errors, summary);
    return 0;
}

} // namespace

Subcommand addSweepCommand(CLI::App& app) {
    auto args = std::make_shared<SweepArgs>();
    auto* cmd = app.add_subcommand("sweep", "run every combination of --vary values; one folder per run; DIR/summary.csv");
    cmd->add_option("scene", args->scene, "scene file (TOML)");
    cmd->add_option("--vary", args->vary,
                    "KEY=V1,V2,… or KEY=lin:START:STOP:COUNT or KEY=log:START:STOP:COUNT (repeatable: every "
                    "combination)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("-o,--output", args->output, "sweep folder: runs/<index>-<hash>/, summary.csv");
    cmd->add_option("--seeds", args->seeds, "repeat each combination with K seeds (default 1)")->check(CLI::PositiveNumber);
    cmd->add_option("--seed", args->seed, "the sweep's seed S: group g of replicate r gets S + r*G + g (default 1)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--jobs", args->jobs, "runs at once (default: fill the CPUs)")->check(CLI::PositiveNumber);
    cmd->add_option("--threads-per-run", args->threads_per_run, "threads of each run (default: CPUs / jobs)")
        ->check(CLI::PositiveNumber);
    std::string backends;
    for (const auto& b : availableBackends()) backends += (backends.empty() ? "" : "|") + b;
    cmd->add_option("--backend", args->backend, "backend of every run: " + backends +
                                                    " (default: serial for 1 thread per run, else " +
                                                    availableBackends().front() + ")");
    cmd->add_option("--set", args->sets, "override a scene value in every run: KEY=VALUE (repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--steps", args->steps, "steps of every run (default: time.steps of the scene)");
    cmd->add_option("--keep", args->keep, "also keep in each run folder: trajectory (its H5MD file)")
        ->check(CLI::IsMember({"trajectory"}))
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--shard", args->shard, "run only the runs j with j mod N = I (e.g. a Slurm array task)");
    cmd->add_flag("--resume", args->resume, "continue the sweep in DIR: keep finished runs, redo unfinished ones");
    cmd->add_flag("--merge", args->merge, "run nothing: rebuild DIR/summary.csv from the run folders (after shards)");
    cmd->add_flag("--dry-run", args->dry_run, "list the runs; run and write nothing");
    cmd->add_flag("--force", args->force, "run even with a dt above the stable limit (with a warning)");
    cmd->add_option("--reorder-every", args->reorder_every, "steps between sorting the arrays by grid cell (0 = never)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("-q,--quiet", args->quiet, "no progress bar, no line per run");
    // The child's side (sweep/sweep_worker.hpp): not for users, so not in --help.
    cmd->add_option("--worker", args->worker, "run one run folder (internal)")->group("");
    cmd->add_option("--parent", args->parent, "the sweep's pid (internal)")->group("");
    return {cmd, [args] { return sweepCommand(*args); }};
}

} // namespace particles::app
