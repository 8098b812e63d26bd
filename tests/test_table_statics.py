"""The statics' integration of the cable against scipy's solve_ivp, on every wind profile.

The equilibrium's top state, integrated down by solve_ivp (DOP853, rtol 1e-13) with the
cable equations written out here and the fluid read through the public profiles (the
table's PchipInterpolator, not the integrator's own cubics), must end on the anchor and
give the same cable in between. The cases cover the steps that end on a wind table's knots
(the remembered first step below each, a table with 15 knots along the cable, 5 m apart
near the ground), the steps stretched to the cable's end, a pass started with the step size
of an earlier pass at its tolerance, the cable moved along its derivatives in the top
height, and a winch at the table's lowest height (a cable ending on the anchor to rounding,
where the table's end value holds below it).
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import tethercs as tc
from systems import WIND_PROFILES

CLOSE_HEIGHTS = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 70.0,
                 100.0, 130.0, 200.0, 260.0, 400.0)
CLOSE_SPEEDS = (1.0, 2.0, 2.3, 2.6, 2.9, 3.2, 3.5, 3.8, 4.1, 4.4, 4.7, 5.0, 5.6, 6.2, 6.8, 7.9,
                8.4, 9.2)
PROFILES = {
    **WIND_PROFILES,
    "close knots": dict(wind_profile="table", wind_heights=CLOSE_HEIGHTS,
                        wind_speeds=CLOSE_SPEEDS),
}
# a measured-like table from the ground, the winch on the ground at its lowest height
GROUND_TABLE = dict(wind_profile="table", anchor_height=0.0,
                    wind_heights=(0.0, 10.0, 30.0, 60.0, 100.0, 150.0, 220.0, 300.0, 400.0),
                    wind_speeds=(1.5, 4.0, 5.2, 6.1, 6.8, 7.4, 8.0, 8.6, 9.1))


def windy(speed=None, **profile):
    """The packaged 300 m case in the ISA 1000 m up, its winch 2 m above the ground."""
    base = tc.load_case("windy300")
    changes = dict(fluid="isa", density=None, ground_altitude=1000.0, anchor_height=2.0)
    changes.update(profile)
    sys = dataclasses.replace(base, environment=dataclasses.replace(base.environment,
                                                                   **changes))
    return sys if speed is None else sys.replace("environment.wind_speed", speed)


def cable_rhs(sys):
    """d(T, phi, X, Z)/ds of the cable (Hoerner loads, MODEL.md), the fluid at height Z
    above the anchor from the environment's public density and wind profile."""
    cable, env = sys.cable, sys.environment
    area = math.pi * cable.diameter**2 / 4
    tangential = cable.diameter * cable.tangential_drag_coefficient
    normal = cable.diameter * cable.normal_drag_coefficient

    def rhs(s, y):
        tension, phi, _, z = y
        rho = float(env.density_at(env.ground_altitude + env.anchor_height + z))
        q = 0.5 * rho * float(env.wind(env.anchor_height + z)) ** 2
        w = (cable.mass_per_length - rho * area) * env.gravity
        c, sn = math.cos(phi), math.sin(phi)
        return [w * sn - q * tangential * c * abs(c),
                (w * c + q * normal * sn * abs(sn)) / tension, c, sn]

    return rhs


def reference(sys, top, s):
    """solve_ivp (DOP853, rtol 1e-13) of the cable from the ``top`` state down to the
    anchor, restarted on each of the wind table's knots (where the wind's second derivative
    jumps, or its first below the table: a step straddling one loses its order), located by
    solve_ivp's own events. Returns the states at the arc lengths ``s`` (descending) and at
    the anchor. (At rtol 1e-12 its elevation at the anchor of the table with knots 5 m
    apart is 1.2e-9 rad off its own at 1e-13, which the statics meet to 4e-12.)"""
    length, env = sys.cable.length, sys.environment
    rhs, atol = cable_rhs(sys), 1e-13 * np.array([top[0], 1.0, length, length])
    knots = [k - env.anchor_height for k in env.wind.knots]
    events = [lambda t, y, k=k: y[3] - k for k in knots]
    for event in events:
        event.terminal = True
    start, state, out = length, np.asarray(top, dtype=float), []
    while start > 0.0:
        run = solve_ivp(rhs, (start, 0.0), state, method="DOP853", rtol=1e-13, atol=atol,
                        events=events, dense_output=True)
        assert run.success
        end = run.t[-1]
        inside = s[(s <= start) & (s > end)] if end > 0.0 else s[s <= start]
        if inside.size:
            out.append(run.sol(inside))
        # restart just past the knot, so that its event does not stop the next piece
        start, state = end, run.y[:, -1]
        if end > 0.0:
            start = end - 1e-12 * length
            state = run.sol(start)
    return np.concatenate(out, axis=1), state


