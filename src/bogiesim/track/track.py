"""Track geometry along the distance s: curvature, cant and irregularities.

A track is a sequence of tangents, clothoid transitions and circular curves
(:mod:`bogiesim.scenario` sections). In a transition the curvature and the cant change
linearly with distance (a clothoid with a linear cant run-out) from the end state of the
previous section to the start state of the next one, so both are continuous along the track.

Signs (track frame of ``docs/architecture.md``: x forward, y right, z down):

- curvature κ [1/m] is **positive for a curve to the right** (the centre of the curve lies
  toward +y);
- cant h [m] is the rail height difference, **positive when the left rail is higher** (the
  outer rail of a right curve); the cant angle of the track plane is φ = arcsin(h / e) with
  e the distance between the rail centres (1.5 m for standard gauge, EN 13803), positive φ
  being a positive roll about x (the right side goes down);
- the lateral irregularity is a displacement of the track centreline toward +y, the vertical
  one toward +z (down), both [m].

The irregularities are interpolated between their samples (:data:`INTERPOLATIONS`):
``linear`` (the default) or ``cubic``, the natural cubic spline through the same samples
(de Boor, "A Practical Guide to Splines", Springer 1978, ch. IV): C², so that the slope,
which enters the contact velocities as V dz/ds, has no jumps at the samples
(docs/dynamics.md, "Track irregularities from a spectrum").

Beyond the ends of the track the end state is held (and its derivatives are zero).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bogiesim.scenario import CurveSection, RunScenario, TangentSection, TransitionSection
from bogiesim.textfiles import read_text
from bogiesim.track.irregularity import track_irregularities

#: distance between the rail centres for standard gauge [m] (EN 13803, cant reference)
RAIL_CENTRE_DISTANCE = 1.5
#: standard gravity [m/s^2]
G_STANDARD = 9.80665
#: a spectrum's realisation extends this far beyond both ends of the track [m]
SPECTRUM_MARGIN = 50.0
#: interpolations of the irregularities between their samples (``irregularities.interpolation``)
INTERPOLATIONS = ("linear", "cubic")


class TrackTable(NamedTuple):
    """The track sampled on a uniform distance grid ``s_i = s0 + i*ds``, for numba kernels
    (:func:`bogiesim.track._track_kernel.track_at`)."""

    s0: float
    ds: float
    curvature: np.ndarray
    cant_angle: np.ndarray
    lat_irr: np.ndarray
    vert_irr: np.ndarray
    heading: np.ndarray  # [rad] ∫κ ds from s0 (exact for κ linear between grid points)
    offset: np.ndarray  # [m] ∫θ ds from s0, the centreline's lateral offset (small angles)
    lat_slope: np.ndarray  # [-] d(lat_irr)/ds at the grid points (read if irr_cubic)
    vert_slope: np.ndarray  # [-] d(vert_irr)/ds at the grid points (read if irr_cubic)
    irr_cubic: float  # 1.0: irregularities cubic Hermite on values and slopes; 0.0: linear


def centreline_integrals(curvature: np.ndarray, ds: float) -> tuple[np.ndarray, np.ndarray]:
    """Heading θ_i [rad] and lateral offset Y_i [m] at the grid points of a curvature table
    ``curvature`` [1/m] with spacing ``ds`` [m], from θ_0 = Y_0 = 0: the exact integrals of
    the curvature interpolated linearly between grid points, θ' = κ, Y' = θ (the small-angle
    centreline; :func:`bogiesim.track._track_kernel.heading_at` evaluates them between
    grid points)."""
    k = np.asarray(curvature, dtype=float)
    dth = 0.5 * ds * (k[:-1] + k[1:])
    heading = np.concatenate(([0.0], np.cumsum(dth)))
    dy = heading[:-1] * ds + ds * ds * (2.0 * k[:-1] + k[1:]) / 6.0
    offset = np.concatenate(([0.0], np.cumsum(dy)))
    return heading, offset


def read_irregularity(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read an irregularity file: distance [m] and value [m].

    The file has two columns, comma- or whitespace-separated, with a header that names the
    units: ``distance_m`` and a value column ending in ``_m`` or ``_mm`` (``lateral_mm``).
    Lines starting with ``#`` are comments. The distance must increase strictly.

    Raises
    ------
    ValueError
        Naming the file, the line and what is wrong.
    """
    path = Path(path)
    rows: list[tuple[int, list[str]]] = []
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = next(csv.reader([line])) if "," in line else line.split()
        rows.append((lineno, [c.strip() for c in cells]))
    if not rows:
        raise ValueError(f"{path}: empty irregularity file")
    head_line, header = rows[0]
    if len(header) != 2 or header[0] != "distance_m" or not header[1].endswith(("_m", "_mm")):
        raise ValueError(
            f"{path}:{head_line}: the header must be 'distance_m' and a value column ending in"
            f" '_m' or '_mm', got {header}"
        )
    scale = 1e-3 if header[1].endswith("_mm") else 1.0
    data = []
    for lineno, cells in rows[1:]:
        if len(cells) != 2:
            raise ValueError(f"{path}:{lineno}: expected 2 columns, got {len(cells)}")
        try:
            s, v = float(cells[0]), float(cells[1])
        except ValueError:
            raise ValueError(f"{path}:{lineno}: non-numeric cell in {cells}") from None
        if not (np.isfinite(s) and np.isfinite(v)):
            raise ValueError(f"{path}:{lineno}: non-finite value in {cells}")
        if data and s <= data[-1][0]:
            raise ValueError(f"{path}:{lineno}: distance {s} does not increase")
        data.append((s, v))
    if len(data) < 2:
        raise ValueError(f"{path}: at least 2 data rows are needed, got {len(data)}")
    arr = np.asarray(data)
    return arr[:, 0], arr[:, 1] * scale


