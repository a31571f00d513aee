"""examples/python/pile.py runs as documented, writes its plot, and what it prints is the pile."""

import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def test_pile_example(tmp_path):
    script = os.path.join(SOURCE_DIR, "examples", "python", "pile.py")
    done = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--steps", "4000"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    heights = [float(h) for h in re.findall(r"mean height ([0-9.]+) m", done.stdout)]
    assert len(heights) == 2, done.stdout
    # 600 disks of r 0.5–0.8 in an 80 m wide box pile to a few metres, inside the world
    assert all(0.5 < h < 60.0 for h in heights), heights
    with open(tmp_path / "pile.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
