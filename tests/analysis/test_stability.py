"""Linear stability: eigenvalues of the linearised bogie against closed-form physics.

Oracles: a mass-spring-damper and a free mass (exact eigenvalues); the frame on its
suspension with the wheelsets held (eigenvalues of hand-assembled mass, damping and
stiffness matrices); Klingel's and the rigid bogie's kinematic wavelengths; a time
simulation of the same model at the linear critical speed (neither growth nor decay);
the absence of a kinematic mode on independently rotating wheels.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bogiesim.analysis import stability as st
from bogiesim.analysis.bifurcation import leading_lateral
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.geometry import rigid_contact
from bogiesim.contact.hertz import hertz
from bogiesim.contact.kalker import kalker_coefficients
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.model import build_model, static_state
from bogiesim.simulation.simulate import simulate
from bogiesim.vehicle.parameters import load_vehicle


def straight(
    wheel: str = "S1002", wheelset: str = "solid", creep: str = "fastsim", normal: str = "hertz"
):
    """The bogie on tangent track. Hertz by default: the linear-stability figures below are
    Hertz's (docs/stability.md); the strip model's dynamics grid biases the small-amplitude
    conicity (tests/contact/test_strip_contact.py, the cone's conicity) and is not used here."""
    return scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: {wheelset}, flange: fixed}}
profiles: {{wheel: {wheel}}}
contact: {{model: {creep}, normal: {normal}}}
track:
  - {{type: tangent, length_m: 1000}}
"""
    )


def reference_kinematic_mode(scenario, vehicle=None):
    lo = st.linearise(scenario, st.REFERENCE_SPEEDS[0], vehicle=vehicle)
    hi = st.linearise(scenario, st.REFERENCE_SPEEDS[1], vehicle=vehicle)
    return st.kinematic_mode(lo, hi)


# --------------------------------------------------------------------------- modes_of
def test_modes_of_exact_oscillator_and_free_mass():
    """x'' + 2ζω x' + ω² x = 0 with ζ = 0.1, ω = 10 rad/s has λ = -ζω ± iω√(1-ζ²); a free
    mass (y'' = 0) has a double zero root, reported as rigid and ordered last."""
    zeta, omega = 0.1, 10.0
    jac = np.zeros((4, 4))
    jac[0, 2] = jac[1, 3] = 1.0
    jac[2, 0], jac[2, 2] = -(omega**2), -2 * zeta * omega
    info = st.StateInfo(("body.x", "body.y", "d.body.x", "d.body.y"))
    modes = st.modes_of(jac, info)
    osc = modes[0]
    assert osc.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert osc.frequency == pytest.approx(omega * math.sqrt(1 - zeta**2) / (2 * math.pi))
    assert osc.dominant_dof == "body.x" and osc.group == "longitudinal"
    assert all(m.rigid for m in modes[1:]) and len(modes) == 3


# --------------------------------------------------------------------------- suspension
def _frame_on_suspension(v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping and stiffness matrices of the frame, coordinates (x, y, z, roll, pitch,
    yaw), with the wheelsets and the car body fixed, assembled by hand from the vehicle file.

    Every spring/damper element at arm r from the frame's centre of mass (z down) moves by
    u = q + θ × r, i.e. u = T q with
        T = [[1, 0, 0, 0, r_z, -r_y], [0, 1, 0, -r_z, 0, r_x], [0, 0, 1, r_y, -r_x, 0]],
    and contributes Tᵀ diag(k_x, k_y, k_z) T (and the same with its dampers). Elements
    (docs/dynamics.md): four primary axleboxes at (±a, ±d_p, h_f − h_p), two secondary
    springs at (0, ±d_s, h_f − h_s) with lateral and vertical dampers, the anti-roll bar on
    roll, two longitudinal yaw dampers at (0, ±d_yd, h_f − h_s) (the model puts them at the
    secondary height; linear slope c at zero velocity). The lateral bump stop (25 mm
    clearance) is open.
    """
    pr, se, fr = v.primary, v.secondary, v.frame
    a, hf = v.semi_wheelbase, fr.cg_height

    def element(r, k):
        rx, ry, rz = r
        T = np.array([[1, 0, 0, 0, rz, -ry], [0, 1, 0, -rz, 0, rx], [0, 0, 1, ry, -rx, 0]])
        return T.T @ np.diag(k) @ T

    K = np.zeros((6, 6))
    C = np.zeros((6, 6))
    for x in (a, -a):
        for y in (pr.semi_spacing, -pr.semi_spacing):
            r = (x, y, hf - pr.height)
            K += element(r, (pr.kx, pr.ky, pr.kz))
            C += element(r, (pr.cx, pr.cy, pr.cz))
    for sg in (1.0, -1.0):
        r = (0.0, sg * se.semi_spacing, hf - se.height)
        K += element(r, (se.kx, se.ky, se.kz))
        C += element(r, (0.0, se.cy, se.cz))
        C += element((0.0, sg * se.yaw_damper.semi_spacing, hf - se.height),
                     (se.yaw_damper.damping, 0.0, 0.0))  # fmt: skip
    K[3, 3] += se.anti_roll
    M = np.diag([fr.mass, fr.mass, fr.mass, fr.Ixx, fr.Iyy, fr.Izz])
    return M, C, K


