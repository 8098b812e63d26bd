"""The nonlinear lumped-mass model of a free system, simulated in the moving frame.

In steady flight the frame moving with the system is inertial and the fluid streams through it
at the terminal speed: this model lives in that frame (its density frozen at the altitude of
each point when the flight was steady), in the vertical plane of the top body's x-z axes (a
vertical stream makes every vertical plane alike). The line is ``N`` elastic links (stiff:
``stretch`` is the strain at the largest tension), the nodes carry the line's mass and added
mass (isotropic), each link Hoerner's loads in its own relative velocity (cross-flow drag
``rho d K |V_n| V_n / 2``, skin friction ``rho d_t C_a0 |V_t| V_t / 2``) and its weight in the
fluid. A point lower body is node 0 (its drag ``rho A |V| V / 2``, weight, buoyancy); a rigid
one (``inertia`` and ``attachment``: a gondola with its pitch, the payload's pointing) is a
body like the top one, node 0 at its attachment. The rigid bodies (:class:`_RigidEnd`, one
type for both ends) carry the line's half link at their attachment, their drag along their
relative velocity at the centre of buoyancy (drag-only bodies, as in the linear model).

The steady state is the lumped model's own (its sums over links in place of the integrals:
its terminal speed differs from the exact one by the midpoint rule's error), so the model
rests exactly in it; its linearisation converges to the exact theory's horizontal roots as
``N^-2`` (and the links' stretch).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError, EquilibriumError
from .free_statics import _lower_loads, _top_loads

__all__ = ["FreeFlightModel", "free_nonlinear_system"]


class _RigidEnd:
    """A rigid body at an end of the line, carrying the line's half link at its attachment:
    mass, mass centre (from its own, body axes), pitch inertia about the combined centre, and
    its drag-only loads (drag along its relative velocity at the centre of buoyancy, buoyancy
    there, weight at its own mass centre)."""

    def __init__(self, body, half_link, loads, density, gravity):
        self.body, self.loads, self.density = body, loads, density
        self.r_attach = np.array([body.attachment.x, body.attachment.z])
        self.r_buoy = np.array([body.center_of_buoyancy.x, body.center_of_buoyancy.z])
        self.mass = body.mass + half_link
        self.r_centre = half_link * self.r_attach / self.mass
        self.inertia = (body.inertia.yy + body.mass * self.r_centre @ self.r_centre
                        + half_link * np.sum((self.r_attach - self.r_centre)**2))
        self.weight = body.mass * gravity
        self.buoyancy = loads.buoyancy_force(density, gravity)

    def point(self, X, Z, theta, r):
        """World position (x, z up) of the body point ``r`` (from the body's own mass centre,
        body axes x forward, z down) and its derivative with respect to theta."""
        p = r - self.r_centre
        c, s = math.cos(theta), math.sin(theta)
        return (np.array([X + p[0] * c + p[1] * s, Z + p[0] * s - p[1] * c]),
                np.array([-p[0] * s + p[1] * c, p[0] * c + p[1] * s]))

    def centre_above_attachment(self):
        """How far the combined mass centre lies above the attachment at rest [m]."""
        return float((self.r_attach - self.r_centre)[1])

    def accelerations(self, q, v, line_force, inputs, stream):
        """(X'', Z'', theta'') under the line's force at the attachment and ``inputs``
        (F_x, F_z, M_y at the body's own mass centre)."""
        X, Z, theta = q
        A, _ = self.point(X, Z, theta, self.r_attach)
        B, dB = self.point(X, Z, theta, self.r_buoy)
        C, _ = self.point(X, Z, theta, np.zeros(2))
        v_b = stream - (v[:2] + dB * v[2])
        at_b = 0.5 * self.density * self.loads.drag_area * np.linalg.norm(v_b) * v_b
        at_b[1] += self.buoyancy
        at_c = np.array([inputs[0], inputs[1] - self.weight])
        centre = np.array([X, Z])
        moment = inputs[2] + sum(_cross(r - centre, f) for r, f in ((A, line_force),
                                                                     (B, at_b), (C, at_c)))
        return np.concatenate([(line_force + at_b + at_c) / self.mass,
                               [moment / self.inertia]])

    def outputs(self, q):
        """The body's own mass centre (x, z) and the attachment (x, z)."""
        X, Z, theta = q
        return (self.point(X, Z, theta, np.zeros(2))[0],
                self.point(X, Z, theta, self.r_attach)[0])


class FreeFlightModel:
    """The free system's lumped-mass model in the moving frame (see the module's text).

    State: the line's free nodes' horizontal positions, then their heights (above the lower
    body's steady position), the top body's mass centre (with the last half link) ``X, Z``
    and pitch ``theta``, a rigid lower body's ``X, Z, theta`` (with the first half link; node
    0 is then its attachment), and their rates. A point lower body is node 0. Inputs
    ``F_x, F_z, M_y`` on the top body (at its own mass centre) and ``<lower>_F_x,
    <lower>_F_z`` (and a rigid one's ``<lower>_M_y``) on the lower body.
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
        self.top, self.lower = _top_loads(sys), _lower_loads(sys)
        self._statics(stretch, float(axial_damping))
        self._bodies()

    # -- set-up --------------------------------------------------------------------------

    def _statics(self, stretch, axial_damping):
        sys, n = self.system, self.n
        env, cable = sys.environment, sys.cable
        g, L, bottom = env.gravity, float(cable.length), float(sys.lower_end.altitude)
        self.h = h = L / n
        self.rho_links = env.density_at(bottom + (np.arange(n) + 0.5) * h)
        self.rho_low, self.rho_top = float(env.density_at(bottom)), float(env.density_at(
            bottom + L))
        self.weight = cable.weight_per_length(self.rho_links, g)  # per length
        self.mass = cable.virtual_mass_per_length(self.rho_links) * h  # per link
        self.skin = 0.5 * self.rho_links * cable.friction_length \
            * cable.tangential_drag_coefficient  # per length per U^2
        self.cross = 0.5 * self.rho_links * cable.diameter * cable.normal_drag_coefficient
        top, low = self.top, self.lower
        net = (top.buoyancy_force(self.rho_top, g) + low.buoyancy_force(self.rho_low, g)
               - (top.mass + low.mass) * g - self.weight.sum() * h)
        per_u2 = (0.5 * self.rho_top * top.drag_area + 0.5 * self.rho_low * low.drag_area
                  + self.skin.sum() * h)
        if not per_u2 > 0:
            raise EquilibriumError("no steady flight: nothing has drag")
        self.sign = 1.0 if net >= 0 else -1.0
        self.speed = math.sqrt(abs(net) / per_u2)
        load = (self.weight + self.sign * self.skin * self.speed**2) * h  # per link, down
        bottom_pull = (low.mass * g - low.buoyancy_force(self.rho_low, g)
                       + self.sign * 0.5 * self.rho_low * low.drag_area * self.speed**2)
        self.tension = bottom_pull + np.cumsum(load) - 0.5 * load
        if not np.all(self.tension > 0):
            raise EquilibriumError("no steady flight with a taut line (the lumped model's "
                                   "tension is not positive)")
        self.stiffness = float(self.tension.max()) / stretch  # EA
        self.rest = h / (1.0 + self.tension / self.stiffness)
        # strain-rate damping of each link's axial mode (no load at rest, none on a
        # horizontal motion to first order): what keeps the stiff links integrable
        self.axial = 2.0 * axial_damping * np.sqrt(self.stiffness / self.rest * self.mass)

    def _bodies(self):
        """The top body and a rigid lower body with their half links; the free nodes'
        masses (a point lower body's node 0 with its mass and added mass)."""
        sys, g = self.system, self.system.environment.gravity
        self.top_body = _RigidEnd(sys.body, 0.5 * self.mass[-1], self.top, self.rho_top, g)
        low = sys.lower_end.body
        self.foot = (_RigidEnd(low, 0.5 * self.mass[0], self.lower, self.rho_low, g)
                     if low.is_rigid else None)
        node = np.zeros(self.n)
        node[1:] = 0.5 * (self.mass[:-1] + self.mass[1:])
        node[0] = self.lower.mass + getattr(low, "added_mass", 0.0) + 0.5 * self.mass[0]
        self.first = 0 if self.foot is None else 1  # the first free node
        self.node_mass = node[self.first:]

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

    def steady_state(self):
        """The state at rest in the steady flight (the straight vertical line)."""
        m = self.nodes
        x = np.zeros(self.state_size)
        x[m:2 * m] = np.arange(self.first, self.n) * self.h
        x[2 * m + 1] = self.system.cable.length + self.top_body.centre_above_attachment()
        if self.foot is not None:
            x[2 * m + 4] = self.foot.centre_above_attachment()
        return x

    def _split(self, state):
        """(free nodes' positions, velocities), the top body's (q, v), the foot's (q, v)."""
        m, size = self.nodes, self.coordinates
        q, v = state[:size], state[size:]
        nodes = (np.column_stack([q[:m], q[m:2 * m]]), np.column_stack([v[:m], v[m:2 * m]]))
        top = (q[2 * m:2 * m + 3], v[2 * m:2 * m + 3])
        foot = (q[2 * m + 3:], v[2 * m + 3:])
        return nodes, top, foot

    def accelerations(self, state, inputs):
        """The state's time derivative at ``state`` under ``inputs``."""
        n, U = self.n, self.speed
        (node_pos, node_vel), (top_q, top_v), (foot_q, foot_v) = self._split(state)
        # the line's nodes 0..n: a rigid foot's attachment, the free nodes, the top's
        ends = [self._attachment(self.top_body, top_q, top_v)]
        if self.foot is not None:
            ends.insert(0, self._attachment(self.foot, foot_q, foot_v))
        pos = np.vstack([ends[0][0]] * (self.foot is not None) + [node_pos, ends[-1][0]])
        vel = np.vstack([ends[0][1]] * (self.foot is not None) + [node_vel, ends[-1][1]])
        link = np.diff(pos, axis=0)
        length = np.linalg.norm(link, axis=1)
        t = link / length[:, None]
        stream = np.array([0.0, -self.sign * U])
        rel = stream - 0.5 * (vel[1:] + vel[:-1])
        along = np.sum(rel * t, axis=1)
        normal = rel - along[:, None] * t
        load = (self.cross[:, None] * np.linalg.norm(normal, axis=1)[:, None] * normal
                + (self.skin * np.abs(along) * along)[:, None] * t) * length[:, None]
        load[:, 1] -= self.weight * self.h
        stretching = np.sum(t * np.diff(vel, axis=0), axis=1)
        pull = np.maximum(self.stiffness * (length / self.rest - 1.0)
                          + self.axial * stretching, 0.0)
        force = np.zeros((n + 1, 2))
        force[:-1] += pull[:, None] * t + 0.5 * load
        force[1:] += -pull[:, None] * t + 0.5 * load
        top_acc = self.top_body.accelerations(top_q, top_v, force[n], inputs[:3], stream)
        if self.foot is None:  # node 0 is the point lower body
            low = self.lower
            v_low = stream - vel[0]
            force[0] += 0.5 * self.rho_low * low.drag_area * np.linalg.norm(v_low) * v_low
            force[0, 1] += low.buoyancy_force(self.rho_low, self.system.environment.gravity) \
                - low.mass * self.system.environment.gravity
            force[0] += inputs[3:5]
            foot_acc = np.zeros(0)
        else:
            foot_acc = self.foot.accelerations(foot_q, foot_v, force[0], inputs[3:6], stream)
        free = force[self.first:n] / self.node_mass[:, None]
        acc = np.concatenate([free[:, 0], free[:, 1], top_acc, foot_acc])
        return np.concatenate([state[self.coordinates:], acc])

    @staticmethod
    def _attachment(body, q, v):
        """The attachment's position and velocity."""
        A, dA = body.point(*q, body.r_attach)
        return A, v[:2] + dA * v[2]

    @property
    def input_size(self):
        return 6 if self.foot is not None else 5

    def jacobian(self, step=1e-7):
        """The state matrix at the steady flight by central differences (steps of ``step``
        times each coordinate's scale: small against the links' stretch)."""
        x0 = self.steady_state()
        u = np.zeros(self.input_size)
        J = np.zeros((x0.size, x0.size))
        for j in range(x0.size):
            dx = np.zeros(x0.size)
            dx[j] = step * max(1.0, abs(x0[j]))
            J[:, j] = (self.accelerations(x0 + dx, u) - self.accelerations(x0 - dx, u)) \
                / (2.0 * dx[j])
        return J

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
                         math.atan2(first[0], first[1])] + extra)


