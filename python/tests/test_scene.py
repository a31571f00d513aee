"""particles.Scene: from a file, a dict, TOML text; back to TOML and dict; the parser's errors as
ValueError with the command line's message."""

import pytest

import particles
from conftest import run_cli


def test_dict_toml_dict_round_trip(pile_file):
    scene = particles.Scene.from_toml(pile_file)
    table = scene.to_dict()
    again = particles.Scene.from_dict(table)
    assert again.to_dict() == table
    # the same text but the comment naming the source
    assert again.to_toml().splitlines()[1:] == scene.to_toml().splitlines()[1:]
    assert again.to_toml().splitlines()[0] == "# resolved scene of <dict>: every default filled in"
    # and through TOML text explicitly
    assert particles.Scene.from_toml_text(again.to_toml()).to_dict() == table


def test_from_dict_fills_every_default():
    scene = particles.Scene.from_dict({
        "world": {"size": [10, 10]},
        "particles": [{"count": 4, "radius": 1.0}, {"spawn": "list", "positions": [[5.0, 8.0]]}],
        "gravity": {},
    })
    d = scene.to_dict()
    assert d["world"]["size"] == [10.0, 10.0]
    assert len(d["particles"]) == 2 and d["particles"][1]["positions"] == [[5.0, 8.0]]
    assert d["gravity"]["acceleration"] == [0.0, -9.81]  # an empty table enables the effect with its defaults
    assert "contacts" not in d


def test_overrides_as_set_applies_them(pile_file):
    scene = particles.Scene.from_toml(pile_file, overrides={"contacts.damping": 7.5, "time.precision": "float64",
                                                             "world.size[0]": 80})
    d = scene.to_dict()
    assert d["contacts"]["damping"] == 7.5
    assert d["time"]["precision"] == "float64"
    assert d["world"]["size"] == [80.0, 50.0]


def test_validation_error_is_value_error_with_the_cli_message(pile_file):
    text = pile_file.read_text().replace("damping = 5.0\n\n[walls]", "damping = -1.0\n\n[walls]")
    pile_file.write_text(text)
    with pytest.raises(ValueError) as error:
        particles.Scene.from_toml(pile_file)
    rc, _, err = run_cli("run", pile_file, "--steps", "1")
    assert rc == 2
    assert err.strip() == f"particles: error: {error.value}"
    assert "contacts.damping" in str(error.value)


def test_unknown_key_in_a_dict_names_it():
    with pytest.raises(ValueError, match=r"contacts\.stifness: unknown key; did you mean 'stiffness'"):
        particles.Scene.from_dict({"world": {"size": [10, 10]}, "particles": [{"count": 1}],
                                   "contacts": {"stifness": 1e5}})


def test_unknown_override_key_names_it(pile_file):
    with pytest.raises(ValueError, match="--set contacts.dampin=1"):
        particles.Scene.from_toml(pile_file, overrides={"contacts.dampin": 1})


def test_value_that_toml_cannot_hold_is_a_type_error():
    with pytest.raises(TypeError, match="object"):
        particles.Scene.from_dict({"world": {"size": [10, object()]}})
