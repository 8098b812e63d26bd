"""The text report: what ``tethercs report CASE`` prints and writes beside the HTML report.

This module owns the plain-text summary of one case (its inputs, the stability verdict and
the roots of both planes, the commands to run next), the JSON text of results, and the files
the text report writes into a report directory (:data:`REPORT_TEXT_FILES`: the text, the
equilibrium as JSON and the cable profile plot). The HTML report is :mod:`tethercs.report`;
the command line (:mod:`tethercs.cli`) composes the two.
"""

from __future__ import annotations

import json

import numpy as np

from .errors import CaseError
from .model import PLANES

__all__ = ["REPORT_TEXT_FILES", "case_summary", "next_steps", "roots_section",
           "stability_line", "save_plot", "to_json", "write_report_files"]


def new_figure(size):
    """A figure outside pyplot: the caller saves it and nothing displays or keeps it."""
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


# what ``report -o DIR`` writes: the text report and its data, then the HTML report's files
REPORT_TEXT_FILES = ("report.txt", "equilibrium.json", "equilibrium.png")


def roots_section(system, bar=None):
    """A stability summary and the roots of both planes (a free system's axial motion too).

    ``bar``, a progress bar, advances once per plane. An analysis not built for a free
    system (a glide path's) gives its reason in place of its roots.
    """
    from .roots import roots as find_roots

    free = getattr(system, "is_free", False)
    results = {}
    for plane in PLANES:
        if bar is not None:
            bar.set_postfix_str(f"{plane} roots")
        results[plane] = _refused(free, find_roots, system, plane)
        if bar is not None:
            bar.update()
    lines = [stability_line(plane, rs) for plane, rs in results.items()]
    if free:
        lines.append(axial_line(system))
    summary = _titled("Stability", "\n".join(lines))
    return "\n\n".join([summary] + [_titled(f"{plane.capitalize()} roots", str(rs))
                                     for plane, rs in results.items()
                                     if not isinstance(rs, CaseError)])


def _refused(free, analysis, *args):
    """``analysis(*args)``, or for a free system the CaseError of an analysis not built for
    it (returned, to be shown)."""
    try:
        return analysis(*args)
    except CaseError as exc:
        if not free:
            raise
        return exc


def axial_line(system):
    """A free system's axial motion in one line: its heave and its rigid-body root."""
    from .free_axial import free_axial_motion

    ax = _refused(True, free_axial_motion, system)
    if isinstance(ax, CaseError):
        return f"{'axial':<12}  not built for this system: {ax}"
    return (f"{'axial':<12}  {ax.stability}, heave root {ax.heave_root:.4g} 1/s (time "
            f"constant {ax.time_constant:.4g} s); position root 0 (rigid-body)")


def stability_line(plane, rs):
    """One line: the plane's verdict and its dominant root with period and damping (or the
    reason an analysis gave for not taking the system, a CaseError)."""
    if isinstance(rs, CaseError):
        return f"{plane:<12}  not built for this system: {rs}"
    root = rs.dominant
    if root is None:
        return f"{plane:<12}  {rs.stability}: no root in the region searched"
    k = int(np.argmin(np.abs(rs.roots - root)))
    shape = (f"{root.real:.4g} ± {abs(root.imag):.4g}i rad/s, period {rs.period[k]:.4g} s, "
             f"damping ratio {rs.damping_ratio[k]:.3g}" if root.imag else
             f"{root.real:.4g} rad/s (not oscillating)")
    certified = "" if rs.certified else " (NOT certified: see the notes below)"
    return f"{plane:<12}  {rs.stability}, dominant root {shape}{certified}"


def save_plot(eq, path):
    """Save ``eq.plot()`` to an image file, atomically (no display needed)."""
    from .files import save_figure as save

    fig = new_figure((7, 5))
    eq.plot(ax=fig.add_subplot())
    save(fig, path, dpi=120)


def to_json(data):
    """JSON text of results, with numpy arrays and complex numbers made plain."""
    return json.dumps(data, indent=2, default=_plain)


