"""Statics of a free system: two bodies on a cable in steady flight, no anchor.

Nothing holds the system, so the stream relative to it is an unknown: the loads depend only on
the velocity relative to the fluid, and in the frame moving with the system (an inertial frame
in steady flight) the fluid streams past it at the flight speed. For drag-only bodies the
steady flight is vertical: the system ascends when its net buoyancy exceeds its weight and
descends otherwise, at the terminal speed ``U`` where the drag of the bodies and the cable's
skin friction balance the net static force ``N``:

    N = B1 + B2 - (m1 + m2) g - int w ds,     N = sign(N) U^2 (rho1 A1 + rho2 A2
                                                   + int rho d_t C_a0 ds) / 2,

``A`` the drag areas (the top body's ``S C_D(0)``), ``w`` the cable's weight per length in the
fluid. The cable hangs along the stream (straight, vertical), from the lower body (arc length
0) to the top body; its tension grows upward by its weight and, in ascent, its friction:

    T(0) = m2 g - B2 + sign(N) D2,     dT/ds = w + sign(N) rho d_t C_a0 U^2 / 2.

There is no steady flight with a taut line when either end's tension is not positive (one body
would outrun the other: the line goes slack), or when nothing has drag.

Bodies with lift or a pitching moment (or trimmed attitudes) fly a glide path instead
(:mod:`tethercs.free_glide`): the same result type, with the line's curved profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .errors import CaseError, EquilibriumError
from .free_glide import FreeLineProfile, glide_field, refuse_glide, solve_glide

__all__ = ["FreeEquilibrium", "FreeBodyState", "StraightLine", "free_equilibrium"]

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(24)  # exact for the ISA's smooth density


@dataclass(frozen=True)
class FreeBodyState:
    """A body of a free system in its steady flight (forces in N, positive up).

    Attributes
    ----------
    name : str
    altitude, density : float
        Altitude above sea level [m] and fluid density there [kg/m^3].
    weight, buoyancy, drag : float
        Magnitudes [N]; the drag opposes the flight (down in ascent, up in descent).
    drag_area : float
        ``C_D A`` [m^2].
    cable_force : float
        The cable's vertical pull on the body [N] (up on the lower body, down on the top one).
    trim_pitch : float
        Pitch of a rigid body above the horizontal [rad] (0 on the vertical path: all loads
        act on the vertical through its mass centre).
    lift : float
        Lift [N], normal to the path (0 on the vertical path).
    angle_of_attack : float
        Between the body's x-axis and the flight path [rad] (a rigid body on a glide path;
        0 on the vertical path, where every drag is constant in it).
    cable_force_horizontal : float
        The cable's pull on the body along the path's forward horizontal [N].
    """

    name: str
    altitude: float
    density: float
    weight: float
    buoyancy: float
    drag: float
    drag_area: float
    cable_force: float
    trim_pitch: float = 0.0
    lift: float = 0.0
    angle_of_attack: float = 0.0
    cable_force_horizontal: float = 0.0


@rich_display
@dataclass(frozen=True, eq=False)
class FreeEquilibrium:
    """The steady flight of a free system (:func:`free_equilibrium`).

    Attributes
    ----------
    system : TetheredSystem
    stream_speed : float
        Terminal (flight) speed U [m/s]: the fluid's speed relative to the system.
    path_angle : float
        Flight-path angle [rad] above the horizontal: +pi/2 in a vertical ascent, -pi/2 in a
        vertical descent, between them on a glide path.
    tension_top, tension_bottom : float
        Cable tension at the top body and at the lower body [N].
    altitude_top, altitude_bottom : float
        Altitudes of the cable's ends above sea level [m].
    bodies : tuple of FreeBodyState
        The top body first, then the lower body.
    profile : tethercs.free_glide.FreeLineProfile
        The line from the lower body (arc length 0) to the top body, as the anchored
        ``Profile``: arrays ``s, x, z, tension, angle`` (x forward along the path's
        horizontal, z up, from the lower attachment), ``cable_state(s)``,
        ``density_along(s)``; ``kind`` "vertical" (straight) or "glide" (curved).
    """

    system: object = field(repr=False)
    stream_speed: float
    path_angle: float
    tension_top: float
    tension_bottom: float
    altitude_top: float
    altitude_bottom: float
    bodies: tuple = field(repr=False)
    profile: object = field(repr=False)

    is_free = True

    @property
    def ascending(self):
        return self.path_angle > 0

    @property
    def climb_rate(self):
        """Vertical speed of the system [m/s], up positive."""
        return self.stream_speed * math.sin(self.path_angle)

    @property
    def length(self):
        return float(self.system.cable.length)

    @property
    def is_glide(self):
        """Whether the system flies a glide path (bodies with lift: the line curves)."""
        return self.profile.kind == "glide"

    def tension_at(self, s):
        """Tension [N] at arc lengths ``s`` from the lower body [m] (array)."""
        return self.profile.cable_state(s)[0]

    def density_at(self, s):
        """Fluid density [kg/m^3] along the cable at arc lengths ``s`` [m]."""
        return self.profile.density_along(s)

    def to_dict(self):
        """Plain numbers (SI) for JSON."""
        return dict(stream_speed=self.stream_speed, path_angle=self.path_angle,
                    climb_rate=self.climb_rate, tension_top=self.tension_top,
                    tension_bottom=self.tension_bottom, altitude_top=self.altitude_top,
                    altitude_bottom=self.altitude_bottom,
                    bodies=[{k: getattr(b, k) for k in b.__dataclass_fields__}
                            for b in self.bodies], profile=self._profile_samples())

    def _profile_samples(self, points=41):
        """The line's profile at ``points`` arc lengths from the lower body."""
        s = np.linspace(0.0, self.length, points)
        tension, angle, x, z = (np.asarray(v, float) for v in self.profile.cable_state(s))
        return dict(kind=self.profile.kind, s=s.tolist(), x=x.tolist(), z=z.tolist(),
                    tension=tension.tolist(), angle=angle.tolist())

    def _summary(self):
        way = "ascent" if self.ascending else "descent"
        if self.is_glide:
            way = f"{'climbing' if self.ascending else 'gliding'} path at " \
                  f"{math.degrees(self.path_angle):+.2f} deg"
        return (f"free flight, {way} at {self.stream_speed:.4g} m/s; tension "
                f"{self.tension_top:.5g} N at the top, {self.tension_bottom:.5g} N at the "
                "lower body")

    def _table(self):
        rows = [(b.name, f"{b.altitude:.6g}", f"{b.density:.5g}", f"{b.weight:.6g}",
                 f"{b.buoyancy:.6g}", f"{b.drag:.6g}", f"{b.lift:.6g}",
                 f"{math.degrees(b.angle_of_attack):.3f}", f"{b.cable_force:.6g}")
                for b in self.bodies]
        return Table("Free flight (" + self._summary() + ")",
                     ("body", "altitude [m]", "density [kg/m^3]", "weight [N]",
                      "buoyancy [N]", "drag [N]", "lift [N]", "alpha [deg]",
                      "cable pull up [N]"), rows,
                     notes=(f"flight-path angle {math.degrees(self.path_angle):+.2f} deg; "
                            + self.profile.note,))

    def __str__(self):
        return self._table().text()

    def plot(self, ax=None):
        """The line and the bodies: the tension along a vertical line
        (:func:`tethercs.plot.plot_free_flight`), the profile of a glide path's curved line
        (:func:`tethercs.plot.plot_glide_path`).

        Returns
        -------
        matplotlib.axes.Axes
        """
        return self.profile.plot(self, ax=ax)


