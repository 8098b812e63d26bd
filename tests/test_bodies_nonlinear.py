"""The nonlinear lumped-mass model with point bodies along the cable: each body a node of the
chain with its own mass, added mass, buoyancy and drag.

Its linearisation is the coupled theory's lumped model with bodies: on a windy 300 m cable
with a drag body halfway (a kink), the roots of 32 and 64 links, extrapolated as N^-2, meet
the certified exact roots of the coupled theory (validated against closed forms) to 4e-6 in
the plane and 1e-6 laterally (bound 2e-5).
"""

import numpy as np
import pytest

import tethercs as tc
from convergence import assert_extrapolates_to, nearest, slowest_oscillatory
from tethercs.junctions import link_lengths
from tethercs.signals import NONLINEAR_INPUTS


def windy_payload(**kw):
    s = tc.load_case("windy300").replace("environment.wind_speed", 5.5)
    body = tc.PointBody(name="drogue", position=kw.pop("position", 150.0), mass=5.0,
                        drag_area=3.0, added_mass=2.0, **(kw or {"buoyancy": 10.0}))
    return s.replace("cable.bodies", (body,))


@pytest.fixture(scope="module")
def linearised():
    sys = windy_payload()
    return sys, {n: tc.NonlinearModel(sys, n) for n in (32, 64)}


@pytest.mark.parametrize("plane", tc.PLANES)
def test_linearisation_converges_to_the_coupled_theory(linearised, plane):
    sys, models = linearised
    rs = tc.roots(sys, plane, in_plane="coupled")
    coarse, fine = (models[n].eigenvalues(plane) for n in (32, 64))
    # second order: 1e-3 at 64 links
    assert_extrapolates_to(coarse, fine, slowest_oscillatory(rs), fine_bar=2e-3)


def test_lumped_ss_coupled_with_a_body(linearised):
    sys, models = linearised
    G = tc.lumped_ss(sys, "longitudinal", 32, in_plane="coupled")
    ev = np.linalg.eigvals(G.A)
    ref = models[32].eigenvalues("longitudinal")
    slow = ref[(np.abs(ref) < 3.0) & (ref.imag > 1e-6)]
    assert np.allclose(nearest(ev, slow), slow, rtol=1e-7)  # stiff links: round-off


def test_a_node_sits_on_each_body():
    cable = windy_payload(position=101.0).cable
    h, nodes = link_lengths(cable, 10)
    assert h.size == 10 and abs(h.sum() - cable.length) < 1e-9
    assert abs(np.cumsum(h)[nodes[0]] - 101.0) < 1e-9
    with pytest.raises(tc.CaseError, match="elements"):
        link_lengths(tc.TetheredSystem.replace(windy_payload(), "cable.bodies", (
            tc.PointBody(name="a", position=100.0), tc.PointBody(name="b", position=200.0))
        ).cable, 2)


def test_the_body_node_sits_where_the_exact_statics_put_the_body():
    # the lumped statics (a buoyancy by volume here) converge to the exact ones at the body,
    # kink included, at second order: 5e-3 m with 8 links, 1.2e-3 m with 16
    sys = windy_payload(volume=8.0)
    state = sys.equilibrium().bodies[0]
    exact = np.array([-state.x, -state.z])  # cable frame (X downwind, Z up) to F
    errors = []
    for n in (8, 16):
        model = tc.NonlinearModel(sys, n)
        j = model.body_nodes[0]
        assert abs(np.cumsum(model.link_lengths)[j] - 150.0) < 1e-9
        node = model.equilibrium().nodes[j + 1]
        errors.append(np.hypot(*(node[[0, 2]] - exact)))
    assert errors[1] < 2e-3 and 3.0 < errors[0] / errors[1] < 5.0, errors


def test_a_time_simulation_with_a_body_runs():
    model = tc.NonlinearModel(windy_payload(position=101.0), 8)  # links of two lengths
    model.check_state(model.equilibrium().state)  # each link's strain against its own length
    t = np.linspace(0.0, 2.0, 5)
    res = model.simulate(t, model.swinging_state(forward=0.2))
    assert np.all(np.isfinite(res.states)) and res.states.shape == (model.nstates, 5)


def test_the_energy_holds_the_bodys_potential():
    # calm air, no link damping: the body node's force is minus the gradient of the energy
    # (its weight, its buoyancy rho V g and the links' strain); measured to 1e-5 (the cable's
    # added mass, left out of the mass below)
    sys = windy_payload(volume=8.0).replace("environment.wind_speed", 0.0)
    model = tc.NonlinearModel(sys, 8, axial_damping=0.0)
    x = model.equilibrium().state.copy()
    n = model.free_nodes
    x[:6 * n].reshape(n, 6)[:, :3] += 1e-4 * np.random.default_rng(1).standard_normal((n, 3))
    j = model.body_nodes[0]
    acc = model.derivative(x, np.zeros(len(NONLINEAR_INPUTS)))[6 * j + 3:6 * j + 6]
    h = model.link_lengths
    mass = 0.5 * (h[j] + h[j + 1]) * sys.cable.mass_per_length + 5.0 + 2.0
    grad = np.zeros(3)
    for c in range(3):
        dx = np.zeros_like(x)
        dx[6 * j + c] = 1e-6
        grad[c] = (model.energy(x + dx) - model.energy(x - dx)) / 2e-6
    np.testing.assert_allclose(mass * acc, -grad, rtol=1e-4, atol=1e-3)


@pytest.mark.parametrize("buoyancy", [{"buoyancy": 10.0}, {"volume": 8.0}])
def test_the_compiled_equations_are_the_numpy_ones_with_a_body(buoyancy):
    # the CasADi twin (what linearize differentiates and simulate integrates), off
    # equilibrium and with gust and anchor inputs: equal to round-off
    model = tc.NonlinearModel(windy_payload(**buoyancy), 8)
    rng = np.random.default_rng(0)
    x = model.equilibrium().state + 1e-3 * rng.standard_normal(model.nstates)
    u = 0.1 * rng.standard_normal(len(NONLINEAR_INPUTS))
    fast, slow = np.asarray(model.compiled(x, u)).ravel(), model.derivative(x, u)
    assert np.max(np.abs(fast - slow)) < 1e-13 * np.max(np.abs(slow))
