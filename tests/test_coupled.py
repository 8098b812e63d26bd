"""The curvature-coupled in-plane model: exact reduction to the paper's theory on straight cables,
agreement with the independent nonlinear lumped-mass model on curved ones, and the function's
own consistency (log-derivative, symmetry, convergence order, the 2x2 cable stiffness)."""

import math

import numpy as np
import pytest
import scipy.linalg

import tethercs as tc
from systems import low_roots, straight_current_cable, taut_string_system, windy_balloon
from tethercs.coupled import (CoupledCharacteristicFunction, additive_compound,
                              coupled_body_matrices, coupled_characteristic,
                              multiplicative_compound)
from tethercs.exact import CharacteristicFunction
from tethercs.nonlinear import extrapolated_roots
from tethercs.roots import _newton, default_region

GRAVITY = 9.80665


def straight_cases():
    """Straight cables: a heavy cable hanging vertically in vacuum (tension varies by half),
    and the buoyant cable in a current."""
    vertical = taut_string_system(length=100.0, tension=1000.0, mass=10.0, mass_per_length=0.5,
                                  center_of_buoyancy=tc.Point(0.1, -0.3))
    return {"vertical": vertical, "current": straight_current_cable()}


@pytest.fixture(scope="module")
def windy():
    """The 300 m windy balloon of test_nonlinear at 5.5 m/s (a 4.9 deg turn), linearised."""
    return tc.linearize(windy_balloon(5.5))


def coupled_roots(f, start):
    """Roots of ``f`` by Newton's method from ``start`` (the paper's roots: close to them)."""
    z, _ = _newton(f, np.asarray(start, dtype=complex).copy(), 0.1)
    return z


# --------------------------------------------------------------------------------------------
# Building blocks
# --------------------------------------------------------------------------------------------

def test_compound_exponential_is_the_minors_of_the_exponential():
    # exp(W^[2]) = (exp W)^(2): the additive compound generates the 2x2 minors (scipy's expm
    # as the reference; both sides O(1), so 1e-13 is rounding).
    rng = np.random.default_rng(3)
    W = rng.standard_normal((4, 4))
    expected = multiplicative_compound(scipy.linalg.expm(W))
    assert np.allclose(scipy.linalg.expm(additive_compound(W)), expected, rtol=0, atol=1e-13)


def test_body_matrices_contain_the_paper_plane(windy):
    # The (zeta_A, theta) rows and columns are linear.py's 2x2 matrices; u_A's column is the
    # 6-DOF equations projected on the top tangent (the body mass shows along it).
    pm = windy.longitudinal
    m3, c3, k3 = coupled_body_matrices(pm)
    keep = np.ix_([0, 2], [0, 2])
    for full, paper in ((m3, pm.M), (c3, pm.C), (k3, pm.K)):
        assert np.allclose(full[keep], paper, rtol=1e-14, atol=1e-12)
    assert m3[1, 1] == pytest.approx(windy.equilibrium.system.body.mass, rel=1e-12)


# --------------------------------------------------------------------------------------------
# Straight cable: the paper's theory exactly
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["vertical", "current"])
def test_straight_cable_is_the_papers_theory_to_rounding(name):
    # With zero curvature the coupled function is T0 times the paper's, section by section
    # (the 4x4 Magnus exponent is block triangular with the paper's 2x2 block), so values,
    # log-derivatives and roots agree to rounding for any section count, even where the
    # tension varies along the cable. 1e-10 leaves room for the conditioning of the roots.
    lin = tc.linearize(straight_cases()[name])
    pm = lin.longitudinal
    eq = lin.equilibrium
    assert abs(eq.angle_top - eq.angle_anchor) < 1e-12
    rng = np.random.default_rng(7)
    z = (rng.random(40) - 0.5) + 1j * rng.random(40) * 10
    for n in (3, 16):
        paper = CharacteristicFunction(pm, n, 4)
        coupled = CoupledCharacteristicFunction(pm, n, 4)
        vp, lp, sp = paper.evaluate(z)
        vc, lc, sc = coupled.evaluate(z)
        assert np.allclose(lc, lp, rtol=1e-10, atol=0)
        ratio = vc / vp * np.exp(sc - sp) / pm.tension_top
        assert np.allclose(ratio, 1.0, rtol=0, atol=1e-10)
    reference = tc.roots(lin, "longitudinal", tolerance=1e-10).roots
    reference = reference[np.abs(reference) < 8.0][:8]
    paper = coupled_roots(CharacteristicFunction(pm, 16, 4), reference)
    coupled = coupled_roots(CoupledCharacteristicFunction(pm, 16, 4), paper)
    assert np.all(np.abs(coupled - paper) <= 1e-10 * np.abs(paper))


