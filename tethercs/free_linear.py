"""The linear model of a free system in its steady vertical flight (the paper's theory).

In the frame moving with the system the stream is vertical and the cable hangs straight along
it, from the lower body (arc length 0) to the top body (``L``). Both horizontal planes are
alike: ``"longitudinal"`` is the body's x-z plane (pitch, ``I_yy``), ``"lateral"`` its y-z
plane (roll, ``I_xx``).

Cable. A horizontal displacement ``y(s, t)`` obeys ``m y_tt = (T y_s)_s + f y_s``: the skin
friction ``f`` (per length, along the cable) turns with the element, and the tension grows by
the weight and the friction, ``T_s = w - f``: so ``m y_tt = T y_ss + w y_s``. The cross-flow
drag ``rho d K |V_n| V_n / 2`` is quadratic in the normal relative velocity: along the stream
(``phi = 0`` in MODEL section 3, ``c_N = rho d K U sin(phi)``) its linear damping vanishes.
So the cable line has ``G = w`` and ``c = 0``; the bodies' drag damps the system.

Top body (drag-only; its loads on the vertical through the mass centre): coordinates
``(x_A, theta)``, the attachment's horizontal displacement and the rotation;
``M = [[m, -k m a], [-k m a, I + m a^2]]``, the drag ``D`` through the centre of buoyancy
damps its horizontal velocity by ``c = D/U``, ``C = c [[1, k e], [k e, e^2]]`` with
``e = b - a``, and the vertical loads at their depths below the mass centre give the
rotational stiffness ``K = -B b + sign D b + T0 a`` (``a``, ``b`` the depths of the attachment
and the centre of buoyancy; ``sign`` +1 in ascent, -1 in descent; ``k`` +1 in the x-z plane,
-1 in the y-z plane).

Lower body: ``Z(sigma) y(0) = T(0) y'(0)``, ``Z = (m + m_a) sigma^2 + c sigma``, ``c = D/U``:
the cable's state at its foot is ``(T(0), Z(sigma))`` instead of the anchor's ``(0, 1)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError
from .free_glide_linear import glide_linearize
from .free_statics import FreeEquilibrium, free_equilibrium

__all__ = ["FreeLine", "FreePlaneModel", "FreeLinearModel", "free_linearize", "LowerBody",
           "plane_sign", "massless_eigenvalues", "pendulum_rate"]

_PLANES = {"longitudinal": ("x_A", "theta", "yy", 1.0), "lateral": ("y_A", "phi", "xx", -1.0)}
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(24)


def plane_sign(plane):
    """k: +1 in the x-z plane (a point below the mass centre moves by +z theta), -1 in the
    y-z plane (by -z phi)."""
    return _PLANES[plane][3]


@dataclass(frozen=True, eq=False)
class FreeLine:
    """The vertical cable of a free system as a line: ``T y'' + w y' - m sigma^2 y = 0``.

    Arc length ``s`` from the lower body (0) to the top body (``length``).
    """

    plane: str
    length: float
    tension_top: float
    free_equilibrium: FreeEquilibrium = field(repr=False)

    def coefficients(self, s):
        """Tension, ``G = w``, virtual mass per length and the (zero) drag damping at ``s``."""
        s = np.asarray(s, dtype=float)
        eq = self.free_equilibrium
        cable, env = eq.system.cable, eq.system.environment
        rho = eq.density_at(s)
        return (eq.tension_at(s), cable.weight_per_length(rho, env.gravity) + 0.0 * s,
                cable.virtual_mass_per_length(rho) + 0.0 * s, np.zeros(s.shape))

    def friction(self, s):
        """The skin friction per length along the line at ``s``, up positive [N/m] (it
        opposes the flight: down in ascent)."""
        eq = self.free_equilibrium
        cable = eq.system.cable
        sign = 1.0 if eq.ascending else -1.0
        return -sign * 0.5 * eq.density_at(s) * eq.stream_speed**2 * cable.friction_length \
            * cable.tangential_drag_coefficient

    def _quadrature(self):
        """Gauss nodes along the line, their weights, and the tension and mass there."""
        s = 0.5 * self.length * (1.0 + _NODES)
        tension, _, mass, _ = self.coefficients(s)
        return s, 0.5 * self.length * _WEIGHTS, tension, mass

    @property
    def travel_time(self):
        """Wave travel time along the cable, the integral of ``sqrt(m/T) ds`` [s]."""
        _, weights, tension, mass = self._quadrature()
        return float(np.sum(weights * np.sqrt(mass / tension)))

    @property
    def asymptote(self):
        """0: the cable's own waves are undamped in an axial stream (the bodies damp them)."""
        return 0.0

    @property
    def follower_rate(self):
        """A bound on how fast the skin friction's turning part can feed a motion [1/s].

        ``f y_s`` is a follower load (the friction turning with the line); every other load is
        conservative or dissipative. With ``E = int (m y_t^2 + T y_s^2)/2`` (and the bodies'
        energies), ``dE/dt <= int |f y_s y_t| <= max |f|/sqrt(T m) E``: no root lies right of
        ``max |f| / (2 sqrt(T m))``, 0 without friction.
        """
        s, _, tension, mass = self._quadrature()
        return float(np.max(np.abs(self.friction(s)) / (2.0 * np.sqrt(tension * mass))))

    @property
    def static_stiffness(self):
        """The cable's horizontal stiffness between its ends as a massless string,
        ``1 / int ds/T`` [N/m]."""
        _, weights, tension, _ = self._quadrature()
        return float(1.0 / np.sum(weights / tension))


