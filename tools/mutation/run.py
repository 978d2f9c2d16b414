"""Mutation testing of the physics modules with cosmic-ray (docs/testing.md).

    nice -n 19 python tools/mutation/run.py [--ref REF] [--modules M ...] [--sample N]
                                            [--out docs/mutation/DATE.md]

For each module of ``tools/mutation/config.toml``: a scratch copy of the repository at REF
(default: the working tree), ``cosmic-ray init``, the planned operators only, a seeded random
sample of the mutants, ``cosmic-ray exec`` one mutant at a time with the module's tests
(``mutant_tests.py``: fresh numba cache per mutant, ``pytest -x``, cosmic-ray's timeout), then
a Markdown report: the score per module and pooled with its 95 % confidence interval, every
surviving mutant, and the equivalent mutants of ``tools/mutation/equivalent.toml`` with the
reason for each. The score counts a mutant killed when a test fails or it times out, and
leaves the equivalent mutants out: killed / (killed + surviving non-equivalent).

``--report-only`` rewrites the report from the sessions of an earlier run (after adding
equivalent mutants to equivalent.toml, say).
"""

from __future__ import annotations

import argparse
import ast
import datetime as dt
import math
import random
import re
import shutil
import sqlite3
import subprocess
import sys
import tarfile
from dataclasses import dataclass, field
from pathlib import Path

import tomllib
from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]


@dataclass
class Module:
    """One module under mutation and the tests that exercise it."""

    path: str  # relative to the repository, e.g. src/bogiesim/contact/_search_kernel.py
    tests: list[str]
    sample: int
    functions: list[str] = field(default_factory=list)  # only mutants inside these (if any)

    @property
    def key(self) -> str:
        return self.path.removeprefix("src/bogiesim/").removesuffix(".py").replace("/", ".")


def load_config(path: Path) -> tuple[dict, list[Module]]:
    cfg = tomllib.loads(path.read_text(encoding="utf-8"))
    run = cfg["run"]
    mods = [
        Module(
            path=name,
            tests=list(m["tests"]),
            sample=int(m.get("sample", run["sample"])),
            functions=list(m.get("functions", [])),
        )
        for name, m in cfg["modules"].items()
    ]
    return cfg, mods


def git(*args: str, cwd: Path = REPO) -> str:
    return subprocess.run(
        ["git", *args], cwd=cwd, check=True, capture_output=True, text=True
    ).stdout


def prepare_tree(ref: str | None, dest: Path) -> str:
    """Copy the repository at ``ref`` (None: the working tree, uncommitted files included)
    into ``dest``; returns a description of what was copied."""
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    if ref is None:
        for name in git("ls-files", "-co", "--exclude-standard").splitlines():
            src = REPO / name
            if src.is_file():
                (dest / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dest / name)
        head = git("rev-parse", "--short", "HEAD").strip()
        dirty = " + uncommitted changes" if git("status", "--porcelain").strip() else ""
        return f"working tree at {head}{dirty}"
    archive = dest / ".ref.tar"
    with archive.open("wb") as fh:
        subprocess.run(["git", "archive", "--format=tar", ref], cwd=REPO, check=True, stdout=fh)
    with tarfile.open(archive) as tar:
        tar.extractall(dest, filter="data")
    archive.unlink()
    return f"commit {git('rev-parse', '--short', ref).strip()} ({ref})"


def existing_tests(tree: Path, tests: list[str]) -> list[str]:
    """The mapped test files that exist in this tree (an older commit lacks the new ones)."""
    return [t for t in tests if (tree / t.split("::")[0]).exists()]


def warm_up(tree: Path, base_cache: Path, tests: list[str]) -> None:
    """Run every mapped test once on the unmutated tree: it must pass (a red baseline makes
    every mutant look killed), and it fills the base numba cache."""
    env = {"PYTHONPATH": str(tree / "src"), "NUMBA_CACHE_DIR": str(base_cache)}
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests]
    res = subprocess.run(cmd, cwd=tree, env=_env(env), capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"the unmutated tree fails its mapped tests:\n{res.stdout[-3000:]}")


