"""The cable as a chain of transmission-line sections.

In each plane the cable's normal displacement obeys, for a mode ``exp(sigma t)``,

    T(s) y'' + G(s) y' - (m(s) sigma^2 + c(s) sigma + e(s)) y = 0,        0 <= s <= L,

with y(0) = 0 at the anchor (``e`` the stiffness of the altitude-dependent loads of a stratified
fluid or a sheared wind, zero otherwise). Written on the state v = (y, y') it is
v' = A(s, sigma) v with A = [[0, 1], [k/T, -G/T]], k = m sigma^2 + c sigma + e. A section of length h carries v across by a
2x2 transfer matrix, the propagator of that ODE; the chain of sections is their product, and the
body terminates the line at the top.

Section propagators are Magnus exponentials: order 2 freezes the coefficients at the section's
midpoint (exactly DeLaurier's segments, matched in displacement and slope), order 4 samples them
at the two Gauss points and adds the commutator term. Either way a section's exponent is
``t/2 I + N`` with a scalar t independent of sigma and a traceless N, so

    exp = e^(t/2) [cosh(delta) I + sinh(delta)/delta N],   delta^2 = -det N,

which is even in delta: no branch cut, and the chain is an entire function of sigma. To keep it
finite for long cables and large |sigma|, each section is divided by the positive real number
``e^(t/2 + |Re delta|)``; the logarithm of the product of these factors is returned separately.
Dividing by a positive real leaves zeros, the zero-contours of the real and imaginary parts and
the argument unchanged, which is all the root finder needs.
"""

from __future__ import annotations

import cmath
import functools
import math
from dataclasses import dataclass

import numpy as np

from .chain_numerics import COSH, DSINHC, SINHC, horner, sample_points
from .errors import WorkLimitError

__all__ = ["CableChain", "discretize", "section_edges", "altitude_stiffness", "check_section_count", "MAX_SECTIONS",
           "section_exponent", "polynomial_top_state", "polynomial_section",
           "squarings_for"]

MAX_SECTIONS = 100_000  # the largest analysis.segments; beyond, memory and time run out
_SMALL = 1e-2  # |delta^2| below which sinh(delta)/delta and its derivative use their series


def discretize(line, segments, order):
    """Sample a cable line's coefficients on ``segments`` equal sections.

    Parameters
    ----------
    line : tethercs.linear.CableLine
        Provides ``length`` and ``coefficients(s) -> (T, G, m, c)``.
    segments : int
        Number of sections.
    order : {2, 4}
        Magnus order: 2 samples the midpoints (DeLaurier's segments), 4 the two Gauss points.

    Returns
    -------
    CableChain

    Raises
    ------
    WorkLimitError
        For more than :data:`MAX_SECTIONS` sections.
    """
    check_section_count(segments)
    h, s = sample_points(section_edges(line, segments), order)
    T, G, m, c = (np.asarray(a, dtype=float).reshape(s.shape) for a in line.coefficients(s))
    return CableChain.from_samples(h, T, G, m, c, order, altitude_stiffness(line, s))


_DYADIC_BITS = 7  # knots sit on section edges for section counts that are multiples of 2^bits


def section_edges(line, segments, graded=False):
    """Arc lengths of the edges of ``segments`` sections, from 0 to the cable's length.

    The sections are equal, except where the line's coefficients are less smooth than the
    sections' Magnus order assumes: at the knots of a wind table (its cubic pieces join with a
    jump of the second derivative), at the height where a logarithmic profile starts and at
    the tropopause. There the sections end exactly on the knot, so the chain keeps its order
    of convergence. The cable is cut at the knots into pieces, each given a dyadic share
    ``k / 2^j`` of the sections (close to its share of the length, ``j`` at most 7) and cut
    into equal sections: for section counts that are multiples of ``2^j`` every knot is an
    edge and doubling the count halves every section, as the error estimates assume.

    Parameters
    ----------
    line : tethercs.linear.CableLine
        Or any object with ``length`` (equal sections without an ``equilibrium``).
    segments : int
    graded : bool
        Also grade the first piece toward the ground under a power or logarithmic profile
        (:data:`_GRADED` of its sections spaced geometrically). That pays where the profile's
        error dominates the cable waves' (a response's low-frequency bands); a chain that must
        resolve the waves of a whole root-search region is better with equal sections.

    Returns
    -------
    ndarray, shape (segments + 1,)
    """
    length = float(line.length)
    u = np.linspace(0.0, 1.0, segments + 1)
    knots, singular = _knots(line), _anchor_singularity(line) if graded else None
    if knots.size == 0 and singular is None:
        return length * u
    ends = np.concatenate([[0.0], knots, [length]])
    shares = np.concatenate([[0.0], np.cumsum(_dyadic_shares(np.diff(ends) / length))])
    edges = np.interp(u, shares, ends)
    if singular is not None:  # grade the first piece toward the profile's singular height
        first = u <= shares[1]
        edges[first] = _graded(u[first] / shares[1], ends[1], singular)
    edges[0], edges[-1] = 0.0, length
    return edges


