#pragma once
/// Internal to particles::h5md: RAII ownership of HDF5 identifiers, and the error reporting that
/// turns a failed HDF5 call into a particles::IoError naming the file and what failed.
///
/// Contract
/// - Every identifier lives in a Handle<Close> from the moment HDF5 returns it, so an exception
///   thrown anywhere closes everything opened so far. Handles are declared after the File they
///   belong to, so they close first (reverse declaration order).
/// - Every call whose result matters goes through Hdf5Context::check(): on failure it throws
///   IoError("cannot <what> '<object>' in '<file>' (HDF5: <innermost description>)"). The
///   description is taken from HDF5's error stack before anything else can clear it.
/// - HDF5 prints its error stack to stderr by default. Each public entry point holds an
///   ErrorPrintingOff for its duration: printing is off for the calling thread (the Debian build
///   is thread-safe, so the setting is per thread) and the host's own setting is restored after.
///
/// HDF5 stays out of every public header: only the two .cpp files of particles::h5md (and the
/// tests, which check the layout with the raw C API) include this one.

#include <fcntl.h>
#include <hdf5.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "particles/errors.hpp"

namespace particles::detail {

/// Owns one HDF5 identifier and closes it with `Close` (H5Fclose, H5Dclose, …).
template <herr_t (*Close)(hid_t)>
class Handle {
public:
    Handle() noexcept = default;
    explicit Handle(hid_t id) noexcept : m_id(id) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept : m_id(std::exchange(other.m_id, H5I_INVALID_HID)) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            m_id = std::exchange(other.m_id, H5I_INVALID_HID);
        }
        return *this;
    }
    ~Handle() { reset(); }

    hid_t get() const noexcept { return m_id; }
    bool valid() const noexcept { return m_id >= 0; }

    /// Closes now, ignoring failure (destructors, error paths).
    void reset() noexcept { static_cast<void>(close()); }
    /// Closes now and returns HDF5's status: closing a file writes what is still cached.
    herr_t close() noexcept {
        const herr_t status = m_id >= 0 ? Close(m_id) : 0;
        m_id = H5I_INVALID_HID;
        return status;
    }

private:
    hid_t m_id = H5I_INVALID_HID;
};

using File = Handle<H5Fclose>;
using Group = Handle<H5Gclose>;
using Dataset = Handle<H5Dclose>;
using Dataspace = Handle<H5Sclose>;
using Datatype = Handle<H5Tclose>;
using Attribute = Handle<H5Aclose>;
using PropertyList = Handle<H5Pclose>;
using Object = Handle<H5Oclose>;

/// Switches HDF5's automatic error printing off for the calling thread while alive.
class ErrorPrintingOff {
public:
    ErrorPrintingOff() noexcept {
        m_saved = H5Eget_auto2(H5E_DEFAULT, &m_function, &m_data) >= 0;
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~ErrorPrintingOff() {
        if (m_saved) H5Eset_auto2(H5E_DEFAULT, m_function, m_data);
    }
    ErrorPrintingOff(const ErrorPrintingOff&) = delete;
    ErrorPrintingOff& operator=(const ErrorPrintingOff&) = delete;

private:
    H5E_auto2_t m_function = nullptr;
    void* m_data = nullptr;
    bool m_saved = false;
};

/// The innermost description on HDF5's error stack (where the failure was detected), or "".
inline std::string hdf5ErrorDescription() {
    std::string description;
    auto walker = [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
        if (n == 0 && error != nullptr && error->desc != nullptr)
            *static_cast<std::string*>(out) = error->desc;
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walker, &description);
    // The sec2 driver's "file write failed: time = …\n, filename = …, errno = 30, error message =
    // 'Read-only file system', buf = …": keep what failed and the system's reason (issue 18).
    const std::size_t reason = description.find("error message = '");
    const std::size_t colon = description.find(':');
    if (reason != std::string::npos && colon != std::string::npos && colon < reason) {
        const std::size_t from = reason + 17, to = description.find('\'', from);
        description = description.substr(0, colon + 1) + " " + description.substr(from, to - from);
    }
    return description;
}

/// True when HDF5's error stack holds a Fletcher32 checksum failure (a damaged chunk).
inline bool checksumFailed() {
    bool found = false;
    auto walker = [](unsigned, const H5E_error2_t* error, void* out) -> herr_t {
        if (error != nullptr && error->desc != nullptr && std::string_view(error->desc).find("Fletcher32") != std::string_view::npos)
            *static_cast<bool*>(out) = true;
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walker, &found);
    return found;
}

/// A chunk whose data fails its Fletcher32 checksum: the file was damaged after it was written.
/// An IoError (exit 1); the checkpoint reader catches it to fall back to the other slot.
class ChecksumError : public IoError {
public:
    using IoError::IoError;
};

/// The file an operation works on, and how its failures are reported.
class Hdf5Context {
public:
    explicit Hdf5Context(std::string path) : m_path(std::move(path)) {}
    const std::string& path() const noexcept { return m_path; }

