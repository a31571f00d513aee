#include "option_suggestions.hpp"

#include <algorithm>
#include <cctype>

#include <CLI/CLI.hpp>

namespace particles::app {
namespace {

/// Levenshtein distance (insertions, deletions, substitutions).
std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = up;
        }
    }
    return row[b.size()];
}

std::vector<std::string> knownOptions(const CLI::App& command) {
    std::vector<std::string> names;
    for (const CLI::Option* option : command.get_options()) {
        for (const auto& name : option->get_lnames()) names.push_back("--" + name);
        for (const auto& name : option->get_snames()) names.push_back("-" + name);
    }
    return names;
}

} // namespace

std::vector<std::string> optionSuggestions(const CLI::App& command, int argc, const char* const* argv) {
    const std::vector<std::string> known = knownOptions(command);
    std::vector<std::string> out;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        // An option, not a negative number given as a value.
        if (arg.size() < 2 || arg[0] != '-' || !(std::isalpha(static_cast<unsigned char>(arg[1])) || arg[1] == '-'))
            continue;
        arg = arg.substr(0, arg.find('='));
        if (arg == "--" || std::find(known.begin(), known.end(), arg) != known.end()) continue;
        const std::string* best = nullptr;
        std::size_t best_distance = 0;
        for (const auto& name : known) {
            const std::size_t d = editDistance(arg, name);
            if (best == nullptr || d < best_distance) best = &name, best_distance = d;
        }
        if (best != nullptr && best_distance <= std::max<std::size_t>(2, arg.size() / 3))
            out.push_back(arg + ": did you mean " + *best + "?");
    }
    return out;
}

} // namespace particles::app
