"""Model objects: cable, body, environment, analysis options and the tethered system.

All objects are frozen dataclasses holding SI values. They validate on construction and raise
:class:`~tethercs.errors.CaseError` naming the field (as a dotted path), the value and what is
allowed. The field metadata (unit, allowed range, description) is the single source from which the
case-file reader parses quantities and from which the case-file reference is written.

Frames (see the theory pages): body positions are given from the mass centre in body axes, x
forward and z down; the cable frame has X horizontal downwind and Z up from the anchor.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import typing
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .errors import CaseError

__all__ = [
    "Cable",
    "Inertia",
    "Point",
    "Curve",
    "StaticAerodynamics",
    "Derivatives",
    "DerivativeTable",
    "LONGITUDINAL_DERIVATIVES",
    "LATERAL_DERIVATIVES",
    "CONTROL_DERIVATIVES",
    "Body",
    "Gas",
    "Gyration",
    "Environment",
    "Analysis",
    "TetheredSystem",
    "PLANES",
]

PLANES = ("longitudinal", "lateral")

# Physical bounds of the fields: generous beyond any tethered system built, and small enough
# that every solver stays in floating-point range and bounded work.
MAX_CABLE_LENGTH = 1e6  # m; the longest tethers and tow cables are some 10 km
MAX_MASS = 1e9  # kg; a large ship is 1e8 kg
MAX_BODY_SIZE = 1e3  # m; body lengths, positions on the body
MAX_INERTIA = 1e15  # kg m^2; the largest mass at a radius of gyration of 1 km
MAX_VOLUME = 1e7  # m^3; the largest airships displace 2e5 m^3
MAX_BUOYANCY = 1e11  # N; the weight of 1e7 m^3 of sea water
MAX_DERIVATIVE = 1e3  # nondimensional derivatives are of order 1 (added masses of order 10)
MAX_COEFFICIENT = 100.0  # static force and moment coefficients
MAX_CURVE_POINTS = 1000  # points of a coefficient table
MAX_POLYNOMIAL_TERMS = 10  # terms of a coefficient polynomial


def quantity(unit, doc, default=dataclasses.MISSING, *, minimum=None, maximum=None,
             exclusive=False, optional=False):
    """A float field with its unit, description and allowed range in the metadata.

    Give every quantity a physically plausible ``minimum`` and ``maximum``: the range is checked
    on construction (before any solver runs), stated in the case-file reference, and keeps the
    solvers within floating-point range and bounded work.
    """
    meta = dict(kind="quantity", unit=unit, doc=doc, minimum=minimum, maximum=maximum,
                exclusive=exclusive, optional=optional)
    return field(default=default, metadata=meta)


def choice(options, doc, default):
    """A string field restricted to ``options``."""
    return field(default=default, metadata=dict(kind="choice", options=tuple(options), doc=doc))


def section(doc, default=dataclasses.MISSING, default_factory=dataclasses.MISSING,
            optional=False):
    """A nested model object (a TOML table)."""
    meta = dict(kind="section", doc=doc, optional=optional)
    return field(default=default, default_factory=default_factory, metadata=meta)


def _allowed_range(meta):
    lo, hi, excl = meta["minimum"], meta["maximum"], meta["exclusive"]
    unit = f" [{meta['unit']}]" if meta["unit"] else ""
    parts = []
    if lo is not None:
        parts.append(f"{'>' if excl else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"<= {hi:g}")
    return "a finite number" + (" " + " and ".join(parts) if parts else "") + unit


def finite_float(value, field, allowed):
    """``value`` as a finite float, or a CaseError naming ``field``.

    Booleans, complex numbers, strings and other non-real objects are refused rather than
    converted (``True`` is not 1, ``1+1j`` does not lose its imaginary part); integers too large
    for a float and NaN or infinite values are refused with ``allowed`` as the reason.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise CaseError(field, value, allowed)
    try:
        number = float(value)
    except (OverflowError, ValueError, TypeError):
        raise CaseError(field, value, allowed) from None
    if not math.isfinite(number):
        raise CaseError(field, value, allowed)
    return number


def _in_range(value, minimum, maximum, exclusive=False):
    if minimum is not None and (value <= minimum if exclusive else value < minimum):
        return False
    return maximum is None or value <= maximum


@functools.cache
def _hints(cls):
    return typing.get_type_hints(cls)


def section_class(hint):
    """The model class in a type hint (``Point``, ``Derivatives | None``), or None."""
    for candidate in (hint, *typing.get_args(hint)):
        if isinstance(candidate, type) and dataclasses.is_dataclass(candidate):
            return candidate
    return None


class _Validated:
    """Validation of the fields declared with :func:`quantity`, :func:`choice`, :func:`section`."""

    _section: ClassVar[str] = ""

    def _path(self, name):
        return f"{self._section}.{name}" if self._section else name

    def __post_init__(self):
        for f in dataclasses.fields(self):
            kind = f.metadata.get("kind")
            value = getattr(self, f.name)
            if kind == "quantity":
                self._check_quantity(f, value)
            elif kind == "section":
                self._check_section(f, value, _hints(type(self)))
            elif kind == "integer":
                self._check_integer(f, value)
            elif kind == "choice" and value not in f.metadata["options"]:
                raise CaseError(self._path(f.name), value,
                                "one of " + ", ".join(repr(o) for o in f.metadata["options"]))
        self._check()

    def _check_quantity(self, f, value):
        meta = f.metadata
        if value is None:
            if meta["optional"]:
                return
            raise CaseError(self._path(f.name), value, "required: " + _allowed_range(meta))
        if isinstance(value, str):
            from .units import parse_quantity

            value = parse_quantity(value, meta["unit"], field=self._path(f.name))
        value = finite_float(value, self._path(f.name), _allowed_range(meta))
        if not _in_range(value, meta["minimum"], meta["maximum"], meta["exclusive"]):
            raise CaseError(self._path(f.name), value, _allowed_range(meta))
        object.__setattr__(self, f.name, value)

    def _check_integer(self, f, value):
        meta = f.metadata
        if value is None and meta.get("optional"):
            return
        options = meta.get("options")
        low, high = meta.get("minimum"), meta.get("maximum")
        integer = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
        if not integer or not (value in options if options else _in_range(value, low, high)):
            raise CaseError(self._path(f.name), value, " or ".join(map(str, options)) if options
                            else f"an integer from {low} to {high}")

    def _check_section(self, f, value, hints):
        cls = section_class(hints[f.name])
        if value is None and f.metadata.get("optional"):
            return
        if cls is not None and not isinstance(value, cls):
            raise CaseError(self._path(f.name), value,
                            f"a tethercs.{cls.__name__} (a table with keys "
                            + ", ".join(g.name for g in dataclasses.fields(cls)
                                        if g.name not in _INTERNAL_OF.get(cls, ())) + ")")

    def _check(self):
        """Cross-field checks of a subclass."""


