"""The flange-contact rig: the paper's k_S and flange moments from the multibody contact.

The paper ([1] of :mod:`bogiesim.analysis.analytic`, Figs. 4b and 6b) loads one wheel at an angle of
attack against the rail in a commercial multibody code and reads the stability coefficient
k_S (Eq. 16) and the moments about the flange contact point (Eqs. 23-25) from the simulated
flange contact. This module does the same with bogiesim's own contact
(:func:`bogiesim.contact._wheel_contact_kernel.wheel_contact`, the bogie model's code):

- the **rig** (:class:`Rig`, kernel :mod:`._rig_kernel`): the right wheel of a wheelset,
  yaw held at ψ (flange contact leading), roll held at 0, vertical load Q and lateral guiding
  force Y_G toward the rail, rolling at V; free: lateral and vertical position, the spin of
  the tread and (PKS) of the flange ring on its bearing;
- the **steady state** (:func:`steady_state`): integrated in time from a touching start until
  the forces are steady, then polished by a root solve of the same equations of motion with
  all accelerations and rates zero (the integration's end point is the root's start, so both
  are the same steady state; ``tests/experiments/test_flange_contact.py`` checks that a
  further integration from the root does not move);
- the **flange-contact quantities** (:func:`flange_contact_case`): from the simulated flange
  point, k_S = (Q - F_Z)·tan(β)/Y_G (Eq. 16, β the simulated contact angle, F_Z the vertical
  component of the simulated flange creep force, + upward), M_x = |F_X|·(r_W + h_F) (Eq. 24,
  F_X the longitudinal creep force, r_W + h_F the simulated flange rolling radius),
  M_z = Q·x_F (Eq. 25, x_F the simulated lead of the flange point), and for the PKS wheel
  K_W = Ω_tread/Ω_flange, an output of the simulation; the analytical model
  (:mod:`bogiesim.analysis.analytic`) at the same inputs (simulated β, r_W, h_F, K_W) beside them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass, replace

import numpy as np
from scipy.optimize import brentq, root

from bogiesim.analysis import analytic
from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields as CF
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.conditions import load_rail_condition
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.fields import (
    CP_MU_FLANGE,
    F_GAMMA,
    F_GAP,
    F_R,
    F_REGION,
    MAXPTS,
    NCP,
    NFIELDS,
)
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.parameters import contact_parameters
from bogiesim.contact.tables import contact_tables
from bogiesim.experiments import _rig_kernel as RK
from bogiesim.profiles import flange_face_angle
from bogiesim.resources import find_data_file
from bogiesim.scenario import FlangeClimbScenario, RigBudgetSettings, load_scenario
from bogiesim.simulation._rhs_kernel import datum_gap
from bogiesim.simulation.budget import (
    RECENT_STEPS,
    Budget,
    BudgetExceeded,
    BudgetMeter,
    RecentStates,
    integrate,
)
from bogiesim.vehicle.parameters import load_vehicle

#: wheel designs: traditional (flange fixed to the tread) and free flange ring
DESIGNS = analytic.DESIGNS
#: lateral position [m] of the wheelset where the search for the flange contact starts: the
#: S1002/UIC60 flange touches at ~6.5 mm (tread point at 0.51 rad, flange at 1.22 rad)
Y_START = 6.8e-3
#: time integrated before the root polish [s]: the rig's slowest transient (lateral creep
#: damping m V / C ~ ms, vertical ~120 Hz contact mode damped by Hunt-Crossley) is < 20 ms
SETTLE_TIME = 0.15
#: the rig's lateral and vertical dampers [N s/m]. Without them the wheel at small angles of
#: attack (psi ~ 2 mrad) runs into a 9.5 Hz limit cycle, jumping between the flange and the
#: root contact of S1002 on UIC60 (0.4 mm lateral amplitude, measured). 5e5 N s/m is about
#: critical for the 750 kg wheel on the flange contact's lateral stiffness (~3e8 N/m); a
#: damper exerts no force at rest, so the steady state is the same with or without it.
RIG_DAMPING = 5.0e5


def default_scenario() -> FlangeClimbScenario:
    """The shipped ``scenarios/flange_climb.yaml``."""
    return load_scenario(find_data_file("flange_climb.yaml", "scenarios"))


@dataclass
class Rig:
    """Everything :func:`bogiesim.experiments._rig_kernel.rig_rhs` needs, as plain arrays."""

    design: str  # "TKS" or "PKS"
    par: np.ndarray  # RK.R_*
    wheel: object  # ProfileTable
    rail: object
    wr: np.ndarray  # the right wheel's assembly vector
    htable: object  # the normal model's tables (bogiesim.contact.tables.contact_tables)
    ktable: np.ndarray
    creep_p: np.ndarray
    r0: float  # nominal rolling radius [m]
    beta_max: float  # steepest flange angle of the wheel profile [rad]

    def __post_init__(self) -> None:
        self.buf = np.zeros((MAXPTS, NFIELDS))
        self.out = np.zeros((MAXPTS, W.NK))

    @property
    def speed(self) -> float:
        return float(self.par[RK.R_V])

    @property
    def wheel_load(self) -> float:
        return float(self.par[RK.R_Q])

    @property
    def attack_angle(self) -> float:
        return float(self.par[RK.R_PSI])

    @property
    def cpar(self) -> np.ndarray:
        """The contact parameters (``bogiesim.contact.fields.CP_*``): a view into ``par``."""
        return self.par[RK.R_CONTACT : RK.R_CONTACT + NCP]

    @property
    def mu_flange(self) -> float:
        return float(self.cpar[CP_MU_FLANGE])

    def guiding_force(self, t: float = 0.0) -> float:
        """Y_G(t) = Y_G0 + rate·t [N]."""
        return float(self.par[RK.R_YG0] + self.par[RK.R_YGRATE] * t)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """State derivative (layout in :mod:`._rig_kernel`)."""
        dydt = np.empty(RK.NSTATE)
        RK.rig_rhs(
            t, np.ascontiguousarray(y, dtype=float), dydt, self.par, self.wheel, self.rail,
            self.wr, self.htable, self.ktable, self.creep_p, self.buf, self.out,
        )  # fmt: skip
        return dydt

    def contact(self, y: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(search rows ``F_*``, force rows ``K_*``) of the state y: copies, one per point."""
        n = RK.rig_rhs(
            t, np.ascontiguousarray(y, dtype=float), np.empty(RK.NSTATE), self.par, self.wheel,
            self.rail, self.wr, self.htable, self.ktable, self.creep_p, self.buf, self.out,
        )  # fmt: skip
        return self.buf[:n].copy(), self.out[:n].copy()

    def tread_lift(self, y: np.ndarray) -> float:
        """Vertical gap of the tread [m], 0 while a tread-region point touches; else the
        smallest gap of the tread-region minima (the datum-circle gap if there is none)."""
        geo, frc = self.contact(y)
        tread = geo[:, F_REGION] == 0.0
        if np.any(tread & (frc[:, W.K_ACTIVE] > 0.0)):
            return 0.0
        if np.any(tread):
            return max(0.0, float(geo[tread, F_GAP].min()))
        return max(0.0, float(datum_gap(self.rail, self.wr, y[0], y[1], self.par[RK.R_ROLL])))

    def nominal_state(self, y_lat: float = Y_START) -> np.ndarray:
        """Lateral position ``y_lat``, vertical position in force balance, no rates, spins
        rolling at V/r0."""
        om = self.speed / self.r0
        s = np.array([y_lat, 0.0, 0.0, 0.0, om, om])

        def vertical(z: float) -> float:
            s[1] = z
            return float(self.rhs(0.0, s)[3])

        # z from 3 mm up (wheel clear of the rail: gravity alone, > 0) to 3 mm into it (< 0)
        s[1] = brentq(vertical, -3e-3, 3e-3, xtol=1e-12)
        return s


