"""Absurd and hostile input: a clean error naming the field, never a traceback or a hang.

Each reproducer of the hostile-input review is a test here: values far beyond physics, numbers
that overflow, malformed and oversized files, FIFOs, deep nesting, validation gaps of
``replace``, and the suggestions for typing errors.
"""

import dataclasses
import html
import math
import os
import re
import time

import numpy as np
import pytest

import tethercs as tc
from tethercs.case import MAX_CASE_BYTES, case_to_dict
from tethercs.model import field_metadata

from cli_helpers import one_line_error, run

MODEL_CLASSES = (tc.Cable, tc.Inertia, tc.Point, tc.Body, tc.Derivatives, tc.Environment,
                 tc.Analysis)


@pytest.fixture(scope="module")
def windy():
    return tc.load_case("windy300")


def _write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _toml_with(delaurier, section, key, literal):
    """The DeLaurier case as TOML, with ``key = literal`` (raw TOML text) in ``[section]``."""
    import tomli_w

    data = case_to_dict(delaurier)
    table = data
    for name in section.split("."):
        table = table[name]
    table.pop(key, None)
    text = tomli_w.dumps(data)
    header = f"[{section}]\n"
    assert header in text
    return text.replace(header, header + f"{key} = {literal}\n", 1)


# -- ranges ------------------------------------------------------------------------------------

def test_every_quantity_field_has_a_finite_range():
    """Item 1: no quantity is unbounded, so no value can pass validation and hang a solver."""
    for cls in MODEL_CLASSES:
        for name, meta in field_metadata(cls).items():
            if meta.get("kind") == "quantity":
                assert meta["minimum"] is not None and meta["maximum"] is not None, (cls, name)
                assert math.isfinite(meta["minimum"]) and math.isfinite(meta["maximum"])


def test_the_case_reference_states_every_range():
    import importlib.util
    import sys
    from pathlib import Path

    module = sys.modules.get("case_reference")
    if module is None:  # loaded as tests/test_docs.py loads it
        source = Path(__file__).resolve().parents[1] / "docs" / "case_reference.py"
        spec = importlib.util.spec_from_file_location("case_reference", source)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    case_tables = module.case_tables
    rows = {f"{table.paths[0]}.{row.key}".lstrip("."): row.allowed for table in case_tables()
            for row in table.rows}
    assert "1e+06" in rows["cable.length"]
    assert "1e+09" in rows["body.mass"]
    assert "-1000 ≤ value ≤ 1000" in rows["body.derivatives.C_xu"]
    assert "≤ 3" in rows["cable.normal_drag_coefficient"]


@pytest.mark.parametrize("path, value, words", [
    ("body.derivatives.C_xu", 1e300, "<= 1000"),
    ("body.derivatives.C_za1", 1e300, "<= 1000"),
    ("body.derivatives.C_zu", 1e300, "<= 1000"),
    ("body.derivatives.C_xa3", 1e300, "<= 1000"),
    ("body.derivatives.C_xa1", -1e300, ">= -1000"),
    ("body.volume", 1e300, "<= 1e+07 [m^3]"),
    ("body.mass", 2e9, "<= 1e+09 [kg]"),
    ("cable.length", 2e6, "<= 1e+06 [m]"),
    ("cable.normal_drag_coefficient", 1e300, "<= 3"),
    ("body.aerodynamics.drag.coefficients", [1e300], "from -1000 to 1000"),
    ("body.aerodynamics.drag.coefficients", [150.0], "magnitude <= 100"),
    ("body.aerodynamics.lift.alpha_ref", 10.0, "3.14159"),
])
def test_values_beyond_physics_are_refused_before_any_solver(delaurier, path, value, words):
    with pytest.raises(tc.CaseError) as info:
        delaurier.replace(path, value)
    assert info.value.field.startswith(path)
    assert words in str(info.value)


