// The scenes of docs/numerics.md §4.3, built in code, and how each one's errors are measured.
//
//   S1_pair          two equal disks head on, ζ = 0.2, over several impact phases: restitution,
//                    contact time, max overlap against §2.1 (clamped variants: §2.2)
//   S1_pair_elastic  the same at ζ = 0 (full study only): e is third order there
//   S2_wall          one disk on the floor wall, g = 0, ζ = 0.2, m_eff = m
//   S3_gas           elastic disk gas (ζ = 0, four walls): max |E(t) − E0|/E0 over a fixed time
//   S4_column        a column resting on the floor from its static equilibrium, damped, gravity:
//                    floor force against the weight, residual kinetic energy
//   S4_pile          a hex pile settling from touching contacts, damped, gravity: the same
//   S5_collapse      a dense block collapsing under gravity: RMS position gap / R against a
//                    float64 run at a quarter of the finest dt, at 5 t_c and 50 t_c; then, past
//                    that horizon, statistics over seeds (initial velocities) against the same
//                    reference's ensemble, in units of its spread
//
// Units: R = 1, density 1 (m = π), k = 3e4 for contacts and walls, g = 9.81: the column's bottom
// overlap is about 1 % R, and speeds are set so that collisions overlap about 1 % R (the design
// speed of docs/numerics.md H5). N_c is counted with the pair contact time (S2: the wall's).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "accuracy/reference.hpp"
#include "accuracy/study.hpp"

namespace particles::app::accuracy {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 1.0;
constexpr double kDensity = 1.0;
constexpr double kMass = kDensity * kPi * kRadius * kRadius; // as the engine computes it
constexpr double kStiffness = 3e4;
constexpr double kGravity = 9.81;

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string vec2(double a, double b) {
    std::string s = "[";
    s += tomlNumber(a);
    s += ", ";
    s += tomlNumber(b);
    s += "]";
    return s;
}

std::string list(const std::vector<std::array<double, 2>>& items) {
    std::string s = "[";
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i) s += ", ";
        s += vec2(items[i][0], items[i][1]);
    }
    s += "]";
    return s;
}

std::string shortNumber(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
}

/// splitmix64: the same stream on every platform.
struct Random {
    std::uint64_t state;
    double uniform() { // [0, 1)
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return static_cast<double>(z >> 11) * 0x1.0p-53;
    }
};

/// Keeps at most `limit` points of a series: of each run of consecutive points, the one of the
/// largest |value| (so the envelope of an oscillating error survives).
std::vector<std::array<double, 2>> decimate(const std::vector<std::array<double, 2>>& series, std::size_t limit) {
    if (series.size() <= limit) return series;
    const std::size_t every = (series.size() + limit - 1) / limit;
    std::vector<std::array<double, 2>> out;
    for (std::size_t i = 0; i < series.size(); i += every) {
        std::array<double, 2> best = series[i];
        for (std::size_t j = i; j < std::min(series.size(), i + every); ++j)
            if (std::abs(series[j][1]) > std::abs(best[1])) best = series[j];
        out.push_back(best);
    }
    return out;
}

/// Times `run` (one pass of the workload, returning the seconds it measured itself, the simulated
/// seconds and the particle-steps): one warm-up pass, then `repeats` repeats, each looping the
/// workload until it lasts at least min_repeat_seconds (the loop count is fixed at the warm-up).
struct Pass {
    double seconds = 0.0, simulated = 0.0, particle_steps = 0.0;
};
template <class Run>
Timing timePasses(Run run, const TimingPlan& plan) {
    const Pass warm = run();
    const int loops = warm.seconds > 0 ? std::max(1, static_cast<int>(std::ceil(plan.min_repeat_seconds / warm.seconds))) : 1;
    Timing t;
    std::vector<std::pair<double, double>> per_repeat; // (cost, particle-steps/s)
    for (int r = 0; r < plan.repeats; ++r) {
        Pass total;
        for (int l = 0; l < loops; ++l) {
            const Pass p = run();
            total.seconds += p.seconds;
            total.simulated += p.simulated;
            total.particle_steps += p.particle_steps;
        }
        per_repeat.push_back({total.seconds / total.simulated, total.particle_steps / total.seconds});
        t.cost.push_back(total.seconds / total.simulated);
    }
    std::sort(per_repeat.begin(), per_repeat.end());
    t.particle_steps_per_s = per_repeat[per_repeat.size() / 2].second;
    return t;
}

