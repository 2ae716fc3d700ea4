"""Where results go: output paths checked before any computing, files written atomically.

Every command that writes a file (run, plot, snapshot, animate, figures, report,
sweep) goes through here, so the same fault gets the same one-line message and no
command leaves a half-written file under the final name:

- `check_output_path(path)` before the work starts: the path must name a file
  (not a directory), in a folder that exists or can be made, that this process
  can write; a probe file is created and removed to be sure (read-only file
  systems, /proc, a regular file where a folder is expected).
- `atomic_output(path)` while writing: the writer gets a temporary file in the same
  folder, which is flushed to disk, given the mode a plain `open` would give
  (0666 less the umask), and renamed over `path`; on any exception (Ctrl-C
  included) it is removed. The temporary's name carries the writer's pid, so a
  temporary left by a killed process (SIGKILL cannot be caught) is recognised and
  removed by the next write into that folder.
"""
from __future__ import annotations

import errno
import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path


class OutputPathError(ValueError):
    """An output path that cannot be written (said in one line, naming the path)."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


FILE_MODE = 0o666 & ~_umask()


def _nearest_existing(path: Path) -> Path:
    for parent in [path, *path.parents]:
        if os.path.lexists(parent):
            return parent
    return Path(".")


def check_output_path(path, option: str = "--output", suffixes: tuple[str, ...] = ()) -> Path:
    """The output path, checked (module doc); OutputPathError naming it otherwise."""
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise OutputPathError(f"{option} {path}: expected a {' or '.join(suffixes)} file")
    if path.is_dir():
        raise OutputPathError(f"{option} {path} is a directory")
    if os.path.lexists(path) and not path.is_file():
        raise OutputPathError(f"{option} {path}: exists and is not a regular file")
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise OutputPathError(f"{option} {path}: {base} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=".tethersim-probe.", dir=base)
    except OSError as err:
        reason = os.strerror(err.errno) if err.errno else str(err)
        raise OutputPathError(f"{option} {path}: cannot write in {base} ({reason.lower()})") \
            from None
    os.close(fd)
    os.remove(probe)
    return path


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_parts(folder: Path) -> None:
    """Remove the temporaries of writers that no longer run (killed mid-write)."""
    for part in Path(folder).glob(".*.part*"):
        m = re.match(r"^\..+\.pid(\d+)\..*\.part", part.name)
        if m and not _pid_alive(int(m.group(1))):
            try:
                part.unlink()
            except OSError:
                pass


@contextmanager
def atomic_output(path):
    """Yield a temporary path to write; on success it replaces `path` (module doc)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_parts(path.parent)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.pid{os.getpid()}.",
                               suffix=f".part{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
        fsync_path(path.parent)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def fsync_path(path: Path) -> None:
    """Flush a file or a folder (its entries: a rename in it) to disk, where possible."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError as err:  # some file systems cannot sync a directory
        if err.errno not in (errno.EINVAL, errno.EBADF):
            raise
    finally:
        os.close(fd)


def safe_name(name: str) -> str:
    """A scenario name as a file name that stays in its folder: no separators, no
    leading dots, no characters a shell or a file system treats specially."""
    cleaned = re.sub(r"[^A-Za-z0-9._+-]+", "_", str(name)).lstrip(".")
    return cleaned or "scenario"
