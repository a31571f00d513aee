// The OSMesa renderer, read back pixel by pixel: colours at disk centres, disk size against the
// world-to-frame scale, y up and the aspect ratio kept, background and letterbox, the outline /
// grid / contact / attractor overlays, lines (walls, obstacles: their band, clipping, no change
// without them), colours by group, id and force, the legend (outside the world where a band has
// room, translucent over it otherwise, titled by what the colours show). Every case runs with
// both disk methods (point sprites and the binned full-screen pass), which must agree.
//
// Frames are small (≤ 320 × 240) and disks few, so the suite stays fast on two cores; most of
// the time is llvmpipe compiling each shader once per renderer.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "particles/render.hpp"
#include "particles/scene.hpp"
#include "render/legend.hpp"

namespace particles {
// Test names and messages print "points" / "binned" instead of the enum's bytes.
inline void PrintTo(DiskMethod method, std::ostream* os) { *os << toString(method); }
} // namespace particles

namespace particles::test {
namespace {

// The frame colours of the default map, heat (FramePalette), under short names.
const FramePalette& kHeatPalette = Colormap::byName("heat").palette();
const Rgba8 kBackgroundColour = kHeatPalette.background;
const Rgba8 kLetterboxColour = kHeatPalette.letterbox;
const Rgba8 kOutlineColour = kHeatPalette.outline;
const Rgba8 kLineColour = kHeatPalette.line;
const Rgba8 kGridColour = kHeatPalette.grid;
const Rgba8 kContactColour = kHeatPalette.contact;
const Rgba8 kAttractorColour = kHeatPalette.attractor;

struct Disk {
    double x, y, r;       ///< world units
    double vx = 0.0, vy = 0.0;
};

struct Frame {
    RenderSubject subject;
    Snapshot snapshot;
};

Frame makeFrame(std::array<double, 2> world, const std::vector<Disk>& disks, double time = 0.0) {
    Frame f;
    f.subject.world_size = world;
    f.snapshot.time = time;
    for (const auto& d : disks) {
        f.subject.radius.push_back(d.r);
        f.snapshot.position.insert(f.snapshot.position.end(), {d.x, d.y});
        f.snapshot.velocity.insert(f.snapshot.velocity.end(), {d.vx, d.vy});
    }
    return f;
}

RenderOptions options(int width, int height, DiskMethod method) {
    RenderOptions o;
    o.width = width;
    o.height = height;
    o.max_speed = 1.0;
    o.legend = false;
    o.method = method;
    return o;
}

Image renderOnce(const RenderOptions& o, const Frame& f, FrameMapping* mapping = nullptr) {
    auto renderer = FrameRenderer::create(o, f.subject);
    Image image;
    renderer->render(f.snapshot, image);
    if (mapping) *mapping = renderer->mapping();
    EXPECT_EQ(renderer->method(), o.method == DiskMethod::Auto ? renderer->method() : o.method);
    return image;
}

/// The pixel holding world point (x, y).
std::array<int, 2> pixelOf(const FrameMapping& m, double x, double y) {
    return {static_cast<int>(std::floor(m.pixelX(x))), static_cast<int>(std::floor(m.pixelY(y)))};
}

std::string str(Rgba8 c) {
    // Appended piece by piece: GCC 12 reports a false -Wrestrict for "literal" + std::string here.
    std::string out = "(";
    for (int v : {int(c.r), int(c.g), int(c.b)}) out += std::to_string(v) + ", ";
    return out += std::to_string(c.a) + ")";
}

#define EXPECT_PIXEL(image, x, y, colour) \
    EXPECT_EQ(str((image).at((x), (y))), str(colour)) << "at pixel (" << (x) << ", " << (y) << ")"

class Renderer : public ::testing::TestWithParam<DiskMethod> {};

INSTANTIATE_TEST_SUITE_P(Methods, Renderer, ::testing::Values(DiskMethod::Points, DiskMethod::Binned),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST_P(Renderer, CentresHaveTheColourOfTheirSpeed) {
    // 200 × 100 world units into 200 × 100 pixels: scale 1; radii 6 px.
    const std::vector<Disk> disks = {{20.0, 50.0, 6.0, 0.0, 0.0},   {50.0, 50.0, 6.0, 0.3, 0.4},  {80.0, 50.0, 6.0, 0.0, -0.9},
                                     {110.0, 50.0, 6.0, 1.0, 0.0}, {140.0, 50.0, 6.0, 2.0, 2.0}, {170.0, 50.0, 6.0, 0.05, 0.0}};
    for (const char* name : {"heat", "viridis"}) {
        RenderOptions o = options(200, 100, GetParam());
        o.colormap = name;
        FrameMapping m;
        const Image image = renderOnce(o, makeFrame({200.0, 100.0}, disks), &m);
        const Colormap& map = Colormap::byName(name);
        for (const auto& d : disks) {
            const auto p = pixelOf(m, d.x, d.y);
            EXPECT_PIXEL(image, p[0], p[1], map.at(std::hypot(d.vx, d.vy) / o.max_speed)) << name;
        }
        // Far from every disk: the background; faster than max_speed: the top colour.
        EXPECT_PIXEL(image, 100, 10, map.palette().background);
        EXPECT_PIXEL(image, 100, 90, map.palette().background);
        EXPECT_PIXEL(image, 140, 50, map.at(1.0));
    }
}

TEST_P(Renderer, DiskSizeInPixelsFollowsTheWorldToFrameScale) {
    // World 100 × 50 into 200 × 100: scale 2, a disk of radius 5 is 10 px; its centre (50, 25) is
    // pixel corner (100, 50), so pixel (100 + k, 50) has its centre at distance k + 0.5.
    FrameMapping m;
    const Image image = renderOnce(options(200, 100, GetParam()), makeFrame({100.0, 50.0}, {{50.0, 25.0, 5.0, 0.5, 0.0}}), &m);
    ASSERT_DOUBLE_EQ(m.scale, 2.0);
    const Rgba8 disk = Colormap::byName("heat").at(0.5);
    for (int k : {0, 5, 9}) {
        EXPECT_PIXEL(image, 100 + k, 50, disk);
        EXPECT_PIXEL(image, 99 - k, 50, disk);
        EXPECT_PIXEL(image, 100, 50 + k, disk);
        EXPECT_PIXEL(image, 100, 49 - k, disk);
    }
    for (int k : {10, 12}) {
        EXPECT_PIXEL(image, 100 + k, 50, kBackgroundColour);
        EXPECT_PIXEL(image, 99 - k, 50, kBackgroundColour);
        EXPECT_PIXEL(image, 100, 50 + k, kBackgroundColour);
        EXPECT_PIXEL(image, 100, 49 - k, kBackgroundColour);
    }
    // The diagonal: pixel (106, 56) has its centre 6.5·√2 = 9.19 px away (inside), (107, 57) 10.6 (outside).
    EXPECT_PIXEL(image, 106, 56, disk);
    EXPECT_PIXEL(image, 107, 57, kBackgroundColour);
    int covered = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) covered += image.at(x, y) == disk;
    EXPECT_NEAR(covered, M_PI * 100.0, 0.05 * M_PI * 100.0);
}

TEST_P(Renderer, YIsUpAndTheAspectRatioIsKept) {
    // A 100 × 50 world in a square 200 × 200 frame: scale 2, letterboxed above and below.
    const std::vector<Disk> disks = {{3.0, 47.0, 2.0, 0.2, 0.0}, {97.0, 3.0, 2.0, 0.8, 0.0}};
    FrameMapping m;
    const Image image = renderOnce(options(200, 200, GetParam()), makeFrame({100.0, 50.0}, disks), &m);
    EXPECT_EQ(m.y0, 50);
    EXPECT_EQ(m.y1, 150);
    EXPECT_EQ(m.x0, 0);
    EXPECT_EQ(m.x1, 200);
    const Colormap& heat = Colormap::byName("heat");
    // The top-left world corner is at the top left of the picture, the bottom right at the bottom right.
    EXPECT_PIXEL(image, 6, 56, heat.at(0.2));
    EXPECT_PIXEL(image, 194, 144, heat.at(0.8));
    EXPECT_PIXEL(image, 6, 144, kBackgroundColour);
    EXPECT_PIXEL(image, 194, 56, kBackgroundColour);
    // Letterbox outside the world, background inside.
    for (int y : {0, 49, 150, 199}) EXPECT_PIXEL(image, 100, y, kLetterboxColour);
    for (int y : {50, 100, 149}) EXPECT_PIXEL(image, 100, y, kBackgroundColour);

    // A tall world in a wide frame: letterbox columns left and right.
    FrameMapping tall;
    const Image side = renderOnce(options(200, 100, GetParam()), makeFrame({50.0, 100.0}, {{25.0, 50.0, 1.0}}), &tall);
    EXPECT_EQ(tall.x0, 75);
    EXPECT_EQ(tall.x1, 125);
    EXPECT_PIXEL(side, 10, 50, kLetterboxColour);
    EXPECT_PIXEL(side, 190, 50, kLetterboxColour);
    EXPECT_PIXEL(side, 80, 10, kBackgroundColour);
}

TEST_P(Renderer, OutlinesMarkTheRim) {
    RenderOptions o = options(200, 100, GetParam());
    o.outlines = true;
    const Image image = renderOnce(o, makeFrame({100.0, 50.0}, {{50.0, 25.0, 5.0, 0.5, 0.0}}));
    const Rgba8 disk = Colormap::byName("heat").at(0.5);
    // Radius 10 px, rim 1 px: centres at distance 9.5 are on the rim, 7.5 inside, 10.5 outside.
    EXPECT_PIXEL(image, 100, 50, disk);
    EXPECT_PIXEL(image, 107, 50, disk);
    EXPECT_PIXEL(image, 109, 50, kOutlineColour);
    EXPECT_PIXEL(image, 90, 50, kOutlineColour);
    EXPECT_PIXEL(image, 100, 59, kOutlineColour);
    EXPECT_PIXEL(image, 100, 40, kOutlineColour);
    EXPECT_PIXEL(image, 110, 50, kBackgroundColour);
}

TEST_P(Renderer, GridLinesFallOnTheEngineCells) {
    RenderOptions o = options(240, 120, GetParam());
    o.grid = true;
    // Radii 2.5 → cells of 5 world units; a 60 × 30 world has 12 × 6 of them; scale 4 px.
    const Frame f = makeFrame({60.0, 30.0}, {{12.5, 12.5, 2.5}, {47.5, 22.5, 2.5}});
    const GridGeometry g = GridGeometry::ofEngine(f.subject.world_size, f.subject.radius);
    ASSERT_EQ(g.cells_x, 12);
    ASSERT_EQ(g.cells_y, 6);
    FrameMapping m;
    const Image image = renderOnce(o, f, &m);
    for (int i = 1; i < g.cells_x; ++i) {
        const int column = static_cast<int>(std::floor(m.pixelX(i * g.cell_x)));
        EXPECT_PIXEL(image, column, 2, kGridColour) << "vertical line " << i;
        EXPECT_PIXEL(image, column + 2, 2, kBackgroundColour) << "between lines " << i;
    }
    for (int j = 1; j < g.cells_y; ++j) {
        const int row = static_cast<int>(std::floor(m.pixelY(j * g.cell_y)));
        EXPECT_PIXEL(image, 2, row, kGridColour) << "horizontal line " << j;
        EXPECT_PIXEL(image, 2, row + 2, kBackgroundColour);
    }
}

TEST_P(Renderer, ContactLinesJoinTouchingCentresOnly) {
    RenderOptions o = options(200, 100, GetParam());
    o.contacts = true;
    // Scale 2. Centres on pixel centres (x.5 px): world x = 0.25 + k/2, y = 24.75 → row 50.
    // Pair A touches (distance 9.5 < 5 + 5); pair B does not (distance 12 > 5 + 5).
    const double y = 24.75;
    const std::vector<Disk> disks = {{20.25, y, 5.0}, {29.75, y, 5.0}, {60.25, y, 5.0}, {72.25, y, 5.0}};
    FrameMapping m;
    const Image image = renderOnce(o, makeFrame({100.0, 50.0}, disks), &m);
    const Rgba8 rest = Colormap::byName("heat").at(0.0);
    // Along pair A's line, centre to centre: the contact colour (it is drawn over the disks).
    for (double x : {22.0, 25.0, 28.0}) {
        const auto p = pixelOf(m, x, y);
        EXPECT_PIXEL(image, p[0], p[1], kContactColour);
    }
    // Pair B: disk colour at the centres, background in the gap.
    EXPECT_PIXEL(image, pixelOf(m, 62.0, y)[0], 50, rest);
    EXPECT_PIXEL(image, pixelOf(m, 66.25, y)[0], 50, kBackgroundColour);
    // Off the line, pair A's disks keep their colour.
    EXPECT_PIXEL(image, pixelOf(m, 22.0, y)[0], 46, rest);
}

TEST_P(Renderer, AttractorCircleFollowsItsPath) {
    Frame f = makeFrame({100.0, 50.0}, {{10.0, 10.0, 1.0}}, 1.0);
    f.subject.attractor.enabled = true;
    f.subject.attractor.radius = 10.0;
    f.subject.attractor.path = {{0.0, 20.0, 25.0}, {2.0, 80.0, 25.0}}; // at t = 1: (50, 25)
    FrameMapping m;
    const Image image = renderOnce(options(200, 100, GetParam()), f, &m);
    auto near = [&](double px, double py) {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (image.at(static_cast<int>(px) + dx, static_cast<int>(py) + dy) == kAttractorColour) return true;
        return false;
    };
    // Centre pixel (100, 50) ± the radius of 20 px.
    EXPECT_PIXEL(image, 100, 50, kAttractorColour);
    EXPECT_TRUE(near(120.0, 50.0));
    EXPECT_TRUE(near(80.0, 50.0));
    EXPECT_TRUE(near(100.0, 30.0));
    EXPECT_TRUE(near(100.0, 70.0));
    EXPECT_PIXEL(image, 110, 40, kBackgroundColour); // inside the circle, off the cross
    EXPECT_FALSE(near(40.0, 50.0));                  // where it was at t = 0
}

// --- RenderSubject::lines: walls and obstacles --------------------------------------------

/// Distance from pixel (x, y)'s centre to the segment a–b (pixel coordinates), and where along
/// it the nearest point lies (u in [0, 1] between the ends).
struct SegmentDistance {
    double distance, u;
};
SegmentDistance segmentDistance(int x, int y, double ax, double ay, double bx, double by) {
    const double px = x + 0.5 - ax, py = y + 0.5 - ay, dx = bx - ax, dy = by - ay;
    const double u = (px * dx + py * dy) / (dx * dx + dy * dy);
    const double c = std::clamp(u, 0.0, 1.0);
    return {std::hypot(px - c * dx, py - c * dy), u};
}

TEST_P(Renderer, ALineCoversItsBandOverTheDisks) {
    // Scale 2; the line (10, 10)–(90, 40) is pixels (20, 80)–(180, 20), 4 px wide, and runs
    // through the disk's centre (50, 25).
    RenderOptions o = options(200, 100, GetParam());
    o.line_width = 4.0;
    Frame f = makeFrame({100.0, 50.0}, {{50.0, 25.0, 5.0, 0.5, 0.0}});
    const Image plain = renderOnce(o, f);
    f.subject.lines = {{10.0, 10.0, 90.0, 40.0}};
    FrameMapping m;
    const Image image = renderOnce(o, f, &m);
    const double ax = m.pixelX(10.0), ay = m.pixelY(10.0), bx = m.pixelX(90.0), by = m.pixelY(40.0);
    ASSERT_DOUBLE_EQ(ax, 20.0);
    ASSERT_DOUBLE_EQ(by, 20.0);
    const double h = 2.0;
    int on = 0, off = 0, bad = 0;
    std::string first;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const auto [d, u] = segmentDistance(x, y, ax, ay, bx, by);
            // Well inside the band: the line; beyond it and its square ends: the frame without it.
            std::optional<Rgba8> want;
            if (d <= h - 0.25 && u >= 0.0 && u <= 1.0) {
                want = kLineColour;
                ++on;
            } else if (d >= h * std::sqrt(2.0) + 0.25) {
                want = plain.at(x, y);
                ++off;
            }
            if (want && !(image.at(x, y) == *want)) {
                if (bad++ == 0) first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is " + str(image.at(x, y)) +
                                        ", expected " + str(*want);
            }
        }
    }
    EXPECT_EQ(bad, 0) << first;
    EXPECT_GT(on, 400);  // about 4 × 180 pixels
    EXPECT_GT(off, 15000);
    // Drawn over the disk: its centre is on the line; beside the line, the disk's colour.
    EXPECT_PIXEL(image, 100, 50, kLineColour);
    EXPECT_PIXEL(image, 100, 58, Colormap::byName("heat").at(0.5));
    EXPECT_PIXEL(image, 100, 10, kBackgroundColour);
}

