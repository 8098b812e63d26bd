"""Compiled kernels of the chain recurrences (optional: ``pip install tethercs[fast]``).

With numba installed, the paper's chain (:class:`tethercs.cable.CableChain`) is marched by a
compiled loop: sections outer, points inner, real and imaginary parts in separate arrays, so
that the common case (every section short against the wavelength: the cosh and sinhc series)
runs as one vectorised loop over the points; the coupled chain
(:class:`tethercs.coupled.CoupledChain`) by its series march over groups of sections, blocks of
points innermost. A chain with bodies along the cable
(:class:`tethercs.junctions.JunctionChain`, the coupled
:class:`tethercs.coupled_junctions.CoupledJunctionChain`) runs on the same loops piece by piece,
each junction's transfer applied between pieces. Without numba the numpy paths of
:mod:`tethercs.cable` serve, with the same numbers to rounding
(``tests/test_chain_kernels.py``); ``TETHERCS_COMPILED=0`` in the environment chooses them
with numba installed.

Numba compiles on the first call of a session (about 2 s; cached on disk afterwards, where
the package's ``__pycache__`` or numba's cache directory is writable).
"""

from __future__ import annotations

import importlib.util
import math
import os

import numpy as np

from .chain_numerics import _SERIES_GROWTH, COSH, DSINHC, SINHC

__all__ = ["AVAILABLE", "ready", "paper_top_state", "paper_point", "coupled_series",
           "section_series", "series_product", "majorant_bounds",
           "junction_top_state", "junction_point", "coupled_junction_series",
           "coupled_junction_point"]

AVAILABLE = (importlib.util.find_spec("numba") is not None
             and os.environ.get("TETHERCS_COMPILED", "1") != "0")
if AVAILABLE:  # imported with this module only (the chains import it when first used)
    import numba
else:
    numba = None
_BLOCK = 256  # points marched together: their state and temporaries stay in the L1 cache
_TERMS = 8  # series terms in D = delta^2: to rounding for |D| <= 1/2 (as tethercs.cable)
_SMALL = 0.25  # |D|^2 at most this: series (|D| <= 1/2)


def _jit(function=None, inline=False):
    if function is None:
        return lambda f: _jit(f, inline)
    if numba is None:  # pragma: no cover
        return function
    return numba.njit(cache=True, fastmath={"contract"}, error_model="numpy",
                      inline="always" if inline else "never")(function)


def paper_top_state(chain, sigma, derivative):
    """:meth:`tethercs.cable.CableChain.top_state` on the compiled kernel.

    Parameters
    ----------
    chain : CableChain
    sigma : complex ndarray, 1-D
    derivative : bool

    Returns
    -------
    y, dy_ds, dy_dsigma, d2y_ds_dsigma, log_scale : ndarrays of the shape of sigma (the
    derivatives None without ``derivative``), scaled as the numpy paths scale them.
    """
    sigma = np.asarray(sigma, dtype=complex)
    out = np.empty((9, sigma.size))
    if sigma.size == 1:
        x = complex(sigma[0])
        _paper_march(_columns(chain), np.array([x.real]), np.array([x.imag]), derivative, out)
    else:  # blocks of similar |sigma|: a block of short sections runs vectorised
        order = np.argsort(np.abs(sigma), kind="stable")
        z = sigma[order]
        _paper_march(_columns(chain), z.real.copy(), z.imag.copy(), bool(derivative), out)
        out[:, order] = out.copy()
    y, p = out[0] + 1j * out[1], out[2] + 1j * out[3]
    if not derivative:
        return y, p, None, None, out[8]
    return y, p, out[4] + 1j * out[5], out[6] + 1j * out[7], out[8]


def paper_point(chain, x, derivative=True):
    """:func:`paper_top_state` at one complex point, as Python numbers (Newton steps)."""
    yr, yi, pr, pi, dyr, dyi, dpr, dpi, log = _paper_point(_columns(chain), x.real, x.imag,
                                                           derivative)
    return complex(yr, yi), complex(pr, pi), complex(dyr, dyi), complex(dpr, dpi), log


def ready():
    """One call of a kernel on a one-section chain: numba sets up its compiler (or loads the
    kernels from its cache) here, where a failure can still be caught."""
    _paper_point(np.zeros((8, 1)), 0.0, 1.0, True)


def _columns(chain):
    """The chain's per-section coefficients as one (8, n) array (cached on the chain)."""
    cached = chain.__dict__.get("_kernel_columns")
    if cached is None:
        cached = np.ascontiguousarray(np.array([
            chain.alpha2, chain.alpha1, chain.alpha0, chain.beta, chain.gamma2, chain.gamma1,
            chain.gamma0, chain.half_trace], dtype=float))
        object.__setattr__(chain, "_kernel_columns", cached)
    return cached


_C = tuple(float(c) for c in COSH[:_TERMS])
_S = tuple(float(c) for c in SINHC[:_TERMS])
_DS = tuple(float(c) for c in DSINHC[:_TERMS])


@_jit(inline=True)
def _series(dr, di, coefficients):
    """sum_k c_k D^k for complex D = dr + i di (Horner, real coefficients)."""
    n = len(coefficients)
    ar, ai = coefficients[n - 1], 0.0
    for k in range(n - 2, -1, -1):
        ar, ai = ar * dr - ai * di + coefficients[k], ar * di + ai * dr
    return ar, ai


@_jit
def _exponential(dr, di):
    """cosh(delta), sinhc(delta), d sinhc/dD times exp(-Re delta), and Re delta, for a
    section too long for the series (delta = sqrt(D), Re delta >= 0)."""
    D = complex(dr, di)
    delta = np.sqrt(D)  # principal branch: Re >= 0
    rot = complex(math.cos(delta.imag), math.sin(delta.imag))
    decay = math.exp(-2.0 * delta.real) * rot.conjugate()
    C = 0.5 * (rot + decay)
    S = (rot - decay) / (2.0 * delta)
    S2 = (C - S) / (2.0 * D)
    return C, S, S2, delta.real


