"""Case files: the packaged DeLaurier case, every rejected field, and exact round trips."""

import copy
import dataclasses
import math
import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tethercs as tc
from tethercs.case import case_from_dict, case_to_dict

FT = 0.3048  # exact
SLUG = 14.5939029  # kg, to 9 figures: comparisons with it use rel=1e-8
DEG = math.pi / 180


# ----------------------------------------------------------------------------------------------
# The packaged case


def test_packaged_case_has_the_papers_values_in_si(delaurier):
    sys = delaurier
    assert sys.name == "delaurier1972" and sys.display_units == "US"
    assert sys.cable.length == pytest.approx(4000 * FT, rel=1e-15)
    assert sys.cable.diameter == pytest.approx(2 * 0.0323 * FT, rel=1e-15)
    assert sys.cable.mass_per_length == pytest.approx(0.00621 * SLUG / FT, rel=1e-8)
    assert sys.cable.normal_drag_coefficient == 1.19
    assert sys.cable.tangential_drag_coefficient == 0.035
    assert sys.environment.wind_speed == pytest.approx(20 * FT, rel=1e-15)
    assert sys.environment.fluid == "isa" and sys.environment.ground_altitude == 0.0
    body = sys.body
    assert body.mass == pytest.approx(386.5 * SLUG, rel=1e-8)
    assert body.volume == pytest.approx(2.0e5 * FT**3, rel=1e-15) and body.buoyancy is None
    assert body.reference_length == pytest.approx(138 * FT, rel=1e-15)
    assert body.reference_area == pytest.approx(3420 * FT**2, rel=1e-15)
    # paper eq (30): S = V^(2/3), printed to 4 figures
    assert body.reference_area == pytest.approx(body.volume ** (2 / 3), rel=2e-4)
    inertia = [body.inertia.xx, body.inertia.yy, body.inertia.zz, body.inertia.xz]
    expected = [v * SLUG * FT**2 for v in (8.906e4, 4.7801e5, 4.2255e5, 5.681e4)]
    assert inertia == pytest.approx(expected, rel=1e-8)
    assert (body.center_of_buoyancy.x, body.center_of_buoyancy.z) == pytest.approx(
        (2.15 * FT, -6.16 * FT), rel=1e-15)
    assert (body.attachment.x, body.attachment.z) == pytest.approx((16.98 * FT, 33.84 * FT),
                                                                   rel=1e-15)


def test_packaged_case_static_curves(delaurier):
    aero = delaurier.body.aerodynamics
    alpha0 = 3.91 * DEG
    assert aero.lift.coefficients == (0.0, 1.907) and aero.lift.alpha_ref == 0.0
    assert aero.drag.coefficients == (0.06, 0.20)
    assert aero.drag.alpha_ref == pytest.approx(alpha0, rel=1e-15)
    assert aero.pitching_moment.coefficients == (0.0, -0.189)
    assert aero.pitching_moment.alpha_ref == pytest.approx(alpha0, rel=1e-15)
    # MODEL.md 8: C_L0 = 0.13 at alpha0, C_D0 = 0.06, trim moment zero
    assert aero.lift(alpha0) == pytest.approx(0.13, abs=5e-4)
    assert aero.drag(alpha0) == pytest.approx(0.06, rel=1e-14)
    assert aero.pitching_moment(alpha0) == pytest.approx(0.0, abs=1e-15)


# paper eqs (33), (34), read as in MODEL.md 6
PAPER_DERIVATIVES = dict(
    C_xu=0, C_xa1=-0.24, C_zu=0, C_za1=0, C_mu=0, C_ma1=0.0156, C_xw=-0.070, C_xa3=0,
    C_zw=-1.967, C_za3=-1.32, C_mw=-0.189, C_ma3=0.121, C_xq=0, C_zq=-1.037, C_m_alpha2=-0.089,
    C_mq=-0.353, C_Yv=-1.91, C_Ya2=-1.32, C_nv=0.117, C_na2=-0.121, C_lv=-0.090, C_la2=-0.086,
    C_Yr=1.264, C_nr=-0.533, C_n_alpha3=-0.089, C_lr=0.0271, C_Yp=0.133, C_np=-0.056,
    C_lp=-0.096, C_l_alpha1=-0.006)


