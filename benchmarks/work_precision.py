"""Work against precision: error against CPU time over a range of tolerances, for every
integration path, on the paper's cases, beside the plain implementation.

Cases (each path at each tolerance, rtol = tol, atol = tol x 1e-3 as the scenarios):
- fig5-80, fig5-320: Fig. 5 constant length (20 km, Amp = (100, 1, 100) m), 80 and 320
  beads, 0.2 orbit, outputs every 10 s. Error: the largest bead-position error (any
  bead, any component, any output) over L = 20 km, against a tight run
  (DOP853-compiled, rtol 1e-12, atol 1e-15). Plain: reference_bead.py (Cartesian
  numpy, solve_ivp DOP853).
- fig7: the Fig. 7 retrieval (80 beads, lyapunov law), its first 2000 s (the ramp
  and the first bead removals, not the whole run). Error: the largest error of the
  length l and of u(l/2) over L, against DOP853-compiled at rtol 1e-11. Plain:
  reference_retrieval.py (restarted at each event).
- fig8-bead, fig8-galerkin: the Fig. 8 simplified retrieval, 40 beads and nonlinear
  Galerkin (3, 3), first 2000 s. Error: the largest error of l and of w(l/2) over L,
  against the same model at rtol 1e-11. Plain: reference_simplified.py (the bead
  chain in uniform gravity, restarted at each event) and reference_galerkin.py (the
  Galerkin equations written from the paper's weak form, numpy quadrature). The
  Galerkin case runs its default v basis (Legendre) and the paper's monomials of the
  same span (MONOMIAL).

CPU is process time of single-threaded code; each point is the best of `repeat`
runs (one for runs over 2 s; up to 15 while they take under 5 s together: _best);
the first compiled call of a process is made before.
Ratios at equal accuracy interpolate log CPU against log error along each path's
lower envelope.

Run:  python benchmarks/work_precision.py [CASE ...] [--quick]   (writes
      benchmarks/work_precision_CASE.png and prints the tables)
      python benchmarks/work_precision.py --from-log OUT.txt ...   (the same from a log)
      --paths=plain,DOP853-compiled: only the paths whose names start so
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import clock, load_average, machine  # noqa: E402,F401  (threads first)

import numpy as np  # noqa: E402

HERE = Path(__file__).parent
SCENARIOS = HERE.parent / "scenarios"
PLAIN = "plain (numpy + solve_ivp DOP853)"
SCIPY = ("DOP853", "Radau", "LSODA")
VECTORS = "DOP853-compiled-vectors"  # the bead chain's default path
# the bead chain's default at a fixed reel (docs/integrators.md): RKN4 from rtol 1e-3 up,
# RKN12 below (integrate/compiled.py, second_order_method)
RKN = "default (RKN4 / RKN12)"


def method_of(path, tol):
    """The integrate_segment method of a path at tol (the default's depends on tol)."""
    if path == RKN:
        from tethersim.integrate.compiled import second_order_method
        return second_order_method("inertial", tol)
    return path
# the Galerkin model's DOP853-compiled with model.longitudinal_basis = "monomial" (the
# paper's xi^i; the default, Legendre, spans the same: docs/galerkin_model.md 5a)
MONOMIAL = "DOP853-compiled, monomial basis"
ONLY: tuple = ()  # --paths=a,b: only the paths whose names start so (and the tight run)


def _selected(paths):
    return {k: v for k, v in paths.items() if not ONLY or k.startswith(ONLY)}


def stamp():
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()) + f", load {load_average()}"


# --------------------------------------------------------------------- tables, ratios

def envelope(rows):
    """(log10 error, log10 CPU) of the points no other point beats on both, by error."""
    pts = sorted((e, c) for _, c, e in rows if e > 0 and np.isfinite(e))
    front, best = [], np.inf
    for e, c in pts:  # ascending error: keep a point only if cheaper than all more accurate
        if c < best:
            front.append((e, c))
            best = c
    return np.log10([p[0] for p in front]), np.log10([p[1] for p in front])


def cpu_at(rows, error, slack=0.1):
    """CPU s at `error` by log-log interpolation along the envelope (None outside it by
    more than `slack` decades; within that, the envelope's end)."""
    le, lc = envelope(rows)
    x = np.log10(error)
    if le.size < 2 or x < le.min() - slack or x > le.max() + slack:
        return None
    return float(10 ** np.interp(x, le, lc))


