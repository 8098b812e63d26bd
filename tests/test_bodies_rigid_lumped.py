"""Rigid bodies along the cable in the nonlinear lumped-mass model and the lumped models.

References: the exact Lagrangian of two rigid bodies on massless strings in calm vacuum (sympy,
tests/systems.py); the certified exact roots of the tandem aerostat (coupled theory in the
plane, the paper's laterally) and its exact statics; the model's own energy, written apart
from its equations of motion.
"""

import numpy as np
import pytest

import tethercs as tc
from systems import double_pendulum_lagrangian, double_pendulum_system
from tethercs.signals import NONLINEAR_INPUTS


def _nearest(values, targets):
    return np.array([values[np.argmin(np.abs(values - t))] for t in targets])


def tandem():
    # consistent stratification: the nonlinear model's density and wind vary with height, so
    # its linearisation has the loads' height gradients; the case's homogeneous stream
    # (the paper's assumption 2) drops them and moves the dominant root by 3 %
    return tc.load_case("tandem_aerostat").replace("analysis.stratification", "consistent")


# ------------------------------------------------------------ the double pendulum

@pytest.fixture(scope="module")
def pendulum():
    pytest.importorskip("sympy")
    return double_pendulum_lagrangian(), double_pendulum_system()


def _pendulum_model(sys, stretch):
    # two links and no free node: anchor - string - lower body - string - top body; no link
    # damping (the Lagrangian is conservative)
    return tc.NonlinearModel(sys, 2, stretch=stretch, axial_damping=0.0)


def test_double_pendulum_trim(pendulum):
    # straight massless strings: the lumped statics are exact (round-off)
    ((lower, top), _), sys = pendulum
    model = _pendulum_model(sys, 1e-6)
    state = model.equilibrium().state
    o = model._body_offsets
    assert state[o[0] + 7] + model.rigid[0].trim_alpha == pytest.approx(lower, abs=1e-12)
    assert state[o[1] + 7] + model.top.trim_alpha == pytest.approx(top, abs=1e-12)
    assert model.state_names[o[0]:o[0] + 3] == ("lower_cm_x", "lower_cm_y", "lower_cm_z")


@pytest.mark.parametrize("plane", tc.PLANES)
def test_double_pendulum_frequencies(pendulum, plane):
    # the links' elasticity lowers each frequency in proportion to their stretch: up to 1.9e-6 at a
    # stretch of 1e-6; extrapolated linearly from 1e-6 and 1e-7 to inextensible links
    (_, frequencies), sys = pendulum
    squares = frequencies[plane]
    exact = np.sqrt(squares[squares > 1e-9])
    found = []
    for stretch in (1e-6, 1e-7):
        ev = _pendulum_model(sys, stretch).eigenvalues(plane)
        slow = ev[(ev.imag > 1e-3) & (np.abs(ev) < 3 * exact.max())]
        assert slow.size == exact.size
        np.testing.assert_allclose(slow.real, 0.0, atol=1e-7)  # conservative (round-off)
        found.append(np.sort(slow.imag))
    extrapolated = (10.0 * found[1] - found[0]) / 9.0
    np.testing.assert_allclose(found[0], exact, rtol=3e-6)
    np.testing.assert_allclose(extrapolated, exact, rtol=1e-8)


# ------------------------------------------------------------ the tandem aerostat

@pytest.fixture(scope="module")
def tandem_models():
    # links stiffer than the default (a stretch of 1e-7, not 1e-6): the links' elasticity
    # moves the lower hull's modes by 3e-5 at 1e-6, first order in the stretch
    sys = tandem()
    return sys, {n: tc.NonlinearModel(sys, n, stretch=1e-7) for n in (16, 32, 64)}


