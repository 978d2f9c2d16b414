"""Every command checks its output path before any work: an unwritable path is one line on
stderr naming it, exit status 2, no traceback, and nothing is left behind (issue 9)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from bogiesim.cli import main

SCENARIO = """
type: run
track:
  - {type: tangent, length_m: 30}
run:
  duration_s: 0.02
"""


@pytest.fixture
def place(tmp_path):
    """A folder holding a regular file ``afile``, a directory ``adir`` and a scenario."""
    (tmp_path / "afile").write_text("a regular file")
    (tmp_path / "adir").mkdir()
    (tmp_path / "short.yaml").write_text(SCENARIO)
    return tmp_path


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _one_line_error(err: str, path) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and str(path) in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("target", ["adir", "afile/r.h5"])
def test_run_output_refused_before_simulating(place, target):
    """`-o` an existing directory used to simulate first, then fail with a traceback and leave
    `adir.partial`; under a file it failed with a FileExistsError traceback."""
    before = _listing(place)
    proc = subprocess.run(
        [sys.executable, "-m", "bogiesim", "run", "short.yaml", "-o", target, "--quiet"],
        cwd=place,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    _one_line_error(proc.stderr, target)
    assert proc.stdout == ""  # nothing ran: no status line, no summary
    assert _listing(place) == before


@pytest.mark.parametrize(
    "argv",
    [
        ["geometry", "--out", "{p}/afile"],
        ["geometry", "--out", "{p}/afile/g"],
        ["geometry", "--delta-r", "{p}/dr.csv", "--out", "{p}/afile/g"],
        ["creep", "--out", "{p}/afile"],
        ["analytic", "--out", "{p}/afile/a"],
        ["study", "climb", "--quick", "--out", "{p}/afile"],
        ["study", "fig4b", "--quick", "--out", "{p}/afile/s"],
        ["run", "{p}/short.yaml", "-o", "{p}/afile/deeper/r.h5"],
        ["run", "{p}/short.yaml", "-o", "{p}/adir"],
        # the output is checked before the result files are read (afile is no result file)
        ["plot", "{p}/afile", "--out", "{p}/afile/plots"],
        ["compare", "{p}/afile", "{p}/afile", "--out", "{p}/afile/c"],
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_output_folder_refused(place, argv, capsys):
    (place / "dr.csv").write_text("y_mm,delta_r_mm\n-1,-0.4\n0,0\n1,0.4\n")
    before = _listing(place)
    argv = [a.format(p=place) for a in argv]
    assert main(argv) == 2
    target = argv[argv.index("--out" if "--out" in argv else "-o") + 1]
    _one_line_error(capsys.readouterr().err, target)
    assert _listing(place) == before


def test_study_curving_checks_its_runs_folder(place, capsys):
    """`study curving` writes into OUT/curving_runs: a file there is refused up front."""
    (place / "s").mkdir()
    (place / "s" / "curving_runs").write_text("in the way")
    assert main(["study", "curving", "--quick", "--out", str(place / "s")]) == 2
    _one_line_error(capsys.readouterr().err, place / "s" / "curving_runs")


def test_run_plot_folder_is_checked(place, capsys):
    """`run --plot` draws into <stem>_figures beside the file: checked before simulating."""
    (place / "r_figures").write_text("in the way")
    before = _listing(place)
    assert main(["run", str(place / "short.yaml"), "-o", str(place / "r.h5"), "--plot"]) == 2
    _one_line_error(capsys.readouterr().err, place / "r_figures")
    assert _listing(place) == before
