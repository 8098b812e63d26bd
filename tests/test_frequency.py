"""Exact frequency responses (tethercs.frequency) against independent references.

References: closed forms for a uniform damped string with a gust load and for a vertical heavy
cable (Bessel functions); closed-form steady responses (a lateral gust turns the whole
equilibrium about the vertical through the anchor; an anchor motion translates it); the
lumped-mass model, a second formulation converging at second order; the certified roots of
tethercs.roots (a different evaluation of the characteristic function); python-control itself
for margins, interconnection and plots.
"""

import math
import re

import control as ct
import numpy as np
import pytest
from systems import taut_string_system
from scipy.special import j0, j1, y0, y1

import tethercs as tc
from tethercs.errors import CaseError, TethercsError
from tethercs.frequency import (ExactTransfer, _BandPolynomial, cable_port, frequency_response,
                                transfer)
from tethercs.linear import INPUT_SIGNALS, OUTPUT_SIGNALS
from tethercs.lumped import lumped_ss


@pytest.fixture(scope="module")
def model(delaurier):
    return tc.linearize(delaurier)


@pytest.fixture(scope="module")
def windy_string():
    """A light taut string in a weak wind: lightly damped pendulum and cable modes."""
    return tc.linearize(taut_string_system(density=1.2, wind_speed=3.0))


# -- the cable port against closed forms ------------------------------------------------------

class UniformLine:
    """Constant tension T, mass m, drag damping c, no slope term, uniform gust load c."""

    plane = "lateral"

    def __init__(self, length, tension, mass, damping):
        self.length, self.tension_top, self.m, self.c = length, tension, mass, damping

    def coefficients(self, s):
        s = np.asarray(s, dtype=float)
        one = np.ones(s.shape)
        return self.tension_top * one, 0 * one, self.m * one, self.c * one

    def gust_loads(self, s):
        return self.c * np.ones((1,) + np.shape(s))


def test_uniform_damped_string_port_closed_forms():
    # T y'' - k y = -c g, k = m s^2 + c s, kappa = sqrt(k/T): u1 = sinh(kappa s)/kappa,
    # u0 = cosh(kappa s), forced from rest y_p = (c g/k)(1 - cosh(kappa s)).
    T, m, c, L = 900.0, 0.3, 0.08, 60.0
    s = np.array([0.05j, 1.0j, 7.0j, -0.2 + 3.0j, 0.4 + 0.1j, 2.0])
    port = cable_port(UniformLine(L, T, m, c), s)
    k = m * s**2 + c * s
    kap = np.sqrt(k / T)
    sh, ch = np.sinh(kap * L), np.cosh(kap * L)
    expected = dict(stiffness=T * kap * ch / sh, anchor_gain=T * kap / sh,
                    gust_gain=T * c * kap * np.tanh(kap * L / 2) / k,
                    top_displacement=sh / kap, anchor_slope=kap * ch / sh,
                    gust_slope=(c / k) * (1 - ch) * kap / sh)
    for name, value in expected.items():
        got = getattr(port, name)
        got = got[..., 0] if got.ndim > 1 else got
        # Constant coefficients make every section exact: only rounding and the series
        # truncation (1e-3 of the tolerance) remain.
        np.testing.assert_allclose(got, value, rtol=1e-10, err_msg=name)
    # Quasi-static limit: half of the drag load on the cable reaches the top.
    low = cable_port(UniformLine(L, T, m, c), np.array([1e-7j])).gust_gain[0, 0]
    assert abs(low - c * L / 2) < 1e-6 * c * L


class HeavyLine:
    """A vertical heavy cable in vacuum: T = T0 - w (L - s), G = w, no damping."""

    plane = "lateral"

    def __init__(self, length, tension, weight, mass):
        self.length, self.tension_top, self.w, self.m = length, tension, weight, mass

    def coefficients(self, s):
        s = np.asarray(s, dtype=float)
        one = np.ones(s.shape)
        return (self.tension_top - self.w * (self.length - s), self.w * one, self.m * one,
                0 * one)

    def gust_loads(self, s):
        return np.zeros((1,) + np.shape(s))


