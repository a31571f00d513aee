#include "sweep/sweep_plan.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include <fmt/core.h>

#include "particles/errors.hpp"

namespace particles::app::sweep {

namespace {

std::string trim(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    while (!s.empty() && space(s.front())) s.remove_prefix(1);
    while (!s.empty() && space(s.back())) s.remove_suffix(1);
    return std::string(s);
}

/// A whole number of the item (strtod: the whole text or nothing).
bool parseNumber(const std::string& text, double& out) {
    if (text.empty()) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtod(text.c_str(), &end);
    return errno == 0 && end == text.c_str() + text.size() && std::isfinite(out);
}

/// The TOML text of a generated value: 15 significant digits, whole numbers as integers.
std::string rangeValueText(double value) {
    double rounded = std::strtod(fmt::format("{:.15g}", value).c_str(), nullptr);
    if (rounded == 0.0) rounded = 0.0; // no "-0"
    if (std::fabs(rounded) < 1e15 && rounded == std::floor(rounded))
        return fmt::format("{}", static_cast<std::int64_t>(rounded));
    return fmt::format("{}", rounded); // shortest text that reads back the same double
}

} // namespace

std::vector<std::string> splitTopLevel(std::string_view text, char separator) {
    std::vector<std::string> parts;
    int depth = 0;
    char quote = 0;
    std::size_t start = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quote != 0) {
            if (c == '\\' && quote == '"' && i + 1 < text.size()) ++i;
            else if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
            quote = c;
        } else if (c == '[' || c == '{') {
            ++depth;
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        } else if (c == separator && depth == 0) {
            parts.push_back(trim(text.substr(start, i - start)));
            start = i + 1;
        }
    }
    parts.push_back(trim(text.substr(start)));
    return parts;
}

std::vector<std::string> expandItem(std::string_view item_view) {
    const std::string item = trim(item_view);
    const bool lin = item.rfind("lin:", 0) == 0, log = item.rfind("log:", 0) == 0;
    if (!lin && !log) return {item};

    const auto bad = [&](const std::string& why) {
        return ConfigError("'" + item + "': " + why + " (expected " + item.substr(0, 3) + ":START:STOP:COUNT)");
    };
    std::vector<std::string> fields;
    for (std::size_t pos = 4;;) {
        const std::size_t colon = item.find(':', pos);
        fields.push_back(trim(item.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos)));
        if (colon == std::string::npos) break;
        pos = colon + 1;
    }
    if (fields.size() != 3) throw bad(fmt::format("{} fields", fields.size()));
    double start = 0, stop = 0, count_value = 0;
    if (!parseNumber(fields[0], start)) throw bad("START '" + fields[0] + "' is not a number");
    if (!parseNumber(fields[1], stop)) throw bad("STOP '" + fields[1] + "' is not a number");
    if (!parseNumber(fields[2], count_value) || count_value != std::floor(count_value) || count_value < 1 ||
        count_value > static_cast<double>(kMaxRuns))
        throw bad("COUNT '" + fields[2] + "' is not a whole number from 1 to " + std::to_string(kMaxRuns));
    const auto count = static_cast<std::int64_t>(count_value);
    if (log && !(start > 0 && stop > 0)) throw bad("log needs START > 0 and STOP > 0");

    std::vector<std::string> values;
    values.reserve(static_cast<std::size_t>(count));
    for (std::int64_t i = 0; i < count; ++i) {
        // Both ends exact: the first value is START and the last is STOP, whatever the rounding.
        const double f = count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(count - 1);
        double v = 0.0;
        if (i == 0) v = start;
        else if (i == count - 1) v = stop;
        else if (lin) v = start + f * (stop - start);
        else v = std::pow(10.0, std::log10(start) + f * (std::log10(stop) - std::log10(start)));
        values.push_back(rangeValueText(v));
    }
    return values;
}

Axis parseVary(const std::string& text) {
    const std::size_t eq = text.find('=');
    Axis axis;
    axis.spec = text;
    axis.key = trim(eq == std::string::npos ? std::string_view() : std::string_view(text).substr(0, eq));
    if (eq == std::string::npos || axis.key.empty())
        throw ConfigError("--vary '" + text + "': expected KEY=V1,V2,… (or KEY=lin:START:STOP:COUNT, KEY=log:…)");
    const std::string list = trim(std::string_view(text).substr(eq + 1));
    if (list.empty()) throw ConfigError("--vary '" + text + "': the list of values is empty");
    for (const std::string& item : splitTopLevel(list, ',')) {
        if (item.empty()) throw ConfigError("--vary '" + text + "': an empty value in the list");
        try {
            for (std::string& v : expandItem(item)) axis.values.push_back(std::move(v));
        } catch (const ConfigError& e) {
            throw ConfigError("--vary '" + text + "': " + e.what());
        }
    }
    return axis;
}

