"""The table schema: dtypes, units and the documentation come from one declaration."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bogiesim.vehicle import fields

DOCS = Path(__file__).resolve().parents[2] / "docs" / "dynamics.md"


def test_dynamics_md_prints_the_schema():
    """docs/dynamics.md holds the generated tables between its markers (regenerate with
    ``python -c "from bogiesim.vehicle.fields import schema_markdown as m; print(m())"``)."""
    text = DOCS.read_text(encoding="utf-8")
    start = text.index("<!-- schema: generated from bogiesim.vehicle.fields -->\n")
    end = text.index("<!-- end of schema -->")
    assert text[start:end].split("\n", 1)[1] == fields.schema_markdown()


def test_dtypes_and_units_follow_the_declarations():
    for name, declared in fields.SCHEMAS.items():
        dtype = fields.dtype_of(declared)
        assert dtype.names == tuple(f.name for f in declared)
        for f in declared:
            assert dtype[f.name].shape == f.shape
            assert np.dtype(f.dtype) == dtype[f.name].base
        assert set(fields.units(name)) == set(dtype.names)
    assert fields.units("springs")["k"] == "N/m" and fields.units("bodies")["mass"] == "kg"