def test_packaged_case_derivatives(delaurier):
    derivatives = delaurier.body.derivatives
    assert derivatives.time_scale == "half_length"
    assert derivatives.u_reading == "coefficient_only"
    for name in tc.LONGITUDINAL_DERIVATIVES + tc.LATERAL_DERIVATIVES:
        assert getattr(derivatives, name) == PAPER_DERIVATIVES.get(name, 0.0), name


def test_packaged_case_is_listed_and_every_value_is_commented():
    cases = dict(tc.list_cases())
    assert "delaurier1972" in cases and "DeLaurier" in cases["delaurier1972"]
    for name in cases:
        assert tc.load_case(name).name == name
    text = (Path(tc.__file__).parent / "cases" / "delaurier1972.toml").read_text()
    for line in text.splitlines():
        if "=" in line and not line.startswith(("#", "name", "description")):
            assert "#" in line, f"value without a source comment: {line}"


# ----------------------------------------------------------------------------------------------
# Rejected input, through files


BASE = {
    "name": "check",
    "cable": {"length": "100 m", "diameter": 0.005, "mass_per_length": 0.1},
    "body": {"mass": 10.0, "buoyancy": 1100.0,
             "inertia": {"xx": 1.0, "yy": 1.0, "zz": 1.0}, "attachment": {"z": 0.5}},
    "environment": {"density": 0.0},
}


def _with(path, value):
    """BASE with the key at dotted ``path`` set to ``value`` (None deletes it)."""
    data = copy.deepcopy(BASE)
    *tables, key = path.split(".")
    table = data
    for name in tables:
        table = table.setdefault(name, {})
    if value is None:
        del table[key]
    else:
        table[key] = value
    return data


def _load(tmp_path, data):
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(data))
    return tc.load_case(path)


def test_base_case_is_valid(tmp_path):
    sys = _load(tmp_path, BASE)
    assert sys.cable.length == 100.0 and sys.name == "check"
    # "density = ..." alone selects the constant fluid
    assert sys.environment.fluid == "constant" and sys.environment.density == 0.0
    assert sys.display_units == "SI"


