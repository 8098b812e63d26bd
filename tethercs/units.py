"""Quantities with units in case files: parsing to SI, display in SI or US customary units.

A case-file quantity is either a number, taken as SI already, or a string made of a number and a
unit: ``"4000 ft"``, ``"20 ft/s"``, ``"386.5 slug"``, ``"3.91 deg"``, ``"8.906e4 slug*ft**2"``.
Units are read by pint; conversions use its exact rational factors (1 ft = 0.3048 m,
1 lbf = 0.45359237 kg x 9.80665 m/s^2, ...), so a converted value is the float nearest to the
exact product, and :func:`quantity_text` can write any SI float back as a short string that
parses to exactly the same float.

Angles are dimensionless in pint; here they are kept apart from pure numbers: a field in radians
accepts ``"3 deg"`` or ``"0.05 rad"``, and a dimensionless field rejects both.
"""

from __future__ import annotations

import decimal
import functools
import math
import numbers
import re
from fractions import Fraction

from .errors import CaseError

__all__ = ["parse_quantity", "describe_quantity", "format_quantity", "quantity_text",
           "display_unit", "unit_system", "is_us_customary", "SYSTEMS"]

SYSTEMS = ("SI", "US")

# US customary units in SI, pint's exact values rounded to float, for the modules that convert
# fixed units without parsing (the equilibrium's tables, the profile figure, the MIL spectra):
# the package's only unit factors outside pint.
FOOT = 0.3048  # m
POUND_FORCE = 4.4482216152605  # N: 0.45359237 kg x 9.80665 m/s^2
SLUG = 14.593902937206364  # kg: 1 lbf s^2/ft
KNOT = 1852.0 / 3600.0  # m/s: 1 nautical mile per hour
ARCSECOND = math.pi / 648000.0  # rad: the pointing of a payload's instruments

# SI unit of a model field -> (what it measures, an example in the paper's units).
_DESCRIPTIONS = {
    "m": ("length", "4000 ft"),
    "kg": ("mass", "386.5 slug"),
    "kg/m": ("mass per length", "0.00621 slug/ft"),
    "N": ("force", "1370 lbf"),
    "N/m": ("force per length", "0.2 lbf/ft"),
    "m^3": ("volume", "2.0e5 ft^3"),
    "m^2": ("area", "3420 ft^2"),
    "kg*m^2": ("moment of inertia", "8.906e4 slug*ft^2"),
    "m/s": ("speed", "20 ft/s"),
    "kg/m^3": ("density", "1.225 kg/m^3"),
    "m/s^2": ("acceleration", "32.174 ft/s^2"),
    "s": ("time", "2 min"),
    "rad/s": ("angular rate", "0.5 deg/s"),
}

# SI unit symbol -> US customary symbol used for display and for writing US case files.
_US_SYMBOLS = {"m": "ft", "kg": "slug", "N": "lbf"}
_ANGLE_SYMBOL = "deg"  # angles are shown in degrees in both systems

# pint's names of US customary (and imperial) units; a quantity using any of them is "US".
_US_NAMES = frozenset({
    "foot", "inch", "yard", "mile", "survey_foot", "survey_mile", "fathom", "hand", "mil",
    "slug", "pound", "ounce", "ton", "grain", "kip", "pound_force", "force_ounce", "poundal",
    "force_pound", "force_ton", "foot_per_second", "mile_per_hour", "square_foot", "square_inch", "acre",
    "cubic_foot", "cubic_inch", "cubic_yard", "gallon", "quart", "pint", "fluid_ounce",
    "pound_force_per_square_inch", "degree_Fahrenheit", "degree_Rankine", "foot_pound",
})
# Endings of pint's names of metric units (with any prefix: kilogram, centimeter, kilonewton).
_METRIC_ENDINGS = ("meter", "gram", "newton", "liter", "tonne", "metric_ton", "pascal", "bar")

MAX_QUANTITY_TEXT = 100  # characters of a quantity string: "8.906e4 slug*ft^2" is 17
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d{1,3})?"
_QUANTITY_RE = re.compile(rf"^\s*(?P<number>{_NUMBER})\s*(?P<unit>.*?)\s*$")
# A unit expression: names (or 1, %) with small integer powers, joined by *, / or spaces.
# Nothing else is evaluated, so a case file cannot ask for huge numbers or long computations.
_FACTOR = r"(?:[^\W\d]\w*|1|%)(?:\s*(?:\*\*|\^)\s*[+-]?\d{1,2})?"
_UNIT_RE = re.compile(rf"^{_FACTOR}(?:\s*(?:[*/]\s*|\s+){_FACTOR})*$")


@functools.cache
def _registry():
    """The unit registry, built on first use (it takes a fraction of a second)."""
    import pint

    return pint.UnitRegistry(non_int_type=Fraction)


