// Frames of an H5MD trajectory for `render --from` (TrajectoryReader, particles/render.hpp).
//
// particles::h5md reads resume data and last frames; a renderer needs every frame, one at a
// time, without holding the trajectory in memory. This reader keeps the file open and reads one
// hyperslab [k, 0:N, 0:2] per frame, converted by HDF5 to double whatever the stored type.
// It uses particles::h5md's internal HDF5 helpers (io/hdf5_handle.hpp: RAII handles, error
// messages naming file and object), so its failures read like the writer's.
//
// Accepted layout (H5MD 1.1, what `particles run` writes, and what LAMMPS / h5py scripts write):
//   /particles/<group>/position/{value [F, N, 2], step [F] or scalar interval, time likewise}
//                              ([F, N, 3] with z = 0 too: the 3d layout; a non-zero z is refused)
//   /particles/<group>/velocity/value [F, N, 2]      optional: without it every disk is at rest
//   /particles/<group>/radius  [N], or a group whose value is [F, N] (its first frame is used)
//   /particles/<group>/box     edges [2] as a dataset or an attribute, or a series edges/value
//   /parameters/scene          optional: the resolved scene of `particles run`
// <group> is "all" when present, else the first group under /particles in name order. In our own
// files only the first /particles/all@frames rows are frames. A file that `particles run` is still
// writing reads as its last flush left it (detail::readWhileWritten tries again mid-flush).

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"
#include "particles/render.hpp"

namespace particles {
namespace {

using detail::Dataset;
using detail::Dataspace;
using detail::File;
using detail::Hdf5Context;

std::string particleGroup(const Hdf5Context& context, hid_t file) {
    if (detail::objectKind(file, "/particles") != H5I_GROUP) context.invalid("no /particles group: not an H5MD trajectory");
    if (detail::objectKind(file, "/particles/all") == H5I_GROUP) return "/particles/all";
    H5G_info_t info{};
    context.checkStatus(H5Gget_info_by_name(file, "/particles", &info, H5P_DEFAULT), "list", "/particles");
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t length = H5Lget_name_by_idx(file, "/particles", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (length < 0) context.fail("list", "/particles");
        std::string name(static_cast<std::size_t>(length) + 1, '\0');
        if (H5Lget_name_by_idx(file, "/particles", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT) < 0)
            context.fail("list", "/particles");
        name.resize(static_cast<std::size_t>(length));
        if (detail::objectKind(file, "/particles/" + name) == H5I_GROUP) return "/particles/" + name;
    }
    context.invalid("no particle group under /particles");
}

Dataset openDataset(const Hdf5Context& context, hid_t file, const std::string& path) {
    if (detail::objectKind(file, path) != H5I_DATASET) context.invalid("no dataset '" + path + "'");
    return Dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
}

template <class T>
std::vector<T> readWhole(const Hdf5Context& context, hid_t file, const std::string& path, hid_t type) {
    const Dataset dataset = openDataset(context, file, path);
    return detail::readAll<T>(context, dataset.get(), type, path);
}

class H5mdTrajectoryReader final : public TrajectoryReader {
public:
    explicit H5mdTrajectoryReader(const std::string& path) : m_context(path) {
        detail::ErrorPrintingOff quiet;
        m_file = detail::openFile(m_context, H5F_ACC_RDONLY);
        const hid_t f = m_file.get();
        const std::string group = particleGroup(m_context, f);
        m_group = group;

        // Positions: [F, N, 2].
        if (detail::objectKind(f, group + "/position") != H5I_GROUP)
            m_context.invalid("'" + group + "/position' is not a time series (a group with value, step, time)");
        m_position = openDataset(m_context, f, group + "/position/value");
        const auto dims = detail::dimensions(m_context, m_position.get(), group + "/position/value");
        // [F, N, 3] with z = 0 (our 3d layout, 3D writers of planar systems) reads as [F, N, 2].
        if (dims.size() != 3 || (dims[2] != 2 && dims[2] != 3))
            m_context.invalid("'" + group + "/position/value' is not [frames, N, 2] (particles is 2D)");
        m_components = static_cast<std::size_t>(dims[2]);
        m_frames = static_cast<std::int64_t>(dims[0]);
        // Our own files count their complete frames (rows past it: a frame being written, or cut
        // short by a kill); another writer's file has no count.
        if (group == detail::kFrameCountGroup) {
            const std::int64_t committed = detail::committedFrames(m_context, f);
            if (committed >= 0) m_frames = std::min(m_frames, committed);
            m_frames_counted = committed >= 0;
        }
        if (m_frames == 0) m_context.invalid("'" + group + "/position/value' has no frames");
        m_count = static_cast<std::size_t>(dims[1]);

        m_steps = readSeries<std::int64_t>(group + "/position/step", H5T_NATIVE_INT64);
        m_times = readSeries<double>(group + "/position/time", H5T_NATIVE_DOUBLE);

        if (detail::objectKind(f, group + "/velocity/value") == H5I_DATASET) {
            Dataset velocity = openDataset(m_context, f, group + "/velocity/value");
            const auto vdims = detail::dimensions(m_context, velocity.get(), group + "/velocity/value");
            if (vdims.size() == 3 && vdims[0] >= static_cast<hsize_t>(m_frames) && vdims[1] == dims[1] && vdims[2] == dims[2])
                m_velocity = std::move(velocity);
        }

        // Scenes with friction: the step-centred ω per disk, [F, N] (render's color_by = "spin").
        if (detail::objectKind(f, group + "/angular_velocity/value") == H5I_DATASET) {
            Dataset spin = openDataset(m_context, f, group + "/angular_velocity/value");
            const auto sdims = detail::dimensions(m_context, spin.get(), group + "/angular_velocity/value");
            if (sdims.size() == 2 && sdims[0] >= static_cast<hsize_t>(m_frames) && sdims[1] == dims[1])
                m_spin = std::move(spin);
        }

        const std::string radius = group + "/radius";
        if (detail::objectKind(f, radius) == H5I_DATASET) {
            m_radius = readWhole<double>(m_context, f, radius, H5T_NATIVE_DOUBLE);
        } else if (detail::objectKind(f, radius + "/value") == H5I_DATASET) {
            auto all = readWhole<double>(m_context, f, radius + "/value", H5T_NATIVE_DOUBLE);
            if (all.size() >= m_count) m_radius.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(m_count));
        } else {
            m_context.invalid("no '" + radius + "': the disks' sizes are unknown");
        }
        if (m_radius.size() != m_count)
            m_context.invalid("'" + radius + "' holds " + std::to_string(m_radius.size()) + " values for " +
                              std::to_string(m_count) + " particles");

