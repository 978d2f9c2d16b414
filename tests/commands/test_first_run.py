"""The first run says that it compiles, and Ctrl-C during that compile ends in one line.

A fresh ``NUMBA_CACHE_DIR`` makes the subprocess a first run. Numba swallows a
KeyboardInterrupt raised inside its compiler (it prints "Exception ignored" tracebacks and
carries on), so ``run`` compiles under a handler that ends the process with exit status 130
before anything is written (issue 9).
"""

import json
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


#: a short run of the Hertz contact with RKC: a normal model and an integrator that neither
#: the shipped default scenario (kik_piotrowski, BS23) nor each other's warm-up compile
HERTZ_RKC = """extends: {base}
contact: {{normal: hertz}}
run: {{distance_m: 1.5, solver: {{method: RKC}}}}
"""
#: in a second process: which of these combinations the cache holds (bogiesim._numba)
CACHED = r"""
import json, sys
from bogiesim._numba import all_cached
from bogiesim.scenario import load_scenario
from bogiesim.sweep.worker import kernels
text = load_scenario(sys.argv[1]).to_yaml()
combinations = {"hertz RKC": text, "hertz BS23": text.replace("method: RKC", "method: BS23"),
                "kik_piotrowski RKC": text.replace("normal: hertz", "normal: kik_piotrowski")}
print(json.dumps({k: all_cached(kernels("run", [t])) for k, t in combinations.items()}))
"""


def _cache_files(root: Path) -> dict[str, tuple[int, int]]:
    """Every file under ``root``: (modification time [ns], size)."""
    files = (p for p in root.rglob("*") if p.is_file())
    return {str(p): (p.stat().st_mtime_ns, p.stat().st_size) for p in files}


@pytest.mark.slow
def test_the_warm_up_covers_the_normal_model_and_integrator_of_the_cases(tmp_path):
    # issue 12: a sweep's warm-up (the parent's and each worker's, bogiesim.sweep.worker)
    # compiled the shipped default's kernels whatever the cases ran, and the compile notice
    # asked only for "some" version of the integrator. The oracle: numba's on-disk cache
    # itself. After the warm-up for Hertz + RKC (a cold compile here), a run of that
    # combination prints no notice and writes nothing into the cache (every kernel it
    # calls was loaded); the combinations not warmed are reported not cached
    cache = tmp_path / "numba"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    scenario = tmp_path / "hertz_rkc.yaml"
    scenario.write_text(HERTZ_RKC.format(base=SCENARIO.parent / "straight_disturbance.yaml"))
    warm = ("import sys; from bogiesim.scenario import load_scenario; from bogiesim.sweep."
            "worker import kernel_variants, warm_up; warm_up('run', kernel_variants("
            "[load_scenario(sys.argv[1])]))")  # fmt: skip
    subprocess.run([sys.executable, "-c", warm, str(scenario)], env=env, check=True,
                   timeout=900)  # fmt: skip
    before = _cache_files(cache)
    assert before
    run = subprocess.run(
        [sys.executable, "-m", "bogiesim", "run", str(scenario), "-o", str(tmp_path / "r.h5"),
         "--quiet"], capture_output=True, text=True, env=env, timeout=600, check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "compiling numba kernels" not in run.stderr
    assert run.stdout.startswith("completed") and "\nRKC: " in run.stdout
    assert _cache_files(cache) == before  # nothing compiled, nothing rewritten
    cached = subprocess.run([sys.executable, "-c", CACHED, str(scenario)], capture_output=True,
                            text=True, env=env, timeout=600, check=True)  # fmt: skip
    assert json.loads(cached.stdout) == {
        "hertz RKC": True, "hertz BS23": False, "kik_piotrowski RKC": False,
    }  # fmt: skip
