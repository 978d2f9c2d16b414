"""Vehicle parameter sets: bodies and suspension, read from a cited YAML file.

A vehicle file names its **topology** (``topology:``), the template that turns its named
parameter groups into bodies and elements (:mod:`bogiesim.vehicle.topology`):

- ``single_bogie`` (:class:`VehicleParameters`): one bogie, frame and two wheelsets, under
  the share of a car body that follows the track (the study's model). The shipped set
  ``passenger_bogie_tables12_manchester`` takes the bodies from the study's Tables 1-2 and
  the suspension from the Manchester benchmark passenger vehicle 1 (Iwnicki 1998).
- ``two_bogie_vehicle`` (:class:`TwoBogieVehicleParameters`): a car body on two bogies, four
  wheelsets. The shipped set ``manchester_vehicle1`` is the Manchester benchmark passenger
  vehicle 1 (Iwnicki 1998).

Either may add ``extra_elements``: spring-dampers between named bodies (:class:`ExtraElement`),
so that a vehicle can be extended without Python. Every YAML file gives the source and
confidence of every value. Keys carry their units (``Kz_kN_per_m``); the loader converts to
SI once and validates like a scenario (:class:`VehicleParameterError` names the file, key and
line). A file without ``topology`` is a ``single_bogie`` (the format before issue 11).

Axes: the track frame of ``docs/architecture.md`` (x forward, y right along the axle, z down);
``Ixx, Iyy, Izz`` are the roll, pitch and yaw inertias about the centre of mass, ``Iyy`` of a
wheelset being its spin inertia. Stiffness and damping are per element (per axlebox for the
primary suspension, per bogie side for the secondary one).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from bogiesim import config
from bogiesim.config import param
from bogiesim.resources import find_data_file
from bogiesim.textfiles import TextFileError, read_text

#: the parameter set used when a scenario names none
DEFAULT_VEHICLE = "passenger_bogie_tables12_manchester"
#: standard gravity [m/s^2]
G_STANDARD = 9.80665

_kN = 1e3
_mm = 1e-3

#: topology -> the names of its bodies (state order; the track-following car body last)
TOPOLOGY_BODIES = {
    "single_bogie": ("frame", "wheelset1", "wheelset2", "carbody"),
    "two_bogie_vehicle": (
        "carbody", "frame1", "frame2", "wheelset1", "wheelset2", "wheelset3", "wheelset4",
    ),
}  # fmt: skip


class VehicleParameterError(config.ConfigError):
    """An invalid vehicle parameter file: the message names the file, key path and line."""


def _mass(doc: str):
    return param(key="mass_kg", unit="kg", positive=True, max=1e5, doc=doc)


def _inertia(axis: str):
    return param(
        key=f"I{axis}_kgm2", unit="kg m^2", positive=True, max=1e7, doc=f"inertia about {axis}"
    )


@dataclass(frozen=True)
class Body:
    """A rigid body: mass [kg], inertias about its centre of mass [kg m²] in the track axes
    (``Ixx`` roll, ``Iyy`` pitch / wheelset spin, ``Izz`` yaw), centre-of-mass height above
    the rail top [m]."""

    mass: float = _mass("mass")
    Ixx: float = _inertia("xx")
    Iyy: float = _inertia("yy")
    Izz: float = _inertia("zz")
    cg_height: float = param(
        key="cg_height_m", unit="m", positive=True, max=5.0, doc="centre-of-mass height"
    )


@dataclass(frozen=True)
class CarBody:
    """The car body's share is not a free parameter set: only its centre-of-mass height."""

    cg_height: float = param(
        key="cg_height_m", unit="m", positive=True, max=5.0, doc="centre-of-mass height"
    )


def _stiffness(axis: str):
    return param(
        key=f"K{axis}_kN_per_m", unit="kN/m", scale=_kN, min=0.0, max=1e6, doc=f"stiffness {axis}"
    )


def _damping(axis: str):
    return param(
        key=f"C{axis}_kNs_per_m", unit="kN s/m", scale=_kN, min=0.0, max=1e4, doc=f"damping {axis}"
    )


@dataclass(frozen=True)
class PrimarySuspension:
    """Primary suspension, per axlebox (axlebox - frame): stiffness [N/m], damping
    [N s/m], lateral semi-spacing from the track centre [m], height above the rail [m]."""

    kx: float = _stiffness("x")
    ky: float = _stiffness("y")
    kz: float = _stiffness("z")
    cx: float = _damping("x")
    cy: float = _damping("y")
    cz: float = _damping("z")
    semi_spacing: float = param(key="semi_spacing_m", unit="m", positive=True, max=2.0)
    height: float = param(key="height_m", unit="m", positive=True, max=3.0)


@dataclass(frozen=True)
class YawDamper:
    """Longitudinal yaw damper between frame and car body, one per side: damping
    [N s/m], blow-off (saturation) force [N], lateral semi-spacing [m]."""

    damping: float = param(key="damping_kNs_per_m", unit="kN s/m", scale=_kN, min=0.0, max=1e4)
    blow_off: float = param(key="blow_off_kN", unit="kN", scale=_kN, positive=True, max=1e3)
    semi_spacing: float = param(key="semi_spacing_m", unit="m", positive=True, max=2.0)

    def force(self, velocity) -> np.ndarray:
        """Damper force [N] at extension rate ``velocity`` [m/s] (opposing it): linear,
        limited smoothly to the blow-off force, F = −F_b·tanh(c·v / F_b)."""
        v = np.asarray(velocity, dtype=float)
        return -self.blow_off * np.tanh(self.damping * v / self.blow_off)


@dataclass(frozen=True)
class BumpStop:
    """Lateral bump stop between frame and car body: clearance [m] and the force table,
    displacement [m] (including the clearance) against force [N], symmetric in sign."""

    clearance: float = param(key="clearance_mm", unit="mm", scale=_mm, min=0.0, max=200.0)
    displacement: tuple[float, ...] = param(key="displacement_mm", unit="mm", scale=_mm)
    force: tuple[float, ...] = param(key="force_N", unit="N")
    height: float = param(key="height_m", unit="m", positive=True, max=3.0)

    def _check(self, fail) -> None:
        d, f = np.asarray(self.displacement), np.asarray(self.force)
        if d.size != f.size or d.size < 2:
            fail("force_N", "displacement_mm and force_N need the same length (at least 2)")
        if np.any(np.diff(d) <= 0):
            fail("displacement_mm", "must increase strictly")
        if np.any(f < 0) or np.any(np.diff(f) < 0):
            fail("force_N", "must be >= 0 and not decrease")
        if abs(d[0] - self.clearance) > 1e-12 or f[0] != 0:
            fail("displacement_mm", "the table must start at the clearance with zero force")

    def force_at(self, dy) -> np.ndarray:
        """Restoring force [N] at lateral frame - car-body displacement ``dy`` [m]: zero
        inside the clearance, the table interpolated linearly beyond, extrapolated with the
        last slope, opposite in sign to ``dy``."""
        d, f = np.asarray(self.displacement), np.asarray(self.force)
        a = np.abs(np.asarray(dy, dtype=float))
        slope = (f[-1] - f[-2]) / (d[-1] - d[-2])
        mag = np.where(a <= d[-1], np.interp(a, d, f, left=0.0), f[-1] + slope * (a - d[-1]))
        return -np.sign(dy) * mag


@dataclass(frozen=True)
class SecondarySuspension:
    """Secondary suspension, per bogie side (frame - car body): stiffness [N/m], damping
    [N s/m], semi-spacing and height [m], anti-roll bar per bogie [N m/rad], yaw dampers
    and lateral bump stop."""

    kx: float = _stiffness("x")
    ky: float = _stiffness("y")
    kz: float = _stiffness("z")
    cy: float = _damping("y")
    cz: float = _damping("z")
    semi_spacing: float = param(key="semi_spacing_m", unit="m", positive=True, max=2.0)
    height: float = param(key="height_m", unit="m", positive=True, max=3.0)
    anti_roll: float = param(
        key="anti_roll_kNm_per_rad", unit="kN m/rad", scale=_kN, min=0.0, max=1e5
    )
    yaw_damper: YawDamper = param(doc="yaw dampers")
    bump_stop: BumpStop = param(doc="lateral bump stop")


