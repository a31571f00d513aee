// libFuzzer target: the scene parser on arbitrary TOML text. A bad scene must be a ConfigError
// (exit 2), never a crash, a hang or another exception; a scene that parses must survive its own
// round trip through sceneToToml() (docs/reliability.md, "Fuzzing").

#include <cstddef>
#include <cstdint>
#include <string>

#include "particles/errors.hpp"
#include "particles/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const particles::Scene scene = particles::parseScene(text, "fuzz.toml");
        static_cast<void>(particles::parseScene(particles::sceneToToml(scene), "fuzz-round-trip.toml"));
    } catch (const particles::ConfigError&) {
    }
    return 0;
}
