#pragma once
// The plan of a sweep: which runs there are, in which order, with which overrides and seeds.
//
// A plan is pure data computed from the command line (no files, no processes), so that the same
// command always gives the same runs, and a shard, a resume or a merge on another machine agrees
// with the sweep that started it:
//
//   axes      one per --vary KEY=V1,V2,… in the order given; each value is the TOML text that
//             goes to the scene as the override KEY=V (lin:/log: ranges are expanded to text)
//   runs      every combination, the first axis varying slowest (row-major, as nested loops in
//             the order of the --vary options), each combination repeated for K seeds, the seed
//             innermost:  j = combination · K + r,  r = j mod K the replicate
//   seeds     group g (0-based) of run j gets  seed = S + r · G + g  (S = --seed, G = the
//             scene's group count). The seed depends on the replicate only, never on the
//             combination: every combination starts from the same K packings (common random
//             numbers), so a difference between two rows is the parameters', not the luck of
//             the spawn. The engine hashes the seed (splitmix64), so neighbouring seeds give
//             independent streams.
//   names     runs/<j, zero-padded>-<8 hex digits of FNV-1a of "key=value" lines and the seed>
//   shards    --shard I/N takes the runs with j mod N = I
//
// Nothing here reads the scene: the caller validates every value against it (sweep_command.cpp).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace particles::app::sweep {

/// One --vary option: a scene key and its values (TOML text, in the order given).
struct Axis {
    std::string key;
    std::vector<std::string> values;
    std::string spec; ///< the option as given, for messages: "contacts.stiffness=1e4,1e5"
};

/// Splits `text` at `separator`s that are outside brackets, braces and quotes, so an array value
/// keeps its commas: "[0,-1],[0,-2]" → "[0,-1]", "[0,-2]". Parts are trimmed.
std::vector<std::string> splitTopLevel(std::string_view text, char separator);

/// Expands one item: "lin:START:STOP:COUNT" (COUNT evenly spaced values, both ends included),
/// "log:START:STOP:COUNT" (evenly spaced in log10; START, STOP > 0), or any other text as one
/// value. Generated numbers are rounded to 15 significant digits (so lin:0:1:11 gives 0.3, not
/// 0.30000000000000004) and written as integers when they are whole (so log:100:1e4:3 can set
/// particles.count). Throws ConfigError.
std::vector<std::string> expandItem(std::string_view item);

/// Parses "KEY=V1,V2,…" (items as in expandItem). Throws ConfigError on a missing '=', an empty
/// key, an empty list or an empty item ("1,,2").
Axis parseVary(const std::string& text);

/// --shard I/N.
struct Shard {
    int index = 0;
    int count = 1;
    bool contains(std::int64_t run_index) const { return run_index % count == index; }
};
/// Parses "I/N" with 0 <= I < N. Throws ConfigError.
Shard parseShard(const std::string& text);

struct RunSpec {
    std::int64_t index = 0;
    std::vector<std::string> values;   ///< one per axis
    int replicate = 0;                 ///< r = index mod K
    std::int64_t seed = 0;             ///< group 0's seed (the others: seed + g)
    std::vector<std::string> overrides; ///< KEY=VALUE for the axes, then particles[g].seed=…
    std::string name;                  ///< folder under DIR/runs/
};

struct Plan {
    std::vector<Axis> axes;
    int seeds = 1;               ///< K
    std::int64_t seed = 1;       ///< S
    int group_count = 1;         ///< G
    std::vector<RunSpec> runs;
};

/// Every combination × K seeds. Throws ConfigError when K < 1, G < 1, a key appears twice, or the
/// plan would have more than kMaxRuns runs.
Plan makePlan(std::vector<Axis> axes, int seeds, std::int64_t seed, int group_count);
inline constexpr std::int64_t kMaxRuns = 1000000;

/// True for a key that names a group's seed (particles.seed, particles[1].seed, particles.1.seed):
/// the sweep sets those itself.
bool isSeedKey(std::string_view key);

/// FNV-1a, 64 bits: stable on every platform (folder names and the plan's identity).
std::uint64_t fnv1a(std::string_view text, std::uint64_t hash = 0xcbf29ce484222325ull);

} // namespace particles::app::sweep
