"""Wiring: scenario -> control law -> model -> integrator segments -> results."""
from __future__ import annotations

import time as _time
from typing import Callable

import numpy as np

from .checkpoint import checkpointing, start_saving
from .control import build_control
from .control.provenance import law_provenance
from .integrate import RhsFailure, integrate_segment, interrupt
from .models import build_model
from .models.base import TetherModel
from .results import build_dataset, open_netcdf, write_netcdf

from .scenario import Scenario, ScenarioError, revalidated  # noqa: F401 (revalidated: API)
from .warmup import warm_up


def simulate(scenario: Scenario | None = None,
             progress: Callable[[float, float], None] | None = None, *,
             checkpoint=None, resume=None, output=None):
    """Run a validated scenario; return an xarray.Dataset of the common observables.

    The run ends "completed" at run.duration, "diverged" when the model's state
    blows up, "left_physical_regime" when it leaves what the model's equations
    describe (a compressed tether without model.slack; the message names what,
    where and when), "final_length" when run.stop_at_final_length is set and l_f
    is reached, "interrupted" on Ctrl-C, or "control_failed" when a control law
    raises, returns nan or inf or not a number (control/guard.py); what was
    computed so far is kept.
    progress(t, duration) is called as the integration advances. The scenario is
    validated again first (a copy changed with model_copy skips validation).

    output: a netCDF file to write the result to; the samples are then streamed
    to disk beside it (OUT.nc.samples/) and the file written from there, so the
    run holds constant memory, and the Dataset returned is the file opened
    (lazily). checkpoint: a file to save the run in every run.checkpoint_every
    (tethersim.checkpoint; default with output and that key: OUT.nc.checkpoint);
    it is removed when the run ends other than interrupted, after the result is
    written. resume: such a file, whose run is continued (give no scenario then;
    the output it names is written) and saved there again. On the compiled
    methods the result is bitwise the uninterrupted run's; on scipy's the solver
    restarts at the checkpoint (attrs "resume" say which).

    Attributes wall_time_s (the whole call, and on a resume every part of the run
    before it) and compile_time_s (of it, compiling the compiled path's functions
    on a first run, or loading them from numba's cache).
    """
    started = _time.perf_counter()  # wall_time_s: everything, compiling included
    scenario, saved, path, output = checkpointing(scenario, checkpoint, resume, output)
    try:
        control = build_control(scenario)
    except ValueError as err:  # a law of one's own that cannot be built
        raise ScenarioError(f"control.law: {err}") from None
    provenance = law_provenance(scenario)  # where the law came from, its numbers
    model = build_model(scenario, control)
    duration = scenario.duration
    t_out = np.arange(0.0, duration, scenario.output_interval)
    t_out = np.append(t_out, duration) if duration - t_out[-1] > 1e-9 * duration else t_out
    atol = scenario.run.atol if scenario.run.atol is not None else scenario.run.rtol * 1e-3
    samples: list[dict] = []
    events: list[dict] = []
    t, y = 0.0, model.initial_state()
    compiling = _time.perf_counter()
    method, failure = scenario.run.method or "DOP853", None
    try:
        method = integration_method(scenario, model)
        warm_up(model, method, explicit=scenario.run.method is not None)
    except NotImplementedError as err:  # run.method names a path the model cannot take
        raise ScenarioError(f"run.method: {err}") from None
    except RhsFailure as err:  # a law's compiled form found wrong before any step
        failure = err
    compile_time = _time.perf_counter() - compiling
    saver = first = None
    if path is not None:  # samples and events streamed with the checkpoints
        saver, first, t, y, t_out = start_saving(path, saved, scenario, model, method, output,
                                                 t, y, t_out, started)
        samples, events = saver.samples, saver.events
        samples.lazy = output is not None  # written to the file block by block
    if saved is None:  # (a resumed run has them in its saved events)
        events.extend({"time": 0.0, "n_before": model.layout_size, "n_after": model.layout_size}
                      | e for e in getattr(model, "initial_events", list)())
    report = (lambda tt: progress(tt, duration)) if progress else None
    try:
        if failure is not None:
            raise failure
        with interrupt.deferred():  # Ctrl-C stops at the next step, what was computed kept
            status, message, t = _run_segments(model, scenario, method, t, y, t_out, atol,
                                               report, samples, events, saver, first)
    except KeyboardInterrupt:
        status, message = "interrupted", "interrupted while recording results"
        t = samples[-1]["time"] if samples else 0.0
    except NotImplementedError as err:  # run.method names a path the model cannot take
        raise ScenarioError(f"run.method: {err}") from None
    except RhsFailure as err:  # outside a segment's steps (at its start, in the outputs)
        status, message = err.status, str(err)
        t = samples[-1]["time"] if samples else 0.0
    wall = _time.perf_counter() - started
    attrs = {"status": status, "status_message": message, "wall_time_s": wall,
             "compile_time_s": compile_time, "end_time_s": t, "integration_method": method}
    if status == "diverged":
        attrs["divergence_time_s"] = t
        attrs["divergence_orbits"] = t * model.system.omega / (2 * np.pi)
    if saver is not None:
        attrs |= saver.attrs(wall)
    ds = build_dataset(samples, events, scenario, model, control, provenance | attrs)
    if output is not None:
        write_netcdf(ds, output)
        ds = open_netcdf(output)
    if saver is not None and (status != "interrupted" or not saver.path.exists()):
        saver.discard()  # written, and over (or never saved): nothing left to resume
    return ds


