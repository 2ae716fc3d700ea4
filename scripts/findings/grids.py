"""The sweeps behind docs/findings.md: base scenarios, axes and declared measures.

Each sweep is written as an ordinary sweep file (results/findings/sweeps/NAME.toml) and
run with tethersim.sweep.run_sweep, so any of its runs can be rerun alone with
`tethersim run results/findings/NAME/runs/run-k.toml`.
"""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
ORBIT = ROOT / "scenarios" / "fig7_retrieval.toml"
SIMPLIFIED = ROOT / "scenarios" / "fig8_simplified_retrieval.toml"
ORBIT_MODELS = ROOT / "scenarios" / "fig7_models.toml"

# The measures every summary holds (tethersim.analysis.named) and one of our own.
MEASURES = ["end", "arrival", "final_length", "peak_reel_rate", "peak_libration",
            "lateral_amplitude", "start_amplitude", "amplitude_ratio", "arrival_amplitude", "skip_rope",
            "frequencies", f"{HERE / 'measures.py'}:foreshortening"]
WINDOW = 0.15  # first / last fraction of a run: > 1 lateral period at 20 km and at l_f

# the law's (k1, k2, k3) with k2 = 2 sqrt(k1): a critically damped approach to l_f at
# sqrt(k1) Omega (docs/control.md), slower to faster; the paper's (1, 2, 6) in the middle
GAINS = {"coarse": [[0.25, 1.0, 6.0], [1.0, 2.0, 6.0], [4.0, 4.0, 6.0]],
         "fine": [[0.25, 1.0, 6.0], [0.5625, 1.5, 6.0], [1.0, 2.0, 6.0], [2.25, 3.0, 6.0],
                  [4.0, 4.0, 6.0]]}
FINAL = {"coarse": ["1 km", "2 km", "4 km"], "fine": ["1 km", "1.5 km", "2 km", "3 km", "4 km"]}
A_OUT = {"coarse": ["0.01 km", "0.03 km", "0.1 km"],
         "fine": ["0.01 km", "0.02 km", "0.03 km", "0.05 km", "0.1 km"]}
A_IN = {"coarse": ["0 km", "0.03 km", "0.1 km"],
        "fine": ["0 km", "0.01 km", "0.03 km", "0.05 km", "0.1 km"]}
# the bead chain of the maps: method -> (count at 20 km, the convergence check's count).
# anchor: whole springs reeled in (4 of 80 beads left at 1 km); remesh: links split to
# keep the count to the end (docs/bead_model.md section 10), at the count chosen by the
# count check below (docs/findings.md section 1 gives its numbers).
METHODS = {"anchor": (80, 160), "remesh": (40, 80)}
# the remesh count check: the check grid's cases at each of these counts
COUNTS = [20, 40, 80]


def chain(method: str, beads: int | None = None) -> dict:
    """The keys of the maps' bead chain: `method` (anchor, remesh) at `beads` (default:
    the method's count in METHODS)."""
    if method not in METHODS:
        raise ValueError(f"method: unknown bead method {method!r} (known: {', '.join(METHODS)})")
    keys = {"model.beads": METHODS[method][0] if beads is None else beads}
    if method != "anchor":  # the scenarios' own method: the anchor maps' files unchanged
        keys["model.retrieval_method"] = method
    return keys


def sweeps(level: str, method: str = "anchor") -> dict[str, dict]:
    """name -> {base, set, grid}: every sweep of the maps at `level` (coarse, fine) with
    the bead chain of `method` (anchor, remesh); for remesh also the count check
    (count_N: the check grid at N beads, for N in COUNTS)."""
    gains, final = GAINS[level], FINAL[level]
    check_gains = GAINS["coarse"]
    check_beads = METHODS[method][1]
    orbit_set = chain(method) | {"run.duration": "3 orbit"}
    simplified_set = {"model.kind": "bead"} | chain(method) | {"run.duration": "3 orbit"}
    out = _sweeps(level, gains, final, check_gains, check_beads, orbit_set, simplified_set)
    if method != "anchor":
        for n in COUNTS:
            if n in METHODS[method]:
                continue  # the maps' own runs (orbit_check and the *_speed sweeps) hold it
            for name, base, set_ in (("orbit", ORBIT, orbit_set),
                                     ("simplified", SIMPLIFIED, simplified_set)):
                out[f"{name}_count_{n}"] = dict(base=base, set=set_ | {"model.beads": n}, grid={
                    "control.gains": check_gains, "control.final_length": ["1 km"]})
    return out


