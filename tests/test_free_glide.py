"""Free systems on a glide path: bodies with lift or a pitching moment (lower_end.kind = "free").

References: the massless line's force balance by hand (the whole system's aerodynamic force is
vertical), the trim of a body whose moment is its curve's alone by hand, the line integrated
here in Cartesian tension components with scipy's solve_ivp (the library integrates tension
and angle), each body's moment about its attachment written here in body axes, and the
vertical path's closed form for drag-only bodies.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import tethercs as tc
from cli_helpers import one_line_error, run
from systems import curves, glider, heavy_glide
from tethercs.free_glide import solve_glide

G = 9.80665


def massless_line(**kw):
    """A neutrally buoyant line without drag: weightless in the fluid, so straight."""
    d = 0.01
    return glider(diameter=d, mass_per_length=1.2 * math.pi * d * d / 4, normal=0.0,
                  friction=0.0, **kw)


# -- the massless line: the whole system's balance by hand -----------------------------------

@pytest.mark.parametrize("buoyancy1", [300.0, 2500.0])  # a glide down, a climb
def test_a_massless_line_flies_the_hand_balance(buoyancy1):
    sys = massless_line(buoyancy1=buoyancy1)
    eq = sys.equilibrium()
    assert eq.is_glide
    # the top body's moment is its curve's alone (every point at its mass centre):
    # C_m = 0.02 - 0.4 alpha = 0
    alpha = 0.05
    cl, cd = 0.5 + 2.0 * alpha, 0.2 + alpha**2
    lift, drag = 0.5 * 1.2 * 2.0 * cl, 0.5 * 1.2 * (2.0 * cd + 1.5)  # per V^2
    net = buoyancy1 - 130.0 * G
    # the aerodynamic force V^2 (-drag d + lift n) balances net e_Z: tan(gamma) = -D/L
    gamma = math.atan2(math.copysign(drag, net), -math.copysign(lift, net))
    speed = math.sqrt(abs(net) / math.hypot(lift, drag))
    assert eq.path_angle == pytest.approx(gamma, abs=1e-10)
    assert eq.stream_speed == pytest.approx(speed, rel=1e-10)
    assert eq.bodies[0].angle_of_attack == pytest.approx(alpha, abs=1e-10)
    assert eq.bodies[0].trim_pitch == pytest.approx(gamma + alpha, abs=1e-10)
    assert eq.bodies[0].lift == pytest.approx(lift * speed**2, rel=1e-10)
    assert eq.ascending == (net > 0)
    # the line: straight, its tension the pod's loads, -F_pod = T t
    d = np.array([math.cos(gamma), math.sin(gamma)])
    pod = -0.5 * 1.2 * 1.5 * speed**2 * d + np.array([0.0, -80.0 * G])
    tension = np.hypot(*pod)
    s = np.linspace(0.0, 40.0, 5)
    np.testing.assert_allclose(eq.tension_at(s), tension, rtol=1e-10)
    _, angle, x, z = eq.profile.cable_state(s)
    np.testing.assert_allclose(np.c_[x, z], -np.outer(s, pod) / tension, atol=1e-9)
    np.testing.assert_allclose(angle, math.atan2(-pod[1], -pod[0]), atol=1e-10)
    assert eq.altitude_top - eq.altitude_bottom == pytest.approx(-40.0 * pod[1] / tension,
                                                                 rel=1e-10)


def test_a_glide_down_in_the_direction_of_the_lift():
    eq = massless_line().equilibrium()
    assert -0.5 * math.pi < eq.path_angle < 0.0  # down, forward
    assert eq.climb_rate == pytest.approx(eq.stream_speed * math.sin(eq.path_angle))
    assert "gliding path" in str(eq) and "line curves" in str(eq)
    assert repr(eq.profile).startswith("<CurvedLine glide line, 40 m: tension")
    assert "Line profile" in str(eq.profile)
    data = eq.to_dict()
    assert data["bodies"][0]["angle_of_attack"] == pytest.approx(0.05, abs=1e-10)
    json.dumps(data)


# -- a heavy line in the inclined stream: an independent integration -------------------------

def _moment_about_attachment(body, alpha, gamma, q, rho):
    """The body's moment about its attachment in body axes (x forward, z down), nose up:
    M_y = m_aero + sum over forces of (r - r_A) x F, its y component z F_x - x F_z."""
    aero, S = body.aerodynamics, body.reference_area
    ca, sa = math.cos(alpha), math.sin(alpha)
    lift, drag = q * S * float(aero.lift(alpha)), q * S * float(aero.drag(alpha))
    # the nose alpha above the flight direction: the path is (cos, sin) alpha in body (x, z),
    # the lift's direction normal to it, toward -z
    path = np.array([ca, sa])
    up_from_path = np.array([sa, -ca])
    theta = gamma + alpha  # the pitch: the vertical in body axes
    down = np.array([-math.sin(theta), math.cos(theta)])
    g = G
    forces = [(np.zeros(2), -drag * path + lift * up_from_path),
              (np.zeros(2), body.mass * g * down),
              (np.array([body.center_of_buoyancy.x, body.center_of_buoyancy.z]),
               -body.buoyancy_force(rho, g) * down)]
    r_a = np.array([body.attachment.x, body.attachment.z])
    moment = q * S * body.reference_length * float(aero.pitching_moment(alpha))
    for r, f in forces:
        arm = r - r_a
        moment += arm[1] * f[0] - arm[0] * f[1]
    return moment


def _line_in_cartesian(sys, speed, gamma, tension0, altitude0, s_eval):
    """The line's vector equation d(T t)/ds = -f from the foot, state (T_x, T_z, x, z)."""
    cable, env = sys.cable, sys.environment
    wind = -speed * np.array([math.cos(gamma), math.sin(gamma)])

    def rhs(s, y):
        tv = y[:2]
        t = tv / np.linalg.norm(tv)
        rho = float(env.density_at(altitude0 + y[3]))
        w = (cable.mass_per_length - rho * math.pi * cable.diameter**2 / 4) * G
        along = wind @ t
        normal = wind - along * t
        f = (0.5 * rho * cable.diameter * cable.normal_drag_coefficient
             * np.linalg.norm(normal) * normal
             + 0.5 * rho * cable.diameter * cable.tangential_drag_coefficient
             * abs(along) * along * t + np.array([0.0, -w]))
        return np.r_[-f, t]

    sol = solve_ivp(rhs, (0.0, float(cable.length)), np.r_[tension0, 0.0, 0.0],
                    method="LSODA", rtol=1e-12, atol=1e-11, t_eval=s_eval)
    return sol.y


