// H5MD readers: the resume data of our own trajectories, and the last frame of any H5MD file
// (a `spawn = "file"` group, `render --from`).
//
// readLastFrame() accepts what H5MD 1.1 allows for a particle element, written by us or by another
// program (LAMMPS, HALMD, h5py scripts):
//   - time-dependent: a group with value [frames, N, 2] (or [frames, N] for radius, mass): the
//     last frame is read;
//   - time-independent: a dataset [N, 2] (or [N]).
// Vectors [.., N, 3] whose z are all 0 (our 3d layout, a 3D writer's planar system) read as [.., N, 2];
// a non-zero z is refused with the row that has it.
// Any stored numeric type is read through H5T_NATIVE_DOUBLE: HDF5 converts float32 and integers.
// The particle group is /particles/all when present, else the first group under /particles in
// name order. The last frame of an element is the last row that its value, step and time (where
// they are series) all hold; in our own files it is also at most /particles/all@frames, the count
// of complete frames (a run killed in the middle of a frame leaves rows past it).
//
// readResumeData() reads the committed checkpoint slot (hdf5_handle.hpp, "what the writer and the
// readers of our own trajectories share"), or the other one when the committed one fails its
// checksum (detail::readableCheckpointSlot; ResumeData::warnings says so).

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include "io/checkpoint_friction.hpp"
#include "io/hdf5_handle.hpp"
#include "particles/h5md.hpp"

