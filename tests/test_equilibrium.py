"""Static equilibrium: closed-form cables, the paper's case, trim balances and every failure."""

import dataclasses
import json
import math

import matplotlib
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import tethercs as tc
from systems import taut_string_system

matplotlib.use("Agg")

G = 9.80665
LBF, FT = 4.4482216152605, 0.3048
INSIDE = np.linspace(0.0, 1.0, 37) ** 1.5  # arc-length fractions, off the profile grid


def body_with_aero(*, mass=20.0, buoyancy=None, volume=None, lift=(), drag=(), moment=(),
                   alpha_ref=0.0, attachment=(0.0, 0.5), center_of_buoyancy=(0.0, 0.0),
                   area=10.0, length=5.0):
    """A body with polynomial static curves (coefficients in powers of alpha - alpha_ref)."""
    aero = tc.StaticAerodynamics(
        lift=tc.Curve(coefficients=lift, alpha_ref=alpha_ref),
        drag=tc.Curve(coefficients=drag, alpha_ref=alpha_ref),
        pitching_moment=tc.Curve(coefficients=moment, alpha_ref=alpha_ref))
    return tc.Body(mass=mass, inertia=tc.Inertia(xx=1.0, yy=2.0, zz=2.0),
                   attachment=tc.Point(*attachment),
                   center_of_buoyancy=tc.Point(*center_of_buoyancy), buoyancy=buoyancy,
                   volume=volume, reference_area=area, reference_length=length,
                   aerodynamics=aero)


def system(cable, body, *, wind=0.0, density=1.225, **environment):
    env = (tc.Environment(wind_speed=wind, fluid="isa", **environment) if density == "isa"
           else tc.Environment(wind_speed=wind, fluid="constant", density=density,
                               **environment))
    return tc.TetheredSystem(cable=cable, body=body, environment=env)


def arc(eq):
    return INSIDE * eq.system.cable.length


# --- closed-form cables ------------------------------------------------------------------------


def test_vertical_heavy_cable_in_vacuum_is_linear_in_tension():
    # U = 0, no aerodynamics: phi = 90 deg everywhere and T = T0 - w (L - s) exactly.
    sys = taut_string_system(length=150.0, tension=800.0, mass=10.0, mass_per_length=0.4)
    eq = sys.equilibrium()
    w, L = 0.4 * G, 150.0
    s = arc(eq)
    tension, angle, x, z = eq.profile.cable_state(s)
    # tolerance: DOP853 at rtol 1e-11 on an exactly linear solution
    np.testing.assert_allclose(tension, 800.0 - w * (L - s), rtol=1e-11)
    np.testing.assert_allclose(angle, math.pi / 2, rtol=1e-13)
    np.testing.assert_allclose(z, s, rtol=0, atol=1e-10 * L)
    np.testing.assert_allclose(x, 0.0, atol=1e-10 * L)
    assert eq.tension_top == pytest.approx(800.0, rel=1e-13)
    assert eq.tension_anchor == pytest.approx(800.0 - w * L, rel=1e-11)
    assert eq.height == pytest.approx(L, rel=1e-11) and eq.iterations == 1
    assert eq.trim_pitch == pytest.approx(0.0, abs=1e-15)
    assert eq.offset == pytest.approx(0.0, abs=1e-9)


def test_wind_on_the_body_only_gives_the_exact_catenary():
    # No cable drag (K = C_a0 = 0): the cable is a catenary with H = D0, V(s) = N - w (L - s).
    rho, U, L, d, rho_c = 1.225, 10.0, 200.0, 0.004, 0.5
    cable = tc.Cable(length=L, diameter=d, mass_per_length=rho_c, normal_drag_coefficient=0.0,
                     tangential_drag_coefficient=0.0)
    mass, buoyancy, cl, cd = 20.0, 1390.0, 0.5, 1.2
    eq = system(cable, body_with_aero(mass=mass, buoyancy=buoyancy, lift=(cl,), drag=(cd,)),
                wind=U, density=rho).equilibrium()
    q = 0.5 * rho * U**2
    H, N = q * 10.0 * cd, q * 10.0 * cl + buoyancy - mass * G
    w = (rho_c - rho * math.pi * d**2 / 4) * G  # cable weight less its air buoyancy
    s = arc(eq)
    V, V0 = N - w * (L - s), N - w * L
    tension, angle, x, z = eq.profile.cable_state(s)
    # tolerance 1e-9: solver rtol 1e-11, a few hundred steps of accumulation, well inside the
    # brief's 1e-8
    np.testing.assert_allclose(tension, np.hypot(H, V), rtol=1e-9)
    np.testing.assert_allclose(angle, np.arctan2(V, H), rtol=1e-9)
    np.testing.assert_allclose(x, H / w * (np.arcsinh(V / H) - np.arcsinh(V0 / H)),
                               rtol=1e-9, atol=1e-9 * L)
    np.testing.assert_allclose(z, (np.hypot(H, V) - math.hypot(H, V0)) / w, rtol=1e-9,
                               atol=1e-9 * L)
    assert eq.tension_anchor == pytest.approx(math.hypot(H, V0), rel=1e-9)
    assert eq.drag == pytest.approx(H, rel=1e-14) and eq.lift == pytest.approx(q * 10 * cl)
    # attachment below the mass centre, no moments: the body leans until the cable line passes
    # through the mass centre, tan(theta) = D0 / N
    assert eq.trim_pitch == pytest.approx(math.atan2(H, N), rel=1e-12)


