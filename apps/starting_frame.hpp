#pragma once
// What `spawn = "file"` reads, for `run` and the sweep worker: a GSD file through Debian's
// python3-gsd (scripts/import-gsd converts its last frame to a one-frame H5MD file, read and
// removed here), else readStartingFrame() (an H5MD file, a LAMMPS data file by its extension).

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>
#include <unistd.h>

#include "particles/errors.hpp"
#include "particles/h5md.hpp"
#include "plot_scripts.hpp"

namespace particles::app {

inline LoadedFrame loadStartingFrame(const std::string& path, FrameFileFormat format) {
    namespace fs = std::filesystem;
    if (format == FrameFileFormat::Auto) format = startingFrameFormat(path);
    if (format != FrameFileFormat::Gsd) return readStartingFrame(path, format);
    const auto script = findScript("import-gsd", "PARTICLES_IMPORT_GSD");
    if (script.empty()) throw IoError("'" + path + "': scripts/import-gsd not found (set PARTICLES_IMPORT_GSD)");
    static std::atomic<int> serial{0};
    const fs::path converted = fs::temp_directory_path() / ("particles-gsd-" + std::to_string(::getpid()) + "-" +
                                                           std::to_string(serial++) + ".h5");
    struct Removed {
        fs::path file;
        ~Removed() {
            std::error_code ec;
            fs::remove(file, ec);
        }
    } removed{converted};
    if (runShell("/usr/bin/python3 " + shellQuote(script.string()) + " " + shellQuote(path) + " " +
                 shellQuote(converted.string())) != 0)
        throw IoError("'" + path + "': not read (scripts/import-gsd failed: its message is above)");
    return readLastFrame(converted.string());
}

} // namespace particles::app
