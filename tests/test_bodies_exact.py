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
from systems import (G0, PENDULUM_LOWER, double_pendulum_lagrangian,
                     double_pendulum_system, vacuum_system)
from tethercs.theories import theory_for

LBF, FT, SLUG = 4.4482216152605, 0.3048, 14.593902937206364


def _with(sys, *bodies):
    return dataclasses.replace(sys, cable=dataclasses.replace(sys.cable, bodies=tuple(bodies)))


def _positive(rs):
    return np.sort(rs.roots.imag[rs.roots.imag > 0])


# ------------------------------------------------------------ a point body on a heavy cable

T0, W, L, M = 1378 * LBF, 0.199801 * LBF / FT, 4000 * FT, 386.5 * SLUG
MP, SP = 100.0, 0.4 * L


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


@pytest.mark.parametrize("plane, in_plane", [("lateral", "delaurier"),
                                             ("longitudinal", "delaurier"),
                                             ("longitudinal", "coupled")])
def test_point_body_on_a_heavy_vertical_cable(plane, in_plane):
    # Magnus order 4 on 128 sections: the change to 256 sections is below 1e-9 here. The
    # straight cable has no curvature: both theories are exact.
    expected = _bessel_frequencies(1.0)
    assert expected.size == 4
    sys = _with(vacuum_system(L, T0, M, W / G0, inertia=(1e3, 1e3, 1e3, 0.0),
                              segments=128, in_plane=in_plane),
                tc.PointBody(name="payload", position=SP, mass=MP))
    rs = tc.roots(sys, plane, region=(-0.05, 0.05, 0.01, 1.0))
    assert rs.certified and rs.count == 4
    np.testing.assert_allclose(_positive(rs), expected, rtol=1e-8)
    np.testing.assert_allclose(rs.roots.real, 0.0, atol=1e-9)


# ------------------------------------------------------------ a body of nothing

POINTS = np.array([0.02j, -0.01 + 0.05j, 0.1 + 0.3j, -0.3 + 2.0j, 1.5j])


@pytest.mark.parametrize("plane, in_plane", [("lateral", "delaurier"),
                                             ("longitudinal", "delaurier"),
                                             ("longitudinal", "coupled")])
def test_body_of_nothing_is_the_plain_cable(plane, in_plane):
    # A point body with no mass, buoyancy or drag at mid-cable: two pieces of 32 sections
    # each have the edges of the plain cable's 64, so chi'/chi agrees to rounding (the
    # equilibria differ by the integrator's tolerance, 1e-11).
    plain = tc.load_case("delaurier1972").replace("analysis.in_plane", in_plane)
    half = plain.cable.length / 2
    split = plain.replace("cable.bodies", (tc.PointBody(name="nothing", position=half),))
    theory = theory_for(plain, plane)
    a = theory.function(tc.linearize(plain).plane(plane), 64, 4)
    b = theory.function(tc.linearize(split).plane(plane), 64, 4)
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


# ------------------------------------------------------------ the double pendulum

pytest.importorskip("sympy")  # a test extra (the Lagrangian's derivation)
LOWER = PENDULUM_LOWER
_lagrangian_model, _pendulum_system = double_pendulum_lagrangian, double_pendulum_system


@pytest.fixture(scope="module")
def lagrangian():
    return _lagrangian_model()


def test_double_pendulum_trim(lagrangian):
    (pitch_lower, pitch_top), _, _ = lagrangian
    eq = _pendulum_system().equilibrium()
    assert eq.bodies[0].pitch == pytest.approx(pitch_lower, abs=1e-10)
    assert eq.trim_pitch == pytest.approx(pitch_top, abs=1e-10)
    assert abs(pitch_lower) > 0.05 and abs(pitch_top) > 0.05  # a real trim, not level


@pytest.mark.parametrize("plane", tc.PLANES)
def test_double_pendulum_frequencies(lagrangian, plane):
    # massless strings (1e-14 kg/m): the cable's own modes are far away; each nonzero
    # Lagrangian frequency is a root, to the root finder's 1e-8 (the plane: the coupled
    # theory, the one that lets the lower body's pitch move the string above it along itself)
    _, frequencies, _ = lagrangian
    squares = frequencies[plane]
    omega = np.sqrt(squares[squares > 1e-9])
    # laterally two motions are free: the top body's yaw about its string, and the whole
    # system's turn about the vertical through the anchor
    assert omega.size == 4
    rs = tc.roots(_pendulum_system(), plane,
                  region=(-0.5, 0.5, 0.5 * omega.min(), 1.2 * omega.max()))
    assert rs.certified
    np.testing.assert_allclose(_positive(rs), omega, rtol=1e-8)
    np.testing.assert_allclose(rs.roots.real, 0.0, atol=1e-8 * omega.max())


