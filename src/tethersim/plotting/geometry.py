"""What is drawn: the tether's 3-D points at one time, in the chosen frame.

Pure functions of a results Dataset (tethersim.results) and a time index; no
matplotlib here. Two frames:

- ``"lvlh"``: the paper's LVLH axes (X orbit normal, Y toward the centre of the
  Earth, Z = X x Y), origin O at the shuttle.
- ``"body"``: the body frame of the line from O to the subsatellite
  (tethersim.frame): y_b along the line, x_b and z_b lateral. The frame turns with
  the line, so lateral motion is seen at the scale of the tether.

``exaggerate = K`` multiplies the body-x and body-z components (the lateral
displacements from the line O -> subsatellite) by K and leaves the component
along the line alone. In the body frame the drawn points are diag(K, 1, K) R p
(R the rows x_b, y_b, z_b); in LVLH they are R^T diag(K, 1, K) R p, the line
O -> subsatellite kept where it is. K = 1 draws the data exactly.

The drawn polyline runs from the subsatellite (index 0) to the shuttle at O (last).
What to draw is read from the roles the model declared for its outputs
(models/base.py ROLES, written as each variable's ``role`` attribute), not from the
model kind: the ``tether_points`` (subsatellite first; with a ``point_count`` only
that many rows are valid, the rest NaN padding), then O when they stop short of it.
With a ``segment_rest_length`` (the bead chain's links, the last one from O) the
material coordinate is the sum of the rest lengths inboard, and O is always
appended (the link N runs from O to bead N); without one the points are taken at
evenly spaced material coordinate xi = 1 .. 0 (the Galerkin model's).
Files written before roles were recorded are read by the variable names
(``bead_position``, ``n_beads``, ``link_rest_length``, ``tether_position``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frame import body_axes, libration_angles

FRAMES = ("lvlh", "body")


class PlotInputError(ValueError):
    """A Dataset or a request that cannot be drawn (said in one line)."""


@dataclass(frozen=True)
class Shape:
    """The drawn tether at one time."""

    points: np.ndarray        # (n, 3), subsatellite first, O last, in the chosen frame
    material: np.ndarray      # (n,) undeformed arc length from O, decreasing to 0
    subsatellite: np.ndarray  # (3,) == points[0]
    midpoint: np.ndarray      # (3,) the material point at l/2
    n_beads: int              # beads drawn (0 for a continuous model)


# the variable of each role in results written before roles were recorded
_LEGACY = {"tether_points": ("bead_position", "tether_position"), "point_count": ("n_beads",),
           "segment_rest_length": ("link_rest_length",)}


def _with_role(ds, role: str):
    """The name of the data variable declared with `role`, or None."""
    for name, var in ds.data_vars.items():
        if var.attrs.get("role") == role:
            return name
    return next((name for name in _LEGACY[role] if name in ds), None)


def tether_kind(ds) -> str:
    """'bead' (points joined by links from O) or 'galerkin' (a continuum sampled at
    fixed material points), from the roles of the result's outputs."""
    if _with_role(ds, "tether_points") is None:
        raise PlotInputError("the result has neither bead_position nor tether_position to draw")
    linked = _with_role(ds, "point_count") or _with_role(ds, "segment_rest_length")
    return "bead" if linked or "bead_position" in ds else "galerkin"


def check_dataset(ds) -> None:
    """Raise PlotInputError unless ds is a tethersim result with a tether to draw."""
    if "orbits" not in ds or "time" not in ds.dims:
        raise PlotInputError("not a tethersim result (no orbits over time)")
    name = _with_role(ds, "tether_points")
    if name is None:
        raise PlotInputError("the result has neither bead_position nor tether_position to draw")
    if ds[name].ndim != 3 or ds[name].shape[-1] != 3:
        raise PlotInputError(f"{name} is not (time, point, axis)")
    if ds.sizes["time"] == 0:
        raise PlotInputError("the result holds no time samples")


def _origin_appended(points, material):
    if np.linalg.norm(points[-1]) > 1e-9 * max(1.0, float(np.abs(points).max())):
        points = np.vstack([points, np.zeros(3)])
        material = np.append(material, 0.0)
    return points, material


def lvlh_points(ds, i: int):
    """(points, material): the data's tether points at time index i, O appended."""
    kind = tether_kind(ds)
    pos = np.asarray(ds[_with_role(ds, "tether_points")].values[i], float)
    if kind == "bead":
        count = _with_role(ds, "point_count")
        if count is not None and np.isfinite(ds[count].values[i]):
            n = int(ds[count].values[i])
        else:
            n = int(np.all(np.isfinite(pos), axis=1).sum())
        pos = pos[:n]
        if n == 0 or not np.all(np.isfinite(pos)):
            raise PlotInputError(f"bead positions at time index {i} are not finite")
        rest_name = _with_role(ds, "segment_rest_length")
        if rest_name is not None:
            rest = np.asarray(ds[rest_name].values[i, :n], float)
            material = np.cumsum(rest[::-1])[::-1]
        else:  # no rest lengths: the deformed arc length stands in
            chord = np.linalg.norm(np.diff(np.vstack([pos, np.zeros(3)]), axis=0), axis=1)
            material = np.cumsum(chord[::-1])[::-1]
        points = np.vstack([pos, np.zeros(3)])
        material = np.append(material, 0.0)
        return points, material
    pos = pos[np.all(np.isfinite(pos), axis=1)]
    if len(pos) < 2:
        raise PlotInputError(f"tether positions at time index {i} are not finite")
    length = float(ds["length"].values[i]) if "length" in ds else float(np.linalg.norm(pos[0]))
    material = length * np.linspace(1.0, 0.0, len(pos))
    return _origin_appended(pos, material)


