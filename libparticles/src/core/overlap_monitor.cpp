#include "core/overlap_monitor.hpp"

#include "core/text.hpp"

namespace particles::detail {

void OverlapMonitor::warn(const std::string& who, double delta, std::int64_t step, double time) {
    std::string msg = (step == 0 ? "at spawn, " : "at step " + std::to_string(step) + " (t = " + num(time) + " s), ") +
                      who + " overlap by " + num(delta, 4) + " = " + num(100.0 * delta / m_r_min, 3) +
                      " % of the smallest radius (warning above " + num(100.0 * m_fraction, 3) + " %)";
    if (step == 0)
        msg += ": add [relax] to remove deep overlaps before the run";
    else
        msg += ": impacts faster than the design speed " + num(m_design_speed, 4) +
               " m/s (1 % overlap) or a load too heavy for the stiffness; raise the stiffness (k >= m_eff*(v/(0.01*R))^2) "
               "or lower the speeds";
    m_warnings.push_back(msg);
}

} // namespace particles::detail