def test_the_papers_theory_refuses_a_rigid_body_in_the_plane():
    sys = _pendulum_system().replace("analysis.in_plane", "delaurier")
    with pytest.raises(tc.CaseError, match="analysis.in_plane.*'lower'.*along its own length"):
        tc.characteristic(sys, "longitudinal")
    assert tc.characteristic(sys, "lateral") is not None


def test_default_region_holds_a_rigid_body_mode_beyond_the_top_bodys():
    # a small lower body (a hundredth of the inertia) of the pendulum: its pitch about the
    # string (18 rad/s, the Lagrangian's) is above every scale of the top body and, on a real
    # 0.5 kg/m string, of the cable; the default region is sized from the bodies' own modes
    # held by their strings too, which bound it from above (the lower attachment held along
    # its cable: stiffer than the pendulum, where the whole cable above moves with it)
    from tethercs.exact import massless_string_eigenvalues, physical_scales
    from tethercs.junctions import junction_eigenvalues
    from tethercs.roots import default_region

    small = dict(LOWER, inertia=(0.015, 0.025, 0.022, 0.003))
    _, frequencies, _ = _lagrangian_model(small)
    pitch = math.sqrt(frequencies["longitudinal"].max())
    massless = tc.linearize(_pendulum_system(small)).plane("longitudinal")
    estimate = np.abs(junction_eigenvalues(massless).imag).max()
    assert pitch <= estimate < 2.0 * pitch
    pm = tc.linearize(_pendulum_system(small).replace("cable.mass_per_length", 0.5)).plane(
        "longitudinal")
    assert np.abs(massless_string_eigenvalues(pm).imag).max() < 0.5 * pitch
    assert 3.5 * physical_scales(pm)["cable_mode"] < pitch
    assert default_region(pm)[3] > 1.2 * np.abs(junction_eigenvalues(pm).imag).max()


# ------------------------------------------------------------ the top body's response

def _bessel_stiffness(omega):
    """T0 y'(L)/y(L) of the heavy vertical cable with the point body (the Bessel solution
    through the junction), for the response of a top body on it."""
    upper0 = T0 - W * L
    lower0 = upper0 - MP * G0

    def basis(r):
        z, dz = 2 * omega * math.sqrt(r / G0), omega / math.sqrt(G0 * r)
        return np.array([j0(z), y0(z)]), np.array([-j1(z) * dz, -y1(z) * dz])

    anchor, _ = basis(lower0 / W)
    below = np.array([anchor[1], -anchor[0]])  # Y(0) = 0
    f, df = basis(SP + lower0 / W)
    y, slope = f @ below, df @ below
    slope_above = ((lower0 + W * SP) * slope - MP * omega**2 * y) / (upper0 + W * SP)
    fa, dfa = basis(SP + upper0 / W)
    above = np.linalg.solve(np.array([fa, dfa]), np.array([y, slope_above]))
    ft, dft = basis(L + upper0 / W)
    return T0 * (dft @ above) / (ft @ above)


def test_top_body_response_through_a_point_body():
    # the top body's attachment is its mass centre: y_A / F_y = 1 / (T0 W(i w) - m w^2)
    sys = _with(vacuum_system(L, T0, M, W / G0, inertia=(1e3, 1e3, 1e3, 0.0), segments=256),
                tc.PointBody(name="payload", position=SP, mass=MP))
    omega = np.array([0.01, 0.05, 0.12, 0.3, 0.45])
    H = tc.frequency_response(sys, omega, "lateral", inputs="F_y", outputs="y_A")
    expected = [1.0 / (_bessel_stiffness(w) - M * w**2) for w in omega]
    np.testing.assert_allclose(np.asarray(H.frdata)[0, 0], expected, rtol=1e-7)


