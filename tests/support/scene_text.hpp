#pragma once
// Scene text for the tests: a file's contents, a line replaced, and the fast gas that the
// neighbour-list and contact-kernel tests both run.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace particles::test {

inline std::string readFile(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

/// `key = old` replaced by `key = value` in the TOML text (the key must be there).
inline std::string withLine(std::string toml, const std::string& old_line, const std::string& new_line) {
    const std::size_t at = toml.find(old_line);
    if (at == std::string::npos) {
        ADD_FAILURE() << "no line " << old_line;
        return toml;
    }
    return toml.replace(at, old_line.size(), new_line);
}

/// A dense elastic gas: σ = 100 m/s per component, dt = 2e-4 s: the typical disk moves 0.03 m
/// a step, a diameter (0.6–1.2 m) in 20 to 40 steps; the fast tail several times that.
inline std::string gasScene(const char* precision) {
    return std::string(R"([world]
size = [40.0, 40.0]
[time]
dt = 2e-4
steps = 1
precision = ")") + precision + R"("
[[particles]]
spawn = "hex"
count = 600
radius = [0.3, 0.6]
spacing = 1.4
velocity = [0.0, 0.0]
velocity_spread = 100.0
region = [0.0, 0.0, 40.0, 40.0]
[contacts]
stiffness = 1e6
[walls]
stiffness = 1e6
)";
}

} // namespace particles::test
