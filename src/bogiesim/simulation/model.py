"""The vehicle model: assembly of the kernel arrays and the Python face of the right-hand side.

:func:`build_model` turns a validated scenario (or its parts) into a :class:`Model` that
holds every array the numba right-hand side (:mod:`bogiesim.simulation._rhs_kernel`) needs,
built once: the vehicle file's topology expanded into bodies and elements
(:mod:`bogiesim.vehicle.topology`) and assembled into tables with the wheel design's spin
bodies (:mod:`bogiesim.vehicle.assembly`), the track, profiles and contact parameters.
``Model.rhs(t, y)`` is the thin wrapper the integrator calls; ``Model.evaluate(t, y)`` runs
the same kernel and returns the contact quantities and criteria of that evaluation, which is
what the recorder writes. :func:`static_state` finds the initial equilibrium.

Model and assumptions: ``docs/dynamics.md``.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy import integrate

from bogiesim._numba import compiled_entry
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
from bogiesim.vehicle.assembly import RingBearing, VehicleArrays, assemble_vehicle
from bogiesim.vehicle.bogie import StateLayout, WheelDesign
from bogiesim.vehicle.fields import (
    DOF_PITCH,
    DOF_ROLL,
    DOF_X,
    DOF_Y,
    DOF_YAW,
    DOF_Z,
    KIND_RIGID,
    KIND_WHEELSET,
)
from bogiesim.vehicle.parameters import G_STANDARD, AnyVehicleParameters, load_vehicle
from bogiesim.vehicle.topology import VehicleTopology, expand

#: Unknowns of the equilibrium, by body kind. Vertical set: x, z, roll, pitch of a rigid
#: body (bogie frame, free car body), x, z, roll of a wheelset. Lateral set: y, yaw.
VERTICAL_DOFS = {
    KIND_RIGID: (DOF_X, DOF_Z, DOF_ROLL, DOF_PITCH),
    KIND_WHEELSET: (DOF_X, DOF_Z, DOF_ROLL),
}
LATERAL_DOFS = {KIND_RIGID: (DOF_Y, DOF_YAW), KIND_WHEELSET: (DOF_Y, DOF_YAW)}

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
#: frozen track the vehicle derails, so there is no equilibrium to start from.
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
    bodies: np.ndarray  # [body row, B_*]


@dataclass
class Model:
    """Everything the right-hand side needs, as plain arrays (built by :func:`build_model`)."""

    design: WheelDesign
    vehicle: AnyVehicleParameters
    topology: VehicleTopology
    track: Track
    speed: float  # [m/s]
    start_distance: float  # [m]
    par: np.ndarray
    arrays: VehicleArrays
    track_table: TrackTable
    wheel: ProfileTable
    rail: ProfileTable
    wr: np.ndarray
    htable: object  # the normal model's tables (bogiesim.contact.tables.contact_tables)
    ktable: np.ndarray
    creep_p: np.ndarray
    rail_condition: RailCondition | None = None
    #: what :meth:`set_speed` needs to rebuild ``creep_p``: the creep model's name and the
    #: (tread, flange) parameter sets, whose ``speed`` it resets (None: creep_p is kept)
    creep_settings: tuple[str, tuple[dict, dict]] | None = None
    #: whether the track-following car body's references (its pose) have been set by an
    #: equilibrium solve (:func:`static_state`); until then the first solve sets them
    references_set: bool = field(default=False, init=False)
    layout: StateLayout = field(init=False)
    _buf: np.ndarray = field(init=False, repr=False)
    _rec: tuple = field(init=False, repr=False)
    _args: tuple = field(init=False, repr=False)
    _rhs_args: tuple = field(init=False, repr=False)
    _kernel: object = field(default=None, init=False, repr=False)  # rhs's compiled kernel
    _kernel_args: tuple | None = field(default=None, init=False, repr=False)  # ... for these
    _last_t: float = field(default=math.nan, init=False, repr=False)
    _last_y: np.ndarray = field(init=False, repr=False)
    nfev: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.layout = self.arrays.layout
        self._buf = np.zeros((MAXPTS, NFIELDS))
        self._rec = self.new_records()
        self._last_y = np.full(self.layout.size, math.nan)
        a = self.arrays
        # the kernel's arguments after the records, in its order, built once
        self._args = (
            self.par, a.bodies, a.springs, a.contacts, a.spins, a.tables, self.track_table,
            self.wheel, self.rail, self.wr, self.htable, self.ktable, self.creep_p, self._buf,
        )  # fmt: skip
        self._rhs_args = (*self._rec, *self._args)  # what rhs passes after (t, y, dydt)

    @property
    def cpar(self) -> np.ndarray:
        """The contact parameters (``bogiesim.contact.fields.CP_*``): a view into ``par``."""
        return self.par[K.P_CONTACT : K.P_CONTACT + NCP]

    @property
    def r0(self) -> float:
        """Nominal rolling radius [m]."""
        return float(self.wr[0, WR_R0])

    @property
    def wheelsets(self) -> tuple[str, ...]:
        """Names of the wheelsets, leading first (the first axis of the contact records)."""
        return self.topology.wheelsets

    @property
    def spin_inertia(self) -> np.ndarray:
        """Spin inertia of every spin body [kg m^2], in state order."""
        return self.arrays.spins["inertia"]

    @property
    def rings(self) -> np.ndarray:
        """Free flange rings as rows (ring spin, spin it rides on, wheelset, side), int64."""
        sp = self.arrays.spins
        k = np.nonzero(sp["rides_on"] >= 0)[0]
        return np.stack([k, sp["rides_on"][k], sp["contact"][k], sp["side"][k]], axis=1)

    @property
    def wheel_load(self) -> float:
        """Static vertical load of one wheel [N]: the weight on the rails over the wheels."""
        return self.topology.mass * G_STANDARD / (2 * len(self.wheelsets))

    def new_records(self) -> tuple[np.ndarray, ...]:
        """Zeroed recording arrays of the kernel (contacts, wheels, wheelsets, totals,
        bodies)."""
        nws, nb = len(self.topology.wheelsets), len(self.topology.bodies)
        return (
            np.zeros((nws, 2, 2, K.NC)),
            np.zeros((nws, 2, K.NW)),
            np.zeros((nws, K.NS)),
            np.zeros(K.NG),
            np.zeros((nb, K.NB)),
        )

    def kernel_args(self) -> tuple:
        """The kernel's arguments after ``(t, y, dydt, *records)``, for a caller that calls
        :func:`bogiesim.simulation._rhs_kernel.rhs_kernel` directly."""
        return self._args

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """State derivative at time t [s] (the integrator's right-hand side)."""
        y = np.ascontiguousarray(y, dtype=np.float64)  # the one type the kernel is called with
        if y.shape != self._last_y.shape:
            raise ValueError(f"state: shape {y.shape}, the model's is {self._last_y.shape}")
        dydt = np.empty_like(y)
        if self._kernel_args is self._rhs_args:
            self._kernel(t, y, dydt, *self._rhs_args)  # t: numba converts any real number
        else:  # the first call, or the arguments were rebuilt: through the dispatcher (it
            # compiles or loads), then its compiled version without the type resolution
            K.rhs_kernel(float(t), y, dydt, *self._rhs_args)
            self._kernel = compiled_entry(K.rhs_kernel, (float(t), y, dydt, *self._rhs_args))
            self._kernel_args = self._rhs_args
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
        rec = self.new_records()
        K.rhs_kernel(t, y, dydt, *rec, *self._args)
        return Evaluation(float(t), y.copy(), dydt, *rec)

    def set_speed(self, speed: float) -> None:
        """Run this model at ``speed`` [m/s] from now on, reusing everything built.

        The speed enters the kernel through ``par[P_V]`` (the track-following frame, the
        creepages) and the creep law's parameters (a speed-dependent law such as Polach's,
        through :attr:`creep_settings`); both are updated in place, so the kernel arguments
        built once stay valid. The car body's references and the state are not touched: a
        state carried to the new speed needs its spin rates scaled with it
        (``bogiesim.analysis.bifurcation.retarget``). Costs microseconds against a second
        or so for :func:`build_model`.
        """
        if not (speed > 0.0 and math.isfinite(speed)):
            raise ValueError(f"speed must be a positive finite number [m/s], got {speed!r}")
        self.speed = float(speed)
        self.par[K.P_V] = self.speed
        if self.creep_settings is not None:
            name, regions = self.creep_settings
            self.creep_p[:] = creep_parameter_rows(name, regions, self.speed)
        self._last_t = math.nan  # the records of the last rhs call were at the old speed

    def nominal_state(self) -> np.ndarray:
        """Zero displacements and rates, every spin body rolling at V / r0."""
        y = np.zeros(self.layout.size)
        y[self.layout.spin0 :] = self.speed / self.r0
        return y


def _parameter_vector(
    speed: float,
    start_distance: float,
    mu: tuple[float, float],
    creep_model: str,
    nx: int,
    ny: int,
    normal: str = "hertz",
) -> np.ndarray:
    """The kernel's parameter vector ``par`` (indices ``P_*`` of the kernel module)."""
    p = np.zeros(K.NPAR)
    p[K.P_V] = speed
    p[K.P_G] = G_STANDARD
    p[K.P_S0] = start_distance
    p[K.P_CONTACT : K.P_CONTACT + NCP] = contact_parameters(
        mu_tread=mu[0], mu_flange=mu[1], creep_model=creep_model, nx=nx, ny=ny, normal=normal
    )
    return p


def build_model(
    scenario, *, vehicle: AnyVehicleParameters | None = None, wheel: Profile | None = None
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
    regions = tuple(
        {**region.model_params(cs.model, speed=speed), **cs.parameters}
        for region in (condition.tread, condition.flange)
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
        creep_p=creep_parameter_rows(cs.model, regions, speed),
        nx=cs.nx,
        ny=cs.ny,
        design_settings=vs,
        rail_condition=condition,
        normal=cs.normal,
        creep_settings=(cs.model, regions),
    )


def creep_parameter_rows(name: str, regions: tuple[dict, dict], speed: float) -> np.ndarray:
    """The kernel's creep parameters ``creep_p`` (rows tread, flange) of creep model
    ``name`` at ``speed`` [m/s]: each region's settings with the speed set where the law
    takes one (``bogiesim.contact.conditions.RegionCondition.model_params``)."""
    return np.array(
        [
            model_parameters(name, {**params, "speed": speed} if "speed" in params else params)
            for params in regions
        ]
    )


def assemble(
    *,
    design: WheelDesign,
    vehicle: AnyVehicleParameters,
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
    creep_settings: tuple[str, tuple[dict, dict]] | None = None,
) -> Model:
    """Assemble a :class:`Model` from its parts (what :func:`build_model` and tests use).

    ``design_settings`` is the scenario's ``vehicle`` section (flange ring inertia and
    bearing); ``normal`` the normal-contact model
    (``bogiesim.contact.parameters.NORMAL_MODELS``); ``creep_settings`` what
    :meth:`Model.set_speed` needs to rebuild a speed-dependent ``creep_p``."""
    if not (speed > 0.0 and math.isfinite(speed)):
        raise ValueError(f"speed must be a positive finite number [m/s], got {speed!r}")
    for name, val in zip(("mu_tread", "mu_flange"), mu, strict=True):
        if not (0.0 < val < 2.0):
            raise ValueError(f"{name} must be in (0, 2), got {val!r}")
    r0 = float(wr[0, WR_R0])
    topology = expand(vehicle, r0)
    vs = design_settings
    bearing = RingBearing(
        vs.flange_bearing_mu, vs.flange_bearing_diameter, vs.flange_bearing_drag,
        vs.flange_bearing_slip,
    )  # fmt: skip
    arrays = assemble_vehicle(topology, design, vs.flange_ring_inertia, bearing)
    # the track is sampled beyond both ends by the vehicle's length and 10 m
    margin = 10.0 + 2 * max(topology.lead, topology.trail)
    par = _parameter_vector(speed, start_distance, mu, creep_model, nx, ny, normal)
    return Model(
        design=design,
        vehicle=vehicle,
        topology=topology,
        track=track,
        speed=speed,
        start_distance=start_distance,
        par=par,
        arrays=arrays,
        track_table=track.table(margin=margin),
        wheel=wheel,
        rail=rail,
        wr=np.ascontiguousarray(wr, dtype=np.float64),
        htable=contact_tables(par[K.P_CONTACT : K.P_CONTACT + NCP]),
        ktable=kalker_table(),
        creep_p=np.ascontiguousarray(creep_p, dtype=np.float64),
        rail_condition=rail_condition,
        creep_settings=creep_settings,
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
    equilibrium). For a vehicle on two bogies the disturbance pairs (leading, trailing
    wheelset) apply to each bogie and ``frame_lateral`` to both frames. Raises
    :class:`EquilibriumError` if no equilibrium is found.
    """
    if start not in START_MODES:
        raise ValueError(f"start {start!r} unknown; valid: {', '.join(START_MODES)}")
    settled = start == "settled"
    # the run's start sets the car body's references at its own pose (as before issue 13)
    y = quasi_static_state(model, set_references=True) if settled else model.nominal_state()
    if initial is None or not _has_disturbance(initial):
        return y if settled else static_state(model, y, set_references=True)
    lay = model.layout
    for iw, name in enumerate(model.wheelsets):
        j = iw % 2  # the (leading, trailing) pair applies to every bogie
        y[lay.position(name, "y")] += initial.wheelset_lateral[j]
        y[lay.position(name, "yaw")] += initial.wheelset_yaw[j]
        y[lay.velocity(name, "y")] += initial.wheelset_lateral_velocity[j]
    for name in lay.body_names:
        if name.startswith("frame"):
            y[lay.position(name, "y")] += initial.frame_lateral
    return static_state(model, y, free_rings=settled, set_references=True)


def _has_disturbance(initial) -> bool:
    values = (
        *initial.wheelset_lateral,
        *initial.wheelset_yaw,
        *initial.wheelset_lateral_velocity,
        initial.frame_lateral,
    )
    return any(v != 0.0 for v in values)


def static_state(
    model: Model,
    y0: np.ndarray,
    t: float = 0.0,
    *,
    free_rings: bool = False,
    set_references: bool = False,
) -> np.ndarray:
    """``y0`` moved to static equilibrium in its longitudinal and vertical positions and spins.

    Solves for frame x, z, roll, pitch, wheelset x, z, roll and every spin rate with zero
    accelerations, the lateral positions and yaw angles of ``y0`` held, the other rates as
    in ``y0`` (zero while solving). A free flange ring starts at its tread's spin rate, or
    with ``free_rings`` at its own equilibrium where it touches the rail.

    References: a track-following car body rides at a reference z, roll and pitch (the
    model's, ``arrays.bodies["pose"]``) at which the secondary springs carry exactly its
    load. The first solve on a model (or one with ``set_references``) sets them: the car
    body takes its carrier's z, roll and pitch while solving and keeps them at the
    solution. Every later solve holds them: it does not change the model, so a displaced
    or hunting state can be solved for without moving the car body under the model's other
    users (a failed solve leaves the model as it was, too). Without this the
    wheelsets would drop onto the rails and ring on the Hertz springs, and a wheel touching
    in two points (S1002 on UIC60 1:40 near the centre) would start with creep. Method:
    :func:`_equilibrium`. Raises :class:`EquilibriumError` if no equilibrium is found.
    """
    positions = _dofs(model, VERTICAL_DOFS)
    return _equilibrium(model, y0, positions, t, free_rings, set_references)


def quasi_static_state(model: Model, t: float = 0.0, *, set_references: bool = False) -> np.ndarray:
    """The bogie's quasi-static equilibrium at time t [s]: every position and spin rate.

    As :func:`static_state`, with the lateral positions and yaw angles of the frame and the
    wheelsets also unknowns, all rates zero in the track-following frame and a free flange
    ring that touches the rail at its own equilibrium spin rate. In a curve of constant
    curvature and cant this is the steady curving state (the bogie frame turns at V κ; the
    creep, flange and suspension forces balance the uncompensated centrifugal load); on
    straight level track it is the centred bogie; in a transition it is the equilibrium on
    the track frozen at ``s_start + V t`` (the rates with which the state follows the
    changing track, of order V d/ds of the curving offsets, start at zero). The car
    body's references as in :func:`static_state`.
    Raises :class:`EquilibriumError` if no equilibrium is found.
    """
    positions = _dofs(model, VERTICAL_DOFS) + _dofs(model, LATERAL_DOFS)
    return _equilibrium(model, model.nominal_state(), positions, t, True, set_references)


def equilibrium_residual(
    model: Model, y: np.ndarray, t: float = 0.0, *, lateral: bool = True, free_rings: bool = True
) -> tuple[float, str]:
    """The largest residual acceleration of the equilibrium unknowns at ``y`` (rates taken
    as zero) over its accepted value (< 1 at an accepted equilibrium), and the name of its
    degree of freedom. ``lateral``: the lateral positions and yaw angles are unknowns
    (:func:`quasi_static_state`) or held (:func:`static_state`); ``free_rings``: a free
    flange ring that touches the rail is an unknown (else it is tied to its tread)."""
    positions = _dofs(model, VERTICAL_DOFS)
    if lateral:
        positions += _dofs(model, LATERAL_DOFS)
    y = np.array(y, dtype=float)
    y[model.layout.nq : model.layout.spin0] = 0.0
    rings = _touching_rings(model, y, t) if free_rings else ()
    u = _Unknowns(model, positions, rings, follow=not model.references_set)
    u.tie_rings(y)
    with _references_kept(model):
        ratio = np.abs(u.residual(model, y, t)) / u.tolerance
    k = int(np.argmax(ratio))
    return float(ratio[k]), u.names[k]


def _dofs(model: Model, by_kind: dict) -> tuple[int, ...]:
    """State indices of the degrees of freedom ``by_kind[body kind]`` of every body, in body
    order (a kind not in ``by_kind``, the track-following one, has none)."""
    bodies = model.arrays.bodies
    out = []
    for b in range(bodies.size):
        for d in by_kind.get(int(bodies["kind"][b]), ()):
            q = int(bodies["dof"][b, d])
            if q >= 0:
                out.append(q)
    return tuple(out)


def _translations(model: Model) -> frozenset[int]:
    """State indices of every body's x, y and z."""
    dof = model.arrays.bodies["dof"]
    return frozenset(int(q) for q in dof[:, (DOF_X, DOF_Y, DOF_Z)].ravel() if q >= 0)


def _follow_carriers(model: Model, y: np.ndarray) -> None:
    """A track-following body takes its carrier's z, roll and pitch (about the carrier's
    centre of mass): at equilibrium it carries exactly its load."""
    bodies, rows = model.arrays.bodies, model.arrays.body_rows
    for spec in model.topology.bodies:
        if spec.kind == "track":
            c = rows[spec.carrier]
            for d in (DOF_Z, DOF_ROLL, DOF_PITCH):
                q = bodies["dof"][c, d]
                bodies["pose"][rows[spec.name], d] = y[q] if q >= 0 else 0.0


class _Unknowns:
    """The unknowns of one equilibrium solve: state indices, their residual indices (the
    accelerations), scales, finite-difference steps and accepted residuals."""

    def __init__(
        self, model: Model, positions, free_rings=(), spins: bool = True, follow: bool = True
    ):
        self.follow = follow  # the car body's references follow the carriers while solving
        pos = np.array(positions, dtype=int)
        lay = model.layout
        self.spin0 = lay.spin0
        nspin = lay.size - lay.spin0 if spins else 0
        free = set(int(k) for k in free_rings)
        rings = model.rings
        self.tied = np.array([r for r in rings if int(r[0]) not in free], dtype=int)
        self.tied = self.tied.reshape(-1, rings.shape[1])
        tied = set(self.tied[:, 0].tolist())
        spins = np.array([k for k in range(nspin) if k not in tied], dtype=int)
        self.idx = np.concatenate([pos, lay.spin0 + spins])
        self.res = self.idx + np.where(self.idx < lay.nq, lay.nq, 0)
        # unknowns scaled to O(1): positions 0.1 mm / 1 mrad, spins 0.01 rad/s
        translations = _translations(model)
        self.scale = np.array(
            [1e-4 if i in translations else 1e-3 for i in pos] + [1e-2] * spins.size
        )
        # finite-difference steps in scaled units: 1e-6 (0.1 nm, 1 nrad, 1e-8 rad/s); the
        # lateral positions and yaw angles move the contact points, which the search
        # places to 10 nm, so they take 1e-3 (0.1 um, 1 urad), where that noise is ~1 %
        lateral = set(_dofs(model, LATERAL_DOFS))
        self.steps = np.array([1e-3 if i in lateral else 1e-6 for i in pos] + [1e-6] * spins.size)
        self.tolerance = _accepted_residuals(model, self.idx)
        names = model.layout.names()
        self.names = [names[i].replace(".", " ") for i in self.idx]

    def tie_rings(self, y: np.ndarray) -> None:
        """Tied free flange rings at their tread's spin rate (in place)."""
        y[self.spin0 + self.tied[:, 0]] = y[self.spin0 + self.tied[:, 1]]

    def residual(self, model: Model, y: np.ndarray, t: float) -> np.ndarray:
        """The accelerations of the unknowns at ``y`` (rings tied; the references at ``y``
        if :attr:`follow`, else the model's). A tied
        ring and its tread spin as one body: the tread's residual is the pair's angular
        acceleration (else a tread off the rail, riding on its ring, would have no torque
        and an undetermined spin)."""
        if self.follow:
            _follow_carriers(model, y)
        d = model.rhs(t, y)
        ring, tread = self.spin0 + self.tied[:, 0], self.spin0 + self.tied[:, 1]
        i_r, i_t = model.spin_inertia[self.tied[:, 0]], model.spin_inertia[self.tied[:, 1]]
        d[tread] = (i_t * d[tread] + i_r * d[ring]) / (i_t + i_r)
        return d[self.res]


def _accepted_residuals(model: Model, idx: np.ndarray) -> np.ndarray:
    """Accepted residual acceleration of each unknown [m/s^2, rad/s^2]: the force
    EQUILIBRIUM_TOLERANCE * Q0 (moment: * Q0 r0) over its body's mass or inertia, Q0 the
    static wheel load."""
    force = EQUILIBRIUM_TOLERANCE * model.wheel_load
    moment = force * model.r0
    bodies, lay = model.arrays.bodies, model.layout
    inertia = np.empty(lay.size - lay.nq)  # per position, then per spin body
    for b in range(bodies.size):
        for d in range(6):
            q = bodies["dof"][b, d]
            if q >= 0:
                inertia[q] = bodies["mass"][b] if d < 3 else bodies["inertia"][b, d - 3]
    inertia[lay.nq :] = model.spin_inertia
    where = np.where(idx < lay.nq, idx, idx - lay.nq)
    load = np.where(np.isin(idx, list(_translations(model))), force, moment)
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


def _equilibrium(
    model: Model, y0: np.ndarray, positions, t: float, free_rings: bool, set_references: bool
):
    """Equilibrium of ``positions`` and the spins, the other positions held at ``y0``.

    First a damped Newton solve from the rigid contact pose. If that fails (the contact's
    kinks and point jumps can send it off to lifted wheels, or a soft mode such as the
    lateral one of independent wheels leaves it stalled on the right-hand side's noise), a
    settling run: the bogie's own dynamics on the track frozen at ``t`` from that pose,
    with a Newton polish every :data:`SETTLE_CHUNK` seconds. With ``free_rings`` a free
    flange ring that touches the rail at the solution is then solved for as well. The car
    body's references follow the carriers (and stay at the solution) only if
    ``set_references`` or the model has none yet; otherwise, and if the solve fails, the
    model is left as it was.
    """
    follow = set_references or not model.references_set
    with _references_kept(model, unless_done=follow):
        start = _rigid_start(model, y0, positions, t)
        start = _suspended_start(model, start, positions, t, follow)
        try:
            y = _newton_solve(model, start, _Unknowns(model, positions, follow=follow), t)
        except _NotConverged:
            y = _settle(model, start, positions, t, follow)
        if free_rings:
            y = _solve_touching_rings(model, y, positions, t, follow)
        if follow:
            _follow_carriers(model, y)
    if follow:
        model.references_set = True
    return y


@contextmanager
def _references_kept(model: Model, unless_done: bool = False):
    """Restore the car body's references on leaving the block; with ``unless_done``
    only if the block raises (a solve that sets them keeps its result)."""
    pose = model.arrays.bodies["pose"]
    saved = pose.copy()
    try:
        yield
    except BaseException:
        pose[:] = saved
        raise
    if not unless_done:
        pose[:] = saved


def _suspended_start(model: Model, y: np.ndarray, positions, t: float, follow: bool) -> np.ndarray:
    """``y`` with the bodies that rest on no wheelset (a car body on its bogies) where their
    suspension alone holds them, the bodies below them held (a Newton solve of their
    positions; linear springs converge at once, the bump stop in a few steps). In a curve a
    car body's centre lies a versine off the centreline under it (0.14-0.18 m for 19 m
    between bogies at R = 250 m): from the centreline the full solve would start with the
    bogies pulled far off their tracks."""
    topo = model.topology
    on_wheelsets = {s.b for s in topo.springs if s.a in topo.wheelsets}
    on_wheelsets |= {s.a for s in topo.springs if s.b in topo.wheelsets}
    lay = model.layout
    upper = [b for b in lay.body_names if b not in topo.wheelsets and b not in on_wheelsets]
    dofs = {lay.position(b, d) for b in upper for d in lay.dofs(b)}
    sub = [i for i in positions if i in dofs]
    if not sub:
        return y
    u = _Unknowns(model, sub, spins=False, follow=follow)
    out = np.array(y, dtype=float)
    origin = out[u.idx].copy()

    def residual(x):
        out[u.idx] = origin + x * u.scale
        u.tie_rings(out)
        return u.residual(model, out, t) * 1e-2

    x = _newton(residual, np.zeros(u.idx.size), u.steps)
    residual(x)
    return out


def _solve_touching_rings(
    model: Model, y: np.ndarray, positions, t: float, follow: bool
) -> np.ndarray:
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
            start[model.layout.spin0 + ring] = model.speed / ev.contacts[iw, side, 1, K.C_R]
    try:
        unknowns = _Unknowns(model, positions, touching, follow=follow)
        return _newton_solve(model, start, unknowns, t)
    except _NotConverged:
        return y  # the ring starts at its tread's rate and spins up in milliseconds


def _touching_rings(model: Model, y: np.ndarray, t: float) -> np.ndarray:
    """Spin indices of the free flange rings whose flange touches the rail at ``y``."""
    rings = model.rings
    if rings.size == 0:
        return np.zeros(0, dtype=int)
    ev = model.evaluate(t, y)
    on = ev.contacts[rings[:, 2], rings[:, 3], 1, K.C_N] > 0.0
    return rings[on, 0]


def _settle(model: Model, start: np.ndarray, positions, t: float, follow: bool) -> np.ndarray:
    """Settling run from ``start``: the right-hand side at the frozen time ``t`` integrated
    in pseudo-time (RK45, the run's default tolerances), the held positions fixed, the
    car body's references following the frame if ``follow``; every SETTLE_CHUNK a Newton
    polish (rates zero) is tried and returned if it converges, or the settled state itself
    if it is an accepted equilibrium.
    Raises EquilibriumError if the bogie derails on the frozen track
    (SETTLE_LIFT, SETTLE_LATERAL), or after SETTLE_TIME or SETTLE_MAX_STEPS."""
    nq, spin0 = model.layout.nq, model.layout.spin0
    held = np.array([i for i in range(nq) if i not in set(positions)], dtype=int)
    unknowns = _Unknowns(model, positions, follow=follow)

    def rhs(_tau, y):
        if follow:
            _follow_carriers(model, y)
        d = model.rhs(t, y)
        d[held] = 0.0
        d[held + nq] = 0.0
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
        y[nq:spin0] = 0.0
        unknowns.tie_rings(y)
        try:
            return _newton_solve(model, y, unknowns, t)
        except _NotConverged as exc:
            last = exc
        if _accepted(model, y, unknowns, t):
            return y
    raise _equilibrium_error(model, t, last.worst() if last else "no polish tried", False)


def _accepted(model: Model, y: np.ndarray, unknowns: _Unknowns, t: float) -> bool:
    """Whether ``y`` (rates zero, rings tied) is an accepted equilibrium for ``unknowns``
    (with ``unknowns.follow`` it leaves the car body's references at ``y``)."""
    return bool(np.all(np.abs(unknowns.residual(model, y, t)) <= unknowns.tolerance))


def _derailment(model: Model, t: float, y: np.ndarray) -> str:
    """Why the settling state ``y`` is derailed, as text ("" if it is not)."""
    lift = model.wheel_lift(t, y)
    if lift.max() > SETTLE_LIFT:
        iw, js = np.unravel_index(np.argmax(lift), lift.shape)
        side = ("left", "right")[js]
        return f"{model.wheelsets[iw]} {side} wheel lifts over {SETTLE_LIFT * 1e3:g} mm"
    lateral = np.abs(y[[model.layout.position(w, "y") for w in model.wheelsets]])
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
            f"no static equilibrium at {where}: the vehicle derails there even on the frozen "
            f"track ({why}); start on tangent track or lower run.speed_kmh"
        )
    return EquilibriumError(
        f"static equilibrium not found at {where}: neither Newton nor a {SETTLE_TIME:g} s "
        f"settling run on the frozen track reached it ({why}); start a few metres away or "
        "on tangent track, or reduce run.initial"
    )


def _local_tracks(model: Model, t: float) -> list[tuple[float, float, float, float]]:
    """Per wheelset, the pose of its local track frame in the wheelset's trajectory frame
    at time t [s]: (lateral offset [m], heading [rad], cant-angle difference [rad], vertical
    irregularity [m]), by the same formulas as ``bogiesim.simulation._rhs_kernel``
    (``local_track``; all zero but the irregularities for a wheelset in its own frame)."""
    s = model.par[K.P_S0] + model.speed * t
    out = []
    for name in model.wheelsets:
        body = model.topology.body(name)
        s0 = s + body.frame_x
        x = body.cg[0]
        kap0, _dk0, phc0, *_ = track_at(model.track_table, s0)
        kap1, _dk1, phc1, _dp1, lat1, _dl1, vert1, _dv1 = track_at(model.track_table, s0 + x)
        offset = x * x * (2.0 * kap0 + kap1) / 6.0 + lat1
        out.append((offset, x * (kap0 + kap1) / 2.0, phc1 - phc0, vert1))
    return out


def _rigid_start(model: Model, y0: np.ndarray, positions, t: float) -> np.ndarray:
    """``y0`` with each wheelset at rest on its rails (rigid contact of both wheels at its
    lateral position and yaw in its local track frame, plus a typical Hertz approach of
    0.1 mm) and every other body at their mean height; all rates zero, spins kept. If the
    lateral positions are unknowns, the wheelsets start on their local track centrelines."""
    lay = model.layout
    y = np.array(y0, dtype=float)
    y[lay.nq : lay.spin0] = 0.0
    solve_lateral = set(_dofs(model, LATERAL_DOFS)) <= set(positions)
    heights = []
    for name, local in zip(model.wheelsets, _local_tracks(model, t), strict=True):
        iy, iz = lay.position(name, "y"), lay.position(name, "z")
        ir, iyaw = lay.position(name, "roll"), lay.position(name, "yaw")
        offset, heading, roll, vert = local
        if solve_lateral:
            y[iy], y[iyaw] = offset, heading
        y_local, yaw_local = y[iy] - offset, y[iyaw] - heading
        z, phi, ok = rigid_pose(
            model.wheel, model.rail, model.wr[0], model.wheel, model.rail, model.wr[1],
            y_local, yaw_local, 1e-10, 50,
        )  # fmt: skip
        if not ok:
            raise EquilibriumError(
                f"static equilibrium at run.start_distance_m = {model.start_distance:g} m: "
                f"{name} has no rigid contact position at {y_local * 1e3:g} mm "
                f"lateral and {yaw_local * 1e3:g} mrad yaw to its track; reduce run.initial"
            )
        y[iz] = vert + z + 1e-4
        y[ir] = roll + phi
        heights.append(y[iz])
    for name in lay.body_names:
        if name not in model.wheelsets and "z" in lay.dofs(name):
            y[lay.position(name, "z")] = float(np.mean(heights))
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
    y[model.layout.nq : model.layout.spin0] = 0.0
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
    spin0 = model.layout.spin0
    spins = y[spin0:]
    bad = np.abs(spins / rolling - 1.0) > SPIN_PLAUSIBLE
    if not bad.any():
        return ""
    k = int(np.argmax(bad))
    name = model.layout.names()[spin0 + k].replace(".", " ")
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
