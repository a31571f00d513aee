// runParameters(): what a trajectory's /parameters say about the run, one rule for `particles run`,
// the sweep worker and the Python module's writer.

#include "particles/h5md.hpp"

namespace particles {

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
    return parameters;
}

} // namespace particles