def _vector(key: str, unit: str, scale: float, doc: str, lower: float | None = 0.0):
    return param((0.0, 0.0, 0.0), key=key, unit=unit, scale=scale, min=lower, length=3, doc=doc)


@dataclass(frozen=True)
class ExtraElement:
    """A spring-damper between two named bodies, added to a vehicle's template elements.

    The force F on the first body (minus F on the second) at the attachment point is
    ``preload - K u - D(C w)`` per axis, u and w the deflection and its rate (the point on
    the first body relative to the point on the second, in the first body's trajectory-frame
    axes), D linear or saturating at ``blow_off_kN`` (law ``blow_off``); law ``table`` adds
    the odd force table on ``table_axis``; ``Kr``, ``Cr`` act on the relative rotation.
    """

    name: str = param(doc="name of the element")
    between: tuple[str, ...] = param(length=2, doc="the two bodies; F acts on the first")
    point: tuple[float, ...] = param(
        key="point_m",
        unit="m",
        length=3,
        doc="attachment point in vehicle coordinates: x from the vehicle reference (car-body "
        "or bogie centre) forward, y right, z down from the rail top (< 0 above it)",
    )
    stiffness: tuple[float, ...] = _vector("K_kN_per_m", "kN/m", _kN, "stiffness x, y, z")
    damping: tuple[float, ...] = _vector("C_kNs_per_m", "kN s/m", _kN, "damping x, y, z")
    preload: tuple[float, ...] = _vector(
        "preload_kN", "kN", _kN, "force on the first body at zero deflection", lower=None
    )
    rotational_stiffness: tuple[float, ...] = _vector(
        "Kr_kNm_per_rad", "kN m/rad", _kN, "stiffness about x, y, z (relative rotation)"
    )
    rotational_damping: tuple[float, ...] = _vector(
        "Cr_kNms_per_rad", "kN m s/rad", _kN, "damping about x, y, z"
    )
    law: str = param("linear", choices=("linear", "blow_off", "table"), doc="force law")
    blow_off: float | None = param(
        None, key="blow_off_kN", unit="kN", scale=_kN, positive=True, max=1e3,
        doc="damping force limit (law blow_off)",
    )  # fmt: skip
    table_axis: str = param("y", choices=("x", "y", "z"), doc="axis of the force table")
    table_displacement: tuple[float, ...] | None = param(
        None, key="table_displacement_mm", unit="mm", scale=_mm,
        doc="force table: deflections, the first one the clearance (law table)",
    )  # fmt: skip
    table_force: tuple[float, ...] | None = param(
        None, key="table_force_N", unit="N", doc="force table: forces, the first 0 (law table)"
    )

    def _check(self, fail) -> None:
        if self.between[0] == self.between[1]:
            fail("between", "an element joins two different bodies")
        if self.law == "blow_off" and self.blow_off is None:
            fail("blow_off_kN", "law blow_off needs blow_off_kN")
        if self.law == "table":
            if self.table_displacement is None or self.table_force is None:
                fail("table_force_N", "law table needs table_displacement_mm and table_force_N")
            _check_table(self.table_displacement, self.table_force, fail, "table_")


def _check_table(d, f, fail, prefix: str = "") -> None:
    """A force table: same lengths (>= 2), deflections increasing, forces >= 0 rising,
    starting with zero force."""
    d, f = np.asarray(d, dtype=float), np.asarray(f, dtype=float)
    if d.size != f.size or d.size < 2:
        fail(f"{prefix}force_N", f"{prefix}displacement_mm and {prefix}force_N need the same "
             "length (at least 2)")  # fmt: skip
    if np.any(np.diff(d) <= 0) or d[0] < 0:
        fail(f"{prefix}displacement_mm", "must be >= 0 and increase strictly")
    if np.any(f < 0) or np.any(np.diff(f) < 0):
        fail(f"{prefix}force_N", "must be >= 0 and not decrease")
    if f[0] != 0:
        fail(f"{prefix}force_N", "the table must start with zero force (at the clearance)")


