"""The validation page (docs/validation.md): every verification in one table, each
number measured by a quick run here.

Each row says what is compared with what, the number measured, the bound the test
suite holds it to, and the test (or script) that holds it. The runs are small versions
of the tests' cases (seconds each); the tests hold the bounds, this page shows the
numbers.

    python scripts/validation_table.py            # run the checks, write the page
    python scripts/validation_table.py --check    # exit 1 if the page is out of date
    python scripts/validation_table.py --only ID  # run one check, print its row
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "validation.md"
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
FIG7 = ROOT / "scenarios" / "fig7_retrieval.toml"


@dataclass(frozen=True)
class Check:
    id: str
    what: str          # the quantity of the model
    against: str       # what it is compared with (a closed form, an invariant, ...)
    bound: str         # the bound the holder asserts
    holder: str        # the test or script that holds it (a path from the repository)
    measure: Callable[[], str] | None  # the number measured here; None: a row to fill


CHECKS: list[Check] = []


def check(id, what, against, bound, holder):
    def register(measure):
        CHECKS.append(Check(id, what, against, bound, holder, measure))
        return measure
    return register


def _g(x: float) -> str:
    return f"{x:.3g}"


def _run(path=FIG5, **overrides):
    import tethersim
    return tethersim.simulate(tethersim.load_scenario(path, overrides=overrides))


def _fig5(**overrides):
    return _run(FIG5, **({"model.beads": 10, "run.duration": "0.1 orbit",
                          "run.output_interval": "10 s"} | overrides))


def _galerkin(**overrides):
    return _fig5(**({"model.kind": "galerkin", "model.beads": None} | overrides))


def _crossing_frequency(t, x):
    """Angular frequency from the mean spacing of the zero crossings of x(t)."""
    i = np.nonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return math.pi / np.mean(np.diff(tc))


# -- closed forms ----------------------------------------------------------------------
@check("libration", "bead chain, 20 km, small libration: in-plane and out-of-plane "
       "frequencies", "rigid-tether closed forms sqrt(3) Omega and 2 Omega",
       "5e-3 relative", "tests/physics/test_bead_closed_forms.py")
def _libration():
    out = []
    for key, exact in (("initial.theta", math.sqrt(3.0)), ("initial.phi", 2.0)):
        ds = _fig5(**{"initial.amplitude": ["0 m", "0 m", "0 m"], "initial.state": "paper",
                      key: "0.5 deg", "run.duration": "2 orbit", "run.output_interval": "20 s"})
        angle = ds["theta" if key.endswith("theta") else "phi"].values
        omega = 2 * math.pi / float(ds["time"][-1] / ds["orbits"][-1])
        ratio = _crossing_frequency(ds["time"].values, angle - angle.mean()) / omega
        out.append(f"{ratio / exact - 1:+.2e}")
    return f"in plane {out[0]}, out of plane {out[1]} (relative)"


@check("static_stretch", "bead chain's exact equilibrium: stretch of the subsatellite "
       "v(l)", "Eq. (10)'s continuous static stretch v_s(l, l); observed order in N",
       "order 2 +- 0.3", "tests/physics/test_bead_closed_forms.py")
def _static_stretch():
    from tethersim.models.bead.chain import BeadChain
    from tethersim.models.bead.initial import equilibrium_state
    from tethersim.models.bead.model import BeadModel
    from tethersim.system import System, static_stretch
    system, length = System(), 20e3
    exact = float(static_stretch(system, length, length))
    err = []
    for n in (10, 20, 40, 80):
        chain = BeadChain.uniform(length, n, system.subsatellite_mass, system.tether_density)
        y = equilibrium_state(system, chain)
        err.append(BeadModel(system, chain, y).observables(0.0, y)["v_end"] - exact)
    order = np.log2(np.abs(np.array(err[:-1]) / np.array(err[1:])))
    return (f"v_s = {exact:.4f} m; error at 80 beads {_g(abs(err[-1]))} m; orders "
            + ", ".join(f"{p:.2f}" for p in order))


@check("rate_law_length", "length under a constant reel rate (program law), with bead "
       "removals", "l0 + c t, less the recorded length step of each removal",
       "10 rtol l0", "tests/unit/test_table_law.py")
def _rate_law_length():
    ds = _run(FIG7, **{"model.beads": 8, "control.law": "program", "control.gains": None,
                       "control.ramp_time": None, "control.length_rate": "-5 m/s",
                       "control.final_length": "10 km", "initial.length_rate": "-5 m/s",
                       "initial.amplitude": ["0 m", "0 m", "0 m"],
                       "run.duration": "1500 s", "run.output_interval": "10 s",
                       "run.stop_at_final_length": False})
    t, length = ds["time"].values, ds["length"].values
    removal = ds["event_kind"].values == "bead_removal"
    steps = np.zeros_like(t)
    for te, dl in zip(ds["event_time"].values[removal], ds["event_delta_length"].values[removal]):
        steps += np.where(t >= te, dl, 0.0)
    error = np.max(np.abs(length - (20e3 - 5.0 * t + steps)))
    return f"{_g(error)} m over {t[-1]:.0f} s ({int(removal.sum())} removals)"


# -- conserved quantities --------------------------------------------------------------
@check("jacobi_bead", "bead chain at constant length (Fig. 5, 10 beads, 1 orbit): Jacobi "
       "integral", "its value at t = 0 (conserved in the rotating frame)",
       "1e-9 relative at rtol 1e-12, falling with rtol", "tests/physics/test_bead_jacobi.py")
def _jacobi_bead():
    out = []
    for rtol in (1e-8, 1e-10):
        jac = _fig5(**{"run.duration": "1 orbit", "run.rtol": rtol})["jacobi"].values
        out.append(f"rtol {rtol:.0e}: {_g(np.max(np.abs(jac - jac[0])) / abs(jac[0]))}")
    return "relative drift " + ", ".join(out)


@check("jacobi_galerkin", "nonlinear Galerkin (3, 3) at constant length (Fig. 5, 1 orbit): "
       "Jacobi integral", "its value at t = 0", "falls with rtol",
       "tests/physics/test_galerkin_jacobi.py")
def _jacobi_galerkin():
    out = []
    for rtol in (1e-8, 1e-10):
        jac = _galerkin(**{"run.duration": "1 orbit", "run.rtol": rtol})["jacobi"].values
        out.append(f"rtol {rtol:.0e}: {_g(np.max(np.abs(jac - jac[0])) / abs(jac[0]))}")
    return "relative drift " + ", ".join(out)


@check("galerkin_rest", "Galerkin (3, 3) started in its static state (0.1 orbit)",
       "rest: every modal coordinate stays 0, the tension at O the closed form",
       "the integration tolerance", "tests/physics/test_galerkin_equilibrium.py")
def _galerkin_rest():
    from tethersim.system import System, static_tension
    ds = _galerkin(**{"initial.state": "equilibrium"})
    lateral = max(float(np.max(np.abs(ds[v]))) for v in ("u_mid", "w_mid"))
    t0 = float(static_tension(System(), 0.0, 20e3))
    dt = float(np.max(np.abs(ds["tension0"] - t0))) / t0
    return f"max lateral {_g(lateral)} m; tension at O {_g(dt)} relative"


# -- independent formulations ----------------------------------------------------------
@check("cartesian", "bead chain in link coordinates (Eqs. 15-16), 6 beads, 20 km, 0.05 orbit",
       "an independent Cartesian chain written in the test (Hill's equations, springs)",
       "1e-7 of l", "tests/physics/test_bead_cartesian.py")
def _cartesian():
    sys.path.insert(0, str(ROOT / "tests" / "physics"))
    import test_bead_cartesian as tc
    from tethersim.system import System
    system = System()
    err, _ = tc.run_both(system, _bead_atol, 20e3, 6, (100.0, 1.0, 100.0), False,
                         0.05 * system.orbit_period, samples=41)
    return f"max position difference {_g(err)} of l"


def _bead_atol(n_beads, link_length, omega, rtol):
    """tests/conftest.py's bead_atol: rtol times each component's natural scale."""
    h = link_length
    return rtol * np.concatenate([np.ones(2 * n_beads), np.full(n_beads, h),
                                  np.full(2 * n_beads, omega), np.full(n_beads, omega * h), [h]])


def _method_difference(method, reference, **overrides):
    a = _fig5(**overrides | {"run.method": method, "run.rtol": 1e-10})
    b = _fig5(**overrides | {"run.method": reference, "run.rtol": 1e-10})
    return max(float(np.max(np.abs(a[v] - b[v]))) for v in ("u_mid", "w_mid", "v_end"))


def _against_link_coordinates(method):
    """The measure of a bead path against the link-coordinate chain on compiled DOP853."""
    d = _method_difference(method, "DOP853-compiled")
    return f"max |difference| of u(l/2), w(l/2), v(l): {_g(d)} m (rtol 1e-10)"


@check("compiled_cartesian", "bead chain integrated in Cartesian positions "
       "(DOP853-compiled-cartesian), Fig. 5, 10 beads, 0.1 orbit",
       "the link-coordinate chain on the compiled DOP853", "the integration tolerance",
       "tests/physics/test_fast_integrator.py")
def _compiled_cartesian():
    return _against_link_coordinates("DOP853-compiled-cartesian")


@check("link_vectors", "bead chain integrated in link vectors (DOP853-compiled-vectors, the "
       "default of a reeled, damped or forced chain), Fig. 5, 10 beads, 0.1 orbit",
       "the link-coordinate chain on the compiled DOP853", "the integration tolerance",
       "tests/physics/test_link_vectors.py")
def _link_vectors():
    return _against_link_coordinates("DOP853-compiled-vectors")


@check("inertial_rkn12", "bead chain on inertial axes by RKN12 (RKN12-compiled, the default "
       "at a fixed reel), Fig. 5, 10 beads, 0.1 orbit",
       "the link-coordinate chain on the compiled DOP853 (the turning frame's equations)",
       "the integration tolerance", "tests/physics/test_inertial_form.py")
def _inertial_rkn12():
    return _against_link_coordinates("RKN12-compiled")


@check("inertial_rkn4", "bead chain on inertial axes by RKN4 (RKN4-compiled, the default "
       "at a fixed reel from rtol 1e-3 up), Fig. 5, 10 beads, 0.1 orbit",
       "the link-coordinate chain on the compiled DOP853 (the turning frame's equations)",
       "the integration tolerance", "tests/physics/test_inertial_form.py")
def _inertial_rkn4():
    return _against_link_coordinates("RKN4-compiled")


@check("compiled_scipy", "compiled DOP853 (numba), Fig. 5, 10 beads, 0.1 orbit",
       "scipy's DOP853 on the Python right-hand side", "the integration tolerance",
       "tests/physics/test_fast_integrator.py")
def _compiled_scipy():
    d = _method_difference("DOP853-compiled", "DOP853")
    return f"max |difference| {_g(d)} m (rtol 1e-10)"


@check("rodas", "implicit RODAS4 (Cartesian chain), Fig. 5, 10 beads, 0.1 orbit",
       "the explicit DOP853", "converges with the tolerance (order 4)",
       "tests/physics/test_rodas.py")
def _rodas():
    d = _method_difference("RODAS4-compiled-cartesian", "DOP853-compiled")
    return f"max |difference| {_g(d)} m (rtol 1e-10)"


# -- convergence -----------------------------------------------------------------------
@check("bead_convergence", "bead chain, Fig. 5, 0.1 orbit: u(l/2) from N to 2N beads",
       "itself at doubled N: observed order", "order 2 (the string's modes: 1.9 to 2.4)",
       "tests/physics/test_bead_string_modes.py; docs/tutorials/04_bead_vs_galerkin.py")
def _bead_convergence():
    u = {n: _fig5(**{"model.beads": n})["u_mid"].values for n in (10, 20, 40, 80)}
    d = [np.max(np.abs(u[a] - u[2 * a])) for a in (10, 20, 40)]
    return "orders " + ", ".join(f"{np.log2(d[i] / d[i + 1]):.2f}" for i in range(2)) + \
        f" (differences {', '.join(_g(x) for x in d)} m)"


@check("galerkin_modes", "nonlinear Galerkin, Fig. 5, 0.1 orbit: u(l/2) at (n, n) modes",
       "the 80-bead chain", "shrinks as modes are added; below 5 % of the amplitude at "
       "(3, 3) (40 beads)",
       "tests/physics/test_galerkin_vs_bead.py; docs/tutorials/04_bead_vs_galerkin.py")
def _galerkin_modes():
    bead = _fig5(**{"model.beads": 80})["u_mid"].values
    out = []
    for n in (1, 3, 5):
        u = _galerkin(**{"model.lateral_modes": n, "model.longitudinal_modes": n})["u_mid"]
        out.append(f"({n}, {n}): {float(np.max(np.abs(u.values - bead))):.3g} m")
    return "max |difference| " + ", ".join(out) + " (amplitude 100 m)"


# -- against other codes ---------------------------------------------------------------
@check("cable_code", "hanging 20 km tether, 40 beads, 1 m first lateral mode: its "
       "fitted first lateral frequency", "MoorDyn 2 on the same chain from the same state "
       "(`pip install \".[peers]\"`), and the hanging string's closed form (J0, Y0)",
       "0.3 % against MoorDyn", "tests/physics/test_moordyn_chain.py; "
       "benchmarks/hanging_chain.py")
def _cable_code():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import hanging_chain as hc
    try:
        import moordyn  # noqa: F401
        peer = True
    except ImportError:
        peer = False
    f = hc.frequencies(hc.tethersim_chain(beads=40, amplitude="1 m"), periods=3,
                       outputs_per_period=100, with_moordyn=peer)
    text = f"against the closed form {_g(f['tethersim'] / f['closed form'] - 1)}"
    if peer:
        text += f", against MoorDyn {_g(f['tethersim'] / f['MoorDyn'] - 1)}"
    else:
        text += " (MoorDyn not installed: its row needs the peers extra)"
    return text


# verifications whose cases are too long for a quick run here: each test prints and
# asserts its own numbers (its docstring derives the bounds)
HELD_BY_TESTS = [
    ("bead chain's small vibrations (linearised)", "the continuous string's modes, by "
     "shooting; second-order convergence in N", "tests/physics/test_bead_string_modes.py"),
    ("Galerkin frequencies (linearised)", "libration closed forms, the string's and the "
     "bar's modes (Rayleigh-Ritz: decreasing with modes)",
     "tests/physics/test_galerkin_frequencies.py"),
    ("Galerkin kinematics", "an independent Cartesian computation",
     "tests/physics/test_galerkin_kinematics.py"),
    ("tension at O, Eq. (8a)", "EA eps(0) (the gap closes as longitudinal modes are added)",
     "tests/physics/test_galerkin_tension.py"),
    ("Fig. 8 retrieval, bead and Galerkin", "the rigid tether, an independent model",
     "tests/physics/test_simplified_retrieval_rigid.py"),
    ("slow retrievals of a short tether; anchor and variable mass", "the massive dumbbell; "
     "each other", "tests/physics/test_bead_vs_dumbbell.py"),
    ("the Lyapunov law's proof (decrease of W)", "simulated retrievals of the dumbbell",
     "tests/physics/test_control_lyapunov.py"),
    ("exponential and LQR laws", "the published behaviour on the dumbbell",
     "tests/physics/test_published_laws.py"),
    ("Kelvin-Voigt damping", "closed-form decay rates", "tests/physics/test_damping.py"),
    ("elliptic orbit", "what the Keplerian frame was not written from",
     "tests/physics/test_elliptic_orbit.py"),
    ("exact gravity, J2, drag, electrodynamic force", "the hanging tether's tension ODE, "
     "closed forms of the tilted tether, the continuum's static equilibrium",
     "tests/physics/test_orbit_forces.py"),
    ("variable-mass chain under a tension law", "its measured stability bounds "
     "(docs/bead_model.md, section 9)", "tests/physics/test_variable_mass_stability.py"),
    ("the Fig. 7 reference right-hand side of benchmarks/", "the bead model's",
     "tests/physics/test_reference_retrieval.py"),
]


def rows(only: str | None = None):
    """(check, measured text) of every check (or of the one named `only`)."""
    for c in CHECKS:
        if only is None or c.id == only:
            yield c, (c.measure() if c.measure else "pending: the benchmark is being added")


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def render() -> str:
    lines = [
        "# Validation",
        "",
        "<!-- generated by scripts/validation_table.py from quick runs; do not edit -->",
        "",
        "Every verification of tethersim in one table: what is compared with what, the "
        "number measured on a quick run of the case (made by "
        "`python scripts/validation_table.py`), the bound the test suite holds it to and "
        "the test that holds it. The tests' own cases are often longer or finer; their "
        "docstrings say why each bound is what it is. The reproduction of the paper's "
        "figures is [its own report](reproduction.md); what bad input and faults do is "
        "in [reliability](reliability.md).",
        "",
        "| check | compared | with | measured | bound | held by |",
        "|---|---|---|---|---|---|",
    ]
    for c, measured in rows():
        held = "; ".join(f"`{h.strip()}`" for h in c.holder.split(";"))
        lines.append(f"| {c.id} | {_cell(c.what)} | {_cell(c.against)} | {_cell(measured)} "
                     f"| {_cell(c.bound)} | {held} |")
    lines += ["", "## Held by the tests alone", "",
              "Longer cases: each test prints and asserts its own numbers.", "",
              "| compared | with | held by |", "|---|---|---|"]
    lines += [f"| {_cell(a)} | {_cell(b)} | `{h}` |" for a, b, h in HELD_BY_TESTS]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    if "--only" in argv:
        name = argv[argv.index("--only") + 1]
        found = list(rows(name))
        if not found:
            print(f"--only: no check {name!r} (known: {', '.join(c.id for c in CHECKS)})",
                  file=sys.stderr)
            return 2
        for c, measured in found:
            print(f"{c.id}: {measured}")
        return 0
    text = render()
    if "--check" in argv:
        if not PAGE.is_file() or PAGE.read_text() != text:
            print(f"{PAGE} is out of date: run python scripts/validation_table.py",
                  file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text)
    print(f"written {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