@_jit
def _paper_march(cols, xr, xi, derivative, out):
    n, P = cols.shape[1], xr.size
    st = np.zeros((8, _BLOCK))  # per point: y, p, dy, dp (re, im)
    ex = np.empty((6, _BLOCK))  # per point: the section's alpha, gamma and D (re, im)
    log = np.zeros(_BLOCK)
    for b0 in range(0, P, _BLOCK):
        m = min(_BLOCK, P - b0)
        bx, bw = xr[b0:b0 + m], xi[b0:b0 + m]
        st[:, :m] = 0.0
        st[2, :m] = 1.0  # y(0) = 0, y'(0) = 1
        log[:m] = 0.0
        for i in range(n):
            # the coefficients as scalars: loaded once, not again after every store
            c = (cols[0, i], cols[1, i], cols[2, i], cols[3, i], cols[4, i], cols[5, i],
                 cols[6, i], cols[7, i])
            if not _exponents(bx, bw, c, m, ex):
                for k in range(m):
                    log[k] += _section(bx[k], bw[k], c, derivative, st, k)
            elif derivative:  # the common case: one vectorised loop
                for k in range(m):
                    _short_step(bx[k], bw[k], c, True, st, k, ex)
            else:
                for k in range(m):
                    _short_step(bx[k], bw[k], c, False, st, k, ex)
            for k in range(m):
                log[k] += c[7]
            if i % 8 == 7 or i == n - 1:  # renormalise now and then, as the numpy march
                _renormalise(st, log, m)
        out[:8, b0:b0 + m] = st[:, :m]
        out[8, b0:b0 + m] = log[:m]


@_jit
def _paper_point(cols, x, w, derivative):
    st = np.zeros((8, 1))
    st[2, 0] = 1.0
    log = np.zeros(1)
    n = cols.shape[1]
    for i in range(n):
        c = (cols[0, i], cols[1, i], cols[2, i], cols[3, i], cols[4, i], cols[5, i],
             cols[6, i], cols[7, i])
        log[0] += _section(x, w, c, derivative, st, 0) + c[7]
        if i % 8 == 7 or i == n - 1:
            _renormalise(st, log, 1)
    return (st[0, 0], st[1, 0], st[2, 0], st[3, 0], st[4, 0], st[5, 0], st[6, 0], st[7, 0],
            log[0])


# --------------------------------------------------------------------------------------------
# The paper's chain with junctions: pieces marched by the same sections, junctions between
# --------------------------------------------------------------------------------------------

def junction_top_state(chain, sigma, derivative):
    """:meth:`tethercs.junctions.JunctionChain.top_state` on the compiled kernel: every piece
    marched as :func:`paper_top_state` marches a plain chain, each junction's transfer
    ``v+ = P v-`` (evaluated by the junction, in numpy) applied between pieces.

    Parameters
    ----------
    chain : JunctionChain
    sigma : complex ndarray, 1-D
    derivative : bool

    Returns
    -------
    As :func:`paper_top_state`.
    """
    sigma = np.asarray(sigma, dtype=complex)
    if sigma.size == 1:
        y, p, dy, dp, log = junction_point(chain, complex(sigma[0]))
        out = [np.array([v]) for v in (y, p, dy, dp, log)]
        if not derivative:
            out[2] = out[3] = None
        return tuple(out)
    cols, ends = _joined_columns(chain)
    P = sigma.size
    order = np.argsort(np.abs(sigma), kind="stable")  # blocks of similar |sigma|
    z = sigma[order]
    coefficients = _paper_polynomials(chain)
    if coefficients is not None:  # the junctions' polynomials evaluated in the kernel
        J = np.empty((16, 0, P))
    else:
        coefficients = np.empty((0, 1, 2, 2))
        J = np.empty((16, len(chain.junctions), P))
        for j, junction in enumerate(chain.junctions):
            values, slopes = junction.transfer(z, derivative)
            entries = values + (slopes if derivative else (0.0,) * 4)
            for e, v in enumerate(entries):
                v = np.broadcast_to(np.asarray(v, dtype=complex), z.shape)
                J[2 * e, j], J[2 * e + 1, j] = v.real, v.imag
    out = np.empty((9, P))
    _paper_joined(cols, ends, coefficients, J, z.real.copy(), z.imag.copy(), bool(derivative),
                  out)
    out[:, order] = out.copy()
    y, p = out[0] + 1j * out[1], out[2] + 1j * out[3]
    if not derivative:
        return y, p, None, None, out[8]
    return y, p, out[4] + 1j * out[5], out[6] + 1j * out[7], out[8]


def junction_point(chain, x):
    """:func:`junction_top_state` at one complex point with its derivative, as Python numbers
    (Newton steps): where every junction is a polynomial, one kernel call on plain numbers
    (each junction from its coefficients), else each junction's transfer passed in."""
    cols, ends = _joined_columns(chain)
    coefficients = _paper_polynomials(chain)
    if coefficients is not None:
        yr, yi, pr, pi, dyr, dyi, dpr, dpi, log = _paper_joined_point(cols, ends, coefficients,
                                                                      x.real, x.imag)
        return complex(yr, yi), complex(pr, pi), complex(dyr, dyi), complex(dpr, dpi), log
    values = []
    for junction in chain.junctions:
        P, dP = junction.transfer_at(x)
        for v in P + dP:
            values += (v.real, v.imag)
    J = np.array(values).reshape(-1, 16).T.copy().reshape(16, -1, 1)
    out = np.empty((9, 1))
    _paper_joined(cols, ends, np.empty((0, 1, 2, 2)), J, np.array([x.real]),
                  np.array([x.imag]), True, out)
    yr, yi, pr, pi, dyr, dyi, dpr, dpi, log = out[:, 0].tolist()
    return complex(yr, yi), complex(pr, pi), complex(dyr, dyi), complex(dpr, dpi), log


def _paper_polynomials(chain):
    """Each junction's ``sum_k sigma^k P_k`` as its coefficients (joints, degree + 1, 2, 2),
    padded to the highest degree, or None where a junction has none (cached)."""
    if "_kernel_polynomials" not in chain.__dict__:
        found = [getattr(j, "polynomial", None) for j in chain.junctions]
        table = None
        if all(P is not None for P in found):
            table = np.zeros((len(found), max(P.shape[0] for P in found), 2, 2))
            for j, P in enumerate(found):
                table[j, :P.shape[0]] = P
        chain.__dict__["_kernel_polynomials"] = table
    return chain.__dict__["_kernel_polynomials"]


