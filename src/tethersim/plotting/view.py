"""The 3-D view of the tether, shared by snapshots and animations.

One figure, its artists made once and updated per time (an animation redraws the
same artists, it never builds a figure per frame). Data go to matplotlib's axes
unchanged: plot x = X (or x_b), plot y = Y (or y_b), plot z = Z (or z_b), with y
the vertical axis of the view and inverted, so that Y (toward the Earth) points
down and the subsatellite hangs below the shuttle as in the paper's figures.
The data are drawn in metres (ticks labelled in km). The axes keep equal scales; their size follows the tether (a cube around O of
half-size 1.1 max |p|), so a retrieval stays visible as it shortens.
"""
from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgba
from matplotlib.ticker import FuncFormatter

from .geometry import Shape, shape_at, tether_kind, trajectories

FIGSIZE = (8.0, 7.0)  # inches
DPI = 100             # so a snapshot is 800 x 700 pixels
TRAIL_ORBITS = 0.05   # default length of the fading trails
SUB_COLOUR, MID_COLOUR, TETHER_COLOUR = "tab:red", "tab:blue", "0.15"

AXIS_LABELS = {
    "lvlh": ("X  orbit normal [km]", "Y  to Earth [km]", "Z = X x Y [km]"),
    "body": ("x_b  lateral [km]", "y_b  along O->sub [km]", "z_b  lateral [km]"),
}
FRAME_NAMES = {"lvlh": "LVLH", "body": "body frame of the line O -> subsatellite"}


def _km(value, _pos=None):
    return f"{value / 1e3:g}"


def model_name(ds, kind):
    """'bead model', 'nonlinear Galerkin (3, 3) modes', ..."""
    a = ds.attrs
    if kind == "bead":
        return "bead model"
    if "lateral_modes" in a and "longitudinal_modes" in a:
        linear = "nonlinear" if int(a.get("nonlinear", 0)) else "linear"
        return f"{linear} Galerkin ({int(a['lateral_modes'])}, {int(a['longitudinal_modes'])}) modes"
    return f"{a.get('model_kind', kind)} model"


