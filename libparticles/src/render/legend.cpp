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
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'N', {0x11, 0x19, 0x15, 0x13, 0x11, 0x11, 0x11}},
    // Lower case, after the HD44780's 5 × 7 character set (descenders folded into the 7 rows).
    {'a', {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}}, {'b', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}},
    {'c', {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}}, {'d', {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}},
    {'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}}, {'f', {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}},
    {'g', {0x00, 0x00, 0x0F, 0x11, 0x0F, 0x01, 0x0E}}, {'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {'i', {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}}, {'j', {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}},
    {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}}, {'l', {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}}, {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {'o', {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}}, {'p', {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}},
    {'q', {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01}}, {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}},
    {'s', {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E}}, {'t', {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}},
    {'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}}, {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}}, {'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}},
    {'y', {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}}, {'z', {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}},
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


std::string formatTick(double value, bool whole) {
    char text[32];
    if (whole) std::snprintf(text, sizeof text, "%.0f", value);
    else std::snprintf(text, sizeof text, "%.3g", value);
    return text;
}

LegendContent legendContent(const RenderOptions& options, std::size_t disks, int groups) {
    // Up to this many groups get a swatch each; more share a bar, as ids do.
    constexpr int kMaxSwatches = 12;
    LegendContent c;
    c.title = toString(options.color_by);
    switch (options.color_by) {
    case ColorBy::Speed:
        c.unit = "m/s";
        c.top = options.max_speed;
        break;
    case ColorBy::Force:
        c.unit = "N";
        c.top = options.max_force;
        break;
    case ColorBy::Spin:
        c.unit = "rad/s";
        c.top = options.max_spin;
        break;
    case ColorBy::Id:
        c.whole = true;
        c.top = disks > 1 ? static_cast<double>(disks - 1) : 0.0;
        break;
    case ColorBy::Group:
        if (groups <= kMaxSwatches) {
            c.categories = std::max(groups, 1);
        } else {
            c.whole = true;
            c.top = groups - 1;
        }
        break;
    }
    return c;
}