TEST_P(Renderer, WallsLineTheWorldFromInside) {
    // A 100 × 50 world in a 200 × 200 frame: scale 2, world rows 50…149, letterbox above and below.
    Scene scene;
    scene.world_size = {100.0, 50.0};
    scene.walls.enabled = true;
    RenderOptions o = options(200, 200, GetParam());
    o.line_width = 2.0;
    Frame f = makeFrame(scene.world_size, {{50.0, 25.0, 3.0}});
    f.subject.lines = wallLines(scene);
    const Image image = renderOnce(o, f);
    for (int y : {50, 51, 100, 148, 149}) {
        EXPECT_PIXEL(image, 0, y, kLineColour);   // left
        EXPECT_PIXEL(image, 1, y, kLineColour);
        EXPECT_PIXEL(image, 198, y, kLineColour); // right
        EXPECT_PIXEL(image, 199, y, kLineColour);
    }
    for (int x : {0, 2, 100, 197, 199}) {
        EXPECT_PIXEL(image, x, 50, kLineColour);  // top
        EXPECT_PIXEL(image, x, 51, kLineColour);
        EXPECT_PIXEL(image, x, 148, kLineColour); // bottom
        EXPECT_PIXEL(image, x, 149, kLineColour);
        EXPECT_PIXEL(image, x, 49, kLetterboxColour); // nothing outside the world
        EXPECT_PIXEL(image, x, 150, kLetterboxColour);
    }
    for (int y : {55, 100, 145}) {
        EXPECT_PIXEL(image, 2, y, kBackgroundColour);
        EXPECT_PIXEL(image, 197, y, kBackgroundColour);
    }
    for (int x : {5, 60, 195}) {
        EXPECT_PIXEL(image, x, 52, kBackgroundColour);
        EXPECT_PIXEL(image, x, 147, kBackgroundColour);
    }

    // Left and top only, automatic width (1 px at 200 × 200).
    scene.walls.sides = {true, false, false, true};
    f.subject.lines = wallLines(scene);
    o.line_width = 0.0;
    const Image two = renderOnce(o, f);
    EXPECT_PIXEL(two, 0, 100, kLineColour);
    EXPECT_PIXEL(two, 1, 100, kBackgroundColour);
    EXPECT_PIXEL(two, 100, 50, kLineColour);
    EXPECT_PIXEL(two, 100, 51, kBackgroundColour);
    EXPECT_PIXEL(two, 199, 100, kBackgroundColour);
    EXPECT_PIXEL(two, 100, 149, kBackgroundColour);
}