def test_suspension_modes_with_wheelsets_held_match_hand_calculation():
    """The frame block of the Jacobian (wheelsets held: no contact) has the eigenvalues of
    the hand-assembled M, C, K; bounce and yaw, decoupled by symmetry, also in closed form:
    ω² = k/m, ζ = c / (2 √(k m)) with k_z = 4 k_pz + 2 k_sz and
    k_ψ = 4 (k_px d_p² + k_py a²) + 2 k_sx d_s², c_ψ = 4 (c_px d_p² + c_py a²) + 2 c_yd d_yd²."""
    v = load_vehicle()
    analysis = st.linearise(straight(), 30.0)
    modes = st.held_modes(analysis, ["frame"])
    got = np.sort_complex(np.array([m.eigenvalue for m in modes if m.eigenvalue.imag > 0]))
    M, C, K = _frame_on_suspension(v)
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    want = np.sort_complex(lam[lam.imag > 0])
    # the suspension is linear (the yaw damper's tanh is linear to 1e-8 at the 1e-5 m/s
    # step): only round-off of the central differences remains, ~1e-8 relative
    np.testing.assert_allclose(got, want, rtol=1e-6)
    pr, se, fr = v.primary, v.secondary, v.frame
    a, yd = v.semi_wheelbase, se.yaw_damper
    kz, cz = 4 * pr.kz + 2 * se.kz, 4 * pr.cz + 2 * se.cz
    kpsi = 4 * (pr.kx * pr.semi_spacing**2 + pr.ky * a**2) + 2 * se.kx * se.semi_spacing**2
    cpsi = 4 * (pr.cx * pr.semi_spacing**2 + pr.cy * a**2) + 2 * yd.damping * yd.semi_spacing**2
    for k, c, m, dof in ((kz, cz, fr.mass, "frame.z"), (kpsi, cpsi, fr.Izz, "frame.yaw")):
        mode = next(md for md in modes if md.dominant_dof == dof)
        assert abs(mode.eigenvalue) == pytest.approx(math.sqrt(k / m), rel=1e-6)
        assert mode.damping_ratio == pytest.approx(c / (2 * math.sqrt(k * m)), rel=1e-6)


# --------------------------------------------------------------------------- linearisation
def test_halving_the_step_leaves_the_hunting_eigenvalue():
    """S1002 on UIC60 (the non-smooth contact geometry, the worst case) at 80 m/s: halving
    every finite-difference step changes the hunting eigenvalue by less than 1e-3 of |λ|
    and its real part by less than 0.01 1/s, which moves the critical speed by < 0.1 m/s
    (dRe λ/dV ≈ 0.1 1/s per m/s there). Measured: 6e-5 and 8e-4 1/s."""
    sc = straight()
    ref = reference_kinematic_mode(sc)
    full, _ = st.follow(ref, st.linearise(sc, 80.0))
    half, _ = st.follow(ref, st.linearise(sc, 80.0, step_scale=0.5))
    assert abs(half.eigenvalue - full.eigenvalue) < 1e-3 * abs(full.eigenvalue)
    assert abs(half.eigenvalue.real - full.eigenvalue.real) < 0.01


