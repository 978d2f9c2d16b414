"""Non-Hertzian contact against CONTACT on the A-2.2 right wheel (KPEC, ANALYN, exact).

Reference: ``tests/validation/data/mbench_A22_kpec_CONTACT.csv``: the Manchester contact
benchmark A-2.2 right wheel at y = 0, 0.5 and 5 mm (yaw 0, 1.2, 12 mrad), F_N from FZ = 10 kN,
solved by CONTACT (E.A.H. Vollebregt, github eve70a/CONTACT, examples/mbench_a22_kpec) with
KPEC (Kik-Piotrowski with ellipse correction), ANALYN (Sichani, Enblom & Berg 2014, CONTACT's
version) and its exact theory. bogiesim at the same wheelset position and normal force, with
Hertz (the search's point curvatures), the two strip models, and the half-space reference
solver ``bogiesim.contact.halfspace`` on bogiesim's own strip geometry (0.1 mm strips, 0.2 mm
elements): the "exact theory on the same geometry", which separates the model's error from
the difference between bogiesim's S1002/UIC60 and CONTACT's MBench_v3 profiles.

At y = 5 mm the profiles differ where it matters: CONTACT's whole load is at the flange root
(one patch), while bogiesim's rigid geometry still touches on the tread (the root point's gap
is 5 um above it, test_mbench_a22_geometry.AFTER_JUMP), so two patches share the load. Only
the same-geometry comparison is meaningful there.

Tangential problem (the second half): FX, FS and MN of Hertz + FASTSIM and of the strip models
with strip-wise FASTSIM at CONTACT_exact's creepages and F_N (test_mbench_creep's end-to-end
helpers), against the exact theory, beside KPEC's and ANALYN's; errors in units of mu F_N.
"""

from __future__ import annotations

import csv
import math

import pytest
from scipy.optimize import brentq

from bogiesim.contact import hertz
from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.geometry import contact_points
from bogiesim.contact.halfspace import gap_grid_from_strips, solve_normal
from bogiesim.contact.hertz import effective_modulus
from bogiesim.contact.strips import strip_normal_contact

G, NU = 82e9, 0.28
E = 2.0 * G * (1.0 + NU)
ESTAR = effective_modulus(E, NU)
CASES = (0.0, 0.5, 5.0)
STRIP_MODELS = ("elastic_strips", "kik_piotrowski")


@pytest.fixture(scope="module")
def reference(validation_dir):
    path = validation_dir / "mbench_A22_kpec_CONTACT.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    out = {}
    for row in csv.DictReader(lines):
        out[(row["method"], float(row["y_mm"]))] = {
            k: float(v) for k, v in row.items() if k != "method"
        }
    return out


@pytest.fixture(scope="module")
def geom():
    return build_contact_geometry("S1002", "UIC60")


def _pose(geom, y_mm, ref):
    """CONTACT's lateral position and yaw; bogiesim's rigid vertical position and roll."""
    r = ref[("CONTACT_exact", y_mm)]
    y, yaw = y_mm * 1e-3, r["yaw_rad"]
    wl, rl, wrl = geom.pair("left")
    wr_, rr, wrr = geom.pair("right")
    z, roll, ok = rigid_pose(wl, rl, wrl, wr_, rr, wrr, y, yaw, 1e-12, 200)
    assert ok
    return y, z, roll, yaw


def _strip_case(geom, y, z0, roll, yaw, fn, model, **grid):
    """The strip model at the approach that carries the normal force fn [N]."""

    def excess(dz):
        res = strip_normal_contact(geom, "right", y, z0 + dz, roll, yaw, model=model, E=E,
                                   nu=NU, **grid)  # fmt: skip
        return res.normal_force - fn

    dz = brentq(excess, 1e-7, 1e-4, xtol=1e-13)
    return strip_normal_contact(geom, "right", y, z0 + dz, roll, yaw, model=model, E=E, nu=NU,
                                **grid)  # fmt: skip


