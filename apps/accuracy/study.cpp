#include "accuracy/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "particles/errors.hpp"

namespace particles::app::accuracy {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Variant> makeCatalogue() {
    using K = VariantKind;
    // The study measures each choice against the seed's method, lagged dashpot velocity included
    // (docs/accuracy.md): the *_extrapolated rows are the engine's default dashpot velocity.
    const std::string f64 = "time.precision=float64", f32 = "time.precision=float32";
    const std::string lagged = "numerics.dashpot_velocity=lagged";
    return {
        {"float32", {f32, lagged}, K::Compare, false, "", "float32, displacement form, lagged dashpot, exact sqrt, force"},
        {"float64", {f64, lagged}, K::Compare, false, "", "float64 throughout, lagged dashpot"},
        {"float32_mixed", {"time.precision=mixed", lagged}, K::Compare, false, "",
         "precision mixed (the default): float64 positions, float32 for everything else; lagged dashpot"},
        {"float32_absolute", {f32, "numerics.state=absolute", lagged}, K::Compare, false, "",
         "float32 with absolute previous positions (the seed's form)"},
        {"float32_extrapolated", {f32, "numerics.dashpot_velocity=extrapolated"}, K::Compare, false, "",
         "dashpot sees v + a_prev*dt/2 (second order in e; the default)"},
        {"float64_extrapolated", {f64, "numerics.dashpot_velocity=extrapolated"}, K::Compare, false, "",
         "float64, extrapolated dashpot velocity"},
        {"float32_rsqrt", {f32, "numerics.sqrt=rsqrt", lagged}, K::Compare, false, "",
         "fast reciprocal sqrt (magic + 1 Newton), delta = S - d (the seed's way)"},
        {"float32_rsqrt_cf", {f32, "numerics.sqrt=rsqrt_cancellation_free", lagged}, K::Compare, false, "",
         "same rsqrt, delta = (S^2 - d^2)/(S + d)"},
        {"float32_rsqrt_newton", {f32, "numerics.sqrt=rsqrt_newton", lagged}, K::Compare, false, "",
         "rsqrt with a second Newton step, delta = S - d"},
        {"float32_impulse", {f32, "numerics.response=impulse", lagged}, K::Compare, false, "",
         "the seed's response: previous positions moved pair by pair (Gauss-Seidel impulses)"},
        {"float32_clamp", {f32, lagged}, K::Compare, true, "", "attractive dashpot tail cut, F = max(F, 0); against docs/numerics.md 2.2"},
        {"float64_clamp", {f64, lagged}, K::Compare, true, "", "float64, clamped; against docs/numerics.md 2.2"},
        {"velocity_verlet", {f64, "numerics.integrator=velocity_verlet", lagged}, K::Consistency, false, "float64",
         "consistency: must give float64 position Verlet's positions"},
        {"symplectic_euler", {f64, "numerics.integrator=symplectic_euler", lagged}, K::Consistency, false, "float64",
         "consistency: must give float64 position Verlet's positions"},
        {"rk4_standalone", {}, K::Standalone, false, "",
         "negative control: classical RK4 of the 1D head-on collision, outside the engine (no cost column)"},
    };
}

} // namespace

const std::vector<Variant>& variantCatalogue() {
    static const std::vector<Variant> catalogue = makeCatalogue();
    return catalogue;
}

const Variant& findVariant(const std::string& name) {
    for (const Variant& v : variantCatalogue())
        if (v.name == name) return v;
    std::string known;
    for (const Variant& v : variantCatalogue()) known += (known.empty() ? "" : ", ") + v.name;
    throw ConfigError("--variants: unknown variant '" + name + "'; known: " + known);
}

std::string tomlNumber(double value) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    std::string s(buffer);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

std::vector<std::string> Scenario::sets(const Variant& variant) const { return variant.sets; }

std::unique_ptr<Simulation> Scenario::build(const Variant& variant, int steps_per_contact, Executor& executor,
                                            const std::vector<std::string>& extra_sets) const {
    std::vector<std::string> overrides = sets(variant);
    overrides.push_back("time.dt=" + tomlNumber(dtFor(steps_per_contact)));
    overrides.insert(overrides.end(), extra_sets.begin(), extra_sets.end());
    const Scene scene = parseScene(sceneToml(), name() + " (particles accuracy)", overrides);
    SimulationOptions options;
    options.force_dt = true; // the coarse end of the grid is past the warning thresholds on purpose
    std::vector<std::string> warnings;
    return Simulation::create(scene, executor, options, &warnings);
}

Spread spread(std::vector<double> values) {
    Spread s;
    if (values.empty()) {
        s.median = s.min = s.max = kNaN;
        return s;
    }
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    s.min = values.front();
    s.max = values.back();
    return s;
}

EnsembleStatistics ensembleStatistics(const std::vector<std::vector<double>>& samples) {
    EnsembleStatistics st;
    if (samples.empty()) return st;
    const std::size_t k = samples.front().size(), n = samples.size();
    st.mean.assign(k, 0.0);
    st.spread.assign(k, n > 1 ? 0.0 : kNaN);
    for (const auto& s : samples)
        for (std::size_t j = 0; j < k; ++j) st.mean[j] += s.at(j) / static_cast<double>(n);
    if (n < 2) return st;
    for (const auto& s : samples)
        for (std::size_t j = 0; j < k; ++j) st.spread[j] += (s[j] - st.mean[j]) * (s[j] - st.mean[j]);
    for (double& v : st.spread) v = std::sqrt(v / static_cast<double>(n - 1));
    return st;
}

