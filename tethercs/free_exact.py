"""The exact characteristic function of a free system (the paper's theory, both planes).

The lower end is one more kind of end condition of the transmission-line chain, beside the
junctions of the bodies along the cable (:class:`tethercs.junctions.Junction`): it gives the
cable's state at its foot, entire in sigma,

* :class:`FixedEnd`: the anchor (or a prescribed-motion point), ``(y, y') = (0, 1)``;
* :class:`FreeEnd`: a free point body, ``(y, y') = (T(0), Z(sigma))``,
  ``Z = m sigma^2 + c sigma`` (the body's force balance ``Z y = T(0) y'``); a rigid one,
  ``(T(0) det B11, det B)`` (its rotation eliminated: ``det B y = T(0) B11 y'``).

The chain carries that state to the top, where the top body terminates it as in the anchored
system: ``chi = det B y(L) + T0 det B11 y'(L)`` (:class:`tethercs.exact.CharacteristicFunction`),
an entire function. A free lower body of infinite mass is the anchor: ``(T, Z)/Z -> (0, 1)``.
At ``sigma = 0`` the state is ``(T, 0)``, constant along the cable, and ``det B(0) = 0``: the
free system's position is a root at exactly zero.
"""

from __future__ import annotations

import abc
import math

import numpy as np

from .cable import _chain_product
from .errors import CaseError
from .exact import (CharacteristicFunction, Convergence, _state_change, accuracy_loop,
                    body_determinants, cable_chain, initial_segments)
from .free_glide_linear import GlideLinearModel
from .free_linear import FreeLinearModel, free_linearize, massless_eigenvalues, pendulum_rate
from .theories import PAPER, theory_for
from .validation import MAX_ADAPTIVE_SEGMENTS, check_plane

__all__ = ["EndCondition", "FixedEnd", "FreeEnd", "FreeEndChain", "FreeCharacteristicFunction",
           "GlideCharacteristicFunction", "free_characteristic", "free_region", "free_scales",
           "glide_scales", "plane_scales"]

_BLOCK = 1024  # points per tree product (memory: points x sections)


class EndCondition(abc.ABC):
    """The lower end of the chain: the cable's state at its foot, entire in sigma."""

    @abc.abstractmethod
    def start(self, sigma):
        """(y, y', dy/dsigma, dy'/dsigma) at the foot, arrays of the shape of sigma."""


class FixedEnd(EndCondition):
    """The anchor, or a point moving as prescribed: ``(0, 1)``."""

    def start(self, sigma):
        zero = np.zeros(sigma.shape, complex)
        return zero, zero + 1.0, zero, zero


class FreeEnd(EndCondition):
    """A free body: ``(T(0) det B11(sigma), det B(sigma))``, ``B`` its matrix on (y(0), and a
    rigid body's rotation); for a point body ``(T(0), Z(sigma))``."""

    def __init__(self, lower):
        self.lower = lower

    def start(self, sigma):
        low = self.lower
        det, ddet, minor, dminor = body_determinants(low.M, low.C, low.K, sigma)
        zero = np.zeros(sigma.shape, complex)
        return (zero + low.tension * minor, zero + det, zero + low.tension * dminor,
                zero + ddet)


