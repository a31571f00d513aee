#!/usr/bin/python3
"""The files of `particles export` opened by the programs users open them with (docs/interop.md).

interop_test.py BINARY WORKDIR CASE, run by ctest (tests/CMakeLists.txt), one CASE per test:
  run          the trajectories the others read: tests/interop/small.toml, float64, and float32
               with deflate and output.xdmf = true (WORKDIR/traj.h5, WORKDIR/traj32.h5 + .xmf)
  gsd          python3-gsd reads the GSD export: frames, positions, velocities, diameters, masses, box;
               spawn = "file" reads it back (round trip)
  xdmf         ParaView's XDMF reader (pvpython) reads the sidecar: point count, coordinates of the
               first and last frames, radius (2d layout float64, float32 + deflate; 3d layout)
  lammps-data  LAMMPS (lmp) reads the data file, runs 0 steps, writes it back: count, box, positions,
               velocities, total mass
  lammps-dump  LAMMPS reads the last frame of the dump into the data file's atoms (read_dump)
  mdanalysis   MDAnalysis opens the 3d layout (output.h5md_layout = "3d", topology: our GSD export):
               frame count, positions of a frame, the box, times, velocities
  layout-3d    the 3d layout holds the 2d one's values with z = 0; our own readers read it:
               `render --from` (the same PNG), `--resume` (the same frames), `spawn = "file"`;
               a 3D file with a non-zero z is refused
  bad-input    a 4D file, a file without positions, an unknown format, an unwritable output: the exit
               status, a message naming the problem, and no output file
Exit 77 (skipped) when the client program is not installed.
"""
import importlib
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

BINARY, WORK, CASE = sys.argv[1], sys.argv[2], sys.argv[3]
SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "small.toml")
TRAJ = os.path.join(WORK, "traj.h5")
TRAJ32 = os.path.join(WORK, "traj32.h5")
TRAJ3D = os.path.join(WORK, "traj3d.h5")


def skip(why):
    print(f"skipped: {why}")
    sys.exit(77)


def particles(*args, expect=0):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True)
    assert expect is None or r.returncode == expect, f"particles {' '.join(args)}: exit {r.returncode}, expected {expect}\n{r.stdout}{r.stderr}"
    return r


def stored(path):
    """Every frame of a trajectory, as h5py reads it: the reference the clients must match."""
    with h5py.File(path, "r") as f:
        g = f["/particles/all"]
        frames = int(g.attrs["frames"])
        return dict(frames=frames, position=g["position/value"][:frames, :, :2].astype(float),
                    velocity=g["velocity/value"][:frames, :, :2].astype(float), step=g["position/step"][:frames],
                    time=g["position/time"][:frames], radius=g["radius"][()], mass=g["mass"][()],
                    edges=f["/parameters/box"][()], kinetic=f["/observables/kinetic_energy/value"][:frames])


def case_run():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    particles("run", SCENE, "-o", TRAJ, "-q")
    # output.xdmf = true: `run` writes traj32.xmf itself (the xdmf case reads it).
    particles("run", SCENE, "-o", TRAJ32, "-q", "--set", "output.precision=float32", "--set", "output.compression=deflate",
              "--set", "output.xdmf=true")
    particles("run", SCENE, "-o", TRAJ3D, "-q", "--set", "output.h5md_layout=3d")
    assert stored(TRAJ)["frames"] == 4
    assert not os.path.exists(TRAJ[:-3] + ".xmf") and os.path.exists(TRAJ32[:-3] + ".xmf")


def client(module, package):
    """The Python module of a client program, or skip the case when its Debian package is missing."""
    try:
        return importlib.import_module(module)
    except ImportError:
        skip(f"{package} is not installed")


