"""A law of one's own named by import path from a scenario file (control/declared.py).

1. docs/examples/rupp_newtons.py is Rupp's tension law written in newtons from
   docs/control.md (3 Omega^2 (m l + rho l^2 / 2) + k1 m Omega^2 (l - l_f) +
   k2 m Omega l'), declared in the short form and named by the scenario next to
   it, rupp_newtons.toml. tethersim's "rupp" evaluates the same law in units of
   m Omega^2 L. The two tensions differ by round-off (~1e-16 relative), so runs at
   the same rtol take the same steps and differ by round-off grown along the run:
   we require 1e-9 of each observable's size (a tenth of rtol), or, where the
   round-off flips a step decision, twice the run's own integration error against a
   tight run (conftest.runs_agree): a term in the wrong unit would show. Run through the CLI
   on the bead model's compiled path and through the API on the Galerkin model's.
2. The result records the law: its import path, its parameters in SI, the SHA-256
   of its file, and the scenario text that ran (which names the same law again).
3. Bad import paths and declarations are refused with one line (exit 2 on the CLI).
4. tests/data/law_files/failing_laws.py: laws that fail at fail_time = 60 s by an
   exception, a nan or a list (Python form, SciPy path) and by a nan or an
   exception in numba (compiled paths of both models). The run ends
   "control_failed" naming the law and a time within the failing step (after
   fail_time, before the next output), the samples up to then kept; the result
   is written and reads back.
"""
import hashlib
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tethersim import simulate
from tethersim.control import build_control, law_entry
from tethersim.control.declared import scenario_folder
from tethersim.control.provenance import law_provenance
from tethersim.results import read_netcdf, write_netcdf
from tethersim.scenario import ScenarioError, load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "examples" / "rupp_newtons.toml"
LAW_FILE = EXAMPLE.with_suffix(".py")
REEL = ROOT / "tests" / "data" / "law_files" / "reel.toml"
RTOL = 1e-8
OBSERVABLES = ("length", "length_rate", "theta", "phi", "u_mid", "w_mid", "v_end", "tension0")
GALERKIN = {"model.kind": "galerkin", "model.lateral_modes": 2, "model.longitudinal_modes": 2}


