"""The irregularities between their samples: ``irregularities.interpolation: linear | cubic``.

``cubic`` is the natural cubic spline through the samples (de Boor, "A Practical Guide to
Splines", 1978), evaluated in the track kernel as the cubic Hermite interpolant of the
table's values and slopes. Oracles: the samples themselves, scipy's CubicSpline, continuity
of the slope at the knots (where the linear interpolant's slope jumps), and the frequency
responses of the two interpolants (linear: sinc²(f ds); the cardinal cubic spline:
sinc⁴(f ds) · 3 / (2 + cos 2πf ds), Unser, Aldroubi and Eden, "Fast B-spline transforms for
continuous image representation and interpolation", IEEE TPAMI 13(3) (1991) 277-285)
against the exact realisation, which is a sum of harmonics and so known between samples.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal
from scipy.interpolate import CubicSpline

from bogiesim.scenario import ScenarioError, load_scenario, scenario_from_text
from bogiesim.track import Track
from bogiesim.track._track_kernel import track_at
from bogiesim.track.irregularity import SPECTRA, realisation, track_irregularities

#: the realisation's grid (bogiesim.track.irregularity.track_irregularities) and band
DS = 0.05
BAND = (3.0, 70.0)
SCENARIO = """
type: run
track: [{type: tangent, length_m: 60}]
irregularities: {spectrum: erri_b176_low, seed: 4, interpolation: cubic}
run: {speed_kmh: 60, duration_s: 0.05, start_distance_m: 10}
"""


def _track(interpolation: str, length: float = 60.0) -> Track:
    sc = scenario_from_text(SCENARIO.replace("interpolation: cubic", f"interpolation: "
                                             f"{interpolation}"))  # fmt: skip
    assert sc.irregularities.interpolation == interpolation
    return Track.from_scenario(sc)


def _kernel(table, s) -> np.ndarray:
    """track_at's (lat, dlat/ds, vert, dvert/ds) at each distance of ``s``."""
    return np.array([track_at(table, float(x))[4:] for x in s])


def test_linear_is_the_default():
    text = SCENARIO.replace(", interpolation: cubic", "")
    assert scenario_from_text(text).irregularities.interpolation == "linear"
    assert Track.from_scenario(scenario_from_text(text)).table().irr_cubic == 0.0


def test_cubic_passes_through_the_samples_and_is_the_spline():
    track = _track("cubic")
    table = track.table(margin=12.56)  # the bogie's (build_model): grid aligned to the samples
    s_lat, v_lat = track.irregularity_data("lateral")
    s_ver, v_ver = track.irregularity_data("vertical")
    knots = np.nonzero((s_lat > -9.0) & (s_lat < 69.0))[0]
    got = _kernel(table, s_lat[knots])
    # at a knot the Hermite form returns the sample (w = 0: its value times 1, plus terms
    # of the order of the grid's round-off, 1e-16 of the distance, times the slope)
    np.testing.assert_allclose(got[:, 0], v_lat[knots], rtol=0, atol=1e-15)
    np.testing.assert_allclose(got[:, 2], v_ver[knots], rtol=0, atol=1e-15)
    # between the knots: scipy's natural cubic spline through the same samples, value and
    # slope, to round-off (1e-12 of the irregularity's mm scale and of its slope's 1e-3)
    x = np.linspace(-9.0, 69.0, 2001)
    for col, (s, v) in ((0, (s_lat, v_lat)), (2, (s_ver, v_ver))):
        spline = CubicSpline(s, v, bc_type="natural")
        got = _kernel(table, x)
        np.testing.assert_allclose(got[:, col], spline(x), rtol=0, atol=1e-14)
        np.testing.assert_allclose(got[:, col + 1], spline(x, 1), rtol=0, atol=1e-12)
    # the Python face is the same spline
    np.testing.assert_allclose(track.lateral_irregularity(x), CubicSpline(s_lat, v_lat,
                               bc_type="natural")(x), rtol=0, atol=1e-15)  # fmt: skip


