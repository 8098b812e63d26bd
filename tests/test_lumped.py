"""Lumped-mass state-space models (tethercs.lumped) against independent references.

References: the closed-form modes of a taut string with an end mass (MODEL.md 7(a)); the
certified exact roots (tethercs.roots) for the measured convergence order; the closed-form
steady response to a side gust (the whole equilibrium turns into the wind); the exact
transfer matrix at s = 0; python-control's own simulation, Lyapunov-free checks of the
balanced-truncation bound on a frequency grid, and round trips through the file formats.
"""

import math

import control as ct
import numpy as np
import pytest
from scipy.io import loadmat
from scipy.optimize import brentq

import tethercs as tc
from tethercs.errors import CaseError, TethercsError
from tethercs.frequency import transfer
from tethercs.linear import INPUT_SIGNALS, OUTPUT_SIGNALS
from tethercs.lumped import (balanced_truncation, load_statespace, lumped_ss, save_statespace,
                             static_state)

G0 = 9.80665


@pytest.fixture(scope="module")
def model(delaurier):
    return tc.linearize(delaurier)


@pytest.fixture(scope="module")
def exact_roots(model):
    return {plane: tc.roots(model, plane, tolerance=1e-10) for plane in tc.PLANES}


def vacuum_string(gravity=1e-9, **body):
    """A point-like body on a vertical cable in vacuum, attached at its mass centre."""
    body.setdefault("inertia", tc.Inertia(1.0, 1000.0, 1.0))
    return tc.TetheredSystem(
        cable=tc.Cable(length=100.0, diameter=0.01, mass_per_length=0.1),
        body=tc.Body(mass=10.0, buoyancy=1000.0 + 10.0 * gravity, attachment=tc.Point(0, 0),
                     center_of_buoyancy=tc.Point(0, -1.0), **body),
        environment=tc.Environment(fluid="constant", density=0.0, gravity=gravity))


def nearest(values, target):
    return values[np.argmin(np.abs(values - target))]


def measured_order(counts, errors):
    return -np.polyfit(np.log(counts), np.log(errors), 1)[0]


# -- convergence ----------------------------------------------------------------------------

@pytest.mark.parametrize("plane", tc.PLANES)
def test_eigenvalues_converge_to_the_exact_roots_at_second_order(model, exact_roots, plane):
    rs = exact_roots[plane]
    upper = rs.roots[rs.roots.imag > 0]
    targets = [rs.dominant, upper[np.argsort(upper.imag)][1]]  # pendulum mode, a cable mode
    counts = np.array([10, 20, 40, 80])
    for target in targets:
        errors = [abs(nearest(np.linalg.eigvals(lumped_ss(model, plane, elements=n).A),
                              target) - target) for n in counts]
        order = measured_order(counts, errors)
        assert abs(order - 2.0) <= 0.3, (target, errors, order)
        # The roots are certified to 1e-10 relative: far below the smallest error measured.
        assert errors[-1] > 100 * 1e-10 * abs(target)


def test_taut_string_modes_closed_form():
    # MODEL.md 7(a): x tan x = beta = rho_c L/m = 1, omega = x c/L = x rad/s (c = 100 m/s).
    x = np.array([brentq(lambda x: x * math.tan(x) - 1.0, a, b)
                  for a, b in ((0.1, 1.5), (3.2, 4.6), (6.3, 7.8))])
    counts = np.array([16, 32, 64])
    errors = []
    for n in counts:
        ev = np.linalg.eigvals(lumped_ss(vacuum_string(), "lateral", elements=n).A)
        errors.append([abs(nearest(ev, 1j * xi).imag - xi) / xi for xi in x])
    errors = np.array(errors)
    for k in range(3):
        assert abs(measured_order(counts, errors[:, k]) - 2.0) <= 0.3
    assert errors[-1, 0] < 1e-4  # the first mode to 1e-4 with 64 elements


def test_steady_side_gust_turns_the_equilibrium(model):
    # The turned equilibrium (y_A = offset/U, psi = -1/U per unit v_gust) is exact; the lumped
    # steady state converges to it at second order.
    eq = model.equilibrium
    U = eq.system.environment.wind_speed
    gains = {n: ct.dcgain(lumped_ss(model, "lateral", elements=n, inputs="v_gust",
                                    outputs=["y_A", "psi"])) for n in (50, 100)}
    expected = np.array([eq.offset / U, -1.0 / U])
    errors = [np.abs(np.ravel(gains[n]) - expected) for n in (50, 100)]
    assert np.all(errors[1] <= errors[0] / 3 + 1e-12)
    np.testing.assert_allclose(np.ravel(gains[100]), expected, rtol=2e-5)