        const std::string box = group + "/box";
        if (detail::objectKind(f, box + "/edges") == H5I_DATASET) {
            const auto edges = readWhole<double>(m_context, f, box + "/edges", H5T_NATIVE_DOUBLE);
            if (edges.size() == 2) m_box = {edges[0], edges[1]};
        } else if (detail::objectKind(f, box + "/edges/value") == H5I_DATASET) {
            // A time series (the 3d layout: [F, 3, 3] matrices; or [F, D] vectors): its first frame.
            const std::string name = box + "/edges/value";
            const Dataset series = openDataset(m_context, f, name);
            const auto edges = detail::readAll<double>(m_context, series.get(), H5T_NATIVE_DOUBLE, name);
            const auto edge_dims = detail::dimensions(m_context, series.get(), name);
            if (edge_dims.size() == 3 && edges.size() >= 5) m_box = {edges[0], edges[edge_dims[2] + 1]};
            else if (edge_dims.size() == 2 && edges.size() >= 2) m_box = {edges[0], edges[1]};
        } else if (detail::attributeExists(f, box, "edges")) {
            detail::Object holder(m_context.check(H5Oopen(f, box.c_str(), H5P_DEFAULT), "open", box));
            detail::Attribute attribute(m_context.check(H5Aopen(holder.get(), "edges", H5P_DEFAULT), "open attribute", box + "@edges"));
            double edges[2] = {0.0, 0.0};
            detail::Dataspace space(m_context.check(H5Aget_space(attribute.get()), "get the dataspace of", box + "@edges"));
            if (detail::elementCount(m_context, space.get(), box + "@edges") == 2 &&
                H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, edges) >= 0)
                m_box = {edges[0], edges[1]};
        }
        if (detail::objectKind(f, "/parameters/scene") == H5I_DATASET) {
            const Dataset scene = openDataset(m_context, f, "/parameters/scene");
            m_scene = detail::readString(m_context, scene.get(), false, "/parameters/scene");
        }
        if (!(m_box[0] > 0.0 && m_box[1] > 0.0) && m_scene.empty())
            m_context.invalid("no box edges in '" + box + "': the world's size is unknown");
        // The last frame, read once now: a file being written fails here, where open() tries again,
        // rather than in the middle of a render.
        Snapshot probe;
        readOnce(m_frames - 1, probe);
    }

