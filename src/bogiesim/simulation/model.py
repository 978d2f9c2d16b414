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
from scipy import integrate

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
from bogiesim.track._track_kernel import track_at
from bogiesim.vehicle.bogie import (
    N_WHEELSETS,
    StateLayout,
    WheelDesign,
    ring_table,
    spin_inertias,
    spin_map,
)
from bogiesim.vehicle.parameters import G_STANDARD, VehicleParameters, load_vehicle

#: Unknowns of the equilibrium, by state index. Vertical set: frame x, z, roll, pitch;
#: wheelset x, z, roll. Lateral set: frame y, yaw; wheelset y, yaw.
_VERTICAL = (0, 2, 3, 4, *(K.WS[i] + j for i in range(2) for j in (0, 2, 3)))
_LATERAL = (1, 5, *(K.WS[i] + j for i in range(2) for j in (1, 4)))
_TRANSLATIONS = frozenset((0, 1, 2, *(K.WS[i] + j for i in range(2) for j in (0, 1, 2))))

#: Residual forces accepted at an equilibrium, as a share of the static wheel load Q0 =
#: m_axle g / 2 (moments: of Q0 r0): 1e-4 Q0 is 7 N and 3 N m, a start transient of 1e-4 in
#: Y/Q at most. Newton ends at 1e-6 to 1e-3 of it (measured over every 5 m of the shipped
#: scenarios). The right-hand side itself is rough at about this level in flange contact
#: (FASTSIM's grid, contact points placed to 10 nm): an unpolished settled state of the
#: independent-wheel bogie in R 250 m shows 0.3 to 1.5 of it in a wheelset's yaw.
EQUILIBRIUM_TOLERANCE = 1e-4
#: How the lateral positions and yaw angles of the start are found (:func:`initial_state`).
START_MODES = ("settled", "held")
#: Settling run on the frozen track when Newton fails: at most this pseudo-time [s], with a
#: Newton polish tried every chunk. The slowest mode it waits for, the lateral creep
#: damping of independent wheels against their gravitational stiffness, has a time constant
#: of ~0.5 s with this suspension.
SETTLE_TIME = 10.0
SETTLE_CHUNK = 0.25
#: The settling run gives up after this many steps (RK45 takes ~700 per second of settling
#: here), or when a wheel lifts more than SETTLE_LIFT [m] or a wheelset moves more than
#: SETTLE_LATERAL [m] from the bogie's track frame (the run's default stops): on the
#: frozen track the bogie derails, so there is no equilibrium to start from.
SETTLE_MAX_STEPS = 20_000
SETTLE_LIFT = 0.005
SETTLE_LATERAL = 0.040


class EquilibriumError(RuntimeError):
    """No static equilibrium at the start: the message says where, why and what to change."""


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
    _last_t: float = field(default=math.nan, init=False, repr=False)
    _last_y: np.ndarray = field(init=False, repr=False)
    nfev: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.layout = StateLayout(self.design)
        self._buf = np.zeros((MAXPTS, NFIELDS))
        self._rec = _new_records()
        self._last_y = np.full(self.layout.size, math.nan)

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
        self._last_t = t
        self._last_y[:] = y
        return dydt

    def wheel_lift(self, t: float, y: np.ndarray) -> np.ndarray:
        """Wheel lift [m] of every wheel ``[wheelset, side]`` at time t [s] and state y:
        from the records of the last :meth:`rhs` call if it was at (t, y) (an explicit
        Runge-Kutta step ends with one), else from a new evaluation."""
        if t == self._last_t and np.array_equal(y, self._last_y):
            return self._rec[1][:, :, K.W_LIFT].copy()
        return self.evaluate(t, y).wheels[:, :, K.W_LIFT]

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


