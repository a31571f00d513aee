#pragma once
/// "Did you mean": the hints an unknown table or key gets. They look through the registry of
/// tables (scene_tables.hpp), so a new table's keys are suggested without being listed here.
///
/// detail::editDistance() and detail::closestName() (declared in io/scene_parser.hpp, used by
/// the command line too) are defined in key_suggestions.cpp.

#include "io/scene/table_reader.hpp"

#include <string>
#include <string_view>

namespace particles::detail::scene_io {

/// detail::closestName() over a span of names.
std::string closestIn(std::string_view name, Names candidates);

/// What is wrong with a root entry `name` that names no table: "unknown table; did you mean
/// 'contacts'?", "unknown top-level key; did you mean 'time.dt'?" (a key written above every
/// header), or the list of tables when nothing is close.
std::string unknownRootMessage(const std::string& name, bool is_table);

/// "unknown key; did you mean 'x'?" (x among `close_names`), else the best hint there is: the key
/// names a table ("[gravity] is a table of its own"), or belongs in other tables ("it belongs in
/// [contacts] or [walls]"), or the list of `allowed` keys.
std::string unknownKeyMessage(const std::string& name, Names allowed, Names close_names);

} // namespace particles::detail::scene_io