    std::int64_t frameCount() const override { return m_frames; }
    std::int64_t step(std::int64_t frame) const override { return m_steps[static_cast<std::size_t>(frame)]; }
    double time(std::int64_t frame) const override { return m_times[static_cast<std::size_t>(frame)]; }
    std::size_t particleCount() const override { return m_count; }
    bool hasVelocity() const override { return m_velocity.valid(); }
    const std::vector<double>& radius() const override { return m_radius; }
    std::array<double, 2> box() const override { return m_box; }
    const std::string& sceneToml() const override { return m_scene; }

    void read(std::int64_t frame, Snapshot& out) const override {
        if (frame < 0 || frame >= m_frames)
            throw IoError("'" + m_context.path() + "': no frame " + std::to_string(frame) + " (it has " + std::to_string(m_frames) + ")");
        detail::readWhileWritten(m_context.path(), [&] { readOnce(frame, out); });
    }

private:
    void readOnce(std::int64_t frame, Snapshot& out) const {
        detail::ErrorPrintingOff quiet;
        out.step = step(frame);
        out.time = time(frame);
        out.observables = {};
        readFrame(m_position, "position", frame, out.position);
        if (m_velocity.valid()) readFrame(m_velocity, "velocity", frame, out.velocity);
        else out.velocity.assign(2 * m_count, 0.0);
        if (m_spin.valid())
            detail::readFrameRows(m_context, m_spin.get(), m_group + "/angular_velocity/value", frame, m_count, 1,
                                  out.angular_velocity);
        else
            out.angular_velocity.clear();
    }

    /// A per-frame series [F], or a scalar H5MD "fixed interval" (value k · interval).
    template <class T>
    std::vector<T> readSeries(const std::string& path, hid_t type) const {
        auto values = readWhole<T>(m_context, m_file.get(), path, type);
        if (values.size() == 1 && m_frames > 1) {
            const T interval = values[0];
            values.resize(static_cast<std::size_t>(m_frames));
            for (std::size_t k = 0; k < values.size(); ++k) values[k] = static_cast<T>(k) * interval;
        }
        if (values.size() > static_cast<std::size_t>(m_frames) && m_frames_counted)
            values.resize(static_cast<std::size_t>(m_frames)); // rows past the count of complete frames
        if (values.size() != static_cast<std::size_t>(m_frames))
            m_context.invalid("'" + path + "' holds " + std::to_string(values.size()) + " values for " +
                              std::to_string(m_frames) + " frames");
        return values;
    }

    void readFrame(const Dataset& dataset, const char* name, std::int64_t frame, std::vector<double>& out) const {
        // Named in full: a damaged chunk's error says which dataset (issue 18).
        detail::readFrameRows(m_context, dataset.get(), m_group + "/" + name + "/value", frame, m_count, m_components, out);
    }

    Hdf5Context m_context;
    File m_file;
    Dataset m_position, m_velocity, m_spin;
    std::string m_group; ///< the particle group, e.g. /particles/all
    std::int64_t m_frames = 0;
    bool m_frames_counted = false; ///< the file has /particles/all@frames (ours)
    std::size_t m_count = 0;
    std::size_t m_components = 2; ///< values per row as stored: 2, or 3 (z = 0)
    std::vector<std::int64_t> m_steps;
    std::vector<double> m_times;
    std::vector<double> m_radius;
    std::array<double, 2> m_box{0.0, 0.0};
    std::string m_scene;
};

} // namespace

std::unique_ptr<TrajectoryReader> TrajectoryReader::open(const std::string& path) {
    // A trajectory that `particles run` is writing may be caught in the middle of a flush.
    return detail::readWhileWritten(path, [&] { return std::make_unique<H5mdTrajectoryReader>(path); });
}

} // namespace particles