class FreeEndChain:
    """A cable chain started from an :class:`EndCondition` instead of ``(0, 1)``: the
    ``top_state`` interface of :class:`tethercs.cable.CableChain`."""

    def __init__(self, chain, end):
        self.chain, self.end = chain, end
        self.segments, self.order = chain.segments, chain.order

    def top_state(self, sigma, derivative=True):
        sigma = np.asarray(sigma, dtype=complex)
        flat = sigma.ravel()
        parts = [self._block(flat[i:i + _BLOCK]) for i in range(0, flat.size, _BLOCK)]
        out = [np.concatenate(p).reshape(sigma.shape) for p in zip(*parts)]
        if not derivative:
            out[2] = out[3] = None
        return tuple(out)

    def _top_state_scalar(self, x):
        return tuple(complex(a[0]) if i < 4 else float(a[0])
                     for i, a in enumerate(self._block(np.array([complex(x)]))))

    def propagator(self, x):
        """The chain's 2 x 2 propagator from the foot to the top, ``(E00, E01, E10, E11)``
        divided by ``exp(log_scale)``, and ``log_scale``."""
        E, dE, log_scale = self.chain.sections(np.asarray(x, dtype=complex))
        E, _, norm = _chain_product(E, dE)
        return tuple(v[:, 0] for v in E), log_scale + norm

    def _block(self, x):
        """The whole chain's propagator (a tree product) applied to the foot's state."""
        y0, p0, dy0, dp0 = self.end.start(x)
        size = np.maximum(np.abs(y0), np.abs(p0))
        y0, p0, dy0, dp0 = (v / size for v in (y0, p0, dy0, dp0))
        E, dE, log_scale = self.chain.sections(x)
        E, dE, norm = _chain_product(E, dE)
        (a, b, c, d), (da, db, dc, dd) = ([v[:, 0] for v in E], [v[:, 0] for v in dE])
        y, p = a * y0 + b * p0, c * y0 + d * p0
        dy = da * y0 + db * p0 + a * dy0 + b * dp0
        dp = dc * y0 + dd * p0 + c * dy0 + d * dp0
        top = np.maximum(np.abs(y), np.abs(p))
        top = np.where(top > 0, top, 1.0)
        return y / top, p / top, dy / top, dp / top, log_scale + norm + np.log(size * top)


class FreeCharacteristicFunction(CharacteristicFunction):
    """chi(sigma) of one horizontal plane of a free system (see the module's text)."""

    def __init__(self, plane_model, segments, order, convergence=None, time_scale=None,
                 end=None):
        self.end = end
        super().__init__(plane_model, segments, order, convergence, time_scale)

    def _chain(self, line, segments, order):
        end = self.end if self.end is not None else FreeEnd(self.model.lower)
        self.end = end
        return FreeEndChain(cable_chain(line, segments, order), end)

    def resized(self, segments):
        return FreeCharacteristicFunction(self.model, segments, self.order,
                                          time_scale=self.time_scale, end=self.end)

    @property
    def scales(self):
        cached = self.__dict__.get("_scales")
        if cached is None:
            cached = self.__dict__["_scales"] = free_scales(self.model)
        return cached

    def __repr__(self):
        return (f"<FreeCharacteristicFunction {self.plane}: {self.segments} sections, "
                f"order {self.order}>")


class _FreeTheory:
    """What the accuracy loop asks of a theory: the function and how sections grow."""

    def __init__(self, end):
        self.end = end

    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        return FreeCharacteristicFunction(plane_model, segments, order, convergence,
                                          time_scale, end=self.end)

    @staticmethod
    def next_segments(n, error, tolerance, order):
        return 2 * n


def free_scales(plane_model):
    """The rates of a free system's plane [rad/s] (the keys of
    :func:`tethercs.exact.physical_scales`): the bodies on a massless string, the pendulum
    rate of the two bodies, the first cable mode, and a height for the search region."""
    body = massless_eigenvalues(plane_model)
    finite = body[np.isfinite(body)]
    pendulum = pendulum_rate(plane_model)
    cable_mode = math.pi / plane_model.cable.travel_time
    body_top = float(np.abs(finite.imag).max()) if finite.size else 0.0
    top = max(1.3 * body_top, 3.0 * pendulum, min(3.5 * cable_mode, 30.0 * pendulum))
    return dict(pendulum=pendulum, cable_mode=cable_mode, body=body, asymptote=0.0,
                frequency_top=top)


def free_region(function):
    """The default search region of a free system's plane: its body modes, the zero root
    and the first cable modes, and right of the imaginary axis past the bound on any root
    there (:attr:`tethercs.free_linear.FreeLine.follower_rate`; odd factors keep the edges off
    symmetric places)."""
    sc = function.scales
    body = sc["body"][np.isfinite(sc["body"])]
    left = max(1.3 * abs(min(float(body.real.min()), 0.0)) if body.size else 0.0,
               0.5 * sc["pendulum"])
    right = max(0.25 * sc["pendulum"], 0.1 * left,
                1.3 * max(float(body.real.max()), 0.0) if body.size else 0.0,  # divergence
                1.3 * function.model.cable.follower_rate)  # the friction's bound
    top = sc["frequency_top"]
    return (-left * 1.0137, right * 1.0091, -top * 1.0073, top * 1.0073)


