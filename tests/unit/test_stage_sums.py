"""The compiled DOP853's blocked stage sums against the arithmetic they stand for, bit
for bit: each sum a chain of fused multiply-adds in the order of the stages, worked
here in exact rational arithmetic rounded once per operation (integrate/stage_sums.py,
integrate/dop853.py)."""
from fractions import Fraction

import numpy as np
import pytest

from tethersim.integrate import dop853
from tethersim.integrate.stage_sums import WIDTH


def _fma(a, b, c):
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def _sum(K, w, i, m):
    """sum_{j < m} w[j] K[j, i] as the axpy loops formed it: one FMA per nonzero weight."""
    a = 0.0
    for j in range(m):
        if w[j] != 0.0:
            a = _fma(w[j], K[j, i], a)
    return a


def _state(n, seed):
    rng = np.random.default_rng(seed)
    K = rng.standard_normal((dop853.N_EXT, n)) * 10.0 ** rng.uniform(-6, 6, (dop853.N_EXT, n))
    K[:, ::5] = 0.0  # zero derivatives (the reel variable at constant length)
    y = rng.standard_normal(n) * 10.0 ** rng.uniform(-3, 4, n)
    y[::7] = 0.0
    return K, y, float(rng.uniform(1e-3, 2.0))


@pytest.mark.parametrize("n", [5, WIDTH, WIDTH + 7, 3 * WIDTH + 1])
def test_stage_inputs_are_the_fma_chains(n):
    K, y, h = _state(n, n)
    out = np.empty(n)
    for s in range(1, dop853.N_EXT):
        dop853._stage_input(y, K, s, h, out)
        expected = [_fma(h, _sum(K, dop853.A[s], i, s), y[i]) for i in range(n)]
        assert out.tobytes() == np.array(expected).tobytes(), s


@pytest.mark.parametrize("n", [5, WIDTH + 7, 2 * WIDTH])
def test_step_end_and_error_norm(n):
    K, y, h = _state(n, 100 + n)
    rtol = 1e-8
    atol = np.full(n, rtol * 1e-3)
    y_new = np.empty(n)
    e5, e3 = dop853._step_end(K, y, h, rtol, atol, y_new, np.empty(2))
    m = dop853.N_STAGES
    s5 = s3 = 0.0
    for i in range(n):
        new = y[i] + h * _sum(K, dop853.B, i, m)  # two roundings, as the step made y_new
        assert y_new[i].tobytes() == np.float64(new).tobytes(), i
        big = max(abs(y[i]), abs(new))
        sc = _fma(big, rtol, atol[i])
        a5 = _sum(K, dop853.E5, i, m) / sc
        a3 = _sum(K, dop853.E3, i, m) / sc
        s5 = _fma(a5, a5, s5)
        s3 = _fma(a3, a3, s3)
    assert (e5, e3) == (s5, s3)
    norm = abs(h) * s5 / np.sqrt(_fma(0.01, s3, s5) * n)
    assert dop853._error_norm(h, e5, e3, n) == norm
