"""The full vehicle: the Manchester benchmark passenger vehicle 1 (Iwnicki 1998), a car body on
two bogies with four wheelsets, every body in its own trajectory frame.

Static wheel loads from the masses, the steady-curving balance of the whole vehicle, the car
body's rigid modes against hand calculations, every element type's force on a displaced
body, the lateral bump stop, and left/right symmetry. Values from
``bogiesim/data/vehicles/manchester_vehicle1.yaml``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model, equilibrium_residual, initial_state
from bogiesim.simulation.simulate import simulate
from bogiesim.vehicle.parameters import G_STANDARD, load_vehicle

VEHICLE = "manchester_vehicle1"
CURVE = "- {type: curve, length_m: 200, radius_m: 250, direction: right, cant_mm: 110}"
TANGENT = "- {type: tangent, length_m: 100}"


def scenario(track: str = TANGENT, speed_kmh: float = 20.0, start: float = 40.0, **vehicle):
    design = {"wheelset": "solid", "flange": "fixed", **vehicle}
    return scenario_from_text(
        f"""
type: run
vehicle: {{parameters: {VEHICLE}, wheelset: {design["wheelset"]}, flange: {design["flange"]}}}
track:
  {track}
run: {{speed_kmh: {speed_kmh}, start_distance_m: {start}}}
"""
    )


def undamped():
    """Vehicle 1 with every damper removed (the modes' frequencies are then those of the
    stiffnesses and masses alone)."""
    v = load_vehicle(VEHICLE)
    primary = dataclasses.replace(v.primary, cx=0.0, cy=0.0, cz=0.0)
    yaw_damper = dataclasses.replace(v.secondary.yaw_damper, damping=0.0)
    secondary = dataclasses.replace(v.secondary, cy=0.0, cz=0.0, yaw_damper=yaw_damper)
    return dataclasses.replace(v, primary=primary, secondary=secondary)


@pytest.fixture(scope="module")
def straight():
    """The vehicle at rest in equilibrium on straight track (20 km/h)."""
    sc = scenario()
    model = build_model(sc)
    return model, initial_state(model, sc.run.initial)


def specific_force(model, y, body):
    """The forces and moments on a body over its mass and inertias (rhs accelerations less
    gravity and the frame's inertial terms, which vanish at rest on straight track)."""
    lay = model.layout
    d = model.rhs(0.0, y)
    return {dof: d[lay.velocity(body, dof)] for dof in lay.dofs(body)}


def test_static_wheel_loads_are_the_weight_shares(straight):
    """Every wheel carries an eighth of the vehicle's weight: (32000 + 2 x 2615 + 4 x 1813) kg
    g / 8 = 54.53 kN (the benchmark's static check; a cross-code comparison, UM against
    ADAMS/Rail, reports 54.4 kN)."""
    model, y = straight
    v = model.vehicle
    assert v.mass == 32000 + 2 * 2615 + 4 * 1813
    expected = v.mass * G_STANDARD / 8
    assert expected == pytest.approx(54.53e3, abs=10.0)
    Q = model.evaluate(0.0, y).wheels[:, :, K.W_Q]
    # the two-point tread contact of S1002 on UIC60 shifts ~1 N between axles through its
    # creep's pitch moment (as in the single bogie): 5e-5; the total is exact up to the
    # equilibrium residual (1e-4 of a wheel load over 8 wheels)
    np.testing.assert_allclose(Q, expected, rtol=5e-5)
    assert Q.sum() == pytest.approx(8 * expected, rel=2e-5)
    # within 0.3 % of the published cross-code figure (it rounds g and the masses)
    assert Q.mean() == pytest.approx(54.4e3, rel=3e-3)


def test_steady_curve_track_shift_forces_balance_the_uncompensated_load():
    """Steady curving in R = 250 m, cant 110 mm, 70 km/h: the track-shift forces of the four
    wheelsets together carry the whole vehicle's uncompensated centrifugal load,
    ΣH = -M (V² κ cos φ - g sin φ) (toward the outer rail, -y in a right curve): no body
    follows the track, so no constraint takes a share (the single bogie's track-following
    car body took 1.6 %). 0.5 % allows the leak of the longitudinal forces into the lateral
    balance through the frames' headings (Δθ = 0.038 rad between car body and bogies times
    the running resistance's ~2 kN: ~0.2 %) and the equilibrium residual. The settled start
    is that state; 0.3 s of running keeps it."""
    sc = scenario(CURVE, speed_kmh=70.0, start=60.0)
    model = build_model(sc)
    y = initial_state(model, sc.run.initial)
    assert equilibrium_residual(model, y)[0] < 1.0
    assert all(b.kind != "track" for b in model.topology.bodies)
    V, kappa, phi = model.speed, 1 / 250.0, math.asin(0.110 / 1.5)
    load = model.vehicle.mass * (V * V * kappa * math.cos(phi) - G_STANDARD * math.sin(phi))
    samples = []
    res = simulate(model, y, 0.3, output_interval=0.1, on_sample=samples.append)
    assert res.status == "completed", res.message
    for ev in samples:
        assert ev.wheelsets[:, K.S_H].sum() == pytest.approx(-load, rel=5e-3)
    # the leading wheelset of each bogie flanges on the outer (left) rail
    ev = samples[-1]
    assert ev.contacts[0, 0, 1, K.C_N] > 1e3 and ev.contacts[2, 0, 1, K.C_N] > 1e3
    # the car body's centre lies inside the curve: the chord between the bogie centres is
    # L^2 kappa / 2 = 0.18 m inside the centreline under the car body, less its outward
    # deflection on the secondary springs (the lateral bump stops then touch)
    lay = model.layout
    y_c = ev.y[lay.position("carbody", "y")]
    assert 0.10 < y_c < 9.5**2 / 2 / 250.0


def jacobian_modes(model, y, bodies):
    """Natural frequencies [Hz] and eigenvectors of the bodies' motion with every other
    degree of freedom held (central differences of the right-hand side, 1 µm / 1 µrad)."""
    lay = model.layout
    idx = [lay.position(b, d) for b in bodies for d in lay.dofs(b)]
    cols = idx + [lay.nq + i for i in idx]
    jac = np.zeros((len(cols), len(cols)))
    for j, c in enumerate(cols):
        h = 1e-6
        yp, ym = y.copy(), y.copy()
        yp[c] += h
        ym[c] -= h
        jac[:, j] = (model.rhs(0.0, yp)[cols] - model.rhs(0.0, ym)[cols]) / (2 * h)
    lam, vec = np.linalg.eig(jac)
    names = [f"{b}.{d}" for b in bodies for d in lay.dofs(b)]
    keep = lam.imag > 0
    return np.abs(lam[keep]) / (2 * math.pi), vec[: len(idx), keep], names


def _mode(freqs, vec, names, dof):
    """The lowest car-body mode whose largest car-body component is ``dof`` (a car-body mode:
    its car-body components reach 0.3 of its largest; the frames' own modes, 7-36 Hz, move
    the car body by less than 0.03)."""
    body = [i for i, n in enumerate(names) if n.startswith("carbody.")]
    for k in np.argsort(freqs):
        mag = np.abs(vec[:, k])
        if mag[body].max() >= 0.3 * mag.max() and names[body[int(np.argmax(mag[body]))]] == dof:
            return freqs[k], vec[:, k]
    raise AssertionError(f"no car-body mode led by {dof}")


def _two_mass(k_upper, k_lower, m_upper, m_lower, extra=0.0):
    """Lower natural frequency [Hz] of a mass m_upper on a spring k_upper on a mass m_lower
    on a spring k_lower to ground (extra: an added stiffness of the upper mass)."""
    kk = np.array([[k_upper + extra, -k_upper], [-k_upper, k_upper + k_lower]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([m_upper, m_lower]), kk)).real
    return math.sqrt(min(w2)) / (2 * math.pi)


def test_car_body_rigid_modes_against_hand_calculation():
    """Bounce, pitch, lower and upper sway of the car body (dampers removed, wheelsets held
    on the rails: their contact does not enter these modes), against the stiffnesses.

    Per bogie the car body's share rests on the two secondary springs (k2 = 2 k_sz), the
    frame (m_f) on its four primary springs (k1 = 4 k_pz):

    - bounce: the car body half (m_c/2) and a frame, a two-mass chain k2 - k1;
    - pitch: the same chain with the car body half's mass I_y / (2 L²) (L = 9.5 m) and its
      own pitch stiffness 4 k_sx d² - m_c g d (the longitudinal secondary springs d = 0.97 m
      below its centre of mass, and the gravitational stiffness of the preloaded springs);
    - sway (both bogies in phase): car body y_c, φ_c and frame y_f, φ_f with
      K = 2 k_sy a aᵀ (a: the secondary lateral deflection y_c - d φ_c - y_f + d_f φ_f),
      (2 k_sz b² + k_ar)(φ_c - φ_f)², 4 k_py (y_f - d_p φ_f)², 4 k_pz b_p² φ_f², and the
      gravitational stiffnesses a_z F_z of every preload (z down; -m_c g d / 2 on the car
      body, m_c g d_f / 2 - (m_f + m_c/2) g d_p on the frame, d_f < 0 above it): the moment
      of a preload F at an arm a that turns by φ is (φ × a) × F; lower sway the mode of
      mostly y_c, upper sway of mostly φ_c.

    The model's modes are those of exactly these linear terms: 1e-4 covers the
    finite-difference Jacobian; pitch 5e-4, as the frames' longitudinal compliance (4 k_sx
    against 4 k_px, 0.5 %) in series with the 0.2 % pitch term is left out."""
    sc = scenario()
    v = undamped()
    model = build_model(sc, vehicle=v)
    y = initial_state(model, sc.run.initial)
    freqs, vec, names = jacobian_modes(model, y, ["carbody", "frame1", "frame2"])
    g, cb, fr, pr, se = G_STANDARD, v.carbody, v.frame, v.primary, v.secondary
    L = v.semi_bogie_spacing
    zc, zs, zf, zp = -cb.cg_height, -se.height, -fr.cg_height, -pr.height
    d, d_f, d_p = zs - zc, zs - zf, zp - zf
    k2, k1 = 2 * se.kz, 4 * pr.kz
    bounce = _two_mass(k2, k1, cb.mass / 2, fr.mass)
    pitch_extra = (4 * se.kx * d**2 - cb.mass * g * d) / (2 * L * L)
    pitch = _two_mass(k2, k1, cb.Iyy / (2 * L * L), fr.mass, pitch_extra)
    a = np.array([1.0, -d, -1.0, d_f])
    r = np.array([0.0, 1.0, 0.0, -1.0])
    p = np.array([0.0, 0.0, 1.0, -d_p])
    kk = 2 * se.ky * np.outer(a, a) + (2 * se.kz * se.semi_spacing**2 + se.anti_roll) * np.outer(
        r, r
    )
    kk += 4 * pr.ky * np.outer(p, p)
    kk[3, 3] += 4 * pr.kz * pr.semi_spacing**2
    # gravitational stiffness a_z F_z of the preloads (z down, F on the body): the car body's
    # secondary points d below it carry -m_c g / 4 each; the frame's secondary points at
    # d_f (above it, < 0) +m_c g / 4, its primary points d_p below it -(m_f + m_c/2) g / 4
    kk[1, 1] += d * (-cb.mass * g / 2)
    kk[3, 3] += d_f * (cb.mass * g / 2) + d_p * (-(fr.mass + cb.mass / 2) * g)
    mm = np.diag([cb.mass / 2, cb.Ixx / 2, fr.mass, fr.Ixx])
    sway = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(mm, kk)).real)) / (2 * math.pi)
    assert _mode(freqs, vec, names, "carbody.z")[0] == pytest.approx(bounce, rel=1e-4)
    assert _mode(freqs, vec, names, "carbody.pitch")[0] == pytest.approx(pitch, rel=5e-4)
    lower, shape_l = _mode(freqs, vec, names, "carbody.y")
    upper, shape_u = _mode(freqs, vec, names, "carbody.roll")
    assert lower == pytest.approx(sway[0], rel=1e-4)
    assert upper == pytest.approx(sway[1], rel=1e-4)
    # lower sway rolls about a centre below the centre of mass (y and roll in phase with
    # the right side down for +y: roll < 0 ... the ratio's sign), upper sway above it
    i_y, i_roll = names.index("carbody.y"), names.index("carbody.roll")
    assert np.sign((shape_l[i_roll] / shape_l[i_y]).real) != np.sign(
        (shape_u[i_roll] / shape_u[i_y]).real
    )
    # the published order of magnitude for a passenger coach: 0.5-1.5 Hz
    assert 0.5 < lower < bounce < upper < pitch < 1.5