    /// Throws IoError: "cannot <what> '<object>' in '<path>' (HDF5: …)", or, without an object,
    /// "cannot <what> '<path>' (HDF5: …)"; ChecksumError when HDF5 found a damaged chunk.
    [[noreturn]] void fail(std::string_view what, std::string_view object = {}) const {
        const std::string detail = hdf5ErrorDescription();
        if (checksumFailed())
            throw ChecksumError("'" + m_path + "': " + std::string(object.empty() ? "its data" : object) +
                                " fails its Fletcher32 checksum: the file is damaged there (HDF5: " + detail + ")");
        std::string message = "cannot ";
        message += what;
        if (object.empty()) {
            message += " '" + m_path + "'";
        } else {
            message += " '";
            message += object;
            message += "' in '" + m_path + "'";
        }
        if (!detail.empty()) message += " (HDF5: " + detail + ")";
        throw IoError(message);
    }
    /// Throws IoError with a message of our own (no HDF5 detail): "'<path>': <message>".
    [[noreturn]] void invalid(std::string_view message) const {
        throw IoError("'" + m_path + "': " + std::string(message));
    }

    /// Returns `id`, or throws if HDF5 returned an invalid identifier.
    hid_t check(hid_t id, std::string_view what, std::string_view object = {}) const {
        if (id < 0) fail(what, object);
        return id;
    }
    /// Throws if an herr_t/htri_t status is negative.
    void checkStatus(herr_t status, std::string_view what, std::string_view object = {}) const {
        if (status < 0) fail(what, object);
    }

private:
    std::string m_path;
};

/// The file access properties of a writer (H5mdWriter::create and openForResume).
/// - Format bounds V18..LATEST: a 1.10-format superblock (v3) carries "file open for writing"
///   flags, and a file not closed cleanly would then be refused by every non-SWMR reader until
///   `h5clear` is run. Bounded below by 1.8, a killed file opens as it is.
/// - The metadata cache never evicts: HDF5 then writes metadata only when the file is flushed,
///   never in between (an eviction could write, say, a B-tree node that points past the
///   end-of-allocation recorded at the last flush: "addr overflow" for every later reader).
///   HDF5 requires automatic resizing to be off when evictions are; the cache then grows with
///   the metadata touched, a few kB per frame.
/// - Files of earlier versions, without paged file space (writerCreation()), take file space in
///   blocks of 1 MiB (raw data) and 64 KiB (metadata) rather than 2 KiB: most allocations then lie
///   inside the end-of-allocation that the last flush recorded, so a kill in the middle of a flush
///   seldom leaves a chunk index pointing past it. Paged files allocate by pages and ignore both.
inline PropertyList writerAccess(const Hdf5Context& context) {
    PropertyList access(context.check(H5Pcreate(H5P_FILE_ACCESS), "create a property list"));
    context.checkStatus(H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST),
                        "set the format bounds of");
    context.checkStatus(H5Pset_small_data_block_size(access.get(), 1 << 20), "set the raw data blocks of");
    context.checkStatus(H5Pset_meta_block_size(access.get(), 64 << 10), "set the metadata blocks of");
    H5AC_cache_config_t cache{};
    cache.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    context.checkStatus(H5Pget_mdc_config(access.get(), &cache), "get the metadata cache settings of");
    cache.evictions_enabled = 0;
    cache.incr_mode = H5C_incr__off;
    cache.flash_incr_mode = H5C_flash_incr__off;
    cache.decr_mode = H5C_decr__off;
    context.checkStatus(H5Pset_mdc_config(access.get(), &cache), "set the metadata cache settings of");
    return access;
}

