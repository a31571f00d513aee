// HashGrid + the striped pair loop against brute force, on layouts chosen to break a grid: every
// disk in one cell, a 10:1 radius ratio, disks exactly on cell and stripe borders and on the
// world's edges, worlds one cell wide, tall narrow worlds (stripes along y), an odd column count
// (the last stripe takes the remainder), and more disks than one chunk (several build tasks).
//
// For each layout:
//   - the pairs from forEachTouchingPairInStripe over all stripes equal, as a sorted set, the
//     brute-force O(N²) set computed with the same arithmetic, and no pair is visited twice;
//   - each visited pair lies in the columns its stripe may write (its own and the next stripe's
//     first column): the two-colour invariant of stripe_scheduler.hpp;
//   - cell_start/items are a stable counting sort (items grouped by cell in cell order, by slot
//     within a cell), recomputed here from the documented cell numbering;
//   - the tables are identical for every backend × 1…4 threads.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "grid/hash_grid.hpp"
#include "grid/stripe_scheduler.hpp"
#include "particles/executor.hpp"

namespace particles::detail {
namespace {

using Pair = std::pair<std::uint32_t, std::uint32_t>;

template <class Real>
struct Layout {
    std::string name;
    double width = 0.0, height = 0.0;
    double min_cell = 0.0;        ///< passed to configure(); >= 2 · r_max
    std::size_t max_cells = 1u << 22;
    std::vector<Real> x, y, r;

