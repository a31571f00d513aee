// H5MD 1.1 trajectory writer (docs/design.md, "Trajectory file"), with the checkpoint group that
// `run --resume` continues from.
//
// File layout written here (N particles, F frames):
//   /h5md                       @version int32[2] = [1, 1]; author/@name; creator/@name, @version
//   /particles/all              @frames int64: the number of complete frames (see below)
//   /particles/all/box          @dimension int32 = 2, @boundary str[2] = ["none", "none"],
//                               edges float64[2]
//   /particles/all/position     step int64[F], time float64[F], value float64[F, N, 2] (or
//                               float32, or shuffled + deflated: see below)
//   /particles/all/velocity     likewise
//   /particles/all/id           int64[N] = 0…N−1;  radius, mass float64[N]   (id order)
//   /particles/all/present      with open sides only (world.open): uint8[F, N], 1 while in the
//                               world; /observables/outflow int64[F]; checkpoint slots @count
//   /observables/<name>         step int64[F], time float64[F], value float64[F] (int64[F] for
//                               contact_count)
//   /parameters                 scene, program_version, backend (strings), threads int32,
//                               dt float64, box float64[2]  (scalar datasets: the scene text may
//                               exceed the 64 KiB that an attribute can hold)
//   /checkpoint/slot0, slot1    two copies of the exact state, written alternately, each with
//                               @step int64, @time, @dt float64, @precision_bits int32
//                               (32, 64, or 3264 for "mixed": float64 x, y, float32 the rest);
//                               id int64[N] and x, y, dx, dy, ax, ay, radius, inv_mass float64[N]
//                               in the engine's memory order (chunked with a checksum, allocated at creation);
//                               the overlap monitor's record: @overlap_deepest, @overlap_warned
//                               float64 (m), @overlap_deepest_step, @overlap_steps_over int64
//   /checkpoint                 @slot int32: the committed slot; @step, @time, @dt,
//                               @precision_bits: that slot's, mirrored; current: soft link to
//                               that slot; id, x, …, inv_mass: soft links to current/<name>, so
//                               that /checkpoint reads as one state (h5py, scripts/check_h5md.py)
// The 3d layout (output.h5md_layout = "3d", for MDAnalysis; ThreeDLayout below) differs in:
// position and velocity value [F, N, 3] with z = 0; box @dimension 3, @boundary str[3], edges a
// time series (step, time, value float64[F, 3, 3] = diag(W, H, D)); @unit "s" on the times and
// "m s-1" on the velocities.
//
// Crash safety: a run killed at any moment (SIGKILL; not a power loss, nothing is fsync'ed)
// leaves a file that reads back up to its last complete frame, with the checkpoint of a complete
// step. HDF5 is not journaled: a flush writes its blocks one by one, and a kill in the middle of
// one leaves some of them. Hence:
// - Every update takes two flushes: first the data, where no reader of the committed state looks
//   (a new frame's rows, the uncommitted checkpoint slot), then the commit (/particles/all@frames;
//   /checkpoint@slot with its mirror and link), which rewrites one small object header in place.
//   Every object and attribute that a frame or a checkpoint writes is created with the file, in
//   headers sized to stay one chunk, so that nothing moves later and no allocation is needed.
// - The metadata cache never evicts (detail::writerAccess()): nothing reaches the file between
//   two flushes.
// - The superblock is version 2 (format bounds from H5F_LIBVER_V18 at creation): a version 3
//   superblock carries "file open for writing" flags, and every non-SWMR reader would refuse a
//   file that was not closed until `h5clear` is run. The objects take the 1.10 formats
//   (H5Fset_libver_bounds after the superblock is made), for the chunk index of the series: an
//   extensible array, to which a frame adds entries and blocks but where the entries of earlier
//   frames never move. The 1.8 index, a version 1 B-tree, splits nodes in place as it grows; a
//   kill between the writes of a split lost the index of every earlier frame.
// - File space is paged, in 4 KiB pages (detail::writerCreation()): no object header and no
//   small block of a chunk index crosses a page boundary. The kernel copies a write() page by
//   page and stops between two pages for SIGKILL, so a block across a boundary, rewritten in
//   place, could be left half new and fail its checksum for every reader: before paging, kills
//   lost /particles/all/velocity/step that way (about 1 in 1000; its header straddled offset
//   4096, /checkpoint's 12288). Within one page a rewrite is all old or all new. The cost: a
//   chunk larger than a page starts on a page, so each one pads up to 4 KiB (N = 300: files 1.6
//   times larger; N ≥ 1000: about 2 %).
//   What is left: a chunk index of more than about 8000 frames has blocks of 512 entries (4 KiB
//   and a few bytes), which span two pages, and a kill that splits their rewrite can lose up to
//   512 earlier frames of that series.
// - A kill in the middle of a flush can leave a chunk index pointing past the end-of-allocation
//   that the superblock records (it is written last); openForResume() extends that to the end
//   of the file before it cuts rows (H5Fincrement_filesize), and closes and reopens the file so
//   that the superblock records it before any frame reuses the space the cut rows free.
// Readers (readLastFrame, openForResume) take the first @frames rows of every series, and the
// checkpoint slot that detail::committedCheckpointSlot() finds. The caller writes a frame, then
// the checkpoint of the same step; a run killed between the two leaves frames past the
// checkpoint, and openForResume() cuts every series back to the frames up to the checkpoint's
// step. Rows past @frames in a killed file may not read at all (h5py reading a whole series).
//
// Time series are chunked and extendable along frames. Per-particle values use chunks of one
// frame by at most 65536 particles (1 MiB of float64 pairs): a frame is written as whole chunks
// and a reader of one frame touches only that frame. Scalar series use chunks of 1024 frames,
// since one chunk per frame would cost an index entry per eight bytes of data.
// Position and velocity values are float64, or float32 and/or shuffled + deflated as
// RunParameters::storage says (output.precision, output.compression; docs/run.md, "Trajectory
// size"): each chunk is written once, whole, so a filtered chunk is compressed once and never
// reallocated. Everything else, the checkpoint above all, stays float64 and uncompressed.
// Checksums (issue 18): every chunk of one frame (position, velocity, present, 3d box edges) and
// every checkpoint array carries HDF5's Fletcher32, so a damaged one is refused (IoError naming
// the dataset and frame) rather than read; --resume then takes the other checkpoint slot. The
// scalar series (1024 frames a chunk, rewritten as they grow) carry none: a kill tearing such a
// rewrite would fail the checksum of every frame the chunk already held. Files of earlier
// versions have no checksums and read as before.

