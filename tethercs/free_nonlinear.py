"""The nonlinear lumped-mass model of a free system, simulated in the moving frame.

In steady flight the frame moving with the system is inertial and the fluid streams through it
at the terminal speed: this model lives in that frame (its density frozen at the altitude of
each point when the flight was steady), in the vertical plane of the top body's x-z axes (a
vertical stream makes every vertical plane alike). The line is ``N`` elastic links (stiff:
``stretch`` is the strain at the largest tension), the nodes carry the line's mass and added
mass (isotropic), each link Hoerner's loads in its own relative velocity (cross-flow drag
``rho d K |V_n| V_n / 2``, skin friction ``rho d_t C_a0 |V_t| V_t / 2``) and its weight in the
fluid; node 0 is the lower body (its drag ``rho A |V| V / 2``, weight, buoyancy); the top body
is rigid, carrying the last half link at its attachment, its drag at the centre of buoyancy.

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


class FreeFlightModel:
    """The free system's lumped-mass model in the moving frame (see the module's text).

    State ``(x_0 .. x_{N-1}, z_0 .. z_{N-1}, X, Z, theta)`` and their rates: the nodes from
    the lower body up (heights above its steady position), the top body's mass centre (with
    the last half link) and pitch. Inputs ``F_x, F_z, M_y`` on the top body (at its own mass
    centre) and ``<lower>_F_x, <lower>_F_z`` on the lower body.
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
        if sys.lower_end.body.is_rigid:
            raise CaseError("lower_end.body.inertia", "given", "a point lower body for the "
                            "nonlinear model (a rigid one is built in the exact and lumped "
                            "models only)")
        self.system, self.n = sys, int(elements)
        self.top, self.lower = _top_loads(sys), _lower_loads(sys)
        self._statics(stretch, float(axial_damping))
        self._top_body()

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

    def _top_body(self):
        """The top body with the last half link at its attachment: mass, mass centre (from
        its own, body axes), pitch inertia about the combined centre."""
        body, half = self.system.body, 0.5 * self.mass[-1]
        self.r_attach = np.array([body.attachment.x, body.attachment.z])
        self.r_buoy = np.array([body.center_of_buoyancy.x, body.center_of_buoyancy.z])
        self.top_mass = body.mass + half
        self.r_centre = half * self.r_attach / self.top_mass
        self.top_inertia = (body.inertia.yy + body.mass * self.r_centre @ self.r_centre
                            + half * np.sum((self.r_attach - self.r_centre)**2))
        node = np.zeros(self.n)
        node[1:] = 0.5 * (self.mass[:-1] + self.mass[1:])
        node[0] = self.lower.mass + self.system.lower_end.body.added_mass + 0.5 * self.mass[0]
        self.node_mass = node

    # -- geometry and loads -------------------------------------------------------------

    def _point(self, X, Z, theta, r):
        """World position (x, z up) of the body point ``r`` (from the body's own mass centre,
        body axes x forward, z down) and its derivative with respect to theta."""
        p = r - self.r_centre
        c, s = math.cos(theta), math.sin(theta)
        return (np.array([X + p[0] * c + p[1] * s, Z + p[0] * s - p[1] * c]),
                np.array([-p[0] * s + p[1] * c, p[0] * c + p[1] * s]))

    @property
    def state_size(self):
        return 4 * self.n + 6

    def steady_state(self):
        """The state at rest in the steady flight (the straight vertical line)."""
        n = self.n
        x = np.zeros(self.state_size)
        x[n:2 * n] = np.arange(n) * self.h
        below_centre = self.system.body.attachment.z - self.r_centre[1]
        x[2 * n + 1] = self.system.cable.length + below_centre
        return x

    def accelerations(self, state, inputs):
        """The state's time derivative at ``state`` under ``inputs`` (5 numbers)."""
        n, sign, U = self.n, self.sign, self.speed
        q, v = state[:2 * n + 3], state[2 * n + 3:]
        X, Z, theta = q[2 * n:]
        A, dA = self._point(X, Z, theta, self.r_attach)
        B, dB = self._point(X, Z, theta, self.r_buoy)
        C, dC = self._point(X, Z, theta, np.zeros(2))
        body_v = v[2 * n:2 * n + 2]
        pos = np.vstack([np.column_stack([q[:n], q[n:2 * n]]), A])
        vel = np.vstack([np.column_stack([v[:n], v[n:2 * n]]), body_v + dA * v[-1]])
        link = np.diff(pos, axis=0)
        length = np.linalg.norm(link, axis=1)
        t = link / length[:, None]
        stream = np.array([0.0, -sign * U])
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
        g = self.system.environment.gravity
        top, low = self.top, self.lower
        v_low = stream - vel[0]
        force[0] += 0.5 * self.rho_low * low.drag_area * np.linalg.norm(v_low) * v_low
        force[0, 1] += low.buoyancy_force(self.rho_low, g) - low.mass * g
        force[0] += inputs[3:5]
        v_b = stream - (body_v + dB * v[-1])
        at_b = 0.5 * self.rho_top * top.drag_area * np.linalg.norm(v_b) * v_b
        at_b[1] += top.buoyancy_force(self.rho_top, g)
        at_c = np.array([inputs[0], inputs[1] - self.system.body.mass * g])
        total = force[n] + at_b + at_c
        arms = [(A, force[n]), (B, at_b), (C, at_c)]
        centre = np.array([X, Z])
        moment = inputs[2] + sum(_cross(r - centre, f) for r, f in arms)
        acc = np.concatenate([force[:n, 0] / self.node_mass, force[:n, 1] / self.node_mass,
                              total / self.top_mass, [moment / self.top_inertia]])
        return np.concatenate([v, acc])

    def jacobian(self, step=1e-7):
        """The state matrix at the steady flight by central differences (steps of ``step``
        times each coordinate's scale: small against the links' stretch)."""
        x0 = self.steady_state()
        u = np.zeros(5)
        J = np.zeros((x0.size, x0.size))
        for j in range(x0.size):
            dx = np.zeros(x0.size)
            dx[j] = step * max(1.0, abs(x0[j]))
            J[:, j] = (self.accelerations(x0 + dx, u) - self.accelerations(x0 - dx, u)) \
                / (2.0 * dx[j])
        return J

    def outputs(self, state):
        """x_cm, z_cm (the top body's own mass centre), theta, x_A, the lower body's x, z and
        the first link's angle from the vertical (its slope)."""
        n = self.n
        X, Z, theta = state[2 * n:2 * n + 3]
        C, _ = self._point(X, Z, theta, np.zeros(2))
        A, _ = self._point(X, Z, theta, self.r_attach)
        first = np.array([state[1] - state[0], state[n + 1] - state[n]]) if n > 1 else \
            A - np.array([state[0], state[n]])
        return np.array([C[0], C[1], theta, A[0], state[0], state[n],
                         math.atan2(first[0], first[1])])


