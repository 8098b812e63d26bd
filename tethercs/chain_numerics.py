"""Numerics shared by the cable chains of every theory and their response engines.

A chain is a line ``v' = A(s, sigma) v`` cut into sections; every theory samples a section's
coefficients at the same points, forms the same 4th-order Magnus exponent, exponentiates it by
the same Taylor rule and gives each band of ``|sigma|`` its own section count. This module holds
those pieces once: :mod:`tethercs.cable` (the paper's 2x2 chain), :mod:`tethercs.coupled` (the
curvature-coupled 4x4 chain), :mod:`tethercs.frequency` and :mod:`tethercs.coupled_response`
(their forced responses) use them.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["GAUSS_POINTS", "sample_points", "magnus_exponent", "taylor_degree",
           "squarings_to", "taylor_polynomial", "balanced_norm", "balancing", "horner",
           "COSH", "SINHC", "DSINHC", "band_of", "LOWEST_BAND"]

GAUSS_POINTS = np.array([0.5 - np.sqrt(3.0) / 6.0, 0.5 + np.sqrt(3.0) / 6.0])  # on [0, 1]
_REMAINDER = 1e-17  # Taylor remainder of an exponential, relative: below rounding
_SERIES_GROWTH = 5.0  # largest log of the balanced majorant of a group's sigma-series
# (the coupled chain's groups, tethercs.coupled, and their compiled kernel)

# Series coefficients in D = delta^2 of cosh(delta), sinh(delta)/delta and d/dD of the latter.
COSH = np.array([1.0 / math.factorial(2 * k) for k in range(14)])
SINHC = np.array([1.0 / math.factorial(2 * k + 1) for k in range(14)])
DSINHC = np.array([(k + 1) / math.factorial(2 * k + 3) for k in range(14)])


def sample_points(edges, order, pair=True):
    """Section lengths and the arc lengths where a section's coefficients are sampled.

    Order 4 samples the two Gauss points; order 2 the midpoint, twice with ``pair`` (so that
    the same Magnus formula serves both orders).

    Returns
    -------
    h : ndarray, shape (n,)
    s : ndarray, shape (n, g)
    """
    h = np.diff(edges)
    if order == 4:
        fractions = GAUSS_POINTS
    else:
        fractions = np.array([0.5, 0.5]) if pair else np.array([0.5])
    return h, edges[:-1, None] + h[:, None] * fractions[None, :]


def _commutator(a, b):
    return a @ b - b @ a


def magnus_exponent(h, X, Y, Z, order):
    """Magnus exponents ``W0 + sigma W1 + sigma^2 W2`` of ``A = X + sigma Y + sigma^2 Z``.

    Parameters
    ----------
    h : ndarray, shape (n,)
    X, Y, Z : ndarray, shape (n, g, m, m)
        The coefficients at :func:`sample_points` (g = 1 for order 2, 2 for order 4); an
        augmented system ``[[A, b], [0, 0]]`` carries forcing columns the same way.
    order : {2, 4}
        2 freezes the midpoint; 4 averages the Gauss points and adds the commutator term
        ``sqrt(3) h^2/12 [A2, A1]`` (its terms of degree 3 and 4 in sigma vanish for the
        chains here, whose sigma entries never multiply each other).

    Returns
    -------
    ndarray, shape (n, 3, m, m)
    """
    h = h[:, None, None]
    if order == 2:
        return h[:, None] * np.stack([X[:, 0], Y[:, 0], Z[:, 0]], axis=1)
    k = math.sqrt(3.0) / 12.0 * h * h
    (X1, X2), (Y1, Y2), (Z1, Z2) = (np.moveaxis(a, 1, 0) for a in (X, Y, Z))
    return np.stack([
        0.5 * h * (X1 + X2) + k * _commutator(X2, X1),
        0.5 * h * (Y1 + Y2) + k * (_commutator(X2, Y1) + _commutator(Y2, X1)),
        0.5 * h * (Z1 + Z2) + k * (_commutator(X2, Z1) + _commutator(Z2, X1)
                                   + _commutator(Y2, Y1)),
    ], axis=1)


def taylor_degree(r, limit=30):
    """The first Taylor degree ``m`` of ``exp(N)``, ``||N|| <= r``, whose remainder
    ``r^(m+1)/(m+1)! e^r`` is below 1e-17 (at least 2, at most ``limit``)."""
    degree, term = 1, r
    while degree < limit and term * r / (degree + 1) * math.exp(r) >= _REMAINDER:
        degree += 1
        term *= r / degree
    return max(degree, 2)


def squarings_to(rho, target=0.5):
    """Halvings that bring a norm ``rho`` to at most ``target`` (scaling and squaring)."""
    return max(0, math.ceil(math.log2(rho / target))) if rho > target else 0


def taylor_polynomial(G, degree):
    """``sum_k G^k / k!`` to ``degree`` for stacks of matrices, by the Paterson-Stockmeyer
    scheme (about 2 sqrt(degree) matrix products instead of degree)."""
    block = max(2, math.isqrt(degree))
    eye = np.eye(G.shape[-1])
    powers = [None, G]
    for _ in range(2, block + 1):
        powers.append(powers[-1] @ G)
    coefficients = [1.0 / math.factorial(k) for k in range(degree + 1)]

    def chunk(j):  # sum_{i < block} c_{j block + i} G^i
        out = coefficients[j * block] * eye
        for i in range(1, block):
            k = j * block + i
            if k <= degree:
                out = out + coefficients[k] * powers[i]
        return out

    top = degree // block
    result = chunk(top)
    for j in range(top - 1, -1, -1):
        result = chunk(j) + powers[block] @ result
    return result


def balancing(bound):
    """The diagonal ``d`` that balances a displacement-slope pair of 4x4 bounds (zeta and u
    scaled by ``d = sqrt(|N01| / |N10|)``, 1 where undefined), shape ``bound.shape[:-2]``.

    A section's raw norm is dominated by its ``ds`` entry, which is not small, while the
    Taylor terms of its exponential fall like the balanced norm.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.sqrt(np.abs(bound[..., 0, 1]) / np.abs(bound[..., 1, 0]))
    return np.where(np.isfinite(d) & (d > 0), d, 1.0)


