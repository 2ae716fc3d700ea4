"""The numbers the report measures on a run, and how it prints them.

Windows in orbits, amplitudes (half ranges), the largest difference between two runs,
the bobbing frequencies, the amplitude at one frequency, a run's status in words.
The spectral measures themselves are tethersim.analysis.measures'.
"""
from __future__ import annotations

import math

import numpy as np

from ..analysis import measures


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
        # the reason: the state blew up, or the integrator's step collapsed
        why = str(ds.attrs.get("status_message", "")).split(" at t")[0]
        return (f"diverged at {float(ds.attrs['divergence_orbits']):.3f} orbit"
                + (f" ({why})" if why else ""))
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
