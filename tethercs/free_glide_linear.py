"""The linear model of a free system on a glide path (the paper's theory), both planes.

The frame moves with the steady glide (:mod:`tethercs.free_glide`): axes ``x`` forward along
the path's horizontal, ``y`` to starboard, ``z`` down (the statics' ``Z`` is ``-z``); the
fluid streams past at ``-V d``, ``d = (cos gamma, 0, -sin gamma)``. Every load depends on the
velocity relative to the fluid and on the attitude, none on the position (the density frozen
at the flight's altitudes).

**Bodies.** A body's coordinates are its attachment's displacement ``d`` and its small
rotation ``eps`` (about x, y, z: roll, pitch nose up, yaw nose right); its mass centre moves
by ``r = d + S eps``, ``S = [r_A]x`` the cross product with the attachment's arm. Newton and
Euler about the mass centre,

    m r_tt = dF(r_t, eps) + dF_line,
    I eps_tt = dM(r_t, eps) + [F_line]x S eps + S dF_line,

with ``dF, dM`` the change of the body's own loads (its curves' lift, drag and moment at the
angle of attack of its relative velocity, lift normal to it in the body's plane of symmetry,
drag along it; buoyancy at its centre; a point body's drag ``q C_D A`` along its relative
velocity): the speed derivatives (``2 L u / V``), the stream's turn (``L w / V``) and the
inclined weight and buoyancy all come from differentiating these loads, by central
differences (:data:`_STEP`). ``I`` is the inertia tensor turned by the trim pitch; a point
body has no rotation and carries its added mass.

**The line** (the paper's theory, MODEL section 3 in the inclined stream): its normal
displacement ``zeta(s)`` in the plane of the path and ``y(s)`` across it obey
``T q'' + G q' = m q_tt + c q_t``, with ``psi = phi - gamma`` the tangent's angle to the path,

    in the plane:  c = rho d K V |sin psi|,       G = w sin phi + c V cos psi,
    across it:     c = rho d K V |sin psi| / 2,   G = w sin phi + c V cos psi,

(``T_s + f_t = w sin phi`` by the statics); the tension perturbation's curvature term and
``u' = kappa zeta`` are dropped, so the tangential displacement ``u`` is uniform: the line
moves along itself as one. Its tangential equation ``m u_tt = tau_s - c_t u_t + h zeta_s``
(``c_t = rho d_t C_a0 V |cos psi|``, ``h = -w cos phi + c_t V sin psi``: the weight and the
friction seen by the turned element) integrated over the line gives

    tau(L) - tau(0) = (m_c L sigma^2 + C_t sigma) u - h_mean (zeta(L) - zeta(0)),

``h`` by its mean (exact on a straight line; the rest is of the curvature's order, as the
terms the paper drops). Its ends: ``d_lower = u t(0) + zeta(0) n(0)``,
``d_top = u t(L) + zeta(L) n(L)``; the line pulls the lower body with
``tau(0) t(0) + T(0) zeta'(0) n(0)`` and the top body with ``-tau(L) t(L) - T(L) zeta'(L)
n(L)`` (across the path ``T y'`` likewise).

**The plane's matrix.** Each plane is ``A(sigma) q = 0`` on its unknowns, ``A = M sigma^2 +
C sigma + K`` but for two rows carrying the line's propagator ``E(sigma)`` from the foot to
the top: ``(zeta, zeta')(L) = E (zeta, zeta')(0)``. ``chi = det A`` is entire
(:class:`tethercs.free_exact.GlideCharacteristicFunction`). Its rigid-body roots: in the
plane, the two translations (``u`` and ``zeta`` uniform: no load depends on the position);
across it, the translation and the heading (its drift the Jordan partner): a double root at
zero in each plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError
from .free_glide import GlideBody

__all__ = ["GlideLine", "GlidePlaneModel", "GlideLinearModel", "glide_linearize",
           "body_loads", "body_blocks"]

_STEP = 1e-5  # central differences: relative to V, and in rad (truncation ~1e-10 relative)
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(24)
_PLANES = {"longitudinal": ((0, 2), (4,)), "lateral": ((1,), (3, 5))}  # (forces, rotations)
_REFUSED = ("derivatives", "derivative_table", "derivative_function")


def _unit(phi):
    """Tangent and in-plane normal of the line at its angle above the forward horizontal."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([c, 0.0, -s]), np.array([-s, 0.0, -c])


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rotation(eps):
    """The rotation by the vector ``eps`` (Rodrigues)."""
    angle = float(np.linalg.norm(eps))
    K = _skew(eps)
    if angle == 0.0:
        return np.eye(3)
    return np.eye(3) + math.sin(angle) / angle * K + (1.0 - math.cos(angle)) / angle**2 * K @ K


