"""Statics through bodies along the cable, against closed forms: the piecewise vertical cable,
the catenary pieces of a weight-only cable with a drag body, and the trim of a rigid body under
vertical forces; every no-equilibrium reason names the body."""

import dataclasses
import math

import numpy as np
import pytest

import tethercs as tc
from systems import G0, vacuum_system


def _with(sys, *bodies):
    return dataclasses.replace(sys, cable=dataclasses.replace(sys.cable, bodies=tuple(bodies)))


def test_vertical_cable_tension_jumps_by_the_net_weight():
    # calm vacuum: T(s) = T_top - w (L - s) above the body, minus its weight m g below it
    sys = _with(vacuum_system(100.0, 500.0, 3.0, 0.2), tc.PointBody(
        name="payload", position=40.0, mass=7.0, buoyancy=20.0))
    eq = sys.equilibrium()
    w = 0.2 * G0
    assert eq.tension_top == pytest.approx(500.0, rel=1e-12)
    below = 500.0 - w * 60.0 - 7.0 * G0 + 20.0
    assert eq.bodies[0].tension_below == pytest.approx(below, rel=1e-11)
    assert eq.tension_anchor == pytest.approx(below - w * 40.0, rel=1e-11)
    assert eq.bodies[0].z == pytest.approx(40.0, rel=1e-11) and eq.height == pytest.approx(100.0)
    tension, *_ = eq.profile.cable_state(np.array([39.0, 41.0]))
    assert tension == pytest.approx([below - w * 1.0, below + 7.0 * G0 - 20.0 + w * 1.0],
                                    rel=1e-11)


def _catenary_x(h, v_top, w, length):
    """Horizontal run of a weight-only catenary piece with horizontal tension h, vertical
    tension v_top at its upper end: x = (h/w) (asinh(V_top/h) - asinh(V_bottom/h))."""
    return h / w * (math.asinh(v_top / h) - math.asinh((v_top - w * length) / h))


def test_drag_body_kinks_a_weight_only_cable_into_two_catenaries():
    # no cable drag: each piece is a catenary; the body's drag is the horizontal tension below
    env = tc.Environment(fluid="constant", density=1.2, wind_speed=8.0)
    cable = tc.Cable(length=300.0, diameter=0.005, mass_per_length=0.05,
                     normal_drag_coefficient=0.0)
    body = tc.Body(mass=10.0, buoyancy=900.0, inertia=tc.Inertia(1.0, 1.0, 1.0),
                   attachment=tc.Point())
    drogue = tc.PointBody(name="drogue", position=120.0, mass=2.0, drag_area=1.5,
                          volume=0.01)
    eq = tc.TetheredSystem(cable=cable, body=body, environment=env).replace(
        "cable.bodies", (drogue,)).equilibrium()
    w = (0.05 - 1.2 * cable.area) * G0
    drag = 0.5 * 1.2 * 64.0 * 1.5
    v_top = 900.0 - 10.0 * G0
    v_below = v_top - w * 180.0 - 2.0 * G0 + 1.2 * 0.01 * G0
    b = eq.bodies[0]
    assert b.drag == pytest.approx(drag, rel=1e-14)
    assert b.tension_below == pytest.approx(math.hypot(drag, v_below), rel=1e-10)
    assert b.angle_above == pytest.approx(math.pi / 2, abs=1e-12)  # vertical above: no drag
    assert eq.tension_anchor == pytest.approx(math.hypot(drag, v_below - w * 120.0), rel=1e-10)
    assert b.x == pytest.approx(_catenary_x(drag, v_below, w, 120.0), rel=1e-9)
    assert eq.offset == pytest.approx(b.x, rel=1e-9)  # the top piece is vertical


