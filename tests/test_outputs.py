"""Output-path checks (bogiesim.outputs): refused paths name the option and the path, and
the checks never create anything."""

from __future__ import annotations

import os

import pytest

from bogiesim.outputs import OutputPathError, check_output_file, check_output_folder

AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0
ROOT_REASON = "running as root: permission bits do not stop root from writing"


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_writable_paths_pass_and_nothing_is_created(tmp_path):
    (tmp_path / "old.h5").write_bytes(b"x")
    before = _listing(tmp_path)
    assert check_output_file(tmp_path / "new" / "deeper" / "r.h5") == tmp_path / "new/deeper/r.h5"
    check_output_file(tmp_path / "old.h5")  # an existing file is replaced at the end of a run
    check_output_folder(tmp_path / "figures" / "run1")
    check_output_folder(tmp_path)
    assert _listing(tmp_path) == before


def test_relative_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    check_output_file("r.h5")
    check_output_folder("out/plots")
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("make", ["file under a file", "existing directory"])
def test_result_file_refused(tmp_path, make):
    (tmp_path / "afile").write_text("not a folder")
    (tmp_path / "adir").mkdir()
    path = tmp_path / ("afile/deeper/r.h5" if make == "file under a file" else "adir")
    before = _listing(tmp_path)
    with pytest.raises(OutputPathError) as info:
        check_output_file(path, "-o")
    text = str(info.value)
    assert text.startswith(f"-o {path}: ") and "\n" not in text
    assert (
        "is a file, not a folder" if make == "file under a file" else "existing directory"
    ) in text
    assert _listing(tmp_path) == before


@pytest.mark.parametrize("sub", ["afile", "afile/figures"])
def test_folder_refused_when_it_or_a_parent_is_a_file(tmp_path, sub):
    (tmp_path / "afile").write_text("not a folder")
    with pytest.raises(OutputPathError, match=f"--out {tmp_path / sub}: .*not a folder"):
        check_output_folder(tmp_path / sub, "--out")
    assert _listing(tmp_path) == ["afile"]


@pytest.mark.skipif(AS_ROOT, reason=ROOT_REASON)
def test_read_only_folder_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputPathError, match="no permission"):
            check_output_file(ro / "r.h5", "-o")
        with pytest.raises(OutputPathError, match="no permission"):
            check_output_folder(ro, "--out")
        with pytest.raises(OutputPathError, match="no permission"):
            check_output_folder(ro / "sub", "--out")
    finally:
        ro.chmod(0o755)


def test_output_path_error_is_a_value_error():
    """The command line turns ValueError into a one-line error with exit status 2."""
    assert issubclass(OutputPathError, ValueError)
