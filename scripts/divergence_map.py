"""The map of docs/divergence.md: which departure from the exact Galerkin formulation
(model.galerkin_departures) diverges in the paper's retrievals, when, and how that moves
with the modes, the retrieval's speed, the integrator and its tolerance.

    PYTHONPATH=src python scripts/divergence_map.py [--grid coarse|modes|speed|method|amplitude]
        [--only DEPARTURE ...] [--case fig7|fig8 ...] [--modes N,NL ...] [--speeds paper|fast]
        [-o TABLE.md]

Each row is one run of scenarios/fig7_retrieval.toml (orbiting) or
fig8_simplified_retrieval.toml (simplified; Fig. 9 is the same case with other modes) as
the nonlinear Galerkin model with the departure, its status (`diverged` is the model's
size criterion or a non-finite state, `left_physical_regime` the tether pushed at O),
the time it ended (orbits) and the length there, and the process CPU seconds. A row is
printed as soon as its run ends, so a long grid can be read (or stopped) as it goes.
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import tethersim  # noqa: E402
from tethersim.models.galerkin.departures import DEPARTURES  # noqa: E402
from tethersim.scenario import load_scenario  # noqa: E402

CASES = {"fig7": "scenarios/fig7_retrieval.toml", "fig8": "scenarios/fig8_simplified_retrieval.toml"}
# the paper's gains (k1, k2, k3) of the Lyapunov law, and a faster retrieval (k1 x 4)
SPEEDS = {"paper": None, "fast": [4.0, 2.0, 6.0]}
AMPLITUDES = ("50 m", "25 m")


def grid(name, departures, cases, modes=None, methods=None, exact=True, speeds=None,
         amplitudes=None):
    """(case, departure, modes, speed, method, rtol[, amplitude]) of a named grid."""
    deps = (["exact"] if exact else []) + list(departures)
    speeds = speeds or list(SPEEDS)
    amplitudes = amplitudes or AMPLITUDES
    if name == "coarse":  # every departure at (3, 3) in both cases
        return [(c, d, (3, 3), "paper", "DOP853", 1e-8) for c in cases for d in deps]
    if name == "modes":
        modes = modes or [(1, 1), (2, 1), (2, 2), (3, 3), (5, 5), (7, 7)]
        return [(c, d, m, "paper", "DOP853", 1e-8) for c in cases for d in deps for m in modes]
    if name == "speed":
        modes = modes or [(3, 3)]
        return [(c, d, m, s, "DOP853", 1e-8) for c in cases for d in deps for m in modes
                for s in speeds]
    if name == "method":
        combos = methods or [("DOP853", 1e-8), ("DOP853", 1e-10), ("LSODA", 1e-8),
                             ("Radau", 1e-8)]
        return [(c, d, (3, 3), "paper", m, r) for c in cases for d in deps for m, r in combos]
    if name == "amplitude":  # the first lateral modes' initial amplitude (the scenario's: 100 m)
        modes = modes or [(2, 1), (3, 3), (5, 5)]
        return [(c, d, m, "paper", "DOP853", 1e-8, a) for c in cases for d in deps
                for a in amplitudes for m in modes]
    raise SystemExit(f"--grid: unknown grid {name!r} (coarse, modes, speed, method, "
                     "amplitude)")


def run(case, departure, modes, speed, method, rtol, amplitude=None):
    overrides = {"model.kind": "galerkin", "model.nonlinear": True,
                 "model.lateral_modes": modes[0], "model.longitudinal_modes": modes[1],
                 "run.rtol": rtol}
    if departure != "exact":
        overrides["model.galerkin_departures"] = departure.split("+")
    if method != "DOP853" or departure != "exact":
        overrides["run.method"] = method
    if SPEEDS[speed] is not None:
        overrides["control.gains"] = SPEEDS[speed]
    if amplitude is not None:  # u (orbiting only) and w, as the scenarios' 0.1 km
        u = amplitude if case == "fig7" else "0 m"
        overrides["initial.amplitude"] = [u, "0 m", amplitude]
    sc = load_scenario(ROOT / CASES[case], overrides=overrides)
    cpu = time.process_time()
    ds = tethersim.simulate(sc)
    cpu = time.process_time() - cpu
    status = ds.attrs["status"]
    end = float(ds.attrs.get("divergence_orbits", ds.orbits.values[-1]))
    return status, end, float(ds.length.values[-1]), cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grid", default="coarse")
    ap.add_argument("--only", nargs="*", default=list(DEPARTURES),
                    help="departures (a+b for two together)")
    ap.add_argument("--case", nargs="*", default=list(CASES))
    ap.add_argument("--modes", nargs="*", help="for --grid modes and speed: N,NL ...")
    ap.add_argument("--methods", nargs="*", help="for --grid method: METHOD:RTOL ...")
    ap.add_argument("--speeds", nargs="*", choices=list(SPEEDS),
                    help="for --grid speed: paper, fast (default both)")
    ap.add_argument("--amplitudes", nargs="*", help="for --grid amplitude: '50 m' ...")
    ap.add_argument("--no-exact", action="store_true", help="leave out the exact model's rows")
    ap.add_argument("-o", "--output")
    args = ap.parse_args(argv)
    header = ("| case | departure | modes | speed | method | rtol | amplitude | status "
              "| end [orbit] | length there [km] | CPU [s] |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|")
    lines = [header]
    print(header, flush=True)
    modes = [tuple(int(k) for k in m.split(",")) for m in args.modes or []]
    methods = [(m.split(":")[0], float(m.split(":")[1])) for m in args.methods or []]
    for row in grid(args.grid, args.only, args.case, modes, methods, not args.no_exact,
                    args.speeds, args.amplitudes):
        case, dep, modes, speed, method, rtol = row[:6]
        amplitude = row[6] if len(row) > 6 else None
        status, end, length, cpu = run(case, dep, modes, speed, method, rtol, amplitude)
        line = (f"| {case} | {dep} | ({modes[0]}, {modes[1]}) | {speed} | {method} | {rtol:g} "
                f"| {amplitude or '0.1 km'} | {status} | {end:.3f} | {length / 1e3:.3f} "
                f"| {cpu:.0f} |")
        lines.append(line)
        print(line, flush=True)
    if args.output:
        Path(args.output).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