namespace particles {
namespace {

using detail::Dataset;
using detail::Dataspace;
using detail::Datatype;
using detail::File;
using detail::Hdf5Context;

[[noreturn]] void noCheckpoint(const Hdf5Context& context) {
    throw IoError("'" + context.path() + "' has no checkpoint: not written by `particles run`?");
}

Dataset openDataset(const Hdf5Context& context, hid_t file, const std::string& path) {
    return Dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
}

/// A dataset that must hold exactly `count` values (any count when `count` is negative).
template <class T>
std::vector<T> readVector(const Hdf5Context& context, hid_t file, const std::string& path,
                          hid_t memory_type, long long count) {
    const Dataset dataset = openDataset(context, file, path);
    const auto dims = detail::dimensions(context, dataset.get(), path);
    if (dims.size() != 1 || (count >= 0 && dims[0] != static_cast<hsize_t>(count))) {
        context.invalid("'" + path + "' does not hold " +
                        (count >= 0 ? std::to_string(count) + " values" : std::string("a list")));
    }
    return detail::readAll<T>(context, dataset.get(), memory_type, path);
}

template <class T>
T readScalarDataset(const Hdf5Context& context, hid_t file, const std::string& path, hid_t memory_type) {
    const Dataset dataset = openDataset(context, file, path);
    const Dataspace space(context.check(H5Dget_space(dataset.get()), "get the dataspace of", path));
    if (detail::elementCount(context, space.get(), path) != 1) context.invalid("'" + path + "' is not a scalar");
    T value{};
    context.checkStatus(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
                        "read", path);
    return value;
}

std::string readStringDataset(const Hdf5Context& context, hid_t file, const std::string& path) {
    const Dataset dataset = openDataset(context, file, path);
    return detail::readString(context, dataset.get(), false, path);
}

/// The particle group: "all" if present, else the first group under /particles by name.
std::string particleGroup(const Hdf5Context& context, hid_t file) {
    if (detail::objectKind(file, "/particles") != H5I_GROUP)
        context.invalid("no /particles group: not an H5MD trajectory");
    if (detail::objectKind(file, "/particles/all") == H5I_GROUP) return "/particles/all";
    H5G_info_t info{};
    context.checkStatus(H5Gget_info_by_name(file, "/particles", &info, H5P_DEFAULT), "list", "/particles");
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t length = H5Lget_name_by_idx(file, "/particles", H5_INDEX_NAME, H5_ITER_INC, i,
                                                  nullptr, 0, H5P_DEFAULT);
        if (length < 0) context.fail("list", "/particles");
        std::string name(static_cast<std::size_t>(length) + 1, '\0');
        if (H5Lget_name_by_idx(file, "/particles", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                               name.size(), H5P_DEFAULT) < 0) {
            context.fail("list", "/particles");
        }
        name.resize(static_cast<std::size_t>(length));
        const std::string path = "/particles/" + name;
        if (detail::objectKind(file, path) == H5I_GROUP) return path;
    }
    context.invalid("no particle group under /particles");
}

/// A per-particle element's last value: `components` = 2 for [N, 2] vectors, 1 for [N] scalars.
/// Returns an empty vector when the element is absent (and `required` is false).
/// `frame_limit` caps the frames counted (-1: no cap).
std::vector<double> readLastValue(const Hdf5Context& context, hid_t file, const std::string& element,
                                  int components, bool required, std::int64_t frame_limit,
                                  hsize_t* particle_count) {
    const H5I_type_t kind = detail::objectKind(file, element);
    std::string path = element;
    bool time_dependent = false;
    if (kind == H5I_GROUP) {
        path += "/value";
        time_dependent = true;
        if (detail::objectKind(file, path) != H5I_DATASET)
            context.invalid("'" + element + "' has no 'value' dataset");
    } else if (kind != H5I_DATASET) {
        // Linked but not openable (its header fails its checksum) is damage, not an optional
        // element left out: a damaged radius was read as none and spawned disks of the scene's size.
        const std::string parent = element.substr(0, element.rfind('/'));
        if (kind == H5I_BADID && detail::pathExists(file, parent) && H5Lexists(file, element.c_str(), H5P_DEFAULT) > 0)
            detail::Object(context.check(H5Oopen(file, element.c_str(), H5P_DEFAULT), "open", element));
        if (required) context.invalid("no '" + element + "'");
        return {};
    }

    const Dataset dataset = openDataset(context, file, path);
    {
        const Datatype type(context.check(H5Dget_type(dataset.get()), "get the type of", path));
        const H5T_class_t type_class = H5Tget_class(type.get());
        if (type_class != H5T_FLOAT && type_class != H5T_INTEGER)
            context.invalid("'" + path + "' is not numeric");
    }
    const auto dims = detail::dimensions(context, dataset.get(), path);
    const std::size_t rank = (time_dependent ? 1 : 0) + (components == 1 ? 1 : 2);
    if (dims.size() != rank) {
        context.invalid("'" + path + "' has rank " + std::to_string(dims.size()) + ", expected " +
                        std::to_string(rank) + (time_dependent ? " (frames, N" : " (N") +
                        (components == 1 ? ")" : ", 2)"));
    }
    // 3D vectors with z = 0 (our 3d layout, a 3D writer's planar system) read as 2D ones.
    const auto stored = components == 1 ? std::size_t{1} : static_cast<std::size_t>(dims.back());
    if (components != 1 && stored != 2 && stored != 3) {
        context.invalid("'" + path + "': dimension " + std::to_string(dims.back()) +
                        " not supported (particles is 2D)");
    }
    hsize_t frames = time_dependent ? dims[0] : 0;
    if (time_dependent) {
        // A frame is complete when every part of the element holds it.
        for (const char* part : {"/step", "/time"}) {
            const std::string part_path = element + part;
            if (detail::objectKind(file, part_path) != H5I_DATASET) continue;
            const Dataset series = openDataset(context, file, part_path);
            const auto part_dims = detail::dimensions(context, series.get(), part_path);
            if (part_dims.size() == 1) frames = std::min(frames, part_dims[0]); // not a scalar (fixed step)
        }
        if (frame_limit >= 0) frames = std::min(frames, static_cast<hsize_t>(frame_limit));
        if (frames == 0) context.invalid("'" + path + "' has no frames");
    }

    const hsize_t n = dims[time_dependent ? 1 : 0];
    if (*particle_count == 0 && required) *particle_count = n;
    if (n != *particle_count) {
        context.invalid("'" + path + "' holds " + std::to_string(n) + " particles, the position " +
                        std::to_string(*particle_count));
    }

    std::vector<double> values(static_cast<std::size_t>(n) * stored);
    if (values.empty()) return values;
    if (!time_dependent) {
        context.checkStatus(
            H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
            "read", path);
    } else if (rank == 3) {
        detail::readFrameRows(context, dataset.get(), path, static_cast<std::int64_t>(frames - 1),
                              static_cast<std::size_t>(n), stored, values);
        return values;
    } else {
        const hsize_t start[2] = {frames - 1, 0};
        const hsize_t count[2] = {1, n};
        const Dataspace file_space(context.check(H5Dget_space(dataset.get()), "get the dataspace of", path));
        context.checkStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
                            "select the last frame of", path);
        const std::string frame_name = path + " frame " + std::to_string(frames - 1);
        const Dataspace memory_space(context.check(H5Screate_simple(2, count, nullptr), "create a dataspace"));
        context.checkStatus(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(),
                                    H5P_DEFAULT, values.data()),
                            "read", frame_name);
    }
    if (components != 1) detail::keepPlanar(context, path, stored, values);
    return values;
}

