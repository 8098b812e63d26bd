"""Actuator inputs: control-surface deflections (control derivatives of the case file) in the
exact transfer, the lumped model and the nonlinear model.

A deflection is a body load ``q S (C_x_delta, C_z_delta, b C_m_delta)`` per radian (elevator;
``C_Y_delta, b C_l_delta, b C_n_delta`` for the rudder); the references are the existing body
force and moment inputs mixed by that load, computed here from the case's dynamic pressure.
"""

import numpy as np
import pytest

import tethercs as tc
from tethercs.nonlinear import NONLINEAR_INPUTS, NonlinearModel

CONTROLS = {"C_x_delta": 0.05, "C_z_delta": -0.4, "C_m_delta": -0.12,
            "C_Y_delta": 0.3, "C_l_delta": 0.01, "C_n_delta": -0.09}


@pytest.fixture(scope="module")
def finned(delaurier):
    sys = delaurier
    for name, value in CONTROLS.items():
        sys = sys.replace(f"body.derivatives.{name}", value)
    return sys


def _loads(sys):
    """Force and moment per radian, by hand: q S C and q S b C."""
    eq = sys.equilibrium()
    qs = eq.dynamic_pressure * sys.body.reference_area
    b = sys.body.reference_length
    elevator = {"F_x": qs * CONTROLS["C_x_delta"], "F_z": qs * CONTROLS["C_z_delta"],
                "M_y": qs * b * CONTROLS["C_m_delta"]}
    rudder = {"F_y": qs * CONTROLS["C_Y_delta"], "M_x": qs * b * CONTROLS["C_l_delta"],
              "M_z": qs * b * CONTROLS["C_n_delta"]}
    return {"delta_e": elevator, "delta_r": rudder}


@pytest.mark.parametrize("plane, delta", [("longitudinal", "delta_e"), ("lateral", "delta_r")])
def test_a_deflection_is_its_body_loads_in_the_exact_and_lumped_models(finned, plane, delta):
    mix = _loads(finned)[delta]
    s = np.array([0.004j, 0.03j, -0.01 + 0.2j])
    G = tc.transfer(finned, plane)
    H = G(s)
    names = G.input_labels
    reference = sum(v * H[:, names.index(k)] for k, v in mix.items())
    column = H[:, names.index(delta)]
    # the same linear algebra on a different right-hand side: rounding only
    assert np.allclose(column, reference, rtol=1e-9, atol=1e-12 * np.abs(reference).max())
    L = tc.lumped_ss(finned, plane, elements=12)
    B = L.B
    labels = list(L.input_labels)
    assert np.allclose(B[:, labels.index(delta)],
                       sum(v * B[:, labels.index(k)] for k, v in mix.items()), rtol=1e-12,
                       atol=1e-12 * np.abs(B).max())


def test_no_control_derivatives_no_deflection_load(delaurier):
    G = tc.transfer(delaurier, "longitudinal", inputs="delta_e")
    assert np.all(G(np.array([0.01j, 0.1j])) == 0)


def test_nonlinear_deflection_is_its_body_loads_by_finite_differences(finned):
    model = NonlinearModel(finned, 4)
    eq = model.equilibrium()
    loads = _loads(finned)
    index = NONLINEAR_INPUTS.index

    def rate(name, step):
        u = eq.inputs.copy()
        u[index(name)] += step
        up = model.derivative(eq.state, u)
        u[index(name)] -= 2 * step
        return (up - model.derivative(eq.state, u)) / (2 * step)

    # The body's axes at the lumped equilibrium: the control loads turn with the body, the
    # F and M inputs act along the trim axes F.
    from tethercs.nonlinear import _euler_rotation
    rotation = _euler_rotation(model._unpack(eq.state)[4])
    forces, moments = ("F_x", "F_y", "F_z"), ("M_x", "M_y", "M_z")
    for delta, mix in loads.items():
        got = rate(delta, 1e-4)
        body = np.array([mix.get(k, 0.0) for k in forces + moments])
        world = np.concatenate([rotation @ body[:3], rotation @ body[3:]])
        # The 4-link equilibrium sits ~1 m off the exact one: the density there, which scales
        # the derivatives, differs by 7e-5 (the tolerance)
        want = sum(v * rate(k, 1.0) for k, v in zip(forces + moments, world))
        assert np.allclose(got, want, rtol=2e-4, atol=1e-9 * np.abs(want).max())
        compiled = np.asarray(model.compiled(eq.state, np.eye(len(NONLINEAR_INPUTS))[index(delta)]
                                             * 1e-4 + eq.inputs)).ravel()
        base = np.asarray(model.compiled(eq.state, eq.inputs)).ravel()
        assert np.allclose((compiled - base) / 1e-4, want, rtol=3e-4,
                           atol=1e-7 * np.abs(want).max())


def test_control_derivatives_are_read_from_a_case_file_and_checked(tmp_path):
    path = tmp_path / "c.toml"
    tc.save_case(tc.load_case("delaurier1972").replace("body.derivatives.C_m_delta", -0.2),
                 path)
    assert "C_m_delta" in path.read_text()
    assert tc.load_case(path).body.derivatives.C_m_delta == -0.2
    bad = path.read_text().replace("C_m_delta = -0.2", "C_m_delta = 1e9")
    path.write_text(bad)
    with pytest.raises(tc.CaseError, match="C_m_delta"):
        tc.load_case(path)
