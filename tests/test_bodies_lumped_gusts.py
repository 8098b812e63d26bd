"""Gusts and the anchor's motion in the paper's lumped model with bodies along the cable.

Each body's node takes the gust's drag of the point body along its normal, a rigid body its
velocity derivatives' gust loads, each half cell the cable's gust load on its own side of the
body, and the moving anchor pulls the first station. Reference: the exact response through the
junctions (tethercs.junction_response, itself checked against the linearised nonlinear model,
the double pendulum's Lagrangian and reciprocity), from every gust component and the anchor's
motion to the top body's and each body's displacements; and a closed form, a steady side gust
turning the whole system with the wind. The lumped model converges at second
order in h (20, 40, 80 elements: the error falls 4x per halving, 16x once extrapolated), so
20/40/80 extrapolated twice (h^2, h^4) is compared: measured 2e-9..2.6e-7 from the gusts and
1.5e-6..1.8e-6 from the anchor (its end slope difference), bound 5e-6.
"""

import numpy as np
import pytest

import tethercs as tc

OMEGA = np.array([0.05, 0.2, 0.6])

CASES = [
    ("delaurier1972_payload", "lateral", ["v_gust", "y_anchor"], ["y_A", "payload_y_cm"]),
    ("delaurier1972_payload", "longitudinal", ["u_gust", "w_gust", "x_anchor"],
     ["zeta_A", "theta", "payload_zeta", "payload_x_cm"]),
    ("tandem_aerostat", "lateral", ["v_gust", "y_anchor"],  # a rigid body along the cable
     ["y_A", "psi", "lower_y_cm", "lower_phi", "lower_psi"]),
]


def _extrapolated(sys, plane, inputs, outputs):
    L = [np.asarray(tc.lumped_ss(sys, plane, n, inputs=inputs, outputs=outputs,
                                 in_plane="delaurier")(1j * OMEGA)) for n in (20, 40, 80)]
    once = [(4.0 * b - a) / 3.0 for a, b in zip(L[:-1], L[1:])]
    return L[-1], (16.0 * once[1] - once[0]) / 15.0


@pytest.mark.parametrize("case, plane, inputs, outputs", CASES)
def test_gusts_and_anchor_meet_the_exact_response_through_the_junctions(case, plane, inputs,
                                                                        outputs):
    sys = tc.load_case(case)
    exact = np.asarray(tc.frequency_response(sys, OMEGA, plane, inputs=inputs, outputs=outputs,
                                             in_plane="delaurier").frdata)
    fine, extrapolated = _extrapolated(sys, plane, inputs, outputs)
    assert np.all(np.abs(fine / exact - 1.0) < 2e-2)  # 80 elements alone: 1e-5..6e-3
    np.testing.assert_array_less(np.abs(extrapolated / exact - 1.0), 5e-6)


@pytest.mark.parametrize("case", ["delaurier1972_payload", "tandem_aerostat"])
def test_a_steady_side_gust_turns_the_whole_system_with_the_wind(case):
    # closed form: in a uniform wind U a steady side gust v turns the wind by -v/U, and the
    # whole equilibrium with it about the vertical through the anchor: each point at a
    # horizontal distance x downwind moves x v / U to starboard, every body yaws by -v/U and
    # none rolls. Zero frequency, 20/40 elements extrapolated in h^2: measured 6e-8 on the
    # displacements (bound 1e-6), the yaw angles to round-off (bound 1e-12)
    sys = tc.load_case(case)
    assert sys.environment.wind_profile == "uniform"
    eq = tc.linearize(sys).equilibrium
    body, U = eq.bodies[0], sys.environment.wind_speed
    outputs = ["y_A", "psi", "phi", f"{body.name}_y_cm"]
    if not isinstance(sys.cable.bodies[0], tc.PointBody):  # a rigid body: its own rotations
        outputs[3:] = [f"{body.name}_psi", f"{body.name}_phi"]
    gains = [np.asarray(tc.lumped_ss(sys, "lateral", n, inputs="v_gust",
                                     outputs=outputs)(0j)).real.ravel() for n in (20, 40)]
    gain = dict(zip(outputs, (4.0 * gains[1] - gains[0]) / 3.0))
    assert gain["y_A"] * U == pytest.approx(eq.offset, rel=1e-6)
    rotations = {n: g for n, g in gain.items() if n.endswith(("psi", "phi"))}
    for name, value in rotations.items():
        expected = -1.0 / U if name.endswith("psi") else 0.0
        assert abs(value - expected) < 1e-12, name
    if f"{body.name}_y_cm" in gain:
        assert gain[f"{body.name}_y_cm"] * U == pytest.approx(body.x, rel=1e-6)