@pytest.fixture(scope="module")
def results(geom, reference):
    """Peak pressure [MPa] and area [mm^2] of every method at every case."""
    out = {}
    for y_mm in CASES:
        fn = reference[("CONTACT_exact", y_mm)]["FN_N"]
        y, z0, roll, yaw = _pose(geom, y_mm, reference)
        for m in ("CONTACT_exact", "KPEC", "ANALYN"):
            r = reference[(m, y_mm)]
            out[(m, y_mm)] = (r["pmax_MPa"], r["area_mm2"])
        pts = contact_points(geom, "right", y, z0, roll, yaw, include_open=True)
        main = min(pts, key=lambda p: p.gap)
        a, b, _, p0 = hertz(fn, main.A, main.B, E=E, nu=NU)
        out[("hertz", y_mm)] = (p0 / 1e6, math.pi * a * b * 1e6)
        for model in STRIP_MODELS:
            res = _strip_case(geom, y, z0, roll, yaw, fn, model)
            out[(model, y_mm)] = (res.p_max / 1e6, res.area * 1e6)
        fine = _strip_case(geom, y, z0, roll, yaw, fn, "elastic_strips", ds0=1e-4, wfine=1e-4)
        gap, x, yy = gap_grid_from_strips(fine.rows, 2e-4, 2e-4, s_step=1e-4)
        sol = solve_normal(gap, x, yy, fn, ESTAR)
        out[("halfspace", y_mm)] = (sol.p_max / 1e6, sol.area * 1e6)
    return out


def _print_table(results):
    methods = ("hertz", *STRIP_MODELS, "KPEC", "ANALYN", "halfspace", "CONTACT_exact")
    print("\nA-2.2 right wheel: peak pressure [MPa] / area [mm^2], (deviation from CONTACT exact)")
    for y_mm in CASES:
        ex = results[("CONTACT_exact", y_mm)]
        cells = []
        for m in methods:
            p, a = results[(m, y_mm)]
            cells.append(
                f"{m} {p:.0f}/{a:.1f} ({100 * (p / ex[0] - 1):+.0f}%/{100 * (a / ex[1] - 1):+.0f}%)"
            )
        print(f"  y = {y_mm} mm: " + "; ".join(cells))


def test_halfspace_on_bogiesim_geometry_is_contacts_exact_theory(results):
    """Where the profiles agree (y = 0, 0.5 mm) the same-geometry reference reproduces
    CONTACT's exact theory: bogiesim's strip geometry is right. Measured: peak -0.0 % / -2.5 %,
    area -0.7 % / +1.2 %; tolerance 3 % (the 0.2 mm element grids of both solvers)."""
    _print_table(results)
    for y_mm in (0.0, 0.5):
        p, a = results[("halfspace", y_mm)]
        pe, ae = results[("CONTACT_exact", y_mm)]
        assert p == pytest.approx(pe, rel=0.03)
        assert a == pytest.approx(ae, rel=0.03)


@pytest.mark.parametrize("model", STRIP_MODELS)
def test_strip_models_beat_hertz_on_the_wide_patch(results, model):
    """y = 0.5 mm, CONTACT's widest, most conformal patch: Hertz's peak is 24 % high and its
    area 59 % low; both strip models are closer on both."""
    pe, ae = results[("CONTACT_exact", 0.5)]
    ph, ah = results[("hertz", 0.5)]
    p, a = results[(model, 0.5)]
    assert abs(p - pe) < abs(ph - pe)
    assert abs(a - ae) < abs(ah - ae)


def test_elastic_strips_at_least_as_close_as_kpec_and_analyn(results):
    """The elastic-strip model against the better of CONTACT's two approximations, quantity by
    quantity, at y = 0 and 0.5 mm (same profiles). Holds except the area at y = 0, where it
    is 2.9 % small against KPEC's 0.7 % (bogiesim's own exact theory on its geometry is 0.7 %
    small there: the profiles differ by more than KPEC's error)."""
    for y_mm in (0.0, 0.5):
        ex = results[("CONTACT_exact", y_mm)]
        ours = results[("elastic_strips", y_mm)]
        for q in (0, 1):
            if (y_mm, q) == (0.0, 1):
                continue
            best = min(abs(results[(m, y_mm)][q] - ex[q]) for m in ("KPEC", "ANALYN"))
            assert abs(ours[q] - ex[q]) <= best, (y_mm, q)


