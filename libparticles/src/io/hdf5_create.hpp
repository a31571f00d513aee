#pragma once
// Creating the objects of a trajectory file: groups, dataspaces, attributes, contiguous and
// extendable (chunked, optionally shuffled and deflated) datasets. Only h5md_writer.cpp uses
// these; the handles and the error context are io/hdf5_handle.hpp's.

#include <hdf5.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <array>
#include <string>

#include "io/hdf5_handle.hpp"
#include "particles/h5md.hpp"

namespace particles::detail {

/// Particles per chunk along a frame's particle dimension.
inline constexpr hsize_t kParticleChunk = 65536;

inline Group createGroup(const Hdf5Context& context, hid_t file, const std::string& path) {
    return Group(context.check(H5Gcreate2(file, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                               "create group", path));
}

inline Dataspace simpleSpace(const Hdf5Context& context, int rank, const hsize_t* dims,
                      const hsize_t* max_dims = nullptr) {
    return Dataspace(context.check(H5Screate_simple(rank, dims, max_dims), "create a dataspace"));
}

inline Dataspace scalarSpace(const Hdf5Context& context) {
    return Dataspace(context.check(H5Screate(H5S_SCALAR), "create a dataspace"));
}

/// Creates an attribute on the object at `object` and writes `data` (in `memory_type`).
inline void writeAttribute(const Hdf5Context& context, hid_t file, const std::string& object,
                    const char* name, hid_t file_type, hid_t memory_type, hid_t space,
                    const void* data) {
    const std::string full = object + "@" + name;
    // Through an open object, not H5Acreate_by_name(): see FileWriter::putAttribute().
    const detail::Object holder(context.check(H5Oopen(file, object.c_str(), H5P_DEFAULT), "open", object));
    Attribute attribute(context.check(
        H5Acreate2(holder.get(), name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute", full));
    context.checkStatus(H5Awrite(attribute.get(), memory_type, data), "write", full);
}

inline void writeStringAttribute(const Hdf5Context& context, hid_t file, const std::string& object,
                          const char* name, const std::string& value) {
    const Datatype type = detail::makeStringType(context, value.size());
    const Dataspace space = scalarSpace(context);
    std::string padded = value;
    padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
    writeAttribute(context, file, object, name, type.get(), type.get(), space.get(), padded.data());
}

/// Creates a contiguous dataset holding `data` (a scalar when rank is 0).
inline void writeDataset(const Hdf5Context& context, hid_t file, const std::string& path, hid_t file_type,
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

inline void writeStringDataset(const Hdf5Context& context, hid_t file, const std::string& path,
                        const std::string& value) {
    const Datatype type = detail::makeStringType(context, value.size());
    std::string padded = value;
    padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
    writeDataset(context, file, path, type.get(), type.get(), 0, nullptr, padded.data());
}

/// Deflate allocates and frees a few hundred KiB per chunk (zlib's state for each compress2()
/// call, HDF5's filter buffers). glibc gives the top of its heap back to the kernel once more
/// than 128 KiB of it is free, so every chunk shrank the heap and grew it again: page faults and,
/// on a VM, TLB shootdowns. Measured with `particles run apps/scenes/default.toml --backend serial
/// --steps 12000 --every 20 --set output.compression=deflate` (601 frames of 4,000 disks, load
/// 1.6 on the 2-core VM): output 1.59 s and 0.9 s of system time for the process, against 0.60 s
/// and 0.1 s with the pages kept (5.5 s against 2.0 s under a load of 5). Keeping up to 64 MiB of
/// free heap mapped (M_TRIM_THRESHOLD, once per process, glibc only) costs nothing in a run.
inline void keepFreedHeapForDeflate() {
#if defined(__GLIBC__)
    static const bool once = [] { return mallopt(M_TRIM_THRESHOLD, 64 << 20) == 1; }();
    static_cast<void>(once);
#endif
}

/// Adds HDF5's Fletcher32 checksum filter (last, over what the other filters made): a reader
/// then refuses a damaged chunk (detail::ChecksumError) instead of using it. Only for chunks
/// written whole, once or in place at the same size: a chunk rewritten as it grows, as the
/// scalar series' chunks of 1024 frames are, could be torn by a kill between two of its pages
/// and would then fail for every frame it already held.
inline void addChecksum(const Hdf5Context& context, hid_t create, const std::string& path) {
    if (H5Zfilter_avail(H5Z_FILTER_FLETCHER32) <= 0) return; // built into every HDF5; kept safe
    context.checkStatus(H5Pset_fletcher32(create), "set the checksum filter of", path);
}

/// A 1-D array of N values written once (the per-particle id, radius and mass), chunked by
/// kParticleChunk with a Fletcher32 checksum: spawn = "file" and render --from use radius and
/// mass as they are, so a damaged one is refused like a damaged frame (issue 18).
inline void writeChecksummedArray(const Hdf5Context& context, hid_t file, const std::string& path, hid_t file_type,
                                  hid_t memory_type, hsize_t count, const void* data) {
    const Dataspace space = simpleSpace(context, 1, &count);
    PropertyList create(context.check(H5Pcreate(H5P_DATASET_CREATE), "create a property list"));
    const hsize_t chunk = std::clamp<hsize_t>(count, 1, kParticleChunk);
    context.checkStatus(H5Pset_chunk(create.get(), 1, &chunk), "set the chunking of", path);
    addChecksum(context, create.get(), path);
    Dataset dataset(context.check(
        H5Dcreate2(file, path.c_str(), file_type, space.get(), H5P_DEFAULT, create.get(), H5P_DEFAULT),
        "create dataset", path));
    if (count > 0)
        context.checkStatus(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write", path);
}

/// An empty, extendable, chunked dataset of `rank` dimensions whose first one counts frames;
/// `deflate`: shuffled, then deflated, chunk by chunk. Chunks of one frame (written once, whole)
/// carry a Fletcher32 checksum (addChecksum()).
inline Dataset createExtendable(const Hdf5Context& context, hid_t file, const std::string& path,
                         hid_t file_type, int rank, const hsize_t* frame_dims, hsize_t chunk_frames,
                         bool deflate = false) {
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
    if (deflate) {
        // Shuffle first: it groups the bytes of equal significance (sign and exponent bytes of
        // nearby values agree), which is what lets deflate find repeats in floating-point data.
        if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0)
            context.invalid("output.compression = \"deflate\": this HDF5 library has no deflate (zlib) filter");
        context.checkStatus(H5Pset_shuffle(create.get()), "set the shuffle filter of", path);
        context.checkStatus(H5Pset_deflate(create.get(), FrameStorage::kDeflateLevel), "set the deflate filter of", path);
    }
    if (chunk_frames == 1) addChecksum(context, create.get(), path);
    return Dataset(context.check(H5Dcreate2(file, path.c_str(), file_type, space.get(), H5P_DEFAULT,
                                            create.get(), H5P_DEFAULT),
                                 "create dataset", path));
}

/// Group creation properties: links stored in the group's own header (compact storage, rather
/// than a heap and a B-tree), and a first header chunk with room for `room` small messages
/// (links and scalar attributes), so that the header never needs a second chunk.
inline PropertyList compactGroup(const Hdf5Context& context, const char* path, unsigned room) {
    PropertyList create(context.check(H5Pcreate(H5P_GROUP_CREATE), "create a property list"));
    context.checkStatus(H5Pset_link_phase_change(create.get(), 32, 30), "set the link storage of", path);
    context.checkStatus(H5Pset_est_link_info(create.get(), room, 16), "set the link storage of", path);
    return create;
}

} // namespace particles::detail