def test_response_of_a_body_of_nothing_is_the_plain_one():
    plain = tc.load_case("delaurier1972")
    split = plain.replace("cable.bodies", (tc.PointBody(name="nothing", position=600.0),))
    omega = np.array([0.005, 0.02, 0.1])
    for plane, inputs, outputs in (("lateral", ["F_y", "M_z", "v_gust", "y_anchor"],
                                    ["psi", "y_A", "cable_angle_anchor"]),
                                   ("longitudinal", ["F_x", "M_y", "w_gust", "x_anchor"],
                                    ["theta", "zeta_A", "cable_angle_anchor"])):
        a = tc.frequency_response(plain, omega, plane, inputs=inputs, outputs=outputs)
        b = tc.frequency_response(split, omega, plane, inputs=inputs, outputs=outputs)
        np.testing.assert_allclose(np.asarray(b.frdata), np.asarray(a.frdata), rtol=1e-6)


def test_top_body_response_with_a_rigid_body_laterally():
    # the lateral double pendulum: the response's poles are the certified roots (the
    # response blows up toward them along the imaginary axis, as 1/|omega - root|)
    sys = _pendulum_system()
    rs = tc.roots(sys, "lateral", region=(-0.5, 0.5, 0.5, 9.0))
    root = _positive(rs)[0]
    omega = root * (1.0 + np.array([1e-3, 1e-4]))
    H = tc.frequency_response(sys, omega, "lateral", inputs="F_y", outputs="y_A")
    gain = np.abs(np.asarray(H.frdata)[0, 0])
    assert gain[1] / gain[0] == pytest.approx(10.0, rel=2e-2)


def _lagrangian_response(lagrangian, s, plane_coordinates, rows):
    """``C (M s^2 + K)^-1 C^T`` of the double pendulum: ``rows`` are (body, kind, axis) with
    kind "cm" (a force at the mass centre and its displacement along F's axis x 0, y 1, z 2)
    or "rot" (a moment about F's axis and the small rotation about it: the Lagrangian's
    rotation in body axes turned into F by the body's trim pitch)."""
    pitches, _, (Mq, K, maps) = lagrangian
    to_f = np.array([-1.0, 1.0, -1.0])  # world (X, Y, Z up) to F (x = -X, z = -Z)

    def turned(body):
        c, s = math.cos(pitches[body == "top"]), math.sin(pitches[body == "top"])
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]) @ maps[body][1]

    C = np.array([to_f[axis] * maps[body][0][axis] if kind == "cm" else turned(body)[axis]
                  for body, kind, axis in rows])[:, plane_coordinates]
    i = plane_coordinates
    return np.array([C @ np.linalg.solve(Mq[np.ix_(i, i)] * x * x + K[np.ix_(i, i)], C.T)
                     for x in s])


_FORCED = {  # Lagrangian coordinates, rows, and tethercs's signals (inputs, conjugate outputs)
    "longitudinal": ([0, 3, 5, 8], [("cm", 0), ("cm", 2), ("rot", 1)],
                     [("F_x", "x_cm"), ("F_z", "z_cm"), ("M_y", "theta")]),
    "lateral": ([1, 2, 4, 6, 7, 9], [("cm", 1), ("rot", 0), ("rot", 2)],
                [("F_y", "y_cm"), ("M_x", "phi"), ("M_z", "psi")]),
}


@pytest.mark.parametrize("plane", tc.PLANES)
def test_double_pendulum_forced(lagrangian, plane):
    # every body's forces and moments to every body's displacements and rotations (the
    # rigid body's own signals; in the plane the coupled theory) against the Lagrangian's
    # forced response: 3e-14 measured in both planes (round-off; the strings' 1e-14 kg/m)
    coordinates, kinds, signals = _FORCED[plane]
    s = np.array([0.3j, 1.7j, 0.2 + 1.1j])
    rows = [(body, kind, axis) for body in ("lower", "top") for kind, axis in kinds]
    reference = _lagrangian_response(lagrangian, s, coordinates, rows)
    names = [(f"lower_{i}", f"lower_{o}") for i, o in signals] + signals
    G = tc.transfer(_pendulum_system(), plane, inputs=[i for i, _ in names],
                    outputs=[o for _, o in names], tolerance=1e-10)
    H = np.moveaxis(G(s), -1, 0)
    scale = np.abs(reference).max(axis=(1, 2))[:, None, None]
    np.testing.assert_array_less(np.abs(H - reference) / scale, 1e-10)
