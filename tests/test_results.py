"""HDF5 result files: layout, units, round trip, and valid files after interruption/failure."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

from bogiesim import __version__
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.results import (
    CONTACT_QUANTITIES,
    ResultWriter,
    load_results,
    result_destination,
    standard_channels,
)

SCENARIO = scenario_from_text("type: run\nrun: {speed_kmh: 36}\n").to_yaml()


def sample(ch: dict[str, str], i: int) -> dict[str, float]:
    """A sample whose every channel value encodes the sample index and the channel."""
    return {name: i + 1e-3 * k for k, name in enumerate(ch)}


def test_standard_layout_names_and_units():
    ch = standard_channels(spin=("left_tread", "left_flange", "right_tread", "right_flange"))
    assert ch["time"] == "s" and ch["distance"] == "m"
    assert ch["track/curvature"] == "1/m" and ch["track/cant"] == "m"
    for body in ("frame", "wheelset1", "wheelset2", "axlebox1", "axlebox4"):
        assert ch[f"bodies/{body}/y"] == "m" and ch[f"bodies/{body}/yaw"] == "rad"
    for part in ("left_tread", "left_flange", "right_tread", "right_flange"):
        assert ch[f"spin/wheelset2/{part}"] == "rad/s"
    assert "spin/wheelset1/axle" not in ch
    c = "contacts/wheelset1/right/flange"
    assert ch[f"{c}/normal_force"] == "N" and ch[f"{c}/spin_moment"] == "N m"
    assert ch[f"{c}/creep_spin"] == "1/m" and ch[f"{c}/friction_power"] == "W"
    assert ch[f"{c}/contact_angle"] == "rad" and ch[f"{c}/creep_lat"] == "-"
    assert set(CONTACT_QUANTITIES) == {
        "normal_force", "long_force", "lat_force", "spin_moment", "creep_long", "creep_lat",
        "creep_spin", "a", "b", "penetration", "track_y", "wheel_y", "rail_y",
        "contact_angle", "friction_power",
    }  # fmt: skip
    for q, units in {"Y": "N", "Q": "N", "Y_Q": "-", "nadal_limit": "-", "wheel_lift": "m"}.items():
        assert ch[f"criteria/wheelset1/left/{q}"] == units
    assert ch["criteria/wheelset2/angle_of_attack"] == "rad"
    assert ch["criteria/wheelset2/track_shift_force"] == "N"
    assert not any("guiding_force" in n for n in ch)  # renamed in layout 2
    assert ch["criteria/running_resistance"] == "N"


def test_round_trip_layout_and_attributes(tmp_path):
    ch = standard_channels()
    path = tmp_path / "run.h5"
    n = 457  # not a multiple of flush_every: the last partial buffer must be written too
    with ResultWriter(path, SCENARIO, ch, flush_every=100) as w:
        for i in range(n):
            w.append(sample(ch, i))
        w.set_solver_statistics({"method": "LSODA", "nfev": 1234, "njev": 5})
    assert path.is_file() and not w.partial_path.exists()
    with h5py.File(path, "r") as f:  # the raw layout, as other tools see it
        assert f["/time"].shape == (n,) and f["/time"].attrs["units"] == "s"
        assert f["/bodies/wheelset1/yaw"].attrs["units"] == "rad"
        for name in ch:
            assert f[name].attrs["units"] == ch[name], name
        assert f.attrs["status"] == "completed" and f.attrs["scenario"] == SCENARIO
        assert f.attrs["bogiesim_version"] == __version__
        assert f.attrs["solver_nfev"] == 1234 and f.attrs["solver_method"] == "LSODA"
    res = load_results(path)
    assert res.status == "completed" and res.message == "" and res.attrs["n_samples"] == n
    assert scenario_from_text(res.scenario_text).run.speed == pytest.approx(10.0)
    k = list(ch).index("bodies/frame/y")
    np.testing.assert_array_equal(res["bodies"]["frame"]["y"], np.arange(n) + 1e-3 * k)
    np.testing.assert_array_equal(res["bodies/frame/y"], res["bodies"]["frame"]["y"])
    np.testing.assert_array_equal(res.time, np.arange(n) + 0.0)
    assert res.units("contacts/wheelset2/left/tread/a") == "m"
    assert set(res.channels) == set(ch)
    assert "criteria/wheelset1/left/Y_Q" in res and "criteria/nothing" not in res


def test_status_running_while_the_run_goes(tmp_path):
    ch = {"time": "s", "distance": "m"}
    w = ResultWriter(tmp_path / "r.h5", SCENARIO, ch, flush_every=2)
    for i in range(5):
        w.append({"time": i * 0.1, "distance": i * 1.0})
    # 4 samples flushed, 1 buffered: the partial file is readable and says running
    res = load_results(w.partial_path)
    assert res.status == "running" and len(res.time) == 4
    w.close()
    assert load_results(tmp_path / "r.h5").time.shape == (5,)


def test_keyboard_interrupt_leaves_valid_file_marked_interrupted(tmp_path):
    ch = standard_channels(n_wheelsets=1, bodies=("frame",))
    path = tmp_path / "int.h5"
    with pytest.raises(KeyboardInterrupt):
        with ResultWriter(path, SCENARIO, ch, flush_every=50) as w:
            for i in range(120):
                w.append(sample(ch, i))
            raise KeyboardInterrupt
    res = load_results(path)
    assert res.status == "interrupted" and "KeyboardInterrupt" in res.message
    assert len(res.time) == 120  # also the 20 samples still in the buffer were written
    np.testing.assert_array_equal(res.time, np.arange(120.0))


def test_failure_marks_failed_with_message(tmp_path):
    ch = {"time": "s", "distance": "m"}
    path = tmp_path / "fail.h5"
    with pytest.raises(RuntimeError, match="step size"):
        with ResultWriter(path, SCENARIO, ch) as w:
            w.append({"time": 0.0, "distance": 0.0})
            raise RuntimeError("Required step size is less than spacing between numbers.")
    res = load_results(path)
    assert res.status == "failed"
    assert res.message == "RuntimeError: Required step size is less than spacing between numbers."
    assert len(res.time) == 1


def test_caller_status_is_kept(tmp_path):
    path = tmp_path / "d.h5"
    with ResultWriter(path, SCENARIO, {"time": "s"}) as w:
        w.append({"time": 0.0})
        w.set_status("derailed", "wheelset1 left wheel lift 5.2 mm at t = 1.30 s")
    res = load_results(path)
    assert res.status == "derailed" and "wheel lift" in res.message


def test_killed_process_leaves_readable_partial_file(tmp_path):
    # a process that dies without any clean-up (os._exit: no close, no rename, no finally)
    path = tmp_path / "killed.h5"
    code = textwrap.dedent(
        f"""
        import os
        from bogiesim.simulation.results import ResultWriter
        w = ResultWriter({str(path)!r}, "a: 1\\n", {{"time": "s", "distance": "m"}},
                         flush_every=10)
        for i in range(35):
            w.append({{"time": 0.01 * i, "distance": 0.2 * i}})
        os._exit(1)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1, proc.stderr
    assert not path.exists()  # the final name only appears for a closed file
    res = load_results(path.with_name("killed.h5.partial"))
    assert res.status == "running"
    assert len(res.time) == 30  # the three flushed chunks; the 5 buffered samples are lost
    np.testing.assert_allclose(res.distance, 0.2 * np.arange(30))