@dataclass(frozen=True, eq=False)
class LowerBody:
    """The free lower body in one plane: ``B(sigma) = M sigma^2 + C sigma + K`` on its
    coordinates (the attachment's displacement ``y(0)`` first, then a rigid body's rotation),
    the cable pulling with ``tension`` at the attachment."""

    name: str
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    tension: float
    attachment_depth: float = 0.0  # a rigid body's attachment below its mass centre [m]

    @property
    def is_rigid(self):
        return self.M.shape[0] > 1

    @property
    def mass(self):
        return float(self.M[0, 0])


@dataclass(frozen=True, eq=False)
class FreePlaneModel:
    """One horizontal plane of a free system: the top body's ``M, C, K`` on
    ``coordinates``, the cable line and the lower body (the interface of
    :class:`tethercs.linear.PlaneModel` the characteristic function reads)."""

    plane: str
    coordinates: tuple
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    cable: FreeLine
    tension_top: float
    lower: LowerBody
    attachment_depth: float = 0.0  # a: the attachment below the top body's mass centre [m]


@dataclass(frozen=True, eq=False)
class FreeLinearModel:
    """The linear model of a free system: both horizontal planes (:func:`free_linearize`)."""

    equilibrium: FreeEquilibrium
    longitudinal: FreePlaneModel
    lateral: FreePlaneModel
    time_scale: float | None = None

    is_free = True

    def plane(self, name):
        if name not in _PLANES:
            raise CaseError("plane", name, "'longitudinal' or 'lateral'")
        return getattr(self, name)


def free_linearize(sys_or_equilibrium):
    """The linear model of a free system about its steady flight.

    Parameters
    ----------
    sys_or_equilibrium : TetheredSystem or FreeEquilibrium

    Returns
    -------
    FreeLinearModel or tethercs.free_glide_linear.GlideLinearModel
        The latter on a glide path (:func:`tethercs.free_glide_linear.glide_linearize`).
    """
    eq = sys_or_equilibrium
    if not isinstance(eq, FreeEquilibrium):
        eq = free_equilibrium(eq)
    if eq.is_glide:
        return glide_linearize(eq)
    body = eq.system.body
    if body.inertia.xz != 0.0:
        raise CaseError("body.inertia.xz", body.inertia.xz, "0 with lower_end.kind = 'free' "
                        "yet (it couples the roll to the spin about the stream)")
    planes = {name: _plane_model(name, eq) for name in _PLANES}
    return FreeLinearModel(eq, planes["longitudinal"], planes["lateral"])


def _plane_model(plane, eq):
    position, rotation = _PLANES[plane][:2]
    system = eq.system
    M, C, K = _rigid_matrices(system.body, eq.bodies[0], plane, eq, -eq.tension_top)
    low, state = system.lower_end.body, eq.bodies[1]
    if low.is_rigid:
        lower = LowerBody(low.name, *_rigid_matrices(low, state, plane, eq, eq.tension_bottom),
                          eq.tension_bottom, low.attachment.z)
    else:
        lower = LowerBody(low.name, np.array([[low.mass + low.added_mass]]),
                          np.array([[_drag_damping(state.drag, eq.stream_speed)]]),
                          np.zeros((1, 1)), eq.tension_bottom)
    line = FreeLine(plane, float(system.cable.length), eq.tension_top, eq)
    return FreePlaneModel(plane, (position, rotation), M, C, K, line, eq.tension_top, lower,
                          system.body.attachment.z)


def _rigid_matrices(body, state, plane, eq, pull):
    """M, C, K of a drag-only rigid body on (x_A, rotation): its drag through the centre of
    buoyancy, the vertical loads at their depths (``pull`` the cable's, up positive) giving
    the rotation's stiffness ``sum F_z z``."""
    k, axis = plane_sign(plane), _PLANES[plane][2]
    m, inertia = body.mass, getattr(body.inertia, axis)
    a, b = body.attachment.z, body.center_of_buoyancy.z
    e = b - a
    c = _drag_damping(state.drag, eq.stream_speed)
    drag_down = state.drag if eq.ascending else -state.drag
    M = np.array([[m, -k * m * a], [-k * m * a, inertia + m * a * a]])
    C = c * np.array([[1.0, k * e], [k * e, e * e]])
    K = np.array([[0.0, 0.0], [0.0, (drag_down - state.buoyancy) * b - pull * a]])
    return M, C, K


def _drag_damping(drag, speed):
    """``D/U``: the drag ``rho C_D A |V| V/2`` turned by a velocity normal to the stream."""
    return drag / speed if speed > 0 else 0.0


def massless_eigenvalues(plane_model):
    """Eigenvalues of both bodies on a massless string (``1/int ds/T``): the scales of the
    root search. Coordinates (x_A, rotation, the lower body's)."""
    from scipy.linalg import block_diag, eig

    pm, low = plane_model, plane_model.lower
    k = pm.cable.static_stiffness
    M, C, K = (block_diag(a, b) for a, b in ((pm.M, low.M), (pm.C, low.C), (pm.K, low.K)))
    n = M.shape[0]
    for i, j, v in ((0, 0, k), (2, 2, k), (0, 2, -k), (2, 0, -k)):
        K[i, j] += v
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    return eig(A, B, right=False)


def pendulum_rate(plane_model):
    """sqrt(k (1/m_top + 1/m_lower)): the two bodies swinging against each other [rad/s]."""
    pm = plane_model
    k = pm.cable.static_stiffness
    return math.sqrt(k * (1.0 / pm.M[0, 0] + 1.0 / pm.lower.mass))
