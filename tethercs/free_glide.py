"""The glide path of a free system: bodies with lift (or a pitching moment) in steady flight.

A lifting body turns its aerodynamic force off the stream, so the steady flight is not vertical:
the system flies at the speed ``V`` along a path inclined by ``gamma`` above the horizontal,
and in the frame moving with it the fluid streams past at ``-V d``, ``d = (cos gamma,
sin gamma)`` in the path's vertical plane (horizontal axis ``x`` forward along the path,
``Z`` up). Weight and buoyancy stay vertical, so each rigid body trims at the angle of attack
``alpha`` (between its x-axis and ``d``; its pitch above the horizontal ``gamma + alpha``)
where its moment about the attachment vanishes and decreases through zero (statically stable),
as the anchored body does in a horizontal stream. Its static curves give the drag ``-D d`` and
the lift ``L (-sin gamma, cos gamma)`` at its mass centre, and the moment about it.

The line. From the lower body (arc length 0) to the top body (``L``), with ``phi`` the
tangent's angle above the forward horizontal and ``psi = phi - gamma`` its angle to the path,
Hoerner's loads in the inclined stream give (MODEL section 2, with the stream's direction in
place of the horizontal wind)::

    dT/ds   = w sin(phi) + q d_t C_a0 cos(psi)|cos(psi)|
    dphi/ds = [w cos(phi) - q d K sin(psi)|sin(psi)|] / T,     dx/ds = cos(phi), dZ/ds = sin(phi)

``q = rho(Z) V^2 / 2``. The lower body's loads (aerodynamic, weight, buoyancy) fix the line's
state at its foot, ``T(0) t(0) = -F_lower``; integrated to the top, the line must meet the top
body's loads, ``T(L) t(L) = F_top``: two equations in ``(V, gamma)``, solved by Newton's
method (scipy's hybrid method) from the massless-line balance, where the whole system's
aerodynamic force is vertical: ``tan gamma = -D/L`` of the system and
``V^2 = |N| / sqrt(D^2 + L^2)`` per unit ``V^2`` (``N`` the net static force up).

No steady flight: nothing has drag or lift; the net static force vanishes (the system floats at
rest: no stream, no path); a body has no stable trim within its curves' range (a stall); the
line would have to push (its tension reaches zero, or it leaves the lower body downward).

Drag-only bodies with their points on the vertical through the mass centre fly the vertical
path of :mod:`tethercs.free_statics`; :func:`glide_field` tells which field makes a system
glide instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from .display import rich_display
from .equilibrium import _pitch_range, _stable_root, profile_table
from .errors import CaseError, EquilibriumError

__all__ = ["GlideBody", "GlideLoads", "FreeLineProfile", "CurvedLine", "GlideSolution",
           "glide_field", "refuse_glide", "solve_glide"]

_ALPHA_GRID = 1441  # a quarter degree over a full turn: brackets every stable trim
_RTOL = 1e-12  # the line's integration
_MAX_FIXED_POINT = 30
_MAX_SHOTS = 100  # line integrations in the Newton iteration (10-40 when it converges)


def _identically_zero(curve):
    return not any(curve.values if curve.is_table else curve.coefficients)


def _constant(curve):
    if curve.is_table:
        return len(set(curve.values)) == 1
    return not any(curve.coefficients[1:])


def glide_field(sys):
    """The first field that makes a free system fly a glide path, or None (a vertical path).

    A body glides when its curves give lift or a moment, when its drag depends on the angle
    of attack (its trim matters), or when its attachment or centre of buoyancy is off the
    vertical through its mass centre (a trimmed attitude).
    """
    low = sys.lower_end.body
    for body, path in ((sys.body, "body"), (low, "lower_end.body")):
        if not getattr(body, "is_rigid", True):
            continue
        aero = body.aerodynamics
        if aero is not None:
            if not _identically_zero(aero.lift):
                return f"{path}.aerodynamics.lift"
            if not _identically_zero(aero.pitching_moment):
                return f"{path}.aerodynamics.pitching_moment"
            if not _constant(aero.drag):
                return f"{path}.aerodynamics.drag"
        for point in ("attachment", "center_of_buoyancy"):
            if getattr(body, point).x != 0.0:
                return f"{path}.{point}.x"
    return None


def refuse_glide(sys, what):
    """A clear error where an analysis of a free system takes only the vertical path."""
    name = glide_field(sys)
    if name is not None:
        raise CaseError(name, "given", f"none for {what} of a free system yet: it makes the "
                        "system fly a glide path, whose statics (sys.equilibrium()) and exact "
                        "roots (tc.roots, the paper's theory) are built but not this analysis "
                        "(drag-only bodies with their points on the vertical through the mass "
                        "centre fly the vertical path it takes)")


@dataclass(frozen=True)
class GlideLoads:
    """A body's loads at its trim on the path (forces in N in (x forward, Z up))."""

    force: np.ndarray  # aerodynamic force + buoyancy - weight: all but the line's pull
    lift: float
    drag: float
    pitching_moment: float  # about the mass centre, nose up
    angle_of_attack: float
    pitch: float  # above the horizontal: the path angle + the angle of attack
    weight: float
    buoyancy: float
    density: float


