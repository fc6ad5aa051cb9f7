"""dynfts for Python: the ``dynfts`` command line's subcommands as functions.

The rule: **the Python API mirrors the CLI**: each flag is a keyword argument (dashes as
underscores; ``True`` for a switch; a list for a comma-separated or repeated flag), with
the same defaults and refusals. ``invert`` calls the Rust library directly on the numpy
arrays (no files), and its errors name the keyword, or the array and index
(``strain[10]``); so do ``design``, ``simulate``, ``compare`` and ``identify``.
``run_cli`` runs any subcommand in-process; a refusal there raises ``ValueError`` with the
command line's message.
Records come back as a dict of arrays named after the CSV columns; JSON outputs come back
as dicts with the same keys. ``Stream`` is the FMU's
streaming estimator, one sample at a time, with ``save()`` and ``restore()``. Units are SI
throughout (m, N, N m, s; strain is dimensionless).
"""
import csv
import difflib
import io
import json
import logging
import warnings

import numpy as np

from ._dynfts import Stream, flags
from ._dynfts import compare as _compare
from ._dynfts import design as _design
from ._dynfts import identify as _identify
from ._dynfts import invert as _invert
from ._dynfts import simulate as _simulate
from ._dynfts import run_cli as _run

_log = logging.getLogger("dynfts")


def _run_cli(argv, files=None):
    out, err, written = _run(list(argv), files)
    for line in err.splitlines():
        if line.startswith("warning:"):
            warnings.warn(line[len("warning:"):].strip(), stacklevel=4)
        elif line.strip():
            _log.info(line)
    return out, written


def run_cli(argv):
    """Runs `dynfts ARGV...` in-process; returns its standard output. Its reports (stderr)
    go to the "dynfts" logger at INFO, its warnings ("warning: ...") to warnings.warn."""
    return _run_cli(argv)[0]


__all__ = ["design", "simulate", "invert", "identify", "compare", "Stream", "MultiStream", "run_cli"]

# Flags the wrapper owns (the record files and the JSON switch).
_OWNED = {"input", "output", "csv", "json"}


def _argv(sub, kwargs):
    known = {f[0]: f for f in flags(sub)}
    argv = [sub]
    for key, value in kwargs.items():
        name = key.replace("_", "-")
        if name in _OWNED:
            raise ValueError(f"{key}: the wrapper sets --{name} itself (pass arrays, read the returned dict)")
        if name not in known:
            keywords = sorted(k.replace("-", "_") for k in known if k not in _OWNED)
            near = difflib.get_close_matches(key, keywords, n=1)
            hint = f"; did you mean {near[0]}?" if near else f"; it takes {', '.join(keywords)}"
            raise ValueError(f"{sub}() got an unexpected keyword {key}{hint}")
        if value is None or value is False:
            continue
        several = known.get(name, (None, None, None, True, False))[4]
        if value is True:
            argv.append(f"--{name}")
        elif isinstance(value, (list, tuple, np.ndarray)):
            items = [_text(v) for v in value]
            if several:
                for v in items:
                    argv += [f"--{name}", v]
            else:
                argv += [f"--{name}", ",".join(items)]
        else:
            argv += [f"--{name}", _text(value)]
    return argv


