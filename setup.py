"""The build's one extra step: numba's cache of the default path, compiled into the wheel.

build_py copies the package into the build tree; then `python -m tethersim.precompile`
runs there (in a child process, with the build's numba and numpy) and leaves numba's
cache files beside the sources, which the wheel carries, so that the first run after
`pip install .` loads the compiled functions rather than compiling them (about half a
minute). The step never fails a build: on any error it prints one line and the wheel is
built without caches (the first run then compiles, as numba always does). Skipped for
editable installs (their sources stay where they are, and so does numba's cache) and
when TETHERSIM_NO_PRECOMPILE is set.
"""
import os
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

CACHE_SUFFIXES = (".nbi", ".nbc")


def _clear_caches(package: Path) -> None:
    """Remove numba cache files an earlier build left in the build tree."""
    for path in package.rglob("__pycache__/*"):
        if path.suffix in CACHE_SUFFIXES:
            path.unlink()


class BuildWithCompiledCache(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False) or os.environ.get("TETHERSIM_NO_PRECOMPILE"):
            return
        package = Path(self.build_lib) / "tethersim"
        _clear_caches(package)
        env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
        # the build tree first, then what this process sees (pip's build environment)
        paths = [str(Path(self.build_lib).resolve())]
        paths += [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        paths += [p for p in sys.path if p]
        env["PYTHONPATH"] = os.pathsep.join(paths)
        try:
            done = subprocess.run([sys.executable, "-m", "tethersim.precompile"],
                                  env=env, cwd=self.build_lib, capture_output=True,
                                  text=True, timeout=1800)
            if done.returncode != 0:
                lines = (done.stderr or "").strip().splitlines() or ["(no message)"]
                raise RuntimeError(lines[-1])
            print(done.stderr.strip())
        except Exception as err:  # never fail the install: build without caches
            _clear_caches(package)
            print(f"tethersim: numba caches not built ({type(err).__name__}: {err}); "
                  "the first run will compile")


if __name__ == "__main__":  # (setuptools' build backend runs this file as __main__)
    setup(cmdclass={"build_py": BuildWithCompiledCache})