_GRADED = 0.4  # share of a graded piece's sections spaced geometrically


def _graded(u, b, d):
    """Points of [0, b] at the fractions ``u`` of a map whose section density is the sum of
    a uniform part and a geometric one toward the point ``d`` below the anchor:
    ``u(s) = (1 - g) s/b + g ln(1 + s/d)/ln(1 + b/d)``, ``g`` = :data:`_GRADED`."""
    g, scale = _GRADED, math.log1p(b / d)

    def fraction(s):
        return (1.0 - g) * s / b + g * np.log1p(s / d) / scale

    table = np.unique(np.concatenate([np.linspace(0.0, b, 257), d * np.expm1(
        np.linspace(0.0, scale, 257))]))
    s = np.interp(u, fraction(table), table)
    for _ in range(2):  # Newton on the concave, increasing fraction(s)
        s = np.clip(s - (fraction(s) - u) / ((1.0 - g) / b + g / ((s + d) * scale)), 0.0, b)
    return s


def _anchor_singularity(line):
    """Distance [m] below the anchor, along the cable's direction there, of the ground where a
    power or logarithmic profile is singular (its shear grows as 1/height), or None."""
    eq = getattr(line, "equilibrium", None)
    system, profile = getattr(eq, "system", None), getattr(eq, "profile", None)
    if system is None or profile is None or system.environment.wind.kind not in (
            "power", "logarithmic"):
        return None
    env = system.environment
    sine = max(math.sin(float(profile.angle[0])), 1e-3)
    length = float(line.length)
    return max(env.anchor_height / sine, 1e-6 * length)


def _dyadic_shares(fractions):
    """Dyadic fractions k/2^j summing to 1, each within a factor 2 of ``fractions`` where the
    bits allow (a piece too short for 2^-7 gets 2^-7)."""
    for bits in range(1, _DYADIC_BITS + 1):
        units = 2**bits
        shares = np.maximum(np.round(fractions * units), 1.0)
        shares[np.argmax(shares)] += units - shares.sum()
        ratio = shares / units / fractions
        if shares.min() >= 1 and np.all((ratio >= 0.5) & (ratio <= 2.0)):
            return shares / units
    return shares / units


def _knots(line):
    """Arc lengths strictly inside the cable where the coefficients lose smoothness (see
    :func:`section_edges`): none without an equilibrium profile."""
    eq = getattr(line, "equilibrium", None)
    system, profile = getattr(eq, "system", None), getattr(eq, "profile", None)
    if system is None or profile is None:
        return np.zeros(0)
    env = system.environment
    wind = env.wind
    heights = []  # above the ground
    if wind.kind == "table":
        heights += list(wind.heights)
    elif wind.kind == "logarithmic":
        heights.append(wind.roughness_length)
    if env.fluid == "isa":
        from .atmosphere import _EARTH_RADIUS, _H_TROPOPAUSE

        tropopause = _EARTH_RADIUS * _H_TROPOPAUSE / (_EARTH_RADIUS - _H_TROPOPAUSE)
        heights.append(tropopause - env.ground_altitude)
    z = np.asarray(profile.z, float)  # height above the anchor, increasing along the cable
    target = np.asarray(heights, float) - env.anchor_height
    length = float(line.length)
    inside = target[(target > z[0]) & (target < z[-1])]
    if inside.size == 0:
        return np.zeros(0)
    s = np.interp(inside, z, np.asarray(profile.s, float))
    for _ in range(3):  # Newton on z(s) = target, dz/ds = sin(angle)
        _, angle, _, zs = profile.cable_state(s)
        s = np.clip(s - (zs - inside) / np.maximum(np.sin(angle), 1e-3), 0.0, length)
    s = np.unique(s)
    keep = (s > 1e-6 * length) & (s < (1 - 1e-6) * length)
    return s[keep]


