#pragma once
// NeighbourList: for every disk, the disks within its contact distance plus a skin, kept for many
// steps (a Verlet list, as LAMMPS `neighbor … bin` with `neigh_modify check yes`, or HOOMD's
// r_buff). Built from the hash grid, whose cells are then at least 2·r_max + skin wide, so the
// 3 × 3 cells around a disk hold every candidate.
//
// Full (two-sided): pair (i, j) is listed under i and under j. Each disk then sums its own force
// in registers and writes only its own slot — no colours, no barrier between them — and sums it
// in a fixed order, its partners sorted by id. That order depends on the physics alone: not on
// the skin, the cell size, the rebuild or reorder cadence or the thread count (docs/design.md,
// "Neighbour lists"). Each pair is evaluated once all the same: numbered under its owner (the
// lower id), its force goes to a per-pair buffer that both rows read (pairBegin(), pairOf()).
//
// Layout: compressed rows. partners[offset[i] … offset[i+1]) are the slots of i's candidates.
// Slots, not ids: the list is valid until the arrays are permuted or compacted, and the engine
// rebuilds it after either.
//
// Build, deterministic and parallel over the fixed chunks of slots: (1) count each disk's
// candidates, (2) a scan of the counts (per chunk in parallel, then over chunks), (3) fill, sort
// each row by partner id and count its owned tail, (4) number the pairs (a scan over the disks)
// and find each entry's pair (in the owner's tail, by binary search on the ids).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "grid/hash_grid.hpp"
#include "particles/executor.hpp"

#ifdef PARTICLES_VALIDATE
#include <cstdio>
#include <cstdlib>
#endif

namespace particles::detail {

class NeighbourList {
public:
    /// Lists, for each of the n slots, the slots j != i with |x_j − x_i| < r_i + r_j + skin. The
    /// grid must have been built from these positions, with cells of at least 2·r_max + skin.
    template <class Real, class Pos>
    void build(const HashGrid& grid, const Pos* x, const Pos* y, const Real* radius, const std::uint32_t* id,
               std::size_t n, Real skin, Executor& executor);

    const std::uint32_t* offsets() const { return m_offset.data(); }
    const std::uint32_t* partners() const { return m_partner.data(); }
    /// pairBegin()[i] … pairBegin()[i+1]: the pairs slot i owns (partners of higher id), its
    /// row's last entries in order.
    const std::uint32_t* pairBegin() const { return m_pair_begin.data(); }
    /// The partners slot i owns, pairs pairBegin()[i] … pairBegin()[i+1] in that order: the tail of its row.
    const std::uint32_t* ownedPartners(std::size_t i) const {
        return m_partner.data() + m_offset[i + 1] - (m_pair_begin[i + 1] - m_pair_begin[i]);
    }
    /// The pair of each entry of every row.
    const std::uint32_t* pairOf() const { return m_pair_of.data(); }
    /// Entries over all rows: twice the candidate pairs.
    std::size_t entries() const { return m_partner.size(); }
    std::size_t pairs() const { return m_pair_begin.empty() ? 0 : m_pair_begin.back(); }
    std::size_t bytes() const {
        return (m_offset.capacity() + m_partner.capacity() + m_chunk_base.capacity() + m_pair_begin.capacity() +
                m_pair_of.capacity()) *
               sizeof(std::uint32_t);
    }

private:
    /// Calls visit(j) for every candidate j of slot i, in the grid's item order.
    template <class Real, class Pos, class Visit>
    static void forEachCandidate(const HashGrid& grid, std::size_t i, const Pos* x, const Pos* y, const Real* radius,
                                 Real skin, Visit&& visit);

    /// counts[1 … n] into their running sums, counts[0] = 0: per chunk totals, a scan over the
    /// chunks, then each chunk's own in parallel (the order of the adds is fixed: exact anyway).
    void scanCounts(std::vector<std::uint32_t>& counts, std::size_t n, Executor& executor);

    std::vector<std::uint32_t> m_offset;     // n + 1
    std::vector<std::uint32_t> m_partner;    // entries()
    std::vector<std::uint32_t> m_chunk_base; // chunks + 1
    std::vector<std::uint32_t> m_pair_begin; // n + 1
    std::vector<std::uint32_t> m_pair_of;    // entries()
};

inline void NeighbourList::scanCounts(std::vector<std::uint32_t>& counts, std::size_t n, Executor& executor) {
    const int chunks = std::max(1, chunkCount(n));
    m_chunk_base.assign(static_cast<std::size_t>(chunks) + 1, 0);
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        std::uint32_t total = 0;
        for (std::size_t i = begin; i < end; ++i) total += counts[i + 1];
        m_chunk_base[static_cast<std::size_t>(chunk) + 1] = total;
    });
    for (int chunk = 0; chunk < chunks; ++chunk) m_chunk_base[chunk + 1] += m_chunk_base[chunk];
    counts[0] = 0;
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        std::uint32_t running = m_chunk_base[static_cast<std::size_t>(chunk)];
        for (std::size_t i = begin; i < end; ++i) {
            running += counts[i + 1];
            counts[i + 1] = running;
        }
    });
}

