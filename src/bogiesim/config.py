"""YAML configuration files into frozen dataclasses, with errors that name file, key and line.

Scenario files and vehicle parameter files share this machinery. A configuration class is
a frozen dataclass whose fields are declared with :func:`param`: the YAML key (which carries
the unit in its name, e.g. ``speed_kmh``), the factor to SI (``1 / 3.6``), the default in
YAML units, the admissible range and a one-line description. :func:`build` checks a YAML
mapping against the class and converts it once; :func:`dump` writes an instance back in YAML
units. Errors are :class:`ConfigError` (a ``ValueError``) with the message
``FILE:LINE: KEY.PATH: problem``; the line comes from the node marks of ``yaml.compose``.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml

from bogiesim.resources import DATA_KINDS, find_data_file
from bogiesim.textfiles import TextFileError, read_text

_MISSING = dataclasses.MISSING


class ConfigError(ValueError):
    """An invalid configuration file; the message names the file, the key path and the line.

    Attributes
    ----------
    file : Path or None
        The file that holds the offending key.
    key : str
        Key path such as ``track[2].radius_m`` (empty for the whole file).
    line : int or None
        1-based line of the key in ``file``.
    problem : str
        What is wrong, without the location.
    """

    def __init__(self, problem: str, *, file=None, key: str = "", line: int | None = None):
        self.file = Path(file) if file is not None else None
        self.key = key
        self.line = line
        self.problem = problem
        where = str(self.file) if self.file is not None else "<string>"
        if line is not None:
            where += f":{line}"
        super().__init__(f"{where}: {key + ': ' if key else ''}{problem}")


# --------------------------------------------------------------------------- declaring fields
def param(
    default: Any = _MISSING,
    *,
    key: str | None = None,
    doc: str = "",
    unit: str = "",
    scale: float = 1.0,
    min: float | None = None,
    max: float | None = None,
    positive: bool = False,
    choices: tuple[str, ...] | None = None,
    data_kind: str | None = None,
    suffixes: tuple[str, ...] = (),
    length: int | None = None,
    variants: Mapping[str, type] | None = None,
    convert: Callable[[Any], Any] | None = None,
    unconvert: Callable[[Any], Any] | None = None,
    resolver: Callable[[str], Path] | None = None,
    internal: bool = False,
) -> Any:
    """Declare one configuration field.

    Parameters
    ----------
    default
        Default **in YAML units** (what a user would write); converted to SI for the
        dataclass default. A dataclass type as default means "that section with its defaults".
    key
        YAML key (default: the attribute name). Carries the unit: ``radius_m``, ``cant_mm``.
    doc, unit
        Description and unit of the YAML value, for documentation and messages.
    scale
        Factor from the YAML unit to SI (``1e-3`` for ``_mm``).
    min, max, positive
        Admissible range of the YAML value (inclusive; ``positive`` means > 0).
    choices
        Admissible strings.
    data_kind, suffixes
        The value names a file: a path (relative to the YAML file) or a file shipped in
        ``bogiesim/data/<data_kind>`` (looked up with ``suffixes``); stored as a resolved Path.
    length
        Required length of a list value.
    variants
        For a list of sections: ``{type name: dataclass}``, chosen by each item's ``type`` key.
    convert, unconvert
        Custom conversion of the YAML value to SI and back (overrides ``scale``).
    resolver
        For a file whose shipped copies are not directly in ``bogiesim/data/<data_kind>``:
        ``resolver(name) -> Path`` raising FileNotFoundError (with ``data_kind`` set).
    internal
        Not a YAML key (filled by the loader, e.g. the source file).
    """
    meta = dict(
        key=key,
        doc=doc,
        unit=unit,
        scale=scale,
        min=min,
        max=max,
        positive=positive,
        choices=choices,
        data_kind=data_kind,
        suffixes=suffixes,
        length=length,
        variants=variants,
        convert=convert,
        unconvert=unconvert,
        resolver=resolver,
        internal=internal,
        yaml_default=default,
    )
    if isinstance(default, type) and dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=default, metadata=meta)
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    si = _default_to_si(default, meta)
    if isinstance(si, (list, dict)):
        return dataclasses.field(default_factory=lambda: si, metadata=meta)
    return dataclasses.field(default=si, metadata=meta)


def _default_to_si(value: Any, meta: Mapping) -> Any:
    if value is None or meta["data_kind"] or meta["variants"]:
        return value  # files are resolved, sections built, when a file is loaded
    if meta["convert"] is not None:
        return meta["convert"](value)
    if isinstance(value, (list, tuple)):
        return tuple(_scale(v, meta["scale"]) for v in value)
    if isinstance(value, Mapping):
        return dict(value)
    return _scale(value, meta["scale"])


def _scale(value: Any, scale: float) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or scale == 1.0:
        return value
    return value * scale


def yaml_key(f: dataclasses.Field) -> str:
    """The YAML key of a dataclass field."""
    return f.metadata.get("key") or f.name


def config_fields(cls: type) -> list[dataclasses.Field]:
    """The fields of a configuration class that are YAML keys."""
    return [f for f in dataclasses.fields(cls) if f.init and not f.metadata.get("internal")]


# --------------------------------------------------------------------------- reading YAML
class Located:
    """A YAML document as plain Python values plus the (file, line) of every key path;
    ``data`` is None for an empty document (no content, only comments)."""

    def __init__(self, data: Any, where: dict[str, tuple[Path | None, int]], file: Path | None):
        self.data = data
        self.where = where
        self.file = file

    def locate(self, path: str) -> tuple[Path | None, int | None]:
        """(file, line) of ``path``, or of its nearest located parent."""
        p = path
        while True:
            if p in self.where:
                return self.where[p]
            if not p:
                return self.file, None
            p = _parent(p)

    def error(self, path: str, problem: str, error_cls: type[ConfigError]) -> ConfigError:
        file, line = self.locate(path)
        return error_cls(problem, file=file if file is not None else self.file, key=path, line=line)


def _parent(path: str) -> str:
    cut = max(path.rfind("."), path.rfind("["))
    return path[:cut] if cut > 0 else ""


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def read_yaml(text: str, file: Path | None, error_cls: type[ConfigError] = ConfigError) -> Located:
    """Parse YAML text keeping the line of every key (via ``yaml.compose`` node marks)."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise error_cls(f"not valid YAML: {exc}", file=file, line=line) from None
    where: dict[str, tuple[Path | None, int]] = {}
    constructor = yaml.constructor.SafeConstructor()

    def convert(n: yaml.Node, path: str) -> Any:
        if isinstance(n, yaml.MappingNode):
            out: dict[str, Any] = {}
            for k_node, v_node in n.value:
                k = constructor.construct_object(k_node, deep=True)
                sub = _join(path, str(k))
                if k in out:
                    raise error_cls(
                        "duplicate key", file=file, key=sub, line=k_node.start_mark.line + 1
                    )
                where[sub] = (file, k_node.start_mark.line + 1)
                out[str(k)] = convert(v_node, sub)
            return out
        if isinstance(n, yaml.SequenceNode):
            items = []
            for i, item in enumerate(n.value):
                sub = f"{path}[{i}]"
                where[sub] = (file, item.start_mark.line + 1)
                items.append(convert(item, sub))
            return items
        value = constructor.construct_object(n, deep=True)
        if isinstance(value, str) and n.style is None:
            # YAML 1.1 reads 1e6 (no dot) as a string; a plain scalar that parses is a number.
            try:
                return float(value) if value.lower() not in ("nan", "inf", "-inf") else value
            except ValueError:
                return value
        return value

    # an empty document (nothing, or only comments) is None, told apart from an explicit {}
    data = convert(node, "") if node is not None else None
    return Located(data, where, file)