def check_against_solve_ivp(sys, eq, points=48):
    """solve_ivp from the equilibrium's top state (:func:`reference`): the anchor's
    position to 2e-9 L (the shooting stops at a miss of 1e-9 L; the reference's own error
    is ~1e-12 L), the tension to 1e-9 and the elevation to 2e-9 rad at the anchor and at
    ``points`` arc lengths between the solver's steps. A cable moved along its derivatives
    in the top height leaves the second-order term in the elevation: 1.1e-9 rad at the
    anchor for a move of 9.5 mm (the winch on the ground at 7 m/s) against a solution
    converged without the move; the miss, whose residual decides the move, 6e-9 m."""
    length = sys.cable.length
    assert sys.cable.tangential_drag_reference == "diameter"
    s = np.sort(np.random.default_rng(7).uniform(0.0, length, points))[::-1]
    expected, anchor = reference(sys, [eq.tension_top, eq.angle_top, eq.offset, eq.height], s)
    assert abs(anchor[2]) < 2e-9 * length and abs(anchor[3]) < 2e-9 * length, anchor
    assert eq.tension_anchor == pytest.approx(anchor[0], rel=1e-9)
    assert eq.angle_anchor == pytest.approx(anchor[1], rel=0, abs=2e-9)
    tension, angle, x, z = eq.profile.cable_state(s)
    np.testing.assert_allclose(tension, expected[0], rtol=1e-9, atol=0)
    np.testing.assert_allclose(angle, expected[1], rtol=0, atol=2e-9)
    for got, want in ((x, expected[2]), (z, expected[3])):
        assert np.max(np.abs(got - want)) < 2e-9 * length


@pytest.mark.parametrize("profile", PROFILES)
def test_every_profile_matches_solve_ivp(profile):
    sys = windy(**PROFILES[profile])
    eq = sys.equilibrium()
    if profile == "close knots":  # the cable crosses 15 of the table's knots
        assert sum(0 < h - 2.0 < eq.height for h in CLOSE_HEIGHTS) == 15
    check_against_solve_ivp(sys, eq)


@pytest.mark.parametrize("profile, speed, passes", [("table", 3.0, 2), ("table", 14.0, 3),
                                                    ("uniform", 14.0, 4)])
def test_two_three_and_four_pass_statics_match_solve_ivp(profile, speed, passes):
    # Under the table at 3 m/s the full-tolerance pass's Newton step is small and the cable
    # moves along its derivatives in the top height (2 passes); at 14 m/s one more pass
    # follows, and the uniform wind takes a second full-tolerance pass: each later pass at
    # the same tolerance starts with the step size the earlier one reached after its start-up
    sys = windy(speed, **PROFILES[profile])
    eq = sys.equilibrium()
    assert eq.iterations == passes
    check_against_solve_ivp(sys, eq)


def test_the_moved_body_is_the_trim_at_its_height():
    # the body of the cable moved along its derivatives is trimmed at the new top (its
    # centre of buoyancy settled from the predicted rise): the same trim as a fresh one
    from tethercs import equilibrium as statics

    sys = windy(**PROFILES["table"])
    eq = sys.equilibrium()
    assert eq.iterations == 2
    fresh = statics._body_state(sys.environment, statics._Trim(sys), eq.height)
    assert fresh.pitch == pytest.approx(eq.trim_pitch, rel=1e-12)
    assert math.hypot(fresh.drag, fresh.net_lift) == pytest.approx(eq.tension_top, rel=1e-12)
    assert eq.fluid_height == pytest.approx(eq.height + fresh.rise, rel=1e-13)


@pytest.mark.parametrize("speed", [2.0, 4.5, 7.0, 9.5, 12.0])
def test_a_winch_at_the_tables_lowest_height(speed):
    # The winch on the ground, the table from the ground: the cable ends on the anchor to
    # rounding (its lowest point at -2e-16 m was refused as outside the table), and a final
    # pass ending just below it crosses the table's end, where the end value holds.
    sys = windy(speed, **GROUND_TABLE)
    eq = sys.equilibrium()
    assert np.min(eq.profile.z) > -1e-12 * sys.cable.length
    check_against_solve_ivp(sys, eq)


def test_a_cable_below_the_tables_lowest_height_is_refused():
    # a table starting above the winch does not cover the cable's lowest point
    sys = windy(**dict(GROUND_TABLE, anchor_height=0.0,
                       wind_heights=(0.5,) + GROUND_TABLE["wind_heights"][1:]))
    with pytest.raises(tc.CaseError, match="environment.wind_heights"):
        sys.equilibrium()
