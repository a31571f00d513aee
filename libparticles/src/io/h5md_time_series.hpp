#pragma once
// H5MD time-dependent elements as the writer keeps them (io/h5md_writer.cpp): a group with step,
// time and value datasets that grow by one row per frame, created for a new trajectory or opened
// to append to one (--resume).

#include <array>
#include <string>

#include "io/hdf5_create.hpp"
#include "io/hdf5_handle.hpp"

namespace particles::detail {

/// Rows per chunk of the scalar series (step, time, observables).
inline constexpr hsize_t kScalarChunk = 1024;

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

inline TimeSeries namedSeries(const std::string& path, int frame_rank) {
    TimeSeries series;
    series.path = path;
    series.step_name = path + "/step";
    series.time_name = path + "/time";
    series.value_name = path + "/value";
    series.frame_rank = frame_rank;
    return series;
}

inline TimeSeries createTimeSeries(const Hdf5Context& context, hid_t file, const std::string& path,
                            hid_t value_type, int frame_rank, std::array<hsize_t, 2> frame_dims,
                            bool deflate = false) {
    createGroup(context, file, path);
    TimeSeries series = namedSeries(path, frame_rank);
    series.frame_dims = frame_dims;
    series.step = createExtendable(context, file, series.step_name, H5T_STD_I64LE, 1, nullptr, kScalarChunk);
    series.time = createExtendable(context, file, series.time_name, H5T_IEEE_F64LE, 1, nullptr, kScalarChunk);
    series.value = createExtendable(context, file, series.value_name, value_type, 1 + frame_rank,
                                    frame_dims.data(), frame_rank == 0 ? kScalarChunk : 1, deflate);
    return series;
}

inline Dataset openDataset(const Hdf5Context& context, hid_t file, const std::string& path) {
    if (detail::objectKind(file, path) != H5I_DATASET)
        context.invalid("'" + path + "' is missing: not written by `particles run`?");
    return Dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
}

inline TimeSeries openTimeSeries(const Hdf5Context& context, hid_t file, const std::string& path,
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

inline hsize_t extentOf(const Hdf5Context& context, hid_t dataset, const std::string& name) {
    const auto dims = detail::dimensions(context, dataset, name);
    if (dims.empty()) context.invalid("'" + name + "' is a scalar, expected a time series");
    return dims[0];
}

inline void setFrames(const Hdf5Context& context, hid_t dataset, const std::string& name, hsize_t frames) {
    auto dims = detail::dimensions(context, dataset, name);
    dims.at(0) = frames;
    context.checkStatus(H5Dset_extent(dataset, dims.data()), "resize dataset", name);
}

} // namespace particles::detail
