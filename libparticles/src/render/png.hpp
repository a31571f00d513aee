#pragma once
/// Internal to particles::render: PNG encoding (writePng() in particles/render.hpp writes it).

#include <cstdint>
#include <vector>

#include "particles/render.hpp"

namespace particles::detail {

/// The PNG file of `image` (RGB, alpha dropped: frames are opaque), zlib `level` 0…9.
std::vector<std::uint8_t> encodePng(const Image& image, int level);

} // namespace particles::detail