# --------------------------------------------------------------------------------------------
# Curved cable: the independent nonlinear model
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("wind_speed, turn, paper_error", [(5.5, 4.9, 3e-4), (9.2, 12.4, 2e-3)])
def test_curved_cable_agrees_with_the_nonlinear_model(wind_speed, turn, paper_error):
    # Reference: the linearised lumped-mass model (tethercs.nonlinear), extrapolated in N from
    # 32 and 64 links: its own error is the links' stretch (1e-6) and the extrapolation's
    # remainder, measured below 2e-6 here. The target for the coupled theory is 2e-5
    # (measured 3e-8..2.6e-6); the paper's theory errs 5e-4..4e-3 at 4.9 deg and 3e-3..3e-2 at
    # 12.4 deg, as the square of the turn.
    sys = windy_balloon(wind_speed)
    eq = sys.equilibrium()
    assert math.degrees(eq.angle_top - eq.angle_anchor) == pytest.approx(turn, abs=0.05)
    paper = low_roots(sys, "longitudinal", limit=3.0, in_plane="delaurier")
    assert paper.size == 4  # the pendulum mode, two cable modes and a body mode
    f = coupled_characteristic(tc.linearize(sys), tolerance=1e-9)
    coupled = coupled_roots(f, paper)
    reference, _ = extrapolated_roots(sys, "longitudinal", coupled, elements=(32, 64))
    error = np.abs(coupled - reference) / np.abs(reference)
    assert np.all(error < 2e-5), error
    first_order = np.abs(paper - reference) / np.abs(reference)
    assert np.all(first_order > paper_error), first_order
    assert np.all(first_order > 50 * error)


def test_lateral_plane_is_left_to_the_papers_theory():
    # The lateral plane has no curvature coupling: the paper's theory meets the nonlinear model
    # there on the strongly curved cable too (to the links' stretch), and the coupled model
    # refuses it.
    sys = windy_balloon(9.2)
    exact = low_roots(sys, "lateral")
    estimate, _ = extrapolated_roots(sys, "lateral", exact, elements=(32, 64))
    assert np.all(np.abs(estimate - exact) / np.abs(exact) < 2e-5)
    with pytest.raises(tc.CaseError, match="plane"):
        CoupledCharacteristicFunction(tc.linearize(sys).lateral, 8)


# --------------------------------------------------------------------------------------------
# The function itself
# --------------------------------------------------------------------------------------------

def test_log_derivative_matches_a_finite_difference(windy):
    # Central difference of log chi (value and log-scale) with step 1e-5: truncation ~1e-10
    # of |chi'/chi| near these points; rounding of the difference ~1e-16/1e-5.
    f = CoupledCharacteristicFunction(windy.longitudinal, 64, 4)
    z = np.array([0.05 + 0.3j, -0.3 + 1.1j, -0.4 + 6.0j, 0.2 + 20.0j, -1.0 + 0.0j])
    h = 1e-5
    vp, _, sp = f.evaluate(z + h, derivative=False)
    vm, _, sm = f.evaluate(z - h, derivative=False)
    difference = (np.log(vp / vm) + (sp - sm)) / (2 * h)
    exact = f.log_derivative(z)
    assert np.allclose(exact, difference, rtol=1e-7, atol=0)
    # the few-point path (all sections at once) and the many-point march agree
    many = f.log_derivative(np.concatenate([z, np.full(60, 0.5j)]))[:5]
    assert np.allclose(many, exact, rtol=1e-12, atol=0)
    assert f.log_derivative_at(z[1]) == pytest.approx(exact[1], rel=1e-12)


