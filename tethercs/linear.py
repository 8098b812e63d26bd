"""Linearisation: an equilibrium becomes the linear model of each plane of motion.

This is the single place where the physics is linearised; every analysis (exact roots, frequency
responses, lumped models, design) reads the :class:`LinearModel` built here.

The cable
    Each plane has a :class:`CableLine`: the coefficients of the cable's normal-displacement
    equation ``T y'' + G y' - (m sigma^2 + c sigma + e) y = 0`` along the arc length (a
    transmission line whose propagation constant and impedance vary along it), with the local
    density and wind; ``e`` and the coupled theory's altitude loads carry the change of the
    loads with the height of a moving element (:meth:`CableLine.altitude_loads`).

The body
    Each plane has a :class:`PlaneModel`: matrices M, C, K such that the body end condition is
    ``A(sigma) q = 0`` with ``A(sigma) = M sigma^2 + C sigma + K + T0 (y'(L)/y(L)) e1 e1^T``,
    where ``y'(L)/y(L)`` is the cable's log-derivative at the attachment point (the cable is the
    body's termination and enters only the first coordinate). M, C, K are not typed in: they are
    the projection ``J^T A6 J`` of the 6-DOF linearised Newton-Euler equations ``A6(sigma) X``
    of the body on the coordinates ``q`` of the plane, where ``X = J q`` keeps the attachment
    point on the cable's normal plane (the tension perturbation is the constraint reaction and
    does no work). In a stratified fluid or a sheared wind the stiffness includes the change of
    the buoyancy and of the aerodynamic loads with the height of the body's centre of buoyancy,
    where it meets the fluid as in the statics (``analysis.stratification``).

Frames: the flight frame F is the trim stability frame of the body, x forward (upwind),
y starboard, z down. Body-axes vectors are rotated into F by the trim pitch. The 6-DOF
perturbation is ``X = (d, eps)``: displacement of the mass centre and small rotation
``eps = (phi, theta, psi)``, both in F.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .equilibrium import meets_fluid_at_buoyancy
from .errors import CaseError
from .lower_end import refuse_free
from .model import LATERAL_DERIVATIVES, LONGITUDINAL_DERIVATIVES, PLANES
from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS, Signal, _signal_indices  # noqa: F401

__all__ = [
    "CableLine",
    "PlaneModel",
    "LinearModel",
    "AerodynamicDerivatives",
    "linearize",
    "body_gust_loads",
    "pitch_rotation",
    "cross_matrix",
    "nondimensional_derivatives",
    "dimensional_derivatives",
    "assemble_6dof",
    "plane_basis",
    "project",
    "Signal",
    "PlaneSignals",
    "plane_signals",
    "INPUT_SIGNALS",
    "OUTPUT_SIGNALS",
]

X_HAT, Y_HAT, Z_HAT = np.eye(3)

COORDINATES = {"longitudinal": ("zeta_A", "theta"), "lateral": ("y_A", "phi", "psi")}

# Rows of the coefficient vector (X, Y, Z forces; L, M, N moments) and columns of the
# perturbation vector (u, v, w; p, q, r; their time derivatives) addressed by derivative names.
_AXIS_ROW = {"x": 0, "Y": 1, "z": 2, "l": 3, "m": 4, "n": 5}
_VARIABLE_COLUMN = {"u": 0, "v": 1, "w": 2, "p": 3, "q": 4, "r": 5,
                    "a1": 6, "a2": 7, "a3": 8, "alpha1": 9, "alpha2": 10, "alpha3": 11}
# Rows of the speed derivatives C_xu, C_zu, C_mu, which the "coefficient_only" reading corrects.
_SPEED_ROWS = (0, 2, 4)
# t* = factor * b / U for each time-scale convention.
_TIME_SCALE_FACTOR = {"half_length": 0.5, "length": 1.0}
# Composite Gauss-Legendre rule for integrals along the cable (exact for polynomials of degree
# 31 on each of the panels; the coefficients are smooth along the cable).
_PANELS, _NODES_PER_PANEL = 8, 16


@functools.lru_cache(maxsize=None)
def _gauss_legendre(n):
    """Gauss-Legendre nodes and weights on [-1, 1] (computed once: each costs ~0.6 ms)."""
    return np.polynomial.legendre.leggauss(n)


def _frozen(array):
    """A read-only float copy of ``array`` (model objects are immutable)."""
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


# --------------------------------------------------------------------------------------------
# Small geometric helpers
# --------------------------------------------------------------------------------------------

def pitch_rotation(theta):
    """The rotation from body axes to F for a trim pitch ``theta`` (nose up positive).

    Parameters
    ----------
    theta : float
        Trim pitch [rad].

    Returns
    -------
    ndarray, shape (3, 3)
        ``R`` with ``v_F = R v_body``: ``x = x_b cos(theta) + z_b sin(theta)``,
        ``z = -x_b sin(theta) + z_b cos(theta)``.
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def cross_matrix(v):
    """The matrix of ``a -> v x a``.

    Parameters
    ----------
    v : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (3, 3)
    """
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _top_directions(angle_top):
    """Cable tangent (away from the anchor) and in-plane normal at the top, in F."""
    c, s = math.cos(angle_top), math.sin(angle_top)
    return np.array([-c, 0.0, -s]), np.array([s, 0.0, -c])


# --------------------------------------------------------------------------------------------
# Aerodynamic derivatives
# --------------------------------------------------------------------------------------------

def _derivative_position(name):
    """(row, column) of a derivative name such as ``"C_zq"`` or ``"C_m_alpha2"``."""
    return _AXIS_ROW[name[2]], _VARIABLE_COLUMN[name[3:].lstrip("_")]


def _trim_coefficients(eq):
    """Trim coefficients (C_X0, C_Z0, C_m0) in F; zero when there is no dynamic pressure."""
    body = eq.system.body
    qs = eq.dynamic_pressure * (body.reference_area or 0.0)
    if qs <= 0.0:
        return np.zeros(3)
    return np.array([-eq.drag, -eq.lift, eq.pitching_moment / body.reference_length]) / qs


def _static_derivatives(aerodynamics, alpha):
    """The w-derivatives implied by static curves at angle of attack ``alpha``.

    A w perturbation turns the relative wind by ``w/U``: lift and drag turn with it, so
    ``C_xw = C_L - C_D_alpha``, ``C_zw = -(C_L_alpha + C_D)``, ``C_mw = C_m_alpha``.
    """
    lift, drag, moment = aerodynamics.lift, aerodynamics.drag, aerodynamics.pitching_moment
    return {
        "C_xw": float(lift(alpha)) - float(drag.slope(alpha)),
        "C_zw": -(float(lift.slope(alpha)) + float(drag(alpha))),
        "C_mw": float(moment.slope(alpha)),
    }


