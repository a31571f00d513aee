#pragma once
// Simulation.write_trajectory(): the H5MD writer as an observer of Simulation.run, writing a frame
// and a checkpoint every `every` steps as `particles run` does, so that `particles run --resume`
// and Simulation.resume() continue from the file.

#include <cstdint>
#include <memory>
#include <string>

#include "particles/h5md.hpp"

namespace particles::python {

class TrajectoryObserver {
public:
    /// Creates the file (or, with `append`, opens one written with a checkpoint to add frames
    /// after it) and writes the present step's frame. Throws ConfigError, IoError.
    static TrajectoryObserver open(const std::string& path, std::int64_t every, bool append, const Simulation& sim,
                                   const Executor& executor);

    /// The step of the next frame after `step`: where Simulation.run must stop for it.
    std::int64_t nextFrame(std::int64_t step) const { return (step / m_every + 1) * m_every; }
    /// Writes the frame when the simulation is at one of the cadence.
    void atStep(const Simulation& sim);
    /// Writes the present step unless written already, and closes the file.
    void close(const Simulation& sim);

private:
    void write(const Simulation& sim);

    std::unique_ptr<H5mdWriter> m_writer;
    std::int64_t m_every = 1;
    std::int64_t m_last_step = -1;
};

} // namespace particles::python
