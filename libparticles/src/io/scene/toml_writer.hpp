#pragma once
/// Writing a resolved scene as TOML by hand (sceneToToml, io/scene_parser.cpp): each table's
/// writer (scene/*_table.cpp) appends its section, in the registry's order (scene_tables.cpp),
/// which is that of docs/design.md; a toml::table is a sorted map and would print [attractor] before
/// [world]. Numbers go through detail::formatTomlFloat() (see its comment for why not toml++'s
/// printer), strings through detail::quoteTomlString().

#include "io/scene_parser.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace particles::detail::scene_io {

class TomlWriter {
public:
    /// "[name]" or "[[name]]", after a blank line unless it is the first line.
    void header(std::string_view name, bool array_of_tables = false);
    void comment(std::string_view text);
    /// "key = value", the value already TOML.
    void raw(std::string_view key, std::string_view value);
    void real(std::string_view key, double v) { raw(key, formatTomlFloat(v)); }
    void integer(std::string_view key, std::int64_t v) { raw(key, std::to_string(v)); }
    void boolean(std::string_view key, bool v) { raw(key, v ? "true" : "false"); }
    void string(std::string_view key, std::string_view v) { raw(key, quoteTomlString(v)); }

    /// "[a, b, c]" of floats.
    template <std::size_t N>
    static std::string tuple(const std::array<double, N>& v) {
        std::string out = "[";
        for (std::size_t i = 0; i < N; ++i) {
            if (i > 0) out += ", ";
            out += formatTomlFloat(v[i]);
        }
        return out + "]";
    }
    /// One element a line past a few elements, so long lists stay readable and diffable.
    template <typename T, typename Format>
    void list(std::string_view key, const std::vector<T>& items, Format format) {
        std::string value = "[";
        const bool multiline = items.size() > 4;
        for (std::size_t i = 0; i < items.size(); ++i) {
            if (multiline) value += "\n    ";
            else if (i > 0) value += ", ";
            value += format(items[i]);
            if (multiline) value += ',';
        }
        value += multiline ? "\n]" : "]";
        raw(key, value);
    }

    std::string take() { return std::move(m_out); }

private:
    std::string m_out;
};

} // namespace particles::detail::scene_io
