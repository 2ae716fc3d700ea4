"""Diagnostics behind docs/divergence.md.

    PYTHONPATH=src python scripts/divergence_diagnostics.py lyapunov
        the exact nonlinear Fig. 7 retrieval, (3, 3), three times: as given, with the
        initial amplitudes changed by 1e-10 m, and at rtol 1e-10; the separation of
        u(l/2), w(l/2) against time and its exponential rate over windows (a finite-time
        Lyapunov exponent), against the lateral frequency and the retrieval rate.
    PYTHONPATH=src python scripts/divergence_diagnostics.py power [DEPARTURE ...]
        at random states and constant length, the power the force departures' change of
        the generalised forces feeds into the Jacobi integral (which the exact model
        conserves there), split by the coordinate groups whose equations receive it.
    PYTHONPATH=src python scripts/divergence_diagnostics.py eigen CASE N,NL [DEPARTURE ...] [rate=L'] [amplitude=A]
        frozen-time eigenvalues of the right-hand side's Jacobian (finite differences)
        at retrieval states of 20, 10, 5, 2 and 1 km (l' = -5 m/s, first lateral modes
        at 100 m unless given): the largest real part, and the reel's effective mass (the
        coefficient of l'' in Eq. 8a).
    PYTHONPATH=src python scripts/divergence_diagnostics.py lateral_tension CASE DEPARTURE N,NL [DURATION]
        the tension the lateral equations use along a run, its minimum over the tether
        against that of Eq. (4), with the lateral modal amplitudes.
    PYTHONPATH=src python scripts/divergence_diagnostics.py work CASE DEPARTURE N,NL T_END
        the power and work of a force departure's change of the generalised forces along
        its own run to T_END (s), against the lateral modes' kinetic energy.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import tethersim  # noqa: E402
from tethersim.control import build_control  # noqa: E402
from tethersim.models.registry import build_model  # noqa: E402
from tethersim.scenario import load_scenario  # noqa: E402

CASES = {"fig7": "scenarios/fig7_retrieval.toml", "fig8": "scenarios/fig8_simplified_retrieval.toml"}


def scenario(case, departures=(), modes=(3, 3), **more):
    over = {"model.kind": "galerkin", "model.nonlinear": True,
            "model.lateral_modes": modes[0], "model.longitudinal_modes": modes[1]}
    if departures:
        over["model.galerkin_departures"] = list(departures)
    over.update(more)
    return load_scenario(ROOT / CASES[case], overrides=over)


def lyapunov():
    base = scenario("fig7")
    runs = {"base": tethersim.simulate(base),
            "amp+1e-10 m": tethersim.simulate(scenario("fig7", **{"initial.amplitude": [
                "100.0000000001 m", "0 m", "100 m"]})),
            "rtol 1e-10": tethersim.simulate(scenario("fig7", **{"run.rtol": 1e-10}))}
    ref = runs["base"]
    t = ref.time.values
    for label in ("amp+1e-10 m", "rtol 1e-10"):
        ds = runs[label]
        k = min(t.size, ds.time.size)
        d = np.hypot(ref.u_mid.values[:k] - ds.u_mid.values[:k],
                     ref.w_mid.values[:k] - ds.w_mid.values[:k])
        print(f"\n{label}: status {ds.attrs['status']} at {float(ds.orbits[-1]):.4f} orbit "
              f"(base {float(ref.orbits[-1]):.4f})")
        print("| t [s] | l [km] | separation [m] | rate over the last 600 s [1/s] |")
        print("|---|---|---|---|")
        for tt in range(600, int(t[k - 1]), 600):
            i = np.searchsorted(t[:k], tt)
            j = np.searchsorted(t[:k], tt - 600)
            # the running maximum over 100 s: the separation oscillates with the phase
            win = lambda c: np.max(d[max(c - 10, 0):c + 1]) + 1e-300  # noqa: E731
            rate = np.log(win(i) / win(j)) / 600.0
            print(f"| {tt} | {float(ref.length.values[i]) / 1e3:.2f} | {win(i):.3g} "
                  f"| {rate:.2e} |")


def power(departures, case="fig7", seeds=4):
    """The power D . q' of each force departure's generalised force change D at constant
    length (the exact model conserves the Jacobi integral there, so this is its dJ/dt),
    over the scale sum |D_k q'_k|, split by coordinate groups; D = M (z_dep - z_exact)
    with reference.assemble's M (not departures_kernel's)."""
    from tethersim.models.galerkin.problem import check_states
    from tethersim.models.galerkin.reference import assemble
    sc = scenario(case)
    exact = build_model(sc, build_control(sc))
    for dep in departures:
        model = build_model(scenario(case, dep.split("+")), build_control(sc))
        b = model.basis
        n, nl, N = b.n, b.nl, model.n_coordinates
        groups = {"theta, phi": slice(0, 2), "A": slice(2, 2 + n),
                  "B": slice(2 + n, 2 + n + nl), "C": slice(2 + n + nl, N)}
        print(f"{dep} ({case}): power / sum |D_k q'_k| by group")
        for t, y in check_states(model, seeds, seed=1)[1:]:
            q, dq, length, _ = model.split(y)
            dz = (model._modal_solve(q, dq, length, 0.0, t)[0]
                  - exact._modal_solve(q, dq, length, 0.0, t)[0])
            dzt = dz.copy()
            dzt[2 + n:2 + n + nl] = np.linalg.solve(b.to_tilde, dz[2 + n:2 + n + nl])
            M = assemble(b, model.env, model._params, q, dq, length, 0.0)[0]
            D = M @ dzt
            terms = D * dq
            scale = np.abs(terms).sum()
            print("   total %+.3e W;  " % terms.sum()
                  + ", ".join(f"{g} {terms[s].sum() / scale:+.2f}" for g, s in groups.items()))


def eigen(case, departures, modes, lengths, rate=-5.0, amplitude=100.0):
    """Frozen-time eigenvalues of the rhs's Jacobian (central differences) at retrieval
    states: length l, reel rate l' (a state under the tension law), the first lateral
    modes (w, and u in the orbiting case) at `amplitude`, the rest at rest. The
    largest real part over each model, with its frequency, and the reel's effective
    mass in Eq. (8a), k + h . z1 (the coefficient of l'' once the modal accelerations
    are solved for)."""
    print(f"\n{case} {modes}, l' = {rate} m/s, first lateral modes at {amplitude} m")
    print("| model | " + " | ".join(f"l = {l / 1e3:g} km" for l in lengths) + " |")
    print("|---|" + "---|" * len(lengths))
    for dep in departures:
        sc = scenario(case, () if dep == "exact" else dep.split("+"), modes)
        model = build_model(sc, build_control(sc))
        n, nl = model.basis.n, model.basis.nl
        N = model.n_coordinates
        cells = []
        for length in lengths:
            y = model.initial_state().copy()
            y[:2 * N] = 0.0
            y[2 + n + nl] = amplitude  # C_1
            if model.env.librating:
                y[2] = amplitude  # A_1
            y[2 * N] = length
            y[2 * N + 1] = rate
            f0 = model.rhs(0.0, y)
            J = np.empty((y.size, y.size))
            for i in range(y.size):
                e = np.zeros(y.size)
                e[i] = 1e-6 * max(abs(y[i]), 1e-2)
                J[:, i] = (model.rhs(0.0, y + e) - model.rhs(0.0, y - e)) / (2 * e[i])
            keep = np.arange(y.size) != 2 * N  # l itself: a neutral direction
            ev = np.linalg.eigvals(J[np.ix_(keep, keep)])
            top = ev[np.argmax(ev.real)]
            q, dq, ell, _ = model.split(y)
            _, _, _, hz1, k, _ = model._modal_solve(q, dq, ell, rate, 0.0)
            cells.append(f"{top.real:+.2e} ({abs(top.imag):.3g} rad/s), m_eff {hz1 + k:.3g} kg")
        print(f"| {dep} | " + " | ".join(cells) + " |")


def lateral_tension(case, departure, modes, duration=None, every=10):
    """The lateral equations' tension along a run: the departure's (EA v_y for
    linear_lateral, the static EA (S_y - 1) for steady_tension, EA eps otherwise) and
    the Eq. (4) tension EA eps, their minima over the quadrature nodes, every `every`
    samples, with the lateral modal amplitudes (from the run's modal coordinates)."""
    deps = () if departure == "exact" else departure.split("+")
    over = {"run.method": "DOP853"} if deps else {}
    if duration:
        over["run.duration"] = duration
    sc = scenario(case, deps, modes, **over)
    ds = tethersim.simulate(sc)
    model = build_model(sc, build_control(sc))
    b = model.basis
    ea = model.system.axial_stiffness
    print(f"\n{case} {departure} {modes}: {ds.attrs['status']} "
          f"{ds.attrs.get('status_message', '')}")
    print("| t [s] | l [km] | min lateral tension [N] | min EA v_y [N] | min EA eps [N] "
          "| |A_i| + |C_i| [m] |")
    print("|---|---|---|---|---|---|")
    n_t = ds.time.size
    for i in sorted(set(list(range(0, n_t, every)) + list(range(max(n_t - 4, 0), n_t)))):
        ell = float(ds.length.values[i])
        A, B, C = (ds[k].values[i] for k in ("modal_A", "modal_B", "modal_C"))
        _, s_y, _, _ = model.env.static(ell * b.xi, ell)
        lin = s_y - 1.0 + (b.dpsi @ B) / ell
        geo = 0.5 * ((b.dphi @ A) ** 2 + (b.dphi @ C) ** 2) / ell**2
        parts = departure.split("+")
        lateral = (lin if "linear_lateral" in parts else
                   s_y - 1.0 if "steady_tension" in parts else lin + geo)
        amps = " ".join(f"{abs(a) + abs(c):.3g}" for a, c in zip(A, C))
        print(f"| {float(ds.time.values[i]):.0f} | {ell / 1e3:.3f} | {ea * lateral.min():.3g} "
              f"| {ea * lin.min():.3g} | {ea * (lin + geo).min():.3g} | {amps} |")


def work(case, departure, modes, t_end, every=100.0):
    """The work the force departure's change of the generalised forces does along its
    own run (SciPy's DOP853 on the model's rhs, the scenario's tolerances): the power
    D . q' (D = M (z_dep - z_exact), reference.assemble's M) by coordinate group, its
    integral, and the lateral modes' kinetic energy rho l / 2 sum (A'^2 + C'^2)."""
    from scipy.integrate import solve_ivp
    from tethersim.models.galerkin.reference import assemble
    sc = scenario(case, departure.split("+"), modes)
    model = build_model(sc, build_control(sc))
    exact = build_model(scenario(case, (), modes), build_control(sc))
    b = model.basis
    n, nl = b.n, b.nl
    ts = np.arange(0.0, t_end + 1e-9, 10.0)
    sol = solve_ivp(model.rhs, (0.0, t_end), model.initial_state(), method="DOP853",
                    rtol=sc.run.rtol, atol=sc.run.rtol * 1e-3, t_eval=ts)
    print(f"\n{case} {departure} {modes}: {sol.message}")
    print("| t [s] | l [km] | power in A, C [W] | work so far [J] | lateral kinetic [J] |")
    print("|---|---|---|---|---|")
    total, last = 0.0, None
    for t, y in zip(sol.t, sol.y.T):
        q, dq, length, _ = model.split(y)
        rate = model.length_rate(t, y)
        z_dep, ldd, *_ = model._solve(t, y)
        z0, z1, *_ = exact._modal_solve(q, dq, length, rate, t)
        dz = z_dep - (z0 + ldd * z1)  # the same l'': the force change alone
        dzt = dz.copy()
        dzt[2 + n:2 + n + nl] = np.linalg.solve(b.to_tilde, dz[2 + n:2 + n + nl])
        M = assemble(b, model.env, model._params, q, dq, length, rate)[0]
        power = float((M @ dzt) @ dq)
        if last is not None:
            total += 0.5 * (power + last[1]) * (t - last[0])
        last = (t, power)
        kin = 0.25 * model.system.tether_density * length * float(
            dq[2:2 + n] @ dq[2:2 + n] + dq[2 + n + nl:] @ dq[2 + n + nl:])
        if t % every < 1e-9 or t > t_end - 35.0:
            print(f"| {t:.0f} | {length / 1e3:.3f} | {power:+.3g} | {total:+.3g} | {kin:.3g} |")


if __name__ == "__main__":
    cmd, *rest = sys.argv[1:] or ["lyapunov"]
    if cmd == "lyapunov":
        lyapunov()
    elif cmd == "power":
        power(rest or ["steady_tension", "linear_lateral", "printed_gravity"])
    elif cmd == "eigen":
        case, modes, *deps = rest
        opts = dict(d.split("=") for d in deps if "=" in d)  # rate=, amplitude=
        deps = [d for d in deps if "=" not in d]
        eigen(case, deps or ["exact"], tuple(int(m) for m in modes.split(",")),
              [20e3, 10e3, 5e3, 2e3, 1e3], **{k: float(v) for k, v in opts.items()})
    elif cmd == "lateral_tension":
        case, dep, modes, *dur = rest
        lateral_tension(case, dep, tuple(int(m) for m in modes.split(",")), *dur[:1],
                        *[int(e) for e in dur[1:]])
    elif cmd == "work":
        case, dep, modes, t_end = rest
        work(case, dep, tuple(int(m) for m in modes.split(",")), float(t_end))
    else:
        raise SystemExit(f"unknown command {cmd!r} (lyapunov, power, eigen, "
                         "lateral_tension, work)")
