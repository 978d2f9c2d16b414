"""The start of a run: static equilibrium from every start position (issue 9).

Every shipped run scenario is started at a sweep of positions along its track (every 5 m):
the equilibrium must be found, its residuals must be within the solver's own criterion
(:func:`bogiesim.simulation.model.equilibrium_residual` < 1), and it must satisfy the
quasi-static force balances of the whole bogie, which follow from the track alone.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from bogiesim.cli import main
from bogiesim.scenario import load_scenario, scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation import model as model_module
from bogiesim.simulation.model import (
    EQUILIBRIUM_TOLERANCE,
    SPIN_PLAUSIBLE,
    EquilibriumError,
    build_model,
    equilibrium_residual,
    initial_state,
    quasi_static_state,
)
from bogiesim.track import Track
from bogiesim.vehicle.parameters import load_vehicle

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
STEP = 5.0  # [m] between start positions


def at_start(scenario, start: float):
    """The scenario started at ``start`` [m]."""
    return dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, start_distance=start)
    )


def start_positions(scenario, step: float = STEP) -> np.ndarray:
    """Every ``step`` from 0 to the last start with the leading wheelset on the track."""
    length = Track.from_scenario(scenario).length
    lead = load_vehicle(scenario.vehicle.parameters).semi_wheelbase
    return np.arange(0.0, length - lead, step)


def disturbed(scenario) -> bool:
    ic = scenario.run.initial
    return any(v != 0.0 for v in (*ic.wheelset_lateral, *ic.wheelset_yaw, ic.frame_lateral))


def check_start(scenario, start: float) -> None:
    """The settled start at ``start``: accepted residuals, rolling wheels, every wheel loaded,
    and the bogie's vertical and (undisturbed) lateral force balance."""
    sc = at_start(scenario, start)
    model = build_model(sc)
    y = initial_state(model, sc.run.initial)
    lateral = not disturbed(sc)  # a disturbance holds the lateral pose
    ratio, dof = equilibrium_residual(model, y, lateral=lateral)
    assert ratio < 1.0, f"start {start:g} m: {dof} residual {ratio:.3g} of the accepted one"
    if lateral:
        assert np.all(y[K.NQ : K.SPIN0] == 0.0)  # at rest in the track-following frame
    ev = model.evaluate(0.0, y)
    g, V = model.par[K.P_G], model.speed
    kappa, phi = ev.totals[K.G_KAPPA], ev.totals[K.G_PHI]
    mass = 2 * model.vehicle.axle_load  # frame, wheelsets, axleboxes and car-body share
    q0 = model.vehicle.axle_load * g / 2
    # rolling wheels: every spin within the plausible band around V / r0
    assert np.all(np.abs(y[K.SPIN0 :] * model.r0 / V - 1.0) < SPIN_PLAUSIBLE)
    # no wheel unloaded: the largest load transfer of these runs (cant deficiency 121 mm,
    # flange contact of the leading outer wheel) is 28 % of Q0
    Q = ev.wheels[:, :, K.W_Q]
    assert np.all(Q > 0.5 * q0) and np.all(Q < 1.5 * q0), Q
    # vertical: the wheel loads carry the weight and centrifugal load normal to the canted
    # track, m (g cos phi + V^2 kappa sin phi). Q is taken in each wheelset's local track
    # axes; at the ends of the cant run-out these are rolled by up to a dphi/ds = 1.9 mrad
    # against the bogie centre's, which turns ~2e-4 of the lateral forces into Q: 3e-4
    expected_q = mass * (g * math.cos(phi) + V * V * kappa * math.sin(phi))
    assert Q.sum() == pytest.approx(expected_q, rel=3e-4)
    if not lateral:
        return
    # lateral (bogie axes): the contact forces on the bogie balance the uncompensated
    # centrifugal load m (V^2 kappa cos phi - g sin phi), less what the secondary lateral
    # springs pass to the track-following car body (2 k_y u_y, a model artefact); each of
    # the three lateral translations leaves at most EQUILIBRIUM_TOLERANCE Q0
    roll = y[3] - model.par[K.P_RREF]
    u_y = y[1] - roll * (model.par[K.P_ZS] - model.par[K.P_ZF])
    expected_fy = mass * (V * V * kappa * math.cos(phi) - g * math.sin(phi))
    expected_fy += 2 * model.par[K.P_KSY] * u_y
    assert abs(ev.totals[K.G_FY] - expected_fy) < 3 * EQUILIBRIUM_TOLERANCE * q0


