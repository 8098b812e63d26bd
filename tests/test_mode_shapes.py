"""The mode's dominant body in the roots tables (tethercs.mode_shapes).

Reference: the two balloons of the tandem aerostat as a double pendulum of two masses on
taut strings (the tensions and masses, added mass included, of the case), whose two modes'
shapes give each balloon's share of the kinetic energy in closed form.
"""

import math

import numpy as np
import pytest

import tethercs as tc
from tethercs.mode_shapes import _mass_matrices, body_energy_shares


def _double_pendulum_shares(sys, plane):
    """(lower, top) kinetic-energy shares of the slow and the fast double-pendulum mode."""
    eq = sys.equilibrium()
    body = eq.bodies[0]
    lower, top = body.position, sys.cable.length - body.position
    masses = _mass_matrices(sys, plane)
    if plane == "longitudinal":  # along each body's cable normal

        def across(M, angle):
            n = np.array([math.sin(angle), -math.cos(angle), 0.0])
            return n @ M @ n

        m = [across(masses[1], body.angle_above), across(masses[0], eq.angle_top)]
    else:
        m = [masses[1][0, 0], masses[0][0, 0]]
    T1, T2 = body.tension_below, 0.5 * (body.tension_above + eq.tension_top)
    K = np.array([[T1 / lower + T2 / top, -T2 / top], [-T2 / top, T2 / top]])
    w2, V = np.linalg.eig(np.linalg.solve(np.diag(m), K))
    energy = np.array(m)[:, None] * V**2
    return (energy / energy.sum(axis=0))[:, np.argsort(w2)].T


@pytest.mark.parametrize("plane", tc.PLANES)
def test_tandem_pendulum_modes_name_their_balloon(plane):
    # the slow mode swings the top balloon (97 % of the energy in the double pendulum, 96-97 %
    # exact), the fast one the lower (97 %; exact 72 % in the plane, where the lower hull's
    # pitch and the heavy cable share it, 94 % laterally)
    sys = tc.load_case("tandem_aerostat")
    rs = tc.roots(sys, plane)
    pendulum = [r for r in rs.roots if r.imag > 1e-6]
    pendulum = sorted(pendulum, key=abs)[:2]
    names, shares = body_energy_shares(sys, plane, pendulum)
    assert names == ["top", "lower"]
    reference = _double_pendulum_shares(sys, plane)  # (slow, fast) x (lower, top)
    slow, fast = shares
    assert reference[0][1] > 0.9 and reference[1][0] > 0.9
    assert slow[0] == pytest.approx(reference[0][1], abs=0.02)  # the top balloon's share
    assert fast[1] > 0.6
    moves = {complex(r): b for r, b in zip(rs.roots, rs.mode_bodies)}
    assert moves[pendulum[0]][0] == "top" and moves[pendulum[1]][0] == "lower"
    text = str(rs)
    assert "moves most" in text and "top 9" in text
    assert rs.to_dict()["moves_most"][0][0] in ("top", "lower")


def test_no_column_without_bodies_and_no_share_for_a_body_of_nothing():
    # without bodies along the cable the tables are unchanged; a body of nothing (no mass,
    # no added mass) takes no kinetic energy: every mode is the top body's
    sys = tc.load_case("delaurier1972")
    assert tc.roots(sys, "lateral").mode_bodies is None
    assert "moves most" not in str(tc.roots(sys, "lateral"))
    ghost = sys.replace("cable.bodies", (tc.PointBody(name="ghost", position=600.0),))
    rs = tc.roots(ghost, "lateral")
    assert all(name == "top" and share == pytest.approx(1.0, abs=1e-12)
               for name, share in rs.mode_bodies)
