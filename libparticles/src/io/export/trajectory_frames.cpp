// A `particles run` trajectory opened for export (TrajectoryFrames, particles/export.hpp).
//
// The exports address datasets by their stored shape and type (XDMF points into the file in
// place), so this reader records them beside the values. It reads our own layout only: the
// exports state what they write (ids, masses, box) and another writer's H5MD may lack them.
// The frame count is /particles/all@frames; rows past it are not part of the trajectory.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"
#include "particles/trajectory_export.hpp"

namespace particles {
namespace {

using detail::Dataset;
using detail::Hdf5Context;

constexpr const char* kGroup = "/particles/all";

class H5mdTrajectoryFrames final : public TrajectoryFrames {
public:
    explicit H5mdTrajectoryFrames(const std::string& path) : m_context(path) {
        detail::ErrorPrintingOff quiet;
        m_file = detail::openFile(m_context, H5F_ACC_RDONLY);
        const hid_t f = m_file.get();
        TrajectoryContents& c = m_contents;
        c.path = path;
        if (detail::objectKind(f, kGroup) != H5I_GROUP)
            m_context.invalid("no /particles/all group: not a trajectory of `particles run`");

        c.position = describe(std::string(kGroup) + "/position/value", true);
        // [frames, N, 3] is the 3d layout (z = 0, checked as each frame is read).
        if (c.position.dims.size() != 3 || (c.position.dims[2] != 2 && c.position.dims[2] != 3)) {
            m_context.invalid("'" + c.position.path + "' is not [frames, N, 2]: " +
                              (c.position.dims.size() == 3 ? std::to_string(c.position.dims[2]) + "D positions; "
                                                           : std::string()) +
                              "particles exports 2D trajectories");
        }
        c.particles = static_cast<std::size_t>(c.position.dims[1]);
        const std::int64_t committed = detail::committedFrames(m_context, f);
        c.frames = std::min<std::int64_t>(static_cast<std::int64_t>(c.position.dims[0]),
                                          committed >= 0 ? committed : static_cast<std::int64_t>(c.position.dims[0]));
        if (c.frames == 0) m_context.invalid("'" + c.position.path + "' has no frames");
        m_position = open(c.position.path);

        c.velocity = describe(std::string(kGroup) + "/velocity/value", false);
        if (!c.velocity.path.empty()) {
            if (c.velocity.dims != c.position.dims)
                m_context.invalid("'" + c.velocity.path + "' does not have the shape of the positions");
            m_velocity = open(c.velocity.path);
        }
        c.steps = perFrame<std::int64_t>(std::string(kGroup) + "/position/step", H5T_NATIVE_INT64);
        c.times = perFrame<double>(std::string(kGroup) + "/position/time", H5T_NATIVE_DOUBLE);
        c.id_dataset = describe(std::string(kGroup) + "/id", true);
        c.radius_dataset = describe(std::string(kGroup) + "/radius", true);
        c.mass_dataset = describe(std::string(kGroup) + "/mass", true);
        c.present = describe(std::string(kGroup) + "/present/value", false);
        c.id = perParticle<std::int64_t>(c.id_dataset.path, H5T_NATIVE_INT64);
        c.radius = perParticle<double>(c.radius_dataset.path, H5T_NATIVE_DOUBLE);
        c.mass = perParticle<double>(c.mass_dataset.path, H5T_NATIVE_DOUBLE);
        // The world's size as the run stored it: box/edges is [2], or a series of matrices (3d layout).
        const std::string edges = "/parameters/box";
        const auto box = readAll<double>(edges, H5T_NATIVE_DOUBLE);
        if (box.size() != 2 || !(box[0] > 0.0 && box[1] > 0.0))
            m_context.invalid("'" + edges + "' is not two positive edges [W, H]");
        c.box = {box[0], box[1]};
        readObservables();
    }

    const TrajectoryContents& contents() const override { return m_contents; }

