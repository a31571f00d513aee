#include "particles/build_info.hpp"

#include <utility>

#include "effects/contact_kernel.hpp"
#include "particles/executor.hpp"
#include "particles/version.hpp"
#include "particles_git_commit.hpp" // generated at build time (cmake/git_commit.cmake)

#ifdef PARTICLES_HAVE_TBB
#include <oneapi/tbb/version.h>
#endif

namespace particles {
namespace {

#if defined(PARTICLES_HAVE_OPENMP) && defined(_OPENMP)
/// The specification a value of _OPENMP (the date of the standard) stands for.
std::string openmpVersion() {
    const long date = _OPENMP;
    constexpr std::pair<long, const char*> kSpecs[] = {
        {201307, "4.0"}, {201511, "4.5"}, {201811, "5.0"}, {202011, "5.1"}, {202111, "5.2"}};
    const char* spec = "3.x or older";
    for (const auto& [since, name] : kSpecs)
        if (date >= since) spec = name;
    return std::string(spec) + " (_OPENMP " + std::to_string(date) + ")";
}
#endif

} // namespace

std::vector<BuildField> coreBuildInfo() {
    std::string backends;
    for (const auto& b : availableBackends()) backends += (backends.empty() ? "" : ",") + b;
    return {
        {"version", kVersion},
        {"git_commit", PARTICLES_GIT_COMMIT},
        {"compiler", PARTICLES_COMPILER},
        {"build_type", PARTICLES_BUILD_TYPE},
        {"backends", backends},
        {"simd", detail::simdBuildInfo()},
#ifdef PARTICLES_HAVE_TBB
        {"tbb", TBB_VERSION_STRING},
#else
        {"tbb", "no"},
#endif
#if defined(PARTICLES_HAVE_OPENMP) && defined(_OPENMP)
        {"openmp", openmpVersion()},
#else
        {"openmp", "no"},
#endif
    };
}

} // namespace particles
