#!/usr/bin/python3
"""Hopper discharge against Beverloo's law: a flat-bottomed 2D silo of frictional disks (issue 13).

Two stages per seed. The fill: N polydisperse disks (diameters uniform in [0.9, 1.1]·d0), spawned
at random in a tall region, fall through a drag onto a closed floor (one segment across the silo)
and settle. The discharge: the settled disks (`spawn = "file"`), no drag, the floor now two
segments with an opening of width D between x = X_LEFT and X_LEFT + D, and the world's open bottom
as the sink. `particles sweep --vary segments[1].from=...` moves the right segment's inner end, so
one sweep per seed runs every width from the same packing. μ = 0.5 for disk–disk and every wall.

The rate W (disks/s) of a run is the slope of a least-squares line through /observables/outflow
against time over the steady window: from the frame at which 10 % of the disks have left (the
opening's start-up transient is over) to the last frame at which the disks left would still fill
the silo at least one silo width high (Janssen: the rate does not depend on the fill height above
that). The fit is W = C·(D − k·d0)^b with C, k and b free, least squares on log W over every run
(each seed of each width one point), Gauss–Newton, standard errors from s²·(JᵀJ)⁻¹.

  hopper_beverloo.py PARTICLES WORK [--widths 5,6,7,8,10,12,14,16] [--seeds 1,2,3] [--disks 2600]
                     [--silo 40] [--friction 0.5] [--frictionless] [--plot PNG] [--fresh] [--test]

The tables print as Markdown; docs/granular.md ("Hopper discharge") has the study's.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

D0 = 0.01                           # m, the mean diameter
RADIUS = [0.45 * D0, 0.55 * D0]     # diameters 0.9–1.1 d0, uniform: no crystal
DENSITY = 1.0e-3 / (math.pi * (D0 / 2) ** 2)   # kg/m²: a disk of d0 weighs 1 g
MASS = 1.0e-3
G = 9.81
T_UNIT = math.sqrt(D0 / G)          # s, the time a disk takes to fall about its size
K_N = 2.0e4                         # N/m: k·d0/(m·g) = 2e4; at 1e4 wide openings overlapped by 10.3 % of r_min
E_N = 0.5                           # restitution of a pair of d0 disks (m_eff = m/2)
_ZETA = -math.log(E_N) / math.sqrt(math.pi ** 2 + math.log(E_N) ** 2)
C_N = 2.0 * _ZETA * math.sqrt(K_N * MASS / 2)  # N·s/m, also for the walls (e_n ≈ 0.62 there)
SILO = 40 * D0                      # m, the silo's width (side walls: the world's left and right); --silo
FLOOR_Y = 5 * D0                    # m, the floor; the disks that fall below y = 0 are removed
X_LEFT = 12 * D0                    # m, the opening's left edge, 0.3·SILO: each edge ≥ 12 d0 from its wall for D ≤ 16 d0
MIN_WINDOW = 150                    # disks: a shorter steady window gives no rate
DRAG = 0.5 * math.sqrt(G / D0)      # 1/s, fill only: terminal speed g/DRAG = 2·sqrt(g·d0) = 0.63 m/s


def world_height(n):
    # random spawn of n disks at area fraction ~0.45 above the floor, and room above it
    return FLOOR_Y + 2 * D0 + n * math.pi * (D0 / 2) ** 2 / 0.45 / SILO + 2 * D0


def common(n, mu, spawn_table, duration, every, trajectory, segments, drag):
    seg = "".join(f"""
[[segments]]
from = [{a[0]!r}, {a[1]!r}]
to = [{b[0]!r}, {b[1]!r}]
stiffness = {K_N!r}
damping = {C_N!r}
friction = {mu!r}
""" for a, b in segments)
    drag_table = f"\n[drag]\ncoefficient = {drag!r}\n" if drag else ""
    return f"""# perf/friction_validation/hopper_beverloo.py: {n} disks, μ = {mu}
[world]
size = [{SILO!r}, {world_height(n)!r}]
open = ["bottom"]