TEST_P(Renderer, LinesAreClippedToTheWorld) {
    // Letterbox above and below (100 × 50 world in 200 × 200): a vertical line through the world.
    RenderOptions o = options(200, 200, GetParam());
    o.line_width = 2.0;
    Frame f = makeFrame({100.0, 50.0}, {});
    f.subject.lines = {{50.0, -20.0, 50.0, 70.0}}; // pixel column 100, band columns 99 and 100
    const Image image = renderOnce(o, f);
    for (int y : {50, 100, 149}) {
        EXPECT_PIXEL(image, 99, y, kLineColour);
        EXPECT_PIXEL(image, 100, y, kLineColour);
        EXPECT_PIXEL(image, 101, y, kBackgroundColour);
    }
    for (int y : {0, 10, 49, 150, 190, 199}) EXPECT_PIXEL(image, 100, y, kLetterboxColour);

    // Letterbox left and right (50 × 100 world in 200 × 100: columns 75…124), a slanted line.
    Frame tall = makeFrame({50.0, 100.0}, {});
    tall.subject.lines = {{-100.0, 40.0, 200.0, 60.0}};
    const Image side = renderOnce(options(200, 100, GetParam()), tall);
    int lit = 0;
    for (int y = 0; y < side.height; ++y) {
        for (int x = 0; x < side.width; ++x) {
            const bool world = x >= 75 && x < 125;
            if (!world) {
                EXPECT_PIXEL(side, x, y, kLetterboxColour);
            }
            lit += world && side.at(x, y) == kLineColour;
        }
    }
    EXPECT_GE(lit, 50); // every world column crossed, 1 px wide (automatic at 200 × 100)
}

