"""The paper's lumped model (a string of masses) with point bodies along the cable: a node at
each body with its mass, drag damping and altitude stiffness, the tension's jump there, and
each half cell's slope term on its own side.

Against the certified exact roots of the paper's theory with bodies (validated against closed
forms in tests/test_bodies_exact.py), DeLaurier's case with its payload pod: the three
dominant roots of 20 and 40 elements, extrapolated as N^-2, agree to 6e-8..7e-6 in both planes
(bound 2e-5). A central difference of the slope across the body (y' jumps there) left a first
order error of 1e-5 that the extrapolation could not remove.
"""

import numpy as np
import pytest

import tethercs as tc
from convergence import assert_extrapolates_to, nearest, slowest_oscillatory


@pytest.mark.parametrize("plane", tc.PLANES)
@pytest.mark.parametrize("position", [None, 1000.0])
def test_string_lumped_converges_with_a_point_body(plane, position):
    sys = tc.load_case("delaurier1972_payload")
    if position is not None:  # a quarter of the way up (a piece of 1 in 4 of the links)
        sys = sys.replace("cable.bodies.payload.position", position * 0.3048)
    rs = tc.roots(sys, plane, in_plane="delaurier")
    coarse, fine = (np.linalg.eigvals(tc.lumped_ss(sys, plane, n, in_plane="delaurier").A)
                    for n in (20, 40))
    assert_extrapolates_to(coarse, fine, slowest_oscillatory(rs), fine_bar=3e-3)


def test_a_body_of_nothing_is_the_plain_cable():
    # on the same nodes; the body's node takes its half cells' slope terms one-sided, which
    # differs from the plain central difference at second order: 1.2e-6 on the slow roots
    plain = tc.load_case("delaurier1972")
    nothing = plain.replace("cable.bodies", (tc.PointBody(name="nil",
                                                          position=0.5 * plain.cable.length),))
    for plane in tc.PLANES:
        a, b = (np.linalg.eigvals(tc.lumped_ss(s, plane, 20, in_plane="delaurier").A)
                for s in (plain, nothing))
        slow = a[np.abs(a) < 1.0]
        assert slow.size >= 4
        assert np.allclose(nearest(b, slow), slow, rtol=3e-6, atol=0)


def test_bodies_the_lumped_model_cannot_take_are_refused():
    # the paper's theory takes a rigid body laterally only (its pitch moves the cable above
    # it along itself): in the plane it names the coupled theory
    tandem = tc.load_case("tandem_aerostat")
    with pytest.raises(tc.CaseError, match="analysis.in_plane.*'coupled'.*'lower'"):
        tc.lumped_ss(tandem, "longitudinal", 10, in_plane="delaurier")


@pytest.mark.parametrize("plane, inp, out", [("lateral", "F_y", "y_A"),
                                             ("longitudinal", "M_y", "theta")])
def test_string_lumped_response_meets_the_exact_response_with_a_body(plane, inp, out):
    # the top body's exact response through the junction (tethercs.junction_response):
    # 40 elements 1e-6..3e-5 off, 20/40 extrapolated 5e-10..1.3e-6 (bound 5e-6)
    sys = tc.load_case("delaurier1972_payload")
    omega = np.array([0.05, 0.2, 0.6])
    exact = np.asarray(tc.frequency_response(sys, omega, plane, inputs=inp,
                                             outputs=out).frdata).ravel()
    lumped = [np.asarray(tc.lumped_ss(sys, plane, n, inputs=inp, outputs=out,
                                      in_plane="delaurier")(1j * omega)).ravel()
              for n in (20, 40)]
    assert np.all(np.abs(lumped[1] / exact - 1.0) < 1e-4)
    extrapolated = (4.0 * lumped[1] - lumped[0]) / 3.0
    np.testing.assert_array_less(np.abs(extrapolated / exact - 1.0), 5e-6)
