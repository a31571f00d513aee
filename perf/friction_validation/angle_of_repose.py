#!/usr/bin/python3
"""Angle of repose: polydisperse disks poured onto a rough floor (issue 13).

The same pile in particles and in LAMMPS (gran/hooke/history, wall/gran hooke/history,
nve/sphere disc, viscous), then `particles sweep --vary contacts.friction=...` and a plot of the
pile's angle against μ (docs/granular.md). The source (--source): "pour" (default), a column 4
disks wide and 150 high falling through a drag onto the apex, or "block", a block 20 × 30 that
collapses and runs out. Radii are five sizes, 0.8 to 1.2 × r0 (no crystal), all of one mass, so
that LAMMPS's damping per effective mass (c = m_eff·γ) is particles' one absolute c for every
pair (m_eff = m/2) and every wall contact (m_eff = m).

The angle: the free surface is the highest disk top (y + r) in bins of width 2·r0 along x; on
each flank the bins between 15 % and 85 % of the pile's height (away from the rounded top and
the toe) get a least-squares line; the angle is atan |slope|, averaged over the two flanks.

  angle_of_repose.py PARTICLES WORK [--source pour|block] [--seed S] [--compare] [--picture PNG] [--frictionless] [--rolling MU_R] [--sweep 0,0.1,...] [--plot PNG] [--jobs J]
"""
import argparse
import csv
import glob
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

from lammps_granular_2d import SETUP, granular_fixes

R0 = 0.005                          # m
SIZES = [0.8, 0.9, 1.0, 1.1, 1.2]   # × R0
MASS = 1.0e-3                       # kg, every disk
K_N = 1.0e5                         # N/m: overlaps under 3 % of r0 in the fall, 0.05 % at rest
E_N = 0.5                           # restitution of a pair (m_eff = m/2) and of a wall contact
_ZETA = -math.log(E_N) / math.sqrt(math.pi ** 2 + math.log(E_N) ** 2)
GAMMA_N = 2.0 * _ZETA * math.sqrt(K_N / (MASS / 2))   # 1/s: c_n(pair) = (m/2)·γ_n
C_PAIR = MASS / 2 * GAMMA_N
C_WALL = MASS * GAMMA_N
T_CONTACT = math.pi / (math.sqrt(K_N / (MASS / 2)) * math.sqrt(1.0 - _ZETA ** 2))
DT = 3.0e-6                         # s: t_c/76
SPACING = 2.5 * R0
WORLD = [1.6, 2.0]
G = 9.81
LMP = shutil.which("lmp")


SOURCES = {
    # a block 20 wide and 30 high: it collapses and runs out (a dynamic deposit, no drag)
    "block": dict(columns=20, rows=30, drag=0.0, duration=2.0),
    # a pour: a column 4 wide and 150 high falls through a drag of 20 1/s (terminal speed
    # g/20 = 0.49 m/s, reached within 3 cm), so disks land on the apex one row at a time,
    # 160 disks/s, the last at about 3.7 s; the drag also damps the flank's avalanches, so the
    # pile is quasi-static; 8 s leaves 4 s to settle (the angle of the frames from 5 s on is printed)
    "pour": dict(columns=4, rows=150, drag=20.0, duration=8.0),
}
SOURCE = SOURCES["pour"]
SEED = 7  # of the radii and the lattice jitter


def block():
    """Positions and radii of the source, centred in x, its bottom row one spacing above the floor."""
    rng = np.random.default_rng(SEED)
    columns, rows = SOURCE["columns"], SOURCE["rows"]
    x0 = WORLD[0] / 2 - (columns - 1) * SPACING / 2
    disks = []
    for row in range(rows):
        for col in range(columns):
            r = R0 * SIZES[rng.integers(len(SIZES))]
            jx, jy = rng.uniform(-0.04, 0.04, 2) * R0
            disks.append((x0 + col * SPACING + jx, SPACING + row * SPACING + jy, r))
    return disks


