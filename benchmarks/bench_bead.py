"""Bead model speed: right-hand side, whole runs, cost per orbit (issue 6).

Prints, on the machine it runs on:
1. time per right-hand side for N = 20..640: the numpy reference kernel
   (rhs.bead_chain_accelerations_numpy), the compiled kernel inside a compiled
   loop (what the compiled integrator pays), the compiled kernel called from
   Python (what BeadModel.rhs pays) and the plain Cartesian numpy rhs of
   reference_bead.py; with log-log least-squares exponents;
2. the Fig. 5 constant-length run (20 km, Amp = (100, 1, 100) m, 80 beads):
   wall time of the plain reference (Cartesian, numpy, solve_ivp DOP853), of
   integrate_segment with scipy DOP853 on BeadModel.rhs, and of the compiled
   DOP853; same rtol/atol; the largest difference of the common observables
   against the reference, and each one's error against a tight compiled run;
3. wall time per simulated orbit vs N at fixed tolerance (short runs,
   extrapolated), with the fitted exponent from 40 to 640 beads;
4. a slot for the Galerkin model's time per rhs (GALERKIN_TIMERS).

Run:  python benchmarks/bench_bead.py [--quick]   (under ten minutes on 2 cores)
"""
from __future__ import annotations

import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import reference_bead as ref  # noqa: E402

from tethersim.integrate import integrate_segment  # noqa: E402
from tethersim.models.bead.compiled import bead_rhs, compiled_problem  # noqa: E402
from tethersim.models.bead.kinematics import cartesian_to_links, positions_to_links  # noqa: E402
from tethersim.models.bead.rhs import (bead_chain_accelerations,  # noqa: E402
                                       bead_chain_accelerations_numpy)

QUICK = "--quick" in sys.argv
BEADS = (20, 40, 80, 160, 320, 640)
RTOL, ATOL = 1e-8, 1e-11
OBSERVABLES = ("theta", "phi", "u_mid", "w_mid", "v_end", "tension0")

# name -> function(size) returning (label, callable to time); the Galerkin model
# adds its timer here, e.g. {"galerkin (modes)": lambda m: ...}
GALERKIN_TIMERS: dict = {}


def best_time(fn, repeat=5, min_time=0.05):
    """Best per-call time of fn() over `repeat` batches of >= min_time seconds."""
    fn()
    count = 1
    while True:
        t = time.perf_counter()
        for _ in range(count):
            fn()
        dt = time.perf_counter() - t
        if dt >= min_time:
            break
        count *= 4
    best = dt / count
    for _ in range(repeat - 1):
        t = time.perf_counter()
        for _ in range(count):
            fn()
        best = min(best, (time.perf_counter() - t) / count)
    return best


def slope(x, y):
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def machine():
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        lines = [ln for ln in lscpu.splitlines()
                 if ln.split(":")[0].strip() in ("Architecture", "CPU(s)", "Model name",
                                                 "Thread(s) per core", "Core(s) per socket",
                                                 "L2 cache", "L3 cache")]
    except OSError:
        lines = [platform.processor()]
    import numba
    import scipy
    versions = (f"python {platform.python_version()}, numpy {np.__version__}, "
                f"scipy {scipy.__version__}, numba {numba.__version__}")
    return "\n".join(["  " + ln for ln in lines] + ["  " + versions])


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
            for size in (3, 6, 12):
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