@dataclass(frozen=True)
class Cable(_Validated):
    """A tether: uniform, perfectly flexible and inextensible, of round cross-section.

    Loads follow Hoerner: cross-flow drag ``q d K sin(phi)|sin(phi)|`` normal to the cable and
    skin friction ``q d_t C_a0 cos(phi)|cos(phi)|`` along it.
    """

    _section: ClassVar[str] = "cable"

    length: float = quantity("m", "unstretched length from anchor to attachment point",
                             minimum=0, exclusive=True, maximum=MAX_CABLE_LENGTH)
    diameter: float = quantity("m", "diameter d (a slender tether: at most 1 m)", minimum=0,
                               exclusive=True, maximum=1.0)
    mass_per_length: float = quantity("kg/m", "mass per unit length rho_c (heavy chain: some "
                                      "100 kg/m)", minimum=0, exclusive=True, maximum=1e4)
    normal_drag_coefficient: float = quantity(
        "", "cross-flow drag coefficient K (Hoerner; about 1.2 subcritical)", 1.2, minimum=0,
        maximum=3)
    tangential_drag_coefficient: float = quantity(
        "", "tangential (skin-friction) drag coefficient C_a0", 0.0, minimum=0, maximum=1)
    tangential_drag_reference: str = choice(
        ("diameter", "circumference"),
        "length on which C_a0 is based: d (default) or pi d (the MoorDyn convention)",
        "diameter")
    added_mass_coefficient: float = quantity(
        "", "added-mass coefficient C_A of the cross-flow (1 for a circular cylinder)", 1.0,
        minimum=0, maximum=5)
    bodies: tuple = field(default=(), metadata=dict(
        kind="bodies", doc="bodies along the cable ([[cable.bodies]] tables, from the anchor "
        "up): tethercs.PointBody or tethercs.RigidBody"))

    def _check(self):
        _check_bodies(self.bodies, self.length)

    @property
    def friction_length(self):
        """The length d_t on which the tangential drag coefficient is based [m]."""
        return self.diameter * (math.pi if self.tangential_drag_reference == "circumference"
                                else 1.0)

    @property
    def area(self):
        """Cross-section area pi d^2/4 [m^2]."""
        return math.pi * self.diameter**2 / 4

    def weight_per_length(self, density, gravity):
        """Weight per length in the fluid, ``(rho_c - rho A) g`` [N/m]."""
        return (self.mass_per_length - density * self.area) * gravity

    def virtual_mass_per_length(self, density):
        """Mass per length including the fluid's added mass of cross-flow [kg/m]."""
        return self.mass_per_length + self.added_mass_coefficient * density * self.area


MAX_BODIES_ALONG = 100  # bodies along one cable: each adds a junction to every evaluation


def _check_bodies(bodies, length):
    """Bodies along the cable: strictly inside it, listed from the anchor up, names unique."""
    if not isinstance(bodies, tuple) or not all(getattr(b, "along_cable", False)
                                                for b in bodies):
        raise CaseError("cable.bodies", bodies, "a tuple of tethercs.PointBody or "
                        "tethercs.RigidBody")
    if len(bodies) > MAX_BODIES_ALONG:
        raise CaseError("cable.bodies", f"{len(bodies)} bodies", f"at most {MAX_BODIES_ALONG}")
    seen, below = set(), (0.0, "the anchor")
    for b in bodies:
        if b.name in seen:
            raise CaseError(f"cable.bodies.{b.name}.name", b.name,
                            "a name not used by another body along the cable")
        seen.add(b.name)
        if not b.position < length:
            raise CaseError(f"cable.bodies.{b.name}.position", b.position,
                            f"an arc length strictly inside the cable, below its length "
                            f"{length:g} m")
        if not b.position > below[0]:
            raise CaseError(f"cable.bodies.{b.name}.position", b.position,
                            f"an arc length above {below[1]} (at {below[0]:g} m; bodies are "
                            "listed from the anchor up, at distinct positions)")
        below = (b.position, f"body {b.name!r}")


@dataclass(frozen=True)
class Inertia(_Validated):
    """Moments and product of inertia about the mass centre in body axes [kg m^2].

    ``xz`` is the product of inertia with the sign convention of Etkin, so that the inertia
    tensor is ``[[xx, 0, -xz], [0, yy, 0], [-xz, 0, zz]]``.
    """

    _section: ClassVar[str] = "body.inertia"

    xx: float = quantity("kg*m^2", "roll moment of inertia Ixx", minimum=0, exclusive=True,
                         maximum=MAX_INERTIA)
    yy: float = quantity("kg*m^2", "pitch moment of inertia Iyy", minimum=0, exclusive=True,
                         maximum=MAX_INERTIA)
    zz: float = quantity("kg*m^2", "yaw moment of inertia Izz", minimum=0, exclusive=True,
                         maximum=MAX_INERTIA)
    xz: float = quantity("kg*m^2", "product of inertia Ixz", 0.0, minimum=-MAX_INERTIA,
                         maximum=MAX_INERTIA)

    def _check(self):
        if self.xz**2 >= self.xx * self.zz:
            raise CaseError(self._path("xz"), self.xz,
                            f"|xz| < sqrt(xx*zz) = {math.sqrt(self.xx * self.zz):g} "
                            "(the inertia tensor must be positive definite)")

    def tensor(self):
        """The 3x3 inertia tensor in body axes."""
        return np.array([[self.xx, 0.0, -self.xz], [0.0, self.yy, 0.0], [-self.xz, 0.0, self.zz]])


@dataclass(frozen=True)
class Point(_Validated):
    """A point in the body's plane of symmetry, from the mass centre in body axes [m]."""

    _section: ClassVar[str] = "body.point"

    x: float = quantity("m", "forward of the mass centre", 0.0, minimum=-MAX_BODY_SIZE,
                        maximum=MAX_BODY_SIZE)
    z: float = quantity("m", "below the mass centre", 0.0, minimum=-MAX_BODY_SIZE,
                        maximum=MAX_BODY_SIZE)

    def vector(self):
        """The point as a 3-vector (x, 0, z) in body axes."""
        return np.array([self.x, 0.0, self.z])


