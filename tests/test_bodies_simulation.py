"""The nonlinear simulation's outputs include each body along the cable's own signals
(NonlinearModel.body_outputs), named as the linear models name them.

Reference: the linear lumped models' step responses to a small gust (0.01 m/s in w and v):
in the plane the linearised nonlinear model (coupled theory), laterally the paper's string of
masses, an independent reduction of the same cable. A wrong sign, component or state would be
off by its whole size; measured 4e-4..4e-3 of each output's largest value (the gust's
nonlinearity and, laterally, the two reductions' O(h^2) difference at 24 links), bound 1e-2.
"""

import control as ct
import numpy as np
import pytest

import tethercs as tc

TIMEPTS = np.linspace(0.0, 30.0, 7)
GUST = 0.01  # m/s


@pytest.mark.parametrize("case", ["delaurier1972_payload", "tandem_aerostat"])
def test_body_outputs_follow_the_linear_models(case):
    sys = tc.load_case(case)
    model = tc.NonlinearModel(sys, 24)
    names, _ = model.body_outputs()
    response = model.simulate(TIMEPTS, inputs={"v_gust": GUST, "w_gust": GUST})
    simulated = dict(zip(response.output_labels, response.outputs))
    assert set(names) <= set(simulated)
    compared = 0
    for plane, gust in (("longitudinal", "w_gust"), ("lateral", "v_gust")):
        options = {"in_plane": "coupled"} if plane == "longitudinal" else {}
        mine = [n for n in names if n in tc.lumped_ss(sys, plane, 24, **options).output_labels]
        G = tc.lumped_ss(sys, plane, 24, inputs=gust, outputs=mine, **options)
        linear = ct.forced_response(G, TIMEPTS, np.full(TIMEPTS.size, GUST)).outputs
        for name, expected in zip(mine, np.reshape(linear, (len(mine), -1))):
            error = np.max(np.abs(simulated[name] - expected)) / np.max(np.abs(expected))
            assert error < 1e-2, name
            compared += 1
    assert compared == len(names)  # every body output has a linear counterpart


def test_the_io_system_has_the_simulations_outputs():
    # io_system (and control.linearize on it) carries the outputs simulate gives, the bodies'
    # own included. References: a displaced state read directly (the lower body's mass
    # centre moved by 1 cm along z, turned by 1 mrad in pitch) and the coupled lumped model,
    # whose body rows are built separately (tethercs.theories.coupled): measured 2e-11.
    sys = tc.load_case("tandem_aerostat")
    model = tc.NonlinearModel(sys, 6)
    nl = model.io_system()
    response = model.simulate(TIMEPTS[:2])
    assert list(nl.output_labels) == list(response.output_labels)
    x = nl.x_eq.copy()
    names = list(model.state_names)
    x[names.index("lower_cm_z")] += 0.01
    x[names.index("lower_theta")] += 1e-3
    y = dict(zip(nl.output_labels, nl.output(0.0, x, nl.u_eq)))
    assert y["lower_z_cm"] == pytest.approx(0.01, abs=1e-12)
    assert y["lower_theta"] == pytest.approx(1e-3, abs=1e-12)
    assert abs(y["lower_x_cm"]) < 1e-12
    mine = ["lower_x_cm", "lower_z_cm", "lower_theta"]
    linear = ct.linearize(nl, nl.x_eq, nl.u_eq)[mine, "w_gust"]
    G = tc.lumped_ss(sys, "longitudinal", 6, in_plane="coupled", inputs="w_gust", outputs=mine)
    s = 1j * np.array([0.05, 0.3, 1.0])
    expected = G(s)[:, 0]
    assert np.abs(linear(s)[:, 0] - expected).max() < 1e-9 * np.abs(expected).max()