def read_yaml_file(path: Path, error_cls: type[ConfigError] = ConfigError) -> Located:
    """Read a YAML file (see :func:`read_yaml`); a missing file or one that is not UTF-8
    text is an error naming it."""
    path = Path(path)
    try:
        text = read_text(path)
    except TextFileError as exc:
        raise error_cls(exc.problem, file=path, line=exc.line) from None
    return read_yaml(text, path, error_cls)


def merge(base: Located, over: Located) -> Located:
    """``over`` on top of ``base``: mappings merge key by key, everything else is replaced."""
    where = dict(base.where)

    def rec(b: Any, o: Any, path: str) -> Any:
        if isinstance(b, dict) and isinstance(o, dict):
            out = dict(b)
            for k, v in o.items():
                out[k] = rec(b[k], v, _join(path, k)) if k in b else _take(v, _join(path, k))
            return out
        return _take(o, path)

    def _take(o: Any, path: str) -> Any:
        for p in [p for p in where if p.startswith(path + ".") or p.startswith(path + "[")]:
            del where[p]
        for p, loc in over.where.items():
            if p == path or p.startswith(path + ".") or p.startswith(path + "["):
                where[p] = loc
        return o

    data = rec(base.data, over.data, "")
    for p, loc in over.where.items():
        where.setdefault(p, loc)
    return Located(data, where, over.file)


