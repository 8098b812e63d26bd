"""Bodies along the cable in the curvature-coupled theory.

The coupled theory's state ``v = (zeta, beta, u, tau/T0)`` (:mod:`tethercs.coupled`) keeps the
tangential displacement and the tension perturbation, so a junction is exact to first order,
kink included: the displacement of each attachment is continuous with its cable's end
(``d = zeta n + u t`` of each cable there), and the body's Newton-Euler equations take both cable
forces, ``+(tau t + T beta n)`` from the cable above and ``-(tau t + T beta n)`` from the one
below. The junction maps ``v-`` to ``v+ = P(sigma) v-`` (4x4, entire); the chain carries the
exterior product of the two anchor solutions, which ``P`` maps by its 2x2 minors.

Point body: ``d = zeta- n- + u- t-``, ``zeta+ = n+ . d``, ``u+ = t+ . d`` and
``tau+ t+ + T+ beta+ n+ = tau- t- + T- beta- n- + B(sigma) d`` with the body's 2x2
``B = (m + m_a) sigma^2 I + C sigma + K`` (drag ``rho C_D A U (I + X X^T)/2``; in a stratified
fluid the loads' height gradient). Rigid body: seven unknowns ``(x, z, theta, v+)`` and the
seven equations of both attachments and Newton-Euler; ``P`` by Cramer's rule.
"""

from __future__ import annotations

import abc
import math

import numpy as np

from .cable import check_section_count, compiled_kernels
from .chain_numerics import taylor_polynomial
from .coupled import (_ANCHOR, _CHUNK, _GROUP_GROWTH, _KERNEL_POINTS, _SERIES_BLOCK,
                      _SERIES_GROWTH, CoupledChain, CoupledCharacteristicFunction)
from .coupled import _apply as _apply_pair
from .coupled import (_compound_with_derivative, _orthonormalise, _real_times_complex,
                      _taylor_matrix, _tree_product, _tree_product_bounded, _wedge)
from .junctions import _stand_in, pieces_of, rigid_parts, section_counts, transfer_polynomial
from .errors import CaseError
from .linear import dimensional_derivatives, stratified

__all__ = ["CoupledJunction", "CoupledPointJunction", "CoupledRigidJunction",
           "CoupledJunctionChain", "CoupledJunctionFunction", "coupled_junctions_of"]

_DOFS = [0, 2, 4]  # x, z, theta of X = (d, eps)
_BLOCK = 32  # points whose section propagators are built together
_PAIR_FROM = 16  # more points than this march the anchor pair (the pieces' many-point paths)