@_jit
def _paper_joined_point(cols, ends, coefficients, x, w):
    """:func:`_paper_joined` at one point with polynomial junctions, on plain numbers: each
    piece as :func:`_paper_point` marches a chain, each junction's transfer (and its
    derivative) between the pieces."""
    st = np.zeros((8, 1))
    st[2, 0] = 1.0
    log = np.zeros(1)
    first = 0
    for piece in range(ends.size):
        last = ends[piece]
        for i in range(first, last):
            c = (cols[0, i], cols[1, i], cols[2, i], cols[3, i], cols[4, i], cols[5, i],
                 cols[6, i], cols[7, i])
            log[0] += _section(x, w, c, True, st, 0) + c[7]
            if (i - first) % 8 == 7 or i == last - 1:
                _renormalise(st, log, 1)
        if piece < coefficients.shape[0]:
            _polynomial_junction(coefficients, piece, x, w, True, st, 0)
            _renormalise(st, log, 1)
        first = last
    return (st[0, 0], st[1, 0], st[2, 0], st[3, 0], st[4, 0], st[5, 0], st[6, 0], st[7, 0],
            log[0])


@_jit(inline=True)
def _polynomial_junction(coefficients, j, x, w, derivative, st, k):
    """Point k's state through junction j, ``v+ = P v-`` and ``dv+ = dP v- + P dv-``, with
    ``P = sum_d sigma^d P_d`` from its coefficients (Horner's rule)."""
    s = complex(x, w)
    top = coefficients.shape[1] - 1
    a, b = complex(coefficients[j, top, 0, 0]), complex(coefficients[j, top, 0, 1])
    c, d = complex(coefficients[j, top, 1, 0]), complex(coefficients[j, top, 1, 1])
    da, db, dc, dd = 0j, 0j, 0j, 0j
    for n in range(top - 1, -1, -1):
        da, db, dc, dd = da * s + a, db * s + b, dc * s + c, dd * s + d
        a, b = a * s + coefficients[j, n, 0, 0], b * s + coefficients[j, n, 0, 1]
        c, d = c * s + coefficients[j, n, 1, 0], d * s + coefficients[j, n, 1, 1]
    y, p = complex(st[0, k], st[1, k]), complex(st[2, k], st[3, k])
    if derivative:
        dy, dp = complex(st[4, k], st[5, k]), complex(st[6, k], st[7, k])
        u = da * y + db * p + a * dy + b * dp
        v = dc * y + dd * p + c * dy + d * dp
        st[4, k], st[5, k], st[6, k], st[7, k] = u.real, u.imag, v.real, v.imag
    u, v = a * y + b * p, c * y + d * p
    st[0, k], st[1, k], st[2, k], st[3, k] = u.real, u.imag, v.real, v.imag


def _joined_columns(chain):
    """The pieces' coefficients side by side, (8, n), and each piece's end (cached)."""
    cached = chain.__dict__.get("_kernel_joined")
    if cached is None:
        parts = [_columns(piece) for piece in chain.pieces]
        cached = (np.ascontiguousarray(np.concatenate(parts, axis=1)),
                  np.cumsum([p.shape[1] for p in parts]).astype(np.int64))
        chain.__dict__["_kernel_joined"] = cached
    return cached


@_jit
def _paper_joined(cols, ends, coefficients, J, xr, xi, derivative, out):
    """The pieces marched as :func:`_paper_march`, each junction between them from its
    polynomial (:func:`_paper_polynomials`) or else from its values ``J``."""
    P = xr.size
    joints = max(coefficients.shape[0], J.shape[1])
    st = np.zeros((8, _BLOCK))
    log = np.zeros(_BLOCK)
    for b0 in range(0, P, _BLOCK):
        m = min(_BLOCK, P - b0)
        bx, bw = xr[b0:b0 + m], xi[b0:b0 + m]
        st[:, :m] = 0.0
        st[2, :m] = 1.0
        log[:m] = 0.0
        first = 0
        for piece in range(ends.size):
            last = ends[piece]
            for i in range(first, last):
                c = (cols[0, i], cols[1, i], cols[2, i], cols[3, i], cols[4, i], cols[5, i],
                     cols[6, i], cols[7, i])
                if not _all_short(bx, bw, c, m):
                    for k in range(m):
                        log[k] += _section(bx[k], bw[k], c, derivative, st, k)
                elif derivative:
                    for k in range(m):
                        _short_section(bx[k], bw[k], c, True, st, k)
                else:
                    for k in range(m):
                        _short_section(bx[k], bw[k], c, False, st, k)
                for k in range(m):
                    log[k] += c[7]
                if (i - first) % 8 == 7 or i == last - 1:
                    _renormalise(st, log, m)
            if piece < joints:
                for k in range(m):
                    if coefficients.shape[0]:
                        _polynomial_junction(coefficients, piece, bx[k], bw[k], derivative,
                                             st, k)
                    else:
                        _junction(J, piece, b0 + k, derivative, st, k)
                _renormalise(st, log, m)
            first = last
        out[:8, b0:b0 + m] = st[:, :m]
        out[8, b0:b0 + m] = log[:m]


@_jit(inline=True)
def _junction(J, j, g, derivative, st, k):
    """Point k's state through junction j (its values at point g): v+ = P v-,
    dv+ = dP v- + P dv-."""
    a = complex(J[0, j, g], J[1, j, g])
    b = complex(J[2, j, g], J[3, j, g])
    c = complex(J[4, j, g], J[5, j, g])
    d = complex(J[6, j, g], J[7, j, g])
    y, p = complex(st[0, k], st[1, k]), complex(st[2, k], st[3, k])
    if derivative:
        da = complex(J[8, j, g], J[9, j, g])
        db = complex(J[10, j, g], J[11, j, g])
        dc = complex(J[12, j, g], J[13, j, g])
        dd = complex(J[14, j, g], J[15, j, g])
        dy, dp = complex(st[4, k], st[5, k]), complex(st[6, k], st[7, k])
        u = da * y + db * p + a * dy + b * dp
        v = dc * y + dd * p + c * dy + d * dp
        st[4, k], st[5, k], st[6, k], st[7, k] = u.real, u.imag, v.real, v.imag
    u, v = a * y + b * p, c * y + d * p
    st[0, k], st[1, k], st[2, k], st[3, k] = u.real, u.imag, v.real, v.imag