def test_conjugate_symmetry(windy):
    # chi has real coefficients: chi(conj s) = conj chi(s), to rounding.
    f = CoupledCharacteristicFunction(windy.longitudinal, 32, 4)
    z = np.array([0.05 + 0.3j, -0.3 + 1.1j, -0.4 + 6.0j, 0.2 + 20.0j])
    v, logd, scale = f.evaluate(z)
    vc, logdc, scalec = f.evaluate(z.conj())
    assert np.allclose(vc, v.conj(), rtol=1e-12, atol=0)
    assert np.allclose(logdc, logd.conj(), rtol=1e-12, atol=0)
    assert np.allclose(scalec, scale, rtol=1e-14, atol=0)
    assert abs(f(np.array([-0.7 + 0j]))[0].imag) < 1e-13 * abs(f(np.array([-0.7 + 0j]))[0])


@pytest.mark.parametrize("order, rate", [(4, 16.0), (2, 4.0)])
def test_section_count_converges_at_the_magnus_order(windy, order, rate):
    # Halving the sections divides the root error by 2^order (reference: 512 sections).
    # Measured ratios 15.9..16.0 (order 4) and 4.0 (order 2) on the pendulum mode and the
    # first cable mode; +-15 % allowed.
    pm = windy.longitudinal
    start = low_roots(windy.equilibrium.system, "longitudinal", limit=3.0)[:3]
    best = coupled_roots(CoupledCharacteristicFunction(pm, 512, order), start)
    errors = [np.abs(coupled_roots(CoupledCharacteristicFunction(pm, n, order), best) - best)
              for n in (8, 16, 32)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 0.85 * rate) & (ratios < 1.15 * rate)), ratios


def test_cable_stiffness_closes_the_three_dof_body(windy):
    # The 3x3 determinant of the body with the cable's 2x2 stiffness, times the determinant of
    # the top displacements (p_02), is the characteristic function (same scaling): the
    # stiffness and the function are two writings of the same top conditions.
    f = CoupledCharacteristicFunction(windy.longitudinal, 32, 4)
    z = np.array([0.05 + 0.3j, -0.3 + 1.1j, -0.4 + 6.0j])
    K = f.cable_stiffness_matrix(z)
    assert np.array_equal(f.cable_stiffness(z), K[:, 0, 0])  # the base's scalar contract
    p = f.chain.top_state(z, derivative=False)[0]
    m3, c3, k3 = coupled_body_matrices(windy.longitudinal)
    B = m3 * z[:, None, None] ** 2 + c3 * z[:, None, None] + k3 + 0j
    B[:, :2, :2] += K
    assert np.allclose(np.linalg.det(B) * p[1], f(z), rtol=1e-9, atol=0)


def test_function_interface_for_the_root_finder(windy):
    # roots.py works on the function as it is (a CharacteristicFunction to it): the region's
    # roots are found and certified, and they are the Newton roots.
    f = coupled_characteristic(windy, tolerance=1e-6, segments=32)
    assert f.plane == "longitudinal" and f.convergence.fixed and f.segments == 32
    assert f.scales["pendulum"] > 0 and f.model is windy.longitudinal
    region = (-0.6, 0.05, -1.5, 1.5)
    rs = tc.roots(f, "longitudinal", region=region)
    assert rs.certified and rs.count == 3
    newton = coupled_roots(f, rs.roots)
    assert np.allclose(rs.roots, newton, rtol=1e-10, atol=1e-12)
    g = f.resized(64)
    assert isinstance(g, CoupledCharacteristicFunction) and g.segments == 64
    assert np.abs(f.newton_step(rs.roots)).max() < 1e-10
    value, derivative = f.entire(rs.roots[:1] + 0.01)
    assert np.isfinite(value).all() and np.isfinite(derivative).all()
    assert np.isfinite(f.log_abs(np.array([0.3j, 1.0j]))).all()


