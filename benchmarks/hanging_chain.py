"""A hanging tether at constant length, in tethersim and in MoorDyn (v2, PyPI `moordyn`).

The simplified system (docs/bead_model.md, environment/simplified.py) at constant
length: 20 km of tether under uniform gravity g, the shuttle fixed, the subsatellite
(mass m) held on the vertical. Its small lateral motion is a string with tension
T(x) = g (m + rho x), x the unstretched length above the subsatellite, both ends
held laterally. With s = x + m / rho and w = W(s) cos(omega t):

    rho w_tt = (T w_x)_x   ->   g (s W')' + omega^2 W = 0,
    W = A J0(z) + B Y0(z),  z = 2 omega sqrt(s / g),

and W = 0 at s = a = m / rho and at s = a + l gives the frequency equation

    J0(z_a) Y0(z_b) - J0(z_b) Y0(z_a) = 0,  z_a = 2 omega sqrt(a / g),
                                            z_b = 2 omega sqrt((a + l) / g),

whose smallest root is the first lateral frequency (the static stretch, a strain of
at most 8e-4, is left out: closed_form_frequency).

MoorDyn gets the same chain: tethersim's bead masses and rest lengths, its initial
bead positions and velocities, the bottom end pinned where tethersim's subsatellite
starts (MoorDyn's fixed point; tethersim's subsatellite may still move along the
vertical, a second-order effect on lateral motion), no water (density 0: no
buoyancy, no drag, no added mass). Its line nodes carry rho times their
neighbouring half-segments; tethersim's last bead carries the whole of the link to
the shuttle (1.5 rho l_i), so the last node is a free point of the extra mass
between two lines. Frame: tethersim's (X, Y, Z), Y along gravity, is MoorDyn's
x = Z, y = X, z = -Y (z up).

Run:  python benchmarks/hanging_chain.py     (needs pip install ".[peers]")
"""
from __future__ import annotations

import contextlib
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, curve_fit
from scipy.special import j0, y0

SCENARIO = Path(__file__).parent.parent / "scenarios" / "fig8_simplified_retrieval.toml"


def closed_form_frequency(gravity, mass, rho, length):
    """First lateral frequency (rad/s) of the hanging string with an end weight."""
    a, b = mass / rho, mass / rho + length

    def f(omega):
        za, zb = 2 * omega * np.sqrt(a / gravity), 2 * omega * np.sqrt(b / gravity)
        return j0(za) * y0(zb) - j0(zb) * y0(za)

    # below the first root f keeps one sign; the uniform string of the mean tension
    # bounds the root: pi c / l with c^2 from the least and the largest tension
    lo = 0.5 * np.pi / length * np.sqrt(gravity * a)
    hi = 2.0 * np.pi / length * np.sqrt(gravity * b)
    grid = np.linspace(lo, hi, 400)
    vals = f(grid)
    k = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    return brentq(f, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)


def chain_frequencies(masses, lengths, tension, free):
    """Lateral eigenfrequencies (rad/s, ascending) of the discrete chain at rest: links of
    (stretched) `lengths` and `tension`, beads `free` move laterally."""
    k = tension / lengths  # a link's lateral stiffness: its tension over its length
    n = masses.size
    stiff = np.zeros((n, n))
    for j in range(n):  # link j joins bead j + 1 (the shuttle for the last) to bead j
        stiff[j, j] += k[j]
        if j + 1 < n:
            stiff[j + 1, j + 1] += k[j]
            stiff[j, j + 1] -= k[j]
            stiff[j + 1, j] -= k[j]
    idx = np.flatnonzero(free)
    kk = stiff[np.ix_(idx, idx)]
    m = np.sqrt(masses[idx])
    eig = np.linalg.eigvalsh(kk / m[:, None] / m[None, :])
    return np.sqrt(eig)


