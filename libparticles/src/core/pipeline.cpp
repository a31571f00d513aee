#include "core/pipeline.hpp"

#include <unistd.h>

#include "core/spawn.hpp"
#include "core/text.hpp"
#include "particles/errors.hpp"
#include "particles/simulation.hpp"

namespace particles::detail {

std::size_t bytesPerParticle(const Scene& scene) {
    const std::size_t real = scene.time.precision == Precision::Float64 ? 8 : 4;
    const std::size_t pos = scene.time.precision == Precision::Float32 ? 4 : 8;
    std::size_t b = 2 * pos + 4 * real + 2 * 4; // x, y, dx, dy, radius, inv_mass; id maps
    if (!buildEffects<float, float>(scene).empty()) b += 2 * real; // ax, ay (cheap: effects size their tables lazily)
    if (scene.contacts.enabled) b += ContactsEffect<float, float, SqrtMode::Exact, false>::bytesPerParticle(real, pos, usesNeighbourList(scene));
    // The state form's own arrays: the dashpots' displacement, or the absolute form's x − x_prev.
    if (dashpotExtrapolates(scene.numerics) || scene.numerics.state == StateForm::Absolute) b += 2 * real;
    if (rotates(scene)) b += 2 * real; // omega, torque
    if (scene.walls.enabled && scene.walls.tangential.enabled()) b += 4 * real; // a slip per wall
    if (hasSegmentFriction(scene)) b += 2 * kSegmentSlots * real;               // segment keys and slips
    if (scene.walls.enabled && scene.walls.tangential.rolling()) b += 4 * real; // a rolling ξ_r per wall
    if (hasSegmentRolling(scene)) b += kSegmentSlots * real;                       // and per segment slot
    // The slip and the tangential force per pair (about half kPlannedEntries pairs per disk).
    if (scene.contacts.enabled && scene.contacts.tangential.enabled())
        b += (ContactsEffect<float, float, SqrtMode::Exact, false>::kPlannedEntries * 2 * real + 1) / 2;
    // ... and the rolling ξ_r and torque per pair.
    if (scene.contacts.enabled && scene.contacts.tangential.rolling())
        b += (ContactsEffect<float, float, SqrtMode::Exact, false>::kPlannedEntries * 2 * real + 1) / 2;
    return b;
}

void checkFriction(const Scene& scene) {
    std::vector<const FrictionSettings*> all{&scene.contacts.tangential, &scene.walls.tangential};
    for (const SegmentWall& w : scene.segments) all.push_back(&w.tangential);
    for (const FrictionSettings* f : all) {
        if (!f->enabled()) continue;
        const std::string at = f->where.str() + ": ";
        if (scene.numerics.integrator == Integrator::VelocityVerlet)
            throw ConfigError(at + "friction needs numerics.integrator = \"position_verlet\" or \"symplectic_euler\" "
                                   "(rotation is integrated with the lagged velocities of those; velocity Verlet is not "
                                   "implemented for it)");
    }
    const FrictionSettings& c = scene.contacts.tangential;
    if (!(scene.contacts.enabled && c.enabled())) return;
    const std::string at = c.where.str() + ": ";
    if (!usesNeighbourList(scene))
        throw ConfigError(at + "friction keeps each contact's slip in the neighbour list: it needs contacts.neighbour_list = "
                               "true and numerics.response = \"force\"");
    if (scene.numerics.sqrt != SqrtMode::Exact)
        throw ConfigError(at + "friction is computed with the exact square root only: remove numerics.sqrt = \"" +
                          toString(scene.numerics.sqrt) + "\"");
}

std::vector<ObstacleSpring> obstacleSprings(const Scene& scene) {
    std::vector<ObstacleSpring> springs;
    if (scene.walls.enabled) {
        const auto [k, c] = stiffestMode(scene.walls.stiffness, scene.walls.damping, scene.walls.tangential);
        springs.push_back({k, c, "wall"});
    }
    for (const SegmentWall& w : scene.segments) {
        const auto [k, c] = stiffestMode(w.stiffness, w.damping, w.tangential);
        springs.push_back({k, c, "segment wall"});
    }
    return springs;
}

namespace {
std::size_t physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
}
} // namespace

void checkMemory(const Scene& scene) {
    const std::size_t estimate = estimateMemoryBytes(scene);
    const std::size_t memory = physicalMemoryBytes();
    if (memory > 0 && estimate > memory)
        throw ConfigError(scene.source + ": this scene needs about " + num(estimate / 1073741824.0, 3) +
                          " GiB, more than this machine's " + num(memory / 1073741824.0, 3) + " GiB");
}

} // namespace particles::detail
