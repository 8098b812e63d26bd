"""Longitudinal transfer matrix of the curvature-coupled in-plane model, for every input.

The body keeps three in-plane degrees of freedom, ordered here as ``q = (zeta_A, theta, u_A)``
so that the paper's coordinates come first; the cable is the 4-state chain of
:mod:`tethercs.coupled`, ``v = (zeta, beta, u, tau/T0)``, now with the inputs that load it.

Forcing of the cable
    A uniform gust ``g`` (the air's velocity perturbation, in F) changes the cable's
    air-relative velocity by ``-g``. The Hoerner loads of the coupled equations,
    ``-a_n |v_n| v_n`` across and ``-a_t |v_t| v_t`` along the cable, then change by
    ``f_n = c (g . n)`` and ``f_t = c_t (g . t)`` per unit length (the same derivatives
    ``c = 2 a_n U sin(phi)`` and ``c_t = 2 a_t U |cos(phi)|`` as the cable's own motion; the
    turned directions only add second-order terms), with ``n = (sin phi, 0, -cos phi)`` and
    ``t = (-cos phi, 0, -sin phi)`` in F. The normal and tangential equations gain them:

        T beta' = ... - f_n,        tau' = ... - f_t,

    so ``v' = A(s) v + b g`` with ``b = (0, -f_n/T, 0, -f_t/T0)`` per gust component. The
    anchor displacement ``a n(0)`` (input ``x_anchor``) prescribes ``zeta(0) = a`` and
    ``u(0) = 0`` (its two components on the anchor's normal and tangent); a winch paying out
    the length ``l`` (input ``winch_l``) moves the cable's material end along its tangent,
    ``zeta(0) = 0`` and ``u(0) = l``. The tension at the winch is then ``tau(0)`` less the
    static gradient ``dT/ds(0) l`` of the cable paid out past it.

Sections
    On each section the augmented state ``(v, 1)`` obeys ``(v, 1)' = [[A, b], [0, 0]] (v, 1)``
    (one forcing column per gust component). Its Magnus exponent is the sixth-order one of
    Blanes, Casas and Ros on three Gauss points (``order = 4``; the midpoint for ``order = 2``):
    nested commutators of the samples, a polynomial of degree 6 in s because the s entries of
    A map displacements to loads and so never multiply each other; its coefficients are formed
    once per section count (:func:`_sixth_order_exponent`). The sixth order takes a quarter to
    a half of the fourth order's sections at 1e-8 (4-32 below the first cable mode, where a
    wind profile's shear sets the error, 64 at three times it). The forcing column has no s
    terms (the s entries act on zeta and u, where b is zero). The exponential ``[[E, e], [0,
    I]]`` is a Taylor polynomial with scaling and squaring, after the diagonal similarity that
    balances the displacement-slope pair.

Invariant imbedding
    The solutions of the unforced cable that leave a fixed anchor form a plane: there the
    displacements ``x = (zeta, u)`` are a linear function of the loads ``y = (beta, tau/T0)``,
    ``x = R y`` with ``R(0) = 0``; a forced solution (gust, anchor motion) adds a particular
    part, ``x = R y + xi``, ``xi(0) = (a, l)``; and the anchor's loads follow from those at
    ``s`` as ``y(0) = Q y(s) + eta``, ``Q(0) = I``, ``eta(0) = 0``. A section with the
    blocks ``[[Bxx, Bxy, fx], [Byx, Byy, fy]]`` of its propagator updates them by

        M = Byx R + Byy,        R <- (Bxx R + Bxy) M^-1,
        g = Byx xi + fy,        xi <- Bxx xi + fx - R g,
        Q <- Q M^-1,            eta <- eta - Q g,

    (the new R on the right). This is the Riccati form of the exterior product of
    :mod:`tethercs.coupled` (``R`` is ``p`` divided by its ``(beta, tau)`` minor) extended to
    the forced solutions: it only ever carries the plane the growing waves span, so nothing
    large is subtracted where waves grow, and each step is a few 2x2 operations.

Top conditions
    With ``x(L) = R y(L) + xi`` the attachment's displacements ``(zeta_A, u_A)`` and the
    cable's force on the body ``-(tau t0 + T0 beta n0)``, the body's equations
    ``B3(s) q + (T0 beta(L), 0, tau(L)) = J3^T f_ext u`` become a 3x3 system in
    ``(beta(L), tau(L)/T0, theta)``:

        [B3[:, (0, 2)] R + T0 E, B3[:, 1]] (y(L), theta) = J3^T f_ext u - B3[:, (0, 2)] xi,

    with ``E`` the columns ``e_0`` and ``e_2``. Straight cables need no limit: there ``u``
    stays 0 (``R``'s second row vanishes) and the system is the paper's. The outputs are
    read off ``q`` as in the paper's theory (the tension at A from the body's momentum balance
    along the cable), the cable angles are the tangent's rotation ``beta`` (at the anchor
    ``beta(0)``, the first entry of ``y(0) = Q y(L) + eta``, at the top ``beta(L)``), which is
    ``zeta'`` where ``u = 0``, and the tension at the anchor is ``T0`` times its second entry.
"""

