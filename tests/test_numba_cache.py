"""Kernel caches follow their sources across files (bogiesim._numba.kernel_cache_dir).

numba invalidates a cached kernel only when its own file changes; a change in a function it
calls from another file (or in a column constant of a fields.py) left the caller's stale
machine code in the cache, and a run computed with the old code. Found 2026-12-15, when an
edited pressure rule in _strips_kernel.py did not reach the wheel-contact kernel. The caches
now live in a directory named by the digest of every kernel source.
"""

from __future__ import annotations

import ast

import numba

from bogiesim import _numba


def _tree(root):
    (root / "contact").mkdir()
    (root / "_numba.py").write_text("# flags\n")
    (root / "contact" / "_a_kernel.py").write_text("X = 1\n")
    (root / "contact" / "fields.py").write_text("C = 0\n")
    (root / "contact" / "plain.py").write_text("y = 2\n")


def test_the_cache_directory_changes_with_any_kernel_source(tmp_path, monkeypatch):
    _tree(tmp_path)
    monkeypatch.setattr(_numba, "_PACKAGE", tmp_path)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    first = _numba.kernel_cache_dir()
    assert first.parent == tmp_path / "__pycache__"  # writable: beside the sources
    assert _numba.kernel_cache_dir() == first  # the same sources, the same caches
    (tmp_path / "contact" / "plain.py").write_text("y = 3\n")  # not compiled by numba
    assert _numba.kernel_cache_dir() == first
    seen = {first}
    for changed in ("contact/_a_kernel.py", "contact/fields.py", "_numba.py"):
        (tmp_path / changed).write_text((tmp_path / changed).read_text() + "# edit\n")
        now = _numba.kernel_cache_dir()
        assert now not in seen, changed  # every kernel's cache starts afresh
        seen.add(now)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "user"))
    assert _numba.kernel_cache_dir().parent == tmp_path / "user"  # the user's choice, keyed


def test_every_module_a_kernel_imports_is_hashed():
    """The digest covers each bogiesim module a kernel file imports (its functions and
    constants are compiled into the kernel), so none can go stale unnoticed."""
    hashed = set(_numba.kernel_sources())
    kernels = [f for f in hashed if f.name.startswith("_") and f.name.endswith("_kernel.py")]
    assert len(kernels) >= 10
    for f in kernels:
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("bogiesim"):
                path = _numba._PACKAGE.joinpath(*node.module.split(".")[1:]).with_suffix(".py")
                assert path in hashed, (f.name, node.module)


def test_numba_caches_into_the_digest_directory():
    from bogiesim.contact._hertz_kernel import hertz_from_penetration

    assert numba.config.CACHE_DIR == str(_numba.kernel_cache_dir())
    assert hertz_from_penetration._cache._cache_path.startswith(numba.config.CACHE_DIR)


def test_old_digest_directories_are_pruned_but_recent_ones_kept(tmp_path):
    """Each kernel edit leaves a cache directory behind; pruning keeps the current one, the
    two most recent old ones and any younger than a day (a running process may use it), and
    touches nothing not named like a digest directory."""
    import os

    now = 1.0e9
    day = _numba.MIN_CACHE_AGE_S
    current = tmp_path / "numba-00000000000000aa"
    ages = {"01": 0.1, "02": 2, "03": 3, "04": 4, "05": 0.5}  # days since last modified
    for d in [current, *(tmp_path / f"numba-00000000000000{k}" for k in ages)]:
        d.mkdir()
        (d / "k.nbi").write_text("x")
    for k, age in ages.items():
        d = tmp_path / f"numba-00000000000000{k}"
        for path in (d / "k.nbi", d):
            os.utime(path, (now - age * day,) * 2)
    (tmp_path / "numba-notadigest").mkdir()
    (tmp_path / "other").mkdir()
    deleted = _numba.prune_old_kernel_caches(current, now=now)
    # newest old ones: 01 (0.1 d) and 05 (0.5 d) kept; 02, 03, 04 are older than a day
    assert sorted(d.name[-2:] for d in deleted) == ["02", "03", "04"]
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ["numba-0000000000000001", "numba-0000000000000005",
                    "numba-00000000000000aa", "numba-notadigest", "other"]  # fmt: skip
    assert (current / "k.nbi").exists()


