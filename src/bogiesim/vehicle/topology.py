"""Topology templates: a vehicle parameter set expanded into named bodies and elements.

A template reads the named parameter groups of a vehicle file (:mod:`bogiesim.vehicle.
parameters`) and returns a :class:`VehicleTopology`: the bodies (mass, inertia, trajectory
frame, centre of mass, free degrees of freedom) and the spring-damper elements between them
at their points, in vehicle coordinates and SI units. The file's ``extra_elements`` are
appended. :mod:`bogiesim.vehicle.assembly` turns it into the kernel's tables.

**Vehicle coordinates** (straight track, nominal position): x forward from the vehicle
reference (the bogie centre of a single bogie, the car-body centre of a full vehicle), y to
the right, z down from the rail top (z < 0 above it).

Templates (``docs/vehicles.md``):

- ``single_bogie``: the study's model, exactly as before issue 11. Frame (6 DOF) and two
  wheelsets (5 DOF and their spins) all in the bogie's trajectory frame (wheelsets at x = ±a
  in it), and the car body's share as a body that follows the track (no DOF), whose
  quasi-static load (weight and uncompensated centrifugal force, with its roll load
  transfer) the secondary springs carry. Axleboxes are lumped with their wheelsets.
- ``two_bogie_vehicle``: a car body (6 DOF) on two bogies (frame 6 DOF, two wheelsets each),
  every body in its own trajectory frame at its longitudinal position (the trajectory
  coordinate system of SIMPACK and Universal Mechanism).
"""

from __future__ import annotations

from dataclasses import dataclass

from bogiesim.vehicle.parameters import (
    G_STANDARD,
    AnyVehicleParameters,
    ExtraElement,
    TwoBogieVehicleParameters,
    VehicleParameters,
)

RIGID_DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
WHEELSET_DOFS = ("x", "y", "z", "roll", "yaw")  # pitch is the spin
#: the full vehicle's car body moves with its trajectory frame along the track: the train pulls
#: it at the speed V (without that constraint nothing holds the vehicle's position along the
#: track; the force it takes is the running resistance)
CARBODY_DOFS = ("y", "z", "roll", "pitch", "yaw")
SIDE_SIGN = {"left": -1.0, "right": 1.0}

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class BodySpec:
    """A body: ``kind`` rigid | wheelset | track, mass [kg], inertia about its centre of mass
    (roll, pitch, yaw) [kg m²], its trajectory frame at ``frame_x`` [m] from the vehicle
    reference, its centre of mass at ``cg`` in that frame [m], its free degrees of freedom.

    A ``track`` body follows the track: no degree of freedom; it keeps the z, roll and pitch
    that its ``carrier`` has at static equilibrium, about the carrier's centre of mass
    (``cg`` is then that point: its attachment points keep where they were at equilibrium).
    """

    name: str
    kind: str
    mass: float
    inertia: Vec3
    frame_x: float
    cg: Vec3
    dofs: tuple[str, ...]
    carrier: str | None = None

    @property
    def x(self) -> float:
        """Nominal longitudinal position of the centre of mass, vehicle coordinates [m]."""
        return self.frame_x + self.cg[0]


@dataclass(frozen=True)
class SpringSpec:
    """A spring-damper between bodies ``a`` and ``b`` at ``point`` (vehicle coordinates
    [m]); the force F on a is preload - k u - D(c w) (+ the carried load of a track body
    b, + the force table), -F on b (``bogiesim.vehicle.fields.SPRING_FIELDS``)."""

    name: str
    a: str
    b: str
    point: Vec3
    k: Vec3 = (0.0, 0.0, 0.0)
    c: Vec3 = (0.0, 0.0, 0.0)
    preload: Vec3 = (0.0, 0.0, 0.0)
    carried: Vec3 = (0.0, 0.0, 0.0)
    kr: Vec3 = (0.0, 0.0, 0.0)
    cr: Vec3 = (0.0, 0.0, 0.0)
    follows: bool = False
    law: str = "linear"
    blow_off: float = 0.0
    table_axis: int = 1
    table: tuple[tuple[float, ...], tuple[float, ...]] | None = None  # deflection [m], force [N]