def free_characteristic(sys, plane, *, tolerance=None, segments=None, order=4, end=None,
                        probes=None, in_plane=None):
    """The characteristic function of one horizontal plane of a free system.

    Parameters
    ----------
    sys : TetheredSystem, FreeEquilibrium or FreeLinearModel
        With ``lower_end.kind = "free"``.
    plane : {"longitudinal", "lateral"}
        The body's x-z or y-z plane (alike in a vertical stream, but for the inertia).
    tolerance : float, optional
        Relative accuracy of the roots (default ``analysis.tolerance``).
    segments : int, optional
        Fixed cable sections instead of the accuracy loop.
    order : {2, 4}
    end : EndCondition, optional
        Another lower end for the same cable and top body (:class:`FixedEnd`: the lower end
        held, a prescribed-motion point); default the free lower body.
    probes : array_like, optional
        Complex frequencies [rad/s] the accuracy is measured at, besides the default ones.
    in_plane : {"delaurier"}, optional
        On a glide path the longitudinal plane takes the paper's theory only (the line
        curves: the curvature-coupled theory is not built there); default
        ``analysis.in_plane``, refused when it is "coupled".

    Returns
    -------
    FreeCharacteristicFunction
        A :class:`GlideCharacteristicFunction` on a glide path.
    """
    check_plane(plane)
    lin = sys if isinstance(sys, (FreeLinearModel, GlideLinearModel)) else free_linearize(sys)
    if getattr(lin, "is_glide", False):
        return _glide_characteristic(lin, plane, tolerance, segments, order, end, probes,
                                     in_plane)
    pm = lin.plane(plane)
    end = FreeEnd(pm.lower) if end is None else end
    scale = free_scales(pm)
    return _function(_FreeTheory(end), pm, scale, lin, tolerance, segments, order, probes,
                     accuracy_loop)


def _function(theory, pm, scale, lin, tolerance, segments, order, probes, loop):
    """The theory's function on ``segments``, else by the accuracy ``loop``, measured at the
    default probes of the ``scale`` and the given ones."""
    if tolerance is None:
        tolerance = lin.equilibrium.system.analysis.tolerance
    default = np.array([1j * scale["pendulum"], 1j * scale["frequency_top"],
                       (-0.5 + 0.5j) * scale["frequency_top"],
                       (0.3 + 0.7j) * scale["frequency_top"]])
    probes = default if probes is None else np.concatenate(
        [default, np.atleast_1d(np.asarray(probes, dtype=complex))])
    if segments is not None:
        conv = Convergence(int(segments), order, tolerance, 0.0, probes, fixed=True)
        return theory.function(pm, segments, order, conv)
    return loop(pm, tolerance, order, probes, None, theory)


# -- the glide path -----------------------------------------------------------------------

class _LineChain:
    """The line's propagator from the foot to the top, ``E(sigma)`` and ``dE/dsigma``
    divided by ``exp(log_scale)``: the state the glide path's function terminates."""

    def __init__(self, chain):
        self.chain = chain
        self.segments, self.order = chain.segments, chain.order

    def top_state(self, sigma, derivative=True):
        """(E entries (E00, E01, E10, E11), their derivatives or None, log_scale), each of
        the shape of ``sigma``."""
        sigma = np.asarray(sigma, dtype=complex)
        flat = sigma.ravel()
        parts = [self._block(flat[i:i + _BLOCK]) for i in range(0, flat.size, _BLOCK)]
        E, dE, log_scale = (np.concatenate(p, axis=-1) for p in zip(*parts))
        shape = sigma.shape
        return (tuple(e.reshape(shape) for e in E),
                tuple(e.reshape(shape) for e in dE) if derivative else None,
                log_scale.reshape(shape))

    def _block(self, x):
        E, dE, log_scale = self.chain.sections(x)
        E, dE, norm = _chain_product(E, dE)
        return (np.array([v[:, 0] for v in E]), np.array([v[:, 0] for v in dE]),
                log_scale + norm)


