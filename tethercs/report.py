"""The stability report of one case: a self-contained HTML page.

:func:`report` writes ``report.html`` into a directory. For an anchored system: the case's
inputs in its own units and the modelling assumptions, the equilibrium (table and figure),
the certified roots of each plane (table and roots-locus plot), Bode plots of the gust
responses (vertical gust to pitch, side gust to yaw), the RMS motion and tension in light
MIL-F-8785C turbulence (tables and output PSDs) and the stability and frequency maps over a
modest grid around the operating point. For a free system (``lower_end.kind = "free"``,
:mod:`tethercs.free_report`): its inputs, its steady flight, the certified roots of both
horizontal planes with the rigid-body, translation and pendulum roots named, the pendulum
mode and the payload's pointing, the axial motion and the maps over the line's length and
the lower body's mass. The figures (drawn by the plotting modules :mod:`tethercs.plot`,
:mod:`tethercs.responseplot`, :mod:`tethercs.mapplot` and :mod:`tethercs.studyplot`) are
embedded as PNG images, so the file stands alone; a ``map.npz`` with the map's data is written
beside it (:data:`REPORT_FILES`).

The kind of system chooses the sections (:func:`report_kind`: an :class:`AnchoredReport` or a
:class:`~tethercs.free_report.FreeReport`); the page, the maps and the files are the same.
Every text that comes from the case (its name, description, values, reasons) is escaped before
it reaches the page (:mod:`tethercs.report_html`), and nothing is written outside the
directory: the files are built in a temporary directory inside it and moved into place
together at the end, an interrupted or failed report leaves the directory as it was, and
symbolic links in it are refused.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import CaseError
from .free_report import FreeReport
from .lower_end import is_free
from .model import PLANES
from .report_html import (ReportKind, case_rows, find_roots, roots_section,
                          wind_description)
from .report_html import escape as _e
from .report_html import figure as _figure
from .report_html import note as _note
from .report_html import page as _page
from .report_html import section as _section
from .report_html import table as _table
from .theories import theory_for

__all__ = ["report", "default_map_grid", "report_kind", "AnchoredReport", "REPORT_FILES",
           "GRID_LABELS", "wind_description"]

REPORT_FILE = "report.html"
MAP_FILE = "map.npz"
REPORT_FILES = (REPORT_FILE, MAP_FILE)  # everything report() writes, in its directory
# (plane, gust input, output, what it means)
BODE = (("longitudinal", "w_gust", "theta", "vertical gust to pitch"),
        ("lateral", "v_gust", "psi", "side gust to yaw"))
_MAP_POINTS = (13, 6)  # wind speeds x cable lengths of the default map
GRID_LABELS = {"environment.wind_speed": "wind speeds", "cable.length": "cable lengths",
               "lower_end.body.mass": "lower-body masses"}  # the maps' dimensions, in words


def report(sys, directory, *, wind_speed=None, cable_length=None, mass=None, executor=None,
           progress=False):
    """Write the stability report of a case into a directory.

    Parameters
    ----------
    sys : TetheredSystem
        Anchored, or free (``lower_end.kind = "free"``: its steady flight, the pendulum mode
        and the payload's pointing, the axial motion; no gust responses).
    directory : str or os.PathLike
        Created if missing; only ``report.html`` and ``map.npz`` (:data:`REPORT_FILES`) are
        written, inside it, replacing earlier ones. They are built in a temporary directory
        inside it and moved into place at the end: an error or an interrupt leaves the
        directory as it was. A symbolic link of either name in it is refused.
    wind_speed, cable_length : array_like of float or str, optional
        The grid of the stability and frequency maps (SI, or strings with units); by default
        :func:`default_map_grid`. A free system has no wind: its map is over
        ``cable_length`` and ``mass``.
    mass : array_like of float or str, optional
        A free system's lower-body masses of its map (default
        :func:`tethercs.free_report.default_free_grid`).
    executor : concurrent.futures.Executor, optional
        Runs the map (see :func:`tethercs.sweep`).
    progress : bool
        Progress bars (tqdm, on stderr) of the report's sections and of its map.

    Returns
    -------
    pathlib.Path
        The HTML file written.

    Raises
    ------
    tethercs.files.OutputError
        When ``directory`` is a file, or holds a link or a directory of a report file's name.
    CaseError
        A map dimension the system does not have (``wind_speed`` of a free system, ``mass``
        of an anchored one).

    Examples
    --------
    >>> import tethercs as tc
    >>> path = tc.report(tc.load_case("delaurier1972"), "report")  # doctest: +SKIP
    >>> path = tc.report(tc.load_case("balloon_flight_train"), "train")  # doctest: +SKIP
    """
    from .files import staged_directory

    parameters = report_kind(sys).map_parameters(sys, wind_speed, cable_length, mass)
    directory = Path(directory)
    with staged_directory(directory, REPORT_FILES) as staging:
        build_report(sys, staging, parameters=parameters, executor=executor,
                     progress=progress)
    return directory / REPORT_FILE


def report_kind(sys):
    """The sections of a system's report: :class:`~tethercs.free_report.FreeReport` for a
    free system, :class:`AnchoredReport` otherwise."""
    return FreeReport() if is_free(sys) else AnchoredReport()


def build_report(sys, directory, *, parameters=None, executor=None, progress=False):
    """Write :data:`REPORT_FILES` into an existing (staging) directory; see :func:`report`.

    ``parameters`` is the map's grid, ``{field path: values}`` (default: the kind's,
    :meth:`AnchoredReport.map_parameters`).

    Returns
    -------
    list of pathlib.Path
        The files written (no ``map.npz`` when the sweep refuses the system's map: the page
        says why).
    """
    from tqdm.auto import tqdm

    from .files import write_text
    from .sweep import sweep

    kind = report_kind(sys)
    if parameters is None:
        parameters = kind.map_parameters(sys)
    eq = sys.equilibrium()
    sections = [kind.inputs_section(sys)]
    with tqdm(kind.steps(sys, eq), desc="HTML report", disable=not progress,
              leave=True) as bar:
        for what, build in bar:
            bar.set_postfix_str(what)
            sections.append(build())
    try:
        stability = sweep(sys, parameters, executor=executor, progress=progress)
    except CaseError as exc:  # a map the sweep does not take (a glide path's): a note
        if not getattr(eq, "is_glide", False):  # a bad grid or field stays an error
            raise
        sections.append(_section("Stability and frequency maps", _note(exc, "No map: "),
                                 anchor="maps"))
        return [write_text(directory / REPORT_FILE, _page(sys, sections))]
    stability.save(directory / MAP_FILE)
    sections.append(_maps_section(stability, kind.map_note(sys)))
    page = write_text(directory / REPORT_FILE, _page(sys, sections))
    return [page, directory / MAP_FILE]


class AnchoredReport(ReportKind):
    """The sections of an anchored system's report (a :class:`~tethercs.report_html.ReportKind`):
    the equilibrium and the fluid along the cable, both planes' roots, the gust responses and
    the turbulence; the maps over wind speed and cable length."""

    @staticmethod
    def map_parameters(sys, wind_speed=None, cable_length=None, mass=None):
        """The grid over wind speed and cable length (:func:`default_map_grid` where not
        given)."""
        if mass is not None:
            raise CaseError("mass", mass, "none for an anchored system: the lower-body mass "
                            "is a free system's map dimension (lower_end.kind = 'free'); map "
                            "wind_speed and cable_length")
        default_wind, default_length = default_map_grid(sys)
        return {"environment.wind_speed": default_wind if wind_speed is None else wind_speed,
                "cable.length": default_length if cable_length is None else cable_length}

    @staticmethod
    def inputs_section(sys):
        """The case in its own units and the modelling assumptions."""
        return _inputs_section(sys)

    @staticmethod
    def steps(sys, eq):
        """Equilibrium, fluid, both planes' roots, gust responses, turbulence."""
        steps = [("equilibrium", lambda: _equilibrium_section(eq)),
                 ("fluid along the cable", lambda: _fluid_section(eq))]
        steps += [(f"{plane} roots", lambda plane=plane: roots_section(
            plane, find_roots(sys, plane))) for plane in PLANES]
        steps.append(("gust responses", lambda: _bode_section(sys)))
        steps.append(("turbulence", lambda: _turbulence_section(sys)))
        return steps

    @staticmethod
    def map_note(sys):
        """The longitudinal theory's note (none for the paper's)."""
        return _coupled_note(sys)


