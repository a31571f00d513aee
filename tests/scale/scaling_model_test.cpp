// The arithmetic of `particles scale` on synthetic numbers with known answers: list scheduling,
// static blocks and dynamic chunks, speedup and efficiency, the prediction from a per-stripe cost
// table, the phase breakdown (its rows following the run's stages, a new effect by its own name),
// the weak-scaling growth of a scene, thread lists and the CSV columns.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "particles/particles.hpp"
#include "scale/scaling_model.hpp"

namespace particles::test {
namespace {

using namespace particles::app::scale;

TEST(ScaleListSchedule, KnownMakespans) {
    // In task order: the long task first keeps worker 0 busy while worker 1 takes the rest.
    EXPECT_DOUBLE_EQ(listScheduleMakespan({5, 1, 1, 1, 1, 1}, 2), 5.0);
    // The long task last lands on worker 0 (free at 2, a tie broken to the lowest index): 2 + 5.
    // LPT would give 5; the executors take tasks in index order, so 7 is the model's answer.
    EXPECT_DOUBLE_EQ(listScheduleMakespan({1, 1, 1, 1, 5}, 2), 7.0);
    EXPECT_DOUBLE_EQ(listScheduleMakespan({3, 2, 2}, 2), 4.0);
    EXPECT_DOUBLE_EQ(listScheduleMakespan({1, 2, 3, 4}, 1), 10.0);   // one worker: the sum
    EXPECT_DOUBLE_EQ(listScheduleMakespan({1, 2, 3, 4}, 64), 4.0);   // more workers than tasks: the longest
    EXPECT_DOUBLE_EQ(listScheduleMakespan({1, 2, 3, 4}, 0), 10.0);   // < 1 worker counts as 1
    EXPECT_DOUBLE_EQ(listScheduleMakespan({}, 4), 0.0);
}

TEST(ScaleListSchedule, LowerBoundAndGrahamUpperBound) {
    const std::vector<double> costs = {4, 1, 1, 1, 1, 3, 2, 2, 5, 1};
    for (int p : {1, 2, 3, 4, 8, 16}) {
        const double list = listScheduleMakespan(costs, p);
        const double lower = makespanLowerBound(costs, p);
        const double sum = std::accumulate(costs.begin(), costs.end(), 0.0);
        EXPECT_LE(lower, list + 1e-12) << p;
        EXPECT_LE(list, sum / p + 5.0 + 1e-12) << p; // Graham: ≤ Σ/P + the longest task
    }
    EXPECT_DOUBLE_EQ(makespanLowerBound(costs, 2), 10.5);
    EXPECT_DOUBLE_EQ(makespanLowerBound(costs, 16), 5.0);
}

TEST(ScaleStaticBlocks, KnownMakespans) {
    // libgomp's schedule(static): n tasks in P contiguous blocks, the first n mod P one longer.
    // {5,1,1 | 1,1,1}: the long task's block is 7, where greedy list scheduling gives 5.
    EXPECT_DOUBLE_EQ(staticBlockMakespan({5, 1, 1, 1, 1, 1}, 2), 7.0);
    // 5 tasks on 2: blocks of 3 and 2, {1,1,1 | 1,5} → 6 (greedy: 7).
    EXPECT_DOUBLE_EQ(staticBlockMakespan({1, 1, 1, 1, 5}, 2), 6.0);
    // 7 tasks on 3: q = 2, one extra: {1,2,3 | 4,5 | 6,7} → 13.
    EXPECT_DOUBLE_EQ(staticBlockMakespan({1, 2, 3, 4, 5, 6, 7}, 3), 13.0);
    // A pile in the left half of the world: every heavy stripe in worker 0's block.
    EXPECT_DOUBLE_EQ(staticBlockMakespan({3, 3, 3, 3, 0, 0, 0, 0}, 2), 12.0);
    EXPECT_DOUBLE_EQ(listScheduleMakespan({3, 3, 3, 3, 0, 0, 0, 0}, 2), 6.0);
    EXPECT_DOUBLE_EQ(staticBlockMakespan({1, 2, 3, 4}, 1), 10.0);  // one worker: the sum
    EXPECT_DOUBLE_EQ(staticBlockMakespan({1, 2, 3, 4}, 64), 4.0);  // more workers than tasks: one each
    EXPECT_DOUBLE_EQ(staticBlockMakespan({1, 2, 3, 4}, 0), 10.0);  // < 1 worker counts as 1
    EXPECT_DOUBLE_EQ(staticBlockMakespan({}, 4), 0.0);
    // Never below the lower bound, for any P.
    const std::vector<double> costs = {4, 1, 1, 1, 1, 3, 2, 2, 5, 1};
    for (int p : {1, 2, 3, 4, 8, 16}) EXPECT_LE(makespanLowerBound(costs, p), staticBlockMakespan(costs, p) + 1e-12) << p;
}

TEST(ScaleDynamicChunks, KnownMakespans) {
    // Chunks of 2: {3,1 | 1,1 | 2,2 | 2} = {4, 2, 4, 2}; worker 0 takes 4, worker 1 takes 2 then
    // (free at 2) the second 4 → 6, worker 0 (free at 4) the last 2 → 6.
    EXPECT_DOUBLE_EQ(dynamicChunkMakespan({3, 1, 1, 1, 2, 2, 2}, 2, 2), 6.0);
    // Chunk 1 is plain list scheduling; a chunk of n, one worker's whole run.
    EXPECT_DOUBLE_EQ(dynamicChunkMakespan({1, 1, 1, 1, 5}, 2, 1), 7.0);
    EXPECT_DOUBLE_EQ(dynamicChunkMakespan({1, 1, 1, 1, 5}, 2, 5), 9.0);
    EXPECT_DOUBLE_EQ(dynamicChunkMakespan({1, 1, 1, 1, 5}, 2, 0), 7.0); // chunk < 1 counts as 1
}

TEST(ScaleFormulas, SpeedupAndEfficiency) {
    // Strong: S = T1/Tp, E = T1/(p·Tp).
    EXPECT_DOUBLE_EQ(speedup(10.0, 1, 6.0, 2, false), 10.0 / 6.0);
    EXPECT_DOUBLE_EQ(efficiency(10.0, 1, 6.0, 2, false), 10.0 / 12.0);
    EXPECT_DOUBLE_EQ(efficiency(10.0, 1, 2.5, 4, false), 1.0);
    // A reference at 2 threads counts as perfectly efficient up to there.
    EXPECT_DOUBLE_EQ(speedup(6.0, 2, 4.0, 4, false), 3.0);
    EXPECT_DOUBLE_EQ(efficiency(6.0, 2, 4.0, 4, false), 0.75);
    // Weak: E = T1/Tp, S = p·E.
    EXPECT_DOUBLE_EQ(efficiency(10.0, 1, 12.5, 4, true), 0.8);
    EXPECT_DOUBLE_EQ(speedup(10.0, 1, 12.5, 4, true), 3.2);
    EXPECT_DOUBLE_EQ(efficiency(10.0, 1, 10.0, 1, true), 1.0);
    // Nothing to divide by: zero, not NaN (the test binary traps FE_INVALID and FE_DIVBYZERO).
    EXPECT_EQ(speedup(10.0, 1, 0.0, 2, false), 0.0);
    EXPECT_EQ(efficiency(0.0, 1, 1.0, 2, true), 0.0);
    EXPECT_EQ(efficiency(1.0, 1, 1.0, 0, false), 0.0);
}

/// Two colours of stripes, one chunked phase, a grid serial part and per-run barriers, in ms.
CostModel syntheticModel() {
    CostModel model;
    model.backend = "synthetic";
    model.reference_threads = 1;
    model.stages = {"integrate", "grid", "contacts", "walls"};
    model.sites = {
        {"contacts", 0, 1.0, {4, 1, 1, 1, 1}}, // even stripes 0, 2, 4, 6, 8
        {"contacts", 1, 1.0, {2, 2, 2, 2}},    // odd stripes 1, 3, 5, 7
        {"integrate", 0, 1.0, {1, 1, 1}},      // three chunks
    };
    model.serial = {{"grid", 0.5}, {"contacts", 0.0}, {"walls", 0.0}, {"integrate", 0.0}};
    model.other = 0.1;
    model.measured = 19.6;
    return model;
}

std::map<int, BarrierTable> syntheticBarriers() {
    return {{1, {{3, 0.0}, {4, 0.0}, {5, 0.0}}}, {2, {{3, 0.05}, {4, 0.1}, {5, 0.2}}}};
}

TEST(ScalePredict, SyntheticStripeTableKnownAnswer) {
    const CostModel model = syntheticModel();
    const auto barriers = syntheticBarriers();
    // P = 1: every task in a row, no barrier: 8 + 8 + 3 + 0.5 + 0.1.
    const Prediction p1 = predict(model, 1, barriers, /*cores=*/2, false);
    EXPECT_NEAR(p1.seconds, 19.6, 1e-12);
    EXPECT_NEAR(p1.speedup, 1.0, 1e-12);
    EXPECT_EQ(p1.barrier_threads, 1);
    // P = 2: even {4 | 1,1,1,1} → 4, odd {2,2 | 2,2} → 4, chunks {1,1 | 1} → 2 + b(3) = 2.05,
    // colour barriers b(5) + b(4) = 0.3, serial 0.5, other 0.1.
    const Prediction p2 = predict(model, 2, barriers, 2, false);
    EXPECT_NEAR(p2.seconds, 10.95, 1e-12);
    // The rows are those of the breakdown of the same stages; walls before integrate.
    EXPECT_EQ(p2.phase_names, (std::vector<std::string>{"grid/sort", "contacts even", "contacts odd", "colour barrier",
                                                         "walls", "integrate", "output", "other"}));
    ASSERT_EQ(p2.phase_seconds.size(), p2.phase_names.size());
    EXPECT_NEAR(p2.phase(kRowContactsEven), 4.0, 1e-12); // the critical path
    EXPECT_NEAR(p2.phase(kRowContactsOdd), 4.0, 1e-12);
    EXPECT_NEAR(p2.phase(kRowBarrier), 0.3, 1e-12);
    EXPECT_NEAR(p2.phase("integrate"), 2.05, 1e-12);
    EXPECT_NEAR(p2.phase(kRowGrid), 0.5, 1e-12); // serial only
    EXPECT_NEAR(p2.phase("walls"), 0.0, 1e-12);
    EXPECT_NEAR(p2.phase(kRowOther), 0.1, 1e-12);
    EXPECT_EQ(p2.phase("no such row"), 0.0);
    EXPECT_NEAR(p2.speedup, 19.6 / 10.95, 1e-12);
    EXPECT_NEAR(p2.efficiency, 19.6 / (2 * 10.95), 1e-12);
    // P = 4 on a 2-core machine: barriers held at the 2-thread values. Even {4 | 1,1 | 1 | 1} → 4,
    // odd → 2, chunks → 1 + 0.05: 4 + 2 + 1.05 + 0.3 + 0.5 + 0.1.
    const Prediction p4 = predict(model, 4, barriers, 2, false);
    EXPECT_EQ(p4.barrier_threads, 2);
    EXPECT_NEAR(p4.seconds, 7.95, 1e-12);
    // The longest stripe (4) bounds the even colour from P = 2 on: more workers do not help it.
    const Prediction p64 = predict(model, 64, barriers, 2, false);
    EXPECT_NEAR(p64.phase(kRowContactsEven), 4.0, 1e-12);
    EXPECT_NEAR(p64.seconds, 4 + 2 + 1.05 + 0.3 + 0.5 + 0.1, 1e-12);
    // The bound replaces each makespan by max(Σ/P, longest): at P = 2, even max(4, 4) = 4, odd 4,
    // chunks max(1.5, 1) + 0.05.
    EXPECT_NEAR(p2.bound, 4 + 4 + 1.55 + 0.3 + 0.5 + 0.1, 1e-12);
}

TEST(ScalePredict, BackendsUseTheirOwnSchedule) {
    EXPECT_EQ(scheduleOf("openmp"), Schedule::DynamicChunks);
    EXPECT_EQ(scheduleOf("tbb"), Schedule::Greedy);
    EXPECT_EQ(scheduleOf("threads"), Schedule::Greedy); // std::thread: one shared counter
    Measurement m;
    m.threads = 1;
    m.steps = 1;
    m.backend = "openmp";
    EXPECT_EQ(costModel(m).schedule, Schedule::DynamicChunks);
    m.backend = "tbb";
    EXPECT_EQ(costModel(m).schedule, Schedule::Greedy);
}

TEST(ScalePredict, OpenMpChunks) {
    // ceil(n / (4 P)): the dense pile's 276 stripes per colour on 2 threads in chunks of 35 (8 chunks,
    // the last 31), its 25 integrate chunks in chunks of 4; one task per chunk from 69 threads on.
    EXPECT_EQ(openMpChunk(276, 2), 35);
    EXPECT_EQ(openMpChunk(25, 2), 4);
    EXPECT_EQ(openMpChunk(276, 69), 1);
    EXPECT_EQ(openMpChunk(8, 1), 2);
    EXPECT_EQ(openMpChunk(0, 0), 1);
    // 16 tasks on 2 workers: chunks of 2 with sums {4,0,4,0,2,0,2,0}, dealt greedily: worker 0
    // takes 4, worker 1 the 0 and the second 4, then the 2s go one to each: 6 and 6. Static halves:
    // {3,1,0,0,2,2,0,0} = 8 against {1,1,0,0,1,1,0,0} = 4.
    const std::vector<double> costs = {3, 1, 0, 0, 2, 2, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0};
    EXPECT_DOUBLE_EQ(scheduleMakespan(costs, 2, Schedule::DynamicChunks), 6.0);
    EXPECT_DOUBLE_EQ(scheduleMakespan(costs, 2, Schedule::StaticBlocks), 8.0);
    EXPECT_DOUBLE_EQ(scheduleMakespan(costs, 2, Schedule::Greedy), 6.0);
    // The pile in the left half, 8 stripes on 2 workers: chunks of 1, so greedy: {3 | 3 | 3 | 3} → 6,
    // where static halves give 12.
    EXPECT_DOUBLE_EQ(scheduleMakespan({3, 3, 3, 3, 0, 0, 0, 0}, 2, Schedule::DynamicChunks), 6.0);
}

TEST(ScalePredict, DynamicChunksKnownAnswer) {
    CostModel model = syntheticModel();
    model.schedule = Schedule::DynamicChunks;
    const auto barriers = syntheticBarriers();
    EXPECT_NEAR(predict(model, 1, barriers, 2, false).seconds, 19.6, 1e-12);
    // P = 1 would chunk 5 tasks by 2, but one worker takes everything: 8 + 8 + 3 + 0.5 + 0.1.
    // P = 2: every site has < 9 tasks, so chunks of 1: the greedy answer, 10.95.
    EXPECT_NEAR(predict(model, 2, barriers, 2, false).seconds, 10.95, 1e-12);
    // Weak at P = 2 (tables twice): even 10 tasks → chunks of 2: {4,1 | 1,1 | 1,4 | 1,1 | 1,1} =
    // {5,2,5,2,2}: w0 5, w1 2, w1 5 → 7, w0 2 → 7, w0 or w1 (tie → w0) 2 → 9. Odd 8 tasks → chunks
    // of 1: 8. Chunks 6 → 1 each: 3 + b(6 → 5) 0.2. Barriers 0.4, serial 1.0, other 0.1.
    EXPECT_NEAR(predict(model, 2, barriers, 2, true).seconds, 9 + 8 + 3.2 + 0.4 + 1.0 + 0.1, 1e-12);
}

TEST(ScalePredict, StaticBlocksKnownAnswer) {
    CostModel model = syntheticModel();
    model.schedule = Schedule::StaticBlocks;
    const auto barriers = syntheticBarriers();
    // P = 1: one block, the same as greedy: 19.6.
    EXPECT_NEAR(predict(model, 1, barriers, 2, false).seconds, 19.6, 1e-12);
    // P = 2: even {4,1,1 | 1,1} → 6 (greedy: 4), odd {2,2 | 2,2} → 4, chunks {1,1 | 1} → 2 + b(3)
    // = 2.05, colour barriers 0.3, serial 0.5, other 0.1.
    const Prediction p2 = predict(model, 2, barriers, 2, false);
    EXPECT_NEAR(p2.phase(kRowContactsEven), 6.0, 1e-12);
    EXPECT_NEAR(p2.phase(kRowContactsOdd), 4.0, 1e-12);
    EXPECT_NEAR(p2.phase("integrate"), 2.05, 1e-12);
    EXPECT_NEAR(p2.seconds, 12.95, 1e-12);
    EXPECT_NEAR(p2.speedup, 19.6 / 12.95, 1e-12);
    // The bound does not depend on the schedule: as greedy's, 4 + 4 + 1.55 + 0.3 + 0.5 + 0.1.
    EXPECT_NEAR(p2.bound, 10.45, 1e-12);
    // P = 4: even 5 tasks → blocks {4,1 | 1 | 1 | 1} → 5, odd one each → 2, chunks one each → 1
    // + 0.05: 5 + 2 + 1.05 + 0.3 + 0.5 + 0.1 (greedy: 7.95).
    EXPECT_NEAR(predict(model, 4, barriers, 2, false).seconds, 8.95, 1e-12);
}

TEST(ScalePredict, WeakTilesTheTableAndScalesSerialParts) {
    const CostModel model = syntheticModel();
    // P = 2, weak: the tables twice. Even {4,1,1,1,1,4,1,1,1,1}: worker 0 takes 4, worker 1 the
    // four 1s (free at 4), the second 4 goes to worker 0 (tie) → 8, the last 1s to worker 1 → 8.
    // Odd 8 × 2 on two workers → 8. Chunks 6 × 1 → 3 + b(6 → nearest 5) = 3.2. Barriers b(10 → 5)
    // + b(8 → 5) = 0.4. Serial 0.5 × 2. Other 0.1.
    const Prediction p = predict(model, 2, syntheticBarriers(), 2, true);
    EXPECT_NEAR(p.seconds, 8 + 8 + 3.2 + 0.4 + 1.0 + 0.1, 1e-12);
    EXPECT_NEAR(p.efficiency, 19.6 / 20.7, 1e-12);
    EXPECT_NEAR(p.speedup, 2 * 19.6 / 20.7, 1e-12);
}

TEST(ScalePredict, BarrierLookup) {
    const BarrierTable t = {{25, 1.0}, {276, 2.0}, {552, 3.0}};
    EXPECT_EQ(barrierCost(t, 276), 2.0);
    EXPECT_EQ(barrierCost(t, 30), 1.0);
    EXPECT_EQ(barrierCost(t, 1000), 3.0);
    EXPECT_EQ(barrierCost({}, 5), 0.0);
    // No table at or below the asked count: the smallest measured one.
    const Prediction p = predict(syntheticModel(), 1, {{2, {{3, 0.05}, {4, 0.1}, {5, 0.2}}}}, 2, false);
    EXPECT_EQ(p.barrier_threads, 2);
}

/// A measured run as the runner fills it, with round numbers: 10 steps on 2 threads.
Measurement syntheticMeasurement() {
    Measurement m;
    m.backend = "synthetic";
    m.threads = 2;
    m.concurrency = 2;
    m.threads_seen = 2;
    m.cores = 2;
    m.particles = 1000;
    m.grid.stripes = 5;
    m.grid.cells_x = 10;
    m.grid.cells_y = 4;
    m.grid.stripe_axis = 'x';
    m.steps = 10;
    m.repeat_seconds = {1.0, 1.2, 0.9};
    m.phases.phases = {{"integrate", 0.1}, {"grid", 0.2}, {"contacts", 0.5}}; // in step order
    m.phases.total = 0.9;
    ExecutionProfile& p = m.profile;
    p.steps = 10;
    p.concurrency = 2;
    p.threads_seen = 2;
    // phase, index, runs, task_seconds, task_min_seconds, thread_seconds, wall, span, busiest, bookkeeping
    TaskRunProfile even{"contacts", 0, 10, {0.12, 0.04, 0.04}, {0.004, 0.004, 0.004}, {0.12, 0.08}, 0.25, 0.24, 0.12, 0.0};
    TaskRunProfile odd{"contacts", 1, 10, {0.1, 0.1}, {0.01, 0.01}, {0.1, 0.1}, 0.2, 0.2, 0.1, 0.0};
    TaskRunProfile grid{"grid", 0, 10, {0.09, 0.09}, {0.009, 0.009}, {0.09, 0.09}, 0.18, 0.18, 0.09, 0.01};
    TaskRunProfile integrate{"integrate", 0, 10, {0.1}, {0.01}, {0.1, 0.0}, 0.1, 0.1, 0.1, 0.0};
    p.sites = {integrate, grid, even, odd};
    return m;
}

TEST(ScaleBreakdown, RowsAddUpAndShowThreadSpread) {
    const Measurement m = syntheticMeasurement();
    const Breakdown b = breakdown(m);
    std::vector<std::string> names;
    for (const auto& r : b.rows) names.push_back(r.name);
    EXPECT_EQ(names, (std::vector<std::string>{"grid/sort", "contacts even", "contacts odd", "colour barrier", "integrate",
                                               "output", "other"}));
    EXPECT_EQ(names, phaseRows(stageNames(m.phases, m.profile)));
    double sum = 0.0;
    for (const auto& r : b.rows) sum += r.wall;
    EXPECT_NEAR(sum, b.total, 1e-12);
    EXPECT_NEAR(b.total, 0.09, 1e-12);
    // contacts even: the busiest thread's work, 0.12 s over 10 steps; threads did 0.12 and 0.08.
    EXPECT_NEAR(b.rows[1].wall, 0.012, 1e-12);
    EXPECT_NEAR(b.rows[1].min, 0.008, 1e-12);
    EXPECT_NEAR(b.rows[1].avg, 0.010, 1e-12);
    EXPECT_NEAR(b.rows[1].max, 0.012, 1e-12);
    // colour barrier: contacts 0.5 − busiest 0.12 − 0.1 = 0.28; waits 0.5 − 0.22 and 0.5 − 0.18.
    EXPECT_NEAR(b.rows[3].wall, 0.028, 1e-12);
    EXPECT_NEAR(b.rows[3].min, 0.028, 1e-12);
    EXPECT_NEAR(b.rows[3].max, 0.032, 1e-12);
    // integrate ran on one thread only: min 0.
    ASSERT_NE(b.row("integrate"), nullptr);
    EXPECT_NEAR(b.row("integrate")->min, 0.0, 1e-12);
    EXPECT_NEAR(b.row("integrate")->max, 0.01, 1e-12);
    EXPECT_NEAR(b.row(kRowOther)->wall, 0.01, 1e-12); // other: total 0.9 − phases 0.8
    EXPECT_EQ(b.row("walls"), nullptr); // no walls in this run: no row
    EXPECT_EQ(b.stripes_even, 3);
    EXPECT_EQ(b.stripes_odd, 2);
    EXPECT_NEAR(b.stripe_imbalance_even, 0.12 / (0.2 / 3), 1e-12);
    EXPECT_NEAR(b.stripe_imbalance_odd, 1.0, 1e-12);
    // The first even stripe's mean is 3 times the others', its shortest run is not: preempted.
    EXPECT_NEAR(b.stripe_imbalance_even_min, 1.0, 1e-12);
    EXPECT_NEAR(b.thread_imbalance, 0.22 / 0.2, 1e-12);
    // serial: grid 0.2 − 0.18, contacts 0.5 − 0.45, integrate 0: 0.07 over 10 steps.
    EXPECT_NEAR(b.serial, 0.007, 1e-12);
    EXPECT_NEAR(b.bookkeeping, 0.001, 1e-12);
}

TEST(ScaleCostModel, FromProfile) {
    Measurement m = syntheticMeasurement();
    m.threads = 1;
    const CostModel model = costModel(m, TaskCosts::Mean);
    ASSERT_EQ(model.sites.size(), 4u);
    EXPECT_NEAR(model.measured, 0.09, 1e-12);
    for (const auto& s : model.sites) EXPECT_NEAR(s.runs_per_step, 1.0, 1e-12);
    EXPECT_NEAR(model.sites[2].task_seconds[0], 0.012, 1e-12); // 0.12 over 10 runs
    EXPECT_NEAR(model.serial.at("grid"), 0.002, 1e-12);
    EXPECT_NEAR(model.serial.at("contacts"), 0.005, 1e-12);
    EXPECT_NEAR(model.other, 0.01, 1e-12);
    // Grid reorder runs only every 16th step: a site that ran 2 times in 32 steps runs 1/16 per step.
    m.profile.steps = 32;
    m.profile.sites[1].runs = 2;
    EXPECT_NEAR(costModel(m, TaskCosts::Mean).sites[1].runs_per_step, 1.0 / 16.0, 1e-12);
}

// Issue 14: `scale --predict` showed 127 % efficiency at 1 thread. The model leaves out the part
// of a run's wall time beyond its tasks and the empty-run cost (here the even contact runs: wall
// 0.25 s, tasks 0.20 s), so its 1-thread time is below the measured one; the efficiency was the
// measured T1 over the predicted T1. It is now the model against itself: 100 % at 1 thread.
TEST(ScalePredict, EfficiencyAtOneThreadIsOneHundredPercent) {
    Measurement m = syntheticMeasurement();
    m.threads = 1;
    for (TaskCosts costs : {TaskCosts::Mean, TaskCosts::Shortest}) {
        const CostModel model = costModel(m, costs);
        const std::map<int, BarrierTable> barriers = {{1, {{1, 0.0}, {2, 0.0}, {3, 0.0}}}};
        const Prediction p1 = predict(model, 1, barriers, 2, false);
        // tasks 0.01 + 0.018 + 0.02 + 0.02, serial 0.002 + 0.005, other 0.01: 0.085 of the 0.09 measured
        EXPECT_NEAR(p1.seconds, 0.085, 1e-12);
        EXPECT_NEAR(model.measured, 0.09, 1e-12);
        EXPECT_NEAR(p1.efficiency, 1.0, 1e-12);
        EXPECT_NEAR(p1.speedup, 1.0, 1e-12);
        const Prediction p2 = predict(model, 2, barriers, 2, false);
        EXPECT_NEAR(p2.speedup, p1.seconds / p2.seconds, 1e-12);
        EXPECT_NEAR(p2.efficiency, p1.seconds / (2 * p2.seconds), 1e-12);
        EXPECT_LE(p2.efficiency, 1.0);
        const Prediction weak1 = predict(model, 1, barriers, 2, true);
        EXPECT_NEAR(weak1.efficiency, 1.0, 1e-12);
    }
}

TEST(ScaleCostModel, ShortestRunShapeKeepsTheMeasuredTotal) {
    Measurement m = syntheticMeasurement();
    m.threads = 1;
    // Even stripes: means 0.012, 0.004, 0.004 per run (total 0.02); shortest runs all 0.004, so
    // the first stripe was preempted, not heavy: shortest-run shape 1:1:1, rescaled to 0.02.
    const CostModel model = costModel(m, TaskCosts::Shortest);
    const SiteModel& even = model.sites[2];
    ASSERT_EQ(even.phase, "contacts");
    ASSERT_EQ(even.task_seconds.size(), 3u);
    for (double c : even.task_seconds) EXPECT_NEAR(c, 0.02 / 3, 1e-12);
    // On two workers: {c | c, c} → 2c, where the means give max(0.012, 0.008) = 0.012.
    EXPECT_NEAR(listScheduleMakespan(even.task_seconds, 2), 0.04 / 3, 1e-12);
    EXPECT_NEAR(listScheduleMakespan(costModel(m, TaskCosts::Mean).sites[2].task_seconds, 2), 0.012, 1e-12);
    // Without shortest runs recorded, the means.
    for (auto& site : m.profile.sites) site.task_min_seconds.clear();
    EXPECT_NEAR(costModel(m, TaskCosts::Shortest).sites[2].task_seconds[0], 0.012, 1e-12);
}

/// The synthetic run with walls, drag and a new effect, "segments", as the engine names its stages
/// (step order: integrate, grid, contacts, walls, drag, segments); 10 steps on 2 threads.
Measurement measurementWithSegments() {
    Measurement m = syntheticMeasurement();
    m.phases.phases = {{"integrate", 0.1}, {"grid", 0.2},  {"contacts", 0.5},
                       {"walls", 0.05},    {"drag", 0.02}, {"segments", 0.08}};
    m.phases.total = 1.05; // other: 1.05 − 0.95
    // phase, index, runs, task_seconds, task_min_seconds, thread_seconds, wall, span, busiest, bookkeeping
    m.profile.sites.push_back({"walls", 0, 10, {0.02, 0.02}, {0.002, 0.002}, {0.02, 0.02}, 0.045, 0.04, 0.02, 0.0});
    m.profile.sites.push_back({"drag", 0, 10, {0.01}, {0.001}, {0.01, 0.0}, 0.02, 0.01, 0.01, 0.0});
    m.profile.sites.push_back({"segments", 0, 10, {0.05, 0.01}, {0.005, 0.001}, {0.05, 0.01}, 0.07, 0.05, 0.05, 0.0});
    return m;
}

std::vector<std::string> rowNames(const Breakdown& b) {
    std::vector<std::string> names;
    for (const auto& r : b.rows) names.push_back(r.name);
    return names;
}

TEST(ScaleBreakdown, ANewStageGetsItsOwnRow) {
    const Measurement m = measurementWithSegments();
    const Breakdown b = breakdown(m);
    // The contact rows, walls (before integrate, as ever), then every other stage in step order.
    EXPECT_EQ(rowNames(b), (std::vector<std::string>{"grid/sort", "contacts even", "contacts odd", "colour barrier", "walls",
                                                     "integrate", "drag", "segments", "output", "other"}));
    const PhaseRow* segments = b.row("segments");
    ASSERT_NE(segments, nullptr);
    EXPECT_NEAR(segments->wall, 0.008, 1e-12);
    EXPECT_NEAR(segments->min, 0.001, 1e-12); // the threads did 0.05 and 0.01 over 10 steps
    EXPECT_NEAR(segments->avg, 0.003, 1e-12);
    EXPECT_NEAR(segments->max, 0.005, 1e-12);
    EXPECT_NEAR(b.row("drag")->wall, 0.002, 1e-12);
    EXPECT_NEAR(b.row("walls")->wall, 0.005, 1e-12);
    EXPECT_NEAR(b.row(kRowOther)->wall, 0.01, 1e-12);
    // The rows' walls still add up to the total.
    double sum = 0.0;
    for (const auto& r : b.rows) sum += r.wall;
    EXPECT_NEAR(b.total, 0.105, 1e-12);
    EXPECT_NEAR(sum, b.total, 1e-12);
    // serial: grid 0.02, contacts 0.05, walls 0.005, segments 0.01, integrate and drag 0; over 10 steps.
    EXPECT_NEAR(b.serial, 0.0085, 1e-12);
}

TEST(ScaleBreakdown, WithoutContactsNoContactRows) {
    Measurement m = syntheticMeasurement();
    m.grid = {};
    m.phases.phases = {{"integrate", 0.1}, {"drag", 0.05}};
    m.phases.total = 0.2;
    m.profile.sites = {{"integrate", 0, 10, {0.1}, {0.01}, {0.1, 0.0}, 0.1, 0.1, 0.1, 0.0},
                       {"drag", 0, 10, {0.04}, {0.004}, {0.04, 0.0}, 0.04, 0.04, 0.04, 0.0}};
    const Breakdown b = breakdown(m);
    EXPECT_EQ(rowNames(b), (std::vector<std::string>{"integrate", "drag", "output", "other"}));
    EXPECT_NEAR(b.rows[3].wall, 0.005, 1e-12);
    EXPECT_EQ(b.thread_imbalance, 0.0);
    EXPECT_NEAR(b.serial, 0.001, 1e-12); // drag 0.05 − its run's 0.04, over 10 steps
    // The CSV keeps today's columns all the same, at 0.
    const std::vector<std::string> extra = csvExtraRows({m});
    EXPECT_EQ(extra, (std::vector<std::string>{"drag"}));
    const auto columns = csvColumns(extra);
    const auto row = csvMeasuredRow({}, m, m, extra);
    ASSERT_EQ(row.size(), columns.size());
    auto at = [&](const std::string& name) { return row[std::find(columns.begin(), columns.end(), name) - columns.begin()]; };
    EXPECT_EQ(at("grid_sort_ms"), "0");
    EXPECT_EQ(at("colour_barrier_avg_ms"), "0");
    EXPECT_EQ(at("integrate_ms"), "10");
    EXPECT_EQ(at("drag_ms"), "5");
}

TEST(ScaleBreakdown, StageNamesThatClashAreRenamed) {
    // A stage may not take a fixed row's name or a lead column's ("work" → work_ms).
    EXPECT_EQ(phaseRows({"integrate", "work", "other", "contacts even", "contacts_odd"}),
              (std::vector<std::string>{"integrate", "work stage", "other stage", "contacts even stage",
                                        "contacts_odd stage", "output", "other"}));
    Measurement m = syntheticMeasurement();
    m.phases.phases = {{"integrate", 0.1}, {"work", 0.1}, {"output", 0.1}, {"grid", 0.2}, {"contacts", 0.5}};
    const auto extra = csvExtraRows({m});
    EXPECT_EQ(extra, (std::vector<std::string>{"work stage", "output stage"}));
    std::vector<std::string> sorted = csvColumns(extra);
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a column name repeats";
    EXPECT_EQ(csvMeasuredRow({}, m, m, extra).size(), sorted.size());
}

TEST(ScaleCostModel, ANewStageIsPredictedInItsOwnRow) {
    Measurement m = measurementWithSegments();
    m.threads = 1;
    const CostModel model = costModel(m, TaskCosts::Mean);
    EXPECT_EQ(model.stages, (std::vector<std::string>{"integrate", "grid", "contacts", "walls", "drag", "segments"}));
    EXPECT_NEAR(model.serial.at("segments"), 0.001, 1e-12); // 0.08 − 0.07 over 10 steps
    EXPECT_NEAR(model.other, 0.01, 1e-12);
    // P = 1, no barrier costs: segments 0.005 + 0.001 per run, plus its serial 0.001.
    const Prediction p1 = predict(model, 1, {}, 2, false);
    EXPECT_EQ(p1.phase_names, rowNames(breakdown(m)));
    EXPECT_NEAR(p1.phase("segments"), 0.007, 1e-12);
    // P = 2: its two tasks side by side, 0.005 + 0.001.
    const Prediction p2 = predict(model, 2, {}, 2, false);
    EXPECT_NEAR(p2.phase("segments"), 0.006, 1e-12);
    EXPECT_NEAR(std::accumulate(p2.phase_seconds.begin(), p2.phase_seconds.end(), 0.0), p2.seconds, 1e-12);
}

TEST(ScaleCsv, ANewStageHasItsOwnColumns) {
    const Measurement m = measurementWithSegments();
    const std::vector<std::string> extra = csvExtraRows({m});
    EXPECT_EQ(extra, (std::vector<std::string>{"drag", "segments"}));
    const std::vector<std::string> base = csvColumns();
    const std::vector<std::string> columns = csvColumns(extra);
    // Today's columns first, in their places (files of different scenes line up), then the new groups.
    ASSERT_EQ(columns.size(), base.size() + 8);
    EXPECT_TRUE(std::equal(base.begin(), base.end(), columns.begin()));
    EXPECT_EQ(std::vector<std::string>(columns.end() - 4, columns.end()),
              (std::vector<std::string>{"segments_ms", "segments_min_ms", "segments_avg_ms", "segments_max_ms"}));
    std::vector<std::string> sorted = columns;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a column name repeats";

    const auto row = csvMeasuredRow({}, m, m, extra);
    ASSERT_EQ(row.size(), columns.size());
    auto at = [&](const std::vector<std::string>& r, const std::string& name) {
        const auto it = std::find(columns.begin(), columns.end(), name);
        EXPECT_NE(it, columns.end()) << name;
        return it == columns.end() ? std::string("?") : r[it - columns.begin()];
    };
    EXPECT_EQ(at(row, "segments_ms"), "8");
    EXPECT_EQ(at(row, "segments_min_ms"), "1");
    EXPECT_EQ(at(row, "segments_max_ms"), "5");
    EXPECT_EQ(at(row, "drag_ms"), "2");
    EXPECT_EQ(at(row, "walls_ms"), "5");
    // Every phase group (X_ms with X_min_ms beside it) is a row: together they are the step.
    double sum_ms = 0.0;
    for (std::size_t i = 0; i < columns.size(); ++i) {
        const std::string& c = columns[i];
        if (c.size() < 3 || c.compare(c.size() - 3, 3, "_ms") != 0) continue;
        const std::string stem = c.substr(0, c.size() - 3);
        if (std::find(columns.begin(), columns.end(), stem + "_min_ms") == columns.end()) continue;
        sum_ms += std::stod(row[i]);
    }
    EXPECT_NEAR(sum_ms, 105.0, 1e-9);

    // A run without the new stage, written with the same columns: 0 there.
    const auto plain = csvMeasuredRow({}, syntheticMeasurement(), syntheticMeasurement(), extra);
    ASSERT_EQ(plain.size(), columns.size());
    EXPECT_EQ(at(plain, "segments_ms"), "0");

    Measurement ref = m;
    ref.threads = 1;
    const CostModel model = costModel(ref, TaskCosts::Mean);
    const Prediction p = predict(model, 2, {}, 2, false);
    const auto predicted = csvPredictedRow({}, model, p, 1000, m.grid, extra);
    ASSERT_EQ(predicted.size(), columns.size());
    EXPECT_EQ(at(predicted, "segments_ms"), "6");
    EXPECT_EQ(at(predicted, "segments_min_ms"), "");
}

TEST(ScaleThreads, Lists) {
    EXPECT_EQ(parseThreadList("1,2,4", "--threads"), (std::vector<int>{1, 2, 4}));
    EXPECT_EQ(parseThreadList("4,2,4,", "--threads"), (std::vector<int>{4, 2}));
    EXPECT_THROW(parseThreadList("1,x", "--threads"), ConfigError);
    EXPECT_THROW(parseThreadList("0", "--threads"), ConfigError);
    EXPECT_THROW(parseThreadList("2.5", "--threads"), ConfigError);
    EXPECT_THROW(parseThreadList("", "--threads"), ConfigError);
    EXPECT_EQ(defaultThreadList(1), (std::vector<int>{1}));
    EXPECT_EQ(defaultThreadList(2), (std::vector<int>{1, 2}));
    EXPECT_EQ(defaultThreadList(6), (std::vector<int>{1, 2, 4, 6}));
    EXPECT_EQ(defaultThreadList(16), (std::vector<int>{1, 2, 4, 8, 16}));
}

const char* kWeakScene = R"(
[world]
size = [40.0, 10.0]

[time]
dt = 1e-4

[[particles]]
count = 100
radius = 0.4
spawn = "hex"
region = [0.0, 0.0, 20.0, 10.0]

[[particles]]
count = 50
radius = 0.4
spawn = "lattice"
region = [20.0, 0.0, 40.0, 5.0]

[[particles]]
count = 30
radius = 0.3
spawn = "random"
region = [20.0, 5.0, 40.0, 10.0]
seed = 4

[contacts]
stiffness = 1e4
damping = 1.0

[walls]
stiffness = 1e4
)";

TEST(ScaleWeak, GrowsCountAndAreaAlongTheLongerAxis) {
    const Scene base = parseScene(kWeakScene, "weak.toml");
    EXPECT_EQ(weakAxis(base), 0);
    auto base_executor = makeExecutor("serial", 1);
    const int base_stripes = Simulation::create(base, *base_executor, {})->gridInfo().stripes;
    // 43 columns of just over 0.92 (2·0.4 plus the neighbour list's skin, 0.15 of a diameter;
    // 40 / 0.92 rounds down), the last stripe 3 wide.
    EXPECT_EQ(base_stripes, 21);
    for (int p : {1, 2, 3, 8}) {
        const Scene grown = growScene(base, p);
        EXPECT_DOUBLE_EQ(grown.world_size[0], 40.0 * p);
        EXPECT_DOUBLE_EQ(grown.world_size[1], 10.0);
        EXPECT_DOUBLE_EQ(grown.world_size[0] * grown.world_size[1], p * base.world_size[0] * base.world_size[1]);
        ASSERT_EQ(grown.groups.size(), 3u);
        for (std::size_t g = 0; g < 3; ++g) {
            EXPECT_EQ(grown.groups[g].count, p * base.groups[g].count);
            EXPECT_DOUBLE_EQ(grown.groups[g].region[0], p * base.groups[g].region[0]);
            EXPECT_DOUBLE_EQ(grown.groups[g].region[2], p * base.groups[g].region[2]);
            EXPECT_DOUBLE_EQ(grown.groups[g].region[1], base.groups[g].region[1]);
            EXPECT_DOUBLE_EQ(grown.groups[g].region[3], base.groups[g].region[3]);
        }
        // The grown scene builds and holds p times the disks.
        auto executor = makeExecutor("serial", 1);
        auto sim = Simulation::create(grown, *executor, {});
        EXPECT_EQ(sim->particleCount(), static_cast<std::size_t>(180 * p));
        // The parallelism grows with the work (give or take the rounding of the column count).
        EXPECT_GE(sim->gridInfo().stripes, p * base_stripes);
        EXPECT_LE(sim->gridInfo().stripes, p * (base_stripes + 1));
    }
}

TEST(ScaleWeak, TallWorldGrowsAlongY) {
    Scene base = parseScene(kWeakScene, "weak.toml", {"world.size=[10.0, 40.0]", "particles[0].region=[0,0,10,20]",
                                                      "particles[1].region=[0,20,5,40]", "particles[2].region=[5,20,10,40]"});
    EXPECT_EQ(weakAxis(base), 1);
    const Scene grown = growScene(base, 4);
    EXPECT_DOUBLE_EQ(grown.world_size[0], 10.0);
    EXPECT_DOUBLE_EQ(grown.world_size[1], 160.0);
    EXPECT_DOUBLE_EQ(grown.groups[1].region[1], 80.0);
    EXPECT_DOUBLE_EQ(grown.groups[1].region[3], 160.0);
}

TEST(ScaleWeak, RefusesListAndFileGroups) {
    const std::string list = std::string(kWeakScene) + R"(
[[particles]]
spawn = "list"
positions = [[1.0, 9.0], [3.0, 9.0]]
radius = 0.4
)";
    const Scene scene = parseScene(list, "list.toml");
    try {
        growScene(scene, 2);
        FAIL() << "a list group was grown";
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("particles[3]"), std::string::npos) << what;
        EXPECT_NE(what.find("spawn = \"list\""), std::string::npos) << what;
        EXPECT_NE(what.find("--weak"), std::string::npos) << what;
    }
    Scene file = parseScene(kWeakScene, "weak.toml");
    file.groups[0].spawn = SpawnKind::File;
    file.groups[0].file = "/tmp/x.h5";
    EXPECT_THROW(growScene(file, 2), ConfigError);
    EXPECT_THROW(growScene(file, 1), ConfigError); // refused at every factor, also 1
}

