"""Statics of a cable with bodies along it: the tension jumps and the cable kinks at each body.

The cable is integrated from the top body down, piece by piece. At a body along the cable the
force balance gives the lower cable's force from the upper one's,

    T- t- = T+ t+ + F,

with ``t`` the unit tangent away from the anchor (cable frame: X downwind, Z up) and ``F`` the
body's own loads (buoyancy, weight, drag; a rigid body's aerodynamic force). A rigid body also
trims: its pitch makes the moment about its mass centre of both cable forces, its buoyancy and
its aerodynamics vanish (decreasing through zero: statically stable), and the lower cable
starts at its lower attachment, displaced from the upper one by the body itself.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp

from .equilibrium import (ALONG_CABLE, _MAX_EVALUATIONS, _MAX_SHOOTING, _PROFILE_POINTS,
                          _SHOOTING_TOL, _SLACK, Equilibrium, Profile, _body_state, _CableLoads,
                          _check_wind_covers, _covering_fit, _DenseSolution, _next_top,
                          _stable_root, _Trim, meets_fluid_at_buoyancy)
from .errors import EquilibriumError

__all__ = ["BodyEquilibrium", "solve_with_bodies", "fluid_point", "fluid_height"]


@dataclass(frozen=True)
class BodyEquilibrium:
    """The equilibrium of one body along the cable (SI; angles in rad).

    Attributes
    ----------
    name : str
    position : float
        Arc length from the anchor [m] (a rigid body's lower attachment).
    tension_below, tension_above : float
        Tension of the cable below and above the body [N].
    angle_below, angle_above : float
        Elevation of the cable below and above the body [rad].
    x, z : float
        Downwind offset and height above the anchor of the lower attachment [m].
    x_upper, z_upper : float
        The same of the upper attachment (a point body's equal the lower).
    altitude : float
        Altitude of the lower attachment [m].
    pitch : float
        Trim pitch of a rigid body, nose up + [rad] (0 for a point body).
    lift, drag, buoyancy, weight, pitching_moment : float
        The body's loads at trim [N, N m] (a point body has drag only).
    density, dynamic_pressure, wind : float
        Fluid at the body [kg/m^3, Pa, m/s].
    """

    name: str
    position: float
    tension_below: float
    tension_above: float
    angle_below: float
    angle_above: float
    x: float
    z: float
    x_upper: float
    z_upper: float
    altitude: float
    pitch: float
    lift: float
    drag: float
    buoyancy: float
    weight: float
    pitching_moment: float
    density: float
    dynamic_pressure: float
    wind: float

    def shifted(self, origin, altitude_of):
        """The same with positions from the anchor ``origin`` (the integration's start is the
        top; the anchor is known at the end)."""
        x, z = self.x - origin[0], self.z - origin[1]
        return _replace(self, x=x, z=z, x_upper=self.x_upper - origin[0],
                        z_upper=self.z_upper - origin[1], altitude=float(altitude_of(z)))


def _replace(obj, **changes):
    return dataclasses.replace(obj, **changes)


# ---------------------------------------------------------------------------------------------
# The junctions' force balance
# ---------------------------------------------------------------------------------------------

def fluid_point(body, system):
    """Body-axis point (from the mass centre) where a rigid body along the cable meets the
    fluid (density, wind): its centre of buoyancy where the top body meets it at its own
    (:func:`tethercs.equilibrium.meets_fluid_at_buoyancy`: a hull's buoyancy is rho g over
    its volume, rho at the centroid in a linear gradient), else its upper attachment. The
    statics, the exact junction and the nonlinear model all take it here."""
    _, upper, buoy = body.points()
    return np.asarray(buoy if meets_fluid_at_buoyancy(system) else upper, dtype=float)


def fluid_height(body, state, system):
    """Height above the anchor [m] of a rigid body's :func:`fluid_point` in its equilibrium
    ``state`` (a :class:`BodyEquilibrium`)."""
    return _height_of(fluid_point(body, system), body, state.pitch, state.z_upper)


def _height_of(point, body, pitch, z_upper):
    """Height of a body-axis point at ``pitch``, its upper attachment at ``z_upper``."""
    c, s = math.cos(pitch), math.sin(pitch)
    upper = body.points()[1]
    # F's z (down) of a body-axis point (x, z) rotated by the pitch: -x sin + z cos
    return z_upper - ((-point[0] * s + point[2] * c) - (-upper[0] * s + upper[2] * c))


class _Fluid:
    """Density, wind and dynamic pressure at a height above the anchor."""

    def __init__(self, env, density, system):
        self.env, self.density, self.system = env, density, system

    def at(self, z):
        rho = float(self.density(z))
        speed = float(self.env.wind_at(z))
        return rho, speed, 0.5 * rho * speed**2


def _point_balance(body, state, fluid, gravity):
    """Lower cable state and the body's equilibrium from the upper state (T, phi, X, Z)."""
    tension, angle, x, z = state
    rho, speed, q = fluid.at(z)
    buoyancy, weight = body.buoyancy_force(rho, gravity), body.mass * gravity
    drag = q * body.drag_area
    fx = tension * math.cos(angle) + drag
    fz = tension * math.sin(angle) + buoyancy - weight
    below = (math.hypot(fx, fz), math.atan2(fz, fx), x, z)
    eq = BodyEquilibrium(*_floats(body.name, body.position, below[0], tension, below[1], angle,
                                  x, z, x, z, 0.0, 0.0, 0.0, drag, buoyancy, weight, 0.0, rho,
                                  q, speed))
    return below, eq


def _floats(name, *values):
    return (name, *(float(v) for v in values))


def _moment_arm(r, force):
    """The y-moment (nose up +) in F of ``force`` at ``r``: r_z F_x - r_x F_z."""
    return r[1] * force[0] - r[0] * force[1]


class _RigidTrim:
    """A rigid body along the cable: its static curves and mass on the top body's pitch grid."""

    def __init__(self, body, env):
        self.body = body
        self.trim = _Trim(SimpleNamespace(body=body.as_body("lower"), environment=env))
        lower, upper, buoy = body.points()
        self.points = tuple((p[0], p[2]) for p in (lower, upper, buoy))

    def rotated(self, theta):
        """Body-axis points (x, z) in F at pitch ``theta`` (arrays broadcast)."""
        c, s = np.cos(theta), np.sin(theta)
        return [(x * c + z * s, -x * s + z * c) for x, z in self.points]

    def moment(self, theta, upper_force, q, buoyancy):
        """Moment about the mass centre of everything at pitch ``theta`` [N m], and the
        lower cable's force on the body in F."""
        body, trim = self.body, self.trim
        cl, cd, cm = trim._coefficients(np.asarray(theta, dtype=float))
        qs = q * (body.reference_area or 0.0)
        qsb = qs * (body.reference_length or 0.0)
        aero = (-qs * cd, -qs * cl)
        lower_force = (-(upper_force[0] + aero[0]),
                       -(upper_force[1] + aero[1] + trim.weight - buoyancy))
        r_lower, r_upper, r_buoy = self.rotated(theta)
        total = (qsb * cm + _moment_arm(r_buoy, (0.0, -buoyancy))
                 + _moment_arm(r_upper, upper_force) + _moment_arm(r_lower, lower_force))
        return total, lower_force, (qs * cl, qs * cd, qsb * cm)


_FLUID_TRIMS = 8  # the fluid point's height settles to round-off in 3-4 trims


def _rigid_pitch(body, rigid, upper, q, buoyancy, tension):
    """The statically stable trim pitch of a rigid body along the cable."""
    grid = rigid.trim.grid
    values = rigid.moment(grid, upper, q, buoyancy)[0]
    scale = (tension + rigid.trim.weight + buoyancy + q * (body.reference_area or 0.0)) * max(
        sum(abs(a) for p in rigid.points for a in p) + (body.reference_length or 0.0), 1e-9)
    try:
        return _stable_root(lambda t: float(rigid.moment(t, upper, q, buoyancy)[0]), grid,
                            values, scale)
    except EquilibriumError as exc:
        raise EquilibriumError(f"no equilibrium of body {body.name!r} along the cable: "
                               + str(exc).removeprefix("no equilibrium: ")) from None


def _rigid_balance(body, rigid, state, fluid, gravity):
    """Lower cable state and the body's trim from the upper state (T, phi, X, Z).

    The body meets the fluid at :func:`fluid_point`, whose height follows the pitch: from the
    upper attachment's height a few trims settle it (the pitch hardly moves with the fluid)."""
    tension, angle, x, z = state
    upper = (-tension * math.cos(angle), -tension * math.sin(angle))  # in F: toward the top
    point, height = fluid_point(body, fluid.system), z
    for _ in range(_FLUID_TRIMS):
        rho, speed, q = fluid.at(height)
        buoyancy = body.buoyancy_force(rho, gravity)
        pitch = _rigid_pitch(body, rigid, upper, q, buoyancy, tension)
        moved, height = height, _height_of(point, body, pitch, z)
        if abs(height - moved) <= 1e-12 * (abs(z) + 1.0):
            break
    _, lower_force, (lift, drag, moment) = rigid.moment(pitch, upper, q, buoyancy)
    (lx, lz), (ux, uz), _ = rigid.rotated(pitch)
    # the lower attachment, from the upper one: F's (x, z) are (-X, -Z)
    xl, zl = x - (lx - ux), z - (lz - uz)
    below = (math.hypot(*lower_force), math.atan2(lower_force[1], lower_force[0]), xl, zl)
    eq = BodyEquilibrium(*_floats(body.name, body.position, below[0], tension, below[1], angle,
                                  xl, zl, x, z, 0.0, pitch, lift, drag, buoyancy,
                                  rigid.trim.weight, moment, rho, q, speed))
    return below, eq


# ---------------------------------------------------------------------------------------------
# The pieces of cable
# ---------------------------------------------------------------------------------------------

def _integrate_piece(sys, start, s_top, s_bottom, density, rtol, where):
    """Integrate the cable from ``s_top`` (state (T, phi, X, Z)) down to ``s_bottom``."""
    loads, env = _CableLoads.of(sys), sys.environment
    sin, cos = math.sin, math.cos
    wind, base = env.wind.scalar, env.anchor_height
    uniform = env.wind.is_uniform
    calls = iter(range(_MAX_EVALUATIONS))
    tension0, length = start[0], sys.cable.length

    def rhs(s, y):
        if next(calls, None) is None:
            raise EquilibriumError(
                f"no equilibrium found: the integration of the cable {where} needed more than "
                f"{_MAX_EVALUATIONS} evaluations")
        tension, angle, _, z = y.tolist()
        if uniform:
            return loads.slopes(tension, angle, density(z), sin, cos)
        return loads.slopes(tension, angle, density(z), sin, cos, wind(base + z)**2)

    def slack(s, y):
        return y[0] - _SLACK * tension0

    def ground(s, y):
        return sin(y[1])

    slack.terminal = ground.terminal = True
    scale = np.array([tension0, 1.0, length, length])
    run = solve_ivp(rhs, (s_top, s_bottom), list(start), method="DOP853", rtol=rtol,
                    atol=rtol * scale, dense_output=True, events=(slack, ground))
    if run.t_events[0].size:
        raise EquilibriumError(
            f"no equilibrium: the cable {where} is slack: its tension falls to zero at "
            f"s = {run.t_events[0][0]:.6g} m from the anchor")
    if run.t_events[1].size:
        raise EquilibriumError(
            f"no equilibrium: the cable {where} is blown down / on the ground at s = "
            f"{run.t_events[1][0]:.6g} m from the anchor (its elevation falls to zero)")
    if run.status != 0:
        raise EquilibriumError(f"no equilibrium: the cable integration failed: {run.message}")
    return run


def _check_below(eq):
    """The cable below a body must pull it down toward the anchor: a body heavier than the
    upward pull of the cable above it would leave the cable below slack (it cannot push)."""
    pull = eq.tension_above * math.sin(eq.angle_above)
    if not (eq.tension_below > _SLACK * max(eq.tension_above, 1e-300)
            and math.sin(eq.angle_below) > 0.0):
        raise EquilibriumError(
            f"no equilibrium: the cable below body {eq.name!r} would be slack: the body's net "
            f"weight {eq.weight - eq.buoyancy - eq.lift:.6g} N is not less than the upward pull "
            f"{pull:.6g} N of the cable above it (the cable below would have to push, at "
            f"elevation {math.degrees(eq.angle_below):.3f} deg)")


class _Run:
    """One pass down the cable: the pieces' solutions and the bodies' equilibria."""

    def __init__(self, sys, top_body, top, density, rtol, trims):
        env, length = sys.environment, sys.cable.length
        fluid = _Fluid(env, density, sys)
        state = (math.hypot(top_body.drag, top_body.net_lift),
                 math.atan2(top_body.net_lift, top_body.drag), 0.0, top)
        self.pieces, self.bodies = [], []
        bodies = sys.cable.bodies
        edges = [length] + [b.position for b in reversed(bodies)] + [0.0]
        above = "below the top body"
        for k, (hi, lo) in enumerate(zip(edges[:-1], edges[1:])):
            run = _integrate_piece(sys, state, hi, lo, density, rtol, above)
            self.pieces.append((lo, hi, run))
            state = tuple(run.y[:, -1])
            if k < len(bodies):
                body = bodies[len(bodies) - 1 - k]
                state, eq = _balance(body, state, fluid, env.gravity, trims)
                _check_below(eq)
                self.bodies.append(eq)
                above = f"below body {body.name!r}"
        self.pieces.reverse()
        self.bodies.reverse()
        self.anchor = state

    @property
    def miss(self):
        return self.anchor[3]


def _dense(sol):
    """A piece's solution at many arc lengths in one pass (scipy's OdeSolution loops)."""
    return _DenseSolution(sol.interpolants) if hasattr(sol, "interpolants") else sol


def _balance(body, state, fluid, gravity, trims):
    if body.is_rigid:
        if body.name not in trims:
            trims[body.name] = _RigidTrim(body, fluid.env)
        return _rigid_balance(body, trims[body.name], state, fluid, gravity)
    return _point_balance(body, state, fluid, gravity)


class _PiecewiseState:
    """The profile's state (T, phi, X, Z) at any arc length, piece by piece (a body's own
    station belongs to the piece above it)."""

    def __init__(self, pieces):
        self.starts = np.array([lo for lo, _, _ in pieces])
        self.solutions = [_dense(run.sol) for _, _, run in pieces]

    def __call__(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        index = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0,
                        len(self.solutions) - 1)
        out = np.zeros((4, s.size))
        for k, sol in enumerate(self.solutions):
            pick = index == k
            if np.any(pick):
                out[:, pick] = np.asarray(sol(s[pick])).reshape(4, -1)
        return out


def solve_with_bodies(sys, rtol):
    """The equilibrium of a system with bodies along its cable (see the module docstring).

    Shoots on the top height, as the single-body statics do, when the density or the wind
    depends on height.
    """
    env, length = sys.environment, sys.cable.length
    trim, trims = _Trim(sys), {}
    constant = env.fluid == "constant" and env.wind.is_uniform

    def exact(z):
        return float(env.density_at(env.altitude_of(z)))

    if constant:
        density = exact
        top_body = _body_state(env, trim, 0.0)
        return _result(sys, top_body, _Run(sys, top_body, 0.0, density, rtol, trims), 1)
    top_body = _body_state(env, trim, 0.0)
    top = length * math.sin(math.atan2(top_body.net_lift, top_body.drag))
    history, fit = [], None
    reach = 0.05 * length + sum(_size(b) for b in sys.cable.bodies)  # beyond the cable
    for iteration in range(1, _MAX_SHOOTING + 1):
        top_body = _body_state(env, trim, top)
        fit = _covering_fit(env, fit, top - length, top, reach)
        run = _Run(sys, top_body, top, fit._call, rtol, trims)
        if abs(run.miss) < max(_SHOOTING_TOL, 100 * rtol) * length:
            return _result(sys, top_body, run, iteration)
        history.append((top, run.miss))
        top = _next_top(history)
    raise EquilibriumError(
        f"no equilibrium found: the top height did not converge in {_MAX_SHOOTING} shooting "
        f"iterations (last miss at the anchor {history[-1][1]:.3g} m)")


def _size(body):
    """How far a rigid body reaches beyond its lower attachment [m] (0 for a point)."""
    if not body.is_rigid:
        return 0.0
    return sum(float(np.abs(p).sum()) for p in body.points()) + (body.reference_length or 0.0)


def _profile_grid(run):
    """Arc lengths of the profile: each piece sampled to its ends (a body's station twice)."""
    length = run.pieces[-1][1]
    parts = []
    for lo, hi, _ in run.pieces:
        n = max(9, int(round(_PROFILE_POINTS * (hi - lo) / length)))
        parts.append(np.linspace(lo, hi, n))
    return parts


def _result(sys, body, run, iterations):
    env, length = sys.environment, sys.cable.length
    anchor = run.anchor
    origin = (float(anchor[2]), float(anchor[3]))
    state = _PiecewiseState(run.pieces)
    parts = [np.asarray(run_.sol(s)) for s, (_, _, run_) in zip(_profile_grid(run), run.pieces)]
    s = np.concatenate(_profile_grid(run))
    tension, angle, x, z = np.concatenate(parts, axis=1)
    arrays = [s, x - origin[0], z - origin[1], tension, angle]
    for a in arrays:
        a.flags.writeable = False
    profile = Profile(*arrays, _state=state, _origin=origin, _density=env.density_at,
                      _ground_altitude=float(env.altitude_of(0.0)), _wind=env.wind_at)
    top = run.pieces[-1][2]
    height = float(top.y[3, 0] - origin[1])
    _check_wind_covers(env, float(np.min(profile.z)), height)
    bodies = tuple(b.shifted(origin, env.altitude_of) for b in run.bodies)
    _check_ground(bodies, profile, length)
    return Equilibrium(
        system=sys, tension_top=float(top.y[0, 0]), tension_anchor=float(anchor[0]),
        angle_top=float(top.y[1, 0]), angle_anchor=float(anchor[1]), height=height,
        altitude=float(env.altitude_of(height)), offset=float(-origin[0]),
        trim_pitch=body.pitch, angle_of_attack=body.pitch, lift=body.lift, drag=body.drag,
        buoyancy=body.buoyancy, weight=body.weight, pitching_moment=body.moment,
        density=body.density, dynamic_pressure=body.dynamic_pressure, iterations=iterations,
        profile=profile, wind_at_body=body.speed, mass_properties=body.mass_properties,
        aerodynamics=body.aerodynamics, bodies=bodies, fluid_height=height + body.rise)


def _check_ground(bodies, profile, length):
    """No body and no piece of cable below the anchor's level (the ground)."""
    for b in bodies:
        if min(b.z, b.z_upper) < -1e-9 * length:
            raise EquilibriumError(
                f"no equilibrium: body {b.name!r} along the cable would be "
                f"{-min(b.z, b.z_upper):.6g} m below the anchor (on the ground)")
    if np.min(profile.z) < -1e-9 * length:
        raise EquilibriumError(
            f"no equilibrium: the cable is on the ground: it dips {-np.min(profile.z):.6g} m "
            "below the anchor")


ALONG_CABLE["solve"] = solve_with_bodies
