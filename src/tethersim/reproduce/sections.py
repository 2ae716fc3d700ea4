"""The report's sections on the figures' own runs: Figs. 5, 6, 9 and 11, and the runs table.

Each section returns Markdown lines: the paper's claim, our numbers, a verdict by the
rule written beside it. The retrieval figures (7, 8, 10) are in retrieval.py.
"""
from __future__ import annotations

import math

import numpy as np

from ..analysis import measures
from .numbers import (amplitude, bobbing, fmt, foreshortening, max_difference,
                      spectral_amplitude, status_line, window)


def fig5_section(runs) -> list[str]:
    f_lat = {k: bobbing(ds, 0.0, 1.0)[0] for k, ds in runs.items()}
    amp_v = {k: amplitude(ds, "v_end", 0.25, 1.0) for k, ds in runs.items()}
    amp_t = {k: amplitude(ds, "tension0_nd", 0.25, 1.0) for k, ds in runs.items()}
    two = {k: spectral_amplitude(ds, "v_end", 2 * f_lat["Bead"], 0.0, 1.0) for k, ds in runs.items()}
    lat_err = max(abs(f_lat[k] / f_lat["Bead"] - 1) for k in ("Linear Galerkin", "Nonlinear Galerkin"))
    ratio_nl = amp_v["Nonlinear Galerkin"] / amp_v["Bead"]
    ratio_lin = amp_v["Linear Galerkin"] / amp_v["Bead"]
    verdict = "reproduced" if (lat_err < 0.01 and abs(ratio_nl - 1) < 0.2 and ratio_lin < 0.5) else "partly"
    lines = [
        "## Fig. 5 — constant length (20 km, Amp = (0.1, 0.001, 0.1) km)",
        "",
        "**Paper:** all models correlate very well except v(l) and T(0); the linear Galerkin "
        "model matches neither, the nonlinear Galerkin and bead models match each other.",
        "",
        "![Fig. 5](../figures/fig5.png)",
        "",
        "| measured (0.25-1 orbit) | Bead (40) | Linear Galerkin (3, 3) | Nonlinear Galerkin (3, 3) |",
        "|---|---|---|---|",
        "| lateral frequency [mHz] | " + " | ".join(fmt(1e3 * f_lat[k], 5) for k in ("Bead", "Linear Galerkin", "Nonlinear Galerkin")) + " |",
        "| half range of v(l) [m] | " + " | ".join(fmt(amp_v[k]) for k in ("Bead", "Linear Galerkin", "Nonlinear Galerkin")) + " |",
        "| half range of T(0)/(m Omega^2 L) | " + " | ".join(fmt(amp_t[k]) for k in ("Bead", "Linear Galerkin", "Nonlinear Galerkin")) + " |",
        "| v(l) component at twice the lateral frequency [m] | " + " | ".join(fmt(two[k]) for k in ("Bead", "Linear Galerkin", "Nonlinear Galerkin")) + " |",
        "",
        f"Lateral frequencies agree within {fmt(100 * lat_err, 2)} %; the nonlinear model's v(l) "
        f"swing is {fmt(ratio_nl, 3)} of the bead model's, the linear model's {fmt(ratio_lin, 3)}.",
        "",
        f"**Verdict: {verdict}** (rule: lateral frequencies within 1 %, nonlinear v(l) swing "
        "within 20 % of the bead model's, linear below half of it).",
        "",
    ]
    return lines


def runs_table(runs) -> list[str]:
    lines = ["| model | status | end length [km] | peak |dl/dt| [m/s] | peak |theta| [deg] | peak |phi| [deg] | min T(0) [N] |",
             "|---|---|---|---|---|---|---|"]
    for label, ds in runs.items():
        lines.append(f"| {label} | {status_line(ds)} | {fmt(float(ds.length[-1]) / 1e3, 4)} | "
                     f"{fmt(float(np.abs(ds.length_rate).max()))} | "
                     f"{fmt(np.degrees(float(np.abs(ds.theta).max())))} | "
                     f"{fmt(np.degrees(float(np.abs(ds.phi).max())))} | {fmt(float(ds.tension0.min()))} |")
    return lines


