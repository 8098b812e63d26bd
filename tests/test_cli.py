"""The ``tethercs`` command line: output with units, JSON, exit codes, one-line errors.

Numbers are checked against closed forms (a vertical cable in calm air, the dynamic pressure,
unit conversions by exact factors) and against the equilibrium of the paper's case as computed
independently in the model notes, never against earlier output of the command.
"""

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest
from cli_helpers import SMALL_CASE, one_line_error, run, write_case

import tethercs

LBF = 4.4482216152605  # N, exact: 0.45359237 kg x 9.80665 m/s^2
G = 9.80665


def table_values(out, label):
    """The numbers and units on the table line starting with ``label``."""
    line = next(line for line in out.splitlines() if line.startswith(label))
    return {unit: float(value) for value, unit in re.findall(r"(-?[\d.]+(?:e[+-]?\d+)?) (\S+)",
                                                              line[len(label):])}


# -- success ----------------------------------------------------------------------------------

def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert out.strip() == f"tethercs {tethercs.__version__}"


def test_cases_lists_the_packaged_case(capsys):
    code, out, _ = run(capsys, "cases")
    assert code == 0
    name, description = tethercs.list_cases()[0]
    assert re.search(rf"^{name}\s+{re.escape(description)}$", out, re.M)
    assert "delaurier1972" in out


def test_equilibrium_table_has_tension_in_newtons_and_pounds(capsys):
    code, out, _ = run(capsys, "equilibrium", "delaurier1972")
    assert code == 0
    tension = table_values(out, "cable tension at the body")
    # The two columns agree through the exact lbf factor; each is printed to 6 significant
    # digits, a rounding of up to 5e-6 relative.
    assert tension["lbf"] == pytest.approx(tension["N"] / LBF, rel=1e-5)
    # The model notes' independent equilibrium of the completed case: T0 = 1370.6 lbf, anchor
    # 587.1 lbf, quoted with a trim rounded to 3.91 deg. The top tension is compared to 0.1 %;
    # the anchor tension, the top tension less the cable's weight of about 800 lbf, amplifies
    # that rounding (measured 588.11 lbf, 0.17 % off), so it is compared to 0.3 %.
    assert tension["lbf"] == pytest.approx(1370.6, rel=1e-3)
    assert table_values(out, "cable tension at the anchor")["lbf"] == pytest.approx(587.1,
                                                                                    rel=3e-3)