#include "particles/h5md.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <array>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/checkpoint_friction.hpp"
#include "io/h5md_time_series.hpp"
#include "io/hdf5_create.hpp"
#include "io/hdf5_handle.hpp"
#include "particles/version.hpp"

namespace particles {
namespace {

using detail::Attribute;
using detail::Dataset;
using detail::Dataspace;
using detail::Datatype;
using detail::File;
using detail::Group;
using detail::Hdf5Context;
using detail::PropertyList;
using detail::keepFreedHeapForDeflate;
using detail::TimeSeries;
using detail::createTimeSeries;
using detail::extentOf;
using detail::openDataset;
using detail::openTimeSeries;
using detail::setFrames;

constexpr const char* kPositionPath = "/particles/all/position";
constexpr const char* kVelocityPath = "/particles/all/velocity";
constexpr const char* kCheckpointPath = detail::kCheckpointGroup;
constexpr const char* kCurrentLink = "current";
constexpr std::array<const char*, 4> kRealObservables{"kinetic_energy", "potential_energy",
                                                      "total_energy", "max_overlap"};
constexpr const char* kCountObservable = "contact_count";
constexpr const char* kPresentPath = "/particles/all/present";
/// With friction: the step-centred angular velocity of every disk, [frames, N] (rad/s), beside
/// position and velocity in their storage (output.precision, output.compression).
constexpr const char* kAngularVelocityPath = "/particles/all/angular_velocity";
constexpr const char* kOutflowObservable = "outflow";
// Indexes into seriesPaths(): position 0, velocity 1, the real observables 2…5, then these.
constexpr std::size_t kCountSeries = 6, kPresentSeries = 7, kOutflowSeries = 8;
constexpr std::array<const char*, 8> kCheckpointArrays{"x", "y", "dx", "dy", "ax", "ay",
                                                       "radius", "inv_mass"};
static_assert(detail::kCheckpointDatasets.size() == 1 + kCheckpointArrays.size());

std::string observablePath(const char* name) { return std::string("/observables/") + name; }

/// output.h5md_layout = "3d" (the layout MDAnalysis reads, docs/interop.md): positions and
/// velocities [frames, N, 3] with z = 0, and box/edges a time series of 3 × 3 matrices
/// diag(W, H, D), D the largest diameter (the slab the disks fill).
struct ThreeDLayout {
    TimeSeries edges;
    std::array<double, 9> matrix{};
    std::vector<double> padded; ///< one frame's N × 3 values
};

/// H5MD's @unit as a variable-length string: h5py reads it as str (a fixed-length one as bytes,
/// which MDAnalysis's unit lookup does not match).
void writeUnit(const Hdf5Context& context, hid_t file, const std::string& object, const char* unit) {
    const Datatype type(context.check(H5Tcopy(H5T_C_S1), "create a string type"));
    context.checkStatus(H5Tset_size(type.get(), H5T_VARIABLE), "size a string type");
    context.checkStatus(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set a string character set");
    const Dataspace scalar = scalarSpace(context);
    writeAttribute(context, file, object, "unit", type.get(), type.get(), scalar.get(), &unit);
}

/// The columns of a frame in `layout`: x, y (2D) or x, y, 0 (3D).
const void* framed(const std::vector<double>& xy, ThreeDLayout* layout) {
    if (layout == nullptr) return xy.data();
    const std::size_t n = xy.size() / 2;
    layout->padded.assign(3 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        layout->padded[3 * i] = xy[2 * i];
        layout->padded[3 * i + 1] = xy[2 * i + 1];
    }
    return layout->padded.data();
}

/// Creates @step, @time, @dt and @precision_bits of `checkpoint` on the group `object`.
void writeStateAttributes(const Hdf5Context& context, hid_t file, const std::string& object,
                          const Checkpoint& checkpoint) {
    const Dataspace scalar = scalarSpace(context);
    const std::int32_t bits = checkpoint.precision_bits;
    writeAttribute(context, file, object, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, scalar.get(), &checkpoint.step);
    writeAttribute(context, file, object, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, scalar.get(), &checkpoint.time);
    writeAttribute(context, file, object, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, scalar.get(), &checkpoint.dt);
    writeAttribute(context, file, object, "precision_bits", H5T_STD_I32LE, H5T_NATIVE_INT32, scalar.get(), &bits);
}

/// The overlap monitor's record of `checkpoint` as the slot attributes of hdf5_handle.hpp, in
/// the order of kOverlapRealAttributes, kOverlapCountAttributes.
std::array<double, 2> overlapReals(const Checkpoint& checkpoint) {
    return {checkpoint.overlap.deepest, checkpoint.overlap.warned};
}
std::array<std::int64_t, 2> overlapCounts(const Checkpoint& checkpoint) {
    return {checkpoint.overlap.deepest_step, checkpoint.overlap.steps_over};
}

std::string authorName() {
    const char* user = std::getenv("USER");
    return user != nullptr && *user != '\0' ? std::string(user) : std::string("particles user");
}

// --- resume helpers ----------------------------------------------------------------------------

/// The friction arrays a file's checkpoint slots were created with (io/checkpoint_friction.hpp).
std::vector<detail::FrictionArray> frictionArraysOf(const Hdf5Context& context, hid_t f, hsize_t particle_count) {
    std::vector<detail::FrictionArray> out;
    for (const char* name : detail::kOptionalCheckpointDatasets) {
        const std::string path = std::string(detail::kCheckpointSlots[0]) + "/" + name;
        if (detail::objectKind(f, path) != H5I_DATASET) continue;
        const Dataset dataset = openDataset(context, f, path);
        const auto dims = detail::dimensions(context, dataset.get(), path);
        if (dims.size() != 1 || particle_count == 0 || dims[0] % particle_count != 0)
            context.invalid("'" + path + "' does not hold a whole number of values per particle");
        out.push_back({name, static_cast<std::size_t>(dims[0] / particle_count)});
    }
    return out;
}

[[noreturn]] void noCheckpoint(const Hdf5Context& context) {
    throw IoError("'" + context.path() + "' has no checkpoint: not written by `particles run`?");
}

// --- the writer --------------------------------------------------------------------------------

class FileWriter final : public H5mdWriter {
public:
    FileWriter(Hdf5Context context, File file, hsize_t particle_count, std::int64_t frames,
               std::vector<TimeSeries> series, int committed_slot, std::optional<ThreeDLayout> three_d,
               std::vector<detail::FrictionArray> friction, std::optional<TimeSeries> spin)
        : m_context(std::move(context)), m_file(std::move(file)), m_particle_count(particle_count),
          m_frames(frames), m_series(std::move(series)), m_slot(committed_slot), m_three_d(std::move(three_d)),
          m_friction(std::move(friction)), m_spin(std::move(spin)) {}

    ~FileWriter() override {
        detail::ErrorPrintingOff quiet;
        m_series.clear();
        m_three_d.reset();
        m_spin.reset();
        m_file.reset();
    }

    void writeFrame(const Snapshot& snapshot) override {
        detail::ErrorPrintingOff quiet;
        requireOpen("write a frame to");
        const std::size_t expected = 2 * static_cast<std::size_t>(m_particle_count);
        if (snapshot.position.size() != expected || snapshot.velocity.size() != expected) {
            m_context.invalid("a frame needs " + std::to_string(expected) +
                              " position and velocity values (N × 2), got " +
                              std::to_string(snapshot.position.size()) + " and " +
                              std::to_string(snapshot.velocity.size()));
        }
        const Observables& o = snapshot.observables;
        const std::array<const double*, 4> reals{&o.kinetic_energy, &o.potential_energy,
                                                 &o.total_energy, &o.max_overlap};
        if (presence() && snapshot.present.size() != m_particle_count)
            m_context.invalid("a frame of a trajectory with open sides needs " + std::to_string(m_particle_count) +
                              " presence flags, got " + std::to_string(snapshot.present.size()));
        if (m_spin && snapshot.angular_velocity.size() != m_particle_count)
            m_context.invalid("a frame of a trajectory with rotation needs " + std::to_string(m_particle_count) +
                              " angular velocities, got " + std::to_string(snapshot.angular_velocity.size()));
        reserveFrameSpace();
        // m_series holds seriesPaths()'s series, in its order.
        for (std::size_t s = 0; s < m_series.size(); ++s) {
            const void* value = nullptr;
            hid_t type = H5T_NATIVE_DOUBLE;
            ThreeDLayout* layout = m_three_d ? &*m_three_d : nullptr;
            if (s == 0) {
                value = framed(snapshot.position, layout);
            } else if (s == 1) {
                value = framed(snapshot.velocity, layout);
            } else if (s < 2 + reals.size()) {
                value = reals[s - 2];
            } else if (s == kCountSeries || s == kOutflowSeries) {
                value = s == kCountSeries ? &o.contact_count : &o.outflow;
                type = H5T_NATIVE_INT64;
            } else {
                value = snapshot.present.data();
                type = H5T_NATIVE_UINT8;
            }
            append(m_series[s], snapshot.step, snapshot.time, type, value);
        }
        if (m_three_d) append(m_three_d->edges, snapshot.step, snapshot.time, H5T_NATIVE_DOUBLE, m_three_d->matrix.data());
        if (m_spin) append(*m_spin, snapshot.step, snapshot.time, H5T_NATIVE_DOUBLE, snapshot.angular_velocity.data());
        // The rows first, then the count that makes them part of the trajectory.
        flush();
        const std::int64_t frames = m_frames + 1;
        {
            const Group group(m_context.check(H5Gopen2(m_file.get(), detail::kFrameCountGroup, H5P_DEFAULT),
                                              "open group", detail::kFrameCountGroup));
            putAttribute(group.get(), detail::kFrameCountGroup, detail::kFrameCountAttribute, H5T_STD_I64LE,
                         H5T_NATIVE_INT64, &frames);
        }
        flush();
        m_frames = frames;
    }

    void writeCheckpoint(const Checkpoint& checkpoint) override {
        detail::ErrorPrintingOff quiet;
        requireOpen("write a checkpoint to");
        const std::size_t n = checkpoint.id.size();
        if (presence() ? n > m_particle_count : n != m_particle_count) {
            m_context.invalid("a checkpoint of " + std::to_string(n) + " particles for a trajectory of " +
                              std::to_string(m_particle_count));
        }
        const std::array<const std::vector<double>*, 8> arrays{
            &checkpoint.x,  &checkpoint.y,  &checkpoint.dx,     &checkpoint.dy,
            &checkpoint.ax, &checkpoint.ay, &checkpoint.radius, &checkpoint.inv_mass};
        for (std::size_t a = 0; a < arrays.size(); ++a) {
            if (arrays[a]->size() != n) {
                m_context.invalid(std::string("checkpoint array '") + kCheckpointArrays[a] + "' has " +
                                  std::to_string(arrays[a]->size()) + " values, 'id' has " +
                                  std::to_string(n));
            }
        }
        // 1. The slot not committed: its arrays and its own attributes, flushed. A kill before the
        //    flush ends leaves it incomplete, but no reader takes it: /checkpoint still names the other.
        const std::int32_t target = m_slot == 0 ? 1 : 0;
        const std::string slot = detail::kCheckpointSlots[static_cast<std::size_t>(target)];
        // Fewer disks than the file's N (world.open): the first n entries, then id −1 and NaN.
        const auto padded = [&](const auto& values, auto fill) {
            auto out = values;
            out.resize(m_particle_count, fill);
            return out;
        };
        putArray(slot, "id", H5T_NATIVE_INT64, padded(checkpoint.id, std::int64_t{-1}).data());
        for (std::size_t a = 0; a < arrays.size(); ++a)
            putArray(slot, kCheckpointArrays[a], H5T_NATIVE_DOUBLE,
                     padded(*arrays[a], std::numeric_limits<double>::quiet_NaN()).data());
        // With friction, ω, torques and slips (io/checkpoint_friction.hpp), packed to the file's layout.
        if (m_friction.empty() && !checkpoint.omega.empty())
            m_context.invalid("a checkpoint with rotation for a trajectory created without its arrays");
        if (!m_friction.empty()) {
            std::string error;
            const auto friction = detail::packFriction(checkpoint, m_friction, m_particle_count, error);
            if (!error.empty()) m_context.invalid(error);
            for (std::size_t a = 0; a < m_friction.size(); ++a)
                putArray(slot, m_friction[a].name, H5T_NATIVE_DOUBLE, friction[a].data(), m_friction[a].per_disk);
        }
        if (presence()) {
            const Group group(m_context.check(H5Gopen2(m_file.get(), slot.c_str(), H5P_DEFAULT), "open group", slot));
            const auto count = static_cast<std::int64_t>(n);
            putAttribute(group.get(), slot, detail::kSlotCountAttribute, H5T_STD_I64LE, H5T_NATIVE_INT64, &count);
        }
        putStateAttributes(slot, checkpoint);
        putOverlapAttributes(slot, checkpoint);
        flush();

        // 2. The commit: /checkpoint names the slot and mirrors its attributes, flushed.
        {
            const Group group(m_context.check(H5Gopen2(m_file.get(), kCheckpointPath, H5P_DEFAULT),
                                              "open group", kCheckpointPath));
            putAttribute(group.get(), kCheckpointPath, "slot", H5T_STD_I32LE, H5T_NATIVE_INT32, &target);
            const std::string link = std::string(kCheckpointPath) + "/" + kCurrentLink;
            const htri_t exists = H5Lexists(group.get(), kCurrentLink, H5P_DEFAULT);
            m_context.checkStatus(exists, "look up link", link);
            if (exists > 0)
                m_context.checkStatus(H5Ldelete(group.get(), kCurrentLink, H5P_DEFAULT), "delete link", link);
            const std::string name = slot.substr(slot.rfind('/') + 1);
            m_context.checkStatus(H5Lcreate_soft(name.c_str(), group.get(), kCurrentLink, H5P_DEFAULT, H5P_DEFAULT),
                                  "create link", link);
        }
        putStateAttributes(kCheckpointPath, checkpoint);
        flush();
        m_slot = target;
    }

    std::int64_t frameCount() const override { return m_frames; }

    void close() override {
        detail::ErrorPrintingOff quiet;
        if (!m_file.valid()) return;
        m_series.clear();
        m_three_d.reset();
        m_spin.reset();
        m_context.checkStatus(m_file.close(), "close");
        // The reservation past the end that no frame used: a truncate to the same size gives its
        // blocks back (best effort; a killed run's file keeps up to eight frames' of them).
        struct stat status {};
        if (m_reserved_end > 0 && ::stat(m_context.path().c_str(), &status) == 0)
            static_cast<void>(::truncate(m_context.path().c_str(), status.st_size));
    }

private:
    bool presence() const { return m_series.size() > kPresentSeries; }

    void requireOpen(const char* what) const {
        if (!m_file.valid()) m_context.invalid(std::string("cannot ") + what + " a closed trajectory");
    }

    void flush() {
        m_context.checkStatus(H5Fflush(m_file.get(), H5F_SCOPE_GLOBAL), "flush");
    }

    /// Allocates the disk blocks of the next frame before HDF5 writes any of it (issue 18). On a
    /// full disk (ENOSPC) or past a file size limit (EFBIG, `ulimit -f`) HDF5 would fail half way
    /// through a flush whose superblock already records the larger end of file, and every reader
    /// would then refuse the file as truncated. Failing here, nothing of the frame is written: the
    /// file keeps its frames and checkpoint. The reservation covers the frame's chunks (raw size,
    /// page-padded) and 256 KiB for the index blocks and the scalar series' next chunks, past the
    /// file's size (FALLOC_FL_KEEP_SIZE), where HDF5's truncates to its end of allocation at
    /// every flush keep it; close() gives back what is left.
    void reserveFrameSpace() {
        void* handle = nullptr;
        {
            const PropertyList access(m_context.check(H5Fget_access_plist(m_file.get()), "get the access properties of"));
            if (H5Pget_driver(access.get()) != H5FD_SEC2) return;
        }
        haddr_t end = 0;
        m_context.checkStatus(H5Fget_eoa(m_file.get(), &end), "get the end of allocation of");
        constexpr hsize_t kPage = 4096;
        const hsize_t components = m_series[0].frame_dims[1];
        const hsize_t chunk = (m_particle_count * components * 8 + 4 + kPage - 1) / kPage * kPage;
        const hsize_t bytes = (m_spin ? 4 : 3) * chunk + (256 << 10);
        if (end + bytes <= m_reserved_end) return; // reserved by an earlier call
        // Eight frames ahead at a time: one call per frame cost 2.3 ms a frame of 4,000 disks.
        // Within a file size limit (ulimit -f), which the reservation itself does not check: a
        // frame that would cross it is refused here, before HDF5 writes any of it.
        hsize_t ahead = 8 * bytes;
        struct rlimit size_limit {};
        int error = 0;
        if (::getrlimit(RLIMIT_FSIZE, &size_limit) == 0 && size_limit.rlim_cur != RLIM_INFINITY) {
            if (end + bytes > size_limit.rlim_cur) error = EFBIG;
            else ahead = std::min<hsize_t>(ahead, size_limit.rlim_cur - end);
        }
        m_context.checkStatus(H5Fget_vfd_handle(m_file.get(), H5P_DEFAULT, &handle), "get the file descriptor of");
        const int fd = *static_cast<const int*>(handle);
        // FALLOC_FL_KEEP_SIZE: blocks past the end of file that the file's size does not cover.
        // HDF5's sec2 driver truncates the file to its end of allocation at every flush, which
        // gave back a reservation that had grown the file (posix_fallocate); past the size, the
        // truncate (which grows the file there) keeps them.
        const auto reserve = [&](hsize_t length) {
            return ::fallocate(fd, FALLOC_FL_KEEP_SIZE, static_cast<off_t>(end), static_cast<off_t>(length)) == 0 ? 0 : errno;
        };
        if (error == 0 && (error = reserve(ahead)) == 0) m_reserved_end = end + ahead;
        // Not eight frames' room: at least this one's.
        if (error != 0 && error != EFBIG && ahead > bytes && (error = reserve(bytes)) == 0) m_reserved_end = end + bytes;
        if (error == 0 || error == EOPNOTSUPP || error == EINVAL) return; // a file system without it: write as before
        const std::string failed = "cannot write frame " + std::to_string(m_frames) + " to '" + m_context.path() +
                                   "': " + std::strerror(error) + " (reserving " + std::to_string(bytes >> 10) + " KiB)";
        if (m_frames == 0) throw IoError(failed); // no frame, no checkpoint: nothing to keep
        throw IoError(failed + "; the file keeps its " + std::to_string(m_frames) +
                      " frames and its checkpoint, and --resume continues it once there is room");
    }

    /// Grows `dataset` to m_frames + 1 rows and writes row m_frames (a frame of `frame_rank` dims).
    void appendRow(hid_t dataset, const std::string& name, int frame_rank,
                   const std::array<hsize_t, 2>& frame_dims, hid_t memory_type, const void* data) {
        const int rank = 1 + frame_rank;
        std::array<hsize_t, 3> dims{static_cast<hsize_t>(m_frames) + 1, 0, 0};
        std::array<hsize_t, 3> start{static_cast<hsize_t>(m_frames), 0, 0};
        std::array<hsize_t, 3> count{1, 0, 0};
        for (int d = 0; d < frame_rank; ++d) {
            dims[d + 1] = frame_dims[d];
            count[d + 1] = frame_dims[d];
        }
        m_context.checkStatus(H5Dset_extent(dataset, dims.data()), "extend dataset", name);
        Dataspace file_space(m_context.check(H5Dget_space(dataset), "get the dataspace of", name));
        m_context.checkStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(),
                                                  nullptr, count.data(), nullptr),
                              "select a frame of", name);
        const Dataspace memory_space = simpleSpace(m_context, rank, count.data());
        for (int d = 1; d < rank; ++d) {
            if (count[d] == 0) return; // no particles: nothing to write
        }
        m_context.checkStatus(H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(),
                                       H5P_DEFAULT, data),
                              "write a frame to", name);
    }