@dataclass(frozen=True, eq=False)
class GlideBody:
    """One body of a free system on a glide path: a rigid body with static curves, or a
    point body with a drag area."""

    body: object
    path: str
    gravity: float

    @property
    def name(self):
        return getattr(self.body, "name", "body")

    @property
    def is_rigid(self):
        return getattr(self.body, "is_rigid", True)

    @cached_property
    def curves(self):
        """(lift, drag, moment) as callables of alpha, tables' interpolants built once (None
        without curves)."""
        aero = self.body.aerodynamics if self.is_rigid else None
        if aero is None:
            return None
        return tuple(c._interpolant() if c.is_table else c
                     for c in (aero.lift, aero.drag, aero.pitching_moment))

    def loads(self, density, speed, gamma):
        """:class:`GlideLoads` at the fluid ``density``, flight speed and path angle."""
        b = self.body
        q, g = 0.5 * density * speed**2, self.gravity
        weight, buoyancy = b.mass * g, b.buoyancy_force(density, g)
        d = np.array([math.cos(gamma), math.sin(gamma)])
        up = np.array([-d[1], d[0]])
        alpha, lift, moment = 0.0, 0.0, 0.0
        drag = 0.0 if self.is_rigid else q * b.drag_area  # a point body's drag
        if self.is_rigid:
            alpha = self._trim(q, gamma, weight, buoyancy)
        if self.curves is not None:
            qs, (cl, cd, cm) = q * b.reference_area, self.curves
            lift, drag = qs * float(cl(alpha)), qs * float(cd(alpha))
            moment = qs * b.reference_length * float(cm(alpha))
        force = -drag * d + lift * up + np.array([0.0, buoyancy - weight])
        return GlideLoads(force, lift, drag, moment, alpha, gamma + alpha, weight, buoyancy,
                          density)

    def moment(self, alpha, q, gamma, weight, buoyancy):
        """Moment about the attachment [N m] (nose up) at the angles of attack ``alpha``
        (array): the aerodynamic moment, the aerodynamic force, buoyancy and weight."""
        b = self.body
        pitch = gamma + np.asarray(alpha, dtype=float)
        ex = np.array([np.cos(pitch), np.sin(pitch)])
        ez = np.array([np.sin(pitch), -np.cos(pitch)])  # body z (down) at the pitch
        r_a = b.attachment.x * ex + b.attachment.z * ez
        r_b = b.center_of_buoyancy.x * ex + b.center_of_buoyancy.z * ez
        total = (r_b[0] - r_a[0]) * buoyancy + r_a[0] * weight  # r x F = r_x F_Z - r_Z F_x
        if self.curves is not None:
            qs, (cl, cd, cm) = q * b.reference_area, self.curves
            lift, drag = qs * cl(alpha), qs * cd(alpha)
            fx = -drag * math.cos(gamma) - lift * math.sin(gamma)
            fz = -drag * math.sin(gamma) + lift * math.cos(gamma)
            total = total + qs * b.reference_length * cm(alpha) - (r_a[0] * fz - r_a[1] * fx)
        return total

    def _trim(self, q, gamma, weight, buoyancy):
        lo, hi = _pitch_range(self.body.aerodynamics)
        grid = np.linspace(lo, hi, _ALPHA_GRID)

        def moment(alpha):
            return self.moment(alpha, q, gamma, weight, buoyancy)

        b = self.body
        scale = (weight + buoyancy + q * (b.reference_area or 0.0)) * (
            abs(b.attachment.x) + abs(b.attachment.z) + abs(b.center_of_buoyancy.x)
            + abs(b.center_of_buoyancy.z) + (b.reference_length or 0.0))
        try:
            return _stable_root(moment, grid, moment(grid), scale)
        except EquilibriumError as err:
            raise EquilibriumError(
                f"no steady glide: the {self.path} {self.name!r} has no statically stable trim "
                f"at angles of attack from {math.degrees(lo):.1f} to {math.degrees(hi):.1f} "
                f"deg (its curves' range: a stall beyond it) on the path at "
                f"{math.degrees(gamma):.2f} deg: {err}") from None