@dataclass(frozen=True)
class VehicleTopology:
    """A vehicle as named bodies and elements (what a template makes of a parameter set).

    ``wheelsets``: the wheelset bodies, leading first; ``axlebox_semi_spacing`` [m]: where
    the axleboxes sit on each axle (their channels are derived from the wheelset's motion);
    ``spin_inertia`` [kg m²] of one wheelset about its axle.
    """

    name: str
    topology: str
    bodies: tuple[BodySpec, ...]
    springs: tuple[SpringSpec, ...]
    wheelsets: tuple[str, ...]
    axlebox_semi_spacing: float
    spin_inertia: float

    def body(self, name: str) -> BodySpec:
        for b in self.bodies:
            if b.name == name:
                return b
        valid = ", ".join(b.name for b in self.bodies)
        raise ValueError(f"body {name!r} unknown; valid: {valid}")

    @property
    def lead(self) -> float:
        """How far the leading wheelset is ahead of the vehicle reference [m]."""
        return max(self.body(w).x for w in self.wheelsets)

    @property
    def trail(self) -> float:
        """How far the trailing wheelset is behind the vehicle reference [m]."""
        return -min(self.body(w).x for w in self.wheelsets)

    @property
    def mass(self) -> float:
        """Mass on the rails [kg]: every body, the track-following one included."""
        return sum(b.mass for b in self.bodies)


def _extra(e: ExtraElement) -> SpringSpec:
    table = None
    if e.law == "table":
        table = (tuple(e.table_displacement), tuple(e.table_force))
    return SpringSpec(
        name=e.name, a=e.between[0], b=e.between[1], point=tuple(e.point),
        k=tuple(e.stiffness), c=tuple(e.damping), preload=tuple(e.preload),
        kr=tuple(e.rotational_stiffness), cr=tuple(e.rotational_damping), law=e.law,
        blow_off=e.blow_off or 0.0, table_axis="xyz".index(e.table_axis), table=table,
    )  # fmt: skip


def _primary(
    name: str, ws: str, frame: str, x: float, side: str, v, load: float, follows: bool
) -> SpringSpec:
    """One axlebox's primary spring-damper (wheelset - frame), preloaded with ``load`` [N]."""
    p = v.primary
    return SpringSpec(
        name=name, a=ws, b=frame, point=(x, SIDE_SIGN[side] * p.semi_spacing, -p.height),
        k=(p.kx, p.ky, p.kz), c=(p.cx, p.cy, p.cz), preload=(0.0, 0.0, load), follows=follows,
    )  # fmt: skip


def _secondary(
    prefix: str,
    a: str,
    b: str,
    x: float,
    v,
    preload_z: float,
    carried_mass: float,
    zc: float,
    follows: bool,
) -> list[SpringSpec]:
    """The secondary suspension of one bogie between ``a`` and ``b`` (both directions of
    force follow a): two springs with lateral and vertical dampers, two yaw dampers with
    blow-off, the lateral bump stop and the anti-roll bar. ``carried_mass`` [kg]: the
    track-following car body's mass the springs carry (0 for a free car body), its centre of
    mass at ``zc`` [m]."""
    se = v.secondary
    ds, zs = se.semi_spacing, -se.height
    out = []
    for side, sg in SIDE_SIGN.items():
        # quasi-static load of a track-following car body: half on each side, and the roll
        # load transfer of its centre of mass at zc over the springs at zs, ±(zc - zs) F_y/2d
        carried = (
            0.5 * carried_mass,
            0.5 * carried_mass,
            -sg * (zc - zs) * carried_mass / (2 * ds),
        )
        out.append(
            SpringSpec(
                name=f"{prefix}secondary_{side}", a=a, b=b, point=(x, sg * ds, zs),
                k=(se.kx, se.ky, se.kz), c=(0.0, se.cy, se.cz), preload=(0.0, 0.0, preload_z),
                carried=carried if carried_mass else (0.0, 0.0, 0.0), follows=follows,
            )
        )  # fmt: skip
        yd = se.yaw_damper
        out.append(
            SpringSpec(
                name=f"{prefix}yaw_damper_{side}", a=a, b=b, point=(x, sg * yd.semi_spacing, zs),
                c=(yd.damping, 0.0, 0.0), law="blow_off", blow_off=yd.blow_off,
            )
        )  # fmt: skip
    bs = se.bump_stop
    out.append(
        SpringSpec(
            name=f"{prefix}bump_stop", a=a, b=b, point=(x, 0.0, -bs.height), law="table",
            table_axis=1, table=(tuple(bs.displacement), tuple(bs.force)),
        )
    )  # fmt: skip
    return out