def test_suspension_forces_on_displaced_bodies(straight):
    """Each element type against Hooke's law by hand, one body displaced from equilibrium,
    the others held (differences of the right-hand side):

    - linear springs: frame1 down by δ: m_f Δz̈ = -(4 k_pz + 2 k_sz) δ (primary to its two
      wheelsets, secondary to the car body);
    - linear dampers: frame1 moving down at w: m_f Δz̈ = -(4 c_pz + 2 c_sz) w;
    - rotational element (anti-roll bars), springs and the preloads' gravitational
      stiffness: car body rolled by φ: I_x Δφ̈ = -(2 k_ar + 4 k_sz b² + 4 k_sy d² - m_c g d) φ;
    - blow-off law (yaw dampers): car body yawing at ω: the four dampers at y = ±1.3 m each
      give F = -F_b tanh(c v / F_b) with v = ∓1.3 ω, the lateral dampers at x = ±L
      -c_sy L ω each: I_z Δψ̈ = -4 (1.3 F_b tanh(1.3 c ω / F_b) + c_sy L² ω).
    """
    model, y0 = straight
    v, lay = model.vehicle, model.layout
    pr, se, cb, fr = v.primary, v.secondary, v.carbody, v.frame
    base = model.rhs(0.0, y0)

    def delta(body, dof, value, rate=False, accel=None):
        y = y0.copy()
        y[(lay.velocity if rate else lay.position)(body, dof)] += value
        i = lay.velocity(body, accel or dof)
        return model.rhs(0.0, y)[i] - base[i]

    dz = 1e-3
    expected = -(4 * pr.kz + 2 * se.kz) * dz / fr.mass
    # the wheelsets are held, the frame's own pitch and x do not couple to z: exact to
    # the finite difference's round-off (1e-9)
    assert delta("frame1", "z", dz) == pytest.approx(expected, rel=1e-9)
    w = 0.01
    assert delta("frame1", "z", w, rate=True) == pytest.approx(
        -(4 * pr.cz + 2 * se.cz) * w / fr.mass, rel=1e-9
    )
    phi = 1e-3
    d = cb.cg_height - se.height
    k_roll = 2 * se.anti_roll + 4 * se.kz * se.semi_spacing**2 + 4 * se.ky * d * d
    k_roll -= cb.mass * G_STANDARD * d
    # linear in φ except the second-order terms of the preload's moment (1e-3 of φ): 1e-6
    assert delta("carbody", "roll", phi) == pytest.approx(-k_roll * phi / cb.Ixx, rel=1e-6)
    yd = se.yaw_damper
    L = v.semi_bogie_spacing
    for omega in (1e-3, 0.05):  # linear, then far beyond the blow-off force (c v = 13 kN)
        force = yd.blow_off * math.tanh(yd.damping * yd.semi_spacing * omega / yd.blow_off)
        moment = -4 * (yd.semi_spacing * force + se.cy * L * L * omega)
        assert delta("carbody", "yaw", omega, rate=True) == pytest.approx(moment / cb.Izz, rel=1e-9)