from __future__ import annotations

import math

import numpy as np

from .cable import section_edges
from .chain_numerics import (GAUSS_POINTS, band_of, balancing, magnus_exponent, squarings_to,
                             taylor_degree)
from .coupled import _system_matrices, coupled_basis, coupled_body_matrices
from .frequency import (ExactTransfer, GradedEdges, _solve, check_finite, check_integration,
                        winch_terms)
from .linear import plane_signals
from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS
from .validation import MAX_ADAPTIVE_SEGMENTS

__all__ = ["COUPLED_INPUTS", "COUPLED_OUTPUTS", "coupled_transfer", "CoupledTransfer",
           "CoupledCable", "imbedding_step"]

COUPLED_INPUTS = tuple(sig.name for sig in INPUT_SIGNALS["longitudinal"])
COUPLED_OUTPUTS = tuple(sig.name for sig in OUTPUT_SIGNALS["longitudinal"])
_ORDER = [0, 2, 1]  # (zeta_A, u_A, theta) of tethercs.coupled -> (zeta_A, theta, u_A)
_X, _Y = [0, 2], [1, 3]  # displacements (zeta, u) and loads (beta, tau/T0) in the state
_CHUNK = 1 << 16  # points x sections whose propagators are formed together
_HALF = 0.5  # balanced norm of a section's exponent after scaling (before squaring)
_GROUP_GROWTH = 2.0  # largest summed balanced norm of sections multiplied before the march
_SHAPES = (2, 4, 2, 4)  # columns of R, xi, Q, eta: xi and eta per gust, anchor and winch
_MAGNUS_ORDER = {2: 2, 4: 6}  # the sections' step per option: midpoint, three Gauss points
_GAUSS3 = 0.5 + np.array([-1.0, 0.0, 1.0]) * math.sqrt(15.0) / 10.0  # on [0, 1]
_SAMPLES = {2: np.array([0.5]), 4: GAUSS_POINTS, 6: _GAUSS3}  # where a step samples A
_START = 4  # sections of the lowest band's first trial
_BATCH = 128  # powers of two up to this share one evaluation of the coefficients


def coupled_transfer(lin, inputs=None, outputs=None, name="tethercs_longitudinal", *,
                     tolerance=1e-8, segments=None, order=4):
    """The coupled model's longitudinal transfer matrix.

    Parameters
    ----------
    lin : LinearModel
    inputs, outputs : str or sequence of str, optional
        Among :data:`COUPLED_INPUTS` and :data:`COUPLED_OUTPUTS`, the paper's longitudinal
        signals (default all of them).
    name : str
    tolerance : float
        Relative accuracy of the cable integration (see :class:`CoupledCable`).
    segments : int, optional
        A fixed number of cable sections instead.
    order : {2, 4}
        The sections' Magnus step: 2 the midpoint; 4 (default) the Gauss points, here the
        sixth-order step on three of them (the sections meet the tolerance with fewer).

    Returns
    -------
    CoupledTransfer
        An ExactTransfer: callable on complex s, with ``frequency_response``.

    Raises
    ------
    CaseError
        For a name that is not a longitudinal signal, or bad integration options.
    """
    basis = coupled_basis(lin.longitudinal)[:, _ORDER]
    signals = plane_signals(lin, "longitudinal", basis, tangential=True).select(inputs, outputs)
    cable = CoupledCable(lin.longitudinal.cable, tolerance, segments, order,
                         winch=bool(np.any(signals.winch)))
    return CoupledTransfer(cable, lin.longitudinal, signals, name)


