#!/usr/bin/python3
"""Restitution of a head-on pair at dt = "auto", through the engine (issue 13, numerics of the defaults).

Two equal disks (r = 1, density 1, k = 1e5) meet head on at 1 m/s, no gravity, float64, at 16
impact phases (the initial gap (2 + phase)·v·dt); e = v_after / v_before once they part, against
exp(−πζ/√(1−ζ²)) unclamped and docs/numerics.md §2.2's closed form clamped. For each damping ratio,
clamp convention and dashpot velocity it prints the steps per contact dt "auto" gave and the mean
and worst |e − e_ref|/e_ref over the phases.

  PYTHONPATH=build/rel/python /usr/bin/python3 perf/dashpot/restitution_at_auto_dt.py [--markdown]
"""
import math
import sys

import numpy as np
import particles

K, R, DENSITY, SPEED = 1.0e5, 1.0, 1.0, 1.0
MASS = DENSITY * math.pi * R * R
M_EFF = 0.5 * MASS


def reference(zeta, clamp):
    w0 = math.sqrt(K / M_EFF)
    if not clamp:
        return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))
    beta, wd = zeta * w0, w0 * math.sqrt(1.0 - zeta * zeta)
    t_f = (math.pi - math.atan2(2.0 * beta * wd, w0 * w0 - 2.0 * beta * beta)) / wd
    return math.exp(-beta * t_f) * (beta * math.sin(wd * t_f) - wd * math.cos(wd * t_f)) / wd


def scene(zeta, clamp, dashpot, gap):
    half = R + 0.5 * gap
    return {
        "world": {"size": [200.0, 200.0]},
        "time": {"dt": "auto", "precision": "float64"},
        "particles": [{"spawn": "list", "radius": R, "density": DENSITY,
                       "positions": [[100.0 - half, 100.0], [100.0 + half, 100.0]],
                       "velocities": [[0.5 * SPEED, 0.0], [-0.5 * SPEED, 0.0]]}],
        "contacts": {"stiffness": K, "damping": 2.0 * zeta * math.sqrt(K * M_EFF), "clamp": clamp},
        "numerics": {"dashpot_velocity": dashpot},
    }


def restitution(zeta, clamp, dashpot, phase):
    dt = particles.Simulation(particles.Scene.from_dict(scene(zeta, clamp, dashpot, 1.0))).dt
    sim = particles.Simulation(particles.Scene.from_dict(scene(zeta, clamp, dashpot, (2.0 + phase) * SPEED * dt)))
    touched = False
    for _ in range(100000):
        sim.run(1)
        x = sim.positions()
        gap = x[1, 0] - x[0, 0] - 2.0 * R
        touched |= gap < 0
        if touched and gap > 0:
            v = sim.velocities()
            return (v[1, 0] - v[0, 0]) / SPEED, dt
    raise RuntimeError("the pair did not part")


def main():
    markdown = "--markdown" in sys.argv
    if markdown:
        print("| ζ | law | dashpot velocity | N_c at dt auto | mean / worst \\|e − e_ref\\|/e_ref |")
        print("|---|---|---|---|---|")
    for zeta in (0.05, 0.2, 0.3, 0.5):
        for clamp in (False, True):
            e_ref = reference(zeta, clamp)
            for dashpot in ("extrapolated", "lagged"):
                errors, dt = [], 0.0
                for phase in (np.arange(16) + 0.5) / 16:
                    e, dt = restitution(zeta, clamp, dashpot, phase)
                    errors.append(abs(e - e_ref) / e_ref)
                w0 = math.sqrt(K / M_EFF)
                n_c = math.pi / (w0 * math.sqrt(1.0 - zeta * zeta)) / dt
                law = "clamped" if clamp else "unclamped"
                cells = (f"{zeta}", law, dashpot, f"{n_c:.1f}", f"{np.mean(errors):.2e} / {np.max(errors):.2e}")
                print(("| " + " | ".join(cells) + " |") if markdown else "  ".join(cells), flush=True)


if __name__ == "__main__":
    main()
