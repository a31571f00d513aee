#include "core/overlap_monitor.hpp"

#include <string>

#include "core/text.hpp"

namespace particles::detail {
namespace {

/// `percent` with 3 significant digits, or as many more (up to 17) as it takes for the text to
/// read above `limit`: an overlap of 10.004 % is "10.004 %", never "10 % (warning above 10 %)".
std::string percentAbove(double percent, double limit) {
    for (int digits = 3; digits < 17; ++digits) {
        const std::string text = num(percent, digits);
        if (std::stod(text) > limit) return text;
    }
    return num(percent, 17);
}

} // namespace

void OverlapMonitor::warn(const std::string& who, double delta, std::int64_t step, double time) {
    const std::string limit = num(100.0 * m_fraction);
    std::string msg = (step == 0 ? "at spawn, " : "at step " + std::to_string(step) + " (t = " + num(time) + " s), ") +
                      who + " overlap by " + num(delta, 4) + " = " + percentAbove(100.0 * delta / m_r_min, std::stod(limit)) +
                      " % of the smallest radius (warning above " + limit + " %)";
    if (step == 0)
        msg += ": add [relax] to remove deep overlaps before the run";
    else
        msg += ": impacts faster than the design speed " + num(m_design_speed, 4) +
               " m/s (1 % overlap) or a load too heavy for the stiffness; raise the stiffness (k >= m_eff*(v/(0.01*R))^2) "
               "or lower the speeds";
    m_warnings.push_back(msg);
}

} // namespace particles::detail