def design_of(flange: str) -> str:
    """``"TKS"`` for a fixed flange, ``"PKS"`` for a free one (scenario ``vehicle.flange``)."""
    return {"fixed": "TKS", "free": "PKS"}[flange]


def build_rig(
    scenario: FlangeClimbScenario | None = None,
    design: str | None = None,
    *,
    wheel_load: float | None = None,
    guiding_force: float | None = None,
    attack_angle: float | None = None,
    mu: float | None = None,
    speed: float | None = None,
    ramp_rate: float = 0.0,
) -> Rig:
    """Assemble the :class:`Rig` of a ``flange_climb`` scenario, with overrides.

    Parameters
    ----------
    scenario : FlangeClimbScenario, optional
        Default :func:`default_scenario`.
    design : {"TKS", "PKS"}, optional
        Default from ``vehicle.flange``.
    wheel_load, guiding_force : float, optional
        Q and Y_G at t = 0 [N], > 0. Defaults from ``rig``.
    attack_angle : float, optional
        ψ [rad], |ψ| < 0.1 (positive: flange contact leading).
    mu : float, optional
        Friction coefficient of tread and flange [-], in (0, 1]; default from the scenario's
        rail condition (``contact.mu_tread``/``mu_flange`` override it).
    speed : float, optional
        Rolling speed [m/s], > 0.
    ramp_rate : float
        dY_G/dt [N/s] (the climb test), >= 0.
    """
    sc = scenario or default_scenario()
    if not isinstance(sc, FlangeClimbScenario):
        raise ValueError(f"scenario must be of type flange_climb, got {sc.type!r}")
    design = design or design_of(sc.vehicle.flange)
    if design not in DESIGNS:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}")
    rig = sc.rig
    Q = rig.wheel_load if wheel_load is None else wheel_load
    Y_G = rig.guiding_force if guiding_force is None else guiding_force
    psi = rig.attack_angle if attack_angle is None else attack_angle
    V = rig.speed if speed is None else speed
    for name, val in (("wheel_load", Q), ("guiding_force", Y_G), ("speed", V)):
        if not (math.isfinite(val) and val > 0.0):
            raise ValueError(f"{name} must be a positive finite number, got {val!r}")
    if not (math.isfinite(psi) and abs(psi) < 0.1):
        raise ValueError(f"attack_angle must satisfy |psi| < 0.1 rad, got {psi!r}")
    if not (math.isfinite(ramp_rate) and ramp_rate >= 0.0):
        raise ValueError(f"ramp_rate must be >= 0 [N/s], got {ramp_rate!r}")
    cs = sc.contact
    condition = load_rail_condition(cs.rail_condition)
    mu_t = cs.mu_tread if cs.mu_tread is not None else condition.tread.mu
    mu_f = cs.mu_flange if cs.mu_flange is not None else condition.flange.mu
    if mu is not None:
        if not (math.isfinite(mu) and 0.0 < mu <= 1.0):
            raise ValueError(f"mu must be in (0, 1], got {mu!r}")
        mu_t = mu_f = mu
    ps = sc.profiles
    geometry = build_contact_geometry(str(ps.wheel), str(ps.rail), ps.track_assembly())
    creep_p = np.array(
        [
            model_parameters(cs.model, {**region.model_params(cs.model, speed=V), **cs.parameters})
            for region in (condition.tread, condition.flange)
        ]
    )
    vs = sc.vehicle
    wheel_spin = 0.5 * load_vehicle(vs.parameters).wheelset.Iyy  # one wheel's share
    free = design == "PKS"
    par = np.zeros(RK.NR)
    par[RK.R_V] = V
    par[RK.R_PSI] = psi
    par[RK.R_Q] = Q
    par[RK.R_YG0] = Y_G
    par[RK.R_YGRATE] = ramp_rate
    par[RK.R_M] = rig.wheel_mass
    # a free ring takes its inertia out of the wheel (as bogiesim.vehicle.bogie.spin_inertias)
    par[RK.R_IT] = wheel_spin - (vs.flange_ring_inertia if free else 0.0)
    par[RK.R_IF] = vs.flange_ring_inertia
    par[RK.R_FREE] = 1.0 if free else 0.0
    par[RK.R_BMU] = vs.flange_bearing_mu
    par[RK.R_BD] = vs.flange_bearing_diameter
    par[RK.R_BDRAG] = vs.flange_bearing_drag
    par[RK.R_BSLIP] = vs.flange_bearing_slip
    # the bogie model's contact (Hunt-Crossley damping only damps the transients: there is
    # no approach rate in the steady state)
    par[RK.R_CONTACT : RK.R_CONTACT + NCP] = contact_parameters(
        mu_tread=mu_t,
        mu_flange=mu_f,
        creep_model=cs.model,
        nx=cs.nx,
        ny=cs.ny,
        normal=cs.normal,
    )
    par[RK.R_CY] = par[RK.R_CZ] = RIG_DAMPING
    beta_max = flange_face_angle(geometry.wheel.table, ps.s_split)
    return Rig(
        design=design,
        par=par,
        wheel=geometry.wheel.table,
        rail=geometry.rail.table,
        wr=np.ascontiguousarray(geometry.wr_right, dtype=float),
        htable=contact_tables(par[RK.R_CONTACT : RK.R_CONTACT + NCP]),
        ktable=kalker_table(),
        creep_p=np.ascontiguousarray(creep_p, dtype=float),
        r0=ps.r0,
        beta_max=beta_max,
    )