TEST_P(Renderer, WithoutLinesTheFrameIsUnchanged) {
    // Disks and every overlay; lines that miss the world must leave the frame bit for bit as
    // with none at all (no triangles, nothing drawn).
    RenderOptions o = options(160, 120, GetParam());
    o.grid = true;
    o.outlines = true;
    o.contacts = true;
    Frame f = makeFrame({80.0, 40.0}, {{20.0, 20.0, 4.0, 0.3, 0.0}, {27.5, 20.0, 4.0, 0.0, 0.2}, {60.0, 10.0, 2.0, 0.9, 0.0}});
    f.subject.attractor.enabled = true;
    f.subject.attractor.path = {{0.0, 40.0, 20.0}};
    f.subject.attractor.radius = 8.0;
    const Image none = renderOnce(o, f);
    f.subject.lines = {{90.0, 0.0, 120.0, 40.0}, {-10.0, -5.0, -1.0, -30.0}, {0.0, 41.0, 80.0, 45.0}};
    const Image missed = renderOnce(o, f);
    EXPECT_TRUE(none.rgba == missed.rgba) << "lines outside the world changed the frame";
    // And a line in the world changes it (the test can tell).
    f.subject.lines = {{0.0, 39.0, 80.0, 39.0}};
    const Image drawn = renderOnce(o, f);
    EXPECT_FALSE(none.rgba == drawn.rgba);
}

