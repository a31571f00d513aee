#pragma once
/// The scene: plain values parsed and validated from a TOML file (docs/design.md, "Scene file").
///
/// Every optional table is an effect; `enabled == false` means the scene does not name it and the
/// pipeline will not contain it at all. Units are SI-like but free: lengths in world units (m),
/// time in s, mass = density · π r².

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "particles/export.hpp"
#include "particles/friction.hpp"
#include "particles/segment.hpp"
#include "particles/source_location.hpp"

namespace particles {

/// Mixed: positions in float64, everything else (displacements, forces, radii, masses) in
/// float32, so positions keep their digits far from the origin (docs/numerics.md H9, H14).
enum class Precision { Float32, Float64, Mixed };
/// What a `spawn = "file"` group reads (`format`): "auto" goes by the extension (.data, .lmp,
/// .lammps: a LAMMPS data file; .gsd: GSD; anything else: H5MD).
enum class FrameFileFormat { Auto, H5md, LammpsData, Gsd };

/// How a group's disks are placed: particles.spawn (docs/scenes.md).
enum class SpawnKind { Lattice, Hex, Random, List, File };

/// One [[particles]] group: how many disks, their sizes and density, where and how they start.
struct ParticleGroup {
    SpawnKind spawn = SpawnKind::Lattice; ///< how the disks are placed
    std::int64_t count = 0;            ///< number of disks (for list: the list length)
    double radius_min = 1.0;           ///< (unit: m) radius, or the low end of a uniform spread
    double radius_max = 1.0;           ///< (unit: m) equal to radius_min for one size
    double density = 1.0;              ///< (unit: kg/m²) mass = density · π r²
    std::array<double, 4> region{};    ///< x0, y0, x1, y1 (unit: m); default the whole world
    std::array<double, 2> velocity{};  ///< (unit: m/s) initial velocity of every disk
    /// Random initial velocities, drawn from `seed` (docs/scenes.md): each component of each disk
    /// gets a Gaussian of standard deviation σ added to `velocity` (or to its `velocities` entry).
    /// velocity_spread gives σ (unit: m/s); temperature gives σ = √(T/m) per disk (unit: J, k_B = 1:
    /// each disk's mean kinetic energy of the random part is T, ½T per component). At most one of
    /// the two is > 0; 0 = none. Not for spawn = "file" (its velocities are the file's).
    double velocity_spread = 0.0;      ///< σ of the Gaussian velocities (unit: m/s); 0 = none
    double temperature = 0.0;          ///< or T, σ = √(T/m) per disk (unit: J); 0 = none
    double spacing = 0.0;              ///< lattice/hex pitch (unit: m); 0 = 1.1 · largest diameter
    std::uint64_t seed = 1;            ///< random positions, radius spread and velocities
    std::vector<std::array<double, 2>> positions;  ///< list spawn
    std::vector<std::array<double, 2>> velocities; ///< list spawn; empty = all `velocity`
    std::vector<double> radii;                     ///< list spawn; empty = radius / spread
    std::string file;                  ///< file spawn: its path, resolved against the scene's folder
    /// file spawn: what the file is (`format`): by its extension by default (docs/scenes.md).
    FrameFileFormat file_format = FrameFileFormat::Auto;
    SourceLocation where;              ///< the group's table, for errors found at spawn time
};

/// [time]: the step, the run length, the storage precision of the engine.
struct PARTICLES_API TimeSettings {
    bool dt_auto = true;               ///< dt from the stiffest, lightest contact (docs/numerics.md §1.4)
    double dt = 0.0;                   ///< (unit: s) used when dt_auto is false
    std::int64_t steps = 1000;         ///< default run length (unused when `duration` is set)
    /// (unit: s) the run length as simulated time instead of a step count: stepsFor(dt) steps.
    /// Exclusive with `steps` in a file; a --set of one replaces the file's other (docs/scenes.md).
    std::optional<double> duration;
    /// "mixed" by default (float64 positions, float32 the rest): float32 positions far from the
    /// origin are too coarse for the overlaps (docs/numerics.md H14); float32 is one option away.
    Precision precision = Precision::Mixed;
    SourceLocation dt_where;           ///< where dt came from, for the messages of its checks