Shard parseShard(const std::string& text) {
    const std::size_t slash = text.find('/');
    const auto bad = [&](const std::string& why) { return ConfigError("--shard '" + text + "': " + why); };
    if (slash == std::string::npos) throw bad("expected I/N, e.g. 0/4");
    const std::string i_text = trim(std::string_view(text).substr(0, slash));
    const std::string n_text = trim(std::string_view(text).substr(slash + 1));
    const auto whole = [](const std::string& s, long& out) {
        if (s.empty() || s.size() > 9) return false;
        for (char c : s)
            if (c < '0' || c > '9') return false;
        out = std::stol(s);
        return true;
    };
    long i = 0, n = 0;
    if (!whole(i_text, i) || !whole(n_text, n)) throw bad("expected I/N with whole numbers, e.g. 0/4");
    if (n < 1) throw bad("N must be >= 1");
    if (i >= n) throw bad("I must be in 0…N-1 (0-based, as SLURM_ARRAY_TASK_ID)");
    return Shard{static_cast<int>(i), static_cast<int>(n)};
}

bool isSeedKey(std::string_view key) {
    const std::string k = trim(key);
    if (k.rfind("particles", 0) != 0) return false;
    const std::size_t dot = k.rfind('.');
    return dot != std::string::npos && trim(std::string_view(k).substr(dot + 1)) == "seed";
}

std::uint64_t fnv1a(std::string_view text, std::uint64_t hash) {
    for (const char c : text) {
        hash ^= static_cast<unsigned char>(c);
        hash *= 0x100000001b3ull;
    }
    return hash;
}

Plan makePlan(std::vector<Axis> axes, int seeds, std::int64_t seed, int group_count) {
    if (seeds < 1) throw ConfigError("--seeds: must be >= 1, got " + std::to_string(seeds));
    if (group_count < 1) throw ConfigError("the scene has no particle group to seed");
    if (seed < 0) throw ConfigError("--seed: must be >= 0, got " + std::to_string(seed));
    std::set<std::string> keys;
    std::int64_t combinations = 1;
    for (const Axis& axis : axes) {
        if (!keys.insert(axis.key).second)
            throw ConfigError("--vary " + axis.key + ": the key is varied twice; give all its values in one --vary");
        if (axis.values.empty()) throw ConfigError("--vary '" + axis.spec + "': the list of values is empty");
        combinations *= static_cast<std::int64_t>(axis.values.size());
        if (combinations > kMaxRuns) break;
    }
    const std::int64_t total = combinations * seeds;
    if (combinations > kMaxRuns || total > kMaxRuns)
        throw ConfigError(fmt::format("the sweep has more than {} runs", kMaxRuns));
    // The largest seed must stay a TOML integer (int64).
    const std::int64_t max_seed = seed + static_cast<std::int64_t>(seeds) * group_count;
    if (max_seed < seed) throw ConfigError("--seed: too large");

    Plan plan;
    plan.seeds = seeds;
    plan.seed = seed;
    plan.group_count = group_count;
    const int width = static_cast<int>(std::to_string(std::max<std::int64_t>(total - 1, 0)).size());
    plan.runs.reserve(static_cast<std::size_t>(total));
    std::vector<std::size_t> at(axes.size(), 0); // mixed-radix counter, last axis fastest
    for (std::int64_t c = 0; c < combinations; ++c) {
        for (int r = 0; r < seeds; ++r) {
            RunSpec run;
            run.index = c * seeds + r;
            run.replicate = r;
            run.seed = seed + static_cast<std::int64_t>(r) * group_count;
            std::string identity;
            for (std::size_t a = 0; a < axes.size(); ++a) {
                const std::string& v = axes[a].values[at[a]];
                run.values.push_back(v);
                run.overrides.push_back(axes[a].key + "=" + v);
                identity += axes[a].key + "=" + v + "\n";
            }
            for (int g = 0; g < group_count; ++g)
                run.overrides.push_back(fmt::format("particles[{}].seed={}", g, run.seed + g));
            identity += fmt::format("seed={}\n", run.seed);
            const std::uint64_t h = fnv1a(identity);
            run.name = fmt::format("{:0{}}-{:08x}", run.index, width, static_cast<std::uint32_t>(h ^ (h >> 32)));
            plan.runs.push_back(std::move(run));
        }
        for (std::size_t a = axes.size(); a-- > 0;) {
            if (++at[a] < axes[a].values.size()) break;
            at[a] = 0;
        }
    }
    plan.axes = std::move(axes);
    return plan;
}

} // namespace particles::app::sweep
