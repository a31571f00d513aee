#pragma once
// The world's four sides by name, in the order of WallSettings::sides and Scene::open_sides:
// [walls].sides and world.open read and write them the same way.

#include "io/scene/table_reader.hpp"

namespace particles::detail::scene_io {

inline constexpr std::string_view kSideNames[] = {"left", "right", "bottom", "top"};

/// An array of distinct side names ("left", …) as flags; `what_if_empty` is the message for [].
std::array<bool, 4> readSides(const TableReader& in, const toml::node& node, const std::string& key,
                              const std::string& what_if_empty);

/// The names of the set flags, in side order.
std::vector<std::string_view> sideNames(const std::array<bool, 4>& sides);

} // namespace particles::detail::scene_io
