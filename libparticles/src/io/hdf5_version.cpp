#include <hdf5.h>

#include "particles/h5md.hpp"

namespace particles {

std::string hdf5Version() {
    unsigned major = 0, minor = 0, release = 0;
    if (H5get_libversion(&major, &minor, &release) < 0) return "unknown";
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

} // namespace particles
