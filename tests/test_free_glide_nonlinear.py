"""The nonlinear and lumped models of a free system on a glide path (lower_end.kind = "free").

References: the exact glide statics (tethercs.free_glide: the line integrated as an ODE,
Newton on the speed and path angle), which the lumped steady state must approach as N^-2;
two bodies on a rigid massless string written here in generalised coordinates (the top
body's mass centre, its pitch, the string's angle: virtual work of the loads, its own
statics by scipy's fsolve, linearised by central differences), for the massless-line limit;
central differences of the model's own equations for its complex-step Jacobian; the vertical
path's model, which the glide model must meet as the lift vanishes.
"""

import functools
import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import tethercs as tc
from cli_helpers import one_line_error, run
from convergence import assert_extrapolates_to, nearest
from systems import curves, glider, heavy_glide
from tethercs.free_glide_linear import glide_linearize
from tethercs.free_nonlinear import FreeFlightModel
from tethercs.free_statics import free_equilibrium

G = 9.80665


# -- the heavy line: statics and roots at N = 10, 20, 40 --------------------------------------

@pytest.fixture(scope="module")
def heavy():
    """The 150 m heavy line in the ISA (it turns 16 deg) between a lifting top body and a
    rigid lifting capsule, at 10, 20 and 40 links (strain 1e-7)."""
    sys = heavy_glide()
    return sys, {n: FreeFlightModel(sys, n, stretch=1e-7) for n in (10, 20, 40)}


