"""numba's njit, with a disk cache that stays true to the package's code.

numba stamps each cached function with its own file's contents only. A function
inlined from another file (``inline="always"``, or any callee compiled into its
caller) is not checked: after an edit, or an upgrade in place, that changes only the
callee, numba would load the caller compiled from the old code. Here every cached
function of this package is stamped with its file's contents and a fingerprint of all
of the package's compiled sources and the package modules they import
(compile_cache.py, kernel_fingerprint):
a change to any of them compiles the package's functions again. The caches stay where
numba keeps them (NUMBA_CACHE_DIR if set, else ``__pycache__`` beside each file, else
numba's user-wide folder). The package's modules import ``njit`` from here.
"""
from __future__ import annotations

from pathlib import Path

from numba import njit
from numba.core import caching

from .compile_cache import kernel_fingerprint

__all__ = ["njit"]

_ROOT = str(Path(__file__).resolve().parents[1])  # the package


def _stamped(base):
    """numba's locator `base`, for the package's files only, with the fingerprint added
    to its source stamp."""

    class Locator(base):
        @classmethod
        def from_function(cls, py_func, py_file):
            if not str(Path(py_file).resolve()).startswith(_ROOT):
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return (super().get_source_stamp(), kernel_fingerprint())

    Locator.__name__ = Locator.__qualname__ = f"Tethersim{base.__name__}"
    return Locator


def _install() -> None:
    classes = getattr(caching.CacheImpl, "_locator_classes", None)
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    bases = [getattr(caching, name, None) for name in names]
    if classes is None or None in bases or any(c.__name__.startswith("Tethersim")
                                               for c in classes):
        return  # another numba (its own stamps then), or installed already
    classes[:0] = [_stamped(base) for base in bases]  # in place: every CacheImpl reads it


_install()