@pytest.mark.parametrize("setting", [
    "body.derivatives.C_xu=1e300", "body.derivatives.C_za1=1e300", "body.derivatives.C_zu=1e300",
    "body.derivatives.C_xa3=1e300", "body.derivatives.C_xa1=1e300", "body.volume=1e300",
    "body.aerodynamics.drag.coefficients=1e300", "cable.normal_drag_coefficient=1e300",
])
def test_the_reviews_roots_reproducers_are_one_line_errors(capsys, setting):
    """The review's ``tethercs roots`` runs that hung or crashed: refused before any solver."""
    start = time.monotonic()
    line = one_line_error(*run(capsys, "roots", "delaurier1972", "--set", setting)[::2])
    assert setting.split("=")[0] in line and "1e+300" in line
    assert time.monotonic() - start < 5


def test_huge_buoyancy_is_refused(windy, capsys):
    with pytest.raises(tc.CaseError, match=r"body.buoyancy = 1e\+300: .*<= 1e\+11 \[N\]"):
        windy.replace("body.buoyancy", 1e300)
    line = one_line_error(*run(capsys, "equilibrium", "windy300", "--set",
                               "body.buoyancy=1e300")[::2])
    assert "body.buoyancy" in line and "1e+11" in line


def test_a_1e300_derivative_in_a_case_file_is_a_one_line_error(delaurier, tmp_path, capsys):
    path = _write(tmp_path, _toml_with(delaurier, "body.derivatives", "C_xu", "1e300"))
    with pytest.raises(tc.CaseError, match=r"body.derivatives.C_xu = 1e\+300"):
        tc.load_case(path)
    line = one_line_error(*run(capsys, "roots", str(path))[::2])
    assert "C_xu" in line


def test_added_mass_beyond_the_body_mass_is_a_physical_error(delaurier):
    """C_xa1 = +1000 leaves the body a negative virtual mass: no finite rates exist."""
    case = delaurier.replace("body.derivatives.C_xa1", 1000.0)
    with pytest.raises(tc.CaseError, match="mass and inertia positive"):
        tc.linearize(case)


# -- numbers -----------------------------------------------------------------------------------

@pytest.mark.parametrize("literal", ["1" * 5000, "1" * 400, "1e400", "-1e400", "nan", "inf",
                                     "-inf"])
def test_toml_numbers_that_overflow_or_are_not_finite(delaurier, tmp_path, literal):
    path = _write(tmp_path, _toml_with(delaurier, "body", "mass", literal))
    with pytest.raises(tc.CaseError) as info:
        tc.load_case(path)
    assert len(str(info.value)) < 400


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 10**400, "1e400 kg",
                                   "nan kg", True, 1 + 1j, np.nan, "1" * 5000 + " kg"])
def test_python_constructors_and_replace_refuse_non_finite_numbers(delaurier, value):
    with pytest.raises(tc.CaseError, match="body.mass"):
        delaurier.replace("body.mass", value)
    with pytest.raises(tc.CaseError, match="body.mass"):
        dataclasses.replace(delaurier.body, mass=value)


@pytest.mark.parametrize("value", [math.nan, math.inf, True, 1 + 1j, 10**400])
def test_curves_refuse_non_finite_and_non_real_numbers(value):
    for kwargs in ({"coefficients": [value]}, {"alpha_ref": value},
                   {"alpha": [0.0, value], "values": [0.0, 1.0]}):
        with pytest.raises(tc.CaseError):
            tc.Curve(**kwargs)


@pytest.mark.parametrize("text", ["nan", "inf", "1e400", "1" * 5000])
def test_set_refuses_non_finite_numbers(capsys, text):
    line = one_line_error(*run(capsys, "equilibrium", "delaurier1972", "--set",
                               f"body.mass={text}")[::2])
    assert "body.mass" in line and len(line) < 400


# -- files -------------------------------------------------------------------------------------

@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_a_fifo_is_refused_without_blocking(tmp_path, capsys):
    fifo = tmp_path / "case.toml"
    os.mkfifo(fifo)
    start = time.monotonic()
    with pytest.raises(tc.CaseError, match="a regular file"):
        tc.load_case(fifo)
    line = one_line_error(*run(capsys, "equilibrium", str(fifo))[::2])
    assert "regular file" in line
    assert time.monotonic() - start < 5