TEST_P(Renderer, DisksTooLargeForASpriteAreStillRound) {
    // Radius 150 px: above llvmpipe's largest point sprite (255 px), so drawn as a quad; a
    // crowd of small disks beside it keeps the binned cells small.
    std::vector<Disk> disks = {{160.0, 120.0, 150.0, 0.5, 0.0}};
    for (int k = 0; k < 20; ++k) disks.push_back({2.0 + k, 2.0, 0.3, 0.0, 0.0});
    const Image image = renderOnce(options(320, 240, GetParam()), makeFrame({320.0, 240.0}, disks));
    const Rgba8 big = Colormap::byName("heat").at(0.5);
    EXPECT_PIXEL(image, 160, 120, big);
    EXPECT_PIXEL(image, 160 + 149, 120, big);
    EXPECT_PIXEL(image, 160 - 150, 120, big);
    EXPECT_PIXEL(image, 160 + 106, 120 - 106, big);  // 149.9 px away: inside
    EXPECT_PIXEL(image, 160 + 107, 120 - 107, kBackgroundColour); // 151.3 px: outside
}

TEST_P(Renderer, SubPixelDisksStayVisible) {
    // 0.1 px radius: drawn with kMinDiskRadiusPx, so the pixel holding the centre is lit.
    const std::vector<Disk> disks = {{10.3, 10.8, 0.1, 0.5, 0.0}, {30.9, 20.1, 0.1, 0.5, 0.0}};
    FrameMapping m;
    const Image image = renderOnce(options(64, 32, GetParam()), makeFrame({64.0, 32.0}, disks), &m);
    for (const auto& d : disks) {
        const auto p = pixelOf(m, d.x, d.y);
        EXPECT_PIXEL(image, p[0], p[1], Colormap::byName("heat").at(0.5));
    }
}

