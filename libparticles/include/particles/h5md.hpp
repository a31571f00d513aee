#pragma once
// H5MD 1.1 trajectories (target particles::h5md; the core does not link HDF5).
//
// Layout (docs/design.md, "Trajectory file"):
//   /h5md                      version = [1, 1]; author/name; creator/name = "particles", version
//   /particles/all/box         dimension = 2, boundary = ["none", "none"], edges = [W, H]
//   /particles/all/position    step, time, value [frames, N, 2] (chunked, extendable; float64,
//                              or float32, optionally shuffled and deflated: RunParameters::storage)
//   /particles/all/velocity    likewise
//   /particles/all/id, radius, mass     fixed per particle, id order
//   /particles/all@frames      the number of complete frames; rows past it (a run killed in the
//                              middle of a frame) are not part of the trajectory
//   /observables/<name>        step, time, value [frames] for kinetic_energy, potential_energy,
//                              total_energy, max_overlap, contact_count
//   With open sides (world.open, RunParameters::presence) besides:
//   /particles/all/present     step, time, value [frames, N] uint8: 1 while the disk is in the
//                              world, 0 once it left (its position and velocity rows are NaN)
//   /observables/outflow       value [frames] int64: disks removed so far
//   /checkpoint/slotK@count    the disks the slot holds (the first count entries of its arrays;
//                              the rest are id −1 and NaN); absent: all N
//   /parameters                scene (resolved TOML text), program_version, backend, threads, dt
//   /checkpoint                the exact engine state at the last frame (for --resume), in two
//                              slots written alternately: slot0, slot1 each hold @step, @time,
//                              @dt, @precision_bits and id, x, y, dx, dy, ax, ay, radius,
//                              inv_mass [N], and the overlap monitor's record
//                              (@overlap_deepest, @overlap_deepest_step, @overlap_warned,
//                              @overlap_steps_over; absent in earlier files: zero);
//                              /checkpoint@slot names the slot last committed
//                              (written only once that slot is complete and flushed), and its
//                              @step, @time, @dt, @precision_bits mirror the slot's; /checkpoint/
//                              {id, x, …} are soft links into it (through /checkpoint/current)
// Every frame is flushed: a run killed at any moment leaves a file readable up to its last
// complete frame, with a checkpoint of a complete step (see h5md_writer.cpp for how). The objects
// are in the HDF5 1.10 formats under a version 2 superblock, with paged file space (4 KiB pages,
// so that a kill cannot tear an object header): reading takes HDF5 1.10.1 or later. Other
// programs may read the file while it is written (the writer shares its lock with readers;
// detail::shareWriteLock in io/hdf5_handle.hpp), and the readers here try again when they catch
// the file in the middle of a flush.

#include <cstdint>
#include <memory>
#include <string>

#include "particles/build_info.hpp"
#include "particles/simulation.hpp"

