#!/usr/bin/python3
"""Issue 18's "addr overflow" after SIGKILL: kills of a run and of its resumptions, counted.

    perf/resume_kill_experiment.py PARTICLES sweep  FIRST:END M_FIRST:M_END:M_STEP [--work DIR]
    perf/resume_kill_experiment.py PARTICLES random KILLS [--seed S] [--work DIR]

The scene is the kill tests' (tests/reliability/test_scenes.hpp, smallBlocksScene(150): 300 disks,
a frame and a checkpoint every 20 steps, 8000 steps).
sweep: the run is killed at its n-th pwrite() for each n in FIRST:END (the kill_at_write preload,
built with the tests: build/rel/tests/libkill_at_write.so), and each killed file, copied, is
resumed and killed at the m-th pwrite() of the resumed run for each m in the M range.
random: one file, run, killed 0-12 ms after the progress line of a step 0-100 steps past where
it started or resumed, resumed, killed again, ... KILLS times (a fresh file past step 7000).
After every kill h5py reads the last committed frame (position and velocity). Prints the count of
files that do not read and the first errors.
"""
import argparse
import os
import random
import shutil
import subprocess
import sys
import time

import h5py
import numpy

HERE = os.path.dirname(os.path.abspath(__file__))
PRELOAD = os.path.join(HERE, "..", "build", "rel", "tests", "libkill_at_write.so")
SCENE = """[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = "auto"\nsteps = 1000\n
[[particles]]\ncount = 150\nradius = [0.5, 0.7]\nspawn = "hex"\nregion = [0.0, 0.0, 29.5, 40.0]
velocity = [15.0, 0.0]\nseed = 2\n
[[particles]]\ncount = 150\nradius = [0.5, 0.7]\nspawn = "hex"\nregion = [30.5, 0.0, 60.0, 40.0]
velocity = [-15.0, 0.0]\nseed = 3\n
[gravity]\nacceleration = [0.0, -9.81]\n\n[contacts]\nstiffness = 1e4\ndamping = 2.0\n
[walls]\nstiffness = 1e4\ndamping = 2.0\n"""


def last_frame_error(path):
    """"" when the last committed frame of `path` reads, else h5py's error."""
    try:
        with h5py.File(path, "r") as f:
            n = int(f["particles/all"].attrs["frames"])
            for name in ("position", "velocity"):
                assert numpy.isfinite(f["particles/all/" + name + "/value"][n - 1]).all(), name + " not finite"
        return ""
    except Exception as error:  # h5py's OSError ("addr overflow"), KeyError, the assert
        return str(error).replace("\n", " ")


def killed_at_write(particles, args, write):
    env = dict(os.environ, LD_PRELOAD=os.path.abspath(PRELOAD), KILL_AT_WRITE=str(write))
    done = subprocess.run([particles] + args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return done.returncode == -9


def sweep(particles, work, first_range, resumed_range):
    tried, failed = 0, []
    for n in range(*first_range):
        base = os.path.join(work, "killed_%d.h5" % n)
        if os.path.exists(base):
            os.remove(base)
        if not killed_at_write(particles, ["run", "scene.toml", "--every", "20", "-o", base, "--steps", "8000"], n):
            sys.exit("the run was not killed at write %d (no preload? %s)" % (n, PRELOAD))
        for m in range(*resumed_range):
            resumed = os.path.join(work, "resumed_%d_%d.h5" % (n, m))
            shutil.copyfile(base, resumed)
            killed_at_write(particles, ["run", "--resume", resumed, "--steps", "8000"], m)
            error = last_frame_error(resumed)
            tried += 1
            if error:
                failed.append((n, m, error))
            os.remove(resumed)
    return tried, failed


def random_kills(particles, work, kills, seed):
    rng = random.Random(seed)
    path = os.path.join(work, "random_%d.h5" % seed)
    failed, start = [], None
    for k in range(kills):
        if start is None or start > 7000:
            if os.path.exists(path):
                os.remove(path)
            args, start = ["run", "scene.toml", "--every", "20", "-o", path], 0
        else:
            args = ["run", "--resume", path]
        armed = start + rng.randint(0, 100)
        run = subprocess.Popen([particles] + args + ["--steps", "8000", "--progress-every", "0.25%"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        for line in run.stderr:
            fields = line.split()
            if len(fields) > 1 and fields[0] == "progress:" and fields[1].isdigit() and int(fields[1]) >= armed:
                break
        time.sleep(rng.uniform(0, 0.012))
        run.kill()
        run.wait()
        run.stderr.close()
        error = last_frame_error(path)
        if error:
            failed.append((k, error))
        with h5py.File(path, "r") as f:  # --resume reads it either way (it extends the allocation)
            start = int(f["checkpoint"].attrs["step"])
    return kills, failed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("particles")
    parser.add_argument("mode", choices=("sweep", "random"))
    parser.add_argument("ranges", nargs="+", help="sweep: FIRST:END M_FIRST:M_END:M_STEP; random: KILLS")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--work", default="resume_kill_work")
    a = parser.parse_args()
    os.makedirs(a.work, exist_ok=True)
    particles = os.path.abspath(a.particles)
    os.chdir(a.work)
    with open("scene.toml", "w") as out:
        out.write(SCENE)
    started = time.time()
    if a.mode == "sweep":
        tried, failed = sweep(particles, ".", [int(x) for x in a.ranges[0].split(":")],
                              [int(x) for x in a.ranges[1].split(":")])
    else:
        tried, failed = random_kills(particles, ".", int(a.ranges[0]), a.seed)
    print("%s %s: %d kills tried, %d files whose last committed frame does not read (%.0f s)"
          % (a.particles, a.mode, tried, len(failed), time.time() - started))
    for failure in failed[:20]:
        print(*failure)


if __name__ == "__main__":
    main()