def ratios(results, default, others):
    """{other: [(error, CPU other / CPU default)]} at each point of the other path's
    envelope whose error the default path also reaches (its CPU interpolated there)."""
    out = {}
    for other in others:
        le, lc = envelope(results[other])
        rows = []
        for e, c in zip(10 ** le, 10 ** lc):
            d = cpu_at(results[default], e)
            if d is not None:
                rows.append((float(e), float(c) / d))
        out[other] = rows
    return out


def read_log(path):
    """{case: {path: [(tol, CPU s, error)]}} from this script's progress lines (a run
    stopped part way keeps the points it printed)."""
    import re
    cases, case = {}, None
    for line in Path(path).read_text().splitlines():
        if line.startswith("## "):
            case = line[3:].split(":")[0]
            cases[case] = {}
        m = re.match(r"  (\S.*?) ([0-9.e+-]+): ([0-9.]+) s, ([0-9.e+-]+)$", line)
        if case and m:
            cases[case].setdefault(m.group(1), []).append(
                tuple(float(m.group(k)) for k in (2, 3, 4)))
    return cases


def print_table(results, setting="tol"):
    print(f"{'path':>36} {setting:>9} {'CPU s':>9} {'error':>10}")
    for path, rows in results.items():
        for s, c, e in rows:
            print(f"{path:>36} {s:>9.3g} {c:>9.3f} {e:>10.2e}")


def print_ratios(rat, default="DOP853-compiled"):
    print(f"CPU of each path over {default}'s at the same error (at the path's points; "
          f"{default}'s CPU interpolated log-log):")
    for other, rows in rat.items():
        cells = ", ".join(f"{e:.1e}: {r:.3g}x" for e, r in rows) or "no common error range"
        print(f"  {other:>36}  {cells}")


def plot(results, title, path, ylabel="error"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for name, rows in results.items():  # in the order of the tolerances
        ax.loglog([r[1] for r in rows], [r[2] for r in rows], "o-", ms=3.5, label=name)
    ax.set_xlabel("CPU s (single thread)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


# --------------------------------------------------------------------- runs

def _best(fn, repeat, budget=5.0, most=15):
    """(result, best CPU s): fn() run `repeat` times while a run stays under ~2 s, and
    again (up to `most` runs) while all of them stay under `budget` s: on a shared
    machine a slow spell outlasts a short run, and the best of three can miss it."""
    res, best, spent = None, np.inf, 0.0
    for k in range(most):
        c0 = clock()
        res = fn()
        cpu = clock() - c0
        best, spent = min(best, cpu), spent + cpu
        if best > 2.0 or (k + 1 >= repeat and spent + best > budget):
            break
    return res, best


def fig5_positions(model, seg):
    return np.array([model.bead_states(y)[0] for y in seg.y])


def fig5_case(beads, orbits=0.2, repeat=3, quick=False):
    import reference_bead as ref
    from tethersim.integrate import integrate_segment

    model, pos, vel = ref.fig5_chain(beads)
    s = model.system
    t_end = orbits * s.orbit_period
    t_out = np.append(np.arange(0.0, t_end, 10.0), t_end)
    y0 = model.initial_state()
    big_l = float(np.sum(model.chain.rest_lengths()))

    def tethersim(method, tol, atol=None):
        atol = tol * 1e-3 if atol is None else atol
        seg = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, (), method, tol, atol)
        return fig5_positions(model, seg)

    for m in ("RKN12-compiled", "RKN4-compiled", VECTORS, "DOP853-compiled",
              "DOP853-compiled-cartesian", "RODAS4-compiled-cartesian"):
        integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), m, 1e-6, 1e-9)  # compile outside
    tight = tethersim("DOP853-compiled", 1e-12, 1e-15)

    def err(p):
        return float(np.max(np.abs(p - tight))) / big_l

    masses, rest = model.chain.masses(), model.chain.rest_lengths()

    def plain(tol):
        sol, _ = ref.integrate(pos, vel, masses, rest, s.axial_stiffness, s.omega, t_end, t_out,
                               tol, tol * 1e-3)
        n = masses.size
        return sol.y[:3 * n].T.reshape(-1, n, 3)

    big = beads >= 320
    paths = {
        RKN: (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
        VECTORS: (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11),
        "DOP853-compiled": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11),
        "DOP853-compiled-cartesian": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
        "RODAS4-compiled-cartesian": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7),
        PLAIN: (1e-4, 1e-5, 1e-6, 1e-7, 1e-8) if big else (1e-4, 1e-5, 1e-6, 1e-7, 1e-8,
                                                           1e-9, 1e-10),
    }
    if not big:  # scipy's loop on BeadModel.rhs: ~1 ms a step, left out at 320 beads
        paths |= {"DOP853": (1e-4, 1e-6), "Radau": (1e-4,), "LSODA": (1e-4,)}
    if quick:
        paths = {k: v[::3] for k, v in paths.items()}
    results = {}
    for path, tols in _selected(paths).items():
        rows = []
        for tol in tols:
            fn = (lambda: plain(tol)) if path == PLAIN else (
                lambda: tethersim(method_of(path, tol), tol))
            p, cpu = _best(fn, repeat if path not in SCIPY else 1)
            rows.append((tol, cpu, err(p)))
            print(f"  {path} {tol:g}: {cpu:.3f} s, {rows[-1][2]:.2e}", flush=True)
        results[path] = rows
    return results


