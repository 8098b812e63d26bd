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
from .exact import (CharacteristicFunction, Convergence, accuracy_loop, body_determinants,
                    cable_chain)
from .free_linear import FreeLinearModel, free_linearize, massless_eigenvalues, pendulum_rate
from .validation import check_plane

__all__ = ["EndCondition", "FixedEnd", "FreeEnd", "FreeEndChain", "FreeCharacteristicFunction",
           "free_characteristic", "free_region", "free_scales"]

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
                        probes=None):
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

    Returns
    -------
    FreeCharacteristicFunction
    """
    check_plane(plane)
    lin = sys if isinstance(sys, FreeLinearModel) else free_linearize(sys)
    pm = lin.plane(plane)
    end = FreeEnd(pm.lower) if end is None else end
    theory = _FreeTheory(end)
    if tolerance is None:
        tolerance = lin.equilibrium.system.analysis.tolerance
    scale = free_scales(pm)
    default = np.array([1j * scale["pendulum"], 1j * scale["frequency_top"],
                       (-0.5 + 0.5j) * scale["frequency_top"],
                       (0.3 + 0.7j) * scale["frequency_top"]])
    probes = default if probes is None else np.concatenate(
        [default, np.atleast_1d(np.asarray(probes, dtype=complex))])
    if segments is not None:
        conv = Convergence(int(segments), order, tolerance, 0.0, probes, fixed=True)
        return theory.function(pm, segments, order, conv)
    return accuracy_loop(pm, tolerance, order, probes, None, theory)

