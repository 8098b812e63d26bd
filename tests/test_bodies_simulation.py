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
