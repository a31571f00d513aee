// [render]: offline frames (`particles render`): size, interval, colours (map, what they show, the
// scales' tops) and overlays.
#include "io/scene/scene_tables.hpp"

#include <algorithm>

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"width",     "height",    "every",    "colormap",
                                      "color_by",  "max_speed", "max_force", "max_spin", "overlays"};
constexpr std::string_view kColormapNames[] = {"heat", "viridis"};
constexpr std::string_view kColorByNames[] = {"speed", "group", "id", "force", "spin"};
constexpr std::string_view kOverlayNames[] = {"grid", "outlines", "contacts"};

/// Largest accepted render width or height: Mesa's software rasteriser (OSMesa) caps viewports at
/// 16384 pixels a side, and a larger value is far more likely a typo than a wish.
constexpr std::int64_t kMaxImageSide = 16384;

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "render");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    RenderSettings& r = scene.render;
    if (const toml::node* n = t.get("width"))
        r.width = static_cast<int>(in.integer(*n, t.path("width"), 1, kMaxImageSide));
    if (const toml::node* n = t.get("height"))
        r.height = static_cast<int>(in.integer(*n, t.path("height"), 1, kMaxImageSide));
    if (const toml::node* n = t.get("every")) r.every = in.integer(*n, t.path("every"), 1);
    if (const toml::node* n = t.get("colormap"))
        r.colormap = std::string(in.choice(*n, t.path("colormap"), kColormapNames));
    if (const toml::node* n = t.get("color_by"))
        r.color_by = std::string(in.choice(*n, t.path("color_by"), kColorByNames));
    if (const toml::node* n = t.get("max_speed"))
        r.max_speed_auto = in.positiveOrAuto(*n, t.path("max_speed"), r.max_speed);
    if (const toml::node* n = t.get("max_force"))
        r.max_force_auto = in.positiveOrAuto(*n, t.path("max_force"), r.max_force);
    if (const toml::node* n = t.get("max_spin")) r.max_spin_auto = in.positiveOrAuto(*n, t.path("max_spin"), r.max_spin);
    if (const toml::node* n = t.get("overlays")) {
        const std::string key = t.path("overlays");
        const toml::array& a =
            in.array(*n, key, "an array of \"grid\", \"outlines\", \"contacts\"");
        for (std::size_t i = 0; i < a.size(); ++i) {
            const std::string ikey = indexed(key, i);
            const std::string overlay(in.choice(*a.get(i), ikey, kOverlayNames));
            if (std::find(r.overlays.begin(), r.overlays.end(), overlay) != r.overlays.end())
                in.fail(a.get(i), ikey, "\"" + overlay + "\" is listed twice");
            r.overlays.push_back(overlay);
        }
    }
}

void write(TomlWriter& out, const Scene& scene) {
    const RenderSettings& r = scene.render;
    out.header("render");
    out.integer("width", r.width);
    out.integer("height", r.height);
    out.integer("every", r.every);
    out.string("colormap", r.colormap);
    out.string("color_by", r.color_by);
    if (r.max_speed_auto) out.string("max_speed", "auto");
    else out.real("max_speed", r.max_speed);
    if (r.max_force_auto) out.string("max_force", "auto");
    else out.real("max_force", r.max_force);
    // Only where it is used or set: the resolved scenes of earlier versions stay as they were.
    if (!r.max_spin_auto) out.real("max_spin", r.max_spin);
    else if (r.color_by == "spin") out.string("max_spin", "auto");
    out.list("overlays", r.overlays, [](const std::string& s) { return quoteTomlString(s); });
}

} // namespace

extern const SceneTable kRenderTable{.name = "render", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