def nondimensional_derivatives(eq):
    """The 6 x 12 matrix of nondimensional derivatives at an equilibrium.

    Rows are the coefficients (C_X, C_Y, C_Z, C_l, C_m, C_n); columns the nondimensional
    perturbations (u, v, w)/U, (p, q, r) t*, (du, dv, dw)/dt t*/U, (dp, dq, dr)/dt t*^2, in the
    stability axes F.

    With a derivatives table (``body.derivatives``) its values are used, and with
    ``u_reading = "coefficient_only"`` the speed derivatives C_xu, C_zu, C_mu get ``2 C_X0``,
    ``2 C_Z0``, ``2 C_m0`` (the printed values hold the dynamic pressure fixed). With static
    curves only (``body.aerodynamics``), the w-derivatives follow from the curves at the trim
    angle of attack (``C_xw = C_L0 - C_D_alpha``, ``C_zw = -(C_L_alpha + C_D0)``,
    ``C_mw = C_m_alpha``), the speed derivatives are read as "coefficient_only" (the force scales
    with the dynamic pressure), and rate, acceleration and lateral derivatives are zero: the curves
    say nothing about them. Without either, all are zero.

    Parameters
    ----------
    eq : Equilibrium

    Returns
    -------
    ndarray, shape (6, 12)
    """
    table = np.zeros((6, 12))
    derivatives = operating_derivatives(eq)
    if derivatives is not None:
        values = {n: getattr(derivatives, n)
                  for n in LONGITUDINAL_DERIVATIVES + LATERAL_DERIVATIVES}
        reading = derivatives.u_reading
    elif operating_aerodynamics(eq) is not None:
        values = _static_derivatives(operating_aerodynamics(eq), eq.angle_of_attack)
        reading = "coefficient_only"
    else:
        return table
    for name, value in values.items():
        table[_derivative_position(name)] = value
    if reading == "coefficient_only":
        table[_SPEED_ROWS, 0] += 2.0 * _trim_coefficients(eq)
    return table


def operating_aerodynamics(eq):
    """The static curves of the equilibrium's operating point."""
    if getattr(eq, "aerodynamics", None) is not None:
        return eq.aerodynamics
    return eq.system.body.aerodynamics


def operating_derivatives(eq):
    """The body's stability derivatives at the equilibrium's operating point (the wind at the
    body and the altitude), resolved once per equilibrium."""
    cached = eq.__dict__.get("_derivatives", dataclasses.MISSING)
    if cached is dataclasses.MISSING:
        altitude = float(eq.system.environment.altitude_of(fluid_height(eq)))
        cached = eq.system.body.derivatives_at(body_wind(eq), altitude)
        object.__setattr__(eq, "_derivatives", cached)
    return cached


@dataclass(frozen=True, eq=False)
class AerodynamicDerivatives:
    """Dimensional aerodynamic derivatives in F (SI).

    Attributes
    ----------
    control : ndarray, shape (6, 2)
        Force and moment per radian of elevator ``delta_e`` and rudder ``delta_r`` deflection
        (``q S C_x_delta``, ..., ``q S b C_n_delta``).
    velocity : ndarray, shape (6, 6)
        d(X, Y, Z, L, M, N)/d(u, v, w, p, q, r): force and moment about the mass centre per unit
        body-frame air-relative velocity and rate.
    acceleration : ndarray, shape (6, 6)
        The same per unit linear and angular acceleration (minus the added mass and inertia).
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    control: np.ndarray = field(default_factory=lambda: np.zeros((6, 2)))

    def __post_init__(self):
        for name in ("velocity", "acceleration", "control"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))


def _time_scale_factor(body):
    convention = body.derivatives.time_scale if body.derivatives is not None else "half_length"
    return _TIME_SCALE_FACTOR[convention]


def dimensional_derivatives(eq):
    """Dimensional derivatives from the nondimensional ones, without dividing by U.

    With ``t* = k b / U`` (k = 1/2 or 1) and ``q = rho U^2 / 2``, the scales are ``q S/U =
    rho U S/2`` (velocity), ``q S t* = rho U S k b/2`` (rate), ``q S t*/U = rho S k b/2`` (linear
    acceleration) and ``q S t*^2 = rho S (k b)^2/2`` (angular acceleration), times b for moments,
    so a calm case (U = 0) keeps its added mass and loses nothing else.

    Parameters
    ----------
    eq : Equilibrium

    Returns
    -------
    AerodynamicDerivatives
    """
    body = eq.system.body
    if not body.has_aerodynamics:
        return AerodynamicDerivatives(np.zeros((6, 6)), np.zeros((6, 6)))
    b, speed = body.reference_length, body_wind(eq)
    kb = _time_scale_factor(body) * b
    rows = 0.5 * eq.density * body.reference_area * np.repeat([1.0, b], 3)
    columns = np.repeat([speed, speed * kb, kb, kb * kb], 3)
    table = rows[:, None] * nondimensional_derivatives(eq) * columns[None, :]
    control = rows[:, None] * speed**2 * control_coefficients(eq)
    return AerodynamicDerivatives(velocity=table[:, :6], acceleration=table[:, 6:],
                                  control=control)


# Row (X, Y, Z, L, M, N) and column (elevator, rudder) of each control derivative.
_CONTROL_POSITION = {"C_x_delta": (0, 0), "C_z_delta": (2, 0), "C_m_delta": (4, 0),
                     "C_Y_delta": (1, 1), "C_l_delta": (3, 1), "C_n_delta": (5, 1)}


def control_coefficients(eq):
    """The 6 x 2 nondimensional control derivatives (elevator, rudder columns) at an
    equilibrium: the operating derivatives' ``C_x_delta`` ... ``C_n_delta``, zero without."""
    table = np.zeros((6, 2))
    derivatives = operating_derivatives(eq)
    for name, position in _CONTROL_POSITION.items():
        table[position] = getattr(derivatives, name, 0.0) if derivatives is not None else 0.0
    return table


# --------------------------------------------------------------------------------------------
# Rigid body: 6-DOF Newton-Euler equations and their projection on a plane
# --------------------------------------------------------------------------------------------

def _body_geometry(eq):
    """Attachment, centre of buoyancy and inertia tensor in F."""
    props = mass_properties(eq)
    rotation = pitch_rotation(eq.trim_pitch)
    inertia = rotation @ props.inertia @ rotation.T
    return rotation @ props.attachment, rotation @ props.center_of_buoyancy, inertia


def mass_properties(eq):
    """The body's mass properties at the equilibrium, held in the dynamics (a gas body's
    ballonet air keeps its equilibrium mass: blowers and valves are slow)."""
    props = getattr(eq, "mass_properties", None)
    return eq.system.body.mass_properties() if props is None else props


