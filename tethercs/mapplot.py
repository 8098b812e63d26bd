"""Figures of sweeps: frequency maps and stability maps (the paper's Figs 8-11).

This module owns the drawing of a :class:`tethercs.sweep_results.SweepResult`:
:meth:`SweepResult.plot` forwards here, and the figures of several maps (the command line's
``map`` figure, the report's maps) are drawn here. The functions follow the rules of :mod:`tethercs.plot`:
an optional ``ax``, a new pyplot figure without it, never ``pyplot.show()``, case text drawn
as plain text.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_frequency_map", "plot_stability_map", "plot_equilibrium_map", "plot_maps",
           "plot_equilibrium_maps", "plot_mode_map"]

def _new_axes(n):
    """A new pyplot figure of ``n`` panels (``plt.show()`` and Jupyter display it)."""
    import matplotlib.pyplot as plt

    _, axes = plt.subplots(1, n, figsize=(5.6 * n, 4.4), layout="constrained", squeeze=False)
    return list(axes[0])


_LABELS = {"environment.wind_speed": "wind speed U", "cable.length": "cable length L",
           "lower_end.body.mass": "lower body's mass"}


def _display(result, axis):
    """(values in display units, axis label) of one parameter."""
    from .units import display_unit, parse_quantity

    path, unit = result.parameters[axis], result.units[axis]
    shown = display_unit(unit, result.display_units) if unit else ""
    factor = parse_quantity(f"1 {shown}", unit, path) if shown else 1.0
    label = _LABELS.get(path, path)
    return result.coords[axis] / factor, f"{label} [{shown}]" if shown else label


def _title(result, plane, what):
    """"<plane> <what>: <case>", naming the plane's cable theory if it has a figure label."""
    label = "" if result.is_free else result.theory(plane).figure_label
    model = f" ({label})" if label else ""
    from .plot import plain_text

    return f"{plane}{model} {what}{': ' + plain_text(result.name) if result.name else ''}"


