"""Time per simulated orbit against N with RODAS4 (steps set by accuracy) and DOP853.

Section 7 of benchmarks/bench_bead.py (also runnable alone). The Fig. 5 state
(20 km, Amp = (100, 1, 100) m) for N = 20..640 beads, one whole orbit each, by

- RODAS4-compiled-cartesian (integrate/rodas4.py): L-stable, it damps
  the axial modes it does not resolve, so its step does not shrink with N;
- DOP853-compiled-cartesian at the same tolerance: an explicit method, its step is
  held at its stability limit for the stiffest axial mode, ~1/N, however loose
  the tolerance (section 4 of bench_bead.py).

"Fixed accuracy": each run's largest error over the whole orbit, against a
reference run of the same N (DOP853-compiled-cartesian at rtol = atol = 1e-8,
whose own error against DOP853-compiled at rtol 1e-10, atol 1e-13 is printed for
N <= 80), as a fraction of each observable's range; "T0 15s" is the error of
the shuttle tension averaged over 15 s (about the axial round trip 2 l / c), the
part of the tension that is not the axial ringing the initial state starts.

Run:  python benchmarks/bench_implicit.py [--quick]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import clock, load_average, slope  # noqa: E402  (threads first)

import numpy as np  # noqa: E402

import reference_bead as ref  # noqa: E402

from tethersim.integrate import integrate_segment  # noqa: E402

QUICK = "--quick" in sys.argv
BEADS = (20, 40, 80, 160, 320, 640) if not QUICK else (20, 40, 80)
RUNS = (("RODAS4-compiled-cartesian", 1e-4), ("RODAS4-compiled-cartesian", 1e-5),
        ("DOP853-compiled-cartesian", 1e-4))  # (method, rtol = atol)
REFERENCE = ("DOP853-compiled-cartesian", 1e-8)
OUTPUT = 5.0  # s between compared samples
OBS = ("theta", "phi", "u_mid", "w_mid", "v_end", "tension0")
MEAN = 15.0  # s: the averaging window of "T0 15s"


def observables(model, seg):
    rows = [model.observables(t, y) for t, y in zip(seg.t, seg.y)]
    return {k: np.array([r[k] for r in rows]) for k in OBS}


def run(model, method, t_end, rtol, atol, t_out=()):
    y0 = model.initial_state()
    integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), method, rtol, atol)  # compile/load
    c = clock()
    seg = integrate_segment(model.rhs, 0.0, y0, t_end, np.asarray(t_out, float), (), method,
                            rtol, atol)
    return seg, clock() - c


def errors(got, ref):
    err = {k: np.max(np.abs(got[k] - ref[k])) / np.ptp(ref[k]) for k in OBS}
    k = int(round(MEAN / OUTPUT))
    ker = np.ones(k) / k
    mean = lambda v: np.convolve(v, ker, "valid")  # noqa: E731
    err["T0 15s"] = np.max(np.abs(mean(got["tension0"]) - mean(ref["tension0"]))) \
        / np.ptp(ref["tension0"])
    return err


def per_orbit_implicit():
    print("\n## 7. Time per simulated orbit vs N with steps set by accuracy (CPU s, one whole "
          "orbit from the Fig. 5 state, tolerances rtol = atol)")
    print(f"errors: largest over the orbit against {REFERENCE[0]} at rtol = atol = "
          f"{REFERENCE[1]:g}, as a fraction of the observable's range (module doc)")
    cols = OBS + ("T0 15s",)
    print(f"{'N':>5} {'method':>26} {'tol':>6} {'steps':>7} {'s/orbit':>8} {'us/step':>8} "
          + " ".join(f"{k:>8}" for k in cols))
    rows = {r: [] for r in RUNS}
    for n in BEADS:
        model, _, _ = ref.fig5_chain(n)
        orbit = model.system.orbit_period
        t_out = np.arange(0.0, orbit, OUTPUT)
        seg, cpu = run(model, REFERENCE[0], orbit, REFERENCE[1], REFERENCE[1], t_out)
        reference = observables(model, seg)
        if n <= 80:
            tight = observables(model, run(model, "DOP853-compiled", orbit, 1e-10, 1e-13,
                                           t_out)[0])
            err = errors(reference, tight)
            print(f"{n:>5} {'(reference)':>26} {REFERENCE[1]:>6g} {seg.n_steps:>7} {cpu:>8.2f} "
                  f"{cpu / seg.n_steps * 1e6:>8.1f} " + " ".join(f"{err[k]:>8.1e}" for k in cols))
        for method, tol in RUNS:
            seg, cpu = run(model, method, orbit, tol, tol, t_out)
            err = errors(observables(model, seg), reference)
            rows[(method, tol)].append((n, seg.n_steps, cpu))
            print(f"{n:>5} {method:>26} {tol:>6g} {seg.n_steps:>7} {cpu:>8.2f} "
                  f"{cpu / seg.n_steps * 1e6:>8.1f} " + " ".join(f"{err[k]:>8.1e}" for k in cols))
    print()
    for (method, tol), r in rows.items():
        r = np.array(r, float)
        sel = r[:, 0] >= 40
        print(f"{method} at {tol:g}: exponent N = 40..{int(r[-1, 0])}: time per orbit "
              f"{slope(r[sel, 0], r[sel, 2]):.2f} (target <= 1.3), steps per orbit "
              f"{slope(r[sel, 0], r[sel, 1]):.2f}")
    a = np.array(rows[RUNS[0]])
    b = np.array(rows[RUNS[2]])
    print("time per orbit, RODAS4 / DOP853 at the same tolerance: "
          + ", ".join(f"N = {int(n)}: {x / y:.2f}" for n, x, y in zip(a[:, 0], a[:, 2], b[:, 2])))
    return rows


if __name__ == "__main__":
    started = time.perf_counter()
    print(f"# bench_implicit.py  {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; "
          f"load average {load_average()}")
    per_orbit_implicit()
    print(f"\ntotal {time.perf_counter() - started:.0f} s")
