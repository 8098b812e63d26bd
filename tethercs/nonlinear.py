"""A nonlinear 3-D lumped-mass model of the cable and the 6-DOF body.

This is the project's independent check of the linear theory, and its tool for large motions.

The cable
    ``N`` links of unstretched length ``h = L/N`` join the anchor (node 0), ``N - 1`` free point
    masses and the attachment point A of the body (node N). Each link is a stiff elastic spring
    that cannot push, ``T = EA max(l/h - 1, 0)``, with ``EA`` chosen so that the largest static
    tension stretches it by ``stretch`` (1e-6 by default: inextensible to that level). Each link
    carries its weight in the fluid ``w h``, Hoerner's drag from the air-relative velocity of its
    midpoint, normal ``-1/2 rho d K |v_n| v_n`` and tangential ``-1/2 rho d_t C_a0 |v_t| v_t``
    independently, and the added mass ``C_A rho pi d^2/4`` of cross-flow only (normal to the
    link); half of each link's mass and loads go to either end. The half at A rides on the body.
    A point body along the cable (``cable.bodies``) is a free node, the links split so that
    one sits exactly there (:func:`tethercs.junctions.link_lengths`), with its own mass and
    isotropic added mass, weight, buoyancy at the local density and drag along its relative
    wind. A rigid body along the cable is a 6-DOF body between two links, as the top body
    is (one definition of both, :class:`_RigidLoads`): the link below it ends at its lower
    attachment, the link above starts at its upper one; its buoyancy and aerodynamics take
    the density and the wind where its statics do
    (:func:`tethercs.junction_statics.fluid_point`).

The body
    A rigid body with mass, inertia (with Ixz), buoyancy at the centre of buoyancy, weight at the
    mass centre and the cable's last link pulling at A (a free pivot). Aerodynamic loads are the
    static curves (lift, drag, pitching moment against the angle of attack, with the dynamic
    pressure of the actual air-relative speed) plus linear increments in the air-relative
    velocity, the rates and their derivatives (added mass) with the dimensional derivatives of
    the linear model. The increments are corrected by what the static curves already give, so
    that the linearisation of this model has exactly the linear model's body derivatives.

Frames as in the linear model: F is fixed, x upwind, y starboard, z down, origin at the anchor.
The body's attitude is given by the 3-2-1 Euler angles (psi, theta, phi) of its trim stability
axes S (body axes turned by the trim pitch) relative to F: zero at trim. Rates (p, q, r) are in S.
Density and wind follow the case's fluid model and wind profile at each link's midpoint; the
body's buoyancy and aerodynamics use the density and the wind at its centre of buoyancy (at A
under the paper's homogeneous stream), as the static equilibrium does.

This module owns the model and its simulation; the limit-cycle study on it is
:mod:`tethercs.limit_cycles` (its names stay importable from here).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .display import Table, rich_display
from .equilibrium import meets_fluid_at_buoyancy
from .junction_statics import fluid_point
from .errors import CaseError, EquilibriumError, TethercsError
from .lower_end import refuse_free
from .signals import _OUTPUT_UNITS, NONLINEAR_INPUTS, NONLINEAR_OUTPUTS  # noqa: F401
from .linear import (CableLine, dimensional_derivatives, mass_properties, operating_aerodynamics,
                     pitch_rotation)

__all__ = [
    "NONLINEAR_INPUTS",
    "NONLINEAR_OUTPUTS",
    "LimitCycleRun",
    "LimitCycleStudy",
    "LumpedEquilibrium",
    "NonlinearModel",
    "TetheredIOSystem",
    "extrapolated_roots",
    "limit_cycle",
    "nonlinear_system",
]

Z_HAT = np.array([0.0, 0.0, 1.0])

def _at_end(pair):
    """A cable quantity at an end from its values on the nearest and the next link (axis -1):
    linear extrapolation from their midpoints, ``(3 q1 - q2) / 2``."""
    return (1.5 * pair[..., 0] - 0.5 * pair[..., 1])[..., None]


_STATIC_TOLERANCE = 1e-9  # static force left by Newton's method, relative to the top tension
_GUST = slice(0, 3)
_FORCE = slice(3, 6)
_MOMENT = slice(6, 9)
_CONTROL = slice(11, 13)
_WINCH = 13  # cable paid out at the anchor: the cable's end moves along the anchor's tangent
_BODY_STATES = ("cm_x", "cm_y", "cm_z", "cm_vx", "cm_vy", "cm_vz", "phi", "theta", "psi",
                "p", "q", "r")  # a rigid body's twelve (prefixed by its name along the cable)
_IN_PLANE_RATES = {"cm_x": "cm_vx", "cm_z": "cm_vz", "theta": "q"}


def _cross(a, b):
    """Cross product along the last axis (faster than np.cross for small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _skew(v):
    """Matrix of ``a -> v x a`` for a single 3-vector."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _euler_rotation(euler):
    """Rotations S -> F of 3-2-1 Euler angles (phi, theta, psi), shape (..., 3, 3)."""
    cf, sf = np.cos(euler[..., 0]), np.sin(euler[..., 0])
    ct, st = np.cos(euler[..., 1]), np.sin(euler[..., 1])
    cp, sp = np.cos(euler[..., 2]), np.sin(euler[..., 2])
    rows = [[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def _euler_rates(euler, omega):
    """Time derivatives of the Euler angles for body rates ``omega`` (in S)."""
    cf, sf = np.cos(euler[..., 0]), np.sin(euler[..., 0])
    ct, tt = np.cos(euler[..., 1]), np.tan(euler[..., 1])
    p, q, r = omega[..., 0], omega[..., 1], omega[..., 2]
    turn = q * sf + r * cf
    return np.stack([p + tt * turn, q * cf - r * sf, turn / ct], axis=-1)


def _apply(matrix, vector):
    """``matrix @ vector`` over leading axes."""
    return np.einsum("...ij,...j->...i", matrix, vector)


def _apply_transpose(matrix, vector):
    return np.einsum("...ji,...j->...i", matrix, vector)


# ------------------------------------------------------------------------------ CasADi helpers

def _sx_norm(rows):
    """Euclidean norm of each row; the tiny floor keeps the derivative finite at zero (it is
    below the round-off of any non-zero square)."""
    import casadi as ca

    return ca.sqrt(ca.sum2(rows**2) + 1e-300)


def _sx_rotation(euler):
    """:func:`_euler_rotation` of one SX column."""
    import casadi as ca

    cf, sf = ca.cos(euler[0]), ca.sin(euler[0])
    ct, st = ca.cos(euler[1]), ca.sin(euler[1])
    cp, sp = ca.cos(euler[2]), ca.sin(euler[2])
    return ca.vertcat(
        ca.horzcat(ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp),
        ca.horzcat(ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp),
        ca.horzcat(-st, sf * ct, cf * ct))


def _sx_euler_rates(euler, omega):
    """:func:`_euler_rates` of SX columns."""
    import casadi as ca

    cf, sf = ca.cos(euler[0]), ca.sin(euler[0])
    ct, tt = ca.cos(euler[1]), ca.tan(euler[1])
    turn = omega[1] * sf + omega[2] * cf
    return ca.vertcat(omega[0] + tt * turn, omega[1] * cf - omega[2] * sf, turn / ct)


def _sx_solve_node_mass(diag, outer, tangent, force, extra=None, nodes=None):
    """Node accelerations: solve ``M a = F`` with ``M`` the mean of the two adjacent links'
    ``diag I - outer t t^T``, by the symmetric 3 x 3 inverse, all nodes at once (the
    stations ``nodes`` only, when given)."""
    import casadi as ca

    def entry(i, j):
        own = outer * tangent[:, i] * tangent[:, j]
        value = 0.5 * ((diag[:-1] + diag[1:]) * float(i == j) - own[:-1] - own[1:])
        value = value if nodes is None else value[nodes]
        return value + extra if extra is not None and i == j else value

    a, b, c = entry(0, 0), entry(1, 1), entry(2, 2)
    d, e, f = entry(0, 1), entry(1, 2), entry(0, 2)
    cof = [b * c - e * e, f * e - d * c, d * e - f * b, a * c - f * f, d * f - a * e,
           a * b - d * d]
    det = a * cof[0] + d * cof[1] + f * cof[2]
    fx, fy, fz = force[:, 0], force[:, 1], force[:, 2]
    return ca.horzcat(cof[0] * fx + cof[1] * fy + cof[2] * fz,
                      cof[1] * fx + cof[3] * fy + cof[4] * fz,
                      cof[2] * fx + cof[4] * fy + cof[5] * fz) / ca.repmat(det, 1, 3)


def _sx_curve(curve, alpha):
    """A static curve (polynomial, or the PCHIP of a table) of an SX angle of attack."""
    import casadi as ca

    if hasattr(curve, "c"):  # scipy PPoly: cubic pieces, extrapolated by the end pieces
        breaks, c = curve.x, curve.c
        value = None
        for i in range(c.shape[1]):
            piece = _sx_polyval(c[::-1, i], alpha - breaks[i])
            value = piece if value is None else ca.if_else(alpha >= breaks[i], piece, value)
        return value
    if not curve.coefficients:
        return ca.DM(0.0)
    return _sx_polyval(curve.coefficients, alpha - curve.alpha_ref)


def _sx_polyval(coefficients, x):
    """Horner's rule, lowest coefficient first."""
    out = 0.0 * x + float(coefficients[-1])
    for c in coefficients[-2::-1]:
        out = out * x + float(c)
    return out


def _sx_isa_density(altitude):
    """:func:`tethercs.atmosphere.isa_density` in SX (no range check: the caller checks)."""
    import casadi as ca

    from . import atmosphere as isa

    geo = isa._EARTH_RADIUS * altitude / (isa._EARTH_RADIUS + altitude)
    exponent = isa._G0 / (isa._R * isa._LAPSE)
    troposphere = isa._T0 - isa._LAPSE * geo
    tropo_p = isa._P0 * (ca.fmax(troposphere, isa._T11) / isa._T0) ** exponent
    strato_p = isa._P11 * ca.exp(-isa._G0 * (geo - isa._H_TROPOPAUSE) / (isa._R * isa._T11))
    low = geo < isa._H_TROPOPAUSE
    return ca.if_else(low, tropo_p, strato_p) / (isa._R * ca.if_else(low, troposphere, isa._T11))


def _sx_wind(profile, height):
    """:class:`tethercs.atmosphere.WindProfile` of SX heights above the ground."""
    import casadi as ca

    if profile.kind == "uniform":
        return profile.speed + 0.0 * height
    if profile.kind == "power":
        return ca.if_else(height > 0.0, profile._factor * ca.fmax(height, 1e-300)
                          ** profile.exponent, 0.0)
    if profile.kind == "logarithmic":
        z0 = profile.roughness_length
        return ca.if_else(height > z0, profile._factor * ca.log(ca.fmax(height, z0) / z0), 0.0)
    return profile._factor * _sx_curve(profile._table, height)


@rich_display
@dataclass(frozen=True, eq=False)
class LumpedEquilibrium:
    """The static equilibrium of the lumped equations.

    Attributes
    ----------
    state : ndarray
        The full state (velocities zero) in the order of :attr:`NonlinearModel.state_names`.
    inputs : ndarray
        The inputs at equilibrium (zeros).
    nodes : ndarray, shape (N + 1, 3)
        Positions in F of the anchor, the free nodes and the attachment point [m].
    tension : ndarray, shape (N,)
        Link tensions from the anchor up [N].
    residual : float
        Largest remaining static force, relative to the top tension.
    iterations : int
        Newton iterations.
    """

    state: np.ndarray
    inputs: np.ndarray
    nodes: np.ndarray
    tension: np.ndarray
    residual: float
    iterations: int

    @property
    def height(self):
        """Height of A above the anchor [m]."""
        return float(-self.nodes[-1, 2])

    @property
    def offset(self):
        """Downwind distance of A from the anchor [m]."""
        return float(-self.nodes[-1, 0])

    @property
    def angles(self):
        """Elevation of each link above the horizontal, from the anchor up [rad]."""
        links = np.diff(self.nodes, axis=0)
        return np.arctan2(-links[:, 2], np.hypot(links[:, 0], links[:, 1]))

    def _summary(self):
        return (f"{self.tension.size} links: height {self.height:.6g} m, offset "
                f"{self.offset:.6g} m, tension {self.tension[-1]:.6g} N at the top, "
                f"residual {self.residual:.1e}")

    def _table(self):
        rows = [(str(k + 1), f"{t:.6g}", f"{math.degrees(a):.5g}")
                for k, (t, a) in enumerate(zip(self.tension, self.angles))]
        return Table(f"Lumped equilibrium: height {self.height:.6g} m, offset "
                     f"{self.offset:.6g} m, residual {self.residual:.1e} "
                     f"({self.iterations} Newton iterations)",
                     ("link", "tension [N]", "elevation [deg]"), rows)


class _RigidLoads:
    """A rigid body of the nonlinear model: its mass, its loads and its Newton-Euler equations.

    One definition serves the top body (from the equilibrium) and each rigid body along the
    cable (from the equilibrium-like record the exact theory's junction assembles,
    :mod:`tethercs.junctions`): weight at the mass centre, buoyancy at the centre of buoyancy,
    the static curves with the dynamic pressure of the actual air-relative speed, and linear
    increments with the linear model's dimensional derivatives, corrected by what the curves
    already give. ``arms`` are the points where cables pull (body axes): the top body's
    attachment by default, or a rigid body's lower and upper ones; ``fluid`` the point where
    the body meets the fluid (density, wind) as its statics do (default the first arm).
    """

    def __init__(self, record, wind, arms=None, fluid=None):
        body = record.system.body
        rotation = pitch_rotation(record.trim_pitch)
        props = mass_properties(record)  # held at the equilibrium's (the ballonet air too)
        self.mass = props.mass
        self.inertia = rotation @ props.inertia @ rotation.T
        arms = (props.attachment,) if arms is None else arms
        self.arms = tuple(rotation @ np.asarray(a, dtype=float) for a in arms)  # in S
        self.r_fluid = self.arms[0] if fluid is None else rotation @ np.asarray(fluid, float)
        self.r_buoyancy = rotation @ props.center_of_buoyancy
        self.trim_alpha = record.angle_of_attack
        self.wind = float(wind)
        self.reference_density = record.density
        self.buoyancy_force = body.buoyancy_force
        aero = operating_aerodynamics(record)  # the curves of the reference operating point
        self._curves = None if aero is None else tuple(
            c._interpolant() if c.is_table else c
            for c in (aero.lift, aero.drag, aero.pitching_moment))
        self._qs = (body.reference_area or 0.0)
        self._b = (body.reference_length or 0.0)
        derivatives = dimensional_derivatives(record)
        self.acceleration_derivatives = np.array(derivatives.acceleration)
        self.control_loads = np.array(derivatives.control)  # per rad of delta_e, delta_r
        increments = np.array(derivatives.velocity)
        increments[:, :3] -= self._static_derivatives(record.density)
        self.velocity_increments = increments

    def _static_derivatives(self, density):
        """d(force, moment)/d(air-relative velocity) of the static curves at trim (6 x 3).

        Central differences on the smooth static model (error ~1e-10 relative).
        """
        speed = self.wind
        if self._curves is None or speed <= 0.0:
            return np.zeros((6, 3))
        step = 1e-5 * speed
        velocity = np.array([speed, 0.0, 0.0]) + step * np.concatenate([np.eye(3), -np.eye(3)])
        force, moment = self.static_aerodynamics(velocity, np.full(6, density))
        loads = np.concatenate([force, moment], axis=1)
        return ((loads[:3] - loads[3:]) / (2 * step)).T

    def static_aerodynamics(self, velocity, density):
        """Static force and moment in S from the curves, for air-relative velocities in S."""
        shape = velocity.shape[:-1]
        if self._curves is None:
            return np.zeros(shape + (3,)), np.zeros(shape + (3,))
        u, w = velocity[..., 0], velocity[..., 2]
        speed2 = np.sum(velocity**2, axis=-1)
        speed = np.sqrt(speed2)
        safe = np.where(speed > 0.0, speed, 1.0)
        alpha = self.trim_alpha + np.arctan2(w, u)
        lift, drag, moment = (np.asarray(c(alpha), dtype=float) for c in self._curves)
        qs = 0.5 * density * speed2 * self._qs
        along = velocity / safe[..., None]
        # lift is normal to the relative wind in the plane of symmetry: y x v / |y x v|
        side = np.hypot(u, w)
        side = np.where(side > 0.0, side, 1.0)
        lift_dir = np.stack([w / side, np.zeros_like(u), -u / side], axis=-1)
        force = qs[..., None] * (lift[..., None] * lift_dir - drag[..., None] * along)
        torque = np.zeros(shape + (3,))
        torque[..., 1] = qs * self._b * moment
        return force, torque

    def symbolic_static_aerodynamics(self, velocity, density):
        """:meth:`static_aerodynamics` of an SX column."""
        import casadi as ca

        if self._curves is None:
            return ca.DM.zeros(3), ca.DM.zeros(3)
        u, w = velocity[0], velocity[2]
        speed2 = ca.sumsqr(velocity)
        speed = _sx_norm(velocity.T)
        safe = ca.if_else(speed > 0.0, speed, 1.0)
        alpha = self.trim_alpha + ca.atan2(w, u)
        lift, drag, moment = (_sx_curve(c, alpha) for c in self._curves)
        qs = 0.5 * density * speed2 * self._qs
        side = _sx_norm(ca.horzcat(u, w))
        side = ca.if_else(side > 0.0, side, 1.0)
        lift_dir = ca.vertcat(w / side, 0.0, -u / side)
        force = qs * (lift * lift_dir - drag * velocity / safe)
        return force, ca.vertcat(0.0, qs * self._b * moment, 0.0)

    def fluid_depth(self, r_cm, rotation):
        """Depth (F's z) of the point where the body meets the fluid."""
        return (r_cm + _apply(rotation, np.broadcast_to(self.r_fluid, r_cm.shape)))[..., 2]

    def symbolic_fluid_depth(self, r_cm, rotation):
        """:meth:`fluid_depth` of SX columns."""
        import casadi as ca

        return r_cm[2] + ca.mtimes(rotation, ca.DM(self.r_fluid))[2]

    def points(self, r_cm, v_cm, rotation, omega):
        """Positions and velocities in F of the cables' points (one pair per arm)."""
        out = []
        for arm in self.arms:
            arm = np.broadcast_to(arm, r_cm.shape)
            out.append((r_cm + _apply(rotation, arm),
                        v_cm + _apply(rotation, _cross(omega, arm))))
        return out

    def derivative(self, state, rotation, air, density, pulls, gravity, inputs=None):
        """The body's 12 state derivatives (numpy, over leading axes).

        ``state`` is (r_cm, v_cm, euler, omega); ``air`` the air's velocity in F and
        ``density`` the fluid's, where the body takes them; ``pulls`` one (force, mass matrix)
        in F per arm: the cable's pull there and the half link riding on the body. ``inputs``
        (the top body's): the force and moment inputs in F and the control deflections.
        """
        _, v_cm, euler, omega = state
        buoyancy = np.broadcast_to(self.buoyancy_force(density, gravity), density.shape)
        velocity = _apply_transpose(rotation, v_cm - air)  # air-relative, in S
        static_f, static_m = self.static_aerodynamics(velocity, density)
        perturbation = np.concatenate([velocity - np.array([self.wind, 0.0, 0.0]), omega],
                                      axis=-1)
        scale = np.asarray(density / self.reference_density if self.reference_density > 0
                           else 0.0 * density)
        dv = scale[..., None, None] * self.velocity_increments
        da = scale[..., None, None] * self.acceleration_derivatives
        gyro = _cross(velocity, omega)  # d(velocity)/dt = R^T a_cm + velocity x omega
        known = _apply(dv, perturbation) + _apply(da[..., :, :3], gyro)
        rhs_f = (self.mass * gravity * Z_HAT - buoyancy[..., None] * Z_HAT
                 + _apply(rotation, static_f))
        rhs_m = (-_cross(omega, _apply(np.broadcast_to(self.inertia, rotation.shape), omega))
                 + _cross(np.broadcast_to(self.r_buoyancy, omega.shape),
                          _apply_transpose(rotation, -buoyancy[..., None] * Z_HAT)) + static_m)
        if inputs is not None:
            force, moment, control = inputs
            known = known + scale[..., None] * (control @ self.control_loads.T)
            rhs_f = rhs_f + force
            rhs_m = rhs_m + _apply_transpose(rotation, moment)
        rhs_f = rhs_f + _apply(rotation, known[..., :3])
        rhs_m = rhs_m + known[..., 3:]
        rt = np.swapaxes(rotation, -1, -2)
        eye = np.eye(3)
        a11 = self.mass * eye - rotation @ da[..., :3, :3] @ rt
        a12 = -rotation @ da[..., :3, 3:]
        a21 = -da[..., 3:, :3] @ rt
        a22 = self.inertia - da[..., 3:, 3:]
        for arm, (force, mass) in zip(self.arms, pulls):
            r = np.broadcast_to(arm, omega.shape)
            centripetal = _apply(rotation, _cross(omega, _cross(omega, r)))
            pull = force - _apply(mass, centripetal)
            rhs_f = rhs_f + pull
            rhs_m = rhs_m + _cross(r, _apply_transpose(rotation, pull))
            skew = _skew(arm)
            a11 = a11 + mass
            a12 = a12 - mass @ rotation @ skew
            a21 = a21 + skew @ rt @ mass
            a22 = a22 - skew @ (rt @ mass @ rotation) @ skew
        matrix = np.concatenate([np.concatenate([a11, a12], axis=-1),
                                 np.concatenate([a21, a22], axis=-1)], axis=-2)
        acc = np.linalg.solve(matrix, np.concatenate([rhs_f, rhs_m], axis=-1)[..., None])[..., 0]
        return np.concatenate([v_cm, acc[..., :3], _euler_rates(euler, omega), acc[..., 3:]],
                              axis=-1)

    def symbolic_points(self, r_cm, v_cm, rotation, omega):
        """:meth:`points` of SX columns."""
        import casadi as ca

        return [(r_cm + ca.mtimes(rotation, ca.DM(arm)),
                 v_cm + ca.mtimes(rotation, ca.cross(omega, ca.DM(arm)))) for arm in self.arms]

    def symbolic_derivative(self, state, rotation, air, density, pulls, gravity, inputs=None):
        """:meth:`derivative` in SX (columns)."""
        import casadi as ca

        _, v_cm, euler, omega = state
        buoyancy = self.buoyancy_force(density, gravity) * ca.DM.ones(1)
        rt = rotation.T
        velocity = ca.mtimes(rt, v_cm - air)
        static_f, static_m = self.symbolic_static_aerodynamics(velocity, density)
        perturbation = ca.vertcat(velocity - ca.DM([self.wind, 0.0, 0.0]), omega)
        scale = (density / self.reference_density if self.reference_density > 0
                 else 0 * density)
        dv = scale * ca.DM(self.velocity_increments)
        da = scale * ca.DM(self.acceleration_derivatives)
        gyro = ca.cross(velocity, omega)
        known = ca.mtimes(dv, perturbation) + ca.mtimes(da[:, :3], gyro)
        z_hat = ca.DM(Z_HAT)
        inertia = ca.DM(self.inertia)
        rhs_f = self.mass * gravity * z_hat - buoyancy * z_hat + ca.mtimes(rotation, static_f)
        rhs_m = (-ca.cross(omega, ca.mtimes(inertia, omega))
                 + ca.cross(ca.DM(self.r_buoyancy), ca.mtimes(rt, -buoyancy * z_hat))
                 + static_m)
        if inputs is not None:  # (a body along the cable: no control surfaces)
            force, moment, control = inputs
            if control is not None:
                known = known + scale * ca.mtimes(ca.DM(self.control_loads), control)
            rhs_f = rhs_f + force
            rhs_m = rhs_m + ca.mtimes(rt, moment)
        rhs_f = rhs_f + ca.mtimes(rotation, known[:3])
        rhs_m = rhs_m + known[3:]
        a11 = self.mass * ca.DM.eye(3) - ca.mtimes([rotation, da[:3, :3], rt])
        a12 = -ca.mtimes(rotation, da[:3, 3:])
        a21 = -ca.mtimes(da[3:, :3], rt)
        a22 = inertia - da[3:, 3:]
        for arm, (force, mass) in zip(self.arms, pulls):
            r = ca.DM(arm)
            centripetal = ca.mtimes(rotation, ca.cross(omega, ca.cross(omega, r)))
            pull = force - ca.mtimes(mass, centripetal)
            rhs_f = rhs_f + pull
            rhs_m = rhs_m + ca.cross(r, ca.mtimes(rt, pull))
            skew = ca.DM(_skew(arm))
            a11 = a11 + mass
            a12 = a12 - ca.mtimes([mass, rotation, skew])
            a21 = a21 + ca.mtimes([skew, rt, mass])
            a22 = a22 - ca.mtimes([skew, rt, mass, rotation, skew])
        matrix = ca.vertcat(ca.horzcat(a11, a12), ca.horzcat(a21, a22))
        acc = ca.solve(matrix, ca.vertcat(rhs_f, rhs_m))
        return ca.vertcat(v_cm, acc[:3], _sx_euler_rates(euler, omega), acc[3:])


class NonlinearModel:
    """The lumped-mass cable and the 6-DOF body of a tethered system.

    Parameters
    ----------
    sys : TetheredSystem
    elements : int
        Number of cable links N (at least 2).
    stretch : float
        Static strain of the most loaded link, which sets the link stiffness
        ``EA = max tension / stretch``; smaller is closer to inextensible and stiffer to
        integrate.
    axial_damping : float
        Damping ratio of the cable's first axial (stretching) mode, by a strain-rate damping of
        the links (the higher axial modes get proportionally more). It removes the stiff axial
        ringing that would otherwise limit an integrator's steps; its effect on the transverse
        motion is of the order of the stretch. 0 makes the model conservative without fluid.
        The first link has none: its lower end is the winch's paid-out cable, whose speed
        the model does not have (its inputs are positions).

    Notes
    -----
    The state holds, for each free node from the anchor up, its position and velocity in F
    (``x_k, y_k, z_k, vx_k, vy_k, vz_k``), then the body: the mass-centre position
    (``cm_x, cm_y, cm_z``) and velocity (``cm_vx, cm_vy, cm_vz``) in F, the Euler angles
    (``phi, theta, psi``) and the rates in S (``p, q, r``). Each rigid body along the cable has
    the same twelve, prefixed by its name (``hull_cm_x``, ..., ``hull_theta``, ..., ``hull_r``),
    between the nodes and the top body, from the anchor up; a free node keeps the number of its
    station (the link ends from the anchor), so none is named at a rigid body. Node by node,
    the Jacobian is banded (:meth:`jacobian_sparsity`), which stiff integrators exploit.
    """

    def __init__(self, sys, elements=20, *, stretch=1e-6, axial_damping=1.0):
        if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) \
                or not 2 <= elements <= 100000:
            raise CaseError("elements", elements, "an integer from 2 to 100000")
        if isinstance(stretch, bool) or not isinstance(stretch, (int, float)) \
                or not 1e-8 <= stretch <= 1e-2:
            raise CaseError("stretch", stretch, "a strain from 1e-8 to 1e-2")
        if isinstance(axial_damping, bool) or not isinstance(axial_damping, (int, float)) \
                or not 0.0 <= axial_damping <= 100.0:
            raise CaseError("axial_damping", axial_damping, "a damping ratio from 0 to 100")
        refuse_free(sys, "the nonlinear lumped model")
        self.damping_ratio = float(axial_damping)
        self.system = sys
        self.reference = sys.equilibrium()
        self.elements = int(elements)
        self.stretch = float(stretch)
        self._equilibrium = None
        self._setup_cable()
        self._setup_body()

    # ---------------------------------------------------------------------------- parameters

    def _setup_cable(self):
        sys, eq = self.system, self.reference
        cable, env = sys.cable, sys.environment
        self.link_length = cable.length / self.elements  # nominal (the longest with bodies)
        from .junctions import link_lengths

        self.link_lengths, stations = link_lengths(cable, self.elements)
        self._setup_layout(stations)
        self.axial_stiffness = float(np.max(eq.profile.tension)) / self.stretch
        self.mass_per_length = cable.mass_per_length
        # strain-rate damping D giving the first axial mode (fixed-free, wavenumber pi/2L) the
        # damping ratio asked: zeta_k = D k / (2 sqrt(EA m)); the higher modes get more
        self.axial_damping = self.damping_ratio * 4.0 * cable.length * math.sqrt(
            self.axial_stiffness * cable.virtual_mass_per_length(0.0)) / math.pi
        # per link; none on the first: its lower end is the winch's paid-out cable, whose
        # speed (the rate of an input) would count as stretch, lagging the pay-out by s D/EA
        self.link_damping = np.full(self.elements, self.axial_damping)
        self.link_damping[0] = 0.0
        self.area = cable.area
        self.normal_drag = 0.5 * cable.diameter * cable.normal_drag_coefficient
        self.tangential_drag = 0.5 * cable.friction_length * cable.tangential_drag_coefficient
        self.added_mass = cable.added_mass_coefficient * cable.area
        self.gravity, self.wind_speed = env.gravity, env.wind_speed
        self._setup_point_bodies()
        self.body_wind = float(getattr(eq, "wind_at_body", env.wind_speed))
        phi0 = eq.angle_anchor
        self.anchor_normal = np.array([math.sin(phi0), 0.0, -math.cos(phi0)])
        # the winch pays out along the anchor's tangent: the outputs at the winch take that
        # cable with the equilibrium's tension gradient and curvature at the anchor
        self.anchor_tangent = np.array([-math.cos(phi0), 0.0, -math.sin(phi0)])
        line = CableLine("longitudinal", cable.length, eq.tension_top, eq)
        self.anchor_gradient = float(line.tension_gradient(0.0))
        self.anchor_curvature = float(line.tangential_coefficients(0.0)[0])
        phit = eq.angle_top
        self.top_normal = np.array([math.sin(phit), 0.0, -math.cos(phit)])

    def _setup_layout(self, stations):
        """Where the bodies along the cable sit in the chain of links.

        The N - 1 stations (where two links meet) are free nodes, a point body's too, except a
        rigid body's: there the link below ends at its lower attachment and the link above
        starts at its upper one. The points array holds the anchor, each station's point (a
        rigid body's upper attachment right after its lower one) and A; each link runs from
        the row ``_bottom[k]`` to the row ``_top[k]``.
        """
        bodies = self.system.cable.bodies
        rigid = [j for b, j in zip(bodies, stations) if b.is_rigid]
        self.rigid_bodies = tuple(b for b in bodies if b.is_rigid)
        self.point_bodies = tuple(b for b in bodies if not b.is_rigid)
        self.rigid_stations = np.array(rigid, dtype=int)
        self.free_stations = np.setdiff1d(np.arange(self.elements - 1), rigid)
        self.point_stations = np.array([j for b, j in zip(bodies, stations)
                                        if not b.is_rigid], dtype=int)
        # a point body's free-node index
        self.body_nodes = np.searchsorted(self.free_stations, self.point_stations)
        rows, row = [], 1
        for j in range(self.elements - 1):
            rows.append((row, row + 1 if j in rigid else row))
            row = rows[-1][1] + 1
        self._rows = row + 1  # the anchor, the stations' points, A
        self._bottom = np.array([0] + [up for _, up in rows])
        self._top = np.array([lo for lo, _ in rows] + [row])
        self._free_rows = np.array([rows[j][0] for j in self.free_stations], dtype=int)
        self._rigid_rows = [rows[j] for j in rigid]
        plain = not rigid  # slices on the plain chain (views, not copies)
        self._link_rows = ((slice(0, self.elements), slice(1, self.elements + 1)) if plain
                           else (self._bottom.tolist(), self._top.tolist()))
        self._free_index = slice(None) if plain else self.free_stations
        self._node_rows = slice(1, self.elements) if plain else self._free_rows

    def _setup_point_bodies(self):
        """The point bodies along the cable: free nodes with their own mass and loads."""
        bodies = self.point_bodies
        self.point_inertia = np.array([b.mass + b.added_mass for b in bodies])
        self.point_weight = np.array([b.mass for b in bodies]) * self.gravity
        self.point_drag = 0.5 * np.array([b.drag_area for b in bodies])

    def _point_loads(self, depth, velocity, u):
        """Loads in F on the point bodies at ``depth`` (..., k) moving at ``velocity``
        (..., k, 3): weight, buoyancy at the local density, drag along the relative wind."""
        bodies = self.point_bodies
        density = self._density(depth)
        buoyancy = np.stack([np.broadcast_to(b.buoyancy_force(density[..., k], self.gravity),
                                             density.shape[:-1])
                             for k, b in enumerate(bodies)], axis=-1)
        air = np.stack([self._air(depth[..., k], u) for k in range(len(bodies))], axis=-2)
        relative = velocity - air
        speed = np.sqrt(np.sum(relative**2, axis=-1))
        return ((self.point_weight - buoyancy)[..., None] * Z_HAT
                - (density * self.point_drag * speed)[..., None] * relative)

    def _setup_body(self):
        eq = self.reference
        # the top body meets the fluid where its statics take it: its centre of buoyancy
        # (consistent stratification) or A
        fluid = mass_properties(eq).center_of_buoyancy if meets_fluid_at_buoyancy(
            self.system) else None
        self.top = _RigidLoads(eq, self.body_wind, fluid=fluid)
        self.mass, self.inertia, self.r_attach, self.r_buoyancy = (
            self.top.mass, self.top.inertia, self.top.arms[0], self.top.r_buoyancy)
        from .junctions import _stand_in

        self.rigid = tuple(
            _RigidLoads(_stand_in(body, state, self.system), state.wind,
                        (body.lower_attachment.vector(), body.upper_attachment.vector()),
                        fluid=fluid_point(body, self.system))
            for body, state in zip(self.system.cable.bodies, eq.bodies) if body.is_rigid)
        # the top body last; a rigid body along the cable before it, from the anchor up
        self._body_offsets = [6 * self.free_nodes + 12 * k for k in range(len(self.rigid) + 1)]

    # ---------------------------------------------------------------------------- names, layout

    @property
    def free_nodes(self):
        return int(self.free_stations.size)

    @functools.cached_property
    def state_names(self):
        """Names of the states, node by node from the anchor up, then the body."""
        names = []
        for k in self.free_stations + 1:
            names += [f"{c}_{k}" for c in ("x", "y", "z", "vx", "vy", "vz")]
        for body in self.rigid_bodies:
            names += [f"{body.name}_{c}" for c in _BODY_STATES]
        return tuple(names + list(_BODY_STATES))

    @property
    def nstates(self):
        return 6 * self.free_nodes + 12 * (len(self.rigid_bodies) + 1)

    @functools.cached_property
    def position_rates(self):
        """Each in-plane position state's rate state (``x_3 -> vx_3``, ``theta -> q``,
        ``hull_cm_x -> hull_cm_vx``)."""
        rates = {}
        for k in self.free_stations + 1:
            rates.update({f"x_{k}": f"vx_{k}", f"z_{k}": f"vz_{k}"})
        for prefix in [f"{b.name}_" for b in self.rigid_bodies] + [""]:
            rates.update({prefix + a: prefix + b for a, b in _IN_PLANE_RATES.items()})
        return rates

    def plane_states(self, plane):
        """Indices of the states of one plane of motion (the planes decouple at equilibrium).

        Parameters
        ----------
        plane : {"longitudinal", "lateral"}

        Returns
        -------
        ndarray of int
        """
        if plane not in ("longitudinal", "lateral"):
            raise CaseError("plane", plane, "one of 'longitudinal', 'lateral'")
        lateral = {"cm_y", "cm_vy", "phi", "psi", "p", "r"}
        nodes = [6 * i + np.array([1, 4] if plane == "lateral" else [0, 2, 3, 5])
                 for i in range(self.free_nodes)]
        body = [k for k, n in enumerate(_BODY_STATES) if (n in lateral) == (plane == "lateral")]
        return np.concatenate(nodes + [o + np.array(body) for o in self._body_offsets])

    def jacobian_sparsity(self):
        """Boolean structure of d(state derivative)/d(state): banded, node by node.

        Returns
        -------
        scipy.sparse.csr_matrix
        """
        from scipy.sparse import csr_matrix

        block = np.concatenate([np.repeat(self.free_stations, 6),
                                np.repeat(self.rigid_stations, 12),
                                np.full(12, self.elements - 1)])  # by station: neighbours
        near = np.abs(block[:, None] - block[None, :]) <= 1
        return csr_matrix(near)

    # ---------------------------------------------------------------------------- physics

    def _density(self, depth):
        """Fluid density at points ``depth`` (the F z coordinate, down) below the anchor."""
        env = self.system.environment
        if env.fluid == "constant":
            return np.full(np.shape(depth), float(env.density))
        return np.asarray(env.density_at(env.altitude_of(-np.asarray(depth))), dtype=float)

    def _air(self, depth, u):
        """The air's velocity in F at points ``depth`` below the anchor: the profile's wind
        (blowing toward -x) plus the uniform gust inputs; shape ``depth.shape + (3,)``."""
        wind = self.system.environment.wind_at(-np.asarray(depth))
        gust = np.asarray(u[..., :3])
        gust = gust.reshape(gust.shape[:-1] + (1,) * (np.ndim(depth) - gust.ndim + 1) + (3,))
        out = np.zeros(np.broadcast_shapes(np.shape(depth) + (3,), gust.shape))
        out[...] = gust
        out[..., 0] -= wind
        return out

    def _batch(self, x, u):
        """States and inputs broadcast against each other over their leading axes."""
        x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
        if x.shape[-1:] != (self.nstates,) or u.shape[-1:] != (len(NONLINEAR_INPUTS),):
            raise CaseError("x, u", (x.shape, u.shape),
                            f"arrays ending in {self.nstates} states and "
                            f"{len(NONLINEAR_INPUTS)} inputs")
        lead = np.broadcast_shapes(x.shape[:-1], u.shape[:-1])
        return (np.broadcast_to(x, lead + x.shape[-1:]), np.broadcast_to(u, lead + u.shape[-1:]))

    def _unpack(self, x):
        n = self.free_nodes
        nodes = x[..., :6 * n].reshape(x.shape[:-1] + (n, 6))
        body = x[..., -12:]
        return (nodes[..., :3], nodes[..., 3:], body[..., 0:3], body[..., 3:6], body[..., 6:9],
                body[..., 9:12])

    def _rigid_states(self, x):
        """(r_cm, v_cm, euler, omega) of each rigid body along the cable."""
        return [tuple(x[..., o + 3 * k:o + 3 * k + 3] for k in range(4))
                for o in self._body_offsets[:-1]]

    def _kinematics(self, x, u):
        """The points' positions and velocities (rows of :meth:`_setup_layout`) and the top
        body's frame."""
        pos, vel, r_cm, v_cm, euler, omega = self._unpack(x)
        rotation = _euler_rotation(euler)
        (r_a, v_a), = self.top.points(r_cm, v_cm, rotation, omega)
        anchor = (u[..., 9, None] * self.anchor_normal + u[..., 10, None] * np.array([0, 1.0, 0])
                  + u[..., _WINCH, None] * self.anchor_tangent)
        points = np.zeros(anchor.shape[:-1] + (self._rows, 3))
        speeds = np.zeros_like(points)
        points[..., 0, :] = anchor
        points[..., self._node_rows, :], speeds[..., self._node_rows, :] = pos, vel
        for body, rows, state in zip(self.rigid, self._rigid_rows, self._rigid_states(x)):
            ends = body.points(state[0], state[1], _euler_rotation(state[2]), state[3])
            for row, (r, v) in zip(rows, ends):
                points[..., row, :], speeds[..., row, :] = r, v
        points[..., -1, :], speeds[..., -1, :] = r_a, v_a
        return points, speeds, rotation

    def _links(self, points, speeds, u):
        """Tension, tangent, per-link loads and mass matrices of all links (vectorised)."""
        h = self.link_lengths
        bottom, top = self._link_rows
        chord = points[..., top, :] - points[..., bottom, :]
        length = np.sqrt(np.sum(chord**2, axis=-1))
        tangent = chord / length[..., None]
        rate = np.sum((speeds[..., top, :] - speeds[..., bottom, :]) * tangent, axis=-1)
        tension = np.maximum(self.axial_stiffness * (length / h - 1.0)
                             + self.link_damping * rate / h, 0.0)
        middle = 0.5 * (points[..., top, :] + points[..., bottom, :])
        density = self._density(middle[..., 2])
        air = self._air(middle[..., 2], u)
        relative = 0.5 * (speeds[..., top, :] + speeds[..., bottom, :]) - air
        v_t = np.sum(relative * tangent, axis=-1)
        v_n = relative - v_t[..., None] * tangent
        speed_n = np.sqrt(np.sum(v_n**2, axis=-1))
        weight = (self.mass_per_length - density * self.area) * self.gravity
        loads = h[:, None] * (weight[..., None] * Z_HAT
                     - (density * self.normal_drag * speed_n)[..., None] * v_n
                     - (density * self.tangential_drag * np.abs(v_t) * v_t)[..., None] * tangent)
        added = self.added_mass * density
        eye = np.eye(3)
        outer = tangent[..., :, None] * tangent[..., None, :]
        mass = h[:, None, None] * ((self.mass_per_length + added)[..., None, None] * eye
                    - added[..., None, None] * outer)
        return tension, tangent, loads, mass

    def derivative(self, x, u):
        """The state derivative, vectorised over leading axes of ``x`` and ``u``.

        Parameters
        ----------
        x : array_like, shape (..., nstates)
        u : array_like, shape (..., 14)
            Inputs in the order of :data:`NONLINEAR_INPUTS`.

        Returns
        -------
        ndarray, shape (..., nstates)
        """
        x, u = self._batch(x, u)
        points, speeds, rotation = self._kinematics(x, u)
        tension, tangent, loads, mass = self._links(points, speeds, u)
        pull = tension[..., None] * tangent
        free = self._free_index
        node_force = (0.5 * (loads[..., :-1, :] + loads[..., 1:, :]) + pull[..., 1:, :]
                      - pull[..., :-1, :])[..., free, :]
        node_mass = 0.5 * (mass[..., :-1, :, :] + mass[..., 1:, :, :])[..., free, :, :]
        if self.body_nodes.size:  # the point bodies along the cable are free nodes
            j, rows = self.body_nodes, self._free_rows[self.body_nodes]
            node_force[..., j, :] += self._point_loads(points[..., rows, 2],
                                                       speeds[..., rows, :], u)
            node_mass[..., j, :, :] += self.point_inertia[:, None, None] * np.eye(3)
        node_acc = np.linalg.solve(node_mass, node_force[..., None])[..., 0]
        rigid = [self._rigid_derivative(k, x, u, loads, pull, mass)
                 for k in range(len(self.rigid))]
        top = self._unpack(x)[2:]
        depth = self.top.fluid_depth(top[0], rotation)
        body = self.top.derivative(
            top, rotation, self._air(depth, u), self._density(depth),
            [(0.5 * loads[..., -1, :] - pull[..., -1, :], 0.5 * mass[..., -1, :, :])],
            self.gravity, (u[..., _FORCE], u[..., _MOMENT], u[..., _CONTROL]))
        vel = speeds[..., self._node_rows, :]
        cable = np.concatenate([vel, node_acc], axis=-1).reshape(x.shape[:-1] + (-1,))
        return np.concatenate([cable, *rigid, body], axis=-1)

    def _rigid_derivative(self, k, x, u, loads, pull, mass):
        """A rigid body along the cable: the links below and above pull at its attachments
        (half of each link riding on it); fluid and wind where its statics take them."""
        j = self.rigid_stations[k]
        state = self._rigid_states(x)[k]
        rotation = _euler_rotation(state[2])
        depth = self.rigid[k].fluid_depth(state[0], rotation)
        pulls = [(0.5 * loads[..., j, :] - pull[..., j, :], 0.5 * mass[..., j, :, :]),
                 (0.5 * loads[..., j + 1, :] + pull[..., j + 1, :],
                  0.5 * mass[..., j + 1, :, :])]
        return self.rigid[k].derivative(state, rotation, self._air(depth, u),
                                        self._density(depth), pulls, self.gravity)

    # ---------------------------------------------------------------------------- compiled

    @functools.cached_property
    def compiled(self):
        """The right-hand side as a CasADi function ``f(x, u) -> dx/dt``.

        The same equations as :meth:`derivative`, built once as a CasADi ``SX`` expression:
        evaluating it costs microseconds instead of the milliseconds of numpy's per-call
        overhead, and CasADi differentiates it exactly, with the sparse (banded) Jacobian that
        :meth:`simulate` hands to the stiff integrator.

        Returns
        -------
        casadi.Function
            Inputs ``x`` (nstates) and ``u`` (13), output ``xdot`` (nstates).
        """
        import casadi as ca

        x = ca.SX.sym("x", self.nstates)
        u = ca.SX.sym("u", len(NONLINEAR_INPUTS))
        return ca.Function("tethered_rhs", [x, u], [self._symbolic_derivative(x, u)],
                           ["x", "u"], ["xdot"])

    @functools.cached_property
    def _load_slots(self):
        """Where each body along the cable has its external loads in the vector of
        :meth:`body_load_matrix`: a force (3) on a point body, a force and a moment (6) on a
        rigid one, in F, from the anchor up."""
        slots, start = {}, 0
        for body in self.system.cable.bodies:
            size = 6 if body.is_rigid else 3
            slots[body.name] = slice(start, start + size)
            start += size
        return slots

    def _external(self, external, body):
        """(force, moment, no control) of a body along the cable from the SX ``external``."""
        own = self._load_slots[body.name]
        moment = external[own.start + 3:own.stop] if own.stop - own.start == 6 else None
        return external[own.start:own.start + 3], moment, None

    @functools.cached_property
    def _body_load_function(self):
        import casadi as ca

        x = ca.SX.sym("x", self.nstates)
        u = ca.SX.sym("u", len(NONLINEAR_INPUTS))
        count = max((s.stop for s in self._load_slots.values()), default=0)
        w = ca.SX.sym("w", count)
        rate = self._symbolic_derivative(x, u, w)
        return ca.Function("body_loads", [x, u, w], [ca.densify(ca.jacobian(rate, w))])

    def body_load_matrix(self):
        """d(state derivative)/d(external loads on the bodies along the cable), at the
        equilibrium: the input matrix of the bodies' own force (and a rigid body's moment)
        inputs.

        Returns
        -------
        matrix : ndarray, shape (nstates, n)
            Columns by body from the anchor up: ``F_x, F_y, F_z`` in F [N] on a point body,
            then ``M_x, M_y, M_z`` in F [N m] on a rigid one.
        slots : dict
            Each body's name to its slice of the columns.
        """
        eq = self.equilibrium()
        count = max((s.stop for s in self._load_slots.values()), default=0)
        matrix = np.array(self._body_load_function(eq.state, eq.inputs, np.zeros(count)))
        return matrix.reshape(self.nstates, count), dict(self._load_slots)

    def body_states(self, name):
        """Indices of a body along the cable's states: a point body's node (x, y, z, vx, vy,
        vz), a rigid body's twelve (:data:`_BODY_STATES` order)."""
        names = self.system.cable.bodies
        known = [b.name for b in names]
        if name not in known:
            raise CaseError("name", name, "a body along the cable: " + (", ".join(known)
                                                                          or "none here"))
        k = known.index(name)
        if names[k].is_rigid:
            o = self._body_offsets[[b.name for b in self.rigid_bodies].index(name)]
            return np.arange(o, o + 12)
        j = self.body_nodes[[b.name for b in self.point_bodies].index(name)]
        return np.arange(6 * j, 6 * j + 6)

    @functools.cached_property
    def _jacobians(self):
        """CasADi function ``(x, u) -> (A, B, C, D)``: the exact derivatives of the state
        derivative and of the outputs."""
        import casadi as ca

        x = ca.SX.sym("x", self.nstates)
        u = ca.SX.sym("u", len(NONLINEAR_INPUTS))
        rate = self.compiled(x, u)
        out = ca.vertcat(self._symbolic_outputs(x, u), ca.mtimes(ca.DM(self._body_rows[1]), x))
        return ca.Function("tethered_jacobians", [x, u],
                           [ca.densify(ca.jacobian(f, v)) for f in (rate, out) for v in (x, u)])

    def _symbolic_derivative(self, x, u, external=None):
        """:meth:`derivative` on CasADi SX columns (rows of matrices are nodes or links);
        ``external``: loads on the bodies along the cable (:meth:`body_load_matrix`)."""
        import casadi as ca

        n = self.free_nodes
        nodes = ca.reshape(x[:6 * n], 6, n).T
        points, speeds, rotation = self._symbolic_kinematics(x, u)
        tension, tangent, loads, mass_diag, mass_outer = self._symbolic_links(points, speeds, u)
        pull = ca.repmat(tension, 1, 3) * tangent
        node_force = 0.5 * (loads[:-1, :] + loads[1:, :]) + pull[1:, :] - pull[:-1, :]
        free = None if not self.rigid else self.free_stations.tolist()
        if free is not None:
            node_force = node_force[free, :]
        extra = None
        if self.body_nodes.size:  # the point bodies along the cable are free nodes
            node_force, extra = self._symbolic_point_bodies(points, speeds, u, node_force,
                                                            external)
        node_acc = (_sx_solve_node_mass(mass_diag, mass_outer, tangent, node_force, extra, free)
                    if n else ca.SX(0, 3))  # no free node: two rigid bodies on two links

        def link_mass(k):  # half of link k's mass matrix
            t = tangent[k, :].T
            return 0.5 * (mass_diag[k] * ca.DM.eye(3) - mass_outer[k] * ca.mtimes(t, t.T))

        rigid = []
        for k, (body, j) in enumerate(zip(self.rigid, self.rigid_stations.tolist())):
            o = self._body_offsets[k]
            state = tuple(x[o + 3 * i:o + 3 * i + 3] for i in range(4))
            turn = _sx_rotation(state[2])
            depth = body.symbolic_fluid_depth(state[0], turn)
            pulls = [((0.5 * loads[j, :] - pull[j, :]).T, link_mass(j)),
                     ((0.5 * loads[j + 1, :] + pull[j + 1, :]).T, link_mass(j + 1))]
            rigid.append(body.symbolic_derivative(
                state, turn, self._symbolic_air(depth, u),
                self._symbolic_density(depth), pulls, self.gravity,
                None if external is None else self._external(external, self.rigid_bodies[k])))
        o = self._body_offsets[-1]
        top = tuple(x[o + 3 * i:o + 3 * i + 3] for i in range(4))
        depth = self.top.symbolic_fluid_depth(top[0], rotation)
        body = self.top.symbolic_derivative(
            top, rotation, self._symbolic_air(depth, u), self._symbolic_density(depth),
            [((0.5 * loads[-1, :] - pull[-1, :]).T, link_mass(-1))], self.gravity,
            (u[3:6], u[6:9], u[_CONTROL]))
        cable = ca.reshape(ca.horzcat(nodes[:, 3:], node_acc).T, 6 * n, 1) if n else ca.SX(0, 1)
        return ca.vertcat(cable, *rigid, body)

    def _symbolic_air(self, depth, u):
        """:meth:`_air` at one SX depth (a column)."""
        import casadi as ca

        return ca.vertcat(-self._symbolic_wind(depth) + u[0], u[1], u[2])

    def _symbolic_point_bodies(self, points, speeds, u, node_force, external=None):
        """:meth:`_point_loads` added to the SX node forces (and the ``external`` loads); the
        bodies' node masses."""
        import casadi as ca

        extra = np.zeros(self.free_nodes)
        for k, (body, j) in enumerate(zip(self.point_bodies, self.body_nodes)):
            row = int(self._free_rows[j])
            depth = points[row, 2]
            density = self._symbolic_density(depth)
            buoyancy = (density * body.volume * self.gravity if body.volume is not None
                        else ca.DM(body.buoyancy or 0.0))
            air = ca.horzcat(-self._symbolic_wind(depth) + u[0], u[1:3].T)
            relative = speeds[row, :] - air
            speed = _sx_norm(relative)
            load = ca.horzcat(0.0, 0.0, self.point_weight[k] - buoyancy) \
                - density * self.point_drag[k] * speed * relative
            if external is not None:
                load = load + self._external(external, body)[0].T
            node_force[j, :] = node_force[j, :] + load
            extra[j] = self.point_inertia[k]
        return node_force, ca.DM(extra)

    def _symbolic_kinematics(self, x, u):
        """:meth:`_kinematics` in SX: the points' positions and velocities as rows, and the
        top body's rotation."""
        import casadi as ca

        n = self.free_nodes
        nodes = ca.reshape(x[:6 * n], 6, n).T
        o = self._body_offsets[-1]
        r_cm, v_cm, euler, omega = (x[o + 3 * k:o + 3 * k + 3] for k in range(4))
        rotation = _sx_rotation(euler)
        (r_a, v_a), = self.top.symbolic_points(r_cm, v_cm, rotation, omega)
        anchor = (u[9] * ca.DM(self.anchor_normal) + u[10] * ca.DM([0.0, 1.0, 0.0])
                  + u[_WINCH] * ca.DM(self.anchor_tangent))
        if not self.rigid:
            points = ca.vertcat(anchor.T, nodes[:, :3], r_a.T)
            speeds = ca.vertcat(ca.DM.zeros(1, 3), nodes[:, 3:], v_a.T)
            return points, speeds, rotation
        rows = [None] * self._rows
        rows[0], rows[-1] = (anchor.T, ca.DM.zeros(1, 3)), (r_a.T, v_a.T)
        for i, row in enumerate(self._free_rows.tolist()):
            rows[row] = (nodes[i, :3], nodes[i, 3:])
        for k, body in enumerate(self.rigid):
            o = self._body_offsets[k]
            r, v, e, w = (x[o + 3 * i:o + 3 * i + 3] for i in range(4))
            for row, (p, pv) in zip(self._rigid_rows[k],
                                    body.symbolic_points(r, v, _sx_rotation(e), w)):
                rows[row] = (p.T, pv.T)
        return (ca.vertcat(*(r[0] for r in rows)), ca.vertcat(*(r[1] for r in rows)), rotation)

    def _symbolic_density(self, depth):
        import casadi as ca

        env = self.system.environment
        if env.fluid == "constant":
            return ca.DM.ones(depth.shape) * float(env.density)
        return _sx_isa_density(env.ground_altitude + env.anchor_height - depth)

    def _symbolic_wind(self, depth):
        """The profile's wind speed at SX points ``depth`` below the anchor."""
        env = self.system.environment
        return _sx_wind(env.wind, env.anchor_height - depth)

    def _symbolic_links(self, points, speeds, u):
        """Tension, tangent, loads and the mass matrices ``a I - b t t^T`` as (a, b) per link."""
        import casadi as ca

        h = ca.DM(self.link_lengths)
        bottom, top = self._link_rows
        chord = points[top, :] - points[bottom, :]
        length = ca.sqrt(ca.sum2(chord**2))
        tangent = chord / ca.repmat(length, 1, 3)
        rate = ca.sum2((speeds[top, :] - speeds[bottom, :]) * tangent)
        tension = ca.fmax(self.axial_stiffness * (length / h - 1.0)
                          + ca.DM(self.link_damping) * rate / h, 0.0)
        middle = 0.5 * (points[top, 2] + points[bottom, 2])
        density = self._symbolic_density(middle)
        air = ca.horzcat(-self._symbolic_wind(middle) + u[0], ca.repmat(u[1:3].T, self.elements, 1))
        relative = 0.5 * (speeds[top, :] + speeds[bottom, :]) - air
        v_t = ca.sum2(relative * tangent)
        v_n = relative - ca.repmat(v_t, 1, 3) * tangent
        speed_n = _sx_norm(v_n)
        weight = (self.mass_per_length - density * self.area) * self.gravity
        loads = ca.repmat(h, 1, 3) * (ca.horzcat(ca.DM.zeros(self.elements, 2), weight)
                     - ca.repmat(density * self.normal_drag * speed_n, 1, 3) * v_n
                     - ca.repmat(density * self.tangential_drag * ca.fabs(v_t) * v_t, 1, 3)
                     * tangent)
        added = self.added_mass * density
        return tension, tangent, loads, h * (self.mass_per_length + added), h * added

    def _symbolic_outputs(self, x, u):
        """:meth:`_raw_outputs` in SX (the constant offset left out)."""
        import casadi as ca

        o = self._body_offsets[-1]
        r_cm, _, euler, omega = (x[o + 3 * k:o + 3 * k + 3] for k in range(4))
        points, speeds, _ = self._symbolic_kinematics(x, u)
        tension = self._symbolic_links(points, speeds, u)[0]
        ends = [0, 1, self.elements - 1, self.elements - 2]  # first, second, last, second last
        ends_chord = ca.vertcat(*(points[int(self._top[k]), :] - points[int(self._bottom[k]), :]
                                  for k in ends))
        elevation = ca.atan2(-ends_chord[:, 2], _sx_norm(ends_chord[:, :2]))
        side = ends_chord[:, 1] / _sx_norm(ends_chord)
        top = points[-1, :].T

        def at_end(first, second):
            return 1.5 * first - 0.5 * second

        return ca.vertcat(
            r_cm, euler, omega, ca.dot(top, ca.DM(self.top_normal)), top[1],
            at_end(elevation[0], elevation[1]) - self.anchor_curvature * u[_WINCH],
            at_end(elevation[2], elevation[3]),
            at_end(side[0], side[1]), at_end(side[2], side[3]),
            ca.fmax(at_end(tension[-1], tension[-2]), 0.0),
            ca.fmax(at_end(tension[0], tension[1]) - self.anchor_gradient * u[_WINCH], 0.0))

    # ---------------------------------------------------------------------------- outputs

    def outputs(self, x, u):
        """The outputs (:data:`NONLINEAR_OUTPUTS`) at states ``x``, vectorised.

        Parameters
        ----------
        x : array_like, shape (..., nstates)
        u : array_like, shape (..., 14)

        Returns
        -------
        ndarray, shape (..., 17)
        """
        x, u = self._batch(x, u)
        return self._raw_outputs(x, u) - self._output_offset

    @functools.cached_property
    def output_names(self):
        """Names of :meth:`response_outputs`: :data:`NONLINEAR_OUTPUTS`, then each body along
        the cable's own (:meth:`body_outputs`); the outputs of :meth:`simulate`,
        :meth:`io_system` and :meth:`linearize`."""
        return tuple(NONLINEAR_OUTPUTS) + tuple(self._body_rows[0])

    @functools.cached_property
    def _body_rows(self):
        return self.body_outputs()

    def response_outputs(self, x, u):
        """All the outputs (:attr:`output_names`) at states ``x``, vectorised: :meth:`outputs`,
        then the bodies along the cable's own (their departures from the equilibrium).

        Parameters
        ----------
        x : array_like, shape (..., nstates)
        u : array_like, shape (..., 14)

        Returns
        -------
        ndarray, shape (..., len(output_names))
        """
        x, u = self._batch(x, u)
        bodies = (x - self.equilibrium().state) @ self._body_rows[1].T
        return np.concatenate([self.outputs(x, u), bodies], axis=-1)

    def _raw_outputs(self, x, u):
        _, _, r_cm, _, euler, omega = self._unpack(x)
        points, speeds, _ = self._kinematics(x, u)
        # the two links at each end: (first, second) and (last, second last)
        ends = [0, 1, self.elements - 1, self.elements - 2]
        chord = points[..., self._top[ends], :] - points[..., self._bottom[ends], :]
        length = np.sqrt(np.sum(chord**2, axis=-1))
        elevation = np.arctan2(-chord[..., 2], np.hypot(chord[..., 0], chord[..., 1]))
        side = chord[..., 1] / length
        top = points[..., -1, :]
        links = self._links(points, speeds, u)[0]  # the links' force, their damping included
        tension = links[..., [-1, -2]]
        winch = _at_end(links[..., :2]) - self.anchor_gradient * u[..., _WINCH, None]
        return np.concatenate([
            r_cm, euler, omega, (top @ self.top_normal)[..., None], top[..., 1:2],
            _at_end(elevation[..., :2]) - self.anchor_curvature * u[..., _WINCH, None],
            _at_end(elevation[..., 2:]), _at_end(side[..., :2]), _at_end(side[..., 2:]),
            np.maximum(_at_end(tension), 0.0), np.maximum(winch, 0.0)],
            axis=-1)  # a slack end link pulls nothing

    def body_outputs(self):
        """The bodies along the cable's own outputs in both planes, named as the linear
        models name them (:func:`tethercs.signals.body_signals`): each a row of weights on
        the state's departure from the lumped equilibrium (a point body's node position, a
        rigid body's mass centre and Euler angles).

        Returns
        -------
        names : list of str
        weights : ndarray, shape (len(names), nstates)
        """
        from .signals import body_signals

        names, rows = [], []
        bodies = self.system.cable.bodies
        for plane, slots in (("longitudinal", (0, 2, 7)), ("lateral", (1, 6, 8))):
            for signal, k, weights in body_signals(self.system, self.reference.bodies,
                                                   plane)[1]:
                where, row = self.body_states(bodies[k].name), np.zeros(self.nstates)
                for slot, weight in zip(slots, weights):
                    if weight:  # a point body has no rotation slots
                        row[where[slot]] = weight
                names.append(signal.name)
                rows.append(row)
        return names, np.array(rows).reshape(len(rows), self.nstates)

    @functools.cached_property
    def _output_offset(self):
        eq = self.equilibrium()
        offset = self._raw_outputs(eq.state, eq.inputs)
        offset[3:9] = 0.0  # attitude and rates are zero at trim by construction
        offset[[4]] = eq.state[-5]  # theta of the lumped trim (non-zero only with the ISA)
        return offset

    # ---------------------------------------------------------------------------- statics

    def equilibrium(self):
        """The static equilibrium of the lumped equations, by Newton's method.

        Started from the cable ODE's profile (each link along the ODE tangent at its midpoint,
        stretched by the ODE tension), the in-plane static residual (node forces, body force
        and pitching moment) is driven to zero with a finite-difference Jacobian.

        Returns
        -------
        LumpedEquilibrium

        Raises
        ------
        EquilibriumError
            If Newton's method does not converge.
        """
        if self._equilibrium is None:
            self._equilibrium = self._solve_statics()
        return self._equilibrium

    def _solve_statics(self):
        unknowns = self._in_plane_unknowns()
        guess = self._initial_state()
        inputs = np.zeros(len(NONLINEAR_INPUTS))
        scale = self._residual_scale()
        x = guess[unknowns]

        def residual(values):
            full = np.broadcast_to(guess, values.shape[:-1] + guess.shape).copy()
            full[..., unknowns] = values
            return self.derivative(full, inputs)[..., unknowns + 3] * scale

        steps = self._state_steps()[unknowns]
        r = residual(x)
        reference = self.reference.tension_top
        # the round-off of the node positions, times the links' axial stiffness, is the floor
        floor = 10 * np.finfo(float).eps * self.axial_stiffness * self.system.cable.length \
            / self.link_length
        tolerance = max(_STATIC_TOLERANCE * reference, floor)
        for iteration in range(1, 41):
            jac = self._central_jacobian(residual, x, steps)
            delta = np.linalg.solve(jac, -r)
            # no node moves more than a tenth of a link in one step
            x = x + min(1.0, 0.1 * self.link_length / max(np.max(np.abs(delta)), 1e-300)) \
                * delta
            r = residual(x)
            if np.max(np.abs(r)) <= tolerance:
                break
        else:
            raise EquilibriumError(
                f"no lumped equilibrium: Newton's method left a static force of "
                f"{np.max(np.abs(r)):.3g} N after 40 iterations")
        state = guess.copy()
        state[unknowns] = x
        points, _, _ = self._kinematics(state, inputs)
        tension = self._links(points, np.zeros_like(points), inputs)[0]
        return LumpedEquilibrium(state=state, inputs=inputs, nodes=points, tension=tension,
                                 residual=float(np.max(np.abs(r)) / reference),
                                 iterations=iteration)

    def _in_plane_unknowns(self):
        """Positions x, z of the free nodes and the body's x, z and pitch (the static unknowns).

        Their derivatives sit 3 places later in each block (velocities after positions).
        """
        nodes = 6 * np.arange(self.free_nodes)[:, None] + np.array([0, 2])
        bodies = [o + np.array([0, 2, 7]) for o in self._body_offsets]  # cm_x, cm_z, theta
        return np.concatenate([nodes.ravel()] + bodies)

    def _body_arms(self):
        """A length per body (rigid ones along the cable, then the top) turning its angles
        into displacements: its (lower) attachment's distance from the mass centre."""
        return [float(np.linalg.norm(b.arms[0])) for b in self.rigid + (self.top,)]

    def _residual_scale(self):
        """Masses that turn the static accelerations into forces (and a moment per length)."""
        h = self.link_lengths
        node = 0.5 * (h[:-1] + h[1:]) * self.system.cable.mass_per_length
        node[self.point_stations] += self.point_inertia
        out = [np.repeat(node[self.free_stations], 2)]
        for body, arm in zip(self.rigid + (self.top,), self._body_arms()):
            out.append([body.mass, body.mass, body.inertia[1, 1] / max(arm, 1e-3)])
        return np.concatenate(out)

    def _initial_state(self):
        """Links along the ODE tangent at their midpoints, stretched by the ODE tension."""
        h, n = self.link_lengths, self.elements
        mid = np.cumsum(h) - 0.5 * h
        tension, angle, _, _ = self.reference.profile.cable_state(mid)
        links = (h * (1.0 + tension / self.axial_stiffness))[:, None] * np.stack(
            [-np.cos(angle), np.zeros(n), -np.sin(angle)], axis=1)
        for body, j in zip(self.rigid, self.rigid_stations):  # the link above starts higher
            links[j + 1] += body.arms[1] - body.arms[0]
        points = np.cumsum(links, axis=0)  # each link's top end
        state = np.zeros(self.nstates)
        nodes = np.concatenate([points[self.free_stations], np.zeros((self.free_nodes, 3))],
                               axis=1)
        state[:6 * self.free_nodes] = nodes.ravel()
        for body, j, o in zip(self.rigid, self.rigid_stations, self._body_offsets):
            state[o:o + 3] = points[j] - body.arms[0]
        o = self._body_offsets[-1]
        state[o:o + 3] = points[-1] - self.r_attach
        return state

    def _fill_blocks(self, values, node, body):
        """Per-state values: ``node`` (position, velocity) for each free node; ``body(arm)``
        (position, velocity, angle, rate) for each body."""
        n = 6 * self.free_nodes
        blocks = values[:n].reshape(-1, 6)
        blocks[:, :3], blocks[:, 3:] = node
        for o, arm in zip(self._body_offsets, self._body_arms()):
            for k, value in enumerate(body(arm)):
                values[o + 3 * k:o + 3 * k + 3] = value
        return values

    def _state_steps(self):
        """Finite-difference steps: small against the links' stretch, large against round-off."""
        position = 1e-3 * self.stretch * self.link_length
        speed = 1e-7 * max(self.wind_speed, 1.0)
        return self._fill_blocks(np.empty(self.nstates), (position, speed),
                                 lambda arm: (position, speed, position / max(arm, 1.0), 1e-8))

    def _state_scales(self):
        """Typical magnitudes of the state changes: a link length, the wind speed, a radian."""
        scale = (self.link_length, max(self.wind_speed, 1.0))
        return self._fill_blocks(np.ones(self.nstates), scale, lambda arm: scale + (1.0, 1.0))

    def tolerance_scales(self):
        """Absolute tolerance per state for a unit relative tolerance, from the links' stiffness.

        A link's tension is its axial stiffness times its stretch, so an error ``e`` in a node's
        position changes it by ``EA e / h``: a fixed absolute tolerance of the order of the
        stretch (1e-5 m against a static stretch of 1.2e-4 m with 10 links) gives spurious
        tension errors of tens of newtons. The positions' scale is therefore the static stretch
        of a link, ``stretch h`` [m] (at most 1 m), which keeps the tension error of a step at
        ``rtol`` times the largest static tension, and the body's angles get that over the
        attachment arm. Velocities keep 1 m/s and rates 1 rad/s over the arm: tighter, the
        round-off of the stiff link forces (a few ulp of the absolute positions times
        ``EA / h``) would fail the integrator's error test in quiet stretches.

        Returns
        -------
        ndarray, shape (nstates,)
            Multiply by ``rtol`` for the absolute tolerances.
        """
        position = min(self.stretch * self.link_length, 1.0)
        return self._fill_blocks(np.empty(self.nstates), (position, 1.0), lambda arm: (
            position, 1.0, position / max(arm, 1.0), 1.0 / max(arm, 1.0)))

    def default_rtol(self):
        """The relative tolerance of :meth:`simulate` by default, from the links' damping.

        The links' strain-rate damping ``D`` turns a velocity error ``e`` of a node into a
        tension error ``D e / h``: with ``e = rtol`` times 1 m/s, that stays below 1e-3 of the
        largest static tension ``T_max`` for ``rtol = 1e-3 T_max h / (D 1 m/s)``, and at most
        1e-5. Packaged case: 1e-5 with 10 links, 5.6e-6 with 20, 5.6e-7 with 200.

        Returns
        -------
        float
        """
        if self.axial_damping <= 0:
            return 1e-5
        tension = self.axial_stiffness * self.stretch
        return float(min(1e-5, max(1e-3 * tension * self.link_length / self.axial_damping,
                                   1e-10)))

    @staticmethod
    def _central_jacobian(function, x, steps):
        shift = np.diag(steps)
        upper, lower = function(x + shift), function(x - shift)
        return ((upper - lower) / (2 * steps[:, None])).T

    # ---------------------------------------------------------------------------- linear

    def linearize(self):
        """The linearisation at the lumped equilibrium.

        The matrices are CasADi's exact derivatives of :attr:`compiled` and of the outputs.
        (Central differences are not accurate enough: their position steps, small against the
        links' stretch, are a few hundred times the round-off of node coordinates, and the
        round-off of a stiff link's tension divided by such a step is far above the cable's
        transverse stiffness; the slow eigenvalues then stop converging in N at ~1e-5.)
        ``control.linearize`` on :meth:`io_system` uses the same :meth:`jacobians`.

        Returns
        -------
        control.StateSpace
            With the state, input and output names of :attr:`system`.
        """
        import control

        eq = self.equilibrium()
        a, b, c, d = self.jacobians(eq.state, eq.inputs)
        return control.ss(a, b, c, d, states=list(self.state_names),
                          inputs=list(NONLINEAR_INPUTS), outputs=list(self.output_names),
                          name=self.system.name or "tethered")

    def eigenvalues(self, plane):
        """Eigenvalues of the linearisation in one plane of motion [rad/s].

        Parameters
        ----------
        plane : {"longitudinal", "lateral"}

        Returns
        -------
        complex ndarray
        """
        keep = self.plane_states(plane)
        a = self.linearize().A
        return np.linalg.eigvals(a[np.ix_(keep, keep)])

    # ---------------------------------------------------------------------------- energy

    def energy(self, x):
        """Mechanical energy: kinetic, gravity, buoyancy and link strain [J].

        Meaningful without fluid (density 0), where the model conserves it. The fixed half link
        at the anchor is left out (a constant).

        Parameters
        ----------
        x : array_like, shape (..., nstates)

        Returns
        -------
        ndarray, shape (...)
        """
        x = np.asarray(x, dtype=float)
        u = np.zeros(x.shape[:-1] + (len(NONLINEAR_INPUTS),))
        points, speeds, rotation = self._kinematics(x, u)
        _, _, r_cm, v_cm, _, omega = self._unpack(x)
        tension, _, _, mass = self._links(points, np.zeros_like(points), u)
        bottom, top = self._link_rows
        kinetic, gravity = 0.0, 0.0
        for end in (bottom, top):  # half of each link at either end
            v = speeds[..., end, :]
            kinetic = kinetic + 0.25 * np.einsum("...ki,...kij,...kj->...", v, mass, v)
            gravity = gravity - 0.5 * self.gravity * self.system.cable.mass_per_length * np.sum(
                self.link_lengths * points[..., end, 2], axis=-1)
        for body, j in zip(self.point_bodies, self.body_nodes):  # the point bodies
            row = self._free_rows[j]
            vj, zj = speeds[..., row, :], points[..., row, 2]
            kinetic += 0.5 * (body.mass + body.added_mass) * np.sum(vj**2, axis=-1)
            gravity += (body.buoyancy_force(self._density(zj), self.gravity)
                        - body.mass * self.gravity) * zj
        bodies = list(zip(self.rigid, self._rigid_states(x)))
        bodies.append((self.top, (r_cm, v_cm, None, omega)))
        for body, (r, v, euler, w) in bodies:
            turn = rotation if euler is None else _euler_rotation(euler)
            kinetic += 0.5 * body.mass * np.sum(v**2, axis=-1)
            kinetic += 0.5 * np.einsum("...i,ij,...j->...", w, body.inertia, w)
            r_b = r + _apply(turn, np.broadcast_to(body.r_buoyancy, r.shape))
            density = self._density(body.fluid_depth(r, turn))
            gravity += (body.buoyancy_force(density, self.gravity) * r_b[..., 2]
                        - self.gravity * body.mass * r[..., 2])
        strain = tension**2 * self.link_lengths / (2 * self.axial_stiffness)
        return kinetic + gravity + np.sum(strain, axis=-1)

    # ---------------------------------------------------------------------------- python-control

    def io_system(self, name=None):
        """The model as a python-control ``NonlinearIOSystem``, with its equilibrium.

        Parameters
        ----------
        name : str, optional
            System name (default: the case name).

        Returns
        -------
        TetheredIOSystem
            A ``control.NonlinearIOSystem`` with the outputs of :meth:`simulate`
            (:attr:`output_names`), whose ``x_eq`` and ``u_eq`` are the lumped equilibrium and
            whose ``linearize`` (reached by ``control.linearize``) uses the exact Jacobian.
        """
        return _tethered_io_system_class()(self, name=name)

    def jacobians(self, x=None, u=None):
        """The exact linearisation matrices at a state and input, by CasADi.

        Finite differences fail on this model: the links' axial stiffness is about
        ``1/stretch`` times the cable's geometric (pendulum) stiffness, so the round-off of a
        difference quotient swamps the slow modes. CasADi differentiates the compiled
        equations exactly.

        Parameters
        ----------
        x : array_like, optional
            State (default: the lumped equilibrium).
        u : array_like, optional
            Inputs (default: zero).

        Returns
        -------
        A, B, C, D : ndarray
            ``d(xdot)/dx``, ``d(xdot)/du``, ``d(y)/dx``, ``d(y)/du`` with ``y`` the outputs
            :attr:`output_names`.

        Raises
        ------
        TethercsError
            If the state is far from the model's range (:meth:`check_state`).
        """
        eq = self.equilibrium()
        x = eq.state if x is None else np.asarray(x, dtype=float).ravel()
        u = eq.inputs if u is None else np.asarray(u, dtype=float).ravel()
        x, u = self._batch(x, u)
        self.check_state(x, u)
        return tuple(np.array(m) for m in self._jacobians(x, u))

    def check_state(self, x, u=None):
        """Raise a clear error for a state the model cannot represent.

        A state is refused when it is not finite, when two neighbouring nodes coincide (a link
        without direction), when a link is stretched a thousand times more than the most loaded
        link at equilibrium (a tension a thousand times the static one), when the body pitches
        to within 0.1 deg of 90 deg (where the 3-2-1 Euler angles are singular), or when a node
        leaves the standard atmosphere. The zero state (every node at the anchor) is such a
        state: start from :attr:`TetheredIOSystem.x_eq` instead.

        Parameters
        ----------
        x : array_like, shape (nstates,)
        u : array_like, shape (13,), optional

        Raises
        ------
        TethercsError
        """
        u = np.zeros(len(NONLINEAR_INPUTS)) if u is None else u
        x, u = self._batch(x, u)
        hint = ("; start from the equilibrium: X0=nl.x_eq for a system nl of "
                "tc.nonlinear_system, or model.equilibrium().state")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
            raise TethercsError("the state or input is not finite" + hint)
        pitch = np.abs(x[..., np.array(self._body_offsets) + 7])
        if np.max(pitch) > 0.5 * np.pi - math.radians(0.1):
            raise TethercsError(f"the body pitch {np.degrees(np.max(pitch)):.2f} deg is within "
                                "0.1 deg of 90 deg, where the Euler angles are singular" + hint)
        points, _, _ = self._kinematics(x, u)
        bottom, top = self._link_rows
        chord = points[..., top, :] - points[..., bottom, :]
        strain = np.sqrt(np.sum(chord**2, axis=-1)) / self.link_lengths - 1.0
        if np.min(strain) <= -1.0 + 1e-9:
            k = int(np.argmin(strain))
            raise TethercsError(f"link {k + 1} of {self.elements} has zero length (its end "
                                f"nodes coincide): the state is far from physical" + hint)
        if np.max(strain) > 1e3 * self.stretch:
            k = int(np.argmax(strain))
            raise TethercsError(f"link {k + 1} of {self.elements} is stretched by "
                                f"{np.max(strain):.3g}, more than 1000 times the static "
                                f"{self.stretch:g}: the state is far from physical" + hint)
        if self.system.environment.fluid != "constant":
            try:
                self._density(points[..., 2])
            except TethercsError as exc:
                raise TethercsError(f"a node left the atmosphere ({exc})" + hint) from None

    def solver_options(self, *, rtol=1e-6, atol=None):
        """Keywords for ``scipy.integrate.solve_ivp`` that suit the stiff links.

        BDF with the banded Jacobian structure; pass them as ``solve_ivp_kwargs`` to
        ``control.input_output_response`` (with ``solve_ivp_method="BDF"``) or to
        ``solve_ivp`` directly.

        Parameters
        ----------
        rtol : float, optional
        atol : float or array_like, optional
            Default: ``rtol`` times a link length for positions, the wind speed (at least
            1 m/s) for velocities, 1 rad and 1 rad/s for the body's angles and rates.

        Returns
        -------
        dict

        Notes
        -----
        scipy applies ``rtol`` to the absolute state (node positions of the order of the
        cable's length), so the tension error of a step can reach ``rtol`` times the cable's
        length times ``EA / h``, and the stiffness-based absolute tolerances of
        :meth:`simulate` would sit below the round-off of the absolute positions (the run
        crawls). :meth:`simulate` integrates the departure from the equilibrium instead and is
        both faster and more accurate.
        """
        if atol is None:
            atol = rtol * self._state_scales()
        return dict(rtol=rtol, atol=atol, jac_sparsity=self.jacobian_sparsity())

    # ---------------------------------------------------------------------------- simulation

    def swinging_state(self, forward=0.0, sideways=0.0):
        """The equilibrium set swinging rigidly about the anchor: a disturbance to release from.

        Every node, the body and its attitude turn with one angular velocity about the anchor,
        chosen so that A moves with ``forward`` [m/s] in the plane of the wind (normal to the
        chord from the anchor, upwind and up positive) and ``sideways`` [m/s] (starboard
        positive). A rigid rotation stretches no link, so the release excites the cable's
        slow modes and not the axial or short transverse waves that a kick of the body alone
        sends down the cable.

        Parameters
        ----------
        forward, sideways : float
            Velocity of the attachment point A [m/s].

        Returns
        -------
        ndarray, shape (nstates,)
        """
        eq = self.equilibrium()
        top = eq.nodes[-1]
        in_plane = np.cross(top, [0.0, 1.0, 0.0])
        velocity = forward * in_plane / np.linalg.norm(in_plane) + np.array([0.0, sideways, 0.0])
        spin = np.cross(top, velocity) / top.dot(top)
        state = eq.state.copy()
        n = self.free_nodes
        nodes = state[:6 * n].reshape(n, 6)
        nodes[:, 3:] = np.cross(spin, nodes[:, :3])
        for o in self._body_offsets:
            state[o + 3:o + 6] = np.cross(spin, state[o:o + 3])
            rotation = _euler_rotation(state[o + 6:o + 9])
            state[o + 9:o + 12] = rotation.T @ spin  # the body turns with the cable; rates in S
        return state

    def simulate(self, timepts, x0=None, inputs=None, *, rtol=None, atol=None,
                 max_steps=100000):
        """Time response of the nonlinear model, fast: CVODES on the compiled equations.

        The equations are :attr:`compiled` (equal to :meth:`derivative` to round-off) and
        integrated by SUNDIALS' CVODES (through CasADi) with BDF of order at most 2, which is
        A-stable for the cable's lightly damped short waves, and with the exact sparse
        Jacobian, which takes the stiff links. The result is the same as
        ``control.input_output_response(self.io_system(), timepts, inputs, x0)`` to the
        integrators' tolerances, in a fraction of the time.

        Parameters
        ----------
        timepts : array_like
            Increasing times [s] at which to report the response; the first is the start.
        x0 : array_like, optional
            Initial state (default: the lumped equilibrium, :meth:`equilibrium`); see also
            :meth:`swinging_state`.
        inputs : array_like or dict, optional
            Zero by default. An array of 13 values (constant inputs), an array of shape
            ``(13, len(timepts))`` interpolated linearly in time (as
            ``control.input_output_response`` does), or a mapping of input names
            (:data:`NONLINEAR_INPUTS`) to a value or an array over ``timepts``.
        rtol : float, optional
            Relative tolerance on the state's departure from the equilibrium (default
            :meth:`default_rtol`, by the links' stiffness).
        atol : float or array_like, optional
            Absolute tolerance per state (default ``rtol`` times :meth:`tolerance_scales`,
            chosen by the links' stiffness, and not below the round-off of the positions).
        max_steps : int, optional
            Most integrator steps between two reporting times.

        Returns
        -------
        control.TimeResponseData
            Named outputs (:attr:`output_names`: :data:`NONLINEAR_OUTPUTS`, then each body
            along the cable's own), states and inputs; ``.plot()`` works.

        Raises
        ------
        TethercsError
            If the integrator cannot continue (too many steps, or the motion left the model's
            range, e.g. a slack cable snapping).
        """
        import control

        timepts = _check_timepts(timepts)
        reference = self.equilibrium().state
        start = reference if x0 is None else np.asarray(x0, dtype=float)
        if start.shape != (self.nstates,):
            raise CaseError("x0", start.shape, f"a state of {self.nstates} values")
        table = self._input_table(inputs, timepts)
        rtol = self.default_rtol() if rtol is None else rtol
        scale = self._tolerance_scale(rtol, atol)
        varying = tuple(np.flatnonzero(np.any(table != table[:, :1], axis=1)))
        integrator = self._integrator(tuple(timepts - timepts[0]), varying, rtol, scale,
                                      int(max_steps))
        parameters = np.concatenate([table[:, 0], table[list(varying)].ravel(order="F")])
        try:
            final = integrator(x0=(start - reference) / scale, p=parameters)["xf"]
        except RuntimeError as exc:
            raise TethercsError("the integrator stopped: " + _cvodes_reason(exc)) from None
        states = reference[:, None] + scale[:, None] * np.hstack(
            [((start - reference) / scale)[:, None], np.array(final)])
        return control.TimeResponseData(
            timepts, self.response_outputs(states.T, table.T).T, states, table,
            output_labels=list(self.output_names),
            state_labels=list(self.state_names), input_labels=list(NONLINEAR_INPUTS),
            sysname=self.system.name or "tethered", plot_inputs=bool(np.any(table)),
            title=f"Nonlinear response of {self.system.name or 'the case'} "
                  f"({self.elements} links)")

    def _input_table(self, inputs, timepts):
        """Inputs as an array (13, len(timepts))."""
        count = len(NONLINEAR_INPUTS)
        table = np.zeros((count, timepts.size))
        if inputs is None:
            return table
        if isinstance(inputs, dict):
            unknown = sorted(set(inputs) - set(NONLINEAR_INPUTS))
            if unknown:
                raise CaseError("inputs", unknown, "names from " + ", ".join(NONLINEAR_INPUTS))
            for name, value in inputs.items():
                table[NONLINEAR_INPUTS.index(name)] = np.broadcast_to(
                    np.asarray(value, dtype=float), timepts.shape)
            return table
        values = np.asarray(inputs, dtype=float)
        if values.shape == (count,):
            return table + values[:, None]
        if values.shape != table.shape:
            raise CaseError("inputs", values.shape, f"({count},) or ({count}, {timepts.size})")
        return table + values

    def _tolerance_scale(self, rtol, atol):
        """Per-state scale ``atol / rtol``: the integrator works on the scaled departure."""
        if not (isinstance(rtol, (int, float)) and 1e-12 <= rtol <= 1e-1):
            raise CaseError("rtol", rtol, "a relative tolerance from 1e-12 to 0.1")
        if atol is None:
            # not below the round-off of the positions (a few ulp of the cable's length)
            floor = 100 * np.finfo(float).eps * self.system.cable.length / rtol
            return np.maximum(self.tolerance_scales(), floor)
        atol = np.broadcast_to(np.asarray(atol, dtype=float), (self.nstates,))
        if not np.all(atol > 0):
            raise CaseError("atol", atol, "positive tolerances")
        return atol / rtol

    def _integrator(self, grid, varying, rtol, scale, max_steps):
        """A CVODES integrator over ``grid`` (from 0) of the scaled departure from equilibrium,
        kept for reuse (an autonomous run in equal chunks builds it once)."""
        key = (grid, varying, rtol, scale.tobytes(), max_steps)
        cache = self.__dict__.setdefault("_integrators", {})
        if key not in cache:
            if len(cache) >= 8:
                cache.pop(next(iter(cache)))
            cache[key] = self._build_integrator(np.array(grid), varying, rtol, scale, max_steps)
        return cache[key]

    def _build_integrator(self, grid, varying, rtol, scale, max_steps):
        """CVODES on ``f(x_eq + scale xi, u(t)) / scale``: inputs ``x0 = xi(0)`` and ``p`` (the
        13 inputs at the start, then the rows ``varying`` over the grid, interpolated)."""
        import casadi as ca

        count = len(NONLINEAR_INPUTS)
        departure = ca.SX.sym("departure", self.nstates)
        time = ca.SX.sym("t")
        parameters = ca.SX.sym("inputs", count + grid.size * len(varying))
        inputs = [parameters[k] for k in range(count)]
        if varying:
            table = ca.interpolant("inputs", "linear", [grid], len(varying))
            values = table(time, parameters[count:])
            for row, k in enumerate(varying):
                inputs[k] = values[row]
        state = ca.DM(self.equilibrium().state) + ca.DM(scale) * departure
        rate = self.compiled(state, ca.vertcat(*inputs)) / ca.DM(scale)
        options = dict(reltol=rtol, abstol=rtol, max_order=2, max_num_steps=max_steps,
                       linear_solver="csparse")
        return ca.integrator("nonlinear", "cvodes",
                             dict(x=departure, p=parameters, t=time, ode=rate),
                             0.0, list(grid[1:]), options)