@functools.lru_cache(maxsize=512)
def _root(unit_text):
    """(factor, root units) of a unit expression: the factor is exact (a Fraction)."""
    text = unit_text.strip()
    if text.startswith("/"):
        text = "1" + text
    if text and not _UNIT_RE.match(text):
        raise ValueError(f"not a unit expression: {unit_text!r}")
    registry = _registry()
    factor, root = registry.get_root_units(registry.parse_units(text))
    return Fraction(factor), root


@functools.lru_cache(maxsize=128)
def _si_root(si_unit):
    """:func:`_root` of a field's own SI unit (trusted text: ``J/(kg*K)`` has parentheses,
    which a case file's unit may not)."""
    registry = _registry()
    factor, root = registry.get_root_units(registry.parse_units(si_unit))
    return Fraction(factor), root


def _factor(unit_text, si_unit):
    """The exact SI value of one ``unit_text``; ValueError when the dimensions differ."""
    factor, root = _root(unit_text)
    si_factor, si_root = _si_root(si_unit)
    if root != si_root:
        raise ValueError(f"{unit_text!r} is not a unit of {si_unit!r}")
    return factor / si_factor


def describe_quantity(unit):
    """What a field of SI ``unit`` accepts, in words (for error messages and references).

    Parameters
    ----------
    unit : str
        SI unit of the field, ``""`` when dimensionless.

    Returns
    -------
    str
        E.g. ``"a quantity in units of length, e.g. '4000 ft', or a number in m"``.
    """
    if not unit:
        return "a number (dimensionless)"
    if unit == "rad":
        return "an angle, e.g. '3.91 deg', or a number in rad"
    if unit.startswith("rad^-"):
        return f"a number in {unit}, or a quantity such as '0.033 /deg'"
    what, example = _DESCRIPTIONS.get(unit, (unit, "1 " + display_unit(unit, "US")))
    return f"a quantity in units of {what}, e.g. {example!r}, or a number in {unit}"


def parse_quantity(value, unit, field):
    """A case-file quantity as a float in SI.

    Parameters
    ----------
    value : float, int or str
        A number (taken as SI already) or a string with units, e.g. ``"4000 ft"``.
    unit : str
        The SI unit of the field (``"m"``, ``"kg*m^2"``, ``"rad"``; ``""`` when dimensionless).
    field : str
        Dotted path of the field, for the error message.

    Returns
    -------
    float

    Raises
    ------
    CaseError
        For booleans, non-finite numbers, unparsable strings, unknown units, a wrong dimension,
        or a string without units for a field that has units.

    Examples
    --------
    >>> parse_quantity("4000 ft", "m", "cable.length")
    1219.2
    >>> parse_quantity(9.81, "m/s^2", "environment.gravity")
    9.81
    """
    unit = unit or ""
    if isinstance(value, bool) or not isinstance(value, (str, numbers.Real)):
        raise CaseError(field, value, describe_quantity(unit))
    if isinstance(value, str):
        result = _parse_text(value, unit, field)
    else:
        try:
            result = float(value)
        except OverflowError:  # an int beyond the float range
            result = math.inf
    if not math.isfinite(result):
        raise CaseError(field, value, "a finite value: " + describe_quantity(unit))
    return result


def _parse_text(text, unit, field):
    if len(text) > MAX_QUANTITY_TEXT:  # before any regular expression or pint sees it
        raise CaseError(field, text, f"a quantity of at most {MAX_QUANTITY_TEXT} characters: "
                        + describe_quantity(unit))
    match = _QUANTITY_RE.match(text)
    if match is None:
        raise CaseError(field, text, "a number followed by a unit: " + describe_quantity(unit))
    number, unit_text = match.group("number"), match.group("unit")
    if not unit_text and _si_root(unit)[1] != _si_root("")[1]:
        raise CaseError(field, text, "a unit after the number: " + describe_quantity(unit))
    try:
        factor, root = _root(unit_text)
    except Exception:  # pint raises several kinds (undefined unit, syntax)
        raise CaseError(field, text, f"a known unit, not {unit_text!r}{_unit_suggestion(unit_text)}"
                        ": " + describe_quantity(unit)) from None
    si_factor, si_root = _si_root(unit)
    if root != si_root:
        raise CaseError(field, text, "a unit of the right dimension: " + describe_quantity(unit))
    factor /= si_factor
    try:
        return float(Fraction(number) * factor)
    except OverflowError:
        raise CaseError(field, text, "a finite value: " + describe_quantity(unit)) from None


def _unit_suggestion(unit_text):
    """``" (did you mean 'feet'?)"`` for the first unknown name in a unit expression."""
    import difflib

    registry = _registry()
    for name in re.findall(r"[^\W\d]\w*", unit_text):
        if name not in registry:
            close = difflib.get_close_matches(name, list(registry), n=1)
            return f" (did you mean {close[0]!r}?)" if close else ""
    return ""


