"""The curvature-coupled characteristic function by plain arithmetic, on any number type.

:class:`tethercs.coupled.CoupledCharacteristicFunction` evaluates chi with renormalised products
and branches chosen from the frequencies. The optimiser needs the same function written with
``+``, ``-`` and ``*`` only, so that CasADi expressions (carried as
:class:`~tethercs.realpair.RealPair` numbers) give it with exact derivatives. Per section:

- the exponent ``Omega(sigma) = N0 + sigma N1 + sigma^2 N2`` (the traceless part of the Magnus
  exponent: the trace only multiplies chi by a positive constant, which is left out),
- its 4x4 exponential as a Taylor polynomial of fixed degree after a fixed number of halvings,
  squared back (the halvings per section come from :func:`squarings_for`),
- the exponential's 2x2 minors (its multiplicative compound) applied to the exterior product of
  the two anchor solutions;

then ``chi = sum c_ij(sigma) p_ij`` with the body's 3x3 determinants. Structural zeros of the
exponent are skipped (``None`` entries), which is what keeps the CasADi expression small.

On numpy complex arrays the result is ``chi`` of
:meth:`CoupledCharacteristicFunction.evaluate` times ``exp(-sum(chain.log_factor))``.
"""

from __future__ import annotations

import math

import numpy as np

from .coupled import PAIRS, top_determinants

__all__ = ["DEGREE", "EXPONENT_PATTERN", "body_coefficients", "exponent_entries",
           "exponent_matrices", "polynomial_characteristic", "polynomial_section",
           "polynomial_top_state", "squarings_for"]

DEGREE = 12
"""Taylor degree of each halved section exponential: for a balanced exponent norm r <= 1/4 (what
:func:`squarings_for` aims at) the remainder is below r^13/13! e^r = 3e-18, and below 4e-14
where a design has doubled the norm."""
_TARGET = 0.25  # balanced exponent norm after the halvings
_ANCHOR = PAIRS.index((1, 3))  # unit beta and unit tau states at the anchor


