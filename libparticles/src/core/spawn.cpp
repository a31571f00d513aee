#include "core/spawn.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

#include "core/text.hpp"
#include "particles/errors.hpp"

namespace particles::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// splitmix64: a tiny, fully specified generator, so spawns are the same on every platform
/// (std::uniform_real_distribution is not specified bit for bit).
class Random {
public:
    explicit Random(std::uint64_t seed) : m_state(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
    std::uint64_t next() {
        std::uint64_t z = (m_state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

private:
    std::uint64_t m_state;
};

/// ln x for x in (0, 1], from IEEE-754 +, −, ×, ÷ and frexp only, so that its result is the same
/// bit for bit on every platform (std::log is not: C++ leaves its accuracy to the library, and
/// libms differ in the last bit). x = m·2^e with m in [√½, √2); ln m = 2·atanh(s) with
/// s = (m − 1)/(m + 1), |s| ≤ 0.1716, summed as the series 2·(s + s³/3 + s⁵/5 + …) to s^29
/// (the next term is below 1e-23 of the sum); ln 2 is the rounded constant. Within 2.7 ulp of
/// the exact value (worst of 10^7 arguments in (0, 1] against long double logl).
double portableLog(double x) {
    int e = 0;
    double m = std::frexp(x, &e); // m in [0.5, 1)
    if (m < 0.70710678118654752440) {
        m *= 2.0;
        --e;
    }
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    double sum = 0.0;
    for (int k = 29; k >= 3; k -= 2) sum = (sum + 1.0 / k) * s2; // Horner, smallest terms first
    return 2.0 * s * (1.0 + sum) + static_cast<double>(e) * 0.69314718055994530942;
}

/// Standard normal deviates in pairs, by Marsaglia's polar method (Marsaglia & Bray 1964): u, v
/// uniform in (−1, 1) until 0 < s = u² + v² < 1, then u·f and v·f with f = √(−2 ln s / s). It needs
/// no sin or cos, and √ is correctly rounded by IEEE-754: with portableLog() every deviate is the
/// same on every platform. std::normal_distribution is not: its algorithm is the library's.
class Gaussian {
public:
    explicit Gaussian(Random& rng) : m_rng(rng) {}
    std::array<double, 2> pair() {
        for (;;) {
            const double u = 2.0 * m_rng.uniform() - 1.0;
            const double v = 2.0 * m_rng.uniform() - 1.0;
            const double s = u * u + v * v;
            if (s >= 1.0 || s == 0.0) continue;
            const double f = std::sqrt(-2.0 * portableLog(s) / s);
            return {u * f, v * f};
        }
    }

private:
    Random& m_rng;
};

std::string regionText(const std::array<double, 4>& r) {
    std::ostringstream s;
    s.precision(6);
    s << '[' << r[0] << ", " << r[1] << ", " << r[2] << ", " << r[3] << ']';
    return s.str();
}

double groupRadius(const ParticleGroup& g, Random& rng) {
    return g.radius_max > g.radius_min ? rng.uniform(g.radius_min, g.radius_max) : g.radius_min;
}

void push(SpawnedParticles& out, double x, double y, double vx, double vy, double r, double m) {
    out.x.push_back(x);
    out.y.push_back(y);
    out.vx.push_back(vx);
    out.vy.push_back(vy);
    out.radius.push_back(r);
    out.mass.push_back(m);
}

/// Lattice (square) or hex sites in the region, row by row from the bottom left.
void spawnLattice(const ParticleGroup& g, bool hex, SpawnedParticles& out) {
    Random rng(g.seed);
    const double pitch = g.spacing > 0.0 ? g.spacing : 2.2 * g.radius_max;
    const double row_pitch = hex ? pitch * std::sqrt(3.0) / 2.0 : pitch;
    const double r = g.radius_max;
    const double x0 = g.region[0] + r, y0 = g.region[1] + r;
    const double x1 = g.region[2] - r, y1 = g.region[3] - r;
    auto rowCapacity = [&](long row) -> long {
        const double offset = hex && (row % 2 == 1) ? 0.5 * pitch : 0.0;
        if (x0 + offset > x1 + 1e-9 * pitch) return 0;
        return static_cast<long>(std::floor((x1 - x0 - offset) / pitch + 1e-9)) + 1;
    };
    const long rows = y0 > y1 + 1e-9 * pitch ? 0 : static_cast<long>(std::floor((y1 - y0) / row_pitch + 1e-9)) + 1;
    long capacity = 0;
    for (long row = 0; row < rows && capacity < g.count; ++row) capacity += rowCapacity(row);
    if (capacity < g.count)
        throw ConfigError(g.where.str() + ": " + std::to_string(g.count) + " disks of radius " + num(r) +
                          " do not fit in region " + regionText(g.region) + " on a " + (hex ? "hex" : "square") +
                          " lattice of spacing " + num(pitch) + " (room for " + std::to_string(capacity) + ")");
    std::int64_t placed = 0;
    for (long row = 0; placed < g.count; ++row) {
        const double offset = hex && (row % 2 == 1) ? 0.5 * pitch : 0.0;
        const long cols = rowCapacity(row);
        for (long col = 0; col < cols && placed < g.count; ++col, ++placed) {
            const double radius = groupRadius(g, rng);
            push(out, x0 + offset + col * pitch, y0 + row * row_pitch, g.velocity[0], g.velocity[1], radius,
                 g.density * kPi * radius * radius);
        }
    }
}

/// Random sequential placement without overlap (against every disk placed so far, of any group),
/// using a hash of occupied cells so a million disks place in linear time.
class OverlapIndex {
public:
    OverlapIndex(double cell) : m_cell(cell) {}
    void insert(double x, double y, double r, std::size_t index) { m_cells[key(x, y)].push_back({x, y, r, index}); }
    bool overlaps(double x, double y, double r) const {
        const long cx = static_cast<long>(std::floor(x / m_cell)), cy = static_cast<long>(std::floor(y / m_cell));
        for (long i = cx - 1; i <= cx + 1; ++i)
            for (long j = cy - 1; j <= cy + 1; ++j) {
                auto it = m_cells.find(pack(i, j));
                if (it == m_cells.end()) continue;
                for (const auto& d : it->second) {
                    const double dx = d.x - x, dy = d.y - y, s = d.r + r;
                    if (dx * dx + dy * dy < s * s) return true;
                }
            }
        return false;
    }

private:
    struct Disk { double x, y, r; std::size_t index; };
    static std::uint64_t pack(long i, long j) {
        return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
    }
    std::uint64_t key(double x, double y) const {
        return pack(static_cast<long>(std::floor(x / m_cell)), static_cast<long>(std::floor(y / m_cell)));
    }
    double m_cell;
    std::unordered_map<std::uint64_t, std::vector<Disk>> m_cells;
};

void spawnRandom(const ParticleGroup& g, double cell, SpawnedParticles& out) {
    Random rng(g.seed);
    OverlapIndex index(cell);
    for (std::size_t k = 0; k < out.size(); ++k) index.insert(out.x[k], out.y[k], out.radius[k], k);
    constexpr int kTries = 10000;
    for (std::int64_t n = 0; n < g.count; ++n) {
        const double r = groupRadius(g, rng);
        bool placed = false;
        for (int t = 0; t < kTries && !placed; ++t) {
            const double x = rng.uniform(g.region[0] + r, g.region[2] - r);
            const double y = rng.uniform(g.region[1] + r, g.region[3] - r);
            if (g.region[2] - g.region[0] < 2 * r || g.region[3] - g.region[1] < 2 * r) break;
            if (index.overlaps(x, y, r)) continue;
            index.insert(x, y, r, out.size());
            push(out, x, y, g.velocity[0], g.velocity[1], r, g.density * kPi * r * r);
            placed = true;
        }
        if (!placed)
            throw ConfigError(g.where.str() + ": could not place disk " + std::to_string(n) + " of " +
                              std::to_string(g.count) + " without overlap in region " + regionText(g.region) +
                              " after " + std::to_string(kTries) +
                              " tries (random placement jams near 55 % area fraction; use spawn = \"hex\")");
    }
}

void spawnList(const ParticleGroup& g, SpawnedParticles& out) {
    Random rng(g.seed);
    for (std::size_t k = 0; k < g.positions.size(); ++k) {
        const double r = g.radii.empty() ? groupRadius(g, rng) : g.radii[k];
        const auto v = g.velocities.empty() ? g.velocity : g.velocities[k];
        push(out, g.positions[k][0], g.positions[k][1], v[0], v[1], r, g.density * kPi * r * r);
    }
}

void spawnFile(const ParticleGroup& g, const FrameLoader& loader, SpawnedParticles& out) {
    if (!loader) throw ConfigError(g.where.str() + ": spawn = \"file\" is not supported by this program");
    LoadedFrame frame;
    try {
        frame = loader(g.file, g.file_format);
    } catch (const std::exception& e) {
        throw ConfigError(g.where.str() + ".file: " + e.what());
    }
    const std::size_t n = frame.position.size() / 2;
    if (g.count > 0 && static_cast<std::size_t>(g.count) != n)
        throw ConfigError(g.where.str() + ".count: " + std::to_string(g.count) + " given, but '" + g.file +
                          "' holds " + std::to_string(n) + " disks");
    Random rng(g.seed);
    for (std::size_t k = 0; k < n; ++k) {
        const double r = frame.radius.empty() ? groupRadius(g, rng) : frame.radius[k];
        const double m = frame.mass.empty() ? g.density * kPi * r * r : frame.mass[k];
        const double vx = frame.velocity.empty() ? g.velocity[0] : frame.velocity[2 * k];
        const double vy = frame.velocity.empty() ? g.velocity[1] : frame.velocity[2 * k + 1];
        if (!(r > 0.0) || !(m > 0.0) || !std::isfinite(r) || !std::isfinite(m))
            throw ConfigError(g.where.str() + ".file: disk " + std::to_string(k) + " in '" + g.file +
                              "' has radius " + num(r) + " and mass " + num(m) + "; both must be > 0");
        push(out, frame.position[2 * k], frame.position[2 * k + 1], vx, vy, r, m);
    }
}

/// The random part of a group's velocities (velocity_spread or temperature), added to the disks
/// first…end of `out` in id order, one Gaussian pair (vx, vy) per disk. Its stream is the group's
/// seed mixed with a constant of its own, so that asking for velocities moves no disk and changes
/// no radius: positions and radii come from the group's stream as before.
void addRandomVelocities(const ParticleGroup& g, std::size_t first, SpawnedParticles& out) {
    if (!(g.velocity_spread > 0.0) && !(g.temperature > 0.0)) return;
    Random rng(g.seed ^ 0x7665C0C17E5ull);
    Gaussian normal(rng);
    for (std::size_t k = first; k < out.size(); ++k) {
        const double sigma = g.temperature > 0.0 ? std::sqrt(g.temperature / out.mass[k]) : g.velocity_spread;
        const auto z = normal.pair();
        out.vx[k] += sigma * z[0];
        out.vy[k] += sigma * z[1];
    }
}

} // namespace

std::size_t countParticles(const Scene& scene) {
    std::size_t n = 0;
    for (const auto& g : scene.groups) n += g.spawn == SpawnKind::List ? g.positions.size() : static_cast<std::size_t>(g.count);
    return n;
}

SpawnedParticles spawnParticles(const Scene& scene, const FrameLoader& loader) {
    SpawnedParticles out;
    const std::size_t expected = countParticles(scene);
    for (auto* v : {&out.x, &out.y, &out.vx, &out.vy, &out.radius, &out.mass}) v->reserve(expected);
    double r_max = 0.0;
    for (const auto& g : scene.groups) r_max = std::max(r_max, g.radius_max);
    const double W = scene.world_size[0], H = scene.world_size[1];
    for (std::size_t gi = 0; gi < scene.groups.size(); ++gi) {
        const auto& g = scene.groups[gi];
        const std::size_t first = out.size();
        if (2.0 * g.radius_max > std::min(W, H))
            throw ConfigError(g.where.str() + ".radius: disks of radius " + num(g.radius_max) +
                              " do not fit in a world of size [" + num(W) + ", " + num(H) + "]");
        switch (g.spawn) {
        case SpawnKind::Lattice: spawnLattice(g, false, out); break;
        case SpawnKind::Hex: spawnLattice(g, true, out); break;
        case SpawnKind::Random: spawnRandom(g, 2.0 * r_max, out); break;
        case SpawnKind::List: spawnList(g, out); break;
        case SpawnKind::File: spawnFile(g, loader, out); break;
        }
        if (g.spawn != SpawnKind::File) addRandomVelocities(g, first, out);
        for (std::size_t k = first; k < out.size(); ++k) {
            const double x = out.x[k], y = out.y[k];
            if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(out.vx[k]) || !std::isfinite(out.vy[k]))
                throw ConfigError(g.where.str() + ": disk " + std::to_string(k - first) +
                                  " has a non-finite position or velocity");
            if (!(x >= 0.0 && x <= W && y >= 0.0 && y <= H))
                throw ConfigError(g.where.str() + ": disk " + std::to_string(k - first) + " at (" + num(x) + ", " +
                                  num(y) + ") is outside the world [0, " + num(W) + "] x [0, " + num(H) + "]");
            r_max = std::max(r_max, out.radius[k]);
        }
    }
    if (out.size() == 0) throw ConfigError(scene.source + ": the scene creates no particles");
    if (out.size() > 0xFFFFFFF0ull) throw ConfigError(scene.source + ": more than 4 billion particles");
    return out;
}

SpawnedParticles spawnFromCheckpoint(const Checkpoint& c) {
    SpawnedParticles out;
    const std::size_t n = c.id.size();
    for (auto* v : {&out.x, &out.y, &out.vx, &out.vy, &out.radius, &out.mass}) v->assign(n, 0.0);
    for (std::size_t i = 0; i < n && i < c.x.size() && i < c.radius.size() && i < c.inv_mass.size(); ++i) {
        out.x[i] = c.x[i];
        out.y[i] = c.y[i];
        out.radius[i] = c.radius[i];
        out.mass[i] = 1.0 / c.inv_mass[i];
    }
    return out;
}

} // namespace particles::detail