def _tethered_io_system_class():
    """:class:`TetheredIOSystem`, built on first use (python-control is imported lazily)."""
    import control

    class TetheredIOSystem(control.NonlinearIOSystem):
        """The nonlinear lumped-mass model as a python-control system, with its equilibrium.

        Made by :func:`nonlinear_system` or :meth:`NonlinearModel.io_system`. States, inputs
        and outputs are those of :class:`NonlinearModel` (absolute states: node and mass-centre
        positions in F; outputs are perturbations from the equilibrium).

        Attributes
        ----------
        model : NonlinearModel
        x_eq : ndarray
            The lumped equilibrium state: the natural ``X0`` of
            ``control.input_output_response`` and the point of ``control.linearize``.
        u_eq : ndarray
            The inputs at equilibrium (zeros).

        Notes
        -----
        ``control.linearize(nl, nl.x_eq, nl.u_eq)`` (or ``nl.linearize()``) differentiates the
        equations exactly (:meth:`NonlinearModel.jacobians`): python-control's default forward
        differences fail on the stiff links. States the model cannot represent (such as
        python-control's default ``X0 = 0``, every node at the anchor) raise a
        :class:`~tethercs.TethercsError` saying so (:meth:`NonlinearModel.check_state`).
        """

        def __init__(self, model, name=None):
            def update(t, x, u, params):
                model.check_state(x, u)
                return model.derivative(x, u)

            def output(t, x, u, params):
                model.check_state(x, u)
                return model.response_outputs(x, u)

            super().__init__(update, output, states=list(model.state_names),
                             inputs=list(NONLINEAR_INPUTS), outputs=list(model.output_names),
                             name=name or model.system.name or "tethered")
            self.model = model
            eq = model.equilibrium()
            self.x_eq = eq.state.copy()
            self.u_eq = eq.inputs.copy()

        def linearize(self, x0=None, u0=None, t=0, params=None, eps=None, copy_names=False,
                      **kwargs):
            """The exact linearisation at a state and input (default: the equilibrium).

            The signature of ``control.NonlinearIOSystem.linearize``; ``eps`` is accepted
            and ignored (no finite differences are taken), ``t`` and ``params`` too (the
            model is time-invariant and has no parameters). ``x0`` may be a
            ``control.OperatingPoint``. The state, input and output names are kept.

            Returns
            -------
            control.StateSpace
            """
            if isinstance(x0, control.OperatingPoint):
                x0, u0 = x0.states, x0.inputs if u0 is None else u0
            if u0 is not None and np.ndim(u0) == 0:
                u0 = np.full(self.ninputs, float(u0))
            a, b, c, d = self.model.jacobians(x0, u0)
            names = dict(states=list(self.state_labels), inputs=list(self.input_labels),
                         outputs=list(self.output_labels))
            linear = control.StateSpace(a, b, c, d, remove_useless_states=False, **names)
            if copy_names:
                linear._copy_names(self, prefix_suffix_name="linearized")
            return control.StateSpace(linear, **kwargs) if kwargs else linear

    TetheredIOSystem.__qualname__ = "TetheredIOSystem"
    return TetheredIOSystem