def _lumped_statics(model):
    """Speed, path angle, both pitches, the tensions at s = 0, L/2, L (the links'
    tensions carried to those points at second order) and the top attachment (x, z)."""
    x, n, m = model.steady_state(), model.n, model.nodes
    pull = model.link_pulls(x)
    top = model.top_body.point(x[2 * m:2 * m + 3], model.top_body.r_attach)[0]
    return np.array([model.speed, model.path_angle, x[2 * m + 2], x[2 * m + 5],
                     1.5 * pull[0] - 0.5 * pull[1], 0.5 * (pull[n // 2 - 1] + pull[n // 2]),
                     1.5 * pull[-1] - 0.5 * pull[-2], top[0], top[1]])


def test_the_lumped_steady_glide_converges_to_the_exact_statics_as_n_squared(heavy):
    """V, gamma, both trims, the tensions at the ends and the middle, the top attachment's
    position: errors fall by 4 per doubling (3.9-4.1 measured), and 20/40 links
    extrapolated meet the exact statics to 1e-6 (relative; angles in rad; measured 1.2e-7
    for the end tensions, 5e-10 and below for the rest)."""
    sys, models = heavy
    eq = sys.equilibrium()
    L = sys.cable.length
    _, _, x_top, z_top = eq.profile.cable_state(L)
    exact = np.array([eq.stream_speed, eq.path_angle, eq.bodies[0].trim_pitch,
                      eq.bodies[1].trim_pitch, eq.tension_at(0.0), eq.tension_at(0.5 * L),
                      eq.tension_at(L), x_top, z_top])
    scale = np.maximum(np.abs(exact), 1.0)
    err = {n: (_lumped_statics(models[n]) - exact) / scale for n in models}
    ratio = err[20] / err[40]
    assert np.all((ratio[[0, 1, 2, 3, 5, 7, 8]] > 3.8) & (ratio[[0, 1, 2, 3, 5, 7, 8]] < 4.2))
    assert np.max(np.abs((4 * err[40] - err[20]) / 3)) < 1e-6
    assert eq.is_glide and models[40].kind == "glide"


def test_it_rests_exactly_in_its_steady_glide(heavy):
    """Every acceleration's force below 1e-7 of the system's weights (the round-off of the
    stiff links' tension: EA is 3.6e10 N), every link h long to 1e-12."""
    _, models = heavy
    for model in models.values():
        x = model.steady_state()
        force = model.derivative(x, np.zeros(model.input_size))[model.coordinates:] \
            * model.coordinate_masses
        assert np.abs(force).max() < 1e-7 * model.force_scale
        assert np.allclose(model.link_lengths(x), model.h, rtol=1e-12, atol=0)
        assert not np.any(x[model.coordinates:])


def _translations(model):
    tx, tz = (np.zeros(model.state_size) for _ in range(2))
    m = model.nodes
    tx[:m], tz[m:2 * m] = 1.0, 1.0
    for k in range(2 * m, model.coordinates, 3):
        tx[k], tz[k + 1] = 1.0, 1.0
    return tx, tz


def test_the_heavy_line_roots_converge_in_n_and_the_two_translations_are_zero(heavy):
    """Every root below 5 rad/s (two drag-damped real roots and four pairs: the phugoid,
    the pendulum, the bodies' rocking) moves by 4 times less per doubling of
    the links, in size and direction: (r10 - r20) / (r20 - r40) within 0.2 of 4 in the
    complex plane (3.94-4.00 measured; 20/40 extrapolated moves the slowest by 1e-7).
    The plane's two rigid-body roots: the uniform translations along x and z are null
    vectors of the state matrix to round-off (1e-13 of its size), and the two roots nearest
    zero are below 1e-6 1/s, against 0.16 1/s for the slowest motion."""
    _, models = heavy
    eigs = {}
    for n, model in models.items():
        values = model.eigenvalues()
        assert np.all(np.abs(values[:2]) < 1e-6) and np.all(np.abs(values[2:]) > 0.1)
        J = model.jacobian()
        for t in _translations(model):
            assert np.abs(J @ t).max() < 1e-13 * np.abs(J).max()
        eigs[n] = values[2:]
    wanted = eigs[40][(eigs[40].imag >= 0) & (np.abs(eigs[40]) < 5.0)]
    assert len(wanted) == 6
    r10, r20, r40 = (nearest(e, wanted) for e in eigs.values())
    assert np.all(np.abs((r10 - r20) / (r20 - r40) - 4.0) < 0.2)
    assert all(np.all(v[1:].real < 0) for v in eigs.values())


# -- the massless line: two bodies on a rigid string ------------------------------------------

def _light_line_glider(diameter=1e-4):
    """A lifting top body (offset attachment and centre of buoyancy) and a point body on a
    40 m line of neutral buoyancy without drag: 7.5e-7 kg of line against 130 kg."""
    d = diameter
    return glider(diameter=d, mass_per_length=1.2 * math.pi * d * d / 4, normal=0.0,
                  friction=0.0, attachment=(0.4, 0.6), centre=(0.1, -0.5))


class TwoBodiesOnAString:
    """``q = (X, Z, theta, beta)``: the top body's mass centre and pitch, the string's angle
    above the forward horizontal (from the point body to the attachment). Loads by virtual
    work: the top body's curves at its mass centre (the angle of attack of its velocity
    through the fluid), its buoyancy at the centre of buoyancy, the weights, the point
    body's drag ``rho A |V| V / 2``."""

    m1, m2, inertia, rho, area, chord, drag_area = 50.0, 80.0, 30.0, 1.2, 2.0, 2.0, 1.5
    buoyancy, length = 300.0, 40.0
    r_attach, r_buoy = np.array([0.4, 0.6]), np.array([0.1, -0.5])

    @staticmethod
    def _turn(theta, r):
        c, s = math.cos(theta), math.sin(theta)  # body (x forward, z down) to (x, Z up)
        return np.array([r[0] * c + r[1] * s, r[0] * s - r[1] * c]), \
            np.array([-r[0] * s + r[1] * c, r[0] * c + r[1] * s])

    def jacobians(self, q):
        """d(point)/dq of the mass centre, the centre of buoyancy and the point body."""
        _, _, theta, beta = q
        centre = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
        buoy, point = centre.copy(), centre.copy()
        buoy[:, 2] = self._turn(theta, self.r_buoy)[1]
        point[:, 2] = self._turn(theta, self.r_attach)[1]
        point[:, 3] = self.length * np.array([math.sin(beta), -math.cos(beta)])
        return centre, buoy, point

    def forces(self, q, v, speed, gamma):
        stream = -speed * np.array([math.cos(gamma), math.sin(gamma)])
        JC, JB, JP = self.jacobians(q)
        through = JC @ v - stream
        alpha = q[2] - math.atan2(through[1], through[0])
        qs = 0.5 * self.rho * (through @ through) * self.area
        e = through / np.linalg.norm(through)
        cl, cd, cm = 0.5 + 2.0 * alpha, 0.2 + alpha**2, 0.02 - 0.4 * alpha
        at_centre = qs * (cl * np.array([-e[1], e[0]]) - cd * e) + [0.0, -self.m1 * G]
        rel = stream - JP @ v
        at_point = 0.5 * self.rho * self.drag_area * np.linalg.norm(rel) * rel \
            + [0.0, -self.m2 * G]
        out = JC.T @ at_centre + JB.T @ np.array([0.0, self.buoyancy]) + JP.T @ at_point
        out[2] += qs * self.chord * cm
        return out

    def mass(self, q):
        JC, _, JP = self.jacobians(q)
        M = self.m1 * JC.T @ JC + self.m2 * JP.T @ JP
        M[2, 2] += self.inertia
        return M

    def roots(self, start):
        """The steady glide (theta, beta, V, gamma) from ``start`` and the linearisation's
        eigenvalues."""
        zero = np.zeros(4)
        theta, beta, speed, gamma = fsolve(
            lambda p: self.forces(np.array([0.0, 0.0, p[0], p[1]]), zero, p[2], p[3]), start,
            xtol=1e-14)
        q0, h = np.array([0.0, 0.0, theta, beta]), 1e-6
        K = np.column_stack([(self.forces(q0 + h * e, zero, speed, gamma)
                              - self.forces(q0 - h * e, zero, speed, gamma)) / (2 * h)
                             for e in np.eye(4)])
        C = np.column_stack([(self.forces(q0, h * e, speed, gamma)
                              - self.forces(q0, -h * e, speed, gamma)) / (2 * h)
                             for e in np.eye(4)])
        inverse = np.linalg.inv(self.mass(q0))
        A = np.block([[np.zeros((4, 4)), np.eye(4)], [inverse @ K, inverse @ C]])
        return (theta, beta, speed, gamma), np.linalg.eigvals(A)


def test_the_massless_line_limit_meets_two_bodies_on_a_rigid_string():
    """Statics: the string's reference glide meets the lumped one (2 links) to 1e-9. Roots:
    the lumped model's with the line's stretch extrapolated to zero (1e-6 and 1e-7, linear
    in the stretch) meet the reference's six motions (a drag-damped pair, two real roots,
    the pendulum; the two zero translations aside) to 1e-6 relative (measured 3e-8)."""
    sys = _light_line_glider()
    eq = sys.equilibrium()
    reference = TwoBodiesOnAString()
    (theta, beta, speed, gamma), ref = reference.roots(
        [eq.bodies[0].trim_pitch, eq.profile.angle[0], eq.stream_speed, eq.path_angle])
    ref = ref[np.argsort(np.abs(ref))]
    assert np.all(np.abs(ref[:2]) < 1e-8) and np.all(np.abs(ref[2:]) > 0.1)
    found = {}
    for stretch in (1e-6, 1e-7):
        model = FreeFlightModel(sys, 2, stretch=stretch)
        x = model.steady_state()
        assert model.speed == pytest.approx(speed, rel=1e-9)
        assert model.path_angle == pytest.approx(gamma, abs=1e-9)
        assert x[2 * model.nodes + 2] == pytest.approx(theta, abs=1e-9)
        assert math.atan2(x[model.nodes + 1] - x[model.nodes], x[1] - x[0]) \
            == pytest.approx(beta, abs=1e-9)  # the first link's angle
        found[stretch] = model.eigenvalues()
    coarse, fine = (nearest(v, ref[2:]) for v in found.values())
    np.testing.assert_array_less(np.abs((10 * fine - coarse) / 9 / ref[2:] - 1.0), 1e-6)


def test_the_complex_step_jacobian_against_central_differences():
    """Soft links (strain 1e-3), the parafoil on 3 links: the complex step's A, B, C against
    central differences of the model's equations (steps 1e-7 of each state's scale), to
    1e-6 of each column's size."""
    model = FreeFlightModel(tc.load_case("parafoil_payload"), 3, stretch=1e-3)
    A, B, C, D = model.jacobians()
    x0, u0 = model.steady_state(), np.zeros(model.input_size)
    scales = np.maximum(np.abs(x0), 1.0) * 1e-7
    for j, step in enumerate(scales):
        dx = np.zeros(x0.size)
        dx[j] = step
        da = (model.derivative(x0 + dx, u0) - model.derivative(x0 - dx, u0)) / (2 * step)
        dc = (model.outputs(x0 + dx) - model.outputs(x0 - dx)) / (2 * step)
        assert np.abs(da - A[:, j]).max() <= 1e-6 * np.abs(A[:, j]).max() + 1e-12
        assert np.abs(dc - C[:, j]).max() <= 1e-6 * max(np.abs(C[:, j]).max(), 1.0)
    for j in range(u0.size):
        du = np.zeros(u0.size)
        du[j] = 1.0
        assert np.allclose(model.derivative(x0, du) - model.derivative(x0, u0), B[:, j],
                           rtol=1e-12, atol=1e-12 * np.abs(B).max())
    assert not np.any(D)


# -- the vertical path as the lift vanishes ---------------------------------------------------

def _lifting(lift):
    """A top body with a constant drag coefficient and lift ``lift`` (none: the vertical
    path), its attachment 0.8 m below its mass centre, on the glider's heavy line."""
    return glider(aero=curves(cl=(lift,) if lift else (), cd=(0.6,)), attachment=(0.0, 0.8))


def test_as_the_lift_vanishes_the_glide_model_meets_the_vertical_one():
    """8 links, strain 1e-6: with C_L = 1e-4 and 1e-5 every root of the glide model (the
    axial modes included) lies within 1e-4 and 1e-5 (relative) of the vertical path's
    model's, shrinking in proportion (measured 7.3e-5, 7.3e-6), the path angle within
    7.5 C_L of the vertical and the speed within C_L^2 (relative)."""
    vertical = FreeFlightModel(_lifting(0.0), 8, stretch=1e-6)
    assert vertical.kind == "vertical" and vertical.path_angle == -0.5 * math.pi
    target = vertical.eigenvalues()
    gaps = []
    for lift in (1e-4, 1e-5):
        model = FreeFlightModel(_lifting(lift), 8, stretch=1e-6)
        assert model.kind == "glide"
        assert abs(model.path_angle - vertical.path_angle) < 7.5 * lift
        assert model.speed == pytest.approx(vertical.speed, rel=lift**2)
        values = model.eigenvalues()
        gap = np.max(np.abs(nearest(values, target[2:]) / target[2:] - 1.0))
        assert gap < 10 * lift
        gaps.append(gap)
    assert 8.0 < gaps[0] / gaps[1] < 12.0


def test_the_line_carries_no_added_fluid_along_itself():
    """A float and a sinker on 50 m of heavy line in water, the vertical path: the heave root
    of the lumped model (10 and 20 links) is the axial motion's -c/M, M without the line's
    added mass (100 kg of 700), to 2e-7 (the links' stretch); with the added mass along the
    line too it would be 14 % slower."""
    sys = tc.TetheredSystem(
        cable=tc.Cable(length=50.0, diameter=0.05, mass_per_length=4.0,
                       normal_drag_coefficient=1.2, tangential_drag_coefficient=0.01),
        body=tc.Body(mass=200.0, buoyancy=6000.0, inertia=tc.Inertia(50.0, 60.0, 40.0),
                     attachment=tc.Point(0.0, 0.5), reference_length=2.0, reference_area=2.0,
                     aerodynamics=curves(cd=(0.8,))),
        environment=tc.Environment(fluid="constant", density=1025.0),
        lower_end=tc.LowerEnd(kind="free", altitude=0.0, body=tc.FreePointBody(
            mass=300.0, drag_area=0.5, name="sinker")))
    heave = tc.free_axial_motion(sys).heave_root
    for n in (10, 20):
        values = FreeFlightModel(sys, n, stretch=1e-7).eigenvalues()
        assert nearest(values, [heave])[0] == pytest.approx(heave, rel=2e-7)


# -- the lumped model, the simulation, the refusals -------------------------------------------

def test_lumped_ss_of_a_glide_is_the_nonlinear_models_linearisation():
    import control

    sys = tc.load_case("parafoil_payload")
    G = tc.lumped_ss(sys, "longitudinal", elements=6)
    model = FreeFlightModel(sys, 6, stretch=1e-7)
    A, B, C, _ = model.jacobians()
    assert np.array_equal(np.asarray(G.A), A) and np.array_equal(np.asarray(G.B), B)
    assert G.input_labels == ["F_x", "F_z", "M_y", "payload_F_x", "payload_F_z"]
    assert G.output_labels == ["x_cm", "z_cm", "theta", "x_A", "payload_x_cm",
                               "payload_z_cm", "payload_slope"]
    assert G.nstates == 2 * (2 * 6 + 3) and G.state_labels[-1] == "theta_dot"
    one = tc.lumped_ss(sys, "longitudinal", 6, inputs="payload_F_x", outputs=["theta"])
    assert np.array_equal(np.asarray(one.C), C[[2]])
    assert G.name == "free_longitudinal_glide_lumped6"
    nl = tc.free_nonlinear_system(sys, 6, stretch=1e-7)  # control.linearize: exact too
    assert np.array_equal(np.asarray(control.linearize(nl, nl.x_eq, nl.u_eq).A), A)


def test_a_pulse_on_the_payload_swings_it_and_the_glide_recovers():
    """parafoil_payload on 2 links (strain 1e-3): 2 kN forward on the payload for 0.5 s.
    The first 3 s of the nonlinear flight (payload's slope up to 0.04 rad) follow the
    linearised model's response within 3 % of the swing (the rest is the swing's own
    nonlinearity), and the linear model, stable but for the two translations, brings the
    swing and the pitch back within 2 % of their peaks after 60 s, the system displaced."""
    import control

    nl = tc.free_nonlinear_system(tc.load_case("parafoil_payload"), 2, stretch=1e-3)
    model = nl.model
    t = np.linspace(0.0, 3.0, 31)
    pulse = np.where(t <= 0.5, 2000.0, 0.0)
    response = model.simulate(t, inputs={"payload_F_x": pulse}, rtol=1e-3)
    assert response.output_labels == model.output_names
    linear = model.linearize()
    k = model.input_names.index("payload_F_x")
    lin = control.forced_response(linear[:, k], t, pulse)
    steady = model.outputs(model.steady_state())
    for name in ("payload_slope", "theta"):
        j = model.output_names.index(name)
        swing = response.outputs[j] - steady[j]
        assert 0.02 < np.abs(swing).max() < 0.06
        assert np.abs(swing - lin.outputs[j]).max() < 0.03 * np.abs(swing).max()
    values = model.eigenvalues()
    assert np.all(np.abs(values[:2]) < 1e-8) and np.all(values[2:].real < -0.1)
    long = np.linspace(0.0, 60.0, 601)
    after = control.forced_response(linear[:, k], long, np.where(long <= 0.5, 2000.0, 0.0))
    for name in ("payload_slope", "theta"):
        j = model.output_names.index(name)
        assert np.abs(after.outputs[j][-50:]).max() < 0.02 * np.abs(after.outputs[j]).max()
    assert abs(after.outputs[model.output_names.index("x_cm")][-1]) > 0.1  # displaced


@pytest.mark.parametrize("change, field", [
    (lambda s: s, "plane"),
    (lambda s: s.replace("body.derivatives", tc.Derivatives()), "body.derivatives"),
])
def test_what_is_not_built_is_refused_by_name(change, field):
    sys = change(tc.load_case("parafoil_payload"))
    with pytest.raises(tc.CaseError) as err:
        if field == "plane":
            tc.lumped_ss(sys, "lateral", 4)
        else:
            FreeFlightModel(sys, 4)
    assert err.value.field == field


def test_bad_simulation_options_are_refused_by_name():
    model = FreeFlightModel(tc.load_case("parafoil_payload"), 2, stretch=1e-3)
    for kwargs, field in ((dict(timepts=[0.0]), "timepts"),
                          (dict(timepts=[0.0, 1.0], inputs={"wind": 1.0}), "inputs"),
                          (dict(timepts=[0.0, 1.0], x0=np.zeros(3)), "x0"),
                          (dict(timepts=[0.0, 1.0], rtol=1.0), "rtol")):
        with pytest.raises(tc.CaseError) as err:
            model.simulate(**kwargs)
        assert err.value.field == field


def test_the_command_line_writes_the_glides_lumped_model(capsys, tmp_path):
    path = tmp_path / "glide.npz"
    code, out, _ = run(capsys, "statespace", "parafoil_payload", "--plane", "longitudinal",
                       "--elements", "4", "-o", str(path))
    assert code == 0 and "payload_slope" in out
    with np.load(path, allow_pickle=False) as data:
        assert data["A"].shape == (2 * (2 * 4 + 3),) * 2
    line = one_line_error(*run(capsys, "statespace", "parafoil_payload", "--plane",
                               "lateral", "-o", str(tmp_path / "x.npz"))[::2])
    assert "plane" in line and "glide path" in line


def test_a_dragless_light_riser_meets_the_exact_glide_roots():
    """parafoil_payload with its riser light (0.1 g/m) and without drag: the lumped model's
    roots (20/40 links extrapolated) against the certified exact roots of the glide path
    (the paper's theory) within the issue's 2e-5 (measured 5e-7 to 1e-6). With the riser's
    own mass and drag it turns and they differ by up to 3.5e-3 (the tests at the end)."""
    sys = tc.load_case("parafoil_payload").replace("cable.normal_drag_coefficient", 0.0) \
        .replace("cable.tangential_drag_coefficient", 0.0).replace("cable.mass_per_length", 1e-4)
    rs = tc.roots(sys, "longitudinal", in_plane="delaurier")
    exact = rs.roots[(rs.roots.imag > 0) & (np.abs(rs.roots) < 30.0)]
    assert rs.certified and len(exact) == 3
    coarse, fine = (FreeFlightModel(sys, n, stretch=1e-7).eigenvalues() for n in (20, 40))
    assert_extrapolates_to(coarse, fine, exact, bar=2e-5)


# -- the line's drag on the glide path: both models' load derivatives, and the line's turn -----

def _hand_derivatives(rho, cable, V, psi):
    """Hoerner's loads per length on a straight line at ``psi`` to the path, the fluid at
    ``W = V (-cos psi t + sin psi n)``: ``f_n = rho d K |W_n| W_n / 2``, ``f_t = rho d_t C_a0
    |W_t| W_t / 2``, differentiated by hand in the line's velocity (v_t, v_n: W - v) and its
    turn delta (t -> t + delta n, n -> n - delta t: W_n -> W_n - delta W_t, W_t -> W_t +
    delta W_n, and each load turns with its direction): rows (f_t, f_n), columns (v_t, v_n,
    delta), and the loads."""
    kn = rho * cable.diameter * cable.normal_drag_coefficient
    kt = rho * cable.friction_length * cable.tangential_drag_coefficient
    s, c = math.sin(psi), math.cos(psi)
    f_n, f_t = 0.5 * kn * V**2 * s * abs(s), -0.5 * kt * V**2 * c * abs(c)
    return np.array([[-kt * V * abs(c), 0.0, kt * V**2 * abs(c) * s - f_n],
                     [0.0, -kn * V * abs(s), kn * V**2 * abs(s) * c + f_t]]), f_t, f_n


@pytest.mark.parametrize("psi_deg", [105.6, 20.0, -70.0, 179.0])
def test_a_links_drag_derivatives_are_hoerners_differentiated_by_hand(psi_deg):
    """The lumped model's link loads (per length, differentiated by the complex step) against
    the hand derivatives of Hoerner's loads on a straight line (1e-12: both exact)."""
    model = FreeFlightModel(tc.load_case("parafoil_payload"), 4)
    V, psi = 24.5, math.radians(psi_deg)
    t0, n0 = np.array([1.0, 0.0]), np.array([0.0, 1.0])

    def per_length(x):  # x = (v_t, v_n, delta): the link's velocity and turn
        t, n = t0 + x[2] * n0, n0 - x[2] * t0
        rel = V * (-math.cos(psi) * t0 + math.sin(psi) * n0) - x[0] * t0 - x[1] * n0
        f = model.link_drag(t[None], np.array([2.0]), rel[None])[0] / 2.0
        return np.array([f @ t0, f @ n0])  # in the fixed (t, n) of the steady line

    J = np.array([per_length(1e-30j * np.eye(3)[k]).imag / 1e-30 for k in range(3)]).T
    hand, f_t, f_n = _hand_derivatives(model.rho_links[0], model.system.cable, V, psi)
    np.testing.assert_allclose(per_length(np.zeros(3)), [f_t, f_n], rtol=1e-12)
    np.testing.assert_allclose(J, hand, rtol=1e-12, atol=1e-12 * np.abs(hand).max())


def test_the_exact_glide_lines_coefficients_are_the_hand_derivatives():
    """parafoil_payload's riser: the exact model's normal coefficients (``c``; ``G - T_s``,
    the turn's normal load) and its tangential ones (``C_t`` integrated; ``h``, the turn's
    tangential load with the steady tension's turn ``-T kappa``) against the hand derivatives
    at the profile's own angles (1e-6: the profile's T_s and kappa by central differences)."""
    sys = tc.load_case("parafoil_payload")
    eq = free_equilibrium(sys)
    line = glide_linearize(eq).longitudinal.cable
    V, L, step = eq.stream_speed, line.length, 1e-4
    s = np.linspace(0.1, L - 0.1, 5)
    T, phi = (np.asarray(v) for v in eq.profile.cable_state(s)[:2])
    dT, dphi = ((np.asarray(a) - np.asarray(b)) / (2 * step) for a, b in zip(
        eq.profile.cable_state(s + step)[:2], eq.profile.cable_state(s - step)[:2]))
    rho = np.asarray(eq.density_at(s), float)
    hand = [_hand_derivatives(r, sys.cable, V, p - eq.path_angle) for r, p in zip(rho, phi)]
    _, G, _, c = line.coefficients(s)
    np.testing.assert_allclose(c, [-h[0][1, 1] for h in hand], rtol=1e-12)
    np.testing.assert_allclose(G - dT, [h[0][1, 2] for h in hand], rtol=1e-6)
    nodes, weights = line._quadrature()
    sq = np.asarray(eq.profile.cable_state(nodes)[1])
    rq = np.asarray(eq.density_at(nodes), float)
    ct = [-_hand_derivatives(r, sys.cable, V, p - eq.path_angle)[0][0, 0] for r, p in zip(rq, sq)]
    _, damping, h_mean = line.tangential()
    assert damping == pytest.approx(np.sum(weights * ct), rel=1e-12)
    h = [hd[0][0, 2] - t * k for hd, t, k in zip(hand, T, dphi)]  # the loads' turn, -T kappa
    turning = np.polyfit(s, h, 1)  # h is linear in s to the profile's order here
    assert h_mean == pytest.approx(np.polyval(turning, 0.5 * L), rel=1e-4)


@functools.lru_cache(maxsize=None)
def _glide_gaps(mass_per_length):
    """parafoil_payload with its riser's mass per length: the riser's turn (deg, top minus
    foot) and the relative gaps of its lumped roots (20/40 links extrapolated in N^2) to the
    exact glide theory's certified roots (phugoid, swing, rocking and any other below 30/s)."""
    sys = tc.load_case("parafoil_payload").replace("cable.mass_per_length", mass_per_length)
    eq = free_equilibrium(sys)
    turn = math.degrees(float(eq.profile.cable_state(float(sys.cable.length))[1])
                        - float(eq.profile.cable_state(0.0)[1]))
    rs = tc.roots(sys, "longitudinal", in_plane="delaurier")
    exact = rs.roots[(rs.roots.imag > 0) & (np.abs(rs.roots) < 30.0)]
    assert rs.certified
    exact = exact[np.argsort(np.abs(exact))]
    coarse, fine = (nearest(FreeFlightModel(sys, n, stretch=1e-7).eigenvalues(), exact)
                    for n in (20, 40))
    return turn, np.abs((4.0 * fine - coarse) / 3.0 / exact - 1.0)


def test_a_straight_riser_with_its_drag_meets_the_exact_glide_roots():
    """A riser of 11.5 kg/m: its weight across it balances its cross-flow drag, so it stays
    straight (turn 0.005 deg) with its full drag (K 1.2, C_a0 0.01). The lumped roots meet the
    exact ones within the issue's 2e-5 (measured 0.8e-6 to 1.1e-5): neither model's drag
    derivatives are wrong; what the paper's theory leaves out is the line's turn."""
    turn, gaps = _glide_gaps(11.5)
    assert abs(turn) < 0.01
    assert np.all(gaps < 2e-5)


def test_the_gap_of_the_paper_theory_is_first_order_in_the_lines_turn():
    """The phugoid's gap between the lumped and the exact (paper's) glide roots per degree of
    the riser's turn: the same (measured 5.1e-3 and 5.0e-3 per deg) at 0.15 and 5 kg/m (turns
    -0.141 and -0.081 deg) and vanishing with the turn (previous test): the curvature the
    paper's theory drops is of the first order in the turn on a line its drag curves (the
    text of docs/theory/free-systems.rst, glide section), within 5%."""
    (turn_a, gaps_a), (turn_b, gaps_b) = _glide_gaps(0.15), _glide_gaps(5.0)
    per_degree = gaps_a[0] / abs(turn_a), gaps_b[0] / abs(turn_b)
    assert per_degree[0] == pytest.approx(per_degree[1], rel=0.05)
    assert per_degree[0] > 1e-3  # well above the 2e-5 of the straight riser


@pytest.mark.xfail(strict=True, reason="the paper's theory drops the line's curvature, of the "
                   "first order in its turn on a line its drag curves: parafoil_payload's "
                   "riser turns 0.14 deg, the gaps are 7.2e-4 (phugoid), 1.7e-3 (swing) and "
                   "3.5e-3 (rocking); the curvature-coupled glide theory is not built")
def test_parafoil_payload_lumped_roots_meet_the_exact_glide_roots():
    _, gaps = _glide_gaps(0.15)
    assert np.all(gaps < 2e-5)