class GlideCharacteristicFunction(FreeCharacteristicFunction):
    """chi(sigma) = det A(sigma) of one plane of a gliding free system
    (:mod:`tethercs.free_glide_linear`), vectorised over sigma.

    ``A = M sigma^2 + C sigma + K`` but for the two rows where the line's propagator ``E``
    from the foot to the top enters, ``(q, q')(L) - E (q, q')(0) = 0``: entire, as ``E`` is.
    Evaluated with those two rows divided by the propagator's scale and every row by its
    size at ``|sigma|`` (positive real factors, carried in the logarithm of the scale);
    ``chi'/chi`` is the sum over columns of the determinants with that column
    differentiated, divided by chi (no solve: exact where ``A`` is singular too).

    The two roots at zero (the translations in the plane; across it the translation and the
    heading) hold by the symmetries of the theory: chi and chi' vanish at 0 (to rounding
    in the plane, where both translations are exact in the discretised line; across it the
    heading's Jordan partner is exact in the continuous line, to the integration's error in
    the discretised one), so the root search counts them (:func:`tethercs.roots.free_roots`).
    """

    def __init__(self, plane_model, segments, order, convergence=None, time_scale=None):
        self.model, self.plane = plane_model, plane_model.plane
        self.segments, self.order = int(segments), int(order)
        self.convergence, self.time_scale, self.end = convergence, time_scale, None
        self.chain = _LineChain(cable_chain(plane_model.cable, self.segments, self.order))
        self._M, self._C, self._K = (np.asarray(a, dtype=float)
                                     for a in (plane_model.M, plane_model.C, plane_model.K))
        self._T0 = float(plane_model.tension_top)

    def resized(self, segments):
        return GlideCharacteristicFunction(self.model, segments, self.order,
                                           time_scale=self.time_scale)

    @property
    def scales(self):
        cached = self.__dict__.get("_scales")
        if cached is None:
            cached = self.__dict__["_scales"] = glide_scales(self.model)
        return cached

    def __repr__(self):
        return (f"<GlideCharacteristicFunction {self.plane}: {self.segments} sections, "
                f"order {self.order}>")

    def evaluate(self, s, derivative=True):
        s = np.asarray(s, dtype=complex)
        return self._terminate(self.chain.top_state(s, derivative), s, derivative)

    def log_derivative_at(self, s):
        return complex(self.evaluate(np.array([complex(s)]))[1][0])

    def from_top_state(self, state, s):
        return self._terminate(state, np.asarray(s, dtype=complex), False)[0]

    def cable_stiffness(self, s):
        raise NotImplementedError("a glide path's line has no single end stiffness: its "
                                  "ends' tension and displacements couple (det A)")

    def _terminate(self, state, s, derivative):
        """(chi scaled, chi'/chi or None, log_scale) from the propagator's state."""
        A, dA, log_scale, _ = self.scaled_matrix(state, s, derivative)
        value = np.linalg.det(A)
        shape = s.shape
        if not derivative:
            return value.reshape(shape), None, log_scale.reshape(shape)
        dvalue = 0.0
        for j in range(A.shape[1]):  # the sum over columns of det with that one differentiated
            column = A.copy()
            column[:, :, j] = dA[:, :, j]
            dvalue = dvalue + np.linalg.det(column)
        with np.errstate(divide="ignore", invalid="ignore"):
            logd = dvalue / value
        return value.reshape(shape), logd.reshape(shape), log_scale.reshape(shape)

    def scaled_matrix(self, state, s, derivative=False):
        """``D A(s)`` (and ``D A'(s)``) on the points ``s`` (flattened), ``D`` a positive
        row scaling, ``log(1/det D)`` (``det A = det(D A) exp(log_scale)``) and the size
        each row is divided by (the propagator's rows also by its scale)."""
        E, dE, log_scale = state
        x = s.reshape(-1)[:, None, None]
        M, C, K = self._M, self._C, self._K
        A = (M * x + C) * x + K
        size = (np.abs(M) * np.abs(x)**2 + np.abs(C) * np.abs(x) + np.abs(K)).max(axis=2)
        rows, foot = self.model.line_rows, list(self.model.foot)
        unscale = np.exp(-log_scale.reshape(-1))[:, None]
        for r, e in zip(rows, ((E[0], E[1]), (E[2], E[3]))):
            A[:, r] *= unscale
            A[:, r, foot] = -np.stack([v.reshape(-1) for v in e], axis=-1)
            size[:, r] = np.abs(A[:, r]).max(axis=1)
        size = np.where(size > 0, size, 1.0)
        A /= size[:, :, None]
        log_scale = 2.0 * log_scale.reshape(-1) + np.log(size).sum(axis=1)
        if not derivative:
            return A, None, log_scale, size
        dA = 2.0 * M * x + C + 0.0 * x
        for r, e in zip(rows, ((dE[0], dE[1]), (dE[2], dE[3]))):
            dA[:, r] *= unscale
            dA[:, r, foot] = -np.stack([v.reshape(-1) for v in e], axis=-1)
        return A, dA / size[:, :, None], log_scale, size


