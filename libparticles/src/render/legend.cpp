#include "render/legend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace particles::detail {
namespace {

/// 5 × 7 glyphs, one byte per row from the top, bit 4 the leftmost column.
struct Glyph {
    char c;
    std::array<std::uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'-', {0x00, 0x00, 0x00, 0x0E, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}}, {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
    {'p', {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}}, {'s', {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E}},
    {'t', {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}}, {'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}},
};

const Glyph* glyphOf(char c) {
    for (const auto& g : kFont)
        if (g.c == c) return &g;
    return nullptr;
}

void fillRect(Image& image, int x0, int y0, int x1, int y1, Rgba8 colour) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, image.width);
    y1 = std::min(y1, image.height);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) image.set(x, y, colour);
}

} // namespace

int legendFontScale(int height) { return std::clamp(height / 360, 1, 4); }

int textWidth(std::string_view text, int scale) {
    return text.empty() ? 0 : (static_cast<int>(text.size()) * 6 - 1) * scale;
}

void drawText(Image& image, int x, int y, std::string_view text, int scale, Rgba8 colour) {
    for (char c : text) {
        if (const Glyph* g = glyphOf(c)) {
            for (int row = 0; row < 7; ++row)
                for (int col = 0; col < 5; ++col)
                    if (g->rows[row] & (0x10 >> col))
                        fillRect(image, x + col * scale, y + row * scale, x + (col + 1) * scale, y + (row + 1) * scale, colour);
        }
        x += 6 * scale;
    }
}

void darken(Image& image, int x0, int y0, int x1, int y1) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, image.width);
    y1 = std::min(y1, image.height);
    for (int y = y0; y < y1; ++y) {
        std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(y) * image.width + x0) * 4];
        for (int x = x0; x < x1; ++x, p += 4)
            for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(p[k] * 3 / 10);
    }
}

std::string formatTick(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", value);
    return text;
}

void drawLegend(Image& image, const Colormap& colormap, double max_speed, double time) {
    if (image.width < 128 || image.height < 96) return;
    const int f = legendFontScale(image.height);
    const int margin = 4 * f, pad = 3 * f, glyph_h = 7 * f;

    // Time, top left.
    char time_text[48];
    std::snprintf(time_text, sizeof time_text, "t = %.3f s", time);
    darken(image, margin, margin, margin + textWidth(time_text, f) + 2 * pad, margin + glyph_h + 2 * pad);
    drawText(image, margin + pad, margin + pad, time_text, f, kLegendTextColour);

    // Colour bar, top right: max_speed at the top, 0 at the bottom, ticks at 0, ½, 1 of it.
    const int bar_w = 6 * f, bar_h = std::max(3 * glyph_h, image.height * 3 / 10);
    const std::array<std::string, 3> ticks = {formatTick(0.0), formatTick(max_speed / 2), formatTick(max_speed)};
    int label_w = 0;
    for (const auto& t : ticks) label_w = std::max(label_w, textWidth(t, f));
    const std::string unit = "m/s";
    const int bar_x1 = image.width - margin - pad, bar_x0 = bar_x1 - bar_w;
    const int bar_y0 = margin + pad + glyph_h / 2, bar_y1 = bar_y0 + bar_h;
    const int panel_x0 = std::min(bar_x0 - 2 * f - label_w - pad, bar_x1 - textWidth(unit, f)) - pad;
    const int unit_y = bar_y1 + glyph_h / 2 + 2 * f;
    darken(image, panel_x0, margin, image.width - margin, unit_y + glyph_h + pad);
    for (int y = bar_y0; y < bar_y1; ++y) {
        const double fraction = static_cast<double>(bar_y1 - 1 - y) / std::max(1, bar_h - 1);
        fillRect(image, bar_x0, y, bar_x1, y + 1, colormap.at(fraction));
    }
    for (int k = 0; k < 3; ++k) {
        const int y = bar_y1 - 1 - k * (bar_h - 1) / 2;
        fillRect(image, bar_x0 - 2 * f, y - f / 2, bar_x0, y - f / 2 + f, kLegendTextColour);
        drawText(image, bar_x0 - 3 * f - textWidth(ticks[k], f), y - glyph_h / 2, ticks[k], f, kLegendTextColour);
    }
    drawText(image, bar_x1 - textWidth(unit, f), unit_y, unit, f, kLegendTextColour);
}

} // namespace particles::detail