# -- time responses -------------------------------------------------------------------------

def test_gust_step_settles_at_the_exact_steady_response(model):
    G = lumped_ss(model, "longitudinal", elements=40, inputs="w_gust",
                  outputs=["x_cm", "tension_A"])
    t = np.linspace(0.0, 3000.0, 3001)
    response = ct.step_response(G, t)
    final = response.outputs[:, 0, -1]
    exact = transfer(model, "longitudinal", inputs="w_gust",
                     outputs=["x_cm", "tension_A"])(np.array([0j]))[:, 0, 0].real
    # The slowest mode decays as exp(-0.0148 t): e^-44 at 3000 s; the lumped model with 40
    # elements is off by about 1e-3 (second order, 2e-6 at 800 elements).
    np.testing.assert_allclose(final, exact, rtol=2e-3)
    assert response.output_labels == ["x_cm", "tension_A"]


def test_release_from_a_displacement_decays_with_the_dominant_root(model, exact_roots):
    G = lumped_ss(model, "lateral", elements=40, outputs="y_A")
    x0 = static_state(G, y_A=1.0)
    t = np.arange(0.0, 3000.0, 2.0)
    y = np.asarray(ct.initial_response(G, t, x0).outputs).ravel()
    assert y[0] == pytest.approx(1.0)
    # Late in the release only the dominant mode is left (the next decays 25 times faster):
    # y[k+2] = 2 Re(z) y[k+1] - |z|^2 y[k] with z = exp(sigma dt). Least squares for sigma.
    late = y[t > 600]
    a, b = np.linalg.lstsq(np.column_stack([late[1:-1], late[:-2]]), late[2:], rcond=None)[0]
    z = np.roots([1.0, -a, -b])
    sigma = np.log(z[np.argmax(z.imag)]) / (t[1] - t[0])
    dominant = exact_roots["lateral"].dominant
    # 40 elements: the lumped dominant root is 1e-5 off; the fit adds rounding only.
    assert abs(sigma - dominant) < 1e-3 * abs(dominant)


def test_static_state_is_at_rest_in_the_static_shape():
    string = vacuum_string(gravity=G0).replace("analysis.in_plane", "delaurier")
    G = lumped_ss(string, "longitudinal", elements=50)
    x = static_state(G, zeta_A=0.5)
    names = G.state_labels
    size = G.nstates // 2
    assert np.abs(G.A @ x)[size:size + 49].max() < 1e-9  # no cable node accelerates
    # In vacuum T' = G: the static shape solves (T y')' = 0, y = zeta_A int ds/T / int ds/T.
    cable = tc.linearize(vacuum_string(gravity=G0)).longitudinal.cable
    s = np.linspace(0, 100.0, 2001)
    inverse = 1.0 / cable.coefficients(s)[0]
    integral = np.concatenate([[0], np.cumsum(0.5 * (inverse[1:] + inverse[:-1]) * np.diff(s))])
    expected = 0.5 * np.interp(2.0 * np.arange(1, 50), s, integral) / integral[-1]
    np.testing.assert_allclose(x[:49], expected, rtol=1e-6)
    assert names[49:51] == ["zeta_A", "theta"] and x[49] == 0.5
    with pytest.raises(CaseError, match="zeta_A"):
        static_state(G, y_A=1.0)
    with pytest.raises(CaseError, match="lumped_ss"):
        static_state(balanced_truncation(lumped_ss(tc.load_case("delaurier1972"),
                                                   "longitudinal", elements=4), 4).system)


# -- names, structure, errors -----------------------------------------------------------------

