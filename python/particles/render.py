"""particles.render_still: a frame of a live simulation as a PNG, drawn as `particles render
--still` draws it (the renderer's own render_video is in the C++ module)."""

import os

from . import _particles


def render_still(sim, path, width=1280, height=720, colormap="heat", color_by="speed", max_speed=None,
                 overlays=()):
    """Draws the simulation's present step into the PNG file `path`. max_speed None: the 99th
    percentile of this frame's speeds, rounded up (render.max_speed = "auto")."""
    if max_speed is not None and not max_speed > 0:
        raise ValueError(f"max_speed: must be > 0 (or None for automatic), got {max_speed}")
    _particles._render_still(sim, os.fspath(path), width, height, colormap, color_by,
                             0.0 if max_speed is None else float(max_speed), list(overlays))
