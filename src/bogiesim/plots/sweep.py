"""Figures of a sweep: any metric of ``summary.csv`` against one or two varied keys."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_summary(path: str | Path) -> tuple[list[str], list[dict[str, str]]]:
    """(header, rows) of a sweep's ``summary.csv``."""
    with Path(path).open(newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return float("nan")


def plot_metric(summary: str | Path, metric: str, x: str, y: str | None, path: Path) -> Path:
    """``metric`` against the varied key ``x``, one line per value of ``y`` (if given) and
    of any other varied key; cases that did not finish (NaN) leave gaps. Raises ValueError
    naming a column that the summary does not have."""
    header, rows = read_summary(summary)
    keys = header[1 : header.index("status")] if "status" in header else []
    for what, name in (("metric", metric), ("key", x), ("key", y)):
        if name is None:
            continue
        valid = [h for h in header if h not in ("case", "status", "message")]
        if name not in header or (what == "key" and name not in keys):
            choices = keys if what == "key" else valid
            raise ValueError(f"{summary}: no {what} {name!r}; valid: {', '.join(choices)}")
    others = [k for k in keys if k not in (x, y)]
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        label = tuple(r[k] for k in ([y] if y else []) + others)
        groups.setdefault(label, []).append(r)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    numeric_x = all(not np.isnan(_number(r[x])) for r in rows)
    for label, members in groups.items():
        if numeric_x:
            members = sorted(members, key=lambda r: _number(r[x]))
            xs = [_number(r[x]) for r in members]
        else:
            xs = [r[x] for r in members]
        ys = [_number(r[metric]) for r in members]
        names = ([y] if y else []) + others
        text = ", ".join(f"{n} = {v}" for n, v in zip(names, label, strict=True))
        ax.plot(xs, ys, "o-", label=text or None)
    ax.set_xlabel(x)
    ax.set_ylabel(metric)
    ax.set_title(f"{metric} against {x}" + (f" and {y}" if y else ""))
    ax.grid(True, alpha=0.3)
    if len(groups) > 1 or any(groups):  # a legend when lines have labels
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)
