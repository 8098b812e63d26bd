"""The exact (transcendental) characteristic function of each plane.

The body's end condition in one plane is ``A(sigma) q = 0`` with

    A(sigma) = B(sigma) + T0 (y'(L)/y(L)) e1 e1^T,   B(sigma) = M sigma^2 + C sigma + K,

where y is the cable's mode shape from the anchor (tethercs.cable) and the body matrices come from
the LinearModel. Its determinant has poles where the cable clamped at the top resonates
(y(L) = 0); multiplied by y(L) it becomes the entire function

    chi(sigma) = y(L) det B(sigma) + T0 y'(L) det B11(sigma),

B11 being B without its first row and column. Every root of chi is a characteristic root of the
cable-body system. chi is returned divided by a positive real factor (see tethercs.cable), which
keeps it finite for any cable length and frequency and leaves its zeros, the zero-contours of its
real and imaginary parts and its argument unchanged; the logarithmic derivative chi'/chi, which
Newton's method and the argument principle use, is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cable import discretize, polynomial_top_state
from .junctions import discretize_with_junctions, junction_eigenvalues, junctions_of
from .validation import (IN_PLANE_MODELS, MAX_ADAPTIVE_SEGMENTS, check_in_plane,  # noqa: F401
                         check_order, check_plane, check_planes, check_segments,
                         check_tolerance)

__all__ = ["characteristic", "CharacteristicFunction", "Convergence", "polynomial_characteristic"]

_MAX_SEGMENTS = MAX_ADAPTIVE_SEGMENTS


@dataclass(frozen=True)
class Convergence:
    """How accurately the cable is integrated.

    Attributes
    ----------
    segments, order : int
        Sections of the cable and Magnus order of each.
    tolerance : float
        Relative accuracy asked for.
    estimated_error : float
        Estimated relative error of roots: for a function, the change of the Newton correction
        chi/chi' at the probe frequencies when the sections are halved (how far roots near
        them move); for a root set, the change of the roots themselves.
    probes : ndarray
        The complex frequencies [rad/s] where it was measured.
    fixed : bool
        True when the segment count was given by the user (no adaptation).
    """

    segments: int
    order: int
    tolerance: float
    estimated_error: float
    probes: np.ndarray
    fixed: bool = False

    @property
    def met(self):
        return self.estimated_error <= self.tolerance

    def __str__(self):
        how = "fixed" if self.fixed else "chosen"
        return (f"{self.segments} cable sections ({how}), Magnus order {self.order}: estimated "
                f"relative error {self.estimated_error:.1e} (tolerance {self.tolerance:.0e})")


class CharacteristicFunction:
    """The entire characteristic function chi(sigma) of one plane, vectorised over sigma.

    Calling it returns chi divided by a positive real factor (finite everywhere); see
    :meth:`evaluate` for its logarithm of scale and logarithmic derivative, and :meth:`entire`
    for chi itself.

    Every theory's chi has one form, ``chi(s) = sum_k c_k(s) p_k(s)``: ``p`` the cable's top
    state (here ``(y, y')``; the coupled theory's the exterior product of its anchor
    solutions), ``c`` the body's termination of it (here ``(det B, T0 det B11)``). A theory
    gives :meth:`_top` and :meth:`_coefficients` (and their one-point forms); evaluation,
    Newton steps and the root finder's perturbed terminations are written once, here.

    Parameters
    ----------
    plane_model : tethercs.linear.PlaneModel
    segments : int
    order : {2, 4}
    convergence : Convergence, optional
    """

    in_plane = "delaurier"  # the theory it belongs to (tethercs.theories)

    def __init__(self, plane_model, segments, order, convergence=None, time_scale=None):
        self.model = plane_model
        self.time_scale = time_scale
        self.plane = plane_model.plane
        self.segments = int(segments)
        self.order = int(order)
        self.convergence = convergence
        self.chain = self._chain(plane_model.cable, self.segments, self.order)
        self._M, self._C, self._K = self._body_matrices(plane_model)
        self._T0 = float(plane_model.tension_top)

    @staticmethod
    def _chain(line, segments, order):
        """The theory's cable chain (the paper's: the mode shape y and its slope)."""
        return cable_chain(line, segments, order)

    @staticmethod
    def _body_matrices(plane_model):
        """The body's M, C, K in the theory's coordinates (the paper's plane matrices)."""
        return tuple(np.asarray(a, dtype=float)
                     for a in (plane_model.M, plane_model.C, plane_model.K))

    @property
    def scales(self):
        """The plane's physical rates (see :func:`physical_scales`), computed once."""
        cached = self.__dict__.get("_scales")
        if cached is None:
            cached = self.__dict__["_scales"] = physical_scales(self.model)
        return cached

    def resized(self, segments):
        """The same function on another number of cable sections."""
        return CharacteristicFunction(self.model, segments, self.order,
                                      time_scale=self.time_scale)

    def __repr__(self):
        return (f"<CharacteristicFunction {self.plane}: {self.segments} sections, "
                f"order {self.order}>")

    def __call__(self, s):
        """chi(s) up to a positive real factor, for complex ``s`` [rad/s] (any shape)."""
        return self.evaluate(s, derivative=False)[0]

    def evaluate(self, s, derivative=True):
        """Scaled value, logarithmic derivative and logarithm of the scale.

        Parameters
        ----------
        s : complex array_like
            Laplace variable [rad/s].
        derivative : bool
            Also return chi'/chi.

        Returns
        -------
        value : complex ndarray
            chi(s) * exp(-log_scale).
        log_derivative : complex ndarray or None
            chi'(s)/chi(s) [s/rad].
        log_scale : float ndarray
        """
        s = np.asarray(s, dtype=complex)
        p, dp, log_scale = self._top(s, derivative)
        c, dc = self._coefficients(s, derivative)
        value = combination(c, p)
        if not derivative:
            return value, None, log_scale
        dvalue = combination(dc, p) + combination(c, dp)
        with np.errstate(divide="ignore", invalid="ignore"):
            return value, dvalue / value, log_scale

    def evaluate_pairs(self, s, derivative=True):
        """:meth:`evaluate`, each pair of conjugate points evaluated once.

        chi has real coefficients, so ``chi(conj s) = conj chi(s)`` with the same positive
        factor and ``chi'/chi`` conjugated too. The root finder's grids, boundaries and
        Newton iterates are symmetric about the real axis: folding the points below it onto
        their mirror images halves its work. Points that do not pair are evaluated as by
        :meth:`evaluate`.
        """
        s = np.asarray(s, dtype=complex)
        if not ((s.imag < 0).any() and (s.imag > 0).any()):  # nothing to pair
            return self.evaluate(s, derivative)
        unique, inverse, lower = conjugate_pairs(s)
        if unique.size == s.size:
            return self.evaluate(s, derivative)
        value, logd, log_scale = self.evaluate(unique, derivative)
        value = unfolded(value, inverse, lower).reshape(s.shape)
        if logd is not None:
            logd = unfolded(logd, inverse, lower).reshape(s.shape)
        return value, logd, log_scale[inverse].reshape(s.shape)

    def log_derivative(self, s):
        """chi'(s)/chi(s) [s/rad]."""
        return self.evaluate(s)[1]

    def log_derivative_at(self, s):
        """chi'(s)/chi(s) at one complex s, in plain Python arithmetic (Newton steps)."""
        s = complex(s)
        p, dp = self._top_at(s)
        c, dc = self._coefficients_at(s)
        value = combination(c, p)
        dvalue = combination(dc, p) + combination(c, dp)
        return dvalue / value if value != 0 else complex("nan")

    def newton_step(self, s):
        """The Newton correction chi(s)/chi'(s) [rad/s]."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / self.evaluate(s)[1]

    def entire(self, s):
        """chi(s) and chi'(s) unscaled (may overflow far from the origin on long cables)."""
        value, logd, log_scale = self.evaluate(s)
        scale = np.exp(log_scale)
        return value * scale, value * logd * scale

    def log_abs(self, s):
        """log|chi(s)|, finite wherever chi is nonzero."""
        value, _, log_scale = self.evaluate(s, derivative=False)
        with np.errstate(divide="ignore"):
            return np.log(np.abs(value)) + log_scale

    def cable_stiffness(self, s):
        """The cable's normal dynamic stiffness at the top, T0 y'(L)/y(L) [N/m] (shape of
        ``s``)."""
        y, yp, *_ = self.chain.top_state(np.asarray(s, dtype=complex), derivative=False)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._T0 * yp / y

    def cable_stiffness_matrix(self, s):
        """The cable's dynamic stiffness at the top as a matrix over the theory's attachment
        displacements [N/m]: shape ``s.shape + (k, k)``; here k = 1 (the normal displacement)."""
        return self.cable_stiffness(s)[..., None, None]

    def from_top_state(self, state, s):
        """chi(s), scaled as :meth:`evaluate`, from ``chain.top_state(s, False)``: the body's
        termination of a given cable state (the root finder perturbs the body alone)."""
        return combination(self._coefficients(np.asarray(s, dtype=complex), False)[0],
                           self._state_of(state))

    # The theory's part: the top state p and the body's coefficients c of chi = sum c_k p_k

    def _top(self, s, derivative):
        """(p, dp/ds or None, log_scale) at the points ``s``: here ``p = (y, y')``."""
        y, yp, dy, dyp, log_scale = self.chain.top_state(s, derivative)
        return (y, yp), (None if dy is None else (dy, dyp)), log_scale

    def _top_at(self, s):
        """(p, dp/ds) at one complex ``s``, as Python numbers."""
        y, yp, dy, dyp, _ = self.chain._top_state_scalar(s)
        return (y, yp), (dy, dyp)

    @staticmethod
    def _state_of(state):
        """p from the chain's ``top_state(s, False)``."""
        return state[0], state[1]

    def _coefficients(self, s, derivative):
        """(c, dc/ds or None) at the points ``s``: here ``(det B, T0 det B11)``."""
        det, ddet, minor, dminor = self._body_determinants(s, derivative)
        T0 = self._T0
        return (det, T0 * minor), (None if ddet is None else (ddet, T0 * dminor))

    def _coefficients_at(self, s):
        """(c, dc/ds) at one complex ``s``, as Python numbers."""
        det, ddet, minor, dminor = self._body_determinants_at(s, True)
        return (det, self._T0 * minor), (ddet, self._T0 * dminor)

    def _body_determinants(self, s, derivative):
        """det B, d det B/ds, det B11 and its derivative, entry-wise over s."""
        if s.size == 1:  # Newton steps: plain Python numbers avoid numpy's per-call cost
            out = self._body_determinants_at(complex(s.ravel()[0]), derivative)
            return tuple(None if v is None else np.full(s.shape, v) for v in out)
        return body_determinants(self._M, self._C, self._K, s, derivative)

    def _body_determinants_at(self, s, derivative):
        lists = self.__dict__.get("_lists")
        if lists is None:
            lists = self.__dict__["_lists"] = tuple(a.tolist() for a in (self._M, self._C,
                                                                           self._K))
        return body_determinants(*lists, s, derivative)


def conjugate_pairs(s):
    """The points ``s`` folded onto the closed upper half-plane, each once.

    Returns
    -------
    unique : complex ndarray, 1-D
        Sorted distinct points with ``Im >= 0``.
    inverse : int ndarray
        ``s.ravel()[i]`` is ``unique[inverse[i]]``, conjugated where ``lower[i]``.
    lower : bool ndarray
    """
    flat = np.asarray(s, dtype=complex).ravel()
    lower = flat.imag < 0
    unique, inverse = np.unique(np.where(lower, flat.conj(), flat), return_inverse=True)
    return unique, inverse.ravel(), lower


def unfolded(values, inverse, lower):
    """Values at the points of :func:`conjugate_pairs` carried back to the original points
    (conjugated where the point was mirrored): ``values(conj s) = conj values(s)``."""
    out = values[inverse]
    out[lower] = out[lower].conj()
    return out


def combination(c, p):
    """``sum_k c_k p_k``: chi from the body's coefficients and the cable's top state."""
    total = c[0] * p[0]
    for ck, pk in zip(c[1:], p[1:]):
        total = total + ck * pk
    return total


def cable_chain(line, segments, order):
    """The discretised cable line, computed once per (line, segments, order).

    Sampling the equilibrium along the cable is the costly part of building a characteristic
    function; accuracy loops and refinements ask for the same chains again.
    """
    cache = line.__dict__.setdefault("_chains", {})
    key = (int(segments), int(order))
    if key not in cache:
        cache[key] = (discretize_with_junctions(line, segments, order) if junctions_of(line)
                      else discretize(line, segments, order))
    return cache[key]


def polynomial_characteristic(chain, M, C, K, tension_top, s, squarings):
    """chi(s) by the polynomial recurrence, on any number type (numpy complex or RealPair).

    The same function as :class:`CharacteristicFunction` computes, divided by the positive
    constant ``exp(sum(chain.half_trace))`` instead of its s-dependent scale; written with ``+``,
    ``-`` and ``*`` only, so that CasADi expressions for the chain, the body matrices and s give
    the optimiser this function with exact derivatives.

    Parameters
    ----------
    chain : CableChain or object with the same per-section arrays
    M, C, K : nested sequences (n x n) of numbers or expressions
    tension_top : number or expression
    s : complex ndarray or RealPair
    squarings : sequence of int
        See :func:`tethercs.cable.squarings_for`.
    """
    y, yp = polynomial_top_state(chain, s, squarings)
    return terminated(y, yp, M, C, K, tension_top, s)


def terminated(y, yp, M, C, K, tension_top, s):
    """chi = y det B(s) + T0 y' det B11(s) from the cable's top state, on any number type."""
    det, _, minor, _ = body_determinants(M, C, K, s, derivative=False)
    return y * det + yp * minor * tension_top


def body_determinants(M, C, K, s, derivative=True):
    """det B, d det B/ds, det B11 and its derivative, with B = M s^2 + C s + K.

    Generic: ``M[i][j]`` (and C, K) may be numbers, arrays broadcasting against ``s`` (a stack
    of models, indexed ``[i][j]`` over its last axis), or CasADi expressions with ``s`` a
    RealPair on the left of every product. The derivatives are None without ``derivative``.
    """
    n = len(M)
    B = [[(s * M[i][j] + C[i][j]) * s + K[i][j] for j in range(n)] for i in range(n)]
    det, minor = _det(B), _det([row[1:] for row in B[1:]])
    if not derivative:
        return det, None, minor, None
    dB = [[s * M[i][j] * 2.0 + C[i][j] for j in range(n)] for i in range(n)]
    return det, _ddet(B, dB), minor, _ddet([r[1:] for r in B[1:]], [r[1:] for r in dB[1:]])


def _det(B):
    """Determinant of a 1x1, 2x2 or 3x3 matrix of arrays (nested lists), entry-wise."""
    n = len(B)
    if n == 0:
        return 1.0
    if n == 1:
        return B[0][0]
    if n == 2:
        return B[0][0] * B[1][1] - B[0][1] * B[1][0]
    return (B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1])
            - B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0])
            + B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]))