@dataclass
class Chain:
    """tethersim's chain at its initial state, in tethersim's frame (bead 0 the subsatellite)."""
    model: object
    y0: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    masses: np.ndarray
    rest: np.ndarray
    gravity: float
    rho: float
    ea: float
    mass: float
    length: float


def tethersim_chain(beads=40, amplitude="1 m", method=None):
    """The hanging chain as a tethersim bead model: Fig. 8's simplified system at
    constant length (law none), its first lateral mode at `amplitude`."""
    import tethersim
    from tethersim.control import build_control
    from tethersim.models import build_model

    overrides = {"model.kind": "bead", "model.beads": beads, "control.law": "none",
                 "initial.amplitude": ["0 km", "0 km", amplitude],
                 "run.stop_at_final_length": False}
    if method:
        overrides["run.method"] = method
    sc = tethersim.load_scenario(SCENARIO, overrides)
    model = build_model(sc, build_control(sc))
    y = model.initial_state()
    pos, vel = model.bead_states(y)
    s = model.system
    return Chain(model, y, pos, vel, model.chain.masses(), model.chain.rest_lengths(),
                 float(s.gravity), float(s.tether_density), float(s.axial_stiffness),
                 float(s.subsatellite_mass), float(np.sum(model.chain.rest_lengths())))


def static_tension(chain):
    """Each link's tension at rest: g times the mass below it."""
    return chain.gravity * np.cumsum(chain.masses)


def stretched_lengths(chain):
    return chain.rest * (1.0 + static_tension(chain) / chain.ea)


def discrete_frequency(chain, stretched=True):
    """The chain's first lateral frequency (rad/s); stretched=False: with the rest
    lengths, the discrete counterpart of closed_form_frequency."""
    free = np.ones(chain.masses.size, bool)
    free[0] = False  # the subsatellite is held on the vertical
    lengths = stretched_lengths(chain) if stretched else chain.rest
    return float(chain_frequencies(chain.masses, lengths, static_tension(chain), free)[0])


def run_tethersim(chain, t_end, t_out, method="DOP853-compiled", rtol=1e-8, atol=None,
                  bead=None):
    """(t, lateral Z of `bead` (m) at t_out, CPU s, steps): integrate_segment on the model."""
    from tethersim.integrate import integrate_segment

    bead = chain.masses.size // 2 if bead is None else bead
    atol = rtol * 1e-3 if atol is None else atol
    model = chain.model
    c0 = time.process_time()
    seg = integrate_segment(model.rhs, 0.0, chain.y0, t_end, t_out, (), method, rtol, atol)
    c1 = time.process_time()
    z = np.array([model.bead_states(y)[0][bead, 2] for y in seg.y])
    return np.asarray(seg.t), z, c1 - c0, seg.n_steps


# ---------------------------------------------------------------- MoorDyn

def _to_moordyn(p):
    """tethersim (X, Y, Z), Y along gravity -> MoorDyn (x, y, z), z up."""
    p = np.atleast_2d(p)
    return np.column_stack([p[:, 2], p[:, 0], -p[:, 1]])


