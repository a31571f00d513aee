#pragma once
// Finding and running the matplotlib scripts of scripts/ from a subcommand (`scale --plot`,
// `accuracy`). Plots are made by Debian's /usr/bin/python3, which has matplotlib.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace particles::app {

/// scripts/<name>: $<env_var>, else beside an installed binary (../share/particles/scripts/,
/// cmake/install.cmake), else in a source tree above the binary (build/<dir>/apps/particles).
/// Empty when not found.
inline std::filesystem::path findScript(const std::string& name, const char* env_var) {
    namespace fs = std::filesystem;
    if (const char* env = std::getenv(env_var)) return env;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return {};
#ifdef PARTICLES_INSTALLED_SCRIPTS
    const fs::path installed = exe.parent_path() / PARTICLES_INSTALLED_SCRIPTS / name;
    if (fs::exists(installed, ec)) return installed.lexically_normal();
#endif
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.parent_path(); dir = dir.parent_path()) {
        const fs::path candidate = dir / "scripts" / name;
        if (fs::exists(candidate, ec)) return candidate;
    }
#ifdef PARTICLES_SOURCE_SCRIPTS
    // A build tree outside the source tree (cmake -S . -B /elsewhere): the sources it was built from.
    if (const fs::path built_from = fs::path(PARTICLES_SOURCE_SCRIPTS) / name; fs::exists(built_from, ec)) return built_from;
#endif
    return {};
}

/// A single-quoted shell word.
inline std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

/// std::system's exit status: the command's, -1 when it could not run, 128 when it was killed.
inline int runShell(const std::string& command) {
    const int raw = std::system(command.c_str());
    return raw == -1 ? -1 : WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
}

} // namespace particles::app