def _ddet(B, dB):
    """Derivative of det B: the sum over columns of det with that column differentiated."""
    n = len(B)
    total = 0.0
    for j in range(n):
        total = total + _det([[dB[i][k] if k == j else B[i][k] for k in range(n)]
                              for i in range(n)])
    return total


def plane_function(lin, plane, theory, tolerance, segments, order, probes):
    """The characteristic function of ``theory`` (a :class:`~tethercs.theories.CableTheory`,
    chosen by the caller) for one plane of a linear model: on ``segments`` sections, else by
    the accuracy loop; the numerics of :func:`tethercs.characteristic`."""
    pm = lin.plane(plane)
    probes = default_probes(pm) if probes is None else np.atleast_1d(
        np.asarray(probes, dtype=complex))
    if segments is not None:
        segments = check_segments(segments)
        error = _state_change(pm, segments, order, probes, theory)
        conv = Convergence(segments, order, tolerance, error, probes, fixed=True)
        return theory.function(pm, segments, order, conv, lin.time_scale)
    return accuracy_loop(pm, tolerance, order, probes, lin.time_scale, theory)


def accuracy_loop(plane_model, tolerance, order, probes, time_scale, theory):
    """The characteristic function of ``theory`` with sections increased (by the theory's
    rule) until the probes meet the tolerance: the one accuracy loop of every theory
    (:func:`tethercs.exact.accurate_function` chooses the paper's theory by default)."""
    n = initial_segments(plane_model, probes, order)
    memo = dict(scale=physical_scales(plane_model)["pendulum"])  # and the steps of each n
    while True:
        error = _state_change(plane_model, n, order, probes, theory, memo)
        if error <= tolerance or 2 * n > _MAX_SEGMENTS:
            break
        n = theory.next_segments(n, error, tolerance, order)
    conv = Convergence(n, order, tolerance, error, probes)
    return theory.function(plane_model, n, order, conv, time_scale)


