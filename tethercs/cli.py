"""The ``tethercs`` command line.

::

    tethercs cases                              the packaged cases
    tethercs equilibrium CASE [--json] [--plot FILE.png]
    tethercs roots CASE [--plane longitudinal|lateral|both] [--region RE_MIN RE_MAX IM_MIN IM_MAX]
    tethercs report CASE [-o DIR]               the main job: everything about one case
    tethercs map CASE [--wind START:STOP:COUNT] [--length START:STOP:COUNT] [--workers N]
                 [-o MAP.png] [--data MAP.npz]  stability and frequency maps
    tethercs bode CASE --plane P --input U --output Y [--omega MIN:MAX:COUNT] [-o FILE.png]
    tethercs nyquist CASE --plane P --input U --output Y [--omega MIN:MAX:COUNT] [-o FILE.png]
    tethercs statespace CASE --plane P [--elements N] [--input U ...] [--output Y ...]
                 [--order K] [-o MODEL.mat|MODEL.npz]   lumped state-space model

``CASE`` is a packaged case name (``tethercs cases``) or the path of a TOML case file. The
analysis commands take ``--set PATH=VALUE`` (repeatable) to change one field of the case, e.g.
``--set environment.wind_speed="30 ft/s"``. Bad input (a case that does not load, a field out of
range, a case with no equilibrium) ends with a single line ``tethercs: error: ...`` on stderr and
exit status 2; success is 0.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .errors import TethercsError
from .model import PLANES, Curve

__all__ = ["main", "build_parser"]

EXIT_OK = 0
EXIT_ERROR = 2  # bad input and usage errors alike, as argparse does
EXIT_UNCERTIFIED = 3  # roots: a result whose certificate or tolerance failed (see its notes)


class CommandLineError(TethercsError):
    """Bad command-line input that the library itself never sees (a malformed option)."""


# -- entry point ------------------------------------------------------------------------------

def main(argv=None) -> int:
    """Run the ``tethercs`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        Exit status: 0 on success, 2 on bad input or a usage error.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors: argparse has printed
        return exc.code if isinstance(exc.code, int) else EXIT_ERROR
    try:
        return args.run(args)
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly
        _silence_stdout()
        return 1
    except (TethercsError, OSError) as exc:
        return _report_error(exc)


def _silence_stdout():
    """Point stdout at the null device so that the interpreter's final flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no real file descriptor (captured output)
        pass


def _report_error(exc):
    """One line on stderr naming what was wrong; never a traceback for bad input."""
    if isinstance(exc, OSError) and exc.filename is not None:
        message = f"{exc.filename}: {exc.strerror or exc}"
    else:
        message = str(exc) or type(exc).__name__
    print("tethercs: error: " + " ".join(message.split()), file=sys.stderr)
    return EXIT_ERROR


def build_parser():
    """The argument parser of the ``tethercs`` command.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(
        prog="tethercs",
        description="Linear stability of tethered bodies (DeLaurier 1972 theory).",
        epilog="CASE is a packaged case name (see 'tethercs cases') or a TOML file.")
    parser.add_argument("--version", action="version", version=f"tethercs {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    case_options = argparse.ArgumentParser(add_help=False)
    case_options.add_argument("case", metavar="CASE", help="packaged case name or TOML file")
    case_options.add_argument(
        "--set", action="append", default=[], metavar="PATH=VALUE", dest="overrides",
        help='change one field, e.g. environment.wind_speed="30 ft/s" (repeatable)')

    cases = commands.add_parser("cases", help="list the packaged cases")
    cases.set_defaults(run=cmd_cases)

    eq = commands.add_parser("equilibrium", parents=[case_options],
                             help="static equilibrium: tensions, cable shape, trim")
    eq.add_argument("--json", action="store_true", help="print the results as JSON (SI)")
    eq.add_argument("--plot", metavar="FILE.png", help="save a plot of the cable profile")
    eq.set_defaults(run=cmd_equilibrium)

    roots = commands.add_parser("roots", parents=[case_options],
                                help="characteristic roots (stability) of one or both planes")
    roots.add_argument("--plane", choices=PLANES + ("both",), default="both")
    roots.add_argument("--region", nargs=4, metavar=("RE_MIN", "RE_MAX", "IM_MIN", "IM_MAX"),
                       help="rectangle of the complex plane to search [rad/s]")
    roots.add_argument("--json", action="store_true", help="print the results as JSON")
    roots.set_defaults(run=cmd_roots)

    report = commands.add_parser("report", parents=[case_options],
                                 help="everything about one case (the main job)")
    report.add_argument("-o", "--output", metavar="DIR",
                        help="also write the HTML report (report.html), its data and figures "
                        "into DIR")
    report.add_argument("--wind", metavar="START:STOP:COUNT",
                        help="wind speeds of the report's maps (as for 'tethercs map')")
    report.add_argument("--length", metavar="START:STOP:COUNT",
                        help="cable lengths of the report's maps (as for 'tethercs map')")
    report.set_defaults(run=cmd_report)

    maps = commands.add_parser("map", parents=[case_options],
                               help="stability and frequency maps over wind speed and length")
    maps.add_argument("--wind", metavar="START:STOP:COUNT",
                      help="wind speeds, in the case's units (ft/s for a US case) or with a "
                      "unit, e.g. 0:60:31 or '0:18:31 m/s' (default: calm to 3 U, 13 values)")
    maps.add_argument("--length", metavar="START:STOP:COUNT",
                      help="cable lengths, e.g. 1000:8000:15 or '300:2400:15 m' (default: "
                      "L/4 to 2 L, 6 values)")
    maps.add_argument("--workers", type=int, default=1, metavar="N",
                      help="processes to run the map on (default 1: this process)")
    maps.add_argument("--cadence", type=int, default=None, metavar="K",
                      help="certified root search every K points along a line (default: "
                      "a quarter of the line, from 4 to 25 points)")
    maps.add_argument("-o", "--output", metavar="MAP.png", default="map.png",
                      help="figure of the stability and frequency maps (default map.png)")
    maps.add_argument("--data", metavar="MAP.npz", help="also save the map's data (.npz)")
    maps.set_defaults(run=cmd_map)

    signal = argparse.ArgumentParser(add_help=False, parents=[case_options])
    signal.add_argument("--plane", choices=PLANES, required=True)
    signal.add_argument("--input", required=True, metavar="U",
                        help="input signal, e.g. F_y, v_gust, x_anchor (docs: signals)")
    signal.add_argument("--output", required=True, metavar="Y",
                        help="output signal, e.g. y_A, theta, tension_A (docs: signals)")
    signal.add_argument("--omega", metavar="MIN:MAX:COUNT",
                        help="log-spaced frequencies in rad/s, e.g. 1e-3:1:500 (default: from "
                        "a thirtieth of the pendulum frequency past the first cable modes)")
    for name, run, what in (("bode", cmd_bode, "Bode plot"),
                            ("nyquist", cmd_nyquist, "Nyquist plot")):
        sub = commands.add_parser(name, parents=[signal],
                                  help=f"{what} of the exact frequency response U -> Y")
        sub.add_argument("-o", "--file", metavar="FILE.png", default=f"{name}.png",
                         help=f"figure to write (default {name}.png)")
        sub.set_defaults(run=run)

    space = commands.add_parser("statespace", parents=[case_options],
                                help="lumped-mass state-space model, saved for MATLAB or numpy")
    space.add_argument("--plane", choices=PLANES, required=True)
    space.add_argument("--elements", type=int, default=40, metavar="N",
                       help="cable elements (default 40)")
    space.add_argument("--input", action="append", metavar="U",
                       help="keep this input (repeatable; default all)")
    space.add_argument("--output", action="append", metavar="Y",
                       help="keep this output (repeatable; default all)")
    space.add_argument("--order", type=int, metavar="K",
                       help="balanced truncation to K states (prints its error bound)")
    space.add_argument("-o", "--file", metavar="MODEL.mat", default="model.mat",
                       help="file to write: .mat (MATLAB) or .npz (default model.mat)")
    space.set_defaults(run=cmd_statespace)

    design = commands.add_parser("design", parents=[case_options],
                                 help="optimise fins and attachment point for stability")
    design.add_argument("--spec", required=True, metavar="DESIGN.toml",
                        help="design variables, operating points and limits (TOML)")
    design.add_argument("--json", action="store_true", help="print the results as JSON (SI)")
    design.add_argument("--save", metavar="CASE.toml", help="write the designed case")
    design.set_defaults(run=cmd_design)

    sim = commands.add_parser("simulate", parents=[case_options],
                              help="nonlinear time simulation (lumped-mass cable, 6-DOF body)")
    sim.add_argument("--gust", nargs=3, type=float, default=(0.0, 0.0, 0.0),
                     metavar=("U", "V", "W"),
                     help="gust velocity in the flight frame [m/s] (x upwind, y starboard, z down)")
    sim.add_argument("--rise", type=float, default=10.0, help="gust rise time [s] (default 10)")
    sim.add_argument("--duration", type=float, default=100.0,
                     help="simulated time [s] (default 100)")
    sim.add_argument("--elements", type=int, default=10, help="cable links (default 10)")
    sim.add_argument("--turbulence", choices=("light", "moderate", "severe"),
                     help="add MIL-F-8785C Dryden turbulence (a seeded record)")
    sim.add_argument("--seed", type=int, default=0, help="turbulence record seed (default 0)")
    sim.add_argument("-o", "--file", required=True, metavar="FILE.png")
    sim.set_defaults(run=cmd_simulate)

    turb = commands.add_parser("turbulence", parents=[case_options],
                               help="RMS motion and tension, extremes in MIL-F-8785C turbulence")
    turb.add_argument("--intensity", required=True, choices=("light", "moderate", "severe"))
    turb.add_argument("--spectrum", default="dryden", choices=("dryden", "karman"))
    turb.add_argument("--spatial", default="coherent", choices=("coherent", "body"),
                      help="gust over body and cable (default) or the body only")
    turb.add_argument("--exposure", type=float, default=3600.0,
                      help="exposure time of the expected extremes [s] (default 3600)")
    turb.add_argument("--json", action="store_true", help="print JSON")
    turb.add_argument("-o", "--file", metavar="FILE.png", help="write the output PSDs plot")
    turb.set_defaults(run=cmd_turbulence)
    return parser


# -- subcommands ------------------------------------------------------------------------------

def cmd_cases(args):
    """``tethercs cases``: the packaged cases with their descriptions."""
    from .case import list_cases

    rows = list_cases()
    width = max((len(name) for name, _ in rows), default=0)
    for name, description in rows:
        print(f"{name:<{width}}  {description}".rstrip())
    return EXIT_OK


def cmd_equilibrium(args):
    """``tethercs equilibrium CASE``: the static equilibrium as a table or JSON."""
    system = load_system(args.case, args.overrides)
    eq = system.equilibrium()
    if args.json:
        print(to_json(eq.to_dict()))
    else:
        print(str(eq))
    if args.plot:
        save_plot(eq, args.plot)
        if not args.json:
            print(f"\nCable profile plot written to {args.plot}")
    return EXIT_OK


def cmd_roots(args):
    """``tethercs roots CASE``: the characteristic roots of the chosen planes."""
    region = parse_region(args.region)
    find_roots = roots_api()
    system = load_system(args.case, args.overrides)
    planes = PLANES if args.plane == "both" else (args.plane,)
    with feature("root finding"):
        results = {plane: find_roots(system, plane, region=region) for plane in planes}
    if args.json:
        print(to_json({plane: rs.to_dict() for plane, rs in results.items()}))
    else:
        print("\n\n".join(str(rs) for rs in results.values()))
    return EXIT_OK if all(_trustworthy(rs) for rs in results.values()) else EXIT_UNCERTIFIED


def _trustworthy(rs):
    """Certified complete, and the tolerance met (or the sections fixed by the user)."""
    return rs.certified and (rs.convergence.met or rs.convergence.fixed)


def cmd_report(args):
    """``tethercs report CASE``: case summary, equilibrium, roots and what to run next."""
    system = load_system(args.case, args.overrides)
    eq = system.equilibrium()
    text = "\n\n".join([case_summary(system), str(eq), roots_section(system),
                        next_steps(args.case)])
    print(text)
    if args.output:
        written = write_report_files(Path(args.output), text, eq)
        if roots_api(required=False) is not None:  # the HTML report needs root finding
            from .report import report

            wind, length = map_grid(system, args)
            written.append(report(system, Path(args.output), wind_speed=wind,
                                  cable_length=length))
        print("\nWritten: " + ", ".join(str(p) for p in written))
    return EXIT_OK


def cmd_map(args):
    """``tethercs map CASE``: stability and frequency maps over wind speed and cable length."""
    from .sweep import stability_map

    system = load_system(args.case, args.overrides)
    wind, length = map_grid(system, args)
    if args.workers < 1:
        raise CommandLineError(f"--workers {args.workers}: expected a positive integer")
    cadence = args.cadence
    if cadence is not None and cadence < 1:
        raise CommandLineError(f"--cadence {cadence}: expected a positive integer")
    executor = None
    if args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(args.workers)
    try:
        result = stability_map(system, wind_speed=wind, cable_length=length,
                               executor=executor, progress=sys.stderr.isatty(),
                               certify_every=cadence)
    finally:
        if executor is not None:
            executor.shutdown()
    save_map_figure(result, args.output)
    print(map_summary(result))
    print(f"\nMap figure written to {args.output}")
    if args.data:
        result.save(args.data)
        print(f"Map data written to {args.data}")
    return EXIT_OK


def map_grid(system, args):
    """The wind speeds and cable lengths of ``--wind`` and ``--length`` [SI], or the defaults.

    Numbers without a unit are in the case's own units (ft/s and ft for a US case).
    """
    from .report import default_map_grid

    us = system.display_units == "US"
    wind, length = default_map_grid(system)
    if getattr(args, "wind", None) is not None:
        wind = parse_range(args.wind, "--wind", "ft/s" if us else "m/s", "m/s")
    if getattr(args, "length", None) is not None:
        length = parse_range(args.length, "--length", "ft" if us else "m", "m")
    return wind, length


def parse_range(text, option, default_unit, si_unit):
    """``START:STOP:COUNT`` (optionally followed by a unit) as an array of SI values.

    Parameters
    ----------
    text : str
        E.g. ``"0:60:31"`` (in ``default_unit``) or ``"0:18:31 m/s"``.
    option : str
        The option's name, for the message.
    default_unit : str
        Unit of numbers without one (the case's own units).
    si_unit : str
        The SI unit of the quantity.

    Returns
    -------
    ndarray

    Raises
    ------
    CommandLineError
        For anything but three fields with a count of at least 1 and finite bounds.
    """
    from .units import parse_quantity

    allowed = (f"expected START:STOP:COUNT with COUNT >= 1, in {default_unit} or followed by "
               f"a unit, e.g. {option} 0:60:31 or {option} '0:18:31 {si_unit}'")
    body, _, unit = text.strip().partition(" ")
    parts = body.split(":")
    unit = unit.strip() or default_unit
    numbers = [_as_float(p) for p in parts[:2]] if len(parts) == 3 else [None]
    count = parts[2] if len(parts) == 3 else ""
    if (None in numbers or not all(math.isfinite(n) for n in numbers)
            or not count.isdigit() or int(count) < 1):
        raise CommandLineError(f"{option} {text!r}: {allowed}")
    try:
        lo, hi = (parse_quantity(f"{n!r} {unit}", si_unit, option) for n in numbers)
    except TethercsError as exc:
        raise CommandLineError(f"{option} {text!r}: {allowed} ({exc})") from None
    return np.linspace(lo, hi, int(count))


def save_map_figure(result, path):
    """The stability maps (top row) and frequency maps (bottom row) of both planes."""
    from matplotlib.figure import Figure

    planes = result.planes
    fig = Figure(figsize=(5.8 * len(planes), 9.0), layout="constrained")
    axes = np.atleast_2d(fig.subplots(2, len(planes)).reshape(2, len(planes)))
    for col, plane in enumerate(planes):
        result.plot("stability", plane, ax=axes[0, col])
        result.plot("frequency", plane, ax=axes[1, col])
    fig.savefig(path, dpi=110)


def map_summary(result):
    """A few lines: the grid, the points without a result, each plane's stability range."""
    counts = {s: int(np.sum(result.status == s)) for s in ("ok", "uncertified", "failed")}
    lines = [f"Stability map of {result.name or 'the case'}: "
             f"{result.shape[0]} wind speeds x {result.shape[1]} cable lengths; "
             f"{counts['ok']} points ok (how each was obtained: below), "
             f"{counts['uncertified']} uncertified, "
             f"{counts['failed']} without an equilibrium or root; in-plane cable model "
             f"{result.in_plane!r}"]
    for plane in result.planes:
        pm = result[plane]
        abscissa = pm.spectral_abscissa[pm.status != "failed"]
        if not abscissa.size:
            lines.append(f"{plane:<12}  no result")
            continue
        verdicts = {v: int(np.sum(pm.stability == v)) for v in ("stable", "neutral",
                                                                "unstable")}
        lines.append(f"{plane:<12}  spectral abscissa from {abscissa.min():.4g} to "
                     f"{abscissa.max():.4g} 1/s; {verdicts['stable']} stable, "
                     f"{verdicts['neutral']} neutral, {verdicts['unstable']} unstable points")
        lines.append(f"{'':<12}  points: {'; '.join(pm.provenance())}")
    failures = result.failures()
    if failures:
        point, reason = failures[0]
        where = ", ".join(f"{p} = {v:.6g}" for p, v in point.items())
        lines.append(f"first point without a result: {where}: {reason}")
    return "\n".join(lines)


def cmd_bode(args):
    """``tethercs bode CASE``: the exact frequency response U -> Y as a Bode plot."""
    import control

    H, line = exact_response(args)

    def draw(fig):
        axes = fig.subplots(2, 1, sharex=True).reshape(2, 1)
        control.bode_plot(H, ax=axes)
        axes[0, 0].set_title(line)

    save_control_figure(draw, args.file, (7.0, 6.0))
    print(response_summary(H, args))
    print(f"\nBode plot written to {args.file}")
    return EXIT_OK


def cmd_design(args):
    """``tethercs design CASE --spec FILE``: fins and attachment point by optimisation."""
    from .case import save_case
    from .design import load_spec, optimize

    system = load_system(args.case, args.overrides)
    result = optimize(system, **load_spec(args.spec, system))
    if args.save:
        save_case(result.system, args.save)
    if args.json:
        print(to_json(dict(variables=result.variables,
                           initial_abscissa=result.initial_abscissa,
                           final_abscissa=result.final_abscissa, certified=result.certified,
                           active_constraints=result.active_constraints,
                           dominant={f"{k} {plane}": rs.dominant
                                     for (k, plane), rs in result.roots_after.items()},
                           stats={k: v for k, v in result.stats.items() if k != "tracked"})))
    else:
        print(result)
    return EXIT_OK


def cmd_simulate(args):
    """``tethercs simulate CASE --gust U V W -o FILE.png``: nonlinear response to a gust."""
    from .nonlinear import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, NonlinearModel

    if args.duration <= 0 or args.rise < 0 or args.elements < 2:
        raise CommandLineError(f"--duration = {args.duration}, --rise = {args.rise}, "
                               f"--elements = {args.elements}: need a positive duration, a "
                               "rise time >= 0 and at least 2 elements")
    model = NonlinearModel(load_system(args.case, args.overrides), args.elements)
    gust = np.asarray(args.gust, dtype=float)

    t = np.linspace(0.0, args.duration, 400)
    # a smooth (1 - cos) rise to the gust, then constant
    ramp = 0.5 * (1.0 - np.cos(np.pi * np.minimum(t, args.rise) / max(args.rise, 1e-9)))
    table = np.zeros((len(NONLINEAR_INPUTS), t.size))
    table[:3] = gust[:, None] * ramp
    if args.turbulence:  # a seeded Dryden record (u, v, w) on top of the steady gust
        from .spectra import gust_spectrum

        table[:3] += gust_spectrum(model.system, args.turbulence).time_series(t, seed=args.seed)
    y = model.simulate(t, inputs=table, rtol=1e-5).outputs.T
    names = ("x_cm", "y_cm", "z_cm", "theta", "psi", "tension_A")

    def draw(fig):
        axes = fig.subplots(len(names), 1, sharex=True)
        for ax, name in zip(axes, names):
            ax.plot(t, y[:, NONLINEAR_OUTPUTS.index(name)])
            ax.set_ylabel(name)
            ax.grid(True)
        axes[-1].set_xlabel("t [s]")

    save_control_figure(draw, args.file, (7.0, 9.0))
    for name in names:
        print(f"{name:10s} final {y[-1, NONLINEAR_OUTPUTS.index(name)]: .4g}")
    print(f"\nTime response written to {args.file}")
    return EXIT_OK


def cmd_turbulence(args):
    """``tethercs turbulence CASE --intensity I``: statistics of the response to turbulence."""
    from .spectra import gust_spectrum
    from .turbulence import turbulence_response

    if not (np.isfinite(args.exposure) and args.exposure > 0):
        raise CommandLineError(f"--exposure = {args.exposure}: need a positive time [s]")
    system = load_system(args.case, args.overrides)
    spectrum = gust_spectrum(system, args.intensity, spectrum=args.spectrum)
    result = turbulence_response(system, spectrum, spatial=args.spatial,
                                 exposure=args.exposure)
    print(to_json(result.to_dict()) if args.json else str(result))
    if args.file:
        save_control_figure(lambda fig: result.plot(ax=fig.subplots(len(result.psd), 1)),
                            args.file, (7.0, 7.0))
        if not args.json:
            print(f"\nOutput PSDs written to {args.file}")
    return EXIT_OK


def cmd_nyquist(args):
    """``tethercs nyquist CASE``: the exact frequency response U -> Y as a Nyquist plot."""
    import control

    H, line = exact_response(args)

    def draw(fig):
        ax = fig.add_subplot()
        # The frequencies start above 0, so the contour is not closed: no encirclement count.
        control.nyquist_plot(control.nyquist_response(H, warn_encirclements=False), ax=ax)
        ax.set_title(line)

    save_control_figure(draw, args.file, (6.5, 6.0))
    response = H.frdata[0, 0]
    k = int(np.argmin(np.abs(1 + response)))
    print(response_summary(H, args))
    print(f"closest approach to -1: |1 + H| = {abs(1 + response[k]):.4g} at "
          f"{H.omega[k]:.4g} rad/s")
    print(f"\nNyquist plot written to {args.file}")
    return EXIT_OK


def cmd_statespace(args):
    """``tethercs statespace CASE``: the lumped model, optionally reduced, saved to a file."""
    with feature("lumped models"):
        from .lumped import balanced_truncation, lumped_ss, save_statespace
    system = load_system(args.case, args.overrides)
    G = lumped_ss(system, args.plane, elements=args.elements, inputs=args.input,
                  outputs=args.output)
    coupled = args.plane == "longitudinal" and system.analysis.in_plane == "coupled"
    print(f"Lumped model of {system.name or 'the case'}, {args.plane} plane"
          + (" (curvature-coupled: the linearised lumped-mass model, stiff links)" if coupled
             else "") + f": {args.elements} cable elements, {G.nstates} states")
    print(f"inputs:  {', '.join(G.input_labels)}")
    print(f"outputs: {', '.join(G.output_labels)}")
    if args.order is not None:
        reduced = balanced_truncation(G, args.order)
        G = reduced.system
        print(str(reduced))
    path = save_statespace(G, args.file, case=system.name or "", plane=args.plane,
                           elements=args.elements, units="SI")
    print(f"\nState-space model (A, B, C, D and the signal names) written to {path}")
    return EXIT_OK


def exact_response(args):
    """The exact FRD of ``--input`` to ``--output`` on ``--omega`` and a title for it."""
    with feature("frequency responses"):
        from .exact import physical_scales
        from .frequency import frequency_response
    system = load_system(args.case, args.overrides)
    from .linear import linearize

    model = linearize(system)
    if args.omega is None:
        scales = physical_scales(model.plane(args.plane))
        omega = np.logspace(math.log10(scales["pendulum"] / 30),
                            math.log10(3 * scales["frequency_top"]), 1000)
    else:
        omega = parse_omega(args.omega)
    H = frequency_response(model, omega, args.plane, inputs=[args.input],
                           outputs=[args.output])
    return H, f"{system.name or 'case'} {args.plane}: {args.output} / {args.input}"


def parse_omega(text):
    """``MIN:MAX:COUNT`` as log-spaced frequencies [rad/s].

    Raises
    ------
    CommandLineError
        Unless 0 < MIN < MAX are finite and COUNT >= 2.
    """
    parts = text.split(":")
    numbers = [_as_float(p) for p in parts[:2]] if len(parts) == 3 else [None]
    count = parts[2].strip() if len(parts) == 3 else ""
    if (None in numbers or not all(math.isfinite(n) and n > 0 for n in numbers)
            or numbers[0] >= numbers[1] or not count.isdigit() or int(count) < 2):
        raise CommandLineError(f"--omega {text!r}: expected MIN:MAX:COUNT with 0 < MIN < MAX "
                               "in rad/s and COUNT >= 2, e.g. --omega 1e-3:1:500")
    return np.logspace(math.log10(numbers[0]), math.log10(numbers[1]), int(count))


def response_summary(H, args):
    """The signals with their units, the frequency range, the low-frequency and peak gains."""
    from .linear import INPUT_SIGNALS, OUTPUT_SIGNALS

    units = {s.name: s.unit for s in INPUT_SIGNALS[args.plane] + OUTPUT_SIGNALS[args.plane]}
    unit = f"{units[args.output]} per {units[args.input]}"
    magnitude = np.abs(H.frdata[0, 0])
    k = int(np.argmax(magnitude))
    return "\n".join([
        f"Exact frequency response {args.output} / {args.input} ({args.plane}), "
        f"{H.omega.size} frequencies {H.omega[0]:.4g}..{H.omega[-1]:.4g} rad/s",
        f"gain at {H.omega[0]:.4g} rad/s: {magnitude[0]:.6g} {unit}",
        f"peak gain: {magnitude[k]:.6g} {unit} at {H.omega[k]:.6g} rad/s"])


def save_control_figure(draw, path, size):
    """Draw a python-control plot on a fresh figure (no display needed) and save it."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    draw(fig)
    fig.savefig(path, dpi=110)


# -- shared helpers ---------------------------------------------------------------------------

def load_system(case, overrides=()):
    """Load a case and apply ``--set PATH=VALUE`` overrides.

    Parameters
    ----------
    case : str
        Packaged case name or path of a TOML file.
    overrides : sequence of str
        ``PATH=VALUE`` items; a value with units is a string such as ``30 ft/s``.

    Returns
    -------
    TetheredSystem

    Raises
    ------
    CaseError
        For a case that does not load or an override that is not allowed.
    CommandLineError
        For an override that is not of the form ``PATH=VALUE``.
    """
    from .case import load_case

    system = load_case(case)
    for item in overrides:
        path, value = parse_override(item)
        system = system.replace(path, _typed_value(system, path, value))
    return system


def parse_override(item):
    """Split ``PATH=VALUE``, dropping quotes around the value.

    Parameters
    ----------
    item : str

    Returns
    -------
    (str, str)
    """
    path, sep, value = item.partition("=")
    path, value = path.strip(), value.strip()
    if not sep or not path or not value:
        raise CommandLineError(
            f"--set {item!r}: expected PATH=VALUE with a dotted field path, e.g. "
            "environment.wind_speed=\"30 ft/s\" or cable.length=1200")
    if len(value) >= 2 and value[0] == value[-1] and value[0] in "'\"":
        value = value[1:-1].strip()
    return path, value


def _typed_value(system, path, text):
    """The override text as the model expects it: a number, a string with units, a tuple.

    Unknown paths are passed on as text: ``TetheredSystem.replace`` names them in its error.
    """
    owner, field, current = _field_at(system, path)
    if field is None:
        return text
    kind = field.metadata.get("kind")
    if kind == "section" or dataclasses.is_dataclass(current):
        raise CommandLineError(f"--set {path}={text!r}: {path} is a table; set one of its "
                               "keys, e.g. body.mass or environment.wind_speed")
    if kind == "integer":
        try:
            return int(text)
        except ValueError:
            raise CommandLineError(f"--set {path}={text!r}: expected an integer") from None
    if kind == "quantity":
        number = _as_float(text)
        return text if number is None else number  # the model converts strings with units
    if owner is Curve and field.name in _CURVE_UNITS:
        return _curve_value(text, _CURVE_UNITS[field.name], path, many=field.name != "alpha_ref")
    return text


# Units of the curve keys, which carry no field metadata (angles in radians).
_CURVE_UNITS = {"alpha_ref": "rad", "alpha": "rad", "coefficients": "", "values": ""}


def _curve_value(text, unit, path, many):
    """An angle, or a comma-separated list of numbers or angles (``"0 deg, 5 deg"``)."""
    from .units import parse_quantity

    if not many:
        return parse_quantity(text, unit, path)
    parts = [part.strip() for part in text.strip("[]()").split(",") if part.strip()]
    return tuple(parse_quantity(_as_float(part) if _as_float(part) is not None else part,
                                unit, f"{path}[{k}]") for k, part in enumerate(parts))


def _field_at(obj, path):
    """(owner class, dataclass field, current value) at a dotted path, or Nones if absent."""
    owner = field = None
    for name in path.split("."):
        fields = {f.name: f for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(
            obj) else {}
        if name not in fields:
            return None, None, None
        owner, field, obj = type(obj), fields[name], getattr(obj, name)
    return owner, field, obj


def _as_float(text):
    try:
        return float(text)
    except ValueError:
        return None


def parse_region(values):
    """The ``--region`` rectangle as ``(re_min, re_max, im_min, im_max)`` in rad/s, or None.

    Parameters
    ----------
    values : sequence of 4 str or None

    Returns
    -------
    tuple of float or None
    """
    if values is None:
        return None
    numbers = [_as_float(v) for v in values]
    allowed = ("four finite numbers RE_MIN < RE_MAX, IM_MIN < IM_MAX in rad/s, "
               "e.g. --region -0.2 0.05 -0.1 1")
    if any(n is None or not math.isfinite(n) for n in numbers):
        raise CommandLineError(f"--region {' '.join(values)}: expected {allowed}")
    re_min, re_max, im_min, im_max = numbers
    if not (re_min < re_max and im_min < im_max):
        raise CommandLineError(f"--region {' '.join(values)}: expected {allowed}")
    return re_min, re_max, im_min, im_max


def roots_section(system):
    """A stability summary and the roots of both planes, or a note without root finding."""
    unavailable = "Stability: root finding is not available in this build of tethercs."
    find_roots = roots_api(required=False)
    if find_roots is None:
        return unavailable
    try:
        with feature("root finding"):
            results = {plane: find_roots(system, plane) for plane in PLANES}
    except CommandLineError:
        return unavailable
    summary = _titled("Stability", "\n".join(stability_line(plane, rs)
                                             for plane, rs in results.items()))
    return "\n\n".join([summary] + [_titled(f"{plane.capitalize()} roots", str(rs))
                                     for plane, rs in results.items()])


def stability_line(plane, rs):
    """One line: the plane's verdict and its dominant root with period and damping."""
    root = rs.dominant
    if root is None:
        return f"{plane:<12}  {rs.stability}: no root in the region searched"
    k = int(np.argmin(np.abs(rs.roots - root)))
    shape = (f"{root.real:.4g} ± {abs(root.imag):.4g}i rad/s, period {rs.period[k]:.4g} s, "
             f"damping ratio {rs.damping_ratio[k]:.3g}" if root.imag else
             f"{root.real:.4g} rad/s (not oscillating)")
    certified = "" if rs.certified else " (NOT certified: see the notes below)"
    return f"{plane:<12}  {rs.stability}, dominant root {shape}{certified}"


@contextlib.contextmanager
def feature(what):
    """Turn a missing tethercs module (a build still growing) into a one-line error."""
    try:
        yield
    except ModuleNotFoundError as exc:
        if not (exc.name or "").startswith("tethercs"):
            raise
        raise CommandLineError(f"{what} is not available in this build of tethercs "
                               f"(no module {exc.name})") from None


def roots_api(required=True):
    """The root finder ``tethercs.roots`` when this build has it.

    Parameters
    ----------
    required : bool
        Raise when it is missing (else return None).

    Returns
    -------
    callable or None
    """
    import tethercs

    find_roots = getattr(tethercs, "roots", None)
    if callable(find_roots):
        return find_roots
    if required:
        raise CommandLineError("root finding is not available in this build of tethercs")
    return None


def save_plot(eq, path):
    """Save ``eq.plot()`` to an image file (no display needed)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 5), layout="constrained")
    with feature("plotting"):
        eq.plot(ax=fig.add_subplot())
    fig.savefig(path, dpi=120)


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
    from .units import format_quantity

    cable, body, env = system.cable, system.body, system.environment
    rows = [("cable length", cable.length, "m"), ("cable diameter", cable.diameter, "m"),
            ("cable mass per length", cable.mass_per_length, "kg/m"),
            ("wind speed", env.wind_speed, "m/s"), ("body mass", body.mass, "kg")]
    if body.volume is not None:
        rows.append(("body volume", body.volume, "m^3"))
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
    lines += [_table(cells), f"fluid: {fluid}, anchor altitude {ground}"]
    return "\n".join(lines)


def _table(rows):
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(cell.ljust(w) if i == 0 else cell.rjust(w)
                               for i, (cell, w) in enumerate(zip(row, widths))).rstrip()
                     for row in rows)


def next_steps(case):
    """The commands to run next on this case."""
    steps = [(f"tethercs equilibrium {case} --json", "the equilibrium as JSON, with the profile"),
             (f"tethercs equilibrium {case} --plot eq.png", "a plot of the cable profile"),
             (f"tethercs roots {case} --plane lateral", "the roots of one plane"),
             (f"tethercs report {case} --set environment.wind_speed=\"30 ft/s\"",
              "the same in another wind"),
             (f"tethercs report {case} -o report", "write this report into a directory"),
             ("tethercs cases", "the packaged cases")]
    width = max(len(command) for command, _ in steps)
    return "\n".join(["Commands", "--------"]
                     + [f"{command:<{width}}  {what}" for command, what in steps])


def write_report_files(directory, text, eq):
    """Write the report text, the equilibrium data and the profile plot into ``directory``.

    Nothing is written outside ``directory``, which is created when missing.

    Returns
    -------
    list of pathlib.Path
    """
    directory.mkdir(parents=True, exist_ok=True)
    written = [directory / "report.txt", directory / "equilibrium.json"]
    written[0].write_text(text + "\n", encoding="utf-8")
    written[1].write_text(to_json(eq.to_dict()) + "\n", encoding="utf-8")
    try:
        save_plot(eq, directory / "equilibrium.png")
        written.append(directory / "equilibrium.png")
    except CommandLineError:
        pass  # no plotting in this build: the text and data are still written
    return written
