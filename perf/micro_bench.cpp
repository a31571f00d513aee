// Google Benchmark micro-benchmarks of the engine's phases on a hex-packed layout:
// grid build (counting sort), the striped contact loop, integration, and an empty two-colour
// pass (the cost of the colour barrier alone). Arg = particle count; per backend.
// step/…/profile:0|1 is a whole engine step with SimulationOptions::profile off and on: the cost
// of the execution profile that `particles scale` turns on.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "grid/hash_grid.hpp"
#include "grid/stripe_scheduler.hpp"
#include "particles/executor.hpp"
#include "particles/particles.hpp"
#include "physics/position_verlet.hpp"
#include "physics/spring_damper.hpp"

using namespace particles;
using namespace particles::detail;

namespace {

struct Layout {
    std::vector<float> x, y, dx, dy, ax, ay, r, im;
    std::vector<std::uint32_t> id;
    double width = 0, height = 0;
};

/// Disks of radius 0.5 on a hex lattice of spacing 0.99 (slightly overlapping: every contact live),
/// in a strip 10 times wider than high, like the dense_pile benchmark.
Layout hexLayout(std::size_t n) {
    Layout l;
    const double pitch = 0.99, row = pitch * std::sqrt(3.0) / 2.0;
    const std::size_t rows = std::max<std::size_t>(1, static_cast<std::size_t>(std::sqrt(n / 10.0)));
    const std::size_t cols = (n + rows - 1) / rows;
    l.width = cols * pitch + 2;
    l.height = rows * row + 2;
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t rr = i / cols, cc = i % cols;
        l.x.push_back(static_cast<float>(1 + cc * pitch + (rr % 2 ? pitch / 2 : 0)));
        l.y.push_back(static_cast<float>(1 + rr * row));
        l.id.push_back(static_cast<std::uint32_t>(i));
    }
    l.dx.assign(n, 1e-5f);
    l.dy.assign(n, 0.f);
    l.ax.assign(n, 0.f);
    l.ay.assign(n, 0.f);
    l.r.assign(n, 0.5f);
    l.im.assign(n, 1.f);
    return l;
}

template <int Backend>
std::unique_ptr<Executor> executorFor(int threads) {
    static const char* names[] = {"serial", "openmp", "tbb"};
    try {
        return makeExecutor(names[Backend], Backend == 0 ? 1 : threads);
    } catch (const std::exception&) {
        return nullptr; // not compiled into this build
    }
}

