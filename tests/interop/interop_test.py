#!/usr/bin/python3
"""The files of `particles export` opened by the programs users open them with (docs/interop.md).

interop_test.py BINARY WORKDIR CASE, run by ctest (tests/CMakeLists.txt), one CASE per test:
  run          the trajectories the others read: tests/interop/small.toml, float64, and float32
               with deflate and output.xdmf = true (WORKDIR/traj.h5, WORKDIR/traj32.h5 + .xmf)
  gsd          python3-gsd reads the GSD export: frames, positions, velocities, diameters, masses, box
  xdmf         ParaView's XDMF reader (pvpython) reads the sidecar: point count, coordinates of the
               first and last frames, radius
  lammps-data  LAMMPS (lmp) reads the data file, runs 0 steps, writes it back: count, box, positions,
               velocities, total mass
  lammps-dump  LAMMPS reads the last frame of the dump into the data file's atoms (read_dump)
  bad-input    a 3D file, a file without positions, an unknown format, an unwritable output: the exit
               status, a message naming the problem, and no output file
Exit 77 (skipped) when the client program is not installed.
"""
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


def skip(why):
    print(f"skipped: {why}")
    sys.exit(77)


def particles(*args, expect=0):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True)
    assert r.returncode == expect, f"particles {' '.join(args)}: exit {r.returncode}, expected {expect}\n{r.stdout}{r.stderr}"
    return r


def stored(path):
    """Every frame of a trajectory, as h5py reads it: the reference the clients must match."""
    with h5py.File(path, "r") as f:
        g = f["/particles/all"]
        frames = int(g.attrs["frames"])
        return dict(frames=frames, position=g["position/value"][:frames].astype(float),
                    velocity=g["velocity/value"][:frames].astype(float), step=g["position/step"][:frames],
                    time=g["position/time"][:frames], radius=g["radius"][()], mass=g["mass"][()],
                    edges=g["box/edges"][()], kinetic=f["/observables/kinetic_energy/value"][:frames])


def case_run():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    particles("run", SCENE, "-o", TRAJ, "-q")
    # output.xdmf = true: `run` writes traj32.xmf itself (the xdmf case reads it).
    particles("run", SCENE, "-o", TRAJ32, "-q", "--set", "output.precision=float32", "--set", "output.compression=deflate",
              "--set", "output.xdmf=true")
    assert stored(TRAJ)["frames"] == 4
    assert not os.path.exists(TRAJ[:-3] + ".xmf") and os.path.exists(TRAJ32[:-3] + ".xmf")


def case_gsd():
    try:
        import gsd.hoomd
    except ImportError:
        skip("python3-gsd is not installed")
    out = os.path.join(WORK, "traj.gsd")
    particles("export", TRAJ, "--to", "gsd", "-o", out)
    ref = stored(TRAJ)
    centre = ref["edges"] / 2.0
    with gsd.hoomd.open(out, "rb") as t:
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
reader_name, path, out = sys.argv[1], sys.argv[2], sys.argv[3]
# ParaView's XDMF 2 reader ("XDMF Reader") takes FileNames, its XDMF 3 readers FileName.
reader = getattr(pv, reader_name)(**{"FileNames" if reader_name == "XDMFReader" else "FileName": [path]})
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
"""


def case_xdmf():
    exe = pvpython()
    script = os.path.join(WORK, "read_xdmf.py")
    with open(script, "w") as f:
        f.write(XDMF_READ)
    for traj in (TRAJ, TRAJ32):
        xmf = traj[:-3] + ".xmf"
        if traj == TRAJ:
            particles("export", traj, "--to", "xdmf")
        else:  # written by `run` (output.xdmf = true): the same text as the export's
            again = os.path.join(WORK, "again.xmf")
            particles("export", traj, "--to", "xdmf", "-o", again)
            assert open(again).read() == open(xmf).read()
        ref = stored(traj)
        # ParaView 5.11's XDMF 2 reader ("XDMF Reader"); its Xdmf3 readers crash (SIGSEGV) on any
        # HyperSlab data item, ours or h5py's (docs/interop.md).
        for reader in ("XDMFReader",):
            out = os.path.join(WORK, f"xdmf_{os.path.basename(traj)}_{reader}.npz")
            r = subprocess.run([exe, "--force-offscreen-rendering", script, reader, xmf, out], capture_output=True, text=True)
            assert r.returncode == 0, f"{reader} on {xmf}: exit {r.returncode}\n{r.stdout}{r.stderr}"
            got = np.load(out)
            assert np.allclose(got["times"], ref["time"], rtol=0, atol=0), (got["times"], ref["time"])
            for label, k in (("first", 0), ("last", ref["frames"] - 1)):
                points = got[label + "_points"]
                assert points.shape == (len(ref["radius"]), 3), points.shape
                assert np.array_equal(points[:, :2].astype(float), ref["position"][k]), f"{reader} {label} positions"
                assert np.array_equal(got[label + "_radius"].astype(float), ref["radius"])
                assert np.array_equal(got[label + "_velocity"][:, :2].astype(float), ref["velocity"][k])
            print(f"xdmf: {reader} reads {xmf}: {len(ref['radius'])} points, frames 0 and {ref['frames'] - 1} equal")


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


def case_bad_input():
    flat = os.path.join(WORK, "three_d.h5")
    with h5py.File(flat, "w") as f:
        g = f.create_group("/particles/all")
        g["position/value"] = np.zeros((2, 5, 3))
        g["position/step"] = np.arange(2)
        g["position/time"] = np.arange(2.0)
    nopos = os.path.join(WORK, "no_positions.h5")
    with h5py.File(nopos, "w") as f:
        f.create_group("/particles/all")
    checks = [
        ((flat, "--to", "lammps-dump", "-o", os.path.join(WORK, "bad1.dump")), 1, "3D positions"),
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
         "lammps-dump": case_lammps_dump, "bad-input": case_bad_input}

if __name__ == "__main__":
    CASES[CASE]()
