"""The flangeless conical wheel as a profile file (issue 13): reading, the shipped 1:40 cone,
and the Nadal fallback of a wheel without a flange."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bogiesim.analysis.stability import write_cone_profile
from bogiesim.profiles import flange_face_angle, load_profile
from bogiesim.resources import find_data_file
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import flange_angle_max, simulate


def test_shipped_cone_is_what_the_tool_writes(tmp_path):
    import importlib.util
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "tools" / "make_cone_profile.py"
    spec = importlib.util.spec_from_file_location("make_cone_profile", tool)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    fresh = write_cone_profile(tmp_path / "cone.txt", **mod.CONE_1_40)
    assert find_data_file("cone_1_40", "profiles", (".txt",)).read_text() == fresh.read_text()
    assert "# kind: wheel" in fresh.read_text()


@pytest.mark.parametrize("field_side_mm", [60.0, 90.0])
def test_cone_reads_as_a_straight_line(tmp_path, field_side_mm):
    """A cone reads, whatever the lengths of its flange and field sides, into a table that
    is the straight line F = -s/40 (the smoothing spline reproduces a line exactly, to
    round-off) with zero curvature."""
    s = np.arange(-70.0, field_side_mm + 0.25, 0.5)
    path = tmp_path / "cone.txt"
    path.write_text("# kind: wheel\n" + "\n".join(f"{a:.3f} {-a / 40:.6f}" for a in s) + "\n")
    table = load_profile(path, "wheel").table
    np.testing.assert_allclose(table.f, -table.x / 40.0, atol=1e-9)
    np.testing.assert_allclose(table.df, -1.0 / 40.0, atol=1e-7)
    np.testing.assert_allclose(table.ddf, 0.0, atol=1e-3)


def test_mirrored_cone_is_refused(tmp_path):
    s = np.arange(-70.0, 60.25, 0.5)
    path = tmp_path / "mirrored.txt"
    path.write_text("\n".join(f"{a:.3f} {a / 40:.6f}" for a in s) + "\n")
    with pytest.raises(ValueError, match="mirrored.txt"):
        load_profile(path, "wheel")


def test_flangeless_wheel_has_no_nadal_limit():
    """A cone has no flange face: flange_face_angle falls back to NaN, and a run with it
    records Nadal's limit as NaN (not applicable) rather than a number."""
    cone = load_profile("cone_1_40", "wheel").table
    assert math.isnan(flange_face_angle(cone, -0.035))
    sc = scenario_from_text(
        "type: run\nprofiles: {wheel: cone_1_40}\ntrack:\n  - {type: tangent, length_m: 50}\n"
    )
    model = build_model(sc)
    assert math.isnan(flange_angle_max(model))
    from bogiesim.simulation.simulate import sample_channels

    samples = []
    res = simulate(model, initial_state(model), 0.02, on_sample=samples.append)
    assert res.status == "completed"
    ch = sample_channels(model, samples[-1], flange_angle_max(model))
    assert math.isnan(ch["criteria/wheelset1/left/nadal_limit"])
    assert ch["criteria/wheelset1/left/Q"] > 60e3  # it runs and carries its load