def initial_state(model: Model, initial=None, *, start: str = "settled") -> np.ndarray:
    """The state at t = 0: the bogie at rest in the track-following frame, in equilibrium.

    ``initial`` is a ``bogiesim.scenario.InitialConditions`` (or None: no disturbance).
    ``start`` (one of :data:`START_MODES`) says where the lateral positions and yaw angles
    come from:

    - ``"settled"`` (default): the quasi-static equilibrium of every position
      (:func:`quasi_static_state`: centred on straight track, steady curving in a curve, its
      frozen-track counterpart in a transition), with the scenario's disturbance added to
      it (wheelset lateral displacements, yaw angles and lateral velocities, frame lateral
      displacement); then, if there is a disturbance, the vertical equilibrium of that
      displaced pose (:func:`static_state`). A free flange ring that touches the rail
      starts at its own equilibrium spin rate.
    - ``"held"`` (the start before issue 9): the lateral positions and yaw angles are the
      disturbance itself, relative to the bogie's track frame (centred on the track
      centreline at the bogie centre), only the vertical equilibrium is solved and every
      free flange ring starts at its tread's spin rate.

    On straight level track the two coincide (the centred bogie is the quasi-static
    equilibrium). Raises :class:`EquilibriumError` if no equilibrium is found.
    """
    if start not in START_MODES:
        raise ValueError(f"start {start!r} unknown; valid: {', '.join(START_MODES)}")
    settled = start == "settled"
    y = quasi_static_state(model) if settled else model.nominal_state()
    if initial is None or not _has_disturbance(initial):
        return y if settled else static_state(model, y)
    lay = model.layout
    for iw, name in enumerate(("wheelset1", "wheelset2")):
        y[lay.position(name, "y")] += initial.wheelset_lateral[iw]
        y[lay.position(name, "yaw")] += initial.wheelset_yaw[iw]
        y[lay.velocity(name, "y")] += initial.wheelset_lateral_velocity[iw]
    y[lay.position("frame", "y")] += initial.frame_lateral
    return static_state(model, y, free_rings=settled)


def _has_disturbance(initial) -> bool:
    values = (
        *initial.wheelset_lateral,
        *initial.wheelset_yaw,
        *initial.wheelset_lateral_velocity,
        initial.frame_lateral,
    )
    return any(v != 0.0 for v in values)


def static_state(
    model: Model, y0: np.ndarray, t: float = 0.0, *, free_rings: bool = False
) -> np.ndarray:
    """``y0`` moved to static equilibrium in its longitudinal and vertical positions and spins.

    Solves for frame x, z, roll, pitch, wheelset x, z, roll and every spin rate with zero
    accelerations, the lateral positions and yaw angles of ``y0`` held, the other rates as
    in ``y0`` (zero while solving). A free flange ring starts at its tread's spin rate, or
    with ``free_rings`` at its own equilibrium where it touches the rail. The car body's
    reference height follows the frame while solving (it carries exactly its load at
    equilibrium) and is stored in the model. Without this the wheelsets would drop onto the
    rails and ring on the Hertz springs, and a wheel touching in two points (S1002 on UIC60
    1:40 near the centre) would start with creep. Method: :func:`_equilibrium`. Raises
    :class:`EquilibriumError` if no equilibrium is found.
    """
    return _equilibrium(model, y0, _VERTICAL, t, free_rings)


def quasi_static_state(model: Model, t: float = 0.0) -> np.ndarray:
    """The bogie's quasi-static equilibrium at time t [s]: every position and spin rate.

    As :func:`static_state`, with the lateral positions and yaw angles of the frame and the
    wheelsets also unknowns, all rates zero in the track-following frame and a free flange
    ring that touches the rail at its own equilibrium spin rate. In a curve of constant
    curvature and cant this is the steady curving state (the bogie frame turns at V κ; the
    creep, flange and suspension forces balance the uncompensated centrifugal load); on
    straight level track it is the centred bogie; in a transition it is the equilibrium on
    the track frozen at ``s_start + V t`` (the rates with which the state follows the
    changing track, of order V d/ds of the curving offsets, start at zero).
    Raises :class:`EquilibriumError` if no equilibrium is found.
    """
    return _equilibrium(model, model.nominal_state(), _VERTICAL + _LATERAL, t, True)


def equilibrium_residual(
    model: Model, y: np.ndarray, t: float = 0.0, *, lateral: bool = True, free_rings: bool = True
) -> tuple[float, str]:
    """The largest residual acceleration of the equilibrium unknowns at ``y`` (rates taken
    as zero) over its accepted value (< 1 at an accepted equilibrium), and the name of its
    degree of freedom. ``lateral``: the lateral positions and yaw angles are unknowns
    (:func:`quasi_static_state`) or held (:func:`static_state`); ``free_rings``: a free
    flange ring that touches the rail is an unknown (else it is tied to its tread)."""
    positions = _VERTICAL + _LATERAL if lateral else _VERTICAL
    y = np.array(y, dtype=float)
    y[K.NQ : K.SPIN0] = 0.0
    rings = _touching_rings(model, y, t) if free_rings else ()
    u = _Unknowns(model, positions, rings)
    u.tie_rings(y)
    ratio = np.abs(u.residual(model, y, t)) / u.tolerance
    k = int(np.argmax(ratio))
    return float(ratio[k]), u.names[k]


