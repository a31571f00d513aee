#include "effects/contacts.hpp"

#include "core/text.hpp"
#include "physics/tangential_spring.hpp"

namespace particles::detail {

std::string describeContacts(const ContactSettings& c, const NumericsSettings& numerics, const HashGrid& grid, bool listed) {
    return "spring-dashpot k = " + num(c.stiffness) + ", c = " + num(c.damping) + (c.clamp ? ", clamped" : "") +
           (numerics.sqrt != SqrtMode::Exact ? std::string(", ") + toString(numerics.sqrt) : "") +
           (numerics.response == CollisionResponse::Impulse ? ", impulse response" : "") + "; " +
           (listed ? std::string("over the neighbour list, each disk its own sum in partner-id order")
                   : std::to_string(grid.stripeCount()) + " stripes of " + std::to_string(grid.stripeWidth()) +
                         " columns along " + (grid.uIsX() ? "x" : "y") + ", two colours");
}

} // namespace particles::detail

namespace particles::detail {

std::string describeFriction(const FrictionSettings& f, double stiffness, double damping) {
    return "friction mu = " + num(f.friction) + ", tangential k_t = " + num(f.stiffnessFor(stiffness)) +
           (f.tangential_stiffness_auto ? " (k/3)" : "") + ", c_t = " + num(f.dampingFor(damping)) +
           (f.tangential_damping_auto ? " (c/3)" : "") +
           (f.rolling() ? ", rolling mu_r = " + num(f.rolling_friction) + ", k_r = " + num(f.rollingStiffnessFor(stiffness)) +
                              (f.rolling_stiffness_auto ? " (2.25 mu_r^2 k)" : "") +
                              ", c_r = " + num(f.rollingDampingFor(stiffness, damping)) +
                              (f.rolling_damping_auto ? " (c sqrt(k_r/2k))" : "")
                        : "");
}

} // namespace particles::detail
