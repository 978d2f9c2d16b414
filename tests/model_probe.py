"""The one place where the physics oracles touch the model's array layout.

The oracles of tests/test_suspension_forces.py, test_inertial_terms.py, test_ring_bearing.py,
test_curving_balance.py and test_recorded_channels.py speak of bodies, degrees of freedom,
wheels and recorded quantities; this module turns those names into state-vector and
record indices through the public layout (``Model.layout``, ``Model.arrays``) and the
recorder's own column maps. When the right-hand side is reworked, this is the file to adapt.
"""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from pathlib import Path

import numpy as np

from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model
from bogiesim.vehicle.fields import DOF_PITCH, DOF_ROLL, DOF_Z
from bogiesim.vehicle.parameters import load_vehicle

WHEELSETS = ("wheelset1", "wheelset2")
SIDES = ("left", "right")  # the kernel's records: side 0 is the left wheel (y < 0)
REGIONS = ("tread", "flange")  # region 0 the tread
#: height [m] by which a wheelset is raised off its rails so that no contact acts
LIFT = 0.03


def model_on(track_yaml: str, *, wheelset="solid", flange="fixed", speed_kmh=60.0, vehicle=None,
             start_m=0.0, normal="kik_piotrowski"):  # fmt: skip
    """A model of the scenario with this track (a YAML list of sections)."""
    sc = scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: {wheelset}, flange: {flange}}}
contact: {{normal: {normal}}}
track:
{track_yaml}
run: {{speed_kmh: {speed_kmh}, start_distance_m: {start_m}}}
"""
    )
    return build_model(sc, vehicle=vehicle)


STRAIGHT = "  - {type: tangent, length_m: 200}"


def lifted_state(model) -> np.ndarray:
    """Nominal state (zero displacements and rates, spins V/r0) with both wheelsets raised
    by LIFT: no contact force acts, every suspension element is at its reference length."""
    y = model.nominal_state()
    for ws in WHEELSETS:
        y[model.layout.position(ws, "z")] = -LIFT
    return y


def shifted(model, y: np.ndarray, **changes: float) -> np.ndarray:
    """A copy of ``y`` with changes ``frame_y=1e-3`` (position), ``d_frame_yaw=0.1`` (rate)."""
    out = y.copy()
    for name, value in changes.items():
        rate = name.startswith("d_")
        body, dof = name.removeprefix("d_").split("_", 1)
        index = model.layout.velocity(body, dof) if rate else model.layout.position(body, dof)
        out[index] += value
    return out


def acceleration(model, dydt: np.ndarray, body: str, dof: str) -> float:
    """The second derivative of a position in a state derivative."""
    return float(dydt[model.layout.velocity(body, dof)])


def response(model, y0: np.ndarray, **changes: float):
    """``f(body, dof)``: the change of that acceleration when ``changes`` are applied to y0."""
    d0 = model.rhs(0.0, y0)
    d1 = model.rhs(0.0, shifted(model, y0, **changes))
    return lambda body, dof: acceleration(model, d1, body, dof) - acceleration(model, d0, body, dof)


def spin_rate_index(model, iw: int, part: str) -> int:
    return model.layout.spin(iw, part)


#: result-file contact quantity -> the kernel record's column, written out here from the
#: kernel's column documentation (not taken from the recorder's own map, which it checks)
CONTACT_FIELDS = {
    "normal_force": K.C_N,
    "long_force": K.C_FX,
    "lat_force": K.C_FY,
    "spin_moment": K.C_MZ,
    "creep_long": K.C_XI,
    "creep_lat": K.C_ETA,
    "creep_spin": K.C_PHI,
    "a": K.C_A,
    "b": K.C_B,
    "penetration": K.C_PEN,
    "track_y": K.C_YTRACK,
    "wheel_y": K.C_S,
    "rail_y": K.C_U,
    "contact_angle": K.C_GAMMA,
    "friction_power": K.C_POWER,
    "lead": K.C_LEAD,
    "rolling_radius": K.C_R,
    "tgamma": K.C_TGAMMA,
}


def contact(ev, iw: int, side: str, region: str, quantity: str) -> float:
    """A recorded contact quantity (a name of the result file) of one evaluation; side 0 is
    the left wheel, region 0 the tread in the kernel's records."""
    col = CONTACT_FIELDS[quantity]
    return float(ev.contacts[iw, SIDES.index(side), REGIONS.index(region), col])


