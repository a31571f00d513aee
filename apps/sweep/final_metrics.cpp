#include "sweep/final_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace particles::app::sweep {
namespace {

/// The nearest-rank 99th percentile of `values` (the ⌈0.99·n⌉-th smallest); reorders them.
double percentile99(std::vector<double>& values) {
    const std::size_t rank = (99 * values.size() + 99) / 100; // ⌈0.99·n⌉, exact in integers
    const auto at = values.begin() + static_cast<std::ptrdiff_t>(rank - 1);
    std::nth_element(values.begin(), at, values.end());
    return *at;
}

} // namespace

/// End-of-run metrics from the state (run_record.hpp lists their meaning).
void finalMetrics(const Simulation& sim, const Observables& first, double peak_overlap, double wall,
                  std::int64_t steps_done, RunRecord& record) {
    Snapshot snapshot;
    sim.snapshot(snapshot);
    const ParticleConstants constants = sim.constants();
    const Observables& o = snapshot.observables;
    const std::size_t n = sim.particleCount();
    const double width = sim.scene().world_size[0];
    std::vector<double> tops;
    tops.reserve(n);
    std::vector<std::vector<double>> bins(kSurfaceBins);
    double mass_y = 0.0, mass = 0.0, max_speed2 = 0.0;
    for (std::size_t i = 0; i < constants.radius.size(); ++i) {
        if (!snapshot.present.empty() && !snapshot.present[i]) continue; // left through an open side
        const double x = snapshot.position[2 * i], y = snapshot.position[2 * i + 1];
        tops.push_back(y + constants.radius[i]);
        const double cell = std::floor(x / width * kSurfaceBins);
        const int bin = cell >= kSurfaceBins - 1 ? kSurfaceBins - 1 : cell <= 0 ? 0 : static_cast<int>(cell);
        bins[static_cast<std::size_t>(bin)].push_back(tops.back());
        mass_y += constants.mass[i] * y;
        mass += constants.mass[i];
        const double vx = snapshot.velocity[2 * i], vy = snapshot.velocity[2 * i + 1];
        max_speed2 = std::max(max_speed2, vx * vx + vy * vy);
    }
    auto& m = record.metrics;
    m["sim_time"] = numberText(sim.time());
    m["kinetic_energy"] = numberText(o.kinetic_energy);
    m["potential_energy"] = numberText(o.potential_energy);
    m["total_energy"] = numberText(o.total_energy);
    if (first.total_energy != 0.0)
        m["energy_drift"] = numberText((o.total_energy - first.total_energy) / std::fabs(first.total_energy));
    m["max_overlap"] = numberText(o.max_overlap);
    m["peak_overlap"] = numberText(std::max(peak_overlap, o.max_overlap));
    m["contact_count"] = numberText(static_cast<std::int64_t>(o.contact_count));
    if (sim.scene().hasOpenSides()) m["outflow"] = numberText(o.outflow);
    if (n > 0) {
        m["max_height"] = numberText(*std::max_element(tops.begin(), tops.end()));
        m["height_p99"] = numberText(percentile99(tops));
        for (int b = 0; b < kSurfaceBins; ++b)
            if (auto& in_bin = bins[static_cast<std::size_t>(b)]; !in_bin.empty())
                m["surface_" + std::to_string(b)] = numberText(percentile99(in_bin));
        m["com_height"] = numberText(mass > 0 ? mass_y / mass : 0.0);
        m["max_speed"] = numberText(std::sqrt(max_speed2));
    }
    m["wall_s"] = numberText(wall);
    if (wall > 0)
        m["particle_steps_per_s"] = numberText(static_cast<double>(n) * static_cast<double>(steps_done) / wall);
}

} // namespace particles::app::sweep
