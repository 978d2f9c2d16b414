"""Linear running stability on straight track: equilibrium, Jacobian, eigenvalues, critical speed.

The model is the one the simulator integrates (:func:`bogiesim.simulation.model.build_model`),
reached only through its public face (``Model.rhs``, ``Model.layout.names()``,
``static_state``), so the analysis runs unchanged on any vehicle whose states follow the
naming scheme ``<body>.<dof>`` (positions), ``d.<body>.<dof>`` (their rates) and
``spin.<body>.<part>`` (spin rates).

Method (``docs/stability.md``):

1. **Equilibrium.** ``static_state`` (vertical, longitudinal and spin equilibrium with the
   lateral positions and yaw angles centred), then Newton on every position and spin rate
   with the rates held at zero, so that the point is an equilibrium of the whole
   right-hand side.
2. **Linearisation.** Central finite differences of ``Model.rhs`` about it, with steps
   chosen per kind of state (:func:`state_steps`). The contact enters as the model gives it.
   FASTSIM in full adhesion is Kalker's linear theory (to its discretisation error), so
   where the equilibrium creepages vanish the Jacobian is the linear-creep one; on straight
   track the spin creepage sin γ / r0 of the contact angle and the opposite longitudinal
   creepages of a two-point contact do not vanish, and FASTSIM's tangent then differs
   (measured in ``docs/stability.md``: 0.3 % on the 1:40 cone, 4 % on S1002);
   ``contact.model: linear`` is the cross-check.
3. **Modes.** Eigenvalues λ and eigenvectors of the Jacobian A (``ẏ = A y``). Damping ratio
   ζ = −Re λ / |λ|, frequency Im λ / 2π (the damped frequency); group and dominant
   coordinate from the participation factors (:func:`modes_of`); shapes are the position
   amplitudes with every rotation weighted by :data:`ROTATION_LENGTH`. Roots with
   |λ| < :data:`RIGID_ROOT` are rigid-body roots (a free coordinate) and are left out of
   every damping statement.
4. **Kinematic (hunting) mode.** The mode whose eigenvalue is proportional to the speed as
   V → 0 (Klingel's motion: at low speed the creep forces, ∝ 1/V, enforce rolling without
   slip and the motion has a fixed wavelength). It is sought at :data:`REFERENCE_SPEEDS`
   and followed up the speed ladder by its shape (modal assurance criterion, MAC).
5. **Linear critical speed.** The speed at which the followed kinematic mode's damping ratio
   crosses zero, bracketed on the ladder and refined by Brent's method.

Two linearisations (:data:`LINEARISATIONS`): ``tangent`` linearises the model as it is;
``quasi-linear`` replaces the wheel profile by the cone of its equivalent conicity at an
amplitude (EN 15302, :func:`quasi_linear_scenario`), loaded as a profile file, so that the
same code path runs on a wheel whose geometry is linear.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from bogiesim.simulation.model import Model, build_model, static_state

#: length [m] that weights rotations against translations in mode shapes (the order of the
#: half-gauge and the semi-wheelbase): a yaw of 1 mrad counts as 1 mm
ROTATION_LENGTH = 1.0
#: |λ| below this [1/s] is a rigid-body root (time constant over 1000 s: no dynamics within
#: any run). The bogie has none: every coordinate is held by a spring or by creep; its
#: slowest root, the lateral drift of independent wheels, is ∝ V and 0.009 1/s already at
#: 1 m/s (1:40 cone). A free coordinate of a full vehicle would give one.
RIGID_ROOT = 1e-3
#: low speeds [m/s] at which the kinematic mode is recognised by λ ∝ V
REFERENCE_SPEEDS = (1.0, 2.0)
#: relative change of λ/V between the reference speeds that still counts as λ ∝ V: inertia,
#: dampers and springs to the ground change it by a few % there (1 % measured on the
#: paper's bogie), whereas a suspension root, whose λ does not depend on V, halves it
KINEMATIC_TOLERANCE = 0.1
#: largest damping ratio of a kinematic mode at the reference speeds: 1/√2, where the
#: amplitude falls by e^(2π) ≈ 535 per cycle; a more heavily damped pair does not oscillate
#: (independently rotating wheels have such a pair, ζ ≈ 0.99, see docs/stability.md)
KINEMATIC_MAX_DAMPING = 1.0 / math.sqrt(2.0)
#: MAC below which a mode counts as lost when followed from one speed to the next
MAC_LOST = 0.5
#: the note's first words when the critical speed is that of a lateral mode other than
#: the followed kinematic one (:func:`_least_damped_crossing`)
OTHER_UNSTABLE = "critical speed from the least-damped lateral mode"
#: finite-difference steps: positions [m, rad], rates [m/s, rad/s], spin rates [rad/s]
POSITION_STEP = 1e-6
RATE_STEP = 1e-5
SPIN_STEP = 1e-5
#: the quasi-linear cone's equivalent conicity matches the wheel's within this [-] (well
#: below the EN 15302 method's own quadrature error, 1e-4), in at most this many iterations
CONE_TOLERANCE = 1e-4
CONE_ITERATIONS = 8
#: largest speed step [m/s] of the ladder on which the kinematic mode is followed
LADDER_STEP = 5.0

TRANSLATIONS = ("x", "y", "z")
LATERAL_DOFS = ("y", "roll", "yaw")
VERTICAL_DOFS = ("z", "pitch")

LINEARISATIONS = {
    "tangent": "tangent: central finite differences of the model's right-hand side at the "
    "centred equilibrium, with the scenario's wheel profile",
    "quasi-linear": "quasi-linear: the wheel profile replaced by a cone of the equivalent "
    "conicity at {amplitude_mm:g} mm amplitude (EN 15302 integration method, "
    "bogiesim.contact.conicity), then linearised as tangent",
}


class StabilityError(ValueError):
    """A scenario the stability analysis cannot take; the message says why."""


# --------------------------------------------------------------------------- scenarios
def check_straight(scenario) -> None:
    """Raise :class:`StabilityError` unless ``scenario`` is a run on straight, perfect track.

    The equilibrium of a linear analysis must not move with the distance run: every track
    section a tangent and no irregularities.
    """
    from bogiesim.scenario import TangentSection

    where = f"{scenario.source}: " if getattr(scenario, "source", None) else ""
    if scenario.type != "run":
        raise StabilityError(f"{where}scenario type {scenario.type!r}: stability needs type: run")
    for i, section in enumerate(scenario.track):
        if not isinstance(section, TangentSection):
            raise StabilityError(
                f"{where}track[{i}] is a {type(section).__name__.replace('Section', '').lower()}"
                ": stability needs straight track (tangent sections only)"
            )
    irr = scenario.irregularities
    given = irr.lateral is not None or irr.vertical is not None or irr.spectrum is not None
    if given and irr.scale != 0.0:
        raise StabilityError(
            f"{where}irregularities: stability needs perfect track (remove the irregularity "
            "files and spectrum, or set irregularities.scale: 0)"
        )


def with_speed(scenario, speed: float):
    """The scenario run at ``speed`` [m/s]."""
    if not (speed > 0.0 and math.isfinite(speed)):
        raise StabilityError(f"speed must be a positive finite number [m/s], got {speed!r}")
    return dataclasses.replace(scenario, run=dataclasses.replace(scenario.run, speed=float(speed)))


def with_wheel(scenario, wheel: str | Path):
    """The scenario with another wheel profile (a shipped name or a file)."""
    profiles = dataclasses.replace(scenario.profiles, wheel=Path(wheel))
    return dataclasses.replace(scenario, profiles=profiles)


def equivalent_conicity_of(scenario, amplitude: float = 3e-3) -> float:
    """Equivalent conicity [-] of the scenario's wheel on its rail at ``amplitude`` [m].

    EN 15302:2008+A1 Annex B (integration of the nonlinear kinematic equation,
    :func:`bogiesim.contact.conicity.equivalent_conicity`, method ``wavelength``) applied to
    the rigid rolling-radius difference of the scenario's profiles and track assembly
    (:func:`bogiesim.contact.geometry.geometry_functions`), tabulated every 0.05 mm over
    twice the amplitude plus 1 mm either side. S1002 on UIC60 1:40, 1435 mm, 1360 mm: 0.177
    at 3 mm.
    """
    from bogiesim.contact.assembly import build_contact_geometry
    from bogiesim.contact.conicity import equivalent_conicity
    from bogiesim.contact.geometry import geometry_functions

    if not 0.0 < amplitude <= 0.01:
        raise StabilityError(f"amplitude must be in (0, 10] mm, got {amplitude * 1e3:g} mm")
    ps = scenario.profiles
    geom = build_contact_geometry(str(ps.wheel), str(ps.rail), ps.track_assembly())
    n = int(math.ceil((2.0 * amplitude + 1e-3) / 5e-5))
    y = np.linspace(-n, n, 2 * n + 1) * 5e-5
    fn = geometry_functions(geom, y)
    con = float(equivalent_conicity(fn["y"], fn["delta_r"], [amplitude])[0])
    if not (con > 0.0 and math.isfinite(con)):
        raise StabilityError(
            f"{ps.wheel} on {ps.rail}: no equivalent conicity at {amplitude * 1e3:g} mm "
            f"(got {con}): the rolling-radius difference does not restore the wheelset"
        )
    return con


def write_cone_profile(path: str | Path, slope: float, *, comment: str = "") -> Path:
    """Write a flangeless conical wheel F(s) = −tan γ · s, ``slope`` = tan γ, as a profile
    file [mm].

    The cone spans the S1002 range, s = −70 … +60 mm every 0.5 mm, with the radius
    growing toward the flange side (negative s) as a real tread does; F(0) = 0 at the tread
    datum. The header carries ``# kind: wheel``. Returns the path. (On a real rail head the
    cone's equivalent conicity is somewhat larger than tan γ: :func:`quasi_linear_scenario`.)
    """
    if not (0.0 < slope < 1.0 and math.isfinite(slope)):
        raise StabilityError(f"cone slope tan(gamma) must be in (0, 1), got {slope!r}")
    path = Path(path)
    s = np.round(np.arange(-700, 601, 5) * 0.1, 1)
    lines = [
        f"# Flangeless conical wheel, cone slope tan(gamma) = {slope:.6g}: F(s) = -tan(gamma) s",
        "# (the classical test wheel of stability codes; written by",
        "# bogiesim.analysis.stability.write_cone_profile)",
    ]
    if comment:
        lines.append(f"# {comment}")
    lines += [
        "# kind: wheel",
        "# columns: s [mm] lateral from the tread datum, + toward the field side;",
        "#          F [mm] radius increase over the nominal rolling radius",
    ]
    lines += [f"{v:9.4f} {-slope * v:12.7f}" for v in s]
    path.write_text("\n".join(lines) + "\n")
    return path


def quasi_linear_scenario(scenario, directory: str | Path, amplitude: float = 3e-3):
    """The scenario with its wheel replaced by a cone of the same equivalent conicity.

    Returns ``(scenario, conicity, cone_file)``: the equivalent conicity of the scenario's
    wheel at ``amplitude`` [m] and the cone written to ``directory``. A cone of angle
    tan γ_c is not a cone of equivalent conicity tan γ_c: on a rail head of radius R_r the
    wheelset rolls by φ = Δr / (2 e0) as it shifts, which moves the contact points across
    the head (by R_r φ) and across the tread (by r0 φ, the roll about the axle centre), so
    that Δr / 2y = tan γ_c e0 / (e0 − tan γ_c (r0 + R_r)) (UIC60's R80 corner: 15 % more
    than tan γ_c at 0.177). The cone angle is therefore iterated until the cone's own
    equivalent conicity, measured the same way on the same rail, matches.

    The rail, the track assembly and everything else stay; the contact parameters (contact
    angle, curvatures and with them the creep coefficients) are those of the cone on the
    rail head where the head's slope matches it, not those of the original wheel.
    """
    target = equivalent_conicity_of(scenario, amplitude)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    name = Path(str(scenario.profiles.wheel)).stem
    path = directory / f"cone_{name}_{amplitude * 1e3:g}mm.txt"
    angle = target
    for _ in range(CONE_ITERATIONS):
        write_cone_profile(path, angle)
        got = equivalent_conicity_of(with_wheel(scenario, path), amplitude)
        if abs(got - target) <= CONE_TOLERANCE * target:
            break
        # Δr/2y = t / (1 - k t) for a cone of angle t: solve for k, then for t
        k = 1.0 / angle - 1.0 / got
        angle = target / (1.0 + k * target)
    else:
        raise StabilityError(
            f"no cone of equivalent conicity {target:.4f} on {scenario.profiles.rail} "
            f"(the last cone, tan γ = {angle:.4f}, gives {got:.4f})"
        )
    write_cone_profile(
        path,
        angle,
        comment=f"equivalent conicity {got:.5f} on {Path(str(scenario.profiles.rail)).stem}, "
        f"that of {name} at {amplitude * 1e3:g} mm amplitude ({target:.5f}, EN 15302 "
        "integration method)",
    )
    return with_wheel(scenario, path), target, path


# --------------------------------------------------------------------------- state names
@dataclass(frozen=True)
class StateInfo:
    """What the entries of the state vector are, from ``layout.names()``."""

    names: tuple[str, ...]

    @property
    def positions(self) -> np.ndarray:
        return np.array([i for i, n in enumerate(self.names) if _kind(n) == "position"], int)

    @property
    def rates(self) -> np.ndarray:
        """Index of the rate of each position, in the order of :attr:`positions`."""
        index = {n: i for i, n in enumerate(self.names)}
        return np.array([index[f"d.{self.names[i]}"] for i in self.positions], int)

    @property
    def spins(self) -> np.ndarray:
        return np.array([i for i, n in enumerate(self.names) if _kind(n) == "spin"], int)

    def label(self, i: int) -> str:
        """``body.dof`` of a position, ``spin.body.part`` of a spin rate."""
        return self.names[i]

    def group(self, i: int) -> str:
        """``lateral`` (y, roll, yaw), ``vertical`` (z, pitch), ``longitudinal`` (x) or ``spin``."""
        name = self.names[i]
        if _kind(name) == "spin":
            return "spin"
        dof = name.rsplit(".", 1)[-1]
        if dof in LATERAL_DOFS:
            return "lateral"
        if dof in VERTICAL_DOFS:
            return "vertical"
        return "longitudinal"

    def weight(self, i: int) -> float:
        """Factor that turns position ``i`` into a length [m] (rotations × ROTATION_LENGTH)."""
        return 1.0 if self.names[i].rsplit(".", 1)[-1] in TRANSLATIONS else ROTATION_LENGTH


def _kind(name: str) -> str:
    if name.startswith("d."):
        return "rate"
    if name.startswith("spin."):
        return "spin"
    return "position"


def state_steps(info: StateInfo, scale: float = 1.0) -> np.ndarray:
    """Central-difference step of every state entry.

    Positions 1e-6 m (rad): 1 % of the Hertz approach under a wheel load (~0.1 mm), and a
    creepage change of ~1e-7 through the rolling-radius difference, well inside FASTSIM's
    full-adhesion (linear) range, yet 10-100 times above the point where the contact
    search's round-off shows (measured: the lateral derivatives agree to 1e-4 from 1e-5 to
    1e-7 m and drift by 1 % at 1e-8 m). Rates 1e-5 m/s (rad/s), spin rates 1e-5 rad/s:
    creepages of ~1e-7 at running speeds. ``scale`` multiplies all of them (the step
    convergence test halves it).
    """
    steps = np.empty(len(info.names))
    for i, name in enumerate(info.names):
        kind = _kind(name)
        steps[i] = (
            POSITION_STEP if kind == "position" else RATE_STEP if kind == "rate" else SPIN_STEP
        )
    return steps * scale


# --------------------------------------------------------------------------- linearisation
def jacobian(model: Model, y: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """∂(ẏ)/∂y of ``model.rhs`` at ``y`` (t = 0) by central differences with ``steps``."""
    n = y.size
    out = np.empty((n, n))
    for j in range(n):
        yp = y.copy()
        ym = y.copy()
        yp[j] += steps[j]
        ym[j] -= steps[j]
        out[:, j] = (model.rhs(0.0, yp) - model.rhs(0.0, ym)) / (2.0 * steps[j])
    return out


def equilibrium(model: Model, *, tol: float = 1e-7, max_iter: int = 8) -> tuple[np.ndarray, float]:
    """Equilibrium of the whole right-hand side on straight track, and its residual.

    Starts from ``static_state`` at the centred pose (which also sets the car body's
    reference height in the model), then takes Newton steps on every position and spin rate
    (rates held at zero) with the finite-difference Jacobian, keeping a step only if it
    lowers the largest acceleration. Returns (state, largest acceleration [m/s², rad/s²]).
    """
    info = StateInfo(tuple(model.layout.names()))
    y = static_state(model, model.nominal_state())
    unknowns = np.concatenate([info.positions, info.spins])
    residuals = np.concatenate([info.rates, info.spins])
    steps = state_steps(info)

    def accel(state):
        return model.rhs(0.0, state)[residuals]

    res = accel(y)
    norm = float(np.max(np.abs(res)))
    for _ in range(max_iter):
        if norm < tol:
            break
        jac = jacobian(model, y, steps)[np.ix_(residuals, unknowns)]
        trial = y.copy()
        trial[unknowns] -= np.linalg.lstsq(jac, res, rcond=None)[0]
        res_t = accel(trial)
        norm_t = float(np.max(np.abs(res_t)))
        if not (np.all(np.isfinite(res_t)) and norm_t < norm):
            break
        y, res, norm = trial, res_t, norm_t
    return y, norm


# --------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class Mode:
    """One eigenvalue of the linearised model and its shape.

    ``shape`` holds the position entries (:attr:`StateInfo.positions`), rotations weighted
    by :data:`ROTATION_LENGTH`, normalised to unit norm with the largest entry real and
    positive; ``spin`` the spin-rate entries [rad/s] with the same factor. ``dominant_dof``
    and ``group`` come from the participation factors (:func:`modes_of`).
    """

    eigenvalue: complex  # [1/s]
    shape: np.ndarray
    spin: np.ndarray
    dominant_dof: str
    group: str  # lateral | vertical | longitudinal | spin | rigid

    @property
    def frequency(self) -> float:
        """Damped frequency Im λ / 2π [Hz]."""
        return abs(self.eigenvalue.imag) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """ζ = −Re λ / |λ| [-] (1 for a decaying real root, < 0 unstable)."""
        mag = abs(self.eigenvalue)
        return -self.eigenvalue.real / mag if mag > 0.0 else 0.0

    @property
    def oscillatory(self) -> bool:
        return self.eigenvalue.imag > RIGID_ROOT

    @property
    def rigid(self) -> bool:
        return self.group == "rigid"


def modes_of(jac: np.ndarray, info: StateInfo) -> list[Mode]:
    """The modes of ``ẏ = jac · y``, one per real root and per conjugate pair (Im λ > 0),
    ordered from the least damped (smallest ζ) up; rigid-body roots last.

    Group and dominant coordinate come from the participation factors |l_i r_i| of the left
    and right eigenvectors (Pérez-Arriaga, Verghese, Schweppe 1982), a position's summed
    with its rate's: they are free of units and say which states a mode is about, whereas
    amplitudes would let a spin rate that merely follows the positions (a wheel rolling on a
    changed radius) name a slow lateral mode. The group is the largest of lateral (y, roll,
    yaw), vertical (z, pitch), longitudinal (x) and spin.
    """
    lam, left, right = scipy.linalg.eig(jac, left=True, right=True)
    pos = info.positions
    weights = np.array([info.weight(i) for i in pos])
    # every state entry -> its coordinate (a position and its rate share one)
    coordinate = {int(i): int(i) for i in pos} | {
        int(r): int(i) for i, r in zip(pos, info.rates, strict=True)
    }
    coordinate |= {int(i): int(i) for i in info.spins}
    keys = sorted(set(coordinate.values()))
    column = np.array([keys.index(coordinate[i]) for i in range(len(info.names))])
    groups = np.array([info.group(i) for i in keys])
    out = []
    for k in range(lam.size):
        if lam[k].imag < -RIGID_ROOT:
            continue  # the conjugate of a pair kept through its Im λ > 0 partner
        lam_k = complex(lam[k].real, 0.0) if abs(lam[k].imag) <= RIGID_ROOT else complex(lam[k])
        part = np.abs(np.conj(left[:, k]) * right[:, k])
        part = np.bincount(column, weights=part, minlength=len(keys)) / (part.sum() or 1.0)
        share = {g: float(part[groups == g].sum()) for g in set(groups)}
        group = "rigid" if abs(lam_k) < RIGID_ROOT else max(share, key=share.get)
        v = right[:, k]
        shape = v[pos] * weights
        top = int(np.argmax(np.abs(shape)))
        norm = np.linalg.norm(shape)
        factor = abs(shape[top]) / shape[top] / norm if norm > 0.0 else 1.0
        out.append(
            Mode(
                eigenvalue=lam_k,
                shape=shape * factor,
                spin=v[info.spins] * factor,
                dominant_dof=info.label(keys[int(np.argmax(part))]),
                group=group,
            )
        )
    out.sort(key=lambda m: (m.rigid, m.damping_ratio, abs(m.eigenvalue)))
    return out


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion |aᴴb|² / (|a|² |b|²) of two complex shapes [-]."""
    den = float(np.vdot(a, a).real * np.vdot(b, b).real)
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0.0 else 0.0


