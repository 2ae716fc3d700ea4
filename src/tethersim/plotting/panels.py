"""The paper's standard panels: u(l/2), w(l/2), v(l) and T(0)/(m Omega^2 L) against orbits."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = [("u_mid", "u(l/2) [m]"), ("w_mid", "w(l/2) [m]"), ("v_end", "v(l) [m]"),
          ("tension0_nd", "T(0) / (m Omega^2 L)")]
STYLES = {"Bead": dict(color="k", lw=1.0), "Linear Galerkin": dict(color="tab:blue", lw=0.9, ls="--"),
          "Nonlinear Galerkin": dict(color="tab:red", lw=0.9, ls="-.")}


def label_of(ds) -> str:
    """The paper's legend for a result: "Bead", "Linear Galerkin", "Nonlinear Galerkin"."""
    label = ds.attrs.get("model_label")
    if label:
        return str(label)
    if ds.attrs.get("model_kind") == "bead":
        return "Bead"
    return "Nonlinear Galerkin" if int(ds.attrs.get("nonlinear", 1)) else "Linear Galerkin"


def _style(label):
    for key, style in STYLES.items():
        if label.startswith(key):
            return style
    return {}


def panels(results, title: str = ""):
    """A figure of the four panels with every result overlaid; results: [(label, ds)]."""
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(7.5, 9.0), sharex=True)
    for label, ds in results:
        x = ds["orbits"].values
        for ax, (name, _) in zip(axes, PANELS):
            if name in ds:
                ax.plot(x, ds[name].values, label=label, **_style(label))
        if ds.attrs.get("status") == "diverged":
            for ax in axes:
                ax.axvline(float(ds.attrs["divergence_orbits"]), color=_style(label).get("color", "0.5"),
                           lw=0.6, ls=":")
    for ax, (_, ylabel) in zip(axes, PANELS):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [orbits]")
    axes[0].legend(loc="upper right", fontsize=8)
    if title:
        axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def panel_table(results):
    """The data behind the panels as one table (pandas DataFrame), for saving beside a figure."""
    import pandas as pd
    frames = []
    for label, ds in results:
        cols = {"model": label, "orbits": ds["orbits"].values}
        for name, _ in PANELS:
            if name in ds:
                cols[name] = ds[name].values
        frames.append(pd.DataFrame(cols))
    return pd.concat(frames, ignore_index=True)


def modes_figure(rows, title: str = ""):
    """Fig. 9: time of divergence (orbits) against the number of modes.

    rows: [(n_modes, divergence_orbits or nan, end_orbits)]; a run that did not
    diverge is drawn at its end time with an open marker.
    """
    fig, ax = plt.subplots(figsize=(6, 4))
    n = np.array([r[0] for r in rows])
    div = np.array([r[1] for r in rows], float)
    end = np.array([r[2] for r in rows], float)
    hit = np.isfinite(div)
    ax.plot(n[hit], div[hit], "ko-", label="diverged at")
    if (~hit).any():
        ax.plot(n[~hit], end[~hit], "o", mfc="none", mec="k", label="no divergence (run end)")
    ax.set_xlabel("number of modes (n, n)")
    ax.set_ylabel("time of divergence [orbits]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def retrieval_histories(ds, title: str = ""):
    """The reel and the tether during a retrieval: length, reel rate, libration angles,
    lateral mid-point displacements and the tension at the shuttle."""
    x = ds["orbits"].values
    fig, axes = plt.subplots(5, 1, figsize=(7.5, 10.0), sharex=True)
    axes[0].plot(x, ds["length"].values / 1e3, "k")
    axes[0].set_ylabel("l [km]")
    axes[1].plot(x, ds["length_rate"].values, "k")
    axes[1].set_ylabel("dl/dt [m/s]")
    axes[2].plot(x, np.degrees(ds["theta"].values), "k", label="theta (in plane)")
    axes[2].plot(x, np.degrees(ds["phi"].values), "tab:red", label="phi (out of plane)")
    axes[2].set_ylabel("libration [deg]")
    axes[2].legend(fontsize=8)
    axes[3].plot(x, ds["u_mid"].values, "k", lw=0.7, label="u(l/2)")
    axes[3].plot(x, ds["w_mid"].values, "tab:red", lw=0.7, label="w(l/2)")
    axes[3].set_ylabel("lateral [m]")
    axes[3].legend(fontsize=8)
    axes[4].plot(x, ds["tension0"].values, "k", lw=0.7)
    axes[4].set_ylabel("T(0) [N]")
    axes[4].set_xlabel("time [orbits]")
    for ax in axes:
        ax.grid(alpha=0.3)
    if title:
        axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig
