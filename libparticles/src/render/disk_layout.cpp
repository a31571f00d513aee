#include "render/disk_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace particles::detail {
namespace {

std::uint32_t floatBits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

/// Interleaves the low 3 bits of x and y (Morton order of the 8 × 8 blocks of a tile).
std::uint32_t morton3(std::uint32_t x, std::uint32_t y) {
    std::uint32_t key = 0;
    for (int b = 0; b < 3; ++b) key |= ((x >> b) & 1u) << (2 * b) | ((y >> b) & 1u) << (2 * b + 1);
    return key;
}

/// Cell index along one axis: floor(v / cell) clamped to [0, n − 1], computed in double so
/// that a disk far outside cannot overflow the conversion.
int clampedCell(double v, double inv_cell, int n) {
    const double c = std::floor(v * inv_cell);
    if (std::isnan(c) || c <= 0.0) return 0;
    if (c >= n - 1) return n - 1;
    return static_cast<int>(c);
}

} // namespace

void computeSprites(const Snapshot& snapshot, const std::vector<double>& radius, const FrameMapping& mapping,
                    const Colormap& colormap, double max_speed, std::vector<DiskSprite>& out,
                    const std::vector<std::uint32_t>& colours) {
    const std::size_t n = radius.size();
    out.resize(n);
    const double inv_max = 1.0 / max_speed;
    const auto& lut = colormap.samples();
    const double w = mapping.width, h = mapping.height;
    const double* p = snapshot.position.data();
    const double* v = snapshot.velocity.data();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = mapping.pixelX(p[2 * i]), y = mapping.pixelY(p[2 * i + 1]);
        if (!std::isfinite(x + y + radius[i])) continue; // gone (world.open) or broken: not drawn
        const double r = std::max(radius[i] * mapping.scale, kMinDiskRadiusPx);
        if (!(x + r > 0.0 && x - r < w && y + r > 0.0 && y - r < h)) continue; // culled
        std::uint32_t colour;
        if (colours.empty()) {
            // sqrt(x² + y²), not std::hypot: the speeds are far from overflow and hypot is ~10× slower.
            const double speed = std::sqrt(v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1]);
            colour = packColour(lut[Colormap::sampleIndex(speed * inv_max)]);
        } else {
            colour = colours[i];
        }
        out[kept++] = DiskSprite{static_cast<float>(x), static_cast<float>(y), static_cast<float>(r), colour};
    }
    out.resize(kept);
}

void sortByTile(const std::vector<DiskSprite>& in, int width, int height, float max_radius,
                std::vector<DiskSprite>& out, std::vector<DiskSprite>& big, std::vector<std::uint32_t>& scratch) {
    constexpr int kTile = 64, kBlock = 8, kBlocksPerTile = (kTile / kBlock) * (kTile / kBlock);
    const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
    const std::size_t keys = static_cast<std::size_t>(tiles_x) * tiles_y * kBlocksPerTile;
    auto key = [&](const DiskSprite& s) {
        const auto px = static_cast<std::uint32_t>(std::clamp(static_cast<int>(s.x), 0, width - 1));
        const auto py = static_cast<std::uint32_t>(std::clamp(static_cast<int>(s.y), 0, height - 1));
        const std::uint32_t tile = (py / kTile) * static_cast<std::uint32_t>(tiles_x) + px / kTile;
        return tile * kBlocksPerTile + morton3((px % kTile) / kBlock, (py % kTile) / kBlock);
    };
    big.clear();
    scratch.assign(keys + 1, 0);
    std::size_t small = 0;
    for (const auto& s : in) {
        if (s.radius > max_radius) continue;
        ++scratch[key(s) + 1];
        ++small;
    }
    for (std::size_t k = 1; k <= keys; ++k) scratch[k] += scratch[k - 1];
    out.resize(small);
    for (const auto& s : in) {
        if (s.radius > max_radius) big.push_back(s);
        else out[scratch[key(s)]++] = s;
    }
}

void binSprites(const std::vector<DiskSprite>& in, int width, int height, float r_cut, BinnedDisks& out,
                std::vector<DiskSprite>& big) {
    out.cell = std::max(2.0f * r_cut, 1.0f);
    out.cells_x = std::max(2, static_cast<int>(std::ceil(width / out.cell)));
    out.cells_y = std::max(2, static_cast<int>(std::ceil(height / out.cell)));
    const int nx = out.cells_x, ny = out.cells_y;
    const std::size_t cells = out.cellCount();
    const float inv_cell = 1.0f / out.cell;
    big.clear();

    // Counting sort by cell: count here, prefix sum, scatter in writeTexels(). Culled sprites
    // lie within a radius of the frame, so the float → int conversions cannot overflow; a
    // negative coordinate truncates towards 0, the first cell, as the clamp would give.
    out.start.assign(cells + 1, 0);
    out.cell_of.resize(in.size());
    std::size_t binned = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
        const DiskSprite& s = in[i];
        if (s.radius > r_cut) {
            out.cell_of[i] = ~0u;
            big.push_back(s);
            continue;
        }
        const int cx = std::clamp(static_cast<int>(s.x * inv_cell), 0, nx - 1);
        const int cy = std::clamp(static_cast<int>(s.y * inv_cell), 0, ny - 1);
        const auto c = static_cast<std::uint32_t>(cy * nx + cx);
        out.cell_of[i] = c;
        ++out.start[c + 1];
        ++binned;
    }
    for (std::size_t c = 1; c <= cells; ++c) out.start[c] += out.start[c - 1];
    out.binned = binned;
}