# --------------------------------------------------------------------------- one speed
@dataclass
class LinearAnalysis:
    """The linearised model at one speed."""

    speed: float  # [m/s]
    names: tuple[str, ...]
    equilibrium: np.ndarray
    residual: float  # largest acceleration left at the equilibrium [m/s^2, rad/s^2]
    jacobian: np.ndarray
    modes: list[Mode]

    @property
    def info(self) -> StateInfo:
        return StateInfo(self.names)

    def least_damped(self, group: str | None = "lateral", oscillatory: bool = False) -> Mode | None:
        """The least-damped non-rigid mode (of ``group``; only oscillatory ones if asked)."""
        for m in self.modes:
            if m.rigid or (group is not None and m.group != group):
                continue
            if oscillatory and not m.oscillatory:
                continue
            return m
        return None

    def slowest(self, group: str | None = "lateral") -> Mode | None:
        """The non-rigid mode (of ``group``) with the largest real part: the slowest to decay."""
        found = [m for m in self.modes if not m.rigid and (group is None or m.group == group)]
        return max(found, key=lambda m: m.eigenvalue.real) if found else None


def linearise(scenario, speed: float, *, vehicle=None, step_scale: float = 1.0) -> LinearAnalysis:
    """Build the scenario's model at ``speed`` [m/s], find its equilibrium, linearise it.

    ``vehicle`` overrides the vehicle parameters (a ``VehicleParameters``, for parameter
    studies); ``step_scale`` multiplies the finite-difference steps.
    """
    check_straight(scenario)
    model = build_model(with_speed(scenario, speed), vehicle=vehicle)
    info = StateInfo(tuple(model.layout.names()))
    y, residual = equilibrium(model)
    jac = jacobian(model, y, state_steps(info, step_scale))
    return LinearAnalysis(float(speed), info.names, y, residual, jac, modes_of(jac, info))