def deployment_section(runs) -> list[str]:
    lines = ["## Fig. 6 — deployment", "",
             "**Paper:** during deployment vibrational amplitudes do not grow, and the response "
             "of all the models agrees very well.", "", "![Fig. 6](../figures/fig6.png)", ""]
    lines += runs_table(runs) + [""]
    b = runs["Bead"]
    rows, grow, agree = [], [], []
    for k, ds in runs.items():
        e = float(ds["orbits"][-1])
        # vibration about the slow drift: half range of w(l/2) minus its 0.1-orbit mean
        w = ds["w_mid"].values
        n = min(w.size, max(3, int(round(0.1 / float(ds["orbits"][1] - ds["orbits"][0])))))
        vib = w - np.convolve(w, np.ones(n) / n, mode="same")
        o = ds["orbits"].values
        half = lambda v: 0.5 * float(np.ptp(v)) if v.size else math.nan  # noqa: E731
        early = half(vib[(o > 0.1) & (o < 0.4)])
        late = half(vib[(o > e - 0.3) & (o < e - 0.1)])
        grow.append(late / early if early else math.nan)
        d_w, r_w = max_difference(b, ds, "w_mid")
        d_t, r_t = max_difference(b, ds, "theta")
        agree.append(max(d_w / r_w, d_t / r_t))
        rows.append(f"| {k} | {fmt(early)} | {fmt(late)} | {fmt(grow[-1], 3)} | "
                    f"{fmt(d_w / r_w, 2)} | {fmt(d_t / r_t, 2)} |")
    lines += ["Vibration of w(l/2) about its 0.1-orbit running mean (half range, 0.1-0.4 orbit "
              "and the last 0.3-0.1 orbit), and the largest difference from the bead model "
              "relative to the bead model's range:", "",
              "| model | early [m] | late [m] | late / early | w(l/2) diff | theta diff |",
              "|---|---|---|---|---|---|"] + rows + [""]
    ok = max(grow) <= 1.5 and max(agree) <= 0.2
    lines += [f"**Verdict: {'reproduced' if ok else 'partly'}** (rule: no model's vibration grows "
              "by more than 1.5x, and every model within 20 % of the bead model's range).", ""]
    return lines


def skip_rope_lines(ds, end) -> list[str]:
    last = window(ds, end - 0.1, end)
    s = measures.summarize(last, fraction=1.0)
    a_u, a_w = s["u_mid_amplitude_m"], s["w_mid_amplitude_m"]
    length = float(ds.length[-1])
    fs = foreshortening(0.5 * (a_u + a_w), length)
    v_mean = float(last.v_end.mean())
    v_amp = amplitude(ds, "v_end", end - 0.1, end)
    return [f"End of the bead run (last 0.1 orbit, l = {fmt(length / 1e3, 4)} km): u(l/2) and "
            f"w(l/2) amplitudes {fmt(a_u)} m and {fmt(a_w)} m, skip-rope index "
            f"{fmt(s['skip_rope_index'], 3)} (1 = circular), phase {fmt(s['skip_rope_phase_deg'], 3)} deg; "
            f"v(l) mean {fmt(v_mean)} m with half range {fmt(v_amp)} m, against the foreshortening "
            f"of a sine-shaped tether of that amplitude, -(pi A)^2 / (4 l) = {fmt(-fs)} m.", "",
            f"**Skip-rope: {'reproduced' if (s['skip_rope'] and abs(v_mean + fs) < 0.3 * fs) else 'not reproduced'}** "
            "(rule: index >= 0.7, phase 60-120 deg, and the mean of v(l) within 30 % of the "
            "foreshortening estimate).", ""]


def modes_section(runs) -> list[str]:
    rows, ends = [], []
    for label, ds in sorted(runs.items(), key=lambda kv: int(kv[1].attrs.get("lateral_modes", 0))):
        n = int(ds.attrs.get("lateral_modes", 0))
        rows.append(f"| ({n}, {int(ds.attrs.get('longitudinal_modes', 0))}) | {status_line(ds)} | "
                    f"{fmt(float(ds.length[-1]) / 1e3, 4)} |")
        ends.append(ds.attrs.get("status") == "diverged")
    verdict = "reproduced" if any(ends) else "not reproduced"
    return ["## Fig. 9 — divergence against the number of modes (simplified system)", "",
            "**Paper:** the nonlinear Galerkin model diverges suddenly in mid-retrieval; the "
            "divergence comes earlier as modes are added and stops moving after about five.", "",
            "![Fig. 9](../figures/fig9.png)", "",
            "| modes | run | end length [km] |", "|---|---|---|"] + rows + [
            "", f"**Verdict: {verdict}.** " + (
                "" if any(ends) else
                "None of our nonlinear Galerkin runs diverges at any number of modes. Our "
                "formulation (docs/galerkin_model.md) takes every time derivative as a material "
                "derivative with shape functions on [0, l(t)] and conserves the Jacobi integral "
                "to 1e-14 at constant length; the paper's divergence, which it suspects to be an "
                "artefact of its discretisation with time-dependent shape functions, does not "
                "appear in it. It appears when the lateral equations are truncated at second "
                "order in the displacements (their tension EA v_y, the v equations keeping Eq. "
                "4: model.galerkin_departures = [\"linear_lateral\"]): then Figs. 7-9 diverge "
                "mid-retrieval, earlier with more modes and at the same point beyond five, "
                "whatever the integrator (docs/divergence.md). Eq. (8b) imposed in strong form "
                "diverges too, but later with more modes; the truncation with the shapes' "
                "dependence on l(t) also dropped gives Fig. 7 (3, 3) at 0.35 orbit (the paper: "
                "~0.3) and, at w = 50 m, a simplified (2, 1) run to the end, but a "
                "kinematics the paper's text contradicts."), ""]
