"""Junctions: the bodies along the cable as links of the transmission-line chain.

Between two bodies the cable is a line like any other (tethercs.cable). A body along the cable
joins the line below it to the line above it: it carries the state of the paper's theory,
``v = (y, y')`` at the top of the lower piece, to the state at the foot of the upper piece,

    v+ = P(sigma) v-,

with ``P`` an entire (polynomial) function of sigma, so that the chain and the characteristic
function stay entire. A :class:`Junction` gives ``P`` and ``dP/dsigma``; the chain
(:class:`JunctionChain`) is the product of pieces and junctions from the anchor up, with the
interface of :class:`tethercs.cable.CableChain` the characteristic function uses.

Point body (mass m, added mass m_a, drag area, in the plane's normal direction): continuity of
the displacement and the force balance normal to the cable, the tension perturbation being the
constraint reaction along it,

    T+ y'+ = T- y'- + Z(sigma) y,     Z = (m + m_a) sigma^2 + c sigma + k,

``P = [[T+, 0], [Z, T-]]`` (times the positive constant T+); the kink is neglected as the
theory neglects the cable's curvature. Rigid body, laterally: its Newton-Euler equations with
both cable forces and the side displacement of each attachment continuous with its cable's
end; ``P`` comes from Cramer's rule on the square system ``A(sigma) u = R v-``
(``P = S adj(A) R``: entire; the factor det A is the amplitude of the lower line). In the
plane a rigid body's pitch moves the cable above it along its length, which the paper's
theory leaves out: there the curvature-coupled theory's junctions
(:mod:`tethercs.coupled_junctions`) are needed.
"""

from __future__ import annotations

import abc
import math
from types import SimpleNamespace

import numpy as np

import scipy.linalg

from .cable import (_WIDE, CableChain, _chain_product, altitude_stiffness, check_section_count,
                    compiled_kernels, discretize, march_point, march_sections, section_edges)
from .chain_numerics import sample_points

from .errors import CaseError
from .junction_statics import fluid_height
from .linear import (assemble_6dof, cross_matrix, dimensional_derivatives, pitch_rotation,
                     stratified)
from .signals import kink_bisector

__all__ = ["Junction", "PointJunction", "RigidJunction", "JunctionChain", "junctions_of",
           "discretize_with_junctions", "link_lengths", "refuse_bodies", "rigid_parts", "Piece",
           "section_counts", "pieces_of", "design_pieces", "transfer_polynomial",
           "POLYNOMIAL_DEGREE"]

_PLANE_DOFS = {"longitudinal": (0, 2, 4), "lateral": (1, 3, 5)}


def refuse_bodies(system, what):
    """A clear error where an analysis does not support bodies along the cable yet."""
    bodies = getattr(getattr(system, "cable", None), "bodies", ())
    if bodies:
        raise CaseError("cable.bodies", ", ".join(b.name for b in bodies),
                        f"no bodies along the cable: {what} does not support them yet")


def link_lengths(cable, elements):
    """Link lengths putting a node exactly at each body along the cable, and those nodes.

    The pieces between the anchor, the bodies and the top share the ``elements`` links in
    proportion to their lengths (largest remainders, at least one each), each piece cut
    evenly. Returns the lengths (elements,) and the bodies' free-node indices (0-based).
    """
    bodies = cable.bodies
    if not bodies:
        return np.full(elements, cable.length / elements), np.zeros(0, dtype=int)
    ends = np.array([0.0] + [b.position for b in bodies] + [cable.length])
    pieces = np.diff(ends)
    if elements < pieces.size:
        raise CaseError("elements", elements, f"at least {pieces.size}: one link per piece "
                        f"of cable between the {len(bodies)} bodies along it and the ends")
    share = elements * pieces / cable.length
    count = np.maximum(np.floor(share).astype(int), 1)
    while count.sum() > elements:  # the minimum of one took links from the longest pieces
        count[np.argmax(np.where(count > 1, count - share, -np.inf))] -= 1
    for k in np.argsort(count - share)[:elements - count.sum()]:
        count[k] += 1
    lengths = np.repeat(pieces / count, count)
    return lengths, np.cumsum(count)[:-1] - 1