def body_of(name: str) -> str:
    """The body a state entry belongs to: ``frame`` for ``frame.y`` and ``d.frame.y``,
    ``wheelset1`` for ``spin.wheelset1.axle``."""
    parts = name.split(".")
    return parts[1] if parts[0] in ("d", "spin") else parts[0]


def held_modes(analysis: LinearAnalysis, bodies: Sequence[str]) -> list[Mode]:
    """Modes of ``bodies`` with every other state held at the equilibrium.

    The rows and columns of those bodies' states in the Jacobian: e.g. ``("frame",)`` is the
    frame on its primary springs (the wheelsets fixed) and its secondary suspension, the
    suspension without the contact.
    """
    keep = np.array([i for i, n in enumerate(analysis.names) if body_of(n) in bodies], int)
    if keep.size == 0:
        raise StabilityError(f"no states of {', '.join(bodies)} in the model")
    names = tuple(analysis.names[i] for i in keep)
    return modes_of(analysis.jacobian[np.ix_(keep, keep)], StateInfo(names))


def _linearise_case(case: tuple) -> LinearAnalysis:
    """``linearise(*case)`` for :func:`bogiesim.experiments.parallel_map` (module level)."""
    scenario, speed, vehicle = case
    return linearise(scenario, speed, vehicle=vehicle)


