#include "accuracy/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include <fmt/core.h>

namespace particles::app::accuracy {

namespace {

std::string number(double v) {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return fmt::format("{:.6g}", v);
}

std::string field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

void line(std::ostream& out, const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) out << (i ? "," : "") << field(fields[i]);
    out << "\n";
}

} // namespace

std::vector<std::string> allMetrics() {
    std::vector<std::string> out;
    for (const auto& s : makeScenarios(false))
        for (const auto& m : s->metrics())
            if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
    out.push_back("position_vs_base");
    return out;
}

std::vector<std::string> csvColumns() {
    std::vector<std::string> c = {"scene", "variant", "steps_per_contact"};
    for (const auto& m : allMetrics()) c.push_back("error_" + m);
    for (const char* s : {"cost_s_per_sim_s", "cost_min_s_per_sim_s", "cost_max_s_per_sim_s", "particle_steps_per_s", "dt",
                          "particles", "steps", "status", "sets", "backend", "threads", "message"})
        c.push_back(s);
    return c;
}

void writeCsv(std::ostream& out, const std::vector<Row>& rows, const std::string& backend, int threads) {
    line(out, csvColumns());
    const auto metrics = allMetrics();
    for (const Row& r : rows) {
        std::vector<std::string> f = {r.scene, r.variant, std::to_string(r.steps_per_contact)};
        for (const auto& m : metrics) {
            const auto it = r.errors.find(m);
            f.push_back(it == r.errors.end() ? "" : number(it->second));
        }
        for (double v : {r.cost_median, r.cost_min, r.cost_max, r.particle_steps_per_s}) f.push_back(number(v));
        f.push_back(fmt::format("{:.9g}", r.dt));
        f.push_back(std::to_string(r.particles));
        f.push_back(std::to_string(r.steps));
        f.push_back(r.status);
        f.push_back(r.sets);
        f.push_back(backend);
        f.push_back(std::to_string(threads));
        f.push_back(r.message);
        line(out, f);
    }
}

void writeEnergyCsv(std::ostream& out, const std::vector<Row>& rows) {
    line(out, {"scene", "variant", "steps_per_contact", "t_over_tc", "value"});
    for (const Row& r : rows)
        for (const auto& p : r.series)
            line(out, {r.scene, r.variant, std::to_string(r.steps_per_contact), fmt::format("{:.6g}", p[0]),
                       fmt::format("{:.6g}", p[1])});
}

const std::vector<Target>& targets() {
    static const std::vector<Target> t = {
        {"restitution within 1 % (pair)", "S1_pair", "restitution", 1e-2},
        {"restitution within 0.1 % (pair)", "S1_pair", "restitution", 1e-3},
        {"restitution within 1 % (wall)", "S2_wall", "restitution", 1e-2},
        {"energy drift within 1e-3 (gas)", "S3_gas", "energy", 1e-3},
        {"energy drift within 1e-5 (gas)", "S3_gas", "energy", 1e-5},
        {"floor force within 1e-4 of weight (column)", "S4_column", "floor_force", 1e-4},
        {"floor force within 1e-4 of weight (pile)", "S4_pile", "floor_force", 1e-4},
        {"position error within 0.1 R at 50 t_c", "S5_collapse", "rms_gap_50tc", 0.1},
        {"statistics within the reference spread", "S5_collapse", "stats_sigma", 1.0},
    };
    return t;
}

std::vector<TargetResult> evaluateTargets(const std::vector<Row>& rows) {
    std::vector<TargetResult> out;
    for (const Target& t : targets()) {
        TargetResult r{t, nullptr, nullptr};
        for (const Row& row : rows) {
            if (row.scene != t.scene || row.status != "ok") continue;
            // The clamp is another model with another reference, and consistency runs must merely
            // agree: neither competes for the same physics.
            const Variant& v = findVariant(row.variant);
            if (v.kind != VariantKind::Compare || v.clamp) continue;
            const auto it = row.errors.find(t.metric);
            // Quiet comparisons: a NaN error or cost (never measured) is simply not a candidate.
            if (it == row.errors.end() || !std::islessequal(it->second, t.tolerance) || std::isnan(row.cost_median)) continue;
            if (!r.cheapest || row.cost_median < r.cheapest->cost_median) r.cheapest = &row;
            // What the default needs: when the two costs overlap, the choice of variant is noise.
            if (row.variant == "float32" && (!r.baseline || row.cost_median < r.baseline->cost_median)) r.baseline = &row;
        }
        out.push_back(r);
    }
    return out;
}

std::string targetTable(const std::vector<TargetResult>& results, bool markdown) {
    std::string out;
    const char* head[] = {"target", "cheapest variant", "N_c", "error", "cost (s per simulated s)", "float32 (default) needs"};
    if (markdown) {
        out += fmt::format("| {} | {} | {} | {} | {} | {} |\n|---|---|---|---|---|---|\n", head[0], head[1], head[2], head[3],
                           head[4], head[5]);
    } else {
        out += fmt::format("{:<44} {:<22} {:>5} {:>10} {:>34}   {}\n", head[0], head[1], head[2], head[3], head[4], head[5]);
    }
    auto cost = [](const Row& c) { return fmt::format("{:.3g} ({:.3g}-{:.3g})", c.cost_median, c.cost_min, c.cost_max); };
    for (const TargetResult& r : results) {
        std::string variant = "none reached", nc, err, price, fallback = r.cheapest ? "not reached" : "";
        if (r.cheapest) {
            const Row& c = *r.cheapest;
            variant = c.variant;
            nc = std::to_string(c.steps_per_contact);
            err = fmt::format("{:.2e}", c.errors.at(r.target.metric));
            price = cost(c);
        }
        if (r.baseline) fallback = fmt::format("N_c {}, {}", r.baseline->steps_per_contact, cost(*r.baseline));
        if (markdown)
            out += fmt::format("| {} | {} | {} | {} | {} | {} |\n", r.target.label, variant, nc, err, price, fallback);
        else
            out += fmt::format("{:<44} {:<22} {:>5} {:>10} {:>34}   {}\n", r.target.label, variant, nc, err, price, fallback);
    }
    return out;
}

} // namespace particles::app::accuracy