def test_weightless_cable_with_normal_drag_has_constant_tension():
    # Neutrally buoyant cable (w = 0) and C_a0 = 0: T is constant and
    # cot(phi(s)) = cot(phi_L) + q d K (L - s) / T.
    rho, U, L, d, K = 1000.0, 0.5, 100.0, 0.01, 1.2
    cable = tc.Cable(length=L, diameter=d, mass_per_length=rho * (math.pi * d**2 / 4),
                     normal_drag_coefficient=K, tangential_drag_coefficient=0.0)
    body = body_with_aero(mass=10.0, buoyancy=300.0, drag=(1.0,), area=0.5, length=1.0,
                          attachment=(0.0, 0.3))
    eq = system(cable, body, wind=U, density=rho).equilibrium()
    q = 0.5 * rho * U**2
    T = math.hypot(q * 0.5, 300.0 - 10.0 * G)
    c = q * d * K
    s = arc(eq)
    cot_top = q * 0.5 / (300.0 - 10.0 * G)
    cot = cot_top + c * (L - s) / T
    tension, angle, x, z = eq.profile.cable_state(s)
    height = T / c * (math.asinh(cot[0]) - math.asinh(cot_top))
    offset = T / c * (math.sqrt(1 + cot[0] ** 2) - math.sqrt(1 + cot_top**2))
    # tolerance: solver rtol 1e-11 accumulated over the integration
    np.testing.assert_allclose(tension, T, rtol=1e-11)
    np.testing.assert_allclose(1 / np.tan(angle), cot, rtol=1e-9)
    # Z(L) - Z(s) = T/c [asinh cot(phi(s)) - asinh cot(phi_L)], X likewise with sqrt(1 + cot^2)
    np.testing.assert_allclose(z, height - T / c * (np.arcsinh(cot) - math.asinh(cot_top)),
                               rtol=1e-9, atol=1e-9 * L)
    np.testing.assert_allclose(x, offset - T / c * (np.sqrt(1 + cot**2)
                                                    - math.sqrt(1 + cot_top**2)),
                               rtol=1e-9, atol=1e-9 * L)
    assert eq.height == pytest.approx(height, rel=1e-9)
    assert eq.offset == pytest.approx(offset, rel=1e-9)


def test_weightless_cable_in_calm_water_is_straight_and_vertical():
    rho, d = 1000.0, 0.01
    cable = tc.Cable(length=50.0, diameter=d, mass_per_length=rho * (math.pi * d**2 / 4))
    body = tc.Body(mass=5.0, inertia=tc.Inertia(xx=1, yy=1, zz=1),
                   attachment=tc.Point(0.0, 0.2), buoyancy=120.0)
    eq = system(cable, body, density=rho).equilibrium()
    np.testing.assert_allclose(eq.profile.tension, 120.0 - 5.0 * G, rtol=1e-13)
    np.testing.assert_allclose(eq.profile.angle, math.pi / 2, rtol=1e-14)
    np.testing.assert_allclose(eq.profile.x, 0.0, atol=1e-12)
    np.testing.assert_allclose(eq.profile.z, eq.profile.s, rtol=1e-12, atol=1e-12)


# --- the paper's case --------------------------------------------------------------------------


