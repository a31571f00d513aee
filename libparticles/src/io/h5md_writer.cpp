// H5MD 1.1 trajectory writer (DESIGN.md, "Trajectory file"), with the checkpoint group that
// `run --resume` continues from.
//
// File layout written here (N particles, F frames):
//   /h5md                       @version int32[2] = [1, 1]; author/@name; creator/@name, @version
//   /particles/all/box          @dimension int32 = 2, @boundary str[2] = ["none", "none"],
//                               edges float64[2]
//   /particles/all/position     step int64[F], time float64[F], value float64[F, N, 2]
//   /particles/all/velocity     likewise
//   /particles/all/id           int64[N] = 0…N−1;  radius, mass float64[N]   (id order)
//   /observables/<name>         step int64[F], time float64[F], value float64[F] (int64[F] for
//                               contact_count)
//   /parameters                 scene, program_version, backend (strings), threads int32,
//                               dt float64, box float64[2]  (scalar datasets: the scene text may
//                               exceed the 64 KiB that an attribute can hold)
//   /checkpoint                 @step int64, @time, @dt float64, @precision_bits int32;
//                               id int64[N] and x, y, dx, dy, ax, ay, radius, inv_mass float64[N]
//                               in the engine's memory order
//
// Crash safety. Every frame and every checkpoint ends with H5Fflush, so a run killed between two
// writes leaves a file readable up to its last frame. The file format is bounded below by
// HDF5 1.8 (H5F_LIBVER_V18): a 1.10-format superblock (v3) carries "file open for writing" flags,
// and a file not closed cleanly would then be refused by every reader until `h5clear` is run.
// The caller writes a frame, then the checkpoint of the same step; a run killed between the two
// (or in the middle of a frame) leaves frames past the checkpoint, or series of unequal length,
// and openForResume() cuts every series back to the frames up to the checkpoint's step.
//
// Time series are chunked and extendable along frames. Per-particle values use chunks of one
// frame by at most 65536 particles (1 MiB of float64 pairs): a frame is written as whole chunks
// and a reader of one frame touches only that frame. Scalar series use chunks of 1024 frames,
// since one chunk per frame would cost an index entry per eight bytes of data.

#include "particles/h5md.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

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

constexpr hsize_t kParticleChunk = 65536;
constexpr hsize_t kScalarChunk = 1024;
constexpr const char* kPositionPath = "/particles/all/position";
constexpr const char* kVelocityPath = "/particles/all/velocity";
constexpr const char* kCheckpointPath = "/checkpoint";
constexpr std::array<const char*, 4> kRealObservables{"kinetic_energy", "potential_energy",
                                                      "total_energy", "max_overlap"};
constexpr const char* kCountObservable = "contact_count";
constexpr std::array<const char*, 8> kCheckpointArrays{"x", "y", "dx", "dy", "ax", "ay",
                                                       "radius", "inv_mass"};

std::string observablePath(const char* name) { return std::string("/observables/") + name; }

/// One H5MD time-dependent element: step, time and value grow by one row per frame.
struct TimeSeries {
    std::string path;    ///< the element's group, e.g. "/particles/all/position"
    std::string step_name, time_name, value_name; ///< full dataset paths, for error messages
    Dataset step;
    Dataset time;
    Dataset value;
    int frame_rank = 0;  ///< rank of one frame of value: 0 (observables) or 2 ([N, 2])
    std::array<hsize_t, 2> frame_dims{0, 0};
};

// --- creation helpers --------------------------------------------------------------------------