def _coupled_note(sys):
    """The longitudinal theory's note on where it is used (none for the paper's)."""
    return theory_for(sys, "longitudinal").note


def default_map_grid(sys):
    """The report's map grid: wind from calm to 3 U and cable lengths from L/4 to 2 L.

    Parameters
    ----------
    sys : TetheredSystem

    Returns
    -------
    wind_speed, cable_length : ndarray
        13 wind speeds [m/s] and 6 cable lengths [m] (10 m/s wide in calm air; with bodies
        along the cable, from just above the highest one).
    """
    top = 3.0 * sys.environment.wind_speed if sys.environment.wind_speed > 0 else 10.0
    length = sys.cable.length
    # bodies along the cable stay where they are: the shortest cable still holds them
    shortest = max([0.25 * length] + [1.05 * b.position for b in sys.cable.bodies])
    return (np.linspace(0.0, min(top, 200.0), _MAP_POINTS[0]),
            np.linspace(shortest, 2.0 * length, _MAP_POINTS[1]))


# ---------------------------------------------------------------------------------------------
# Sections of an anchored system
# ---------------------------------------------------------------------------------------------

def _inputs_section(sys):
    """The case as its file states it (its own units) and the modelling assumptions."""
    rows = case_rows(sys)
    env, analysis, body = sys.environment, sys.analysis, sys.body
    derivatives = body.derivatives
    assumptions = [
        "Linear (first-order) stability about the static equilibrium: small perturbations; "
        "an unstable root means growth at first order (the paper expects limit cycles).",
        f"In-plane cable model: {analysis.in_plane!r} "
        f"({theory_for(sys, 'longitudinal').summary}).",
        "Fluid: " + ("ICAO standard atmosphere at the local altitude" if env.fluid == "isa"
                     else f"constant density {env.density:g} kg/m^3") + "; wind: "
        + wind_description(env) + ".",
        "Altitude dependence in the linearisation: "
        + ("consistent (buoyancy, aerodynamic and cable loads perturbed with the altitude "
           "change of each moving element, docs/theory/atmosphere)."
           if analysis.stratification == "consistent" else
           "homogeneous stream (the paper's assumption 2: no altitude terms)."),
        f"Cable integration: Magnus order {analysis.order}, "
        + (f"{analysis.segments} sections (fixed)" if analysis.segments
           else f"sections chosen for a relative root accuracy of {analysis.tolerance:.0e}")
        + ".",
    ]
    if derivatives is not None:
        assumptions.append(
            "Stability derivatives: time scale t* = "
            f"{'b/(2U)' if derivatives.time_scale == 'half_length' else 'b/U'}, "
            f"speed derivatives read {derivatives.u_reading.replace('_', ' ')!r}.")
    if not body.has_aerodynamics:
        assumptions.append("No aerodynamic forces or moments on the body.")
    if body.gas is not None:
        assumptions.append(
            f"Lifting gas ({body.gas.gas}) and ballonet: the mass, mass centre and inertia "
            "follow the altitude in the statics (pressure ceiling "
            f"{body.gas.ceiling(body.volume):.6g} m); the dynamics hold the equilibrium's, the "
            "ballonet air included (docs/theory/gas).")
    if body.follows_operating_point or body.aerodynamics_function is not None:
        assumptions.append("Aerodynamic data of each operating point (a table or a function "
                           "of the wind at the body and the altitude).")
    items = "\n".join(f"<li>{_e(a)}</li>" for a in assumptions)
    return _section("Inputs and assumptions",
                    f"<p>Values as in the case, in its own units ({_e(sys.display_units)}).</p>",
                    _table(("field", "value"), rows, "inputs"),
                    f"<h3>Assumptions</h3>\n<ul>\n{items}\n</ul>", anchor="inputs")