def test_delaurier_case_matches_the_published_equilibrium(delaurier):
    # MODEL.md section 8 (from the paper's data and its documented completion); tolerance 1 %.
    # Measured: T0 1370.74 lbf, 86.369 deg, anchor 588.11 lbf at 68.348 deg, 3922.5 ft. The anchor
    # values differ by 0.17 % and 0.05 %: they include the air buoyancy of the cable (0.11 % of
    # its weight), which the reference values leave out (without it: 587.25 lbf, 68.316 deg).
    eq = delaurier.equilibrium()
    assert eq.tension_top / LBF == pytest.approx(1370.6, rel=0.01)
    assert math.degrees(eq.angle_top) == pytest.approx(86.37, rel=0.01)
    assert eq.tension_anchor / LBF == pytest.approx(587.1, rel=0.01)
    assert math.degrees(eq.angle_anchor) == pytest.approx(68.31, rel=0.01)
    assert eq.height / FT == pytest.approx(3922, rel=0.01)
    assert eq.dynamic_pressure * FT**2 / LBF == pytest.approx(0.4232, rel=0.01)
    assert eq.lift / LBF == pytest.approx(188, rel=0.01)
    assert eq.drag / LBF == pytest.approx(87, rel=0.01)
    assert math.degrees(eq.trim_pitch) == pytest.approx(3.91, abs=0.02)


def test_delaurier_body_density_is_the_standard_atmosphere_at_its_altitude(delaurier):
    # ISA troposphere in closed form (geopotential altitude): an independent density reference.
    eq = delaurier.equilibrium()
    h = 6356766.0 * eq.altitude / (6356766.0 + eq.altitude)
    rho = 1.225 * (1 - 0.0065 * h / 288.15) ** (9.80665 / (287.05287 * 0.0065) - 1)
    assert eq.density == pytest.approx(rho, rel=1e-6)  # 1.225 is the rounded sea-level value
    assert eq.density == pytest.approx(tc.Environment().density_at(eq.altitude), rel=1e-9)
    assert eq.buoyancy == pytest.approx(eq.density * delaurier.body.volume * G, rel=1e-13)
    assert abs(eq.profile.z[0]) < 1e-9 * delaurier.cable.length  # shooting closed at the anchor
    assert eq.altitude == pytest.approx(eq.profile.z[-1], rel=1e-12)
    np.testing.assert_allclose(eq.profile.density_along(eq.profile.s),
                               tc.Environment().density_at(eq.profile.z), rtol=1e-14)


def cartesian_top(sys, eq):
    """Second formulation: d(T t)/ds = -f with the loads f in X, Z components, integrated up from
    the computed anchor state by LSODA with the exact density model at every step."""
    cable, env = sys.cable, sys.environment
    d, A, K = cable.diameter, cable.area, cable.normal_drag_coefficient
    ca0, U = cable.tangential_drag_coefficient, env.wind_speed

    def rhs(s, y):
        fx, fz, _, z = y
        T = math.hypot(fx, fz)
        tx, tz = fx / T, fz / T  # tangent t; in-plane normal n = (-tz, tx)
        rho = float(env.density_at(env.ground_altitude + z))
        q = 0.5 * rho * U**2
        normal = q * d * K * tz * abs(tz)  # along -n
        tangential = q * d * ca0 * tx * abs(tx)  # along +t
        load_x = normal * tz + tangential * tx
        load_z = -(cable.mass_per_length - rho * A) * G - normal * tx + tangential * tz
        return [-load_x, -load_z, tx, tz]

    y0 = [eq.tension_anchor * math.cos(eq.angle_anchor),
          eq.tension_anchor * math.sin(eq.angle_anchor), 0.0, 0.0]
    fx, fz, x, z = solve_ivp(rhs, (0.0, cable.length), y0, method="LSODA", rtol=1e-12,
                             atol=1e-10).y[:, -1]
    return math.hypot(fx, fz), math.atan2(fz, fx), x, z


def assert_lands_on_top(sys, eq):
    tension, angle, x, z = cartesian_top(sys, eq)
    # tolerance: the two integrations (rtol 1e-11 and 1e-12) agree to ~1e-11 on these cases
    assert tension == pytest.approx(eq.tension_top, rel=1e-9)
    assert angle == pytest.approx(eq.angle_top, rel=1e-9)
    assert x == pytest.approx(eq.offset, rel=1e-9)
    assert z == pytest.approx(eq.height, rel=1e-9)


def test_delaurier_cable_agrees_with_a_cartesian_force_balance(delaurier):
    assert_lands_on_top(delaurier, delaurier.equilibrium())