    void read(std::int64_t frame, std::vector<double>& position, std::vector<double>& velocity) const override {
        if (frame < 0 || frame >= m_contents.frames) {
            throw IoError("'" + m_context.path() + "': no frame " + std::to_string(frame) + " (it has " +
                          std::to_string(m_contents.frames) + ")");
        }
        detail::ErrorPrintingOff quiet;
        const std::size_t n = m_contents.particles;
        const auto components = static_cast<std::size_t>(m_contents.position.dims[2]);
        detail::readFrameRows(m_context, m_position.get(), m_contents.position.path, frame, n, components, position);
        if (m_velocity.valid())
            detail::readFrameRows(m_context, m_velocity.get(), m_contents.velocity.path, frame, n, components, velocity);
        else velocity.assign(2 * m_contents.particles, 0.0);
    }

private:
    Dataset open(const std::string& path) const {
        return Dataset(m_context.check(H5Dopen2(m_file.get(), path.c_str(), H5P_DEFAULT), "open dataset", path));
    }

    /// The dataset's shape and stored type; an empty path when it is absent and not `required`.
    StoredDataset describe(const std::string& path, bool required) const {
        StoredDataset d;
        if (detail::objectKind(m_file.get(), path) != H5I_DATASET) {
            if (required) m_context.invalid("no dataset '" + path + "'");
            return d;
        }
        const Dataset dataset = open(path);
        const detail::Datatype type(m_context.check(H5Dget_type(dataset.get()), "get the type of", path));
        const H5T_class_t type_class = H5Tget_class(type.get());
        if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) m_context.invalid("'" + path + "' is not numeric");
        d.path = path;
        d.integer = type_class == H5T_INTEGER;
        d.bytes = static_cast<int>(H5Tget_size(type.get()));
        for (const hsize_t n : detail::dimensions(m_context, dataset.get(), path)) d.dims.push_back(n);
        return d;
    }

    template <class T>
    std::vector<T> readAll(const std::string& path, hid_t type) const {
        if (detail::objectKind(m_file.get(), path) != H5I_DATASET) m_context.invalid("no dataset '" + path + "'");
        const Dataset dataset = open(path);
        return detail::readAll<T>(m_context, dataset.get(), type, path);
    }

    template <class T>
    std::vector<T> perParticle(const std::string& path, hid_t type) const {
        auto values = readAll<T>(path, type);
        if (values.size() != m_contents.particles) {
            m_context.invalid("'" + path + "' holds " + std::to_string(values.size()) + " values for " +
                              std::to_string(m_contents.particles) + " particles");
        }
        return values;
    }

    template <class T>
    std::vector<T> perFrame(const std::string& path, hid_t type) const {
        auto values = readAll<T>(path, type);
        const auto frames = static_cast<std::size_t>(m_contents.frames);
        if (values.size() < frames)
            m_context.invalid("'" + path + "' holds " + std::to_string(values.size()) + " values for " +
                              std::to_string(frames) + " frames");
        values.resize(frames);
        return values;
    }

    void readObservables() {
        const hid_t f = m_file.get();
        if (detail::objectKind(f, "/observables") != H5I_GROUP) return;
        H5G_info_t info{};
        m_context.checkStatus(H5Gget_info_by_name(f, "/observables", &info, H5P_DEFAULT), "list", "/observables");
        for (hsize_t i = 0; i < info.nlinks; ++i) {
            const ssize_t length =
                H5Lget_name_by_idx(f, "/observables", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
            if (length < 0) m_context.fail("list", "/observables");
            std::string name(static_cast<std::size_t>(length) + 1, '\0');
            if (H5Lget_name_by_idx(f, "/observables", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                                   H5P_DEFAULT) < 0)
                m_context.fail("list", "/observables");
            name.resize(static_cast<std::size_t>(length));
            const std::string value = "/observables/" + name + "/value";
            if (detail::objectKind(f, value) != H5I_DATASET) continue;
            m_contents.observables.emplace_back(name, perFrame<double>(value, H5T_NATIVE_DOUBLE));
        }
    }

    Hdf5Context m_context;
    detail::File m_file;
    Dataset m_position, m_velocity;
    TrajectoryContents m_contents;
};

} // namespace

std::unique_ptr<TrajectoryFrames> TrajectoryFrames::open(const std::string& path) {
    // A trajectory that `particles run` is writing may be caught in the middle of a flush.
    return detail::readWhileWritten(path, [&] { return std::make_unique<H5mdTrajectoryFrames>(path); });
}

} // namespace particles