def test_a_young_old_directory_beyond_the_kept_two_stays(tmp_path):
    """Beyond the two most recent, a directory younger than MIN_CACHE_AGE_S is not deleted."""
    import os

    now = 1.0e9
    current = tmp_path / "numba-0000000000000000"
    current.mkdir()
    for i, age_s in enumerate((10.0, 20.0, 30.0)):
        d = tmp_path / f"numba-000000000000000{i + 1}"
        d.mkdir()
        os.utime(d, (now - age_s,) * 2)
    assert _numba.prune_old_kernel_caches(current, now=now) == []
    assert len(list(tmp_path.iterdir())) == 4


def test_is_cached_answers_for_the_types_of_given_arguments():
    """A kernel compiled once per normal-contact model has one cached version per model: the
    compile notice asks for the one a run needs (bogiesim.sweep.worker.run_kernels)."""
    import numpy as np

    from bogiesim.contact._hertz_kernel import hertz_from_penetration
    from bogiesim.contact.hertz import hertz_table

    args = (2e-5, 1.0, 5.0, 1.15e11, hertz_table())
    hertz_from_penetration(*args)  # compiled or loaded: in the cache now
    assert _numba.is_cached(hertz_from_penetration)
    assert _numba.is_cached(hertz_from_penetration, args)
    never = (np.int8(1), *args[1:])  # a signature no caller compiles
    assert not _numba.is_cached(hertz_from_penetration, never)


def test_a_directory_is_judged_by_its_newest_file(tmp_path):
    """numba writes two levels down, so a digest directory made days ago may hold an index
    written a minute ago (a second checkout sharing the cache still uses it): found in review,
    such a directory was deleted when its own time was the test. It must stay."""
    import os

    now = 1.0e9
    day = _numba.MIN_CACHE_AGE_S
    current = tmp_path / "numba-0000000000000000"
    current.mkdir()
    dirs = [tmp_path / f"numba-000000000000000{i}" for i in (1, 2, 3)]
    for i, d in enumerate(dirs):
        (d / "contact_abc").mkdir(parents=True)
        index = d / "contact_abc" / "k.nbi"
        index.write_text("x")
        for path in (index, d / "contact_abc", d):
            os.utime(path, (now - (5 + i) * day,) * 2)  # all old: 5, 6, 7 days
    in_use = dirs[2] / "contact_abc" / "k.nbi"
    os.utime(in_use, (now - 60.0,) * 2)  # the oldest directory's index written a minute ago
    deleted = _numba.prune_old_kernel_caches(current, now=now)
    # kept: the one in use (newest by its file) and the next most recent (1); deleted: 2
    assert deleted == [dirs[1]]
    assert dirs[2].exists() and dirs[0].exists()


def test_is_cached_matches_the_last_arguments_alone_when_asked():
    """The integrators' block loops are asked for by their last arguments only (the model's
    records and kernel arguments, bogiesim.sweep.worker.run_kernels): a version whose last
    parameters have those types counts, one for other types does not."""
    import numpy as np

    from bogiesim.contact._hertz_kernel import hertz_from_penetration
    from bogiesim.contact.hertz import hertz_table
    from bogiesim.contact.strips import local_strip_tables

    args = (2e-5, 1.0, 5.0, 1.15e11, hertz_table())
    hertz_from_penetration(*args)  # compiled or loaded: in the cache now
    assert _numba.is_cached(hertz_from_penetration, args[-2:], trailing=True)
    assert _numba.is_cached(hertz_from_penetration, args[-1:], trailing=True)
    assert not _numba.is_cached(hertz_from_penetration, (local_strip_tables(),), trailing=True)
    assert not _numba.is_cached(hertz_from_penetration, (np.int8(1), args[-1]), trailing=True)
    assert not _numba.is_cached(hertz_from_penetration, args[-2:])  # not the whole signature
    versions = [_numba.Version(hertz_from_penetration, args[-1:], trailing=True),
                (hertz_from_penetration, args)]  # fmt: skip
    assert _numba.all_cached(versions)
    assert not _numba.all_cached([*versions, (hertz_from_penetration, (np.int8(1), *args[1:]))])
