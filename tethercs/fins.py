"""Fins as increments of the body's stability derivatives and static curves.

A fin set of planform area S_f whose aerodynamic centre sits a tail arm l behind the mass centre,
with lift-curve slope a and dynamic-pressure ratio eta, adds (area ratio V = S_f/S, arm ratio
l/b, rate factor k = l/(U t*), i.e. 2 l/b for t* = b/2U and l/b for t* = b/U):

- horizontal fins: dC_zw = -a eta V, dC_mw = -a eta V l/b, dC_zq = -a eta V k,
  dC_mq = -a eta V (l/b) k; static curves dC_L = a eta V alpha, dC_m = -a eta V (l/b) alpha;
- vertical fins: dC_Yv = -a eta V, dC_nv = +a eta V l/b, dC_Yr = +a eta V k,
  dC_nr = -a eta V (l/b) k;
- both: the drag curve gains dC_D = C_Df (S_h + S_v)/S.

These are the tail contributions of airplane stability theory (Etkin and Reid, *Dynamics of
Flight*, 3rd ed., 1996, sections 2.4 and 5.5: C_mq = -2 a_t V_H l_t/c for t* = c/2U), in the
paper's stability axes and sign conventions (its eqs 33-34 have C_zw, C_mw, C_mq, C_Yv, C_nr < 0
and C_nv, C_Yr > 0). The lift-curve slope of each fin panel is Helmbold's low-aspect-ratio
formula (USAF DATCOM section 4.1.3.2, unswept): ``a = 2 pi A / (2 + sqrt(A^2 + 4))``. The fins
sit at zero incidence to the hull axis and on it (no roll derivatives); hull-fin interference,
downwash and sidewash are folded into ``efficiency``. The drag penalty is the fins' profile drag,
``drag_coefficient`` on their planform area.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .errors import CaseError
from .model import Derivatives, StaticAerodynamics

__all__ = ["FinGeometry", "FIN_VARIABLES", "lift_slope", "fin_increments", "apply_fins"]

# Fin design variables and their SI units.
FIN_VARIABLES = {
    "horizontal_fin_area": "m^2",
    "horizontal_fin_arm": "m",
    "vertical_fin_area": "m^2",
    "vertical_fin_arm": "m",
}


@dataclass(frozen=True)
class FinGeometry:
    """Properties shared by the added fins.

    Attributes
    ----------
    aspect_ratio : float
        Effective aspect ratio of a fin set (span^2 / planform area), for the lift-curve slope.
    efficiency : float
        Dynamic pressure at the fins over the free stream's, including interference (0 to 1.5).
    drag_coefficient : float
        Profile drag coefficient on the fins' planform area (both faces; about 0.008-0.012 for
        smooth fabric fins).
    horizontal_arm, vertical_arm : float
        Tail arms [m] used when a fin's area is designed but its arm is not.
    """

    aspect_ratio: float = 2.0
    efficiency: float = 1.0
    drag_coefficient: float = 0.01
    horizontal_arm: float = 0.0
    vertical_arm: float = 0.0

    def __post_init__(self):
        checks = (("aspect_ratio", 0.1, 20.0), ("efficiency", 0.0, 1.5),
                  ("drag_coefficient", 0.0, 0.2), ("horizontal_arm", -1e4, 1e4),
                  ("vertical_arm", -1e4, 1e4))
        for name, lo, hi in checks:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    lo <= value <= hi):
                raise CaseError(f"fins.{name}", value, f"a number from {lo:g} to {hi:g}")


def lift_slope(aspect_ratio):
    """Helmbold's lift-curve slope of an unswept surface [1/rad] (DATCOM 4.1.3.2)."""
    A = float(aspect_ratio)
    return 2.0 * math.pi * A / (2.0 + math.sqrt(A * A + 4.0))


