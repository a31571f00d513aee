#!/usr/bin/python3
"""Oblique impacts of a disk on a flat wall with friction: particles against LAMMPS (issue 13).

The 2D analogue of Chung & Ooi's (2011) DEM benchmark tests 3 and 4 (docs/granular.md): one solid
disk (I = ½ m r²) hits the bottom wall at an incidence angle θ from the normal, no gravity; the
linear (Hooke) spring-dashpot with Cundall-Strack tangential history and Coulomb's cap in both
codes (particles `walls.friction`; LAMMPS `fix wall/gran hooke/history` + `fix nve/sphere disc`).
For each case and angle it writes a scene and a LAMMPS deck (WORK/CASE/θ/), runs both, and reads
the rebound: tangential velocity / normal impact speed (v_t'/v_n) and r·ω'/v_n (ω counterclockwise
positive in both codes; the disk moves towards +x, so friction spins it clockwise, ω < 0).

  oblique_impact.py PARTICLES WORK [--angles 5,15,...] [--cases test3,test4] [--dt-factor F]
                    [--markdown] [--tolerance T]

--tolerance T: exit 1 unless every |difference| ≤ T (the ctest Friction.ObliqueImpactAgainstLammps).
Exit 77 when `lmp` is not installed (ctest's SKIP_RETURN_CODE).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

from lammps_granular_2d import SETUP, granular_fixes

LMP = shutil.which("lmp")

RADIUS = 0.01          # m
MASS = 1.0e-3          # kg (particles: density = m / (π r²))
K_N = 1.0e5            # N/m: 2π/ω0 ≈ 0.63 ms, overlap at 3.9 m/s ≈ 4 % of r
E_N = 0.9              # normal restitution of the linear spring-dashpot (sets c_n below)
K_T = K_N / 3.0        # N/m: particles' "auto"; the tangential mode then has the normal one's period
# c_n from e_n = exp(−ζπ/√(1−ζ²)) with ζ = c_n / (2√(k_n m)), a wall: m_eff = m.
_ZETA = -math.log(E_N) / math.sqrt(math.pi ** 2 + math.log(E_N) ** 2)
C_N = 2.0 * _ZETA * math.sqrt(K_N * MASS)  # N·s/m
C_T = C_N / 3.0                            # particles' "auto"
T_CONTACT = math.pi / (math.sqrt(K_N / MASS) * math.sqrt(1.0 - _ZETA ** 2))  # s
DT = T_CONTACT / 160.0

# Test 3: constant impact speed at every angle; test 4: constant normal speed, the tangential
# speed v_n·tan θ. Chung & Ooi's materials (Hertz-Mindlin, alumina and aluminium alloy) are not
# reproduced: the linear model is speed-free, so the two differ here by μ and the speeds only.
CASES = {
    "test3": dict(friction=0.092, speed=3.9, constant="speed"),
    "test4": dict(friction=0.4, speed=0.2, constant="normal"),
}
ANGLES = [5, 10, 15, 20, 25, 30, 40, 50, 60, 70, 80, 85]


def impact_velocity(case, angle):
    c = CASES[case]
    th = math.radians(angle)
    if c["constant"] == "speed":
        return c["speed"] * math.sin(th), c["speed"] * math.cos(th)
    return c["speed"] * math.tan(th), c["speed"]


def layout(case, angle, dt):
    """Start 20 steps of flight above the wall; run until 1.5 contact times after touching."""
    vt, vn = impact_velocity(case, angle)
    gap = 20.0 * vn * dt
    steps = int(math.ceil((gap / vn + 1.5 * T_CONTACT) / dt))
    x0 = 0.05
    width = x0 + vt * steps * dt + 0.05
    return dict(vt=vt, vn=vn, x0=x0, y0=RADIUS + gap, steps=steps, world=[width, 0.1])


def scene_text(case, angle, dt, traj):
    L = layout(case, angle, dt)
    mu = CASES[case]["friction"]
    density = MASS / (math.pi * RADIUS ** 2)
    return f"""# Oblique impact, {case} analogue, θ = {angle}° (perf/friction_validation/oblique_impact.py)
[world]
size = [{L['world'][0]!r}, {L['world'][1]!r}]

[time]
dt = {dt!r}
steps = {L['steps']}
precision = "float64"

[[particles]]
spawn = "list"
positions = [[{L['x0']!r}, {L['y0']!r}]]
velocities = [[{L['vt']!r}, {-L['vn']!r}]]
radius = {RADIUS!r}
density = {density!r}

[walls]
sides = ["bottom"]
stiffness = {K_N!r}
damping = {C_N!r}
friction = {mu!r}
tangential_stiffness = {K_T!r}
tangential_damping = {C_T!r}

# LAMMPS's velocity Verlet gives its dashpots the half-step velocity: the lagged one here too,
# so that both codes do the same arithmetic (docs/granular.md).
[numerics]
dashpot_velocity = "lagged"

[output]
trajectory = "{traj}"
every = {L['steps']}
"""


def lammps_deck(case, angle, dt):
    """gran/hooke/history's gamma_n, gamma_t are per effective mass (a wall: m_eff = m)."""
    L = layout(case, angle, dt)
    mu = CASES[case]["friction"]
    gn, gt = C_N / MASS, C_T / MASS
    return f"""# Oblique impact, {case} analogue, theta = {angle} deg (perf/friction_validation/oblique_impact.py)
{SETUP}region box block 0 {L['world'][0]!r} 0 {L['world'][1]!r} -0.5 0.5
create_box 1 box
create_atoms 1 single {L['x0']!r} {L['y0']!r} 0.0
# diameter first: it resets the mass from the 3D density; then the mass particles has
set atom 1 diameter {2 * RADIUS!r}
set atom 1 mass {MASS!r}
velocity all set {L['vt']!r} {-L['vn']!r} 0.0
pair_style gran/hooke/history {K_N!r} {K_T!r} {gn!r} {gt!r} {mu!r} 1
pair_coeff * *
neighbor {0.1 * RADIUS!r} bin
{granular_fixes(K_N, K_T, gn, gt, mu)}compute w all property/atom omegaz
compute wsum all reduce sum c_w
variable vx equal vx[1]
variable vy equal vy[1]
timestep {dt!r}
thermo_style custom step v_vx v_vy c_wsum
thermo_modify format float %.17g
thermo {L['steps']}
run {L['steps']}
print "RESULT ${{vx}} ${{vy}} $(c_wsum:%.17g)"
"""