def test_a_directory_is_refused(tmp_path, capsys):
    (tmp_path / "cases").mkdir()
    with pytest.raises(tc.CaseError, match="a regular file"):
        tc.load_case(tmp_path / "cases")
    one_line_error(*run(capsys, "equilibrium", str(tmp_path / "cases"))[::2])


def test_a_huge_file_is_refused_before_reading(tmp_path, capsys):
    path = tmp_path / "huge.toml"
    with open(path, "wb") as handle:  # sparse: 4 GiB on paper, nothing on disk
        handle.truncate(4 << 30)
    start = time.monotonic()
    with pytest.raises(tc.CaseError, match=f"at most {MAX_CASE_BYTES} bytes"):
        tc.load_case(path)
    one_line_error(*run(capsys, "equilibrium", str(path))[::2])
    assert time.monotonic() - start < 5


@pytest.mark.parametrize("text, words", [
    ("a = " + "[" * 2000 + "]" * 2000, "nested at most"),
    ("a = " + "{b = " * 2000 + "1" + "}" * 2000, "nested at most"),
    ("a" + ".a" * 20000 + " = 1", "dotted keys"),
    ('"a"' + '."a"' * 20000 + " = 1", "dotted keys"),
    ("[" + "a." * 5000 + "a]\n", "dotted keys"),
    (("\n".join("k%d.a.b = 1" % i for i in range(20000))), "a key allowed"),
    ("\x00\x01\x02 binary", "valid TOML"),
    ("", "required"),
])
def test_malformed_toml_is_a_clean_error_in_bounded_time(tmp_path, text, words):
    path = _write(tmp_path, text)
    start = time.monotonic()
    with pytest.raises(tc.CaseError, match=words) as info:
        tc.load_case(path)
    assert time.monotonic() - start < 5
    assert len(str(info.value)) < 600


def test_dots_and_brackets_inside_strings_are_not_structure(delaurier, tmp_path):
    description = "a." * 40 + "[" * 50 + "{" * 50
    text = _toml_with(delaurier, "cable", "normal_drag_coefficient", "1.19  # " + "a." * 40)
    text = text.replace(f'description = "{delaurier.description}"',
                        f"description = '{description}'")
    assert tc.load_case(_write(tmp_path, text)).description == description


def test_binary_non_utf8_file(tmp_path):
    path = tmp_path / "bin.toml"
    path.write_bytes(b"name = \"\xff\xfe\"\n")
    with pytest.raises(tc.CaseError, match="UTF-8"):
        tc.load_case(path)


def test_a_utf8_bom_is_accepted(delaurier, tmp_path):
    path = tc.save_case(delaurier, tmp_path / "plain.toml")
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    assert tc.load_case(bom) == tc.load_case(path)


def test_errors_never_echo_a_huge_value(delaurier, tmp_path, capsys):
    huge = "x" * 100_000
    with pytest.raises(tc.CaseError) as info:
        delaurier.replace("cable.length", huge)
    assert len(str(info.value)) < 300
    text = _toml_with(delaurier, "cable", "length", repr(huge))
    line = one_line_error(*run(capsys, "equilibrium", str(_write(tmp_path, text)))[::2])
    assert len(line) < 500 and "cable.length" in line


def test_a_huge_unit_string_is_bounded_before_pint(delaurier):
    start = time.monotonic()
    for text in ("1 " + "m*" * 50_000 + "m", "1 " + "(" * 50_000 + "m"):
        with pytest.raises(tc.CaseError, match="at most 100 characters"):
            delaurier.replace("cable.length", text)
    assert time.monotonic() - start < 2


# -- replace -----------------------------------------------------------------------------------