def _sweeps(level, gains, final, check_gains, check_beads, ORBIT_SET, SIMPLIFIED_SET):
    # the variable-mass attempts are the same for every method
    vm_set = {"model.beads": METHODS["anchor"][0], "run.duration": "3 orbit",
              "model.retrieval_method": "variable_mass", "control.rate_filter": "14.5 s"}
    return {
        # skip-rope over the initial lateral amplitudes (out of plane u, in plane w)
        "orbit_amplitudes": dict(base=ORBIT, set=ORBIT_SET, grid={
            "initial.amplitude": [[a, "0 km", b] for a in A_OUT[level] for b in A_IN[level]]}),
        # ... over the initial libration (the start's phase: the scenario has no modal
        # phase key, its lateral shape starts at rest)
        "orbit_libration": dict(base=ORBIT, set=ORBIT_SET, grid={
            "initial.theta": ["-10 deg", "0 deg", "10 deg"],
            "initial.phi": ["0 deg", "5 deg"]}),
        # ... over retrieval speed and final length
        "orbit_speed": dict(base=ORBIT, set=ORBIT_SET, grid={
            "control.gains": gains, "control.final_length": final}),
        # the simplified system over the same axes (planar: in-plane amplitude only)
        "simplified_amplitudes": dict(base=SIMPLIFIED, set=SIMPLIFIED_SET, grid={
            "initial.amplitude": [["0 km", "0 km", b] for b in A_IN[level] if b != "0 km"]}),
        "simplified_speed": dict(base=SIMPLIFIED, set=SIMPLIFIED_SET, grid={
            "control.gains": gains, "control.final_length": final}),
        # the variable-mass chain (N beads to the end) on the Fig. 7 retrieval, within its
        # bounds (docs/bead_model.md section 9: at most 45 beads, a rate lag >= 14.2 s for 3 orbits)
        "variable_mass": dict(base=ORBIT, set=vm_set, grid={"model.beads": [20, 40], "model.slack": [False, True]}),
        # the mechanism of the attenuation: the Galerkin (3, 3) model without and with the
        # lateral contribution to the strain (foreshortening), over two amplitudes
        "simplified_galerkin": dict(base=SIMPLIFIED, set={"model.kind": "galerkin",
                                                          "run.duration": "3 orbit"}, grid={
            "model.nonlinear": [False, True],
            "initial.amplitude": [["0 km", "0 km", "0.03 km"], ["0 km", "0 km", "0.1 km"]]}),
        "orbit_galerkin": dict(base=ORBIT_MODELS, set={"model.kind": "galerkin",
                                                       "run.duration": "3 orbit"}, grid={
            "model.nonlinear": [False, True],
            "initial.amplitude": [["0.01 km", "0 km", "0 km"], ["0.1 km", "0 km", "0.1 km"]]}),
        # convergence of the measures in the bead count: runs of the *_speed sweeps again
        # at the check's count (l_f = 1 km, the fewest beads left at the end)
        "orbit_check": dict(base=ORBIT, set=ORBIT_SET | {"model.beads": check_beads}, grid={
            "control.gains": check_gains, "control.final_length": ["1 km"]}),
        "simplified_check": dict(base=SIMPLIFIED, set=SIMPLIFIED_SET | {"model.beads": check_beads},
                                 grid={"control.gains": check_gains,
                                       "control.final_length": ["1 km"]}),
    }


def _toml(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def sweep_text(name: str, sweep: dict) -> str:
    lines = [f'name = "{name}"', f"scenario = {_toml(str(sweep['base']))}", "", "[set]"]
    lines += [f'"{k}" = {_toml(v)}' for k, v in sweep["set"].items()]
    lines += ["", "[grid]"] + [f'"{k}" = {_toml(v)}' for k, v in sweep["grid"].items()]
    lines += ["", "[measures]", f"window = {WINDOW}", f"include = {_toml(MEASURES)}", ""]
    return "\n".join(lines)