class Track:
    """Track geometry as functions of the distance s [m] along the centreline.

    Build it with :meth:`from_sections` or :meth:`from_scenario`. Every method takes a
    scalar or an array of distances and returns an array of the same shape.
    """

    def __init__(
        self,
        starts: np.ndarray,
        lengths: np.ndarray,
        kappa: np.ndarray,
        cant: np.ndarray,
        *,
        lateral: tuple[np.ndarray, np.ndarray] | None = None,
        vertical: tuple[np.ndarray, np.ndarray] | None = None,
        irregularity_scale: float = 1.0,
        irregularity_interpolation: str = "linear",
        rail_centre_distance: float = RAIL_CENTRE_DISTANCE,
    ):
        if irregularity_interpolation not in INTERPOLATIONS:
            raise ValueError(
                f"irregularity interpolation {irregularity_interpolation!r} unknown; valid: "
                f"{', '.join(INTERPOLATIONS)}"
            )
        self.irregularity_interpolation = irregularity_interpolation
        self._splines: dict[str, object] = {}
        self._starts = np.asarray(starts, dtype=float)
        self._lengths = np.asarray(lengths, dtype=float)
        self._kappa = np.asarray(kappa, dtype=float)  # (n, 2): start and end of each section
        self._cant = np.asarray(cant, dtype=float)  # (n, 2)
        self._lateral = lateral
        self._vertical = vertical
        self._irr_scale = float(irregularity_scale)
        self.rail_centre_distance = float(rail_centre_distance)
        if np.any(np.abs(self._cant) >= self.rail_centre_distance):
            raise ValueError("cant must be smaller than the rail centre distance")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_sections(
        cls,
        sections: Sequence[TangentSection | TransitionSection | CurveSection],
        *,
        lateral: tuple[np.ndarray, np.ndarray] | None = None,
        vertical: tuple[np.ndarray, np.ndarray] | None = None,
        irregularity_scale: float = 1.0,
        irregularity_interpolation: str = "linear",
        rail_centre_distance: float = RAIL_CENTRE_DISTANCE,
    ) -> Track:
        """Track from scenario sections; ``lateral``/``vertical`` are (distance [m],
        value [m]) arrays as returned by :func:`read_irregularity`, interpolated by
        ``irregularity_interpolation`` (:data:`INTERPOLATIONS`)."""
        if not sections:
            raise ValueError("sections: a track needs at least one section")
        n = len(sections)
        state = [(getattr(s, "curvature", 0.0), getattr(s, "signed_cant", 0.0)) for s in sections]
        kappa = np.zeros((n, 2))
        cant = np.zeros((n, 2))
        prev = (0.0, 0.0)  # straight, level track before the first section
        for i, sec in enumerate(sections):
            if isinstance(sec, TransitionSection):
                nxt = next(
                    (state[j] for j in range(i + 1, n)
                     if not isinstance(sections[j], TransitionSection)),
                    (0.0, 0.0),
                )  # fmt: skip
                kappa[i] = prev[0], nxt[0]
                cant[i] = prev[1], nxt[1]
            else:
                kappa[i] = state[i][0]
                cant[i] = state[i][1]
            prev = (kappa[i, 1], cant[i, 1])
        lengths = np.array([s.length for s in sections], dtype=float)
        if np.any(~(lengths > 0)):
            raise ValueError("sections: every section length must be > 0")
        starts = np.concatenate(([0.0], np.cumsum(lengths)[:-1]))
        return cls(
            starts,
            lengths,
            kappa,
            cant,
            lateral=lateral,
            vertical=vertical,
            irregularity_scale=irregularity_scale,
            irregularity_interpolation=irregularity_interpolation,
            rail_centre_distance=rail_centre_distance,
        )

    @classmethod
    def from_scenario(cls, scenario: RunScenario) -> Track:
        """Track of a ``run`` scenario, with its irregularity files or the realisation of its
        spectrum (:func:`bogiesim.track.irregularity.track_irregularities`, on a 5 cm grid
        from 50 m before the track to 50 m after it, where a vehicle's wheelsets may be)."""
        irr = scenario.irregularities
        lateral = read_irregularity(irr.lateral) if irr.lateral else None
        vertical = read_irregularity(irr.vertical) if irr.vertical else None
        if irr.spectrum is not None:
            length = sum(s.length for s in scenario.track)
            drawn = track_irregularities(
                irr.spectrum, irr.seed, (irr.wavelength_min, irr.wavelength_max),
                -SPECTRUM_MARGIN, length + SPECTRUM_MARGIN,
            )  # fmt: skip
            lateral, vertical = drawn["lateral"], drawn["vertical"]
        return cls.from_sections(
            scenario.track, lateral=lateral, vertical=vertical, irregularity_scale=irr.scale,
            irregularity_interpolation=irr.interpolation,
        )  # fmt: skip

    # ------------------------------------------------------------------ geometry
    @property
    def length(self) -> float:
        """Total length [m]."""
        return float(self._starts[-1] + self._lengths[-1])

    @property
    def section_starts(self) -> np.ndarray:
        """Distance [m] at which each section starts."""
        return self._starts.copy()

    def _locate(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Section index, fraction through it (clipped to [0, 1]) and an inside mask."""
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(self._starts, s, side="right") - 1, 0, len(self._starts) - 1)
        u = (s - self._starts[i]) / self._lengths[i]
        inside = (s >= 0.0) & (s <= self.length)
        return i, np.clip(u, 0.0, 1.0), inside

    def _linear(self, table: np.ndarray, s) -> np.ndarray:
        i, u, _ = self._locate(s)
        return table[i, 0] + u * (table[i, 1] - table[i, 0])

    def _slope(self, table: np.ndarray, s) -> np.ndarray:
        i, _, inside = self._locate(s)
        return np.where(inside, (table[i, 1] - table[i, 0]) / self._lengths[i], 0.0)

    def curvature(self, s) -> np.ndarray:
        """Curvature κ [1/m], positive for a curve to the right."""
        return self._linear(self._kappa, s)

    def curvature_derivative(self, s) -> np.ndarray:
        """dκ/ds [1/m^2]: constant in a clothoid, zero elsewhere."""
        return self._slope(self._kappa, s)

    def cant(self, s) -> np.ndarray:
        """Cant h [m]: rail height difference, positive when the left rail is higher."""
        return self._linear(self._cant, s)

    def cant_angle(self, s) -> np.ndarray:
        """Cant angle φ = arcsin(h / e) [rad] of the track plane (positive roll about x)."""
        return np.arcsin(self.cant(s) / self.rail_centre_distance)

    def cant_angle_derivative(self, s) -> np.ndarray:
        """dφ/ds [rad/m] = (dh/ds) / sqrt(e² − h²)."""
        e = self.rail_centre_distance
        return self._slope(self._cant, s) / np.sqrt(e * e - self.cant(s) ** 2)

    def uncompensated_acceleration(self, s, speed: float) -> np.ndarray:
        """Uncompensated lateral acceleration in the track plane [m/s²] at ``speed`` [m/s].

        a = v² κ cos φ − g sin φ: the part of the centripetal acceleration that the cant does
        not supply, toward +y when positive (the curve centre of a right curve with cant
        deficiency). The rails must supply the lateral force m·a toward +y.
        """
        phi = self.cant_angle(s)
        return speed**2 * self.curvature(s) * np.cos(phi) - G_STANDARD * np.sin(phi)

    @property
    def irregularity_scale(self) -> float:
        """The factor on both irregularities [-]."""
        return self._irr_scale

    def irregularity_data(self, direction: str) -> tuple[np.ndarray, np.ndarray] | None:
        """The irregularity as given (distance [m], value [m], before the scale), of
        ``direction`` lateral | vertical, or None."""
        return self._lateral if direction == "lateral" else self._vertical

    def lateral_irregularity(self, s, derivative: int = 0) -> np.ndarray:
        """Lateral displacement of the track centreline toward +y [m] (0 without a file and
        outside the file's distance range), or its ``derivative``-th derivative d/ds (1:
        the slope [-]; linear: that of the sample interval holding s)."""
        return self._irregularity("lateral", s, derivative)

    def vertical_irregularity(self, s, derivative: int = 0) -> np.ndarray:
        """Vertical displacement of the track toward +z (down) [m], or its derivative
        (as :meth:`lateral_irregularity`)."""
        return self._irregularity("vertical", s, derivative)

    def _irregularity(self, direction: str, s, derivative: int = 0) -> np.ndarray:
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        s = np.asarray(s, dtype=float)
        data = self.irregularity_data(direction)
        if data is None:
            return np.zeros_like(s)
        inside = (s >= data[0][0]) & (s <= data[0][-1])
        if self.irregularity_interpolation == "cubic":
            value = self._spline(direction, data)(s, derivative)
        elif derivative == 0:
            value = np.interp(s, data[0], data[1])
        else:  # the slope of the interval holding s (the last one at its right end)
            i = np.clip(np.searchsorted(data[0], s, side="right") - 1, 0, data[0].size - 2)
            value = np.diff(data[1])[i] / np.diff(data[0])[i] if derivative == 1 else 0.0 * s
        return self._irr_scale * np.where(inside, value, 0.0)

    def _spline(self, direction: str, data):
        """The natural cubic spline through the samples of ``direction`` (built once)."""
        if direction not in self._splines:
            from scipy.interpolate import CubicSpline

            self._splines[direction] = CubicSpline(data[0], data[1], bc_type="natural")
        return self._splines[direction]

    def _sample_grid_start(self, start: float, ds: float) -> float:
        """The grid point at or before ``start`` [m] of a grid of spacing ``ds`` through the
        irregularity samples (the lateral ones, else the vertical) if they are uniform with a
        spacing of a whole number of ``ds`` (a spectrum's realisation at ``ds``, a file
        measured at 0.25 m); else ``start``. On such a grid every table cell lies within one
        sample interval, where the spline is one cubic, which the kernel's Hermite
        interpolant of its values and slopes then reproduces exactly."""
        for data in (self._lateral, self._vertical):
            if data is not None and data[0].size > 1:
                spacing = np.diff(data[0])
                ratio = float(spacing[0]) / ds
                whole = round(ratio)
                uniform = np.allclose(spacing, spacing[0], rtol=1e-9, atol=0.0)
                if uniform and whole >= 1 and abs(ratio - whole) <= 1e-9 * whole:
                    first = float(data[0][0])
                    return first + ds * math.floor((start - first) / ds + 1e-9)
                return start
        return start

    def table(self, ds: float = 0.05, margin: float = 50.0) -> TrackTable:
        """Sample the track on a uniform grid for the numba kernel.

        The irregularities are sampled with their slopes. With ``cubic`` the grid starts at
        the samples' grid point at or before ``-margin`` when the samples are uniform with
        spacing ``ds`` or a whole multiple of it (a spectrum's realisation; a file measured
        at 0.25 m), so that the kernel's cubic Hermite interpolant on values and slopes is
        the spline itself (C²); on samples of another spacing it is a C¹ interpolant of the
        spline's values and slopes at the grid points (error O(ds⁴) in the spline's smooth
        parts). With ``linear`` the grid starts at ``-margin``. Both resample the
        irregularity at ``ds``: detail of samples finer than ``ds`` is not kept.

        Parameters
        ----------
        ds : float
            Grid spacing [m]. Linear interpolation of the table is exact for the piecewise
            linear curvature and cant wherever the section ends fall on grid points; between,
            the error is at most the change of the quantity over one ``ds``.
        margin : float
            Extra length [m] sampled before the start and after the end (the wheelsets lead
            and trail the bogie centre).
        """
        if not ds > 0:
            raise ValueError(f"ds must be > 0, got {ds!r}")
        if not margin >= 0:
            raise ValueError(f"margin must be >= 0, got {margin!r}")
        start = -margin
        if self.irregularity_interpolation == "cubic":
            start = self._sample_grid_start(start, ds)
        n = int(np.ceil((self.length + margin - start) / ds)) + 1
        s = start + ds * np.arange(n)
        kappa = np.ascontiguousarray(self.curvature(s))
        heading, offset = centreline_integrals(kappa, ds)
        return TrackTable(
            float(start),
            float(ds),
            kappa,
            np.ascontiguousarray(self.cant_angle(s)),
            np.ascontiguousarray(self.lateral_irregularity(s)),
            np.ascontiguousarray(self.vertical_irregularity(s)),
            heading,
            offset,
            np.ascontiguousarray(self.lateral_irregularity(s, derivative=1)),
            np.ascontiguousarray(self.vertical_irregularity(s, derivative=1)),
            1.0 if self.irregularity_interpolation == "cubic" else 0.0,
        )