@dataclass(frozen=True)
class Curve:
    """A static aerodynamic coefficient as a function of angle of attack (radians).

    Either a polynomial in ``alpha - alpha_ref`` (``coefficients`` in increasing powers) or a
    table (``alpha``, ``values``) interpolated by a shape-preserving cubic (PCHIP). An empty curve
    is identically zero.
    """

    coefficients: tuple = ()
    alpha_ref: float = 0.0
    alpha: tuple = ()
    values: tuple = ()
    name: str = dataclasses.field(default="curve", compare=False)

    def __post_init__(self):
        coefficients = self._numbers("coefficients", lambda k: f"rad^-{k}" if k else "",
                                     MAX_DERIVATIVE, MAX_POLYNOMIAL_TERMS)
        alpha = self._numbers("alpha", lambda k: "rad", math.pi, MAX_CURVE_POINTS)
        values = self._numbers("values", lambda k: "", MAX_COEFFICIENT, MAX_CURVE_POINTS)
        alpha_ref = _curve_number(self.alpha_ref, f"{self.name}.alpha_ref", "rad", math.pi)
        for attr, value in (("coefficients", coefficients), ("alpha", alpha), ("values", values),
                            ("alpha_ref", alpha_ref)):
            object.__setattr__(self, attr, value)
        if self.coefficients and abs(self.coefficients[0]) > MAX_COEFFICIENT:
            raise CaseError(f"{self.name}.coefficients[0]", self.coefficients[0],
                            f"a coefficient at alpha_ref of magnitude <= {MAX_COEFFICIENT:g}")
        if self.coefficients and self.alpha:
            raise CaseError(self.name, "coefficients and table",
                            "either polynomial coefficients or an (alpha, values) table, not both")
        if self.alpha or self.values:
            if len(self.alpha) != len(self.values) or len(self.alpha) < 2:
                raise CaseError(f"{self.name}.values", self.values,
                                "as many values as alpha points, at least 2")
            if np.any(np.diff(self.alpha) <= 0):
                raise CaseError(f"{self.name}.alpha", self.alpha, "strictly increasing angles")

    def _numbers(self, attr, unit, bound, longest):
        """The list ``attr`` as a tuple of finite floats within +-``bound``."""
        items = getattr(self, attr)
        path = f"{self.name}.{attr}"
        if isinstance(items, (str, bytes, dict)) or not np.iterable(items):
            items = (items,)
        items = list(np.asarray(items, dtype=object).ravel()) if isinstance(
            items, np.ndarray) else list(items)
        if len(items) > longest:
            raise CaseError(path, f"{len(items)} entries", f"at most {longest} entries")
        return tuple(_curve_number(v, f"{path}[{k}]", unit(k), bound)
                     for k, v in enumerate(items))

    @property
    def is_table(self):
        return bool(self.alpha)

    @property
    def range(self):
        """The angle-of-attack interval where the curve is defined [rad]."""
        return (self.alpha[0], self.alpha[-1]) if self.is_table else (-math.pi, math.pi)

    def _interpolant(self):
        from scipy.interpolate import PchipInterpolator

        return PchipInterpolator(self.alpha, self.values, extrapolate=True)

    def __call__(self, alpha):
        """The coefficient at ``alpha`` [rad]."""
        if self.is_table:
            return self._interpolant()(alpha)
        if not self.coefficients:
            return np.zeros_like(np.asarray(alpha, dtype=float)) + 0.0
        return np.polynomial.polynomial.polyval(np.asarray(alpha) - self.alpha_ref,
                                                self.coefficients)

    def slope(self, alpha):
        """d(coefficient)/d(alpha) at ``alpha`` [1/rad]."""
        if self.is_table:
            return self._interpolant().derivative()(alpha)
        if len(self.coefficients) < 2:
            return np.zeros_like(np.asarray(alpha, dtype=float)) + 0.0
        dc = np.polynomial.polynomial.polyder(self.coefficients)
        return np.polynomial.polynomial.polyval(np.asarray(alpha) - self.alpha_ref, dc)


def _curve_number(value, path, unit, bound):
    """One number of a curve: a float, or a string with units, within +-``bound``."""
    if isinstance(value, str):
        from .units import parse_quantity

        value = parse_quantity(value, unit, field=path)
    allowed = f"a finite number from {-bound:g} to {bound:g}" + (f" [{unit}]" if unit else "")
    number = finite_float(value, path, allowed)
    if abs(number) > bound:
        raise CaseError(path, number, allowed)
    return number


@dataclass(frozen=True)
class StaticAerodynamics:
    """Static lift, drag and pitching-moment coefficients against angle of attack.

    Coefficients are based on the body's reference area S and (for the moment) reference length
    b, with the dynamic pressure of the wind at the body. The pitching moment is about the mass
    centre, nose up positive.
    """

    lift: Curve = Curve(name="body.aerodynamics.lift")
    drag: Curve = Curve(name="body.aerodynamics.drag")
    pitching_moment: Curve = Curve(name="body.aerodynamics.pitching_moment")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if not isinstance(getattr(self, f.name), Curve):
                raise CaseError(f"body.aerodynamics.{f.name}", getattr(self, f.name),
                                "a tethercs.Curve (a table with keys coefficients, alpha_ref, "
                                "alpha, values)")


LONGITUDINAL_DERIVATIVES = (
    "C_xu", "C_xw", "C_xq", "C_xa1", "C_xa3", "C_x_alpha2",
    "C_zu", "C_zw", "C_zq", "C_za1", "C_za3", "C_z_alpha2",
    "C_mu", "C_mw", "C_mq", "C_ma1", "C_ma3", "C_m_alpha2",
)
LATERAL_DERIVATIVES = (
    "C_Yv", "C_Yp", "C_Yr", "C_Ya2", "C_Y_alpha1", "C_Y_alpha3",
    "C_lv", "C_lp", "C_lr", "C_la2", "C_l_alpha1", "C_l_alpha3",
    "C_nv", "C_np", "C_nr", "C_na2", "C_n_alpha1", "C_n_alpha3",
)
# Control derivatives: per radian of elevator (x, z, m) and rudder (Y, l, n) deflection.
CONTROL_DERIVATIVES = ("C_x_delta", "C_z_delta", "C_m_delta", "C_Y_delta", "C_l_delta",
                       "C_n_delta")


def _derivative_field(name):
    axis = {"x": "X force", "z": "Z force", "m": "pitching moment", "Y": "side force",
            "l": "rolling moment", "n": "yawing moment"}[name[2]]
    var = name[3:].lstrip("_")
    what = {"u": "u/U", "w": "w/U", "v": "v/U", "q": "q t*", "p": "p t*", "r": "r t*",
            "a1": "du/dt t*/U", "a2": "dv/dt t*/U", "a3": "dw/dt t*/U",
            "alpha1": "dp/dt t*^2", "alpha2": "dq/dt t*^2", "alpha3": "dr/dt t*^2",
            "delta": ("the elevator deflection delta_e [rad], trailing edge down positive"
                      if name[2] in "xzm" else "the rudder deflection delta_r [rad], trailing "
                      "edge to port positive")}[var]
    return quantity("", f"derivative of the {axis} coefficient with respect to {what}", 0.0,
                    minimum=-MAX_DERIVATIVE, maximum=MAX_DERIVATIVE)


def _make_derivatives():
    ns = {"__annotations__": {}}
    ns["__doc__"] = """Nondimensional stability derivatives in stability axes (the paper's names).

    Forces are made nondimensional by ``q S``, moments by ``q S b``; velocities by U, rates by
    ``1/t*``, linear accelerations by ``U/t*`` and angular accelerations by ``1/t*^2``, with the
    time scale ``t* = b/(2U)`` (``time_scale = "half_length"``, Etkin's convention, which the
    paper's added-mass values support) or ``t* = b/U`` (``"length"``).

    ``u_reading`` says how the speed derivatives C_xu, C_zu, C_mu are read:
    ``"coefficient_only"`` (the printed values hold the dynamic pressure fixed, so the dimensional
    derivative adds ``2 C_0``: ``X_u = q S (C_xu - 2 C_D0)/U``), or ``"as_given"``
    (``X_u = q S C_xu / U``). They coincide when the trim coefficients are zero.
    """
    ns["_section"] = "body.derivatives"
    ns["__annotations__"]["_section"] = ClassVar[str]
    ns["__annotations__"]["convention"] = str
    ns["convention"] = choice(("delaurier1972",), "names and axes of the derivatives: "
                              "DeLaurier (1972), wind-aligned stability axes", "delaurier1972")
    ns["__annotations__"]["time_scale"] = str
    ns["time_scale"] = choice(("half_length", "length"), "time scale t* = b/(2U) or b/U",
                              "half_length")
    ns["__annotations__"]["u_reading"] = str
    ns["u_reading"] = choice(("coefficient_only", "as_given"),
                             "how C_xu, C_zu, C_mu are read (see the class docs)",
                             "coefficient_only")
    for name in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES + CONTROL_DERIVATIVES:
        ns["__annotations__"][name] = float
        ns[name] = _derivative_field(name)
    cls = type("Derivatives", (_Validated,), ns)
    cls.__module__ = __name__
    return dataclass(frozen=True)(cls)