def case_gsd():
    gsd_hoomd = client("gsd.hoomd", "python3-gsd")
    out = os.path.join(WORK, "traj.gsd")
    particles("export", TRAJ, "--to", "gsd", "-o", out)
    ref = stored(TRAJ)
    centre = ref["edges"] / 2.0
    with gsd_hoomd.open(out, "rb") as t:
        assert len(t) == ref["frames"], (len(t), ref["frames"])
        for k, s in enumerate(t):
            assert s.configuration.step == ref["step"][k]
            assert s.configuration.dimensions == 2
            assert np.array_equal(s.configuration.box, np.float32([*ref["edges"], 0, 0, 0, 0]))
            # GSD is float32, HOOMD's box centred: (x - W/2) rounded to nearest float32, exactly.
            assert np.array_equal(s.particles.position[:, :2], (ref["position"][k] - centre).astype(np.float32))
            assert np.array_equal(s.particles.position[:, 2], np.zeros(len(ref["radius"]), np.float32))
            assert np.array_equal(s.particles.velocity[:, :2], ref["velocity"][k].astype(np.float32))
            assert np.array_equal(s.particles.diameter, (2 * ref["radius"]).astype(np.float32))
            assert np.array_equal(s.particles.mass, ref["mass"].astype(np.float32))
            assert s.log["observables/kinetic_energy"][0] == ref["kinetic"][k]
    print(f"gsd: {len(ref['radius'])} particles x {ref['frames']} frames equal the H5MD's (float32)")

    # Round trip: spawn = "file" from the GSD (scripts/import-gsd) gives its last frame back,
    # shifted back by half the box: float32(x - W/2) + W/2, radius float32(2 r) / 2.
    scene = os.path.join(WORK, "from_gsd.toml")
    spawn_scene(scene, out)
    spawned = os.path.join(WORK, "from_gsd.h5")
    particles("run", scene, "-o", spawned, "-q")
    first = stored(spawned)
    last = ref["frames"] - 1
    assert np.array_equal(first["position"][0], (ref["position"][last] - centre).astype(np.float32).astype(float) + centre)
    assert np.array_equal(first["radius"], (2 * ref["radius"]).astype(np.float32).astype(float) / 2)
    # small.toml runs in float32: the engine keeps 1/m as a float32, one more rounding of the mass.
    assert np.allclose(first["mass"], ref["mass"].astype(np.float32), rtol=2 * 2.0**-23, atol=0)
    # A 3D GSD frame is refused (exit 2, naming the file), and no trajectory is written.
    tilted = os.path.join(WORK, "tilted.gsd")
    frame = gsd_hoomd.Snapshot()
    frame.configuration.dimensions, frame.configuration.box = 3, [40, 30, 10, 0, 0, 0]
    frame.particles.N, frame.particles.types = 2, ["A"]
    frame.particles.position = np.float32([[0, 0, 0], [1, 1, 2]])
    with gsd_hoomd.open(tilted, "wb") as t:
        t.append(frame)
    spawn_scene(scene, tilted, frames=False)
    never = os.path.join(WORK, "never_gsd.h5")
    r = particles("run", scene, "-o", never, expect=2)
    assert "particle 1 has z = 2.0" in r.stderr and tilted in r.stderr, r.stderr
    assert not os.path.exists(never)
    print("gsd: spawn = \"file\" from the GSD gives its last frame back; a 3D frame is refused")


def pvpython():
    path = shutil.which("pvpython") or ("/usr/bin/pvpython" if os.path.exists("/usr/bin/pvpython") else None)
    if path is None:
        skip("pvpython (Debian's paraview) is not installed")
    return path


XDMF_READ = r"""
import sys
import numpy as np
import paraview.simple as pv
from paraview import servermanager
from paraview.vtk.util.numpy_support import vtk_to_numpy
# Pairs XMF OUT.npz: one pvpython for every file (its start is most of the case's time).
for path, out in zip(sys.argv[1::2], sys.argv[2::2]):
    reader = pv.XDMFReader(FileNames=[path])
    times = list(reader.TimestepValues)
    result = {"times": np.array(times)}
    for label, t in (("first", times[0]), ("last", times[-1])):
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        while data.IsA("vtkMultiBlockDataSet"):
            data = data.GetBlock(0)
        result[label + "_points"] = vtk_to_numpy(data.GetPoints().GetData())
        result[label + "_radius"] = vtk_to_numpy(data.GetPointData().GetArray("radius"))
        result[label + "_velocity"] = vtk_to_numpy(data.GetPointData().GetArray("velocity"))
    np.savez(out, **result)
    pv.Delete(reader)
"""