# --------------------------------------------------------------------------- kinematic mode
def kinematic_mode(low: LinearAnalysis, high: LinearAnalysis) -> Mode | None:
    """The kinematic mode at the lower of two low speeds, or None if the model has none.

    A pair of oscillatory lateral modes (y, roll and yaw hold most of the shape, damping
    ratio below :data:`KINEMATIC_MAX_DAMPING`), one at each speed, with the same shape
    (MAC > 0.9) and eigenvalues proportional to the speed (λ/V equal within
    :data:`KINEMATIC_TOLERANCE`); the least damped of them if there are several.
    """
    found = []
    for m1 in low.modes:
        if not m1.oscillatory or m1.group != "lateral":
            continue
        if m1.damping_ratio >= KINEMATIC_MAX_DAMPING:
            continue
        p1 = m1.eigenvalue / low.speed
        for m2 in high.modes:
            if not m2.oscillatory or mac(m1.shape, m2.shape) < 0.9:
                continue
            if abs(m2.eigenvalue / high.speed - p1) <= KINEMATIC_TOLERANCE * abs(p1):
                found.append(m1)
                break
    return min(found, key=lambda m: m.damping_ratio) if found else None


def follow(start: Mode, analysis: LinearAnalysis) -> tuple[Mode | None, float]:
    """The mode of ``analysis`` most like ``start`` (largest MAC), and that MAC."""
    best, best_mac = None, 0.0
    for m in analysis.modes:
        if m.rigid:
            continue
        value = mac(start.shape, m.shape)
        if value > best_mac:
            best, best_mac = m, value
    return best, best_mac


