// libFuzzer target: the readers of starting and resume files on arbitrary bytes, written to a
// file first (HDF5 reads files): readLastFrame() (render --from, spawn = "file"), readResumeData()
// (--resume) and readLammpsData() (spawn = "file" of a LAMMPS data file). A bad file must be an
// IoError (exit 1) or a ConfigError, never a crash, a hang or an allocation storm.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "particles/errors.hpp"
#include "particles/h5md.hpp"

namespace {

const std::string& scratch(const char* extension) {
    static const std::string h5 = "/tmp/particles-fuzz-" + std::to_string(::getpid()) + ".h5";
    static const std::string data = "/tmp/particles-fuzz-" + std::to_string(::getpid()) + ".data";
    return std::string(extension) == "h5" ? h5 : data;
}

template <class Read>
void expectOnlyInputErrors(Read&& read) {
    try {
        read();
    } catch (const particles::IoError&) {
    } catch (const particles::ConfigError&) {
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // The first byte picks the reader, so that one corpus serves both formats.
    if (size == 0) return 0;
    const bool lammps = (data[0] & 1) != 0;
    const std::string& path = scratch(lammps ? "data" : "h5");
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data + 1),
                                                                   static_cast<std::streamsize>(size - 1));
    if (lammps) {
        expectOnlyInputErrors([&] { particles::readLammpsData(path); });
    } else {
        expectOnlyInputErrors([&] { particles::readLastFrame(path); });
        expectOnlyInputErrors([&] { particles::readResumeData(path); });
    }
    std::remove(path.c_str());
    return 0;
}
