#pragma once
// [drag]: linear drag a −= c·v, the same for every disk (unit of c: 1/s), on the velocity the
// dashpots see (lagged d/dt by default).

#include <string>

#include "effects/effect.hpp"
#include "particles/scene.hpp"

namespace particles::detail {

std::string describeDrag(const DragSettings& d);

template <class Real, class Pos>
class DragEffect final : public Effect<Real, Pos> {
public:
    explicit DragEffect(const DragSettings& settings) : m_settings(settings) {}

    const char* name() const override { return "drag"; }
    std::string describe(const HashGrid*) const override { return describeDrag(m_settings); }

    void apply(EffectContext<Real, Pos>& ctx) override {
        auto& p = ctx.store;
        const VelocitySource<Real> v = ctx.velocity;
        if (v.is_displacement) {
            const Real rate = static_cast<Real>(m_settings.coefficient / ctx.dt);
            return forEachSlot(ctx.executor, p.size(), [&](std::size_t i) {
                p.ax[i] -= rate * v.x[i];
                p.ay[i] -= rate * v.y[i];
            });
        }
        const Real c = static_cast<Real>(m_settings.coefficient);
        forEachSlot(ctx.executor, p.size(), [&](std::size_t i) {
            p.ax[i] -= c * v.x[i] * v.scale;
            p.ay[i] -= c * v.y[i] * v.scale;
        });
    }

private:
    DragSettings m_settings;
};

} // namespace particles::detail
