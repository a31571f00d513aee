#include "io/scene/sides.hpp"

#include <algorithm>
#include <iterator>

namespace particles::detail::scene_io {

std::array<bool, 4> readSides(const TableReader& in, const toml::node& node, const std::string& key,
                              const std::string& what_if_empty) {
    const toml::array& a = in.array(node, key, "an array of \"left\", \"right\", \"bottom\", \"top\"");
    if (a.empty()) in.fail(&node, key, what_if_empty);
    std::array<bool, 4> sides{false, false, false, false};
    for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string ikey = indexed(key, i);
        const std::string_view side = in.choice(*a.get(i), ikey, kSideNames);
        const auto index = static_cast<std::size_t>(std::find(std::begin(kSideNames), std::end(kSideNames), side) -
                                                    std::begin(kSideNames));
        if (sides[index]) {
            // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on the chained operator+.
            std::string what = "\"";
            what.append(side).append("\" is listed twice");
            in.fail(a.get(i), ikey, what);
        }
        sides[index] = true;
    }
    return sides;
}

std::vector<std::string_view> sideNames(const std::array<bool, 4>& sides) {
    std::vector<std::string_view> out;
    for (std::size_t s = 0; s < sides.size(); ++s)
        if (sides[s]) out.push_back(kSideNames[s]);
    return out;
}

} // namespace particles::detail::scene_io
