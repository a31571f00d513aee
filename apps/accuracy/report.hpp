#pragma once
// What `particles accuracy` writes and prints: the CSV (one row per scene × variant × N_c), the
// energy time series for energy.png, and the target table (the cheapest variant that meets each
// tolerance: the answer to "what does accuracy cost").

#include <iosfwd>
#include <string>
#include <vector>

#include "accuracy/study.hpp"

namespace particles::app::accuracy {

/// Every error metric of every scene (the error_<metric> columns), in scene order, then the
/// consistency check's position_vs_base.
std::vector<std::string> allMetrics();

/// The CSV header fields: scene, variant, steps_per_contact, error_<metric>…, cost_s_per_sim_s,
/// cost_min_s_per_sim_s, cost_max_s_per_sim_s, particle_steps_per_s, then dt, particles, steps,
/// status, sets, backend, threads, message.
std::vector<std::string> csvColumns();
void writeCsv(std::ostream& out, const std::vector<Row>& rows, const std::string& backend, int threads);
/// scene, variant, steps_per_contact, t_over_tc, value (S3: relative energy error; S4: kinetic
/// energy per disk / (m g R)).
void writeEnergyCsv(std::ostream& out, const std::vector<Row>& rows);

struct Target {
    std::string label;
    std::string scene;
    std::string metric;
    double tolerance;
};
const std::vector<Target>& targets();

struct TargetResult {
    Target target;
    const Row* cheapest = nullptr;  ///< null: no variant reached it
    const Row* baseline = nullptr;  ///< the cheapest row of the engine's default (float32) that meets it
};
/// For each target, the cheapest (median cost) row of its scene with status ok whose error is
/// within the tolerance, among Compare variants that do not clamp.
std::vector<TargetResult> evaluateTargets(const std::vector<Row>& rows);

/// The target table as aligned text (terminal) or a Markdown table (README).
std::string targetTable(const std::vector<TargetResult>& results, bool markdown);

} // namespace particles::app::accuracy