@rich_display
@dataclass(frozen=True, eq=False)
class StraightLine(FreeLineProfile):
    """The line of a vertical path: straight along the stream, its tension by quadrature."""

    system: object = field(repr=False)
    stream_speed: float
    path_angle: float
    tension_bottom: float

    kind = "vertical"
    note = "the cable hangs straight along the stream"

    _length = property(lambda self: self.system.cable.length)
    _altitude_bottom = property(lambda self: self.system.lower_end.altitude)
    _environment = property(lambda self: self.system.environment)

    def _state(self, s):
        tension = _tension(self.system, self.stream_speed, self.path_angle,
                           self.tension_bottom, s)
        return tension, np.full(s.shape, 0.5 * math.pi), np.zeros(s.shape), s.copy()

    def plot(self, eq, ax=None):
        from .plot import plot_free_flight

        return plot_free_flight(eq, ax=ax)


def free_equilibrium(sys):
    """The steady flight of a free system: terminal speed, path angle, tensions, trims.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"``.

    Returns
    -------
    FreeEquilibrium

    Raises
    ------
    EquilibriumError
        No steady flight: the line would go slack, or nothing has drag.
    CaseError
        A part of the model the free statics do not take yet (stability derivatives on a
        vertical path, curves that follow the operating point), naming the field.

    Examples
    --------
    >>> import tethercs as tc
    >>> eq = tc.free_equilibrium(tc.load_case("balloon_flight_train"))
    >>> eq.ascending
    True

    A canopy with lift glides (its curved line in ``eq.profile``):

    >>> import math
    >>> eq = tc.load_case("parafoil_payload").equilibrium()
    >>> eq.is_glide, round(math.degrees(eq.path_angle), 1), round(eq.stream_speed, 1)
    (True, -17.6, 24.5)
    """
    if not getattr(sys, "is_free", False):
        raise CaseError("lower_end.kind", "anchor", "'free' for the free statics (an anchored "
                        "system's statics: sys.equilibrium())")
    if glide_field(sys) is not None:
        return _glide_equilibrium(sys)
    return _vertical_equilibrium(sys)