def default_probes(plane_model):
    """Frequencies [rad/s] that span the system's dynamics: body modes and first cable modes."""
    scales = physical_scales(plane_model)
    top = scales["frequency_top"]
    return np.array([1j * scales["pendulum"], 1j * top, -0.5 * top + 0.5j * top,
                     0.3 * top + 0.7j * top])


def physical_scales(plane_model):
    """Characteristic rates [rad/s] of a plane: pendulum, cable modes, body modes, chain.

    Returns
    -------
    dict
        ``pendulum``: sqrt(T0/(m_eff L)); ``cable_mode``: pi/travel time (first cable mode);
        ``body``: the eigenvalues of the body on a massless string (complex array);
        ``asymptote``: abscissa of the high-frequency root chain; ``frequency_top``: a frequency
        above the body modes and the first three cable modes. Computed once per plane model
        (a root search asks for them from several functions and regions).
    """
    cached = plane_model.__dict__.get("_physical_scales")
    if cached is None:
        cached = plane_model.__dict__["_physical_scales"] = _physical_scales(plane_model)
    return cached


def _physical_scales(plane_model):
    cable = plane_model.cable
    T0, L = plane_model.tension_top, cable.length
    body = np.concatenate([massless_string_eigenvalues(plane_model),
                           junction_eigenvalues(plane_model)])  # and the bodies along it
    m_eff = max(float(plane_model.M[0, 0]), 1e-300)
    pendulum = math.sqrt(T0 / (m_eff * L))
    cable_mode = math.pi / cable.travel_time
    finite = body[np.isfinite(body)]
    body_top = float(np.abs(finite.imag).max()) if finite.size else 0.0
    return dict(pendulum=pendulum, cable_mode=cable_mode, body=body,
                asymptote=float(cable.asymptote),
                frequency_top=max(3.5 * cable_mode, 1.3 * body_top, 3.0 * pendulum))