def test_equilibrium_json_has_the_tension_in_si(capsys):
    code, out, _ = run(capsys, "equilibrium", "delaurier1972", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["units"]["tension_top"] == "N"
    assert data["tension_top"] == pytest.approx(1370.6 * LBF, rel=1e-3)  # as above
    assert data["altitude"] == pytest.approx(3922 * 0.3048, rel=1e-3)  # z_top = 3922 ft


def test_si_case_from_a_file_matches_the_vertical_cable(capsys, tmp_path):
    code, out, _ = run(capsys, "equilibrium", write_case(tmp_path), "--json")
    assert code == 0
    eq = json.loads(out)
    # Calm air: the cable hangs straight up, T(L) = B - m g, T(0) = T(L) - w L, w in the fluid.
    top = 500.0 - 20.0 * G
    w = (0.02 - 1.225 * math.pi * 0.005**2 / 4) * G
    assert eq["tension_top"] == pytest.approx(top, rel=1e-9)
    assert eq["tension_anchor"] == pytest.approx(top - w * 100.0, rel=1e-8)
    assert eq["angle_top"] == pytest.approx(math.pi / 2, abs=1e-9)
    # An SI case shows SI only.
    code, out, _ = run(capsys, "equilibrium", write_case(tmp_path))
    assert code == 0 and " N" in out and "lbf" not in out


def test_set_overrides_a_field_with_units(capsys, tmp_path):
    code, out, _ = run(capsys, "equilibrium", write_case(tmp_path), "--json",
                       "--set", 'environment.wind_speed="10 ft/s"', "--set", "cable.length=80")
    assert code == 0
    eq = json.loads(out)
    assert eq["dynamic_pressure"] == pytest.approx(0.5 * 1.225 * 3.048**2, rel=1e-12)
    assert eq["profile"]["s"][-1] == pytest.approx(80.0, rel=1e-12)


def test_set_reads_curve_keys_with_units(capsys):
    """Curve keys carry no field metadata: the command converts "3 deg" and lists itself."""
    code, out, _ = run(capsys, "equilibrium", "delaurier1972", "--json",
                       "--set", 'body.aerodynamics.drag.alpha_ref="3 deg"',
                       "--set", "body.aerodynamics.lift.coefficients=0, 2.0")
    assert code == 0
    expected = tethercs.load_case("delaurier1972").replace({
        "body.aerodynamics.drag.alpha_ref": math.radians(3.0),
        "body.aerodynamics.lift.coefficients": (0.0, 2.0)}).equilibrium()
    assert json.loads(out)["tension_top"] == pytest.approx(expected.tension_top, rel=1e-12)


def test_plot_is_written(capsys, tmp_path):
    path = tmp_path / "profile.png"
    code, out, _ = run(capsys, "equilibrium", write_case(tmp_path), "--plot", str(path))
    assert code == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_prints_the_equilibrium_and_writes_only_into_its_directory(capsys, tmp_path,
                                                                         monkeypatch):
    # keep this test about the text report: no root finding, no HTML report
    monkeypatch.setattr("tethercs.cli.roots_section", lambda system, bar=None: "Stability: -")
    monkeypatch.setattr(sys.modules["tethercs.report"], "build_report", lambda *a, **k: [])
    out_dir = tmp_path / "report"
    code, out, _ = run(capsys, "report", write_case(tmp_path), "-o", str(out_dir))
    assert code == 0
    assert table_values(out, "cable tension at the body")["N"] == pytest.approx(500 - 20 * G,
                                                                               rel=1e-5)
    assert "Stability: -" in out
    assert "tethercs equilibrium" in out and "tethercs roots" in out
    assert {p.name for p in tmp_path.iterdir()} == {"case.toml", "report"}
    written = {p.name for p in out_dir.iterdir()}
    assert {"report.txt", "equilibrium.json"} <= written <= {"report.txt", "equilibrium.json",
                                                             "equilibrium.png"}
    assert json.loads((out_dir / "equilibrium.json").read_text())["tension_top"] == (
        pytest.approx(500 - 20 * G, rel=1e-9))


# -- bad input: one line on stderr, exit 2 ---------------------------------------------------

def test_unknown_case_name(capsys):
    message = one_line_error(*run(capsys, "equilibrium", "no_such_case")[::2])
    assert "no_such_case" in message and "delaurier1972" in message  # what is allowed


def test_bad_toml_file(capsys, tmp_path):
    path = write_case(tmp_path, text="[cable\nlength = 3\n")
    message = one_line_error(*run(capsys, "equilibrium", path)[::2])
    assert "TOML" in message and "line 1" in message


def test_negative_length(capsys, tmp_path):
    path = write_case(tmp_path, text=SMALL_CASE.format(mass=20.0).replace(
        "length = 100.0", "length = -5.0"))
    message = one_line_error(*run(capsys, "equilibrium", path)[::2])
    assert "cable.length" in message and "-5" in message and "> 0" in message


def test_unknown_key(capsys, tmp_path):
    path = write_case(tmp_path, text=SMALL_CASE.format(mass=20.0).replace(
        "length = 100.0", "lenght = 100.0"))
    message = one_line_error(*run(capsys, "equilibrium", path)[::2])
    assert "cable.lenght" in message and "length" in message.split("cable.lenght")[1]


@pytest.mark.parametrize("override, named", [
    ("environment.wind_speed=fast", "environment.wind_speed"),
    ('environment.wind_speed="20 kg"', "environment.wind_speed"),
    ("cable.length=-3", "cable.length"),
    ("cable.lenght=3", "cable.lenght"),
    ("analysis.segments=many", "analysis.segments"),
    ("environment.fluid=honey", "environment.fluid"),
    ("cable.length", "PATH=VALUE"),
    ("body=3", "body is a table"),
    ('body.aerodynamics.drag.alpha_ref="3 kg"', "body.aerodynamics.drag.alpha_ref"),
    ("body.aerodynamics.lift.coefficients=1,x", "body.aerodynamics.lift.coefficients[1]"),
])
def test_set_with_a_bad_value(capsys, override, named):
    message = one_line_error(*run(capsys, "equilibrium", "delaurier1972", "--set",
                                  override)[::2])
    assert named in message


def test_impossible_equilibrium_names_the_reason(capsys, tmp_path):
    # 60 kg weighs 588.399 N against a 500 N buoyancy and no aerodynamic lift.
    message = one_line_error(*run(capsys, "equilibrium", write_case(tmp_path, mass=60.0))[::2])
    assert "net lift" in message
    assert f"{500 - 60 * G:.6g}" in message  # -88.399 N


@pytest.mark.parametrize("region", [["a", "0", "0", "1"], ["0", "-1", "0", "1"],
                                    ["-1", "1", "2", "2"], ["-1", "inf", "0", "1"]])
def test_malformed_region(capsys, region):
    message = one_line_error(*run(capsys, "roots", "delaurier1972", "--region",
                                  *region)[::2])
    assert "--region" in message and "RE_MIN < RE_MAX" in message


@pytest.mark.parametrize("argv", [[], ["equilibrium"], ["roots", "delaurier1972", "--plane",
                                                         "vertical"], ["frobnicate"]])
def test_usage_errors_exit_2(capsys, argv):
    code, _, err = run(capsys, *argv)
    assert code == 2 and "usage:" in err


def test_real_exit_code_and_stderr_of_the_command(tmp_path):
    """Through the interpreter: the process status and a stderr without a traceback, for a
    failure (a body too heavy to fly; the other bad inputs take the same path in-process
    above) and a success."""
    heavy = write_case(tmp_path, mass=60.0)
    proc = subprocess.run([sys.executable, "-m", "tethercs", "equilibrium", heavy],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert proc.stderr.startswith("tethercs: error: ")
    assert proc.stdout == ""
    proc = subprocess.run([sys.executable, "-m", "tethercs", "cases"], capture_output=True,
                          text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0 and "delaurier1972" in proc.stdout and proc.stderr == ""


# -- roots ------------------------------------------------------------------------------------

TAUT_STRING = """\
name = "taut string"
description = "a point mass on a taut string in vacuum, nearly weightless"

[environment]
fluid = "constant"
density = 0.0
gravity = 1e-9

[cable]
length = 100.0
diameter = 0.005
mass_per_length = 0.1

[body]
mass = 10.0
buoyancy = 1000.00000001
[body.inertia]
xx = 1.0
yy = 1000.0
zz = 1.0
[body.center_of_buoyancy]
z = -1.0
[body.attachment]
z = 0.0
"""


def test_roots_of_a_taut_string_match_the_closed_form(capsys, tmp_path):
    """String fixed at the anchor with a mass at the top: x tan x = beta, x = omega L / c.

    Weightless (g = 1e-9) so the tension is uniform, T = 1000 N; c = sqrt(T/rho_c) = 100 m/s,
    beta = rho_c L / m = 1, so omega = x c / L = x [rad/s]: 0.860334, 3.425618, 6.437298
    (MODEL 7a). The attachment at the mass centre decouples the pitch, whose only stiffness is
    the buoyancy 1 m above: omega^2 = B * 1 / Iyy = 1.0 [rad/s]^2.
    """
    path = write_case(tmp_path, text=TAUT_STRING)
    code, out, err = run(capsys, "roots", path, "--plane", "longitudinal", "--json",
                         "--region", "-0.3", "0.3", "0.2", "7.0")
    assert code == 0, err
    found = json.loads(out)["longitudinal"]
    omega = np.sort([im for re_, im in found["roots"]])
    x = np.array([0.860334, 3.425618, 6.437298])
    assert found["certified"] is True
    # The closed-form roots are quoted to 6 decimals; the vacuum roots lie on the imaginary axis.
    np.testing.assert_allclose(omega, np.sort(np.append(x, 1.0)), atol=2e-6)
    np.testing.assert_allclose([re_ for re_, im in found["roots"]], 0.0, atol=1e-6)
    code, out, _ = run(capsys, "roots", path, "--plane", "longitudinal", "--region",
                       "-0.3", "0.3", "0.2", "7.0")
    assert code == 0 and "longitudinal roots (curvature-coupled cable) in Re" in out
    assert "certified" in out


def test_report_of_the_paper_case_gives_its_dominant_modes(capsys):
    """The main job: the report states both planes' dominant roots.

    Reference: the model notes' independent computation of the completed paper case (20
    segments, t* = b/2U, C_xu = -2 C_D0): longitudinal -0.0149 +- 0.0175i, lateral
    -0.0052 +- 0.0173i rad/s, quoted to 2-3 digits, so compared to 2e-4 rad/s.
    """
    code, out, err = run(capsys, "report", "delaurier1972")
    assert code == 0, err
    expected = {"longitudinal": (-0.0149, 0.0175), "lateral": (-0.0052, 0.0173)}
    for plane, (re_ref, im_ref) in expected.items():
        match = re.search(rf"^{plane}\s+stable, dominant root (\S+) ± (\S+)i rad/s", out, re.M)
        assert match, out
        assert float(match.group(1)) == pytest.approx(re_ref, abs=2e-4)
        assert float(match.group(2)) == pytest.approx(im_ref, abs=2e-4)
    assert "Longitudinal roots" in out and "Lateral roots" in out and "certified" in out


@pytest.mark.parametrize("case, override, reason", [
    ("small", "cable.mass_per_length=1.0", "tension falls to zero"),  # w L = 981 N > T0 = 304 N
    ("delaurier1972", "cable.mass_per_length=2", "blown down / on the ground"),
    ("delaurier1972", "body.aerodynamics.pitching_moment.coefficients=30",
     "trim moment has no solution"),
    ("delaurier1972", "environment.ground_altitude=19500", "net lift"),  # thin air
])
def test_every_no_equilibrium_reason_is_one_line(capsys, tmp_path, case, override, reason):
    path = write_case(tmp_path) if case == "small" else case
    message = one_line_error(*run(capsys, "equilibrium", path, "--set", override)[::2])
    assert reason in message


def test_simulate_writes_the_gust_response(capsys, tmp_path):
    # A 1 m/s gust from port (+y in the flight frame) pushes the balloon to starboard (+y).
    out_file = tmp_path / "sim.png"
    code, out, err = run(capsys, "simulate", "delaurier1972", "--gust", "0", "1", "0",
                         "--duration", "30", "--elements", "4", "-o", str(out_file))
    assert code == 0, err
    assert out_file.stat().st_size > 1000
    _, _, y_final, unit = next(line for line in out.splitlines()
                               if line.startswith("y_cm")).split()
    assert float(y_final) > 0 and unit == "m"


def test_simulate_rejects_a_bad_duration(capsys, tmp_path):
    message = one_line_error(*run(capsys, "simulate", "delaurier1972", "--duration", "0",
                                  "-o", str(tmp_path / "x.png"))[::2])
    assert "--duration" in message
    assert not (tmp_path / "x.png").exists()