def moordyn_input(chain, dt, scheme="rk4"):
    """The MoorDyn v2 input file of the chain: the tether from the subsatellite (a fixed
    point) to a free point P (the last bead, its extra mass as the point's own), and
    one segment from P to the fixed shuttle."""
    n = chain.masses.size
    rest = chain.rest
    interior = chain.rho * 0.5 * (rest[:-2] + rest[1:-1])
    if not np.allclose(chain.masses[1:-1], interior, rtol=1e-12):
        raise ValueError("the chain's interior beads are not rho times their half-links")
    if not np.allclose(rest[:-1], rest[0], rtol=1e-12):
        raise ValueError("MoorDyn's line has equal segments: the chain's links differ")
    extra = chain.masses[-1] - chain.rho * 0.5 * (rest[-2] + rest[-1])
    bottom = _to_moordyn(chain.pos[0])[0]
    p_last = _to_moordyn(chain.pos[-1])[0]
    diam = 1e-3
    lines = [
        "--------------------- MoorDyn Input File ------------------------------------",
        "hanging tether, the simplified system at constant length",
        "----------------------- LINE TYPES ------------------------------------------",
        "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
        "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
        f"tether {diam:.17g} {chain.rho:.17g} {chain.ea:.17g} 0 0 0 0 0 0",
        "---------------------- POINT PROPERTIES --------------------------------",
        "ID Type X Y Z Mass Volume CdA Ca",
        "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)",
        f"1 Fixed {bottom[0]:.17g} {bottom[1]:.17g} {bottom[2]:.17g} 0 0 0 0",
        f"2 Free {p_last[0]:.17g} {p_last[1]:.17g} {p_last[2]:.17g} {extra:.17g} 0 0 0",
        "3 Fixed 0 0 0 0 0 0 0",
        "---------------------- LINES ----------------------------------------",
        "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
        "(#) (name) (#) (#) (m) (-) (-)",
        f"1 tether 1 2 {np.sum(rest[:-1]):.17g} {n - 1} -",
        f"2 tether 2 3 {rest[-1]:.17g} 1 -",
        "---------------------- OPTIONS -----------------------------------------",
        "0 writeLog",
        f"{dt:.17g} dtM",
        f"{chain.gravity:.17g} g",
        "0 WtrDnsty",
        f"{2 * chain.length:.17g} WtrDpth",
        f"{scheme} tScheme",
        "1 disableOutput",
        "------------------------- need this line --------------------------------------",
    ]
    return "\n".join(lines) + "\n"


def _state_file(chain, template: bytes) -> bytes:
    """MoorDyn's state file (SaveState) with the chain's positions and velocities.

    Layout (MoorDyn 2.x, Time.hpp SaveState, State::Serialize): 'MoorDyn', two version
    bytes, the number of words, then per object (points, then lines) its rows, 6 and
    rows x (x, y, z, vx, vy, vz) as little-endian doubles; a free point is one row,
    a line its interior nodes."""
    head, words = template[:9], template[9:]
    if head[:7] != b"MoorDyn":
        raise ValueError("not a MoorDyn state file")
    data = np.frombuffer(words, "<u8").copy()
    vals = data[1:].view("<f8")
    n = chain.masses.size
    pos, vel = _to_moordyn(chain.pos), _to_moordyn(chain.vel)
    blocks = []
    i = 1  # the object count
    for _ in range(int(data[i])):
        i += 1
        rows, cols = int(data[i]), int(data[i + 1])
        blocks.append((i + 2, rows, cols))
        i += 1 + rows * cols
    # objects in the file's order: points 1, 2 (free), 3, line 1, line 2
    fills = {1: np.hstack([pos[-1:], vel[-1:]]),  # the free point: the last bead
             3: np.hstack([pos[1:n - 1], vel[1:n - 1]])}  # line 1's interior nodes
    for k, rows_data in fills.items():
        start, rows, cols = blocks[k]
        if (rows, cols) != rows_data.shape:
            raise ValueError(f"MoorDyn state block {k} is {rows}x{cols}, expected "
                             f"{rows_data.shape}")
        vals[start - 1:start - 1 + rows * cols] = rows_data.ravel()
    return head + data.tobytes()


@contextlib.contextmanager
def _quiet():
    """MoorDyn prints its banner and log on the C stdout: send it to /dev/null."""
    fd = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)
        os.close(null)


