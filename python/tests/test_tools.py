"""particles.sweep and particles.accuracy: the command line's tables as lists of dicts, their
rows those of the runs (a sweep row's end-of-run energy is a Simulation's of the same scene)."""

import pytest

import particles


def test_sweep_rows_are_the_runs(pile_file, tmp_path):
    rows = particles.sweep(pile_file, vary={"contacts.damping": [2.0, 20.0]}, steps=120, out=tmp_path / "s",
                           jobs=1, threads_per_run=1, as_frame=False)
    assert [r["contacts.damping"] for r in rows] == [2, 20]
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert (tmp_path / "s" / "summary.csv").exists()
    for row in rows:
        sim = particles.Simulation(particles.Scene.from_toml(pile_file, overrides={"contacts.damping": row["contacts.damping"]}))
        sim.run(120)
        assert row["steps"] == 120 and row["particles"] == 300
        assert row["kinetic_energy"] == pytest.approx(sim.observables()["kinetic_energy"], rel=1e-12)
        assert row["contact_count"] == sim.observables()["contact_count"]


def test_sweep_of_a_scene_object_and_a_bad_key(pile_file):
    scene = particles.Scene.from_toml(pile_file)
    rows = particles.sweep(scene, vary={"walls.damping": "lin:1:3:3"}, steps=10, jobs=1, as_frame=False)
    assert [r["walls.damping"] for r in rows] == [1, 2, 3]
    with pytest.raises(ValueError, match="did you mean 'damping'"):
        particles.sweep(scene, vary={"walls.dampin": [1]}, steps=10, as_frame=False)


def test_accuracy_returns_the_study_rows(tmp_path):
    rows = particles.accuracy(out=tmp_path / "a", scenes=["S1_pair"], variants=["float64"], as_frame=False)
    assert (tmp_path / "a" / "accuracy.csv").exists()
    assert {r["scene"] for r in rows} == {"S1_pair"} and {r["status"] for r in rows} == {"ok"}
    # position Verlet converges: the restitution error falls as the contact is resolved finer
    rows.sort(key=lambda r: r["steps_per_contact"])
    errors = [r["error_restitution"] for r in rows]
    assert len(errors) >= 3 and errors == sorted(errors, reverse=True), errors
