"""The state from and into Python: the copies in id order, the zero-copy view in the engine's
memory order, and the setters, whose bad inputs raise ValueError and change nothing."""

import numpy as np
import pytest

import particles


@pytest.fixture
def sim(pile_file):
    s = particles.Simulation(particles.Scene.from_toml(pile_file))
    s.run(64)  # past the first reordering by grid cell (every 16 steps): memory order is not id order
    return s


def test_view_is_the_engines_memory_in_its_order_with_the_ids(sim):
    view = sim.view()
    ids = view["id"]
    assert ids.dtype == np.uint32 and sorted(ids.tolist()) == list(range(300))
    assert not np.array_equal(ids, np.arange(300)), "the grid reordering should have moved the slots"
    x = sim.positions()
    # the default precision "mixed": float64 positions, float32 the rest
    assert view["x"].dtype == np.float64 and view["radius"].dtype == np.float32
    np.testing.assert_array_equal(view["x"], x[ids, 0])
    np.testing.assert_array_equal(view["y"], x[ids, 1])
    np.testing.assert_array_equal(view["radius"].astype(np.float64), sim.radii()[ids])
    np.testing.assert_array_equal(1.0 / view["inv_mass"].astype(np.float64), sim.masses()[ids])
    for array in view.values():
        assert not array.flags.writeable and not array.flags.owndata
    with pytest.raises(ValueError):
        view["x"][0] = 1.0


def test_view_is_zero_copy(sim):
    a, b = sim.view(), sim.view()
    assert a["x"].__array_interface__["data"][0] == b["x"].__array_interface__["data"][0]
    assert a["x"].base is sim  # the view keeps the simulation alive


def test_set_velocities_reads_back_and_changes_the_run(sim, pile_file):
    v = sim.velocities()
    v[:, 0] += 1.0
    sim.set_velocities(v)
    # float32 displacements: the velocity comes back to float32's precision of d = v·dt
    np.testing.assert_allclose(sim.velocities(), v, rtol=0, atol=1e-5)
    untouched = particles.Simulation(particles.Scene.from_toml(pile_file))
    untouched.run(64)
    sim.run(10)
    untouched.run(10)
    shift = np.mean(sim.positions()[:, 0] - untouched.positions()[:, 0])
    assert shift == pytest.approx(10 * sim.dt * 1.0, rel=0.05)


def test_set_positions_moves_the_disks_and_keeps_the_velocities(sim):
    x, v = sim.positions(), sim.velocities()
    x[:, 1] += 0.25
    sim.set_positions(x)
    np.testing.assert_array_equal(sim.positions(), x)  # positions are float64 in "mixed"
    np.testing.assert_allclose(sim.velocities(), v, rtol=0, atol=1e-4)
    sim.run(10)
    assert np.all(np.isfinite(sim.positions()))


@pytest.mark.parametrize("bad, message", [
    (lambda x: x[:-1], r"shape \(300, 2\)"),
    (lambda x: x.ravel(), r"shape \(300, 2\)"),
    (lambda x: np.hstack([x, x]), r"shape \(300, 2\)"),
    (lambda x: np.where(np.arange(300)[:, None] == 7, np.nan, x), "particle 7 at step 64: .* is not finite"),
    (lambda x: np.where(np.arange(300)[:, None] == 9, -3.0, x), "particle 9 at step 64: .* outside the world"),
])
def test_bad_positions_raise_value_error_and_change_nothing(sim, bad, message):
    before = sim.checkpoint()
    hash_before = sim.state_hash()
    with pytest.raises(ValueError, match=message):
        sim.set_positions(bad(sim.positions()))
    assert sim.state_hash() == hash_before
    sim.run(20)
    other = particles.Simulation.resume(before, scene=sim.scene)
    other.run(20)
    assert sim.state_hash() == other.state_hash()


def test_bad_velocities_raise_value_error(sim):
    hash_before = sim.state_hash()
    v = sim.velocities()
    v[3, 1] = np.inf
    with pytest.raises(ValueError, match="particle 3 at step 64: .* is not finite"):
        sim.set_velocities(v)
    with pytest.raises(ValueError, match="shape"):
        sim.set_velocities([[0.0, 0.0]])
    assert sim.state_hash() == hash_before