@pytest.mark.parametrize("path, value, words", [
    ("body.inertia", "abc", "a tethercs.Inertia"),
    ("body.attachment", 5.0, "a tethercs.Point"),
    ("body.aerodynamics", "x", "a tethercs.StaticAerodynamics"),
    ("body.aerodynamics.lift", 5, "a tethercs.Curve"),
    ("body.derivatives", {"C_xu": 1}, "a tethercs.Derivatives"),
    ("cable", "steel", "a tethercs.Cable"),
    ("name", 5, "a string"),
    ("description", None, "a string"),
    ("body.aerodynamics.drag.coefficients", True, "finite number"),
    ("body.aerodynamics.drag.coefficients", 1 + 1j, "finite number"),
    ("body.aerodynamics.drag.alpha_ref", True, "finite number"),
    ("environment.wind_speed", True, "finite number"),
    ("analysis.segments", True, "an integer"),
    ("body.mass.x", 1.0, "no fields inside"),
])
def test_replace_refuses_wrong_types(delaurier, path, value, words):
    with pytest.raises(tc.CaseError, match=re.escape(words)) as info:
        delaurier.replace(path, value)
    assert info.value.field.startswith(path.split(".")[0])


def test_replace_accepts_strings_with_units_for_curves(delaurier):
    changed = delaurier.replace("body.aerodynamics.drag.alpha_ref", "3 deg")
    assert changed.body.aerodynamics.drag.alpha_ref == pytest.approx(math.radians(3), rel=1e-15)
    table = delaurier.replace("body.aerodynamics.lift",
                              tc.Curve(alpha=["-5 deg", "10 deg"], values=[-0.1, 0.3]))
    assert table.body.aerodynamics.lift.alpha == pytest.approx(
        (math.radians(-5), math.radians(10)), rel=1e-15)


def test_replace_validates_dependent_fields_once(delaurier):
    changed = delaurier.replace({"environment.fluid": "constant", "environment.density": 1.09})
    assert changed.environment.density == 1.09 and changed.environment.fluid == "constant"
    back = changed.replace({"environment.density": None, "environment.fluid": "isa"})
    assert back.environment == delaurier.environment
    with pytest.raises(tc.CaseError, match="environment.density"):
        delaurier.replace("environment.fluid", "constant")


def test_replace_errors_name_the_full_path(delaurier):
    with pytest.raises(tc.CaseError) as info:
        delaurier.replace("body.attachment.x", math.nan)
    assert info.value.field == "body.attachment.x"
    with pytest.raises(tc.CaseError) as info:
        delaurier.replace("body.center_of_buoyancy.z", 1e9)
    assert info.value.field == "body.center_of_buoyancy.z"


def test_replace_sets_a_field_of_an_absent_section(windy):
    changed = windy.replace("body.derivatives.C_mq", -0.3)
    assert changed.body.derivatives.C_mq == -0.3 and changed.body.derivatives.C_xu == 0.0


def test_replace_refuses_a_table_and_a_field_inside_it(delaurier):
    with pytest.raises(tc.CaseError, match="not both"):
        delaurier.replace({"body.attachment": tc.Point(1.0, 2.0), "body.attachment.x": 1.0})
    with pytest.raises(tc.CaseError, match="at most 8 names"):
        delaurier.replace(".".join(["body"] * 5000), 1.0)


def test_repeated_set_is_validated_once(capsys):
    code, out, err = run(capsys, "equilibrium", "delaurier1972", "--json", "--set",
                         "environment.fluid=constant", "--set", "environment.density=1.09")
    assert code == 0, err
    code, out, err = run(capsys, "equilibrium", "delaurier1972", "--json", "--set",
                         "environment.density=1.09", "--set", "environment.fluid=constant")
    assert code == 0, err


def test_set_alpha_ref_takes_a_plain_number_in_radians(capsys, delaurier):
    from tethercs.cli import load_system

    system = load_system("delaurier1972", ["body.aerodynamics.drag.alpha_ref=0.05"])
    assert system.body.aerodynamics.drag.alpha_ref == 0.05
    system = load_system("delaurier1972", ["body.aerodynamics.drag.alpha_ref=3"])
    assert system.body.aerodynamics.drag.alpha_ref == 3.0


