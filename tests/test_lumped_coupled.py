"""The coupled lumped model (the linearised nonlinear model) against the exact coupled theory.

The lumped model's cable is N stiff elastic links: it differs from the inextensible exact theory
by its discretisation (second order in 1/N) and by the links' compliance (first order in their
static stretch: the error of a mode grows like (omega/omega_axial)^2, which is large for the high
modes of a long heavy cable). Its linearisation must not add a floor of its own.
"""

import numpy as np

import tethercs as tc
from tethercs.nonlinear import NonlinearModel, extrapolated_roots


def slow_roots(sys, limit=0.6):
    r = tc.roots(sys, "longitudinal").roots
    return r[(np.abs(r) < limit) & (r.imag >= 0)]


def test_derivative_bearing_paper_case_converges_to_the_exact_coupled_theory():
    # The paper's case (stability derivatives, static curves, trim pitch 3.9 deg, a heavy
    # 1219 m cable turning 18 deg) with the coupled theory in the consistent ISA atmosphere.
    # Extrapolated in N (40, 80) at the default stretch 1e-6, the lumped model still differs
    # by up to 2.4e-5: the links' compliance, which halves with the stretch. Extrapolated in
    # the stretch as well (to an inextensible cable), all four slow roots agree within the
    # 2e-5 the exact-against-nonlinear checks ask of the coupled theory: measured 1.1e-6 ..
    # 4.1e-6 with one BLAS thread and 4.2e-6 .. 1.03e-5 with threaded BLAS (the summation
    # order moves the stiff lumped model's slow eigenvalues, and the two extrapolations
    # amplify that), so the bound is not tighter.
    sys = tc.load_case("delaurier1972").replace({"analysis.in_plane": "coupled",
                                                 "analysis.stratification": "consistent"})
    exact = slow_roots(sys)
    assert exact.size == 4
    stiff, _ = extrapolated_roots(sys, "longitudinal", exact, elements=(40, 80), stretch=1e-6)
    stiffer, _ = extrapolated_roots(sys, "longitudinal", exact, elements=(40, 80),
                                    stretch=5e-7)
    inextensible = 2 * stiffer - stiff
    error = np.abs(inextensible - exact) / np.abs(exact)
    assert np.all(error < 2e-5), error
    compliance = np.abs(stiff - exact) / np.abs(exact)  # what the stretch extrapolation removes
    assert compliance.max() > 1.5e-5 and compliance.max() > 2 * error.max()


def test_lumped_linearisation_has_no_round_off_floor():
    # A heavy cable (0.4 kg/m on 300 m, tension 2805 N at the top, 1631 N at the anchor):
    # central differences of the dynamics with steps below the links' stretch left a floor of
    # 2.5e-5 rad/s on its second mode, so that 320 links were no closer than 160 (measured
    # 2.32e-5j, 2.46e-5j). With the exact Jacobian the difference keeps falling.
    sys = tc.load_case("windy300").replace({"cable.mass_per_length": 0.4,
                                            "body.buoyancy": 3000.0})
    root = tc.roots(sys, "longitudinal").roots
    root = root[np.argmin(np.abs(root - (-0.3425 + 0.0512j)))]
    gaps = []
    for n in (160, 320):
        eig = NonlinearModel(sys, n).eigenvalues("longitudinal")
        gaps.append(np.min(np.abs(eig - root)))
    assert gaps[1] < 0.5 * gaps[0], gaps
