"""The contract of a cable theory: one battery run over every theory in tethercs.theories.

A new theory registered in THEORIES is checked by these tests unchanged: the straight-cable
closed form, the log-derivative against finite differences, the convergence order, the batch
evaluation against the single one, the CasADi polynomial chi against numpy, and the exact
response's poles at the certified roots.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import tethercs as tc
from systems import vacuum_system
from tethercs.theories import PAPER, THEORIES, CableTheory, theory_for, theory_of

THEORY_NAMES = list(THEORIES)


@pytest.fixture(scope="module")
def lin():
    """A curved cable in wind (the packaged windy300 case), both planes linearised."""
    return tc.linearize(tc.load_case("windy300"))


@pytest.fixture(params=THEORY_NAMES)
def theory(request):
    return THEORIES[request.param]


def test_every_theory_implements_the_interface(theory):
    assert isinstance(theory, CableTheory) and theory.name in tc.Analysis.__dataclass_fields__[
        "in_plane"].metadata.get("options", THEORY_NAMES)
    assert theory.label and theory.summary


def test_the_lateral_plane_always_uses_the_paper_theory(lin, theory):
    assert theory_for(lin, "lateral", theory.name) is PAPER
    assert theory_for(lin, "longitudinal", theory.name) is theory
    f = tc.characteristic(lin, "longitudinal", segments=32, in_plane=theory.name)
    assert theory_of(f) is theory


def test_straight_taut_string_closed_form(theory):
    # MODEL.md 7(a): x tan x = 1 (omega = x rad/s for c = 100 m/s, L = 100 m) and the pitch
    # at 1 rad/s; on a straight cable the curvature coupling vanishes, so every theory gives
    # these roots (the tangential direction is rigid).
    sys = vacuum_system(100.0, 1000.0, 10.0, 0.1, gravity=1e-9, inertia=(1.0, 1000.0, 1.0, 0))
    rs = tc.roots(sys, "longitudinal", region=(-0.3, 0.3, 0.2, 7.0), in_plane=theory.name)
    x = [brentq(lambda x: x * math.tan(x) - 1.0, a, b) for a, b in ((0.1, 1.5), (3.2, 4.6),
                                                                     (6.3, 7.8))]
    expected = np.sort(np.append(x, 1.0))
    assert rs.certified
    np.testing.assert_allclose(np.sort(rs.roots.imag[rs.roots.imag > 0]), expected, rtol=1e-8)


def test_log_derivative_matches_finite_differences(lin, theory):
    f = theory.function(lin.longitudinal, 64, 4)
    s = np.array([0.05 + 0.3j, -0.02 + 0.11j, 0.4j])
    h = 1e-6 * np.abs(s)

    def log_chi(z):
        value, _, log_scale = f.evaluate(z, derivative=False)
        return np.log(value) + log_scale

    central = (log_chi(s + h) - log_chi(s - h)) / (2 * h)
    np.testing.assert_allclose(f.log_derivative(s), central, rtol=1e-6)
    # the one-point path (Newton steps) is the same function
    np.testing.assert_allclose([f.log_derivative_at(z) for z in s], f.log_derivative(s),
                               rtol=1e-10)


def test_top_state_termination_is_the_function(lin, theory):
    f = theory.function(lin.longitudinal, 32, 4)
    s = np.array([0.1 + 0.2j, -0.3 + 0.05j])
    value = f.from_top_state(f.chain.top_state(s, False), s)
    np.testing.assert_allclose(value, f(s), rtol=1e-12)


@pytest.mark.parametrize("order", [2, 4])
def test_convergence_order(lin, theory, order):
    # The Newton correction chi/chi' converges as n^-order: halving the sections reduces its
    # change by about 2^order.
    s = np.array([0.1 + 0.3j])
    steps = [theory.function(lin.longitudinal, n, order).newton_step(s)[0]
             for n in (16, 32, 64, 128)]
    changes = np.abs(np.diff(steps))
    ratios = changes[:-1] / changes[1:]
    assert np.all((0.6 * 2**order < ratios) & (ratios < 1.6 * 2**order)), ratios


def test_batch_matches_single_evaluation(lin, theory):
    models = [lin.longitudinal, lin.longitudinal]
    z = np.array([0.05 + 0.2j, -0.1 + 0.4j])
    batch = theory.batch(models, 48, 4).log_derivative(z, np.array([0, 1]))
    f = theory.function(lin.longitudinal, 48, 4)
    np.testing.assert_allclose(batch, [f.log_derivative_at(x) for x in z], rtol=1e-10)


def test_polynomial_chi_for_casadi_matches_numpy(lin, theory):
    ca = pytest.importorskip("casadi")
    n, pm = 32, lin.longitudinal
    f = theory.function(pm, n, 4)
    s = np.array([0.05 + 0.2j, -0.1 + 0.4j, 0.3j])
    dofs = theory.design_dofs(pm)
    chain, matrices = theory.design_theta(pm, n)
    theta = chain + [x for a in matrices for x in np.asarray(a, float).ravel()]
    theta.append(float(pm.tension_top))
    assert len(chain) == theory.design_section_size() * n
    _, chi = theory.design_chi("longitudinal", pm, n, dofs, s)
    values = np.array([complex(*(float(v) for v in chi(z.real, z.imag, ca.DM(theta))))
                       for z in s])
    value, _, log_scale = f.evaluate(s, derivative=False)
    reference = value * np.exp(log_scale - log_scale[0])
    # chi up to a positive real constant: compare ratios
    np.testing.assert_allclose(values / values[0], reference / reference[0], rtol=1e-8)


def test_response_has_poles_at_the_roots(lin, theory):
    rs = tc.roots(lin, "longitudinal", in_plane=theory.name)
    root = rs.dominant
    G = theory_for(lin, "longitudinal", theory.name).transfer(
        lin, "longitudinal", ["F_x"], ["x_cm"], 1e-8, None, 4, "G")
    d = 1e-3 * abs(root)
    near, nearer = (abs(complex(G(root + e * d * (1 + 1j)))) for e in (1.0, 0.1))
    assert 5.0 < nearer / near < 20.0  # a simple pole: |G| ~ 1/distance


# ------------------------------------------------------------- every analysis takes in_plane=

@pytest.fixture(scope="module")
def windy():
    return tc.load_case("windy300")


def test_transfer_and_frequency_response_take_in_plane(windy, theory):
    by_case = windy.replace("analysis.in_plane", theory.name)
    other = [n for n in THEORY_NAMES if n != theory.name][0]
    keyword = windy.replace("analysis.in_plane", other)
    s = np.array([0.05j, -0.02 + 0.2j])
    G = tc.transfer(keyword, "longitudinal", inputs="F_x", outputs="x_cm", in_plane=theory.name)
    reference = tc.transfer(by_case, "longitudinal", inputs="F_x", outputs="x_cm")
    np.testing.assert_array_equal(G(s), reference(s))
    w = np.array([0.05, 0.2])
    H = tc.frequency_response(keyword, w, "longitudinal", inputs="F_x", outputs="x_cm",
                              in_plane=theory.name)
    np.testing.assert_array_equal(H.frdata, reference.frequency_response(w).frdata)
    with pytest.raises(TypeError, match="in_plane"):
        tc.frequency_response(G, w, in_plane=theory.name)


def test_lumped_ss_takes_in_plane(windy, theory):
    other = [n for n in THEORY_NAMES if n != theory.name][0]
    G = tc.lumped_ss(windy.replace("analysis.in_plane", other), "longitudinal", elements=6,
                     in_plane=theory.name)
    reference = tc.lumped_ss(windy.replace("analysis.in_plane", theory.name), "longitudinal",
                             elements=6)
    assert G.state_labels == reference.state_labels
    np.testing.assert_array_equal(G.A, reference.A)


def test_one_bound_on_fixed_sections():
    # A fixed section count the characteristic function accepts, the transfer accepts too.
    sys = tc.load_case("delaurier1972")
    f = tc.characteristic(sys, "lateral", segments=5000)
    G = tc.transfer(sys, "lateral", inputs="F_y", outputs="y_A", segments=5000)
    coarse = tc.transfer(sys, "lateral", inputs="F_y", outputs="y_A", segments=2000)
    assert f.segments == 5000
    assert abs(G(0.02j) - coarse(0.02j)) <= 1e-8 * abs(G(0.02j))
    for analysis in (lambda n: tc.characteristic(sys, "lateral", segments=n),
                     lambda n: tc.transfer(sys, "lateral", segments=n)):
        with pytest.raises(tc.CaseError, match="an integer from 1 to 100000"):
            analysis(100001)
