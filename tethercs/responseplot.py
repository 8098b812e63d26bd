"""Figures of responses: exact frequency responses (Bode, Nyquist) and time responses.

This module owns the drawing of a frequency response (a ``control.FrequencyResponseData`` of
one input and one output) as the command line's Bode and Nyquist plots and the report's gust
Bode plots, and of a simulated time response (the command line's ``simulate`` figure). The
rules of :mod:`tethercs.plot` hold: an optional figure, a new pyplot figure without it (so
``plt.show()`` and Jupyter display it), never ``pyplot.show()``, case text drawn as plain
text. Each function returns the figure it drew.
"""

from __future__ import annotations

import numpy as np

from .plot import plain_text

__all__ = ["plot_bode", "plot_nyquist", "plot_gust_bode", "plot_simulation"]


def _figure(fig, size):
    """``fig``, or a new pyplot figure of ``size`` (constrained layout)."""
    if fig is not None:
        return fig
    import matplotlib.pyplot as plt

    return plt.figure(figsize=size, layout="constrained")


def plot_bode(H, title, unit, fig=None, *, wrap_phase=False):
    """The Bode plot of a one-input, one-output response (``control.bode_plot``).

    Parameters
    ----------
    H : control.FrequencyResponseData or list of them
        Several responses share the axes (their names label them).
    title : str
        Drawn as plain text.
    unit : str
        The response's unit, e.g. ``"rad per m/s"``.
    fig : matplotlib.figure.Figure, optional
    wrap_phase : bool
        The phase within [-180, 180) deg instead of unwrapped (a response through many
        resonances turns by thousands of degrees).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control

    fig = _figure(fig, (7.0, 6.0))
    axes = fig.subplots(2, 1, sharex=True).reshape(2, 1)
    control.bode_plot(H, ax=axes, wrap_phase=wrap_phase)
    axes[0, 0].set_title(plain_text(title))
    axes[0, 0].set_ylabel(f"magnitude [{unit}]")
    axes[1, 0].set_ylabel("phase [deg]")
    axes[1, 0].set_xlabel("frequency ω [rad/s]")
    return fig


def plot_nyquist(H, title, unit, fig=None):
    """The Nyquist plot of a one-input, one-output response (``control.nyquist_plot``).

    The frequencies start above 0, so the contour is not closed: no encirclement count.

    Parameters
    ----------
    H : control.FrequencyResponseData
    title : str
        Drawn as plain text.
    unit : str
        The response's unit.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import control

    fig = _figure(fig, (6.5, 6.0))
    ax = fig.add_subplot()
    control.nyquist_plot(control.nyquist_response(H, warn_encirclements=False), ax=ax)
    ax.set_title(plain_text(title))
    ax.set_xlabel(f"real part [{unit}]")
    ax.set_ylabel(f"imaginary part [{unit}]")
    return fig


def plot_gust_bode(H, gust, output, what, fig=None):
    """The report's Bode plot of a gust response: magnitude (log-log) and unwrapped phase.

    Parameters
    ----------
    H : control.FrequencyResponseData
        From the gust input ``gust`` [m/s] to the attitude ``output`` [rad].
    gust, output : str
        The signal names.
    what : str
        What the response means, e.g. ``"vertical gust to pitch"``.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    response = np.asarray(H.frdata)[0, 0]
    fig = _figure(fig, (7.0, 5.2))
    mag, phase = fig.subplots(2, 1, sharex=True)
    mag.loglog(H.omega, np.abs(response))
    mag.set_ylabel(f"|{output}/{gust}| [rad/(m/s)]")
    mag.set_title(f"{what}: {gust} → {output}")
    mag.grid(True, which="both", alpha=0.3)
    phase.semilogx(H.omega, np.degrees(np.unwrap(np.angle(response))))
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("ω [rad/s]")
    phase.grid(True, which="both", alpha=0.3)
    return fig


def plot_simulation(t, y, names, title, fig=None):
    """Simulated outputs against time, one axes per output, each with its unit.

    Parameters
    ----------
    t : array_like
        Times [s].
    y : ndarray
        The outputs (rows per time, columns in the order of
        :data:`tethercs.signals.NONLINEAR_OUTPUTS`).
    names : sequence of str
        The outputs to draw.
    title : str
        Drawn as plain text.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .signals import _OUTPUT_UNITS, NONLINEAR_OUTPUTS

    fig = _figure(fig, (7.0, 9.0))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names):
        ax.plot(t, y[:, NONLINEAR_OUTPUTS.index(name)])
        ax.set_ylabel(f"{name} [{_OUTPUT_UNITS.get(name, '')}]")
        ax.grid(True)
    axes[0].set_title(plain_text(title))
    axes[-1].set_xlabel("t [s]")
    return fig