def test_the_slope_is_continuous_at_the_knots():
    # just left and right of each knot (1e-7 of a cell) in the kernel: the linear slope
    # jumps by the change of the sample differences (rms 2.5e-5 here, docs/dynamics.md);
    # a continuous slope changes over 2 eps by at most 2 eps max|s''| (measured equal)
    eps = 1e-7 * DS
    x = -5.0 + DS * np.arange(1, 1200)
    jumps = {}
    for interpolation in ("linear", "cubic"):
        table = _track(interpolation).table(margin=10.0)  # knots at x: both grids from -10 m
        left, right = _kernel(table, x - eps), _kernel(table, x + eps)
        jumps[interpolation] = np.abs(right[:, [1, 3]] - left[:, [1, 3]]).max()
    track = _track("cubic")
    s2 = max(np.abs(track.lateral_irregularity(x, 2)).max(),
             np.abs(track.vertical_irregularity(x, 2)).max())  # fmt: skip
    assert jumps["linear"] > 1e-5
    assert jumps["cubic"] <= 2 * eps * s2 * 1.01 + 1e-15  # 1 %: s'' varies within 2 eps
    h = 1e-3 * DS  # one-sided second differences of the slope on either side of each knot
    d1 = track.vertical_irregularity
    left = (d1(x - h, 1) - d1(x - 2 * h, 1)) / h
    right = (d1(x + 2 * h, 1) - d1(x + h, 1)) / h
    curvature = np.abs(d1(x, 2)).max()
    # the one-sided differences are off by 1.5 h |s'''| (~1e-4 of s'' here): 1e-2 of the
    # largest s'' says continuous; linear has no second derivative at all
    assert np.abs(right - left).max() < 1e-2 * curvature