/// Times a scene that runs on: one simulation, advanced in blocks of steps sized from a first
/// block to last about min_repeat_seconds (never more than `steps_cap` per block).
Timing timeContinuous(std::unique_ptr<Simulation> sim, std::int64_t steps_cap, const TimingPlan& plan) {
    const double n = static_cast<double>(sim->particleCount());
    std::int64_t block = std::max<std::int64_t>(1, std::min<std::int64_t>(steps_cap, 16));
    // Size the block: grow it until one block lasts long enough to time.
    for (;;) {
        const auto t0 = Clock::now();
        sim->advance(block);
        const double s = secondsSince(t0);
        if (s >= plan.min_repeat_seconds || block >= steps_cap) break;
        block = std::min<std::int64_t>(steps_cap, s > 0 ? static_cast<std::int64_t>(std::ceil(block * 1.2 * plan.min_repeat_seconds / s))
                                                        : block * 10);
    }
    Simulation* s = sim.get();
    return timePasses(
        [&] {
            const auto t0 = Clock::now();
            s->advance(block);
            return Pass{secondsSince(t0), block * s->dt(), block * n};
        },
        plan);
}

// ------------------------------------------------------------------------------------------------
// S1 and S2: one collision per impact phase

class CollisionScenario : public Scenario {
public:
    CollisionScenario(std::string name, bool wall, double zeta, bool quick)
        : m_name(std::move(name)), m_wall(wall), m_zeta(zeta) {
        m_mass_eff = wall ? kMass : 0.5 * kMass;
        m_omega0 = std::sqrt(kStiffness / m_mass_eff);
        m_damping = dampingFor(zeta, kStiffness, m_mass_eff);
        m_speed = 0.01 * kRadius * m_omega0; // δ_max ≈ v0/ω0 = 1 % R
        m_phases = quick ? 8 : 16;
    }
    std::string name() const override { return m_name; }
    std::string description() const override {
        return std::string(m_wall ? "one disk on the floor wall, g = 0" : "two equal disks head on") + ", zeta = " +
               shortNumber(m_zeta) + ", " + std::to_string(m_phases) + " impact phases";
    }
    std::vector<std::string> metrics() const override { return {"restitution", "contact_time", "max_overlap"}; }
    std::vector<int> grid(bool quick) const override {
        if (quick) return {10, 20, 50, 100};
        return {5, 10, 20, 50, 100, 200, 500};
    }
    std::vector<std::string> variants(bool) const override {
        if (m_zeta == 0.0) return {"float32", "float64", "float32_rsqrt", "float32_rsqrt_cf", "rk4_standalone"};
        if (m_wall)
            return {"float32", "float64", "float32_absolute", "float32_extrapolated", "float64_extrapolated",
                    "float32_clamp", "float64_clamp", "velocity_verlet", "symplectic_euler"};
        return {"float32",          "float64",           "float32_mixed",        "float32_absolute",     "float32_extrapolated",
                "float64_extrapolated", "float32_rsqrt",  "float32_rsqrt_cf",     "float32_rsqrt_newton",
                "float32_impulse",  "float32_clamp",     "float64_clamp",        "velocity_verlet",
                "symplectic_euler", "rk4_standalone"};
    }
    std::size_t particles() const override { return m_wall ? 1 : 2; }
    double contactTime() const override { return unclampedReference(m_zeta, m_omega0).contact_time; }
    std::vector<std::string> sets(const Variant& v) const override {
        std::vector<std::string> s = v.sets;
        if (v.clamp) s.push_back(m_wall ? "walls.clamp=true" : "contacts.clamp=true");
        return s;
    }

    std::string sceneToml() const override { return toml(1.0); }

    /// The scene with an initial gap `gap` (unit: m).
    std::string toml(double gap) const {
        std::string t = "# " + description() + "\n[world]\nsize = [200.0, 200.0]\n[time]\ndt = \"auto\"\n";
        t += "[[particles]]\nspawn = \"list\"\nradius = " + tomlNumber(kRadius) + "\ndensity = " + tomlNumber(kDensity) + "\n";
        t += "positions = " + list(positions(gap)) + "\n";
        if (m_wall) {
            t += "velocities = [" + vec2(0.0, -m_speed) + "]\n";
            t += "[walls]\nstiffness = " + tomlNumber(kStiffness) + "\ndamping = " + tomlNumber(m_damping) +
                 "\nsides = [\"bottom\"]\n";
        } else {
            t += "velocities = [" + vec2(0.5 * m_speed, 0.0) + ", " + vec2(-0.5 * m_speed, 0.0) + "]\n";
            t += "[contacts]\nstiffness = " + tomlNumber(kStiffness) + "\ndamping = " + tomlNumber(m_damping) + "\n";
        }
        return t;
    }

