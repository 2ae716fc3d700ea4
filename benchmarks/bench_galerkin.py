"""Galerkin model speed: right-hand side and whole runs, scipy DOP853 vs compiled DOP853.

Prints, on the machine it runs on:
1. time per right-hand side at (3, 3) and (7, 7) modes, at constant length (the
   Fig. 5 case: 20 km, Amp = (100, 1, 100) m) and with the reel (the Fig. 9 case
   under its lyapunov tension law, and a program law at -2.6 m/s): the compiled
   rhs inside a compiled loop (what the compiled integrator pays per evaluation)
   and GalerkinModel.rhs called from Python (what scipy's DOP853 pays, plus its
   own per-step overhead);
2. the Galerkin variants of scenarios/fig7_models.toml (linear and nonlinear
   (3, 3)) and fig9_modes.toml ((3, 3) and (7, 7); more with --modes 1,2,...,7):
   CPU and wall time of the whole run, to the final_length event as the
   scenario asks, on the compiled DOP853 (the default method), and of the scipy
   path (run.method = "DOP853") either whole (--full-scipy) or over a short
   window (--window orbits, default 0.05) extrapolated to the whole run by its CPU
   time per step times the compiled run's step count (the same algorithm: step
   counts within 1 %, tests/physics/test_galerkin_compiled_reel.py). The
   extrapolation came out 5 to 30 % above the whole runs (Fig. 9 (3, 3): 84.9 s
   against 64.7 s); --full-scipy gives the measured number.

The runs go through the loop of tethersim.simulation (_run_segments: segments,
events, on_event, observables at every output), timed here with their step counts.
Times are process CPU seconds of single-threaded code (BLAS pinned to one
thread): on an idle machine they equal wall time, and unlike wall time they stay
meaningful when the machine is shared (the load average is printed).

`timers()` gives bench_bead.py's GALERKIN_TIMERS: name -> make(modes) returning
(label, fn), fn() one right-hand side.

Run:  python benchmarks/bench_galerkin.py [--quick] [--full-scipy] [--window 0.05]
      [--modes 3,7]     (about 3 minutes on 2 cores; with --full-scipy about 10)
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import best_time, clock, load_average  # noqa: E402  (threads first)

import numpy as np  # noqa: E402

from tethersim import simulation
from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.galerkin.problem import compiled_problem, galerkin_rhs
from tethersim.scenario import load_variants

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def load(path, label, overrides=None):
    return dict(load_variants(SCENARIOS / path, overrides or {}))[label]


def model_of(scenario):
    return build_model(scenario, build_control(scenario))


# -- the models timed per right-hand side --------------------------------------------
def case_model(case, modes):
    """A GalerkinModel with (modes, modes) modes: "constant" (Fig. 5: 20 km, Amp =
    (100, 1, 100) m, no law), "tension" (Fig. 9: simplified system, lyapunov law),
    "program" (Fig. 7's orbiting system with a -2.6 m/s reel to 1 km)."""
    over = {"model.kind": "galerkin", "model.lateral_modes": modes,
            "model.longitudinal_modes": modes}
    if case == "constant":
        sc = load_variants(SCENARIOS / "fig5_constant_length.toml", over)[0][1]
    elif case == "tension":
        sc = load("fig9_modes.toml", "Nonlinear Galerkin (3, 3)", over)
    else:
        sc = load("fig7_models.toml", "Nonlinear Galerkin",
                  over | {"control.law": "program", "control.length_rate": "-2.6 m/s"})
    return model_of(sc)


def _compiled_loop():
    from numba import njit

    @njit
    def loop(t, y, p, out, count):
        for _ in range(count):
            galerkin_rhs(t, y, p, out)
    return loop


_LOOP = None


def compiled_loop_time(model, t=100.0):
    """CPU seconds per compiled rhs inside a compiled loop (no dispatch from Python)."""
    global _LOOP
    if _LOOP is None:
        _LOOP = _compiled_loop()
    prob = compiled_problem(model)
    y = model.initial_state()
    out = np.empty_like(y)
    _LOOP(t, y, prob.params, out, 1)
    return best_time(lambda: _LOOP(t, y, prob.params, out, 1000)) / 1000


def timers() -> dict:
    """For bench_bead.GALERKIN_TIMERS: name -> make(modes) -> (label, fn), fn() = one rhs.

    The compiled rhs is called from Python here (its dispatch, ~0.3 us, included);
    GalerkinModel.rhs is what scipy's DOP853 calls.
    """
    def make(case, compiled):
        def build(modes):
            model = case_model(case, modes)
            y = model.initial_state()
            if compiled:
                prob = compiled_problem(model)
                out = np.empty_like(y)
                p = prob.params
                return f"({modes}, {modes}) modes", lambda: galerkin_rhs(100.0, y, p, out)
            return f"({modes}, {modes}) modes", lambda: model.rhs(100.0, y)
        return build
    return {"galerkin compiled rhs, constant length": make("constant", True),
            "galerkin compiled rhs, reel (lyapunov)": make("tension", True),
            "galerkin GalerkinModel.rhs, constant length": make("constant", False),
            "galerkin GalerkinModel.rhs, reel (lyapunov)": make("tension", False)}


def rhs_section(modes_list):
    print("1. Time per right-hand side (us): compiled rhs in a compiled loop | "
          "GalerkinModel.rhs from Python")
    for modes in modes_list:
        for case, what in (("constant", "constant length (Fig. 5)"),
                           ("tension", "reel, lyapunov law (Fig. 9)"),
                           ("program", "reel, program law -2.6 m/s")):
            model = case_model(case, modes)
            y = model.initial_state()
            fast = compiled_loop_time(model)
            slow = best_time(lambda: model.rhs(100.0, y))
            print(f"  ({modes}, {modes}) {what:30s} {fast * 1e6:8.2f} | {slow * 1e6:8.2f}"
                  f"   (state {y.size}, {model.basis.order} nodes)")


# -- whole runs ------------------------------------------------------------------------
def timed_run(scenario, method):
    """simulation._run_segments on `scenario` with `method` (integrate_segment wrapped
    to count steps): dict of cpu, wall, steps, nfev, status, end time."""
    model = model_of(scenario)
    steps = [0, 0]
    real = simulation.integrate_segment

    def counting(*args, **kw):
        seg = real(*args, **kw)
        steps[0] += seg.n_steps
        steps[1] += seg.n_rhs
        return seg
    t_out = np.arange(0.0, scenario.duration, scenario.output_interval)
    t_out = np.append(t_out, scenario.duration)
    atol = scenario.run.atol if scenario.run.atol is not None else scenario.run.rtol * 1e-3
    simulation.integrate_segment = counting
    try:
        c0, w0 = clock(), time.perf_counter()
        status, _, t_end = simulation._run_segments(model, scenario, method, 0.0,
                                                    model.initial_state(), t_out, atol, None,
                                                    [], [])
        cpu, wall = clock() - c0, time.perf_counter() - w0
    finally:
        simulation.integrate_segment = real
    return {"cpu": cpu, "wall": wall, "steps": steps[0], "nfev": steps[1], "status": status,
            "t_end": t_end}


def runs_section(cases, window, full_scipy):
    print("\n2. Whole runs (CPU s; wall s in brackets; load average before each line)")
    how = "whole run" if full_scipy else (f"first {window} orbit, extrapolated by CPU per "
                                          "step x the compiled run's steps")
    print(f"   scipy DOP853 (run.method = \"DOP853\"): {how}")
    rows = []
    for path, label in cases:
        sc = load(path, label)
        assert simulation.integration_method(sc, model_of(sc)) == "DOP853-compiled"
        load_before = load_average()
        fast = timed_run(sc, "DOP853-compiled")
        orbit = 2 * np.pi / sc.physical_system().omega
        if full_scipy:
            slow = timed_run(sc, "DOP853")
            slow_cpu, note = slow["cpu"], f"{slow['steps']} steps, {slow['status']}"
        else:
            slow = timed_run(load(path, label, {"run.duration": f"{window} orbit"}), "DOP853")
            per_step = slow["cpu"] / slow["steps"]
            slow_cpu = per_step * fast["steps"]
            note = f"{per_step * 1e3:.3f} ms/step over {slow['steps']} steps, extrapolated"
        rows.append((path, label, fast, slow_cpu))
        print(f"  [{load_before}] {path} {label}: to {fast['t_end'] / orbit:.3f} orbit "
              f"({fast['status']}), {fast['steps']} steps, {fast['nfev']} rhs")
        print(f"      compiled {fast['cpu']:8.2f} ({fast['wall']:.2f})   scipy {slow_cpu:8.2f}"
              f" ({note})   speed-up {slow_cpu / fast['cpu']:.1f}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="(3, 3) only, fig7 nonlinear")
    ap.add_argument("--full-scipy", action="store_true", help="run the scipy path whole")
    ap.add_argument("--window", type=float, default=0.05, help="scipy window (orbits)")
    ap.add_argument("--modes", default="3,7", help="Fig. 9 mode counts, e.g. 1,2,3,4,5,6,7")
    args = ap.parse_args(argv)
    started = time.perf_counter()
    print(f"load average {load_average()} ({os.cpu_count()} CPUs)")
    modes = [3] if args.quick else [int(m) for m in args.modes.split(",")]
    rhs_section([3] if args.quick else [3, 7])
    cases = [("fig7_models.toml", "Nonlinear Galerkin")]
    if not args.quick:
        cases.insert(0, ("fig7_models.toml", "Linear Galerkin"))
    cases += [("fig9_modes.toml", f"Nonlinear Galerkin ({m}, {m})") for m in modes]
    runs_section(cases, args.window, args.full_scipy)
    print(f"\nwhole benchmark: {time.perf_counter() - started:.0f} s wall, "
          f"load average {load_average()}")


if __name__ == "__main__":
    sys.exit(main())