def massless_string_eigenvalues(plane_model):
    """Eigenvalues of the body's quadratic eigenproblem with a massless string (T0/L)."""
    M, C = np.asarray(plane_model.M, float), np.asarray(plane_model.C, float)
    K = np.array(plane_model.K, dtype=float)
    K[0, 0] += plane_model.tension_top / plane_model.cable.length
    n = M.shape[0]
    from scipy.linalg import eig

    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    Bm = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    return eig(A, Bm, right=False)


def initial_segments(plane_model, probes, order):
    """A first section count: a few sections per wavelength at the fastest probe."""
    tau = plane_model.cable.travel_time
    waves = tau * float(np.abs(probes).max()) / (2 * math.pi)
    per_wave = 4 if order == 4 else 16
    n = max(4, int(math.ceil(per_wave * waves)))
    return 1 << (n - 1).bit_length()


def _state_change(plane_model, n, order, probes, theory, memo=None):
    """Estimated relative root error of n sections: the change of the Newton correction.

    Near a probe, chi/chi' is the distance to the nearby roots; how much it moves when the
    sections are halved is how much those roots move. Measured relative to max(|probe|,
    pendulum frequency), as the root tolerance is. ``memo`` (a dict, for an accuracy loop on
    the same model and probes) keeps the scale and each section count's Newton steps: a
    doubling loop evaluates each count once.
    """
    memo = {} if memo is None else memo
    if "scale" not in memo:
        memo["scale"] = physical_scales(plane_model)["pendulum"]
    scale = memo["scale"]
    for k in (n, 2 * n):
        if k not in memo:
            memo[k] = theory.function(plane_model, k, order).newton_step(probes)
    steps = [memo[n], memo[2 * n]]
    change = np.abs(steps[1] - steps[0]) / np.maximum(np.abs(probes), scale)
    return float(change.max()) * 2**order / (2**order - 1)


# The entry points that choose a theory live above the theories (tethercs.entry_points).
_MOVED = {name: "entry_points" for name in ("characteristic", "refined_function",
                                             "accurate_function")}


def __getattr__(name):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(f"{__package__}.{_MOVED[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