    std::vector<std::array<double, 2>> positions(double gap) const {
        if (m_wall) return {{100.0, kRadius + gap}};
        const double half = kRadius + 0.5 * gap;
        return {{100.0 - half, 100.0}, {100.0 + half, 100.0}};
    }

    /// Impact phase j: the contact begins at a different point within a step, (j + ½)/phases.
    double gapFor(int j, int n_c) const { return (2.0 + (j + 0.5) / m_phases) * m_speed * dtFor(n_c); }
    std::int64_t stepsFor(int n_c) const {
        // Free flight of 3 steps at most before, the contact (the clamped one is longer), 3 after.
        const double longest = std::max(contactTime(), clampedReference(m_zeta, m_omega0).contact_time);
        return static_cast<std::int64_t>(std::ceil(longest / dtFor(n_c))) + 6;
    }

    CollisionReference reference(bool clamp) const {
        return clamp ? clampedReference(m_zeta, m_omega0) : unclampedReference(m_zeta, m_omega0);
    }

    std::unique_ptr<Simulation> buildPhase(const Variant& v, int n_c, int j, Executor& ex) const {
        return build(v, n_c, ex, {"particles.positions=" + list(positions(gapFor(j, n_c)))});
    }

    Measurement measure(const Variant& v, int n_c, Executor& ex) override {
        const CollisionReference ref = reference(v.clamp);
        const double v0 = m_speed, dt = dtFor(n_c);
        Measurement m;
        double worst_e = 0.0, worst_t = 0.0, worst_d = 0.0;
        int never_ended = 0, no_contact = 0;
        auto record = [&](double e, double t_c, double overlap) {
            // NaN (the contact never ended) must win the max.
            auto worse = [](double a, double b) { return std::isnan(b) || b > a ? b : a; };
            worst_e = worse(worst_e, std::abs(e - ref.restitution) / ref.restitution);
            worst_t = worse(worst_t, std::abs(t_c - ref.contact_time) / ref.contact_time);
            worst_d = worse(worst_d, std::abs(overlap - ref.max_overlap * v0) / (ref.max_overlap * v0));
        };
        for (int j = 0; j < m_phases; ++j) {
            if (v.kind == VariantKind::Standalone) {
                const StandaloneCollision c =
                    rk4Collision(kStiffness, m_damping, m_mass_eff, v.clamp, v0, gapFor(j, n_c), dt);
                record(c.restitution, c.contact_time, c.max_overlap);
                m.steps += c.steps;
                continue;
            }
            auto sim = buildPhase(v, n_c, j, ex);
            Snapshot s;
            auto gap = [&] {
                return m_wall ? s.position[1] - kRadius : s.position[2] - s.position[0] - 2.0 * kRadius;
            };
            auto speed = [&] { return m_wall ? s.velocity[1] : s.velocity[2] - s.velocity[0]; };
            sim->snapshot(s);
            auto keep = [&] {
                for (double x : s.position) m.trajectory.push_back(x / kRadius);
            };
            keep();
            const double u_before = speed(); // closing: negative
            double g_prev = gap(), t_in = -1.0, t_out = -1.0, overlap = 0.0, u_after = 0.0;
            const std::int64_t max_steps = 3 * stepsFor(n_c) + 20;
            for (std::int64_t k = 0; k < max_steps; ++k) {
                sim->advance(1);
                sim->snapshot(s);
                keep();
                ++m.steps;
                const double g = gap(), t = sim->time();
                // Entering: the step before was free flight, so the line between the two is exact.
                if (t_in < 0 && g < 0) t_in = t - dt + dt * g_prev / (g_prev - g);
                if (t_in >= 0 && g < 0) overlap = std::max(overlap, -g);
                if (t_in >= 0 && g >= 0) {
                    // Leaving: the step into this state was the last with a force; the line through
                    // it and the state before is the free flight that follows.
                    t_out = t - dt + dt * (-g_prev) / (g - g_prev);
                    u_after = speed();
                    break;
                }
                g_prev = g;
            }
            if (t_in < 0) {
                record(std::nan(""), std::nan(""), std::nan(""));
                ++no_contact;
                continue;
            }
            if (t_out < 0) {
                // The disks never separated (H9: float32 absolute positions can swallow the
                // rebound): e is what they move apart with now, the contact time unbounded.
                record(std::max(0.0, -speed() / u_before), std::numeric_limits<double>::infinity(), overlap);
                ++never_ended;
                continue;
            }
            record(-u_after / u_before, t_out - t_in, overlap);
        }
        m.errors = {{"restitution", worst_e}, {"contact_time", worst_t}, {"max_overlap", worst_d}};
        if (never_ended > 0)
            m.note += "the contact did not end within " + std::to_string(3 * stepsFor(n_c) + 20) + " steps in " +
                      std::to_string(never_ended) + " of " + std::to_string(m_phases) + " phases; ";
        if (no_contact > 0)
            m.note += "no contact began in " + std::to_string(no_contact) + " of " + std::to_string(m_phases) + " phases; ";
        return m;
    }