class FreeLineProfile:
    """The line of a free system in its steady flight, from the lower body (``s = 0``) to the
    top body: the interface of the anchored :class:`tethercs.equilibrium.Profile`.

    Positions from the lower attachment: ``x`` forward along the path's horizontal, ``z`` up.
    ``kind`` is "vertical" (the straight line of drag-only bodies) or "glide".

    Attributes
    ----------
    s, x, z, tension, angle : ndarray
        On a grid of arc lengths [m, m, m, N, rad]; ``angle`` above the forward horizontal.
    """

    kind = ""
    note = ""
    _GRID = 201

    @property
    def length(self):
        return float(self._length)

    def cable_state(self, s):
        """Tension, angle, x and z at arc lengths ``s`` from the lower body [N, rad, m, m]."""
        s = np.asarray(s, dtype=float)
        if np.any(~np.isfinite(s)) or np.any(s < -1e-12 * self.length) \
                or np.any(s > self.length * (1 + 1e-12)):
            raise CaseError("s", s, f"arc lengths from 0 to {self.length:g} m")
        return self._state(np.clip(s, 0.0, self.length))

    def density_along(self, s):
        """Fluid density [kg/m^3] at the altitude of the line's point at ``s``."""
        z = self.cable_state(s)[3]
        return np.asarray(self._environment.density_at(self._altitude_bottom + z), float)

    def _grid(self, k):
        cached = self.__dict__.get("_on_grid")
        if cached is None:
            s = np.linspace(0.0, self.length, self._GRID)
            cached = (s,) + tuple(self.cable_state(s))
            object.__setattr__(self, "_on_grid", cached)
        return cached[k]

    s = property(lambda self: self._grid(0))
    tension = property(lambda self: self._grid(1))
    angle = property(lambda self: self._grid(2))
    x = property(lambda self: self._grid(3))
    z = property(lambda self: self._grid(4))

    def _summary(self):
        return (f"{self.kind} line, {self.length:.6g} m: tension {self.tension[0]:.6g} -> "
                f"{self.tension[-1]:.6g} N, elevation {math.degrees(self.angle[0]):.4g} -> "
                f"{math.degrees(self.angle[-1]):.4g} deg")

    def _table(self):
        return profile_table(self, "Line profile (forward x, up z from the lower body)")


@rich_display
@dataclass(frozen=True, eq=False)
class CurvedLine(FreeLineProfile):
    """The line's profile on a glide path: the line's equations integrated (dense output)."""

    _solution: object = field(repr=False)  # scipy OdeSolution of (T, phi, x, Z)
    _length: float
    _altitude_bottom: float
    _environment: object = field(repr=False)

    kind = "glide"
    note = "the line curves in the inclined stream (eq.profile: x, z, tension, angle)"

    def _state(self, s):
        return tuple(self._solution(s.ravel()).reshape((4,) + s.shape))

    def plot(self, eq, ax=None):
        from .plot import plot_glide_path

        return plot_glide_path(eq, ax=ax)


@dataclass(frozen=True, eq=False)
class GlideSolution:
    """What :func:`solve_glide` finds: the path, the line and each body's loads."""

    speed: float
    path_angle: float
    line: CurvedLine
    top: GlideLoads
    lower: GlideLoads
    bodies: tuple  # (GlideBody top, GlideBody lower)


class _Slack(Exception):
    pass