def _anti_roll(name: str, a: str, b: str, point: Vec3, v) -> SpringSpec:
    return SpringSpec(name=name, a=a, b=b, point=point, kr=(v.secondary.anti_roll, 0.0, 0.0))


def _inertia(body) -> Vec3:
    return (body.Ixx, body.Iyy, body.Izz)


def single_bogie(v: VehicleParameters, r0: float) -> VehicleTopology:
    """The study's bogie: frame, two wheelsets (axleboxes lumped), car-body share.

    ``r0`` [m] is the nominal rolling radius (the wheelsets' centres sit at -r0).
    Axleboxes are lumped with their wheelset in translation, roll and yaw (their mass and
    inertias plus the parallel-axis terms at the primary semi-spacing): their own degree of
    freedom, pitch about the axle, is loaded by no element of this model. The primary springs
    are preloaded so that frame and car-body share rest on them at nominal length.
    """
    ws, ab, fr = v.wheelset, v.axlebox, v.frame
    a = v.semi_wheelbase
    d_p = v.primary.semi_spacing
    share = v.carbody_share_mass
    zf = -fr.cg_height
    frame = BodySpec("frame", "rigid", fr.mass, _inertia(fr), 0.0, (0.0, 0.0, zf), RIGID_DOFS)
    wheelset_mass = ws.mass + 2 * ab.mass
    wheelset_inertia = (
        ws.Ixx + 2 * (ab.Ixx + ab.mass * d_p**2),
        ws.Iyy,
        ws.Izz + 2 * (ab.Izz + ab.mass * d_p**2),
    )
    wheelsets = tuple(
        BodySpec(name, "wheelset", wheelset_mass, wheelset_inertia, 0.0, (x, 0.0, -r0),
                 WHEELSET_DOFS)
        for name, x in (("wheelset1", a), ("wheelset2", -a))
    )  # fmt: skip
    # follows the track; its pose refers to the frame's centre of mass (see BodySpec)
    carbody = BodySpec("carbody", "track", share, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, zf), (),
                       carrier="frame")  # fmt: skip
    load = (fr.mass + share) * G_STANDARD / 4.0
    # preloads at the nominal points, as before (their moment on the turned frame, the
    # gravitational roll stiffness of frame and car-body share over the primary springs,
    # 4 P (z_p - z_f) = 33 kN m/rad, is 0.7 % of its primary roll stiffness, 4.9 MN m/rad)
    springs = [
        _primary(f"primary_{w.name}_{side}", w.name, "frame", w.x, side, v, load, False)
        for w in wheelsets
        for side in SIDE_SIGN
    ]
    springs += _secondary("", "frame", "carbody", 0.0, v, 0.0, share, -v.carbody.cg_height, False)
    springs.append(_anti_roll("anti_roll_bar", "frame", "carbody", (0.0, 0.0, zf), v))
    springs += [_extra(e) for e in v.extra_elements]
    return VehicleTopology(
        name=v.name, topology="single_bogie", bodies=(frame, *wheelsets, carbody),
        springs=tuple(springs), wheelsets=("wheelset1", "wheelset2"),
        axlebox_semi_spacing=d_p, spin_inertia=ws.Iyy,
    )  # fmt: skip