def fin_increments(body, time_scale, fins, *, horizontal_fin_area=0.0, horizontal_fin_arm=0.0,
                   vertical_fin_area=0.0, vertical_fin_arm=0.0):
    """Increments of the derivatives and static curves due to added fins.

    Parameters
    ----------
    body : Body
        Gives the reference area S and length b.
    time_scale : {"half_length", "length"}
        The derivatives' time scale t* (b/2U or b/U).
    fins : FinGeometry
    horizontal_fin_area, vertical_fin_area : float
        Planform areas [m^2] (negative removes fin area).
    horizontal_fin_arm, vertical_fin_arm : float
        Distances of the fins' aerodynamic centres behind the mass centre [m].

    Returns
    -------
    derivatives : dict
        Name -> increment of the nondimensional derivatives.
    lift_slope, moment_slope, drag : float
        dC_L/dalpha, dC_m/dalpha [1/rad] and dC_D added to the static curves.
    """
    if body.reference_area is None or body.reference_length is None:
        raise CaseError("body.reference_area", body.reference_area,
                        "a reference area and length are needed to size fins")
    S, b = body.reference_area, body.reference_length
    a = lift_slope(fins.aspect_ratio) * fins.efficiency
    rate = 2.0 if time_scale == "half_length" else 1.0  # l / (U t*) = rate * l/b
    h, lh = horizontal_fin_area / S, horizontal_fin_arm / b
    v, lv = vertical_fin_area / S, vertical_fin_arm / b
    derivatives = {
        "C_zw": -a * h, "C_mw": -a * h * lh, "C_zq": -a * h * rate * lh,
        "C_mq": -a * h * rate * lh * lh,
        "C_Yv": -a * v, "C_nv": a * v * lv, "C_Yr": a * v * rate * lv,
        "C_nr": -a * v * rate * lv * lv,
    }
    drag = fins.drag_coefficient * (horizontal_fin_area + vertical_fin_area) / S
    return derivatives, a * h, -a * h * lh, drag


def apply_fins(sys, fins=None, **sizes):
    """The system with fins added to its body.

    Parameters
    ----------
    sys : TetheredSystem
    fins : FinGeometry, optional
    **sizes
        ``horizontal_fin_area``, ``horizontal_fin_arm``, ``vertical_fin_area``,
        ``vertical_fin_arm`` (SI), as in :func:`fin_increments`.

    Returns
    -------
    TetheredSystem
    """
    unknown = set(sizes) - set(FIN_VARIABLES)
    if unknown:
        raise TypeError(f"apply_fins() got unknown fin sizes {sorted(unknown)}")
    body = sys.body
    old = body.derivatives or Derivatives()
    increments, d_lift, d_moment, d_drag = fin_increments(
        body, old.time_scale, fins or FinGeometry(), **sizes)
    derivatives = dataclasses.replace(
        old, **{name: getattr(old, name) + value for name, value in increments.items()})

    def with_fins(aero):
        aero = aero or StaticAerodynamics()
        return StaticAerodynamics(lift=_add_linear(aero.lift, 0.0, d_lift),
                                  drag=_add_linear(aero.drag, d_drag, 0.0),
                                  pitching_moment=_add_linear(aero.pitching_moment, 0.0,
                                                              d_moment))

    changes = {"body.derivatives": derivatives, "body.aerodynamics": with_fins(body.aerodynamics),
               **_operating_point_increments(body, increments)}
    if body.aerodynamics_function is not None:
        function = body.aerodynamics_function
        changes["body.aerodynamics_function"] = lambda u, h: with_fins(function(u, h))
    return sys.replace(changes)


def _operating_point_increments(body, increments):
    """The fin increments added to a derivative table and function too (their values replace
    ``body.derivatives``' at each operating point)."""
    changes = {}
    table = body.derivative_table
    if table is not None:
        changes["body.derivative_table"] = dataclasses.replace(table, **{
            name: tuple(tuple(v + increments[name] for v in row) for row in getattr(table, name))
            for name in table.names if name in increments})
    function = body.derivative_function
    if function is not None:
        def shifted(wind_speed, altitude):
            values = dict(function(wind_speed, altitude))
            return {name: value + increments.get(name, 0.0) for name, value in values.items()}

        changes["body.derivative_function"] = shifted
    return changes


def _add_linear(curve, offset, slope):
    """The curve plus ``offset + slope * alpha``."""
    if offset == 0.0 and slope == 0.0:
        return curve
    if curve.is_table:
        values = tuple(v + offset + slope * a for a, v in zip(curve.alpha, curve.values))
        return dataclasses.replace(curve, values=values)
    coefficients = list(curve.coefficients) + [0.0] * max(0, 2 - len(curve.coefficients))
    coefficients[0] += offset + slope * curve.alpha_ref  # polynomial in alpha - alpha_ref
    coefficients[1] += slope
    return dataclasses.replace(curve, coefficients=tuple(coefficients))