@_jit(inline=True)
def _exponent(x, w, c):
    """alpha, gamma (re, im) and D = alpha^2 + beta gamma of section c at sigma = x + i w."""
    x2r, x2i = x * x - w * w, 2.0 * x * w
    ar, ai = c[0] * x2r + c[1] * x + c[2], c[0] * x2i + c[1] * w
    gr, gi = c[4] * x2r + c[5] * x + c[6], c[4] * x2i + c[5] * w
    return ar, ai, gr, gi, ar * ar - ai * ai + c[3] * gr, 2.0 * ar * ai + c[3] * gi


@_jit
def _all_short(bx, bw, c, m):
    """Whether every point's |D| is at most 1/2 in this section (series everywhere)."""
    long = 0
    for k in range(m):
        _, _, _, _, dr, di = _exponent(bx[k], bw[k], c)
        long += dr * dr + di * di > _SMALL
    return long == 0


@_jit
def _exponents(bx, bw, c, m, ex):
    """:func:`_all_short`, keeping each point's exponent in ``ex`` for :func:`_short_step`
    (computed once per point and section)."""
    long = 0
    for k in range(m):
        ar, ai, gr, gi, dr, di = _exponent(bx[k], bw[k], c)
        ex[0, k], ex[1, k], ex[2, k], ex[3, k], ex[4, k], ex[5, k] = ar, ai, gr, gi, dr, di
        long += dr * dr + di * di > _SMALL
    return long == 0


@_jit(inline=True)
def _short_step(x, w, c, derivative, st, k, ex):
    """:func:`_short_section` on the exponent :func:`_exponents` kept."""
    ar, ai, gr, gi, dr, di = ex[0, k], ex[1, k], ex[2, k], ex[3, k], ex[4, k], ex[5, k]
    cr, ci = _series(dr, di, _C)
    sr, si = _series(dr, di, _S)
    s2r, s2i = _series(dr, di, _DS) if derivative else (0.0, 0.0)
    _apply(x, w, c, derivative, st, k, ar, ai, gr, gi, cr, ci, sr, si, s2r, s2i)


@_jit(inline=True)
def _short_section(x, w, c, derivative, st, k):
    """A section short against the wavelength at point k: series, no branch."""
    ar, ai, gr, gi, dr, di = _exponent(x, w, c)
    cr, ci = _series(dr, di, _C)
    sr, si = _series(dr, di, _S)
    s2r, s2i = _series(dr, di, _DS) if derivative else (0.0, 0.0)
    _apply(x, w, c, derivative, st, k, ar, ai, gr, gi, cr, ci, sr, si, s2r, s2i)


@_jit
def _section(x, w, c, derivative, st, k):
    """Any section at point k; returns the logarithm of the factor divided out."""
    ar, ai, gr, gi, dr, di = _exponent(x, w, c)
    if dr * dr + di * di <= _SMALL:
        cr, ci = _series(dr, di, _C)
        sr, si = _series(dr, di, _S)
        s2r, s2i = _series(dr, di, _DS)
        growth = 0.0
    else:
        C, S, S2, growth = _exponential(dr, di)
        cr, ci, sr, si, s2r, s2i = C.real, C.imag, S.real, S.imag, S2.real, S2.imag
    _apply(x, w, c, derivative, st, k, ar, ai, gr, gi, cr, ci, sr, si, s2r, s2i)
    return growth


@_jit(inline=True)
def _apply(x, w, c, derivative, st, k, ar, ai, gr, gi, cr, ci, sr, si, s2r, s2i):
    """Point k's state times the section's propagator (and its derivative)."""
    beta = c[3]
    sar, sai = sr * ar - si * ai, sr * ai + si * ar
    sgr, sgi = sr * gr - si * gi, sr * gi + si * gr
    e00r, e00i, e11r, e11i = cr + sar, ci + sai, cr - sar, ci - sai
    e01r, e01i = sr * beta, si * beta
    yr, yi, pr, pi = st[0, k], st[1, k], st[2, k], st[3, k]
    if derivative:
        # dE = S2 dD N + S dN + S dD / 2 I, dD = 2 alpha d_alpha + beta d_gamma
        dar, dai = 2.0 * c[0] * x + c[1], 2.0 * c[0] * w
        dgr, dgi = 2.0 * c[4] * x + c[5], 2.0 * c[4] * w
        ddr = 2.0 * (ar * dar - ai * dai) + beta * dgr
        ddi = 2.0 * (ar * dai + ai * dar) + beta * dgi
        hr, hi = 0.5 * (sr * ddr - si * ddi), 0.5 * (sr * ddi + si * ddr)
        tr, ti = s2r * ddr - s2i * ddi, s2r * ddi + s2i * ddr  # S2 dD
        u00r = hr + (tr * ar - ti * ai) + (sr * dar - si * dai)
        u00i = hi + (tr * ai + ti * ar) + (sr * dai + si * dar)
        u11r, u11i = 2.0 * hr - u00r, 2.0 * hi - u00i
        u01r, u01i = tr * beta, ti * beta
        u10r = (tr * gr - ti * gi) + (sr * dgr - si * dgi)
        u10i = (tr * gi + ti * gr) + (sr * dgi + si * dgr)
        dyr, dyi, dpr, dpi = st[4, k], st[5, k], st[6, k], st[7, k]
        st[4, k] = (u00r * yr - u00i * yi + u01r * pr - u01i * pi
                    + e00r * dyr - e00i * dyi + e01r * dpr - e01i * dpi)
        st[5, k] = (u00r * yi + u00i * yr + u01r * pi + u01i * pr
                    + e00r * dyi + e00i * dyr + e01r * dpi + e01i * dpr)
        st[6, k] = (u10r * yr - u10i * yi + u11r * pr - u11i * pi
                    + sgr * dyr - sgi * dyi + e11r * dpr - e11i * dpi)
        st[7, k] = (u10r * yi + u10i * yr + u11r * pi + u11i * pr
                    + sgr * dyi + sgi * dyr + e11r * dpi + e11i * dpr)
    st[0, k] = e00r * yr - e00i * yi + e01r * pr - e01i * pi
    st[1, k] = e00r * yi + e00i * yr + e01r * pi + e01i * pr
    st[2, k] = sgr * yr - sgi * yi + e11r * pr - e11i * pi
    st[3, k] = sgr * yi + sgi * yr + e11r * pi + e11i * pr