def case_xdmf():
    exe = pvpython()
    script = os.path.join(WORK, "read_xdmf.py")
    with open(script, "w") as f:
        f.write(XDMF_READ)
    trajectories = (TRAJ, TRAJ32, TRAJ3D)
    pairs = []
    for traj in trajectories:
        xmf = traj[:-3] + ".xmf"
        if traj != TRAJ32:
            particles("export", traj, "--to", "xdmf")
        else:  # written by `run` (output.xdmf = true): the same text as the export's
            again = os.path.join(WORK, "again.xmf")
            particles("export", traj, "--to", "xdmf", "-o", again)
            assert open(again).read() == open(xmf).read()
        pairs += [xmf, os.path.join(WORK, f"xdmf_{os.path.basename(traj)}.npz")]
    # ParaView 5.11's XDMF 2 reader ("XDMF Reader"); its Xdmf3 readers crash (SIGSEGV) on any
    # HyperSlab data item, ours or h5py's (docs/interop.md).
    r = subprocess.run([exe, "--force-offscreen-rendering", script, *pairs], capture_output=True, text=True)
    assert r.returncode == 0, f"pvpython XDMFReader: exit {r.returncode}\n{r.stdout}{r.stderr}"
    for traj, xmf, out in zip(trajectories, pairs[0::2], pairs[1::2]):
        ref = stored(traj)
        got = np.load(out)
        assert np.array_equal(got["times"], ref["time"]), (got["times"], ref["time"])
        for label, k in (("first", 0), ("last", ref["frames"] - 1)):
            points = got[label + "_points"]
            assert points.shape == (len(ref["radius"]), 3), points.shape
            assert not points[:, 2].any()
            assert np.array_equal(points[:, :2].astype(float), ref["position"][k]), f"{xmf} {label} positions"
            assert np.array_equal(got[label + "_radius"].astype(float), ref["radius"])
            assert np.array_equal(got[label + "_velocity"][:, :2].astype(float), ref["velocity"][k])
        print(f"xdmf: XDMFReader reads {xmf}: {len(ref['radius'])} points, frames 0 and {ref['frames'] - 1} equal")


def lmp():
    for name in ("lmp", "lmp_serial", "lmp_stable"):
        if shutil.which(name):
            return shutil.which(name)
    skip("LAMMPS (Debian's lammps, lmp) is not installed")


def run_lammps(commands):
    path = os.path.join(WORK, f"in.{CASE}")  # cases run in parallel under ctest -j
    with open(path, "w") as f:
        f.write(commands)
    r = subprocess.run([lmp(), "-in", path, "-log", "none"], capture_output=True, text=True, cwd=WORK)
    assert r.returncode == 0 and "ERROR" not in r.stdout, f"lmp: exit {r.returncode}\n{r.stdout}{r.stderr}"
    return r


def read_data_section(path, section):
    """Rows of a section of a LAMMPS data file, by atom id."""
    lines = open(path).read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.split("#")[0].strip() == section) + 2
    rows = {}
    for line in lines[start:]:
        if not line.strip():
            break
        v = line.split()
        rows[int(v[0])] = [float(x) for x in v[1:]]
    return rows


