"""Closed loops on the exact plant (tethercs.feedback): the closed-loop characteristic
function and its certified roots, the closed-loop responses and the lumped closed loop.

References: a rigid body on a light string with a PD on a thruster, whose closed-loop matrix
is written here by hand; the lumped closed loop's eigenvalues (second-order convergence in
the element count); python-control's own ``feedback`` on the exact frequency response.
"""

import control
import numpy as np
import pytest
from systems import TAU, hand_closed_loop, hanging_body, pd

import tethercs as tc

@pytest.mark.parametrize("in_plane", ["delaurier", "coupled"])
def test_pd_on_a_thruster_matches_the_hand_closed_loop_matrix(in_plane):
    hand = np.linalg.eigvals(hand_closed_loop()[0])
    cl = tc.feedback(hanging_body(), pd(), in_plane=in_plane, tolerance=1e-12)
    assert (cl.plane, cl.inputs, cl.outputs) == ("longitudinal", ["F_x"], ["x_cm"])
    rs = tc.roots(cl, region=(-10.0, 1.0, -6.0, 6.0))
    assert rs.certified and rs.count == 5
    order = lambda z: z[np.lexsort((z.real, z.imag))]  # noqa: E731
    # 1e-10: the string's next term is (rho_c L / m)^2 ~ 1e-18; the roots are to 1e-12
    np.testing.assert_allclose(order(rs.roots), order(hand), rtol=1e-10, atol=1e-10)
    # the printed set says it is a closed loop's, with its controller and loop signals
    text = str(rs).splitlines()
    assert text[0].startswith("longitudinal closed-loop roots")
    assert text[1].strip() == (f"closed loop: controller {cl.controller_name} from x_cm to "
                               "F_x, sign -1")
    assert "closed-loop" in rs._summary() and "x_cm" in rs._summary()


def test_closed_loop_function_is_chi_times_the_loop_determinant():
    # chi_cl / chi = a_K(s) (1 + K G) for SISO: the controller's denominator and the return
    # difference, from python-control's own evaluation of K and the exact G
    cl = tc.feedback(hanging_body(), pd(), in_plane="delaurier", tolerance=1e-12)
    f = cl.characteristic()
    s = np.array([0.3 + 1.1j, -2.0 + 0.5j, 0.05j])
    ratio = f(s) / f.open(s)
    G = tc.transfer(hanging_body(), "longitudinal", inputs="F_x", outputs="x_cm")(s)
    K = np.array([complex(pd()(z)) for z in s])
    np.testing.assert_allclose(ratio, (TAU * s + 1.0) * (1.0 + K * G) / TAU, rtol=1e-9)
    # chi_cl'/chi_cl against a centred difference of log chi_cl
    h = 1e-6
    numeric = (np.log(f(s + h) / f(s - h))) / (2 * h)
    np.testing.assert_allclose(f.evaluate(s)[1], numeric, rtol=1e-6)


@pytest.fixture(scope="module")
def delaurier_pitch():
    """A pitch stiffener-damper on theta through M_y of the packaged case."""
    K = control.tf([2e6, 1e6], [0.5, 1.0], inputs="theta", outputs="M_y")
    return tc.feedback(tc.load_case("delaurier1972"), K)


def test_exact_closed_loop_roots_are_the_limit_of_the_lumped_closed_loop(delaurier_pitch):
    rs = tc.roots(delaurier_pitch)
    assert rs.certified and rs.covers and rs.stable
    slow = rs.roots[(rs.roots.imag >= 0) & (np.abs(rs.roots) < 0.6)]
    errors = []
    for n in (10, 20, 40):
        ev = np.linalg.eigvals(delaurier_pitch.lumped_ss(n).A)
        errors.append(np.array([np.min(np.abs(ev - z)) / abs(z) for z in slow]))
    ratios = errors[1] / errors[2]
    assert np.all((3.0 < ratios) & (ratios < 5.0)), ratios  # O(N^-2)
    assert errors[2].max() < 1e-3


def test_controller_pole_and_zero_at_open_loop_roots_lose_and_invent_nothing(delaurier):
    p = tc.roots(delaurier, "longitudinal").dominant
    # a zero on the dominant open-loop pair (it stays a closed-loop root: the loop cannot see
    # it) and a pole pair 1e-4 beside it
    q = p * (1 + 1e-4j)
    num = np.real(np.poly([p, np.conj(p)])) * 3e5
    den = np.real(np.poly([q, np.conj(q), -0.4]))
    K = control.tf(num, den, inputs="theta", outputs="M_y")
    cl = tc.feedback(delaurier, K)
    rs = tc.roots(cl)
    assert rs.certified and int(rs.multiplicity.sum()) == rs.count
    assert np.min(np.abs(rs.roots - p)) < 1e-7 * abs(p)  # the cancelled mode is still there
    # the lumped closed loop has as many roots in the region (away from its faster modes)
    x0, x1, y0, y1 = rs.region
    ev = np.linalg.eigvals(cl.lumped_ss(60).A)
    inside = ev[(ev.real > x0) & (ev.real < x1) & (ev.imag > y0) & (ev.imag < y1)]
    assert len(inside) == rs.count