_REFS = [K.P_ZREF, K.P_RREF, K.P_PREF]


class _Unknowns:
    """The unknowns of one equilibrium solve: state indices, their residual indices (the
    accelerations), scales, finite-difference steps and accepted residuals."""

    def __init__(self, model: Model, positions, free_rings=()):
        pos = np.array(positions, dtype=int)
        nspin = model.layout.size - K.SPIN0
        free = set(int(k) for k in free_rings)
        self.tied = np.array([r for r in model.rings if int(r[0]) not in free], dtype=int)
        self.tied = self.tied.reshape(-1, model.rings.shape[1])
        tied = set(self.tied[:, 0].tolist())
        spins = np.array([k for k in range(nspin) if k not in tied], dtype=int)
        self.idx = np.concatenate([pos, K.SPIN0 + spins])
        self.res = self.idx + np.where(self.idx < K.NQ, K.NQ, 0)
        # unknowns scaled to O(1): positions 0.1 mm / 1 mrad, spins 0.01 rad/s
        self.scale = np.array(
            [1e-4 if i in _TRANSLATIONS else 1e-3 for i in pos] + [1e-2] * spins.size
        )
        # finite-difference steps in scaled units: 1e-6 (0.1 nm, 1 nrad, 1e-8 rad/s); the
        # lateral positions and yaw angles move the contact points, which the search
        # places to 10 nm, so they take 1e-3 (0.1 um, 1 urad), where that noise is ~1 %
        self.steps = np.array([1e-3 if i in _LATERAL else 1e-6 for i in pos] + [1e-6] * spins.size)
        self.tolerance = _accepted_residuals(model, self.idx)
        names = model.layout.names()
        self.names = [names[i].replace(".", " ") for i in self.idx]

    def tie_rings(self, y: np.ndarray) -> None:
        """Tied free flange rings at their tread's spin rate (in place)."""
        y[K.SPIN0 + self.tied[:, 0]] = y[K.SPIN0 + self.tied[:, 1]]

    def residual(self, model: Model, y: np.ndarray, t: float) -> np.ndarray:
        """The accelerations of the unknowns at ``y`` (rings tied, references set). A tied
        ring and its tread spin as one body: the tread's residual is the pair's angular
        acceleration (else a tread off the rail, riding on its ring, would have no torque
        and an undetermined spin)."""
        model.par[_REFS] = y[[2, 3, 4]]
        d = model.rhs(t, y)
        ring, tread = K.SPIN0 + self.tied[:, 0], K.SPIN0 + self.tied[:, 1]
        i_r, i_t = model.spin_inertia[self.tied[:, 0]], model.spin_inertia[self.tied[:, 1]]
        d[tread] = (i_t * d[tread] + i_r * d[ring]) / (i_t + i_r)
        return d[self.res]


def _accepted_residuals(model: Model, idx: np.ndarray) -> np.ndarray:
    """Accepted residual acceleration of each unknown [m/s^2, rad/s^2]: the force
    EQUILIBRIUM_TOLERANCE * Q0 (moment: * Q0 r0) over its body's mass or inertia."""
    p = model.par
    force = EQUILIBRIUM_TOLERANCE * model.vehicle.axle_load * p[K.P_G] / 2.0
    moment = force * model.r0
    frame = (p[K.P_MF], p[K.P_MF], p[K.P_MF], p[K.P_IFX], p[K.P_IFY], p[K.P_IFZ])
    wheelset = (p[K.P_MW], p[K.P_MW], p[K.P_MW], p[K.P_IWX], p[K.P_IWZ])
    inertia = np.concatenate([frame, wheelset, wheelset, model.spin_inertia])
    where = np.where(idx < K.NQ, idx, idx - K.NQ)
    load = np.where(np.isin(idx, list(_TRANSLATIONS)), force, moment)
    return load / inertia[where]


class _NotConverged(Exception):
    """Newton did not reach an accepted equilibrium (internal; carries the residual, and
    the reason when the residual is fine but the solution is not physical)."""

    def __init__(self, ratio: np.ndarray, names: list[str], reason: str = ""):
        super().__init__()
        self.ratio = ratio
        self.names = names
        self.reason = reason

    def worst(self) -> str:
        """Why, as text: the reason, or the largest residual and its degree of freedom."""
        if self.reason:
            return self.reason
        if not np.all(np.isfinite(self.ratio)):
            return "a non-finite residual: a wheel far off or deep in the rail"
        k = int(np.argmax(self.ratio))
        return f"{self.names[k]} residual {self.ratio[k]:.3g} times the accepted one"