    /// The run length in steps for the step `dt` (unit: s): `steps`, or for a duration the whole
    /// number ceil(duration/dt − 1e-9), so a duration that is a multiple of dt up to round-off
    /// (1e-9 of a step) is not one step longer. Computed once dt is known (Simulation::dt()).
    /// Throws ConfigError when that is more than 2^62 steps.
    std::int64_t stepsFor(double dt) const;
};

/// [gravity]: a uniform acceleration of every disk.
struct GravitySettings {
    bool enabled = false; ///< the scene names [gravity]
    std::array<double, 2> acceleration{0.0, -9.81}; ///< (unit: m/s²)
};

/// Hookean spring + linear dashpot along the normal: F = k·δ − c·(v_rel·n), as LAMMPS gran/hooke.
struct ContactSettings {
    bool enabled = false;     ///< the scene names [contacts] (no grid is built without it)
    double stiffness = 1e5;   ///< k (unit: N/m)
    double damping = 0.0;     ///< c (unit: N·s/m)
    bool clamp = false;       ///< cut the attractive tail: F = max(F, 0) (docs/numerics.md §2.2)
    /// Warn when an overlap exceeds this fraction of the smallest radius (docs/numerics.md H5): the
    /// contact is then beyond its design speed and close to passing through.
    double overlap_warning = 0.1;
    /// Pairs from a Verlet list with a skin, rebuilt when a disk may have moved skin/2 (the
    /// default); false: the grid's pairs every step, in the two-colour loop (docs/design.md,
    /// "Neighbour lists"). The impulse response always takes the grid's pairs.
    bool neighbour_list = true;
    bool skin_auto = true; ///< skin = kAutoSkinDiameters × the largest diameter
    double skin = 0.0;     ///< (unit: m) the list's margin beyond contact, when skin_auto is false
    FrictionSettings tangential; ///< contacts.friction, contacts.tangential_*, contacts.rolling_*
};

/// The automatic skin as a fraction of the largest disk diameter (docs/performance.md,
/// "Neighbour lists": the measured choice).
inline constexpr double kAutoSkinDiameters = 0.15;

/// The world's edges as spring-dashpot contacts with infinite mass.
struct WallSettings {
    bool enabled = false;     ///< the scene names [walls]
    double stiffness = 1e5;   ///< (unit: N/m)
    double damping = 0.0;     ///< (unit: N·s/m)
    bool clamp = false;       ///< no attractive tail, as ContactSettings::clamp
    std::array<bool, 4> sides{true, true, true, true}; ///< left, right, bottom, top
    FrictionSettings tangential; ///< walls.friction, walls.tangential_*, walls.rolling_*
};

/// Linear drag: a = −coefficient · v, the same for every disk.
struct DragSettings {
    bool enabled = false;     ///< the scene names [drag]
    double coefficient = 0.0; ///< (unit: 1/s)
};

/// The seed's mouse drag, scripted: a point moving along keyframes (linear between them, held
/// after the last) pulls every disk within `radius` with a = strength · (p − x).
struct AttractorSettings {
    bool enabled = false;     ///< the scene names [attractor]
    std::vector<std::array<double, 3>> path; ///< time (s), x, y; times strictly increasing
    double radius = 50.0;     ///< (unit: m)
    double strength = 1.0;    ///< (unit: 1/s²)
};

/// Anti-jitter of the seed: a disk slower than min_speed after a step does not move that step.
struct VelocityThresholdSettings {
    bool enabled = false;     ///< the scene names [velocity_threshold]
    double min_speed = 0.0;   ///< (unit: m/s)
};

/// How a step is computed (docs/numerics.md §4.2). Not an effect: the defaults are the engine's own
/// method, and the other levels exist to measure what accuracy costs (`particles accuracy`) and to
/// reproduce the seed's failures (H9, H13).
enum class StateForm { Displacement, Absolute };
/// numerics.dashpot_velocity (NumericsSettings::dashpot_velocity).
enum class DashpotVelocity { Lagged, Extrapolated };
/// numerics.sqrt (NumericsSettings::sqrt).
enum class SqrtMode { Exact, Rsqrt, RsqrtCancellationFree, RsqrtNewton };
/// numerics.response (NumericsSettings::response).
enum class CollisionResponse { Force, Impulse };
/// numerics.integrator (NumericsSettings::integrator).
enum class Integrator { PositionVerlet, VelocityVerlet, SymplecticEuler };

/// [numerics]: how a step is computed (see StateForm).
struct NumericsSettings {
    /// displacement: (x, d = x − x_prev); absolute: (x, x_prev), the seed's form, whose velocity
    /// x − x_prev loses digits far from the origin in float32.
    StateForm state = StateForm::Displacement;
    /// extrapolated (the default): the dashpot sees (x − x_prev)/dt + ½·a_prev·dt, second order
    /// in e, with the stable range of twice the damping (docs/numerics.md §1.2); lagged:
    /// (x − x_prev)/dt, first order. Only position Verlet's displacement form with the force
    /// response extrapolates (dashpotExtrapolates()); the scene reader makes the default lagged
    /// for the others.
    DashpotVelocity dashpot_velocity = DashpotVelocity::Extrapolated;
    /// exact: sqrt and δ = (S² − d²)/(S + d). rsqrt: 1/d from the bit trick with one Newton step
    /// (relative error ≤ 1.75e-3) and δ = S − d, the seed's way; rsqrt_cancellation_free: the
    /// same 1/d with δ = (S² − d²)/(S + d); rsqrt_newton: one more Newton step, δ = S − d.
    SqrtMode sqrt = SqrtMode::Exact;
    /// force: contacts accumulate accelerations; impulse: each pair changes the two velocities at
    /// once (the seed's "move the previous positions"), so later pairs see the change.
    CollisionResponse response = CollisionResponse::Force;
    /// position_verlet (x, d); velocity_verlet (x, v: kick, drift, force, kick); symplectic_euler
    /// (x, v: v += a·dt, x += v·dt). The three give the same positions up to round-off
    /// (docs/numerics.md §2.4).
    Integrator integrator = Integrator::PositionVerlet;
};

/// Relaxation of deep overlaps before step 0 (docs/numerics.md H2): overdamped steps, x += a·dt² with
/// the displacement capped at max_speed·dt, until the largest overlap is at most
/// max_overlap × the smallest radius. Velocities are then the spawned ones.
struct RelaxSettings {
    bool enabled = false;            ///< the scene names [relax]
    double max_overlap = 0.01;       ///< target, as a fraction of the smallest radius
    double max_speed = 0.0;          ///< (unit: m/s) displacement cap per step / dt; 0 = 0.1·R_min/dt
    std::int64_t max_steps = 100000; ///< give up (with a warning) after this many
};

/// [output]: the trajectory `particles run` writes.
struct OutputSettings {
    std::string trajectory;   ///< H5MD path; empty = no trajectory unless -o is given
    std::int64_t every = 100; ///< steps between frames
    /// Filters on each frame's position and velocity values (docs/run.md, "Trajectory size"):
    /// "none", or "deflate": HDF5's shuffle, then deflate (zlib). Lossless; readers need nothing.
    enum class Compression { None, Deflate } compression = Compression::None; ///< output.compression
    /// The stored type of each frame's position and velocity values: "float64", or "float32"
    /// (rounded to nearest). Checkpoints stay float64 whatever this says: --resume stays exact.
    enum class Storage { Float64, Float32 } precision = Storage::Float64; ///< output.precision
    /// Also write TRAJ.xmf beside the trajectory when the run ends (docs/interop.md): ParaView
    /// opens the HDF5 file through it.
    bool xdmf = false;
    /// "2d": [frames, N, 2] (H5MD as `particles` reads and writes it); "3d": [frames, N, 3] with
    /// z = 0 and box/edges a time series, the layout MDAnalysis opens (docs/interop.md).
    enum class Layout { TwoD, ThreeD } h5md_layout = Layout::TwoD; ///< output.h5md_layout
};

/// [render]: `particles render` (docs/render.md).
struct RenderSettings {
    int width = 1280;                  ///< (unit: px)
    int height = 720;                  ///< (unit: px)
    std::int64_t every = 50;           ///< steps between frames
    std::string colormap = "heat";     ///< heat, viridis
    std::string color_by = "speed";    ///< what the colours show: speed, group, id, force, spin
    bool max_speed_auto = true;        ///< top of the speed scale from the first frames
    double max_speed = 0.0;            ///< (unit: m/s) when not auto
    bool max_force_auto = true;        ///< top of the force scale (color_by = "force") likewise
    double max_force = 0.0;            ///< (unit: N) when not auto
    bool max_spin_auto = true;         ///< top of the spin scale (color_by = "spin") likewise
    double max_spin = 0.0;             ///< (unit: rad/s) when not auto
    std::vector<std::string> overlays; ///< grid, outlines, contacts
};

/// A whole scene: what a scene file holds, every default filled in (docs/scenes.md). Build one
/// in code field by field, or with loadScene() / parseScene(); check one built in code with
/// validateScene().
struct Scene {
    std::string source;                ///< the file it came from (for messages)
    std::string base_dir;              ///< folder that relative paths in the scene refer to
    std::array<double, 2> world_size{0.0, 0.0}; ///< width, height (unit: m); origin (0,0), y up
    /// world.open: sides (left, right, bottom, top) through which disks leave the simulation: a
    /// disk whose centre crosses one is removed and counted (Observables::outflow), not an error.
    std::array<bool, 4> open_sides{false, false, false, false};
    /// Whether any side is open (world.open).
    bool hasOpenSides() const { return open_sides[0] || open_sides[1] || open_sides[2] || open_sides[3]; }
    TimeSettings time;                 ///< [time]
    std::vector<ParticleGroup> groups; ///< [[particles]], in scene order (ids are given group by group)
    GravitySettings gravity;           ///< [gravity]
    ContactSettings contacts;          ///< [contacts]
    WallSettings walls;                ///< [walls]
    std::vector<SegmentWall> segments; ///< [[segments]], in scene order
    DragSettings drag;                 ///< [drag]
    AttractorSettings attractor;       ///< [attractor]
    VelocityThresholdSettings velocity_threshold; ///< [velocity_threshold]
    NumericsSettings numerics;         ///< [numerics]
    RelaxSettings relax;               ///< [relax]
    OutputSettings output;             ///< [output]
    RenderSettings render;             ///< [render]
};

/// Parses and validates a scene file, then applies `overrides` ("dotted.key=value", as --set).
/// Throws ConfigError naming file, line and key (with a "did you mean" for unknown keys), or
/// "<path>: no such scene file" when it does not exist; IoError when it exists but cannot be read. Relative paths in the scene (particles.file) are resolved
/// against the file's folder; Scene::source is `path` as given.
///
/// Every ConfigError reads "<file>:<line>: <dotted key>: <what is wrong>", e.g.
/// "scene.toml:4: particles[0].radius: must be > 0, got -1"; a TOML syntax error reads
/// "<file>:<line>:<column>: TOML syntax error: …"; an error in a value set by an override reads
/// "--set contacts.stiffness=-1: contacts.stiffness: must be > 0, got -1".
///
/// Overrides are grafted onto the TOML tree before validation, in order (a later one wins):
/// the value is read as a TOML value, or taken as a plain string when it is not one
/// (time.precision=float64). A missing table is created (gravity.acceleration=[0,-1] enables
/// gravity). A group is picked by particles[i].key or particles.i.key; particles.key means the only
/// group. An element of an array can be set too: world.size[0]=500.
PARTICLES_API Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});