def _env(extra: dict[str, str]) -> dict[str, str]:
    import os

    return {**os.environ, **extra}


def function_lines(path: Path, names: list[str]) -> list[tuple[int, int]]:
    """Line ranges of the named top-level functions of a module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    spans = [
        (n.lineno, n.end_lineno or n.lineno)
        for n in tree.body
        if isinstance(n, ast.FunctionDef) and n.name in names
    ]
    missing = set(names) - {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    if missing:
        sys.exit(f"{path}: no function {', '.join(sorted(missing))}")
    return spans


def select(db: WorkDB, mod: Module, tree: Path, include: list[str], seed: int) -> tuple[int, int]:
    """Mark every mutant outside the planned operators (and functions) and outside the seeded
    sample as skipped. Returns (planned mutants, sampled mutants)."""
    planned_op = re.compile("|".join(f"(?:{p})$" for p in include))
    spans = function_lines(tree / mod.path, mod.functions) if mod.functions else None
    planned, other = [], []
    for item in db.pending_work_items:
        (m,) = item.mutations
        line = m.start_pos[0]
        in_scope = spans is None or any(a <= line <= b for a, b in spans)
        (planned if planned_op.match(m.operator_name) and in_scope else other).append(item)
    planned.sort(key=lambda it: (it.mutations[0].start_pos, it.mutations[0].operator_name,
                                 it.mutations[0].occurrence))  # fmt: skip
    rng = random.Random(f"{seed}:{mod.key}")
    chosen = set(id(it) for it in rng.sample(planned, min(mod.sample, len(planned))))
    skip = [it.job_id for it in other] + [it.job_id for it in planned if id(it) not in chosen]
    db.set_multiple_results(skip, WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                             output="not sampled"))  # fmt: skip
    return len(planned), len(chosen)


def retest_survivors(args, modules, run, tree, base_cache, meta_file, out) -> int:
    """Replace the scratch tree's tests with those of ``--ref`` and run the survivors again."""
    fresh = tree.parent / "retest"
    desc = prepare_tree(args.ref, fresh)
    changed = [
        str(p.relative_to(fresh))
        for p in (fresh / "src").rglob("*.py")
        if not (tree / p.relative_to(fresh)).exists()
        or (tree / p.relative_to(fresh)).read_bytes() != p.read_bytes()
    ]
    if changed:
        sys.exit(f"the sources changed since the run ({', '.join(changed)}): start a new run")
    shutil.rmtree(tree / "tests")
    shutil.copytree(fresh / "tests", tree / "tests")
    shutil.rmtree(fresh)
    shutil.rmtree(base_cache, ignore_errors=True)
    meta = tomllib.loads(meta_file.read_text(encoding="utf-8"))
    modules = [m for m in modules if m.key in meta["counts"]]
    tests = sorted({t for m in modules for t in existing_tests(tree, m.tests)})
    print(f"survivors retested with the tests of {desc}: warm-up of {len(tests)} files", flush=True)
    warm_up(tree, base_cache, tests)
    for mod in modules:
        cfg_file = session_config(tree, mod, float(run["timeout_s"]), base_cache)
        session = tree / ".mutation" / f"{mod.key}.sqlite"
        with sqlite3.connect(session) as con:
            n = con.execute("DELETE FROM work_results WHERE test_outcome = 'SURVIVED'").rowcount
        print(f"{mod.key}: {n} survivors again", flush=True)
        if n:
            subprocess.run(["cosmic-ray", "exec", str(cfg_file), str(session)], cwd=tree,
                           check=True)  # fmt: skip
    tree_desc = f"{meta['tree']}; its survivors run again with the tests of {desc}"
    meta_file.write_text(
        f'tree = "{tree_desc}"\nseed = {meta["seed"]}\n'
        + "".join(f'counts."{k}" = [{a}, {b}]\n' for k, (a, b) in meta["counts"].items()),
        encoding="utf-8",
    )
    report_argv = ["--report-only", "--workdir", str(tree.parent), "--out", str(out)]
    return main(report_argv, command=" ".join(sys.argv[1:]))  # the report names this command