ResumeData readResumeDataOnce(const std::string& path) {
    detail::ErrorPrintingOff quiet;
    const Hdf5Context context(path);
    const File file = detail::openFile(context, H5F_ACC_RDONLY);
    const hid_t f = file.get();

    static const char* const kArrays[] = {"x", "y", "dx", "dy", "ax", "ay", "radius", "inv_mass"};
    for (const char* name : {"scene", "backend", "threads", "dt", "box"}) {
        if (detail::objectKind(f, std::string("/parameters/") + name) != H5I_DATASET) noCheckpoint(context);
    }
    std::string fallback;
    const int slot = detail::readableCheckpointSlot(context, f, fallback);
    if (slot < 0) noCheckpoint(context);
    const std::string base = detail::kCheckpointSlots[static_cast<std::size_t>(slot)];

    ResumeData data;
    if (!fallback.empty()) data.warnings.push_back(fallback);
    RunParameters& p = data.parameters;
    p.scene_toml = readStringDataset(context, f, "/parameters/scene");
    p.backend = readStringDataset(context, f, "/parameters/backend");
    p.threads = readScalarDataset<int>(context, f, "/parameters/threads", H5T_NATIVE_INT);
    p.dt = readScalarDataset<double>(context, f, "/parameters/dt", H5T_NATIVE_DOUBLE);
    const auto box = readVector<double>(context, f, "/parameters/box", H5T_NATIVE_DOUBLE, 2);
    p.box = {box[0], box[1]};

    Checkpoint& c = data.checkpoint;
    c.step = detail::readAttribute<std::int64_t>(context, f, base, "step", H5T_NATIVE_INT64);
    c.time = detail::readAttribute<double>(context, f, base, "time", H5T_NATIVE_DOUBLE);
    c.dt = detail::readAttribute<double>(context, f, base, "dt", H5T_NATIVE_DOUBLE);
    c.precision_bits = detail::readAttribute<int>(context, f, base, "precision_bits", H5T_NATIVE_INT);
    c.id = readVector<std::int64_t>(context, f, base + "/id", H5T_NATIVE_INT64, -1);
    const auto n = static_cast<long long>(c.id.size());
    std::vector<double>* arrays[] = {&c.x, &c.y, &c.dx, &c.dy, &c.ax, &c.ay, &c.radius, &c.inv_mass};
    for (std::size_t a = 0; a < std::size(arrays); ++a)
        *arrays[a] = readVector<double>(context, f, base + "/" + kArrays[a], H5T_NATIVE_DOUBLE, n);
    // With open sides the slot holds fewer disks than the file: the first @count entries.
    c.total = n;
    if (detail::attributeExists(f, base, detail::kSlotCountAttribute)) {
        const auto count = detail::readAttribute<std::int64_t>(context, f, base, detail::kSlotCountAttribute, H5T_NATIVE_INT64);
        if (count < 0 || count > n)
            context.invalid("'" + base + "@" + detail::kSlotCountAttribute + "' = " + std::to_string(count) +
                            " is not a count of 0.." + std::to_string(n) + " particles");
        c.id.resize(static_cast<std::size_t>(count));
        for (std::size_t a = 0; a < std::size(arrays); ++a) arrays[a]->resize(static_cast<std::size_t>(count));
    }
    // With friction, ω, torques and slips (io/checkpoint_friction.hpp) of the disks the slot
    // holds (c.id, cut to @count above); none in a frictionless file.
    {
        std::vector<std::pair<detail::FrictionArray, std::vector<double>>> friction;
        for (const char* name : detail::kOptionalCheckpointDatasets) {
            const std::string array_path = base + "/" + name;
            if (detail::objectKind(f, array_path) != H5I_DATASET) continue;
            auto values = readVector<double>(context, f, array_path, H5T_NATIVE_DOUBLE, -1);
            if (n == 0 || values.size() % static_cast<std::size_t>(n) != 0)
                context.invalid("'" + array_path + "' does not hold a whole number of values per particle");
            friction.push_back({{name, values.size() / static_cast<std::size_t>(n)}, std::move(values)});
        }
        if (const std::string error = detail::unpackFriction(friction, static_cast<std::size_t>(n), c); !error.empty())
            context.invalid(error);
    }
    // The overlap monitor's record; a file of an earlier version has none (zero: start afresh).
    double* reals[] = {&c.overlap.deepest, &c.overlap.warned};
    std::int64_t* counts[] = {&c.overlap.deepest_step, &c.overlap.steps_over};
    for (std::size_t a = 0; a < std::size(reals); ++a)
        if (detail::attributeExists(f, base, detail::kOverlapRealAttributes[a]))
            *reals[a] = detail::readAttribute<double>(context, f, base, detail::kOverlapRealAttributes[a], H5T_NATIVE_DOUBLE);
    for (std::size_t a = 0; a < std::size(counts); ++a)
        if (detail::attributeExists(f, base, detail::kOverlapCountAttributes[a]))
            *counts[a] = detail::readAttribute<std::int64_t>(context, f, base, detail::kOverlapCountAttributes[a],
                                                             H5T_NATIVE_INT64);
    // The neighbour list's schedule; an earlier version's file has none (-1: rebuilt afresh).
    if (detail::attributeExists(f, base, detail::kListDriftAttribute) &&
        detail::attributeExists(f, base, detail::kListReorderAttribute)) {
        c.list_drift = detail::readAttribute<double>(context, f, base, detail::kListDriftAttribute, H5T_NATIVE_DOUBLE);
        c.list_last_reorder =
            detail::readAttribute<std::int64_t>(context, f, base, detail::kListReorderAttribute, H5T_NATIVE_INT64);
        if (!std::isfinite(c.list_drift) || c.list_drift < 0 || c.list_last_reorder > c.step)
            context.invalid("'" + base + "@" + detail::kListDriftAttribute + "' and '@" + detail::kListReorderAttribute +
                            "' are not a drift >= 0 and a step <= the checkpoint's");
    }
    return data;
}

