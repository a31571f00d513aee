// runParameters(): what a trajectory's /parameters say about the run, one rule for `particles run`,
// the sweep worker and the Python module's writer.

#include "particles/h5md.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace particles {

int frictionContactSlots(double radius_min, double radius_max) {
    const double small = 0.9 * radius_min;
    const double around = 3.141592653589793 / std::asin(small / (radius_max + small));
    return static_cast<int>(std::min(64.0, 1.0 + std::floor(around)));
}

RunParameters runParameters(const Scene& scene, const Simulation& sim, const Executor& executor,
                            std::vector<BuildField> build_info) {
    RunParameters parameters;
    parameters.scene_toml = sceneToToml(scene);
    parameters.backend = std::string(executor.name());
    parameters.threads = executor.concurrency();
    parameters.dt = sim.dt();
    parameters.box = scene.world_size;
    parameters.storage = frameStorage(scene.output);
    parameters.presence = scene.hasOpenSides();
    parameters.build_info = std::move(build_info);
    const bool contact_friction = scene.contacts.enabled && scene.contacts.tangential.enabled();
    parameters.wall_friction = scene.walls.enabled && scene.walls.tangential.enabled();
    for (const SegmentWall& w : scene.segments) parameters.segment_friction |= w.tangential.enabled();
    parameters.dashpot_extrapolated = dashpotExtrapolates(scene.numerics);
    parameters.rotation = contact_friction || parameters.wall_friction || parameters.segment_friction;
    parameters.contact_rolling = contact_friction && scene.contacts.tangential.rolling();
    parameters.wall_rolling = scene.walls.enabled && scene.walls.tangential.rolling();
    for (const SegmentWall& w : scene.segments) parameters.segment_rolling |= w.tangential.rolling();
    if (contact_friction) {
        const ParticleConstants constants = sim.constants();
        double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0;
        for (const double r : constants.radius) {
            if (!std::isfinite(r)) continue;
            r_min = std::min(r_min, r);
            r_max = std::max(r_max, r);
        }
        parameters.contact_slots = r_max > 0.0 ? frictionContactSlots(r_min, r_max) : 1;
    }
    return parameters;
}

} // namespace particles
