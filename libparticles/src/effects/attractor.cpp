#include "effects/attractor.hpp"

#include "core/text.hpp"

namespace particles::detail {

std::string describeAttractor(const AttractorSettings& a) {
    return std::to_string(a.path.size()) + " keyframes, radius " + num(a.radius) + ", strength " + num(a.strength);
}

std::array<double, 2> attractorPosition(const AttractorSettings& a, double t) {
    const auto& path = a.path;
    if (t <= path.front()[0]) return {path.front()[1], path.front()[2]};
    for (std::size_t k = 1; k < path.size(); ++k) {
        if (t <= path[k][0]) {
            const double u = (t - path[k - 1][0]) / (path[k][0] - path[k - 1][0]);
            return {path[k - 1][1] + u * (path[k][1] - path[k - 1][1]), path[k - 1][2] + u * (path[k][2] - path[k - 1][2])};
        }
    }
    return {path.back()[1], path.back()[2]};
}

} // namespace particles::detail
