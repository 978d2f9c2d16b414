"""The one place that holds the numba flags of every kernel.

Kernels are compiled with ``cache=True`` so that a second process starts from
the on-disk cache, and with ``error_model="numpy"``: a float division by zero
gives inf/NaN instead of raising ZeroDivisionError. The Python error model
puts a raise path behind every division, which stops numba from pruning the
reference counting of array arguments; in the contact-search strip loop that
cost 3x (110 ns -> 30 ns per strip, measured). Kernels therefore guard their
own divisions where a zero can occur, and the Python layer validates inputs.
``fastmath`` is off: the contact kernels compare gaps
against zero and take square roots of differences, where reassociation is not
measured safe. Set ``NUMBA_DISABLE_JIT=1`` to run every kernel as plain Python
(the tests do this to check that both paths agree).

numba keys a cached kernel on its own source file only: a kernel that calls (and compiles
in) a function or constant of another file would keep its stale machine code after that file
changed. The caches therefore live in a directory named by the digest of every kernel source
(:func:`kernel_cache_dir`, set as numba's cache directory at import, before any kernel is
decorated): changed sources get a fresh directory, and a process still running old sources
writes only into the old one. Directories of old digests are pruned at import
(:func:`prune_old_kernel_caches`: the two most recent kept, none younger than a day deleted).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import numba
from numba.core.errors import TypingError
from numba.extending import overload

_PACKAGE = Path(__file__).resolve().parent


def kernel_sources() -> list[Path]:
    """Every file whose code or constants numba compiles into the kernels: this module, the
    ``_*_kernel.py`` modules and the ``fields.py`` column maps."""
    return sorted(
        [_PACKAGE / "_numba.py", *_PACKAGE.rglob("_*_kernel.py"), *_PACKAGE.rglob("fields.py")]
    )


def kernel_sources_digest() -> str:
    """SHA-1 of the :func:`kernel_sources` (their paths in the package and their bytes)."""
    h = hashlib.sha1()
    for f in kernel_sources():
        h.update(f.relative_to(_PACKAGE).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def kernel_cache_dir() -> Path:
    """numba's cache directory for kernels compiled from the sources as they are now:
    ``numba-<digest>`` (:func:`kernel_sources_digest`) under ``$NUMBA_CACHE_DIR`` if set,
    else under the package's ``__pycache__`` if it can be written, else under the user's
    cache directory (``$XDG_CACHE_HOME`` or ``~/.cache``, ``bogiesim/``)."""
    name = f"numba-{kernel_sources_digest()[:16]}"
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / name
    pycache = _PACKAGE / "__pycache__"
    if os.access(pycache if pycache.exists() else _PACKAGE, os.W_OK):
        return pycache / name
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return user / "bogiesim" / name


#: old digests' cache directories kept beside the current one, and the time since last use
#: below which none is deleted: a process started on older sources (a long sweep's worker, a
#: second checkout sharing $NUMBA_CACHE_DIR) may still use its directory, and would then
#: recompile (numba recreates a vanished directory; only a write racing the deletion fails)
KEEP_OLD_CACHES = 2
MIN_CACHE_AGE_S = 86400.0


def _last_used(directory: Path) -> float:
    """The latest modification time of ``directory`` and of everything under it [s].

    numba writes its index and code files two levels down (``numba-<digest>/<module>_<hash>/``),
    so the directory's own time tells only when its first subfolder was made."""
    latest = directory.stat().st_mtime
    for root, _dirs, files in os.walk(directory):
        for name in (".", *files):
            try:
                latest = max(latest, os.stat(os.path.join(root, name)).st_mtime)
            except OSError:
                pass
    return latest


def prune_old_kernel_caches(current: Path, now: float | None = None) -> list[Path]:
    """Delete the cache directories of old kernel digests beside ``current``.

    Each edit of a kernel source leaves a directory of several MB behind. Only directories
    named like :func:`kernel_cache_dir`'s (``numba-`` and 16 hex digits) are touched: the
    :data:`KEEP_OLD_CACHES` most recently used stay (:func:`_last_used`: the newest file in
    them), and of the rest only those unused for :data:`MIN_CACHE_AGE_S` go. Errors (a
    read-only or shared directory) are ignored: pruning only saves space. Returns the
    directories deleted.
    """
    now = time.time() if now is None else now
    try:
        old = [
            d
            for d in current.parent.iterdir()
            if d != current and d.is_dir() and re.fullmatch(r"numba-[0-9a-f]{16}", d.name)
        ]
        used = {d: _last_used(d) for d in old}
    except OSError:
        return []
    old.sort(key=used.__getitem__, reverse=True)
    deleted = []
    for d in old[KEEP_OLD_CACHES:]:
        try:
            if now - used[d] >= MIN_CACHE_AGE_S:
                shutil.rmtree(d)
                deleted.append(d)
        except OSError:
            pass
    return deleted


numba.config.CACHE_DIR = str(kernel_cache_dir())
prune_old_kernel_caches(Path(numba.config.CACHE_DIR))

#: numba's options of every kernel (also the ``jit_options`` of a kernel's ``overload``)
JIT_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}

#: decorator for scalar/array kernels: ``@jit``
jit = numba.njit(**JIT_OPTIONS)

