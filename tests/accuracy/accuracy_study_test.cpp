// The machinery of `particles accuracy` (apps/accuracy/, compiled in): its analytic references,
// the metrics of known cases on the quick grid against theory, and the target table's choice.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "accuracy/reference.hpp"
#include "accuracy/report.hpp"
#include "accuracy/study.hpp"

namespace particles::test {
namespace {

using namespace particles::app::accuracy;

Scenario& scenario(const std::string& name) {
    static auto all = makeScenarios(true);
    for (auto& s : all)
        if (s->name() == name) return *s;
    throw std::runtime_error("no scenario " + name);
}

double error(const std::string& scene, const std::string& variant, int n_c, const std::string& metric) {
    auto executor = makeExecutor("serial", 1);
    return scenario(scene).measure(findVariant(variant), n_c, *executor).errors.at(metric);
}

TEST(AccuracyReference, FormulasGiveTheNumericsTables) {
    // docs/numerics.md §2.2's table (4 printed digits) and §2.1's limits.
    struct Row {
        double zeta, e_clamp, e_plain;
    };
    for (const Row& r : {Row{0.05, 0.8588, 0.8545}, Row{0.2, 0.5717, 0.5266}, Row{0.5, 0.2984, 0.1630}}) {
        EXPECT_NEAR(clampedReference(r.zeta, 1.0).restitution, r.e_clamp, 5e-5) << r.zeta;
        EXPECT_NEAR(unclampedReference(r.zeta, 1.0).restitution, r.e_plain, 5e-5) << r.zeta;
    }
    const double omega0 = 7.0;
    EXPECT_NEAR(unclampedReference(0.0, omega0).max_overlap, 1.0 / omega0, 1e-15);
    EXPECT_NEAR(unclampedReference(0.0, omega0).contact_time, std::numbers::pi / omega0, 1e-15);
    // δ_max from the closed form against the maximum of δ(t) = (v0/ω_d)e^{−βt}sin(ω_d t) on a fine grid.
    const double zeta = 0.2, omega_d = omega0 * std::sqrt(1 - zeta * zeta);
    double best = 0.0;
    for (int i = 0; i <= 200000; ++i) {
        const double t = i * (std::numbers::pi / omega_d) / 200000;
        best = std::max(best, std::exp(-zeta * omega0 * t) * std::sin(omega_d * t) / omega_d);
    }
    EXPECT_NEAR(unclampedReference(zeta, omega0).max_overlap / best, 1.0, 1e-9);
}

TEST(AccuracyReference, Rk4LosesItsOrderAtTheContact) {
    // docs/numerics.md §2.4: RK4 is 4th order in e at ζ = 0 but only 2nd at ζ = 0.2 (the dashpot force
    // jumps when the contact opens). Errors over 16 impact phases at N_c = 50 and 100.
    auto worst = [](double zeta, int n_c) {
        const double k = 1.0, m = 1.0, omega0 = 1.0, c = dampingFor(zeta, k, m);
        const CollisionReference ref = unclampedReference(zeta, omega0);
        const double dt = ref.contact_time / n_c;
        double w = 0.0;
        for (int j = 0; j < 16; ++j) {
            const auto r = rk4Collision(k, c, m, false, 1.0, (2.0 + (j + 0.5) / 16) * dt, dt);
            w = std::max(w, std::abs(r.restitution - ref.restitution) / ref.restitution);
        }
        return w;
    };
    const double elastic = worst(0.0, 50) / worst(0.0, 100), damped = worst(0.2, 50) / worst(0.2, 100);
    EXPECT_GT(elastic, 10.0) << "fourth order would halve dt -> 16x";
    EXPECT_GT(damped, 3.0);
    EXPECT_LT(damped, 6.0) << "second order: 4x, not 16x";
    EXPECT_NEAR(worst(0.2, 100), 4.7e-6, 1.5e-6) << "docs/numerics.md 2.4: 4.7e-6 at N_c = 100";
}

TEST(AccuracyStudy, PairRestitutionIsFirstOrderWithTheLaggedDashpot) {
    // float64, ζ = 0.2: the worst phase's |e error|·N_c is 0.70 (tests/physics/collision_test.cpp,
    // docs/numerics.md §2.4: first order, about 1.4 % at N_c = 50), and it halves with dt.
    const double e50 = error("S1_pair", "float64", 50, "restitution");
    const double e100 = error("S1_pair", "float64", 100, "restitution");
    EXPECT_NEAR(e50 * 50, 0.70, 0.1);
    EXPECT_NEAR(e50 / e100, 2.0, 0.2);
    // t_c: first order too (C_t = 0.32).
    EXPECT_NEAR(error("S1_pair", "float64", 100, "contact_time") * 100, 0.32, 0.05);
}

TEST(AccuracyStudy, ClampedPairConvergesToTheClosedForm) {
    // Clamped e (0.5717 at ζ = 0.2) is 8.6 % above the unclamped one: converging to it within
    // 1 % proves the study compares each convention with its own reference (docs/numerics.md §2.2).
    const double e50 = error("S1_pair", "float64_clamp", 50, "restitution");
    const double e100 = error("S1_pair", "float64_clamp", 100, "restitution");
    EXPECT_LT(e100, 0.01);
    EXPECT_NEAR(e50 / e100, 2.0, 0.3);
    EXPECT_GT(clampedReference(0.2, 1.0).restitution / unclampedReference(0.2, 1.0).restitution - 1.0, 0.08);
}

TEST(AccuracyStudy, WallBounceMatchesTheAnalyticValueWithWallMass) {
    // H15: m_eff = m for a wall; with the wall's own t_c the error is the pair's, first order.
    const double e50 = error("S2_wall", "float64", 50, "restitution");
    EXPECT_NEAR(e50 * 50, 0.70, 0.1);
    EXPECT_NEAR(e50 / error("S2_wall", "float64", 100, "restitution"), 2.0, 0.2);
}

TEST(AccuracyStudy, ColumnAtEquilibriumHoldsTheWeightInFloat64) {
    // docs/numerics.md §2.6: the floor force equals the weight; the equilibrium is a fixed point of
    // the scheme, so float64 keeps it to round-off and float32 to its own resolution.
    EXPECT_LT(error("S4_column", "float64", 10, "floor_force"), 1e-12);
    EXPECT_LT(error("S4_column", "float64", 10, "residual_ke"), 1e-20);
    EXPECT_LT(error("S4_column", "float32", 10, "floor_force"), 1e-4);
}

TEST(AccuracyStudy, GasEnergyErrorIsSecondOrder) {
    // Elastic gas: the max energy error over a fixed time falls about as dt² (S3, docs/numerics.md
    // §4.3's [chk]: 1.4e-2 at t_c/10 → 1.5e-4 at t_c/50 for its gas).
    const double coarse = error("S3_gas", "float64", 10, "energy"), fine = error("S3_gas", "float64", 50, "energy");
    EXPECT_GT(coarse / fine, 10.0);
    EXPECT_LT(coarse / fine, 40.0);
}

TEST(AccuracyStudy, CollapseGapShrinksWithDt) {
    const double coarse = error("S5_collapse", "float64", 10, "rms_gap_50tc");
    const double fine = error("S5_collapse", "float64", 20, "rms_gap_50tc");
    EXPECT_GT(coarse, fine);
    EXPECT_GT(fine, 0.0);
    EXPECT_LT(coarse, 1.0);
}

TEST(AccuracyStatistics, SigmaGapIsTheWorstMeanGapInReferenceSpreads) {
    // Hand-worked: two seeds, observables (1, 10) and (3, 10): means 2 and 10, sample standard
    // deviations sqrt(2) and 0.
    const EnsembleStatistics ref = ensembleStatistics({{1.0, 10.0}, {3.0, 10.0}});
    ASSERT_EQ(ref.mean.size(), 2u);
    EXPECT_DOUBLE_EQ(ref.mean[0], 2.0);
    EXPECT_DOUBLE_EQ(ref.spread[0], std::sqrt(2.0));
    EXPECT_EQ(ref.spread[1], 0.0);
    EXPECT_EQ(sigmaGap(ref, ref).sigma, 0.0);
    const SigmaGap g = sigmaGap(ensembleStatistics({{4.0, 10.0}, {5.0, 10.0}}), ref); // mean 4.5: 2.5 / sqrt 2
    EXPECT_DOUBLE_EQ(g.sigma, 2.5 / std::sqrt(2.0));
    EXPECT_EQ(g.worst, 0u);
    // A gap where the reference does not spread at all is infinitely many spreads.
    EXPECT_TRUE(std::isinf(sigmaGap(ensembleStatistics({{2.0, 11.0}, {2.0, 11.0}}), ref).sigma));
}

TEST(AccuracyStatistics, CollapseEnsembleAgainstItselfAndAgainstWrongGravity) {
    // docs/numerics.md §4.3 (b) on the quick S5: the float64 ensemble at the reference's own N_c is the
    // reference ensemble (0 spreads, bit for bit); the same scene with gravity 1.5 times too
    // strong falls and spreads visibly faster than the seeds scatter it.
    auto executor = makeExecutor("serial", 1);
    Scenario& s = scenario("S5_collapse");
    const int reference_steps = 4 * s.grid(true).back();
    const Measurement self = s.measure(findVariant("float64"), reference_steps, *executor);
    EXPECT_EQ(self.errors.at("stats_sigma"), 0.0);
    EXPECT_EQ(self.errors.at("rms_gap_50tc"), 0.0);
    Variant heavy{"float64_heavy", {"time.precision=float64", "gravity.acceleration=[0.0, -14.715]"},
                  VariantKind::Compare, false, "", "gravity 1.5 g"};
    const double wrong = s.measure(heavy, s.grid(true).back(), *executor).errors.at("stats_sigma");
    EXPECT_GT(wrong, 1.0);
    EXPECT_TRUE(std::isfinite(wrong)) << "the reference's seeds must spread the observable that shows the gap";
    std::printf("quick S5 stats_sigma: float64 N_c %d %.3g; float64 N_c 10 %.3g; gravity x1.5 %.3g\n",
                s.grid(true).back(), s.measure(findVariant("float64"), s.grid(true).back(), *executor).errors.at("stats_sigma"),
                s.measure(findVariant("float64"), 10, *executor).errors.at("stats_sigma"), wrong);
}

TEST(AccuracyStudy, ScenesAreWhatTheEngineRuns) {
    // The engine's own time-step analysis sees the same t_c and N_c as the study (so N_c in the
    // CSV is the engine's steps per contact), and S2's contact is the wall's.
    auto executor = makeExecutor("serial", 1);
    for (const char* name : {"S1_pair", "S2_wall", "S3_gas", "S5_collapse"}) {
        Scenario& s = scenario(name);
        auto sim = s.build(findVariant("float32"), 20, *executor);
        EXPECT_NEAR(sim->timeStepInfo().contact_time / s.contactTime(), 1.0, 1e-12) << name;
        EXPECT_NEAR(sim->timeStepInfo().steps_per_contact, 20.0, 1e-9) << name;
        EXPECT_EQ(sim->particleCount(), s.particles()) << name;
    }
    auto wall = scenario("S2_wall").build(findVariant("float32"), 20, *executor);
    EXPECT_EQ(wall->timeStepInfo().governing, "wall");
}

TEST(AccuracyStudy, RowsCoverEveryVariantAndStepCount) {
    StudyOptions o;
    o.quick = true;
    o.scenes = {"S2_wall"};
    o.timing.repeats = 1;
    o.timing.min_repeat_seconds = 0.0;
    const auto rows = runStudy(o);
    const auto& s = scenario("S2_wall");
    ASSERT_EQ(rows.size(), s.variants(true).size() * s.grid(true).size());
    for (const Row& r : rows) {
        EXPECT_EQ(r.scene, "S2_wall");
        EXPECT_TRUE(r.status == "ok" || r.status == "unavailable") << r.variant << ": " << r.status << " " << r.message;
        if (r.status != "ok") continue;
        for (const auto& m : s.metrics()) EXPECT_TRUE(r.errors.count(m)) << r.variant << " " << m;
        EXPECT_GT(r.cost_median, 0.0);
        EXPECT_LE(r.cost_min, r.cost_median);
        EXPECT_GE(r.cost_max, r.cost_median);
        EXPECT_GT(r.particle_steps_per_s, 0.0);
        EXPECT_NE(r.sets.find("time.dt="), std::string::npos);
    }
}

TEST(AccuracyStudy, UnknownScenesAndVariantsAreConfigErrors) {
    StudyOptions o;
    o.quick = true;
    o.scenes = {"S9"};
    EXPECT_THROW(runStudy(o), ConfigError);
    o.scenes = {};
    o.variants = {"float16"};
    EXPECT_THROW(runStudy(o), ConfigError);
}

/// Whether the engine knows a variant's keys (the numerics table came after the study).
bool available(const std::string& scene, const std::string& variant) {
    try {
        (void)parseScene(scenario(scene).sceneToml(), scene, scenario(scene).sets(findVariant(variant)));
        return true;
    } catch (const ConfigError&) {
        return false;
    }
}

TEST(AccuracyStudy, ExtrapolatedDashpotIsSecondOrder) {
    if (!available("S1_pair", "float64_extrapolated")) GTEST_SKIP() << "numerics.dashpot_velocity not in this engine";
    // docs/numerics.md §2.4: v + a_prev·dt/2 in the dashpot makes e second order (3.7e-4 at N_c = 100).
    const double e50 = error("S1_pair", "float64_extrapolated", 50, "restitution");
    const double e100 = error("S1_pair", "float64_extrapolated", 100, "restitution");
    EXPECT_NEAR(e50 / e100, 4.0, 0.6);
    EXPECT_LT(e100, 1e-3);
}

TEST(AccuracyStudy, OtherIntegratorsGiveTheSamePositions) {
    // docs/numerics.md §2.4: velocity Verlet and symplectic Euler generate position Verlet's positions.
    for (const char* v : {"velocity_verlet", "symplectic_euler"}) {
        if (!available("S1_pair", v)) GTEST_SKIP() << "numerics.integrator not in this engine";
        StudyOptions o;
        o.quick = true;
        o.scenes = {"S1_pair"};
        o.variants = {v};
        o.timing.repeats = 1;
        o.timing.min_repeat_seconds = 0.0;
        for (const Row& r : runStudy(o)) {
            ASSERT_EQ(r.status, "ok") << v << " " << r.message;
            EXPECT_LT(r.errors.at("position_vs_base"), 1e-12) << v << " N_c " << r.steps_per_contact;
        }
    }
}

TEST(AccuracyStudy, NaiveRsqrtBreaksTheColumnAndTheCancellationFreeOverlapMendsIt) {
    if (!available("S4_column", "float32_rsqrt")) GTEST_SKIP() << "numerics.sqrt not in this engine";
    // docs/numerics.md H13: δ = S − d with a biased 1/d gives a large force error at δ ≈ 1 % R;
    // δ = (S² − d²)/(S + d) with the same 1/d keeps the floor force within 1e-4 of the weight.
    EXPECT_GT(error("S4_column", "float32_rsqrt", 10, "floor_force"), 1e-2);
    EXPECT_LT(error("S4_column", "float32_rsqrt_cf", 10, "floor_force"), 1e-4);
}

Row synthetic(const std::string& variant, int n_c, double restitution_error, double cost) {
    Row r;
    r.scene = "S1_pair";
    r.variant = variant;
    r.steps_per_contact = n_c;
    r.errors["restitution"] = restitution_error;
    r.cost_median = r.cost_min = r.cost_max = cost;
    r.status = "ok";
    return r;
}

TEST(AccuracyReport, TargetPicksTheCheapestVariantThatMeetsIt) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<Row> rows = {
        synthetic("float32", 50, 0.02, 1.0),         synthetic("float32", 100, 0.009, 2.0),
        synthetic("float64", 100, 0.0095, 1.5),      synthetic("float64_extrapolated", 20, 0.0008, 0.9),
        synthetic("velocity_verlet", 20, 0.0001, 0.1), // consistency runs never compete
        synthetic("float64_clamp", 20, 0.0001, 0.2),   // nor does the clamp (another model)
        synthetic("float32_rsqrt", 10, nan, 0.01),   // no error measured: not a candidate
    };
    Row unstable = synthetic("float32_impulse", 5, 0.0, 0.001);
    unstable.status = "unstable";
    rows.push_back(unstable);
    const auto results = evaluateTargets(rows);
    ASSERT_GE(results.size(), 2u);
    ASSERT_NE(results[0].cheapest, nullptr);
    EXPECT_EQ(results[0].target.tolerance, 1e-2);
    EXPECT_EQ(results[0].cheapest->variant, "float64_extrapolated");
    ASSERT_NE(results[0].baseline, nullptr); // the default's cheapest that meets 1 %: N_c = 100
    EXPECT_EQ(results[0].baseline->steps_per_contact, 100);
    EXPECT_EQ(results[1].baseline, nullptr);
    ASSERT_NE(results[1].cheapest, nullptr);
    EXPECT_EQ(results[1].cheapest->variant, "float64_extrapolated"); // 0.1 %: 8e-4 qualifies
    for (const auto& r : results)
        if (r.target.scene != "S1_pair") {
            EXPECT_EQ(r.cheapest, nullptr) << r.target.label;
        }
    const std::string table = targetTable(results, true);
    EXPECT_NE(table.find("| restitution within 1 % (pair) | float64_extrapolated | 20 | 8.00e-04 | 0.9 (0.9-0.9) | N_c 100, 2 (2-2) |"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("none reached"), std::string::npos);
}

TEST(AccuracyReport, CsvHasOneErrorColumnPerMetric) {
    const auto columns = csvColumns();
    for (const char* c : {"scene", "variant", "steps_per_contact", "error_restitution", "error_contact_time",
                          "error_max_overlap", "error_energy", "error_floor_force", "error_residual_ke",
                          "error_rms_gap_5tc", "error_rms_gap_50tc", "error_stats_sigma", "error_position_vs_base", "cost_s_per_sim_s",
                          "cost_min_s_per_sim_s", "cost_max_s_per_sim_s", "particle_steps_per_s", "status", "sets"})
        EXPECT_NE(std::find(columns.begin(), columns.end(), c), columns.end()) << c;
    std::ostringstream out;
    writeCsv(out, {synthetic("float32", 50, 0.02, 1.0)}, "serial", 1);
    std::istringstream in(out.str());
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
    EXPECT_EQ(row.rfind("S1_pair,float32,50,0.02,", 0), 0u) << row;
}

} // namespace
} // namespace particles::test
