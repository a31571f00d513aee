#pragma once
// Terminal helpers: a progress bar on stderr (only when stderr is a terminal) and a stop flag
// set by SIGINT/SIGTERM, so that a run interrupted by the user ends cleanly with its file whole.

#include <chrono>
#include <csignal>
#include <cstdint>
#include <string>

namespace particles::app {

bool stderrIsTerminal();

/// Installs SIGINT/SIGTERM handlers that set stopRequested(); a second signal kills at once.
void installStopHandlers();
bool stopRequested();
int stopSignal();

class ProgressBar {
public:
    ProgressBar(std::string label, std::int64_t total, bool enabled);
    ~ProgressBar();
    /// Redraws at most ~10 times a second.
    void update(std::int64_t done);
    void finish();

private:
    std::string m_label;
    std::int64_t m_total;
    bool m_enabled;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start, m_last;
};

} // namespace particles::app