def test_cable_through_the_tropopause_agrees_with_a_cartesian_force_balance():
    # 10.4 km to 11.8 km: the density's slope jumps at 11 km (the interpolated density must hold)
    cable = tc.Cable(length=1500.0, diameter=0.004, mass_per_length=0.03,
                     tangential_drag_coefficient=0.02)
    body = body_with_aero(mass=80.0, volume=500.0, lift=(0.3,), drag=(0.1,), area=60.0,
                          length=20.0, attachment=(0.5, 3.0), center_of_buoyancy=(0.0, -0.5))
    sys = system(cable, body, wind=15.0, density="isa", ground_altitude=10400.0)
    eq = sys.equilibrium()
    assert eq.altitude > 11000.0 > sys.environment.ground_altitude
    assert abs(eq.profile.z[0]) < 1e-9 * cable.length
    # the body meets the fluid at its centre of buoyancy, 3.5 m above A at the trim pitch
    c, s = math.cos(eq.trim_pitch), math.sin(eq.trim_pitch)
    rise = (0.0 - 0.5) * s - (-0.5 - 3.0) * c
    assert eq.fluid_height == pytest.approx(eq.height + rise, rel=1e-12)
    # tolerance: the shooting closes to 1e-9 L, a micrometre of altitude, 2e-10 in density
    altitude = sys.environment.altitude_of(eq.height + rise)
    assert eq.buoyancy == pytest.approx(tc.Environment().density_at(altitude) * 500 * G,
                                        rel=1e-9)
    assert_lands_on_top(sys, eq)


def test_delaurier_solution_is_smooth_in_arc_length(delaurier):
    # The dense output (used at Gauss points by the linear model) against the tangent: dX/ds =
    # cos(phi), dZ/ds = sin(phi) by central differences at interior points.
    p = delaurier.equilibrium().profile
    s, h = arc(delaurier.equilibrium())[1:-1], 1e-3
    _, angle, _, _ = p.cable_state(s)
    _, _, xp, zp = p.cable_state(s + h)
    _, _, xm, zm = p.cable_state(s - h)
    # tolerance: the O(h^2) difference error, curvature^2 h^2 ~ 1e-12
    np.testing.assert_allclose((xp - xm) / (2 * h), np.cos(angle), atol=1e-9)
    np.testing.assert_allclose((zp - zm) / (2 * h), np.sin(angle), atol=1e-9)


# --- trim --------------------------------------------------------------------------------------


def moment_about_attachment(theta, body, rho, U):
    """Hand balance in 3-D: rotate the body vectors, cross products about A, y component."""
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # body -> flight frame, pitch up +
    q = 0.5 * rho * U**2
    S, b = body.reference_area, body.reference_length
    aero = body.aerodynamics
    lift, drag = q * S * aero.lift(theta), q * S * aero.drag(theta)
    m0 = q * S * b * aero.pitching_moment(theta)
    rA, rB = R @ body.attachment.vector(), R @ body.center_of_buoyancy.vector()
    B = body.buoyancy_force(rho, G)
    W = body.mass * G
    total = (np.array([0, m0, 0]) + np.cross(rB - rA, [0, 0, -B])
             + np.cross(-rA, [-drag, 0, W - lift]))
    return total[1]


def asymmetric_body(**changes):
    # attachment forward of and below the CG, buoyancy centre ahead and above, linear C_m
    args = dict(mass=30.0, buoyancy=600.0, lift=(0.2, 2.0), drag=(0.05, 0.0, 0.8),
                moment=(0.04, -0.3), attachment=(1.2, 2.0), center_of_buoyancy=(0.3, -0.4),
                area=4.0, length=6.0)
    args.update(changes)
    return body_with_aero(**args)