# ------------------------------------------------------------------------- steady state
#: scales of the unknowns of the root solve: y, z [m] to 0.1 mm / 0.01 mm, spins to 0.01 rad/s
_X_SCALE = np.array([1e-4, 1e-5, 1e-2, 1e-2])


def steady_residual(rig: Rig, y: np.ndarray, t: float = 0.0) -> np.ndarray:
    """Unbalanced loads of the state y with zero rates: lateral and vertical force [N] and
    the net spin torques of tread and flange bodies [N m] (flange: 0 for a fixed flange)."""
    s = np.array(y, dtype=float)
    s[2:4] = 0.0
    if rig.design == "TKS":
        s[5] = s[4]
    d = rig.rhs(t, s)
    m = rig.par[RK.R_M]
    out = np.array([d[2] * m, d[3] * m, d[4] * rig.par[RK.R_IT], d[5] * rig.par[RK.R_IF]])
    if rig.design == "TKS":
        out[3] = 0.0
    return out


#: steady-state tolerance: unbalanced force [N] (1e-4 of the 125 kN wheel load) and spin
#: torque [N m] (1e-4 of the ~1 kN m moments about the flange point compared with the paper)
FORCE_TOL = 10.0
TORQUE_TOL = 0.1


def _imbalance(r: np.ndarray) -> float:
    """Largest residual in units of the tolerances (<= 1: steady)."""
    return float(max(np.abs(r[:2]).max() / FORCE_TOL, np.abs(r[2:]).max() / TORQUE_TOL))