def test_writer_refuses_without_scenario(tmp_path):
    for text in ("", "   \n", None):
        with pytest.raises(ValueError, match="scenario"):
            ResultWriter(tmp_path / "x.h5", text, {"time": "s"})
    with pytest.raises(ValueError, match="YAML"):
        ResultWriter(tmp_path / "x.h5", "a: [1\n", {"time": "s"})
    assert not list(tmp_path.iterdir())  # nothing was created


def test_samples_in_any_key_order_land_in_their_channels(tmp_path):
    """The writer remembers the key order of the last checked sample (issue 12: a run's
    recorder always uses one); a sample in another order, or with a name missing after an
    order was remembered, is still checked and placed by name."""
    ch = {"time": "s", "distance": "m", "speed": "m/s"}
    with ResultWriter(tmp_path / "o.h5", SCENARIO, ch, flush_every=2) as w:
        w.append({"speed": 10.0, "time": 0.0, "distance": 5.0})
        w.append({"speed": 11.0, "time": 0.1, "distance": 6.0})  # the remembered order
        w.append({"distance": 7.0, "speed": 12.0, "time": 0.2})  # another order
        with pytest.raises(ValueError, match="missing channels \\['distance'\\]"):
            w.append({"speed": 13.0, "time": 0.3})
    res = load_results(tmp_path / "o.h5")
    np.testing.assert_array_equal(res.time, [0.0, 0.1, 0.2])
    np.testing.assert_array_equal(res["distance"], [5.0, 6.0, 7.0])
    np.testing.assert_array_equal(res["speed"], [10.0, 11.0, 12.0])