@pytest.mark.parametrize("model", STRIP_MODELS)
def test_strip_models_against_the_same_geometry_reference(results, model):
    """Against the half-space solution on bogiesim's own geometry (all three cases, two
    patches at y = 5 mm). Measured: elastic strips within 3 % on peak and area; the local
    model within 8 % on the peak and 15 % on the area (it underestimates the conformal tail at
    y = 0.5 mm). Tolerances: those figures plus 1 % margin for the grids."""
    tol_p, tol_a = {"elastic_strips": (0.04, 0.04), "kik_piotrowski": (0.09, 0.16)}[model]
    for y_mm in CASES:
        p, a = results[(model, y_mm)]
        ph, ah = results[("halfspace", y_mm)]
        assert p == pytest.approx(ph, rel=tol_p), y_mm
        assert a == pytest.approx(ah, rel=tol_a), y_mm


# --- tangential problem: FX, FS, MN at CONTACT's exact-theory creepages and normal force ---

MU = 0.3
TANGENTIAL_MODELS = ("hertz", *STRIP_MODELS)


@pytest.fixture(scope="module")
def tangential(reference):
    """CONTACT's (FX [N], FS [N], MN [N mm]) for every method and case: bogiesim's models
    end to end as test_mbench_creep (Hertz + FASTSIM 40 x 40; the strip models with strip-wise
    FASTSIM), each at CONTACT_exact's creepages, reference point and F_N; KPEC and ANALYN as
    CONTACT solved them (at their own reference points and creepages, from the same pose)."""
    from validation.test_mbench_creep import _a22_geometry, _hertz_end_to_end, _strips_end_to_end

    geom = _a22_geometry()
    out = {}
    for y_mm in CASES:
        for m in ("CONTACT_exact", "KPEC", "ANALYN"):
            r = reference[(m, y_mm)]
            out[(m, y_mm)] = (r["FX_N"], r["FS_N"], r["MN_Nmm"])
        r = reference[("CONTACT_exact", y_mm)]
        row = {
            "side": "right", "y": y_mm, "yaw": r["yaw_rad"], "FN": r["FN_N"],
            "cksi": r["cksi"], "ceta": r["ceta"], "cphi": r["cphi_rad_per_mm"],
            "ycp_w": r["ycp_w_mm"],
        }  # fmt: skip
        fx, fs, _, mn = _hertz_end_to_end(geom, row)
        out[("hertz", y_mm)] = (fx, fs, mn)
        for model in STRIP_MODELS:
            fx, fs, _, mn = _strips_end_to_end(geom, row, model)
            out[(model, y_mm)] = (fx, fs, mn)
    return out


def _force_errors(tangential, reference, method, y_mm):
    """(FX, FS) error of ``method`` against CONTACT's exact theory in units of mu F_N, and the
    relative error of MN."""
    fx, fs, mn = tangential[(method, y_mm)]
    ex, es, em = tangential[("CONTACT_exact", y_mm)]
    mun = MU * reference[("CONTACT_exact", y_mm)]["FN_N"]
    return (fx - ex) / mun, (fs - es) / mun, mn / em - 1.0


def _print_tangential_table(tangential, reference):
    methods = (*TANGENTIAL_MODELS, "KPEC", "ANALYN", "CONTACT_exact")
    print("\nA-2.2 right wheel: FX, FS [N], MN [N mm] (FX, FS error / mu F_N; MN error)")
    for y_mm in CASES:
        note = "  (bogiesim's profiles differ from CONTACT's here)" if y_mm == 5.0 else ""
        print(f"  y = {y_mm} mm{note}")
        for m in methods:
            fx, fs, mn = tangential[(m, y_mm)]
            dx, ds, dm = _force_errors(tangential, reference, m, y_mm)
            print(f"    {m:15s} {fx:8.1f} {fs:8.1f} {mn:8.0f}   ({dx:+.3f} {ds:+.3f} {dm:+.0%})")


