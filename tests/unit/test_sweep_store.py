"""A sweep's output folder: restarts trust only intact runs, another sweep is not mixed in,
what a killed sweep leaves is found, a second sweep at the same time is refused."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from tethersim import read_netcdf
from tethersim.cli import app
from tethersim.sweep import TIMING, SweepError, load_sweep, run_sweep
from tethersim.sweep.store import locked, recorded

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
TINY = f'''
scenario = "{FIG5}"
[set]
"model.beads" = 4
"run.duration" = "0.01 orbit"
"run.output_interval" = "2 s"
[grid]
"initial.theta" = ["0 deg", "1 deg", "2 deg"]
'''


def write(tmp_path, text, name="sw.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def files(folder: Path) -> dict:
    """Every file under `folder` (the lock file aside) -> (size, mtime)."""
    return {str(f.relative_to(folder)): (f.stat().st_size, f.stat().st_mtime_ns)
            for f in sorted(folder.rglob("*")) if f.is_file() and f.name != ".sweep.lock"}


def deterministic(table):
    return table.drop(columns=TIMING + ["redone"]).reset_index(drop=True)


class Seen:
    """What run_sweep reports: on_start, each run redone, the notes."""

    def __init__(self):
        self.start, self.runs, self.notes = None, [], []

    def kw(self):
        return dict(on_start=lambda k, n: setattr(self, "start", (k, n)),
                    on_row=lambda row, k, n: self.runs.append(row["run"]),
                    on_note=self.notes.append)


@pytest.fixture
def done(tmp_path):
    """A finished three-run sweep: (sweep file, out, its summary.csv)."""
    p = write(tmp_path, TINY)
    out = tmp_path / "out"
    table = run_sweep(load_sweep(p), out, workers=0)
    assert list(table["status"]) == ["completed"] * 3
    return p, out, pd.read_csv(out / "summary.csv")


def restart(p, out, **kw):
    seen = Seen()
    table = run_sweep(load_sweep(p), out, workers=0, **seen.kw(), **kw)
    return table, seen


# -- 1. a restart trusts only a complete, valid run --------------------------------------
@pytest.mark.parametrize("damage", ["truncated", "emptied", "flipped byte", "other run's file",
                                    "removed"])
def test_a_damaged_result_is_redone_and_the_summary_says_so(done, damage):
    p, out, first = done
    nc = out / "runs" / "run-0001.nc"
    reference = read_netcdf(nc)
    if damage == "truncated":
        os.truncate(nc, nc.stat().st_size // 2)
    elif damage == "emptied":
        os.truncate(nc, 0)
    elif damage == "flipped byte":  # same size: only the checksum can tell
        data = bytearray(nc.read_bytes())
        data[len(data) // 2] ^= 0xFF
        nc.write_bytes(bytes(data))
    elif damage == "other run's file":
        shutil.copyfile(out / "runs" / "run-0000.nc", nc)
    else:
        nc.unlink()
    untouched = {k: v for k, v in files(out).items() if "run-0001" not in k and "summary" not in k}
    table, seen = restart(p, out)
    assert seen.start == (2, 3) and seen.runs == ["run-0001"]
    assert list(table["status"]) == ["completed"] * 3
    assert table["redone"][1].startswith("its result file"), table["redone"][1]
    assert list(table["redone"][[0, 2]]) == ["", ""]
    assert any("run-0001 is redone" in n for n in seen.notes), seen.notes
    # the redone result is whole, of its own scenario, and the same as the first time
    again = read_netcdf(nc)
    assert again.attrs["scenario"] == (out / "runs" / "run-0001.toml").read_text()
    np.testing.assert_array_equal(again["u_mid"].values, reference["u_mid"].values)
    assert recorded(out, load_sweep(p).runs[1]).row is not None
    csv = pd.read_csv(out / "summary.csv")
    assert csv["redone"][1].startswith("its result file")
    pd.testing.assert_frame_equal(deterministic(csv), deterministic(first))
    # the other runs were not touched, and a third start finds everything done
    assert {k: v for k, v in files(out).items() if k in untouched} == untouched
    _, seen = restart(p, out)
    assert seen.start == (3, 3) and seen.runs == []


@pytest.mark.parametrize("damage", ["truncated", "not json", "edited row", "edited digest",
                                    "empty", "no result record"])
def test_a_damaged_marker_is_redone(done, damage):
    p, out, _ = done
    marker = out / "runs" / "run-0002.done.json"
    text = marker.read_text()
    if damage == "truncated":
        marker.write_text(text[: len(text) // 2])
    elif damage == "not json":
        marker.write_bytes(b"\xff\x00garbage")
    elif damage == "edited row":  # parses, but its own checksum no longer matches
        data = json.loads(text)
        data["row"]["u_mid_amplitude_m"] = 0.0
        marker.write_text(json.dumps(data))
    elif damage == "edited digest":
        data = json.loads(text)
        data["digest"] = "0" * 64
        marker.write_text(json.dumps(data))
    elif damage == "empty":
        marker.write_text("")
    else:
        data = json.loads(text)
        del data["result"]
        marker.write_text(json.dumps(data))
    table, seen = restart(p, out)
    assert seen.start == (2, 3) and seen.runs == ["run-0002"]
    assert table["redone"][2] == "its done-marker is damaged"
    assert read_netcdf(out / "runs" / "run-0002.nc").attrs["status"] == "completed"
    marker_again = json.loads(marker.read_text())
    assert marker_again["row"]["status"] == "completed" and marker_again["format"] == 2


def test_a_marker_whose_result_holds_another_scenario_is_redone(done):
    p, out, _ = done
    # a marker written by hand for run-0001's scenario beside run-0000's file, checksums right
    from tethersim.sweep.store import _write_marker, describe_result
    runs = load_sweep(p).runs
    shutil.copyfile(out / "runs" / "run-0000.nc", out / "runs" / "run-0001.nc")
    row = json.loads((out / "runs" / "run-0001.done.json").read_text())["row"]
    _write_marker(out / "runs" / "run-0001.done.json", runs[1], row,
                  describe_result(out / "runs" / "run-0001.nc"))
    table, seen = restart(p, out)
    assert seen.runs == ["run-0001"]
    assert table["redone"][1] == "its result file holds another scenario"


def test_a_folder_from_before_checksummed_markers_is_taken_over(done):
    """Markers of the earlier format ({digest, row}) still count once the file checks out."""
    p, out, _ = done
    (out / "sweep.json").unlink()
    for f in (out / "runs").glob("*.done.json"):
        old = json.loads(f.read_text())
        f.write_text(json.dumps({"digest": old["digest"], "row": old["row"]}))
    os.truncate(out / "runs" / "run-0000.nc", 1000)
    table, seen = restart(p, out)
    assert seen.start == (2, 3) and seen.runs == ["run-0000"]
    assert table["redone"][0].startswith("its result file does not open as netCDF")
    assert (out / "sweep.json").is_file()
    for f in (out / "runs").glob("*.done.json"):  # upgraded: a restart now checks checksums
        assert json.loads(f.read_text())["format"] == 2


# -- 2. a different sweep into the same --out ----------------------------------------------
def cli(*args):
    return CliRunner().invoke(app, ["sweep", *map(str, args), "-q", "-w", "0"])


@pytest.mark.parametrize("change", ["another file", "edited file", "another --set", "foreign"])
def test_a_different_sweep_into_the_same_out_is_refused(done, tmp_path, change):
    p, out, _ = done
    args = []
    if change == "another file":
        p = write(tmp_path, TINY.replace('"2 deg"', '"3 deg"'), "other.toml")
        words = ["holds another sweep", "sw from", "--force"]
    elif change == "edited file":
        p.write_text(TINY.replace('"2 deg"', '"3 deg"'))
        words = ["earlier version of this sweep", "--force"]
    elif change == "another --set":
        args = ["--set", 'run.output_interval="1 s"']
        words = ["earlier version of this sweep", "--force"]
    else:
        (out / "sweep.json").unlink()
        (out / "sweep.toml").write_text("something else\n")
        words = ["not empty", "no record of this sweep", "--force"]
    before = files(out)
    res = cli(p, "--out", out, *args)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and f"--out {out}" in lines[0], res.output
    for w in words:
        assert w in lines[0], lines[0]
    assert files(out) == before, "a refused sweep writes nothing"
    with pytest.raises(SweepError):
        run_sweep(load_sweep(p, {"run.output_interval": "1 s"} if args else None), out,
                  workers=0, other_sweep="refuse")
    assert files(out) == before


def test_a_non_empty_folder_of_other_files_is_refused(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    res = cli(write(tmp_path, TINY), "--out", out)
    assert res.exit_code == 2 and "not empty" in res.output
    assert sorted(os.listdir(out)) == ["notes.txt"]


def force(p, out, overrides=None):
    """The command with --force."""
    sets = [a for k, v in (overrides or {}).items() for a in ("--set", f"{k}={v!r}")]
    res = cli(p, "--out", out, "--force", *sets)
    assert res.exit_code == 0, res.output


def test_force_keeps_the_runs_that_match_and_moves_the_rest_aside(done):
    p, out, _ = done
    before = files(out)
    # the edited sweep: run-0002 changes, run-0003 is new; run-0000 and run-0001 stay
    p.write_text(TINY.replace('"2 deg"]', '"2.5 deg", "3 deg"]'))
    force(p, out)
    after = files(out)
    for run in ("run-0000", "run-0001"):
        for ext in (".nc", ".done.json", ".toml"):
            assert after[f"runs/{run}{ext}"] == before[f"runs/{run}{ext}"], f"{run}{ext} redone"
    aside = [d for d in (out / "superseded").iterdir()]
    assert len(aside) == 1
    old = aside[0]
    # nothing lost: the old run-0002, the old sweep file, summary and identity are kept
    for name in ("runs/run-0002.nc", "runs/run-0002.done.json", "runs/run-0002.toml",
                 "sweep.json", "sweep.toml", "summary.csv"):
        assert (old / name).stat().st_size == before[name][0], name
    assert "2 deg" in read_netcdf(old / "runs" / "run-0002.nc").attrs["scenario"]
    table = pd.read_csv(out / "summary.csv")
    assert list(table["status"]) == ["completed"] * 4
    assert list(table["initial.theta"]) == pytest.approx(np.radians([0, 1, 2.5, 3]))
    assert "2.5 deg" in read_netcdf(out / "runs" / "run-0002.nc").attrs["scenario"]
    assert json.loads((out / "sweep.json").read_text())["identity"] == load_sweep(p).identity
    # from now on the folder is this sweep's: the same command without --force goes on
    res = cli(p, "--out", out)
    assert res.exit_code == 0, res.output


def test_force_with_another_sweep_moves_all_of_the_old_one_aside(done, tmp_path):
    p, out, _ = done
    before = files(out)
    other = write(tmp_path, TINY.replace('"initial.theta"', '"initial.phi"'), "other.toml")
    force(other, out)
    old = next((out / "superseded").iterdir())
    assert files(old) == before  # every file of the old sweep, unchanged
    table = pd.read_csv(out / "summary.csv")
    assert list(table.columns[:2]) == ["run", "initial.phi"]
    assert list(table["status"]) == ["completed"] * 3
    assert sorted(f.name for f in (out / "runs").iterdir()) == sorted(
        f"run-000{i}{ext}" for i in range(3) for ext in (".nc", ".done.json", ".toml"))


def test_runs_whose_base_scenario_changed_are_redone_and_their_old_results_kept(tmp_path):
    base = tmp_path / "base.toml"
    base.write_text(FIG5.read_text())
    p = write(tmp_path, TINY.replace(str(FIG5), str(base)))
    out = tmp_path / "out"
    run_sweep(load_sweep(p), out, workers=0)
    before = files(out)
    base.write_text(FIG5.read_text().replace('"500 kg"', '"600 kg"'))
    table, seen = restart(p, out)  # the same sweep file: no --force needed
    assert seen.start == (0, 3) and len(seen.runs) == 3
    assert list(table["redone"]) == ["", "", ""]  # not damaged: another scenario
    assert any("3 runs of another scenario or sweep moved to" in n for n in seen.notes)
    old = next((out / "superseded").iterdir())
    assert {k: v for k, v in files(old).items()} == {
        k: v for k, v in before.items() if k.startswith("runs/")}
    assert "600 kg" in read_netcdf(out / "runs" / "run-0000.nc").attrs["scenario"]


# -- 4. what a killed sweep leaves ---------------------------------------------------------
def test_temporaries_and_partial_files_of_a_killed_sweep_are_found(done):
    p, out, _ = done
    runs = out / "runs"
    parts = [runs / "tmpk2j3.part", runs / "tmpx81.nc.part", out / "tmpq.part",
             runs / ".run-0001.nc.pid4242.abc.part.nc", out / ".summary.csv.pid7.x.part.csv"]
    for f in parts:
        f.write_bytes(b"torn")
    # killed between a result and its marker, and a marker left without its result
    (runs / "run-0001.done.json").unlink()
    (runs / "run-0002.nc").unlink()
    table, seen = restart(p, out)
    assert seen.start == (1, 3) and sorted(seen.runs) == ["run-0001", "run-0002"]
    assert not any(f.exists() for f in parts)
    assert any("removed 5 temporary files" in n for n in seen.notes), seen.notes
    assert table["redone"][1] == ""  # a run never marked done is simply done now
    assert table["redone"][2] == "its result file is missing"
    assert list(table["status"]) == ["completed"] * 3


def test_a_sweep_killed_in_this_process_restarts_to_the_same_summary(tmp_path):
    p = write(tmp_path, TINY.replace("0.01 orbit", "0.03 orbit").replace(
        '["0 deg", "1 deg", "2 deg"]', str([f"{k} deg" for k in range(8)]).replace("'", '"')))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "tethersim", "sweep", str(p), "--out",
                             str(out), "-w", "0", "-q"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(out.glob("runs/*.done.json")):
        time.sleep(0.005)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=30)
    n_done = len(list(out.glob("runs/*.done.json")))
    assert 1 <= n_done < 8, "kill the sweep part way"
    res = subprocess.run([sys.executable, "-m", "tethersim", "sweep", str(p), "--out", str(out),
                          "-w", "0", "-q"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    assert not [f for f in out.rglob("*") if ".part" in f.name]
    table = pd.read_csv(out / "summary.csv")
    run_sweep(load_sweep(p), tmp_path / "reference", workers=0)
    reference = pd.read_csv(tmp_path / "reference" / "summary.csv")
    pd.testing.assert_frame_equal(deterministic(table), deterministic(reference))
    for run in load_sweep(p).runs:
        assert recorded(out, run).row is not None


# -- a second sweep writing into the same folder at the same time ---------------------------
def test_a_second_sweep_into_a_folder_being_written_is_refused(done):
    p, out, _ = done
    before = files(out)
    with locked(out):
        res = cli(p, "--out", out)
    assert res.exit_code == 2, res.output
    assert "another sweep is writing into it" in res.output
    assert f"pid {os.getpid()}" in res.output
    assert files(out) == before
    assert cli(p, "--out", out).exit_code == 0  # the lock goes with its holder