// Issue 14, item 9: colours by group, id or force, each the map's colour at the disk's fraction.
TEST_P(Renderer, ColoursByGroupIdAndForce) {
    const std::vector<Disk> disks = {{20.0, 50.0, 6.0, 0.0, 0.0},  {50.0, 50.0, 6.0, 0.3, 0.4}, {80.0, 50.0, 6.0, 0.0, -0.9},
                                     {110.0, 50.0, 6.0, 1.0, 0.0}, {140.0, 50.0, 6.0, 2.0, 2.0}};
    Frame f = makeFrame({200.0, 100.0}, disks);
    f.subject.group = {0, 0, 1, 2, 2};
    const std::vector<double> force = {0.0, 12.5, 25.0, 50.0, 80.0};
    const Colormap& heat = Colormap::byName("heat");
    for (ColorBy by : {ColorBy::Group, ColorBy::Id, ColorBy::Force}) {
        SCOPED_TRACE(toString(by));
        RenderOptions o = options(200, 100, GetParam());
        o.color_by = by;
        o.max_force = 50.0;
        auto renderer = FrameRenderer::create(o, f.subject);
        Image image;
        renderer->render(f.snapshot, image, force);
        for (std::size_t i = 0; i < disks.size(); ++i) {
            const double fraction = by == ColorBy::Group ? f.subject.group[i] / 2.0
                                    : by == ColorBy::Id  ? static_cast<double>(i) / 4.0
                                                         : force[i] / 50.0; // the last clamps to 1
            const auto p = pixelOf(renderer->mapping(), disks[i].x, disks[i].y);
            EXPECT_PIXEL(image, p[0], p[1], heat.at(fraction)) << "disk " << i;
        }
    }
    RenderOptions o = options(200, 100, GetParam());
    o.color_by = ColorBy::Force;
    auto renderer = FrameRenderer::create(o, f.subject);
    Image image;
    EXPECT_THROW(renderer->render(f.snapshot, image), ConfigError); // no forces given
    o.color_by = ColorBy::Group;
    f.subject.group.pop_back();
    EXPECT_THROW(FrameRenderer::create(o, f.subject), ConfigError); // a group missing
}

/// A world filled with disks (a square lattice whose disks touch), each at its own speed, so that
/// nearly every pixel of the world belongs to some disk.
Frame filledWorld(std::array<double, 2> world, double radius) {
    std::vector<Disk> disks;
    const int nx = static_cast<int>(world[0] / (2 * radius)), ny = static_cast<int>(world[1] / (2 * radius));
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            disks.push_back({radius * (2 * i + 1), radius * (2 * j + 1), radius * 1.05, 0.01 * ((i * 7 + j * 3) % 100), 0.0});
    return makeFrame(world, disks, 4.3);
}

// Issue 14, item 8: at the default frame size (1280 × 720) the legend stays out of the world —
// the default scene's 300 × 200, a world that fills the frame's width, and a tall one: not one
// pixel of the world differs from the frame drawn without a legend.
TEST(RendererLegend, NoDiskPixelIsHiddenAtDefaultSizes) {
    const Scene def = loadScene(std::string(PARTICLES_SOURCE_DIR) + "/apps/scenes/default.toml");
    const RenderSettings size = def.render;
    for (const std::array<double, 2> world : {def.world_size, std::array<double, 2>{400.0, 200.0},
                                              std::array<double, 2>{100.0, 200.0}}) {
        SCOPED_TRACE(std::to_string(world[0]) + " x " + std::to_string(world[1]));
        const Frame f = filledWorld(world, 1.5);
        for (ColorBy by : {ColorBy::Speed, ColorBy::Id}) {
            RenderOptions o = options(size.width, size.height, DiskMethod::Auto);
            o.color_by = by;
            o.max_speed = 20.0;
            const Image bare = renderOnce(o, f);
            o.legend = true;
            FrameMapping m;
            const Image with = renderOnce(o, f, &m);
            int hidden = 0, outside = 0;
            for (int y = 0; y < with.height; ++y)
                for (int x = 0; x < with.width; ++x) {
                    const bool changed = !(with.at(x, y) == bare.at(x, y));
                    const bool world_pixel = x >= m.x0 && x < m.x1 && y >= m.y0 && y < m.y1;
                    hidden += changed && world_pixel;
                    outside += changed && !world_pixel;
                }
            EXPECT_EQ(hidden, 0) << toString(by) << ": legend pixels over the world";
            EXPECT_GT(outside, 500) << toString(by) << ": the legend is drawn (in the letterbox)";
        }
    }
}

