"""Snapshots and animations: the files written, the artists drawn, the commands."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence
from typer.testing import CliRunner

import tethersim
from tethersim.cli import app
from tethersim.plotting import geometry as g
from tethersim.plotting.animate import animate, ffmpeg_executable
from tethersim.plotting.snapshot import snapshot
from tethersim.plotting.view import DPI, FIGSIZE

from test_plotting_geometry import galerkin_dataset, retrieval_dataset

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
PIXELS = (int(FIGSIZE[0] * DPI), int(FIGSIZE[1] * DPI))


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    sc = tethersim.load_scenario(FIG5, overrides={"model.beads": 6, "run.duration": "0.02 orbit",
                                                  "run.output_interval": "10 s"})
    path = tmp_path_factory.mktemp("plotting_files") / "fig5_6beads.nc"
    return tethersim.write_netcdf(tethersim.simulate(sc), path)


@pytest.fixture(scope="module")
def result(result_file):
    return tethersim.read_netcdf(result_file)


def drawn(view, gid):
    (line,) = [a for a in view.ax.lines if a.get_gid() == gid]
    return np.column_stack(line.get_data_3d())


def test_snapshot_is_a_png_of_the_expected_size(result, tmp_path):
    out = tmp_path / "snap.png"
    snapshot(result, "end", out)
    with Image.open(out) as im:
        assert im.format == "PNG"
        assert im.size == PIXELS
        im.verify()


@pytest.mark.parametrize("frame,k", [("lvlh", 1.0), ("body", 1.0), ("body", 25.0), ("lvlh", 8.0)])
def test_plotted_line_is_the_tether_of_the_data(result, frame, k):
    view = snapshot(result, 0.01, frame=frame, exaggerate=k)
    i = view.index
    assert i == g.time_index(result, 0.01)
    pts = drawn(view, "tether")  # metres, as in the data
    lvlh = np.vstack([result["bead_position"].values[i], np.zeros(3)])
    rot = g.body_rotation(lvlh[0])
    expected = lvlh @ rot.T * [k, 1.0, k]
    if frame == "lvlh":
        expected = expected @ rot
    np.testing.assert_allclose(pts, expected, rtol=1e-12, atol=1e-9)
    if frame == "lvlh" and k == 1.0:
        np.testing.assert_array_equal(pts[:-1], result["bead_position"].values[i])
    np.testing.assert_allclose(drawn(view, "subsatellite")[0], expected[0], atol=1e-9)
    np.testing.assert_array_equal(drawn(view, "shuttle")[0], 0.0)
    texts = " ".join(t.get_text() for t in view.fig.texts)
    assert f"{float(result['orbits'][i]):.4f} orbit" in texts
    assert "20.0000 km" in texts
    assert (f"x {k:g}" in texts) if k != 1.0 else ("no exaggeration" in texts)
    # Y (toward the Earth) is drawn pointing down: the y axis of the view is inverted
    lo, hi = view.ax.get_ylim()
    assert lo > hi


def test_retrieval_and_galerkin_are_drawn():
    ds = retrieval_dataset()
    for at in ("start", "end"):
        view = snapshot(ds, at, frame="body", exaggerate=2.0)
        n = int(ds["n_beads"][view.index])
        assert drawn(view, "tether").shape == (n + 1, 3)
        assert drawn(view, "tether")[0][1] > 0
    view = snapshot(galerkin_dataset(), "end")
    np.testing.assert_allclose(drawn(view, "tether"),
                               galerkin_dataset()["tether_position"].values[-1], atol=1e-9)
    assert drawn(view, "tether").shape == (11, 3)


def test_trails_fade_and_end_at_the_current_point(result):
    view = snapshot(result, "end", trail=0.01)
    segs = view.sub_trail._segments3d
    assert len(segs) >= 2
    np.testing.assert_allclose(np.asarray(segs[-1][-1]),
                               result["bead_position"].values[-1, 0], atol=1e-9)
    alpha = view.sub_trail.get_color()[:, 3]
    assert np.all(np.diff(alpha) > 0)  # older segments are fainter


def test_gif_has_one_frame_per_drawn_sample(result, tmp_path):
    out = tmp_path / "anim.gif"
    seen = []
    n = animate(result, out, fps=10, every=2, progress=lambda d, t: seen.append((d, t)))
    expected = len(range(0, result.sizes["time"], 2))
    assert n == expected
    assert seen[-1] == (expected, expected)
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.size == PIXELS
        assert sum(1 for _ in ImageSequence.Iterator(im)) == expected
        assert im.info.get("duration") == 100
    assert [p.name for p in tmp_path.iterdir()] == ["anim.gif"]  # no temporary left


def test_gif_of_a_time_window(result, tmp_path):
    out = tmp_path / "window.gif"
    orbits = result["orbits"].values
    n = animate(result, out, frame="body", exaggerate=10, start=orbits[2], end=orbits[5])
    assert n == 4
    with Image.open(out) as im:
        assert im.n_frames == 4


@pytest.mark.skipif(ffmpeg_executable() is None, reason="no ffmpeg (pip install tethersim[video])")
def test_mp4_is_written(result, tmp_path):
    out = tmp_path / "anim.mp4"
    expected = len(range(0, result.sizes["time"], 4))
    assert animate(result, out, every=4) == expected
    assert out.read_bytes()[4:8] == b"ftyp"
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == expected


def test_cli_snapshot_and_animate(result_file, tmp_path):
    png, gif = tmp_path / "s.png", tmp_path / "a.gif"
    res = subprocess.run([sys.executable, "-m", "tethersim", "snapshot", str(result_file),
                          "--at", "end", "-o", str(png), "--frame", "body", "--exaggerate", "20"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert Image.open(png).size == PIXELS
    res = CliRunner().invoke(app, ["animate", str(result_file), "-o", str(gif), "--every", "3",
                                   "--fps", "5", "-q"])
    assert res.exit_code == 0, res.output
    assert Image.open(gif).n_frames == len(range(0, 12, 3))


def bad_cases(nc, other):
    return [
        (["snapshot", str(nc.parent / "missing.nc"), "-o", "{out}.png"], "no such file"),
        (["snapshot", str(other), "-o", "{out}.png"], "not a netCDF result"),
        (["snapshot", str(nc), "--at", "3", "-o", "{out}.png"], "outside the run"),
        (["snapshot", str(nc), "--at", "later", "-o", "{out}.png"], "'end'"),
        (["snapshot", str(nc), "-o", "{out}.jpg"], "expected a .png"),
        (["snapshot", str(nc), "-o", "{out}.png", "--frame", "orbit"], "lvlh or body"),
        (["snapshot", str(nc), "-o", "{out}.png", "--exaggerate", "0"], "exaggerate"),
        (["animate", str(nc), "-o", "{out}.avi"], "expected a .gif or .mp4"),
        (["animate", str(nc), "-o", "{out}.gif", "--start", "0.5"], "outside the run"),
        (["animate", str(nc), "-o", "{out}.gif", "--every", "0"], "--every"),
        (["animate", str(nc), "-o", "{out}.gif", "--fps", "-1"], "--fps"),
        (["animate", str(nc), "-o", "{out}.gif", "--frame", "inertial"], "lvlh or body"),
    ]


def test_bad_input_one_line_exit_2_nothing_written(result_file, tmp_path):
    import xarray as xr
    other = tmp_path / "other.nc"
    xr.Dataset({"x": ("y", [1.0, 2.0])}).to_netcdf(other, engine="h5netcdf")
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    cases = bad_cases(result_file, junk) + [
        (["snapshot", str(other), "-o", "{out}.png"], "not a tethersim result")]
    runner = CliRunner()
    out = tmp_path / "out" / "picture"
    for args, words in cases:
        args = [a.format(out=out) for a in args]
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        text = res.output.strip()
        assert len(text.splitlines()) == 1 and words in text, (args, text)
        assert "Traceback" not in text
        assert not (tmp_path / "out").exists(), args


def test_mp4_without_ffmpeg_is_one_line(result_file, tmp_path, monkeypatch):
    import tethersim.plotting.animate as anim
    monkeypatch.setattr(anim, "ffmpeg_executable", lambda: None)
    res = CliRunner().invoke(app, ["animate", str(result_file), "-o", str(tmp_path / "a.mp4")])
    assert res.exit_code == 2
    assert "tethersim[video]" in res.output and len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "a.mp4").exists()


def test_gif_frames_go_to_the_file_as_they_are_drawn(result, tmp_path):
    """The GIF writer keeps no frames: the file grows with each grab_frame."""
    from tethersim.plotting.gifwriter import StreamingGifWriter
    from tethersim.plotting.view import TetherView
    view = TetherView(result)
    writer = StreamingGifWriter(fps=5)
    out = tmp_path / "stream.gif"
    sizes = []
    with writer.saving(view.fig, str(out), dpi=view.fig.dpi):
        for i in range(3):
            view.update(i)
            writer.grab_frame()
            writer._file.flush()
            sizes.append(out.stat().st_size)
    assert sizes[0] > 0 and sizes[0] < sizes[1] < sizes[2]
    assert not hasattr(writer, "_frames")
    assert Image.open(out).n_frames == 3


def test_the_command_line_does_not_import_matplotlib():
    code = "import sys, tethersim.cli; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0