def reel_loop(model, method, t_end, tol, atol, t_out, keys):
    """simulation._run_segments, less the Dataset: {key: array over the outputs, 't'}."""
    from tethersim.integrate import integrate_segment

    t, y = 0.0, model.initial_state()
    outs = np.asarray(t_out, float)
    samples = []
    while True:
        seg = integrate_segment(model.rhs, t, y, t_end, outs, model.events(), method, tol,
                                atol, model.diverged)
        samples.extend([(ts, model.observables(ts, ys)) for ts, ys in zip(seg.t, seg.y)])
        t, y = seg.t_end, seg.y_end
        if seg.status != "event":
            break
        outcome = model.apply_event(seg.event, t, y)
        if outcome.state is None:
            break
        y = outcome.state
        outs = outs[outs > t]
    return {"t": np.array([s[0] for s in samples])} | {
        k: np.array([s[1][k] for s in samples]) for k in keys}


def _obs_error(a, b, keys, big_l):
    _, ia, ib = np.intersect1d(np.round(a["t"], 6), np.round(b["t"], 6), return_indices=True)
    return max(float(np.max(np.abs(a[k][ia] - b[k][ib]))) for k in keys) / big_l


def reel_case(scenario, overrides, keys, t_end, plain=None, repeat=3, quick=False,
              galerkin=False):
    import tethersim
    from tethersim.control import build_control
    from tethersim.models import build_model

    ov = dict(overrides) | {"run.duration": f"{t_end} s", "run.stop_at_final_length": True}
    sc = tethersim.load_scenario(SCENARIOS / scenario, ov)
    t_out = np.arange(0.0, t_end, 10.0)
    big_l = float(sc.initial.length)

    monomial = tethersim.load_scenario(SCENARIOS / scenario,
                                       ov | {"model.longitudinal_basis": "monomial"}) \
        if galerkin else None

    def run(method, tol, atol=None):
        atol = tol * 1e-3 if atol is None else atol
        case = sc
        if method == MONOMIAL:  # the same method on the same span in the paper's basis
            case, method = monomial, "DOP853-compiled"
        return reel_loop(build_model(case, build_control(case)), method, t_end, tol, atol,
                         t_out, keys)

    methods = ("DOP853-compiled", MONOMIAL) if galerkin else (
        VECTORS, "DOP853-compiled", "DOP853-compiled-cartesian", "RODAS4-compiled-cartesian")
    for m in methods:
        run(m, 1e-4)  # compile / cache load outside the timing
    tight = run("DOP853-compiled", 1e-11)
    # from rtol 1e-3: the plain reference's loosest runs (rtol 1e-3 to 1e-5) are at 1e-6
    # to 3e-5 of L, where the default needs rtol 1e-3 to be as loose
    paths = {"DOP853-compiled": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)}
    if galerkin:
        paths[MONOMIAL] = paths["DOP853-compiled"]
    else:
        paths = {VECTORS: paths["DOP853-compiled"]} | paths
        paths |= {"DOP853-compiled-cartesian": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9),
                  "RODAS4-compiled-cartesian": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)}
    # scipy's loop: ~1.4 ms a step on the bead chain with a law, so few points there
    paths |= ({"DOP853": (1e-4, 1e-6, 1e-8), "Radau": (1e-4, 1e-5, 1e-6),
               "LSODA": (1e-4, 1e-6, 1e-8)} if galerkin else
              {"DOP853": (1e-4, 1e-6), "Radau": (1e-4,), "LSODA": (1e-4,)})
    if plain is not None:
        paths[PLAIN] = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
    if quick:
        paths = {k: v[::3] for k, v in paths.items()}
    results = {}
    for path, tols in _selected(paths).items():
        rows = []
        for tol in tols:
            fn = (lambda: plain(t_end, t_out, tol)) if path == PLAIN else (
                lambda: run(path, tol))
            try:
                o, cpu = _best(fn, repeat if path not in SCIPY else 1)
            except RuntimeError as err:  # a run that fails gives no point
                print(f"  {path} {tol:g}: failed ({err})", flush=True)
                continue
            rows.append((tol, cpu, _obs_error(o, tight, keys, big_l)))
            print(f"  {path} {tol:g}: {cpu:.3f} s, {rows[-1][2]:.2e}", flush=True)
        results[path] = rows
    return results