def _pitch(theta):
    """Body axes to the flight frame at the pitch ``theta`` above the horizontal."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _body_point(point):
    return np.array([point.x, 0.0, point.z])


def body_loads(glide_body, density, gravity, velocity, attitude):
    """A body's own loads (aerodynamic, buoyancy, weight) in the flight frame.

    Parameters
    ----------
    glide_body : tethercs.free_glide.GlideBody
    density, gravity : float
    velocity : (3,) ndarray
        The mass centre's velocity relative to the fluid [m/s] (x forward, y starboard,
        z down).
    attitude : (3, 3) ndarray
        Body axes to the flight frame (ignored for a point body).

    Returns
    -------
    force, moment : (3,) ndarrays
        [N], and [N m] about the mass centre.
    """
    b = glide_body.body
    speed = float(np.linalg.norm(velocity))
    q = 0.5 * density * speed**2
    static = np.array([0.0, 0.0, b.mass * gravity - b.buoyancy_force(density, gravity)])
    if not glide_body.is_rigid:
        return -q * b.drag_area * velocity / speed + static, np.zeros(3)
    moment = np.cross(attitude @ _body_point(b.center_of_buoyancy),
                      [0.0, 0.0, -b.buoyancy_force(density, gravity)])
    if glide_body.curves is None:
        return static, moment
    v = attitude.T @ velocity  # in body axes
    alpha = math.atan2(v[2], v[0])
    lift_dir = np.array([v[2], 0.0, -v[0]]) / math.hypot(v[0], v[2])  # normal to v, in x-z
    cl, cd, cm = (float(c(alpha)) for c in glide_body.curves)
    qs = q * b.reference_area
    force = qs * (cl * lift_dir - cd * v / speed)
    aero_moment = np.array([0.0, qs * b.reference_length * cm, 0.0])
    return attitude @ force + static, attitude @ aero_moment + moment


@dataclass(frozen=True, eq=False)
class _End:
    """A body at one end of the line: its blocks on (d, eps) and its trim."""

    name: str
    rigid: bool
    M: np.ndarray  # 6 x 6 on (d, eps): the rows are force and moment about the mass centre
    C: np.ndarray
    K: np.ndarray
    Q: np.ndarray  # 6 x 3: the line's force at the attachment into those rows
    residual: np.ndarray  # the trim's unbalanced loads with the line's pull (a check)


def body_blocks(glide_body, state, speed, gamma, gravity, pull, added_mass=0.0):
    """One body's blocks at its trim on the path (see the module's text).

    Parameters
    ----------
    glide_body : tethercs.free_glide.GlideBody
    state : tethercs.free_statics.FreeBodyState
    speed, gamma, gravity : float
    pull : (3,) ndarray
        The line's force on the body at its trim [N], flight frame.
    added_mass : float
        A point body's (isotropic) [kg].

    Returns
    -------
    _End
        ``M, C, K`` (6 x 6 on the attachment's displacement and the rotation), ``Q`` and the
        trim's residual.
    """
    b = glide_body.body
    attitude = _pitch(state.trim_pitch) if glide_body.is_rigid else np.eye(3)
    arm = attitude @ _body_point(b.attachment) if glide_body.is_rigid else np.zeros(3)
    S = _skew(arm)
    air = speed * np.array([math.cos(gamma), 0.0, -math.sin(gamma)])

    def loads(x):
        F, Mo = body_loads(glide_body, state.density, gravity, air + x[:3],
                           _rotation(x[3:]) @ attitude)
        return np.concatenate([F, Mo])

    steps = np.array([_STEP * speed] * 3 + [_STEP] * 3)
    J = np.empty((6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = steps[k]
        J[:, k] = (loads(e) - loads(-e)) / (2.0 * steps[k])
    Jv, Je = J[:, :3], J[:, 3:]  # by the mass centre's velocity, by the rotation
    mass = b.mass + added_mass
    inertia = np.zeros((3, 3))
    if glide_body.is_rigid:
        i = b.inertia
        inertia = attitude @ np.array([[i.xx, 0.0, -i.xz], [0.0, i.yy, 0.0],
                                       [-i.xz, 0.0, i.zz]]) @ attitude.T
    M = np.block([[mass * np.eye(3), mass * S], [np.zeros((3, 3)), inertia]])
    C = -np.hstack([Jv, Jv @ S])
    K = np.hstack([np.zeros((6, 3)), -Je])
    K[3:, 3:] -= _skew(pull) @ S
    Q = np.vstack([np.eye(3), S])
    residual = loads(np.zeros(6)) + Q @ pull
    return _End(glide_body.name, glide_body.is_rigid, M, C, K, Q, residual)


@dataclass(frozen=True, eq=False)
class GlideLine:
    """The curved line of a glide path in one plane: ``T q'' + G q' - (m sigma^2 + c sigma)
    q = 0`` (see the module's text), arc length from the lower body (0) to the top body."""

    plane: str
    length: float
    free_equilibrium: object = field(repr=False)

    def _state(self, s):
        eq = self.free_equilibrium
        s = np.asarray(s, dtype=float)
        tension, phi, _, _ = (np.asarray(v, float) for v in eq.profile.cable_state(s))
        return tension, phi, phi - eq.path_angle, np.asarray(eq.density_at(s), float)

    def coefficients(self, s):
        """Tension, ``G``, virtual mass per length and the cross-flow damping at ``s``."""
        eq = self.free_equilibrium
        cable, V = eq.system.cable, eq.stream_speed
        tension, phi, psi, rho = self._state(s)
        share = 1.0 if self.plane == "longitudinal" else 0.5  # in-line vs cross-line drag
        c = share * rho * cable.diameter * cable.normal_drag_coefficient * V * np.abs(
            np.sin(psi))
        G = cable.weight_per_length(rho, eq.system.environment.gravity) * np.sin(phi) \
            + c * V * np.cos(psi)
        return tension, G, cable.virtual_mass_per_length(rho), c

    def tangential(self):
        """(mass, damping, mean h) of the line's motion along itself: ``m_c L``,
        ``C_t = int rho d_t C_a0 V |cos psi| ds`` and the mean of ``h``."""
        eq = self.free_equilibrium
        cable, V = eq.system.cable, eq.stream_speed
        s, weights = self._quadrature()
        _, phi, psi, rho = self._state(s)
        ct = rho * cable.friction_length * cable.tangential_drag_coefficient * V \
            * np.abs(np.cos(psi))
        h = -cable.weight_per_length(rho, eq.system.environment.gravity) * np.cos(phi) \
            + ct * V * np.sin(psi)
        return (cable.mass_per_length * self.length, float(np.sum(weights * ct)),
                float(np.sum(weights * h)) / self.length)

    def friction(self, s):
        """The skin friction per length along the line at ``s`` [N/m] (along the tangent
        up the line: negative where the stream runs down it)."""
        eq = self.free_equilibrium
        cable = eq.system.cable
        _, _, psi, rho = self._state(s)
        return -0.5 * rho * eq.stream_speed**2 * cable.friction_length \
            * cable.tangential_drag_coefficient * np.cos(psi) * np.abs(np.cos(psi))

    def _quadrature(self):
        return 0.5 * self.length * (1.0 + _NODES), 0.5 * self.length * _WEIGHTS

    def _sampled(self):
        s, weights = self._quadrature()
        tension, _, mass, c = self.coefficients(s)
        return weights, tension, mass, c

    @property
    def travel_time(self):
        """Wave travel time along the line, the integral of ``sqrt(m/T) ds`` [s]."""
        weights, tension, mass, _ = self._sampled()
        return float(np.sum(weights * np.sqrt(mass / tension)))

    @property
    def asymptote(self):
        """The real part the line's high-frequency modes approach [1/s]: the travel-time
        weighted mean of ``-c/(2m)`` (MODEL section 4)."""
        weights, tension, mass, c = self._sampled()
        tau = weights * np.sqrt(mass / tension)
        return float(-np.sum(tau * c / (2.0 * mass)) / np.sum(tau)) + 0.0  # not -0.0

    @property
    def follower_rate(self):
        """``max |f| / (2 sqrt(T m))``: how fast the friction's turning part can feed the
        line's motion [1/s] (see :attr:`tethercs.free_linear.FreeLine.follower_rate`)."""
        s, _ = self._quadrature()
        tension, _, mass, _ = self.coefficients(s)
        return float(np.max(np.abs(self.friction(s)) / (2.0 * np.sqrt(tension * mass))))

    @property
    def static_stiffness(self):
        """The line's stiffness across itself between its ends as a massless string,
        ``1 / int ds/T`` [N/m]."""
        weights, tension, _, _ = self._sampled()
        return float(1.0 / np.sum(weights / tension))


@dataclass(frozen=True, eq=False)
class GlidePlaneModel:
    """One plane of a gliding free system: ``A(sigma) = M sigma^2 + C sigma + K`` on
    ``unknowns``, but for the two rows ``line_rows`` where the line's propagator maps the
    foot's state (columns ``foot``) to the top's (see the module's text).

    Attributes
    ----------
    plane : str
    unknowns : tuple of str
    M, C, K : ndarray
    line_rows, foot : tuple of int
    cable : GlideLine
    tension_top : float
    masses : tuple of float
        The top and the lower body's masses (the scales of the search).
    rigid_roots : int
        Roots at exactly zero by the symmetries: 2 (see the module's text).
    """

    plane: str
    unknowns: tuple
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    line_rows: tuple
    foot: tuple
    cable: GlideLine
    tension_top: float
    masses: tuple
    rows: tuple = ()
    ends: tuple = field(default=(), repr=False)  # (top, lower): (_End, t, n) at their ends
    rigid_roots: int = 2

    def motion(self, X, who):
        """A body's attachment displacement ``d`` and rotation ``eps`` (flight frame) from
        solutions ``X`` over :attr:`unknowns` (the last axis); ``who`` "top" or "lower"."""
        end, t, n = self.ends[0 if who == "top" else 1]
        index = self.unknowns.index
        X = np.asarray(X)
        eps = np.zeros(X.shape[:-1] + (3,), X.dtype)
        for k in range(3):
            if f"{who} eps{k}" in self.unknowns:
                eps[..., k] = X[..., index(f"{who} eps{k}")]
        if self.plane == "longitudinal":
            d = X[..., index("u"), None] * t + X[..., index(f"zeta {who}"), None] * n
        else:
            d = X[..., index(f"y {who}"), None] * np.eye(3)[1]
        return d, eps


@dataclass(frozen=True, eq=False)
class GlideLinearModel:
    """The linear model of a gliding free system (:func:`glide_linearize`): both planes."""

    equilibrium: object
    longitudinal: GlidePlaneModel
    lateral: GlidePlaneModel
    ends: tuple = field(repr=False)  # (top, lower) _End
    time_scale: float | None = None

    is_free = True
    is_glide = True

    def glide_plane(self, name):
        """The plane's model (``"longitudinal"``: the plane of the path; ``"lateral"``)."""
        if name not in _PLANES:
            raise CaseError("plane", name, "'longitudinal' or 'lateral'")
        return getattr(self, name)

    def plane(self, name):
        """Refused: the vertical path's plane interface (lumped models, responses, sweeps and
        designs read it) is not built on a glide path; the exact roots read
        :meth:`glide_plane`."""
        from .free_glide import refuse_glide

        refuse_glide(self.equilibrium.system, "this analysis")
        raise AssertionError("a glide path has a field that makes it glide")


def glide_linearize(eq):
    """The linear model of a free system about its steady glide (see the module's text).

    Parameters
    ----------
    eq : FreeEquilibrium
        On a glide path (``eq.is_glide``).

    Returns
    -------
    GlideLinearModel

    Raises
    ------
    CaseError
        A field the glide path's linear model does not take yet (a body's stability
        derivatives).
    """
    sys = eq.system
    for body, path in ((sys.body, "body"), (sys.lower_end.body, "lower_end.body")):
        for name in _REFUSED:
            if getattr(body, name, None) is not None:
                raise CaseError(f"{path}.{name}", "given", "none on a glide path yet: its "
                                "linear model takes the bodies' static curves")
    g = sys.environment.gravity
    length = float(sys.cable.length)
    tension_0, phi_0, *_ = (float(v) for v in eq.profile.cable_state(0.0))
    tension_L, phi_L, *_ = (float(v) for v in eq.profile.cable_state(length))
    t0, n0 = _unit(phi_0)
    tL, nL = _unit(phi_L)
    low = sys.lower_end.body
    top = body_blocks(GlideBody(sys.body, "body", g), eq.bodies[0], eq.stream_speed,
                      eq.path_angle, g, -tension_L * tL)
    lower = body_blocks(GlideBody(low, "lower body", g), eq.bodies[1], eq.stream_speed,
                        eq.path_angle, g, tension_0 * t0,
                        0.0 if low.is_rigid else low.added_mass)
    ends = ((top, tension_L, tL, nL, -1.0), (lower, tension_0, t0, n0, 1.0))
    masses = (sys.body.mass, low.mass)
    planes = {name: _plane(name, ends, GlideLine(name, length, eq), masses) for name in _PLANES}
    return GlideLinearModel(eq, planes["longitudinal"], planes["lateral"], (top, lower))


class _Assembly:
    """Rows and columns of a plane's ``M, C, K`` filled by name."""

    def __init__(self, unknowns, rows):
        self.unknowns, self.rows = tuple(unknowns), tuple(rows)
        n = len(self.unknowns)
        self.M, self.C, self.K = (np.zeros((n, n)) for _ in range(3))

    def add(self, rows, column, m=0.0, c=0.0, k=0.0):
        j = self.unknowns.index(column)
        r = [self.rows.index(name) for name in rows]
        for matrix, v in ((self.M, m), (self.C, c), (self.K, k)):
            matrix[r, j] += v


def _plane(plane, ends, line, masses):
    """One plane's matrices (see the module's text): the bodies' rows, the line's tangential
    equation (in the plane) and the propagator's two rows."""
    forces, rotations = _PLANES[plane]
    in_plane = plane == "longitudinal"
    q, qp = ("zeta", "zeta'") if in_plane else ("y", "y'")
    names = ("top", "lower")
    unknowns, rows = [], []
    for (end, *_), who in zip(ends, names):
        dofs = forces + (rotations if end.rigid else ())
        rows += [f"{who} {k}" for k in dofs]
        unknowns += [f"{who} eps{k - 3}" for k in rotations if end.rigid]
    if in_plane:
        unknowns += ["u", "tau lower", "tau top"]
        rows += ["tangential"]
    unknowns += [f"{q} lower", f"{qp} lower", f"{q} top", f"{qp} top"]
    rows += ["line", "line'"]
    a = _Assembly(unknowns, rows)
    for (end, tension, t, n, sign), who in zip(ends, names):
        dofs = forces + (rotations if end.rigid else ())
        body_rows = [f"{who} {k}" for k in dofs]

        def block(vector6, column):  # the body's B(sigma) applied to a unit motion
            a.add(body_rows, column, *(X[list(dofs)] @ vector6 for X in (end.M, end.C, end.K)))

        def pull(vector3, column):  # the line's force on the body: -Q dF
            a.add(body_rows, column, k=-(end.Q[list(dofs)] @ vector3))

        for k in rotations if end.rigid else ():
            block(np.eye(6)[k], f"{who} eps{k - 3}")
        if in_plane:
            block(np.concatenate([t, np.zeros(3)]), "u")
            block(np.concatenate([n, np.zeros(3)]), f"{q} {who}")
            pull(sign * t, f"tau {who}")
            pull(sign * tension * n, f"{qp} {who}")
        else:
            block(np.eye(6)[1], f"{q} {who}")
            pull(sign * tension * np.eye(3)[1], f"{qp} {who}")
    if in_plane:  # tau(L) - tau(0) - (m L s^2 + C_t s) u + h (zeta(L) - zeta(0)) = 0
        mass, damping, h = line.tangential()
        a.add(["tangential"], "tau top", k=1.0)
        a.add(["tangential"], "tau lower", k=-1.0)
        a.add(["tangential"], "u", m=-mass, c=-damping)
        a.add(["tangential"], f"{q} top", k=h)
        a.add(["tangential"], f"{q} lower", k=-h)
    a.add(["line"], f"{q} top", k=1.0)  # (q, q')(L) - E (q, q')(0) = 0: E in the function
    a.add(["line'"], f"{qp} top", k=1.0)
    index = a.unknowns.index
    return GlidePlaneModel(plane, a.unknowns, a.M, a.C, a.K,
                           (a.rows.index("line"), a.rows.index("line'")),
                           (index(f"{q} lower"), index(f"{qp} lower")), line,
                           ends[0][1], masses, a.rows,
                           tuple((end, t, n) for end, _, t, n, _ in ends))
