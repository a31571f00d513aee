#include "io/scene/friction_keys.hpp"

namespace particles::detail::scene_io {

namespace {
/// A value >= 0 or "auto": true for "auto", else `value` is set.
bool nonNegativeOrAuto(const TableReader& in, const toml::node& n, const std::string& key, double& value) {
    if (n.is_string() && n.as_string()->get() == "auto") return true;
    if (!n.is_number()) in.fail(&n, key, "expected a number >= 0 or \"auto\", got " + describeType(n));
    value = in.nonNegative(n, key);
    return false;
}
} // namespace

void readFriction(const TableReader& in, const TableRef& t, FrictionSettings& f) {
    if (const toml::node* n = t.get("friction")) {
        f.friction = in.nonNegative(*n, t.path("friction"));
        f.where = in.locate(n, t.path("friction"));
    }
    if (const toml::node* n = t.get("tangential_stiffness")) {
        f.tangential_stiffness_auto = nonNegativeOrAuto(in, *n, t.path("tangential_stiffness"), f.tangential_stiffness);
        if (!f.tangential_stiffness_auto && !(f.tangential_stiffness > 0.0))
            in.fail(n, t.path("tangential_stiffness"), "must be > 0 (a tangential spring of zero stiffness holds nothing)");
    }
    if (const toml::node* n = t.get("tangential_damping"))
        f.tangential_damping_auto = nonNegativeOrAuto(in, *n, t.path("tangential_damping"), f.tangential_damping);
}

void writeFriction(TomlWriter& out, const FrictionSettings& f) {
    if (!f.enabled()) return;
    out.real("friction", f.friction);
    if (f.tangential_stiffness_auto)
        out.string("tangential_stiffness", "auto");
    else
        out.real("tangential_stiffness", f.tangential_stiffness);
    if (f.tangential_damping_auto)
        out.string("tangential_damping", "auto");
    else
        out.real("tangential_damping", f.tangential_damping);
}

} // namespace particles::detail::scene_io
