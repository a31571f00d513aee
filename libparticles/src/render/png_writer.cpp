// A minimal PNG writer (8-bit RGB, one IDAT, zlib from the system: no image library needed).
//
// Filters: `Sub` on every row for levels 0–3 (frames of a sequence, where speed matters); for
// higher levels each row takes the filter with the smallest sum of absolute bytes (the heuristic
// of the PNG specification, section 12.8), which roughly halves the size of a still.
//
// The file is written next to its final name and renamed when whole: a reader (or a crash)
// never sees a partial PNG under the final name.

#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "particles/render.hpp"
#include "render/output_file.hpp"
#include "render/png.hpp"

namespace particles {
namespace {

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    out.push_back(static_cast<std::uint8_t>(v >> 24));
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v));
}

void putChunk(std::vector<std::uint8_t>& out, const char type[4], const std::uint8_t* data, std::size_t size) {
    putU32(out, static_cast<std::uint32_t>(size));
    const std::size_t at = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data, data + size);
    const uLong crc = crc32(0L, &out[at], static_cast<uInt>(size + 4));
    putU32(out, static_cast<std::uint32_t>(crc));
}

std::uint8_t paeth(int a, int b, int c) {
    const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

/// Filters one row of RGB bytes with `type` (0 None … 4 Paeth) into `out` (type byte first).
void filterRow(int type, const std::uint8_t* row, const std::uint8_t* above, std::size_t bytes, std::uint8_t* out) {
    out[0] = static_cast<std::uint8_t>(type);
    for (std::size_t i = 0; i < bytes; ++i) {
        const int a = i >= 3 ? row[i - 3] : 0, b = above ? above[i] : 0, c = (above && i >= 3) ? above[i - 3] : 0;
        int predicted = 0;
        switch (type) {
        case 1: predicted = a; break;
        case 2: predicted = b; break;
        case 3: predicted = (a + b) / 2; break;
        case 4: predicted = paeth(a, b, c); break;
        default: break;
        }
        out[1 + i] = static_cast<std::uint8_t>(row[i] - predicted);
    }
}

std::uint64_t costOf(const std::uint8_t* filtered, std::size_t bytes) {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i <= bytes; ++i) sum += filtered[i] < 128 ? filtered[i] : 256 - filtered[i];
    return sum;
}

} // namespace

std::vector<std::uint8_t> detail::encodePng(const Image& image, int level) {
    const std::size_t w = static_cast<std::size_t>(image.width), h = static_cast<std::size_t>(image.height);
    const std::size_t row_bytes = 3 * w;
    std::vector<std::uint8_t> rgb(row_bytes * h);
    for (std::size_t p = 0; p < w * h; ++p)
        for (int k = 0; k < 3; ++k) rgb[3 * p + k] = image.rgba[4 * p + k];

    std::vector<std::uint8_t> filtered((row_bytes + 1) * h), trial(row_bytes + 1);
    for (std::size_t y = 0; y < h; ++y) {
        const std::uint8_t* row = &rgb[y * row_bytes];
        const std::uint8_t* above = y > 0 ? row - row_bytes : nullptr;
        std::uint8_t* out = &filtered[y * (row_bytes + 1)];
        if (level <= 3) {
            filterRow(level == 0 ? 0 : 1, row, above, row_bytes, out);
            continue;
        }
        std::uint64_t best = ~std::uint64_t{0};
        for (int type = 0; type <= 4; ++type) {
            filterRow(type, row, above, row_bytes, trial.data());
            const std::uint64_t cost = costOf(trial.data(), row_bytes);
            if (cost < best) {
                best = cost;
                std::memcpy(out, trial.data(), row_bytes + 1);
            }
        }
    }

    uLongf packed_size = compressBound(static_cast<uLong>(filtered.size()));
    std::vector<std::uint8_t> packed(packed_size);
    if (compress2(packed.data(), &packed_size, filtered.data(), static_cast<uLong>(filtered.size()), std::clamp(level, 0, 9)) != Z_OK)
        throw IoError("cannot compress a PNG image (zlib)");

    std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    std::vector<std::uint8_t> header;
    putU32(header, static_cast<std::uint32_t>(w));
    putU32(header, static_cast<std::uint32_t>(h));
    header.insert(header.end(), {8, 2, 0, 0, 0}); // 8 bits, RGB, deflate, adaptive filters, no interlace
    putChunk(png, "IHDR", header.data(), header.size());
    putChunk(png, "IDAT", packed.data(), packed_size);
    putChunk(png, "IEND", nullptr, 0);
    return png;
}

void writePng(const std::string& path, const Image& image, int level) {
    if (image.width < 1 || image.height < 1) throw IoError("cannot write '" + path + "': empty image");
    const std::vector<std::uint8_t> png = detail::encodePng(image, level);
    detail::OutputFile file(path);
    file.write(png.data(), png.size());
    file.commit();
}

} // namespace particles
