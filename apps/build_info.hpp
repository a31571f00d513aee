#pragma once
// The build info of the `particles` program (issue 16): the libraries' fields and the HDF5 and
// Mesa versions. `--version` prints them, `run` writes them into /h5md/creator and --metrics.

#include <string>
#include <vector>

#include "particles/build_info.hpp"
#include "particles/h5md.hpp"

namespace particles::app {

/// coreBuildInfo(), then hdf5 and mesa ("no" without the renderer).
std::vector<BuildField> programBuildInfo();

/// `particles --version`: "particles <version>", then one "<key>: <value>" line per field of
/// programBuildInfo() after the version, then where the plot scripts are found ("scripts").
std::string versionText();

/// The trajectory header `run` and the sweep worker write: the resolved scene, the engine's
/// backend, threads and dt, the frames' storage and the build info.
RunParameters runParameters(const Scene& scene, const Simulation& sim, const Executor& executor);

} // namespace particles::app