namespace particles {

/// How a trajectory stores each frame's position and velocity values (the scene's
/// output.compression and output.precision; docs/run.md, "Trajectory size"). The checkpoint
/// is float64 and unfiltered whatever this says. Every reader reads every combination.
struct FrameStorage {
    bool deflate = false;  ///< HDF5's shuffle filter, then deflate (zlib) at kDeflateLevel
    bool float32 = false;  ///< float32 values (rounded to nearest) instead of float64
    bool three_d = false;  ///< output.h5md_layout = "3d": [frames, N, 3] with z = 0 (docs/interop.md)
    static constexpr int kDeflateLevel = 1; ///< zlib's level: measured in docs/run.md
};
/// The storage the scene's [output] table asks for.
PARTICLES_API FrameStorage frameStorage(const OutputSettings& output);

/// What a trajectory's /parameters (and /h5md/creator) hold about the run that wrote it.
struct RunParameters {
    std::string scene_toml;   ///< sceneToToml() of the resolved scene
    std::string backend;      ///< the executor's name()
    int threads = 1;          ///< the executor's concurrency()
    double dt = 0.0;          ///< the time step (unit: s)
    std::array<double, 2> box{0.0, 0.0}; ///< the world's width and height (unit: m)
    /// Used by H5mdWriter::create() (the file itself then says it: the datasets' type and filters).
    FrameStorage storage;
    /// The scene has open sides (world.open): the file gets /particles/all/present and
    /// /observables/outflow, and checkpoints that hold fewer disks than the file (the slots' count attribute).
    bool presence = false;
    /// The scene has friction (contacts.friction or walls.friction > 0): each checkpoint slot
    /// gets `omega` and `torque` (N values), with walls.friction `wall_slip` (4 per disk), and
    /// with contacts.friction `contact_partner` and `contact_slip` (contact_slots per disk).
    bool rotation = false;
    /// The extrapolated dashpot velocity (dashpotExtrapolates(), the default): each slot gets
    /// `dashpot_dx` and `dashpot_dy` (N values), which --resume needs to continue bit for bit.
    bool dashpot_extrapolated = false;
    bool wall_friction = false; ///< walls.friction > 0: the slots hold `wall_slip`
    /// A segment wall has friction: the slots hold `segment_key` and `segment_slip`, 4 per disk.
    bool segment_friction = false;
    /// The slipping contacts a checkpoint can hold per disk (under the disk of lower id): the
    /// most disks of the scene's smallest radius that fit around one of its largest, plus one
    /// (frictionContactSlots()); 0 without contacts.friction.
    int contact_slots = 0;
    /// Rolling resistance (rolling_friction > 0) of the contacts, the walls, a segment wall: the
    /// slots also hold `contact_roll` (contact_slots per disk), `wall_roll`, `segment_roll` (4 per disk).
    bool contact_rolling = false;
    bool wall_rolling = false;    ///< walls.rolling_friction > 0: the slots hold `wall_roll`
    bool segment_rolling = false; ///< a segment's rolling_friction > 0: the slots hold `segment_roll`
    /// Written as string attributes of /h5md/creator beside name and version (the program's
    /// build info: `particles --version`'s fields); not read back.
    std::vector<BuildField> build_info;
};

/// RunParameters::contact_slots for disks of radii r_min … r_max: 1 + ⌊π / asin(r'/(r_max + r'))⌋
/// with r' = 0.9·r_min (an overlap of 10 % lets one more in), at most 64.
PARTICLES_API int frictionContactSlots(double radius_min, double radius_max);

/// The RunParameters of `sim` (created from `scene`) run on `executor`: the resolved scene, the
/// executor's name and threads, dt, the world's box, the frames' storage (the scene's [output])
/// and presence (world.open), and `build_info` for /h5md/creator.
PARTICLES_API RunParameters runParameters(const Scene& scene, const Simulation& sim, const Executor& executor,
                                          std::vector<BuildField> build_info);

/// Writes a trajectory frame by frame, flushing each (the layout at the top of this file).
class PARTICLES_API H5mdWriter {
public:
    /// Creates (or replaces) a trajectory file. Throws IoError.
    static std::unique_ptr<H5mdWriter> create(const std::string& path, const RunParameters& parameters,
                                              const ParticleConstants& constants);
    /// Opens an existing trajectory to append frames after its checkpoint; frames stored after
    /// the checkpoint's step (a run killed between the two writes) are dropped. Throws IoError.
    static std::unique_ptr<H5mdWriter> openForResume(const std::string& path);

    virtual ~H5mdWriter() = default;
    /// Appends a frame (positions, velocities, observables) and flushes.
    virtual void writeFrame(const Snapshot& snapshot) = 0;
    /// Replaces the stored checkpoint and flushes.
    virtual void writeCheckpoint(const Checkpoint& checkpoint) = 0;
    virtual std::int64_t frameCount() const = 0; ///< the complete frames in the file
    virtual void close() = 0;                    ///< closes the file (and releases its lock)
};

/// What `run --resume` needs: the stored scene and the exact state.
struct ResumeData {
    RunParameters parameters; ///< as the run that wrote the file stored them
    Checkpoint checkpoint;    ///< the state of the committed checkpoint slot (or the other, see warnings)
    /// Set when the committed slot failed its checksum and the state is the other, older slot's.
    std::vector<std::string> warnings;
};
/// The HDF5 library this program runs with ("1.10.8").
PARTICLES_API std::string hdf5Version();

/// Throws IoError if the file is not a particles trajectory with a checkpoint, or if its
/// checkpoint fails its checksum in both slots.
PARTICLES_API ResumeData readResumeData(const std::string& path);

/// The last frame of any H5MD file (ours or another writer's): positions from
/// `/particles/<first group>/position`, velocity/radius/mass when present. Throws IoError.
PARTICLES_API LoadedFrame readLastFrame(const std::string& path);

/// A LAMMPS data file (atom_style sphere, 2D: z = 0) as a starting state: disks in LAMMPS id
/// order, mass = density · 4/3 π r³ as LAMMPS computes it (docs/interop.md). Throws IoError
/// "FILE:LINE: …".
PARTICLES_API LoadedFrame readLammpsData(const std::string& path);

/// What `spawn = "file"` reads: a LAMMPS data file or the last frame of an H5MD file, as `format`
/// says, or for FrameFileFormat::Auto as startingFrameFormat() says. A GSD file is IoError here
/// (the application reads it through scripts/import-gsd).
PARTICLES_API LoadedFrame readStartingFrame(const std::string& path, FrameFileFormat format = FrameFileFormat::Auto);

/// The format of a starting file by its extension: .data, .lmp, .lammps a LAMMPS data file, .gsd
/// GSD, anything else H5MD.
PARTICLES_API FrameFileFormat startingFrameFormat(const std::string& path);

} // namespace particles