class SteadyStateError(RuntimeError):
    """The rig found no steady state: the wheel keeps jumping between two contact points.

    S1002 on UIC60 has a contact jump between the flange root (contact angle ~0.5 rad) and
    the flange face (~1.22 rad): the minimum of the gap that carries the load moves from one
    to the other at once, so the lateral force of the contact is discontinuous in the
    lateral position there. A guiding force inside that jump has no equilibrium; the wheel
    chatters across it (measured at psi = 5 mrad, Y_G = 50 kN).
    """


#: the rig's default budget per case: the defaults of ``rig.budget`` (a steady state of the
#: shipped profiles takes 0.5-5 thousand LSODA steps and 0.1-5 s, measured)
RIG_BUDGET = Budget.from_settings(RigBudgetSettings(), "rig.budget")


def steady_state(
    rig: Rig, y0: np.ndarray | None = None, t: float = 0.0, *, budget: Budget = RIG_BUDGET
) -> np.ndarray:
    """The rig's steady state at time t (guiding force held at Y_G(t)): "run until steady".

    From ``y0`` (default :meth:`Rig.nominal_state`, the wheel touching near flange contact)
    the equations of motion are integrated (LSODA, rtol 1e-6) over :data:`SETTLE_TIME`; from
    its end point the steady equations (zero rates and accelerations: lateral and vertical
    force balance, zero net spin torques) are solved with MINPACK's hybrid method, which
    turns the nearly steady end point into the exact one. Where the root solve does not
    improve on the integration (a contact point appearing or vanishing on the way makes the
    equations non-smooth) the integration goes on, up to four times as long. Returns the state
    whose residual is within :data:`FORCE_TOL` and :data:`TORQUE_TOL`; raises
    :class:`SteadyStateError` if there is none (status ``no_steady_state``), and
    :class:`RigBudgetExceeded` when the search runs out of ``budget`` (all its integrations
    together; status ``budget_exceeded``). Only the end point of each integration is kept.
    """
    y = rig.nominal_state() if y0 is None else np.array(y0, dtype=float)
    frozen = replace(rig, par=rig.par.copy())
    frozen.par[RK.R_YG0] = rig.guiding_force(t)
    frozen.par[RK.R_YGRATE] = 0.0
    best, best_err = y, math.inf
    meter = BudgetMeter(budget)
    recent = RecentStates(spacing=SETTLE_TIME / RECENT_STEPS)
    for _ in range(4):
        try:
            sol = integrate(frozen.rhs, (0.0, SETTLE_TIME), best, meter=meter, method="LSODA",
                            rtol=1e-6, atol=1e-10, event=_left_the_rail,
                            recent=recent)  # fmt: skip
        except BudgetExceeded as exc:
            raise RigBudgetExceeded(
                f"{_case_text(rig, t)}: {exc.reason}; {chatter_text(frozen, recent)}"
            ) from None
        if sol.status != 0:
            why = "the wheel climbs" if sol.status == 1 else sol.message
            raise SteadyStateError(f"{_case_text(rig, t)}: {why}")
        y = sol.y[:, -1]
        geo, frc = frozen.contact(y)
        if not np.any((geo[:, F_REGION] == 1.0) & (frc[:, W.K_ACTIVE] > 0.0)):
            # a ring without contact: only its bearing drives it, to the tread's speed
            # (slowly, drag/inertia ~ 0.3 rad/s^2; a saturated tanh stalls the root solve)
            y[5] = y[4]
        for cand in (y, _polish(frozen, y)):
            err = _imbalance(steady_residual(frozen, cand))
            if err < best_err:
                best, best_err = cand, err
        if best_err <= 1.0:
            return best
    raise SteadyStateError(
        f"{_case_text(rig, t)}: no steady state after {4 * SETTLE_TIME:g} s of settling "
        f"(residual {np.array2string(steady_residual(frozen, best), precision=3)} N, N, N m, "
        f"N m; tolerances {FORCE_TOL:g} N, {TORQUE_TOL:g} N m); {chatter_text(frozen, recent)}"
    )


