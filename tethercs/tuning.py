"""Controller design on the exact plant: tune a controller's parameters for the closed-loop
dominant root, with margin and actuator-gain constraints, and certify the result.

:func:`tune` searches the parameters of a controller family (PID gains, static output
feedback gains, a lead-lag's zero and pole: any function from parameters to a python-control
controller) by Nelder-Mead on the spectral abscissa of the exact closed loop. Each candidate's
roots are the lumped closed loop's rightmost eigenvalues (24 cable elements, microseconds)
polished by Newton's method on the exact closed-loop characteristic function; its stability
margin and peak controller gain are read on the frequencies that resolve the exact plant (the
adaptive grid of :mod:`tethercs.margins`, on which the controller, a low-order rational
function, is smooth). The result is checked afresh: a certified root search of the tuned loop
and its exact margins (:func:`tethercs.loop_margins`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .errors import CaseError

__all__ = ["tune", "TuningResult", "pid_family", "lead_lag_family", "static_gain_family"]

_SAFETY = 1.01  # the margin asked of the search, relative to the constraint (grid reading)
_PENALTY = 100.0  # weight of a constraint violation, in units of the starting abscissa
_SEEDS = 6  # rightmost lumped eigenvalues polished on the exact function


def pid_family(inputs, outputs, derivative_filter, integral=True):
    """Parameters ``(kp, ki, kd)`` -> ``kp + ki/s + kd s/(1 + tf s)`` (see
    :func:`tethercs.controllers.pid`); without ``integral``, ``(kp, kd)`` of a PD."""
    from .controllers import pid

    def family(p):
        kp, ki, kd = p if integral else (p[0], 0.0, p[1])
        return pid(kp, ki, kd, derivative_filter, inputs=inputs, outputs=outputs)
    return family


def lead_lag_family(inputs, outputs):
    """Parameters ``(k, z, p)`` -> ``k (s + z)/(s + p)`` [z, p in rad/s]."""
    import control

    def family(p):
        k, zero, pole = p
        return control.tf([k, k * zero], [1.0, pole], inputs=inputs, outputs=outputs)
    return family


def static_gain_family(inputs, outputs):
    """Parameters: the entries of a static output-feedback gain, row by row
    (``len(outputs) x len(inputs)``)."""
    import control

    ins = [inputs] if isinstance(inputs, str) else list(inputs)
    outs = [outputs] if isinstance(outputs, str) else list(outputs)

    def family(p):
        return control.ss([], [], [], np.reshape(p, (len(outs), len(ins))), inputs=ins,
                          outputs=outs)
    return family


@dataclasses.dataclass(frozen=True, eq=False)
class TuningResult:
    """A tuned controller and its check on the exact closed loop.

    Attributes
    ----------
    parameters : ndarray
        The tuned parameters.
    controller : control.StateSpace
    loop : ClosedLoop
    initial_abscissa, final_abscissa : float
        Spectral abscissa [1/s] of the closed loop with the starting and the tuned parameters,
        from certified root searches.
    roots : RootSet
        The tuned closed loop's certified roots.
    margins : LoopMargins or None
        The tuned loop's exact margins (one channel), else None.
    peak_gain : float
        The controller's largest gain over the frequencies searched.
    met : bool
        The roots are certified and every constraint holds on the exact loop.
    evaluations : int
        Candidates evaluated.
    """

    parameters: np.ndarray
    controller: object = dataclasses.field(repr=False)
    loop: object = dataclasses.field(repr=False)
    initial_abscissa: float
    final_abscissa: float
    roots: object = dataclasses.field(repr=False)
    margins: object = dataclasses.field(repr=False)
    peak_gain: float
    met: bool
    evaluations: int


class _Candidate:
    """The cheap reading of one candidate: polished exact roots, grid margin and gain."""

    def __init__(self, base, family, sign, elements):
        from .lumped import lumped_ss
        from .margins import _limits, adaptive_grid

        self.base, self.family, self.sign = base, family, sign
        self.open = base.characteristic().open
        plant = lumped_ss(base.model, base.plane, elements=elements, inputs=base.inputs,
                          outputs=base.outputs, in_plane=base.in_plane)
        self.plant = plant
        self.omega, self.G = adaptive_grid(lambda w: base.loop_plant(1j * w),
                                           _limits(base, None))
        self.top = base.default_region()[3]
        self.scale = self.open.scales["pendulum"]

    def loop(self, p):
        from .feedback import ClosedLoopFunction, as_controller

        K = as_controller(self.family(p), "family(parameters)")
        loop = dataclasses.replace(self.base, controller=K)
        object.__setattr__(loop, "_function", ClosedLoopFunction(self.open, loop))
        return loop, K

    def read(self, p):
        """(abscissa, stability margin, peak gain) of the parameters ``p``."""
        import control

        from .feedback import controller_response
        from .roots import _newton

        loop, K = self.loop(p)
        closed = control.feedback(self.plant, K, sign=self.sign)
        ev = np.linalg.eigvals(closed.A)
        ev = ev[(ev.imag >= 0) & (np.abs(ev) <= 1.5 * self.top)]
        seeds = ev[np.argsort(-ev.real)][:_SEEDS]
        z, steps = _newton(loop.characteristic(), seeds, self.scale)
        good = np.isfinite(z) & (steps <= 1e-6 * np.maximum(np.abs(z), self.scale))
        abscissa = float(np.max(np.where(good, z.real, seeds.real)))
        Kw = controller_response(K, 1j * self.omega)
        L = -self.sign * Kw @ self.G
        n = L.shape[-1]
        margin = float(np.min(np.linalg.svd(np.eye(n) + L, compute_uv=False)[:, -1]))
        gain = float(np.max(np.linalg.norm(Kw, ord=2, axis=(1, 2))))
        return abscissa, margin, gain


def tune(sys, family, x0, *, bounds=None, stability_margin=None, max_gain=None, plane=None,
         inputs=None, outputs=None, sign=-1, in_plane=None, elements=24, maxiter=120):
    """Tune a controller's parameters for the closed-loop dominant root on the exact plant.

    Minimises the spectral abscissa of the exact closed loop (the real part of its dominant
    root) subject to a stability margin (the minimum over frequency of the smallest singular
    value of ``I + L``: ``|1 + L|`` for one channel) and a bound on the controller's gain.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
    family : callable
        ``family(parameters) -> controller`` (python-control, continuous, proper, with named
        signals as for :func:`tethercs.feedback`); see :func:`pid_family`,
        :func:`lead_lag_family`, :func:`static_gain_family`.
    x0 : array_like
        Starting parameters, all nonzero: the search runs on ``x0 * exp(u)``, so each keeps
        its sign and scale.
    bounds : sequence of (low, high), optional
        Bounds of each parameter (same sign as its start).
    stability_margin : float, optional
        The smallest stability margin allowed (e.g. 0.5).
    max_gain : float, optional
        The largest controller gain allowed (actuator units per measured unit).
    plane, inputs, outputs, sign, in_plane
        As for :func:`tethercs.feedback`.
    elements : int
        Cable elements of the lumped model that seeds the roots.
    maxiter : int
        Nelder-Mead iterations.

    Returns
    -------
    TuningResult
        Checked afresh: certified closed-loop roots and the exact loop margins.
    """
    from scipy.optimize import minimize

    from .feedback import feedback

    x0 = np.atleast_1d(np.asarray(x0, dtype=float))
    if x0.ndim != 1 or not np.all(np.isfinite(x0)) or np.any(x0 == 0):
        raise CaseError("x0", x0, "finite, nonzero starting parameters (the search scales "
                        "each by its start)")
    low, high = _log_bounds(bounds, x0)
    for name, value in (("stability_margin", stability_margin), ("max_gain", max_gain)):
        if value is not None and not (isinstance(value, (int, float)) and value > 0
                                      and math.isfinite(value)):
            raise CaseError(name, value, "a positive number, or None")
    base = feedback(sys, family(x0), inputs=inputs, outputs=outputs, plane=plane, sign=sign,
                    in_plane=in_plane)
    initial = base.roots()
    reader = _Candidate(base, family, sign, elements)
    scale = max(abs(initial.spectral_abscissa), reader.scale * 1e-3)
    count = [0]

    def objective(u):
        count[0] += 1
        a, margin, gain = reader.read(x0 * np.exp(np.clip(u, low, high)))
        penalty = 0.0
        if stability_margin is not None:
            penalty += max(0.0, _SAFETY * stability_margin - margin) / stability_margin
        if max_gain is not None:
            penalty += max(0.0, gain / max_gain - 1.0)
        outside = np.sum(np.maximum(u - high, 0.0) + np.maximum(low - u, 0.0))
        return a / scale + _PENALTY * (penalty + outside)

    start = np.zeros_like(x0)
    simplex = np.vstack([start] + [start + 0.5 * np.eye(len(x0))[k] for k in range(len(x0))])
    best = minimize(objective, start, method="Nelder-Mead",
                    options=dict(maxiter=maxiter, initial_simplex=simplex, xatol=1e-3,
                                 fatol=1e-4))
    x = x0 * np.exp(np.clip(best.x, low, high))
    return _checked(reader, x, initial, stability_margin, max_gain, count[0])


def _log_bounds(bounds, x0):
    if bounds is None:
        return np.full(x0.shape, -np.inf), np.full(x0.shape, np.inf)
    try:
        pairs = np.asarray(bounds, dtype=float).reshape(len(x0), 2)
    except (TypeError, ValueError):
        raise CaseError("bounds", bounds, f"{len(x0)} pairs (low, high)") from None
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = pairs / x0[:, None]
    if not (np.all(ratios > 0) and np.all(ratios[:, 0] <= 1) and np.all(ratios[:, 1] >= 1)):
        raise CaseError("bounds", bounds, "pairs (low, high) of the sign of each start, "
                        "holding it")
    return np.log(np.min(ratios, axis=1)), np.log(np.max(ratios, axis=1))


def _checked(reader, x, initial, stability_margin, max_gain, evaluations):
    """The tuned loop, checked afresh: certified roots, exact margins, the gain bound."""
    from .margins import loop_margins

    loop, K = reader.loop(x)
    loop.__dict__.pop("_function")  # a fresh characteristic (probes at the new roots)
    rs = loop.roots()
    margins = loop_margins(loop) if len(loop.inputs) == 1 else None
    gain = reader.read(x)[2]
    met = bool(rs.certified)
    if stability_margin is not None:
        sm = margins.sm if margins is not None else reader.read(x)[1]
        met &= sm >= stability_margin
    if max_gain is not None:
        met &= gain <= max_gain
    return TuningResult(parameters=x, controller=K, loop=loop,
                        initial_abscissa=float(initial.spectral_abscissa),
                        final_abscissa=float(rs.spectral_abscissa), roots=rs, margins=margins,
                        peak_gain=gain, met=met, evaluations=evaluations)