// Where no band has room (a 16:9 world in a 16:9 frame) the legend goes over the world on a
// translucent panel: the disks under it are dimmed to 30 %, not covered.
TEST(RendererLegend, OverTheWorldOnATranslucentPanel) {
    const Frame f = filledWorld({160.0, 90.0}, 1.5);
    RenderOptions o = options(640, 360, DiskMethod::Points);
    const Image bare = renderOnce(o, f);
    o.legend = true;
    o.max_speed = 1.0;
    const Image with = renderOnce(o, f);
    const detail::LegendLayout layout = detail::layoutLegend(FrameMapping::fit({160.0, 90.0}, 640, 360),
                                                             detail::legendContent(o, f.subject.radius.size(), 0));
    ASSERT_TRUE(layout.scale.over_world);
    // The panel's first row is padding: every pixel there is the disk (or background) dimmed.
    int dimmed = 0;
    for (const auto* b : {&layout.scale, &layout.time})
        for (int x = b->x0; x < b->x1; ++x) {
            const Rgba8 c = bare.at(x, b->y0), d = with.at(x, b->y0);
            EXPECT_EQ(str(d), str(Rgba8{static_cast<std::uint8_t>(c.r * 3 / 10), static_cast<std::uint8_t>(c.g * 3 / 10),
                                        static_cast<std::uint8_t>(c.b * 3 / 10), 255}))
                << "at pixel (" << x << ", " << b->y0 << ")";
            dimmed += !(c == kBackgroundColour);
        }
    EXPECT_GT(dimmed, 20) << "disks under the panel";
}

// Issue 14, item 9: the legend is titled by what the colours show.
TEST(RendererLegend, TitledByColorBy) {
    const Frame f = filledWorld({300.0, 200.0}, 1.5);
    std::vector<std::string> titles;
    for (ColorBy by : {ColorBy::Speed, ColorBy::Group, ColorBy::Id, ColorBy::Force}) {
        SCOPED_TRACE(toString(by));
        RenderOptions o = options(640, 360, DiskMethod::Points);
        o.legend = true;
        o.color_by = by;
        Frame g = f;
        g.subject.group.assign(g.subject.radius.size(), 0);
        const std::vector<double> force(g.subject.radius.size(), 1.0);
        auto renderer = FrameRenderer::create(o, g.subject);
        Image with;
        renderer->render(g.snapshot, with, force);
        const detail::LegendContent content = detail::legendContent(o, g.subject.radius.size(), 1);
        ASSERT_EQ(content.title, toString(by));
        const detail::LegendLayout layout = detail::layoutLegend(renderer->mapping(), content);
        // The title's pixels, drawn alone into a blank image at the place the legend puts it.
        Image title;
        title.resize(with.width, with.height);
        const int fs = layout.scale.scale;
        detail::drawText(title, layout.scale.x0 + 3 * fs, layout.scale.y0 + 3 * fs, content.title, fs,
                         detail::kLegendTextColour);
        int lit = 0, wrong = 0;
        std::string pattern;
        for (int y = 0; y < title.height; ++y)
            for (int x = 0; x < title.width; ++x)
                if (title.at(x, y) == detail::kLegendTextColour) {
                    ++lit;
                    wrong += !(with.at(x, y) == detail::kLegendTextColour);
                    pattern += std::to_string(x) + "," + std::to_string(y) + ";";
                }
        EXPECT_GT(lit, 20);
        EXPECT_EQ(wrong, 0);
        titles.push_back(pattern);
    }
    std::sort(titles.begin(), titles.end());
    EXPECT_EQ(std::unique(titles.begin(), titles.end()), titles.end()) << "two titles look the same";
}