def cap_sample(db: WorkDB, planned: int, sample: int) -> tuple[int, int]:
    """On resume: skip pending mutants beyond ``sample`` (done + pending). Returns (planned,
    sampled)."""
    done = sum(1 for _, r in db.completed_work_items if r.worker_outcome != WorkerOutcome.SKIPPED)
    pending = list(db.pending_work_items)  # in random order
    keep = max(0, sample - done)
    db.set_multiple_results([it.job_id for it in pending[keep:]],
                            WorkResult(worker_outcome=WorkerOutcome.SKIPPED,
                                       output="not sampled (resume)"))  # fmt: skip
    return planned, done + min(keep, len(pending))


def session_config(tree: Path, mod: Module, timeout: float, base_cache: Path) -> Path:
    tests = " ".join(existing_tests(tree, mod.tests))
    helper = tree / ".mutation" / "mutant_tests.py"
    command = (
        f"{sys.executable} {helper} --tree {tree} --base-cache {base_cache} "
        f"--module {mod.path} -- {tests}"
    )
    cfg = tree / ".mutation" / f"{mod.key}.toml"
    cfg.write_text(
        "[cosmic-ray]\n"
        f'module-path = "{mod.path}"\n'
        f"timeout = {timeout}\n"
        "excluded-modules = []\n"
        f'test-command = "{command}"\n'
        "[cosmic-ray.distributor]\n"
        'name = "local"\n',
        encoding="utf-8",
    )
    return cfg


@dataclass
class Outcome:
    module: str
    planned: int
    sampled: int
    killed: int = 0
    timeouts: int = 0
    incompetent: int = 0
    survivors: list[tuple[str, str]] = field(default_factory=list)  # (diff, key)
    equivalent: list[tuple[str, str]] = field(default_factory=list)  # (diff, reason)

    @property
    def scored(self) -> int:
        return self.killed + len(self.survivors)


def diff_key(diff: str) -> tuple[str, str]:
    """(original line, mutated line) of a one-line mutant's diff, stripped."""
    old = [
        ln[1:].strip()
        for ln in diff.splitlines()
        if ln.startswith("-") and not ln.startswith("---")
    ]
    new = [
        ln[1:].strip()
        for ln in diff.splitlines()
        if ln.startswith("+") and not ln.startswith("+++")
    ]
    return " / ".join(old), " / ".join(new)


def load_equivalent(path: Path) -> dict[tuple[str, str, str], str]:
    """Equivalent mutants: (module key, original line, mutated line) -> reason."""
    if not path.exists():
        return {}
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return {(e["module"], e["original"], e["mutated"]): e["reason"] for e in data.get("mutant", [])}


def collect(session: Path, mod: Module, planned: int, sampled: int, equivalent: dict) -> Outcome:
    out = Outcome(mod.key, planned, sampled)
    with use_db(str(session), WorkDB.Mode.open) as db:
        for _item, result in db.completed_work_items:
            if result.worker_outcome == WorkerOutcome.SKIPPED:
                continue
            if result.worker_outcome != WorkerOutcome.NORMAL:
                out.incompetent += 1
                continue
            diff = result.diff or ""
            if result.test_outcome == TestOutcome.KILLED:
                out.killed += 1
                out.timeouts += result.output == "timeout"
            elif result.test_outcome == TestOutcome.SURVIVED:
                old, new = diff_key(diff)
                reason = equivalent.get((mod.key, old, new))
                if reason:
                    out.equivalent.append((diff, reason))
                else:
                    out.survivors.append((diff, f"{old} -> {new}"))
            else:
                out.incompetent += 1
    return out


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k/n."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def _pct(x: float) -> str:
    return "–" if math.isnan(x) else f"{100 * x:.0f} %"


