"""Trajectory frames: one frame's position and rotation in another against the exact plane
geometry of the track, and the order of the small-angle transformation's error.

Each body of the full vehicle has its own frame that follows the track centreline at its
distance, turned by the heading and rolled by the cant
(``bogiesim.simulation._rhs_kernel.frame_offset``). For a 19 m car body in R = 250 m the
frames at the bogies are 9.5 m away: 0.18 m of chord offset and 0.038 rad of heading.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bogiesim.scenario import CurveSection, TangentSection, TransitionSection
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.track import G_STANDARD, Track

R, CANT = 250.0, 0.110
PHI = math.asin(CANT / 1.5)


def frames(track: Track, s_a: float, s_b: float, V: float = 20.0):
    table = track.table(ds=0.05, margin=30.0)
    fa, fb = np.empty(K.NT), np.empty(K.NT)
    K.frame_state(table, s_a, V, G_STANDARD, fa)
    K.frame_state(table, s_b, V, G_STANDARD, fb)
    out = np.empty(K.NR)
    K.frame_offset(fa, fb, V, out)
    return out


def circle():
    return Track.from_sections([CurveSection(length=400.0, radius=R, direction="right", cant=CANT)])


def test_circle_offset_against_the_exact_chord():
    """In a circular curve frame b, Δs ahead, has its origin at X = sin(κΔs)/κ,
    Y = (1 - cos κΔs)/κ in a's horizontal axes; a's cant tilts them: (X, Y cos φ, -Y sin φ);
    b is turned by Δθ = κ Δs about the vertical, (0, Δθ sin φ, Δθ cos φ) in a's axes.

    The transformation keeps each component to its leading order: X = Δs (1 - Δθ²/6) (error
    Δs (κΔs)⁴/120), Y = κ Δs²/2 (error Δs (κΔs)³/24), so halving Δs cuts the lateral error 16
    times and the longitudinal one 32 times; at the car body's 9.5 m lever 22 µm and 0.2 µm.
    """
    kappa = 1.0 / R
    errors = {}
    for ds in (2.375, 4.75, 9.5, 19.0):
        out = frames(circle(), 100.0, 100.0 + ds)
        u = kappa * ds
        x_exact, y_exact = math.sin(u) / kappa, (1.0 - math.cos(u)) / kappa
        e_x = ds + out[K.R_D] - x_exact
        e_y = out[K.R_D + 1] / math.cos(PHI) - y_exact
        assert out[K.R_D + 2] == pytest.approx(-out[K.R_D + 1] * math.tan(PHI), rel=1e-12)
        # the error's leading terms, to 1 % (the next terms are 1e-3 of them at 19 m)
        assert e_x == pytest.approx(-ds * u**4 / 120.0, rel=0.01)
        assert e_y == pytest.approx(ds * u**3 / 24.0, rel=0.01)
        # rotation: exact for constant curvature and cant (the heading is the integral of κ)
        np.testing.assert_allclose(
            out[K.R_OM : K.R_OM + 3], [0.0, u * math.sin(PHI), u * math.cos(PHI)], atol=1e-12
        )
        errors[ds] = (abs(e_x), abs(e_y))
    assert errors[19.0][1] / errors[9.5][1] == pytest.approx(16.0, rel=0.02)
    assert errors[19.0][0] / errors[9.5][0] == pytest.approx(32.0, rel=0.02)
    assert errors[9.5][1] < 25e-6 and errors[9.5][0] < 0.3e-6


def test_clothoid_offset_against_the_integrated_centreline():
    """Across a tangent-clothoid-curve (the cant run-out tilting the frames), the lateral
    offset is the small-angle integral of the heading relative to a's tangent,
    ∫ (θ - θ_a) ds: against ∫ sin(θ - θ_a) ds of the exact centreline (θ integrated from
    the piecewise-linear curvature) it misses only the cubic term, < Δs Δθ³/6."""
    track = Track.from_sections(
        [
            TangentSection(length=20.0),
            TransitionSection(length=50.0),
            CurveSection(length=100.0, radius=R, direction="right", cant=CANT),
        ]
    )
    s = np.linspace(-30.0, 200.0, 230001)
    kappa = track.curvature(s)
    theta = np.concatenate(([0.0], np.cumsum(0.5 * np.diff(s) * (kappa[1:] + kappa[:-1]))))
    for s_a, ds in ((10.0, 19.0), (15.0, 9.5), (60.0, 19.0), (50.0, -19.0)):
        out = frames(track, s_a, s_a + ds)
        lo, hi = sorted((s_a, s_a + ds))
        m = (s >= lo) & (s <= hi)
        th_a = np.interp(s_a, s, theta)
        rel = np.sin(theta[m] - th_a)
        exact = np.trapezoid(rel, s[m]) * (1 if ds > 0 else -1)
        dth = np.interp(s_a + ds, s, theta) - th_a
        cant_a = float(track.cant_angle(s_a))
        got = out[K.R_D + 1] / math.cos(cant_a)
        assert got == pytest.approx(exact, abs=abs(ds) * abs(dth) ** 3 / 6 + 1e-7)
        # the heading difference is the integral of the tabulated curvature: to 1e-8 rad
        # (the 5 cm table against the 1 mm quadrature here)
        assert out[K.R_OM + 2] / math.cos(cant_a) == pytest.approx(dth, abs=1e-8)
        # the cant difference rolls b about x
        assert out[K.R_OM] == pytest.approx(float(track.cant_angle(s_a + ds)) - cant_a, abs=1e-12)


def test_rates_are_the_time_derivatives():
    """The offsets' rates are their derivatives along the track times the speed (central
    difference over ±5 mm, in the clothoid where every term changes)."""
    track = Track.from_sections(
        [TangentSection(length=20.0), TransitionSection(length=50.0),
         CurveSection(length=100.0, radius=R, direction="right", cant=CANT)]
    )  # fmt: skip
    # both ends inside cells of the 5 cm table (its slopes are those of the cells)
    V, h = 20.0, 0.005
    s_a, ds = 30.02, 9.5
    now = frames(track, s_a, s_a + ds, V)
    ahead = frames(track, s_a + h, s_a + ds + h, V)
    behind = frames(track, s_a - h, s_a + ds - h, V)
    numeric = V * (ahead - behind) / (2 * h)
    # the table's curvature is linear between 5 cm grid points: the derivative of a
    # quadratic is exact in a central difference; 1e-9 for round-off
    np.testing.assert_allclose(now[K.R_DD : K.R_DD + 3], numeric[K.R_D : K.R_D + 3], atol=1e-9)
    np.testing.assert_allclose(now[K.R_OMD : K.R_OMD + 3], numeric[K.R_OM : K.R_OM + 3], atol=1e-9)