Derivatives = _make_derivatives()
Derivatives.__qualname__ = "Derivatives"


MAX_TABLE_NODES = 200  # nodes of an operating-point table axis


def _check_axis(table, name, unit):
    """An axis of an operating-point table: at least 2 increasing finite numbers."""
    values = getattr(table, name)
    path = table._path(name)
    if values is None or isinstance(values, (str, bytes)) or not np.iterable(values):
        raise CaseError(path, values, f"a list of at least 2 increasing numbers [{unit}]")
    values = tuple(finite_float(v, f"{path}[{k}]", f"a finite number [{unit}]")
                   for k, v in enumerate(values))
    if not 2 <= len(values) <= MAX_TABLE_NODES:
        raise CaseError(path, f"{len(values)} entries", f"2 to {MAX_TABLE_NODES} nodes")
    if any(b <= a for a, b in zip(values, values[1:])):
        raise CaseError(path, values, "strictly increasing values")
    object.__setattr__(table, name, values)
    return values


def _make_derivative_table():
    ns = {"__annotations__": {}}
    ns["__doc__"] = """Stability derivatives tabulated over the operating point.

    ``wind_speeds`` (the wind at the body) and ``altitudes`` (of the attachment point) are the
    axes; each derivative given is a grid of ``len(wind_speeds)`` rows of ``len(altitudes)``
    values, interpolated by a shape-preserving cubic (PCHIP) along each axis, so that the
    values are exact at the nodes and stay between neighbouring nodes. A tabulated derivative
    replaces the one of ``body.derivatives`` (whose convention, time scale and reading of the
    speed derivatives apply); an operating point outside the table is an error.
    """
    ns["_section"] = "body.derivative_table"
    ns["__annotations__"]["_section"] = ClassVar[str]
    ns["__annotations__"]["wind_speeds"] = tuple
    ns["wind_speeds"] = field(default=None, metadata=dict(
        kind="quantities", unit="m/s", doc="wind speeds at the body of the table's rows, "
        "increasing"))
    ns["__annotations__"]["altitudes"] = tuple
    ns["altitudes"] = field(default=None, metadata=dict(
        kind="quantities", unit="m", doc="altitudes of the table's columns, increasing"))
    for name in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES:
        ns["__annotations__"][name] = tuple | None
        ns[name] = field(default=None, metadata=dict(
            kind="grid", optional=True, doc=f"{name} over (wind_speeds, altitudes)"))
    ns["_check"] = _check_derivative_table
    ns["at"] = _table_at
    ns["names"] = property(lambda self: tuple(
        n for n in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES
        if getattr(self, n) is not None))
    cls = type("DerivativeTable", (_Validated,), ns)
    cls.__module__ = __name__
    return dataclass(frozen=True)(cls)


def _check_derivative_table(self):
    speeds = _check_axis(self, "wind_speeds", "m/s")
    altitudes = _check_axis(self, "altitudes", "m")
    for name in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES:
        grid = getattr(self, name)
        if grid is None:
            continue
        path = self._path(name)
        rows = list(grid) if np.iterable(grid) and not isinstance(grid, (str, bytes)) else None
        if rows is None or len(rows) != len(speeds) or any(
                isinstance(r, (str, bytes)) or not np.iterable(r) or len(r) != len(altitudes)
                for r in rows):
            raise CaseError(path, _shorten(str(grid)), f"{len(speeds)} rows (one a wind speed) "
                            f"of {len(altitudes)} numbers (one an altitude)")
        allowed = f"a finite number from {-MAX_DERIVATIVE:g} to {MAX_DERIVATIVE:g}"
        values = tuple(tuple(finite_float(v, f"{path}[{i}][{j}]", allowed)
                             for j, v in enumerate(r)) for i, r in enumerate(rows))
        for i, r in enumerate(values):
            for j, v in enumerate(r):
                if abs(v) > MAX_DERIVATIVE:
                    raise CaseError(f"{path}[{i}][{j}]", v, allowed)
        object.__setattr__(self, name, values)
    if not self.names:
        raise CaseError(self._path("C_xu"), None, "at least one tabulated derivative")


def _table_at(self, wind_speed, altitude):
    """The tabulated derivatives at the operating point ``(wind_speed, altitude)`` (SI).

    Returns
    -------
    dict
        Name -> value of each tabulated derivative.

    Raises
    ------
    CaseError
        Outside the table, naming the axis and its range.
    """
    from scipy.interpolate import PchipInterpolator

    point = []
    for axis, value, unit in (("wind_speeds", wind_speed, "m/s"), ("altitudes", altitude, "m")):
        nodes = getattr(self, axis)
        slack = 1e-9 * max(abs(nodes[0]), abs(nodes[-1]), 1.0)
        if not nodes[0] - slack <= value <= nodes[-1] + slack:
            raise CaseError(self._path(axis), float(value),
                            f"an operating point inside the table: {nodes[0]:g} to "
                            f"{nodes[-1]:g} {unit}")
        point.append(min(max(float(value), nodes[0]), nodes[-1]))
    grids = np.array([getattr(self, n) for n in self.names])  # (names, speeds, altitudes)
    across = PchipInterpolator(self.altitudes, grids, axis=2)(point[1])  # (names, speeds)
    values = PchipInterpolator(self.wind_speeds, across, axis=1)(point[0])
    return dict(zip(self.names, (float(v) for v in values)))


DerivativeTable = _make_derivative_table()
DerivativeTable.__qualname__ = "DerivativeTable"


@dataclass(frozen=True)
class Gyration(_Validated):
    """Radii of gyration of a part about axes through its centroid, parallel to the body axes."""

    _section: ClassVar[str] = "body.gyration"

    x: float = quantity("m", "radius of gyration about the x axis (roll)", 0.0, minimum=0,
                        maximum=MAX_BODY_SIZE)
    y: float = quantity("m", "radius of gyration about the y axis (pitch)", 0.0, minimum=0,
                        maximum=MAX_BODY_SIZE)
    z: float = quantity("m", "radius of gyration about the z axis (yaw)", 0.0, minimum=0,
                        maximum=MAX_BODY_SIZE)

    def _check(self):
        squares = {name: getattr(self, name) ** 2 for name in ("x", "y", "z")}
        total = sum(squares.values())
        for name, square in squares.items():
            if square > (total - square) * (1 + 1e-12):
                raise CaseError(self._path(name), getattr(self, name),
                                f"at most sqrt of the sum of the other squares, "
                                f"{math.sqrt(total - square):g} m (a mass distribution's "
                                "moments obey I_x <= I_y + I_z)")

    def vector(self):
        """The radii (x, y, z) as a 3-vector."""
        return np.array([self.x, self.y, self.z])


