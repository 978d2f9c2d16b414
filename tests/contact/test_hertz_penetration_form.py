"""Hertz from the approach (the form the dynamics uses) against Johnson's closed forms.

Sphere on a plane (A = B = 1/(2R)): N = (4/3) E* R^(1/2) δ^(3/2), a = b = (R δ)^(1/2),
p0 = 3 N / (2 π a b) (Johnson 1985, Contact Mechanics, Eqs. 4.22-4.23); and on an ellipse the
penetration form returns the force form's ellipse and peak pressure at its own force.
"""

from __future__ import annotations

import math

import pytest

from bogiesim.contact import hertz, hertz_from_penetration
from bogiesim.contact.hertz import effective_modulus

E, NU = 210e9, 0.28


def test_sphere_on_a_plane_from_the_approach():
    R, delta = 0.46, 2e-5
    N, a, b, p0 = hertz_from_penetration(delta, 0.5 / R, 0.5 / R, E=E, nu=NU)
    Estar = effective_modulus(E, NU)
    # the coefficient table's relative error is < 1e-6 (bogiesim.contact.hertz): 3e-6
    assert N == pytest.approx(4.0 / 3.0 * Estar * math.sqrt(R) * delta**1.5, rel=3e-6)
    assert a == pytest.approx(math.sqrt(R * delta), rel=3e-6)
    assert b == pytest.approx(a, rel=1e-12)  # a circle
    assert p0 == pytest.approx(3.0 * N / (2.0 * math.pi * a * b), rel=1e-12)


@pytest.mark.parametrize("A,B", [(1.09, 6.25), (6.25, 1.09), (1.09, 1.5)])
def test_penetration_form_is_the_force_form_at_its_force(A, B):
    N, a, b, p0 = hertz_from_penetration(3e-5, A, B, E=E, nu=NU)
    a2, b2, delta, p02 = hertz(N, A, B, E=E, nu=NU)
    # the two forms invert each other through the same table: round-off
    assert (a, b, p0) == pytest.approx((a2, b2, p02), rel=1e-12)
    assert delta == pytest.approx(3e-5, rel=1e-12)
    assert p0 == pytest.approx(3.0 * N / (2.0 * math.pi * a * b), rel=1e-12)