namespace {

/// The parts of the colour scale, relative to its box's top-left corner, at font scale f.
struct ScaleGeometry {
    int width = 0, height = 0;
    int bar_x0 = 0, bar_y0 = 0, bar_x1 = 0, bar_y1 = 0; ///< continuous: the bar
    std::array<std::string, 3> ticks;                      ///< continuous: 0, ½, 1 of the scale
    int label_w = 0;
    int unit_x = 0, unit_y = 0;
    int row_step = 0;                                      ///< categories: rows (or columns) apart
};

std::array<std::string, 3> tickLabels(const LegendContent& c) {
    const double middle = c.whole ? std::floor(c.top / 2.0) : c.top / 2.0;
    return {formatTick(0.0, c.whole), formatTick(middle, c.whole), formatTick(c.top, c.whole)};
}

std::string categoryLabel(int k) { return std::to_string(k); }

ScaleGeometry scaleGeometry(const LegendContent& c, int f, int frame_width, int frame_height, bool row) {
    const int pad = 3 * f, glyph_h = 7 * f, gap = 2 * f;
    const int title_w = textWidth(c.title, f);
    ScaleGeometry g;
    if (c.categories > 0) {
        int label_w = 0;
        for (int k = 0; k < c.categories; ++k) label_w = std::max(label_w, textWidth(categoryLabel(k), f));
        g.label_w = label_w;
        if (row) { // title, then [swatch label] per group
            g.row_step = glyph_h + gap + label_w + 2 * gap;
            g.width = pad + title_w + 3 * f + c.categories * g.row_step - 2 * gap + pad;
            g.height = pad + glyph_h + pad;
        } else {   // title above, one [swatch label] row per group
            g.row_step = glyph_h + gap;
            g.width = pad + std::max(title_w, glyph_h + gap + label_w) + pad;
            g.height = pad + glyph_h + gap + c.categories * g.row_step - gap + pad;
        }
        return g;
    }
    g.ticks = tickLabels(c);
    for (const auto& t : g.ticks) g.label_w = std::max(g.label_w, textWidth(t, f));
    const int unit_w = textWidth(c.unit, f);
    if (row) { // title  0 [bar] top  unit
        const int bar_w = std::max(10 * glyph_h, frame_width / 5);
        int x = pad + title_w + 3 * f + textWidth(g.ticks[0], f) + gap;
        g.bar_x0 = x;
        g.bar_x1 = x + bar_w;
        g.bar_y0 = pad;
        g.bar_y1 = pad + glyph_h;
        x = g.bar_x1 + gap + textWidth(g.ticks[2], f);
        g.unit_x = x + 3 * f;
        g.unit_y = pad;
        g.width = (unit_w > 0 ? g.unit_x + unit_w : x) + pad;
        g.height = pad + glyph_h + pad;
        return g;
    }
    // title above; tick labels left of a vertical bar (top of the scale at the top); unit below
    const int bar_w = 6 * f, bar_h = std::max(3 * glyph_h, frame_height * 3 / 10);
    const int content_w = std::max({title_w, g.label_w + 3 * f + bar_w, unit_w});
    g.width = pad + content_w + pad;
    g.bar_x1 = g.width - pad;
    g.bar_x0 = g.bar_x1 - bar_w;
    g.bar_y0 = pad + glyph_h + gap + glyph_h / 2;
    g.bar_y1 = g.bar_y0 + bar_h;
    g.unit_x = g.bar_x1 - unit_w;
    g.unit_y = g.bar_y1 + glyph_h / 2 + gap;
    g.height = (unit_w > 0 ? g.unit_y + glyph_h : g.bar_y1 + glyph_h / 2) + pad;
    return g;
}

/// The widest time text (14 characters): the time's box is this wide, so it never moves.
const char* const kTimeTemplate = "t = -999.999 s";

/// "t = 4.300 s"; never wider than kTimeTemplate: fewer digits as the time grows.
std::string timeText(double time) {
    char text[48];
    if (std::abs(time) < 999.9995) std::snprintf(text, sizeof text, "t = %.3f s", time);
    else if (std::abs(time) < 999999.5) std::snprintf(text, sizeof text, "t = %.0f s", time);
    else std::snprintf(text, sizeof text, "t = %.2e s", time);
    return text;
}

struct Rect {
    int x0, y0, x1, y1;
};

bool overlaps(const LegendBox& a, const LegendBox& b, int gap) {
    if (a.empty() || b.empty()) return false;
    return a.x0 < b.x1 + gap && b.x0 < a.x1 + gap && a.y0 < b.y1 + gap && b.y0 < a.y1 + gap;
}

/// A box of w × h in `band`, `margin` inside its edges, at its top (or left end, for a row band)
/// or, when that meets `avoid`, just past it; false when it does not fit.
bool placeInBand(const Rect& band, int w, int h, int margin, bool right, const LegendBox& avoid, LegendBox& out) {
    if (band.x1 - band.x0 < w + 2 * margin || band.y1 - band.y0 < h + 2 * margin) return false;
    const int x = right ? band.x1 - margin - w : band.x0 + margin;
    const bool tall = band.y1 - band.y0 > band.x1 - band.x0; // a side band: stack downwards
    std::array<std::array<int, 2>, 2> tries = {{{x, band.y0 + margin}, {x, band.y0 + margin}}};
    if (!avoid.empty()) {
        if (tall) tries[1] = {x, avoid.y1 + margin};
        else tries[1] = {right ? avoid.x0 - margin - w : avoid.x1 + margin, band.y0 + margin};
    }
    for (const auto& [tx, ty] : tries) {
        LegendBox b{tx, ty, tx + w, ty + h, out.scale, out.row, false};
        if (b.x0 < band.x0 + margin || b.x1 > band.x1 - margin || b.y0 < band.y0 + margin || b.y1 > band.y1 - margin) continue;
        if (overlaps(b, avoid, margin)) continue;
        out = b;
        return true;
    }
    return false;
}

} // namespace

