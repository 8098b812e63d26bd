"""Linearisation (tethercs.linear) against independent references.

References: the closed-form numbers of the model notes (section 7(e)), a Lagrangian model built
from energies with exact rotations, a nonlinear 6-DOF body on a rigid link linearised by finite
differences (tests/reference/lagrangian.py), and closed forms for the cable coefficients.

The equilibria here are stand-ins with the attributes of ``tethercs.Equilibrium``, solved in the
tests themselves (moment balance about the attachment point), so the linearisation is tested on
its own.
"""

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

import tethercs as tc
from tethercs.linear import CableLine, LinearModel, PlaneModel, linearize
from reference.lagrangian import (
    HangingBody,
    TetheredRigidBody,
    curve_aerodynamics,
    derivative_aerodynamics,
    quadratic_roots,
)


@dataclass(frozen=True)
class StandInEquilibrium:
    """The attributes of an equilibrium that the linearisation reads.

    ``profile(s) -> (tension, angle)`` describes the cable; by default it is straight with the
    top tension and angle throughout (a massless string).
    """

    system: tc.TetheredSystem
    tension_top: float
    angle_top: float
    trim_pitch: float
    buoyancy: float
    weight: float
    lift: float = 0.0
    drag: float = 0.0
    pitching_moment: float = 0.0
    density: float = 0.0
    dynamic_pressure: float = 0.0
    angle_of_attack: Optional[float] = None
    profile: Optional[Callable] = None
    tension_anchor: float = 0.0
    angle_anchor: float = 0.0
    height: float = 0.0
    altitude: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        if self.angle_of_attack is None:
            object.__setattr__(self, "angle_of_attack", self.trim_pitch)

    def cable_state(self, s):
        s = np.asarray(s, dtype=float)
        if self.profile is None:
            tension = np.full(s.shape, self.tension_top)
            angle = np.full(s.shape, self.angle_top)
        else:
            tension, angle = self.profile(s)
        return tension, angle, s * np.cos(angle), s * np.sin(angle)

    def density_along(self, s):
        return np.full(np.shape(s), self.system.environment.density)


def to_flight_frame(point, pitch):
    """Body-axes (x, z) -> flight frame (x, z), written out from the convention."""
    x, z = point
    return (x * math.cos(pitch) + z * math.sin(pitch), -x * math.sin(pitch) + z * math.cos(pitch))


def inertia_tensor(xx, yy, zz, xz):
    return np.array([[xx, 0.0, -xz], [0.0, yy, 0.0], [-xz, 0.0, zz]])


def generalized_eigenvalues(stiffness, mass):
    return np.sort(scipy.linalg.eigvals(stiffness, mass).real)


def with_string(plane_model, length):
    """The plane's stiffness with a massless string: y'/y = 1/L at the top."""
    stiffness = plane_model.K.copy()
    stiffness[0, 0] += plane_model.tension_top / length
    return stiffness


# ----------------------------------------------------------------------------------------------
# Calm hanging body, section 7(e)
# ----------------------------------------------------------------------------------------------

CALM = dict(mass=3.0, gravity=10.0, buoyancy=50.0, length=7.0, buoyancy_centre=(0.28, -0.8),
            inertia=dict(xx=2.0, yy=3.5, zz=3.1, xz=0.4))
BASE_ATTACHMENT = (0.7, 1.9)   # the numbers of section 7(e): trim pitch 0
PITCHED_ATTACHMENT = (-0.4, 1.9)  # trim pitch atan(22/78) = 15.75 deg


def calm_trim(attachment, buoyancy_centre, weight, buoyancy):
    """Trim pitch where weight and buoyancy have no moment about A (the string is vertical)."""
    def moment(pitch):
        xa = to_flight_frame(attachment, pitch)[0]
        xb = to_flight_frame(buoyancy_centre, pitch)[0]
        return buoyancy * (xb - xa) + weight * xa
    return brentq(moment, -math.pi / 2, math.pi / 2, xtol=1e-15)


