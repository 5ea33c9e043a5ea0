"""The surrogate example learns the flutter speed: kriging on 64 Sobol designs predicts 32
Latin-hypercube designs it never saw within 2 % RMS, where predicting the mean misses by ~10 %."""

import goland_surrogate


def test_kriging_predicts_held_out_flutter_speeds_within_two_percent():
    train = goland_surrogate.dataset("sobol", 64, seed=1)
    test = goland_surrogate.dataset("lhs", 32, seed=7)
    assert len(train) == 64 and len(test) == 32
    rms, extra = goland_surrogate.fit_and_test(train, test)
    # The test is not vacuous: the parameters move the flutter speed well beyond the threshold.
    assert extra["mean_predictor_rms"] > 0.05
    assert rms < 0.02, f"hold-out RMS relative error {rms:.4f}"