@_jit
def _renormalise(st, log, m):
    """Divide each point's state by its larger of |y|, |y'| and add its logarithm."""
    for k in range(m):
        scale = max(math.hypot(st[0, k], st[1, k]), math.hypot(st[2, k], st[3, k]))
        if scale > 0.0:
            inv = 1.0 / scale
            for j in range(8):
                st[j, k] *= inv
            log[k] += math.log(scale)


# --------------------------------------------------------------------------------------------
# The coupled chain: the march of the two anchor solutions over groups of sections
# --------------------------------------------------------------------------------------------

def coupled_series(chain, sigma, derivative, plan, weight, limit):
    """:meth:`tethercs.coupled.CoupledChain._top_state_series` on the compiled kernel: each
    group's propagator (and its sigma-derivative) summed from its real sigma-series, applied
    to the two anchor solutions and their derivatives, re-orthonormalised (inner product
    ``weight``) where the groups' growths add up to ``limit``, as the numpy path does.

    Blocks of up to :data:`_BULK` points share each group's coefficients: the powers of sigma
    (and their derivatives ``k sigma^(k-1)``) are tabled once per point, so the propagators of
    :data:`_BULK_GROUPS` groups at every point of a block are one real matrix product with
    the table, which never leaves the cache; real and imaginary parts are kept apart so that
    the loops over the points run as vector instructions. From one point on this is faster
    than summing each point's series by Horner's rule (which costs twice the flops: a complex
    times a complex per term; ``benchmarks/bench_roots.py``).

    Parameters
    ----------
    chain : CoupledChain
    sigma : complex ndarray, 1-D
    derivative : bool
    plan : tuple
        ``(group, degree, series, growths)`` of :meth:`CoupledChain._series_plan`.
    weight : ndarray, shape (4,)
    limit : float

    Returns
    -------
    p, dp : complex ndarray, shape (6, P) (dp None without ``derivative``)
    log_scale : float ndarray, shape (P,)
    """
    group, degree, series, growths = plan
    sigma = np.asarray(sigma, dtype=complex)
    p = np.empty((6, sigma.size), complex)
    dp = np.empty((6, sigma.size) if derivative else (6, 0), complex)
    log = np.empty(sigma.size)
    rows, log0 = _series_rows(chain, group, degree, series)
    _coupled_bulk(rows, np.asarray(growths, float), sigma.real.copy(), sigma.imag.copy(),
                  weight, bool(derivative), limit, log0, p, dp, log)
    return p, (dp if derivative else None), log


def _series_rows(chain, group, degree, series):
    """The group series as (groups, 16 entries, degree + 1 powers), contiguous, and the
    chain's log factor (cached)."""
    cache = chain.__dict__.setdefault("_kernel_rows", {})
    if (group, degree) not in cache:
        cache[group, degree] = np.ascontiguousarray(
            series[:, :degree + 1].transpose(0, 2, 3, 1).reshape(series.shape[0], 16,
                                                                  degree + 1)), float(
            chain.log_factor.sum())
    return cache[group, degree]


def section_series(exponent, degree, terms):
    """:meth:`tethercs.coupled.CoupledChain._section_series` compiled: the sigma-series of
    every section's ``exp(N0 + sigma N1 + sigma^2 N2)`` by the same double recurrence in
    ``t`` and ``sigma``, shape (n, degree + 1, 4, 4). The recurrence runs over the entries
    of ``N0, N1, N2`` that are not zero in every section (a half of them), and term ``j``
    over the powers ``k >= 2 (j - terms)``, as the numpy path's ``terms`` past ``k/2``."""
    exponent = np.ascontiguousarray(exponent)
    pattern = np.abs(exponent).max(axis=0) > 0  # (3, 4, 4)
    which, rows, cols = (a.astype(np.int64) for a in np.nonzero(pattern))
    out = np.zeros((exponent.shape[0], degree + 1, 4, 4))
    _section_series(exponent, which, rows, cols, degree, degree // 2 + terms, terms, out)
    return out


@_jit
def _section_series(exponent, which, rows, cols, degree, last, past, out):
    term = np.zeros((degree + 1, 4, 4))
    new = np.zeros((degree + 1, 4, 4))
    for n in range(exponent.shape[0]):
        term[:, :, :] = 0.0
        for i in range(4):
            term[0, i, i] = 1.0
            out[n, 0, i, i] = 1.0
        for j in range(last):
            top = min(degree, 2 * j + 2)  # c_jk vanishes for k > 2j
            low = max(0, 2 * (j + 1 - past))  # and is left out for j > k/2 + past
            new[low:top + 1] = 0.0
            for e in range(which.size):
                d, i, m = which[e], rows[e], cols[e]
                a = exponent[n, d, i, m]
                for k in range(max(low, d), top + 1):
                    for c in range(4):
                        new[k, i, c] += a * term[k - d, m, c]
            scale = 1.0 / (j + 1)
            for k in range(low, top + 1):
                for i in range(4):
                    for c in range(4):
                        value = new[k, i, c] * scale
                        term[k, i, c] = value
                        out[n, k, i, c] += value


def series_product(later, earlier, degree):
    """:func:`tethercs.coupled._series_product` compiled: the truncated products
    ``later(sigma) @ earlier(sigma)`` of matrix series, shape (groups, degree + 1, 4, 4)."""
    out = np.zeros_like(later)
    _series_product(np.ascontiguousarray(later), np.ascontiguousarray(earlier), degree, out)
    return out


@_jit
def _series_product(later, earlier, degree, out):
    for g in range(later.shape[0]):
        for a in range(degree + 1):
            for i in range(4):  # row i of later's power a times every power of earlier
                l0, l1, l2, l3 = (later[g, a, i, 0], later[g, a, i, 1], later[g, a, i, 2],
                                  later[g, a, i, 3])
                if l0 == 0.0 and l1 == 0.0 and l2 == 0.0 and l3 == 0.0:
                    continue
                for b in range(degree + 1 - a):
                    for c in range(4):
                        out[g, a + b, i, c] += (l0 * earlier[g, b, 0, c] + l1 * earlier[g, b, 1, c]
                                                + l2 * earlier[g, b, 2, c]
                                                + l3 * earlier[g, b, 3, c])


def majorant_bounds(magnitude, peaks, powers):
    """:func:`tethercs.coupled._majorant_bounds` compiled (a plan search tries a dozen
    levels of groups, each some twenty numpy calls on small arrays)."""
    balanced = np.empty(peaks.shape[0])
    tail = np.zeros(peaks.shape[1])
    _majorant_bounds(magnitude, peaks, powers, balanced, tail)
    return balanced, tail


@_jit
def _majorant_bounds(magnitude, peaks, powers, balanced, tail):
    m = np.empty((4, 4))
    for g in range(peaks.shape[0]):
        top = 0.0
        for e in range(16):
            acc = 0.0
            for k in range(powers.size):
                acc += magnitude[16 * g + e, k] * powers[k]
            m[e // 4, e % 4] = acc
            top = max(top, acc)
        d = 1.0  # tethercs.chain_numerics.balancing: zeta and u scaled by d
        if m[0, 1] > 0.0 and m[1, 0] > 0.0:
            d = math.sqrt(m[0, 1] / m[1, 0])
            if not (d > 0.0 and d < math.inf):
                d = 1.0
        scale = (d, 1.0, d, 1.0)
        norm = 0.0
        for i in range(4):
            row = 0.0
            for j in range(4):
                row += m[i, j] * scale[j] / scale[i]
            norm = max(norm, row)
        balanced[g] = norm
        for k in range(powers.size):
            tail[k] = max(tail[k], peaks[g, k] * powers[k] / top)


_PAIRS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))  # as tethercs.coupled.PAIRS