@pytest.mark.parametrize("plane", tc.PLANES)
def test_names_match_the_exact_response(model, plane):
    G = lumped_ss(model, plane, elements=5)
    # the paper's lumped model takes the winch only when asked for (tests/test_winch.py)
    assert G.input_labels == [s.name for s in INPUT_SIGNALS[plane] if s.name != "winch_l"]
    assert G.output_labels == [s.name for s in OUTPUT_SIGNALS[plane]]
    node = "zeta" if plane == "longitudinal" else "y"
    coordinates = list(model.plane(plane).coordinates)
    expected = [f"{node}_{i}" for i in range(1, 5)] + coordinates
    assert G.state_labels == expected + [f"{c}_dot" for c in expected]
    assert G.name == f"delaurier1972_{plane}_lumped5"
    sub = G[["y_A" if plane == "lateral" else "zeta_A"], [G.input_labels[0]]]
    assert sub.input_labels == [G.input_labels[0]]


def test_bad_arguments(model):
    for bad in (1, 0, 2.5, True, "40"):
        with pytest.raises(CaseError, match="elements"):
            lumped_ss(model, "lateral", elements=bad)
    with pytest.raises(CaseError, match="F_y"):
        lumped_ss(model, "lateral", inputs="F_x")
    with pytest.raises(CaseError, match="plane"):
        lumped_ss(model, "sideways")
    with pytest.raises(TypeError):
        lumped_ss(model, "lateral", nodes=4)


# -- balanced truncation ----------------------------------------------------------------------

def response(G, omega):
    A, B, C, D = (np.asarray(x) for x in (G.A, G.B, G.C, G.D))
    lam, V = np.linalg.eig(A)
    b, c = np.linalg.solve(V, B), C @ V
    return np.einsum("ok,ki,kw->oiw", c, b, 1 / (1j * omega[None, :] - lam[:, None])) \
        + D[:, :, None]


def test_balanced_truncation_error_within_its_bound(model):
    G = lumped_ss(model, "lateral", elements=20, inputs=["F_y", "v_gust"],
                  outputs=["y_A", "psi"])
    red = balanced_truncation(G, 8)
    hsv = red.hankel_singular_values
    assert np.all(np.diff(hsv) <= 1e-12 * hsv[0]) and hsv.size == G.nstates
    assert red.error_bound == pytest.approx(2 * hsv[8:].sum())
    assert red.system.nstates == 8 and red.system.input_labels == ["F_y", "v_gust"]
    omega = np.concatenate([[0.0], np.logspace(-4, 1, 400)])
    diff = response(G, omega) - response(red.system, omega)
    worst = np.linalg.svd(np.moveaxis(diff, -1, 0), compute_uv=False).max()
    # Enns's bound: ||G - Gr||_inf <= 2 (sum of discarded Hankel singular values).
    assert worst <= red.error_bound * (1 + 1e-6)
    assert worst >= hsv[8] * (1 - 1e-6)  # and no better than the first discarded value
    assert "H-infinity" in str(red)


def test_balanced_truncation_needs_a_stable_model():
    # A body attached at its mass centre in calm vacuum yaws freely: eigenvalues at 0.
    G = lumped_ss(vacuum_string(), "lateral", elements=4)
    with pytest.raises(TethercsError, match="stable"):
        balanced_truncation(G, 3)
    with pytest.raises(CaseError, match="order"):
        balanced_truncation(G, 0)


# -- files ------------------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", [".mat", ".npz"])
def test_export_round_trip(model, tmp_path, suffix):
    G = lumped_ss(model, "longitudinal", elements=6)
    path = save_statespace(G, tmp_path / f"model{suffix}", case="delaurier1972", elements=6)
    back = load_statespace(path)
    for k in "ABCD":
        np.testing.assert_array_equal(getattr(back, k), getattr(G, k))
    assert back.input_labels == G.input_labels and back.state_labels == G.state_labels
    assert back.output_labels == G.output_labels and back.name == G.name
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            assert str(data["case"]) == "delaurier1972" and int(data["elements"]) == 6
    else:
        data = loadmat(path)
        assert [str(v[0]) for v in data["inputs"].ravel()] == G.input_labels
        assert data["A"].shape == G.A.shape


def test_export_rejects_other_formats(model, tmp_path):
    G = lumped_ss(model, "lateral", elements=3)
    with pytest.raises(CaseError, match=r"\.mat"):
        save_statespace(G, tmp_path / "model.csv")  # (.json is written now)
    with pytest.raises(CaseError, match="text or a number"):
        save_statespace(G, tmp_path / "model.npz", note=[1, 2])