def speed_ladder(speeds: Sequence[float], step: float = LADDER_STEP) -> np.ndarray:
    """The reference speeds, the requested ones and fill-ins no more than ``step`` apart."""
    top = max(max(speeds), REFERENCE_SPEEDS[-1])
    fill = np.arange(step, top + step, step)
    fill = fill[fill < top]
    out = np.unique(np.round(np.concatenate([REFERENCE_SPEEDS, speeds, fill]), 9))
    return out


# --------------------------------------------------------------------------- the sweep
@dataclass
class LinearSweep:
    """Eigen-analysis over speeds of one linearisation, with the kinematic mode followed."""

    linearisation: str
    description: str
    speeds: np.ndarray  # the requested speeds [m/s]
    analyses: dict[float, LinearAnalysis]  # every speed analysed (ladder included)
    kinematic: dict[float, Mode] = field(default_factory=dict)  # followed kinematic mode
    critical_speed: float | None = None  # [m/s]
    critical_mode: Mode | None = None
    note: str = ""
    critical_analysis: LinearAnalysis | None = None  # the model linearised at critical_speed
    conicity: float | None = None  # the quasi-linear cone's
    cone_file: Path | None = None

    def shapes_speed(self) -> tuple[float, LinearAnalysis]:
        """The speed at which to show mode shapes and the analysis there: the critical
        speed if there is one, else the highest speed asked."""
        if self.critical_speed is not None and self.critical_analysis is not None:
            return self.critical_speed, self.critical_analysis
        top = float(max(self.speeds))
        return top, self.at(top)

    def at(self, speed: float) -> LinearAnalysis:
        return self.analyses[float(np.round(speed, 9))]

    @property
    def has_kinematic_mode(self) -> bool:
        return bool(self.kinematic)

    @property
    def kinematic_wavelength(self) -> float | None:
        """Wavelength [m] of the kinematic mode at the lowest reference speed, V / f."""
        m = self.kinematic.get(REFERENCE_SPEEDS[0])
        return REFERENCE_SPEEDS[0] / m.frequency if m is not None else None

    def hunting_mode(self, speed: float) -> Mode | None:
        return self.kinematic.get(float(np.round(speed, 9)))