    Timing time(const Variant& v, int n_c, Executor& ex, const TimingPlan& plan) override {
        // The workload is the whole measurement: every impact phase from its start to past its
        // contact, restored from a checkpoint each pass (restoring is not timed).
        std::vector<std::unique_ptr<Simulation>> sims;
        std::vector<Checkpoint> starts(m_phases);
        for (int j = 0; j < m_phases; ++j) {
            sims.push_back(buildPhase(v, n_c, j, ex));
            sims.back()->checkpoint(starts[j]);
        }
        const std::int64_t steps = stepsFor(n_c);
        return timePasses(
            [&] {
                Pass p;
                for (int j = 0; j < m_phases; ++j) {
                    sims[j]->restore(starts[j]);
                    const auto t0 = Clock::now();
                    sims[j]->advance(steps);
                    p.seconds += secondsSince(t0);
                    p.simulated += steps * sims[j]->dt();
                    p.particle_steps += static_cast<double>(steps * sims[j]->particleCount());
                }
                return p;
            },
            plan);
    }

private:
    std::string m_name;
    bool m_wall;
    double m_zeta;
    double m_mass_eff = 0, m_omega0 = 0, m_damping = 0, m_speed = 0;
    int m_phases = 16;
};

// ------------------------------------------------------------------------------------------------
// Many-body scenes

/// Pair contact time of the common disk (ζ of the pair).
double pairContactTime(double zeta) {
    return unclampedReference(zeta, std::sqrt(kStiffness / (0.5 * kMass))).contact_time;
}

std::string manyBodyToml(const std::string& comment, std::array<double, 2> world,
                         const std::vector<std::array<double, 2>>& positions,
                         const std::vector<std::array<double, 2>>& velocities, double zeta, bool gravity,
                         const std::string& sides) {
    const double c_pair = dampingFor(zeta, kStiffness, 0.5 * kMass), c_wall = dampingFor(zeta, kStiffness, kMass);
    std::string t = "# " + comment + "\n[world]\nsize = " + vec2(world[0], world[1]) + "\n[time]\ndt = \"auto\"\n";
    t += "[[particles]]\nspawn = \"list\"\nradius = " + tomlNumber(kRadius) + "\ndensity = " + tomlNumber(kDensity) + "\n";
    t += "positions = " + list(positions) + "\n";
    if (!velocities.empty()) t += "velocities = " + list(velocities) + "\n";
    if (gravity) t += "[gravity]\nacceleration = " + vec2(0.0, -kGravity) + "\n";
    t += "[contacts]\nstiffness = " + tomlNumber(kStiffness) + "\ndamping = " + tomlNumber(c_pair) + "\n";
    t += "[walls]\nstiffness = " + tomlNumber(kStiffness) + "\ndamping = " + tomlNumber(c_wall) + "\nsides = " + sides + "\n";
    return t;
}