def fig7_plain(t_end, t_out, tol):
    import reference_retrieval as rref
    z0, seg, p, _, _ = rref.fig7_setup(80, {"run.duration": f"{t_end} s"})
    res = rref.retrieve(z0, seg, p, t_end, t_out, tol, tol * 1e-3)
    return {"t": np.asarray(res["t"])} | {k: np.asarray(v) for k, v in res["obs"].items()}


def fig8_bead_plain(t_end, t_out, tol):
    import reference_simplified as rs
    res = rs.retrieve(40, t_end, t_out, tol, tol * 1e-3)
    return {"t": np.asarray(res["t"])} | {k: np.asarray(v) for k, v in res["obs"].items()}


def fig8_galerkin_plain(t_end, t_out, tol):
    import reference_galerkin as rg
    return rg.retrieve(t_end, t_out, tol, tol * 1e-3)


CASES = {
    "fig5-80": (lambda q: fig5_case(80, quick=q), "Fig. 5, 80 beads, 0.2 orbit",
                "largest bead-position error / L"),
    "fig5-320": (lambda q: fig5_case(320, quick=q), "Fig. 5, 320 beads, 0.2 orbit",
                 "largest bead-position error / L"),
    "fig7": (lambda q: reel_case("fig7_retrieval.toml", {}, ("length", "u_mid"), 2000.0,
                                 plain=fig7_plain, quick=q),
             "Fig. 7 retrieval, 80 beads, first 2000 s", "largest error of l, u(l/2) / L"),
    "fig8-bead": (lambda q: reel_case("fig8_simplified_retrieval.toml",
                                      {"model.kind": "bead", "model.beads": 40},
                                      ("length", "w_mid"), 2000.0, plain=fig8_bead_plain,
                                      quick=q),
                  "Fig. 8 simplified retrieval, 40 beads, first 2000 s",
                  "largest error of l, w(l/2) / L"),
    "fig8-galerkin": (lambda q: reel_case("fig8_simplified_retrieval.toml",
                                          {"model.kind": "galerkin", "model.nonlinear": True},
                                          ("length", "w_mid"), 2000.0,
                                          plain=fig8_galerkin_plain, quick=q, galerkin=True),
                      "Fig. 8 simplified retrieval, Galerkin (3, 3), first 2000 s",
                      "largest error of l, w(l/2) / L"),
}


def default_path(results):
    """The default path of a case's model: RKN4 / RKN12 for the bead chain at a fixed reel (the
    cases where it is run), the link vectors for the other bead cases, the compiled
    DOP853 on the model's own state otherwise (None: --paths= left it out)."""
    return next((k for k in (RKN, VECTORS, "DOP853-compiled") if k in results), None)


def report(name, results):
    _, title, ylabel = CASES[name]
    print_table(results)
    default = default_path(results)
    if default is not None:
        print_ratios(ratios(results, default, [k for k in results if k != default]), default)
    plot(results, title, HERE / f"work_precision_{name}.png", ylabel)


def main(argv):
    if argv[:1] == ["--from-log"]:  # tables and plots again from printed output
        for log in argv[1:]:
            for name, results in read_log(log).items():
                print(f"\n## {name}")
                report(name, results)
        return
    quick = "--quick" in argv
    global ONLY
    ONLY = tuple(p for a in argv if a.startswith("--paths=") for p in a[8:].split(","))
    names = [a for a in argv if not a.startswith("--")] or list(CASES)
    print(f"# work_precision.py  {stamp()}\n{machine()}")
    for name in names:
        fn, title, ylabel = CASES[name]
        print(f"\n## {name}: {title}", flush=True)
        c0 = time.perf_counter()
        report(name, fn(quick))
        print(f"({time.perf_counter() - c0:.0f} s wall; load {load_average()})", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