def plot_frequency_map(result, plane, ax=None, lines=8):
    """The dominant frequency against the first parameter, one line per second-axis value.

    Points without a result leave gaps and are marked by crosses along the bottom of the
    axes ("no result" in the legend); the legend sits outside the axes.

    Parameters
    ----------
    result : SweepResult
    plane : str
    ax : matplotlib.axes.Axes, optional
    lines : int
        At most this many lines.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib

    ax = _new_axes(1)[0] if ax is None else ax
    pm = result[plane]
    x, xlabel = _display(result, 0)
    freq = pm.frequency.reshape(len(x), -1)
    failed = (pm.status == "failed").reshape(len(x), -1)
    bottom = ax.get_xaxis_transform()  # x in data, y in axes fraction: always visible
    if len(result.coords) > 1:
        values, vlabel = _display(result, 1)
        count = freq.shape[1]
        columns = np.unique(np.linspace(0, count - 1, min(lines, count)).round().astype(int))
        cmap = matplotlib.colormaps["viridis"]
        for n, j in enumerate(columns):
            color = cmap(n / max(len(columns) - 1, 1))
            ax.plot(x, freq[:, j], "-o", ms=2.5, color=color,
                    label=f"{vlabel.split(' [')[0].split()[-1]} = {values[j]:.4g}")
            ax.plot(x[failed[:, j]], np.full(failed[:, j].sum(), 0.03), "x", color=color,
                    transform=bottom)
        title = vlabel
    else:
        ax.plot(x, freq[:, 0], "-o", ms=2.5)
        ax.plot(x[failed[:, 0]], np.full(failed[:, 0].sum(), 0.03), "x", color="C3",
                transform=bottom)
        title = None
    if failed.any():
        ax.plot([], [], "x", color="0.3", label="no result (see the reasons)")
    if ax.get_legend_handles_labels()[0]:  # below the axes, off the data
        ax.legend(fontsize="x-small", title=title, title_fontsize="x-small", ncol=3,
                  loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("frequency of the dominant mode |Im σ| [rad/s]")
    ax.set_title(_title(result, plane, "frequency"))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    return ax


def _shown_values(pm, quantity):
    """The map's values with the points that are neutral within their error set to 0.

    A neutral root's abscissa is rounding (+-1e-7 around a yaw without stiffness); drawn as
    it is, it paints red and blue islands on an all-neutral map.
    """
    values = np.array(getattr(pm, quantity), dtype=float)
    values[pm.stability == "neutral"] = 0.0
    values[pm.status == "failed"] = np.nan
    return values


_MISSING = dict(facecolor="0.82", hatch="///", edgecolor="0.45")  # points without a result


def plot_stability_map(result, plane, ax=None, quantity="spectral_abscissa"):
    """Filled contours of the spectral abscissa (or damping ratio) with the neutral boundary.

    Over the first two parameters of the sweep. Points neutral within their error are drawn
    as exactly neutral (white, the centre of the colour scale); the neutral boundary (the
    zero contour) is drawn bold and named in the legend; points without a result are
    hatched grey, also in the legend, so white means neutral only. A sweep of one parameter
    gives a curve with the zero line and the missing points marked.

    Parameters
    ----------
    result : SweepResult
    plane : str
    ax : matplotlib.axes.Axes, optional
    quantity : {"spectral_abscissa", "damping_ratio"}

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax = _new_axes(1)[0] if ax is None else ax
    pm = result[plane]
    values = _shown_values(pm, quantity)
    label = {"spectral_abscissa": "spectral abscissa [1/s]",
             "damping_ratio": "damping ratio ζ"}[quantity]
    x, xlabel = _display(result, 0)
    failed = pm.status == "failed"
    title = _title(result, plane, "stability")
    if len(result.coords) < 2 or min(result.shape[:2]) < 2:
        flat = values.reshape(len(x), -1)[:, 0]
        missing = failed.reshape(len(x), -1)[:, 0]
        ax.plot(x, flat, "-o", ms=3)
        ax.axhline(0.0, color="k", lw=1.5)
        if missing.any():
            ax.plot(x[missing], np.full(missing.sum(), 0.03), "x", color="C3",
                    transform=ax.get_xaxis_transform(),
                    label="no result (see the reasons)")
            ax.legend(fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, -0.14),
                      frameon=False)
        ax.set(xlabel=xlabel, ylabel=label, title=title)
        return ax
    y, ylabel = _display(result, 1)
    grid = values.reshape(len(x), len(y), -1)[:, :, 0].T
    bad = failed.reshape(len(x), len(y), -1)[:, :, 0].T
    handles = []
    finite = grid[np.isfinite(grid)]
    if finite.size and not finite.any():  # all neutral: one white field, no colour scale
        ax.contourf(x, y, np.where(np.isfinite(grid), 0.0, np.nan), levels=[-1.0, 1.0],
                    colors=["white"])
        handles.append(Patch(facecolor="white", edgecolor="0.5",
                             label="neutral within the roots' errors"))
    elif finite.size:
        sign = 1.0 if quantity == "spectral_abscissa" else -1.0  # positive = unstable side
        lo, hi = float(finite.min()), float(finite.max())
        span = max(abs(lo), abs(hi), 1e-12)
        norm = TwoSlopeNorm(0.0, vmin=min(lo, -1e-3 * span), vmax=max(hi, 1e-3 * span))
        cs = ax.contourf(x, y, grid, levels=21, cmap="RdBu_r" if sign > 0 else "RdBu",
                         norm=norm)
        ax.figure.colorbar(cs, ax=ax, label=label)
        if lo < 0.0 < hi:
            ax.contour(x, y, grid, levels=[0.0], colors="k", linewidths=2.5)
            handles.append(Line2D([], [], color="k", lw=2.5, label="neutral boundary"))
    # what the contours leave unpainted has no result: hatched grey, never white
    ax.patch.set(facecolor=_MISSING["facecolor"], hatch=_MISSING["hatch"],
                 edgecolor=_MISSING["edgecolor"])
    if bad.any():
        handles.append(Patch(**_MISSING, label="no result (see the reasons)"))
    if handles:
        ax.legend(handles=handles, fontsize="x-small", loc="upper center",
                  bbox_to_anchor=(0.5, -0.14), ncol=len(handles), frameon=False)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    return ax


