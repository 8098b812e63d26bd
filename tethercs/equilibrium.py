"""Static equilibrium of a tethered body: cable statics and body trim.

The cable lies in the vertical plane of the wind. In the cable frame (X horizontal downwind, Z up,
anchor at the origin, arc length s from the anchor to the attachment point A at s = L), with the
tangent elevation phi(s), dynamic pressure q = rho U^2/2 and weight per length in the fluid w,
the Hoerner loads give (q, w at the local height: the density model and the wind profile)

    dT/ds   = w sin(phi) - q d_t C_a0 cos(phi)|cos(phi)|
    dphi/ds = [w cos(phi) + q d K sin(phi)|sin(phi)|] / T
    dX/ds   = cos(phi),   dZ/ds = sin(phi).

The body pivots freely on the cable at A, so its trim pitch makes the moment about A vanish; its
net force then fixes the tension and the angle of the cable at the top, and the equations are
integrated from the top down to the anchor. Where the density or the wind depends on height (the
standard atmosphere, a wind profile), the top height is found by shooting until the cable ends at
the anchor.
"""

from __future__ import annotations

import bisect
import copy
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq

from .errors import CaseError, EquilibriumError
from .display import Table, rich_display
from .units import FOOT, POUND_FORCE, SLUG

__all__ = ["Equilibrium", "Profile", "solve_equilibrium", "solve_equilibria",
           "meets_fluid_at_buoyancy"]

_RTOL = 1e-11  # relative tolerance of the cable integration
# Shooting passes: (miss at the anchor / L above which, integration tolerance); below the last
# miss the passes use the full tolerance (see _pass_tolerance). The pass before the last must
# be accurate to well under the convergence test so that one pass at the full tolerance ends:
# the secant step from a miss m leaves ~C m^2 (C ~ 3e-8 per metre in a uniform wind on the
# 300 m case; a sheared wind's 1e-4 to 3e-4 is why it takes the Newton pass instead).
_PASS_TOLERANCES = ((1e-2, 1e-6), (1e-5, 1e-9))
# the miss / L below which the next pass in a sheared wind is the full-tolerance one carrying
# the derivatives in the top height (its Newton step leaves ~C m^2, which the curvature's
# estimate tells: where it is small the solution moves along the derivatives instead of
# integrating once more)
_NEWTON_MISS = 5e-2
_CURVATURE = 3e-4  # the largest measured half second derivative of a sheared wind's miss [1/m]
_SHOOTING_TOL = 1e-9  # |Z(0)| / L at which the top height has converged
_MAX_SHOOTING = 30
# a grounded pass with a miss below _GROUNDED_MISS * L and an elevation whose sine falls below
# _GROUNDED_SINE settles "no equilibrium" without the full-tolerance passes: the last 1 % of L
# changes the density at the body by under 0.1 % per 100 m of cable and turns the lowest
# elevation by ~0.05 (sine), a quarter of the margin
_GROUNDED_MISS, _GROUNDED_SINE = 1e-2, -0.2
_GUESS_STEPS = 4  # fixed-point steps of the first top height under a wind profile
# a step whose error was far below the tolerance may grow by this factor to end on a knot
_KNOT_STRETCH = 1.5
_END_STRETCH = 1.1  # any step may grow by this factor to end on a knot or the cable's end
_END_MEMORY = 4.0  # a step cut short (on a knot, the end) is remembered at most this much longer
_GROWTH_CAP = 9.9  # DOP853 grows a step at most tenfold: a proposal at the cap tells no size
# a step size remembered from a pass at another tolerance scales as tol^(1/8) (DOP853's
# order), times this: the measured sizes fell 0.8-1.05 times that law between 1e-6 and 1e-11
_MEMORY_SAFETY = 0.85
_KNOT_LANDING = 1e-2  # a step ends on a knot to this fraction of its length
_TOP = math.inf  # the key of the step size after the start-up in the remembered sizes
_KNOT_AT_END = 1e-6  # a knot nearer the cable's end than this fraction of a step is not landed
_MAX_EVALUATIONS = 200_000  # of the cable's slopes in one integration (a smooth one needs 1e3)
_PROFILE_POINTS = 257
_PITCH_GRID = 721  # trim search grid, 0.5 deg over a full turn
# a trim near the last one (the fluid changed by a settling centre of buoyancy or a shooting
# step of millimetres: the pitch by ~1e-6 rad) brackets its root within this [rad] first
_NEAR_PITCH = 1e-4
_SLACK = 1e-9  # tension / top tension regarded as zero
# the height of the centre of buoyancy above A (where the body meets the fluid) settles with
# the trim pitch to this relative change (each trim moves it ~1e-4 of the last change)
_RISE_TOL, _RISE_ITERATIONS = 1e-13, 20

ALONG_CABLE = {}  # "solve": the statics of a cable with bodies along it (junction_statics)
_LBF, _FT, _SLUG = POUND_FORCE, FOOT, SLUG
# quantity kind -> (SI unit, US unit, factor from SI to US)
_UNITS = {
    "force": ("N", "lbf", 1 / _LBF),
    "length": ("m", "ft", 1 / _FT),
    "angle": ("rad", "deg", 180 / math.pi),
    "density": ("kg/m^3", "slug/ft^3", _FT**3 / _SLUG),
    "speed": ("m/s", "ft/s", 1 / _FT),
    "pressure": ("Pa", "lbf/ft^2", _FT**2 / _LBF),
    "moment": ("N*m", "lbf*ft", 1 / (_LBF * _FT)),
    "count": ("", "", 1.0),
    "mass": ("kg", "slug", 1 / _SLUG),
    "fraction": ("", "", 1.0),
}
# Equilibrium attribute -> (kind, label) for reports
_REPORT = (
    ("tension_top", "force", "cable tension at the body"),
    ("angle_top", "angle", "cable elevation at the body"),
    ("tension_anchor", "force", "cable tension at the anchor"),
    ("angle_anchor", "angle", "cable elevation at the anchor"),
    ("height", "length", "height of the attachment above the anchor"),
    ("fluid_height", "length", "height of the body's density and wind above the anchor"),
    ("altitude", "length", "altitude of the attachment"),
    ("offset", "length", "downwind offset of the attachment"),
    ("trim_pitch", "angle", "trim pitch (nose up +)"),
    ("angle_of_attack", "angle", "angle of attack"),
    ("lift", "force", "aerodynamic lift"),
    ("drag", "force", "aerodynamic drag"),
    ("buoyancy", "force", "buoyancy"),
    ("weight", "force", "weight"),
    ("mass", "mass", "body mass"),
    ("ballonet_fill", "fraction", "ballonet volume / hull volume"),
    ("pressure_ceiling", "length", "pressure ceiling (altitude of the empty ballonet)"),
    ("pitching_moment", "moment", "aerodynamic moment about the mass centre"),
    ("density", "density", "fluid density at the body"),
    ("dynamic_pressure", "pressure", "dynamic pressure at the body"),
    ("wind_at_body", "speed", "wind speed at the body"),
    ("iterations", "count", "shooting iterations"),
)
_PROFILE_SAMPLES = 8  # arrays of points whose profile samples a Profile keeps

_PROFILE_KINDS = (("s", "length"), ("x", "length"), ("z", "length"), ("tension", "force"),
                  ("angle", "angle"))


@rich_display
@dataclass(frozen=True, eq=False)
class Profile:
    """The equilibrium shape and tension of the cable, from the anchor (s = 0) to the top (s = L).

    Attributes
    ----------
    s : ndarray
        Arc length from the anchor on a fine grid [m].
    x, z : ndarray
        Position in the cable frame: downwind and up from the anchor [m].
    tension : ndarray
        Cable tension [N].
    angle : ndarray
        Elevation of the cable tangent above the horizontal [rad].
    """

    s: np.ndarray
    x: np.ndarray
    z: np.ndarray
    tension: np.ndarray
    angle: np.ndarray
    _state: object = field(repr=False)
    _origin: tuple = field(repr=False)
    _density: object = field(repr=False)
    _ground_altitude: float = field(repr=False)  # altitude of the anchor above sea level
    _wind: object = field(default=None, repr=False)  # U of the height above the anchor

    @property
    def length(self):
        """Cable length L [m]."""
        return float(self.s[-1])

    def cable_state(self, s):
        """Tension, angle and position at arc lengths ``s``, from the solver's dense output.

        Parameters
        ----------
        s : array_like
            Arc lengths from the anchor, in [0, L] [m].

        Returns
        -------
        tension, angle, x, z : ndarray
            Arrays of the shape of ``s`` [N, rad, m, m], accurate to the solver tolerance.
        """
        s = np.asarray(s, dtype=float)
        state = self._sampled(s)[0]
        return tuple(a.copy() for a in state)

    def density_along(self, s):
        """Fluid density at the altitude of the cable point at arc length ``s`` [kg/m^3]."""
        s = np.asarray(s, dtype=float)
        sampled = self._sampled(s)
        if sampled[1] is None:
            sampled[1] = np.asarray(self._density(self._ground_altitude + sampled[0][3]))
        return sampled[1].copy() if sampled[1].ndim else sampled[1][()]

    def _sampled(self, s):
        """[(tension, angle, x, z), density or None] at ``s``, kept for the last few arrays.

        A linear model samples the profile at the same points several times (both planes'
        coefficients, the altitude stiffness, the fluid): the dense output and the density
        model are evaluated once per array of points. The values are those of one evaluation
        (callers get copies).
        """
        cache = self.__dict__.setdefault("_samples", {})
        key = (s.shape, s.tobytes())
        hit = cache.get(key)
        if hit is not None:
            return hit
        length = self.length
        slack = 1e-12 * length
        if np.any(~np.isfinite(s)) or np.any(s < -slack) or np.any(s > length + slack):
            raise CaseError("s", s, f"arc lengths from 0 to {length:g} m")
        y = self._state(np.clip(s, 0.0, length).ravel())
        tension, angle, x, z = (row.reshape(s.shape) for row in y)
        entry = [(tension, angle, x - self._origin[0], z - self._origin[1]), None]
        if len(cache) >= _PROFILE_SAMPLES:
            cache.pop(next(iter(cache)))
        cache[key] = entry
        return entry

    def wind_along(self, s):
        """Wind speed at the height of the cable point at arc length ``s`` [m/s]."""
        z = self.cable_state(s)[3]
        return np.zeros_like(z) if self._wind is None else self._wind(z)

    def _summary(self):
        return (f"{self.s.size} points over {self.length:.6g} m: tension "
                f"{self.tension[0]:.6g} -> {self.tension[-1]:.6g} N, elevation "
                f"{math.degrees(self.angle[0]):.4g} -> {math.degrees(self.angle[-1]):.4g} deg")

    def _table(self):
        return profile_table(self, "Cable profile (downwind x, up z from the anchor)")


def profile_table(profile, title):
    """Eleven samples of a cable's profile (its ``s, x, z, tension, angle``) as a Table."""
    picks = np.unique(np.linspace(0, profile.s.size - 1, 11).round().astype(int))
    rows = [(f"{profile.s[k]:.6g}", f"{profile.x[k]:.6g}", f"{profile.z[k]:.6g}",
             f"{profile.tension[k]:.6g}", f"{math.degrees(profile.angle[k]):.5g}")
            for k in picks]
    return Table(title, ("s [m]", "x [m]", "z [m]", "tension [N]", "elevation [deg]"), rows)