def whole_run(beads=80, orbits=1.0, scipy_orbits=0.1):
    print(f"\n## 2. Fig. 5 constant length, {beads} beads, {orbits:g} orbit, "
          f"rtol {RTOL:g}, atol {ATOL:g}, outputs every 10 s")
    model, pos, vel = ref.fig5_chain(beads)
    s = model.system
    t_end = orbits * s.orbit_period
    t_out = np.append(np.arange(0.0, t_end, 10.0), t_end)
    y0 = model.initial_state()

    started = time.perf_counter()
    integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), "DOP853-compiled", RTOL, ATOL)
    print(f"compiled path first call (cache load / compile): {time.perf_counter() - started:.2f} s")

    walls = []
    for _ in range(2):
        started = time.perf_counter()
        seg = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, model.events(),
                                "DOP853-compiled", RTOL, ATOL, model.diverged)
        walls.append(time.perf_counter() - started)
    wall_c = min(walls)
    print(f"compiled DOP853 (link coordinates): {wall_c:8.2f} s  {seg.n_steps} steps, "
          f"{seg.n_rhs} rhs, status {seg.status}")

    sol, wall_r = ref.integrate(pos, vel, model.chain.masses(), model.chain.rest_lengths(),
                                s.axial_stiffness, s.omega, t_end, t_out, RTOL, ATOL)
    print(f"reference (Cartesian numpy + solve_ivp): {wall_r:8.2f} s  {sol.t.size} outputs, "
          f"{sol.nfev} rhs, status {sol.status}")

    t_sc = scipy_orbits * s.orbit_period
    started = time.perf_counter()
    seg_s = integrate_segment(model.rhs, 0.0, y0, t_sc, [], (), "DOP853", RTOL, ATOL)
    wall_s = (time.perf_counter() - started) * orbits / scipy_orbits
    print(f"integrate_segment scipy DOP853 on BeadModel.rhs: {wall_s:8.2f} s "
          f"(extrapolated from {scipy_orbits:g} orbit, {seg_s.n_steps} steps)")
    print(f"speed-up of the compiled path: {wall_r / wall_c:.0f}x the reference, "
          f"{wall_s / wall_c:.0f}x the scipy path")

    tight = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, (), "DOP853-compiled", 1e-11,
                              1e-14)
    o_c = observables_of(model, seg.t, seg.y)
    o_r = observables_of(model, sol.t, cartesian_to_state(model, sol))
    o_t = observables_of(model, tight.t, tight.y)
    print(f"\n{'observable':>13} {'max |c - ref|':>14} {'max |c - tight|':>16} "
          f"{'max |ref - tight|':>18} {'range':>11}")
    for k in OBSERVABLES + ("bead_position",):
        a, b, c = o_c[k], o_r[k], o_t[k]
        rng = np.ptp(c) if k != "bead_position" else np.ptp(c[:, 0, :], axis=0).max()
        print(f"{k:>13} {np.max(np.abs(a - b)):>14.3e} {np.max(np.abs(a - c)):>16.3e} "
              f"{np.max(np.abs(b - c)):>18.3e} {rng:>11.3e}")
    jac0 = o_t["jacobi"][0]
    print(f"Jacobi integral drift (J = {jac0:.6e} J): compiled "
          f"{np.max(np.abs(o_c['jacobi'] - jac0)):.3e}, reference "
          f"{np.max(np.abs(o_r['jacobi'] - jac0)):.3e}, tight "
          f"{np.max(np.abs(o_t['jacobi'] - jac0)):.3e}")
    print("(tight: compiled DOP853 at rtol 1e-11, atol 1e-14; tension0 in N, lengths in m)")
    return wall_r / wall_c


def per_orbit(fraction=0.01):
    print(f"\n## 3. Wall time per simulated orbit vs N (compiled DOP853, rtol {RTOL:g}, "
          f"runs of {fraction:g} orbit, extrapolated)")
    print(f"{'N':>5} {'steps/orbit':>12} {'s/orbit':>9} {'us/step':>8} {'us/step/N':>10}")
    rows = []
    for n in BEADS:
        model, _, _ = ref.fig5_chain(n)
        y0 = model.initial_state()
        t_end = fraction * model.system.orbit_period
        integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), "DOP853-compiled", RTOL, ATOL)
        best = np.inf
        for _ in range(2 if n >= 320 else 3):
            started = time.perf_counter()
            seg = integrate_segment(model.rhs, 0.0, y0, t_end, [], (), "DOP853-compiled",
                                    RTOL, ATOL)
            best = min(best, time.perf_counter() - started)
        steps = seg.n_steps / fraction
        rows.append((n, steps, best / fraction))
        print(f"{n:>5} {steps:>12.0f} {best / fraction:>9.2f} {best / seg.n_steps * 1e6:>8.1f} "
              f"{best / seg.n_steps / n * 1e6:>10.3f}")
    r = np.array(rows)
    sel = r[:, 0] >= 40
    print(f"exponent N = 40..640: wall per orbit {slope(r[sel, 0], r[sel, 2]):.2f} "
          f"(target <= 1.3), steps per orbit {slope(r[sel, 0], r[sel, 1]):.2f}")
    return r


def main():
    print("# bench_bead.py  " + time.strftime("%Y-%m-%d %H:%M:%S %Z"))
    print(machine())
    started = time.perf_counter()
    rhs_timings()
    if QUICK:
        whole_run(orbits=0.05, scipy_orbits=0.02)
        per_orbit(fraction=0.002)
    else:
        whole_run()
        per_orbit()
    print(f"\ntotal benchmark time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
