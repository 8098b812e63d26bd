"""The design specification: what :func:`tethercs.design.optimize` varies and respects.

This module owns the design variables (:class:`Variable`), the controller whose gains are
variables (:class:`Controller`), the limits (:class:`Constraints`) and the reader of design
specification files (:func:`load_spec`: TOML with units, checked key by key, into the keyword
arguments of :func:`~tethercs.design.optimize`). The optimiser is :mod:`tethercs.design`,
where these names stay importable.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .errors import CaseError
from .fins import FIN_VARIABLES, FinGeometry
from .validation import field_path

__all__ = ["Variable", "Controller", "Constraints", "load_spec"]

GAIN_PREFIX = "controller."  # design variables named so are the controller's gains


@dataclass(frozen=True)
class Variable:
    """A design variable with its bounds (SI).

    Attributes
    ----------
    name : str
        A fin size (``horizontal_fin_area``, ``horizontal_fin_arm``, ``vertical_fin_area``,
        ``vertical_fin_arm``) or the dotted path of a quantity of the case, e.g.
        ``"body.attachment.x"`` or ``"body.derivatives.C_nr"`` (a raw derivative), or a gain of
        the design's :class:`Controller` (``"controller.kp"``, ``"controller.M_y.theta"``).
    lower, upper : float
    initial : float, optional
        Start value; default the case's value (0 for fin sizes and gains), clipped to the
        bounds.
    """

    name: str
    lower: float
    upper: float
    initial: float | None = None


CONTROLLER_KINDS = ("static", "pd", "pid", "lead_lag")


@dataclass(frozen=True)
class Controller:
    """A controller from body outputs to body inputs whose gains are design variables.

    The plant's driven inputs are ``u = sign K y`` (``sign = -1``: negative feedback, as
    ``control.feedback``), with ``y`` the measured outputs:

    * ``"static"``: ``K`` a matrix; its entry from ``y_j`` to ``u_i`` is the variable
      ``"controller.<u_i>.<y_j>"`` (e.g. ``"controller.M_y.theta"``);
    * ``"pd"``: ``inputs = (y, its rate)`` (e.g. ``("theta", "q")``), one driven input,
      ``u = sign (kp y + kd y')``: variables ``"controller.kp"``, ``"controller.kd"``;
    * ``"pid"``: the same with the integral of ``y``, ``"controller.ki"`` (one more state);
    * ``"lead_lag"``: one measured output, one driven input, ``u = sign k (s + zero)/(s +
      pole) y``: ``"controller.k"``, ``"controller.zero"``, ``"controller.pole"`` [rad/s].

    A body output is a coordinate, rate or displacement of the body (``theta``, ``q``,
    ``x_cm``, ``psi``, ``r``, ``y_A``, ...); a body input a force, a moment or a control
    surface (``M_y``, ``F_x``, ``delta_e``, ``M_z``, ...). The winch, anchor motion and gusts
    act on the cable, and the tensions and cable angles are the cable's: such loops are
    tuned on a given plant with :func:`tethercs.tune`.

    Attributes
    ----------
    kind : {"static", "pd", "pid", "lead_lag"}
    inputs : str or tuple of str
        The plant outputs the controller measures.
    outputs : str or tuple of str
        The plant inputs it drives.
    sign : {-1, 1}
    name : str
    """

    kind: str
    inputs: tuple
    outputs: tuple
    sign: int = -1
    name: str = "controller"

    def __post_init__(self):
        from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS

        if self.kind not in CONTROLLER_KINDS:
            raise CaseError("design.controller.kind", self.kind,
                            "one of " + ", ".join(map(repr, CONTROLLER_KINDS)))
        for key in ("inputs", "outputs"):
            value = getattr(self, key)
            names = (value,) if isinstance(value, str) else value
            if not isinstance(names, (tuple, list)) or not names or not all(
                    isinstance(n, str) for n in names) or len(set(names)) != len(names):
                raise CaseError(f"design.controller.{key}", value,
                                "a signal name or a list of distinct names")
            object.__setattr__(self, key, tuple(names))
        if self.kind in ("pd", "pid") and (len(self.inputs) != 2 or len(self.outputs) != 1):
            raise CaseError("design.controller.inputs", list(self.inputs),
                            f"two measured outputs (a signal and its rate, e.g. ['theta', "
                            f"'q']) and one driven input for a {self.kind!r} controller")
        if self.kind == "lead_lag" and (len(self.inputs) != 1 or len(self.outputs) != 1):
            raise CaseError("design.controller.inputs", list(self.inputs),
                            "one measured output and one driven input for a lead-lag")
        if self.sign not in (-1, 1) or isinstance(self.sign, bool):
            raise CaseError("design.controller.sign", self.sign, "-1 (negative feedback) or 1")
        if not isinstance(self.name, str) or not self.name:
            raise CaseError("design.controller.name", self.name, "a non-empty name")
        for plane in ("longitudinal", "lateral"):
            if set(self.outputs) <= {s.name for s in INPUT_SIGNALS[plane]} and set(
                    self.inputs) <= {s.name for s in OUTPUT_SIGNALS[plane]}:
                object.__setattr__(self, "_plane", plane)
                return
        raise CaseError("design.controller", f"inputs {list(self.inputs)}, outputs "
                        f"{list(self.outputs)}", "outputs and inputs of one plane (the "
                        "controller's inputs are plant outputs, e.g. 'theta'; its outputs "
                        "plant inputs, e.g. 'M_y')")

    @property
    def plane(self):
        """The plane whose signals the controller connects."""
        return self._plane

    @property
    def gain_names(self):
        """The variables of its gains (and a lead-lag's zero and pole), in order."""
        if self.kind == "static":
            return [f"{GAIN_PREFIX}{u}.{y}" for u in self.outputs for y in self.inputs]
        return [GAIN_PREFIX + n for n in _PARAMETERS[self.kind]]

    def direct(self, g):
        """``{(driven i, measured j): gain}`` of the static part (feedthrough), from the
        parameters ``g`` by name (numbers or CasADi expressions)."""
        if self.kind == "static":
            return {(i, j): g[f"{GAIN_PREFIX}{u}.{y}"] for i, u in enumerate(self.outputs)
                    for j, y in enumerate(self.inputs)}
        if self.kind == "lead_lag":
            return {(0, 0): g[GAIN_PREFIX + "k"]}
        return {(0, 0): g[GAIN_PREFIX + "kp"], (0, 1): g[GAIN_PREFIX + "kd"]}

    def dynamic(self, g):
        """The part with a state, ``(pair, n, d)``: ``n(s)/d(s)`` from the pair's measured
        output to its driven input (coefficients in descending powers of s), or None. A PID's
        is ``ki/s``; a lead-lag's ``k (s + zero)/(s + pole) - k = k (zero - pole)/(s + pole)``
        (its feedthrough ``k`` is in :meth:`direct`)."""
        if self.kind == "pid":
            return (0, 0), [g[GAIN_PREFIX + "ki"]], [1.0, 0.0]
        if self.kind == "lead_lag":
            k, zero, pole = (g[GAIN_PREFIX + n] for n in _PARAMETERS["lead_lag"])
            return (0, 0), [k * (zero - pole)], [1.0, pole]
        return None

    def actuator_gains_squared(self, g):
        """(driven index, squared gain) pairs that ``Constraints.gain_max`` bounds: each driven
        input's row of static gains; a lead-lag's gain at zero and at infinite frequency."""
        if self.kind == "lead_lag":
            k, zero, pole = (g[GAIN_PREFIX + n] for n in _PARAMETERS["lead_lag"])
            return [(0, k * k), (0, (k * zero) ** 2 / (pole * pole))]
        direct = self.direct(g)
        return [(i, sum(v * v for (row, _), v in direct.items() if row == i))
                for i in range(len(self.outputs))]

    def system(self, values):
        """The controller with the parameters ``{name: value}``, as a ``control.StateSpace``
        with its signal names (a PID's state is the integral of its first input)."""
        import control

        D = np.zeros((len(self.outputs), len(self.inputs)))
        for (i, j), v in self.direct(values).items():
            D[i, j] = float(v)
        dynamic = self.dynamic(values)
        names = dict(inputs=list(self.inputs), outputs=list(self.outputs), name=self.name)
        if dynamic is None:
            return control.ss([], [], [], D, **names)
        (i, j), num, den = dynamic
        B, C = np.zeros((1, len(self.inputs))), np.zeros((len(self.outputs), 1))
        B[0, j], C[i, 0] = 1.0, float(num[0])
        return control.ss([[-float(den[1])]], B, C, D, states=[f"{self.name}_x0"], **names)

    def gain_unit(self, name):
        """The SI unit of a parameter: the driven input's per measured output's (per second
        for the integral gain; rad/s for a lead-lag's zero and pole)."""
        from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS

        if name not in self.gain_names:
            raise CaseError("design.variables.name", name,
                            "a gain of the controller: " + ", ".join(self.gain_names))
        short = name[len(GAIN_PREFIX):]
        if short in ("zero", "pole"):
            return "rad/s"
        units = {s.name: s.unit for plane in INPUT_SIGNALS for s in INPUT_SIGNALS[plane]}
        units.update({s.name: s.unit for plane in OUTPUT_SIGNALS
                      for s in OUTPUT_SIGNALS[plane]})
        i, j = (self.outputs.index(short.split(".")[0]), self.inputs.index(short.split(".")[1])
                ) if self.kind == "static" else (0, int(short == "kd"))
        # u/(top/bottom), per second more for the integral: the form unit strings take (no
        # parentheses)
        top, _, bottom = units[self.inputs[j]].partition("/")
        integral = short == "ki"
        per_second = integral and bottom != "s"
        if integral and bottom == "s":
            bottom = ""
        return (units[self.outputs[i]] + (f" {bottom}" if bottom else "") + f"/{top}"
                + ("/s" if per_second else ""))


_PARAMETERS = {"pd": ("kp", "kd"), "pid": ("kp", "kd", "ki"), "lead_lag": ("k", "zero", "pole")}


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
    gain_max : float, optional
        Largest actuator gain of the design's :class:`Controller`: the norm of each driven
        input's row of static gains (proportional and rate; with one measured signal, the
        gain's magnitude) [SI units of the input per output]. An integral gain is bounded by
        its variable's bounds.
    stability_margin_min : float, optional
        Least stability (vector) margin ``min |1 + L(i omega)|`` of the controller's loop at
        every operating point: a constraint of the problem at a set of frequencies that an
        exchange loop grows from the exact loop's check (:func:`tethercs.loop_margins`) after
        each solve; a design that misses it on the exact loop is not ``feasible``.
    """

    angle_of_attack: tuple | None = None
    angle_top_min: float | None = None
    angle_anchor_min: float | None = None
    tension_top_max: float | None = None
    tension_anchor_max: float | None = None
    fin_area_max: float | None = None
    abscissa_max: float | None = None
    damping_ratio_min: float | None = None
    gain_max: float | None = None
    stability_margin_min: float | None = None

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
        if self.gain_max is not None and self.gain_max <= 0:
            raise CaseError("design.constraints.gain_max", self.gain_max, "a positive gain")
        if self.stability_margin_min is not None and not 0 < self.stability_margin_min <= 1:
            raise CaseError("design.constraints.stability_margin_min", self.stability_margin_min,
                            "a margin in (0, 1] (min |1 + L| tends to 1 where the loop gain "
                            "falls off)")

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


def check_bounds(var, where):
    """A clear error unless ``var`` has finite bounds, in order, and its initial value within."""
    for bound in ("lower", "upper"):
        value = getattr(var, bound)
        if not _is_number(value) or not math.isfinite(value):
            raise CaseError(f"{where}.{bound}", value, "a finite number (SI)")
    if not var.lower < var.upper:
        raise CaseError(f"{where}.upper", var.upper,
                        f"above the lower bound {var.lower!r}: the bounds are empty")
    if var.initial is not None and not (_is_number(var.initial)
                                        and var.lower <= var.initial <= var.upper):
        raise CaseError(f"{where}.initial", var.initial,
                        f"a number within [{var.lower!r}, {var.upper!r}]")


_SPEC_KEYS = {"objective", "planes", "tracked", "max_rounds", "tolerance", "fins", "variables",
              "operating_points", "constraints", "controller"}
_CONSTRAINT_UNITS = {"angle_of_attack": "rad", "angle_top_min": "rad", "angle_anchor_min": "rad",
                     "tension_top_max": "N", "tension_anchor_max": "N", "fin_area_max": "m^2",
                     "abscissa_max": "1/s", "damping_ratio_min": "", "gain_max": "",
                     "stability_margin_min": ""}
_CONTROLLER_KEYS = {"kind", "inputs", "outputs", "sign", "name", "gains"}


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

    A controller designed with them (co-design; see :class:`Controller`): its gains' bounds,
    with units, in ``[controller.gains]`` (a static controller's as
    ``<driven>.<measured> = {...}``, e.g. ``M_y.theta``)::

        [controller]
        kind = "pd"                     # "static", "pd", "pid" or "lead_lag"
        inputs = ["theta", "q"]         # the plant outputs it measures
        outputs = "M_y"                 # the plant input it drives
        [controller.gains]
        kp = {lower = "1 kN*m/rad", upper = "100 kN*m/rad", initial = "10 kN*m/rad"}
        kd = {lower = 1e3, upper = 1e5}   # N m s/rad
        [constraints]
        gain_max = 1e5                  # SI
        stability_margin_min = 0.3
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
        if isinstance(name, str) and name.startswith(GAIN_PREFIX):
            raise CaseError(f"{where}.name", name, "a quantity of the case or a fin size (a "
                            "controller's gains have their bounds in [controller.gains])")
        unit = _variable_unit(name, sys)
        values = {k: parse_quantity(item[k], unit, f"{where}.{k}")
                  for k in ("lower", "upper", "initial") if k in item}
        for k in ("lower", "upper"):
            if k not in values:
                raise CaseError(f"{where}.{k}", None, "a bound is required")
        variables.append(Variable(str(name), values["lower"], values["upper"],
                                  values.get("initial")))
    if "controller" in table:
        out["controller"], gains = _controller(table["controller"])
        variables += gains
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


def _controller(table):
    """The :class:`Controller` of a ``[controller]`` table and its gains' variables."""
    from .units import parse_quantity

    where = "design.controller"
    _only(table, _CONTROLLER_KEYS, where)
    for key in ("kind", "inputs", "outputs"):
        if key not in table:
            raise CaseError(f"{where}.{key}", None, "required")
    controller = Controller(**{k: v for k, v in table.items() if k != "gains"})
    gains = table.get("gains", {})
    paths = [name[len(GAIN_PREFIX):].split(".") for name in controller.gain_names]
    _only(gains, {path[0] for path in paths}, f"{where}.gains")
    for key, value in gains.items():  # a static controller's: driven -> measured
        if controller.kind == "static":
            _only(value, set(controller.inputs), f"{where}.gains.{key}")
    variables = []
    for name, path in zip(controller.gain_names, paths):
        at = f"{where}.gains." + ".".join(path)
        item = gains
        for key in path:
            item = item.get(key) if isinstance(item, dict) else None
        if not isinstance(item, dict) or not item:
            raise CaseError(at, item, "a table {lower, upper[, initial]} of the gain's bounds")
        _only(item, {"lower", "upper", "initial"}, at)
        unit = controller.gain_unit(name)
        values = {k: parse_quantity(v, unit, f"{at}.{k}") for k, v in item.items()}
        for k in ("lower", "upper"):
            if k not in values:
                raise CaseError(f"{at}.{k}", None, "a bound is required")
        variables.append(Variable(name, values["lower"], values["upper"],
                                  values.get("initial")))
    return controller, variables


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
