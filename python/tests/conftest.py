"""What the tests share: the `particles` binary they compare with, and a small pile scene."""

import os
import subprocess

import pytest

BINARY = os.environ.get("PARTICLES_BINARY", "particles")
SOURCE_DIR = os.environ.get("PARTICLES_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# 300 disks falling into a pile: contacts, walls, gravity; small enough for a run per backend.
PILE = """
[world]
size = [60.0, 50.0]

[time]
steps = 400

[[particles]]
count = 300
radius = [0.5, 0.8]
spawn = "hex"
region = [1.0, 5.0, 59.0, 49.0]

[gravity]

[contacts]
damping = 5.0

[walls]
damping = 5.0
"""


@pytest.fixture
def pile_file(tmp_path):
    path = tmp_path / "pile.toml"
    path.write_text(PILE)
    return path


def run_cli(*args, cwd=None):
    """`particles ARGS…`: its exit status, stdout and stderr."""
    done = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return done.returncode, done.stdout, done.stderr


def cli_state_hash(*args, cwd=None):
    """The state hash `particles run ARGS…` prints."""
    rc, out, err = run_cli("run", *args, cwd=cwd)
    assert rc == 0, err
    lines = [line for line in out.splitlines() if line.startswith("state hash: ")]
    assert len(lines) == 1, out
    return int(lines[0].split(": ")[1], 16)
