"""Whether numba will compile the compiled path's functions, or load them from its disk cache.

The compiled functions (``njit(..., cache=True)``) are compiled on the first run and
kept in numba's on-disk cache (``__pycache__`` beside each file, or NUMBA_CACHE_DIR);
later runs load them in a fraction of a second. numba names each function's index
``<module>.<function>-<line of its first decorator>.py<XY>.nbi``; the index holds
numba's version and the stamp tethersim/integrate/jit.py gives the package's functions (the
file's SHA-256, or its time and size in older numba, and kernel_fingerprint(): every
compiled source of the package), and numba compiles again when either differs. This
reads only those indexes, the sources and their import statements (it imports nothing
of the package), so the command line can say so before a run starts. A reinstall that
rewrites the same sources keeps the cache warm, as it does for numba.
"""
from __future__ import annotations

import ast
import hashlib
import os
import pickle
import re
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Iterable

_PY = f"py{sys.version_info.major}{sys.version_info.minor}"


def _cached_functions(source: Path) -> list[tuple[str, int]]:
    """(name, decorator line) of the functions of a file decorated njit(SIG, cache=True):
    compiled when their module is imported, each with its own index. (A function without
    a signature is compiled on its first call, and one only called from compiled code
    inside its caller, without an index of its own.)"""
    out = []
    for node in ast.walk(ast.parse(source.read_text())):
        if not isinstance(node, ast.FunctionDef) or not node.decorator_list:
            continue
        for dec in node.decorator_list:
            if isinstance(dec, ast.Call) and getattr(dec.func, "id", "") == "njit" and \
                    dec.args and any(k.arg == "cache" and getattr(k.value, "value", False)
                                     is True for k in dec.keywords):
                out.append((node.name, node.decorator_list[0].lineno))
                break
    return out


def _index_dir(source: Path) -> Path:
    """The folder numba keeps the source's cache in: NUMBA_CACHE_DIR's subfolder for the
    source's folder when it is set, else ``__pycache__`` beside it when writable, else
    the subfolder of numba's user-wide cache (numba's locators, in their order)."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return Path(user) / _cache_subpath(source)
    in_tree = source.parent / "__pycache__"
    if os.access(in_tree if in_tree.is_dir() else source.parent, os.W_OK):
        return in_tree
    from numba.misc.appdirs import AppDirs
    return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / _cache_subpath(source)


def _cache_subpath(source: Path) -> str:
    """numba's name for a source folder's cache outside the tree (its
    _CacheLocator.get_suitable_cache_subpath): the folder's name and its path's SHA-1."""
    folder = os.path.dirname(os.path.abspath(source))
    return "_".join([os.path.split(folder)[-1], hashlib.sha1(folder.encode()).hexdigest()])


def kernel_fingerprint() -> str:
    """SHA-256 over the package's files that compiled code is made of (names and
    contents): those that compile functions (they import njit) and every module of the
    package they import, transitively, since numba compiles in the functions and
    constants it finds there (a force's twin, a table's row layout); and numpy's version
    (numba types numpy's functions by the installed numpy's rules, and a cache built with
    one numpy may be installed beside another: tethersim/precompile.py). Part of the
    stamp of every cached function of the package (tethersim/integrate/jit.py). Computed
    once."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        root = Path(__file__).resolve().parents[1]
        digest = hashlib.sha256(f"numpy {_version_of('numpy')}\0".encode())
        for path in _compiled_sources(root):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
        _FINGERPRINT = digest.hexdigest()
    return _FINGERPRINT


def _compiled_sources(root: Path) -> list[Path]:
    """The files that import njit and the package modules they import, transitively."""
    todo = [p for p in sorted(root.rglob("*.py")) if b"import njit" in p.read_bytes()]
    seen = set(todo)
    while todo:
        for found in _package_imports(todo.pop(), root):
            if found not in seen:
                seen.add(found)
                todo.append(found)
    return sorted(seen)


_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+(\.+[\w.]*|tethersim[\w.]*)[ \t]+import[ \t]+"
                     rb"(\([^)]*\)|[^\n]*)|import[ \t]+(tethersim[\w.]*))", re.MULTILINE)


