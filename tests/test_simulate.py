"""Time integration of the bogie: kinematic oscillation, curving, energy balance, statuses.

Short runs (a few simulated seconds at most) with RK45 at rtol 1e-4, atol 1e-6, the
settings chosen in docs/dynamics.md; results do not change at 10x tighter tolerances there.
"""

from __future__ import annotations

import dataclasses
import math

import h5py
import numpy as np
import pytest

from bogiesim.profiles import Profile, ProfileTable
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.criteria import nadal_limit
from bogiesim.simulation.model import build_model, initial_state, static_state
from bogiesim.simulation.results import load_results
from bogiesim.simulation.simulate import run_scenario, simulate
from bogiesim.vehicle.bogie import SIDES
from bogiesim.vehicle.parameters import G_STANDARD, load_vehicle

SOLVER = {"method": "RK45", "rtol": 1e-4, "atol": 1e-6}
CONICITY = 0.05  # [-] cone of the analytic wheel


def conical_wheel(conicity: float = CONICITY) -> Profile:
    """A purely conical wheel: F(s) = -λ s (radius falling toward the field side)."""
    dx = 0.0005
    s = np.arange(-0.06, 0.07 + dx / 2, dx)
    table = ProfileTable(
        float(s[0]), dx, -conicity * s, np.full_like(s, -conicity), np.zeros_like(s)
    )
    return Profile("cone", "wheel", None, np.c_[s, -conicity * s], table)


def free_wheelsets():
    """The study's bogie with a soft primary suspension in x and y (10 kN/m instead of
    31 MN/m and 3.9 MN/m, no dampers): each wheelset moves as if free in yaw and lateral."""
    v = load_vehicle()
    primary = dataclasses.replace(v.primary, kx=1e4, ky=1e4, cx=0.0, cy=0.0)
    return dataclasses.replace(v, primary=primary)


def straight_scenario(wheelset: str, speed_kmh: float, lateral_mm: float):
    return scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: {wheelset}, flange: fixed}}
track:
  - {{type: tangent, length_m: 200}}
run:
  speed_kmh: {speed_kmh}
  initial: {{wheelset_lateral_mm: [{lateral_mm}, {lateral_mm}]}}
"""
    )


def lateral_history(model, y0, t_end):
    rows = []

    def record(ev):
        rows.append((ev.t, ev.wheelsets[0, K.S_YREL], ev.wheelsets[1, K.S_YREL]))

    res = simulate(model, y0, t_end, output_interval=0.002, on_sample=record, **SOLVER)
    assert res.status == "completed", res.message
    return np.array(rows)


def crossing_distances(t, y, speed):
    """Distances [m] at which y crosses zero upward (linear interpolation)."""
    i = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return speed * tc


def test_klingel_wavelength_solid_conical_wheelset():
    """A solid wheelset with conical wheels oscillates at Klingel's kinematic wavelength
    L = 2π sqrt(r0 l / λ) (Klingel 1883; Wickens, Fundamentals of Rail Vehicle Dynamics,
    2003, ch. 2) at low speed."""
    sc = straight_scenario("solid", 36.0, 2.0)
    model = build_model(sc, vehicle=free_wheelsets(), wheel=conical_wheel())
    y0 = initial_state(model, sc.run.initial)
    ev = model.evaluate(0.0, static_state(model, model.nominal_state()))
    l = 0.5 * (ev.contacts[0, 1, 0, K.C_YTRACK] - ev.contacts[0, 0, 0, K.C_YTRACK])
    r0 = ev.contacts[0, 0, 0, K.C_R]
    wavelength = 2 * math.pi * math.sqrt(r0 * l / CONICITY)  # 16.7 m
    hist = lateral_history(model, y0, 4.0)
    for col in (1, 2):
        x = crossing_distances(hist[:, 0], hist[:, col], model.speed)
        assert x.size >= 2, "no oscillation"
        # at 10 m/s inertia and the gravitational stiffness of the rolled wheelset shift
        # the wavelength by < 1 % (their ratio to the creep terms); the zero crossings
        # are interpolated on a 0.02 m grid: 2 %
        assert np.diff(x).mean() == pytest.approx(wavelength, rel=0.02)
    # the amplitude stays that of the initial displacement (neutral kinematic motion)
    assert np.abs(hist[-250:, 1]).max() == pytest.approx(2e-3, rel=0.15)


def test_independent_wheels_no_kinematic_oscillation():
    """Independently rotating conical wheels have no longitudinal creep, hence no yaw
    moment: no kinematic oscillation, and only the weak gravitational stiffness centres
    them (time constant ~ 2 f22 / (V W λ / l) of minutes)."""
    sc = straight_scenario("independent", 36.0, 2.0)
    model = build_model(sc, vehicle=free_wheelsets(), wheel=conical_wheel())
    y0 = initial_state(model, sc.run.initial)
    hist = lateral_history(model, y0, 3.0)
    for col in (1, 2):
        assert np.all(hist[:, col] > 0.0)  # never crosses the centre line
        assert hist[-1, col] > 0.8 * 2e-3  # little self-centring over 30 m
    # the solid wheelset has centred (crossed zero) well within the same distance
    solid = build_model(
        straight_scenario("solid", 36.0, 2.0), vehicle=free_wheelsets(), wheel=conical_wheel()
    )
    hs = lateral_history(solid, initial_state(solid, sc.run.initial), 1.0)
    assert hs[:, 1].min() < 0.0


CURVE = """
type: run
vehicle: {wheelset: solid, flange: fixed}
track:
  - {type: curve, length_m: 100, radius_m: 250, direction: right, cant_mm: 110}
