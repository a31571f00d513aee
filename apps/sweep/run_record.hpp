#pragma once
// The result of one sweep run, as the run folder stores it (metrics.json) and as summary.csv
// shows it (one row per run).
//
// metrics.json is the run's complete marker: the worker writes it last, to a temporary file that
// it renames, so a folder either has a whole metrics.json (the run is finished: ok, unstable or
// error) or none (never started, or stopped midway: --resume redoes it). It is one flat JSON
// object; numbers are written in the shortest text that reads back the same double, and
// summary.csv copies that text, so a summary rebuilt from the folders (--merge) is byte-for-byte
// the one the sweep wrote.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sweep/sweep_plan.hpp"

namespace particles::app::sweep {

/// The metric columns, in summary.csv's order (after index, run, the axes, seed, status, message).
/// Every one is a number or empty (null): empty where the run did not get that far. docs/sweep.md
/// says the same for users.
///   warnings                   warnings the run printed (overlap monitor, dt, relax); the first
///                              is the message of an ok run, all are in its log.txt
///   particles, steps           disks; steps done (for an unstable run: up to the failing step)
///   dt                         the time step (unit: s; "auto" resolved)
///   sim_time                   simulated time at the end (unit: s)
///   kinetic_energy, potential_energy, total_energy   at the end (unit: J)
///   energy_drift               (E_end − E_0) / |E_0|, E the total energy (negative = dissipated)
///   max_overlap                largest overlap at the end (unit: m)
///   peak_overlap               largest overlap over the frames (every output.every steps)
///   contact_count              disk-disk contacts at the end
///   outflow                    disks removed through open sides (world.open) by the end; empty
///                              when the scene has none. The other columns cover the disks left
///   height_p99                 99th percentile of y + r over the disks at the end (nearest rank:
///                              the ⌈0.99·n⌉-th smallest): the pile's top, blind to the 1 % of
///                              disks that fly or bounce above it
///   max_height                 max over disks of y + r at the end (one flying disk sets it; it
///                              was `top_height` before issue 14; readRecord maps the old name)
///   surface_0 … surface_7      the surface profile: the world's width cut into kSurfaceBins equal
///                              bins by disk centre x (clamped into the world), the 99th
///                              percentile of y + r in each, as height_p99; empty for an empty bin
///   com_height                 mass-weighted mean y at the end (centre of mass)
///   max_speed                  fastest disk at the end (unit: m/s)
///   unstable_step, unstable_particle   where an unstable run failed
///   wall_s, particle_steps_per_s       timing (machine-dependent: every other column is physics)
extern const std::vector<std::string> kMetricColumns;
/// The bins of the surface profile (surface_0 … surface_<kSurfaceBins−1> in kMetricColumns).
inline constexpr int kSurfaceBins = 8;
/// The columns that depend on the machine, not on the physics.
extern const std::vector<std::string> kTimingColumns;

struct RunRecord {
    std::string run;                 ///< folder name
    std::string status;              ///< ok | unstable | error ("" = not finished)
    std::string message;             ///< why it is unstable or failed (one line)
    int exit_code = 0;               ///< the worker's exit status, or 128 + signal
    std::map<std::string, std::string> metrics; ///< column → number text; absent = null
    std::string backend;
    int threads = 0;
};

/// Writes `record` as one flat JSON object (atomically: temporary file + rename). Throws IoError.
void writeRecord(const std::string& path, const RunRecord& record);
/// Reads metrics.json; nullopt when the file is absent or not a whole record (a torn write of
/// some other tool: the run counts as unfinished).
std::optional<RunRecord> readRecord(const std::string& path);

/// A flat JSON object (the shape writeRecord writes: strings, numbers, null) as key → text
/// (nullopt for null); nullopt when the file is absent or not such an object.
std::optional<std::map<std::string, std::optional<std::string>>> readFlatJson(const std::string& path);

/// RUNDIR/params.json: the run's varied keys and its seed, one flat object
/// ({"contacts.stiffness": 200000, "seed": 2}), as signac's state points, so that other workflow
/// tools can index the runs. A value is a JSON number, boolean or array where its text is one,
/// else the string as given.
std::string paramsJson(const Plan& plan, const RunSpec& run);

/// `text` as a JSON string literal (quotes and escapes).
std::string jsonQuoted(const std::string& text);

/// Shortest text that reads back the same double; "" (null) for NaN and infinities.
std::string numberText(double value);
std::string numberText(std::int64_t value);

/// Writes summary.csv: header, then one row per run of the plan, in index order. A run without a
/// record gets status "pending". Written to a temporary file in the same folder and renamed, so
/// a reader never sees half a table. Throws IoError.
void writeSummary(const std::string& path, const Plan& plan, const std::vector<std::optional<RunRecord>>& records);

/// The text of a CSV field: quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text);

/// Writes `text` to `path` through a temporary file in the same folder (unique per host and
/// process, so shards on a shared file system do not collide) and a rename. Throws IoError.
void writeFileAtomically(const std::string& path, const std::string& text);

} // namespace particles::app::sweep
