#pragma once
// Helpers of the hard-case suite (docs/numerics.md §3, issue 4): every case starts from a scene file
// under tests/hard_cases/scenes/ (so `particles run` / `particles render` show the same case),
// changed in code only where a test scans a parameter; every measured figure is also written to
// a CSV row (case, check, measured, bound) that scripts/hard-cases-table turns into the README
// table.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/world_fixture.hpp"

namespace particles::test::hard {

inline std::string scenePath(const std::string& name) { return std::string(PARTICLES_HARD_SCENES) + "/" + name; }

/// A scene file of the suite with `--set`-style overrides.
inline Scene hardScene(const std::string& name, const std::vector<std::string>& overrides = {}) {
    return loadScene(scenePath(name), overrides);
}

/// A simulation of `scene` on one backend.
inline TestWorld makeHardWorld(const Scene& scene, const std::string& backend = "serial", int threads = 1,
                               SimulationOptions options = {}) {
    TestWorld w;
    w.executor = makeExecutor(backend, threads);
    w.sim = Simulation::create(scene, *w.executor, options, &w.warnings);
    return w;
}

/// Under the sanitizers (PARTICLES_HARD_SMALL=1, set by scripts/test.sh) the long cases run
/// shorter: same physics, fewer steps, so ASan/TSan cover every code path in minutes.
inline bool smallRun() {
    const char* v = std::getenv("PARTICLES_HARD_SMALL");
    return v != nullptr && v[0] != '\0' && v[0] != '0';
}

/// serial×1 and each parallel backend at 2 threads: the cases whose cost matters. The cheap ones
/// use allBackendConfigs() (1…4 threads).
inline std::vector<BackendConfig> costlyBackendConfigs() {
    std::vector<BackendConfig> configs;
    for (const auto& name : availableBackends()) configs.push_back({name, name == "serial" ? 1 : 2});
    return configs;
}

inline std::string configName(const BackendConfig& c) { return c.backend + " x" + std::to_string(c.threads); }

/// One row of the table: written to <results dir>/<Suite>.<Test>.csv (one file per test, so
/// `ctest -j` processes never share a file) and printed as a "[ figures  ]" line.
inline void recordFigure(const std::string& case_id, const std::string& check, double measured,
                         const std::string& bound) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "unknown";
    namespace fs = std::filesystem;
    const fs::path dir = PARTICLES_HARD_RESULTS;
    std::error_code ec;
    fs::create_directories(dir, ec);
    // Truncated by the first row of this test in this process: a rerun replaces its own rows.
    static std::string opened_for;
    const bool first = opened_for != test;
    opened_for = test;
    std::ofstream out(dir / (test + ".csv"), first ? std::ios::trunc : std::ios::app);
    char value[40];
    std::snprintf(value, sizeof value, "%.3g", measured);
    auto csv = [](const std::string& s) {
        std::string q = "\"";
        for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    };
    out << csv(case_id) << "," << csv(check) << "," << value << "," << csv(bound) << "," << csv(test) << "\n";
    std::printf("[ figures  ] %s | %s | %s | %s\n", case_id.c_str(), check.c_str(), value, bound.c_str());
}

inline bool allFinite(const Snapshot& s) {
    for (double v : s.position)
        if (!std::isfinite(v)) return false;
    for (double v : s.velocity)
        if (!std::isfinite(v)) return false;
    return true;
}

inline std::string num(double v) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    std::string s(buffer);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // a TOML float, not an integer
    return s;
}

constexpr double kPi = 3.14159265358979323846;

/// c = 2ζ√(k·m_eff).
inline double dampingFor(double zeta, double stiffness, double mass_eff) {
    return 2.0 * zeta * std::sqrt(stiffness * mass_eff);
}

/// §2.1 unclamped: e = exp(−πζ/√(1−ζ²)), t_c = π/ω_d.
inline double restitution(double zeta) { return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)); }
inline double contactTime(double zeta, double omega0) { return kPi / (omega0 * std::sqrt(1.0 - zeta * zeta)); }

/// §2.2 clamped (F = max(F, 0)): e and the time the force is non-zero.
inline double clampedRestitution(double zeta, double omega0) {
    const double beta = zeta * omega0, omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
    const double t_f = (kPi - std::atan2(2.0 * beta * omega_d, omega0 * omega0 - 2.0 * beta * beta)) / omega_d;
    return std::exp(-beta * t_f) * (beta * std::sin(omega_d * t_f) - omega_d * std::cos(omega_d * t_f)) / omega_d;
}

/// §1.2: the lagged-dashpot Verlet limit h = ω·dt < 2(√(1+ζ²) − ζ); with the extrapolated
/// dashpot velocity (the default) the same at 2ζ, from the Jury conditions of its cubic.
inline double criticalProduct(double zeta, bool extrapolated) {
    const double z = extrapolated ? 2.0 * zeta : zeta;
    return 2.0 * (std::sqrt(1.0 + z * z) - z);
}

/// Impact phases (j + ½)/count: the contact starts at a different point within a step each time.
inline std::vector<double> phases(int count) {
    std::vector<double> p;
    for (int j = 0; j < count; ++j) p.push_back((j + 0.5) / count);
    return p;
}

} // namespace particles::test::hard
