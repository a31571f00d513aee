#pragma once
// The pipeline: the scene's effects, built once (docs/design.md, "Pipeline"). This is the only
// place that switches over the scene's tables and over the kernel variants (numerics.sqrt,
// numerics.response); the engine only walks the list.
//
// Step order (each stage a parallel phase; a stage reads what the one before it wrote):
//   integrate   the state form's update (physics/state_form.hpp), gravity and the velocity
//               threshold folded in; zero a; check finite and inside the world
//   grid        counting sort into cells (grid/hash_grid.hpp) and the neighbour list
//               (grid/neighbour_list.hpp), when a disk may have moved skin/2 since the last;
//               at such a rebuild, every `reorder_every` steps, the arrays are permuted by cell
//               (with contacts only; without the list: sort every step)
//   contacts    effects/contacts.hpp                                    depends on: grid
//   walls       effects/walls.hpp
//   segments    effects/segments.hpp
//   drag        effects/drag.hpp
//   attractor   effects/attractor.hpp
// Adding an effect: its file under effects/, its table under io/scene/, and one line here.

#include <cstddef>
#include <memory>
#include <vector>

#include "effects/attractor.hpp"
#include "effects/contacts.hpp"
#include "effects/frictional_contacts.hpp"
#include "effects/drag.hpp"
#include "effects/effect.hpp"
#include "effects/segments.hpp"
#include "core/time_step.hpp"
#include "effects/walls.hpp"
#include "particles/scene.hpp"

namespace particles::detail {

template <class Real, class Pos>
using EffectList = std::vector<std::unique_ptr<Effect<Real, Pos>>>;

/// Whether the scene needs the hash grid of disks (a stage of its own, before the effects).
inline bool needsGrid(const Scene& scene) { return scene.contacts.enabled; }

/// Whether the contacts take their pairs from the neighbour list (the impulse response's
/// Gauss–Seidel order needs each pair once: the grid's).
inline bool usesNeighbourList(const Scene& scene) {
    return scene.contacts.enabled && scene.contacts.neighbour_list &&
           scene.numerics.response != CollisionResponse::Impulse;
}

/// The neighbour list's skin for disks of largest radius radius_max (unit: m); 0 without it.
inline double neighbourSkin(const Scene& scene, double radius_max) {
    if (!usesNeighbourList(scene)) return 0.0;
    return scene.contacts.skin_auto ? kAutoSkinDiameters * 2.0 * radius_max : scene.contacts.skin;
}

/// Whether some segment wall has friction (the disks then keep a slip per segment they touch).
inline bool hasSegmentFriction(const Scene& scene) {
    for (const SegmentWall& w : scene.segments)
        if (w.tangential.enabled()) return true;
    return false;
}

/// Whether some segment wall has rolling resistance (the disks then keep a ξ_r per segment slot).
inline bool hasSegmentRolling(const Scene& scene) {
    for (const SegmentWall& w : scene.segments)
        if (w.tangential.rolling()) return true;
    return false;
}

/// Whether the disks rotate: friction on contacts or walls gives them torques (docs/numerics.md
/// §7). Without it no disk carries ω, torque or slip.
inline bool rotates(const Scene& scene) {
    return (scene.contacts.enabled && scene.contacts.tangential.enabled()) ||
           (scene.walls.enabled && scene.walls.tangential.enabled()) || hasSegmentFriction(scene);
}

/// Throws ConfigError when the scene's friction cannot run with its other settings.
void checkFriction(const Scene& scene);

template <class Real, class Pos>
std::unique_ptr<Effect<Real, Pos>> makeContacts(const Scene& s) {
    if (s.contacts.tangential.enabled()) return std::make_unique<FrictionalContactsEffect<Real, Pos>>(s.contacts, s.numerics);
    const bool impulse = s.numerics.response == CollisionResponse::Impulse;
    const bool listed = usesNeighbourList(s);
    auto make = [&](auto mode) -> std::unique_ptr<Effect<Real, Pos>> {
        constexpr SqrtMode kMode = decltype(mode)::value;
        if (impulse) return std::make_unique<ContactsEffect<Real, Pos, kMode, true>>(s.contacts, s.numerics, false);
        return std::make_unique<ContactsEffect<Real, Pos, kMode, false>>(s.contacts, s.numerics, listed);
    };
    switch (s.numerics.sqrt) {
    case SqrtMode::Exact: return make(std::integral_constant<SqrtMode, SqrtMode::Exact>{});
    case SqrtMode::Rsqrt: return make(std::integral_constant<SqrtMode, SqrtMode::Rsqrt>{});
    case SqrtMode::RsqrtCancellationFree: return make(std::integral_constant<SqrtMode, SqrtMode::RsqrtCancellationFree>{});
    case SqrtMode::RsqrtNewton: return make(std::integral_constant<SqrtMode, SqrtMode::RsqrtNewton>{});
    }
    return make(std::integral_constant<SqrtMode, SqrtMode::Exact>{});
}

/// The effects the scene names, in step order.
template <class Real, class Pos>
EffectList<Real, Pos> buildEffects(const Scene& s) {
    EffectList<Real, Pos> effects;
    if (s.contacts.enabled) effects.push_back(makeContacts<Real, Pos>(s));
    if (s.walls.enabled) effects.push_back(std::make_unique<WallsEffect<Real, Pos>>(s.walls, s.world_size));
    if (!s.segments.empty()) effects.push_back(std::make_unique<SegmentsEffect<Real, Pos>>(s.segments, s.world_size));
    if (s.drag.enabled) effects.push_back(std::make_unique<DragEffect<Real, Pos>>(s.drag));
    if (s.attractor.enabled) effects.push_back(std::make_unique<AttractorEffect<Real, Pos>>(s.attractor));
    return effects;
}

/// The fixed obstacles' springs, for the time-step analysis (core/time_step.hpp).
std::vector<ObstacleSpring> obstacleSprings(const Scene& scene);

/// Engine state per disk for this scene's pipeline (`info`, the memory check before a run).
std::size_t bytesPerParticle(const Scene& scene);

/// Throws ConfigError when the scene's estimate exceeds this machine's physical memory.
void checkMemory(const Scene& scene);

} // namespace particles::detail
