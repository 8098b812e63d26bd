"""The lifting gas and ballonet: gas law, mass properties, statics and sweeps that follow them."""

import math

import numpy as np
import pytest

import tethercs as tc
from tethercs.case import case_from_dict
from tethercs.model import Body, Gas, Gyration, Inertia, Point

FT, SLUG = 0.3048, 14.593902937206364

# The ISA written out independently of tethercs.atmosphere (troposphere, geopotential altitude).
_R_AIR, _G0, _RE = 287.05287, 9.80665, 6356766.0


def isa_by_hand(h):
    H = _RE * h / (_RE + h)
    T = 288.15 - 0.0065 * H
    return 101325.0 * (T / 288.15) ** (_G0 / (_R_AIR * 0.0065)), T


R_HELIUM = 8.314462618 / 4.002602e-3
HULL = 5000.0  # m^3


def gas_body(**gas):
    gas.setdefault("mass", 600.0)
    parts = dict(gas_center=Point(x=-0.5, z=-1.0), ballonet_center=Point(x=0.3, z=4.0),
                 structure_center=Point(x=1.0, z=2.0), gas_gyration=Gyration(x=5, y=12, z=11),
                 ballonet_gyration=Gyration(x=4, y=6, z=5))
    parts.update({k: v for k, v in gas.items()})
    return Body(mass=2000.0, inertia=Inertia(xx=1e5, yy=4e5, zz=3.5e5, xz=2e4),
                attachment=Point(x=3.0, z=12.0), center_of_buoyancy=Point(x=0.0, z=0.0),
                volume=HULL, gas=Gas(**parts))


@pytest.mark.parametrize("superpressure", [0.0, 400.0])
@pytest.mark.parametrize("altitude", [0.0, 1500.0, 3000.0])
def test_gas_law_against_hand_calculation(altitude, superpressure):
    body = gas_body(superpressure=superpressure, superheat=3.0)
    p, t = isa_by_hand(altitude)
    inside = p + superpressure
    volume = 600.0 * R_HELIUM * (t + 3.0) / inside
    ballonet = HULL - volume
    air = ballonet * inside / (_R_AIR * t)
    state = body.mass_properties(altitude).gas
    assert state.gas_volume == pytest.approx(volume, rel=1e-10)
    assert state.ballonet_volume == pytest.approx(ballonet, rel=1e-10)
    assert state.ballonet_mass == pytest.approx(air, rel=1e-10)
    assert state.ballonet_fill == pytest.approx(ballonet / HULL, rel=1e-10)
    assert body.mass_properties(altitude).mass == pytest.approx(2000.0 + 600.0 + air, rel=1e-10)


def test_fill_fraction_at_launch_altitude_and_the_pressure_ceiling():
    body = gas_body(mass=None, fill_fraction=0.8, launch_altitude=500.0, superpressure=250.0)
    p, t = isa_by_hand(500.0)
    mass = 0.8 * HULL * (p + 250.0) / (R_HELIUM * t)
    state = body.mass_properties(500.0).gas
    assert state.gas_mass == pytest.approx(mass, rel=1e-12)
    assert state.gas_volume == pytest.approx(0.8 * HULL, rel=1e-12)
    ceiling = state.pressure_ceiling
    pc, tc_ = isa_by_hand(ceiling)
    assert mass * R_HELIUM * tc_ / (pc + 250.0) == pytest.approx(HULL, rel=1e-10)
    assert body.mass_properties(ceiling - 1.0).gas.ballonet_volume > 0.0
    with pytest.raises(tc.EquilibriumError, match=f"pressure ceiling at {ceiling:.1f} m"):
        body.mass_properties(ceiling + 1.0)


def cloud(mass, center, tensor):
    """Six point masses with the given mass, centroid and inertia about it."""
    values, vectors = np.linalg.eigh(tensor)
    second = values.sum() / 2 - values  # principal second moments of mass
    points = []
    for j in range(3):
        arm = math.sqrt(3 * second[j] / mass) * vectors[:, j]
        points += [(mass / 6, center + arm), (mass / 6, center - arm)]
    return points