template <class Real, class Pos, class Visit>
void NeighbourList::forEachCandidate(const HashGrid& grid, std::size_t i, const Pos* x, const Pos* y,
                                     const Real* radius, Real skin, Visit&& visit) {
    const int nu = grid.nu(), nv = grid.nv();
    const std::uint32_t* start = grid.cellStart();
    const std::uint32_t* items = grid.items();
    const std::uint32_t c = grid.cellOfSlot(i);
    const int cu = static_cast<int>(c / static_cast<std::uint32_t>(nv)), cv = static_cast<int>(c % static_cast<std::uint32_t>(nv));
    const Pos xi = x[i], yi = y[i];
    const Real ri = radius[i];
    const int v0 = std::max(cv - 1, 0), v1 = std::min(cv + 1, nv - 1);
    for (int u = std::max(cu - 1, 0); u <= std::min(cu + 1, nu - 1); ++u) {
        // Cells (u, v0 … v1) are one contiguous range of items.
        const std::size_t row = static_cast<std::size_t>(u) * nv;
        const std::uint32_t b1 = start[row + v1 + 1];
        for (std::uint32_t b = start[row + v0]; b < b1; ++b) {
            const std::uint32_t j = items[b];
            if (j == i) continue;
            const Real rx = static_cast<Real>(x[j] - xi), ry = static_cast<Real>(y[j] - yi);
            // (r_i + r_j) + skin, symmetric in i and j to the last bit (x_i − x_j is −(x_j − x_i)
            // exactly too): j lists i exactly when i lists j, which pairOf() relies on.
            const Real cut = (ri + radius[j]) + skin;
            if (rx * rx + ry * ry < cut * cut) visit(j);
        }
    }
}

template <class Real, class Pos>
void NeighbourList::build(const HashGrid& grid, const Pos* x, const Pos* y, const Real* radius, const std::uint32_t* id,
                          std::size_t n, Real skin, Executor& executor) {
    const int chunks = std::max(1, chunkCount(n));
    m_offset.resize(n + 1);
    m_pair_begin.resize(n + 1);
    auto range = [n](int chunk) {
        const std::size_t begin = chunk * kChunkSize;
        return std::pair<std::size_t, std::size_t>{begin, std::min(n, begin + kChunkSize)};
    };
    // (1) counts into offset[i + 1]
    executor.parallelFor(chunks, [&](int chunk) {
        const auto [begin, end] = range(chunk);
        for (std::size_t i = begin; i < end; ++i) {
            std::uint32_t count = 0;
            forEachCandidate(grid, i, x, y, radius, skin, [&](std::uint32_t) { ++count; });
            m_offset[i + 1] = count;
        }
    });
    // (2) offsets
    scanCounts(m_offset, n, executor);
    // (3) fill, each row sorted by partner id (insertion sort: rows hold a handful of entries)
    m_partner.resize(m_offset[n]);
    executor.parallelFor(chunks, [&](int chunk) {
        const auto [begin, end] = range(chunk);
        for (std::size_t i = begin; i < end; ++i) {
            std::uint32_t* row = m_partner.data() + m_offset[i];
            std::uint32_t k = 0;
            forEachCandidate(grid, i, x, y, radius, skin, [&](std::uint32_t j) {
                std::uint32_t w = k++;
                for (; w > 0 && id[row[w - 1]] > id[j]; --w) row[w] = row[w - 1];
                row[w] = j;
            });
            std::uint32_t owned = 0; // the row's tail of partners of higher id
            for (std::uint32_t e = k; e > 0 && id[row[e - 1]] > id[i]; --e) ++owned;
            m_pair_begin[i + 1] = owned;
        }
    });
    // (4) the pairs, numbered in the owners' row order, then each entry's pair: the partner's,
    // found in its owned tail (sorted by id), when it owns it
    scanCounts(m_pair_begin, n, executor);
    m_pair_of.resize(m_partner.size());
    executor.parallelFor(chunks, [&](int chunk) {
        const auto [begin, end] = range(chunk);
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t k1 = m_offset[i + 1];
            const std::uint32_t owned_from = k1 - (m_pair_begin[i + 1] - m_pair_begin[i]);
            for (std::uint32_t k = m_offset[i]; k < k1; ++k) {
                if (k >= owned_from) {
                    m_pair_of[k] = m_pair_begin[i] + (k - owned_from);
                    continue;
                }
                const std::uint32_t j = m_partner[k];
                const std::uint32_t j_owned = m_pair_begin[j + 1] - m_pair_begin[j];
                const std::uint32_t* tail = m_partner.data() + m_offset[j + 1] - j_owned;
                const std::uint32_t* at = std::lower_bound(tail, tail + j_owned, id[i],
                                                           [&](std::uint32_t slot, std::uint32_t v) { return id[slot] < v; });
#ifdef PARTICLES_VALIDATE
                if (at == tail + j_owned || *at != i) {
                    std::fprintf(stderr, "PARTICLES_VALIDATE: slot %zu is in the row of %u but not the other way\n", i, j);
                    std::abort();
                }
#endif
                m_pair_of[k] = m_pair_begin[j] + static_cast<std::uint32_t>(at - tail);
            }
        }
    });
}

} // namespace particles::detail
