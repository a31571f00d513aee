#include "terminal.hpp"

#include <cstdio>
#include <unistd.h>

#include <fmt/core.h>

namespace particles::app {

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void onStopSignal(int signal) {
    if (g_stop_signal != 0) {
        // Second Ctrl-C: the user means it.
        std::signal(signal, SIG_DFL);
        std::raise(signal);
    }
    g_stop_signal = signal;
}
} // namespace

bool stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void installStopHandlers() {
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
}
bool stopRequested() { return g_stop_signal != 0; }
int stopSignal() { return g_stop_signal; }

ProgressBar::ProgressBar(std::string label, std::int64_t total, bool enabled)
    : m_label(std::move(label)), m_total(total), m_enabled(enabled && total > 0),
      m_start(std::chrono::steady_clock::now()), m_last(m_start) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(std::int64_t done) {
    if (!m_enabled) return;
    const auto now = std::chrono::steady_clock::now();
    if (m_drawn && now - m_last < std::chrono::milliseconds(100) && done < m_total) return;
    m_last = now;
    m_drawn = true;
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    const double fraction = static_cast<double>(done) / static_cast<double>(m_total);
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    const double left = rate > 0 ? (m_total - done) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    fmt::print(stderr, "\r{} [{}] {:3.0f}% {}/{} {:.3g}/s, {:.0f} s left   ", m_label, bar, 100 * fraction, done,
               m_total, rate, left);
    std::fflush(stderr);
}

void ProgressBar::finish() {
    if (m_enabled && m_drawn) {
        fmt::print(stderr, "\n");
        m_drawn = false;
    }
}

} // namespace particles::app