def group_table(outcomes: list[Outcome], groups: dict[str, list[str]]) -> list[str]:
    """The score of each module group of the config (the issue's goal is per group), pooled
    over its modules in the report, with its 95 % interval."""
    by_key = {o.module: o for o in outcomes}
    rows = []
    for name, keys in groups.items():
        members = [by_key[k] for k in keys if k in by_key]
        if not members:
            continue
        k = sum(o.killed for o in members)
        n = sum(o.scored for o in members)
        lo, hi = wilson(k, n)
        score = k / n if n else math.nan
        rows.append(
            f"| {name} | {', '.join(f'`{o.module}`' for o in members)} | {k} | {n - k} | "
            f"{sum(len(o.equivalent) for o in members)} | {_pct(score)} | "
            f"{_pct(lo)} – {_pct(hi)} |"
        )
    if not rows:
        return []
    return [
        "| group | modules | killed | survived | equivalent | score | 95 % interval |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
    ]


def report(outcomes: list[Outcome], meta: dict) -> str:
    lines = [
        f"# Mutation testing, {meta['date']}",
        "",
        f"- tree: {meta['tree']}",
        f"- tool: cosmic-ray {meta['cr_version']}, `{meta['command']}`",
        f"- operators: {', '.join(meta['include'])}",
        f"- sample: seeded random sample per module (seed {meta['seed']}), one mutant at a "
        f"time, fresh numba cache per mutant, timeout {meta['timeout']:g} s per mutant "
        "(a timeout counts as killed)",
        "- score = killed / (killed + surviving non-equivalent); 95 % Wilson interval of "
        "the sample",
        "",
        "| module | planned mutants | sampled | killed (timeouts) | survived | equivalent "
        "| incompetent | score | 95 % interval |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    tot_k = tot_n = 0
    for o in outcomes:
        lo, hi = wilson(o.killed, o.scored)
        score = o.killed / o.scored if o.scored else math.nan
        lines.append(
            f"| `{o.module}` | {o.planned} | {o.sampled} | {o.killed} ({o.timeouts}) | "
            f"{len(o.survivors)} | {len(o.equivalent)} | {o.incompetent} | {_pct(score)} | "
            f"{_pct(lo)} – {_pct(hi)} |"
        )
        tot_k += o.killed
        tot_n += o.scored
    lo, hi = wilson(tot_k, tot_n)
    pooled = tot_k / tot_n if tot_n else math.nan
    lines += [
        f"| **all** | | {sum(o.sampled for o in outcomes)} | {tot_k} | "
        f"{sum(len(o.survivors) for o in outcomes)} | {sum(len(o.equivalent) for o in outcomes)}"
        f" | {sum(o.incompetent for o in outcomes)} | **{_pct(pooled)}** | "
        f"{_pct(lo)} – {_pct(hi)} |",
        "",
    ]
    lines += group_table(outcomes, meta.get("groups", {}))
    lines += ["## Surviving mutants", ""]
    for o in outcomes:
        for diff, key in o.survivors:
            lines += [f"### `{o.module}`: `{key}`", "", "```diff", diff.strip(), "```", ""]
    if not any(o.survivors for o in outcomes):
        lines += ["None.", ""]
    lines += ["## Equivalent mutants (tools/mutation/equivalent.toml)", ""]
    for o in outcomes:
        for diff, reason in o.equivalent:
            old, new = diff_key(diff)
            lines += [f"- `{o.module}`: `{old}` → `{new}`: {reason}"]
    if not any(o.equivalent for o in outcomes):
        lines += ["None."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None, command: str | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=HERE / "config.toml")
    ap.add_argument("--ref", help="git commit to test (default: the working tree)")
    ap.add_argument("--modules", nargs="*", help="module keys, e.g. contact._search_kernel")
    ap.add_argument("--sample", type=int, help="mutants per module (overrides the config)")
    ap.add_argument("--workdir", type=Path, help="scratch folder (default /tmp/bogiesim-mutation)")
    ap.add_argument("--out", type=Path, help="report file (default docs/mutation/<date>.md)")
    ap.add_argument("--report-only", action="store_true", help="rewrite the report only")
    ap.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --workdir (its tree and sessions); --sample then caps each "
        "module's sample (cosmic-ray runs the pending mutants in random order, so the ones "
        "done are a random subset of the sample)",
    )
    ap.add_argument(
        "--retest-survivors",
        action="store_true",
        help="run the surviving mutants of the run in --workdir again with the tests of --ref "
        "(default: the working tree); the sources must be unchanged. Killed mutants stay "
        "killed: tests are only ever added",
    )
    args = ap.parse_args(argv)

    cfg, modules = load_config(args.config)
    run = cfg["run"]
    if args.modules:
        unknown = set(args.modules) - {m.key for m in modules}
        if unknown:
            sys.exit(f"unknown modules {sorted(unknown)}; valid: {[m.key for m in modules]}")
        modules = [m for m in modules if m.key in args.modules]
    if args.sample is not None:
        for m in modules:
            m.sample = args.sample
    work = (args.workdir or Path("/tmp/bogiesim-mutation")).resolve()
    tree = work / "tree"
    base_cache = work / "numba-base"
    meta_file = work / "meta.toml"
    today = dt.date.today().isoformat()
    out = args.out or REPO / "docs" / "mutation" / f"{today}.md"

    if args.retest_survivors:
        return retest_survivors(args, modules, run, tree, base_cache, meta_file, out)
    if not args.report_only:
        if args.resume:
            meta = tomllib.loads(meta_file.read_text(encoding="utf-8"))
            desc, counts = meta["tree"], {k: tuple(v) for k, v in meta["counts"].items()}
        else:
            desc, counts = prepare_tree(args.ref, tree), {}
            (tree / ".mutation").mkdir()
            shutil.copy2(HERE / "mutant_tests.py", tree / ".mutation" / "mutant_tests.py")
        modules = [m for m in modules if (tree / m.path).exists()]
        if not args.resume:
            tests = sorted({t for m in modules for t in existing_tests(tree, m.tests)})
            print(f"{desc}: warm-up run of {len(tests)} test files", flush=True)
            warm_up(tree, base_cache, tests)
        for mod in modules:
            cfg_file = session_config(tree, mod, float(run["timeout_s"]), base_cache)
            session = tree / ".mutation" / f"{mod.key}.sqlite"
            if session.exists() and args.resume:
                with use_db(str(session)) as db:
                    counts[mod.key] = cap_sample(db, counts[mod.key][0], mod.sample)
            else:
                subprocess.run(["cosmic-ray", "init", str(cfg_file), str(session)], cwd=tree,
                               check=True)  # fmt: skip
                with use_db(str(session)) as db:
                    counts[mod.key] = select(db, mod, tree, run["operators"], int(run["seed"]))
            print(f"{mod.key}: {counts[mod.key][1]} of {counts[mod.key][0]} planned mutants",
                  flush=True)  # fmt: skip
            subprocess.run(["cosmic-ray", "exec", str(cfg_file), str(session)], cwd=tree,
                           check=True)  # fmt: skip
            meta_file.write_text(
                f'tree = "{desc}"\nseed = {run["seed"]}\n'
                + "".join(f'counts."{k}" = [{a}, {b}]\n' for k, (a, b) in counts.items()),
                encoding="utf-8",
            )
    meta = tomllib.loads(meta_file.read_text(encoding="utf-8"))
    equivalent = load_equivalent(HERE / "equivalent.toml")
    outcomes = [
        collect(tree / ".mutation" / f"{m.key}.sqlite", m, *meta["counts"][m.key], equivalent)
        for m in modules
        if m.key in meta["counts"]
    ]
    from importlib.metadata import version

    text = report(
        outcomes,
        {
            "date": today,
            "tree": meta["tree"],
            "cr_version": version("cosmic-ray"),
            "command": "nice -n 19 python tools/mutation/run.py "
            + (command if command is not None else " ".join(argv or sys.argv[1:])),
            "include": run["operators"],
            "seed": meta["seed"],
            "timeout": float(run["timeout_s"]),
            "groups": cfg.get("groups", {}),
        },
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
