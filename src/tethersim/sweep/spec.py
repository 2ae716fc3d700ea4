"""Sweep files: a base scenario plus what varies, parsed and validated up front.

A sweep file (TOML)::

    name = "beads"                                  # optional; default: the file's stem
    description = "bead-count convergence"          # optional
    scenario = "../scenarios/fig7_retrieval.toml"   # required; relative to this file

    [set]                     # optional: overrides applied to every run
    "run.duration" = "0.5 orbit"

    [grid]                    # optional: the Cartesian product of these lists
    "model.beads" = [10, 20, 40]

    [random]                  # optional: `count` samples drawn with `seed`
    seed = 1
    count = 20
    [random.keys]
    "initial.theta" = { uniform = ["-5 deg", "5 deg"] }
    "model.beads" = { choice = [10, 20] }
    # a list-valued key: one entry per component, each a range or a fixed value
    "initial.amplitude" = [{ uniform = ["-0.1 km", "0.1 km"] }, "0 km",
                           { uniform = ["-0.1 km", "0.1 km"] }]

    [measures]                # optional
    window = 0.25             # the last fraction of each run the measures look at

Keys are dotted scenario keys (quoted, or written as TOML sub-tables). With both
[grid] and [random], every grid point gets the same `count` samples (common
random numbers). Every run is validated as a scenario before anything is
written; any error is a SweepError with a one-line message.
"""
from __future__ import annotations

import hashlib
import itertools
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..scenario import ScenarioError, load_scenario
from ..units import registry

TOP_KEYS = {"name", "description", "scenario", "set", "grid", "random", "measures"}
DISTRIBUTIONS = {"uniform", "choice"}


class SweepError(ValueError):
    """A sweep file that cannot be run; the message is one line."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: an ordinary scenario and the values that identify it."""

    index: int
    run_id: str
    varied: dict[str, Any]      # summary column -> value (SI float for a quantity)
    overrides: dict[str, Any]   # dotted key -> TOML value applied to the base scenario
    scenario_toml: str          # the resolved scenario, runnable with `tethersim run`

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.scenario_toml.encode()).hexdigest()


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    name: str
    description: str
    base: Path
    runs: tuple[RunSpec, ...]
    columns: tuple[str, ...]    # the varied columns, in order
    window: float = 0.25
    text: str = field(default="", repr=False)


# -- helpers ---------------------------------------------------------------------------
def _flatten(table: dict, where: str, leaf=lambda v: not isinstance(v, dict), prefix=""):
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if leaf(v):
            out[key] = v
        elif isinstance(v, dict):
            out.update(_flatten(v, where, leaf, key + "."))
        else:
            raise SweepError(f"{where}.{key}: unexpected value {v!r}")
    return out


_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _si(value):
    """A summary value: a quantity string in SI base units, anything else as is."""
    if isinstance(value, str) and _NUMBER.match(value):
        try:
            q = registry().Quantity(value)
            return float(q.to_base_units().magnitude)
        except Exception:
            return value
    return value


def _columns(key: str, value) -> dict:
    if isinstance(value, list):
        return {f"{key}[{i}]": _si(v) for i, v in enumerate(value)}
    return {key: _si(value)}


# -- random distributions --------------------------------------------------------------
class _Uniform:
    def __init__(self, where, bounds):
        if not (isinstance(bounds, list) and len(bounds) == 2):
            raise SweepError(f"{where}: uniform takes [low, high], got {bounds!r}")
        lo, hi = bounds
        if all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bounds):
            self.lo, self.hi, self.unit = float(lo), float(hi), ""
        elif all(isinstance(b, str) for b in bounds):
            m = _NUMBER.match(lo)
            if not m:
                raise SweepError(f"{where}: cannot read {lo!r} as a quantity")
            ureg = registry()
            try:
                qlo, qhi = ureg.Quantity(lo), ureg.Quantity(hi)
            except Exception:
                raise SweepError(f"{where}: cannot read {bounds!r} as quantities") from None
            if qlo.dimensionality != qhi.dimensionality:
                raise SweepError(f"{where}: {lo!r} and {hi!r} have different units")
            self.unit = m.group(2)
            self.lo = float(m.group(1))
            self.hi = float(qhi.to(qlo.units).magnitude)
        else:
            raise SweepError(f"{where}: uniform bounds must both be numbers or both "
                             f"quantities such as \"1 km\", got {bounds!r}")
        if not (np.isfinite(self.lo) and np.isfinite(self.hi)):
            raise SweepError(f"{where}: uniform bounds must be finite, got {bounds!r}")
        if self.lo > self.hi:
            raise SweepError(f"{where}: uniform range has low > high ({bounds!r})")

    def draw(self, rng):
        x = self.lo + (self.hi - self.lo) * float(rng.random())
        return f"{x!r} {self.unit}" if self.unit else x


class _Choice:
    def __init__(self, where, options):
        if not (isinstance(options, list) and options):
            raise SweepError(f"{where}: choice takes a non-empty list, got {options!r}")
        self.options = options

    def draw(self, rng):
        return self.options[int(rng.integers(len(self.options)))]


class _Fixed:
    def __init__(self, value):
        self.value = value

    def draw(self, rng):
        return self.value


