#pragma once
// The tangential-friction keys that [contacts] and [walls] share (FrictionSettings): friction,
// tangential_stiffness, tangential_damping. Read and written the same way in both tables.

#include <string_view>

#include "io/scene/table_reader.hpp"
#include "io/scene/toml_writer.hpp"

namespace particles::detail::scene_io {

inline constexpr std::string_view kFrictionKeys[] = {"friction", "tangential_stiffness", "tangential_damping"};

/// The keys of kFrictionKeys present in `t` into `f` (the table's other keys are the caller's).
void readFriction(const TableReader& in, const TableRef& t, FrictionSettings& f);

/// The keys, only when friction is on: a frictionless scene's resolved TOML is as before.
void writeFriction(TomlWriter& out, const FrictionSettings& f);

} // namespace particles::detail::scene_io