def test_bad_arguments_are_rejected(windy):
    with pytest.raises(tc.CaseError, match="segments"):
        coupled_characteristic(windy, tolerance=1e-6, segments=0)
    with pytest.raises(tc.CaseError, match="order"):
        coupled_characteristic(windy, tolerance=1e-6, order=3)
    with pytest.raises(tc.RootFindingError, match="tolerance"):
        coupled_characteristic(windy, tolerance=0.5)


def test_fast_few_point_path_matches_the_compound_reference(windy):
    # The few-point path exponentiates the 4x4 exponents (block matrix for the derivative,
    # Paterson-Stockmeyer Taylor polynomial, squarings) and forms minors of small groups of
    # sections; the reference exponentiates the 6x6 compound of every section (no minors). Both
    # are exp(Omega) to rounding: measured 3e-14..6e-14 relative to the largest component over
    # the default region (sums of ~100 rounded products of the tree); 1e-12 allowed.
    # Odd and non-power-of-2 section counts exercise the identity padding of the tree.
    delaurier = tc.linearize(tc.load_case("delaurier1972")).longitudinal
    for pm, n in ((windy.longitudinal, 128), (windy.longitudinal, 40), (windy.longitudinal, 37),
                  (delaurier, 64), (delaurier, 24)):
        chain = CoupledCharacteristicFunction(pm, n, 4).chain
        x0, x1, y0, y1 = default_region(pm)
        rng = np.random.default_rng(5)
        z = x0 + (x1 - x0) * rng.random(24) + 1j * (y0 + (y1 - y0) * rng.random(24))
        assert chain._fast_plan(float(np.abs(z).max())) is not None
        p, dp, scale = chain._top_state_fast(z)
        q, dq, ref = chain._top_state_reference(z)
        ratio = np.exp(ref - scale)
        for a, b in ((p, q), (dp, dq)):
            error = np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)
            assert error.max() < 1e-12, error.max()


def test_fast_path_refuses_large_section_exponents(windy):
    # Far from the origin a section's exponent is too large for minors of its exponential;
    # the plan then declines and the reference path (compound exponent) is used, so the
    # function stays finite and consistent there.
    f = CoupledCharacteristicFunction(windy.longitudinal, 8, 4)
    far = np.array([-5.0 + 400.0j])
    assert f.chain._fast_plan(float(np.abs(far).max())) is None
    value, logd, _ = f.evaluate(far)
    assert np.isfinite(value).all() and np.isfinite(logd).all()
    assert f.log_derivative_at(far[0]) == pytest.approx(logd[0], rel=1e-12)


