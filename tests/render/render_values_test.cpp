// The plain values of the renderer: colour maps, the world-to-frame mapping, the engine's grid
// geometry, the automatic scale and its window, color_by and each disk's group, the frame palettes'
// contrast, the legend's layout, the attractor's path, the walls as lines and the lines'
// triangles, the disk layouts (binning, tile order, contact pairs) against brute force. No GL here.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>

#include "particles/errors.hpp"
#include "particles/particles.hpp"
#include "particles/render.hpp"
#include "render/disk_layout.hpp"
#include "render/legend.hpp"
#include "render/line_layout.hpp"

namespace particles::test {
namespace {

TEST(Colormap, HeatIsBlueGreenYellowRed) {
    const Colormap& heat = Colormap::byName("heat");
    EXPECT_EQ(heat.at(0.0), (Rgba8{0, 0, 255, 255}));
    EXPECT_EQ(heat.at(1.0 / 3.0), (Rgba8{0, 255, 0, 255}));
    EXPECT_EQ(heat.at(2.0 / 3.0), (Rgba8{255, 255, 0, 255}));
    EXPECT_EQ(heat.at(1.0), (Rgba8{255, 0, 0, 255}));
    // Half way between blue and green.
    const Rgba8 mid = heat.at(1.0 / 6.0);
    EXPECT_NEAR(mid.g, 128, 1);
    EXPECT_NEAR(mid.b, 128, 1);
    EXPECT_EQ(mid.r, 0);
    // Clamped, and NaN is the bottom.
    EXPECT_EQ(heat.at(-3.0), heat.at(0.0));
    EXPECT_EQ(heat.at(42.0), heat.at(1.0));
    EXPECT_EQ(heat.at(std::nan("")), heat.at(0.0));
    EXPECT_EQ(heat.forSpeed(5.0, 10.0), heat.at(0.5));
}

TEST(Colormap, ViridisMatchesMatplotlib) {
    const Colormap& viridis = Colormap::byName("viridis");
    // matplotlib's table at 0, 128/255 and 1, in 8 bits.
    EXPECT_EQ(viridis.at(0.0), (Rgba8{68, 1, 84, 255}));
    EXPECT_EQ(viridis.at(1.0), (Rgba8{253, 231, 37, 255}));
    const Rgba8 mid = viridis.at(128.0 / 255.0);
    EXPECT_NEAR(mid.r, 33, 1);
    EXPECT_NEAR(mid.g, 145, 1);
    EXPECT_NEAR(mid.b, 140, 1);
    // Perceptually ordered: luminance rises monotonically along the map.
    double last = -1.0;
    for (int i = 0; i <= 100; ++i) {
        const Rgba8 c = viridis.at(i / 100.0);
        const double luma = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
        EXPECT_GE(luma, last - 0.5) << "at " << i / 100.0;
        last = luma;
    }
}

TEST(Colormap, UnknownNameIsAConfigError) {
    EXPECT_THROW(Colormap::byName("jet"), ConfigError);
    EXPECT_EQ(Colormap::names(), (std::vector<std::string>{"heat", "viridis"}));
}

TEST(FrameMapping, KeepsTheAspectRatioAndCentres) {
    const FrameMapping wide = FrameMapping::fit({300.0, 200.0}, 1280, 720);
    EXPECT_DOUBLE_EQ(wide.scale, 3.6);
    EXPECT_EQ(wide.x0, 100);
    EXPECT_EQ(wide.x1, 1180);
    EXPECT_EQ(wide.y0, 0);
    EXPECT_EQ(wide.y1, 720);
    // y up: the world's top edge is row 0, its bottom the last row.
    EXPECT_DOUBLE_EQ(wide.pixelY(200.0), 0.0);
    EXPECT_DOUBLE_EQ(wide.pixelY(0.0), 720.0);
    EXPECT_DOUBLE_EQ(wide.pixelX(0.0), 100.0);
    EXPECT_DOUBLE_EQ(wide.pixelX(300.0), 1180.0);
    EXPECT_THROW(FrameMapping::fit({0.0, 1.0}, 10, 10), ConfigError);
}

TEST(GridGeometry, MatchesTheEngine) {
    const Scene scene = parseScene(R"(
[world]
size = [97.0, 61.0]
[time]
dt = 1e-4
steps = 0
[[particles]]
count = 300
radius = [0.4, 1.3]
spawn = "random"
seed = 3
[contacts]
stiffness = 1e4
)", "grid.toml");
    auto executor = makeExecutor("serial", 1);
    auto sim = Simulation::create(scene, *executor, SimulationOptions{});
    const auto engine = sim->gridInfo();
    const auto radius = sim->constants().radius;
    const GridGeometry g =
        GridGeometry::ofEngine(scene.world_size, radius, gridCellRange(scene, *std::max_element(radius.begin(), radius.end())));
    EXPECT_EQ(g.cells_x, engine.cells_x);
    EXPECT_EQ(g.cells_y, engine.cells_y);
    EXPECT_NEAR(std::min(g.cell_x, g.cell_y), engine.cell_size, 1e-12);
}

TEST(AutoScale, NinetyNinthPercentileRoundedUp) {
    Snapshot s;
    for (int i = 0; i < 1000; ++i) s.velocity.insert(s.velocity.end(), {i < 995 ? 1.7 : 100.0, 0.0});
    AutoScale scale;
    scale.addSpeeds(s);
    EXPECT_DOUBLE_EQ(scale.value(), 2.0); // the five outliers do not set the scale
    Snapshot rest;
    rest.velocity.assign(20, 0.0);
    AutoScale still;
    still.addSpeeds(rest);
    EXPECT_DOUBLE_EQ(still.value(), 1.0);
    AutoScale forces; // any values: forces
    forces.add({0.0, 0.0, 30.0});
    EXPECT_DOUBLE_EQ(forces.value(), 50.0);
    EXPECT_EQ(forces.frames(), 1);
    EXPECT_DOUBLE_EQ(niceCeil(0.3), 0.5);
    EXPECT_DOUBLE_EQ(niceCeil(2.2), 2.5);
    EXPECT_DOUBLE_EQ(niceCeil(5.0), 5.0);
    EXPECT_DOUBLE_EQ(niceCeil(7.0), 10.0);
    EXPECT_DOUBLE_EQ(niceCeil(130.0), 200.0);
}

// Issue 14, item 6: the window is a span of simulated time, not a count of frames, so frames
// every 200 steps and every 1000 steps of the same run judge the same seconds.
TEST(AutoScale, TheWindowIsTheFirstTenthOfTheSimulatedTime) {
    const double dt = 0.000269092;
    auto times = [&](std::int64_t every, std::int64_t steps) {
        std::vector<double> t;
        for (std::int64_t s = 0; s <= steps; s += every) t.push_back(static_cast<double>(s) * dt);
        return t;
    };
    // 40,000 steps: the window ends at step 4000 either way.
    EXPECT_EQ(scaleWindowFrames(times(200, 40000)), 21u);  // steps 0, 200, …, 4000
    EXPECT_EQ(scaleWindowFrames(times(1000, 40000)), 5u);  // steps 0, 1000, …, 4000
    // At least the first two frames (the first alone is often a scene at rest).
    EXPECT_EQ(scaleWindowFrames(times(5000, 40000)), 2u);
    EXPECT_EQ(scaleWindowFrames({0.0}), 1u);
    EXPECT_EQ(scaleWindowFrames({}), 0u);
    // A still's video that starts later: the tenth of its own span.
    EXPECT_EQ(scaleWindowFrames({10.0, 11.0, 12.0, 20.0, 30.0}), 3u);
    EXPECT_EQ(scaleWindowFrames({10.0, 11.0, 12.0, 13.0, 20.0}), 2u);
}

TEST(ColorBy, NamesAndGroups) {
    for (ColorBy by : {ColorBy::Speed, ColorBy::Group, ColorBy::Id, ColorBy::Force, ColorBy::Spin})
        EXPECT_EQ(colorByFromString(toString(by)), by);
    EXPECT_THROW(colorByFromString("torque"), ConfigError);
    Scene scene;
    scene.groups.resize(3);
    scene.groups[0].count = 2;
    scene.groups[1].spawn = SpawnKind::List;
    scene.groups[1].positions = {{1.0, 1.0}};
    scene.groups[2].count = 3;
    EXPECT_EQ(groupOfEachDisk(scene, 6), (std::vector<std::uint32_t>{0, 0, 1, 2, 2, 2}));
    EXPECT_THROW(groupOfEachDisk(scene, 7), ConfigError); // not the scene of these frames
    // A file group without a count holds what is left; two of them cannot be told apart.
    scene.groups[2].spawn = SpawnKind::File;
    scene.groups[2].count = 0;
    EXPECT_EQ(groupOfEachDisk(scene, 5), (std::vector<std::uint32_t>{0, 0, 1, 2, 2}));
    scene.groups[0].spawn = SpawnKind::File;
    scene.groups[0].count = 0;
    EXPECT_THROW(groupOfEachDisk(scene, 5), ConfigError);
}

/// WCAG 2 relative luminance of an sRGB colour and the contrast ratio of two colours, computed
/// here from the definition (https://www.w3.org/TR/WCAG21/#dfn-contrast-ratio), not taken from
/// the renderer.
double luminance(Rgba8 c) {
    auto linear = [](std::uint8_t v) {
        const double s = v / 255.0;
        return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
    };
    return 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
}
double contrast(Rgba8 a, Rgba8 b) {
    const double la = luminance(a), lb = luminance(b);
    return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

// Issue 14, item 7: viridis' dark end vanished on the navy background and `outlines` drew rims of
// (10, 10, 12) on it. Each map now has its own frame colours: the background stands out from the
// map's darkest colour (WCAG contrast ≥ 3), and so does every line colour from the background.
TEST(RenderPalette, EveryMapsDarkestColourAndEveryLineStandOutFromTheBackground) {
    for (const std::string& name : Colormap::names()) {
        SCOPED_TRACE(name);
        const Colormap& map = Colormap::byName(name);
        const FramePalette& p = map.palette();
        const auto& samples = map.samples();
        const Rgba8 darkest = *std::min_element(samples.begin(), samples.end(),
                                                [](Rgba8 a, Rgba8 b) { return luminance(a) < luminance(b); });
        const Rgba8 brightest = *std::max_element(samples.begin(), samples.end(),
                                                  [](Rgba8 a, Rgba8 b) { return luminance(a) < luminance(b); });
        std::printf("%s: darkest (%d, %d, %d) %.2f, brightest (%d, %d, %d) %.2f against the background (%d, %d, %d)\n",
                    name.c_str(), darkest.r, darkest.g, darkest.b, contrast(darkest, p.background), brightest.r, brightest.g,
                    brightest.b, contrast(brightest, p.background), p.background.r, p.background.g, p.background.b);
        EXPECT_GE(contrast(darkest, p.background), 3.0);
        EXPECT_GE(contrast(brightest, p.background), 2.5); // the other end stays visible too
        const std::pair<const char*, Rgba8> lines[] = {{"outline", p.outline},     {"walls", p.line},
                                                       {"grid", p.grid},           {"contacts", p.contact},
                                                       {"attractor", p.attractor}, {"letterbox", p.letterbox}};
        for (const auto& [what, colour] : lines) {
            std::printf("  %-9s (%d, %d, %d): %.2f\n", what, colour.r, colour.g, colour.b, contrast(colour, p.background));
            EXPECT_GE(contrast(colour, p.background), 3.0) << what;
        }
        EXPECT_NE(p.background, p.letterbox); // the world's edge shows
    }
}

TEST(Attractor, PositionIsHeldOutsideItsPath) {
    AttractorSettings a;
    a.path = {{1.0, 0.0, 0.0}, {3.0, 10.0, 20.0}};
    EXPECT_EQ(attractorPosition(a, 0.0), (std::array<double, 2>{0.0, 0.0}));
    EXPECT_EQ(attractorPosition(a, 2.0), (std::array<double, 2>{5.0, 10.0}));
    EXPECT_EQ(attractorPosition(a, 9.0), (std::array<double, 2>{10.0, 20.0}));
}

TEST(Lines, WallsAreTheEnabledSidesOfTheWorld) {
    Scene scene;
    scene.world_size = {40.0, 30.0};
    EXPECT_TRUE(wallLines(scene).empty()); // no [walls]
    scene.walls.enabled = true;
    using Lines = std::vector<std::array<double, 4>>;
    EXPECT_EQ(wallLines(scene), (Lines{{0.0, 0.0, 0.0, 30.0}, {40.0, 0.0, 40.0, 30.0}, {0.0, 0.0, 40.0, 0.0}, {0.0, 30.0, 40.0, 30.0}}));
    scene.walls.sides = {false, true, true, false}; // right, bottom
    EXPECT_EQ(wallLines(scene), (Lines{{40.0, 0.0, 40.0, 30.0}, {0.0, 0.0, 40.0, 0.0}}));
}

TEST(Lines, AutomaticWidthIsTwoPixelsAt720p) {
    EXPECT_EQ(autoLineWidth(1280, 720), 2.0);
    EXPECT_EQ(autoLineWidth(720, 1280), 2.0);
    EXPECT_EQ(autoLineWidth(1920, 1080), 3.0);
    EXPECT_EQ(autoLineWidth(3840, 2160), 6.0);
    EXPECT_EQ(autoLineWidth(640, 360), 1.0);
    EXPECT_EQ(autoLineWidth(64, 48), 1.0); // never thinner than a pixel
}

TEST(Lines, TrianglesStayInTheWorld) {
    // 100 × 50 world in 200 × 200: world pixels [0, 200) × [50, 150).
    const FrameMapping m = FrameMapping::fit({100.0, 50.0}, 200, 200);
    std::vector<detail::Vertex2> out;
    // Outside: nothing. Touching only the outside of an edge: nothing either.
    detail::appendLineTriangles({{-5.0, 0.0, -5.0, 50.0}, {0.0, 60.0, 100.0, 80.0}, {120.0, -10.0, 130.0, 60.0}}, {100.0, 50.0}, m, 2.0, out);
    EXPECT_TRUE(out.empty());
    // The right wall (x = W): a band [198, 200] × [50, 150], whole inside.
    detail::appendLineTriangles({{100.0, 0.0, 100.0, 50.0}}, {100.0, 50.0}, m, 2.0, out);
    ASSERT_EQ(out.size(), 6u);
    for (const auto& v : out) {
        EXPECT_TRUE(v.x == 198.0f || v.x == 200.0f) << v.x;
        EXPECT_TRUE(v.y == 50.0f || v.y == 150.0f) << v.y;
    }
    // A long slanted line is cut at the world's edges (to within half a width, the square ends).
    out.clear();
    detail::appendLineTriangles({{-1000.0, -1000.0, 1000.0, 1000.0}}, {100.0, 50.0}, m, 4.0, out);
    ASSERT_EQ(out.size(), 6u);
    for (const auto& v : out) {
        EXPECT_GE(v.x, 0.0f - 3.0f);
        EXPECT_LE(v.x, 200.0f + 3.0f);
        EXPECT_GE(v.y, 50.0f - 3.0f);
        EXPECT_LE(v.y, 150.0f + 3.0f);
    }
}

bool inside(const detail::LegendBox& b, int x0, int y0, int x1, int y1) {
    return b.x0 >= x0 && b.y0 >= y0 && b.x1 <= x1 && b.y1 <= y1;
}
bool meetsWorld(const detail::LegendBox& b, const FrameMapping& m) {
    return b.x0 < m.x1 && m.x0 < b.x1 && b.y0 < m.y1 && m.y0 < b.y1;
}

// Issue 14, item 8: the colour bar covered the top right of the world when the world filled the
// frame's width. Where a letterbox band has room, both parts of the legend stay in it.
TEST(Legend, PlacedOutsideTheWorldWhenABandHasRoom) {
    const RenderSettings defaults; // 1280 × 720
    for (ColorBy by : {ColorBy::Speed, ColorBy::Group, ColorBy::Id, ColorBy::Force}) {
        SCOPED_TRACE(toString(by));
        RenderOptions o;
        o.color_by = by;
        o.max_speed = 20.0;
        o.max_force = 2500.0;
        const detail::LegendContent c = detail::legendContent(o, 4000, 3);
        EXPECT_EQ(c.title, toString(by));
        // The default scene (300 × 200): bands of 100 px left and right.
        const FrameMapping side = FrameMapping::fit({300.0, 200.0}, defaults.width, defaults.height);
        const detail::LegendLayout a = detail::layoutLegend(side, c);
        for (const auto* b : {&a.scale, &a.time}) {
            EXPECT_FALSE(b->empty());
            EXPECT_FALSE(b->over_world);
            EXPECT_FALSE(meetsWorld(*b, side)) << b->x0 << " " << b->y0 << " " << b->x1 << " " << b->y1;
            EXPECT_TRUE(inside(*b, 0, 0, side.width, side.height));
        }
        EXPECT_FALSE(a.scale.row);
        // A world that fills the width (400 × 200 in 1280 × 720: bands of 40 px above and below):
        // the scale as one row in a band.
        const FrameMapping wide = FrameMapping::fit({400.0, 200.0}, defaults.width, defaults.height);
        const detail::LegendLayout b = detail::layoutLegend(wide, c);
        EXPECT_TRUE(b.scale.row);
        for (const auto* box : {&b.scale, &b.time}) {
            EXPECT_FALSE(box->over_world);
            EXPECT_FALSE(meetsWorld(*box, wide));
        }
        EXPECT_FALSE(b.scale.x0 < b.time.x1 && b.time.x0 < b.scale.x1 && b.scale.y0 < b.time.y1 && b.time.y0 < b.scale.y1)
            << "the two parts meet";
        // No band (a 16:9 world): over the world, on a translucent panel, in the top corners.
        const FrameMapping full = FrameMapping::fit({160.0, 90.0}, defaults.width, defaults.height);
        const detail::LegendLayout f = detail::layoutLegend(full, c);
        EXPECT_TRUE(f.scale.over_world);
        EXPECT_TRUE(f.time.over_world);
        EXPECT_GT(f.scale.x0, full.width / 2);
        EXPECT_LT(f.time.x1, full.width / 2);
    }
    // Small frames get no legend.
    const detail::LegendLayout none = detail::layoutLegend(FrameMapping::fit({10.0, 10.0}, 100, 90), {});
    EXPECT_TRUE(none.scale.empty());
    EXPECT_TRUE(none.time.empty());
}

TEST(Legend, ContentFollowsColorBy) {
    RenderOptions o;
    o.max_speed = 20.0;
    o.max_force = 500.0;
    auto content = [&](ColorBy by, std::size_t disks, int groups) {
        o.color_by = by;
        return detail::legendContent(o, disks, groups);
    };
    EXPECT_EQ(content(ColorBy::Speed, 10, 1).unit, "m/s");
    EXPECT_EQ(content(ColorBy::Speed, 10, 1).top, 20.0);
    EXPECT_EQ(content(ColorBy::Force, 10, 1).unit, "N");
    EXPECT_EQ(content(ColorBy::Force, 10, 1).top, 500.0);
    EXPECT_EQ(content(ColorBy::Id, 4000, 1).top, 3999.0);
    EXPECT_TRUE(content(ColorBy::Id, 4000, 1).whole);
    EXPECT_EQ(content(ColorBy::Group, 10, 3).categories, 3);
    EXPECT_EQ(content(ColorBy::Group, 100, 40).categories, 0); // many groups: a bar 0 … 39
    EXPECT_EQ(content(ColorBy::Group, 100, 40).top, 39.0);
    EXPECT_EQ(detail::formatTick(3999.0, true), "3999");
}

TEST(Legend, TickLabels) {
    EXPECT_EQ(detail::formatTick(0.0), "0");
    EXPECT_EQ(detail::formatTick(2.5), "2.5");
    EXPECT_EQ(detail::formatTick(1000.0), "1e+03");
    EXPECT_EQ(detail::textWidth("m/s", 2), (3 * 6 - 1) * 2);
}

std::vector<detail::DiskSprite> randomSprites(int n, int width, int height, float r_min, float r_max, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> x(-5.0f, width + 5.0f), y(-5.0f, height + 5.0f), r(r_min, r_max);
    std::vector<detail::DiskSprite> sprites;
    for (int i = 0; i < n; ++i) sprites.push_back({x(rng), y(rng), r(rng), static_cast<std::uint32_t>(i)});
    return sprites;
}

TEST(DiskLayout, BinnedCellsHoldEveryDiskCoveringAPixel) {
    // The binned shader's invariant: a disk covering pixel p is in the 2 × 2 cells it reads.
    const int width = 97, height = 61;
    const auto sprites = randomSprites(400, width, height, 0.7f, 4.0f, 5);
    detail::BinnedDisks binned;
    std::vector<detail::DiskSprite> big;
    detail::binSprites(sprites, width, height, 3.0f, binned, big);
    for (const auto& s : big) EXPECT_GT(s.radius, 3.0f);
    std::size_t small = 0;
    for (const auto& s : sprites) small += s.radius <= 3.0f;
    EXPECT_EQ(binned.binned, small);
    EXPECT_EQ(small + big.size(), sprites.size());
    std::vector<std::uint32_t> ranges(binned.rangeWords()), texels(binned.texelWords()), fill;
    detail::writeRanges(binned, ranges.data());
    detail::writeTexels(sprites, binned, texels.data(), fill);
    for (int py = 0; py < height; ++py) {
        for (int px = 0; px < width; ++px) {
            const float fx = px + 0.5f, fy = py + 0.5f;
            const int cx = std::clamp(static_cast<int>(std::floor(fx / binned.cell - 0.5f)), 0, binned.cells_x - 2);
            const int cy = std::clamp(static_cast<int>(std::floor(fy / binned.cell - 0.5f)), 0, binned.cells_y - 2);
            std::set<std::uint32_t> seen;
            const std::size_t c = static_cast<std::size_t>(cy) * binned.cells_x + cx;
            for (int row = 0; row < 2; ++row)
                for (std::uint32_t i = ranges[4 * c + 2 * row]; i < ranges[4 * c + 2 * row + 1]; ++i) seen.insert(texels[4 * i + 3]);
            for (const auto& s : sprites) {
                if (s.radius > 3.0f) continue;
                const float dx = fx - s.x, dy = fy - s.y;
                if (dx * dx + dy * dy <= s.radius * s.radius) {
                    ASSERT_TRUE(seen.count(s.colour)) << "disk " << s.colour << " covers (" << px << ", " << py << ")";
                }
            }
        }
    }
}

TEST(DiskLayout, TileOrderKeepsEverySprite) {
    const auto sprites = randomSprites(1000, 300, 200, 0.7f, 200.0f, 9);
    std::vector<detail::DiskSprite> sorted, big;
    std::vector<std::uint32_t> scratch;
    detail::sortByTile(sprites, 300, 200, 127.5f, sorted, big, scratch);
    std::multiset<std::uint32_t> ids;
    for (const auto& s : sorted) {
        EXPECT_LE(s.radius, 127.5f);
        ids.insert(s.colour);
    }
    for (const auto& s : big) {
        EXPECT_GT(s.radius, 127.5f);
        ids.insert(s.colour);
    }
    EXPECT_EQ(ids.size(), sprites.size());
    EXPECT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(), sprites.size());
}

TEST(DiskLayout, ContactsMatchBruteForce) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(0.0, 50.0), r(0.2, 1.5);
    std::vector<double> position, radius;
    for (int i = 0; i < 600; ++i) {
        position.insert(position.end(), {x(rng), x(rng)});
        radius.push_back(r(rng));
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::vector<std::uint32_t> scratch;
    detail::findContacts(position, radius, pairs, scratch);
    std::set<std::pair<std::uint32_t, std::uint32_t>> found(pairs.begin(), pairs.end()), expected;
    for (std::uint32_t i = 0; i < radius.size(); ++i)
        for (std::uint32_t j = i + 1; j < radius.size(); ++j) {
            const double dx = position[2 * j] - position[2 * i], dy = position[2 * j + 1] - position[2 * i + 1];
            if (dx * dx + dy * dy < (radius[i] + radius[j]) * (radius[i] + radius[j])) expected.insert({i, j});
        }
    EXPECT_EQ(found.size(), pairs.size()) << "a pair found twice";
    EXPECT_EQ(found, expected);
    EXPECT_GT(expected.size(), 50u);
}

// Disks that left through an open side (world.open) come as NaN rows: they take no part in the
// contacts, the sprites or the automatic scale, and nothing traps on them (the tests run with
// FE_INVALID trapping, which an ordered comparison with a NaN raises).
TEST(DiskLayout, RowsOfDisksThatLeftAreIgnored) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> position{1.0, 1.0, nan, nan, 2.5, 1.0, nan, nan};
    const std::vector<double> radius{1.0, 1.0, 1.0, nan};
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::vector<std::uint32_t> scratch;
    detail::findContacts(position, radius, pairs, scratch);
    EXPECT_EQ(pairs, (std::vector<std::pair<std::uint32_t, std::uint32_t>>{{0, 2}}));

    Snapshot s;
    s.position = position;
    s.velocity = {3.0, 0.0, nan, nan, 0.0, 4.0, nan, nan};
    AutoScale with_gone;
    with_gone.addSpeeds(s);
    AutoScale without;
    without.add({3.0, 4.0});
    EXPECT_DOUBLE_EQ(with_gone.value(), without.value());
    EXPECT_DOUBLE_EQ(with_gone.value(), 5.0);
}

} // namespace
} // namespace particles::test
