// The listed contacts' pair pass as a Highway kernel (effects/contact_kernel.hpp). With
// Highway, hwy/foreach_target.h compiles this file once per target (HWY_TARGET_INCLUDE); the
// scalar reference and the dispatch live outside those passes.

#ifndef PARTICLES_CONTACT_KERNEL_SCALAR
#define PARTICLES_CONTACT_KERNEL_SCALAR

#include "effects/contact_kernel.hpp"

#include <algorithm>
#include <atomic>
#include <limits>

namespace particles::detail {
namespace {

/// One pair as contacts.hpp's scalar loop evaluates it (forEachOwnedPair and the force).
template <class Pos>
inline void scalarPair(const PairKernelInput<Pos>& in, std::uint32_t i, std::uint32_t j, float& fx, float& fy,
                       float& best) {
    const float rx = static_cast<float>(in.x[j] - in.x[i]), ry = static_cast<float>(in.y[j] - in.y[i]);
    const float d2 = rx * rx + ry * ry;
    const float S = in.radius[i] + in.radius[j];
    if (d2 < S * S) {
        const ContactGeometry<float> g = contactGeometry<SqrtMode::Exact>(rx, ry, d2, S, in.id[i], in.id[j]);
        const float v_normal = ((in.vx[j] - in.vx[i]) * g.nx + (in.vy[j] - in.vy[i]) * g.ny) * in.scale;
        const float f = in.law.force(g.delta, v_normal);
        fx = f * g.nx;
        fy = f * g.ny;
        best = std::max(best, g.delta);
    } else {
        fx = std::numeric_limits<float>::quiet_NaN();
    }
}

template <class Pos>
float scalarPairs(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                  const PairKernelInput<Pos>& in, float* fx, float* fy) {
    float best = 0.0f;
    for (std::size_t k = 0; k < count; ++k) scalarPair(in, owner[k], partner[k], fx[k], fy[k], best);
    return best;
}

} // namespace
} // namespace particles::detail

#endif // PARTICLES_CONTACT_KERNEL_SCALAR

#if PARTICLES_HAVE_HIGHWAY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "effects/contact_kernel.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace particles::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// x_j − x_i for the slot vectors j and i, in float lanes: float positions directly; double
/// ones in two double vectors of half as many lanes, each difference rounded to float as
/// static_cast<float> does (to nearest), then joined, so that no lane computes on padding.
template <class DF, class VI>
HWY_INLINE hn::Vec<DF> differenceOf(DF df, const float* HWY_RESTRICT base, VI j, VI i) {
    return hn::Sub(hn::GatherIndex(df, base, j), hn::GatherIndex(df, base, i));
}
template <class DF, class VI>
HWY_INLINE hn::Vec<DF> differenceOf(DF df, const double* HWY_RESTRICT base, VI j, VI i) {
#if HWY_TARGET == HWY_SCALAR
    const hn::Rebind<double, DF> dd;
    const hn::Rebind<std::int64_t, DF> dl;
    return hn::DemoteTo(df, hn::Sub(hn::GatherIndex(dd, base, hn::PromoteTo(dl, j)),
                                    hn::GatherIndex(dd, base, hn::PromoteTo(dl, i))));
#else
    const hn::Half<DF> dh;
    const hn::Rebind<double, decltype(dh)> dd;
    const hn::Rebind<std::int64_t, decltype(dh)> dl;
    const hn::Half<hn::DFromV<VI>> dih;
    const auto half = [&](auto jh, auto ih) {
        return hn::DemoteTo(dh, hn::Sub(hn::GatherIndex(dd, base, hn::PromoteTo(dl, jh)),
                                        hn::GatherIndex(dd, base, hn::PromoteTo(dl, ih))));
    };
    return hn::Combine(df, half(hn::UpperHalf(dih, j), hn::UpperHalf(dih, i)),
                       half(hn::LowerHalf(dih, j), hn::LowerHalf(dih, i)));
#endif
}