def _cross(r, f):
    """The moment (counterclockwise, x forward and z up: nose up) of ``f`` at arm ``r``."""
    return float(r[0] * f[1] - r[1] * f[0])


def free_nonlinear_system(sys, elements=20, *, stretch=1e-6, axial_damping=1.0, name=None):
    """The nonlinear lumped-mass model of a free system in the moving frame.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"`` (drag-only bodies, a point lower body).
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
        sized for the links, rather than ``control.linearize``'s default.) Inputs ``F_x, F_z, M_y, <lower>_F_x, <lower>_F_z``; outputs ``x_cm, z_cm, theta,
        x_A, <lower>_x_cm, <lower>_z_cm, <lower>_slope``; ``x_eq``, ``u_eq`` the steady
        flight and ``model`` the :class:`FreeFlightModel`.
    """
    import control

    model = FreeFlightModel(sys, elements, stretch, axial_damping)
    low = sys.lower_end.body.name
    n = model.n
    states = ([f"x{j}" for j in range(n)] + [f"z{j}" for j in range(n)] + ["X", "Z", "theta"])
    states += [f"{s}_dot" for s in states]
    nl = control.nlsys(
        lambda t, x, u, params: model.accelerations(x, u),
        lambda t, x, u, params: model.outputs(x),
        inputs=["F_x", "F_z", "M_y", f"{low}_F_x", f"{low}_F_z"],
        outputs=["x_cm", "z_cm", "theta", "x_A", f"{low}_x_cm", f"{low}_z_cm",
                 f"{low}_slope"],
        states=states, name=name or f"free_nonlinear{n}")
    nl.x_eq, nl.u_eq, nl.model = model.steady_state(), np.zeros(5), model
    return nl
