#pragma once
// OverlapMonitor (docs/numerics.md H5): the deepest overlap of every step over the effects that
// have one (contacts, walls, segments), the deepest of the run, and the warnings. A warning is
// raised past contacts.overlap_warning × R_min, once and then at every doubling, so a run is never
// silent about it and never floods its log.

#include <cstdint>
#include <string>
#include <vector>

#include "particles/simulation.hpp"

namespace particles::detail {

class OverlapMonitor {
public:
    OverlapMonitor() = default;
    /// threshold = overlap_warning × r_min (unit: m); design_speed from the time-step analysis.
    OverlapMonitor(double warning_fraction, double r_min, double design_speed)
        : m_fraction(warning_fraction), m_r_min(r_min), m_threshold(warning_fraction * r_min),
          m_design_speed(design_speed) {}

    /// Records this step's deepest overlap; true when a warning must name what overlaps.
    bool observe(double delta, std::int64_t step) {
        if (delta > m_seen) {
            m_seen = delta;
            m_seen_step = step;
        }
        if (!(m_threshold > 0) || delta <= m_threshold) return false;
        ++m_steps_over;
        if (delta <= 2.0 * m_warned) return false;
        m_warned = delta;
        return true;
    }
    /// The warning for the overlap observe() accepted; `who` is "particles 3 and 7" or the like.
    void warn(const std::string& who, double delta, std::int64_t step, double time);

    std::vector<std::string> take() {
        std::vector<std::string> out;
        out.swap(m_warnings);
        return out;
    }
    double seen() const { return m_seen; }
    std::int64_t seenStep() const { return m_seen_step; }

    /// What the monitor has recorded so far, for a checkpoint.
    OverlapHistory history() const { return {m_seen, m_seen_step, m_warned, m_steps_over}; }
    /// Continues from a checkpoint's record (a resumed run, or a step back): the deepest overlap
    /// and the warned level are the run's so far, so the next warning is the one the run would
    /// have raised anyway. Warnings not yet taken are dropped: they belong to steps after the
    /// checkpoint, which will be observed (and warned about) again.
    void restore(const OverlapHistory& history) {
        m_seen = history.deepest;
        m_seen_step = history.deepest_step;
        m_warned = history.warned;
        m_steps_over = history.steps_over;
        m_warnings.clear();
    }

private:
    double m_fraction = 0.1, m_r_min = 0.0, m_threshold = 0.0, m_design_speed = 0.0;
    double m_seen = 0.0, m_warned = 0.0;
    std::int64_t m_seen_step = 0, m_steps_over = 0;
    std::vector<std::string> m_warnings;
};

} // namespace particles::detail