@pytest.mark.parametrize("normal", ["hertz", "kik_piotrowski"])
def test_equilibrium_is_centred_and_balanced(normal):
    """The equilibrium of the symmetric bogie on straight track is centred (mirror
    symmetry: lateral positions, rolls and yaws zero to 1e-9 m, rad) with accelerations
    below 1e-4 m/s² (static_state's own criterion)."""
    analysis = st.linearise(straight(normal=normal), 50.0)
    names = analysis.names
    for i in analysis.info.positions:
        if names[i].rsplit(".", 1)[1] in ("y", "roll", "yaw"):
            assert abs(analysis.equilibrium[i]) < 1e-9, names[i]
    assert analysis.residual < 1e-4


# --------------------------------------------------------------------------- Klingel / Wickens
def _test_vehicle(stiffness_factor: float):
    """The paper's bogie with its primary kx, ky scaled by ``stiffness_factor`` (wheelset
    yaw stiffness 2 k_px d_p², lateral 2 k_py) and no dampers; the secondary springs to the
    car body, which follows the track and so acts as ground, cut to 10 kN/m (the static
    solve needs some longitudinal restraint) and its yaw dampers removed."""
    v = load_vehicle()
    pr = dataclasses.replace(
        v.primary, kx=v.primary.kx * stiffness_factor, ky=v.primary.ky * stiffness_factor,
        cx=0.0, cy=0.0,
    )  # fmt: skip
    yd = dataclasses.replace(v.secondary.yaw_damper, damping=0.0)
    se = dataclasses.replace(v.secondary, kx=1e4, ky=1e4, cy=0.0, yaw_damper=yd)
    return dataclasses.replace(v, primary=pr, secondary=se)


def test_kinematic_wavelength_between_klingel_and_rigid_bogie():
    """Conical wheels (1:40) on UIC60 1:40 with linear (Kalker) creep. At low speed the
    kinematic wavelength lies between Klingel's free wheelset, L_w = 2π √(r0 e0 / λ), and
    the rigid bogie's, approaching it as the primary stiffness grows.

    λ is the conicity the wheelset sees, Δr/2y of the rigid contact geometry (0.02564 for
    the 1:40 cone: the roll moves the contact points, see quasi_linear_scenario). Rigid
    bogie (Wickens, Fundamentals of Rail Vehicle Dynamics, 2003, ch. 2), massless at
    V → 0: lateral creep balance gives ẏ = V ψ; the yaw balance of the longitudinal creep
    moments 2 f11 e0 (e0 ψ̇/V + λ y / r0) and of the lateral creep forces at ±a,
    2 f22 a² ψ̇ / V per wheelset pair, gives (f11 e0² + f22 a²) ψ̇ = −f11 e0 λ V y / r0,
    hence L_b = L_w √(1 + (f22/f11)(a/e0)²). Wickens writes it with f11 = f22; Kalker's
    coefficients at this patch differ (a/b = 1.33: C22/C11 = 0.91), which moves L_b by 3 %,
    so the test uses the ratio.

    Tolerance 2 % on the textbook values: the roll φ = λ y / e0 moves the contact point
    laterally by r0 φ, so the lateral creepage is (1 + ε) ẏ/V − ψ with ε = r0 λ / e0 =
    1.6 %, which lengthens L_w by √(1 + ε) (0.8 %) and L_b by √((1 + ε)(1 + (1 + ε) q)/(1 +
    q)), q = (f22/f11)(a/e0)² (1.4 %); the residual springs (primary at the free end,
    10 kN/m to the car body) against the creep forces f p ~ 2e6 N give 0.5 %; inertia and
    dampers at 1 m/s 0.3 %; gravitational stiffness and spin creep 0.1 % each. With the
    roll term in the oracle the rest is 0.5 %, the second tolerance. Measured: +0.8 % (free)
    and +1.6 % (rigid) on the textbook values, 0.0 % and +0.2 % with the roll term.
    """
    sc = straight("cone_1_40", creep="linear")
    geom = build_contact_geometry("cone_1_40", "UIC60", sc.profiles.track_assembly())
    p = rigid_contact(geom, 0.0).main_point("right")
    e0, r0 = p.track_y, p.rolling_radius
    dy = 1e-3
    conicity = (
        rigid_contact(geom, dy).main_point("right").rolling_radius
        - rigid_contact(geom, dy).main_point("left").rolling_radius
    ) / (2 * dy)
    assert conicity == pytest.approx(0.02564, abs=1e-5)
    a, b, *_ = hertz(67.7e3, p.A, p.B)  # a/b depends only on A/B, not on the load
    c11, c22, *_ = kalker_coefficients(a, b, 0.28)
    q = (c22 / c11) * (load_vehicle().semi_wheelbase / e0) ** 2
    L_w = 2 * math.pi * math.sqrt(r0 * e0 / conicity)
    L_b = L_w * math.sqrt(1 + q)
    eps = r0 * conicity / e0
    L_w_roll = L_w * math.sqrt(1 + eps)
    L_b_roll = L_w * math.sqrt((1 + eps) * (1 + (1 + eps) * q))
    wavelengths = []
    for factor in (1e-4, 1e-2, 1e-1, 1.0, 1e3):
        mode = reference_kinematic_mode(sc, _test_vehicle(factor))
        assert mode is not None
        wavelengths.append(st.REFERENCE_SPEEDS[0] / mode.frequency)
    L = np.array(wavelengths)
    assert L[0] == pytest.approx(L_w, rel=0.02)
    assert L[-1] == pytest.approx(L_b, rel=0.02)
    assert np.all(np.diff(L) > 0.0)  # stiffer primary, longer wavelength
    assert np.all((L > 0.98 * L_w) & (L < 1.02 * L_b))
    assert L[0] == pytest.approx(L_w_roll, rel=0.005)
    assert L[-1] == pytest.approx(L_b_roll, rel=0.005)


