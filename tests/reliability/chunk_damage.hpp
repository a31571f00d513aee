#pragma once
// Damaging a trajectory the way a bad disk or a bad copy would: bytes flipped inside one chunk
// of a dataset, found through HDF5's chunk index (the tests of issue 18's checksums).

#include <hdf5.h>

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace particles::test {

/// The file offset and stored size of the chunk of `dataset` that holds element `coords`.
inline std::pair<haddr_t, hsize_t> chunkExtent(const std::string& file, const std::string& dataset,
                                               const std::vector<hsize_t>& coords) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("cannot open " + file);
    const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    haddr_t address = HADDR_UNDEF;
    hsize_t size = 0;
    unsigned mask = 0;
    const herr_t status = d < 0 ? -1 : H5Dget_chunk_info_by_coord(d, coords.data(), &mask, &address, &size);
    if (d >= 0) H5Dclose(d);
    H5Fclose(f);
    if (status < 0 || address == HADDR_UNDEF) throw std::runtime_error("no chunk of " + dataset + " in " + file);
    return {address, size};
}

/// Flips every bit of the byte `at` bytes into the chunk of `dataset` that holds `coords`.
inline void damageChunk(const std::string& file, const std::string& dataset, const std::vector<hsize_t>& coords,
                        hsize_t at = 5) {
    const auto [address, size] = chunkExtent(file, dataset, coords);
    if (at >= size) at = size / 2;
    std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(static_cast<std::streamoff>(address + at));
    char byte = 0;
    io.get(byte);
    io.seekp(static_cast<std::streamoff>(address + at));
    io.put(static_cast<char>(~byte));
    if (!io) throw std::runtime_error("cannot damage " + file);
}

} // namespace particles::test