_MOVED = {"LimitCycleRun": "limit_cycles", "LimitCycleStudy": "limit_cycles",
          "limit_cycle": "limit_cycles"}
"""Names documented here whose home is another module (looked up on first use: that module
imports this one)."""


def __getattr__(name):
    if name == "TetheredIOSystem":
        return _tethered_io_system_class()
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(f"{__package__}.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _check_timepts(timepts):
    timepts = np.asarray(timepts, dtype=float)
    if timepts.ndim != 1 or timepts.size < 2 or not np.all(np.diff(timepts) > 0) \
            or not np.all(np.isfinite(timepts)):
        raise CaseError("timepts", timepts.shape, "at least two increasing, finite times")
    return timepts


def _cvodes_reason(exc):
    """The CVODES flag in a CasADi error, with what to do about it."""
    text = str(exc)
    for flag, advice in (("CV_TOO_MUCH_WORK", "too many steps (raise max_steps)"),
                         ("CV_CONV_FAILURE", "Newton's method failed (a link went slack?)"),
                         ("CV_ERR_FAILURE", "the error test failed repeatedly"),
                         ("CV_TOO_CLOSE", "the reporting times are too close")):
        if flag in text:
            return f"{flag}: {advice}"
    return text.splitlines()[-1] if text else type(exc).__name__


def nonlinear_system(sys, elements=20, *, stretch=1e-6, name=None):
    """The nonlinear lumped-mass model of a tethered system as a python-control system.

    Parameters
    ----------
    sys : TetheredSystem
    elements : int, optional
        Number of cable links N.
    stretch : float, optional
        Static strain of the most loaded link (sets the link stiffness).
    name : str, optional
        System name (default: the case name).

    Returns
    -------
    TetheredIOSystem
        A ``control.NonlinearIOSystem``: states as :attr:`NonlinearModel.state_names`, inputs
        :data:`NONLINEAR_INPUTS`, outputs :attr:`NonlinearModel.output_names` (perturbations
        from the lumped equilibrium: :data:`NONLINEAR_OUTPUTS`, then each body along the
        cable's own, as :meth:`NonlinearModel.simulate` gives them). Its ``x_eq`` and
        ``u_eq`` are the equilibrium state and inputs, ``model`` the :class:`NonlinearModel`;
        ``control.linearize(nl, nl.x_eq, nl.u_eq)`` uses the exact Jacobian
        (:meth:`NonlinearModel.jacobians`).

    Examples
    --------
    >>> import control, tethercs as tc
    >>> nl = tc.nonlinear_system(tc.load_case("delaurier1972"), elements=8)
    >>> bool(abs(nl.dynamics(0, nl.x_eq, nl.u_eq)).max() < 1e-4)  # the static residual
    True
    >>> plant = control.linearize(nl, nl.x_eq, nl.u_eq)  # exact, with the signal names
    >>> plant.output_labels[-2:]
    ['tension_A', 'tension_anchor']

    Simulate from the equilibrium (python-control's default ``X0 = 0`` puts every node at the
    anchor, which is refused), with the stiff integrator options of the model:

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> resp = control.input_output_response(
    ...     nl, t, 0.0, X0=nl.x_eq, solve_ivp_method="BDF",
    ...     solve_ivp_kwargs=nl.model.solver_options())
    """
    return NonlinearModel(sys, elements, stretch=stretch).io_system(name=name)


def _richardson(values, elements):
    """Extrapolate values converging as N^-2 from their last two members."""
    n1, n2 = elements[-2], elements[-1]
    w = (n2 / n1) ** 2
    return (w * values[-1] - values[-2]) / (w - 1.0)


def extrapolated_roots(sys, plane, near, elements=(16, 32), *, stretch=1e-6):
    """Eigenvalues of the linearised lumped model nearest given roots, extrapolated in N.

    For each N in ``elements`` the eigenvalue of the plane nearest each root of ``near`` is
    taken; the last two are extrapolated assuming an O(N^-2) error (Richardson).

    Parameters
    ----------
    sys : TetheredSystem
    plane : {"longitudinal", "lateral"}
    near : array_like, complex
        Roots to match, e.g. ``tc.roots(sys, plane).roots`` [rad/s].
    elements : sequence of int, optional
        Increasing numbers of links (at least two).
    stretch : float, optional

    Returns
    -------
    extrapolated : complex ndarray, shape of ``near``
    raw : complex ndarray, shape ``(len(elements),) + near.shape``
        The matched eigenvalues for each N.
    """
    near = np.atleast_1d(np.asarray(near, dtype=complex))
    elements = tuple(int(n) for n in elements)
    if len(elements) < 2 or any(b <= a for a, b in zip(elements, elements[1:])):
        raise CaseError("elements", elements, "at least two increasing numbers of links")
    raw = []
    for n in elements:
        eig = NonlinearModel(sys, n, stretch=stretch).eigenvalues(plane)
        raw.append(eig[np.argmin(np.abs(eig[None, :] - near[:, None]), axis=1)])
    raw = np.array(raw)
    return _richardson(raw, elements), raw
