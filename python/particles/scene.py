"""particles.Scene: the C++ Scene with its Python constructors. Every way in goes through the
scene file's parser (loadScene / parseScene), so a scene from a dict gets the same checks, and
a bad one the same message, as a scene file given to `particles run`."""

import os
import tomllib

from . import _particles
from .toml_text import dumps, value_text

Scene = _particles.Scene


def _override_list(overrides):
    """{"contacts.damping": 5, …} (or ["contacts.damping=5", …]) as --set's "key=value" texts."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{key}={value_text(value)}" for key, value in overrides.items()]
    return [str(o) for o in overrides]


def _from_toml(path, overrides=None):
    """The scene file at `path`, with `overrides` applied as `--set` applies them."""
    return Scene._load(os.fspath(path), _override_list(overrides))


def _from_toml_text(text, source="<text>", overrides=None, base_dir="."):
    """A scene from TOML text; `source` names it in messages, `base_dir` resolves relative paths."""
    return Scene._parse(text, source, _override_list(overrides), os.fspath(base_dir))


def _from_dict(table, overrides=None, base_dir=".", source="<dict>"):
    """A scene from a dict of tables, as tomllib reads a scene file (to_dict() gives one back)."""
    return Scene._parse(dumps(table), source, _override_list(overrides), os.fspath(base_dir))


def _to_dict(self):
    """The resolved scene (every default filled in) as a dict of tables."""
    return tomllib.loads(self.to_toml())


Scene.from_toml = staticmethod(_from_toml)
Scene.from_toml_text = staticmethod(_from_toml_text)
Scene.from_dict = staticmethod(_from_dict)
Scene.to_dict = _to_dict
