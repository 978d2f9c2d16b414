"""Checks that a command's output path can be written, made before any work is done.

A command calls :func:`check_output_file` (one result file, e.g. ``run -o``) or
:func:`check_output_folder` (a folder of figures and tables, ``--out``) on its output paths
before it loads or computes anything heavy, so that a path under a file, an existing
directory given as a file name, or a folder without write permission stops the command at
once with one line naming the path, and nothing is created. The checks create nothing:
folders are made later by the command, once its inputs are valid.
"""

from __future__ import annotations

import os
from pathlib import Path


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option and the path."""


def _nearest_existing(path: Path) -> Path:
    """``path`` or its closest ancestor that exists (``.`` for a relative path)."""
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _check_can_create_in(folder: Path, option: str, path: Path) -> None:
    """``path`` (a file or folder to be made) can be created below ``folder``: the
    closest existing ancestor is a folder we may write into."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        raise OutputPathError(f"{option} {path}: cannot create it, {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {path}: no permission to write in the folder {base}")


def check_output_file(path: str | Path, option: str = "-o") -> Path:
    """Check that the result file ``path`` can be written (it or its folders created, an
    existing file replaced); returns it as a Path.

    Raises :class:`OutputPathError` naming ``option`` and ``path`` when the path is an
    existing directory, lies under a regular file, or its folder is not writable.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(
            f"{option} {path}: is an existing directory; give a file name, e.g. "
            f"{path / 'result.h5'}"
        )
    _check_can_create_in(path.parent, option, path)
    return path


def check_output_folder(path: str | Path, option: str = "--out") -> Path:
    """Check that the output folder ``path`` exists and is writable or can be created;
    returns it as a Path.

    Raises :class:`OutputPathError` naming ``option`` and ``path`` when it is a file, lies
    under a file, or is not writable.
    """
    path = Path(path)
    if os.path.lexists(path) and not path.is_dir():
        raise OutputPathError(f"{option} {path}: is a file, not a folder")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputPathError(f"{option} {path}: no permission to write in this folder")
        return path
    _check_can_create_in(path.parent, option, path)
    return path
