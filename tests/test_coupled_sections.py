"""The coupled response's sections: the sixth-order Magnus step (its exponent carried as a
polynomial in s), and the sections the search gives each band under every wind profile,
checked against fine marches of an independent step."""

import numpy as np
import pytest
import scipy.linalg

import tethercs as tc
import tethercs.coupled_response as engine
from systems import WIND_PROFILES, sheared_windy300
from tethercs.cable import section_edges
from tethercs.coupled import _system_matrices


@pytest.fixture(scope="module")
def lines():
    return {name: tc.transfer(sheared_windy300(name), "longitudinal")._engine.line
            for name in WIND_PROFILES}


def _direct_exponent(line, edges, s):
    """The Blanes-Casas-Ros sixth-order exponent evaluated at one complex s directly (the
    augmented matrices at the three Gauss points, three commutators): no polynomial."""
    h = np.diff(edges)[:, None, None]
    at = edges[:-1, None] + np.diff(edges)[:, None] * (0.5 + np.sqrt(15) / 10 * np.array(
        [-1.0, 0.0, 1.0]))
    X, Y, Z = _system_matrices(line, at)
    A = np.zeros(at.shape + (6, 6), complex)
    A[..., :4, :4] = X + s * Y + s * s * Z
    A[..., :4, 4:] = engine._gust_forcing(line, at)
    A1, A2, A3 = A[:, 0], A[:, 1], A[:, 2]

    def bracket(a, b):
        return a @ b - b @ a

    a1, a2, a3 = h * A2, np.sqrt(15) * h / 3 * (A3 - A1), 10 * h / 3 * (A3 - 2 * A2 + A1)
    c1 = bracket(a1, a2)
    c2 = -bracket(a1, 2 * a3 + c1) / 60
    return a1 + a3 / 12 + bracket(-20 * a1 - a3 + c1, a2 + c2) / 240


@pytest.mark.parametrize("profile", ["uniform", "logarithmic"])
def test_the_exponent_polynomial_is_the_formula_at_each_s(lines, profile):
    line = lines[profile]
    edges = section_edges(line, 8, graded=True)
    W = engine._augmented_exponents(line, 8, 6, edges)
    assert W.shape[1] <= 7  # degree 6 at most: the s entries never multiply each other
    for s in (0.3j, -0.4 + 2.0j, 5.0 - 1.0j):
        polynomial = sum(W[:, k] * s**k for k in range(W.shape[1]))
        direct = _direct_exponent(line, edges, s)
        assert np.abs(polynomial - direct).max() <= 1e-13 * np.abs(direct).max()


def test_the_sixth_order_step_converges_as_n_to_the_sixth(lines):
    """Whole-cable propagators (scipy's expm of each section's exponent) against 512
    sections: the error falls by 2^6 per doubling (measured 62-64)."""
    line = lines["uniform"]
    s = 1.2j  # the first cable mode's band

    def propagator(n):
        W = engine._augmented_exponents(line, n, 6)
        product = np.eye(6, dtype=complex)
        for N in sum(W[:, k] * s**k for k in range(W.shape[1])):
            product = scipy.linalg.expm(N) @ product
        return product

    fine = propagator(512)
    errors = [np.abs(propagator(n) - fine).max() for n in (4, 8, 16)]
    assert 50 < errors[0] / errors[1] < 80 and 50 < errors[1] / errors[2] < 80, errors


@pytest.mark.parametrize("profile", list(WIND_PROFILES))
def test_the_chosen_sections_meet_the_tolerance_against_a_fine_march(profile):
    """The response with the sections each band is given (tolerance 1e-8) against 2048
    sections in every band, at frequencies across the bands on and off the axis. The
    integration's tolerance holds the imbedding to 1e-8 relative; a transfer entry, relative
    to its output's largest, to 1e-8 as well (measured at most 4.5e-9, the table). The 2048
    sections are themselves checked against the fourth-order step on 4096 sections (a second
    discretisation, off by about 1e-12)."""
    sys_ = sheared_windy300(profile)
    omega = np.logspace(-2, 0.5, 12)
    s = np.concatenate([1j * omega, omega[::3] * (-0.3 + 1j)])
    chosen = tc.transfer(sys_, "longitudinal")(s)
    fine = tc.transfer(sys_, "longitudinal", segments=2048)(s)
    fourth = tc.transfer(sys_, "longitudinal", segments=4096)
    fourth._engine.magnus_order = 4  # the two-point step (exponents not yet formed)
    assert _relative(fine, fourth(s)).max() < 1e-10
    assert _relative(chosen, fine).max() < 1e-8


def _relative(a, b):
    """Entry-wise difference relative to the largest entry of each output (rows)."""
    return np.abs(a - b) / np.abs(b).max(axis=(1, 2), keepdims=True)
