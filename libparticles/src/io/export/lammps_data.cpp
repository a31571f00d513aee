// One frame as a LAMMPS data file, atom_style sphere (writeLammpsData, particles/export.hpp), for
// an input with `dimension 2`, `atom_style sphere` and `boundary f f p` (docs/interop.md).
//
// LAMMPS's ids start at 1: an atom's id is ours + 1. Its sphere style stores diameter and density
// and computes the mass as density · 4/3 π r³, also in 2D (LAMMPS 20220106, as Debian 12 ships it;
// measured by the interop test), so the density written is m / (4/3 π r³): LAMMPS gets our masses.
// Disks that had left through an open side by that frame (world.open: NaN rows) are not written.

#include <cmath>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "io/export/output_file.hpp"
#include "particles/trajectory_export.hpp"

namespace particles {

void writeLammpsData(const TrajectoryFrames& trajectory, std::int64_t frame, const std::string& path) {
    const TrajectoryContents& c = trajectory.contents();
    const std::int64_t k = frame < 0 ? c.frames + frame : frame;
    if (k < 0 || k >= c.frames) {
        throw ConfigError("--frame " + std::to_string(frame) + ": '" + c.path + "' has frames 0 to " +
                          std::to_string(c.frames - 1) + " (negative counts from the end)");
    }
    std::vector<double> position, velocity;
    trajectory.read(k, position, velocity);
    using detail::exactText;
    const auto present = [&](std::size_t i) { return std::isfinite(position[2 * i]); };
    std::size_t atoms = 0;
    for (std::size_t i = 0; i < c.particles; ++i) atoms += present(i) ? 1 : 0;
    detail::writeFileAtomically(path, [&](std::ostream& out) {
        const auto index = static_cast<std::size_t>(k);
        out << "LAMMPS data file from particles export of " << c.path << ", frame " << k << ", step " << c.steps[index]
            << ", t = " << exactText(c.times[index]) << " s (atom_style sphere, dimension 2)\n\n"
            << atoms << " atoms\n1 atom types\n\n"
            << "0 " << exactText(c.box[0]) << " xlo xhi\n0 " << exactText(c.box[1]) << " ylo yhi\n-0.5 0.5 zlo zhi\n\n"
            << "Atoms # sphere\n\n";
        for (std::size_t i = 0; i < c.particles; ++i) {
            if (!present(i)) continue;
            const double r = c.radius[i];
            const double density = c.mass[i] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
            out << c.id[i] + 1 << " 1 " << exactText(2.0 * r) << ' ' << exactText(density) << ' '
                << exactText(position[2 * i]) << ' ' << exactText(position[2 * i + 1]) << " 0\n";
        }
        out << "\nVelocities\n\n";
        for (std::size_t i = 0; i < c.particles; ++i) {
            if (!present(i)) continue;
            out << c.id[i] + 1 << ' ' << exactText(velocity[2 * i]) << ' ' << exactText(velocity[2 * i + 1])
                << " 0 0 0 0\n";
        }
    });
}

} // namespace particles