def bessel_solutions(line, omega):
    """(y, y') at the top of the solutions with (y, y')(0) = (0, 1) and (1, 0).

    (T y')' + m omega^2 y = 0 with T = w r: y = a J0(z) + b Y0(z), z = 2 omega sqrt(m r/w).
    """
    w, m = line.w, line.m
    z = lambda r: 2 * omega * np.sqrt(m * r / w)  # noqa: E731
    dz = lambda r: omega * np.sqrt(m / (w * r))  # noqa: E731
    r0, r1 = (line.tension_top - w * line.length) / w, line.tension_top / w

    def state(a, b, r):
        return a * j0(z(r)) + b * y0(z(r)), -(a * j1(z(r)) + b * y1(z(r))) * dz(r)

    out = []
    for value, slope in ((0.0, 1.0), (1.0, 0.0)):
        # Solve a J0 + b Y0 = value, -(a J1 + b Y1) dz = slope at the anchor.
        M = np.array([[j0(z(r0)), y0(z(r0))], [-j1(z(r0)) * dz(r0), -y1(z(r0)) * dz(r0)]])
        a, b = np.linalg.solve(np.moveaxis(M, -1, 0), np.array([value, slope])).T
        out.append(state(a, b, r1))
    return out


def test_heavy_cable_port_against_bessel_solutions():
    # MODEL.md 7(d): 4000 ft, T0 = 1378 lbf, w = 0.1998 lbf/ft; the tension varies 58 %.
    lbf, ft = 4.4482216152605, 0.3048
    w = 0.199801 * lbf / ft
    line = HeavyLine(4000 * ft, 1378 * lbf, w, w / 9.80665)
    omega = np.array([0.0241, 0.3066, 0.9])
    port = cable_port(line, 1j * omega, tolerance=1e-9)
    (y1_, yp1), (y0_, yp0) = bessel_solutions(line, omega)
    W = yp1 / y1_
    T0 = line.tension_top
    # Tolerance 1e-9 asked; 1e-8 allows for the Bessel evaluation and the estimate's slack.
    np.testing.assert_allclose(port.stiffness, T0 * W, rtol=1e-8)
    np.testing.assert_allclose(port.anchor_gain, -T0 * (yp0 - W * y0_), rtol=1e-8)
    np.testing.assert_allclose(port.top_displacement, y1_, rtol=1e-8)
    np.testing.assert_allclose(port.anchor_slope, y0_ / y1_, rtol=1e-8)


def test_block_recursion_agrees_with_one_product(model, monkeypatch):
    # The Riccati recursion across blocks (used when a cable grows strongly) against a single
    # product of all sections, where a single product is still accurate.
    import tethercs.frequency as fr

    s = np.array([0.01j, 0.2j, 0.9j, -0.1 + 0.5j])
    reference = transfer(model, "longitudinal")(s)
    monkeypatch.setattr(fr, "_BLOCK_GROWTH", 0.02)  # blocks of a few sections
    monkeypatch.setattr(fr._BandPolynomial, "build", classmethod(lambda *a: None))
    split = transfer(model, "longitudinal")(s)
    scale = np.abs(reference).max(axis=-1, keepdims=True) + 1e-300
    assert np.max(np.abs(split - reference) / scale) < 1e-10


def test_band_polynomials_reproduce_the_sections(model, monkeypatch):
    s = 1j * np.logspace(-3, 0.3, 40)
    fast = transfer(model, "lateral")(s)
    monkeypatch.setattr(_BandPolynomial, "build", classmethod(lambda *a: None))
    slow = transfer(model, "lateral")(s)
    scale = np.abs(slow).max(axis=-1, keepdims=True) + 1e-300
    # The polynomials are accepted only when they match the sections to 1e-2 of tolerance.
    assert np.max(np.abs(fast - slow) / scale) < 1e-9


# -- closed-form steady responses ---------------------------------------------------------------