def altitude_stiffness(line, s):
    """The line's altitude stiffness ``e(s)`` (zero for lines that have none)."""
    method = getattr(line, "altitude_stiffness", None)
    s = np.asarray(s, dtype=float)
    return np.zeros(s.shape) if method is None else np.asarray(method(s), float).reshape(s.shape)


def check_section_count(segments):
    """Refuse a section count beyond :data:`MAX_SECTIONS` (or not a finite count at all)."""
    if not (isinstance(segments, (int, np.integer)) and 1 <= segments <= MAX_SECTIONS):
        raise WorkLimitError(
            f"the cable would need {_count_text(segments)} sections, more than the "
            f"{MAX_SECTIONS} allowed: "
            "the case's fastest rates (stiff or light body, large derivatives) cross a long "
            "cable in many wavelengths; change cable.length or the body, set analysis.segments, "
            "or ask for a looser analysis.tolerance")


def _count_text(count):
    try:
        return f"{float(count):.3g}"
    except (TypeError, ValueError, OverflowError):
        return repr(count)


@dataclass(frozen=True)
class CableChain:
    """Per-section polynomial coefficients of the traceless Magnus exponent.

    With a = k/T = p sigma^2 + r sigma + o at each Gauss point (p = m/T, r = c/T, o = e/T) and
    g = G/T, the exponent's traceless part is N = [[alpha, beta], [gamma, -alpha]] with
    alpha = alpha2 sigma^2 + alpha1 sigma + alpha0, beta constant, gamma = gamma2 sigma^2 +
    gamma1 sigma + gamma0, and its trace term ``half_trace`` is independent of sigma. Arrays have one
    entry per section, from the anchor up.
    """

    alpha2: np.ndarray
    alpha1: np.ndarray
    alpha0: np.ndarray
    beta: np.ndarray
    gamma2: np.ndarray
    gamma1: np.ndarray
    half_trace: np.ndarray
    order: int
    gamma0: np.ndarray = None

    def __post_init__(self):
        if self.gamma0 is None:
            object.__setattr__(self, "gamma0", np.zeros_like(np.asarray(self.gamma1, float)))

    @classmethod
    def from_samples(cls, h, T, G, m, c, order, e=None):
        """Build the chain from coefficients sampled at two points per section (columns)."""
        p, r, g = m / T, c / T, G / T
        o = np.zeros_like(p) if e is None else e / T
        kappa = np.sqrt(3.0) / 12.0 * h**2 if order == 4 else 0.0
        (p1, p2), (r1, r2), (g1, g2), (o1, o2) = p.T, r.T, g.T, o.T
        return cls(
            alpha2=kappa * (p1 - p2),
            alpha1=kappa * (r1 - r2),
            alpha0=h * (g1 + g2) / 4.0 + kappa * (o1 - o2),
            beta=h + kappa * (g2 - g1),
            gamma2=h * (p1 + p2) / 2.0 + kappa * (g1 * p2 - g2 * p1),
            gamma1=h * (r1 + r2) / 2.0 + kappa * (g1 * r2 - g2 * r1),
            gamma0=h * (o1 + o2) / 2.0 + kappa * (g1 * o2 - g2 * o1),
            half_trace=-h * (g1 + g2) / 4.0,
            order=order,
        )

    @property
    def segments(self):
        return self.beta.size

    def sections(self, sigma):
        """Scaled section propagators and their sigma-derivatives.

        Parameters
        ----------
        sigma : complex ndarray, shape (P,)

        Returns
        -------
        E, dE : tuple of four complex ndarrays (E00, E01, E10, E11), each shape (P, n)
        log_scale : float ndarray, shape (P,)
            Sum over sections of the logarithm of the positive factor divided out.
        """
        x = sigma[:, None]
        alpha = (self.alpha2 * x + self.alpha1) * x + self.alpha0
        gamma = (self.gamma2 * x + self.gamma1) * x + self.gamma0
        d_alpha = 2.0 * self.alpha2 * x + self.alpha1
        d_gamma = 2.0 * self.gamma2 * x + self.gamma1
        beta = self.beta
        D = alpha * alpha + beta * gamma
        dD = 2.0 * alpha * d_alpha + beta * d_gamma
        delta = _sqrt(D)
        C, S, S2 = _scaled_cosh_sinhc(D, delta)
        E = (C + S * alpha, S * beta, S * gamma, C - S * alpha)
        half = 0.5 * S * dD
        s2 = S2 * dD
        dE = (half + s2 * alpha + S * d_alpha, s2 * beta,
              s2 * gamma + S * d_gamma, half - s2 * alpha - S * d_alpha)
        log_scale = (self.half_trace + np.abs(delta.real)).sum(axis=1)
        return E, dE, log_scale

    def top_state(self, sigma, derivative=True):
        """The state (y, y') at the top for y(0) = 0, y'(0) = 1, with its sigma-derivative.

        Parameters
        ----------
        sigma : complex array_like
        derivative : bool
            Also propagate the derivatives with respect to sigma.

        Returns
        -------
        y, dy_ds, dy_dsigma, d2y_ds_dsigma : complex ndarrays, shape of sigma
            The top displacement and slope and their derivatives with respect to sigma (None
            without ``derivative``), all divided by the same positive factor
            ``exp(log_scale)``.
        log_scale : float ndarray, shape of sigma
        """
        sigma = np.asarray(sigma, dtype=complex)
        flat = sigma.ravel()
        kernels = compiled_kernels()
        if flat.size == 1:
            out = [np.array([v]) for v in self._top_state_scalar(complex(flat[0]))]
        elif kernels is not None:
            out = list(kernels.paper_top_state(self, flat, derivative))
        elif flat.size <= _WIDE:
            out = self._top_state_wide(flat)
        else:
            parts = [self._top_state_long(flat[i:i + _CHUNK], derivative)
                     for i in range(0, flat.size, _CHUNK)]
            out = [None if p[0] is None else np.concatenate(p) for p in zip(*parts)]
        if not derivative:
            out[2] = out[3] = None
        return tuple(None if a is None else a.reshape(sigma.shape) for a in out)

    def _top_state_wide(self, sigma):
        """Few points: all sections at once, then a tree product (few numpy calls)."""
        E, dE, log_scale = self.sections(sigma)
        E, dE, norm = _chain_product(E, dE)
        # v0 = (0, 1): the second column of the product.
        return [E[1][:, 0], E[3][:, 0], dE[1][:, 0], dE[3][:, 0], log_scale + norm]

    def _top_state_scalar(self, x):
        """One point (Newton steps, continuation): the compiled kernel, else plain complex
        arithmetic (faster than numpy on one point)."""
        kernels = compiled_kernels()
        if kernels is not None:
            return kernels.paper_point(self, x)
        return self._top_state_python(x)

    def _top_state_python(self, x):
        """:meth:`_top_state_scalar` in plain Python complex arithmetic."""
        (y, p, dy, dp), log_scale = march_point(self, x, (0j, 1 + 0j, 0j, 0j))
        scale = max(abs(y), abs(p))
        if scale > 0:
            y, p, dy, dp = y / scale, p / scale, dy / scale, dp / scale
            log_scale += math.log(scale)
        return y, p, dy, dp, log_scale

    @property
    def _columns(self):
        cols = self.__dict__.get("_cols")
        if cols is None:
            cols = list(zip(*(a.tolist() for a in (
                self.alpha2, self.alpha1, self.alpha0, self.beta, self.gamma2, self.gamma1,
                self.gamma0, self.half_trace))))
            object.__setattr__(self, "_cols", cols)
        return cols

    def _top_state_long(self, sigma, derivative):
        """Many points: march section by section on cache-sized blocks of points.

        Where a section is short against the local wavelength (|delta|^2 < 1/2, the common case)
        cosh and sinh(delta)/delta come from their series in delta^2: a few multiplications
        instead of a square root and three exponentials, and no scaling is needed.
        """
        zero = np.zeros_like(sigma)
        start = [zero, np.ones_like(sigma)] + [zero if derivative else None] * 2
        state, log_scale = march_sections(self, sigma, start, derivative)
        return [*state, log_scale]