def _equilibrium_section(eq):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    eq.plot(ax=fig.add_subplot())
    return _section("Static equilibrium", f"<pre>{_e(eq)}</pre>",
                    _figure(fig, "equilibrium", "cable profile coloured by tension"),
                    anchor="equilibrium")


def _fluid_section(eq):
    """Density and wind along the cable against the height above the anchor (a figure)."""
    from matplotlib.figure import Figure

    from .plot import plot_fluid_profile

    profile = eq.profile
    density, wind = profile.density_along(profile.s), profile.wind_along(profile.s)
    fig = plot_fluid_profile(eq, Figure(figsize=(8.0, 4.0), layout="constrained"))
    text = (f"<p>Along the cable from the anchor to the body: density {density[0]:.6g} to "
            f"{density[-1]:.6g} kg/m^3, wind {wind[0]:.4g} to {wind[-1]:.4g} m/s "
            f"({_e(wind_description(eq.system.environment))}).</p>")
    return _section("Density and wind along the cable", text,
                    _figure(fig, "fluid", "density and wind speed along the cable"),
                    anchor="fluid")


def _bode_section(sys):
    """Bode plots of the gust responses."""
    from matplotlib.figure import Figure

    from .exact import physical_scales
    from .frequency import frequency_response
    from .linear import linearize
    from .responseplot import plot_gust_bode

    lin = linearize(sys)
    parts = [_coupled_note(sys)]
    for plane, gust, output, what in BODE:
        scales = physical_scales(lin.plane(plane))
        omega = np.logspace(math.log10(0.05 * scales["pendulum"]),
                            math.log10(scales["frequency_top"]), 150)
        H = frequency_response(lin, omega, plane, inputs=[gust], outputs=[output])
        fig = plot_gust_bode(H, gust, output, what, Figure(figsize=(7.0, 5.2),
                                                           layout="constrained"))
        parts.append(_figure(fig, f"bode-{gust}-{output}",
                             f"Bode plot, {what} ({gust} to {output})"))
    return _section("Gust responses", "<p>Exact frequency responses (transcendental transfer "
                    "functions) from a unit gust [m/s] to the body's attitude [rad].</p>",
                    *parts, anchor="bode")


