#pragma once
// HashGrid: a uniform grid of cells over the world, rebuilt every step by a counting sort.
//
// Geometry. Cells are at least as large as the largest contact distance (2·r_max), so every
// touching pair lies in the same or an adjacent cell. The axis with more cells is the stripe
// axis "u", the other is "v"; cells are numbered u-major (cell = cu·nv + cv), so a stripe of whole
// columns is one contiguous range of cells and of sorted items.
//
// Stripes. Columns are cut into stripes at least two columns wide (the last takes the remainder).
// The stripe count follows the geometry only, never the thread count.
//
// Tables. cell_start[c] … cell_start[c+1] index `items`, the particle slots of cell c in
// increasing slot order (a stable sort). There is no per-cell capacity: a cell holding every disk
// is slow, never wrong (docs/numerics.md H3).
//
// Build, in parallel and deterministic: (1) per fixed-size chunk of particles, the cell of each
// particle and a histogram over stripes; (2) an exclusive scan over (stripe, chunk); (3) a scatter
// of slots into per-stripe buckets in chunk order; (4) per stripe, a counting sort over its cells.
// The result equals a serial stable counting sort, for any executor.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "particles/executor.hpp"

namespace particles::detail {

/// Particles per task in per-particle passes: fixed, so task boundaries never depend on threads.
inline constexpr std::size_t kChunkSize = 4096;

inline int chunkCount(std::size_t n) { return static_cast<int>((n + kChunkSize - 1) / kChunkSize); }

class HashGrid {
public:
    /// Sets up the geometry for a world of width × height and a minimum cell size. The cell size is
    /// raised, if needed, to keep the cell count near `max_cells` (memory), which stays correct.
    void configure(double width, double height, double min_cell_size, std::size_t max_cells);

    int cellsX() const { return m_u_is_x ? m_nu : m_nv; }
    int cellsY() const { return m_u_is_x ? m_nv : m_nu; }
    int nu() const { return m_nu; }
    int nv() const { return m_nv; }
    bool uIsX() const { return m_u_is_x; }
    double cellSize() const { return m_cell_size; }
    int stripeCount() const { return static_cast<int>(m_stripe_col.size()) - 1; }
    int stripeWidth() const { return m_stripe_width; }
    int stripeColumnBegin(int s) const { return m_stripe_col[s]; }
    std::size_t cellCount() const { return static_cast<std::size_t>(m_nu) * m_nv; }

    const std::uint32_t* cellStart() const { return m_cell_start.data(); }
    const std::uint32_t* items() const { return m_items.data(); }
    std::uint32_t* items() { return m_items.data(); }
    /// The cell of slot i at the last build (kept current by markSorted()).
    std::uint32_t cellOfSlot(std::size_t i) const { return m_cell_of[i]; }
    /// Sorted item range of stripe s (its cells are contiguous).
    std::uint32_t stripeItemBegin(int s) const { return m_cell_start[static_cast<std::size_t>(m_stripe_col[s]) * m_nv]; }

    std::size_t bytes() const {
        return (m_cell_start.capacity() + m_items.capacity() + m_cell_of.capacity() + m_bucket.capacity() +
                m_chunk_offset.capacity()) * sizeof(std::uint32_t);
    }

    template <class Real>
    void build(const Real* x, const Real* y, std::size_t n, Executor& executor);

    /// After the particle arrays were permuted into `items` order: items become the identity,
    /// and the cells of the slots follow the disks to their new slots.
    void markSorted(Executor& executor);

private:
    template <class Real>
    std::uint32_t cellOf(Real x, Real y) const {
        const Real px = m_u_is_x ? x : y;
        const Real py = m_u_is_x ? y : x;
        // Clamp: an escaped particle (reported by the integrator) must not write out of bounds.
        // NaN compares false everywhere and lands in cell 0.
        int cu = 0, cv = 0;
        const Real fu = px * static_cast<Real>(m_inv_cell_u);
        const Real fv = py * static_cast<Real>(m_inv_cell_v);
        if (fu > Real(0)) cu = fu < Real(m_nu) ? static_cast<int>(fu) : m_nu - 1;
        if (fv > Real(0)) cv = fv < Real(m_nv) ? static_cast<int>(fv) : m_nv - 1;
        return static_cast<std::uint32_t>(cu) * static_cast<std::uint32_t>(m_nv) + static_cast<std::uint32_t>(cv);
    }