def wheel(ev, iw: int, side: str, quantity: str) -> float:
    """Y, Q or wheel_lift of one wheel [N, N, m]."""
    col = {"Y": K.W_Y, "Q": K.W_Q, "wheel_lift": K.W_LIFT}[quantity]
    return float(ev.wheels[iw, SIDES.index(side), col])


def wheelset_value(ev, iw: int, quantity: str) -> float:
    """angle_of_attack [rad], track_shift_force [N], lateral_displacement [m], long_force [N],
    yaw_moment [N m] (contact forces on that wheelset) of one evaluation."""
    col = {
        "angle_of_attack": K.S_AOA,
        "track_shift_force": K.S_H,
        "lateral_displacement": K.S_YREL,
        "long_force": K.S_FX,
        "yaw_moment": K.S_MZ,
    }[quantity]
    return float(ev.wheelsets[iw, col])


def total(ev, quantity: str) -> float:
    """Bogie totals: distance, curvature, cant_angle, friction_power, running_resistance,
    force_x, force_y, moment_z (contact forces on the bogie, bogie-frame axes)."""
    col = {
        "distance": K.G_S,
        "curvature": K.G_KAPPA,
        "cant_angle": K.G_PHI,
        "friction_power": K.G_POWER,
        "running_resistance": K.G_RESIST,
        "force_x": K.G_FX,
        "force_y": K.G_FY,
        "moment_z": K.G_MZ,
    }[quantity]
    return float(ev.totals[col])


def distinct_vehicle():
    """The shipped bogie with every suspension value, spacing, height and inertia made
    different from every other, so that an oracle fails when the model takes one for
    another (the shipped file has equal primary and secondary spacings, roll and yaw
    inertias, primary and axle heights)."""
    v = load_vehicle()
    primary = replace(v.primary, kx=2.9e7, ky=4.1e6, kz=1.3e6, cx=1.7e4, cy=2.6e3, cz=4.4e3,
                      semi_spacing=0.97, height=0.47)  # fmt: skip
    sec = v.secondary
    secondary = replace(
        sec, kx=1.5e5, ky=1.8e5, kz=4.6e5, cy=3.4e4, cz=2.2e4, semi_spacing=1.07, height=0.81,
        anti_roll=9.9e5,
        yaw_damper=replace(sec.yaw_damper, damping=2.3e5, blow_off=1.2e4, semi_spacing=1.33),
        bump_stop=replace(sec.bump_stop, height=0.66),
    )  # fmt: skip
    return replace(
        v,
        wheelset=replace(v.wheelset, mass=1520.0, Ixx=810.0, Izz=870.0),
        frame=replace(v.frame, mass=2710.0, Ixx=1770.0, Iyy=1540.0, Izz=3290.0, cg_height=0.62),
        axlebox=replace(v.axlebox, mass=181.0, Ixx=3.7, Izz=8.9),
        carbody=replace(v.carbody, cg_height=1.86),
        primary=primary,
        secondary=secondary,
    )


def contact_force(ev, iw: int, side: str, region: str) -> tuple[float, float]:
    """(F_y, F_z) [N]: the total contact force of the rail on the wheel in one region, summed
    over its points, in the local track axes (z down: F_z < 0 carries the wheel)."""
    c = ev.contacts[iw, SIDES.index(side), REGIONS.index(region)]
    return float(c[K.C_TY]), float(c[K.C_TZ])


def carbody_reference(model) -> tuple[float, float, float]:
    """Frame z [m], roll, pitch [rad] at which the secondary springs carry exactly the car
    body (set by static_state: the track-following car body's pose, docs/dynamics.md)."""
    pose = model.arrays.bodies["pose"][model.arrays.body_rows["carbody"]]
    return float(pose[DOF_Z]), float(pose[DOF_ROLL]), float(pose[DOF_PITCH])


def set_carbody_reference(model, reference: tuple[float, float, float]) -> None:
    """Set the car body's reference (as static_state leaves it; see carbody_reference)."""
    row = model.arrays.body_rows["carbody"]
    model.arrays.bodies["pose"][row, [DOF_Z, DOF_ROLL, DOF_PITCH]] = reference


def regression_tool():
    """tools/make_regression_references.py as a module: the one definition of what a
    regression record holds and how it is read (tests/test_regression.py, test_dopri5.py)."""
    path = Path(__file__).resolve().parents[1] / "tools" / "make_regression_references.py"
    spec = importlib.util.spec_from_file_location("make_regression_references", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
