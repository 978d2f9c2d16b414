"""``python -m bogiesim plot`` and ``compare`` on small synthetic result files.

The synthetic files are written with :class:`bogiesim.simulation.results.ResultWriter` in the
standard layout; their numbers only need the right shape (a bogie running into a right
curve), not to be a simulation.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import h5py
import numpy as np
import pytest

from bogiesim.cli import main
from bogiesim.plots import results as plots
from bogiesim.plots.results import STANDARD_FIGURES, speed_kmh, wheelsets
from bogiesim.scenario import load_scenario
from bogiesim.simulation.results import ResultWriter, load_results, standard_channels
from bogiesim.track import Track

REPO = Path(__file__).resolve().parents[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue(), err.getvalue()


def write_synthetic(path: Path, flange_scale: float = 1.0, n: int = 300) -> Path:
    """A result file in the standard layout for scenarios/curve_R250.yaml."""
    sc = load_scenario(REPO / "scenarios" / "curve_R250.yaml")
    track = Track.from_scenario(sc)
    # independent wheels with free flanges (the design of curve_R250.yaml)
    ch = standard_channels(spin=("left_tread", "right_tread", "left_flange", "right_flange"))
    t = np.linspace(0.0, sc.run.end_time(track.length), n)
    s = sc.run.start_distance + sc.run.speed * t
    curve = track.curvature(s) * 250.0  # 0 on the tangent, 1 in the curve
    q0 = 13800 * 9.80665 / 2
    with ResultWriter(path, sc.to_yaml(), ch, flush_every=64) as w:
        for i in range(n):
            c = curve[i]
            smp = dict.fromkeys(ch, 0.0)
            smp.update(
                {
                    "time": t[i],
                    "distance": s[i],
                    "track/curvature": track.curvature(s[i]),
                    "track/cant": track.cant(s[i]),
                }
            )
            for k, ws in enumerate(("wheelset1", "wheelset2")):
                y = -7e-3 * c if k == 0 else -3e-3 * c  # toward the outer (left) rail
                smp[f"bodies/{ws}/y"] = y
                smp[f"criteria/{ws}/angle_of_attack"] = (6e-3 if k == 0 else -1e-3) * c
                for side, sgn in (("left", 1.0), ("right", -1.0)):
                    yq = 0.35 * c * flange_scale if (side == "left" and k == 0) else 0.05 * c
                    q = q0 * (1 + 0.15 * sgn * c)
                    base = f"contacts/{ws}/{side}"
                    smp[f"criteria/{ws}/{side}/Q"] = q
                    smp[f"criteria/{ws}/{side}/Y"] = yq * q
                    smp[f"criteria/{ws}/{side}/Y_Q"] = yq
                    smp[f"criteria/{ws}/{side}/nadal_limit"] = 0.81  # 70 deg, mu 0.4
                    smp[f"{base}/tread/normal_force"] = q
                    smp[f"{base}/tread/wheel_y"] = 2e-3 - 4e-3 * c * sgn
                    smp[f"{base}/tread/rail_y"] = 1e-3 * c
                    if side == "left" and k == 0 and c > 0.5:
                        smp[f"{base}/flange/normal_force"] = 40e3 * c
                        smp[f"{base}/flange/wheel_y"] = -37e-3
                        smp[f"{base}/flange/rail_y"] = -33e-3
                        smp[f"{base}/flange/friction_power"] = 2e3 * flange_scale
            for ws in ("wheelset1", "wheelset2"):  # ΣY = Y_right - Y_left
                smp[f"criteria/{ws}/track_shift_force"] = (
                    smp[f"criteria/{ws}/right/Y"] - smp[f"criteria/{ws}/left/Y"]
                )
            w.append(smp)
    return path


def as_layout_1(path: Path) -> Path:
    """The file rewritten as layout 1: track_shift_force under its old name guiding_force."""
    with h5py.File(path, "r+") as f:
        for ws in ("wheelset1", "wheelset2"):
            f.move(f"criteria/{ws}/track_shift_force", f"criteria/{ws}/guiding_force")
        f.attrs["layout_version"] = 1
    return path


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("plots")
    return write_synthetic(d / "pks.h5"), write_synthetic(d / "tks.h5", flange_scale=1.4)


def test_plot_writes_every_standard_figure(synthetic, tmp_path):
    status, out, err = _run(["plot", str(synthetic[0]), "--out", str(tmp_path)])
    assert status == 0, err
    for name in STANDARD_FIGURES:
        png = tmp_path / f"{name}.png"
        assert png.read_bytes()[:8] == PNG_SIGNATURE, name
        assert png.stat().st_size > 10_000  # a drawn figure, not an empty canvas
        assert f"wrote {png}" in out
    assert "status completed" in out


def test_compare_overlays(synthetic, tmp_path):
    argv = ["compare", *map(str, synthetic), "--label", "PKS", "--label", "TKS"]
    status, out, err = _run([*argv, "--out", str(tmp_path)])
    assert status == 0, err
    names = {p.name for p in tmp_path.glob("*.png")}
    assert {"compare_lateral.png", "compare_y_q.png", "compare_wheel_forces.png"} <= names
    assert "compare_flange_power.png" in names


def test_plot_errors(tmp_path, synthetic):
    status, _, err = _run(["plot", str(tmp_path / "none.h5")])
    assert status == 2 and "not found" in err
    status, _, err = _run(["compare", str(synthetic[0])])
    assert status == 2 and "at least two" in err
    status, _, err = _run(["compare", *map(str, synthetic), "--label", "only one"])
    assert status == 2 and "1 labels for 2 files" in err


def test_plot_of_an_empty_interrupted_file(tmp_path):
    path = tmp_path / "empty.h5"
    with pytest.raises(KeyboardInterrupt):
        with ResultWriter(path, "type: run\n", standard_channels()):
            raise KeyboardInterrupt
    status, _, err = _run(["plot", str(path), "--out", str(tmp_path / "o")])
    assert status == 2 and "no samples" in err and "interrupted" in err


def test_helpers_read_the_layout(synthetic):
    res = load_results(synthetic[0])
    assert wheelsets(res) == ["wheelset1", "wheelset2"]
    # the synthetic run is at the scenario's constant 70 km/h
    np.testing.assert_allclose(speed_kmh(res), 70.0, rtol=1e-9)


def test_plot_and_compare_read_layout_1_files(tmp_path, monkeypatch):
    """plot and compare draw a layout-1 file (``guiding_force``) like a layout-2 one: the
    track-shift force panel of wheel_forces.png shows the old channel's data, and its
    labels state the signs of the data."""
    new = write_synthetic(tmp_path / "new.h5")
    old = as_layout_1(write_synthetic(tmp_path / "old.h5"))
    status, out, err = _run(["plot", str(old), "--out", str(tmp_path / "plots")])
    assert status == 0, err
    assert "wheel_forces.png" in out
    status, out, err = _run(["compare", str(old), str(new), "--out", str(tmp_path / "cmp")])
    assert status == 0, err
    assert "compare_wheel_forces.png" in out
    figures = []
    monkeypatch.setattr(
        plots, "_finish", lambda fig, path, title, shaded=True: figures.append((fig, title))
    )
    plots.plot_wheel_forces(load_results(old), tmp_path / "wf.png")
    fig, title = figures[-1]
    axes = np.array(fig.axes).reshape(3, 2)
    with h5py.File(old, "r") as f:
        expected = 1e-3 * f["criteria/wheelset1/guiding_force"][()]
    np.testing.assert_array_equal(axes[2, 0].lines[0].get_ydata(), expected)
    assert "+ toward its field side" in axes[0, 0].get_ylabel()
    assert "+ toward the right rail" in axes[2, 0].get_ylabel()
    assert "track axes" not in title
    plots.plt.close(fig)