    void add(double px, double py, double pr) {
        x.push_back(static_cast<Real>(px));
        y.push_back(static_cast<Real>(py));
        r.push_back(static_cast<Real>(pr));
    }
    std::size_t size() const { return x.size(); }
    Real maxRadius() const { return *std::max_element(r.begin(), r.end()); }
};

/// splitmix64, so layouts are the same everywhere.
class Rng {
public:
    explicit Rng(std::uint64_t seed) : m_state(seed) {}
    double uniform() {
        std::uint64_t z = (m_state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

private:
    std::uint64_t m_state;
};

/// Every executor this build has: serial×1 and each parallel backend × 1…4 threads.
std::vector<std::unique_ptr<Executor>> allExecutors() {
    std::vector<std::unique_ptr<Executor>> out;
    for (const auto& name : availableBackends()) {
        if (name == "serial") {
            out.push_back(makeExecutor(name, 1));
            continue;
        }
        for (int t = 1; t <= 4; ++t) out.push_back(makeExecutor(name, t));
    }
    return out;
}

template <class Real>
std::vector<Pair> bruteForcePairs(const Layout<Real>& L) {
    std::vector<Pair> pairs;
    const std::size_t n = L.size();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            // The pair loop's arithmetic (r from i to j); the sign of r does not change d².
            const Real rx = L.x[j] - L.x[i], ry = L.y[j] - L.y[i];
            const Real d2 = rx * rx + ry * ry;
            const Real S = L.r[i] + L.r[j];
            if (d2 < S * S) pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
        }
    return pairs;
}

/// The documented cell of a point (hash_grid.hpp: u-major numbering, clamped to the grid),
/// recomputed with the grid's own arithmetic so border points land where the grid puts them.
template <class Real>
std::uint32_t referenceCell(const HashGrid& g, double width, double height, Real x, Real y) {
    const int nx = g.cellsX(), ny = g.cellsY();
    const double inv_x = 1.0 / (width / nx), inv_y = 1.0 / (height / ny);
    const Real pu = g.uIsX() ? x : y, pv = g.uIsX() ? y : x;
    const Real inv_u = static_cast<Real>(g.uIsX() ? inv_x : inv_y);
    const Real inv_v = static_cast<Real>(g.uIsX() ? inv_y : inv_x);
    const Real fu = pu * inv_u, fv = pv * inv_v;
    int cu = 0, cv = 0;
    if (fu > Real(0)) cu = fu < Real(g.nu()) ? static_cast<int>(fu) : g.nu() - 1;
    if (fv > Real(0)) cv = fv < Real(g.nv()) ? static_cast<int>(fv) : g.nv() - 1;
    return static_cast<std::uint32_t>(cu) * static_cast<std::uint32_t>(g.nv()) + static_cast<std::uint32_t>(cv);
}

struct Tables {
    std::vector<std::uint32_t> cell_start, items;
    bool operator==(const Tables&) const = default;
};

template <class Real>
Tables buildTables(HashGrid& grid, const Layout<Real>& L, Executor& executor) {
    grid.configure(L.width, L.height, L.min_cell, L.max_cells);
    grid.build(L.x.data(), L.y.data(), L.size(), executor);
    Tables t;
    t.cell_start.assign(grid.cellStart(), grid.cellStart() + grid.cellCount() + 1);
    t.items.assign(grid.items(), grid.items() + L.size());
    return t;
}

template <class Real>
void checkGeometry(const HashGrid& grid, const Layout<Real>& L) {
    SCOPED_TRACE("geometry");
    const double contact_range = 2.0 * static_cast<double>(L.maxRadius());
    EXPECT_GE(grid.cellSize(), contact_range) << "cells must cover the largest contact distance";
    EXPECT_GE(grid.cellsX(), 1);
    EXPECT_GE(grid.cellsY(), 1);
    // Stripes run along the axis with more cells.
    EXPECT_EQ(grid.uIsX(), grid.cellsX() >= grid.cellsY());
    EXPECT_EQ(grid.nu(), grid.uIsX() ? grid.cellsX() : grid.cellsY());
    const int stripes = grid.stripeCount();
    ASSERT_GE(stripes, 1);
    EXPECT_EQ(grid.stripeColumnBegin(0), 0);
    EXPECT_EQ(grid.stripeColumnBegin(stripes), grid.nu());
    for (int s = 0; s < stripes; ++s) {
        const int width = grid.stripeColumnBegin(s + 1) - grid.stripeColumnBegin(s);
        // At least two columns wide, unless the whole grid is narrower than that.
        EXPECT_GE(width, std::min(2, grid.nu())) << "stripe " << s;
        EXPECT_LE(grid.stripeItemBegin(s), s + 1 < stripes ? grid.stripeItemBegin(s + 1) : L.size());
    }
}

template <class Real>
void checkStableCountingSort(const HashGrid& grid, const Layout<Real>& L, const Tables& t) {
    SCOPED_TRACE("counting sort");
    const std::size_t n = L.size(), cells = grid.cellCount();
    ASSERT_EQ(t.cell_start.size(), cells + 1);
    ASSERT_EQ(t.items.size(), n);
    EXPECT_EQ(t.cell_start.front(), 0u);
    EXPECT_EQ(t.cell_start.back(), n);
    // The reference: a serial stable counting sort over the documented cells.
    std::vector<std::uint32_t> cell_of(n), count(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        cell_of[i] = referenceCell(grid, L.width, L.height, L.x[i], L.y[i]);
        ASSERT_LT(cell_of[i], cells);
        ++count[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    EXPECT_EQ(t.cell_start, count) << "cell_start is not the prefix sum of the cell counts";
    std::vector<std::uint32_t> items(n);
    std::vector<std::uint32_t> next(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[next[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    EXPECT_EQ(t.items, items) << "items are not a stable counting sort by cell";

    // The same, said directly: items form a permutation, every item sits in its own cell's range,
    // and slots increase within a cell.
    std::vector<char> seen(n, 0);
    for (std::size_t c = 0; c < cells; ++c) {
        ASSERT_LE(t.cell_start[c], t.cell_start[c + 1]);
        for (std::uint32_t k = t.cell_start[c]; k < t.cell_start[c + 1]; ++k) {
            const std::uint32_t i = t.items[k];
            ASSERT_LT(i, n);
            EXPECT_FALSE(seen[i]) << "slot " << i << " listed twice";
            seen[i] = 1;
            EXPECT_EQ(cell_of[i], c) << "slot " << i << " filed under the wrong cell";
            if (k > t.cell_start[c]) {
                EXPECT_LT(t.items[k - 1], i) << "cell " << c << " is not in slot order";
            }
        }
    }
    // The cell really holds the point (up to rounding at the border and the clamp at the edges).
    const double cw = L.width / grid.cellsX(), ch = L.height / grid.cellsY();
    for (std::size_t i = 0; i < n; ++i) {
        const int cu = static_cast<int>(cell_of[i] / grid.nv()), cv = static_cast<int>(cell_of[i] % grid.nv());
        const int cx = grid.uIsX() ? cu : cv, cy = grid.uIsX() ? cv : cu;
        const double px = L.x[i], py = L.y[i], tol = 1e-5 * std::max(L.width, L.height);
        EXPECT_GE(px, cx * cw - tol);
        EXPECT_LE(px, (cx + 1) * cw + tol);
        EXPECT_GE(py, cy * ch - tol);
        EXPECT_LE(py, (cy + 1) * ch + tol);
    }
}

/// Pairs of all stripes, each (min, max); also checks the stripe's write range per pair.
template <class Real>
std::vector<Pair> gridPairs(const HashGrid& grid, const Layout<Real>& L, const Tables& t) {
    std::vector<std::uint32_t> column(L.size());
    for (std::uint32_t c = 0; c < grid.cellCount(); ++c)
        for (std::uint32_t k = t.cell_start[c]; k < t.cell_start[c + 1]; ++k)
            column[t.items[k]] = c / static_cast<std::uint32_t>(grid.nv());
    std::vector<Pair> pairs;
    int outside_write_range = 0, bad_geometry = 0;
    for (int s = 0; s < grid.stripeCount(); ++s) {
        const std::uint32_t col0 = static_cast<std::uint32_t>(grid.stripeColumnBegin(s));
        const std::uint32_t col1 = static_cast<std::uint32_t>(grid.stripeColumnBegin(s + 1)); // inclusive
        forEachTouchingPairInStripe(grid, s, L.x.data(), L.y.data(), L.r.data(),
                                    [&](std::uint32_t i, std::uint32_t j, Real rx, Real ry, Real d2, Real S) {
                                        pairs.emplace_back(std::min(i, j), std::max(i, j));
                                        for (std::uint32_t p : {i, j})
                                            if (column[p] < col0 || column[p] > col1) ++outside_write_range;
                                        const bool consistent = rx == L.x[j] - L.x[i] && ry == L.y[j] - L.y[i] &&
                                                                d2 == rx * rx + ry * ry && S == L.r[i] + L.r[j] &&
                                                                d2 < S * S && i != j;
                                        if (!consistent) ++bad_geometry;
                                    });
    }
    EXPECT_EQ(outside_write_range, 0) << "a stripe visited a particle outside its own columns and the next "
                                         "stripe's first column";
    EXPECT_EQ(bad_geometry, 0) << "visit() got (rx, ry, d2, S) inconsistent with the particles";
    return pairs;
}

template <class Real>
void checkLayout(const Layout<Real>& L) {
    SCOPED_TRACE(L.name);
    ASSERT_GT(L.size(), 0u);
    ASSERT_GE(L.min_cell, 2.0 * static_cast<double>(L.maxRadius())) << "bad test layout";

    auto serial = makeExecutor("serial", 1);
    HashGrid grid;
    const Tables reference = buildTables(grid, L, *serial);
    checkGeometry(grid, L);
    checkStableCountingSort(grid, L, reference);

    std::vector<Pair> pairs = gridPairs(grid, L, reference);
    const std::size_t visited = pairs.size();
    std::sort(pairs.begin(), pairs.end());
    const auto duplicate = std::adjacent_find(pairs.begin(), pairs.end());
    EXPECT_EQ(duplicate, pairs.end()) << "pair (" << (duplicate != pairs.end() ? duplicate->first : 0) << ", "
                                      << (duplicate != pairs.end() ? duplicate->second : 0) << ") visited twice";
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    EXPECT_EQ(visited, pairs.size());

    const std::vector<Pair> expected = bruteForcePairs(L);
    EXPECT_GT(expected.size(), 0u) << "a layout without contacts tests nothing";
    EXPECT_EQ(pairs.size(), expected.size());
    std::vector<Pair> missing, extra;
    std::set_difference(expected.begin(), expected.end(), pairs.begin(), pairs.end(), std::back_inserter(missing));
    std::set_difference(pairs.begin(), pairs.end(), expected.begin(), expected.end(), std::back_inserter(extra));
    EXPECT_TRUE(missing.empty()) << missing.size() << " touching pairs not found, first (" << missing.front().first
                                 << ", " << missing.front().second << ")";
    EXPECT_TRUE(extra.empty()) << extra.size() << " pairs reported that do not touch";

    // The same tables from every executor, also when the grid object is reused.
    for (const auto& executor : allExecutors()) {
        SCOPED_TRACE(std::string(executor->name()) + " x " + std::to_string(executor->concurrency()));
        HashGrid other;
        EXPECT_TRUE(buildTables(other, L, *executor) == reference);
        EXPECT_TRUE(buildTables(grid, L, *executor) == reference) << "rebuilding a used grid";
    }
}

TEST(HashGrid, AllDisksInOneCellOfALargeWorld) {
    // 300 disks in a 1.6 × 1.6 square of a 1000 × 1000 world: one cell holds everything, every
    // pair touches (no per-cell capacity, docs/numerics.md H3).
    Layout<float> L;
    L.name = "one cell, coarse grid";
    L.width = L.height = 1000.0;
    L.min_cell = 2.0;
    L.max_cells = 1200; // the cell size grows to ~29 (memory cap), still correct
    Rng rng(1);
    for (int i = 0; i < 300; ++i) L.add(rng.uniform(500.2, 501.8), rng.uniform(500.2, 501.8), 1.0);
    checkLayout(L);

    L.name = "one cell, fine grid";
    L.max_cells = 1u << 20; // cell size 2: 500 × 500 cells, the pile still inside one
    checkLayout(L);
}

TEST(HashGrid, ThousandsOfDisksInOneCellSpanSeveralChunks) {
    // More disks than one build chunk (kChunkSize), all in one cell: the per-chunk histograms and
    // the (stripe, chunk) scan must still give one stable run of slots.
    Layout<float> L;
    L.name = "one cell, three chunks";
    L.width = L.height = 64.0;
    L.min_cell = 4.0;
    Rng rng(2);
    const int n = static_cast<int>(2 * kChunkSize + 100);
    for (int i = 0; i < n; ++i) L.add(rng.uniform(8.1, 11.9), rng.uniform(40.1, 43.9), 0.05);
    checkLayout(L);
}

TEST(HashGrid, RadiusRatioTen) {
    // Mixed sizes 0.5 and 5: the cell size follows the largest contact distance (10); big disks
    // reach small ones two small-cell widths away.
    for (const bool sorted_by_size : {false, true}) {
        Layout<float> L;
        L.name = sorted_by_size ? "ratio 10, big first" : "ratio 10, mixed";
        L.width = 200.0;
        L.height = 160.0;
        L.min_cell = 10.0;
        Rng rng(3);
        for (int i = 0; i < 2500; ++i) {
            const bool big = sorted_by_size ? i < 150 : i % 17 == 0;
            const double r = big ? 5.0 : 0.5;
            L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), r);
        }
        checkLayout(L);
    }
}

TEST(HashGrid, RadiusSpreadUpToTen) {
    Layout<double> L;
    L.name = "uniform spread [0.3, 3], double";
    L.width = 120.0;
    L.height = 90.0;
    L.min_cell = 6.0;
    Rng rng(4);
    for (int i = 0; i < 3000; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), rng.uniform(0.3, 3.0));
    checkLayout(L);
}

template <class Real>
Layout<Real> borderLattice(const std::string& name, double width, double height, double radius) {
    // Cells exactly 2 wide (powers of two: borders at exact binary values), stripes 2 columns, so
    // every even coordinate is a cell border and every multiple of 4 a stripe border. A disk on
    // every integer point, the world's edges included: neighbours at distance 1 and diagonals at
    // 1.414 touch (r = 0.75), pairs straddle every border.
    Layout<Real> L;
    L.name = name;
    L.width = width;
    L.height = height;
    L.min_cell = 2.0;
    for (int j = 0; j <= static_cast<int>(height); ++j)
        for (int i = 0; i <= static_cast<int>(width); ++i) L.add(i, j, radius);
    // And pairs that touch across a stripe border, one disk just on each side of it.
    for (int k = 1; 4 * k < static_cast<int>(width); ++k) {
        L.add(4.0 * k - 0.25, 0.5, 0.2);
        L.add(4.0 * k + 0.1, 0.5, 0.2);
    }
    return L;
}

TEST(HashGrid, DisksExactlyOnCellAndStripeBorders) {
    checkLayout(borderLattice<float>("borders, float", 64.0, 32.0, 0.75));
    checkLayout(borderLattice<double>("borders, double", 64.0, 32.0, 0.75));
    // Touching exactly (d = S) is not a contact: strict d² < S², here on the borders.
    checkLayout(borderLattice<float>("borders, exact touch", 32.0, 16.0, 0.5));
}

TEST(HashGrid, DisksOnBordersOfATallGrid) {
    // The same along y: stripes of rows.
    checkLayout(borderLattice<float>("borders, tall", 16.0, 64.0, 0.75));
}

TEST(HashGrid, SingleCell) {
    Layout<float> L;
    L.name = "1 x 1 cells";
    L.width = L.height = 3.0;
    L.min_cell = 2.0;
    Rng rng(5);
    for (int i = 0; i < 40; ++i) L.add(rng.uniform(0.0, 3.0), rng.uniform(0.0, 3.0), 0.4);
    checkLayout(L);
}

TEST(HashGrid, SingleColumnOfCells) {
    // Width below two cells: nx = 1. The stripes then run along y, one cell wide in x.
    Layout<float> L;
    L.name = "1 x 100 cells";
    L.width = 3.0;
    L.height = 200.0;
    L.min_cell = 2.0;
    Rng rng(6);
    for (int i = 0; i < 600; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.5);
    checkLayout(L);
    HashGrid grid;
    auto serial = makeExecutor("serial", 1);
    buildTables(grid, L, *serial);
    EXPECT_EQ(grid.cellsX(), 1);
    EXPECT_FALSE(grid.uIsX());
    EXPECT_EQ(grid.stripeCount(), 50);
}

TEST(HashGrid, SingleRowOfCells) {
    Layout<float> L;
    L.name = "100 x 1 cells";
    L.width = 200.0;
    L.height = 3.0;
    L.min_cell = 2.0;
    Rng rng(7);
    for (int i = 0; i < 600; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.5);
    checkLayout(L);
}

TEST(HashGrid, TwoCellsOneStripe) {
    // Fewer than four columns: one stripe, no second colour.
    Layout<float> L;
    L.name = "1 x 3 cells";
    L.width = 2.5;
    L.height = 7.0;
    L.min_cell = 2.0;
    Rng rng(8);
    for (int i = 0; i < 60; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.45);
    checkLayout(L);
    HashGrid grid;
    auto serial = makeExecutor("serial", 1);
    buildTables(grid, L, *serial);
    EXPECT_EQ(grid.stripeCount(), 1);
}

TEST(HashGrid, TallNarrowWorldStripesAlongY) {
    Layout<float> L;
    L.name = "tall narrow, 5 x 200 cells";
    L.width = 10.0;
    L.height = 400.0;
    L.min_cell = 2.0;
    Rng rng(9);
    for (int i = 0; i < 3000; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.6);
    checkLayout(L);
    HashGrid grid;
    auto serial = makeExecutor("serial", 1);
    buildTables(grid, L, *serial);
    EXPECT_FALSE(grid.uIsX());
    EXPECT_EQ(grid.cellsX(), 5);
    EXPECT_EQ(grid.cellsY(), 200);
    EXPECT_EQ(grid.stripeCount(), 100);
}

TEST(HashGrid, OddColumnCountLastStripeTakesTheRemainder) {
    Layout<float> L;
    L.name = "7 x 3 cells";
    L.width = 14.0;
    L.height = 6.0;
    L.min_cell = 2.0;
    Rng rng(10);
    for (int i = 0; i < 200; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.5);
    checkLayout(L);
    HashGrid grid;
    auto serial = makeExecutor("serial", 1);
    buildTables(grid, L, *serial);
    ASSERT_EQ(grid.stripeCount(), 3);
    EXPECT_EQ(grid.stripeColumnBegin(2), 4);
    EXPECT_EQ(grid.stripeColumnBegin(3), 7);
}

TEST(HashGrid, ManyDisksSeveralChunksAcrossStripes) {
    // Three build chunks over many stripes: the parallel scatter must keep slot order per stripe.
    Layout<float> L;
    L.name = "dense, 3 chunks";
    L.width = 160.0;
    L.height = 120.0;
    L.min_cell = 2.0;
    Rng rng(11);
    for (int i = 0; i < 10000; ++i) L.add(rng.uniform(0.0, L.width), rng.uniform(0.0, L.height), 0.8);
    checkLayout(L);
}

TEST(HashGrid, PointsOutsideTheWorldAreClampedNotOutOfBounds) {
    // The integrator reports escapes after the step; the grid built in between must stay in
    // bounds: outside points clamp into the edge cells.
    Layout<float> L;
    L.name = "escapees";
    L.width = 20.0;
    L.height = 20.0;
    L.min_cell = 2.0;
    Rng rng(12);
    for (int i = 0; i < 200; ++i) L.add(rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0), 0.9);
    auto serial = makeExecutor("serial", 1);
    L.add(-5.0, 10.0, 0.5);
    L.add(25.0, 10.0, 0.5);
    L.add(10.0, -1e6, 0.5);
    L.add(10.0, 3e7, 0.5);
    HashGrid grid;
    const Tables t = buildTables(grid, L, *serial);
    EXPECT_EQ(t.cell_start.back(), L.size());
    std::vector<std::uint32_t> sorted = t.items;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k);
}

TEST(HashGrid, MarkSortedMakesItemsTheIdentity) {
    Layout<float> L = borderLattice<float>("mark sorted", 16.0, 8.0, 0.75);
    for (const auto& executor : allExecutors()) {
        HashGrid grid;
        buildTables(grid, L, *executor);
        grid.markSorted(*executor);
        for (std::size_t k = 0; k < L.size(); ++k) ASSERT_EQ(grid.items()[k], k);
    }
}

} // namespace
} // namespace particles::detail
