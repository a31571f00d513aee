#!/usr/bin/python3
"""Check that a trajectory written by `particles run` has the H5MD 1.1 layout of docs/design.md.

Usage: /usr/bin/python3 scripts/check_h5md.py FILE.h5 [FILE.h5 ...]

Reads each file with h5py (an independent reader: the C++ tests use the HDF5 C API) and prints
one line per problem. Exit status: 0 every file is right, 1 a problem was found, 2 bad usage.
"""
import sys

try:
    import h5py
    import numpy as np
except ImportError as error:  # pragma: no cover - depends on the system
    sys.stderr.write(f"check_h5md: needs h5py and numpy ({error})\n")
    sys.exit(2)

OBSERVABLES = ("kinetic_energy", "potential_energy", "total_energy", "max_overlap", "contact_count")
CHECKPOINT_ARRAYS = ("x", "y", "dx", "dy", "ax", "ay", "radius", "inv_mass")
OVERLAP_RECORD = ("overlap_deepest", "overlap_deepest_step", "overlap_warned", "overlap_steps_over")


def text(value):
    """A string attribute or dataset value as str (h5py gives bytes for fixed-length strings)."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8")
    return str(value)


def check(path):
    problems = []

    def expect(condition, message):
        if not condition:
            problems.append(message)
        return condition

    with h5py.File(path, "r") as f:
        # /h5md
        if expect("h5md" in f, "no /h5md group"):
            h5md = f["h5md"]
            expect(list(h5md.attrs.get("version", [])) == [1, 1], "/h5md@version is not [1, 1]")
            expect("author" in h5md and "name" in h5md["author"].attrs, "no /h5md/author@name")
            if expect("creator" in h5md, "no /h5md/creator"):
                creator = h5md["creator"].attrs
                expect(text(creator.get("name", b"")) == "particles", "/h5md/creator@name is not 'particles'")
                expect("version" in creator, "no /h5md/creator@version")

        # /particles/all
        if not expect("particles/all" in f, "no /particles/all"):
            return problems
        group = f["particles/all"]
        dimension = 2  # or 3: output.h5md_layout = "3d" (z = 0, box/edges a series of 3 x 3 matrices)
        if expect("box" in group, "no /particles/all/box"):
            box = group["box"]
            dimension = int(box.attrs.get("dimension", 0))
            expect(dimension in (2, 3), "box@dimension is not 2 (or 3: the 3d layout)")
            expect([text(b) for b in box.attrs.get("boundary", [])] == ["none"] * dimension,
                   f"box@boundary is not {['none'] * dimension}")
            if dimension == 3:
                expect("edges/value" in box and box["edges/value"].shape[1:] == (3, 3),
                       "box/edges/value is not [frames, 3, 3]")
            else:
                expect("edges" in box and box["edges"].shape == (2,), "box/edges is not [2]")
        n = group["id"].shape[0] if expect("id" in group, "no /particles/all/id") else None
        if n is not None:
            expect(np.array_equal(group["id"][()], np.arange(n)), "id is not 0..N-1")
            for name in ("radius", "mass"):
                expect(name in group and group[name].shape == (n,), f"/particles/all/{name} is not [N]")

        frames = None
        for name in ("position", "velocity"):
            if not expect(name in group, f"no /particles/all/{name}"):
                continue
            element = group[name]
            for part in ("step", "time", "value"):
                expect(part in element, f"no /particles/all/{name}/{part}")
            if "value" not in element or "step" not in element or "time" not in element:
                continue
            value = element["value"]
            expect(value.ndim == 3 and value.shape[1:] == (n, dimension), f"{name}/value is not [frames, N, {dimension}]")
            if dimension == 3 and value.ndim == 3:
                expect(not value[:, :, 2].any(), f"{name}/value has a z other than 0")
            expect(value.maxshape[0] is None, f"{name}/value is not extendable")
            expect(value.chunks is not None and value.chunks[0] == 1, f"{name}/value is not chunked by frame")
            # output.precision: float64 or float32; output.compression: none, or shuffle then deflate
            expect(value.dtype in (np.float64, np.float32), f"{name}/value has type {value.dtype}")
            if value.compression is not None or value.shuffle:
                expect(value.compression == "gzip" and value.shuffle,
                       f"{name}/value is filtered with {value.compression}, shuffle {value.shuffle}: "
                       "expected shuffle + deflate")
            expect(element["step"].shape == (value.shape[0],), f"{name}/step does not match value")
            expect(element["time"].shape == (value.shape[0],), f"{name}/time does not match value")
            expect(np.all(np.diff(element["step"][()]) > 0), f"{name}/step is not increasing")
            frames = value.shape[0] if frames is None else frames
            expect(value.shape[0] == frames, f"{name} has a different frame count")

        # /observables
        for name in OBSERVABLES:
            key = f"observables/{name}"
            if not expect(key in f, f"no /{key}"):
                continue
            element = f[key]
            for part in ("step", "time", "value"):
                if expect(part in element, f"no /{key}/{part}") and frames is not None:
                    expect(element[part].shape == (frames,), f"/{key}/{part} is not [frames]")
            if "value" in element:
                kind = "i" if name == "contact_count" else "f"
                expect(element["value"].dtype.kind == kind, f"/{key}/value has type {element['value'].dtype}")

        # /parameters
        if expect("parameters" in f, "no /parameters"):
            parameters = f["parameters"]
            for name in ("scene", "program_version", "backend", "threads", "dt", "box"):
                expect(name in parameters, f"no /parameters/{name}")
            if "scene" in parameters:
                text(parameters["scene"][()])  # decodes as UTF-8

        # /checkpoint (present once the first checkpoint is written)
        if "checkpoint" in f and "step" in f["checkpoint"].attrs:
            checkpoint = f["checkpoint"]
            for name in ("step", "time", "dt", "precision_bits"):
                expect(name in checkpoint.attrs, f"no /checkpoint@{name}")
            for name in ("id",) + CHECKPOINT_ARRAYS:
                expect(name in checkpoint and checkpoint[name].shape == (n,), f"/checkpoint/{name} is not [N]")
            for name in CHECKPOINT_ARRAYS:  # exact whatever the frames' storage: --resume continues bit for bit
                expect(name not in checkpoint or checkpoint[name].dtype == np.float64,
                       f"/checkpoint/{name} is not float64")
            # The overlap monitor's record (files of earlier versions lack it): all four or none.
            slot = checkpoint.get("current")
            if slot is not None:
                present = [name in slot.attrs for name in OVERLAP_RECORD]
                expect(all(present) or not any(present), "the checkpoint's overlap record is incomplete")
            if "id" in checkpoint:
                expect(np.array_equal(np.sort(checkpoint["id"][()]), np.arange(n)),
                       "/checkpoint/id is not a permutation of 0..N-1")
    return problems


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    status = 0
    for path in argv[1:]:
        try:
            problems = check(path)
        except (OSError, KeyError) as error:
            problems = [f"cannot read: {error}"]
        for problem in problems:
            print(f"{path}: {problem}")
        if problems:
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
