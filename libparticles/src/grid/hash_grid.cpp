#include "grid/hash_grid.hpp"

#include <numeric>

namespace particles::detail {

void HashGrid::configure(double width, double height, double min_cell_size, std::size_t max_cells) {
    double cell = min_cell_size;
    if (width * height / (cell * cell) > static_cast<double>(max_cells))
        cell = std::sqrt(width * height / static_cast<double>(max_cells));
    const int nx = std::max(1, static_cast<int>(std::floor(width / cell)));
    const int ny = std::max(1, static_cast<int>(std::floor(height / cell)));
    // Stripes run along the axis with more cells: more stripes per colour, more parallelism.
    m_u_is_x = nx >= ny;
    m_nu = m_u_is_x ? nx : ny;
    m_nv = m_u_is_x ? ny : nx;
    const double cell_x = width / nx, cell_y = height / ny; // >= cell, so >= the contact range
    m_cell_size = std::min(cell_x, cell_y);
    m_inv_cell_u = 1.0 / (m_u_is_x ? cell_x : cell_y);
    m_inv_cell_v = 1.0 / (m_u_is_x ? cell_y : cell_x);

    // Two columns per stripe: the narrowest width for which stripe s (writing columns of s and the
    // first column of s+1) never meets stripe s+2. One stripe when there are fewer columns.
    m_stripe_width = std::min(2, m_nu);
    const int stripes = std::max(1, m_nu / m_stripe_width);
    m_stripe_col.resize(stripes + 1);
    for (int s = 0; s < stripes; ++s) m_stripe_col[s] = s * m_stripe_width;
    m_stripe_col[stripes] = m_nu; // the last stripe takes the remainder
    m_stripe_of_col.resize(m_nu);
    for (int s = 0; s < stripes; ++s)
        for (int c = m_stripe_col[s]; c < m_stripe_col[s + 1]; ++c) m_stripe_of_col[c] = s;
    m_cell_start.assign(cellCount() + 1, 0);
}

void HashGrid::markSorted(Executor& executor) {
    const std::size_t n = m_items.size();
    const int chunks = std::max(1, chunkCount(n));
    // The bucket table is free between builds: it takes the permuted cells, then swaps in.
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        for (std::size_t k = begin; k < end; ++k) m_bucket[k] = m_cell_of[m_items[k]];
    });
    m_cell_of.swap(m_bucket);
    executor.parallelFor(chunks, [&](int chunk) {
        const std::size_t begin = chunk * kChunkSize, end = std::min(n, begin + kChunkSize);
        for (std::size_t k = begin; k < end; ++k) m_items[k] = static_cast<std::uint32_t>(k);
    });
}

} // namespace particles::detail