def analyse_cases(cases: list[tuple], *, workers: int | None = None, progress: bool = False):
    """:func:`linearise` for every (scenario, speed, vehicle) case, on all local cores."""
    from bogiesim.experiments import parallel_map

    return parallel_map(
        _linearise_case, cases, label="linearisations", workers=workers, progress=progress
    )


def ladder_cases(scenario, speeds: Sequence[float], vehicle=None) -> list[tuple]:
    """The (scenario, speed, vehicle) cases of a sweep over ``speeds`` (ladder included)."""
    check_straight(scenario)
    return [(scenario, float(v), vehicle) for v in speed_ladder(speeds)]


def assemble_sweep(
    linearisation: str,
    description: str,
    speeds: Sequence[float],
    analyses: Sequence[LinearAnalysis],
    *,
    scenario=None,
    vehicle=None,
    refine: bool = True,
) -> LinearSweep:
    """Follow the kinematic mode over ``analyses`` and find the linear critical speed.

    With ``refine`` (and the ``scenario`` and ``vehicle`` the analyses came from) the zero
    crossing of the damping ratio is refined by Brent's method to 0.01 m/s; else it is
    interpolated linearly between the ladder speeds.
    """
    table = {float(np.round(a.speed, 9)): a for a in analyses}
    sweep = LinearSweep(linearisation, description, np.asarray(speeds, float), table)
    ladder = sorted(table)
    v1, v2 = REFERENCE_SPEEDS
    start = kinematic_mode(table[v1], table[v2])
    if start is None:
        sweep.note = (
            "no kinematic mode: no underdamped lateral root proportional to the speed at low speed"
        )
        return sweep
    sweep.kinematic[v1] = start
    current, current_speed = start, v1
    for v in ladder[ladder.index(v1) + 1 :]:
        mode, value = follow(current, table[v])
        if mode is None or value < MAC_LOST:
            sweep.note = f"kinematic mode lost above {current_speed:g} m/s (MAC {value:.2f})"
            break
        sweep.kinematic[v] = mode
        current, current_speed = mode, v
    _critical_speed(sweep, scenario, vehicle, refine)
    _least_damped_crossing(sweep, scenario, vehicle, refine)
    return sweep


