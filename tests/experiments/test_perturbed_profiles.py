"""Robust to profile detail (issue 16): the flange rig on perturbed wheel and rail profiles.

Every case ends with a status (and, without a steady state, says where the contact
chattered), no worker grows past :data:`MEMORY_BOUND`, and results change smoothly with a
smooth perturbation. The family: the issue's rail (UIC60 raised 0.05 mm between u = -34 and
-30 mm, a step), raised-cosine bumps of ±0.02-0.1 mm in the tread, gauge-corner / flange-root
and flange regions, 5 µm measured-like noise with the documented ``# smoothing_mm: 10``,
and a worn-looking wheel (hollow tread, flange thinned by 1 mm). Quick ones run in CI; the
whole family is marked slow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bogiesim.experiments import flange_contact as fc
from bogiesim.experiments import parallel_map, using_engine
from bogiesim.resources import find_data_file
from bogiesim.sweep import Engine

#: per-worker bound on the peak resident memory [bytes] this test enforces: a worker of the
#: rig study peaks at 0.14-0.23 GB (measured, shipped and perturbed profiles alike: memory
#: does not grow with the internal steps); 1 GB leaves room for other numpy/numba versions
MEMORY_BOUND = 1.0e9
#: statuses a rig case may end with
STATUSES = {"flange", "tread_only", "no_steady_state", "budget_exceeded"}
Y_G_QUICK = (40e3, 80e3, 120e3)  # the study's fig4b --quick guiding forces [N]


def _points(name: str) -> tuple[list[str], np.ndarray]:
    head, pts = [], []
    for line in find_data_file(name, "profiles", suffixes=(".txt",)).read_text().splitlines():
        cells = line.split("#")[0].split()
        if len(cells) == 2:
            pts.append((float(cells[0]), float(cells[1])))
        elif line.startswith("#"):
            head.append(line)
    return head, np.array(pts)


def bump(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Raised cosine: 1 at the centre of [lo, hi], 0 outside, smooth (C1) at both ends."""
    c, w = (lo + hi) / 2, (hi - lo) / 2
    return np.where(np.abs(x - c) < w, 0.5 * (1 + np.cos(np.pi * (x - c) / w)), 0.0)


