// The plain-value parts of particles/render.hpp: frame mapping, images, the engine's grid
// geometry, the scene's walls as lines, the automatic colour scale and its window, the line width,
// method and color_by names, each disk's group.

#include <algorithm>
#include <cmath>
#include <limits>

#include "particles/errors.hpp"
#include "particles/render.hpp"

namespace particles {

FrameMapping FrameMapping::fit(std::array<double, 2> world_size, int width, int height) {
    if (!(world_size[0] > 0.0) || !(world_size[1] > 0.0))
        throw ConfigError("render: the world size must be > 0");
    FrameMapping m;
    m.width = width;
    m.height = height;
    m.world_height = world_size[1];
    m.scale = std::min(width / world_size[0], height / world_size[1]);
    // Whole-pixel offsets: the world's edges fall on pixel edges along the axis that fills the
    // frame, and the letterbox bands are whole columns or rows.
    const double span_x = m.scale * world_size[0], span_y = m.scale * world_size[1];
    m.offset_x = std::floor((width - span_x) / 2.0 + 0.5);
    m.offset_y = std::floor((height - span_y) / 2.0 + 0.5);
    m.x0 = static_cast<int>(m.offset_x);
    m.y0 = static_cast<int>(m.offset_y);
    m.x1 = std::clamp(static_cast<int>(std::lround(m.offset_x + span_x)), m.x0, width);
    m.y1 = std::clamp(static_cast<int>(std::lround(m.offset_y + span_y)), m.y0, height);
    return m;
}

void Image::resize(int w, int h) {
    width = w;
    height = h;
    rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
}

Rgba8 Image::at(int x, int y) const {
    const std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
    return Rgba8{p[0], p[1], p[2], p[3]};
}

void Image::set(int x, int y, Rgba8 c) {
    std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
    p[3] = c.a;
}

const char* toString(DiskMethod method) {
    switch (method) {
    case DiskMethod::Auto: return "auto";
    case DiskMethod::Points: return "points";
    case DiskMethod::Binned: return "binned";
    }
    return "?";
}

DiskMethod diskMethodFromString(std::string_view name) {
    if (name == "auto") return DiskMethod::Auto;
    if (name == "points") return DiskMethod::Points;
    if (name == "binned") return DiskMethod::Binned;
    throw ConfigError("--method " + std::string(name) + ": expected auto, points or binned");
}

GridGeometry GridGeometry::ofEngine(std::array<double, 2> world_size, const std::vector<double>& radius,
                                    double cell_range) {
    // The same arithmetic as detail::HashGrid::configure() with the contact range (2·r_max, or
    // gridCellRange()) and max(4N, 1024) cells, as Simulation builds it.
    double r_max = 0.0;
    for (double r : radius) r_max = std::max(r_max, r);
    const double width = world_size[0], height = world_size[1];
    const std::size_t max_cells = std::max<std::size_t>(4 * radius.size(), 1024);
    double cell = cell_range > 0.0 ? cell_range : 2.0 * r_max;
    if (!(cell > 0.0) || width * height / (cell * cell) > static_cast<double>(max_cells))
        cell = std::sqrt(width * height / static_cast<double>(max_cells));
    GridGeometry g;
    g.cells_x = std::max(1, static_cast<int>(std::floor(width / cell)));
    g.cells_y = std::max(1, static_cast<int>(std::floor(height / cell)));
    g.cell_x = width / g.cells_x;
    g.cell_y = height / g.cells_y;
    return g;
}

double autoLineWidth(int width, int height) {
    return std::max(1.0, std::round(2.0 * std::min(width, height) / 720.0));
}

std::vector<std::array<double, 4>> wallLines(const Scene& scene) {
    std::vector<std::array<double, 4>> lines;
    if (!scene.walls.enabled) return lines;
    const double w = scene.world_size[0], h = scene.world_size[1];
    const std::array<std::array<double, 4>, 4> sides = {{{0.0, 0.0, 0.0, h},  // left
                                                         {w, 0.0, w, h},      // right
                                                         {0.0, 0.0, w, 0.0},  // bottom
                                                         {0.0, h, w, h}}};    // top
    for (std::size_t k = 0; k < sides.size(); ++k)
        if (scene.walls.sides[k]) lines.push_back(sides[k]);
    return lines;
}

void AutoScale::add(const std::vector<double>& values) {
    // Disks that left through an open side (world.open) have NaN values: not part of the scale.
    std::vector<double> v;
    v.reserve(values.size());
    for (double x : values)
        if (std::isfinite(x)) v.push_back(x);
    if (v.empty()) return;
    const auto top = std::max_element(v.begin(), v.end());
    m_max = std::max(m_max, *top);
    const auto k = static_cast<std::ptrdiff_t>(std::floor(0.99 * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    m_p99 = std::max(m_p99, v[static_cast<std::size_t>(k)]);
    ++m_frames;
}

void AutoScale::addSpeeds(const Snapshot& snapshot) {
    const std::size_t n = snapshot.velocity.size() / 2;
    std::vector<double> speed(n);
    for (std::size_t i = 0; i < n; ++i) speed[i] = std::hypot(snapshot.velocity[2 * i], snapshot.velocity[2 * i + 1]);
    add(speed);
}

double AutoScale::value() const {
    const double v = m_p99 > 0.0 ? m_p99 : m_max;
    if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
    return niceCeil(v);
}

std::size_t scaleWindowFrames(const std::vector<double>& times) {
    if (times.empty()) return 0;
    const double t0 = times.front(), t1 = times.back();
    // A relative tolerance, so that a frame exactly at the window's end is in it whether its time
    // was computed as step · dt (simulating) or read from a file (written as the same product).
    const double end = t0 + (t1 - t0) * kAutoScaleFraction;
    const double tolerance = 1e-9 * std::max({std::abs(t0), std::abs(t1), 1e-300});
    std::size_t n = 0;
    while (n < times.size() && times[n] <= end + tolerance) ++n;
    return std::min(times.size(), std::max(n, kAutoScaleMinFrames));
}

const char* toString(ColorBy by) {
    switch (by) {
    case ColorBy::Speed: return "speed";
    case ColorBy::Group: return "group";
    case ColorBy::Id: return "id";
    case ColorBy::Force: return "force";
    case ColorBy::Spin: return "spin";
    }
    return "?";
}

ColorBy colorByFromString(std::string_view name, std::string_view what) {
    for (ColorBy by : {ColorBy::Speed, ColorBy::Group, ColorBy::Id, ColorBy::Force, ColorBy::Spin})
        if (name == toString(by)) return by;
    throw ConfigError(std::string(what) + " " + std::string(name) + ": expected speed, group, id, force or spin");
}

std::vector<std::uint32_t> groupOfEachDisk(const Scene& scene, std::size_t particles) {
    // The sizes as spawnParticles() makes them (libparticles/src/core/spawn.cpp): `count` disks
    // per group, a list's positions; a file group's count is what its file holds.
    std::vector<std::int64_t> sizes;
    std::int64_t known = 0;
    int unknown = -1;
    for (std::size_t k = 0; k < scene.groups.size(); ++k) {
        const ParticleGroup& g = scene.groups[k];
        const std::int64_t n = g.spawn == SpawnKind::List ? static_cast<std::int64_t>(g.positions.size()) : g.count;
        if (g.spawn == SpawnKind::File && n <= 0) {
            if (unknown >= 0)
                throw ConfigError("color_by = \"group\": particles[" + std::to_string(unknown) + "] and particles[" +
                                  std::to_string(k) + "] read their disks from files without a count; give each a count");
            unknown = static_cast<int>(k);
        }
        sizes.push_back(std::max<std::int64_t>(n, 0));
        known += std::max<std::int64_t>(n, 0);
    }
    const auto total = static_cast<std::int64_t>(particles);
    if (unknown >= 0 && known <= total) sizes[static_cast<std::size_t>(unknown)] = total - known;
    else if (known != total || scene.groups.empty())
        throw ConfigError("color_by = \"group\": the scene's groups hold " + std::to_string(known) + " disks, the frames " +
                          std::to_string(total) + " (the groups are not those of this run)");
    std::vector<std::uint32_t> group;
    group.reserve(particles);
    for (std::size_t k = 0; k < sizes.size(); ++k) group.insert(group.end(), static_cast<std::size_t>(sizes[k]), static_cast<std::uint32_t>(k));
    return group;
}

double niceCeil(double value) {
    if (!(value > 0.0) || !std::isfinite(value)) return 1.0;
    const double base = std::pow(10.0, std::floor(std::log10(value)));
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * base >= value * (1.0 - 1e-12)) return m * base;
    return 10.0 * base;
}

std::array<double, 2> attractorPosition(const AttractorSettings& attractor, double time) {
    const auto& path = attractor.path;
    if (path.empty()) return {0.0, 0.0};
    if (time <= path.front()[0]) return {path.front()[1], path.front()[2]};
    for (std::size_t k = 1; k < path.size(); ++k) {
        if (time <= path[k][0]) {
            const double u = (time - path[k - 1][0]) / (path[k][0] - path[k - 1][0]);
            return {path[k - 1][1] + u * (path[k][1] - path[k - 1][1]), path[k - 1][2] + u * (path[k][2] - path[k - 1][2])};
        }
    }
    return {path.back()[1], path.back()[2]};
}

} // namespace particles