def test_bump_stop_engages_past_its_clearance_with_its_table_force(straight):
    """The car body moved laterally by δ relative to both bogie frames (straight track, at
    rest): the four secondary springs give 4 k_sy δ; beyond the 25 mm clearance each of the
    two lateral bump stops adds its table force (linear between the table's points), and
    nothing inside it."""
    model, y0 = straight
    v, lay = model.vehicle, model.layout
    bs, se, cb = v.secondary.bump_stop, v.secondary, v.carbody
    i = lay.position("carbody", "y")
    base = model.rhs(0.0, y0)[lay.velocity("carbody", "y")]
    for d in (0.020, 0.025, 0.0275, 0.040, 0.062):
        y = y0.copy()
        y[i] += d
        force = cb.mass * (model.rhs(0.0, y)[lay.velocity("carbody", "y")] - base)
        table = float(np.interp(d, bs.displacement, bs.force, left=0.0))
        # the car body's centre moves by d; its roll stays: the bump stops' points move d
        assert force == pytest.approx(-4 * se.ky * d - 2 * table, rel=1e-9, abs=1e-6)
        if d <= bs.clearance:
            assert table == 0.0


def _mirror(model, y):
    """The mirror image about the track's x-z plane: y, roll, yaw change sign, left <-> right."""
    m = y.copy()
    lay = model.layout
    for body in lay.body_names:
        for dof in ("y", "roll", "yaw"):
            if dof in lay.dofs(body):
                for i in (lay.position(body, dof), lay.velocity(body, dof)):
                    m[i] *= -1
    for iw in range(len(model.wheelsets)):
        for name in lay.parts:
            if name.startswith("left_"):
                i, j = lay.spin(iw, name), lay.spin(iw, "right_" + name[len("left_") :])
                m[i], m[j] = y[j], y[i]
    return m


