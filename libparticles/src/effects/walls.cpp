#include "effects/walls.hpp"

#include "core/text.hpp"

namespace particles::detail {

std::string describeWalls(const WallSettings& w) {
    static const char* names[4] = {"left", "right", "bottom", "top"};
    std::string sides;
    for (int k = 0; k < 4; ++k) {
        if (!w.sides[k]) continue;
        if (!sides.empty()) sides += ',';
        sides += names[k];
    }
    return sides + ": k = " + num(w.stiffness) + ", c = " + num(w.damping) + (w.clamp ? ", clamped" : "");
}

} // namespace particles::detail
