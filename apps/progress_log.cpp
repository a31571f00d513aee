#include "progress_log.hpp"

#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

#include "particles/errors.hpp"

namespace particles::app {

ProgressEvery parseProgressEvery(const std::string& text) {
    char* end = nullptr;
    const double value = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
    const std::string unit = end ? std::string(end) : "";
    if (!(value > 0) || (unit != "s" && unit != "%") || (unit == "%" && value > 100))
        throw ConfigError("--progress-every " + text + ": give seconds (30s) or a percentage of the steps (10%)");
    ProgressEvery every;
    every.seconds = unit == "s" ? value : 0.0;
    every.percent = unit == "%" ? value : 0.0;
    return every;
}

ProgressLog::ProgressLog(ProgressEvery every, std::int64_t first_step, std::int64_t last_step, bool enabled)
    : m_every(every), m_first(first_step), m_last(last_step), m_enabled(enabled && last_step > first_step),
      m_next_percent(every.percent), m_start(std::chrono::steady_clock::now()), m_last_line(m_start) {
    if (!m_enabled) return;
    fmt::print(stderr, "progress: {:>12} {:>6} {:>12} {:>14} {:>10} {:>12} {:>8}\n", "step", "%", "time_s", "kinetic_J",
               "contacts", "steps_per_s", "eta_s");
    std::fflush(stderr);
}

void ProgressLog::update(const Simulation& sim) {
    if (!m_enabled) return;
    const auto now = std::chrono::steady_clock::now();
    const std::int64_t done = sim.step() - m_first, total = m_last - m_first;
    const double percent = 100.0 * static_cast<double>(done) / static_cast<double>(total);
    const bool by_time = m_every.seconds > 0 && std::chrono::duration<double>(now - m_last_line).count() >= m_every.seconds;
    const bool by_percent = m_every.percent > 0 && percent >= m_next_percent - 1e-9;
    if (!by_time && !by_percent) return;
    while (m_every.percent > 0 && m_next_percent <= percent + 1e-9) m_next_percent += m_every.percent;
    m_last_line = now;
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    const Observables o = sim.observables();
    fmt::print(stderr, "progress: {:>12} {:>6.1f} {:>12.6g} {:>14.6g} {:>10} {:>12.4g} {:>8.1f}\n", sim.step(), percent,
               sim.time(), o.kinetic_energy, o.contact_count, rate, eta);
    std::fflush(stderr);
}

} // namespace particles::app