def test_mass_centre_and_inertia_against_a_direct_sum():
    body = gas_body(superpressure=300.0)
    props = body.mass_properties(1200.0)
    state, g = props.gas, body.gas
    points = (cloud(body.mass, g.structure_center.vector(), body.inertia.tensor())
              + cloud(state.gas_mass, g.gas_center.vector(),
                      state.gas_mass * np.diag(g.gas_gyration.vector() ** 2))
              + cloud(state.ballonet_mass, g.ballonet_center.vector(),
                      state.ballonet_mass * np.diag(g.ballonet_gyration.vector() ** 2)))
    mass = sum(m for m, _ in points)
    center = sum(m * r for m, r in points) / mass
    inertia = sum(m * ((r - center) @ (r - center) * np.eye(3)
                       - np.outer(r - center, r - center)) for m, r in points)
    assert props.mass == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(props.center, center, rtol=0, atol=1e-12)
    np.testing.assert_allclose(props.inertia, inertia, rtol=1e-10, atol=1e-6)
    np.testing.assert_allclose(props.attachment, body.attachment.vector() - center, atol=1e-12)
    np.testing.assert_allclose(props.center_of_buoyancy, -center, atol=1e-12)


def test_a_body_without_gas_keeps_its_fields_exactly():
    sys = tc.load_case("delaurier1972")
    body = sys.body
    props = body.mass_properties()
    assert props.mass == body.mass and props.gas is None
    assert np.array_equal(props.inertia, body.inertia.tensor())
    assert np.array_equal(props.attachment, body.attachment.vector())
    assert np.array_equal(props.center_of_buoyancy, body.center_of_buoyancy.vector())
    eq = sys.equilibrium()
    assert eq.mass == body.mass and eq.ballonet_fill is None and eq.pressure_ceiling is None
    assert "ballonet" not in str(eq) and "body mass" in str(eq)


def test_the_ballonet_case_reproduces_the_paper_at_its_operating_point():
    gas = tc.load_case("delaurier1972_ballonet")
    fixed = tc.load_case("delaurier1972")
    eq = gas.equilibrium()
    props = eq.mass_properties
    assert props.mass / SLUG == pytest.approx(386.5, rel=1e-7)
    np.testing.assert_allclose(props.center / FT, [-72.65, 0.0, 6.16], atol=1e-6)
    np.testing.assert_allclose(props.inertia, fixed.body.inertia.tensor(), rtol=1e-8)
    assert eq.altitude == pytest.approx(fixed.equilibrium().altitude, rel=1e-8)
    for plane in tc.PLANES:
        assert tc.roots(gas, plane).dominant == pytest.approx(
            tc.roots(fixed, plane).dominant, rel=1e-6)
    assert eq.pressure_ceiling / FT == pytest.approx(10000.0, rel=1e-9)


def test_a_map_over_cable_length_follows_the_gas_model():
    sys = tc.load_case("delaurier1972_ballonet")
    lengths = np.array([1000.0, 2500.0, 5000.0]) * FT
    m = tc.sweep(sys, {"cable.length": lengths}, planes=("longitudinal",), progress=False)
    assert (m.status == "ok").all()
    masses = []
    hull, superpressure = sys.body.volume, sys.body.gas.superpressure
    p, t = isa_by_hand(10000 * FT)  # the helium fills the hull there
    gas_mass = hull * (p + superpressure) / (R_HELIUM * t)
    for k, altitude in enumerate(m.data["altitude"]):
        p, t = isa_by_hand(altitude)
        inside = p + superpressure
        air = (hull - gas_mass * R_HELIUM * t / inside) * inside / (_R_AIR * t)
        masses.append(sys.body.mass + gas_mass + air)
        assert m.data["ballonet_fill"][k] > 0
    np.testing.assert_allclose(m.data["mass"], masses, rtol=1e-8)
    assert np.ptp(m.data["mass"]) > 20 * SLUG  # the ballonet air follows the altitude
    np.testing.assert_allclose(m.data["pressure_ceiling"], 10000 * FT, rtol=1e-9)
    assert "ballonet_fill" in m.to_csv().splitlines()[0]
    import matplotlib.pyplot as plt

    ax = m.plot_equilibrium("mass")
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), m.data["mass"])
    plt.close("all")