def _cross(r, f):
    """The moment (counterclockwise, x forward and z up: nose up) of ``f`` at arm ``r``."""
    return float(r[0] * f[1] - r[1] * f[0])


def free_nonlinear_system(sys, elements=20, *, stretch=1e-6, axial_damping=1.0, name=None):
    """The nonlinear lumped-mass model of a free system in the moving frame.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"`` (drag-only bodies; the lower body a point or rigid).
    elements : int
        Links of the line.
    stretch : float
        Strain of the stiffest link at its steady tension (the links' elasticity).
    axial_damping : float
        Damping ratio of each link's axial mode (strain-rate damping: none at rest, none on
        horizontal motion to first order).
    name : str, optional

    Returns
    -------
    control.NonlinearIOSystem
        (The links are stiff: integrate with an implicit method, e.g.
        ``solve_ivp_method="BDF"``; linearise with ``nl.model.jacobian()``, whose steps are
        sized for the links, rather than ``control.linearize``'s default.) Inputs ``F_x,
        F_z, M_y, <lower>_F_x, <lower>_F_z`` (a rigid lower body adds ``<lower>_M_y``);
        outputs ``x_cm, z_cm, theta, x_A, <lower>_x_cm, <lower>_z_cm, <lower>_slope`` (a
        rigid lower body adds ``<lower>_theta``, its pitch: the payload's pointing);
        ``x_eq``, ``u_eq`` the steady flight and ``model`` the :class:`FreeFlightModel`.
    """
    import control

    model = FreeFlightModel(sys, elements, stretch, axial_damping)
    low = sys.lower_end.body.name
    rigid = model.foot is not None
    nodes = range(model.first, model.n)
    states = [f"x{j}" for j in nodes] + [f"z{j}" for j in nodes] + ["X", "Z", "theta"]
    states += [f"{low}_X", f"{low}_Z", f"{low}_theta"] if rigid else []
    states += [f"{s}_dot" for s in states]
    inputs = ["F_x", "F_z", "M_y", f"{low}_F_x", f"{low}_F_z"] + ([f"{low}_M_y"] if rigid
                                                                  else [])
    outputs = ["x_cm", "z_cm", "theta", "x_A", f"{low}_x_cm", f"{low}_z_cm", f"{low}_slope"]
    outputs += [f"{low}_theta"] if rigid else []
    nl = control.nlsys(
        lambda t, x, u, params: model.accelerations(x, u),
        lambda t, x, u, params: model.outputs(x),
        inputs=inputs, outputs=outputs, states=states, name=name or f"free_nonlinear{model.n}")
    nl.x_eq, nl.u_eq, nl.model = model.steady_state(), np.zeros(model.input_size), model
    return nl
