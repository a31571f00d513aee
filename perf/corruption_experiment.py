#!/usr/bin/python3
"""Issue 18's experiment, re-run with checksums: damaged trajectories through the three readers.

    perf/corruption_experiment.py PARTICLES [--files 120] [--seed 18] [--work DIR]

Writes one trajectory (tests/interop/small.toml: 300 disks, 61 frames and checkpoints), then
FILES copies with 1-20 random bytes flipped at random offsets (XOR with a random non-zero byte;
Python's random with SEED), and feeds a third of them each to `run --resume`, `render --from
--still` and `run` of a scene with `spawn = "file"`. Each command is also run on the undamaged
file: an accepted damaged file (exit 0) is "same" when its output (state hash, PNG bytes) equals
the undamaged one's, "different" when damaged data was used. Every flipped byte is located in the
file with HDF5's chunk index (h5py): a frame chunk, a checkpoint array, a per-particle constant
(id, radius, mass), a scalar series, the stored parameters, other metadata or free space. Prints the table docs/reliability.md quotes.
"""
import argparse
import collections
import hashlib
import os
import random
import re
import shutil
import subprocess
import sys

import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "tests", "interop", "small.toml")  # 300 disks falling into a box


def spawn_scene(file):
    """A scene of the disks of `file` (spawn = "file") under SCENE's contacts and walls."""
    text = open(SCENE).read()
    forces = text[text.index("[contacts]"):text.index("[output]")]
    return ('[world]\nsize = [40.0, 30.0]\n\n[time]\ndt = "auto"\nsteps = 20\n\n'
            '[[particles]]\nspawn = "file"\nfile = "%s"\n\n%s' % (file, forces))


FRAME_SERIES = ("position", "velocity", "present")


def regions(path):
    """(start, end, kind, name) of every dataset's stored bytes: chunks or contiguous data."""
    found = []

    def visit(name, obj):
        if not isinstance(obj, h5py.Dataset):
            return
        kind = "scalar series"
        if name.startswith("checkpoint/"):
            kind = "checkpoint array"
        elif name.endswith("/value") and name.split("/")[-2] in FRAME_SERIES:
            kind = "frame chunk"
        elif name in ("particles/all/id", "particles/all/radius", "particles/all/mass"):
            kind = "per-particle constants"
        elif name.startswith("parameters"):
            kind = "parameters"
        dsid = obj.id
        if obj.chunks is None:
            offset = dsid.get_offset()
            if offset is not None:
                found.append((offset, offset + dsid.get_storage_size(), kind, name))
            return
        for k in range(dsid.get_num_chunks()):
            info = dsid.get_chunk_info(k)
            found.append((info.byte_offset, info.byte_offset + info.size, kind, "%s %s" % (name, info.chunk_offset)))

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return sorted(found)


def locate(offset, table):
    for start, end, kind, name in table:
        if start <= offset < end:
            return kind, name
    return "metadata or free space", ""


def run(command, cwd, timeout=120):
    try:
        done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "hang", "", ""
    return done.returncode, done.stdout, done.stderr


def state_hash(text):
    found = re.search(r"state hash: ([0-9a-f]+)", text)
    return found.group(1) if found else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("particles")
    parser.add_argument("--files", type=int, default=120)
    parser.add_argument("--seed", type=int, default=18)
    parser.add_argument("--work", default="/tmp/particles-corruption-experiment")
    args = parser.parse_args()
    binary = os.path.abspath(args.particles)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    work = args.work
    shutil.copy(SCENE, os.path.join(work, "scene.toml"))
    status, _, err = run([binary, "run", "scene.toml", "--steps", "1200", "--every", "20", "-o", "base.h5", "-q"], work)
    if status != 0:
        sys.exit("the undamaged run failed: " + err)
    base = os.path.join(work, "base.h5")
    size = os.path.getsize(base)
    table = regions(base)

    def command(reader, file):
        if reader == "resume":
            return [binary, "run", "--resume", file, "--steps", "1300"]
        if reader == "render --from":
            return [binary, "render", "--from", file, "--still", file + ".png", "--width", "320", "--height", "240"]
        scene = file + ".spawn.toml"
        open(os.path.join(work, scene), "w").write(spawn_scene(file))
        return [binary, "run", scene, "-q", "--metrics", file + ".json"]

    def output(reader, file, out):
        if reader == "render --from":
            png = os.path.join(work, file + ".png")
            return hashlib.sha256(open(png, "rb").read()).hexdigest() if os.path.exists(png) else None
        if reader == "resume":
            return state_hash(out)
        return re.search(r'"state_hash": "([0-9a-f]+)"', open(os.path.join(work, file + ".json")).read()).group(1)

    readers = ["resume", "render --from", "spawn = \"file\""]
    clean = {}
    for reader in readers:
        shutil.copy(base, os.path.join(work, "clean.h5"))
        status, out, err = run(command(reader, "clean.h5"), work)
        if status != 0:
            sys.exit("%s of the undamaged file failed: %s" % (reader, err))
        clean[reader] = output(reader, "clean.h5", out)

    random.seed(args.seed)
    outcome = collections.Counter()
    landed = collections.Counter()       # where the flips of the accepted files landed
    landed_all = collections.Counter()   # where every flip landed
    refusals = collections.Counter()
    different = []                       # the accepted files whose damage changed the output
    for i in range(args.files):
        reader = readers[i % 3]
        name = "damaged%03d.h5" % i
        data = bytearray(open(base, "rb").read())
        flips = sorted(random.sample(range(size), random.randint(1, 20)))
        for at in flips:
            data[at] ^= random.randint(1, 255)
        open(os.path.join(work, name), "wb").write(data)
        kinds = [locate(at, table)[0] for at in flips]
        landed_all.update(kinds)
        status, out, err = run(command(reader, name), work)
        if status == 0:
            same = output(reader, name, out) == clean[reader]
            verdict = "accepted, same output" if same else "accepted, different output"
            landed.update(("same" if same else "different", k) for k in kinds)
            if not same:
                different.append("%s %s: %s" % (reader, name, "; ".join(
                    "byte %d in %s %s" % ((at,) + locate(at, table)) for at in flips)))
        elif status in (1, 2, 3):
            verdict = "refused (exit %d)" % status
            if "Fletcher32" in err:
                refusals["checksum"] += 1
            else:
                refusals["other: " + err.strip().splitlines()[-1][:100] if err.strip() else "other"] += 1
        else:
            verdict = "crash or hang (%s)" % status
        outcome[(reader, verdict)] += 1

    print("file: %d bytes; %d damaged copies, seed %d, %s" % (size, args.files, args.seed, binary))
    print("\n| reader | " + " | ".join(sorted({v for _, v in outcome})) + " |")
    verdicts = sorted({v for _, v in outcome})
    for reader in readers:
        print("| %s | %s |" % (reader, " | ".join(str(outcome[(reader, v)]) for v in verdicts)))
    print("\nwhere every flipped byte landed:", dict(landed_all))
    print("where the flips of accepted files landed:", dict(landed))
    print("refusals by reason:", dict(refusals))
    print("accepted with a different output:")
    for line in different:
        print("  " + line)


if __name__ == "__main__":
    main()