[time]
dt = "auto"
duration = {duration!r}
precision = "float64"

{spawn_table}
[gravity]
acceleration = [0.0, {-G!r}]
{drag_table}
[contacts]
stiffness = {K_N!r}
damping = {C_N!r}
friction = {mu!r}

[walls]
sides = ["left", "right", "top"]
stiffness = {K_N!r}
damping = {C_N!r}
friction = {mu!r}
{seg}
[output]
trajectory = "{trajectory}"
every = {every}
"""


def fill_scene(n, mu, seed):
    height = world_height(n)
    spawn = f"""[[particles]]
count = {n}
radius = [{RADIUS[0]!r}, {RADIUS[1]!r}]
density = {DENSITY!r}
spawn = "random"
region = [0.0, {FLOOR_Y + D0!r}, {SILO!r}, {height - D0!r}]
seed = {seed}
"""
    # the top disks fall the region's height at the terminal speed, then 40 T_UNIT to settle
    duration = (height - FLOOR_Y) / (G / DRAG) + 40 * T_UNIT
    return common(n, mu, spawn, duration, 100000, "fill.h5", [((0.0, FLOOR_Y), (SILO, FLOOR_Y))], DRAG)


def discharge_scene(n, mu, duration, every):
    spawn = f"""[[particles]]
