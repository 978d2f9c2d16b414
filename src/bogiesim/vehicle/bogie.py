"""Wheel designs, spin bodies, the state layout and the axleboxes (docs/dynamics.md).

**State layout**: the free degrees of freedom of every body in body order (names and dofs
from :mod:`bogiesim.vehicle.topology`), then their rates, then the spin rates of every
wheelset's spin bodies (wheelset 1 first). For the study's single bogie that is the layout
before issue 11: ``frame: x y z roll pitch yaw`` (0-5), ``wheelset1``, ``wheelset2``:
``x y z roll yaw`` (6-15), 16 rates, the spins. :meth:`StateLayout.names` names every entry
(``frame.y``, ``d.wheelset1.yaw`` for a rate, ``spin.wheelset2.axle``).

**Axleboxes** are lumped with their wheelset (the single bogie adds their mass and inertias
to the wheelset's; the full vehicle's wheelset mass includes them): their only own degree of
freedom, pitch about the axle, is loaded by no element here. Their degrees of freedom in the
result file are derived kinematically from the wheelset (:meth:`StateLayout.axlebox_dofs`):
axleboxes 2i-1, 2i are the left, right boxes of wheelset i.

**Wheel designs** (issue 5), two orthogonal choices:

- ``wheelset``: ``solid`` (one spin body, the axle, with the wheelset's spin inertia) or
  ``independent`` (each wheel spins on its own bearing: half the spin inertia each);
- ``flange``: ``fixed`` (the flange is part of the wheel, TKS) or ``free`` (PKS: the flange
  ring is a coaxial body with its own spin rate and inertia, taken out of its wheel's, and a
  bearing friction torque to the body it rides on).

Contact points in the flange region of the profile act on the flange body, those in the tread
region on the tread body (:func:`spin_map`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bogiesim.vehicle.fields import DOFS

WHEELSET_DESIGNS = ("solid", "independent")
FLANGE_DESIGNS = ("fixed", "free")
SIDES = ("left", "right")
REGIONS = ("tread", "flange")
BODY_DOFS = DOFS  # the result file's dof names: x, y, z, roll, pitch, yaw


@dataclass(frozen=True)
class WheelDesign:
    """Wheelset ``solid`` | ``independent`` and flange ``fixed`` (TKS) | ``free`` (PKS)."""

    wheelset: str = "solid"
    flange: str = "fixed"

    def __post_init__(self) -> None:
        if self.wheelset not in WHEELSET_DESIGNS:
            raise ValueError(
                f"wheelset design {self.wheelset!r} unknown; valid: {', '.join(WHEELSET_DESIGNS)}"
            )
        if self.flange not in FLANGE_DESIGNS:
            raise ValueError(
                f"flange design {self.flange!r} unknown; valid: {', '.join(FLANGE_DESIGNS)}"
            )

    @property
    def label(self) -> str:
        """Short name: ``solid/TKS``, ``independent/PKS``..."""
        return f"{self.wheelset}/{'TKS' if self.flange == 'fixed' else 'PKS'}"


def spin_parts(design: WheelDesign) -> tuple[str, ...]:
    """Names of the spin bodies of one wheelset (``/spin/<wheelset>/<part>`` in the file)."""
    treads = ("axle",) if design.wheelset == "solid" else ("left_tread", "right_tread")
    flanges = ("left_flange", "right_flange") if design.flange == "free" else ()
    return treads + flanges


def spin_map(design: WheelDesign) -> np.ndarray:
    """Spin part of each (side 0 left / 1 right, region 0 tread / 1 flange) of one wheelset:
    int64 ``[2, 2]``, indices into :func:`spin_parts`."""
    parts = spin_parts(design)
    out = np.zeros((2, 2), dtype=np.int64)
    for side, name in enumerate(SIDES):
        tread = "axle" if design.wheelset == "solid" else f"{name}_tread"
        flange = f"{name}_flange" if design.flange == "free" else tread
        out[side, 0] = parts.index(tread)
        out[side, 1] = parts.index(flange)
    return out


def ring_table(design: WheelDesign) -> np.ndarray:
    """Free flange rings of one wheelset as rows (ring part, part it rides on, side)."""
    rows = []
    if design.flange == "free":
        smap = spin_map(design)
        rows = [(smap[side, 1], smap[side, 0], side) for side in range(2)]
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


def spin_inertias(design: WheelDesign, wheelset_spin: float, ring: float) -> np.ndarray:
    """Spin inertia [kg m^2] of each spin body of one wheelset, in the order of
    :func:`spin_parts`.

    ``wheelset_spin`` is the whole wheelset's (paper Table 2: 140 kg m^2): a solid axle
    carries all of it, an independent wheel half. A free ring takes ``ring`` out of the wheel
    it belongs to, so the total stays the same.
    """
    parts = spin_parts(design)
    out = []
    for name in parts:
        if name == "axle":
            inertia = wheelset_spin - (2 * ring if design.flange == "free" else 0.0)
        elif name.endswith("_tread"):
            inertia = 0.5 * wheelset_spin - (ring if design.flange == "free" else 0.0)
        else:
            inertia = ring
        if inertia <= 0.0:
            raise ValueError(
                f"spin inertia of {name} would be {inertia:g} kg m^2: the flange ring inertia "
                f"({ring:g} kg m^2) must be smaller than its wheel's"
            )
        out.append(inertia)
    return np.array(out, dtype=np.float64)


def wheelset_name(iw: int) -> str:
    """``wheelset1`` (leading), ``wheelset2``, ..."""
    return f"wheelset{iw + 1}"


@dataclass(frozen=True)
class StateLayout:
    """Where each degree of freedom lives in the state vector.

    ``bodies``: (name, free dofs) of every body in state order (bodies without a free dof
    may be listed: they take no entry); ``wheelsets``: the names of the wheelsets, leading
    first, whose spin bodies (:func:`spin_parts` of ``design``) follow the rates.
    """

    design: WheelDesign
    bodies: tuple[tuple[str, tuple[str, ...]], ...]
    wheelsets: tuple[str, ...]

    @property
    def parts(self) -> tuple[str, ...]:
        return spin_parts(self.design)

    @property
    def nq(self) -> int:
        """Number of positions (and of rates)."""
        return sum(len(dofs) for _, dofs in self.bodies)

    @property
    def spin0(self) -> int:
        """Index of the first spin rate."""
        return 2 * self.nq

    @property
    def size(self) -> int:
        """Length of the state vector: positions, rates, spin rates."""
        return self.spin0 + len(self.wheelsets) * len(self.parts)

    @property
    def body_names(self) -> tuple[str, ...]:
        """The bodies with degrees of freedom, in state order."""
        return tuple(name for name, dofs in self.bodies if dofs)

    def dofs(self, body: str) -> tuple[str, ...]:
        """The free degrees of freedom of a body."""
        for name, dofs in self.bodies:
            if name == body:
                return dofs
        raise ValueError(f"body {body!r} unknown; valid: {', '.join(self.body_names)}")

    def position(self, body: str, dof: str) -> int:
        """Index of a position of a body (``frame``, ``wheelset1``...); its rate is + nq."""
        i = 0
        for name, dofs in self.bodies:
            if name == body:
                if dof not in dofs:
                    raise ValueError(
                        f"{body} dof {dof!r} unknown; valid: {', '.join(dofs) or 'none'}"
                    )
                return i + dofs.index(dof)
            i += len(dofs)
        raise ValueError(f"body {body!r} unknown; valid: {', '.join(self.body_names)}")

    def velocity(self, body: str, dof: str) -> int:
        return self.nq + self.position(body, dof)

    def spin(self, iw: int, part: str) -> int:
        """Index of the spin rate of ``part`` of wheelset ``iw`` (0 the leading one)."""
        if part not in self.parts:
            raise ValueError(f"spin part {part!r} unknown; valid: {', '.join(self.parts)}")
        if not 0 <= iw < len(self.wheelsets):
            raise ValueError(f"wheelset index {iw} out of range 0..{len(self.wheelsets) - 1}")
        return self.spin0 + iw * len(self.parts) + self.parts.index(part)

    def names(self) -> list[str]:
        """A name for every entry of the state vector (``frame.y``, ``d.wheelset1.yaw``...)."""
        pos = [f"{name}.{d}" for name, dofs in self.bodies for d in dofs]
        spins = [f"spin.{w}.{p}" for w in self.wheelsets for p in self.parts]
        return pos + [f"d.{n}" for n in pos] + spins

    def body_dofs(self, y: np.ndarray) -> dict[str, dict[str, float]]:
        """Every body with degrees of freedom: all six of the result file's layout, those
        that are not free 0 (a wheelset's pitch is its spin)."""
        out = {}
        i = 0
        for name, dofs in self.bodies:
            if not dofs:
                continue
            vals = dict.fromkeys(BODY_DOFS, 0.0)
            for d in dofs:
                vals[d] = float(y[i])
                i += 1
            out[name] = vals
        return out

    def axlebox_dofs(self, y: np.ndarray, semi_spacing: float) -> dict[str, dict[str, float]]:
        """Axlebox dofs derived from their wheelset (lumped, not spinning) [m, rad].

        The box centre is on the axle at the lateral semi-spacing ``semi_spacing`` [m]; with
        small rotations it moves by r + θ × (0, ±d, 0): x - ψ (±d), y, z + φ (±d).
        """
        bodies = self.body_dofs(y)
        out = {}
        for iw, w in enumerate(self.wheelsets):
            b = bodies[w]
            for side in range(2):
                d = semi_spacing * (-1.0 if side == 0 else 1.0)
                out[f"axlebox{2 * iw + side + 1}"] = {
                    "x": b["x"] - b["yaw"] * d,
                    "y": b["y"],
                    "z": b["z"] + b["roll"] * d,
                    "roll": b["roll"],
                    "pitch": 0.0,
                    "yaw": b["yaw"],
                }
        return out


def layout_of(design: WheelDesign, bodies: Sequence, wheelsets: Sequence[str]) -> StateLayout:
    """The state layout of bodies (objects with ``name`` and ``dofs``) and wheelsets."""
    return StateLayout(design, tuple((b.name, tuple(b.dofs)) for b in bodies), tuple(wheelsets))