def least_damped_lateral(analysis: LinearAnalysis) -> Mode | None:
    """The oscillatory, non-rigid lateral mode of ``analysis`` with the smallest damping
    ratio, or None."""
    modes = [m for m in analysis.modes if m.oscillatory and not m.rigid and m.group == "lateral"]
    return min(modes, key=lambda m: m.damping_ratio) if modes else None


def _least_damped_crossing(sweep: LinearSweep, scenario, vehicle, refine: bool) -> None:
    """Lower the critical speed to where the least-damped oscillatory lateral mode first
    crosses zero damping, if that is below the followed kinematic mode's crossing.

    The followed mode can veer away from the mode that goes unstable: a full vehicle's rear
    bogie kinematic mode meets the car body's sway mode (about 1 Hz) at low speed and the
    shape-following stays on the sway mode, which remains damped, while the bogie's hunting
    mode goes unstable. The loss of stability is the first speed at which any such mode
    has ζ ≤ 0, whatever it was followed from (the minimum of continuous damping ratios is
    continuous, so the crossing is refined like the followed one).
    """
    limit = sweep.critical_speed if sweep.critical_speed is not None else math.inf
    top = float(max(sweep.speeds))
    ladder = [v for v in sorted(sweep.analyses) if v >= REFERENCE_SPEEDS[0] and v <= top + 1e-9]
    zeta = {}
    for v in ladder:
        m = least_damped_lateral(sweep.analyses[v])
        zeta[v] = m.damping_ratio if m is not None else math.inf
    for va, vb in zip(ladder[:-1], ladder[1:], strict=True):
        if vb >= limit:
            return
        if zeta[va] > 0.0 >= zeta[vb]:
            break
    else:
        return
    followed = sweep.kinematic.get(vb)
    veered = least_damped_lateral(sweep.analyses[vb])
    if followed is not None and veered is followed:
        return  # the followed mode itself: _critical_speed found it
    if refine and scenario is not None:
        vc = brentq(
            lambda v: least_damped_lateral(linearise(scenario, v, vehicle=vehicle)).damping_ratio,
            va, vb, xtol=0.01,
        )  # fmt: skip
        sweep.critical_analysis = linearise(scenario, vc, vehicle=vehicle)
        mode = least_damped_lateral(sweep.critical_analysis)
    else:
        za, zb = zeta[va], zeta[vb]
        vc = va + za * (vb - va) / (za - zb)
        mode, sweep.critical_analysis = veered, None
    before = (
        f"the followed kinematic mode crosses at {sweep.critical_speed:.2f} m/s"
        if sweep.critical_speed is not None
        else sweep.note or "the followed kinematic mode stays damped"
    )
    sweep.critical_speed, sweep.critical_mode = float(vc), mode
    sweep.note = (
        f"{OTHER_UNSTABLE} ({mode.frequency:.2f} Hz, "
        f"{mode.dominant_dof}), which goes unstable first; {before}"
    )


