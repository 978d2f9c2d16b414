"""Track irregularities from a published spectrum: the PSD formulas, the realisation's
spectrum against its target within the statistical scatter, the scenario keys, and the
realisation in the result file."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, stats

from bogiesim.scenario import ScenarioError, scenario_from_text
from bogiesim.track import Track
from bogiesim.track.irregularity import (
    ERRI_OMEGA_C,
    ERRI_OMEGA_R,
    FRA_K,
    FRA_OMEGA_C,
    SPECTRA,
    band_variance,
    realisation,
    spectrum,
)


def test_erri_b176_formula_values():
    """ORE B176: S = A Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²)). At Ω = Ωc it is A / (2 (Ωc² + Ωr²));
    far above Ωc it falls as A Ωc² / Ω⁴, between Ωr and Ωc it is about A / Ω²."""
    s = SPECTRA["erri_b176_low"]
    a = 2.119e-7
    assert s.psd(ERRI_OMEGA_C, "lateral") == pytest.approx(
        a / (2 * (ERRI_OMEGA_C**2 + ERRI_OMEGA_R**2)), rel=1e-12
    )
    assert s.psd(100.0, "lateral") == pytest.approx(a * ERRI_OMEGA_C**2 / 100.0**4, rel=1e-4)
    assert s.psd(0.15, "lateral") == pytest.approx(a / 0.15**2, rel=0.06)
    # the high level is 2.9 (lateral) and 2.7 (vertical) times the low one at every Ω
    h = SPECTRA["erri_b176_high"]
    w = np.array([0.1, 1.0, 2.0])
    np.testing.assert_allclose(h.psd(w, "lateral") / s.psd(w, "lateral"), 6.125 / 2.119)
    np.testing.assert_allclose(h.psd(w, "vertical") / s.psd(w, "vertical"), 10.80 / 4.032)


def test_fra_class_formula_values():
    """FRA (Hamid and Yang 1981): S = k A Ωc² / (Ω² (Ω² + Ωc²)), k = 0.25, A in cm² rad/m:
    at Ω = Ωc it is k A / (2 Ωc²); the classes are ordered (class 1 the roughest)."""
    c6 = SPECTRA["fra_class_6"]
    assert c6.psd(FRA_OMEGA_C, "vertical") == pytest.approx(
        FRA_K * 0.0339e-4 / (2 * FRA_OMEGA_C**2), rel=1e-12
    )
    for direction in ("lateral", "vertical"):
        levels = [SPECTRA[f"fra_class_{i}"].psd(1.0, direction) for i in range(1, 7)]
        assert all(a >= b for a, b in zip(levels, levels[1:], strict=False))
    with pytest.raises(ValueError, match="erri_b176_low, erri_b176_high, fra_class_1"):
        spectrum("erri")


@pytest.mark.parametrize(
    "name,direction", [("erri_b176_low", "lateral"), ("fra_class_4", "vertical")]
)
def test_realisation_psd_matches_the_target(name, direction):
    """A 16 km realisation (0.25 m steps) estimated by Welch's method (Hann window,
    segments of 256 m without overlap: K = 62 independent segments) matches the target in
    every frequency bin inside the band (3-70 m; the two bins at either edge are left out,
    where the window smears the band's cut) within the estimate's chi-squared scatter: with
    ν = 2K degrees of freedom ν Ŝ/S is χ²(ν), and every one of the n bins must lie in its
    band for a total false-alarm probability of 1 % (Bonferroni: 0.01/n per bin). The
    harmonics' fixed amplitudes only narrow that scatter. On average over the bins the
    estimate is unbiased: |mean ratio - 1| < 3 sqrt(2/ν)/sqrt(n)."""
    spec = SPECTRA[name]
    step, length, seg = 0.25, 16384.0, 1024
    s = step * np.arange(int(length / step))
    x = realisation(spec, direction, s, (3.0, 70.0), np.random.default_rng(7))
    f, p = signal.welch(x, fs=1 / step, window="hann", nperseg=seg, noverlap=0, detrend=False)
    omega, estimate = 2 * math.pi * f, p / (2 * math.pi)  # one-sided in f -> in Ω
    band = (omega > 2 * math.pi / 70.0) & (omega < 2 * math.pi / 3.0)
    inner = np.nonzero(band)[0][2:-2]
    ratio = estimate[inner] / spec.psd(omega[inner], direction)
    k = len(x) // seg
    nu, n = 2 * k, inner.size
    alpha = 0.01 / n
    lo, hi = stats.chi2.ppf(alpha / 2, nu) / nu, stats.chi2.ppf(1 - alpha / 2, nu) / nu
    assert n > 50
    assert np.all((ratio > lo) & (ratio < hi)), (ratio.min(), ratio.max(), lo, hi)
    assert abs(ratio.mean() - 1.0) < 3 * math.sqrt(2 / nu) / math.sqrt(n)
    # and the variance is the integral of S over the band (the harmonics' sum, ±3 %: the
    # longest waves, 70 m, repeat only 230 times in 16 km)
    assert np.var(x) == pytest.approx(band_variance(spec, direction, (3.0, 70.0)), rel=0.03)


def test_realisation_is_reproducible_from_its_seed():
    spec = SPECTRA["erri_b176_high"]
    s = np.linspace(0.0, 100.0, 401)
    a = realisation(spec, "lateral", s, (3.0, 70.0), np.random.default_rng(1))
    b = realisation(spec, "lateral", s, (3.0, 70.0), np.random.default_rng(1))
    c = realisation(spec, "lateral", s, (3.0, 70.0), np.random.default_rng(2))
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-4


SCENARIO = """
type: run
track: [{type: tangent, length_m: 60}]
irregularities: {spectrum: erri_b176_low, seed: 4, wavelength_min_m: 2, wavelength_max_m: 40}
run: {speed_kmh: 60, duration_s: 0.05, start_distance_m: 10}
"""


def test_scenario_keys_build_the_track():
    """The scenario's spectrum, seed and band give the track its lateral and vertical
    realisations (independent of each other), from 50 m before the track to 50 m after."""
    sc = scenario_from_text(SCENARIO)
    irr = sc.irregularities
    assert (irr.spectrum, irr.seed, irr.wavelength_min, irr.wavelength_max) == (
        "erri_b176_low", 4, 2.0, 40.0,
    )  # fmt: skip
    track = Track.from_scenario(sc)
    s_lat, v_lat = track.irregularity_data("lateral")
    s_ver, v_ver = track.irregularity_data("vertical")
    assert s_lat[0] == pytest.approx(-50.0) and s_lat[-1] >= 110.0
    np.testing.assert_array_equal(s_lat, s_ver)
    assert abs(np.corrcoef(v_lat, v_ver)[0, 1]) < 0.2  # independent draws
    assert track.lateral_irregularity(30.0) == pytest.approx(np.interp(30.0, s_lat, v_lat))


@pytest.mark.parametrize(
    "change,message",
    [
        ("spectrum: erri_b176_low,", "spectrum: erri_b176_medium,"),
        ("wavelength_max_m: 40", "wavelength_max_m: 1"),
        ("spectrum: erri_b176_low,", "spectrum: erri_b176_low, lateral: x.csv,"),
    ],
)
def test_bad_spectrum_keys(tmp_path, change, message):
    (tmp_path / "x.csv").write_text("distance_m,lateral_mm\n0,0\n10,1\n")
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO.replace(*((change, message))))
    from bogiesim.scenario import load_scenario

    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    text = str(info.value)
    assert str(path) in text and "irregularities." in text
    assert any(w in text for w in ("not one of", "less than", "not both"))


def test_realisation_is_written_into_the_result_file(tmp_path):
    """The result file holds the realisation the run used, as static datasets over distance
    (they keep their own length beside the time channels)."""
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    sc = scenario_from_text(SCENARIO)
    path = tmp_path / "r.h5"
    assert run_scenario(sc, path).status == "completed"
    res = load_results(path)
    track = Track.from_scenario(sc)
    for direction in ("lateral", "vertical"):
        s, v = track.irregularity_data(direction)
        np.testing.assert_array_equal(res[f"track/irregularity/{direction}/distance"], s)
        np.testing.assert_array_equal(res[f"track/irregularity/{direction}/value"], v)
        assert res.units(f"track/irregularity/{direction}/value") == "m"
    assert res.time.size == 11 and s.size > 1000
