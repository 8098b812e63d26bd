"""``tethercs design``: a specification file with units, the designed case written back, and
bad specifications rejected in one line."""

import json

import pytest
from cli_helpers import one_line_error, run

import tethercs as tc

SPEC = """
planes = ["longitudinal", "lateral"]
[[variables]]
name = "body.attachment.x"
lower = "0 ft"
upper = "65 ft"
[constraints]
angle_of_attack = ["-15 deg", "15 deg"]
"""


def test_design_reads_units_and_saves_the_case(capsys, tmp_path):
    spec, saved = tmp_path / "design.toml", tmp_path / "designed.toml"
    spec.write_text(SPEC)
    code, out, err = run(capsys, "design", "delaurier1972", "--set",
                         "environment.wind_speed=3 m/s", "--spec", str(spec), "--json",
                         "--save", str(saved))
    assert code == 0, err
    data = json.loads(out)
    # The optimum of tests/test_design.py (a dense scan gives 11.695 m); 65 ft parsed to SI.
    assert data["variables"]["body.attachment.x"] == pytest.approx(11.695, abs=5e-3)
    assert data["certified"] and data["final_abscissa"] < data["initial_abscissa"]
    assert data["units"]["variables.body.attachment.x"] == "m"
    assert data["units"]["final_abscissa"] == "1/s" and data["units"]["dominant"] == "rad/s"
    assert f"Designed case written to {saved}" in err
    assert tc.load_case(saved).body.attachment.x == pytest.approx(
        data["variables"]["body.attachment.x"], rel=1e-9)


@pytest.mark.parametrize("text, needle", [
    ('[[variables]]\nname = "body.attachment.x"\nlower = "3 ft"\nupper = "1 ft"\n',
     "design.variables[0].upper"),
    ('[[variables]]\nname = "body.attachment.x"\nlower = "3 kg"\nupper = "5 ft"\n',
     "design.variables[0].lower"),
    ('speed = 3\n', "design.speed"),
    ('[[variables]]\nname = "body.attachment.x"\nlower = 0\nupper = 1\n'
     '[constraints]\nangle_of_attack = ["5 deg", "1 deg"]\n', "design.constraints"),
    ('[[variables]]\nname = "body.attachment.x"\nlower = 0\nupper = 1\n[fins]\nspan = 3\n',
     "design.fins.span"),
    ('objective = \n', "design"),
])
def test_bad_specifications_give_one_line(capsys, tmp_path, text, needle):
    spec = tmp_path / "design.toml"
    spec.write_text(text)
    code, _, err = run(capsys, "design", "delaurier1972", "--spec", str(spec))
    assert needle in one_line_error(code, err)


def test_missing_specification_file(capsys, tmp_path):
    code, _, err = run(capsys, "design", "delaurier1972", "--spec", str(tmp_path / "no.toml"))
    assert "no.toml" in one_line_error(code, err)