def _extra_elements():
    return param(
        (),
        variants={"spring_damper": ExtraElement},
        doc="spring-dampers between named bodies added to the template's elements",
    )


def _check_extra(params, fail) -> None:
    """The bodies an extra element names exist in the topology."""
    names = TOPOLOGY_BODIES[params.topology]
    for i, e in enumerate(params.extra_elements):
        for b in e.between:
            if b not in names:
                fail(
                    f"extra_elements[{i}].between",
                    f"no body {b!r} in a {params.topology}{config.did_you_mean(b, names)}; "
                    f"bodies: {', '.join(names)}",
                )


@dataclass(frozen=True)
class VehicleParameters:
    """One bogie's parameter set in SI units (see the module docstring for the axes)."""

    name: str = param(doc="name of the set")
    axle_load: float = param(
        key="axle_load_t", unit="t", scale=1e3, positive=True, max=40.0, doc="mass per wheelset"
    )
    wheelbase: float = param(key="wheelbase_mm", unit="mm", scale=_mm, positive=True, max=5000.0)
    axle_length: float = param(
        key="axle_length_mm", unit="mm", scale=_mm, positive=True, max=3000.0
    )
    wheelset: Body = param(doc="one wheelset")
    frame: Body = param(doc="the bogie frame")
    axlebox: Body = param(doc="one axlebox")
    carbody: CarBody = param(doc="the car body (its share is derived)")
    primary: PrimarySuspension = param(doc="primary suspension, per axlebox")
    secondary: SecondarySuspension = param(doc="secondary suspension, per side")
    topology: str = param(
        "single_bogie", choices=("single_bogie",), doc="template: one bogie under a car-body share"
    )
    description: str = param("", doc="free text")
    extra_elements: tuple[ExtraElement, ...] = _extra_elements()
    source: Path | None = param(None, internal=True, doc="the file")

    @property
    def bogie_mass(self) -> float:
        """Mass of the bogie [kg]: frame + 2 wheelsets + 4 axleboxes."""
        return self.frame.mass + 2 * self.wheelset.mass + 4 * self.axlebox.mass

    @property
    def carbody_share_mass(self) -> float:
        """Car-body mass carried by this bogie [kg], so that each wheelset loads the rails
        with ``axle_load``: 2·axle_load − bogie_mass."""
        return 2 * self.axle_load - self.bogie_mass

    @property
    def wheel_load(self) -> float:
        """Static vertical load of one wheel on its rail [N]: axle_load·g / 2."""
        return self.axle_load * G_STANDARD / 2

    @property
    def semi_wheelbase(self) -> float:
        """Half the wheelbase [m]."""
        return self.wheelbase / 2

    def _check(self, fail) -> None:
        if self.carbody_share_mass <= 0:
            fail(
                "axle_load_t",
                f"2 x axle load ({2 * self.axle_load:g} kg) must exceed the bogie's own mass "
                f"({self.bogie_mass:g} kg)",
            )
        _check_extra(self, fail)


