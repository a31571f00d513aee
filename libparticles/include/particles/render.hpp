#pragma once
/// Offline rendering (target particles::render): frames coloured by speed (or group, id, force)
/// drawn by OpenGL 3.3 core in an offscreen context (OSMesa, llvmpipe: no display, no GPU),
/// written as PNG files or piped to ffmpeg as an H.264 MP4. The core does not link it; it takes the engine's read-only
/// Snapshot, as the H5MD writer does.
///
/// Frame geometry (FrameMapping)
///   The world [0, W] × [0, H] (y up) is scaled by s = min(width / W, height / H), so the aspect
///   ratio is kept, and centred; the bands left over are the letterbox colour. Image pixels are
///   addressed (column, row) with row 0 at the top: world (x, y) falls at pixel coordinates
///   (ox + s·x, oy + s·(H − y)), pixel (i, j) covering [i, i+1) × [j, j+1). A disk covers the
///   pixels whose centre lies within its radius (at least kMinDiskRadiusPx, so that no disk
///   vanishes between pixel centres).
///
/// Lines (RenderSubject::lines: the box walls, obstacles)
///   A line covers the pixels whose centre lies in a band RenderOptions::line_width pixels wide
///   around its segment, with square ends (half a width beyond each end point). It is clipped to
///   the world, and its end points are then kept half a width inside the world's pixels, so a
///   wall on the world's edge shows its whole width inside the world (see render/line_layout.hpp).
///   Lines are drawn after the disks, so that a wall or an obstacle stays whole where disks press
///   against it, and before the grid / contact / attractor overlays, which annotate the frame.
///
/// Colours
///   Each disk has the colour map's colour for its fraction of the scale (clamped to [0, 1]):
///   speed / max_speed, or its group, id or force (RenderOptions::color_by), exactly: the map is
///   sampled into 8-bit colours on the CPU and the GPU only copies them. Where two disks overlap,
///   either may show (they overlap by a contact's δ, a fraction of a pixel). The background,
///   letterbox and line colours go with the map (FramePalette); the legend is drawn outside the
///   world when a letterbox band has room (render/legend.hpp).
///
/// Threading: a FrameRenderer owns a GL context current on the thread that created it; use it
/// from that thread only. The writers (PNG sequence, ffmpeg) encode on a thread of their own.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "particles/scene.hpp"
#include "particles/simulation.hpp"

namespace particles {

/// An 8-bit RGBA colour.
struct Rgba8 {
    std::uint8_t r = 0; ///< red
    std::uint8_t g = 0; ///< green
    std::uint8_t b = 0; ///< blue
    std::uint8_t a = 255; ///< alpha (255: opaque)
    friend bool operator==(const Rgba8&, const Rgba8&) = default; ///< every channel equal
};

/// The fixed colours of a frame (opaque), chosen per colour map (Colormap::palette()).
///
/// The rule, measured with the WCAG 2 contrast ratio (L1 + 0.05) / (L2 + 0.05) of relative
/// luminances (sRGB decoded): the background is a neutral grey with a ratio of at least 3 against
/// the map's darkest colour (slow disks must not vanish into it), balanced against the map's
/// brightest; every line colour (outline, walls, grid, contacts, attractor) and the letterbox has a
/// ratio of at least 3 against the background. No uniform background stands out from every colour
/// of a map whose luminance spans 0.02–0.93: colours of the background's own luminance (mid-map)
/// are told apart by their hue and, with `outlines`, by their rims. The figures (tested:
/// RenderPalette.*, from the colours themselves):
///
///   heat     darkest map colour (0, 32, 223); background (152, 152, 152): 3.20 : 1 (brightest,
///            yellow: 2.69); outline, contacts and letterbox black: 7.28; walls (20, 20, 20): 6.39;
///            grid (64, 64, 64): 3.59; attractor (110, 0, 110): 3.86. White would have 2.88 only.
///   viridis  darkest map colour (68, 1, 84); background (120, 120, 120): 3.45 : 1 (brightest:
///            3.50); outline and contacts white: 4.42 (against the darkest disks 15.2); letterbox
///            black: 4.76; walls (16, 16, 16): 4.31; grid (40, 40, 40): 3.34; attractor
///            (255, 200, 255): 3.14.
struct FramePalette {
    Rgba8 background;  ///< inside the world, between disks
    Rgba8 letterbox;   ///< outside the world
    Rgba8 outline;     ///< `outlines`: the disk's rim
    Rgba8 line;        ///< RenderSubject::lines: walls, obstacles
    Rgba8 grid;        ///< `grid`: cell lines
    Rgba8 contact;     ///< `contacts`: centre to centre
    Rgba8 attractor;   ///< the attractor's circle and centre
};

/// Smallest drawn disk radius (unit: px): √2/2, so a disk covers at least the pixel its centre
/// falls in.
inline constexpr double kMinDiskRadiusPx = 0.7072;
/// The Mesa release this library was built against (Debian's libosmesa6 version, e.g.
/// "22.3.6-1+deb12u2"; "unknown (osmesa X)" where the package database does not say).
PARTICLES_API std::string mesaVersion();

/// Width of an outline, measured inward from the disk's edge (unit: px).
inline constexpr double kOutlineWidthPx = 1.0;

/// A colour map: fraction of the scale in [0, 1] → colour, sampled into kSamples 8-bit entries,
/// with the frame colours that go with it (FramePalette).
class PARTICLES_API Colormap {
public:
    static constexpr int kSamples = 1024; ///< samples of the map
    /// "heat" (the seed's blue → green → yellow → red, linear between equally spaced stops) or
    /// "viridis" (perceptually uniform; matplotlib's, CC0). Throws ConfigError for another name.
    static const Colormap& byName(std::string_view name);
    static std::vector<std::string> names(); ///< the maps byName() knows