class TetherView:
    """A figure showing the tether of `ds` at any time index, in one frame.

    ``trail``: length of the fading trails of the subsatellite and the mid-point
    (orbits; 0 for none). The trails use every stored sample, whatever frames an
    animation draws.
    """

    def __init__(self, ds, frame: str = "lvlh", exaggerate: float = 1.0,
                 trail: float = TRAIL_ORBITS, figsize=FIGSIZE, dpi=DPI, trail_range=None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        self.ds, self.frame, self.exaggerate, self.trail = ds, frame, float(exaggerate), trail
        self.kind = tether_kind(ds)
        self._orbits = np.asarray(ds["orbits"].values, float)
        self._length = np.asarray(ds["length"].values, float) if "length" in ds else None
        lo, hi = trail_range if trail_range is not None else (0, len(self._orbits))
        self._trail_lo = lo
        self._sub, self._mid = (trajectories(ds, range(lo, hi), frame, exaggerate)
                                if trail > 0 else (np.zeros((0, 3)), np.zeros((0, 3))))
        self._box_sign = self._vertical_extent()

        self.fig = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.0, 0.04, 0.94, 0.86), projection="3d")
        self.ax = ax
        ax.view_init(elev=18, azim=-60, vertical_axis="y")
        ax.set_box_aspect((1, 1, 1))
        xl, yl, zl = AXIS_LABELS[frame]
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_zlabel(zl)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # data in metres, ticks in km
            axis.set_major_formatter(FuncFormatter(_km))
        marker = "o" if self.kind == "bead" else None
        (self.tether,) = ax.plot([], [], [], color=TETHER_COLOUR, lw=1.4, marker=marker, ms=3.0,
                                 gid="tether", label="tether")
        (self.sub,) = ax.plot([], [], [], "o", color=SUB_COLOUR, ms=9, gid="subsatellite",
                              label="subsatellite")
        (self.mid,) = ax.plot([], [], [], "o", color=MID_COLOUR, ms=5, gid="midpoint",
                              label="mid-point (l/2)")
        (self.shuttle,) = ax.plot([0.0], [0.0], [0.0], "s", color="k", ms=8, gid="shuttle",
                                  label="shuttle (O)")
        self.sub_trail = Line3DCollection([], lw=1.5, gid="subsatellite_trail", axlim_clip=True)
        self.mid_trail = Line3DCollection([], lw=1.2, gid="midpoint_trail", axlim_clip=True)
        ax.add_collection3d(self.sub_trail, autolim=False)
        ax.add_collection3d(self.mid_trail, autolim=False)
        self.fig.legend(handles=[self.tether, self.sub, self.mid, self.shuttle], loc="upper right",
                        fontsize=8, framealpha=0.7, bbox_to_anchor=(0.99, 0.95))
        self.fig.suptitle(f"{self.ds.attrs.get('scenario_name', 'tethersim')} - "
                          f"{model_name(self.ds, self.kind)}, {FRAME_NAMES[frame]}", fontsize=10)
        self.clock = self.fig.text(0.02, 0.95, "", fontsize=11, family="monospace", va="top")
        factor = (f"lateral displacements x {self.exaggerate:g} (body x, z)"
                  if self.exaggerate != 1.0 else "true scale (no exaggeration)")
        self.factor = self.fig.text(0.02, 0.02, factor, fontsize=10,
                                    color="tab:purple" if self.exaggerate != 1.0 else "0.3")

    def _vertical_extent(self):
        """-1 when the tether ever rises above O (the view then spans Y both ways)."""
        if len(self._sub) and np.any(self._sub[:, 1] < -0.15 * np.linalg.norm(self._sub, axis=1)):
            return -1.0
        return -0.15

    def shape(self, i: int) -> Shape:
        return shape_at(self.ds, i, self.frame, self.exaggerate)

    def update(self, i: int) -> Shape:
        """Draw time index i; returns the Shape drawn."""
        s = self.shape(i)
        self.index = int(i)
        p = s.points
        self.tether.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        self.sub.set_data_3d(*s.subsatellite[:, None])
        self.mid.set_data_3d(*s.midpoint[:, None])
        self._update_trails(i)
        radius = 1.1 * max(float(np.abs(p).max()) if p.size else 0.0, 1.0)
        self.ax.set_xlim(-radius, radius)
        self.ax.set_ylim(radius, self._box_sign * radius)  # inverted: Y down
        self.ax.set_zlim(-radius, radius)
        self.ax.set_box_aspect((2.0, 1.0 - self._box_sign, 2.0), zoom=1.15)
        length = self._length[i] if self._length is not None else s.material[0]
        text = f"t = {self._orbits[i]:8.4f} orbit\nl = {length / 1e3:8.4f} km"
        if self.kind == "bead":
            text += f"\nN = {s.n_beads:4d} beads"
        self.clock.set_text(text)
        return s

    def _update_trails(self, i):
        if not self.trail or not len(self._sub):
            return
        j = i - self._trail_lo
        k0 = int(np.searchsorted(self._orbits, self._orbits[i] - self.trail)) - self._trail_lo
        k0 = max(k0, 0)
        for path, coll, colour in ((self._sub, self.sub_trail, SUB_COLOUR),
                                   (self._mid, self.mid_trail, MID_COLOUR)):
            seg = path[k0:j + 1]
            if len(seg) < 2:
                coll.set_segments([])
                continue
            pairs = np.stack([seg[:-1], seg[1:]], axis=1)
            rgba = np.tile(to_rgba(colour), (len(pairs), 1))
            rgba[:, 3] = np.linspace(0.05, 0.9, len(pairs))  # fading into the past
            coll.set_segments(pairs)
            coll.set_color(rgba)

    def save(self, path):
        self.fig.savefig(path, dpi=self.fig.dpi)