LoadedFrame readLastFrameOnce(const std::string& path) {
    detail::ErrorPrintingOff quiet;
    const Hdf5Context context(path);
    const File file = detail::openFile(context, H5F_ACC_RDONLY);
    const hid_t f = file.get();
    const std::string group = particleGroup(context, f);

    // Our own trajectories count their complete frames; another writer's file has no count.
    const std::int64_t limit = group == detail::kFrameCountGroup ? detail::committedFrames(context, f) : -1;
    LoadedFrame frame;
    hsize_t n = 0;
    frame.position = readLastValue(context, f, group + "/position", 2, true, limit, &n);
    frame.velocity = readLastValue(context, f, group + "/velocity", 2, false, limit, &n);
    frame.radius = readLastValue(context, f, group + "/radius", 1, false, limit, &n);
    frame.mass = readLastValue(context, f, group + "/mass", 1, false, limit, &n);
    // Disks that left through an open side (world.open) are not part of the frame.
    const std::vector<double> present = readLastValue(context, f, group + "/present", 1, false, limit, &n);
    if (!present.empty()) {
        std::size_t kept = 0;
        for (std::size_t i = 0; i < present.size(); ++i) {
            if (present[i] == 0.0) continue;
            for (std::vector<double>* v : {&frame.position, &frame.velocity})
                if (!v->empty()) (*v)[2 * kept] = (*v)[2 * i], (*v)[2 * kept + 1] = (*v)[2 * i + 1];
            for (std::vector<double>* v : {&frame.radius, &frame.mass})
                if (!v->empty()) (*v)[kept] = (*v)[i];
            ++kept;
        }
        for (std::vector<double>* v : {&frame.position, &frame.velocity})
            if (!v->empty()) v->resize(2 * kept);
        for (std::vector<double>* v : {&frame.radius, &frame.mass})
            if (!v->empty()) v->resize(kept);
    }
    return frame;
}

} // namespace

// A file being written (`particles run` shares its lock with readers) can be read in between two
// flushes: try again while it changes (detail::readWhileWritten).
ResumeData readResumeData(const std::string& path) {
    return detail::readWhileWritten(path, [&] { return readResumeDataOnce(path); });
}

LoadedFrame readLastFrame(const std::string& path) {
    return detail::readWhileWritten(path, [&] { return readLastFrameOnce(path); });
}

} // namespace particles