@dataclass(frozen=True)
class TwoBogieVehicleParameters:
    """A car body on two bogies, four wheelsets, in SI units (the axes as above).

    Wheelsets 1, 2 in the leading bogie (frame1), 3, 4 in the trailing one (frame2); the
    wheelset masses include their axleboxes (no separate axlebox set)."""

    name: str = param(doc="name of the set")
    topology: str = param(choices=("two_bogie_vehicle",), doc="template: a car body on two bogies")
    bogie_spacing: float = param(
        key="bogie_spacing_mm", unit="mm", scale=_mm, positive=True, max=40000.0,
        doc="distance between the bogie centres",
    )  # fmt: skip
    wheelbase: float = param(key="wheelbase_mm", unit="mm", scale=_mm, positive=True, max=5000.0)
    carbody: Body = param(doc="the car body")
    frame: Body = param(doc="one bogie frame")
    wheelset: Body = param(doc="one wheelset, with its axleboxes")
    primary: PrimarySuspension = param(doc="primary suspension, per axlebox")
    secondary: SecondarySuspension = param(doc="secondary suspension, per bogie side")
    description: str = param("", doc="free text")
    extra_elements: tuple[ExtraElement, ...] = _extra_elements()
    source: Path | None = param(None, internal=True, doc="the file")

    @property
    def semi_wheelbase(self) -> float:
        """Half the bogie wheelbase [m]."""
        return self.wheelbase / 2

    @property
    def semi_bogie_spacing(self) -> float:
        """Half the distance between the bogie centres [m]."""
        return self.bogie_spacing / 2

    @property
    def mass(self) -> float:
        """Mass of the vehicle [kg]: car body + 2 frames + 4 wheelsets."""
        return self.carbody.mass + 2 * self.frame.mass + 4 * self.wheelset.mass

    @property
    def wheel_load(self) -> float:
        """Static vertical load of one wheel on its rail [N]: the vehicle's weight / 8."""
        return self.mass * G_STANDARD / 8

    def _check(self, fail) -> None:
        if self.bogie_spacing <= self.wheelbase:
            fail("bogie_spacing_mm", "must exceed the wheelbase (the bogies would overlap)")
        _check_extra(self, fail)


#: topology -> parameter class
PARAMETER_SETS = {
    "single_bogie": VehicleParameters,
    "two_bogie_vehicle": TwoBogieVehicleParameters,
}
AnyVehicleParameters = VehicleParameters | TwoBogieVehicleParameters


def _topology_of(path: str | Path) -> str:
    """The topology a vehicle file names, read without validating the rest of the file (a
    file that cannot be read counts as a single bogie: its errors are reported when it is
    loaded)."""
    try:
        data = yaml.safe_load(read_text(Path(path)))
        topology = data.get("topology", "single_bogie") if isinstance(data, dict) else ""
    except (TextFileError, yaml.YAMLError):
        topology = "single_bogie"
    return topology if topology in TOPOLOGY_BODIES else "single_bogie"


def topology_wheelsets(path: str | Path) -> tuple[str, ...]:
    """The wheelsets of the topology a vehicle file names (see :func:`_topology_of`)."""
    return tuple(n for n in TOPOLOGY_BODIES[_topology_of(path)] if n.startswith("wheelset"))


def topology_result_bodies(path: str | Path) -> tuple[str, ...]:
    """The bodies of ``/bodies/<name>`` in a result file of that vehicle file: those with
    degrees of freedom (not the single bogie's track-following car body) and two axleboxes
    per wheelset."""
    topology = _topology_of(path)
    names = [n for n in TOPOLOGY_BODIES[topology]]
    if topology == "single_bogie":
        names.remove("carbody")
    boxes = [f"axlebox{i + 1}" for i in range(2 * len(topology_wheelsets(path)))]
    return tuple(names + boxes)


def load_vehicle(name_or_path: str | Path = DEFAULT_VEHICLE) -> AnyVehicleParameters:
    """Read and validate a vehicle parameter file.

    Parameters
    ----------
    name_or_path : str or Path
        A path, or the name of a set shipped in ``bogiesim/data/vehicles``.

    Returns
    -------
    VehicleParameters or TwoBogieVehicleParameters
        Frozen, SI units; the class chosen by the file's ``topology`` (default
        ``single_bogie``).

    Raises
    ------
    VehicleParameterError
        Naming the file, key path and line of the problem (an unknown key, a wrong type, a
        value out of range, a missing key).
    FileNotFoundError
        If no such file exists (the message lists the shipped sets).
    """
    path = find_data_file(name_or_path, "vehicles", (".yaml", ".yml")).resolve()
    located = config.read_yaml_file(path, VehicleParameterError)
    data = located.data if isinstance(located.data, dict) else {}
    topology = data.get("topology", "single_bogie")
    if topology not in PARAMETER_SETS:
        raise located.error(
            "topology",
            f"unknown topology {topology!r}; valid: {', '.join(PARAMETER_SETS)}"
            f"{config.did_you_mean(str(topology), PARAMETER_SETS)}",
            VehicleParameterError,
        )
    return config.build(PARAMETER_SETS[topology], located, VehicleParameterError, source=path)
