"""Rules of the recorder and the criteria at their edges (docs/dynamics.md, "Recorded").

- Nadal's limit uses the flange contact angle while the flange touches, however lightly
  (its force grows from zero at first contact), and the profile's largest flange angle
  otherwise;
- the friction power counts the spin: P = -V (Fx ξ + Fy η + Mz φ) >= 0 with Mz opposing φ;
- a summary of a run without samples has no flange contact, not a negative share;
- friction coefficients outside (0, 2) are refused when the model is assembled, and the
  static equilibrium names the wheelset that cannot touch its rails.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from model_probe import STRAIGHT, model_on

from bogiesim.simulation import criteria
from bogiesim.simulation.model import assemble
from bogiesim.simulation.simulate import flange_angle_max, sample_channels


def _with_flange_contact(ev, force, angle):
    """The evaluation with the leading left wheel's flange record set (kernel layout)."""
    from bogiesim.simulation import _rhs_kernel as K

    contacts = ev.contacts.copy()
    contacts[0, 0, 1, K.C_N] = force
    contacts[0, 0, 1, K.C_GAMMA] = angle
    return ev._replace(contacts=contacts)


@pytest.mark.parametrize("force", [0.5, 2e4])  # [N] a first touch and a flanging wheel
def test_nadal_limit_takes_the_flange_angle_while_the_flange_touches(force):
    model = model_on(STRAIGHT)
    ev = model.evaluate(0.0, model.nominal_state())
    beta_max = flange_angle_max(model)
    mu = model.rail_condition.flange.mu
    out = sample_channels(model, _with_flange_contact(ev, force, 1.1), beta_max)
    assert out["criteria/wheelset1/left/nadal_limit"] == pytest.approx(
        float(criteria.nadal_limit(1.1, mu)), rel=1e-12
    )
    out = sample_channels(model, _with_flange_contact(ev, 0.0, 1.1), beta_max)
    assert out["criteria/wheelset1/left/nadal_limit"] == pytest.approx(
        float(criteria.nadal_limit(beta_max, mu)), rel=1e-12
    )
    assert math.degrees(beta_max) == pytest.approx(70.0, abs=0.2)  # S1002's face, smoothed


def test_friction_power_counts_the_spin():
    """Linear spin law Mz = -C φ: P = V C φ² (Kalker's convention, forces oppose slip)."""
    V, C = 20.0, 3e3
    phi = np.array([0.0, 0.4, -1.2])
    p = criteria.friction_power(0.0, 0.0, -C * phi, 0.0, 0.0, phi, V)
    np.testing.assert_allclose(p, V * C * phi**2, rtol=1e-15)


def test_summary_of_an_empty_run():
    res = {}
    for w in (1, 2):
        for side in ("left", "right"):
            for q in ("Y_Q", "nadal_limit"):
                res[f"criteria/wheelset{w}/{side}/{q}"] = np.array([])
            res[f"contacts/wheelset{w}/{side}/flange/normal_force"] = np.array([])
        res[f"criteria/wheelset{w}/angle_of_attack"] = np.array([])
    res["criteria/running_resistance"] = res["criteria/friction_power"] = np.array([])
    s = criteria.summary(res)
    assert s["wheelset1/left"]["flange_contact_share"] == 0.0
    assert math.isnan(s["wheelset1/left"]["max_Y_Q"]) and math.isnan(
        s["bogie"]["mean_friction_power"]
    )


@pytest.mark.parametrize("mu", [(0.0, 0.3), (-0.1, 0.3), (0.3, 2.0), (0.3, 0.0)])
def test_friction_outside_its_range_is_refused(mu):
    model = model_on(STRAIGHT)
    parts = {
        f.name: getattr(model, f.name)
        for f in dataclasses.fields(model)
        if f.init
        and f.name
        in (
            "design",
            "vehicle",
            "track",
            "speed",
            "start_distance",
            "wheel",
            "rail",
            "wr",
            "creep_p",
        )  # fmt: skip
    }
    with pytest.raises(ValueError, match="mu_"):
        assemble(**parts, mu=mu, creep_model="fastsim", nx=10, ny=10, design_settings=None)


@pytest.mark.parametrize("ws", ["wheelset1", "wheelset2"])
def test_static_state_names_the_wheelset_that_cannot_touch(ws):
    """A wheelset 100 mm off centre has no pose touching both rails: the error names it and
    its displacement."""
    from bogiesim.simulation.model import static_state

    model = model_on(STRAIGHT)
    y = model.nominal_state()
    y[model.layout.position(ws, "y")] = 0.1
    with pytest.raises(RuntimeError, match=f": {ws} has no rigid contact position at 100 mm "
                       "lateral"):  # fmt: skip
        static_state(model, y)