/// The same from text; `source_name` is used in messages and `base_dir` for relative paths
/// (group files are stored absolute and normalised; whether they exist is checked at spawn time).
PARTICLES_API Scene parseScene(const std::string& toml_text, const std::string& source_name,
                 const std::vector<std::string>& overrides = {}, const std::string& base_dir = ".");

/// The resolved scene (every default filled in) as TOML text. parseScene() of this text gives
/// back an equal Scene, bit for bit in every number (source, base_dir and locations aside).
/// Sections come in docs/design.md's order; disabled effects are absent; dt and max_speed are "auto"
/// or their number; group files are absolute. Keys that only take a value > 0 and whose default
/// means "automatic" (particles.spacing = 0, a file group's count = 0) are written as absent.
PARTICLES_API std::string sceneToToml(const Scene& scene);

/// Checks a Scene built in code as a scene file is checked: the parser's rules and messages
/// ("<source>:<line>: particles[0].radius: must be > 0, got -1"), applied to sceneToToml() of it,
/// so the line is that of the resolved text and the key names the field. Throws ConfigError.
/// Simulation::create() makes only the engine's own checks (dt, spawn, placement).
PARTICLES_API void validateScene(const Scene& scene);

/// Every dotted key a scene file (or --set) may hold, table by table in the order of the resolved
/// scene: "world.size", "time.dt", …, "particles.count", … (the keys of every spawn kind).
PARTICLES_API std::vector<std::string> sceneKeys();