/// The file creation properties of a writer: paged file space, in pages of the kernel's page
/// size (4 KiB). A metadata block smaller than a page (every object header, every block of a
/// chunk index up to 256 entries) then never crosses a page boundary. That matters because the
/// kernel copies a write() page by page and stops between two pages for SIGKILL: a block across
/// a boundary, rewritten in place by a flush, could be left half new, and its checksum would then
/// fail for every reader ("incorrect metadata checksum": the object is lost). Within one page a
/// rewrite is all old or all new. The free space is not kept across closes (not persistent).
inline PropertyList writerCreation(const Hdf5Context& context) {
    PropertyList creation(context.check(H5Pcreate(H5P_FILE_CREATE), "create a property list"));
    context.checkStatus(H5Pset_file_space_strategy(creation.get(), H5F_FSPACE_STRATEGY_PAGE, 0, 1),
                        "set the file space strategy of");
    context.checkStatus(H5Pset_file_space_page_size(creation.get(), 4096), "set the file space page size of");
    return creation;
}

/// Lets other programs read a trajectory while it is written (`render --from`, h5py, a
/// spawn = "file" from a running run) and still keeps other writers out. HDF5 locks a file it
/// opens for writing with an exclusive flock(), on which every other HDF5 program's open fails,
/// readers' too ("unable to lock file, errno = 11"). The writer turns it into a shared lock: a
/// reader's open takes a shared lock and succeeds, a second writer needs an exclusive one and is
/// refused as before. A reader sees the file as the writer's last flush left it, which the writer
/// keeps readable at every moment (h5md_writer.cpp, "Crash safety"); what it reads is the first
/// /particles/all@frames rows.
/// Rejected: HDF5's single-writer/multiple-reader mode (SWMR, H5F_ACC_SWMR_WRITE). It needs a
/// version 3 superblock, whose "open for writing" flag makes every non-SWMR reader (h5py's
/// default, h5dump, our own) refuse the file of a killed run until `h5clear -s` is run, and its
/// writer may only write dataset values, while every commit here rewrites an attribute
/// (@frames, /checkpoint@slot) and a checkpoint commit moves a link (/checkpoint/current).
/// Where flock() is not supported (some network file systems: ENOSYS, ENOLCK, EOPNOTSUPP) HDF5
/// has no lock to share either, and nothing is done.
inline void shareWriteLock(const Hdf5Context& context, hid_t file) {
    void* handle = nullptr;
    {
        PropertyList access(context.check(H5Fget_access_plist(file), "get the access properties of"));
        if (H5Pget_driver(access.get()) != H5FD_SEC2) return; // not a POSIX file descriptor
    }
    context.checkStatus(H5Fget_vfd_handle(file, H5P_DEFAULT, &handle), "get the file descriptor of");
    const int fd = *static_cast<const int*>(handle);
    if (::flock(fd, LOCK_SH | LOCK_NB) == 0) return;
    const int error = errno;
    if (error == ENOSYS || error == ENOLCK || error == EOPNOTSUPP) return;
    // Linux converts a lock by releasing it first: another writer took the file in between.
    throw IoError("cannot share the lock of '" + context.path() + "' with readers: " + std::strerror(error) +
                  " (another program opened it for writing)");
}

