#pragma once
/// The registry of scene tables: one SceneTable per top-level table of a scene file, each defined
/// in its own file (scene/<name>_table.cpp) and listed once in scene_tables.cpp. The registry
/// drives every place that used to keep its own copy of the schema:
///
///   - the root check (io/scene_parser.cpp): a root entry must name a table here, and be a table
///     (or an array of tables where `array_of_tables`);
///   - the hints (key_suggestions.cpp): "did you mean 'contacts'?", the list of valid tables,
///     "did you mean 'time.dt'?" for a key above every header, "it belongs in [walls]";
///   - the parse: every table's `read`, in registry order;
///   - sceneToToml: every table's `write`, in the same order.
///
/// Adding a table: write scene/<name>_table.cpp defining `extern const SceneTable k<Name>Table`,
/// list it in scene_tables.cpp (a declaration and a registry line), and add the file to
/// particles_core's sources in libparticles/CMakeLists.txt.
///
/// Every entry is constant-initialised (string views, spans over constexpr arrays, function
/// pointers), so there is no static-initialisation order to mind.
///
/// Rejected: tables registering themselves from a static object in their own file. A static
/// library drops object files that nothing references, and the order (which decides the first
/// error and the written section order) would be the linker's.

#include "io/scene/table_reader.hpp"
#include "io/scene/toml_writer.hpp"
#include "particles/scene.hpp"

#include <span>
#include <string_view>

namespace particles::detail::scene_io {

struct SceneTable {
    std::string_view name; ///< the header: "contacts" for [contacts]
    /// Every key the table may hold: the root check's "did you mean 'contacts.stiffness'?" and the
    /// "it belongs in [contacts]" hint look here. (A [[particles]] group's keys depend on its
    /// spawn kind; these are all of them, and particles_table.cpp checks the rest.)
    Names keys;
    /// Reads the table into `scene`. `node` is the root's entry for this table, nullptr when the
    /// scene lacks it (a reader decides whether that is an error or the defaults). The first error
    /// throws ConfigError.
    void (*read)(const TableReader& in, const toml::node* node, Scene& scene);
    /// Appends the table's section of the resolved scene, or nothing (a disabled effect).
    void (*write)(TomlWriter& out, const Scene& scene);
    /// [[particles]]: the root entry is an array of tables, and --set particles.count=… creates
    /// one group when the scene has none.
    bool array_of_tables = false;
    /// Whether an unknown key in another table may be told "it belongs in [name]". False for
    /// [[particles]]: its keys (radius, velocity, …) are a group's, and [particles] would be the
    /// wrong header for an array of tables.
    bool names_home = true;
};

/// Every table, in reading and writing order (scene_tables.cpp says why one order serves both).
std::span<const SceneTable* const> sceneTables();
/// The tables' names in registry order: "world", "time", "particles", …
Names sceneTableNames();
/// The table named `name`, or nullptr.
const SceneTable* findSceneTable(std::string_view name);

} // namespace particles::detail::scene_io