def _equilibrium(model: Model, y0: np.ndarray, positions, t: float, free_rings: bool):
    """Equilibrium of ``positions`` and the spins, the other positions held at ``y0``.

    First a damped Newton solve from the rigid contact pose. If that fails (the contact's
    kinks and point jumps can send it off to lifted wheels, or a soft mode such as the
    lateral one of independent wheels leaves it stalled on the right-hand side's noise), a
    settling run: the bogie's own dynamics on the track frozen at ``t`` from that pose,
    with a Newton polish every :data:`SETTLE_CHUNK` seconds. With ``free_rings`` a free
    flange ring that touches the rail at the solution is then solved for as well.
    """
    start = _rigid_start(model, y0, positions, t)
    try:
        y = _newton_solve(model, start, _Unknowns(model, positions), t)
    except _NotConverged:
        y = _settle(model, start, positions, t)
    if free_rings:
        y = _solve_touching_rings(model, y, positions, t)
    return y


def _solve_touching_rings(model: Model, y: np.ndarray, positions, t: float) -> np.ndarray:
    """``y`` with the free flange rings that touch the rail solved for as well, each
    started where its flange point rolls (Ω = V / r at that point: at its tread's rate the
    flange slides and the saturated creep torque gives Newton no slope)."""
    touching = _touching_rings(model, y, t)
    if touching.size == 0:
        return y
    ev = model.evaluate(t, y)
    start = y.copy()
    for ring, _tread, iw, side in model.rings:
        if ring in touching:
            start[K.SPIN0 + ring] = model.speed / ev.contacts[iw, side, 1, K.C_R]
    try:
        return _newton_solve(model, start, _Unknowns(model, positions, touching), t)
    except _NotConverged:
        return y  # the ring starts at its tread's rate and spins up in milliseconds


def _touching_rings(model: Model, y: np.ndarray, t: float) -> np.ndarray:
    """Spin indices of the free flange rings whose flange touches the rail at ``y``."""
    if model.rings.size == 0:
        return np.zeros(0, dtype=int)
    ev = model.evaluate(t, y)
    on = ev.contacts[model.rings[:, 2], model.rings[:, 3], 1, K.C_N] > 0.0
    return model.rings[on, 0]


def _settle(model: Model, start: np.ndarray, positions, t: float) -> np.ndarray:
    """Settling run from ``start``: the right-hand side at the frozen time ``t`` integrated
    in pseudo-time (RK45, the run's default tolerances), the held positions fixed, the
    car body's reference following the frame; every SETTLE_CHUNK a Newton polish (rates
    zero) is tried and returned if it converges, or the settled state itself if it is an
    accepted equilibrium. Raises EquilibriumError if the bogie derails on the frozen track
    (SETTLE_LIFT, SETTLE_LATERAL), or after SETTLE_TIME or SETTLE_MAX_STEPS."""
    held = np.array([i for i in range(K.NQ) if i not in set(positions)], dtype=int)
    unknowns = _Unknowns(model, positions)

    def rhs(_tau, y):
        model.par[_REFS] = y[[2, 3, 4]]
        d = model.rhs(t, y)
        d[held] = 0.0
        d[held + K.NQ] = 0.0
        return d

    solver = integrate.RK45(rhs, 0.0, start.copy(), SETTLE_TIME, rtol=1e-4, atol=1e-6)
    last, chunk, steps = None, SETTLE_CHUNK, 0
    while solver.status == "running":
        solver.step()
        steps += 1
        y = solver.y
        if solver.status == "failed" or not np.all(np.isfinite(y)):
            raise _equilibrium_error(model, t, "the settling run failed", False)
        derailed = _derailment(model, t, y)  # at the frozen time t, not the pseudo-time
        if derailed:
            raise _equilibrium_error(model, t, derailed, True)
        if steps > SETTLE_MAX_STEPS:
            raise _equilibrium_error(model, t, f"more than {SETTLE_MAX_STEPS} steps", False)
        if solver.t < chunk and solver.status == "running":
            continue
        chunk += SETTLE_CHUNK
        y = y.copy()
        y[K.NQ : K.SPIN0] = 0.0
        unknowns.tie_rings(y)
        try:
            return _newton_solve(model, y, unknowns, t)
        except _NotConverged as exc:
            last = exc
        if _accepted(model, y, unknowns, t):
            return y
    raise _equilibrium_error(model, t, last.worst() if last else "no polish tried", False)


