#pragma once
// Numbers in the engine's messages and `info` lines: the shortest iostream form at a given
// number of significant digits (6 unless said).

#include <sstream>
#include <string>

namespace particles::detail {

inline std::string num(double v, int precision = 6) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

} // namespace particles::detail