_BULK = 32  # points marched together by the bulk kernel (its tables stay in the cache)
_BULK_GROUPS = 16  # groups whose propagators one matrix product sums


@_jit
def _coupled_bulk(rows, growths, sr, si, weight, derivative, limit, log0, p, dp, log):
    G, D1 = rows.shape[0], rows.shape[2]
    flat = rows.reshape(G * 16, D1)
    B = max(1, min(_BULK, sr.size))  # fewer points: a narrower table, no zero columns
    vectors = 4 if derivative else 2
    width = (4 if derivative else 2) * B
    # the powers of sigma and their derivatives k sigma^(k-1), as columns [re | im | dre | dim]
    table = np.zeros((D1, width))
    vr, vi = np.empty((4, 4, B)), np.empty((4, 4, B))  # vr[i, k]: component i of vector k
    wr, wi = np.empty((4, 4, B)), np.empty((4, 4, B))
    scale = np.empty(B)
    for start in range(0, sr.size, B):
        n = min(B, sr.size - start)
        _power_table(sr[start:start + n], si[start:start + n], derivative, B, table)
        vr[:, :, :] = 0.0
        vi[:, :, :] = 0.0
        vr[1, 0, :] = 1.0  # the unit beta and unit tau anchor solutions
        vr[3, 1, :] = 1.0
        scale[:] = log0
        growth = 0.0
        for first in range(0, G, _BULK_GROUPS):
            last = min(G, first + _BULK_GROUPS)
            # every entry of these groups' propagators at every point: one real product
            M = np.dot(flat[16 * first:16 * last], table)
            for g in range(last - first):
                _apply_block(M, 16 * g, B, vectors, n, vr, vi, wr, wi)
                vr, wr = wr, vr
                vi, wi = wi, vi
                growth += growths[first + g]
                if growth >= limit:
                    _orthonormalise_block(vr, vi, weight, derivative, n, scale)
                    growth = 0.0
        _orthonormalise_block(vr, vi, weight, derivative, n, scale)
        _wedge_block(vr, vi, derivative, n, start, p, dp)
        for b in range(n):
            log[start + b] = scale[b]


@_jit
def _power_table(xr, xi, derivative, B, table):
    """Columns [re | im | d re | d im] of sigma^j (j = rows) at the block's points; unused
    columns of a short block are zero."""
    table[:, :] = 0.0
    for b in range(xr.size):
        x, y = xr[b], xi[b]
        table[0, b] = 1.0
        for j in range(1, table.shape[0]):
            table[j, b] = table[j - 1, b] * x - table[j - 1, B + b] * y
            table[j, B + b] = table[j - 1, b] * y + table[j - 1, B + b] * x
            if derivative:
                table[j, 2 * B + b] = j * table[j - 1, b]
                table[j, 3 * B + b] = j * table[j - 1, B + b]


@_jit(inline=True)
def _apply_block(M, row, B, vectors, n, vr, vi, wr, wi):
    """w = P v for the block's vectors, P the group's propagator at rows ``row..row+15`` of M
    (columns as the power table); the derivative vectors (2, 3) gain P' v."""
    for i in range(4):
        for k in range(vectors):
            for b in range(n):
                tr, ti = 0.0, 0.0
                for q in range(4):
                    e = row + 4 * i + q
                    tr += M[e, b] * vr[q, k, b] - M[e, B + b] * vi[q, k, b]
                    ti += M[e, b] * vi[q, k, b] + M[e, B + b] * vr[q, k, b]
                if k >= 2:
                    for q in range(4):
                        e = row + 4 * i + q
                        tr += M[e, 2 * B + b] * vr[q, k - 2, b] - M[e, 3 * B + b] * vi[q, k - 2, b]
                        ti += M[e, 2 * B + b] * vi[q, k - 2, b] + M[e, 3 * B + b] * vr[q, k - 2, b]
                wr[i, k, b], wi[i, k, b] = tr, ti


