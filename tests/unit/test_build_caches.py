"""The build's compile step (setup.py, tethersim/precompile.py): what it compiles, and
that it never fails a build."""
import pickle
import runpy
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tethersim import precompile
from tethersim.integrate import compile_cache
from tethersim.models.registry import model_folder
from tethersim.warmup import compiled_modules

ROOT = Path(__file__).resolve().parents[2]


def test_the_build_compiles_every_default_path_module():
    """What will_compile checks for a default run of each model is what the build imports."""
    for kind in precompile.MODELS:
        needed = compiled_modules(model_folder(kind), precompile.DEFAULT_METHOD)
        assert needed and set(needed) <= set(precompile.modules())


def test_the_build_compiles_the_bead_chains_cartesian_form():
    """The fastest path at equal accuracy (docs/integrators.md) loads on its first run too."""
    needed = compiled_modules(model_folder("bead"), "DOP853-compiled-cartesian")
    assert "models.bead.problem_cartesian" in needed
    assert set(needed) <= set(precompile.modules())


def _build_step(tmp_path, monkeypatch, run):
    """setup.py's build_py step on a build tree holding a stale cache file, with the
    compile child replaced by `run`; returns the tree's package folder."""
    Distribution = pytest.importorskip("setuptools").Distribution
    step = runpy.run_path(str(ROOT / "setup.py"), run_name="setup")["BuildWithCompiledCache"]
    package = tmp_path / "lib" / "tethersim"
    (package / "__pycache__").mkdir(parents=True)
    (package / "__pycache__" / "loop.advance-1.py311.nbi").write_bytes(b"stale")
    command = step(Distribution({"name": "tethersim"}))
    command.build_lib = str(tmp_path / "lib")
    monkeypatch.setattr("setuptools.command.build_py.build_py.run", lambda self: None)
    monkeypatch.setattr(subprocess, "run", run)
    monkeypatch.delenv("TETHERSIM_NO_PRECOMPILE", raising=False)
    command.run()
    return package


def test_a_failed_compile_step_builds_without_caches(tmp_path, monkeypatch, capsys):
    def fails(*args, **kwargs):
        raise OSError("no compiler here")
    package = _build_step(tmp_path, monkeypatch, fails)
    out = capsys.readouterr().out.strip().splitlines()
    assert out == ["tethersim: numba caches not built (OSError: no compiler here); "
                   "the first run will compile"]
    assert not list(package.rglob("*.nbi"))


def test_a_child_that_exits_with_an_error_is_one_line(tmp_path, monkeypatch, capsys):
    def exits(*args, **kwargs):
        return subprocess.CompletedProcess(args, 1, "", "Traceback ...\nImportError: no numba")
    _build_step(tmp_path, monkeypatch, exits)
    assert capsys.readouterr().out.strip() == (
        "tethersim: numba caches not built (RuntimeError: ImportError: no numba); "
        "the first run will compile")


@pytest.mark.slow
def test_a_built_wheel_carries_warm_caches(tmp_path, monkeypatch):
    """Build the wheel as pip does (an isolated build environment: needs the package
    index), unpack it elsewhere: numba's indexes of every default-path module are
    there and fresh for the unpacked files (their stamps hold no path or time; this
    environment's numpy taken to be the build environment's, its newest release)."""
    source = tmp_path / "source"
    shutil.copytree(ROOT / "src", source / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("setup.py", "pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("TETHERSIM_NO_PRECOMPILE", raising=False)
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w",
                           str(tmp_path / "dist"), str(source)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    wheel, = (tmp_path / "dist").glob("tethersim-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(tmp_path / "site")
    package = tmp_path / "site" / "tethersim"
    index = next(package.rglob("*.nbi"))
    with open(index, "rb") as f:  # numba's version, then (stamp, overloads)
        built_with = pickle.load(f)  # the build environment's numba (its newest release)
        (_, fingerprint), _ = pickle.load(f)
    monkeypatch.setattr(compile_cache, "_numba_version", lambda: built_with)
    monkeypatch.setattr(compile_cache, "_FINGERPRINT", None)  # of the unpacked package
    monkeypatch.setattr(compile_cache, "__file__", str(package / "integrate" / "compile_cache.py"))
    assert not compile_cache.cold(package, precompile.modules())
    assert compile_cache.kernel_fingerprint() == fingerprint