def _frame(angle):
    """Tangent (away from the anchor) and normal in the cable frame (X, Z)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c, s]), np.array([-s, c])


class CoupledJunction(abc.ABC):
    """A body along the cable in the coupled theory: ``v+ = P(sigma) v-`` on the state
    ``v = (zeta, beta, u, tau/T0)``."""

    @abc.abstractmethod
    def transfer(self, sigma):
        """``P`` and ``dP/dsigma``, arrays of shape ``sigma.shape + (4, 4)``."""

    @abc.abstractmethod
    def response(self, sigma, loads):
        """The junction loaded by external forces, for the frequency response.

        Parameters
        ----------
        sigma : complex ndarray, shape (P,)
        loads : ndarray, shape (3, c)
            Columns of generalised loads on the body in F: the force ``(F_x, F_z)`` and the
            moment ``M_y`` about its mass centre (a point body takes no moment).

        Returns
        -------
        P : complex ndarray, shape (P, 4, 4)
        F : complex ndarray, shape (P, 4, c)
            ``v+ = P v- + F l``: the physical transfer (no factor) and the loads' forcing.
        D : complex ndarray, shape (P, 3, 4)
        G : complex ndarray, shape (P, 3, c)
            The body's displacement ``(x, z, theta)`` in F (of its mass centre; a point
            body's theta is 0) ``= D v- + G l``.
        """

    @abc.abstractmethod
    def gust_loads(self):
        """The generalised loads (3, 2) on the body per unit ``u_gust`` and ``w_gust`` (the
        air's velocity perturbation in F), as :meth:`response` takes them."""


class CoupledPointJunction(CoupledJunction):
    """A point body in the coupled theory (see the module docstring)."""

    def __init__(self, body, state, system, T0):
        self.name = body.name
        t_lo, n_lo = _frame(state.angle_below)
        t_up, n_up = _frame(state.angle_above)
        drag = 0.5 * state.density * body.drag_area * state.wind
        self.M = (body.mass + body.added_mass) * np.eye(2)
        self.C = drag * np.diag([2.0, 1.0])  # I + X X^T along the wind
        self.K = _altitude_stiffness(body, state, system)
        self.moves = np.column_stack([n_lo, np.zeros(2), t_lo, np.zeros(2)])  # d per v-
        self.pulls = np.column_stack([np.zeros(2), state.tension_below * n_lo, np.zeros(2),
                                      T0 * t_lo])  # lower cable force per v-
        self.rows = (n_up, t_up, state.tension_above, T0)
        # P = P0 + sigma P1 + sigma^2 P2 (the compiled chain evaluates it per point)
        forces = (self.K @ self.moves + self.pulls, self.C @ self.moves, self.M @ self.moves)
        self.polynomial = np.array([
            [n_up @ self.moves if k == 0 else np.zeros(4), n_up @ F / state.tension_above,
             t_up @ self.moves if k == 0 else np.zeros(4), t_up @ F / T0]
            for k, F in enumerate(forces)])

    def transfer(self, sigma):
        x = sigma[:, None, None]
        B = (self.M * x + self.C) * x + self.K
        force = B @ self.moves + self.pulls
        dforce = (2.0 * self.M * x + self.C) @ self.moves
        n_up, t_up, T_up, T0 = self.rows
        P = np.stack([np.broadcast_to(n_up @ self.moves, force.shape[:1] + (4,)),
                      np.einsum("i,nij->nj", n_up, force) / T_up,
                      np.broadcast_to(t_up @ self.moves, force.shape[:1] + (4,)),
                      np.einsum("i,nij->nj", t_up, force) / T0], axis=1)
        dP = np.zeros_like(P)
        dP[:, 1] = np.einsum("i,nij->nj", n_up, dforce) / T_up
        dP[:, 3] = np.einsum("i,nij->nj", t_up, dforce) / T0
        return P, dP

    def response(self, sigma, loads):
        n_up, t_up, T_up, T0 = self.rows
        P = self.transfer(sigma)[0]
        force = -np.asarray(loads, float)[:2]  # F (x, z) to the cable frame (X, Z)
        # the external force relieves the upper cable: tau+ t+ + T+ beta+ n+ = ... - F
        forcing = np.zeros((4, force.shape[1]))
        forcing[1], forcing[3] = -n_up @ force / T_up, -t_up @ force / T0
        D = np.zeros((3, 4))
        D[:2] = -self.moves  # the displacement d (cable frame) in F
        return (P, np.broadcast_to(forcing, (sigma.size,) + forcing.shape),
                np.broadcast_to(D, (sigma.size, 3, 4)),
                np.zeros((sigma.size, 3, force.shape[1])))

    def gust_loads(self):
        # the drag of the air-relative velocity U X + g - v changes by C (g - v): the gust's
        # load is C g (C is diagonal, the same in F and in the cable frame)
        out = np.zeros((3, 2))
        out[:2] = self.C
        return out


def _altitude_stiffness(body, state, system):
    """``-F' e_Z^T``: a climb ``dz`` changes the body's loads by ``F'(z) dz`` (cable frame)."""
    if not stratified(system):
        return np.zeros((2, 2))
    env = system.environment
    d_density = float(env.density_gradient_at(state.altitude))
    shear = float(env.wind_shear_at(state.z))
    d_drag = (0.5 * d_density * state.wind**2 + state.density * state.wind * shear) \
        * body.drag_area
    d_buoyancy = body.buoyancy_force(d_density, env.gravity) if body.volume is not None else 0.0
    return -np.outer([d_drag, d_buoyancy], [0.0, 1.0])


def _frame_f(angle):
    """Tangent and normal in F (x = -X, z = -Z), as 3-vectors."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([-c, 0.0, -s]), np.array([s, 0.0, -c])


class CoupledRigidJunction(CoupledJunction):
    """A rigid body in the coupled theory: ``A(sigma) (X, v+) = R v-`` on seven unknowns."""

    def __init__(self, body, state, system, T0):
        self.name = body.name
        (M6, C6, K6), (lower, upper) = rigid_parts(body, state, system)
        self.M, self.C, self.K = (a[np.ix_(_DOFS, _DOFS)] for a in (M6, C6, K6))
        t_lo, n_lo = _frame_f(state.angle_below)
        t_up, n_up = _frame_f(state.angle_above)
        xz = [0, 2]
        A = np.zeros((7, 7))
        R = np.zeros((7, 4))
        A[0:2, :3] = lower[np.ix_(xz, _DOFS)]
        R[0:2, 0], R[0:2, 2] = n_lo[xz], t_lo[xz]
        A[2:4, :3] = upper[np.ix_(xz, _DOFS)]
        A[2:4, 3], A[2:4, 5] = -n_up[xz], -t_up[xz]
        A[4:, 4] = -state.tension_above * (upper.T @ n_up)[_DOFS]
        A[4:, 6] = -T0 * (upper.T @ t_up)[_DOFS]
        R[4:, 1] = -state.tension_below * (lower.T @ n_lo)[_DOFS]
        R[4:, 3] = -T0 * (lower.T @ t_lo)[_DOFS]
        self._A, self._R = A, R
        record = _stand_in(body, state, system)
        self._gust = -dimensional_derivatives(record).velocity[np.ix_(_DOFS, [0, 2])]
        # its Cramer determinants as polynomials in sigma (the kernels, the series march and
        # the design evaluate them so); None where they do not fit (its values serve then)
        try:
            self.polynomial = transfer_polynomial(self, lambda x: self.transfer(x)[0], 4)
        except CaseError:
            self.polynomial = None

    def _matrix(self, sigma):
        """``A(sigma)``, shape (P, 7, 7)."""
        x = sigma[:, None, None]
        A = np.broadcast_to(self._A, sigma.shape + (7, 7)).astype(complex)
        A[:, 4:, :3] = (self.M * x + self.C) * x + self.K
        return A

    def response(self, sigma, loads):
        loads = np.asarray(loads, float)
        rhs = np.zeros((7, 4 + loads.shape[1]))
        rhs[:, :4] = self._R
        rhs[4:, 4:] = loads  # the Newton-Euler rows (x, z, theta) take the loads
        u = np.linalg.solve(self._matrix(sigma), rhs)
        return u[:, 3:, :4], u[:, 3:, 4:], u[:, :3, :4], u[:, :3, 4:]

    def gust_loads(self):
        # the air-relative velocity changes by -g: the velocity derivatives times -1
        return self._gust

    def transfer(self, sigma):
        x = sigma[:, None, None]
        A = self._matrix(sigma)
        dB = 2.0 * self.M * x + self.C
        P = np.zeros(sigma.shape + (4, 4), complex)
        dP = np.zeros_like(P)
        for k in range(4):  # Cramer: the column of v+_k replaced by R's column l
            for col in range(4):
                Ak = A.copy()
                Ak[:, :, 3 + k] = self._R[:, col]
                P[:, k, col] = np.linalg.det(Ak)
                for j in range(3):  # d det: the sigma-dependent columns (the body's)
                    Aj = Ak.copy()
                    Aj[:, :, j] = 0.0
                    Aj[:, 4:, j] = dB[:, :, j]
                    dP[:, k, col] += np.linalg.det(Aj)
        return P, dP


def coupled_junctions_of(line):
    """The coupled junctions of the longitudinal line, from the anchor up (cached)."""
    cached = line.__dict__.get("_coupled_junctions")
    if cached is None:
        eq = line.equilibrium
        system, T0 = eq.system, float(line.tension_top)
        cached = tuple((CoupledRigidJunction if body.is_rigid else CoupledPointJunction)(
            body, state, system, T0) for body, state in zip(system.cable.bodies, eq.bodies))
        line.__dict__["_coupled_junctions"] = cached
    return cached


def _piece_propagator(chain, sigma):
    """A piece's full exterior-product propagator (6x6) and its sigma-derivative, with the
    logarithm of the factor divided out: the chain's fast path (4x4 exponentials, minors of
    short groups) where it applies, else its reference (the compound exponent), on every
    column rather than the anchor's."""
    plan = chain._fast_plan(float(np.abs(sigma).max()) if sigma.size else 0.0)
    if plan is not None:
        return _fast_propagator(chain, sigma, plan)
    return _reference_propagator(chain, sigma)