#: decorator for small helpers called in hot loops: inlined into the caller at
#: numba-IR level, so that no call boundary makes numba reference-count the
#: array arguments (the contact-search strip loop, measured)
jit_inline = numba.njit(**JIT_OPTIONS, inline="always")


def choose_by_tables(position: int, implementations: dict):
    """A function for kernels that calls, among ``implementations`` (jitted functions of one
    parameter list), the one for the tables passed at ``position``: a NamedTuple whose field
    names are the key. numba makes the choice when it compiles a caller (an ``overload``), so
    a caller compiles only the implementation its tables select; a branch on a value, such as
    a model id, would compile every implementation into every caller. Called from Python (the
    kernels as plain Python, ``NUMBA_DISABLE_JIT=1``) it makes the same choice at each call.

    The implementations are compiled for the caller without their own cache files (they
    would share those of the jitted function, whose Python entry would then load a version
    compiled without one, and crash); the caller's cache holds them.
    """

    def unknown(tables) -> str:
        return (
            f"tables {tables} match no implementation (their fields must be one of "
            f"{list(implementations)})"
        )

    def choose(*args):
        fields = tuple(getattr(args[position], "_fields", ()))
        if fields not in implementations:
            raise TypeError(unknown(type(args[position]).__name__))
        return implementations[fields](*args)

    @overload(choose, jit_options={**JIT_OPTIONS, "cache": False}, strict=False)
    def _implementation(*args):
        fields = tuple(getattr(args[position], "fields", ()))
        if fields not in implementations:
            raise TypingError(unknown(args[position]))
        return implementations[fields].py_func

    return choose


def compiled_entry(dispatcher, args: tuple):
    """The compiled version of ``dispatcher`` for the types of ``args`` (it must have been
    called with such arguments), callable without the dispatcher's type resolution.

    A dispatcher works out the numba type of every argument on every call; for named tuples
    and structured arrays that is done in Python (µs each): the right-hand side's ~20
    arguments cost more than a tenth of its call (issue 11's "not slower", measured). The
    caller must pass arguments of exactly these types every time (nothing checks them).
    Falls back to ``dispatcher`` itself where there is no compiled version (``NUMBA_DISABLE_JIT``)
    or numba's private API (``overloads``, ``entry_point``) has changed.
    """
    try:
        signature = tuple(dispatcher.typeof_pyval(a) for a in args)
        return dispatcher.overloads[signature].entry_point
    except (AttributeError, KeyError, TypeError, ValueError):
        return dispatcher


def is_cached(dispatcher, args: tuple | None = None, *, trailing: bool = False) -> bool:
    """Whether a kernel has an up-to-date compiled version in numba's on-disk cache: one for
    the types of ``args`` if given (a kernel compiled per normal-contact model has one per
    model), else any; with ``trailing``, one whose last parameters have the types of
    ``args`` (the integrators' block loops: the model's records and kernel arguments are
    their last two and the only ones whose types differ between runs).

    Reads numba's cache index (private API: any failure answers False, which only costs a
    needless notice).
    """
    try:
        index = dispatcher._cache._cache_file._load_index()
        if args is None:
            return bool(index)
        signature = tuple(dispatcher.typeof_pyval(a) for a in args)
        if trailing:
            return any(tuple(key[0])[-len(signature) :] == signature for key in index)
        return any(key[0] == signature for key in index)
    except Exception:
        return False


class Version(NamedTuple):
    """A compiled version of a kernel that a command needs (:func:`is_cached`'s arguments)."""

    dispatcher: object
    args: tuple | None = None
    trailing: bool = False


def all_cached(versions) -> bool:
    """Whether every one of ``versions`` (each a :class:`Version`, a pair (dispatcher,
    arguments) or a dispatcher) is in numba's on-disk cache (:func:`is_cached`)."""
    for v in versions:
        v = Version(*v) if isinstance(v, tuple) else Version(v)
        if not is_cached(v.dispatcher, v.args, trailing=v.trailing):
            return False
    return True


def compile_notice(dispatchers, seconds: float, stream=None) -> bool:
    """Print one line before a first run compiles: what happens and about how long.

    ``dispatchers`` are the compiled versions the command calls first (as
    :func:`all_cached`'s); the notice is printed when any of them is not in the cache (a
    first run after install, after a kernel changed, or with another normal-contact model or
    integrator). Returns whether it was printed.
    """
    if all_cached(dispatchers):
        return False
    print(
        f"compiling numba kernels (first run only, about {seconds:.0f} s; cached afterwards)",
        file=stream or sys.stderr,
        flush=True,
    )
    return True


@contextmanager
def exit_on_interrupt(message: str):
    """Inside the block, Ctrl-C or SIGTERM print ``message`` and end the process at once.

    For numba compilation, which swallows a KeyboardInterrupt raised inside it (it surfaces
    as "Exception ignored" tracebacks and the compilation goes on): nothing may be open for
    writing inside the block. Exit status 130 (SIGINT) or 143 (SIGTERM), as a shell reports
    them.
    """

    def stop(signum, frame):
        print(message, file=sys.stderr, flush=True)
        os._exit(128 + signum)

    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