    void append(TimeSeries& series, std::int64_t step, double time, hid_t value_type,
                const void* value) {
        appendRow(series.step.get(), series.step_name, 0, {}, H5T_NATIVE_INT64, &step);
        appendRow(series.time.get(), series.time_name, 0, {}, H5T_NATIVE_DOUBLE, &time);
        appendRow(series.value.get(), series.value_name, series.frame_rank, series.frame_dims,
                  value_type, value);
    }

    /// Overwrites <slot>/<name>, a dataset of N × per_disk values created (and allocated) with the file.
    void putArray(const std::string& slot, const char* name, hid_t memory_type, const void* data, hsize_t per_disk = 1) {
        const std::string path = slot + "/" + name;
        const hsize_t n = m_particle_count * per_disk;
        const Dataset dataset = openDataset(m_context, m_file.get(), path);
        const auto dims = detail::dimensions(m_context, dataset.get(), path);
        if (dims.size() != 1 || dims[0] != n)
            m_context.invalid("'" + path + "' does not hold " + std::to_string(n) + " values");
        if (n == 0) return;
        m_context.checkStatus(
            H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write", path);
    }

    /// @step, @time, @dt and @precision_bits of `checkpoint` on the group `object`.
    void putStateAttributes(const std::string& object, const Checkpoint& checkpoint) {
        const Group group(m_context.check(H5Gopen2(m_file.get(), object.c_str(), H5P_DEFAULT), "open group",
                                          object));
        const std::int32_t bits = checkpoint.precision_bits;
        putAttribute(group.get(), object, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &checkpoint.step);
        putAttribute(group.get(), object, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &checkpoint.time);
        putAttribute(group.get(), object, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &checkpoint.dt);
        putAttribute(group.get(), object, "precision_bits", H5T_STD_I32LE, H5T_NATIVE_INT32, &bits);
    }

    /// The overlap monitor's record on a slot (on the slot only: /checkpoint mirrors what picks
    /// the slot, not the whole state). A slot of an earlier version's file gets them on first use.
    void putOverlapAttributes(const std::string& slot, const Checkpoint& checkpoint) {
        const Group group(m_context.check(H5Gopen2(m_file.get(), slot.c_str(), H5P_DEFAULT), "open group", slot));
        const auto reals = overlapReals(checkpoint);
        const auto counts = overlapCounts(checkpoint);
        for (std::size_t a = 0; a < reals.size(); ++a)
            putAttribute(group.get(), slot, detail::kOverlapRealAttributes[a], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &reals[a]);
        for (std::size_t a = 0; a < counts.size(); ++a)
            putAttribute(group.get(), slot, detail::kOverlapCountAttributes[a], H5T_STD_I64LE, H5T_NATIVE_INT64, &counts[a]);
        putAttribute(group.get(), slot, detail::kListDriftAttribute, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &checkpoint.list_drift);
        putAttribute(group.get(), slot, detail::kListReorderAttribute, H5T_STD_I64LE, H5T_NATIVE_INT64,
                     &checkpoint.list_last_reorder);
    }

    /// Writes the scalar attribute <object>@<name> in place, creating it on first use.
    /// The attribute is reached through an open handle of its object: HDF5 1.10 cannot write an
    /// existing attribute opened with H5Aopen_by_name() ("can't locate open attribute?").
    void putAttribute(hid_t group, const std::string& object, const char* name, hid_t file_type,
                      hid_t memory_type, const void* data) {
        const std::string full = object + "@" + name;
        const htri_t exists = H5Aexists(group, name);
        m_context.checkStatus(exists, "look up attribute", full);
        Attribute attribute;
        if (exists > 0) {
            attribute = Attribute(m_context.check(H5Aopen(group, name, H5P_DEFAULT), "open attribute", full));
        } else {
            const Dataspace space = scalarSpace(m_context);
            attribute = Attribute(m_context.check(
                H5Acreate2(group, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                "create attribute", full));
        }
        m_context.checkStatus(H5Awrite(attribute.get(), memory_type, data), "write", full);
    }

    Hdf5Context m_context;
    File m_file;                       // declared before the datasets: it closes last
    hsize_t m_particle_count = 0;
    std::int64_t m_frames = 0;
    std::vector<TimeSeries> m_series;  // seriesPaths()'s: position, velocity, observables[, present, outflow]
    int m_slot = -1;                   // the committed checkpoint slot, -1 before the first
    haddr_t m_reserved_end = 0;        // the file's blocks are allocated up to here (reserveFrameSpace)
    std::optional<ThreeDLayout> m_three_d;
    std::vector<detail::FrictionArray> m_friction; // the slots' friction arrays (none without friction)
    std::optional<TimeSeries> m_spin;              // kAngularVelocityPath, with friction
// output.h5md_layout = "3d"
};

/// The series in the order FileWriter::writeFrame() fills them: position, velocity, the four real
/// observables, contact_count, and with `presence` present and outflow.
std::vector<std::string> seriesPaths(bool presence) {
    std::vector<std::string> paths{kPositionPath, kVelocityPath};
    for (const char* name : kRealObservables) paths.push_back(observablePath(name));
    paths.push_back(observablePath(kCountObservable));
    if (presence) {
        paths.push_back(kPresentPath);
        paths.push_back(observablePath(kOutflowObservable));
    }
    return paths;
}


} // namespace

FrameStorage frameStorage(const OutputSettings& output) {
    FrameStorage storage;
    storage.deflate = output.compression == OutputSettings::Compression::Deflate;
    storage.float32 = output.precision == OutputSettings::Storage::Float32;
    storage.three_d = output.h5md_layout == OutputSettings::Layout::ThreeD;
    return storage;
}

std::unique_ptr<H5mdWriter> H5mdWriter::create(const std::string& path, const RunParameters& parameters,
                                               const ParticleConstants& constants) {
    detail::ErrorPrintingOff quiet;
    Hdf5Context context(path);
    const std::size_t n = constants.radius.size();
    if (constants.mass.size() != n) {
        context.invalid("particle constants disagree: " + std::to_string(n) + " radii, " +
                        std::to_string(constants.mass.size()) + " masses");
    }

    const PropertyList access = detail::writerAccess(context);
    const PropertyList creation = detail::writerCreation(context);
    detail::refuseIfOpenElsewhere(context); // HDF5 would truncate it before it found the lock taken
    // A disk that fills while the file is made leaves one that no reader opens: remove it. Not a
    // file that was there and that HDF5 could not open (a read-only file, a folder: issue 18).
    struct RemoveUnlessKept {
        const std::string& path;
        bool remove = ::access(path.c_str(), F_OK) != 0;
        ~RemoveUnlessKept() {
            if (remove) ::unlink(path.c_str());
        }
    } made{path};
    File file(context.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()), "create"));
    made.remove = true;
    detail::shareWriteLock(context, file.get()); // readers may follow the run (hdf5_handle.hpp)
    // The superblock is written (version 2) with the bounds above; the objects take the 1.10
    // formats, for the chunk index of the time series: an extensible array, which an appended
    // frame extends without rewriting where earlier frames are indexed (a version 1 B-tree, the
    // 1.8 index, splits its nodes in place as it grows).
    context.checkStatus(H5Fset_libver_bounds(file.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST),
                        "set the object format bounds of");
    const hid_t f = file.get();

    // /h5md
    createGroup(context, f, "/h5md");
    {
        const std::array<std::int32_t, 2> version{1, 1};
        const hsize_t two = 2;
        const Dataspace space = simpleSpace(context, 1, &two);
        writeAttribute(context, f, "/h5md", "version", H5T_STD_I32LE, H5T_NATIVE_INT32, space.get(),
                       version.data());
    }
    createGroup(context, f, "/h5md/author");
    writeStringAttribute(context, f, "/h5md/author", "name", authorName());
    createGroup(context, f, "/h5md/creator");
    writeStringAttribute(context, f, "/h5md/creator", "name", "particles");
    writeStringAttribute(context, f, "/h5md/creator", "version", kVersion);
    for (const auto& [key, value] : parameters.build_info)
        if (key != "name" && key != "version") writeStringAttribute(context, f, "/h5md/creator", key.c_str(), value);

    // /particles/all and its box
    createGroup(context, f, "/particles");
    {
        // Its header holds the frame count, rewritten after every frame: one chunk, sized now.
        const PropertyList group_create = compactGroup(context, detail::kFrameCountGroup, 16);
        const Group all(context.check(
            H5Gcreate2(f, detail::kFrameCountGroup, H5P_DEFAULT, group_create.get(), H5P_DEFAULT), "create group",
            detail::kFrameCountGroup));
        const std::int64_t frames = 0;
        const Dataspace scalar = scalarSpace(context);
        writeAttribute(context, f, detail::kFrameCountGroup, detail::kFrameCountAttribute, H5T_STD_I64LE,
                       H5T_NATIVE_INT64, scalar.get(), &frames);
    }
    const FrameStorage& storage = parameters.storage;
    const hsize_t components = storage.three_d ? 3 : 2;
    createGroup(context, f, "/particles/all/box");
    std::optional<ThreeDLayout> three_d;
    {
        const auto dimension = static_cast<std::int32_t>(components);
        const Dataspace scalar = scalarSpace(context);
        writeAttribute(context, f, "/particles/all/box", "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32,
                       scalar.get(), &dimension);
        const Datatype type = detail::makeStringType(context, 4);
        const Dataspace space = simpleSpace(context, 1, &components);
        const char boundary[] = "nonenonenone"; // fixed-length strings of 4 bytes, one per dimension
        writeAttribute(context, f, "/particles/all/box", "boundary", type.get(), type.get(), space.get(),
                       boundary);
        if (storage.three_d) {
            three_d.emplace();
            three_d->edges = createTimeSeries(context, f, "/particles/all/box/edges", H5T_IEEE_F64LE, 2, {3, 3});
            double diameter = 0.0;
            for (const double r : constants.radius) diameter = std::max(diameter, 2.0 * r);
            three_d->matrix = {parameters.box[0], 0, 0, 0, parameters.box[1], 0, 0, 0, diameter > 0.0 ? diameter : 1.0};
        } else {
            writeDataset(context, f, "/particles/all/box/edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &components,
                         parameters.box.data());
        }
    }

    // Per-particle constants, id order.
    const hsize_t count = n;
    const auto friction = detail::frictionArrays(parameters);
    {
        std::vector<std::int64_t> ids(n);
        for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int64_t>(i);
        detail::writeChecksummedArray(context, f, "/particles/all/id", H5T_STD_I64LE, H5T_NATIVE_INT64, count,
                                      ids.data());
        detail::writeChecksummedArray(context, f, "/particles/all/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, count,
                                      constants.radius.data());
        detail::writeChecksummedArray(context, f, "/particles/all/mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, count,
                                      constants.mass.data());
    }

    // Time series, in the order writeFrame() fills them.
    std::vector<TimeSeries> series;
    const auto paths = seriesPaths(parameters.presence);
    // Position and velocity as output.precision and output.compression say (the readers convert
    // any float type to double and undo the filters); everything else float64 and unfiltered.
    if (storage.deflate) keepFreedHeapForDeflate();
    const hid_t frame_type = storage.float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
    series.push_back(createTimeSeries(context, f, paths[0], frame_type, 2, {count, components}, storage.deflate));
    series.push_back(createTimeSeries(context, f, paths[1], frame_type, 2, {count, components}, storage.deflate));
    if (storage.three_d) {
        // H5MD's unit attributes where MDAnalysis 2.4 knows the SI name ("s", "m s-1"); it knows no
        // "m", and refuses a length unit it does not know, so lengths carry none (docs/interop.md).
        for (const std::string& path : {paths[0] + "/time", paths[1] + "/time", three_d->edges.time_name})
            writeUnit(context, f, path, "s");
        writeUnit(context, f, paths[1] + "/value", "m s-1");
    }
    std::optional<TimeSeries> spin;
    if (parameters.rotation)
        spin = createTimeSeries(context, f, kAngularVelocityPath, frame_type, 1, {count, 0}, storage.deflate);
    createGroup(context, f, "/observables");
    for (std::size_t s = 2; s < paths.size(); ++s) {
        if (s == kPresentSeries) {
            series.push_back(createTimeSeries(context, f, paths[s], H5T_STD_U8LE, 1, {count, 0}, storage.deflate));
            continue;
        }
        const hid_t type = s == kCountSeries || s == kOutflowSeries ? H5T_STD_I64LE : H5T_IEEE_F64LE;
        series.push_back(createTimeSeries(context, f, paths[s], type, 0, {0, 0}));
    }

    // /parameters
    createGroup(context, f, "/parameters");
    writeStringDataset(context, f, "/parameters/scene", parameters.scene_toml);
    writeStringDataset(context, f, "/parameters/program_version", kVersion);
    writeStringDataset(context, f, "/parameters/backend", parameters.backend);
    {
        const std::int32_t threads = parameters.threads;
        writeDataset(context, f, "/parameters/threads", H5T_STD_I32LE, H5T_NATIVE_INT32, 0, nullptr,
                     &threads);
        writeDataset(context, f, "/parameters/dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, nullptr,
                     &parameters.dt);
        const hsize_t two = 2;
        writeDataset(context, f, "/parameters/box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &two,
                     parameters.box.data());
    }

    // /checkpoint: its two slots, allocated now, and the links into the committed one. Everything
    // that a checkpoint later writes exists from here on and is overwritten in place: no
    // allocation, and no object header that grows (a header that grows may move some of its
    // messages, links to the slots among them, to a new chunk: two places to write, and a kill
    // between the two would lose them). The headers are sized for what they will hold: one chunk.
    {
        const PropertyList group_create = compactGroup(context, kCheckpointPath, 40);
        const Group checkpoint(context.check(
            H5Gcreate2(f, kCheckpointPath, H5P_DEFAULT, group_create.get(), H5P_DEFAULT), "create group",
            kCheckpointPath));
        PropertyList dataset_create(context.check(H5Pcreate(H5P_DATASET_CREATE), "create a property list"));
        context.checkStatus(H5Pset_alloc_time(dataset_create.get(), H5D_ALLOC_TIME_EARLY),
                            "set the allocation time of", kCheckpointPath);
        context.checkStatus(H5Pset_fill_time(dataset_create.get(), H5D_FILL_TIME_NEVER),
                            "set the fill time of", kCheckpointPath);
        if (count > 0) {
            // Chunked for the checksum (a damaged slot is refused, and --resume takes the other):
            // every chunk is rewritten in place at the same size, so nothing moves later.
            const hsize_t chunk = std::min<hsize_t>(count, detail::kParticleChunk);
            context.checkStatus(H5Pset_chunk(dataset_create.get(), 1, &chunk), "set the chunking of", kCheckpointPath);
            detail::addChecksum(context, dataset_create.get(), kCheckpointPath);
        }
        const Dataspace space = simpleSpace(context, 1, &count);
        const PropertyList slot_create = compactGroup(context, kCheckpointPath, 24);
        for (const char* slot : detail::kCheckpointSlots) {
            const Group group(context.check(
                H5Gcreate2(f, slot, H5P_DEFAULT, slot_create.get(), H5P_DEFAULT), "create group", slot));
            // A slot never written: step -1, which no commit names.
            Checkpoint empty;
            empty.step = -1;
            empty.precision_bits = 0;
            writeStateAttributes(context, f, slot, empty);
            const Dataspace scalar = scalarSpace(context);
            const auto reals = overlapReals(empty);
            const auto counts = overlapCounts(empty);
            for (std::size_t a = 0; a < reals.size(); ++a)
                writeAttribute(context, f, slot, detail::kOverlapRealAttributes[a], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                               scalar.get(), &reals[a]);
            for (std::size_t a = 0; a < counts.size(); ++a)
                writeAttribute(context, f, slot, detail::kOverlapCountAttributes[a], H5T_STD_I64LE, H5T_NATIVE_INT64,
                               scalar.get(), &counts[a]);
            for (const char* name : detail::kCheckpointDatasets) {
                const std::string path = std::string(slot) + "/" + name;
                const hid_t type = std::string_view(name) == "id" ? H5T_STD_I64LE : H5T_IEEE_F64LE;
                const Dataset dataset(context.check(H5Dcreate2(f, path.c_str(), type, space.get(), H5P_DEFAULT,
                                                               dataset_create.get(), H5P_DEFAULT),
                                                    "create dataset", path));
            }
            for (const detail::FrictionArray& a : friction) {
                const std::string path = std::string(slot) + "/" + a.name;
                const hsize_t values = count * a.per_disk;
                const Dataspace array_space = simpleSpace(context, 1, &values);
                const Dataset dataset(context.check(H5Dcreate2(f, path.c_str(), H5T_IEEE_F64LE, array_space.get(),
                                                               H5P_DEFAULT, dataset_create.get(), H5P_DEFAULT),
                                                    "create dataset", path));
            }
        }
        for (const char* name : detail::kCheckpointDatasets) {
            const std::string target = std::string(kCurrentLink) + "/" + name;
            context.checkStatus(H5Lcreate_soft(target.c_str(), checkpoint.get(), name, H5P_DEFAULT, H5P_DEFAULT),
                                "create link", std::string(kCheckpointPath) + "/" + name);
        }
    }

    context.checkStatus(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
    made.remove = false;
    return std::make_unique<FileWriter>(std::move(context), std::move(file), count, 0, std::move(series), -1,
                                        std::move(three_d), std::move(friction), std::move(spin));
}

