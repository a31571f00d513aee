#pragma once
/// Internal to particles::render: a file that appears under its final name only when whole.
///
/// Bytes go to a hidden temporary file in the same folder (".NAME.partial-PID-K"), so the final
/// rename() is atomic on the same file system; an OutputFile destroyed before commit() removes
/// its temporary file. Errors (a full disk, a folder that cannot be written) throw IoError with
/// the system's reason.

#include <cstddef>
#include <string>

namespace particles::detail {

/// A fresh temporary name beside `final_path` (nothing is created).
std::string temporaryPathFor(const std::string& final_path);

class OutputFile {
public:
    explicit OutputFile(std::string final_path);
    ~OutputFile();
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    void write(const void* data, std::size_t size);
    /// Closes and renames to the final name.
    void commit();

private:
    std::string m_final, m_temporary;
    int m_fd = -1;
};

} // namespace particles::detail