def test_equilibrium_above_the_pressure_ceiling_is_refused_with_the_ceiling():
    sys = tc.load_case("delaurier1972_ballonet").replace(
        {"body.gas.launch_altitude": "3000 ft", "cable.length": "5000 ft"})
    with pytest.raises(tc.EquilibriumError, match="above its pressure ceiling at 914.4 m"):
        sys.equilibrium()
    eqs = tc.solve_equilibria([sys])
    assert isinstance(eqs[0], tc.EquilibriumError) and "pressure ceiling" in str(eqs[0])


def test_fewer_map_points_fail_than_with_a_fixed_mass():
    """The paper's balloon on 6000 ft of cable in a 20 ft/s wind: the fixed mass is blown down;
    the ballonet balloon, lighter by the air it expelled, flies."""
    case = {"cable.length": "6000 ft", "environment.wind_speed": "20 ft/s"}
    with pytest.raises(tc.EquilibriumError):
        tc.load_case("delaurier1972").replace(case).equilibrium()
    eq = tc.load_case("delaurier1972_ballonet").replace(case).equilibrium()
    assert eq.mass < 386.5 * SLUG and eq.ballonet_fill < 0.1696


BASE = {
    "cable": {"length": 1000.0, "diameter": 0.01, "mass_per_length": 0.1},
    "body": {"mass": 2000.0, "volume": HULL, "inertia": {"xx": 1e5, "yy": 4e5, "zz": 3.5e5},
             "attachment": {"x": 0.0, "z": 10.0}, "gas": {"mass": 600.0}},
}


def case_with(path, value):
    import copy

    data = copy.deepcopy(BASE)
    node = data
    *parents, last = path.split(".")
    for name in parents:
        node = node.setdefault(name, {})
    if value is None:
        node.pop(last, None)
    else:
        node[last] = value
    return data


@pytest.mark.parametrize("path, value, field, words", [
    ("body.gas.fill_fraction", 0.5, "body.gas.mass", "either"),
    ("body.gas.mass", None, "body.gas.mass", "either"),
    ("body.gas.fill_fraction", 1.5, "body.gas.fill_fraction", "<= 1"),
    ("body.gas.gas_constant", 2000.0, "body.gas.gas_constant", "custom"),
    ("body.gas.gas", "xenon", "body.gas.gas", "helium"),
    ("body.gas.superpressure", -5.0, "body.gas.superpressure", ">= 0"),
    ("body.gas.mass", 5e4, "body.gas.mass", "overfill"),
    ("body.volume", None, "body.volume", "hull volume"),
    ("body.gas.gas_center.x", "2 kg", "body.gas.gas_center.x", "length"),
    ("environment.density", 1.2, "environment.fluid", "isa"),
    ("body.gas.ballonet_gyration.y", -1.0, "body.gas.ballonet_gyration.y", ">= 0"),
    ("body.gas.gas_gyration", {"x": 1.0, "y": 5.0}, "body.gas.gas_gyration.y", "I_x <= I_y"),
])
def test_bad_gas_input_is_a_case_error(path, value, field, words):
    data = case_with(path, value)
    with pytest.raises(tc.CaseError) as info:
        case_from_dict(data)
    assert info.value.field == field
    assert words in str(info.value)


def test_custom_gas_and_hydrogen():
    hydrogen = gas_body(gas="hydrogen", mass=300.0)
    custom = gas_body(gas="custom", gas_constant=8.314462618 / 2.01588e-3, mass=300.0)
    assert hydrogen.mass_properties(800.0).mass == pytest.approx(
        custom.mass_properties(800.0).mass, rel=1e-14)
    assert case_from_dict(BASE).equilibrium().mass > 2600.0


# ---------------------------------------------------------------------------------------------
# Derivatives over the operating point
# ---------------------------------------------------------------------------------------------

SPEEDS = [3.0, 6.0, 9.0, 12.0]
ALTITUDES = [300.0, 1200.0, 2400.0]
C_MQ = [[-0.30, -0.35, -0.45], [-0.32, -0.353, -0.40], [-0.20, -0.25, -0.36],
        [-0.10, -0.30, -0.31]]


