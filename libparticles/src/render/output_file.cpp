#include "render/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "particles/errors.hpp"

namespace particles::detail {
namespace {

std::string reason() { return std::strerror(errno); }

} // namespace

std::string temporaryPathFor(const std::string& final_path) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path path(final_path);
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "." + string.
    std::string name(1, '.');
    name.append(path.filename().string()).append(".partial-").append(std::to_string(::getpid()));
    name.append("-").append(std::to_string(counter.fetch_add(1)));
    return (path.parent_path() / name).string();
}

OutputFile::OutputFile(std::string final_path) : m_final(std::move(final_path)), m_temporary(temporaryPathFor(m_final)) {
    m_fd = ::open(m_temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (m_fd < 0) throw IoError("cannot write '" + m_final + "': " + reason());
}

OutputFile::~OutputFile() {
    if (m_fd >= 0) ::close(m_fd);
    if (!m_temporary.empty()) ::unlink(m_temporary.c_str());
}

void OutputFile::write(const void* data, std::size_t size) {
    const auto* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(m_fd, p, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw IoError("cannot write '" + m_final + "': " + reason());
        }
        p += n;
        size -= static_cast<std::size_t>(n);
    }
}

void OutputFile::commit() {
    const int fd = m_fd;
    m_fd = -1;
    if (::close(fd) != 0) throw IoError("cannot write '" + m_final + "': " + reason());
    if (std::rename(m_temporary.c_str(), m_final.c_str()) != 0)
        throw IoError("cannot move '" + m_temporary + "' to '" + m_final + "': " + reason());
    m_temporary.clear();
}

} // namespace particles::detail