def test_trim_is_the_statics_trim(tandem_models):
    # the lumped statics converge to the exact ones at second order: the lower hull's
    # attachment 0.045 m off with 16 links, 0.011 m with 32; extrapolated from 16 and 32, within 1e-4 m of
    # 600 m and the pitch within 1e-7 rad (the Euler angles are zero at the exact trim)
    sys, models = tandem_models
    exact = sys.equilibrium().bodies[0]
    points, pitch = [], []
    for n in (16, 32):
        model = models[n]
        lower, upper = model._rigid_rows[0]
        nodes = model.equilibrium().nodes
        points.append(np.concatenate([-nodes[lower, [0, 2]], -nodes[upper, [0, 2]]]))
        pitch.append(model.equilibrium().state[model._body_offsets[0] + 7])
        model.check_state(model.equilibrium().state)
    target = [exact.x, exact.z, exact.x_upper, exact.z_upper]
    assert np.max(np.abs(points[0] - target)) > 1e-2  # a real second-order error
    np.testing.assert_allclose((4 * points[1] - points[0]) / 3, target, atol=1e-4)
    assert abs((4 * pitch[1] - pitch[0]) / 3) < 1e-7


@pytest.mark.parametrize("plane", tc.PLANES)
def test_linearisation_converges_to_the_exact_roots(tandem_models, plane):
    # extrapolated in N^2 from 32 and 64 links: within the 2e-5 of the certified
    # roots (measured: 1.2e-6, 6.0e-7, 3.6e-6 in the plane; 7.8e-8, 8.5e-8, 1.7e-6 laterally)
    sys, models = tandem_models
    rs = tc.roots(sys, plane, in_plane="coupled")
    assert rs.certified
    exact = rs.roots[rs.roots.imag > 1e-6]
    exact = exact[np.argsort(np.abs(exact))][:3]
    coarse, fine = (_nearest(models[n].eigenvalues(plane), exact) for n in (32, 64))
    assert np.all(np.abs(fine / exact - 1.0) < 1e-2)
    np.testing.assert_array_less(np.abs((4.0 * fine - coarse) / 3.0 / exact - 1.0), 2e-5)


def test_the_compiled_equations_are_the_numpy_ones(tandem_models):
    # off equilibrium, with gust, anchor, force and control inputs: equal to round-off
    model = tandem_models[1][16]
    rng = np.random.default_rng(0)
    x = model.equilibrium().state + 1e-3 * rng.standard_normal(model.nstates)
    u = 0.1 * rng.standard_normal(len(NONLINEAR_INPUTS))
    fast, slow = np.asarray(model.compiled(x, u)).ravel(), model.derivative(x, u)
    assert np.max(np.abs(fast - slow)) < 1e-13 * np.max(np.abs(slow))


def test_energy_is_conserved_in_vacuum(pendulum):
    # calm vacuum, no link damping: the equations of motion conserve the model's energy
    # (kinetic, gravity, buoyancy, strain), written apart from them, far from equilibrium
    # (large rotations and rates: the centripetal and gyroscopic terms, the half links riding
    # on both bodies); dE/dt by central differences of E, relative to its terms' size
    _, sys = pendulum
    model = tc.NonlinearModel(sys.replace("cable.mass_per_length", 0.3), 4, stretch=1e-3,
                              axial_damping=0.0)
    rng = np.random.default_rng(3)
    x = model.equilibrium().state.copy()
    x += 0.02 * rng.standard_normal(x.size)
    for o in model._body_offsets:
        x[o + 6:o + 9] += 0.4 * rng.standard_normal(3)  # tens of degrees
        x[o + 9:o + 12] = rng.standard_normal(3)  # rad/s
    rate = model.derivative(x, np.zeros(len(NONLINEAR_INPUTS)))
    step = 1e-6
    grad = np.array([(model.energy(x + step * e) - model.energy(x - step * e)) / (2 * step)
                     for e in np.eye(x.size)])
    assert abs(grad @ rate) < 1e-6 * np.sum(np.abs(grad * rate))


def test_a_time_simulation_with_a_rigid_body_runs(tandem_models):
    model = tandem_models[1][16]
    t = np.linspace(0.0, 2.0, 5)
    res = model.simulate(t, model.swinging_state(forward=0.2, sideways=0.1))
    assert np.all(np.isfinite(res.states)) and res.states.shape == (model.nstates, 5)
