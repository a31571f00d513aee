#pragma once
// `run`'s progress for batch jobs (Slurm, Snakemake, CI logs): when stderr is not a terminal,
// a line every N seconds or every K % of the steps (--progress-every), like LAMMPS's thermo
// output: step, simulated time, kinetic energy, contacts, steps/s, ETA. A terminal gets the
// progress bar instead (terminal.hpp).

#include <chrono>
#include <cstdint>
#include <string>

#include "particles/simulation.hpp"

namespace particles::app {

/// When a line is due: every `seconds` of wall time, or every `percent` % of the steps.
struct ProgressEvery {
    double seconds = 0.0;
    double percent = 10.0;
};
/// "30s" or "10%" (a positive number and its unit); throws ConfigError naming --progress-every.
ProgressEvery parseProgressEvery(const std::string& text);

class ProgressLog {
public:
    /// Prints the header line at once when enabled.
    ProgressLog(ProgressEvery every, std::int64_t first_step, std::int64_t last_step, bool enabled);
    /// Prints a line when one is due (reads the observables only then).
    void update(const Simulation& sim);

private:
    ProgressEvery m_every;
    std::int64_t m_first, m_last;
    bool m_enabled;
    double m_next_percent;
    std::chrono::steady_clock::time_point m_start, m_last_line;
};

} // namespace particles::app