@pytest.mark.parametrize("wheelset,flange", [("solid", "fixed"), ("independent", "free")])
def test_left_right_symmetry(wheelset, flange):
    """The mirrored state gives the mirrored derivative on straight track: every body, every
    element and the four wheelsets' contacts, to round-off."""
    sc = scenario(wheelset=wheelset, flange=flange)
    model = build_model(sc)
    y = initial_state(model, sc.run.initial)
    rng = np.random.default_rng(2)
    nq, spin0 = model.layout.nq, model.layout.spin0
    y[:nq] += 1e-4 * rng.standard_normal(nq)  # an arbitrary displaced, moving state
    y[nq:spin0] += 1e-3 * rng.standard_normal(nq)
    y[spin0:] += 0.05 * rng.standard_normal(y.size - spin0)
    d = model.rhs(0.0, y)
    dm = model.rhs(0.0, _mirror(model, y))
    # the search and FASTSIM treat both sides with mirrored formulas: round-off of the
    # largest term (1e-9)
    np.testing.assert_allclose(_mirror(model, d), dm, atol=1e-9 * np.max(np.abs(d)))


@pytest.mark.slow
def test_start_sweep_vehicle_curve_r250():
    """scenarios/vehicle_curve_R250.yaml from every 10 m of its track (the car body's centre
    from the tangent through the cant run-out into the curve; its trailing half on the
    straight track held before the start): an accepted equilibrium, rolling wheels, every
    wheel loaded, and the wheel loads carrying the weight and centrifugal load normal to
    the canted track under each body."""
    from pathlib import Path

    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import SPIN_PLAUSIBLE

    base = load_scenario(
        Path(__file__).resolve().parents[2] / "scenarios" / "vehicle_curve_R250.yaml"
    )
    for start in np.arange(0.0, 100.0, 10.0):
        sc = dataclasses.replace(base, run=dataclasses.replace(base.run, start_distance=start))
        model = build_model(sc)
        y = initial_state(model, sc.run.initial)
        ratio, dof = equilibrium_residual(model, y)
        assert ratio < 1.0, f"start {start:g} m: {dof} residual {ratio:.3g}"
        spin0 = model.layout.spin0
        assert np.all(np.abs(y[spin0:] * model.r0 / model.speed - 1.0) < SPIN_PLAUSIBLE)
        ev = model.evaluate(0.0, y)
        Q = ev.wheels[:, :, K.W_Q]
        assert np.all(Q > 0.5 * model.wheel_load) and np.all(Q < 1.5 * model.wheel_load)
        # each body's weight and centrifugal load normal to its own track (the frames'
        # and wheelsets' cants differ from the car body's in the run-out); what the
        # frames' relative roll turns of the lateral forces into Q: 2e-3
        V = model.speed
        normal = 0.0
        for b in model.topology.bodies:
            s_b = start + b.frame_x
            kappa, phi = float(model.track.curvature(s_b)), float(model.track.cant_angle(s_b))
            normal += b.mass * (G_STANDARD * math.cos(phi) + V * V * kappa * math.sin(phi))
        assert Q.sum() == pytest.approx(normal, rel=2e-3)