TABLE = ["0 deg", "5 deg"]
REJECTED = [
    # non-positive sizes and masses (the model's ranges, reported with the text as written)
    ("body.mass", -1.0, "body.mass", "> 0"),
    ("body.mass", 0, "body.mass", "> 0"),
    ("body.mass", "-2 slug", "body.mass", "'-2 slug'"),
    ("cable.length", "0 ft", "cable.length", "> 0"),
    ("cable.length", -3.0, "cable.length", "> 0"),
    ("cable.diameter", 0.0, "cable.diameter", "> 0"),
    ("cable.diameter", "-1 mm", "cable.diameter", "> 0"),
    ("cable.mass_per_length", 0.0, "cable.mass_per_length", "> 0"),
    ("body.inertia.yy", "0 slug*ft^2", "body.inertia.yy", "> 0"),
    ("body.inertia.xz", 1.0, "body.inertia.xz", "positive definite"),
    ("environment.wind_speed", "-5 ft/s", "environment.wind_speed", ">= 0"),
    ("cable.normal_drag_coefficient", 4.0, "cable.normal_drag_coefficient", "<= 3"),
    # units
    ("cable.length", "100 fet", "cable.length", "known unit"),
    ("cable.length", "abc", "cable.length", "number followed by a unit"),
    ("cable.length", "100", "cable.length", "a unit after the number"),
    ("cable.length", "100 kg", "cable.length", "right dimension"),
    ("body.attachment.x", "1 kg", "body.attachment.x", "right dimension"),
    ("body.center_of_buoyancy.z", "2 deg", "body.center_of_buoyancy.z", "right dimension"),
    ("body.inertia.xx", "1 slug*ft", "body.inertia.xx", "moment of inertia"),
    ("cable.length", True, "cable.length", "length"),
    ("cable.length", [1.0], "cable.length", "length"),
    # choices and integers
    ("environment.fluid", "helium", "environment.fluid", "'isa', 'constant'"),
    ("cable.tangential_drag_reference", "radius", "cable.tangential_drag_reference", "one of"),
    ("body.derivatives", {"time_scale": "hours"}, "body.derivatives.time_scale", "one of"),
    ("analysis.order", 3, "analysis.order", "2, 4"),
    ("analysis.order", 4.0, "analysis.order", "integer"),
    ("analysis.segments", 0, "analysis.segments", "from 1"),
    ("analysis.in_plane", 2, "analysis.in_plane", "'delaurier'"),
    ("display_units", "metric", "display_units", "'SI' or 'US'"),
    ("name", 5, "name", "a string"),
    # cross-field checks
    ("body.volume", "2 m^3", "body.volume", "not both"),
    ("environment.fluid", "isa", "environment.density", "only with fluid = 'constant'"),
    ("body.derivatives", {"C_zw": -1.0}, "body.reference_length", "required"),
    # static curves
    ("body.aerodynamics", {"lift": {"alpha": ["0 deg", "0 deg"], "values": [0, 1]}},
     "body.aerodynamics.lift.alpha", "strictly increasing"),
    ("body.aerodynamics", {"drag": {"alpha": ["5 deg", "1 deg"], "values": [0, 1]}},
     "body.aerodynamics.drag.alpha", "strictly increasing"),
    ("body.aerodynamics", {"drag": {"alpha": TABLE, "values": [0.1]}},
     "body.aerodynamics.drag.values", "as many values"),
    ("body.aerodynamics", {"drag": {"alpha": TABLE, "values": [0, 1], "coefficients": [1]}},
     "body.aerodynamics.drag", "not both"),
    ("body.aerodynamics", {"drag": {"alpha": ["0 deg", "5 m"], "values": [0, 1]}},
     "body.aerodynamics.drag.alpha[1]", "angle"),
    ("body.aerodynamics", {"drag": {"coefficients": 0.06}},
     "body.aerodynamics.drag.coefficients", "a list"),
    ("body.aerodynamics", {"drag": {"coefficients": [0.06, "0.2 m"]}},
     "body.aerodynamics.drag.coefficients[1]", "rad^-1"),
    ("body.aerodynamics", {"lift": {"alpha_ref": "3 ft"}}, "body.aerodynamics.lift.alpha_ref",
     "angle"),
    # unknown keys list the allowed ones
    ("cable.lenght", 100.0, "cable.lenght", "one of length, diameter"),
    ("body.inertia.xy", 1.0, "body.inertia.xy", "one of xx, yy, zz, xz"),
    ("bodyy", {}, "bodyy", "top level: one of cable, body"),
    ("body.aerodynamics", {"lift": {"slope": 1.0}}, "body.aerodynamics.lift.slope",
     "one of coefficients, alpha_ref, alpha, values"),
    ("body.aerodynamics", {"side_force": {}}, "body.aerodynamics.side_force",
     "one of lift, drag, pitching_moment"),
    ("body.derivatives", {"C_xz": 1.0}, "body.derivatives.C_xz", "C_xu"),
    ("body.derivatives", {"convention": "etkin"}, "body.derivatives.convention",
     "'delaurier1972'"),
    # a table where a table belongs
    ("body.inertia", 5.0, "body.inertia", "a table with keys xx, yy, zz, xz"),
    # missing required keys
    ("cable.length", None, "cable.length", "required"),
    ("body.inertia", None, "body.inertia", "required"),
    ("body.inertia.yy", None, "body.inertia.yy", "required"),
    ("body.attachment", None, "body.attachment", "required"),
    ("body.mass", None, "body.mass", "required"),
    ("cable", None, "cable", "required"),
]


@pytest.mark.parametrize("path, value, field, allowed", REJECTED,
                         ids=[f"{r[0]}={r[1]!r}" for r in REJECTED])