def _static_stiffness(eq, r_attach, r_buoyancy):
    """Stiffness of the trim loads carried by the rotating body (6 x 6, acting on X).

    Force: the aerodynamic force turns with the body, ``eps x F0``. Moment about the mass centre:
    ``eps x M0 + (eps x r_B) x (-B z) + (eps x r_A) x F_c0``. Weight and buoyancy keep their
    direction. Moved to the left-hand side of ``A6 X = cable force``.
    """
    force_aero = np.array([-eq.drag, 0.0, -eq.lift])
    moment_aero = np.array([0.0, eq.pitching_moment, 0.0])
    buoyancy = -eq.buoyancy * Z_HAT
    cable = -eq.tension_top * _top_directions(eq.angle_top)[0]
    stiffness = np.zeros((6, 6))
    stiffness[:3, 3:] = cross_matrix(force_aero)
    stiffness[3:, 3:] = (cross_matrix(moment_aero)
                         - cross_matrix(buoyancy) @ cross_matrix(r_buoyancy)
                         - cross_matrix(cable) @ cross_matrix(r_attach))
    return stiffness


def assemble_6dof(eq, aero=None):
    """The linearised Newton-Euler equations ``(M6 s^2 + C6 s + K6) X = (dF_c, r_A x dF_c)``.

    The left side collects inertia, aerodynamic increments and trim-load stiffness; the right
    side is the perturbation of the cable force at A (force, and moment about the mass centre).
    The aerodynamic increments act on the body-frame air-relative velocity
    ``dV = s d + V0 x eps`` (``V0 = (U, 0, 0)``), the rates ``s eps`` and their derivatives.

    Parameters
    ----------
    eq : Equilibrium
    aero : AerodynamicDerivatives, optional
        Defaults to :func:`dimensional_derivatives` of ``eq``.

    Returns
    -------
    M6, C6, K6 : ndarray, shape (6, 6)
    """
    if aero is None:
        aero = dimensional_derivatives(eq)
    r_attach, r_buoyancy, inertia = _body_geometry(eq)
    rigid = np.zeros((6, 6))
    rigid[:3, :3] = mass_properties(eq).mass * np.eye(3)
    rigid[3:, 3:] = inertia
    # (dV, omega) = (s I + P0) X: the rotated body sees the wind from a new direction.
    turning = np.zeros((6, 6))
    turning[:3, 3:] = cross_matrix(body_wind(eq) * X_HAT)
    mass = rigid - aero.acceleration
    _check_virtual_mass(mass, rigid)
    damping = -(aero.velocity + aero.acceleration @ turning)
    r_fluid = r_buoyancy if _at_buoyancy(eq) else r_attach
    stiffness = (_static_stiffness(eq, r_attach, r_buoyancy) - aero.velocity @ turning
                 - np.outer(_altitude_loads(eq, aero, r_buoyancy), _altitude_row(r_fluid)))
    return mass, damping, stiffness


def fluid_height(eq):
    """Height above the anchor [m] where the body meets the fluid (density, wind), that of
    the statics (:attr:`tethercs.Equilibrium.fluid_height`); A for a record without one (a
    rigid body along the cable, whose statics take the fluid at its attachment)."""
    height = getattr(eq, "fluid_height", None)
    return eq.height if height is None else height


def _at_buoyancy(eq):
    """Whether the body meets the fluid at its centre of buoyancy (else at A)."""
    return getattr(eq, "fluid_height", None) is not None and meets_fluid_at_buoyancy(eq.system)


def body_wind(eq):
    """Wind speed at the body [m/s] (the profile's speed at its centre of buoyancy)."""
    speed = getattr(eq, "wind_at_body", None)
    return eq.system.environment.wind_speed if speed is None else float(speed)


def stratified(system):
    """Whether the linearisation keeps the altitude dependence of the loads."""
    return system.analysis.stratification == "consistent"


def _altitude_row(r_point):
    """Height change of the body point ``r_point`` (from the mass centre, in F) per unit
    X = (d, eps): ``-(d + eps x r) . z`` (F's z is down)."""
    return np.concatenate([-Z_HAT, cross_matrix(r_point)[2]])


def _altitude_loads(eq, aero, r_buoyancy):
    """d(force, moment about the mass centre)/dh of the body's loads for a climb h of the
    point where it meets the fluid (:func:`fluid_height`).

    Buoyancy (volume cases) ``rho V g`` changes by ``rho' V g`` per metre; the trim aerodynamic
    force and moment scale with the density, ``(rho'/rho) (F0, M0)``; the wind at the new height
    is faster by ``U'``, which the body meets as a u perturbation, ``X_u U'`` (its speed
    derivatives then carry the ``2 F0/U`` of the dynamic pressure). Zero with the paper's
    homogeneous stream.
    """
    sys = eq.system
    env, body = sys.environment, sys.body
    out = np.zeros(6)
    if not stratified(sys):
        return out
    height = fluid_height(eq)
    d_density = float(env.density_gradient_at(env.altitude_of(height)))
    shear = float(env.wind_shear_at(height))
    d_buoyancy = -(body.buoyancy_force(d_density, env.gravity) if body.volume is not None
                   else 0.0) * Z_HAT
    out[:3] += d_buoyancy
    out[3:] += np.cross(r_buoyancy, d_buoyancy)
    if eq.density > 0.0:
        trim = np.array([-eq.drag, 0.0, -eq.lift, 0.0, eq.pitching_moment, 0.0])
        out += d_density / eq.density * trim
    out += np.asarray(aero.velocity)[:, 0] * shear
    return out


def plane_basis(plane, eq):
    """The map J from the coordinates of a plane to the 6-DOF perturbation ``X = (d, eps)``.

    Every column keeps the attachment point A off the cable tangent (``tau0 . d_A = 0``):
    longitudinal ``(zeta_A, theta)``: A moves along the in-plane normal ``n0``, the body pitches
    about A; lateral ``(y_A, phi, psi)``: A moves starboard, the body rolls and yaws about A.

    Parameters
    ----------
    plane : {"longitudinal", "lateral"}
    eq : Equilibrium

    Returns
    -------
    ndarray, shape (6, n)
    """
    r_attach = _body_geometry(eq)[0]
    if plane == "longitudinal":
        translation, rotations = _top_directions(eq.angle_top)[1], np.array([Y_HAT])
    else:
        translation, rotations = Y_HAT, np.array([X_HAT, Z_HAT])
    # A rotation eps about A moves the mass centre by d = -eps x r_A = r_A x eps.
    columns = [np.concatenate([translation, np.zeros(3)])]
    columns += [np.concatenate([cross_matrix(r_attach) @ e, e]) for e in rotations]
    return np.column_stack(columns)


def project(basis, matrix):
    """``J^T A J``: generalised forces along the plane's coordinates (force along the
    translation, moments about A)."""
    return basis.T @ matrix @ basis


# --------------------------------------------------------------------------------------------
# Model objects
# --------------------------------------------------------------------------------------------

def _quadrature(length):
    """Composite Gauss-Legendre nodes and weights on [0, length]."""
    x, w = _gauss_legendre(_NODES_PER_PANEL)
    h = length / _PANELS
    starts = h * np.arange(_PANELS)[:, None]
    return (starts + 0.5 * h * (x + 1.0)).ravel(), np.tile(0.5 * h * w, _PANELS)