def test_rigid_body_trims_under_vertical_forces():
    # calm vacuum, all forces vertical: the moment about the mass centre is
    # -(B x_B + T+ x_U - T- x_L)(theta), x(theta) = x cos(theta) + z sin(theta): zero at
    # tan(theta) = -a/b with a, b the sums of the x and z arms
    rigid = tc.RigidBody(name="lower", position=40.0, mass=5.0, buoyancy=300.0,
                         inertia=tc.Inertia(2.0, 3.0, 3.0),
                         lower_attachment=tc.Point(0.4, 1.0), upper_attachment=tc.Point(0.1, -1.5),
                         center_of_buoyancy=tc.Point(0.6, -0.5))
    sys = _with(vacuum_system(100.0, 500.0, 3.0, 0.2), rigid)
    eq = sys.equilibrium()
    b = eq.bodies[0]
    t_up = 500.0 - 0.2 * G0 * 60.0
    t_down = t_up + 300.0 - 5.0 * G0
    a = 300.0 * 0.6 + t_up * 0.1 - t_down * 0.4
    c = 300.0 * -0.5 + t_up * -1.5 - t_down * 1.0
    assert math.tan(b.pitch) == pytest.approx(-a / c, rel=1e-10)
    assert b.tension_below == pytest.approx(t_down, rel=1e-11)
    # the body's height between its attachments, along the vertical
    lx, lz = 0.4, 1.0
    ux, uz = 0.1, -1.5
    rise = -((-ux * math.sin(b.pitch) + uz * math.cos(b.pitch))
             - (-lx * math.sin(b.pitch) + lz * math.cos(b.pitch)))
    assert b.z_upper - b.z == pytest.approx(rise, rel=1e-10)
    assert eq.height == pytest.approx(100.0 + rise, rel=1e-11)


def test_zero_body_leaves_the_equilibrium_unchanged():
    plain = tc.load_case("delaurier1972")
    zero = plain.replace("cable.bodies", (tc.PointBody(name="nothing", position=500.0),))
    a, b = plain.equilibrium(), zero.equilibrium()
    for attr in ("tension_top", "tension_anchor", "angle_anchor", "height", "offset"):
        assert getattr(b, attr) == pytest.approx(getattr(a, attr), rel=1e-9, abs=1e-9), attr


def test_heavy_body_leaves_the_cable_below_slack():
    sys = _with(vacuum_system(100.0, 50.0, 3.0, 0.02),
                tc.PointBody(name="anvil", position=60.0, mass=10.0))
    with pytest.raises(tc.EquilibriumError, match="cable below body 'anvil' would be slack"):
        sys.equilibrium()


def test_slack_piece_between_bodies_is_named():
    sys = _with(vacuum_system(100.0, 50.0, 3.0, 0.2),
                tc.PointBody(name="low", position=10.0, buoyancy=5.0),
                tc.PointBody(name="float", position=90.0, buoyancy=0.0, mass=4.0))
    with pytest.raises(tc.EquilibriumError, match="below body 'float'"):
        sys.equilibrium()
    heavy = _with(vacuum_system(100.0, 50.0, 3.0, 0.4),
                  tc.PointBody(name="low", position=10.0, buoyancy=5.0))
    with pytest.raises(tc.EquilibriumError, match="cable below the top body is slack"):
        heavy.equilibrium()


def test_body_below_the_ground_is_named():
    # a buoyant rigid body hanging its upper cable 5 m below its mass centre, 1 m up the cable
    rigid = tc.RigidBody(name="kite2", position=1.0, mass=1.0, buoyancy=400.0,
                         inertia=tc.Inertia(1.0, 1.0, 1.0), lower_attachment=tc.Point(0.0, 0.0),
                         upper_attachment=tc.Point(0.0, 5.0),
                         center_of_buoyancy=tc.Point(0.0, -10.0))
    sys = _with(vacuum_system(100.0, 50.0, 3.0, 0.02), rigid)
    with pytest.raises(tc.EquilibriumError, match="body 'kite2' along the cable would be 4 m "
                                                  "below the anchor"):
        sys.equilibrium()


def test_rigid_body_with_no_moment_keeps_level():
    rigid = tc.RigidBody(name="top2", position=50.0, mass=1.0, buoyancy=0.0,
                         inertia=tc.Inertia(1.0, 1.0, 1.0), lower_attachment=tc.Point(0.0, 0.0),
                         upper_attachment=tc.Point(0.0, 0.0))
    sys = _with(vacuum_system(100.0, 50.0, 3.0, 0.02), rigid)
    eq = sys.equilibrium()  # neutral: no moment at any pitch, kept level
    assert eq.bodies[0].pitch == 0.0
