"""Workers die with their parent (issue 16): ``study`` stopped by SIGTERM or killed by
SIGKILL while its cases run leaves no process behind (checked in /proc)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

#: seconds after the parent's end within which every worker must be gone: SIGKILL from the
#: kernel (PR_SET_PDEATHSIG) is immediate, a clean close of the cluster takes ~1-2 s
GRACE = 10.0


def _children() -> dict[int, int]:
    """pid -> parent pid of every process."""
    out = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            out[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def descendants(pid: int) -> set[int]:
    parents = _children()
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parents.items() if pp == p}
        todo += list(kids - found)
        found |= kids
    return found


def alive(pid: int) -> bool:
    """Running (a zombie has ended; its parent just has not reaped it yet)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_stopping_the_study_leaves_no_worker(tmp_path, sig):
    # the full fig4b (44 cases, tens of seconds on 2 workers) so that it is surely running
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "bogiesim", "study", "fig4b", "--workers", "2", "--out",
         str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        workers: set[int] = set()
        while time.monotonic() < deadline and proc.poll() is None:
            # two worker processes (python, spawned) and the resource tracker
            workers = descendants(proc.pid)
            if len(workers) >= 3:
                break
            time.sleep(0.2)
        time.sleep(2.0)  # let the cases start on the workers
        workers = descendants(proc.pid)
        assert proc.poll() is None and len(workers) >= 2, "the study was not running"
        proc.send_signal(sig)
        proc.wait(60)
        deadline = time.monotonic() + GRACE
        while time.monotonic() < deadline and any(alive(p) for p in workers):
            time.sleep(0.2)
        left = [p for p in workers if alive(p)]
        assert not left, f"processes left behind: {left}"
        if sig == signal.SIGTERM:
            assert proc.returncode == 130
            assert b"stopped: terminated by signal SIGTERM" in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