def body_rotation(subsatellite) -> np.ndarray:
    """R with rows x_b, y_b, z_b (LVLH) of the line from O to `subsatellite`:
    body components are R @ p, and p = R.T @ body."""
    theta, phi = libration_angles(np.asarray(subsatellite, float))
    return np.vstack(body_axes(theta, phi))


def transform(points, subsatellite, frame: str = "lvlh", exaggerate: float = 1.0):
    """LVLH points -> drawn points in `frame`, lateral components times `exaggerate`."""
    if frame not in FRAMES:
        raise PlotInputError(f"unknown frame {frame!r} (expected lvlh or body)")
    points = np.asarray(points, float)
    if frame == "lvlh" and exaggerate == 1.0:
        return points.copy()
    rot = body_rotation(subsatellite)
    body = points @ rot.T
    body[..., 0] *= exaggerate
    body[..., 2] *= exaggerate
    return body if frame == "body" else body @ rot


def material_point(points, material, s):
    """The point at undeformed arc length s from O (linear along each link)."""
    m = material[::-1]
    p = points[::-1]
    return np.array([np.interp(s, m, p[:, k]) for k in range(3)])


def shape_at(ds, i: int, frame: str = "lvlh", exaggerate: float = 1.0) -> Shape:
    """The drawn tether at time index i."""
    points, material = lvlh_points(ds, i)
    length = float(ds["length"].values[i]) if "length" in ds else float(material[0])
    mid = material_point(points, material, 0.5 * length)
    sub = points[0]
    drawn = transform(np.vstack([points, mid]), sub, frame, exaggerate)
    n = len(points) - 1 if tether_kind(ds) == "bead" else 0
    return Shape(points=drawn[:-1], material=material, subsatellite=drawn[0],
                 midpoint=drawn[-1], n_beads=n)


def trajectories(ds, indices, frame: str = "lvlh", exaggerate: float = 1.0):
    """Subsatellite and mid-point, (len(indices), 3) each, each in the frame of its time."""
    sub, mid = [], []
    for i in indices:
        s = shape_at(ds, int(i), frame, exaggerate)
        sub.append(s.subsatellite)
        mid.append(s.midpoint)
    return np.array(sub).reshape(-1, 3), np.array(mid).reshape(-1, 3)


def time_index(ds, at) -> int:
    """The sample nearest `at` (orbits, or 'end' for the last one)."""
    orbits = np.asarray(ds["orbits"].values, float)
    if isinstance(at, str):
        text = at.strip().lower()
        if text in ("end", "last"):
            return len(orbits) - 1
        if text in ("start", "first"):
            return 0
        try:
            at = float(text)
        except ValueError:
            raise PlotInputError(f"--at {at!r}: expected a time in orbits or 'end'") from None
    at = float(at)
    lo, hi = float(orbits[0]), float(orbits[-1])
    tol = 1e-9 * max(1.0, abs(hi))
    if not np.isfinite(at) or at < lo - tol or at > hi + tol:
        raise PlotInputError(f"--at {at:g} orbit is outside the run ({lo:g} .. {hi:.6g} orbit)")
    return int(np.argmin(np.abs(orbits - at)))


def frame_indices(ds, start=None, end=None, every: int = 1) -> np.ndarray:
    """Time indices of an animation: samples with start <= orbits <= end, every k-th."""
    orbits = np.asarray(ds["orbits"].values, float)
    lo, hi = float(orbits[0]), float(orbits[-1])
    start = lo if start is None else float(start)
    end = hi if end is None else float(end)
    if every < 1:
        raise PlotInputError(f"--every {every}: expected a whole number >= 1")
    tol = 1e-9 * max(1.0, abs(hi))
    if not (np.isfinite(start) and np.isfinite(end)):
        raise PlotInputError(f"--start {start:g} .. --end {end:g}: not a time window")
    if start > hi + tol or end < lo - tol:
        raise PlotInputError(f"--start {start:g} .. --end {end:g} orbit is outside the run "
                             f"({lo:g} .. {hi:.6g} orbit)")
    if start > end:
        raise PlotInputError(f"--start {start:g} .. --end {end:g}: not a time window")
    idx = np.flatnonzero((orbits >= start - tol) & (orbits <= end + tol))[::every]
    if len(idx) == 0:
        raise PlotInputError(f"no sample between {start:g} and {end:g} orbit")
    return idx