def test_trim_of_an_asymmetric_body_matches_a_hand_moment_balance():
    rho, U = 1.225, 8.0
    body = asymmetric_body()
    cable = tc.Cable(length=60.0, diameter=0.003, mass_per_length=0.02)
    eq = system(cable, body, wind=U, density=rho).equilibrium()
    pitch = brentq(moment_about_attachment, math.radians(-40), math.radians(40),
                   args=(body, rho, U), xtol=1e-15)
    assert eq.trim_pitch == pytest.approx(pitch, abs=1e-12)
    assert abs(math.degrees(pitch)) > 1  # a real test of the rotated geometry
    q = 0.5 * rho * U**2
    assert eq.lift == pytest.approx(q * 4 * (0.2 + 2 * pitch), rel=1e-12)
    assert eq.drag == pytest.approx(q * 4 * (0.05 + 0.8 * pitch**2), rel=1e-12)
    assert eq.pitching_moment == pytest.approx(q * 24 * (0.04 - 0.3 * pitch), rel=1e-10)
    # the same balance about the mass centre with the cable force (MODEL.md 5):
    # M0 + r_B x (-B z) + r_A x F_c0 = 0, F_c0 = T0 (cos phi_t, 0, sin phi_t)
    c, s = math.cos(pitch), math.sin(pitch)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    residual = (np.array([0, eq.pitching_moment, 0])
                + np.cross(R @ body.center_of_buoyancy.vector(), [0, 0, -600.0])
                + np.cross(R @ body.attachment.vector(), eq.cable_force))
    assert abs(residual[1]) < 1e-10 * 600.0 * 2.0


def test_trim_with_table_curves_matches_the_polynomial_and_stays_in_range():
    # PCHIP reproduces linear data exactly, so tables sampled from linear curves trim the same
    rho, U = 1.225, 8.0
    poly = asymmetric_body(drag=(0.05, 0.1))
    alpha = np.radians(np.linspace(-10, 10, 9))

    def table(coefficients):
        return tc.Curve(alpha=alpha, values=np.polynomial.polynomial.polyval(alpha, coefficients))

    aero = tc.StaticAerodynamics(lift=table((0.2, 2.0)), drag=table((0.05, 0.1)),
                                 pitching_moment=table((0.04, -0.3)))
    tabled = dataclasses.replace(poly, aerodynamics=aero)
    cable = tc.Cable(length=60.0, diameter=0.003, mass_per_length=0.02)
    eq_poly = system(cable, poly, wind=U, density=rho).equilibrium()
    eq_table = system(cable, tabled, wind=U, density=rho).equilibrium()
    assert eq_table.trim_pitch == pytest.approx(eq_poly.trim_pitch, abs=1e-12)
    # a table that does not reach the trim angle: no extrapolation to find it
    short = np.radians(np.linspace(15, 25, 5))
    far = tc.StaticAerodynamics(lift=tc.Curve(alpha=short, values=0.2 + 2 * short),
                                drag=tc.Curve(alpha=short, values=0.05 + 0.1 * short),
                                pitching_moment=tc.Curve(alpha=short, values=0.04 - 0.3 * short))
    sys = system(cable, dataclasses.replace(poly, aerodynamics=far), wind=U, density=rho)
    with pytest.raises(tc.EquilibriumError, match="trim moment has no .*15.0 to 25.0 deg"):
        sys.equilibrium()


def test_inverted_attitude_is_found_when_the_attachment_is_above_the_mass_centre():
    # Pendulum only: with A above the CG and the net lift up, the body hangs upside down.
    body = tc.Body(mass=2.0, inertia=tc.Inertia(xx=1, yy=1, zz=1),
                   attachment=tc.Point(0.0, -0.5), buoyancy=40.0)
    cable = tc.Cable(length=10.0, diameter=0.002, mass_per_length=0.01)
    eq = system(cable, body, density=0.0).equilibrium()
    assert abs(eq.trim_pitch) == pytest.approx(math.pi, abs=1e-9)


# --- no equilibrium ----------------------------------------------------------------------------


def test_heavy_body_has_no_net_lift():
    sys = taut_string_system(tension=-5.0)  # buoyancy 5 N short of the weight
    with pytest.raises(tc.EquilibriumError, match=r"net lift.*lift 0 N \+ buoyancy .* weight"):
        sys.equilibrium()


def test_very_heavy_cable_runs_out_of_tension_where_expected():
    sys = taut_string_system(length=300.0, tension=500.0, mass_per_length=0.5)
    zero_at = 300.0 - 500.0 / (0.5 * G)  # T = T0 - w (L - s) = 0
    with pytest.raises(tc.EquilibriumError, match="tension falls to zero at s = ") as info:
        sys.equilibrium()
    s = float(str(info.value).split("s = ")[1].split()[0])
    assert s == pytest.approx(zero_at, rel=5e-6)  # the message prints 6 digits


def test_strong_wind_blows_a_long_cable_onto_the_ground():
    cable = tc.Cable(length=2000.0, diameter=0.01, mass_per_length=0.2)
    body = body_with_aero(mass=10.0, buoyancy=150.0, drag=(0.5,), area=5.0)
    with pytest.raises(tc.EquilibriumError, match="blown down / on the ground at s = "):
        system(cable, body, wind=25.0).equilibrium()