def _text(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return str(v)


def _read_record(path):
    with open(path, "rb") as f:
        return _parse_record(f.read())


def _parse_record(data):
    rows = list(csv.reader(io.StringIO(data.decode())))
    names = rows[0]
    values = np.array([[float(v) for v in r] for r in rows[1:]], dtype=np.float64).reshape(-1, len(names))
    return {n: values[:, i].copy() for i, n in enumerate(names)}


class MultiStream(Stream):
    """The streaming estimator with every gauge's strain in and every load out, always as
    lists: ``Stream`` under the earlier signature, ``MultiStream(gauge_position, beam="steel",
    strain_per_curvature=None, loads=("force",), modes=3, estimator="seed", alpha=0.5,
    noise_std=None, rate_std=None, lag=1)``, where ``rate_std`` [N/s, N m/s] gives one rate
    per load (or one for all). ``Stream`` takes the same keywords."""

    def __new__(cls, gauge_position, beam="steel", strain_per_curvature=None, loads=("force",), modes=3,
                estimator="seed", alpha=0.5, noise_std=None, rate_std=None, lag=1):
        names = [loads] if isinstance(loads, str) else list(loads)
        rates = {}
        if rate_std is not None:
            values = [float(rate_std)] if np.isscalar(rate_std) else [float(v) for v in rate_std]
            if len(values) not in (1, len(names)):
                raise ValueError(f"rate_std has {len(values)} values; give one, or one per load ({len(names)})")
            for k, name in enumerate(names):
                rates[f"{name}_rate_std"] = values[k if len(values) > 1 else 0]
        rates = {k: v for k, v in rates.items() if k in ("force_rate_std", "moment_rate_std")}
        positions = [float(gauge_position)] if np.isscalar(gauge_position) else [float(h) for h in gauge_position]
        return super().__new__(cls, beam=beam, gauge_position=positions, strain_per_curvature=strain_per_curvature,
                               loads=names, modes=modes, estimator=estimator, alpha=alpha, noise_std=noise_std,
                               lag=lag, **rates)

    def step(self, strains, dt):
        loads = super().step([float(v) for v in strains], dt)
        return loads if isinstance(loads, list) else [loads]


def design(**kwargs):
    # The library itself: the report as the command line's --json gives it.
    return json.loads(_design(**kwargs))


def simulate(**kwargs):
    # The library itself: the report as --json gives it, the record as arrays.
    text, columns = _simulate(**kwargs)
    out = json.loads(text)
    out["csv"] = columns
    return out


def invert(strain, dt=None, time=None, **kwargs):
    # The library itself, on the arrays: no files, no command line.
    y = np.ascontiguousarray(strain, dtype=np.float64)
    t = None if time is None else np.ascontiguousarray(time, dtype=np.float64)
    out, notes = _invert(y, None if dt is None else float(dt), t, **kwargs)
    for line in notes:
        _log.info(line)
    return out


def identify(force, strain, dt=None, time=None, **kwargs):
    # The library itself, on the arrays: no files, no command line.
    f = np.ascontiguousarray(force, dtype=np.float64)
    y = np.ascontiguousarray(strain, dtype=np.float64)
    t = None if time is None else np.ascontiguousarray(time, dtype=np.float64)
    return json.loads(_identify(f, y, None if dt is None else float(dt), t, **kwargs))


def compare(**kwargs):
    # The library itself: the report as --json gives it.
    return json.loads(_compare(**kwargs))


_ARRAYS = {
    "invert": [("strain", "array [1]: the strain record, 1-D; for several gauges 2-D, one row per gauge"),
               ("dt", "float [s]: the sampling period (or give time)"),
               ("time", "array [s]: the sample times, increasing (instead of dt)")],
    "identify": [("force", "array [N]: the hammer force record"),
                 ("strain", "array [1]: the strain record (2-D: one row per gauge)"),
                 ("dt", "float [s]: the sampling period (or give time)"),
                 ("time", "array [s]: the sample times (instead of dt)")],
}
_RETURNS = {
    "design": "dict: `dynfts design ... --json`.",
    "simulate": "dict: `dynfts simulate ... --json`, with the record's columns as arrays under \"csv\".",
    "invert": "dict of arrays: time [s], one per load (force [N], moment [N m]) and one "
              "<load>_quasi_static per load, as the output CSV's columns.",
    "identify": "dict: `dynfts identify ... --json`.",
    "compare": "dict: `dynfts compare ... --json`.",
}


# The tasks that call the library directly on the arrays (the others run the subcommand).
_DIRECT = {"invert", "design", "simulate", "compare", "identify"}


def _document(fn, sub):
    if sub in _DIRECT:
        head = [f"`dynfts {sub}` on numpy arrays, through the library itself (no files); returns "
                f"{_RETURNS[sub]}", "",
                "A refused argument raises ValueError naming the keyword, or the array and index.", ""]
    else:
        head = [f"Runs `dynfts {sub}` in-process; returns {_RETURNS[sub]}", "",
                "A refused argument raises ValueError with the command line's message.", ""]
    lines = head + [
             "Keyword arguments (the flags of `dynfts " + sub + "`, dashes as underscores):"]
    for name, help_text in _ARRAYS.get(sub, []):
        lines.append(f"    {name}: {help_text}")
    for long, help_text, default, takes_value, several in flags(sub):
        # The direct tasks return arrays: their plots are the caller's to draw.
        if long in _OWNED or (sub in _DIRECT and long == "plot"):
            continue
        key = long.replace("-", "_")
        kind = "list" if several else ("value" if takes_value else "bool")
        default_text = f" (default {default})" if default is not None else ""
        text = " ".join((help_text or "").split())
        lines.append(f"    {key} [{kind}]{default_text}: {text}")
    fn.__doc__ = "\n".join(lines)


for _fn, _sub in ((design, "design"), (simulate, "simulate"), (invert, "invert"),
                  (identify, "identify"), (compare, "compare")):
    _document(_fn, _sub)
