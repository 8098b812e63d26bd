"""Stability margins of a loop closed on the exact plant (:func:`tethercs.feedback`).

``control.stability_margins`` needs a model it can evaluate on a grid it chooses: on a lumped
model of a long cable (dozens of lightly damped modes, badly scaled states) its numbers can be
wrong, and on a frequency response it sees only the frequencies it was given. Here the loop
transfer ``L(i omega)`` of the exact plant is evaluated on an adaptive grid: a log grid is
bisected until no interval turns the phase by more than 3 degrees or changes ``log|L|`` by more
than 0.03, so that every crossing of ``|L| = 1`` and of the negative real axis is bracketed,
and each is then located by bisection on the exact function to rounding. The minimum of
``|1 + L|`` (the stability margin) is polished by golden-section search around every local
minimum of the grid.

Results mirror python-control: :func:`loop_margins` gives ``(gm, pm, sm, wpc, wgc, wms)`` in
``control.stability_margins``'s order and choice (the gain margin closest to 1, the smallest
phase margin), with every crossing kept; :func:`disk_margins` gives
``control.disk_margins``'s ``(DM, DGM, DPM)`` (balanced disk, skew 0), multi-loop for a MIMO
loop by the D-scaling upper bound of the structured singular value (optimised, so exact for up
to three loops), so a guaranteed margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError

__all__ = ["loop_margins", "LoopMargins", "disk_margins", "DiskMargins", "adaptive_grid"]

_PER_DECADE = 100  # points per decade of the first grid
_MAX_PHASE_STEP = math.radians(3.0)
_MAX_LOG_STEP = 0.03
_MAX_POINTS = 200_000
_BISECTIONS = 60  # halvings of a bracket: to rounding from any bracket of the grid
_GOLDEN = 80
_NARROWEST = 1e-10  # relative width below which an interval is not bisected


def _limits(loop, omega_limits):
    """The frequency range: from 1e-3 of the slowest physical or controller rate to 10 times
    the fastest (body modes, first cable modes, controller poles and zeros)."""
    if omega_limits is not None:
        try:
            lo, hi = (float(v) for v in omega_limits)
        except (TypeError, ValueError):
            raise CaseError("omega_limits", omega_limits, "two frequencies (low, high) in "
                            "rad/s") from None
        if not (0 < lo < hi and math.isfinite(hi)):
            raise CaseError("omega_limits", omega_limits, "0 < low < high, finite [rad/s]")
        return lo, hi
    from .exact import physical_scales

    scales = physical_scales(loop.model.plane(loop.plane))
    rates = [scales["pendulum"], scales["frequency_top"]]
    K = loop.controller
    if K.nstates:
        rates += list(np.abs(np.linalg.eigvals(np.asarray(K.A, float))))
    rates = [r for r in rates if r > 0 and math.isfinite(r)]
    return 1e-3 * min(rates), 10.0 * max(rates)


def adaptive_grid(function, omega_limits):
    """A grid on which a function of frequency turns by at most 3 degrees of phase and 0.03
    of log-magnitude (summed over its entries' largest change) between neighbours.

    Parameters
    ----------
    function : callable
        ``omega (P,) -> values (P, ...)`` complex.
    omega_limits : (float, float)

    Returns
    -------
    omega : ndarray
    values : ndarray
    """
    lo, hi = omega_limits
    omega = np.logspace(math.log10(lo), math.log10(hi),
                        max(16, int(_PER_DECADE * math.log10(hi / lo)) + 1))
    values = function(omega)
    while True:
        a, b = values[:-1].reshape(len(omega) - 1, -1), values[1:].reshape(len(omega) - 1, -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = b / a
        # entries far below the largest (an off-diagonal one passing zero) do not count
        big = np.abs(a) > 1e-6 * np.abs(a).max(axis=1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            coarse = (big & ((np.abs(np.angle(ratio)) > _MAX_PHASE_STEP)
                             | (np.abs(np.log(np.abs(ratio))) > _MAX_LOG_STEP))).any(axis=1)
        # an interval that stays coarse down to 1e-10 of its frequency holds a pole on the
        # axis (an undamped mode): no bisection resolves it
        coarse &= np.diff(omega) > _NARROWEST * omega[:-1]
        if not coarse.any() or len(omega) + coarse.sum() > _MAX_POINTS:
            return omega, values
        middle = np.sqrt(omega[:-1][coarse] * omega[1:][coarse])
        omega = np.concatenate([omega, middle])
        values = np.concatenate([values, function(middle)])
        order = np.argsort(omega)
        omega, values = omega[order], values[order]


def _bisect(g, a, b):
    """Roots of the real function g (vectorised) in the brackets [a, b] with a sign change."""
    ga = g(a)
    for _ in range(_BISECTIONS):
        m = 0.5 * (a + b)
        gm = g(m)
        left = np.sign(gm) == np.sign(ga)
        a, ga = np.where(left, m, a), np.where(left, gm, ga)
        b = np.where(left, b, m)
    return 0.5 * (a + b)


def _golden(h, a, b):
    """Minima of the real function h (vectorised) in [a, b]."""
    r = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - r * (b - a), a + r * (b - a)
    hc, hd = h(c), h(d)
    for _ in range(_GOLDEN):
        left = hc < hd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c2, d2 = b - r * (b - a), a + r * (b - a)
        c, d = c2, d2
        hc, hd = h(c), h(d)
    x = 0.5 * (a + b)
    return x, h(x)


@dataclass(frozen=True)
class LoopMargins:
    """Margins of a SISO loop on the exact plant, in python-control's order.

    Iterating gives ``(gm, pm, sm, wpc, wgc, wms)`` as ``control.stability_margins``.

    Attributes
    ----------
    gm : float
        Gain margin (the one closest to 1 over the phase crossings; inf without one).
    pm : float
        Phase margin [deg] (the smallest in magnitude over the gain crossings; inf without).
    sm : float
        Stability (vector) margin, the minimum of ``|1 + L(i omega)|``.
    wpc, wgc, wms : float
        Their frequencies [rad/s] (nan without a crossing).
    gain_margins, phase_crossovers : ndarray
        Every phase crossing (``L`` real and negative) and its gain margin ``1/|L|``.
    phase_margins, gain_crossovers : ndarray
        Every gain crossing (``|L| = 1``) and its phase margin [deg].
    omega : ndarray
        The adaptive grid [rad/s].
    loop : ndarray
        ``L(i omega)`` on it.
    omega_limits : tuple
    axis_jumps : ndarray
        Frequencies where L has a pole or a zero on the imaginary axis (an undamped mode or
        antiresonance, e.g. in vacuum): the phase jumps by 180 deg there and no crossing is
        counted through it (``control.stability_margins`` may report a gain margin near 0 at
        such a pole).
    """

    gm: float
    pm: float
    sm: float
    wpc: float
    wgc: float
    wms: float
    gain_margins: np.ndarray = field(repr=False)
    phase_crossovers: np.ndarray = field(repr=False)
    phase_margins: np.ndarray = field(repr=False)
    gain_crossovers: np.ndarray = field(repr=False)
    omega: np.ndarray = field(repr=False)
    loop: np.ndarray = field(repr=False)
    omega_limits: tuple = ()
    axis_jumps: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def __iter__(self):
        return iter((self.gm, self.pm, self.sm, self.wpc, self.wgc, self.wms))

    def __str__(self):
        return (f"gain margin {self.gm:.6g} at {self.wpc:.6g} rad/s, phase margin "
                f"{self.pm:.6g} deg at {self.wgc:.6g} rad/s, stability margin {self.sm:.6g} "
                f"at {self.wms:.6g} rad/s (exact loop, {len(self.omega)} frequencies in "
                f"[{self.omega_limits[0]:.3g}, {self.omega_limits[1]:.3g}] rad/s)")

    def plot(self, ax=None):
        """Nyquist plot of the loop on the adaptive grid with the crossings and -1 marked.

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            ax = plt.figure().add_subplot()
        ax.plot(self.loop.real, self.loop.imag, lw=1.0, label="L(i omega)")
        ax.plot(self.loop.real, -self.loop.imag, lw=0.6, ls="--", color="C0")
        ax.plot([-1.0], [0.0], "r+", ms=12, label="-1")
        circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
        ax.plot(circle.real, circle.imag, color="0.7", lw=0.6)
        ax.set_xlabel("Re L")
        ax.set_ylabel("Im L")
        ax.set_title(f"gm {self.gm:.3g}, pm {self.pm:.3g} deg, sm {self.sm:.3g}")
        ax.legend(loc="best")
        return ax


def _siso(loop):
    if len(loop.inputs) != 1:
        raise CaseError("sys", f"a loop of {len(loop.inputs)} channels",
                        "a single-input single-output loop for gain and phase margins; "
                        "use tc.disk_margins for a MIMO loop")


def loop_margins(sys, omega_limits=None):
    """Gain, phase and stability margins of a loop closed on the exact plant.

    Parameters
    ----------
    sys : ClosedLoop
        A single-channel loop (:func:`tethercs.feedback`); its loop transfer is broken at
        the plant's input, ``L = -sign K G`` (closed by negative feedback, as
        ``control.stability_margins`` reads it).
    omega_limits : (float, float), optional
        Frequencies searched [rad/s]; default from 1e-3 of the slowest physical or
        controller rate to 10 times the fastest.

    Returns
    -------
    LoopMargins
        ``gm, pm, sm, wpc, wgc, wms = tc.loop_margins(cl)`` as ``control.stability_margins``.

    Examples
    --------
    >>> import control, tethercs as tc
    >>> K = control.tf([-2e5, -1e4], [1.0, 1.0], inputs="theta", outputs="M_y")
    >>> gm, pm, sm, wpc, wgc, wms = tc.loop_margins(tc.feedback(tc.load_case("delaurier1972"), K))
    """
    _siso(sys)
    limits = _limits(sys, omega_limits)

    def L(omega):
        return sys.loop_transfer(1j * np.asarray(omega, float))[:, 0, 0]

    omega, values = adaptive_grid(L, limits)
    poles = _axis_jumps(omega, values)
    # gain crossings: sign changes of log|L|
    g = np.log(np.abs(values))
    k = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    wgc = _bisect(lambda w: np.log(np.abs(L(w))), omega[k], omega[k + 1]) if k.size else \
        np.zeros(0)
    pms = np.remainder(np.angle(L(wgc), deg=True), 360.0) - 180.0 if wgc.size else np.zeros(0)
    # phase crossings: Im L changes sign where Re L < 0
    im = values.imag
    k = np.flatnonzero((np.sign(im[:-1]) * np.sign(im[1:]) <= 0) & (values.real[:-1] < 0)
                       & (values.real[1:] < 0) & ((im[:-1] != 0) | (im[1:] != 0)))
    wpc = _bisect(lambda w: L(w).imag, omega[k], omega[k + 1]) if k.size else np.zeros(0)
    gms = 1.0 / np.abs(L(wpc)) if wpc.size else np.zeros(0)
    # stability margin: golden section around every local minimum of |1 + L|
    distance = np.abs(1.0 + values)
    inner = np.flatnonzero((distance[1:-1] <= distance[:-2]) & (distance[1:-1] <= distance[2:]))
    wms, sms = _golden(lambda w: np.abs(1.0 + L(w)), omega[inner], omega[inner + 2]) if \
        inner.size else (np.zeros(0), np.zeros(0))
    ends = np.array([0, len(omega) - 1])
    wms, sms = np.concatenate([wms, omega[ends]]), np.concatenate([sms, distance[ends]])
    best = int(np.argmin(sms))
    with np.errstate(divide="ignore"):
        gi = int(np.argmin(np.abs(np.log(gms)))) if gms.size else None
    pi = int(np.argmin(np.abs(pms))) if pms.size else None
    return LoopMargins(
        gm=float(gms[gi]) if gi is not None else math.inf,
        pm=float(pms[pi]) if pi is not None else math.inf,
        sm=float(sms[best]),
        wpc=float(wpc[gi]) if gi is not None else math.nan,
        wgc=float(wgc[pi]) if pi is not None else math.nan,
        wms=float(wms[best]), gain_margins=gms, phase_crossovers=wpc, phase_margins=pms,
        gain_crossovers=wgc, omega=omega, loop=values, omega_limits=limits,
        axis_jumps=poles)


def _axis_jumps(omega, values):
    """Frequencies of the grid's unresolved intervals: poles or zeros of L on the axis."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = values[1:] / values[:-1]
    jump = np.abs(np.angle(ratio)) > _MAX_PHASE_STEP
    narrow = np.diff(omega) <= _NARROWEST * omega[:-1]
    k = np.flatnonzero(jump & narrow)
    return np.sqrt(omega[k] * omega[k + 1])


# --------------------------------------------------------------------------------------------
# Disk margins
# --------------------------------------------------------------------------------------------

def _mu_upper(X, sweeps=30, descents=3):
    """An upper bound of the structured singular value of X (P, n, n) for a diagonal complex
    perturbation: the least largest singular value of D X D^-1 over positive diagonal D (any
    such D bounds mu from above; for n <= 3 the least one is mu itself).

    ``log sigma_max(D X D^-1)`` is convex in ``log D``: from Osborne's balancing of |X|, each
    scaling is minimised in turn by golden-section search (``descents`` rounds for n > 2).
    """
    n = X.shape[-1]
    if n == 1:
        return np.abs(X[:, 0, 0])
    A = np.abs(X) + 1e-300
    d = np.ones(X.shape[:-1])
    for _ in range(sweeps):
        B = A * d[:, :, None] / d[:, None, :]
        np.einsum("pii->pi", B)[:] = 0.0
        rows, cols = B.sum(axis=2), B.sum(axis=1)
        d = d * np.sqrt(np.where(rows > 0, cols / np.maximum(rows, 1e-300), 1.0))
    log_d = np.log(d)

    def norm(log_d):
        scale = np.exp(log_d - log_d[:, :1])
        return np.linalg.norm(X * scale[:, :, None] / scale[:, None, :], ord=2, axis=(1, 2))

    start = norm(log_d)
    for _ in range(descents if n > 2 else 1):
        for i in range(1, n):
            def along(x, i=i):
                trial = log_d.copy()
                trial[:, i] = x
                return norm(trial)
            log_d[:, i] = _golden(along, log_d[:, i] - 12.0, log_d[:, i] + 12.0)[0]
    return np.minimum(start, norm(log_d))


def _polished_peak(h, omega, values, where=False):
    """The maximum of h over frequency: the grid's, polished by golden-section search between
    the neighbours of its largest value (and its frequency with ``where``)."""
    k = int(np.argmax(values))
    a, b = omega[max(k - 1, 0)], omega[min(k + 1, len(omega) - 1)]
    w, neg = _golden(lambda x: -h(x), np.array([a]), np.array([b]))
    peak, at = (float(-neg[0]), float(w[0])) if -neg[0] > values[k] else (float(values[k]),
                                                                          float(omega[k]))
    return (peak, at) if where else peak


def _disk_gain_phase(alpha):
    """python-control's disk-based gain margin [dB] and phase margin [deg] (skew 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        low, high = (1 - 0.5 * alpha) / (1 + 0.5 * alpha), (1 + 0.5 * alpha) / (1 - 0.5 * alpha)
        gain = 20 * np.log10(np.minimum(1 / low, high))
        gain = np.where(np.isnan(gain) | (alpha >= 2), np.inf, gain)
        cosine = (1 + low * high) / (low + high)
        phase = np.where(np.isinf(high) | (alpha >= 2), 90.0,
                         np.where(np.abs(cosine) >= 1, np.inf,
                                  np.degrees(np.arccos(np.clip(cosine, -1, 1)))))
    return gain, phase


@dataclass(frozen=True)
class DiskMargins:
    """Balanced (skew 0) disk margins of a loop on the exact plant.

    Iterating gives ``(DM, DGM, DPM)`` as ``control.disk_margins``.

    Attributes
    ----------
    DM : float
        Disk margin alpha: the loop tolerates simultaneous gain and phase variations
        ``(1 + alpha delta / 2) / (1 - alpha delta / 2)``, ``|delta| <= 1``, in every channel at
        once (for a MIMO loop a lower bound: mu is bounded from above).
    DGM : float
        Disk-based gain margin [dB].
    DPM : float
        Disk-based phase margin [deg].
    omega : float
        Frequency of the worst case [rad/s].
    loop_at_a_time : ndarray
        Each channel's disk margin with the other loops closed.
    """

    DM: float
    DGM: float
    DPM: float
    omega: float
    loop_at_a_time: np.ndarray = field(repr=False)

    def __iter__(self):
        return iter((self.DM, self.DGM, self.DPM))


def disk_margins(sys, omega_limits=None):
    """Balanced disk margins of a loop on the exact plant (SISO or MIMO).

    ``alpha = 1 / max_omega mu(S - I/2)``, ``S = (I + L)^-1`` at the plant's inputs, as
    ``control.disk_margins(L, omega, skew=0)``; the maximum is taken on the adaptive grid of
    :func:`loop_margins` (resolving ``S``) and polished by golden-section search.

    Parameters
    ----------
    sys : ClosedLoop
    omega_limits : (float, float), optional

    Returns
    -------
    DiskMargins
    """
    limits = _limits(sys, omega_limits)
    n = len(sys.inputs)
    eye = np.eye(n)

    def sensitivity(omega):
        L = sys.loop_transfer(1j * np.asarray(omega, float))
        return np.linalg.inv(eye + L)

    omega, S = adaptive_grid(sensitivity, limits)
    X = S - 0.5 * eye
    mu = _mu_upper(X)
    peak, worst = _polished_peak(lambda w: _mu_upper(sensitivity(w) - 0.5 * eye), omega, mu,
                                 where=True)
    alpha = 1.0 / peak
    gain, phase = _disk_gain_phase(np.array([alpha]))
    single = np.array([1.0 / _polished_peak(
        lambda w, i=i: np.abs(sensitivity(w)[:, i, i] - 0.5), omega,
        np.abs(X[:, i, i])) for i in range(n)])
    return DiskMargins(DM=alpha, DGM=float(gain[0]), DPM=float(phase[0]), omega=worst,
                       loop_at_a_time=single)