/// Refuses to replace a file that another program has open: `particles run` writing it, or a
/// reader (`render --from`, h5py). HDF5 would destroy it first: H5Fcreate(H5F_ACC_TRUNC) opens
/// the file with O_TRUNC and only then tries the lock that fails (HDF5 1.10, H5F_open), so the
/// run it refuses has already cut the other program's file to nothing. Here the lock is tried
/// first, on a descriptor of our own (closing it releases the lock); a file nobody holds is then
/// created by HDF5 as before. Programs that run HDF5 without file locking
/// (HDF5_USE_FILE_LOCKING=FALSE) hold no lock and are not seen.
inline void refuseIfOpenElsewhere(const Hdf5Context& context) {
    const int fd = ::open(context.path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return; // no such file yet, or unreadable: H5Fcreate says what is wrong
    const int status = ::flock(fd, LOCK_EX | LOCK_NB);
    const int error = errno;
    ::close(fd);
    if (status != 0 && error == EWOULDBLOCK)
        throw IoError("cannot replace '" + context.path() +
                      "': another program has it open (a run writing it, or a reader such as render --from or "
                      "h5py); write to another file or close that program first");
}

/// Size and modification time of `path` (zero when it cannot be read): whether a file changed.
inline std::pair<std::uintmax_t, std::filesystem::file_time_type> fileStamp(const std::string& path) {
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    const auto time = std::filesystem::last_write_time(path, error);
    return {error ? 0 : size, error ? std::filesystem::file_time_type{} : time};
}

/// Returns `read()` (a reader that opens `path`, reads and closes it), tried again while it fails
/// with IoError and the file changes under it: the file is being written (shareWriteLock()).
/// A reader that opens the file during one of the writer's flushes can find it between two
/// states: a superblock whose end of file lies past the bytes written so far ("truncated file"),
/// a frame count newer than the end of allocation it read at open ("addr overflow"), a block
/// being rewritten ("incorrect metadata checksum"). Measured with h5py polling `particles run
/// --every 20` on the default scene: 2 % of opens; the next try reads the next state. A file that
/// does not change within 20 ms is not being written: its error is real and thrown.
template <class Read>
auto readWhileWritten(const std::string& path, Read&& read) -> decltype(read()) {
    constexpr int kTries = 50; // a second of flushes at most
    for (int attempt = 1;; ++attempt) {
        const auto before = fileStamp(path);
        try {
            return read();
        } catch (const IoError&) {
            if (attempt >= kTries) throw;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            if (fileStamp(path) == before) throw;
        }
    }
}

/// Opens an existing file, telling "no such file" and "not an HDF5 file" apart from other failures.
inline File openFile(const Hdf5Context& context, unsigned flags, hid_t access = H5P_DEFAULT) {
    const std::string& path = context.path();
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status)) throw IoError("cannot open '" + path + "': no such file");
    if (std::filesystem::is_directory(status))
        throw IoError("cannot open '" + path + "': is a directory");
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
    if (is_hdf5 == 0) throw IoError("cannot open '" + path + "': not an HDF5 file");
    if (is_hdf5 < 0) context.fail("open");
    return File(context.check(H5Fopen(path.c_str(), flags, access), "open"));
}

/// True if every link on `path` (absolute, "/a/b/c") exists and resolves to an object.
inline bool pathExists(hid_t file, std::string_view path) {
    if (path.empty() || path == "/") return true;
    std::size_t position = path.front() == '/' ? 1 : 0;
    while (position <= path.size()) {
        std::size_t next = path.find('/', position);
        if (next == std::string_view::npos) next = path.size();
        const std::string prefix(path.substr(0, next));
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
        position = next + 1;
    }
    return H5Oexists_by_name(file, std::string(path).c_str(), H5P_DEFAULT) > 0;
}

/// H5I_GROUP, H5I_DATASET, … for the object at `path`, or H5I_BADID when there is none.
inline H5I_type_t objectKind(hid_t file, const std::string& path) {
    if (!pathExists(file, path)) return H5I_BADID;
    Object object(H5Oopen(file, path.c_str(), H5P_DEFAULT));
    return object.valid() ? H5Iget_type(object.get()) : H5I_BADID;
}