class GasScenario : public Scenario {
public:
    explicit GasScenario(bool quick) {
        const int side = quick ? 8 : 32;
        m_duration_tc = quick ? 50 : 200;
        // Packing fraction 0.4 in a square box; one disk per cell of a square lattice, jittered.
        const double phi = 0.4;
        const double box = std::sqrt(side * side * kPi * kRadius * kRadius / phi);
        const double cell = box / side, room = 0.45 * (cell - 2.0 * kRadius);
        const double v_rms = 0.01 * kRadius * std::sqrt(kStiffness / (0.5 * kMass)); // δ ≈ 1 % R head on
        Random rng{12345};
        std::array<double, 2> mean{0, 0};
        for (int i = 0; i < side; ++i)
            for (int j = 0; j < side; ++j) {
                m_positions.push_back({(i + 0.5) * cell + room * (2 * rng.uniform() - 1), (j + 0.5) * cell + room * (2 * rng.uniform() - 1)});
                m_velocities.push_back({2 * rng.uniform() - 1, 2 * rng.uniform() - 1});
                mean[0] += m_velocities.back()[0] / (side * side);
                mean[1] += m_velocities.back()[1] / (side * side);
            }
        double sum2 = 0;
        for (auto& v : m_velocities) {
            v[0] -= mean[0], v[1] -= mean[1];
            sum2 += v[0] * v[0] + v[1] * v[1];
        }
        const double scale = v_rms / std::sqrt(sum2 / m_velocities.size());
        for (auto& v : m_velocities) v[0] *= scale, v[1] *= scale;
        m_box = box;
    }
    std::string name() const override { return "S3_gas"; }
    std::string description() const override {
        return "elastic gas of " + std::to_string(m_positions.size()) + " disks, packing 0.4, zeta = 0, four walls, " +
               std::to_string(m_duration_tc) + " t_c";
    }
    std::vector<std::string> metrics() const override { return {"energy"}; }
    std::vector<int> grid(bool quick) const override {
        if (quick) return {10, 50};
        return {5, 10, 20, 50, 100, 200, 500};
    }
    std::vector<std::string> variants(bool) const override {
        return {"float32",         "float64",          "float32_mixed",    "float32_absolute", "float32_rsqrt",
                "float32_rsqrt_cf", "float32_rsqrt_newton", "float32_impulse", "velocity_verlet", "symplectic_euler"};
    }
    std::size_t particles() const override { return m_positions.size(); }
    double contactTime() const override { return pairContactTime(0.0); }
    std::string sceneToml() const override {
        return manyBodyToml(description(), {m_box, m_box}, m_positions, m_velocities, 0.0, false,
                            "[\"left\", \"right\", \"bottom\", \"top\"]");
    }
    Measurement measure(const Variant& v, int n_c, Executor& ex) override {
        auto sim = build(v, n_c, ex);
        const std::int64_t total = static_cast<std::int64_t>(m_duration_tc) * n_c;
        const std::int64_t every = std::max(1, n_c / 10);
        const double e0 = sim->observables().total_energy;
        Measurement m;
        double worst = 0.0;
        m.series.push_back({0.0, 0.0});
        for (std::int64_t done = 0; done < total;) {
            const std::int64_t k = std::min(every, total - done);
            sim->advance(k);
            done += k;
            const double rel = (sim->observables().total_energy - e0) / e0;
            worst = std::max(worst, std::abs(rel));
            m.series.push_back({static_cast<double>(done) / n_c, rel});
        }
        m.steps = total;
        m.errors["energy"] = worst;
        // Final positions for the integrator consistency check: in a gas, round-off differences
        // grow with every collision, so this is the strict version of S1's check.
        Snapshot last;
        sim->snapshot(last);
        for (double x : last.position) m.trajectory.push_back(x / kRadius);
        m.series = decimate(m.series, 400);
        return m;
    }
    Timing time(const Variant& v, int n_c, Executor& ex, const TimingPlan& plan) override {
        return timeContinuous(build(v, n_c, ex), static_cast<std::int64_t>(m_duration_tc) * n_c, plan);
    }

private:
    std::vector<std::array<double, 2>> m_positions, m_velocities;
    double m_box = 0;
    int m_duration_tc = 200;
};

/// Floor force from positions: Σ over disks touching the floor of k_wall·δ (the spring part of the
/// wall force; the dashpot part is c·v, which vanishes at rest and is what residual_ke measures).
double floorForce(const Snapshot& s, const std::vector<double>& radius) {
    double f = 0.0;
    for (std::size_t i = 0; i < radius.size(); ++i) {
        const double delta = radius[i] - s.position[2 * i + 1];
        if (delta > 0) f += kStiffness * delta;
    }
    return f;
}

