"""A flutter-speed surrogate of Goland's wing from a barchain sweep: Sobol training designs over
four parameters, SMT kriging (KRG), and its error on Latin-hypercube designs it did not train on.

    python3 python/examples/goland_surrogate.py
"""

from __future__ import annotations

import pathlib
import sys
import time
from typing import Dict, Tuple

import numpy as np
import pandas as pd

import barchain

GOLAND = pathlib.Path(__file__).resolve().parents[2] / "cases" / "goland.toml"
AXES = [
    {"param": "structure.EI", "scale": True, "from": 0.8, "to": 1.2},
    {"param": "structure.GJ", "scale": True, "from": 0.8, "to": 1.2},
    {"param": ["structure.mass", "structure.inertia"], "scale": True, "from": 0.9, "to": 1.1},
    {"param": "structure.x_cg", "from": 0.40, "to": 0.46},
]


def dataset(sampling: str, samples: int, seed: int) -> pd.DataFrame:
    """The sweep's dataset: coarse speeds (the crossing itself is refined, theory.md §F5)."""
    spec = {
        "case": str(GOLAND), "aero": "sst", "flow": "unsteady",
        "speeds": {"from": 20.0, "to": 400.0, "step": 10.0},
        "sampling": sampling, "samples": samples, "seed": seed, "axis": AXES,
    }
    frame = barchain.sweep(spec, backend="cpu", progress=False)
    if frame["flutter_speed_m_s"].isna().any():
        raise RuntimeError("a design has no flutter in the speed range: widen `speeds`")
    return frame


#: The model's inputs: one column per axis (the grouped axis writes `structure.mass` and
#: `structure.inertia`, scaled together: the mass stands for both).
INPUTS = ["structure.EI", "structure.GJ", "structure.mass", "structure.x_cg"]


def inputs(frame: pd.DataFrame) -> np.ndarray:
    """The swept values the surrogate reads."""
    return frame[INPUTS].to_numpy(dtype=float)


def fit_and_test(train: pd.DataFrame, test: pd.DataFrame) -> Tuple[float, Dict[str, float]]:
    """Fits KRG on `train` (inputs scaled to [0, 1]) and returns the hold-out RMS relative error."""
    from smt.surrogate_models import KRG

    x, y = inputs(train), train["flutter_speed_m_s"].to_numpy()
    lo, hi = x.min(axis=0), x.max(axis=0)
    # One start of the hyperparameter search: 64 points in 4-D fit in seconds, ten starts in a minute.
    model = KRG(theta0=[1e-1] * x.shape[1], print_global=False, n_start=1)
    model.set_training_values((x - lo) / (hi - lo), y)
    model.train()
    truth = test["flutter_speed_m_s"].to_numpy()
    predicted = model.predict_values((inputs(test) - lo) / (hi - lo)).ravel()
    relative = (predicted - truth) / truth
    # The error of predicting the training mean everywhere: what "learnt nothing" scores.
    baseline = (y.mean() - truth) / truth
    return float(np.sqrt(np.mean(relative**2))), {"max_relative": float(np.abs(relative).max()), "mean_predictor_rms": float(np.sqrt(np.mean(baseline**2)))}


def main() -> int:
    started = time.perf_counter()
    train = dataset("sobol", 64, seed=1)
    test = dataset("lhs", 32, seed=7)
    swept = time.perf_counter()
    rms, extra = fit_and_test(train, test)
    print(f"sweeps {swept - started:.2f} s, fit {time.perf_counter() - swept:.2f} s")
    print(f"flutter speed {train['flutter_speed_m_s'].min():.1f} … {train['flutter_speed_m_s'].max():.1f} m/s")
    print(f"hold-out RMS relative error {100 * rms:.4f} %, max {100 * extra['max_relative']:.4f} % (predicting the mean: {100 * extra['mean_predictor_rms']:.2f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