def march_sections(chain, x, state, derivative=True):
    """March a state ``(y, y', dy, dy')`` (the derivatives None without ``derivative``) up a
    chain's sections at the points ``x``, from any start: the long march of
    :meth:`CableChain.top_state`, renormalised every 8 sections and at the top; also the
    junction chains' march of each piece.

    Returns
    -------
    state : list of four arrays (or None)
    log_scale : ndarray
        The logarithm of the positive factor divided out.
    """
    y, p, dy, dp = state
    x2 = x * x
    log_scale = np.zeros(x.shape)
    for i in range(chain.segments):
        alpha, beta, gamma = section_exponent(chain, i, x, x2)
        D = alpha * alpha + beta * gamma
        C, S, S2, log_section = _cosh_sinhc(D, derivative)
        e00, e01, e10, e11 = C + S * alpha, S * beta, S * gamma, C - S * alpha
        if derivative:
            d_alpha = 2.0 * chain.alpha2[i] * x + chain.alpha1[i]
            d_gamma = 2.0 * chain.gamma2[i] * x + chain.gamma1[i]
            dD = 2.0 * alpha * d_alpha + beta * d_gamma
            half, s2 = 0.5 * S * dD, S2 * dD
            f00 = half + s2 * alpha + S * d_alpha
            f10 = s2 * gamma + S * d_gamma
            f11 = half - s2 * alpha - S * d_alpha
            dy, dp = (f00 * y + s2 * beta * p + e00 * dy + e01 * dp,
                      f10 * y + f11 * p + e10 * dy + e11 * dp)
        y, p = e00 * y + e01 * p, e10 * y + e11 * p
        log_scale += chain.half_trace[i]
        if log_section is not None:
            log_scale += log_section
        if i % 8 == 7 or i == chain.segments - 1:  # renormalise now and then
            scale = np.maximum(np.abs(y), np.abs(p))
            scale = np.where(scale > 0, scale, 1.0)
            y, p = y / scale, p / scale
            if derivative:
                dy, dp = dy / scale, dp / scale
            log_scale += np.log(scale)
    return [y, p, dy, dp], log_scale


