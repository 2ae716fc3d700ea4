"""What every benchmark script here shares: single-threaded CPU timing and the machine.

Importing this module pins BLAS and numba to one thread (before numpy is loaded by
the caller, so import it first): CPU seconds then measure the work, and stay
meaningful on a shared machine where wall time does not.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import platform  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def clock():
    return time.process_time()


def best_time(fn, repeat=5, min_time=0.05):
    """Best per-call CPU time of fn() over `repeat` batches of >= min_time seconds."""
    fn()
    count = 1
    while True:
        t = clock()
        for _ in range(count):
            fn()
        dt = clock() - t
        if dt >= min_time:
            break
        count *= 4
    best = dt / count
    for _ in range(repeat - 1):
        t = clock()
        for _ in range(count):
            fn()
        best = min(best, (clock() - t) / count)
    return best


def slope(x, y):
    """Least-squares exponent of y against x on log-log axes."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def machine():
    """The lscpu lines that matter and the versions of the numerical stack."""
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        lines = [ln for ln in lscpu.splitlines()
                 if ln.split(":")[0].strip() in ("Architecture", "CPU(s)", "Model name",
                                                 "Thread(s) per core", "Core(s) per socket",
                                                 "L2 cache", "L3 cache")]
    except OSError:
        lines = [platform.processor()]
    import numba
    import scipy
    versions = (f"python {platform.python_version()}, numpy {np.__version__}, "
                f"scipy {scipy.__version__}, numba {numba.__version__}")
    return "\n".join(["  " + ln for ln in lines] + ["  " + versions])


def load_average() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"