def _fast_propagator(chain, sigma, plan):
    """:meth:`CoupledChain._top_state_fast`, keeping every column."""
    squarings, degree, group = plan
    x = sigma[:, None, None, None]
    W0, W1, W2, dW2 = chain._scaled_exponent(squarings)
    G = np.zeros(sigma.shape + (chain.segments, 8, 8), dtype=complex)
    A = W0 + x * (W1 + x * W2)
    G[..., :4, :4] = A
    G[..., 4:, 4:] = A
    G[..., :4, 4:] = W1 + x * dW2
    E = taylor_polynomial(G, degree)
    for _ in range(squarings):
        E = E @ E
    while group > 1:
        E = E[:, 1::2] @ E[:, 0::2]
        group //= 2
    C, dC = _compound_with_derivative(E[..., :4, :4], E[..., :4, 4:])
    C, dC, norm = _tree_product_bounded(C, dC, 2.0 * _GROUP_GROWTH + math.log(6.0))
    return C, dC, norm + chain.log_factor.sum()


def _reference_propagator(chain, sigma):
    """:meth:`CoupledChain._top_state_reference`, keeping every column."""
    x = sigma[:, None, None, None]
    W0, W1, W2 = (chain.compound[None, :, k] for k in range(3))
    radius = float(np.abs(sigma).max()) if sigma.size else 0.0
    steps, degree = max(chain._plans(radius))
    squarings = (steps - 1).bit_length()
    scale = 2.0 ** -squarings
    N = (W0 + x * (W1 + x * W2)) * scale
    dN = (W1 + 2.0 * x * W2) * scale
    C, dC = _taylor_matrix(N, dN, degree)
    log_scale = np.zeros(C.shape[:2])
    for _ in range(squarings):
        C, dC = C @ C, dC @ C + C @ dC
        size = np.abs(C).max(axis=(-2, -1))
        C, dC = C / size[..., None, None], dC / size[..., None, None]
        log_scale = 2.0 * log_scale + np.log(size)
    C, dC, norm = _tree_product(C, dC)
    return C, dC, norm + log_scale.sum(axis=1) + chain.log_factor.sum()


