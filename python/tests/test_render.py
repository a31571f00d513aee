"""render_still draws what `particles render --still` draws, byte for byte; render_video encodes
every frame of a trajectory."""

import shutil
import subprocess

import pytest

import particles
from conftest import run_cli

pytestmark = pytest.mark.skipif(not hasattr(particles, "render_still"), reason="built without the renderer")


def test_render_still_equals_particles_render(pile_file, tmp_path):
    rc, _, err = run_cli("render", pile_file, "--still", tmp_path / "cli.png", "--at", 200, "--width", 320,
                         "--height", 240, "--set", "render.max_speed=5")
    assert rc == 0, err
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    sim.run(200)
    particles.render_still(sim, tmp_path / "python.png", width=320, height=240, max_speed=5)
    assert (tmp_path / "python.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


def test_render_still_checks_its_arguments(pile_file, tmp_path):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    with pytest.raises(ValueError, match="overlays"):
        particles.render_still(sim, tmp_path / "x.png", overlays=["grids"])
    with pytest.raises(ValueError, match="max_speed"):
        particles.render_still(sim, tmp_path / "x.png", max_speed=-1)
    assert not (tmp_path / "x.png").exists()


@pytest.mark.skipif(shutil.which("ffprobe") is None, reason="no ffprobe")
def test_render_video_encodes_every_frame(pile_file, tmp_path):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    sim.write_trajectory(str(tmp_path / "t.h5"), every=50)
    sim.run(400)
    sim.close_trajectory()
    frames = particles.render_video(str(tmp_path / "t.h5"), str(tmp_path / "out.mp4"), width=320, height=240)
    assert frames == 9
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,width,height", "-of", "csv=p=0", str(tmp_path / "out.mp4")],
                           capture_output=True, text=True, check=True)
    assert probe.stdout.strip() == "320,240,9"
