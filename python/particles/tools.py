"""particles.sweep and particles.accuracy: the command line's `sweep` and `accuracy` (their
summaries are computed in the command's own code, apps/sweep/ and apps/accuracy/, not in the
libraries), run as a child process, their CSV table returned as a list of dicts, or a pandas
DataFrame when pandas is installed and as_frame is not False."""

import csv
import os
import shutil
import subprocess
import tempfile

from .toml_text import value_text

_HERE = os.path.dirname(os.path.abspath(__file__))


def particles_binary():
    """The `particles` program: $PARTICLES_BINARY, else the one built beside this package
    (BUILD/apps/particles) or installed with it (PREFIX/bin/particles), else the one on PATH."""
    candidates = [os.environ.get("PARTICLES_BINARY"),
                  os.path.join(_HERE, "..", "..", "apps", "particles"),
                  os.path.join(_HERE, "..", "..", "..", "..", "bin", "particles"),
                  shutil.which("particles")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.normpath(c)
    raise OSError("the `particles` program was not found (set PARTICLES_BINARY)")


def _number(text):
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _table(path, as_frame):
    if as_frame is not False:
        try:
            import pandas
            return pandas.read_csv(path)
        except ImportError:
            if as_frame:
                raise
    with open(path, newline="") as f:
        return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(f)]


def _run(args):
    done = subprocess.run([particles_binary(), *args], capture_output=True, text=True)
    if done.returncode == 2:
        raise ValueError(done.stderr.strip().removeprefix("particles: error: "))
    if done.returncode != 0:
        raise RuntimeError(f"particles {args[0]} ended with exit status {done.returncode}: {done.stderr.strip()}")
    return done


def _listed(values):
    return ",".join(value_text(v) if not isinstance(v, str) else v for v in values)


def sweep(scene, vary, out=None, steps=None, overrides=None, seeds=None, jobs=None, threads_per_run=None,
          backend=None, as_frame=None):
    """Runs `particles sweep` (docs/sweep.md): every combination of `vary` ({key: [values]} or
    {key: "lin:0:1:5"}), one folder per run under `out` (a temporary folder when None), and
    returns its summary.csv, a row per run. `scene`: a scene file or a particles.Scene."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = out if out is not None else os.path.join(scratch, "sweep")
        if hasattr(scene, "to_toml"):
            path = os.path.join(scratch, "scene.toml")
            with open(path, "w") as f:
                f.write(scene.to_toml())
            scene = path
        args = ["sweep", os.fspath(scene), "-o", os.fspath(folder), "-q"]
        for key, values in vary.items():
            args += ["--vary", f"{key}={values if isinstance(values, str) else _listed(values)}"]
        for key, value in (overrides or {}).items():
            args += ["--set", f"{key}={value_text(value)}"]
        for flag, value in (("--steps", steps), ("--seeds", seeds), ("--jobs", jobs),
                            ("--threads-per-run", threads_per_run), ("--backend", backend)):
            if value is not None:
                args += [flag, str(value)]
        _run(args)
        return _table(os.path.join(folder, "summary.csv"), as_frame)


def accuracy(out=None, quick=True, scenes=None, variants=None, plot=False, as_frame=None):
    """Runs `particles accuracy` (docs/accuracy.md) into `out` (a temporary folder when None)
    and returns its accuracy.csv, a row per scene × variant × resolution."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = out if out is not None else os.path.join(scratch, "accuracy")
        args = ["accuracy", "-o", os.fspath(folder)]
        if quick:
            args.append("--quick")
        if scenes:
            args += ["--scenes", ",".join(scenes)]
        if variants:
            args += ["--variants", ",".join(variants)]
        if not plot:
            args.append("--no-plot")
        _run(args)
        return _table(os.path.join(folder, "accuracy.csv"), as_frame)
