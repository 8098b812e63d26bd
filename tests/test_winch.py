"""The winch input ``winch_l`` (cable paid out at the anchor) and the tension at the anchor,
in every model: against closed forms (a body on a vertical cable in vacuum), against the
equilibria of the cable lengths L - dL and L + dL (the quasi-static limit), the lumped models
against the exact ones (extrapolated in N) and the nonlinear model's linearisation against
its finite differences."""

import numpy as np
import pytest

import tethercs as tc
from systems import GRAVITY, taut_string_system
from tethercs.linear import _top_directions, pitch_rotation
from tethercs.nonlinear import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, NonlinearModel

THEORIES = ("coupled", "delaurier")
STATIC = ["zeta_A", "theta", "x_cm", "z_cm", "tension_A", "tension_anchor",
          "cable_angle_anchor", "cable_angle_top"]


def _winch(sys, outputs, s, in_plane):
    H = tc.transfer(sys, "longitudinal", inputs="winch_l", outputs=outputs, in_plane=in_plane)
    return H(np.asarray(s, complex))[:, 0]


@pytest.mark.parametrize("in_plane", THEORIES)
def test_a_body_on_a_vertical_cable_in_vacuum_rises_by_the_length_paid_out(in_plane):
    # Closed form: the body moves up by l, the cable slides along itself, nothing turns; the
    # tension at A accelerates the body, the winch's also the cable and holds the weight w l
    # of the cable paid out: tension_A = -m s^2 l, tension_anchor = -(m + rho_c L) s^2 l - w l.
    m, rho_c, L = 10.0, 0.5, 100.0
    sys = taut_string_system(length=L, tension=1000.0, mass=m, mass_per_length=rho_c)
    s = np.array([0.0, -0.1 + 0.7j, -0.3 + 3.0j])
    H = _winch(sys, ["z_cm", "x_cm", "theta", "zeta_A", "tension_A", "tension_anchor"], s,
               in_plane)
    np.testing.assert_allclose(H[0], -1.0, atol=1e-12)
    np.testing.assert_allclose(H[1:4], 0.0, atol=1e-12)
    np.testing.assert_allclose(H[4], -m * s**2, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(H[5], -(m + rho_c * L) * s**2 - rho_c * GRAVITY, rtol=1e-10)


def _equilibrium_outputs(sys):
    """The static outputs of one equilibrium: attachment position, CM position and pitch in
    F, the tensions and the cable's end angles."""
    eq = sys.equilibrium()
    p = eq.profile
    attach = np.array([-p.x[-1], 0.0, -p.z[-1]])  # F: x = -X, z = -Z
    r_a = pitch_rotation(eq.trim_pitch) @ np.array([sys.body.attachment.x, 0.0,
                                                    sys.body.attachment.z])
    return attach, attach - r_a, eq


def _length_derivatives(sys, step):
    """Central differences over the cable length of the equilibrium's outputs, STATIC order."""
    L = sys.cable.length
    parts = [_equilibrium_outputs(sys.replace("cable.length", L + k * step)) for k in (-1, 1)]
    n0 = _top_directions(sys.equilibrium().angle_top)[1]
    values = [[a @ n0, eq.trim_pitch, cm[0], cm[2], eq.tension_top, eq.tension_anchor,
               eq.angle_anchor, eq.angle_top] for a, cm, eq in parts]
    return (np.array(values[1]) - np.array(values[0])) / (2 * step)


@pytest.mark.parametrize("case", ["windy300", "delaurier1972"])
def test_a_slow_winch_moves_the_system_as_the_equilibria_of_two_lengths_differ(case):
    # The coupled theory is exact to first order: its response at s -> 0 is the derivative of
    # the equilibrium with respect to L (central differences with dL = L/10^4: measured 2e-9
    # and 5e-8 relative on the two curved cables, 5 and 18 deg turns). The DeLaurier case in
    # a constant density: with the ISA and its altitude terms the two differ by 1e-5.
    sys = tc.load_case(case).replace({"environment.fluid": "constant",
                                      "environment.density": 1.1})
    fd = _length_derivatives(sys, 1e-4 * sys.cable.length)
    H = _winch(sys, STATIC, [1e-10j], "coupled")[:, 0]
    # each relative to the largest of its kind: displacements, angles, tensions
    kinds = np.array([0, 1, 0, 0, 2, 2, 1, 1])
    scale = np.array([np.abs(fd[kinds == k]).max() for k in kinds])
    assert np.all(np.abs(H - fd) <= 2e-6 * scale), np.abs(H - fd) / scale


def test_the_tension_gradient_is_the_profiles():
    sys = tc.load_case("windy300")
    line = tc.linearize(sys).longitudinal.cable
    p = sys.equilibrium().profile
    slope = (p.tension[1] - p.tension[0]) / (p.s[1] - p.s[0])
    midway = line.tension_gradient(0.5 * (p.s[0] + p.s[1]))
    assert midway == pytest.approx(slope, rel=1e-4)


def _extrapolated(responses, order=2):
    (_, coarse), (_, fine) = responses
    return (2**order * fine - coarse) / (2**order - 1)


def test_the_paper_lumped_model_converges_to_the_exact_winch_response():
    # The string of masses with the input-shifted states: second order in 1/N; 40/80
    # elements extrapolated meet the exact response to 2e-5 of each row's size (measured 1.2e-5).
    sys = tc.load_case("windy300")
    outputs = ["zeta_A", "theta", "x_cm", "z_cm", "cable_angle_anchor", "cable_angle_top"]
    s = 1j * np.array([0.0, 0.05, 0.3, 1.0])
    exact = _winch(sys, outputs, s, "delaurier")
    runs = [(N, tc.lumped_ss(sys, "longitudinal", N, inputs=["winch_l", "F_x"], outputs=outputs,
                             in_plane="delaurier")(s)[:, 0]) for N in (40, 80)]
    scale = np.abs(exact).max(axis=1, keepdims=True)
    error = np.abs(_extrapolated(runs) - exact) / scale
    assert error.max() < 2e-5, error.max()
    ratio = np.abs(runs[0][1] - exact) / np.abs(runs[1][1] - exact)
    assert 3.0 < np.median(ratio[np.abs(runs[1][1] - exact) > 1e-9 * scale]) < 5.0


@pytest.mark.parametrize("output", ["q", "tension_A", "tension_anchor"])
def test_the_paper_lumped_model_refuses_outputs_that_follow_the_winch_rate(output):
    sys = tc.load_case("windy300")
    with pytest.raises(tc.CaseError) as info:
        tc.lumped_ss(sys, "longitudinal", 10, inputs="winch_l", outputs=output,
                     in_plane="delaurier")
    assert info.value.field == "outputs" and output in str(info.value)
    assert "winch_l" not in tc.lumped_ss(sys, "longitudinal", 10,
                                          in_plane="delaurier").input_labels


def test_the_nonlinear_model_linearised_converges_to_the_coupled_winch_response():
    # With the links' strain-rate damping (none on the first link, whose lower end is the
    # paid-out cable) the linearisation converges at second order; 32/64 links extrapolated
    # meet the coupled theory to 1e-5 of each row (measured 4.1e-6, as without damping), the
    # anchor's angle to 1e-4 (4.5e-5: slower convergence at the anchor).
    sys = tc.load_case("windy300")
    outputs = ["theta", "x_cm", "z_cm", "tension_anchor", "tension_A", "cable_angle_anchor"]
    s = 1j * np.array([0.05, 0.3, 1.0])
    exact = _winch(sys, outputs, s, "coupled")
    rows, column = [NONLINEAR_OUTPUTS.index(n) for n in outputs], NONLINEAR_INPUTS.index(
        "winch_l")
    runs = [(N, NonlinearModel(sys, N, stretch=1e-7).linearize()[rows, column](s)[:, 0])
            for N in (32, 64)]
    error = np.abs(_extrapolated(runs) - exact) / np.abs(exact).max(axis=1, keepdims=True)
    assert error[:-1].max() < 1e-5 and error[-1].max() < 1e-4, error


def test_the_coupled_lumped_model_meets_the_winch_response_and_converges():
    # tc.lumped_ss's coupled model (default strain-rate damping): exact at s -> 0 to the
    # links' discretisation (1e-6); at 0.3 and 1 rad/s the tension is off by 3.3e-5, 1.2e-5
    # with 16 links and 1.6e-5, 2.8e-6 with 32 (z_cm 1.7e-6, 1.7e-5 and 8.0e-7, 7.9e-6), first
    # order: the first link's tangential drag misses the paid-out cable's sliding (second
    # order without tangential drag). A damping that counted the pay-out as stretch lagged
    # it by s D/EA: 1.1e-3 and 3.4e-3 at every N.
    sys = tc.load_case("windy300")
    s = 1j * np.array([1e-6, 0.3, 1.0])
    exact = _winch(sys, ["z_cm", "tension_anchor"], s, "coupled")
    coarse, fine = (np.abs(tc.lumped_ss(sys, "longitudinal", N, inputs="winch_l",
                                        outputs=["z_cm", "tension_anchor"],
                                        in_plane="coupled")(s)[:, 0] - exact) / np.abs(exact)
                    for N in (16, 32))
    assert fine[:, 0].max() < 1e-6
    assert fine[:, 1:].max() < 2.5e-5, fine
    assert np.all(fine[:, 1:] < 0.6 * coarse[:, 1:]), fine / coarse


def test_the_nonlinear_winch_column_is_its_finite_difference():
    # CasADi's exact derivative of the state derivative and the outputs in winch_l against
    # central differences of the numpy model (step 1e-6 m, below the links' static stretch of
    # 3.7e-5 m, so none goes slack: truncation and round-off ~1e-7 relative).
    model = NonlinearModel(tc.load_case("windy300"), 8)
    eq = model.equilibrium()
    k = NONLINEAR_INPUTS.index("winch_l")
    _, b, _, d = model.jacobians(eq.state, eq.inputs)
    du = np.zeros(len(NONLINEAR_INPUTS))
    du[k] = 1e-6
    fd_b = (model.derivative(eq.state, eq.inputs + du)
            - model.derivative(eq.state, eq.inputs - du)) / 2e-6
    fd_d = (model.outputs(eq.state, eq.inputs + du)
            - model.outputs(eq.state, eq.inputs - du)) / 2e-6
    np.testing.assert_allclose(fd_b, np.asarray(b)[:, k], rtol=1e-5,
                               atol=1e-6 * np.abs(fd_b).max())
    np.testing.assert_allclose(fd_d, np.asarray(d)[:, k], rtol=1e-5,
                               atol=1e-6 * np.abs(fd_d).max())
    assert abs(fd_d[NONLINEAR_OUTPUTS.index("tension_anchor")]) > 0


def test_bodies_along_the_cable_refuse_the_winch():
    sys = tc.load_case("delaurier1972_payload")
    with pytest.raises(tc.CaseError) as info:
        tc.transfer(sys, "longitudinal", inputs="winch_l")
    assert "winch_l" in str(info.value)


def test_the_winch_tension_controller_of_the_tutorial():
    # docs/feedback.rst: a speed command on the tension through a second-order drive, on the
    # paper's balloon with its altitude terms. Checked: the exact loop's margins, certified
    # closed-loop roots near the pendulum mode (the tutorial's full default region takes
    # ~30 s; here a small region, and the loop gain below 1 above the default one), the
    # exact gust-to-tension ratio, and the nonlinear model under 1 m/s more wind for 20 s.
    import control

    sys = tc.load_case("delaurier1972").replace("analysis.stratification", "consistent")
    k, ww, zw = 1e-3, 0.5, 0.7
    K = control.tf([-k * ww**2], [1.0, 2 * zw * ww, ww**2, 0.0],
                   inputs="tension_anchor", outputs="winch_l", name="winch")
    cl = tc.feedback(sys, K, in_plane="coupled", tolerance=1e-6)
    margins = cl.margins()
    assert margins.gm == np.inf and margins.pm == pytest.approx(112.00, abs=0.05)
    rs = tc.roots(cl, region=(-0.1, 0.05, -0.1, 0.1))
    assert rs.certified and rs.count == 3
    np.testing.assert_allclose(np.sort_complex(rs.roots), [-0.016372 - 0.017160j,
                                                           -0.016372 + 0.017160j, -0.003104],
                               atol=2e-6)
    assert cl.covers(cl.default_region())[0]
    w = np.array([0.005, 0.017, 0.05, 0.2])
    closed = cl.transfer(1j * w, inputs="u_gust", outputs="tension_anchor")[:, 0, 0]
    opened = _winch_free_gust(sys, w)
    assert np.all((np.abs(closed / opened) > 0.39) & (np.abs(closed / opened) < 0.46))
    # the nonlinear model: bounded, the tension's variation nearly halved, decaying
    from tethercs.signals import NONLINEAR_OUTPUTS as names

    t = np.linspace(0.0, 600.0, 601)
    gust = {"u_gust": np.where(t < 20.0, -1.0, 0.0)}
    yc = np.asarray(cl.nonlinear_response(t, gust, elements=8).outputs)
    yo = np.asarray(NonlinearModel(sys, 8).simulate(t, inputs=gust).outputs)
    tension = names.index("tension_anchor")
    assert np.abs(yc[tension]).max() < 0.6 * np.abs(yo[tension]).max()
    assert np.sqrt(np.mean(yc[tension]**2)) < 0.5 * np.sqrt(np.mean(yo[tension]**2))
    winch = yc[-1]
    assert np.abs(winch).max() < 3.0 and np.abs(np.diff(winch)).max() < 0.2
    assert abs(winch[-1]) < 0.25 * np.abs(winch).max()  # the slow return, e^(-t/322 s)
    assert np.abs(yc[tension][-100:]).max() < 0.02 * np.abs(yc[tension]).max()


def _winch_free_gust(sys, omega):
    H = tc.transfer(sys, "longitudinal", inputs="u_gust", outputs="tension_anchor",
                    in_plane="coupled")
    return H(1j * omega)