def test_ride_accelerations_in_a_steady_curve(tmp_path):
    """Steady curving: the car body at rest in its frame reads the specific force
    (0, -g_y, -g_z) of its frame (g_y = -a_u, the uncompensated acceleration), turned into
    its rolled axes: lateral a_u - φ g_z (its outward roll φ < 0 adds to it), vertical
    g - g_z + φ g_y; the same over both bogies (no angular acceleration)."""
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    sc = dataclasses.replace(
        scenario(CURVE, speed_kmh=70.0, start=60.0),
    )
    sc = dataclasses.replace(sc, run=dataclasses.replace(sc.run, duration=0.1))
    path = tmp_path / "ride.h5"
    assert run_scenario(sc, path).status == "completed"
    res = load_results(path)
    V, kappa, phi, g = 70 / 3.6, 1 / 250.0, math.asin(0.110 / 1.5), G_STANDARD
    gy = g * math.sin(phi) - V * V * kappa * math.cos(phi)
    gz = g * math.cos(phi) + V * V * kappa * math.sin(phi)
    roll = res["bodies/carbody/roll"][-1]
    assert roll < -5e-3  # rolled outward (to the left, the outer rail)
    for point in ("centre", "bogie1", "bogie2"):
        lat, ver = (
            res[f"ride/carbody/{point}/lateral"][-1],
            res[f"ride/carbody/{point}/vertical"][-1],
        )
        # the state is the settled one: its residual accelerations are 1e-4 of a wheel load
        # over the car body's mass (2e-4 m/s^2)
        assert lat == pytest.approx(-gy - roll * gz, abs=1e-3)
        assert ver == pytest.approx(g - gz + roll * gy, abs=1e-3)
    assert res.units("ride/carbody/centre/lateral") == "m/s^2"