class Junction(abc.ABC):
    """A body along the cable in one plane of the paper's theory: the entire transfer
    ``v+ = P(sigma) v-`` of the state ``v = (y, y')``. A new kind of junction (or of end)
    implements :meth:`transfer`; the chain needs nothing else."""

    @abc.abstractmethod
    def transfer(self, sigma, derivative=True):
        """``P`` and ``dP/dsigma`` as four arrays each (P00, P01, P10, P11), shape of sigma."""

    def transfer_at(self, x):
        """``P`` and ``dP/dsigma`` at one complex ``x``: two tuples of four complex numbers."""
        return tuple(tuple(complex(v[0]) for v in part) for part in self.transfer(np.array([x])))

    def through_at(self, x, state):
        """The state (y, y', dy, dy') above the junction at one complex ``x``."""
        (a, b, c, d), (da, db, dc, dd) = self.transfer_at(x)
        y, p, dy, dp = state
        return (a * y + b * p, c * y + d * p,
                da * y + db * p + a * dy + b * dp, dc * y + dd * p + c * dy + d * dp)

    def response(self, sigma, loads):
        """The junction loaded by external forces, for the frequency responses.

        Parameters
        ----------
        sigma : complex ndarray, shape (P,)
        loads : ndarray, shape (3, c)
            Columns of generalised loads on the body in F, ``(F_x, F_z, M_y)`` in the plane,
            ``(F_y, M_x, M_z)`` laterally, moments about its mass centre.

        Returns
        -------
        P : complex ndarray, shape (P, 2, 2)
        F : complex ndarray, shape (P, 2, c)
            ``v+ = P v- + F l``: the physical transfer (no factor) and the loads' forcing.
        D : complex ndarray, shape (P, 3, 2)
        G : complex ndarray, shape (P, 3, c)
            The body's displacement ``(x, z, theta)`` or ``(y, phi, psi)`` of its mass
            centre ``= D v- + G l``.
        """
        raise CaseError("cable.bodies", self.name, "bodies whose junction has a frequency "
                        f"response ({type(self).__name__} has none yet)")

    def gust_loads(self):
        """The generalised loads (3, k) on the body per unit gust component of the plane
        (``u_gust``, ``w_gust``; ``v_gust``), as :meth:`response` takes them."""
        raise CaseError("cable.bodies", self.name, "bodies whose junction has a frequency "
                        f"response ({type(self).__name__} has none yet)")