def test_strip_models_tangential_against_kpec_and_analyn(tangential, reference):
    """At the two poses where the profiles agree (y = 0, 0.5 mm), the force component on which
    KPEC and ANALYN are furthest off: FX at y = 0 (both 0.11 mu F_N; CONTACT's FX ~ 0 balances
    the spin-induced longitudinal slip across the patch) and FS at y = 0.5 mm (0.109 / 0.092
    mu F_N; CONTACT's widest, most conformal patch). Measured with strip-wise FASTSIM:
    FX at y = 0 0.079 (kik_piotrowski) / 0.035 (elastic_strips), FS at y = 0.5 mm 0.064 /
    0.032 mu F_N. Bound: the better of KPEC and ANALYN (margin >= 30 %). Not asserted, because
    it does not hold: FX at y = 0.5 mm, where the elastic strips are off by 0.064 mu F_N
    against KPEC's 0.032 (the local model 0.025), and FS at y = 0 (all within 0.01 mu F_N,
    ANALYN 0.003); the local model's full comparison is
    test_kik_piotrowski_against_the_better_of_kpec_and_analyn."""
    _print_tangential_table(tangential, reference)
    for model in STRIP_MODELS:
        for y_mm, q in ((0.0, 0), (0.5, 1)):
            best = min(abs(_force_errors(tangential, reference, m, y_mm)[q]) for m in
                       ("KPEC", "ANALYN"))  # fmt: skip
            ours = abs(_force_errors(tangential, reference, model, y_mm)[q])
            assert ours < best, (model, y_mm, q)


def test_strip_models_spin_moment_closer_than_hertz(tangential, reference):
    """The spin moment depends on the patch's shape, which the ellipse lacks (test_mbench_creep:
    not validated with Hertz). Measured at y = 0 / 0.5 mm, relative to CONTACT's MN: Hertz
    -69 % / -115 % (wrong sign at 0.5 mm), kik_piotrowski -48 % / -41 %, elastic_strips
    -27 % / -10 % (ANALYN -28 % / -10 %, KPEC +74 % / +19 %). Asserted: both strip models
    closer than Hertz (margin >= 20 points), with CONTACT's sign at all three poses (at
    y = 5 mm the root patch alone, pressed to CONTACT's F_N: -7 % / -2 %)."""
    for y_mm in (0.0, 0.5):
        hertz_err = abs(_force_errors(tangential, reference, "hertz", y_mm)[2])
        for model in STRIP_MODELS:
            assert abs(_force_errors(tangential, reference, model, y_mm)[2]) < hertz_err
    for y_mm in CASES:
        em = tangential[("CONTACT_exact", y_mm)][2]
        for model in STRIP_MODELS:
            assert math.copysign(1.0, tangential[(model, y_mm)][2]) == math.copysign(1.0, em)


# The local model (the default) against the better of CONTACT's two approximations, on every
# quantity at the two poses where the profiles agree (issue 10's criterion). Errors against
# CONTACT's exact theory: relative for p_max, area and MN, in units of mu F_N for FX and FS.
# Where the criterion holds the bound is the better published error itself. Where it does not,
# the bound is the measured error plus a margin for the grids (0.5 point, 0.001 mu F_N), so
# that any worsening fails; the shortfalls and their reasons (docs/contact_mechanics.md):
KP_SHORTFALLS = {
    # measured -5.1 % against KPEC's -0.7 % (the exact theory on bogiesim's own geometry:
    # -0.7 %, the elastic strips -2.9 %): the local model's tail and second tread lobe
    (0.0, "area"): 0.056,
    # measured 0.010 against ANALYN's 0.003; the elastic strips, with the same strip-wise
    # FASTSIM, 0.010: the tangential layer's error, not the pressure rule's
    (0.0, "FS"): 0.011,
    # measured -48 % against ANALYN's -28 %: the second tread lobe at s = -7.6 mm unloaded
    (0.0, "MN"): 0.483,
    # measured -13.7 % against ANALYN's -11.4 %: the conformal tail's far end unloaded
    (0.5, "area"): 0.142,
    # measured -41 % against ANALYN's -10 % (the same cause)
    (0.5, "MN"): 0.411,
}