@_jit
def _wedge_block(vr, vi, derivative, n, start, p, dp):
    """p = v1 ^ v2 (and dp) of the block's points into columns start.. of p, dp."""
    for a in range(6):
        i, j = _PAIRS[a]
        for b in range(n):
            v1i, v1j = complex(vr[i, 0, b], vi[i, 0, b]), complex(vr[j, 0, b], vi[j, 0, b])
            v2i, v2j = complex(vr[i, 1, b], vi[i, 1, b]), complex(vr[j, 1, b], vi[j, 1, b])
            p[a, start + b] = v1i * v2j - v1j * v2i
            if derivative:
                d1i, d1j = complex(vr[i, 2, b], vi[i, 2, b]), complex(vr[j, 2, b], vi[j, 2, b])
                d2i, d2j = complex(vr[i, 3, b], vi[i, 3, b]), complex(vr[j, 3, b], vi[j, 3, b])
                dp[a, start + b] = d1i * v2j - d1j * v2i + v1i * d2j - v1j * d2i


@_jit(inline=True)
def _weighted_dot(weight, vr, vi, a, c, b):
    """The weighted inner product of vectors a and c of point b (conjugating a)."""
    tr, ti = 0.0, 0.0
    for i in range(4):
        tr += weight[i] * (vr[i, a, b] * vr[i, c, b] + vi[i, a, b] * vi[i, c, b])
        ti += weight[i] * (vr[i, a, b] * vi[i, c, b] - vi[i, a, b] * vr[i, c, b])
    return tr, ti


@_jit(inline=True)
def _subtract(vr, vi, target, source, cr, ci, b):
    """Vector target -= (cr + i ci) * vector source, at point b."""
    for i in range(4):
        r, m = vr[i, source, b], vi[i, source, b]
        vr[i, target, b] -= cr * r - ci * m
        vi[i, target, b] -= cr * m + ci * r


@_jit(inline=True)
def _divide(vr, vi, k, value, b):
    for i in range(4):
        vr[i, k, b] /= value
        vi[i, k, b] /= value


@_jit
def _orthonormalise_block(vr, vi, weight, derivative, n, scale):
    """:func:`_orthonormalise` on each of n points of a block; adds the log to ``scale``."""
    for b in range(n):
        r11 = math.sqrt(_weighted_dot(weight, vr, vi, 0, 0, b)[0])
        r11 = r11 if r11 > 0 else 1.0
        _divide(vr, vi, 0, r11, b)
        cr, ci = _weighted_dot(weight, vr, vi, 0, 1, b)
        _subtract(vr, vi, 1, 0, cr, ci, b)
        r22 = math.sqrt(_weighted_dot(weight, vr, vi, 1, 1, b)[0])
        r22 = r22 if r22 > 0 else 1.0
        _divide(vr, vi, 1, r22, b)
        if derivative:
            _divide(vr, vi, 2, r11, b)
            _subtract(vr, vi, 3, 2, cr, ci, b)
            _divide(vr, vi, 3, r22, b)
            dr, di = _weighted_dot(weight, vr, vi, 0, 3, b)
            _subtract(vr, vi, 3, 0, dr, di, b)
            dr, di = _weighted_dot(weight, vr, vi, 1, 2, b)
            _subtract(vr, vi, 2, 1, dr, di, b)
        scale[b] += math.log(r11) + math.log(r22)


@_jit
def _dot(weight, V, a, b):
    """The weighted inner product of vectors a and b of V (conjugating a)."""
    total = 0j
    for i in range(4):
        total += weight[i] * V[i, a].conjugate() * V[i, b]
    return total


@_jit
def _orthonormalise(V, weight, derivative):
    """:func:`tethercs.coupled._orthonormalise` on one point's vectors."""
    r11 = math.sqrt(_dot(weight, V, 0, 0).real)
    r11 = r11 if r11 > 0 else 1.0
    V[:, 0] /= r11
    r12 = _dot(weight, V, 0, 1)
    V[:, 1] -= r12 * V[:, 0]
    r22 = math.sqrt(_dot(weight, V, 1, 1).real)
    r22 = r22 if r22 > 0 else 1.0
    V[:, 1] /= r22
    if derivative:
        V[:, 2] /= r11
        V[:, 3] -= r12 * V[:, 2]
        V[:, 3] /= r22
        V[:, 3] -= _dot(weight, V, 0, 3) * V[:, 0]
        V[:, 2] -= _dot(weight, V, 1, 2) * V[:, 1]
    return math.log(r11) + math.log(r22)


# --------------------------------------------------------------------------------------------
# The coupled chain with junctions: each piece's series march, junctions between
# --------------------------------------------------------------------------------------------

def coupled_junction_series(chain, sigma, derivative, found):
    """:meth:`tethercs.coupled_junctions.CoupledJunctionChain.top_state` on the compiled
    kernel: each piece's groups marched as :func:`coupled_series` marches a plain chain, the
    pair carried through each junction (``V -> P V``) and re-orthonormalised in its piece's
    weight, as the numpy path does, wedged at the top.

    Parameters
    ----------
    chain : CoupledJunctionChain
    sigma : complex ndarray, 1-D
    derivative : bool
    found : list
        Each piece's ``(chain, plan, weight)`` of :meth:`CoupledChain._series_for`.

    Returns
    -------
    As :func:`coupled_series`.
    """
    sigma = np.ascontiguousarray(sigma, dtype=complex)
    rows, growths, ends, weights, log0 = _joined_rows(chain, found)
    kinds, poly = _junction_polynomials(chain)
    J = np.zeros((kinds.size, 2, 4, 4, sigma.size if (kinds == 0).any() else 0), complex)
    for j, junction in enumerate(chain.junctions):
        if kinds[j] == 0:  # its values; a point body's polynomial is summed in the kernel
            P, dP = junction.transfer(sigma)
            J[j, 0] = np.moveaxis(P, 0, -1)
            J[j, 1] = np.moveaxis(dP, 0, -1)
    p = np.empty((6, sigma.size), complex)
    dp = np.empty((6, sigma.size), complex)
    log = np.empty(sigma.size)
    _coupled_joined(rows, growths, ends, weights, kinds, poly, J, sigma, bool(derivative),
                    _SERIES_GROWTH, log0, p, dp, log)
    return p, (dp if derivative else None), log


