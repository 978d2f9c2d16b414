"""The settling run's schedule: a Newton polish every SETTLE_CHUNK of pseudo-time.

``bogiesim.simulation.model._settle`` (docs/dynamics.md, "Initial state") integrates
the bogie on the frozen track when the direct Newton solve fails and tries a Newton polish
every ``SETTLE_CHUNK`` (0.25 s) of pseudo-time: the settling brings the state into Newton's
basin, which is why the polish waits (tried from an unsettled state it may reach another
root, or none). Oracle: the pseudo-times at which the polishes are tried, read from the
settling run's own integrator, are the chunk boundaries 0.25, 0.5, 0.75 s (the first step
at or past each). The first two polishes are made to fail so that three are seen; the
third (the real solve) must still reach the direct solve's equilibrium. The positions the
settling run holds keep their value and a zero rate throughout.
"""

from __future__ import annotations

import numpy as np
from scipy import integrate

from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import model as model_module
from bogiesim.simulation.model import SETTLE_CHUNK, build_model, initial_state, quasi_static_state


def curve_scenario():
    """Solid wheelsets in R 250 m with 110 mm cant at 70 km/h: one equilibrium."""
    return scenario_from_text(
        """
type: run
vehicle: {wheelset: solid, flange: fixed}
track:
  - {type: curve, length_m: 100, radius_m: 250, direction: right, cant_mm: 110}
run: {speed_kmh: 70}
"""
    )


def positions_count(model) -> int:
    """The number of positions in the state (each position's rate is that far behind it),
    from the public layout."""
    lay = model.layout
    return lay.velocity("frame", "y") - lay.position("frame", "y")


def settle_recorded(monkeypatch, model, state):
    """``state()`` with the direct solve and the first two polishes failing: (its result,
    the pseudo-time of each polish, the largest rate of a held position at each polish, None
    where no position is held)."""
    solvers = []

    class RecordedRK45(integrate.RK45):
        def __init__(self, fun, t0, y0, *args, **kw):
            super().__init__(fun, t0, y0, *args, **kw)
            self.y_start = np.array(y0)
            solvers.append(self)

    newton_solve = model_module._newton_solve
    tried_at, held_rates = [], []

    def failing_first(model_, y_start, u, t):
        tried_at.append(solvers[-1].t if solvers else None)  # None: the direct solve
        if solvers:
            run = solvers[-1]
            nq = positions_count(model)
            held = np.flatnonzero(run.y[:nq] == run.y_start[:nq])
            held_rates.append(float(np.abs(run.y[nq + held]).max()) if held.size else None)
        if len(tried_at) <= 3:
            raise model_module._NotConverged(np.array([2.0]), ["mock"])
        return newton_solve(model_, y_start, u, t)

    with monkeypatch.context() as m:
        m.setattr(model_module.integrate, "RK45", RecordedRK45)
        m.setattr(model_module, "_newton_solve", failing_first)
        y = state()
    return y, tried_at, held_rates


def test_polish_is_tried_once_per_chunk_of_settling(monkeypatch):
    model = build_model(curve_scenario())
    y_direct = quasi_static_state(model)
    y, tried_at, _ = settle_recorded(monkeypatch, model, lambda: quasi_static_state(model))
    assert tried_at[0] is None and len(tried_at) == 4
    polish = np.array(tried_at[1:])
    # each polish comes at the first step at or past its chunk boundary; RK45's steps here
    # are ~1.4 ms (700 per second, model.SETTLE_MAX_STEPS), so within 10 ms of it
    boundaries = SETTLE_CHUNK * np.arange(1, 4)
    assert np.all(polish >= boundaries), polish
    assert np.all(polish < boundaries + 0.01), polish
    # the unique equilibrium, as the direct solve finds it (both converged to 1e-4 of the
    # accepted residual; test_equilibrium's settling test measures 1 um)
    nq = positions_count(model)
    np.testing.assert_allclose(y[:nq], y_direct[:nq], atol=1e-6)


def test_held_positions_stay_held_while_settling(monkeypatch):
    """The held start (run.initial.start = held: the lateral positions and yaws kept where
    the scenario puts them) settles only the other positions: the held ones keep their
    value and have no rate at any polish (a rate would drive the dampers on the settling
    bodies), and the result is the direct solve's."""
    sc = curve_scenario()
    model = build_model(sc)
    y_direct = initial_state(model, sc.run.initial, start="held")
    y, tried_at, held_rates = settle_recorded(
        monkeypatch, model, lambda: initial_state(model, sc.run.initial, start="held")
    )
    assert len(tried_at) == 4 and held_rates == [0.0, 0.0, 0.0]
    # the lateral positions and yaws are the scenario's (centred) in both
    lay = model.layout
    held = [lay.position(body, dof) for body in ("frame", "wheelset1", "wheelset2")
            for dof in ("y", "yaw")]  # fmt: skip
    assert np.all(y[held] == 0.0)
    nq = positions_count(model)
    np.testing.assert_allclose(y[:nq], y_direct[:nq], atol=1e-6)  # as above
