"""The scalar measures of analysis/measures.py on synthetic signals with known answers."""
import math

import numpy as np
import pytest
import xarray as xr

from tethersim.analysis import measures as m

OMEGA = 2 * math.pi / 5400.0


def dataset(t, u, w, v, **attrs):
    ds = xr.Dataset({"u_mid": ("time", u), "w_mid": ("time", w), "v_end": ("time", v)},
                    coords={"time": t})
    ds.attrs.update({"status": "completed", "end_time_s": float(t[-1]),
                     "orbital_rate_rad_s": OMEGA} | attrs)
    return ds


T = np.arange(0.0, 5400.0, 5.0)
F = 1.0 / 300.0  # lateral frequency, Hz
W = 2 * math.pi * F


def test_divergence_time_from_the_run_status():
    ds = dataset(T, 0 * T, 0 * T, 0 * T)
    assert math.isnan(m.divergence_time(ds))
    ds.attrs.update(status="diverged", divergence_time_s=1234.5)
    assert m.divergence_time(ds) == 1234.5
    s = m.summarize(ds)
    assert s["divergence_time_s"] == 1234.5
    assert s["divergence_orbits"] == pytest.approx(1234.5 * OMEGA / (2 * math.pi))


def test_final_amplitudes_see_only_the_last_window():
    # u decays from 100 m to 10 m in the first half and then holds 10 m; w holds 30 m
    env = np.where(T < 2700, 100 - 90 * T / 2700, 10.0)
    u = 5.0 + env * np.sin(W * T)
    w = -2.0 + 30.0 * np.cos(W * T)
    a_u, a_w = m.lateral_amplitudes(dataset(T, u, w, 0 * T), fraction=0.25)
    # sampling 5 s at a 300 s period: peaks are missed by at most 1 - cos(pi/60)
    assert a_u == pytest.approx(10.0, rel=2e-3)
    assert a_w == pytest.approx(30.0, rel=2e-3)


@pytest.mark.parametrize("a,b,delta_deg", [(20.0, 20.0, 90.0), (20.0, 20.0, -90.0),
                                           (20.0, 10.0, 90.0), (20.0, 20.0, 45.0),
                                           (20.0, 5.0, 0.0)])
def test_skip_rope_index_and_phase_of_ellipses(a, b, delta_deg):
    d = math.radians(delta_deg)
    u = a * np.cos(W * T)
    w = b * np.cos(W * T - d)
    index, phase = m.skip_rope(dataset(T, u, w, 0 * T))
    # principal amplitudes of x = a cos, y = b cos(. - d): eigenvalues of
    # [[a^2, ab cos d], [ab cos d, b^2]] / 2
    lam = np.linalg.eigvalsh(np.array([[a * a, a * b * math.cos(d)],
                                       [a * b * math.cos(d), b * b]]))
    expect = math.sqrt(max(lam[0], 0) / lam[1])
    # the last window (1350 s) holds 4.5 periods, not a whole number: the averages
    # carry an O(1 / (periods)) error, ~1e-2 at most
    assert index == pytest.approx(expect, abs=0.03)
    assert phase == pytest.approx(delta_deg, abs=3.0)


def test_circle_is_a_skip_rope_and_a_line_is_not():
    circle = dataset(T, 20 * np.cos(W * T), 20 * np.sin(W * T), 0 * T)
    index, phase = m.skip_rope(circle)
    assert index == pytest.approx(1.0, abs=0.02)
    assert phase == pytest.approx(90.0, abs=1.0)
    assert m.summarize(circle)["skip_rope"] is True
    line = dataset(T, 20 * np.cos(W * T), 10 * np.cos(W * T), 0 * T)
    index, phase = m.skip_rope(line)
    assert index == pytest.approx(0.0, abs=1e-6)
    assert abs(phase) == pytest.approx(0.0, abs=1e-3)
    assert m.summarize(line)["skip_rope"] is False
    # a circle too small to matter (1 cm) is not counted
    tiny = dataset(T, 0.01 * np.cos(W * T), 0.01 * np.sin(W * T), 0 * T)
    assert m.summarize(tiny)["skip_rope"] is False


@pytest.mark.parametrize("f", [1 / 300.0, 1 / 137.0, 1 / 61.0])
def test_dominant_frequency_of_a_sinusoid_with_trend_and_noise(f):
    rng = np.random.default_rng(3)
    x = 3.0 + 0.01 * T + 2.0 * np.sin(2 * math.pi * f * T + 0.3) + 0.2 * rng.standard_normal(T.size)
    est = m.dominant_frequency(T, x)
    # parabolic interpolation of a Hann-windowed, zero-padded peak: well within
    # a tenth of the raw bin 1 / 5400 s
    assert est == pytest.approx(f, abs=0.1 / 5400.0)


def test_dominant_frequency_on_a_non_uniform_grid():
    t = np.sort(np.concatenate([T, [1234.5, 4000.25], [T[-1] + 1.0]]))
    assert m.dominant_frequency(t, np.sin(W * t)) == pytest.approx(F, abs=0.1 / 5400.0)


def test_bobbing_ratio_two_for_foreshortening():
    # skip-rope: lateral whirl at F; foreshortening bobbing at 2 F (the square of u)
    u = 20 * np.cos(W * T)
    w = 20 * np.sin(W * T + 0.4)
    v = -0.5 - 0.01 * u ** 2 + 0.001 * w
    ds = dataset(T, u, w, v)
    assert m.bobbing_ratio(ds, fraction=0.5) == pytest.approx(2.0, rel=0.02)
    f_lat, f_long = m.frequencies(ds, fraction=0.5)
    assert f_lat == pytest.approx(F, rel=0.01)
    assert f_long == pytest.approx(2 * F, rel=0.01)


def test_bobbing_ratio_of_an_unrelated_longitudinal_mode():
    u = 20 * np.cos(W * T)
    v = 0.3 * np.sin(2 * math.pi * 0.0113 * T)
    assert m.bobbing_ratio(dataset(T, u, 0 * T, v), fraction=0.5) == pytest.approx(0.0113 / F, rel=0.02)


def test_measures_of_too_short_or_flat_runs_are_nan():
    short = dataset(T[:3], T[:3], T[:3], T[:3])
    s = m.summarize(short)
    for key in ("u_mid_amplitude_m", "skip_rope_index", "bobbing_ratio"):
        assert math.isnan(s[key]), key
    assert s["skip_rope"] is None  # unknown, not "no"
    flat = m.summarize(dataset(T, 0 * T, 0 * T, 0 * T))
    assert flat["u_mid_amplitude_m"] == 0.0
    assert math.isnan(flat["skip_rope_index"]) and math.isnan(flat["bobbing_ratio"])
    assert flat["skip_rope"] is None


def test_window_fraction_is_checked():
    with pytest.raises(ValueError):
        m.lateral_amplitudes(dataset(T, T, T, T), fraction=0.0)