def test_many_point_series_matches_the_compound_reference(windy):
    # Many points of similar modulus take the sigma-series of groups of sections (powers of
    # sigma times precomputed real coefficients) where it converges; the reference
    # exponentiates every section's 6x6 compound. Both are exp(Omega) to rounding: measured
    # 4e-15..5e-14 relative to the largest component, over the default region and beyond it
    # (|sigma| up to 100, where groups shrink to single sections); 1e-11 allowed, as for the
    # march. 37 sections leave a short last group.
    delaurier = tc.linearize(tc.load_case("delaurier1972")).longitudinal
    rng = np.random.default_rng(5)
    for pm, n in ((windy.longitudinal, 128), (windy.longitudinal, 37), (delaurier, 24)):
        chain = CoupledCharacteristicFunction(pm, n, 4).chain
        x0, x1, y0, y1 = default_region(pm)
        z = x0 + (x1 - x0) * rng.random(40) + 1j * (y0 + (y1 - y0) * rng.random(40))
        groups = set()
        for points in (0.05 * z, z, np.array([-5.0 + 100.0j, 1e-3j, 0.0])):
            plan = chain._series_plan(float(np.abs(points).max()))
            if plan is None:  # sections too long for the stored degrees: the march serves
                assert np.abs(points).max() > 50
                continue
            groups.add(plan[0])
            p, dp, scale = chain._top_state_series(points, True, *plan)
            q, dq, ref = chain._top_state_reference(points)
            ratio = np.exp(ref - scale)
            for a, b in ((p, q), (dp, dq)):
                error = np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)
                assert error.max() < 1e-11, error.max()
            value, none, _ = chain._top_state_series(points, False, *plan)
            assert none is None
            assert np.allclose(value, p, rtol=0, atol=1e-13)
        assert max(groups) > min(groups)  # groups grow as |sigma| falls
    # through the public entry point: more than 16 points of similar modulus take the series
    f = CoupledCharacteristicFunction(windy.longitudinal, 64, 4)
    few = f.evaluate(z[:8])
    many = f.evaluate(np.concatenate([z[:8], np.full(60, 0.5j)]))
    assert np.allclose(many[1][:8], few[1], rtol=1e-12, atol=0)
    assert np.allclose(many[0][:8] * np.exp(many[2][:8] - few[2]), few[0], rtol=1e-12, atol=0)


def test_many_point_march_matches_the_compound_reference(windy):
    # The many-point path marches two 4-vector solutions with their derivatives (Taylor terms
    # on the 4x4 exponent, Gram-Schmidt re-orthonormalisation); the reference exponentiates the
    # 6x6 compound of every section and multiplies them by a tree. Both are exp(Omega) to
    # rounding: measured 4e-14..6e-14 relative to the largest component over the default
    # region, and up to 7e-13 far out (|sigma| up to 400, where a section's exponent has
    # balanced norm ~40 and the march re-orthonormalises at every substep); 1e-11 allowed.
    delaurier = tc.linearize(tc.load_case("delaurier1972")).longitudinal
    far = np.array([-5.0 + 100.0j, 0.0, 1e-3j])
    for pm, n, extra in ((windy.longitudinal, 128, far[1:]), (windy.longitudinal, 37, far),
                         (delaurier, 24, far[:1])):
        chain = CoupledCharacteristicFunction(pm, n, 4).chain
        x0, x1, y0, y1 = default_region(pm)
        rng = np.random.default_rng(11)
        z = x0 + (x1 - x0) * rng.random(60) + 1j * (y0 + (y1 - y0) * rng.random(60))
        for points in (z, extra):
            p, dp, scale = chain._top_state_long(points, True)
            q, dq, ref = chain._top_state_reference(points)
            ratio = np.exp(ref - scale)
            for a, b in ((p, q), (dp, dq)):
                error = np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)
                assert error.max() < 1e-11, error.max()
        value, none, _ = chain._top_state_long(z, False)  # without the derivative vectors
        assert none is None
        assert np.allclose(value, chain._top_state_long(z, True)[0], rtol=0, atol=1e-13)
    # where the series does not converge (sections too long for |sigma|), the sections are
    # cut into parts whose series do: the same function as the march to rounding
    chain = CoupledCharacteristicFunction(windy.longitudinal, 24, 4).chain
    far = np.full(20, -5.0 + 100.0j) * np.linspace(1.0, 1.1, 20)
    assert chain._series_plan(float(np.abs(far).max())) is None
    p, dp, scale = chain._top_state_many(far, True)
    q, dq, ref = chain._top_state_long(far, True)
    ratio = np.exp(ref - scale)
    for a, b in ((p, q), (dp, dq)):
        assert (np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)).max() < 1e-11
    assert chain.__dict__["_splits"]  # a split chain served