def _glide_equilibrium(sys):
    """The steady glide (:func:`tethercs.free_glide.solve_glide`) as a FreeEquilibrium."""
    glide = solve_glide(sys)
    line, length = glide.line, float(sys.cable.length)
    states = []
    bottom = float(sys.lower_end.altitude)
    ends = [tuple(float(v) for v in line.cable_state(s)) for s in (length, 0.0)]
    for body, loads, (tension, angle, _, z), sign in zip(
            glide.bodies, (glide.top, glide.lower), ends, (-1, 1)):
        pull = sign * tension * np.array([math.cos(angle), math.sin(angle)])
        area = loads.drag / (0.5 * loads.density * glide.speed**2)
        states.append(FreeBodyState(
            body.name, bottom + z, loads.density, loads.weight, loads.buoyancy, loads.drag,
            area, float(pull[1]), loads.pitch if body.is_rigid else 0.0, loads.lift,
            loads.angle_of_attack, float(pull[0])))
    (t_top, _, _, z_top), (t_bottom, *_) = ends
    return FreeEquilibrium(sys, glide.speed, glide.path_angle, t_top, t_bottom,
                           bottom + z_top, bottom, tuple(states), line)


def _vertical_equilibrium(sys):
    """Drag-only bodies: the vertical path at the closed-form terminal speed."""
    top, lower = _top_loads(sys), _lower_loads(sys)
    env, cable = sys.environment, sys.cable
    g, length = env.gravity, float(cable.length)
    bottom = float(sys.lower_end.altitude)
    s, w = _cable_nodes(length)
    rho = np.asarray(env.density_at(bottom + s), float)
    cable_weight = float(np.sum(w * cable.weight_per_length(rho, g)))
    friction = 0.5 * float(np.sum(w * rho)) * cable.friction_length \
        * cable.tangential_drag_coefficient  # per U^2
    rho_top = float(env.density_at(bottom + length))
    rho_low = float(env.density_at(bottom))
    statics = [(top, rho_top), (lower, rho_low)]
    net = sum(b.buoyancy_force(r, g) - b.mass * g for b, r in statics) - cable_weight
    drag_per_q = 0.5 * (rho_top * top.drag_area + rho_low * lower.drag_area) + friction
    speed = _terminal_speed(net, drag_per_q)
    angle = math.copysign(0.5 * math.pi, net) if net != 0.0 else 0.5 * math.pi
    sign = math.copysign(1.0, angle)
    drags = [0.5 * r * b.drag_area * speed**2 for b, r in statics]
    weight_low, lift_low = lower.mass * g, lower.buoyancy_force(rho_low, g)
    t_bottom = weight_low - lift_low + sign * drags[1]
    t_top = float(_tension(sys, speed, angle, t_bottom, np.array([length]))[0])
    _check_taut(sys, t_bottom, t_top, net, lower, top)
    states = (
        FreeBodyState(top.name, bottom + length, rho_top, top.mass * g,
                      top.buoyancy_force(rho_top, g), drags[0], top.drag_area, -t_top),
        FreeBodyState(lower.name, bottom, rho_low, weight_low, lift_low, drags[1],
                      lower.drag_area, t_bottom))
    return FreeEquilibrium(sys, speed, angle, t_top, t_bottom, bottom + length, bottom, states,
                           StraightLine(sys, speed, angle, t_bottom))


def _cable_nodes(length, start=0.0):
    """Gauss-Legendre nodes and weights on [start, length] (arrays broadcast over starts)."""
    half = 0.5 * (length - start)
    return start + half * (1.0 + _NODES), half * _WEIGHTS


