"""Wheel and rail profiles: reading profile files and building smooth tables.

A profile file is a two-column text file (lateral, vertical, both in mm;
``#`` starts a comment; commas, semicolons or white space separate the
columns). The coordinate conventions (``profiles/README.md``):

* wheel: ``s`` from the tread datum, positive toward the field side (the
  flange at negative s); ``F`` the radius increase over the nominal rolling
  radius, positive for a larger radius (the flange tip is at F ~ +28 mm);
* rail: ``u`` from the head centreline, positive toward the field side once
  mounted; ``h`` the depth below the top of the rail, positive downward.

Both vertical coordinates therefore point *down*, as the track frame does.
A ``# kind: wheel`` or ``# kind: rail`` comment line (the shipped files have
one) declares what the file is; reading it as the other kind is an error.

The contact kernels need height, slope and curvature that are free of
discretisation noise (curvature drives Hertz). The points are fitted with a
penalised smoothing spline (scipy ``make_smoothing_spline``) whose penalty is
set from a cut-off wavelength ``smoothing_mm``: the fit passes features
longer than that wavelength and removes shorter ones, so the result does not
depend on how densely the file is sampled. The spline is then tabulated on a
uniform grid (``ProfileTable``) that the numba kernels read.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.interpolate import make_smoothing_spline

from bogiesim.profiles._profile_kernel import profile_eval
from bogiesim.resources import find_data_file
from bogiesim.textfiles import TextFileError, read_text

#: fewest points a profile file may hold
MIN_POINTS = 30
#: profiles are cut where they grow steeper than this (80 deg); no wheel
#: flange is steeper, and beyond it the lateral coordinate stops being a
#: good parameter (flange back, rail flank)
MAX_SLOPE = float(np.tan(np.radians(80.0)))


class ProfileError(ValueError):
    """A profile file that cannot be used; the message names the file and line."""


class ProfileTable(NamedTuple):
    """Uniform-grid table of a smoothed profile, all in metres (numba-friendly).

    ``f[i]`` is the profile at ``x0 + i*dx`` (F for a wheel, h for a rail),
    ``df`` its slope and ``ddf`` its second derivative [1/m].
    """

    x0: float
    dx: float
    f: np.ndarray
    df: np.ndarray
    ddf: np.ndarray

    @property
    def x(self) -> np.ndarray:
        return self.x0 + self.dx * np.arange(self.f.size)

    @property
    def x_end(self) -> float:
        return self.x0 + self.dx * (self.f.size - 1)

    def __call__(self, x):
        """Evaluate (f, f', f'') at ``x`` [m] (scalar or array) with the kernel's interpolation."""
        xs = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.array([profile_eval(self.x0, self.dx, self.f, self.df, self.ddf, v) for v in xs])
        if np.ndim(x) == 0:
            return tuple(out[0])
        return out[:, 0], out[:, 1], out[:, 2]

    def curvature(self, x) -> np.ndarray:
        """Signed curvature [1/m] of the surface z = f(x): f''/(1 + f'^2)^1.5."""
        _, d1, d2 = self(np.atleast_1d(x))
        return d2 / (1.0 + d1**2) ** 1.5


class Profile(NamedTuple):
    """A profile read from a file: raw points [m] and its smooth table."""

    name: str
    kind: str  # "wheel" or "rail"
    path: Path
    points: np.ndarray  # (n, 2) lateral, vertical [m] as read (after orientation checks)
    table: ProfileTable


_SPLIT = re.compile(r"[\s,;]+")


KINDS = ("wheel", "rail")


def read_profile_points(path: str | Path, kind: str, *, role: str | None = None) -> np.ndarray:
    """Read and check a two-column profile file; returns (n, 2) points in mm.

    Raises ProfileError naming the file, the line and what is wrong: a file
    that is not UTF-8 text, a ``# kind:`` line that declares the other kind
    (``role``, the key or option that names the file, e.g. ``profiles.wheel``,
    goes into that message), a cell that is not a number, NaN or infinity, a
    line without two columns, fewer than ``MIN_POINTS`` points, a lateral
    coordinate that is not strictly monotonic, or a profile upside down or
    mirrored for its ``kind``. A file whose lateral coordinate decreases
    throughout is accepted and reversed. A file without a ``# kind:`` line is
    taken to be of the kind asked for.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be 'wheel' or 'rail', got {kind!r}")
    path = Path(path)
    text = _read(path)
    _check_declared_kind(path, text, kind, role)
    rows: list[tuple[float, float]] = []
    lines: list[int] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c for c in _SPLIT.split(line) if c]
        if len(cells) != 2:
            raise ProfileError(
                f"{path}:{lineno}: expected two columns (lateral, vertical in mm), "
                f"found {len(cells)}: {raw.strip()!r}"
            )
        try:
            y, z = float(cells[0]), float(cells[1])
        except ValueError:
            bad = next(c for c in cells if not _is_number(c))
            raise ProfileError(f"{path}:{lineno}: {bad!r} is not a number") from None
        if not (np.isfinite(y) and np.isfinite(z)):
            raise ProfileError(f"{path}:{lineno}: non-finite value ({raw.strip()!r})")
        rows.append((y, z))
        lines.append(lineno)
    if len(rows) < MIN_POINTS:
        raise ProfileError(
            f"{path}: only {len(rows)} points; a profile needs at least {MIN_POINTS} "
            "(lateral spacing of 1 mm or finer is usual)"
        )
    pts = np.array(rows)
    d = np.diff(pts[:, 0])
    if np.all(d < 0):
        pts, lines, d = pts[::-1], lines[::-1], -d[::-1]
    if not np.all(d > 0):
        k = int(np.argmax(d <= 0)) if d[0] > 0 else int(np.argmax(d >= 0))
        raise ProfileError(
            f"{path}:{lines[k + 1]}: lateral coordinate not strictly monotonic "
            f"({pts[k, 0]:g} then {pts[k + 1, 0]:g} mm); trim any flange back or "
            "undercut that folds over"
        )
    _check_orientation(path, kind, pts)
    return pts


def _read(path: Path) -> str:
    try:
        return read_text(path)
    except TextFileError as exc:
        raise ProfileError(str(exc)) from None


def _check_declared_kind(path: Path, text: str, kind: str, role: str | None) -> None:
    """The file's ``# kind: wheel|rail`` line, if it has one, must be ``kind``."""
    found = _find_directive(text, "kind")
    if found is None:
        return
    declared, lineno = found
    if declared not in KINDS:
        raise ProfileError(f"{path}:{lineno}: '# kind: {declared}' is neither wheel nor rail")
    if declared != kind:
        needs = f"{role} needs" if role else "this needs"
        raise ProfileError(
            f"{path}: is a {declared} profile (# kind: {declared}), but {needs} a {kind} profile"
        )


def _find_directive(text: str, key: str) -> tuple[str, int] | None:
    """(value, line) of the first ``# key: value`` comment line of a profile file."""
    pattern = re.compile(rf"^\s*#\s*{key}\s*:\s*(\S+)")
    for lineno, line in enumerate(text.splitlines(), start=1):
        m = pattern.match(line)
        if m:
            return m.group(1), lineno
    return None


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _check_orientation(path: Path, kind: str, pts: np.ndarray) -> None:
    y, z = pts[:, 0], pts[:, 1]
    if kind == "wheel":
        if not (y[0] <= 0.0 <= y[-1]):
            raise ProfileError(
                f"{path}: the tread datum s = 0 is outside the profile ({y[0]:g} to {y[-1]:g} mm);"
                " wheel lateral coordinates are measured from the tread datum"
            )
        z0 = float(np.interp(0.0, y, z))
        hi, lo = z.max() - z0, z0 - z.min()
        # a flangeless wheel (a cone) rises steadily toward its flange-side end: the
        # excursion test below is for flanged profiles, where the flange is the largest
        if lo > hi and int(np.argmax(z)) != 0:
            raise ProfileError(
                f"{path}: vertical axis looks inverted: the flange must be a radius increase "
                f"(positive F), but the largest excursion is {-lo:g} mm"
            )
        if y[np.argmax(z)] > 0.0:
            raise ProfileError(
                f"{path}: wrong orientation: the flange (largest F, at s = {y[np.argmax(z)]:g} mm) "
                "must be at negative s (toward the track centre); mirror the lateral axis"
            )
    else:
        mid = np.argmin(np.abs(y - 0.5 * (y[0] + y[-1])))
        if z[mid] > min(z[0], z[-1]):
            raise ProfileError(
                f"{path}: vertical axis looks inverted: rail depth h must grow downward away "
                "from the crown (the crown is the smallest h)"
            )


def smooth_table(
    points_mm: np.ndarray,
    *,
    smoothing_mm: float = 0.5,
    dx_mm: float = 0.05,
    keep: tuple[float, float] | None = None,
) -> ProfileTable:
    """Fit a smoothing spline to profile points and tabulate f, f', f'' [SI].

    Parameters
    ----------
    points_mm : (n, 2) array
        Lateral and vertical coordinates [mm], lateral strictly increasing.
    smoothing_mm : float
        Cut-off wavelength [mm] of the penalised spline: with sample spacing
        ``h`` the penalty is ``lam = 1 / (h (2 pi / smoothing_mm)^4)``, the
        value at which the spline's transfer function ``1/(1 + lam h w^4)``
        falls to 1/2. The default 0.5 mm suits noise-free (generated)
        profiles: S1002 is reproduced within 2 um, where the flange flank
        meets the R13 root arc. A measured profile with a few um of noise
        needs several mm (its curvature noise scales with
        ``noise * (2 pi / smoothing)^2``); set it with a
        ``# smoothing_mm: 5`` line in the file or the argument.
    dx_mm : float
        Spacing of the table [mm].
    keep : (lo, hi), optional
        Lateral range [mm] to tabulate (default: the whole fitted range).
    """
    x, z = points_mm[:, 0], points_mm[:, 1]
    h = float(np.mean(np.diff(x)))
    lam = 1.0 / (h * (2.0 * np.pi / smoothing_mm) ** 4)
    spl = make_smoothing_spline(x, z, lam=lam)
    lo, hi = keep if keep is not None else (x[0], x[-1])
    n = int(np.floor((hi - lo) / dx_mm)) + 1
    xs = lo + dx_mm * np.arange(n)
    return ProfileTable(
        x0=lo * 1e-3,
        dx=dx_mm * 1e-3,
        f=np.ascontiguousarray(spl(xs) * 1e-3),
        df=np.ascontiguousarray(spl.derivative(1)(xs)),
        ddf=np.ascontiguousarray(spl.derivative(2)(xs) * 1e3),
    )


def _directive(path: Path, key: str, default: float) -> float:
    """Number of a ``# key: value`` comment line in a profile file, else ``default``."""
    found = _find_directive(_read(path), key)
    if found is None:
        return default
    value, lineno = found
    try:
        return float(value)
    except ValueError:
        raise ProfileError(f"{path}:{lineno}: {key} must be a number") from None


def _usable_range(kind: str, pts: np.ndarray) -> tuple[float, float]:
    """Lateral range [mm] where the profile is no steeper than MAX_SLOPE.

    Wheel: from the flange tip toward the flange back the profile turns
    vertical; the table stops where it passes 80 deg (the flange back never
    touches the running rail). Rail: both head corners are cut at 80 deg.
    """
    x, z = pts[:, 0], pts[:, 1]
    slope = np.gradient(z, x)
    steep = np.abs(slope) > MAX_SLOPE
    if kind == "wheel":
        tip = int(np.argmax(z))
        back = np.nonzero(steep[:tip])[0]
        lo = x[back[-1] + 1] if back.size else x[0]
        return float(lo), float(x[-1])
    centre = int(np.argmin(z))
    left = np.nonzero(steep[:centre])[0]
    right = np.nonzero(steep[centre:])[0]
    lo = x[left[-1] + 1] if left.size else x[0]
    hi = x[centre + right[0] - 1] if right.size else x[-1]
    return float(lo), float(hi)


def load_profile(
    name_or_path: str | Path,
    kind: str,
    *,
    smoothing_mm: float | None = None,
    dx_mm: float = 0.05,
    role: str | None = None,
) -> Profile:
    """Load a wheel or rail profile by shipped name (``"S1002"``, ``"UIC60"``) or path.

    ``smoothing_mm`` (see :func:`smooth_table`) defaults to the file's
    ``# smoothing_mm:`` directive, else 0.5 mm; ``role`` names the key or
    option the file came from in errors (:func:`read_profile_points`).
    Returns a :class:`Profile` with the checked points [m] and the smooth table.
    """
    path = find_data_file(name_or_path, "profiles", suffixes=(".txt", ".dat", ".csv"))
    pts = read_profile_points(path, kind, role=role)
    if smoothing_mm is None:
        smoothing_mm = _directive(path, "smoothing_mm", 0.5)
    if not smoothing_mm > 0.0:
        raise ProfileError(f"{path}: smoothing_mm must be positive, got {smoothing_mm}")
    lo, hi = _usable_range(kind, pts)
    inner = pts[(pts[:, 0] >= lo - 3.0) & (pts[:, 0] <= hi + 3.0)]  # margin for the spline ends
    table = smooth_table(inner, smoothing_mm=smoothing_mm, dx_mm=dx_mm, keep=(lo, hi))
    return Profile(name=path.stem, kind=kind, path=path, points=pts * 1e-3, table=table)


def flange_face_angle(wheel: ProfileTable, s_split: float) -> float:
    """Steepest flange angle [rad] of a wheel's flange face, for Nadal's limit.

    atan |dF/ds| between the flange tip (largest radius increase) and the
    flange/tread split ``s_split`` [m]. The back of the flange, steeper still,
    is excluded: a running rail cannot touch it. S1002: 70 deg, the straight
    flank of section E (the whole table's steepest slope, 78 deg, is on the back).

    A flangeless wheel (a cone: the radius increase is largest at the flange-side end of
    the table, there is no flange tip) has no flange face, and Nadal's flange-climbing
    limit does not apply to it: the fallback is NaN, which makes every Nadal limit and
    margin of a run with that wheel NaN ("not applicable") rather than a number.
    """
    s = wheel.x
    itip = int(np.argmax(np.where(np.isfinite(wheel.f), wheel.f, -np.inf)))
    if itip == 0:
        return float("nan")
    tip = s[itip]
    face = (s > tip) & (s <= s_split) & np.isfinite(wheel.df)
    if not np.any(face):
        raise ValueError(
            f"no flange face between the flange tip (s = {tip * 1e3:g} mm) and s_split = "
            f"{s_split * 1e3:g} mm: is the wheel profile one with its flange at s < s_split?"
        )
    return float(np.arctan(np.abs(wheel.df[face]).max()))
