#include "run_metrics.hpp"

#include <sstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "sweep/run_record.hpp"
#include "sweep/sweep_plan.hpp"

namespace particles::app {

namespace {

/// The resolved scene without its comment lines (the first names the file it came from), so the
/// same scene gives the same hash wherever it lies.
std::string uncommented(const std::string& toml) {
    std::istringstream in(toml);
    std::string text;
    for (std::string line; std::getline(in, line);)
        if (line.empty() || line[0] != '#') text += line + '\n';
    return text;
}

} // namespace

void writeRunMetrics(const std::string& path, const RunMetrics& m) {
    using Json = nlohmann::ordered_json;
    Json metrics = Json::object();
    for (const std::string& column : sweep::kMetricColumns) {
        const auto it = m.metrics.find(column);
        metrics[column] = it == m.metrics.end() || it->second.empty() ? Json(nullptr) : Json::parse(it->second);
    }
    Json phases = Json::array();
    for (const auto& [name, seconds] : m.phases) phases.push_back({{"name", name}, {"seconds", seconds}});
    Json build = Json::object();
    for (const auto& [key, value] : m.build) build[key] = value;
    const Json json = {
        {"format", "particles run metrics"},
        {"format_version", 1},
        {"status", m.status},
        {"exit_code", m.exit_code},
        {"message", m.message},
        {"scene", {{"file", m.scene_file}, {"hash", fmt::format("{:016x}", sweep::fnv1a(uncommented(m.scene_toml)))},
                   {"resolved", m.scene_toml}}},
        {"run", {{"backend", m.backend}, {"threads", m.threads}, {"dt", m.dt}, {"first_step", m.first_step},
                 {"last_step", m.last_step}, {"target_step", m.target_step},
                 {"trajectory", m.trajectory.empty() ? Json(nullptr) : Json(m.trajectory)}, {"frames", m.frames}}},
        {"state_hash", m.status == "unstable" ? Json(nullptr) : Json(fmt::format("{:016x}", m.state_hash))},
        {"wall_s", m.wall_s},
        {"phases", phases},
        {"metrics", metrics},
        {"warnings", m.warnings},
        {"build", build},
    };
    sweep::writeFileAtomically(path, json.dump(2, ' ', false, Json::error_handler_t::replace) + "\n");
}

} // namespace particles::app
