"""The sweep spec: a base scenario, varied keys, explicit cases, metrics (YAML).

::

    base: curve.yaml                  # a scenario file (type run or flange_climb)
    vary:                             # dotted scenario keys, each with a list of values:
      run.speed_kmh: [50, 70, 90]     # the full grid of all combinations
      track[2].radius_m: [250, 400]   # an item of a list: its index in brackets
    cases:                            # optional: further cases, each a set of overrides
      - {id: wet, contact.rail_condition: wet}
    metrics: [max_Y_Q, min_nadal_margin]   # optional: which summary columns (default: all)

Every case is built and validated as a scenario before anything runs (:func:`load_spec`);
an error names the spec file and line, the case and the key. A case's id is ``id:`` if given,
else a digest of its overrides, so that adding a value to a list keeps the ids (and the
finished result files) of the other cases.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from bogiesim import config, scenario
from bogiesim.scenario import Scenario, ScenarioError

#: top-level keys of a spec
SPEC_KEYS = ("base", "vary", "cases", "metrics")
#: a case id: file-name safe
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
#: one step of a dotted key: ``name`` or ``name[3]``
_STEP = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


class SpecError(ScenarioError):
    """An invalid sweep spec: the message names the file, line, case and key."""


@dataclass(frozen=True)
class Case:
    """One case: its id, the overrides ``{dotted key: YAML value}`` and the scenario."""

    id: str
    overrides: dict[str, Any]
    scenario: Scenario
    values: dict[str, Any]  # YAML value of every key of the spec (override or base)

    @property
    def kind(self) -> str:
        return self.scenario.type

    def text(self) -> str:
        """The resolved scenario YAML (what the case's result file stores)."""
        return self.scenario.to_yaml()


@dataclass(frozen=True)
class Spec:
    """A validated sweep spec."""

    file: Path
    base: Path
    vary: dict[str, list]
    explicit: list[dict[str, Any]]
    metrics: tuple[str, ...] | None
    cases: tuple[Case, ...]

    @property
    def kind(self) -> str:
        return self.cases[0].kind

    @property
    def keys(self) -> list[str]:
        """The varied keys: those of ``vary``, then those only set by ``cases``."""
        keys = list(self.vary)
        for c in self.explicit:
            keys += [k for k in c if k != "id" and k not in keys]
        return keys

    def resolved_yaml(self) -> str:
        """``sweep.yaml``: the spec with the absolute base path, the metrics and every case's
        id and overrides."""
        doc = {
            "base": str(self.base),
            "vary": self.vary,
            "cases": self.explicit,
            "metrics": list(self.metrics) if self.metrics is not None else None,
            "resolved_cases": {c.id: c.overrides for c in self.cases},
        }
        return f"# resolved from {self.file}\n" + yaml.safe_dump(doc, sort_keys=False)


def load_spec(path: str | Path) -> Spec:
    """Read and validate a sweep spec and every one of its cases (:class:`SpecError`)."""
    path = Path(path)
    located = config.read_yaml_file(path, SpecError)
    data = located.data

    def fail(key: str, problem: str):
        raise located.error(key, problem, SpecError)

    if not isinstance(data, dict):
        fail("", "a sweep spec is a mapping with the keys base, vary, cases, metrics")
    for key in data:
        if key not in SPEC_KEYS:
            fail(key, f"unknown key{config.did_you_mean(key, SPEC_KEYS)}; valid: "
                 f"{', '.join(SPEC_KEYS)}")  # fmt: skip
    if "base" not in data:
        fail("", "'base' (the scenario file the cases change) is missing")
    if not isinstance(data["base"], str):
        fail("base", "expected the path of a scenario file")
    base = (path.parent / data["base"]).resolve()
    if not base.is_file():
        fail("base", f"scenario file {base} not found")
    vary = data.get("vary") or {}
    if not isinstance(vary, dict):
        fail("vary", "expected a mapping of dotted scenario keys to lists of values")
    for key, values in vary.items():
        if not isinstance(values, list):
            fail(f"vary.{key}", f"expected a list of values, got {values!r}")
        if not values:
            fail(f"vary.{key}", "the list of values is empty")
    explicit = data.get("cases") or []
    if not isinstance(explicit, list) or not all(isinstance(c, dict) for c in explicit):
        fail("cases", "expected a list of mappings of dotted keys to values")
    if not vary and not explicit:
        fail("", "nothing to run: give 'vary' (keys with lists of values) or 'cases'")
    metrics = data.get("metrics")
    if metrics is not None and (
        not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics)
    ):
        fail("metrics", "expected a list of metric names")
    cases = _build_cases(path, located, base, vary, explicit)
    if metrics is not None:
        from bogiesim.sweep.cases import check_metrics

        try:
            check_metrics(metrics, cases[0].kind)
        except ValueError as exc:
            fail("metrics", str(exc))
    kinds = {c.kind for c in cases}
    if len(kinds) > 1:
        fail("cases", f"the cases mix scenario types ({', '.join(sorted(kinds))})")
    return Spec(path, base, dict(vary), list(explicit), tuple(metrics) if metrics else None,
                tuple(cases))  # fmt: skip