class RigBudgetExceeded(RuntimeError):
    """The rig's steady-state search (or climb ramp) ran out of its budget (``rig.budget``):
    the message says which limit, where the contact chattered and what to change."""


def _case_text(rig: Rig, t: float = 0.0) -> str:
    return (
        f"flange rig ({rig.design}, Q = {rig.wheel_load:g} N, Y_G = {rig.guiding_force(t):g} N, "
        f"psi = {rig.attack_angle:g} rad)"
    )


def chatter_text(rig: Rig, recent: RecentStates) -> str:
    """Where the contact chattered over the solver steps kept in ``recent``: how often the
    set of touching regions (tread with the flange root, flange face) changed and over which
    lateral positions, or which regions touched steadily."""
    states = recent.states()
    if not states:
        return "no step taken"
    regions, lateral = [], []
    for _t, y in states:
        geo, frc = rig.contact(y)
        act = frc[:, W.K_ACTIVE] > 0.0
        regions.append((bool(np.any(act & (geo[:, F_REGION] == 0.0))),
                        bool(np.any(act & (geo[:, F_REGION] == 1.0)))))  # fmt: skip
        lateral.append(float(y[0]))
    switches = sum(a != b for a, b in zip(regions[:-1], regions[1:], strict=True))
    window = f"t = {states[0][0]:.4g} to {states[-1][0]:.4g} s"
    span = f"lateral position y = {min(lateral) * 1e3:.4f} to {max(lateral) * 1e3:.4f} mm"
    if switches == 0:
        names = {(True, False): "tread only", (False, True): "flange only",
                 (True, True): "tread and flange", (False, False): "no contact"}  # fmt: skip
        return f"contact {names[regions[-1]]} throughout {window}, {span}"
    return (
        f"the contact switched {switches} time{'s' if switches > 1 else ''} between the tread "
        f"(with the flange root) and the flange face in {window}, {span}: a contact jump of the "
        "profiles (profiles.wheel, profiles.rail); a smoother profile or another guiding force "
        "avoids it"
    )


def _left_the_rail(t: float, y: np.ndarray) -> float:
    """Event: the wheel has climbed 20 mm (z up) or moved 30 mm laterally: no steady state."""
    return min(0.02 + y[1], 0.03 - abs(y[0]))


_left_the_rail.terminal = True


def _polish(rig: Rig, y: np.ndarray) -> np.ndarray:
    """Root of the steady equations near y (zero rates; TKS: one spin rate)."""
    base = np.array(y, dtype=float)
    base[2:4] = 0.0
    nfree = 4 if rig.design == "PKS" else 3
    # residuals in kN and 10 N m: O(1) near the solution
    r_scale = np.array([1e3, 1e3, 10.0, 10.0])[:nfree]

    def state(x: np.ndarray) -> np.ndarray:
        s = base.copy()
        s[[0, 1, 4]] += x[:3] * _X_SCALE[:3]
        s[5] = s[4] if nfree == 3 else base[5] + x[3] * _X_SCALE[3]
        return s

    def fun(x: np.ndarray) -> np.ndarray:
        return steady_residual(rig, state(x))[:nfree] / r_scale

    res = root(fun, np.zeros(nfree), method="hybr", options={"xtol": 1e-12})
    return state(res.x) if np.all(np.isfinite(res.x)) else base


