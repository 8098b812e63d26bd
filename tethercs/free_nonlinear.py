"""The nonlinear lumped-mass model of a free system, simulated in the moving frame.

In steady flight the frame moving with the system is inertial and the fluid streams through it
at the flight speed: this model lives in that frame (its density frozen at the altitude of
each point when the flight was steady), in the vertical plane of the flight (x forward along
the path's horizontal, z up; on the vertical path the top body's x-z plane: a vertical stream
makes every vertical plane alike). The line is ``N`` elastic links (stiff: ``stretch`` is the
strain at the largest tension), the nodes carry the line's mass and each link's added mass
across it (none along it: a line moving along itself carries no fluid), each link Hoerner's
loads in its own relative velocity (cross-flow drag
``rho d K |V_n| V_n / 2``, skin friction ``rho d_t C_a0 |V_t| V_t / 2``) and its weight in the
fluid. A point lower body is node 0 (its drag ``rho A |V| V / 2``, weight, buoyancy); a rigid
one (``inertia`` and ``attachment``: a gondola with its pitch, the payload's pointing) is a
body like the top one, node 0 at its attachment. The rigid bodies (:class:`_RigidEnd`, one
type for both ends) carry the line's half link at their attachment, their buoyancy at the
centre of buoyancy and their weight at their own mass centre, and one of two aerodynamic
loads (a type behind one interface):

* on the vertical path (:class:`_DragAtBuoyancy`) drag-only bodies: the drag along the
  relative velocity of the centre of buoyancy, as in the linear model;
* on a glide path (:class:`_StaticCurves`) the static curves of :mod:`tethercs.free_glide`:
  lift, drag and the moment about the mass centre at the angle of attack of the mass centre's
  own relative velocity (the body's x-axis against it), the lift normal to it.

The path is the other variant (:class:`_VerticalPath`, :class:`_GlidePath`): the vertical
path's steady state is the lumped model's closed form (sums over links in place of the
integrals); a glide path's is found by Newton's method on the lumped model's own equations,
its speed and path angle unknowns beside the positions, from the exact glide statics. Either
way the model rests exactly in its steady state (its terminal speed differs from the exact one
by the midpoint rule's error, ``N^-2``).

The equations take complex states: :meth:`FreeFlightModel.jacobians` differentiates them by
the complex step (exact to round-off, where a difference quotient of the stiff links' tension
would swamp the line's transverse stiffness).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError, EquilibriumError
from .free_glide import glide_field
from .free_statics import _Loads, _lower_loads, _top_loads, free_equilibrium

__all__ = ["FreeFlightModel", "free_nonlinear_system"]

_STEP = 1e-30  # the complex step
_NEWTON = 40  # most Newton steps on the glide's lumped statics
_PASSES = 4  # Newton solves, each with the rest lengths of the last one's tensions
_SOLVE_STRETCH = 1e-5  # the links' strain while the glide's lumped statics are solved


# -- complex-step-safe elementary functions -----------------------------------------------------

def _norm(v):
    """Euclidean norm over the last axis (analytic: no complex modulus)."""
    return np.sqrt(np.sum(v * v, axis=-1))


def _signed_square(x):
    """``|x| x``, analytic in the imaginary part."""
    return x * x * np.sign(np.real(x))


def _angle(y, x):
    """``atan2(y, x)`` with the first-order imaginary part of a complex step."""
    if not (np.iscomplexobj(y) or np.iscomplexobj(x)):
        return np.arctan2(y, x)
    yr, xr = np.real(y), np.real(x)
    return np.arctan2(yr, xr) + 1j * (xr * np.imag(y) - yr * np.imag(x)) / (xr * xr + yr * yr)


def _curve(curve, alpha):
    """A static curve at ``alpha`` (a table's interpolant or the polynomial), its slope
    carrying a complex step."""
    if np.iscomplexobj(alpha):
        return curve(alpha.real) + 1j * alpha.imag * curve.slope(alpha.real)
    return curve(alpha)


def _cross(r, f):
    """The moment (counterclockwise, x forward and z up: nose up) of ``f`` at arm ``r``."""
    return r[0] * f[1] - r[1] * f[0]


# -- the rigid bodies' aerodynamic loads --------------------------------------------------------

class _DragAtBuoyancy:
    """A drag-only body (the vertical path): its drag ``rho C_D A |V| V / 2`` along the
    relative velocity of its centre of buoyancy, no moment of its own."""

    def __init__(self, drag_area, density):
        self.drag_area, self.density = drag_area, density

    def loads(self, end, q, v, stream):
        """(point, force, moment about the body's mass centre)."""
        B, dB = end.point(q, end.r_buoy)
        rel = stream - (v[:2] + dB * v[2])
        return B, 0.5 * self.density * self.drag_area * _norm(rel) * rel, 0.0


class _StaticCurves:
    """A body's static curves (a glide path): lift, drag and the moment about the mass centre,
    ``q S (C_L, C_D)`` and ``q S b C_m``, at the angle of attack of the mass centre's own
    relative velocity (the body's x-axis against its motion through the fluid), exactly the
    curves :mod:`tethercs.free_glide` trims on; no curves, no aerodynamic load."""

    def __init__(self, body, density):
        aero = body.aerodynamics
        self.curves = None if aero is None else (aero.lift, aero.drag, aero.pitching_moment)
        self.area, self.chord = body.reference_area or 0.0, body.reference_length or 0.0
        self.density = density

    def loads(self, end, q, v, stream):
        C, dC = end.point(q, np.zeros(2))
        if self.curves is None:
            return C, np.zeros(2), 0.0
        through = v[:2] + dC * v[2] - stream  # the mass centre's velocity through the fluid
        speed2 = through @ through
        flight = _angle(through[1], through[0])
        alpha = q[2] - flight
        alpha = alpha - 2.0 * math.pi * round(float(np.real(alpha)) / (2.0 * math.pi))
        cl, cd, cm = (_curve(c, alpha) for c in self.curves)
        qs = 0.5 * self.density * speed2 * self.area
        along = through / np.sqrt(speed2)
        normal = np.array([-along[1], along[0]])
        return C, qs * (cl * normal - cd * along), qs * self.chord * cm


class _RigidEnd:
    """A rigid body at an end of the line, carrying the line's half link at its attachment:
    mass, mass centre (from its own, body axes), pitch inertia about the combined centre, its
    buoyancy at the centre of buoyancy, its weight at its own mass centre and its aerodynamic
    loads (``aero``: :class:`_DragAtBuoyancy` or :class:`_StaticCurves`)."""

    def __init__(self, body, half_link, aero, buoyancy, gravity):
        self.body, self.aero, self.buoyancy = body, aero, buoyancy
        self.r_attach = np.array([body.attachment.x, body.attachment.z])
        self.r_buoy = np.array([body.center_of_buoyancy.x, body.center_of_buoyancy.z])
        self.mass = body.mass + half_link
        self.r_centre = half_link * self.r_attach / self.mass
        self.inertia = (body.inertia.yy + body.mass * self.r_centre @ self.r_centre
                        + half_link * np.sum((self.r_attach - self.r_centre)**2))
        self.weight = body.mass * gravity

    def point(self, q, r):
        """World position (x, z up) of the body point ``r`` (from the body's own mass centre,
        body axes x forward, z down) at ``q = (X, Z, theta)``, and its derivative with
        respect to theta."""
        X, Z, theta = q
        p = r - self.r_centre
        c, s = np.cos(theta), np.sin(theta)
        return (np.array([X + p[0] * c + p[1] * s, Z + p[0] * s - p[1] * c]),
                np.array([-p[0] * s + p[1] * c, p[0] * c + p[1] * s]))

    def placed(self, attachment, theta):
        """``(X, Z, theta)`` with the attachment at ``attachment`` and the pitch ``theta``."""
        A, _ = self.point(np.array([0.0, 0.0, theta]), self.r_attach)
        return np.array([attachment[0] - A[0], attachment[1] - A[1], theta])

    def arm(self):
        """The farthest of the body's points from the combined centre [m] (at least 1 m)."""
        return max(1.0, *(float(_norm(r - self.r_centre)) for r in (
            self.r_attach, self.r_buoy, np.zeros(2))))

    def mass_matrix(self, q, added):
        """The 3 x 3 mass matrix on ``(X, Z, theta)`` with ``added`` (2 x 2) at the
        attachment (the half link's added mass across the link), and the attachment's
        Jacobian."""
        _, dA = self.point(q, self.r_attach)
        J = np.array([[1.0, 0.0, dA[0]], [0.0, 1.0, dA[1]]], dtype=dA.dtype)
        return np.diag([self.mass, self.mass, self.inertia]) + J.T @ added @ J, J

    def accelerations(self, q, v, line_force, inputs, stream, added):
        """(X'', Z'', theta'') under the line's force at the attachment and ``inputs``
        (F_x, F_z, M_y at the body's own mass centre), with the added mass ``added`` at the
        attachment (its centripetal acceleration ``-(A - X) theta'^2`` included)."""
        A, _ = self.point(q, self.r_attach)
        B, _ = self.point(q, self.r_buoy)
        C, _ = self.point(q, np.zeros(2))
        P, aero, aero_moment = self.aero.loads(self, q, v, stream)
        loads = ((A, line_force), (B, np.array([0.0, self.buoyancy])),
                 (C, np.array([inputs[0], inputs[1] - self.weight])), (P, aero))
        centre = q[:2]
        moment = inputs[2] + aero_moment + sum(_cross(r - centre, f) for r, f in loads)
        force = sum(f for _, f in loads)
        M, J = self.mass_matrix(q, added)
        turning = J.T @ (added @ ((A - centre) * v[2] * v[2]))
        return np.linalg.solve(M, np.concatenate([force, [moment]]) + turning)

    def outputs(self, q):
        """The body's own mass centre (x, z) and the attachment (x, z)."""
        return self.point(q, np.zeros(2))[0], self.point(q, self.r_attach)[0]


# -- the two paths ------------------------------------------------------------------------------

class _VerticalPath:
    """Drag-only bodies: the vertical path, its lumped steady state in closed form."""

    kind = "vertical"

    def __init__(self, sys, n):
        env, L = sys.environment, float(sys.cable.length)
        bottom = float(sys.lower_end.altitude)
        self.rho_links = env.density_at(bottom + (np.arange(n) + 0.5) * L / n)
        self.rho_low = float(env.density_at(bottom))
        self.rho_top = float(env.density_at(bottom + L))
        self.top, self.lower = _top_loads(sys), _lower_loads(sys)

    def aerodynamics(self, body, loads, density):
        return _DragAtBuoyancy(loads.drag_area, density)

    @staticmethod
    def direction(path_angle):
        """The flight's direction: up or down, exactly."""
        return np.array([0.0, math.copysign(1.0, path_angle)])

    def steady_flight(self, model):
        """Speed, path angle and link tensions of the lumped steady state."""
        g, h, top, low = model.gravity, model.h, self.top, self.lower
        net = (top.buoyancy_force(self.rho_top, g) + low.buoyancy_force(self.rho_low, g)
               - (top.mass + low.mass) * g - model.weight.sum() * h)
        per_u2 = (0.5 * self.rho_top * top.drag_area + 0.5 * self.rho_low * low.drag_area
                  + model.skin.sum() * h)
        if not per_u2 > 0:
            raise EquilibriumError("no steady flight: nothing has drag")
        sign = 1.0 if net >= 0 else -1.0
        speed = math.sqrt(abs(net) / per_u2)
        load = (model.weight + sign * model.skin * speed**2) * h  # per link, down
        bottom_pull = (low.mass * g - low.buoyancy_force(self.rho_low, g)
                       + sign * 0.5 * self.rho_low * low.drag_area * speed**2)
        return speed, math.copysign(0.5 * math.pi, sign), bottom_pull + np.cumsum(load) \
            - 0.5 * load

    def rest_state(self, model):
        """The state at rest in the steady flight (the straight vertical line)."""
        m = model.nodes
        x = np.zeros(model.state_size)
        x[m:2 * m] = np.arange(model.first, model.n) * model.h
        x[2 * m:2 * m + 3] = model.top_body.placed((0.0, model.length), 0.0)
        if model.foot is not None:
            x[2 * m + 3:2 * m + 6] = model.foot.placed((0.0, 0.0), 0.0)
        return x


class _GlidePath:
    """Bodies with lift: a glide path, its lumped steady state by Newton's method from the
    exact statics (:func:`tethercs.free_glide.solve_glide`)."""

    kind = "glide"

    def __init__(self, sys, n):
        for body, path in ((sys.body, "body"), (sys.lower_end.body, "lower_end.body")):
            for name in ("derivatives", "derivative_table", "derivative_function",
                         "aerodynamics_function"):
                if getattr(body, name, None) is not None:
                    raise CaseError(f"{path}.{name}", "given", "none on a glide path for the "
                                    "nonlinear and lumped models: they fly the static curves "
                                    "(body.aerodynamics); rate and acceleration derivatives "
                                    "are not built")
        self.eq = eq = free_equilibrium(sys)
        L = float(sys.cable.length)
        self.rho_links = np.asarray(eq.density_at((np.arange(n) + 0.5) * L / n), float)
        self.rho_top, self.rho_low = eq.bodies[0].density, eq.bodies[1].density
        low = sys.lower_end.body
        self.top = _Loads("body", sys.body.mass, 0.0, sys.body.buoyancy_force)
        self.lower = _Loads(low.name, low.mass, 0.0 if low.is_rigid else low.drag_area,
                            low.buoyancy_force)

    def aerodynamics(self, body, loads, density):
        return _StaticCurves(body, density)

    @staticmethod
    def direction(path_angle):
        """The flight's direction ``d = (cos gamma, sin gamma)``."""
        return np.array([math.cos(path_angle), math.sin(path_angle)])

    def steady_flight(self, model):
        """The exact statics' speed, path angle and tensions at the links' midpoints: the
        start of :meth:`rest_state`'s Newton iteration."""
        mid = (np.arange(model.n) + 0.5) * model.h
        return self.eq.stream_speed, self.eq.path_angle, self.eq.tension_at(mid)

    def rest_state(self, model):
        """The lumped steady state: positions, speed and path angle where every acceleration
        vanishes with the lower attachment at the origin (Newton's method, its Jacobian by
        the complex step), the links' rest lengths then reset to the found tensions so that
        each link is ``h`` long at rest, until they no longer change.

        The links are first as soft as a strain of ``_SOLVE_STRETCH``: at rest each link is
        ``h`` long whatever its stiffness, so the state is the same, and Newton's steps on
        the stiff links' equations would lose the soft ones' to round-off; the model's
        stiffness then takes over with the rest lengths that keep the found tensions.
        """
        stiffness = model.stiffness
        model.stiffness = min(stiffness, float(np.max(model.tension)) / _SOLVE_STRETCH)
        model.set_tension(model.tension)
        unknowns = np.concatenate([self._start(model), [math.log(model.speed),
                                                        model.path_angle]])
        for last in range(_PASSES)[::-1]:
            unknowns = self._newton(model, unknowns)
            state = np.concatenate([unknowns[:-2], np.zeros(model.coordinates)])
            pulls = model.link_pulls(state)
            if last == 0 or np.max(np.abs(pulls - model.tension)) < 1e-13 * np.max(pulls):
                break
            model.set_tension(pulls)
        model.speed, model.path_angle = math.exp(unknowns[-2]), float(unknowns[-1])
        model.stiffness = stiffness
        model.set_tension(pulls, model.link_lengths(state))
        return state

    def _start(self, model):
        """Positions on the exact profile: each link ``h`` long along the profile's chord
        from ``s = j h`` to ``(j + 1) h`` (its tension then the exact one: a point on the
        curve instead would shorten the link by ``kappa^2 h^3 / 24``, far more than its
        stretch), the bodies trimmed."""
        s = np.arange(model.n + 1) * model.h
        _, _, x, z = (np.asarray(v, float) for v in self.eq.profile.cable_state(s))
        chords = np.diff(np.column_stack([x, z]), axis=0)
        chords *= model.h / _norm(chords)[:, None]
        nodes = np.vstack([np.zeros(2), np.cumsum(chords, axis=0)])
        free = nodes[model.first:model.n]
        q = [free[:, 0], free[:, 1],
             model.top_body.placed(nodes[-1], self.eq.bodies[0].trim_pitch)]
        if model.foot is not None:
            q.append(model.foot.placed((0.0, 0.0), self.eq.bodies[1].trim_pitch))
        return np.concatenate(q)

    def _residual(self, model, unknowns):
        """Accelerations times the coordinates' masses (over the system's forces) and the
        lower attachment's position (over the line's length)."""
        size = model.coordinates
        speed, gamma = np.exp(unknowns[-2]), unknowns[-1]
        stream = -speed * np.array([np.cos(gamma), np.sin(gamma)])
        state = np.concatenate([unknowns[:-2], np.zeros(size, dtype=unknowns.dtype)])
        acc = model.derivative(state, np.zeros(model.input_size), stream)[size:]
        return np.concatenate([acc * model.coordinate_masses / model.force_scale,
                               model.lower_attachment(state) / model.length])

    def _newton(self, model, unknowns):
        # the round-off of a stiff link's tension: EA times the rounding of its strain, the
        # positions' rounding over the link's length
        floor = 1e-9 + 10.0 * np.finfo(float).eps * model.stiffness * model.n \
            / model.force_scale
        best, J = np.inf, None
        for _ in range(_NEWTON):
            residual = self._residual(model, unknowns)
            size = float(np.max(np.abs(residual)))
            if size == 0.0 or (size > 0.5 * best and size < floor):  # at round-off
                break
            if J is None or size > 1e-3 * best:  # kept while it converges fast
                J = _complex_step(lambda p: self._residual(model, p), unknowns)
            best = min(best, size)
            step = np.linalg.solve(J, residual)
            for _ in range(30):  # halved while it makes the residual worse
                trial = unknowns - step
                if np.max(np.abs(self._residual(model, trial))) < max(size, floor):
                    break
                step = 0.5 * step
            unknowns = trial
        if not size < floor:
            raise EquilibriumError(
                f"no steady glide of the lumped model with {model.n} links: Newton's method "
                f"from the exact statics stopped at a relative residual {size:.3g} (the exact "
                "glide exists; with so few links the lumped one may not: take more)")
        return unknowns


def _complex_step(function, x):
    """The Jacobian of ``function`` at ``x`` by the complex step (exact to round-off)."""
    columns = []
    for j in range(x.size):
        shifted = x.astype(complex)
        shifted[j] += 1j * _STEP
        columns.append(np.imag(function(shifted)) / _STEP)
    return np.column_stack(columns)


# -- the model ---------------------------------------------------------------------------------

class FreeFlightModel:
    """The free system's lumped-mass model in the moving frame (see the module's text).

    State: the line's free nodes' forward positions, then their heights (from the lower
    body's steady position), the top body's mass centre (with the last half link) ``X, Z``
    and pitch ``theta``, a rigid lower body's ``X, Z, theta`` (with the first half link; node
    0 is then its attachment), and their rates. A point lower body is node 0. Inputs
    ``F_x, F_z, M_y`` on the top body (at its own mass centre) and ``<lower>_F_x,
    <lower>_F_z`` (and a rigid one's ``<lower>_M_y``) on the lower body.

    Attributes
    ----------
    speed, path_angle : float
        The lumped steady flight's speed [m/s] and path angle above the horizontal [rad].
    kind : str
        ``"vertical"`` or ``"glide"``.
    """

    def __init__(self, sys, elements=20, stretch=1e-6, axial_damping=1.0):
        if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) \
                or not 2 <= elements <= 2000:
            raise CaseError("elements", elements, "an integer from 2 to 2000")
        if not (isinstance(stretch, float) and 1e-9 <= stretch <= 1e-2):
            raise CaseError("stretch", stretch, "a strain from 1e-9 to 1e-2")
        if isinstance(axial_damping, bool) or not isinstance(axial_damping, (int, float)) \
                or not 0.0 <= axial_damping <= 100.0:
            raise CaseError("axial_damping", axial_damping, "a damping ratio from 0 to 100")
        self.system, self.n = sys, int(elements)
        self.stretch, self.axial_damping = stretch, float(axial_damping)
        self.path = (_GlidePath if glide_field(sys) is not None else _VerticalPath)(sys, self.n)
        self.kind = self.path.kind
        self._line()
        self.speed, self.path_angle, tension = self.path.steady_flight(self)
        if not np.all(tension > 0):
            raise EquilibriumError("no steady flight with a taut line (the lumped model's "
                                   "tension is not positive)")
        self.stiffness = float(tension.max()) / stretch  # EA
        self.set_tension(tension)
        self._bodies()
        self._rest = self.path.rest_state(self)

    # -- set-up --------------------------------------------------------------------------

    def _line(self):
        sys, n, path = self.system, self.n, self.path
        cable = sys.cable
        self.gravity, self.length = sys.environment.gravity, float(cable.length)
        self.h = self.length / n
        self.rho_links, self.rho_low, self.rho_top = path.rho_links, path.rho_low, path.rho_top
        self.weight = cable.weight_per_length(self.rho_links, self.gravity)  # per length
        self.mass = np.full(self.n, cable.mass_per_length * self.h)  # per link, its own
        self.added = cable.virtual_mass_per_length(self.rho_links) * self.h - self.mass
        self.skin = 0.5 * self.rho_links * cable.friction_length \
            * cable.tangential_drag_coefficient  # per length per U^2
        self.cross = 0.5 * self.rho_links * cable.diameter * cable.normal_drag_coefficient

    def set_tension(self, tension, lengths=None):
        """Rest lengths that make each link ``h`` long (or ``lengths``) under ``tension``, and
        the strain-rate damping of each link's axial mode (no load at rest, none on a motion
        across the link to first order): what keeps the stiff links integrable."""
        self.tension = np.asarray(tension, float)
        self.rest = (self.h if lengths is None else lengths) / (
            1.0 + self.tension / self.stiffness)
        self.axial = 2.0 * self.axial_damping * np.sqrt(self.stiffness / self.rest * self.mass)

    def _bodies(self):
        """The top body and a rigid lower body with their half links; the free nodes'
        masses (a point lower body's node 0 with its mass and added mass)."""
        sys, g, path = self.system, self.gravity, self.path
        self.top, self.lower = path.top, path.lower
        half = 0.5 * self.mass  # a body carries its half link's own mass
        self.top_body = _RigidEnd(sys.body, half[-1],
                                  path.aerodynamics(sys.body, self.top, self.rho_top),
                                  self.top.buoyancy_force(self.rho_top, g), g)
        low = sys.lower_end.body
        self.foot = (_RigidEnd(low, half[0],
                               path.aerodynamics(low, self.lower, self.rho_low),
                               self.lower.buoyancy_force(self.rho_low, g), g)
                     if low.is_rigid else None)
        node = np.zeros(self.n)
        node[1:] = 0.5 * (self.mass[:-1] + self.mass[1:])
        node[0] = self.lower.mass + getattr(low, "added_mass", 0.0) + 0.5 * self.mass[0]
        self.first = 0 if self.foot is None else 1  # the first free node
        self.node_mass = node[self.first:]  # isotropic; the links' added mass across them

    def _added_masses(self, t):
        """The 2 x 2 added masses at the nodes 0..n with the links' unit vectors ``t``: half
        of each adjacent link's added mass across that link (a line moving along itself
        carries no fluid)."""
        across = np.eye(2) - t[:, :, None] * t[:, None, :]
        half = 0.5 * self.added[:, None, None] * across
        blocks = np.zeros((self.n + 1, 2, 2), dtype=t.dtype)
        blocks[:-1] += half
        blocks[1:] += half
        return blocks

    def _node_masses(self, added):
        """Each free node's 2 x 2 mass matrix: its own (and a point lower body's) isotropic
        mass and its added mass (:meth:`_added_masses`)."""
        return added[self.first:self.n] + self.node_mass[:, None, None] * np.eye(2)

    # -- geometry and loads -------------------------------------------------------------

    @property
    def nodes(self):
        """Free nodes of the line (a rigid lower body's attachment is not one)."""
        return self.n - self.first

    @property
    def coordinates(self):
        return 2 * self.nodes + 3 + (3 if self.foot is not None else 0)

    @property
    def state_size(self):
        return 2 * self.coordinates

    @property
    def input_size(self):
        return 6 if self.foot is not None else 5

    @property
    def stream(self):
        """The fluid's velocity in the moving frame, ``-V d`` [m/s]."""
        return -self.speed * self.path.direction(self.path_angle)

    @property
    def coordinate_masses(self):
        """Each coordinate's mass (the nodes' isotropic, the bodies' masses and pitch
        inertias): the scale of its force."""
        bodies = [b for b in (self.top_body, self.foot) if b is not None]
        return np.concatenate([self.node_mass, self.node_mass] + [
            [b.mass, b.mass, b.inertia] for b in bodies])

    def mass_matrix(self):
        """The coordinates' mass matrix at the steady flight: the free nodes' 2 x 2 blocks
        (forward and up), the bodies' 3 x 3 (their masses, pitch inertias and the added mass
        of their half links)."""
        m, x = self.nodes, self.steady_state()
        added = self._added_masses(self._links(*self._line_nodes(x))[0])
        (_, _), (top_q, _), (foot_q, _) = self._split(x)
        M = np.zeros((self.coordinates, self.coordinates))
        blocks = self._node_masses(added)
        j = np.arange(m)
        for a in range(2):
            for b in range(2):
                M[a * m + j, b * m + j] = blocks[:, a, b]
        M[2 * m:2 * m + 3, 2 * m:2 * m + 3] = self.top_body.mass_matrix(top_q, added[-1])[0]
        if self.foot is not None:
            M[2 * m + 3:, 2 * m + 3:] = self.foot.mass_matrix(foot_q, added[0])[0]
        return M

    @property
    def force_scale(self):
        """The system's weights and buoyancies [N]: the scale of its forces."""
        g = self.gravity
        return float((self.top.mass + self.lower.mass) * g
                     + abs(self.top.buoyancy_force(self.rho_top, g))
                     + abs(self.lower.buoyancy_force(self.rho_low, g))
                     + np.sum(np.abs(self.weight)) * self.h)

    def steady_state(self):
        """The state at rest in the steady flight (the lumped model's own)."""
        return self._rest.copy()

    def _split(self, state):
        """(free nodes' positions, velocities), the top body's (q, v), the foot's (q, v)."""
        m, size = self.nodes, self.coordinates
        q, v = state[:size], state[size:]
        nodes = (np.column_stack([q[:m], q[m:2 * m]]), np.column_stack([v[:m], v[m:2 * m]]))
        top = (q[2 * m:2 * m + 3], v[2 * m:2 * m + 3])
        foot = (q[2 * m + 3:], v[2 * m + 3:])
        return nodes, top, foot

    def _line_nodes(self, state):
        """Positions and velocities of the line's nodes 0..n (a rigid foot's attachment, the
        free nodes, the top body's attachment)."""
        (node_pos, node_vel), (top_q, top_v), (foot_q, foot_v) = self._split(state)
        ends = [self._attachment(self.top_body, top_q, top_v)]
        if self.foot is not None:
            ends.insert(0, self._attachment(self.foot, foot_q, foot_v))
        rigid_foot = self.foot is not None
        pos = np.vstack([ends[0][0]] * rigid_foot + [node_pos, ends[-1][0]])
        vel = np.vstack([ends[0][1]] * rigid_foot + [node_vel, ends[-1][1]])
        return pos, vel

    def _links(self, pos, vel):
        """Each link's unit vector, length and pull (it cannot push)."""
        link = np.diff(pos, axis=0)
        length = _norm(link)
        t = link / length[:, None]
        stretching = np.sum(t * np.diff(vel, axis=0), axis=1)
        pull = self.stiffness * (length / self.rest - 1.0) + self.axial * stretching
        return t, length, np.where(np.real(pull) > 0.0, pull, 0.0)

    def link_pulls(self, state):
        """The links' tensions [N] at ``state``."""
        return np.real(self._links(*self._line_nodes(state))[2])

    def link_lengths(self, state):
        """The links' lengths [m] at ``state``."""
        return np.real(self._links(*self._line_nodes(state))[1])

    def lower_attachment(self, state):
        """The lower body's attachment (node 0) [m]."""
        return self._line_nodes(state)[0][0]

    def link_drag(self, t, length, rel):
        """Each link's fluid load [N] (x, z): Hoerner's cross-flow drag and skin friction in
        the fluid's velocity ``rel`` relative to the link's midpoint, ``t`` its unit vector."""
        along = np.sum(rel * t, axis=1)
        normal = rel - along[:, None] * t
        return (self.cross[:, None] * _norm(normal)[:, None] * normal
                + (self.skin * _signed_square(along))[:, None] * t) * length[:, None]

    def derivative(self, state, inputs, stream=None):
        """The state's time derivative at ``state`` under ``inputs`` (in the stream
        ``stream``, the steady flight's by default)."""
        n, g = self.n, self.gravity
        stream = self.stream if stream is None else stream
        (_, _), (top_q, top_v), (foot_q, foot_v) = self._split(state)
        pos, vel = self._line_nodes(state)
        t, length, pull = self._links(pos, vel)
        load = self.link_drag(t, length, stream - 0.5 * (vel[1:] + vel[:-1]))
        load[:, 1] -= self.weight * self.h
        force = np.zeros((n + 1, 2), dtype=np.result_type(state, stream, inputs))
        force[:-1] += pull[:, None] * t + 0.5 * load
        force[1:] += -pull[:, None] * t + 0.5 * load
        added = self._added_masses(t)
        top_acc = self.top_body.accelerations(top_q, top_v, force[n], inputs[:3], stream,
                                              added[n])
        if self.foot is None:  # node 0 is the point lower body
            low = self.lower
            v_low = stream - vel[0]
            force[0] += 0.5 * self.rho_low * low.drag_area * _norm(v_low) * v_low
            force[0, 1] += low.buoyancy_force(self.rho_low, g) - low.mass * g
            force[0] += inputs[3:5]
            foot_acc = np.zeros(0)
        else:
            foot_acc = self.foot.accelerations(foot_q, foot_v, force[0], inputs[3:6], stream,
                                               added[0])
        free = np.linalg.solve(self._node_masses(added), force[self.first:n, :, None])[..., 0]
        acc = np.concatenate([free[:, 0], free[:, 1], top_acc, foot_acc])
        return np.concatenate([state[self.coordinates:], acc])

    def accelerations(self, state, inputs):
        """The state's time derivative (the name the vertical path's model has kept)."""
        return self.derivative(state, inputs)

    @staticmethod
    def _attachment(body, q, v):
        """The attachment's position and velocity."""
        A, dA = body.point(q, body.r_attach)
        return A, v[:2] + dA * v[2]

    def outputs(self, state):
        """x_cm, z_cm (the top body's own mass centre), theta, x_A, the lower body's x, z
        (a rigid one's own mass centre) and the first link's angle from the vertical (its
        slope), and a rigid lower body's pitch."""
        (node_pos, _), (top_q, _), (foot_q, _) = self._split(state)
        C, A = self.top_body.outputs(top_q)
        if self.foot is None:
            low, extra = node_pos[0], []
            foot_point = node_pos[0]
        else:
            low, foot_point = self.foot.outputs(foot_q)
            extra = [foot_q[2]]
        above = node_pos[1 - self.first] if len(node_pos) > 1 - self.first else A
        first = above - foot_point
        return np.array([C[0], C[1], top_q[2], A[0], low[0], low[1],
                         _angle(first[0], first[1])] + extra)

    # -- names, linearisation, simulation ---------------------------------------------------

    @property
    def state_names(self):
        low = self.system.lower_end.body.name
        nodes = range(self.first, self.n)
        names = [f"x{j}" for j in nodes] + [f"z{j}" for j in nodes] + ["X", "Z", "theta"]
        names += [f"{low}_X", f"{low}_Z", f"{low}_theta"] if self.foot is not None else []
        return names + [f"{s}_dot" for s in names]

    @property
    def input_names(self):
        low = self.system.lower_end.body.name
        return ["F_x", "F_z", "M_y", f"{low}_F_x", f"{low}_F_z"] + (
            [f"{low}_M_y"] if self.foot is not None else [])

    @property
    def output_names(self):
        low = self.system.lower_end.body.name
        return ["x_cm", "z_cm", "theta", "x_A", f"{low}_x_cm", f"{low}_z_cm",
                f"{low}_slope"] + ([f"{low}_theta"] if self.foot is not None else [])

    def jacobians(self, x0=None, u0=None):
        """``A, B, C, D`` at a state and input (default the steady flight), by the complex
        step: exact to round-off."""
        x0 = self.steady_state() if x0 is None else np.asarray(x0, float)
        u0 = np.zeros(self.input_size) if u0 is None else np.asarray(u0, float)
        A = _complex_step(lambda x: self.derivative(x, u0), x0)
        B = _complex_step(lambda u: self.derivative(x0, u), u0)
        C = _complex_step(self.outputs, x0)
        return A, B, C, np.zeros((C.shape[0], B.shape[1]))

    def jacobian(self):
        """The state matrix at the steady flight (:meth:`jacobians`' ``A``)."""
        return _complex_step(lambda x: self.derivative(x, np.zeros(self.input_size)),
                             self.steady_state())

    def eigenvalues(self):
        """Eigenvalues of the linearisation at the steady flight [rad/s], smallest first.

        The pencil ``[[0, I], [dF/dq, dF/dv]] x = s diag(I, M) x`` (``F`` the coordinates'
        forces, ``M`` their masses) by the QZ algorithm, then each eigenvalue below a
        thousandth of the largest polished by inverse iteration on the LU factors of
        ``A - s B``: the QZ's round-off is relative to the stiff links' ``EA / h`` (1e11 N/m
        on a short riser) and moves the slow roots by 1e-5, while the elimination's stays
        relative to each entry (the slow roots to about 1e-9).

        Returns
        -------
        ndarray of complex
        """
        from scipy.linalg import eig, lu_factor, lu_solve

        A, M = self.jacobian(), self.mass_matrix()
        size = self.coordinates
        A[size:] = M @ A[size:]  # the forces' Jacobian (no M' F term: F = 0 at rest)
        B = np.block([[np.eye(size), np.zeros((size, size))], [np.zeros((size, size)), M]])
        values, vectors = eig(A, B)
        limit = 1e-3 * np.max(np.abs(values))
        for k in np.flatnonzero(np.abs(values) < limit):
            shift, x = values[k], vectors[:, k]
            factors = lu_factor(A - shift * B)
            for _ in range(3):
                x = lu_solve(factors, B @ x)
                x = x / np.linalg.norm(x)
            values[k] = shift + np.vdot(x, x) / np.vdot(x, lu_solve(factors, B @ x))
        return values[np.argsort(np.abs(values), kind="stable")]

    def linearize(self, name=None):
        """The linearisation at the steady flight.

        Returns
        -------
        control.StateSpace
            With the model's state, input and output names: the in-plane motion (on a glide
            path the motion along it too); the stiff links' fast axial modes included.
        """
        import control

        return control.ss(*self.jacobians(), states=self.state_names,
                          inputs=self.input_names, outputs=self.output_names,
                          name=name or f"free_nonlinear{self.n}")

    def simulate(self, timepts, x0=None, inputs=None, *, rtol=1e-6):
        """The free flight's time response (scipy's BDF, the links being stiff).

        Parameters
        ----------
        timepts : array_like
            Increasing times [s]; the first is the start.
        x0 : array_like, optional
            Initial state (default the steady flight, :meth:`steady_state`).
        inputs : dict, optional
            Input names (:attr:`input_names`) to a value or an array over ``timepts``
            (interpolated linearly in time); zero by default.
        rtol : float, optional
            Relative tolerance; the absolute ones follow the links' static stretch.

        Returns
        -------
        control.TimeResponseData
            Outputs, states and inputs with their names; ``.plot()`` works.
        """
        import control
        from scipy.integrate import solve_ivp

        t = np.asarray(timepts, float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise CaseError("timepts", timepts, "at least two increasing finite times")
        start = self.steady_state() if x0 is None else np.asarray(x0, float)
        if start.shape != (self.state_size,):
            raise CaseError("x0", start.shape, f"a state of {self.state_size} values")
        table = self._input_table(inputs, t)
        if not (isinstance(rtol, float) and 1e-12 <= rtol <= 1e-2):
            raise CaseError("rtol", rtol, "a relative tolerance from 1e-12 to 1e-2")

        def rhs(time, x):
            return self.derivative(x, np.array([np.interp(time, t, row) for row in table]))

        sol = solve_ivp(rhs, (t[0], t[-1]), start, method="BDF", t_eval=t,
                        jac=self.jacobian(), rtol=rtol, atol=rtol * self._tolerance_scales())
        if sol.status != 0:
            raise EquilibriumError(f"the free flight's integration stopped: {sol.message}")
        outputs = np.array([self.outputs(x) for x in sol.y.T]).T
        return control.TimeResponseData(
            t, outputs, sol.y, table, output_labels=self.output_names,
            state_labels=self.state_names, input_labels=self.input_names,
            sysname=self.system.name or "free", plot_inputs=bool(np.any(table)),
            title=f"Free flight of {self.system.name or 'the case'} ({self.n} links)")

    def _input_table(self, inputs, t):
        table = np.zeros((self.input_size, t.size))
        if inputs is None:
            return table
        if not isinstance(inputs, dict) or set(inputs) - set(self.input_names):
            raise CaseError("inputs", inputs, "a mapping of names from "
                            + ", ".join(self.input_names) + " to values")
        for name, value in inputs.items():
            table[self.input_names.index(name)] = np.broadcast_to(
                np.asarray(value, float), t.shape)
        return table

    def _tolerance_scales(self):
        """Absolute tolerance per state for a unit relative one: positions the links' static
        stretch (an error there is a tension error ``EA e / h``), angles that over the
        bodies' arms, velocities 1 m/s."""
        stretch = self.stretch * self.h
        arms = [b.arm() for b in (self.top_body, self.foot) if b is not None]
        q = np.concatenate([np.full(2 * self.nodes, stretch)] + [
            [stretch, stretch, stretch / arm] for arm in arms])
        v = np.concatenate([np.ones(2 * self.nodes)] + [[1.0, 1.0, 1.0 / arm] for arm in arms])
        return np.concatenate([q, v])


def free_nonlinear_system(sys, elements=20, *, stretch=1e-6, axial_damping=1.0, name=None):
    """The nonlinear lumped-mass model of a free system in the moving frame.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"``: drag-only bodies on the vertical path, or bodies
        with static curves on a glide path; the lower body a point or rigid.
    elements : int
        Links of the line.
    stretch : float
        Strain of the stiffest link at its steady tension (the links' elasticity).
    axial_damping : float
        Damping ratio of each link's axial mode (strain-rate damping: none at rest, none on
        a motion across the link to first order).
    name : str, optional

    Returns
    -------
    control.NonlinearIOSystem
        (The links are stiff: integrate with an implicit method, e.g.
        ``solve_ivp_method="BDF"``, or ``nl.model.simulate``; ``control.linearize(nl,
        nl.x_eq, nl.u_eq)`` is exact, by the complex step.) Inputs ``F_x, F_z, M_y, <lower>_F_x,
        <lower>_F_z`` (a rigid lower body adds ``<lower>_M_y``); outputs ``x_cm, z_cm, theta,
        x_A, <lower>_x_cm, <lower>_z_cm, <lower>_slope`` (a rigid lower body adds
        ``<lower>_theta``, its pitch: the payload's pointing); ``x_eq``, ``u_eq`` the steady
        flight and ``model`` the :class:`FreeFlightModel`.

    Raises
    ------
    CaseError
        A field the model does not take (stability derivatives, curves that follow the
        operating point), or a bad option.
    EquilibriumError
        No steady flight.

    Examples
    --------
    >>> import tethercs as tc
    >>> nl = tc.free_nonlinear_system(tc.load_case("parafoil_payload"), 4)
    >>> nl.model.kind, nl.input_labels[3:]
    ('glide', ['payload_F_x', 'payload_F_z'])
    """
    model = FreeFlightModel(sys, elements, stretch, axial_damping)
    nl = _free_io_system_class()(model, name or f"free_nonlinear{model.n}")
    nl.x_eq, nl.u_eq, nl.model = model.steady_state(), np.zeros(model.input_size), model
    return nl


def _free_io_system_class():
    """A ``control.NonlinearIOSystem`` whose ``linearize`` (reached by
    ``control.linearize``) is the model's exact one (built on first use: python-control
    is imported late)."""
    import control

    class FreeFlightIOSystem(control.NonlinearIOSystem):
        def __init__(self, model, name):
            super().__init__(lambda t, x, u, params: model.derivative(x, u),
                             lambda t, x, u, params: model.outputs(x),
                             inputs=model.input_names, outputs=model.output_names,
                             states=model.state_names, name=name)

        def linearize(self, x0=None, u0=None, t=0, params=None, eps=None, copy_names=False,
                      **kwargs):
            """The exact linearisation at a state and input (default the steady flight);
            ``eps``, ``t`` and ``params`` are accepted and ignored (no differences are taken;
            the model is time-invariant)."""
            if isinstance(x0, control.OperatingPoint):
                x0, u0 = x0.states, x0.inputs if u0 is None else u0
            if u0 is not None and np.ndim(u0) == 0:
                u0 = np.full(self.ninputs, float(u0))
            linear = control.StateSpace(
                *self.model.jacobians(x0, u0), remove_useless_states=False,
                states=list(self.state_labels), inputs=list(self.input_labels),
                outputs=list(self.output_labels), name=f"{self.name}_linearized")
            if copy_names:
                linear._copy_names(self, prefix_suffix_name="linearized")
            return control.StateSpace(linear, **kwargs) if kwargs else linear

    return FreeFlightIOSystem
