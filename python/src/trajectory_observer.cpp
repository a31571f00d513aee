#include "trajectory_observer.hpp"

#include "particles/build_info.hpp"
#include "particles/errors.hpp"

namespace particles::python {

TrajectoryObserver TrajectoryObserver::open(const std::string& path, std::int64_t every, bool append,
                                            const Simulation& sim, const Executor& executor) {
    if (every < 1) throw ConfigError("write_trajectory: every must be >= 1, got " + std::to_string(every));
    TrajectoryObserver observer;
    observer.m_every = every;
    if (append) {
        observer.m_writer = H5mdWriter::openForResume(path);
        observer.m_last_step = sim.step(); // the file's checkpoint is this step's (Simulation.resume(path))
        return observer;
    }
    std::vector<BuildField> build_info = coreBuildInfo();
    build_info.emplace_back("hdf5", hdf5Version());
    const RunParameters parameters = runParameters(sim.scene(), sim, executor, std::move(build_info));
    observer.m_writer = H5mdWriter::create(path, parameters, sim.constants());
    observer.write(sim);
    return observer;
}

void TrajectoryObserver::atStep(const Simulation& sim) {
    if (sim.step() % m_every == 0 && sim.step() != m_last_step) write(sim);
}

void TrajectoryObserver::close(const Simulation& sim) {
    if (!m_writer) return;
    if (sim.step() != m_last_step) write(sim);
    m_writer->close();
    m_writer.reset();
}

void TrajectoryObserver::write(const Simulation& sim) {
    Snapshot snapshot;
    sim.snapshot(snapshot);
    m_writer->writeFrame(snapshot);
    Checkpoint checkpoint;
    sim.checkpoint(checkpoint);
    m_writer->writeCheckpoint(checkpoint);
    m_last_step = sim.step();
}

} // namespace particles::python
