#!/usr/bin/env python3
"""A pile from Python (docs/python.md): build it in code, let it settle, plot its height profile,
then lower the damping, shake it, and continue from the same state.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/pile.py --out /tmp/pile
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # no display needed: the plot goes to a file
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import particles  # noqa: E402

WIDTH, HEIGHT = 80.0, 60.0


def pile_scene(damping):
    # dt fixed rather than "auto": the damping enters the automatic dt, and a checkpoint continues
    # only under the dt it was taken with.
    return particles.Scene.from_dict({
        "world": {"size": [WIDTH, HEIGHT]},
        "time": {"dt": 2e-4},
        "particles": [{"count": 600, "radius": [0.5, 0.8], "spawn": "random", "region": [1, 1, 79, 40], "seed": 3}],
        "gravity": {},
        "contacts": {"damping": damping},
        "walls": {"damping": damping},
    })


def height_profile(sim, bins=20):
    """The top of the pile (highest disk top) in each of `bins` columns of the world."""
    x, r = sim.positions(), sim.radii()
    column = np.clip((x[:, 0] / WIDTH * bins).astype(int), 0, bins - 1)
    top = np.zeros(bins)
    np.maximum.at(top, column, x[:, 1] + r)
    return (np.arange(bins) + 0.5) * WIDTH / bins, top


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder for pile.png")
    parser.add_argument("--steps", type=int, default=10000, help="steps of each phase")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()

    sim = particles.Simulation(pile_scene(damping=20.0), threads=args.threads)
    sim.run(args.steps)
    centres, settled = height_profile(sim)
    print(f"settled: t = {sim.time:.3f} s, kinetic energy {sim.observables()['kinetic_energy']:.4g} J, "
          f"mean height {settled.mean():.2f} m")

    # Less damping, the same state: resume the checkpoint under the changed scene, then shake the
    # pile upwards (every disk gets 3 m/s up, plus a random sideways part).
    sim = particles.Simulation.resume(sim.checkpoint(), scene=pile_scene(damping=2.0), threads=args.threads)
    v = sim.velocities()
    v += np.random.default_rng(1).normal(0.0, 1.0, v.shape) * [1.0, 0.0] + [0.0, 3.0]
    sim.set_velocities(v)
    sim.run(args.steps)
    _, shaken = height_profile(sim)
    print(f"shaken:  t = {sim.time:.3f} s, kinetic energy {sim.observables()['kinetic_energy']:.4g} J, "
          f"mean height {shaken.mean():.2f} m")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.step(centres, settled, where="mid", label="settled, damping 20")
    ax.step(centres, shaken, where="mid", label="shaken, damping 2")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("height of the pile (m)")
    ax.legend()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "pile.png")
    fig.savefig(path, dpi=100, bbox_inches="tight")
    print(f"plot: {path}")


if __name__ == "__main__":
    main()
