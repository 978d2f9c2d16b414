"""The first run says that it compiles, and Ctrl-C during that compile ends in one line.

A fresh ``NUMBA_CACHE_DIR`` makes the subprocess a first run. Numba swallows a
KeyboardInterrupt raised inside its compiler (it prints "Exception ignored" tracebacks and
carries on), so ``run`` compiles under a handler that ends the process with exit status 130
before anything is written (issue 9).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "curve_R250.yaml"


@pytest.mark.slow
def test_ctrl_c_during_first_compile(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = tmp_path / "r.h5"
    proc = subprocess.Popen(
        [sys.executable, "-m", "bogiesim", "run", str(SCENARIO), "-o", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    notice = proc.stderr.readline()
    assert notice.startswith("compiling numba kernels (first run only"), notice
    time.sleep(1.0)  # well inside the ~13 s compile
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert stderr.strip().splitlines() == [
        "stopped: interrupted while compiling; nothing was written"
    ]
    assert "Traceback" not in stderr and stdout == ""
    assert list(tmp_path.glob("r.h5*")) == []


@pytest.mark.slow
@pytest.mark.parametrize("command", ["study", "sweep"])
def test_study_and_sweep_compile_once_in_the_parent(tmp_path, command):
    # the same notice and the same one-line stop as 'run', before any worker starts
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = tmp_path / "out"
    if command == "study":
        args = ["study", "fig4b", "--quick", "--out", str(out)]
    else:
        spec = tmp_path / "spec.yaml"
        spec.write_text(f"base: {SCENARIO}\nvary: {{run.speed_kmh: [50, 70]}}\n")
        args = ["sweep", str(spec), "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "bogiesim", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)  # fmt: skip
    notice = proc.stderr.readline()
    assert notice.startswith("compiling numba kernels (first run only"), notice
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert stderr.strip().splitlines() == [
        "stopped: interrupted while compiling; nothing was written"
    ]
    assert not out.exists()
