// examples/embed: particles inside another program. The scene is built in code (no TOML file),
// stepped on the host's own thread pool (host_pool.hpp), and the final state hash printed: it
// equals `particles run scene.toml` of the same scene (scene.toml beside this file), whatever
// the executor and thread count (tests/install/embed_test.sh checks it).
//
//   embed [THREADS]    prints "state hash: <16 hex digits>" and where disk 0 ended up

#include <cinttypes>
#include <cstdio>
#include <cstdlib>

#include <particles/particles.hpp>

#include "host_pool.hpp"

int main(int argc, char** argv) {
    particles::Scene scene;
    scene.source = "embed";
    scene.world_size = {120.0, 80.0};
    scene.time.steps = 3000; // dt "auto"
    particles::ParticleGroup disks;
    disks.count = 600;
    disks.region = {2.0, 2.0, 118.0, 60.0};
    scene.groups.push_back(disks);
    scene.gravity.enabled = true;
    scene.contacts.enabled = true;
    scene.contacts.damping = 5.0;
    scene.walls.enabled = true;
    scene.walls.damping = 5.0;

    try {
        particles::validateScene(scene); // the scene file's checks and messages
        HostPool pool(argc > 1 ? std::atoi(argv[1]) : 2);
        const auto sim = particles::Simulation::create(scene, pool, {});
        sim->advance(scene.time.stepsFor(sim->dt()));
        particles::Snapshot state;
        sim->snapshot(state);
        std::printf("%zu disks, %" PRId64 " steps of %.4g s on %d threads of the host's pool\n", sim->particleCount(),
                    sim->step(), sim->dt(), pool.concurrency());
        std::printf("disk 0 at (%.6f, %.6f)\n", state.position[0], state.position[1]);
        std::printf("state hash: %016" PRIx64 "\n", particles::stateHash(state));
    } catch (const particles::ConfigError& e) {
        std::fprintf(stderr, "embed: %s\n", e.what());
        return 2;
    }
    return 0;
}
