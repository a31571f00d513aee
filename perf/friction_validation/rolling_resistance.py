#!/usr/bin/python3
"""Rolling resistance: one disk on a floor, particles against LAMMPS and the analytic values (issue 13).

A solid disk (r = 1 m, m = π kg) on the bottom wall (k_n = 1e5 N/m, normal damping ratio 0.5,
μ = 0.5) with rolling resistance μ_r = 0.1 and particles' "auto" k_r = 2.25·μ_r²·k_n, c_r =
c_n·√(k_r/(2 k_n)) given to LAMMPS (`fix wall/gran granular hooke … tangential linear_history …
rolling sds k_r c_r μ_r damping mass_velocity`, `fix nve/sphere disc`), under gravity tilted by θ:

  floor   θ = 0, thrown at 2 m/s: once rolling, a = −⅔·μ_r·g
  rest    tan θ = 0.05 < μ_r: at rest (the speed after 2 s)
  rolls   tan θ = 0.15 > μ_r: a = ⅔·g·(sin θ − μ_r cos θ)

Both codes run the same dt (particles' "auto" for this scene, times F) and report v_x at 0.5 s and 1.5 s.

  rolling_resistance.py PARTICLES WORK [--dt-factor F] [--tolerance T]

--tolerance T: exit 1 unless each code's a, and v_x at 1.5 s on the inclines, differ by at most T
(absolute, SI) from the other's, and particles' a from the analytic value by T + 1e-4 of it (the
ctest FrictionValidation.RollingResistanceAgainstLammps). Exit 77 when `lmp` is not installed.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys

import h5py

from lammps_granular_2d import SETUP

LMP = shutil.which("lmp")
G, K, M, MU, MU_R = 9.81, 1.0e5, math.pi, 0.5, 0.1
C = 2.0 * 0.5 * math.sqrt(K * M)
K_R = 2.25 * MU_R ** 2 * K
C_R = C * math.sqrt(K_R / (2.0 * K))
CASES = {"floor": (0.0, 2.0), "rest": (math.atan(0.05), 0.0), "rolls": (math.atan(0.15), 0.0)}


def expected(name, theta):
    if name == "floor":
        return -2.0 / 3.0 * MU_R * G
    if name == "rest":
        return 0.0
    return 2.0 / 3.0 * G * (math.sin(theta) - MU_R * math.cos(theta))


def scene(theta, v0, steps, every, dt='"auto"'):
    y0 = 1.0 - M * G * math.cos(theta) / K
    return f"""[world]
size = [400.0, 50.0]
[time]
dt = {dt}
precision = "float64"
steps = {steps}
[[particles]]
spawn = "list"
positions = [[20.0, {y0!r}]]
velocities = [[{v0!r}, 0.0]]
radius = 1.0
density = 1.0
[gravity]
acceleration = [{G * math.sin(theta)!r}, {-G * math.cos(theta)!r}]
[walls]
sides = ["bottom"]
stiffness = {K!r}
damping = {C!r}
friction = {MU!r}
rolling_friction = {MU_R!r}
# LAMMPS's velocity Verlet gives its dashpots the half-step velocity: the lagged one here too.
[numerics]
dashpot_velocity = "lagged"
[output]
trajectory = "disk.h5"
every = {every}
"""


def lammps_deck(theta, v0, dt, steps, every):
    y0 = 1.0 - M * G * math.cos(theta) / K
    return f"""{SETUP}region box block 0 400 0 50 -0.5 0.5
