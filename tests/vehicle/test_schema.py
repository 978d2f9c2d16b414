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


def test_result_file_holds_the_vehicle_tables(tmp_path):
    """The run writes the vehicle's tables into its result file, field by field, with the
    schema's units and the rows' names: what the run simulated, read back unchanged."""
    import h5py

    from bogiesim.scenario import scenario_from_text
    from bogiesim.simulation.model import build_model
    from bogiesim.simulation.results import load_results
    from bogiesim.simulation.simulate import run_scenario

    sc = scenario_from_text(
        "type: run\nvehicle: {parameters: manchester_vehicle1}\n"
        "track: [{type: tangent, length_m: 60}]\nrun: {duration_s: 0.01, start_distance_m: 20}\n"
    )
    path = tmp_path / "r.h5"
    model = build_model(sc)
    assert run_scenario(sc, path, model=model).status == "completed"
    res = load_results(path)
    for table in ("bodies", "springs", "contacts"):
        data = getattr(model.arrays, table)
        for name, unit in fields.units(table).items():
            np.testing.assert_array_equal(res[f"model/{table}/{name}"], data[name])
            assert res.units(f"model/{table}/{name}") == unit
    with h5py.File(path) as f:
        rows = f["model/bodies/mass"].attrs["rows"]
    assert rows.split(", ") == [b.name for b in model.topology.bodies]
    assert res["model/bodies/mass"][0] == 32000.0  # the car body
