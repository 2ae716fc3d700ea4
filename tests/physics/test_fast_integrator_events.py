"""Mechanics of the compiled DOP853: events, divergence, outputs, resumption.

On y'' = -y (y = cos t, y' = -sin t) everything has a closed form. The dense
output of DOP853 is 7th order, so at rtol 1e-10 an event time is found to
~ 1e-10 (we allow 1e-8: the global error over a few periods is a few rtol, and
|g'| = 1 at the roots, so time error = value error).
"""
import numpy as np
import pytest
from numba import njit

from tethersim.integrate import integrate_segment
from tethersim.integrate.problem import PROBLEM_SIG, CompiledProblem
from tethersim.models.base import Event


@njit(PROBLEM_SIG, cache=True)
def oscillator(t, y, p, out):
    out[0] = y[1]
    out[1] = -p[0] * y[0]


@njit(PROBLEM_SIG, cache=True)
def oscillator_events(t, y, p, out):
    out[0] = y[0]  # position crosses zero
    out[1] = y[0] - p[1]  # reaches the level p[1]


@njit(PROBLEM_SIG, cache=True)
def growth(t, y, p, out):
    out[0] = y[0]


@njit(PROBLEM_SIG, cache=True)
def beyond_one_thousand(t, y, p, out):
    out[0] = 1.0 if abs(y[0]) > 1e3 else 0.0


def problem(level=0.5):
    return CompiledProblem(oscillator, np.array([1.0, level]), oscillator_events,
                           ("zero", "level"), (0.0, 0.0))


def event(name, direction=0.0, terminal=True):
    return Event(name, lambda t, y: np.nan, terminal, direction)


def test_outputs_match_closed_form():
    t_out = np.linspace(0.0, 10.0, 37)
    seg = integrate_segment(problem(), 0.0, [1.0, 0.0], 10.0, t_out, (), "DOP853-compiled",
                            1e-10, 1e-12)
    y = np.array(seg.y)
    assert seg.status == "completed" and np.array_equal(seg.t, t_out)
    assert np.max(np.abs(y[:, 0] - np.cos(t_out))) < 1e-8
    assert np.max(np.abs(y[:, 1] + np.sin(t_out))) < 1e-8
    assert seg.t_end == 10.0


@pytest.mark.parametrize("direction, expected", [(0.0, np.pi / 2), (-1.0, np.pi / 2),
                                                 (1.0, 3 * np.pi / 2)])
def test_terminal_event_located_with_direction(direction, expected):
    t_out = np.arange(0.0, 10.0, 0.25)
    seg = integrate_segment(problem(), 0.0, [1.0, 0.0], 10.0, t_out,
                            [event("zero", direction)], "DOP853-compiled", 1e-10, 1e-12)
    assert seg.status == "event" and seg.event == "zero"
    assert abs(seg.t_end - expected) < 1e-8
    assert abs(seg.y_end[0]) < 1e-8
    assert np.all(seg.t <= seg.t_end) and seg.t[-1] > seg.t_end - 0.25


def test_earliest_of_two_events_and_non_terminal_ignored():
    # level 0.5 is reached at t = pi/3, before the zero at pi/2
    seg = integrate_segment(problem(0.5), 0.0, [1.0, 0.0], 10.0, [], [event("zero"),
                            event("level")], "DOP853-compiled", 1e-10, 1e-12)
    assert seg.event == "level" and abs(seg.t_end - np.pi / 3) < 1e-8
    seg = integrate_segment(problem(0.5), 0.0, [1.0, 0.0], 10.0, [],
                            [event("zero"), event("level", terminal=False)],
                            "DOP853-compiled", 1e-10, 1e-12)
    assert seg.event == "zero" and abs(seg.t_end - np.pi / 2) < 1e-8


def test_unknown_python_event_is_refused():
    with pytest.raises(NotImplementedError):
        integrate_segment(problem(), 0.0, [1.0, 0.0], 1.0, [], [event("bead_removal")],
                          "DOP853-compiled")


def test_divergence_stops_the_segment():
    prob = CompiledProblem(growth, np.zeros(1), diverged=beyond_one_thousand)
    seg = integrate_segment(prob, 0.0, [1.0], 100.0, np.arange(0.0, 100.0, 1.0), (),
                            "DOP853-compiled", 1e-8, 1e-10)
    assert seg.status == "diverged"
    assert np.log(1e3) < seg.t_end < np.log(1e3) + 1.0  # the step that crossed 1000
    assert seg.t[-1] <= seg.t_end and seg.y_end[0] > 1e3


def test_chunked_integration_equals_one_call():
    from tethersim.integrate.compiled import integrate_compiled
    t_out = np.linspace(0.0, 30.0, 11)
    one = integrate_compiled(problem(), 0.0, [1.0, 0.0], 30.0, t_out, rtol=1e-9, atol=1e-12,
                             chunk_work=10**9)
    many = integrate_compiled(problem(), 0.0, [1.0, 0.0], 30.0, t_out, rtol=1e-9,
                              atol=1e-12, chunk_work=2)  # 16 steps a call
    progress = []
    integrate_compiled(problem(), 0.0, [1.0, 0.0], 30.0, t_out, rtol=1e-9, atol=1e-12,
                       chunk_work=2, progress=progress.append)
    assert one.n_steps == many.n_steps and one.n_rhs == many.n_rhs
    assert np.array_equal(np.array(one.y), np.array(many.y))
    assert len(progress) > 3 and progress == sorted(progress) and progress[-1] == 30.0


def test_steps_match_scipy_dop853():
    """Same controller and initial step as scipy: the same number of steps."""
    from scipy.integrate import DOP853

    solver = DOP853(lambda t, y: [y[1], -y[0]], 0.0, [1.0, 0.0], 30.0, rtol=1e-9, atol=1e-12)
    steps = 0
    while solver.status == "running":
        solver.step()
        steps += 1
    seg = integrate_segment(problem(), 0.0, [1.0, 0.0], 30.0, [], (), "DOP853-compiled",
                            1e-9, 1e-12)
    assert seg.n_steps == steps
    assert np.allclose(seg.y_end, solver.y, rtol=0, atol=1e-13)
