"""Figures of tethercs results, as plain functions that draw on matplotlib Axes.

This module owns the figures of an equilibrium (the cable profile; the density and wind along
the cable) and of a root set (the roots locus); the other results' figures are in
:mod:`tethercs.mapplot`, :mod:`tethercs.studyplot` and :mod:`tethercs.responseplot`.

Each function takes the result to draw and an optional ``ax`` and returns the axes drawn on.
Without ``ax`` it draws on a new pyplot figure (``plt.figure``/``plt.subplots``), so that
``plt.show()`` and Jupyter display it; with ``ax`` it makes no figure. None of them calls
``pyplot.show()``: display is the caller's choice, and the functions work with any backend,
including the non-interactive Agg. Every ``.plot()`` method of a tethercs result follows the
same rule. Text from the case (its name) is drawn as plain text, never as mathtext.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plot_equilibrium", "plot_fluid_profile", "plot_root_locus", "plain_text",
           "plot_free_flight", "plot_glide_path"]

from .units import FOOT as _FT
from .units import POUND_FORCE as _LBF

_DISPLAY = {"SI": ("m", 1.0, "N", 1.0), "US": ("ft", 1 / _FT, "lbf", 1 / _LBF)}


def _new_axes():
    """Axes on a new pyplot figure: ``plt.show()`` and Jupyter display it."""
    import matplotlib.pyplot as plt

    return plt.figure().add_subplot()


def plain_text(text):
    """Text that matplotlib draws as written: a ``$`` (in a case's name) starts no mathtext.

    Parameters
    ----------
    text : str

    Returns
    -------
    str
        ``text`` with every ``$`` escaped.
    """
    return str(text).replace("$", r"\$")


def plot_equilibrium(eq, ax=None, *, units=None, cmap="viridis", colorbar=True):
    """Plot the equilibrium cable profile, coloured by tension, with the body and the anchor.

    The picture of DeLaurier's Fig. 7 for one cable length: height against downwind distance at
    equal scales, the anchor at the origin.

    Parameters
    ----------
    eq : Equilibrium
        The static equilibrium to draw.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure by default.
    units : {"SI", "US"}, optional
        Units of the axes and the tension scale; the system's ``display_units`` by default.
    cmap : str or matplotlib.colors.Colormap, optional
        Colour map of the tension.
    colorbar : bool, optional
        Add a colour bar of the tension.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.collections import LineCollection

    units = units or eq.system.display_units
    if units not in _DISPLAY:
        raise ValueError(f"units = {units!r}: 'SI' or 'US'")
    length_unit, lk, force_unit, fk = _DISPLAY[units]
    ax = _new_axes() if ax is None else ax
    p = eq.profile
    points = np.column_stack([p.x * lk, p.z * lk])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    tension = 0.5 * (p.tension[:-1] + p.tension[1:]) * fk
    lines = LineCollection(segments, cmap=cmap, linewidths=2.5, label="cable")
    lines.set_array(tension)
    ax.add_collection(lines)
    ax.plot([0.0], [0.0], marker="^", color="black", markersize=10, linestyle="none",
            label="anchor")
    ax.plot([p.x[-1] * lk], [p.z[-1] * lk], marker="o", color="tab:red", markersize=10,
            linestyle="none", label="body (attachment point)")
    for k, b in enumerate(getattr(eq, "bodies", ())):  # bodies along the cable
        ax.plot([b.x * lk, b.x_upper * lk], [b.z * lk, b.z_upper * lk], marker="s",
                color="tab:orange", markersize=7, label=None if k else "body along the cable")
        ax.annotate(b.name, (b.x_upper * lk, b.z_upper * lk), textcoords="offset points",
                    xytext=(6, 0), fontsize=8)
    _annotate_end(ax, points[-1], eq.tension_top * fk, eq.angle_top, force_unit, above=True)
    _annotate_end(ax, points[0], eq.tension_anchor * fk, eq.angle_anchor, force_unit,
                  above=False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.margins(0.08)
    ax.set_xlabel(f"downwind distance x [{length_unit}]")
    ax.set_ylabel(f"height z [{length_unit}]")
    ax.set_title(_title(eq, lk, length_unit))
    ax.legend(loc="center right", fontsize="small")
    if colorbar:
        ax.figure.colorbar(lines, ax=ax, label=f"tension [{force_unit}]")
    return ax


def plot_fluid_profile(eq, fig=None):
    """Density and wind speed along the cable against the height above the anchor (SI).

    Parameters
    ----------
    eq : Equilibrium
    fig : matplotlib.figure.Figure, optional
        A new pyplot figure by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(8.0, 4.0), layout="constrained")
    profile = eq.profile
    height = profile.z
    density, wind = profile.density_along(profile.s), profile.wind_along(profile.s)
    left, right = fig.subplots(1, 2, sharey=True)
    for ax, values, label in ((left, density, "density [kg/m^3]"),
                              (right, wind, "wind speed [m/s]")):
        ax.plot(values, height)
        ax.plot(values[-1:], height[-1:], "o", color="C3", label="body (A)")
        ax.set_xlabel(label)
        ax.grid(True, alpha=0.3)
    left.set_ylabel("height above the anchor [m]")
    right.legend(loc="best")
    return fig


def _annotate_end(ax, point, tension, angle, force_unit, above):
    """Tension and elevation beside a cable end: left of the top, right of the anchor."""
    text = f"T = {tension:.4g} {force_unit}\n\u03c6 = {math.degrees(angle):.2f}\u00b0"
    ax.annotate(text, xy=point, xytext=(-12, 0) if above else (12, 0),
                textcoords="offset points", ha="right" if above else "left", va="center",
                fontsize="small")


def _title(eq, lk, length_unit):
    sys = eq.system
    speed_unit, sk = ("ft/s", 1 / _FT) if length_unit == "ft" else ("m/s", 1.0)
    name = f"{plain_text(sys.name)}: " if sys.name else ""
    return (f"{name}L = {sys.cable.length * lk:.4g} {length_unit}, "
            f"U = {sys.environment.wind_speed * sk:.3g} {speed_unit}")


def plot_root_locus(rootset, ax=None, grid=200):
    """The roots-locus plot of DeLaurier's Figs 3-4: where Re chi = 0 and Im chi = 0.

    The characteristic function is evaluated on a grid over the root set's region (one
    vectorised call); its zero-contours of the real part (solid) and the imaginary part (dashed)
    cross at the roots, which are marked.

    Parameters
    ----------
    rootset : RootSet
    ax : matplotlib.axes.Axes, optional
    grid : int
        Points along each side of the grid.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_axes() if ax is None else ax
    x0, x1, y0, y1 = rootset.region
    x = np.linspace(x0, x1, grid)
    y = np.linspace(y0, y1, grid)
    value = rootset.function(x[None, :] + 1j * y[:, None])
    # cos and sin of the phase: smooth, and zero exactly where Re and Im of chi are.
    unit = value / np.where(value == 0, 1.0, np.abs(value))
    ax.contour(x, y, unit.real, levels=[0.0], colors="C0", linewidths=1.2)
    ax.contour(x, y, unit.imag, levels=[0.0], colors="C1", linewidths=1.2, linestyles="dashed")
    ax.plot([], [], color="C0", label="Re χ = 0")
    ax.plot([], [], color="C1", linestyle="dashed", label="Im χ = 0")
    ax.plot(rootset.roots.real, rootset.roots.imag, "o", mfc="none", mec="k", label="roots")
    if rootset.dominant is not None:
        d = rootset.dominant
        ax.plot([d.real], [d.imag], "x", color="C3", ms=9, label=f"dominant {d:.4g}")
    if x0 < rootset.asymptote < x1:
        ax.axvline(rootset.asymptote, color="0.6", lw=0.8, ls=":", label="cable-mode asymptote")
    ax.axvline(0.0, color="0.3", lw=0.6)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("Re σ [1/s]")
    ax.set_ylabel("Im σ [rad/s]")
    status = "certified" if rootset.certified else "not certified"
    ax.set_title(f"{rootset.plane} roots locus ({len(rootset.roots)} roots, {status})")
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_glide_path(eq, ax=None):
    """A free system on its glide path: the line's profile in the frame moving with the
    system (forward horizontal, altitude), the bodies at its ends and the stream past them.

    Parameters
    ----------
    eq : tethercs.FreeEquilibrium
        On a glide path (``eq.is_glide``).
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_axes() if ax is None else ax
    length_unit, lk, _, _ = _DISPLAY[eq.system.display_units]
    x, z = eq.profile.x, eq.profile.z
    ax.plot(x * lk, (eq.altitude_bottom + z) * lk, color="k")
    for body, end in zip(eq.bodies, (-1, 0)):
        bx, bz = float(x[end]), float(z[end])
        ax.plot([bx * lk], [(eq.altitude_bottom + bz) * lk], "o", color="C0")
        ax.annotate(plain_text(body.name), (bx * lk, (eq.altitude_bottom + bz) * lk),
                    xytext=(6, 0), textcoords="offset points", va="center")
    c, sn = np.cos(eq.path_angle), np.sin(eq.path_angle)
    ax.annotate("", xy=(0.8 - 0.12 * c, 0.5 - 0.12 * sn), xycoords="axes fraction",
                xytext=(0.8 + 0.12 * c, 0.5 + 0.12 * sn),
                arrowprops=dict(arrowstyle="->", color="C1"))
    ax.text(0.8, 0.5 - 0.17, "relative stream", transform=ax.transAxes, ha="center",
            color="C1")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"forward along the path [{length_unit}]")
    ax.set_ylabel(f"altitude [{length_unit}]")
    ax.set_title(plain_text(f"{eq.system.name}: path {np.degrees(eq.path_angle):+.1f} deg at "
                            f"{eq.stream_speed:.3g} m/s"))
    return ax


def plot_free_flight(eq, ax=None):
    """A free system in its steady flight: the tension along the vertical line, the bodies at
    its ends and the stream past them (arrow), in the frame moving with the system.

    Parameters
    ----------
    eq : tethercs.FreeEquilibrium
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_axes() if ax is None else ax
    length_unit, lk, force_unit, fk = _DISPLAY[eq.system.display_units]
    s = np.linspace(0.0, eq.length, 101)
    altitude = (eq.altitude_bottom + s) * lk
    ax.plot(eq.tension_at(s) * fk, altitude, color="k")
    for body, z in zip(eq.bodies, (eq.altitude_top, eq.altitude_bottom)):
        tension = eq.tension_top if z == eq.altitude_top else eq.tension_bottom
        ax.plot([tension * fk], [z * lk], "o", color="C0")
        ax.annotate(plain_text(body.name), (tension * fk, z * lk), xytext=(6, 0),
                    textcoords="offset points", va="center")
    way = "ascent" if eq.ascending else "descent"
    ax.annotate("", xy=(0.92, 0.15 if eq.ascending else 0.85), xycoords="axes fraction",
                xytext=(0.92, 0.85 if eq.ascending else 0.15),
                arrowprops=dict(arrowstyle="->", color="C1"))
    ax.text(0.9, 0.5, "relative stream", rotation=90, transform=ax.transAxes, ha="right",
            va="center", color="C1")
    ax.set_xlabel(f"tension [{force_unit}]")
    ax.set_ylabel(f"altitude [{length_unit}]")
    ax.set_title(plain_text(f"{eq.system.name}: {way} at {eq.stream_speed:.3g} m/s"))
    return ax