inline bool attributeExists(hid_t file, const std::string& object, const char* name) {
    return pathExists(file, object) &&
           H5Aexists_by_name(file, object.c_str(), name, H5P_DEFAULT) > 0;
}

/// A fixed-length UTF-8 string type of `size` bytes, NUL-padded (what h5py writes for bytes).
inline Datatype makeStringType(const Hdf5Context& context, std::size_t size) {
    Datatype type(context.check(H5Tcopy(H5T_C_S1), "create a string type"));
    context.checkStatus(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "size a string type");
    context.checkStatus(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "pad a string type");
    context.checkStatus(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set a string character set");
    return type;
}

inline std::vector<hsize_t> dimensions(const Hdf5Context& context, hid_t dataset,
                                       const std::string& name) {
    Dataspace space(context.check(H5Dget_space(dataset), "get the dataspace of", name));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) context.fail("get the rank of", name);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
        context.fail("get the shape of", name);
    return dims;
}

inline hssize_t elementCount(const Hdf5Context& context, hid_t space, std::string_view name) {
    const hssize_t count = H5Sget_simple_extent_npoints(space);
    if (count < 0) context.fail("count the elements of", name);
    return count;
}

/// Reads one string from a scalar dataset or attribute, fixed- or variable-length.
inline std::string readString(const Hdf5Context& context, hid_t object, bool is_attribute,
                              const std::string& name) {
    Datatype type(context.check(is_attribute ? H5Aget_type(object) : H5Dget_type(object),
                                "get the type of", name));
    if (H5Tget_class(type.get()) != H5T_STRING) context.invalid("'" + name + "' is not a string");
    Dataspace space(context.check(is_attribute ? H5Aget_space(object) : H5Dget_space(object),
                                  "get the dataspace of", name));
    if (elementCount(context, space.get(), name) != 1)
        context.invalid("'" + name + "' is not a single string");

    const htri_t variable = H5Tis_variable_str(type.get());
    context.checkStatus(variable, "inspect the string type of", name);
    if (variable > 0) {
        Datatype memory(context.check(H5Tcopy(H5T_C_S1), "create a string type"));
        context.checkStatus(H5Tset_size(memory.get(), H5T_VARIABLE), "size a string type");
        context.checkStatus(H5Tset_cset(memory.get(), H5Tget_cset(type.get())),
                            "set a string character set");
        char* text = nullptr;
        const herr_t status = is_attribute ? H5Aread(object, memory.get(), &text)
                                           : H5Dread(object, memory.get(), H5S_ALL, H5S_ALL,
                                                     H5P_DEFAULT, &text);
        context.checkStatus(status, "read", name);
        std::string result = text != nullptr ? text : "";
        H5free_memory(text);
        return result;
    }

    const std::size_t size = H5Tget_size(type.get());
    if (size == 0) context.fail("get the size of", name);
    Datatype memory(context.check(H5Tcopy(type.get()), "copy the string type of", name));
    std::string buffer(size, '\0');
    const herr_t status = is_attribute ? H5Aread(object, memory.get(), buffer.data())
                                       : H5Dread(object, memory.get(), H5S_ALL, H5S_ALL,
                                                 H5P_DEFAULT, buffer.data());
    context.checkStatus(status, "read", name);
    // NUL-terminated and NUL-padded strings end at the first NUL; space-padded ones are trimmed.
    if (const auto end = buffer.find('\0'); end != std::string::npos) buffer.resize(end);
    if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
        while (!buffer.empty() && buffer.back() == ' ') buffer.pop_back();
    }
    return buffer;
}