@dataclass(frozen=True, eq=False)
class CableLine:
    """The cable of one plane as a line with coefficients varying along the arc length.

    The cable's normal displacement ``y(s)`` for a mode ``exp(sigma t)`` obeys
    ``T y'' + G y' - (m sigma^2 + c sigma) y = 0`` on ``0 <= s <= L`` (anchor at 0, attachment at
    L). In the plane (displacement along the normal ``n``): ``c = c_N = rho d K U sin(phi)`` and
    ``G = G_N = w sin(phi) - rho d K U^2 sin(phi) cos(phi)``; laterally the drag derivative is
    halved: ``c = c_N/2``, ``G = w sin(phi) - rho d K U^2 sin(phi) cos(phi)/2``. ``m`` includes
    the added mass of the fluid and ``w`` is the weight per length in the fluid; ``rho`` and
    ``U`` are those at the height of each point (fluid model, wind profile). In the plane a
    stratified fluid or a sheared wind adds the stiffness ``e`` of :meth:`altitude_stiffness`.

    Attributes
    ----------
    plane : str
    length : float
        Cable length L [m].
    tension_top : float
        Tension at the attachment point T0 [N].
    equilibrium : Equilibrium
        The equilibrium whose profile the coefficients follow.
    """

    plane: str
    length: float
    tension_top: float
    equilibrium: object = field(repr=False)

    def coefficients(self, s):
        """The coefficients at arc positions ``s``.

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m], in [0, L].

        Returns
        -------
        T, G, m, c : ndarray
            Tension [N], first-derivative coefficient [N/m], virtual mass per length [kg/m],
            drag damping per length [N s/m^2], each of the shape of ``s``.
        """
        s = np.asarray(s, dtype=float)
        cable, env = self._cable_and_environment
        tension, angle, density = self._local_state(s)
        speed = self._fluid(s)[0]
        share = 1.0 if self.plane == "longitudinal" else 0.5  # in-line vs cross-line drag
        damping = share * density * cable.diameter * cable.normal_drag_coefficient \
            * speed * np.sin(angle)
        gradient = (cable.weight_per_length(density, env.gravity) * np.sin(angle)
                    - damping * speed * np.cos(angle))
        mass = cable.virtual_mass_per_length(density)
        return (np.array(tension, dtype=float), np.asarray(gradient, dtype=float),
                np.broadcast_to(mass, s.shape).astype(float), np.asarray(damping, dtype=float))

    def tangential_coefficients(self, s):
        """Coefficients of the curvature-coupled in-plane model (:mod:`tethercs.coupled`): the
        coupling and the tangential equation at arc lengths ``s``.

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m].

        Returns
        -------
        kappa : ndarray
            Curvature ``phi'`` of the equilibrium [1/m], from the cable equilibrium equation
            ``T phi' = w cos(phi) + a_n U^2 sin(phi)|sin(phi)|``.
        mass : ndarray
            Mass per length of tangential motion, ``rho_c`` (no added mass along the cable)
            [kg/m].
        damping : ndarray
            Tangential drag derivative ``c_t = rho d_t C_a0 U |cos(phi)|`` [N s/m^2].
        rotation : ndarray
            ``g_t = a_n U^2 sin(phi)|sin(phi)| - c_t U sin(phi)``: tangential load per unit
            rotation of the tangent [N/m].
        """
        s = np.asarray(s, dtype=float)
        cable, env = self._cable_and_environment
        tension, angle, density = self._local_state(s)
        speed = self._fluid(s)[0]
        sin, cos = np.sin(angle), np.cos(angle)
        normal = 0.5 * density * cable.diameter * cable.normal_drag_coefficient * speed**2
        friction = density * cable.friction_length * cable.tangential_drag_coefficient
        weight = cable.weight_per_length(density, env.gravity)
        kappa = (weight * cos + normal * sin * np.abs(sin)) / tension
        damping = friction * speed * np.abs(cos)
        rotation = normal * sin * np.abs(sin) - damping * speed * sin
        mass = np.full(s.shape, float(cable.mass_per_length))
        return kappa, mass, np.asarray(damping, float), np.asarray(rotation, float)

    def tension_gradient(self, s):
        """The equilibrium's tension gradient ``dT/ds = w sin(phi) - F_t`` at arc lengths ``s``,
        with the tangential friction ``F_t = 1/2 rho d_t C_a0 U^2 cos(phi)|cos(phi)|`` [N/m].

        Cable paid out at the anchor lies there with this gradient: the tension at the winch
        falls by ``dT/ds(0)`` per metre paid out.
        """
        s = np.asarray(s, dtype=float)
        cable, env = self._cable_and_environment
        _, angle, density = self._local_state(s)
        speed = self._fluid(s)[0]
        friction = 0.5 * density * cable.friction_length * cable.tangential_drag_coefficient \
            * speed**2 * np.cos(angle) * np.abs(np.cos(angle))
        return cable.weight_per_length(density, env.gravity) * np.sin(angle) - friction

    def altitude_loads(self, s):
        """Load changes per unit climb of a cable element: ``(k_n, k_t)`` at arc lengths ``s``.

        An element displaced by ``dz`` upward meets the density ``rho + rho' dz`` and the wind
        ``U + U' dz`` (the same direction, so the flow angle is unchanged): its weight in the
        fluid changes by ``w' = -rho' A g``, its dynamic pressure by ``q' = rho' U^2/2 +
        rho U U'``. With the normal load ``f_n = -w cos(phi) - q d K sin(phi)|sin(phi)|`` and
        the tangential ``f_t = -w sin(phi) + q d_t C_a0 cos(phi)|cos(phi)|``, the load changes are
        ``-k_n dz`` and ``-k_t dz``:

            k_n = w' cos(phi) + q' d K sin(phi)|sin(phi)|
            k_t = w' sin(phi) - q' d_t C_a0 cos(phi)|cos(phi)|

        The added mass changes too, but it multiplies the equilibrium's zero acceleration: no
        first-order term. Zero laterally (no vertical motion to first order) and with the
        paper's homogeneous stream (``analysis.stratification = "homogeneous"``).

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m].

        Returns
        -------
        k_n, k_t : ndarray
            [N/m^2].
        """
        s = np.asarray(s, dtype=float)
        cable, env = self._cable_and_environment
        zero = np.zeros(s.shape)
        if self.plane != "longitudinal" or not stratified(self.equilibrium.system):
            return zero, zero
        _, angle, density = self._local_state(s)
        speed, shear, d_density = self._fluid(s)
        d_weight = -d_density * cable.area * env.gravity
        d_pressure = 0.5 * d_density * speed**2 + density * speed * shear
        sin, cos = np.sin(angle), np.cos(angle)
        k_n = d_weight * cos + d_pressure * cable.diameter * cable.normal_drag_coefficient \
            * sin * np.abs(sin)
        k_t = d_weight * sin - d_pressure * cable.friction_length \
            * cable.tangential_drag_coefficient * cos * np.abs(cos)
        return np.asarray(k_n + zero, float), np.asarray(k_t + zero, float)

    def altitude_stiffness(self, s):
        """The first-order theory's stiffness of the altitude loads, ``e = k_n cos(phi)``: a
        normal displacement ``zeta`` climbs ``zeta cos(phi)``, so the line equation becomes
        ``T y'' + G y' - (m sigma^2 + c sigma + e) y = 0`` [N/m^2] (0 laterally)."""
        s = np.asarray(s, dtype=float)
        k_n, _ = self.altitude_loads(s)
        return k_n * np.cos(self._local_state(s)[1])

    def _fluid(self, s):
        """Wind speed, its shear dU/dz and the density gradient at the cable points ``s``."""
        env = self._cable_and_environment[1]
        height = np.broadcast_to(self._profile.cable_state(s)[3], s.shape)
        return (np.asarray(env.wind_at(height), float),
                np.asarray(env.wind_shear_at(height), float),
                np.asarray(env.density_gradient_at(env.altitude_of(height)), float))

    @property
    def _cable_and_environment(self):
        system = self.equilibrium.system
        return system.cable, system.environment

    def _local_state(self, s):
        """Tension, elevation and fluid density of the equilibrium at arc lengths ``s``."""
        profile = self._profile
        tension, angle, _, _ = (np.broadcast_to(a, s.shape) for a in profile.cable_state(s))
        return tension, angle, np.broadcast_to(profile.density_along(s), s.shape)

    def gust_loads(self, s):
        """Normal load per length on the cable per unit gust velocity component.

        A uniform gust ``g`` (the perturbation of the air's velocity, in F) changes the cable's
        air-relative velocity by ``-g``. The cross-flow drag, linearised, is ``-c`` times the
        normal component of the air-relative velocity (the same ``c`` as in
        :meth:`coefficients`), so the gust adds the load ``c (g . e)`` along the displacement
        direction ``e``: in the plane ``e = n = (sin phi, 0, -cos phi)`` in F, laterally
        ``e = y``. Tangential components only change the tension, which the first-order theory
        leaves out.

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m], in [0, L].

        Returns
        -------
        ndarray, shape ``(k,) + s.shape``
            Load per length per unit gust [N s/m^2]: ``k = 2`` rows for (u_gust, w_gust)
            in the plane, ``k = 1`` row for v_gust laterally.
        """
        s = np.asarray(s, dtype=float)
        damping = self.coefficients(s)[3]
        if self.plane != "longitudinal":
            return damping[None, ...]
        angle = self._local_state(s)[1]
        return np.stack([damping * np.sin(angle), -damping * np.cos(angle)])

    def tangential_gust_loads(self, s):
        """Load per length along the cable per unit gust (u_gust, w_gust), for the
        curvature-coupled model: the linearised tangential drag ``c_t (g . t)`` with the
        tangent ``t = (-cos phi, 0, -sin phi)`` in F and ``c_t`` of
        :meth:`tangential_coefficients`.

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m], in [0, L].

        Returns
        -------
        ndarray, shape ``(2,) + s.shape``
            [N s/m^2].
        """
        s = np.asarray(s, dtype=float)
        c_t = np.asarray(self.tangential_coefficients(s)[2], dtype=float)
        angle = self._local_state(s)[1]
        return np.stack([-c_t * np.cos(angle), -c_t * np.sin(angle)])

    @property
    def _profile(self):
        """The object with ``cable_state`` and ``density_along``: the equilibrium's profile (or
        the equilibrium itself, for stand-ins that carry them directly)."""
        eq = self.equilibrium
        return eq if hasattr(eq, "cable_state") else eq.profile

    @functools.cached_property
    def _slowness(self):
        """Quadrature nodes' weights times ``sqrt(m/T)``, and ``c/(2m)`` at the nodes."""
        s, weights = _quadrature(self.length)
        tension, _, mass, damping = self.coefficients(s)
        return weights * np.sqrt(mass / tension), damping / (2.0 * mass)

    @property
    def travel_time(self):
        """Wave travel time along the cable, the integral of ``sqrt(m/T) ds`` [s]."""
        return float(np.sum(self._slowness[0]))

    @property
    def asymptote(self):
        """Abscissa of the high-frequency chain of cable roots [rad/s].

        The travel-time-weighted mean of the drag decay rate ``-c/(2m)``; 0 without fluid.
        """
        weights, rate = self._slowness
        return float(-np.sum(weights * rate) / np.sum(weights))