@dataclass(frozen=True)
class Gas(_Validated):
    """The lifting gas and the ballonet of a hull of volume ``body.volume``.

    With a gas section the body's ``mass`` and ``inertia`` are the structure's (everything but
    the lifting gas and the ballonet air; the inertia about ``structure_center``), and every
    position of the body (attachment, centre of buoyancy, the centres here) is from a datum
    fixed in the hull, body axes. The lifting gas is given by its ``mass`` or by its
    ``fill_fraction`` of the hull at ``launch_altitude``; see :mod:`tethercs.gas` for the
    model. It needs the standard atmosphere (``environment.fluid = "isa"``).
    """

    _section: ClassVar[str] = "body.gas"

    gas: str = choice(("helium", "hydrogen", "custom"), "the lifting gas ('custom': give "
                      "gas_constant)", "helium")
    gas_constant: float | None = quantity("J/(kg*K)", "specific gas constant R/M of a custom "
                                          "gas", None, minimum=100, maximum=10000,
                                          optional=True)
    mass: float | None = quantity("kg", "mass of the lifting gas (or fill_fraction)", None,
                                  minimum=0, exclusive=True, maximum=MAX_MASS, optional=True)
    fill_fraction: float | None = quantity(
        "", "gas volume / hull volume at launch_altitude (instead of mass)", None, minimum=0,
        exclusive=True, maximum=1, optional=True)
    launch_altitude: float = quantity("m", "altitude at which fill_fraction is given", 0.0,
                                      minimum=-500, maximum=20000)
    superpressure: float = quantity("Pa", "hull pressure above the ambient", 0.0, minimum=0,
                                    maximum=1e5)
    superheat: float = quantity("K", "gas temperature above the ambient", 0.0, minimum=-100,
                                maximum=200)
    structure_center: Point = section("mass centre of the structure, from the datum",
                                      default_factory=Point)
    gas_center: Point = section("centroid of the lifting gas, from the datum",
                                default_factory=Point)
    ballonet_center: Point = section("centroid of the ballonet air, from the datum",
                                     default_factory=Point)
    gas_gyration: Gyration = section("radii of gyration of the lifting gas about its centroid",
                                     default_factory=Gyration)
    ballonet_gyration: Gyration = section("radii of gyration of the ballonet air about its "
                                          "centroid", default_factory=Gyration)

    def _check(self):
        if (self.mass is None) == (self.fill_fraction is None):
            raise CaseError(self._path("mass"), self.mass,
                            "give either body.gas.mass or body.gas.fill_fraction (one of them)")
        if (self.gas == "custom") != (self.gas_constant is not None):
            raise CaseError(self._path("gas_constant"), self.gas_constant,
                            "a value with gas = 'custom' only (helium and hydrogen have theirs)")

    def ceiling(self, hull_volume):
        """The pressure ceiling [m] of this gas in a hull of ``hull_volume`` (computed once)."""
        cache = self.__dict__.setdefault("_ceilings", {})
        if hull_volume not in cache:
            from .gas import pressure_ceiling

            cache[hull_volume] = pressure_ceiling(self, hull_volume)
        return cache[hull_volume]


@dataclass(frozen=True)
class Body(_Validated):
    """The rigid body on the tether (balloon, kite, towed body).

    Positions are from the mass centre in body axes (x forward, z down). The mass includes any
    enclosed gas. With a ``gas`` section (:class:`Gas`) the mass properties follow the altitude
    instead (:meth:`mass_properties`): ``mass`` and ``inertia`` are the structure's and the
    positions are from a datum fixed in the hull. Buoyancy is given either as a force or as a
    displaced volume (then ``rho(altitude) * volume * g``), or neither (no buoyancy, e.g. a
    kite). Without ``aerodynamics`` and ``derivatives`` the body feels no aerodynamic force or
    moment. Derivatives and static curves may follow the operating point
    (``derivative_table``, ``derivative_function``, ``aerodynamics_function``).
    """

    _section: ClassVar[str] = "body"

    mass: float = quantity("kg", "total mass including enclosed gases (with body.gas: the "
                           "structure's, without the gas and the ballonet air)", minimum=0,
                           exclusive=True, maximum=MAX_MASS)
    inertia: Inertia = section("moments of inertia about the mass centre, body axes")
    attachment: Point = section("cable attachment (confluence) point, from the mass centre")
    center_of_buoyancy: Point = section("centre of buoyancy, from the mass centre",
                                        default_factory=Point)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      maximum=MAX_BUOYANCY, optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, exclusive=True, maximum=MAX_VOLUME, optional=True)
    reference_length: float | None = quantity(
        "m", "reference length b of the coefficients (hull length)", None, minimum=0,
        exclusive=True, maximum=MAX_BODY_SIZE, optional=True)
    reference_area: float | None = quantity(
        "m^2", "reference area S of the coefficients (e.g. volume^(2/3))", None, minimum=0,
        exclusive=True, maximum=MAX_BODY_SIZE**2, optional=True)
    aerodynamics: StaticAerodynamics | None = section("static coefficient curves", None,
                                                      optional=True)
    derivatives: Derivatives | None = section("stability derivatives", None, optional=True)
    derivative_table: DerivativeTable | None = section(
        "stability derivatives over the operating point (wind speed, altitude)", None,
        optional=True)
    derivative_function: Any = field(default=None, metadata=dict(
        kind="function", doc="(wind_speed, altitude) -> {name: value}: derivatives at the "
        "operating point (Python only)"))
    aerodynamics_function: Any = field(default=None, metadata=dict(
        kind="function", doc="(wind_speed, altitude) -> StaticAerodynamics: the static curves "
        "at the operating point (Python only)"))
    gas: Gas | None = section("lifting gas and ballonet: mass properties that follow the "
                              "altitude (mass and inertia are then the structure's, positions "
                              "from a hull datum)", None, optional=True)

    def _check(self):
        if self.buoyancy is not None and self.volume is not None:
            raise CaseError("body.volume", self.volume,
                            "give either body.buoyancy or body.volume, not both")
        if self.gas is not None:
            self._check_gas()
        if self.derivative_function is not None and not callable(self.derivative_function):
            raise CaseError("body.derivative_function", self.derivative_function,
                            "a callable (wind_speed, altitude) -> {derivative name: value}")
        if self.aerodynamics_function is not None and not callable(
                self.aerodynamics_function):
            raise CaseError("body.aerodynamics_function", self.aerodynamics_function,
                            "a callable (wind_speed, altitude) -> tethercs.StaticAerodynamics")
        if self.has_aerodynamics:
            for name in ("reference_length", "reference_area"):
                if getattr(self, name) is None:
                    raise CaseError(self._path(name), None,
                                    "required when aerodynamics or derivatives are given")

    def _check_gas(self):
        if self.volume is None:
            raise CaseError("body.volume", None, "required with body.gas: the hull volume")
        from .gas import gas_state

        ceiling = self.gas.ceiling(self.volume)
        if ceiling == -math.inf:
            state = gas_state(self.gas, self.volume, -5000.0, ceiling, clamp=True)
            raise CaseError("body.gas.mass", state.gas_mass,
                            f"a gas mass that fits the hull of {self.volume:g} m^3 (it would "
                            "overfill it at every altitude of the standard atmosphere)")

    @property
    def has_aerodynamics(self):
        return (self.aerodynamics is not None or self.derivatives is not None
                or self.derivative_table is not None or self.derivative_function is not None
                or self.aerodynamics_function is not None)

    def aerodynamics_at(self, wind_speed, altitude):
        """The static curves at the operating point (wind at the body, altitude): the
        ``aerodynamics_function``'s, or the fixed ``aerodynamics``.

        Raises
        ------
        CaseError
            When the function does not return a StaticAerodynamics.
        """
        if self.aerodynamics_function is None:
            return self.aerodynamics
        aero = self.aerodynamics_function(float(wind_speed), float(altitude))
        if not isinstance(aero, StaticAerodynamics):
            raise CaseError("body.aerodynamics_function", type(aero).__name__,
                            "a function returning a tethercs.StaticAerodynamics at "
                            f"wind {wind_speed:g} m/s, altitude {altitude:g} m")
        return aero

    @property
    def follows_operating_point(self):
        """Whether the derivatives depend on the operating point (a table or a function)."""
        return self.derivative_table is not None or self.derivative_function is not None

    def derivatives_at(self, wind_speed, altitude):
        """The stability derivatives at the operating point (wind at the body, altitude).

        ``body.derivatives`` (or zeros) with the tabulated values, then the function's values,
        put in their place.

        Returns
        -------
        Derivatives or None
            None for a body with neither derivatives nor a table or function.

        Raises
        ------
        CaseError
            Outside the table, or a function's value that is not a valid derivative.
        """
        if not self.follows_operating_point:
            return self.derivatives
        values = {}
        if self.derivative_table is not None:
            values.update(self.derivative_table.at(wind_speed, altitude))
        if self.derivative_function is not None:
            given = self.derivative_function(float(wind_speed), float(altitude))
            if not isinstance(given, dict):
                raise CaseError("body.derivative_function", type(given).__name__,
                                "a function returning a dict of derivative names and values")
            names = set(LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES)
            for name in given:
                if name not in names:
                    raise CaseError("body.derivative_function", name, "derivative names, "
                                    "e.g. C_mq" + did_you_mean(name, names))
            values.update(given)
        base = self.derivatives or Derivatives()
        try:
            return dataclasses.replace(base, **values)
        except CaseError as exc:
            raise CaseError(f"{exc.field} at wind {wind_speed:g} m/s, altitude {altitude:g} m",
                            exc.value, exc.allowed) from None

    def mass_properties(self, altitude=None, *, clamp=False):
        """Mass, mass centre, inertia and the positions from the mass centre at ``altitude``.

        Parameters
        ----------
        altitude : float, optional
            Altitude above sea level [m]; needed with a ``gas`` section (a body without gas
            has the same properties everywhere).
        clamp : bool
            Above the pressure ceiling, the empty ballonet instead of an error (for solvers).

        Returns
        -------
        tethercs.gas.MassProperties

        Raises
        ------
        EquilibriumError
            Above the pressure ceiling of a gas body.
        """
        from .gas import fixed_mass_properties, mass_properties

        if self.gas is None:
            return fixed_mass_properties(self)
        if altitude is None:
            raise CaseError("altitude", None, "an altitude for a body with body.gas")
        return mass_properties(self, float(altitude), clamp=clamp)

    def buoyancy_force(self, density, gravity):
        """Buoyancy [N] in a fluid of ``density`` [kg/m^3]."""
        if self.volume is not None:
            return density * self.volume * gravity
        return self.buoyancy or 0.0


