"""The climb test: the guiding force rises slowly until the wheel climbs the rail.

The flange-contact rig (:mod:`.flange_contact`) at a fixed angle of attack ψ and wheel load
Q; the guiding force starts at ``climb.start_ratio``·Q and ramps at ``climb.ramp_rate``
(quasi-static: 100 kN/s moves Y_G by 0.1 kN in the rig's ~1 ms settling time). The equations
of motion are integrated in time (the wheel is free to lift: its vertical position is a
state) until the tread has lifted ``climb.lift_stop`` (the wheel climbs) or Y_G/Q reaches
``climb.max_ratio`` (it does not). The result is the largest Y/Q of the contact forces
(lateral over vertical force of the rail on the wheel, summed over its points) before the
stop: the limit the wheel sustains. It is compared with Nadal's limit at the steepest flange
angle (Eq. 18 of [1], :func:`bogiesim.analysis.analytic.nadal_factor`), which ignores ψ,
and with the modified Nadal criterion (Eqs. 19-22 of [1]), whose friction is only the part
of μ in the flange's cross-section, set by the slip direction of Eqs. 11-12.

The tread's spin is held during the ramp (``climb.tread_spin: held``, the paper's
kinematics: the tread rolls at omega_W r_W = V, set by the axle's other wheel), so that a TKS
flange keeps its longitudinal slip omega h_F after the tread has lifted, while a PKS ring
spins freely on its bearing. (On a free-spinning rig wheel the lifted TKS wheel would roll on
its flange and behave like the PKS ring.)

Expected (Section 4 of [1]): at small ψ the flange slips mostly longitudinally, the
longitudinal creep takes up the friction and the limit is high (→ tan β at ψ = 0); with
growing ψ it falls to Nadal's; more friction, lower limit.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from bogiesim.analysis import analytic
from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact.fields import F_GAMMA, F_R, F_REGION
from bogiesim.experiments import _rig_kernel as RK
from bogiesim.experiments.flange_contact import (
    RIG_BUDGET,
    Rig,
    RigBudgetExceeded,
    build_rig,
    chatter_text,
    default_scenario,
    rig_budget,
)
from bogiesim.scenario import FlangeClimbScenario, load_scenario
from bogiesim.simulation.budget import (
    Budget,
    BudgetExceeded,
    BudgetMeter,
    RecentStates,
    integrate,
)

#: output sampling of the ramp [s]: 1 ms is 0.1 kN of Y_G at 100 kN/s
SAMPLE = 1e-3
#: smoothing window of the contact Y/Q [s]: several periods of the ~100 Hz chatter
WINDOW = 0.02


@dataclass(frozen=True)
class ClimbResult:
    """Outcome of one climb test (SI units)."""

    design: str
    mu: float  # flange friction coefficient [-]
    psi: float  # angle of attack [rad]
    Q: float  # wheel load [N]
    climbed: bool  # the tread lifted lift_stop before Y_G/Q reached max_ratio
    YQ_climb: float  # largest Y/Q of the contact forces before the stop [-]
    YG_over_Q_at_lift: float  # applied Y_G/Q when the tread lifted lift_stop [-]
    beta_at_max: float  # flange contact angle at the largest Y/Q [rad]
    r_flange_at_max: float  # its rolling radius [m]
    nadal: float  # Nadal's limit at the steepest flange angle, Eq. 18 [-]
    modified_nadal: float  # modified Nadal (Eqs. 21/22) at that angle and the design's slip
    beta_max: float  # steepest flange angle of the wheel profile [rad]
    K_W: float  # tread/flange speed ratio at the largest Y/Q (1 for TKS) [-]
    status: str = "completed"  # or "budget_exceeded" (the other fields NaN)
    message: str = ""  # the reason of a budget_exceeded case

    def as_row(self) -> dict:
        return asdict(self)


def climb_test(
    rig: Rig,
    *,
    start_ratio: float,
    lift_stop: float,
    max_ratio: float,
    hold_tread: bool = True,
    budget: Budget = RIG_BUDGET,
) -> ClimbResult:
    """Ramp the guiding force of ``rig`` (its ``par[R_YGRATE]`` > 0) from start_ratio·Q.

    Starts from the wheel touching near flange contact in vertical balance
    (:meth:`Rig.nominal_state`) with the guiding force at start_ratio·Q, lets it settle for
    0.1 s at that force (spins free), then ramps. With ``hold_tread`` the tread keeps the
    spin rate it settled to while the force ramps, as if the axle's other wheel, rolling on
    its tread, set it: the kinematics of the paper (the tread rolls, omega_W r_W = V; the TKS
    flange slips longitudinally at omega h_F, the PKS ring spins freely). Without it a TKS
    wheel whose tread has lifted rolls freely on its flange. See the module docstring for
    the criteria. The settling and the ramp together run under ``budget``: a case out of it
    raises :class:`~bogiesim.experiments.flange_contact.RigBudgetExceeded`. Only the samples
    every :data:`SAMPLE` are kept.
    """
    Q = rig.wheel_load
    rate = float(rig.par[RK.R_YGRATE])
    if rate <= 0.0:
        raise ValueError("the rig's guiding force must ramp (ramp_rate > 0)")
    settle = 0.1
    # Y_G(t) = start Q + rate (t - settle), held at start Q during the settling
    rig.par[RK.R_YG0] = start_ratio * Q
    rig.par[RK.R_YGRATE] = 0.0
    y0 = rig.nominal_state()
    meter = BudgetMeter(budget)
    recent = RecentStates(spacing=SAMPLE)
    try:
        sol = integrate(rig.rhs, (0.0, settle), y0, meter=meter, method="LSODA", rtol=1e-6,
                        atol=1e-10, recent=recent)  # fmt: skip
    except BudgetExceeded as exc:
        raise RigBudgetExceeded(f"climb test settling: {exc.reason}; "
                                f"{chatter_text(rig, recent)}") from None  # fmt: skip
    rig.par[RK.R_YGRATE] = rate
    rig.par[RK.R_HOLD] = 1.0 if hold_tread else 0.0
    t_end = (max_ratio - start_ratio) * Q / rate

    def lifted(t: float, y: np.ndarray) -> float:
        return rig.tread_lift(y) - lift_stop

    try:
        ramp = integrate(
            rig.rhs, (0.0, t_end), sol.y[:, -1], meter=meter, method="LSODA", rtol=1e-6,
            atol=1e-10, event=lifted, t_eval=np.arange(0.0, t_end, SAMPLE), recent=recent,
        )  # fmt: skip
    except BudgetExceeded as exc:
        raise RigBudgetExceeded(
            f"climb test ramp at Y_G = {rig.guiding_force(exc.t) / 1e3:.4g} kN: {exc.reason}; "
            f"{chatter_text(rig, recent)}"
        ) from None
    # Y/Q of the contact forces, smoothed over WINDOW: where the wheel chatters between the
    # root and the flange contact (S1002's contact jump) single samples spike
    yq = np.full(ramp.t.size, -np.inf)
    geos = []
    for i, y in enumerate(ramp.y.T):
        geo, frc = rig.contact(y)
        act = frc[:, W.K_ACTIVE] > 0.0
        qz = -frc[act, W.K_FCZ].sum()
        if qz > 0.0:
            yq[i] = -frc[act, W.K_FCY].sum() / qz
        fl = act & (geo[:, F_REGION] == 1.0)
        geos.append(geo[fl][np.argmax(frc[fl, W.K_N])] if np.any(fl) else None)
    n = max(1, int(round(WINDOW / SAMPLE)))
    finite = np.where(np.isfinite(yq), yq, 0.0)
    smooth = np.convolve(finite, np.ones(n) / n, mode="valid")
    i_max = int(np.argmax(smooth)) + n // 2
    best_yq = float(smooth.max())
    best, best_geo = ramp.y[:, i_max], geos[i_max]
    climbed = ramp.status == 1
    t_lift = float(ramp.t_event) if climbed else math.nan
    mu = rig.mu_flange
    psi = rig.attack_angle
    beta = rig.beta_max
    r_f = float(best_geo[F_R]) if best_geo is not None else math.nan
    # the tread's rolling radius V / Omega_t and the flange point's depth below it (Eq. 11)
    r_W = rig.speed / float(best[4])
    h_F = r_f - r_W if best_geo is not None else 0.01
    # K_W of the free ring: the simulated one at the largest Y/Q (an output, not an input)
    K_W = float(best[4] / best[5]) if rig.design == "PKS" else 1.0
    delta, chi = analytic.slip_angles(rig.design, abs(psi), beta, r_W, max(h_F, 1e-4), K_W)
    return ClimbResult(
        design=rig.design,
        mu=mu,
        psi=psi,
        Q=Q,
        climbed=climbed,
        YQ_climb=float(best_yq),
        YG_over_Q_at_lift=start_ratio + rate * t_lift / Q if climbed else math.nan,
        beta_at_max=float(best_geo[F_GAMMA]) if best_geo is not None else math.nan,
        r_flange_at_max=r_f,
        nadal=float(analytic.nadal_factor(beta, mu)),
        modified_nadal=float(analytic.modified_nadal_criterion(beta, mu, delta, chi, 1.0, 1.0)),
        beta_max=beta,
        K_W=K_W,
    )


@dataclass(frozen=True)
class ClimbSpec:
    """One climb case (picklable, for :func:`bogiesim.experiments.parallel_map`)."""

    design: str
    mu: float
    psi: float
    scenario: str | None = None


def run_climb(spec: ClimbSpec) -> ClimbResult:
    """Build the rig of ``spec`` from its scenario (``climb`` section) and run the test; a
    case out of its budget (``rig.budget``) returns status ``budget_exceeded``, its inputs
    and the reason."""
    sc = load_scenario(spec.scenario) if spec.scenario else default_scenario()
    rig = build_rig(sc, spec.design, attack_angle=spec.psi, mu=spec.mu,
                    ramp_rate=sc.climb.ramp_rate)  # fmt: skip
    return climb_case(rig, sc)


def climb_case(rig: Rig, scenario: FlangeClimbScenario) -> ClimbResult:
    """The climb test of ``rig`` with the scenario's ``climb`` settings and ``rig.budget``;
    out of the budget: status ``budget_exceeded``, the inputs and the reason."""
    c = scenario.climb
    try:
        return climb_test(rig, start_ratio=c.start_ratio, lift_stop=c.lift_stop,
                          max_ratio=c.max_ratio, hold_tread=c.tread_spin == "held",
                          budget=rig_budget(scenario))  # fmt: skip
    except RigBudgetExceeded as exc:
        nan = math.nan
        return ClimbResult(
            design=rig.design, mu=rig.mu_flange, psi=rig.attack_angle, Q=rig.wheel_load,
            climbed=False, YQ_climb=nan, YG_over_Q_at_lift=nan, beta_at_max=nan,
            r_flange_at_max=nan, nadal=nan, modified_nadal=nan, beta_max=rig.beta_max, K_W=nan,
            status="budget_exceeded", message=f"flange rig ({rig.design}, psi = "
            f"{rig.attack_angle:g} rad, mu = {rig.mu_flange:g}): {exc}",
        )  # fmt: skip


def climb_cases(psi: np.ndarray, mu: np.ndarray, scenario: str | None = None) -> list[ClimbSpec]:
    """Every (design, mu, psi) combination."""
    return [
        ClimbSpec(d, float(m), float(p), scenario)
        for d in analytic.DESIGNS
        for m in mu
        for p in psi
    ]
