"""The cost of a step of the compiled DOP853 on the bead chain, and whole runs to compare
two trees bit for bit.

    python benchmarks/step_cost.py table            the Fig. 5 chain, 0.2 orbit, rtol 1e-8:
                                                    steps, rhs calls, CPU us per step
    python benchmarks/step_cost.py rhs              CPU us per right-hand side (Fig. 5 state)
    PYTHONPATH=<tree>/src python benchmarks/step_cost.py save OUT.pkl     (in each tree)
    python benchmarks/step_cost.py --compare A.pkl B.pkl

`save` keeps the outputs of whole runs: Fig. 5 (80 beads, 0.2 orbit) on both DOP853
paths and RODAS4-compiled-cartesian, the Fig. 7 retrieval (80 beads) to the final
length with every bead removal on both DOP853 paths, the Fig. 8 simplified retrieval
(40 beads, the scenario's whole run: 20 km to 1.02 km in its 2 orbits, 37 bead removals)
on DOP853-compiled-cartesian, and the Fig. 9 (3, 3) Galerkin retrieval for 2000 s.
"""
from __future__ import annotations

import pickle
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))


def clock():
    return time.process_time()


def fig5(beads):
    import reference_bead as ref
    model, _, _ = ref.fig5_chain(beads)
    return model


def table(beads_list=(80, 320), orbits=0.2, tol=1e-8, repeat=3):
    from tethersim.integrate import integrate_segment
    print(f"Fig. 5 chain, {orbits} orbit, rtol {tol:g}, atol {tol * 1e-3:g}; best of {repeat}")
    for beads in beads_list:
        model = fig5(beads)
        y0 = model.initial_state()
        t_end = orbits * model.system.orbit_period
        for method in ("DOP853-compiled", "DOP853-compiled-cartesian"):
            integrate_segment(model.rhs, 0.0, y0, 1.0, [], (), method, tol, tol * 1e-3)
            best = np.inf
            for _ in range(repeat if beads < 320 else 2):
                c0 = clock()
                seg = integrate_segment(model.rhs, 0.0, y0, t_end, [t_end], (), method, tol,
                                        tol * 1e-3)
                best = min(best, clock() - c0)
            print(f"{beads:4d} beads {method:27s} {seg.n_steps:7d} steps {seg.n_rhs:8d} rhs "
                  f"{best:7.3f} s {1e6 * best / seg.n_steps:7.1f} us/step", flush=True)


def rhs_cost(beads_list=(80, 320), calls=200_000):
    from tethersim.integrate.problem import PROBLEM_SIG  # noqa: F401
    from tethersim.integrate.jit import njit
    from tethersim.integrate.compiled import compiled_problem_for

    @njit
    def many(fun, t, y, p, out, k):
        for _ in range(k):
            fun(t, y, p, out)
            y[0] += 0.0 * out[0]

    for beads in beads_list:
        model = fig5(beads)
        for coords in ("native", "cartesian", "vectors"):
            prob = compiled_problem_for(model.rhs, coords)
            y = np.array(prob.to_internal(model.initial_state()) if prob.to_internal
                         else model.initial_state())
            out = np.empty_like(y)
            many(prob.rhs, 0.0, y, prob.params, out, 10)
            best = np.inf
            for _ in range(5):
                c0 = clock()
                many(prob.rhs, 0.0, y, prob.params, out, calls // beads * 80 // 4)
                best = min(best, (clock() - c0) / (calls // beads * 80 // 4))
            print(f"{beads:4d} beads {coords:9s} rhs {1e6 * best:6.3f} us", flush=True)


def save(path):
    import tethersim
    import work_precision as wp
    from tethersim.control import build_control
    from tethersim.integrate import integrate_segment
    from tethersim.models import build_model

    out = {}
    model = fig5(80)
    y0 = model.initial_state()
    t_end = 0.2 * model.system.orbit_period
    t_out = np.append(np.arange(0.0, t_end, 10.0), t_end)
    for method, tol in (("DOP853-compiled", 1e-8), ("DOP853-compiled-cartesian", 1e-8),
                        ("DOP853-compiled", 1e-11), ("RODAS4-compiled-cartesian", 1e-6)):
        seg = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, (), method, tol, tol * 1e-3)
        out[("fig5-80", method, tol)] = np.array(seg.y)
        out[("fig5-80 counts", method, tol)] = np.array([seg.n_steps, seg.n_rhs, seg.t_end])
        print("fig5", method, tol, seg.n_steps, flush=True)
    sc = tethersim.load_scenario(HERE.parent / "scenarios" / "fig7_retrieval.toml",
                                 {"run.stop_at_final_length": True})
    for method in ("DOP853-compiled", "DOP853-compiled-cartesian"):
        m = build_model(sc, build_control(sc))
        keys = ("length", "u_mid", "w_mid", "tension0")
        r = wp.reel_loop(m, method, 3.0 * m.system.orbit_period, 1e-8, 1e-11,
                         np.arange(0.0, 3.0 * m.system.orbit_period, 10.0), keys)
        for k, v in r.items():
            out[("fig7", method, k)] = v
        print("fig7", method, r["t"][-1], flush=True)
    # the Fig. 8 simplified retrieval, 40 beads, its whole run on the Cartesian path
    from tethersim.scenario import load_variants
    for label, sc in load_variants(HERE.parent / "scenarios" / "fig8_simplified_retrieval.toml"):
        if sc.model.kind != "bead":
            continue
        sc = sc.model_copy(update={"run": sc.run.model_copy(
            update={"method": "DOP853-compiled-cartesian"})})
        ds = tethersim.simulate(sc)
        for k in ds.data_vars:
            out[("fig8-bead-cartesian", k)] = ds[k].values.copy()
        print("fig8 bead", ds.attrs["integration_method"], ds.attrs["status"],
              float(ds["time"].values[-1]), flush=True)
    sc = tethersim.load_scenario(HERE.parent / "scenarios" / "fig9_modes.toml",
                                 {"run.duration": "2000 s"})
    ds = tethersim.simulate(sc)
    for k in ds.data_vars:
        out[("fig9", k)] = ds[k].values.copy()
    print("fig9", ds.attrs["status"], flush=True)
    pickle.dump(out, open(path, "wb"))


def compare(a_path, b_path):
    a, b = (pickle.load(open(f, "rb")) for f in (a_path, b_path))
    differ = [k for k in a if k not in b or np.asarray(a[k]).tobytes() != np.asarray(b[k]).tobytes()]
    print(f"{len(a)} arrays; differing: {differ or 'none'}")
    return 1 if differ or set(a) != set(b) else 0


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else "table"
    if cmd == "table":
        table()
    elif cmd == "rhs":
        rhs_cost()
    elif cmd == "save":
        save(sys.argv[2])
    elif cmd == "--compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    else:
        print(f"step_cost.py: unknown command {cmd!r}", file=sys.stderr)
        sys.exit(2)