def _critical_speed(sweep: LinearSweep, scenario, vehicle, refine: bool) -> None:
    followed = sorted(sweep.kinematic)
    top = float(max(sweep.speeds))
    for va, vb in zip(followed[:-1], followed[1:], strict=True):
        za, zb = sweep.kinematic[va].damping_ratio, sweep.kinematic[vb].damping_ratio
        if za > 0.0 >= zb and vb <= top + 1e-9:
            break
    else:
        if followed and sweep.kinematic[followed[0]].damping_ratio <= 0.0:
            sweep.note = "the kinematic mode is unstable already at the lowest speed"
        elif not sweep.note:
            sweep.note = f"the kinematic mode stays damped up to {top:g} m/s"
        return
    reference = sweep.kinematic[va]
    if refine and scenario is not None:

        def zeta(v):
            mode, _ = follow(reference, linearise(scenario, v, vehicle=vehicle))
            return mode.damping_ratio

        vc = brentq(zeta, va, vb, xtol=0.01)
        sweep.critical_analysis = linearise(scenario, vc, vehicle=vehicle)
        mode, _ = follow(reference, sweep.critical_analysis)
    else:
        vc = va + za * (vb - va) / (za - zb)
        mode = sweep.kinematic[vb]
    sweep.critical_speed = float(vc)
    sweep.critical_mode = mode


def linear_sweep(
    scenario,
    speeds: Sequence[float],
    *,
    linearisation: str = "tangent",
    amplitude: float = 3e-3,
    directory: str | Path | None = None,
    vehicle=None,
    workers: int | None = None,
    progress: bool = False,
) -> LinearSweep:
    """Eigen-analysis of ``scenario`` over ``speeds`` [m/s] with one linearisation.

    ``quasi-linear`` writes its cone profile into ``directory`` (required then).
    """
    prepared, conicity, cone = prepare_linearisation(scenario, linearisation, amplitude, directory)
    analyses = analyse_cases(
        ladder_cases(prepared, speeds, vehicle), workers=workers, progress=progress
    )
    sweep = assemble_sweep(
        linearisation,
        describe(linearisation, amplitude),
        speeds,
        analyses,
        scenario=prepared,
        vehicle=vehicle,
    )
    sweep.conicity, sweep.cone_file = conicity, cone
    return sweep


def describe(linearisation: str, amplitude: float = 3e-3) -> str:
    """One line saying what a linearisation is."""
    if linearisation not in LINEARISATIONS:
        raise StabilityError(
            f"linearisation {linearisation!r} unknown; valid: {', '.join(LINEARISATIONS)}"
        )
    return LINEARISATIONS[linearisation].format(amplitude_mm=amplitude * 1e3)


def prepare_linearisation(scenario, linearisation: str, amplitude: float, directory):
    """(scenario to linearise, cone conicity or None, cone file or None)."""
    describe(linearisation, amplitude)
    check_straight(scenario)
    if linearisation == "tangent":
        return scenario, None, None
    if directory is None:
        raise StabilityError("the quasi-linear linearisation needs a directory for its cone")
    return quasi_linear_scenario(scenario, directory, amplitude)
