// libFuzzer target: the --set KEY=VALUE grammar (each input line an override of a small scene)
// and the sweep's --vary KEY=V1,V2,… grammar (each line an axis). Bad input must be a
// ConfigError, never a crash or another exception.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "particles/scene.hpp"
#include "sweep/sweep_plan.hpp"

namespace {
constexpr const char* kBase = "[world]\nsize = [10.0, 10.0]\n\n[time]\ndt = 1e-4\nsteps = 10\n\n"
                              "[[particles]]\ncount = 10\nradius = 0.1\nspawn = \"random\"\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line) && lines.size() < 16;) lines.push_back(line);
    try {
        static_cast<void>(particles::parseScene(kBase, "base.toml", lines));
    } catch (const particles::ConfigError&) {
    }
    for (const std::string& line : lines) {
        try {
            static_cast<void>(particles::app::sweep::parseVary(line));
        } catch (const particles::ConfigError&) {
        }
    }
    return 0;
}
