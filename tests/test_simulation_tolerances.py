"""Integrator tolerances of the nonlinear simulation chosen by the links' stiffness."""

import numpy as np
import pytest
from cli_helpers import one_line_error, run

import tethercs as tc
from tethercs.nonlinear import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, NonlinearModel

TENSION = NONLINEAR_OUTPUTS.index("tension_A")


@pytest.fixture(scope="module")
def model(delaurier):
    return NonlinearModel(delaurier, 10)


def vertical_gust_run(model, duration=40.0, **tolerances):
    """The CLI's response to a 1 m/s vertical gust with a 10 s (1 - cos) rise: tension_A."""
    t = np.linspace(0.0, duration, 161)
    table = np.zeros((len(NONLINEAR_INPUTS), t.size))
    table[NONLINEAR_INPUTS.index("w_gust")] = 0.5 * (1 - np.cos(np.pi * np.minimum(t, 10) / 10))
    return model.simulate(t, inputs=table, **tolerances).outputs[TENSION]


def test_tolerance_scales_follow_the_link_stiffness(model):
    # an error e in a node position changes a link's tension by EA e / h: the position scale
    # is the static stretch of a link, so rtol times it costs rtol times the largest tension
    scales = model.tolerance_scales()
    position = model.stretch * model.link_length
    assert scales[model.state_names.index("x_1")] == pytest.approx(position)
    assert scales[model.state_names.index("cm_z")] == pytest.approx(position)
    tension = model.axial_stiffness * position / model.link_length
    assert tension == pytest.approx(np.max(model.reference.profile.tension))
    assert scales[model.state_names.index("vz_1")] == 1.0


def test_default_rtol_follows_the_link_damping(delaurier, model):
    # D e / h for a velocity error e = rtol * 1 m/s is 1e-3 of the largest static tension
    fine = NonlinearModel(delaurier, 200)
    for m in (model, fine):
        tension = m.axial_stiffness * m.stretch
        expected = min(1e-5, 1e-3 * tension * m.link_length / m.axial_damping)
        assert m.default_rtol() == pytest.approx(expected)
    assert model.default_rtol() == 1e-5 and fine.default_rtol() < 1e-6


def test_default_tolerances_remove_the_spurious_tension_spikes(model):
    # Reference: the same run at rtol 1e-8. The former default (an absolute tolerance equal
    # to rtol in metres, 1e-5 m against a static link stretch of 1.2e-4 m) left tension errors
    # of 55 N over these 40 s; the stiffness-based tolerances at the same rtol leave 2.25 N (bounds
    # with a factor 2-4 of margin; both measured on this 10-link case).
    reference = vertical_gust_run(model, rtol=1e-8)
    default = vertical_gust_run(model)
    former = vertical_gust_run(model, rtol=1e-5, atol=1e-5)
    assert np.max(np.abs(default - reference)) < 5.0
    assert np.max(np.abs(former - reference)) > 10.0


def test_a_slack_end_link_gives_no_negative_tension(model):
    # The body kicked alone (1 m/s forward and sideways, the cable at rest) shortens the last
    # link at once: its damped tension drops to zero. The extrapolated tension at A must not
    # go below zero (it read -8880 N against a static 6100 N before).
    x0 = model.equilibrium().state.copy()
    for name in ("cm_vx", "cm_vy"):
        x0[model.state_names.index(name)] = 1.0
    eq = model.equilibrium()
    points, speeds, _ = model._kinematics(x0, np.zeros(len(NONLINEAR_INPUTS)))
    assert model._links(points, speeds, np.zeros(len(NONLINEAR_INPUTS)))[0][-1] == 0.0  # slack
    static = 1.5 * eq.tension[-1] - 0.5 * eq.tension[-2]  # the extrapolated static tension
    change = model.outputs(x0, np.zeros(len(NONLINEAR_INPUTS)))[TENSION]
    assert change == pytest.approx(-static)


def test_simulate_rtol_on_the_command_line(capsys, tmp_path):
    path = tmp_path / "gust.png"
    code, out, _ = run(capsys, "simulate", "delaurier1972", "--gust", "0", "1", "0",
                       "--duration", "5", "--elements", "4", "--rtol", "1e-4", "-o", str(path))
    assert code == 0 and path.stat().st_size > 0
    code, _, err = run(capsys, "simulate", "delaurier1972", "--rtol", "0.5",
                       "-o", str(tmp_path / "bad.png"))
    message = one_line_error(code, err)
    assert "rtol" in message and "0.5" in message
    assert not (tmp_path / "bad.png").exists()


def test_bad_tolerances_are_rejected(model):
    with pytest.raises(tc.CaseError, match="rtol"):
        model.simulate([0.0, 1.0], rtol=0.0)
    with pytest.raises(tc.CaseError, match="atol"):
        model.simulate([0.0, 1.0], atol=-1.0)