LegendLayout layoutLegend(const FrameMapping& m, const LegendContent& content) {
    LegendLayout layout;
    if (m.width < 128 || m.height < 96) return layout;
    const int f0 = legendFontScale(m.height);
    const Rect left{0, 0, m.x0, m.height}, right{m.x1, 0, m.width, m.height};
    const Rect top{0, 0, m.width, m.y0}, bottom{0, m.y1, m.width, m.height};
    const LegendBox none;

    // The colour scale: a side band (a column), else the top or bottom band (a row); the frame's
    // font size first, then smaller ones.
    bool placed = false;
    for (int f = f0; f >= 1 && !placed; --f) {
        const ScaleGeometry column = scaleGeometry(content, f, m.width, m.height, false);
        const ScaleGeometry row = scaleGeometry(content, f, m.width, m.height, true);
        LegendBox b{0, 0, 0, 0, f, false, false};
        for (const Rect& band : {right, left}) {
            if ((placed = placeInBand(band, column.width, column.height, 4 * f, true, none, b))) break;
        }
        if (!placed) {
            b.row = true;
            for (const Rect& band : {top, bottom}) {
                if ((placed = placeInBand(band, row.width, row.height, 4 * f, true, none, b))) break;
            }
        }
        if (placed) layout.scale = b;
    }
    if (!placed) { // over the world, top right, on a translucent panel
        const ScaleGeometry column = scaleGeometry(content, f0, m.width, m.height, false);
        const int margin = 4 * f0;
        layout.scale = {m.width - margin - column.width, margin, m.width - margin, margin + column.height, f0, false, true};
    }

    // The time: any band, beside the scale where they share one.
    placed = false;
    for (int f = f0; f >= 1 && !placed; --f) {
        const int w = textWidth(kTimeTemplate, f) + 6 * f, h = 13 * f;
        LegendBox b{0, 0, 0, 0, f, false, false};
        for (const Rect& band : {left, right, top, bottom}) {
            if ((placed = placeInBand(band, w, h, 4 * f, false, layout.scale, b))) break;
        }
        if (placed) layout.time = b;
    }
    if (!placed) { // over the world, top left (below the scale when they would meet)
        const int f = f0, margin = 4 * f;
        const int w = textWidth(kTimeTemplate, f) + 6 * f, h = 13 * f;
        LegendBox b{margin, margin, margin + w, margin + h, f, false, true};
        if (overlaps(b, layout.scale, margin)) {
            b.y0 = layout.scale.y1 + margin;
            b.y1 = b.y0 + h;
        }
        layout.time = b;
    }
    return layout;
}

void drawLegend(Image& image, const Colormap& colormap, const LegendContent& content, const LegendLayout& layout,
                double time) {
    if (!layout.time.empty()) {
        const LegendBox& b = layout.time;
        const int f = b.scale;
        darken(image, b.x0, b.y0, b.x1, b.y1);
        drawText(image, b.x0 + 3 * f, b.y0 + 3 * f, timeText(time), f, kLegendTextColour);
    }
    if (layout.scale.empty()) return;
    const LegendBox& b = layout.scale;
    const int f = b.scale, pad = 3 * f, glyph_h = 7 * f, gap = 2 * f;
    const ScaleGeometry g = scaleGeometry(content, f, image.width, image.height, b.row);
    darken(image, b.x0, b.y0, b.x0 + g.width, b.y0 + g.height);
    drawText(image, b.x0 + pad, b.y0 + pad, content.title, f, kLegendTextColour);
    const int title_w = textWidth(content.title, f);
    if (content.categories > 0) {
        for (int k = 0; k < content.categories; ++k) {
            const double fraction = content.categories > 1 ? static_cast<double>(k) / (content.categories - 1) : 0.0;
            const int x = b.row ? b.x0 + pad + title_w + 3 * f + k * g.row_step : b.x0 + pad;
            const int y = b.row ? b.y0 + pad : b.y0 + pad + glyph_h + gap + k * g.row_step;
            fillRect(image, x, y, x + glyph_h, y + glyph_h, colormap.at(fraction));
            drawText(image, x + glyph_h + gap, y, categoryLabel(k), f, kLegendTextColour);
        }
        return;
    }
    const int x0 = b.x0 + g.bar_x0, x1 = b.x0 + g.bar_x1, y0 = b.y0 + g.bar_y0, y1 = b.y0 + g.bar_y1;
    if (b.row) { // 0 at the left, the top of the scale at the right
        for (int x = x0; x < x1; ++x)
            fillRect(image, x, y0, x + 1, y1, colormap.at(static_cast<double>(x - x0) / std::max(1, x1 - x0 - 1)));
        drawText(image, x0 - gap - textWidth(g.ticks[0], f), y0, g.ticks[0], f, kLegendTextColour);
        drawText(image, x1 + gap, y0, g.ticks[2], f, kLegendTextColour);
    } else {     // the top of the scale at the top, ticks at 0, ½ and 1 of it
        const int bar_h = y1 - y0;
        for (int y = y0; y < y1; ++y)
            fillRect(image, x0, y, x1, y + 1, colormap.at(static_cast<double>(y1 - 1 - y) / std::max(1, bar_h - 1)));
        for (int k = 0; k < 3; ++k) {
            const int y = y1 - 1 - k * (bar_h - 1) / 2;
            fillRect(image, x0 - 2 * f, y - f / 2, x0, y - f / 2 + f, kLegendTextColour);
            drawText(image, x0 - 3 * f - textWidth(g.ticks[k], f), y - glyph_h / 2, g.ticks[k], f, kLegendTextColour);
        }
    }
    drawText(image, b.x0 + g.unit_x, b.y0 + g.unit_y, content.unit, f, kLegendTextColour);
}

} // namespace particles::detail