def coupled_junction_point(chain, x, found):
    """:func:`coupled_junction_series` at one point with its derivative (Newton steps), as
    lists (p, dp); None where a junction is not a polynomial (then pass its values). The
    kernel's inputs are prepared once per plan (cached)."""
    cache = chain.__dict__.setdefault("_kernel_point_inputs", {})
    key = id(found)
    if key not in cache or cache[key][0] is not found:
        kinds, poly = _junction_polynomials(chain)
        if (kinds == 0).any():
            cache[key] = found, None
        else:
            rows, growths, ends, weights, log0 = _joined_rows(chain, found)
            cache[key] = found, (rows, growths, ends, weights, kinds, poly,
                                 np.zeros((kinds.size, 2, 4, 4, 0), complex), log0)
    inputs = cache[key][1]
    if inputs is None:
        return None
    rows, growths, ends, weights, kinds, poly, J, log0 = inputs
    p, dp = np.empty((6, 1), complex), np.empty((6, 1), complex)
    _coupled_joined(rows, growths, ends, weights, kinds, poly, J, np.array([x]), True,
                    _SERIES_GROWTH, log0, p, dp, np.empty(1))
    return p[:, 0].tolist(), dp[:, 0].tolist()


def _junction_polynomials(chain):
    """Which junctions are polynomials ``sum_k sigma^k P_k`` with real coefficients (1, else
    0: their values are passed) and those coefficients, (joints, degree + 1, 4, 4), padded
    to the highest degree (cached)."""
    cached = chain.__dict__.get("_kernel_polynomials")
    if cached is None:
        found = [getattr(j, "polynomial", None) for j in chain.junctions]
        terms = max([P.shape[0] for P in found if P is not None], default=1)
        poly = np.zeros((len(chain.junctions), terms, 4, 4))
        kinds = np.zeros(len(chain.junctions), np.int64)
        for j, P in enumerate(found):
            if P is not None:
                poly[j, :P.shape[0]], kinds[j] = P, 1
        cached = chain.__dict__["_kernel_polynomials"] = kinds, poly
    return cached


def _joined_rows(chain, found):
    """The pieces' group series side by side, padded with zero powers to the largest degree
    (Horner's rule adds them exactly), with the groups' growths, each piece's end, weights and
    the chain's log factor (cached on the plans)."""
    key = id(found)  # the chain's cached list of the pieces' plans
    cache = chain.__dict__.setdefault("_kernel_joined_rows", {})
    if key not in cache or cache[key][0] is not found:
        parts = [_series_rows(c, plan[0], plan[1], plan[2]) for c, plan, _ in found]
        degree = max(r.shape[2] for r, _ in parts)
        rows = np.zeros((sum(r.shape[0] for r, _ in parts), 16, degree))
        first = 0
        for r, _ in parts:
            rows[first:first + r.shape[0], :, :r.shape[2]] = r
            first += r.shape[0]
        growths = np.ascontiguousarray(np.concatenate(
            [np.asarray(plan[3], float) for _, plan, _ in found]))
        ends = np.cumsum([r.shape[0] for r, _ in parts]).astype(np.int64)
        weights = np.ascontiguousarray(np.array([w for _, _, w in found], float))
        cache[key] = found, (rows, growths, ends, weights, float(sum(v for _, v in parts)))
    return cache[key][1]


@_jit
def _coupled_joined(rows, growths, ends, weights, kinds, poly, J, sigma, derivative, limit,
                    log0, p, dp, log):
    degree, joints, top = rows.shape[2] - 1, kinds.size, poly.shape[1] - 1
    Q = np.empty((4, 4), np.complex128)
    dQ = np.empty((4, 4), np.complex128)
    M = np.empty(16, np.complex128)
    dM = np.empty(16, np.complex128)
    V = np.empty((4, 4), np.complex128)
    W = np.empty((4, 4), np.complex128)
    for k in range(sigma.size):
        s = sigma[k]
        V[:, :] = 0.0
        V[1, 0] = 1.0
        V[3, 1] = 1.0
        scale, first = log0, 0
        for piece in range(ends.size):
            weight = weights[piece]
            growth = 0.0
            for g in range(first, ends[piece]):
                for e in range(16):
                    acc, dacc = complex(rows[g, e, degree]), 0j
                    for j in range(degree - 1, -1, -1):
                        dacc = dacc * s + acc
                        acc = acc * s + rows[g, e, j]
                    M[e], dM[e] = acc, dacc
                for i in range(4):
                    for j in range(4):
                        total = 0j
                        for q in range(4):
                            total += M[4 * i + q] * V[q, j]
                        if derivative and j >= 2:
                            for q in range(4):
                                total += dM[4 * i + q] * V[q, j - 2]
                        W[i, j] = total
                V[:, :] = W
                growth += growths[g]
                if growth >= limit:
                    scale += _orthonormalise(V, weight, derivative)
                    growth = 0.0
            scale += _orthonormalise(V, weight, derivative)
            if piece < joints:
                for i in range(4):
                    for q in range(4):
                        if kinds[piece] == 1:  # Horner's rule, with the derivative
                            acc, dacc = complex(poly[piece, top, i, q]), 0j
                            for d in range(top - 1, -1, -1):
                                dacc = dacc * s + acc
                                acc = acc * s + poly[piece, d, i, q]
                            Q[i, q], dQ[i, q] = acc, dacc
                        else:
                            Q[i, q], dQ[i, q] = J[piece, 0, i, q, k], J[piece, 1, i, q, k]
                for i in range(4):
                    for j in range(4):
                        total = 0j
                        for q in range(4):
                            total += Q[i, q] * V[q, j]
                        if derivative and j >= 2:
                            for q in range(4):
                                total += dQ[i, q] * V[q, j - 2]
                        W[i, j] = total
                V[:, :] = W
                scale += _orthonormalise(V, weight, derivative)
            first = ends[piece]
        for a in range(6):
            i, j = _PAIRS[a]
            p[a, k] = V[i, 0] * V[j, 1] - V[j, 0] * V[i, 1]
            if derivative:
                dp[a, k] = (V[i, 2] * V[j, 1] - V[j, 2] * V[i, 1]
                            + V[i, 0] * V[j, 3] - V[j, 0] * V[i, 3])
        log[k] = scale
