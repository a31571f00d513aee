#include "build_info.hpp"

#include <fmt/core.h>

#include "particles/version.hpp"
#include "plot_scripts.hpp"
#ifdef PARTICLES_HAVE_RENDER
#include "particles/render.hpp"
#endif

namespace particles::app {

std::vector<BuildField> programBuildInfo() {
    std::vector<BuildField> fields = coreBuildInfo();
    fields.emplace_back("hdf5", hdf5Version());
#ifdef PARTICLES_HAVE_RENDER
    fields.emplace_back("mesa", mesaVersion());
#else
    fields.emplace_back("mesa", "no");
#endif
    return fields;
}

std::string versionText() {
    std::string text = fmt::format("particles {}\n", kVersion);
    for (const auto& [key, value] : programBuildInfo())
        if (key != "version") text += fmt::format("{}: {}\n", key, value);
    const auto script = findScript("plot-scaling", "PARTICLES_PLOT_SCALING");
    text += fmt::format("scripts: {}", script.empty() ? std::string("not found") : script.parent_path().string());
    return text;
}

RunParameters runParameters(const Scene& scene, const Simulation& sim, const Executor& executor) {
    return particles::runParameters(scene, sim, executor, programBuildInfo());
}

} // namespace particles::app
