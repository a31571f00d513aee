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
    return b;
}

std::vector<ObstacleSpring> obstacleSprings(const Scene& scene) {
    std::vector<ObstacleSpring> springs;
    if (scene.walls.enabled) springs.push_back({scene.walls.stiffness, scene.walls.damping, "wall"});
    for (const SegmentWall& w : scene.segments) springs.push_back({w.stiffness, w.damping, "segment wall"});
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