# --------------------------------------------------------------------------- critical speed
def _growth_rate(scenario, speed: float, t_end: float) -> float:
    """Growth rate [1/s] of the leading wheelset's lateral peaks after 1 s (a log fit)."""
    model = build_model(st.with_speed(scenario, speed))
    y0 = model.nominal_state()
    j = leading_lateral(model.layout.names())
    y0[j] = 1e-3
    rows = []
    res = simulate(model, static_state(model, y0), t_end, output_interval=0.002,
                   on_sample=lambda ev: rows.append((ev.t, ev.y[j])))  # fmt: skip
    assert res.status == "completed", res.message
    t, y = np.array(rows).T
    k = np.nonzero((np.abs(y[1:-1]) > np.abs(y[:-2])) & (np.abs(y[1:-1]) >= np.abs(y[2:])))[0] + 1
    k = k[t[k] > 1.0]
    return float(np.polyfit(t[k], np.log(np.abs(y[k])), 1)[0])


@pytest.mark.slow
def test_linear_critical_speed_is_where_a_simulation_neither_grows_nor_decays():
    """Cone 1:40 with linear creep (geometry and creep linear: the eigenvalues are the
    small-amplitude truth). Simulations from a 1 mm disturbance at V_c (1 ± 3 %) decay
    and grow at the eigenvalue's rate, and the zero of their growth rate, interpolated, is V_c.

    Tolerance: the peak fit after 1 s (faster modes gone: the next lateral mode has
    ζ ω > 5 1/s) measures the rate within 3e-4 1/s (measured); 3e-3 1/s is allowed. At the
    slope of the rate there (0.014 1/s per m/s), with both ends in error, that is
    2 × 3e-3 / 0.014 ≈ 0.4 m/s on V_c, plus the error of interpolating the eigenvalue's rate
    linearly over the ±3 % (computed below, a few mm/s).
    """
    sc = straight("cone_1_40", creep="linear")
    sweep = st.linear_sweep(sc, [60.0, 100.0, 140.0])
    vc, ref = sweep.critical_speed, sweep.critical_mode
    assert vc is not None and 110.0 < vc < 140.0
    speeds = (0.97 * vc, 1.03 * vc)
    sim = [_growth_rate(sc, v, 6.0) for v in speeds]
    eig = [st.follow(ref, st.linearise(sc, v))[0].eigenvalue.real for v in speeds]
    assert sim[0] < 0.0 < sim[1]
    np.testing.assert_allclose(sim, eig, atol=3e-3)
    v_sim = speeds[0] - sim[0] * (speeds[1] - speeds[0]) / (sim[1] - sim[0])
    v_eig = speeds[0] - eig[0] * (speeds[1] - speeds[0]) / (eig[1] - eig[0])
    slope = (eig[1] - eig[0]) / (speeds[1] - speeds[0])
    assert abs(v_sim - vc) <= 2 * 3e-3 / slope + abs(v_eig - vc)


