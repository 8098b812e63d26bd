"""The closed-loop root condition co-design needs, built from the body's end condition.

For a loop from body coordinates to body forces and moments, the paper's chi is
``y det A(s)`` with ``A = M s^2 + C s + K + T0 (y'/y) e1 e1^T`` (the cable's terms enter the
first body row), and the plant is ``G = c^T A^-1 b``. By the matrix determinant lemma
``det A (1 + K G) = det A + K c^T adj(A) b``, so with ``K = n_K / d_K`` the closed-loop chi is
``y (d_K det A + n_K c^T adj(A) b)``, a polynomial in the same body matrices and cable state
the design problem differentiates (no plant G needed). These tests check that form against
:class:`tethercs.feedback.ClosedLoop`'s chi_cl, an independent formulation (the exact plant
from the transfer integration and the Schur complement of the controller's realisation).
"""

import control
import numpy as np
import pytest

import tethercs as tc

THETA = 1  # the paper's longitudinal body coordinates: (zeta, theta)


@pytest.fixture(scope="module")
def points():
    rng = np.random.default_rng(18)
    return 0.5 * (rng.normal(size=6) + 1j * rng.normal(size=6))


def _end_condition(loop, s):
    """det A and the theta cofactor (c^T adj(A) b with b = c = e_theta) at each s."""
    f = loop.characteristic().open
    y, yp, *_ = f.chain.top_state(s, derivative=False)
    M, C, K = (np.asarray(a, float) for a in (f._M, f._C, f._K))
    A = M * s[:, None, None] ** 2 + C * s[:, None, None] + K
    A = A.astype(complex)
    A[:, 0, 0] += f._T0 * yp / y
    keep = [i for i in range(M.shape[0]) if i != THETA]
    return np.linalg.det(A), np.linalg.det(A[:, keep][:, :, keep])


def _loop_determinant(loop, s):
    return loop._loop_determinant(s, False)[0]


# 1e-10 relative: the two sides integrate the cable separately, each to well below 1e-11
RTOL = 1e-10


def test_static_output_feedback_is_the_augmented_body_determinant(points):
    """A pitch stiffener and damper (theta, q -> M_y): chi_cl / chi = 1 + (kp + kd s) cof / det."""
    kp, kd = 2e6, 5e5
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    loop = tc.feedback(tc.load_case("delaurier1972"), K, tolerance=1e-10)
    det, cof = _end_condition(loop, points)
    expected = (det + (kp + kd * points) * cof) / det
    np.testing.assert_allclose(_loop_determinant(loop, points), expected, rtol=RTOL)


def test_dynamic_controller_keeps_its_denominator(points):
    """A filtered PD on theta: chi_cl / chi = (d_K det A + n_K cof) / det A, d_K monic."""
    num, den = np.array([2e6, 1e6]) / 0.5, np.array([0.5, 1.0]) / 0.5
    K = control.tf(num, den, inputs="theta", outputs="M_y")
    loop = tc.feedback(tc.load_case("delaurier1972"), K, tolerance=1e-10)
    det, cof = _end_condition(loop, points)
    expected = (np.polyval(den, points) * det + np.polyval(num, points) * cof) / det
    np.testing.assert_allclose(_loop_determinant(loop, points), expected, rtol=RTOL)


def test_augmented_determinant_is_the_matrix_determinant_lemma(points):
    """The same closed loop as one determinant, det(A + K b c^T): the form a design adds to
    its body matrices (a static gain on theta is a pitch stiffness, one on q a damping)."""
    kp, kd = 2e6, 5e5
    K = control.ss([], [], [], [[kp, kd]], inputs=["theta", "q"], outputs="M_y")
    case = tc.load_case("delaurier1972")
    loop = tc.feedback(case, K, tolerance=1e-10)
    f = loop.characteristic().open
    s = points
    y, yp, *_ = f.chain.top_state(s, derivative=False)
    M, C, Kb = (np.asarray(a, float) for a in (f._M, f._C, f._K))
    C_cl, K_cl = C.copy(), Kb.copy()
    C_cl[THETA, THETA] += kd
    K_cl[THETA, THETA] += kp
    def det_of(C_, K_):
        A = (M * s[:, None, None] ** 2 + C_ * s[:, None, None] + K_).astype(complex)
        A[:, 0, 0] += f._T0 * yp / y
        return np.linalg.det(A)
    np.testing.assert_allclose(_loop_determinant(loop, points),
                               det_of(C_cl, K_cl) / det_of(C, Kb), rtol=RTOL)
