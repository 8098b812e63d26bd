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
import math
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
    "LONGITUDINAL_DERIVATIVES",
    "LATERAL_DERIVATIVES",
    "Body",
    "Environment",
    "Analysis",
    "TetheredSystem",
    "PLANES",
]

PLANES = ("longitudinal", "lateral")


def quantity(unit, doc, default=dataclasses.MISSING, *, minimum=None, maximum=None,
             exclusive=False, optional=False):
    """A float field with its unit, description and allowed range in the metadata."""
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
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise CaseError(self._path(f.name), value, _allowed_range(meta))
        value = float(value)
        lo, hi = meta["minimum"], meta["maximum"]
        bad = (not math.isfinite(value)
               or (lo is not None and (value <= lo if meta["exclusive"] else value < lo))
               or (hi is not None and value > hi))
        if bad:
            raise CaseError(self._path(f.name), value, _allowed_range(meta))
        object.__setattr__(self, f.name, value)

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
                             minimum=0, exclusive=True)
    diameter: float = quantity("m", "diameter d", minimum=0, exclusive=True)
    mass_per_length: float = quantity("kg/m", "mass per unit length rho_c", minimum=0,
                                      exclusive=True)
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


@dataclass(frozen=True)
class Inertia(_Validated):
    """Moments and product of inertia about the mass centre in body axes [kg m^2].

    ``xz`` is the product of inertia with the sign convention of Etkin, so that the inertia
    tensor is ``[[xx, 0, -xz], [0, yy, 0], [-xz, 0, zz]]``.
    """

    _section: ClassVar[str] = "body.inertia"

    xx: float = quantity("kg*m^2", "roll moment of inertia Ixx", minimum=0, exclusive=True)
    yy: float = quantity("kg*m^2", "pitch moment of inertia Iyy", minimum=0, exclusive=True)
    zz: float = quantity("kg*m^2", "yaw moment of inertia Izz", minimum=0, exclusive=True)
    xz: float = quantity("kg*m^2", "product of inertia Ixz", 0.0)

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

    x: float = quantity("m", "forward of the mass centre", 0.0)
    z: float = quantity("m", "below the mass centre", 0.0)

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
        for attr in ("coefficients", "alpha", "values"):
            seq = tuple(float(v) for v in np.atleast_1d(getattr(self, attr)))
            if not all(math.isfinite(v) for v in seq):
                raise CaseError(f"{self.name}.{attr}", seq, "finite numbers")
            object.__setattr__(self, attr, seq)
        if not math.isfinite(float(self.alpha_ref)):
            raise CaseError(f"{self.name}.alpha_ref", self.alpha_ref, "a finite angle")
        object.__setattr__(self, "alpha_ref", float(self.alpha_ref))
        if self.coefficients and self.alpha:
            raise CaseError(self.name, "coefficients and table",
                            "either polynomial coefficients or an (alpha, values) table, not both")
        if self.alpha or self.values:
            if len(self.alpha) != len(self.values) or len(self.alpha) < 2:
                raise CaseError(f"{self.name}.values", self.values,
                                "as many values as alpha points, at least 2")
            if np.any(np.diff(self.alpha) <= 0):
                raise CaseError(f"{self.name}.alpha", self.alpha, "strictly increasing angles")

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


def _derivative_field(name):
    axis = {"x": "X force", "z": "Z force", "m": "pitching moment", "Y": "side force",
            "l": "rolling moment", "n": "yawing moment"}[name[2]]
    var = name[3:].lstrip("_")
    what = {"u": "u/U", "w": "w/U", "v": "v/U", "q": "q t*", "p": "p t*", "r": "r t*",
            "a1": "du/dt t*/U", "a2": "dv/dt t*/U", "a3": "dw/dt t*/U",
            "alpha1": "dp/dt t*^2", "alpha2": "dq/dt t*^2", "alpha3": "dr/dt t*^2"}[var]
    return quantity("", f"derivative of the {axis} coefficient with respect to {what}", 0.0)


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
    for name in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES:
        ns["__annotations__"][name] = float
        ns[name] = _derivative_field(name)
    cls = type("Derivatives", (_Validated,), ns)
    cls.__module__ = __name__
    return dataclass(frozen=True)(cls)


Derivatives = _make_derivatives()
Derivatives.__qualname__ = "Derivatives"