SigmaGap sigmaGap(const EnsembleStatistics& variant, const EnsembleStatistics& reference) {
    SigmaGap g;
    if (variant.mean.size() != reference.mean.size()) throw std::invalid_argument("sigmaGap: observable counts differ");
    for (std::size_t j = 0; j < reference.mean.size(); ++j) {
        const double diff = std::abs(variant.mean[j] - reference.mean[j]), s = reference.spread[j];
        // Spelled out, not diff/s: the tests trap division by zero and invalid operations.
        double r = kNaN;
        if (diff == 0.0) r = 0.0;
        else if (s == 0.0) r = std::numeric_limits<double>::infinity();
        else if (!std::isnan(diff) && !std::isnan(s)) r = diff / s;
        // NaN (a one-seed ensemble, an exploded run) must win the max.
        if (j == 0 || (std::isnan(r) && !std::isnan(g.sigma)) || std::isgreater(r, g.sigma)) g.sigma = r, g.worst = j;
    }
    return g;
}

namespace {

std::string joined(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& s : items) out += (out.empty() ? "" : " ") + s;
    return out;
}

double maxDifference(const std::vector<double>& a, const std::vector<double>& b) {
    const std::size_t n = std::min(a.size(), b.size());
    if (n == 0) return kNaN;
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
}

bool selected(const std::vector<std::string>& filter, const std::string& name) {
    return filter.empty() || std::find(filter.begin(), filter.end(), name) != filter.end();
}

} // namespace

std::vector<Row> runStudy(const StudyOptions& options) {
    auto executor = makeExecutor(options.backend, options.threads);
    for (const auto& v : options.variants) (void)findVariant(v); // unknown names fail before any work
    auto scenarios = makeScenarios(options.quick);
    for (const auto& s : options.scenes) {
        bool known = false;
        std::string names;
        for (const auto& sc : scenarios) {
            known = known || sc->name() == s;
            names += (names.empty() ? "" : ", ") + sc->name();
        }
        if (!known) throw ConfigError("--scenes: unknown scene '" + s + "'; known: " + names);
    }

    std::vector<Row> rows;
    for (const auto& scenario : scenarios) {
        if (!selected(options.scenes, scenario->name())) continue;
        // Consistency variants compare with their base's positions at the same N_c.
        std::map<std::pair<std::string, int>, std::vector<double>> trajectories;
        for (const std::string& variant_name : scenario->variants(options.quick)) {
            const Variant& variant = findVariant(variant_name);
            if (!selected(options.variants, variant.name)) continue;
            // Whether the engine knows the variant's keys: the parser refuses unknown ones.
            std::string unavailable;
            if (variant.kind != VariantKind::Standalone) {
                try {
                    (void)parseScene(scenario->sceneToml(), scenario->name(), scenario->sets(variant));
                } catch (const ConfigError& e) {
                    unavailable = e.what();
                }
            }
            std::vector<int> grid = scenario->grid(options.quick);
            for (int n_c : grid) {
                Row row;
                row.scene = scenario->name();
                row.variant = variant.name;
                std::vector<std::string> sets = scenario->sets(variant);
                sets.push_back("time.dt=" + tomlNumber(scenario->dtFor(n_c)));
                row.sets = variant.kind == VariantKind::Standalone ? std::string() : joined(sets);
                row.steps_per_contact = n_c;
                row.dt = scenario->dtFor(n_c);
                row.particles = scenario->particles();
                row.cost_median = row.cost_min = row.cost_max = row.particle_steps_per_s = kNaN;
                if (!unavailable.empty()) {
                    row.status = "unavailable";
                    row.message = unavailable;
                } else {
                    try {
                        Measurement m = scenario->measure(variant, n_c, *executor);
                        row.errors = m.errors;
                        row.steps = m.steps;
                        row.message = m.note;
                        row.series = std::move(m.series);
                        if (variant.kind == VariantKind::Consistency) {
                            auto base = trajectories.find({variant.base, n_c});
                            if (base == trajectories.end()) {
                                Measurement b = scenario->measure(findVariant(variant.base), n_c, *executor);
                                base = trajectories.emplace(std::make_pair(variant.base, n_c), std::move(b.trajectory)).first;
                            }
                            row.errors["position_vs_base"] = maxDifference(m.trajectory, base->second);
                        } else if (!m.trajectory.empty()) {
                            trajectories[{variant.name, n_c}] = std::move(m.trajectory);
                        }
                        if (variant.kind == VariantKind::Standalone) {
                            row.status = "standalone";
                        } else {
                            const Timing t = scenario->time(variant, n_c, *executor, options.timing);
                            const Spread c = spread(t.cost);
                            row.cost_median = c.median;
                            row.cost_min = c.min;
                            row.cost_max = c.max;
                            row.particle_steps_per_s = t.particle_steps_per_s;
                            row.status = "ok";
                        }
                    } catch (const SimulationError& e) {
                        row.errors.clear();
                        row.status = "unstable";
                        row.message = e.what();
                    }
                }
                if (options.progress) options.progress(row);
                rows.push_back(std::move(row));
            }
        }
    }
    return rows;
}

} // namespace particles::app::accuracy
