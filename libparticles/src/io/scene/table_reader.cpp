// Reading one scene table: locations, errors and typed values (see table_reader.hpp).
#include "io/scene/table_reader.hpp"

#include "io/scene/key_suggestions.hpp"
#include "io/scene_parser.hpp"
#include "particles/errors.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace particles::detail::scene_io {

// --- text for messages ------------------------------------------------------------------------

std::string num(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return std::signbit(value) ? "-inf" : "inf";
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof(buf), value);
    return std::string(buf, res.ptr);
}

std::string num(std::int64_t value) { return std::to_string(value); }

std::string indexed(const std::string& key, std::size_t index) {
    return key + "[" + std::to_string(index) + "]";
}

std::string quotedList(Names names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) out += ", ";
        out += '"';
        out += names[i];
        out += '"';
    }
    return out;
}

std::string plainList(Names names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) out += ", ";
        out += names[i];
    }
    return out;
}

bool contains(Names names, std::string_view name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

std::string describeType(const toml::node& node) {
    switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: {
        const std::size_t n = node.as_array()->size();
        if (n == 0) return "an empty array";
        return "an array of " + std::to_string(n) + (n == 1 ? " element" : " elements");
    }
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
    }
    return "nothing";
}

std::vector<std::pair<const toml::key*, const toml::node*>> inFileOrder(const toml::table& table) {
    std::vector<std::pair<const toml::key*, const toml::node*>> entries;
    entries.reserve(table.size());
    for (auto&& [k, v] : table) entries.emplace_back(&k, &v);
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
        const auto& sa = a.first->source().begin;
        const auto& sb = b.first->source().begin;
        return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
    });
    return entries;
}

// --- locations and errors ---------------------------------------------------------------------

SourceLocation TableReader::locate(const toml::node* node, const std::string& key, int line) const {
    if (node != nullptr) {
        if (const auto it = m_set_origin.find(node); it != m_set_origin.end())
            return SourceLocation{"--set " + it->second, 0, key};
        if (line <= 0) line = static_cast<int>(node->source().begin.line);
    }
    return SourceLocation{m_source, std::max(line, 0), key};
}

void TableReader::fail(const toml::node* node, const std::string& key, const std::string& what,
                       int line) const {
    throw ConfigError(locate(node, key, line).str() + ": " + what);
}

// --- schema checks ----------------------------------------------------------------------------

TableRef TableReader::table(const toml::node* node, std::string_view name) const {
    TableRef ref;
    ref.name = std::string(name);
    if (node != nullptr) ref.table = node->as_table(); // checkRoot: a table
    return ref;
}

void TableReader::checkKeys(const TableRef& t, Names allowed) const {
    for (const auto& [key, node] : inFileOrder(*t.table)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        if (contains(allowed, name)) continue;
        fail(&v, t.path(name), unknownKeyMessage(name, allowed, allowed),
             static_cast<int>(k.source().begin.line));
    }
}

const toml::node& TableReader::require(const TableRef& t, std::string_view key) const {
    if (const toml::node* node = t.get(key)) return *node;
    fail(t.table, t.path(key), "missing required key");
}

// --- typed values -----------------------------------------------------------------------------

double TableReader::number(const toml::node& node, const std::string& key) const {
    double value = 0.0;
    if (const auto* i = node.as_integer())
        value = static_cast<double>(i->get());
    else if (const auto* f = node.as_floating_point())
        value = f->get();
    else
        fail(&node, key, "expected a number, got " + describeType(node));
    if (!std::isfinite(value)) fail(&node, key, "must be finite, got " + num(value));
    return value;
}

double TableReader::positive(const toml::node& node, const std::string& key) const {
    const double value = number(node, key);
    if (!(value > 0.0)) fail(&node, key, "must be > 0, got " + num(value));
    return value;
}

double TableReader::nonNegative(const toml::node& node, const std::string& key) const {
    const double value = number(node, key);
    if (!(value >= 0.0)) fail(&node, key, "must be >= 0, got " + num(value));
    return value;
}

std::int64_t TableReader::integer(const toml::node& node, const std::string& key, std::int64_t min,
                                  std::int64_t max) const {
    std::int64_t value = 0;
    if (const auto* i = node.as_integer()) {
        value = i->get();
    } else if (const auto* f = node.as_floating_point()) {
        // Users write count = 1e6: a float with an exactly integral value is that integer.
        const double d = f->get();
        if (!std::isfinite(d)) fail(&node, key, "must be finite, got " + num(d));
        if (std::trunc(d) != d) fail(&node, key, "must be an integer, got " + num(d));
        // [-2^63, 2^63): checked before the cast, which would be undefined (and trap) outside it.
        if (!(d >= -9223372036854775808.0 && d < 9223372036854775808.0))
            fail(&node, key, "is out of range, got " + num(d));
        value = static_cast<std::int64_t>(d);
    } else {
        fail(&node, key, "expected an integer, got " + describeType(node));
    }
    if (value < min) fail(&node, key, "must be >= " + num(min) + ", got " + num(value));
    if (value > max) fail(&node, key, "must be <= " + num(max) + ", got " + num(value));
    return value;
}

bool TableReader::boolean(const toml::node& node, const std::string& key) const {
    if (const auto* b = node.as_boolean()) return b->get();
    fail(&node, key, "expected true or false, got " + describeType(node));
}

const std::string& TableReader::string(const toml::node& node, const std::string& key) const {
    if (const auto* s = node.as_string()) return s->get();
    fail(&node, key, "expected a string, got " + describeType(node));
}

std::string_view TableReader::choice(const toml::node& node, const std::string& key,
                                     Names names) const {
    const auto* s = node.as_string();
    if (s == nullptr)
        fail(&node, key, "expected one of " + quotedList(names) + ", got " + describeType(node));
    const std::string& value = s->get();
    for (std::string_view name : names)
        if (value == name) return name;
    std::string what = "expected one of " + quotedList(names) + ", got " + quoteTomlString(value);
    if (const std::string hint = closestIn(value, names); !hint.empty())
        what += "; did you mean \"" + hint + "\"?";
    fail(&node, key, what);
}

const toml::array& TableReader::array(const toml::node& node, const std::string& key,
                                      const std::string& expected) const {
    if (const auto* a = node.as_array()) return *a;
    fail(&node, key, "expected " + expected + ", got " + describeType(node));
}

bool TableReader::positiveOrAuto(const toml::node& node, const std::string& key,
                                 double& value) const {
    if (const auto* s = node.as_string()) {
        if (s->get() != "auto")
            fail(&node, key, "expected a number > 0 or \"auto\", got " + quoteTomlString(s->get()));
        value = 0.0;
        return true;
    }
    if (!node.is_number())
        fail(&node, key, "expected a number > 0 or \"auto\", got " + describeType(node));
    value = positive(node, key);
    return false;
}

} // namespace particles::detail::scene_io