template <class Pos>
float pairForcesT(const std::uint32_t* HWY_RESTRICT owner, const std::uint32_t* HWY_RESTRICT partner, std::size_t count,
                  const PairKernelInput<Pos>& in, float* HWY_RESTRICT fx, float* HWY_RESTRICT fy) {
    const hn::ScalableTag<float> df;
    const hn::RebindToSigned<decltype(df)> di;
    const hn::RebindToUnsigned<decltype(df)> du;
    const std::size_t N = hn::Lanes(df);
    const auto zero = hn::Zero(df);
    const auto nan = hn::Set(df, std::numeric_limits<float>::quiet_NaN());
    const auto tiny = hn::Set(df, 1e-12f);
    const auto one = hn::Set(df, 1.0f);
    const auto scale = hn::Set(df, in.scale);
    const auto stiffness = hn::Set(df, in.law.stiffness);
    const auto damping = hn::Set(df, in.law.damping);
    auto best = zero;
    float best_scalar = 0.0f;
    std::size_t k = 0;
    for (; k + N <= count; k += N) {
        const auto i = hn::BitCast(di, hn::LoadU(du, owner + k));
        const auto j = hn::BitCast(di, hn::LoadU(du, partner + k));
        const auto rx = differenceOf(df, in.x, j, i), ry = differenceOf(df, in.y, j, i);
        const auto d2 = hn::Add(hn::Mul(rx, rx), hn::Mul(ry, ry));
        const auto S = hn::Add(hn::GatherIndex(df, in.radius, i), hn::GatherIndex(df, in.radius, j));
        const auto SS = hn::Mul(S, S);
        const auto touch = hn::Lt(d2, SS);
        if (hn::AllFalse(df, touch)) {
            hn::StoreU(nan, df, fx + k);
            continue;
        }
        // Coincident centres (d² ≤ 1e-12·S²): the scalar code's direction from the ids.
        const auto regular = hn::Gt(d2, hn::Mul(hn::Mul(tiny, S), S));
        if (!hn::AllFalse(df, hn::AndNot(regular, touch))) {
            best_scalar = std::max(best_scalar, scalarPairs(owner + k, partner + k, N, in, fx + k, fy + k));
            continue;
        }
        const auto d = hn::Sqrt(d2);
        const auto inv_d = hn::Div(one, d);
        const auto nx = hn::Mul(rx, inv_d), ny = hn::Mul(ry, inv_d);
        const auto delta = hn::Div(hn::Sub(SS, d2), hn::Add(S, d));
        const auto dvx = hn::Sub(hn::GatherIndex(df, in.vx, j), hn::GatherIndex(df, in.vx, i));
        const auto dvy = hn::Sub(hn::GatherIndex(df, in.vy, j), hn::GatherIndex(df, in.vy, i));
        const auto v_normal = hn::Mul(hn::Add(hn::Mul(dvx, nx), hn::Mul(dvy, ny)), scale);
        auto f = hn::Sub(hn::Mul(stiffness, delta), hn::Mul(damping, v_normal));
        if (in.law.clamp) f = hn::IfThenZeroElse(hn::Lt(f, zero), f); // std::max(f, 0)
        hn::StoreU(hn::IfThenElse(touch, hn::Mul(f, nx), nan), df, fx + k);
        hn::StoreU(hn::Mul(f, ny), df, fy + k);
        // std::max(best, δ) lane by lane: a NaN δ is skipped as the scalar loop skips it.
        const auto d_touch = hn::IfThenElseZero(touch, delta);
        best = hn::IfThenElse(hn::Lt(best, d_touch), d_touch, best);
    }
    best_scalar = std::max(best_scalar, scalarPairs(owner + k, partner + k, count - k, in, fx + k, fy + k));
    return std::max(best_scalar, hn::GetLane(hn::MaxOfLanes(df, best)));
}

float pairForcesPosF(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                     const PairKernelInput<float>& in, float* fx, float* fy) {
    return pairForcesT(owner, partner, count, in, fx, fy);
}
float pairForcesPosD(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                     const PairKernelInput<double>& in, float* fx, float* fy) {
    return pairForcesT(owner, partner, count, in, fx, fy);
}
const char* targetName() { return hwy::TargetName(HWY_TARGET); }

} // namespace particles::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();
#endif // PARTICLES_HAVE_HIGHWAY

