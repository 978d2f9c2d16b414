"""Reading the text input files (scenarios, profiles, tables) with errors that name the file.

Every input file of bogiesim is UTF-8 text (a UTF-8 byte-order mark is accepted and
dropped). A file that cannot be read, a binary file or text in another encoding (UTF-16, as
some Windows editors save) is a :class:`TextFileError` naming the file, and the line where
it can be told, instead of Python's bare ``'utf-8' codec can't decode ...``.
"""

from __future__ import annotations

import codecs
from pathlib import Path


class TextFileError(ValueError):
    """An input file that is not readable UTF-8 text.

    Attributes: ``path``, ``line`` (1-based, or None) and ``problem`` (without the location);
    the message is ``PATH[:LINE]: problem``.
    """

    def __init__(self, path: Path, problem: str, line: int | None = None):
        self.path = Path(path)
        self.problem = problem
        self.line = line
        where = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{where}: {problem}")


def read_text(path: str | Path) -> str:
    """The content of the UTF-8 text file ``path`` (newlines as ``\\n``); raises
    :class:`TextFileError`."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TextFileError(path, f"cannot read the file ({exc.strerror or exc})") from None
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise TextFileError(path, "is UTF-16 text; save it as UTF-8")
    if b"\x00" in data:
        line = data[: data.index(b"\x00")].count(b"\n") + 1
        raise TextFileError(path, "is a binary file (or UTF-16 text), not UTF-8 text", line)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise TextFileError(
            path,
            f"is not UTF-8 text (byte 0x{data[exc.start]:02x} cannot be decoded); save it as UTF-8",
            line,
        ) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")  # universal newlines, as open()