def test_closed_loop_response_against_python_control_feedback(delaurier_pitch):
    omega = np.logspace(-3, 0.5, 60)
    G = tc.frequency_response(tc.load_case("delaurier1972"), omega, "longitudinal",
                              inputs="M_y", outputs=["theta", "x_cm"])
    theta_only = control.ss([], [], [], [[1.0, 0.0]])  # the controller reads theta
    reference = control.feedback(G, control.ss(delaurier_pitch.controller) * theta_only)
    ours = delaurier_pitch.frequency_response(omega, inputs="M_y", outputs=["theta", "x_cm"])
    assert ours.input_labels == ["M_y"] and ours.output_labels == ["theta", "x_cm"]
    np.testing.assert_allclose(ours.complex, reference.complex, rtol=1e-7)
    lumped = control.frequency_response(delaurier_pitch.lumped_ss(40)[["theta", "x_cm"],
                                                                      "M_y"], omega)
    np.testing.assert_allclose(lumped.complex, ours.complex, rtol=2e-2)


def test_bad_controllers_are_refused(delaurier):
    with pytest.raises(tc.CaseError, match="proper"):
        tc.feedback(delaurier, control.tf([1.0, 2.0, 0.0], [1.0, 0.0], inputs="theta",
                                          outputs="M_y"))
    with pytest.raises(tc.CaseError, match="dt"):
        tc.feedback(delaurier, control.tf([1.0], [1.0, 0.5], 0.1, inputs="theta",
                                          outputs="M_y"))
    with pytest.raises(tc.CaseError, match="controller"):
        tc.feedback(delaurier, np.eye(2))
    with pytest.raises(tc.CaseError, match="plane"):
        tc.feedback(delaurier, control.tf([1.0], [1.0, 1.0]))
    with pytest.raises(tc.CaseError, match="outputs"):
        tc.feedback(delaurier, control.tf([1.0], [1.0, 1.0]), inputs="M_y", outputs="psi",
                    plane="longitudinal")
    with pytest.raises(tc.CaseError, match="sign"):
        tc.feedback(delaurier, control.tf([1.0], [1.0, 1.0], inputs="theta", outputs="M_y"),
                    sign=0)
    with pytest.raises(TypeError):
        tc.feedback(delaurier, control.tf([1.0], [1.0, 1.0], inputs="theta", outputs="M_y"),
                    gain=2)


def test_a_mode_the_loop_barely_moves_is_found_beside_its_open_loop_root():
    # A weak PD on the finless balloon in a light wind moves its slow mode by only ~1e-6
    # rad/s: the closed-loop root lies closer to the open-loop root (a pole of G) than the
    # circle G' used to be taken on, so Newton's method went to the open-loop root and the
    # closed-loop one was dropped, uncertified (found 14 of 16).
    from tethercs.design import Variable, design_system
    from tethercs.fins import FinGeometry

    case = tc.load_case("delaurier1972").replace({
        "analysis.in_plane": "delaurier", "environment.wind_speed": 4.0,
        "body.derivatives.C_mq": 0.5})
    sys = design_system(case, [Variable("horizontal_fin_area", 0, 20)], [0.0],
                        fins=FinGeometry(horizontal_arm=20.0))
    K = control.ss([], [], [], [[1e3, 1e3]], inputs=["theta", "q"], outputs="M_y")
    cl = tc.feedback(sys, K, tolerance=1e-6)
    rs = tc.roots(cl)
    assert rs.certified and int(rs.multiplicity.sum()) == rs.count == 16, rs.notes
    p = tc.roots(sys, "longitudinal", tolerance=1e-6).roots
    p = p[np.argmin(np.abs(p - (-0.00995 + 0.0182j)))]
    k = np.argmin(np.abs(rs.roots - p))
    z, shift = rs.roots[k], rs.roots[k] - p
    assert 1e-7 < abs(shift) < 1e-5 and abs(shift) > 100 * rs.errors[k]  # not the open root
    # the lumped closed loop's root converges to it as N^-2; the lumped loop's own shift
    # (closed minus open, on the same elements) agrees to 1e-3 of it (its error at 40
    # elements is ~6e-5 of it)
    errors = []
    for n in (10, 20, 40):
        closed = np.linalg.eigvals(cl.lumped_ss(n).A)
        opened = np.linalg.eigvals(tc.lumped_ss(sys, "longitudinal", elements=n,
                                                in_plane="delaurier").A)
        near = closed[np.argmin(np.abs(closed - z))]
        errors.append(abs(near - z))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((3.0 < ratios) & (ratios < 5.0)), ratios
    assert abs(near - opened[np.argmin(np.abs(opened - p))] - shift) < 1e-3 * abs(shift)