def calm_equilibrium(attachment=BASE_ATTACHMENT, datum=0.0):
    """The 7(e) body, its body axes optionally turned by ``datum`` (nose up) from the given ones."""
    c = CALM
    attachment_b = to_flight_frame(attachment, -datum)  # coordinates in the turned axes
    buoyancy_b = to_flight_frame(c["buoyancy_centre"], -datum)
    rot = np.array([[math.cos(datum), math.sin(datum)], [-math.sin(datum), math.cos(datum)]])
    i = c["inertia"]
    tensor_xz = rot.T @ np.array([[i["xx"], -i["xz"]], [-i["xz"], i["zz"]]]) @ rot
    inertia = tc.Inertia(xx=tensor_xz[0, 0], yy=i["yy"], zz=tensor_xz[1, 1], xz=-tensor_xz[0, 1])
    body = tc.Body(mass=c["mass"], inertia=inertia, attachment=tc.Point(*attachment_b),
                   center_of_buoyancy=tc.Point(*buoyancy_b), buoyancy=c["buoyancy"])
    system = tc.TetheredSystem(
        cable=tc.Cable(length=c["length"], diameter=1e-3, mass_per_length=1e-9),
        body=body,
        environment=tc.Environment(fluid="constant", density=0.0, gravity=c["gravity"]))
    weight = c["mass"] * c["gravity"]
    pitch = calm_trim(attachment_b, buoyancy_b, weight, c["buoyancy"])
    return StandInEquilibrium(system=system, tension_top=c["buoyancy"] - weight,
                              angle_top=math.pi / 2, trim_pitch=pitch,
                              buoyancy=c["buoyancy"], weight=weight)


def hanging_reference(attachment):
    c = CALM
    return HangingBody(mass=c["mass"], inertia=inertia_tensor(**c["inertia"]),
                       attachment=[attachment[0], 0.0, attachment[1]],
                       buoyancy_centre=[c["buoyancy_centre"][0], 0.0, c["buoyancy_centre"][1]],
                       weight=c["mass"] * c["gravity"], buoyancy=c["buoyancy"],
                       length=c["length"])


