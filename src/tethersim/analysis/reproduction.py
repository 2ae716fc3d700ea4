"""The reproduction report: the paper's claims set against numbers measured on our runs.

`write_report(figures_dir, path)` reads the results `tethersim figures` saved in
figures_dir/data (running the few extra cases the report needs when they are
missing) and writes a Markdown report. Every number in it is computed here from a
run; the verdicts follow stated rules, written next to each claim.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import measures


def window(ds, start_orbits, end_orbits):
    """The part of a result between two times in orbits."""
    o = ds["orbits"].values
    return ds.isel(time=np.nonzero((o >= start_orbits) & (o <= end_orbits))[0])


def max_difference(a, b, name):
    """max |a - b| of an observable over the common time span (b interpolated on a)."""
    t_end = min(float(a.time[-1]), float(b.time[-1]))
    ta = a.time.values[a.time.values <= t_end]
    va = a[name].values[: ta.size]
    vb = np.interp(ta, b.time.values, b[name].values)
    return float(np.nanmax(np.abs(va - vb))), float(np.nanmax(va) - np.nanmin(va))


def status_line(ds) -> str:
    if ds.attrs.get("status") == "diverged":
        return f"diverged at {float(ds.attrs['divergence_orbits']):.3f} orbit"
    return f"{ds.attrs.get('status')} at {float(ds['orbits'][-1]):.3f} orbit"


def amplitude(ds, name, start, end) -> float:
    w = window(ds, start, end)
    v = w[name].values
    return 0.5 * float(np.nanmax(v) - np.nanmin(v)) if v.size else math.nan


def bobbing(ds, start, end) -> tuple[float, float, float]:
    """(f_lateral, f_v_end, ratio) over a window, from the periodograms."""
    s = measures.summarize(window(ds, start, end), fraction=1.0)
    return s["lateral_frequency_hz"], s["longitudinal_frequency_hz"], s["bobbing_ratio"]


def foreshortening(amplitude_m, length_m) -> float:
    """Shortening of a sine-shaped tether of lateral amplitude A: (pi A)^2 / (4 l)."""
    return (math.pi * amplitude_m) ** 2 / (4.0 * length_m)


def fmt(x, digits=3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def spectral_amplitude(ds, name, freq_hz, start, end) -> float:
    """Amplitude of the component of an observable at one frequency (least squares
    fit of a cos + b sin + mean over the window)."""
    w = window(ds, start, end)
    t, v = w.time.values, w[name].values
    if t.size < 8:
        return math.nan
    a = np.column_stack([np.cos(2 * np.pi * freq_hz * t), np.sin(2 * np.pi * freq_hz * t),
                         np.ones_like(t), t - t.mean()])
    coef, *_ = np.linalg.lstsq(a, v, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


# -- sections ---------------------------------------------------------------------------
def fig5_section(runs) -> list[str]:
    b, lin, nl = runs["Bead"], runs["Linear Galerkin"], runs["Nonlinear Galerkin"]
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