def march_point(chain, x, state):
    """March one point's state ``(y, y', dy, dy')`` up a chain's sections from any start, in
    plain Python complex arithmetic (faster than numpy on one point): the Newton steps of
    :meth:`CableChain._top_state_python` and of the junction chains' pieces.

    Returns
    -------
    state : tuple of four complex
    log_scale : float
        The logarithm of the positive factor divided out (rescaled only to stay within
        1e+-150).
    """
    y, p, dy, dp = state
    log_scale = 0.0
    x = complex(x)
    x2, two_x = x * x, 2.0 * x
    sqrt, exp, cis = cmath.sqrt, math.exp, cmath.exp
    for a2, a1, a0, beta, g2, g1, g0, ht in chain._columns:
        alpha = a2 * x2 + a1 * x + a0
        gamma = g2 * x2 + g1 * x + g0
        d_alpha = a2 * two_x + a1
        d_gamma = g2 * two_x + g1
        D = alpha * alpha + beta * gamma
        delta = sqrt(D)  # principal branch: Re >= 0
        rot = cis(1j * delta.imag)
        decay = exp(-2.0 * delta.real) * rot.conjugate()
        C = 0.5 * (rot + decay)
        if abs(D) < _SMALL:  # sinh(delta)/delta and its derivative by series
            damp = exp(-delta.real)
            S = damp * (1 + D * (1 / 6 + D * (1 / 120 + D * (1 / 5040 + D / 362880))))
            S2 = damp * (1 / 6 + D * (1 / 60 + D * (1 / 1680 + D * (1 / 90720
                                                                    + D / 7983360))))
        else:
            S = (rot - decay) / (2.0 * delta)
            S2 = (C - S) / (2.0 * D)
        log_scale += delta.real
        dD = 2.0 * alpha * d_alpha + beta * d_gamma
        s2, half = S2 * dD, 0.5 * S * dD
        Sa, Sg = S * alpha, S * gamma
        e00, e01, e11 = C + Sa, S * beta, C - Sa
        f00 = half + s2 * alpha + S * d_alpha
        dy, dp = (f00 * y + s2 * beta * p + e00 * dy + e01 * dp,
                  (s2 * gamma + S * d_gamma) * y + (2.0 * half - f00) * p
                  + Sg * dy + e11 * dp)
        y, p = e00 * y + e01 * p, Sg * y + e11 * p
        log_scale += ht
        size = abs(y) + abs(p)
        if size > 1e150 or size < 1e-150:
            y, p, dy, dp = y / size, p / size, dy / size, dp / size
            log_scale += math.log(size)
    return (y, p, dy, dp), log_scale


