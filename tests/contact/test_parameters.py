"""The contact-parameter vector cpar: one builder for the bogie model and the flange rig."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from bogiesim.contact import fields as F
from bogiesim.contact.hertz import effective_modulus
from bogiesim.contact.parameters import E_STEEL, NU_STEEL, contact_parameters

ROOT = Path(__file__).resolve().parents[2]


def test_entries_are_the_materials_friction_and_model_choices():
    cpar = contact_parameters(mu_tread=0.3, mu_flange=0.2, creep_model="polach", nx=12, ny=8)
    assert cpar.shape == (F.NCP,) and cpar.dtype == np.float64
    assert cpar[F.CP_ESTAR] == effective_modulus(E_STEEL, NU_STEEL)
    # G = E / (2 (1 + nu)) = 82.03 GPa for the default steel (docs/architecture.md)
    assert cpar[F.CP_GMOD] == pytest.approx(82.03e9, rel=1e-4)
    assert (cpar[F.CP_MU_TREAD], cpar[F.CP_MU_FLANGE]) == (0.3, 0.2)
    assert (cpar[F.CP_NX], cpar[F.CP_NY]) == (12, 8)
    assert cpar[F.CP_CREEP] == 2  # polach
    assert cpar[F.CP_NORMAL] == 0  # hertz


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mu_tread": 0.0}, "mu_tread"),
        ({"mu_flange": 2.5}, "mu_flange"),
        ({"nx": 0}, "nx"),
        ({"ny": 2.5}, "ny"),
        ({"creep_model": "kalker"}, "unknown creep model"),
        ({"normal": "winkler"}, "unknown normal-contact model"),
        ({"damping": -1.0}, "damping"),
    ],
)
def test_bad_values_are_named(kwargs, match):
    args = {"mu_tread": 0.3, "mu_flange": 0.3, **kwargs}
    with pytest.raises(ValueError, match=match):
        contact_parameters(**args)


def test_bogie_model_and_rig_carry_the_same_vector():
    """The rig and the bogie model, given the same friction and creep settings, solve the same
    contact: their cpar blocks are equal entry by entry."""
    from bogiesim.experiments.flange_contact import build_rig
    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model

    sc = load_scenario(ROOT / "scenarios" / "curve_R250.yaml")
    cs = dataclasses.replace(sc.contact, mu_tread=0.25, mu_flange=0.25)
    model = build_model(dataclasses.replace(sc, contact=cs))
    rig = build_rig(mu=0.25)
    assert np.array_equal(model.cpar, rig.cpar)


@pytest.mark.parametrize("normal", ["kik_piotrowski", "elastic_strips", "hertz"])
def test_scenario_key_selects_the_normal_model(normal):
    """contact.normal reaches both the bogie model's and the rig's contact parameters."""
    from bogiesim.contact.parameters import NORMAL_MODELS
    from bogiesim.experiments.flange_contact import build_rig, default_scenario
    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model

    sc = load_scenario(ROOT / "scenarios" / "curve_R250.yaml")
    sc = dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=normal))
    assert build_model(sc).cpar[F.CP_NORMAL] == NORMAL_MODELS[normal]
    rs = default_scenario()
    rs = dataclasses.replace(rs, contact=dataclasses.replace(rs.contact, normal=normal))
    assert build_rig(rs).cpar[F.CP_NORMAL] == NORMAL_MODELS[normal]


def test_unknown_normal_model_in_a_scenario_is_named(tmp_path):
    from bogiesim.scenario import load_scenario

    text = (ROOT / "scenarios" / "flange_climb.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    if "contact:" in text:
        text = text.replace("contact:", "contact:\n  normal: winkler", 1)
    else:
        text += "\ncontact:\n  normal: winkler\n"
    bad.write_text(text)
    with pytest.raises(ValueError, match="normal"):
        load_scenario(bad)
