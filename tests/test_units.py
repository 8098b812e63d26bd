"""Quantities with units: exact conversion factors, rejections, display and exact write-back."""

import math
import time
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tethercs.errors import CaseError
from tethercs.units import (
    display_unit,
    format_quantity,
    is_us_customary,
    parse_quantity,
    quantity_text,
    unit_system,
)

# Exact definitions: international foot and pound (1959), standard gravity (CGPM 1901).
FOOT = Fraction("0.3048")
POUND = Fraction("0.45359237")
G0 = Fraction("9.80665")
LBF = POUND * G0
SLUG = LBF / FOOT  # lbf s^2 / ft


@pytest.mark.parametrize("text, unit, exact", [
    ("1 ft", "m", FOOT),
    ("4000 ft", "m", 4000 * FOOT),
    ("20 ft/s", "m/s", 20 * FOOT),
    ("1 slug", "kg", SLUG),
    ("386.5 slug", "kg", Fraction("386.5") * SLUG),
    ("1370 lbf", "N", 1370 * LBF),
    ("0.00621 slug/ft", "kg/m", Fraction("0.00621") * SLUG / FOOT),
    ("8.906e4 slug*ft**2", "kg*m^2", Fraction("8.906e4") * SLUG * FOOT**2),
    ("8.906e4 slug*ft^2", "kg*m^2", Fraction("8.906e4") * SLUG * FOOT**2),
    ("2.0e5 ft^3", "m^3", Fraction("2.0e5") * FOOT**3),
    ("3420 ft^2", "m^2", 3420 * FOOT**2),
    ("0.0023769 slug/ft^3", "kg/m^3", Fraction("0.0023769") * SLUG / FOOT**3),
    ("32.174 ft/s^2", "m/s^2", Fraction("32.174") * FOOT),
    ("12 in", "m", FOOT),
    ("2.5 km", "m", Fraction(2500)),
    ("5 percent", "", Fraction(1, 20)),
])
def test_conversion_is_the_float_nearest_the_exact_value(text, unit, exact):
    # the factors are exact rationals, so the result is the correctly rounded exact value
    assert parse_quantity(text, unit, "f") == float(exact)


def test_known_values_in_si():
    assert parse_quantity("1 ft", "m", "f") == 0.3048
    assert parse_quantity("1 lbf", "N", "f") == 4.4482216152605
    # a slug to the 12 digits of NIST SP 811 (14.5939029372 kg)
    assert parse_quantity("1 slug", "kg", "f") == pytest.approx(14.5939029372, rel=1e-11)
    # the ISA sea-level density in US units, 0.0023769 slug/ft^3 (5 figures) = 1.225 kg/m^3
    assert parse_quantity("0.0023769 slug/ft^3", "kg/m^3", "f") == pytest.approx(1.225, rel=5e-5)


def test_angles():
    assert parse_quantity("180 deg", "rad", "f") == math.pi
    assert parse_quantity("3.91 deg", "rad", "f") == pytest.approx(3.91 * math.pi / 180,
                                                                   rel=2e-16)
    assert parse_quantity("0.05 rad", "rad", "f") == 0.05
    assert parse_quantity(0.05, "rad", "f") == 0.05
    # a coefficient per radian may be given per degree
    assert parse_quantity("0.0333 /deg", "rad^-1", "f") == pytest.approx(0.0333 * 180 / math.pi,
                                                                          rel=2e-16)


def test_numbers_are_taken_as_si():
    assert parse_quantity(1219.2, "m", "f") == 1219.2
    value = parse_quantity(3, "kg", "f")
    assert value == 3.0 and isinstance(value, float)
    assert parse_quantity("0.035", "", "f") == 0.035


@pytest.mark.parametrize("value, unit, reason", [
    (True, "m", "length"),
    (None, "m", "length"),
    ([1.0], "m", "length"),
    (float("nan"), "m", "finite"),
    (float("inf"), "kg", "finite"),
    ("inf ft", "m", "number followed by a unit"),
    ("1e999 ft", "m", "finite"),
    ("4000", "m", "a unit after the number"),
    ("3.91", "rad", "a unit after the number"),
    ("ft", "m", "number followed by a unit"),
    ("4000 fet", "m", "known unit"),
    ("4000 kg", "m", "right dimension"),
    ("3 deg", "m", "right dimension"),
    ("3 deg", "", "right dimension"),
    ("2 m", "rad", "right dimension"),
    ("20 ft/s", "m/s^2", "right dimension"),
    ("10**10**10 ft", "m", "length"),
    ("1 ft**100", "m", "length"),
    ("__import__('os') ft", "m", "length"),
])
def test_rejections_name_field_value_and_what_is_allowed(value, unit, reason):
    start = time.perf_counter()
    with pytest.raises(CaseError) as info:
        parse_quantity(value, unit, "cable.length")
    assert time.perf_counter() - start < 0.5  # nothing in a case file is evaluated at length
    message = str(info.value)
    assert info.value.field == "cable.length"
    assert message.startswith(f"cable.length = {value!r}")
    assert reason in message