def _tension(sys, speed, angle, t_bottom, s):
    """T(s) = T(0) + int_0^s (w + sign q d_t C_a0) ds', by quadrature on each [0, s]."""
    env, cable = sys.environment, sys.cable
    nodes, weights = _cable_nodes(s[..., None], 0.0 * s[..., None])
    rho = np.asarray(env.density_at(sys.lower_end.altitude + nodes), float)
    per_length = cable.weight_per_length(rho, env.gravity) + math.copysign(1.0, angle) * 0.5 \
        * rho * speed**2 * cable.friction_length * cable.tangential_drag_coefficient
    return t_bottom + np.sum(weights * per_length, axis=-1)


def _terminal_speed(net, drag_per_q):
    if net == 0.0:
        return 0.0
    if not drag_per_q > 0.0:
        raise EquilibriumError(
            f"no steady flight: the net static force {net:.6g} N is not balanced by any drag "
            "(the bodies' drag areas and the cable's skin friction are all zero, or the fluid "
            "has no density): the system accelerates without bound")
    return math.sqrt(abs(net) / drag_per_q)


def _check_taut(sys, t_bottom, t_top, net, lower, top):
    way = "rise" if net > 0 else "sink"
    if not t_bottom > 0.0:
        raise EquilibriumError(
            f"no steady flight with a taut line: the lower body {lower.name!r} would {way} "
            f"faster than the rest of the system on its own (the line would have to push it "
            f"with {-t_bottom:.6g} N): the line goes slack; make the lower body heavier for "
            "its drag, or the top body the one that pulls (more lift or drag)")
    if not t_top > 0.0:
        raise EquilibriumError(
            f"no steady flight with a taut line: the top body would {way} slower than the "
            f"line and the lower body below it (the line would have to push it with "
            f"{-t_top:.6g} N): the line goes slack")


def _top_loads(sys):
    """The top body as a drag-only body in a vertical stream, or a clear refusal (of a
    system that glides, too)."""
    refuse_glide(sys, "this model")
    return _Loads("body", sys.body.mass, _drag_area(sys.body, "body"),
                  sys.body.buoyancy_force)


def lower_drag_area(sys):
    """The free lower body's ``C_D A`` [m^2] (a rigid one's ``S C_D`` at zero angle of
    attack)."""
    body = sys.lower_end.body
    if not body.is_rigid:
        return body.drag_area
    aero, area = body.aerodynamics, body.reference_area
    return 0.0 if aero is None or area is None else area * float(aero.drag(0.0))


def _lower_loads(sys):
    body = sys.lower_end.body
    area = _drag_area(body, "lower_end.body") if body.is_rigid else body.drag_area
    return _Loads(body.name, body.mass, area, body.buoyancy_force)


def _drag_area(body, path):
    """``S C_D(0)`` of a rigid body flying a vertical path, or a clear refusal of what that
    path cannot take (lift, a moment, stability derivatives, offset points)."""
    for name in ("derivatives", "derivative_table", "derivative_function",
                 "aerodynamics_function"):
        if getattr(body, name, None) is not None:
            raise CaseError(f"{path}.{name}", "given", "none with lower_end.kind = 'free' "
                            "yet: the free system's bodies are drag-only (static drag curve "
                            "at zero angle of attack; stability derivatives are not built)")
    for point in ("attachment", "center_of_buoyancy"):
        if getattr(body, point).x != 0.0:
            raise CaseError(f"{path}.{point}.x", getattr(body, point).x,
                            "0 with lower_end.kind = 'free' (on the vertical through the mass "
                            "centre: the trim of an offset attachment is not built yet)")
    drag = lift = moment = 0.0
    if body.aerodynamics is not None:
        aero = body.aerodynamics
        lift, drag, moment = (float(c(0.0)) for c in (aero.lift, aero.drag,
                                                      aero.pitching_moment))
    if lift != 0.0 or moment != 0.0:
        name = "lift" if lift != 0.0 else "pitching_moment"
        raise CaseError(f"{path}.aerodynamics.{name}", lift if lift != 0.0 else moment,
                        "zero at zero angle of attack for this model of a free system yet: a "
                        "body with lift flies a glide path, whose statics are built "
                        "(sys.equilibrium()) but not this model (drag-only bodies fly a "
                        "vertical path)")
    area = 0.0 if body.reference_area is None else body.reference_area * drag
    if area < 0.0:
        raise CaseError(f"{path}.aerodynamics.drag", drag, "a drag coefficient >= 0 at zero "
                        "angle of attack")
    return area


@dataclass(frozen=True)
class _Loads:
    name: str
    mass: float
    drag_area: float
    buoyancy_force: object
