"""The limit-cycle study: the nonlinear model released from a small disturbance.

This module owns :func:`limit_cycle` and its results (:class:`LimitCycleStudy`, one
:class:`LimitCycleRun` per wind speed): each run follows the lumped nonlinear model of
:mod:`tethercs.nonlinear` from a small swing until the motion decays, settles on a limit cycle,
keeps growing or leaves the model's range, and fits the growth of its first cycles to compare
with the linear root. The names stay importable from :mod:`tethercs.nonlinear`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .display import Table, rich_display
from .errors import CaseError, TethercsError
from .nonlinear import NonlinearModel
from .signals import _OUTPUT_UNITS, NONLINEAR_INPUTS, NONLINEAR_OUTPUTS

__all__ = ["LimitCycleRun", "LimitCycleStudy", "limit_cycle"]


_TUMBLE = math.radians(80.0)  # pitch beyond which the run stops (3-2-1 angles fail at 90 deg)
_STEPS_PER_SAMPLE = 5000  # a run needing more is leaving the model's range (slack links)
_LATERAL_OUTPUTS = ("y_cm", "phi", "psi", "p", "r", "y_A", "cable_side_angle_anchor",
                    "cable_side_angle_top")


@rich_display
@dataclass(frozen=True, eq=False)
class LimitCycleRun:
    """The large-motion outcome of one case released from a small disturbance.

    Attributes
    ----------
    wind_speed : float
        [m/s]
    status : {"limit cycle", "growing", "decaying", "unsettled"}
        ``"limit cycle"``: the envelope settled (the last cycles agree to the tolerance);
        ``"growing"``: the motion left the model's range (see ``reason``) or was still growing
        at the end; ``"decaying"``: it died out; ``"unsettled"``: none of these by the end.
    reason : str
        Why the run ended.
    amplitude : float or None
        Half the peak-to-peak swing of the output over the last cycle (limit cycles only).
    period : float or None
        Period of the last cycles [s] (limit cycles only).
    growth_rate, frequency : float or None
        sigma [1/s] and omega [rad/s] of ``exp(sigma t) cos(omega t)`` fitted to the early,
        small (linear) part of the motion; None if that part is too short to fit.
    linear_root : complex
        The dominant root of the plane from the exact linear theory (``tc.roots``) [rad/s].
    lumped_root : complex
        The dominant eigenvalue of the lumped model linearised at its equilibrium [rad/s].
    time, signal : ndarray
        The simulated output (perturbation from equilibrium) against time.
    """

    wind_speed: float
    status: str
    reason: str
    amplitude: float | None
    period: float | None
    growth_rate: float | None
    frequency: float | None
    linear_root: complex
    lumped_root: complex
    time: np.ndarray
    signal: np.ndarray

    def _summary(self):
        amplitude = "" if self.amplitude is None else f", amplitude {self.amplitude:.4g}"
        return f"{self.wind_speed:g} m/s: {self.status}{amplitude} ({self.reason})"

    def _table(self):
        def show(value, fmt):
            return "-" if value is None else format(value, fmt)

        rows = [("status", self.status), ("reason", self.reason),
                ("amplitude", show(self.amplitude, ".4g")), ("period [s]", show(self.period,
                                                                                ".4g")),
                ("growth rate fitted [1/s]", show(self.growth_rate, ".4g")),
                ("frequency fitted [rad/s]", show(self.frequency, ".4g")),
                ("linear root [rad/s]", f"{self.linear_root:.6g}"),
                ("lumped root [rad/s]", f"{self.lumped_root:.6g}")]
        return Table(f"Release at {self.wind_speed:g} m/s", ("", "value"), rows)


@rich_display
@dataclass(frozen=True, eq=False)
class LimitCycleStudy:
    """Limit cycles (or their absence) over wind speed; see :func:`limit_cycle`.

    Attributes
    ----------
    output : str
        The output whose amplitude is reported (:data:`NONLINEAR_OUTPUTS`).
    elements : int
    runs : tuple of LimitCycleRun
        One per wind speed, in the order given.
    """

    output: str
    elements: int
    runs: tuple

    @property
    def wind_speeds(self):
        return np.array([r.wind_speed for r in self.runs])

    def _summary(self):
        statuses = ", ".join(f"{r.wind_speed:g} m/s {r.status}" for r in self.runs[:6])
        more = f", ... ({len(self.runs)} runs)" if len(self.runs) > 6 else ""
        return f"{self.output}, {self.elements} links: {statuses}{more}"

    def _table(self):
        unit = _OUTPUT_UNITS.get(self.output, "")

        def show(value, fmt):
            return format(value, fmt) if value is not None else "-"

        rows = [(f"{r.wind_speed:g}", r.status, show(r.amplitude, ".4g"),
                 show(r.period, ".4g"), show(r.growth_rate, ".4f"),
                 f"{r.linear_root.real:.4f}", r.reason) for r in self.runs]
        return Table(f"Limit cycles of {self.output} [{unit}], {self.elements} links",
                     ("U [m/s]", "status", "amplitude", "period [s]", "sigma fit",
                      "sigma linear", "reason"), rows)

    def __str__(self):
        unit = _OUTPUT_UNITS.get(self.output, "")
        lines = [f"{'U [m/s]':>8} {'status':>12} {'amplitude':>11} {'period [s]':>10} "
                 f"{'sigma fit':>10} {'sigma lin':>10}  ({self.output} [{unit}], "
                 f"{self.elements} links)"]
        for r in self.runs:
            def show(value, fmt):
                return format(value, fmt) if value is not None else "-"
            lines.append(f"{r.wind_speed:8.3g} {r.status:>12} {show(r.amplitude, '11.4g')} "
                         f"{show(r.period, '10.4g')} {show(r.growth_rate, '10.4f')} "
                         f"{r.linear_root.real:10.4f}")
        return "\n".join(lines)

    def plot(self, fig=None):
        """Amplitude against wind speed, and the time histories.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .studyplot import plot_limit_cycles

        return plot_limit_cycles(self, fig=fig)


