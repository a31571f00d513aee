#pragma once
// ParticleStore: the world's state as one contiguous array per component (structure of arrays).
//
// Layout (all arrays have size() entries, indexed by slot `index`):
//   x, y     position (unit: m), of type Pos: Real, or double under precision "mixed" (float32
//            elsewhere), which keeps positions exact far from the origin (docs/numerics.md H9, H14)
//   dx, dy   displacement over the last step, x − x_prev (docs/numerics.md H9: storing x_prev instead
//            loses a·dt² to round-off far from the origin in float32)
//   ax, ay   acceleration from forces (contacts, walls, drag, attractor); gravity is a constant
//            folded into the integrator and is not stored
//   radius, inv_mass
//   id       stable particle id of the slot (0…N−1 in scene order); index_of_id is the inverse
// The slots are reordered by grid cell now and then for locality; ids never change.
// The kernel data (x…inv_mass) is kept apart from the bookkeeping (id maps), as Box2D keeps its
// b2BodyState apart from b2Body.

#include <cstdint>
#include <vector>

namespace particles::detail {

template <class Real, class Pos = Real>
struct ParticleStore {
    std::vector<Pos> x, y;
    std::vector<Real> dx, dy, ax, ay, radius, inv_mass;
    std::vector<std::uint32_t> id;
    std::vector<std::uint32_t> index_of_id;

    std::size_t size() const { return x.size(); }

    void resize(std::size_t n) {
        x.assign(n, Pos(0));
        y.assign(n, Pos(0));
        for (auto* v : {&dx, &dy, &ax, &ay, &radius, &inv_mass}) v->assign(n, Real(0));
        id.assign(n, 0);
        index_of_id.assign(n, 0);
    }

    std::size_t bytes() const {
        return size() * (2 * sizeof(Pos) + 6 * sizeof(Real) + 2 * sizeof(std::uint32_t));
    }
};

} // namespace particles::detail
