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

Beyond the ends of the track the end state is held (and its derivatives are zero).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bogiesim.scenario import CurveSection, RunScenario, TangentSection, TransitionSection
from bogiesim.textfiles import read_text

#: distance between the rail centres for standard gauge [m] (EN 13803, cant reference)
RAIL_CENTRE_DISTANCE = 1.5
#: standard gravity [m/s^2]
G_STANDARD = 9.80665


class TrackTable(NamedTuple):
    """The track sampled on a uniform distance grid ``s_i = s0 + i*ds``, for numba kernels
    (:func:`bogiesim.track._track_kernel.track_at`)."""

    s0: float
    ds: float
    curvature: np.ndarray
    cant_angle: np.ndarray
    lat_irr: np.ndarray
    vert_irr: np.ndarray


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
        rail_centre_distance: float = RAIL_CENTRE_DISTANCE,
    ):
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
        rail_centre_distance: float = RAIL_CENTRE_DISTANCE,
    ) -> Track:
        """Track from scenario sections; ``lateral``/``vertical`` are (distance [m],
        value [m]) arrays as returned by :func:`read_irregularity`."""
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
            rail_centre_distance=rail_centre_distance,
        )

    @classmethod
    def from_scenario(cls, scenario: RunScenario) -> Track:
        """Track of a ``run`` scenario, with its irregularity files."""
        irr = scenario.irregularities
        return cls.from_sections(
            scenario.track,
            lateral=read_irregularity(irr.lateral) if irr.lateral else None,
            vertical=read_irregularity(irr.vertical) if irr.vertical else None,
            irregularity_scale=irr.scale,
        )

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

    def lateral_irregularity(self, s) -> np.ndarray:
        """Lateral displacement of the track centreline toward +y [m] (0 without a file and
        outside the file's distance range)."""
        return self._irregularity(self._lateral, s)

    def vertical_irregularity(self, s) -> np.ndarray:
        """Vertical displacement of the track toward +z (down) [m]."""
        return self._irregularity(self._vertical, s)

    def _irregularity(self, data, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if data is None:
            return np.zeros_like(s)
        return self._irr_scale * np.interp(s, data[0], data[1], left=0.0, right=0.0)

    def table(self, ds: float = 0.05, margin: float = 50.0) -> TrackTable:
        """Sample the track on a uniform grid for the numba kernel.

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
        n = int(np.ceil((self.length + 2 * margin) / ds)) + 1
        s = -margin + ds * np.arange(n)
        return TrackTable(
            float(-margin),
            float(ds),
            np.ascontiguousarray(self.curvature(s)),
            np.ascontiguousarray(self.cant_angle(s)),
            np.ascontiguousarray(self.lateral_irregularity(s)),
            np.ascontiguousarray(self.vertical_irregularity(s)),
        )