@rich_display
@dataclass(frozen=True, eq=False)
class PlaneModel:
    """The body end condition of one plane: ``A(sigma) q = 0``.

    ``A(sigma) = M sigma^2 + C sigma + K + T0 (y'(L)/y(L)) e1 e1^T``, with ``y`` the cable's mode
    shape in the plane (see :meth:`end_matrix`).

    Attributes
    ----------
    plane : str
        ``"longitudinal"`` or ``"lateral"``.
    coordinates : tuple of str
        ``("zeta_A", "theta")``: attachment displacement along the in-plane normal
        ``n0 = (sin phi_t, 0, -cos phi_t)`` [m] and pitch [rad]; or ``("y_A", "phi", "psi")``:
        attachment displacement to starboard [m], roll and yaw [rad].
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness in the coordinates, without the cable term.
    cable : CableLine
    tension_top : float
        T0 [N].
    J : ndarray, shape (6, n)
        The 6-DOF perturbation ``X = (d, eps) = J q`` in F.
    M6, C6, K6 : ndarray, shape (6, 6)
        The linearised Newton-Euler matrices (force, and moment about the mass centre) without
        the cable force: ``(M6 s^2 + C6 s + K6) X`` equals the cable force perturbation plus any
        added external load.
    """

    plane: str
    coordinates: tuple
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    cable: CableLine
    tension_top: float
    J: np.ndarray
    M6: np.ndarray
    C6: np.ndarray
    K6: np.ndarray

    def __post_init__(self):
        for name in ("M", "C", "K", "J", "M6", "C6", "K6"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    def end_matrix(self, sigma, log_derivative):
        """``A(sigma)`` for given cable top log-derivatives, vectorised.

        Parameters
        ----------
        sigma : array_like, complex
            Laplace variable [rad/s].
        log_derivative : array_like, complex
            ``y'(L)/y(L)`` of the cable at each ``sigma`` [1/m] (``1/L`` for a massless string).

        Returns
        -------
        ndarray, shape ``sigma.shape + (n, n)``
        """
        sigma = np.asarray(sigma)[..., None, None]
        out = self.M * sigma**2 + self.C * sigma + self.K + 0j
        out[..., 0, 0] += self.tension_top * np.asarray(log_derivative)
        return out

    def _summary(self):
        return (f"{self.plane} ({', '.join(self.coordinates)}): top tension "
                f"{self.tension_top:.6g} N")

    def _rows(self):
        """(plane, coordinates, matrix, entries) for M, C and K in SI."""
        coords = ", ".join(self.coordinates)
        return [(self.plane, coords, name, _matrix_text(getattr(self, name)))
                for name in ("M", "C", "K")]

    def _table(self):
        return Table(f"{self.plane} body end condition, top tension {self.tension_top:.6g} N",
                     ("plane", "coordinates", "matrix", "entries (SI)"), self._rows())


@rich_display
@dataclass(frozen=True, eq=False)
class LinearModel:
    """The linear model of a tethered system about its equilibrium.

    Attributes
    ----------
    equilibrium : Equilibrium
    longitudinal, lateral : PlaneModel
    aerodynamics : AerodynamicDerivatives
        The dimensional derivatives (for gust inputs).
    time_scale : float or None
        The derivatives' time scale t* [s] (``b/(2U)`` or ``b/U``); None in calm air or without a
        reference length. ``sigma t*`` is the paper's nondimensional root.
    """

    equilibrium: object = field(repr=False)
    longitudinal: PlaneModel
    lateral: PlaneModel
    aerodynamics: AerodynamicDerivatives
    time_scale: float | None

    def plane(self, name):
        """The :class:`PlaneModel` of ``name`` ("longitudinal" or "lateral").

        Raises
        ------
        CaseError
            For any other name.
        """
        if name not in PLANES:
            raise CaseError("plane", name, "one of 'longitudinal', 'lateral'")
        return getattr(self, name)

    def signals(self, name):
        """The named inputs and outputs of a plane and their maps; see :func:`plane_signals`.

        Parameters
        ----------
        name : {"longitudinal", "lateral"}

        Returns
        -------
        PlaneSignals
        """
        return plane_signals(self, name)

    def _summary(self):
        t_star = "" if self.time_scale is None else f", t* {self.time_scale:.4g} s"
        name = self.equilibrium.system.name or "case"
        return (f"{name}: {self.longitudinal._summary()}; "
                f"lateral ({', '.join(self.lateral.coordinates)}){t_star}")

    def _table(self):
        t_star = "none" if self.time_scale is None else f"{self.time_scale:.4g} s"
        return Table(f"Linear model of {self.equilibrium.system.name or 'the case'} "
                     f"(t* = {t_star})", ("plane", "coordinates", "matrix", "entries (SI)"),
                     self.longitudinal._rows() + self.lateral._rows())


def _matrix_text(matrix):
    """A small matrix on one line, 4 significant digits."""
    return np.array2string(np.asarray(matrix), separator=", ", max_line_width=10**6,
                           formatter={"float_kind": lambda v: f"{v:.4g}"}).replace("\n", "")


def _plane_model(plane, eq, matrices):
    basis = plane_basis(plane, eq)
    mass, damping, stiffness = (project(basis, a) for a in matrices)
    cable = CableLine(plane=plane, length=eq.system.cable.length,
                      tension_top=eq.tension_top, equilibrium=eq)
    return PlaneModel(plane=plane, coordinates=COORDINATES[plane], M=mass, C=damping,
                      K=stiffness, cable=cable, tension_top=eq.tension_top, J=basis,
                      M6=matrices[0], C6=matrices[1], K6=matrices[2])


def _time_scale(eq):
    body, speed = eq.system.body, body_wind(eq)
    if speed <= 0.0 or body.reference_length is None:
        return None
    return _time_scale_factor(body) * body.reference_length / speed


def _check_virtual_mass(mass, rigid):
    """Refuse acceleration derivatives that leave the body a non-positive mass or inertia: its
    equations would have no finite rates (every solver downstream would diverge).

    The eigenvalues are those of the mass matrix scaled by the rigid body's own masses and
    moments of inertia (the identity without derivatives), so the test does not depend on units
    or on how the masses compare with the inertias.
    """
    scale = 1.0 / np.sqrt(np.diag(rigid))
    smallest = float(np.min(np.linalg.eigvals(scale[:, None] * mass * scale[None, :]).real))
    if not smallest > 1e-9:
        raise CaseError("body.derivatives", "the acceleration derivatives",
                        "added masses that leave the body's mass and inertia positive (the "
                        "mass matrix minus the acceleration derivatives, relative to the body's "
                        f"own, has an eigenvalue {smallest:.3g}): check the signs and sizes of "
                        "C_xa1, C_za3, C_m_alpha2, C_Ya2, C_l_alpha1, C_n_alpha3 and their "
                        "cross terms")


def linearize(sys_or_equilibrium):
    """The linear model of a tethered system about its static equilibrium.

    Parameters
    ----------
    sys_or_equilibrium : TetheredSystem or Equilibrium
        A system (its equilibrium is solved) or an equilibrium already solved.

    Returns
    -------
    LinearModel

    Raises
    ------
    EquilibriumError
        When the system has no equilibrium.

    Examples
    --------
    >>> import tethercs as tc
    >>> model = tc.linearize(tc.load_case("delaurier1972"))
    >>> model.plane("longitudinal").coordinates
    ('zeta_A', 'theta')
    """
    eq = sys_or_equilibrium
    refuse_free(getattr(eq, "system", eq), "the anchored linear model (tc.linearize)")
    if hasattr(eq, "equilibrium") and callable(eq.equilibrium):
        eq = eq.equilibrium()
    if not hasattr(eq, "tension_top"):
        raise TypeError("linearize() needs a TetheredSystem or an Equilibrium, not "
                        + type(sys_or_equilibrium).__name__)
    aero = dimensional_derivatives(eq)
    matrices = assemble_6dof(eq, aero)
    return LinearModel(equilibrium=eq,
                       longitudinal=_plane_model("longitudinal", eq, matrices),
                       lateral=_plane_model("lateral", eq, matrices),
                       aerodynamics=aero, time_scale=_time_scale(eq))


# --------------------------------------------------------------------------------------------
# Named inputs and outputs of each plane
# --------------------------------------------------------------------------------------------

# 6-DOF rows: what each load input pushes on (force x, y, z; moment x, y, z).
_LOAD_ROWS = {"F_x": 0, "F_y": 1, "F_z": 2, "M_x": 3, "M_y": 4, "M_z": 5}
# Velocity column of each gust input in the derivative matrices (u, v, w).
_GUST_COLUMNS = {"u_gust": 0, "v_gust": 1, "w_gust": 2}
_GUST_ORDER = {"longitudinal": ("u_gust", "w_gust"), "lateral": ("v_gust",)}
_ANCHOR_INPUT = {"longitudinal": "x_anchor", "lateral": "y_anchor"}
_WINCH_INPUT = "winch_l"
_TENSIONS = ("tension_A", "tension_anchor")  # uniform in the paper's theory
_CONTROL_INPUTS = {"delta_e": 0, "delta_r": 1}  # column of AerodynamicDerivatives.control
# Output -> (coordinate index, derivative order) for outputs read off the coordinates.
_COORDINATE_OUTPUTS = {
    "theta": (1, 0), "q": (1, 1), "zeta_A": (0, 0),
    "phi": (1, 0), "psi": (2, 0), "p": (1, 1), "r": (2, 1), "y_A": (0, 0),
}
_CM_OUTPUTS = {"x_cm": 0, "y_cm": 1, "z_cm": 2}


@dataclass(frozen=True, eq=False)
class PlaneSignals:
    """Named inputs and outputs of one plane, as linear maps on its coordinates.

    With ``q`` the plane's coordinates (:attr:`PlaneModel.coordinates`) and ``u`` the inputs,
    the body end condition with inputs is

        ``A(sigma) q = body_load u + (cable force at A due to u)``,

    where the cable is loaded by ``cable_load(s) u`` per length and its anchor moves by
    ``anchor u``. The outputs are

        ``y = O0 q + O1 sigma q + O2 sigma^2 q + S (y'(0), y'(L)) + D u``

    with ``(O0, O1, O2) = output_state``, ``S = output_slope`` acting on the cable slopes at the
    anchor and at the top, and ``D = output_input``.

    A winch input pays out the length ``l = winch u`` at the anchor. In the paper's theory the
    cable cannot move along itself, so the body translates along the cable's top tangent by
    ``l``: the body end condition gains the load ``(L0 + L1 sigma + L2 sigma^2) l`` with
    ``(L0, L1, L2) = winch_load`` (minus the 6-DOF matrices acting on that translation) and the
    outputs the terms ``(P0 + P1 sigma + P2 sigma^2) l``, ``(P0, P1, P2) = winch_output``.
    In the coupled theory the cable's anchor moves along its tangent (``u(0) = l``) and the
    body's coordinates carry its motion along the cable: ``winch_load`` is zero and the tension
    at the anchor is the cable's own, ``output_anchor_tension`` times ``tau(0)``. Either way
    the winch's tension falls by the static gradient ``dT/ds(0)`` per metre of cable paid out
    past it, and the cable's angle there by its curvature ``kappa(0)`` (in ``P0``).

    Attributes
    ----------
    plane : str
    inputs, outputs : tuple of Signal
    body_load : ndarray, shape (n, n_in)
        Generalised force per unit input [N or N m per unit]: force along the translation
        coordinate, moments about A. Gusts enter through the velocity derivatives with the
        air-relative velocity changed by ``-gust``.
    gust : ndarray, shape (k, n_in)
        Gust velocity components (the rows of :meth:`CableLine.gust_loads`) per unit input.
    anchor : ndarray, shape (n_in,)
        Anchor displacement along the cable's normal (or y) per unit input.
    output_state : ndarray, shape (3, n_out, n)
    output_slope : ndarray, shape (n_out, 2)
    output_input : ndarray, shape (n_out, n_in)
    winch : ndarray, shape (n_in,)
        Cable length paid out at the anchor per unit input.
    winch_load : ndarray, shape (3, n)
        Coefficients of 1, sigma, sigma^2 of the generalised force per metre paid out.
    winch_output : ndarray, shape (3, n_out)
        Coefficients of 1, sigma, sigma^2 of the outputs per metre paid out.
    output_anchor_tension : ndarray, shape (n_out,)
        Outputs per newton of the cable's tension perturbation at its anchor end.
    cable : CableLine
    """

    plane: str
    inputs: tuple
    outputs: tuple
    body_load: np.ndarray
    gust: np.ndarray
    anchor: np.ndarray
    output_state: np.ndarray
    output_slope: np.ndarray
    output_input: np.ndarray
    winch: np.ndarray
    winch_load: np.ndarray
    winch_output: np.ndarray
    output_anchor_tension: np.ndarray
    cable: CableLine = field(repr=False)

    def __post_init__(self):
        for name in ("body_load", "gust", "anchor", "output_state", "output_slope",
                     "output_input", "winch", "winch_load", "winch_output",
                     "output_anchor_tension"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def input_names(self):
        return tuple(sig.name for sig in self.inputs)

    @property
    def output_names(self):
        return tuple(sig.name for sig in self.outputs)

    @property
    def has_gust(self):
        """True when an input loads the cable (a gust)."""
        return bool(np.any(self.gust))

    def cable_load(self, s):
        """Normal load per length on the cable per unit input [N/m per unit].

        Parameters
        ----------
        s : array_like
            Arc length from the anchor [m].

        Returns
        -------
        ndarray, shape ``(n_in,) + s.shape``
        """
        loads = self.cable.gust_loads(s)
        return np.tensordot(self.gust.T, loads, axes=1)

    def select(self, inputs=None, outputs=None):
        """The same maps restricted to some inputs and outputs, in the order given.

        Parameters
        ----------
        inputs, outputs : str or sequence of str, optional
            Signal names; None keeps all.

        Returns
        -------
        PlaneSignals

        Raises
        ------
        CaseError
            For a name that is not a signal of the plane (the message lists the allowed
            names).
        """
        i = _signal_indices(inputs, self.input_names, "inputs", self.plane)
        o = _signal_indices(outputs, self.output_names, "outputs", self.plane)
        return PlaneSignals(
            plane=self.plane, inputs=tuple(self.inputs[k] for k in i),
            outputs=tuple(self.outputs[k] for k in o), body_load=self.body_load[:, i],
            gust=self.gust[:, i], anchor=self.anchor[i],
            output_state=self.output_state[:, o, :], output_slope=self.output_slope[o],
            output_input=self.output_input[np.ix_(o, i)], winch=self.winch[i],
            winch_load=self.winch_load, winch_output=self.winch_output[:, o],
            output_anchor_tension=self.output_anchor_tension[o], cable=self.cable)


def _input_loads(plane, aero):
    """6-DOF external load per unit input (force, moment about the mass centre), and the gust
    and anchor selection of each input."""
    names = [sig.name for sig in INPUT_SIGNALS[plane]]
    gusts = _GUST_ORDER[plane]
    loads = np.zeros((6, len(names)))
    gust = np.zeros((len(gusts), len(names)))
    anchor = np.zeros(len(names))
    winch = np.array([float(name == _WINCH_INPUT) for name in names])
    for j, name in enumerate(names):
        if name in _GUST_COLUMNS:
            # The air-relative velocity changes by -gust: the velocity derivatives times -1.
            loads[:, j] = -aero.velocity[:, _GUST_COLUMNS[name]]
            gust[gusts.index(name), j] = 1.0
        elif name in _LOAD_ROWS:
            loads[_LOAD_ROWS[name], j] = 1.0
        elif name in _CONTROL_INPUTS:
            loads[:, j] = aero.control[:, _CONTROL_INPUTS[name]]
        elif name == _ANCHOR_INPUT[plane]:
            anchor[j] = 1.0
    return loads, gust, anchor, winch


def body_gust_loads(plane, aero):
    """The plane's gust inputs acting on the body alone, as its load inputs.

    The body part of each gust input of :func:`_input_loads` (the cable's part dropped): a gust
    on the body only is its load inputs mixed by these columns.

    Parameters
    ----------
    plane : {"longitudinal", "lateral"}
    aero : AerodynamicDerivatives

    Returns
    -------
    load_inputs : list of str
        The plane's body force and moment inputs (``F_x``, ...).
    gust_inputs : list of str
        The plane's gust inputs (``u_gust``, ...).
    mix : ndarray, shape (len(load_inputs), len(gust_inputs))
        Load input per unit gust input [N s/m or N s].
    """
    names = [sig.name for sig in INPUT_SIGNALS[plane]]
    loads = _input_loads(plane, aero)[0]
    forces = [name for name in names if name in _LOAD_ROWS]
    gusts = list(_GUST_ORDER[plane])
    mix = np.array([[loads[_LOAD_ROWS[f], names.index(g)] for g in gusts] for f in forces])
    return forces, gusts, mix


def _output_maps(plane, pm, basis, tangent, loads, tangential):
    """(O0, O1, O2), slope and feedthrough matrices of the plane's outputs, on the coordinates
    that ``basis`` maps to the 6-DOF perturbation (with the tension at the anchor the cable's
    own when ``tangential``, else the tension at A)."""
    names = [sig.name for sig in OUTPUT_SIGNALS[plane]]
    n = basis.shape[1]
    state = np.zeros((3, len(names), n))
    slope = np.zeros((len(names), 2))
    direct = np.zeros((len(names), loads.shape[1]))
    for k, name in enumerate(names):
        if name in _COORDINATE_OUTPUTS:
            index, order = _COORDINATE_OUTPUTS[name]
            state[order, k, index] = 1.0
        elif name in _CM_OUTPUTS:
            state[0, k] = basis[_CM_OUTPUTS[name]]
        elif name == "cable_angle_anchor":
            slope[k, 0] = 1.0
        elif name == "cable_angle_top":
            slope[k, 1] = 1.0
        elif name == "tension_A" or (name == "tension_anchor" and not tangential):
            # Force balance along the cable: A6 X = dF_c + f_ext with tangent . dF_c = -dT.
            for order, matrix in enumerate((pm.K6, pm.C6, pm.M6)):
                state[order, k] = -tangent @ (matrix[:3] @ basis)
            direct[k] = tangent @ loads[:3]
    return state, slope, direct


def _sliding_loads(line):
    """Tangential drag and inertia of the whole cable sliding along itself, per unit speed
    and acceleration: the integrals of ``c_t`` and ``rho_c`` over the arc length."""
    s, weights = _quadrature(line.length)
    _, mass, damping, _ = line.tangential_coefficients(s)
    return np.array([weights @ damping, weights @ mass])


def _winch_maps(plane, pm, basis, tangent, tangential):
    """(winch_load, winch_output, output_anchor_tension) of :class:`PlaneSignals`."""
    names = [sig.name for sig in OUTPUT_SIGNALS[plane]]
    load, direct = np.zeros((3, basis.shape[1])), np.zeros((3, len(names)))
    cable_tension = np.array([float(tangential and n == "tension_anchor") for n in names])
    if _WINCH_INPUT not in [sig.name for sig in INPUT_SIGNALS[plane]]:
        return load, direct, cable_tension
    if not tangential:
        load, direct = _body_translation(names, pm, basis, tangent)
    # the cable paid out lies at the anchor with the equilibrium's gradient and curvature
    past_winch = {"tension_anchor": pm.cable.tension_gradient(0.0),
                  "cable_angle_anchor": pm.cable.tangential_coefficients(0.0)[0]}
    for k, name in enumerate(names):
        direct[0, k] -= float(past_winch.get(name, 0.0))
    return load, direct, cable_tension


def _body_translation(names, pm, basis, tangent):
    """The paper's winch: the body moved along the cable's top tangent by the length paid
    out, its load on the coordinates and its outputs (the whole cable sliding along itself
    adds its mass and friction to the tension at the anchor)."""
    shift = np.concatenate([tangent, np.zeros(3)])
    matrices = (pm.K6, pm.C6, pm.M6)
    load = np.array([-basis.T @ (m @ shift) for m in matrices])
    direct = np.zeros((3, len(names)))
    for k, name in enumerate(names):
        if name in _CM_OUTPUTS:
            direct[0, k] = shift[_CM_OUTPUTS[name]]
        elif name in _TENSIONS:
            direct[:, k] = [-tangent @ (m[:3] @ shift) for m in matrices]
        if name == "tension_anchor":
            direct[1:, k] -= _sliding_loads(pm.cable)
    return load, direct


def plane_signals(model, plane, basis=None, tangential=False):
    """The named inputs and outputs of one plane and their linear maps.

    Inputs (see :data:`INPUT_SIGNALS`): gusts, a force and moment on the body, a transverse
    motion of the anchor, a control-surface deflection and, in the plane, the winch.
    Outputs (:data:`OUTPUT_SIGNALS`): body displacements, attitude and rates, the attachment
    displacement, the cable angle at the anchor and at the top and, in the plane, the
    tension perturbation at the attachment and at the anchor.

    Parameters
    ----------
    model : LinearModel
    plane : {"longitudinal", "lateral"}
    basis : ndarray, shape (6, n), optional
        The coordinates' map to the 6-DOF perturbation, when they are not the plane's own
        (``PlaneModel.J``): e.g. the three in-plane coordinates of the coupled model.
    tangential : bool
        The coordinates include the attachment's motion along the cable and the cable carries
        its tension perturbation (the coupled theory): the winch then moves the cable's anchor
        along the cable, and the tension at the anchor is the cable's. Otherwise (the paper's
        theory) the winch moves the body along the cable and the tension is uniform.

    Returns
    -------
    PlaneSignals

    Examples
    --------
    >>> import tethercs as tc
    >>> sig = tc.linearize(tc.load_case("delaurier1972")).signals("lateral")
    >>> sig.input_names
    ('v_gust', 'F_y', 'M_x', 'M_z', 'y_anchor', 'delta_r')
    """
    pm = model.plane(plane)
    basis = pm.J if basis is None else np.asarray(basis, float)
    loads, gust, anchor, winch = _input_loads(plane, model.aerodynamics)
    tangent = _top_directions(model.equilibrium.angle_top)[0]
    state, slope, direct = _output_maps(plane, pm, basis, tangent, loads, tangential)
    winch_load, winch_output, cable_tension = _winch_maps(plane, pm, basis, tangent, tangential)
    signals = PlaneSignals(plane=plane, inputs=INPUT_SIGNALS[plane],
                           outputs=OUTPUT_SIGNALS[plane], body_load=basis.T @ loads, gust=gust,
                           anchor=anchor, output_state=state, output_slope=slope,
                           output_input=direct, winch=winch, winch_load=winch_load,
                           winch_output=winch_output, output_anchor_tension=cable_tension,
                           cable=pm.cable)
    if not model.equilibrium.system.cable.bodies:
        return signals
    # the exact responses through bodies along the cable have no winch yet
    return signals.select([n for n in signals.input_names if n != _WINCH_INPUT],
                          [n for n in signals.output_names if n != "tension_anchor"])