def test_lateral_gust_turns_the_whole_equilibrium(model):
    # A steady side gust v turns the wind by v/U; the turned equilibrium is exact, so y_A =
    # offset v/U, the nose turns into the wind (psi = -v/U), no roll, and the cable's tangent
    # turns by cos(phi) v/U. This needs the gust load on the cable, not only on the body.
    eq = model.equilibrium
    U = eq.system.environment.wind_speed
    G = transfer(model, "lateral", inputs="v_gust")
    H = dict(zip(G.output_labels, G(np.array([0j]))[:, 0, 0].real))
    rotation = tc.linear.pitch_rotation(eq.trim_pitch)
    r_attach = rotation @ eq.system.body.attachment.vector()
    # Relative tolerance 1e-8: the cable integration (1e-8) and the equilibrium's solver.
    assert H["y_A"] == pytest.approx(eq.offset / U, rel=1e-8)
    assert H["y_cm"] == pytest.approx((eq.offset + r_attach[0]) / U, rel=1e-8)
    assert H["psi"] == pytest.approx(-1 / U, rel=1e-8)
    assert abs(H["phi"]) < 1e-8 / U
    assert H["cable_angle_anchor"] == pytest.approx(math.cos(eq.angle_anchor) / U, rel=1e-7)
    assert H["cable_angle_top"] == pytest.approx(math.cos(eq.angle_top) / U, rel=1e-7)


def test_lateral_anchor_motion_translates_everything(model):
    # A steady side shift of the anchor shifts the whole equilibrium (uniform wind): 1 for the
    # displacements, 0 for the angles, to the cable tolerance (1e-8) and rounding.
    G = transfer(model, "lateral", inputs="y_anchor")
    H = dict(zip(G.output_labels, G(np.array([0j]))[:, 0, 0]))
    for name in ("y_A", "y_cm"):
        assert abs(H[name] - 1) < 1e-9
    for name in ("phi", "psi", "cable_angle_anchor", "cable_angle_top"):
        assert abs(H[name]) < 1e-9


def test_vertical_cable_in_vacuum_tension_and_anchor():
    # Calm vacuum, vertical cable, attachment under the mass centre: the body cannot move
    # along the cable, so a vertical force goes straight into the tension at every frequency
    # (down, towards the anchor, slackens it); a slow anchor motion carries the body along.
    lin = tc.linearize(taut_string_system())
    G = transfer(lin, "longitudinal", inputs=["F_z", "x_anchor"])
    w = np.array([0.0, 0.3, 3.0, 30.0])
    H = G.frequency_response(w)
    names = G.output_labels
    tension = H.frdata[names.index("tension_A"), 0]
    np.testing.assert_allclose(tension, -1.0, atol=1e-12)  # algebraic: only rounding remains
    # The anchor moves along n(0) = x here; tolerance as for any steady response (1e-8).
    for name in ("zeta_A", "x_cm"):
        assert abs(H.frdata[names.index(name), 1, 0] - 1) < 1e-9
    assert abs(H.frdata[names.index("theta"), 1, 0]) < 1e-9


# -- against the lumped model -------------------------------------------------------------------

@pytest.mark.parametrize("plane", tc.PLANES)
def test_low_frequency_response_agrees_with_fine_lumped_model(model, plane):
    # All inputs to all outputs at low frequency. The lumped model converges at second order:
    # its error at N = 400 is predicted from N = 200 and 400 by Richardson, (H400 - H200)/3.
    # (the paper's lumped model takes the winch only when asked for: tests/test_winch.py)
    s = 1j * np.array([0.002, 0.01, 0.03])
    G200 = lumped_ss(model, plane, elements=200)
    exact = transfer(model, plane, inputs=G200.input_labels)(s)
    H200, H400 = (G(s) for G in (G200, lumped_ss(model, plane, elements=400)))
    scale = np.abs(exact).max(axis=-1, keepdims=True) + 1e-300
    predicted = np.abs(H400 - H200) / 3 / scale
    actual = np.abs(H400 - exact) / scale
    # Within twice the prediction, plus the exact model's own tolerance (1e-8) over the
    # entries that vanish to that level.
    assert np.all(actual <= 2 * predicted + 1e-7), float((actual - 2 * predicted).max())
    assert actual.max() > 1e-9  # the comparison is not vacuous: N = 400 is still an approximation
    # and the convergence is second order (ratio 4 per halving), on the entries that matter.
    H100 = lumped_ss(model, plane, elements=100)(s)
    big = np.abs(exact) > 1e-3 * scale
    ratio = np.median(np.abs(H100 - exact)[big] / np.abs(H200 - exact)[big])
    assert 3.2 < ratio < 4.8


