#pragma once
// `particles run --metrics FILE.json`: the end-of-run record for workflow tools, one JSON object
// (schema: docs/run-metrics.schema.json; fields: docs/run.md, "Metrics for batch jobs"). The
// "metrics" object has the sweep's metric columns (sweep/run_record.hpp), so a run and a sweep
// run are read the same way.

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "particles/build_info.hpp"

namespace particles::app {

struct RunMetrics {
    std::string status = "ok";       ///< ok | unstable | stopped
    int exit_code = 0;               ///< the exit status `run` returns with it
    std::string message;             ///< why it is unstable or stopped ("" when ok)
    std::string scene_file;          ///< as given (or the --resume trajectory)
    std::string scene_toml;          ///< the resolved scene (sceneToToml)
    std::string backend;
    int threads = 0;
    double dt = 0.0;
    std::int64_t first_step = 0, last_step = 0, target_step = 0;
    std::string trajectory;          ///< "" without one
    std::int64_t frames = 0;
    std::uint64_t state_hash = 0;    ///< stateHash() of the last state (0 when unstable)
    double wall_s = 0.0;
    std::vector<std::pair<std::string, double>> phases; ///< run's phase table: stage, seconds
    std::vector<std::string> warnings;
    std::map<std::string, std::string> metrics;         ///< column → number text (sweep::finalMetrics)
    std::vector<BuildField> build;
};

/// Writes `m` to `path` through a temporary file and a rename. Throws IoError.
void writeRunMetrics(const std::string& path, const RunMetrics& m);

} // namespace particles::app
