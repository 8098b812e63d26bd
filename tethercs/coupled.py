"""The curvature-coupled in-plane theory: a curved inextensible cable and a 3-DOF body.

The paper's first-order theory keeps only the cable's normal displacement in the plane of the
wind. On a curved cable that is not exact even at first order: inextensibility ties the tangential
displacement to the normal one, the attachment point can move along the cable, and the tension
perturbation acts through the curvature. This module keeps all of it (docs/theory/coupled.rst
has the derivation).

The cable
    With the equilibrium tangent ``t = (cos phi, sin phi)`` and normal ``n = (-sin phi, cos phi)``
    (cable frame: X downwind, Z up), curvature ``kappa = phi'``, a mode ``exp(sigma t)`` of
    normal displacement ``zeta``, tangential displacement ``u``, tangent rotation ``beta`` and
    tension perturbation ``tau`` obeys, on each piece of cable,

        zeta' = beta - kappa u                         (the rotated tangent)
        u'    = kappa zeta                             (inextensibility)
        (T beta)' = (m sigma^2 + c sigma) zeta - g_n beta - kappa tau + k_n dz     (normal)
        tau'  = (rho_c sigma^2 + c_t sigma) u + (kappa T - g_t) beta + k_t dz     (tangential)

    with the drag perturbations linearised from the Hoerner loads of the equilibrium:
    ``c = rho d K U sin(phi)``, ``c_t = rho d_t C_a0 U |cos(phi)|``,
    ``g_n = a_t U^2 cos(phi)|cos(phi)| - c U cos(phi)`` and
    ``g_t = a_n U^2 sin(phi)|sin(phi)| - c_t U sin(phi)`` (``a_n = rho d K/2``,
    ``a_t = rho d_t C_a0/2``); ``dz = zeta cos(phi) + u sin(phi)`` is the element's climb and
    ``k_n``, ``k_t`` the load changes per unit climb in a stratified fluid or a sheared wind
    (:meth:`tethercs.linear.CableLine.altitude_loads`). ``m`` includes the added mass of cross-flow, ``rho_c`` does not
    (no added mass along the cable). With the equilibrium ``T' = w sin(phi) - a_t U^2
    cos(phi)|cos(phi)|`` the normal equation becomes ``T beta' = k zeta - G beta - kappa tau``
    with exactly the paper's ``G = w sin(phi) - c U cos(phi)``: for ``kappa = 0`` the normal
    block is :class:`tethercs.linear.CableLine`'s equation.

    The state ``v = (zeta, beta, u, tau/T0)`` obeys ``v' = A(s, sigma) v``; sections carry it by
    4th-order Magnus exponentials. The anchor fixes ``zeta = u = 0``, leaving a two-dimensional
    space of solutions, which is carried as one exterior product (the six 2x2 minors of its two
    columns, the "compound matrix" method): no two columns can collapse onto the fastest-growing
    wave, and the characteristic function is linear in it. For few points (Newton steps) each
    section's 4x4 exponential is formed and short groups of sections are turned into exterior
    propagators by their minors; where sections are too long for minors the compound exponent
    itself is exponentiated (the reference). For many points two 4-vector solutions are marched
    with their derivatives and re-orthonormalised now and then (the plane they span is all the
    exterior product needs); the propagators of groups of sections come from their Taylor
    series in sigma, whose real coefficients are computed once per chain, so a block of points
    costs a real matrix product with the powers of sigma per block of groups. Where that series
    does not converge (long sections, large |sigma|) the sections are cut into equal parts,
    ``exp(N) = exp(N/2^k)^(2^k)``, whose series do; only beyond 64 parts is each section's
    exponential applied by Taylor terms on the vectors. With numba (:mod:`tethercs.chain_kernels`)
    the same series march runs compiled, for any number of points.

The body
    Three in-plane degrees of freedom ``q = (zeta_A, u_A, theta)``: attachment displacement along
    the top normal ``n0`` and tangent ``t0`` (in F: ``n0 = (sin phi_t, 0, -cos phi_t)``,
    ``t0 = (-cos phi_t, 0, -sin phi_t)``), pitch about A. ``B3(sigma) = J3^T (M6 sigma^2 + C6
    sigma + K6) J3`` from the 6-DOF matrices of the linear model, and the cable's force on the
    body ``-(tau t0 + T0 beta n0)`` closes ``B3 q + (T0 beta(L), tau(L), 0) = 0``.

The characteristic function
    With the anchor unknowns ``(beta(0), tau(0))`` and ``theta``, the 3x3 determinant of the top
    conditions is entire in sigma. Written on the exterior product ``p = v1 ^ v2`` of the two
    anchor solutions it is ``chi = sum c_ij(sigma) p_ij(L)`` with ``c_ij`` 3x3 determinants of
    the body's columns. For a straight cable it equals ``T0`` times the paper's function
    (:mod:`tethercs.exact`), section by section.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cable import check_section_count, compiled_kernels, section_edges
from .chain_numerics import (_SERIES_GROWTH, balanced_norm, magnus_exponent,
                             sample_points, squarings_to, taylor_degree, taylor_polynomial)
from .errors import CaseError, WorkLimitError
from .junctions import refuse_bodies
from .exact import CharacteristicFunction

__all__ = [
    "CoupledCharacteristicFunction",
    "CoupledChain",
    "coupled_characteristic",
    "coupled_body_matrices",
    "coupled_basis",
    "PAIRS",
]

PAIRS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))
"""Index pairs (i, j) of the exterior-product coordinates ``p_ij = v1_i v2_j - v1_j v2_i`` of
the state ``(zeta, beta, u, tau/T0)``."""
_ANCHOR = PAIRS.index((1, 3))  # the anchor solutions are the unit beta and unit tau states
_PAIR_I = np.array([i for i, _ in PAIRS])
_PAIR_J = np.array([j for _, j in PAIRS])
_THETA = 1.0  # largest decay rate of a Taylor step of the exponential (larger are subdivided)
_WIDE = 16  # up to this many points, every section's propagator is built at once
_KERNEL_POINTS = 64  # up to this many, the compiled series march on the cached plan of a
# radius rounded up to a quarter power of 2; more: a plan per block (a sixteenth power)
_CHUNK = 256  # points of similar |sigma| marched together, on a plan for the largest (1024
# cost 5 % more at 10^4 points, 2048 10-15 %: bench_coupled.py)
_FAST_LIMIT = 4.0  # largest balanced exponent norm the fast path accepts
_GROUP_GROWTH = 2.0  # largest summed exponent norm of sections multiplied as 4x4 matrices
_SERIES_DEGREES = (24, 48)  # sigma-Taylor degrees of the section propagators tried in turn
_SERIES_TAIL = 1e-17  # truncation of a group's sigma-series, relative to its majorant
_SERIES_APPLY = 20  # cost of applying a group's propagator, in terms of its series
_SERIES_BLOCK = 1 << 16  # groups x points whose propagators are summed at once
_MAX_SPLIT = 6  # halvings of the sections the many-point series may use (64 parts)
_SERIES_PAST = 16  # orders in t of a section's series kept past half the power of sigma


# --------------------------------------------------------------------------------------------
# Cable coefficients
# --------------------------------------------------------------------------------------------



def _system_matrices(line, s):
    """``A = X + sigma Y + sigma^2 Z`` of ``v = (zeta, beta, u, tau/T0)`` at arc lengths ``s``.

    Returns three arrays of shape ``s.shape + (4, 4)``.
    """
    T, G, m, c = (np.asarray(a, float) for a in line.coefficients(s))
    kappa, rho_c, c_t, g_t = line.tangential_coefficients(s)
    k_n, k_t = line.altitude_loads(s)
    angle = np.asarray(line._local_state(s)[1], float)
    climb_zeta, climb_u = np.cos(angle), np.sin(angle)  # height change per unit zeta, u
    T0 = float(line.tension_top)
    X = np.zeros(s.shape + (4, 4))
    Y = np.zeros_like(X)
    Z = np.zeros_like(X)
    X[..., 0, 1] = 1.0
    X[..., 0, 2] = -kappa
    X[..., 1, 1] = -G / T
    X[..., 1, 3] = -kappa * T0 / T
    X[..., 2, 0] = kappa
    X[..., 3, 1] = (kappa * T - g_t) / T0
    # the loads of the element's new height: -k_n dz normal, -k_t dz tangential
    X[..., 1, 0] = k_n * climb_zeta / T
    X[..., 1, 2] = k_n * climb_u / T
    X[..., 3, 0] = k_t * climb_zeta / T0
    X[..., 3, 2] = k_t * climb_u / T0
    Y[..., 1, 0] = c / T
    Y[..., 3, 2] = c_t / T0
    Z[..., 1, 0] = m / T
    Z[..., 3, 2] = rho_c / T0
    return X, Y, Z


def additive_compound(W):
    """The second additive compound of 4x4 matrices: how ``W`` acts on ``v1 ^ v2``.

    ``(W v1) ^ v2 + v1 ^ (W v2)``, in the coordinates :data:`PAIRS`; shape ``(..., 6, 6)``.
    """
    W = np.asarray(W)
    out = np.zeros(W.shape[:-2] + (6, 6), dtype=W.dtype)
    for a, (i, j) in enumerate(PAIRS):
        for b, (k, l) in enumerate(PAIRS):
            term = 0.0
            if j == l:
                term = term + W[..., i, k]
            if i == l:
                term = term - W[..., j, k]
            if i == k:
                term = term + W[..., j, l]
            if j == k:
                term = term - W[..., i, l]
            out[..., a, b] = term
    return out


def multiplicative_compound(E):
    """The 2x2 minors of 4x4 matrices: how ``E`` maps ``v1 ^ v2`` to ``E v1 ^ E v2``."""
    i, j = _PAIR_I[:, None], _PAIR_J[:, None]
    k, l = _PAIR_I[None, :], _PAIR_J[None, :]
    return E[..., i, k] * E[..., j, l] - E[..., i, l] * E[..., j, k]


# --------------------------------------------------------------------------------------------
# The chain of sections
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class CoupledChain:
    """Magnus exponents of the cable sections, as polynomials in sigma.

    Section ``i`` carries the state by ``exp(Omega_i)``, ``Omega_i = trace_i/4 I + N0_i +
    sigma N1_i + sigma^2 N2_i`` (the commutator terms of higher degree vanish: the sigma
    entries of A never multiply each other). Attributes are arrays over the sections, from the
    anchor up.

    Attributes
    ----------
    exponent : ndarray, shape (n, 3, 4, 4)
        ``(N0, N1, N2)`` of the traceless part, per section.
    compound : ndarray, shape (n, 3, 6, 6)
        Their additive compounds (acting on the exterior product).
    log_factor : ndarray, shape (n,)
        ``trace_i/2``: the logarithm of the positive factor ``exp(Omega)`` multiplies exterior
        products by beyond ``exp(N)``.
    norms : ndarray, shape (n, 3)
        Infinity norms of the compound coefficients.
    norms2 : ndarray, shape (n, 5)
        Infinity norms of the coefficients of the compound exponent's square, a polynomial of
        degree 4 in sigma: ``sqrt(||N^2||)`` measures how fast the Taylor terms fall (the
        plain norm overstates it: the ``ds`` entry of the displacement is not small).
    order : int
    magnitude : ndarray, shape (n, 3, 4, 4)
        Entry-wise magnitudes of ``(N0, N1, N2)``: bounds of the exponent for ``|sigma| <= r``.
    """

    exponent: np.ndarray
    compound: np.ndarray
    log_factor: np.ndarray
    norms: np.ndarray
    norms2: np.ndarray
    order: int
    magnitude: np.ndarray = None

    @classmethod
    def from_line(cls, line, segments, order=4):
        """Sample a longitudinal cable line on ``segments`` sections (equal, but for the
        knots of :func:`tethercs.cable.section_edges`).

        Parameters
        ----------
        line : tethercs.linear.CableLine
        segments : int
        order : {2, 4}
            Magnus order: 2 samples the midpoints, 4 the two Gauss points and adds the
            commutator.
        """
        check_section_count(segments)
        # on the knots of the atmosphere's profiles
        h, s = sample_points(section_edges(line, segments), order, pair=False)
        omega = magnus_exponent(h, *_system_matrices(line, s), order)
        trace = np.trace(omega[:, 0], axis1=-2, axis2=-1)
        exponent = omega.copy()
        exponent[:, 0] -= 0.25 * trace[:, None, None] * np.eye(4)
        compound = additive_compound(exponent)
        norms = np.abs(compound).sum(axis=-1).max(axis=-1)
        W0, W1, W2 = (compound[:, k] for k in range(3))
        square = np.stack([W0 @ W0, W0 @ W1 + W1 @ W0, W0 @ W2 + W2 @ W0 + W1 @ W1,
                           W1 @ W2 + W2 @ W1, W2 @ W2], axis=1)
        norms2 = np.abs(square).sum(axis=-1).max(axis=-1)
        return cls(exponent, compound, 0.5 * trace, norms, norms2, int(order), np.abs(exponent))

    @property
    def segments(self):
        return self.log_factor.size

    def _plans(self, radius):
        """(substeps, Taylor degree) per section for |sigma| <= radius; see :func:`_plan`."""
        rho1 = self.norms @ radius ** np.arange(3)
        rho2 = np.sqrt(self.norms2 @ radius ** np.arange(5))
        return [_plan(a, b) for a, b in zip(rho1.tolist(), rho2.tolist())]

    def _balanced_norms(self, radius):
        """Per section, the infinity norm of the 4x4 exponent for |sigma| <= radius after the
        diagonal similarity that balances its displacement-slope pair (zeta and u scaled by
        ``d``): the raw norm is dominated by the ``ds`` entry, which is not small, while the
        exponential's Taylor terms fall like the balanced norm."""
        return balanced_norm(np.einsum("nkij,k->nij", self.magnitude, radius ** np.arange(3)))

    def top_state(self, sigma, derivative=True):
        """The exterior product of the two anchor solutions at the top, and its derivative.

        Parameters
        ----------
        sigma : complex array_like
        derivative : bool

        Returns
        -------
        p, dp : complex ndarray, shape ``(6,) + sigma.shape``
            ``p_ij`` in the order of :data:`PAIRS` (``dp``: d/dsigma, None without
            ``derivative``), both divided by ``exp(log_scale)``.
        log_scale : float ndarray, shape of sigma
        """
        sigma = np.asarray(sigma, dtype=complex)
        flat = sigma.ravel()
        kernels = compiled_kernels()
        if (flat.size <= _KERNEL_POINTS and kernels is not None
                and self._series_for(flat) is not None):
            chain, plan, weight = self._series_for(flat)
            p, dp, log_scale = kernels.coupled_series(chain, flat, derivative, plan, weight,
                                                      _SERIES_GROWTH)
        elif flat.size <= _WIDE:
            p, dp, log_scale = self._top_state_wide(flat)
        else:
            # blocks of similar |sigma|: the slow points need fewer Taylor terms
            order = np.argsort(np.abs(flat))
            p = np.empty((6, flat.size), complex)
            dp = np.empty_like(p) if derivative else None
            log_scale = np.empty(flat.size)
            for i in range(0, flat.size, _CHUNK):
                index = order[i:i + _CHUNK]
                q, dq, log_scale[index] = self._top_state_many(flat[index], derivative)
                p[:, index] = q
                if derivative:
                    dp[:, index] = dq
        if not derivative:
            dp = None
        shape = (6,) + sigma.shape
        return (p.reshape(shape), None if dp is None else dp.reshape(shape),
                log_scale.reshape(sigma.shape))

    # ---------------------------------------------------------------- few points: all at once

    def _top_state_wide(self, sigma):
        """Few points: the fast path where it applies, else the reference."""
        plan = self._fast_plan(float(np.abs(sigma).max()) if sigma.size else 0.0)
        if plan is not None:
            return self._top_state_fast(sigma, plan)
        return self._top_state_reference(sigma)

    # ---------------------------------------------------------------- fast: 4x4 exponentials

    def _fast_plan(self, radius):
        """(squarings, Taylor degree, sections per group) for |sigma| <= radius, or None.

        The bound is the infinity norm of the exponent after the diagonal similarity that
        balances its displacement-slope pair (scaling zeta and u by ``d``): the raw norm is
        dominated by the ``ds`` entry, which is not small, while the exponential's Taylor terms
        fall like the balanced norm. ``None`` where a section's exponent is too large for the
        minors of its exponential to be formed without cancellation (the reference path then
        exponentiates the compound itself).
        """
        # plans are cached on radii rounded up to quarter powers of 2: a plan for a larger
        # radius is as exact, and a point's arithmetic still depends on the points alone
        bucket = 2.0 ** (math.ceil(4.0 * math.log2(radius)) / 4.0) if radius > 0 else 0.0
        cache = self.__dict__.setdefault("_fast_plans", {})
        if bucket not in cache:
            rho = float(self._balanced_norms(bucket).max())
            cache[bucket] = _fast_degrees(rho, self.segments) if rho <= _FAST_LIMIT else None
        return cache[bucket]

    def _top_state_fast(self, sigma, plan=None):
        """Each section's 4x4 exponential, the minors of small groups of them, a tree product.

        ``exp`` of the block matrix ``[[Omega, dOmega], [0, Omega]]`` is ``[[E, dE], [0, E]]``
        (the derivative along dOmega): a Paterson-Stockmeyer Taylor polynomial with scaling
        and squaring gives both. Groups of consecutive sections whose exponents sum to at most
        :data:`_GROUP_GROWTH` in the balanced norm are multiplied as 4x4 matrices, and only then
        turned into exterior-product propagators (2x2 minors): within such a group no wave
        outgrows another by more than ``exp(2 * _GROUP_GROWTH)``, so the minors lose at most a
        few bits. The product over the groups is then carried on exterior products.
        """
        if plan is None:
            plan = self._fast_plan(float(np.abs(sigma).max()))
        squarings, degree, group = plan
        x = sigma[:, None, None, None]
        W0, W1, W2, dW2 = self._scaled_exponent(squarings)
        G = np.zeros(sigma.shape + (self.segments, 8, 8), dtype=complex)
        A = W0 + x * (W1 + x * W2)
        G[..., :4, :4] = A
        G[..., 4:, 4:] = A
        G[..., :4, 4:] = W1 + x * dW2
        E = taylor_polynomial(G, degree)
        for _ in range(squarings):
            E = E @ E
        while group > 1:  # a tree level on the 4x4 propagators (no cancellation yet)
            E = E[:, 1::2] @ E[:, 0::2]
            group //= 2
        C, dC = _compound_with_derivative(E[..., :4, :4], E[..., :4, 4:])
        C, dC, norm = _tree_product_bounded(C, dC, 2.0 * _GROUP_GROWTH + math.log(6.0))
        return C[:, :, _ANCHOR].T, dC[:, :, _ANCHOR].T, norm + self.log_factor.sum()

    def _scaled_exponent(self, squarings):
        """``(N0, N1, N2, 2 N2) / 2^squarings``, each of shape (1, n, 4, 4) (cached)."""
        cache = self.__dict__.setdefault("_scaled", {})
        if squarings not in cache:
            W = self.exponent[None] * 2.0 ** -squarings
            cache[squarings] = (W[:, :, 0].copy(), W[:, :, 1].copy(), W[:, :, 2].copy(),
                                2.0 * W[:, :, 2])
        return cache[squarings]

    # ---------------------------------------------------------------- reference: compound

    def _top_state_reference(self, sigma):
        """Every section's propagator at once, multiplied by a tree reduction.

        Each section's propagator of exterior products, exp(N^[2]), comes from the Taylor series
        of the compound exponent with scaling and squaring (renormalised at each squaring), not
        from the minors of exp(N): those cancel where one wave grows much faster than another.
        """
        x = sigma[:, None, None, None]
        W0, W1, W2 = (self.compound[None, :, k] for k in range(3))
        radius = float(np.abs(sigma).max()) if sigma.size else 0.0
        steps, degree = max(self._plans(radius))
        squarings = (steps - 1).bit_length()  # steps rounded up to a power of 2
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
        p, dp = C[:, :, _ANCHOR].T, dC[:, :, _ANCHOR].T
        return p, dp, norm + log_scale.sum(axis=1) + self.log_factor.sum()

    # ---------------------------------------------------------------- many points: series

    def _top_state_many(self, sigma, derivative):
        """Many points of similar modulus: the sigma-series of groups of sections where they
        converge within their precomputed degree.

        Where the sections are too long for the series at this modulus, each is cut into
        ``2^k`` equal parts, ``exp(N) = exp(N / 2^k)^(2^k)`` (:meth:`split`): the same
        propagators, so the same function, with series that converge; the Taylor march is
        left for moduli beyond :data:`_MAX_SPLIT` halvings.
        """
        found = self._series_for(sigma, bucketed=False)
        if found is None:
            return self._top_state_long(sigma, derivative)
        chain, plan, weight = found
        kernels = compiled_kernels()
        if kernels is not None:
            return kernels.coupled_series(chain, sigma, derivative, plan, weight, _SERIES_GROWTH)
        return chain._top_state_series(sigma, derivative, *plan)

    def top_state_at(self, x):
        """p and dp/dsigma at one complex point, as lists (Newton steps): the compiled series
        march where it applies, with no array work around it."""
        kernels = compiled_kernels()
        found = None if kernels is None else self._series_at(abs(x))
        if found is None:
            p, dp, _ = self.top_state(np.array([x]))
        else:
            chain, plan, weight = found
            p, dp, _ = kernels.coupled_series(chain, np.array([x]), True, plan, weight,
                                              _SERIES_GROWTH)
        return p[:, 0].tolist(), dp[:, 0].tolist()

    def _series_for(self, sigma, bucketed=True):
        """(chain, series plan, weights of the re-orthonormalisation) for the points
        ``sigma``: this chain's or the least split one whose series converge
        (:meth:`_series_plan`), or None. Cached on radii rounded up (a plan for a larger
        radius is as exact): with ``bucketed`` (few points: the plan costs more than their
        march) to quarter powers of 2, else to sixteenth powers (many points: a search's
        calls share their plans, which cost 1-4 ms each to find, at most 4 % more groups)."""
        return self._series_at(float(np.abs(sigma).max()) if sigma.size else 0.0, bucketed)

    def _series_at(self, radius, bucketed=True):
        """:meth:`_series_for` points of modulus at most ``radius``."""
        bucket = radius
        if radius > 0:
            steps = 4.0 if bucketed else 16.0
            bucket = 2.0 ** (math.ceil(steps * math.log2(radius)) / steps)
        cache = self.__dict__.setdefault("_series_plans", {})
        if bucket not in cache:
            cache[bucket] = None
            for halvings in range(_MAX_SPLIT + 1):
                chain = self.split(halvings)
                plan = chain._series_plan(bucket)
                if plan is not None:
                    cache[bucket] = chain, plan, chain._ortho_weight(bucket)
                    break
        return cache[bucket]

    def split(self, halvings):
        """This chain with every section cut into ``2^halvings`` equal parts (cached): each
        part's exponent is the section's divided by ``2^halvings``, so the product of the parts
        is the section's propagator exactly (up to rounding)."""
        if halvings == 0:
            return self
        cache = self.__dict__.setdefault("_splits", {})
        if halvings not in cache:
            k = 2 ** halvings
            w = 1.0 / k

            def parts(a, scale):
                return np.repeat(a * scale, k, axis=0)

            cache[halvings] = CoupledChain(
                parts(self.exponent, w), parts(self.compound, w), parts(self.log_factor, w),
                parts(self.norms, w), parts(self.norms2, w * w), self.order,
                parts(self.magnitude, w))
        return cache[halvings]

    def _section_series(self, degree):
        """Taylor coefficients in sigma of every section's ``exp(N(sigma))`` (cached).

        ``exp(t N)`` with ``N = N0 + sigma N1 + sigma^2 N2`` is the double series
        ``sum c_jk t^j sigma^k``, ``c_(j+1)k = (N0 c_jk + N1 c_j(k-1) + N2 c_j(k-2))/(j+1)``,
        summed at ``t = 1``. The sections are short (their balanced exponent norm is well
        below 1), so ``j`` need not run much beyond ``k/2``: 16 terms past it are kept.
        A lower degree than the highest of :data:`_SERIES_DEGREES` is the highest one's
        first coefficients (most plans need both).

        Returns
        -------
        ndarray, shape (n, degree + 1, 4, 4), real
        """
        if degree < _SERIES_DEGREES[-1]:
            return self._section_series(_SERIES_DEGREES[-1])[:, :degree + 1]
        cache = self.__dict__.setdefault("_series", {})
        kernels = compiled_kernels()
        if degree not in cache and kernels is not None:
            cache[degree] = kernels.section_series(self.exponent, degree, _SERIES_PAST)
        if degree not in cache:
            N0, N1, N2 = (self.exponent[:, k] for k in range(3))
            # layout (section, row, power * 4 + column): one 4 x 4(degree+1) product per section
            width = 4 * (degree + 1)
            term = np.zeros((self.segments, 4, width))
            term[:, :, :4] = np.eye(4)
            total = term.copy()
            for j in range(degree // 2 + _SERIES_PAST):
                top = 4 * (min(degree, 2 * j + 2) + 1)  # c_jk vanishes for k > 2j
                new = N0 @ term[:, :, :top]
                new[:, :, 4:] += N1 @ term[:, :, :top - 4]
                new[:, :, 8:] += N2 @ term[:, :, :top - 8]
                new /= j + 1
                term[:, :, :top] = new
                total[:, :, :top] += new
            cache[degree] = total.reshape(self.segments, 4, degree + 1, 4).transpose(0, 2, 1, 3)
        return cache[degree]

    def _group_series(self, group, degree):
        """The sigma-series of the products of ``group`` consecutive sections (cached):
        truncated products of the section series. A group of ``2h`` sections is the product
        of two of ``h`` (a tree), one of ``3h`` the product of one of ``2h`` and one of ``h``
        (``h`` a power of 2, see :func:`_next_group`); the last group may be short.

        Returns
        -------
        series : ndarray, shape (ceil(n / group), degree + 1, 4, 4), real
        """
        cache = self.__dict__.setdefault("_group_series_cache", {})
        key = (group, degree)
        if key not in cache:
            if group == 1:
                cache[key] = self._section_series(degree)
            else:
                later, earlier = self._group_factors(group, degree)
                kernels = compiled_kernels()
                product = _series_product if kernels is None else kernels.series_product
                cache[key] = product(later, earlier, degree)
        return cache[key]

    def _group_factors(self, group, degree):
        """The series ``(later, earlier)`` whose products are the groups of ``group``
        sections: pairs of groups of ``group / 2``, or for ``group = 3h`` a group of ``2h``
        and one of ``h`` (in that order along the cable for even groups, the other for odd),
        padded with identity sections past the top."""
        count = -(-self.segments // group)
        if group & (group - 1) == 0:  # a power of 2
            half = _padded(self._group_series(group // 2, degree), 2 * count)
            return half[1::2], half[0::2]
        h = group // 3
        one = _padded(self._group_series(h, degree), 3 * count + 1)
        two = _padded(self._group_series(2 * h, degree), (3 * count + 1) // 2 + 1)
        i = np.arange(count)
        even = i % 2 == 0  # group i spans the h-blocks 3i, 3i + 1, 3i + 2
        later = np.where(even[:, None, None, None], one[3 * i + 2], two[(3 * i + 1) // 2])
        earlier = np.where(even[:, None, None, None], two[3 * i // 2], one[3 * i])
        return later, earlier

    def _series_plan(self, radius):
        """(group, degree, series, log growth per group) for |sigma| <= radius, or None.

        Groups are 1, 2, 3, 4, 6, 8, 12, ... sections (the last one may be short; powers of 2
        alone would waste up to a half of a group's reach). A group is admissible where its
        series, summed with absolute values at ``radius`` (its majorant), stays below
        ``exp(_SERIES_GROWTH)`` in the balanced norm, which bounds both the rounding of the
        sum (it loses at most that factor against the largest propagator entry) and how far
        two waves can drift apart within a group, and where the terms beyond the stored degree
        are below :data:`_SERIES_TAIL` of the majorant. The degree used is where the remaining
        terms fall below that; the higher stored degree is tried only where the lower one
        stopped the groups from growing. Of the admissible plans the cheapest is taken (cost
        ``groups * (degree + _SERIES_APPLY)``); None if there is none.
        """
        plans = []
        kernels = compiled_kernels()
        bounds = _majorant_bounds if kernels is None else kernels.majorant_bounds
        for degree in _SERIES_DEGREES:
            powers = radius ** np.arange(degree + 1.0)
            group, short = 1, False
            while True:
                series, magnitude, peaks = self._series_bounds(group, degree)
                balanced, tail = bounds(magnitude, peaks, powers)
                if balanced.max() > math.exp(_SERIES_GROWTH):
                    break
                if tail[-1] > _SERIES_TAIL:
                    short = True
                    break
                kept = np.nonzero(tail > _SERIES_TAIL)[0]
                used = max(int(kept.max()) if kept.size else 0, 1)
                cost = series.shape[0] * (used + _SERIES_APPLY)
                plans.append((cost, group, used, series, np.log(balanced)))
                if group >= self.segments:
                    break
                group = _next_group(group)
            if not short:
                break
        if not plans:
            return None
        return min(plans, key=lambda plan: plan[0])[1:]

    def _series_bounds(self, group, degree):
        """A group series with its entry magnitudes, shape (groups * 16, degree + 1), and the
        largest magnitude of each power per group, shape (groups, degree + 1) (cached)."""
        cache = self.__dict__.setdefault("_series_bound_cache", {})
        key = (group, degree)
        if key not in cache:
            series = self._group_series(group, degree)
            magnitude = np.abs(series).transpose(0, 2, 3, 1).reshape(-1, degree + 1)
            cache[key] = series, magnitude, np.abs(series).max(axis=(2, 3))
        return cache[key]

    def _top_state_series(self, sigma, derivative, group, degree, series, growths):
        """March the two anchor solutions over groups of sections, each group's propagator
        ``M(sigma)`` (and ``M'(sigma)``) summed from its sigma-series.

        The coefficients are real and shared by all points, so the sums for a block of groups
        are one real matrix product ``(16 groups, degree + 1) @ (degree + 1, points)`` with the
        powers of sigma (and their derivatives ``k sigma^(k-1)``); the re-orthonormalisation
        is the march's (:meth:`_top_state_long`).
        """
        P = sigma.size
        radius = float(np.abs(sigma).max()) if P else 0.0
        weight = self._ortho_weight(radius)
        V, log_scale = self._anchor_pair(P, derivative)
        powers = np.empty((degree + 1, P), dtype=complex)
        powers[0] = 1.0
        for k in range(1, degree + 1):
            np.multiply(powers[k - 1], sigma, out=powers[k])
        slopes = None
        if derivative:
            slopes = np.zeros_like(powers)
            slopes[1:] = powers[:-1] * np.arange(1, degree + 1)[:, None]
        rows = series[:, :degree + 1].transpose(0, 2, 3, 1).reshape(series.shape[0], 16, -1)
        growth = 0.0
        block = max(1, _SERIES_BLOCK // P)
        for first in range(0, series.shape[0], block):
            coefficients = rows[first:first + block].reshape(-1, degree + 1)
            M = _real_times_complex(coefficients, powers).reshape(-1, 4, 4, P)
            dM = _real_times_complex(coefficients, slopes).reshape(-1, 4, 4, P) if derivative \
                else [None] * M.shape[0]
            for g in range(M.shape[0]):
                V = _apply(M[g], dM[g], V)
                growth += growths[first + g]
                if growth >= _SERIES_GROWTH:
                    log_scale += _orthonormalise(V, weight)
                    growth = 0.0
        log_scale += _orthonormalise(V, weight)
        p, dp = _wedge(V, derivative)
        return p, dp, log_scale

    # ---------------------------------------------------------------- many points: march

    def _top_state_long(self, sigma, derivative):
        """Many points: march two 4-vector solutions (and their sigma-derivatives) section by
        section, re-orthonormalising the pair now and then.

        Each section applies ``exp(N)`` by its Taylor series on the vectors, with substeps and
        degree from the balanced norm of the exponent (as the few-point path): the entries of
        ``N`` are formed once per section and point (15 of its 16 are non-zero), and the four
        vectors ``v1, v2, dv1, dv2`` are multiplied together. The plane the pair spans is all
        the exterior product ``p = v1 ^ v2`` needs: Gram-Schmidt with a real positive diagonal
        (``v = v' R``) divides ``p`` and ``dp`` by the same positive ``det R``, so chi'/chi is
        unchanged and the value keeps its positive real scale. It runs whenever the waves could
        have drifted apart by ``exp(2 * _ORTHO_GROWTH)`` since the last time.
        """
        P = sigma.size
        radius = float(np.abs(sigma).max()) if P else 0.0
        rho = self._balanced_norms(radius)
        weight = self._ortho_weight(radius)
        V, log_scale = self._anchor_pair(P, derivative)
        V, log_scale = self._taylor_march(sigma, V, weight, rho, log_scale, derivative)
        p, dp = _wedge(V, derivative)
        return p, dp, log_scale

    def _taylor_march(self, sigma, V, weight, rho, log_scale, derivative):
        """The pair ``V`` marched by Taylor steps through every section from the anchor,
        orthonormalised as it grows (``rho``: the sections' balanced norms): ``(V, log_scale)``
        at the top."""
        x2 = sigma * sigma
        entries = self._entry_lists()
        growth = 0.0
        for i in range(self.segments):
            steps, degree = _march_plan(float(rho[i]))
            N, dN = _section_entries(entries[i], sigma, x2, 1.0 / steps, derivative)
            for _ in range(steps):
                V = _taylor_pair(N, dN, V, degree)
                growth += rho[i] / steps
                if growth >= _ORTHO_GROWTH:
                    log_scale += _orthonormalise(V, weight)
                    growth = 0.0
        log_scale += _orthonormalise(V, weight)
        return V, log_scale

    def _anchor_pair(self, points, derivative):
        """The two anchor solutions (unit beta, unit tau) at ``points`` points, with zero
        derivatives when asked for: ``V[i, k]`` is component i of vector k; and the log scale
        they start with (the exponents' trace factors)."""
        V = np.zeros((4, 4 if derivative else 2, points), dtype=complex)
        V[1, 0] = 1.0
        V[3, 1] = 1.0
        return V, np.full(points, float(self.log_factor.sum()))

    def _ortho_weight(self, radius):
        """Weights of (zeta, beta, u, tau) in the inner product of the re-orthonormalisation:
        the displacements scaled by the balancing ``d`` of the sections (their median), so
        that the pair stays well conditioned as the waves see it."""
        bound = np.einsum("nkij,k->nij", self.magnitude, radius ** np.arange(3))
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.sqrt(bound[:, 0, 1] / bound[:, 1, 0])
        d = d[np.isfinite(d) & (d > 0)]
        d = float(np.median(d)) if d.size else 1.0
        return np.array([1.0 / d**2, 1.0, 1.0 / d**2, 1.0])

    def _entry_lists(self):
        """Per section, the non-zero entries of ``(N0, N1, N2)`` as plain numbers:
        ``[(i, j, n0, n1, n2), ...]`` (cached)."""
        lists = self.__dict__.get("_entries")
        if lists is None:
            nonzero = np.abs(self.exponent).max(axis=(0, 1)) > 0
            index = [(i, j) for i in range(4) for j in range(4) if nonzero[i, j]]
            lists = [[(i, j, *(float(self.exponent[n, k, i, j]) for k in range(3)))
                      for i, j in index] for n in range(self.segments)]
            object.__setattr__(self, "_entries", lists)
        return lists


def _majorant_bounds(magnitude, peaks, powers):
    """Per group, the balanced norm of its series' majorant at ``|sigma| = r`` (``powers``:
    ``r^k``), and per power, the largest term relative to its group's largest majorant entry
    (see :meth:`CoupledChain._series_plan`)."""
    majorant = (magnitude @ powers).reshape(-1, 4, 4)
    tail = (peaks * powers / majorant.max(axis=(1, 2))[:, None]).max(axis=0)
    return balanced_norm(majorant), tail


def _next_group(group):
    """The group size after ``group`` in 1, 2, 3, 4, 6, 8, 12, ...: powers of 2 and three
    times them."""
    if group < 2:
        return 2
    return group * 3 // 2 if group & (group - 1) == 0 else group * 4 // 3


def _padded(series, length):
    """Group series extended to ``length`` groups by identity sections."""
    if series.shape[0] >= length:
        return series
    out = np.zeros((length,) + series.shape[1:])
    out[:series.shape[0]] = series
    out[series.shape[0]:, 0] = np.eye(4)
    return out


def _series_product(later, earlier, degree):
    """Truncated product ``later(sigma) @ earlier(sigma)`` of matrix series (axis 1: powers)."""
    out = np.zeros_like(later)
    for a in range(degree + 1):
        out[:, a:] += later[:, a:a + 1] @ earlier[:, :degree + 1 - a]
    return out


def _real_times_complex(R, Z):
    """``R @ Z`` for a real matrix and a complex one, as one real matrix product."""
    out = R @ Z.view(float).reshape(Z.shape[0], -1)
    return out.view(complex).reshape(R.shape[0], Z.shape[1])


def _apply(M, dM, V):
    """``M V`` for the vectors ``V[:, k]`` (entries over points on the last axis); with the
    derivative ``dM`` the last two vectors (the derivatives of the first two) gain ``dM V``."""
    out = M[:, 0, None] * V[0]
    for j in range(1, 4):
        out += M[:, j, None] * V[j]
    if dM is not None:
        for j in range(4):
            out[:, 2:] += dM[:, j, None] * V[j, :2]
    return out


_ORTHO_GROWTH = 1.0  # largest summed balanced exponent norm between re-orthonormalisations


def _march_plan(rho):
    """Substeps and Taylor degree of ``exp(N)`` on vectors, for balanced norm ``rho``: the
    fewest Taylor terms in all, each substep's remainder ``r^(m+1)/(m+1)! e^r`` below 1e-17
    and ``r <= 1`` (the terms of larger steps cancel: ``e^r`` against ``e^-r``)."""
    best = None
    least = max(1, math.ceil(rho))
    for steps in range(least, least + 3):
        degree = taylor_degree(rho / steps, 40)
        if best is None or steps * degree < best[0] * best[1]:
            best = (steps, degree)
    return best


def _section_entries(entries, x, x2, scale, derivative):
    """The non-zero entries of a section's ``N(sigma) * scale`` and of ``dN/dsigma * scale``
    (dict ``(i, j) -> array or number``; dN only where sigma appears)."""
    N, dN = {}, {}
    for i, j, n0, n1, n2 in entries:
        if n1 == 0.0 and n2 == 0.0:
            N[i, j] = n0 * scale
            continue
        N[i, j] = (n0 * scale) + (n1 * scale) * x + (n2 * scale) * x2
        if derivative:
            dN[i, j] = (n1 * scale) + (2.0 * n2 * scale) * x
    return N, dN


def _taylor_pair(N, dN, V, degree):
    """``exp(N)`` applied to the vectors ``V[:, k]`` by Taylor terms; with four vectors the
    last two are the derivatives of the first two and pick up ``dexp(N)[dN]``.

    In place into preallocated buffers (temporaries of this size would be fresh pages each
    time); constant entries multiply the real view (half the work of a complex product).
    """
    rows = [[(j, a) for (i, j), a in N.items() if i == r] for r in range(4)]
    drows = [[(j, a) for (i, j), a in dN.items() if i == r] for r in range(4)]
    with_derivative = V.shape[1] == 4
    out = V.copy()
    y, z = V.copy(), np.empty_like(V)
    tmp = np.empty_like(V[0])
    tmp_real, dtmp = tmp.view(float), tmp[:2]
    for k in range(1, degree + 1):
        for r in range(4):
            for n, (j, a) in enumerate(rows[r]):
                target = z[r] if n == 0 else tmp
                if isinstance(a, float):
                    np.multiply(y[j].view(float), a, out=target.view(float))
                else:
                    np.multiply(y[j], a, out=target)
                if n:
                    z[r] += tmp
            if with_derivative:
                for j, a in drows[r]:
                    if isinstance(a, float):
                        np.multiply(y[j, :2].view(float), a, out=tmp_real[:2])
                    else:
                        np.multiply(y[j, :2], a, out=dtmp)
                    z[r, 2:] += dtmp
        z.view(float)[...] *= 1.0 / k
        out += z
        y, z = z, y
    return out


def _orthonormalise(V, weight):
    """Gram-Schmidt on the first two vectors in the weighted inner product, in place; the
    derivatives (vectors 2, 3) follow by the same constant change of basis. Returns the
    logarithm of the positive determinant divided out of ``v1 ^ v2``."""
    w = weight[:, None]
    v1, v2 = V[:, 0], V[:, 1]
    r11 = np.sqrt((w * (v1.real**2 + v1.imag**2)).sum(axis=0))
    r11 = np.where(r11 > 0, r11, 1.0)
    V[:, 0] /= r11
    r12 = (w * V[:, 0].conj() * v2).sum(axis=0)
    V[:, 1] -= r12 * V[:, 0]
    r22 = np.sqrt((w * (V[:, 1].real**2 + V[:, 1].imag**2)).sum(axis=0))
    r22 = np.where(r22 > 0, r22, 1.0)
    V[:, 1] /= r22
    if V.shape[1] == 4:
        V[:, 2] /= r11
        V[:, 3] -= r12 * V[:, 2]
        V[:, 3] /= r22
        # dp = dv1 ^ v2 + v1 ^ dv2 does not see dv2's part along v1 nor dv1's along v2; left
        # alone, that part of dv2 grows with the fast wave and dp would cancel it out
        V[:, 3] -= (w * V[:, 0].conj() * V[:, 3]).sum(axis=0) * V[:, 0]
        V[:, 2] -= (w * V[:, 1].conj() * V[:, 2]).sum(axis=0) * V[:, 1]
    return np.log(r11) + np.log(r22)


def _wedge(V, derivative):
    """The exterior product ``v1 ^ v2`` in the coordinates :data:`PAIRS` and its derivative."""
    i, j = _PAIR_I, _PAIR_J
    a, b = V[:, 0], V[:, 1]
    p = a[i] * b[j] - a[j] * b[i]
    if not derivative:
        return p, None
    da, db = V[:, 2], V[:, 3]
    return p, da[i] * b[j] - da[j] * b[i] + a[i] * db[j] - a[j] * db[i]


def _fast_degrees(rho, segments):
    """Squarings, Taylor degree and group size (a power of 2 dividing ``segments``) for
    exponents of balanced norm ``rho``: halve to ``rho <= 1/2``, then the first degree whose
    remainder ``r^(m+1)/(m+1)! e^r`` is below 1e-17."""
    squarings = squarings_to(rho)
    group = 1
    while segments % (2 * group) == 0 and 2 * group * rho <= _GROUP_GROWTH:
        group *= 2
    return squarings, taylor_degree(rho * 2.0 ** -squarings), group


def _compound_with_derivative(E, dE):
    """The 2x2 minors of 4x4 matrices E (the multiplicative compound) and their derivative
    along dE."""
    i, j = _PAIR_I[:, None], _PAIR_J[:, None]
    k, l = _PAIR_I[None, :], _PAIR_J[None, :]
    a, b, c, d = E[..., i, k], E[..., j, l], E[..., i, l], E[..., j, k]
    da, db, dc, dd = dE[..., i, k], dE[..., j, l], dE[..., i, l], dE[..., j, k]
    return a * b - c * d, da * b + a * db - dc * d - c * dd


def _plan(rho1, rho2):
    """Substeps and Taylor degree for exp(N) to rounding, from ||N|| <= rho1, ||N^2|| <= rho2^2.

    The terms fall like rho2^k/k! (times at most max(1, rho1/rho2)); substeps keep
    rho2/steps <= 1/2, and the degree is the first whose next term is below 1e-17.
    """
    steps = max(1, math.ceil(rho2 / _THETA))
    rate = rho2 / steps
    term = max(1.0, rho1 / rho2) if rho2 > 0 else rho1 / steps
    if rho2 == 0:
        rate = rho1 / steps
    m = 0
    while m < 30:
        m += 1
        term *= rate / m
        if term * rate / (m + 1) < 1e-17:
            break
    return steps, max(m, 2)


def _taylor_matrix(N, dN, degree):
    """exp(N) and its derivative along dN by the Taylor series (stacks of matrices)."""
    eye = np.broadcast_to(np.eye(N.shape[-1], dtype=complex), N.shape)
    X, dX = eye, np.zeros_like(N)
    E, dE = eye.copy(), np.zeros_like(N)
    for k in range(1, degree + 1):
        X, dX = (N @ X) / k, (dN @ X + N @ dX) / k
        E += X
        dE += dX
    return E, dE


def _tree_product_bounded(C, dC, log_bound):
    """Product C_n ... C_1 (axis 1) and its derivative by pairwise reduction.

    Each factor's entries are at most ``exp(log_bound)``, so a level is renormalised only when
    the product could otherwise leave the floating-point range, and the result once at the
    end (its largest entry is not small: the compounds have unit determinant).
    """
    norm = np.zeros(C.shape[0])
    bound = log_bound
    eye = np.eye(C.shape[-1], dtype=complex)
    while C.shape[1] > 1:
        if C.shape[1] % 2:  # pad with the identity
            pad = np.broadcast_to(eye, (C.shape[0], 1) + eye.shape)
            C = np.concatenate([C, pad], axis=1)
            dC = np.concatenate([dC, np.zeros_like(pad)], axis=1)
        lo, hi = C[:, 0::2], C[:, 1::2]
        C, dC = hi @ lo, dC[:, 1::2] @ lo + hi @ dC[:, 0::2]
        bound = 2.0 * bound + math.log(6.0)
        if bound > 300.0 or C.shape[1] == 1:
            scale = np.abs(C).max(axis=(-2, -1))
            scale = np.where(scale > 0, scale, 1.0)
            norm += np.log(scale).sum(axis=1)
            C, dC = C / scale[..., None, None], dC / scale[..., None, None]
            bound = 0.0
    if bound != 0.0:  # a single factor
        scale = np.abs(C).max(axis=(-2, -1))
        scale = np.where(scale > 0, scale, 1.0)
        norm += np.log(scale).sum(axis=1)
        C, dC = C / scale[..., None, None], dC / scale[..., None, None]
    return C[:, 0], dC[:, 0], norm


def _tree_product(C, dC):
    """Product C_n ... C_1 (axis 1) and its derivative by pairwise reduction, renormalised."""
    norm = np.zeros(C.shape[0])
    eye = np.eye(C.shape[-1], dtype=complex)
    while C.shape[1] > 1:
        if C.shape[1] % 2:
            pad = np.broadcast_to(eye, (C.shape[0], 1) + eye.shape)
            C = np.concatenate([C, pad], axis=1)
            dC = np.concatenate([dC, np.zeros_like(pad)], axis=1)
        lo, hi = C[:, 0::2], C[:, 1::2]
        dlo, dhi = dC[:, 0::2], dC[:, 1::2]
        C = hi @ lo
        dC = dhi @ lo + hi @ dlo
        scale = np.abs(C).max(axis=(-2, -1))
        scale = np.where(scale > 0, scale, 1.0)
        norm += np.log(scale).sum(axis=1)
        C = C / scale[..., None, None]
        dC = dC / scale[..., None, None]
    return C[:, 0], dC[:, 0], norm


# --------------------------------------------------------------------------------------------
# The body's three in-plane degrees of freedom
# --------------------------------------------------------------------------------------------

def coupled_basis(plane_model):
    """The map J3 from ``(zeta_A, u_A, theta)`` to the 6-DOF perturbation ``X = (d, eps)``.

    ``zeta_A``: A moves along the top normal ``n0`` (linear.py's first column); ``u_A``: along the
    top tangent ``t0 = (-cos phi_t, 0, -sin phi_t)`` in F, away from the anchor; ``theta``: the
    body pitches about A (linear.py's second column).

    Parameters
    ----------
    plane_model : tethercs.linear.PlaneModel
        The longitudinal plane.

    Returns
    -------
    ndarray, shape (6, 3)
    """
    angle = plane_model.cable.equilibrium.angle_top
    tangent = np.array([-math.cos(angle), 0.0, -math.sin(angle), 0.0, 0.0, 0.0])
    J = np.asarray(plane_model.J, float)
    return np.column_stack([J[:, 0], tangent, J[:, 1]])


def coupled_body_matrices(plane_model):
    """The body's 3x3 mass, damping and stiffness in ``(zeta_A, u_A, theta)``.

    ``J3^T (M6, C6, K6) J3``: generalised forces along the attachment's normal and tangential
    displacement and the pitching moment about A. Rows and columns 0 and 2 are the paper's
    2x2 :class:`tethercs.linear.PlaneModel` matrices.

    Returns
    -------
    M3, C3, K3 : ndarray, shape (3, 3)
    """
    J3 = coupled_basis(plane_model)
    return tuple(J3.T @ np.asarray(a, float) @ J3
                 for a in (plane_model.M6, plane_model.C6, plane_model.K6))


def _check_plane_model(plane_model):
    if getattr(plane_model, "plane", None) != "longitudinal":
        raise CaseError("plane", getattr(plane_model, "plane", plane_model),
                        "'longitudinal' (the lateral plane has no curvature coupling)")


# --------------------------------------------------------------------------------------------
# The characteristic function
# --------------------------------------------------------------------------------------------

def coupled_chain(line, segments, order):
    """The coupled chain of a cable line, computed once per (line, segments, order)."""
    cache = line.__dict__.setdefault("_coupled_chains", {})
    key = (int(segments), int(order))
    if key not in cache:
        refuse_bodies(line.equilibrium.system, "the curvature-coupled theory")
        cache[key] = CoupledChain.from_line(line, segments, order)
    return cache[key]


class CoupledCharacteristicFunction(CharacteristicFunction):
    """The entire characteristic function of the curvature-coupled longitudinal plane.

    Same interface as :class:`tethercs.exact.CharacteristicFunction` (it is one, to the root
    finder): calling it returns chi divided by a positive real factor; :meth:`evaluate` gives
    the logarithm of that factor and the exact logarithmic derivative chi'/chi.

    Parameters
    ----------
    plane_model : tethercs.linear.PlaneModel
        The longitudinal plane of a linear model (its 6-DOF body matrices and cable line).
    segments : int
    order : {2, 4}
        Magnus order of the sections.
    convergence : Convergence, optional
    time_scale : float, optional
    """

    in_plane = "coupled"  # the theory it belongs to (tethercs.theories)

    def __init__(self, plane_model, segments, order=4, convergence=None, time_scale=None):
        _check_plane_model(plane_model)
        super().__init__(plane_model, segments, order, convergence, time_scale)

    @staticmethod
    def _chain(line, segments, order):
        """The coupled chain (the exterior product of the anchor solutions)."""
        return coupled_chain(line, segments, order)

    @staticmethod
    def _body_matrices(plane_model):
        """The body's 3x3 matrices in ``(zeta_A, u_A, theta)``."""
        return coupled_body_matrices(plane_model)

    def __repr__(self):
        return (f"<CoupledCharacteristicFunction {self.plane}: {self.segments} sections, "
                f"order {self.order}>")

    def resized(self, segments):
        """The same function with another number of cable sections.

        Parameters
        ----------
        segments : int

        Returns
        -------
        CoupledCharacteristicFunction
        """
        return CoupledCharacteristicFunction(self.model, segments, self.order,
                                             time_scale=self.time_scale)

    # chi = sum c_ij p_ij on the exterior product p of the anchor solutions (the base's
    # evaluation, Newton steps and terminations use these)

    def _top(self, s, derivative):
        return self.chain.top_state(s, derivative)

    def _top_at(self, s):
        return self.chain.top_state_at(s)

    @staticmethod
    def _state_of(state):
        return state[0]

    def _coefficients(self, s, derivative):
        return self._body_coefficients(s, derivative)

    def _coefficients_at(self, s):
        """The body's coefficients and their derivatives at one complex s by Horner's rule on
        their polynomials, in plain Python arithmetic (a Newton step)."""
        values = []
        for row in self._body_polynomials()[1]:
            acc = row[6]
            for c in row[5::-1]:
                acc = acc * s + c
            values.append(acc)
        return values[:6], values[6:]

    def cable_stiffness(self, s):
        """The cable's normal dynamic stiffness at the top [N/m]: the normal force per unit
        normal displacement of the attachment held along the cable, ``K[0, 0]`` of
        :meth:`cable_stiffness_matrix` (the paper's ``T0 y'(L)/y(L)`` for a straight cable).
        """
        return self.cable_stiffness_matrix(s)[..., 0, 0]

    def cable_stiffness_matrix(self, s):
        """The cable's 2x2 dynamic stiffness at the top [N/m].

        ``K(s)`` maps the attachment displacement ``(zeta_A, u_A)`` to ``(T0 beta(L),
        tau(L))``, the normal and tangential components of the force the body exerts on the
        cable (the cable pulls on the body with ``-(tau t0 + T0 beta n0)``). For a straight
        cable the tangential direction is rigid (``u_A`` is held at 0) and ``K`` is singular
        in the limit; ``K[0, 0]`` then tends to the paper's ``T0 y'(L)/y(L)``.

        Returns
        -------
        complex ndarray, shape ``s.shape + (2, 2)``
        """
        s = np.asarray(s, dtype=complex)
        p, _, _ = self.chain.top_state(s, derivative=False)
        p01, p02, p03, p12, _, p23 = p
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = self._T0 / p02
            rows = [[p12 * scale, p01 * scale], [-p23 * scale, p03 * scale]]
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    def _body_coefficients(self, s, derivative):
        """``c_ij = det[col_i, col_j, b]`` of the top conditions, and their derivatives, at
        the points ``s``: each a real polynomial of degree at most 6 in s
        (:meth:`_body_polynomials`), summed with the powers of s as one matrix product
        (complex: BLAS serves this short real product, 7 powers deep, 4x slower).

        The columns of the state ``(zeta, beta, u, tau/T0)`` in the three top conditions are
        ``B3[:, 0]``, ``(T0, 0, 0)``, ``B3[:, 1]`` and ``(0, T0, 0)``; ``b = B3[:, 2]`` is
        theta's column.
        """
        s = np.asarray(s, dtype=complex)
        coefficients = self._body_polynomials()[2][:12 if derivative else 6]
        powers = np.empty((coefficients.shape[1],) + s.shape, complex)
        powers[0] = 1.0
        for k in range(1, powers.shape[0]):
            np.multiply(powers[k - 1], s, out=powers[k])
        values = (coefficients @ powers.reshape(powers.shape[0], -1)).reshape((-1,) + s.shape)
        return list(values[:6]), (list(values[6:]) if derivative else None)

    def _body_polynomials(self):
        """Coefficients (lowest power first) of the six ``c_ij`` and their derivatives,
        shape (12, 7), the same as lists and as complex numbers: the determinants of
        :func:`top_determinants` multiplied out as polynomials. Cached against the body
        matrices and tension themselves (the root finder and the closed loop evaluate copies
        with other matrices)."""
        key = (self._M, self._C, self._K, self._T0)
        cached = self.__dict__.get("_body_polynomial_cache")
        if cached is None or any(a is not b for a, b in zip(cached[0], key)):
            M, C, K = (np.asarray(a, dtype=float) for a in key[:3])
            B = [[_Polynomial(np.array([K[i, j], C[i, j], M[i, j], 0, 0, 0, 0]))
                  for j in range(3)] for i in range(3)]
            z, u, b = ([B[r][col] for r in range(3)] for col in range(3))
            table = np.zeros((12, 7))
            for k, poly in enumerate(top_determinants(z, u, b, float(self._T0))):
                table[k] = poly.c
                table[6 + k, :6] = poly.c[1:] * np.arange(1, 7)
            cached = self.__dict__["_body_polynomial_cache"] = key, (
                table, table.tolist(), table.astype(complex))
        return cached[1]


class _Polynomial:
    """A real polynomial of degree at most 6 (coefficients ``c``, lowest power first, always
    7 of them) with the arithmetic :func:`top_determinants` uses: products of up to three
    quadratics are convolutions, truncated to the 7 coefficients they fill."""

    def __init__(self, c):
        self.c = c

    def __add__(self, other):
        return _Polynomial(self.c + other.c)

    def __sub__(self, other):
        return _Polynomial(self.c - other.c)

    def __mul__(self, other):
        if isinstance(other, _Polynomial):
            return _Polynomial(np.convolve(self.c, other.c)[:7])
        return _Polynomial(self.c * other)

    __rmul__ = __mul__


def top_determinants(z, u, b, T0):
    """``c_ij = det[col_i, col_j, b]`` of the three top conditions, in the order of
    :data:`PAIRS`, by plain arithmetic (numbers, numpy arrays or
    :class:`~tethercs.realpair.RealPair`).

    The columns of the state ``(zeta, beta, u, tau/T0)`` are ``z = B3[:, 0]``, ``(T0, 0, 0)``,
    ``u = B3[:, 1]`` and ``(0, T0, 0)``, and ``b = B3[:, 2]`` is theta's, with ``B3 = M s^2 +
    C s + K`` in ``(zeta_A, u_A, theta)``.
    """
    return [(z[2] * b[1] - z[1] * b[2]) * T0,
            _det3(z, u, b),
            (z[0] * b[2] - z[2] * b[0]) * T0,
            (u[1] * b[2] - u[2] * b[1]) * T0,
            b[2] * (T0 * T0),
            (u[0] * b[2] - u[2] * b[0]) * T0]


def _det3(a, b, c):
    """Determinant of the 3x3 matrix with columns a, b, c (sequences of arrays)."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
            + c[0] * (a[1] * b[2] - a[2] * b[1]))


# --------------------------------------------------------------------------------------------
# Accuracy
# --------------------------------------------------------------------------------------------

def _more_segments(n, error, tolerance, order):
    """The next section count to try after ``n`` gave ``error``: the count the error's
    ``n^-order`` law puts at the tolerance (5 % beyond it, rounded up to a multiple of 8 so
    that the few-point path can group sections), at most twice ``n``. Sections cost in
    proportion, and the coupled model is often just short of the tolerance at a power of 2."""
    if not math.isfinite(error):
        raise WorkLimitError(
            f"the coupled cable model's accuracy estimate is {error} at {n} sections (the "
            "characteristic function overflows at the probes): check the case's magnitudes, "
            "or set analysis.segments, or use analysis.in_plane = 'delaurier'")
    wanted = n * (error / tolerance) ** (1.0 / order) * 1.05
    return int(min(2 * n, max(n + 8, 8 * math.ceil(wanted / 8))))


# The entry points that choose a theory live above the theories (tethercs.entry_points).
_MOVED = {name: "entry_points" for name in ('coupled_characteristic',)}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(f"{__package__}.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
