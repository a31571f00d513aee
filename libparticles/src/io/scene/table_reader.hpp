#pragma once
/// Reading one scene table: locations, errors and typed values (io/scene_parser.cpp, stage 3).
///
/// A TableReader is what every table's reader (scene/*_table.cpp) is handed. It knows the scene's
/// name and folder and which tree nodes a --set override grafted, so each error it throws is
/// "<file>:<line>: <dotted key>: <what is wrong>", or "--set <override>: <dotted key>: …" for a
/// value that came from the command line. The first error throws ConfigError; nothing is
/// collected.
///
/// Lines come from toml++'s source regions: a key's own line for unknown keys, the value's line for
/// bad values (an element's line inside a multi-line array), the table header's line for missing
/// keys.
///
/// Floating-point traps are on in the test binaries: a value is checked with std::isfinite (a quiet
/// classification) before any ordered comparison, which would raise FE_INVALID on a NaN.

#include "particles/scene.hpp"

#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace particles::detail::scene_io {

/// A list of names (a table's keys, a choice's values), kept in constexpr arrays so that the
/// registry of tables is constant-initialised.
using Names = std::span<const std::string_view>;

/// Nodes grafted or created by --set → the override's text ("contacts.stiffness=-1").
using SetOrigins = std::unordered_map<const toml::node*, std::string>;

// --- text for messages

/// A number for a message: shortest round trip, without TOML's forced ".0" ("got -1", "got 0.5").
std::string num(double value);
std::string num(std::int64_t value);
/// "key[index]".
std::string indexed(const std::string& key, std::size_t index);
/// "a, b, c" of quoted names: "\"heat\", \"viridis\"".
std::string quotedList(Names names);
/// "a, b, c".
std::string plainList(Names names);
bool contains(Names names, std::string_view name);
/// What a node is, for "expected X, got Y": "a table", "an array of 3 elements", "a string", …
std::string describeType(const toml::node& node);

/// A table's entries in the order the file wrote them (a toml::table is a sorted map), so that of
/// two bad keys the first one in the file is reported. Keys grafted by --set have line 0: first.
std::vector<std::pair<const toml::key*, const toml::node*>> inFileOrder(const toml::table& table);

/// One table being read: its node (for the location of missing keys) and its dotted name.
struct TableRef {
    const toml::table* table = nullptr; ///< nullptr when the scene lacks the table
    std::string name;                   ///< "contacts", "particles[2]"

    const toml::node* get(std::string_view key) const { return table->get(key); }
    std::string path(std::string_view key) const { return name + "." + std::string(key); }
};

class TableReader {
public:
    TableReader(std::string source, std::string base_dir, const SetOrigins& set_origin)
        : m_source(std::move(source)), m_base_dir(std::move(base_dir)), m_set_origin(set_origin) {}

    /// The folder relative file paths in the scene resolve against.
    const std::string& baseDir() const { return m_base_dir; }

    // --- locations and errors

    /// Where `node` is: the override that grafted it (line 0), or its line in the file (`line`
    /// when given: a key's line rather than its value's). A null node gives the file, no line.
    SourceLocation locate(const toml::node* node, const std::string& key, int line = 0) const;
    [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& what,
                           int line = 0) const;

    // --- schema checks

    /// The root's entry `name` as a table (checkRoot has made sure it is one), or a TableRef with
    /// a null table when the scene lacks it.
    TableRef table(const toml::node* node, std::string_view name) const;
    /// Every key of `t` is one of `allowed`, else "unknown key" with the best hint there is
    /// (scene/key_suggestions.hpp). Checked before any value, so a typo reads as a typo.
    void checkKeys(const TableRef& t, Names allowed) const;
    const toml::node& require(const TableRef& t, std::string_view key) const;

    // --- typed values (key is the dotted name used in messages)

    double number(const toml::node& node, const std::string& key) const;
    double positive(const toml::node& node, const std::string& key) const;
    double nonNegative(const toml::node& node, const std::string& key) const;
    std::int64_t integer(const toml::node& node, const std::string& key, std::int64_t min,
                         std::int64_t max = std::numeric_limits<std::int64_t>::max()) const;
    bool boolean(const toml::node& node, const std::string& key) const;
    const std::string& string(const toml::node& node, const std::string& key) const;
    /// One of `names` (the returned view points into `names`); "did you mean" on a near miss.
    std::string_view choice(const toml::node& node, const std::string& key, Names names) const;
    const toml::array& array(const toml::node& node, const std::string& key,
                             const std::string& expected) const;
    /// A number > 0 or the string "auto" (time.dt, render.max_speed): true for "auto", else
    /// `value` is set.
    bool positiveOrAuto(const toml::node& node, const std::string& key, double& value) const;
    template <std::size_t N>
    std::array<double, N> numbers(const toml::node& node, const std::string& key,
                                  const std::string& expected) const;
    template <std::size_t N>
    std::vector<std::array<double, N>> tuples(const toml::node& node, const std::string& key,
                                              const std::string& expected,
                                              const std::string& element) const;

private:
    std::string m_source;
    std::string m_base_dir;
    const SetOrigins& m_set_origin;
};

template <std::size_t N>
std::array<double, N> TableReader::numbers(const toml::node& node, const std::string& key,
                                           const std::string& expected) const {
    const auto* a = node.as_array();
    if (a == nullptr || a->size() != N)
        fail(&node, key, "expected " + expected + ", got " + describeType(node));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(*a->get(i), indexed(key, i));
    return out;
}

template <std::size_t N>
std::vector<std::array<double, N>> TableReader::tuples(const toml::node& node,
                                                       const std::string& key,
                                                       const std::string& expected,
                                                       const std::string& element) const {
    const toml::array& a = array(node, key, expected);
    std::vector<std::array<double, N>> out;
    out.reserve(a.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        out.push_back(numbers<N>(*a.get(i), indexed(key, i), element));
    return out;
}

} // namespace particles::detail::scene_io
