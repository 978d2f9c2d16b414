"""Track and wheelset assembly of the wheel-rail pairs: gauge, inclination, spacing.

Turns the engineer's numbers (gauge 1435 mm measured 14 mm below the rail
top, rail inclination 1:40, back-to-back 1360 mm, nominal rolling radius
0.46 m) into the assembly vectors ``wr`` that the contact-search kernel
reads (``bogiesim.contact.fields.WR_*``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bogiesim.contact.fields import (
    NWR,
    WR_CINCL,
    WR_D,
    WR_DS,
    WR_INCL,
    WR_R0,
    WR_SHI,
    WR_SIDE,
    WR_SINCL,
    WR_SLO,
    WR_SSPLIT,
    WR_YRAIL,
    WR_ZRAIL,
)
from bogiesim.profiles import Profile, ProfileTable, load_profile


@dataclass(frozen=True)
class TrackAssembly:
    """How wheels and rails are put together (SI units).

    Attributes
    ----------
    gauge : float
        Track gauge [m], between the gauge faces at ``gauge_depth`` below the rail top.
    gauge_depth : float
        Depth of the gauge-measuring point below the rail top [m] (EN 13848: 14 mm).
    inclination : float
        Rail inclination toward the track centre as a slope (1:40 -> 0.025).
    back_to_back : float
        Distance between the wheels' flange backs [m].
    flange_back_s : float
        Wheel-profile coordinate of the flange back [m] (S1002: -70 mm).
    r0 : float
        Nominal rolling radius at the tread datum [m].
    s_split : float
        Split line on the wheel profile [m]: points with s <= s_split belong to
        the flange body (the independently rotating flange of the PKS wheel),
        the others to the tread. The default -35 mm is where the S1002 flange
        root arc (R13, section D) begins: root contacts (s ~ -26 to -33 mm,
        contact angle up to ~25 deg) load the tread body, contacts on the
        flange face (s < -37 mm, ~60-70 deg) the flange body, as points A and
        B of the paper's Fig. 1.
    strip_spacing : float
        Spacing of the coarse strip scan of the contact search [m]; minima
        closer than about twice this merge.
    """

    gauge: float = 1.435
    gauge_depth: float = 0.014
    inclination: float = 1.0 / 40.0
    back_to_back: float = 1.360
    flange_back_s: float = -0.070
    r0: float = 0.46
    s_split: float = -0.035
    strip_spacing: float = 1.0e-3

    def __post_init__(self) -> None:
        checks = {
            "gauge": 0.9 <= self.gauge <= 1.8,
            "gauge_depth": 0.0 <= self.gauge_depth <= 0.03,
            "inclination": 0.0 <= self.inclination <= 0.1,
            "back_to_back": 0.8 <= self.back_to_back <= 1.75,
            "flange_back_s": -0.1 <= self.flange_back_s <= -0.04,
            "r0": 0.2 <= self.r0 <= 0.7,
            "s_split": -0.07 <= self.s_split <= 0.0,
            "strip_spacing": 1e-5 <= self.strip_spacing <= 5e-3,
        }
        for name, ok in checks.items():
            if not ok or not math.isfinite(getattr(self, name)):
                raise ValueError(f"track assembly: {name} = {getattr(self, name)!r} out of range")


@dataclass(frozen=True)
class WheelsetContactGeometry:
    """Everything the contact search needs for one wheelset on its track.

    ``left``/``right`` are (wheel table, rail table, assembly vector wr).
    """

    wheel: Profile
    rail: Profile
    assembly: TrackAssembly
    wr_left: np.ndarray
    wr_right: np.ndarray

    def pair(self, side: str) -> tuple[ProfileTable, ProfileTable, np.ndarray]:
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        wr = self.wr_left if side == "left" else self.wr_right
        return self.wheel.table, self.rail.table, wr


def rail_mounting(points: np.ndarray, assembly: TrackAssembly) -> tuple[float, float]:
    """Lateral position and depth [m] of the rail-head origin in the track.

    The upright head (``points``: (n, 2) lateral u and depth h [m], as read
    from the profile file) is turned by the inclination toward the track
    centre; its highest point then defines the rail-top plane, and the head is
    placed so that its gauge face, the innermost point within ``gauge_depth``
    of the top (EN 13848-1: 14 mm), lies at ``gauge/2`` from the track centre.
    The file's points are used, not the contact table, which stops at the
    80 deg corner above the gauge-measuring depth (measuring there put each
    rail 0.055 mm too far in). Returns (y_origin, z_origin): distance of the
    head origin from the centreline and its depth below the rail-top plane.
    For UIC60 1:40 and 1435 mm the crown lies 753.035 mm from the centreline,
    as in CONTACT's Manchester benchmark A-2.2 (tests/validation).
    """
    eps = math.atan(assembly.inclination)
    u, h = points[:, 0], points[:, 1]
    ui = u * math.cos(eps) + h * math.sin(eps)  # turned: the field side (u > 0) rises
    hi = -u * math.sin(eps) + h * math.cos(eps)
    top = hi.min()
    depth = hi - top - assembly.gauge_depth
    gauge_side = np.flatnonzero(ui < ui[np.argmin(hi)])
    if gauge_side.size == 0 or depth[gauge_side].max() < 0.0:
        raise ValueError(
            f"rail profile does not reach the gauge-measuring depth of "
            f"{assembly.gauge_depth * 1e3:g} mm on its gauge side"
        )
    face = ui[depth <= 0.0].min()
    # the outline crosses the measuring depth between two points: interpolate the face there
    for k in gauge_side[1:]:
        if (depth[k - 1] > 0.0) != (depth[k] > 0.0):
            w = depth[k - 1] / (depth[k - 1] - depth[k])
            face = min(face, ui[k - 1] + w * (ui[k] - ui[k - 1]))
    return 0.5 * assembly.gauge - face, -top


def build_contact_geometry(
    wheel: str | Path | Profile = "S1002",
    rail: str | Path | Profile = "UIC60",
    assembly: TrackAssembly | None = None,
) -> WheelsetContactGeometry:
    """Load the profiles and assemble a symmetric wheelset on its track."""
    assembly = assembly or TrackAssembly()
    wp = wheel if isinstance(wheel, Profile) else load_profile(wheel, "wheel")
    rp = rail if isinstance(rail, Profile) else load_profile(rail, "rail")
    y_rail, z_rail = rail_mounting(rp.points, assembly)
    d = 0.5 * assembly.back_to_back - assembly.flange_back_s

    def wr(side: float) -> np.ndarray:
        v = np.zeros(NWR)
        v[WR_SIDE] = side
        v[WR_D] = d
        v[WR_R0] = assembly.r0
        v[WR_YRAIL] = y_rail
        v[WR_ZRAIL] = z_rail
        v[WR_INCL] = math.atan(assembly.inclination)
        v[WR_CINCL] = math.cos(v[WR_INCL])
        v[WR_SINCL] = math.sin(v[WR_INCL])
        v[WR_SSPLIT] = assembly.s_split
        v[WR_DS] = assembly.strip_spacing
        v[WR_SLO] = wp.table.x0
        v[WR_SHI] = wp.table.x_end
        return v

    return WheelsetContactGeometry(wp, rp, assembly, wr(-1.0), wr(1.0))