spawn = "file"
file = "fill.h5"
radius = [{RADIUS[0]!r}, {RADIUS[1]!r}]
density = {DENSITY!r}
"""
    # segments[1].from is what the sweep varies: the opening's right edge
    segments = [((0.0, FLOOR_Y), (X_LEFT, FLOOR_Y)), ((X_LEFT + 8 * D0, FLOOR_Y), (SILO, FLOOR_Y))]
    return common(n, mu, spawn, duration, every, "discharge.h5", segments, 0.0)


def run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stdout}{r.stderr}")
    return r.stdout


def fill_height(traj):
    """(number of disks, the fill's top: the 99th percentile of y + r above the floor, kinetic energy)."""
    with h5py.File(traj, "r") as h:
        g = h["/particles/all"]
        y = g["position/value"][-1, :, 1]
        radius = g["radius"][()]
        radius = radius[-1] if radius.ndim == 2 else radius
        ke = float(h["/observables/kinetic_energy/value"][-1])
    keep = ~np.isnan(y)
    top = np.sort(y[keep] + radius[keep])[int(math.ceil(0.99 * keep.sum())) - 1]
    return int(keep.sum()), float(top - FLOOR_Y), ke


def outflow_series(traj):
    with h5py.File(traj, "r") as h:
        o = h["/observables/outflow"]
        return o["time"][()], o["value"][()].astype(float)


def steady_rate(t, out, n, height):
    """The steady window's rate as a dict (w and its standard error se in disks/s, the window t0–t1,
    w1 and w2 of its first and second half, clog: the time the outflow stopped or None), or None
    when the window holds fewer than MIN_WINDOW disks (a clog soon after the start, a short run).

    The window runs from the frame at which 10 % of the disks are out to the last frame at which
    the disks left fill the silo at least SILO high. An opening that clogs (no disk out over the
    last 5 T_UNIT of the run) ends the window 2 T_UNIT before the last disk left."""
    start = 0.1 * n
    end = n - n / height * SILO                  # beyond this, the fill is lower than the silo's width
    clog = None
    if out[-1] < end:
        last = int(np.nonzero(out < out[-1])[0][-1]) + 1   # the frame of the last disk out
        if t[-1] - t[last] < 5 * T_UNIT:
            return None                          # still flowing: the run was too short
        clog = float(t[last])
        before = np.nonzero(t <= clog - 2 * T_UNIT)[0]
        if len(before) == 0:
            return None
        end = out[before[-1]]
    if end - start < MIN_WINDOW:
        return None
    i0 = int(np.argmax(out >= start))
    i1 = int(np.nonzero(out <= end)[0][-1])
    tw, ow = t[i0:i1 + 1], out[i0:i1 + 1]

    def slope(tt, oo):
        a = np.vstack([tt, np.ones_like(tt)]).T
        coef, *_ = np.linalg.lstsq(a, oo, rcond=None)
        resid = oo - a @ coef
        se = math.sqrt(resid @ resid / max(len(tt) - 2, 1) / np.sum((tt - tt.mean()) ** 2))
        return float(coef[0]), se

    w, se = slope(tw, ow)
    half = len(tw) // 2
    return dict(w=w, se=se, t0=float(tw[0]), t1=float(tw[-1]), w1=slope(tw[:half + 1], ow[:half + 1])[0],
                w2=slope(tw[half:], ow[half:])[0], clog=clog, disks=int(ow[-1] - ow[0]))


def fit_beverloo(d, w, fixed_b=None):
    """Least squares of log W = log C + b·log(D − k) (D, k in d0): (C, k, b) and their standard errors.
    With fixed_b, b is held and only C and k are fitted."""
    d, y = np.asarray(d, float), np.log(np.asarray(w, float))
    # start: b = 1.5, the k of the best line of W^(2/3) against D
    slope, icpt = np.polyfit(d, np.asarray(w) ** (2 / 3), 1)
    p = np.array([math.log(max(slope, 1e-9) ** 1.5), -icpt / slope, fixed_b or 1.5])
    free = [0, 1] if fixed_b is not None else [0, 1, 2]
    for _ in range(200):
        x = d - p[1]
        if np.any(x <= 0):
            p[1] = min(d) - 0.5
            x = d - p[1]
        model = p[0] + p[2] * np.log(x)
        r = y - model
        jac = np.vstack([np.ones_like(d), -p[2] / x, np.log(x)]).T[:, free]
        step, *_ = np.linalg.lstsq(jac, r, rcond=None)
        lam = 1.0
        while lam > 1e-6:  # a damped step that keeps D − k > 0 and lowers the residual
            q = p.copy()
            q[free] += lam * step
            if np.all(d - q[1] > 0) and np.sum((y - q[0] - q[2] * np.log(d - q[1])) ** 2) <= r @ r:
                break
            lam /= 2
        p = q
        if np.max(np.abs(lam * step)) < 1e-12:
            break
    x = d - p[1]
    r = y - p[0] - p[2] * np.log(x)
    jac = np.vstack([np.ones_like(d), -p[2] / x, np.log(x)]).T[:, free]
    dof = len(d) - len(free)
    s2 = r @ r / dof if dof > 0 else float("nan")
    cov = s2 * np.linalg.inv(jac.T @ jac)
    se = np.zeros(3)
    se[free] = np.sqrt(np.diag(cov))
    return dict(C=math.exp(p[0]), k=p[1], b=p[2], se_logC=se[0], se_k=se[1], se_b=se[2],
                rms=math.sqrt(r @ r / len(d)), n=len(d))


def study(binary, work, n, mu, seeds, widths, jobs):
    """Every run of (seed, D) as a dict, from one fill and one sweep per seed."""
    rows = []
    for seed in seeds:
        folder = os.path.join(work, f"mu{mu:g}-silo{SILO / D0:g}-n{n}-seed{seed}")
        os.makedirs(folder, exist_ok=True)
        fill = os.path.join(folder, "fill.h5")
        if not os.path.exists(fill):
            with open(os.path.join(folder, "fill.toml"), "w") as f:
                f.write(fill_scene(n, mu, seed))
            run([binary, "run", "fill.toml", "-q"], cwd=folder)
        count, height, ke = fill_height(fill)
        print(f"# seed {seed}: fill of {count} disks, {height / D0:.1f} d0 high, kinetic energy {ke:.3g} J")
        # long enough for the narrowest opening to pass its window at a rate of 1.2·(D − 1)^1.5 disks per T_UNIT
        end = 0.1 * count + count / height * (height - SILO)
        duration = 1.5 * (end / (1.2 * (min(widths) - 1) ** 1.5)) * T_UNIT + 10 * T_UNIT
        every = max(1, int(round(0.25 * T_UNIT / dt_of(binary, folder, count, mu, duration))))
        with open(os.path.join(folder, "discharge.toml"), "w") as f:
            f.write(discharge_scene(count, mu, duration, every))
        values = ",".join(f"[{round(X_LEFT + w * D0, 12)!r},{FLOOR_Y!r}]" for w in widths)
        sweep = os.path.join(folder, "sweep")
        if not os.path.exists(os.path.join(sweep, "summary.csv")) or not done(sweep, len(widths)):
            cmd = [binary, "sweep", os.path.join(folder, "discharge.toml"), "--vary", f"segments[1].from={values}",
                   "-o", sweep, "--jobs", str(jobs), "--keep", "trajectory", "-q", "--resume"]
            print("# " + " ".join(cmd), flush=True)
            run(cmd)
        with open(os.path.join(sweep, "summary.csv")) as f:
            for row, w in zip(csv.DictReader(f), widths):
                t, out = outflow_series(os.path.join(sweep, "runs", row["run"], "trajectory.h5"))
                rate = steady_rate(t, out, count, height)
                rows.append(dict(seed=seed, D=w, mu=mu, n=count, rate=rate, outflow=int(out[-1]),
                                 wall_s=float(row["wall_s"]), warnings=int(row["warnings"]), message=row["message"],
                                 peak_overlap=float(row["peak_overlap"]), t=t, out=out,
                                 clog=None))
                if rate is not None and rate["clog"] is not None:
                    rows[-1]["clog"] = f"{rate['clog']:.3f}"
                elif rate is None and out[-1] < count:
                    last = int(np.nonzero(out < out[-1])[0][-1]) + 1
                    rows[-1]["clog"] = f"{t[last]:.3f}" if t[-1] - t[last] >= 5 * T_UNIT else None
    return rows


def done(sweep, count):
    with open(os.path.join(sweep, "summary.csv")) as f:
        rows = list(csv.DictReader(f))
    return len(rows) == count and all(r["status"] == "ok" for r in rows)


def dt_of(binary, folder, n, mu, duration):
    """The discharge's dt = "auto", from `particles info` of the scene (its `dt` line)."""
    with open(os.path.join(folder, "discharge.toml"), "w") as f:
        f.write(discharge_scene(n, mu, duration, 1000))
    for line in run([binary, "info", os.path.join(folder, "discharge.toml")]).splitlines():
        words = line.split()  # the line "#  dt  1.3e-05 s (auto: ...)" of the time step's section
        if len(words) > 2 and words[0] == "#" and words[1] == "dt":
            return float(words[2])
    sys.exit("particles info printed no dt line")


def report(rows):
    ok = [r for r in rows if r["rate"] is not None]
    print("| μ | D (d0) | seed | W (disks/s) | ± | first half, second half | window (s), disks in it | disks out at the end | clog at (s) | warnings | peak overlap (% r_min) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        q = r["rate"]
        head = f"| {r['mu']:g} | {r['D']:g} | {r['seed']} |"
        tail = f" {r['outflow']} of {r['n']} | {r['clog'] or ''} | {r['warnings']} | {100 * r['peak_overlap'] / RADIUS[0]:.1f} |"
        if q is None:
            print(f"{head} no steady window | | | |{tail}")
            continue
        print(f"{head} {q['w']:.1f} | {q['se']:.1f} | {q['w1']:.1f}, {q['w2']:.1f} | {q['t0']:.3f}–{q['t1']:.3f}, {q['disks']} |{tail}")
    by_d = {}
    for r in ok:
        by_d.setdefault(r["D"], []).append(r["rate"]["w"])
    print("\n| D (d0) | runs | mean W (disks/s) | s.d. over seeds | W·T_UNIT (disks per √(d0/g)) |")
    print("|---|---|---|---|---|")
    for d in sorted(by_d):
        v = np.array(by_d[d])
        print(f"| {d:g} | {len(v)} | {v.mean():.2f} | {v.std(ddof=1) if len(v) > 1 else float('nan'):.2f} | {v.mean() * T_UNIT:.3f} |")
    return ok


def describe(fit, label):
    return (f"{label}: b = {fit['b']:.3f} ± {fit['se_b']:.3f}, k = {fit['k']:.2f} ± {fit['se_k']:.2f}, "
            f"C = {fit['C']:.3g} disks/s per d0^b (C·T_UNIT = {fit['C'] * T_UNIT:.3f}), rms of log W {fit['rms']:.3f}, {fit['n']} runs")


def plot(groups, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), dpi=120)
    for (label, ok, fit, fixed), colour in zip(groups, ["tab:blue", "tab:orange"]):
        d = np.array([r["D"] for r in ok])
        w = np.array([r["rate"]["w"] for r in ok]) * T_UNIT
        clogged = np.array([r["rate"]["clog"] is not None for r in ok])
        dd = np.linspace(min(d) * 0.95, max(d) * 1.05, 100)
        axes[0].loglog(d[~clogged] - fit["k"], w[~clogged], "o", color=colour, label=label)
        if clogged.any():
            axes[0].loglog(d[clogged] - fit["k"], w[clogged], "o", mfc="none", color=colour, label=f"{label}, clogged later")
        axes[0].loglog(dd - fit["k"], fit["C"] * T_UNIT * (dd - fit["k"]) ** fit["b"], "-", color=colour,
                       label=f"b = {fit['b']:.2f} ± {fit['se_b']:.2f}, k = {fit['k']:.2f}")
        axes[1].plot(d, w ** (2 / 3), "o", color=colour, label=label)
        axes[1].plot(dd, (fit["C"] * T_UNIT * np.clip(dd - fit["k"], 0, None) ** fit["b"]) ** (2 / 3), "-", color=colour)
        axes[1].plot(dd, (fixed["C"] * T_UNIT) ** (2 / 3) * np.clip(dd - fixed["k"], 0, None), ":", color=colour,
                     label=f"b held at 3/2: k = {fixed['k']:.2f}")
    axes[0].set_xlabel("D − k·d0 (d0)")
    axes[0].set_ylabel("W (disks per √(d0/g))")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3, which="both")
    axes[1].set_xlabel("opening D (d0)")
    axes[1].set_ylabel("W^(2/3): a line if b = 3/2")
    axes[1].grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"flat-bottomed 2D silo, {SILO / D0:g} d0 wide: discharge rate against the opening", fontsize=10)
    fig.tight_layout()
    fig.savefig(png)
    print(f"# wrote {png}")