# ------------------------------------------------------------------ flange-contact result
@dataclass(frozen=True)
class FlangeContactResult:
    """Steady flange contact of the rig and the paper's quantities from it (SI units)."""

    # "flange" | "tread_only" (flange fields NaN) | "no_steady_state", "budget_exceeded" (NaN)
    status: str
    design: str
    Q: float  # vertical load [N]
    Y_G: float  # guiding force [N]
    psi: float  # angle of attack [rad]
    mu: float  # flange friction coefficient [-]
    speed: float  # [m/s]
    y: float  # lateral position of the wheelset [m]
    z: float  # vertical position (down) [m]
    omega_tread: float  # [rad/s]
    omega_flange: float  # [rad/s]
    Y_sum: float  # lateral force of the rail on the wheel, summed over the points [N]
    Q_sum: float  # vertical force of the rail on the wheel (upward +) [N]
    N_flange: float  # flange normal force [N]
    N_tread: float  # tread-region normal force [N]
    Y_flange: float  # lateral force of the flange contact (toward the field side +) [N]
    Q_flange: float  # vertical force of the flange contact (upward +) [N]
    beta: float  # flange contact angle [rad]
    x_F: float  # lead of the flange point ahead of the wheel centre [m]
    r_flange: float  # rolling radius of the flange point r_W + h_F [m]
    r_tread: float  # rolling radius of the main tread point r_W [m]
    s_flange: float  # wheel profile coordinate of the flange point [m]
    slip_x: float  # slip velocity of the wheel relative to the rail at the flange point,
    slip_y: float  # track axes [m/s] (z down)
    slip_z: float
    F_X: float  # longitudinal creep force of the flange contact, track x [N]
    F_Y_fric: float  # lateral component of the flange creep force, track y [N]
    F_Z: float  # vertical component of the flange creep force, + upward [N]
    xi_flange: float  # flange creepages [-]
    eta_flange: float
    power_flange: float  # friction power [W]
    power_tread: float
    k_S: float  # Eq. 16 with the simulated beta and F_Z
    M_x: float  # Eq. 24: |F_X| (r_W + h_F) [N m]
    M_z: float  # Eq. 25: Q x_F [N m]
    K_W: float  # omega_tread / omega_flange (1 for TKS)
    k_S_analytic: float  # the analytical model at the simulated beta, r_W, h_F, K_W, mu
    M_x_analytic: float
    M_z_analytic: float
    F_Z_analytic: float
    N_analytic: float  # Eqs. 2-3: Y_G sin(beta) + Q cos(beta)
    message: str = ""  # why a case has no steady state (statuses no_steady_state, budget_exceeded)

    def as_row(self) -> dict[str, float | str]:
        """All fields (for CSV output)."""
        return asdict(self)


def flange_contact_case(
    rig: Rig, y: np.ndarray | None = None, *, budget: Budget = RIG_BUDGET
) -> FlangeContactResult:
    """The steady flange contact of the rig (:func:`steady_state`, or the given state) and
    k_S, M_x, M_z, K_W from its simulated forces (module docstring), with the analytical
    model of :mod:`bogiesim.analysis.analytic` at the same inputs. Without flange contact (Y_G too
    small, or psi too small, for the flange to touch: the root carries Y_G) the result has
    status ``tread_only`` and NaN flange quantities. Raises :class:`SteadyStateError` when
    there is no steady state (see there), :class:`RigBudgetExceeded` when the search runs out
    of ``budget``."""
    y = steady_state(rig, budget=budget) if y is None else y
    geo, frc = rig.contact(y)
    active = frc[:, W.K_ACTIVE] > 0.0
    flange = active & (geo[:, F_REGION] == 1.0)
    tread = active & (geo[:, F_REGION] == 0.0)
    Q, Y_G, psi, mu = rig.wheel_load, rig.guiding_force(), rig.attack_angle, rig.mu_flange
    if not np.any(flange):
        # the tread (its root) carries Y_G alone: no flange quantities (NaN, flagged)
        return _no_flange_result(rig, y, geo, frc, tread)
    # geometry (beta, x_F, radius) of the most loaded flange point; the friction force summed
    # over every flange point, as the normal force is (two flange points are rare on S1002)
    kf = int(np.flatnonzero(flange)[np.argmax(frc[flange, W.K_N])])
    fric = np.zeros(3)
    for f in frc[flange]:
        fric += [f[W.K_FX] * f[W.K_T1X + i] + f[W.K_FY] * f[W.K_T2X + i] for i in range(3)]
    beta = float(geo[kf, F_GAMMA])
    r_f = float(geo[kf, F_R])
    if np.any(tread):
        kt = int(np.flatnonzero(tread)[np.argmax(frc[tread, W.K_N])])
        r_t = float(geo[kt, F_R])
    else:
        r_t = rig.r0  # tread lifted: its nominal radius for the analytical comparison
    x_F = float(geo[kf, CF.F_X])
    F_X, F_Z = float(fric[0]), float(-fric[2])
    K_W = float(y[4] / y[5]) if rig.design == "PKS" else 1.0
    k_S = (Q - F_Z) * math.tan(beta) / Y_G
    h_F = max(r_f - r_t, 1e-6)
    delta, chi = analytic.slip_angles(rig.design, psi, beta, r_t, h_F, K_W)
    FXa, _FYa, FZa = analytic.flange_friction(Q, Y_G, mu, beta, delta, chi)
    return FlangeContactResult(
        status="flange",
        design=rig.design,
        Q=Q,
        Y_G=Y_G,
        psi=psi,
        mu=mu,
        speed=rig.speed,
        y=float(y[0]),
        z=float(y[1]),
        omega_tread=float(y[4]),
        omega_flange=float(y[5]),
        Y_sum=float(-frc[active, W.K_FCY].sum()),
        Q_sum=float(-frc[active, W.K_FCZ].sum()),
        N_flange=float(frc[flange, W.K_N].sum()),
        N_tread=float(frc[tread, W.K_N].sum()),
        Y_flange=float(-frc[flange, W.K_FCY].sum()),
        Q_flange=float(-frc[flange, W.K_FCZ].sum()),
        beta=beta,
        x_F=x_F,
        r_flange=r_f,
        r_tread=r_t,
        s_flange=float(geo[kf, CF.F_S]),
        slip_x=float(f[W.K_VX]),
        slip_y=float(f[W.K_VY]),
        slip_z=float(f[W.K_VZ]),
        F_X=F_X,
        F_Y_fric=float(fric[1]),
        F_Z=F_Z,
        xi_flange=float(f[W.K_XI]),
        eta_flange=float(f[W.K_ETA]),
        power_flange=float(frc[flange, W.K_POWER].sum()),
        power_tread=float(frc[tread, W.K_POWER].sum()),
        k_S=k_S,
        M_x=abs(F_X) * r_f,
        M_z=Q * x_F,
        K_W=K_W,
        k_S_analytic=float(analytic.stability_coefficient(Q, Y_G, mu, beta, delta, chi)),
        M_x_analytic=float(analytic.moment_longitudinal(FXa, r_t, h_F)),
        M_z_analytic=float(analytic.moment_vertical(Q, psi, beta, r_t, h_F)),
        F_Z_analytic=float(FZa),
        N_analytic=float(analytic.flange_normal_force(Q, Y_G, beta)),
    )


