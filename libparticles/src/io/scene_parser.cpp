// Scene parser: TOML text → validated Scene, and the resolved Scene back to TOML
// (DESIGN.md, "Scene file (TOML)").
//
// Stages, in order:
//   1. toml++ parses the text into a tree; a syntax error becomes "file:line:col: TOML syntax error".
//   2. Each --set override is grafted onto that tree (creating tables the scene lacks), so an
//      override goes through exactly the validation a value in the file does. Every node grafted
//      or created by an override is remembered in a node → override map; an error in such a node
//      names the override ("--set contacts.stiffness=-1: contacts.stiffness: must be > 0").
//   3. One reader per table walks the tree: first every key is checked against that table's schema
//      (so a typo is reported as a typo, with a "did you mean", not as a missing key), then every
//      value is read, type-checked and range-checked. The first error throws ConfigError; there is
//      no partial Scene.
//
// Every message is "<file>:<line>: <dotted key>: <what is wrong>" (SourceLocation::str() is the
// prefix). Lines come from toml++'s source regions: a key's own line for unknown keys, the value's
// line for bad values (an element's line inside a multi-line array), the table header's line for
// missing keys.
//
// Floating-point traps are on in the test binaries: a value is checked with std::isfinite (a quiet
// classification) before any ordered comparison, which would raise FE_INVALID on a NaN.
#include "io/scene_parser.hpp"

#include "particles/errors.hpp"
#include "particles/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace particles {

// ------------------------------------------------------------------------------------------------
// detail: names and numbers
// ------------------------------------------------------------------------------------------------

namespace detail {

int editDistance(std::string_view a, std::string_view b) {
    const auto lower = [](char c) {
        return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    };
    const std::size_t n = a.size();
    const std::size_t m = b.size();
    // Three rows of the (n+1)×(m+1) table: the transposition step looks two rows back.
    std::vector<int> prev2(m + 1), prev(m + 1), cur(m + 1);
    for (std::size_t j = 0; j <= m; ++j) prev[j] = static_cast<int>(j);
    for (std::size_t i = 1; i <= n; ++i) {
        cur[0] = static_cast<int>(i);
        for (std::size_t j = 1; j <= m; ++j) {
            const int cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            int best = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]))
                best = std::min(best, prev2[j - 2] + 1);
            cur[j] = best;
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

std::string closestName(std::string_view name, const std::vector<std::string_view>& candidates) {
    std::string_view best;
    int best_distance = std::numeric_limits<int>::max();
    for (std::string_view candidate : candidates) {
        const int d = editDistance(name, candidate);
        if (d < best_distance) {
            best_distance = d;
            best = candidate;
        }
    }
    if (best.empty() || best_distance > 2 || 2 * best_distance > static_cast<int>(best.size()))
        return {};
    return std::string(best);
}

std::string formatTomlFloat(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return std::signbit(value) ? "-inf" : "inf";
    // Shortest round trip; plain digits rather than an exponent while they stay short, so a
    // stiffness reads 100000.0, not 1e+05 (both are exact: to_chars round-trips in either format).
    char buf[400];
    auto res = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::fixed);
    if (res.ec != std::errc{} || res.ptr - buf > 17)
        res = std::to_chars(buf, buf + sizeof(buf), value);
    std::string out(buf, res.ptr);
    // TOML needs a '.' or an exponent to read a float: 1 → 1.0, 1e+20 stays.
    if (out.find_first_of(".eE") == std::string::npos) out += ".0";
    return out;
}

std::string quoteTomlString(std::string_view text) {
    std::string out;
    out.reserve(text.size() + 2);
    out += '"';
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\b': out += "\\b"; break;
        case '\t': out += "\\t"; break;
        case '\n': out += "\\n"; break;
        case '\f': out += "\\f"; break;
        case '\r': out += "\\r"; break;
        default:
            if (c < 0x20 || c == 0x7F) {
                char buf[8];
                std::snprintf(buf, sizeof(buf), "\\u%04X", static_cast<unsigned>(c));
                out += buf;
            } else {
                out += ch;
            }
        }
    }
    out += '"';
    return out;
}

} // namespace detail

namespace {

using detail::formatTomlFloat;
using detail::quoteTomlString;

/// A number for a message: shortest round trip, without TOML's forced ".0" ("got -1", "got 0.5").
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

/// "a, b, c" of quoted names: "\"heat\", \"viridis\"".
std::string quotedList(const std::vector<std::string_view>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) out += ", ";
        out += '"';
        out += names[i];
        out += '"';
    }
    return out;
}

std::string plainList(const std::vector<std::string_view>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) out += ", ";
        out += names[i];
    }
    return out;
}