def test_a_heavy_line_against_an_independent_integration_and_the_bodies_balances():
    sys = heavy_glide()
    eq = sys.equilibrium()
    speed, gamma = eq.stream_speed, eq.path_angle
    bodies = (sys.body, sys.lower_end.body)
    for body, state in zip(bodies, eq.bodies):  # each trim: no moment about its attachment
        q = 0.5 * state.density * speed**2
        scale = q * body.reference_area * body.reference_length
        moment = _moment_about_attachment(body, state.angle_of_attack, gamma, q, state.density)
        assert abs(moment) < 1e-10 * scale
        step = 1e-5
        slope = _moment_about_attachment(body, state.angle_of_attack + step, gamma, q,
                                         state.density) - moment
        assert slope < 0.0  # statically stable
    # the lower body's loads by hand start the line; the line ends on the top body's loads
    d, n = np.array([math.cos(gamma), math.sin(gamma)]), np.array([-math.sin(gamma),
                                                                    math.cos(gamma)])

    def loads(state):
        return -state.drag * d + state.lift * n + np.array([0.0, state.buoyancy
                                                            - state.weight])

    assert eq.bodies[1].density == pytest.approx(float(sys.environment.density_at(3000.0)))
    s = np.linspace(0.0, 150.0, 7)
    Tx, Tz, x, z = _line_in_cartesian(sys, speed, gamma, -loads(eq.bodies[1]), 3000.0, s)
    np.testing.assert_allclose(eq.tension_at(s), np.hypot(Tx, Tz), rtol=1e-8)
    np.testing.assert_allclose(eq.profile.cable_state(s)[2:], [x, z], atol=1e-8 * 150)
    np.testing.assert_allclose(np.array([Tx[-1], Tz[-1]]), loads(eq.bodies[0]),
                               atol=1e-8 * (eq.bodies[0].weight + eq.bodies[1].weight))
    turn = eq.profile.angle[-1] - eq.profile.angle[0]
    assert abs(turn) > math.radians(1.0)  # the line is curved
    assert eq.altitude_top == pytest.approx(3000.0 + z[-1], abs=1e-8 * 150)
    assert eq.bodies[0].density == pytest.approx(
        float(sys.environment.density_at(3000.0 + z[-1])), rel=1e-10)