    const std::string& name() const { return m_name; } ///< "heat", "viridis"
    /// The colour for `fraction` (clamped to [0, 1]; NaN counts as 0): the nearest sample.
    Rgba8 at(double fraction) const;
    /// The map's colour for a speed on the scale [0, max_speed].
    Rgba8 forSpeed(double speed, double max_speed) const { return at(speed / max_speed); }

    /// Sample index of `fraction` (what at() looks up): round(fraction · (kSamples − 1)),
    /// clamped. Inline: the renderer calls it once per disk and frame.
    static int sampleIndex(double fraction) {
        // NaN first: an ordered comparison with NaN raises FE_INVALID (a trap in the tests).
        if (std::isnan(fraction) || fraction <= 0.0) return 0;
        if (fraction >= 1.0) return kSamples - 1;
        return static_cast<int>(fraction * (kSamples - 1) + 0.5);
    }
    const std::array<Rgba8, kSamples>& samples() const { return m_samples; } ///< the sampled colours
    /// Background, letterbox and line colours for this map (see FramePalette).
    const FramePalette& palette() const { return m_palette; }

    /// stops: t, r, g, b in [0, 1]
    Colormap(std::string name, const std::vector<std::array<double, 4>>& stops, const FramePalette& palette);

private:
    std::string m_name;
    std::array<Rgba8, kSamples> m_samples{};
    FramePalette m_palette;
};

/// World → image pixel mapping (see the file comment).
struct PARTICLES_API FrameMapping {
    double scale = 1.0;        ///< pixels per world unit
    double offset_x = 0.0;     ///< pixel x of world x = 0
    double offset_y = 0.0;     ///< pixel y (down) of world y = world height
    double world_height = 0.0; ///< H (unit: m)
    int width = 0;             ///< image width (unit: px)
    int height = 0;            ///< image height (unit: px)
    /// The world's rectangle in whole pixels: columns [x0, x1), rows [y0, y1).
    int x0 = 0;
    int y0 = 0; ///< see x0
    int x1 = 0; ///< see x0
    int y1 = 0; ///< see x0

    /// The mapping of a world of `world_size` into a width × height image.
    static FrameMapping fit(std::array<double, 2> world_size, int width, int height);
    double pixelX(double x) const { return offset_x + scale * x; } ///< image x of world x
    double pixelY(double y) const { return offset_y + scale * (world_height - y); } ///< image y (down) of world y
};

/// An RGBA image, 8 bits per channel, rows from the top, no padding.
struct PARTICLES_API Image {
    int width = 0;                  ///< (unit: px)
    int height = 0;                 ///< (unit: px)
    std::vector<std::uint8_t> rgba; ///< width × height × 4 bytes

