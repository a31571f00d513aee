// Scene parser: TOML text → validated Scene, and the resolved Scene back to TOML
// (docs/design.md, "Scene file (TOML)"). The tables themselves live in scene/, one file each, listed in
// the registry scene/scene_tables.cpp; this file holds the entry points and the stages around them.
//
// Stages, in order:
//   1. toml++ parses the text into a tree; a syntax error becomes "file:line:col: TOML syntax error".
//   2. Each --set override is grafted onto that tree (creating tables the scene lacks), so an
//      override goes through exactly the validation a value in the file does. Every node grafted
//      or created by an override is remembered in a node → override map; an error in such a node
//      names the override ("--set contacts.stiffness=-1: contacts.stiffness: must be > 0").
//   3. The root check: every root entry names a table of the registry and has its shape.
//   4. Each table's reader (registry order) walks its table: first every key is checked against
//      that table's schema (so a typo is reported as a typo, with a "did you mean", not as a
//      missing key), then every value is read, type-checked and range-checked. The first error
//      throws ConfigError; there is no partial Scene.
//
// Every message is "<file>:<line>: <dotted key>: <what is wrong>" (SourceLocation::str() is the
// prefix); scene/table_reader.hpp says which line each kind of error names.
#include "io/scene/key_suggestions.hpp"
#include "io/scene/scene_tables.hpp"
#include "io/scene/table_reader.hpp"
#include "io/scene/toml_writer.hpp"

#include "particles/errors.hpp"
#include "particles/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace particles {
namespace {

using detail::scene_io::describeType;
using detail::scene_io::findSceneTable;
using detail::scene_io::indexed;
using detail::scene_io::inFileOrder;
using detail::scene_io::SceneTable;
using detail::scene_io::sceneTables;
using detail::scene_io::SetOrigins;
using detail::scene_io::TableReader;
using detail::scene_io::unknownRootMessage;

// ------------------------------------------------------------------------------------------------
// --set
// ------------------------------------------------------------------------------------------------

void adopt(SetOrigins& set_origin, const toml::node& node, const std::string& origin) {
    set_origin[&node] = origin;
    if (const auto* t = node.as_table()) {
        for (auto&& [k, v] : *t) adopt(set_origin, v, origin);
    } else if (const auto* a = node.as_array()) {
        for (const auto& v : *a) adopt(set_origin, v, origin);
    }
}

void forget(SetOrigins& set_origin, const toml::node& node) {
    set_origin.erase(&node);
    if (const auto* t = node.as_table()) {
        for (auto&& [k, v] : *t) forget(set_origin, v);
    } else if (const auto* a = node.as_array()) {
        for (const auto& v : *a) forget(set_origin, v);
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

/// Grafts one --set KEY=VALUE onto `root`, remembering every node it adds in `set_origin`.
void applyOverride(toml::table& root, const std::string& text, SetOrigins& set_origin) {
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
                if (child) forget(set_origin, *child);
                tbl->insert_or_assign(part.name, std::move(value));
                adopt(set_origin, *tbl->get(part.name), origin);
                return;
            }
            if (child == nullptr) {
                // A table the scene lacks: create it (--set gravity.acceleration=[0,-1] enables
                // gravity). [[particles]] is an array of tables: create one group.
                const SceneTable* entry = cur == &root ? findSceneTable(part.name) : nullptr;
                if (entry != nullptr && entry->array_of_tables) {
                    toml::array groups;
                    groups.push_back(toml::table{});
                    tbl->insert(part.name, std::move(groups));
                } else {
                    tbl->insert(part.name, toml::table{});
                }
                child = tbl->get(part.name);
                adopt(set_origin, *child, origin);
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
                forget(set_origin, *arr->get(index));
                arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(index), std::move(value));
                adopt(set_origin, *arr->get(index), origin);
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

// ------------------------------------------------------------------------------------------------
// The root check
// ------------------------------------------------------------------------------------------------

/// Every root entry names a registered table and has its shape: a table, or for [[particles]] an
/// array of tables. The first bad entry in the file wins.
void checkRoot(const TableReader& in, const toml::table& root) {
    for (const auto& [key, node] : inFileOrder(root)) {
        const toml::key& k = *key;
        const toml::node& v = *node;
        const std::string name(k.str());
        const int line = static_cast<int>(k.source().begin.line);
        const SceneTable* table = findSceneTable(name);
        const bool is_table = v.is_table() || v.is_array_of_tables();
        if (table == nullptr) in.fail(&v, name, unknownRootMessage(name, is_table), line);
        if (table->array_of_tables) {
            if (v.is_table())
                in.fail(&v, name,
                        "expected an array of tables ([[" + name +
                            "]], double brackets), got a table");
            const auto* elements = v.as_array();
            if (elements == nullptr)
                in.fail(&v, name,
                        "expected an array of tables ([[" + name + "]]), got " + describeType(v));
            for (std::size_t i = 0; i < elements->size(); ++i)
                if (!elements->get(i)->is_table())
                    in.fail(elements->get(i), indexed(name, i),
                            "expected a table, got " + describeType(*elements->get(i)));
        } else if (!v.is_table()) {
            in.fail(&v, name, "expected a table ([" + name + "]), got " + describeType(v));
        }
    }
}

} // namespace

// ------------------------------------------------------------------------------------------------
// Public API
// ------------------------------------------------------------------------------------------------

Scene parseScene(const std::string& toml_text, const std::string& source_name,
                 const std::vector<std::string>& overrides, const std::string& base_dir) {
    const std::string source = source_name.empty() ? std::string("<scene>") : source_name;
    const std::string folder = base_dir.empty() ? std::string(".") : base_dir;
    toml::table root;
    try {
        root = toml::parse(toml_text, std::string_view(source));
    } catch (const toml::parse_error& e) {
        const auto& at = e.source().begin;
        throw ConfigError(source + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                          ": TOML syntax error: " + std::string(e.description()));
    }
    SetOrigins set_origin;
    for (const std::string& text_override : overrides)
        applyOverride(root, text_override, set_origin);

    const TableReader in(source, folder, set_origin);
    Scene scene;
    scene.source = source;
    scene.base_dir = folder;
    checkRoot(in, root);
    for (const SceneTable* table : sceneTables()) table->read(in, root.get(table->name), scene);
    return scene;
}

void validateScene(const Scene& scene) {
    (void)parseScene(sceneToToml(scene), scene.source.empty() ? "scene" : scene.source, {},
                     scene.base_dir.empty() ? "." : scene.base_dir);
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (file == nullptr) {
        // No such file is a mistake on the command line (exit 2), not a failing disk (exit 1).
        if (errno == ENOENT || errno == ENOTDIR) throw ConfigError(path + ": no such scene file");
        throw IoError("cannot read scene file '" + path + "': " + std::strerror(errno));
    }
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
    detail::scene_io::TomlWriter out;
    out.comment("resolved scene" + (scene.source.empty() ? std::string() : " of " + scene.source) +
                ": every default filled in");
    for (const SceneTable* table : sceneTables()) table->write(out, scene);
    return out.take();
}

} // namespace particles
