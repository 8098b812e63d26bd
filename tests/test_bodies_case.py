"""Bodies along the cable in case files and model objects: reading, writing, replacing, and
every rejected field named with the body."""

import pytest

import tethercs as tc
from tethercs.case import case_from_dict, case_to_dict
from tethercs.frequency import cable_port


@pytest.fixture(scope="module")
def base():
    return case_to_dict(tc.load_case("delaurier1972"))


def _with(base, bodies):
    data = {**base, "cable": {**base["cable"], "bodies": bodies}}
    return case_from_dict(data)


RIGID = {"name": "lower", "position": "1000 ft", "mass": 100.0,
         "inertia": {"xx": 50.0, "yy": 80.0, "zz": 80.0}, "volume": 200.0,
         "lower_attachment": {"x": 0.0, "z": 2.0}, "upper_attachment": {"x": 0.0, "z": -2.0}}


def test_point_and_rigid_tables_read_write_and_replace(base):
    sys = _with(base, [dict(RIGID), {"name": "payload", "position": "2000 ft",
                                     "mass": "10 slug", "drag_area": "2 ft^2"}])
    lower, payload = sys.cable.bodies
    assert isinstance(lower, tc.RigidBody) and isinstance(payload, tc.PointBody)
    assert payload.position == pytest.approx(2000 * 0.3048, rel=1e-15)
    assert lower.upper_attachment.z == -2.0
    again = case_from_dict(case_to_dict(sys))
    assert again.cable.bodies == sys.cable.bodies
    moved = sys.replace("cable.bodies.payload.position", "1500 ft")
    assert moved.cable.bodies[1].position == pytest.approx(1500 * 0.3048)
    assert moved.cable.bodies[0] == lower


BAD = [
    ([{"name": "p", "position": "5000 ft"}], "cable.bodies.p.position", "strictly inside"),
    ([{"name": "p", "position": 0.0}], "cable.bodies.p.position", "> 0"),
    ([{"name": "p", "position": -3.0}], "cable.bodies.p.position", "> 0"),
    ([{"name": "a", "position": 300.0}, {"name": "b", "position": 200.0}],
     "cable.bodies.b.position", "listed from the anchor up"),
    ([{"name": "a", "position": 300.0}, {"name": "b", "position": 300.0}],
     "cable.bodies.b.position", "distinct positions"),
    ([{"name": "a", "position": 100.0}, {"name": "a", "position": 200.0}],
     "cable.bodies.a.name", "not used by another"),
    ([{"name": "p", "position": 10.0, "massx": 1.0}], "cable.bodies.p.massx", "did you mean"),
    ([{"name": "p", "position": 10.0, "mass": -1.0}], "cable.bodies.p.mass", ">= 0"),
    ([{"name": "p", "position": 10.0, "buoyancy": 1.0, "volume": 1.0}],
     "cable.bodies.p.volume", "not both"),
    ([{"position": 10.0}], "cable.bodies[0].name", "required"),
    ([{"name": "body", "position": 10.0}], "cable.bodies[0].name", "not 'body'"),
    ([{"name": "9x", "position": 10.0}], "cable.bodies[0].name", "starting with a letter"),
    ([{k: v for k, v in RIGID.items() if k != "upper_attachment"}],
     "cable.bodies.lower.upper_attachment", "required"),
    ([{**RIGID, "inertia": {"xx": 1.0, "yy": 1.0, "zz": 1.0, "xz": 3.0}}],
     "cable.bodies.lower.inertia.xz", "positive definite"),
    ([{**RIGID, "attachment": {"x": 0.0}}], "cable.bodies.lower.attachment", "one of"),
    ({"name": "p"}, "cable.bodies", "array of tables"),
]


@pytest.mark.parametrize("bodies, field, words", BAD)
def test_bad_bodies_are_named(base, bodies, field, words):
    with pytest.raises(tc.CaseError) as info:
        _with(base, bodies)
    assert info.value.field == field
    assert words in str(info.value)


def test_python_objects_are_checked_by_the_cable():
    cable = tc.load_case("delaurier1972").cable
    with pytest.raises(tc.CaseError, match="cable.bodies.p.position"):
        tc.Cable(length=cable.length, diameter=cable.diameter,
                 mass_per_length=cable.mass_per_length,
                 bodies=(tc.PointBody(name="p", position=2 * cable.length),))
    with pytest.raises(tc.CaseError, match="PointBody or tethercs.RigidBody"):
        tc.Cable(length=10.0, diameter=0.01, mass_per_length=0.1, bodies=("p",))
    with pytest.raises(tc.CaseError, match="cable.bodies.nobody"):
        tc.load_case("delaurier1972").replace("cable.bodies.nobody.position", 1.0)


BODY_CASES = ("delaurier1972_payload", "tandem_aerostat", "towed_depressor")


@pytest.mark.parametrize("name", BODY_CASES)
def test_packaged_cases_with_bodies(name):
    sys = tc.load_case(name)
    assert sys.cable.bodies and name in dict(tc.list_cases())
    eq = sys.equilibrium()
    assert len(eq.bodies) == len(sys.cable.bodies)
    for body, state in zip(sys.cable.bodies, eq.bodies):
        assert state.name == body.name and 0.0 < state.z < eq.height
        assert f"{body.name}: tension below" in str(eq)
    rs = tc.roots(sys, "lateral")
    assert rs.certified


@pytest.mark.parametrize("name", BODY_CASES)
def test_packaged_case_values_have_sources(name):
    from pathlib import Path

    text = (Path(tc.__file__).parent / "cases" / f"{name}.toml").read_text()
    for line in text.splitlines():
        if "=" in line and not line.startswith(("#", "name", "description")):
            assert "#" in line, f"value without a source comment: {line}"


def test_sweep_over_a_body_along_the_cable_matches_direct_roots():
    # the sweep's Newton continuation against certified roots of each point's system
    sys = tc.load_case("delaurier1972_payload")
    positions = [400.0, 800.0]
    result = tc.sweep(sys, {"cable.bodies.payload.position": positions}, progress=False)
    for k, position in enumerate(positions):
        direct = tc.roots(sys.replace("cable.bodies.payload.position", position), "lateral")
        assert result["lateral"].root[k] == pytest.approx(direct.dominant, rel=1e-7)


def test_analyses_without_junctions_refuse_bodies_by_name():
    # nothing may silently drop a body: each analysis that cannot take one says so
    sys = tc.load_case("delaurier1972_payload")
    lin = tc.linearize(sys)
    calls = [lambda: cable_port(lin.lateral.cable, [0.1j])]
    for call in calls:
        with pytest.raises(tc.CaseError, match="cable.bodies.*'payload'.*not support"):
            call()
    # the nonlinear and lumped models take point and rigid bodies
    # (tests/test_bodies_nonlinear.py, tests/test_bodies_rigid_lumped.py)