def run_particles(binary, folder, case, angle, dt):
    scene = os.path.join(folder, "impact.toml")
    with open(scene, "w") as f:
        f.write(scene_text(case, angle, dt, "impact.h5"))
    r = subprocess.run([binary, "run", "impact.toml", "--threads", "1"], cwd=folder, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"particles run {scene}: exit {r.returncode}\n{r.stdout}{r.stderr}")
    with h5py.File(os.path.join(folder, "impact.h5"), "r") as h:
        v = h["/particles/all/velocity/value"][-1, 0, :2]
        # ω_{n−1/2} of the committed checkpoint: the step-centred one once the disk is free
        omega = float(h["/checkpoint/current/omega"][0])
    return float(v[0]), float(v[1]), omega


def run_lammps(folder, case, angle, dt):
    deck = os.path.join(folder, "in.impact")
    with open(deck, "w") as f:
        f.write(lammps_deck(case, angle, dt))
    r = subprocess.run([LMP, "-in", "in.impact", "-log", "log.lammps", "-screen", "none"], cwd=folder,
                       capture_output=True, text=True)
    log = open(os.path.join(folder, "log.lammps")).read() if os.path.exists(os.path.join(folder, "log.lammps")) else ""
    for line in log.splitlines():
        if line.startswith("RESULT "):
            vx, vy, w = (float(t) for t in line.split()[1:4])
            return vx, vy, w
    sys.exit(f"lmp -in {deck}: exit {r.returncode}, no RESULT line\n{r.stdout}{r.stderr}{log[-2000:]}")


def rigid_sliding(case, angle):
    """Coulomb's rigid-body answer where the contact slides throughout (v_t > 3μ(1+e)v_n for a
    solid disk): v_t' = v_t − μ(1+e)v_n, r·ω' = −2μ(1+e)v_n. None where it sticks."""
    vt, vn = impact_velocity(case, angle)
    mu = CASES[case]["friction"]
    if vt <= 3.0 * mu * (1.0 + E_N) * vn:
        return None
    return (vt - mu * (1 + E_N) * vn) / vn, -2.0 * mu * (1 + E_N)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("particles")
    ap.add_argument("work")
    ap.add_argument("--angles", default=",".join(str(a) for a in ANGLES))
    ap.add_argument("--cases", default="test3,test4")
    ap.add_argument("--dt-factor", type=float, default=1.0, help="dt = factor × t_c/160")
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--tolerance", type=float)
    a = ap.parse_args()
    if LMP is None:
        print("skipped: lmp (Debian's lammps) is not installed")
        sys.exit(77)
    binary = os.path.abspath(a.particles)
    dt = DT * a.dt_factor
    rows = []
    for case in a.cases.split(","):
        for angle in (float(s) if "." in s else int(s) for s in a.angles.split(",")):
            folder = os.path.join(a.work, case, str(angle))
            os.makedirs(folder, exist_ok=True)
            vn = impact_velocity(case, angle)[1]
            p = run_particles(binary, folder, case, angle, dt)
            l = run_lammps(folder, case, angle, dt)
            pv, lv = p[0] / vn, l[0] / vn
            pw, lw = RADIUS * p[2] / vn, RADIUS * l[2] / vn
            pe, le = p[1] / vn, l[1] / vn
            rows.append((case, angle, pv, lv, pw, lw, pe, le, rigid_sliding(case, angle)))
    print(f"# disk r = {RADIUS} m, m = {MASS} kg, k_n = {K_N:g} N/m, c_n = {C_N:.6g} N·s/m (e_n = {E_N}), "
          f"k_t = {K_T:.6g} N/m, c_t = {C_T:.6g} N·s/m, t_c = {T_CONTACT:.6g} s, dt = {dt:.6g} s")
    head = ["case", "θ (°)", "v_t'/v_n particles", "LAMMPS", "diff", "r·ω'/v_n particles", "LAMMPS", "diff",
            "e_n particles", "LAMMPS", "rigid sliding v_t'/v_n, r·ω'/v_n"]
    if a.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
    else:
        print("\t".join(head))
    worst = 0.0
    for case, angle, pv, lv, pw, lw, pe, le, rigid in rows:
        worst = max(worst, abs(pv - lv), abs(pw - lw), abs(pe - le))
        cells = [case, str(angle), f"{pv:.5f}", f"{lv:.5f}", f"{pv - lv:+.1e}", f"{pw:.5f}", f"{lw:.5f}",
                 f"{pw - lw:+.1e}", f"{pe:.5f}", f"{le:.5f}",
                 "sticks" if rigid is None else f"{rigid[0]:.5f}, {rigid[1]:.5f}"]
        print(("| " + " | ".join(cells) + " |") if a.markdown else "\t".join(cells))
    print(f"# largest |difference|: {worst:.3g}")
    if a.tolerance is not None and worst > a.tolerance:
        print(f"FAIL: a difference exceeds the tolerance {a.tolerance}")
        sys.exit(1)


if __name__ == "__main__":
    main()
