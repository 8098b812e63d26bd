"""The real atmosphere: a stratified fluid and a sheared wind in the statics and the linear model.

References: the linearised nonlinear lumped-mass model (its own density and wind at every link
and at the body, differentiated by CasADi), extrapolated in N; closed forms written out here;
an independent scipy solve_ivp integration of the cable equations with each profile.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

import tethercs as tc
from tethercs.atmosphere import isa_density, isa_density_gradient
from tethercs.case import case_from_dict, case_to_dict
from tethercs.nonlinear import extrapolated_roots
from tethercs.signals import NONLINEAR_INPUTS


def with_environment(sys, **changes):
    return dataclasses.replace(sys, environment=dataclasses.replace(sys.environment, **changes))


ISA = dict(fluid="isa", density=None, ground_altitude=1000.0)


@pytest.fixture(scope="module")
def sheared():
    """windy300 in the ISA at 1 km with a power-law wind (alpha 0.2: 5.5 m/s at 10 m, about
    10 m/s at the top) and its winch 2 m above the ground: a curved cable."""
    return with_environment(tc.load_case("windy300"), wind_profile="power", power_exponent=0.2,
                            anchor_height=2.0, **ISA)


def slow_roots(sys, plane, limit=3.0):
    r = tc.roots(sys, plane).roots
    return r[(np.abs(r) < limit) & (r.imag >= 0) & (np.abs(r) > 1e-6)]


# --------------------------------------------------------------------------------------------
# The linear model against the nonlinear model
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_isa_and_sheared_wind_agree_with_the_nonlinear_model(sheared, plane):
    # The coupled theory (longitudinal) and the lateral theory against the nonlinear model
    # extrapolated from 24 and 48 links (its remainder ~1e-6 here); the bar is 2e-5.
    # Without the altitude terms (the homogeneous stream) the same roots are off by far more.
    eq = sheared.equilibrium()
    assert math.degrees(eq.angle_top - eq.angle_anchor) > 8.0  # a curved cable
    assert eq.wind_at_body > 1.8 * sheared.environment.wind_speed  # a sheared wind
    exact = slow_roots(sheared, plane)
    assert exact.size >= 3
    reference, _ = extrapolated_roots(sheared, plane, exact, elements=(24, 48))
    error = np.abs(exact - reference) / np.abs(reference)
    assert np.all(error < 2e-5), error
    if plane == "longitudinal":
        homogeneous = slow_roots(sheared.replace("analysis.stratification", "homogeneous"),
                                 plane)
        off = np.abs(homogeneous[:, None] - reference[None, :]).min(axis=1) / np.abs(homogeneous)
        assert off.max() > 100 * error.max()


@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_a_tall_balloon_meets_the_fluid_at_its_centre_of_buoyancy(sheared, plane):
    # The centre of buoyancy 20 m above A (tall_balloon), buoyancy from the volume: the
    # exact model against the nonlinear model, whose body takes the density and the wind at
    # its moving centre of buoyancy, extrapolated from 24 and 48 links (the 2e-5).
    sys = dataclasses.replace(tall_balloon(sheared), environment=sheared.environment)
    eq = sys.equilibrium()
    assert eq.fluid_height - eq.height > 19.0
    exact = slow_roots(sys, plane)
    assert exact.size >= 2
    reference, _ = extrapolated_roots(sys, plane, exact, elements=(24, 48))
    error = np.abs(exact - reference) / np.abs(reference)
    assert np.all(error < 2e-5), error


@pytest.mark.parametrize("in_plane", ["delaurier", "coupled"])
def test_the_design_problem_sees_the_same_atmosphere(sheared, in_plane):
    # The CasADi characteristic function that tethercs.design optimises, built from the
    # chain's and the body's coefficients (design_theta), against the exact one on the
    # sheared ISA case with the tall balloon (the altitude terms of the cable and of the
    # centre of buoyancy): equal up to a positive factor, to 1e-8.
    ca = pytest.importorskip("casadi")
    from tethercs.theories import THEORIES

    sys = dataclasses.replace(tall_balloon(sheared), environment=sheared.environment)
    theory, pm, n = THEORIES[in_plane], tc.linearize(sys).longitudinal, 32
    s = np.array([0.05 + 0.2j, -0.1 + 0.4j, 0.3j])
    chain, matrices = theory.design_theta(pm, n)
    theta = chain + [x for a in matrices for x in np.asarray(a, float).ravel()]
    theta.append(float(pm.tension_top))
    _, chi = theory.design_chi("longitudinal", pm, n, theory.design_dofs(pm), s)
    values = np.array([complex(*(float(v) for v in chi(z.real, z.imag, ca.DM(theta))))
                       for z in s])
    value, _, log_scale = theory.function(pm, n, 4).evaluate(s, derivative=False)
    reference = value * np.exp(log_scale - log_scale[0])
    np.testing.assert_allclose(values / values[0], reference / reference[0], rtol=1e-8)


def test_the_paper_case_in_the_isa_agrees_with_its_lumped_model():
    # The reproducer: with ISA air the coupled exact root was -0.016736+0.017484j
    # against -0.01646+0.01855j of the lumped model (6 % in frequency): the buoyancy gradient
    # V g rho' = -5.9 N/m was missing. The lumped (linearised nonlinear) model extrapolated
    # from 20 and 40 elements is the reference.
    sys = tc.load_case("delaurier1972").replace({"analysis.in_plane": "coupled",
                                                 "analysis.stratification": "consistent"})
    dominant = tc.roots(sys, "longitudinal").dominant
    reference, _ = extrapolated_roots(sys, "longitudinal", [dominant], elements=(20, 40))
    assert abs(dominant - reference[0]) / abs(reference[0]) < 2e-5
    paper = tc.roots(tc.load_case("delaurier1972").replace("analysis.in_plane", "coupled"),
                     "longitudinal").dominant
    assert abs(paper.imag - dominant.imag) / abs(dominant.imag) > 0.04  # the 6 % of the issue


def test_constant_density_and_uniform_wind_are_unchanged():
    # Every altitude term is zero: the consistent and homogeneous models are the same numbers.
    sys = tc.load_case("windy300")
    homogeneous = sys.replace("analysis.stratification", "homogeneous")
    z = np.array([-0.05 + 0.3j, -0.2 + 2.0j, 0.1 + 7.0j])
    for plane in ("longitudinal", "lateral"):
        a, b = tc.characteristic(sys, plane), tc.characteristic(homogeneous, plane)
        assert np.array_equal(a(z), b(z))
        pa, pb = tc.linearize(sys).plane(plane), tc.linearize(homogeneous).plane(plane)
        assert np.array_equal(pa.K, pb.K)
    G1 = tc.lumped_ss(sys, "longitudinal", elements=10)
    G2 = tc.lumped_ss(homogeneous, "longitudinal", elements=10)
    assert np.array_equal(G1.A, G2.A)


# --------------------------------------------------------------------------------------------
# Hand checks
# --------------------------------------------------------------------------------------------

def tall_balloon(base):
    """A drag-only balloon given by its volume, whose centre of buoyancy stands 20 m above the
    attachment A and 3 m ahead of it (a long bridle): the body meets the fluid there."""
    body = dataclasses.replace(base.body, buoyancy=None, volume=150.0,
                               attachment=tc.Point(x=0.0, z=12.0),
                               center_of_buoyancy=tc.Point(x=3.0, z=-8.0))
    return dataclasses.replace(base, body=body)


def test_buoyancy_gradient_stiffness_by_hand():
    # In the ISA at 1 km on a light, inclined string. The fluid is taken at the centre of
    # buoyancy B: at the trim pitch theta, B is (x, z)_F = R(theta) (body x, z) from the mass
    # centre, and its height above the anchor is that of A minus (z_B - z_A)_F. A normal
    # displacement zeta of A and a pitch theta about A raise B by
    #   dh = zeta cos(phi_t) + theta (x_B - x_A)_F;
    # per metre of climb the buoyancy changes by rho' V g (upward, at B) and the drag by
    # (rho'/rho) D, with generalised forces Q = (n0 . f, moment about A), so that the
    # stiffness changes by -Q dh^T against the homogeneous stream (the row of the pitch is
    # not zero: B is ahead of A). Laterally B does not climb.
    sys = with_environment(tall_balloon(tc.load_case("windy300")), **ISA)
    eq = sys.equilibrium()
    env, gravity = sys.environment, sys.environment.gravity
    c_t, s_t = math.cos(eq.trim_pitch), math.sin(eq.trim_pitch)
    (xa, za), (xb, zb) = ((x * c_t + z * s_t, -x * s_t + z * c_t)
                          for x, z in ((0.0, 12.0), (3.0, -8.0)))
    height = eq.height - (zb - za)
    assert height - eq.height > 19.0  # B is well above A
    rho, d_rho = (f(env.ground_altitude + height) for f in (isa_density, isa_density_gradient))
    assert eq.fluid_height == pytest.approx(height, rel=1e-12)
    assert eq.density == pytest.approx(rho, rel=1e-12)
    assert eq.buoyancy == pytest.approx(rho * 150.0 * gravity, rel=1e-12)
    assert abs(eq.density / isa_density(eq.altitude) - 1.0) > 1e-3  # not A's density
    # the paper's homogeneous stream takes the fluid at A (its case's B = rho(z_top) V g)
    paper = sys.replace("analysis.stratification", "homogeneous").equilibrium()
    assert paper.density == pytest.approx(isa_density(paper.altitude), rel=1e-12)
    assert paper.fluid_height == paper.height
    c, s = math.cos(eq.angle_top), math.sin(eq.angle_top)
    f_x, f_z = -d_rho / rho * eq.drag, -d_rho / rho * eq.lift - d_rho * 150.0 * gravity
    q_zeta = s * f_x - c * f_z
    # moments about A (y, nose up: r_z f_x - r_x f_z): the drag at the mass centre, the
    # buoyancy at B
    q_theta = (-za * (-d_rho / rho * eq.drag) + xa * (-d_rho / rho * eq.lift)
               - (xb - xa) * (-d_rho * 150.0 * gravity))
    expected = -np.outer([q_zeta, q_theta], [c, xb - xa])
    # the same statics linearised without the altitude terms
    homogeneous = dataclasses.replace(
        eq, system=sys.replace("analysis.stratification", "homogeneous"))
    change = {plane: tc.linearize(eq).plane(plane).K - tc.linearize(homogeneous).plane(plane).K
              for plane in ("longitudinal", "lateral")}
    assert np.allclose(change["longitudinal"], expected, rtol=1e-10, atol=0)
    assert np.all(change["lateral"] == 0.0)


def test_isa_density_gradient_is_the_derivative_of_the_density():
    # Central differences of the ISA density (step 1 m: truncation ~1e-9 relative) in the
    # troposphere and the stratosphere.
    z = np.array([0.0, 1200.0, 5000.0, 10000.0, 13000.0, 19000.0])
    numeric = (isa_density(z + 1.0) - isa_density(z - 1.0)) / 2.0
    assert np.allclose(isa_density_gradient(z), numeric, rtol=1e-8, atol=0)
    # ISA at 1200 m: -1.075e-4 kg/m^4 (MODEL.md section 10 rounds it to "about -1.06e-4")
    assert isa_density_gradient(1200.0) == pytest.approx(-1.0751e-4, rel=1e-4)


# --------------------------------------------------------------------------------------------
# Wind profiles: statics against an independent integration
# --------------------------------------------------------------------------------------------

TABLE_HEIGHTS = [0.0, 20.0, 80.0, 200.0, 400.0]
TABLE_SPEEDS = [2.0, 5.0, 7.0, 8.5, 9.0]


def profile_speed(kind, z, speed, exponent=0.2):
    """The profiles as written in the docs, written out again here (heights above ground)."""
    if kind == "uniform":
        return speed
    if kind == "power":
        return speed * (z / 10.0) ** exponent if z > 0 else 0.0
    if kind == "logarithmic":
        return speed * math.log(z / 0.05) / math.log(10.0 / 0.05) if z > 0.05 else 0.0
    table = PchipInterpolator(TABLE_HEIGHTS, TABLE_SPEEDS)
    return speed * float(table(z)) / float(table(10.0))


def profile_case(kind):
    changes = dict(wind_profile=kind, anchor_height=3.0, ground_altitude=500.0, fluid="isa",
                   density=None)
    if kind == "power":
        changes["power_exponent"] = 0.2
    if kind == "logarithmic":
        changes["roughness_length"] = 0.05
    if kind == "table":
        changes.update(wind_heights=tuple(TABLE_HEIGHTS), wind_speeds=tuple(TABLE_SPEEDS))
    return with_environment(tc.load_case("windy300"), **changes)


def independent_rhs(sys, kind):
    """The fluid at a height above the anchor, and the cable ODEs d(T, phi, X, Z)/ds."""
    cable, env = sys.cable, sys.environment
    speed, g = env.wind_speed, env.gravity
    area = math.pi * cable.diameter**2 / 4

    def fluid(z):
        rho = isa_density(env.ground_altitude + env.anchor_height + z)
        wind = profile_speed(kind, env.anchor_height + z, speed, env.power_exponent)
        return rho, 0.5 * rho * wind**2

    def rhs(s, y):
        T, phi, _, z = y
        rho, q = fluid(z)
        w = (cable.mass_per_length - rho * area) * g
        return [w * math.sin(phi) - q * cable.diameter * cable.tangential_drag_coefficient
                * math.cos(phi) * abs(math.cos(phi)),
                (w * math.cos(phi) + q * cable.diameter * cable.normal_drag_coefficient
                 * math.sin(phi) ** 2) / T, math.cos(phi), math.sin(phi)]

    return fluid, rhs


def windy300_body_force(fluid, top, buoyancy, weight):
    """The drag-only windy300 balloon's force on the cable, (D, B - mg) with D = q C_D S, and
    the height of its centre of buoyancy. The balloon meets the fluid there: A is 0.5 m below
    the mass centre, the centre 0.5 m above, so at pitch theta the moment about A,
    0.5 D cos(theta) + (0.5 W - B) sin(theta), vanishes for tan(theta) = 0.5 D/(B - 0.5 W),
    and the centre stands cos(theta) above A (a fixed point: D depends on its height)."""
    drag = 0.0
    for _ in range(60):
        rise = math.cos(math.atan2(0.5 * drag, buoyancy - 0.5 * weight))
        drag = fluid(top + rise)[1] * 5.0  # C_D S = 5 m^2
    return drag, buoyancy - weight, top + rise


def independent_statics(sys, kind):
    """Shoot on the top height with solve_ivp (RK45, rtol 1e-13) on the cable ODEs of the
    drag-only windy300 balloon (its force: :func:`windy300_body_force`)."""
    cable, body, g = sys.cable, sys.body, sys.environment.gravity
    fluid, rhs = independent_rhs(sys, kind)

    def run(top):
        drag, lift, _ = windy300_body_force(fluid, top, body.buoyancy, body.mass * g)
        y0 = [math.hypot(drag, lift), math.atan2(lift, drag), 0.0, top]
        return solve_ivp(rhs, (cable.length, 0.0), y0, method="RK45", rtol=1e-13, atol=1e-12)

    top = brentq(lambda h: run(h).y[3, -1], 0.1 * cable.length, cable.length, xtol=1e-12)
    end = run(top).y
    return dict(tension_top=end[0, 0], angle_top=end[1, 0], tension_anchor=end[0, -1],
                angle_anchor=end[1, -1], height=top, offset=-end[2, -1],
                fluid_height=windy300_body_force(fluid, top, body.buoyancy, body.mass * g)[2])


@pytest.mark.parametrize("kind", ["uniform", "power", "logarithmic", "table"])
def test_profile_statics_match_an_independent_integration(kind):
    sys = profile_case(kind)
    eq = sys.equilibrium()
    expected = independent_statics(sys, kind)
    for name, value in expected.items():
        assert getattr(eq, name) == pytest.approx(value, rel=1e-8), name
    assert eq.wind_at_body == pytest.approx(
        profile_speed(kind, 3.0 + eq.fluid_height, sys.environment.wind_speed), rel=1e-9)


@pytest.mark.parametrize("kind", ["power", "logarithmic", "table"])
def test_profile_between_the_solver_steps_matches_an_independent_integration(kind):
    # The profile is integrated in ln(s + c) (power, logarithmic) or with steps ending on the
    # table's knots, and looked up in s: from the top state, RK45 at rtol 1e-13 gives the
    # cable at 64 arc lengths between the solver's steps (1e-9: the 1e-11 integration).
    sys = profile_case(kind)
    eq = sys.equilibrium()
    _, rhs = independent_rhs(sys, kind)
    top = [eq.tension_top, eq.angle_top, eq.offset, eq.height]
    s = np.sort(np.random.default_rng(3).uniform(0.0, sys.cable.length, 64))
    run = solve_ivp(rhs, (sys.cable.length, 0.0), top, method="RK45", rtol=1e-13, atol=1e-12,
                    t_eval=s[::-1])
    tension, angle, x, z = eq.profile.cable_state(s)
    expected = run.y[:, ::-1]
    assert np.allclose(tension, expected[0], rtol=1e-9, atol=0)
    assert np.allclose(angle, expected[1], rtol=1e-9, atol=0)
    for got, want in ((x, expected[2]), (z, expected[3])):
        assert np.max(np.abs(got - want)) < 1e-9 * sys.cable.length


@pytest.mark.parametrize("kind", ["power", "logarithmic"])
def test_statics_moved_along_the_derivatives_match_an_independent_integration(kind):
    # In a sheared wind the full-tolerance pass integrates the cable's derivatives in the top
    # height: at low wind its Newton step is small and the cable moves along them (2 passes);
    # in strong wind the step is too large and one more pass follows. Both to 1e-8.
    passes = set()
    for speed in (3.0, 14.0):
        sys = profile_case(kind).replace("environment.wind_speed", speed)
        eq = sys.equilibrium()
        passes.add(eq.iterations)
        for name, value in independent_statics(sys, kind).items():
            assert getattr(eq, name) == pytest.approx(value, rel=1e-8), (speed, name)
    assert passes == {2, 3}


def test_the_cables_derivative_in_the_top_height_is_the_misss_slope():
    # The derivative pass's slope of the miss (its Newton step, and the move along it) against
    # a central difference of two whole integrations (h = 1 mm: truncation ~1e-10), on a
    # balloon whose centre of buoyancy, where it meets the fluid, stands 20 m above A (its
    # height moves with the pitch: holding it fixed left 2.4e-4 of the slope).
    from tethercs import equilibrium as statics

    sys = with_environment(tall_balloon(profile_case("power")), **ISA)
    eq = sys.equilibrium()
    env, length, trim = sys.environment, sys.cable.length, statics._Trim(sys)
    top = eq.height + 0.01
    fit = statics._covering_fit(env, None, top - length, top, 0.05 * length)

    def run(height, derivative=False):
        body = statics._body_state(env, trim, height)
        direction = statics._top_direction(env, trim, height, length, body) if derivative \
            else None
        return statics._integrate_cable(sys, body, height, fit._call, 1e-12, dense=False,
                                        direction=direction, density_slope=fit.with_slope)

    difference = (run(top + 1e-3).y[3, -1] - run(top - 1e-3).y[3, -1]) / 2e-3
    assert run(top, derivative=True).y[7, -1] == pytest.approx(difference, rel=1e-7)


def test_steep_shear_statics_converge():
    # A linear wind profile (39 m/s at the balloon, 70 m up): the miss at the anchor rises
    # three times faster than the top height, where the fixed-point step diverged (30
    # iterations without converging); the secant, kept inside the bracket, converges.
    sys = with_environment(profile_case("power"), power_exponent=1.0)
    eq = sys.equilibrium()
    expected = independent_statics(sys, "power")
    for name, value in expected.items():
        assert getattr(eq, name) == pytest.approx(value, rel=1e-8), name
    assert eq.height < 0.3 * sys.cable.length and eq.iterations < 15


def test_profile_statics_of_many_systems_match_one_at_a_time():
    systems = [profile_case(kind) for kind in ("power", "table")]
    for eq, sys in zip(tc.solve_equilibria(systems), systems):
        assert eq.tension_top == pytest.approx(sys.equilibrium().tension_top, rel=1e-9)


def test_wind_speed_scales_the_profile():
    sys = profile_case("table")
    faster = sys.replace("environment.wind_speed", 2 * sys.environment.wind_speed)
    z = np.linspace(0.0, 300.0, 7)
    assert np.allclose(faster.environment.wind_at(z), 2 * sys.environment.wind_at(z),
                       rtol=1e-14)
    # a table alone (no wind speed): the table as given, its speed at the reference height
    alone = with_environment(sys, wind_speed=0.0).environment
    assert np.allclose(alone.wind_at(z), PchipInterpolator(
        TABLE_HEIGHTS, TABLE_SPEEDS)(z + alone.anchor_height), rtol=1e-14)
    assert alone.wind_speed == pytest.approx(
        float(PchipInterpolator(TABLE_HEIGHTS, TABLE_SPEEDS)(10.0)), rel=1e-14)


def test_replace_takes_a_wind_table_with_units_like_a_case_file():
    base = profile_case("table")
    sys = base.replace({"environment.wind_heights": ["0 ft", "100 ft", "400 m"],
                        "environment.wind_speeds": ["2 m/s", "10 ft/s", 9.0]})
    assert sys.environment.wind_heights == pytest.approx((0.0, 30.48, 400.0), rel=1e-15)
    assert sys.environment.wind_speeds == pytest.approx((2.0, 3.048, 9.0), rel=1e-15)
    with pytest.raises(tc.CaseError, match=r"environment\.wind_heights\[1\] = '100 kg'"):
        base.replace("environment.wind_heights", ["0 ft", "100 kg", "400 m"])


def test_profile_round_trips_through_a_case_file(tmp_path):
    sys = profile_case("table")
    assert tc.load_case(tc.save_case(sys, tmp_path / "table.toml")) == sys


# --------------------------------------------------------------------------------------------
# Bad profiles
# --------------------------------------------------------------------------------------------

def case_with(environment):
    data = case_to_dict(tc.load_case("windy300"))
    data["environment"] = environment
    return data


TABLE = dict(wind_profile="table", wind_heights=[0.0, 100.0, 400.0], wind_speeds=[3.0, 6.0, 8.0])


@pytest.mark.parametrize("environment, field, allowed", [
    (dict(TABLE, wind_speeds=[3.0, -1.0, 8.0]), "environment.wind_speeds[1]", ">= 0"),
    (dict(TABLE, wind_heights=[0.0, 400.0, 100.0]), "environment.wind_heights[2]", "increase"),
    (dict(TABLE, wind_heights=[0.0, "100 m", "-5 m"]), "environment.wind_heights[2]", ">= 0"),
    (dict(TABLE, wind_speeds=[3.0, 6.0]), "environment.wind_speeds", "3 speeds"),
    (dict(TABLE, wind_speeds="fast"), "environment.wind_speeds", "a list"),
    (dict(wind_profile="table"), "environment.wind_heights", "required"),
    (dict(wind_profile="power", wind_heights=[0.0, 10.0]), "environment.wind_heights",
     "only with wind_profile = 'table'"),
    (dict(TABLE, reference_height=500.0), "environment.reference_height", "within the wind"),
    (dict(wind_profile="logarithmic", roughness_length=20.0), "environment.reference_height",
     "roughness"),
    (dict(wind_profile="gusty"), "environment.wind_profile", "'power'"),
    (dict(anchor_height="-2 m"), "environment.anchor_height", ">= 0"),
])
def test_bad_profiles_are_case_errors_naming_the_field(environment, field, allowed):
    with pytest.raises(tc.CaseError) as info:
        case_from_dict(case_with(environment))
    assert info.value.field == field
    assert allowed in str(info.value)


def test_a_table_that_does_not_cover_the_cable_is_a_case_error():
    sys = case_from_dict(case_with(dict(TABLE, wind_heights=[0.0, 100.0, 200.0])))
    with pytest.raises(tc.CaseError, match="covering the cable's heights") as info:
        sys.equilibrium()
    assert info.value.field == "environment.wind_heights"


def test_exact_frequency_response_agrees_with_the_nonlinear_model(sheared):
    # The exact coupled response against the linearised nonlinear model (24 and 48 links,
    # Richardson): body motion per force and gust at the pendulum and a cable frequency. Its
    # remainder here is ~1e-4 (test_coupled_response measures the uniform case); the altitude
    # terms move these responses by several per cent.
    import control as ct

    from tethercs.nonlinear import NonlinearModel

    omega = np.array([0.05, 0.3])
    inputs, outputs = ["u_gust", "F_x", "F_z"], ["x_cm", "z_cm", "theta"]
    exact = tc.frequency_response(sheared, omega, "longitudinal", inputs=inputs,
                                  outputs=outputs).complex
    homogeneous = tc.frequency_response(
        sheared.replace("analysis.stratification", "homogeneous"), omega, "longitudinal",
        inputs=inputs, outputs=outputs).complex
    lumped = []
    for n in (24, 48):
        model = NonlinearModel(sheared, n).linearize()
        lumped.append(np.array([[ct.frequency_response(model[y, u], omega).complex.ravel()
                                 for u in inputs] for y in outputs]))
    reference = (4 * lumped[1] - lumped[0]) / 3
    error = np.abs(exact - reference) / np.abs(reference)
    assert error.max() < 1e-3, error.max()
    assert (np.abs(homogeneous - reference) / np.abs(reference)).max() > 10 * error.max()


def test_first_order_theory_lumped_model_converges_to_its_exact_roots(sheared):
    # The paper's theory with the altitude stiffness e = k_n cos(phi): its lumped model (the
    # same line equation by finite volumes) converges to the exact roots at second order.
    sys = sheared.replace("analysis.in_plane", "delaurier")
    exact = slow_roots(sys, "longitudinal")
    # (measured relative errors at 40 and 80 elements: 5e-5 .. 1.2e-3, then a quarter of them)
    errors = []
    for n in (40, 80):
        eig = np.linalg.eigvals(tc.lumped_ss(sys, "longitudinal", elements=n).A)
        nearest = eig[np.argmin(np.abs(eig[None, :] - exact[:, None]), axis=1)]
        errors.append(np.abs(nearest - exact) / np.abs(exact))
    assert errors[1].max() < 5e-4
    assert np.allclose(errors[0] / errors[1], 4.0, rtol=0.05)


def test_report_and_summary_show_the_density_and_wind_along_the_cable():
    from tethercs.text_report import case_summary
    from tethercs.report import _fluid_section

    sys = profile_case("power")
    eq = sys.equilibrium()
    html = _fluid_section(eq)
    assert 'id="fig-fluid"' in html and "data:image/png;base64," in html
    top_wind = profile_speed("power", 3.0 + eq.height, sys.environment.wind_speed)
    assert f"{top_wind:.4g} m/s" in html
    assert f"{isa_density(500.0 + 3.0):.6g} to" in html  # the density at the anchor
    assert "wind: power law, 5.5 m/s at 10 m, exponent 0.2; anchor 3 m above the ground" in \
        case_summary(sys)


@pytest.mark.parametrize("kind", ["power", "logarithmic", "table"])
def test_compiled_nonlinear_model_uses_the_same_profile(kind):
    # The CasADi equations (what the linearisation and simulate use) and the numpy ones agree
    # to round-off with a wind profile and the ISA, away from the equilibrium too.
    from tethercs.nonlinear import NonlinearModel

    model = NonlinearModel(profile_case(kind), 6)
    rng = np.random.default_rng(1)
    x = model.equilibrium().state + 1e-3 * rng.standard_normal(model.nstates)
    u = 1e-2 * rng.standard_normal(len(NONLINEAR_INPUTS))
    expected = model.derivative(x, u)
    compiled = np.array(model.compiled(x, u)).ravel()
    assert np.allclose(compiled, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_stability_map_over_wind_speed_scales_the_profile(sheared):
    # A map's wind axis sets the profile's reference speed: each point is the case with
    # replace("environment.wind_speed", U), profile, ISA and altitude terms included.
    speeds = [4.0, 7.0]
    result = tc.stability_map(sheared, wind_speed=speeds, cable_length=[300.0],
                              planes=("longitudinal",), progress=False)
    for i, speed in enumerate(speeds):
        point = sheared.replace("environment.wind_speed", speed)
        assert result.data["tension_top"][i, 0] == pytest.approx(
            point.equilibrium().tension_top, rel=1e-9)
        expected = tc.roots(point, "longitudinal").dominant
        assert abs(result.data["longitudinal_root"][i, 0] - expected) < 1e-7 * abs(expected)
