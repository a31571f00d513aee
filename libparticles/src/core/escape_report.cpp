#include "core/escape_report.hpp"

#include <cmath>
#include <string>

#include "core/text.hpp"
#include "particles/errors.hpp"

namespace particles::detail {

void throwEscape(const Scene& scene, const TimeStepInfo& ts, double dt, std::int64_t id, double x, double y,
                 std::int64_t step, double time) {
    const double W = scene.world_size[0], H = scene.world_size[1];
    std::string what, cause;
    const std::string dt_text = "dt = " + num(dt) + " s" +
                                (ts.steps_per_contact > 0 ? ", " + num(ts.steps_per_contact, 3) + " steps per contact" : "") +
                                (ts.dt_critical > 0 ? ", dt/dt_crit = " + num(dt / ts.dt_critical, 3) : "");
    if (!std::isfinite(x) || !std::isfinite(y)) {
        what = "has a non-finite position (" + num(x) + ", " + num(y) + ")";
        cause = "likely cause: dt too large for the stiffness (" + dt_text + ")";
    } else {
        what = "left the world [0, " + num(W) + "] x [0, " + num(H) + "] at (" + num(x) + ", " + num(y) + ")";
        const int side = x < 0 ? 0 : x > W ? 1 : y < 0 ? 2 : 3;
        static const char* names[4] = {"left", "right", "bottom", "top"};
        if (!scene.walls.enabled || !scene.walls.sides[side])
            cause = std::string("likely cause: there is no wall on the ") + names[side] +
                    " side; add [walls] (sides), make the world larger, or open the side (world.open) to let disks leave";
        else
            cause = std::string("likely cause: it went through the ") + names[side] +
                    " wall: dt too large for walls.stiffness, or faster than the design speed r*sqrt(k/m) (" + dt_text +
                    ")";
    }
    throw SimulationError("particle " + std::to_string(id) + " " + what + " at step " + std::to_string(step) +
                              " (t = " + num(time) + " s); " + cause,
                          id, step);
}

} // namespace particles::detail