def test_strongly_damped_cable_agrees_with_lumped_model():
    # A 1 km cable in a 3 m/s water current: the wave grows by e^14 along it at high
    # frequency, so the cable is carried block by block (Riccati recursion), not in one product.
    lin = tc.linearize(taut_string_system(length=1000.0, tension=1e5, mass=500.0,
                                          mass_per_length=1.0, density=1000.0, wind_speed=3.0))
    cable = lin.lateral.cable
    assert abs(cable.asymptote) * cable.travel_time > 10
    pairs = [("y_A", "F_y"), ("y_A", "v_gust"), ("y_A", "y_anchor"),
             ("cable_angle_anchor", "v_gust")]
    s = 1j * np.array([0.5, 1.0, 3.0])
    G = transfer(lin, "lateral")
    index = [(G.output_labels.index(o), G.input_labels.index(i)) for o, i in pairs]
    exact = np.array([G(s)[k] for k in index])
    H200, H400 = (np.array([lumped_ss(lin, "lateral", elements=n)(s)[k] for k in index])
                  for n in (200, 400))
    actual, predicted = np.abs(H400 - exact), np.abs(H400 - H200) / 3
    assert np.all(actual <= 2 * predicted), (actual, predicted)
    assert np.all(np.isfinite(exact))


# -- poles and resonances -----------------------------------------------------------------------

def test_poles_are_the_certified_roots(windy_string):
    # Near a root r the response grows as 1/|s - r|: halving the distance doubles it.
    rs = tc.roots(windy_string, "longitudinal")
    G = transfer(windy_string, "longitudinal", inputs="F_x", outputs="zeta_A")
    for r in rs.roots[rs.roots.imag > 0][:4]:
        d = 1e-5 * abs(r)
        h1, h2 = np.abs(G(np.array([r + d, r + d / 2])))
        assert h2 / h1 == pytest.approx(2.0, rel=1e-2)


def test_resonance_peaks_sit_at_the_roots_frequencies(windy_string):
    rs = tc.roots(windy_string, "longitudinal")
    upper = rs.roots[rs.roots.imag > 0]
    G = transfer(windy_string, "longitudinal", inputs="F_x", outputs="zeta_A")
    w = np.linspace(0.3, 10.0, 20000)
    mag = np.abs(G(1j * w))
    peaks = np.nonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] > mag[2:]))[0] + 1
    assert len(peaks) >= 3
    for k in peaks:
        nearest = upper[np.argmin(np.abs(upper.imag - w[k]))]
        # A peak lies within the half-power half width |Re r| of its root's frequency
        # (neighbouring modes and the residue's phase shift it by a fraction of that).
        assert abs(w[k] - nearest.imag) < abs(nearest.real), (w[k], nearest)
    # The pendulum mode stands alone: its peak is at Im r to 5 % of the half width.
    r1 = upper[np.argmin(upper.imag)]
    k1 = peaks[np.argmin(np.abs(w[peaks] - r1.imag))]
    assert abs(w[k1] - r1.imag) < 0.05 * abs(r1.real) + (w[1] - w[0])


# -- python-control interplay -------------------------------------------------------------------

def modal_response(G, omega):
    """Frequency response of a SISO StateSpace from its eigen-decomposition (one O(n^3) step)."""
    A, B, C, D = (np.asarray(x) for x in (G.A, G.B, G.C, G.D))
    lam, V = np.linalg.eig(A)
    b, c = np.linalg.solve(V, B)[:, 0], (C @ V)[0]
    r = (c * b) @ (1.0 / (1j * omega[None, :] - lam[:, None])) + D[0, 0]
    return ct.FrequencyResponseData(r, omega, inputs=G.input_labels, outputs=G.output_labels)


def test_stability_margins_with_pid_agree_with_fine_lumped_model(model):
    # Station keeping: a side thruster F_y driven by a PID on y_A through a second-order
    # actuator lag. The same python-control margins on the exact FRD and on lumped models.
    omega = np.logspace(-3, 1, 800)
    H = frequency_response(model, omega, "lateral", inputs="F_y", outputs="y_A")
    s = ct.tf("s")
    K = 100 * (1 + 1 / (200 * s) + 20 * s / (1 + 0.4 * s)) / (1 + 0.5 * s) ** 2
    exact = np.array(ct.stability_margins(ct.series(H, K)))
    lumped = {n: np.array(ct.stability_margins(K * modal_response(
        lumped_ss(model, "lateral", elements=n, inputs="F_y", outputs="y_A"), omega)))
        for n in (100, 200)}
    assert np.all(np.isfinite(exact[[0, 1, 2, 3, 4, 5]]))  # GM, PM, SM and their frequencies
    assert 2 < exact[0] < 50 and 20 < exact[1] < 120
    # Richardson: the N = 200 model is off by about (M200 - M100)/3; allow three times that
    # plus 1e-7 relative for the interpolation on the shared grid.
    predicted = np.abs(lumped[200] - lumped[100]) / 3
    assert np.all(np.abs(exact - lumped[200]) <= 3 * predicted + 1e-7 * np.abs(exact))