def _plain(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def _titled(title, body):
    return f"{title}\n{'-' * len(title)}\n{body}"


def case_summary(system):
    """A short description of the case's inputs, in SI and (for US cases) US units.

    Parameters
    ----------
    system : TetheredSystem

    Returns
    -------
    str
    """
    from .free_statics import lower_drag_area
    from .units import format_quantity

    cable, body, env = system.cable, system.body, system.environment
    free = getattr(system, "is_free", False)
    lower = system.lower_end.body if free else None
    rows = [("cable length", cable.length, "m"), ("cable diameter", cable.diameter, "m"),
            ("cable mass per length", cable.mass_per_length, "kg/m")]
    rows += ([(f"lower body {lower.name!r} mass", lower.mass, "kg"),
              (f"lower body {lower.name!r} drag area", lower_drag_area(system), "m^2"),
              ("lower body altitude", system.lower_end.altitude, "m")] if free
             else [("wind speed", env.wind_speed, "m/s")])
    rows.append(("structure mass (without gas and ballonet air)" if body.gas is not None
                 else "body mass", body.mass, "kg"))
    if body.volume is not None:
        rows.append(("hull volume" if body.gas is not None else "body volume", body.volume,
                     "m^3"))
    if body.gas is not None:
        rows.append(("pressure ceiling", body.gas.ceiling(body.volume), "m"))
    if body.buoyancy is not None:
        rows.append(("body buoyancy", body.buoyancy, "N"))
    systems = ("SI", "US") if system.display_units == "US" else ("SI",)
    cells = [(label, *(format_quantity(value, unit, s) for s in systems))
             for label, value, unit in rows]
    fluid = ("ISA standard atmosphere" if env.fluid == "isa"
             else f"constant density {format_quantity(env.density, 'kg/m^3', 'SI')}")
    ground = format_quantity(env.ground_altitude, "m", systems[-1])
    title = f"Case {system.name}" if system.name else "Case"
    lines = [title, "-" * len(title)] + ([system.description] if system.description else [])
    from .report_html import wind_description

    if free:  # nothing holds it: no ground, no wind
        return "\n".join(lines + [_table(cells), f"fluid: {fluid}; free flight: the stream "
                                   "relative to the system is found by its force balance"])
    lines += [_table(cells), f"fluid: {fluid}, ground altitude {ground}",
              f"wind: {wind_description(env)}"]
    return "\n".join(lines)


def _table(rows):
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))).rstrip()
                     for row in rows)


def next_steps(case, free=False):
    """The commands to run next on this case (``free``: a free system's)."""
    steps = [(f"tethercs equilibrium {case} --json", "the equilibrium as JSON, with the profile"),
             (f"tethercs equilibrium {case} --plot eq.png", "a plot of the cable profile"),
             (f"tethercs roots {case} --plane lateral", "the roots of one plane")]
    steps.append((f"tethercs report {case} --set cable.length=\"120 m\"",
                  "the same on another line") if free else
                 (f"tethercs report {case} --set environment.wind_speed=\"30 ft/s\"",
                  "the same in another wind"))
    steps.append((f"tethercs report {case} -o report", "write this report (and the HTML "
                  "report) into a directory"))
    steps.append(("tethercs cases", "the packaged cases"))
    width = max(len(command) for command, _ in steps)
    return "\n".join(["Commands", "--------"]
                     + [f"{command:<{width}}  {what}" for command, what in steps])


def write_report_files(directory, text, eq):
    """Write the report text, the equilibrium data and the profile plot into ``directory``.

    Parameters
    ----------
    directory : pathlib.Path
        An existing directory (the report's staging directory: see
        :func:`tethercs.files.staged_directory`).
    text : str
    eq : Equilibrium

    Returns
    -------
    list of pathlib.Path
        :data:`REPORT_TEXT_FILES` in ``directory``.
    """
    from .files import write_text

    text_file, data_file, plot_file = (directory / name for name in REPORT_TEXT_FILES)
    written = [write_text(text_file, text + "\n"),
               write_text(data_file, to_json(eq.to_dict()) + "\n")]
    save_plot(eq, plot_file)
    written.append(plot_file)
    return written