@rich_display
@dataclass(frozen=True, eq=False)
class Equilibrium:
    """The static equilibrium of a tethered system. SI units throughout.

    Attributes
    ----------
    system : TetheredSystem
        The system solved.
    tension_top, tension_anchor : float
        Cable tension at the attachment point A and at the anchor [N].
    angle_top, angle_anchor : float
        Elevation of the cable tangent above the horizontal at A and at the anchor [rad].
    height : float
        Height of A above the anchor [m].
    fluid_height : float
        Height above the anchor [m] where the body meets the fluid (``density``,
        ``wind_at_body``, and the altitude of a gas body's ballonet or of an aerodynamics
        function's operating point): its centre of buoyancy at the trim pitch, or A under the
        paper's homogeneous stream (:func:`meets_fluid_at_buoyancy`).
    altitude : float
        Altitude of A above sea level, ``ground_altitude + height`` [m].
    offset : float
        Horizontal downwind distance of A from the anchor (the blow-down) [m].
    trim_pitch : float
        Pitch attitude of the body, nose up positive [rad].
    angle_of_attack : float
        Angle of attack; equal to the trim pitch in the horizontal wind [rad].
    lift, drag : float
        Aerodynamic lift and drag at trim [N].
    buoyancy, weight : float
        Buoyancy and weight of the body [N].
    pitching_moment : float
        Aerodynamic pitching moment about the mass centre at trim, nose up positive [N m].
    density, dynamic_pressure : float
        Fluid density [kg/m^3] and dynamic pressure [Pa] at the body, at ``fluid_height``
        (its buoyancy and aerodynamics).
    iterations : int
        Number of cable integrations of the altitude shooting (1 for a constant density).
    profile : Profile
        The cable shape and tension from the anchor to the top.
    wind_at_body : float
        Wind speed at the body [m/s]: the profile's speed at ``fluid_height``.
    mass_properties : tethercs.gas.MassProperties
        The body's mass, mass centre, inertia and positions at this equilibrium (with a
        lifting gas: at its altitude, the ballonet air included).
    aerodynamics : StaticAerodynamics or None
        The static curves of this operating point (``body.aerodynamics``, or the
        ``body.aerodynamics_function``'s at the wind at the body and the altitude).
    """

    system: object = field(repr=False)
    tension_top: float
    tension_anchor: float
    angle_top: float
    angle_anchor: float
    height: float
    altitude: float
    offset: float
    trim_pitch: float
    angle_of_attack: float
    lift: float
    drag: float
    buoyancy: float
    weight: float
    pitching_moment: float
    density: float
    dynamic_pressure: float
    iterations: int
    profile: Profile = field(repr=False)
    wind_at_body: float = 0.0
    mass_properties: object = field(default=None, repr=False)
    aerodynamics: object = field(default=None, repr=False)
    bodies: tuple = ()  # BodyEquilibrium of each body along the cable, from the anchor up
    fluid_height: float = None

    @property
    def mass(self):
        """Mass of the body at this equilibrium [kg] (a gas body's with its ballonet air)."""
        props = self.mass_properties
        return self.system.body.mass if props is None else float(props.mass)

    @property
    def ballonet_fill(self):
        """Ballonet volume / hull volume at this equilibrium, or None without a gas model."""
        props = self.mass_properties
        return None if props is None else props.ballonet_fill

    @property
    def pressure_ceiling(self):
        """Altitude of the body's pressure ceiling [m] (inf above the standard atmosphere), or
        None without a gas model."""
        props = self.mass_properties
        return None if props is None else props.pressure_ceiling

    @property
    def cable_force(self):
        """Force of the cable on the body at A in the flight frame (x forward, z down) [N]."""
        return self.tension_top * np.array([math.cos(self.angle_top), 0.0,
                                            math.sin(self.angle_top)])

    def to_dict(self):
        """The results as plain numbers and lists (JSON-friendly), with a map of their SI units.

        Returns
        -------
        dict
            Every scalar attribute, ``profile`` (a dict of lists) and ``units`` (attribute or
            ``profile.<array>`` -> unit string).
        """
        out = {"name": self.system.name}
        units = {}
        for attr, kind, _ in _REPORT:
            value = getattr(self, attr)
            if value is None:  # the gas rows of a body without gas
                continue
            out[attr] = int(value) if kind == "count" else float(value)
            units[attr] = _UNITS[kind][0]
        out["profile"] = {}
        for attr, kind in _PROFILE_KINDS:
            out["profile"][attr] = getattr(self.profile, attr).tolist()
            units["profile." + attr] = _UNITS[kind][0]
        out["units"] = units
        if self.bodies:  # along the cable, from the anchor up (SI)
            out["bodies"] = [dataclasses.asdict(b) for b in self.bodies]
        return out

    def _title(self):
        return f"Static equilibrium{' of ' + self.system.name if self.system.name else ''}"

    def _summary(self):
        return (f"{self.system.name or 'case'}: tension {self.tension_top:.6g} N at the body, "
                f"{self.tension_anchor:.6g} N at the anchor, height {self.height:.6g} m, trim "
                f"pitch {math.degrees(self.trim_pitch):.4g} deg")

    def _table(self):
        us = self.system.display_units == "US"
        header = ("quantity", "SI", "US") if us else ("quantity", "value")
        return Table(self._title(), header, [r if us else r[:2] for r in self._rows()])

    def __str__(self):
        rows = self._rows()
        title = self._title()
        width = max(len(r[0]) for r in rows)
        vwidth = max(len(r[1]) for r in rows)
        lines = [title, "-" * len(title)]
        lines += [f"{a:<{width}}  {b:>{vwidth}}  {c}".rstrip() for a, b, c in rows]
        return "\n".join(lines)

    def _rows(self):
        """(label, value in SI, value in US units or "") for each reported quantity."""
        us = self.system.display_units == "US"
        rows = []
        for attr, kind, label in _REPORT:
            si_unit, us_unit, factor = _UNITS[kind]
            value = getattr(self, attr)
            if value is None:
                continue
            if kind == "count":
                rows.append((label, f"{value:d}", ""))
                continue
            if kind == "fraction":
                rows.append((label, f"{value:.6g}", ""))
                continue
            if kind == "angle":
                rows.append((label, f"{value * factor:.6g} deg", ""))
                continue
            rows.append((label, f"{value:.6g} {si_unit}",
                         f"{value * factor:.6g} {us_unit}" if us else ""))
        for b in self.bodies:
            rows += _body_rows(b, us)
        return rows

    def plot(self, ax=None, **kwargs):
        """Plot the cable profile coloured by tension; see :func:`tethercs.plot.plot_equilibrium`.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from .plot import plot_equilibrium

        return plot_equilibrium(self, ax=ax, **kwargs)


_BODY_ROWS = (("position", "length", "arc length from the anchor"),
              ("tension_below", "force", "tension below"), ("tension_above", "force",
                                                             "tension above"),
              ("angle_below", "angle", "elevation below"), ("angle_above", "angle",
                                                            "elevation above"),
              ("z", "length", "height above the anchor"), ("x", "length", "downwind offset"),
              ("pitch", "angle", "trim pitch"))


def _body_rows(b, us):
    """The report rows of one body along the cable (named by it)."""
    rows = []
    for attr, kind, label in _BODY_ROWS:
        si_unit, us_unit, factor = _UNITS[kind]
        value = getattr(b, attr)
        if kind == "angle":
            rows.append((f"{b.name}: {label}", f"{value * factor:.6g} deg", ""))
        else:
            rows.append((f"{b.name}: {label}", f"{value:.6g} {si_unit}",
                         f"{value * factor:.6g} {us_unit}" if us else ""))
    return rows


@dataclass(frozen=True)
class _BodyState:
    """Forces and attitude of the trimmed body at one density."""

    pitch: float
    lift: float
    drag: float
    moment: float
    buoyancy: float
    weight: float
    density: float
    dynamic_pressure: float
    speed: float = 0.0
    mass_properties: object = None
    aerodynamics: object = None
    rise: float = 0.0  # height of the centre of buoyancy above A, where the fluid is taken

    @property
    def net_lift(self):
        return self.lift + self.buoyancy - self.weight


def solve_equilibrium(sys, *, rtol=_RTOL, height_guess=None):
    """The static equilibrium of a tethered system.

    Parameters
    ----------
    sys : TetheredSystem
        The cable, body and environment.
    rtol : float, optional
        Relative tolerance of the cable integration (DOP853).
    height_guess : float, optional
        A first guess of the height of the attachment above the anchor [m], e.g. a
        neighbouring point's in a sweep: the altitude shooting starts from it. It changes the
        work, not the result (to the shooting tolerance); ignored with a constant density.

    Returns
    -------
    Equilibrium

    Raises
    ------
    EquilibriumError
        If no equilibrium exists: the net lift is not positive, the tension falls to zero along
        the cable, the cable reaches the ground, the trim moment has no stable solution, or the
        body lies outside the atmosphere. The message says which.

    Examples
    --------
    >>> import tethercs as tc
    >>> eq = tc.solve_equilibrium(tc.load_case("delaurier1972"))
    >>> round(eq.tension_top / 4.4482216152605)  # lbf
    1371
    """
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0 < rtol <= 1e-3:
        raise CaseError("rtol", rtol, "a relative tolerance > 0 and <= 1e-3")
    if sys.cable.bodies:  # tethercs.junction_statics registers the solver (it imports this)
        return ALONG_CABLE["solve"](sys, rtol)
    env = sys.environment
    trim = _Trim(sys)
    if env.fluid == "constant" and env.wind.is_uniform:
        density = float(env.density)
        body = _body_state(env, trim, 0.0)
        run = _integrate_cable(sys, body, 0.0, lambda z: density, rtol, dense=True)
        return _result(sys, body, run, 1)
    return _shoot(sys, trim, rtol, height_guess)


def meets_fluid_at_buoyancy(system):
    """Whether the body meets the fluid (density, wind) at its centre of buoyancy.

    So it does with the consistent stratification (``analysis.stratification``), where
    the statics, the linear model and the nonlinear model take the fluid there: a hull's
    buoyancy is the integral of rho g over its volume, rho(centroid) V g in a linear
    gradient. The paper's homogeneous stream takes it at the attachment point A, as the
    completion of the paper's case does (B = rho(z_top) V g, MODEL.md section 8).
    """
    return system.analysis.stratification == "consistent"


def _body_state(env, trim, height, settle=True, near=False, rise=None):
    """The trimmed body with its attachment A at ``height`` above the anchor.

    Where the body meets the fluid at its centre of buoyancy (:func:`meets_fluid_at_buoyancy`)
    the density, the wind and the altitude of its operating point (a gas body's ballonet, a
    body's aerodynamics function) are taken at the centre's height, which follows the trim
    pitch: from the last trim's pitch a few trims settle it (the pitch hardly moves with the
    fluid), or with ``settle`` False one trim takes the fluid at the last pitch's centre
    (what an aiming pass needs: the centre is off by micrometres). A uniform fluid has no
    height: one trim at ``height`` (a constant fluid's altitude is a convention). A wind
    table is held at its end values while the shooting aims; the result is checked to lie
    inside it. The settling trims, and every trim with ``near`` (a height close to the last
    trim's), search the pitch near the last one (:meth:`_Trim.__call__`). The settling starts
    from ``rise`` where given (a prediction, which saves a trim), else from the last trim's.
    """
    if not trim.at_buoyancy or env.fluid == "constant" and env.wind.is_uniform:
        return _trimmed(env, trim, height, 0.0, near)
    rise = trim.rise(trim.pitch) if rise is None else rise
    for i in range(_RISE_ITERATIONS):
        body = _trimmed(env, trim, height, rise, near or i > 0)
        new = trim.rise(body.pitch)
        if not settle or abs(new - rise) <= _RISE_TOL * (1.0 + abs(new)):
            return body
        rise = new
    raise EquilibriumError(
        f"no equilibrium: the height of the centre of buoyancy did not settle with the trim "
        f"pitch in {_RISE_ITERATIONS} trims (last change {abs(new - rise):.3g} m)")


def _trimmed(env, trim, height, rise, near=False):
    """The body trimmed with the fluid at ``rise`` above A, A at ``height`` (plain floats);
    with ``near``, the pitch searched near the last trim's first."""
    at = height + rise
    altitude = env.ground_altitude + env.anchor_height + at
    body = trim(_density(env, at), env.wind.scalar(env.anchor_height + at), altitude,
                near=trim.pitch if near else None)
    return dataclasses.replace(body, rise=rise)


def _check_wind_covers(env, lo, hi):
    """A wind table must cover the heights of the cable (a case error naming the table)."""
    wind = env.wind
    low, high = env.anchor_height + min(lo, hi), env.anchor_height + max(lo, hi)
    if wind.kind == "table" and not wind.covers(low, high):
        raise CaseError("environment.wind_heights", list(env.wind_heights),
                        f"a table covering the cable's heights above the ground, {low:.6g} to "
                        f"{high:.6g} m")


def _shoot(sys, trim, rtol, height_guess=None):
    """Find the top height for which the cable, integrated down, ends at the anchor.

    The first passes use loose tolerances without dense output (they only aim the top height);
    once the miss at the anchor is small, a pass at the full tolerance finishes the iteration.
    In a sheared wind that pass also integrates the derivatives of the cable in the top
    height: where Newton's step on the miss leaves a residual far below the convergence test
    (its curvature estimated from the pass before), the cable moves along the derivatives
    by that step, a first-order change whose error is that residual's size, instead of
    being integrated once more.
    A pass that puts the cable on the ground goes on through it (its miss still aims the
    next pass); only the converged cable's grounding is the error.
    """
    env, length = sys.environment, sys.cable.length
    # the miss is smooth in the top height only to about the integration error
    converged = max(_SHOOTING_TOL, 100 * rtol) * length
    top, slope = (float(height_guess), None) if _usable_guess(height_guess, length) else \
        _first_top(sys, trim)
    history, fit, tol = [], None, 1.0
    unknown_slope = not env.wind.is_uniform and slope is None
    # in a sheared wind the miss curves with the top height (the drag grows with it; a
    # table's knots move along the cable), so that the secant needs an aiming pass more:
    # once the miss is small the final pass also integrates the cable's derivative in the
    # top height, and its Newton step moves the solution (in a uniform wind the miss is
    # nearly linear and the cheap 4-state aiming pass costs about what it would save)
    newton, after_knots = not env.wind.is_uniform, None
    for iteration in range(1, _MAX_SHOOTING + 1):
        tol = rtol if newton and history and abs(history[-1][1]) < _NEWTON_MISS * length \
            else _pass_tolerance(history, length, rtol, unknown_slope, tol)
        final = tol <= rtol
        body = _body_state(env, trim, top, settle=final)
        fit = _covering_fit(env, fit, top - length, top, 0.05 * length)
        direction, rise_rate = _top_slopes(env, trim, top, length, body) if newton and final \
            else (None, None)
        run = _integrate_cable(sys, body, top, fit._call, tol, dense=final,
                               through_ground=True, direction=direction,
                               density_slope=fit.with_slope, after_knots=after_knots)
        after_knots = run.after_knots
        miss = run.y[3, -1]  # Z at the anchor end
        if run.grounded is not None and _surely_grounded(miss, length, run.lowest):
            raise run.grounded
        if final and abs(miss) < converged:
            if run.grounded is not None:
                raise run.grounded
            return _result(sys, body, run.moved(0.0), iteration)
        history.append((top, miss))
        if direction is not None and run.grounded is None:
            step, residual = _newton_step(history, run.y[7, -1], converged)
            if step is not None and residual < 0.1 * converged:  # far below the test
                moved = top + step
                if _clamped_top(moved, length) == moved:
                    body = _body_state(env, trim, moved, near=True,
                                       rise=body.rise + step * rise_rate)
                    return _result(sys, body, run.moved(step, _top_state(body)), iteration)
            if step is not None:
                top = _clamped_top(_inside_bracket(top + step, history), length)
                continue
        top = _clamped_top(_next_top(history, slope), length)
    if run.grounded is not None:
        raise run.grounded
    raise EquilibriumError(
        f"no equilibrium found: the top height did not converge in {_MAX_SHOOTING} shooting "
        f"iterations (last miss at the anchor {history[-1][1]:.3g} m)")


def _top_direction(env, trim, top, length, body):
    """d(T, phi, X, Z)/d(top height) at the top, ``body`` trimmed there (see
    :func:`_top_slopes`)."""
    return _top_slopes(env, trim, top, length, body)[0]


def _top_slopes(env, trim, top, length, body):
    """d(T, phi, X, Z)/d(top height) at the top, ``body`` trimmed there, and the rate of
    the body's rise (the height of its centre of buoyancy above A) with the top height; or
    (None, None) where the trim above fails.

    The body's force follows the density and the wind at its height (a forward difference
    of the trim over 3e-8 L, each settling its centre of buoyancy: the centre's height
    moves with the pitch, and holding it fixed left 1e-4 of the miss's slope), Z the height
    itself. The step balances truncation (2e-7 of the slope at 1e-6 L) and the trims'
    rounding (6e-7 at 1e-9 L): a few 1e-9, measured against differences of whole
    integrations. The rise's rate starts the settling of a body trimmed nearby."""
    delta = 3e-8 * length
    try:
        hi = _body_state(env, trim, top + delta, near=True)
    except EquilibriumError:
        return None, None
    (t_hi, a_hi), (t_0, a_0) = (_top_state(b) for b in (hi, body))
    return ((t_hi - t_0) / delta, (a_hi - a_0) / delta, 0.0, 1.0), (hi.rise - body.rise) / delta


def _newton_step(history, slope, converged):
    """Newton's step on the miss from the last pass, whose ``slope`` (d miss / d top) is
    exact, and the residual it leaves.

    With an earlier pass, the miss's curvature follows from its value there, so that the step
    also takes the quadratic term; the residual returned is the plain Newton step's, the
    curvature times the step squared, which the quadratic term mostly removes (without an
    earlier pass, a sheared wind's largest measured curvature, :data:`_CURVATURE`). Returns
    (None, None) when the slope is unusable.
    """
    top, miss = history[-1]
    if not 0.5 < slope < 20.0:
        return None, None
    step = -miss / slope
    if len(history) < 2 or history[-2][0] == top:
        return step, _CURVATURE * step * step
    top0, miss0 = history[-2]
    gap = top0 - top
    curvature = (miss0 - miss - slope * gap) / gap**2  # half the second derivative
    residual = abs(curvature) * step * step
    if abs(curvature * step) < 0.5 * slope:
        step = -miss / (slope + curvature * step)
    return step, residual


def _first_top(sys, trim):
    """The first guess of the top height, and under a wind profile the slope of the miss at
    the anchor against the top height (else None).

    The guess is the cable under a uniform load, its weight and the normal drag at the top's
    elevation (see :func:`_hanging_height`). The body is trimmed once, at the anchor's density
    and the reference wind speed; under a wind profile its forces are then scaled to the
    dynamic pressure and the density at the guessed height for a few fixed-point steps (no
    further trim). The same model's height against the top height gives the slope, within a
    few per cent of its shear part (the slope is near 1 in a uniform wind), so that the
    second pass is a Newton step rather than a fixed-point one.
    """
    env = sys.environment
    density = _density(env, 0.0)
    body = trim(density, env.wind.speed, float(env.altitude_of(0.0)))
    q = body.dynamic_pressure
    top = _hanging_height(sys, body.drag, body.net_lift, density, q)
    if env.wind.is_uniform or q <= 0.0:
        return top, None

    def model(height):
        density, wind = _density(env, height), env.wind.scalar
        mid = 0.5 * _density(env, 0.5 * height) * wind(env.anchor_height + 0.5 * height)**2
        ratio = 0.5 * density * wind(env.anchor_height + height)**2 / q
        lift = body.lift * ratio + body.buoyancy * density / body.density - body.weight
        return _hanging_height(sys, body.drag * ratio, lift, density, mid)

    try:
        for _ in range(_GUESS_STEPS):
            top = model(top)
        step = 1e-3 * sys.cable.length
        slope = 1.0 - (model(top + step) - model(top - step)) / (2 * step)
    except EquilibriumError:
        return top, None
    return top, slope


def _hanging_height(sys, horizontal, vertical, density, q):
    """Height above the anchor, within [1e-6 L, L], of the top of a cable pulled at the top by
    the force (horizontal, vertical) under a uniform load per length: its weight in the fluid
    and the normal drag q d K sin^2(phi) of the top's elevation phi, normal to the cable there.

    The tension vector is then linear in the arc length, F + p u (u from the top), and the
    chord the closed form of the integral of (F + p u)/|F + p u| (a catenary in the frame of
    the load).
    """
    cable, length = sys.cable, sys.cable.length
    magnitude = math.hypot(horizontal, vertical)
    if not magnitude > 0:
        return length
    sine, cosine = vertical / magnitude, horizontal / magnitude
    weight = (cable.mass_per_length - density * cable.area) * sys.environment.gravity
    drag = q * cable.diameter * cable.normal_drag_coefficient * sine * abs(sine)
    # the load on the cable per length (plain floats: a wind profile's first guess calls
    # this a few times, where numpy's small arrays would cost more than the arithmetic)
    load_x, load_z = drag * sine, -drag * cosine - weight
    strength = math.hypot(load_x, load_z)
    if strength * length <= 1e-9 * magnitude:
        return _clamped_top(length * sine, length)
    along_x, along_z = load_x / strength, load_z / strength
    a = horizontal * along_x + vertical * along_z
    across_x, across_z = horizontal - a * along_x, vertical - a * along_z
    b = math.hypot(across_x, across_z)
    end = a + strength * length
    chord = along_z * (math.hypot(b, end) - math.hypot(b, a)) / strength
    if b > 0:
        chord += across_z / strength * (math.asinh(end / b) - math.asinh(a / b))
    return _clamped_top(chord, length)


def _clamped_top(height, length):
    """A top height inside [1e-6 L, L] (a secant step may leave the possible heights: a
    positive net lift puts the top above the anchor, the cable's length bounds it)."""
    return min(max(height, 1e-6 * length), length)


def _surely_grounded(miss, length, lowest):
    """Whether a cable that reached the ground with this miss at the anchor stays there at
    the converged top height: it is already near (the miss below 1e-2 L) and dips well below
    zero elevation (sin < -0.2), far more than the last correction can lift it."""
    return abs(miss) < _GROUNDED_MISS * length and lowest < _GROUNDED_SINE


def _usable_guess(height, length):
    """A height guess inside (0, L] (anything else falls back to the straight cable)."""
    return (height is not None and not isinstance(height, bool)
            and isinstance(height, (int, float)) and math.isfinite(height)
            and 0.0 < height <= length)


def _pass_tolerance(history, length, rtol, unknown_slope, last_tol):
    """Integration tolerance of the next shooting pass, from the last miss at the anchor (and
    the last pass's tolerance ``last_tol``).

    Loose passes aim while the miss is large, and where the slope of the miss is unknown (a
    sheared wind's, from a given first guess) until two passes give the secant; the full
    tolerance follows a pass whose miss was both small and accurate.
    """
    cheap, aiming = (max(tol, rtol) for _, tol in _PASS_TOLERANCES)
    if not history or (unknown_slope and len(history) == 1):
        return cheap
    last = abs(history[-1][1]) / length
    if last > _PASS_TOLERANCES[0][0]:
        return cheap
    return aiming if last > _PASS_TOLERANCES[1][0] or last_tol > aiming else rtol


def _next_top(history, slope=None):
    """The next top height: the zero of the miss Z(0) as a function of the top height.

    After one pass, Newton's step on the ``slope`` given (a model's), or the fixed point
    Z_L - Z(0) (the miss has a slope near 1 in the top height); then the secant through the
    last two passes, and inverse quadratic interpolation through the
    last three where it lands near the secant step (the miss curves with the density scale
    height, which limits the secant).
    """
    top, miss = history[-1]
    if len(history) == 1:
        return top - miss / (slope if slope is not None and 0.5 < slope < 20.0 else 1.0)
    top0, miss0 = history[-2]
    slope = (miss - miss0) / (top - top0) if top != top0 else 1.0
    # the slope is near 1 in a uniform wind; a sheared wind steepens it (the drag grows with
    # the top height), where the fixed point would diverge
    secant = top - miss / slope if 0.5 < slope < 20.0 else top - miss
    step = secant
    if len(history) > 2 and len({m for _, m in history[-3:]}) == 3:
        quadratic = _inverse_quadratic(*history[-3:])
        if abs(quadratic - secant) < 0.5 * abs(secant - top):
            step = quadratic
    return _inside_bracket(step, history)


def _inside_bracket(top, history):
    """``top``, or the middle of the tightest bracket of the miss's sign change when ``top``
    leaves it (a safeguard for steep or curved misses)."""
    below = [t for t, m in history if m < 0]
    above = [t for t, m in history if m > 0]
    if not below or not above:
        return top
    lo, hi = max(below), min(above)  # the miss rises with the top height
    if lo < hi and not lo < top < hi:
        return 0.5 * (lo + hi)
    return top


def _inverse_quadratic(p0, p1, p2):
    """Zero of the quadratic top(miss) through three (top, miss) points."""
    (t0, m0), (t1, m1), (t2, m2) = p0, p1, p2
    return (t0 * m1 * m2 / ((m0 - m1) * (m0 - m2)) + t1 * m0 * m2 / ((m1 - m0) * (m1 - m2))
            + t2 * m0 * m1 / ((m2 - m0) * (m2 - m1)))


def _density(env, height):
    """Exact density at ``height`` above the anchor (the body's altitude)."""
    altitude = float(env.altitude_of(height))
    try:
        return float(env.density_at(altitude))
    except EquilibriumError as exc:
        raise EquilibriumError(
            f"no equilibrium: the body would be at {altitude:.1f} m altitude: {exc}") from exc


def _covering_fit(env, fit, lo, hi, margin):
    """A density fit over heights [lo, hi], reusing ``fit`` when it covers them.

    A new fit reaches ``margin`` beyond the interval so that the next shooting passes reuse it;
    where the margin leaves the density model's range, the fit keeps to the interval.
    """
    if fit is not None and fit.lo <= lo and hi <= fit.hi:
        return fit

    def density(height):
        return env.density_at(env.altitude_of(height))

    try:
        return _DensityFit(density, lo - margin, hi + margin)
    except EquilibriumError:
        return _DensityFit(density, lo, hi)


class _DensityFit:
    """Piecewise Chebyshev interpolant of a density model on a height interval.

    One vectorised call of the density model per piece, then cheap scalar evaluations inside the
    integrator (a standard-atmosphere call per stage would cost more than the stage). Pieces are
    halved until the series coefficients fall below 1e-14 of the largest, then cut where they
    reach that level: a few terms for a smooth atmosphere (error ~1e-15). A kink, such as the
    tropopause, ends up in a piece 1/4096 of the interval long, where the error (~1e-7) stays
    local and its effect on the integrated cable is below the solver tolerance.
    """

    _DEGREE = 24

    def __init__(self, density, lo, hi, tol=1e-14, depth=12):
        if not hi > lo:
            lo, hi = lo - 1.0, lo + 1.0
        self.lo, self.hi = lo, hi
        self._breaks, self._pieces, self._slopes = [], [], []
        stack = [(lo, hi, 0)]
        while stack:
            a, b, level = stack.pop()
            mid, half = 0.5 * (a + b), 0.5 * (b - a)
            coef = np.polynomial.chebyshev.chebinterpolate(
                lambda t: np.asarray(density(mid + half * t), dtype=float), self._DEGREE)
            scale = max(np.max(np.abs(coef)), 1e-300)
            if np.max(np.abs(coef[-3:])) > tol * scale and level < depth:
                stack += [(mid, b, level + 1), (a, mid, level + 1)]
                continue
            keep = np.nonzero(np.abs(coef) > tol * scale)[0]
            coef = coef[: keep[-1] + 1 if keep.size else 1]
            self._breaks.append(a)
            self._pieces.append((mid, 1.0 / half, tuple(coef[::-1].tolist())))
            slope = np.polynomial.chebyshev.chebder(coef) / half if coef.size > 1 else [0.0]
            self._slopes.append(tuple(np.asarray(slope, dtype=float)[::-1].tolist()))

        self._call = self._evaluator()
        self.with_slope = self._evaluator(self._slopes)

    def _evaluator(self, slopes=None):
        """A scalar evaluator (Clenshaw's recurrence) with its data bound to locals: of the
        density, or with the pieces' ``slopes`` (the derivative's series) of the density and
        its derivative on the same piece (one lookup for both: the variational equation's)."""
        breaks, pieces, locate = self._breaks, self._pieces, bisect.bisect_right
        single = len(pieces) == 1

        def density(height):  # the recurrence inlined: the cable integrator's hottest call
            i = 0 if single else locate(breaks, height) - 1
            mid, inv_half, coef = pieces[i if i > 0 else 0]
            t = (height - mid) * inv_half
            two_t, b1, b2 = 2.0 * t, 0.0, 0.0
            for c in coef[:-1]:
                b1, b2 = two_t * b1 - b2 + c, b1
            return t * b1 - b2 + coef[-1]

        def density_and_slope(height):
            i = 0 if single else max(locate(breaks, height) - 1, 0)
            mid, inv_half, coef = pieces[i]
            t = (height - mid) * inv_half
            two_t, out = 2.0 * t, []
            for series in (coef, slopes[i]):
                b1, b2 = 0.0, 0.0
                for c in series[:-1]:
                    b1, b2 = two_t * b1 - b2 + c, b1
                out.append(t * b1 - b2 + series[-1])
            return out

        return density if slopes is None else density_and_slope

    def __call__(self, height):
        return self._call(height)


def _pitch_range(aero):
    """Pitch interval searched for the trim: the common range of the tables, or a full turn.

    A full turn reaches slightly past +-180 deg so that a root at an inverted attitude is
    bracketed despite the rounding of sin(pi).
    """
    full = math.pi + 1e-6
    lo, hi = -full, full
    if aero is not None:
        for curve in (aero.lift, aero.drag, aero.pitching_moment):
            if curve.is_table:
                lo, hi = max(lo, curve.range[0]), min(hi, curve.range[1])
    return lo, hi


class _Trim:
    """The body trim as a function of the fluid density at the body.

    The pitch makes the moment about the attachment point vanish, with the moment decreasing
    through zero (statically stable); of several such roots, the one nearest zero pitch. The
    coefficient curves and the geometry are evaluated once on a pitch grid, so that each density
    costs a few array operations and a bracketed root search.
    """

    def __init__(self, sys):
        body, env = sys.body, sys.environment
        self._body, self._gravity = body, env.gravity
        self._operating_point = None
        self._set_curves(body.aerodynamics)
        self._altitude = None
        self.pitch = 0.0  # of the last trim
        self._system = sys
        self._use(body.mass_properties(0.0 if body.gas is not None else None, clamp=True))

    def _set_curves(self, aero):
        """Take the static curves ``aero`` (StaticAerodynamics or None)."""
        self.aerodynamics = aero
        self._curves = None if aero is None else tuple(
            c._interpolant() if c.is_table else c
            for c in (aero.lift, aero.drag, aero.pitching_moment))
        self.range = _pitch_range(aero)
        self.grid = np.linspace(*self.range, _PITCH_GRID)
        self._grid_coefficients = self._coefficients(self.grid)
        self._polynomials = None if aero is None or any(
            c.is_table for c in (aero.lift, aero.drag, aero.pitching_moment)) else tuple(
            (c.alpha_ref, c.coefficients[::-1]) for c in (aero.lift, aero.drag,
                                                          aero.pitching_moment))
        if hasattr(self, "mass_properties"):
            self._use(self.mass_properties)

    def _follow(self, speed, altitude):
        """Curves of the operating point, for a body whose curves are a function of it."""
        point = (speed, altitude)
        if self._body.aerodynamics_function is not None and point != self._operating_point:
            self._operating_point = point
            self._set_curves(self._body.aerodynamics_at(speed, altitude))

    def _use(self, props):
        """Take the mass and the positions (from the mass centre) of ``props``."""
        self.mass_properties = props
        self.weight = props.mass * self._gravity
        (ax, _, az), (bx, _, bz) = props.attachment, props.center_of_buoyancy
        self._points = (float(ax), float(az), float(bx), float(bz))
        self._grid_arms = self._arms(np.cos(self.grid), np.sin(self.grid))
        self._length_scale = abs(ax) + abs(az) + abs(bx) + abs(bz) + (
            self._body.reference_length or 0.0)

    def at_altitude(self, altitude):
        """Follow the mass properties of a gas body to ``altitude`` [m] (the empty ballonet
        above the pressure ceiling: the shooting may aim across it; the result is checked)."""
        if self._body.gas is not None and altitude != self._altitude:
            self._altitude = altitude
            self._use(self._body.mass_properties(altitude, clamp=True))
        return self

    def _scalar_coefficients(self, theta):
        """The polynomial curves at one pitch, by Horner's rule on floats."""
        out = []
        for ref, reversed_coefficients in self._polynomials:
            x, value = theta - ref, 0.0
            for c in reversed_coefficients:
                value = value * x + c
            out.append(value)
        return out

    def _coefficients(self, theta):
        if self._curves is None:
            zero = np.zeros_like(theta)
            return zero, zero, zero
        return tuple(np.asarray(c(theta), dtype=float) for c in self._curves)

    @property
    def at_buoyancy(self):
        """Whether the body meets the fluid at its centre of buoyancy (else at A)."""
        return meets_fluid_at_buoyancy(self._system)

    def rise(self, pitch):
        """Height of the centre of buoyancy above the attachment point at ``pitch`` [m]
        (body axes x forward, z down, turned nose up by the pitch)."""
        ax, az, bx, bz = self._points
        return (bx - ax) * math.sin(pitch) - (bz - az) * math.cos(pitch)

    def _arms(self, cos, sin):
        """Attachment (x, z) and buoyancy-centre x in the flight frame at the pitch (cos, sin)."""
        ax, az, bx, bz = self._points
        return ax * cos + az * sin, -ax * sin + az * cos, bx * cos + bz * sin

    def _moment(self, coefficients, arms, qs, qsb, buoyancy):
        """Pitching moment about A (r_z F_x - r_x F_z) of aerodynamics, buoyancy and weight."""
        (cl, cd, cm), (xa, za, xb) = coefficients, arms
        return qsb * cm + buoyancy * (xb - xa) + za * qs * cd + xa * (self.weight - qs * cl)

    def __call__(self, density, speed, altitude=None, near=None):
        """The trimmed body in the fluid (density, speed) at ``altitude``; with ``near`` (the
        last trim's pitch, the fluid hardly changed since) the root continuing it, where the
        moment falls through zero within :data:`_NEAR_PITCH` of it (else the full search)."""
        if altitude is not None:
            self.at_altitude(altitude)
            self._follow(speed, altitude)
        body = self._body
        q = 0.5 * density * speed**2
        buoyancy = body.buoyancy_force(density, self._gravity)
        qs = q * body.reference_area if self._curves else 0.0
        qsb = qs * body.reference_length if self._curves else 0.0
        lift_grid = qs * self._grid_coefficients[0]
        if np.max(lift_grid) + buoyancy - self.weight <= 0:
            lo, hi = np.degrees(self.range)
            _raise_net_lift(float(np.max(lift_grid)), buoyancy, self.weight,
                            f"at any pitch from {lo:.1f} to {hi:.1f} deg")

        def moment(theta):
            if self._polynomials is not None:  # plain floats: the root search calls it often
                return self._moment(self._scalar_coefficients(theta),
                                    self._arms(math.cos(theta), math.sin(theta)), qs, qsb,
                                    buoyancy)
            theta = np.asarray(theta, dtype=float)
            return self._moment(self._coefficients(theta),
                                self._arms(np.cos(theta), np.sin(theta)), qs, qsb, buoyancy)

        scale = (self.weight + buoyancy + qs) * self._length_scale
        pitch = None if near is None else _root_near(moment, near, scale)
        if pitch is None:
            values = self._moment(self._grid_coefficients, self._grid_arms, qs, qsb, buoyancy)
            pitch = _stable_root(moment, self.grid, values, scale)
        cl, cd, cm = (self._scalar_coefficients(pitch) if self._polynomials is not None
                      else (float(c) for c in self._coefficients(np.asarray(pitch))))
        self.pitch = pitch
        state = _BodyState(pitch, qs * cl, qs * cd, qsb * cm, buoyancy, self.weight, density, q,
                           speed, self.mass_properties, self.aerodynamics)
        if state.net_lift <= 0:
            _raise_net_lift(state.lift, buoyancy, self.weight,
                            f"at the trim pitch {math.degrees(pitch):.3f} deg")
        return state


def _raise_net_lift(lift, buoyancy, weight, where):
    raise EquilibriumError(
        f"no equilibrium: the net lift (lift + buoyancy - weight) is not positive {where}: "
        f"lift {lift:.6g} N + buoyancy {buoyancy:.6g} N - weight {weight:.6g} N = "
        f"{lift + buoyancy - weight:.6g} N")


def _root_near(moment, pitch, scale):
    """The root where the moment falls through zero within :data:`_NEAR_PITCH` of ``pitch``
    (the same tests and tolerances as :func:`_stable_root`), or None (also for a moment at
    the neutral body's level, which the full search settles)."""
    lo, hi = pitch - _NEAR_PITCH, pitch + _NEAR_PITCH
    a, b = float(moment(lo)), float(moment(hi))
    if not (a > 0 >= b or a >= 0 > b) or max(abs(a), abs(b)) <= 1e-13 * scale:
        return None
    return float(brentq(lambda t: float(moment(t)), lo, hi, xtol=1e-15,
                        rtol=4 * np.finfo(float).eps))


def _stable_root(moment, grid, values, scale):
    """The root of the moment nearest zero pitch where it decreases through zero."""
    if np.max(np.abs(values)) <= 1e-13 * scale:
        return 0.0  # neutral: no moment at any attitude, so keep the body level
    down = np.nonzero(((values[:-1] > 0) & (values[1:] <= 0))
                      | ((values[:-1] >= 0) & (values[1:] < 0)))[0]
    if down.size == 0:
        kind = ("no statically stable solution (only unstable ones)"
                if np.min(values) < 0 < np.max(values) else "no solution")
        raise EquilibriumError(
            f"no equilibrium: the trim moment has {kind} for pitch from "
            f"{math.degrees(grid[0]):.1f} to {math.degrees(grid[-1]):.1f} deg: the moment about "
            f"the attachment point ranges from {np.min(values):.6g} to {np.max(values):.6g} N*m")
    roots = [brentq(lambda t: float(moment(t)), grid[i], grid[i + 1], xtol=1e-15,
                    rtol=4 * np.finfo(float).eps) for i in down]
    return float(min(roots, key=abs))


@dataclass(frozen=True)
class _CableLoads:
    """The cable's load parameters; floats for one system, or column arrays for many.

    :meth:`slopes` is the right-hand side of the cable equations (Hoerner loads), written once
    for the scalar integrator (``math`` functions on floats) and the vectorised one (numpy).
    """

    mass_per_length: object
    area: object
    gravity: object
    speed_squared: object
    friction: object  # d_t C_a0
    normal: object  # d K

    @classmethod
    def of(cls, sys):
        cable, env = sys.cable, sys.environment
        return cls(cable.mass_per_length, cable.area, env.gravity, env.wind_speed**2,
                   cable.friction_length * cable.tangential_drag_coefficient,
                   cable.diameter * cable.normal_drag_coefficient)

    @classmethod
    def stack(cls, systems):
        """Column arrays (n, 1) over the systems, to broadcast against (n, nodes) states."""
        each = [cls.of(s) for s in systems]
        return cls(*(np.array([getattr(e, f.name) for e in each])[:, None]
                     for f in dataclasses.fields(cls)))

    def rows(self, index):
        """The stacked loads of the systems ``index`` (column arrays)."""
        return _CableLoads(*(getattr(self, f.name)[index] for f in dataclasses.fields(self)))

    def slopes(self, tension, angle, density, sin, cos, speed_squared=None):
        """dT/ds, dphi/ds, dX/ds, dZ/ds at the given tension, elevation and fluid density (and
        squared wind speed, where it varies along the cable)."""
        w = (self.mass_per_length - density * self.area) * self.gravity
        q = 0.5 * density * (self.speed_squared if speed_squared is None else speed_squared)
        c, sn = cos(angle), sin(angle)
        return (w * sn - q * self.friction * c * abs(c),
                (w * c + q * self.normal * sn * abs(sn)) / tension, c, sn)


def _top_state(body):
    """Tension and elevation of the cable at the top: the trimmed body's net force."""
    return math.hypot(body.drag, body.net_lift), math.atan2(body.net_lift, body.drag)


def _integrate_cable(sys, body, top, density, rtol, dense, through_ground=False,
                     direction=None, density_slope=None, after_knots=None):
    """Integrate the cable from the top (X = 0, Z = top) down to the anchor end s = 0.

    ``density`` is a function of the height Z above the anchor; the wind follows the
    environment's profile. Returns the top and anchor states (``y``) and, if ``dense``, the
    solution at any arc length (``sol``). Where the elevation falls to zero the cable is on
    the ground: an error, or with ``through_ground`` the error is kept (``grounded``) and the
    integration goes on (a shooting pass aimed at a wrong top height may ground a cable whose
    equilibrium does not).
    """
    length, env = sys.cable.length, sys.environment
    tension0, angle0 = _top_state(body)
    shift = _stretch(env, length, angle0)
    rhs = _cable_rhs(sys, density, shift, variational=direction is not None,
                     density_slope=density_slope)
    ends = (length, 0.0) if shift is None else (math.log(length + shift), math.log(shift))
    # a final pass also lands on a knot at (or below) the anchor: below a table's end its end
    # value holds (a kink), which a cable ending millimetres below the anchor crosses just
    # before its end, and a step straddling it is rejected down to it at a tight tolerance
    # (an aiming pass straddles it at its loose one)
    lowest = -math.inf if dense else 0.0
    knots = sorted((k - env.anchor_height for k in env.wind.knots
                    if lowest < k - env.anchor_height < top), reverse=True)
    scale = np.array([tension0, 1.0, length, length])
    start = [tension0, angle0, 0.0, top]
    if direction is not None:  # the variational states ride on the steps of the cable's
        start += list(direction)
        scale = np.concatenate([scale, np.full(4, 1e300 / rtol)])
    march = _March(rhs, ends, start, rtol, rtol * scale, knots, dense, after_knots)
    march.run(_SLACK * tension0, through_ground)

    def arc(t):
        return t if shift is None else math.exp(t) - shift

    grounded = None if march.ground is None else EquilibriumError(
        f"no equilibrium: the cable is blown down / on the ground at s = {arc(march.ground):.6g}"
        f" m from the anchor (its elevation falls to zero; top elevation "
        f"{math.degrees(angle0):.3f} deg)")
    if march.slack is not None:
        raise grounded or EquilibriumError(  # grounded first: that is the reason
            f"no equilibrium: cable too heavy: tension falls to zero at s = "
            f"{arc(march.slack):.6g} m from the anchor (top tension {tension0:.6g} N)")
    if grounded is not None and not through_ground:
        raise grounded
    sol = _DenseSolution(march.steps, shift) if dense else None
    return _PiecewiseRun(np.column_stack([march.start, march.solver.y]), sol, grounded,
                         march.lowest, march.after_knots)


def _stretch(env, length, angle):
    """The shift c of the integration variable t = ln(s + c) under a power or logarithmic
    wind, or None (integrate in s).

    Their shear grows as 1/height toward the ground, so that steps in s shrink toward the
    anchor; in t, which is nearly the log of the distance from the singular height along the
    cable (c: three times the anchor's height above it, along the cable's top direction), the
    profile is smooth and the steps stay long. The map is fixed, so that the dense output's
    lookup in s costs one logarithm.
    """
    floor = env.wind.singular_height
    if floor is None or env.anchor_height < floor:
        return None
    return max(3.0 * (env.anchor_height - floor) / max(math.sin(angle), 1e-3), 1e-6 * length)


def _raise_evaluations():
    raise EquilibriumError(
        f"no equilibrium found: the cable integration needed more than "
        f"{_MAX_EVALUATIONS} evaluations (the loads vary too fast along the cable): "
        "change cable.length, cable.diameter or environment.wind_speed")


def _variational_rhs(loads, density, density_slope, env, shift, calls):
    """d(T, phi, X, Z, dT, dphi, dX, dZ)/dt: the cable and its variational equation (the
    derivatives of the state along one direction, here the top height's; the loads are C1
    in the height, the wind table's PCHIP and the density fit included)."""
    sin, cos, exp = math.sin, math.cos, math.exp
    wind = env.wind.scalar_function(shear=True)
    m, area, g = loads.mass_per_length, loads.area, loads.gravity
    friction, normal, base = loads.friction, loads.normal, env.anchor_height

    def rhs(t, y):
        if next(calls, None) is None:
            _raise_evaluations()
        tension, angle, _, z, v_t, v_phi, _, v_z = y.tolist()
        rho, rho_z = density_slope(z)
        u, shear = wind(base + z)
        w, w_z = (m - rho * area) * g, -rho_z * area * g
        q, q_z = 0.5 * rho * u * u, 0.5 * rho_z * u * u + rho * u * shear
        c, sn = cos(angle), sin(angle)
        ac, asn = abs(c), abs(sn)
        g1 = w * c + q * normal * sn * asn
        out = [w * sn - q * friction * c * ac, g1 / tension, c, sn,
               (w * c + 2.0 * q * friction * ac * sn) * v_phi
               + (w_z * sn - q_z * friction * c * ac) * v_z,
               (-g1 / tension * v_t + (-w * sn + 2.0 * q * normal * asn * c) * v_phi
                + (w_z * c + q_z * normal * sn * asn) * v_z) / tension,
               -sn * v_phi, c * v_phi]
        if shift is None:
            return out
        k = exp(t)
        return [v * k for v in out]

    return rhs


def _cable_rhs(sys, density, shift, variational=False, density_slope=None):
    """d(T, phi, X, Z)/dt with t = s, or t = ln(s + c) (ds/dt = e^t); with ``variational``
    also the derivatives along a direction of the state (:func:`_variational_rhs`)."""
    loads = _CableLoads.of(sys)
    sin, cos, slopes, exp = math.sin, math.cos, loads.slopes, math.exp
    env = sys.environment
    calls = iter(range(_MAX_EVALUATIONS))
    wind, base = env.wind.scalar_function(), env.anchor_height
    uniform = env.wind.is_uniform
    if variational:
        return _variational_rhs(loads, density, density_slope, env, shift, calls)

    def rhs(t, y):
        if next(calls, None) is None:
            _raise_evaluations()
        tension, angle, _, z = y.tolist()
        out = slopes(tension, angle, density(z), sin, cos,
                     None if uniform else wind(base + z)**2)
        if shift is None:
            return out
        k = exp(t)
        return [v * k for v in out]

    return rhs


class _March:
    """DOP853 from the top down, stepped here rather than by ``solve_ivp``.

    Driving the solver directly saves what ``solve_ivp`` spends on every step when it watches
    events (a dense output, three more slope evaluations a step): the slack and ground events
    are checked at the step ends, and located on that step's dense output only where one
    occurs. A step ends on each ``knot`` (a height above the anchor, where the loads' second
    derivative jumps): the knot's crossing is predicted from the slope and the curvature of Z,
    so that no step straddles it (such a step is rejected until it is tiny, and its error
    estimate is poor). The first step below each knot, and a pass's first step where an
    earlier pass at the same tolerance passed its start-up, take the sizes that pass found
    (``after_knots``).
    """

    def __init__(self, rhs, ends, start, rtol, atol, knots, dense, after_knots=None):
        self.start = np.asarray(start, dtype=float)
        # knot -> (size, tolerance) of the first step below it: this pass's and the last one's
        # (the loads' second derivative jumps there: a step from the one before the knot
        # is often rejected); under _TOP the size the steps reached after the start-up
        self.memory = after_knots or {}
        size, tol = self.memory.get(_TOP, (None, None))
        first = min(size, abs(ends[1] - ends[0])) if tol == rtol else None
        self.solver = DOP853(rhs, ends[0], self.start, ends[1], rtol=rtol, atol=atol,
                             first_step=first)
        self.starting = first is None  # the steps still grow from the solver's first guess
        self.end, self.knots, self.dense = ends[1], list(knots), dense
        self.steps, self.slack, self.ground = [], None, None
        self.lowest = math.sin(self.start[1])  # least sin(elevation) at the step ends
        self.growing = False  # the last step's error far below the tolerance
        self.rtol, self.after_knots, self._fresh = rtol, dict(self.memory), None

    def run(self, slack, through_ground=False):
        """Step to the end, or to the first zero of the tension, or of the elevation unless
        ``through_ground``; ``slack`` and ``ground`` are where these occurred (or None)."""
        solver = self.solver
        curvature = 0.0
        while solver.status == "running":
            t, z, slope = solver.t, solver.y[3], solver.f[3]
            landing = self._aim(t, z, slope, curvature)
            below = self._fresh  # the knot that this step starts on, if any
            message = solver.step()
            if solver.status == "failed":
                raise EquilibriumError(
                    f"no equilibrium: the cable integration failed: {message}")
            proposal = solver.h_abs  # from this step's error (before a landing resets it)
            clipped = landing is not None and self._landed(landing, z)
            y = solver.y
            self.lowest = min(self.lowest, math.sin(y[1]))
            if self.ground is None and math.sin(y[1]) <= 0.0:
                self.ground = self._locate(lambda y: math.sin(y[1]))
                if not through_ground:
                    return
            if y[0] <= slack:
                self.slack = self._locate(lambda y: y[0] - slack)
                return
            if self.dense:
                self.steps.append(solver.dense_output())
            if solver.t != t:
                curvature = (solver.f[3] - slope) / (solver.t - t)
                if below is not None:  # the first step below a knot
                    size = self._natural_size(abs(solver.t - t), proposal, clipped)
                    if size is not None:
                        self.after_knots[below] = (size, self.rtol)
                    if self._fresh == below:
                        self._fresh = None
                # the step size grew by the solver's cap: its error was far below the
                # tolerance (DOP853 grows at most tenfold a step)
                self.growing = landing is None and solver.h_abs >= _GROWTH_CAP * abs(
                    solver.t - t)
                if self.starting:
                    self._started(abs(solver.t - t), proposal, clipped)

    def _started(self, step, proposal, clipped):
        """Remember, under :data:`_TOP`, the size of the first step whose error was not far
        below the tolerance (the start-up's steps grow tenfold from the solver's guess of
        centimetres): a later pass at the same tolerance starts with it."""
        if proposal >= _GROWTH_CAP * step:
            return  # still growing: the size is unknown
        self.starting = False
        size = min(proposal, _END_MEMORY * step) if clipped else proposal
        self.after_knots[_TOP] = (size, self.rtol)

    def _natural_size(self, step, proposal, clipped):
        """The size that the first step below a knot could have taken, as far as this step
        tells: the step itself, or where it was cut short (on the next knot, or on the cable's
        end) the size the solver proposed from its error; None when the proposal is only the
        solver's cap on growth (an error far below the tolerance tells no size)."""
        if not clipped and self.solver.status == "running":
            return step
        if clipped and proposal >= _GROWTH_CAP * step:
            return None
        return min(proposal, _END_MEMORY * step)

    def _aim(self, t, z, slope, curvature):
        """End the next step on the next knot where the step would cross it; returns the
        planned step size, or None."""
        solver = self.solver
        while self.knots and self.knots[0] >= z:
            self.knots.pop(0)  # crossed (or on it)
        if not self.knots or slope <= 0.0:
            solver.h_abs = _even_steps(abs(self.end - t), solver.h_abs)
            return None
        h = -solver.h_abs  # downward: t decreases
        gap = self.knots[0] - z  # negative
        reach = _KNOT_STRETCH if self.growing else _END_STRETCH
        # the step to the knot: slope x + curvature x^2 / 2 = gap, the root of the same sign
        a, b = 0.5 * curvature, slope
        disc = b * b + 4.0 * a * gap
        x = gap / b if abs(a * gap) < 1e-12 * b * b or disc < 0 else \
            2.0 * gap / (b + math.sqrt(disc))
        target = t + x
        if self.knots[0] <= 0.0 and (x >= 0 or
                                     target <= self.end + _KNOT_AT_END * solver.h_abs):
            # a knot at or below the anchor that the cable does not cross, or crosses so near
            # its end that a step straddling it errs by nothing (a kink's error grows as the
            # square of its distance from the step's end): steps to the end
            solver.h_abs = _even_steps(abs(self.end - t), solver.h_abs)
            return None
        if z + 1.5 * reach * (slope * h + 0.5 * curvature * h * h) > self.knots[0]:
            if x < 0:  # not reached by this step: steps that end on it, if a stretch allows
                solver.h_abs = _even_steps(-x, solver.h_abs)
            return None
        if target <= self.end or x >= 0:
            return None
        planned = solver.h_abs
        if -x <= reach * planned:  # a step far below the tolerance (the start-up's) stretches
            solver.h_abs = -x      # to the knot rather than stop just short of it
        solver.t_bound = target
        return planned

    def _landed(self, planned, z_before):
        """Resume toward the end after a step that was to end on a knot; whether it did."""
        solver = self.solver
        clipped = solver.status == "finished"
        if clipped:
            solver.status = "running"
            drop = z_before - solver.y[3]
            if abs(solver.y[3] - self.knots[0]) <= _KNOT_LANDING * abs(drop):
                knot = self.knots.pop(0)  # near enough: the next step starts on the knot
                self._fresh = knot
                if knot in self.memory:  # the step that the last pass took below it
                    h, tol = self.memory[knot]
                    solver.h_abs = h if tol == self.rtol else \
                        _MEMORY_SAFETY * h * (self.rtol / tol) ** 0.125
                    solver.t_bound = self.end
                    return clipped
            solver.h_abs = max(solver.h_abs, planned)  # the clipped step is no measure
        solver.t_bound = self.end
        return clipped

    def _locate(self, event):
        """Where ``event`` of the state falls to zero inside the last step (the variable t)."""
        sol = self.solver.dense_output()
        t0, t1 = sol.t_old, sol.t
        if not event(sol(t1)) <= 0.0 < event(sol(t0)):
            return t1
        return brentq(lambda t: event(sol(t)), t1, t0, xtol=1e-14 * max(1.0, abs(t0)))


def _even_steps(distance, size):
    """The step size toward a point ``distance`` away (a knot, the cable's end): ``size``, or
    stretched by at most :data:`_END_STRETCH` where n such steps then end on the point instead
    of n steps and a sliver."""
    n = math.floor(distance / size)
    return distance / n if 1 <= n and distance <= n * _END_STRETCH * size else size


class _DenseSolution:
    """DOP853's dense output evaluated at many points in one vectorised pass.

    The same polynomials and arithmetic as ``scipy``'s ``OdeSolution`` (same values), without
    its Python loop over the solver's steps: the linear model samples the profile at thousands
    of points, and a sheared wind takes several times more steps than a uniform one. Under a
    stretched variable (``shift`` c) the arc length s is looked up at t = ln(s + c).
    """

    def __init__(self, steps, shift=None):
        self._F = np.stack([np.asarray(p.F)[::-1] for p in steps])  # (steps, terms, states)
        self._t_old = np.array([p.t_old for p in steps])
        self._h = np.array([p.h for p in steps])
        self._y_old = np.stack([p.y_old for p in steps])
        self._shift = shift
        self._sorted = np.concatenate([[steps[-1].t], self._t_old[::-1]])

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        flat = np.atleast_1d(s).ravel()
        t = flat if self._shift is None else np.log(flat + self._shift)
        n = self._t_old.size
        index = n - 1 - np.clip(np.searchsorted(self._sorted, t, side="right") - 1, 0, n - 1)
        x = ((t - self._t_old[index]) / self._h[index])[:, None]
        y = np.zeros((flat.size, self._y_old.shape[1]))
        F = self._F[index]
        for i in range(F.shape[1]):
            y += F[:, i]
            y *= x if i % 2 == 0 else 1 - x
        y += self._y_old[index]
        return y.T if s.ndim else y[0]

    def moved(self, step, top=None):
        """The solution of the states 0-3 plus ``step`` times the states 4-7 (their
        derivatives in the top height: the dense output is linear in the states), with the
        tension and elevation ``top`` at the top (the first step starts there)."""
        out = copy.copy(self)
        out._F = self._F[..., :4] + step * self._F[..., 4:]
        out._y_old = self._y_old[:, :4] + step * self._y_old[:, 4:]
        if top is not None:
            out._y_old[0, :2] = top
        return out


def _result(sys, body, run, iterations):
    """Assemble the Equilibrium from the trimmed body and the integrated cable."""
    length = sys.cable.length
    anchor = run.y[:, -1]
    origin = (float(anchor[2]), float(anchor[3]))
    s = np.linspace(0.0, length, _PROFILE_POINTS)
    sol = run.sol
    tension, angle, x, z = sol(s)
    arrays = [s, x - origin[0], z - origin[1], tension, angle]
    for a in arrays:
        a.flags.writeable = False
    env = sys.environment
    profile = Profile(*arrays, _state=sol, _origin=origin, _density=env.density_at,
                      _ground_altitude=float(env.altitude_of(0.0)), _wind=env.wind_at)
    height = float(run.y[3, 0] - origin[1])
    fluid_height = height + body.rise  # the rise is 0 where the fluid is taken at A
    lowest = float(np.min(profile.z))
    if lowest >= -1e-9 * length:  # on the anchor to rounding (below it: on the ground)
        lowest = max(lowest, 0.0)
    _check_wind_covers(env, min(lowest, fluid_height), max(height, fluid_height))
    if sys.body.gas is not None:  # the shooting may have aimed above the pressure ceiling
        sys.body.mass_properties(float(env.altitude_of(fluid_height)))
    if np.min(profile.z) < -1e-9 * length:
        raise EquilibriumError(
            f"no equilibrium: the cable is on the ground: it dips {-np.min(profile.z):.6g} m "
            f"below the anchor")
    return Equilibrium(
        system=sys, tension_top=float(run.y[0, 0]), tension_anchor=float(anchor[0]),
        angle_top=float(run.y[1, 0]), angle_anchor=float(anchor[1]), height=height,
        altitude=float(env.altitude_of(height)), offset=float(-origin[0]),
        trim_pitch=body.pitch, angle_of_attack=body.pitch, lift=body.lift, drag=body.drag,
        buoyancy=body.buoyancy, weight=body.weight, pitching_moment=body.moment,
        density=body.density, dynamic_pressure=body.dynamic_pressure, iterations=iterations,
        profile=profile, wind_at_body=body.speed,
        mass_properties=body.mass_properties, aerodynamics=body.aerodynamics,
        fluid_height=fluid_height)



# ---------------------------------------------------------------------------------------------
# Many systems at once (sweeps)
# ---------------------------------------------------------------------------------------------

_BATCH_SEGMENTS = 4  # Chebyshev pieces along the cable
_BATCH_NODES = 24  # Chebyshev-Lobatto nodes per piece
_PICARD_ITERATIONS = 60


def solve_equilibria(systems, *, rtol=_RTOL, height_guesses=None):
    """The static equilibria of many systems at once (the work of a sweep).

    The same equations and shooting as :func:`solve_equilibrium`, with the cable integrated for
    all systems together: each cable is a few Chebyshev pieces solved by Picard iteration,
    vectorised over the systems, so the cost per system is a small fraction of a separate
    solution. A system the vectorised solver cannot settle (a cable going slack or reaching the
    ground, a piece that does not converge to the tolerance, an altitude outside the density
    model) is solved by :func:`solve_equilibrium`, which gives the reason where there is no
    equilibrium. Results agree with :func:`solve_equilibrium` to the integration tolerance.

    Parameters
    ----------
    systems : sequence of TetheredSystem
    rtol : float, optional
        Relative tolerance of the cable integration.
    height_guesses : sequence of float or None, optional
        First guesses of the height of each attachment above its anchor [m].

    Returns
    -------
    list
        For each system its :class:`Equilibrium`, or the :class:`EquilibriumError` saying why
        there is none.
    """
    systems = list(systems)
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0 < rtol <= 1e-3:
        raise CaseError("rtol", rtol, "a relative tolerance > 0 and <= 1e-3")
    guesses = [None] * len(systems) if height_guesses is None else list(height_guesses)
    if len(guesses) != len(systems):
        raise CaseError("height_guesses", len(guesses), f"{len(systems)} values, one a system")
    if any(s.cable.bodies for s in systems):  # the vectorised pieces have no junctions
        return [_solve_one(s, rtol, g) for s, g in zip(systems, guesses)]
    return _BatchShooting(systems, rtol, guesses).run()


def _solve_one(sys, rtol, guess):
    try:
        return solve_equilibrium(sys, rtol=rtol, height_guess=guess)
    except EquilibriumError as exc:
        return exc


class _BatchShooting:
    """Altitude shooting of many systems, with one vectorised cable integration per pass."""

    def __init__(self, systems, rtol, guesses):
        self.systems, self.rtol, self.guesses = systems, rtol, guesses
        self.results = [None] * len(systems)
        self.trims = [None] * len(systems)
        self.tops = np.zeros(len(systems))
        self.isa = np.array([s.environment.fluid == "isa" for s in systems], dtype=bool)
        self.histories = [[] for _ in systems]
        self.states = [None] * len(systems)  # last pass's nodes, to start the next one
        self.pieces = [_BATCH_SEGMENTS] * len(systems)
        self._trims_of_bodies = {}
        for i, sys in enumerate(systems):
            if not sys.environment.wind.is_uniform:
                # the vectorised cable carries one wind speed per system: a profile is
                # integrated by the scalar solver
                self.results[i] = _solve_one(sys, rtol, guesses[i])
                continue
            try:
                self.trims[i] = self._trim(sys)
                self.tops[i] = self._first_top(i) if self.isa[i] else 0.0
            except EquilibriumError as exc:
                self.results[i] = exc

    def _trim(self, sys):
        """The system's trim: a copy of the one made for its body (a map's points share their
        body, whose pitch grid of curves and arms is then computed once; a trim only rebinds
        its attributes, so that the copies are independent)."""
        key = (id(sys.body), sys.environment.gravity)
        if key not in self._trims_of_bodies:
            self._trims_of_bodies[key] = _Trim(sys)
        trim = copy.copy(self._trims_of_bodies[key])
        trim._system = sys
        return trim

    def _first_top(self, i):
        sys = self.systems[i]
        if _usable_guess(self.guesses[i], sys.cable.length):
            return float(self.guesses[i])
        return _first_top(sys, self.trims[i])[0]

    def _fallback(self, i):
        self.results[i] = _solve_one(self.systems[i], self.rtol, self.guesses[i])

    def run(self):
        for iteration in range(1, _MAX_SHOOTING + 1):
            pending = [i for i, r in enumerate(self.results) if r is None]
            if not pending:
                break
            bodies = {}
            for i in pending:
                try:  # the fluid at the centre of buoyancy, as for one system; after the
                    # first pass the pitch is searched near the last one (the top moved)
                    bodies[i] = _body_state(self.systems[i].environment, self.trims[i],
                                            self.tops[i], near=iteration > 1)
                except EquilibriumError:
                    self._fallback(i)
            pending = [i for i in pending if i in bodies]
            if pending:
                self._pass(pending, bodies, iteration)
        for i, r in enumerate(self.results):
            if r is None:
                self._fallback(i)
        return self.results

    def _pass(self, pending, bodies, iteration):
        """One shooting pass of the pending systems, grouped by their number of pieces.

        A cable whose iteration does not settle on the usual pieces (a nearly slack anchor
        end: the slopes grow like 1/T) is tried again on four times as many before the
        scalar solver takes it.
        """
        groups = {}
        for i in pending:
            groups.setdefault(self.pieces[i], []).append(i)
        for pieces, ids in groups.items():
            retry = self._integrate_group(ids, bodies, iteration, pieces)
            if retry and pieces == _BATCH_SEGMENTS:
                for i in retry:
                    self.pieces[i], self.states[i] = 4 * _BATCH_SEGMENTS, None
                retry = self._integrate_group(retry, bodies, iteration, 4 * _BATCH_SEGMENTS)
            for i in retry:
                self._fallback(i)

    def _integrate_group(self, ids, bodies, iteration, pieces):
        """Integrate the cables of ``ids``; returns those that need another attempt."""
        cable = _ChebyshevCable([self.systems[i] for i in ids], [bodies[i] for i in ids],
                                self.tops[ids], self.rtol, [self.states[i] for i in ids],
                                pieces)
        retry = []
        for j, i in enumerate(ids):
            # a grounded cable converges slowly on its pieces (the loads' kink at zero
            # elevation) but aims the next pass all the same, as in _shoot
            grounded = cable.grounded[j]
            if not (cable.ok[j] or grounded and cable.converged[j] and cable.taut[j]):
                retry.append(i)
                continue
            self.states[i] = cable.nodes[j]
            miss = cable.anchor[j, 3]
            length = self.systems[i].cable.length
            done = abs(miss) < max(_SHOOTING_TOL, 100 * self.rtol) * length
            if grounded and (done or not self.isa[i]
                             or _surely_grounded(miss, length, cable.lowest[j])):
                error = cable.ground_error(j)
                if error is None:
                    retry.append(i)
                else:
                    self.results[i] = error
                continue
            if not cable.ok[j]:  # grounded, aiming
                self.histories[i].append((self.tops[i], miss))
                self.tops[i] = _clamped_top(_next_top(self.histories[i]), length)
                continue
            if done or not self.isa[i]:
                try:
                    self.results[i] = _result(self.systems[i], bodies[i], cable.run(j),
                                              iteration)
                except EquilibriumError as exc:
                    self.results[i] = exc
                continue
            self.histories[i].append((self.tops[i], miss))
            self.tops[i] = _clamped_top(_next_top(self.histories[i]), length)
        return retry


class _Chebyshev:
    """Chebyshev-Lobatto nodes on [-1, 1] with the matrices of interpolation and integration."""

    def __init__(self, n):
        cheb = np.polynomial.chebyshev
        self.t = -np.cos(np.pi * np.arange(n) / (n - 1))
        self.to_coefficients = np.linalg.inv(cheb.chebvander(self.t, n - 1))
        antiderivatives = np.column_stack([cheb.chebval(self.t, cheb.chebint(np.eye(n)[j],
                                                                             lbnd=-1))
                                           for j in range(n)])
        self.integral = antiderivatives @ self.to_coefficients  # node values -> int from -1


_CHEBYSHEV = {}


def _chebyshev(n):
    if n not in _CHEBYSHEV:
        _CHEBYSHEV[n] = _Chebyshev(n)
    return _CHEBYSHEV[n]


class _ChebyshevCable:
    """The cables of several systems integrated from the top down, all at once.

    The arc from the top (sigma = 0) to the anchor (sigma = 1), s = L (1 - sigma), is cut into
    equal pieces; on each, the state at Chebyshev-Lobatto nodes solves the Picard fixed point
    ``y = y(start) + integral of the slopes``, started from the previous pass where there is
    one. A system is flagged (``ok`` False) when its iteration does not settle, its tension
    reaches zero, its elevation reaches zero, or its interpolant is not resolved to the
    tolerance.
    """

    def __init__(self, systems, bodies, tops, rtol, guesses=None, pieces=_BATCH_SEGMENTS):
        k, n = pieces, _BATCH_NODES
        cheb = _chebyshev(n)
        self.lengths = np.array([s.cable.length for s in systems])
        self.loads = _CableLoads.stack(systems)
        self._density_model(systems)
        tension0 = np.array([math.hypot(b.drag, b.net_lift) for b in bodies])
        angle0 = np.array([math.atan2(b.net_lift, b.drag) for b in bodies])
        start = np.stack([tension0, angle0, np.zeros_like(tension0), np.asarray(tops, float)],
                         axis=1)
        self.scale = np.stack([tension0, np.ones_like(tension0), self.lengths, self.lengths],
                              axis=1)[:, :, None]
        self.ok = np.ones(len(systems), bool)
        self.nodes = np.empty((len(systems), 4, k, n))
        factor = (-self.lengths / (2 * k))[:, None]  # d s/d t on a piece, downward
        guesses = [None] * len(systems) if guesses is None else guesses
        known = np.array([g is not None for g in guesses], dtype=bool)
        previous = np.stack([g if g is not None else np.zeros((4, k, n)) for g in guesses])
        for piece in range(k):
            y = np.where(known[:, None, None], previous[:, :, piece, :], start[:, :, None])
            y = self._picard(y, start, factor, cheb.integral, rtol)
            self.nodes[:, :, piece, :] = y
            start = y[:, :, -1]
        self.anchor = start
        self.top = self.nodes[:, :, 0, 0]
        self.coefficients = self.nodes @ cheb.to_coefficients.T
        # the last terms of each piece measure how well it is resolved
        self.tails = np.max(np.abs(self.coefficients[..., -2:]) / self.scale[..., None],
                            axis=(1, 3))
        self.rtol = rtol
        self.converged = self.ok.copy()
        self.settled = self.ok & (self.tails <= rtol).all(axis=1)
        self.grounded = (np.sin(self.nodes[:, 1]) <= 0).any(axis=(1, 2))
        self.taut = (self.nodes[:, 0] > _SLACK * tension0[:, None, None]).all(axis=(1, 2))
        self.lowest = np.min(np.sin(self.nodes[:, 1]), axis=(1, 2))
        self.ok = self.settled & self.taut

    def ground_error(self, j):
        """The error of a converged cable whose elevation falls to zero, as the integrator's.

        Integrating down from the top, the first arc length where the elevation is zero is
        located on the interpolant (sampled finely, then linear interpolation); None when the pieces down
        to it are not resolved or the cable did not reach the ground (then the scalar solver
        decides). Below that point the solution is not needed.
        """
        if not (self.converged[j] and self.grounded[j]):
            return None
        length, dense = self.lengths[j], _PiecewiseChebyshev(self.coefficients[j],
                                                             self.lengths[j])
        pieces = self.coefficients.shape[2]
        s = np.linspace(length, 0.0, 4 * pieces * _BATCH_NODES + 1)
        below = np.nonzero(np.sin(dense.component(s, 1)) <= 0)[0]
        if not below.size or below[0] == 0:
            return None
        hi, lo = s[below[0] - 1], s[below[0]]  # elevation > 0 at hi, <= 0 at lo
        # The kink of the loads at zero elevation slows the convergence of the piece holding
        # it: the pieces above it must be resolved; the location (shown to 4 digits) is then
        # good to about the piece's last terms.
        piece = min(int((1.0 - lo / length) * pieces), pieces - 1)
        if np.any(self.tails[j, :piece] > self.rtol) or self.tails[j, piece] > 1e-2:
            return None
        fine = np.linspace(hi, lo, 1025)
        angle = dense.component(fine, 1)
        i = max(int(np.argmax(angle <= 0)), 1)  # first sample at or below zero elevation
        lo = fine[i] + (fine[i - 1] - fine[i]) * (-angle[i]) / (angle[i - 1] - angle[i])
        return EquilibriumError(
            f"no equilibrium: the cable is blown down / on the ground at s = {lo:.4g} m from "
            f"the anchor (its elevation falls to zero; top elevation "
            f"{math.degrees(self.top[j, 1]):.3f} deg)")

    def _density_model(self, systems):
        envs = [s.environment for s in systems]
        self.ground = np.array([float(e.altitude_of(0.0)) for e in envs])[:, None]
        self.isa = np.array([e.fluid == "isa" for e in envs])[:, None]
        self.constant = np.array([0.0 if e.density is None else e.density for e in envs])[:, None]

    def _density(self, height, rows):
        """The density at the heights (n, nodes) of the systems ``rows``; a system whose
        cable leaves the density model is flagged."""
        from .atmosphere import ISA_CEILING, isa_density

        isa, constant = self.isa[rows], self.constant[rows]
        if not isa.any():
            return np.broadcast_to(constant, height.shape)
        altitude = self.ground[rows] + height
        inside = np.isfinite(altitude) & (altitude >= -5000.0) & (altitude <= ISA_CEILING)
        self.ok[rows] &= inside.all(axis=1) | ~isa[:, 0]
        rho = isa_density(np.where(inside, altitude, 0.0))
        return np.where(isa, rho, constant)

    def _picard(self, y, start, factor, integral, rtol):
        """The Picard iteration on one piece. Each system iterates until its own change
        settles: a slow one (a nearly slack anchor end) holds up no other, and a system
        flagged is dropped."""
        y = y.copy()
        change = np.full(len(y), np.inf)
        rows = np.nonzero(self.ok)[0]
        for _ in range(_PICARD_ITERATIONS):
            if not rows.size:
                break
            loads, state = self.loads.rows(rows), y[rows]
            with np.errstate(all="ignore"):
                slopes = loads.slopes(state[:, 0], state[:, 1],
                                      self._density(state[:, 3], rows), np.sin, np.cos)
                new = start[rows, :, None] + np.stack(slopes, axis=1) @ integral.T * factor[
                    rows, :, None]
            change[rows] = np.max(np.abs(new - state) / self.scale[rows], axis=(1, 2))
            y[rows] = new
            rows = rows[self.ok[rows] & (change[rows] > 0.01 * rtol)]  # a NaN change stops
        self.ok &= np.isfinite(change) & (change <= 0.01 * rtol)
        return y

    def run(self, j):
        """The cable of system j as the top and anchor states with a dense evaluator."""
        return _PiecewiseRun(np.column_stack([self.top[j], self.anchor[j]]),
                             _PiecewiseChebyshev(self.coefficients[j], self.lengths[j]))


@dataclass(frozen=True)
class _PiecewiseRun:
    """What :func:`_result` reads of an integration: end states and the dense solution."""

    y: np.ndarray  # columns: the top (s = L) and the anchor (s = 0)
    sol: object
    grounded: object = None  # the EquilibriumError of a cable whose elevation fell to zero
    lowest: float = 1.0  # least sin(elevation) found
    after_knots: object = None  # the remembered step sizes: below the knots, the top's (_March)

    def moved(self, step, top=None):
        """The cable (T, phi, X, Z) of a top ``step`` higher, to first order: a run that also
        integrated the derivatives in the top height (states 4-7) moves along them; another
        run, with ``step`` 0, is itself. ``top``: the tension and elevation at the top, exact
        (the body's force at the new height, which the first order leaves off by ~step^2)."""
        if self.y.shape[0] == 4:
            return self
        y = self.y[:4] + step * self.y[4:]
        sol = None if self.sol is None else self.sol.moved(step, top)
        if top is not None:
            y[:2, 0] = top
        return dataclasses.replace(self, y=y, sol=sol)


class _PiecewiseChebyshev:
    """The state (T, phi, X, Z) at arc lengths s from Chebyshev pieces (sigma = 1 - s/L)."""

    def __init__(self, coefficients, length):
        self.coefficients = coefficients  # (4, pieces, terms)
        self.length = length
        terms = coefficients.shape[2]
        # (terms, 4 * pieces): one column per state and piece
        self._columns = np.ascontiguousarray(coefficients.transpose(2, 0, 1).reshape(terms, -1))
        self._orders = np.arange(terms)

    def _locate(self, s):
        """Each arc length's piece and its coordinate t in [-1, 1] on it."""
        pieces = self.coefficients.shape[1]
        sigma = (1.0 - s / self.length) * pieces
        piece = np.clip(np.floor(sigma).astype(int), 0, pieces - 1)
        return piece, np.clip(2.0 * (sigma - piece) - 1.0, -1.0, 1.0)

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        piece, t = self._locate(s.ravel())
        # T_k(t) = cos(k arccos t): the basis at all points in two array operations; every
        # piece's series at every point is one small product (the linear model asks for a
        # few dozen points at a time), of which each point keeps its own piece's
        basis = np.cos(np.arccos(t)[:, None] * self._orders)
        every = (basis @ self._columns).reshape(t.size, 4, -1)
        out = every[np.arange(t.size), :, piece]
        return out.T.reshape((4,) + s.shape)

    def component(self, s, index):
        """One state (0 T, 1 phi, 2 X, 3 Z) at the arc lengths ``s`` (1-D), by Clenshaw's
        rule piece by piece (what the search for a grounding point reads)."""
        piece, t = self._locate(np.asarray(s, dtype=float))
        out = np.empty_like(t)
        for p in np.unique(piece):
            mine = piece == p
            out[mine] = np.polynomial.chebyshev.chebval(t[mine], self.coefficients[index, p])
        return out
