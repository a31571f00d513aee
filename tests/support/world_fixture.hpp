#pragma once
// Shared test helpers (in the spirit of Jolt's PhysicsTestContext): build a simulation from TOML
// text on a chosen backend, and run it over every compiled backend.

#include <gtest/gtest.h>

#include <cfenv>
#include <memory>
#include <string>
#include <vector>

#include "particles/particles.hpp"

namespace particles::test {

/// One backend × thread count.
struct BackendConfig {
    std::string backend;
    int threads;
};

/// serial×1 and, for each parallel backend compiled in, threads 1, 2, 3, 4.
inline std::vector<BackendConfig> allBackendConfigs() {
    std::vector<BackendConfig> configs;
    for (const auto& name : availableBackends()) {
        if (name == "serial") {
            configs.push_back({name, 1});
            continue;
        }
        for (int t = 1; t <= 4; ++t) configs.push_back({name, t});
    }
    return configs;
}

/// A scene from TOML text, with an executor that lives as long as the simulation.
struct TestWorld {
    std::unique_ptr<Executor> executor;
    std::unique_ptr<Simulation> sim;
    std::vector<std::string> warnings;

    Simulation* operator->() { return sim.get(); }
};

inline TestWorld makeWorld(const std::string& toml, const std::string& backend = "serial", int threads = 1,
                           SimulationOptions options = {}) {
    TestWorld w;
    w.executor = makeExecutor(backend, threads);
    const Scene scene = parseScene(toml, "test.toml");
    w.sim = Simulation::create(scene, *w.executor, options, &w.warnings);
    return w;
}

/// Turns the FP traps of tests/support/test_main.cpp off for a scope (cases that provoke NaN).
class FpTrapsOff {
public:
    FpTrapsOff() {
#if defined(__GLIBC__)
        m_saved = fegetexcept();
        fedisableexcept(FE_ALL_EXCEPT);
#endif
    }
    ~FpTrapsOff() {
#if defined(__GLIBC__)
        feclearexcept(FE_ALL_EXCEPT);
        feenableexcept(m_saved);
#endif
    }

private:
    int m_saved = 0;
};

} // namespace particles::test