Group createGroup(const Hdf5Context& context, hid_t file, const std::string& path) {
    return Group(context.check(H5Gcreate2(file, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                               "create group", path));
}

Dataspace simpleSpace(const Hdf5Context& context, int rank, const hsize_t* dims,
                      const hsize_t* max_dims = nullptr) {
    return Dataspace(context.check(H5Screate_simple(rank, dims, max_dims), "create a dataspace"));
}

Dataspace scalarSpace(const Hdf5Context& context) {
    return Dataspace(context.check(H5Screate(H5S_SCALAR), "create a dataspace"));
}

/// Creates an attribute on the object at `object` and writes `data` (in `memory_type`).
void writeAttribute(const Hdf5Context& context, hid_t file, const std::string& object,
                    const char* name, hid_t file_type, hid_t memory_type, hid_t space,
                    const void* data) {
    const std::string full = object + "@" + name;
    // Through an open object, not H5Acreate_by_name(): see FileWriter::putAttribute().
    const detail::Object holder(context.check(H5Oopen(file, object.c_str(), H5P_DEFAULT), "open", object));
    Attribute attribute(context.check(
        H5Acreate2(holder.get(), name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute", full));
    context.checkStatus(H5Awrite(attribute.get(), memory_type, data), "write", full);
}

void writeStringAttribute(const Hdf5Context& context, hid_t file, const std::string& object,
                          const char* name, const std::string& value) {
    const Datatype type = detail::makeStringType(context, value.size());
    const Dataspace space = scalarSpace(context);
    std::string padded = value;
    padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
    writeAttribute(context, file, object, name, type.get(), type.get(), space.get(), padded.data());
}

/// Creates a contiguous dataset holding `data` (a scalar when rank is 0).
void writeDataset(const Hdf5Context& context, hid_t file, const std::string& path, hid_t file_type,
                  hid_t memory_type, int rank, const hsize_t* dims, const void* data) {
    const Dataspace space = rank == 0 ? scalarSpace(context) : simpleSpace(context, rank, dims);
    Dataset dataset(context.check(H5Dcreate2(file, path.c_str(), file_type, space.get(), H5P_DEFAULT,
                                             H5P_DEFAULT, H5P_DEFAULT),
                                  "create dataset", path));
    bool empty = false;
    for (int d = 0; d < rank; ++d) empty = empty || dims[d] == 0;
    if (!empty) {
        context.checkStatus(
            H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write", path);
    }
}

void writeStringDataset(const Hdf5Context& context, hid_t file, const std::string& path,
                        const std::string& value) {
    const Datatype type = detail::makeStringType(context, value.size());
    std::string padded = value;
    padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
    writeDataset(context, file, path, type.get(), type.get(), 0, nullptr, padded.data());
}

/// An empty, extendable, chunked dataset of `rank` dimensions whose first one counts frames.
Dataset createExtendable(const Hdf5Context& context, hid_t file, const std::string& path,
                         hid_t file_type, int rank, const hsize_t* frame_dims, hsize_t chunk_frames) {
    std::array<hsize_t, 3> dims{0, 0, 0};
    std::array<hsize_t, 3> max_dims{H5S_UNLIMITED, 0, 0};
    std::array<hsize_t, 3> chunk{chunk_frames, 1, 1};
    for (int d = 1; d < rank; ++d) {
        dims[d] = frame_dims[d - 1];
        max_dims[d] = frame_dims[d - 1];
        // A chunk may not be empty; a zero-particle dimension still gets a chunk of one.
        chunk[d] = std::clamp<hsize_t>(frame_dims[d - 1], 1, d == 1 ? kParticleChunk : frame_dims[d - 1]);
    }
    const Dataspace space = simpleSpace(context, rank, dims.data(), max_dims.data());
    PropertyList create(context.check(H5Pcreate(H5P_DATASET_CREATE), "create a property list"));
    context.checkStatus(H5Pset_chunk(create.get(), rank, chunk.data()), "set the chunking of", path);
    return Dataset(context.check(H5Dcreate2(file, path.c_str(), file_type, space.get(), H5P_DEFAULT,
                                            create.get(), H5P_DEFAULT),
                                 "create dataset", path));
}

TimeSeries namedSeries(const std::string& path, int frame_rank) {
    TimeSeries series;
    series.path = path;
    series.step_name = path + "/step";
    series.time_name = path + "/time";
    series.value_name = path + "/value";
    series.frame_rank = frame_rank;
    return series;
}

TimeSeries createTimeSeries(const Hdf5Context& context, hid_t file, const std::string& path,
                            hid_t value_type, int frame_rank, std::array<hsize_t, 2> frame_dims) {
    createGroup(context, file, path);
    TimeSeries series = namedSeries(path, frame_rank);
    series.frame_dims = frame_dims;
    series.step = createExtendable(context, file, series.step_name, H5T_STD_I64LE, 1, nullptr, kScalarChunk);
    series.time = createExtendable(context, file, series.time_name, H5T_IEEE_F64LE, 1, nullptr, kScalarChunk);
    series.value = createExtendable(context, file, series.value_name, value_type, 1 + frame_rank,
                                    frame_dims.data(), frame_rank == 0 ? kScalarChunk : 1);
    return series;
}

std::string authorName() {
    const char* user = std::getenv("USER");
    return user != nullptr && *user != '\0' ? std::string(user) : std::string("particles user");
}

// --- resume helpers ----------------------------------------------------------------------------

[[noreturn]] void noCheckpoint(const Hdf5Context& context) {
    throw IoError("'" + context.path() + "' has no checkpoint: not written by `particles run`?");
}

Dataset openDataset(const Hdf5Context& context, hid_t file, const std::string& path) {
    if (detail::objectKind(file, path) != H5I_DATASET)
        context.invalid("'" + path + "' is missing: not written by `particles run`?");
    return Dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
}

TimeSeries openTimeSeries(const Hdf5Context& context, hid_t file, const std::string& path,
                          int frame_rank) {
    TimeSeries series = namedSeries(path, frame_rank);
    series.step = openDataset(context, file, series.step_name);
    series.time = openDataset(context, file, series.time_name);
    series.value = openDataset(context, file, series.value_name);
    const auto dims = detail::dimensions(context, series.value.get(), series.value_name);
    if (dims.size() != static_cast<std::size_t>(1 + frame_rank))
        context.invalid("'" + series.value_name + "' has rank " + std::to_string(dims.size()) +
                        ", expected " + std::to_string(1 + frame_rank));
    for (int d = 0; d < frame_rank; ++d) series.frame_dims[d] = dims[d + 1];
    return series;
}

hsize_t extentOf(const Hdf5Context& context, hid_t dataset, const std::string& name) {
    const auto dims = detail::dimensions(context, dataset, name);
    if (dims.empty()) context.invalid("'" + name + "' is a scalar, expected a time series");
    return dims[0];
}

void setFrames(const Hdf5Context& context, hid_t dataset, const std::string& name, hsize_t frames) {
    auto dims = detail::dimensions(context, dataset, name);
    dims.at(0) = frames;
    context.checkStatus(H5Dset_extent(dataset, dims.data()), "resize dataset", name);
}

// --- the writer --------------------------------------------------------------------------------

class FileWriter final : public H5mdWriter {
public:
    FileWriter(Hdf5Context context, File file, hsize_t particle_count, std::int64_t frames,
               std::vector<TimeSeries> series)
        : m_context(std::move(context)), m_file(std::move(file)), m_particle_count(particle_count),
          m_frames(frames), m_series(std::move(series)) {}

    ~FileWriter() override {
        detail::ErrorPrintingOff quiet;
        m_series.clear();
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
        // m_series holds position, velocity, the four real observables, then contact_count.
        for (std::size_t s = 0; s < m_series.size(); ++s) {
            const void* value = nullptr;
            hid_t type = H5T_NATIVE_DOUBLE;
            if (s == 0) {
                value = snapshot.position.data();
            } else if (s == 1) {
                value = snapshot.velocity.data();
            } else if (s < 2 + reals.size()) {
                value = reals[s - 2];
            } else {
                value = &o.contact_count;
                type = H5T_NATIVE_INT64;
            }
            append(m_series[s], snapshot.step, snapshot.time, type, value);
        }
        flush();
        ++m_frames;
    }

    void writeCheckpoint(const Checkpoint& checkpoint) override {
        detail::ErrorPrintingOff quiet;
        requireOpen("write a checkpoint to");
        const std::size_t n = checkpoint.id.size();
        if (n != m_particle_count) {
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
        // The arrays first, the step last: the attributes name the state the arrays hold.
        putArray("id", H5T_STD_I64LE, H5T_NATIVE_INT64, checkpoint.id.data());
        for (std::size_t a = 0; a < arrays.size(); ++a)
            putArray(kCheckpointArrays[a], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, arrays[a]->data());
        const std::int32_t bits = checkpoint.precision_bits;
        const Group group(m_context.check(H5Gopen2(m_file.get(), kCheckpointPath, H5P_DEFAULT),
                                          "open group", kCheckpointPath));
        putAttribute(group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &checkpoint.time);
        putAttribute(group.get(), "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &checkpoint.dt);
        putAttribute(group.get(), "precision_bits", H5T_STD_I32LE, H5T_NATIVE_INT32, &bits);
        putAttribute(group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &checkpoint.step);
        flush();
    }

    std::int64_t frameCount() const override { return m_frames; }

    void close() override {
        detail::ErrorPrintingOff quiet;
        if (!m_file.valid()) return;
        m_series.clear();
        m_context.checkStatus(m_file.close(), "close");
    }

private:
    void requireOpen(const char* what) const {
        if (!m_file.valid()) m_context.invalid(std::string("cannot ") + what + " a closed trajectory");
    }

    void flush() {
        m_context.checkStatus(H5Fflush(m_file.get(), H5F_SCOPE_GLOBAL), "flush");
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

    /// Writes /checkpoint/<name> in place, creating it on the first checkpoint.
    void putArray(const char* name, hid_t file_type, hid_t memory_type, const void* data) {
        const std::string path = std::string(kCheckpointPath) + "/" + name;
        const hsize_t n = m_particle_count;
        Dataset dataset;
        if (detail::objectKind(m_file.get(), path) == H5I_DATASET) {
            dataset = Dataset(m_context.check(H5Dopen2(m_file.get(), path.c_str(), H5P_DEFAULT),
                                              "open dataset", path));
            const auto dims = detail::dimensions(m_context, dataset.get(), path);
            if (dims.size() != 1 || dims[0] != n) {
                m_context.invalid("'" + path + "' does not hold " + std::to_string(n) + " values");
            }
        } else {
            const Dataspace space = simpleSpace(m_context, 1, &n);
            dataset = Dataset(m_context.check(H5Dcreate2(m_file.get(), path.c_str(), file_type,
                                                         space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                                         H5P_DEFAULT),
                                              "create dataset", path));
        }
        if (n == 0) return;
        m_context.checkStatus(
            H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write", path);
    }

    /// Writes the scalar attribute /checkpoint@<name>, creating it on the first checkpoint.
    /// The attribute is reached through an open handle of its group: HDF5 1.10 cannot write an
    /// existing attribute opened with H5Aopen_by_name() ("can't locate open attribute?").
    void putAttribute(hid_t group, const char* name, hid_t file_type, hid_t memory_type, const void* data) {
        const std::string full = std::string(kCheckpointPath) + "@" + name;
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
    std::vector<TimeSeries> m_series;  // position, velocity, 4 real observables, contact_count
};

/// The series in the order FileWriter::writeFrame() fills them.
std::vector<std::string> seriesPaths() {
    std::vector<std::string> paths{kPositionPath, kVelocityPath};
    for (const char* name : kRealObservables) paths.push_back(observablePath(name));
    paths.push_back(observablePath(kCountObservable));
    return paths;
}

} // namespace

std::unique_ptr<H5mdWriter> H5mdWriter::create(const std::string& path, const RunParameters& parameters,
                                               const ParticleConstants& constants) {
    detail::ErrorPrintingOff quiet;
    Hdf5Context context(path);
    const std::size_t n = constants.radius.size();
    if (constants.mass.size() != n) {
        context.invalid("particle constants disagree: " + std::to_string(n) + " radii, " +
                        std::to_string(constants.mass.size()) + " masses");
    }

    PropertyList access(context.check(H5Pcreate(H5P_FILE_ACCESS), "create a property list"));
    context.checkStatus(H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST),
                        "set the format bounds of");
    File file(context.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), "create"));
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

    // /particles/all and its box
    createGroup(context, f, "/particles");
    createGroup(context, f, "/particles/all");
    createGroup(context, f, "/particles/all/box");
    {
        const std::int32_t dimension = 2;
        const Dataspace scalar = scalarSpace(context);
        writeAttribute(context, f, "/particles/all/box", "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32,
                       scalar.get(), &dimension);
        const Datatype type = detail::makeStringType(context, 4);
        const hsize_t two = 2;
        const Dataspace space = simpleSpace(context, 1, &two);
        const char boundary[] = "nonenone"; // two fixed-length strings of 4 bytes
        writeAttribute(context, f, "/particles/all/box", "boundary", type.get(), type.get(), space.get(),
                       boundary);
        writeDataset(context, f, "/particles/all/box/edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &two,
                     parameters.box.data());
    }

    // Per-particle constants, id order.
    const hsize_t count = n;
    {
        std::vector<std::int64_t> ids(n);
        for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int64_t>(i);
        writeDataset(context, f, "/particles/all/id", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &count,
                     ids.data());
        writeDataset(context, f, "/particles/all/radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &count,
                     constants.radius.data());
        writeDataset(context, f, "/particles/all/mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &count,
                     constants.mass.data());
    }

    // Time series, in the order writeFrame() fills them.
    std::vector<TimeSeries> series;
    const auto paths = seriesPaths();
    series.push_back(createTimeSeries(context, f, paths[0], H5T_IEEE_F64LE, 2, {count, 2}));
    series.push_back(createTimeSeries(context, f, paths[1], H5T_IEEE_F64LE, 2, {count, 2}));
    createGroup(context, f, "/observables");
    for (std::size_t s = 2; s < paths.size(); ++s) {
        const hid_t type = s + 1 == paths.size() ? H5T_STD_I64LE : H5T_IEEE_F64LE;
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

    // /checkpoint: filled by writeCheckpoint().
    createGroup(context, f, kCheckpointPath);

    context.checkStatus(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
    return std::make_unique<FileWriter>(std::move(context), std::move(file), count, 0, std::move(series));
}

std::unique_ptr<H5mdWriter> H5mdWriter::openForResume(const std::string& path) {
    detail::ErrorPrintingOff quiet;
    Hdf5Context context(path);
    File file = detail::openFile(context, H5F_ACC_RDWR);
    const hid_t f = file.get();

    if (!detail::attributeExists(f, kCheckpointPath, "step") ||
        detail::objectKind(f, std::string(kCheckpointPath) + "/id") != H5I_DATASET) {
        noCheckpoint(context);
    }
    const auto checkpoint_step =
        detail::readAttribute<std::int64_t>(context, f, kCheckpointPath, "step", H5T_NATIVE_INT64);

    std::vector<TimeSeries> series;
    const auto paths = seriesPaths();
    for (std::size_t s = 0; s < paths.size(); ++s)
        series.push_back(openTimeSeries(context, f, paths[s], s < 2 ? 2 : 0));
    const hsize_t particle_count = series[0].frame_dims[0];
    if (series[0].frame_dims[1] != 2 || series[1].frame_dims != series[0].frame_dims)
        context.invalid("position and velocity are not both [frames, N, 2]");
    {
        const std::string id_path = std::string(kCheckpointPath) + "/id";
        Dataset ids = openDataset(context, f, id_path);
        const auto dims = detail::dimensions(context, ids.get(), id_path);
        if (dims.size() != 1 || dims[0] != particle_count) {
            context.invalid("the checkpoint does not hold the " + std::to_string(particle_count) +
                            " particles of the trajectory");
        }
    }

    // Keep, in every series, the frames up to the checkpoint's step; series of unequal length (a
    // run killed in the middle of a frame) are cut to the shortest.
    hsize_t kept = std::numeric_limits<hsize_t>::max();
    for (const TimeSeries& s : series) {
        hsize_t frames = extentOf(context, s.step.get(), s.step_name);
        frames = std::min(frames, extentOf(context, s.time.get(), s.time_name));
        frames = std::min(frames, extentOf(context, s.value.get(), s.value_name));
        const auto steps = detail::readAll<std::int64_t>(context, s.step.get(), H5T_NATIVE_INT64, s.step_name);
        hsize_t valid = 0;
        while (valid < frames && steps[valid] <= checkpoint_step) ++valid;
        kept = std::min(kept, valid);
    }
    for (const TimeSeries& s : series) {
        setFrames(context, s.step.get(), s.step_name, kept);
        setFrames(context, s.time.get(), s.time_name, kept);
        setFrames(context, s.value.get(), s.value_name, kept);
    }
    context.checkStatus(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
    return std::make_unique<FileWriter>(std::move(context), std::move(file), particle_count,
                                        static_cast<std::int64_t>(kept), std::move(series));
}

} // namespace particles