class CoupledCable:
    """The coupled cable's sections with the gust forcing, and its imbedding at complex s.

    Each band of ``|s|`` (a factor 2 wide, from the first cable mode ``pi / travel_time``)
    gets the fewest sections (a power of two) whose imbedding changes by less than the
    tolerance, Richardson-corrected, when they are doubled, at probes on the top of the band
    (on the imaginary axis and on the stable side): low frequencies need few sections. A fixed
    section count applies to every band instead.

    Parameters
    ----------
    line : tethercs.linear.CableLine
        The longitudinal cable line.
    tolerance : float
        Relative accuracy of the cable integration.
    segments : int or None
        A fixed number of sections instead.
    order : {2, 4}
        The sections' Magnus step (:func:`coupled_transfer`); ``magnus_order`` is its order
        of convergence (2 or 6).
    winch : bool
        Whether the winch's column of ``xi`` and ``eta`` is used, and so enters the error
        estimate (it converges more slowly than the others: without a winch input it would
        only add sections).
    """

    def __init__(self, line, tolerance, segments=None, order=4, winch=True):
        self.line = line
        self._checked = slice(None) if winch else slice(0, 3)  # xi/eta columns the estimate sees
        self.tolerance, self.segments, self.order = check_integration(tolerance, segments, order)
        self.magnus_order = _MAGNUS_ORDER[self.order]
        self.reference = math.pi / line.travel_time
        self._exponents = {}  # section count -> Magnus exponents
        self._sampled = None  # the line's coefficients on its cuts
        self._edges = GradedEdges(line)
        self.bands = {}  # band index -> (sections, estimated error)

    def exponents(self, segments):
        """Magnus exponents of the augmented sections, the coefficients of the powers of s
        (cached). The line's coefficients are sampled once for all the powers of two up to
        :data:`_BATCH` (a profile's coefficients cost about the same for a few points as for a
        few hundred), the exponents formed per count as the section search asks for them.

        Returns
        -------
        ndarray, shape (segments, degree + 1, 6, 6)
            Rows and columns 0-3 the state ``(zeta, beta, u, tau/T0)``, columns 4 and 5 the
            forcing of a unit u_gust and w_gust (the last two rows are zero).
        """
        if segments not in self._exponents:
            if segments > _BATCH or segments & (segments - 1):
                W = _augmented_exponents(self.line, segments, self.magnus_order,
                                         self._edges(segments))
            else:
                h, A = self._samples()
                part = slice(segments - 1, 2 * segments - 1)  # after the counts below it
                W = _exponents_of(h[part], A[part], self.magnus_order)
            self._exponents[segments] = W
        return self._exponents[segments]

    def _samples(self):
        """:func:`_sampled_system` of the cuts into 1, 2, 4, ... :data:`_BATCH` sections, in
        that order (cached)."""
        if self._sampled is None:
            cuts = [self._edges(1 << k) for k in range(_BATCH.bit_length())]
            self._sampled = _sampled_system(self.line, cuts, self.magnus_order)
        return self._sampled

    @property
    def estimated_error(self):
        """Largest estimated relative error of the integration over the bands used."""
        return max((e for _, e in self.bands.values()), default=0.0)

    def band_of(self, radius):
        return band_of(radius, self.reference)

    def band_segments(self, band):
        """Section count meeting the tolerance at the top of a band (cached)."""
        self.size_bands([band])
        return self.bands[band][0]

    def size_bands(self, bands):
        """Give each band of ``bands`` not yet sized its section count: the fewest, a power of
        two, whose imbedding changes by less than the tolerance, Richardson-corrected, when
        they are doubled, at probes on the top of the band (on the imaginary axis and on the
        stable side); never fewer than a band below (higher bands need more), nor than half
        a wavelength of the band's top per section (coarser sections only overflow). All
        their probes are integrated together, one count at a time up the doublings (a march
        of a few dozen points costs what one of two does), so the search costs a few marches,
        not a few per band. A fixed section count applies to every band instead."""
        todo = sorted(set(int(b) for b in bands) - set(self.bands))
        if not todo:
            return
        below = [n for k, (n, _) in self.bands.items() if k < todo[0]]
        floor = max(below, default=_START)
        # the band's top is pi 2^band / travel_time: 2^band sections span half a wave each
        start = {b: self.segments or max(floor, min(1 << max(b, 0), MAX_ADAPTIVE_SEGMENTS))
                 for b in todo}
        n, coarse = min(start.values()), {}
        while todo:
            active = [b for b in todo if start[b] <= n]
            fresh = [b for b in active if b not in coarse]
            coarse.update(zip(fresh, self._probe_imbedding(n, fresh) if fresh else ()))
            fine = dict(zip(active, self._probe_imbedding(2 * n, active)))
            while todo and todo[0] in fine:  # the lowest bands first: counts never fall
                error = self._change(coarse[todo[0]], fine[todo[0]])
                if not (self.segments or error <= self.tolerance
                        or 2 * n > MAX_ADAPTIVE_SEGMENTS):
                    break
                self.bands[todo.pop(0)] = (n, error)
            coarse, n = {b: fine[b] for b in todo if b in fine}, 2 * n

    def _probe_imbedding(self, n, bands):
        """The forced imbedding of n sections at each band's probes (its checked columns),
        one march for all."""
        radius = self.reference * 2.0 ** np.repeat(np.asarray(bands, float), 2)
        probes = radius * np.tile([1j, -0.6 + 0.8j], len(bands))
        values = self._checked_columns(self._imbedding(n, probes, True))
        return [[v[2 * k:2 * k + 2] for v in values] for k in range(len(bands))]

    def _change(self, coarse, fine):
        """Richardson-corrected relative change of the imbedding from n to 2n sections (each
        of R, xi, Q, eta relative to its largest entry)."""
        change = max(float(np.abs(u - v).max() / max(np.abs(v).max(), 1e-300))
                     for u, v in zip(coarse, fine))
        p = self.magnus_order
        return change * 2 ** p / (2 ** p - 1)

    def _checked_columns(self, imbedding):
        R, xi, Q, eta = imbedding
        return R, xi[..., self._checked], Q, eta[..., self._checked]

    def imbedding(self, sigma, forced, derivative=False):
        """``R``, ``xi``, ``Q`` and ``eta`` at the top, at the points ``sigma`` (1-D).

        Parameters
        ----------
        sigma : complex ndarray, shape (P,)
        forced : bool
            Carry the gust forcing (else only the anchor displacement).
        derivative : bool
            Also their derivatives in s, carried through the sections' exponentials and the
            imbedding (forward mode: each product gains the two products of its derivative).

        Returns
        -------
        R, Q : complex ndarray, shape (P, 2, 2)
        xi, eta : complex ndarray, shape (P, 2, 4)
            Columns: unit u_gust, unit w_gust, unit anchor displacement, unit length paid out.
        dR, dxi, dQ, deta : complex ndarray
            With ``derivative``: d/ds of each.
        """
        out = [np.empty((sigma.size, 2, k), complex) for k in _SHAPES * (1 + derivative)]
        for segments, index in self.section_groups(sigma):
            values = self._imbedding(segments, sigma[index], forced, derivative)
            for target, value in zip(out, values):
                target[index] = value
        return out

    def section_groups(self, sigma):
        """The points of ``sigma`` grouped by the section count of their bands: pairs
        (sections, indices), one march each (bands of equal counts march together)."""
        bands = self.band_of(np.abs(sigma))
        used, where = np.unique(bands, return_inverse=True)
        self.size_bands(used)
        counts = np.array([self.bands[b][0] for b in used.tolist()])[where]  # per point
        return [(n, np.nonzero(counts == n)[0]) for n in np.unique(counts).tolist()]

    def _imbedding(self, segments, sigma, forced, derivative=False):
        W = self.exponents(segments)
        W = W if forced else W[:, :, :4, :4]
        out = [np.empty((sigma.size, 2, k), complex) for k in _SHAPES * (1 + derivative)]
        order = np.argsort(np.abs(sigma))  # chunks of similar |s| share their Taylor degree
        step = max(1, _CHUNK // segments // (1 + 2 * derivative))
        for start in range(0, sigma.size, step):
            index = order[start:start + step]
            march = _march_derivative if derivative else _march
            for target, value in zip(out, march(*_propagators(W, sigma[index], derivative))):
                target[index] = value
        return out


def _augmented_exponents(line, segments, order, edges=None):
    """Per section (between the arc lengths ``edges``, else the graded ones), the Magnus
    exponent of ``(v, 1)' = [[A, b], [0, 0]] (v, 1)`` as coefficients of the powers of s (see
    the module docstring), shape (segments, degree + 1, 6, 6)."""
    if edges is None:
        edges = section_edges(line, segments, graded=True)
    return _cut_exponents(line, [edges], order)[0]


def _cut_exponents(line, cuts, order):
    """:func:`_augmented_exponents` of several cuts of the line (arrays of edges), on one
    evaluation of its coefficients."""
    W = _exponents_of(*_sampled_system(line, cuts, order), order)
    return np.split(W, np.cumsum([e.size - 1 for e in cuts])[:-1])


def _sampled_system(line, cuts, order):
    """The sections' lengths ``h`` (n,) of several cuts of the line (arrays of edges) and the
    coefficients of 1, s and s^2 of the augmented ``[[A, b], [0, 0]]`` at each section's
    sample points, shape (n, points, 3, 6, 6)."""
    h = np.concatenate([np.diff(e) for e in cuts])
    s = np.concatenate([e[:-1] for e in cuts])[:, None] + h[:, None] * _SAMPLES[order]
    A = np.zeros(s.shape + (3, 6, 6))
    A[..., :4, :4] = np.stack(_system_matrices(line, s), axis=-3)
    # the forcing column b: the s entries act only on zeta and u, where b vanishes, so the
    # exponent's forcing has no s terms
    A[..., 0, :4, 4:] = _gust_forcing(line, s)
    return h, A


def _exponents_of(h, A, order):
    """The Magnus exponents of the sections of :func:`_sampled_system`, shape
    (n, degree + 1, 6, 6)."""
    if order == 6:
        return _sixth_order_exponent(h, A)
    return magnus_exponent(h, *(A[:, :, k] for k in range(3)), order)


def _sixth_order_exponent(h, A):
    """The sixth-order Magnus exponent on three Gauss points (Blanes, Casas and Ros 2000):
    with ``a1 = h A2``, ``a2 = sqrt(15) h/3 (A3 - A1)``, ``a3 = 10 h/3 (A3 - 2 A2 + A1)``,
    ``C1 = [a1, a2]``, ``C2 = -[a1, 2 a3 + C1]/60``,

        Omega = a1 + a3/12 + [-20 a1 - a3 + C1, a2 + C2]/240.

    ``A`` holds the coefficients of 1, s and s^2 at each Gauss point, shape (n, 3, 3, 6, 6);
    the exponent is a polynomial in s carried as its coefficients (products convolve them).
    Its degree stays at 6, not 10: the s entries map displacements to loads, so a product of
    two of them vanishes; trailing zero coefficients are dropped.
    """
    h = h[:, None, None, None]
    A1, A2, A3 = A[:, 0], A[:, 1], A[:, 2]  # (n, 3, m, m) each
    a1 = h * A2
    a2 = math.sqrt(15.0) / 3.0 * h * (A3 - A1)
    a3 = 10.0 / 3.0 * h * (A3 - 2.0 * A2 + A1)
    C1 = _commutator(a1, a2)
    C2 = _commutator(a1, _sum(2.0 * a3, C1)) / -60.0
    omega = _sum(a1, a3 / 12.0, _commutator(_sum(-20.0 * a1, -a3, C1), _sum(a2, C2)) / 240.0)
    used = np.nonzero(np.any(omega != 0.0, axis=(0, 2, 3)))[0]
    return omega[:, :used[-1] + 1]


def _sum(*polynomials):
    """Sum of matrix polynomials (coefficients on axis 1)."""
    out = np.zeros((polynomials[0].shape[0], max(p.shape[1] for p in polynomials))
                   + polynomials[0].shape[2:])
    for p in polynomials:
        out[:, :p.shape[1]] += p
    return out


def _commutator(a, b):
    """``a b - b a`` of polynomials of augmented matrices (coefficients on axis 1, the last two
    rows zero, as the products keep them): the products of their coefficients whose sparsity
    patterns meet, in one stack, summed by degree."""
    i, j = np.divmod(np.arange(a.shape[1] * b.shape[1]), b.shape[1])
    pa, pb = ((np.abs(p).max(axis=0) > 0.0).astype(float) for p in (a, b))
    meet = np.any(pa[i] @ pb[j] + pb[j] @ pa[i], axis=(1, 2))
    i, j = i[meet], j[meet]
    left, right = a[:, i, :4], b[:, j, :4]
    products = left[..., :4] @ right
    products -= right[..., :4] @ left
    out = np.zeros((a.shape[0], a.shape[1] + b.shape[1] - 1) + a.shape[2:])
    for k in np.unique(i + j).tolist():
        out[:, k, :4] = products[:, i + j == k].sum(axis=1)
    return out


def _gust_forcing(line, s):
    """``b = (0, -f_n/T, 0, -f_t/T0)`` per unit u_gust and w_gust at arc lengths ``s``.

    Returns
    -------
    ndarray, shape ``s.shape + (4, 2)``
    """
    T = np.asarray(line.coefficients(s)[0], float)
    normal = np.moveaxis(np.asarray(line.gust_loads(s), float), 0, -1)  # c (g . n)
    tangential = np.moveaxis(np.asarray(line.tangential_gust_loads(s), float), 0, -1)
    b = np.zeros(s.shape + (4, 2))
    b[..., 1, :] = -normal / T[..., None]
    b[..., 3, :] = -tangential / float(line.tension_top)
    return b


def _propagators(W, sigma, derivative=False):
    """The top four rows of the propagators of groups of consecutive sections at each point:
    shape (P, groups, 4, m) (the augmented rows of a forced section are ``(0, I)``), in a
    tuple, with their derivatives in s after them if asked.

    Each section's exponent is balanced by ``D = diag(d, 1, d, 1, 1, ...)``,
    ``d = sqrt(|N01|/|N10|)`` (its raw norm is dominated by the ``ds`` entry, while the Taylor
    terms fall like the balanced norm), scaled by ``2^-j`` to a balanced norm of at most 1/2,
    summed to the first degree whose remainder is below 1e-17, and squared back. Sections whose
    balanced norms add up to at most :data:`_GROUP_GROWTH` are then multiplied (no wave
    outgrows another by much inside such a group). An exponent ``[[A, B], [0, 0]]`` has the
    exponential ``[[e^A, phi(A) B], [0, I]]``: every product acts on the top rows alone, with
    4x4 matrices on the left (a third of the 6x6 products' work). The derivative follows each
    step (a similarity by a fixed ``D`` commutes with the differentiation).
    """
    n, terms, m = W.shape[0], W.shape[1], W.shape[-1]
    coefficients = np.moveaxis(W[:, :, :4], 1, 0).reshape(terms, -1)  # per power of s
    powers = sigma[:, None] ** np.arange(terms)[None, :]  # (P, terms)
    N = (powers @ coefficients).reshape(sigma.size, n, 4, m)  # the exponent: one product
    dN = None
    if derivative:
        slopes = powers[:, :-1] * np.arange(1, terms)[None, :]
        dN = (slopes @ coefficients[1:]).reshape(N.shape)
    D = np.ones(N.shape[:-2] + N.shape[-1:])
    D[..., 0] = D[..., 2] = balancing(N)
    similar = D[..., None, :] / D[..., :4, None]
    N *= similar
    rho = float(np.abs(N[..., :4]).sum(axis=-1).max()) if N.size else 0.0
    squarings = squarings_to(rho, _HALF)
    N *= 2.0 ** -squarings
    if derivative:
        dN *= similar * 2.0 ** -squarings
    E = _exponential_rows(N, taylor_degree(rho * 2.0 ** -squarings), dN)
    for _ in range(squarings):
        E = _product_rows(E, E)
    back = D[..., :4, None] / D[..., None, :]
    E = tuple(e * back for e in E)
    while E[0].shape[1] % 2 == 0 and 2 * rho <= _GROUP_GROWTH:
        E = _product_rows(tuple(e[:, 1::2] for e in E), tuple(e[:, 0::2] for e in E))
        rho *= 2.0
    return E


def _product_rows(hi, lo):
    """Top rows of ``[[H, h], [0, I]] [[L, l], [0, I]] = [[H L, H l + h], [0, I]]``, of the
    tuples ``(H, dH)`` and ``(L, dL)`` (or of ``(H,)`` and ``(L,)``): ``(HL, dH L + H dL)``."""
    out = hi[0][..., :4] @ lo[0]
    out[..., 4:] += hi[0][..., 4:]
    if len(hi) == 1:
        return (out,)
    d = hi[1][..., :4] @ lo[0]
    d += hi[0][..., :4] @ lo[1]
    d[..., 4:] += hi[1][..., 4:]
    return out, d


def _exponential_rows(T, degree, dT=None):
    """Top rows of the Taylor polynomial of degree ``degree`` of ``exp([[A, B], [0, 0]])``
    from the top rows ``T = [A, B]``: ``[I, 0] + p(A) T``, ``p(A) = sum_{j < degree}
    A^j/(j + 1)!``, by the Paterson-Stockmeyer scheme (as
    :func:`tethercs.chain_numerics.taylor_polynomial`); in a tuple, with its derivative along
    ``dT`` after it if given."""
    A = T[..., :4]
    coefficients = [1.0 / math.factorial(j + 1) for j in range(degree)]
    block = max(2, math.isqrt(degree))
    powers = [None, A]
    for _ in range(2, block + 1):
        powers.append(powers[-1] @ A)
    if dT is not None:
        dA = dT[..., :4]
        dpowers = [None, dA]
        for k in range(2, block + 1):
            dpowers.append(dpowers[-1] @ A + powers[k - 1] @ dA)

    diagonal = (..., range(4), range(4))

    def chunk(j, terms, constant=True):  # sum_{i < block} c_{j block + i} A^i, in place
        used = range(1, min(block, degree - j * block))
        out = coefficients[j * block + 1] * terms[1] if used else np.zeros_like(A)
        for i in used[1:]:
            out += coefficients[j * block + i] * terms[i]
        if constant:
            out[diagonal] += coefficients[j * block]
        return out

    top = (degree - 1) // block
    p = chunk(top, powers)
    dp = None if dT is None else chunk(top, dpowers, False)
    for j in range(top - 1, -1, -1):
        if dT is not None:
            dp = powers[block] @ dp + dpowers[block] @ p + chunk(j, dpowers, False)
        p = powers[block] @ p
        p += chunk(j, powers)
    out = p @ T
    out[diagonal] += 1.0
    return (out,) if dT is None else (out, dp @ T + p @ dT)


def _march(E):
    """The imbedding (R, xi, Q, eta) at the top from the section propagators E (P, n, m, m),
    section by section from the anchor (the module docstring's recursion)."""
    R, xi, Q, eta = _anchor_imbedding(E.shape[0])
    for blocks in zip(*_step_blocks(E)):
        R, xi, [(Q, eta)] = imbedding_step(R, xi, [(Q, eta)], *blocks)
    return R, xi, Q, eta


def _march_derivative(E, dE):
    """:func:`_march` and the derivatives of (R, xi, Q, eta) from those ``dE`` of the
    propagators, by the product rule through each step (the anchor's values are fixed)."""
    state = _anchor_imbedding(E.shape[0])
    slope = [np.zeros_like(a) for a in state]
    for blocks, dblocks in zip(zip(*_step_blocks(E)), zip(*_step_blocks(dE))):
        state, slope = _derivative_step(state, slope, blocks, dblocks)
    return (*state, *slope)


def _anchor_imbedding(P):
    """R, xi, Q, eta at the anchor for P points."""
    R = np.zeros((P, 2, 2), complex)
    Q = np.broadcast_to(np.eye(2, dtype=complex), (P, 2, 2)).copy()
    xi = np.zeros((P, 2, 4), complex)
    xi[:, 0, 2] = 1.0  # the anchor moves along its normal: zeta(0) = 1, u(0) = 0
    xi[:, 1, 3] = 1.0  # the winch pays out cable along the tangent: zeta(0) = 0, u(0) = 1
    return R, xi, Q, np.zeros((P, 2, 4), complex)


def _step_blocks(E):
    """The blocks ``Bxx, Bxy, Byx, Byy, fx, fy`` of the propagators E (P, n, 4, m), each with
    the sections first; the forcing has the gust columns (zero without forcing), then the
    anchor's and the winch's (zero: they enter at the anchor)."""
    P, n, m = E.shape[0], E.shape[1], E.shape[-1]
    blocks = [E[:, :, rows][:, :, :, cols] for rows in (_X, _Y) for cols in (_X, _Y)]
    f = np.zeros((n, P, 4, 4), complex)
    f[..., :m - 4] = np.moveaxis(E[:, :, :4, 4:], 1, 0)
    return [np.ascontiguousarray(np.moveaxis(b, 1, 0)) for b in blocks] + [f[:, :, _X],
                                                                          f[:, :, _Y]]


def _derivative_step(state, slope, blocks, dblocks):
    """:func:`imbedding_step` on ``state = (R, xi, Q, eta)`` with the derivatives ``slope``
    of the state and ``dblocks`` of the blocks: the new state and its derivatives."""
    (R, xi, Q, eta), (dR, dxi, dQ, deta) = state, slope
    (Bxx, Bxy, Byx, Byy, fx, fy), (dBxx, dBxy, dByx, dByy, dfx, dfy) = blocks, dblocks
    inverse = _inverse2(Byx @ R + Byy)
    dinverse = -inverse @ (dByx @ R + Byx @ dR + dByy) @ inverse
    g, dg = Byx @ xi + fy, dByx @ xi + Byx @ dxi + dfy
    top = Bxx @ R + Bxy
    R, dR = top @ inverse, (dBxx @ R + Bxx @ dR + dBxy) @ inverse + top @ dinverse
    xi, dxi = Bxx @ xi + fx - R @ g, dBxx @ xi + Bxx @ dxi + dfx - dR @ g - R @ dg
    Q, dQ = Q @ inverse, dQ @ inverse + Q @ dinverse
    return (R, xi, Q, eta - Q @ g), (dR, dxi, dQ, deta - dQ @ g - Q @ dg)


def imbedding_step(R, xi, loads, Bxx, Bxy, Byx, Byy, fx, fy):
    """One step of the imbedding (the module docstring's recursion) through a propagator with
    the blocks ``[[Bxx, Bxy, fx], [Byx, Byy, fy]]``: the new ``R`` and ``xi`` at its top, and
    each ``(Q, eta)`` of ``loads`` (the loads at some station below from those here) carried to
    its top."""
    inverse = _inverse2(Byx @ R + Byy)
    g = Byx @ xi + fy
    R = (Bxx @ R + Bxy) @ inverse
    xi = Bxx @ xi + fx - R @ g
    carried = []
    for Q, eta in loads:
        Q = Q @ inverse
        carried.append((Q, eta - Q @ g))
    return R, xi, carried


def _inverse2(M):
    """Inverse of 2x2 matrices (P, 2, 2) from their entries."""
    a, b, c, d = M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1]
    det = a * d - b * c
    out = np.empty_like(M)
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = d, -b, -c, a
    return out / det[:, None, None]