class PointJunction(Junction):
    """A point body: ``P = [[T+, 0], [Z(sigma), T-]]``."""

    def __init__(self, body, state, plane, system):
        self.name = body.name
        self.below, self.above = state.tension_below, state.tension_above
        self.mass = body.mass + body.added_mass
        self.damping, self.stiffness = _point_loads(body, state, plane, system)
        # the direction it moves along, on its generalised load rows (and its displacement's)
        angle = _normal(state)[0]
        self._direction = (np.array([math.sin(angle), -math.cos(angle), 0.0])
                           if plane == "longitudinal" else np.array([1.0, 0.0, 0.0]))
        drag = 0.5 * state.density * body.drag_area * state.wind  # the gust's: (I + X X^T)
        self._gust = drag * (np.diag([2.0, 1.0, 0.0])[:, :2] if plane == "longitudinal"
                             else np.array([[1.0], [0.0], [0.0]]))
        # P = P0 + sigma P1 + sigma^2 P2
        self.polynomial = np.array([[[self.above, 0.0], [self.stiffness, self.below]],
                                    [[0.0, 0.0], [self.damping, 0.0]],
                                    [[0.0, 0.0], [self.mass, 0.0]]])

    def response(self, sigma, loads):
        P, _ = self.transfer(sigma, derivative=False)
        transfer = np.stack([np.stack([P[0], P[1]], -1), np.stack([P[2], P[3]], -1)],
                            -2) / self.above
        forcing = np.zeros((sigma.size, 2, loads.shape[1]), complex)
        forcing[:, 1] = -(self._direction @ loads) / self.above  # T+ y'+ = ... - F_n
        D = np.zeros((sigma.size, 3, 2))
        D[:, :, 0] = self._direction
        return transfer, forcing, D, np.zeros((sigma.size, 3, loads.shape[1]))

    def gust_loads(self):
        return self._gust

    def through_at(self, x, state):
        y, p, dy, dp = state
        Z = (self.mass * x + self.damping) * x + self.stiffness
        dZ = 2.0 * self.mass * x + self.damping
        return (self.above * y, Z * y + self.below * p, self.above * dy,
                dZ * y + Z * dy + self.below * dp)

    def transfer_at(self, x):
        Z = (self.mass * x + self.damping) * x + self.stiffness
        dZ = 2.0 * self.mass * x + self.damping
        return ((complex(self.above), 0j, complex(Z), complex(self.below)),
                (0j, 0j, complex(dZ), 0j))

    def transfer(self, sigma, derivative=True):
        zero, one = np.zeros(sigma.shape, complex), np.ones(sigma.shape)
        Z = (self.mass * sigma + self.damping) * sigma + self.stiffness
        P = (self.above * one, zero, Z, self.below * one)
        if not derivative:
            return P, None
        dZ = 2.0 * self.mass * sigma + self.damping
        return P, (zero, zero, dZ, zero)


def _normal(state):
    """The bisector of the kink: the normal the first-order theory uses at the body."""
    angle = kink_bisector(state)
    return angle, np.array([-math.sin(angle), math.cos(angle)])  # cable frame (X, Z)


def _point_loads(body, state, plane, system):
    """Linearised drag damping and altitude stiffness of a point body along the normal.

    The drag ``rho C_D A |V| V / 2`` of the air-relative velocity ``V = U X - v`` changes by
    ``-rho C_D A U (I + X X^T) v / 2``: along the in-plane normal ``n`` the factor is
    ``1 + (n . X)^2``, laterally 1. In a stratified fluid a normal displacement climbs
    ``zeta cos(phi)`` and meets the loads' height gradient (drag through rho and U, buoyancy
    through rho).
    """
    angle, n = _normal(state)
    drag = 0.5 * state.density * body.drag_area * state.wind
    if plane == "lateral":
        return drag, 0.0
    damping = drag * (1.0 + n[0] ** 2)
    if not stratified(system):
        return damping, 0.0
    env = system.environment
    d_density = float(env.density_gradient_at(state.altitude))
    shear = float(env.wind_shear_at(state.z))
    d_drag = (0.5 * d_density * state.wind**2 + state.density * state.wind * shear) \
        * body.drag_area
    d_buoyancy = body.buoyancy_force(d_density, env.gravity) if body.volume is not None else 0.0
    return damping, -float(n @ np.array([d_drag, d_buoyancy])) * math.cos(angle)


# ---------------------------------------------------------------------------------------------
# Rigid body
# ---------------------------------------------------------------------------------------------

def _stand_in(body, state, system):
    """An equilibrium-like record of a rigid body along the cable, for the top body's
    Newton-Euler assembly (:func:`tethercs.linear.assemble_6dof`) without a cable term; it
    meets the fluid where its statics do (:func:`tethercs.junction_statics.fluid_height`)."""
    record = SimpleNamespace(
        system=SimpleNamespace(body=body.as_body("lower"), environment=system.environment,
                               analysis=system.analysis),
        trim_pitch=state.pitch, angle_of_attack=state.pitch, drag=state.drag,
        lift=state.lift, pitching_moment=state.pitching_moment, buoyancy=state.buoyancy,
        density=state.density, dynamic_pressure=state.dynamic_pressure,
        altitude=state.altitude, height=state.z, wind_at_body=state.wind,
        fluid_height=fluid_height(body, state, system), mass_properties=None,
        aerodynamics=None, tension_top=0.0, angle_top=0.0)
    return record