def table(**grids):
    return tc.DerivativeTable(wind_speeds=SPEEDS, altitudes=ALTITUDES, **grids)


def test_table_is_exact_at_the_nodes_and_bounded_between_them():
    t = table(C_mq=C_MQ, C_zw=[[-1.9] * 3] * 4)
    for i, u in enumerate(SPEEDS):
        for j, h in enumerate(ALTITUDES):
            assert t.at(u, h)["C_mq"] == pytest.approx(C_MQ[i][j], abs=1e-15)
    grid = np.array(C_MQ)
    for u in np.linspace(SPEEDS[0], SPEEDS[-1], 23):
        for h in np.linspace(ALTITUDES[0], ALTITUDES[-1], 19):
            i = min(np.searchsorted(SPEEDS, u, side="right") - 1, len(SPEEDS) - 2)
            j = min(np.searchsorted(ALTITUDES, h, side="right") - 1, len(ALTITUDES) - 2)
            cell = grid[i:i + 2, j:j + 2]
            value = t.at(u, h)["C_mq"]
            assert cell.min() - 1e-12 <= value <= cell.max() + 1e-12
            assert t.at(u, h)["C_zw"] == pytest.approx(-1.9, abs=1e-14)


@pytest.mark.parametrize("u, h, field, words", [
    (2.0, 1000.0, "body.derivative_table.wind_speeds", "3 to 12 m/s"),
    (13.0, 1000.0, "body.derivative_table.wind_speeds", "3 to 12 m/s"),
    (5.0, 100.0, "body.derivative_table.altitudes", "300 to 2400 m"),
    (5.0, 3000.0, "body.derivative_table.altitudes", "300 to 2400 m"),
])
def test_table_errors_outside_name_the_axis_and_its_range(u, h, field, words):
    with pytest.raises(tc.CaseError) as info:
        table(C_mq=C_MQ).at(u, h)
    assert info.value.field == field and words in str(info.value)


@pytest.mark.parametrize("grids, field, words", [
    ({"C_mq": [[1.0, 2.0]] * 4}, "body.derivative_table.C_mq", "4 rows"),
    ({"C_mq": [[1.0, 2.0, "x"]] * 4}, "body.derivative_table.C_mq[0][2]", "finite"),
    ({"C_mq": [[1.0, 2.0, 5e3]] * 4}, "body.derivative_table.C_mq[0][2]", "1000"),
    ({}, "body.derivative_table.C_xu", "at least one"),
])
def test_bad_tables_are_case_errors(grids, field, words):
    with pytest.raises(tc.CaseError) as info:
        table(**grids)
    assert info.value.field == field and words in str(info.value)
    with pytest.raises(tc.CaseError) as info:
        tc.DerivativeTable(wind_speeds=[3.0, 2.0], altitudes=ALTITUDES, C_mq=[[0.0] * 3] * 2)
    assert info.value.field == "body.derivative_table.wind_speeds"


def test_every_sweep_point_uses_its_own_operating_point():
    """C_mq tabulated over the wind: each point of a wind sweep has the roots of the fixed
    derivatives taken at its own wind speed and altitude (a second, independent formulation)."""
    base = tc.load_case("delaurier1972_ballonet")
    speeds = np.array([10.0, 25.0, 40.0]) * FT
    t = tc.DerivativeTable(wind_speeds=[2.0, 8.0, 14.0], altitudes=[0.0, 3000.0],
                           C_mq=[[-0.2, -0.25], [-0.5, -0.6], [-0.9, -1.0]],
                           C_nr=[[-0.3, -0.3], [-0.6, -0.7], [-0.9, -0.9]])
    varying = base.replace("body.derivative_table", t)
    m = tc.sweep(varying, {"environment.wind_speed": speeds}, progress=False,
                 certify_every=1)
    for k, u in enumerate(speeds):
        eq = varying.replace("environment.wind_speed", u).equilibrium()
        values = t.at(eq.wind_at_body, eq.altitude)
        fixed = base.replace({"environment.wind_speed": u, "body.derivatives.C_mq":
                              values["C_mq"], "body.derivatives.C_nr": values["C_nr"]})
        for plane in tc.PLANES:
            assert m[plane].root[k] == pytest.approx(tc.roots(fixed, plane).dominant, rel=1e-6)
    assert abs(m["longitudinal"].root[0] - m["longitudinal"].root[2]) > 1e-3


