#pragma once
// What every export writer shares: an output file that appears whole or not at all, and numbers
// written so that they read back to the same double.

#include <charconv>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <unistd.h>

#include "particles/errors.hpp"

namespace particles::detail {

/// The shortest text that reads back as `value` exactly (std::to_chars).
inline std::string exactText(double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

/// Runs `write(stream)` into a temporary file beside `path`, then renames it to `path`: a failure
/// (an exception from `write`, a full disk) removes the temporary and leaves `path` as it was.
template <class Write>
void writeFileAtomically(const std::string& path, Write&& write) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    std::string name = target.filename().string(); // appended to, not `"." + name`: GCC 12's bogus -Wrestrict
    name.insert(0, 1, '.');
    name += ".part";
    name += std::to_string(::getpid());
    const fs::path temporary = target.parent_path() / name;
    std::error_code ec;
    try {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("cannot write '" + path + "': cannot create a file in its folder");
        write(out);
        out.flush();
        if (!out) throw IoError("cannot write '" + path + "': the write failed (disk full?)");
        out.close();
        fs::rename(temporary, target, ec);
        if (ec) throw IoError("cannot write '" + path + "': " + ec.message());
    } catch (...) {
        fs::remove(temporary, ec);
        throw;
    }
}

} // namespace particles::detail