def _check_system(system):
    if system not in SYSTEMS:
        raise CaseError("display_units", system, "'SI' or 'US'")


def display_unit(unit, system="SI"):
    """The unit in which a quantity of SI ``unit`` is shown.

    Angles are shown in degrees; in the US system m, kg and N become ft, slug and lbf
    (so ``"kg*m^2"`` becomes ``"slug*ft^2"``), seconds stay.

    Parameters
    ----------
    unit : str
        SI unit of the quantity.
    system : {"SI", "US"}

    Returns
    -------
    str
    """
    _check_system(system)
    symbols = dict(_US_SYMBOLS) if system == "US" else {}
    symbols["rad"] = _ANGLE_SYMBOL
    return re.sub(r"[A-Za-z]+", lambda m: symbols.get(m.group(0), m.group(0)), unit or "")


def format_quantity(value_si, unit, system="SI", digits=6):
    """A quantity for display, e.g. ``"4000 ft"`` or ``"1219.2 m"``.

    Parameters
    ----------
    value_si : float
        The value in SI units (radians for angles).
    unit : str
        Its SI unit, as in the model's field metadata (``""`` when dimensionless).
    system : {"SI", "US"}
        Display system: US customary uses ft, slug, lbf, ft/s, slug/ft^3, slug*ft^2; angles are
        shown in degrees in both.
    digits : int
        Significant digits.

    Returns
    -------
    str
    """
    shown = display_unit(unit, system)
    if not shown:
        return f"{float(value_si):.{digits}g}"
    value = float(value_si) / float(_factor(shown, unit))
    return f"{value:.{digits}g} {shown}"


def quantity_text(value_si, unit, system="SI"):
    """The shortest string in the display unit that parses back to exactly ``value_si``.

    Used to write case files in the units of the user: ``quantity_text(1219.2, "m", "US")``
    is ``"4000 ft"``, and ``parse_quantity`` of the result returns the same float, bit for bit.

    Parameters
    ----------
    value_si : float
        Finite value in SI units.
    unit : str
        Its SI unit (``""`` returns the number itself as text).
    system : {"SI", "US"}

    Returns
    -------
    str
    """
    value_si = float(value_si)
    if not math.isfinite(value_si):
        raise ValueError(f"a finite value is needed, not {value_si!r}")
    shown = display_unit(unit, system)
    if not shown:
        return repr(value_si)
    factor = _factor(shown, unit)
    exact = Fraction(value_si) / factor
    # 17 significant digits always identify a float; a few more cover the rounding of the factor.
    for digits in range(1, 40):
        text = _decimal_text(exact, digits)
        if float(Fraction(text) * factor) == value_si:
            return f"{text} {shown}"
    raise AssertionError(f"no exact text for {value_si!r} {unit}")  # pragma: no cover


def _decimal_text(exact, digits):
    """``exact`` rounded to ``digits`` significant digits, as a plain decimal string."""
    context = decimal.Context(prec=digits)
    value = context.divide(decimal.Decimal(exact.numerator), decimal.Decimal(exact.denominator))
    value = value.normalize(context)
    if value.is_zero():
        return "0"
    if -5 <= value.adjusted() < 16:
        return format(value, "f")
    return format(value, "e")


def unit_system(text):
    """Which system a unit (or a quantity string) belongs to.

    Parameters
    ----------
    text : str
        A unit such as ``"slug*ft^2"`` or a quantity such as ``"4000 ft"``.

    Returns
    -------
    {"US", "SI", None}
        ``"US"`` when any unit is US customary (ft, slug, lbf, ...), ``"SI"`` when any is
        metric (m, kg, N, with prefixes), None for numbers, angles, times and unknown units.
    """
    if len(text) > MAX_QUANTITY_TEXT:
        return None
    match = _QUANTITY_RE.match(text)
    unit_text = match.group("unit") if match else text.strip()
    if unit_text.startswith("/"):
        unit_text = "1" + unit_text
    if not unit_text or not _UNIT_RE.match(unit_text):
        return None
    try:
        registry = _registry()
        names = {name for name, _ in registry.Quantity(1, registry.parse_units(unit_text))
                 .unit_items()}
    except Exception:  # unknown unit: no vote
        return None
    if names & _US_NAMES:
        return "US"
    if any(name.endswith(_METRIC_ENDINGS) for name in names):
        return "SI"
    return None


def is_us_customary(text):
    """Whether a unit (or quantity string) uses US customary units, e.g. ``"20 ft/s"``.

    Parameters
    ----------
    text : str

    Returns
    -------
    bool
    """
    return unit_system(text) == "US"
