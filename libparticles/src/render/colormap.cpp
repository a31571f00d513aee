// Colour maps, sampled once into 8-bit tables: the GPU only ever copies these colours, so a disk's
// pixels have exactly Colormap::at() of its speed fraction (what the tests check).

#include <algorithm>
#include <cmath>

#include "particles/errors.hpp"
#include "particles/render.hpp"

namespace particles {
namespace {

/// The seed's heat map: blue → green → yellow → red, linear between equally spaced stops.
/// (constexpr, like every table here: Colormap::byName() may be called during another file's static
/// initialisation, before a dynamically initialised table would exist.)
constexpr std::array<std::array<double, 4>, 4> kHeatStops = {{
    {0.0, 0.0, 0.0, 1.0},
    {1.0 / 3.0, 0.0, 1.0, 0.0},
    {2.0 / 3.0, 1.0, 1.0, 0.0},
    {1.0, 1.0, 0.0, 0.0},
}};

/// viridis (Nathaniel J. Smith, Stefan van der Walt, Eric Firing; matplotlib's `_viridis_data`,
/// CC0): every 8th of its 256 entries and the last, at t = index / 255. Linear interpolation
/// between them stays within 0.4 of an 8-bit level of the full table.
constexpr std::array<std::array<double, 4>, 33> kViridisStops = {{
    {0.0 / 255, 0.267004, 0.004874, 0.329415},   {8.0 / 255, 0.277018, 0.050344, 0.375715},
    {16.0 / 255, 0.282327, 0.094955, 0.417331},  {24.0 / 255, 0.282884, 0.135920, 0.453427},
    {32.0 / 255, 0.278826, 0.175490, 0.483397},  {40.0 / 255, 0.270595, 0.214069, 0.507052},
    {48.0 / 255, 0.258965, 0.251537, 0.524736},  {56.0 / 255, 0.244972, 0.287675, 0.537260},
    {64.0 / 255, 0.229739, 0.322361, 0.545706},  {72.0 / 255, 0.214298, 0.355619, 0.551184},
    {80.0 / 255, 0.199430, 0.387607, 0.554642},  {88.0 / 255, 0.185556, 0.418570, 0.556753},
    {96.0 / 255, 0.172719, 0.448791, 0.557885},  {104.0 / 255, 0.160665, 0.478540, 0.558115},
    {112.0 / 255, 0.149039, 0.508051, 0.557250}, {120.0 / 255, 0.137770, 0.537492, 0.554906},
    {128.0 / 255, 0.127568, 0.566949, 0.550556}, {136.0 / 255, 0.120565, 0.596422, 0.543611},
    {144.0 / 255, 0.120638, 0.625828, 0.533488}, {152.0 / 255, 0.132268, 0.655014, 0.519661},
    {160.0 / 255, 0.157851, 0.683765, 0.501686}, {168.0 / 255, 0.196571, 0.711827, 0.479221},
    {176.0 / 255, 0.246070, 0.738910, 0.452024}, {184.0 / 255, 0.304148, 0.764704, 0.419943},
    {192.0 / 255, 0.369214, 0.788888, 0.382914}, {200.0 / 255, 0.440137, 0.811138, 0.340967},
    {208.0 / 255, 0.515992, 0.831158, 0.294279}, {216.0 / 255, 0.595839, 0.848717, 0.243329},
    {224.0 / 255, 0.678489, 0.863742, 0.189503}, {232.0 / 255, 0.762373, 0.876424, 0.137064},
    {240.0 / 255, 0.845561, 0.887322, 0.099702}, {248.0 / 255, 0.926106, 0.897330, 0.104071},
    {255.0 / 255, 0.993248, 0.906157, 0.143936},
}};

/// The frame colours of each map: the rule and the measured contrast ratios are in
/// particles/render.hpp (FramePalette), and tests/render/render_values_test.cpp recomputes them.
constexpr FramePalette kHeatPalette{
    .background = {152, 152, 152, 255},
    .letterbox = {0, 0, 0, 255},
    .outline = {0, 0, 0, 255},
    .line = {20, 20, 20, 255},
    .grid = {64, 64, 64, 255},
    .contact = {0, 0, 0, 255},
    .attractor = {110, 0, 110, 255},
};
constexpr FramePalette kViridisPalette{
    .background = {120, 120, 120, 255},
    .letterbox = {0, 0, 0, 255},
    .outline = {255, 255, 255, 255},
    .line = {16, 16, 16, 255},
    .grid = {40, 40, 40, 255},
    .contact = {255, 255, 255, 255},
    .attractor = {255, 200, 255, 255},
};

std::uint8_t toByte(double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

} // namespace

Colormap::Colormap(std::string name, const std::vector<std::array<double, 4>>& stops, const FramePalette& palette)
    : m_name(std::move(name)), m_palette(palette) {
    for (int i = 0; i < kSamples; ++i) {
        const double t = static_cast<double>(i) / (kSamples - 1);
        std::size_t k = 1;
        while (k + 1 < stops.size() && stops[k][0] < t) ++k;
        const auto& a = stops[k - 1];
        const auto& b = stops[k];
        const double u = std::clamp((t - a[0]) / (b[0] - a[0]), 0.0, 1.0);
        m_samples[i] = Rgba8{toByte(a[1] + u * (b[1] - a[1])), toByte(a[2] + u * (b[2] - a[2])),
                             toByte(a[3] + u * (b[3] - a[3])), 255};
    }
}

const Colormap& Colormap::byName(std::string_view name) {
    static const Colormap heat("heat", {kHeatStops.begin(), kHeatStops.end()}, kHeatPalette);
    static const Colormap viridis("viridis", {kViridisStops.begin(), kViridisStops.end()}, kViridisPalette);
    if (name == "heat") return heat;
    if (name == "viridis") return viridis;
    throw ConfigError("colour map '" + std::string(name) + "': unknown (heat, viridis)");
}

std::vector<std::string> Colormap::names() { return {"heat", "viridis"}; }

Rgba8 Colormap::at(double fraction) const { return m_samples[sampleIndex(fraction)]; }

} // namespace particles