class CoupledJunctionChain:
    """Coupled pieces and junctions, with :class:`CoupledChain`'s ``top_state``."""

    def __init__(self, pieces, junctions):
        self.pieces, self.junctions = list(pieces), tuple(junctions)
        self.order = self.pieces[0].order

    @property
    def segments(self):
        return sum(p.segments for p in self.pieces)

    def top_state(self, sigma, derivative=True):
        """:meth:`CoupledChain.top_state` of the chain with junctions: up to
        :data:`_KERNEL_POINTS` points each piece's compiled series march with the junctions
        between; more points the plain chain's series march in blocks of similar ``|sigma|``
        (:meth:`_series_block`), else the pair of anchor solutions marched piece by piece;
        few points without the kernels every section and junction at once."""
        sigma = np.asarray(sigma, dtype=complex)
        flat = sigma.ravel()
        kernels = compiled_kernels()
        found = None
        if kernels is not None and flat.size <= _KERNEL_POINTS:
            found = self._compiled(kernels, flat, derivative)
        if found is None and flat.size > _PAIR_FROM:
            found = self._sorted_blocks(flat, derivative)
        if found is None:
            parts = [self._block(flat[i:i + _BLOCK]) for i in range(0, flat.size, _BLOCK)]
            found = _joined(parts, flat.size, np.arange(flat.size))
        p, dp, log_scale = found
        shape = (6,) + sigma.shape
        return (p.reshape(shape), dp.reshape(shape) if derivative else None,
                log_scale.reshape(sigma.shape))

    def _sorted_blocks(self, flat, derivative):
        """Many points in blocks of similar ``|sigma|`` (as the plain chain): the series
        march where it applies, else the pair marched piece by piece."""
        order = np.argsort(np.abs(flat))
        blocks = [flat[order[i:i + _CHUNK]] for i in range(0, flat.size, _CHUNK)]
        parts = [self._series_block(x, derivative) for x in blocks]
        if any(part is None for part in parts):
            parts = [self._pair_block(x) for x in blocks]
        return _joined(parts, flat.size, np.argsort(order))

    def _block(self, x):
        p = np.zeros((x.size, 6), complex)
        p[:, _ANCHOR] = 1.0
        dp = np.zeros_like(p)
        log_scale = np.zeros(x.size)
        for k, piece in enumerate(self.pieces):
            C, dC, log_piece = _piece_propagator(piece, x)
            p, dp = _apply(C, dC, p, dp)
            log_scale += log_piece
            if k < len(self.junctions):
                P, dP = self.junctions[k].transfer(x)
                p, dp = _apply(*_compound_with_derivative(P, dP), p, dp)
            size = np.abs(p).max(axis=1)
            size = np.where(size > 0, size, 1.0)
            p, dp = p / size[:, None], dp / size[:, None]
            log_scale += np.log(size)
        return p.T, dp.T, log_scale


    def top_state_at(self, x):
        """p and dp/dsigma at one complex point, as lists (Newton steps): the compiled series
        march of every piece where it applies, with no array work around it."""
        kernels = compiled_kernels()
        found = None if kernels is None else self._series_plans(abs(x))
        if found is None:
            p, dp, _ = self.top_state(np.array([complex(x)]))
            return p[:, 0].tolist(), dp[:, 0].tolist()
        point = kernels.coupled_junction_point(self, complex(x), found)
        if point is not None:  # point bodies: the kernel alone, its inputs prepared once
            return point
        p, dp, _ = kernels.coupled_junction_series(self, np.array([complex(x)]), True, found)
        return p[:, 0].tolist(), dp[:, 0].tolist()

    def _compiled(self, kernels, flat, derivative):
        """The compiled series march of a few points, or None where a piece has no series at
        their radius (then the numpy paths serve)."""
        found = self._series_plans(float(np.abs(flat).max()) if flat.size else 0.0)
        if found is None:
            return None
        return kernels.coupled_junction_series(self, flat, derivative, found)

    def _series_plans(self, radius):
        """Each piece's ``(chain, plan, weight)`` for points of modulus at most ``radius``
        (:meth:`CoupledChain._series_at`, bucketed as it), or None where a piece has none
        (cached on the bucket)."""
        bucket = 2.0 ** (math.ceil(4.0 * math.log2(radius)) / 4.0) if radius > 0 else 0.0
        cache = self.__dict__.setdefault("_series_plans_cache", {})
        if bucket not in cache:
            found = [piece._series_at(bucket) for piece in self.pieces]
            cache[bucket] = None if any(f is None for f in found) else found
        return cache[bucket]

    def _series_block(self, x, derivative):
        """Many points on the plain chain's series march
        (:meth:`CoupledChain._top_state_series`) over the pieces' groups, each junction's
        polynomial ``sum_k sigma^k P_k`` multiplied into the last group of the piece below it
        (its series longer by the junction's degree: no more groups than the plain chain);
        None where a junction is not a polynomial or a piece has no series here."""
        if any(getattr(j, "polynomial", None) is None for j in self.junctions):
            return None
        found = [piece._series_for(x, bucketed=False) for piece in self.pieces]
        if any(f is None for f in found):
            return None
        degree = max(plan[1] for _, plan, _ in found) + max(
            [j.polynomial.shape[0] - 1 for j in self.junctions], default=0)
        series, growths = [], []
        for k, (_, (_, used, piece_series, piece_growths), _) in enumerate(found):
            groups = np.zeros((piece_series.shape[0], degree + 1, 4, 4))
            groups[:, :used + 1] = piece_series[:, :used + 1]
            if k < len(self.junctions):  # P(sigma) M(sigma), term by term
                P = self.junctions[k].polynomial
                last = groups[-1, :used + 1].copy()
                groups[-1] = 0.0
                for a in range(P.shape[0]):
                    groups[-1, a:a + used + 1] += P[a] @ last
            series.append(groups)
            growths.append(piece_growths)
        first, plan, _ = found[0]
        p, dp, log_scale = first._top_state_series(x, derivative, plan[0], degree,
                                                   np.concatenate(series),
                                                   np.concatenate(growths))
        log_scale = log_scale + sum(float(f[0].log_factor.sum()) for f in found[1:])
        return p, dp, log_scale

    def _pair_block(self, x):
        """The two anchor solutions marched by each piece's own many-point path, carried
        through each junction as vectors (``v -> P v``), wedged at the top."""
        V = np.zeros((4, 4, x.size), dtype=complex)
        V[1, 0] = V[3, 1] = 1.0  # unit beta and unit tau at the anchor
        log_scale = np.zeros(x.size)
        for k, piece in enumerate(self.pieces):
            V, log_piece = _march_pair(piece, x, V)
            log_scale += log_piece
            if k < len(self.junctions):
                P, dP = self.junctions[k].transfer(x)
                V = _apply_pair(np.moveaxis(P, 0, -1), np.moveaxis(dP, 0, -1), V)
                log_scale += _orthonormalise(V, piece._ortho_weight(float(np.abs(x).max())))
        p, dp = _wedge(V, True)
        return p, dp, log_scale