def _directions(angle):
    """Tangent (away from the anchor) and in-plane normal in F (x = -X, z = -Z)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([-c, 0.0, -s]), np.array([s, 0.0, -c])


def _point_map(r):
    """Displacement of the body point ``r`` per X = (d, eps): ``d - r x eps``."""
    return np.hstack([np.eye(3), -cross_matrix(r)])


_NEEDS_COUPLED = (
    "'coupled' for a rigid body along the cable ({!r}): its pitch moves the cable above it "
    "along its own length, a motion the paper's first-order theory leaves out (the lateral "
    "plane keeps the paper's theory)")


def rigid_parts(body, state, system):
    """A rigid body's 6-DOF matrices in F with both cables' trim forces, and the maps from
    X = (d, eps) to the displacements of its lower and upper attachments.

    ``K6`` adds to the top body's trim-load stiffness (aerodynamics and buoyancy turning
    with the body) the moments ``(eps x r) x F`` of the two cable forces ``F`` at their
    attachments ``r``.
    """
    record = _stand_in(body, state, system)
    M6, C6, K6 = assemble_6dof(record, dimensional_derivatives(record))
    rotation = pitch_rotation(state.pitch)
    r_lower, r_upper, _ = (rotation @ p for p in body.points())
    t_lo, t_up = _directions(state.angle_below)[0], _directions(state.angle_above)[0]
    K6 = K6.copy()
    for force, r in ((state.tension_above * t_up, r_upper),
                     (-state.tension_below * t_lo, r_lower)):
        K6[3:, 3:] -= cross_matrix(force) @ cross_matrix(r)
    return (M6, C6, K6), (_point_map(r_lower), _point_map(r_upper))


class RigidJunction(Junction):
    """A rigid body between two cables, in the lateral plane of the paper's theory (the
    longitudinal plane needs the curvature-coupled theory, :mod:`tethercs.coupled_junctions`).

    Attributes
    ----------
    M, C, K : ndarray
        The body's reduced matrices on the unconstrained coordinates ``q`` (``X = N q``),
        both cables' trim forces included in K.
    """

    def __init__(self, body, state, plane, system):
        self.name, self.plane = body.name, plane
        if plane == "longitudinal":
            raise CaseError("analysis.in_plane", "delaurier", _NEEDS_COUPLED.format(body.name))
        (M6, C6, K6), (lower, upper) = rigid_parts(body, state, system)
        side = np.array([0.0, 1.0, 0.0])  # the lateral displacement of both cables
        dofs = list(_PLANE_DOFS[plane])
        self.M, self.C, self.K = (a[np.ix_(dofs, dofs)] for a in (M6, C6, K6))
        self._lower = (side @ lower)[dofs]  # y- per q
        self._upper = (side @ upper)[dofs]  # y+ per q
        self._force_lower = -state.tension_below * (lower.T @ side)[dofs]  # per y'-
        self._force_upper = state.tension_above * (upper.T @ side)[dofs]  # per y'+
        self._check_regular(body)
        # a gust changes the air-relative velocity by -v_gust
        self._gust = -dimensional_derivatives(_stand_in(body, state, system)).velocity[
            np.ix_(dofs, [1])]
        # its Cramer determinants as polynomials in sigma (the compiled kernels and the
        # design evaluate them so); None where they do not fit (its values serve then)
        try:
            self.polynomial = transfer_polynomial(self, paper_transfer_matrix(self), 2)
        except CaseError:
            self.polynomial = None

    def response(self, sigma, loads):
        A, _, R, nq = self._system(np.ravel(sigma))
        rhs = np.zeros((nq + 2, 2 + loads.shape[1]))
        rhs[:, :2] = R
        rhs[2:, 2:] = loads  # the Newton-Euler rows take the loads
        u = np.linalg.solve(A, rhs)
        return u[:, nq:, :2], u[:, nq:, 2:], u[:, :nq, :2], u[:, :nq, 2:]

    def gust_loads(self):
        return self._gust

    def _check_regular(self, body):
        """The junction must determine the upper state: else the body has a motion that
        neither cable sees (coincident attachments) and the chain cannot carry it."""
        probe = np.array([0.37 + 1.3j])
        P, _ = self.transfer(probe, derivative=False)
        size = sum(abs(complex(p[0])) for p in P)
        scale = (1.0 + np.max(np.abs(self.M)) + np.max(np.abs(self.K))) ** self.M.shape[0]
        if not size > 1e-12 * scale:
            raise CaseError(f"cable.bodies.{body.name}", "its attachments",
                            "attachment points that both cables see (distinct lower and upper "
                            "attachments, or a point body instead)")

    def _system(self, sigma):
        """``A(sigma)`` on u = (q, y+, y'+) and the constant ``R`` on v- = (y-, y'-)."""
        nq = self.M.shape[0]
        B = (self.M * sigma[:, None, None] + self.C) * sigma[:, None, None] + self.K
        A = np.zeros((sigma.size, nq + 2, nq + 2), complex)
        A[:, 0, :nq] = self._lower
        A[:, 1, :nq] = self._upper
        A[:, 1, nq] = -1.0
        A[:, 2:, :nq] = B
        A[:, 2:, nq + 1] = -self._force_upper
        R = np.zeros((nq + 2, 2))
        R[0, 0] = 1.0
        R[2:, 1] = self._force_lower
        dA = np.zeros_like(A)
        dA[:, 2:, :nq] = 2.0 * self.M * sigma[:, None, None] + self.C
        return A, dA, R, nq

    def transfer(self, sigma, derivative=True):
        shape = sigma.shape
        A, dA, R, nq = self._system(np.ravel(sigma))
        P, dP = [], []
        for k in (nq, nq + 1):  # the columns of y+ and y'+
            for col in range(2):
                Ak = A.copy()
                Ak[:, :, k] = R[:, col]
                P.append(np.linalg.det(Ak).reshape(shape))
                if derivative:  # d det = sum over the sigma-dependent columns (q's)
                    total = 0.0
                    for j in range(nq):
                        Aj = Ak.copy()
                        Aj[:, :, j] = dA[:, :, j]
                        total = total + np.linalg.det(Aj)
                    dP.append(np.asarray(total).reshape(shape))
        return tuple(P), (tuple(dP) if derivative else None)


_KINDS = {False: PointJunction, True: RigidJunction}


def junction_eigenvalues(plane_model):
    """The rigid bodies' own modes on massless strings, for sizing root-search regions: each
    held by the two cable pieces next to it (stiffness T/length each side, the lower cable's
    end fixed along itself), with its mass, damping and stiffness. A point body is passive
    (drag damps it) and its modes are the cable's: none. Empty without rigid bodies."""
    line = plane_model.cable
    eq = getattr(line, "equilibrium", None)
    states = getattr(eq, "bodies", ())
    if not states:
        return np.zeros(0, complex)
    system = eq.system
    stations = [0.0] + [b.position for b in states] + [float(line.length)]
    out = []
    for k, (body, state) in enumerate(zip(system.cable.bodies, states)):
        if not body.is_rigid:
            continue
        springs = (state.tension_below / (stations[k + 1] - stations[k]),
                   state.tension_above / (stations[k + 2] - stations[k + 1]))
        M, C, K = _held_body(body, state, line.plane, system, springs)
        out.append(_quadratic_eigenvalues(M, C, K))
    return np.concatenate(out) if out else np.zeros(0, complex)