class StaticScenario : public Scenario {
public:
    /// column: `count` disks stacked at their static equilibrium (docs/numerics.md §2.6: the overlap of
    /// the i-th contact from the top is i·m·g/k); pile: `count` rows of `count` disks in a hex
    /// stack with touching contacts, falling into their overlaps.
    StaticScenario(bool column, bool quick) : m_column(column) {
        const double zeta = 0.5;
        m_zeta = zeta;
        if (column) {
            m_count = 10;
            m_duration_tc = quick ? 100 : 400;
            const double w = kMass * kGravity;
            double y = kRadius - m_count * w / kStiffness;
            for (int i = 0; i < m_count; ++i) {
                m_positions.push_back({2.0 * kRadius, y});
                y += 2.0 * kRadius - (m_count - 1 - i) * w / kStiffness;
            }
            m_world = {4.0 * kRadius, 2.0 * kRadius * (m_count + 5)};
            m_sides = "[\"bottom\"]";
        } else {
            const int n = quick ? 5 : 20;
            m_count = n * n;
            m_duration_tc = quick ? 200 : 3000;
            const double rise = std::sqrt(3.0) * kRadius;
            for (int row = 0; row < n; ++row)
                for (int k = 0; k < n; ++k)
                    m_positions.push_back({kRadius * (1 + (row % 2)) + 2.0 * kRadius * k, kRadius + row * rise});
            m_world = {kRadius * (2 * n + 1), kRadius + n * rise + 10.0 * kRadius};
            m_sides = "[\"left\", \"right\", \"bottom\"]";
        }
    }
    std::string name() const override { return m_column ? "S4_column" : "S4_pile"; }
    std::string description() const override {
        return m_column ? "column of 10 disks from its static equilibrium, zeta = 0.5, gravity, " + std::to_string(m_duration_tc) + " t_c"
                        : "hex pile of " + std::to_string(m_count) + " disks settling from touching contacts, zeta = 0.5, gravity, " +
                              std::to_string(m_duration_tc) + " t_c";
    }
    std::vector<std::string> metrics() const override { return {"floor_force", "residual_ke"}; }
    std::vector<int> grid(bool quick) const override {
        if (quick) return {10, 50};
        return {5, 10, 20, 50, 100};
    }
    std::vector<std::string> variants(bool) const override {
        return {"float32", "float64", "float32_mixed", "float32_absolute", "float32_extrapolated", "float32_rsqrt",
                "float32_rsqrt_cf", "float32_rsqrt_newton", "float32_impulse"};
    }
    std::size_t particles() const override { return m_positions.size(); }
    double contactTime() const override { return pairContactTime(m_zeta); }
    std::string sceneToml() const override {
        return manyBodyToml(description(), m_world, m_positions, {}, m_zeta, true, m_sides);
    }
    Measurement measure(const Variant& v, int n_c, Executor& ex) override {
        auto sim = build(v, n_c, ex);
        const auto radius = sim->constants().radius;
        const double weight = static_cast<double>(radius.size()) * kMass * kGravity;
        const double ke_unit = static_cast<double>(radius.size()) * kMass * kGravity * kRadius;
        const std::int64_t total = static_cast<std::int64_t>(m_duration_tc) * n_c;
        const std::int64_t every = std::max(1, n_c / 5);
        // Judged over the last 10 % of the run: the force must stay within the bound, not pass it once.
        const std::int64_t judged_from = total - total / 10;
        Measurement m;
        Snapshot s;
        double worst_force = 0.0, worst_ke = 0.0;
        for (std::int64_t done = 0; done < total;) {
            const std::int64_t k = std::min(every, total - done);
            sim->advance(k);
            done += k;
            sim->snapshot(s);
            const double ke = s.observables.kinetic_energy / ke_unit;
            m.series.push_back({static_cast<double>(done) / n_c, ke});
            if (done >= judged_from) {
                worst_force = std::max(worst_force, std::abs(floorForce(s, radius) / weight - 1.0));
                worst_ke = std::max(worst_ke, ke);
            }
        }
        m.steps = total;
        m.errors = {{"floor_force", worst_force}, {"residual_ke", worst_ke}};
        m.series = decimate(m.series, 400);
        return m;
    }
    Timing time(const Variant& v, int n_c, Executor& ex, const TimingPlan& plan) override {
        return timeContinuous(build(v, n_c, ex), static_cast<std::int64_t>(m_duration_tc) * n_c, plan);
    }

private:
    bool m_column;
    int m_count = 0;
    int m_duration_tc = 0;
    double m_zeta = 0.5;
    std::vector<std::array<double, 2>> m_positions;
    std::array<double, 2> m_world{};
    std::string m_sides;
};