def _accepted(model: Model, y: np.ndarray, unknowns: _Unknowns, t: float) -> bool:
    """Whether ``y`` (rates zero, rings tied) is an accepted equilibrium for ``unknowns``;
    leaves the car body's references at ``y``."""
    return bool(np.all(np.abs(unknowns.residual(model, y, t)) <= unknowns.tolerance))


def _derailment(model: Model, t: float, y: np.ndarray) -> str:
    """Why the settling state ``y`` is derailed, as text ("" if it is not)."""
    lift = model.wheel_lift(t, y)
    if lift.max() > SETTLE_LIFT:
        iw, js = np.unravel_index(np.argmax(lift), lift.shape)
        return f"wheelset{iw + 1} {('left', 'right')[js]} wheel lifts over {SETTLE_LIFT * 1e3:g} mm"
    lateral = np.abs(y[[K.WS[0] + 1, K.WS[1] + 1]])
    if lateral.max() > SETTLE_LATERAL:
        return f"a wheelset moves over {SETTLE_LATERAL * 1e3:g} mm laterally"
    return ""


def _equilibrium_error(model: Model, t: float, why: str, derailed: bool) -> EquilibriumError:
    """The error of a start without equilibrium: where, why, and what to change."""
    s = model.start_distance + model.speed * t
    kappa = float(track_at(model.track_table, s)[0])
    track = f"R = {1.0 / abs(kappa):.0f} m" if abs(kappa) > 1e-9 else "straight track"
    track += f", cant {float(model.track.cant(s)) * 1e3:.0f} mm"
    where = (
        f"run.start_distance_m = {model.start_distance:g} m ({track}, {model.speed * 3.6:g} km/h)"
    )
    if derailed:
        return EquilibriumError(
            f"no static equilibrium at {where}: the bogie derails there even on the frozen "
            f"track ({why}); start on tangent track or lower run.speed_kmh"
        )
    return EquilibriumError(
        f"static equilibrium not found at {where}: neither Newton nor a {SETTLE_TIME:g} s "
        f"settling run on the frozen track reached it ({why}); start a few metres away or "
        "on tangent track, or reduce run.initial"
    )


def _local_tracks(model: Model, t: float) -> list[tuple[float, float, float, float]]:
    """Per wheelset, the pose of its local track frame in the bogie frame at time t [s]:
    (lateral offset [m], heading [rad], cant-angle difference [rad], vertical irregularity
    [m]), by the same formulas as ``bogiesim.simulation._rhs_kernel.rhs_kernel``."""
    s = model.par[K.P_S0] + model.speed * t
    kap0, _dk0, phc0, *_ = track_at(model.track_table, s)
    out = []
    for x in (model.par[K.P_XW], -model.par[K.P_XW]):
        kap1, _dk1, phc1, _dp1, lat1, _dl1, vert1, _dv1 = track_at(model.track_table, s + x)
        offset = x * x * (2.0 * kap0 + kap1) / 6.0 + lat1
        out.append((offset, x * (kap0 + kap1) / 2.0, phc1 - phc0, vert1))
    return out


def _rigid_start(model: Model, y0: np.ndarray, positions, t: float) -> np.ndarray:
    """``y0`` with each wheelset at rest on its rails (rigid contact of both wheels at its
    lateral position and yaw in its local track frame, plus a typical Hertz approach of
    0.1 mm) and the frame at their mean height; all rates zero, spins kept. If the lateral
    positions are unknowns, the wheelsets start on their local track centrelines."""
    y = np.array(y0, dtype=float)
    y[K.NQ : K.SPIN0] = 0.0
    solve_lateral = set(_LATERAL) <= set(positions)
    for iw, (o, local) in enumerate(zip(K.WS, _local_tracks(model, t), strict=True)):
        offset, heading, roll, vert = local
        if solve_lateral:
            y[o + 1], y[o + 4] = offset, heading
        y_local, yaw_local = y[o + 1] - offset, y[o + 4] - heading
        z, phi, ok = rigid_pose(
            model.wheel, model.rail, model.wr[0], model.wheel, model.rail, model.wr[1],
            y_local, yaw_local, 1e-10, 50,
        )  # fmt: skip
        if not ok:
            raise EquilibriumError(
                f"static equilibrium at run.start_distance_m = {model.start_distance:g} m: "
                f"wheelset{iw + 1} has no rigid contact position at {y_local * 1e3:g} mm "
                f"lateral and {yaw_local * 1e3:g} mrad yaw to its track; reduce run.initial"
            )
        y[o + 2] = vert + z + 1e-4
        y[o + 3] = roll + phi
    y[2] = 0.5 * (y[K.WS[0] + 2] + y[K.WS[1] + 2])
    return y


