"""Design with the curvature-coupled in-plane model (analysis.in_plane = "coupled").

References are independent of the optimiser: the numpy CoupledCharacteristicFunction (a
different evaluation: renormalised products of grouped exponentials), finite differences of the
numpy root tracker, and a dense scan of the coupled dominant root by root continuation.
"""

import casadi as ca
import numpy as np
import pytest

import tethercs as tc
from tethercs import coupled_polynomial
from tethercs.coupled import coupled_characteristic
from tethercs.theories import theory_named
from systems import check_design_gradient
from tethercs.design import (
    DesignProblem,
    Variable,
    _coupled_chi_function,
    _Layout,
    _pick_tracks,
    _theta_of,
    optimize,
)

# At 4 m/s the paper's theory puts the attachment point as far forward as the bounds allow,
# while the coupled model's pendulum mode has an interior optimum near x = 8.4 m.
WIND = 4.0
BOUNDS = (0.0, 16.0)


@pytest.fixture(scope="module")
def coupled_case(delaurier):
    return delaurier.replace("environment.wind_speed", WIND).replace("analysis.in_plane",
                                                                     "coupled")


@pytest.fixture(scope="module")
def coupled_design(coupled_case):
    return optimize(coupled_case, [Variable("body.attachment.x", *BOUNDS)],
                    planes=["longitudinal"])


@pytest.mark.parametrize("case", ["delaurier1972", "windy300"])
def test_polynomial_chi_equals_the_coupled_analysis(case):
    """chi by plain arithmetic (numpy, and the design's CasADi function) against evaluate."""
    lin = tc.linearize(tc.load_case(case))
    f = coupled_characteristic(lin, tolerance=1e-8)
    s = np.array([-0.0167 + 0.0175j, 0.3j, -0.1 + 1j, -0.2 + 0.5j, 0.05])
    value, log_derivative, log_scale = f.evaluate(s)
    reference = value * np.exp(log_scale - f.chain.log_factor.sum())
    halvings = coupled_polynomial.squarings_for(f.chain, s)
    mats = [a.tolist() for a in (f._M, f._C, f._K)]
    chi = coupled_polynomial.polynomial_characteristic(f.chain, *mats, f._T0, s, halvings)
    # The same products in two orders over 128 sections: measured 1e-12 next to the root
    # (cancellation in the sum over the body's coefficients), 3e-15 elsewhere.
    np.testing.assert_allclose(chi, reference, rtol=1e-10)

    n = f.segments
    layout = _Layout({"longitudinal": n}, {"longitudinal": 3},
                     {"longitudinal": theory_named("coupled")})
    block = _theta_of(lin, layout)[layout.offsets["longitudinal"]:]
    g = _coupled_chi_function("longitudinal", n, max(halvings))
    re, im = ca.MX.sym("re"), ca.MX.sym("im")
    out = ca.vertcat(*g(re, im, ca.DM(block)))
    both = ca.Function("both", [re, im], [out, ca.jacobian(out, re)])
    parts = [[np.array(a).ravel() for a in both(z.real, z.imag)] for z in s]
    chi_casadi = np.array([v[0] + 1j * v[1] for v, _ in parts])
    derivative = np.array([d[0] + 1j * d[1] for _, d in parts])  # Cauchy-Riemann
    # Up to its positive real scale: ratios at two points, and chi'/chi (exact, by AD).
    np.testing.assert_allclose(chi_casadi[1:] / chi_casadi[0], reference[1:] / reference[0],
                               rtol=1e-10)
    # evaluate's chi'/chi is its own derivative recurrence; measured agreement 1.2e-12 (the
    # point next to the root) and 3e-15 on windy300.
    np.testing.assert_allclose(derivative / chi_casadi, log_derivative, rtol=1e-10)


@pytest.mark.parametrize("name, planes", [("body.attachment.x", ("longitudinal", "lateral")),
                                          ("body.derivatives.C_mq", ("longitudinal",))])
