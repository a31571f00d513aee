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

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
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
    return description;
}

/// The file an operation works on, and how its failures are reported.
class Hdf5Context {
public:
    explicit Hdf5Context(std::string path) : m_path(std::move(path)) {}
    const std::string& path() const noexcept { return m_path; }

    /// Throws IoError: "cannot <what> '<object>' in '<path>' (HDF5: …)", or, without an object,
    /// "cannot <what> '<path>' (HDF5: …)".
    [[noreturn]] void fail(std::string_view what, std::string_view object = {}) const {
        const std::string detail = hdf5ErrorDescription();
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

/// Opens an existing file, telling "no such file" and "not an HDF5 file" apart from other failures.
inline File openFile(const Hdf5Context& context, unsigned flags) {
    const std::string& path = context.path();
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status)) throw IoError("cannot open '" + path + "': no such file");
    if (std::filesystem::is_directory(status))
        throw IoError("cannot open '" + path + "': is a directory");
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
    if (is_hdf5 == 0) throw IoError("cannot open '" + path + "': not an HDF5 file");
    if (is_hdf5 < 0) context.fail("open");
    return File(context.check(H5Fopen(path.c_str(), flags, H5P_DEFAULT), "open"));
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

} // namespace particles::detail