def test_the_curved_line_carries_the_heading_symmetry_of_its_lateral_equation():
    """Turning the system and its flight direction by chi about the vertical,
    y = chi x(s) + V cos(gamma) chi t, solves the line's lateral equation (theory page) on the
    found profile: T y'' + (T' + f_t - c W.t) y' - c y_t = 0 (second differences of the dense
    profile: 1e-4 of the drift's drag)."""
    sys = heavy_glide()
    eq = sys.equilibrium()
    speed, gamma, cable = eq.stream_speed, eq.path_angle, sys.cable
    s, h = np.linspace(10.0, 140.0, 6), 1e-3
    forward = lambda s: eq.profile.cable_state(s)[2]  # noqa: E731
    slope = (forward(s + h) - forward(s - h)) / (2 * h)
    bend = (forward(s + h) - 2 * forward(s) + forward(s - h)) / h**2
    gradient = (eq.tension_at(s + h) - eq.tension_at(s - h)) / (2 * h)
    psi, rho = eq.profile.cable_state(s)[1] - gamma, eq.density_at(s)
    c = 0.5 * rho * cable.diameter * cable.normal_drag_coefficient * speed * np.abs(np.sin(psi))
    f_t = -0.5 * rho * speed**2 * cable.diameter * cable.tangential_drag_coefficient \
        * np.cos(psi) * np.abs(np.cos(psi))
    drift = speed * math.cos(gamma)
    residual = eq.tension_at(s) * bend + (gradient + f_t + c * speed * np.cos(psi)) * slope \
        - c * drift
    np.testing.assert_allclose(residual / (c * drift), 0.0, atol=1e-4)


# -- the vertical path: unchanged, and the glide solution's limit ----------------------------

def test_drag_only_bodies_fly_the_vertical_path_which_the_glide_solver_reproduces():
    sys = glider(aero=curves(cd=(0.5,)), centre=(0.0, -1.0), buoyancy1=2000.0,
                 fluid="isa", length=200.0)
    eq = sys.equilibrium()
    assert not eq.is_glide and eq.path_angle == 0.5 * math.pi
    glide = solve_glide(sys)  # the general solver on the same system
    assert glide.path_angle == pytest.approx(0.5 * math.pi, abs=1e-12)
    assert glide.speed == pytest.approx(eq.stream_speed, rel=1e-11)
    s = np.linspace(0.0, 200.0, 5)
    tension, _, x, z = glide.line.cable_state(s)
    np.testing.assert_allclose(tension, eq.tension_at(s), rtol=1e-11)
    np.testing.assert_allclose(x, 0.0, atol=1e-9)
    np.testing.assert_allclose(z, eq.profile.cable_state(s)[3], rtol=1e-12)
    # its level trim: buoyancy above the mass centre, the stream from above (alpha -90 deg)
    assert glide.top.angle_of_attack == pytest.approx(-0.5 * math.pi, abs=1e-12)


def test_a_small_lift_tilts_the_vertical_path_by_the_lift_over_drag():
    sys = massless_line(aero=curves(cl=(1e-4,), cd=(0.5,)), centre=(0.0, -1.0),
                        buoyancy1=2000.0)
    eq = sys.equilibrium()
    drag = 1.2 * (2.0 * 0.5 + 1.5) / 2
    lift = 1.2 * 2.0 * 1e-4 / 2
    assert eq.path_angle - 0.5 * math.pi == pytest.approx(math.atan(lift / drag), rel=1e-9)


# -- no steady glide, bad input --------------------------------------------------------------

def test_no_steady_glide_reasons():
    stall = curves(cl=(0.5,), cd=(0.2,))
    stall = tc.StaticAerodynamics(lift=stall.lift, drag=stall.drag, pitching_moment=tc.Curve(
        alpha=(-0.3, 0.3), values=(0.05, 0.01)))  # nose up everywhere in its range
    with pytest.raises(tc.EquilibriumError, match="no statically stable trim.*stall"):
        massless_line(aero=stall).equilibrium()
    buoyant_pod = tc.FreePointBody(mass=10.0, buoyancy=3000.0, drag_area=1.5, name="pod")
    with pytest.raises(tc.EquilibriumError, match="slack"):
        massless_line(lower=buoyant_pod).equilibrium()
    with pytest.raises(tc.EquilibriumError, match="floats at rest"):
        massless_line(buoyancy1=130.0 * G).equilibrium()
    with pytest.raises(tc.EquilibriumError, match="not balanced by any drag or lift"):
        massless_line(aero=curves(cm=(0.0, -0.1)), lower=tc.FreePointBody(
            mass=80.0, name="pod")).equilibrium()