def _build_cases(path: Path, located, base: Path, vary: dict, explicit: list) -> list[Case]:
    """Every case of the grid, then the explicit ones, built and validated."""
    sets: list[tuple[dict, str, str | None]] = []  # (overrides, where in the spec, id)
    keys = list(vary)
    for values in itertools.product(*(vary[k] for k in keys)) if keys else ():
        sets.append((dict(zip(keys, values, strict=True)), "vary", None))
    for i, c in enumerate(explicit):
        over = {k: v for k, v in c.items() if k != "id"}
        sets.append((over, f"cases[{i}]", c.get("id")))
    all_keys = keys + [k for over, _w, _i in sets for k in over if k not in keys]
    cases: list[Case] = []
    seen: dict[str, str] = {}
    for over, where, given in sets:
        cid = _case_id(over, given, located, where)
        if cid in seen:
            raise located.error(where, f"case {cid} repeats the overrides of an earlier case "
                                f"({_overrides_text(over)})", SpecError)  # fmt: skip
        seen[cid] = where
        sc, data = _case_scenario(path, located, base, over, where, cid)
        values = {k: _get(data, _steps(k)) for k in dict.fromkeys(all_keys)}
        cases.append(Case(cid, over, sc, values))
    return cases


def _case_id(over: dict, given, located, where: str) -> str:
    if given is not None:
        if not isinstance(given, str) or not _ID.match(given):
            raise located.error(
                f"{where}.id",
                f"case id {given!r}: letters, digits, '_', '-', "
                "'.' (at most 64), starting with a letter or digit",
                SpecError,
            )
        return given
    digest = hashlib.sha1(json.dumps(over, sort_keys=True, default=str).encode()).hexdigest()
    return f"case-{digest[:10]}"


def _overrides_text(over: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in over.items()) or "no overrides"


def _case_scenario(path, located, base, over: dict, where: str, cid: str):
    """(scenario, YAML data) of one case: the base file with the overrides, validated; an
    error names the spec file, the line of the key, the case and the key."""
    try:
        case = scenario._read_with_extends(base)
    except ScenarioError as exc:
        line = located.locate("base")[1]
        raise SpecError(f"{exc}", file=path, key="base", line=line) from None
    for key, value in over.items():
        line = located.locate(f"{where}.{key}")[1]
        try:
            _set(case.data, _steps(key), value)
        except (KeyError, IndexError, TypeError) as exc:
            raise SpecError(f"case {cid}: {exc.args[0]}", file=path, key=key, line=line) from None
        case.where[key] = (path, line)  # an error in this key names the spec's line
    try:
        return scenario._from_located(case, base), case.data
    except ScenarioError as exc:
        key = exc.key or ""
        problem = f"case {cid} ({_overrides_text(over)}): {exc.problem}"
        if exc.file == path:
            raise SpecError(problem, file=path, key=key, line=exc.line) from None
        raise SpecError(f"{problem} (in {exc.file}:{exc.line})", file=path, key=key,
                        line=located.locate(where)[1]) from None  # fmt: skip


def _steps(key: str) -> list[str | int]:
    """``track[2].radius_m`` -> ``["track", 2, "radius_m"]``."""
    if not isinstance(key, str):
        raise TypeError(f"key {key!r} is not a dotted scenario key")
    steps: list[str | int] = []
    for part in key.split("."):
        m = _STEP.match(part)
        if not m:
            raise TypeError(f"key {key!r} is not a dotted scenario key (like run.speed_kmh "
                            "or track[2].radius_m)")  # fmt: skip
        steps.append(m.group(1))
        steps += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return steps


def _set(data: dict, steps: list, value) -> None:
    """Set ``value`` at the path ``steps`` in nested dicts and lists; missing mappings are
    created (an unknown key is then reported by the scenario's validation)."""
    node = data
    for i, step in enumerate(steps[:-1]):
        nxt = steps[i + 1]
        if isinstance(step, int):
            if not isinstance(node, list) or step >= len(node):
                n = len(node) if isinstance(node, list) else 0
                raise IndexError(f"index [{step}] is beyond the {n} items of the base's list")
            node = node[step]
            continue
        if not isinstance(node, dict):
            raise TypeError(f"{step!r} is set inside a value that is not a section")
        if step not in node:
            node[step] = [] if isinstance(nxt, int) else {}
        node = node[step]
    last = steps[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise IndexError(f"index [{last}] is beyond the items of the base's list")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise TypeError(f"{last!r} is set inside a value that is not a section")


def _get(data, steps: list):
    """The value at ``steps`` in nested dicts and lists, "" where the base has none (a
    default)."""
    node = data
    for step in steps:
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return ""
    return node