class CollapseScenario : public Scenario {
public:
    explicit CollapseScenario(bool quick) : m_quick(quick) {
        const int n = quick ? 8 : 30;
        m_seeds = quick ? 4 : 8;
        m_stats_tc = quick ? 100 : 200;
        const double pitch = 2.04 * kRadius, rise = std::sqrt(3.0) / 2.0 * pitch;
        for (int row = 0; row < n; ++row)
            for (int k = 0; k < n; ++k)
                m_positions.push_back({kRadius + 0.5 * pitch * (row % 2) + pitch * k + 0.01, kRadius + 0.01 + row * rise});
        m_velocities = velocitiesFor(0);
        m_block_width = n * pitch + kRadius;
        m_world = {5.0 * n * kRadius, 2.5 * n * kRadius + 4.0};
    }

    /// The initial velocities of ensemble member `seed` (0: the short-horizon scene): a small
    /// random jiggle that breaks the lattice's symmetry, a different stream per seed.
    std::vector<std::array<double, 2>> velocitiesFor(int seed) const {
        Random rng{777u + static_cast<std::uint64_t>(seed)};
        const double jiggle = 0.05 * std::sqrt(kGravity * kRadius);
        std::vector<std::array<double, 2>> v;
        for (std::size_t i = 0; i < m_positions.size(); ++i)
            v.push_back({jiggle * (2 * rng.uniform() - 1), jiggle * (2 * rng.uniform() - 1)});
        return v;
    }
    int seeds() const { return m_seeds; }
    int statisticsHorizon() const { return m_stats_tc; }

    /// The statistical observables, in the order of one ensemble sample.
    static std::vector<std::string> observableNames() {
        return {"ke_half", "ke_3quarters", "ke_end", "com_height", "spread_x", "surface_1", "surface_2", "surface_3", "surface_4"};
    }

    /// One ensemble member over the statistics horizon T: kinetic energy per disk / (m g R) at
    /// T/2, 3T/4 and T; at T the centre-of-mass height / R, the RMS horizontal spread about the
    /// centre of mass / R, and the heap surface (highest disk top / R) in four bins of half the
    /// block's width from the left wall.
    std::vector<double> observe(const Variant& v, int n_c, int seed, Executor& ex) const {
        auto sim = build(v, n_c, ex, {"particles.velocities=" + list(velocitiesFor(seed))});
        const double n = static_cast<double>(m_positions.size()), ke_unit = n * kMass * kGravity * kRadius;
        const std::int64_t total = static_cast<std::int64_t>(m_stats_tc) * n_c;
        std::vector<double> out;
        std::int64_t done = 0;
        for (std::int64_t until : {total / 2, 3 * total / 4, total}) {
            sim->advance(until - done);
            done = until;
            out.push_back(sim->observables().kinetic_energy / ke_unit);
        }
        Snapshot s;
        sim->snapshot(s);
        double cx = 0, cy = 0;
        for (std::size_t i = 0; i < m_positions.size(); ++i) cx += s.position[2 * i] / n, cy += s.position[2 * i + 1] / n;
        double var = 0;
        std::array<double, 4> surface{0, 0, 0, 0};
        for (std::size_t i = 0; i < m_positions.size(); ++i) {
            const double x = s.position[2 * i], y = s.position[2 * i + 1];
            var += (x - cx) * (x - cx) / n;
            const int bin = static_cast<int>(std::floor(x / (0.5 * m_block_width)));
            if (bin >= 0 && bin < 4) surface[bin] = std::max(surface[bin], (y + kRadius) / kRadius);
        }
        out.push_back(cy / kRadius);
        out.push_back(std::sqrt(var) / kRadius);
        out.insert(out.end(), surface.begin(), surface.end());
        return out;
    }
    EnsembleStatistics ensemble(const Variant& v, int n_c, Executor& ex) const {
        std::vector<std::vector<double>> samples;
        for (int k = 0; k < m_seeds; ++k) samples.push_back(observe(v, n_c, k, ex));
        return ensembleStatistics(samples);
    }
    const EnsembleStatistics& referenceEnsemble(Executor& ex) {
        if (!m_reference_ensemble) m_reference_ensemble = ensemble(findVariant("float64"), referenceSteps(), ex);
        return *m_reference_ensemble;
    }
    std::string name() const override { return "S5_collapse"; }
    std::string description() const override {
        return "dense block of " + std::to_string(m_positions.size()) +
               " disks collapsing under gravity, zeta = 0.2, against float64 at N_c = " + std::to_string(referenceSteps()) +
               "; statistics of " + std::to_string(m_seeds) + " seeds at " + std::to_string(m_stats_tc) + " t_c";
    }
    std::vector<std::string> metrics() const override { return {"rms_gap_50tc", "rms_gap_5tc", "stats_sigma"}; }
    std::vector<int> grid(bool quick) const override {
        if (quick) return {10, 20};
        return {5, 10, 20, 50, 100, 200};
    }
    std::vector<std::string> variants(bool) const override {
        return {"float32", "float64", "float32_mixed", "float32_absolute", "float32_extrapolated", "float32_rsqrt",
                "float32_rsqrt_cf", "float32_impulse"};
    }
    std::size_t particles() const override { return m_positions.size(); }
    double contactTime() const override { return pairContactTime(0.2); }
    std::string sceneToml() const override {
        return manyBodyToml(description(), m_world, m_positions, m_velocities, 0.2, true,
                            "[\"left\", \"right\", \"bottom\", \"top\"]");
    }
    /// A quarter of the finest dt of the grid (docs/numerics.md §4.3).
    int referenceSteps() const { return 4 * grid(m_quick).back(); }

