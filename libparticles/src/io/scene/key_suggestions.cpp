// "Did you mean": edit distance, the closest name, and the hints for unknown tables and keys.
#include "io/scene/key_suggestions.hpp"

#include "io/scene/scene_tables.hpp"
#include "io/scene_parser.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace particles {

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
    return scene_io::closestIn(name, candidates);
}

} // namespace detail

namespace detail::scene_io {

std::string closestIn(std::string_view name, Names candidates) {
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

std::string unknownRootMessage(const std::string& name, bool is_table) {
    std::string what = is_table ? "unknown table" : "unknown top-level key";
    std::string hint = closestIn(name, sceneTableNames());
    if (!is_table) {
        // A key written above every table header, or meant for another table.
        for (const SceneTable* t : sceneTables())
            if (contains(t->keys, name)) {
                hint = std::string(t->name) + "." + name;
                break;
            }
    }
    if (!hint.empty()) return what + "; did you mean '" + hint + "'?";
    return what + " (expected one of: " + plainList(sceneTableNames()) + ")";
}

std::string unknownKeyMessage(const std::string& name, Names allowed, Names close_names) {
    std::string what = "unknown key";
    if (const std::string hint = closestIn(name, close_names); !hint.empty())
        return what + "; did you mean '" + hint + "'?";
    if (findSceneTable(name) != nullptr)
        // The TOML pitfall: a key below a table header belongs to that table, so a line like
        // `contacts.stiffness = 1` after [[particles]] lands inside the group.
        return what + "; [" + name + "] is a table of its own: give it its own [" + name +
               "] header";
    std::vector<std::string_view> homes;
    for (const SceneTable* t : sceneTables())
        if (t->names_home && contains(t->keys, name)) homes.push_back(t->name);
    if (!homes.empty()) {
        what += "; it belongs in ";
        for (std::size_t i = 0; i < homes.size(); ++i)
            what += (i == 0 ? "[" : " or [") + std::string(homes[i]) + "]";
        return what;
    }
    return what + " (expected one of: " + plainList(allowed) + ")";
}

} // namespace detail::scene_io

} // namespace particles