    void resize(int w, int h);       ///< w × h pixels (contents unspecified)
    Rgba8 at(int x, int y) const;    ///< the pixel in column x, row y (0 at the top)
    void set(int x, int y, Rgba8 c); ///< sets that pixel
};

/// How disks reach the frame buffer (see osmesa's notes in the README, "particles render").
enum class DiskMethod {
    Auto,    ///< Binned when the disks are many for the frame, or too big for a point sprite
    Points,  ///< one GL_POINTS sprite per disk, sorted by screen tile; circle by discard
    Binned,  ///< disks counting-sorted into screen cells on the CPU; one full-screen pass
};
PARTICLES_API const char* toString(DiskMethod method); ///< "auto", "points", "binned"
/// "auto", "points", "binned"; throws ConfigError otherwise.
PARTICLES_API DiskMethod diskMethodFromString(std::string_view name);

/// What a disk's colour shows (render.color_by, `--color-by`); the legend is titled by it.
enum class ColorBy {
    Speed, ///< |v| on [0, max_speed] (unit: m/s)
    Group, ///< the disk's particle group (RenderSubject::group): the map at k / (groups − 1)
    Id,    ///< the disk's id on [0, N − 1]: where the disks of one region went
    Force, ///< |F| on [0, max_force] (unit: N): the frame's force values (FrameRenderer::render)
    Spin,  ///< |ω| on [0, max_spin] (unit: rad/s): Snapshot::angular_velocity (scenes with friction)
};
PARTICLES_API const char* toString(ColorBy by); ///< "speed", "group", "id", "force", "spin"
/// "speed", "group", "id", "force", "spin"; throws ConfigError otherwise (naming `what`, e.g. the option).
PARTICLES_API ColorBy colorByFromString(std::string_view name, std::string_view what = "render.color_by");

/// How FrameRenderer draws (the [render] table and `render`'s options).
struct RenderOptions {
    int width = 1280;                 ///< (unit: px) 1…16384
    int height = 720;                 ///< (unit: px) 1…16384
    std::string colormap = "heat";    ///< Colormap::byName()
    ColorBy color_by = ColorBy::Speed; ///< what the colours show
    double max_speed = 1.0;           ///< top of the colour scale for ColorBy::Speed (unit: m/s), > 0
    double max_force = 1.0;           ///< top of the colour scale for ColorBy::Force (unit: N), > 0
    double max_spin = 1.0;            ///< top of the colour scale for ColorBy::Spin (unit: rad/s), > 0
    bool grid = false;                ///< the engine's hash-grid cell lines
    bool outlines = false;            ///< each disk's rim in the palette's outline colour
    bool contacts = false;            ///< a line between the centres of touching disks
    bool legend = true;               ///< colour scale and the time (frames ≥ 128 × 96; render/legend.hpp)
    DiskMethod method = DiskMethod::Auto; ///< how disks reach the frame buffer
    /// Width of RenderSubject::lines (unit: px): ≥ 1, or 0 for autoLineWidth(width, height).
    double line_width = 0.0;
};

/// The automatic width of RenderSubject::lines (unit: px): 2 at 1280 × 720, in proportion to the
/// frame's smaller side (1 at 360, 3 at 1080, 6 at 2160), rounded to whole pixels so that a wall
/// along a pixel edge covers whole columns or rows; at least 1.
PARTICLES_API double autoLineWidth(int width, int height);

/// What stays the same from frame to frame.
struct RenderSubject {
    std::array<double, 2> world_size{0.0, 0.0}; ///< (unit: m)
    std::vector<double> radius;       ///< per particle, id order (unit: m)
    AttractorSettings attractor;      ///< drawn when enabled: circle of its radius at p(t)
    /// Static straight lines in the palette's line colour, clipped to the world (see the file
    /// comment): the scene's walls (wallLines()), line-segment obstacles. Finite numbers; empty
    /// draws nothing.
    std::vector<std::array<double, 4>> lines; ///< x0, y0, x1, y1 (unit: m, world coordinates)
    /// ColorBy::Group: each disk's group index (id order, one per radius), 0 … groups − 1.
    std::vector<std::uint32_t> group;
    /// The engine's smallest grid cell side, gridCellRange() (unit: m), for the grid overlay;
    /// 0: 2·r_max, the grid of a scene whose contacts do not use the neighbour list.
    double cell_range = 0.0;
};

/// The group index of every disk of `scene`, id order: ids are given group by group in scene
/// order (spawn.cpp), group k holding its `count` disks (a list: its positions). A file group
/// without a count takes what is left of `particles`, when it is the only such group. Throws
/// ConfigError when the sizes cannot be known or do not add up to `particles`.
PARTICLES_API std::vector<std::uint32_t> groupOfEachDisk(const Scene& scene, std::size_t particles);

/// The scene's box walls as RenderSubject::lines: one per side in walls.sides (left x = 0, right
/// x = W, bottom y = 0, top y = H, each the whole side), none when walls are not enabled.
PARTICLES_API std::vector<std::array<double, 4>> wallLines(const Scene& scene);

/// The engine's hash grid (HashGrid::configure): cells of side ≥ cell_range (gridCellRange(); 0
/// means 2·r_max), at most max(4N, 1024) of them, whole cells filling the world.
struct PARTICLES_API GridGeometry {
    int cells_x = 0;     ///< cells along x
    int cells_y = 0;     ///< cells along y
    double cell_x = 0.0; ///< cell width (unit: m)
    double cell_y = 0.0; ///< cell height (unit: m)
    /// The grid the engine builds for these disks in this world.
    static GridGeometry ofEngine(std::array<double, 2> world_size, const std::vector<double>& radius,
                                 double cell_range = 0.0);
};

/// Time spent in the last render() call (unit: s).
struct RenderTimes {
    double prepare = 0.0;  ///< CPU: colours, pixel positions, sort or binning, overlays' geometry
    double draw = 0.0;     ///< GL: upload, draw calls, rasterisation and readback
    double legend = 0.0;   ///< CPU: colour bar and time drawn into the read-back image
};

/// Draws frames offscreen (see the file comment); one GL context per renderer.
class PARTICLES_API FrameRenderer {
public:
    /// Creates the offscreen context (OSMesa core profile 3.3) and the GL objects. Throws
    /// ConfigError for bad options, IoError when no context can be made.
    static std::unique_ptr<FrameRenderer> create(const RenderOptions& options, RenderSubject subject);
    virtual ~FrameRenderer() = default;