def _held_body(body, state, plane, system, springs):
    """(M, C, K) of a rigid body along the cable held by the strings next to it."""
    (M6, C6, K6), (lower, upper) = rigid_parts(body, state, system)
    dofs = list(_PLANE_DOFS[plane])
    if plane == "longitudinal":
        (t_lo, e_lo), e_up = _directions(state.angle_below), _directions(state.angle_above)[1]
        basis = scipy.linalg.null_space((t_lo @ lower)[dofs][None, :])
    else:
        e_lo = e_up = np.array([0.0, 1.0, 0.0])
        basis = np.eye(3)
    K = K6[np.ix_(dofs, dofs)].copy()
    for spring, e, point in ((springs[0], e_lo, lower), (springs[1], e_up, upper)):
        row = (e @ point)[dofs]
        K += spring * np.outer(row, row)
    return tuple(basis.T @ a @ basis for a in (M6[np.ix_(dofs, dofs)], C6[np.ix_(dofs, dofs)], K))


def _quadratic_eigenvalues(M, C, K):
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    return scipy.linalg.eig(A, B, right=False)


def junctions_of(line):
    """The junctions of a plane's cable line, from the anchor up (none without bodies)."""
    eq = getattr(line, "equilibrium", None)
    states = getattr(eq, "bodies", ())
    if not states:
        return ()
    cached = line.__dict__.get("_junctions")
    if cached is None:
        system = eq.system
        cached = tuple(_KINDS[body.is_rigid](body, state, line.plane, system)
                       for body, state in zip(system.cable.bodies, states))
        line.__dict__["_junctions"] = cached
    return cached