def two_bogie_vehicle(v: TwoBogieVehicleParameters, r0: float) -> VehicleTopology:
    """A car body on two bogies: carbody, frame1 (leading) and frame2, wheelset1..4.

    Every body has its own trajectory frame at its longitudinal position: the car body at
    the vehicle reference, the frames at ±L (half the bogie spacing), the wheelsets at ±L ±
    a. The car body has five degrees of freedom: longitudinally it moves with its frame
    (:data:`CARBODY_DOFS`), the bogies follow it through the secondary suspension. The
    preloads act at the attachment points as they turn with the bodies (``follows``): the
    car body, its centre of mass h = 0.97 m over the secondary springs, then has the
    gravitational roll stiffness -m g h = -305 kN m/rad (8 % of the springs' and bars'),
    which its sway modes feel. The
    wheelset mass includes the axleboxes (their own degree of freedom, pitch about the axle,
    is loaded by no element). Secondary elements act between the car body (their first body)
    and a frame, primary ones between a wheelset and its frame; springs are preloaded so
    that every body rests at its nominal position on straight track.
    """
    L, a = v.semi_bogie_spacing, v.semi_wheelbase
    cb, fr, ws = v.carbody, v.frame, v.wheelset
    carbody = BodySpec("carbody", "rigid", cb.mass, _inertia(cb), 0.0, (0.0, 0.0, -cb.cg_height),
                       CARBODY_DOFS)  # fmt: skip
    frames, wheelsets, springs = [], [], []
    primary_load = (fr.mass + 0.5 * cb.mass) * G_STANDARD / 4.0
    for i, xb in ((1, L), (2, -L)):
        frame = BodySpec(f"frame{i}", "rigid", fr.mass, _inertia(fr), xb,
                         (0.0, 0.0, -fr.cg_height), RIGID_DOFS)  # fmt: skip
        frames.append(frame)
        for j, xw in ((2 * i - 1, xb + a), (2 * i, xb - a)):
            w = BodySpec(f"wheelset{j}", "wheelset", ws.mass, _inertia(ws), xw,
                         (0.0, 0.0, -r0), WHEELSET_DOFS)  # fmt: skip
            wheelsets.append(w)
            springs += [
                _primary(f"primary_{w.name}_{side}", w.name, frame.name, xw, side, v,
                         primary_load, True)
                for side in SIDE_SIGN
            ]  # fmt: skip
    for frame in frames:
        springs += _secondary(
            f"{frame.name}_", "carbody", frame.name, frame.frame_x, v,
            -cb.mass * G_STANDARD / 4.0, 0.0, 0.0, True,
        )  # fmt: skip
        springs.append(
            _anti_roll(f"{frame.name}_anti_roll_bar", "carbody", frame.name,
                       (frame.frame_x, 0.0, -cb.cg_height), v)
        )  # fmt: skip
    springs += [_extra(e) for e in v.extra_elements]
    return VehicleTopology(
        name=v.name, topology="two_bogie_vehicle", bodies=(carbody, *frames, *wheelsets),
        springs=tuple(springs), wheelsets=tuple(w.name for w in wheelsets),
        axlebox_semi_spacing=v.primary.semi_spacing, spin_inertia=ws.Iyy,
    )  # fmt: skip


TEMPLATES = {"single_bogie": single_bogie, "two_bogie_vehicle": two_bogie_vehicle}


def expand(v: AnyVehicleParameters, r0: float) -> VehicleTopology:
    """The bodies and elements of a vehicle parameter set (its ``topology``'s template)."""
    return TEMPLATES[v.topology](v, r0)