    int m_nu = 1, m_nv = 1;
    bool m_u_is_x = true;
    double m_cell_size = 1.0;
    double m_inv_cell_u = 1.0, m_inv_cell_v = 1.0;
    int m_stripe_width = 2;
    std::vector<int> m_stripe_col;        // stripe s covers columns [m_stripe_col[s], m_stripe_col[s+1])
    std::vector<int> m_stripe_of_col;
    std::vector<std::uint32_t> m_cell_start;   // cellCount() + 1
    std::vector<std::uint32_t> m_items;        // n
    std::vector<std::uint32_t> m_cell_of;      // n
    std::vector<std::uint32_t> m_bucket;       // n, slots bucketed by stripe
    std::vector<std::uint32_t> m_chunk_offset; // chunks × stripes
    std::vector<std::uint32_t> m_stripe_begin; // stripes + 1
};

template <class Real>
void HashGrid::build(const Real* x, const Real* y, std::size_t n, Executor& executor) {
    const int stripes = stripeCount();
    const int chunks = std::max(1, chunkCount(n));
    m_items.resize(n);
    m_cell_of.resize(n);
    m_bucket.resize(n);
    m_chunk_offset.assign(static_cast<std::size_t>(chunks) * stripes, 0);
    m_stripe_begin.resize(stripes + 1);

    // (1) cells and per-chunk stripe histograms
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        std::uint32_t* count = &m_chunk_offset[static_cast<std::size_t>(chunk) * stripes];
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t c = cellOf(x[i], y[i]);
            m_cell_of[i] = c;
            ++count[m_stripe_of_col[c / m_nv]];
        }
    });
    // (2) exclusive scan in (stripe, chunk) order: O(stripes × chunks), small
    std::uint32_t running = 0;
    for (int s = 0; s < stripes; ++s) {
        m_stripe_begin[s] = running;
        for (int chunk = 0; chunk < chunks; ++chunk) {
            std::uint32_t& slot = m_chunk_offset[static_cast<std::size_t>(chunk) * stripes + s];
            const std::uint32_t c = slot;
            slot = running;
            running += c;
        }
    }
    m_stripe_begin[stripes] = running;
    // (3) scatter slots into stripe buckets, chunk by chunk (keeps slot order within a stripe)
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        std::uint32_t* offset = &m_chunk_offset[static_cast<std::size_t>(chunk) * stripes];
        for (std::size_t i = begin; i < end; ++i)
            m_bucket[offset[m_stripe_of_col[m_cell_of[i] / m_nv]]++] = static_cast<std::uint32_t>(i);
    });
    // (4) per stripe: counting sort of its bucket over its own cells
    executor.parallelFor(stripes, [&](int s) {
        const std::size_t c0 = static_cast<std::size_t>(m_stripe_col[s]) * m_nv;
        const std::size_t c1 = static_cast<std::size_t>(m_stripe_col[s + 1]) * m_nv;
        std::uint32_t* start = m_cell_start.data();
        std::fill(start + c0, start + c1, 0u);
        const std::uint32_t b0 = m_stripe_begin[s], b1 = m_stripe_begin[s + 1];
        for (std::uint32_t k = b0; k < b1; ++k) ++start[m_cell_of[m_bucket[k]]];
        std::uint32_t sum = b0;
        for (std::size_t c = c0; c < c1; ++c) {
            const std::uint32_t count = start[c];
            start[c] = sum;
            sum += count;
        }
        // start[c] now points at the next free place of cell c; it is restored below.
        for (std::uint32_t k = b0; k < b1; ++k) {
            const std::uint32_t i = m_bucket[k];
            m_items[start[m_cell_of[i]]++] = i;
        }
        // Shift back: after the scatter start[c] equals the old start[c+1].
        for (std::size_t c = c1; c-- > c0 + 1;) start[c] = start[c - 1];
        start[c0] = b0;
    });
    m_cell_start[cellCount()] = static_cast<std::uint32_t>(n);
}

} // namespace particles::detail