def scene_text(friction, wall_friction, traj, rolling=0.0):
    disks = block()
    groups = []
    for s in SIZES:
        r = R0 * s
        pts = [(x, y) for x, y, rr in disks if rr == r]
        if not pts:
            continue
        positions = ", ".join(f"[{x!r}, {y!r}]" for x, y in pts)
        groups.append(f"""[[particles]]
spawn = "list"
radius = {r!r}
density = {MASS / (math.pi * r * r)!r}
positions = [{positions}]
""")
    steps = int(round(SOURCE["duration"] / DT))
    drag_table = f"\n[drag]\ncoefficient = {SOURCE['drag']!r}\n" if SOURCE["drag"] > 0 else ""
    rolling_line = f"rolling_friction = {rolling!r}\n" if rolling > 0 else ""
    return f"""# Angle of repose: a block of {len(disks)} disks collapses on a rough floor (perf/friction_validation/angle_of_repose.py)
[world]
size = [{WORLD[0]!r}, {WORLD[1]!r}]
open = ["left", "right"]

[time]
dt = {DT!r}
steps = {steps}

{chr(10).join(groups)}
[gravity]
acceleration = [0.0, {-G!r}]
{drag_table}
[contacts]
stiffness = {K_N!r}
damping = {C_PAIR!r}
friction = {friction!r}
{rolling_line}
[walls]
sides = ["bottom"]
stiffness = {K_N!r}
damping = {C_WALL!r}
friction = {wall_friction!r}
{rolling_line}

# LAMMPS's velocity Verlet gives its dashpots the half-step velocity: the lagged one here too.
[numerics]
dashpot_velocity = "lagged"

[output]
trajectory = "{traj}"
every = {steps // 8}
"""


def lammps_inputs(folder, friction):
    disks = block()
    with open(os.path.join(folder, "block.data"), "w") as f:
        f.write(f"block of disks (angle_of_repose.py)\n\n{len(disks)} atoms\n1 atom types\n\n"
                f"0 {WORLD[0]!r} xlo xhi\n0 {WORLD[1]!r} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n")
        for i, (x, y, r) in enumerate(disks, 1):
            # read_data's mass is density·4/3·π·r³ (3D, LAMMPS 20220106): pick the density that gives m
            f.write(f"{i} 1 {2 * r!r} {MASS / (4.0 / 3.0 * math.pi * r ** 3)!r} {x!r} {y!r} 0.0\n")
    gn, gt = GAMMA_N, GAMMA_N / 3.0
    kt = K_N / 3.0
    steps = int(round(SOURCE["duration"] / DT))
    # fix viscous: F = −γ·v, so γ = c·m for particles' a = −c·v (one mass); both see v_{n+1/2}
    drag_fix = f"fix drag all viscous {SOURCE['drag'] * MASS!r}\n" if SOURCE["drag"] > 0 else ""
    deck = f"""# Angle of repose, mu = {friction} (perf/friction_validation/angle_of_repose.py)
{SETUP}read_data block.data
pair_style gran/hooke/history {K_N!r} {kt!r} {gn!r} {gt!r} {friction!r} 1
pair_coeff * *
neighbor {0.3 * R0!r} bin
neigh_modify delay 0 every 1 check yes
{granular_fixes(K_N, kt, gn, gt, friction, f"fix grav all gravity {G!r} vector 0 -1 0{chr(10)}{drag_fix}")}compute m all property/atom mass
compute mass all reduce sum c_m
thermo_style custom step atoms ke c_mass
thermo_modify lost ignore norm no
thermo {steps // 10}
timestep {DT!r}
dump frames all custom {steps // 8} frames.dump id x y radius
dump_modify frames sort id
run {steps}
write_dump all custom final.dump id x y radius modify sort id
"""
    with open(os.path.join(folder, "in.repose"), "w") as f:
        f.write(deck)


def pile_angle(x, y, r):
    """(angle in degrees, height of the pile in m) from the final disks."""
    edges = np.arange(x.min() - R0, x.max() + 3 * R0, 2 * R0)
    top = np.full(len(edges) - 1, np.nan)
    which = np.digitize(x, edges) - 1
    for k in range(len(top)):
        sel = which == k
        if sel.any():
            top[k] = np.max(y[sel] + r[sel])
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = ~np.isnan(top)
    centres, top = centres[ok], top[ok]
    peak = int(np.argmax(top))
    h = top[peak]
    angles = []
    for side in (slice(0, peak + 1), slice(peak, len(top))):
        cx, ct = centres[side], top[side]
        sel = (ct > 0.15 * h) & (ct < 0.85 * h)
        if sel.sum() < 3:
            angles.append(0.0)
            continue
        slope = np.polyfit(cx[sel], ct[sel], 1)[0]
        angles.append(math.degrees(math.atan(abs(slope))))
    return float(np.mean(angles)), float(h), angles


def particles_final(traj):
    with h5py.File(traj, "r") as h:
        g = h["/particles/all"]
        p = g["position/value"][-1, :, :2]
        radius = g["radius"][()]
        radius = radius[-1] if radius.ndim == 2 else radius
        ke = float(h["/observables/kinetic_energy/value"][-1])
    keep = ~np.isnan(p[:, 0])
    return p[keep, 0], p[keep, 1], radius[keep], ke


