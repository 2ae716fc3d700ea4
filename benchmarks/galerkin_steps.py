"""Where the Fig. 9 retrieval's DOP853 steps go, and what sets them.

Integrates a Fig. 9 variant with DOP853 (the compiled method's step: the same
tableau, error norm and step control, dop853.py) in a compiled loop that records,
per accepted step, t, h, l and the components of the error vector |err5_i| / sc_i
(the terms of the error norm). Prints, per 1000 s of the run: the length, steps,
mean h, the frozen-time top frequency of the model linearised at the static state
at that length (what DOP853's stability limit, |h lambda| < 3.3 on the imaginary
axis, refers to), h omega_max, and which state components carry the error norm
(share of sum (err5_i / sc_i)^2 by coordinate group and the top component), with
the largest amplitude of each longitudinal coordinate over the window.

Run:  python benchmarks/galerkin_steps.py [--modes 7] [--basis rod_modes]
      [--rtol 1e-8] [--atol 1e-11]     (the records: /tmp/galerkin_steps_BASIS_MODES.npz)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import clock, load_average  # noqa: E402  (threads first)

import numpy as np  # noqa: E402

import bench_galerkin as bg  # noqa: E402
from bench_longitudinal_basis import highest_frequency  # noqa: E402
from tethersim.integrate import dop853 as d8  # noqa: E402
from tethersim.integrate.jit import njit  # noqa: E402
from tethersim.models.galerkin.problem import compiled_problem  # noqa: E402

A8, B8, C8, E5, E3 = d8.A, d8.B, d8.C, d8.E5, d8.E3
NS = d8.N_STAGES


@njit
def _run(fun, p, t0, y0, h0, t_stop, l_stop, rtol, atol, lidx, rec, errs, yrec, max_steps):
    """DOP853 steps from (t0, y0) until t_stop or l <= l_stop; rec[k] = (t, h, l, nrej),
    errs[k] = |err5_i| / sc_i of accepted step k, yrec[k] its state. Returns the
    number of steps."""
    n = y0.size
    y = y0.copy()
    f = np.empty(n)
    fun(t0, y, p, f)
    K = np.zeros((d8.N_EXT, n))
    ytmp = np.empty(n)
    y_new = np.empty(n)
    f_new = np.empty(n)
    e5 = np.empty(n)
    e3 = np.empty(n)
    t = t0
    h_abs = h0
    k = 0
    while k < max_steps and t < t_stop and y[lidx] > l_stop:
        rejected = False
        nrej = 0
        while True:
            t_new = min(t + h_abs, t_stop)
            h = t_new - t
            K[0] = f
            for s in range(1, NS):
                d8._stage_input(y, K, s, h, ytmp)
                fun(t + C8[s] * h, ytmp, p, K[s])
            d8._combine(K, B8, NS, ytmp)
            for i in range(n):
                y_new[i] = y[i] + h * ytmp[i]
            fun(t_new, y_new, p, f_new)
            err = d8._error_norm(K, y, y_new, h, rtol, atol, e5, e3)
            if err < 1.0:
                fac = d8.MAX_FACTOR if err == 0.0 else min(d8.MAX_FACTOR,
                                                            d8.SAFETY * err ** d8.ERROR_EXPONENT)
                if rejected:
                    fac = min(1.0, fac)
                for i in range(n):
                    sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                    errs[k, i] = abs(e5[i]) / sc
                h_abs *= fac
                break
            h_abs *= max(d8.MIN_FACTOR, d8.SAFETY * err ** d8.ERROR_EXPONENT)
            rejected = True
            nrej += 1
        y[:] = y_new
        f[:] = f_new
        t = t_new
        rec[k, 0] = t
        rec[k, 1] = h
        rec[k, 2] = y[lidx]
        rec[k, 3] = nrej
        for i in range(n):
            yrec[k, i] = y[i]
        k += 1
    return k


def component_names(n, nl):
    q = (["theta", "phi"] + [f"A{i}" for i in range(1, n + 1)]
         + [f"B{i}" for i in range(1, nl + 1)] + [f"C{i}" for i in range(1, n + 1)])
    return q + ["d" + s for s in q] + ["l", "dl"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, default=7)
    ap.add_argument("--basis", default="rod_modes")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--atol", type=float, default=1e-11)
    ap.add_argument("--window", type=float, default=1000.0)
    args = ap.parse_args(argv)
    m = args.modes
    sc = bg.load("fig9_modes.toml", f"Nonlinear Galerkin ({m}, {m})",
                 {"model.longitudinal_basis": args.basis})
    model = bg.model_of(sc)
    prob = compiled_problem(model)
    y0 = model.initial_state()
    n, nl = model.basis.n, model.basis.nl
    N = model.n_coordinates
    names = component_names(n, nl)[:y0.size]
    atol = np.full(y0.size, args.atol)
    f0 = np.empty_like(y0)
    prob.rhs(0.0, y0, prob.params, f0)
    h0 = d8.initial_step(prob.rhs, prob.params, 0.0, y0, f0, sc.duration, args.rtol, atol)
    l_stop = model.control.arrival_length(-1)
    cap = 800_000
    rec = np.zeros((cap, 4))
    errs = np.zeros((cap, y0.size), dtype=np.float32)
    yrec = np.zeros((cap, y0.size), dtype=np.float32)
    print(f"load average {load_average()}; (n, nl) = ({n}, {nl}), {args.basis}, "
          f"rtol {args.rtol:g}, atol {args.atol:g}")
    c0 = clock()
    k = _run(prob.rhs, prob.params, 0.0, y0, h0, sc.duration, l_stop, args.rtol, atol, 2 * N,
             rec, errs, yrec, cap)
    print(f"{k} steps to t = {rec[k - 1, 0]:.1f} s, l = {rec[k - 1, 2]:.1f} m "
          f"({clock() - c0:.1f} s CPU, with the recording)")
    rec, errs, yrec = rec[:k], errs[:k].astype(float), yrec[:k]
    groups = {"lat (A, C)": [i for i, s in enumerate(names) if s[0] in "AC"],
              "B": [i for i, s in enumerate(names) if s[0] == "B"],
              "dlat (dA, dC)": [i for i, s in enumerate(names) if s[:2] in ("dA", "dC")],
              "dB": [i for i, s in enumerate(names) if s[:2] == "dB"],
              "l, dl": [i for i, s in enumerate(names) if s in ("l", "dl")]}
    print(f"{'t (s)':>13s} {'l (km)':>6s} {'steps':>6s} {'rej':>4s} {'h (s)':>8s} "
          f"{'w_max':>6s} {'h w_max':>7s}  error-norm share: "
          + " ".join(f"{g}" for g in groups) + "  | top components (share)")
    edges = np.arange(0.0, rec[-1, 0] + args.window, args.window)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (rec[:, 0] > a) & (rec[:, 0] <= b)
        if not sel.any():
            continue
        ln = rec[sel, 2]
        lm = float(np.median(ln))
        w = highest_frequency(sc, lm)
        h = rec[sel, 1]
        e2 = (errs[sel] ** 2).sum(axis=0)
        tot = e2.sum()
        share = [e2[idx].sum() / tot for idx in groups.values()]
        top = np.argsort(e2)[::-1][:4]
        print(f"{a:6.0f}-{b:6.0f} {lm / 1e3:6.2f} {sel.sum():6d} {int(rec[sel, 3].sum()):4d} "
              f"{h.mean():8.4f} {w:6.2f} {h.mean() * w:7.2f}  "
              + " ".join(f"{s:5.2f}" for s in share) + "  | "
              + ", ".join(f"{names[i]} {e2[i] / tot:.2f}" for i in top))
    print("largest |B_i| (m) per window:")
    ib = [i for i, s in enumerate(names) if s[0] == "B"]
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (rec[:, 0] > a) & (rec[:, 0] <= b)
        if sel.any():
            amp = np.abs(yrec[sel][:, np.array(ib)]).max(axis=0)
            print(f"{a:6.0f}-{b:6.0f} " + " ".join(f"{x:8.1e}" for x in amp))
    np.savez_compressed(f"/tmp/galerkin_steps_{args.basis}_{m}.npz", rec=rec, errs=errs,
                        names=np.array(names))


if __name__ == "__main__":
    sys.exit(main())
