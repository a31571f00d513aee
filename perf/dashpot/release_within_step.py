#!/usr/bin/python3
"""What resolving a contact's onset and release within the step would gain (issue 13, numerics).

A model of the engine's scheme outside it: one disk on a wall (m = 1, k = 1, the linear
spring-dashpot of docs/numerics.md §2.1, clamped or not), position Verlet in displacement form,
started at 16 impact phases. Three dashpot velocities:

  lagged        (x_n − x_{n−1})/dt                          numerics.dashpot_velocity = "lagged"
  extrapolated  + ½·a_{n−1}·dt                              the default
  window        extrapolated, and the force of step n is the mean force over the window
                [t_n − dt/2, t_n + dt/2] that position Verlet gives it, over the part of it in
                contact: δ(s) = δ_n + δ̇_n·s linear in the window, contact where δ(s) > 0 (and,
                clamped, F(s) > 0); a pair a little apart at t_n but touching within the window
                gets its share too. Not in the engine (docs/numerics.md §2.4).

Prints the relative restitution error |e − e_ref|/e_ref, the mean and the worst over the phases,
at N_c = t_c/dt = 50 (a whole number of steps per contact, where the onset's and the release's
errors cancel for the unclamped law) and 47.3 (where they do not), and 100.

  release_within_step.py [--markdown]
"""
import math
import sys

import numpy as np


def bounce(zeta, n_c, clamp, phase, mode):
    k, c = 1.0, 2.0 * zeta
    t_c = math.pi / math.sqrt(1.0 - zeta * zeta)
    dt = t_c / n_c
    x, d, a_prev = phase * dt + 1e-12, -dt, 0.0  # approaching at v0 = −1
    touched, apart = False, 0
    for _ in range(20 * int(n_c) + 100):
        v = d / dt + (0.5 * a_prev * dt if mode != "lagged" else 0.0)
        delta, rate = -x, -v
        a = 0.0
        if mode != "window":
            if delta > 0:
                a = k * delta + c * rate
                if clamp:
                    a = max(a, 0.0)
        else:
            lo, hi = -0.5 * dt, 0.5 * dt

            def keep_positive(lo, hi, value, slope):
                if slope == 0.0:
                    return (lo, hi) if value > 0 else (0.0, 0.0)
                s0 = -value / slope
                return (max(lo, s0), hi) if slope > 0 else (lo, min(hi, s0))

            lo, hi = keep_positive(lo, hi, delta, rate)
            if clamp and hi > lo:
                lo, hi = keep_positive(lo, hi, k * delta + c * rate, k * rate)
            if hi > lo:
                mid = 0.5 * (lo + hi)
                a = (hi - lo) / dt * (k * (delta + rate * mid) + c * rate)
        if a != 0.0:
            touched = True
        d += a * dt * dt
        x += d
        a_prev = a
        apart = apart + 1 if touched and x > 0 and a == 0.0 else 0
        if apart > 3:
            break
    return d / dt


def main():
    markdown = "--markdown" in sys.argv
    rows = []
    for clamp in (False, True):
        for zeta in (0.05, 0.2, 0.3, 0.5):
            e_ref = np.mean([bounce(zeta, 4000, clamp, p, "extrapolated") for p in (0.1, 0.6)])
            for n_c in (50, 47.3, 100):
                cells = []
                for mode in ("lagged", "extrapolated", "window"):
                    err = [abs(bounce(zeta, n_c, clamp, p, mode) - e_ref) / e_ref
                           for p in (np.arange(16) + 0.5) / 16]
                    cells.append(f"{np.mean(err):.1e} / {np.max(err):.1e}")
                rows.append((("clamped" if clamp else "unclamped"), zeta, n_c, *cells))
    if markdown:
        print("| law | ζ | N_c | lagged: mean / worst | extrapolated (default) | window |")
        print("|---|---|---|---|---|---|")
        for r in rows:
            print("| " + " | ".join(str(x) for x in r) + " |")
    else:
        for r in rows:
            print("  ".join(str(x) for x in r))


if __name__ == "__main__":
    main()
