"""Exact frequency responses with named signals, as python-control objects.

The transfer matrix of a plane is the solution of the body end condition with inputs,

    A(s) q = body_load u - e1 T0 (rho_0(s) x_anchor + rho_g(s) . gust),
    A(s)   = M s^2 + C s + K + T0 W(s) e1 e1^T,

where the cable is the body's termination, described at its top port by three functions of s
(:class:`CablePort`): its log-derivative W = y'(L)/y(L) for a fixed anchor (the dynamic
stiffness T0 W), the slope response rho_0 to a unit anchor displacement, and the slope response
rho_g to a unit uniform gust loading the cable through its cross-flow drag. They are exact up to
the cable integration, whose sections are chosen here to meet a tolerance, per band of |s| so
that low frequencies are not integrated as finely as high ones.

The cable is the transfer-matrix chain of tethercs.cable with the gust load carried along: each
section's propagator is the Magnus exponential of the 3x3 augmented system
``(y, y', 1)' = [[A(s), b(s)], [0, 0]] (y, y', 1)``, evaluated with power series in
``delta^2`` (even in delta, so no branch cut) for all sections and frequencies at once. Products
of sections are formed pairwise inside blocks whose growth stays small; across blocks a Riccati
(impedance) recursion carries W and the forced responses, which never subtracts large numbers:
it stays accurate for strongly damped cables where a plain product would cancel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cable import CableChain, altitude_stiffness, section_edges
from .chain_numerics import COSH, LOWEST_BAND, SINHC, band_of, horner, sample_points
from .errors import CaseError, TethercsError
from .junctions import refuse_bodies
from .model import PLANES
from .signals import _system_name
from .validation import MAX_ADAPTIVE_SEGMENTS, check_order, check_segments, check_tolerance

__all__ = ["transfer", "frequency_response", "cable_port", "ExactTransfer", "CablePort"]

_MAX_D = 4.0  # largest |delta^2| of a section evaluated by series (refined otherwise)
_SERIES_TOL = 1e-17  # smallest truncation of the series in delta^2
_MAX_TERMS = COSH.size  # enough for |delta^2| <= _MAX_D at _SERIES_TOL
_BLOCK_GROWTH = 10.0  # e-folds of growth allowed inside a block of sections
_CHUNK = 16384  # points x sections evaluated together (fits the cache)
_BAND = 2.0  # ratio of |s| across a band of frequencies sharing one section count
_QUADRATURE = np.polynomial.legendre.leggauss(24)
_MAX_SEGMENTS = MAX_ADAPTIVE_SEGMENTS  # sections chosen for a tolerance at most
_MAX_REFINED = 65536  # sections at most when a point lies beyond its band's probes
_FFT_FLOOR = 1e-14  # Taylor coefficients below this (relative) are rounding noise
_CHECK = 1e-2  # a band polynomial must reproduce the chain to this fraction of the tolerance
_FINEST_CUT = 512  # sections of the one cut of the line that GradedEdges slices
# points on a band polynomial's circle, tried in turn until the Taylor coefficients' last
# quarter is rounding: the lowest bands' 8 to 11 coefficients need 16
_CIRCLE_SIZES = (16, 32, 64, 128)
_CAUCHY = np.array([1.0, 1j, -1.0, -1j])  # points of the four-point Cauchy derivative



def _terms(d_max, tolerance):
    """Number of series terms for |D| <= d_max (truncation below ``tolerance``)."""
    for k in range(2, _MAX_TERMS):
        if d_max ** k / math.factorial(2 * k) < tolerance:
            return k
    return _MAX_TERMS


@dataclass(frozen=True)
class CablePort:
    """The cable seen from its top, the port where the body terminates it.

    With the attachment displacement ``zeta`` (``zeta_A`` or ``y_A``), the anchor displacement
    ``a`` and the gust components ``g``, the cable's force on the body along the coordinate is
    ``-stiffness zeta + anchor_gain a + gust_gain . g``, and the cable's slope at the anchor is
    ``zeta / top_displacement - anchor_slope a - gust_slope . g``.

    Attributes
    ----------
    stiffness : complex ndarray
        Dynamic stiffness T0 y'(L)/y(L) for a fixed anchor [N/m].
    anchor_gain : complex ndarray
        Force on the body per unit anchor displacement, the top held still [N/m].
    gust_gain : complex ndarray, shape ``s.shape + (k,)``
        Force on the body per unit gust component (u_gust, w_gust; or v_gust), the top held
        still [N s/m].
    top_displacement : complex ndarray
        y(L) of the fixed-anchor solution with unit slope at the anchor [m].
    anchor_slope : complex ndarray
        ``u0(L)/u1(L)`` for the solutions u0 = (1, 0) and u1 = (0, 1) at the anchor: with the
        top held still, the anchor slope changes by ``-anchor_slope`` per unit anchor
        displacement [1/m].
    gust_slope : complex ndarray, shape ``s.shape + (k,)``
        ``y_p(L)/u1(L)`` for the gust-forced solution y_p started at rest: with the top held
        still, the anchor slope changes by ``-gust_slope`` per unit gust component [s/m].
    """

    stiffness: np.ndarray
    anchor_gain: np.ndarray
    gust_gain: np.ndarray
    top_displacement: np.ndarray
    anchor_slope: np.ndarray
    gust_slope: np.ndarray


# --------------------------------------------------------------------------------------------
# The cable: sections, their products, the port quantities
# --------------------------------------------------------------------------------------------

class GradedEdges:
    """The responses' section edges of one line (:func:`tethercs.cable.section_edges`,
    graded) for any section count.

    The edges are a pointwise map of the fractions ``k/n`` of the sections, and for a power
    of two ``n`` these fractions are every ``(N/n)``-th of those of ``N`` sections (exactly,
    in floating point): one cut of ``N`` = :data:`_FINEST_CUT` sections (more than a response
    of this tolerance's usual bands takes, with the search's doubling) serves every such
    count. A cut under a profile costs about 0.2 ms whatever its count (finding the knots,
    grading the first piece), and a response's section search cuts the line a dozen times.
    Other counts are cut directly.
    """

    def __init__(self, line):
        self.line, self._finest = line, None

    def __call__(self, segments):
        if _FINEST_CUT % segments:
            return section_edges(self.line, segments, graded=True)
        if self._finest is None:
            self._finest = section_edges(self.line, _FINEST_CUT, graded=True)
        return self._finest[::_FINEST_CUT // segments]


class _Sections:
    """The s-independent data of a cable cut into equal sections, padded to a power of two.

    Each section's scaled augmented propagator is ``[[E, p], [0, decay]]``: ``E`` has unit
    determinant (the true propagator is ``E / decay``), ``p`` is the forced response of the
    section to the gust load, from a zero state, times ``decay``.
    """

    def __init__(self, line, segments, order, with_gust, edges=None):
        edges = section_edges(line, segments, graded=True) if edges is None else edges
        h, s = sample_points(edges, order)  # on the knots
        T, G, m, c = (np.asarray(a, dtype=float).reshape(s.shape) for a in line.coefficients(s))
        chain = CableChain.from_samples(h, T, G, m, c, order, altitude_stiffness(line, s))
        size = 1 << (segments - 1).bit_length()
        pad = size - segments  # identity sections: zero exponent

        def padded(a, value=0.0):
            return np.concatenate([a, np.full(pad, value)])

        self.segments, self.size, self.order = segments, size, order
        self.alpha2, self.alpha1, self.alpha0 = (padded(chain.alpha2), padded(chain.alpha1),
                                                 padded(chain.alpha0))
        self.beta, self.gamma2, self.gamma1 = (padded(chain.beta), padded(chain.gamma2),
                                               padded(chain.gamma1))
        self.gamma0 = padded(chain.gamma0)
        tau = chain.half_trace
        self.decay = padded(np.exp(-tau), 1.0)
        self.total_decay = float(np.exp(-tau.sum()))
        self.gust = None
        if with_gust:
            self.gust = self._gust_data(line, s, h, T, G, tau, order, pad)

    @staticmethod
    def _gust_data(line, s, h, T, G, tau, order, pad):
        """Forcing vector of each section's Magnus exponent and the series of phi1."""
        load = -np.asarray(line.gust_loads(s), dtype=float) / T  # b = (0, -f/T), (k, n, 2)
        g = G / T
        kappa = math.sqrt(3.0) / 12.0 * h * h if order == 4 else 0.0
        b1, b2 = load[..., 0], load[..., 1]
        # Exponent of (y, y', 1)' = [[A, b], [0, 0]]: h/2 (b1 + b2) + kappa (A2 b1 - A1 b2).
        y0 = kappa * (b1 - b2)
        y1 = 0.5 * h * (b1 + b2) + kappa * (g[:, 0] * b2 - g[:, 1] * b1)
        zeros = np.zeros((load.shape[0], pad))
        y0, y1 = (np.concatenate([a, zeros], axis=1).T for a in (y0, y1))  # (size, k)
        # phi1(tau I + N) e^-tau = a I + b N, a = sum D^k m_2k/(2k)!, b = sum D^k m_2k+1/(2k+1)!
        # with m_j = int_0^1 theta^j exp((theta - 1) tau) dtheta.
        x, w = _QUADRATURE
        theta, w = 0.5 * (x + 1.0), 0.5 * w
        powers = theta[None, :] ** np.arange(2 * _MAX_TERMS)[:, None]  # (2K, Q)
        weights = w[None, :] * np.exp((theta[None, :] - 1.0) * tau[:, None])  # (n, Q)
        moments = weights @ powers.T  # (n, 2K)
        moments = np.concatenate([moments, np.zeros((pad, moments.shape[1]))])  # unforced
        even, odd = moments[:, 0::2] * COSH, moments[:, 1::2] * SINHC
        return y0, y1, np.ascontiguousarray(even.T), np.ascontiguousarray(odd.T)  # (K, size)


