"""The coupled plant's derivative in s, carried through its integration (the sections'
exponentials, the imbedding, the body's equations and the output maps), and the closed loop
that uses it: one plant integration a point instead of five."""

import functools

import control
import numpy as np
import pytest

import tethercs as tc
from tethercs.frequency import ExactTransfer

POINTS = np.array([0.003j, 0.02 + 0.05j, -0.01 + 0.2j, 0.7j, -0.3 + 2.0j, 3.5j])


@pytest.fixture(scope="module", params=["windy300", "delaurier1972"])
def plant(request):
    """The coupled theory's full longitudinal transfer (every input, the winch's too) on
    fixed sections, so that the references differentiate the very function evaluated."""
    sys_ = tc.load_case(request.param).replace("analysis.in_plane", "coupled")
    return tc.transfer(sys_, "longitudinal", segments=64)


def _relative(a, b):
    """Entry-wise difference relative to the largest entry of each output row at each s."""
    return np.abs(a - b) / np.abs(b).max(axis=2, keepdims=True)


def test_the_carried_derivative_is_the_cauchy_formulas(plant):
    # the Cauchy circle 1e-4 |s| (1e-6 at the lowest point): its truncation (r/d)^4 and its
    # rounding (1e-16/1e-4 of the scale) are below 1e-10; measured 5e-11 and 2e-10
    value, slope = plant._evaluate_derivative(POINTS)
    radius = 1e-4 * np.maximum(np.abs(POINTS), 0.01)
    cauchy_value, cauchy = ExactTransfer._evaluate_derivative(plant, POINTS, radius)
    assert np.array_equal(value, cauchy_value)
    assert _relative(slope, cauchy).max() < 1e-8


def test_the_carried_derivative_is_a_centred_differences(plant):
    # the fourth-order centred difference with h = 1e-4 |s|: truncation (h/d)^4 / 30 and
    # rounding 1e-16 / 1e-4 below 1e-9 (d the distance to the nearest pole, >= 0.03 |s| here)
    slope = plant._evaluate_derivative(POINTS)[1]
    h = 1e-4 * np.maximum(np.abs(POINTS), 0.01)
    f = {k: plant._evaluate(POINTS + k * h) for k in (-2, -1, 1, 2)}
    centred = (8 * (f[1] - f[-1]) - (f[2] - f[-2])) / (12 * h[:, None, None])
    assert _relative(slope, centred).max() < 1e-8


@pytest.fixture(scope="module")
def winch_loop():
    """The winch tension controller of the tutorial on the coupled theory (tolerance 1e-6)."""
    sys_ = tc.load_case("delaurier1972").replace("analysis.stratification", "consistent")
    k, ww, zw = 1e-3, 0.5, 0.7
    K = control.tf([-k * ww**2], [1.0, 2 * zw * ww, ww**2, 0.0], inputs="tension_anchor",
                   outputs="winch_l", name="winch")
    return tc.feedback(sys_, K, in_plane="coupled", tolerance=1e-6)


def test_the_closed_loop_integrates_the_plant_once_a_point(winch_loop, monkeypatch):
    f = winch_loop.characteristic()
    rng = np.random.default_rng(3)
    s = rng.uniform(-0.1, 0.05, 40) + 1j * rng.uniform(-0.1, 0.1, 40)
    engine = winch_loop.plant._engine
    integrated = []
    imbedding = engine.imbedding

    def counted(sigma, *args, **kwargs):
        integrated.append(sigma.size)
        return imbedding(sigma, *args, **kwargs)

    monkeypatch.setattr(engine, "imbedding", counted)
    exact = f.evaluate(s)[1]
    assert sum(integrated) == s.size
    # the same chi'/chi as with G' by the Cauchy formula (its circle a tenth of the distance
    # to the nearest open-loop root: error (1/10)^4 of the distance's scale at worst; measured
    # 7e-12 over 1000 points of the tutorial's region)
    monkeypatch.setattr(winch_loop.plant, "_evaluate_derivative", functools.partial(
        ExactTransfer._evaluate_derivative, winch_loop.plant))
    cauchy = f.evaluate(s)[1]
    assert sum(integrated) == 6 * s.size
    assert np.abs(exact - cauchy).max() < 1e-8 * np.abs(cauchy).max()