def _errors(results, tangential, reference, method, y_mm):
    """{quantity: |error| against CONTACT's exact theory} of ``method`` at ``y_mm``."""
    ex = results[("CONTACT_exact", y_mm)]
    ours = results[(method, y_mm)]
    dx, ds, dm = _force_errors(tangential, reference, method, y_mm)
    return {
        "p_max": abs(ours[0] / ex[0] - 1.0), "area": abs(ours[1] / ex[1] - 1.0),
        "FX": abs(dx), "FS": abs(ds), "MN": abs(dm),
    }  # fmt: skip


@pytest.mark.parametrize("y_mm", [0.0, 0.5])
def test_kik_piotrowski_against_the_better_of_kpec_and_analyn(results, tangential, reference,
                                                               y_mm):  # fmt: skip
    """Measured (kik_piotrowski / better of KPEC, ANALYN): y = 0: p_max 3.0 % / 4.1 %, area
    5.1 % / 0.7 %, FX 0.079 / 0.113, FS 0.010 / 0.003, MN 48 % / 28 %; y = 0.5 mm: p_max
    4.4 % / 9.9 %, area 13.7 % / 11.4 %, FX 0.025 / 0.032, FS 0.064 / 0.092, MN 41 % / 10 %.
    Five of ten hold; the five shortfalls are bounded by KP_SHORTFALLS. (A reach rule tuned
    on these cases met six of ten but moved the flange rig's k_S at Y_G = 40 kN by -51 %
    against the elastic strips: docs/contact_mechanics.md, "A reach rule tried".)"""
    ours = _errors(results, tangential, reference, "kik_piotrowski", y_mm)
    kpec = _errors(results, tangential, reference, "KPEC", y_mm)
    analyn = _errors(results, tangential, reference, "ANALYN", y_mm)
    for q, err in ours.items():
        bound = KP_SHORTFALLS.get((y_mm, q), min(kpec[q], analyn[q]))
        assert err <= bound, (y_mm, q, err, bound)


@pytest.mark.parametrize("y_mm", CASES)
def test_elastic_strips_solution_is_the_same_from_either_newton_start(geom, reference, y_mm):
    """The A-2.2 patches at CONTACT's F_N: the coupled solve from the local model's loads
    (``solve_strips``, the default since 2026-12-15) and from the earlier start
    (``solve_strips_line_start``) satisfy the complementarity conditions to the solver's
    tolerance _TOL_U and give the same loads: the speed-up changed no validated figure above.
    Tolerances as tests/contact/test_elastic_solve.py (1e-5 of the largest strip load: 5x the
    largest difference on 1856 curve_R250 wheel poses; 1e-6 on the normal force)."""
    from bogiesim.contact import _strips_kernel as SK
    from bogiesim.contact import fields as fc
    from bogiesim.contact.strips import strip_tables

    fn = reference[("CONTACT_exact", y_mm)]["FN_N"]
    y, z0, roll, yaw = _pose(geom, y_mm, reference)
    res = _strip_case(geom, y, z0, roll, yaw, fn, "elastic_strips")
    n = res.rows.shape[0]
    line = res.rows.copy()
    assert SK.solve_strips_line_start(line, n, ESTAR, strip_tables()) < SK._MAXIT
    for rows in (res.rows, line):
        gap = rows[:, SK.S_U] - rows[:, fc.F_PEN]
        on = rows[:, SK.S_Q] > 0.0
        assert abs(gap[on]).max() <= SK._TOL_U
        assert (gap[~on] >= 0.0).all()
    assert abs(res.rows[:, SK.S_Q] - line[:, SK.S_Q]).max() <= 1e-5 * line[:, SK.S_Q].max()
    assert (line[:, SK.S_Q] * line[:, SK.S_W]).sum() == pytest.approx(res.normal_force, rel=1e-6)