def _section_matrices(sec, sigma, tolerance):
    """Scaled augmented propagators of every section at every point.

    Returns
    -------
    E : list of four complex arrays (P, n)
    p : tuple (p0, p1) of complex arrays (P, n, k), or None without gust
    d_max : float
        Largest |delta^2| of a section.
    """
    x = sigma[:, None]
    alpha = sec.alpha2 * x
    alpha += sec.alpha1
    alpha *= x
    alpha += sec.alpha0
    gamma = sec.gamma2 * x
    gamma += sec.gamma1
    gamma *= x
    gamma += sec.gamma0
    D = alpha * alpha
    D += sec.beta * gamma
    d_max = float(np.abs(D).max())
    # Each section's truncation adds up along the chain: keep the sum well below tolerance.
    terms = _terms(min(d_max, _MAX_D), max(_SERIES_TOL, 1e-3 * tolerance / sec.size))
    C = horner(D, COSH[:terms])
    S = horner(D, SINHC[:terms])
    Sa = S * alpha
    E = [C + Sa, S * sec.beta, S * gamma, C - Sa]
    if sec.gust is None:
        return E, None, d_max
    y0, y1, even, odd = sec.gust
    a = horner(D, even[:terms])
    b = horner(D, odd[:terms])
    ba = b * alpha
    apb, amb = a + ba, a - ba
    bb, bg = b * sec.beta, b * gamma
    p0 = apb[..., None] * y0 + bb[..., None] * y1
    p1 = bg[..., None] * y0 + amb[..., None] * y1
    return E, (p0, p1), d_max


