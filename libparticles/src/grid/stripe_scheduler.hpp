#pragma once
// StripeScheduler: the two-colour parallel pair loop.
//
// Invariant (checked in PARTICLES_VALIDATE builds): stripe width >= 2 columns, cell size >= the
// largest contact distance. The half stencil of a cell (cu, cv) is itself, (cu, cv+1) and
// (cu+1, cv-1 … cv+1), so a stripe task writes only particles in its own columns and the first
// column of the next stripe. Stripes s and s+2 therefore never write the same particle: all even
// stripes run in parallel, then (a barrier) all odd stripes. No locks, no atomics.
//
// Determinism: each particle's accumulation order is fixed by the stripe order within a colour,
// the colour order and the cell order, none of which depend on the executor. Results are bitwise
// identical for every backend and thread count.
//
// Rejected alternative: per-thread force buffers reduced after the loop (HOOMD's CPU path) cost
// N × threads memory and a reduction whose order depends on the thread count.

#include <cstdint>

#include "grid/hash_grid.hpp"
#include "particles/executor.hpp"

#ifdef PARTICLES_VALIDATE
#include <cstdio>
#include <cstdlib>
#endif

namespace particles::detail {

/// Runs stripe_task(s) for every stripe, even stripes first, then odd ones.
template <class F>
void runStriped(Executor& executor, int stripes, F&& stripe_task) {
    const int even = (stripes + 1) / 2, odd = stripes / 2;
    executor.parallelFor(even, [&](int t) { stripe_task(2 * t); });
    // depends on: every even stripe finished (they wrote the first column of each odd stripe)
    if (odd > 0) executor.parallelFor(odd, [&](int t) { stripe_task(2 * t + 1); });
}

/// Calls visit(i, j, rx, ry, d2, S) for every pair of stripe s that touches (d2 < S², with
/// r = (rx, ry) from i to j and S = r_i + r_j), each pair once. Positions of type Pos (double
/// under precision "mixed"): r is their difference, rounded once to Real.
template <class Real, class Pos, class Visit>
void forEachTouchingPairInStripe(const HashGrid& grid, int s, const Pos* x, const Pos* y, const Real* radius,
                                 Visit&& visit) {
    const int nu = grid.nu(), nv = grid.nv();
    const std::uint32_t* start = grid.cellStart();
    const std::uint32_t* items = grid.items();
    const int col_end = grid.stripeColumnBegin(s + 1);
#ifdef PARTICLES_VALIDATE
    const std::uint32_t write_end = start[static_cast<std::size_t>(std::min(col_end + 1, nu)) * nv];
#endif
    auto pairs = [&](std::uint32_t i, Pos xi, Pos yi, Real ri, std::uint32_t b0, std::uint32_t b1) {
        for (std::uint32_t b = b0; b < b1; ++b) {
            const std::uint32_t j = items[b];
            const Real rx = static_cast<Real>(x[j] - xi), ry = static_cast<Real>(y[j] - yi);
            const Real d2 = rx * rx + ry * ry;
            const Real S = ri + radius[j];
            if (d2 < S * S) visit(i, j, rx, ry, d2, S);
        }
    };
    for (int cu = grid.stripeColumnBegin(s); cu < col_end; ++cu) {
        const bool has_next_column = cu + 1 < nu;
        for (int cv = 0; cv < nv; ++cv) {
            const std::size_t c = static_cast<std::size_t>(cu) * nv + cv;
            const std::uint32_t a0 = start[c], a1 = start[c + 1];
            if (a0 == a1) continue;
            // (cu, cv) after a, then (cu, cv+1): one contiguous range of items.
            const std::uint32_t same_end = cv + 1 < nv ? start[c + 2] : a1;
            // (cu+1, cv-1 … cv+1): contiguous too.
            std::uint32_t next0 = 0, next1 = 0;
            if (has_next_column) {
                const std::size_t n0 = c + nv - (cv > 0 ? 1 : 0);
                const std::size_t n1 = c + nv + (cv + 1 < nv ? 2 : 1);
                next0 = start[n0];
                next1 = start[n1];
#ifdef PARTICLES_VALIDATE
                if (next1 > write_end) {
                    std::fprintf(stderr, "PARTICLES_VALIDATE: stripe %d writes beyond the next stripe's first column\n", s);
                    std::abort();
                }
#endif
            }
            for (std::uint32_t a = a0; a < a1; ++a) {
                const std::uint32_t i = items[a];
                const Pos xi = x[i], yi = y[i];
                const Real ri = radius[i];
                pairs(i, xi, yi, ri, a + 1, same_end);
                pairs(i, xi, yi, ri, next0, next1);
            }
        }
    }
}

} // namespace particles::detail