# -- suggestions -------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, suggestion", [
    (["equilibrium", "delaurer1972"], "did you mean 'delaurier1972'?"),
    (["equilibrium", "delaurier1972", "--set", "environment.wind_sped=3"],
     "did you mean 'wind_speed'?"),
    (["equilibrium", "delaurier1972", "--set", "cable.lenght=3"], "did you mean 'length'?"),
    (["equilibrium", "delaurier1972", "--set", "cable.length=4000 fet"],
     "did you mean 'feet'?"),
])
def test_typos_get_a_suggestion(capsys, argv, suggestion):
    line = one_line_error(*run(capsys, *argv)[::2])
    assert suggestion in line


def test_field_errors_list_the_fields_nearby(delaurier):
    with pytest.raises(tc.CaseError) as info:
        delaurier.replace("environment.wind_sped", 3.0)
    assert "did you mean 'wind_speed'?" in str(info.value)
    assert "fields: wind_speed, fluid, density" in str(info.value)


def test_case_file_key_typo_gets_a_suggestion(delaurier, tmp_path):
    text = _toml_with(delaurier, "cable", "lenght", "3.0")
    with pytest.raises(tc.CaseError, match=r"did you mean 'length'\?"):
        tc.load_case(_write(tmp_path, text))


@pytest.mark.parametrize("argv, suggestion", [
    (["mapp", "delaurier1972"], "did you mean 'map'?"),
    (["equilibrium", "delaurier1972", "--jsn"], "did you mean '--json'?"),
    # an option of another command is named with its command, not suggested back
    (["map", "delaurier1972", "--plot", "x"], "--plot is an option of equilibrium)"),
])
def test_command_line_typos_get_a_suggestion(capsys, argv, suggestion):
    code, _, err = run(capsys, *argv)
    assert code == 2 and suggestion in err and "Traceback" not in err


def test_negative_numbers_in_exponent_form_are_values():
    from tethercs.cli import build_parser

    args = build_parser().parse_args(["roots", "delaurier1972", "--region", "-1e-3", "1E-2",
                                      "-.5", "50"])
    assert [float(v) for v in args.region] == [-1e-3, 1e-2, -0.5, 50.0]


# -- work bounds -------------------------------------------------------------------------------

def test_section_counts_beyond_the_bound_name_what_to_change(delaurier):
    from tethercs.cable import MAX_SECTIONS, discretize
    from tethercs.coupled import CoupledChain, _more_segments

    line = tc.linearize(delaurier).plane("longitudinal").cable
    for build in (discretize, CoupledChain.from_line):
        with pytest.raises(tc.WorkLimitError, match="analysis.segments"):
            build(line, MAX_SECTIONS + 1, 4)
        with pytest.raises(tc.WorkLimitError, match="sections"):
            build(line, 10**80, 4)
    with pytest.raises(tc.WorkLimitError, match="analysis.segments"):
        _more_segments(64, math.nan, 1e-8, 4)


def test_equilibrium_integration_has_a_work_bound(delaurier, monkeypatch):
    from tethercs import equilibrium

    monkeypatch.setattr(equilibrium, "_MAX_EVALUATIONS", 10)
    with pytest.raises(tc.EquilibriumError, match="more than 10 evaluations"):
        equilibrium.solve_equilibrium(delaurier)


# -- the report --------------------------------------------------------------------------------

def test_report_escapes_markup_in_name_and_description(hostile_report):
    # the shared report (conftest): a name ending in a script, a description that would
    # close an attribute and open an image with a script
    script, attribute = "<script>alert(1)</script>", '"><img src=x onerror=alert(1)>'
    assert hostile_report.name.endswith(script)
    assert hostile_report.description.startswith(attribute)
    page = hostile_report.page
    assert "<script>" not in page and "<img src=x" not in page
    assert html.escape(script) in page and html.escape(attribute) in page
    # the text is visible as text: unescaped, the page's title and heading read it back
    heading = re.search(r"<h1>(.*?)</h1>", page).group(1)
    assert html.unescape(heading).endswith(script)
