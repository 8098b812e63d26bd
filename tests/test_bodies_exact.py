"""The characteristic function with bodies along the cable, against independent references:
the Bessel-function determinant of a heavy vertical cable with a point body, the plain cable
(a body of nothing), and the exact Lagrangian of a double pendulum of rigid bodies."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1, y0, y1

import tethercs as tc
from systems import G0, vacuum_system
from tethercs.exact import CharacteristicFunction

LBF, FT, SLUG = 4.4482216152605, 0.3048, 14.593902937206364


def _with(sys, *bodies):
    return dataclasses.replace(sys, cable=dataclasses.replace(sys.cable, bodies=tuple(bodies)))


def _positive(rs):
    return np.sort(rs.roots.imag[rs.roots.imag > 0])


# ------------------------------------------------------------ a point body on a heavy cable

T0, W, L, M = 1378 * LBF, 0.199801 * LBF / FT, 4000 * FT, 386.5 * SLUG
MP, SP = 200.0, 0.4 * L


def _bessel_determinant(omega):
    """Calm vacuum: T = w r on each piece (r = s + T(0)/w), Y = A J0(z) + B Y0(z),
    z = 2 omega sqrt(r/g); Y(0) = 0; at the body Y continuous and T+ Y'+ - T- Y'- = -m w^2 Y;
    at the top -m omega^2 Y + T0 Y' = 0. Unknowns (A, B) below and above the body."""
    upper0 = T0 - W * L  # the upper piece's tension extrapolated to s = 0
    lower0 = upper0 - MP * G0

    def basis(r):
        z, dz = 2 * omega * math.sqrt(r / G0), omega / math.sqrt(G0 * r)
        return np.array([j0(z), y0(z)]), np.array([-j1(z) * dz, -y1(z) * dz])

    anchor, _ = basis(lower0 / W)
    below, d_below = basis(SP + lower0 / W)
    above, d_above = basis(SP + upper0 / W)
    top, d_top = basis(L + upper0 / W)
    rows = np.zeros((4, 4))
    rows[0, :2] = anchor
    rows[1, :2], rows[1, 2:] = below, -above
    rows[2, :2] = -(lower0 + W * SP) * d_below + MP * omega**2 * below
    rows[2, 2:] = (upper0 + W * SP) * d_above
    rows[3, 2:] = -M * omega**2 * top + T0 * d_top
    return np.linalg.det(rows)


def _bessel_frequencies(top):
    grid = np.linspace(1e-3, top, 3000)
    values = np.array([_bessel_determinant(o) for o in grid])
    brackets = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    return np.array([brentq(_bessel_determinant, grid[i], grid[i + 1], xtol=1e-15)
                     for i in brackets])


@pytest.mark.parametrize("plane", tc.PLANES)
def test_point_body_on_a_heavy_vertical_cable(plane):
    # Magnus order 4 on 256 sections: the change to 512 sections is below 1e-10 here.
    expected = _bessel_frequencies(1.0)
    assert expected.size == 5
    sys = _with(vacuum_system(L, T0, M, W / G0, inertia=(1e3, 1e3, 1e3, 0.0),
                              segments=256, in_plane="delaurier"),
                tc.PointBody(name="payload", position=SP, mass=MP))
    rs = tc.roots(sys, plane, region=(-0.05, 0.05, 0.01, 1.0))
    assert rs.certified and rs.count == 5
    np.testing.assert_allclose(_positive(rs), expected, rtol=1e-8)
    np.testing.assert_allclose(rs.roots.real, 0.0, atol=1e-9)


# ------------------------------------------------------------ a body of nothing

POINTS = np.array([0.02j, -0.01 + 0.05j, 0.1 + 0.3j, -0.3 + 2.0j, 1.5j])


@pytest.mark.parametrize("plane", tc.PLANES)
def test_body_of_nothing_is_the_plain_cable(plane):
    # A point body with no mass, buoyancy or drag at mid-cable: two pieces of 32 sections
    # each have the edges of the plain cable's 64, so chi'/chi agrees to rounding (the
    # equilibria differ by the integrator's tolerance, 1e-11).
    plain = tc.load_case("delaurier1972").replace("analysis.in_plane", "delaurier")
    half = plain.cable.length / 2
    split = plain.replace("cable.bodies", (tc.PointBody(name="nothing", position=half),))
    a = CharacteristicFunction(tc.linearize(plain).plane(plane), 64, 4)
    b = CharacteristicFunction(tc.linearize(split).plane(plane), 64, 4)
    assert [p.segments for p in b.chain.pieces] == [32, 32]
    np.testing.assert_allclose(b.log_derivative(POINTS), a.log_derivative(POINTS), rtol=1e-8)
    for s in POINTS[:2]:
        assert b.log_derivative_at(s) == pytest.approx(a.log_derivative_at(s), rel=1e-8)


def test_two_pieces_with_nothing_between_are_one_piece():
    # uniform taut string (no gravity, no fluid): cutting it anywhere changes nothing, as
    # segmentation invariance (MODEL.md 7f) says, with a junction in the cut
    base = vacuum_system(100.0, 1000.0, 10.0, 0.1, gravity=1e-9, inertia=(1, 1000, 1, 0),
                         segments=7, order=2)
    region = (-0.3, 0.3, 0.2, 7.0)
    reference = tc.roots(base, "lateral", region=region).roots
    cut = _with(base, tc.PointBody(name="cut", position=37.0))
    np.testing.assert_allclose(tc.roots(cut, "lateral", region=region).roots, reference,
                               rtol=1e-11)
