// [relax]: relaxation of deep overlaps before step 0; the table's presence enables it.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"max_overlap", "max_speed", "max_steps"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "relax");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    RelaxSettings& r = scene.relax;
    r.enabled = true;
    if (const toml::node* n = t.get("max_overlap"))
        r.max_overlap = in.positive(*n, t.path("max_overlap"));
    if (const toml::node* n = t.get("max_speed"))
        r.max_speed = in.positive(*n, t.path("max_speed"));
    if (const toml::node* n = t.get("max_steps"))
        r.max_steps = in.integer(*n, t.path("max_steps"), 1);
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.relax.enabled) return;
    out.header("relax");
    out.real("max_overlap", scene.relax.max_overlap);
    if (scene.relax.max_speed > 0) out.real("max_speed", scene.relax.max_speed); // 0 = automatic
    out.integer("max_steps", scene.relax.max_steps);
}

} // namespace

extern const SceneTable kRelaxTable{.name = "relax", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
