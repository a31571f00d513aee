#pragma once
/// Internal to particles::render: the legend drawn into the read-back image on the CPU — the colour
/// scale, titled by what the colours show (speed, group, id, force) with its ticks or one swatch
/// per group, and the simulated time — in a built-in 5 × 7 bitmap font (no system font is needed
/// or looked for).
///
/// Where it goes (layoutLegend): outside the world's rectangle whenever a letterbox band has room,
/// so that no disk is hidden — the colour scale first (right band, left band, then a one-row scale
/// in the top or bottom band), then the time (left band, right band, top, bottom), each at the
/// frame's font size and, failing that, at smaller sizes down to 1. Only a part that fits no band
/// goes over the world (scale top right, time top left), on a translucent panel: the pixels under
/// it are dimmed to 30 %, not covered, and its text and bar are opaque.
///
/// Drawn on the CPU, after readback, because it is a few thousand pixels of screen-space text:
/// in GL it would need a font texture and a second pipeline for no gain in speed.

#include <string>
#include <string_view>
#include <vector>

#include "particles/render.hpp"

namespace particles::detail {

inline constexpr Rgba8 kLegendTextColour{235, 235, 235, 255};

/// Integer magnification of the 5 × 7 font for a frame of this height (1 below 720 rows).
int legendFontScale(int height);
/// Width in pixels of `text` at `scale` (6 columns a character, the last without its gap).
int textWidth(std::string_view text, int scale);
/// Draws `text` with its top-left corner at (x, y); characters the font lacks are blank.
void drawText(Image& image, int x, int y, std::string_view text, int scale, Rgba8 colour);
/// Dims the rectangle [x0, x1) × [y0, y1) (clipped) to 30 %: a translucent black panel, so text
/// on it stays readable and what lies under it still shows.
void darken(Image& image, int x0, int y0, int x1, int y1);

/// Tick labels of the colour bar: "0", "2.5", "5", … (at most 3 significant digits); whole
/// numbers (ids) in full.
std::string formatTick(double value, bool whole = false);

/// What the colour scale shows.
struct LegendContent {
    std::string_view title;    ///< "speed", "group", "id", "force" (static strings)
    std::string_view unit;     ///< "m/s", "N", or empty
    double top = 1.0;          ///< a continuous scale runs from 0 to top
    bool whole = false;        ///< ticks are whole numbers (ids)
    int categories = 0;        ///< > 0: one swatch per group 0 … categories − 1 instead of a bar
};
/// The legend of these options: disks and groups count the ids and the groups.
LegendContent legendContent(const RenderOptions& options, std::size_t disks, int groups);

/// A part of the legend in pixels, [x0, x1) × [y0, y1).
struct LegendBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int scale = 1;             ///< font magnification
    bool row = false;          ///< the colour scale as one row (top or bottom band)
    bool over_world = false;   ///< no band had room: on a translucent panel over the world
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};
struct LegendLayout {
    LegendBox scale, time;     ///< both empty for frames smaller than 128 × 96
};
/// Where the colour scale and the time go (see the file comment). The time's box is sized for
/// "t = 100.000 s" at least, so that it does not move as the time grows.
LegendLayout layoutLegend(const FrameMapping& mapping, const LegendContent& content);

/// The whole legend, where layoutLegend() puts it. `colours`: the swatch colours of categories.
void drawLegend(Image& image, const Colormap& colormap, const LegendContent& content, const LegendLayout& layout,
                double time);

} // namespace particles::detail