@dataclass(frozen=True)
class Environment(_Validated):
    """The fluid and the wind (or towing speed).

    ``fluid = "isa"``: ICAO standard atmosphere, density at the local altitude (troposphere and
    lower stratosphere, to 20 km). ``fluid = "constant"``: uniform ``density``, which may be 0 for
    analytical checks (air 1.225, fresh water 998.2, sea water 1025 kg/m^3).

    The wind blows along the ground, its speed a function of the height above the ground
    (:class:`tethercs.atmosphere.WindProfile`): ``wind_profile = "uniform"`` (``wind_speed``
    everywhere), ``"power"`` (``wind_speed (z/reference_height)^power_exponent``),
    ``"logarithmic"`` (``wind_speed ln(z/z0)/ln(reference_height/z0)``, z0 the
    ``roughness_length``) or ``"table"`` (``wind_heights`` and ``wind_speeds`` joined by a
    monotone cubic, scaled so that the speed at ``reference_height`` is ``wind_speed``; with
    ``wind_speed`` 0 or absent, the table as given). The anchor stands ``anchor_height`` above
    the ground (a winch on a mast or a truck), the ground ``ground_altitude`` above sea level.
    """

    _section: ClassVar[str] = "environment"

    wind_speed: float = quantity("m/s", "wind (or tow) speed U: everywhere for a uniform wind, "
                                 "at reference_height for a profile", 0.0, minimum=0,
                                 maximum=200)
    fluid: str = choice(("isa", "constant"), "density model", "isa")
    density: float | None = quantity("kg/m^3", "fluid density when fluid = 'constant'", None,
                                     minimum=0, maximum=2000, optional=True)
    ground_altitude: float = quantity("m", "altitude of the ground above sea level", 0.0,
                                      minimum=-500, maximum=20000)
    gravity: float = quantity("m/s^2", "gravitational acceleration", 9.80665, minimum=0,
                              exclusive=True, maximum=100)
    wind_profile: str = choice(("uniform", "power", "logarithmic", "table"),
                               "wind speed against height above the ground", "uniform")
    reference_height: float = quantity("m", "height above the ground at which the wind speed "
                                       "is wind_speed (profiles)", 10.0, minimum=0,
                                       exclusive=True, maximum=20000)
    power_exponent: float = quantity("", "exponent alpha of the power-law profile", 1 / 7,
                                     minimum=0, exclusive=True, maximum=1)
    roughness_length: float = quantity("m", "surface roughness length z0 of the logarithmic "
                                       "profile", 0.03, minimum=0, exclusive=True, maximum=100)
    wind_heights: tuple | None = field(default=None, metadata=dict(
        kind="quantities", unit="m", optional=True,
        doc="heights above the ground of the wind table, increasing (wind_profile = 'table')"))
    wind_speeds: tuple | None = field(default=None, metadata=dict(
        kind="quantities", unit="m/s", optional=True,
        doc="wind speeds of the table at wind_heights, >= 0 (wind_profile = 'table')"))
    anchor_height: float = quantity("m", "height of the anchor (winch) above the ground", 0.0,
                                    minimum=0, maximum=10000)

    def _check(self):
        if self.fluid == "constant" and self.density is None:
            raise CaseError("environment.density", None, "required when fluid = 'constant'")
        if self.fluid == "isa" and self.density is not None:
            raise CaseError("environment.density", self.density,
                            "only with fluid = 'constant' (the ISA gives the density)")
        if self.wind_profile == "table":
            self._check_table()
        else:
            for name in ("wind_heights", "wind_speeds"):
                if getattr(self, name) is not None:
                    raise CaseError(self._path(name), getattr(self, name),
                                    "only with wind_profile = 'table'")
        if (self.wind_profile == "logarithmic"
                and not self.reference_height > self.roughness_length):
            raise CaseError("environment.reference_height", self.reference_height,
                            f"a height above the roughness length {self.roughness_length:g} m "
                            "(the logarithmic profile is zero below it)")

    def _parsed_list(self, name, values):
        """The list's strings with units (``"20 ft"``, as in case files) converted to SI."""
        from .units import parse_quantity

        unit = self.__dataclass_fields__[name].metadata["unit"]
        return [parse_quantity(v, unit, field=f"{self._path(name)}[{k}]")
                if isinstance(v, str) else v for k, v in enumerate(values)]

    def _check_table(self):
        columns = {}
        for name, minimum in (("wind_heights", 0.0), ("wind_speeds", 0.0)):
            values = getattr(self, name)
            path = self._path(name)
            if values is None:
                raise CaseError(path, None, "required when wind_profile = 'table'")
            if isinstance(values, (str, bytes)) or not np.iterable(values):
                raise CaseError(path, values, "a list of at least 2 numbers")
            values = self._parsed_list(name, values)
            if any(isinstance(v, bool) or not isinstance(v, (int, float, np.floating,
                                                             np.integer)) for v in values):
                raise CaseError(path, values, "a list of numbers")
            array = np.asarray(values, dtype=float)
            if array.ndim != 1 or array.size < 2:
                raise CaseError(path, values, "a list of at least 2 numbers")
            bad = ~np.isfinite(array) | (array < minimum)
            if bad.any():
                raise CaseError(f"{path}[{int(np.argmax(bad))}]", float(array[bad][0]),
                                f"a finite number >= {minimum:g}")
            columns[name] = array
            object.__setattr__(self, name, tuple(array.tolist()))
        heights, speeds = columns["wind_heights"], columns["wind_speeds"]
        if heights.size != speeds.size:
            raise CaseError("environment.wind_speeds", self.wind_speeds,
                            f"{heights.size} speeds, one for each of wind_heights")
        steps = np.diff(heights)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0)) + 1
            raise CaseError(f"environment.wind_heights[{k}]", float(heights[k]),
                            f"a height above the previous one ({heights[k - 1]:g} m): the "
                            "heights must increase")
        if not heights[0] <= self.reference_height <= heights[-1]:
            raise CaseError("environment.reference_height", self.reference_height,
                            f"a height within the wind table, {heights[0]:g} to "
                            f"{heights[-1]:g} m")
        if self.wind_speed == 0.0:
            object.__setattr__(self, "wind_speed", float(self.wind.table_speed(
                self.reference_height)))
            self.__dict__.pop("_wind", None)

    @property
    def wind(self):
        """The wind profile, a :class:`tethercs.atmosphere.WindProfile` (built once)."""
        profile = self.__dict__.get("_wind")
        if profile is None:
            from .atmosphere import WindProfile

            profile = WindProfile(self.wind_profile, self.wind_speed, self.reference_height,
                                  self.power_exponent, self.roughness_length,
                                  self.wind_heights, self.wind_speeds)
            object.__setattr__(self, "_wind", profile)
        return profile

    def altitude_of(self, height):
        """Altitude above sea level [m] of points ``height`` above the anchor [m]."""
        return self.ground_altitude + self.anchor_height + np.asarray(height, dtype=float)

    def density_at(self, altitude):
        """Fluid density [kg/m^3] at ``altitude`` above sea level [m] (scalar or array)."""
        if self.fluid == "constant":
            return np.zeros_like(np.asarray(altitude, dtype=float)) + self.density
        from .atmosphere import isa_density

        return isa_density(altitude)

    def density_gradient_at(self, altitude):
        """d rho/dz [kg/m^4] at ``altitude`` above sea level [m] (0 for a constant fluid)."""
        if self.fluid == "constant":
            return np.zeros_like(np.asarray(altitude, dtype=float))
        from .atmosphere import isa_density_gradient

        return isa_density_gradient(altitude)

    def wind_at(self, height):
        """Wind speed [m/s] at ``height`` above the anchor [m] (array)."""
        return self.wind(self.anchor_height + np.asarray(height, dtype=float))

    def wind_shear_at(self, height):
        """dU/dz [1/s] at ``height`` above the anchor [m] (array)."""
        return self.wind.shear(self.anchor_height + np.asarray(height, dtype=float))