def test_the_glide_paths_unbuilt_analyses_refuse_by_field():
    sys = massless_line()
    for analysis, field in ((tc.free_axial_motion, "body.aerodynamics.lift"),
                            (lambda sys: tc.lumped_ss(sys, "lateral"), "plane")):
        with pytest.raises(tc.CaseError, match="glide path") as err:
            analysis(sys)
        assert err.value.field == field
    offset = glider(aero=curves(cd=(0.5,)), attachment=(0.3, 0.5))
    with pytest.raises(tc.CaseError) as err:
        tc.free_axial_motion(offset)
    assert err.value.field == "body.attachment.x"
    assert offset.equilibrium().is_glide  # its statics are built: a trimmed attitude
    assert tc.free_linearize(offset).is_glide  # and its linear model (test_free_glide_linear)
    with pytest.raises(tc.CaseError) as err:  # a lifting lower body needs its references
        tc.FreeRigidBody(mass=400.0, inertia=tc.Inertia(60.0, 80.0, 70.0),
                         attachment=tc.Point(-1.2, 0.0), aerodynamics=curves(cl=(0.1,)))
    assert err.value.field == "lower_end.body.reference_length"
    moving = sys.replace("body.aerodynamics_function", lambda speed, altitude: curves())
    with pytest.raises(tc.CaseError) as err:
        moving.equilibrium()
    assert err.value.field == "body.aerodynamics_function"


def test_the_plot_shows_the_lines_profile():
    import matplotlib

    matplotlib.use("Agg")
    eq = glider(length=60.0).equilibrium()
    ax = eq.plot()
    x, y = ax.lines[0].get_data()
    np.testing.assert_allclose(x, eq.profile.x)
    np.testing.assert_allclose(y, eq.altitude_bottom + eq.profile.z)
    assert eq.profile.s[-1] == 60.0 and x.size > 100
    assert "path" in ax.get_title()


# -- the packaged case and the command line --------------------------------------------------

def test_the_packaged_parafoil_glides_at_its_lift_over_drag(tmp_path):
    sys = tc.load_case("parafoil_payload")
    assert tc.load_case(tc.save_case(sys, tmp_path / "p.toml")).equilibrium().stream_speed \
        == sys.equilibrium().stream_speed
    eq = sys.equilibrium()
    canopy, payload = eq.bodies
    # the system's glide ratio: its lift over its drag, the line's drag included
    assert 2.5 < -1.0 / math.tan(eq.path_angle) < canopy.lift / canopy.drag < 4.0
    assert 15.0 < eq.stream_speed < 30.0
    vertical = canopy.lift * math.cos(eq.path_angle) - canopy.drag * math.sin(eq.path_angle)
    assert vertical - payload.drag * math.sin(eq.path_angle) == pytest.approx(
        canopy.weight + payload.weight + 0.15 * 6.0 * G
        - sys.cable.area * 6.0 * G * float(np.mean(eq.density_at(np.linspace(0, 6, 9)))),
        rel=2e-3)  # the riser's drag (not in this sum) is 0.2 % of the weight


def test_the_command_line_takes_a_glide_path(capsys):
    code, out, _ = run(capsys, "equilibrium", "parafoil_payload", "--json")
    data = json.loads(out)
    assert code == 0 and data["path_angle"] == pytest.approx(
        tc.load_case("parafoil_payload").equilibrium().path_angle, rel=1e-12)
    assert data["bodies"][0]["lift"] > 0
    profile = data["profile"]
    assert profile["kind"] == "glide" and profile["z"][0] == 0.0
    assert data["altitude_bottom"] + profile["z"][-1] == pytest.approx(data["altitude_top"],
                                                                      rel=1e-12)
    assert profile["tension"][-1] == pytest.approx(data["tension_top"], rel=1e-12)
    line = one_line_error(*run(capsys, "statespace", "parafoil_payload", "--plane", "lateral")[::2])
    assert "plane" in line and "glide path" in line  # its longitudinal plane is built
