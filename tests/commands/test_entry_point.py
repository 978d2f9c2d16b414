"""The installed ``bogiesim`` console script works, ``--help`` of every subcommand included.

The script is what ``pip install`` puts on the PATH (``[project.scripts]`` in
pyproject.toml); it runs ``bogiesim.cli:main`` without ``python -m``, in a fresh interpreter
where nothing else may have imported ``importlib.util`` (the bug of issue 9: ``cli.py``
imported ``importlib`` and used ``importlib.util``).
"""

import shutil
import subprocess
import sys

import pytest

from bogiesim.cli import COMMANDS

SCRIPT = shutil.which("bogiesim")


def _run(args: list[str]) -> subprocess.CompletedProcess:
    if SCRIPT is None:
        pytest.fail("the 'bogiesim' script is not on the PATH: install with pip install -e .")
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, timeout=120)


def test_script_help_lists_every_command():
    proc = _run(["--help"])
    assert proc.returncode == 0, proc.stderr
    for name in COMMANDS:
        assert name in proc.stdout


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_script_subcommand_help(command):
    proc = _run([command, "--help"])
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage:") and command in proc.stdout.splitlines()[0]
    assert "Traceback" not in proc.stderr


def test_cli_does_not_rely_on_importlib_util_imported_elsewhere():
    code = (
        "import sys, importlib\n"
        "sys.modules.pop('importlib.util', None)\n"
        "importlib.__dict__.pop('util', None)\n"
        "from bogiesim.cli import main\n"
        "sys.exit(main(['run', '--help']))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