def test_coupled_root_gradient_against_the_coupled_tracker(coupled_case, name, planes):
    """Both planes: the coupled longitudinal block and the paper's lateral one share theta."""
    x0 = float(coupled_case.body.attachment.x if name.endswith(".x")
               else coupled_case.body.derivatives.C_mq)
    problem = DesignProblem(coupled_case, [Variable(name, x0 - 1.0, x0 + 1.0)], planes=planes)
    before = problem.certified_roots(problem.initial)
    assert type(before[0, "longitudinal"].function).__name__ == "CoupledCharacteristicFunction"
    tracks = _pick_tracks(before, 1)
    problem.prepare(before, tracks)
    h = 1e-4
    for track in tracks:  # against the optimiser's own sections (see test_design.py)
        check_design_gradient(coupled_case, problem, track, name, x0, in_plane="coupled")
    # The paper's theory moves the longitudinal root differently: the comparison can tell the
    # models apart.
    root = tracks[0].root
    assert tracks[0].plane == "longitudinal"
    paper = [tc.track_root(coupled_case.replace(name, x0 + d), "longitudinal", root,
                           in_plane="delaurier")[0] for d in (h, -h)]
    coupled = [tc.track_root(coupled_case.replace(name, x0 + d), "longitudinal", root,
                             in_plane="coupled")[0] for d in (h, -h)]
    assert abs((paper[0] - paper[1]) - (coupled[0] - coupled[1])) > 1e-2 * abs(
        coupled[0] - coupled[1])


def test_coupled_optimum_matches_a_dense_scan(coupled_case, coupled_design):
    xs = np.linspace(7.0, 10.0, 31)
    z = tc.roots(coupled_case.replace("body.attachment.x", xs[0]), "longitudinal").dominant
    values = []
    for x in xs:
        z, ok = tc.track_root(coupled_case.replace("body.attachment.x", x), "longitudinal", z,
                              in_plane="coupled")
        assert ok
        values.append(z.real)
    i = int(np.argmin(values))
    assert 3 <= i <= len(xs) - 4  # an interior optimum
    fit = np.polyfit(xs[i - 3:i + 4], values[i - 3:i + 4], 2)
    x_scan = -fit[1] / (2 * fit[0])
    result = coupled_design
    # The parabola through seven points 0.1 m apart moves by 3e-4 m with the points used; the
    # optimum is flat, so the optimiser's x is good only to ~sqrt(its 1e-7 tolerance) of the
    # curvature scale. Measured: 8.41240 m against the scan's 8.41225 m.
    assert result.variables["body.attachment.x"] == pytest.approx(x_scan, abs=2e-3)
    # Certified roots and the tracker discretise the cable differently, each to 1e-8 of the
    # pendulum frequency scale: a few 1e-7 of this small real part (measured 3.3e-7).
    assert result.final_abscissa == pytest.approx(min(values), rel=1e-6)
    assert result.certified and result.stats["success"]
    assert result.final_abscissa < result.initial_abscissa


def test_coupled_optimum_differs_from_the_paper_optimum(coupled_case, coupled_design):
    paper = optimize(coupled_case.replace("analysis.in_plane", "delaurier"),
                     [Variable("body.attachment.x", *BOUNDS)], planes=["longitudinal"])
    # The paper's theory: the dominant root moves left with the attachment point all the way
    # to the bound; the coupled model stops at its interior optimum, 8 m aft of it.
    assert paper.variables["body.attachment.x"] == pytest.approx(BOUNDS[0], abs=1e-6)
    assert "body.attachment.x >= 0" in paper.active_constraints
    assert coupled_design.variables["body.attachment.x"] > BOUNDS[0] + 5.0
    assert coupled_design.active_constraints == []
    # Each optimum is certified by its own model's roots.
    assert type(coupled_design.roots_after[0, "longitudinal"].function).__name__ == \
        "CoupledCharacteristicFunction"
    assert type(paper.roots_after[0, "longitudinal"].function).__name__ == \
        "CharacteristicFunction"