def _welch(x: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD over Ω [m²/(rad/m)] by Welch's method (Hann, 128 m segments)."""
    f, p = signal.welch(x, fs=1 / step, window="hann", nperseg=int(128 / step),
                        noverlap=0, detrend=False)  # fmt: skip
    return f, p / (2 * math.pi)


def test_the_spectrum_in_the_band_is_that_of_the_realisation():
    """The realisation is known between its samples (a sum of harmonics): both interpolants'
    PSDs over the band (3-70 m) against its own, on a grid 4 times finer than the samples,
    follow the interpolants' frequency responses: the cubic spline's is flat to 3.4e-7 there,
    the linear one's loses 0.18 % at 3 m (sinc⁴(1/60))."""
    spec = SPECTRA["erri_b176_low"]
    length, fine = 1024.0, DS / 4
    s = DS * np.arange(int(length / DS) + 1)
    x = fine * np.arange(int(length / fine))
    seed = np.random.default_rng(11)
    state = seed.bit_generator.state
    samples = realisation(spec, "vertical", s, BAND, seed)
    seed.bit_generator.state = state  # the same harmonics, evaluated between the samples
    exact = realisation(spec, "vertical", x, BAND, seed)
    interpolated = {
        "linear": np.interp(x, s, samples),
        "cubic": CubicSpline(s, samples, bc_type="natural")(x),
    }
    f, p_exact = _welch(exact, fine)
    band = (f > 1 / BAND[1]) & (f < 1 / BAND[0])
    z = f[band] * DS
    response = {
        "linear": np.sinc(z) ** 4,
        "cubic": (np.sinc(z) ** 4 * 3 / (2 + np.cos(2 * np.pi * z))) ** 2,
    }
    #: how far the estimated ratio may lie from the response: the interpolant's images at
    #: k/ds ± f that the 4 times finer grid folds back onto the band (k = 4, 8, ...) beat
    #: with the component; measured 1.5e-4 for linear (6.9e-5 on an 8 times finer grid) and
    #: 1.6e-8 for cubic, whose images are the 4th power of the linear one's
    tolerance = {"linear": 3e-4, "cubic": 1e-7}
    for name, y in interpolated.items():
        ratio = _welch(y, fine)[1][band] / p_exact[band]
        np.testing.assert_allclose(ratio, response[name], rtol=0, atol=tolerance[name],
                                   err_msg=name)  # fmt: skip
        if name == "cubic":  # the spectrum in the band unchanged: 3e-7 measured
            assert np.abs(ratio - 1.0).max() < 1e-6
    assert np.abs(response["cubic"] - 1.0).max() < 1e-6
    assert 1.0 - response["linear"].min() > 1.5e-3
    # and against the specified PSD: the realisation's, unchanged by the cubic interpolation
    # (a 1 km realisation, K = 8 segments: the band's mean ratio within 3 sigma of its
    # chi-squared scatter, 3 sqrt(2/16)/sqrt(n); tests/track/test_irregularity.py holds the
    # realisation to S bin by bin on 16 km)
    p_cubic = _welch(interpolated["cubic"], fine)[1][band]
    ratio = p_cubic / spec.psd(2 * math.pi * f[band], "vertical")
    assert abs(ratio.mean() - 1.0) < 3 * math.sqrt(2 / 16) / math.sqrt(ratio.size)


@pytest.mark.parametrize("margin", [12.56, 31.56, 10.0])  # build_model's: bogie, vehicle
def test_a_cubic_table_takes_the_grid_of_the_samples(margin):
    # the premise of "the kernel's cubic is the spline": the table's grid is the
    # realisation's 5 cm grid from -50 m, starting at or before -margin, to the track's end
    # plus margin; a linear table keeps its grid from -margin (the results as before)
    drawn = track_irregularities("erri_b176_low", 4, BAND, -50.0, 110.0)["lateral"][0]
    track = _track("cubic")
    table = track.table(margin=margin)
    grid = table.s0 + table.ds * np.arange(table.lat_irr.size)
    assert -margin - DS < grid[0] <= -margin and grid[-1] >= track.length + margin
    offset = np.abs(grid[:, None] - drawn[None, :]).min(axis=1)
    assert offset.max() < 1e-9  # round-off of the two grids' sums
    assert _track("linear").table(margin=margin).s0 == -margin


def test_an_unknown_interpolation_is_refused(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO.replace("interpolation: cubic", "interpolation: spline"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    text = str(info.value)
    assert info.value.key == "irregularities.interpolation" and info.value.line == 4
    assert str(path) in text and "'spline'" in text and "linear" in text and "cubic" in text
    with pytest.raises(ValueError, match="interpolation 'spline' unknown; valid: linear, cubic"):
        Track.from_sections(scenario_from_text(SCENARIO).track,
                            irregularity_interpolation="spline")  # fmt: skip


@pytest.mark.parametrize("spacing", [0.25, 0.05])  # a measuring trolley's 0.25 m; the table's
def test_cubic_on_a_file_sampled_at_a_multiple_of_the_grid_is_the_spline(spacing):
    # a uniform file whose spacing is a whole number of table cells: the table's grid runs
    # through its samples, every cell lies in one sample interval, where the spline is one
    # cubic, and the kernel's Hermite interpolant of its values and slopes is that cubic
    rng = np.random.default_rng(7)
    s = np.arange(-20.0, 80.0 + 1e-9, spacing)
    lateral = (s, 1e-3 * np.cumsum(rng.normal(size=s.size)) * spacing**0.5)
    sections = scenario_from_text(SCENARIO).track
    track = Track.from_sections(sections, lateral=lateral, irregularity_interpolation="cubic")
    table = track.table(margin=12.33)  # off the file's grid and off the 5 cm lattice
    x = np.linspace(-9.0, 69.0, 1601)
    spline = CubicSpline(*lateral, bc_type="natural")
    got = _kernel(table, x)
    # round-off of the Hermite form (1e-12 of the values' 1e-3 m scale and of the slopes')
    np.testing.assert_allclose(got[:, 0], spline(x), rtol=0, atol=1e-14)
    np.testing.assert_allclose(got[:, 1], spline(x, 1), rtol=0, atol=1e-11)


def test_an_irregularity_derivative_beyond_the_second_is_refused():
    with pytest.raises(ValueError, match="derivative must be 0, 1 or 2"):
        _track("linear").lateral_irregularity(1.0, derivative=3)