# ---------------------------------------------------------------------------------------------
# The chain of pieces and junctions
# ---------------------------------------------------------------------------------------------

class Piece:
    """The cable line between two stations, as a line of its own (arc length from its foot)."""

    def __init__(self, line, start, end):
        self._line, self.start, self.length = line, float(start), float(end - start)
        self.plane = line.plane

    def coefficients(self, s):
        return self._line.coefficients(self.start + np.asarray(s, dtype=float))

    def altitude_stiffness(self, s):
        return self._line.altitude_stiffness(self.start + np.asarray(s, dtype=float))

    # the curvature-coupled theory's coefficients (tethercs.coupled._system_matrices)
    @property
    def tension_top(self):
        return self._line.tension_top

    def tangential_coefficients(self, s):
        return self._line.tangential_coefficients(self.start + np.asarray(s, dtype=float))

    def altitude_loads(self, s):
        return self._line.altitude_loads(self.start + np.asarray(s, dtype=float))

    def _local_state(self, s):
        return self._line._local_state(self.start + np.asarray(s, dtype=float))

    # the gust's loads (the frequency responses)
    def gust_loads(self, s):
        return self._line.gust_loads(self.start + np.asarray(s, dtype=float))

    def tangential_gust_loads(self, s):
        return self._line.tangential_gust_loads(self.start + np.asarray(s, dtype=float))


POLYNOMIAL_DEGREE = 6
"""Degree in sigma of every junction's transfer in the CasADi design: a rigid body's Cramer
determinants have its three quadratic columns (a point body's, degree 2, is padded)."""


def design_pieces(line, n, order=4):
    """Each piece of a line with bodies on n sections of its own, and the junctions: the
    CasADi design's fixed layout (a design may move a body along the cable)."""
    return [discretize(p, n, order) for p in pieces_of(line)], junctions_of(line)


