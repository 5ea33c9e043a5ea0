"""The Python API against the CLI it mirrors, against finite differences, and on bad input."""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import numpy as np
import pandas as pd
import pytest

import barchain

CLI = pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "barchain"


def cli_json(*args):
    if not CLI.exists():
        pytest.skip(f"notice: {CLI} not built (cargo build --release): CLI comparison skipped")
    return json.loads(subprocess.run([str(CLI), *args], check=True, capture_output=True, text=True).stdout)


def test_flutter_has_the_fields_and_values_of_the_cli_json(root, goland):
    case = goland.with_values({"structure.GJ": 9e5})
    result = barchain.flutter(case, speeds="100:200:5", gradient=["structure.GJ", "structure.mass+structure.inertia"])
    expected = cli_json("flutter", str(root / "cases" / "goland.toml"), "--set", "structure.GJ=9e5", "--speeds", "100:200:5",
                        "--json", "--gradient", "structure.GJ,structure.mass+structure.inertia")
    assert result.to_dict() == expected
    assert set(expected) <= {f for f in barchain.FlutterResult.__dataclass_fields__} | {"flutter"}
    assert result.flutter.speed_m_s == expected["flutter"]["speed_m_s"]
    assert result.divergence.speed_m_s == expected["divergence"]["speed_m_s"]
    assert [m.label for m in result.modes] == [m["label"] for m in expected["modes"]]


def test_modes_match_the_cli(root, goland):
    assert barchain.modes(goland).modes[0].frequency_hz == cli_json("modes", str(root / "cases" / "goland.toml"), "--json")["modes"][0]["frequency_hz"]


def test_from_dict_is_the_file(root, goland):
    with open(root / "cases" / "goland.toml", "rb") as f:
        data = tomllib.load(f)
    case = barchain.Case.from_dict(data)
    assert case.name == goland.name and case.get("structure.GJ") == goland.get("structure.GJ")
    assert barchain.flutter(case, speeds="100:200:5").flutter == barchain.flutter(goland, speeds="100:200:5").flutter
    assert barchain.Case.from_dict(case.to_dict()).to_dict() == case.to_dict()


def test_gradient_agrees_with_central_differences_of_with_values(goland):
    gj = goland.get("structure.GJ")
    h = 1e-3 * gj
    speed = lambda v: barchain.flutter(goland.with_values({"structure.GJ": v}), speeds="100:200:5").flutter.speed_m_s
    fd = (speed(gj + h) - speed(gj - h)) / (2 * h)
    exact = barchain.flutter(goland, speeds="100:200:5", gradient=["structure.GJ"]).gradient["structure.GJ"].flutter_speed_m_s
    assert exact == pytest.approx(fd, rel=1e-3)


def test_locus_arrays_cross_zero_damping_at_the_flutter_speed(goland):
    result = barchain.flutter(goland, speeds="100:200:1")
    locus = result.locus
    assert isinstance(locus.speed_m_s, np.ndarray) and locus.speed_m_s.shape == (101 * 3,)
    branch = locus.of_mode(result.flutter.mode)
    assert np.all(np.diff(branch.speed_m_s) > 0)
    # The damping ratio of the unstable branch changes sign between the grid speeds around U_F.
    below = branch.damping_ratio[branch.speed_m_s < result.flutter.speed_m_s][-1]
    above = branch.damping_ratio[branch.speed_m_s > result.flutter.speed_m_s][0]
    assert below > 0 > above
    np.testing.assert_allclose(branch.frequency_hz, branch.imag / (2 * np.pi))


def test_speed_lists_and_strings_agree(goland):
    a = barchain.flutter(goland, speeds="100:200:5").flutter.speed_m_s
    b = barchain.flutter(goland, speeds=np.arange(100.0, 200.1, 5.0)).flutter.speed_m_s
    assert a == pytest.approx(b, rel=1e-12)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda c: c.with_values({"structure.GJ": -1.0}), "Case.with_values: field `structure.GJ` = -1: must be a finite number > 0"),
        (lambda c: c.with_values({"structure.GJX": 1.0}), "structure.GJX"),
        (lambda c: barchain.flutter(c, speeds="1:x:1"), "`1:x:1`: not numbers (expected FROM:TO:STEP in m/s, e.g. 1:300:1)"),
        (lambda c: barchain.flutter(c, speeds=[10.0, 5.0]), "speeds[1] = 5"),
        (lambda c: barchain.flutter(c, aero="vlm"), 'aero = "vlm"'),
        (lambda c: barchain.flutter(c, method="p"), "--method p is the SQU p method"),
        (lambda c: barchain.flutter(c, gradient=["structure.nope"]), "structure.nope"),
        (lambda c: barchain.Case.load("/nonexistent/case.toml"), "/nonexistent/case.toml"),
    ],
)
def test_bad_input_is_a_value_error_with_the_cli_message(goland, call, message):
    with pytest.raises(ValueError) as caught:
        call(goland)
    assert message in str(caught.value)