@functools.lru_cache(maxsize=None)
def compiled_kernels():
    """The compiled kernels (:mod:`tethercs.chain_kernels`) where numba is installed and not
    switched off, else None: imported on first use (numba takes a while to import)."""
    from . import chain_kernels

    if not chain_kernels.AVAILABLE:
        return None
    try:  # numba sets up its compiler on the first call; where that fails, numpy serves
        chain_kernels.ready()
    except Exception:  # an interrupted set-up leaves numba unusable in this process
        return None
    return chain_kernels


def section_exponent(chain, i, x, x2):
    """Entries (alpha, beta, gamma) of section i's traceless exponent at sigma = x.

    Generic: ``x`` (and ``x2 = x * x``) may be numpy complex arrays or
    :class:`~tethercs.realpair.RealPair` objects, the chain's arrays numpy or CasADi vectors.
    """
    alpha = x2 * chain.alpha2[i] + x * chain.alpha1[i] + chain.alpha0[i]
    gamma = x2 * chain.gamma2[i] + x * chain.gamma1[i] + chain.gamma0[i]
    return alpha, chain.beta[i], gamma


def polynomial_top_state(chain, x, squarings):
    """The top state (y, y') for y(0) = 0, y'(0) = 1 by plain arithmetic on any number type.

    cosh(delta) and sinh(delta)/delta come from their series in D = delta^2 after halving delta
    ``squarings[i]`` times, and the doubling formulas cosh 2d = 2 cosh^2 d - 1,
    sinhc 2d = sinhc d cosh d bring them back. Without square roots or branches the recurrence
    is a polynomial in sigma and the chain's coefficients, which is what automatic
    differentiation (CasADi) needs; on numpy complex arrays it reproduces
    :meth:`CableChain.top_state`. It is unscaled: the result is the top state times
    ``exp(-sum(half_trace))``, and the squarings must cover the frequencies used (see
    :func:`squarings_for`).

    Parameters
    ----------
    chain : CableChain or object with the same per-section arrays (numpy or CasADi)
    x : complex ndarray or RealPair
        sigma [rad/s].
    squarings : sequence of int
        Halvings per section.

    Returns
    -------
    y, dy_ds : same type as ``x``
    """
    x2 = x * x
    y, p = x * 0.0, x * 0.0 + 1.0
    for i, halvings in enumerate(squarings):
        y, p = polynomial_section(chain, i, x, x2, y, p, halvings)
    return y, p


def polynomial_section(chain, i, x, x2, y, p, halvings):
    """Carry the state (y, y') across section i (one step of :func:`polynomial_top_state`)."""
    alpha, beta, gamma = section_exponent(chain, i, x, x2)
    D = (alpha * alpha + gamma * beta) * 0.25**halvings
    C, S, _ = _series(D, False)
    for _ in range(halvings):
        C, S = C * C * 2.0 - 1.0, S * C
    Sa = S * alpha
    return (C + Sa) * y + S * beta * p, S * gamma * y + (C - Sa) * p


def squarings_for(chain, sigma):
    """Halvings per section that keep |D| <= 1/8 at every ``sigma`` (a margin of 4 over the
    series' range |D| <= 1/2, for designs that move the roots).

    Parameters
    ----------
    chain : CableChain
    sigma : complex array_like
        The frequencies [rad/s] the polynomial recurrence will be used at.

    Returns
    -------
    list of int, one per section
    """
    x = np.atleast_1d(np.asarray(sigma, dtype=complex))[:, None]
    alpha = (chain.alpha2 * x + chain.alpha1) * x + chain.alpha0
    gamma = (chain.gamma2 * x + chain.gamma1) * x + chain.gamma0
    size = np.abs(alpha * alpha + chain.beta * gamma).max(axis=0)
    with np.errstate(divide="ignore"):
        halvings = np.ceil(np.log(np.maximum(size, 1e-300) / 0.125) / np.log(4.0))
    return [int(k) for k in np.maximum(halvings, 0)]


_WIDE = 192  # up to this many points, all sections at once (numpy path; measured crossover
# with the march 150-350 points on 64-128 sections: benchmarks/bench_roots.py)
_CHUNK = 16384  # block of points marched together (measured fastest: numpy call overhead vs cache)