def tethersim_cli(*args):
    return subprocess.run([sys.executable, "-m", "tethersim", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def builtin_rupp(**overrides):
    """The example's scenario under tethersim's own "rupp" (no bias: it is 0 N)."""
    data = tomllib.loads(EXAMPLE.read_text())
    data["control"].pop("parameters")
    data["control"]["law"] = "rupp"
    if "model.kind" in overrides:  # another model: the file's [model] keys are the bead's
        data["model"] = {}
    for key, value in overrides.items():
        section, name = key.split(".")
        data[section][name] = value
    return scenario_from_dict(data)


def assert_same_run(user, ref, tight, runs_agree, method="DOP853-compiled-vectors"):
    assert user.attrs["status"] == ref.attrs["status"] == "completed"
    assert user.attrs["integration_method"] == ref.attrs["integration_method"] == method
    assert ref.length.values[-1] < ref.length.values[0] - 30.0  # the law reels in
    runs_agree(user, ref, tight, OBSERVABLES, RTOL)


def tight_rupp(**overrides):
    """builtin_rupp at 1e-3 of the tolerances: the reference run's own error."""
    return simulate(builtin_rupp(**overrides, **{"run.rtol": RTOL * 1e-3,
                                                  "run.atol": RTOL * 1e-6}))


# -- 1, 2. the example: CLI (bead) and API (Galerkin), against the built-in law -----
def test_cli_runs_the_example_as_builtin_rupp(tmp_path, runs_agree):
    out = tmp_path / "rupp_newtons.nc"
    res = tethersim_cli("run", EXAMPLE, "-o", out, "-q")
    assert res.returncode == 0, res.stderr
    user = read_netcdf(out)
    assert_same_run(user, simulate(builtin_rupp()), tight_rupp(), runs_agree)
    # provenance: the law, its file, its numbers in SI, the text that ran
    assert user.attrs["control_law"] == user.attrs["control_law_import"] == \
        "rupp_newtons:RuppNewtons"
    assert user.attrs["control_law_file"] == str(LAW_FILE)
    assert user.attrs["control_law_sha256"] == hashlib.sha256(LAW_FILE.read_bytes()).hexdigest()
    params = json.loads(user.attrs["control_law_parameters"])
    assert params == {"final_length": {"value": 500.0, "unit": "m"},
                      "bias": {"value": 0.0, "unit": "N"},
                      "gains": {"value": [1.0, 2.0], "unit": "1"}}
    with scenario_folder(EXAMPLE.parent):
        again = scenario_from_dict(tomllib.loads(user.attrs["scenario"]))
    assert again.control == load_scenario(EXAMPLE).control


def test_api_runs_the_example_on_the_galerkin_model_as_builtin_rupp(runs_agree):
    user = simulate(load_scenario(EXAMPLE, GALERKIN))
    ref = simulate(builtin_rupp(**GALERKIN))
    assert user.attrs["model_kind"] == "galerkin"
    assert_same_run(user, ref, tight_rupp(**GALERKIN), runs_agree, "DOP853-compiled")


def test_parameters_in_any_unit_reach_the_law_in_si():
    sc = load_scenario(EXAMPLE, {"control.parameters.bias": "0.2 kN",
                                 "control.final_length": "0.4 km"})
    law = build_control(sc)
    assert (law.bias, law.final_length, law.k1, law.k2) == (200.0, 400.0, 1.0, 2.0)
    params = json.loads(law_provenance(sc)["control_law_parameters"])
    assert params["bias"] == {"value": 200.0, "unit": "N"}
    # the flat form (the law's own key directly in [control]) reads the same
    flat = load_scenario(EXAMPLE, {"control.parameters": None, "control.bias": "0.2 kN",
                                   "control.final_length": "0.4 km"})
    assert build_control(flat).bias == 200.0


def test_a_law_entry_named_by_path_is_registered_under_its_own_name():
    sc = load_scenario(REEL, {"control.law": "failing_laws:STEADY_ENTRY"})
    law = build_control(sc)
    assert law.name == "steady_entry" and law_entry("steady_entry").law_class is type(law)
    assert law.rate == -0.5 and law.fail_time == 60.0
    # names registered from Python keep working
    assert law_entry("rupp").name == "rupp"


# -- 3. bad paths and declarations ------------------------------------------------------
@pytest.mark.parametrize("overrides,words", [
    ({"control.law": "no_such_module:Law"}, ["control.law", "no module 'no_such_module'"]),
    ({"control.law": "failing_laws:Nope"}, ["control.law", "has no 'Nope'"]),
    ({"control.law": "failing_laws:NOT_A_LAW"}, ["control.law", "is not a control law",
                                                 "float"]),
    ({"control.law": "broken_syntax:Law"}, ["control.law", "syntax error",
                                            "broken_syntax.py, line 3"]),
    ({"control.law": "failing_laws:NoMethod"}, ["control.law", "needs a method tension"]),
    ({"control.law": "failing_laws:BadUnit"}, ["control.law", "unknown unit 'blorbs'"]),
    ({"control.law": "failing_laws:BadCompiled"}, ["control.law", "does not compile"]),
    ({"control.law": "failing_laws:"}, ["control.law", "not an import path"]),
    ({"control.law": "failing_laws:BadInit"}, ["control.law", "cannot be built",
                                               "ZeroDivisionError"]),
    ({"control.parameters.speed": "1 m/s"}, ["control.parameters.speed", "unknown key",
                                             "fail_time, rate"]),
    ({"control.parameters.rate": "1 kg"}, ["control.parameters.rate", "wrong unit",
                                           "a speed"]),
    ({"control.parameters.fail_time": None}, ["needs control.parameters.fail_time"]),
    ({"control.parameters.final_length": "1 km"}, ["control.parameters.final_length",
                                                   "set control.final_length"]),
])
def test_bad_law_is_refused_in_one_line(overrides, words):
    with pytest.raises(ScenarioError) as err:
        load_scenario(REEL, overrides)
    message = str(err.value)
    assert "\n" not in message and all(w in message for w in words), message


@pytest.mark.parametrize("law,words", [("broken_syntax:Law", "syntax error"),
                                       ("no_such_module:Law", "no module")])
def test_cli_refuses_a_bad_law_with_exit_status_2(tmp_path, law, words):
    out = tmp_path / "o.nc"
    res = tethersim_cli("run", REEL, "-o", out, "-q", "--set", f'control.law="{law}"')
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr
    assert "control.law" in lines[0] and words in lines[0], lines[0]
    assert not out.exists()


# -- 4. a law that fails during the run ---------------------------------------------------
FAIL_TIME = 60.0
DT = 10.0  # reel.toml's output interval


def failure_time(message, law):
    match = re.fullmatch(rf'control law "failing_laws:{law}" (.+) at t = ([0-9.]+) s(.*)',
                         message)
    assert match, message
    return match.group(1), float(match.group(2))


@pytest.mark.parametrize("law,kind,says", [
    ("RaisesLate", "bead", "raised RuntimeError: the reel jammed"),
    ("NanLate", "bead", "returned nan"),
    ("WrongTypeLate", "bead", "returned list"),
    ("CompiledNanLate", "bead", "returned nan"),
    ("CompiledRaisesLate", "bead", "raised ValueError: the reel jammed"),
    ("CompiledNanLate", "galerkin", "returned nan"),
    ("CompiledRaisesLate", "galerkin", "raised ValueError: the reel jammed"),
])
def test_failing_law_stops_the_run_by_name_and_time(tmp_path, law, kind, says):
    overrides = {"control.law": f"failing_laws:{law}"} | (GALERKIN if kind == "galerkin" else {})
    ds = simulate(load_scenario(REEL, overrides))
    compiled = law.startswith("Compiled")
    default = "DOP853-compiled-vectors" if kind == "bead" else "DOP853-compiled"
    assert ds.attrs["integration_method"] == (default if compiled else "DOP853")
    assert ds.attrs["status"] == "control_failed"
    what, t = failure_time(ds.attrs["status_message"], law)
    assert what.startswith(says), what
    # within the step that crossed fail_time (the time is printed to 6 digits)
    assert FAIL_TIME * (1 - 1e-6) <= t < FAIL_TIME + DT
    time = ds.time.values
    assert FAIL_TIME - DT <= time[-1] <= FAIL_TIME  # every sample before it is kept
    assert np.all(np.isfinite(ds.length.values))
    assert ds.length.values[-1] < ds.length.values[0] - 20.0  # it reeled in until then
    back = read_netcdf(write_netcdf(ds, tmp_path / "failed.nc"))
    assert back.attrs["status"] == "control_failed" and back.sizes["time"] == time.size


def test_cli_reports_a_failing_python_law(tmp_path):
    out = tmp_path / "o.nc"
    res = tethersim_cli("run", REEL, "-o", out, "-q")  # reel.toml: NanLate, Python only
    assert res.returncode == 1
    assert "no compiled form" in res.stdout and "SciPy's DOP853" in res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr
    assert 'control law "failing_laws:NanLate" returned nan at t = 6' in lines[0], lines[0]
    assert read_netcdf(out).attrs["status"] == "control_failed"


def test_a_python_only_law_on_a_compiled_method_is_refused_in_one_line():
    sc = load_scenario(REEL, {"control.law": "failing_laws:Steady",
                              "run.method": "DOP853-compiled"})
    with pytest.raises(ScenarioError, match=r"^run.method: .*no compiled form.*DOP853'$"):
        simulate(sc)


def test_user_lyapunov_reading_theta_rate_runs_bitwise_as_the_builtin():
    """benchmarks/user_lyapunov.py evaluates TensionLaw's expressions in the same order
    and reads t, l, l', theta': the bead kernels measure theta' for it by the function
    the built-in laws use, so the two compiled runs are the same to the last bit."""
    fig7 = ROOT / "scenarios" / "fig7_retrieval.toml"
    short = {"model.beads": 8, "run.duration": "0.03 orbit"}
    with scenario_folder(ROOT / "benchmarks"):
        user = simulate(load_scenario(fig7, short | {"control.law":
                                                     "user_lyapunov:UserLyapunov"}))
    ref = simulate(load_scenario(fig7, short))
    assert user.attrs["integration_method"] == ref.attrs["integration_method"] == \
        "DOP853-compiled-vectors"
    for name in OBSERVABLES:
        assert np.array_equal(user[name].values, ref[name].values), name


def test_a_law_whose_two_forms_disagree_stops_the_run():
    ds = simulate(load_scenario(REEL, {"control.law": "failing_laws:Inconsistent"}))
    assert ds.attrs["status"] == "control_failed"
    assert ds.attrs["status_message"] == (
        'control law "failing_laws:Inconsistent": its compiled form does not compute what '
        "its Python form does (checked before integrating); make them agree, or leave the "
        "compiled form out")


def test_docs_show_the_example_that_runs():
    assert LAW_FILE.read_text() in (ROOT / "docs" / "control.md").read_text()


def test_resumed_run_whose_law_fails_exits_1(tmp_path):
    """`tethersim resume` ends as `tethersim run` does when the law fails after the
    checkpoint: the result written, one line on stderr, exit status 1."""
    from tethersim import checkpoint as ckpt
    from tethersim.integrate import interrupt
    sc = load_scenario(REEL, {"run.checkpoint_every": "10 s"})
    out = tmp_path / "o.nc"
    saved = ckpt.default_path(out)

    def progress(t, duration):
        if saved.exists() and t < FAIL_TIME:
            interrupt._requested = True  # what Ctrl-C does: stop, keep the checkpoint

    stopped = simulate(sc, progress, output=out)
    assert stopped.attrs["status"] == "interrupted" and saved.exists()
    stopped.close()
    res = tethersim_cli("resume", saved, "-q")
    assert res.returncode == 1, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'control law "failing_laws:NanLate" returned nan' in lines[0]
    assert read_netcdf(out).attrs["status"] == "control_failed"