def test_the_gil_is_released_during_an_analysis(goland):
    # The dense O(n³) modes of 400 segments: about half a second of one native call.
    fine = goland.with_values({"analysis.segments": 400})
    worker = threading.Thread(target=lambda: barchain.modes(fine, dense=True))
    started = time.perf_counter()
    worker.start()
    ticks = 0
    while worker.is_alive():
        ticks += 1
        time.sleep(0.002)
    elapsed = time.perf_counter() - started
    worker.join()
    assert elapsed > 0.1, "the analysis is too short to tell"
    # Holding the GIL would stall this loop for the whole analysis.
    assert ticks > 0.2 * elapsed / 0.002


def _spec(root, samples=16):
    return {
        "case": str(root / "cases" / "goland.toml"), "aero": "sst", "flow": "unsteady",
        "speeds": {"from": 20.0, "to": 400.0, "step": 10.0}, "sampling": "sobol", "samples": samples, "seed": 3,
        "axis": [{"param": "structure.GJ", "scale": True, "from": 0.8, "to": 1.2}, {"param": "structure.x_cg", "from": 0.40, "to": 0.46}],
    }


def test_sweep_dataframe_rows_are_the_single_analyses(root, goland):
    seen = []
    df = barchain.sweep(_spec(root), backend="cpu", progress=lambda done, total: seen.append((done, total)))
    assert isinstance(df, pd.DataFrame) and len(df) == 16 and list(df["design"]) == list(range(16))
    assert seen[-1] == (16, 16)
    assert df.attrs["manifest"]["counts"]["designs"] == 16
    assert "status" in df.columns and "flags" not in df.columns
    for _, row in df.iloc[:4].iterrows():
        single = barchain.flutter(goland.with_values({"structure.GJ": row["structure.GJ"], "structure.x_cg": row["structure.x_cg"]}), speeds="20:400:10")
        assert row["flutter_speed_m_s"] == pytest.approx(single.flutter.speed_m_s, rel=1e-6)
        assert row["divergence_speed_m_s"] == pytest.approx(single.divergence.speed_m_s, rel=1e-6)


def test_sweep_writes_a_dataset_and_never_over_one(root, tmp_path):
    out = tmp_path / "goland.csv"
    assert barchain.sweep(_spec(root, 8), backend="cpu", out=out) == out
    assert (tmp_path / "goland.csv.manifest.json").exists() or any(p.name.endswith("manifest.json") for p in tmp_path.iterdir())
    first = out.read_bytes()
    with pytest.raises(ValueError, match="--force"):
        barchain.sweep(_spec(root, 8), backend="cpu", out=out)
    assert out.read_bytes() == first
    assert len(pd.read_csv(out)) == 8


def test_an_exception_in_progress_stops_the_sweep_and_keeps_the_chunks(root, tmp_path):
    class Stop(Exception):
        pass

    def stop_after_first(done, total):
        if done >= 8:  # the second chunk: it is lost, as the chunk in flight of a killed run
            raise Stop("enough")

    out = tmp_path / "stopped.csv"
    with pytest.raises(Stop):
        barchain.sweep(_spec(root, 12), backend="cpu", out=out, chunk=4, progress=stop_after_first)
    assert not out.exists() and out.with_name("stopped.csv.partial").exists()
    # The interrupted run resumes to the same dataset an uninterrupted one writes.
    barchain.sweep(_spec(root, 12), backend="cpu", out=out, chunk=4, resume=True, plot=True)
    whole = barchain.sweep(_spec(root, 12), backend="cpu", progress=False)
    resumed = pd.read_csv(out)
    pd.testing.assert_frame_equal(resumed, whole)
    assert out.with_suffix(".svg").exists()


def test_sweep_bad_spec_is_a_value_error(root):
    spec = _spec(root)
    spec["samples"] = 0
    with pytest.raises(ValueError, match="samples"):
        barchain.sweep(spec, backend="cpu")
    with pytest.raises(ValueError, match='backend = "tpu"'):
        barchain.sweep(spec, backend="tpu")
