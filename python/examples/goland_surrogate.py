"""A flutter-speed surrogate of Goland's wing from a barchain sweep: Sobol training designs over
four parameters, SMT kriging (KRG) and gradient-enhanced kriging (GEKPLS, trained on the sweep's
gradient columns, theory.md §G too), and their errors on Latin-hypercube designs they did not
train on.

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


#: The sweep's gradient parameters, one per axis (the group as it is swept, scaled together).
GRADIENTS = ["structure.EI", "structure.GJ", ["structure.mass", "structure.inertia"], "structure.x_cg"]


def dataset(sampling: str, samples: int, seed: int, gradients: bool = False) -> pd.DataFrame:
    """The sweep's dataset: coarse speeds (the crossing itself is refined, theory.md §F5); with
    `gradients`, the columns d_flutter_speed_m_s/d_NAME of every axis too."""
    spec = {
        "case": str(GOLAND), "aero": "sst", "flow": "unsteady",
        "speeds": {"from": 20.0, "to": 400.0, "step": 10.0},
        "sampling": sampling, "samples": samples, "seed": seed, "axis": AXES,
    }
    if gradients:
        spec["gradients"] = GRADIENTS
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


def input_gradients(frame: pd.DataFrame) -> np.ndarray:
    """dU_F/dx for each of INPUTS in the columns' own units. The group's column is per unit
    relative change of mass and inertia together (§G), which along the swept axis is
    m · dU_F/dm: divided by the mass here."""
    columns = []
    for name, parameter in zip(INPUTS, GRADIENTS):
        label = "+".join(parameter) if isinstance(parameter, list) else parameter
        gradient = frame[f"d_flutter_speed_m_s/d_{label}"].to_numpy(dtype=float)
        columns.append(gradient / frame[name].to_numpy(dtype=float) if isinstance(parameter, list) else gradient)
    gradients = np.column_stack(columns)
    if np.isnan(gradients).any():
        raise RuntimeError("a training design has no flutter-speed gradient (gradient_nonsmooth): see its status")
    return gradients


def fit_and_test_gekpls(train: pd.DataFrame, test: pd.DataFrame) -> float:
    """Fits GEKPLS on `train` (values and gradients, inputs scaled to [0, 1]) and returns the
    hold-out RMS relative error of the flutter speed on `test`."""
    from smt.surrogate_models import GEKPLS

    x, y = inputs(train), train["flutter_speed_m_s"].to_numpy()
    lo, hi = x.min(axis=0), x.max(axis=0)
    dimensions = x.shape[1]
    model = GEKPLS(theta0=[1e-1] * dimensions, n_comp=dimensions, xlimits=np.array([[0.0, 1.0]] * dimensions),
                   extra_points=1, print_global=False, n_start=1)
    scaled = (x - lo) / (hi - lo)
    model.set_training_values(scaled, y)
    # Chain rule for the scaling: dU/dx' = dU/dx · (hi − lo).
    for k, gradient in enumerate((input_gradients(train) * (hi - lo)).T):
        model.set_training_derivatives(scaled, gradient, k)
    model.train()
    truth = test["flutter_speed_m_s"].to_numpy()
    predicted = model.predict_values((inputs(test) - lo) / (hi - lo)).ravel()
    return float(np.sqrt(np.mean(((predicted - truth) / truth) ** 2)))


def main() -> int:
    started = time.perf_counter()
    train = dataset("sobol", 64, seed=1, gradients=True)
    test = dataset("lhs", 32, seed=7)
    swept = time.perf_counter()
    rms, extra = fit_and_test(train, test)
    fitted = time.perf_counter()
    gekpls = fit_and_test_gekpls(train, test)
    print(f"sweeps {swept - started:.2f} s (training set with gradients), KRG fit {fitted - swept:.2f} s, GEKPLS fit {time.perf_counter() - fitted:.2f} s")
    print(f"flutter speed {train['flutter_speed_m_s'].min():.1f} … {train['flutter_speed_m_s'].max():.1f} m/s")
    print(f"hold-out RMS relative error, {len(train)} training designs: KRG {100 * rms:.4f} % (max {100 * extra['max_relative']:.4f} %), "
          f"GEKPLS {100 * gekpls:.4f} % (predicting the mean: {100 * extra['mean_predictor_rms']:.2f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