def _newton_solve(model: Model, y_start: np.ndarray, u: _Unknowns, t: float) -> np.ndarray:
    """Zero accelerations of the unknowns ``u`` from ``y_start``, rates zero.

    A tied free flange ring is held at its tread's spin rate (off the rail its only torque
    is the regularised bearing drag, whose flat tanh would stall Newton; where it touches
    at the start it spins up or down in the first milliseconds). Damped Newton with a
    finite-difference Jacobian (:func:`_newton`; scipy's root methods wander off to lifted
    wheels or stop early on the contact's strong nonlinearity). Raises _NotConverged unless
    every residual is within its accepted value (:data:`EQUILIBRIUM_TOLERANCE`).
    """
    y = np.array(y_start, dtype=float)
    y[K.NQ : K.SPIN0] = 0.0
    origin = y[u.idx].copy()

    def residual(x):
        y[u.idx] = origin + x * u.scale
        u.tie_rings(y)
        return u.residual(model, y, t) * 1e-2

    x = _newton(residual, np.zeros(u.idx.size), u.steps)
    ratio = np.abs(residual(x) * 1e2) / u.tolerance  # leaves y, the references at x
    if not np.all(ratio <= 1.0):  # also catches NaN
        raise _NotConverged(ratio, u.names)
    implausible = _implausible_spin(model, y)
    if implausible:
        raise _NotConverged(ratio, u.names, implausible)
    out = np.array(y_start, dtype=float)
    out[u.idx] = y[u.idx]
    u.tie_rings(out)
    return out


#: Spin rates outside (1 ± this) V / r0 are not a rolling wheel: the S1002 tread and flange
#: radii lie within ~7 % of r0. Newton can land on such a state where a wheel carries no
#: load (its spin has no torque, and the gyroscopic moment of an absurd spin then holds the
#: wheelset's roll), which is no equilibrium to start from.
SPIN_PLAUSIBLE = 0.2


def _implausible_spin(model: Model, y: np.ndarray) -> str:
    """Why the spin rates of ``y`` are not those of rolling wheels ("" if they are)."""
    rolling = model.speed / model.r0
    spins = y[K.SPIN0 :]
    bad = np.abs(spins / rolling - 1.0) > SPIN_PLAUSIBLE
    if not bad.any():
        return ""
    k = int(np.argmax(bad))
    name = model.layout.names()[K.SPIN0 + k].replace(".", " ")
    return f"{name} rate {spins[k]:.4g} rad/s is no rolling wheel's (V / r0 = {rolling:.4g})"


def _newton(
    fun, x0: np.ndarray, steps: np.ndarray, tol: float = 1e-10, max_iter: int = 50
) -> np.ndarray:
    """Damped Newton iteration for fun(x) = 0 with a forward-difference Jacobian (step
    ``steps[j]`` in unknown j).

    Stops at ``|fun| < tol``, after ``max_iter`` iterations, or when no step along the
    Newton direction (halved down to 1e-4) reduces ``|fun|``; returns the last iterate.
    """
    x = np.array(x0, dtype=float)
    f = fun(x)
    if not np.all(np.isfinite(f)):
        return x
    for _ in range(max_iter):
        norm = np.linalg.norm(f)
        if norm < tol:
            break
        jac = np.empty((f.size, x.size))
        for j in range(x.size):
            xp = x.copy()
            xp[j] += steps[j]
            jac[:, j] = (fun(xp) - f) / steps[j]
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]
        lam = 1.0
        while lam > 1e-4:
            xn = x + lam * step
            fn = fun(xn)
            if np.all(np.isfinite(fn)) and np.linalg.norm(fn) < norm:
                break
            lam *= 0.5
        else:
            break  # no descent along the Newton direction: a kink or the residual's noise
        x, f = xn, fn
    return x
