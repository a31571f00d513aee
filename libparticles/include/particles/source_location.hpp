#pragma once
/// Where a scene value came from (file, line, dotted key), for the messages of the parser and of
/// every check made after parsing.

#include <string>

#include "particles/export.hpp"

namespace particles {

/// Where a value came from, for error messages raised after parsing (at spawn time, say).
/// A value that came from a `--set` override has file "--set KEY=VALUE" (the override as given)
/// and line 0, so messages name the override instead of a line of the file.
struct PARTICLES_API SourceLocation {
    std::string file;  ///< scene file path as given, or "--set KEY=VALUE"
    int line = 0;      ///< 1-based; 0 when unknown or from --set
    std::string key;   ///< dotted key, e.g. "particles[1].file"
    /// "file:line: key" ("file: key" when line is 0), the prefix of every scene message, so
    /// `where.str() + ": what is wrong"` reads like the parser's own errors.
    std::string str() const;
};

} // namespace particles