TEST(ScaleCsv, ColumnsAndRows) {
    const std::vector<std::string> columns = csvColumns();
    const std::vector<std::string> lead = {"scene", "mode", "kind", "backend", "threads", "concurrency", "threads_seen",
                                           "oversubscribed", "cores", "growth", "particles"};
    ASSERT_GE(columns.size(), lead.size());
    EXPECT_TRUE(std::equal(lead.begin(), lead.end(), columns.begin()));
    for (const char* name : {"seconds_median", "seconds_min", "seconds_max", "ms_per_step", "particle_steps_per_s", "speedup",
                             "efficiency", "stripes", "stripes_even", "stripes_odd", "stripe_imbalance_even",
                             "stripe_imbalance_odd", "stripe_imbalance_even_min", "thread_imbalance", "bound_ms", "grid_sort_ms", "contacts_even_ms",
                             "contacts_odd_avg_ms", "colour_barrier_max_ms", "walls_min_ms", "integrate_ms",
                             "output_ms", "other_ms", "work_ms", "cpu", "compiler", "flags", "tbb", "openmp", "omp_wait_policy",
                             "load_average"})
        EXPECT_NE(std::find(columns.begin(), columns.end(), name), columns.end()) << name;
    // "effects" (drag + attractor) is gone: each stage has its own columns, and the phase columns add
    // up to the step without an aggregate counted twice.
    EXPECT_EQ(std::find(columns.begin(), columns.end(), "effects_ms"), columns.end());
    std::vector<std::string> sorted = columns;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a column name repeats";

    CsvContext context;
    context.scene = "a,b.toml";
    context.repeats = 3;
    context.machine.cpu = "CPU \"X\"";
    const Measurement m = syntheticMeasurement();
    const auto row = csvMeasuredRow(context, m, m);
    ASSERT_EQ(row.size(), columns.size());
    auto at = [&](const std::vector<std::string>& r, const std::string& name) {
        return r[std::find(columns.begin(), columns.end(), name) - columns.begin()];
    };
    EXPECT_EQ(at(row, "kind"), "measured");
    EXPECT_EQ(at(row, "threads_seen"), "2");
    EXPECT_EQ(at(row, "seconds_median"), "1");
    EXPECT_EQ(at(row, "ms_per_step"), "100");
    EXPECT_EQ(at(row, "speedup"), "2"); // its own reference at 2 threads: S = p_ref · T_ref / T_p
    EXPECT_EQ(at(row, "integrate_ms"), "10");
    EXPECT_EQ(at(row, "walls_ms"), "0"); // a fixed column the run has no row for
    EXPECT_EQ(at(row, "walls_max_ms"), "0");
    const Prediction p = predict(syntheticModel(), 4, syntheticBarriers(), 2, false);
    const auto predicted = csvPredictedRow(context, syntheticModel(), p, 1000, m.grid);
    ASSERT_EQ(predicted.size(), columns.size());
    EXPECT_EQ(at(predicted, "kind"), "predicted");
    EXPECT_EQ(at(predicted, "threads"), "4");
    EXPECT_EQ(at(predicted, "ms_per_step"), "7950");
    EXPECT_EQ(at(predicted, "threads_seen"), "");
    // RFC 4180 quoting.
    EXPECT_EQ(csvLine({"a", "b,c", "d\"e"}), "a,\"b,c\",\"d\"\"e\"");
}

} // namespace
} // namespace particles::test
