"""Simulation.run against `particles run`: the same state hash on every backend, the same frames
in the trajectory, checkpoints and resumes bit for bit, observables, UnstableError, OSError."""

import shutil

import h5py
import numpy as np
import pytest

import particles
from conftest import cli_state_hash


@pytest.mark.parametrize("backend", particles.available_backends())
def test_state_hash_equals_particles_run(pile_file, backend):
    threads = 1 if backend == "serial" else 2
    expected = cli_state_hash(pile_file, "--backend", backend, "--threads", threads, "--steps", 400)
    sim = particles.Simulation(particles.Scene.from_toml(pile_file), backend=backend, threads=threads)
    sim.run(150)
    sim.run(250)  # two calls: the blocks of a run do not change the result
    assert sim.step == 400
    assert sim.state_hash() == expected
    assert sim.backend == backend and sim.threads == threads


def test_run_without_steps_runs_the_scenes_length(pile_file):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file, overrides={"time.steps": 120}))
    sim.run()
    assert sim.step == 120
    assert sim.time == pytest.approx(120 * sim.dt, rel=1e-12)


def test_arrays_equal_the_trajectorys_last_frame(pile_file, tmp_path):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    path = tmp_path / "pile.h5"
    sim.write_trajectory(str(path), every=100)
    sim.run(300)
    sim.close_trajectory()
    x, v, r, m = sim.positions(), sim.velocities(), sim.radii(), sim.masses()
    assert x.shape == (300, 2) and v.shape == (300, 2) and r.shape == (300,) and m.shape == (300,)
    assert x.dtype == np.float64
    with h5py.File(path, "r") as f:
        group = f["particles/all"]
        assert list(group["position/step"][:]) == [0, 100, 200, 300]
        np.testing.assert_array_equal(group["position/value"][-1], x)
        np.testing.assert_array_equal(group["velocity/value"][-1], v)
        np.testing.assert_array_equal(group["radius"][:], r)
        np.testing.assert_array_equal(group["mass"][:], m)
    # The file resumes, in Python and with `particles run --resume`, to the state this
    # simulation reaches by going on.
    copy = tmp_path / "copy.h5"
    shutil.copyfile(path, copy)
    sim.run(100)
    resumed = particles.Simulation.resume(str(path))
    assert resumed.step == 300
    resumed.run(100)
    assert resumed.state_hash() == sim.state_hash()
    assert cli_state_hash("--resume", copy, "--steps", 400) == sim.state_hash()


def test_checkpoint_resumes_bit_for_bit(pile_file):
    scene = particles.Scene.from_toml(pile_file)
    straight = particles.Simulation(scene)
    straight.run(400)
    sim = particles.Simulation(scene)
    sim.run(170)
    saved = sim.checkpoint()
    assert saved.step == 170
    sim.run(30)  # moved on; back to the checkpoint in place, and in a new simulation
    sim.restore(saved)
    assert sim.step == 170
    sim.run(230)
    assert sim.state_hash() == straight.state_hash()
    other = particles.Simulation.resume(saved, scene=scene, backend="serial")
    other.run(230)
    assert other.state_hash() == straight.state_hash()


def test_observables_is_a_dict_of_the_engines_values(pile_file):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    sim.run(200)
    o = sim.observables()
    v, m = sim.velocities(), sim.masses()
    assert o["kinetic_energy"] == pytest.approx(0.5 * np.sum(m * np.sum(v * v, axis=1)), rel=1e-12)
    assert o["total_energy"] == pytest.approx(o["kinetic_energy"] + o["potential_energy"], rel=1e-12)
    assert o["contact_count"] >= 0 and o["outflow"] == 0


def test_unstable_run_raises_unstable_error_with_id_position_step(pile_file):
    # dt 100 times the stable limit, forced: a disk leaves the world within a few steps.
    scene = particles.Scene.from_toml(pile_file, overrides={"time.dt": 0.05})
    sim = particles.Simulation(scene, force_dt=True)
    sim.write_trajectory(str(pile_file.with_suffix(".h5")), every=1000)
    with pytest.raises(particles.UnstableError) as error:
        sim.run(1000)
    e = error.value
    assert isinstance(e, RuntimeError)
    assert 0 <= e.particle_id < 300 and e.step > 0
    assert len(e.position) == 2
    assert f"particle {e.particle_id}" in str(e)
    # the simulation is left at the last good step, still usable
    assert sim.step == e.step - 1
    assert np.all(np.isfinite(sim.positions()))
    # and the trajectory ends with that last good step, closed
    with h5py.File(pile_file.with_suffix(".h5"), "r") as f:
        assert list(f["particles/all/position/step"][:]) == [0, e.step - 1]
        np.testing.assert_array_equal(f["particles/all/position/value"][-1], sim.positions())


def test_io_error_is_os_error(pile_file, tmp_path):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    with pytest.raises(OSError):
        sim.write_trajectory(str(tmp_path / "no such folder" / "t.h5"))
    with pytest.raises(OSError):
        particles.Simulation.resume(str(tmp_path / "missing.h5"))