def _inputs_only(rig: Rig, status: str) -> dict:
    """Fields of a result row without flange contact: the inputs, the rest NaN."""
    fields = {f.name: math.nan for f in dataclasses.fields(FlangeContactResult)}
    fields.update(
        status=status,
        message="",
        design=rig.design,
        Q=rig.wheel_load,
        Y_G=rig.guiding_force(),
        psi=rig.attack_angle,
        mu=rig.mu_flange,
        speed=rig.speed,
    )
    return fields


def _no_flange_result(rig, y, geo, frc, tread) -> FlangeContactResult:
    active = frc[:, W.K_ACTIVE] > 0.0
    fields = _inputs_only(rig, "tread_only")
    fields.update(
        y=float(y[0]),
        z=float(y[1]),
        omega_tread=float(y[4]),
        omega_flange=float(y[5]),
        Y_sum=float(-frc[active, W.K_FCY].sum()),
        Q_sum=float(-frc[active, W.K_FCZ].sum()),
        N_flange=0.0,
        N_tread=float(frc[tread, W.K_N].sum()),
        power_flange=0.0,
        power_tread=float(frc[tread, W.K_POWER].sum()),
        K_W=float(y[4] / y[5]) if rig.design == "PKS" else 1.0,
    )
    return FlangeContactResult(**fields)


# -------------------------------------------------------------------------- sweeps
@dataclass(frozen=True)
class CaseSpec:
    """One case of a sweep (picklable, for :func:`bogiesim.experiments.parallel_map`)."""

    design: str
    Q: float
    Y_G: float
    psi: float
    mu: float | None = None
    scenario: str | None = None  # path of a flange_climb scenario; None: the default


def run_case(spec: CaseSpec) -> FlangeContactResult:
    """Build the rig of ``spec`` and return its steady flange contact; a case without one
    (status ``no_steady_state``) or out of its budget (the scenario's ``rig.budget``, status
    ``budget_exceeded``) returns its inputs, its status and the reason."""
    sc = load_scenario(spec.scenario) if spec.scenario else default_scenario()
    rig = build_rig(
        sc, spec.design, wheel_load=spec.Q, guiding_force=spec.Y_G, attack_angle=spec.psi,
        mu=spec.mu,
    )  # fmt: skip
    return steady_case(rig, rig_budget(sc))