def _speed(log_speed):
    """The speed of the iteration's variable, kept finite where the iterates stray."""
    return math.exp(min(max(float(log_speed), -300.0), 300.0))


def solve_glide(sys):
    """The steady glide of a free system (see the module's text).

    Returns
    -------
    GlideSolution

    Raises
    ------
    EquilibriumError
        No steady flight, with its reason.
    CaseError
        Curves that follow the operating point (``aerodynamics_function``).
    """
    env = sys.environment
    top = GlideBody(sys.body, "body", env.gravity)
    lower = GlideBody(sys.lower_end.body, "lower body", env.gravity)
    if getattr(sys.body, "aerodynamics_function", None) is not None:
        raise CaseError("body.aerodynamics_function", "given", "none with lower_end.kind = "
                        "'free': give the static curves (body.aerodynamics)")
    problem = _GlideProblem(sys, top, lower)
    speed, gamma = problem.massless_guess()
    answer = root(problem.residual, [math.log(speed), gamma], method="hybr",
                  options=dict(xtol=1e-13, maxfev=_MAX_SHOTS))
    speed, gamma = _speed(answer.x[0]), math.remainder(float(answer.x[1]), 2.0 * math.pi)
    try:
        residual, line, top_loads, low_loads = problem.shoot(speed, gamma)
    except _Slack as slack:
        raise EquilibriumError(str(slack)) from None
    if not np.all(np.abs(residual) < 1e-9):
        trims = ", ".join(f"{b.name!r} {math.degrees(t.angle_of_attack):.2f} deg"
                          for b, t in zip((top, lower), (top_loads, low_loads)) if b.is_rigid)
        raise EquilibriumError(
            f"no steady glide: the force balance of the top body and the line is not met "
            f"(relative residual {np.max(np.abs(residual)):.3g} after {answer.nfev} "
            f"evaluations near {speed:.6g} m/s, {math.degrees(gamma):.3f} deg; trims "
            f"{trims or 'none'}): a lift the line and the other body cannot balance, or a "
            "trim that jumps between stable branches of the curves near the balance")
    return GlideSolution(speed, gamma, line, top_loads, low_loads, (top, lower))


