"""A run that leaves the physical regime ends "left_physical_regime", on every path.

Without model.slack a bead link shorter than its rest length pushes, which a tether
cannot; in the Galerkin model a negative tension at O is the reel pushing the tether.
The runs below are built to compress; the threshold tests place a link just inside
and just beyond the tolerance the integration tolerances allow.
"""
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.compiled_check import compiled_verdict

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
FIG6 = ROOT / "scenarios" / "fig6_deployment.toml"
# a longitudinal amplitude of -50 m against the 14.5 m static stretch of 20 km
SQUEEZED = {"initial.amplitude": ["0 km", "-0.05 km", "0 km"], "run.duration": "100 s"}


def _end_time(message):
    return float(re.search(r"t = ([-+0-9.e]+) s", message).group(1))


@pytest.mark.parametrize("kind, method", [
    ("bead", "DOP853-compiled"), ("bead", "DOP853"), ("bead", "RODAS4-compiled-cartesian"),
    ("galerkin", "DOP853-compiled"), ("galerkin", "DOP853")])
def test_a_compressed_start_ends_left_physical_regime(kind, method):
    extra = {"model.beads": 10} if kind == "bead" else {}
    sc = tethersim.load_scenario(FIG5, SQUEEZED | {"model.kind": kind, "run.method": method}
                                 | extra)
    ds = tethersim.simulate(sc)
    msg = ds.attrs["status_message"]
    assert ds.attrs["status"] == "left_physical_regime", msg
    assert _end_time(msg) == pytest.approx(ds.attrs["end_time_s"], rel=1e-5)
    assert ds.attrs["end_time_s"] < 1.0  # at the first steps, not at the end of the run
    if kind == "bead":
        assert re.match(r"link \d+ of 10 .* compressed to strain -\d", msg)
        assert "set model.slack = true" in msg
    else:
        assert msg.startswith("tension at O -")


@pytest.mark.parametrize("method", ["DOP853-compiled", "DOP853"])
def test_a_reel_out_step_slackens_the_bead_chain_unless_slack(method):
    """The reel jumps from 0.7 to 10 m/s: the tether at O is paid out faster than it
    moves, its link shortens below rest length; with slack links the run goes on."""
    over = {"control.length_rate": "10 m/s", "run.duration": "60 s", "model.beads": 20,
            "run.method": method}
    ds = tethersim.simulate(tethersim.load_scenario(FIG6, over))
    assert ds.attrs["status"] == "left_physical_regime"
    assert "compressed to strain -" in ds.attrs["status_message"]
    slack = tethersim.simulate(tethersim.load_scenario(FIG6, over | {"model.slack": True}))
    assert slack.attrs["status"] == "completed"


def _bead_model(over=None):
    sc = tethersim.load_scenario(FIG5, {"model.beads": 6, "initial.state": "equilibrium"}
                                 | (over or {}))
    return build_model(sc, build_control(sc))


@pytest.mark.parametrize("coordinates", ["native", "cartesian"])
def test_bead_threshold_is_the_tolerance_not_zero(coordinates):
    """A link short by half the tolerance (rtol l + atol times the margin) is round-off;
    twice it is compression. Python and compiled verdicts agree on both sides."""
    model = _bead_model()
    y = model.initial_state()
    n = model.n_beads
    rest = model.chain.rest_lengths()
    tol = model.compression_tolerance(model.chain.length)
    prob = model.compiled_problem(coordinates)
    for factor, compressed in ((0.5, False), (2.0, True)):
        z = y.copy()
        z[2 * n + 2] = rest[2] - factor * tol
        assert (model.left_regime(0.0, z) is not None) == compressed
        assert (compiled_verdict(prob, z) < 0.0) == compressed
    assert "link 3 of 6" in model.left_regime(0.0, z)


def test_bead_threshold_follows_the_run_tolerances():
    tight = _bead_model({"run.rtol": 1e-10}).compression_tolerance(20e3)
    loose = _bead_model({"run.rtol": 1e-6}).compression_tolerance(20e3)
    assert loose == pytest.approx(1e4 * tight)


def test_slack_chain_never_leaves_the_regime():
    model = _bead_model({"model.slack": True})
    y = model.initial_state()
    y[2 * model.n_beads] *= 0.5
    assert model.left_regime(0.0, y) is None
    assert compiled_verdict(model.compiled_problem("native"), y) == 0.0


def test_galerkin_threshold_verdicts_agree():
    """The tension at O of a squeezed Galerkin state is negative, of a static one
    positive; the compiled verdict is the model's."""
    for amplitude, expected in ((["0 km", "-0.05 km", "0 km"], True),
                                (["0 km", "0 km", "0 km"], False)):
        sc = tethersim.load_scenario(FIG5, {"model.kind": "galerkin",
                                            "initial.amplitude": amplitude})
        model = build_model(sc, build_control(sc))
        y = model.initial_state()
        assert (model.left_regime(0.0, y) is not None) == expected
        assert (compiled_verdict(model.compiled_problem(), y) < 0.0) == expected


def test_a_run_far_beyond_physical_size_still_diverges():
    model = _bead_model()
    y = model.initial_state()
    y[2 * model.n_beads] = -1e9  # a link 1e6 km long
    assert model.diverged(y)
    assert compiled_verdict(model.compiled_problem("native"), y) > 0.0


def test_the_cli_reports_the_status(tmp_path):
    out = tmp_path / "out.nc"
    run = subprocess.run(
        [sys.executable, "-m", "tethersim", "run", str(FIG5), "-o", str(out), "-q",
         "--set", "model.beads=10", "--set", 'initial.amplitude=["0 km", "-0.05 km", "0 km"]',
         "--set", 'run.duration="100 s"'],
        capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "left_physical_regime" in run.stdout and "set model.slack = true" in run.stdout
    ds = tethersim.read_netcdf(out)  # what was computed up to there is kept
    assert ds.attrs["status"] == "left_physical_regime" and np.isfinite(ds["tension0"]).all()