def steady_case(rig: Rig, budget: Budget = RIG_BUDGET) -> FlangeContactResult:
    """The steady flange contact of ``rig`` (:func:`flange_contact_case`), or the row of a
    case without one (``no_steady_state``) or out of ``budget`` (``budget_exceeded``)."""
    try:
        return flange_contact_case(rig, budget=budget)
    except SteadyStateError as exc:
        return unsteady_result(rig, "no_steady_state", str(exc))
    except RigBudgetExceeded as exc:
        return unsteady_result(rig, "budget_exceeded", str(exc))


def rig_budget(scenario: FlangeClimbScenario) -> Budget:
    """The budget of one rig case from the scenario's ``rig.budget`` section."""
    return Budget.from_settings(scenario.rig.budget, "rig.budget")


def unsteady_result(
    rig: Rig, status: str = "no_steady_state", message: str = ""
) -> FlangeContactResult:
    """The row of a case without a steady state: inputs, the status and its reason, NaN."""
    fields = _inputs_only(rig, status)
    fields["message"] = message
    return FlangeContactResult(**fields)


def fig4b_cases(
    Y_G: np.ndarray, *, Q: float = 125e3, psi: float = 0.015, mu: float | None = 0.25,
    scenario: str | None = None,
) -> list[CaseSpec]:  # fmt: skip
    """Fig. 4b of [1]: a sweep of the guiding force [N] at Q and ψ, TKS and PKS."""
    return [CaseSpec(d, Q, float(y), psi, mu, scenario) for y in Y_G for d in DESIGNS]


def fig6b_cases(
    psi: np.ndarray, *, Q: float = 125e3, Y_G: float = 50e3, mu: float | None = 0.25,
    scenario: str | None = None,
) -> list[CaseSpec]:  # fmt: skip
    """Fig. 6b of [1]: a sweep of the angle of attack [rad] at Q and Y_G, TKS and PKS."""
    return [CaseSpec(d, Q, Y_G, float(p), mu, scenario) for p in psi for d in DESIGNS]


def _paired(results: list[FlangeContactResult], key: str) -> list[tuple]:
    """(abscissa, TKS result, PKS result) for every abscissa where both designs touch with
    the flange (the rows the paper's figures can show)."""
    by = {}
    for r in results:
        by.setdefault(getattr(r, key), {})[r.design] = r
    return [
        (x, d["TKS"], d["PKS"])
        for x, d in sorted(by.items())
        if all(k in d and d[k].status == "flange" for k in DESIGNS)
    ]


def fig4b_table(results: list[FlangeContactResult]) -> dict[str, np.ndarray]:
    """Columns of ``fig4b.csv``: k_S of TKS and PKS, simulated and analytical (the model at
    the simulated beta, r_W, h_F, K_W), against Y_G [kN]; rows with flange contact only."""
    rows = _paired(results, "Y_G")
    return {
        "Y_G_kN": np.array([x / 1e3 for x, _t, _p in rows]),
        "kS_TKS_sim": np.array([t.k_S for _x, t, _p in rows]),
        "kS_PKS_sim": np.array([p.k_S for _x, _t, p in rows]),
        "kS_TKS_analytic": np.array([t.k_S_analytic for _x, t, _p in rows]),
        "kS_PKS_analytic": np.array([p.k_S_analytic for _x, _t, p in rows]),
    }


def fig6b_table(results: list[FlangeContactResult]) -> dict[str, np.ndarray]:
    """Columns of ``fig6b.csv``: M_x1 (TKS), M_x2 (PKS), M_z [N m] and the PKS K_W against
    psi [rad], simulated and analytical (same inputs); rows with flange contact only."""
    rows = _paired(results, "psi")
    return {
        "psi_rad": np.array([x for x, _t, _p in rows]),
        "Mx1_sim_Nm": np.array([t.M_x for _x, t, _p in rows]),
        "Mx2_sim_Nm": np.array([p.M_x for _x, _t, p in rows]),
        "Mz_sim_Nm": np.array([p.M_z for _x, _t, p in rows]),
        "K_W_sim": np.array([p.K_W for _x, _t, p in rows]),
        "Mx1_analytic_Nm": np.array([t.M_x_analytic for _x, t, _p in rows]),
        "Mx2_analytic_Nm": np.array([p.M_x_analytic for _x, _t, p in rows]),
        "Mz_analytic_Nm": np.array([p.M_z_analytic for _x, _t, p in rows]),
        "K_W_rolling": np.array([p.r_flange / p.r_tread for _x, _t, p in rows]),
    }
