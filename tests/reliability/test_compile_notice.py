"""The first run compiles the compiled path: the command line says so, and the wall
time includes it (compile_time_s is its share)."""
import hashlib
import os
import pickle
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numba
import pytest

import tethersim
from tethersim.integrate import compile_cache
from tethersim.warmup import will_compile

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
SMALL = {"model.beads": 4, "run.duration": "20 s"}


def test_wall_time_includes_the_compile_time():
    sc = tethersim.load_scenario(FIG5, SMALL)
    start = time.perf_counter()
    ds = tethersim.simulate(sc)
    total = time.perf_counter() - start
    assert 0.0 < ds.attrs["compile_time_s"] < ds.attrs["wall_time_s"] <= total
    scipy = tethersim.simulate(tethersim.load_scenario(FIG5, SMALL | {"run.method": "DOP853"}))
    assert scipy.attrs["compile_time_s"] < 0.1 * scipy.attrs["wall_time_s"] + 1e-3
    assert not will_compile(sc)  # compiled now: cached on disk


def _write_index(path: Path, source: Path, numba_version: str, fingerprint: str) -> None:
    """An index as numba writes it through tethersim/integrate/jit.py: numba's version, then
    ((the source's SHA-256, the package's kernel fingerprint), overloads)."""
    with open(path, "wb") as f:
        pickle.dump(numba_version, f)
        stamp = (hashlib.sha256(source.read_bytes()).digest(), fingerprint)
        f.write(pickle.dumps((stamp, {})))


def test_a_missing_or_stale_index_is_cold(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)  # the index beside the copy
    src = ROOT / "src" / "tethersim" / "integrate" / "loop.py"
    copy = tmp_path / "loop.py"
    shutil.copy(src, copy)
    assert compile_cache.cold(tmp_path, ['loop'])  # no __pycache__
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    names = compile_cache._cached_functions(copy)
    assert "advance" in [name for name, _ in names]
    indexes = [cache / f"loop.{name}-{line}.{compile_cache._PY}.nbi" for name, line in names]
    here = compile_cache.kernel_fingerprint()
    for index in indexes:
        _write_index(index, copy, numba.__version__, here)
    assert not compile_cache.cold(tmp_path, ['loop'])
    # the same source rewritten later (a reinstall): numba still loads it
    os.utime(copy, (time.time() + 10, time.time() + 10))
    assert not compile_cache.cold(tmp_path, ['loop'])
    _write_index(indexes[0], copy, "0.0.0", here)  # written by another numba
    assert compile_cache.cold(tmp_path, ['loop'])
    _write_index(indexes[0], copy, numba.__version__, "0" * 64)  # another file changed
    assert compile_cache.cold(tmp_path, ['loop'])
    _write_index(indexes[0], copy, numba.__version__, here)
    copy.write_text(copy.read_text() + "\n# edited\n")  # the source changed
    assert compile_cache.cold(tmp_path, ['loop'])


def test_the_package_cache_is_stamped_with_all_its_compiled_sources():
    """numba writes the package's indexes through tethersim/integrate/jit.py's locators: each
    stamp holds its file's SHA-256 and the fingerprint of every compiled source, so an
    edit of a function inlined from another file compiles its callers again."""
    from numba.core import caching

    import tethersim.integrate.loop  # noqa: F401 (compiled, or loaded, now)
    first = caching.CacheImpl._locator_classes[:3]
    assert all(c.__name__.startswith("Tethersim") for c in first)
    loop = Path(tethersim.integrate.loop.__file__)
    line = dict(compile_cache._cached_functions(loop))["advance"]
    index = compile_cache._index_dir(loop) / f"loop.advance-{line}.{compile_cache._PY}.nbi"
    with open(index, "rb") as f:
        assert pickle.load(f) == numba.__version__
        stamp = pickle.loads(f.read())[0]
    assert stamp == (hashlib.sha256(loop.read_bytes()).digest(),
                     compile_cache.kernel_fingerprint())


@pytest.mark.slow
def test_cli_says_it_compiles_once(tmp_path):
    """A copy of the package without numba's cache: the first run announces the
    compilation and counts it in its wall time; the second does neither."""
    shutil.copytree(ROOT / "src", tmp_path / "src",
                    ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "src")}
    env.pop("NUMBA_CACHE_DIR", None)
    args = [sys.executable, "-m", "tethersim", "run", str(FIG5), "-q", "-o",
            str(tmp_path / "out.nc"), "--set", "model.beads=4", "--set", 'run.duration="20 s"']
    first = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert first.stdout.startswith("compiling the bead model's equations (once; cached for "
                                   "later runs)...")
    ds = tethersim.read_netcdf(tmp_path / "out.nc")
    assert ds.attrs["compile_time_s"] > 0.5 * ds.attrs["wall_time_s"]  # most of a cold run
    second = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tmp_path)
    assert second.returncode == 0 and "compiling" not in second.stdout
    assert tethersim.read_netcdf(tmp_path / "out.nc").attrs["compile_time_s"] < \
        0.5 * ds.attrs["compile_time_s"]


def test_every_compiled_module_takes_njit_from_the_package():
    """A module that took njit from numba itself would be cached with numba's own stamp,
    blind to the files it inlines (tethersim/integrate/jit.py)."""
    package = Path(tethersim.__file__).parent
    direct = [str(f.relative_to(package)) for f in package.rglob("*.py")
              if f.name != "jit.py" and re.search(r"^from numba import .*\bnjit\b|numba\.njit\(",
                                                  f.read_text(), re.M)]
    assert direct == []


def test_the_fingerprint_covers_every_file_compiled_code_is_made_of():
    """Every numba function of the package (its py_func, wherever it is wrapped: a force's
    twin lives in the force's file and is compiled in compiled.py) comes from a file of
    kernel_fingerprint, and so does a module that only holds the constants compiled code
    reads (the forces' row layout); the command line is not part of it."""
    import importlib

    from numba.core.registry import CPUDispatcher

    package = Path(tethersim.__file__).parent.resolve()
    sources = set(compile_cache._compiled_sources(package))
    for name in ("tethersim.models.bead.problem_native", "tethersim.models.bead.problem_cartesian",
                 "tethersim.models.galerkin.problem", "tethersim.environment.compiled",
                 "tethersim.control.compiled"):
        importlib.import_module(name)
    files = {Path(obj.py_func.__code__.co_filename).resolve()
             for name, module in list(sys.modules.items()) if name.startswith("tethersim")
             for obj in vars(module).values() if isinstance(obj, CPUDispatcher)}
    assert package / "environment" / "drag.py" in files
    assert files <= sources, sorted(str(f) for f in files - sources)
    assert package / "environment" / "point_rows.py" in sources
    assert not any("cli" in f.relative_to(package).parts for f in sources)
