// [[particles]]: the groups of disks, one table each, spawned as a lattice, a hex packing, at
// random, from a list, or from an H5MD file. Which keys a group may hold depends on its spawn kind.
#include "io/scene/key_suggestions.hpp"
#include "io/scene/scene_tables.hpp"
#include "particles/errors.hpp"

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <limits>

namespace particles::detail::scene_io {
namespace {

/// Every key a group may hold under some spawn kind.
constexpr std::string_view kGroupKeys[] = {
    "spawn", "count", "radius", "density", "region", "velocity", "velocity_spread", "temperature",
    "spacing", "seed", "positions", "velocities", "radii", "file"};

/// The keys that belong to each spawn kind.
constexpr std::string_view kLatticeKeys[] = {"spawn",           "count",       "radius",  "density",
                                             "region",          "velocity",    "spacing", "seed",
                                             "velocity_spread", "temperature"};
constexpr std::string_view kRandomKeys[] = {"spawn",    "count",           "radius",     "density", "region",
                                            "velocity", "velocity_spread", "temperature", "seed"};
constexpr std::string_view kListKeys[] = {"spawn",     "count",      "positions",       "velocities",
                                          "radii",     "radius",     "density",         "velocity",
                                          "seed",      "velocity_spread", "temperature"};
// radius, density, velocity: the fallbacks for what a file lacks (another writer's H5MD file
// need not store radii, masses or velocities).
constexpr std::string_view kFileKeys[] = {"spawn",   "count",    "file", "format", "radius",
                                          "density", "velocity", "seed"};
// In the order of FrameFileFormat.
constexpr std::string_view kFormatNames[] = {"auto", "h5md", "lammps-data", "gsd"};

constexpr std::string_view kSpawnNames[] = {"lattice", "hex", "random", "list", "file"};

Names keysOfSpawn(SpawnKind kind) {
    switch (kind) {
    case SpawnKind::Lattice:
    case SpawnKind::Hex: return kLatticeKeys;
    case SpawnKind::Random: return kRandomKeys;
    case SpawnKind::List: return kListKeys;
    case SpawnKind::File: return kFileKeys;
    }
    return kLatticeKeys;
}

/// checkKeys for a group: a key of another spawn kind says which kind it belongs to.
void checkGroupKeys(const TableReader& in, const TableRef& t, SpawnKind kind,
                    const toml::node* spawn_node) {
    const Names allowed = keysOfSpawn(kind);
    for (const auto& [key, node] : inFileOrder(*t.table)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        if (contains(allowed, name)) continue;
        const int line = static_cast<int>(k.source().begin.line);
        if (contains(kGroupKeys, name)) {
            // A real key, but of another spawn kind: say which.
            std::vector<std::string_view> kinds;
            for (SpawnKind other : {SpawnKind::Lattice, SpawnKind::Hex, SpawnKind::Random,
                                    SpawnKind::List, SpawnKind::File})
                if (contains(keysOfSpawn(other), name)) kinds.push_back(toString(other));
            std::string what = std::string("not used with spawn = \"") + toString(kind) + "\"";
            if (spawn_node == nullptr) what += " (the default)";
            what += "; it belongs to spawn = " + quotedList(kinds);
            in.fail(&v, t.path(name), what, line);
        }
        const bool near_allowed = !closestIn(name, allowed).empty();
        in.fail(&v, t.path(name),
                unknownKeyMessage(name, allowed, near_allowed ? allowed : Names(kGroupKeys)), line);
    }
}

/// A list group's positions, count, velocities and radii.
void readList(const TableReader& in, const TableRef& t, const Scene& scene, ParticleGroup& g) {
    const double width = scene.world_size[0];
    const double height = scene.world_size[1];
    const toml::node& pn = in.require(t, "positions");
    const std::string pkey = t.path("positions");
    g.positions = in.tuples<2>(pn, pkey, "an array of [x, y] pairs", "an [x, y] pair");
    if (g.positions.empty()) in.fail(&pn, pkey, "must hold at least one [x, y] pair");
    const auto& pa = *pn.as_array();
    for (std::size_t i = 0; i < g.positions.size(); ++i) {
        const auto& p = g.positions[i];
        if (!(p[0] >= 0.0 && p[0] <= width && p[1] >= 0.0 && p[1] <= height))
            in.fail(pa.get(i), indexed(pkey, i),
                    std::string("[") + num(p[0]) + ", " + num(p[1]) +
                        "] is outside the world [0, " + num(width) + "] x [0, " + num(height) +
                        "]");
    }
    const auto n_pos = static_cast<std::int64_t>(g.positions.size());
    g.count = n_pos;
    if (const toml::node* n = t.get("count")) {
        const std::int64_t count = in.integer(*n, t.path("count"), 1);
        if (count != n_pos)
            in.fail(n, t.path("count"),
                    "is " + num(count) + " but positions has " + num(n_pos) + " entries");
    }
    if (const toml::node* n = t.get("velocities")) {
        const std::string key = t.path("velocities");
        g.velocities = in.tuples<2>(*n, key, "an array of [vx, vy] pairs", "a [vx, vy] pair");
        if (g.velocities.size() != g.positions.size())
            in.fail(n, key,
                    "has " + num(static_cast<std::int64_t>(g.velocities.size())) +
                        " entries but positions has " + num(n_pos));
    }
    if (const toml::node* n = t.get("radii")) {
        const std::string key = t.path("radii");
        const toml::array& a = in.array(*n, key, "an array of numbers > 0");
        g.radii.reserve(a.size());
        for (std::size_t i = 0; i < a.size(); ++i)
            g.radii.push_back(in.positive(*a.get(i), indexed(key, i)));
        if (g.radii.size() != g.positions.size())
            in.fail(n, key,
                    "has " + num(static_cast<std::int64_t>(g.radii.size())) +
                        " entries but positions has " + num(n_pos));
    }
}

ParticleGroup readGroup(const TableReader& in, const TableRef& t, const Scene& scene) {
    ParticleGroup g;
    g.where = in.locate(t.table, t.name);
    const double width = scene.world_size[0];
    const double height = scene.world_size[1];
    g.region = {0.0, 0.0, width, height};

    const toml::node* spawn = t.get("spawn");
    if (spawn != nullptr) {
        const std::string_view s = in.choice(*spawn, t.path("spawn"), kSpawnNames);
        g.spawn = s == "hex"      ? SpawnKind::Hex
                  : s == "random" ? SpawnKind::Random
                  : s == "list"   ? SpawnKind::List
                  : s == "file"   ? SpawnKind::File
                                  : SpawnKind::Lattice;
    }
    checkGroupKeys(in, t, g.spawn, spawn);

    // Radius: one size or a uniform spread [min, max].
    if (const toml::node* n = t.get("radius")) {
        const std::string key = t.path("radius");
        if (n->is_array()) {
            const auto r = in.numbers<2>(*n, key, "a number > 0 or [min, max]");
            const auto& a = *n->as_array();
            if (!(r[0] > 0.0)) in.fail(a.get(0), key, "min must be > 0, got " + num(r[0]));
            if (!(r[0] <= r[1]))
                in.fail(a.get(1), key,
                        "min must be <= max, got [" + num(r[0]) + ", " + num(r[1]) + "]");
            g.radius_min = r[0];
            g.radius_max = r[1];
        } else {
            if (!n->is_number())
                in.fail(n, key, "expected a number > 0 or [min, max], got " + describeType(*n));
            g.radius_min = g.radius_max = in.positive(*n, key);
        }
    }
    if (const toml::node* n = t.get("density")) g.density = in.positive(*n, t.path("density"));
    if (const toml::node* n = t.get("velocity"))
        g.velocity = in.numbers<2>(*n, t.path("velocity"), "an array of 2 numbers");
    // Random velocities: one of the two keys, a σ of the Gaussian per component or a temperature.
    const toml::node* spread = t.get("velocity_spread");
    const toml::node* temperature = t.get("temperature");
    if (spread != nullptr && temperature != nullptr)
        in.fail(temperature, t.path("temperature"),
                "give velocity_spread (m/s) or temperature (J), not both: both set the random part of the velocity");
    if (spread != nullptr) g.velocity_spread = in.nonNegative(*spread, t.path("velocity_spread"));
    if (temperature != nullptr) g.temperature = in.nonNegative(*temperature, t.path("temperature"));
    if (const toml::node* n = t.get("spacing")) g.spacing = in.positive(*n, t.path("spacing"));
    if (const toml::node* n = t.get("seed"))
        g.seed = static_cast<std::uint64_t>(in.integer(*n, t.path("seed"), 0));

    if (const toml::node* n = t.get("region")) {
        const std::string key = t.path("region");
        const auto r = in.numbers<4>(*n, key, "an array of 4 numbers [x0, y0, x1, y1]");
        const std::string got = std::string("[") + num(r[0]) + ", " + num(r[1]) + ", " + num(r[2]) +
                                ", " + num(r[3]) + "]";
        if (!(r[0] < r[2])) in.fail(n, key, "x0 must be < x1, got " + got);
        if (!(r[1] < r[3])) in.fail(n, key, "y0 must be < y1, got " + got);
        if (!(r[0] >= 0.0 && r[1] >= 0.0 && r[2] <= width && r[3] <= height))
            in.fail(n, key, "must lie inside the world [0, " + num(width) + "] x [0, " +
                                num(height) + "], got " + got);
        g.region = r;
    }

    switch (g.spawn) {
    case SpawnKind::Lattice:
    case SpawnKind::Hex:
    case SpawnKind::Random:
        g.count = in.integer(in.require(t, "count"), t.path("count"), 1);
        break;
    case SpawnKind::List:
        readList(in, t, scene, g);
        break;
    case SpawnKind::File: {
        const toml::node& fn = in.require(t, "file");
        const std::string key = t.path("file");
        const std::string& file = in.string(fn, key);
        if (file.empty()) in.fail(&fn, key, "must not be empty");
        // Resolved against the scene's folder, made absolute and tidy; existence is the engine's
        // check at spawn time (it reports with g.where).
        std::filesystem::path p(file);
        if (p.is_relative()) p = std::filesystem::path(in.baseDir()) / p;
        g.file = std::filesystem::absolute(p).lexically_normal().string();
        if (const toml::node* n = t.get("count")) g.count = in.integer(*n, t.path("count"), 1);
        if (const toml::node* n = t.get("format")) {
            const std::string_view f = in.choice(*n, t.path("format"), kFormatNames);
            g.file_format = static_cast<FrameFileFormat>(std::find(std::begin(kFormatNames), std::end(kFormatNames), f) -
                                                         std::begin(kFormatNames));
        }
        break;
    }
    }
    return g;
}

// depends on: [world] (the default region, the bounds of regions and list positions).
void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const toml::array* groups = node != nullptr ? node->as_array() : nullptr;
    if (groups == nullptr || groups->empty())
        in.fail(node, "particles", "at least one [[particles]] group is required");
    scene.groups.reserve(groups->size());
    for (std::size_t i = 0; i < groups->size(); ++i) {
        TableRef t;
        t.table = groups->get(i)->as_table(); // checkRoot: every element is a table
        t.name = indexed("particles", i);
        scene.groups.push_back(readGroup(in, t, scene));
    }
}

void writeGroup(TomlWriter& out, const Scene& scene, std::size_t i) {
    const ParticleGroup& g = scene.groups[i];
    out.header("particles", true);
    out.string("spawn", toString(g.spawn));
    if (g.spawn == SpawnKind::File) {
        // Only the keys of a file group: everything else comes from the file.
        std::filesystem::path p(g.file);
        if (p.is_relative() && !g.file.empty())
            p = std::filesystem::path(scene.base_dir.empty() ? "." : scene.base_dir) / p;
        out.string("file", g.file.empty()
                               ? std::string()
                               : std::filesystem::absolute(p).lexically_normal().string());
        if (g.count > 0) out.integer("count", g.count); // 0 = every particle of the file
        if (g.file_format != FrameFileFormat::Auto) out.string("format", toString(g.file_format));
    } else {
        // A list's count is its length (parseScene checks that they agree).
        out.integer("count", g.spawn == SpawnKind::List
                                 ? static_cast<std::int64_t>(g.positions.size())
                                 : g.count);
    }
    if (g.radius_min == g.radius_max) out.real("radius", g.radius_min);
    else out.raw("radius", TomlWriter::tuple(std::array<double, 2>{g.radius_min, g.radius_max}));
    out.real("density", g.density);
    out.raw("velocity", TomlWriter::tuple(g.velocity));
    // One of the two: temperature when it is used, else the spread (0: none).
    if (g.spawn != SpawnKind::File) {
        if (g.temperature > 0.0) out.real("temperature", g.temperature);
        else out.real("velocity_spread", g.velocity_spread);
    }
    if (g.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        throw ConfigError("particles[" + std::to_string(i) + "].seed: " + std::to_string(g.seed) +
                          " does not fit a TOML integer");
    out.integer("seed", static_cast<std::int64_t>(g.seed));
    if (g.spawn == SpawnKind::File) return;
    if (g.spawn == SpawnKind::List) {
        const auto pair = [](const std::array<double, 2>& v) { return TomlWriter::tuple(v); };
        out.list("positions", g.positions, pair);
        if (!g.velocities.empty()) out.list("velocities", g.velocities, pair);
        if (!g.radii.empty())
            out.list("radii", g.radii, [](double r) { return formatTomlFloat(r); });
        return;
    }
    out.raw("region", TomlWriter::tuple(g.region));
    // spacing 0 means "1.1 · largest diameter"; the key takes only a pitch > 0, so auto is
    // written as its absence.
    if (g.spawn != SpawnKind::Random && g.spacing != 0.0) out.real("spacing", g.spacing);
}

void write(TomlWriter& out, const Scene& scene) {
    for (std::size_t i = 0; i < scene.groups.size(); ++i) writeGroup(out, scene, i);
}

} // namespace

extern const SceneTable kParticlesTable{.name = "particles",
                                        .keys = kGroupKeys,
                                        .read = read,
                                        .write = write,
                                        .array_of_tables = true,
                                        .names_home = false};

} // namespace particles::detail::scene_io