template <int Backend>
void BM_GridBuild(benchmark::State& state) {
    auto l = hexLayout(state.range(0));
    auto ex = executorFor<Backend>(static_cast<int>(state.range(1)));
    if (!ex) return state.SkipWithError("backend not compiled in");
    HashGrid grid;
    grid.configure(l.width, l.height, 1.0, 4 * l.x.size());
    for (auto _ : state) {
        grid.build(l.x.data(), l.y.data(), l.x.size(), *ex);
        benchmark::DoNotOptimize(grid.items());
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

template <int Backend>
void BM_Contacts(benchmark::State& state) {
    auto l = hexLayout(state.range(0));
    auto ex = executorFor<Backend>(static_cast<int>(state.range(1)));
    if (!ex) return state.SkipWithError("backend not compiled in");
    HashGrid grid;
    grid.configure(l.width, l.height, 1.0, 4 * l.x.size());
    grid.build(l.x.data(), l.y.data(), l.x.size(), *ex);
    const SpringDamper<float> law{1e5f, 100.f, false};
    for (auto _ : state) {
        runStriped(*ex, grid.stripeCount(), [&](int s) {
            forEachTouchingPairInStripe(grid, s, l.x.data(), l.y.data(), l.r.data(),
                                        [&](std::uint32_t i, std::uint32_t j, float rx, float ry, float d2, float S) {
                                            const auto g = contactGeometry(rx, ry, d2, S, l.id[i], l.id[j]);
                                            const float vn = ((l.dx[j] - l.dx[i]) * g.nx + (l.dy[j] - l.dy[i]) * g.ny) * 1e4f;
                                            const float f = law.force(g.delta, vn);
                                            l.ax[i] -= f * g.nx * l.im[i];
                                            l.ay[i] -= f * g.ny * l.im[i];
                                            l.ax[j] += f * g.nx * l.im[j];
                                            l.ay[j] += f * g.ny * l.im[j];
                                        });
        });
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

template <int Backend>
void BM_Integrate(benchmark::State& state) {
    auto l = hexLayout(state.range(0));
    auto ex = executorFor<Backend>(static_cast<int>(state.range(1)));
    if (!ex) return state.SkipWithError("backend not compiled in");
    const std::size_t n = l.x.size();
    for (auto _ : state) {
        ex->parallelFor(chunkCount(n), [&](int c) {
            const std::size_t b = c * kChunkSize, e = std::min(n, b + kChunkSize);
            benchmark::DoNotOptimize(integrateRange<float, float, true, false>(l.x.data(), l.y.data(), l.dx.data(), l.dy.data(),
                                                                        l.ax.data(), l.ay.data(), b, e, 1e-8f, 0.f, -1.f,
                                                                        0.f, {1e9, 1e9}));
        });
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

/// Two colours of empty stripe tasks: what the barrier and task dispatch cost per step.
template <int Backend>
void BM_ColourBarrier(benchmark::State& state) {
    auto ex = executorFor<Backend>(static_cast<int>(state.range(1)));
    if (!ex) return state.SkipWithError("backend not compiled in");
    const int stripes = static_cast<int>(state.range(0));
    std::vector<int> touched(stripes);
    for (auto _ : state) {
        runStriped(*ex, stripes, [&](int s) { touched[s] += 1; });
        benchmark::ClobberMemory();
    }
}

/// A whole step of 100,000 overlapping disks (hex spacing 0.99, diameter 1: every contact live)
/// in a box with walls, as the dense_pile benchmark; Arg 1 = threads, Arg 2 = profile off/on.
template <int Backend>
void BM_Step(benchmark::State& state) {
    auto ex = executorFor<Backend>(static_cast<int>(state.range(0)));
    if (!ex) return state.SkipWithError("backend not compiled in");
    const std::string scene = R"(
[world]
size = [1000.0, 90.0]
[time]
dt = 1e-4
[[particles]]
count = 100000
radius = 0.5
spawn = "hex"
spacing = 0.99
[contacts]
stiffness = 1e5
damping = 100.0
[walls]
stiffness = 1e5
damping = 200.0
)";
    SimulationOptions options;
    options.profile = state.range(1) != 0;
    auto sim = Simulation::create(parseScene(scene, "step.toml"), *ex, options);
    sim->advance(5);
    for (auto _ : state) sim->advance(1);
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim->particleCount()));
}

void stepArgs(benchmark::internal::Benchmark* b) {
    for (int threads : {1, 2})
        for (int profile : {0, 1}) b->Args({threads, profile});
    b->ArgNames({"threads", "profile"})->Unit(benchmark::kMillisecond);
}

void args(benchmark::internal::Benchmark* b) {
    for (int threads : {1, 2}) b->Args({100000, threads});
}
void stripeArgs(benchmark::internal::Benchmark* b) {
    for (int threads : {1, 2}) b->Args({552, threads});
}

} // namespace

BENCHMARK(BM_GridBuild<0>)->Args({100000, 1})->Name("grid_build/serial");
BENCHMARK(BM_GridBuild<1>)->Apply(args)->Name("grid_build/openmp");
BENCHMARK(BM_GridBuild<2>)->Apply(args)->Name("grid_build/tbb");
BENCHMARK(BM_Contacts<0>)->Args({100000, 1})->Name("contacts/serial");
BENCHMARK(BM_Contacts<1>)->Apply(args)->Name("contacts/openmp");
BENCHMARK(BM_Contacts<2>)->Apply(args)->Name("contacts/tbb");
BENCHMARK(BM_Integrate<0>)->Args({100000, 1})->Name("integrate/serial");
BENCHMARK(BM_Integrate<1>)->Apply(args)->Name("integrate/openmp");
BENCHMARK(BM_Integrate<2>)->Apply(args)->Name("integrate/tbb");
BENCHMARK(BM_ColourBarrier<1>)->Apply(stripeArgs)->Name("colour_barrier/openmp");
BENCHMARK(BM_ColourBarrier<2>)->Apply(stripeArgs)->Name("colour_barrier/tbb");
BENCHMARK(BM_Step<1>)->Apply(stepArgs)->Name("step/openmp");
BENCHMARK(BM_Step<2>)->Apply(stepArgs)->Name("step/tbb");
BENCHMARK_MAIN();