def _distribution(where, spec, allow_fixed):
    if isinstance(spec, dict):
        if len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
            raise SweepError(f"{where}: expected {{ uniform = [low, high] }} or "
                             f"{{ choice = [...] }}, got {spec!r}")
        kind, arg = next(iter(spec.items()))
        return _Uniform(where, arg) if kind == "uniform" else _Choice(where, arg)
    if allow_fixed:
        return _Fixed(spec)
    raise SweepError(f"{where}: expected {{ uniform = [low, high] }}, {{ choice = [...] }} "
                     f"or a list of per-component entries, got {spec!r}")


def _random_keys(random: dict):
    for k in random:
        if k not in ("seed", "count", "keys"):
            raise SweepError(f"random.{k}: unknown key (expected seed, count, keys)")
    seed, count = random.get("seed"), random.get("count")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise SweepError(f"random.seed: expected a non-negative integer, got {seed!r}")
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise SweepError(f"random.count: expected a positive integer, got {count!r}")
    keys = random.get("keys")
    if not isinstance(keys, dict) or not keys:
        raise SweepError("random.keys: expected a table of keys to sample")
    # a table of tables is a namespace (initial.theta); a table holding values is a
    # distribution ({ uniform = [...] })
    is_leaf = lambda v: not isinstance(v, dict) or not all(isinstance(x, dict) for x in v.values())  # noqa: E731
    dists = {}
    for key, spec in _flatten(keys, "random.keys", is_leaf).items():
        where = f"random.keys.{key}"
        if isinstance(spec, list):
            dists[key] = [_distribution(f"{where}[{i}]", s, True) for i, s in enumerate(spec)]
        else:
            dists[key] = _distribution(where, spec, False)
    rng = np.random.default_rng(seed)
    samples = []
    for _ in range(count):
        sample = {}
        for key, d in dists.items():
            sample[key] = [c.draw(rng) for c in d] if isinstance(d, list) else d.draw(rng)
        samples.append(sample)
    return samples


# -- the sweep file --------------------------------------------------------------------
def load_sweep(path, overrides: dict | None = None) -> SweepSpec:
    """Read and validate a sweep file: every run is checked as a scenario.

    overrides: scenario keys set for every run on top of the file's [set] (the
    command line's --set); a key the file varies cannot be overridden.
    """
    path = Path(path)
    if not path.is_file():
        raise SweepError(f"sweep file not found: {path}")
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SweepError(f"{path}: not valid TOML ({err})") from None
    for k in data:
        if k not in TOP_KEYS:
            raise SweepError(f"{k}: unknown key (a sweep file has {', '.join(sorted(TOP_KEYS))})")
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise SweepError(f"name: expected letters, digits, '_', '.', '-', got {name!r}")
    if not isinstance(data.get("scenario"), str):
        raise SweepError("scenario: the base scenario file (a path relative to the sweep file) is required")
    base = (path.parent / data["scenario"]).resolve()
    if not base.is_file():
        raise SweepError(f"scenario: base scenario not found: {data['scenario']} ({base})")
    fixed = _flatten(_table(data, "set"), "set") | dict(overrides or {})
    grid = _flatten(_table(data, "grid"), "grid")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SweepError(f"grid.{key}: expected a non-empty list of values, got {values!r}")
    samples = _random_keys(data["random"]) if "random" in data else [{}]
    measures = _table(data, "measures")
    for k in measures:
        if k != "window":
            raise SweepError(f"measures.{k}: unknown key (expected window)")
    window = measures.get("window", 0.25)
    if not isinstance(window, (int, float)) or isinstance(window, bool) or not 0 < window <= 1:
        raise SweepError(f"measures.window: expected a fraction in (0, 1], got {window!r}")
    overlap = set(grid) & set(samples[0])
    if overlap:
        raise SweepError(f"{sorted(overlap)[0]}: in both [grid] and [random.keys]")
    varied = set(grid) | set(samples[0])
    for key in overrides or {}:
        if key in varied:
            raise SweepError(f"--set {key}: the sweep varies this key")
    if overrides:  # recorded with the sweep (out/sweep.toml) so that it can be repeated
        text += "\n# --set on the command line:\n" + "".join(
            f"# {k} = {v!r}\n" for k, v in overrides.items())
    points = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    runs, columns = [], {}
    n_total = len(points) * len(samples)
    width = max(4, len(str(n_total - 1)))
    for index, (point, sample) in enumerate(itertools.product(points, samples)):
        run_id = f"run-{index:0{width}d}"
        varied = point | sample
        what = ", ".join(f"{k} = {v}" for k, v in varied.items())
        overrides = fixed | varied | {
            "name": f"{name}-{run_id}",
            "description": f"sweep {name}, {run_id}" + (f": {what}" if what else "")
                           + f" (base: {base.name})"}
        try:
            sc = load_scenario(base, overrides)
        except ScenarioError as err:
            where = ", ".join(f"{k}={v!r}" for k, v in varied.items())
            raise SweepError(f"{err}" + (f" (in {run_id}: {where})" if where else "")) from None
        cols = {}
        for k, v in varied.items():
            cols.update(_columns(k, v))
        columns.update(dict.fromkeys(cols))
        runs.append(RunSpec(index, run_id, cols, overrides, sc.source))
    return SweepSpec(path.resolve(), name, str(data.get("description", "")), base, tuple(runs),
                     tuple(columns), float(window), text)


def _table(data, key) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise SweepError(f"{key}: expected a table, got {value!r}")
    return value