@dataclass(frozen=True)
class Body(_Validated):
    """The rigid body on the tether (balloon, kite, towed body).

    Positions are from the mass centre in body axes (x forward, z down). The mass includes any
    enclosed gas; buoyancy is given either as a force or as a displaced volume (then
    ``rho(altitude) * volume * g``), or neither (no buoyancy, e.g. a kite). Without
    ``aerodynamics`` and ``derivatives`` the body feels no aerodynamic force or moment.
    """

    _section: ClassVar[str] = "body"

    mass: float = quantity("kg", "total mass including enclosed gases", minimum=0, exclusive=True)
    inertia: Inertia = section("moments of inertia about the mass centre, body axes")
    attachment: Point = section("cable attachment (confluence) point, from the mass centre")
    center_of_buoyancy: Point = section("centre of buoyancy, from the mass centre",
                                        default_factory=Point)
    buoyancy: float | None = quantity("N", "buoyancy force (instead of volume)", None, minimum=0,
                                      optional=True)
    volume: float | None = quantity("m^3", "displaced volume (instead of buoyancy)", None,
                                    minimum=0, exclusive=True, optional=True)
    reference_length: float | None = quantity(
        "m", "reference length b of the coefficients (hull length)", None, minimum=0,
        exclusive=True, optional=True)
    reference_area: float | None = quantity(
        "m^2", "reference area S of the coefficients (e.g. volume^(2/3))", None, minimum=0,
        exclusive=True, optional=True)
    aerodynamics: StaticAerodynamics | None = section("static coefficient curves", None,
                                                      optional=True)
    derivatives: Derivatives | None = section("stability derivatives", None, optional=True)

    def _check(self):
        if self.buoyancy is not None and self.volume is not None:
            raise CaseError("body.volume", self.volume,
                            "give either body.buoyancy or body.volume, not both")
        if self.aerodynamics is not None or self.derivatives is not None:
            for name in ("reference_length", "reference_area"):
                if getattr(self, name) is None:
                    raise CaseError(self._path(name), None,
                                    "required when aerodynamics or derivatives are given")

    @property
    def has_aerodynamics(self):
        return self.aerodynamics is not None or self.derivatives is not None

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
    """

    _section: ClassVar[str] = "environment"

    wind_speed: float = quantity("m/s", "uniform wind (or tow) speed U", 0.0, minimum=0,
                                 maximum=200)
    fluid: str = choice(("isa", "constant"), "density model", "isa")
    density: float | None = quantity("kg/m^3", "fluid density when fluid = 'constant'", None,
                                     minimum=0, maximum=2000, optional=True)
    ground_altitude: float = quantity("m", "altitude of the anchor above sea level", 0.0,
                                      minimum=-500, maximum=20000)
    gravity: float = quantity("m/s^2", "gravitational acceleration", 9.80665, minimum=0,
                              exclusive=True, maximum=100)

    def _check(self):
        if self.fluid == "constant" and self.density is None:
            raise CaseError("environment.density", None, "required when fluid = 'constant'")
        if self.fluid == "isa" and self.density is not None:
            raise CaseError("environment.density", self.density,
                            "only with fluid = 'constant' (the ISA gives the density)")

    def density_at(self, altitude):
        """Fluid density [kg/m^3] at ``altitude`` above sea level [m] (scalar or array)."""
        if self.fluid == "constant":
            return np.zeros_like(np.asarray(altitude, dtype=float)) + self.density
        from .atmosphere import isa_density

        return isa_density(altitude)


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

    def _check(self):
        if self.segments is not None and (isinstance(self.segments, bool) or not isinstance(
                self.segments, (int, np.integer)) or not 1 <= self.segments <= 100000):
            raise CaseError("analysis.segments", self.segments, "an integer from 1 to 100000")
        if (isinstance(self.order, bool) or not isinstance(self.order, (int, np.integer))
                or self.order not in (2, 4)):
            raise CaseError("analysis.order", self.order, "2 or 4")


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

    def __post_init__(self):
        for attr, cls in (("cable", Cable), ("body", Body), ("environment", Environment),
                          ("analysis", Analysis)):
            if not isinstance(getattr(self, attr), cls):
                raise CaseError(attr, type(getattr(self, attr)).__name__,
                                f"a tethercs.{cls.__name__}")
        if self.display_units not in ("SI", "US"):
            raise CaseError("display_units", self.display_units, "'SI' or 'US'")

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
        out = self
        for key, val in changes.items():
            if val is dataclasses.MISSING:
                raise TypeError("replace() needs a value for " + repr(key))
            out = _replace_path(out, key.split("."), val, key)
        return out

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
        if cached is None:
            from .equilibrium import solve_equilibrium

            cached = solve_equilibrium(self)
            object.__setattr__(self, "_equilibrium", cached)
        return cached


def _replace_path(obj, parts, value, full):
    name = parts[0]
    if not dataclasses.is_dataclass(obj) or name not in {f.name for f in dataclasses.fields(obj)}:
        raise CaseError(full, value, f"a field of {type(obj).__name__}: no field {name!r}")
    if len(parts) > 1:
        value = _replace_path(getattr(obj, name), parts[1:], value, full)
    else:
        meta = next(f for f in dataclasses.fields(obj) if f.name == name).metadata
        if isinstance(value, str) and meta.get("kind") == "quantity":
            from .units import parse_quantity

            value = parse_quantity(value, meta["unit"], field=full)
    return dataclasses.replace(obj, **{name: value})


def field_metadata(cls) -> dict[str, Any]:
    """Name -> metadata of the declared fields of a model class (used by case files and docs)."""
    return {f.name: dict(f.metadata, default=f.default,
                         required=(f.default is dataclasses.MISSING
                                   and f.default_factory is dataclasses.MISSING))
            for f in dataclasses.fields(cls)}