    /// Positions at 5 t_c and 50 t_c.
    std::array<std::vector<double>, 2> positionsAt(Simulation& sim, int n_c) {
        std::array<std::vector<double>, 2> out;
        Snapshot s;
        sim.advance(5 * static_cast<std::int64_t>(n_c));
        sim.snapshot(s);
        out[0] = s.position;
        sim.advance(45 * static_cast<std::int64_t>(n_c));
        sim.snapshot(s);
        out[1] = s.position;
        return out;
    }
    static double rmsGap(const std::vector<double>& a, const std::vector<double>& b) {
        double sum = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
        return std::sqrt(sum / (a.size() / 2)) / kRadius;
    }
    Measurement measure(const Variant& v, int n_c, Executor& ex) override {
        if (!m_reference) {
            auto ref = build(findVariant("float64"), referenceSteps(), ex);
            m_reference = positionsAt(*ref, referenceSteps());
        }
        auto sim = build(v, n_c, ex);
        const auto at = positionsAt(*sim, n_c);
        Measurement m;
        m.steps = 50 * static_cast<std::int64_t>(n_c);
        m.errors = {{"rms_gap_5tc", rmsGap(at[0], (*m_reference)[0])}, {"rms_gap_50tc", rmsGap(at[1], (*m_reference)[1])}};
        // Past the horizon single trajectories have separated: only the ensemble's statistics count.
        const SigmaGap g = sigmaGap(ensemble(v, n_c, ex), referenceEnsemble(ex));
        m.errors["stats_sigma"] = g.sigma;
        m.steps += static_cast<std::int64_t>(m_seeds) * m_stats_tc * n_c;
        if (!std::islessequal(g.sigma, 1.0)) m.note += "statistics: worst observable " + observableNames()[g.worst] + "; ";
        return m;
    }
    Timing time(const Variant& v, int n_c, Executor& ex, const TimingPlan& plan) override {
        return timeContinuous(build(v, n_c, ex), 50 * static_cast<std::int64_t>(n_c), plan);
    }

private:
    bool m_quick;
    std::vector<std::array<double, 2>> m_positions, m_velocities;
    std::array<double, 2> m_world{};
    std::optional<std::array<std::vector<double>, 2>> m_reference;
    int m_seeds = 8, m_stats_tc = 200;
    double m_block_width = 0;
    std::optional<EnsembleStatistics> m_reference_ensemble;
};

} // namespace

std::vector<std::unique_ptr<Scenario>> makeScenarios(bool quick) {
    std::vector<std::unique_ptr<Scenario>> out;
    out.push_back(std::make_unique<CollisionScenario>("S1_pair", false, 0.2, quick));
    if (!quick) out.push_back(std::make_unique<CollisionScenario>("S1_pair_elastic", false, 0.0, quick));
    out.push_back(std::make_unique<CollisionScenario>("S2_wall", true, 0.2, quick));
    out.push_back(std::make_unique<GasScenario>(quick));
    out.push_back(std::make_unique<StaticScenario>(true, quick));
    out.push_back(std::make_unique<StaticScenario>(false, quick));
    out.push_back(std::make_unique<CollapseScenario>(quick));
    return out;
}

} // namespace particles::app::accuracy