def plane_scales(lin, plane):
    """The rates of one plane of a free system's linear model (:func:`free_scales`, or
    :func:`glide_scales` on a glide path)."""
    if getattr(lin, "is_glide", False):
        return glide_scales(lin.glide_plane(plane))
    return free_scales(lin.plane(plane))


def glide_scales(plane_model):
    """The rates of a gliding system's plane [rad/s] (the keys of :func:`free_scales`): the
    eigenvalues of the plane with its line as a massless string (its propagator at
    ``sigma = 0``), the two bodies' swing on that string, the line's first mode and a
    height for the search region."""
    from scipy.linalg import eig

    pm = plane_model
    E, _, log_scale = GlideCharacteristicFunction(pm, 1, 2).chain.top_state(np.zeros(1),
                                                                             False)
    E = np.array([e[0].real for e in E]).reshape(2, 2) * math.exp(float(log_scale[0]))
    K = np.array(pm.K, dtype=float)
    K[np.ix_(pm.line_rows, pm.foot)] = -E
    n = K.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -pm.C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), pm.M]])
    body = eig(A, B, right=False)
    top, low = pm.masses
    pendulum = math.sqrt(pm.cable.static_stiffness * (1.0 / top + 1.0 / low))
    cable_mode = math.pi / pm.cable.travel_time
    finite = body[np.isfinite(body)]
    body_top = float(np.abs(finite.imag).max()) if finite.size else 0.0
    top = max(1.3 * body_top, 3.0 * pendulum, min(3.5 * cable_mode, 30.0 * pendulum))
    return dict(pendulum=pendulum, cable_mode=cable_mode, body=finite,
                asymptote=pm.cable.asymptote, frequency_top=top)


class _GlideTheory:
    """The accuracy loop's theory of a glide path: the function, sections doubled."""

    @staticmethod
    def function(plane_model, segments, order, convergence=None, time_scale=None):
        return GlideCharacteristicFunction(plane_model, segments, order, convergence,
                                           time_scale)

    next_segments = staticmethod(_FreeTheory.next_segments)


def _glide_loop(pm, tolerance, order, probes, time_scale, theory):
    """:func:`tethercs.exact.accuracy_loop` with the glide path's scale."""
    n = initial_segments(pm, probes, order)
    memo = dict(scale=glide_scales(pm)["pendulum"])
    while True:
        error = _state_change(pm, n, order, probes, theory, memo)
        if error <= tolerance or 2 * n > MAX_ADAPTIVE_SEGMENTS:
            break
        n = theory.next_segments(n, error, tolerance, order)
    return theory.function(pm, n, order, Convergence(n, order, tolerance, error, probes),
                           time_scale)


def _glide_characteristic(lin, plane, tolerance, segments, order, end, probes, in_plane):
    """:func:`free_characteristic` on a glide path (the paper's theory)."""
    if end is not None:
        raise CaseError("end", end, "None on a glide path: its lower end is the free body")
    theory = theory_for(lin, plane, in_plane)
    if theory is not PAPER:
        raise CaseError("in_plane" if in_plane is not None else "analysis.in_plane",
                        theory.name,
                        "'delaurier' on a glide path (set analysis.in_plane = 'delaurier'): "
                        "the line curves there, and the curvature-coupled theory of a free "
                        "system's glide is not built yet (its exact model is the paper's)")
    pm = lin.glide_plane(plane)
    return _function(_GlideTheory(), pm, glide_scales(pm), lin, tolerance, segments, order,
                     probes, _glide_loop)