std::unique_ptr<H5mdWriter> H5mdWriter::openForResume(const std::string& path) {
    detail::ErrorPrintingOff quiet;
    Hdf5Context context(path);
    const PropertyList access = detail::writerAccess(context);
    File file = detail::openFile(context, H5F_ACC_RDWR, access.get());
    detail::shareWriteLock(context, file.get());
    // A run killed in the middle of a flush may have left data, and an index pointing to it, past
    // the end-of-allocation that the superblock records (the superblock is written last). Only
    // rows past the frame count can point there, but cutting them must not trip over it: the
    // allocation is extended to the end of the file, and the file closed and opened again so that
    // the superblock records it. H5Fincrement_filesize alone does not mark the superblock dirty
    // (HDF5 1.10.8), and the rows cut below free their chunks to the free-space manager: the next
    // frames reused that space, no allocation rewrote the superblock, and a kill then left
    // committed frames past the recorded end ("addr overflow" for every reader but --resume).
    // Between the close and the open another writer could take the file; this open then fails.
    context.checkStatus(H5Fincrement_filesize(file.get(), 0), "extend the allocated space of");
    context.checkStatus(file.close(), "close");
    file = detail::openFile(context, H5F_ACC_RDWR, access.get());
    const hid_t f = file.get();
    detail::shareWriteLock(context, f);

    std::string fallback; // readResumeData() reports it; the slot is the one it read
    const int slot = detail::readableCheckpointSlot(context, f, fallback);
    if (slot < 0) noCheckpoint(context);
    const std::string slot_path = detail::kCheckpointSlots[static_cast<std::size_t>(slot)];
    const auto checkpoint_step =
        detail::readAttribute<std::int64_t>(context, f, slot_path, "step", H5T_NATIVE_INT64);
    const std::int64_t committed = detail::committedFrames(context, f);
    if (committed < 0)
        context.invalid(std::string("no ") + detail::kFrameCountGroup + "@" + detail::kFrameCountAttribute +
                        ": not written by `particles run`?");

    std::vector<TimeSeries> series;
    const auto paths = seriesPaths(detail::objectKind(f, kPresentPath) == H5I_GROUP);
    for (std::size_t s = 0; s < paths.size(); ++s)
        series.push_back(openTimeSeries(context, f, paths[s], s < 2 ? 2 : s == kPresentSeries ? 1 : 0));
    {
        const PropertyList create(context.check(H5Dget_create_plist(series[0].value.get()), "get the properties of",
                                                series[0].value_name));
        if (H5Pget_nfilters(create.get()) > 0) keepFreedHeapForDeflate(); // frames appended deflated
    }
    const hsize_t particle_count = series[0].frame_dims[0];
    const hsize_t components = series[0].frame_dims[1];
    if ((components != 2 && components != 3) || series[1].frame_dims != series[0].frame_dims)
        context.invalid("position and velocity are not both [frames, N, 2] (or N, 3: the 3d layout)");
    std::optional<ThreeDLayout> three_d;
    std::vector<const TimeSeries*> every_series;
    for (const TimeSeries& s : series) every_series.push_back(&s);
    if (components == 3) {
        three_d.emplace();
        three_d->edges = openTimeSeries(context, f, "/particles/all/box/edges", 2);
        const std::string& name = three_d->edges.value_name;
        const auto rows = detail::readAll<double>(context, three_d->edges.value.get(), H5T_NATIVE_DOUBLE, name);
        if (three_d->edges.frame_dims != std::array<hsize_t, 2>{3, 3} || rows.size() < 9)
            context.invalid("'" + name + "' is not a series of 3 x 3 box matrices");
        std::copy(rows.begin(), rows.begin() + 9, three_d->matrix.begin());
        every_series.push_back(&three_d->edges);
    }
    std::optional<TimeSeries> spin;
    if (detail::objectKind(f, kAngularVelocityPath) == H5I_GROUP) {
        spin = openTimeSeries(context, f, kAngularVelocityPath, 1);
        every_series.push_back(&*spin);
    }
    for (const char* slot_name : detail::kCheckpointSlots) {
        const std::string id_path = std::string(slot_name) + "/id";
        Dataset ids = openDataset(context, f, id_path);
        const auto dims = detail::dimensions(context, ids.get(), id_path);
        if (dims.size() != 1 || dims[0] != particle_count) {
            context.invalid("the checkpoint does not hold the " + std::to_string(particle_count) +
                            " particles of the trajectory");
        }
    }

    // Keep the committed frames up to the checkpoint's step. Rows past the count (a run killed in
    // the middle of a frame, series of unequal length) and frames past the checkpoint (killed
    // between a frame and its checkpoint) are dropped.
    auto kept = static_cast<hsize_t>(committed);
    for (const TimeSeries* series_of : every_series) {
        const TimeSeries& s = *series_of;
        hsize_t frames = kept;
        frames = std::min(frames, extentOf(context, s.step.get(), s.step_name));
        frames = std::min(frames, extentOf(context, s.time.get(), s.time_name));
        frames = std::min(frames, extentOf(context, s.value.get(), s.value_name));
        const auto steps = detail::readAll<std::int64_t>(context, s.step.get(), H5T_NATIVE_INT64, s.step_name);
        hsize_t valid = 0;
        while (valid < frames && steps[valid] <= checkpoint_step) ++valid;
        kept = std::min(kept, valid);
    }
    // The count first (flushed), then the rows it no longer covers.
    if (kept != static_cast<hsize_t>(committed)) {
        const auto frames = static_cast<std::int64_t>(kept);
        const detail::Object group(
            context.check(H5Oopen(f, detail::kFrameCountGroup, H5P_DEFAULT), "open", detail::kFrameCountGroup));
        const std::string full = std::string(detail::kFrameCountGroup) + "@" + detail::kFrameCountAttribute;
        const Attribute attribute(
            context.check(H5Aopen(group.get(), detail::kFrameCountAttribute, H5P_DEFAULT), "open attribute", full));
        context.checkStatus(H5Awrite(attribute.get(), H5T_NATIVE_INT64, &frames), "write", full);
        context.checkStatus(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
    }
    for (const TimeSeries* s : every_series) {
        setFrames(context, s->step.get(), s->step_name, kept);
        setFrames(context, s->time.get(), s->time_name, kept);
        setFrames(context, s->value.get(), s->value_name, kept);
    }
    context.checkStatus(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
    return std::make_unique<FileWriter>(std::move(context), std::move(file), particle_count,
                                        static_cast<std::int64_t>(kept), std::move(series), slot, std::move(three_d),
                                        frictionArraysOf(context, f, particle_count), std::move(spin));
}

} // namespace particles