def test_calm_hanging_body_published_frequencies():
    # Section 7(e) prints omega^2 to 6 decimals: 1e-6 relative (and 1e-9 absolute for the neutral
    # yaw about the vertical).
    eq = calm_equilibrium()
    assert eq.trim_pitch == pytest.approx(0.0, abs=1e-14)  # these numbers trim level
    model = linearize(eq)
    lon, lat = model.longitudinal, model.lateral
    np.testing.assert_allclose(generalized_eigenvalues(with_string(lon, 7.0), lon.M),
                               [0.835663, 17.886192], rtol=1e-6)
    np.testing.assert_allclose(generalized_eigenvalues(with_string(lat, 7.0), lat.M),
                               [0.0, 1.249299, 44.990215], rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("attachment", [BASE_ATTACHMENT, PITCHED_ATTACHMENT])
def test_calm_body_agrees_with_lagrangian(attachment):
    # The Lagrangian finds its own equilibrium; Hessians by Richardson-extrapolated central
    # differences are good to ~1e-9, so 1e-7 relative (1e-7 absolute for the neutral mode).
    eq = calm_equilibrium(attachment)
    reference = hanging_reference(attachment)
    mass, stiffness, q0 = reference.mass_stiffness()
    assert q0[1] == pytest.approx(eq.trim_pitch, abs=1e-9)
    if attachment == PITCHED_ATTACHMENT:
        assert eq.trim_pitch == pytest.approx(math.atan(22 / 78), abs=1e-12)
    coupling = np.ix_(reference.LONGITUDINAL, reference.LATERAL)
    assert np.abs(stiffness[coupling]).max() < 1e-7 and np.abs(mass[coupling]).max() < 1e-7
    model = linearize(eq)
    for plane, index in (("longitudinal", reference.LONGITUDINAL),
                         ("lateral", reference.LATERAL)):
        block = np.ix_(index, index)
        expected = generalized_eigenvalues(stiffness[block], mass[block])
        pm = model.plane(plane)
        np.testing.assert_allclose(generalized_eigenvalues(with_string(pm, 7.0), pm.M),
                                   expected, rtol=1e-7, atol=1e-7)


@pytest.mark.parametrize("attachment", [BASE_ATTACHMENT, PITCHED_ATTACHMENT])
def test_calm_longitudinal_closed_form(attachment):
    # Section 5, massless string, zero wind: M_lon = [[m, -m a_z], [-m a_z, Iyy + m |a|^2]],
    # K_lon = diag(T0/L, B (a_z - b_z) - W a_z) with a, b in F. Rounding only: 1e-12.
    eq = calm_equilibrium(attachment)
    ax, az = to_flight_frame(attachment, eq.trim_pitch)
    bz = to_flight_frame(CALM["buoyancy_centre"], eq.trim_pitch)[1]
    m, iyy, b, w = CALM["mass"], CALM["inertia"]["yy"], eq.buoyancy, eq.weight
    lon = linearize(eq).longitudinal
    np.testing.assert_allclose(lon.M, [[m, -m * az], [-m * az, iyy + m * (ax**2 + az**2)]],
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(with_string(lon, 7.0),
                               np.diag([eq.tension_top / 7.0, b * (az - bz) - w * az]),
                               rtol=1e-12, atol=1e-11)
    np.testing.assert_array_equal(lon.C, 0.0)


def test_body_axes_datum_does_not_matter():
    # Turning the body axes by 0.3 rad (and re-expressing points and inertia in them) moves the
    # trim pitch by the same angle and changes nothing physical: the matrices agree to rounding.
    plain = linearize(calm_equilibrium(PITCHED_ATTACHMENT))
    turned_eq = calm_equilibrium(PITCHED_ATTACHMENT, datum=0.3)
    assert turned_eq.trim_pitch == pytest.approx(math.atan(22 / 78) + 0.3, abs=1e-12)
    turned = linearize(turned_eq)
    for plane in ("longitudinal", "lateral"):
        for name in ("M", "K", "J"):
            np.testing.assert_allclose(getattr(turned.plane(plane), name),
                                       getattr(plain.plane(plane), name), atol=1e-12)


# ----------------------------------------------------------------------------------------------
# Windy body with aerodynamic derivatives, section 7(g)
# ----------------------------------------------------------------------------------------------

# The paper's derivatives (model notes, section 6) with its zeros filled by small values, so that
# every derivative has an effect.
DERIVATIVES = dict(
    C_xu=-0.05, C_xw=-0.070, C_xq=0.04, C_xa1=-0.24, C_xa3=0.015, C_x_alpha2=0.01,
    C_zu=0.03, C_zw=-1.967, C_zq=-1.037, C_za1=-0.02, C_za3=-1.32, C_z_alpha2=-0.03,
    C_mu=0.01, C_mw=-0.189, C_mq=-0.353, C_ma1=0.0156, C_ma3=0.121, C_m_alpha2=-0.089,
    C_Yv=-1.91, C_Yp=0.133, C_Yr=1.264, C_Ya2=-1.32, C_Y_alpha1=0.02, C_Y_alpha3=-0.03,
    C_lv=-0.090, C_lp=-0.096, C_lr=0.0271, C_la2=-0.086, C_l_alpha1=-0.006, C_l_alpha3=0.004,
    C_nv=0.117, C_np=-0.056, C_nr=-0.533, C_na2=-0.121, C_n_alpha1=0.005, C_n_alpha3=-0.089,
)
WINDY = dict(mass=30.0, gravity=9.81, buoyancy=330.0, length=25.0, speed=8.0, density=1.2,
             area=4.0, span=6.0, pitch=0.12, lift=0.4, drag=0.3,
             attachment=(0.9, 2.0), buoyancy_centre=(0.2, -0.4),
             inertia=dict(xx=20.0, yy=60.0, zz=55.0, xz=6.0))


def windy_trim(c, lift, drag):
    """Cable angle, top tension and the aerodynamic moment that trims the body at c['pitch'].

    Force balance gives the cable force ``(D, 0, L + B - W)`` on the body; the moment about the
    mass centre of buoyancy, cable and aerodynamics must vanish (y components, F frame).
    """
    weight = c["mass"] * c["gravity"]
    fx, fz = drag, lift + c["buoyancy"] - weight
    ax, az = to_flight_frame(c["attachment"], c["pitch"])
    bx = to_flight_frame(c["buoyancy_centre"], c["pitch"])[0]
    # (r x f)_y = r_z f_x - r_x f_z; buoyancy is (0, 0, -B) at b.
    moment = -(bx * c["buoyancy"]) - (az * fx - ax * fz)
    return math.atan2(fz, fx), math.hypot(fx, fz), moment, weight


def windy_body(c, **body):
    return tc.Body(mass=c["mass"], inertia=tc.Inertia(**c["inertia"]),
                   attachment=tc.Point(*c["attachment"]),
                   center_of_buoyancy=tc.Point(*c["buoyancy_centre"]), buoyancy=c["buoyancy"],
                   reference_length=c["span"], reference_area=c["area"], **body)


def windy_equilibrium(c, body, lift_coefficient, drag_coefficient, speed=None):
    speed = c["speed"] if speed is None else speed
    q = 0.5 * c["density"] * speed**2
    qs = q * c["area"]
    angle, tension, moment, weight = windy_trim(c, qs * lift_coefficient, qs * drag_coefficient)
    system = tc.TetheredSystem(
        cable=tc.Cable(length=c["length"], diameter=1e-3, mass_per_length=1e-9), body=body,
        environment=tc.Environment(wind_speed=speed, fluid="constant", density=c["density"],
                                   gravity=c["gravity"]))
    return StandInEquilibrium(
        system=system, tension_top=tension, angle_top=angle, trim_pitch=c["pitch"],
        buoyancy=c["buoyancy"], weight=weight, lift=qs * lift_coefficient,
        drag=qs * drag_coefficient, pitching_moment=moment, density=c["density"],
        dynamic_pressure=q)


def rigid_link_reference(c, eq, aerodynamics):
    return TetheredRigidBody(
        mass=c["mass"], inertia=inertia_tensor(**c["inertia"]),
        attachment=[c["attachment"][0], 0.0, c["attachment"][1]],
        buoyancy_centre=[c["buoyancy_centre"][0], 0.0, c["buoyancy_centre"][1]],
        weight=eq.weight, buoyancy=c["buoyancy"], length=c["length"], trim_pitch=c["pitch"],
        cable_angle=eq.angle_top, wind_speed=c["speed"], aerodynamics=aerodynamics)


def compare_with_rigid_link(model, reference, length, rtol):
    """M, C, K in the library's coordinates, and the roots, of both planes."""
    mass, damping, stiffness = reference.linear_matrices()
    residual = reference.residual(np.zeros(5), np.zeros(5), np.zeros(5))
    assert np.abs(residual).max() < 1e-10 * np.abs(stiffness).max()  # the trim is a trim
    coupling = np.ix_(reference.LONGITUDINAL, reference.LATERAL)
    for matrix in (mass, damping, stiffness):
        assert np.abs(matrix[coupling]).max() < 1e-8 * np.abs(matrix).max()
    zeta_per_alpha, y_per_beta = reference.attachment_motion()
    scales = {"longitudinal": [zeta_per_alpha, 1.0], "lateral": [y_per_beta, 1.0, 1.0]}
    for plane, index in (("longitudinal", reference.LONGITUDINAL),
                         ("lateral", reference.LATERAL)):
        pm = model.plane(plane)
        t = np.diag(scales[plane])
        block = np.ix_(index, index)
        mine = [t @ a @ t for a in (pm.M, pm.C, with_string(pm, length))]
        for ours, theirs in zip(mine, (mass[block], damping[block], stiffness[block])):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=rtol * np.abs(theirs).max())
        # A double root at zero (a neutral mode) moves as the square root of the matrix error:
        # roots are compared to 10 rtol times the largest root.
        expected = quadratic_roots(mass[block], damping[block], stiffness[block])
        np.testing.assert_allclose(quadratic_roots(*mine), expected, rtol=0,
                                   atol=10 * rtol * np.abs(expected).max())


@pytest.mark.parametrize("time_scale, reading, pressure", [
    ("half_length", "coefficient_only", "local"),
    ("length", "as_given", "fixed"),
])
def test_windy_body_agrees_with_nonlinear_rigid_link(time_scale, reading, pressure):
    # Central differences (h = 1e-5, Richardson) of the nonlinear residual: measured agreement
    # ~1e-11; asserted 1e-9 relative to each matrix's largest entry (and for the roots).
    c = WINDY
    body = windy_body(c, derivatives=tc.Derivatives(time_scale=time_scale, u_reading=reading,
                                                    **DERIVATIVES))
    eq = windy_equilibrium(c, body, c["lift"], c["drag"])
    assert 0.9 < eq.angle_top < 1.2  # a leaning cable (about 65 deg), not a vertical one
    qs = eq.dynamic_pressure * c["area"]
    trim = (-eq.drag / qs, -eq.lift / qs, eq.pitching_moment / (qs * c["span"]))
    aero = derivative_aerodynamics(
        DERIVATIVES, trim, density=c["density"], speed=c["speed"], area=c["area"],
        length=c["span"], time_scale={"half_length": 0.5, "length": 1.0}[time_scale],
        dynamic_pressure=pressure)
    model = linearize(eq)
    compare_with_rigid_link(model, rigid_link_reference(c, eq, aero), c["length"], 1e-9)
    assert model.time_scale == pytest.approx(
        {"half_length": 0.5, "length": 1.0}[time_scale] * c["span"] / c["speed"], rel=1e-15)


def test_static_curves_agree_with_quasi_static_reference():
    # Lift, drag and moment curves (no derivatives table): the linearisation derives
    # C_xw, C_zw, C_mw and the speed terms; the reference turns lift and drag with the relative
    # wind. Same tolerance as above.
    c = WINDY
    a0 = c["pitch"]
    lift = (c["lift"], 2.1, 0.7)   # polynomial in alpha - a0
    drag = (c["drag"], 0.35, 0.9)
    q = 0.5 * c["density"] * c["speed"] ** 2
    qs = q * c["area"]
    moment = windy_trim(c, qs * lift[0], qs * drag[0])[2]
    cm0 = moment / (qs * c["span"])
    pitching = (cm0, -0.25, 0.4)
    curves = tc.StaticAerodynamics(
        lift=tc.Curve(coefficients=lift, alpha_ref=a0),
        drag=tc.Curve(coefficients=drag, alpha_ref=a0),
        pitching_moment=tc.Curve(coefficients=pitching, alpha_ref=a0))
    eq = windy_equilibrium(c, windy_body(c, aerodynamics=curves), lift[0], drag[0])
    assert eq.pitching_moment == pytest.approx(cm0 * qs * c["span"], rel=1e-14)

    def poly(coefficients):
        return lambda alpha: sum(k * (alpha - a0) ** n for n, k in enumerate(coefficients))
    aero = curve_aerodynamics(poly(lift), poly(drag), poly(pitching), a0, density=c["density"],
                              area=c["area"], length=c["span"])
    compare_with_rigid_link(linearize(eq), rigid_link_reference(c, eq, aero), c["length"], 1e-9)


def windy_derivative_model(reading, speed=None):
    c = WINDY
    body = windy_body(c, derivatives=tc.Derivatives(u_reading=reading, **DERIVATIVES))
    return linearize(windy_equilibrium(c, body, c["lift"], c["drag"], speed=speed))


def test_speed_derivative_readings_differ_by_twice_the_trim_coefficients():
    # "coefficient_only" adds q S (2 C_0)/U to X_u, Z_u, M_u: 2 X0/U = -2 D0/U, -2 L0/U,
    # 2 M0/U. They enter C6 (force per velocity) with a minus sign, in column u = x'.
    # Nothing else changes. Rounding only.
    given = windy_derivative_model("as_given")
    coefficient = windy_derivative_model("coefficient_only")
    eq, speed = given.equilibrium, WINDY["speed"]
    expected = np.zeros((6, 6))
    expected[[0, 2, 4], 0] = [2 * eq.drag / speed, 2 * eq.lift / speed,
                              -2 * eq.pitching_moment / speed]
    difference = coefficient.longitudinal.C6 - given.longitudinal.C6
    np.testing.assert_allclose(difference, expected, rtol=1e-12, atol=1e-12)
    for name in ("M6", "K6"):
        np.testing.assert_array_equal(getattr(coefficient.lateral, name),
                                      getattr(given.lateral, name))


def test_calm_air_with_derivatives_keeps_added_mass_and_never_divides_by_zero():
    # U = 0: velocity and rate derivatives vanish, acceleration derivatives stay:
    # X_u' = rho S b C_xa1/4, M_q' = rho S b^3 C_m_alpha2/8, Y_v' = rho S b C_Ya2/4 (t* = b/2U).
    c = WINDY
    with np.errstate(all="raise"):
        model = windy_derivative_model("coefficient_only", speed=0.0)
    assert model.time_scale is None
    rho, s, b = c["density"], c["area"], c["span"]
    m6 = model.longitudinal.M6
    iyy = c["inertia"]["yy"]
    assert m6[0, 0] == pytest.approx(c["mass"] - rho * s * b * DERIVATIVES["C_xa1"] / 4, rel=1e-14)
    assert m6[1, 1] == pytest.approx(c["mass"] - rho * s * b * DERIVATIVES["C_Ya2"] / 4, rel=1e-14)
    assert m6[4, 4] == pytest.approx(iyy - rho * s * b**3 * DERIVATIVES["C_m_alpha2"] / 8,
                                     rel=1e-14)
    assert m6[4, 0] == pytest.approx(-rho * s * b**2 * DERIVATIVES["C_ma1"] / 4, rel=1e-14)
    np.testing.assert_array_equal(model.aerodynamics.velocity, 0.0)
    np.testing.assert_array_equal(model.longitudinal.C6, 0.0)
    assert np.all(np.isfinite(model.lateral.K))


def test_added_mass_with_length_time_scale():
    # t* = b/U: the acceleration scales are q S t*/U = rho S b/2 and q S t*^2 b = rho S b^3/2.
    c = WINDY
    body = windy_body(c, derivatives=tc.Derivatives(time_scale="length", **DERIVATIVES))
    m6 = linearize(windy_equilibrium(c, body, c["lift"], c["drag"])).longitudinal.M6
    rho, s, b = c["density"], c["area"], c["span"]
    assert m6[2, 2] == pytest.approx(c["mass"] - rho * s * b * DERIVATIVES["C_za3"] / 2, rel=1e-14)
    assert m6[4, 4] == pytest.approx(c["inertia"]["yy"] - rho * s * b**3
                                     * DERIVATIVES["C_m_alpha2"] / 2, rel=1e-14)


# ----------------------------------------------------------------------------------------------
# Structure of the model objects
# ----------------------------------------------------------------------------------------------

def test_plane_coordinates_keep_the_attachment_on_the_cable_normal():
    # Every column of J moves A normal to the cable; the first moves it by one unit along n0 (or
    # y), the others are rotations about A.
    model = windy_derivative_model("coefficient_only")
    eq = model.equilibrium
    ax, az = to_flight_frame(WINDY["attachment"], eq.trim_pitch)
    r_a = np.array([ax, 0.0, az])
    tau0 = np.array([-math.cos(eq.angle_top), 0.0, -math.sin(eq.angle_top)])
    n0 = np.array([math.sin(eq.angle_top), 0.0, -math.cos(eq.angle_top)])
    first = {"longitudinal": n0, "lateral": np.array([0.0, 1.0, 0.0])}
    for plane in ("longitudinal", "lateral"):
        j = model.plane(plane).J
        attach = j[:3] + np.cross(j[3:].T, r_a).T  # d_A = d + eps x r_A
        np.testing.assert_allclose(tau0 @ attach, 0.0, atol=1e-15)
        np.testing.assert_allclose(attach[:, 0], first[plane], atol=1e-15)
        np.testing.assert_allclose(attach[:, 1:], 0.0, atol=1e-15)
    assert model.longitudinal.coordinates == ("zeta_A", "theta")
    assert model.lateral.coordinates == ("y_A", "phi", "psi")


def test_end_matrix_adds_the_cable_to_the_first_coordinate():
    pm = windy_derivative_model("coefficient_only").lateral
    sigma = np.array([0.3 + 1.1j, -0.2 + 0.0j])
    cable = np.array([0.04 - 0.01j, 0.05 + 0.0j])
    out = pm.end_matrix(sigma, cable)
    assert out.shape == (2, 3, 3)
    for k in range(2):
        expected = pm.M * sigma[k] ** 2 + pm.C * sigma[k] + pm.K
        expected[0, 0] += pm.tension_top * cable[k]
        np.testing.assert_allclose(out[k], expected, rtol=1e-15)


def test_model_objects_are_immutable_and_named():
    model = windy_derivative_model("coefficient_only")
    assert isinstance(model, LinearModel) and isinstance(model.lateral, PlaneModel)
    with pytest.raises(ValueError):
        model.longitudinal.M[0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.lateral = None
    assert model.plane("lateral") is model.lateral


@pytest.mark.parametrize("name", ["Longitudinal", "vertical", "", None])
def test_bad_plane_name(name):
    model = linearize(calm_equilibrium())
    with pytest.raises(tc.CaseError) as info:
        model.plane(name)
    assert info.value.field == "plane" and info.value.value == name
    assert "longitudinal" in info.value.allowed


def test_linearize_rejects_other_objects():
    with pytest.raises(TypeError):
        linearize(42)


# ----------------------------------------------------------------------------------------------
# Cable line coefficients
# ----------------------------------------------------------------------------------------------

def heavy_cable_equilibrium(t0=6000.0, length=1200.0, rho_c=0.25, gravity=9.81):
    """A vertical heavy cable in vacuum: T = T0 - w (L - s)."""
    cable = tc.Cable(length=length, diameter=0.01, mass_per_length=rho_c)
    body = tc.Body(mass=10.0, inertia=tc.Inertia(xx=1.0, yy=1.0, zz=1.0),
                   attachment=tc.Point(0.0, 0.5), buoyancy=t0 + 10.0 * gravity)
    system = tc.TetheredSystem(cable=cable, body=body, environment=tc.Environment(
        fluid="constant", density=0.0, gravity=gravity))
    w = rho_c * gravity

    def profile(s):
        return t0 - w * (length - s), np.full(np.shape(s), math.pi / 2)
    return StandInEquilibrium(system=system, tension_top=t0, angle_top=math.pi / 2,
                              trim_pitch=0.0, buoyancy=body.buoyancy, weight=10.0 * gravity,
                              profile=profile), w


def test_vertical_heavy_cable_in_vacuum():
    # T = T0 - w (L - s), G = w, c = 0, m = rho_c; travel time
    # int sqrt(m/T) ds = 2 sqrt(m) (sqrt(T0) - sqrt(T0 - w L))/w; no fluid, no decay.
    eq, w = heavy_cable_equilibrium()
    s = np.linspace(0.0, 1200.0, 7)
    for plane in ("longitudinal", "lateral"):
        line = linearize(eq).plane(plane).cable
        tension, gradient, mass, damping = line.coefficients(s)
        np.testing.assert_allclose(tension, 6000.0 - w * (1200.0 - s), rtol=1e-15)
        np.testing.assert_allclose(gradient, w, rtol=1e-15)
        np.testing.assert_allclose(mass, 0.25, rtol=1e-15)
        np.testing.assert_array_equal(damping, 0.0)
        expected = 2 * math.sqrt(0.25) * (math.sqrt(6000.0) - math.sqrt(6000.0 - w * 1200.0)) / w
        assert line.travel_time == pytest.approx(expected, rel=1e-13)
        assert line.asymptote == 0.0
        assert line.length == 1200.0 and line.tension_top == 6000.0


WATER = dict(density=1025.0, speed=1.5, diameter=0.02, rho_c=0.9, k=1.2, ca0=0.01,
             gravity=9.81, length=300.0, tension=20000.0, angle=1.2)


def towed_cable_equilibrium(c=WATER):
    """A cable in a current, its statics integrated here (model notes, section 2) from the top."""
    cable = tc.Cable(length=c["length"], diameter=c["diameter"], mass_per_length=c["rho_c"],
                     normal_drag_coefficient=c["k"], tangential_drag_coefficient=c["ca0"])
    body = tc.Body(mass=10.0, inertia=tc.Inertia(xx=1.0, yy=1.0, zz=1.0),
                   attachment=tc.Point(0.0, 0.5), buoyancy=4000.0)
    system = tc.TetheredSystem(cable=cable, body=body, environment=tc.Environment(
        wind_speed=c["speed"], fluid="constant", density=c["density"], gravity=c["gravity"]))
    q = 0.5 * c["density"] * c["speed"] ** 2
    w = (c["rho_c"] - c["density"] * math.pi * c["diameter"] ** 2 / 4) * c["gravity"]

    def statics(s, y):
        tension, phi = y
        friction = q * c["diameter"] * c["ca0"] * math.cos(phi) * abs(math.cos(phi))
        return [w * math.sin(phi) - friction,
                (w * math.cos(phi) + q * c["diameter"] * c["k"] * math.sin(phi)
                 * abs(math.sin(phi))) / tension]
    sol = solve_ivp(statics, (c["length"], 0.0), [c["tension"], c["angle"]], method="DOP853",
                    rtol=1e-13, atol=1e-12, dense_output=True)

    def profile(s):
        s = np.asarray(s, dtype=float)
        tension, angle = sol.sol(s.ravel())
        return tension.reshape(s.shape), angle.reshape(s.shape)
    eq = StandInEquilibrium(system=system, tension_top=c["tension"], angle_top=c["angle"],
                            trim_pitch=0.0, buoyancy=4000.0, weight=98.1,
                            density=c["density"], dynamic_pressure=q, profile=profile)
    return eq, w, q


def test_gradient_coefficient_is_the_unsubstituted_form():
    # Section 3 before substituting the statics: G = T' + F_t - c U cos(phi) with the in-plane
    # c = c_N or the lateral c_N/2. T' by central differences of the integrated profile
    # (h = 0.5 m: ~1e-9 relative); the coefficients' closed-form m and c_N independently.
    c = WATER
    eq, w, q = towed_cable_equilibrium()
    s = np.linspace(5.0, 295.0, 9)
    tension, angle = eq.profile(s)
    h = 0.5
    slope = (eq.profile(s + h)[0] - eq.profile(s - h)[0]) / (2 * h)
    friction = q * c["diameter"] * c["ca0"] * np.cos(angle) ** 2
    drag = c["density"] * c["diameter"] * c["k"] * c["speed"] * np.sin(angle)
    virtual_mass = c["rho_c"] + c["density"] * math.pi * c["diameter"] ** 2 / 4
    model = linearize(eq)
    for plane, share in (("longitudinal", 1.0), ("lateral", 0.5)):
        t, g, m, damping = model.plane(plane).cable.coefficients(s)
        np.testing.assert_allclose(t, tension, rtol=1e-15)
        np.testing.assert_allclose(damping, share * drag, rtol=1e-13)
        np.testing.assert_allclose(m, virtual_mass, rtol=1e-14)
        expected = slope + friction - share * drag * c["speed"] * np.cos(angle)
        np.testing.assert_allclose(g, expected, rtol=1e-7, atol=1e-7 * np.abs(expected).max())


def test_asymptote_is_the_travel_time_weighted_decay_rate():
    # Against adaptive quadrature of the defining integrals (1e-10 relative). A uniform cable
    # (straight, constant tension) sits exactly at -c/(2m).
    c = WATER
    eq, w, q = towed_cable_equilibrium()
    virtual_mass = c["rho_c"] + c["density"] * math.pi * c["diameter"] ** 2 / 4
    model = linearize(eq)
    for plane, share in (("longitudinal", 1.0), ("lateral", 0.5)):
        def slowness(s):
            return math.sqrt(virtual_mass / float(eq.profile(s)[0]))

        def weighted_rate(s):
            rate = share * c["density"] * c["diameter"] * c["k"] * c["speed"] \
                * math.sin(float(eq.profile(s)[1])) / (2 * virtual_mass)
            return slowness(s) * rate
        travel = quad(slowness, 0.0, c["length"], epsabs=0, epsrel=1e-12)[0]
        numerator = quad(weighted_rate, 0.0, c["length"], epsabs=0, epsrel=1e-12)[0]
        line = model.plane(plane).cable
        assert line.travel_time == pytest.approx(travel, rel=1e-10)
        assert line.asymptote == pytest.approx(-numerator / travel, rel=1e-10)

    uniform = dataclasses.replace(eq, profile=None)
    line = linearize(uniform).longitudinal.cable
    decay = c["density"] * c["diameter"] * c["k"] * c["speed"] * math.sin(c["angle"])
    assert line.asymptote == pytest.approx(-decay / (2 * virtual_mass), rel=1e-13)
    assert linearize(uniform).lateral.cable.asymptote == pytest.approx(
        -decay / (4 * virtual_mass), rel=1e-13)


def test_cable_coefficients_are_vectorised_over_any_shape():
    eq, w, q = towed_cable_equilibrium()
    line = linearize(eq).longitudinal.cable
    s = np.linspace(0.0, 300.0, 12).reshape(3, 4)
    out = line.coefficients(s)
    assert all(a.shape == (3, 4) for a in out)
    flat = line.coefficients(s.ravel())
    for a, b in zip(out, flat):
        np.testing.assert_array_equal(a.ravel(), b)
    assert isinstance(line, CableLine)


# ----------------------------------------------------------------------------------------------
# With the library's own equilibrium, when it is present
# ----------------------------------------------------------------------------------------------

def test_taut_string_system_with_library_equilibrium():
    # A point-like body on a light vertical cable in vacuum (tests/conftest.py): the body hangs
    # level from A directly below the mass centre, so section 5 gives M_lon = [[m, -m a_z],
    # [-m a_z, Iyy + m a_z^2]], K_lon[1, 1] = (B - W) a_z = T0 a_z. The equilibrium solver's
    # tolerance bounds the agreement (1e-8).
    pytest.importorskip("tethercs.equilibrium")
    from systems import taut_string_system

    system = taut_string_system(length=100.0, tension=1000.0, mass=10.0)
    model = linearize(system)
    lon = model.longitudinal
    assert model.equilibrium.tension_top == pytest.approx(1000.0, rel=1e-8)
    np.testing.assert_allclose(lon.M, [[10.0, -5.0], [-5.0, 1.0 + 2.5]], rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(lon.K, np.diag([0.0, 1000.0 * 0.5]), rtol=1e-8, atol=1e-6)
    tension = lon.cable.coefficients(np.array([0.0, 100.0]))[0]
    w = 0.1 * 9.80665
    np.testing.assert_allclose(tension, [1000.0 - 100.0 * w, 1000.0], rtol=1e-8)
