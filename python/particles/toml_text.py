"""Python values as TOML text: what Scene.from_dict and the overrides of Scene.from_toml send to
the C++ scene parser, so that a scene built in Python gets the scene file's checks and messages."""

import json
import math
import numbers
import re

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def key_text(key):
    """A TOML key: bare when it can be, else a quoted string."""
    key = str(key)
    return key if _BARE_KEY.match(key) else json.dumps(key)


def value_text(value):
    """One TOML value (booleans, numbers, strings, lists, inline tables; numpy scalars and arrays
    through their Python values)."""
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        value = value.tolist()
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        value = float(value)
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)  # the shortest text that reads back as the same double
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes are TOML basic-string escapes
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{key_text(k)} = {value_text(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    raise TypeError(f"a scene value must be a bool, number, string, list or dict, got {type(value).__name__}: {value!r}")


def _is_table_array(value):
    return isinstance(value, (list, tuple)) and len(value) > 0 and all(isinstance(v, dict) for v in value)


def _header(path, brackets):
    return brackets[0] + ".".join(key_text(k) for k in path) + brackets[1]


def _body(lines, path, table):
    """The table's own keys, then its sub-tables, then its arrays of tables: a [a.b] header after
    [[a]] belongs to that last element, as TOML reads it."""
    for k, v in table.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            lines.append(f"{key_text(k)} = {value_text(v)}")
    for k, v in table.items():
        if isinstance(v, dict):
            lines.append(_header(path + [k], "[]"))
            _body(lines, path + [k], v)
    for k, v in table.items():
        if _is_table_array(v):
            for item in v:
                lines.append(_header(path + [k], ("[[", "]]")))
                _body(lines, path + [k], item)


def dumps(table):
    """A dict of tables (as tomllib.loads gives) as TOML text: [table] per dict, [[table]] per
    list of dicts (the [[particles]] groups)."""
    if not isinstance(table, dict):
        raise TypeError(f"a scene is a dict of tables, got {type(table).__name__}")
    lines = []
    _body(lines, [], table)
    return "\n".join(lines) + "\n"
