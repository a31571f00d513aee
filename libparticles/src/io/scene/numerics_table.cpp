// [numerics]: how a step is computed (state form, dashpot velocity, sqrt, response, integrator),
// with the combinations that cannot work rejected here. Not an effect: always written.
#include "io/scene/scene_tables.hpp"

#include <algorithm>
#include <type_traits>

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"state", "dashpot_velocity", "sqrt", "response",
                                      "integrator"};
// In the order of the enums in scene.hpp.
constexpr std::string_view kStateNames[] = {"displacement", "absolute"};
constexpr std::string_view kDashpotNames[] = {"lagged", "extrapolated"};
constexpr std::string_view kSqrtNames[] = {"exact", "rsqrt", "rsqrt_cancellation_free",
                                           "rsqrt_newton"};
constexpr std::string_view kResponseNames[] = {"force", "impulse"};
constexpr std::string_view kIntegratorNames[] = {"position_verlet", "velocity_verlet",
                                                 "symplectic_euler"};

// depends on: [time] (stateConflict reads time.precision).
void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "numerics");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    NumericsSettings& m = scene.numerics;
    auto pick = [&](const char* key, Names names, auto& out) {
        const toml::node* n = t.get(key);
        if (n == nullptr) return;
        const std::string_view name = in.choice(*n, t.path(key), names);
        out = static_cast<std::remove_reference_t<decltype(out)>>(
            std::find(names.begin(), names.end(), name) - names.begin());
    };
    pick("state", kStateNames, m.state);
    pick("dashpot_velocity", kDashpotNames, m.dashpot_velocity);
    pick("sqrt", kSqrtNames, m.sqrt);
    pick("response", kResponseNames, m.response);
    pick("integrator", kIntegratorNames, m.integrator);
    // The extrapolated default needs position Verlet's displacement form and the force
    // response; a scene that names another keeps the lagged velocity unless it asks otherwise.
    if (t.get("dashpot_velocity") == nullptr && (m.integrator != Integrator::PositionVerlet ||
                                                 m.state == StateForm::Absolute ||
                                                 m.response == CollisionResponse::Impulse))
        m.dashpot_velocity = DashpotVelocity::Lagged;
    // The other integrators keep a velocity, not x_prev: neither the seed's absolute form nor
    // an extrapolation from a_prev (which velocity Verlet's second kick already is) applies.
    if (m.integrator != Integrator::PositionVerlet) {
        if (m.state == StateForm::Absolute)
            in.fail(t.get("state"), t.path("state"),
                    "\"absolute\" needs integrator = \"position_verlet\" (the others keep a "
                    "velocity, not x_prev)");
        if (m.dashpot_velocity == DashpotVelocity::Extrapolated)
            in.fail(t.get("dashpot_velocity"), t.path("dashpot_velocity"),
                    "\"extrapolated\" needs integrator = \"position_verlet\"");
    }
    if (m.state == StateForm::Absolute && m.dashpot_velocity == DashpotVelocity::Extrapolated)
        in.fail(t.get("dashpot_velocity"), t.path("dashpot_velocity"),
                "\"extrapolated\" needs state = \"displacement\" (the absolute form keeps x_prev, not a_prev)");
    if (const std::string why = stateConflict(scene.time.precision, m.state); !why.empty())
        in.fail(t.get("state"), t.path("state"), why);
    // An impulse changes the velocity the dashpots see; the extrapolated one is derived from
    // d and a_prev, so the change would be lost.
    if (m.response == CollisionResponse::Impulse &&
        m.dashpot_velocity == DashpotVelocity::Extrapolated)
        in.fail(t.get("response"), t.path("response"),
                "\"impulse\" needs dashpot_velocity = \"lagged\"");
}

void write(TomlWriter& out, const Scene& scene) {
    const NumericsSettings& m = scene.numerics;
    out.header("numerics");
    out.string("state", toString(m.state));
    out.string("dashpot_velocity", toString(m.dashpot_velocity));
    out.string("sqrt", toString(m.sqrt));
    out.string("response", toString(m.response));
    out.string("integrator", toString(m.integrator));
}

} // namespace

extern const SceneTable kNumericsTable{
    .name = "numerics", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
