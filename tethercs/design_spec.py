"""The design specification: what :func:`tethercs.design.optimize` varies and respects.

This module owns the design variables (:class:`Variable`), the limits (:class:`Constraints`)
and the reader of design specification files (:func:`load_spec`: TOML with units, checked key
by key, into the keyword arguments of :func:`~tethercs.design.optimize`). The optimiser is
:mod:`tethercs.design`, where these names stay importable.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .errors import CaseError
from .fins import FIN_VARIABLES, FinGeometry
from .validation import field_path

__all__ = ["Variable", "Constraints", "load_spec"]


@dataclass(frozen=True)
class Variable:
    """A design variable with its bounds (SI).

    Attributes
    ----------
    name : str
        A fin size (``horizontal_fin_area``, ``horizontal_fin_arm``, ``vertical_fin_area``,
        ``vertical_fin_arm``) or the dotted path of a quantity of the case, e.g.
        ``"body.attachment.x"`` or ``"body.derivatives.C_nr"`` (a raw derivative).
    lower, upper : float
    initial : float, optional
        Start value; default the case's value (0 for fin sizes), clipped to the bounds.
    """

    name: str
    lower: float
    upper: float
    initial: float | None = None


@dataclass(frozen=True)
class Constraints:
    """Limits on the statics at every operating point, and the fin budget (SI, radians).

    Attributes
    ----------
    angle_of_attack : (float, float), optional
        Trim angle-of-attack range [rad].
    angle_top_min, angle_anchor_min : float, optional
        Least cable elevation at the body and at the anchor (blow-down limit) [rad].
    tension_top_max, tension_anchor_max : float, optional
        Largest cable tension at the body and at the anchor [N].
    fin_area_max : float, optional
        Budget for the sum of the fin-area variables [m^2].
    abscissa_max : float, optional
        Largest real part [1/s] allowed for every tracked root (and a dominant cable-mode
        asymptote): a stability margin.
    damping_ratio_min : float, optional
        Least damping ratio allowed for every tracked root.
    """

    angle_of_attack: tuple | None = None
    angle_top_min: float | None = None
    angle_anchor_min: float | None = None
    tension_top_max: float | None = None
    tension_anchor_max: float | None = None
    fin_area_max: float | None = None
    abscissa_max: float | None = None
    damping_ratio_min: float | None = None

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            values = value if f.name == "angle_of_attack" else (value,)
            if f.name == "angle_of_attack" and (not isinstance(value, (tuple, list))
                                                or len(value) != 2):
                raise CaseError("design.constraints.angle_of_attack", value,
                                "a pair (lowest, highest) of angles")
            if not all(_is_number(v) and math.isfinite(v) for v in values):
                raise CaseError(f"design.constraints.{f.name}", value, "finite numbers")
        if self.angle_of_attack is not None:
            lo, hi = self.angle_of_attack
            if lo >= hi:
                raise CaseError("design.constraints.angle_of_attack", self.angle_of_attack,
                                "lowest below highest: the range is empty")
        if self.damping_ratio_min is not None and not -1.0 < self.damping_ratio_min < 1.0:
            raise CaseError("design.constraints.damping_ratio_min", self.damping_ratio_min,
                            "a damping ratio between -1 and 1")
        for name in ("tension_top_max", "tension_anchor_max"):
            if getattr(self, name) is not None and getattr(self, name) <= 0:
                raise CaseError(f"design.constraints.{name}", getattr(self, name),
                                "a positive tension")

    def statics(self):
        """(field, sign, limit) triples: sign * (value - limit) <= 0 must hold."""
        out = []
        if self.angle_of_attack is not None:
            out += [("angle_of_attack", -1.0, self.angle_of_attack[0]),
                    ("angle_of_attack", 1.0, self.angle_of_attack[1])]
        for name, sign in (("angle_top_min", -1.0), ("angle_anchor_min", -1.0),
                           ("tension_top_max", 1.0), ("tension_anchor_max", 1.0)):
            if getattr(self, name) is not None:
                out.append((name.rsplit("_", 1)[0], sign, getattr(self, name)))
        return out


def _is_number(value):
    return isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)


_SPEC_KEYS = {"objective", "planes", "tracked", "max_rounds", "tolerance", "fins", "variables",
              "operating_points", "constraints"}
_CONSTRAINT_UNITS = {"angle_of_attack": "rad", "angle_top_min": "rad", "angle_anchor_min": "rad",
                     "tension_top_max": "N", "tension_anchor_max": "N", "fin_area_max": "m^2",
                     "abscissa_max": "1/s", "damping_ratio_min": ""}


def load_spec(path_or_table, sys=None):
    """Read a design specification (TOML) into keyword arguments of :func:`optimize`.

    Parameters
    ----------
    path_or_table : str, path or dict
        A TOML file, or its parsed table.
    sys : TetheredSystem, optional
        The case, to find the units of variables that are case quantities (default SI numbers
        only for those).

    Returns
    -------
    dict
        ``variables``, ``operating_points``, ``constraints``, ``fins`` and the other keywords.

    Examples
    --------
    A file::

        objective = "abscissa"          # or "damping_ratio"
        planes = ["longitudinal", "lateral"]
        [fins]
        aspect_ratio = 1.5
        [[variables]]
        name = "horizontal_fin_area"
        lower = "0 ft^2"
        upper = "600 ft^2"
        [[variables]]
        name = "body.attachment.x"
        lower = "0 ft"
        upper = "40 ft"
        [[operating_points]]
        "environment.wind_speed" = "10 ft/s"
        [constraints]
        angle_of_attack = ["-8 deg", "12 deg"]
        fin_area_max = "800 ft^2"
    """
    from .units import parse_quantity

    table = path_or_table if isinstance(path_or_table, dict) else _read_toml(path_or_table)
    unknown = set(table) - _SPEC_KEYS
    if unknown:
        raise CaseError(f"design.{sorted(unknown)[0]}", table[sorted(unknown)[0]],
                        "a key of a design specification: " + ", ".join(sorted(_SPEC_KEYS)))
    out = {k: table[k] for k in ("objective", "planes", "tracked", "max_rounds", "tolerance")
           if k in table}
    variables = []
    for i, item in enumerate(_table_list(table.get("variables", []), "design.variables")):
        where = f"design.variables[{i}]"
        _only(item, {"name", "lower", "upper", "initial"}, where)
        name = item.get("name")
        unit = _variable_unit(name, sys)
        values = {k: parse_quantity(item[k], unit, f"{where}.{k}")
                  for k in ("lower", "upper", "initial") if k in item}
        for k in ("lower", "upper"):
            if k not in values:
                raise CaseError(f"{where}.{k}", None, "a bound is required")
        variables.append(Variable(str(name), values["lower"], values["upper"],
                                  values.get("initial")))
    out["variables"] = variables
    out["operating_points"] = _table_list(table.get("operating_points", []),
                                          "design.operating_points") or None
    limits = table.get("constraints", {})
    _only(limits, set(_CONSTRAINT_UNITS), "design.constraints")
    parsed = {}
    for key, value in limits.items():
        where, unit = f"design.constraints.{key}", _CONSTRAINT_UNITS[key]
        if key == "angle_of_attack":
            if not isinstance(value, list) or len(value) != 2:
                raise CaseError(where, value, "a pair [lowest, highest] of angles")
            parsed[key] = tuple(parse_quantity(v, unit, where) for v in value)
        else:
            parsed[key] = parse_quantity(value, unit, where)
    out["constraints"] = Constraints(**parsed)
    fins = table.get("fins", {})
    _only(fins, {f.name for f in dataclasses.fields(FinGeometry)}, "design.fins")
    out["fins"] = FinGeometry(**fins)
    return out


def _read_toml(path):
    import tomllib

    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError("design", str(path), f"a valid TOML file ({exc})") from exc


def _table_list(value, where):
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise CaseError(where, value, "an array of tables ([[...]])")
    return value


def _only(table, allowed, where):
    if not isinstance(table, dict):
        raise CaseError(where, table, "a table")
    for key in table:
        if key not in allowed:
            raise CaseError(f"{where}.{key}", table[key], "one of " + ", ".join(sorted(allowed)))


def _variable_unit(name, sys):
    """SI unit of a design variable: fin sizes, or the case field's metadata."""
    if name in FIN_VARIABLES:
        return FIN_VARIABLES[name]
    if not isinstance(name, str):
        raise CaseError("design.variables.name", name, "a string")
    steps = field_path(sys, name)
    if len(steps) < name.count(".") + 1:
        return ""  # unknown paths are reported by optimize() with the allowed names
    meta = steps[-1][1].metadata
    return meta.get("unit", "") if meta else ""