#if !PARTICLES_HAVE_HIGHWAY || HWY_ONCE
namespace particles::detail {

#if PARTICLES_HAVE_HIGHWAY
HWY_EXPORT(pairForcesPosF);
HWY_EXPORT(pairForcesPosD);
HWY_EXPORT(targetName);

float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<float>& in, float* fx, float* fy) {
    return HWY_DYNAMIC_DISPATCH(pairForcesPosF)(owner, partner, count, in, fx, fy);
}
float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<double>& in, float* fx, float* fy) {
    return HWY_DYNAMIC_DISPATCH(pairForcesPosD)(owner, partner, count, in, fx, fy);
}

std::vector<SimdTarget> simdTargets() {
    std::vector<SimdTarget> out;
    for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) out.push_back({t, hwy::TargetName(t)});
    return out;
}
void restrictSimdTargets(std::int64_t bits) {
    hwy::SetSupportedTargetsForTest(bits);
    hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}
std::string activeSimdTarget() { return HWY_DYNAMIC_DISPATCH(targetName)(); }
std::string simdBuildInfo() {
    std::string compiled;
    for (std::int64_t targets = HWY_TARGETS; targets != 0; targets &= targets - 1) {
        if (!compiled.empty()) compiled += ',';
        compiled += hwy::TargetName(targets & -targets);
    }
    return compiled + " (this CPU: " + activeSimdTarget() + ")";
}
#else
float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<float>& in, float* fx, float* fy) {
    return scalarPairs(owner, partner, count, in, fx, fy);
}
float pairForces(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                 const PairKernelInput<double>& in, float* fx, float* fy) {
    return scalarPairs(owner, partner, count, in, fx, fy);
}
std::vector<SimdTarget> simdTargets() { return {}; }
void restrictSimdTargets(std::int64_t) {}
std::string activeSimdTarget() { return "scalar"; }
std::string simdBuildInfo() { return "none"; }
#endif

float pairForcesScalar(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                       const PairKernelInput<float>& in, float* fx, float* fy) {
    return scalarPairs(owner, partner, count, in, fx, fy);
}
float pairForcesScalar(const std::uint32_t* owner, const std::uint32_t* partner, std::size_t count,
                       const PairKernelInput<double>& in, float* fx, float* fy) {
    return scalarPairs(owner, partner, count, in, fx, fy);
}

namespace {

std::atomic<bool> g_scalar_pairs{false};

/// The owner and the partner of each pair of the owners [begin, end), by pair number from the
/// first: the lanes' index vectors. Per thread, reused from chunk to chunk.
template <class Pos>
float listedPairsOf(const NeighbourList& list, std::size_t begin, std::size_t end, const PairKernelInput<Pos>& in,
                    float* fx, float* fy) {
    thread_local std::vector<std::uint32_t> owner, partner;
    const std::uint32_t* pair_begin = list.pairBegin();
    const std::uint32_t q0 = pair_begin[begin], count = pair_begin[end] - q0;
    owner.resize(count);
    partner.resize(count);
    for (std::size_t i = begin; i < end; ++i) {
        const std::uint32_t owned = pair_begin[i + 1] - pair_begin[i];
        const std::uint32_t* tail = list.partners() + list.offsets()[i + 1] - owned; // the row's owned tail
        for (std::uint32_t m = 0; m < owned; ++m) {
            owner[pair_begin[i] - q0 + m] = static_cast<std::uint32_t>(i);
            partner[pair_begin[i] - q0 + m] = tail[m];
        }
    }
    if (g_scalar_pairs.load(std::memory_order_relaxed))
        return scalarPairs(owner.data(), partner.data(), count, in, fx + q0, fy + q0);
    return pairForces(owner.data(), partner.data(), count, in, fx + q0, fy + q0);
}

} // namespace

void useScalarPairForces(bool scalar) { g_scalar_pairs.store(scalar); }

float listedPairForces(const NeighbourList& list, std::size_t begin, std::size_t end,
                       const PairKernelInput<float>& in, float* fx, float* fy) {
    return listedPairsOf(list, begin, end, in, fx, fy);
}
float listedPairForces(const NeighbourList& list, std::size_t begin, std::size_t end,
                       const PairKernelInput<double>& in, float* fx, float* fy) {
    return listedPairsOf(list, begin, end, in, fx, fy);
}

} // namespace particles::detail
#endif
