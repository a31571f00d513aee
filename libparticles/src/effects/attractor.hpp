#pragma once
// [attractor]: the seed's mouse drag, scripted. A point moves along keyframes (linear between
// them, held before the first and after the last) and pulls every disk within `radius` with
// a = strength·(p(t) − x) (unit of strength: 1/s²).

#include <array>
#include <string>

#include "effects/effect.hpp"
#include "particles/scene.hpp"

namespace particles::detail {

std::string describeAttractor(const AttractorSettings& a);
/// The attractor's position at time t (unit: m).
std::array<double, 2> attractorPosition(const AttractorSettings& a, double t);

template <class Real, class Pos>
class AttractorEffect final : public Effect<Real, Pos> {
public:
    explicit AttractorEffect(const AttractorSettings& settings) : m_settings(settings) {}

    const char* name() const override { return "attractor"; }
    std::string describe(const HashGrid*) const override { return describeAttractor(m_settings); }

    void apply(EffectContext<Real, Pos>& ctx) override {
        auto& p = ctx.store;
        const auto target = attractorPosition(m_settings, ctx.time);
        const Pos px = static_cast<Pos>(target[0]), py = static_cast<Pos>(target[1]);
        const Real r2 = static_cast<Real>(m_settings.radius * m_settings.radius);
        const Real strength = static_cast<Real>(m_settings.strength);
        forEachSlot(ctx.executor, p.size(), [&](std::size_t i) {
            const Real rx = static_cast<Real>(px - p.x[i]), ry = static_cast<Real>(py - p.y[i]);
            if (rx * rx + ry * ry < r2) {
                p.ax[i] += strength * rx;
                p.ay[i] += strength * ry;
            }
        });
    }

private:
    AttractorSettings m_settings;
};

} // namespace particles::detail
