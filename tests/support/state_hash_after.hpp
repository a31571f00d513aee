#pragma once
// The state hash a scene reaches after some steps: the neighbour-list and contact-kernel tests
// compare it across skins, cadences, backends, threads and SIMD targets.
#include <cstdint>
#include <string>

#include "support/world_fixture.hpp"

namespace particles::test {

/// The state hash after the given steps of the scene on the given backend, arrays reordered every
/// reorder_every steps; rebuilds, when given, gets the neighbour list's build count.
inline std::uint64_t stateHashAfter(const std::string& toml, const BackendConfig& config, std::int64_t steps,
                                    int reorder_every, std::int64_t* rebuilds = nullptr) {
    SimulationOptions options;
    options.reorder_every = reorder_every;
    TestWorld w = makeWorld(toml, config.backend, config.threads, options);
    w->advance(steps);
    if (rebuilds) *rebuilds = w->gridInfo().rebuilds;
    Snapshot s;
    w->snapshot(s);
    return stateHash(s);
}

} // namespace particles::test