def transfer_polynomial(junction, transfer, size):
    """A junction's entire transfer ``P(sigma)`` as the coefficients (degree + 1, size, size)
    of its powers of sigma, ``degree = POLYNOMIAL_DEGREE``: a point body's exactly, a rigid
    body's from its values on a circle of the radius of its own modes (a discrete Fourier
    transform, unitary: to rounding), checked against ``transfer`` inside and outside it (to
    100 times the radius, 1e-9 of the values there).

    Parameters
    ----------
    junction : Junction or CoupledJunction
    transfer : callable
        sigma (P,) -> P(sigma) (P, size, size).
    size : int
    """
    exact = getattr(junction, "polynomial", None)
    out = np.zeros((POLYNOMIAL_DEGREE + 1, size, size))
    if exact is not None:
        out[:exact.shape[0]] = exact
        return out
    M, K = (float(np.abs(getattr(junction, name, 0.0)).max()) for name in "MK")
    radius = math.sqrt(K / M) if M > 0 and K > 0 else 1.0  # its own modes' scale
    count = POLYNOMIAL_DEGREE + 2
    circle = radius * np.exp(2j * np.pi * np.arange(count) / count)
    coefficients = np.fft.fft(transfer(circle), axis=0) / count
    out = (coefficients[:POLYNOMIAL_DEGREE + 1].real
           / radius ** np.arange(POLYNOMIAL_DEGREE + 1)[:, None, None])
    probes = radius * np.array([0.1 + 0.3j, -0.4 + 0.7j, 2.5 + 1.5j, -6.0 + 8.0j, 100.0j])
    values = transfer(probes)
    fitted = sum(c[None] * probes[:, None, None] ** k for k, c in enumerate(out))
    scale = np.abs(values).max(axis=(1, 2))[:, None, None]
    if not np.all(np.abs(fitted - values) <= 1e-9 * scale):
        raise CaseError(f"cable.bodies.{junction.name}", "its transfer", "a body whose "
                        f"junction is a polynomial of degree {POLYNOMIAL_DEGREE} in sigma (the "
                        "CasADi design)")
    return out


def paper_transfer_matrix(junction):
    """The callable sigma -> P (P, 2, 2) of a junction of the paper's theory."""
    def matrix(sigma):
        P, _ = junction.transfer(sigma, derivative=False)
        return np.stack([np.stack([P[0], P[1]], -1), np.stack([P[2], P[3]], -1)], -2)

    return matrix


def pieces_of(line):
    """The pieces of cable of a line between the anchor, the bodies along it and the top."""
    stations = [0.0] + [b.position for b in line.equilibrium.bodies] + [float(line.length)]
    return [Piece(line, a, b) for a, b in zip(stations[:-1], stations[1:])]


def section_counts(lengths, segments):
    """Sections of each piece: its share of ``segments``, at least one."""
    total = sum(lengths)
    return [max(1, int(round(segments * h / total))) for h in lengths]


def discretize_with_junctions(line, segments, order):
    """The chain of a line with bodies along it: each piece discretised on its own sections
    (their edges fall on the bodies, where the coefficients jump), as
    :func:`tethercs.cable.discretize` does, the line sampled once for all pieces."""
    junctions = junctions_of(line)
    pieces = pieces_of(line)
    counts = section_counts([p.length for p in pieces], int(segments))
    for n in counts:
        check_section_count(n)
    samples = [sample_points(section_edges(p, n), order) for p, n in zip(pieces, counts)]
    where = np.concatenate([p.start + s.ravel() for p, (_, s) in zip(pieces, samples)])
    T, G, m, c = (np.asarray(a, dtype=float) for a in line.coefficients(where))
    e = altitude_stiffness(line, where)
    chains, first = [], 0
    for h, s in samples:
        part = slice(first, first + s.size)
        chains.append(CableChain.from_samples(h, *(a[part].reshape(s.shape)
                                                   for a in (T, G, m, c)), order,
                                              e[part].reshape(s.shape)))
        first += s.size
    return JunctionChain(chains, junctions)