void writeRanges(const BinnedDisks& binned, std::uint32_t* dst) {
    // Only cells with x ≤ cells_x − 2 and y ≤ cells_y − 2 are ever a block's corner; the others
    // get ranges clamped to the table (never read).
    const std::size_t cells = binned.cellCount(), nx = static_cast<std::size_t>(binned.cells_x);
    const auto& start = binned.start;
    for (std::size_t c = 0; c < cells; ++c) {
        dst[4 * c] = start[c];
        dst[4 * c + 1] = start[std::min(c + 2, cells)];
        dst[4 * c + 2] = start[std::min(c + nx, cells)];
        dst[4 * c + 3] = start[std::min(c + nx + 2, cells)];
    }
}

void writeTexels(const std::vector<DiskSprite>& in, const BinnedDisks& binned, std::uint32_t* dst,
                 std::vector<std::uint32_t>& fill) {
    fill.assign(binned.start.begin(), binned.start.end() - 1);
    for (std::size_t i = 0; i < in.size(); ++i) {
        const std::uint32_t c = binned.cell_of[i];
        if (c == ~0u) continue;
        const DiskSprite& s = in[i];
        std::uint32_t* t = dst + 4 * static_cast<std::size_t>(fill[c]++);
        t[0] = floatBits(s.x);
        t[1] = floatBits(s.y);
        t[2] = floatBits(1.0f / (s.radius * s.radius));
        t[3] = s.colour;
    }
}

void findContacts(const std::vector<double>& position, const std::vector<double>& radius,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& out, std::vector<std::uint32_t>& scratch) {
    out.clear();
    const std::size_t n = radius.size();
    if (n < 2) return;
    // Disks that left through an open side (world.open) have NaN positions: they take no part.
    auto present = [&](std::size_t i) {
        return std::isfinite(position[2 * i]) && std::isfinite(position[2 * i + 1]) && std::isfinite(radius[i]);
    };
    double r_max = 0.0, x_min = std::numeric_limits<double>::infinity(), y_min = x_min, x_max = -x_min, y_max = -x_min;
    for (std::size_t i = 0; i < n; ++i) {
        if (!present(i)) continue;
        r_max = std::max(r_max, radius[i]);
        x_min = std::min(x_min, position[2 * i]);
        x_max = std::max(x_max, position[2 * i]);
        y_min = std::min(y_min, position[2 * i + 1]);
        y_max = std::max(y_max, position[2 * i + 1]);
    }
    if (!std::isfinite(x_min + x_max + y_min + y_max) || !(r_max > 0.0)) return;
    // Cells of side ≥ 2·r_max (every pair in contact is in the same or a neighbouring cell), at
    // most about 4N of them so a sparse set does not allocate a huge table.
    const double span_x = x_max - x_min, span_y = y_max - y_min;
    double cell = 2.0 * r_max;
    if ((span_x / cell + 1) * (span_y / cell + 1) > 4.0 * static_cast<double>(n) + 16)
        cell = std::max(cell, std::sqrt((span_x + cell) * (span_y + cell) / (4.0 * static_cast<double>(n))));
    const int nx = std::max(1, static_cast<int>(span_x / cell) + 1), ny = std::max(1, static_cast<int>(span_y / cell) + 1);
    const double inv = 1.0 / cell;
    std::vector<std::uint32_t> cell_of(n);
    scratch.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (!present(i)) continue;
        const int cx = clampedCell(position[2 * i] - x_min, inv, nx), cy = clampedCell(position[2 * i + 1] - y_min, inv, ny);
        cell_of[i] = static_cast<std::uint32_t>(cy * nx + cx);
        ++scratch[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < scratch.size(); ++c) scratch[c] += scratch[c - 1];
    std::vector<std::uint32_t> sorted(n), fill(scratch.begin(), scratch.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        if (present(i)) sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);

    auto touching = [&](std::uint32_t i, std::uint32_t j) {
        const double dx = position[2 * j] - position[2 * i], dy = position[2 * j + 1] - position[2 * i + 1];
        const double reach = radius[i] + radius[j];
        return dx * dx + dy * dy < reach * reach;
    };
    auto emit = [&](std::uint32_t i, std::uint32_t j) { out.emplace_back(std::min(i, j), std::max(i, j)); };
    for (int cy = 0; cy < ny; ++cy) {
        for (int cx = 0; cx < nx; ++cx) {
            const std::size_t c = static_cast<std::size_t>(cy) * nx + cx;
            for (std::uint32_t a = scratch[c]; a < scratch[c + 1]; ++a) {
                const std::uint32_t i = sorted[a];
                for (std::uint32_t b = a + 1; b < scratch[c + 1]; ++b)
                    if (touching(i, sorted[b])) emit(i, sorted[b]);
                // The forward half of the neighbours: E, and the row above (NW, N, NE).
                const int neighbours[4][2] = {{cx + 1, cy}, {cx - 1, cy + 1}, {cx, cy + 1}, {cx + 1, cy + 1}};
                for (const auto& nb : neighbours) {
                    if (nb[0] < 0 || nb[0] >= nx || nb[1] >= ny) continue;
                    const std::size_t d = static_cast<std::size_t>(nb[1]) * nx + nb[0];
                    for (std::uint32_t b = scratch[d]; b < scratch[d + 1]; ++b)
                        if (touching(i, sorted[b])) emit(i, sorted[b]);
                }
            }
        }
    }
}

} // namespace particles::detail
