"""Rail-condition presets: loading, validation, and their effect through the creep models."""

from __future__ import annotations

import pytest

from bogiesim.contact import creep_forces, load_rail_condition
from bogiesim.contact.conditions import available_conditions

A, B, N = 6e-3, 4e-3, 1e4


def test_shipped_presets():
    assert {"dry", "wet", "lubricated_flange"} <= set(available_conditions())


@pytest.mark.parametrize("name", ["dry", "wet", "lubricated_flange"])
def test_presets_load_and_are_physical(name):
    cond = load_rail_condition(name)
    assert cond.name == name
    for region in (cond.tread, cond.flange):
        assert 0.0 < region.mu < 1.0
        assert 0.0 < region.creep_reduction <= 1.0
        assert 0.0 < region.kS <= region.kA <= 1.0  # Polach (2005): kS <= kA <= 1
        # the stated basis: the creep reduction is Polach's initial slope (kA + kS)/2
        assert region.creep_reduction == pytest.approx((region.kA + region.kS) / 2)
    assert cond.region(0) is cond.tread and cond.region(1) is cond.flange


def test_presets_are_ordered_as_the_physics_expects():
    dry, wet, lub = (load_rail_condition(n) for n in ("dry", "wet", "lubricated_flange"))
    assert wet.tread.mu < dry.tread.mu
    assert lub.flange.mu < lub.tread.mu == dry.tread.mu
    # the saturated flange force on a lubricated flange is the lubricated friction limit
    # (Polach's arctan(kS eps) leaves 2/(pi kS eps) ~ 2e-4 at this creepage, so 1e-3)
    for model in ("fastsim", "polach"):
        fx = creep_forces(
            model, 5.0, 0.0, 0.0, A, B, N, lub.flange.mu, params=lub.flange.model_params(model)
        )[0]
        # full slip at 500 % creepage: the force is mu N to the saturation models' 1e-3
        assert -fx == pytest.approx(lub.flange.mu * N, rel=1e-3)


def test_wet_rail_lowers_the_creep_slope():
    dry, wet = load_rail_condition("dry"), load_rail_condition("wet")
    s = 1e-8
    for model in ("fastsim", "linear", "polach"):
        fd = creep_forces(
            model, s, 0, 0, A, B, N, dry.tread.mu, params=dry.tread.model_params(model)
        )
        fw = creep_forces(
            model, s, 0, 0, A, B, N, wet.tread.mu, params=wet.tread.model_params(model)
        )
        # linear range (1e-9 creepage): the ratio is exact to the models' O(eps²) terms, 2e-3
        assert fw[0] / fd[0] == pytest.approx(
            wet.tread.creep_reduction / dry.tread.creep_reduction, rel=2e-3
        )


def test_load_by_path_and_errors(tmp_path):
    good = load_rail_condition("dry")
    p = tmp_path / "mine.yaml"
    polach = "polach: {kA: 0.6, kS: 0.4, A: 0.5, B: 0.3}"
    p.write_text(
        f"name: mine\ntread: {{mu: 0.3, creep_reduction: 0.5, {polach}}}\n"
        f"flange: {{mu: 0.2, creep_reduction: 0.5, {polach}}}\n"
    )
    mine = load_rail_condition(p)
    assert mine.tread.mu == 0.3 and mine.path == str(p)
    assert good.tread.mu != mine.tread.mu

    with pytest.raises(FileNotFoundError, match="dry"):  # lists the shipped presets
        load_rail_condition("icy")
    bad = tmp_path / "bad.yaml"
    bad.write_text(p.read_text().replace("mu: 0.3", "mu: -0.3"))
    with pytest.raises(ValueError, match="tread.mu"):
        load_rail_condition(bad)
    bad.write_text(p.read_text().replace("kS: 0.4, ", "", 1))
    with pytest.raises(ValueError, match="tread.polach"):
        load_rail_condition(bad)
    bad.write_text(p.read_text() + "rain: 3\n")
    with pytest.raises(ValueError, match="rain"):
        load_rail_condition(bad)
    with pytest.raises(ValueError, match="valid models"):
        good.tread.model_params("kalker")