def case_lammps_data():
    data = os.path.join(WORK, "traj.data")
    particles("export", TRAJ, "--to", "lammps-data", "-o", data)
    ref = stored(TRAJ)
    run_lammps(f"""units si
dimension 2
boundary f f p
atom_style sphere
read_data {data}
variable n equal count(all)
variable m equal mass(all)
print "COUNT ${{n}} MASS $(v_m:%.17g)" file counts.txt
run 0
write_data written.data
""")
    count, _, mass = open(os.path.join(WORK, "counts.txt")).read().split()[1:4]
    n = len(ref["radius"])
    assert int(count) == n, (count, n)
    assert abs(float(mass) - ref["mass"].sum()) <= 1e-12 * ref["mass"].sum(), (mass, ref["mass"].sum())
    written = os.path.join(WORK, "written.data")
    bounds = {" ".join(v[2:]): [float(v[0]), float(v[1])] for v in (l.split() for l in open(written)) if v[-1:] in (["xhi"], ["yhi"])}
    assert bounds == {"xlo xhi": [0.0, ref["edges"][0]], "ylo yhi": [0.0, ref["edges"][1]]}, bounds
    atoms = read_data_section(written, "Atoms")          # id type diameter density x y z ix iy iz
    velocities = read_data_section(written, "Velocities")  # id vx vy vz wx wy wz
    last = ref["frames"] - 1
    for i in range(n):
        a = atoms[i + 1]
        assert a[1] == 2 * ref["radius"][i], (i, a)
        assert [a[3], a[4], a[5]] == [ref["position"][last][i][0], ref["position"][last][i][1], 0.0], (i, a)
        assert velocities[i + 1][:2] == list(ref["velocity"][last][i]), (i, velocities[i + 1])
    print(f"lammps-data: lmp reads {n} atoms, mass {mass}, positions and velocities of frame {last} equal")

    # The file LAMMPS wrote spawns the same disks here (spawn = "file", by the .data extension).
    scene = os.path.join(WORK, "from_lammps.toml")
    spawn_scene(scene, written)
    spawned = os.path.join(WORK, "from_lammps.h5")
    particles("run", scene, "-o", spawned, "-q")
    first = stored(spawned)
    assert np.array_equal(first["position"][0], ref["position"][last])
    assert np.array_equal(first["radius"], ref["radius"])
    # LAMMPS stores the density m / (4/3 pi r^3) and we multiply back: equal to rounding.
    assert np.allclose(first["mass"], ref["mass"], rtol=1e-14, atol=0)
    print(f"lammps-data: LAMMPS's write_data spawns the same {n} disks")

    # A broken row is refused naming the file and the line, exit 2, no trajectory.
    broken = os.path.join(WORK, "broken.data")
    lines = open(written).read().splitlines()
    row = next(i for i, l in enumerate(lines) if l.startswith("1 1 ")) + 1
    lines[row - 1] = "1 1 oops 1.0 2.0 3.0 0"
    open(broken, "w").write("\n".join(lines) + "\n")
    spawn_scene(scene, broken, frames=False)
    never = os.path.join(WORK, "never_lammps.h5")
    r = particles("run", scene, "-o", never, expect=2)
    assert f"{broken}:{row}: 'oops' is not a number (diameter)" in r.stderr, r.stderr
    assert not os.path.exists(never)


def case_lammps_dump():
    data = os.path.join(WORK, "first.data")
    dump = os.path.join(WORK, "traj.dump")
    particles("export", TRAJ, "--to", "lammps-data", "--frame", "0", "-o", data)
    particles("export", TRAJ, "--to", "lammps-dump", "-o", dump)
    ref = stored(TRAJ)
    last = ref["frames"] - 1
    run_lammps(f"""units si
dimension 2
boundary f f p
atom_style sphere
read_data {data}
read_dump {dump} {ref["step"][last]} x y vx vy box no
write_data dumped.data
""")
    atoms = read_data_section(os.path.join(WORK, "dumped.data"), "Atoms")
    velocities = read_data_section(os.path.join(WORK, "dumped.data"), "Velocities")
    for i in range(len(ref["radius"])):
        assert atoms[i + 1][3:5] == list(ref["position"][last][i]), (i, atoms[i + 1])
        assert velocities[i + 1][:2] == list(ref["velocity"][last][i]), (i, velocities[i + 1])
    print(f"lammps-dump: lmp read_dump takes step {ref['step'][last]}: positions and velocities equal")


def spawn_scene(path, source, group="", frames=True):
    """A one-step scene whose one group spawns from `source` (every step a frame when `frames`)."""
    with open(path, "w") as f:
        f.write(f'[world]\nsize = [40.0, 30.0]\n\n[time]\ndt = 1e-4\nsteps = 1\n\n'
                f'[[particles]]\nspawn = "file"\nfile = "{source}"\n{group}' + ("\n[output]\nevery = 1\n" if frames else ""))


