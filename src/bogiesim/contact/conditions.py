"""Rail-condition presets: friction and creep reduction per contact region.

A preset is a YAML file (``contact/rail_conditions/<name>.yaml``, shipped as
``bogiesim/data/contact/rail_conditions``) with a ``tread`` and a ``flange``
region (the regions of ``F_REGION`` in docs/architecture.md), each giving the
friction coefficient ``mu``, the ``creep_reduction`` factor on Kalker's
coefficients (FASTSIM, linear theory) and Polach's parameters ``kA, kS, A, B``.
Scenarios refer to a preset by name (``"dry"``) or by path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from bogiesim.contact.creep import model_id
from bogiesim.resources import data_dir
from bogiesim.textfiles import read_text

REGIONS = ("tread", "flange")
_POLACH_KEYS = ("kA", "kS", "A", "B")


@dataclass(frozen=True)
class RegionCondition:
    """Contact conditions of one region: friction μ [-], creep reduction k [-], Polach's
    kA, kS [-], A = μ∞/μ0 [-] and B [s/m]."""

    mu: float
    creep_reduction: float
    kA: float
    kS: float
    A: float
    B: float

    def model_params(self, model: str, *, bound: str = "parabolic", speed: float = 0.0) -> dict:
        """Parameters for :func:`bogiesim.contact.creep.model_parameters` of ``model``."""
        model_id(model)  # unknown names raise, listing the valid ones
        if model == "fastsim":
            return {"bound": bound, "creep_reduction": self.creep_reduction}
        if model == "linear":
            return {"creep_reduction": self.creep_reduction}
        return {"kA": self.kA, "kS": self.kS, "A": self.A, "B": self.B, "speed": speed}


@dataclass(frozen=True)
class RailCondition:
    """A named rail-condition preset (see module docstring)."""

    name: str
    description: str
    tread: RegionCondition
    flange: RegionCondition
    path: str

    def region(self, index: int) -> RegionCondition:
        """Conditions of region ``index`` (0 tread, 1 flange, as ``F_REGION``)."""
        if index not in (0, 1):
            raise ValueError(f"region index must be 0 (tread) or 1 (flange), got {index!r}")
        return self.tread if index == 0 else self.flange


def conditions_dir() -> Path:
    """Folder of the shipped presets."""
    return data_dir("contact") / "rail_conditions"


def available_conditions() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in conditions_dir().glob("*.yaml"))


def _resolve(name: str | Path) -> Path:
    p = Path(name)
    if p.is_file():
        return p
    cand = conditions_dir() / f"{p.name}.yaml"
    if cand.is_file():
        return cand
    raise FileNotFoundError(
        f"rail condition {str(name)!r} not found (tried {p}, {cand}); "
        f"shipped presets: {', '.join(available_conditions())}"
    )


def _number(path: Path, key: str, val, lo: float, hi: float, lo_open: bool = True) -> float:
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
        raise ValueError(f"{path}: {key} must be a number, got {val!r}")
    ok = (lo < val if lo_open else lo <= val) and val <= hi
    if not ok:
        bracket = "(" if lo_open else "["
        raise ValueError(f"{path}: {key} = {val!r} outside {bracket}{lo}, {hi}]")
    return float(val)


def _region(path: Path, key: str, data) -> RegionCondition:
    if not isinstance(data, dict):
        raise ValueError(f"{path}: {key} must be a mapping with mu, creep_reduction, polach")
    missing = {"mu", "creep_reduction", "polach"} - set(data)
    if missing:
        raise ValueError(f"{path}: {key} lacks {', '.join(sorted(missing))}")
    pol = data["polach"]
    if not isinstance(pol, dict) or set(pol) != set(_POLACH_KEYS):
        raise ValueError(f"{path}: {key}.polach must give exactly {', '.join(_POLACH_KEYS)}")
    return RegionCondition(
        mu=_number(path, f"{key}.mu", data["mu"], 0.0, 2.0),
        creep_reduction=_number(path, f"{key}.creep_reduction", data["creep_reduction"], 0.0, 1.0),
        kA=_number(path, f"{key}.polach.kA", pol["kA"], 0.0, 1.0),
        kS=_number(path, f"{key}.polach.kS", pol["kS"], 0.0, 1.0),
        A=_number(path, f"{key}.polach.A", pol["A"], 0.0, 1.0),
        B=_number(path, f"{key}.polach.B", pol["B"], 0.0, math.inf, lo_open=False),
    )


def load_rail_condition(name: str | Path) -> RailCondition:
    """Load a rail-condition preset by shipped name (``"dry"``) or file path.

    Raises FileNotFoundError (listing the shipped presets) or ValueError naming the
    file and key of a missing or out-of-range value.
    """
    path = _resolve(name)
    data = yaml.safe_load(read_text(path))
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a rail condition must be a YAML mapping")
    unknown = set(data) - {"name", "description", *REGIONS}
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}")
    for key in REGIONS:
        if key not in data:
            raise ValueError(f"{path}: missing region {key!r}")
    return RailCondition(
        name=str(data.get("name", path.stem)),
        description=str(data.get("description", "")),
        tread=_region(path, "tread", data["tread"]),
        flange=_region(path, "flange", data["flange"]),
        path=str(path),
    )