# --------------------------------------------------------------------------- building objects
class _Context:
    def __init__(self, located: Located, error_cls: type[ConfigError]):
        self.located = located
        self.error_cls = error_cls

    def fail(self, path: str, problem: str) -> typing.NoReturn:
        raise self.located.error(path, problem, self.error_cls)

    @property
    def base_dir(self) -> Path:
        return self.located.file.parent if self.located.file is not None else Path.cwd()

    def dir_of(self, path: str) -> Path:
        """Folder of the file in which ``path`` was written (a base file for an inherited
        key), the folder relative file names are taken from."""
        file, _ = self.located.locate(path)
        return file.parent if file is not None else self.base_dir


def did_you_mean(word: str, valid: typing.Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest valid word, or an empty string."""
    close = difflib.get_close_matches(word, list(valid), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def build(cls: type, located: Located, error_cls: type[ConfigError] = ConfigError, **internal):
    """Validate ``located.data`` against the configuration class ``cls`` and convert to SI.

    ``internal`` fills fields declared ``internal=True`` (e.g. ``source``).
    """
    ctx = _Context(located, error_cls)
    return _build(cls, located.data, "", ctx, internal)


def _build(cls: type, data: Any, path: str, ctx: _Context, internal: Mapping | None = None):
    if data is None:
        data = {}
    if not isinstance(data, dict):
        ctx.fail(path, f"expected a mapping of keys, got {_describe(data)}")
    hints = typing.get_type_hints(cls)
    fields = config_fields(cls)
    keys = {yaml_key(f): f for f in fields}
    for k in data:
        if k not in keys:
            ctx.fail(
                _join(path, k),
                f"unknown key {k!r}{did_you_mean(k, keys)}; valid keys: {', '.join(keys)}",
            )
    values: dict[str, Any] = {}
    for k, f in keys.items():
        sub = _join(path, k)
        if k in data:
            values[f.name] = _convert(hints[f.name], f.metadata, data[k], sub, ctx)
        elif f.metadata.get("data_kind") and f.metadata.get("yaml_default") not in (None, _MISSING):
            values[f.name] = _resolve_file(f.metadata["yaml_default"], f.metadata, sub, ctx)
        elif _is_dataclass_type(hints[f.name]) and f.default is _MISSING:
            values[f.name] = _build(hints[f.name], {}, sub, ctx)
        elif f.default is _MISSING and f.default_factory is _MISSING:
            ctx.fail(sub, f"missing required key {k!r} ({f.metadata.get('doc', '')})")
    for name, value in (internal or {}).items():
        values[name] = value
    try:
        obj = cls(**values)
    except (TypeError, ValueError) as exc:
        ctx.fail(path, str(exc))
    check = getattr(cls, "_check", None)
    if check is not None:
        check(obj, lambda key, problem: ctx.fail(_join(path, key) if key else path, problem))
    return obj


def _is_dataclass_type(tp: Any) -> bool:
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def _describe(value: Any) -> str:
    return (
        f"{type(value).__name__} {value!r}"
        if not isinstance(value, (dict, list))
        else ("a mapping" if isinstance(value, dict) else "a list")
    )


def _optional(tp: Any) -> tuple[Any, bool]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def _convert(tp: Any, meta: Mapping, value: Any, path: str, ctx: _Context) -> Any:
    tp, optional = _optional(tp)
    if value is None:
        if optional:
            return None
        ctx.fail(path, "a value is required here (got null)")
    if meta.get("data_kind"):
        return _resolve_file(value, meta, path, ctx)
    if meta.get("variants"):
        return _convert_sections(meta["variants"], value, path, ctx)
    if _is_dataclass_type(tp):
        return _build(tp, value, path, ctx)
    if meta.get("convert") is not None:
        try:
            return meta["convert"](value)
        except (TypeError, ValueError) as exc:
            ctx.fail(path, str(exc))
    origin = typing.get_origin(tp)
    if origin is tuple:
        if not isinstance(value, list):
            ctx.fail(path, f"expected a list, got {_describe(value)}")
        if meta.get("length") is not None and len(value) != meta["length"]:
            ctx.fail(path, f"expected a list of {meta['length']} values, got {len(value)}")
        item_tp = typing.get_args(tp)[0]
        return tuple(_scalar(item_tp, meta, v, f"{path}[{i}]", ctx) for i, v in enumerate(value))
    if origin in (Mapping, dict) or tp in (dict, Mapping):
        if not isinstance(value, dict):
            ctx.fail(path, f"expected a mapping, got {_describe(value)}")
        out = {}
        for k, v in value.items():
            if not isinstance(v, (str, int, float)) or isinstance(v, bool):
                ctx.fail(_join(path, k), f"expected a number or a name, got {_describe(v)}")
            out[k] = float(v) if not isinstance(v, str) else v
        return out
    return _scalar(tp, meta, value, path, ctx)


def _scalar(tp: Any, meta: Mapping, value: Any, path: str, ctx: _Context) -> Any:
    unit = f" [{meta['unit']}]" if meta.get("unit") else ""
    if tp is bool:
        if not isinstance(value, bool):
            ctx.fail(path, f"expected true or false, got {_describe(value)}")
        return value
    if tp in (float, int):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            ctx.fail(path, f"expected a number{unit}, got {_describe(value)}")
        if tp is int and not float(value).is_integer():
            ctx.fail(path, f"expected a whole number, got {value!r}")
        if not math.isfinite(value):
            ctx.fail(path, f"expected a finite number{unit}, got {value!r}")
        lo, hi = meta.get("min"), meta.get("max")
        if meta.get("positive") and value <= 0:
            ctx.fail(path, f"must be > 0{unit}, got {value!r}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            rng = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
            ctx.fail(path, f"{value!r}{unit} is out of the physical range {rng}")
        return int(value) if tp is int else float(value) * meta.get("scale", 1.0)
    if tp is str:
        if not isinstance(value, str):
            ctx.fail(path, f"expected a string, got {_describe(value)}")
        choices = meta.get("choices")
        if choices and value not in choices:
            ctx.fail(
                path,
                f"{value!r} is not one of {', '.join(choices)}{did_you_mean(value, choices)}",
            )
        return value
    raise TypeError(f"unsupported configuration type {tp!r} at {path}")  # a schema bug


def _resolve_file(value: Any, meta: Mapping, path: str, ctx: _Context) -> Path:
    if not isinstance(value, str):
        ctx.fail(path, f"expected a file name or path, got {_describe(value)}")
    p = Path(value).expanduser()
    base = ctx.dir_of(path)
    if not p.is_absolute() and (base / p).is_file():
        return (base / p).resolve()
    if meta.get("resolver") is not None:
        try:
            return Path(meta["resolver"](str(p))).resolve()
        except FileNotFoundError as exc:
            ctx.fail(path, f"{exc} (relative paths are taken from {base})")
    if meta["data_kind"] not in DATA_KINDS:  # a plain path, nothing shipped to look up
        if p.is_file():
            return p.resolve()
        ctx.fail(path, f"file {str(p)!r} not found (relative paths are taken from {base})")
    try:
        return find_data_file(p, meta["data_kind"], meta["suffixes"]).resolve()
    except FileNotFoundError as exc:
        ctx.fail(path, f"{exc} (relative paths are taken from {base})")


def _convert_sections(variants: Mapping[str, type], value: Any, path: str, ctx: _Context):
    if not isinstance(value, list) or not value:
        ctx.fail(path, f"expected a non-empty list of sections, got {_describe(value)}")
    out = []
    for i, item in enumerate(value):
        sub = f"{path}[{i}]"
        if not isinstance(item, dict):
            ctx.fail(sub, f"expected a mapping with a 'type' key, got {_describe(item)}")
        kind = item.get("type")
        if kind not in variants:
            ctx.fail(
                _join(sub, "type"),
                f"section type {kind!r} is not one of {', '.join(variants)}"
                f"{did_you_mean(str(kind), variants)}",
            )
        rest = {k: v for k, v in item.items() if k != "type"}
        out.append(_build(variants[kind], rest, sub, ctx))
    return tuple(out)


# --------------------------------------------------------------------------- writing YAML
def _significant(x: float) -> float:
    """Round to 12 significant digits so that unit conversion round-trips exactly."""
    return float(f"{x:.12g}")


def to_plain(obj: Any) -> dict[str, Any]:
    """A configuration instance as a mapping of YAML keys in YAML units."""
    hints = typing.get_type_hints(type(obj))
    out: dict[str, Any] = {}
    for f in config_fields(type(obj)):
        v = getattr(obj, f.name)
        out[yaml_key(f)] = _plain_value(v, f.metadata, hints[f.name])
    return out


def _plain_value(v: Any, meta: Mapping, tp: Any) -> Any:
    if v is None:
        return None
    if isinstance(v, Path):
        return str(v)
    if meta.get("variants"):
        names = {cls: name for name, cls in meta["variants"].items()}
        return [{"type": names[type(s)], **to_plain(s)} for s in v]
    if dataclasses.is_dataclass(v):
        return to_plain(v)
    if meta.get("unconvert") is not None:
        return meta["unconvert"](v)
    if isinstance(v, tuple):
        return [_plain_value(x, meta, float) for x in v]
    if isinstance(v, Mapping):
        return {k: x if isinstance(x, str) else float(x) for k, x in v.items()}
    if isinstance(v, float):
        return _significant(v / meta.get("scale", 1.0))
    return v


def dump(obj: Any, header: Mapping[str, Any] | None = None) -> str:
    """YAML text of a configuration instance (``header`` keys first)."""
    data = {**(header or {}), **to_plain(obj)}
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False, width=100)


# --------------------------------------------------------------------------- documentation
def _range_text(meta: Mapping) -> str:
    if meta.get("choices"):
        return " \\| ".join(meta["choices"])
    lo, hi = meta.get("min"), meta.get("max")
    if meta.get("positive"):
        return f"> 0{f', <= {hi:g}' if hi is not None else ''}"
    if lo is None and hi is None:
        return ""
    return f"{'' if lo is None else f'{lo:g}'} .. {'' if hi is None else f'{hi:g}'}"


def _default_text(meta: Mapping, f: dataclasses.Field) -> str:
    d = meta.get("yaml_default", _MISSING)
    if d is _MISSING:
        return "required"
    if d is None:
        return "null"
    if isinstance(d, (list, tuple)):
        return "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in d) + "]"
    if isinstance(d, float):
        return f"{d:g}"
    return str(d) if d != "" else '""'


def reference_rows(cls: type, prefix: str = "") -> list[tuple[str, str, str, str, str]]:
    """(key path, unit, default, admissible values, description) of every key of ``cls``,
    nested sections expanded, for the documentation tables."""
    hints = typing.get_type_hints(cls)
    rows = []
    for f in config_fields(cls):
        meta = f.metadata
        key = _join(prefix, yaml_key(f))
        tp, _ = _optional(hints[f.name])
        if meta.get("variants"):
            rows.append((key, "", "", "list", meta.get("doc", "")))
            for name, sub in meta["variants"].items():
                rows.append(
                    (f"{key}[].type: {name}", "", "", "", (sub.__doc__ or "").split("\n")[0])
                )
                rows += reference_rows(sub, f"{key}[]")
        elif _is_dataclass_type(tp):
            rows += reference_rows(tp, key)
        else:
            rows.append(
                (key, meta.get("unit", ""), _default_text(meta, f), _range_text(meta),
                 " ".join(meta.get("doc", "").split()))
            )  # fmt: skip
    # variant subsections repeat keys; keep the first of each
    seen, out = set(), []
    for r in rows:
        if r[0] not in seen:
            seen.add(r[0])
            out.append(r)
    return out


def reference_table(cls: type) -> str:
    """Markdown table of :func:`reference_rows`."""
    lines = ["| key | unit | default | admissible | meaning |", "|---|---|---|---|---|"]
    for key, unit, default, rng, doc in reference_rows(cls):
        doc = doc.replace("|", "\\|")
        lines.append(f"| `{key}` | {unit} | {default} | {rng} | {doc} |")
    return "\n".join(lines)