@dataclass(frozen=True, eq=False)
class _GlideProblem:
    system: object
    top: GlideBody
    lower: GlideBody

    @property
    def bottom(self):
        return float(self.system.lower_end.altitude)

    def density(self, altitude):
        return float(self.system.environment.density_at(altitude))

    def force_scale(self):
        g, rho = self.system.environment.gravity, self.density(self.bottom)
        cable = self.system.cable
        return sum(b.body.mass * g + b.body.buoyancy_force(rho, g)
                   for b in (self.top, self.lower)) + abs(
            cable.weight_per_length(rho, g)) * float(cable.length)

    def massless_guess(self):
        """(V, gamma) where the bodies' aerodynamic forces balance the net static force of the
        whole system (the line's weight in it, its drag left out), by fixed-point iteration on
        the trims."""
        sys, g = self.system, self.system.environment.gravity
        length = float(sys.cable.length)
        rho_low, rho_top = self.density(self.bottom), self.density(self.bottom + length)
        net = sum(b.body.buoyancy_force(r, g) - b.body.mass * g
                  for b, r in ((self.top, rho_top), (self.lower, rho_low))) \
            - sys.cable.weight_per_length(rho_low, g) * length
        if abs(net) <= 1e-12 * self.force_scale():  # to rounding
            raise EquilibriumError(
                "no steady glide: the net static force of the system is zero, so it floats at "
                "rest in the fluid: no stream, and no path for its lift to act on")
        sign = math.copysign(1.0, net)
        drag, lift = self._coefficients(((self.top, rho_top), (self.lower, rho_low)))
        speed, gamma = None, None  # first from the curves at zero angle of attack
        for _ in range(_MAX_FIXED_POINT):
            if speed is not None:
                drag = lift = 0.0
                for body, rho in ((self.top, rho_top), (self.lower, rho_low)):
                    loads = body.loads(rho, speed, gamma)
                    drag, lift = drag + loads.drag / speed**2, lift + loads.lift / speed**2
            size = math.hypot(drag, lift)
            if not size > 0.0:
                raise EquilibriumError(
                    f"no steady flight: the net static force {net:.6g} N is not balanced by "
                    "any drag or lift (the bodies' curves and drag areas give none, or the "
                    "fluid has no density): the system accelerates without bound")
            new = (math.sqrt(abs(net) / size), math.atan2(sign * drag, -sign * lift))
            done = speed is not None and abs(new[0] - speed) < 1e-12 * new[0] \
                and abs(new[1] - gamma) < 1e-12
            speed, gamma = new
            if done:
                break
        return speed, gamma

    @staticmethod
    def _coefficients(bodies):
        """(drag, lift) per V^2 of the bodies' curves at zero angle of attack [N s^2/m^2]."""
        drag = lift = 0.0
        for body, rho in bodies:
            b = body.body
            if not body.is_rigid:
                drag += 0.5 * rho * b.drag_area
            elif b.aerodynamics is not None:
                drag += 0.5 * rho * b.reference_area * float(b.aerodynamics.drag(0.0))
                lift += 0.5 * rho * b.reference_area * float(b.aerodynamics.lift(0.0))
        return drag, lift

    def residual(self, x):
        """The shooting's residual at (log V, gamma), continued past a slack line (the
        iterates may cross it; the answer may not)."""
        return self.shoot(_speed(x[0]), x[1], taut=False)[0]

    def shoot(self, speed, gamma, taut=True):
        """The top body's unbalanced force (relative to the system's forces) after the line
        is integrated from the lower body's loads at (speed, gamma); ``taut``: raise
        :class:`_Slack` where the line would have to push."""
        env, cable = self.system.environment, self.system.cable
        length, bottom = float(cable.length), self.bottom
        low = self.lower.loads(self.density(bottom), speed, gamma)
        tension = float(np.hypot(*low.force))
        phi = math.atan2(-low.force[1], -low.force[0])
        if taut and not (tension > 0.0 and math.sin(phi) > 0.0):
            raise _Slack(
                f"no steady flight with a taut line: the lower body {self.lower.name!r} would "
                f"not hang from the line (its own loads, {low.force[1]:+.6g} N up, would need "
                "the line to push it or to pull it down): the line goes slack; make the lower "
                "body heavier for its drag and lift, or the top body the one that pulls")
        rhs = _line_rhs(cable, env, bottom, speed, gamma)

        def slack(s, y):
            return y[0]

        slack.terminal = True
        sol = solve_ivp(rhs, (0.0, length), [tension, phi, 0.0, 0.0], method="DOP853",
                        rtol=_RTOL, atol=1e-12 * max(tension, length, 1.0), dense_output=True,
                        events=slack)
        went_slack = sol.status != 0 or sol.y[0, -1] <= 0.0
        if went_slack and not taut:  # the pull is gone: the top body's own loads remain
            top = self.top.loads(self.density(bottom + sol.y[3, -1]), speed, gamma)
            return top.force / self.force_scale(), None, top, low
        if went_slack:
            raise _Slack(
                f"no steady flight with a taut line: the line's tension reaches zero "
                f"{sol.t[-1]:.6g} m above the lower body: the top body would not pull the "
                "line (it would fall behind the line and the lower body)")
        t_top, phi_top, _, z_top = sol.y[:, -1]
        top = self.top.loads(self.density(bottom + z_top), speed, gamma)
        pull = t_top * np.array([math.cos(phi_top), math.sin(phi_top)])
        line = CurvedLine(sol.sol, length, bottom, env)
        return (top.force - pull) / self.force_scale(), line, top, low


def _line_rhs(cable, env, bottom, speed, gamma):
    """The line's equations in the stream of the path (see the module's text)."""
    friction = cable.friction_length * cable.tangential_drag_coefficient
    normal = cable.diameter * cable.normal_drag_coefficient
    g = env.gravity

    def rhs(s, y):
        tension, phi, _, z = y
        rho = float(env.density_at(bottom + z))
        w, q = cable.weight_per_length(rho, g), 0.5 * rho * speed**2
        c, sn = math.cos(phi - gamma), math.sin(phi - gamma)
        return (w * math.sin(phi) + q * friction * c * abs(c),
                (w * math.cos(phi) - q * normal * sn * abs(sn)) / tension,
                math.cos(phi), math.sin(phi))

    return rhs
