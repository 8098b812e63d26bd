"""The shortcuts that make the atmosphere's statics and responses cheaper give what the work
they replace gives: the responses' section edges cut once (against a cut per count), the
trim searched near the last pitch (against the search over the full turn), and the statics'
remembered step sizes (against a solve_ivp integration of the cable)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import tethercs as tc
from tethercs import equilibrium as statics
from tethercs.cable import section_edges
from tethercs.frequency import GradedEdges
from systems import WIND_PROFILES as PROFILES, sheared_windy300


@pytest.fixture(scope="module")
def systems():
    return {name: sheared_windy300(name) for name in PROFILES}


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_one_cut_gives_every_power_of_two_counts_edges_exactly(systems, profile, plane):
    # the edges are a pointwise map of the fractions k/n: slicing the finest cut must give
    # the very same floats as cutting anew (knots of the table, the graded first piece)
    line = tc.transfer(systems[profile], plane)._engine.line
    edges = GradedEdges(line)
    for n in (1, 4, 16, 64, 512, 1024, 20, 48):  # beyond the finest cut, not powers of two
        assert np.array_equal(edges(n), section_edges(line, n, graded=True))


@pytest.mark.parametrize("profile", ["uniform", "table"])
def test_the_trim_near_the_last_pitch_is_the_full_searchs(systems, profile):
    sys_ = systems[profile]
    trim = statics._Trim(sys_)
    first = trim(1.1, 8.0, 1200.0)
    for density, speed in ((1.1, 8.0 + 1e-6), (1.1 * (1 + 1e-4), 8.01), (1.09, 7.9)):
        full = trim(density, speed, 1200.0)
        near = trim(density, speed, 1200.0, near=first.pitch)
        # brentq's tolerances on a different bracket: the same root to a few ulps
        assert near.pitch == pytest.approx(full.pitch, rel=1e-14, abs=1e-15)
        assert near.lift == pytest.approx(full.lift, rel=1e-13)


def test_a_trim_far_from_the_last_pitch_falls_back_to_the_full_search(systems):
    trim = statics._Trim(systems["table"])
    full = trim(1.1, 8.0, 1200.0)
    # a last pitch 0.5 rad away brackets no root within 1e-4 rad: the full search decides
    assert trim(1.1, 8.0, 1200.0, near=full.pitch + 0.5).pitch == full.pitch


def _reference_anchor(sys_, eq):
    """The cable integrated down from the solved top by solve_ivp (its own tolerances), with
    the solved equilibrium's fluid: the anchor's position and tension."""
    env, cable = sys_.environment, sys_.cable
    loads = statics._CableLoads.of(sys_)

    def rhs(s, y):
        tension, angle, _, z = y
        density = env.density_at(env.altitude_of(z))
        speed = env.wind.scalar(env.anchor_height + z)
        return loads.slopes(tension, angle, density, np.sin, np.cos, speed**2)

    top = [eq.tension_top, eq.angle_top, 0.0, eq.height]
    run = solve_ivp(rhs, (cable.length, 0.0), top, method="DOP853", rtol=1e-13, atol=1e-12)
    return run.y[:, -1]


@pytest.mark.parametrize("profile", ["table", "uniform"])
def test_the_statics_with_remembered_steps_match_an_independent_integration(systems, profile):
    # the table's knots and the end take the remembered and stretched steps: the anchor
    # must still be reached to the shooting's tolerance (1e-9 L) and its tension to 1e-9
    sys_ = systems[profile]
    eq = statics.solve_equilibrium(sys_)
    tension, _, _, z = _reference_anchor(sys_, eq)
    assert abs(z) < 1e-8 * sys_.cable.length
    assert eq.tension_anchor == pytest.approx(tension, rel=1e-9)