def integration_method(scenario, model) -> str:
    """run.method when given; otherwise the model's fastest exact path.

    The bead and Galerkin models run on the compiled DOP853 (the same method as
    scipy's, the time loop in numba) whenever it can carry the model: numba
    importable and a control law with a compiled form (control/compiled.py), in the
    coordinates the model registered (models/registry.py: the bead chain's link
    vectors), or on a compiled Runge-Kutta-Nystrom pair where the model offers a form
    whose accelerations read the positions only (the bead chain at a fixed reel,
    undamped, without forces that read velocities, on a circular orbit): RKN12, or RKN4 at a loose
    rtol (integrate/compiled.py, LOOSE_RTOL). Everything else runs on scipy's DOP853.
    """
    from .integrate.compiled import dop853_method, second_order_method
    from .models.registry import default_coordinates, second_order_coordinates
    if scenario.run.method is not None:
        return scenario.run.method
    if not isinstance(model, TetherModel):  # not a model of the contract: no compiled form
        return "DOP853"
    second = second_order_coordinates(scenario.model.kind)
    if second is not None:
        try:  # accelerations of the positions only: RKN12 or RKN4 (models/registry.py)
            model.compiled_problem(second)
            return second_order_method(second, scenario.run.rtol)
        except (ImportError, NotImplementedError):
            pass
    coordinates = default_coordinates(scenario.model.kind)
    try:  # the model's compiled equations (models/base.py, rule 12)
        model.compiled_problem(coordinates)
    except (ImportError, NotImplementedError):
        return "DOP853"
    return dop853_method(coordinates)


def slow_law_note(scenario) -> str | None:
    """A line for a run whose law has no compiled form, so that the fast path the model
    would otherwise take is lost (None otherwise)."""
    from .control.registry import law_entry
    entry = law_entry(scenario.control.law)
    if entry.compiled is not None or scenario.run.method is not None:
        return None
    return (f'control law "{entry.name}" has no compiled form: it runs on SciPy\'s DOP853 '
            "(about 50 times slower); add `compiled = <numba function of LAW_SIG>` and "
            "`pack()` to its class for the compiled path (docs/control.md, \"Writing your "
            "own law\")")


def _run_segments(model, scenario, method, t, y, t_out, atol, report, samples, events,
                  saver=None, resume=None):
    """Integrate segment after segment, applying the model's topology events.

    A compiled method builds the model's compiled problem again for each segment
    (integrate_segment does, from model.rhs): after an event the chain differs.
    saver (checkpoint.Checkpointer) saves the run as it goes; resume: the saved
    integrator state the first segment continues from.
    """
    duration = scenario.duration
    # the control law's kinks in t (ControlLaw.breakpoints): a segment ends at each
    control = getattr(model, "control", None)
    stops = sorted(b for b in (control.breakpoints() if control is not None else ())
                   if 0.0 < b < duration)
    while True:
        t_stop = next((b for b in stops if b > t), duration)
        hook = saver.hook(t, t_out, model) if saver is not None else None
        seg = integrate_segment(model.rhs, t, y, t_stop, t_out, model.events(), method,
                                scenario.run.rtol, atol, model.diverged, report, hook=hook,
                                resume=resume, regime=getattr(model, "left_regime", None))
        resume = None
        samples.extend(model.observables(ts, ys) | {"time": ts} for ts, ys in zip(seg.t, seg.y))
        t, y = seg.t_end, seg.y_end
        if seg.status == "failed":  # an RhsFailure (a control law): its own status
            return seg.extra.get("status", "failed"), seg.message, t
        if seg.status == "completed" and t < duration:  # a breakpoint: go on from it
            t_out = t_out[t_out > t]
            continue
        if seg.status != "event":
            return seg.status, seg.message, t
        n_before = model.layout_size
        outcome = model.apply_event(seg.event, t, y)
        events.append({"time": t, "event": seg.event, "n_before": n_before,
                       "n_after": model.layout_size} | outcome.record)
        events.extend(outcome.following)
        if outcome.state is None:
            if samples and samples[-1]["time"] < t:
                samples.append(model.observables(t, y) | {"time": t})
            ended = outcome.end_status or seg.event  # (a stop a switch fell together with)
            return ended, f"{ended} at t = {t:.6g} s", t
        y = outcome.state
        t_out = t_out[t_out > t]
