"""Bead model speed: right-hand side, whole runs, cost per orbit (issue 6).

Prints, on the machine it runs on:
1. time per right-hand side for N = 20..640: the numpy reference kernel
   (rhs.bead_chain_accelerations_numpy), the compiled kernel inside a compiled
   loop (what the compiled integrator pays), the compiled kernel called from
   Python (what BeadModel.rhs pays) and the plain Cartesian numpy rhs of
   reference_bead.py; with log-log least-squares exponents; and the Galerkin
   model's time per rhs at (3, 3) and (7, 7) modes (bench_galerkin.timers());
2. the Fig. 5 constant-length run (20 km, Amp = (100, 1, 100) m, 80 beads):
   wall time of the plain reference (Cartesian, numpy, solve_ivp DOP853), of
   integrate_segment with scipy DOP853 on BeadModel.rhs, and of the compiled
   DOP853; same rtol/atol; the largest difference of the common observables
   against the reference, and each one's error against a tight compiled run;
3. wall time per simulated orbit vs N at fixed tolerance (short runs,
   extrapolated), with the fitted exponent from 40 to 640 beads;
4. what sets the explicit step: its stability limit against the tolerance;
5. the Fig. 7 retrieval (20 km -> 1 km, 80 beads, lyapunov law; to the
   final_length event, or 2 orbits with --fig7-orbits): both compiled paths end
   to end (segments, events, on_event, problem rebuilds), and the scipy path on
   BeadModel.rhs over a short window, extrapolated to the whole run by its CPU
   time per step times the compiled run's step count (same algorithm, same
   steps: tests/physics/test_compiled_reel.py);
6. the same Fig. 7 run of the plain reference (reference_retrieval.py:
   Cartesian beads, numpy, solve_ivp DOP853 restarted at each event, same
   rtol/atol), whole: its CPU and wall time, steps and rhs count beside the
   compiled paths', the speed-ups, and the largest difference of the
   observables and event times between each compiled path and the reference,
   with each one's error against a tight compiled run;
7. time per simulated orbit vs N (20..640) for RODAS4 (steps set by accuracy,
   integrate/rodas4.py) and DOP853 at the same tolerance, whole orbits,
   with each run's error over the orbit and the fitted exponents
   (bench_implicit.py, also runnable alone).

Times are process CPU seconds of single-threaded code (BLAS pinned to one
thread): on an idle machine they equal wall time, and unlike wall time they stay
meaningful when the machine is shared (the load average is printed). The whole
run also prints its wall time.

Run:  python benchmarks/bench_bead.py [--quick] [--fig7-only] [--fig7-orbits]
      (under ten minutes on 2 cores)
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import best_time, clock, load_average, machine, slope  # noqa: E402  (threads first)

import numpy as np  # noqa: E402

import reference_bead as ref  # noqa: E402
import reference_retrieval as rref  # noqa: E402
import bench_implicit  # noqa: E402

from tethersim.integrate import integrate_segment  # noqa: E402
from tethersim.models.bead.problem import bead_rhs, compiled_problem  # noqa: E402
from tethersim.models.bead.kinematics import cartesian_to_links, positions_to_links  # noqa: E402
from tethersim.models.bead.reference import (bead_chain_accelerations,  # noqa: E402
                                       bead_chain_accelerations_numpy)

QUICK = "--quick" in sys.argv
BEADS = (20, 40, 80, 160, 320, 640)
RTOL, ATOL = 1e-8, 1e-11
OBSERVABLES = ("theta", "phi", "u_mid", "w_mid", "v_end", "tension0")
COMPILED = ("DOP853-compiled", "DOP853-compiled-cartesian")

# name -> function(size) returning (label, callable to time); the Galerkin model
# adds its timer here, e.g. {"galerkin (modes)": lambda m: ...}
from bench_galerkin import timers as _galerkin_timers  # noqa: E402

GALERKIN_TIMERS: dict = _galerkin_timers()


def _compiled_loop():
    from numba import njit

    @njit
    def loop(y, p, out, count):
        for _ in range(count):
            bead_rhs(0.0, y, p, out)
    return loop


def rhs_timings():
    print("\n## 1. Time per right-hand side (us), Fig. 5 initial state")
    print(f"{'N':>5} {'numpy ref':>10} {'compiled':>9} {'compiled':>9} {'BeadModel':>10} "
          f"{'Cartesian':>10}")
    print(f"{'':>5} {'kernel':>10} {'in loop':>9} {'from Py':>9} {'.rhs':>10} "
          f"{'numpy':>10}")
    loop = _compiled_loop()
    rows = []
    for n in BEADS:
        model, pos, vel = ref.fig5_chain(n)
        y = model.initial_state()
        q, dq, _ = model.split(y)
        rest, inv = model.chain.rest_lengths(), model.chain.inverse_masses()
        s = model.system
        args = (q, dq, rest, inv, s.axial_stiffness, s.omega, 0.0, True, False)
        prob = compiled_problem(model)
        out = np.empty_like(y)
        inner = 2000
        loop(y, prob.params, out, 1)
        t_np = best_time(lambda: bead_chain_accelerations_numpy(*args))
        t_c = best_time(lambda: loop(y, prob.params, out, inner)) / inner
        t_py = best_time(lambda: bead_chain_accelerations(*args))
        t_m = best_time(lambda: model.rhs(0.0, y))
        state = np.concatenate([pos.ravel(), vel.ravel()])
        masses = model.chain.masses()
        t_cart = best_time(lambda: ref.bead_chain_rhs(0.0, state, masses, rest,
                                                      s.axial_stiffness, s.omega))
        rows.append((n, t_np, t_c, t_py, t_m, t_cart))
        print(f"{n:>5} {t_np * 1e6:>10.2f} {t_c * 1e6:>9.3f} {t_py * 1e6:>9.2f} "
              f"{t_m * 1e6:>10.2f} {t_cart * 1e6:>10.2f}")
    r = np.array(rows)
    print(f"exponent (log-log fit, N = {BEADS[0]}..{BEADS[-1]}): numpy {slope(r[:, 0], r[:, 1]):.2f}, "
          f"compiled {slope(r[:, 0], r[:, 2]):.2f}; "
          f"compiled, N >= 80: {slope(r[2:, 0], r[2:, 2]):.2f}")
    i80 = BEADS.index(80)
    print(f"N = 80: compiled {r[i80, 2] * 1e6:.2f} us (target <= 3 us), "
          f"{r[i80, 1] / r[i80, 2]:.0f}x the numpy kernel")
    if GALERKIN_TIMERS:
        print("\nGalerkin model, time per rhs (us):")
        for name, make in GALERKIN_TIMERS.items():
            for size in (3, 7):
                label, fn = make(size)
                print(f"  {name} {label}: {best_time(fn) * 1e6:.2f}")
    else:
        print("Galerkin model: no timer registered yet (GALERKIN_TIMERS)")
    return r


def observables_of(model, ts, states):
    rows = [model.observables(t, y) for t, y in zip(ts, states)]
    obs = {k: np.array([r[k] for r in rows]) for k in OBSERVABLES}
    obs["bead_position"] = np.array([r["bead_position"] for r in rows])
    obs["jacobi"] = np.array([r["jacobi"] for r in rows])
    return obs


def cartesian_to_state(model, sol):
    n = model.n_beads
    out = []
    for z in sol.y.T:
        pos, vel = z[: 3 * n].reshape(n, 3), z[3 * n:].reshape(n, 3)
        r, dr = positions_to_links(pos, vel)
        out.append(np.concatenate([*cartesian_to_links(r, dr), [model.chain.anchor]]))
    return out


def timed_run(model, y0, t_end, t_out, method, rtol=RTOL, atol=ATOL, repeat=2):
    """(segment, best CPU s, best wall s) over `repeat` runs."""
    cpu, wall, seg = np.inf, np.inf, None
    for _ in range(repeat):
        c0, w0 = clock(), time.perf_counter()
        seg = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, model.events(), method,
                                rtol, atol, model.diverged)
        cpu, wall = min(cpu, clock() - c0), min(wall, time.perf_counter() - w0)
    return seg, cpu, wall


def scipy_path(model, y0, t_end, numpy_kernel):
    """integrate_segment with scipy DOP853 on BeadModel.rhs (numpy or compiled kernel)."""
    from tethersim.models.bead import reference as rhs_module
    saved = rhs_module._compiled
    if numpy_kernel:
        rhs_module._compiled = None  # the path as it was before the compiled kernel
    try:
        c0, w0 = clock(), time.perf_counter()
        seg = integrate_segment(model.rhs, 0.0, y0, t_end, [], (), "DOP853", RTOL, ATOL)
        return seg, clock() - c0, time.perf_counter() - w0
    finally:
        rhs_module._compiled = saved


def whole_run(beads=80, orbits=1.0, scipy_orbits=0.05):
    print(f"\n## 2. Fig. 5 constant length, {beads} beads, {orbits:g} orbit, "
          f"rtol {RTOL:g}, atol {ATOL:g}, outputs every 10 s")
    model, pos, vel = ref.fig5_chain(beads)
    s = model.system
    t_end = orbits * s.orbit_period
    t_out = np.append(np.arange(0.0, t_end, 10.0), t_end)
    y0 = model.initial_state()
    for method in COMPILED:
        started = time.perf_counter()
        integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), method, RTOL, ATOL)
        print(f"{method}: first call in the process (cache load or compile) "
              f"{time.perf_counter() - started:.2f} s wall")

    walls, segs = {}, {}
    print(f"{'path':>62} {'CPU s':>8} {'wall s':>8} {'steps':>7} {'rhs':>8}")
    for method in COMPILED:
        segs[method], walls[method], wall = timed_run(model, y0, t_end, t_out, method)
        seg = segs[method]
        print(f"{method:>62} {walls[method]:>8.2f} {wall:>8.2f} {seg.n_steps:>7} "
              f"{seg.n_rhs:>8}")
    c0 = clock()
    sol, wall_r = ref.integrate(pos, vel, model.chain.masses(), model.chain.rest_lengths(),
                                s.axial_stiffness, s.omega, t_end, t_out, RTOL, ATOL)
    cpu_r = clock() - c0
    print(f"{'reference: Cartesian numpy + solve_ivp DOP853':>62} {cpu_r:>8.2f} {wall_r:>8.2f} "
          f"{'':>7} {sol.nfev:>8}")
    t_sc = scipy_orbits * s.orbit_period
    scale = orbits / scipy_orbits
    for numpy_kernel, label in ((False, "compiled kernel"), (True, "numpy kernel (before)")):
        seg, cpu, wall = scipy_path(model, y0, t_sc, numpy_kernel)
        walls[label] = cpu * scale
        print(f"{'integrate_segment DOP853, BeadModel.rhs, ' + label:>62} "
              f"{cpu * scale:>8.2f} {wall * scale:>8.2f} {round(seg.n_steps * scale):>7} "
              f"{round(seg.n_rhs * scale):>8}  (x{scale:g} from {scipy_orbits:g} orbit)")
    wall_r = cpu_r
    for method in COMPILED:
        print(f"speed-up of {method}: {wall_r / walls[method]:.0f}x the reference, "
              f"{walls['compiled kernel'] / walls[method]:.0f}x the scipy path, "
              f"{walls['numpy kernel (before)'] / walls[method]:.0f}x the path before")

    tight = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, (), "DOP853-compiled", 1e-11,
                              1e-14)
    obs = {m: observables_of(model, segs[m].t, segs[m].y) for m in COMPILED}
    obs["reference"] = observables_of(model, sol.t, cartesian_to_state(model, sol))
    o_t = observables_of(model, tight.t, tight.y)
    r = obs["reference"]
    print("\nlargest difference over the run (lengths m, tension0 N, angles rad):")
    print(f"{'observable':>13} {'range':>10} {'native-ref':>11} {'cart-ref':>11} "
          f"{'native err':>11} {'cart err':>11} {'ref err':>11}")
    nat, cart = obs[COMPILED[0]], obs[COMPILED[1]]
    for k in OBSERVABLES + ("bead_position",):
        c = o_t[k]
        rng = np.ptp(c) if k != "bead_position" else np.ptp(c[:, 0, :], axis=0).max()
        d = lambda a, b: np.max(np.abs(a[k] - b[k]))  # noqa: E731
        print(f"{k:>13} {rng:>10.3e} {d(nat, r):>11.3e} {d(cart, r):>11.3e} "
              f"{d(nat, o_t):>11.3e} {d(cart, o_t):>11.3e} {d(r, o_t):>11.3e}")
    jac0 = o_t["jacobi"][0]
    drift = lambda o: np.max(np.abs(o["jacobi"] - jac0))  # noqa: E731
    print(f"{'Jacobi drift':>13} {abs(jac0):>10.3e} {'':>11} {'':>11} {drift(nat):>11.3e} "
          f"{drift(cart):>11.3e} {drift(r):>11.3e}")
    print("(err: against a tight run, DOP853-compiled at rtol 1e-11, atol 1e-14; "
          f"its own Jacobi drift {drift(o_t):.1e} J)")
    return walls


def per_orbit(fraction=0.01):
    print(f"\n## 3. Time per simulated orbit vs N (CPU s; rtol {RTOL:g}, atol {ATOL:g}; from "
          f"the Fig. 5 state, marginal cost between runs of {fraction:g} and "
          f"{2 * fraction:g} orbit, extrapolated)")
    print(f"{'N':>5} {'method':>26} {'steps/orbit':>12} {'s/orbit':>9} {'us/step':>8} "
          f"{'ns/step/bead':>13}")
    rows = {m: [] for m in COMPILED}
    for n in BEADS:
        model, _, _ = ref.fig5_chain(n)
        y0 = model.initial_state()
        t_end = fraction * model.system.orbit_period
        for method in COMPILED:
            integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), method, RTOL, ATOL)
            repeat = 2 if n >= 320 else 3
            seg1, cpu1, _ = timed_run(model, y0, t_end, [], method, repeat=repeat)
            seg2, cpu2, _ = timed_run(model, y0, 2 * t_end, [], method, repeat=repeat)
            steps = (seg2.n_steps - seg1.n_steps) / fraction
            per_orbit_s = (cpu2 - cpu1) / fraction
            rows[method].append((n, steps, per_orbit_s))
            per_step = (cpu2 - cpu1) / (seg2.n_steps - seg1.n_steps)
            print(f"{n:>5} {method:>26} {steps:>12.0f} {per_orbit_s:>9.2f} "
                  f"{per_step * 1e6:>8.1f} {per_step / n * 1e9:>13.0f}")
    for method in COMPILED:
        r = np.array(rows[method])
        sel = r[:, 0] >= 40
        print(f"{method}: exponent N = 40..640: time per orbit {slope(r[sel, 0], r[sel, 2]):.2f} "
              f"(target <= 1.3), steps per orbit {slope(r[sel, 0], r[sel, 1]):.2f}")
    return rows


def step_limit(fraction=0.01):
    """Steps per orbit vs atol: accuracy-limited (atol 1e-11) or stability-limited."""
    print(f"\n## 4. What sets the step (DOP853-compiled-cartesian, rtol {RTOL:g}, "
          f"{fraction:g} orbit)")
    print("h_stab = 5.9 / omega_max: DOP853's stability limit on the imaginary axis for the "
          "stiffest axial mode, omega_max = 2 sqrt(EA / (l_i m_i))")
    atols = (1e-11, 1e-8, 1e-6, 1e-4)
    print(f"{'N':>5} {'h_stab s':>9} " + " ".join(f"{'h @ atol ' + format(a, 'g'):>15}"
                                                  for a in atols))
    for n in BEADS[1:5]:
        model, _, _ = ref.fig5_chain(n)
        y0 = model.initial_state()
        s = model.system
        l_i = model.chain.segment[0]
        w_max = 2 * np.sqrt(s.axial_stiffness / l_i / (s.tether_density * l_i))
        t_end = fraction * s.orbit_period
        hs = []
        for atol in atols:
            seg = integrate_segment(model.rhs, 0.0, y0, t_end, [], (),
                                    "DOP853-compiled-cartesian", RTOL, atol)
            hs.append(t_end / seg.n_steps)
        print(f"{n:>5} {5.9 / w_max:>9.4f} " + " ".join(f"{h:>15.4f}" for h in hs))


FIG7_OBSERVABLES = ("length", "theta", "phi", "u_mid", "v_end", "tension0")


def reel_run(model, method, t_end, rtol, atol, t=0.0, y=None, t_out=None):
    """The simulation's segment loop (simulation._run_segments) from (t, y):
    (CPU s, wall s, steps, rhs evaluations, {event: count}, t, y, event times,
    observables). With t_out, the observables FIG7_OBSERVABLES there (arrays, plus
    "t"); working them out is left out of the times."""
    y = model.initial_state() if y is None else y
    outs = np.asarray([] if t_out is None else t_out, float)
    outs = outs[outs >= t]
    steps = nfev = 0
    events: dict = {}
    times, samples = [], []
    aside = [0.0, 0.0]  # CPU and wall seconds spent on observables
    c0, w0 = clock(), time.perf_counter()
    while True:
        seg = integrate_segment(model.rhs, t, y, t_end, outs, model.events(), method, rtol,
                                atol, model.diverged)
        steps, nfev = steps + seg.n_steps, nfev + seg.n_rhs
        if t_out is not None:
            c1, w1 = clock(), time.perf_counter()
            for ts, ys in zip(seg.t, seg.y):
                o = model.observables(ts, ys)
                samples.append({"t": ts} | {k: o[k] for k in FIG7_OBSERVABLES})
            aside[0] += clock() - c1
            aside[1] += time.perf_counter() - w1
        t, y = seg.t_end, seg.y_end
        if seg.status != "event":
            break
        events[seg.event] = events.get(seg.event, 0) + 1
        times.append(t)
        y_new = model.on_event(seg.event, t, y)
        if y_new is None:
            break
        y = y_new
        outs = outs[outs > t]
    obs = {k: np.array([r[k] for r in samples]) for k in ("t",) + FIG7_OBSERVABLES}
    return (clock() - c0 - aside[0], time.perf_counter() - w0 - aside[1], steps, nfev, events,
            t, y, np.array(times), obs)


def fig7_retrieval(window=60.0, orbits=None, late=6000.0):
    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.models import build_model

    overrides = {} if orbits is None else {"run.stop_at_final_length": False,
                                           "run.duration": f"{orbits} orbit"}
    sc = load_scenario(Path(__file__).parent.parent / "scenarios" / "fig7_retrieval.toml",
                       overrides)
    rtol = sc.run.rtol
    atol = sc.run.atol if sc.run.atol is not None else rtol * 1e-3  # as simulate()
    t_out = np.arange(0.0, sc.duration, sc.output_interval)  # as simulate()
    stop = "final_length event" if orbits is None else f"{orbits:g} orbits"
    print(f"\n## 5. Fig. 7 retrieval, {sc.model.beads} beads, 20 km -> 1 km, lyapunov law, "
          f"to the {stop}; rtol {rtol:g}, atol {atol:g} (the scenario's), outputs every "
          f"{sc.output_interval:g} s")

    def model():
        return build_model(sc, build_control(sc))

    def row(label, res):
        cpu, wall, steps, nfev, events, t_end = res[:6]
        print(f"{label:>46} {cpu:>8.2f} {wall:>8.2f} {steps:>8} {nfev:>9} {t_end:>8.1f}  "
              f"{events}")
    print(f"{'path':>46} {'CPU s':>8} {'wall s':>8} {'steps':>8} {'rhs':>9} {'t end s':>8}  events")
    whole = {}
    for method in COMPILED:
        reel_run(model(), method, 1.0, rtol, atol)  # cache load / compile outside the timing
        whole[method] = reel_run(model(), method, sc.duration, rtol, atol, t_out=t_out)
        row(method, whole[method])
    # the scipy path on two windows: the start (79 beads) and from t = late (few beads)
    m_late = model()
    _, _, _, _, _, t_l, y_l, _, _ = reel_run(m_late, "DOP853-compiled", late, rtol, atol)
    n_late = m_late.n_beads
    per_step = []
    for label, t0, y0, mk in ((f"first {window:g} s", 0.0, None, model),
                              (f"{late:g} s + {window:g} s, {n_late} beads", t_l, y_l, None)):
        for method in ("DOP853-compiled", "DOP853"):
            if mk is None:  # the late window: a copy of the model at t_l for each path
                import copy
                m = copy.deepcopy(m_late)
            else:
                m = mk()
            res = reel_run(m, method, t0 + window, rtol, atol, t0,
                           None if y0 is None else y0.copy())
            row(f"{method} ({label})", res)
            if method == "DOP853":
                per_step.append(res[0] / res[2])
    full_steps = whole["DOP853-compiled"][2]
    lo, hi = sorted(per_step)
    print(f"scipy path CPU per step: {per_step[0] * 1e3:.2f} ms at 79 beads, "
          f"{per_step[1] * 1e3:.2f} ms at {n_late} beads; x {full_steps} steps = "
          f"{lo * full_steps:.0f} to {hi * full_steps:.0f} s (extrapolated)")
    for method in COMPILED:
        cpu = whole[method][0]
        print(f"speed-up of {method}: {lo * full_steps / cpu:.0f}x to "
              f"{hi * full_steps / cpu:.0f}x the scipy path")
    fig7_against_reference(sc, overrides, whole, model, t_out, rtol, atol)


def fig7_against_reference(sc, overrides, whole, model, t_out, rtol, atol,
                           tight_rtol=1e-10, tight_atol=1e-13):
    """Section 6: the whole Fig. 7 run of the plain reference (reference_retrieval.py)
    against the compiled paths of section 5, and each one's error against a tight run.

    The tight run (DOP853-compiled at rtol 1e-10) is itself within ~1e-7 m in l,
    ~1e-7 s in the event times of one at rtol 1e-12, i.e. ~100x below the error of
    the most accurate run compared here."""
    print(f"\n## 6. Fig. 7 retrieval against the plain reference (Cartesian numpy + solve_ivp "
          f"DOP853, restarted at each event; reference_retrieval.py), rtol {rtol:g}, "
          f"atol {atol:g}")
    res, cpu_r, wall_r = rref.run_fig7(sc.model.beads, overrides)
    removals = sum(e[1] == "removal" for e in res["events"])
    ends = ", ".join(sorted({e[1] for e in res["events"]} - {"removal"}))
    ref_events = np.array([e[0] for e in res["events"]])
    print(f"{'path':>46} {'CPU s':>8} {'wall s':>8} {'steps':>8} {'rhs':>9} {'t end s':>8}  events")
    print(f"{'reference: Cartesian numpy + solve_ivp DOP853':>46} {cpu_r:>8.2f} {wall_r:>8.2f} "
          f"{res['steps']:>8} {res['nfev']:>9} {res['t_end']:>8.1f}  "
          f"{removals} removals{', ' + ends if ends else ''}")
    for method in COMPILED:
        cpu, wall, steps, nfev, events, t_end = whole[method][:6]
        print(f"{method:>46} {cpu:>8.2f} {wall:>8.2f} {steps:>8} {nfev:>9} {t_end:>8.1f}  "
              f"{events}")
    for method in COMPILED:
        print(f"speed-up of {method}: {cpu_r / whole[method][0]:.0f}x the reference (CPU), "
              f"{wall_r / whole[method][1]:.0f}x (wall)")
    tight = reel_run(model(), "DOP853-compiled", sc.duration, tight_rtol, tight_atol,
                     t_out=t_out)
    runs = {"native": whole[COMPILED[0]], "cart": whole[COMPILED[1]], "tight": tight}
    obs = {k: (r[8], r[7]) for k, r in runs.items()}
    obs["ref"] = ({"t": res["t"]} | res["obs"], ref_events)

    def diff(a, b, key):
        (oa, ea), (ob, eb) = obs[a], obs[b]
        if key == "event times":
            return (f"{np.max(np.abs(ea - eb)):>11.3e}" if ea.size == eb.size
                    else f"{ea.size} vs {eb.size}".rjust(11))
        # outputs on the common 10 s grid (the final state at the arrival is left out)
        _, ia, ib = np.intersect1d(oa["t"], ob["t"], return_indices=True)
        return f"{np.max(np.abs(oa[key][ia] - ob[key][ib])):>11.3e}"
    print(f"\nlargest difference over the run, {obs['tight'][0]['t'].size} outputs and "
          f"{ref_events.size} events (lengths m, tension0 N, angles rad, times s):")
    print(f"{'observable':>13} {'range':>10} {'native-ref':>11} {'cart-ref':>11} "
          f"{'native err':>11} {'cart err':>11} {'ref err':>11}")
    for key in FIG7_OBSERVABLES + ("event times",):
        rng = f"{np.ptp(obs['tight'][0][key]):>10.3e}" if key != "event times" else " " * 10
        print(f"{key:>13} {rng} {diff('native', 'ref', key)} {diff('cart', 'ref', key)} "
              f"{diff('native', 'tight', key)} {diff('cart', 'tight', key)} "
              f"{diff('ref', 'tight', key)}")
    print(f"(err: against a tight run, DOP853-compiled at rtol {tight_rtol:g}, atol "
          f"{tight_atol:g}: {tight[0]:.2f} s CPU, {tight[2]} steps, {tight[4]})")


def main():
    print("# bench_bead.py  " + time.strftime("%Y-%m-%d %H:%M:%S %Z"))
    print(machine())
    print(f"  load average at start: {load_average()}")
    started = time.perf_counter()
    fig7_orbits = 2.0 if "--fig7-orbits" in sys.argv else None
    if "--fig7-only" in sys.argv:
        fig7_retrieval(orbits=fig7_orbits)
        print(f"\ntotal benchmark time {time.perf_counter() - started:.0f} s")
        return
    rhs_timings()
    if QUICK:
        whole_run(orbits=0.05, scipy_orbits=0.01)
        per_orbit(fraction=0.002)
        step_limit(fraction=0.002)
    else:
        whole_run()
        per_orbit()
        step_limit()
    fig7_retrieval(window=20.0 if QUICK else 60.0, orbits=fig7_orbits)
    bench_implicit.per_orbit_implicit()
    print(f"\ntotal benchmark time {time.perf_counter() - started:.0f} s; load average at end: "
          f"{load_average()}")


if __name__ == "__main__":
    main()
