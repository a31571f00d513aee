#include "sweep/run_record.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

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

std::string jsonString(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
            else out += c;
        }
    }
    return out + "\"";
}

/// A reader for the one shape writeRecord produces: a flat object of strings, numbers, null.
class FlatJson {
public:
    explicit FlatJson(std::string text) : m_text(std::move(text)) {}

    /// key → value; strings unescaped, numbers as their text, null as nullopt.
    bool parse(std::map<std::string, std::optional<std::string>>& out) {
        skip();
        if (!eat('{')) return false;
        skip();
        if (eat('}')) return atEnd();
        while (true) {
            std::string key;
            skip();
            if (!string(key)) return false;
            skip();
            if (!eat(':')) return false;
            skip();
            std::optional<std::string> value;
            if (peek() == '"') {
                std::string s;
                if (!string(s)) return false;
                value = std::move(s);
            } else if (m_text.compare(m_at, 4, "null") == 0) {
                m_at += 4;
            } else {
                const std::size_t start = m_at;
                while (m_at < m_text.size() && std::strchr("+-0123456789.eE", m_text[m_at]) != nullptr) ++m_at;
                if (m_at == start) return false;
                value = m_text.substr(start, m_at - start);
            }
            out[key] = std::move(value);
            skip();
            if (eat(',')) continue;
            if (eat('}')) return atEnd();
            return false;
        }
    }

private:
    char peek() const { return m_at < m_text.size() ? m_text[m_at] : '\0'; }
    bool eat(char c) {
        if (peek() != c) return false;
        ++m_at;
        return true;
    }
    void skip() {
        while (m_at < m_text.size() && std::strchr(" \t\r\n", m_text[m_at]) != nullptr) ++m_at;
    }
    bool atEnd() {
        skip();
        return m_at == m_text.size();
    }
    bool string(std::string& out) {
        if (!eat('"')) return false;
        while (m_at < m_text.size()) {
            const char c = m_text[m_at++];
            if (c == '"') return true;
            if (c != '\\') {
                out += c;
                continue;
            }
            if (m_at >= m_text.size()) return false;
            const char e = m_text[m_at++];
            switch (e) {
            case '"': out += '"'; break;
            case '\\': out += '\\'; break;
            case '/': out += '/'; break;
            case 'n': out += '\n'; break;
            case 'r': out += '\r'; break;
            case 't': out += '\t'; break;
            case 'u': {
                if (m_at + 4 > m_text.size()) return false;
                const unsigned long code = std::strtoul(m_text.substr(m_at, 4).c_str(), nullptr, 16);
                m_at += 4;
                // writeRecord escapes only control characters this way.
                if (code < 0x80) out += static_cast<char>(code);
                else out += '?';
                break;
            }
            default: return false;
            }
        }
        return false;
    }

    std::string m_text;
    std::size_t m_at = 0;
};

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
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (!out) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw IoError("cannot write '" + tmp + "'");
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
    std::string text = "{\n";
    text += "  \"run\": " + jsonString(record.run) + ",\n";
    text += "  \"status\": " + jsonString(record.status) + ",\n";
    text += "  \"message\": " + jsonString(record.message) + ",\n";
    text += fmt::format("  \"exit_code\": {},\n", record.exit_code);
    text += "  \"backend\": " + jsonString(record.backend) + ",\n";
    text += fmt::format("  \"threads\": {}", record.threads);
    for (const std::string& column : kMetricColumns) {
        const auto it = record.metrics.find(column);
        const bool have = it != record.metrics.end() && !it->second.empty();
        text += ",\n  " + jsonString(column) + ": " + (have ? it->second : std::string("null"));
    }
    text += "\n}\n";
    writeFileAtomically(path, text);
}

std::optional<std::map<std::string, std::optional<std::string>>> readFlatJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream s;
    s << in.rdbuf();
    std::map<std::string, std::optional<std::string>> fields;
    if (!FlatJson(s.str()).parse(fields)) return std::nullopt;
    return fields;
}

std::string jsonQuoted(const std::string& text) { return jsonString(text); }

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
