#include "effects/drag.hpp"

#include "core/text.hpp"

namespace particles::detail {

std::string describeDrag(const DragSettings& d) { return "a -= " + num(d.coefficient) + " * v"; }

} // namespace particles::detail
