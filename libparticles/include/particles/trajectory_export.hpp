#pragma once
/// @file
/// A trajectory written by `particles run`, opened for the files other programs read
/// (`particles export`, docs/interop.md; target particles::h5md): an XDMF sidecar that points into
/// the HDF5 file in place, a LAMMPS data file of one frame, a LAMMPS text dump of every frame.
/// (GSD is written by Debian's python3-gsd, scripts/export-gsd: see docs/interop.md for why.)
///
/// Every writer validates what it needs before it creates its output, writes into a temporary
/// file beside it and renames it into place: a failure leaves no partial output file.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "particles/export.hpp"

namespace particles {

/// One dataset of the trajectory as a reader elsewhere must address it.
struct StoredDataset {
    std::string path;                 ///< inside the HDF5 file, e.g. /particles/all/position/value
    std::vector<std::uint64_t> dims;  ///< its whole extent (rows past the frame count included)
    bool integer = false;             ///< stored as integers (else floating point)
    int bytes = 8;                    ///< the size of one stored value
};

/// What the exports read once: the constants, the frames' steps and times, the observables.
struct TrajectoryContents {
    std::string path;                       ///< the HDF5 file as given
    std::int64_t frames = 0;                ///< complete frames (the frames attribute of /particles/all)
    std::size_t particles = 0;              ///< N, the rows of every frame
    std::array<double, 2> box{0.0, 0.0};    ///< world size [W, H]; origin (0, 0)
    std::vector<std::int64_t> steps;        ///< per frame
    std::vector<double> times;              ///< per frame (unit: s)
    std::vector<std::int64_t> id;           ///< per particle, row order
    std::vector<double> radius;             ///< per particle (unit: m)
    std::vector<double> mass;               ///< per particle (unit: kg)
    /// /observables/NAME/value, one value per frame, in name order.
    std::vector<std::pair<std::string, std::vector<double>>> observables;
    StoredDataset position;                 ///< /particles/all/position/value
    StoredDataset velocity;                 ///< /particles/all/velocity/value (path empty when absent)
    StoredDataset radius_dataset;           ///< /particles/all/radius
    StoredDataset id_dataset;               ///< /particles/all/id
    StoredDataset mass_dataset;             ///< /particles/all/mass
    /// /particles/all/present/value [F, N] (open sides, world.open); path empty when absent.
    StoredDataset present;
};

/// A `particles run` trajectory: /particles/all with position (and velocity) [frames, N, 2] (or
/// [frames, N, 3] with z = 0: the 3d layout), id, radius, mass [N], /parameters/box [2].
/// Throws IoError naming the file and what is missing.
class PARTICLES_API TrajectoryFrames {
public:
    /// Opens `path` and reads what every export needs once (TrajectoryContents).
    static std::unique_ptr<TrajectoryFrames> open(const std::string& path);
    virtual ~TrajectoryFrames() = default;
    /// The constants, steps, times and observables read at open().
    virtual const TrajectoryContents& contents() const = 0;
    /// Frame `frame`'s positions and velocities (N × 2 each, row order; velocities zero when the
    /// file stores none). Throws IoError for a frame out of range.
    virtual void read(std::int64_t frame, std::vector<double>& position, std::vector<double>& velocity) const = 0;
};

/// TRAJ.xmf beside TRAJ.h5 (the extension replaced; appended when there is none).
PARTICLES_API std::string xdmfSidecarPath(const std::string& trajectory);

/// An XDMF 3 file (a temporal collection, one Polyvertex grid per frame, GeometryType XY) whose
/// data items are HyperSlabs of the HDF5 datasets, named by a path relative to `xmf_path`'s folder.
PARTICLES_API void writeXdmf(const TrajectoryFrames& trajectory, const std::string& xmf_path);

/// Frame `frame` (negative: counted from the end, -1 the last) as a LAMMPS data file,
/// atom_style sphere, for `dimension 2`: ids are ours + 1, one atom type, z = 0.
PARTICLES_API void writeLammpsData(const TrajectoryFrames& trajectory, std::int64_t frame, const std::string& path);

/// Every frame as a LAMMPS text dump (ITEM: TIMESTEP … ITEM: ATOMS id type x y z vx vy vz radius).
PARTICLES_API void writeLammpsDump(const TrajectoryFrames& trajectory, const std::string& path);

} // namespace particles