/// Why numerics.state cannot run in this precision ("" when it can). One rule for the parser,
/// which names the file, line and key, and for Simulation::create, which gets Scenes built in code.
PARTICLES_API std::string stateConflict(Precision precision, StateForm state);

/// The scene file's spelling of each value ("lattice", "float32", "displacement", …).
PARTICLES_API const char* toString(SpawnKind kind);
/// "auto", "h5md", "lammps-data", "gsd".
PARTICLES_API const char* toString(FrameFileFormat format);
PARTICLES_API const char* toString(Precision precision);            ///< "float32", "float64", "mixed"
PARTICLES_API const char* toString(StateForm state);                ///< "displacement", "absolute"
/// The dashpots see the extrapolated velocity: dashpot_velocity = extrapolated under position
/// Verlet, the displacement state and the force response (the one combination that has a_prev).
PARTICLES_API bool dashpotExtrapolates(const NumericsSettings& numerics);
PARTICLES_API const char* toString(DashpotVelocity velocity);       ///< "lagged", "extrapolated"
PARTICLES_API const char* toString(SqrtMode mode);                  ///< "exact", "rsqrt", …
PARTICLES_API const char* toString(CollisionResponse response);     ///< "force", "impulse"
PARTICLES_API const char* toString(Integrator integrator);          ///< "position_verlet", …

} // namespace particles
