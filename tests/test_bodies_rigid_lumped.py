"""Rigid bodies along the cable in the nonlinear lumped-mass model and the lumped models.

References: the exact Lagrangian of two rigid bodies on massless strings in calm vacuum (sympy,
tests/systems.py); the certified exact roots of the tandem aerostat (coupled theory in the
plane, the paper's laterally) and its exact statics; the model's own energy, written apart
from its equations of motion.
"""

import numpy as np
import pytest

import tethercs as tc
from convergence import assert_extrapolates_to, nearest, slowest_oscillatory
from systems import double_pendulum_lagrangian, double_pendulum_system
from tethercs.signals import NONLINEAR_INPUTS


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
    ((lower, top), _, _), sys = pendulum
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
    (_, frequencies, _), sys = pendulum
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
    # attachment 0.045 m off with 16 links, 0.011 m with 32; extrapolated from 16 and 32,
    # within 1e-4 m of 600 m and the pitch within 1e-7 rad (the Euler angles are zero at the
    # exact trim)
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
    coarse, fine = (models[n].eigenvalues(plane) for n in (32, 64))
    assert_extrapolates_to(coarse, fine, slowest_oscillatory(rs), fine_bar=1e-2)


def _three_bodies():
    """The tandem with a drag pod below the hull and a second hull above it, its attachments
    apart (its pitch moves the cable above along itself)."""
    import dataclasses

    sys = tandem()
    hull = sys.cable.bodies[0]
    second = dataclasses.replace(hull, name="second", position=900.0,
                                 lower_attachment=tc.Point(0.3, 2.0),
                                 upper_attachment=tc.Point(-0.2, -1.5))
    pod = tc.PointBody(name="pod", position=300.0, mass=20.0, volume=5.0, drag_area=0.5)
    return sys.replace("cable.bodies", (pod, hull, second))


@pytest.mark.parametrize("which", ["tandem", "three bodies"])
def test_the_compiled_equations_are_the_numpy_ones(tandem_models, which):
    # off equilibrium, with gust, anchor, force and control inputs: equal to round-off
    model = tandem_models[1][16] if which == "tandem" else tc.NonlinearModel(_three_bodies(), 8)
    assert model.equilibrium().residual < 1e-6  # the statics converge (round-off floor)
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
    assert model.state_names[model.body_states("lower")[7]] == "lower_theta"
    with pytest.raises(tc.CaseError, match="name.*'hull'.*lower"):
        model.body_states("hull")
    t = np.linspace(0.0, 2.0, 5)
    res = model.simulate(t, model.swinging_state(forward=0.2, sideways=0.1))
    assert np.all(np.isfinite(res.states)) and res.states.shape == (model.nstates, 5)


# ------------------------------------------------------------ the paper's lumped model

def test_papers_lumped_double_pendulum_laterally(pendulum):
    # massless straight strings: the string of masses is exact (round-off), with no free node
    # (two elements) and with one on each string (four)
    (_, frequencies, _), sys = pendulum
    squares = frequencies["lateral"]
    exact = np.sqrt(squares[squares > 1e-9])
    for n in (2, 4):
        G = tc.lumped_ss(sys, "lateral", n, in_plane="delaurier")
        ev = np.linalg.eigvals(G.A)
        slow = np.sort(ev.imag[(ev.imag > 1e-3) & (np.abs(ev) < 3 * exact.max())])
        np.testing.assert_allclose(slow, exact, rtol=1e-10)
    assert G.state_labels[:4] == ["y_1", "lower_y_cm", "lower_phi", "lower_psi"]


def test_papers_lumped_converges_to_the_exact_roots_laterally():
    # the tandem aerostat's lateral plane (the paper's theory takes the rigid hull laterally):
    # extrapolated in N^2 from 40 and 80 elements, measured 2e-9..8e-8 (bound 2e-5)
    sys = tc.load_case("tandem_aerostat")
    rs = tc.roots(sys, "lateral")
    exact = rs.roots[rs.roots.imag > 1e-6]
    exact = exact[np.argsort(np.abs(exact))][:4]
    coarse, fine = (nearest(np.linalg.eigvals(tc.lumped_ss(sys, "lateral", n).A), exact)
                    for n in (40, 80))
    assert np.all(np.abs(fine / exact - 1.0) > 1e-6)  # a real discretisation error
    np.testing.assert_array_less(np.abs((4.0 * fine - coarse) / 3.0 / exact - 1.0), 2e-7)


