#pragma once
// The friction keys that [contacts], [walls] and [[segments]] share (FrictionSettings): friction,
// tangential_stiffness, tangential_damping, rolling_friction, rolling_stiffness, rolling_damping.
// Read and written the same way in every table.

#include <string_view>

#include "io/scene/table_reader.hpp"
#include "io/scene/toml_writer.hpp"

namespace particles::detail::scene_io {

inline constexpr std::string_view kFrictionKeys[] = {"friction",         "tangential_stiffness", "tangential_damping",
                                                     "rolling_friction", "rolling_stiffness",    "rolling_damping"};

/// The keys of kFrictionKeys present in `t` into `f` (the table's other keys are the caller's).
void readFriction(const TableReader& in, const TableRef& t, FrictionSettings& f);

/// The keys, only when friction is on (the rolling ones only when rolling_friction > 0): a scene
/// without them resolves to the TOML of before.
void writeFriction(TomlWriter& out, const FrictionSettings& f);

} // namespace particles::detail::scene_io
