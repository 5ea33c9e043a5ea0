"""Parquet datasets read with no glue: pyarrow, pandas and polars read what
``barchain.sweep(out="….parquet")`` writes, with typed columns and nulls; the manifest in the
metadata parses and equals the one beside the file; the values equal the CSV dataset of the same
spec, bit for bit."""

import json
import pathlib

import numpy as np
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq

import barchain

GOLAND = pathlib.Path(__file__).resolve().parents[2] / "cases" / "goland.toml"
SPEC = {
    "case": str(GOLAND), "aero": "sst", "flow": "unsteady",
    "speeds": {"from": 100.0, "to": 200.0, "step": 2.0},
    "sampling": "sobol", "samples": 16, "seed": 5, "gradients": ["structure.GJ"],
    "axis": [
        {"param": "structure.GJ", "scale": True, "from": 0.7, "to": 1.3},
        {"param": ["structure.mass", "structure.inertia"], "scale": True, "from": 0.8, "to": 1.2},
    ],
}
TEXT = {"status", "backend", "flutter_mode"}


def test_pyarrow_pandas_and_polars_read_the_parquet_dataset_as_the_csv_one(tmp_path):
    csv_path, parquet_path = tmp_path / "d.csv", tmp_path / "e.parquet"
    barchain.sweep(SPEC, backend="cpu", out=csv_path, progress=False)
    barchain.sweep(SPEC, backend="cpu", out=parquet_path, progress=False)
    assert parquet_path.read_bytes()[:4] == b"PAR1"

    table = pq.read_table(parquet_path)
    schema = table.schema
    assert schema.field("design").type == pa.int64() and not schema.field("design").nullable
    assert schema.field("crossings").type == pa.int64()
    assert schema.field("flutter_speed_m_s").type == pa.float64() and schema.field("flutter_speed_m_s").nullable
    assert schema.field("d_flutter_speed_m_s/d_structure.GJ").type == pa.float64()
    for name in TEXT:
        assert schema.field(name).type in (pa.string(), pa.large_string())
    assert table.column("first_offset_m_s").null_count == len(table), "no hump: every offset is null"

    manifest = json.loads(schema.metadata[b"barchain.manifest"])
    assert manifest == json.loads(pathlib.Path(f"{parquet_path}.manifest.json").read_text())
    assert manifest["counts"]["designs"] == 16 and manifest["spec"]["gradients"] == ["structure.GJ"]

    frame = pd.read_parquet(parquet_path)
    reference = pd.read_csv(csv_path)
    assert list(frame.columns) == list(reference.columns)
    for column in reference.columns:
        if column in TEXT:
            got = frame[column].astype(object).where(frame[column].notna(), "")
            want = reference[column].astype(object).where(reference[column].notna(), "")
            assert list(got) == list(want), column
        else:
            got, want = frame[column].to_numpy(dtype=float), reference[column].to_numpy(dtype=float)
            assert np.array_equal(got, want, equal_nan=True), column
    assert frame["design"].dtype == np.int64

    frame_pl = pl.read_parquet(parquet_path)
    assert frame_pl.shape == reference.shape
    assert frame_pl.schema["flutter_speed_m_s"] == pl.Float64 and frame_pl.schema["status"] == pl.String
    assert frame_pl["flutter_speed_m_s"].to_list() == reference["flutter_speed_m_s"].tolist()