def run_moordyn(chain, t_out, dt, scheme="rk4", node=None):
    """(t, lateral Z of line 1's `node` at t_out, CPU s): MoorDyn from the chain's state."""
    import moordyn

    node = chain.masses.size // 2 if node is None else node
    with tempfile.TemporaryDirectory() as tmp, _quiet():
        path = Path(tmp) / "chain.txt"
        path.write_text(moordyn_input(chain, dt, scheme))
        system = moordyn.Create(str(path))
        moordyn.Init_NoIC(system, [], [])
        state = Path(tmp) / "state.bin"
        moordyn.SaveState(system, str(state))
        state.write_bytes(_state_file(chain, state.read_bytes()))
        moordyn.LoadState(system, str(state))
        line = moordyn.GetLine(system, 1)
        out = np.zeros(len(t_out))
        t = 0.0
        c0 = time.process_time()
        for k, tk in enumerate(t_out):
            if tk > t:
                moordyn.Step(system, [], [], t, tk - t)
                t = tk
            # MoorDyn x is tethersim's Z; before the first step the line's nodes are
            # not yet set from the loaded state
            out[k] = moordyn.GetLineNodePos(line, node)[0] if tk > 0 else \
                _to_moordyn(chain.pos[node])[0, 0]
        c1 = time.process_time()
        moordyn.Close(system)
    return np.asarray(t_out), out, c1 - c0


def fitted_frequency(t, z, guesses):
    """The first of the frequencies of z(t) ~ sum_k (a_k cos w_k t + b_k sin w_k t) + c,
    least squares, started from `guesses` (rad/s; the first two lateral modes: a sine
    start holds a few per cent of the second)."""
    guesses = tuple(guesses)
    k = len(guesses)

    def model(t, *p):
        w, a, b = p[:k], p[k:2 * k], p[2 * k:3 * k]
        return p[-1] + sum(a[i] * np.cos(w[i] * t) + b[i] * np.sin(w[i] * t)
                           for i in range(k))
    p0 = guesses + (z[0] - z.mean(),) + (0.0,) * (2 * k - 1) + (z.mean(),)
    popt, _ = curve_fit(model, t, z, p0=p0, xtol=1e-14, ftol=1e-14, maxfev=20000)
    return float(popt[0])


def lateral_frequencies(chain, modes=2):
    """The chain's first lateral eigenfrequencies (rad/s), as in discrete_frequency."""
    free = np.ones(chain.masses.size, bool)
    free[0] = False
    return chain_frequencies(chain.masses, stretched_lengths(chain),
                             static_tension(chain), free)[:modes]


def frequencies(chain, periods=3, outputs_per_period=200, moordyn_dt=0.05,
                with_moordyn=True):
    """Closed form, discrete chain, and the fitted first lateral frequency of both codes."""
    w_cf = closed_form_frequency(chain.gravity, chain.mass, chain.rho, chain.length)
    guesses = lateral_frequencies(chain)
    t_out = np.linspace(0.0, periods * 2 * np.pi / w_cf, periods * outputs_per_period + 1)
    t, z_ts, cpu_ts, steps = run_tethersim(chain, t_out[-1], t_out)
    if with_moordyn:
        _, z_md, cpu_md = run_moordyn(chain, t_out, moordyn_dt)
    else:
        z_md, cpu_md = None, None
    return {"closed form": w_cf, "chain": discrete_frequency(chain),
            "chain, rest lengths": discrete_frequency(chain, stretched=False),
            "tethersim": fitted_frequency(t, z_ts, guesses),
            "MoorDyn": fitted_frequency(t, z_md, guesses) if with_moordyn else None,
            "cpu": (cpu_ts, cpu_md), "t": t, "z": (z_ts, z_md)}


