#include "sweep/run_record.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "particles/errors.hpp"

namespace particles::app::sweep {

const std::vector<std::string> kMetricColumns = {
    "warnings",       "particles",        "steps",        "dt",           "sim_time",
    "kinetic_energy", "potential_energy", "total_energy", "energy_drift", "max_overlap",
    "peak_overlap",   "contact_count",    "outflow",      "height_p99",   "max_height",   "surface_0",
    "surface_1",      "surface_2",        "surface_3",    "surface_4",    "surface_5",
    "surface_6",      "surface_7",        "com_height",   "max_speed",    "unstable_step",
    "unstable_particle", "wall_s",        "particle_steps_per_s",
};
const std::vector<std::string> kTimingColumns = {"wall_s", "particle_steps_per_s"};

namespace {

using Json = nlohmann::ordered_json;

/// A metric's number text (numberText) as a JSON number: integers stay integers, so that the
/// text read back (readFlatJson) is the one written.
Json jsonNumber(const std::string& text) { return text.empty() ? Json(nullptr) : Json::parse(text); }

/// JSON text of `value`; bytes that are not UTF-8 (a file name in another encoding) become U+FFFD
/// instead of an exception.
std::string dumpJson(const Json& value, int indent) {
    return value.dump(indent, ' ', false, Json::error_handler_t::replace);
}

} // namespace

std::string numberText(double value) {
    if (!std::isfinite(value)) return "";
    return fmt::format("{}", value);
}
std::string numberText(std::int64_t value) { return fmt::format("{}", value); }

void writeFileAtomically(const std::string& path, const std::string& text) {
    char host[256] = {};
    if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "host");
    const std::string tmp = fmt::format("{}.tmp.{}.{}", path, host, ::getpid());
    {
        errno = 0;
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (!out) {
            const int error = errno; // of the open or write that failed (a full disk, a removed folder)
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw IoError("cannot write '" + path + "': " + std::strerror(error != 0 ? error : EIO) + " (writing '" +
                          tmp + "', removed)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw IoError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
    }
}

void writeRecord(const std::string& path, const RunRecord& record) {
    Json json = {{"run", record.run},         {"status", record.status},   {"message", record.message},
                 {"exit_code", record.exit_code}, {"backend", record.backend}, {"threads", record.threads}};
    for (const std::string& column : kMetricColumns) {
        const auto it = record.metrics.find(column);
        json[column] = jsonNumber(it == record.metrics.end() ? std::string() : it->second);
    }
    writeFileAtomically(path, dumpJson(json, 2) + "\n");
}

std::optional<std::map<std::string, std::optional<std::string>>> readFlatJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    const Json json = Json::parse(in, nullptr, false);
    if (!json.is_object()) return std::nullopt; // also a parse error (a torn write)
    std::map<std::string, std::optional<std::string>> fields;
    for (const auto& [key, value] : json.items()) {
        if (value.is_string()) fields[key] = value.get<std::string>();
        else if (value.is_number_integer()) fields[key] = numberText(value.get<std::int64_t>());
        else if (value.is_number()) fields[key] = numberText(value.get<double>());
        else if (value.is_null()) fields[key] = std::nullopt;
        else return std::nullopt;
    }
    return fields;
}

std::string paramsJson(const Plan& plan, const RunSpec& run) {
    Json json = Json::object();
    for (std::size_t a = 0; a < plan.axes.size() && a < run.values.size(); ++a) {
        Json value = Json::parse(run.values[a], nullptr, false);
        json[plan.axes[a].key] = value.is_discarded() || value.is_object() ? Json(run.values[a]) : std::move(value);
    }
    json["seed"] = run.seed;
    return dumpJson(json, 2) + "\n";
}

std::string jsonQuoted(const std::string& text) { return dumpJson(Json(text), -1); }

std::optional<RunRecord> readRecord(const std::string& path) {
    const auto parsed = readFlatJson(path);
    if (!parsed) return std::nullopt;
    const auto& fields = *parsed;
    const auto text = [&](const char* key) -> std::optional<std::string> {
        const auto it = fields.find(key);
        return it == fields.end() ? std::nullopt : it->second;
    };
    RunRecord record;
    const auto status = text("status");
    if (!status || (*status != "ok" && *status != "unstable" && *status != "error")) return std::nullopt;
    record.status = *status;
    record.run = text("run").value_or("");
    record.message = text("message").value_or("");
    record.backend = text("backend").value_or("");
    record.exit_code = std::atoi(text("exit_code").value_or("0").c_str());
    record.threads = std::atoi(text("threads").value_or("0").c_str());
    for (const std::string& column : kMetricColumns)
        if (const auto v = text(column.c_str()); v && !v->empty()) record.metrics[column] = *v;
    // Written before max_height had its honest name (issue 14): the same number.
    if (const auto v = text("top_height"); v && !v->empty() && record.metrics.count("max_height") == 0)
        record.metrics["max_height"] = *v;
    return record;
}

std::string csvField(const std::string& text) {
    if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
    std::string out = "\"";
    for (const char c : text) {
        if (c == '"') out += "\"\"";
        else if (c == '\n' || c == '\r') out += ' ';
        else out += c;
    }
    return out + "\"";
}

void writeSummary(const std::string& path, const Plan& plan, const std::vector<std::optional<RunRecord>>& records) {
    std::string text = "index,run";
    // (Appending piecewise: GCC 12 warns falsely (-Wrestrict) about `text += "," + s`.)
    for (const Axis& axis : plan.axes) {
        text += ',';
        text += csvField(axis.key);
    }
    text += ",seed,status,message";
    for (const std::string& column : kMetricColumns) {
        text += ',';
        text += column;
    }
    text += "\n";
    for (std::size_t i = 0; i < plan.runs.size(); ++i) {
        const RunSpec& run = plan.runs[i];
        const RunRecord* record = i < records.size() && records[i] ? &*records[i] : nullptr;
        text += fmt::format("{},{}", run.index, run.name);
        for (const std::string& v : run.values) {
            text += ',';
            text += csvField(v);
        }
        text += fmt::format(",{},{},{}", run.seed, record ? record->status : "pending",
                            csvField(record ? record->message : ""));
        for (const std::string& column : kMetricColumns) {
            text += ",";
            if (record)
                if (const auto it = record->metrics.find(column); it != record->metrics.end()) text += it->second;
        }
        text += "\n";
    }
    writeFileAtomically(path, text);
}

} // namespace particles::app::sweep