@pytest.mark.slow
def test_fastsim_and_linear_creep_agree_on_the_cone():
    """FASTSIM in full adhesion is Kalker's linear theory (to its discretisation): on the
    1:40 cone, whose small contact angle leaves a spin creepage of only sin γ / r0 =
    0.054 1/m at the equilibrium, the two creep models give the same critical speed within
    1 % (measured 0.3 %)."""
    linear = st.linear_sweep(straight("cone_1_40", creep="linear"), [100.0, 140.0])
    fastsim = st.linear_sweep(straight("cone_1_40"), [100.0, 140.0])
    assert fastsim.critical_speed == pytest.approx(linear.critical_speed, rel=0.01)


# --------------------------------------------------------------------------- wheel designs
def test_independent_wheels_have_no_kinematic_mode():
    """Independently rotating wheels have no longitudinal creep coupling between lateral
    displacement and yaw, hence no kinematic oscillation (Wickens 2003; the solid wheelset
    on the same cone is the control). Their slowest lateral root is a real drift,
    proportional to the speed (creep-damped, restored only by the springs to the car body
    and the gravitational stiffness: λ/V constant within 2 % between 1 and 2 m/s, the
    inertia terms being 1e-4 of the creep terms there), in which the whole bogie moves
    sideways; their least-damped oscillation is a wheelset yaw mode
    on the primary springs."""
    solid = straight("cone_1_40", "solid", "linear")
    irw = straight("cone_1_40", "independent", "linear")
    assert reference_kinematic_mode(solid) is not None
    lo = st.linearise(irw, 1.0)
    hi = st.linearise(irw, 2.0)
    assert st.kinematic_mode(lo, hi) is None
    d1, d2 = lo.slowest("lateral"), hi.slowest("lateral")
    # heavily damped (ζ > 1/√2: it loses more than a factor 500 per would-be cycle)
    assert d1.damping_ratio > st.KINEMATIC_MAX_DAMPING and d2.damping_ratio > 0.9
    assert abs(d2.eigenvalue / 2.0 - d1.eigenvalue) < 0.02 * abs(d1.eigenvalue)
    names = [lo.names[i] for i in lo.info.positions]
    lateral = [abs(d1.shape[names.index(n)]) for n in ("frame.y", "wheelset1.y", "wheelset2.y")]
    assert min(lateral) > 0.5
    oscillating = st.linearise(irw, 50.0).least_damped("lateral", oscillatory=True)
    assert oscillating.dominant_dof.endswith(".yaw") and oscillating.damping_ratio > 0.0


# --------------------------------------------------------------------------- quasi-linear
def test_equivalent_cone_round_trip(tmp_path):
    """The quasi-linear wheel is a cone of the equivalent conicity (S1002 on UIC60 1:40,
    3 mm: 0.177, EN 15302 integration method), and a cone's equivalent conicity is its
    own at any amplitude: the written cone gives it back within 1e-3 (the 0.05 mm table
    and the rail crown under a cone, where the contact slides over the head)."""
    sc = straight()
    quasi, conicity, cone = st.quasi_linear_scenario(sc, tmp_path)
    assert conicity == pytest.approx(0.177, abs=0.002)
    assert cone.parent == tmp_path and "kind: wheel" in cone.read_text()
    assert st.equivalent_conicity_of(quasi, 3e-3) == pytest.approx(conicity, rel=1e-3)
    assert st.equivalent_conicity_of(quasi, 1e-3) == pytest.approx(conicity, rel=1e-3)


def test_straight_track_and_linearisation_are_checked():
    curve = scenario_from_text(
        "type: run\ntrack:\n  - {type: curve, length_m: 100, radius_m: 500}\n"
    )
    with pytest.raises(st.StabilityError, match=r"track\[0\] is a curve"):
        st.check_straight(curve)
    # a spectrum's realisation is an irregular track as much as a file is
    rough = scenario_from_text(
        "type: run\ntrack:\n  - {type: tangent, length_m: 100}\n"
        "irregularities: {spectrum: erri_b176_low, seed: 1}\n"
    )
    with pytest.raises(st.StabilityError, match="stability needs perfect track"):
        st.check_straight(rough)
    with pytest.raises(st.StabilityError, match="linearisation 'secant' unknown"):
        st.describe("secant")
    with pytest.raises(st.StabilityError, match="needs a directory"):
        st.prepare_linearisation(straight(), "quasi-linear", 3e-3, None)