def test_message_gives_an_example():
    with pytest.raises(CaseError, match=r"units of length, e\.g\. '4000 ft', or a number in m"):
        parse_quantity("12 kg", "m", "cable.length")


@pytest.mark.parametrize("value_si, unit, system, shown", [
    (1219.2, "m", "US", "4000 ft"),
    (1219.2, "m", "SI", "1219.2 m"),
    (float(Fraction("386.5") * SLUG), "kg", "US", "386.5 slug"),
    (float(1370 * LBF), "N", "US", "1370 lbf"),
    (6.096, "m/s", "US", "20 ft/s"),
    (1.225, "kg/m^3", "US", "0.00237689 slug/ft^3"),
    (float(Fraction("8.906e4") * SLUG * FOOT**2), "kg*m^2", "US", "89060 slug*ft^2"),
    (math.pi / 2, "rad", "SI", "90 deg"),
    (math.pi / 2, "rad", "US", "90 deg"),
    (0.035, "", "US", "0.035"),
])
def test_format_quantity(value_si, unit, system, shown):
    assert format_quantity(value_si, unit, system) == shown


def test_display_units():
    assert display_unit("kg*m^2", "US") == "slug*ft^2"
    assert display_unit("kg/m^3", "US") == "slug/ft^3"
    assert display_unit("m/s^2", "US") == "ft/s^2"
    assert display_unit("kg*m^2", "SI") == "kg*m^2"
    with pytest.raises(CaseError, match="display_units"):
        display_unit("m", "imperial")


def test_quantity_text_is_short():
    assert quantity_text(1219.2, "m", "US") == "4000 ft"
    assert quantity_text(float(Fraction("3.91") * Fraction(math.pi) / 180), "rad", "US") \
        == "3.91 deg"
    assert quantity_text(-0.0, "m", "US") == "0 ft"


UNITS = ["m", "kg", "kg/m", "N", "m^3", "m^2", "kg*m^2", "m/s", "kg/m^3", "m/s^2", "rad", ""]
FLOATS = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300)


@settings(max_examples=300, deadline=None)
@given(value=FLOATS, unit=st.sampled_from(UNITS), system=st.sampled_from(["SI", "US"]))
def test_quantity_text_reads_back_exactly(value, unit, system):
    text = quantity_text(value, unit, system)
    assert parse_quantity(text, unit, "f") == value


@pytest.mark.parametrize("text, system", [
    ("ft", "US"), ("20 ft/s", "US"), ("8.906e4 slug*ft^2", "US"), ("1370 lbf", "US"),
    ("2 in", "US"), ("m", "SI"), ("386.5 kg", "SI"), ("1.225 kg/m^3", "SI"), ("5 km", "SI"),
    ("3 deg", None), ("0.035", None), ("2 s", None), ("4000 fet", None), ("", None),
])
def test_unit_system(text, system):
    assert unit_system(text) == system
    assert is_us_customary(text) == (system == "US")


def test_a_field_whose_si_unit_has_parentheses_converts_and_rejects_cleanly():
    # the gas constant's SI unit is J/(kg*K): a case file's unit may not have parentheses,
    # the field's own may (it was parsed as a case file's and raised a bare ValueError)
    import tethercs as tc

    with pytest.raises(CaseError, match="right dimension"):
        tc.Gas(gas="custom", gas_constant="4000 ft")
    with pytest.raises(CaseError, match="gas.mass"):  # the unit is accepted: next check
        tc.Gas(gas="custom", gas_constant="4124 J/kg/K")


def test_the_unit_factors_are_pints_and_live_only_in_units():
    import pathlib

    import tethercs.units as units

    for name, text, si in (("FOOT", "1 ft", "m"), ("POUND_FORCE", "1 lbf", "N"),
                           ("SLUG", "1 slug", "kg"), ("KNOT", "1 knot", "m/s")):
        assert getattr(units, name) == parse_quantity(text, si, name)
    root = pathlib.Path(units.__file__).parent
    factors = ("0.3048", "4.448221", "14.5939", "1852.0 / 3600", "0.45359")
    found = []
    for path in root.rglob("*.py"):
        if path.name != "units.py":  # the examples of docstrings may convert as users do
            code = [line for line in path.read_text().splitlines()
                    if not line.lstrip().startswith(">>>")]
            found += [(path.name, f) for f in factors if any(f in line for line in code)]
    assert found == []