def test_rejected_field_is_named_with_its_full_path(tmp_path, path, value, field, allowed):
    data = _with(path, value)
    if path == "body.aerodynamics" or field == "body.reference_length":
        data["body"].update(reference_length=1.0, reference_area=1.0)
        if field == "body.reference_length":
            del data["body"]["reference_length"]
    with pytest.raises(tc.CaseError) as info:
        _load(tmp_path, data)
    assert info.value.field == field
    assert str(info.value).startswith(field + " = ")
    assert allowed in str(info.value)


def test_errors_of_generic_sections_are_moved_to_the_full_path():
    # Point validates under the generic name "body.point"; the reader reports where it was.
    from tethercs.case import _construct, _Reader

    with pytest.raises(tc.CaseError) as info:
        _construct(tc.Point, {"x": float("nan")}, "body.attachment", _Reader())
    assert info.value.field == "body.attachment.x"


def test_toml_syntax_error_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\n[cable]\nlength = 4000 ft\n')
    with pytest.raises(tc.CaseError) as info:
        tc.load_case(path)
    assert info.value.field == str(path)
    assert "line 3" in str(info.value) and "valid TOML" in str(info.value)


def test_unknown_case_names_and_missing_files(tmp_path):
    with pytest.raises(tc.CaseError, match="delaurier1972"):
        tc.load_case("no_such_case")
    with pytest.raises(tc.CaseError, match="an existing .toml file"):
        tc.load_case(tmp_path / "absent.toml")
    with pytest.raises(tc.CaseError, match="packaged case"):
        tc.load_case(42)


def test_name_defaults_to_the_file_name(tmp_path):
    data = _with("name", None)
    path = tmp_path / "my_balloon.toml"
    path.write_text(tomli_w.dumps(data))
    assert tc.load_case(str(path)).name == "my_balloon"


@pytest.mark.parametrize("cable, body, expected", [
    ({"length": "4000 ft"}, {"mass": "386.5 slug"}, "US"),
    ({"length": "1200 m"}, {"mass": "5640 kg"}, "SI"),
    ({"length": "4000 ft"}, {"mass": "5640 kg", "buoyancy": "10 kN"}, "SI"),  # majority
    ({"length": 1200.0}, {"mass": 5640.0}, "SI"),
])
def test_display_units_follow_the_files_units(cable, body, expected):
    data = copy.deepcopy(BASE)
    data["cable"].update(cable)
    data["body"].update(body)
    assert case_from_dict(data).display_units == expected
    data["display_units"] = "US"  # an explicit key wins
    assert case_from_dict(data).display_units == "US"


# ----------------------------------------------------------------------------------------------
# Round trips


def test_packaged_case_round_trips_through_a_file(delaurier, tmp_path):
    path = tc.save_case(delaurier, tmp_path / "copy.toml")
    text = path.read_text()
    # US systems are written in their own units, with the shortest exact text
    assert 'length = "4000 ft"' in text and 'mass = "386.5 slug"' in text
    assert 'alpha_ref = "3.91 deg"' in text
    assert tc.load_case(path) == delaurier
    as_si = dataclasses.replace(delaurier, display_units="SI")
    path = tc.save_case(as_si, tmp_path / "si.toml")
    # SI quantities are plain numbers: the only strings are names and choices
    assert '"' not in "".join(line for line in path.read_text().splitlines()
                              if not line.startswith(("name", "description", "in_plane",
                                                     "stratification")))
    assert 'in_plane = "delaurier"' in path.read_text()  # the paper's case keeps its theory
    assert tc.load_case(path) == as_si


def test_table_curves_round_trip(tmp_path, delaurier):
    table = tc.Curve(alpha=(-0.1, 0.0, 0.05, 0.3), values=(0.01, 0.02, 0.04, 0.2))
    aero = tc.StaticAerodynamics(drag=table)
    sys = delaurier.replace("body.aerodynamics", aero)
    loaded = tc.load_case(tc.save_case(sys, tmp_path / "table.toml"))
    assert loaded == sys
    assert loaded.body.aerodynamics.drag(0.05) == pytest.approx(0.04, rel=1e-15)