def _turbulence_section(sys, intensity="light"):
    """RMS motion and tension in MIL-F-8785C turbulence (the exact model's output PSDs)."""
    from .errors import TethercsError
    from .spectra import gust_spectrum
    from .turbulence import turbulence_response

    title = f"Turbulence ({intensity}, MIL-F-8785C Dryden)"
    try:
        result = turbulence_response(sys, gust_spectrum(sys, intensity))
    except TethercsError as exc:  # calm air, an unstable plane: no stationary statistics
        return _section(title, f"<p>No turbulence statistics: {_e(exc)}</p>",
                        anchor="turbulence")
    rows = [(s.plane, s.name, s.unit, f"{s.rms:.4g}", f"{s.error:.1e}",
             f"{s.upcrossing_rate:.4g}", f"{s.peak:.4g}") for s in result.statistics]
    parts = [_table(("plane", "output", "unit", "RMS", "error", "upcrossings [1/s]",
                     f"expected extreme in {result.exposure:g} s"), rows, css="turbulence")]
    if result.tension:
        parts.append(_table(("cable end", "mean [N]", "RMS [N]", "mean + extreme [N]"),
                            [(end, f"{v['mean']:.6g}", f"{v['rms']:.4g}", f"{v['extreme']:.6g}")
                             for end, v in result.tension.items()], css="turbulence-tension"))
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 3.2 * len(result.psd)), layout="constrained")
    result.plot(ax=fig.subplots(len(result.psd), 1, squeeze=False)[:, 0])
    parts.append(_figure(fig, "turbulence-psd", "Output PSDs in turbulence"))
    spectrum = result.spectrum
    text = (f"<p>Dryden spectra with the MIL-F-8785C {_e(intensity)} intensities and scales at "
            f"the body's height: sigma u/v/w = "
            + "/".join(f"{spectrum.sigma[c]:.3g}" for c in "uvw") + " m/s, L u/v/w = "
            + "/".join(f"{spectrum.scale[c]:.4g}" for c in "uvw") + " m; the gust is coherent "
            "over body and cable (the long-wavelength limit). RMS values integrate the exact "
            "output PSDs (see the turbulence page of the documentation).</p>")
    return _section(title, text, *parts, anchor="turbulence")


