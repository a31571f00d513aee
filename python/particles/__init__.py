"""particles: 2D disk simulations from Python (docs/python.md).

    import particles
    scene = particles.Scene.from_toml("pile.toml", overrides={"contacts.damping": 5})
    sim = particles.Simulation(scene, backend="tbb", threads=2)
    sim.run(1000)
    x = sim.positions()          # (N, 2) float64, id order
"""

from ._particles import Checkpoint, Simulation, UnstableError, available_backends, scene_keys
from .scene import Scene
from .tools import accuracy, sweep

try:
    from ._particles import render_video
    from .render import render_still
except ImportError:  # built without the renderer (-DPARTICLES_WITH_RENDER=OFF)
    pass

__all__ = ["Checkpoint", "Scene", "Simulation", "UnstableError", "accuracy", "available_backends", "render_still",
           "render_video", "scene_keys", "sweep"]
