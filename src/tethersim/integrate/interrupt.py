"""Ctrl-C or SIGTERM during a run: a request to stop, honoured at the next step or chunk.

A KeyboardInterrupt raised wherever the signal happens to land (numba compiling
the kernels on a fresh install, scipy inside a step, the results being
recorded) can be lost or end the run before anything is kept. Inside
`deferred()` the first Ctrl-C only sets a flag, which the integration loops poll
(`requested()`), so the run stops at its next step with everything computed so
far; a second Ctrl-C raises KeyboardInterrupt as usual. SIGTERM (what a batch
system or `kill` sends) is the same request: the run ends "interrupted" with what it
computed, and is written. Outside the main thread (a sweep's worker) signals cannot
be handled and `deferred()` changes nothing.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

_requested = False


def requested() -> bool:
    return _requested


def _on_sigint(signum, frame):
    global _requested
    if _requested:
        raise KeyboardInterrupt
    _requested = True


@contextmanager
def deferred():
    global _requested
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    _requested = False
    for sig in previous:
        signal.signal(sig, _on_sigint)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _requested = False