/// Reads a whole numeric dataset converted to `memory_type` (HDF5 converts float32, int…).
template <class T>
std::vector<T> readAll(const Hdf5Context& context, hid_t dataset, hid_t memory_type,
                       const std::string& name) {
    Dataspace space(context.check(H5Dget_space(dataset), "get the dataspace of", name));
    std::vector<T> values(static_cast<std::size_t>(elementCount(context, space.get(), name)));
    if (!values.empty()) {
        context.checkStatus(
            H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read",
            name);
    }
    return values;
}

/// Rows of `components` values (2, or 3: H5MD's 3D vectors, the 3d layout) as rows of x, y.
/// Throws IoError naming `name` when a row's z is not 0: particles is 2D.
inline void keepPlanar(const Hdf5Context& context, const std::string& name, std::size_t components,
                       std::vector<double>& values) {
    if (components == 1 || components == 2) return; // 1: a scalar per disk (the angular velocity)
    if (components != 3) context.invalid("'" + name + "' holds " + std::to_string(components) + "D vectors: particles is 2D");
    const std::size_t n = values.size() / 3;
    for (std::size_t i = 0; i < n; ++i) {
        if (values[3 * i + 2] != 0.0) {
            context.invalid("'" + name + "' is 3D: row " + std::to_string(i) + " has z = " + std::to_string(values[3 * i + 2]) +
                            " (particles reads 3D vectors only with z = 0)");
        }
        values[2 * i] = values[3 * i];
        values[2 * i + 1] = values[3 * i + 1];
    }
    values.resize(2 * n);
}

/// Reads row `frame` of a [frames, n, components] dataset into `out` as n rows of x, y
/// (converted by HDF5 from the stored type; keepPlanar for 3 components): one frame of a
/// trajectory's positions or velocities.
inline void readFrameRows(const Hdf5Context& context, hid_t dataset, const std::string& name, std::int64_t frame,
                          std::size_t n, std::size_t components, std::vector<double>& out) {
    out.resize(n * components);
    if (n == 0) {
        out.clear();
        return;
    }
    const hsize_t start[3] = {static_cast<hsize_t>(frame), 0, 0};
    const hsize_t count[3] = {1, static_cast<hsize_t>(n), static_cast<hsize_t>(components)};
    const Dataspace file_space(context.check(H5Dget_space(dataset), "get the dataspace of", name));
    // [F, N] for a scalar per disk (the angular velocity), [F, N, components] otherwise.
    const int rank = components == 1 && H5Sget_simple_extent_ndims(file_space.get()) == 2 ? 2 : 3;
    context.checkStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
                        "select a frame of", name);
    const Dataspace memory_space(context.check(H5Screate_simple(rank, count, nullptr), "create a dataspace"));
    context.checkStatus(H5Dread(dataset, H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(), H5P_DEFAULT, out.data()),
                        "read", name + " frame " + std::to_string(frame));
    keepPlanar(context, name, components, out);
}

/// Reads a one-element attribute converted to `memory_type`.
template <class T>
T readAttribute(const Hdf5Context& context, hid_t file, const std::string& object,
                const char* name, hid_t memory_type) {
    const std::string full = object + "@" + name;
    // Through an open object, not H5Aopen_by_name(): see FileWriter::putAttribute().
    Object holder(context.check(H5Oopen(file, object.c_str(), H5P_DEFAULT), "open", object));
    Attribute attribute(context.check(H5Aopen(holder.get(), name, H5P_DEFAULT), "open attribute", full));
    Dataspace space(context.check(H5Aget_space(attribute.get()), "get the dataspace of", full));
    if (elementCount(context, space.get(), full) != 1) context.invalid("'" + full + "' is not a scalar");
    T value{};
    context.checkStatus(H5Aread(attribute.get(), memory_type, &value), "read", full);
    return value;
}