def test_a_derivative_function_and_its_errors():
    base = tc.load_case("delaurier1972")
    calls = []

    def c_mq(wind_speed, altitude):
        calls.append((wind_speed, altitude))
        return {"C_mq": -0.353 * wind_speed / 6.096}

    sys = base.replace("body.derivative_function", c_mq)
    assert tc.roots(sys, "longitudinal").dominant == pytest.approx(
        tc.roots(base, "longitudinal").dominant, rel=1e-9)
    eq = sys.equilibrium()
    assert calls[0] == (pytest.approx(eq.wind_at_body), pytest.approx(eq.altitude))
    for bad, field in (({"C_mqq": 1.0}, "body.derivative_function"),
                       ({"C_mq": math.nan}, "body.derivatives.C_mq at wind")):
        broken = base.replace("body.derivative_function", lambda u, h, bad=bad: bad)
        with pytest.raises(tc.CaseError) as info:
            tc.roots(broken, "longitudinal")
        assert info.value.field.startswith(field)
    with pytest.raises(tc.CaseError, match="callable"):
        base.replace("body.derivative_function", 3.0)


def test_a_derivative_table_in_a_case_file_round_trips(tmp_path):
    sys = tc.load_case("delaurier1972").replace("body.derivative_table", table(C_mq=C_MQ))
    path = tc.save_case(sys, tmp_path / "t.toml")
    assert tc.load_case(path).body.derivative_table == sys.body.derivative_table
    text = path.read_text()
    assert "[body.derivative_table]" in text


def test_static_curves_of_the_operating_point():
    """A function giving the lift slope of each wind speed: each point of a wind sweep has the
    equilibrium and roots of the fixed curves of its own wind speed."""
    import dataclasses

    base = tc.load_case("delaurier1972")
    aero = base.body.aerodynamics

    def curves(wind_speed, altitude):
        slope = 1.907 * (1.0 + 0.05 * (wind_speed - 6.096)) * (1.0 - 1e-5 * (altitude - 1195.0))
        return dataclasses.replace(aero, lift=tc.Curve(coefficients=(0.0, slope)))

    varying = base.replace("body.aerodynamics_function", curves)
    speeds = np.array([10.0, 30.0]) * FT
    m = tc.sweep(varying, {"environment.wind_speed": speeds}, progress=False, certify_every=1)
    for k, u in enumerate(speeds):
        eq = varying.replace("environment.wind_speed", u).equilibrium()
        fixed = base.replace({"environment.wind_speed": u,
                              "body.aerodynamics": curves(eq.wind_at_body, eq.altitude)})
        fixed_eq = fixed.equilibrium()
        assert eq.lift == pytest.approx(fixed_eq.lift, rel=1e-7)
        assert m.data["tension_top"][k] == pytest.approx(fixed_eq.tension_top, rel=1e-7)
        for plane in tc.PLANES:
            assert m[plane].root[k] == pytest.approx(tc.roots(fixed, plane).dominant, rel=1e-6)
    with pytest.raises(tc.CaseError, match="StaticAerodynamics"):
        base.replace("body.aerodynamics_function", lambda u, h: {"lift": 1.0}).equilibrium()


def test_the_report_shows_the_gas_model_and_the_mass_over_the_map():
    import importlib

    report = importlib.import_module("tethercs.report")
    sys = tc.load_case("delaurier1972_ballonet")
    m = tc.stability_map(sys, wind_speed=[3.0, 6.0], cable_length=[600.0, 1200.0],
                         progress=False)
    assert "mass-map" in report._maps_section(m)
    assert "Lifting gas (helium) and ballonet" in report._inputs_section(sys)
    from tethercs.text_report import case_summary

    assert "pressure ceiling" in case_summary(sys) and "structure mass" in case_summary(sys)


def test_the_gas_case_round_trips_through_a_case_file(tmp_path):
    sys = tc.load_case("delaurier1972_ballonet")
    again = tc.load_case(tc.save_case(sys, tmp_path / "gas.toml"))
    assert again.body == sys.body