# the default path of a bead chain at a fixed reel: RKN4 from rtol 1e-3 up, RKN12 below
DEFAULT = "default (RKN4 / RKN12)"
TETHERSIM_PATHS = {  # path -> tolerances (rtol = atol x 1e3, the scenarios' rule)
    DEFAULT: (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    "DOP853-compiled-vectors": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    "DOP853-compiled": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    "DOP853-compiled-cartesian": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    "RODAS4-compiled-cartesian": (1e-3, 1e-4, 1e-5, 1e-6, 1e-7),
}
MOORDYN_STEPS = {"rk4": (0.25, 0.2, 0.1, 0.05, 0.02, 0.01)}


def _work_precision():
    """The sibling module work_precision.py (its tables, plots and the default's methods)."""
    import sys
    sys.path.insert(0, str(Path(__file__).parent))
    import work_precision
    return work_precision


def work_precision(chain, periods=3, outputs_per_period=50, repeat=3):
    """{path: [(setting, CPU s, error)]}: error = largest lateral error of the middle
    bead over `periods` first-mode periods, over the amplitude, against each code's own
    tight run (tethersim DOP853-compiled at rtol 1e-12; MoorDyn RK4 at dt = 2.5 ms).
    Also the difference between the two tight runs."""
    wp = _work_precision()
    w_cf = closed_form_frequency(chain.gravity, chain.mass, chain.rho, chain.length)
    t_out = np.linspace(0.0, periods * 2 * np.pi / w_cf, periods * outputs_per_period + 1)
    amp = np.max(np.abs(chain.pos[:, 2]))
    for method in TETHERSIM_PATHS:  # compile / cache load outside the timing
        for tol in (1e-2, 1e-6):
            run_tethersim(chain, 1.0, [0.0, 1.0], wp.method_of(method, tol))
    _, z_ref, *_ = run_tethersim(chain, t_out[-1], t_out, rtol=1e-12, atol=1e-15)
    _, z_mref, _ = run_moordyn(chain, t_out, 0.0025)
    out = {}
    for method, tols in TETHERSIM_PATHS.items():
        rows = []
        for tol in tols:
            cpu = np.inf
            for _ in range(repeat):
                _, z, c, steps = run_tethersim(chain, t_out[-1], t_out,
                                               wp.method_of(method, tol), tol, tol * 1e-3)
                cpu = min(cpu, c)
            rows.append((tol, cpu, float(np.max(np.abs(z - z_ref))) / amp))
        out[method] = rows
    for scheme, steps in MOORDYN_STEPS.items():
        rows = []
        for dt in steps:
            cpu = np.inf
            for _ in range(repeat):
                _, z, c = run_moordyn(chain, t_out, dt, scheme)
                cpu = min(cpu, c)
            rows.append((dt, cpu, float(np.max(np.abs(z - z_mref))) / amp))
        out[f"MoorDyn {scheme}"] = rows
    return out, float(np.max(np.abs(z_ref - z_mref))) / amp


def main():
    wp = _work_precision()

    chain = tethersim_chain()
    f = frequencies(chain)
    w_cf = f["closed form"]
    print(f"# hanging_chain.py  {wp.stamp()}\n{wp.machine()}")
    print(f"\nFirst lateral frequency, 20 km, 40 segments, first mode at 1 m "
          f"(fit over 3 periods, {f['t'].size} outputs):")
    for k in ("closed form", "chain, rest lengths", "chain", "tethersim", "MoorDyn"):
        print(f"  {k:>20} {f[k]:.9f} rad/s  {f[k] / w_cf - 1:+.3e} against the closed form")
    print(f"  MoorDyn against tethersim {f['MoorDyn'] / f['tethersim'] - 1:+.3e}")
    res, floor = work_precision(chain)
    print("\nWork against precision, 3 periods (error: largest lateral error of the middle "
          "bead over the amplitude, against each code's own tight run)")
    print(f"  the two tight runs differ by {floor:.2e} of the amplitude "
          "(MoorDyn's bottom end fixed, tethersim's subsatellite free along the vertical)")
    wp.print_table(res, "tol / dt")
    ratios = wp.ratios(res, DEFAULT, [k for k in res if k != DEFAULT])
    wp.print_ratios(ratios, DEFAULT)
    wp.plot(res, "Hanging tether, 40 segments, 3 lateral periods",
            Path(__file__).parent / "work_precision_hanging_chain.png",
            "lateral error of the middle bead / amplitude")


if __name__ == "__main__":
    main()