# --------------------------------------------------------------------------- nonlinear
@pytest.mark.slow
def test_s1002_hunting_bifurcation_is_subcritical():
    """S1002 on UIC60 1:40, solid wheelsets: the ramp finds limit cycles below the linear
    critical speed, where the centred equilibrium is linearly stable (coexistence: the
    Hopf bifurcation is subcritical), so the nonlinear critical speed lies below the linear
    one (True 1999, "On the theory of nonlinear dynamics and its applications in vehicle
    systems dynamics", VSD 31). The rolling-radius difference, steepest at small amplitude
    (equivalent conicity 0.6 at 0.5 mm, 0.18 at 3 mm), is what makes it so."""
    from bogiesim.analysis.bifurcation import RampSettings, ramp

    sc = straight()
    sweep = st.linear_sweep(sc, [80.0, 100.0])
    v_lin = sweep.critical_speed
    assert v_lin is not None
    # 1 s windows (5-6 hunting cycles): the single bogie's car body is the ground, there is
    # no 0.6-1.1 Hz car-body modes for the default 2 s windows to average out
    result = ramp(sc, v_lin, min_speed=60.0, settings=RampSettings(window=1.0), workers=2)
    assert result.critical_speed is not None and result.critical_speed < v_lin
    assert result.kind(v_lin) == "subcritical"
    lowest = min((p for p in result.points if p.alive), key=lambda p: p.speed)
    assert lowest.amplitude > 0.2e-3  # a cycle, not a slowly dying transient
    ref = sweep.kinematic[st.REFERENCE_SPEEDS[0]]
    mode, _ = st.follow(ref, st.linearise(sc, lowest.speed))
    assert mode.damping_ratio > 0.0  # the equilibrium there is stable


def _synthetic_analysis(speed: float, modes) -> st.LinearAnalysis:
    """A linear analysis at ``speed`` holding only ``modes`` (no model behind it)."""
    names = ("wheelset1.y", "frame.y", "d.wheelset1.y", "d.frame.y")
    return st.LinearAnalysis(speed, names, np.zeros(4), 0.0, np.zeros((4, 4)), list(modes))


def _lateral(eigenvalue: complex, shape, dof: str) -> st.Mode:
    return st.Mode(eigenvalue, np.asarray(shape, complex), np.zeros(0), dof, "lateral")


@pytest.mark.parametrize("other_real", [-0.5, 0.5])
def test_an_unstable_mode_beside_a_damped_kinematic_mode_sets_the_critical_speed(other_real):
    """A kinematic mode (λ = V (-0.3 + 1j), ζ = 0.29 at every speed) followed to 10 m/s
    stays damped; a second lateral mode of another shape (MAC 0 to it) at 5 Hz, damped below
    10 m/s, is unstable at 10 m/s (Re λ = +0.5 1/s) or not (-0.5). What a kinematic mode
    that veered into a car-body mode leaves: the model loses stability where the other mode
    crosses ζ = 0, here 7.5 m/s by linear interpolation (ζ = ±0.5/|λ| at 5 and 10 m/s), and
    the note says which mode that is."""
    analyses = [
        _synthetic_analysis(v, [_lateral(v * (-0.3 + 1j), [1, 0], "wheelset1.y"),
                                _lateral(complex(other_real if v == 10.0 else -0.5, 31.4),
                                         [0, 1], "frame.y")])
        for v in (1.0, 2.0, 5.0, 10.0)
    ]  # fmt: skip
    sweep = st.assemble_sweep("tangent", "synthetic", [10.0], analyses, refine=False)
    assert len(sweep.kinematic) == 4
    if other_real > 0.0:
        assert sweep.critical_speed == pytest.approx(7.5, rel=1e-12)
        assert sweep.critical_mode.dominant_dof == "frame.y"
        assert sweep.note.startswith(f"{st.OTHER_UNSTABLE} (5.00 Hz, frame.y)")
        assert "the kinematic mode stays damped up to 10 m/s" in sweep.note
    else:
        assert sweep.critical_speed is None
        assert sweep.note.startswith("the kinematic mode stays damped up to 10 m/s")
        assert st.OTHER_UNSTABLE not in sweep.note