// --- what the writer and the readers of our own trajectories share ------------------------------
//
// The checkpoint (see h5md_writer.cpp for how it is written):
//   /checkpoint/slot0, /checkpoint/slot1   two complete copies of the state, written alternately:
//                              @step, @time, @dt, @precision_bits; id, x, y, dx, dy, ax, ay,
//                              radius, inv_mass [N]; the overlap monitor's record (below)
//   /checkpoint@slot           int32 0 or 1: the slot last committed; @step, @time, @dt and
//                              @precision_bits mirror that slot's
//   /checkpoint/current        soft link to that slot; /checkpoint/<array> soft links to
//                              current/<array>, so that /checkpoint reads as one state
// A slot is written while it is not the committed one, flushed, and only then committed (a
// second flush), so the committed slot is complete at every moment. A reader takes the slot that
// @slot names if its own @step is the mirrored one, else the other slot if its @step is (a kill in
// the middle of the committing flush may leave @slot and the mirror from different commits, both
// naming complete slots).
//
// The frame count: /particles/all@frames int64 is the number of complete frames, written (and
// flushed) after each frame's data; rows past it are from a frame that a kill interrupted.

inline constexpr const char* kCheckpointGroup = "/checkpoint";
inline constexpr std::array<const char*, 2> kCheckpointSlots{"/checkpoint/slot0", "/checkpoint/slot1"};
inline constexpr std::array<const char*, 9> kCheckpointDatasets{"id", "x",  "y",      "dx",      "dy",
                                                                "ax", "ay", "radius", "inv_mass"};
/// The slot arrays that only some runs have (the extrapolated dashpot, friction: io/checkpoint_friction.hpp).
inline constexpr std::array<const char*, 12> kOptionalCheckpointDatasets{
    "dashpot_dx",      "dashpot_dy",   "omega",        "torque",    "wall_slip",   "segment_key",
    "segment_slip",    "contact_partner", "contact_slip", "contact_roll", "wall_roll", "segment_roll"};
/// The overlap monitor's record (Checkpoint::overlap) on each slot, beside @step: float64
/// @overlap_deepest, @overlap_warned (unit: m), int64 @overlap_deepest_step, @overlap_steps_over.
/// Slots of earlier files lack them: they read as zero (the monitor starts afresh).
inline constexpr std::array<const char*, 2> kOverlapRealAttributes{"overlap_deepest", "overlap_warned"};
inline constexpr std::array<const char*, 2> kOverlapCountAttributes{"overlap_deepest_step", "overlap_steps_over"};
/// The neighbour list's schedule on a checkpoint slot (Checkpoint::list_drift, list_last_reorder).
inline constexpr const char* kListDriftAttribute = "list_drift";
inline constexpr const char* kListReorderAttribute = "list_last_reorder";
/// With open sides (world.open): int64 @count on each slot, the disks it holds (its arrays' first
/// count entries). Absent: all of them.
inline constexpr const char* kSlotCountAttribute = "count";
inline constexpr const char* kFrameCountGroup = "/particles/all";
inline constexpr const char* kFrameCountAttribute = "frames";

/// The slot (0 or 1) that holds the file's checkpoint, or -1 when none was ever committed.
/// Throws IoError for a checkpoint in the layout of an earlier version or an inconsistent one.
inline int committedCheckpointSlot(const Hdf5Context& context, hid_t file) {
    if (!attributeExists(file, kCheckpointGroup, "slot")) {
        if (attributeExists(file, kCheckpointGroup, "step") && objectKind(file, kCheckpointSlots[0]) != H5I_GROUP) {
            context.invalid("its checkpoint has the layout of an earlier particles version (no "
                            "/checkpoint@slot) and cannot be resumed");
        }
        return -1;
    }
    const auto slot = readAttribute<std::int32_t>(context, file, kCheckpointGroup, "slot", H5T_NATIVE_INT32);
    if (slot != 0 && slot != 1)
        context.invalid("'/checkpoint@slot' is " + std::to_string(slot) + ", expected 0 or 1");
    // Killed while committing the first checkpoint: nothing was committed yet.
    if (!attributeExists(file, kCheckpointGroup, "step")) return -1;
    const auto step = readAttribute<std::int64_t>(context, file, kCheckpointGroup, "step", H5T_NATIVE_INT64);
    for (const int candidate : {slot, 1 - slot}) {
        const std::string base = kCheckpointSlots[static_cast<std::size_t>(candidate)];
        bool complete = objectKind(file, base) == H5I_GROUP;
        for (const char* name : {"step", "time", "dt", "precision_bits"})
            complete = complete && attributeExists(file, base, name);
        for (const char* name : kCheckpointDatasets)
            complete = complete && objectKind(file, base + "/" + name) == H5I_DATASET;
        if (complete && readAttribute<std::int64_t>(context, file, base, "step", H5T_NATIVE_INT64) == step)
            return candidate;
    }
    context.invalid("its checkpoint is inconsistent: no slot holds step " + std::to_string(step) +
                    " of /checkpoint@step");
}

