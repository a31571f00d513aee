#include "effects/segments.hpp"

#include "core/text.hpp"

namespace particles::detail {

namespace {
/// Distance from point (px, py) to the segment a–b (unit: m).
double distanceToSegment(double px, double py, const SegmentWall& s) {
    const double ex = s.to[0] - s.from[0], ey = s.to[1] - s.from[1];
    const double t = std::clamp(((px - s.from[0]) * ex + (py - s.from[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    return std::hypot(px - (s.from[0] + t * ex), py - (s.from[1] + t * ey));
}
} // namespace

SegmentCells::SegmentCells(const std::vector<SegmentWall>& segments, std::array<double, 2> world, double radius_max) {
    // At least 2·r_max wide (a disk tests one cell's list), at most about 2^20 cells.
    cell = std::max({2.0 * radius_max, std::sqrt(world[0] * world[1] / 1048576.0), 1e-300});
    nx = std::max(1, static_cast<int>(std::ceil(world[0] / cell)));
    ny = std::max(1, static_cast<int>(std::ceil(world[1] / cell)));
    const std::size_t cells = static_cast<std::size_t>(nx) * ny;
    // A disk of radius <= r_max anywhere in a cell is within half a diagonal of its centre.
    const double reach = radius_max + 0.5 * std::sqrt(2.0) * cell;
    std::vector<std::vector<std::uint32_t>> lists(cells);
    for (std::uint32_t s = 0; s < segments.size(); ++s) {
        const SegmentWall& g = segments[s];
        auto range = [&](double lo, double hi, int n) {
            return std::array<int, 2>{std::clamp(static_cast<int>(std::floor((lo - reach) / cell)), 0, n - 1),
                                      std::clamp(static_cast<int>(std::floor((hi + reach) / cell)), 0, n - 1)};
        };
        const auto xs = range(std::min(g.from[0], g.to[0]), std::max(g.from[0], g.to[0]), nx);
        const auto ys = range(std::min(g.from[1], g.to[1]), std::max(g.from[1], g.to[1]), ny);
        for (int cx = xs[0]; cx <= xs[1]; ++cx)
            for (int cy = ys[0]; cy <= ys[1]; ++cy)
                if (distanceToSegment((cx + 0.5) * cell, (cy + 0.5) * cell, g) <= reach)
                    lists[static_cast<std::size_t>(cx) * ny + cy].push_back(s);
    }
    start.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) {
        start[c + 1] = start[c] + static_cast<std::uint32_t>(lists[c].size());
        items.insert(items.end(), lists[c].begin(), lists[c].end());
    }
}

std::string describeSegments(const std::vector<SegmentWall>& segments, const SegmentCells& cells) {
    bool same = true;
    for (const SegmentWall& s : segments)
        same &= s.stiffness == segments[0].stiffness && s.damping == segments[0].damping && s.clamp == segments[0].clamp;
    std::string line = std::to_string(segments.size()) + (segments.size() == 1 ? " segment wall" : " segment walls");
    if (same)
        line += ": k = " + num(segments[0].stiffness) + ", c = " + num(segments[0].damping) +
                (segments[0].clamp ? ", clamped" : "");
    else
        line += " of different stiffness or damping";
    return line + "; " + std::to_string(cells.registered()) + " cell entries in " + std::to_string(cells.nx) + " x " +
           std::to_string(cells.ny) + " cells of " + num(cells.cell);
}

} // namespace particles::detail