TEST(RendererMethods, PointsAndBinnedDrawTheSameFrame) {
    // A jittered lattice of disks of several sizes, none overlapping, at several speeds.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.6, 0.6), speed(0.0, 1.2), size(1.0, 2.2);
    std::vector<Disk> disks;
    for (int j = 0; j < 12; ++j)
        for (int i = 0; i < 25; ++i) disks.push_back({3.0 + 6.0 * i + jitter(rng), 3.0 + 6.0 * j + jitter(rng), size(rng), speed(rng), 0.0});
    const Frame f = makeFrame({150.0, 72.0}, disks);
    RenderOptions o = options(300, 144, DiskMethod::Points);
    o.outlines = true;
    const Image points = renderOnce(o, f);
    o.method = DiskMethod::Binned;
    const Image binned = renderOnce(o, f);
    int differ = 0;
    for (int y = 0; y < points.height; ++y)
        for (int x = 0; x < points.width; ++x) differ += !(points.at(x, y) == binned.at(x, y));
    // Only pixel centres within rounding of a disk's edge may go either way.
    EXPECT_LE(differ, points.width * points.height / 1000) << differ << " pixels differ";
}

TEST(RendererMethods, AutoPicksBinnedForDenseFrames) {
    std::vector<Disk> few(10, Disk{5.0, 5.0, 1.0}), many(5000, Disk{5.0, 5.0, 0.1});
    auto method = [](const std::vector<Disk>& disks) {
        return FrameRenderer::create(options(200, 100, DiskMethod::Auto), makeFrame({100.0, 50.0}, disks).subject)->method();
    };
    EXPECT_EQ(method(few), DiskMethod::Points);
    EXPECT_EQ(method(many), DiskMethod::Binned);
}

TEST(RendererLegend, ColourBarAndTimeAreDrawn) {
    RenderOptions o = options(320, 240, DiskMethod::Points);
    o.legend = true;
    o.max_speed = 5.0;
    const Image image = renderOnce(o, makeFrame({320.0, 240.0}, {{160.0, 120.0, 10.0, 2.5, 0.0}}, 1.5));
    const Colormap& heat = Colormap::byName("heat");
    bool top = false, bottom = false, text_right = false, text_left = false;
    for (int y = 0; y < image.height / 2; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const Rgba8 c = image.at(x, y);
            if (x > image.width / 2) {
                top = top || c == heat.at(1.0);
                bottom = bottom || c == heat.at(0.0);
                text_right = text_right || c == Rgba8{235, 235, 235, 255};
            } else {
                text_left = text_left || c == Rgba8{235, 235, 235, 255};
            }
        }
    }
    EXPECT_TRUE(top) << "the colour bar's top colour";
    EXPECT_TRUE(bottom) << "the colour bar's bottom colour";
    EXPECT_TRUE(text_right) << "tick labels";
    EXPECT_TRUE(text_left) << "the time";
    // The disk in the middle is untouched.
    EXPECT_PIXEL(image, 160, 120, heat.at(0.5));
}

TEST(RendererErrors, BadRequestsAreConfigErrors) {
    const Frame f = makeFrame({10.0, 10.0}, {{5.0, 5.0, 1.0}});
    RenderOptions o = options(0, 10, DiskMethod::Points);
    EXPECT_THROW(FrameRenderer::create(o, f.subject), ConfigError);
    o = options(10, 10, DiskMethod::Points);
    o.max_speed = 0.0;
    EXPECT_THROW(FrameRenderer::create(o, f.subject), ConfigError);
    o.max_speed = 1.0;
    o.colormap = "jet";
    EXPECT_THROW(FrameRenderer::create(o, f.subject), ConfigError);
    o.colormap = "heat";
    o.line_width = 0.5;
    EXPECT_THROW(FrameRenderer::create(o, f.subject), ConfigError);
    o.line_width = 0.0;
    Frame nan = f;
    nan.subject.lines = {{0.0, 0.0, std::nan(""), 1.0}};
    EXPECT_THROW(FrameRenderer::create(o, nan.subject), ConfigError);
    auto renderer = FrameRenderer::create(o, f.subject);
    Snapshot wrong = f.snapshot;
    wrong.position.push_back(1.0);
    wrong.position.push_back(1.0);
    Image image;
    EXPECT_THROW(renderer->render(wrong, image), ConfigError);
}

TEST(RendererErrors, SeveralRenderersLiveSideBySide) {
    const Frame a = makeFrame({10.0, 10.0}, {{5.0, 5.0, 3.0, 0.0, 0.0}});
    const Frame b = makeFrame({10.0, 10.0}, {{5.0, 5.0, 3.0, 1.0, 0.0}});
    auto ra = FrameRenderer::create(options(20, 20, DiskMethod::Points), a.subject);
    auto rb = FrameRenderer::create(options(40, 40, DiskMethod::Binned), b.subject);
    Image ia, ib;
    ra->render(a.snapshot, ia);
    rb->render(b.snapshot, ib);
    ra->render(a.snapshot, ia);
    EXPECT_PIXEL(ia, 10, 10, Colormap::byName("heat").at(0.0));
    EXPECT_PIXEL(ib, 20, 20, Colormap::byName("heat").at(1.0));
    EXPECT_EQ(ia.width, 20);
    EXPECT_EQ(ib.width, 40);
}

} // namespace
} // namespace particles::test
