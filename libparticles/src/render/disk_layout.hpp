#pragma once
/// Internal to particles::render: the CPU half of drawing disks. Turns a Snapshot into what the
/// GPU reads, in the order that makes llvmpipe fast.
///
/// Why the order matters (measured, perf/render_bench): llvmpipe bins each primitive into the
/// 64 × 64-pixel tiles it touches and rasterises tile by tile. Disks in id order land in tiles
/// at random, and every tile then walks commands scattered over the whole scene: 100,000 point
/// sprites in id order cost about twice as much as the same sprites sorted by tile.
///
/// Two layouts, one per DiskMethod:
/// - Points: sprites counting-sorted by (64-pixel tile, then Morton order of its 8 × 8 blocks),
///   one GL_POINTS vertex each.
/// - Binned: sprites counting-sorted into square cells of side C ≥ 2·r_cut pixels; a full-screen
///   fragment shader looks, for each pixel, at the 2 × 2 cells around it (C ≥ 2r guarantees that
///   every disk covering the pixel has its centre there). One primitive for the whole frame
///   instead of one per disk: llvmpipe's per-primitive setup (single-threaded, in the calling
///   thread) disappears and the work is all fragment shading, spread over its raster threads.
/// Disks larger than r_cut (binned) or than the largest point sprite (points) go to a short list
/// drawn afterwards as instanced quads.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "particles/render.hpp"

namespace particles::detail {

/// A disk as the GPU sees it (16 bytes).
struct DiskSprite {
    float x = 0.0f, y = 0.0f;  ///< centre, pixel coordinates (x right, y down)
    float radius = 0.0f;       ///< (unit: px), ≥ kMinDiskRadiusPx
    std::uint32_t colour = 0;  ///< RGBA8, R in the low byte (memory order r, g, b, a)
};

inline std::uint32_t packColour(Rgba8 c) {
    return static_cast<std::uint32_t>(c.r) | static_cast<std::uint32_t>(c.g) << 8 | static_cast<std::uint32_t>(c.b) << 16 |
           static_cast<std::uint32_t>(c.a) << 24;
}

/// Sprites of the disks that reach into the frame, in id order; the others are culled. Each has
/// the map's colour for its speed on [0, max_speed], or, when `colours` is not empty, its entry
/// there (packColour(), one per disk, id order: ColorBy::Group, Id, Force).
void computeSprites(const Snapshot& snapshot, const std::vector<double>& radius, const FrameMapping& mapping,
                    const Colormap& colormap, double max_speed, std::vector<DiskSprite>& out,
                    const std::vector<std::uint32_t>& colours = {});

/// Reorders `in` by screen tile (see the file comment) into `out`; sprites with a radius above
/// `max_radius` go to `big` instead, in id order.
void sortByTile(const std::vector<DiskSprite>& in, int width, int height, float max_radius,
                std::vector<DiskSprite>& out, std::vector<DiskSprite>& big, std::vector<std::uint32_t>& scratch);

/// The binned layout: what the full-screen pass reads from two buffer textures. Built in two
/// steps so that the large arrays can be written straight into GL's buffers (no extra copy of
/// 24 MB a frame at a million disks): binSprites() sorts, writeRanges() and writeTexels() fill.
struct BinnedDisks {
    float cell = 1.0f;            ///< side of a cell (unit: px)
    int cells_x = 2, cells_y = 2; ///< ≥ 2 each, covering the frame
    std::size_t binned = 0;       ///< sprites with radius ≤ r_cut, the others went to `big`
    std::vector<std::uint32_t> start;   ///< cells + 1 prefix sums: cell c holds [start[c], start[c+1])
    std::vector<std::uint32_t> cell_of; ///< per input sprite: its cell, or ~0u when it went to `big`

    std::size_t cellCount() const { return static_cast<std::size_t>(cells_x) * cells_y; }
    /// 4 per cell c, for the 2 × 2 block whose lower corner it is: the disks of cells c, c + 1
    /// are [ranges[4c], ranges[4c+1]), those of the row above [ranges[4c+2], ranges[4c+3]).
    /// The shader reads one entry (one texel fetch) per pixel.
    std::size_t rangeWords() const { return 4 * cellCount(); }
    /// 4 per binned disk, sorted by cell: x, y (float bits, px), 1/r² (float bits, 1/px²), colour.
    std::size_t texelWords() const { return 4 * binned; }
};

/// Sorts the sprites with radius ≤ r_cut into cells of side max(2·r_cut, 1); the larger ones go
/// to `big`, in id order.
void binSprites(const std::vector<DiskSprite>& in, int width, int height, float r_cut, BinnedDisks& out,
                std::vector<DiskSprite>& big);
/// Writes rangeWords() words into `dst`.
void writeRanges(const BinnedDisks& binned, std::uint32_t* dst);
/// Writes texelWords() words into `dst` (stable within a cell: id order). Uses `fill` as scratch.
void writeTexels(const std::vector<DiskSprite>& in, const BinnedDisks& binned, std::uint32_t* dst,
                 std::vector<std::uint32_t>& fill);

/// Pairs of disks closer than the sum of their radii (world units), each once, i < j; found
/// through a cell list of side ≥ 2·r_max over the disks' bounding box.
void findContacts(const std::vector<double>& position, const std::vector<double>& radius,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& out, std::vector<std::uint32_t>& scratch);

} // namespace particles::detail