bool contains(const std::vector<std::string_view>& names, std::string_view name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

/// What a node is, for "expected X, got Y".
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

// ------------------------------------------------------------------------------------------------
// The schema: valid names per table (for unknown-key checks and suggestions)
// ------------------------------------------------------------------------------------------------

const std::vector<std::string_view> kTables = {
    "world", "time", "particles", "gravity", "contacts", "walls", "drag",
    "attractor", "velocity_threshold", "numerics", "relax", "output", "render"};

const std::vector<std::string_view> kWorldKeys = {"size"};
const std::vector<std::string_view> kTimeKeys = {"dt", "steps", "precision"};
const std::vector<std::string_view> kGravityKeys = {"acceleration"};
const std::vector<std::string_view> kContactKeys = {"stiffness", "damping", "clamp", "overlap_warning"};
const std::vector<std::string_view> kWallKeys = {"stiffness", "damping", "clamp", "sides"};
const std::vector<std::string_view> kDragKeys = {"coefficient"};
const std::vector<std::string_view> kAttractorKeys = {"path", "radius", "strength"};
const std::vector<std::string_view> kThresholdKeys = {"min_speed"};
const std::vector<std::string_view> kNumericsKeys = {"state", "dashpot_velocity", "sqrt", "response", "integrator"};
const std::vector<std::string_view> kRelaxKeys = {"max_overlap", "max_speed", "max_steps"};
const std::vector<std::string_view> kOutputKeys = {"trajectory", "every"};
const std::vector<std::string_view> kRenderKeys = {"width",     "height",    "every",
                                                   "colormap",  "max_speed", "overlays"};

/// Every key a [[particles]] group may hold under some spawn kind.
const std::vector<std::string_view> kGroupKeys = {
    "spawn", "count", "radius", "density", "region", "velocity",
    "spacing", "seed", "positions", "velocities", "radii", "file"};

/// The keys that belong to each spawn kind (index = SpawnKind).
const std::vector<std::string_view> kLatticeKeys = {"spawn", "count",    "radius",  "density",
                                                    "region", "velocity", "spacing", "seed"};
const std::vector<std::string_view> kRandomKeys = {"spawn",  "count",    "radius", "density",
                                                   "region", "velocity", "seed"};
const std::vector<std::string_view> kListKeys = {"spawn",     "count",      "positions",
                                                 "velocities", "radii",      "radius",
                                                 "density",   "velocity",   "seed"};
// radius, density, velocity: the fallbacks for what a file lacks (another writer's H5MD file
// need not store radii, masses or velocities).
const std::vector<std::string_view> kFileKeys = {"spawn", "count", "file", "radius", "density", "velocity", "seed"};

const std::vector<std::string_view>& keysOfSpawn(SpawnKind kind) {
    switch (kind) {
    case SpawnKind::Lattice:
    case SpawnKind::Hex: return kLatticeKeys;
    case SpawnKind::Random: return kRandomKeys;
    case SpawnKind::List: return kListKeys;
    case SpawnKind::File: return kFileKeys;
    }
    return kLatticeKeys;
}

const std::vector<std::string_view>& keysOfTable(std::string_view table) {
    static const std::vector<std::string_view> none;
    if (table == "world") return kWorldKeys;
    if (table == "time") return kTimeKeys;
    if (table == "particles") return kGroupKeys;
    if (table == "gravity") return kGravityKeys;
    if (table == "contacts") return kContactKeys;
    if (table == "walls") return kWallKeys;
    if (table == "drag") return kDragKeys;
    if (table == "attractor") return kAttractorKeys;
    if (table == "velocity_threshold") return kThresholdKeys;
    if (table == "numerics") return kNumericsKeys;
    if (table == "relax") return kRelaxKeys;
    if (table == "output") return kOutputKeys;
    if (table == "render") return kRenderKeys;
    return none;
}

const std::vector<std::string_view> kSpawnNames = {"lattice", "hex", "random", "list", "file"};
const std::vector<std::string_view> kPrecisionNames = {"float32", "float64", "mixed"};
// In the order of the enums in scene.hpp.
const std::vector<std::string_view> kStateNames = {"displacement", "absolute"};
const std::vector<std::string_view> kDashpotNames = {"lagged", "extrapolated"};
const std::vector<std::string_view> kSqrtNames = {"exact", "rsqrt", "rsqrt_cancellation_free", "rsqrt_newton"};
const std::vector<std::string_view> kResponseNames = {"force", "impulse"};
const std::vector<std::string_view> kIntegratorNames = {"position_verlet", "velocity_verlet", "symplectic_euler"};
const std::vector<std::string_view> kSideNames = {"left", "right", "bottom", "top"};
const std::vector<std::string_view> kColormapNames = {"heat", "viridis"};
const std::vector<std::string_view> kOverlayNames = {"grid", "outlines", "contacts"};

/// Largest accepted render width or height: Mesa's software rasteriser (OSMesa) caps viewports at
/// 16384 pixels a side, and a larger value is far more likely a typo than a wish.
constexpr std::int64_t kMaxImageSide = 16384;

// ------------------------------------------------------------------------------------------------
// The parser
// ------------------------------------------------------------------------------------------------

/// One table being read: its node (for the location of missing keys) and its dotted name.
struct TableRef {
    const toml::table* table = nullptr;
    std::string name; ///< "contacts", "particles[2]"

    const toml::node* get(std::string_view key) const { return table->get(key); }
    std::string path(std::string_view key) const { return name + "." + std::string(key); }
};

class Parser {
public:
    Parser(std::string source, std::string base_dir)
        : m_source(source.empty() ? std::string("<scene>") : std::move(source)),
          m_base_dir(std::move(base_dir)) {}

    Scene parse(std::string_view text, const std::vector<std::string>& overrides);

private:
    // --- locations and errors
    SourceLocation locate(const toml::node* node, const std::string& key, int line = 0) const;
    [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& what,
                           int line = 0) const;

    // --- --set
    void applyOverride(toml::table& root, const std::string& text);
    void adopt(const toml::node& node, const std::string& origin);
    void forget(const toml::node& node);

    // --- schema checks
    void checkRoot(const toml::table& root) const;
    void checkKeys(const TableRef& t, const std::vector<std::string_view>& allowed) const;
    void checkGroupKeys(const TableRef& t, SpawnKind kind, const toml::node* spawn_node) const;
    TableRef table(const toml::table& root, std::string_view name) const;
    const toml::node& require(const TableRef& t, std::string_view key) const;

    // --- typed values (key is the dotted name used in messages)
    double number(const toml::node& node, const std::string& key) const;
    double positive(const toml::node& node, const std::string& key) const;
    double nonNegative(const toml::node& node, const std::string& key) const;
    std::int64_t integer(const toml::node& node, const std::string& key, std::int64_t min,
                         std::int64_t max = std::numeric_limits<std::int64_t>::max()) const;
    bool boolean(const toml::node& node, const std::string& key) const;
    const std::string& string(const toml::node& node, const std::string& key) const;
    std::string_view choice(const toml::node& node, const std::string& key,
                            const std::vector<std::string_view>& names) const;
    const toml::array& array(const toml::node& node, const std::string& key,
                             const std::string& expected) const;
    template <std::size_t N>
    std::array<double, N> numbers(const toml::node& node, const std::string& key,
                                  const std::string& expected) const;
    template <std::size_t N>
    std::vector<std::array<double, N>> tuples(const toml::node& node, const std::string& key,
                                              const std::string& expected,
                                              const std::string& element) const;

    // --- tables
    void readWorld(const toml::table& root, Scene& scene) const;
    void readTime(const toml::table& root, Scene& scene) const;
    void readParticles(const toml::table& root, Scene& scene) const;
    ParticleGroup readGroup(const TableRef& t, const Scene& scene) const;
    void readEffects(const toml::table& root, Scene& scene) const;
    void readNumerics(const toml::table& root, Scene& scene) const;
    void readOutput(const toml::table& root, Scene& scene) const;
    void readRender(const toml::table& root, Scene& scene) const;

    std::string m_source;
    std::string m_base_dir;
    /// Nodes grafted or created by --set → the override's text ("contacts.stiffness=-1").
    std::unordered_map<const toml::node*, std::string> m_set_origin;
};

SourceLocation Parser::locate(const toml::node* node, const std::string& key, int line) const {
    if (node != nullptr) {
        if (const auto it = m_set_origin.find(node); it != m_set_origin.end())
            return SourceLocation{"--set " + it->second, 0, key};
        if (line <= 0) line = static_cast<int>(node->source().begin.line);
    }
    return SourceLocation{m_source, std::max(line, 0), key};
}

void Parser::fail(const toml::node* node, const std::string& key, const std::string& what,
                  int line) const {
    throw ConfigError(locate(node, key, line).str() + ": " + what);
}

// --- --set ------------------------------------------------------------------------------------

void Parser::adopt(const toml::node& node, const std::string& origin) {
    m_set_origin[&node] = origin;
    if (const auto* t = node.as_table()) {
        for (auto&& [k, v] : *t) adopt(v, origin);
    } else if (const auto* a = node.as_array()) {
        for (const auto& v : *a) adopt(v, origin);
    }
}

void Parser::forget(const toml::node& node) {
    m_set_origin.erase(&node);
    if (const auto* t = node.as_table()) {
        for (auto&& [k, v] : *t) forget(v);
    } else if (const auto* a = node.as_array()) {
        for (const auto& v : *a) forget(v);
    }
}

/// One step of an override's key: a name ("contacts") or an index ("[1]", ".1").
struct KeyPart {
    std::string name;
    std::optional<std::size_t> index;
};

std::string showParts(const std::vector<KeyPart>& parts, std::size_t from) {
    std::string out;
    for (std::size_t i = from; i < parts.size(); ++i) {
        if (parts[i].index) {
            out += "[" + std::to_string(*parts[i].index) + "]";
        } else {
            if (!out.empty()) out += '.';
            out += parts[i].name;
        }
    }
    return out;
}

std::string trim(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    while (!s.empty() && space(s.front())) s.remove_prefix(1);
    while (!s.empty() && space(s.back())) s.remove_suffix(1);
    return std::string(s);
}

void Parser::applyOverride(toml::table& root, const std::string& text) {
    const auto bad = [&](const std::string& why) -> ConfigError {
        return ConfigError("--set '" + text + "': " + why);
    };
    const std::size_t eq = text.find('=');
    const std::string key = eq == std::string::npos ? std::string() : trim(text.substr(0, eq));
    if (eq == std::string::npos || key.empty()) throw bad("expected KEY=VALUE");
    const std::string raw = trim(text.substr(eq + 1));
    const std::string origin = key + "=" + raw;

    // The key: bare TOML names separated by '.', each optionally followed by [i]; an all-digit
    // part is an index too (particles.1.count = particles[1].count).
    std::vector<KeyPart> parts;
    {
        std::size_t pos = 0;
        while (true) {
            const std::size_t dot = key.find('.', pos);
            const std::string piece =
                key.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
            std::size_t bracket = piece.find('[');
            const std::string name = piece.substr(0, bracket);
            if (name.empty() && bracket != 0) throw bad("empty part in key '" + key + "'");
            for (const char c : name) {
                const bool bare = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                                  (c >= '0' && c <= '9') || c == '_' || c == '-';
                if (!bare) throw bad("unexpected character '" + std::string(1, c) + "' in key");
            }
            if (!name.empty()) {
                if (std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
                    if (name.size() > 9) throw bad("index " + name + " is out of range");
                    parts.push_back({{}, std::stoull(name)});
                } else {
                    parts.push_back({name, std::nullopt});
                }
            }
            while (bracket != std::string::npos) {
                const std::size_t close = piece.find(']', bracket);
                const std::string digits =
                    close == std::string::npos ? std::string() : piece.substr(bracket + 1, close - bracket - 1);
                if (digits.empty() || digits.size() > 9 ||
                    !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
                    throw bad("expected [index] in key '" + key + "'");
                parts.push_back({{}, std::stoull(digits)});
                bracket = close + 1 < piece.size() ? close + 1 : std::string::npos;
                if (bracket != std::string::npos && piece[bracket] != '[')
                    throw bad("unexpected text after ']' in key '" + key + "'");
            }
            if (dot == std::string::npos) break;
            pos = dot + 1;
        }
        if (parts.empty() || parts.front().index) throw bad("the key must start with a table name");
    }

    // The value: whatever TOML reads after "v = "; if that is not one valid TOML value, the raw
    // text as a string (so time.precision=float64 needs no quotes).
    toml::table parsed;
    bool have_value = false;
    try {
        parsed = toml::parse("v = " + raw, std::string_view("--set"));
        have_value = parsed.size() == 1 && parsed.get("v") != nullptr;
    } catch (const toml::parse_error&) {
        have_value = false;
    }
    if (!have_value) {
        parsed = toml::table{};
        parsed.insert("v", raw);
    }
    toml::node& value = *parsed.get("v");

    toml::node* cur = &root;
    std::string shown;
    std::size_t i = 0;
    while (true) {
        const KeyPart& part = parts[i];
        const bool last = i + 1 == parts.size();
        if (auto* tbl = cur->as_table()) {
            if (part.index) throw bad("'" + shown + "' is a table, not an array");
            const std::string next_shown = shown.empty() ? part.name : shown + "." + part.name;
            toml::node* child = tbl->get(part.name);
            if (last) {
                if (child) forget(*child);
                tbl->insert_or_assign(part.name, std::move(value));
                adopt(*tbl->get(part.name), origin);
                return;
            }
            if (child == nullptr) {
                // A table the scene lacks: create it (--set gravity.acceleration=[0,-1] enables
                // gravity). [[particles]] is an array of tables: create one group.
                if (cur == &root && part.name == "particles") {
                    toml::array groups;
                    groups.push_back(toml::table{});
                    tbl->insert(part.name, std::move(groups));
                } else {
                    tbl->insert(part.name, toml::table{});
                }
                child = tbl->get(part.name);
                adopt(*child, origin);
            }
            cur = child;
            shown = next_shown;
            ++i;
            continue;
        }
        if (auto* arr = cur->as_array()) {
            const bool groups = shown == "particles";
            if (!part.index) {
                if (arr->size() == 1 && arr->get(0)->is_table()) {
                    cur = arr->get(0); // the only group: particles.count = particles[0].count
                    shown += "[0]";
                    continue;
                }
                if (groups)
                    throw bad("particles has " + std::to_string(arr->size()) +
                              (arr->size() == 1 ? " group" : " groups") + "; say particles[i]." +
                              showParts(parts, i));
                throw bad("'" + shown + "' is an array; say " + shown + "[i]");
            }
            const std::size_t index = *part.index;
            if (index >= arr->size())
                throw bad(shown + " has " + std::to_string(arr->size()) + " " +
                          (groups ? (arr->size() == 1 ? "group" : "groups")
                                  : (arr->size() == 1 ? "element" : "elements")) +
                          "; there is no " + indexed(shown, index));
            if (last) {
                forget(*arr->get(index));
                arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(index), std::move(value));
                adopt(*arr->get(index), origin);
                return;
            }
            cur = arr->get(index);
            shown = indexed(shown, index);
            ++i;
            continue;
        }
        throw bad("'" + shown + "' is " + describeType(*cur) + ", not a table");
    }
}

// --- schema checks ----------------------------------------------------------------------------

/// A table's entries in the order the file wrote them (a toml::table is a sorted map), so that of
/// two bad keys the first one in the file is reported. Keys grafted by --set have line 0: first.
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

void Parser::checkRoot(const toml::table& root) const {
    for (const auto& [key, node] : inFileOrder(root)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        const int line = static_cast<int>(k.source().begin.line);
        if (!contains(kTables, name)) {
            const bool is_table = v.is_table() || v.is_array_of_tables();
            std::string what = is_table ? "unknown table" : "unknown top-level key";
            std::string hint = detail::closestName(name, kTables);
            if (!is_table) {
                // A key written above every table header, or meant for another table.
                for (std::string_view t : kTables)
                    if (contains(keysOfTable(t), name)) {
                        hint = std::string(t) + "." + name;
                        break;
                    }
            }
            if (!hint.empty())
                what += "; did you mean '" + hint + "'?";
            else
                what += " (expected one of: " + plainList(kTables) + ")";
            fail(&v, name, what, line);
        }
        if (name == "particles") {
            if (v.is_table())
                fail(&v, name,
                     "expected an array of tables ([[particles]], double brackets), got a table");
            const auto* groups = v.as_array();
            if (groups == nullptr)
                fail(&v, name, "expected an array of tables ([[particles]]), got " + describeType(v));
            for (std::size_t i = 0; i < groups->size(); ++i)
                if (!groups->get(i)->is_table())
                    fail(groups->get(i), indexed(name, i),
                         "expected a table, got " + describeType(*groups->get(i)));
        } else if (!v.is_table()) {
            fail(&v, name, "expected a table ([" + name + "]), got " + describeType(v));
        }
    }
}

/// "unknown key; did you mean 'x'?", or the best hint there is when no valid name is close.
std::string unknownKeyMessage(const std::string& name, const std::vector<std::string_view>& allowed,
                              const std::vector<std::string_view>& close_names) {
    std::string what = "unknown key";
    if (const std::string hint = detail::closestName(name, close_names); !hint.empty())
        return what + "; did you mean '" + hint + "'?";
    if (contains(kTables, name))
        // The TOML pitfall: a key below a table header belongs to that table, so a line like
        // `contacts.stiffness = 1` after [[particles]] lands inside the group.
        return what + "; [" + name + "] is a table of its own: give it its own [" + name +
               "] header";
    std::vector<std::string_view> homes;
    for (std::string_view t : kTables)
        if (t != "particles" && contains(keysOfTable(t), name)) homes.push_back(t);
    if (!homes.empty()) {
        what += "; it belongs in ";
        for (std::size_t i = 0; i < homes.size(); ++i)
            what += (i == 0 ? "[" : " or [") + std::string(homes[i]) + "]";
        return what;
    }
    return what + " (expected one of: " + plainList(allowed) + ")";
}

void Parser::checkKeys(const TableRef& t, const std::vector<std::string_view>& allowed) const {
    for (const auto& [key, node] : inFileOrder(*t.table)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        if (contains(allowed, name)) continue;
        fail(&v, t.path(name), unknownKeyMessage(name, allowed, allowed),
             static_cast<int>(k.source().begin.line));
    }
}

void Parser::checkGroupKeys(const TableRef& t, SpawnKind kind, const toml::node* spawn_node) const {
    const auto& allowed = keysOfSpawn(kind);
    for (const auto& [key, node] : inFileOrder(*t.table)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        if (contains(allowed, name)) continue;
        const int line = static_cast<int>(k.source().begin.line);
        if (contains(kGroupKeys, name)) {
            // A real key, but of another spawn kind: say which.
            std::vector<std::string_view> kinds;
            for (SpawnKind other : {SpawnKind::Lattice, SpawnKind::Hex, SpawnKind::Random,
                                    SpawnKind::List, SpawnKind::File})
                if (contains(keysOfSpawn(other), name)) kinds.push_back(toString(other));
            std::string what = std::string("not used with spawn = \"") + toString(kind) + "\"";
            if (spawn_node == nullptr) what += " (the default)";
            what += "; it belongs to spawn = " + quotedList(kinds);
            fail(&v, t.path(name), what, line);
        }
        const bool near_allowed = !detail::closestName(name, allowed).empty();
        fail(&v, t.path(name), unknownKeyMessage(name, allowed, near_allowed ? allowed : kGroupKeys),
             line);
    }
}

TableRef Parser::table(const toml::table& root, std::string_view name) const {
    TableRef ref;
    ref.name = std::string(name);
    if (const toml::node* node = root.get(name)) ref.table = node->as_table(); // checkRoot: a table
    return ref;
}

const toml::node& Parser::require(const TableRef& t, std::string_view key) const {
    if (const toml::node* node = t.get(key)) return *node;
    fail(t.table, t.path(key), "missing required key");
}

// --- typed values -----------------------------------------------------------------------------

double Parser::number(const toml::node& node, const std::string& key) const {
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

double Parser::positive(const toml::node& node, const std::string& key) const {
    const double value = number(node, key);
    if (!(value > 0.0)) fail(&node, key, "must be > 0, got " + num(value));
    return value;
}

double Parser::nonNegative(const toml::node& node, const std::string& key) const {
    const double value = number(node, key);
    if (!(value >= 0.0)) fail(&node, key, "must be >= 0, got " + num(value));
    return value;
}

std::int64_t Parser::integer(const toml::node& node, const std::string& key, std::int64_t min,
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

bool Parser::boolean(const toml::node& node, const std::string& key) const {
    if (const auto* b = node.as_boolean()) return b->get();
    fail(&node, key, "expected true or false, got " + describeType(node));
}

const std::string& Parser::string(const toml::node& node, const std::string& key) const {
    if (const auto* s = node.as_string()) return s->get();
    fail(&node, key, "expected a string, got " + describeType(node));
}

std::string_view Parser::choice(const toml::node& node, const std::string& key,
                                const std::vector<std::string_view>& names) const {
    const auto* s = node.as_string();
    if (s == nullptr)
        fail(&node, key, "expected one of " + quotedList(names) + ", got " + describeType(node));
    const std::string& value = s->get();
    for (std::string_view name : names)
        if (value == name) return name;
    std::string what = "expected one of " + quotedList(names) + ", got " + quoteTomlString(value);
    if (const std::string hint = detail::closestName(value, names); !hint.empty())
        what += "; did you mean \"" + hint + "\"?";
    fail(&node, key, what);
}

const toml::array& Parser::array(const toml::node& node, const std::string& key,
                                 const std::string& expected) const {
    if (const auto* a = node.as_array()) return *a;
    fail(&node, key, "expected " + expected + ", got " + describeType(node));
}

template <std::size_t N>
std::array<double, N> Parser::numbers(const toml::node& node, const std::string& key,
                                      const std::string& expected) const {
    const auto* a = node.as_array();
    if (a == nullptr || a->size() != N)
        fail(&node, key, "expected " + expected + ", got " + describeType(node));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(*a->get(i), indexed(key, i));
    return out;
}

template <std::size_t N>
std::vector<std::array<double, N>> Parser::tuples(const toml::node& node, const std::string& key,
                                                  const std::string& expected,
                                                  const std::string& element) const {
    const toml::array& a = array(node, key, expected);
    std::vector<std::array<double, N>> out;
    out.reserve(a.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        out.push_back(numbers<N>(*a.get(i), indexed(key, i), element));
    return out;
}

// --- tables -----------------------------------------------------------------------------------

void Parser::readWorld(const toml::table& root, Scene& scene) const {
    const TableRef t = table(root, "world");
    if (t.table == nullptr) fail(nullptr, "world", "missing required table [world]");
    checkKeys(t, kWorldKeys);
    const toml::node& size = require(t, "size");
    const std::string key = t.path("size");
    scene.world_size = numbers<2>(size, key, "an array of 2 numbers");
    const auto& a = *size.as_array();
    if (!(scene.world_size[0] > 0.0))
        fail(a.get(0), key, "width must be > 0, got " + num(scene.world_size[0]));
    if (!(scene.world_size[1] > 0.0))
        fail(a.get(1), key, "height must be > 0, got " + num(scene.world_size[1]));
}

void Parser::readTime(const toml::table& root, Scene& scene) const {
    TimeSettings& time = scene.time;
    const TableRef t = table(root, "time");
    time.dt_where = locate(nullptr, "time.dt");
    if (t.table == nullptr) return;
    checkKeys(t, kTimeKeys);
    time.dt_where = locate(t.table, "time.dt");
    if (const toml::node* n = t.get("dt")) {
        const std::string key = t.path("dt");
        time.dt_where = locate(n, key);
        if (const auto* s = n->as_string()) {
            if (s->get() != "auto")
                fail(n, key, "expected a number > 0 or \"auto\", got " + quoteTomlString(s->get()));
            time.dt_auto = true;
            time.dt = 0.0;
        } else {
            if (!n->is_number())
                fail(n, key, "expected a number > 0 or \"auto\", got " + describeType(*n));
            time.dt_auto = false;
            time.dt = positive(*n, key);
        }
    }
    if (const toml::node* n = t.get("steps")) time.steps = integer(*n, t.path("steps"), 0);
    if (const toml::node* n = t.get("precision")) {
        const std::string_view name = choice(*n, t.path("precision"), kPrecisionNames);
        time.precision = name == "float64" ? Precision::Float64 : name == "mixed" ? Precision::Mixed : Precision::Float32;
    }
}

void Parser::readParticles(const toml::table& root, Scene& scene) const {
    const toml::node* node = root.get("particles");
    const toml::array* groups = node != nullptr ? node->as_array() : nullptr;
    if (groups == nullptr || groups->empty())
        fail(node, "particles", "at least one [[particles]] group is required");
    scene.groups.reserve(groups->size());
    for (std::size_t i = 0; i < groups->size(); ++i) {
        TableRef t;
        t.table = groups->get(i)->as_table(); // checkRoot: every element is a table
        t.name = indexed("particles", i);
        scene.groups.push_back(readGroup(t, scene));
    }
}

ParticleGroup Parser::readGroup(const TableRef& t, const Scene& scene) const {
    ParticleGroup g;
    g.where = locate(t.table, t.name);
    const double width = scene.world_size[0];
    const double height = scene.world_size[1];
    g.region = {0.0, 0.0, width, height};

    const toml::node* spawn = t.get("spawn");
    if (spawn != nullptr) {
        const std::string_view s = choice(*spawn, t.path("spawn"), kSpawnNames);
        g.spawn = s == "hex"      ? SpawnKind::Hex
                  : s == "random" ? SpawnKind::Random
                  : s == "list"   ? SpawnKind::List
                  : s == "file"   ? SpawnKind::File
                                  : SpawnKind::Lattice;
    }
    checkGroupKeys(t, g.spawn, spawn);

    // Radius: one size or a uniform spread [min, max].
    if (const toml::node* n = t.get("radius")) {
        const std::string key = t.path("radius");
        if (n->is_array()) {
            const auto r = numbers<2>(*n, key, "a number > 0 or [min, max]");
            const auto& a = *n->as_array();
            if (!(r[0] > 0.0)) fail(a.get(0), key, "min must be > 0, got " + num(r[0]));
            if (!(r[0] <= r[1]))
                fail(a.get(1), key, "min must be <= max, got [" + num(r[0]) + ", " + num(r[1]) + "]");
            g.radius_min = r[0];
            g.radius_max = r[1];
        } else {
            if (!n->is_number())
                fail(n, key, "expected a number > 0 or [min, max], got " + describeType(*n));
            g.radius_min = g.radius_max = positive(*n, key);
        }
    }
    if (const toml::node* n = t.get("density")) g.density = positive(*n, t.path("density"));
    if (const toml::node* n = t.get("velocity"))
        g.velocity = numbers<2>(*n, t.path("velocity"), "an array of 2 numbers");
    if (const toml::node* n = t.get("spacing")) g.spacing = positive(*n, t.path("spacing"));
    if (const toml::node* n = t.get("seed"))
        g.seed = static_cast<std::uint64_t>(integer(*n, t.path("seed"), 0));

    if (const toml::node* n = t.get("region")) {
        const std::string key = t.path("region");
        const auto r = numbers<4>(*n, key, "an array of 4 numbers [x0, y0, x1, y1]");
        const std::string got = "[" + num(r[0]) + ", " + num(r[1]) + ", " + num(r[2]) + ", " +
                                num(r[3]) + "]";
        if (!(r[0] < r[2])) fail(n, key, "x0 must be < x1, got " + got);
        if (!(r[1] < r[3])) fail(n, key, "y0 must be < y1, got " + got);
        if (!(r[0] >= 0.0 && r[1] >= 0.0 && r[2] <= width && r[3] <= height))
            fail(n, key, "must lie inside the world [0, " + num(width) + "] x [0, " + num(height) +
                             "], got " + got);
        g.region = r;
    }

    switch (g.spawn) {
    case SpawnKind::Lattice:
    case SpawnKind::Hex:
    case SpawnKind::Random:
        g.count = integer(require(t, "count"), t.path("count"), 1);
        break;
    case SpawnKind::List: {
        const toml::node& pn = require(t, "positions");
        const std::string pkey = t.path("positions");
        g.positions = tuples<2>(pn, pkey, "an array of [x, y] pairs", "an [x, y] pair");
        if (g.positions.empty()) fail(&pn, pkey, "must hold at least one [x, y] pair");
        const auto& pa = *pn.as_array();
        for (std::size_t i = 0; i < g.positions.size(); ++i) {
            const auto& p = g.positions[i];
            if (!(p[0] >= 0.0 && p[0] <= width && p[1] >= 0.0 && p[1] <= height))
                fail(pa.get(i), indexed(pkey, i),
                     "[" + num(p[0]) + ", " + num(p[1]) + "] is outside the world [0, " +
                         num(width) + "] x [0, " + num(height) + "]");
        }
        const auto n_pos = static_cast<std::int64_t>(g.positions.size());
        g.count = n_pos;
        if (const toml::node* n = t.get("count")) {
            const std::int64_t count = integer(*n, t.path("count"), 1);
            if (count != n_pos)
                fail(n, t.path("count"),
                     "is " + num(count) + " but positions has " + num(n_pos) + " entries");
        }
        if (const toml::node* n = t.get("velocities")) {
            const std::string key = t.path("velocities");
            g.velocities = tuples<2>(*n, key, "an array of [vx, vy] pairs", "a [vx, vy] pair");
            if (g.velocities.size() != g.positions.size())
                fail(n, key,
                     "has " + num(static_cast<std::int64_t>(g.velocities.size())) +
                         " entries but positions has " + num(n_pos));
        }
        if (const toml::node* n = t.get("radii")) {
            const std::string key = t.path("radii");
            const toml::array& a = array(*n, key, "an array of numbers > 0");
            g.radii.reserve(a.size());
            for (std::size_t i = 0; i < a.size(); ++i)
                g.radii.push_back(positive(*a.get(i), indexed(key, i)));
            if (g.radii.size() != g.positions.size())
                fail(n, key,
                     "has " + num(static_cast<std::int64_t>(g.radii.size())) +
                         " entries but positions has " + num(n_pos));
        }
        break;
    }
    case SpawnKind::File: {
        const toml::node& fn = require(t, "file");
        const std::string key = t.path("file");
        const std::string& file = string(fn, key);
        if (file.empty()) fail(&fn, key, "must not be empty");
        // Resolved against the scene's folder, made absolute and tidy; existence is the engine's
        // check at spawn time (it reports with g.where).
        std::filesystem::path p(file);
        if (p.is_relative()) p = std::filesystem::path(m_base_dir) / p;
        g.file = std::filesystem::absolute(p).lexically_normal().string();
        if (const toml::node* n = t.get("count")) g.count = integer(*n, t.path("count"), 1);
        break;
    }
    }
    return g;
}

void Parser::readEffects(const toml::table& root, Scene& scene) const {
    if (const TableRef t = table(root, "gravity"); t.table != nullptr) {
        checkKeys(t, kGravityKeys);
        scene.gravity.enabled = true;
        if (const toml::node* n = t.get("acceleration"))
            scene.gravity.acceleration =
                numbers<2>(*n, t.path("acceleration"), "an array of 2 numbers");
    }
    if (const TableRef t = table(root, "contacts"); t.table != nullptr) {
        checkKeys(t, kContactKeys);
        ContactSettings& c = scene.contacts;
        c.enabled = true;
        if (const toml::node* n = t.get("stiffness")) c.stiffness = positive(*n, t.path("stiffness"));
        if (const toml::node* n = t.get("damping")) c.damping = nonNegative(*n, t.path("damping"));
        if (const toml::node* n = t.get("clamp")) c.clamp = boolean(*n, t.path("clamp"));
        if (const toml::node* n = t.get("overlap_warning"))
            c.overlap_warning = positive(*n, t.path("overlap_warning"));
    }
    if (const TableRef t = table(root, "walls"); t.table != nullptr) {
        checkKeys(t, kWallKeys);
        WallSettings& w = scene.walls;
        w.enabled = true;
        if (const toml::node* n = t.get("stiffness")) w.stiffness = positive(*n, t.path("stiffness"));
        if (const toml::node* n = t.get("damping")) w.damping = nonNegative(*n, t.path("damping"));
        if (const toml::node* n = t.get("clamp")) w.clamp = boolean(*n, t.path("clamp"));
        if (const toml::node* n = t.get("sides")) {
            const std::string key = t.path("sides");
            const toml::array& a = array(*n, key, "an array of \"left\", \"right\", \"bottom\", \"top\"");
            if (a.empty()) fail(n, key, "must name at least one side; omit [walls] instead");
            w.sides = {false, false, false, false};
            for (std::size_t i = 0; i < a.size(); ++i) {
                const std::string ikey = indexed(key, i);
                const std::string_view side = choice(*a.get(i), ikey, kSideNames);
                const auto index = static_cast<std::size_t>(
                    std::find(kSideNames.begin(), kSideNames.end(), side) - kSideNames.begin());
                if (w.sides[index]) fail(a.get(i), ikey, "\"" + std::string(side) + "\" is listed twice");
                w.sides[index] = true;
            }
        }
    }
    if (const TableRef t = table(root, "drag"); t.table != nullptr) {
        checkKeys(t, kDragKeys);
        scene.drag.enabled = true;
        scene.drag.coefficient = nonNegative(require(t, "coefficient"), t.path("coefficient"));
    }
    if (const TableRef t = table(root, "attractor"); t.table != nullptr) {
        checkKeys(t, kAttractorKeys);
        AttractorSettings& a = scene.attractor;
        a.enabled = true;
        const toml::node& pn = require(t, "path");
        const std::string key = t.path("path");
        a.path = tuples<3>(pn, key, "an array of [t, x, y] keyframes", "a [t, x, y] keyframe");
        if (a.path.empty()) fail(&pn, key, "must hold at least one [t, x, y] keyframe");
        for (std::size_t i = 1; i < a.path.size(); ++i)
            if (!(a.path[i][0] > a.path[i - 1][0]))
                fail(pn.as_array()->get(i), indexed(key, i),
                     "times must be strictly increasing, got " + num(a.path[i][0]) + " after " +
                         num(a.path[i - 1][0]));
        if (const toml::node* n = t.get("radius")) a.radius = positive(*n, t.path("radius"));
        if (const toml::node* n = t.get("strength")) a.strength = number(*n, t.path("strength"));
    }
    if (const TableRef t = table(root, "velocity_threshold"); t.table != nullptr) {
        checkKeys(t, kThresholdKeys);
        scene.velocity_threshold.enabled = true;
        scene.velocity_threshold.min_speed =
            nonNegative(require(t, "min_speed"), t.path("min_speed"));
    }
}

void Parser::readNumerics(const toml::table& root, Scene& scene) const {
    if (const TableRef t = table(root, "numerics"); t.table != nullptr) {
        checkKeys(t, kNumericsKeys);
        NumericsSettings& m = scene.numerics;
        auto pick = [&](const char* key, const std::vector<std::string_view>& names, auto& out) {
            const toml::node* n = t.get(key);
            if (n == nullptr) return;
            const std::string_view name = choice(*n, t.path(key), names);
            out = static_cast<std::remove_reference_t<decltype(out)>>(
                std::find(names.begin(), names.end(), name) - names.begin());
        };
        pick("state", kStateNames, m.state);
        pick("dashpot_velocity", kDashpotNames, m.dashpot_velocity);
        pick("sqrt", kSqrtNames, m.sqrt);
        pick("response", kResponseNames, m.response);
        pick("integrator", kIntegratorNames, m.integrator);
        // The other integrators keep a velocity, not x_prev: neither the seed's absolute form nor
        // an extrapolation from a_prev (which velocity Verlet's second kick already is) applies.
        if (m.integrator != Integrator::PositionVerlet) {
            if (m.state == StateForm::Absolute)
                fail(t.get("state"), t.path("state"),
                     "\"absolute\" needs integrator = \"position_verlet\" (the others keep a velocity, not x_prev)");
            if (m.dashpot_velocity == DashpotVelocity::Extrapolated)
                fail(t.get("dashpot_velocity"), t.path("dashpot_velocity"),
                     "\"extrapolated\" needs integrator = \"position_verlet\"");
        }
        if (const std::string why = stateConflict(scene.time.precision, m.state); !why.empty())
            fail(t.get("state"), t.path("state"), why);
        // An impulse changes the velocity the dashpots see; the extrapolated one is derived from
        // d and a_prev, so the change would be lost.
        if (m.response == CollisionResponse::Impulse && m.dashpot_velocity == DashpotVelocity::Extrapolated)
            fail(t.get("response"), t.path("response"), "\"impulse\" needs dashpot_velocity = \"lagged\"");
    }
    if (const TableRef t = table(root, "relax"); t.table != nullptr) {
        checkKeys(t, kRelaxKeys);
        RelaxSettings& r = scene.relax;
        r.enabled = true;
        if (const toml::node* n = t.get("max_overlap")) r.max_overlap = positive(*n, t.path("max_overlap"));
        if (const toml::node* n = t.get("max_speed")) r.max_speed = positive(*n, t.path("max_speed"));
        if (const toml::node* n = t.get("max_steps")) r.max_steps = integer(*n, t.path("max_steps"), 1);
    }
}

void Parser::readOutput(const toml::table& root, Scene& scene) const {
    const TableRef t = table(root, "output");
    if (t.table == nullptr) return;
    checkKeys(t, kOutputKeys);
    if (const toml::node* n = t.get("trajectory"))
        scene.output.trajectory = string(*n, t.path("trajectory"));
    if (const toml::node* n = t.get("every")) scene.output.every = integer(*n, t.path("every"), 1);
}

void Parser::readRender(const toml::table& root, Scene& scene) const {
    const TableRef t = table(root, "render");
    if (t.table == nullptr) return;
    checkKeys(t, kRenderKeys);
    RenderSettings& r = scene.render;
    if (const toml::node* n = t.get("width"))
        r.width = static_cast<int>(integer(*n, t.path("width"), 1, kMaxImageSide));
    if (const toml::node* n = t.get("height"))
        r.height = static_cast<int>(integer(*n, t.path("height"), 1, kMaxImageSide));
    if (const toml::node* n = t.get("every")) r.every = integer(*n, t.path("every"), 1);
    if (const toml::node* n = t.get("colormap"))
        r.colormap = std::string(choice(*n, t.path("colormap"), kColormapNames));
    if (const toml::node* n = t.get("max_speed")) {
        const std::string key = t.path("max_speed");
        if (const auto* s = n->as_string()) {
            if (s->get() != "auto")
                fail(n, key, "expected a number > 0 or \"auto\", got " + quoteTomlString(s->get()));
            r.max_speed_auto = true;
            r.max_speed = 0.0;
        } else {
            if (!n->is_number())
                fail(n, key, "expected a number > 0 or \"auto\", got " + describeType(*n));
            r.max_speed_auto = false;
            r.max_speed = positive(*n, key);
        }
    }
    if (const toml::node* n = t.get("overlays")) {
        const std::string key = t.path("overlays");
        const toml::array& a = array(*n, key, "an array of \"grid\", \"outlines\", \"contacts\"");
        for (std::size_t i = 0; i < a.size(); ++i) {
            const std::string ikey = indexed(key, i);
            const std::string overlay(choice(*a.get(i), ikey, kOverlayNames));
            if (std::find(r.overlays.begin(), r.overlays.end(), overlay) != r.overlays.end())
                fail(a.get(i), ikey, "\"" + overlay + "\" is listed twice");
            r.overlays.push_back(overlay);
        }
    }
}

Scene Parser::parse(std::string_view text, const std::vector<std::string>& overrides) {
    toml::table root;
    try {
        root = toml::parse(text, std::string_view(m_source));
    } catch (const toml::parse_error& e) {
        const auto& at = e.source().begin;
        throw ConfigError(m_source + ":" + std::to_string(at.line) + ":" +
                          std::to_string(at.column) + ": TOML syntax error: " +
                          std::string(e.description()));
    }
    for (const std::string& text_override : overrides) applyOverride(root, text_override);

    Scene scene;
    scene.source = m_source;
    scene.base_dir = m_base_dir;
    checkRoot(root);
    readWorld(root, scene);
    readTime(root, scene);
    readParticles(root, scene);
    readEffects(root, scene);
    readNumerics(root, scene);
    readOutput(root, scene);
    readRender(root, scene);
    return scene;
}

// ------------------------------------------------------------------------------------------------
// sceneToToml
// ------------------------------------------------------------------------------------------------

/// Writes TOML by hand, section by section in the order of DESIGN.md (a toml::table is a sorted
/// map and would print [attractor] before [world]); numbers go through formatTomlFloat (see its
/// comment for why not toml++'s printer).
class TomlWriter {
public:
    void header(std::string_view name, bool array_of_tables = false) {
        if (!m_out.empty()) m_out += '\n';
        m_out += array_of_tables ? "[[" : "[";
        m_out += name;
        m_out += array_of_tables ? "]]\n" : "]\n";
    }
    void comment(std::string_view text) {
        m_out += "# ";
        m_out += text;
        m_out += '\n';
    }
    void raw(std::string_view key, std::string_view value) {
        m_out += key;
        m_out += " = ";
        m_out += value;
        m_out += '\n';
    }
    void real(std::string_view key, double v) { raw(key, formatTomlFloat(v)); }
    void integer(std::string_view key, std::int64_t v) { raw(key, std::to_string(v)); }
    void boolean(std::string_view key, bool v) { raw(key, v ? "true" : "false"); }
    void string(std::string_view key, std::string_view v) { raw(key, quoteTomlString(v)); }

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

} // namespace

// ------------------------------------------------------------------------------------------------
// Public API
// ------------------------------------------------------------------------------------------------

Scene parseScene(const std::string& toml_text, const std::string& source_name,
                 const std::vector<std::string>& overrides, const std::string& base_dir) {
    Parser parser(source_name, base_dir.empty() ? std::string(".") : base_dir);
    return parser.parse(toml_text, overrides);
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (file == nullptr)
        throw IoError("cannot read scene file '" + path + "': " + std::strerror(errno));
    std::string text;
    char buf[65536];
    errno = 0;
    while (true) {
        const std::size_t n = std::fread(buf, 1, sizeof(buf), file);
        text.append(buf, n);
        if (n < sizeof(buf)) break;
    }
    const int read_errno = errno;
    const bool failed = std::ferror(file) != 0;
    std::fclose(file);
    if (failed)
        throw IoError("cannot read scene file '" + path + "': " + std::strerror(read_errno));

    std::error_code ec;
    std::filesystem::path dir = std::filesystem::absolute(path, ec).parent_path();
    if (ec) dir = std::filesystem::path(path).parent_path();
    return parseScene(text, path, overrides, dir.empty() ? std::string(".") : dir.string());
}

std::string sceneToToml(const Scene& scene) {
    TomlWriter w;
    const auto pair = [](const std::array<double, 2>& v) { return TomlWriter::tuple(v); };
    const auto triple = [](const std::array<double, 3>& v) { return TomlWriter::tuple(v); };

    w.comment("resolved scene" + (scene.source.empty() ? std::string() : " of " + scene.source) +
              ": every default filled in");
    w.header("world");
    w.raw("size", TomlWriter::tuple(scene.world_size));

    w.header("time");
    if (scene.time.dt_auto) w.string("dt", "auto");
    else w.real("dt", scene.time.dt);
    w.integer("steps", scene.time.steps);
    w.string("precision", toString(scene.time.precision));

    for (std::size_t i = 0; i < scene.groups.size(); ++i) {
        const ParticleGroup& g = scene.groups[i];
        w.header("particles", true);
        w.string("spawn", toString(g.spawn));
        if (g.spawn == SpawnKind::File) {
            // Only the keys of a file group: everything else comes from the file.
            std::filesystem::path p(g.file);
            if (p.is_relative() && !g.file.empty())
                p = std::filesystem::path(scene.base_dir.empty() ? "." : scene.base_dir) / p;
            w.string("file", g.file.empty() ? std::string()
                                            : std::filesystem::absolute(p).lexically_normal().string());
            if (g.count > 0) w.integer("count", g.count); // 0 = every particle of the file
        } else {
            // A list's count is its length (parseScene checks that they agree).
            w.integer("count", g.spawn == SpawnKind::List ? static_cast<std::int64_t>(g.positions.size())
                                                          : g.count);
        }
        if (g.radius_min == g.radius_max) w.real("radius", g.radius_min);
        else w.raw("radius", TomlWriter::tuple(std::array<double, 2>{g.radius_min, g.radius_max}));
        w.real("density", g.density);
        w.raw("velocity", TomlWriter::tuple(g.velocity));
        if (g.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
            throw ConfigError("particles[" + std::to_string(i) + "].seed: " +
                              std::to_string(g.seed) + " does not fit a TOML integer");
        w.integer("seed", static_cast<std::int64_t>(g.seed));
        if (g.spawn == SpawnKind::File) continue;
        if (g.spawn == SpawnKind::List) {
            w.list("positions", g.positions, pair);
            if (!g.velocities.empty()) w.list("velocities", g.velocities, pair);
            if (!g.radii.empty()) w.list("radii", g.radii, [](double r) { return formatTomlFloat(r); });
            continue;
        }
        w.raw("region", TomlWriter::tuple(g.region));
        // spacing 0 means "1.1 · largest diameter"; the key takes only a pitch > 0, so auto is
        // written as its absence.
        if (g.spawn != SpawnKind::Random && g.spacing != 0.0) w.real("spacing", g.spacing);
    }

    if (scene.gravity.enabled) {
        w.header("gravity");
        w.raw("acceleration", TomlWriter::tuple(scene.gravity.acceleration));
    }
    if (scene.contacts.enabled) {
        w.header("contacts");
        w.real("stiffness", scene.contacts.stiffness);
        w.real("damping", scene.contacts.damping);
        w.boolean("clamp", scene.contacts.clamp);
        w.real("overlap_warning", scene.contacts.overlap_warning);
    }
    if (scene.walls.enabled) {
        w.header("walls");
        w.real("stiffness", scene.walls.stiffness);
        w.real("damping", scene.walls.damping);
        w.boolean("clamp", scene.walls.clamp);
        std::vector<std::string_view> sides;
        for (std::size_t s = 0; s < 4; ++s)
            if (scene.walls.sides[s]) sides.push_back(kSideNames[s]);
        w.list("sides", sides, [](std::string_view s) { return quoteTomlString(s); });
    }
    if (scene.drag.enabled) {
        w.header("drag");
        w.real("coefficient", scene.drag.coefficient);
    }
    if (scene.attractor.enabled) {
        w.header("attractor");
        w.list("path", scene.attractor.path, triple);
        w.real("radius", scene.attractor.radius);
        w.real("strength", scene.attractor.strength);
    }
    if (scene.velocity_threshold.enabled) {
        w.header("velocity_threshold");
        w.real("min_speed", scene.velocity_threshold.min_speed);
    }

    {
        const NumericsSettings& m = scene.numerics;
        w.header("numerics");
        w.string("state", toString(m.state));
        w.string("dashpot_velocity", toString(m.dashpot_velocity));
        w.string("sqrt", toString(m.sqrt));
        w.string("response", toString(m.response));
        w.string("integrator", toString(m.integrator));
    }
    if (scene.relax.enabled) {
        w.header("relax");
        w.real("max_overlap", scene.relax.max_overlap);
        if (scene.relax.max_speed > 0) w.real("max_speed", scene.relax.max_speed); // 0 = automatic
        w.integer("max_steps", scene.relax.max_steps);
    }

    w.header("output");
    w.string("trajectory", scene.output.trajectory);
    w.integer("every", scene.output.every);

    w.header("render");
    w.integer("width", scene.render.width);
    w.integer("height", scene.render.height);
    w.integer("every", scene.render.every);
    w.string("colormap", scene.render.colormap);
    if (scene.render.max_speed_auto) w.string("max_speed", "auto");
    else w.real("max_speed", scene.render.max_speed);
    w.list("overlays", scene.render.overlays, [](const std::string& s) { return quoteTomlString(s); });
    return w.take();
}

} // namespace particles
