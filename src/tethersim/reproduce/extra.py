"""The report's sections that need runs beyond the figures' (made through the run cache):
the Fig. 7 nonlinear Galerkin run with a second integrator, skip-rope for other initial
conditions, and He and Powell's alternation at constant length."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis import measures
from .cache import cached_run
from .numbers import amplitude, fmt, max_difference, status_line, window


SKIP_ROPE_CASES = {  # initial conditions with out-of-plane excitation (40 beads, Fig. 7 law)
    "ic-a": {"initial.amplitude": ["0.1 km", "0 km", "0.1 km"]},
    "ic-b": {"initial.amplitude": ["0.1 km", "0 km", "0.03 km"]},
    "ic-c": {"initial.amplitude": ["0 km", "0 km", "0.1 km"], "initial.phi": "3 deg"},
    "ic-d": {"initial.amplitude": ["0.05 km", "0.01 km", "0 km"], "initial.phi": "5 deg",
             "initial.theta": "5 deg"},
}
HE_POWELL = {"model.beads": 20, "run.duration": "30 orbit", "run.output_interval": "20 s",
             "initial.amplitude": ["0.1 km", "0 km", "0.1 km"]}


def _scenario_run(path, overrides, target):
    """The run of a scenario file with overrides, through the run cache."""
    from ..scenario import load_scenario
    return cached_run(load_scenario(path, overrides), target)


TOLERANCES = (1e-10, 1e-12)  # the Fig. 7 nonlinear Galerkin run again at these rtol


def _late(ds):
    """(arrival in orbits, late lateral amplitude (the last 0.15 orbit, m), least T(0) N)."""
    e = float(ds["orbits"][-1])
    late = max(amplitude(ds, "u_mid", e - 0.15, e), amplitude(ds, "w_mid", e - 0.15, e))
    return e, late, float(ds.tension0.min())


def _departure(a, b, name, limit):
    """The first time (orbits) at which a and b differ by more than `limit` in `name`
    (b interpolated on a; nan: never over their common span)."""
    t_end = min(float(a.time[-1]), float(b.time[-1]))
    keep = a.time.values <= t_end
    d = np.abs(a[name].values[keep] - np.interp(a.time.values[keep], b.time.values,
                                                 b[name].values))
    over = np.nonzero(d > limit)[0]
    return float(a["orbits"].values[keep][over[0]]) if over.size else math.nan


def integrator_section(scenarios_dir, data_dir, fig7_runs) -> list[str]:
    """The Fig. 7 nonlinear Galerkin run again with a second, unrelated integrator, and at
    tighter tolerances: whether its late numbers are converged."""
    from ..scenario import load_scenario
    label = "Nonlinear Galerkin"
    path = Path(scenarios_dir) / "fig7_models.toml"
    sc = load_scenario(path, {"run.method": "LSODA"}, variant=label)
    ds = cached_run(sc, data_dir / "fig7-nonlinear-galerkin-lsoda.nc")
    tight = {tol: cached_run(load_scenario(path, {"run.rtol": tol}, variant=label),
                             data_dir / f"fig7-nonlinear-galerkin-rtol{tol:g}.nc")
             for tol in TOLERANCES}
    ref = fig7_runs.get(label)
    d_th, _ = max_difference(ref, ds, "theta") if ref is not None else (math.nan, 0)
    d_w, r_w = max_difference(ref, ds, "w_mid") if ref is not None else (math.nan, 1)
    lines = ["## The Fig. 7 nonlinear Galerkin run with two integrators", "",
             "**Paper:** the divergence occurred at almost the exact point regardless of the "
             "integration scheme.", "",
             f"DOP853 (explicit Runge-Kutta 8(5,3)): {status_line(ref) if ref is not None else 'n/a'}; "
             f"LSODA (Adams/BDF with stiffness switching): {status_line(ds)}. Largest difference "
             f"over the common span: theta {fmt(np.degrees(d_th))} deg, w(l/2) {fmt(d_w)} m "
             f"({fmt(d_w / r_w, 2)} of its range).", "",
             "**Verdict: not applicable** — neither integrator shows a divergence; both follow the "
             "same retrieval to 1 km (libration within the difference above). The lateral motion "
             "drifts apart in phase late in the retrieval, where its frequency is highest.", ""]
    if ref is None:
        return lines
    runs = [("DOP853, rtol 1e-08 (the figure's run)", ref)]
    runs += [(f"DOP853, rtol {tol:g}", tight[tol]) for tol in TOLERANCES] + [("LSODA", ds)]
    finest = tight[TOLERANCES[-1]]
    rows, late_numbers = [], []
    for name, run in runs:
        arrival, late, least = _late(run)
        late_numbers.append((arrival, late, least))
        apart = _departure(run, finest, "w_mid", 1.0) if run is not finest else math.nan
        rows.append(f"| {name} | {fmt(arrival, 5)} | {fmt(late)} | {fmt(least)} | "
                    f"{'-' if run is finest else fmt(apart, 3)} |")
    values = np.array(late_numbers[:-1])  # the three DOP853 runs
    spread = (values.max(axis=0) - values.min(axis=0)) / np.abs(values).max(axis=0)
    converged = bool(np.all(spread < 0.01))
    lines += ["The same run at tighter tolerances (the late numbers the Fig. 7 tables show: "
              "arrival, lateral amplitude over the last 0.15 orbit, least tension at O; and "
              f"when w(l/2) first departs by more than 1 m from the run at rtol "
              f"{TOLERANCES[-1]:g}):", "",
              "| run | arrival [orbit] | late amplitude [m] | min T(0) [N] | departs at [orbit] |",
              "|---|---|---|---|---|"] + rows + [""]
    lines += [f"**Convergence: {'converged' if converged else 'not converged'}** (rule: the "
              "three DOP853 runs' arrival, late amplitude and least T(0) within 1 % of each "
              f"other; their spread: {fmt(100 * spread[0], 2)} %, {fmt(100 * spread[1], 2)} % "
              f"and {fmt(100 * spread[2], 2)} %)."
              + ("" if converged else " The nonlinear Galerkin row of the Fig. 7 tables above "
                 "holds for its early numbers; its late ones carry this spread."), ""]
    return lines


def skip_rope_survey(scenarios_dir, data_dir) -> list[str]:
    rows, count = [], 0
    for name, over in SKIP_ROPE_CASES.items():
        ds = _scenario_run(Path(scenarios_dir) / "fig7_retrieval.toml",
                         {"model.beads": 40, **over}, data_dir / f"skiprope-{name}.nc")
        end = float(ds["orbits"][-1])
        s = measures.summarize(window(ds, end - 0.1, end), fraction=1.0)
        count += bool(s["skip_rope"])
        ini = ", ".join(f"{k.split('.')[-1]} = {v}" for k, v in over.items())
        rows.append(f"| {ini} | {status_line(ds)} | {fmt(s['u_mid_amplitude_m'])} | "
                    f"{fmt(s['w_mid_amplitude_m'])} | {fmt(s['skip_rope_index'], 3)} | "
                    f"{fmt(s['skip_rope_phase_deg'], 3)} | {'yes' if s['skip_rope'] else 'no'} |")
    return ["## Skip-rope for other initial conditions", "",
            "**Paper:** the skip-rope motion occurred for all initial conditions with out-of-plane "
            "excitation.", "",
            "Bead model, 40 beads, the Fig. 7 retrieval and law; last 0.1 orbit of each run "
            "(skip-rope: index >= 0.7, phase within 60-120 deg, amplitude >= 1 m):", "",
            "| initial condition | run | A_u [m] | A_w [m] | index | phase [deg] | skip-rope |",
            "|---|---|---|---|---|---|---|"] + rows + [
            "", f"**Verdict: {'reproduced' if count == len(rows) else 'partly'}** "
            f"({count} of {len(rows)} end in skip-rope)." + FINDINGS_SKIP_ROPE, ""]


# the claim over many runs (scripts/findings_maps.py writes docs/findings.md)
FINDINGS_SKIP_ROPE = (
    " The maps of [findings.md](findings.md) (section 2), made with the remesh bead chain "
    "(40 beads kept to the end of the retrieval, where the anchor chain's maps had 4 left "
    "at 1 km), say where the claim holds: the skip-rope forms in the terminal "
    "phase only, and only where the in-plane and out-of-plane amplitudes are comparable at "
    "the end; the whirl is as round as the ratio of their amplitudes. Under the Fig. 7 law "
    "an initial out-of-plane libration of 5 deg slackens the tether before l_f in every "
    "start mapped, and an in-plane one of +10 deg does too, but not one of -10 deg, which "
    "with the anchor chain did: which start slackens a link near the end depends on the "
    "chain's resolution there. Not 'regardless of initial conditions as long as "
    "out-of-plane motion is excited'.")


def he_powell_section(scenarios_dir, data_dir) -> list[str]:
    ds = _scenario_run(Path(scenarios_dir) / "fig5_constant_length.toml", HE_POWELL,
                     data_dir / "he-powell-20km.nc")
    o = ds["orbits"].values
    centres, index = [], []
    for c in np.arange(0.15, o[-1] - 0.15, 0.05):
        s = measures.summarize(window(ds, c - 0.15, c + 0.15), fraction=1.0)
        centres.append(c)
        index.append(s["skip_rope_index"])
    centres, index = np.array(centres), np.array(index)
    ok = np.isfinite(index)
    period = math.nan
    if ok.sum() > 8:
        f = measures.dominant_frequency(centres[ok], index[ok])  # cycles per orbit
        period = 1.0 / f if f > 0 else math.nan
    return ["## Constant length: He and Powell's alternation", "",
            "**Paper (citing He and Powell):** for constant length the skip-rope mode alternates "
            "between pure rotation and planar lateral motion, with a period of the order of 5 "
            "orbits for a 20 km tether.", "",
            f"Bead model, 20 beads, 20 km, Amp = (0.1, 0, 0.1) km (planar at t = 0), {fmt(float(o[-1]), 3)} orbits: "
            f"the skip-rope index over 0.3-orbit windows ranges {fmt(float(np.nanmin(index)), 2)} to "
            f"{fmt(float(np.nanmax(index)), 2)} (0 planar, 1 circular); its dominant period is "
            f"{fmt(period, 3)} orbit.", "",
            f"**Verdict: {_he_powell_verdict(index, period)}** "
            "(rule: an alternation between planar (index < 0.3) and rotating (index > 0.7) "
            "motion with a period of 2.5-10 orbits, 'of the order of 5'; 'partly' when the "
            "period is in that range but the index does not reach both ends).", ""]


def _he_powell_verdict(index, period) -> str:
    if not (2.5 <= period <= 10):
        return "not reproduced"
    both_ends = np.nanmin(index) < 0.3 and np.nanmax(index) > 0.7
    return "reproduced" if both_ends else "partly"
