"""The drawn points of tethersim.plotting.geometry are the tether of the data.

A small real bead result (fig5 with 6 beads, 0.02 orbit), a synthetic retrieval
result whose bead count changes (NaN padding), and a synthetic Galerkin result.
"""
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import tethersim
from tethersim.frame import libration_angles
from tethersim.plotting import geometry as g

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"


@pytest.fixture(scope="module")
def bead_result(tmp_path_factory):
    sc = tethersim.load_scenario(FIG5, overrides={"model.beads": 6, "run.duration": "0.02 orbit",
                                                  "run.output_interval": "10 s"})
    path = tmp_path_factory.mktemp("plotting") / "fig5_6beads.nc"
    tethersim.write_netcdf(tethersim.simulate(sc), path)
    return tethersim.read_netcdf(path)


def retrieval_dataset(n_time=9, n_max=5, seed=1):
    """A bead result whose bead count drops 5 -> 1, padded with NaN as results.py does."""
    rng = np.random.default_rng(seed)
    counts = np.repeat(np.arange(n_max, 0, -1), int(np.ceil(n_time / n_max)))[:n_time]
    pos = np.full((n_time, n_max, 3), np.nan)
    rest = np.full((n_time, n_max), np.nan)
    length = np.empty(n_time)
    for k, n in enumerate(counts):
        rest[k, :n] = 100.0 + 10.0 * rng.random(n)
        arc = np.cumsum(rest[k, :n][::-1])[::-1]  # arc length from O of each bead
        length[k] = arc[0]
        # a bowed, tilted chain: Y down the line, a lateral bow in X and Z
        bow = np.sin(np.pi * arc / arc[0])
        pos[k, :n, 0] = 15.0 * bow + rng.normal(0, 1, n)
        pos[k, :n, 1] = arc * np.cos(0.2 + 0.01 * k)
        pos[k, :n, 2] = arc * np.sin(0.2 + 0.01 * k) - 8.0 * bow
    time = 60.0 * np.arange(n_time)
    return xr.Dataset(
        {"orbits": ("time", time / 5400.0), "length": ("time", length),
         "n_beads": ("time", counts.astype(float)),
         "bead_position": (("time", "bead", "axis"), pos),
         "link_rest_length": (("time", "bead"), rest)},
        coords={"time": time, "axis": ["X", "Y", "Z"]}, attrs={"title": "tethersim: synthetic"})


def galerkin_dataset(n_time=4, n_points=11):
    time = 100.0 * np.arange(n_time)
    xi = np.linspace(1.0, 0.0, n_points)
    length = 1000.0 - time
    pos = np.zeros((n_time, n_points, 3))
    for k in range(n_time):
        s = length[k] * xi
        pos[k, :, 0] = 20.0 * np.sin(np.pi * xi) * np.cos(k)
        pos[k, :, 1] = s
        pos[k, :, 2] = 30.0 * np.sin(np.pi * xi) + 0.1 * s
    return xr.Dataset(
        {"orbits": ("time", time / 5400.0), "length": ("time", length),
         "tether_position": (("time", "point", "axis"), pos)},
        coords={"time": time, "axis": ["X", "Y", "Z"]}, attrs={"title": "tethersim: galerkin"})


def test_lvlh_points_are_the_beads_then_the_shuttle(bead_result):
    ds = bead_result
    for i in range(ds.sizes["time"]):
        s = g.shape_at(ds, i, "lvlh")
        np.testing.assert_array_equal(s.points[:-1], ds["bead_position"].values[i])
        np.testing.assert_array_equal(s.points[-1], 0.0)
        np.testing.assert_array_equal(s.subsatellite, ds["bead_position"].values[i, 0])
        assert s.n_beads == 6
        assert np.isclose(s.material[0], float(ds["length"][i]), rtol=1e-13)


def test_midpoint_is_the_material_point_of_u_mid_w_mid(bead_result):
    """The drawn mid-point, in the body frame, has the data's u_mid and w_mid."""
    ds = bead_result
    for i in range(ds.sizes["time"]):
        s = g.shape_at(ds, i, "body")
        assert np.isclose(s.midpoint[0], float(ds["u_mid"][i]), rtol=0, atol=1e-9)
        assert np.isclose(s.midpoint[2], float(ds["w_mid"][i]), rtol=0, atol=1e-9)


def test_body_frame_rotated_back_is_the_data(bead_result):
    ds = bead_result
    i = ds.sizes["time"] - 1
    lvlh = g.shape_at(ds, i, "lvlh").points
    body = g.shape_at(ds, i, "body").points
    rot = g.body_rotation(lvlh[0])
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(body @ rot, lvlh, rtol=0, atol=1e-9 * 20e3)
    # the subsatellite lies on body y, at its distance from O; theta, phi are the data's
    r = np.linalg.norm(lvlh[0])
    np.testing.assert_allclose(body[0], [0.0, r, 0.0], atol=1e-9 * r)
    theta, phi = libration_angles(lvlh[0])
    assert np.isclose(theta, float(ds["theta"][i]), atol=1e-12)
    assert np.isclose(phi, float(ds["phi"][i]), atol=1e-12)