create_box 1 box
create_atoms 1 single 20.0 {y0!r} 0.0
set atom 1 diameter 2.0
set atom 1 mass {M!r}
velocity all set {v0!r} 0.0 0.0
pair_style zero 1.0
pair_coeff * *
timestep {dt!r}
fix move all nve/sphere disc
fix grav all gravity {G!r} vector {math.sin(theta)!r} {-math.cos(theta)!r} 0.0
fix floor all wall/gran granular hooke {K!r} {C / M!r} tangential linear_history {K / 3!r} {1 / 3!r} {MU!r} rolling sds {K_R!r} {C_R!r} {MU_R!r} damping mass_velocity yplane 0.0 NULL
fix flat all enforce2d
variable vx equal vx[1]
thermo_style custom step time v_vx
thermo_modify format float %.15g
thermo {every}
run {steps}
"""


def particles_dt(binary, folder, theta, v0):
    with open(os.path.join(folder, "disk.toml"), "w") as f:
        f.write(scene(theta, v0, 1, 1))
    r = subprocess.run([binary, "info", "disk.toml"], cwd=folder, capture_output=True, text=True)
    return float(re.search(r"#  dt\s+(\S+) s", r.stdout).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("particles")
    ap.add_argument("work")
    ap.add_argument("--dt-factor", type=float, default=1.0, help="both codes' dt = particles' auto dt × F")
    ap.add_argument("--tolerance", type=float)
    a = ap.parse_args()
    if a.tolerance is not None and LMP is None:
        print("lmp is not installed: nothing to compare")
        sys.exit(77)
    worst = 0.0
    binary, work = os.path.abspath(a.particles), a.work
    print("| case | expected a (m/s²) | particles a | LAMMPS a | particles v(0.5 s), v(1.5 s) | LAMMPS v(0.5 s), v(1.5 s) |")
    print("|---|---|---|---|---|---|")
    for name, (theta, v0) in CASES.items():
        folder = os.path.join(work, name)
        os.makedirs(folder, exist_ok=True)
        dt = particles_dt(binary, folder, theta, v0) * a.dt_factor
        every = round(0.5 / dt)
        steps = 3 * every
        with open(os.path.join(folder, "disk.toml"), "w") as f:
            f.write(scene(theta, v0, steps, every, repr(dt)))
        r = subprocess.run([binary, "run", "disk.toml", "-q", "--threads", "1"], cwd=folder, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"particles: exit {r.returncode}\n{r.stdout}{r.stderr}")
        with h5py.File(os.path.join(folder, "disk.h5"), "r") as f:
            v = f["/particles/all/velocity/value"][:, 0, 0]
            t = f["/particles/all/velocity/time"][:]
        p = (v[1], v[3], (v[3] - v[1]) / (t[3] - t[1]))
        row = f"| {name} | {expected(name, theta):.6g} | {p[2]:.9g} | "
        if LMP is None:
            row += "(lmp not installed) | "
            lv = None
        else:
            with open(os.path.join(folder, "in.disk"), "w") as f:
                f.write(lammps_deck(theta, v0, dt, steps, every))
            out = subprocess.run([LMP, "-in", "in.disk", "-log", "none"], cwd=folder, capture_output=True, text=True).stdout
            rows = [line.split() for line in out.splitlines() if re.match(r"^\s*\d+\s+\S+\s+\S+\s*$", line)]
            lv = [(float(a[1]), float(a[2])) for a in rows]
            la = (lv[3][1] - lv[1][1]) / (lv[3][0] - lv[1][0])
            row += f"{la:.9g} | "
            if name != "rest":
                worst = max(worst, abs(p[2] - la), abs(p[2] - expected(name, theta)) - 1e-4 * abs(expected(name, theta)))
            if name != "floor":
                worst = max(worst, abs(p[1] - lv[3][1]))
        row += f"{p[0]:.9g}, {p[1]:.9g} | " + (f"{lv[1][1]:.9g}, {lv[3][1]:.9g} |" if lv else "|")
        print(row)
    print(f"largest difference beyond the allowance: {worst:.3g}")
    if a.tolerance is not None and worst > a.tolerance:
        print(f"FAIL: a difference exceeds the tolerance {a.tolerance}")
        sys.exit(1)


if __name__ == "__main__":
    main()
