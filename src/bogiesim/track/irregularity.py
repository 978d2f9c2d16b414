"""Track irregularities from a published spectrum: the PSD formulas and random realisations.

A spectrum here is a **one-sided** power spectral density S(Ω) [m²/(rad/m)] of an
irregularity over the spatial angular frequency Ω = 2π/λ [rad/m] (λ the wavelength), so
that its variance over a band is σ² = ∫ S(Ω) dΩ. Two published families, by name
(:data:`SPECTRA`):

- **ERRI B176** (ORE B176, "Bogies with steered or steering wheelsets", Report No. 1,
  Utrecht, 1989; the parametric form as tabulated in Haigermoser, Luber, Rauh and Gräfe,
  "Road and track irregularities: measurement, assessment and simulation", Vehicle System
  Dynamics 53(7) (2015) 878-957):
  S(Ω) = A Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²)), Ωc = 0.8246 rad/m, Ωr = 0.0206 rad/m, with
  A [m rad] for the low level lateral 2.119e-7, vertical 4.032e-7 and for the high level
  lateral 6.125e-7, vertical 1.080e-6 (``erri_b176_low``, ``erri_b176_high``). The original
  report was not at hand: the coefficients are those of the transcription (conf. M).
- **FRA track classes 1-6** (Hamid and Yang, "Analytical description of track geometry
  variations", Transportation Research Record 838 (1981); the formulas as given by Garg and
  Dukkipati, "Dynamics of Railway Vehicle Systems", Academic Press, 1984):
  S(Ω) = k A Ωc² / (Ω² (Ω² + Ωc²)), k = 0.25, Ωc = 0.8245 rad/m, A [cm² rad/m] for the
  alignment (lateral) 3.3634, 1.2107, 0.4128, 0.3027, 0.0762, 0.0339 and the profile
  (vertical) 1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339 for classes 1 to 6
  (``fra_class_1`` ... ``fra_class_6``; class 6 the best track).

A realisation is a sum of harmonics with random phases (Shinozuka and Jan, "Digital
simulation of random processes and its applications", J. Sound Vib. 25 (1972) 111-128) over
the wavelength band [λ_min, λ_max]: x(s) = Σ_k a_k cos(Ω_k s + φ_k) with Ω_k spread
uniformly over the band (each at a random place in its bin of width ΔΩ, so the sum has no
period), a_k = sqrt(2 S(Ω_k) ΔΩ) and φ_k uniform in [0, 2π), both drawn from the seed: its
PSD is S in the band and zero outside, and its variance ∫ S dΩ over the band. Lateral
(alignment, +y) and vertical (level, +z down) realisations are independent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: harmonics of a realisation: ΔΩ = 1e-3 rad/m over the 3-70 m band (30 per bin of a 200 m
#: Welch segment, so that the realisation's spectrum looks Gaussian to such an estimate)
HARMONICS = 2000
DIRECTIONS = ("lateral", "vertical")


@dataclass(frozen=True)
class Spectrum:
    """One published irregularity spectrum: its form (``erri`` or ``fra``) and the
    amplitude factors A of its lateral and vertical irregularity [m rad]."""

    name: str
    form: str
    lateral: float
    vertical: float
    source: str

    def psd(self, omega, direction: str) -> np.ndarray:
        """One-sided PSD S(Ω) [m²/(rad/m)] of the ``direction`` (lateral | vertical)
        irregularity at spatial angular frequencies ``omega`` [rad/m] (> 0)."""
        if direction not in DIRECTIONS:
            raise ValueError(f"direction {direction!r} unknown; valid: {', '.join(DIRECTIONS)}")
        a = self.lateral if direction == "lateral" else self.vertical
        w2 = np.asarray(omega, dtype=float) ** 2
        if self.form == "erri":
            oc2, or2 = ERRI_OMEGA_C**2, ERRI_OMEGA_R**2
            return a * oc2 / ((w2 + or2) * (w2 + oc2))
        oc2 = FRA_OMEGA_C**2
        return FRA_K * a * oc2 / (w2 * (w2 + oc2))


ERRI_OMEGA_C = 0.8246  # [rad/m]
ERRI_OMEGA_R = 0.0206  # [rad/m]
FRA_OMEGA_C = 0.8245  # [rad/m]
FRA_K = 0.25  # [-]
_CM2 = 1e-4  # cm^2 -> m^2
_ERRI = "ERRI B176 (ORE B176 Report 1, 1989), as tabulated by Haigermoser et al., VSD 53 (2015)"
_FRA = "FRA class {0} (Hamid and Yang, TRR 838, 1981; Garg and Dukkipati 1984)"
_FRA_LATERAL = (3.3634, 1.2107, 0.4128, 0.3027, 0.0762, 0.0339)  # [cm^2 rad/m]
_FRA_VERTICAL = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)

#: spectrum name -> Spectrum
SPECTRA: dict[str, Spectrum] = {
    "erri_b176_low": Spectrum("erri_b176_low", "erri", 2.119e-7, 4.032e-7, _ERRI + ", low level"),
    "erri_b176_high": Spectrum(
        "erri_b176_high", "erri", 6.125e-7, 1.080e-6, _ERRI + ", high level"
    ),
    **{
        f"fra_class_{i + 1}": Spectrum(
            f"fra_class_{i + 1}", "fra", lat * _CM2, ver * _CM2, _FRA.format(i + 1)
        )
        for i, (lat, ver) in enumerate(zip(_FRA_LATERAL, _FRA_VERTICAL, strict=True))
    },
}


def spectrum(name: str) -> Spectrum:
    """The spectrum of that name; an unknown name lists the valid ones."""
    try:
        return SPECTRA[name]
    except KeyError:
        raise ValueError(f"spectrum {name!r} unknown; valid: {', '.join(SPECTRA)}") from None


def band_variance(spec: Spectrum, direction: str, wavelengths: tuple[float, float]) -> float:
    """σ² = ∫ S dΩ over the wavelength band (λ_min, λ_max) [m²] (Gauss-Legendre, 200
    points on a logarithmic Ω scale: S is smooth)."""
    lo, hi = 2 * math.pi / wavelengths[1], 2 * math.pi / wavelengths[0]
    x, w = np.polynomial.legendre.leggauss(200)
    u = 0.5 * (math.log(hi) - math.log(lo)) * x + 0.5 * (math.log(hi) + math.log(lo))
    omega = np.exp(u)
    return float(
        0.5 * (math.log(hi) - math.log(lo)) * np.sum(w * spec.psd(omega, direction) * omega)
    )


def realisation(
    spec: Spectrum,
    direction: str,
    distance: np.ndarray,
    wavelengths: tuple[float, float],
    rng: np.random.Generator,
    harmonics: int = HARMONICS,
) -> np.ndarray:
    """A random irregularity [m] of the spectrum at the distances ``distance`` [m]: the sum
    of harmonics of the module docstring over the band ``wavelengths`` = (λ_min, λ_max) [m],
    drawn from ``rng``."""
    lam_min, lam_max = wavelengths
    if not 0.0 < lam_min < lam_max:
        raise ValueError(f"wavelength band {wavelengths}: need 0 < minimum < maximum")
    lo, hi = 2 * math.pi / lam_max, 2 * math.pi / lam_min
    d_omega = (hi - lo) / harmonics
    omega = lo + (np.arange(harmonics) + rng.random(harmonics)) * d_omega
    amplitude = np.sqrt(2.0 * spec.psd(omega, direction) * d_omega)
    phase = rng.uniform(0.0, 2 * math.pi, harmonics)
    s = np.asarray(distance, dtype=float)
    out = np.zeros(s.size)
    for i in range(0, s.size, 4096):  # in blocks: harmonics x 4096 values at a time
        block = s[i : i + 4096, None]
        out[i : i + 4096] = np.cos(block * omega + phase) @ amplitude
    return out


def track_irregularities(
    name: str, seed: int, wavelengths: tuple[float, float], start: float, end: float,
    step: float = 0.05,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """Lateral and vertical realisations of spectrum ``name`` from ``seed`` on a grid of
    ``step`` [m] from ``start`` to ``end`` [m]: direction -> (distance, value) [m]."""
    spec = spectrum(name)
    rng = np.random.default_rng(seed)
    s = start + step * np.arange(int(math.ceil((end - start) / step)) + 1)
    return {d: (s, realisation(spec, d, s, wavelengths, rng)) for d in DIRECTIONS}