def test_start_sweep_curve_r250():
    """scenarios/curve_R250.yaml (independent wheels, free flanges: the softest lateral
    pose) from every 5 m: tangent, transition with cant run-out, constant curve. 35, 50 and
    60 m failed before issue 9."""
    sc = load_scenario(SCENARIOS / "curve_R250.yaml")
    starts = start_positions(sc)
    assert starts.size == 22 and {35.0, 50.0, 60.0} <= set(starts)
    for start in starts:
        check_start(sc, start)


def test_start_sweep_straight_disturbance():
    """scenarios/straight_disturbance.yaml (its 3 mm disturbance held) at three starts."""
    sc = load_scenario(SCENARIOS / "straight_disturbance.yaml")
    for start in (0.0, 70.0, start_positions(sc)[-1]):
        check_start(sc, start)
        y = initial_state(build_model(at_start(sc, start)), sc.run.initial)
        # settled on straight track is centred, so the disturbance is the pose itself
        np.testing.assert_allclose(y[[K.WS[0] + 1, K.WS[1] + 1]], 3e-3, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize(
    "name",
    [
        "curve_R250_tks_solid",
        "curve_R250_pks_solid",
        "curve_R250_tks_independent",
        "straight_disturbance",
    ],
)
def test_start_sweep_other_scenarios(name):
    """Every other shipped run scenario from every 5 m of its track."""
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    assert sc.type == "run"
    for start in start_positions(sc):
        check_start(sc, start)


def test_every_shipped_run_scenario_is_swept():
    """The sweeps above cover every run scenario in scenarios/ (a new one must be added);
    curve_R250_pks_independent is curve_R250 spelled out, swept by the quick test."""
    swept = {
        "curve_R250", "curve_R250_tks_solid", "curve_R250_pks_solid",
        "curve_R250_tks_independent", "straight_disturbance",
    }  # fmt: skip
    runs = {p.stem for p in SCENARIOS.glob("*.yaml") if load_scenario(p).type == "run"}
    assert runs == swept | {"curve_R250_pks_independent"}
    same = [
        load_scenario(SCENARIOS / f"{n}.yaml") for n in ("curve_R250", "curve_R250_pks_independent")
    ]
    assert same[0].vehicle == same[1].vehicle and same[0].track == same[1].track
    assert same[0].run == same[1].run


def _curve(wheelset: str, flange: str):
    return scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: {wheelset}, flange: {flange}}}
track:
  - {{type: curve, length_m: 100, radius_m: 250, direction: right, cant_mm: 110}}