def limit_cycle(sys, wind_speeds=None, *, output="y_cm", elements=20, disturbance=1e-3,
                duration=4000.0, step=0.5, chunk=100.0, tolerance=0.01, stretch=1e-6,
                rtol=1e-6):
    """Release a case from a small disturbance and follow it until its envelope settles.

    For a case the linear theory calls unstable, this shows whether the nonlinear model
    reaches a bounded limit cycle, and its amplitude and period against wind speed, or says
    that the motion keeps growing (or decays). The early, small motion is fitted by a growing
    oscillation whose rate can be compared with the linear theory's dominant root.

    Parameters
    ----------
    sys : TetheredSystem
    wind_speeds : array_like, optional
        Wind speeds [m/s] (default: the case's own).
    output : str, optional
        The output to follow (:data:`NONLINEAR_OUTPUTS`); its plane selects the disturbance
        (sideways for lateral outputs, forward otherwise) and the linear roots compared.
    elements : int, optional
        Cable links of the nonlinear model.
    disturbance : float, optional
        Speed of the attachment point in the release [m/s] (:meth:`NonlinearModel.swinging_state`).
    duration : float, optional
        Longest simulated time per wind speed [s].
    step : float, optional
        Sampling interval of the output [s].
    chunk : float, optional
        The run is checked every ``chunk`` seconds (for a settled envelope or a tumble).
    tolerance : float, optional
        Relative agreement of the last three cycles' amplitudes that counts as settled.
    stretch, rtol : float, optional
        Link stretch (:class:`NonlinearModel`) and integrator tolerance
        (:meth:`NonlinearModel.simulate`).

    Returns
    -------
    LimitCycleStudy
    """
    if output not in NONLINEAR_OUTPUTS:
        raise CaseError("output", output, "one of " + ", ".join(NONLINEAR_OUTPUTS))
    for name, value in (("duration", duration), ("step", step), ("chunk", chunk)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise CaseError(name, value, "a positive time [s]")
    if not 0 < tolerance < 1:
        raise CaseError("tolerance", tolerance, "a relative tolerance between 0 and 1")
    speeds = [sys.environment.wind_speed] if wind_speeds is None else \
        [float(u) for u in np.atleast_1d(wind_speeds)]
    runs = []
    for speed in speeds:
        case = sys if wind_speeds is None else sys.replace("environment.wind_speed", speed)
        model = NonlinearModel(case, elements, stretch=stretch)
        runs.append(_follow(model, output, disturbance, duration, step, chunk, tolerance,
                            rtol))
    return LimitCycleStudy(output=output, elements=int(elements), runs=tuple(runs))


def _follow(model, output, disturbance, duration, step, chunk, tolerance, rtol):
    """One release, simulated chunk by chunk until settled, tumbling, or out of time."""
    from .roots import roots

    plane = "lateral" if output in _LATERAL_OUTPUTS else "longitudinal"
    lumped = model.eigenvalues(plane)
    lumped_root = complex(lumped[np.argmax(lumped.real + 1e-9 * lumped.imag)])
    linear_root = roots(model.system, plane).dominant
    state = model.swinging_state(*((0.0, disturbance) if plane == "lateral"
                                   else (disturbance, 0.0)))
    if abs(lumped_root.imag) > 0:  # check at least every two periods (a tumble is quick)
        chunk = min(chunk, max(4 * np.pi / abs(lumped_root.imag), 20 * step))
    grid = np.arange(0.0, chunk + 0.5 * step, step)
    column = NONLINEAR_OUTPUTS.index(output)
    pitch = NONLINEAR_OUTPUTS.index("theta")
    rest = np.zeros(len(NONLINEAR_INPUTS))
    times, values = [np.zeros(1)], [model.outputs(state, rest)[column:column + 1]]
    status, reason, start = "unsettled", f"not settled in {duration:g} s", 0.0
    while start < duration - 0.5 * step:
        try:
            response = model.simulate(grid, state, rtol=rtol, max_steps=_STEPS_PER_SAMPLE)
        except TethercsError as exc:
            status, reason = "growing", f"the simulation stopped at t = {start:g} s ({exc})"
            break
        state = response.states[:, -1]
        times.append(start + grid[1:])
        values.append(response.outputs[column, 1:])
        start += grid[-1]
        if np.max(np.abs(response.outputs[pitch])) > _TUMBLE:
            status, reason = "growing", "the body pitched past 80 deg (tumbling)"
            break
        status, reason = _envelope_status(np.concatenate(times), np.concatenate(values),
                                          tolerance, status, reason)
        if status in ("limit cycle", "decaying"):
            break
    time, signal = np.concatenate(times), np.concatenate(values)
    amplitude = period = None
    if status == "limit cycle":
        amplitude, period = _last_cycles(time, signal)[-1]
    elif status == "unsettled" and _still_growing(time, signal):
        status, reason = "growing", f"still growing at {time[-1]:g} s"
    sigma, omega = _fit_growth(time, signal, lumped_root)
    return LimitCycleRun(wind_speed=float(model.wind_speed), status=status, reason=reason,
                         amplitude=amplitude, period=period, growth_rate=sigma,
                         frequency=omega, linear_root=complex(linear_root),
                         lumped_root=lumped_root, time=time, signal=signal)


def _last_cycles(time, signal):
    """(amplitude, period) of each full cycle, cut at the upward crossings of the mean of the
    second half of the record."""
    level = np.mean(signal[signal.size // 2:])
    above = signal > level
    ups = np.flatnonzero(~above[:-1] & above[1:])
    cycles = []
    for a, b in zip(ups[:-1], ups[1:]):
        piece = signal[a:b + 1]
        cycles.append((0.5 * float(np.ptp(piece)), float(time[b] - time[a])))
    return cycles


def _envelope_status(time, signal, tolerance, status, reason):
    """Settled (limit cycle) or died out (decaying), from the last cycles."""
    cycles = _last_cycles(time, signal)
    if len(cycles) < 4:
        return status, reason
    amplitudes = np.array([c[0] for c in cycles[-3:]])
    peak = np.max(np.abs(signal))
    if amplitudes[-1] < 1e-3 * peak:
        return "decaying", f"the swing fell below 1e-3 of its largest by t = {time[-1]:g} s"
    if np.ptp(amplitudes) <= tolerance * amplitudes[-1]:
        return "limit cycle", f"the last three cycles agree to {tolerance:g}"
    return status, reason


def _still_growing(time, signal):
    cycles = _last_cycles(time, signal)
    return len(cycles) >= 2 and cycles[-1][0] > cycles[-2][0]


def _fit_growth(time, signal, guess, linear_fraction=0.03):
    """sigma, omega of ``c + exp(sigma t) (a cos omega t + b sin omega t)`` fitted where the
    swing is still below ``linear_fraction`` of its largest, after one period of the guess."""
    from scipy.optimize import least_squares

    omega0 = abs(guess.imag)
    if omega0 <= 0:
        return None, None
    peak = np.max(np.abs(signal - signal[0]))
    big = np.flatnonzero(np.abs(signal - signal[0]) > linear_fraction * peak)
    end = time[big[0]] if big.size else time[-1]
    keep = (time >= 2 * np.pi / omega0) & (time <= end)
    if np.count_nonzero(keep) < 20 or end - 2 * np.pi / omega0 < np.pi / omega0:
        return None, None
    t, y = time[keep] - time[keep][0], signal[keep]
    size = np.max(np.abs(y))

    def residual(p):
        c, a, b, sigma, omega = p
        wave = a * np.cos(omega * t) + b * np.sin(omega * t)
        return (c + np.exp(sigma * t) * wave - y) / size

    basis = np.column_stack([np.ones_like(t), np.exp(guess.real * t) * np.cos(omega0 * t),
                             np.exp(guess.real * t) * np.sin(omega0 * t)])
    c, a, b = np.linalg.lstsq(basis, y, rcond=None)[0]
    fit = least_squares(residual, [c, a, b, guess.real, omega0], x_scale="jac")
    return float(fit.x[3]), float(abs(fit.x[4]))