class JunctionChain:
    """Pieces of cable and the junctions between them, with :class:`CableChain`'s top state."""

    def __init__(self, pieces, junctions):
        self.pieces, self.junctions = list(pieces), tuple(junctions)
        self.order = self.pieces[0].order

    @property
    def segments(self):
        return sum(p.segments for p in self.pieces)

    def top_state(self, sigma, derivative=True):
        """(y, y') at the top for y(0) = 0, y'(0) = 1, their sigma-derivatives and the
        logarithm of the positive factor divided out (see CableChain.top_state)."""
        sigma = np.asarray(sigma, dtype=complex)
        x = sigma.ravel()
        kernels = compiled_kernels()
        if kernels is not None:  # each piece on the plain chain's kernel, junctions between
            *out, log_scale = kernels.junction_top_state(self, x, derivative)
            out = [a.reshape(sigma.shape) if a is not None else None for a in out]
            return (*out, log_scale.reshape(sigma.shape))
        if x.size <= _WIDE:
            out, log_scale = self._top_state_wide(x)
        else:
            out, log_scale = self._top_state_long(x)
        out = [a.reshape(sigma.shape) for a in out]
        if not derivative:
            out[2] = out[3] = None
        return (*out, log_scale.reshape(sigma.shape))

    def _top_state_wide(self, x):
        """Few points: every section and junction as a factor of one tree product."""
        factors, log_scale = [], np.zeros(x.shape)
        for k, piece in enumerate(self.pieces):
            E, dE, log_piece = piece.sections(x)
            factors.append((E, dE))
            log_scale += log_piece
            if k < len(self.junctions):
                P, dP = self.junctions[k].transfer(x)
                factors.append((tuple(a[:, None] for a in P), tuple(a[:, None] for a in dP)))
        E = tuple(np.concatenate([f[0][i] for f in factors], axis=1) for i in range(4))
        dE = tuple(np.concatenate([f[1][i] for f in factors], axis=1) for i in range(4))
        E, dE, norm = _chain_product(E, dE)
        # v0 = (0, 1): the second column of the product
        return [E[1][:, 0], E[3][:, 0], dE[1][:, 0], dE[3][:, 0]], log_scale + norm

    def _top_state_long(self, x):
        """Many points: march piece by piece."""
        state = [np.zeros_like(x), np.ones_like(x), np.zeros_like(x), np.zeros_like(x)]
        log_scale = np.zeros(x.shape)
        for k, piece in enumerate(self.pieces):
            state, log_piece = march_sections(piece, x, state)
            log_scale += log_piece
            if k < len(self.junctions):
                state = _through(self.junctions[k], x, state)
            state, log_norm = _normalised(state)
            log_scale += log_norm
        return state, log_scale

    def _top_state_scalar(self, x):
        """One point (Newton steps): the compiled kernel, else plain complex arithmetic, as
        CableChain's."""
        kernels = compiled_kernels()
        if kernels is not None:
            return kernels.junction_point(self, complex(x))
        return self._top_state_python(x)

    def _top_state_python(self, x):
        """:meth:`_top_state_scalar` in plain complex arithmetic."""
        x = complex(x)
        state, log_scale = (0j, 1 + 0j, 0j, 0j), 0.0
        for k, piece in enumerate(self.pieces):
            state, log_piece = march_point(piece, x, state)
            log_scale += log_piece
            if k < len(self.junctions):
                state = self.junctions[k].through_at(x, state)
            size = max(abs(state[0]), abs(state[1]))
            if size > 0:
                state = tuple(v / size for v in state)
                log_scale += math.log(size)
        return (*state, log_scale)


def _through(junction, x, state):
    """The state above a junction: v+ = P v-, dv+ = dP v- + P dv-."""
    y, p, dy, dp = state
    (a, b, c, d), (da, db, dc, dd) = junction.transfer(x)
    return [a * y + b * p, c * y + d * p,
            da * y + db * p + a * dy + b * dp, dc * y + dd * p + c * dy + d * dp]


def _normalised(state):
    scale = np.maximum(np.abs(state[0]), np.abs(state[1]))
    scale = np.where(scale > 0, scale, 1.0)
    return [a / scale for a in state], np.log(scale)
