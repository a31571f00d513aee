#pragma once
/// @file
/// What this build of the libraries is: `particles --version`, the trajectory's /h5md/creator
/// attributes and `run --metrics` carry the same fields (docs/library.md, "Build info").

#include <string>
#include <utility>
#include <vector>

#include "particles/export.hpp"

namespace particles {

/// One field of the build info: a key (`git_commit`, `hdf5`, …) and its value ("unknown" or
/// "none" rather than empty).
using BuildField = std::pair<std::string, std::string>;

/// The fields particles::core knows, in this order: version, git_commit (of the source tree when
/// it was built, or "unknown" outside a git tree), compiler, build_type, backends (those compiled
/// in, comma-separated), simd (the SIMD targets compiled in: "none" today), tbb and openmp (the
/// versions compiled against, or "no" when the backend is not built).
PARTICLES_API std::vector<BuildField> coreBuildInfo();

} // namespace particles