class Profiles:
    """Writes perturbed copies of S1002 and UIC60 and a flange_climb scenario using them."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.rail_head, self.rail = _points("UIC60")
        self.wheel_head, self.wheel = _points("S1002")

    def _write(self, name: str, head: list[str], pts: np.ndarray, extra: str = "") -> Path:
        path = self.folder / f"{name}.txt"
        body = "\n".join(f"{a:.4f} {b:.7f}" for a, b in pts)
        path.write_text("\n".join(head) + "\n" + extra + body + "\n")
        return path

    def scenario(self, name: str, *, wheel=None, rail=None, smoothing: float | None = None) -> str:
        """A scenario with the given wheel / rail points (None: the shipped profile)."""
        extra = f"# smoothing_mm: {smoothing:g}\n" if smoothing else ""
        lines = [f"extends: {find_data_file('flange_climb.yaml', 'scenarios')}", "profiles:"]
        if wheel is not None or smoothing:
            w = self.wheel if wheel is None else wheel
            lines.append(f"  wheel: {self._write(name + '_wheel', self.wheel_head, w, extra)}")
        if rail is not None:
            lines.append(f"  rail: {self._write(name + '_rail', self.rail_head, rail, extra)}")
        path = self.folder / f"{name}.yaml"
        # Hertz: the k_S figures and chatter statuses asserted below are its (multi-point
        # contact with the root/face jump); the strip contact is not checked on this family
        text = "\n".join(lines if len(lines) > 2 else lines[:1]) + "\n"
        path.write_text(text + "contact: {normal: hertz}\n")
        return str(path)

    def issue_rail(self) -> np.ndarray:
        """UIC60 raised 0.05 mm between u = -34 and -30 mm (depth h is + down)."""
        r = self.rail.copy()
        r[(r[:, 0] >= -34) & (r[:, 0] <= -30), 1] -= 0.05
        return r

    def rail_bump(self, lo: float, hi: float, amp_mm: float) -> np.ndarray:
        r = self.rail.copy()
        r[:, 1] -= amp_mm * bump(r[:, 0], lo, hi)  # + raises the head: less depth
        return r

    def wheel_bump(self, lo: float, hi: float, amp_mm: float) -> np.ndarray:
        w = self.wheel.copy()
        w[:, 1] += amp_mm * bump(w[:, 0], lo, hi)  # + a larger radius
        return w

    def worn_wheel(self, thinning_mm: float = 1.0) -> np.ndarray:
        """Hollow tread (radius 0.5 mm smaller at s ~ +10 mm) and a flange thinned on its
        face: the face points moved ``thinning_mm`` toward the flange back."""
        w = self.wheel.copy()
        w[:, 1] -= 0.5 * bump(w[:, 0], -15.0, 35.0)
        w[:, 0] -= thinning_mm * bump(w[:, 0], -62.0, -26.0)
        return w


@pytest.fixture(scope="module")
def engine():
    with Engine(workers=2, warm=["flange_climb"]) as eng, using_engine(eng):
        yield eng


@pytest.fixture(scope="module")
def profiles(tmp_path_factory):
    return Profiles(tmp_path_factory.mktemp("profiles"))


def k_S(scenarios: list[str], Y_G: float = 120e3, design: str = "TKS") -> list:
    """The steady flange-contact results of the rig (fig4b's Q, psi, mu) per scenario."""
    specs = [fc.CaseSpec(design, 125e3, Y_G, 0.015, 0.25, s) for s in scenarios]
    return parallel_map(fc.run_case, specs, progress=False)


def test_issue_rail_every_case_ends_with_a_status(engine, profiles):
    # the issue's study fig4b --quick on its rail: TKS and PKS at each guiding force
    sc = profiles.scenario("issue", rail=profiles.issue_rail())
    specs = fc.fig4b_cases(np.array(Y_G_QUICK), Q=125e3, psi=0.015, mu=0.25, scenario=sc)
    results = parallel_map(fc.run_case, specs, progress=False)
    assert len(results) == len(specs)
    for r in results:
        assert r.status in STATUSES
        if r.status in ("no_steady_state", "budget_exceeded"):
            # the reason and where: contact regions and the lateral position
            assert "lateral position" in r.message and "rig" in r.message
    assert any(r.status == "flange" for r in results)


def test_workers_stay_within_the_memory_bound(engine, profiles):
    # after the issue's rail and the rest of this module's cases on the same workers
    sc = profiles.scenario("issue_mem", rail=profiles.issue_rail())
    k_S([sc], Y_G=80e3)
    peaks = engine.peak_memory()
    assert len(peaks) == 2 and max(peaks.values()) < MEMORY_BOUND


def test_gauge_corner_bump_changes_k_S_smoothly(engine, profiles):
    # k_S rises with a raised gauge corner (steeper contact there): monotone in the bump
    # amplitude, within 10 % at 0.1 mm (measured +5.5 % / -1.3 %; 10 %: twice that)
    amps = (-0.1, 0.0, 0.1)
    scs = [profiles.scenario(f"gc{a:+g}", rail=profiles.rail_bump(-34, -28, a)) for a in amps]
    ks = [r.k_S for r in k_S(scs)]
    assert ks[0] < ks[1] < ks[2]
    assert max(abs(k / ks[1] - 1) for k in ks) < 0.10


def test_noise_is_filtered_by_the_documented_smoothing(engine, profiles):
    # 5 um rms noise at 0.1 mm spacing on the wheel, smoothed with 10 mm: the same k_S as the
    # noise-free profile smoothed alike, within 0.1 % (measured 4e-5). (The 10 mm smoothing
    # itself rounds the S1002 flange: k_S 2.23 -> 1.38, beta 70 -> 61 deg, reported.)
    rng = np.random.default_rng(1)
    noisy = profiles.wheel.copy()
    noisy[:, 1] += rng.normal(0.0, 0.005, len(noisy))
    clean_sc = profiles.scenario("smooth10", smoothing=10.0)
    noisy_sc = profiles.scenario("noisy10", wheel=noisy, smoothing=10.0)
    clean, rough = k_S([clean_sc, noisy_sc])
    assert clean.status == rough.status == "flange"
    assert rough.k_S == pytest.approx(clean.k_S, rel=1e-3)


def test_worn_wheel_runs_a_flange_further_out(engine, profiles):
    # a flange thinned by 1 mm lets the wheel run 1 mm further toward the rail before the
    # flange carries Y_G: the steady lateral position moves by the thinning (measured
    # 0.92 mm; 0.2 mm for the face's changed slope); k_S within 10 % (measured -4.6 %)
    base, worn = k_S(
        [profiles.scenario("new"), profiles.scenario("worn", wheel=profiles.worn_wheel())]
    )
    assert worn.status == base.status == "flange"
    assert (worn.y - base.y) == pytest.approx(1.0e-3, abs=0.2e-3)
    assert worn.k_S == pytest.approx(base.k_S, rel=0.10)


REGIONS = {  # name: (kind, lo, hi [mm], away from the flange contact point)
    "rail crown": ("rail", -10.0, 10.0, True),
    "rail gauge corner": ("rail", -34.0, -28.0, False),
    "wheel tread": ("wheel", -10.0, 10.0, True),
    "wheel flange root": ("wheel", -40.0, -30.0, False),
    "wheel flange": ("wheel", -50.0, -40.0, True),
}


@pytest.mark.slow
@pytest.mark.parametrize("region", list(REGIONS))
@pytest.mark.parametrize("Y_G", [80e3, 120e3])
def test_family_of_bumps(engine, profiles, region, Y_G):
    # every bump of ±0.02-0.1 mm: a status for every case; where the flange touches
    # steadily, k_S monotone in the amplitude and within 10 % of the shipped profile
    # (measured at most 5.6 %); a bump away from the flange contact point leaves it within
    # 1e-4 (measured 3e-6: the tread point carries the vertical load, not k_S's angle)
    kind, lo, hi, away = REGIONS[region]
    amps = (-0.1, -0.02, 0.0, 0.02, 0.1)
    scs = []
    for a in amps:
        pts = profiles.rail_bump(lo, hi, a) if kind == "rail" else profiles.wheel_bump(lo, hi, a)
        name = f"{region.replace(' ', '_')}{a:+g}"
        scs.append(profiles.scenario(name, **{kind: pts}))
    res = k_S(scs, Y_G=Y_G)
    assert all(r.status in STATUSES for r in res)
    if all(r.status == "flange" for r in res):
        ks = np.array([r.k_S for r in res])
        steps = np.diff(ks)
        assert np.all(steps >= -1e-6 * ks[2]) or np.all(steps <= 1e-6 * ks[2])
        assert np.max(np.abs(ks / ks[2] - 1)) < (1e-4 if away else 0.10)