def _sqrt(z):
    """Principal complex square root (Re >= 0) from real operations (faster than complex).

    The larger of the two parts comes from sqrt((|z| + |Re z|)/2) and the smaller from the
    quotient, which avoids cancellation near the negative real axis.
    """
    a, b = z.real, z.imag
    big = np.sqrt(0.5 * (np.hypot(a, b) + np.abs(a)))
    with np.errstate(divide="ignore", invalid="ignore"):
        small = np.where(big > 0, 0.5 * b / big, 0.0)
    return np.where(a >= 0, big + 1j * small, np.abs(small) + 1j * np.copysign(big, b))


def _scaled_cosh_sinhc(D, delta, derivative=True):
    """cosh(delta), sinh(delta)/delta and d/dD of the latter, all times exp(-|Re delta|)."""
    re, im = delta.real, delta.imag  # re >= 0
    rot = np.cos(im) + 1j * np.sin(im)  # exp(i Im delta)
    decay = np.exp(-2.0 * re) * rot.conjugate()  # exp(-2 Re delta - i Im delta)
    C = 0.5 * (rot + decay)
    small = np.abs(D) < _SMALL
    with np.errstate(divide="ignore", invalid="ignore"):
        S = (rot - decay) / (2.0 * delta)
        S2 = (C - S) / (2.0 * D) if derivative else None
    if np.any(small):
        damp = np.exp(-re[small])
        _, S[small], s2 = _series(D[small], derivative)
        S[small] *= damp
        if derivative:
            S2[small] = s2 * damp
    return C, S, S2


def _series(D, derivative):
    """cosh(delta), sinh(delta)/delta and d/dD sinh(delta)/delta from series in D = delta^2.

    Accurate to rounding for |D| <= 1/2 (the first omitted terms are below 2e-16).
    """
    C = horner(D, _COSH)
    S = horner(D, _SINHC)
    return C, S, (horner(D, _DSINHC) if derivative else None)


_COSH, _SINHC, _DSINHC = COSH[:8], SINHC[:8], DSINHC[:8]  # to rounding for |D| <= 1/2


def _cosh_sinhc(D, derivative):
    """cosh, sinhc and its D-derivative: series where |D| <= 1/2, scaled exponentials elsewhere.

    Returns the three arrays and the logarithm of the factor divided out (None when nothing
    was scaled).
    """
    big = (D.real * D.real + D.imag * D.imag) > 0.25
    C, S, S2 = _series(D, derivative)
    if not big.any():
        return C, S, S2, None
    Db = D[big]
    delta = np.sqrt(Db)  # principal branch: Re >= 0
    C[big], S[big], s2 = _scaled_cosh_sinhc(Db, delta, derivative)
    if derivative:
        S2[big] = s2
    log_section = np.zeros(D.shape)
    log_section[big] = delta.real
    return C, S, S2, log_section


def _mul(A, B):
    """Entry-wise product of stacks of 2x2 matrices given as 4-tuples of arrays."""
    a00, a01, a10, a11 = A
    b00, b01, b10, b11 = B
    return (a00 * b00 + a01 * b10, a00 * b01 + a01 * b11,
            a10 * b00 + a11 * b10, a10 * b01 + a11 * b11)


def _add(A, B):
    return tuple(a + b for a, b in zip(A, B))


def _chain_product(E, dE):
    """Product E_n ... E_1 and its derivative by pairwise (tree) reduction along axis 1.

    Each level renormalises by the largest entry (a positive real, accumulated in ``norm``) so
    that nothing overflows however many sections there are.
    """
    norm = np.zeros(E[0].shape[0])
    while E[0].shape[1] > 1:
        n = E[0].shape[1]
        if n % 2:  # pad with the identity
            one, zero = np.ones_like(E[0][:, :1]), np.zeros_like(E[0][:, :1])
            E = tuple(np.concatenate([a, b], axis=1) for a, b in zip(E, (one, zero, zero, one)))
            dE = tuple(np.concatenate([a, zero], axis=1) for a in dE)
        lo = tuple(a[:, 0::2] for a in E)
        hi = tuple(a[:, 1::2] for a in E)
        dlo = tuple(a[:, 0::2] for a in dE)
        dhi = tuple(a[:, 1::2] for a in dE)
        E = _mul(hi, lo)
        dE = _add(_mul(dhi, lo), _mul(hi, dlo))
        scale = np.max([np.abs(a) for a in E], axis=0)  # per pair: (P, n/2)
        scale = np.where(scale > 0, scale, 1.0)
        norm += np.log(scale).sum(axis=1)
        E = tuple(a / scale for a in E)
        dE = tuple(a / scale for a in dE)
    return E, dE, norm
