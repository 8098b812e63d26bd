"""Controller design on the exact plant (tethercs.tuning): a tuned thruster loop improves the
certified closed-loop abscissa, meets its margin and gain constraints on the exact loop, and
holds the nonlinear lumped-mass model after a gust."""

import numpy as np
import pytest

import tethercs as tc
from tethercs.tuning import pid_family


@pytest.fixture(scope="module")
def tuned(delaurier):
    # a station-keeping thruster: a PD with a 2 s filter on x_cm through F_x
    return tc.tune(delaurier, pid_family("x_cm", "F_x", 2.0, integral=False), [20.0, 500.0],
                   bounds=[(1.0, 1e4), (10.0, 1e5)], stability_margin=0.6, max_gain=1500.0,
                   maxiter=15)


def test_tuned_loop_is_better_and_meets_its_constraints_on_a_fresh_check(delaurier, tuned):
    assert tuned.met and tuned.roots.certified and tuned.roots.covers
    assert tuned.final_abscissa < 1.5 * tuned.initial_abscissa  # at least 50 % faster decay
    # a fresh closed loop from the tuned parameters: certified roots and exact margins
    fresh = tc.feedback(delaurier, pid_family("x_cm", "F_x", 2.0, integral=False)(
        tuned.parameters))
    rs = tc.roots(fresh)
    assert rs.certified and rs.spectral_abscissa == pytest.approx(tuned.final_abscissa,
                                                                  rel=1e-6)
    assert tc.loop_margins(fresh).sm >= 0.6
    K = fresh.controller
    peak = abs(np.asarray(K.D).item()) + abs((np.asarray(K.C) @ np.linalg.solve(
        -np.asarray(K.A), np.asarray(K.B))).item())  # |K| is largest at 0 or infinity here
    assert tuned.peak_gain <= 1500.0 and peak >= tuned.peak_gain * 0.99


def test_tuned_loop_holds_the_nonlinear_model_after_a_gust(delaurier, tuned):
    t = np.linspace(0.0, 400.0, 401)
    gust = {"u_gust": np.where(t < 20.0, 1.0, 0.0)}  # 1 m/s less wind for 20 s (u_gust = -dU)
    closed = tuned.loop.nonlinear_response(t, gust, elements=6)
    opened = tc.NonlinearModel(delaurier, 6).simulate(t, inputs=gust)
    x_closed = closed.outputs[list(closed.output_labels).index("x_cm")]
    x_open = opened.outputs[list(opened.output_labels).index("x_cm")]
    thrust = closed.outputs[list(closed.output_labels).index("F_x_command")]
    assert np.all(np.isfinite(x_closed))
    assert np.abs(x_closed).max() < 0.2 * np.abs(x_open).max()  # the thruster holds the body
    # decays at about the tuned rate: 380 s after the gust, far below the open loop's swing
    assert np.abs(x_closed[-100:]).max() < 1e-3 * np.abs(x_open[-100:]).max()
    assert np.abs(thrust).max() <= 1500.0 * np.abs(x_closed).max() * 1.01


def test_bad_tuning_arguments_are_refused(delaurier):
    family = pid_family("x_cm", "F_x", 2.0, integral=False)
    with pytest.raises(tc.CaseError, match="x0"):
        tc.tune(delaurier, family, [0.0, 500.0])
    with pytest.raises(tc.CaseError, match="bounds"):
        tc.tune(delaurier, family, [20.0, 500.0], bounds=[(30.0, 40.0), (10.0, 1e3)])
    with pytest.raises(tc.CaseError, match="stability_margin"):
        tc.tune(delaurier, family, [20.0, 500.0], stability_margin=-1.0)