def particles_history(traj, since):
    """(time, angle) of the frames from `since` (s) on: a pile that stands keeps its angle."""
    out = []
    with h5py.File(traj, "r") as h:
        g = h["/particles/all"]
        times = g["position/time"][()]
        radius = g["radius"][()]
        for k, t in enumerate(times):
            # frames fall on whole steps (t = 5.999994 s for 6 s); the run's end may be stored twice
            if t < since - 1e-3 or (out and abs(out[-1][0] - t) < 1e-3):
                continue
            p = g["position/value"][k, :, :2]
            rr = radius[k] if radius.ndim == 2 else radius
            keep = ~np.isnan(p[:, 0])
            out.append((float(t), pile_angle(p[keep, 0], p[keep, 1], rr[keep])[0]))
    return out


def run_particles(binary, folder, friction, wall_friction, rolling=0.0):
    """The final disks, after printing the angle of the frames since 5 s."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "repose.toml"), "w") as f:
        f.write(scene_text(friction, wall_friction, "repose.h5", rolling))
    r = subprocess.run([binary, "run", "repose.toml", "-q"], cwd=folder, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"particles run {folder}/repose.toml: exit {r.returncode}\n{r.stdout}{r.stderr}")
    traj = os.path.join(folder, "repose.h5")
    print("  angle at " + ", ".join(f"{t:.1f} s: {ang:.2f}°" for t, ang in particles_history(traj, 5.0)))
    return particles_final(traj)


def run_lammps(folder, friction):
    os.makedirs(folder, exist_ok=True)
    lammps_inputs(folder, friction)
    r = subprocess.run([LMP, "-in", "in.repose", "-log", "log.lammps", "-screen", "none"], cwd=folder,
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"lmp -in {folder}/in.repose: exit {r.returncode}\n{r.stdout}{r.stderr}")
    history = []
    with open(os.path.join(folder, "frames.dump")) as f:
        lines = f.read().splitlines()
    at = 0
    while at < len(lines):  # ITEM: TIMESTEP, step, ITEM: NUMBER OF ATOMS, n, 5 more lines, n rows
        t, n = int(lines[at + 1]) * DT, int(lines[at + 3])
        if t >= 5.0 - 1e-3:
            rows = np.array([[float(v) for v in line.split()] for line in lines[at + 9:at + 9 + n]])
            history.append((t, pile_angle(rows[:, 1], rows[:, 2], rows[:, 3])[0]))
        at += 9 + n
    print("  angle at " + ", ".join(f"{t:.1f} s: {ang:.2f}°" for t, ang in history))
    rows = np.loadtxt(os.path.join(folder, "final.dump"), skiprows=9)
    return rows[:, 1], rows[:, 2], rows[:, 3]


def picture(work, png):
    """The two μ = 0.5 piles of --compare (from WORK), one above the other, disks to scale."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    x, y, r, _ = particles_final(os.path.join(work, "particles-mu0.5", "repose.h5"))
    rows = np.loadtxt(os.path.join(work, "lammps-mu0.5", "final.dump"), skiprows=9)
    fig, axes = plt.subplots(2, 1, figsize=(7, 3.6), dpi=120, sharex=True)
    for ax, (name, xs, ys, rs) in zip(axes, [("particles", x, y, r), ("LAMMPS", rows[:, 1], rows[:, 2], rows[:, 3])]):
        ax.add_collection(PatchCollection([Circle((a, b), c) for a, b, c in zip(xs, ys, rs)], color="tab:blue"))
        ax.set_aspect("equal")
        ax.set_xlim(xs.min() - 0.02, xs.max() + 0.02)
        ax.set_ylim(0, ys.max() + 0.03)
        ax.set_title(f"{name}, μ = 0.5: {pile_angle(xs, ys, rs)[0]:.2f}°", fontsize=9)
    axes[-1].set_xlabel("x (m)")
    fig.tight_layout()
    fig.savefig(png)
    print(f"# wrote {png}")


def sweep_results(folder):
    """(μ, angle, height / r0, disks left) of each run of a sweep folder, by μ."""
    results = []
    with open(os.path.join(folder, "summary.csv")) as f:
        for row in csv.DictReader(f):
            x, y, rr, ke = particles_final(glob.glob(os.path.join(folder, "runs", row["run"], "*.h5"))[0])
            ang = pile_angle(x, y, rr)
            results.append((float(row["contacts.friction"]), ang[0], ang[1] / R0, len(x)))
    return sorted(results)