def test_feedback_with_a_controller_and_names(model):
    omega = np.logspace(-3, 0, 300)
    H = frequency_response(model, omega, "longitudinal", inputs=["F_x"], outputs=["x_cm"])
    K = ct.tf([50.0, 5.0], [1.0, 0.0])
    closed = ct.feedback(ct.series(K, H), 1)
    expected = (K(1j * omega) * H.frdata[0, 0]) / (1 + K(1j * omega) * H.frdata[0, 0])
    np.testing.assert_allclose(closed.frdata[0, 0], expected, rtol=1e-12)


def test_names_survive_the_operations_that_keep_them(model):
    omega = np.logspace(-3, 0, 50)
    H = frequency_response(model, omega, "longitudinal")
    assert H.input_labels == [s.name for s in INPUT_SIGNALS["longitudinal"]]
    assert H.output_labels == [s.name for s in OUTPUT_SIGNALS["longitudinal"]]
    assert H.name == "delaurier1972_longitudinal" and "." not in H.name
    sub = H["tension_A", "u_gust"]
    assert (sub.input_labels, sub.output_labels) == (["u_gust"], ["tension_A"])
    np.testing.assert_array_equal(sub.frdata[0, 0], H.frdata[7, 0])
    assert H.copy().input_labels == H.input_labels
    G = lumped_ss(model, "longitudinal", elements=20)
    sampled = ct.frd(G, omega[:5])
    # the paper's lumped model takes the winch only when asked for (some outputs follow its rate)
    assert sampled.input_labels == [n for n in H.input_labels if n != "winch_l"]
    assert sampled.output_labels == H.output_labels
    # Named interconnection: python-control wires the lumped model to a controller by names;
    # closing the loop with gain k moves the poles to those of A - k B C.
    K = ct.tf([-200.0], [1.0], inputs="e", outputs="F_x", name="K")
    error = ct.summing_junction(inputs=["r", "-x_cm"], output="e")
    loop = ct.interconnect([G["x_cm", "F_x"], K, error], inputs="r", outputs="x_cm")
    plant = G["x_cm", "F_x"]
    expected = np.linalg.eigvals(plant.A + 200.0 * plant.B @ plant.C)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(loop.A)),
                               np.sort_complex(expected), rtol=1e-8, atol=1e-12)


def test_bode_and_nyquist_plots_take_the_frd(model):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    omega = np.logspace(-3, 0, 200)
    H = frequency_response(model, omega, "lateral", inputs="F_y", outputs="y_A")
    bode = ct.bode_plot(H)
    # python-control plots our data unchanged, under our system's name.
    np.testing.assert_allclose(bode.lines[0, 0][0].get_ydata(), np.abs(H.frdata[0, 0]))
    assert "delaurier1972_lateral" in bode.figure._suptitle.get_text()
    nyquist = ct.nyquist_plot(ct.nyquist_response(H, warn_encirclements=False))
    line = nyquist.lines[0, 0][0]
    np.testing.assert_allclose(line.get_xdata()[:50], H.frdata[0, 0].real[:50])
    plt.close("all")


# -- the ExactTransfer object and its errors ----------------------------------------------------

def test_transfer_shapes_and_squeeze(model):
    G = transfer(model, "lateral")
    assert isinstance(G, ExactTransfer)
    s = np.array([[0.01j, 0.1j], [0.2j, -0.1 + 0.4j]])
    assert G(s).shape == (8, 6, 2, 2)
    siso = G.select("F_y", "y_A")
    assert siso(s).shape == (2, 2)
    np.testing.assert_allclose(siso(s), G(s)[5, 1], rtol=1e-14)
    # Conjugate symmetry of a real system.
    np.testing.assert_allclose(G(np.conj(s)), np.conj(G(s)), rtol=1e-12, atol=1e-300)