def test_papers_lumped_response_through_a_rigid_body_meets_the_exact_one():
    # the top body's lateral response through the lower hull in wind (the exact response's
    # junction, tethercs.junction_response): 160 elements 4e-5 off; 40, 80, 160 extrapolated
    # twice (h^2, h^4) 4.5e-9
    sys = tc.load_case("tandem_aerostat")
    omega = np.array([0.01, 0.05, 0.2, 0.6])
    signals = dict(inputs=["F_y", "M_z"], outputs=["y_A", "psi", "phi"])
    exact = tc.transfer(sys, "lateral", **signals)(1j * omega)
    lumped = [tc.lumped_ss(sys, "lateral", n, **signals)(1j * omega) for n in (40, 80, 160)]
    once = [(4.0 * b - a) / 3.0 for a, b in zip(lumped[:-1], lumped[1:])]
    twice = (16.0 * once[1] - once[0]) / 15.0
    assert np.max(np.abs(lumped[-1] / exact - 1.0)) > 1e-5
    assert np.max(np.abs(twice / exact - 1.0)) < 5e-8


def test_papers_lumped_refuses_a_rigid_body_in_the_plane():
    with pytest.raises(tc.CaseError, match="analysis.in_plane.*'coupled'.*'lower'"):
        tc.lumped_ss(tandem(), "longitudinal", 10, in_plane="delaurier")


# ------------------------------------------------------------ the bodies' own signals

OMEGA = np.array([0.5, 1.7, 5.0])  # between the pendulum's frequencies
# signal -> (body: 0 the lower one, 1 the top one; force/centre or moment/rotation; axis in F)
_PENDULUM_SIGNALS = {
    "lower_F_x": (0, 0, 0), "lower_F_y": (0, 0, 1), "lower_F_z": (0, 0, 2),
    "lower_M_y": (0, 1, 1), "lower_M_x": (0, 1, 0), "lower_M_z": (0, 1, 2),
    "F_x": (1, 0, 0), "F_y": (1, 0, 1),
    "lower_x_cm": (0, 0, 0), "lower_y_cm": (0, 0, 1), "lower_z_cm": (0, 0, 2),
    "lower_phi": (0, 1, 0), "lower_theta": (0, 1, 1), "lower_psi": (0, 1, 2),
    "x_cm": (1, 0, 0), "y_cm": (1, 0, 1), "theta": (1, 1, 1), "psi": (1, 1, 2)}


def _lagrangian_response(plane, inputs, outputs):
    """C (K - omega^2 M)^-1 B of the Lagrangian, in the plane's coordinates: a force (moment)
    in F on a body is the generalised force J^T f (E^T m), with J its mass centre's
    displacement and E its small rotation in F per change of the coordinates."""
    import math

    from systems import PENDULUM_PLANES

    pitches, _, (M, K, maps) = double_pendulum_lagrangian()
    keep = PENDULUM_PLANES[plane]
    flip = np.diag([-1.0, 1.0, -1.0])  # world (X, Y, Z up) to F

    def in_f(body):
        c, s = math.cos(pitches[body]), math.sin(pitches[body])
        turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # body axes to F
        centre, rotation = maps[("lower", "top")[body]]
        return flip @ centre, turn @ rotation

    def row(name):
        body, kind, axis = _PENDULUM_SIGNALS[name]
        return in_f(body)[kind][axis, keep]

    B = np.array([row(n) for n in inputs]).T
    C = np.array([row(n) for n in outputs])
    Mp, Kp = M[np.ix_(keep, keep)], K[np.ix_(keep, keep)]
    return np.array([C @ np.linalg.solve(Kp - w**2 * Mp, B) for w in OMEGA]).transpose(1, 2, 0)


LATERAL = (["lower_F_y", "lower_M_z", "lower_M_x", "F_y"],
           ["lower_y_cm", "lower_psi", "lower_phi", "y_cm", "psi"])
IN_PLANE = (["lower_F_x", "lower_F_z", "lower_M_y", "F_x"],
            ["lower_x_cm", "lower_z_cm", "lower_theta", "x_cm", "theta"])


def _relative(H, exact):
    scale = np.max(np.abs(exact), axis=(0, 1))  # per frequency
    return np.max(np.abs(H - exact) / scale)


def test_rigid_body_signals_meet_the_lagrangian_laterally(pendulum):
    # the paper's string of masses is exact on massless strings (measured 3e-14)
    _, sys = pendulum
    G = tc.lumped_ss(sys, "lateral", 2, inputs=LATERAL[0], outputs=LATERAL[1],
                     in_plane="delaurier")
    assert G.input_labels == LATERAL[0] and G.output_labels == LATERAL[1]
    assert _relative(G(1j * OMEGA), _lagrangian_response("lateral", *LATERAL)) < 1e-9


def _linearised_response(sys, stretch, inputs, outputs):
    """The nonlinear model's in-plane response with the bodies' own signals (the maps of
    the coupled lumped model) at a given stretch of its links."""
    from tethercs.signals import NONLINEAR_OUTPUTS
    from tethercs.theories.coupled import _body_signal_maps

    model = tc.NonlinearModel(sys, 2, stretch=stretch)
    A, B, C, _ = model.jacobians()
    body_in, body_out = (dict(m) for m in _body_signal_maps(model))
    B = np.array([body_in[n] if n in body_in else B[:, NONLINEAR_INPUTS.index(n)]
                  for n in inputs]).T
    C = np.array([body_out[n] if n in body_out else C[NONLINEAR_OUTPUTS.index(n)]
                  for n in outputs])
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * w * eye - A, B) for w in OMEGA]).transpose(1, 2, 0)


