#pragma once
/// Internals of the scene parser (io/scene_parser.cpp and the tables in io/scene/), exposed for
/// its tests and for other front ends that want the same "did you mean" (the command line's option
/// and subcommand names). editDistance() and closestName() are defined in
/// scene/key_suggestions.cpp, formatTomlFloat() and quoteTomlString() in scene/toml_writer.cpp.
///
/// The parser itself is `particles::parseScene()` / `loadScene()` / `sceneToToml()` in
/// include/particles/scene.hpp; nothing here is part of the public API.

#include <string>
#include <string_view>
#include <vector>

namespace particles::detail {

/// Optimal-string-alignment distance between `a` and `b`: Levenshtein (insert, delete,
/// substitute) plus the swap of two adjacent characters, each costing 1. ASCII letters compare
/// case-insensitively, so "Stiffness" is at distance 0 from "stiffness".
int editDistance(std::string_view a, std::string_view b);

/// The candidate closest to `name` when it is close enough to be a plausible typo of it (distance
/// ≤ 2, and at most half the candidate's length, so "x" does not suggest "dt"); "" otherwise. Ties
/// go to the earlier candidate.
std::string closestName(std::string_view name, const std::vector<std::string_view>& candidates);

/// The shortest text that TOML reads back as exactly `value` (std::to_chars shortest round trip),
/// always in float syntax: 1.0, 0.1, 1e-300, -0.0. Non-finite values give inf, -inf, nan.
///
/// Why not toml++'s own printer: the Debian build of toml++ 3.3 is compiled without floating-point
/// <charconv> (TOML_FLOAT_CHARCONV = 0 on GCC), so it prints 17 significant digits:
/// 0.1 → 0.10000000000000001. That reads back exactly but is unpleasant in a resolved scene.
std::string formatTomlFloat(double value);

/// `text` as a TOML basic string: quoted, with `"`, `\` and control characters escaped. Bytes ≥ 0x80
/// pass through unchanged (TOML text is UTF-8).
std::string quoteTomlString(std::string_view text);

} // namespace particles::detail