    /// Draws one frame (positions and velocities of `snapshot`, id order) into `out`. `force`:
    /// |F| per disk, id order (unit: N), needed by ColorBy::Force only (ConfigError when its size
    /// is not the disks').
    virtual void render(const Snapshot& snapshot, Image& out, const std::vector<double>& force) = 0;
    void render(const Snapshot& snapshot, Image& out) { render(snapshot, out, {}); } ///< without forces

    /// The method in use (Auto resolved at creation).
    virtual DiskMethod method() const = 0;
    virtual const FrameMapping& mapping() const = 0; ///< world → pixel mapping of the frames
    virtual const RenderTimes& times() const = 0;    ///< of the last render()
    /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
    virtual std::string glDescription() const = 0;
};

/// The automatic colour scale (render.max_speed = "auto"; the force scale of ColorBy::Force): the
/// 99th percentile of the values over the frames given, rounded up to 1, 2, 2.5 or 5 × 10^k; the
/// largest value when that is 0; 1 when every value is 0. Which frames: scaleWindowEnd().
class PARTICLES_API AutoScale {
public:
    /// One frame's values (speeds, forces), any order.
    void add(const std::vector<double>& values);
    /// One frame's speeds.
    void addSpeeds(const Snapshot& snapshot);
    double value() const;                     ///< the scale from the frames added so far
    int frames() const { return m_frames; }   ///< frames added

private:
    double m_p99 = 0.0, m_max = 0.0;
    int m_frames = 0;
};

/// The automatic scale's window, one rule wherever the frames come from (simulated on the fly or
/// read from a trajectory): the frames of the render — of the video, for a still — whose
/// simulated time lies in the first kAutoScaleFraction of its span, t ≤ t_first + (t_last −
/// t_first) · kAutoScaleFraction, and at least the first kAutoScaleMinFrames of them. So a
/// trajectory stored every 1000 steps and a render every 200 steps judge the same seconds of
/// the run. Returns how many of `times` (the frames' times, increasing) are in it.
inline constexpr double kAutoScaleFraction = 0.1;
inline constexpr std::size_t kAutoScaleMinFrames = 2; ///< see kAutoScaleFraction
PARTICLES_API std::size_t scaleWindowFrames(const std::vector<double>& times); ///< see kAutoScaleFraction
/// Smallest of 1, 2, 2.5, 5 × 10^k that is ≥ value (value > 0).
PARTICLES_API double niceCeil(double value);

/// The attractor's position at time t: linear between keyframes, held before the first and
/// after the last (as the engine moves it).
PARTICLES_API std::array<double, 2> attractorPosition(const AttractorSettings& attractor, double time);

// --- output --------------------------------------------------------------------------------

/// Writes `image` as an 8-bit RGB PNG (zlib `level` 0…9), through a temporary file in the same
/// folder renamed at the end: `path` is whole or absent. Throws IoError.
PARTICLES_API void writePng(const std::string& path, const Image& image, int level = 6);

/// Where frames go: PNG files or an ffmpeg pipe. Nothing appears under the final name before
/// finish(); abort() (and the destructor of an unfinished sink) removes what was written.
class PARTICLES_API FrameSink {
public:
    virtual ~FrameSink() = default;
    /// Queues a copy of the frame; the encoding runs on the sink's thread while the caller goes
    /// on. Throws IoError when an earlier frame failed (ffmpeg gone, disk full).
    virtual void write(const Image& frame) = 0;
    /// Waits for the queued frames, closes, moves the output to its final name. Throws IoError.
    virtual void finish() = 0;
    virtual void abort() noexcept = 0;              ///< stops and removes what was written
    virtual std::int64_t framesWritten() const = 0; ///< frames encoded so far
    /// Seconds write() spent waiting for the encoder (the encoder is the bottleneck when large).
    virtual double waitSeconds() const = 0;
};

/// An MP4 through ffmpeg (openVideo()).
struct VideoOptions {
    std::string path;                 ///< final file (.mp4)
    int width = 0;                    ///< even (yuv420p) (unit: px)
    int height = 0;                   ///< even (unit: px)
    double fps = 30.0;                ///< frames per second of the video
    int crf = 20;                     ///< x264 quality (lower is better, 18–28 sensible)
    std::string preset = "veryfast";  ///< x264 speed/size trade-off
    std::string ffmpeg = "ffmpeg";    ///< program, looked up on PATH unless it holds a '/'
};
/// Starts ffmpeg (raw RGBA on its stdin → H.264 yuv420p MP4 in a temporary file). Throws
/// ConfigError for an odd size, IoError when ffmpeg is not found or cannot start.
PARTICLES_API std::unique_ptr<FrameSink> openVideo(const VideoOptions& options);

/// PNG files DIR/frame_000000.png, … (created, with the folder, as frames come; each file
/// appears whole). `level` as writePng.
PARTICLES_API std::unique_ptr<FrameSink> openPngSequence(const std::string& directory, int level = 1);
/// The file name of frame `index` in a PNG sequence.
PARTICLES_API std::string pngSequenceName(std::int64_t index);

/// Full path of `program` found on PATH (or `program` itself when it holds a '/' and is
/// executable); empty when there is none.
PARTICLES_API std::string findProgram(const std::string& program);

// --- input ---------------------------------------------------------------------------------

/// Frames of an H5MD trajectory (`render --from`): /particles/all (or the first group) with
/// position [frames, N, 2] and its step and time, velocity when stored (else every disk is at
/// rest), radius [N] (required), box/edges; /parameters/scene when written by `particles run`.
/// HDF5 is read here, in particles::render, through particles::h5md's internal helpers.
class PARTICLES_API TrajectoryReader {
public:
    /// Throws IoError: missing file, not HDF5, not H5MD, or no radius.
    static std::unique_ptr<TrajectoryReader> open(const std::string& path);
    virtual ~TrajectoryReader() = default;

    virtual std::int64_t frameCount() const = 0;              ///< complete frames
    virtual std::int64_t step(std::int64_t frame) const = 0;  ///< the step of a frame
    virtual double time(std::int64_t frame) const = 0;        ///< its time (unit: s)
    virtual std::size_t particleCount() const = 0;            ///< disks per frame
    virtual bool hasVelocity() const = 0;                     ///< velocities are stored
    virtual const std::vector<double>& radius() const = 0;    ///< per disk (unit: m)
    virtual std::array<double, 2> box() const = 0;            ///< the world's size (unit: m)
    /// The resolved scene stored by `particles run` (empty when absent).
    virtual const std::string& sceneToml() const = 0;
    /// Reads frame `frame` (positions, velocities; observables left at zero). Throws IoError.
    virtual void read(std::int64_t frame, Snapshot& out) const = 0;
};

} // namespace particles