class CoupledTransfer(ExactTransfer):
    """The longitudinal transfer matrix of the coupled model (all the paper's signals), on
    the engine :class:`CoupledCable`."""

    @staticmethod
    def _body_matrices(plane_model):
        """The body's 3x3 matrices in ``(zeta_A, theta, u_A)``."""
        return tuple(np.asarray(a, float)[np.ix_(_ORDER, _ORDER)]
                     for a in coupled_body_matrices(plane_model))

    def _evaluate(self, s):
        return self._solution(s, derivative=False)[0]

    def _evaluate_derivative(self, s, radius=None):
        """The transfer matrix and its derivative in s, carried through the integration
        (:meth:`CoupledCable.imbedding`), the body's equations and the output maps: one
        integration a point (``radius``, the Cauchy circle of the default, is not needed)."""
        return self._solution(s, derivative=True)

    def _solution(self, s, derivative):
        """The transfer matrix at ``s`` and, with ``derivative``, its derivative (else None)."""
        sig = self._signals
        values = self._engine.imbedding(s, sig.has_gust, derivative)
        # per input (xi, eta and their derivatives, the odd places): the gust components, the
        # anchor displacement and the winch's length
        loading = np.vstack([sig.gust, sig.anchor, sig.winch]).astype(complex)  # (4, n_in)
        R, xi, Q, eta, *slopes = (v @ loading if k % 2 else v for k, v in enumerate(values))
        q, top, dq, dtop = self._top_solution(s, R, xi, sig.body_load, *slopes[:2])
        anchor = Q @ top + eta  # (beta(0), tau(0)/T0) per input
        Y = self._linear_outputs(s, q, anchor, top) + sig.output_input
        Y = check_finite(Y + winch_terms(sig.winch_output, sig.winch, s), s)
        if not derivative:
            return Y, None
        dQ, deta = slopes[2:]
        x = s[:, None, None]
        O0, O1, O2 = sig.output_state
        P0, P1, P2 = (np.asarray(c)[:, None] * sig.winch for c in sig.winch_output)
        dY = self._linear_outputs(s, dq, dQ @ top + Q @ dtop + deta, dtop)
        return Y, check_finite(dY + (2.0 * O2 * x + O1) @ q + (2.0 * P2 * x + P1), s)

    def _linear_outputs(self, s, q, anchor, top):
        """The outputs' terms in the body coordinates ``q`` and the cable's loads at the
        anchor and the top ``(beta, tau/T0)``, per input (the output maps at ``s``)."""
        sig = self._signals
        x = s[:, None, None]
        O0, O1, O2 = sig.output_state
        Y = ((O2 * x + O1) * x + O0) @ q
        Y += sig.output_slope[:, 0][None, :, None] * anchor[:, None, 0]
        Y += sig.output_slope[:, 1][None, :, None] * top[:, None, 0]
        return Y + sig.output_anchor_tension[None, :, None] * (self._T0 * anchor[:, None, 1])

    def _top_solution(self, s, R, xi, body_load, dR=None, dxi=None):
        """The body's coordinates ``q`` and the cable's loads ``y(L) = (beta, tau/T0)`` at
        the top per input, from the imbedding at the top (the module docstring's 3x3
        system); with ``dR`` and ``dxi``, their derivatives in s too (else None)."""
        x = s[:, None, None]
        B = (self._M * x + self._C) * x + self._K + 0j
        A = self._top_matrix(B, R)
        rhs = body_load.astype(complex) - B[:, :, [0, 2]] @ xi
        z = _solve(A, rhs, s)  # (beta(L), tau(L)/T0, theta) per input
        q, top = self._coordinates(z, R, xi)
        if dR is None:
            return q, top, None, None
        dB = 2.0 * self._M * x + self._C + 0j
        dA = self._top_matrix(dB, R, dR, B)
        drhs = -(dB[:, :, [0, 2]] @ xi + B[:, :, [0, 2]] @ dxi)
        dz = np.linalg.solve(A, drhs - dA @ z)
        dq, dtop = self._coordinates(dz, R, dxi)
        dq[:, [0, 2]] += (dR @ top)
        return q, top, dq, dtop

    def _top_matrix(self, B, R, dR=None, B0=None):
        """The 3x3 matrix of the top conditions in ``(beta(L), tau(L)/T0, theta)`` from the
        body's ``B`` (or its derivative ``dA`` from ``dB = B``, ``dR`` and ``B0``)."""
        A = np.empty_like(B)
        A[:, :, :2] = B[:, :, [0, 2]] @ R
        A[:, :, 2] = B[:, :, 1]
        if dR is None:  # the cable's pull on the body: T0 beta along n0, tau along t0
            A[:, 0, 0] += self._T0
            A[:, 2, 1] += self._T0
        else:
            A[:, :, :2] += B0[:, :, [0, 2]] @ dR
        return A

    @staticmethod
    def _coordinates(z, R, xi):
        """``q = (zeta_A, theta, u_A)`` and ``y(L)`` from the solution ``z``."""
        top = z[:, :2]
        displacement = R @ top + xi
        return np.stack([displacement[:, 0], z[:, 2], displacement[:, 1]], axis=1), top