run: {speed_kmh: 70}
"""


@pytest.fixture(scope="module")
def steady_curve():
    """The TKS solid bogie 1.5 s (29 m) into a R = 250 m curve, cant 110 mm, 70 km/h,
    started centred on the bogie's track frame (``start="held"``), so that the dynamics
    have to find the steady state themselves."""
    sc = scenario_from_text(CURVE)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start="held")
    samples = []
    res = simulate(model, y0, 1.5, output_interval=0.01, on_sample=samples.append, **SOLVER)
    assert res.status == "completed", res.message
    return model, samples


def secondary_lateral_deflection(model, y):
    """The single bogie's secondary springs' lateral deflection [m]: the frame's lateral
    displacement at the spring height, its roll taken relative to the car body's reference
    (the frame roll at the static equilibrium, which the track-following car body keeps)."""
    lay, v = model.layout, model.vehicle
    reference_roll = model.arrays.bodies["pose"][model.arrays.body_rows["carbody"], 3]
    roll = y[lay.position("frame", "roll")] - reference_roll
    arm = v.frame.cg_height - v.secondary.height  # spring height over the frame's centre
    return y[lay.position("frame", "y")] - roll * arm


def test_curve_lateral_forces_balance_centrifugal_load(steady_curve):
    """Steady curving: the lateral contact forces carry the uncompensated centrifugal load
    of the bogie and its car-body share, m (V² κ cos φ - g sin φ), less what the secondary
    lateral springs pass to the track-following car body (a model artefact: 2 k_y u_y for
    the frame's lateral offset u_y at the spring height, ~1 % here)."""
    model, samples = steady_curve
    ev = samples[-1]
    kappa, phi = ev.totals[K.G_KAPPA], ev.totals[K.G_PHI]
    g = G_STANDARD
    mass = 2 * model.vehicle.axle_load  # frame, wheelsets, axleboxes and car-body share
    load = mass * (model.speed**2 * kappa * math.cos(phi) - g * math.sin(phi))  # 21.8 kN
    expected = load + 2 * model.vehicle.secondary.ky * secondary_lateral_deflection(model, ev.y)
    assert abs(expected - load) < 0.02 * load
    fy = np.array([s.totals[K.G_FY] for s in samples[-10:]])
    assert np.ptp(fy) < 0.01 * load  # steady: the sum moves by < 1 % over the last 0.1 s
    # what is left of the transient after 1.5 s (the dampers still work): 0.3 %
    assert fy[-1] == pytest.approx(expected, rel=3e-3)


def test_curve_leading_outer_wheel_flanges(steady_curve):
    """Right-hand curve: the leading wheelset's outer (left) wheel runs in flange contact,
    its nose turned toward the outer rail (negative yaw to the track), the trailing
    wheelset much less attacking; the outer wheel's Y/Q stays below Nadal's limit."""
    model, samples = steady_curve
    ev = samples[-1]
    assert ev.contacts[0, 0, 1, K.C_N] > 10e3  # leading outer flange carries > 10 kN
    assert ev.contacts[0, 1, 1, K.C_N] == 0.0  # no flange contact on the inner rail
    aoa1, aoa2 = ev.wheelsets[0, K.S_AOA], ev.wheelsets[1, K.S_AOA]
    assert aoa1 < -2e-3  # attacking the outer rail by mrad
    assert aoa1 < aoa2
    # a nearly rigid bogie: the two wheelsets' angles differ by 2a/R = 10.2 mrad plus their
    # yaw against each other on the primary yaw stiffness 2 k_x d² = 63 MN m/rad; the
    # creep yaw moments (< 30 kN m: creep forces of ~15 kN on ±0.75 m) turn each by less
    # than 0.5 mrad (measured: +0.23 and -0.46 mrad against the frame): 1 mrad in all
    assert aoa2 - aoa1 == pytest.approx(2 * model.vehicle.semi_wheelbase / 250.0, abs=1e-3)
    Y, Q = ev.wheels[0, 0, K.W_Y], ev.wheels[0, 0, K.W_Q]
    # the rail pushes the flanging outer wheel toward the track centre (Y > 0), and it runs
    # safely: below Nadal's limit of its own flange contact angle and friction (1.3 here)
    beta, mu = ev.contacts[0, 0, 1, K.C_GAMMA], model.par[K.P_MU_FLANGE]
    assert 0.0 < Y / Q < nadal_limit(beta, mu)


def test_curve_friction_power_balances_traction_power(steady_curve):
    """Energy: in steady curving the friction power in all contacts equals the power the
    car body spends to move the bogie, -V ΣF_x - V κ ΣM_z (contact forces and yaw moment on
    the bogie about its centre); gravity and the centrifugal load do no work and the
    dampers are at rest. This ties the creepages (wheel and rail material velocities) to
    the points where the forces act."""
    model, samples = steady_curve
    ev = samples[-1]
    V, kappa = model.speed, ev.totals[K.G_KAPPA]
    traction = -V * ev.totals[K.G_FX] - V * kappa * ev.totals[K.G_MZ]
    # what the suspension still dissipates at the end of the transient: 0.5 %
    # (measured 0.09 %; a wrong rail velocity V (1 - κ y) or moment arm is > 1 %)
    assert ev.totals[K.G_POWER] == pytest.approx(traction, rel=5e-3)


def test_settled_start_is_where_the_dynamics_settle(steady_curve):
    """The quasi-static start (``initial_state``, settled) in the constant curve is the
    state the run from a centred start reaches after 1.5 s (29 m): the same lateral
    positions to 0.02 mm, angles of attack to 0.02 mrad, Y/Q of the flanging wheel to 1 %
    (what is left of the transient after 1.5 s: the yaw dampers still work, 0.6 %)."""
    _model, samples = steady_curve
    model = build_model(scenario_from_text(CURVE))
    ev = model.evaluate(0.0, initial_state(model, None))
    end = samples[-1]
    np.testing.assert_allclose(ev.wheelsets[:, K.S_YREL], end.wheelsets[:, K.S_YREL], atol=2e-5)
    np.testing.assert_allclose(ev.wheelsets[:, K.S_AOA], end.wheelsets[:, K.S_AOA], atol=2e-5)
    yq = [e.wheels[0, 0, K.W_Y] / e.wheels[0, 0, K.W_Q] for e in (ev, end)]
    assert yq[0] == pytest.approx(yq[1], rel=0.01)


def test_lateral_force_signs_in_a_right_curve(tmp_path):
    """Signs of the recorded lateral forces, from the physics of a right-hand curve with
    cant deficiency: the leading outer (left) wheel flanges against the left rail, whose
    flank faces the wheel, so the wheel pushes that rail outward, toward the left rail's
    field side: Y > 0 in the documented convention (+ toward the wheel's field side). The
    bogie's uncompensated centrifugal load points outward (-y), so the track-shift forces
    (+ toward +y, the right rail) are negative and together carry that load."""
    sc = scenario_from_text(CURVE.replace("{speed_kmh: 70}", "{speed_kmh: 70, duration_s: 0.05}"))
    path = tmp_path / "curve.h5"
    assert run_scenario(sc, path).status == "completed"
    res = load_results(path)
    assert res.attrs["layout_version"] == 3
    assert "criteria/wheelset1/guiding_force" not in res
    flange = res["contacts/wheelset1/left/flange/normal_force"]
    assert np.all(flange > 10e3)  # the leading outer wheel is in flange contact
    assert np.all(res["criteria/wheelset1/left/Y"] > 0.0)
    shift = np.array([res[f"criteria/wheelset{i}/track_shift_force"] for i in (1, 2)])
    assert np.all(shift[0] < 0.0)
    model = build_model(sc)
    g, V, kappa = G_STANDARD, model.speed, 1 / 250.0
    phi = math.asin(0.110 / 1.5)  # cant angle: 110 mm over the 1.5 m rail-centre distance
    load = 2 * model.vehicle.axle_load * (V * V * kappa * math.cos(phi) - g * math.sin(phi))
    # the sum is -load less the secondary springs' share to the track-following car body
    # (1 %, see test_curve_lateral_forces_balance_centrifugal_load): 2 %
    np.testing.assert_allclose(shift.sum(axis=0), -load, rtol=0.02)
    # and it is Y_right - Y_left of the wheels, by definition
    for i in (1, 2):
        y_l, y_r = res[f"criteria/wheelset{i}/left/Y"], res[f"criteria/wheelset{i}/right/Y"]
        np.testing.assert_allclose(shift[i - 1], y_r - y_l, rtol=1e-9, atol=1e-6)


def test_same_scenario_same_file(tmp_path):
    """Two runs of one scenario write identical data."""
    sc = scenario_from_text(
        """
type: run
vehicle: {wheelset: independent, flange: free}
track:
  - {type: tangent, length_m: 30}
run:
  speed_kmh: 60
  duration_s: 0.1
  initial: {wheelset_lateral_mm: [1.0, -1.0]}
  solver: {method: RK45, rtol: 1.0e-4, atol: 1.0e-6}
"""
    )
    paths = [tmp_path / "a.h5", tmp_path / "b.h5"]
    for p in paths:
        assert run_scenario(sc, p).status == "completed"
    with h5py.File(paths[0]) as a, h5py.File(paths[1]) as b:
        names = []
        a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
        assert len(names) > 200  # the whole layout, not an empty file
        for n in names:
            np.testing.assert_array_equal(a[n][()], b[n][()], err_msg=n)
        for k, v in a.attrs.items():
            if "wall" not in k and "real_time" not in k:
                assert b.attrs[k] == v, k
    res = load_results(paths[0])
    assert res.status == "completed"
    assert res.time[-1] == pytest.approx(0.1)


def _flanging_model():
    sc = straight_scenario("solid", 60.0, 0.0)
    model = build_model(sc)
    y = model.nominal_state()
    lay = model.layout
    y[lay.position("wheelset1", "y")], y[lay.position("wheelset1", "yaw")] = -7e-3, -0.015
    return model, static_state(model, y)


#: the stops hold for scipy's RK45 and the compiled methods (their stops are their own code;
#: RKC's dense output is its Hermite interpolant)
METHODS = ("RK45", "DOPRI5", "BS23", "RKC")


@pytest.mark.parametrize("method", METHODS)
def test_status_derailed_on_wheel_lift(method):
    """A wheel whose tread is off the rail beyond the threshold stops the run as derailed."""
    model, y0 = _flanging_model()
    lift = model.evaluate(0.0, y0).wheels[0, 0, K.W_LIFT]
    assert lift > 1e-5  # the climbing wheel's tread has left the rail
    res = simulate(model, y0, 0.1, wheel_lift_stop=0.5 * lift, **{**SOLVER, "method": method})
    assert res.status == "derailed"
    assert "wheelset1 left" in res.message


DERAIL = """
type: run
description: 150 km/h into a 50 m curve without cant (issue 9)
vehicle: {wheelset: solid, flange: fixed}
track:
  - {type: tangent, length_m: 10}
  - {type: curve, length_m: 40, radius_m: 50, direction: right}
run: {speed_kmh: 150, start_distance_m: 5, distance_m: 40, output_interval_s: OUT,
      solver: {method: METHOD}}
"""


def _derail(tmp_path, output_interval: float, method: str):
    sc = scenario_from_text(DERAIL.replace("OUT", str(output_interval)).replace("METHOD", method))
    path = tmp_path / f"derail_{output_interval:g}.h5"
    result = run_scenario(sc, path)
    return result, load_results(path)


@pytest.mark.parametrize("method", METHODS)
def test_derailment_stop_located_at_the_limit(tmp_path, method):
    """150 km/h into R = 50 m derails in 0.12 s. The stop is an event: the last recorded
    sample is where the largest wheel lift crosses the 5 mm limit (before issue 9 it was the
    next 5 ms output sample, at 25 mm), and its time does not depend on the output
    interval (a run sampled 50 times finer stops at the same time)."""
    limit = 0.005
    result, res = _derail(tmp_path, 0.005, method)
    assert result.status == res.status == "derailed"
    lift = np.array(
        [res[f"criteria/wheelset{i}/{side}/wheel_lift"] for i in (1, 2) for side in SIDES]
    ).max(axis=0)
    # brentq locates the time to 1e-12 s; at the lift rate there (5 m/s) that is 5e-12 m
    assert lift[-1] == pytest.approx(limit, abs=1e-9)
    assert np.all(lift[:-1] <= limit)  # every earlier sample is below the limit
    t_stop = res.time[-1]
    assert t_stop == pytest.approx(result.t_end, abs=0.0)
    assert 0.0 < t_stop - res.time[-2] < 0.005  # off the output grid
    assert f"lifted 5.000 mm (limit 5 mm) at t = {t_stop:.6f} s" in res.message
    fine, res_fine = _derail(tmp_path, 0.0001, method)
    assert fine.status == "derailed"
    # the same solver steps and the same root on their dense output: 1e-9 s covers brentq
    assert res_fine.time[-1] == pytest.approx(t_stop, abs=1e-9)
    assert res_fine["distance"][-1] == pytest.approx(res["distance"][-1], abs=1e-7)


def test_wheel_lift_from_the_last_call_or_a_new_evaluation():
    """Model.wheel_lift reuses the records of the right-hand side's last call only when it
    was at the same (t, y): equal to a fresh evaluation either way."""
    model, y = _flanging_model()
    model.rhs(0.0, y)
    fresh = model.evaluate(0.0, y).wheels[:, :, K.W_LIFT]
    np.testing.assert_array_equal(model.wheel_lift(0.0, y), fresh)
    other = y.copy()
    other[model.layout.position("wheelset1", "z")] += 1e-3  # 1 mm lower: the other lifts
    model.rhs(0.0, other)
    np.testing.assert_array_equal(model.wheel_lift(0.0, y), fresh)
    lift = model.wheel_lift(0.0, other)
    np.testing.assert_array_equal(lift, model.evaluate(0.0, other).wheels[:, :, K.W_LIFT])
    assert not np.array_equal(lift, fresh)


@pytest.mark.parametrize("method", METHODS)
def test_status_failed_on_blow_up(method):
    sc = straight_scenario("solid", 60.0, 2.0)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial)
    res = simulate(model, y0, 0.1, lateral_stop=1e-3, **{**SOLVER, "method": method})
    assert res.status == "failed"
    assert "lateral displacement" in res.message


@pytest.mark.parametrize("method", METHODS)
def test_status_interrupted_keeps_valid_file(tmp_path, method):
    """Ctrl-C between steps (DOPRI5: between its compiled blocks): the file holds everything
    up to there, status interrupted."""
    sc = straight_scenario("solid", 60.0, 1.0)
    solver = dataclasses.replace(sc.run.solver, method=method)
    sc = dataclasses.replace(sc, run=dataclasses.replace(sc.run, solver=solver))

    def interrupt(t, wall):
        if t > 0.02:
            raise KeyboardInterrupt

    res = run_scenario(sc, tmp_path / "i.h5", progress=interrupt)
    assert res.status == "interrupted"
    data = load_results(tmp_path / "i.h5")
    assert data.status == "interrupted"
    assert 0.02 <= data.time[-1] < 0.1
    assert data["bodies/wheelset1/y"].size == data.time.size