def _structural_pattern():
    """Entries of (N0, N1, N2) that can be non-zero, from the pattern of ``A = X + sigma Y +
    sigma^2 Z`` (:mod:`tethercs.coupled`): the 4th-order Magnus exponent adds the commutators
    [X, X], [X, Y] and [X, Z], [Y, Y], and the trace is taken off the diagonal of N0."""
    X = np.zeros((4, 4), bool)
    for i, j in ((0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (1, 3), (2, 0), (3, 0), (3, 1),
                 (3, 2)):
        X[i, j] = True
    Y = np.zeros((4, 4), bool)
    Y[1, 0] = Y[3, 2] = True

    def product(a, b):
        return (a.astype(int) @ b.astype(int)) > 0

    N0 = X | product(X, X) | np.eye(4, dtype=bool)
    N1 = Y | product(X, Y) | product(Y, X)
    N2 = Y | product(X, Y) | product(Y, X) | product(Y, Y)
    return tuple(tuple((i, j) for i in range(4) for j in range(4) if N[i, j])
                 for N in (N0, N1, N2))


EXPONENT_PATTERN = _structural_pattern()
"""Per coefficient N0, N1, N2 the (row, column) entries that can be non-zero."""


def exponent_entries(chain):
    """The possibly non-zero entries of every section's (N0, N1, N2), as one row per section.

    Parameters
    ----------
    chain : tethercs.coupled.CoupledChain

    Returns
    -------
    ndarray, shape (segments, sum of the pattern sizes)
        N0's entries of :data:`EXPONENT_PATTERN`, then N1's, then N2's.

    Raises
    ------
    ValueError
        If the chain has a non-zero entry outside the pattern (the cable equations changed).
    """
    W = np.asarray(chain.exponent)
    mask = np.zeros((3, 4, 4), bool)
    for k, pattern in enumerate(EXPONENT_PATTERN):
        for i, j in pattern:
            mask[k, i, j] = True
    if np.any(W[:, ~mask] != 0.0):
        raise ValueError("the coupled exponent has entries outside EXPONENT_PATTERN")
    return np.concatenate([W[:, k, [i for i, _ in p], [j for _, j in p]]
                           for k, p in enumerate(EXPONENT_PATTERN)], axis=1)


def exponent_matrices(row):
    """(N0, N1, N2) as 4x4 nested lists (``None`` for structural zeros) from one row of
    :func:`exponent_entries` (numbers, or CasADi expressions)."""
    out, at = [], 0
    for pattern in EXPONENT_PATTERN:
        N = [[None] * 4 for _ in range(4)]
        for i, j in pattern:
            N[i][j] = row[at]
            at += 1
        out.append(N)
    return tuple(out)


def squarings_for(chain, sigma):
    """Halvings per section that bring the balanced exponent norm to 1/4 at every ``sigma``.

    The Taylor polynomial of degree :data:`DEGREE` is then exact to rounding, with a margin of
    2 for designs that move the roots or lengthen the sections' exponents.

    Parameters
    ----------
    chain : tethercs.coupled.CoupledChain
    sigma : complex array_like
        The frequencies [rad/s] the polynomial will be used at.

    Returns
    -------
    list of int, one per section
    """
    radius = float(np.abs(np.asarray(sigma, dtype=complex)).max(initial=0.0))
    rho = chain._balanced_norms(radius)
    with np.errstate(divide="ignore"):
        halvings = np.ceil(np.log2(np.maximum(rho, 1e-300) / _TARGET))
    return [int(k) for k in np.maximum(halvings, 0)]


# --------------------------------------------------------------------------------------------
# Arithmetic on nested lists with None for structural zeros
# --------------------------------------------------------------------------------------------

def _add(a, b):
    if a is None:
        return b
    return a if b is None else a + b


def _mul(a, b):
    return None if a is None or b is None else a * b


def _matmul(A, B):
    n = len(A)
    out = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            total = None
            for k in range(n):
                total = _add(total, _mul(A[i][k], B[k][j]))
            out[i][j] = total
    return out


def _combine(terms, constant, one):
    """``constant * I + sum c_k P_k`` for (c_k, P_k) in terms; ``one`` is 1 in the number type
    of the entries (so the identity has that type too)."""
    n = len(terms[0][1]) if terms else 4
    out = [[one * constant if i == j else None for j in range(n)] for i in range(n)]
    for coefficient, P in terms:
        for i in range(n):
            for j in range(n):
                if P[i][j] is not None:
                    out[i][j] = _add(out[i][j], P[i][j] * coefficient)
    return out


def _taylor(G, degree, one):
    """``sum_k G^k / k!`` to ``degree`` by the Paterson-Stockmeyer scheme (about
    2 sqrt(degree) matrix products instead of degree)."""
    block = max(2, math.isqrt(degree))
    powers = [None, G]
    for _ in range(2, block + 1):
        powers.append(_matmul(powers[-1], G))
    c = [1.0 / math.factorial(k) for k in range(degree + 1)]

    def chunk(j):  # sum_{i < block} c_{j block + i} G^i
        return _combine([(c[j * block + i], powers[i]) for i in range(1, block)
                         if j * block + i <= degree], c[j * block], one)

    top = degree // block
    result = chunk(top)
    for j in range(top - 1, -1, -1):
        product = _matmul(powers[block], result)
        result = [[_add(r, q) for r, q in zip(rr, qq)] for rr, qq in zip(product, chunk(j))]
    return result


# --------------------------------------------------------------------------------------------
# The chain and the body
# --------------------------------------------------------------------------------------------

def polynomial_section(N, x, x2, p, halvings, degree=DEGREE):
    """Carry the exterior product ``p`` (6 numbers, :data:`~tethercs.coupled.PAIRS`) across one
    section with exponent coefficients ``N = (N0, N1, N2)`` (see :func:`exponent_matrices`).

    ``x`` is sigma (numpy complex or RealPair; it must be the left operand of every product
    with a CasADi expression, which is how the terms are written), ``x2 = x * x``.
    """
    scale = 0.5 ** halvings
    zero = x * 0.0
    G = [[None] * 4 for _ in range(4)]
    for k, factor in ((0, None), (1, x), (2, x2)):
        for i in range(4):
            for j in range(4):
                entry = N[k][i][j]
                if entry is None:
                    continue
                term = zero + entry * scale if factor is None else factor * (entry * scale)
                G[i][j] = _add(G[i][j], term)
    E = _taylor(G, degree, zero + 1.0)
    for _ in range(halvings):
        E = _matmul(E, E)
    return compound_apply(E, p, zero)


def compound_apply(E, p, zero):
    """``p`` (an exterior product, :data:`~tethercs.coupled.PAIRS`) carried by the 4x4 ``E``
    (nested lists, None for zeros): the 2x2 minors of ``E`` applied to it."""
    out = []
    for i, j in PAIRS:
        total = None
        for b, (k, l) in enumerate(PAIRS):
            minor = _add(_mul(E[i][k], E[j][l]), _mul(_mul(E[i][l], E[j][k]), -1.0))
            total = _add(total, _mul(minor, p[b]))
        out.append(zero if total is None else total)
    return out


def polynomial_top_state(chain, x, squarings, degree=DEGREE):
    """The exterior product of the two anchor solutions at the top, by plain arithmetic.

    Parameters
    ----------
    chain : tethercs.coupled.CoupledChain
    x : complex ndarray or RealPair
        sigma [rad/s].
    squarings : sequence of int
        Halvings per section (:func:`squarings_for`).
    degree : int

    Returns
    -------
    list of 6
        ``p_ij`` in the order of :data:`~tethercs.coupled.PAIRS`, unscaled (the top state of
        :meth:`CoupledChain.top_state` times ``exp(log_scale - sum(chain.log_factor))``).
    """
    x2 = x * x
    zero = x * 0.0
    p = [zero] * 6
    p[_ANCHOR] = zero + 1.0
    for row, halvings in zip(exponent_entries(chain), squarings):
        p = polynomial_section(exponent_matrices(row.tolist()), x, x2, p, halvings, degree)
    return p


def body_coefficients(M, C, K, tension_top, s):
    """``c_ij`` of ``chi = sum c_ij p_ij``: 3x3 determinants of the top conditions.

    The columns of the state ``(zeta, beta, u, tau/T0)`` in the three top conditions are
    ``B3[:, 0]``, ``(T0, 0, 0)``, ``B3[:, 1]`` and ``(0, T0, 0)``, with ``B3 = M s^2 + C s +
    K`` in ``(zeta_A, u_A, theta)``; ``b = B3[:, 2]`` is theta's column (as
    :meth:`CoupledCharacteristicFunction._body_coefficients`).

    Parameters
    ----------
    M, C, K : nested sequences (3 x 3) of numbers or expressions
    tension_top : number or expression
    s : complex ndarray or RealPair

    Returns
    -------
    list of 6, in the order of :data:`~tethercs.coupled.PAIRS`
    """
    B = [[(s * M[i][j] + C[i][j]) * s + K[i][j] for j in range(3)] for i in range(3)]
    z, u, b = ([B[r][col] for r in range(3)] for col in range(3))
    return top_determinants(z, u, b, tension_top)


def polynomial_characteristic(chain, M, C, K, tension_top, s, squarings, degree=DEGREE):
    """The coupled chi(s) by plain arithmetic (numpy complex or RealPair numbers).

    Parameters
    ----------
    chain : tethercs.coupled.CoupledChain
    M, C, K : nested sequences (3 x 3)
        The body's matrices in ``(zeta_A, u_A, theta)`` (:func:`coupled_body_matrices`).
    tension_top : number or expression
    s : complex ndarray or RealPair
    squarings : sequence of int
        See :func:`squarings_for`.
    degree : int

    Returns
    -------
    chi : same type as ``s``
        chi of :class:`~tethercs.coupled.CoupledCharacteristicFunction` divided by the positive
        constant ``exp(sum(chain.log_factor))``.
    """
    p = polynomial_top_state(chain, s, squarings, degree)
    c = body_coefficients(M, C, K, tension_top, s)
    return sum((pk * ck for ck, pk in zip(c[1:], p[1:])), p[0] * c[0])