@dataclass(frozen=True)
class Analysis(_Validated):
    """Accuracy and model options of the linear analysis.

    ``tolerance`` is the relative accuracy asked of the characteristic roots; the cable
    discretisation is chosen to meet it. ``segments`` fixes the number of cable segments instead
    (the paper's method), with ``order = 2`` the paper's piecewise-constant segments.
    """

    _section: ClassVar[str] = "analysis"

    tolerance: float = quantity("", "relative accuracy of the roots", 1e-8, minimum=1e-13,
                                maximum=1e-2)
    segments: int | None = field(default=None, metadata=dict(
        kind="integer", doc="fixed number of cable segments (default: chosen from tolerance)",
        minimum=1, maximum=100000, optional=True))
    order: int = field(default=4, metadata=dict(
        kind="integer", doc="order of the integration along the cable: 2 (the paper's "
        "piecewise-constant segments) or 4 (Magnus)", options=(2, 4)))
    in_plane: str = choice(("delaurier", "coupled"), "in-plane cable model: the paper's "
                           "first-order theory, or the curvature-coupled model (normal and "
                           "tangential motion with the tension perturbation)", "coupled")
    stratification: str = choice(
        ("consistent", "homogeneous"),
        "altitude dependence of the loads in the linearisation: 'consistent' perturbs the "
        "density- and wind-dependent loads with the altitude change of each moving element; "
        "'homogeneous' drops those terms (the paper's homogeneous stream, its assumption 2)",
        "consistent")


