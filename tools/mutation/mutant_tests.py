"""The test command cosmic-ray runs for one mutant (see docs/testing.md, "Mutation testing").

    python mutant_tests.py --tree DIR --base-cache DIR --module src/bogiesim/x/_k.py -- TESTS...

Runs ``pytest -x`` on TESTS inside the scratch tree DIR with a numba cache that cannot hide
the mutant: a fresh copy of the base cache (compiled from the unmutated tree) without the
entries of the mutated module and of every module that imports it, directly or through
others. numba checks a cached function against its own source file only, so a cached caller
in another module would otherwise keep the unmutated compiled callee and the mutant would
look as if it survived. The exit status is pytest's (0: the mutant survived).
"""

from __future__ import annotations

import argparse
import ast
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: a numba cache folder is named <source folder name>_<40 hex digits of its full path>
_CACHE_DIR = re.compile(r"^(?P<folder>.+)_[0-9a-f]{40}$")


def module_name(src: Path, path: Path) -> str:
    """``bogiesim.contact._search_kernel`` for ``src/bogiesim/contact/_search_kernel.py``."""
    rel = path.resolve().relative_to(src.resolve()).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def imports(src: Path, path: Path, known: set[str]) -> set[str]:
    """The project modules that ``path`` imports (``from a.b import c`` counts a.b and a.b.c)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found & known


def dependents(src: Path, mutated: Path) -> set[str]:
    """The mutated module and every project module that imports it, transitively."""
    files = {module_name(src, p): p for p in src.rglob("*.py")}
    users: dict[str, set[str]] = {name: set() for name in files}
    for name, path in files.items():
        for dep in imports(src, path, set(files)):
            users[dep].add(name)
    todo = [module_name(src, mutated)]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(users.get(name, ()))
    return seen


def stale_entry(cache_file: Path, stale: set[str]) -> bool:
    """Whether a cache file (``<folder>_<hash>/<stem>.<function>-<line>.py311.nbi``) belongs
    to one of the ``stale`` modules (matched by source folder and file stem)."""
    m = _CACHE_DIR.match(cache_file.parent.name)
    if not m:
        return True  # unknown layout: drop it, recompiling is always safe
    stem = cache_file.name.split(".", 1)[0]
    return any(name.split(".")[-2:] == [m["folder"], stem] for name in stale)


def fresh_cache(base: Path, stale: set[str], dest: Path) -> int:
    """Copy the base cache into ``dest`` without the stale modules' entries; returns how
    many files were dropped."""
    dropped = 0
    for f in base.rglob("*"):
        if not f.is_file():
            continue
        if stale_entry(f, stale):
            dropped += 1
            continue
        target = dest / f.relative_to(base)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, target)
    return dropped


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", type=Path, required=True, help="scratch copy of the repository")
    ap.add_argument(
        "--base-cache", type=Path, required=True, help="numba cache of the unmutated tree"
    )
    ap.add_argument("--module", type=Path, required=True, help="mutated file, relative to --tree")
    ap.add_argument("tests", nargs="+", help="pytest arguments (test files)")
    args = ap.parse_args(argv)
    tree = args.tree.resolve()
    src = tree / "src"
    stale = dependents(src, tree / args.module)
    scratch = tree / ".mutation" / "caches"  # inside the tree: removed with it after a kill
    scratch.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="numba-", dir=scratch) as cache:
        fresh_cache(args.base_cache, stale, Path(cache))
        env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=cache)
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *args.tests]
        return subprocess.call(cmd, cwd=tree, env=env)


if __name__ == "__main__":
    sys.exit(main())
