#include "effects/gravity.hpp"

#include "core/text.hpp"

namespace particles::detail {

std::string describeGravity(const GravitySettings& g) {
    if (!g.enabled) return {};
    return "; gravity [" + num(g.acceleration[0]) + ", " + num(g.acceleration[1]) + "]";
}

} // namespace particles::detail