def test_arithmetic_on_the_transfer_is_refused_with_a_pointer(model):
    G = transfer(model, "lateral", inputs="F_y", outputs="y_A")
    for op in (lambda: G + 1, lambda: 2 * G, lambda: G * ct.tf(1, [1, 1]),
               lambda: np.multiply(2.0, G), lambda: -G):
        with pytest.raises(TypeError, match="frequency_response"):
            op()
    with pytest.raises(TypeError, match="cannot change"):
        frequency_response(G, [0.1], tolerance=1e-6)


def test_bad_signal_names_list_the_allowed_ones(model):
    with pytest.raises(CaseError) as info:
        transfer(model, "lateral", outputs=["tension_A"])
    message = str(info.value)
    for name in [s.name for s in OUTPUT_SIGNALS["lateral"]]:
        assert name in message
    with pytest.raises(CaseError, match="u_gust"):
        frequency_response(model, [0.1], "longitudinal", inputs=["wind"])
    with pytest.raises(CaseError, match="at most once"):
        transfer(model, "lateral", inputs=["F_y", "F_y"])


@pytest.mark.parametrize("omega", [[], [-0.1], [np.nan], [[0.1, 0.2]], "fast"])
def test_bad_frequencies(model, omega):
    with pytest.raises(CaseError, match="omega"):
        frequency_response(model, omega, "lateral")


def test_bad_plane_and_options(model):
    with pytest.raises(CaseError, match="plane"):
        frequency_response(model, [0.1], "vertical")
    with pytest.raises(CaseError, match="plane"):
        frequency_response(model, [0.1])
    with pytest.raises(CaseError, match="order"):
        transfer(model, "lateral", order=3)
    with pytest.raises(CaseError, match="segments"):
        transfer(model, "lateral", segments=0)
    with pytest.raises(TypeError):
        frequency_response(model, [0.1], "lateral", method="fast")
    with pytest.raises(TethercsError):
        transfer(model, "lateral")(np.array([np.inf]))


def test_fixed_sections_and_order_two(model):
    # DeLaurier's piecewise-constant segments: fixed count, order 2; converges to the default.
    s = np.array([0.02j, 0.3j])
    fine = transfer(model, "longitudinal", inputs="F_x", outputs="zeta_A")(s)
    errors = [np.abs(transfer(model, "longitudinal", inputs="F_x", outputs="zeta_A",
                              segments=n, order=2)(s) - fine).max() for n in (20, 40)]
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.15)


def test_the_signal_table_documents_every_signal_with_its_unit():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "signals.rst").read_text()
    rows = dict(re.findall(r"\* - ``(\w+)``\n\s+- (.+)", text))
    for plane in tc.PLANES:
        for signal in INPUT_SIGNALS[plane] + OUTPUT_SIGNALS[plane]:
            assert rows.get(signal.name) == signal.unit, signal.name


def _doubling_count(error, start, tolerance, cap):
    """The plain search: double from ``start`` until the error meets the tolerance."""
    n = start
    while error(n) > tolerance and 2 * n <= cap:
        n *= 2
    return n


@pytest.mark.parametrize("error", [
    lambda n: 3.0 * n ** -4.0,  # in its asymptotic range from the start
    lambda n: 3.0 * n ** -4.0 * (1.0 + 400.0 / n ** 2),  # far larger at few sections
    lambda n: math.inf if n < 32 else 50.0 * n ** -4.0,  # too long for the series at first
    lambda n: 1e-3 * n ** -1.0,  # slower than the order assumes
])
@pytest.mark.parametrize("start", [4, 16])
def test_band_section_count_finds_the_doubling_searchs_count(error, start):
    """The predicted search returns the count (and its error) that plain doubling reaches,
    never below the start, whatever the error's convergence."""
    from tethercs.frequency import _MAX_SEGMENTS, band_section_count

    trials = []

    def change(n, probes):
        trials.append(n)
        return error(n)

    tolerance = 1e-8
    n, e = band_section_count(change, 1.0, start, tolerance)
    expected = _doubling_count(error, start, tolerance, _MAX_SEGMENTS)
    assert (n, e) == (expected, error(expected))
    assert min(trials) >= start
    assert len(trials) <= 2 + int(math.log2(expected / start))
