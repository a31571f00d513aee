#pragma once
/// Internal to particles::render: the legend drawn into the read-back image on the CPU — a colour
/// bar with its speed scale (top right) and the simulated time (top left), in a built-in 5 × 7
/// bitmap font (no system font is needed or looked for).
///
/// Drawn on the CPU, after readback, because it is a few thousand pixels of screen-space text:
/// in GL it would need a font texture and a second pipeline for no gain in speed.

#include <string>
#include <string_view>

#include "particles/render.hpp"

namespace particles::detail {

inline constexpr Rgba8 kLegendTextColour{235, 235, 235, 255};

/// Integer magnification of the 5 × 7 font for a frame of this height (1 below 540 rows).
int legendFontScale(int height);
/// Width in pixels of `text` at `scale` (6 columns a character, the last without its gap).
int textWidth(std::string_view text, int scale);
/// Draws `text` with its top-left corner at (x, y); characters the font lacks are blank.
void drawText(Image& image, int x, int y, std::string_view text, int scale, Rgba8 colour);
/// Darkens the rectangle [x0, x1) × [y0, y1) (clipped), so text on it stays readable.
void darken(Image& image, int x0, int y0, int x1, int y1);

/// Tick labels of the colour bar: "0", "2.5", "5", … (at most 3 significant digits).
std::string formatTick(double value);

/// The whole legend. Frames smaller than 128 × 96 get none.
void drawLegend(Image& image, const Colormap& colormap, double max_speed, double time);

} // namespace particles::detail