def _reduce_blocks(E, p, decay, block):
    """Pairwise products inside blocks of ``block`` consecutive sections (a power of two)."""
    P, n = E[0].shape
    E = [e.reshape(P, n // block, block) for e in E]
    decay = decay.reshape(n // block, block)
    if p is not None:
        k = p[0].shape[-1]
        p = [a.reshape(P, n // block, block, k) for a in p]
    while E[0].shape[-1] > 1:
        lo, hi = [e[..., 0::2] for e in E], [e[..., 1::2] for e in E]
        if p is not None:
            (lp0, lp1), (hp0, hp1) = ([a[..., 0::2, :] for a in p], [a[..., 1::2, :] for a in p])
            d_lo = decay[:, 0::2, None]
            p = [hi[0][..., None] * lp0 + hi[1][..., None] * lp1 + d_lo * hp0,
                 hi[2][..., None] * lp0 + hi[3][..., None] * lp1 + d_lo * hp1]
        E = [hi[0] * lo[0] + hi[1] * lo[2], hi[0] * lo[1] + hi[1] * lo[3],
             hi[2] * lo[0] + hi[3] * lo[2], hi[2] * lo[1] + hi[3] * lo[3]]
        decay = decay[:, 1::2] * decay[:, 0::2]
    E = [e[..., 0] for e in E]
    if p is not None:
        p = [a[..., 0, :] for a in p]
    return E, p, decay[:, 0]


def _port_recursion(E, p, decay):
    """Top-port quantities from block propagators, block by block from the anchor.

    With u1 the solution of unit slope at a fixed anchor, W = u1'/u1; a forced solution y_p
    started at rest is tracked by its residual rho = y_p' - W y_p and chi = y_p/u1, the anchor
    motion's solution u0 = (1, 0) by rho_0 and kappa = u0/u1. Each update only adds terms that
    shrink, so nothing large is ever subtracted.
    """
    B00, B01, B10, B11 = (e[:, 0] for e in E)
    c = decay[0]
    W = B11 / B01
    inv_u1 = c / B01
    rho0 = -1.0 / (c * B01)  # the block has unit determinant
    kappa = B00 / B01
    rho = chi = None
    if p is not None:
        p0, p1 = p[0][:, 0], p[1][:, 0]
        rho = (p1 - W[:, None] * p0) / c
        chi = p0 / B01[:, None]
    for j in range(1, E[0].shape[1]):
        B00, B01, B10, B11 = (e[:, j] for e in E)
        c = decay[j]
        m = B00 + B01 * W
        W_new = (B10 + B11 * W) / m
        inv_u1 = inv_u1 * c / m
        kappa = kappa + B01 * rho0 * inv_u1 / c
        if p is not None:
            p0, p1 = p[0][:, j], p[1][:, j]
            chi = chi + (B01[:, None] * rho + p0) * (inv_u1 / c)[:, None]
            rho = rho / (c * m)[:, None] + (p1 - W_new[:, None] * p0) / c
        rho0 = rho0 / (c * m)
        W = W_new
    return W, rho0, rho, inv_u1, kappa, chi


def _cable_port_values(sec, sigma, tolerance):
    """(W, rho_0, rho_g, 1/u1, kappa, chi) at the points ``sigma`` (1-D), chunked.

    Returns None when a section is too long for its series at some point (refine then).
    """
    out = []
    step = max(1, _CHUNK // sec.size)
    for start in range(0, sigma.size, step):
        part = sigma[start:start + step]
        E, p, d_max = _section_matrices(sec, part, tolerance)
        if d_max > _MAX_D:
            return None
        growth = math.sqrt(d_max) + 1e-300
        block = 1 << max(0, min(int(math.log2(_BLOCK_GROWTH / growth)),
                                sec.size.bit_length() - 1))
        out.append(_port_recursion(*_reduce_blocks(E, p, sec.decay, block)))
    return [None if parts[0] is None else np.concatenate(parts) for parts in zip(*out)]


def _chain_product(sec, sigma, tolerance, max_growth):
    """The whole chain as one block: (E, p) at ``sigma``, or None when it grows by more than
    ``max_growth`` e-folds (a single product would lose accuracy) or a section is too long for
    its series."""
    E, p, d_max = _section_matrices(sec, sigma, tolerance)
    if d_max > _MAX_D:
        return None
    x = sigma[:, None]
    alpha = (sec.alpha2 * x + sec.alpha1) * x + sec.alpha0
    D = alpha * alpha + sec.beta * ((sec.gamma2 * x + sec.gamma1) * x + sec.gamma0)
    if np.sqrt(D).real.sum(axis=1).max() > max_growth:  # e-folds of the growing wave
        return None
    E, p, _ = _reduce_blocks(E, p, sec.decay, sec.size)
    return [e[:, 0] for e in E] + ([] if p is None else [a[:, 0, :] for a in p])


class _BandPolynomial:
    """The chain's product on a disk, as Taylor polynomials in s.

    The entries of the chain product (and its forced responses) are entire functions of s.
    Sampled on the disk's circle, their Taylor coefficients follow from one FFT; inside the
    disk the truncated series reproduces the chain to rounding, times the ratio of the
    functions' size on the circle to their size inside (checked against the chain itself).
    A point then costs a few dozen operations instead of a product over all sections. The
    chain is real on the real axis, so a disk in the upper half-plane also serves its mirror.
    """

    def __init__(self, coefficients, center, radius, k):
        self.coefficients, self.center, self.radius, self.k = coefficients, center, radius, k

    @classmethod
    def build(cls, sec, center, radius, tolerance):
        """The polynomial, or None when the chain is not suited (then evaluate directly)."""
        # Rounding on the circle, times its growth there, must stay far below the tolerance.
        growth = math.log(_CHECK * tolerance / np.finfo(float).eps)
        f = None
        for size in _CIRCLE_SIZES:
            circle = center + radius * np.exp(2j * np.pi * np.arange(size) / size)
            # the circle of half the points is every other point of this one: only the
            # points between them are new
            values = _chain_product(sec, circle if f is None else circle[1::2], tolerance,
                                    growth)
            if values is None:
                return None
            k = values[-1].shape[-1] if len(values) > 4 else 0
            new = np.column_stack([v.reshape(v.shape[0], -1) for v in values])  # (N, F)
            f = new if f is None else np.stack([f, new], axis=1).reshape(size, -1)
            c = np.fft.fft(f, axis=0) / size
            top = np.abs(c).max(axis=0) + 1e-300  # per function: entries differ in units
            relative = np.abs(c) / top
            if relative[3 * size // 4:].max() <= _FFT_FLOOR:  # down to rounding
                break
        else:
            return None
        keep = np.nonzero(relative.max(axis=1) > 0.1 * _FFT_FLOOR)[0]
        poly = cls(c[:keep[-1] + 1].copy(), center, radius, k)
        # The series sums terms as large as the functions on the circle: check inside.
        checks = center + radius * np.array([0.0, 0.5, -0.9j, 0.95j, -0.7 + 0.3j, 0.6 - 0.6j])
        exact = _chain_product(sec, checks, tolerance, growth)
        if exact is None:
            return None
        for a, b in zip(poly.product(checks), exact):
            scale = np.abs(b).max(axis=0) + 1e-300
            if np.max(np.abs(a - b) / scale) > _CHECK * tolerance:
                return None
        return poly

    def covers(self, sigma):
        """Which points lie in the disk or in its mirror image."""
        z = np.where(sigma.imag < 0, sigma.conjugate(), sigma)
        return np.abs(z - self.center) <= self.radius

    def product(self, sigma):
        """(E00, E01, E10, E11[, p0, p1]) of the whole chain at covered points ``sigma``."""
        lower = sigma.imag < 0
        z = np.where(lower, sigma.conjugate(), sigma)
        t = ((z - self.center) / self.radius)[:, None]
        acc = np.empty((sigma.size, self.coefficients.shape[1]), complex)
        acc[...] = self.coefficients[-1]
        for c in self.coefficients[-2::-1]:
            acc *= t
            acc += c
        if lower.any():
            acc[lower] = acc[lower].conjugate()
        E = [acc[:, j] for j in range(4)]
        if not self.k:
            return E
        return E + [acc[:, 4:4 + self.k], acc[:, 4 + self.k:]]


def _ports_from_product(values, decay):
    """Port quantities from the product of the whole chain (one block)."""
    E = [v[:, None] for v in values[:4]]
    p = None if len(values) == 4 else [a[:, None, :] for a in values[4:]]
    return _port_recursion(E, p, np.array([decay]))


# --------------------------------------------------------------------------------------------
# The engine: sections chosen per band of |s|, shared by every selection of signals
# --------------------------------------------------------------------------------------------

class _Engine:
    """The cable of one plane, evaluated at its top port, with sections per band of |s|.

    Each band of |s| (a factor ``_BAND`` wide) gets the fewest sections (a power of two) whose
    port quantities change by less than the tolerance, Richardson-corrected, when the sections
    are halved, at probes on the top of the band (on the imaginary axis and on the stable
    side). Low frequencies thus need few sections and high ones many. Where the chain's
    product is smooth enough over a band, it is replaced by its Taylor polynomials there.
    """

    def __init__(self, line, tension_top, tolerance, segments, order):
        refuse_bodies(getattr(getattr(line, "equilibrium", None), "system", None),
                      "the exact frequency response")
        self.line = line
        self.tension_top = float(tension_top)
        self.tolerance, self.segments, self.order = check_integration(tolerance, segments, order)
        x, w = _QUADRATURE
        s = 0.5 * line.length * (x + 1.0)
        T, _, m, _ = line.coefficients(s)
        travel_time = 0.5 * line.length * float(np.sum(w * np.sqrt(m / T)))
        self.reference = math.pi / travel_time  # the first cable mode: bands start here
        self.bands = {}  # band index -> (segments, estimated error)
        self.sections = {}  # (segments, with_gust) -> _Sections
        self._edges = GradedEdges(line)
        self.polynomials = {}  # band index -> _BandPolynomial or None
        self._probes = {}  # (segments, probes) -> port values at a band's probes
        loads = np.abs(np.asarray(line.gust_loads(s), dtype=float))
        self.gust_count = loads.shape[0]
        # A unit for the gust slope residual: the quasi-static gust load over the tension.
        self._gust_unit = max(0.5 * line.length * float((loads * w).sum(axis=-1).max())
                              / self.tension_top, 1e-300)

    def band_of(self, radius):
        return band_of(radius, self.reference, _BAND)

    def band_segments(self, band):
        """Section count meeting the tolerance at the top of a band (cached)."""
        if band not in self.bands:
            r = self.reference * _BAND ** band
            below = [n for k, (n, _) in self.bands.items() if k < band]
            start = max(below, default=4)  # higher bands never need fewer
            self.bands[band] = band_section_count(self._change, r, start, self.tolerance,
                                                  self.segments, self.order)
        return self.bands[band][0]

    def band_polynomial(self, band):
        """The band's chain as Taylor polynomials on a disk around its stretch of the
        imaginary axis (the whole disk |s| <= r for the lowest band), or None (cached)."""
        if band not in self.polynomials:
            n = self.band_segments(band)
            r = self.reference * _BAND ** band
            center, radius = (0.0, r) if band == LOWEST_BAND else (0.75j * r, 0.3 * r)
            self.polynomials[band] = _BandPolynomial.build(self.chain(n, True), center, radius,
                                                           self.tolerance)
        return self.polynomials[band]

    def _change(self, n, probes):
        """Estimated relative error of n sections: the Richardson-corrected change from n to
        2n of the dynamic stiffness, the anchor transmission and the gust force (infinite when
        the sections are too long for their series)."""
        L = self.line.length
        a, b = (self._probe_values(k, probes) for k in (n, 2 * n))
        if a is None or b is None:
            return math.inf
        floors = (1.0 / L, 1.0 / L, self._gust_unit)
        change = max(float(np.max(np.abs(u - v) / np.maximum(np.abs(v), f)))
                     for u, v, f in zip(a[:3], b[:3], floors))
        return change * 2 ** self.order / (2 ** self.order - 1)

    def _probe_values(self, n, probes):
        """Port values of n sections at a band's probes (cached: the next trial's n is this
        trial's 2n)."""
        key = (n, probes.tobytes())
        if key not in self._probes:
            self._probes[key] = _cable_port_values(self.chain(n, True), probes, self.tolerance)
        return self._probes[key]

    def chain(self, segments, with_gust):
        key = (segments, with_gust)
        if key not in self.sections:
            self.sections[key] = _Sections(self.line, segments, self.order, with_gust,
                                           self._edges(segments))
        return self.sections[key]

    def port_values(self, sigma, with_gust):
        """Cable port quantities at complex points ``sigma`` (1-D), each band on its chain."""
        results = [np.empty(sigma.shape, complex) for _ in range(4)]
        gust = [np.zeros(sigma.shape + (self.gust_count,), complex) for _ in range(2)]

        def store(index, values):
            W, rho0, rho, inv_u1, kappa, chi = values
            for target, value in zip(results, (W, rho0, inv_u1, kappa)):
                target[index] = value
            if with_gust:
                gust[0][index], gust[1][index] = rho, chi

        bands = self.band_of(np.abs(sigma))
        for band in np.unique(bands).tolist():
            index = np.nonzero(bands == band)[0]
            n = self.band_segments(band)
            poly = self.band_polynomial(band)
            if poly is not None:
                inside = poly.covers(sigma[index])
                product = poly.product(sigma[index[inside]])
                decay = self.chain(n, True).total_decay
                store(index[inside], _ports_from_product(
                    product if with_gust else product[:4], decay))
                index = index[~inside]
            if index.size:
                store(index, self._direct(n, sigma[index], with_gust))
        return results[0], results[1], gust[0], results[2], results[3], gust[1]

    def _direct(self, n, sigma, with_gust):
        """Section by section, refined if a point is beyond the band's probes."""
        values = _cable_port_values(self.chain(n, with_gust), sigma, self.tolerance)
        while values is None:
            n *= 2
            if n > _MAX_REFINED:
                raise TethercsError(f"|s| = {np.abs(sigma).max():.4g} rad/s is too high for "
                                    f"the cable integration (more than {_MAX_REFINED} "
                                    "sections); evaluate at lower frequencies")
            values = _cable_port_values(self.chain(n, with_gust), sigma, self.tolerance)
        return values

    @property
    def estimated_error(self):
        """Largest estimated relative error of the cable integration over the bands used."""
        return max((e for _, e in self.bands.values()), default=0.0)


# --------------------------------------------------------------------------------------------
# Public objects
# --------------------------------------------------------------------------------------------

_ARITHMETIC_MESSAGE = (
    "an ExactTransfer is a transcendental transfer matrix that python-control cannot combine "
    "symbolically; take its frequency response, e.g. G.frequency_response(omega) or "
    "tc.frequency_response(sys, omega, plane), and combine that FrequencyResponseData (or use "
    "tc.lumped_ss for a state-space model)")


class ExactTransfer:
    """The exact transfer matrix of one plane, callable at any complex s.

    Build it with :func:`transfer`. Calling it evaluates the transfer matrix; its
    :meth:`frequency_response` gives a plain ``control.FrequencyResponseData`` with the signal
    names. Everything that does not depend on s (equilibrium, linear model, cable sections per
    band of |s|) is computed once and cached.

    Each theory's transfer is a subclass that solves the body's end condition on its own
    cable engine (:class:`PaperTransfer`,
    :class:`tethercs.coupled_response.CoupledTransfer`); the engine gives the integration's
    ``tolerance`` and ``estimated_error``.

    Attributes
    ----------
    plane : str
    name : str
        System name for python-control (no dots).
    input_labels, output_labels : list of str
        Signal names (python-control's attribute names).
    inputs, outputs : tuple of Signal
        The signals with their units and meanings.
    ninputs, noutputs : int
    """

    def __init__(self, engine, plane_model, signals, name):
        self._engine = engine
        self._plane_model = plane_model
        self._signals = signals
        self.plane = plane_model.plane
        self.name = name
        self.inputs = signals.inputs
        self.outputs = signals.outputs
        self.input_labels = list(signals.input_names)
        self.output_labels = list(signals.output_names)
        self.ninputs, self.noutputs = len(self.inputs), len(self.outputs)
        self._M, self._C, self._K = self._body_matrices(plane_model)
        self._T0 = float(plane_model.tension_top)

    @staticmethod
    def _body_matrices(plane_model):
        """The body's M, C, K in the theory's coordinates (the paper's plane matrices)."""
        return tuple(np.asarray(a, float) for a in (plane_model.M, plane_model.C, plane_model.K))

    def __repr__(self):
        return (f"<ExactTransfer {self.name}: {self.plane}, inputs {self.input_labels}, "
                f"outputs {self.output_labels}>")

    @property
    def estimated_error(self):
        """Estimated relative error of the cable integration at the frequencies evaluated."""
        return self._engine.estimated_error

    @property
    def tolerance(self):
        return self._engine.tolerance

    def select(self, inputs=None, outputs=None):
        """The transfer matrix from some inputs to some outputs (sharing the caches)."""
        return type(self)(self._engine, self._plane_model,
                          self._signals.select(inputs, outputs), self.name)

    def _evaluate(self, s):
        """The transfer matrix at the points ``s`` (1-D): shape (P, noutputs, ninputs)."""
        raise NotImplementedError

    def _evaluate_derivative(self, s, radius):
        """The transfer matrix and its derivative in s at the points ``s`` (1-D), each of
        shape (P, noutputs, ninputs): here by the four-point Cauchy formula on circles of the
        radii ``radius`` (no pole on or inside them; error of order (radius/distance)^4), four
        more evaluations a point. A theory whose integration carries the derivative
        overrides it."""
        ring = self._evaluate((s[:, None] + radius[:, None] * _CAUCHY).ravel())
        ring = ring.reshape((s.size, 4) + ring.shape[1:])
        slope = np.einsum("pkij,k->pij", ring, 1.0 / _CAUCHY) / (4.0 * radius[:, None, None])
        return self._evaluate(s), slope

    def __call__(self, s, squeeze=None):
        """The transfer matrix at complex ``s`` [rad/s].

        Parameters
        ----------
        s : complex array_like
            Any shape.
        squeeze : bool, optional
            As in python-control: by default a single-input, single-output system returns
            an array of the shape of ``s``.

        Returns
        -------
        complex ndarray, shape ``(noutputs, ninputs) + s.shape``
        """
        s = np.asarray(s, dtype=complex)
        if not np.all(np.isfinite(s)):
            raise CaseError("s", s, "finite complex frequencies [rad/s]")
        H = self._evaluate(s.ravel())  # (P, n_out, n_in)
        out = np.moveaxis(H, 0, -1).reshape((self.noutputs, self.ninputs) + s.shape)
        if squeeze or (squeeze is None and self.ninputs == self.noutputs == 1):
            out = out.reshape(s.shape) if self.ninputs == self.noutputs == 1 else out.squeeze()
        return out

    def frequency_response(self, omega, *, name=None):
        """The exact frequency response on the frequencies ``omega``.

        Parameters
        ----------
        omega : array_like
            Frequencies [rad/s], finite and >= 0.
        name : str, optional
            System name (default: this transfer's name).

        Returns
        -------
        control.FrequencyResponseData
            Response of shape (noutputs, ninputs, len(omega)), with the signal names.
        """
        import control

        omega = _check_omega(omega)
        H = self._evaluate(1j * omega)
        return control.FrequencyResponseData(
            np.moveaxis(H, 0, -1), omega, inputs=self.input_labels, outputs=self.output_labels,
            name=self.name if name is None else _system_name(name))

    def _unsupported(self, *args, **kwargs):
        raise TypeError(_ARITHMETIC_MESSAGE)

    __array_ufunc__ = _unsupported  # numpy must not broadcast over this object either

    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = _unsupported
    __truediv__ = __rtruediv__ = __matmul__ = __rmatmul__ = __neg__ = __pow__ = _unsupported


class PaperTransfer(ExactTransfer):
    """The exact transfer of a plane in the paper's theory: the body terminated by the
    cable's three port functions (:class:`CablePort`)."""

    def cable_port(self, s):
        """The cable's port quantities at complex ``s`` [rad/s] (any shape); see
        :func:`cable_port`.

        Returns
        -------
        CablePort
        """
        return _port(self._engine, s)

    def _evaluate(self, s):
        sig = self._signals
        with_gust = sig.has_gust
        W, rho0, rho, inv_u1, kappa, chi = self._engine.port_values(s, with_gust)
        T0 = self._T0
        # Cable slope residual at the top per unit input, beyond W times the top displacement.
        top = rho0[:, None] * sig.anchor
        if with_gust:
            top = top + rho @ sig.gust
        x = s[:, None, None]
        A = (self._M * x + self._C) * x + self._K + 0j
        A[:, 0, 0] += T0 * W
        rhs = np.broadcast_to(sig.body_load.astype(complex), (s.size,) + sig.body_load.shape)
        rhs = rhs + winch_terms(sig.winch_load, sig.winch, s)  # the body moved along the cable
        rhs[:, 0, :] -= T0 * top
        q = _solve(A, rhs, s)  # (P, n, n_in)
        q0 = q[:, 0, :]
        slope_top = W[:, None] * q0 + top
        slope_anchor = inv_u1[:, None] * q0 - kappa[:, None] * sig.anchor
        if with_gust:
            slope_anchor = slope_anchor - chi @ sig.gust
        return _outputs(sig, s, q, slope_anchor, slope_top) + winch_terms(sig.winch_output,
                                                                          sig.winch, s)


def winch_terms(coefficients, winch, s):
    """``(P0 + P1 s + P2 s^2) winch`` at the points ``s``: shape (P, rows, n_in), for the
    coefficients (3, rows) of :class:`tethercs.linear.PlaneSignals`' winch maps."""
    x = s[:, None, None]
    P0, P1, P2 = (np.asarray(c)[:, None] * winch for c in coefficients)
    return ((P2 * x + P1) * x + P0).astype(complex)


def _solve(A, rhs, s):
    """Batched solve; a singular A (s on a characteristic root) is a clear error."""
    try:
        return np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        bad = s[np.linalg.matrix_rank(A) < A.shape[-1]]
        where = f" at s = {bad[0]:.6g} rad/s" if bad.size else ""
        raise TethercsError(f"the transfer matrix has a pole{where}: a characteristic root "
                            "of the system (e.g. a free yaw or roll at s = 0); evaluate at "
                            "other frequencies") from None


def _port(engine, s):
    s = np.asarray(s, dtype=complex)
    if not np.all(np.isfinite(s)):
        raise CaseError("s", s, "finite complex frequencies [rad/s]")
    W, rho0, rho, inv_u1, kappa, chi = engine.port_values(s.ravel(), True)
    T0 = engine.tension_top
    shape, gshape = s.shape, s.shape + (rho.shape[-1],)
    with np.errstate(divide="ignore", invalid="ignore"):
        top = 1.0 / inv_u1
    return CablePort(stiffness=(T0 * W).reshape(shape), anchor_gain=(-T0 * rho0).reshape(shape),
                     gust_gain=(-T0 * rho).reshape(gshape), top_displacement=top.reshape(shape),
                     anchor_slope=kappa.reshape(shape), gust_slope=chi.reshape(gshape))


def cable_port(line, s, *, tolerance=1e-8, segments=None, order=4):
    """The port quantities of a cable line at its top, at complex ``s``.

    Parameters
    ----------
    line : tethercs.linear.CableLine
        Or any object with ``length``, ``tension_top``, ``coefficients(s) -> (T, G, m, c)``
        and ``gust_loads(s) -> (k, ...)``.
    s : complex array_like
        Laplace variable [rad/s], any shape.
    tolerance : float
        Relative accuracy of the cable integration.
    segments : int, optional
        Fixed number of sections instead.
    order : {2, 4}
        Magnus order of the sections.

    Returns
    -------
    CablePort
    """
    return _port(_Engine(line, line.tension_top, tolerance, segments, order), s)


def _check_omega(omega):
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise CaseError("omega", omega, "frequencies in rad/s (a 1-D array of numbers)") from None
    w = np.atleast_1d(w)
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise CaseError("omega", omega, "a non-empty 1-D array of finite frequencies >= 0 "
                        "[rad/s]")
    return w


def _omega_and_plane(omega, plane):
    """(omega, plane) from either order of the two positional arguments."""
    if not isinstance(omega, str):
        return omega, plane
    if omega not in PLANES:
        raise CaseError("omega", omega, "frequencies in rad/s, or a plane name "
                        "('longitudinal', 'lateral') followed by the frequencies")
    if plane is None or isinstance(plane, str):
        raise CaseError("omega", plane, f"frequencies in rad/s after the plane {omega!r}: "
                        f"frequency_response(sys, omega, {omega!r}) or "
                        f"frequency_response(sys, {omega!r}, omega)")
    return plane, omega


def _linear_model(sys):
    from .linear import LinearModel, linearize

    return sys if isinstance(sys, LinearModel) else linearize(sys)


def paper_transfer(model, plane, inputs, outputs, tolerance, segments, order, name):
    """The exact transfer of a plane in the paper's theory (its cable port engine)."""
    pm = model.plane(plane)
    engine = _Engine(pm.cable, pm.tension_top, tolerance, segments, order)
    signals = model.signals(plane).select(inputs, outputs)
    return PaperTransfer(engine, pm, signals, name)


def check_integration(tolerance, segments, order):
    """The cable integration's options, checked: (tolerance, segments or None, order)."""
    order = check_order(order)
    return check_tolerance(tolerance), check_segments(segments), order


def band_section_count(change, radius, start, tolerance, fixed=None, order=4):
    """(sections, estimated error) for a band of radius ``radius``: from ``start`` sections
    (a power of two), increased until ``change(n, probes)`` (the Richardson-corrected change
    from n to 2n at the band's top, on the axis and off it) meets the tolerance; ``fixed``
    sections if given. Each increase goes to the power of two the error's convergence as
    ``n^-order`` predicts, at least a doubling; where that overshoots (the error at few
    sections not yet in its asymptotic range) the halved counts above the last failure are
    tried back, each cheap (its 2n is the count just tried): for an error that falls with n
    the result is the count doubling would reach, in fewer trials."""
    probes = np.array([1j * radius, radius * (-0.6 + 0.8j)])
    n, failed = fixed or start, start // 2  # never below the start
    while True:
        error = change(n, probes)
        if fixed or error <= tolerance or 2 * n > _MAX_SEGMENTS:
            break
        n, failed = _predicted_count(n, error, tolerance, order), n
    while not fixed and error <= tolerance and n // 2 > failed:
        below = change(n // 2, probes)
        if below > tolerance:
            break
        n, error = n // 2, below
    return n, error


def _predicted_count(n, error, tolerance, order):
    """The fewest sections, a power of two from 2n to the largest count, at which an error of
    ``error`` at n sections, falling as ``n^-order``, meets the tolerance (2n when it is not
    finite)."""
    if not math.isfinite(error):
        return 2 * n
    wanted = n * (error / tolerance) ** (1.0 / order)
    return min(max(2 * n, 1 << math.ceil(math.log2(wanted))), _MAX_SEGMENTS)


def _outputs(sig, s, q, slope_anchor, slope_top):
    """The transfer matrix from the body coordinates ``q`` (per input) and the cable's slopes
    at the anchor and the top, by the plane's output maps; an error where it is not finite."""
    x = s[:, None, None]
    O0, O1, O2 = sig.output_state
    Y = ((O2 * x + O1) * x + O0) @ q
    Y += sig.output_slope[:, 0][None, :, None] * slope_anchor[:, None, :]
    Y += sig.output_slope[:, 1][None, :, None] * slope_top[:, None, :]
    Y += sig.output_input
    return check_finite(Y, s)


def check_finite(Y, s):
    """``Y`` (a transfer matrix per point of ``s``), or an error where it is not finite."""
    if not np.all(np.isfinite(Y)):
        bad = s[~np.isfinite(Y).all(axis=(1, 2))][0]
        raise TethercsError(f"the transfer matrix is not finite at s = {bad:.6g} rad/s: "
                            "a characteristic root or an undamped cable resonance sits "
                            "there; evaluate at other frequencies")
    return Y


# The entry points that choose a theory live above the theories (tethercs.entry_points).
_MOVED = {name: "entry_points" for name in ('transfer', 'frequency_response')}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(f"{__package__}.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