@pytest.mark.parametrize("k", [0.5, 10.0, 50.0])
def test_exaggeration_scales_only_the_lateral_components(bead_result, k):
    ds = bead_result
    i = 5
    plain = g.shape_at(ds, i, "body").points
    big = g.shape_at(ds, i, "body", exaggerate=k).points
    np.testing.assert_allclose(big[:, 0], k * plain[:, 0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(big[:, 2], k * plain[:, 2], rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(big[:, 1], plain[:, 1])
    # in LVLH the line O -> subsatellite stays where it is; the rest moves off it by k
    lvlh = g.shape_at(ds, i, "lvlh").points
    lvlh_k = g.shape_at(ds, i, "lvlh", exaggerate=k).points
    np.testing.assert_allclose(lvlh_k[0], lvlh[0], atol=1e-9)
    rot = g.body_rotation(lvlh[0])
    np.testing.assert_allclose(lvlh_k @ rot.T, big, atol=1e-8)


def test_retrieval_padding_is_dropped():
    ds = retrieval_dataset()
    for i in range(ds.sizes["time"]):
        n = int(ds["n_beads"][i])
        s = g.shape_at(ds, i, "lvlh")
        assert s.points.shape == (n + 1, 3) and s.n_beads == n
        assert np.all(np.isfinite(s.points))
        np.testing.assert_array_equal(s.points[:-1], ds["bead_position"].values[i, :n])
        np.testing.assert_allclose(s.material[:-1],
                                   np.cumsum(ds["link_rest_length"].values[i, :n][::-1])[::-1])
        body = g.shape_at(ds, i, "body", exaggerate=3.0).points
        assert body.shape == (n + 1, 3) and np.all(np.isfinite(body))
    sub, mid = g.trajectories(ds, range(ds.sizes["time"]))
    np.testing.assert_array_equal(sub, ds["bead_position"].values[:, 0])
    assert np.all(np.isfinite(mid))


def test_midpoint_interpolates_along_the_links():
    ds = retrieval_dataset()
    i = 0
    pos = ds["bead_position"].values[i]
    arc = np.append(np.cumsum(ds["link_rest_length"].values[i][::-1])[::-1], 0.0)
    pts = np.vstack([pos, np.zeros(3)])
    half = 0.5 * float(ds["length"][i])
    j = int(np.flatnonzero(arc >= half)[-1])  # the bead just outboard of l/2
    f = (half - arc[j + 1]) / (arc[j] - arc[j + 1])
    expected = pts[j + 1] + f * (pts[j] - pts[j + 1])
    np.testing.assert_allclose(g.shape_at(ds, i).midpoint, expected, rtol=1e-13)


def test_galerkin_points_are_tether_position():
    ds = galerkin_dataset()
    for i in range(ds.sizes["time"]):
        s = g.shape_at(ds, i, "lvlh")
        np.testing.assert_array_equal(s.points, ds["tether_position"].values[i])
        assert s.n_beads == 0
        # the material point at l/2 is the middle one of 11 evenly spaced ones
        np.testing.assert_allclose(s.midpoint, ds["tether_position"].values[i, 5], rtol=1e-12)
    body = g.shape_at(ds, 2, "body", exaggerate=4.0)
    plain = g.shape_at(ds, 2, "body")
    np.testing.assert_allclose(body.points[:, 0], 4.0 * plain.points[:, 0], atol=1e-9)


def test_time_index_and_window(bead_result):
    ds = bead_result
    orbits = ds["orbits"].values
    assert g.time_index(ds, "end") == len(orbits) - 1
    assert g.time_index(ds, 0.0) == 0
    assert g.time_index(ds, str(orbits[3] + 1e-6)) == 3
    for bad in (-0.1, 0.5, "soon", float("nan")):
        with pytest.raises(g.PlotInputError):
            g.time_index(ds, bad)
    np.testing.assert_array_equal(g.frame_indices(ds), np.arange(len(orbits)))
    np.testing.assert_array_equal(g.frame_indices(ds, every=3), np.arange(len(orbits))[::3])
    idx = g.frame_indices(ds, start=orbits[2], end=orbits[6], every=2)
    np.testing.assert_array_equal(idx, [2, 4, 6])
    for kw in ({"start": 0.01, "end": 0.005}, {"start": 1.0}, {"every": 0}):
        with pytest.raises(g.PlotInputError):
            g.frame_indices(ds, **kw)
    with pytest.raises(g.PlotInputError):
        g.transform(np.zeros((2, 3)), np.array([0, 1.0, 0]), frame="orbit")


def test_not_a_tether_result_is_refused():
    ds = xr.Dataset({"orbits": ("time", [0.0, 0.1])}, coords={"time": [0.0, 540.0]})
    with pytest.raises(g.PlotInputError, match="neither"):
        g.check_dataset(ds)
    with pytest.raises(g.PlotInputError, match="not a tethersim result"):
        g.check_dataset(xr.Dataset({"x": ("y", [1.0])}))