def test_ride_acceleration_is_the_car_body_motion(tmp_path):
    """On straight irregular track the recorded lateral ride acceleration at the car body's
    centre is its lateral acceleration less the gravity its roll turns into the lateral
    axis, y_dd - g phi (a roll phi > 0 tilts the body's y axis down: an accelerometer at
    rest reads -g phi): against the second central difference of the recorded y (5 ms
    samples; 8e-5 m/s^2 from the in-memory states: 2e-4 m/s^2 of the 0.04 m/s^2 reached in
    0.6 s of running)."""
    from pathlib import Path

    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    base = load_scenario(
        Path(__file__).resolve().parents[2] / "scenarios" / "vehicle_straight_irregular.yaml"
    )
    sc = dataclasses.replace(base, run=dataclasses.replace(base.run, distance=None, duration=0.6))
    path = tmp_path / "irregular.h5"
    assert run_scenario(sc, path).status == "completed"
    res = load_results(path)
    t, y, roll = res.time, res["bodies/carbody/y"], res["bodies/carbody/roll"]
    dt = t[1] - t[0]
    acc = (y[2:] - 2 * y[1:-1] + y[:-2]) / dt**2
    ride = res["ride/carbody/centre/lateral"][1:-1]
    expected = acc - G_STANDARD * roll[1:-1]
    assert np.max(np.abs(ride)) > 5e-3  # the irregularities move the car body
    np.testing.assert_allclose(ride, expected, atol=2e-4)


def test_result_file_plot_and_compare_of_both_kinds(tmp_path):
    """A full vehicle's result file has every body (car body, two frames, four wheelsets,
    eight axleboxes), the per-wheel criteria of all four wheelsets and the ride channels;
    `plot` draws its figures (ride and bodies included) and `compare` overlays it with a
    single bogie's file."""
    from bogiesim.plots.results import compare_figures, standard_figures
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    vehicle = dataclasses.replace(
        scenario(), run=dataclasses.replace(scenario().run, duration=0.02)
    )
    single = scenario_from_text(
        "type: run\ntrack: [{type: tangent, length_m: 60}]\n"
        "run: {duration_s: 0.02, start_distance_m: 20}\n"
    )
    files = []
    for name, sc in (("vehicle", vehicle), ("single", single)):
        assert run_scenario(sc, tmp_path / f"{name}.h5").status == "completed"
        files.append(load_results(tmp_path / f"{name}.h5"))
    res = files[0]
    assert set(res["bodies"]) == {
        "carbody", "frame1", "frame2", *(f"wheelset{i}" for i in range(1, 5)),
        *(f"axlebox{i}" for i in range(1, 9)),
    }  # fmt: skip
    assert res.attrs["layout_version"] == 3
    for i in range(1, 5):
        assert (
            f"criteria/wheelset{i}/left/Y_Q" in res
            and f"criteria/wheelset{i}/track_shift_force" in res
        )
    assert set(res["ride"]["carbody"]) == {"centre", "bogie1", "bogie2"}
    assert "ride" not in files[1] and set(files[1]["bodies"]) >= {"frame", "wheelset1", "wheelset2"}
    names = {p.name for p in standard_figures(res, tmp_path / "plots")}
    assert {"ride.png", "bodies.png", "wheel_forces.png", "y_q.png"} <= names
    assert "ride.png" not in {p.name for p in standard_figures(files[1], tmp_path / "plots1")}
    names = {p.name for p in compare_figures(files, ["vehicle", "bogie"], tmp_path / "cmp")}
    assert {"compare_lateral.png", "compare_ride.png"} <= names
