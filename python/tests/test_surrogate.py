"""The surrogate example learns the flutter speed: kriging (KRG) and gradient-enhanced kriging
(GEKPLS, from the sweep's gradient columns) on the same 64 Sobol designs predict 32
Latin-hypercube designs they never saw within 2 % RMS, where predicting the mean misses by ~10 %."""

import numpy as np

import goland_surrogate


def test_kriging_and_gekpls_predict_held_out_flutter_speeds_within_two_percent():
    train = goland_surrogate.dataset("sobol", 64, seed=1, gradients=True)
    test = goland_surrogate.dataset("lhs", 32, seed=7)
    assert len(train) == 64 and len(test) == 32
    rms, extra = goland_surrogate.fit_and_test(train, test)
    # The test is not vacuous: the parameters move the flutter speed well beyond the threshold.
    assert extra["mean_predictor_rms"] > 0.05
    assert rms < 0.02, f"KRG hold-out RMS relative error {rms:.4f}"
    gekpls = goland_surrogate.fit_and_test_gekpls(train, test)
    assert gekpls < 0.02, f"GEKPLS hold-out RMS relative error {gekpls:.4f}"


def test_the_gradient_columns_gekpls_trains_on_match_differences_of_the_flutter_speed():
    """GEKPLS is only as good as its derivatives: the converted dU_F/dx of one design (per unit of
    each input column, the group's relative derivative divided by the mass) against central
    differences of single flutter runs."""
    import barchain

    frame = goland_surrogate.dataset("sobol", 4, seed=3, gradients=True)
    row = frame.iloc[2]
    gradients = goland_surrogate.input_gradients(frame)[2]
    case = barchain.Case.load(goland_surrogate.GOLAND)
    base = {name: row[name] for name in ["structure.EI", "structure.GJ", "structure.mass", "structure.inertia", "structure.x_cg"]}

    def speed(values):
        result = barchain.flutter(case.with_values(values), aero="sst", flow="unsteady", speeds="20:400:10")
        return result.flutter.speed_m_s

    for k, name in enumerate(goland_surrogate.INPUTS):
        h = 1e-4 * abs(base[name])
        up, down = dict(base), dict(base)
        up[name], down[name] = base[name] + h, base[name] - h
        if name == "structure.mass":  # the grouped axis moves the inertia in proportion
            up["structure.inertia"] = base["structure.inertia"] * (1 + h / base[name])
            down["structure.inertia"] = base["structure.inertia"] * (1 - h / base[name])
        difference = (speed(up) - speed(down)) / (2 * h)
        assert np.isclose(gradients[k], difference, rtol=1e-3), f"{name}: {gradients[k]} vs {difference}"