def test_pitching_moment_that_overwhelms_the_pendulum_has_no_trim():
    cable = tc.Cable(length=60.0, diameter=0.003, mass_per_length=0.02)
    # q S b C_m = 9.4 kN m; without it the moment about A spans -3.4 to 0.6 kN m over a turn
    body = asymmetric_body(moment=(10.0,))
    with pytest.raises(tc.EquilibriumError, match="trim moment has no solution .* ranges from"):
        system(cable, body, wind=8.0).equilibrium()


def test_body_above_the_atmosphere_has_no_equilibrium():
    sys = taut_string_system(length=500.0, tension=500.0)
    sys = tc.TetheredSystem(cable=sys.cable, body=sys.body,
                            environment=tc.Environment(fluid="isa", ground_altitude=19800.0))
    with pytest.raises(tc.EquilibriumError, match="outside the standard atmosphere"):
        sys.equilibrium()


# --- the result object -------------------------------------------------------------------------


def test_result_reports_are_complete_and_json_friendly(delaurier):
    eq = delaurier.equilibrium()
    data = json.loads(json.dumps(eq.to_dict()))
    assert data["tension_top"] == eq.tension_top and data["units"]["tension_top"] == "N"
    assert data["units"]["angle_top"] == "rad" and data["units"]["profile.z"] == "m"
    assert data["profile"]["tension"] == eq.profile.tension.tolist()
    text = str(eq)
    assert "1370.74 lbf" in text and "6097.34 N" in text and "86.369 deg" in text
    with pytest.raises(tc.CaseError, match="arc lengths from 0 to"):
        eq.profile.cable_state([-1.0])
    with pytest.raises(tc.CaseError, match="rtol"):
        tc.solve_equilibrium(delaurier, rtol=0.0)


def test_plot_draws_the_profile_with_labelled_axes(delaurier):
    import matplotlib.pyplot as plt

    ax = delaurier.equilibrium().plot()
    assert "[ft]" in ax.get_xlabel() and "[ft]" in ax.get_ylabel()  # the case's US units
    assert len(ax.collections) == 1 and ax.collections[0].get_array().size == 256
    ax = delaurier.equilibrium().plot(units="SI")
    assert ax.get_xlabel() == "downwind distance x [m]" and ax.get_ylabel() == "height z [m]"
    plt.close("all")


def test_a_first_pass_on_the_ground_does_not_decide_the_equilibrium():
    # The paper's balloon on 5286 ft of cable in 19.6 ft/s: the first shooting pass, aimed
    # from a top guess far above the equilibrium's, bends the cable onto the ground; the
    # equilibrium exists (its top 1407.8 m). Check it independently: RK45 from its top state
    # ends on the anchor with the cable everywhere above the horizontal.
    sys = tc.load_case("delaurier1972").replace(
        {"environment.wind_speed": 5.971591836734694, "cable.length": 1611.0857142857146})
    eq = sys.equilibrium()
    assert eq.height == pytest.approx(1407.822, abs=1e-3)
    env, cable = sys.environment, sys.cable

    def rhs(s, y):
        tension, phi, _, z = y
        rho = float(env.density_at(env.altitude_of(z)))
        w = (cable.mass_per_length - rho * cable.area) * env.gravity
        q = 0.5 * rho * env.wind_speed**2
        return [w * math.sin(phi) - q * cable.diameter * cable.tangential_drag_coefficient
                * math.cos(phi) * abs(math.cos(phi)),
                (w * math.cos(phi) + q * cable.diameter * cable.normal_drag_coefficient
                 * math.sin(phi) * abs(math.sin(phi))) / tension, math.cos(phi), math.sin(phi)]

    run = solve_ivp(rhs, (cable.length, 0.0), [eq.tension_top, eq.angle_top, 0.0, eq.height],
                    method="RK45", rtol=1e-12, atol=1e-9)
    assert abs(run.y[3, -1]) < 1e-6 * cable.length  # on the anchor
    assert run.y[1].min() > 0.2  # rad: nowhere near the ground
    assert run.y[0, -1] == pytest.approx(eq.tension_anchor, rel=1e-7)
    batch = tc.solve_equilibria([sys])[0]
    assert batch.tension_anchor == pytest.approx(eq.tension_anchor, rel=1e-8)