def balanced_norm(bound):
    """Infinity norms of non-negative 4x4 bounds (n, 4, 4) after :func:`balancing`."""
    d = balancing(bound)
    scale = np.ones((d.size, 4))
    scale[:, 0] = scale[:, 2] = d
    return (bound * scale[:, None, :] / scale[:, :, None]).sum(axis=-1).max(axis=-1)


def horner(D, coefficients):
    """``sum_k coefficients[k] D^k``, coefficients of shape (K,) or (K, n) per section.

    On numpy arrays in place on one complex accumulator (these arrays are the hot loops); on
    other number types (:class:`~tethercs.realpair.RealPair` of CasADi expressions) by plain
    arithmetic.
    """
    if not isinstance(D, np.ndarray):
        acc = D * coefficients[-1] + coefficients[-2]
        for c in coefficients[-3::-1]:
            acc = acc * D + c
        return acc
    acc = np.empty(D.shape, complex)
    acc[...] = coefficients[-1]
    for c in coefficients[-2::-1]:
        acc *= D
        acc += c
    return acc


LOWEST_BAND = -14  # bands below the first cable mode / 2^14 share the static accuracy


def band_of(radius, reference, ratio=2.0):
    """The band index of ``|sigma| = radius``: ``ceil(log_ratio(radius / reference))``, at
    least :data:`LOWEST_BAND`. A band is a factor ``ratio`` of ``|sigma|`` that shares one
    section count, from the first cable mode ``reference`` up."""
    with np.errstate(divide="ignore"):
        k = np.ceil(np.log2(np.maximum(radius, 1e-300) / reference) / math.log2(ratio))
    return np.maximum(k, LOWEST_BAND).astype(int)