def plot(results, png, source):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=120)
    ax.plot([t[0] for t in results], [t[1] for t in results], "o-", label="particles")
    ax.set_xlabel("μ (disk–disk; floor μ = 0.5)")
    ax.set_ylabel("pile angle (°)")
    ax.set_title(f"{SOURCE['columns'] * SOURCE['rows']} disks, {source}, at {SOURCE['duration']:g} s", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png)
    print(f"# wrote {png}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("particles")
    ap.add_argument("work")
    ap.add_argument("--compare", action="store_true", help="μ = 0.5 in both codes")
    ap.add_argument("--frictionless", action="store_true", help="μ = 0 (disks and floor) in particles")
    ap.add_argument("--rolling", type=float, help="μ = 0.5 and this rolling_friction μ_r (disks and floor) in particles")
    ap.add_argument("--sweep", help="μ values for particles sweep --vary contacts.friction=...")
    ap.add_argument("--plot", help="PNG of angle against μ (with --sweep)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--picture", help="PNG of the two μ = 0.5 piles of --compare (in WORK; run before or now)")
    ap.add_argument("--source", choices=sorted(SOURCES), default="pour")
    ap.add_argument("--seed", type=int, default=7, help="of the radii and the lattice jitter")
    a = ap.parse_args()
    global SOURCE, SEED
    SOURCE = SOURCES[a.source]
    SEED = a.seed
    binary = os.path.abspath(a.particles)
    os.makedirs(a.work, exist_ok=True)
    print(f"# {SOURCE['columns'] * SOURCE['rows']} disks, r = {SIZES[0]}..{SIZES[-1]} × {R0} m, m = {MASS} kg, k_n = {K_N:g} N/m, "
          f"k_t = k_n/3, γ_n = {GAMMA_N:.6g} 1/s (c_pair = {C_PAIR:.6g}, c_wall = {C_WALL:.6g} N·s/m, e_n = {E_N}), "
          f"γ_t = γ_n/3, t_c = {T_CONTACT:.3g} s, dt = {DT} s, {SOURCE['duration']} s, source {a.source} {SOURCE}, seed {SEED}")
    if a.compare:
        for mu in (0.5,):
            x, y, r, ke = run_particles(binary, os.path.join(a.work, f"particles-mu{mu}"), mu, mu)
            pa = pile_angle(x, y, r)
            print(f"particles μ = {mu}: angle {pa[0]:.2f}° (flanks {pa[2][0]:.2f}°, {pa[2][1]:.2f}°), "
                  f"height {pa[1] / R0:.2f} r0, {len(x)} disks, kinetic energy at the end {ke:.3g} J")
            if LMP is None:
                print("LAMMPS: lmp is not installed")
            else:
                lx, ly, lr = run_lammps(os.path.join(a.work, f"lammps-mu{mu}"), mu)
                la = pile_angle(lx, ly, lr)
                print(f"LAMMPS    μ = {mu}: angle {la[0]:.2f}° (flanks {la[2][0]:.2f}°, {la[2][1]:.2f}°), "
                      f"height {la[1] / R0:.2f} r0, {len(lx)} disks; difference {pa[0] - la[0]:+.2f}°")
    if a.picture:
        picture(a.work, a.picture)
    if a.frictionless:
        x, y, r, ke = run_particles(binary, os.path.join(a.work, "particles-mu0"), 0.0, 0.0)
        pa = pile_angle(x, y, r)
        print(f"particles μ = 0 (floor too): angle {pa[0]:.2f}°, height {pa[1] / R0:.2f} r0, "
              f"{len(x)} of {SOURCE['columns'] * SOURCE['rows']} disks left in the world")
    if a.rolling:
        x, y, r, ke = run_particles(binary, os.path.join(a.work, f"particles-mu0.5-roll{a.rolling}"), 0.5, 0.5, a.rolling)
        pa = pile_angle(x, y, r)
        print(f"particles μ = 0.5, μ_r = {a.rolling}: angle {pa[0]:.2f}° (flanks {pa[2][0]:.2f}°, {pa[2][1]:.2f}°), "
              f"height {pa[1] / R0:.2f} r0, {len(x)} disks, kinetic energy at the end {ke:.3g} J")
    if a.sweep:
        folder = os.path.join(a.work, "sweep")
        with open(os.path.join(a.work, "repose.toml"), "w") as f:
            f.write(scene_text(0.5, 0.5, "repose.h5"))
        cmd = [binary, "sweep", os.path.join(a.work, "repose.toml"), "--vary", f"contacts.friction={a.sweep}",
               "-o", folder, "--jobs", str(a.jobs), "--keep", "trajectory", "-q"]
        print("# " + " ".join(cmd))
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"particles sweep: exit {r.returncode}\n{r.stdout}{r.stderr}")
        results = sweep_results(folder)
        print("| μ (contacts; floor 0.5) | angle (°) | height (r0) | disks left |")
        print("|---|---|---|---|")
        for mu, ang, h, n in results:
            print(f"| {mu:g} | {ang:.2f} | {h:.1f} | {n} |")
        if a.plot:
            plot(results, a.plot, a.source)


if __name__ == "__main__":
    main()
