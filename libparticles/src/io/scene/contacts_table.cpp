// [contacts]: the disk-disk spring-dashpot; the table's presence enables it.
#include "io/scene/friction_keys.hpp"
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"stiffness", "damping", "clamp", "overlap_warning", "neighbour_list", "skin",
                                      "friction",  "tangential_stiffness", "tangential_damping",
                                      "rolling_friction", "rolling_stiffness", "rolling_damping"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "contacts");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    ContactSettings& c = scene.contacts;
    c.enabled = true;
    if (const toml::node* n = t.get("stiffness"))
        c.stiffness = in.positive(*n, t.path("stiffness"));
    if (const toml::node* n = t.get("damping")) c.damping = in.nonNegative(*n, t.path("damping"));
    if (const toml::node* n = t.get("clamp")) c.clamp = in.boolean(*n, t.path("clamp"));
    if (const toml::node* n = t.get("overlap_warning"))
        c.overlap_warning = in.positive(*n, t.path("overlap_warning"));
    if (const toml::node* n = t.get("neighbour_list")) c.neighbour_list = in.boolean(*n, t.path("neighbour_list"));
    if (const toml::node* n = t.get("skin")) {
        c.skin_auto = n->is_string() && n->as_string()->get() == "auto";
        if (!c.skin_auto && !n->is_number())
            in.fail(n, t.path("skin"), "expected a length >= 0 in m or \"auto\", got " + describeType(*n));
        if (!c.skin_auto) c.skin = in.nonNegative(*n, t.path("skin"));
    }
    readFriction(in, t, c.tangential);
}

void write(TomlWriter& out, const Scene& scene) {
    if (!scene.contacts.enabled) return;
    out.header("contacts");
    out.real("stiffness", scene.contacts.stiffness);
    out.real("damping", scene.contacts.damping);
    out.boolean("clamp", scene.contacts.clamp);
    out.real("overlap_warning", scene.contacts.overlap_warning);
    out.boolean("neighbour_list", scene.contacts.neighbour_list);
    if (scene.contacts.skin_auto)
        out.string("skin", "auto");
    else
        out.real("skin", scene.contacts.skin);
    writeFriction(out, scene.contacts.tangential);
}

} // namespace

extern const SceneTable kContactsTable{
    .name = "contacts", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