def stored_3d(path):
    with h5py.File(path, "r") as f:
        g = f["/particles/all"]
        return dict(position=g["position/value"][()], velocity=g["velocity/value"][()], time=g["position/time"][()],
                    edges=g["box/edges/value"][()], edge_steps=g["box/edges/step"][()], step=g["position/step"][()],
                    dimension=g["box"].attrs["dimension"])


def case_mdanalysis():
    mda = client("MDAnalysis", "python3-mdanalysis")
    topology = os.path.join(WORK, "traj3d.gsd")
    particles("export", TRAJ3D, "--to", "gsd", "-o", topology)
    ref = stored(TRAJ)  # the same run in the 2d layout
    # MDAnalysis 2.4 knows no "m" as a length unit: lengths are unitless, convert_units=False.
    u = mda.Universe(topology, TRAJ3D, format="H5MD", convert_units=False)
    assert len(u.trajectory) == ref["frames"], (len(u.trajectory), ref["frames"])
    assert len(u.atoms) == len(ref["radius"])
    for k in (0, ref["frames"] - 1):
        ts = u.trajectory[k]
        # MDAnalysis keeps float32 coordinates: ours rounded to nearest float32.
        assert np.array_equal(ts.positions[:, :2], ref["position"][k].astype(np.float32)), k
        assert np.array_equal(ts.positions[:, 2], np.zeros(len(ref["radius"]), np.float32))
        assert np.array_equal(ts.velocities[:, :2], ref["velocity"][k].astype(np.float32)), k
        assert ts.time == ref["time"][k] and ts.data["step"] == ref["step"][k]
        assert np.allclose(ts.dimensions[:2], ref["edges"]) and ts.dimensions[2] == 2 * ref["radius"].max()
        assert np.array_equal(ts.dimensions[3:], [90, 90, 90])
        assert ts.data["kinetic_energy"] == ref["kinetic"][k]
    print(f"mdanalysis: Universe(gsd, h5md): {len(u.trajectory)} frames, positions, box, times equal")


def case_layout_3d():
    flat, deep = stored(TRAJ), stored_3d(TRAJ3D)
    n = len(flat["radius"])
    assert deep["dimension"] == 3 and deep["position"].shape == (flat["frames"], n, 3)
    assert np.array_equal(deep["position"][..., :2], flat["position"]) and not deep["position"][..., 2].any()
    assert np.array_equal(deep["velocity"][..., :2], flat["velocity"]) and not deep["velocity"][..., 2].any()
    assert np.array_equal(deep["edges"][0], np.diag([*flat["edges"], 2 * flat["radius"].max()]))
    assert np.array_equal(deep["edge_steps"], flat["step"])

    # --resume continues a 3d file bit for bit, edges included.
    resumed = os.path.join(WORK, "resumed3d.h5")
    particles("run", SCENE, "-o", resumed, "-q", "--steps", "400", "--set", "output.h5md_layout=3d")
    particles("run", "--resume", resumed, "--steps", "600", "-q")
    again = stored_3d(resumed)
    for key in ("position", "velocity", "time", "edges", "edge_steps"):
        assert np.array_equal(again[key], deep[key]), key
    check = os.path.join(os.path.dirname(SCENE), "..", "..", "scripts", "check_h5md.py")
    for path in (TRAJ3D, resumed):
        r = subprocess.run(["/usr/bin/python3", check, path], capture_output=True, text=True)
        assert r.returncode == 0 and r.stdout == "", f"check_h5md.py {path}: {r.stdout}{r.stderr}"

    # spawn = "file" from a 3d file: the disks of its last frame.
    scene = os.path.join(WORK, "spawn3d.toml")
    spawn_scene(scene, TRAJ3D)
    spawned = os.path.join(WORK, "spawned3d.h5")
    particles("run", scene, "-o", spawned, "-q")
    first = stored(spawned)
    assert np.array_equal(first["position"][0], flat["position"][-1])
    assert np.array_equal(first["radius"], flat["radius"]) and np.array_equal(first["mass"], flat["mass"])

    # render --from draws the 3d file as the 2d one, pixel for pixel.
    if particles("render", "--help", expect=None).returncode == 0:
        stills = [os.path.join(WORK, f"still_{name}.png") for name in ("2d", "3d")]
        for traj, png in zip((TRAJ, TRAJ3D), stills):
            particles("render", "--from", traj, "--still", png, "--width", "160", "--height", "120")
        assert open(stills[0], "rb").read() == open(stills[1], "rb").read()

    # A 3D file whose z is not 0 is refused, naming the row.
    tilted = os.path.join(WORK, "tilted.h5")
    with h5py.File(tilted, "w") as f:
        g = f.create_group("/particles/all")
        p = np.zeros((1, 3, 3))
        p[0, 2] = [1.0, 1.0, 0.5]
        g["position/value"], g["position/step"], g["position/time"] = p, [0], [0.0]
        g["radius"], g["box/edges"] = np.full(3, 0.5), [40.0, 30.0]
    spawn_scene(scene, tilted, group="radius = 0.5\ndensity = 1.0\n", frames=False)
    r = particles("run", scene, "-o", os.path.join(WORK, "never.h5"), expect=2)
    assert "is 3D: row 2 has z = 0.5" in r.stderr, r.stderr
    assert not os.path.exists(os.path.join(WORK, "never.h5"))
    r = particles("render", "--from", tilted, "--still", os.path.join(WORK, "never.png"), expect=1)
    assert "is 3D: row 2" in r.stderr, r.stderr
    print("layout-3d: 2d values with z = 0; resume, spawn and render read it; non-zero z refused")