def test_writer_checks_channels_and_samples(tmp_path):
    with pytest.raises(ValueError, match="time"):
        ResultWriter(tmp_path / "x.h5", SCENARIO, {"distance": "m"})
    with pytest.raises(ValueError, match="invalid channel name"):
        ResultWriter(tmp_path / "x.h5", SCENARIO, {"time": "s", "a//b": "m"})
    with ResultWriter(tmp_path / "y.h5", SCENARIO, {"time": "s", "distance": "m"}) as w:
        with pytest.raises(ValueError, match="missing channels \\['distance'\\]"):
            w.append({"time": 0.0})
        with pytest.raises(ValueError, match="unknown \\['speed'\\]"):
            w.append({"time": 0.0, "speed": 1.0})
        with pytest.raises(ValueError, match="not one of"):
            w.set_status("crashed")
        w.extend({"time": np.arange(3.0), "distance": np.arange(3.0) * 2})
    assert len(load_results(tmp_path / "y.h5").time) == 3
    with pytest.raises(ValueError, match="closed"):
        w.append({"time": 1.0, "distance": 1.0})


def test_loader_refuses_foreign_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_results(tmp_path / "none.h5")
    (tmp_path / "text.h5").write_text("not hdf5")
    with pytest.raises(ValueError, match="not a readable HDF5"):
        load_results(tmp_path / "text.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = [1.0]
    with pytest.raises(ValueError, match="no /time"):
        load_results(tmp_path / "other.h5")


def test_same_samples_give_the_same_file_content(tmp_path):
    ch = standard_channels(n_wheelsets=1, bodies=("frame",))
    contents = []
    for name in ("a.h5", "b.h5"):
        with ResultWriter(tmp_path / name, SCENARIO, ch) as w:
            for i in range(10):
                w.append(sample(ch, i))
        res = load_results(tmp_path / name)
        contents.append(({k: res[k].tolist() for k in res.channels}, res.attrs))
    assert contents[0] == contents[1]


def test_existing_file_is_replaced_only_at_close(tmp_path):
    path = tmp_path / "r.h5"
    with ResultWriter(path, SCENARIO, {"time": "s"}) as w:
        w.append({"time": 1.0})
    w2 = ResultWriter(path, SCENARIO, {"time": "s"})
    assert load_results(path).time.tolist() == [1.0]  # the old result is intact meanwhile
    w2.append({"time": 2.0})
    w2.close()
    assert load_results(path).time.tolist() == [2.0]
    assert os.listdir(tmp_path) == ["r.h5"]


def _earlier_result(path):
    """A completed one-sample result at ``path``: the file an unfinished run must not replace."""
    with ResultWriter(path, SCENARIO, {"time": "s"}) as w:
        w.append({"time": 1.0})


@pytest.mark.parametrize(
    "stop, status",
    [(KeyboardInterrupt(), "interrupted"), (RuntimeError("solver blew up"), "failed")],
)
def test_unfinished_run_keeps_the_earlier_result(tmp_path, stop, status):
    """Issue 9: an interrupted or failed run never replaces an existing file of the same
    name; its partial result goes beside it, readable, under <stem>.<status>.h5."""
    path = tmp_path / "r.h5"
    _earlier_result(path)
    with pytest.raises(type(stop)):
        with ResultWriter(path, SCENARIO, {"time": "s"}, flush_every=2) as w:
            for i in range(3):
                w.append({"time": 10.0 + i})
            raise stop
    side = tmp_path / f"r.{status}.h5"
    assert w.written_path == side
    assert sorted(os.listdir(tmp_path)) == sorted(["r.h5", side.name])
    old = load_results(path)
    assert old.status == "completed" and old.time.tolist() == [1.0]
    new = load_results(side)
    assert new.status == status and new.time.tolist() == [10.0, 11.0, 12.0]


@pytest.mark.parametrize("status", ["completed", "derailed"])
def test_finished_run_replaces_the_earlier_result(tmp_path, status):
    """A derailment is a complete outcome of a run: it replaces the file as a completed one."""
    path = tmp_path / "r.h5"
    _earlier_result(path)
    with ResultWriter(path, SCENARIO, {"time": "s"}) as w:
        w.append({"time": 2.0})
        w.set_status(status, "")
    assert w.written_path == path and os.listdir(tmp_path) == ["r.h5"]
    res = load_results(path)
    assert res.status == status and res.time.tolist() == [2.0]


def test_unfinished_run_without_earlier_file_takes_the_name(tmp_path):
    path = tmp_path / "r.h5"
    with pytest.raises(KeyboardInterrupt):
        with ResultWriter(path, SCENARIO, {"time": "s"}) as w:
            w.append({"time": 0.0})
            raise KeyboardInterrupt("terminated by signal SIGTERM")
    assert w.written_path == path and os.listdir(tmp_path) == ["r.h5"]
    res = load_results(path)
    assert res.status == "interrupted" and res.message == "terminated by signal SIGTERM"


def test_result_destination_rule():
    p = Path("out/run.h5")
    for status in ("completed", "derailed"):
        assert result_destination(p, status, final_exists=True) == p
    for status in ("interrupted", "failed"):
        assert result_destination(p, status, final_exists=False) == p
        assert result_destination(p, status, final_exists=True) == Path(f"out/run.{status}.h5")


def test_layout_1_file_reads_under_the_new_names(tmp_path):
    """A layout-1 file has ``guiding_force`` where layout 2 has ``track_shift_force`` (the
    same numbers): load_results gives it the new name, with its data and units."""
    old = {
        n.replace("track_shift_force", "guiding_force"): u for n, u in standard_channels().items()
    }
    path = tmp_path / "layout1.h5"
    with ResultWriter(path, SCENARIO, old) as w:
        for i in range(3):
            w.append(sample(old, i))
    with h5py.File(path, "r+") as f:
        f.attrs["layout_version"] = 1
    res = load_results(path)
    names = list(old)
    for ws in ("wheelset1", "wheelset2"):
        k = names.index(f"criteria/{ws}/guiding_force")
        assert f"criteria/{ws}/guiding_force" not in res
        np.testing.assert_array_equal(
            res[f"criteria/{ws}/track_shift_force"], np.arange(3) + 1e-3 * k
        )
        assert res.units(f"criteria/{ws}/track_shift_force") == "N"
    assert res.attrs["layout_version"] == 1  # the file's own version is kept
    # a layout-2 file keeps its names (a channel called guiding_force would stay)
    with h5py.File(path, "r+") as f:
        f.attrs["layout_version"] = 2
    assert "criteria/wheelset1/guiding_force" in load_results(path)
