#pragma once
/// Internal to particles::render: RenderSubject::lines (walls, obstacles) as triangles in pixel
/// coordinates, built once per renderer (the lines are static) and drawn after the disks.
///
/// A line is a band `width` pixels wide around its segment, with square ends (the segment is
/// extended by half the width at each end, so two walls meeting at a corner close it): two
/// triangles per line. The GPU fills the pixels whose centre lies inside, with no blending or
/// anti-aliasing, so the colour is the palette's line colour exactly, as a disk's colour is its map entry.
///
/// Clipping to the world, in three steps:
///   1. the segment is clipped to the world rectangle [0, W] × [0, H] (Liang–Barsky, in world
///      units, so a wall on x = W is kept however the pixel edges round; a line that misses the
///      world draws nothing);
///   2. its ends are moved into the world's pixels inset by half the width, the way the grid's
///      edge lines are clamped to the first and last column: a wall on the world's edge then
///      shows its whole width inside the world instead of half of it. This moves a line by at
///      most half its width, and only within half a width of the world's edge;
///   3. the draw is scissored to the world's pixels, so a slanted band's corners cannot reach the
///      letterbox.
///
/// Rejected: GL_LINES with glLineWidth. Wide lines are deprecated in the 3.3 core profile (an
/// error in a forward-compatible context), and how their ends and joins are rasterised is left
/// to the implementation; the band's pixels are defined here, and tested.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "particles/render.hpp"

namespace particles::detail {

/// A vertex in pixel coordinates (x right, y down: window y is the image row).
struct Vertex2 {
    float x, y;
};

/// Appends 6 vertices (two triangles) for each line of `lines` (world units: x0, y0, x1, y1)
/// that reaches the world of `mapping`, `width` pixels wide (> 0).
inline void appendLineTriangles(const std::vector<std::array<double, 4>>& lines, std::array<double, 2> world_size,
                                const FrameMapping& mapping, double width, std::vector<Vertex2>& out) {
    const double h = 0.5 * width;
    // Into [lo + h, hi − h]; a world thinner than the line gets the line in its middle.
    auto inset = [h](int lo, int hi, double v) {
        if (hi - lo < 2.0 * h) return 0.5 * (lo + hi);
        return std::clamp(v, lo + h, hi - h);
    };
    for (const auto& line : lines) {
        // Liang–Barsky: the part t ∈ [t0, t1] of a + t·(b − a) with p_k·t ≤ q_k for the four edges.
        const double dx = line[2] - line[0], dy = line[3] - line[1];
        const double p[4] = {-dx, dx, -dy, dy};
        const double q[4] = {line[0], world_size[0] - line[0], line[1], world_size[1] - line[1]};
        double t0 = 0.0, t1 = 1.0;
        bool inside = true;
        for (int k = 0; k < 4 && inside; ++k) {
            if (p[k] == 0.0) {
                inside = q[k] >= 0.0; // parallel to this edge: inside its half-plane or not at all
                continue;
            }
            const double t = q[k] / p[k];
            if (p[k] < 0.0) t0 = std::max(t0, t);
            else t1 = std::min(t1, t);
            inside = t0 <= t1;
        }
        if (!inside) continue;
        const double ax = inset(mapping.x0, mapping.x1, mapping.pixelX(line[0] + t0 * dx));
        const double ay = inset(mapping.y0, mapping.y1, mapping.pixelY(line[1] + t0 * dy));
        const double bx = inset(mapping.x0, mapping.x1, mapping.pixelX(line[0] + t1 * dx));
        const double by = inset(mapping.y0, mapping.y1, mapping.pixelY(line[1] + t1 * dy));
        // Unit direction (a point, after clipping, becomes a width × width square).
        double ux = bx - ax, uy = by - ay;
        const double length = std::hypot(ux, uy);
        if (length > 1e-9) {
            ux /= length;
            uy /= length;
        } else {
            ux = 1.0;
            uy = 0.0;
        }
        const double ex = h * ux, ey = h * uy;   // along, half a width
        const double nx = -h * uy, ny = h * ux;  // across, half a width
        auto vertex = [](double x, double y) { return Vertex2{static_cast<float>(x), static_cast<float>(y)}; };
        const Vertex2 a0 = vertex(ax - ex + nx, ay - ey + ny), a1 = vertex(ax - ex - nx, ay - ey - ny);
        const Vertex2 b0 = vertex(bx + ex + nx, by + ey + ny), b1 = vertex(bx + ex - nx, by + ey - ny);
        out.insert(out.end(), {a0, a1, b0, b0, a1, b1});
    }
}

} // namespace particles::detail
