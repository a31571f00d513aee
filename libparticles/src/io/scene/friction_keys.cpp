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

/// A spring's stiffness key, when present: "auto" or a value > 0 (`what` names the spring).
void stiffnessOrAuto(const TableReader& in, const TableRef& t, const char* key, const char* what, bool& is_auto,
                     double& value) {
    const toml::node* n = t.get(key);
    if (!n) return;
    is_auto = nonNegativeOrAuto(in, *n, t.path(key), value);
    if (!is_auto && !(value > 0.0))
        in.fail(n, t.path(key), std::string("must be > 0 (a ") + what + " spring of zero stiffness holds nothing)");
}

/// A damping key, when present: "auto" or a value >= 0.
void dampingOrAuto(const TableReader& in, const TableRef& t, const char* key, bool& is_auto, double& value) {
    if (const toml::node* n = t.get(key)) is_auto = nonNegativeOrAuto(in, *n, t.path(key), value);
}

void autoOrReal(TomlWriter& out, const char* key, bool is_auto, double value) {
    if (is_auto)
        out.string(key, "auto");
    else
        out.real(key, value);
}
} // namespace

void readFriction(const TableReader& in, const TableRef& t, FrictionSettings& f) {
    if (const toml::node* n = t.get("friction")) {
        f.friction = in.nonNegative(*n, t.path("friction"));
        f.where = in.locate(n, t.path("friction"));
    }
    stiffnessOrAuto(in, t, "tangential_stiffness", "tangential", f.tangential_stiffness_auto, f.tangential_stiffness);
    dampingOrAuto(in, t, "tangential_damping", f.tangential_damping_auto, f.tangential_damping);
    if (const toml::node* n = t.get("rolling_friction")) {
        f.rolling_friction = in.nonNegative(*n, t.path("rolling_friction"));
        f.rolling_where = in.locate(n, t.path("rolling_friction"));
        // Rolling resistance acts on the rotation that only friction gives the disks.
        if (f.rolling_friction > 0.0 && !f.enabled())
            in.fail(n, t.path("rolling_friction"), "needs friction > 0 in the same table (rolling resists the rotation "
                                                   "that friction gives the disks)");
    }
    stiffnessOrAuto(in, t, "rolling_stiffness", "rolling", f.rolling_stiffness_auto, f.rolling_stiffness);
    dampingOrAuto(in, t, "rolling_damping", f.rolling_damping_auto, f.rolling_damping);
}

void writeFriction(TomlWriter& out, const FrictionSettings& f) {
    if (!f.enabled()) return;
    out.real("friction", f.friction);
    autoOrReal(out, "tangential_stiffness", f.tangential_stiffness_auto, f.tangential_stiffness);
    autoOrReal(out, "tangential_damping", f.tangential_damping_auto, f.tangential_damping);
    if (!f.rolling()) return;
    out.real("rolling_friction", f.rolling_friction);
    autoOrReal(out, "rolling_stiffness", f.rolling_stiffness_auto, f.rolling_stiffness);
    autoOrReal(out, "rolling_damping", f.rolling_damping_auto, f.rolling_damping);
}

} // namespace particles::detail::scene_io