def test_rigid_body_signals_meet_the_lagrangian_in_the_plane(pendulum):
    # the coupled lumped model (the nonlinear model linearised): its links' stretch (1e-6)
    # leaves 9.9e-6, first order in the stretch; from 1e-6 and 1e-7, extrapolated, 9e-9
    _, sys = pendulum
    exact = _lagrangian_response("longitudinal", *IN_PLANE)
    G = tc.lumped_ss(sys, "longitudinal", 2, inputs=IN_PLANE[0], outputs=IN_PLANE[1],
                     in_plane="coupled")
    assert G.input_labels == IN_PLANE[0] and G.output_labels == IN_PLANE[1]
    assert 1e-6 < _relative(G(1j * OMEGA), exact) < 2e-5
    coarse, fine = (_linearised_response(sys, s, *IN_PLANE) for s in (1e-6, 1e-7))
    assert _relative((10.0 * fine - coarse) / 9.0, exact) < 3e-8


def _vertical_payload(position=3.0, length=7.0):
    """A point body on a vertical massless string in calm vacuum below a top body held at
    its mass centre (its pitch apart from its translation)."""
    payload = tc.PointBody(name="payload", position=position, mass=2.0, buoyancy=30.0)
    body = tc.Body(mass=3.0, buoyancy=80.0, inertia=tc.Inertia(2.0, 3.5, 3.1),
                   attachment=tc.Point(0.0, 0.0), center_of_buoyancy=tc.Point(0.0, -1.0))
    cable = tc.Cable(length=length, diameter=1e-3, mass_per_length=1e-14, bodies=(payload,))
    return tc.TetheredSystem(cable=cable, body=body, environment=tc.Environment(
        fluid="constant", density=0.0, gravity=10.0))


@pytest.mark.parametrize("plane, in_plane, force, shift, rtol", [
    ("lateral", "delaurier", "F_y", "y_cm", 1e-10),
    ("longitudinal", "delaurier", "F_x", "x_cm", 1e-10),
    ("longitudinal", "coupled", "F_x", "x_cm", 1e-5)])
def test_point_body_signals_meet_the_two_masses(plane, in_plane, force, shift, rtol):
    # two masses on a vertical string across the body's motion: tensions T1 below, T2 above,
    # stiffness [[T1/s + T2/l, -T2/l], [-T2/l, T2/l]]; the closed form of both models
    sys = _vertical_payload()
    t2 = 80.0 - 3.0 * 10.0
    t1 = t2 + 30.0 - 2.0 * 10.0
    K = np.array([[t1 / 3.0 + t2 / 4.0, -t2 / 4.0], [-t2 / 4.0, t2 / 4.0]])
    M = np.diag([2.0, 3.0])
    exact = np.array([np.linalg.inv(K - w**2 * M) for w in OMEGA]).transpose(1, 2, 0)
    names = ([f"payload_{force}", force], [f"payload_{shift}", shift])
    G = tc.lumped_ss(sys, plane, 2, inputs=names[0], outputs=names[1], in_plane=in_plane)
    H = G(1j * OMEGA)
    np.testing.assert_allclose(H, exact, rtol=rtol, atol=rtol * np.abs(exact).max())
    if plane == "longitudinal":  # the normal of a vertical cable is x: zeta is x_cm
        Z = tc.lumped_ss(sys, plane, 2, inputs=[f"payload_{force}"],
                         outputs=["payload_zeta"], in_plane=in_plane)(1j * OMEGA)
        np.testing.assert_allclose(Z, exact[0, 0], rtol=rtol)


def test_static_state_takes_a_rigid_bodys_coordinates():
    # the cable at rest in its static shape under displaced body coordinates (the rigid
    # hull's among them): no cable node accelerates
    from tethercs.lumped import static_state

    G = tc.lumped_ss(tc.load_case("tandem_aerostat"), "lateral", 12)
    x = static_state(G, lower_psi=0.01, y_A=0.5)
    names = G.state_labels
    size = len(names) // 2
    assert x[names.index("lower_psi")] == 0.01 and x[names.index("y_A")] == 0.5
    nodes = [k for k, n in enumerate(names[:size]) if n.startswith("y_") and n[2:].isdigit()]
    assert len(nodes) == 10 and np.any(x[nodes] != 0.0)
    rate = np.asarray(G.A) @ x
    np.testing.assert_allclose(rate[size + np.array(nodes)], 0.0,
                               atol=1e-12 * np.abs(rate).max())
    with pytest.raises(tc.CaseError, match="lower_phi"):
        static_state(G, y_5=1.0)
