"""The bogie model: assembly of the kernel arrays and the Python face of the right-hand side.

:func:`build_model` turns a validated scenario (or its parts) into a :class:`Model` that
holds every array the numba right-hand side (:mod:`bogiesim.simulation._rhs_kernel`) needs, built
once. ``Model.rhs(t, y)`` is the thin wrapper the integrator calls; ``Model.evaluate(t, y)``
runs the same kernel and returns the contact quantities and criteria of that evaluation,
which is what the recorder writes. :func:`static_state` finds the initial equilibrium.

Model and assumptions: ``docs/dynamics.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.conditions import RailCondition, load_rail_condition
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.fields import MAXPTS, NCP, NFIELDS, WR_R0
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.parameters import contact_parameters
from bogiesim.contact.tables import contact_tables
from bogiesim.profiles import Profile, ProfileTable
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.track import Track, TrackTable
from bogiesim.vehicle.bogie import (
    N_WHEELSETS,
    StateLayout,
    WheelDesign,
    ring_table,
    spin_inertias,
    spin_map,
)
from bogiesim.vehicle.parameters import G_STANDARD, VehicleParameters, load_vehicle

#: Positions found by the static equilibrium: frame x, z, roll, pitch; wheelset x, z, roll
#: (the lateral positions and yaw angles are the initial conditions).
_STATIC = (0, 2, 3, 4, *(K.WS[i] + j for i in range(2) for j in (0, 2, 3)))
_TRANSLATIONS = (0, 2, *(K.WS[i] + j for i in range(2) for j in (0, 2)))


class Evaluation(NamedTuple):
    """One evaluation of the right-hand side with everything the recorder needs."""

    t: float
    y: np.ndarray
    dydt: np.ndarray
    contacts: np.ndarray  # [wheelset, side, region, C_*] (see bogiesim.simulation._rhs_kernel)
    wheels: np.ndarray  # [wheelset, side, W_*]
    wheelsets: np.ndarray  # [wheelset, S_*]
    totals: np.ndarray  # [G_*]


@dataclass
class Model:
    """Everything the right-hand side needs, as plain arrays (built by :func:`build_model`)."""

    design: WheelDesign
    vehicle: VehicleParameters
    track: Track
    speed: float  # [m/s]
    start_distance: float  # [m]
    par: np.ndarray
    spin_inertia: np.ndarray
    spin_of: np.ndarray
    rings: np.ndarray
    track_table: TrackTable
    wheel: ProfileTable
    rail: ProfileTable
    wr: np.ndarray
    htable: object
    ktable: np.ndarray
    creep_p: np.ndarray
    bs_d: np.ndarray
    bs_f: np.ndarray
    rail_condition: RailCondition | None = None
    layout: StateLayout = field(init=False)
    _buf: np.ndarray = field(init=False, repr=False)
    _rec: tuple = field(init=False, repr=False)
    nfev: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.layout = StateLayout(self.design)
        self._buf = np.zeros((MAXPTS, NFIELDS))
        self._rec = _new_records()

    @property
    def cpar(self) -> np.ndarray:
        """The contact parameters (``bogiesim.contact.fields.CP_*``): a view into ``par``."""
        return self.par[K.P_CONTACT : K.P_CONTACT + NCP]

    @property
    def r0(self) -> float:
        """Nominal rolling radius [m]."""
        return float(self.wr[0, WR_R0])

    def _call(self, t: float, y: np.ndarray, dydt: np.ndarray, rec: tuple) -> None:
        K.rhs_kernel(
            t, y, dydt, *rec, self.par, self.spin_inertia, self.spin_of, self.rings,
            self.track_table, self.wheel, self.rail, self.wr, self.htable, self.ktable,
            self.creep_p, self.bs_d, self.bs_f, self._buf,
        )  # fmt: skip

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """State derivative at time t [s] (the integrator's right-hand side)."""
        dydt = np.empty_like(y)
        self._call(t, y, dydt, self._rec)
        self.nfev += 1
        return dydt

    def evaluate(self, t: float, y: np.ndarray) -> Evaluation:
        """The right-hand side and the contact quantities and criteria of that evaluation."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        dydt = np.empty_like(y)
        rec = _new_records()
        self._call(t, y, dydt, rec)
        return Evaluation(float(t), y.copy(), dydt, *rec)

    def nominal_state(self) -> np.ndarray:
        """Zero displacements and rates, every spin body rolling at V / r0."""
        y = np.zeros(self.layout.size)
        y[K.SPIN0 :] = self.speed / self.r0
        return y


def _new_records() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.zeros((N_WHEELSETS, 2, 2, K.NC)),
        np.zeros((N_WHEELSETS, 2, K.NW)),
        np.zeros((N_WHEELSETS, K.NS)),
        np.zeros(K.NG),
    )


def _parameter_vector(
    vehicle: VehicleParameters,
    design_settings,
    speed: float,
    start_distance: float,
    r0: float,
    mu: tuple[float, float],
    creep_model: str,
    nx: int,
    ny: int,
    normal: str = "hertz",
) -> np.ndarray:
    """The kernel's parameter vector ``par`` (indices ``P_*`` of the kernel module)."""
    v = vehicle
    g = G_STANDARD
    ws, ab, fr = v.wheelset, v.axlebox, v.frame
    d_p = v.primary.semi_spacing
    carbody = v.carbody_share_mass
    p = np.zeros(K.NPAR)
    p[K.P_V] = speed
    p[K.P_G] = g
    p[K.P_S0] = start_distance
    p[K.P_MF] = fr.mass
    p[K.P_IFX], p[K.P_IFY], p[K.P_IFZ] = fr.Ixx, fr.Iyy, fr.Izz
    p[K.P_ZF] = -fr.cg_height
    # axleboxes lumped with their wheelset (parallel-axis terms at the primary semi-spacing)
    p[K.P_MW] = ws.mass + 2 * ab.mass
    p[K.P_IWX] = ws.Ixx + 2 * (ab.Ixx + ab.mass * d_p**2)
    p[K.P_IWZ] = ws.Izz + 2 * (ab.Izz + ab.mass * d_p**2)
    p[K.P_ZW] = -r0
    p[K.P_XW] = v.semi_wheelbase
    pr = v.primary
    p[K.P_KPX], p[K.P_KPY], p[K.P_KPZ] = pr.kx, pr.ky, pr.kz
    p[K.P_CPX], p[K.P_CPY], p[K.P_CPZ] = pr.cx, pr.cy, pr.cz
    p[K.P_DP] = d_p
    p[K.P_ZP] = -pr.height
    # the primary springs carry the frame and the car-body share at their nominal length
    p[K.P_PPRE] = (fr.mass + carbody) * g / 4.0
    se = v.secondary
    p[K.P_KSX], p[K.P_KSY], p[K.P_KSZ] = se.kx, se.ky, se.kz
    p[K.P_CSY], p[K.P_CSZ] = se.cy, se.cz
    p[K.P_DS] = se.semi_spacing
    p[K.P_ZS] = -se.height
    p[K.P_KROLL] = se.anti_roll
    p[K.P_CYD] = se.yaw_damper.damping
    p[K.P_FBO] = se.yaw_damper.blow_off
    p[K.P_DYD] = se.yaw_damper.semi_spacing
    p[K.P_ZYD] = -se.height  # the yaw dampers act at the secondary height
    p[K.P_MC] = carbody
    p[K.P_ZC] = -v.carbody.cg_height
    p[K.P_ZBS] = -se.bump_stop.height
    p[K.P_CONTACT : K.P_CONTACT + NCP] = contact_parameters(
        mu_tread=mu[0], mu_flange=mu[1], creep_model=creep_model, nx=nx, ny=ny, normal=normal
    )
    p[K.P_BMU] = design_settings.flange_bearing_mu
    p[K.P_BD] = design_settings.flange_bearing_diameter
    p[K.P_BDRAG] = design_settings.flange_bearing_drag
    p[K.P_BSLIP] = design_settings.flange_bearing_slip
    return p


def build_model(
    scenario, *, vehicle: VehicleParameters | None = None, wheel: Profile | None = None
) -> Model:
    """Assemble the :class:`Model` of a validated run scenario (``bogiesim.scenario``).

    ``vehicle`` overrides the scenario's parameter file and ``wheel`` its wheel profile (an
    analytic geometry such as a purely conical wheel, for tests against closed-form
    results). Raises ValueError with the offending setting named when the pieces do not fit.
    """
    vs = scenario.vehicle
    vehicle = vehicle or load_vehicle(vs.parameters)
    design = WheelDesign(vs.wheelset, vs.flange)
    ps = scenario.profiles
    geometry = build_contact_geometry(wheel or str(ps.wheel), str(ps.rail), ps.track_assembly())
    track = Track.from_scenario(scenario)
    cs = scenario.contact
    condition = load_rail_condition(cs.rail_condition)
    mu = (
        cs.mu_tread if cs.mu_tread is not None else condition.tread.mu,
        cs.mu_flange if cs.mu_flange is not None else condition.flange.mu,
    )
    speed = scenario.run.speed
    creep_p = np.array(
        [
            model_parameters(
                cs.model, {**region.model_params(cs.model, speed=speed), **cs.parameters}
            )
            for region in (condition.tread, condition.flange)
        ]
    )
    return assemble(
        design=design,
        vehicle=vehicle,
        track=track,
        speed=speed,
        start_distance=scenario.run.start_distance,
        wheel=geometry.wheel.table,
        rail=geometry.rail.table,
        wr=np.array([geometry.wr_left, geometry.wr_right]),
        mu=mu,
        creep_model=cs.model,
        creep_p=creep_p,
        nx=cs.nx,
        ny=cs.ny,
        design_settings=vs,
        rail_condition=condition,
        normal=cs.normal,
    )


def assemble(
    *,
    design: WheelDesign,
    vehicle: VehicleParameters,
    track: Track,
    speed: float,
    start_distance: float,
    wheel: ProfileTable,
    rail: ProfileTable,
    wr: np.ndarray,
    mu: tuple[float, float],
    creep_model: str,
    creep_p: np.ndarray,
    nx: int,
    ny: int,
    design_settings,
    rail_condition: RailCondition | None = None,
    normal: str = "hertz",
) -> Model:
    """Assemble a :class:`Model` from its parts (what :func:`build_model` and tests use);
    ``normal`` the normal-contact model (``bogiesim.contact.parameters.NORMAL_MODELS``)."""
    if not (speed > 0.0 and math.isfinite(speed)):
        raise ValueError(f"speed must be a positive finite number [m/s], got {speed!r}")
    for name, val in zip(("mu_tread", "mu_flange"), mu, strict=True):
        if not (0.0 < val < 2.0):
            raise ValueError(f"{name} must be in (0, 2), got {val!r}")
    r0 = float(wr[0, WR_R0])
    par = _parameter_vector(
        vehicle, design_settings, speed, start_distance, r0, mu, creep_model, nx, ny, normal
    )
    bump = vehicle.secondary.bump_stop
    margin = 10.0 + 2 * vehicle.semi_wheelbase
    return Model(
        design=design,
        vehicle=vehicle,
        track=track,
        speed=speed,
        start_distance=start_distance,
        par=par,
        spin_inertia=spin_inertias(
            design, vehicle.wheelset.Iyy, design_settings.flange_ring_inertia
        ),
        spin_of=spin_map(design),
        rings=ring_table(design),
        track_table=track.table(margin=margin),
        wheel=wheel,
        rail=rail,
        wr=np.ascontiguousarray(wr, dtype=np.float64),
        htable=contact_tables(),
        ktable=kalker_table(),
        creep_p=np.ascontiguousarray(creep_p, dtype=np.float64),
        bs_d=np.asarray(bump.displacement, dtype=np.float64),
        bs_f=np.asarray(bump.force, dtype=np.float64),
        rail_condition=rail_condition,
    )


def initial_state(model: Model, initial=None) -> np.ndarray:
    """Initial state: the scenario's lateral/yaw disturbance, then vertical equilibrium.

    ``initial`` is a ``bogiesim.scenario.InitialConditions`` (or None: centred).
    """
    y = model.nominal_state()
    if initial is not None:
        lay = model.layout
        for iw, name in enumerate(("wheelset1", "wheelset2")):
            y[lay.position(name, "y")] = initial.wheelset_lateral[iw]
            y[lay.position(name, "yaw")] = initial.wheelset_yaw[iw]
            y[lay.velocity(name, "y")] = initial.wheelset_lateral_velocity[iw]
        y[lay.position("frame", "y")] = initial.frame_lateral
    return static_state(model, y)


def static_state(model: Model, y0: np.ndarray, t: float = 0.0) -> np.ndarray:
    """``y0`` moved to static equilibrium in its longitudinal and vertical positions and spins.

    Solves for frame x, z, roll, pitch, wheelset x, z, roll and every spin rate (a free
    flange ring: its tread's) with zero accelerations (damped Newton with a
    finite-difference Jacobian: scipy's root methods wander off to lifted wheels or stop
    early on the contact's strong nonlinearity), the
    lateral positions and yaw angles held, all other rates zero.
    The car body's reference height follows the frame while solving (it carries exactly its
    load at equilibrium) and is stored in the model. Without this the wheelsets would drop
    onto the rails and ring on the Hertz springs, and a wheel touching in two points (S1002
    on UIC60 1:40 near the centre) would start with creep. Raises RuntimeError if no
    equilibrium is found.
    """
    nspin = y0.size - K.SPIN0
    pos = np.array(_STATIC)
    # A free flange ring starts at its tread's spin rate: the ring is not an unknown (off the
    # rail its only torque is the regularised bearing drag, whose flat tanh would stall
    # Newton), and where the ring touches at the start it spins up or down in the first
    # milliseconds of the run.
    rings, treads = model.rings[:, 0], model.rings[:, 1]
    spins = np.array([k for k in range(nspin) if k not in set(rings.tolist())], dtype=int)
    idx = np.concatenate([pos, K.SPIN0 + spins])
    res = np.concatenate([pos + K.NQ, K.SPIN0 + spins])
    # unknowns scaled to O(1): positions 0.1 mm / 1 mrad, spins 0.01 rad/s
    scale = np.array([1e-4 if i in _TRANSLATIONS else 1e-3 for i in pos] + [1e-2] * spins.size)
    y = np.array(y0, dtype=float)
    y[K.NQ : K.SPIN0] = 0.0
    refs = [K.P_ZREF, K.P_RREF, K.P_PREF]
    # start from rigid contact (both wheels just touching) plus a typical Hertz approach
    for iw in range(N_WHEELSETS):
        o = K.WS[iw]
        z, roll, ok = rigid_pose(
            model.wheel, model.rail, model.wr[0], model.wheel, model.rail, model.wr[1],
            y[o + 1], y[o + 4], 1e-10, 50,
        )  # fmt: skip
        if not ok:
            raise RuntimeError(
                f"wheelset{iw + 1}: no rigid contact position at lateral displacement "
                f"{y[o + 1] * 1e3:g} mm, yaw {y[o + 4] * 1e3:g} mrad"
            )
        y[o + 2] = z + 1e-4
        y[o + 3] = roll
    y[2] = 0.5 * (y[K.WS[0] + 2] + y[K.WS[1] + 2])
    origin = y[idx].copy()
    guess = np.zeros(idx.size)

    def residual(x):
        y[idx] = origin + x * scale
        y[K.SPIN0 + rings] = y[K.SPIN0 + treads]
        model.par[refs] = y[[2, 3, 4]]
        return model.rhs(t, y)[res] * 1e-2

    x = _newton(residual, guess)
    residual(x)
    acc = model.rhs(t, y)[res]
    # 1e-4 m/s^2 (rad/s^2) is 1e-5 g: far below anything the run resolves
    if not np.all(np.isfinite(acc)) or np.max(np.abs(acc)) > 1e-4:
        raise RuntimeError(f"static equilibrium not found (accelerations {acc})")
    out = np.array(y0, dtype=float)
    out[idx] = y[idx]
    out[K.SPIN0 + rings] = y[K.SPIN0 + treads]
    return out


def _newton(fun, x0: np.ndarray, tol: float = 1e-10, max_iter: int = 50) -> np.ndarray:
    """Damped Newton iteration for fun(x) = 0 with a forward-difference Jacobian."""
    x = np.array(x0, dtype=float)
    f = fun(x)
    if not np.all(np.isfinite(f)):
        raise RuntimeError(f"static equilibrium: non-finite residual at the start {f}")
    for _ in range(max_iter):
        norm = np.linalg.norm(f)
        if norm < tol:
            break
        h = 1e-6
        jac = np.empty((f.size, x.size))
        for j in range(x.size):
            xp = x.copy()
            xp[j] += h
            jac[:, j] = (fun(xp) - f) / h
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]
        lam = 1.0
        while lam > 1e-4:
            xn = x + lam * step
            fn = fun(xn)
            if np.all(np.isfinite(fn)) and np.linalg.norm(fn) < norm:
                break
            lam *= 0.5
        x, f = xn, fn
    return x