def _floats(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


@st.composite
def curves(draw, name):
    kind = draw(st.sampled_from(["zero", "polynomial", "table"]))
    if kind == "polynomial":
        return tc.Curve(coefficients=draw(st.lists(_floats(-10, 10), min_size=1, max_size=4)),
                        alpha_ref=draw(_floats(-1, 1)), name=name)
    if kind == "table":
        alpha = sorted(draw(st.lists(_floats(-1.5, 1.5), min_size=2, max_size=6, unique=True)))
        values = draw(st.lists(_floats(-2, 2), min_size=len(alpha), max_size=len(alpha)))
        return tc.Curve(alpha=alpha, values=values, name=name)
    return tc.Curve(name=name)


@st.composite
def systems(draw):
    positive = _floats(1e-4, 1e7)
    cable = tc.Cable(
        length=draw(_floats(1e-4, 1e6)), diameter=draw(_floats(1e-4, 1.0)),
        mass_per_length=draw(_floats(1e-4, 1e4)),
        normal_drag_coefficient=draw(_floats(0, 3)),
        tangential_drag_coefficient=draw(_floats(0, 1)),
        tangential_drag_reference=draw(st.sampled_from(["diameter", "circumference"])),
        added_mass_coefficient=draw(_floats(0, 5)))
    xx, zz = draw(positive), draw(positive)
    inertia = tc.Inertia(xx=xx, yy=draw(positive), zz=zz,
                         xz=draw(_floats(-0.9, 0.9)) * math.sqrt(xx * zz))
    point = st.builds(tc.Point, _floats(-1e3, 1e3), _floats(-1e3, 1e3))
    aerodynamics = draw(st.none() | st.builds(
        tc.StaticAerodynamics, curves("body.aerodynamics.lift"), curves("body.aerodynamics.drag"),
        curves("body.aerodynamics.pitching_moment")))
    names = tc.LONGITUDINAL_DERIVATIVES + tc.LATERAL_DERIVATIVES
    derivatives = draw(st.none() | st.builds(
        lambda values, time_scale, u_reading: tc.Derivatives(
            time_scale=time_scale, u_reading=u_reading, **values),
        st.dictionaries(st.sampled_from(names), _floats(-5, 5), max_size=8),
        st.sampled_from(["half_length", "length"]),
        st.sampled_from(["coefficient_only", "as_given"])))
    lift = draw(st.sampled_from(["none", "buoyancy", "volume"]))
    has_aero = aerodynamics is not None or derivatives is not None
    size = _floats(1e-4, 1e3)  # the body size bound of the reference length
    reference = size if has_aero else st.none() | size
    body = tc.Body(
        mass=draw(positive), inertia=inertia, attachment=draw(point),
        center_of_buoyancy=draw(point),
        buoyancy=draw(positive) if lift == "buoyancy" else None,
        volume=draw(positive) if lift == "volume" else None,
        reference_length=draw(reference), reference_area=draw(reference),
        aerodynamics=aerodynamics, derivatives=derivatives)
    constant = draw(st.booleans())
    environment = tc.Environment(
        wind_speed=draw(_floats(0, 200)), fluid="constant" if constant else "isa",
        density=draw(_floats(0, 2000)) if constant else None,
        ground_altitude=draw(_floats(-500, 20000)), gravity=draw(_floats(0.1, 100)))
    analysis = tc.Analysis(tolerance=draw(_floats(1e-13, 1e-2)),
                           segments=draw(st.none() | st.integers(1, 100000)),
                           order=draw(st.sampled_from([2, 4])))
    return tc.TetheredSystem(
        cable=cable, body=body, environment=environment, analysis=analysis,
        name=draw(st.text(max_size=20)), description=draw(st.text(max_size=40)),
        display_units=draw(st.sampled_from(["SI", "US"])))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sys=systems())
def test_random_systems_round_trip_exactly(sys):
    text = tomli_w.dumps(case_to_dict(sys))
    assert case_from_dict(tomllib.loads(text)) == sys


def test_us_values_are_written_as_the_paper_prints_them(delaurier):
    # exactness does not cost readability: no 56810.000000000001 slug*ft^2
    written = case_to_dict(delaurier)
    assert written["body"]["inertia"]["xz"] == "56810 slug*ft^2"
    assert written["cable"]["mass_per_length"] == "0.00621 slug/ft"
