"""Scenarios: what to simulate, as YAML read into frozen dataclasses in SI units.

A scenario is configuration only (no model objects): the vehicle parameter file and wheel
design, the profiles and their assembly, the contact model and rail condition, the track and
the run settings. Every key has a default and its unit in its name (``speed_kmh``,
``radius_m``, ``cant_mm``); values are converted to SI once, here. A scenario is validated
completely before anything runs: an unknown key (with a "did you mean" hint), a wrong type, a
value out of its physical range or a missing file raises :class:`ScenarioError`, whose message
names the file, the key path (``track[2].radius_m``) and the line.

``extends: base.yaml`` (a path relative to the file) loads another scenario first and lays
this file over it: mappings merge key by key, lists such as ``track`` are replaced whole.

The scenario ``type`` chooses the dataclass (:data:`SCENARIO_TYPES`): ``run`` for a bogie
running along a track; the flange-climb experiment of issue 6 adds its own type with its own
sections next to the common ``vehicle``, ``profiles`` and ``contact``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from bogiesim import config
from bogiesim.config import param

# The creep-force models and rail-condition presets belong to bogiesim.contact; the fixed list
# of issue 5 stands in if that package cannot be imported.
try:
    from bogiesim.contact import creep as _creep
    from bogiesim.contact.conditions import _resolve as _find_rail_condition
    from bogiesim.contact.conditions import load_rail_condition as _load_rail_condition

    CONTACT_MODELS: tuple[str, ...] = tuple(_creep.MODELS)
    _DEFAULT_GRID = (_creep.DEFAULT_NX, _creep.DEFAULT_NY)
except ImportError:  # pragma: no cover - only while the contact package is incomplete
    _creep = None
    _load_rail_condition = None
    _find_rail_condition = None
    CONTACT_MODELS = ("fastsim", "linear", "polach")
    _DEFAULT_GRID = (20, 20)


#: admissible rail inclinations: YAML text -> slope (tan of the angle)
RAIL_INCLINATIONS = {"1:40": 1 / 40, "1:20": 1 / 20, "0": 0.0}

#: largest result file a run may record [bytes]; beyond it the scenario is refused
MAX_OUTPUT_BYTES = 2e9


class ScenarioError(config.ConfigError):
    """An invalid scenario: the message names the file, the key path and the line."""


def rail_inclination_slope(value) -> float:
    """Slope (tan of the angle) of an admissible rail inclination, ``'1:40'`` -> 0.025.

    The one rule for the scenario key ``profiles.rail_inclination`` and ``geometry
    --inclination``: one of :data:`RAIL_INCLINATIONS` (``'1:40'``, ``'1:20'`` or 0);
    raises ValueError otherwise.
    """
    text = str(value).replace(" ", "")
    if text in ("0", "0.0"):
        text = "0"
    if text not in RAIL_INCLINATIONS:
        raise ValueError(f"rail inclination {value!r} is not one of {', '.join(RAIL_INCLINATIONS)}")
    return RAIL_INCLINATIONS[text]


def _inclination_to_rad(value) -> float:
    return math.atan(rail_inclination_slope(value))


def _inclination_to_text(angle: float) -> str:
    for text, slope in RAIL_INCLINATIONS.items():
        if math.isclose(math.tan(angle), slope, abs_tol=1e-12):
            return text
    raise ValueError(f"rail inclination {angle} rad is not an admissible one")


# --------------------------------------------------------------------------- common sections
@dataclass(frozen=True)
class VehicleSettings:
    """The bogie: parameter file and wheel design (issue 5, "Wheel designs")."""

    parameters: Path = param(
        "passenger_bogie_tables12_manchester",
        data_kind="vehicles",
        suffixes=(".yaml", ".yml"),
        doc="vehicle parameter file: a name in bogiesim/data/vehicles or a path",
    )
    wheelset: str = param(
        "solid",
        choices=("solid", "independent"),
        doc="solid: both wheels on one rigid axle; independent: each wheel spins on its own (IRW)",
    )
    flange: str = param(
        "fixed",
        choices=("fixed", "free"),
        doc="fixed: traditional wheel (TKS); free: the flange ring spins on its own (PKS)",
    )
    flange_ring_inertia: float = param(
        6.0,
        key="flange_ring_inertia_kgm2",
        unit="kg m^2",
        positive=True,
        max=100.0,
        doc="spin inertia of one free flange ring; default: a steel ring of outer radius "
        "0.49 m, inner 0.45 m, width 30 mm (27.8 kg, 6.2 kg m^2), an estimate",
    )
    flange_bearing_mu: float = param(
        0.0015,
        unit="-",
        min=0.0,
        max=0.05,
        doc="friction coefficient of the ring bearing, torque mu*|F|*d/2; 0.0015 is the "
        "catalogue value for cylindrical roller bearings (SKF)",
    )
    flange_bearing_diameter: float = param(
        860.0,
        key="flange_bearing_diameter_mm",
        unit="mm",
        scale=1e-3,
        positive=True,
        max=1000.0,
        doc="mean diameter of the ring bearing (about the wheel rim inner diameter), estimate",
    )
    flange_bearing_drag: float = param(
        2.0,
        key="flange_bearing_drag_Nm",
        unit="N m",
        min=0.0,
        max=1000.0,
        doc="load-independent drag torque of the ring bearing (seals), estimate",
    )
    flange_bearing_slip: float = param(
        0.01,
        key="flange_bearing_slip_rad_s",
        unit="rad/s",
        positive=True,
        max=10.0,
        doc="relative spin rate over which the Coulomb bearing torque rises (tanh "
        "regularisation, keeps the right-hand side smooth)",
    )


@dataclass(frozen=True)
class ProfileSettings:
    """Wheel and rail profiles and how the wheelset and the track are assembled."""

    wheel: Path = param(
        "S1002",
        data_kind="profiles",
        suffixes=(".txt", ".dat", ".csv"),
        doc="wheel profile: a name in bogiesim/data/profiles or a path",
    )
    rail: Path = param(
        "UIC60",
        data_kind="profiles",
        suffixes=(".txt", ".dat", ".csv"),
        doc="rail profile: a name in bogiesim/data/profiles or a path",
    )
    gauge: float = param(
        1435.0,
        key="gauge_mm",
        unit="mm",
        scale=1e-3,
        min=1400.0,
        max=1470.0,
        doc="track gauge, measured gauge_depth_mm below the rail top (paper Table 1)",
    )
    gauge_depth: float = param(
        14.0,
        key="gauge_depth_mm",
        unit="mm",
        scale=1e-3,
        min=0.0,
        max=30.0,
        doc="depth below the rail top at which the gauge is measured (EN 13848-1: 14 mm)",
    )
    rail_inclination: float = param(
        "1:40",
        unit="-",
        convert=_inclination_to_rad,
        unconvert=_inclination_to_text,
        choices=tuple(RAIL_INCLINATIONS),
        doc="rail inclination toward the track centre: '1:40', '1:20' or 0",
    )
    back_to_back: float = param(
        1360.0,
        key="back_to_back_mm",
        unit="mm",
        scale=1e-3,
        min=1340.0,
        max=1380.0,
        doc="flange-back spacing of the wheelset",
    )
    r0: float = param(
        460.0,
        key="r0_mm",
        unit="mm",
        scale=1e-3,
        min=300.0,
        max=600.0,
        doc="nominal rolling radius at the tread datum",
    )
    s_split: float = param(
        -35.0,
        key="s_split_mm",
        unit="mm",
        scale=1e-3,
        min=-60.0,
        max=0.0,
        doc="flange/tread split on the wheel profile coordinate s (s <= s_split is flange); "
        "-35 mm is where the S1002 root arc R13 begins: root contacts load the tread body, "
        "flange-face contacts the flange body",
    )

    def track_assembly(self):
        """The :class:`bogiesim.contact.assembly.TrackAssembly` these settings describe."""
        import math

        from bogiesim.contact.assembly import TrackAssembly

        return TrackAssembly(
            gauge=self.gauge,
            gauge_depth=self.gauge_depth,
            inclination=math.tan(self.rail_inclination),
            back_to_back=self.back_to_back,
            r0=self.r0,
            s_split=self.s_split,
        )

    def _check(self, fail) -> None:
        try:
            from bogiesim.profiles import read_profile_points
        except ImportError:  # pragma: no cover - the profiles module is the lead's
            return
        for key, kind in (("wheel", "wheel"), ("rail", "rail")):
            try:
                read_profile_points(getattr(self, key), kind, role=f"profiles.{key}")
            except ValueError as exc:
                fail(key, f"invalid profile: {exc}")


@dataclass(frozen=True)
class ContactSettings:
    """Normal and tangential contact model and the rail condition."""

    model: str = param(
        "fastsim", choices=CONTACT_MODELS, doc="creep-force model: " + ", ".join(CONTACT_MODELS)
    )
    parameters: Mapping[str, float | str] = param(
        {},
        doc="creep-model parameters overriding the rail condition's and the model's defaults "
        "(bogiesim.contact.creep.MODEL_PARAMETERS, e.g. fastsim: {bound: elliptic})",
    )
    normal: str = param(
        "kik_piotrowski",
        choices=("hertz", "kik_piotrowski", "elastic_strips"),
        doc="normal-contact model: hertz (Hertz at every gap minimum), kik_piotrowski (strips "
        "fixed in the wheel, local Hertz slices: non-Hertzian, continuous), elastic_strips "
        "(strips coupled through the half-space: accurate, slow); docs/contact_mechanics.md",
    )
    nx: int = param(_DEFAULT_GRID[0], min=2, max=200, doc="FASTSIM grid: elements along each strip")
    ny: int = param(_DEFAULT_GRID[1], min=2, max=200, doc="FASTSIM grid: number of strips")
    rail_condition: Path = param(
        "dry",
        data_kind="contact",
        resolver=_find_rail_condition,
        doc="rail-condition preset (friction, creep reduction, Polach parameters for tread "
        "and flange): a name in contact/rail_conditions (dry, wet, lubricated_flange) or a path",
    )
    mu_tread: float | None = param(
        None, unit="-", positive=True, max=1.0, doc="tread friction coefficient; null: preset's"
    )
    mu_flange: float | None = param(
        None, unit="-", positive=True, max=1.0, doc="flange friction coefficient; null: preset's"
    )

    def _check(self, fail) -> None:
        if _creep is not None:
            try:
                _creep.model_parameters(self.model, self.parameters)
            except ValueError as exc:
                fail("parameters", str(exc))
        if _load_rail_condition is not None:
            try:
                _load_rail_condition(self.rail_condition)
            except (ValueError, OSError) as exc:
                fail("rail_condition", f"invalid preset: {exc}")


# --------------------------------------------------------------------------- track sections
@dataclass(frozen=True)
class TangentSection:
    """Straight track."""

    length: float = param(key="length_m", unit="m", positive=True, max=1e5, doc="length")

    curvature = 0.0
    signed_cant = 0.0


@dataclass(frozen=True)
class TransitionSection:
    """Clothoid transition with linear cant run-out, from the previous to the next section.

    Curvature and cant change linearly with distance from the end state of the previous
    section to the start state of the next (straight and level beyond either end of the
    track), so both are continuous.
    """

    length: float = param(key="length_m", unit="m", positive=True, max=1e4, doc="length")


@dataclass(frozen=True)
class CurveSection:
    """Circular curve with constant cant."""

    length: float = param(key="length_m", unit="m", positive=True, max=1e5, doc="length")
    radius: float = param(
        key="radius_m", unit="m", min=50.0, max=1e5, doc="radius of the track centreline"
    )
    direction: str = param("right", choices=("left", "right"), doc="direction of the curve")
    cant: float = param(
        0.0,
        key="cant_mm",
        unit="mm",
        scale=1e-3,
        min=0.0,
        max=200.0,
        doc="cant: height of the outer rail over the inner (EN 13803: at most 180 mm on "
        "ballast, 200 mm on slab track)",
    )

    @property
    def curvature(self) -> float:
        """Signed curvature [1/m]: positive for a curve to the right (toward +y)."""
        return (1.0 if self.direction == "right" else -1.0) / self.radius

    @property
    def signed_cant(self) -> float:
        """Rail height difference [m], positive when the left rail is higher."""
        return self.cant if self.direction == "right" else -self.cant


TrackSection = TangentSection | TransitionSection | CurveSection
TRACK_SECTIONS = {"tangent": TangentSection, "transition": TransitionSection, "curve": CurveSection}


def _spectrum_names() -> tuple[str, ...]:
    from bogiesim.track.irregularity import SPECTRA

    return tuple(SPECTRA)


@dataclass(frozen=True)
class IrregularitySettings:
    """Optional track irregularities: two-column files (distance, value), or a random
    realisation of a published spectrum (``bogiesim.track.irregularity``)."""

    lateral: Path | None = param(
        None,
        data_kind="path",
        doc="lateral alignment (+y, to the right) file; columns distance_m and value_m or value_mm",
    )
    vertical: Path | None = param(
        None,
        data_kind="path",
        doc="vertical level (+z, downward) file; columns distance_m and value_m or value_mm",
    )
    spectrum: str | None = param(
        None,
        choices=_spectrum_names(),
        doc="lateral and vertical irregularities drawn from this published PSD (ERRI B176 "
        "low/high level, FRA classes 1-6, docs/dynamics.md); null: none (or the files)",
    )
    seed: int = param(1, min=0, max=2**31 - 1, doc="seed of the spectrum's random realisation")
    wavelength_min: float = param(
        3.0, key="wavelength_min_m", unit="m", positive=True, max=1000.0,
        doc="shortest wavelength of the spectrum's realisation",
    )  # fmt: skip
    wavelength_max: float = param(
        70.0, key="wavelength_max_m", unit="m", positive=True, max=1000.0,
        doc="longest wavelength of the spectrum's realisation (3-70 m: EN 13848-1 D1 and D2)",
    )  # fmt: skip
    scale: float = param(1.0, unit="-", min=0.0, max=10.0, doc="factor on both irregularities")
    interpolation: str = param(
        "linear",
        choices=("linear", "cubic"),
        doc="between the samples (files or the realisation's 5 cm grid): linear, or cubic, the "
        "natural cubic spline through the same samples (C²: no slope jumps; docs/dynamics.md)",
    )

    def _check(self, fail) -> None:
        if self.spectrum is not None and (self.lateral or self.vertical):
            fail("spectrum", "give irregularity files or a spectrum, not both")
        if not self.wavelength_min < self.wavelength_max:
            fail("wavelength_min_m", "must be less than wavelength_max_m")


# --------------------------------------------------------------------------- run settings
@dataclass(frozen=True)
class InitialConditions:
    """Initial state: the equilibrium at the start position, plus a disturbance."""

    start: str = param(
        "settled",
        choices=("settled", "held"),
        doc="settled: every position starts at its quasi-static equilibrium there (steady "
        "curving in a curve) and the disturbance below is added to it; held: the lateral "
        "positions and yaw angles are the disturbance itself, relative to the bogie's track "
        "frame, only the vertical equilibrium is solved (the start before issue 9)",
    )

    wheelset_lateral: tuple[float, ...] = param(
        [0.0, 0.0],
        key="wheelset_lateral_mm",
        unit="mm",
        scale=1e-3,
        min=-10.0,
        max=10.0,
        length=2,
        doc="lateral displacement of the leading and trailing wheelset (+ toward the right "
        "rail), added to the start (see start)",
    )
    wheelset_yaw: tuple[float, ...] = param(
        [0.0, 0.0],
        key="wheelset_yaw_mrad",
        unit="mrad",
        scale=1e-3,
        min=-20.0,
        max=20.0,
        length=2,
        doc="yaw angle of the leading and trailing wheelset (+ nose to the right)",
    )
    wheelset_lateral_velocity: tuple[float, ...] = param(
        [0.0, 0.0],
        key="wheelset_lateral_velocity_m_s",
        unit="m/s",
        min=-1.0,
        max=1.0,
        length=2,
        doc="lateral velocity of the leading and trailing wheelset",
    )
    frame_lateral: float = param(
        0.0,
        key="frame_lateral_mm",
        unit="mm",
        scale=1e-3,
        min=-30.0,
        max=30.0,
        doc="lateral displacement of the bogie frame",
    )


#: the compiled integrators with the PI step control (bogiesim.simulation.simulate.COMPILED_METHODS)
COMPILED_SOLVERS = ("BS23", "DOPRI5")
#: every method that takes the PI control: those and the Rosenbrock-W ROS34PW2 and ROS34PW2T
#: (bogiesim.simulation.simulate.PI_METHODS)
PI_SOLVERS = (*COMPILED_SOLVERS, "ROS34PW2", "ROS34PW2T")


@dataclass(frozen=True)
class SolverSettings:
    """Integrator settings: a compiled method (BS23, DOPRI5, RKC, ROS34PW2, ROS34PW2T) or a
    scipy.integrate.solve_ivp method."""

    method: str = param(
        "BS23",
        choices=(
            "BS23",
            "DOPRI5",
            "RKC",
            "ROS34PW2",
            "ROS34PW2T",
            "RK45",
            "RK23",
            "DOP853",
            "Radau",
            "BDF",
            "LSODA",
        ),
        doc="BS23: compiled Bogacki-Shampine 3(2), scipy RK23's method without Python per "
        "step; DOPRI5: compiled Dormand-Prince 5(4), scipy RK45's; RKC: compiled "
        "Runge-Kutta-Chebyshev (Sommeijer, Shampine & Verwer 1997), stages grown with the "
        "stiffness; ROS34PW2: compiled Rosenbrock-W method of order 3 (Rang & Angermann "
        "2005), linearly implicit; ROS34PW2T: the same with the W-matrix's time column from "
        "the last step (all five held to RK45 by a test); the others scipy's solve_ivp "
        "(docs/dynamics.md)",
    )
    rtol: float = param(1e-4, positive=True, max=1e-1, unit="-", doc="relative tolerance")
    atol: float = param(1e-6, positive=True, max=1e-2, unit="state units", doc="absolute tolerance")
    max_step: float | None = param(
        None, key="max_step_s", unit="s", positive=True, max=1.0, doc="largest step; null: free"
    )
    step_control: str | None = param(
        None,
        choices=("standard", "pi"),
        doc="step-size control: standard (scipy's), pi (Gustafsson's PI control, the compiled "
        "methods only: fewer rejected steps where stability limits the step); null: pi for "
        "BS23, ROS34PW2 and ROS34PW2T, standard for DOPRI5 (RK45's steps) and scipy's",
    )

    def _check(self, fail) -> None:
        if self.step_control == "pi" and self.method not in PI_SOLVERS:
            rkc = self.method == "RKC"
            whose = "RKC, with its own control (rkc.f's)," if rkc else f"scipy's {self.method}"
            fail(
                "step_control",
                f"{self.step_control!r} is for the compiled methods "
                f"({', '.join(PI_SOLVERS)}); {whose} takes standard",
            )


@dataclass(frozen=True)
class BudgetSettings:
    """Limits on the work of one run (:class:`bogiesim.simulation.budget.Budget`): a run
    that reaches one stops with status ``budget_exceeded``, the reason and where the
    contact chattered, never a hang. null disables a limit."""

    max_steps: int | None = param(
        2_000_000, positive=True, max=1e9, doc="solver steps of the run in all"
    )
    max_wall_s: float | None = param(
        3600.0, unit="s", positive=True, max=1e6, doc="wall-clock time of the run"
    )
    stall_steps: int | None = param(
        20_000,
        min=10,
        max=1e8,
        doc="stalled (a chattering contact): this many consecutive solver steps advance the "
        "simulated time by less than stall_advance_ms",
    )
    stall_advance: float = param(
        1.0,
        key="stall_advance_ms",
        unit="ms",
        scale=1e-3,
        positive=True,
        max=1e4,
        doc="simulated time that stall_steps consecutive steps must at least advance",
    )


@dataclass(frozen=True)
class RigBudgetSettings(BudgetSettings):
    """Limits on the work of one flange-rig case (the steady-state search, all its
    integrations together, or one climb ramp): status ``budget_exceeded`` with the reason.
    A steady state of the shipped profiles takes 1-3 thousand LSODA steps and ~1 s."""

    max_steps: int | None = param(
        200_000, positive=True, max=1e9, doc="solver steps of one case in all"
    )
    max_wall_s: float | None = param(
        120.0, unit="s", positive=True, max=1e6, doc="wall-clock time of one case"
    )
    stall_steps: int | None = param(
        5_000,
        min=10,
        max=1e8,
        doc="stalled (a chattering contact): this many consecutive solver steps advance the "
        "simulated time by less than stall_advance_ms",
    )


@dataclass(frozen=True)
class RunSettings:
    """Speed, length of the run, output and stop criteria."""

    speed: float = param(
        60.0,
        key="speed_kmh",
        unit="km/h",
        scale=1 / 3.6,
        positive=True,
        max=400.0,
        doc="constant forward speed of the track-following frame",
    )
    duration: float | None = param(
        None,
        key="duration_s",
        unit="s",
        positive=True,
        max=3600.0,
        doc="simulated time; null: from distance_m, or to the end of the track",
    )
    distance: float | None = param(
        None,
        key="distance_m",
        unit="m",
        positive=True,
        max=1e5,
        doc="distance to run; null: from duration_s, or to the end of the track",
    )
    start_distance: float = param(
        0.0,
        key="start_distance_m",
        unit="m",
        min=0.0,
        max=1e5,
        doc="position of the bogie centre on the track at t = 0",
    )
    output_interval: float = param(
        0.005,
        key="output_interval_s",
        unit="s",
        positive=True,
        max=1.0,
        doc="sampling interval of the result file",
    )
    wheel_lift_stop: float = param(
        5.0,
        key="wheel_lift_stop_mm",
        unit="mm",
        scale=1e-3,
        positive=True,
        max=30.0,
        doc="stop the run as 'derailed' when a wheel lifts more than this",
    )
    lateral_stop: float = param(
        40.0,
        key="lateral_stop_mm",
        unit="mm",
        scale=1e-3,
        positive=True,
        max=200.0,
        doc="stop the run as 'failed' (state blows up) when a wheelset moves more than this",
    )
    initial: InitialConditions = param(InitialConditions, doc="initial conditions")
    solver: SolverSettings = param(SolverSettings, doc="integrator settings")
    budget: BudgetSettings = param(BudgetSettings, doc="limits on the work of the run")

    def _check(self, fail) -> None:
        if self.duration is not None and self.distance is not None:
            fail("duration_s", "give duration_s or distance_m, not both")

    def end_time(self, track_length: float) -> float:
        """Simulated time of the run [s]: the duration, the distance over the speed, or the
        time for the bogie centre to reach the end of the track."""
        if self.duration is not None:
            return self.duration
        distance = (
            self.distance if self.distance is not None else track_length - self.start_distance
        )
        return distance / self.speed


# --------------------------------------------------------------------------- scenarios
@dataclass(frozen=True)
class Scenario:
    """The part every scenario type shares."""

    type: str = param("run", doc="scenario type: run | flange_climb")
    name: str = param("", doc="name of the scenario; default: the file name without .yaml")
    description: str = param("", doc="free text")
    vehicle: VehicleSettings = param(VehicleSettings, doc="the bogie and its wheel design")
    profiles: ProfileSettings = param(ProfileSettings, doc="profiles and assembly")
    contact: ContactSettings = param(ContactSettings, doc="contact model and rail condition")
    source: Path | None = param(None, internal=True, doc="the file the scenario came from")

    def to_yaml(self) -> str:
        """The fully resolved scenario as YAML (keys with units, resolved file paths): the
        text stored in every result file; :func:`scenario_from_text` reads it back."""
        origin = f"# resolved from {self.source}\n" if self.source is not None else ""
        return origin + config.dump(self)


@dataclass(frozen=True)
class RunScenario(Scenario):
    """``type: run``: the bogie runs along a track at constant speed."""

    track: tuple[TangentSection | TransitionSection | CurveSection, ...] = param(
        (TangentSection(length=100.0),),
        variants=TRACK_SECTIONS,
        doc="list of sections (tangent, transition, curve) in running order",
    )
    irregularities: IrregularitySettings = param(IrregularitySettings, doc="irregularities")
    run: RunSettings = param(RunSettings, doc="speed, duration, output, solver")

    def _check(self, fail) -> None:
        for i in range(1, len(self.track)):
            if isinstance(self.track[i], TransitionSection) and isinstance(
                self.track[i - 1], TransitionSection
            ):
                fail(f"track[{i}].type", "two transitions in a row: put a tangent or curve between")
        length = sum(s.length for s in self.track)
        if self.run.start_distance >= length:
            fail("run.start_distance_m", f"must be less than the track length {length:g} m")
        if self.run.distance is not None and self.run.start_distance + self.run.distance > (
            length + 1e-9
        ):
            fail(
                "run.distance_m",
                f"start_distance_m + distance_m = {self.run.start_distance + self.run.distance:g}"
                f" m runs past the end of the track ({length:g} m)",
            )
        samples, channels = self.output_estimate()
        size = samples * channels * 8.0
        if size > MAX_OUTPUT_BYTES:
            fail(
                "run.output_interval_s",
                f"the result file would hold about {samples:.3g} samples x {channels} channels "
                f"x 8 bytes = {_bytes_text(size)}, more than the limit of "
                f"{_bytes_text(MAX_OUTPUT_BYTES)}: raise run.output_interval_s (now "
                f"{self.run.output_interval:g} s) or shorten the run (run.duration_s or "
                "run.distance_m)",
            )

    def output_estimate(self) -> tuple[float, int]:
        """(samples, channels) of the result file this run would record, before anything is
        built: the scenario's end time over the output interval, and the channels of the
        standard layout for its vehicle's bodies and wheelsets and its wheel design
        (``standard_channels``; the run adds a few more, 12-16 %, so the estimate is a
        little low)."""
        from bogiesim.simulation.results import standard_channels
        from bogiesim.vehicle.bogie import WheelDesign, spin_parts
        from bogiesim.vehicle.parameters import topology_result_bodies, topology_wheelsets

        length = sum(s.length for s in self.track)
        samples = math.floor(self.run.end_time(length) / self.run.output_interval) + 1.0
        design = WheelDesign(self.vehicle.wheelset, self.vehicle.flange)
        path = self.vehicle.parameters
        n, bodies = len(topology_wheelsets(path)), topology_result_bodies(path)
        return samples, len(standard_channels(n, spin_parts(design), bodies=bodies))


def _bytes_text(n: float) -> str:
    """A byte count in GB (10^9 bytes) or TB, for messages."""
    return f"{n / 1e9:.3g} GB" if n < 1e12 else f"{n / 1e12:.3g} TB"


@dataclass(frozen=True)
class RigSettings:
    """The flange-contact rig (``docs/study.md``): one wheel held at an angle of attack,
    loaded vertically and pressed laterally against its rail, rolling at constant speed."""

    speed: float = param(
        70.0,
        key="speed_kmh",
        unit="km/h",
        scale=1 / 3.6,
        positive=True,
        max=400.0,
        doc="rolling speed (the paper's model has none; 70 km/h as curve_R250.yaml)",
    )
    wheel_load: float = param(
        125.0,
        key="wheel_load_kN",
        unit="kN",
        scale=1e3,
        positive=True,
        max=500.0,
        doc="vertical load Q on the flanging wheel (paper Figs. 4 and 6: 125 kN)",
    )
    guiding_force: float = param(
        50.0,
        key="guiding_force_kN",
        unit="kN",
        scale=1e3,
        positive=True,
        max=500.0,
        doc="lateral guiding force Y_G pressing the flange against the rail (paper Fig. 6: 50 kN)",
    )
    attack_angle: float = param(
        15.0,
        key="attack_angle_mrad",
        unit="mrad",
        scale=1e-3,
        min=-100.0,
        max=100.0,
        doc="angle of attack psi, + with the flange contact leading (paper Fig. 4: 15 mrad)",
    )
    wheel_mass: float = param(
        750.0,
        key="wheel_mass_kg",
        unit="kg",
        positive=True,
        max=5000.0,
        doc="mass moved laterally and vertically: half the wheelset of paper Table 2 (1500 kg); "
        "only the transients depend on it",
    )
    budget: RigBudgetSettings = param(
        RigBudgetSettings, doc="limits on the work of one case (steady state or climb ramp)"
    )


@dataclass(frozen=True)
class ClimbSettings:
    """The climb test: the guiding force ramps up until the wheel climbs the rail."""

    ramp_rate: float = param(
        200.0,
        key="ramp_rate_kN_s",
        unit="kN/s",
        scale=1e3,
        positive=True,
        max=1e4,
        doc="rate of rise of the guiding force; 200 kN/s gives the climb Y/Q within 1 % of "
        "100 kN/s (measured at psi = 2 mrad): quasi-static",
    )
    start_ratio: float = param(
        0.8,
        unit="-",
        positive=True,
        max=3.0,
        doc="Y_G/Q at which the ramp starts (from the steady state there)",
    )
    lift_stop: float = param(
        5.0,
        key="lift_stop_mm",
        unit="mm",
        scale=1e-3,
        positive=True,
        max=30.0,
        doc="tread lift at which the wheel counts as climbed and the ramp stops",
    )
    tread_spin: str = param(
        "held",
        choices=("held", "free"),
        doc="held: during the ramp the tread keeps the spin rate of its rolling start (the "
        "axle's other wheel sets it, the paper's kinematics: omega_W r_W = V); free: the wheel "
        "spins freely (a lifted TKS wheel then rolls on its flange)",
    )
    max_ratio: float = param(
        4.0,
        unit="-",
        positive=True,
        max=10.0,
        doc="Y_G/Q at which the ramp gives up (reported as not climbed)",
    )


@dataclass(frozen=True)
class FlangeClimbScenario(Scenario):
    """``type: flange_climb``: the flange-contact rig and the climb test of issue 6."""

    rig: RigSettings = param(RigSettings, doc="the rig: speed, loads, angle of attack")
    climb: ClimbSettings = param(ClimbSettings, doc="the climb test's force ramp")


#: scenario type name -> dataclass
SCENARIO_TYPES: dict[str, type[Scenario]] = {
    "run": RunScenario,
    "flange_climb": FlangeClimbScenario,
}


# --------------------------------------------------------------------------- loading
def _read_with_extends(path: Path, seen: tuple[Path, ...] = ()) -> config.Located:
    located = _require_content(config.read_yaml_file(path, ScenarioError))
    return _resolve_extends(located, seen + (path.resolve(),))


def _require_content(located: config.Located) -> config.Located:
    """Refuse an empty scenario (nothing, or only comments): it would silently run the
    defaults."""
    if located.data is None:
        raise located.error(
            "",
            "the scenario is empty (no keys, only blank or comment lines); a scenario names "
            "at least its type ('type: run' or 'type: flange_climb') and the sections it "
            "changes from the defaults (see scenarios/README.md)",
            ScenarioError,
        )
    return located


def _resolve_extends(located: config.Located, seen: tuple[Path, ...]) -> config.Located:
    data = located.data
    if not isinstance(data, dict) or "extends" not in data:
        return located
    base_name = data.pop("extends")
    if not isinstance(base_name, str):
        raise located.error("extends", "expected the path of a scenario file", ScenarioError)
    base_dir = located.file.parent if located.file is not None else Path.cwd()
    base_path = (base_dir / base_name).resolve()
    if base_path in seen:
        raise located.error("extends", f"circular extends through {base_path}", ScenarioError)
    if not base_path.is_file():
        raise located.error("extends", f"file {base_path} not found", ScenarioError)
    base = _read_with_extends(base_path, seen)
    located.where.pop("extends", None)
    return config.merge(base, located)


def _from_located(located: config.Located, source: Path | None) -> Scenario:
    data = located.data
    if not isinstance(data, dict):
        raise located.error("", "a scenario is a mapping of sections", ScenarioError)
    kind = data.get("type", "run")
    if kind not in SCENARIO_TYPES:
        raise located.error(
            "type",
            f"unknown scenario type {kind!r}; valid: {', '.join(SCENARIO_TYPES)}"
            f"{config.did_you_mean(str(kind), SCENARIO_TYPES)}",
            ScenarioError,
        )
    scenario = config.build(SCENARIO_TYPES[kind], located, ScenarioError, source=source)
    if not scenario.name and source is not None:
        scenario = replace(scenario, name=source.stem)
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Parameters
    ----------
    path : str or Path
        The YAML file. Relative file names inside it (profiles, irregularities, ``extends``)
        are taken from its folder first, then from the files shipped with bogiesim.

    Returns
    -------
    Scenario
        A frozen dataclass (:class:`RunScenario` for ``type: run``) in SI units.

    Raises
    ------
    ScenarioError
        Naming the file, the key path and the line of the first problem found.
    """
    path = Path(path)
    return _from_located(_read_with_extends(path), path)


def scenario_from_text(text: str, source: str | Path | None = None) -> Scenario:
    """Validate a scenario given as YAML text (e.g. the text stored in a result file).

    ``source`` names it in error messages and is the folder relative paths are taken from.
    """
    file = Path(source) if source is not None else None
    located = _require_content(config.read_yaml(text, file, ScenarioError))
    located = _resolve_extends(located, ())
    return _from_located(located, file)


def reference_markdown() -> str:
    """The table of every key of a ``run`` scenario (unit, default, admissible values,
    meaning) as printed in ``scenarios/README.md``; regenerate it with
    ``python -c "import bogiesim.scenario as s; print(s.reference_markdown())"``; then the
    keys that a ``flange_climb`` scenario adds to the common sections."""
    common = {key for key, *_ in config.reference_rows(Scenario)}
    rig = config.reference_table(FlangeClimbScenario).splitlines()
    extra = [line for line in rig[2:] if line.split("`")[1] not in common]
    return "\n".join(
        [
            config.reference_table(RunScenario),
            "",
            "Keys of `type: flange_climb` (besides `type`, `name`, `description`, `vehicle`, "
            "`profiles`, `contact`):",
            "",
            *rig[:2],
            *extra,
        ]
    )
