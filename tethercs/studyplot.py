"""Figures of the studies: turbulence responses and maps, limit cycles, designs.

This module owns the drawing of :class:`tethercs.turbulence.TurbulenceResponse` (the outputs'
PSDs), :class:`tethercs.turbulence.TurbulenceMap` (RMS against wind speed),
:class:`tethercs.limit_cycles.LimitCycleStudy` (amplitudes and time histories) and
:class:`tethercs.design.DesignResult` (roots before and after); their ``.plot()`` methods
forward here. The rules of :mod:`tethercs.plot` hold: an optional axes (or figure), a new pyplot
figure without it, never ``pyplot.show()``.
"""

from __future__ import annotations

import numpy as np

from .errors import CaseError
from .model import PLANES
from .signals import _OUTPUT_UNITS

__all__ = ["plot_turbulence_psd", "plot_turbulence_map", "plot_limit_cycles", "plot_design"]


def plot_turbulence_psd(response, ax=None):
    """The outputs' PSDs on log axes, one axes per plane.

    Parameters
    ----------
    ax : matplotlib Axes or sequence of them, optional
        One per plane; new pyplot figure otherwise.

    Returns
    -------
    ndarray of Axes
    """
    import matplotlib.pyplot as plt

    planes = list(response.psd)
    if ax is None:
        _, ax = plt.subplots(len(planes), 1, squeeze=False, figsize=(7, 3.2 * len(planes)))
        ax = ax[:, 0]
    ax = np.atleast_1d(ax)
    if len(ax) != len(planes):
        raise CaseError("ax", ax, f"{len(planes)} axes, one per plane ({', '.join(planes)})")
    for a, plane in zip(ax, planes):
        omega, S = response.psd[plane]
        stats = [s for s in response.statistics if s.plane == plane]
        for s, row in zip(stats, S):
            if np.any(row > 0):
                a.loglog(omega, np.where(row > 0, row, np.nan),
                         label=f"{s.name} [({s.unit})$^2$/(rad/s)]")
        a.set_title(f"{plane}: output PSDs")
        a.set_ylabel("PSD")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize="x-small")
    ax[-1].set_xlabel("omega [rad/s]")
    return ax


def plot_turbulence_map(tmap, ax=None):
    """RMS of every output against wind speed, one axes per output.

    Returns
    -------
    ndarray of Axes
    """
    import matplotlib.pyplot as plt

    stats = tmap.responses[0].statistics
    if ax is None:
        _, ax = plt.subplots(len(stats), 1, sharex=True, squeeze=False,
                             figsize=(6, 1.6 * len(stats)))
        ax = ax[:, 0]
    ax = np.atleast_1d(ax)
    if len(ax) != len(stats):
        raise CaseError("ax", ax, f"{len(stats)} axes, one per output")
    for a, s in zip(ax, stats):
        a.plot(tmap.wind_speed, tmap.rms(s.plane, s.name), marker="o")
        a.set_ylabel(f"{s.name} [{s.unit}]", fontsize="small")
        a.grid(True, alpha=0.3)
    ax[-1].set_xlabel("wind speed [m/s]")
    return ax


def plot_limit_cycles(study, fig=None):
    """Amplitude against wind speed, and the time histories.

    Parameters
    ----------
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig = fig or plt.figure(figsize=(8.0, 6.5))
    top, bottom = fig.subplots(2, 1)
    unit = _OUTPUT_UNITS.get(study.output, "")
    cycles = [r for r in study.runs if r.status == "limit cycle"]
    top.plot([r.wind_speed for r in cycles], [r.amplitude for r in cycles], "o-",
             label="limit cycle")
    for r in study.runs:
        if r.status != "limit cycle":
            top.plot(r.wind_speed, np.max(np.abs(r.signal)), "x", color="C3")
            top.annotate(r.status, (r.wind_speed, np.max(np.abs(r.signal))), fontsize=8)
    top.set_xlabel("wind speed [m/s]")
    top.set_ylabel(f"amplitude of {study.output} [{unit}]")
    top.grid(True)
    for r in study.runs:
        bottom.plot(r.time, r.signal, lw=0.8, label=f"{r.wind_speed:g} m/s")
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel(f"{study.output} [{unit}]")
    bottom.legend(fontsize=8, ncol=3)
    bottom.grid(True)
    fig.tight_layout()
    return fig


def plot_design(result, ax=None, window=None):
    """Roots before (open) and after (filled) the design, one panel per plane.

    Parameters
    ----------
    ax : sequence of matplotlib Axes, optional
        One per plane.
    window : (re_min, re_max, im_min, im_max), optional
        Axis limits [rad/s]; default around the dominant roots.

    Returns
    -------
    ndarray of matplotlib Axes
    """
    import matplotlib.pyplot as plt

    planes = sorted({plane for _, plane in result.roots_after}, key=PLANES.index)
    if ax is None:
        _, ax = plt.subplots(1, len(planes), figsize=(5.5 * len(planes), 4.2),
                             squeeze=False)
        ax = ax[0]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for axis, plane in zip(ax, planes):
        for (k, pl), after in result.roots_after.items():
            if pl != plane:
                continue
            color = colors[k % len(colors)]
            label = _point_label(result.operating_points[k], k)
            before = result.roots_before[k, pl].roots
            axis.plot(before.real, before.imag, "o", mfc="none", color=color)
            axis.plot(after.roots.real, after.roots.imag, "o", color=color, label=label)
        dominant = [rs.dominant for (k, pl), rs in result.roots_after.items() if pl == plane]
        top = max(abs(d.imag) for d in dominant)
        span = max(abs(d.real) for d in dominant) or top
        re_min, re_max, im_min, im_max = window or (-2.5 * span, 0.5 * span, 0.0, 2 * top)
        axis.set(xlim=(re_min, re_max), ylim=(im_min, im_max), xlabel="Re sigma [1/s]",
                 ylabel="Im sigma [rad/s]", title=f"{plane}: before (open), after")
        axis.axvline(0.0, color="0.6", lw=0.8)
        axis.legend(fontsize="small")
    return np.asarray(ax)


def _point_label(point, k):
    text = ", ".join(f"{key.rsplit('.', 1)[-1]} "
                     + (value if isinstance(value, str) else f"{value:.4g}")
                     for key, value in point.items())
    return f"point {k}" + (f": {text}" if text else "")