def _package_imports(path: Path, root: Path) -> Iterable[Path]:
    """The package's files that `path` imports (relative or absolute ``tethersim``
    imports; a name imported from a package may be a module of it). Read by a pattern,
    not parsed: this runs before the first compiled call."""
    package = path.parent.relative_to(root.parent).parts  # ("tethersim", ...)
    for found in _IMPORT.finditer(path.read_bytes()):
        origin, names, plain = (g.decode() if g else "" for g in found.groups())
        if plain:
            targets = [tuple(plain.split("."))]
        else:
            dots = len(origin) - len(origin.lstrip("."))
            stem = package[:len(package) - dots + 1] if dots else ()
            stem += tuple(p for p in origin.lstrip(".").split(".") if p)
            names = [n.split(" as ")[0].strip() for n in
                     names.split("#")[0].strip("()").replace("\n", ",").split(",")]
            targets = [stem] + [stem + (n,) for n in names if n.isidentifier()]
        for parts in targets:
            if not parts or parts[0] != root.name:
                continue
            where = root.parent.joinpath(*parts)
            for candidate in (where.with_suffix(".py"), where / "__init__.py"):
                if candidate.is_file():
                    yield candidate.resolve()


_FINGERPRINT: str | None = None


def _version_of(distribution: str) -> str | None:
    try:
        return version(distribution)
    except PackageNotFoundError:
        return None


def _numba_version() -> str | None:
    return _version_of("numba")


def _fresh(index: Path, source: Path) -> bool:
    """Whether numba will load the functions of this index rather than compile them:
    the index was written by this numba from this source (numba's own test)."""
    try:
        with open(index, "rb") as f:
            if pickle.load(f) != _numba_version():
                return False
            stamp = pickle.loads(f.read())[0]
    except (OSError, EOFError, pickle.UnpicklingError, IndexError, TypeError, ValueError):
        return False
    if not (isinstance(stamp, tuple) and len(stamp) == 2 and isinstance(stamp[1], str)):
        return False  # not stamped by tethersim/integrate/jit.py: compiled by another build
    own, fingerprint = stamp
    if fingerprint != kernel_fingerprint():
        return False
    if isinstance(own, tuple):  # older numba: (time, size)
        st = source.stat()
        return own == (st.st_mtime, st.st_size)
    digest = hashlib.sha256(source.read_bytes())
    return own in (digest.digest(), digest.hexdigest())


def _module_cold(source: Path) -> bool:
    where = _index_dir(source)
    for name, line in _cached_functions(source):
        if not _fresh(where / f"{source.stem}.{name}-{line}.{_PY}.nbi", source):
            return True
    return False


def _module_file(root: Path, dotted: list[str]) -> Path | None:
    path = root.joinpath(*dotted)
    if path.with_suffix(".py").is_file():
        return path.with_suffix(".py")
    if (path / "__init__.py").is_file():
        return path / "__init__.py"
    return None


def _imports(root: Path, source: Path) -> list[Path]:
    """The files of the package under `root` that `source` imports at its top level
    (the imports a function makes when called are left out: they are not run on import)."""
    here = list(source.relative_to(root).parent.parts)
    out = []
    for node in ast.parse(source.read_text()).body:
        if not isinstance(node, ast.ImportFrom) or node.level == 0:
            continue
        base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
        base = base + (node.module.split(".") if node.module else [])
        for target in [base] + [base + [a.name] for a in node.names]:
            found = _module_file(root, target)
            if found is not None:
                out.append(found)
        for i in range(1, len(base) + 1):  # the packages on the way are imported too
            init = _module_file(root, base[:i])
            if init is not None:
                out.append(init)
    return out


def cold(root: Path, modules: Iterable[str]) -> bool:
    """True when importing these modules (dotted, relative to the package folder `root`)
    will compile some cached compiled function: of them or of the package's modules
    they import at their top level. Nothing is imported."""
    todo = [f for m in modules if (f := _module_file(root, m.split("."))) is not None]
    seen = set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        if _module_cold(f):
            return True
        todo.extend(_imports(root, f))
    return False