/// The checkpoint slot to resume from: the committed one (committedCheckpointSlot()) when its
/// arrays pass their checksums, else the other slot when it holds an earlier complete checkpoint,
/// with `note` saying so. Reading the arrays is what checks them (files of earlier versions have
/// no checksum: they always pass). -1 when none was committed; ChecksumError when neither slot is whole.
inline int readableCheckpointSlot(const Hdf5Context& context, hid_t file, std::string& note) {
    const int slot = committedCheckpointSlot(context, file);
    if (slot < 0) return slot;
    const auto verify = [&](int candidate) {
        const std::string base = kCheckpointSlots[static_cast<std::size_t>(candidate)];
        for (const char* name : kCheckpointDatasets) {
            const std::string path = base + "/" + name;
            const Dataset dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
            static_cast<void>(readAll<double>(context, dataset.get(), H5T_NATIVE_DOUBLE, path));
        }
        for (const char* name : kOptionalCheckpointDatasets) {
            const std::string path = base + "/" + name;
            if (objectKind(file, path) != H5I_DATASET) continue;
            const Dataset dataset(context.check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset", path));
            static_cast<void>(readAll<double>(context, dataset.get(), H5T_NATIVE_DOUBLE, path));
        }
    };
    try {
        verify(slot);
        return slot;
    } catch (const ChecksumError& damaged) {
        const int other = 1 - slot;
        const std::string base = kCheckpointSlots[static_cast<std::size_t>(other)];
        const auto step = [&](const std::string& object) {
            return readAttribute<std::int64_t>(context, file, object, "step", H5T_NATIVE_INT64);
        };
        // A slot never written has step -1; the other slot is older than the committed one.
        if (!attributeExists(file, base, "step") || step(base) < 0 || step(base) >= step(kCheckpointGroup))
            throw ChecksumError(std::string(damaged.what()) + "; the other checkpoint slot holds no earlier state");
        try {
            verify(other);
        } catch (const ChecksumError& also) {
            throw ChecksumError(std::string(damaged.what()) + "; the other checkpoint slot too: " + also.what());
        }
        note = std::string(damaged.what()) + "; resuming from the other checkpoint slot, step " +
               std::to_string(step(base)) + " (the frames after it are written again)";
        return other;
    }
}

/// /particles/all@frames, or -1 when the file has none (another writer's file).
inline std::int64_t committedFrames(const Hdf5Context& context, hid_t file) {
    if (!attributeExists(file, kFrameCountGroup, kFrameCountAttribute)) return -1;
    {
        Object holder(context.check(H5Oopen(file, kFrameCountGroup, H5P_DEFAULT), "open", kFrameCountGroup));
        Attribute attribute(H5Aopen(holder.get(), kFrameCountAttribute, H5P_DEFAULT));
        if (!attribute.valid()) return -1;
        Datatype type(H5Aget_type(attribute.get()));
        if (!type.valid() || H5Tget_class(type.get()) != H5T_INTEGER) return -1;
    }
    const auto frames = readAttribute<std::int64_t>(context, file, kFrameCountGroup, kFrameCountAttribute,
                                                    H5T_NATIVE_INT64);
    return frames < 0 ? -1 : frames;
}

} // namespace particles::detail
