"""The data the package reads at run time ships inside the wheel (pyproject package-data)."""

import fnmatch
from pathlib import Path

import pytest

from bogiesim.resources import DATA_KINDS, data_dir

tomllib = pytest.importorskip("tomllib")  # Python >= 3.11; the package itself does not need it

ROOT = Path(__file__).resolve().parents[1]


def test_every_data_file_is_matched_by_package_data():
    """Each file under bogiesim/data is caught by a package-data glob, so `pip install .` has it.

    (setuptools' globs do not descend into sub-folders by themselves.)
    """
    globs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"
    ]["bogiesim"]
    pkg = ROOT / "src" / "bogiesim"
    for kind in DATA_KINDS:
        files = [
            p for p in data_dir(kind).rglob("*") if p.is_file() and "__pycache__" not in str(p)
        ]
        assert files, kind
        for f in files:
            rel = f"data/{kind}/{f.relative_to(data_dir(kind)).as_posix()}"
            assert any(fnmatch.fnmatch(rel, g) and rel.count("/") == g.count("/") for g in globs), (
                f"{rel} is not shipped (package-data: {globs}) under {pkg}"
            )


def test_shipped_profiles_are_the_repository_ones():
    for name in ("S1002.txt", "UIC60.txt"):
        assert (data_dir("profiles") / name).read_bytes() == (ROOT / "profiles" / name).read_bytes()