def plot_equilibrium_map(result, name="mass", *, lines=8, ax=None, unit=""):
    """An equilibrium variable (``"mass"``, ``"ballonet_fill"``, ``"altitude"``, ...)
    against the first parameter, one line per value of the second (in SI units).

    Returns
    -------
    matplotlib.axes.Axes
    """
    values = result.equilibrium(name)
    if ax is None:
        ax = _new_axes(1)[0]
    x = result.coords[0]
    columns = values.reshape(len(x), -1)
    picks = np.unique(np.linspace(0, columns.shape[1] - 1, min(lines, columns.shape[1]))
                      .round().astype(int))
    for j in picks:
        label = (f"{result.parameters[1]} = {result.coords[1][j]:.6g} {result.units[1]}"
                 if len(result.parameters) > 1 else None)
        ax.plot(x, columns[:, j], marker=".", label=label)
    ax.set(xlabel=f"{result.parameters[0]} [{result.units[0]}]",
           ylabel=f"{name} [{unit}]" if unit else name)
    if len(result.parameters) > 1:
        ax.legend(fontsize="small")
    return ax


def _figure(fig, size):
    """``fig``, or a new pyplot figure of ``size`` (constrained layout)."""
    if fig is not None:
        return fig
    import matplotlib.pyplot as plt

    return plt.figure(figsize=size, layout="constrained")


def plot_maps(result, kinds=("stability", "frequency"), fig=None):
    """A figure of maps: one row per kind, one column per plane.

    Parameters
    ----------
    result : SweepResult
    kinds : sequence of {"stability", "frequency"}
        The rows, from the top.
    fig : matplotlib.figure.Figure, optional
        A new pyplot figure by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    planes = result.planes
    fig = _figure(fig, (5.8 * len(planes), 4.5 * len(kinds)))
    axes = fig.subplots(len(kinds), len(planes), squeeze=False)
    for row, kind in enumerate(kinds):
        for col, plane in enumerate(planes):
            result.plot(kind, plane, ax=axes[row, col])
    return fig


def plot_equilibrium_maps(result, names=("mass", "ballonet_fill"), fig=None):
    """A figure of equilibrium variables over a sweep, side by side.

    Parameters
    ----------
    result : SweepResult
    names : sequence of str
        Equilibrium variables (see :func:`plot_equilibrium_map`).
    fig : matplotlib.figure.Figure, optional
        A new pyplot figure by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(fig, (5.6 * len(names), 4.4))
    for ax, name in zip(fig.subplots(1, len(names), squeeze=False)[0], names):
        result.plot_equilibrium(name, ax=ax)
    return fig


def plot_mode_map(result, plane, mode="pendulum", ax=None, lines=8):
    """A named mode's damping ratio against the first parameter, one line per value of the
    second (a free system's ``"pendulum"``: the two bodies swinging against each other).

    Parameters
    ----------
    result : SweepResult
    plane : str
    mode : str
        One of ``result.mode_names``.
    ax : matplotlib.axes.Axes, optional
    lines : int
        At most this many lines.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib

    ax = _new_axes(1)[0] if ax is None else ax
    x, xlabel = _display(result, 0)
    zeta = result[plane].mode_damping_ratio(mode).reshape(len(x), -1)
    if len(result.coords) > 1:
        values, vlabel = _display(result, 1)
        columns = np.unique(np.linspace(0, zeta.shape[1] - 1, min(lines, zeta.shape[1]))
                            .round().astype(int))
        cmap = matplotlib.colormaps["viridis"]
        for n, j in enumerate(columns):
            ax.plot(x, zeta[:, j], "-o", ms=2.5, color=cmap(n / max(len(columns) - 1, 1)),
                    label=f"{vlabel.split(' [')[0].split()[-1]} = {values[j]:.4g}")
        ax.legend(fontsize="x-small", title=vlabel, title_fontsize="x-small", ncol=3,
                  loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    else:
        ax.plot(x, zeta[:, 0], "-o", ms=2.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"damping ratio of the {mode} mode ζ")
    ax.set_title(_title(result, plane, f"{mode} mode"))
    ax.grid(alpha=0.3)
    return ax