run: {{speed_kmh: 70}}
"""
    )


def test_settled_start_stays_in_steady_curving():
    """Started settled in a constant curve, the bogie stays where it is: over 0.3 s (6 m)
    of the run the wheelsets move by less than 1 um and 1 urad (the state's rates start at
    zero and its accelerations are the accepted residuals)."""
    from bogiesim.simulation.simulate import simulate

    sc = _curve("solid", "fixed")
    model = build_model(sc)
    samples = []
    res = simulate(
        model, initial_state(model, sc.run.initial), 0.3, output_interval=0.01,
        on_sample=samples.append, method="RK45", rtol=1e-4, atol=1e-6,
    )  # fmt: skip
    assert res.status == "completed", res.message
    lateral = np.array([s.wheelsets[:, K.S_YREL] for s in samples])
    aoa = np.array([s.wheelsets[:, K.S_AOA] for s in samples])
    assert np.ptp(lateral, axis=0).max() < 1e-6
    assert np.ptp(aoa, axis=0).max() < 1e-6
    assert samples[0].contacts[0, 0, 1, K.C_N] > 10e3  # the leading outer wheel flanges


def test_start_modes_agree_on_straight_track():
    """On straight level track the settled start is the centred one ("held"): the same
    pose to 1e-9 m and the same wheel loads to 1e-6 (both solve to the same criterion)."""
    sc = scenario_from_text(
        "type: run\nvehicle: {wheelset: independent, flange: free}\n"
        "track:\n  - {type: tangent, length_m: 50}\n"
    )
    model = build_model(sc)
    settled = initial_state(model, sc.run.initial)
    held = initial_state(model, sc.run.initial, start="held")
    np.testing.assert_allclose(settled[: K.NQ], held[: K.NQ], atol=1e-9)
    q = [model.evaluate(0.0, y).wheels[:, :, K.W_Q] for y in (settled, held)]
    np.testing.assert_allclose(q[0], q[1], rtol=1e-6)
    with pytest.raises(ValueError, match="start 'free' unknown"):
        initial_state(model, sc.run.initial, start="free")


def test_held_start_in_the_curve_keeps_the_lateral_pose():
    """``start="held"`` (the start before issue 9) keeps the bogie centred on the track
    frame at the bogie centre and solves its vertical equilibrium; at 35, 50 and 60 m of
    curve_R250 it used to fail (the rigid start ignored the wheelsets' local track)."""
    sc = load_scenario(SCENARIOS / "curve_R250.yaml")
    for start in (35.0, 50.0, 60.0):
        model = build_model(at_start(sc, start))
        y = initial_state(model, sc.run.initial, start="held")
        assert np.all(y[[1, 5, K.WS[0] + 1, K.WS[0] + 4, K.WS[1] + 1, K.WS[1] + 4]] == 0.0)
        assert equilibrium_residual(model, y, lateral=False, free_rings=False)[0] < 1.0


def test_settling_run_when_newton_fails(monkeypatch):
    """If the first Newton solve fails, the settling run on the frozen track finds the same
    steady curving state (solid wheelsets in R 250 m: a unique equilibrium) to 1 um."""
    sc = _curve("solid", "fixed")
    direct = build_model(sc)
    y_direct = quasi_static_state(direct)
    calls = {"n": 0}
    newton = model_module._newton

    def fail_first(fun, x0, steps, **kw):
        calls["n"] += 1
        return x0 if calls["n"] == 1 else newton(fun, x0, steps, **kw)

    monkeypatch.setattr(model_module, "_newton", fail_first)
    settled = build_model(sc)
    y = quasi_static_state(settled)
    assert calls["n"] >= 2  # the settling run's polish ran
    assert equilibrium_residual(settled, y)[0] < 1.0
    np.testing.assert_allclose(y[: K.NQ], y_direct[: K.NQ], atol=1e-6)


def test_no_equilibrium_says_where_why_and_what_to_change(tmp_path, capsys):
    """150 km/h inside a 50 m curve derails on the spot: no start. The command names the
    scenario file, the start distance, why, and what to change; status 2, no result file."""
    path = tmp_path / "sharp.yaml"
    path.write_text(
        "type: run\nvehicle: {wheelset: solid, flange: fixed}\n"
        "track:\n  - {type: tangent, length_m: 5}\n"
        "  - {type: curve, length_m: 40, radius_m: 50, direction: right}\n"
        "run: {speed_kmh: 150, start_distance_m: 20}\n"
    )
    out = tmp_path / "sharp.h5"
    assert main(["run", str(path), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "run.start_distance_m = 20 m" in err
    assert "R = 50 m" in err and "derails" in err and "run.speed_kmh" in err
    assert "Traceback" not in err and "accelerations [" not in err
    assert not out.exists()
    with pytest.raises(EquilibriumError, match="start on tangent track"):
        model = build_model(load_scenario(path))
        initial_state(model, None)


def test_run_initial_start_key_chooses_the_start(tmp_path):
    """``run.initial.start: held`` in a scenario gives run_scenario the held start: the first
    recorded sample of curve_R250 at 50 m has the wheelsets centred on the bogie's track
    frame; the default (settled) has the leading wheelset displaced toward the outer rail."""
    from bogiesim.scenario import scenario_from_text
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    base = SCENARIOS / "curve_R250.yaml"
    first = {}
    for start in ("settled", "held"):
        text = (
            f"extends: {base}\nrun:\n  start_distance_m: 50\n  distance_m: 0.2\n"
            f"  initial: {{start: {start}}}\n"
        )
        sc = scenario_from_text(text, tmp_path / f"{start}.yaml")
        assert sc.run.initial.start == start
        run_scenario(sc, tmp_path / f"{start}.h5")
        first[start] = load_results(tmp_path / f"{start}.h5")["bodies/wheelset1/y"][0]
    assert first["held"] == 0.0
    assert first["settled"] < -1e-3  # right curve: the leading wheelset runs out to the left
