// The registry of scene tables (see scene_tables.hpp): adding a table adds a declaration and a line
// of kTables below.
#include "io/scene/scene_tables.hpp"

#include <algorithm>
#include <array>
#include <iterator>

namespace particles::detail::scene_io {

extern const SceneTable kWorldTable;
extern const SceneTable kTimeTable;
extern const SceneTable kParticlesTable;
extern const SceneTable kGravityTable;
extern const SceneTable kContactsTable;
extern const SceneTable kWallsTable;
extern const SceneTable kSegmentsTable;
extern const SceneTable kDragTable;
extern const SceneTable kAttractorTable;
extern const SceneTable kVelocityThresholdTable;
extern const SceneTable kNumericsTable;
extern const SceneTable kRelaxTable;
extern const SceneTable kOutputTable;
extern const SceneTable kRenderTable;

namespace {

// Read and written in this one order, docs/design.md's: world before particles (a group's default
// region is the world), time before numerics (stateConflict reads time.precision).
constexpr const SceneTable* kTables[] = {
    &kWorldTable,
    &kTimeTable,
    &kParticlesTable,
    &kGravityTable,
    &kContactsTable,
    &kWallsTable,
    &kSegmentsTable,
    &kDragTable,
    &kAttractorTable,
    &kVelocityThresholdTable,
    &kNumericsTable,
    &kRelaxTable,
    &kOutputTable,
    &kRenderTable,
};

} // namespace

std::span<const SceneTable* const> sceneTables() { return kTables; }

Names sceneTableNames() {
    static const auto names = [] {
        std::array<std::string_view, std::size(kTables)> out;
        std::transform(std::begin(kTables), std::end(kTables), out.begin(),
                       [](const SceneTable* t) { return t->name; });
        return out;
    }();
    return names;
}

const SceneTable* findSceneTable(std::string_view name) {
    for (const SceneTable* t : kTables)
        if (t->name == name) return t;
    return nullptr;
}

} // namespace particles::detail::scene_io

namespace particles {

std::vector<std::string> sceneKeys() {
    std::vector<std::string> keys;
    for (const auto* table : detail::scene_io::sceneTables())
        for (const std::string_view key : table->keys) keys.push_back(std::string(table->name) + "." + std::string(key));
    return keys;
}

} // namespace particles
