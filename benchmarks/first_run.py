"""Where a run's compilation goes: CPU seconds numba spends compiling, per function.

    python benchmarks/first_run.py [--python PY] [--top N] -- run SCENARIO.toml [--set ...]

runs `tethersim <args>` in a child process of interpreter PY (default: this one; e.g.
a fresh venv's bin/python, to measure the first run after an install) and prints the
CPU seconds of numba's compile events, each function's own (its callees' compilation
left out), and their sum. With a warm cache, or a wheel that carries its caches
(setup.py), the sum is 0. Set NUMBA_CACHE_DIR to an empty folder for a cold cache.
"""
from __future__ import annotations

import argparse
import subprocess
import sys

CHILD = r'''
import collections, sys, time
from numba.core import event
stack, own = [], collections.Counter()
class Listener(event.Listener):
    def on_start(self, ev):
        stack.append([ev.data["dispatcher"], time.process_time(), 0.0])
    def on_end(self, ev):
        d, t0, inner = stack.pop()
        dt = time.process_time() - t0
        own[f"{d.py_func.__module__}.{d.py_func.__qualname__}"] += dt - inner
        if stack:
            stack[-1][2] += dt
event.register("numba:compile", Listener())
from tethersim.cli import app
try:
    app(sys.argv[2:])
except SystemExit:
    pass
print(f"compiling: {sum(own.values()):.2f} s CPU in {len(own)} functions", file=sys.stderr)
for name, s in own.most_common(int(sys.argv[1])):
    print(f"{s:8.2f}  {name}", file=sys.stderr)
print(f"process: {time.process_time():.2f} s CPU", file=sys.stderr)
'''


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", default=sys.executable)
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("args", nargs=argparse.REMAINDER)
    ns = parser.parse_args()
    args = ns.args[1:] if ns.args[:1] == ["--"] else ns.args
    return subprocess.run([ns.python, "-c", CHILD, str(ns.top), *args]).returncode


if __name__ == "__main__":
    sys.exit(main())
