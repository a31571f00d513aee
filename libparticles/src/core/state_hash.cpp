#include "particles/simulation.hpp"

namespace particles {

std::uint64_t stateHash(const Snapshot& snapshot) {
    std::uint64_t h = 1469598103934665603ull;
    // angular_velocity is empty without friction: the hashes of frictionless runs are as before.
    for (const auto* values : {&snapshot.position, &snapshot.velocity, &snapshot.angular_velocity}) {
        const auto* bytes = reinterpret_cast<const unsigned char*>(values->data());
        for (std::size_t k = 0; k < values->size() * sizeof(double); ++k) h = (h ^ bytes[k]) * 1099511628211ull;
    }
    return h;
}

} // namespace particles