def verdict(groups, mu):
    """--test: None when the frictional silo follows Beverloo's law and the frictionless one (when run)
    does not give its k, else the failures. The checks: the rate grows with D; the free fit's b is
    within 1.5 ± 0.15, or within two of its standard errors where those are wider; with b held at 3/2, k lies in [1, 3] d0 (Beverloo's empty annulus of one to three
    grains); at μ = 0 that k is below 1 d0 and the rate falls from the window's first half to its
    second at every width (no Janssen screening: the rate follows the fill's height)."""
    failures = []
    for label, ok, fit, fixed in groups:
        rates = [r["rate"]["w"] for r in sorted(ok, key=lambda r: r["D"])]
        if label == f"μ = {mu:g}":
            if len(ok) != len({r["D"] for r in ok}) or len(ok) < 4:
                failures.append(f"{label}: {len(ok)} steady windows (a clog or a short run)")
            if any(b <= a for a, b in zip(rates, rates[1:])):
                failures.append(f"{label}: the rate does not grow with D: {rates}")
            # The full study resolves b to ±0.04; the ctest's five widths of one seed only to
            # ±0.25–0.65, so there 3/2 must lie within two of the fit's own standard errors.
            tolerance = max(0.15, 2.0 * fit["se_b"])
            if not abs(fit["b"] - 1.5) <= tolerance:
                failures.append(f"{label}: b = {fit['b']:.3f} ± {fit['se_b']:.3f}, outside 1.5 ± {tolerance:.2f}")
            if not 1.0 <= fixed["k"] <= 3.0:
                failures.append(f"{label}: k = {fixed['k']:.2f} d0 with b = 3/2, outside [1, 3]")
        else:
            if not fixed["k"] < 1.0:
                failures.append(f"{label}: k = {fixed['k']:.2f} d0 with b = 3/2, not below 1")
            if not all(r["rate"]["w2"] < r["rate"]["w1"] for r in ok):
                failures.append(f"{label}: the rate does not fall as the fill drains at every width")
    for f in failures:
        print("FAIL: " + f)
    if not failures:
        print("PASS: " + "; ".join(describe(fit, label) for label, ok, fit, fixed in groups))
    return 1 if failures else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("particles", help="the particles binary")
    ap.add_argument("work", help="folder of the fills and sweeps (finished ones are reused)")
    ap.add_argument("--widths", default="5,6,7,8,10,12,14,16", help="openings D in d0")
    ap.add_argument("--seeds", default="1", help="fill seeds, comma separated")
    ap.add_argument("--disks", type=int, default=2600, help="about 62 d0 of fill in the 40 d0 silo")
    ap.add_argument("--silo", type=float, default=40, help="the silo's width in d0 (the opening starts at 0.3 of it)")
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--frictionless", action="store_true", help="also the same study at μ = 0")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--plot", help="PNG of W against D")
    ap.add_argument("--test", action="store_true", help="exit 1 unless b is within 1.5 ± max(0.15, 2 SE) and k tells friction from none")
    ap.add_argument("--fresh", action="store_true", help="remove WORK first (otherwise its finished runs are reused)")
    a = ap.parse_args()
    global SILO, X_LEFT
    SILO = a.silo * D0
    X_LEFT = round(0.3 * a.silo) * D0
    binary = os.path.abspath(a.particles)
    widths = [float(w) for w in a.widths.split(",")]
    seeds = [int(s) for s in a.seeds.split(",")]
    if a.fresh and os.path.isdir(a.work):
        shutil.rmtree(a.work)
    os.makedirs(a.work, exist_ok=True)
    print(f"# silo {SILO / D0:g} d0 wide, floor at {FLOOR_Y / D0:g} d0, opening from x = {X_LEFT / D0:g} d0; "
          f"d0 = {D0} m, diameters {2 * RADIUS[0] / D0:g}–{2 * RADIUS[1] / D0:g} d0, m(d0) = {MASS} kg; "
          f"k_n = {K_N:g} N/m, c_n = {C_N:.4g} N·s/m (e_n = {E_N} for a d0 pair), k_t, c_t auto; "
          f"fill drag {DRAG:.4g} 1/s; T_UNIT = √(d0/g) = {T_UNIT:.5f} s")
    groups = []
    for mu in [a.friction] + ([0.0] if a.frictionless else []):
        # μ = 0 on the first seed only (machine time)
        rows = study(binary, a.work, a.disks, mu, seeds if mu == a.friction else seeds[:1], widths, a.jobs)
        ok = report(rows)
        fit = fit_beverloo([r["D"] for r in ok], [r["rate"]["w"] for r in ok])
        fixed = fit_beverloo([r["D"] for r in ok], [r["rate"]["w"] for r in ok], fixed_b=1.5)
        print(describe(fit, f"μ = {mu:g}, fit"))
        print(describe(fixed, f"μ = {mu:g}, b held at 1.5"))
        flowing = [r for r in ok if r["rate"]["clog"] is None]
        if len(flowing) < len(ok) and len(flowing) > 3:
            print(describe(fit_beverloo([r["D"] for r in flowing], [r["rate"]["w"] for r in flowing]),
                           f"μ = {mu:g}, fit without the runs that clogged"))
        groups.append((f"μ = {mu:g}", ok, fit, fixed))
        with open(os.path.join(a.work, f"fit-mu{mu:g}.json"), "w") as f:
            json.dump(dict(free=fit, b15=fixed), f, indent=1)
    if a.plot:
        plot(groups, a.plot)
    if a.test:
        sys.exit(verdict(groups, a.friction))

if __name__ == "__main__":
    main()