_MAP_KINDS = {"stability": "spectral abscissa with the neutral boundary",
              "frequency": "frequency of the dominant mode"}


def _maps_section(stability, note=""):
    """The maps of the sweep's planes (a free system's pendulum mode too), its points without
    a result; no figure when no point has one (a note says why)."""
    from matplotlib.figure import Figure

    from .mapplot import plot_equilibrium_maps, plot_maps

    failures = stability.failures()
    counts = {s: int(np.sum(stability.status == s)) for s in ("ok", "uncertified", "failed")}
    grid = " × ".join(f"{n} {GRID_LABELS.get(p, p)}"
                      for n, p in zip(stability.shape, stability.parameters))
    parts = [note, f"<p>{_e(grid)}: {counts['ok']} points ok, {counts['uncertified']} "
             f"uncertified, {counts['failed']} without a result. Data: "
             f"<code>{MAP_FILE}</code>.</p>"]
    kinds = {**_MAP_KINDS, **{m: f"damping ratio of the {m} mode"
                              for m in stability.mode_names}}
    if counts["failed"] == stability.status.size:
        parts.append(_note(failures[0][1], "No map: no point has a result; the first "
                           "point's reason: "))
        kinds = {}
    for kind, what in kinds.items():
        fig = plot_maps(stability, (kind,), Figure(figsize=(11.0, 4.4), layout="constrained"))
        parts.append(_figure(fig, f"{kind}-map", f"{kind} map: {what}"))
    if np.isfinite(stability.data.get("ballonet_fill", np.nan)).any():
        fig = plot_equilibrium_maps(stability, ("mass", "ballonet_fill"),
                                    Figure(figsize=(11.0, 4.4), layout="constrained"))
        parts.append(_figure(fig, "mass-map", "body mass and ballonet fill over the map"))
    if failures:
        parts.append("<h3>Points without a certified result</h3>")
        parts.append(_table(("point", "reason"), [(point_text(point, stability), reason)
                                                  for point, reason in failures], "failures"))
    return _section("Stability and frequency maps", *parts, anchor="maps")


def point_text(point, stability):
    """A grid point with its units: SI, and US units too for a US case.

    Parameters
    ----------
    point : dict
        Field path to value [SI], as in :meth:`SweepResult.failures`.
    stability : SweepResult

    Returns
    -------
    str
        E.g. ``environment.wind_speed = 6.096 m/s (20 ft/s), cable.length = ...``.
    """
    from .units import format_quantity

    units = dict(zip(stability.parameters, stability.units))
    systems = ("SI", "US") if stability.display_units == "US" else ("SI",)
    parts = []
    for path, value in point.items():
        shown = ([format_quantity(value, units[path], s) for s in systems] if units[path]
                 else [f"{value:.6g}"])
        parts.append(f"{path} = {shown[0]}" + (f" ({shown[1]})" if len(shown) > 1 else ""))
    return ", ".join(parts)