@dataclass(frozen=True)
class TetheredSystem:
    """A body on a tether in a uniform stream: the object every analysis starts from.

    Parameters
    ----------
    cable, body, environment, analysis
        The parts; ``environment`` defaults to calm ISA air, ``analysis`` to the default
        accuracy options.
    name, description : str
        Labels for reports.
    display_units : str
        ``"SI"`` or ``"US"``: the units in which reports also show results (the case file's own).

    Examples
    --------
    >>> import tethercs as tc
    >>> case = tc.load_case("delaurier1972")
    >>> windy = case.replace("environment.wind_speed", 10.0)
    """

    cable: Cable
    body: Body
    environment: Environment = field(default_factory=Environment)
    analysis: Analysis = field(default_factory=Analysis)
    name: str = ""
    description: str = ""
    display_units: str = "SI"
    lower_end: Any = field(default=None, metadata=dict(
        kind="lower_end", doc="the cable's lower end ([lower_end]): None or kind = 'anchor' "
        "for the anchor, kind = 'free' with a body for a system in free flight "
        "(tethercs.LowerEnd)"))

    def __post_init__(self):
        for attr, cls in (("cable", Cable), ("body", Body), ("environment", Environment),
                          ("analysis", Analysis)):
            if not isinstance(getattr(self, attr), cls):
                raise CaseError(attr, type(getattr(self, attr)).__name__,
                                f"a tethercs.{cls.__name__}")
        if self.body.gas is not None and self.environment.fluid != "isa":
            raise CaseError("environment.fluid", self.environment.fluid,
                            "'isa' with body.gas (the gas law needs the ambient pressure and "
                            "temperature)")
        if self.display_units not in ("SI", "US"):
            raise CaseError("display_units", self.display_units, "'SI' or 'US'")
        for attr in ("name", "description"):
            if not isinstance(getattr(self, attr), str):
                raise CaseError(attr, getattr(self, attr), "a string")
        self._check_lower_end()

    def _check_lower_end(self):
        """A free system: no wind (the force balance finds the stream), nothing not built."""
        end = self.lower_end
        if end is None:
            return
        if getattr(end, "_section", None) != "lower_end":
            raise CaseError("lower_end", type(end).__name__, "a tethercs.LowerEnd")
        if not end.is_free:
            return
        env = self.environment
        if env.wind_speed != 0.0 or env.wind_profile != "uniform":
            raise CaseError("environment.wind_speed", env.wind_speed,
                            "none with lower_end.kind = 'free': nothing holds a free system, "
                            "so the stream relative to it is not given but found by the force "
                            "balance (the terminal speed); remove the wind (a steady wind "
                            "carries the whole system and changes no relative velocity)")
        if env.anchor_height != 0.0:
            raise CaseError("environment.anchor_height", env.anchor_height,
                            "none with lower_end.kind = 'free' (lower_end.altitude places the "
                            "system)")
        if self.cable.bodies:
            raise CaseError("cable.bodies", ", ".join(b.name for b in self.cable.bodies),
                            "none with lower_end.kind = 'free' yet (bodies along the cable of "
                            "a free system are not built)")
        if self.body.gas is not None:
            raise CaseError("body.gas", "a gas model", "none with lower_end.kind = 'free' yet "
                            "(give the buoyancy or the volume)")

    @property
    def is_free(self):
        """Whether the system flies free (``lower_end.kind = 'free'``): no anchor."""
        return self.lower_end is not None and self.lower_end.is_free

    def replace(self, path, value=dataclasses.MISSING):
        """A copy with one field (or several) changed.

        Parameters
        ----------
        path : str or dict
            Dotted path of the field, e.g. ``"environment.wind_speed"``, or a mapping of such
            paths to values.
        value : float, str or object
            The new value; a string with units (``"2000 ft"``) is converted to SI.

        Returns
        -------
        TetheredSystem
        """
        changes = path if isinstance(path, dict) else {path: value}
        tree = {}
        for key, val in changes.items():
            if val is dataclasses.MISSING:
                raise TypeError("replace() needs a value for " + repr(key))
            if not isinstance(key, str) or not key:
                raise CaseError("path", key, "a dotted field path such as 'cable.length'")
            _insert(tree, key.split("."), val, key)
        return _replace_tree(self, tree, "")

    def equilibrium(self):
        """The static equilibrium (computed once per system object).

        Returns
        -------
        Equilibrium

        Raises
        ------
        EquilibriumError
            Where no equilibrium exists, with the reason.
        """
        cached = self.__dict__.get("_equilibrium")
        if cached is None and self.is_free:
            from .free_statics import free_equilibrium

            cached = free_equilibrium(self)
            object.__setattr__(self, "_equilibrium", cached)
        if cached is None:
            from .equilibrium import solve_equilibrium

            cached = solve_equilibrium(self)
            object.__setattr__(self, "_equilibrium", cached)
        return cached


_MAX_PATH_PARTS = 8  # the deepest field is body.aerodynamics.drag.alpha_ref


def _insert(tree, parts, value, full):
    """Put ``value`` at ``parts`` of a nested dict of changes."""
    if len(parts) > _MAX_PATH_PARTS:
        raise CaseError(_shorten(full), value, f"a field path of at most {_MAX_PATH_PARTS} names")
    node = tree
    for depth, name in enumerate(parts[:-1]):
        child = node.setdefault(name, _Changes())
        if not isinstance(child, _Changes):
            raise CaseError(full, value, "not both "
                            f"{'.'.join(parts[:depth + 1])!r} and a field inside it")
        node = child
    if isinstance(node.get(parts[-1]), _Changes):
        raise CaseError(full, value, f"not both {full!r} and a field inside it")
    node[parts[-1]] = value


class _Changes(dict):
    """The changes inside one section, keyed by field name (a value may be a plain dict)."""


def _replace_tree(obj, tree, path):
    """``obj`` with the changes of ``tree`` made, each object rebuilt (and validated) once."""
    if isinstance(obj, tuple) and all(getattr(b, "along_cable", False) for b in obj):
        return _replace_named(obj, tree, path)
    fields = {f.name: f for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(obj) else {}
    updates = {}
    for name, change in tree.items():
        full = f"{path}.{name}" if path else name
        if name not in fields or not fields[name].init:
            raise CaseError(full, _display_value(change), _field_hint(obj, name, fields))
        if isinstance(change, _Changes):
            current = getattr(obj, name)
            if current is None:
                current = _empty_section(obj, fields[name], full)
            updates[name] = _replace_tree(current, change, full)
        else:
            updates[name] = change  # strings with units are parsed by the field's check
    try:
        return dataclasses.replace(obj, **updates)
    except CaseError as exc:
        section = obj.name if isinstance(obj, Curve) else getattr(obj, "_section", "")
        raise _relocated(exc, section, path) from None


def _replace_named(bodies, tree, path):
    """Bodies along the cable with changes keyed by the bodies' names (``cable.bodies.payload.
    position``): a set of field changes, or a whole new body."""
    names = [b.name for b in bodies]
    out = list(bodies)
    for name, change in tree.items():
        full = f"{path}.{name}"
        if name not in names:
            raise CaseError(full, _display_value(change), "the name of a body along the cable: "
                            + (", ".join(names) if names else "none (the cable has none)"))
        k = names.index(name)
        out[k] = _replace_tree(out[k], change, full) if isinstance(change, _Changes) else change
    return tuple(out)


def _empty_section(obj, f, full):
    """A section absent so far (``body.derivatives``), at its defaults, to set fields in."""
    cls = section_class(_hints(type(obj))[f.name])
    try:
        return cls()
    except (TypeError, CaseError):
        raise CaseError(full, None, f"a table: set the whole {full} (a tethercs."
                        f"{cls.__name__}) first") from None


def _field_hint(obj, name, fields):
    """What is allowed instead of an unknown field ``name``: the fields there, the nearest."""
    if not fields:
        return f"no fields inside a {type(obj).__name__} value"
    names = [n for n, f in fields.items() if f.init and n not in _INTERNAL_OF.get(type(obj), ())]
    return (f"a field of {type(obj).__name__}: no field {name!r}" + did_you_mean(name, names)
            + "; fields: " + ", ".join(names))


_INTERNAL_OF = {Curve: ("name",)}  # fields that are not case-file keys


def did_you_mean(word, candidates):
    """``" (did you mean 'x'?)"`` for the candidate nearest ``word``, or ``""``."""
    import difflib

    close = difflib.get_close_matches(str(word)[:100], list(candidates), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _display_value(change):
    return dict(change) if isinstance(change, _Changes) else change


def _shorten(text, limit=80):
    return text if len(text) <= limit else text[:limit] + "..."


def _relocated(exc, section, path):
    """The error with a field named in the model's generic section moved to ``path``."""
    field = relocate(exc.field, section, path)
    return exc if field == exc.field else CaseError(field, exc.value, exc.allowed)


def relocate(field, section, path):
    """Rewrite a field named in the model's generic section (``body.point.x``) to ``path``."""
    if section and path and (field == section or field.startswith(section + ".")):
        return path + field[len(section):]
    return field


def field_metadata(cls) -> dict[str, Any]:
    """Name -> metadata of the declared fields of a model class (used by case files and docs)."""
    return {f.name: dict(f.metadata, default=f.default,
                         required=(f.default is dataclasses.MISSING
                                   and f.default_factory is dataclasses.MISSING))
            for f in dataclasses.fields(cls)}