def case_bad_input():
    flat = os.path.join(WORK, "four_d.h5")  # [frames, N, 3] is the 3d layout: layout-3d tests it
    with h5py.File(flat, "w") as f:
        g = f.create_group("/particles/all")
        g["position/value"] = np.zeros((2, 5, 4))
        g["position/step"] = np.arange(2)
        g["position/time"] = np.arange(2.0)
    nopos = os.path.join(WORK, "no_positions.h5")
    with h5py.File(nopos, "w") as f:
        f.create_group("/particles/all")
    checks = [
        ((flat, "--to", "lammps-dump", "-o", os.path.join(WORK, "bad1.dump")), 1, "4D positions"),
        ((flat, "--to", "gsd", "-o", os.path.join(WORK, "bad2.gsd")), 1, "[frames, N, 2]"),
        ((nopos, "--to", "xdmf", "-o", os.path.join(WORK, "bad3.xmf")), 1, "/particles/all/position/value"),
        ((TRAJ, "--to", "vtk", "-o", os.path.join(WORK, "bad4.vtk")), 2, "vtk"),
        ((TRAJ, "--to", "lammps-data", "--frame", "9", "-o", os.path.join(WORK, "bad5.data")), 2, "--frame 9"),
        ((TRAJ, "--to", "lammps-data", "-o", os.path.join(WORK, "missing", "bad6.data")), 1, "bad6.data"),
        ((TRAJ, "--to", "gsd", "-o", os.path.join(WORK, "missing", "bad7.gsd")), 1, "bad7.gsd"),
        ((TRAJ, "--to", "lammps-dump", "-o", TRAJ), 2, "is the trajectory"),
    ]
    for args, status, words in checks:
        r = particles("export", *args, expect=status)
        assert words in r.stderr, f"{args}: '{words}' not in: {r.stderr}"
        assert args[-1] == TRAJ or not os.path.exists(args[-1]), f"{args[-1]} was written"
    leftovers = [n for n in os.listdir(WORK) if ".part" in n]
    assert not leftovers, leftovers
    assert stored(TRAJ)["frames"] == 4
    print(f"bad-input: {len(checks)} refusals, no output file")


CASES = {"run": case_run, "gsd": case_gsd, "xdmf": case_xdmf, "lammps-data": case_lammps_data,
         "lammps-dump": case_lammps_dump, "mdanalysis": case_mdanalysis, "layout-3d": case_layout_3d,
         "bad-input": case_bad_input}

if __name__ == "__main__":
    CASES[CASE]()
