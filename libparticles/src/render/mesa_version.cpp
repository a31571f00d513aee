#include "particles/render.hpp"

namespace particles {

std::string mesaVersion() { return PARTICLES_MESA_VERSION; }

} // namespace particles