def _march_pair(chain, sigma, V):
    """March a pair of solutions (and their derivatives), ``V[:, k]``, up a piece: the
    chain's own many-point paths (:meth:`CoupledChain._top_state_many`) from any start."""
    radius = float(np.abs(sigma).max()) if sigma.size else 0.0
    found = chain._series_for(sigma, bucketed=False)  # cached, split where needed
    if found is None:
        weight = chain._ortho_weight(radius)
        log_scale = np.full(sigma.size, float(chain.log_factor.sum()))
        return chain._taylor_march(sigma, V, weight, chain._balanced_norms(radius), log_scale,
                                   True)
    chain, (group, degree, series, growths), weight = found
    log_scale = np.full(sigma.size, float(chain.log_factor.sum()))
    P = sigma.size
    powers = np.empty((degree + 1, P), dtype=complex)
    powers[0] = 1.0
    for k in range(1, degree + 1):
        np.multiply(powers[k - 1], sigma, out=powers[k])
    slopes = np.zeros_like(powers)
    slopes[1:] = powers[:-1] * np.arange(1, degree + 1)[:, None]
    rows = series[:, :degree + 1].transpose(0, 2, 3, 1).reshape(series.shape[0], 16, -1)
    growth, block = 0.0, max(1, _SERIES_BLOCK // P)
    for first in range(0, series.shape[0], block):
        coefficients = rows[first:first + block].reshape(-1, degree + 1)
        M = _real_times_complex(coefficients, powers).reshape(-1, 4, 4, P)
        dM = _real_times_complex(coefficients, slopes).reshape(-1, 4, 4, P)
        for g in range(M.shape[0]):
            V = _apply_pair(M[g], dM[g], V)
            growth += growths[first + g]
            if growth >= _SERIES_GROWTH:
                log_scale += _orthonormalise(V, weight)
                growth = 0.0
    log_scale += _orthonormalise(V, weight)
    return V, log_scale


def _joined(parts, size, back):
    """(p, dp, log_scale) of blocks of points, put back in the points' order."""
    if not parts:
        return np.zeros((6, 0), complex), np.zeros((6, 0), complex), np.zeros(0)
    p = np.concatenate([a[0] for a in parts], axis=1)[:, back]
    dp = (None if parts[0][1] is None
          else np.concatenate([a[1] for a in parts], axis=1)[:, back])
    return p, dp, np.concatenate([a[2] for a in parts])[back]


def _apply(C, dC, p, dp):
    return (np.einsum("nij,nj->ni", C, p),
            np.einsum("nij,nj->ni", dC, p) + np.einsum("nij,nj->ni", C, dp))


def coupled_junction_chain(line, segments, order):
    """The coupled chain of a line with bodies: each piece on its own sections (cached)."""
    cache = line.__dict__.setdefault("_coupled_junction_chains", {})
    key = (int(segments), int(order))
    if key not in cache:
        check_section_count(segments)
        pieces = pieces_of(line)
        counts = section_counts([p.length for p in pieces], int(segments))
        cache[key] = CoupledJunctionChain(
            [CoupledChain.from_line(p, n, order) for p, n in zip(pieces, counts)],
            coupled_junctions_of(line))
    return cache[key]


def coupled_design_pieces(line, n):
    """Each piece of a line with bodies on n sections of its own (order 4) and each coupled
    junction's transfer as the coefficients of its powers of sigma
    (:func:`tethercs.junctions.transfer_polynomial`): the CasADi design's fixed layout (a
    design may move a body)."""
    return ([CoupledChain.from_line(p, n, 4) for p in pieces_of(line)],
            [transfer_polynomial(j, lambda x, j=j: j.transfer(x)[0], 4)
             for j in coupled_junctions_of(line)])


class CoupledJunctionFunction(CoupledCharacteristicFunction):
    """The coupled characteristic function of a cable with bodies along it."""

    @staticmethod
    def _chain(line, segments, order):
        return coupled_junction_chain(line, segments, order)

    def resized(self, segments):
        return CoupledJunctionFunction(self.model, segments, self.order,
                                       time_scale=self.time_scale)

