// Every frame as a LAMMPS text dump (writeLammpsDump, particles/export.hpp): what OVITO, VMD and
// MDAnalysis read as a LAMMPS trajectory. Columns id type x y z vx vy vz radius, with z = 0 and
// vz = 0 so that readers that need three coordinates (MDAnalysis) read it too; ids are ours + 1
// as in the data file; the box is [0, W] × [0, H] with fixed (ff) edges. A frame lists the disks
// present in it: those that left through an open side (world.open: NaN rows) are not written.

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "io/export/output_file.hpp"
#include "particles/trajectory_export.hpp"

namespace particles {

void writeLammpsDump(const TrajectoryFrames& trajectory, const std::string& path) {
    const TrajectoryContents& c = trajectory.contents();
    using detail::exactText;
    std::vector<double> position, velocity;
    detail::writeFileAtomically(path, [&](std::ostream& out) {
        for (std::int64_t k = 0; k < c.frames; ++k) {
            trajectory.read(k, position, velocity);
            std::size_t atoms = 0;
            for (std::size_t i = 0; i < c.particles; ++i) atoms += std::isfinite(position[2 * i]) ? 1 : 0;
            out << "ITEM: TIMESTEP\n" << c.steps[static_cast<std::size_t>(k)] << "\nITEM: NUMBER OF ATOMS\n"
                << atoms << "\nITEM: BOX BOUNDS ff ff pp\n0 " << exactText(c.box[0]) << "\n0 "
                << exactText(c.box[1]) << "\n-0.5 0.5\nITEM: ATOMS id type x y z vx vy vz radius\n";
            for (std::size_t i = 0; i < c.particles; ++i) {
                if (!std::isfinite(position[2 * i])) continue;
                out << c.id[i] + 1 << " 1 " << exactText(position[2 * i]) << ' ' << exactText(position[2 * i + 1])
                    << " 0 " << exactText(velocity[2 * i]) << ' ' << exactText(velocity[2 * i + 1]) << " 0 "
                    << exactText(c.radius[i]) << '\n';
            }
        }
    });
}

} // namespace particles
