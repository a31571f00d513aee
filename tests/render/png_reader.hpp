#pragma once
// A small PNG reader for the tests: 8-bit RGB or RGBA, non-interlaced, any of the five filters,
// several IDAT chunks; checks every chunk's CRC. Enough to read back what the renderer writes,
// written independently of the writer (from the PNG specification), so a round trip tests both.

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "particles/render.hpp"

namespace particles::test {

inline std::uint32_t readU32(const std::uint8_t* p) {
    return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
}

/// Decodes a PNG file's bytes into an RGBA image (alpha 255 for RGB). Throws std::runtime_error.
inline Image decodePng(const std::vector<std::uint8_t>& file) {
    const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (file.size() < 8 || !std::equal(signature, signature + 8, file.begin())) throw std::runtime_error("not a PNG");
    std::size_t at = 8;
    int width = 0, height = 0, channels = 0;
    std::vector<std::uint8_t> idat;
    bool ended = false;
    while (at + 12 <= file.size() && !ended) {
        const std::uint32_t length = readU32(&file[at]);
        if (at + 12 + length > file.size()) throw std::runtime_error("truncated chunk");
        const std::string type(reinterpret_cast<const char*>(&file[at + 4]), 4);
        const std::uint8_t* data = &file[at + 8];
        const uLong crc = crc32(0L, &file[at + 4], length + 4);
        if (crc != readU32(&file[at + 8 + length])) throw std::runtime_error("bad CRC in " + type);
        if (type == "IHDR") {
            width = static_cast<int>(readU32(data));
            height = static_cast<int>(readU32(data + 4));
            if (data[8] != 8 || (data[9] != 2 && data[9] != 6) || data[12] != 0) throw std::runtime_error("unsupported PNG format");
            channels = data[9] == 2 ? 3 : 4;
        } else if (type == "IDAT") {
            idat.insert(idat.end(), data, data + length);
        } else if (type == "IEND") {
            ended = true;
        }
        at += 12 + length;
    }
    if (!ended || width <= 0 || height <= 0) throw std::runtime_error("incomplete PNG");
    const std::size_t stride = static_cast<std::size_t>(width) * channels;
    std::vector<std::uint8_t> raw((stride + 1) * height);
    uLongf raw_size = raw.size();
    if (uncompress(raw.data(), &raw_size, idat.data(), idat.size()) != Z_OK || raw_size != raw.size())
        throw std::runtime_error("bad image data");
    std::vector<std::uint8_t> pixels(stride * height);
    for (int y = 0; y < height; ++y) {
        const int filter = raw[y * (stride + 1)];
        const std::uint8_t* in = &raw[y * (stride + 1) + 1];
        std::uint8_t* out = &pixels[y * stride];
        const std::uint8_t* up = y > 0 ? out - stride : nullptr;
        for (std::size_t i = 0; i < stride; ++i) {
            const int a = i >= static_cast<std::size_t>(channels) ? out[i - channels] : 0;
            const int b = up ? up[i] : 0;
            const int c = (up && i >= static_cast<std::size_t>(channels)) ? up[i - channels] : 0;
            int predicted = 0;
            switch (filter) {
            case 0: break;
            case 1: predicted = a; break;
            case 2: predicted = b; break;
            case 3: predicted = (a + b) / 2; break;
            case 4: {
                const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
                predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
                break;
            }
            default: throw std::runtime_error("bad filter type");
            }
            out[i] = static_cast<std::uint8_t>(in[i] + predicted);
        }
    }
    Image image;
    image.resize(width, height);
    for (std::size_t p = 0; p < static_cast<std::size_t>(width) * height; ++p) {
        for (int k = 0; k < 3; ++k) image.rgba[4 * p + k] = pixels[p * channels + k];
        image.rgba[4 * p + 3] = channels == 4 ? pixels[p * channels + 3] : 255;
    }
    return image;
}

inline std::vector<std::uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline Image readPng(const std::string& path) { return decodePng(readBytes(path)); }

} // namespace particles::test
