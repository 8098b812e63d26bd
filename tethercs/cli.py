"""The ``tethercs`` command line.

::

    tethercs cases                              the packaged cases
    tethercs equilibrium CASE [--json] [--plot FILE.png]
    tethercs roots CASE [--plane longitudinal|lateral|both] [--region RE_MIN RE_MAX IM_MIN IM_MAX]
    tethercs report CASE [-o DIR]               the main job: everything about one case
    tethercs map CASE [--wind START:STOP:COUNT] [--length START:STOP:COUNT] [--workers N]
                 [--mass START:STOP:COUNT] [-o MAP.png] [--data MAP.npz]
                                                stability and frequency maps (a free
                                                system's: over --length and --mass)
    tethercs bode CASE --plane P --input U --output Y [--omega MIN:MAX:COUNT] [-o FILE.png]
    tethercs nyquist CASE --plane P --input U --output Y [--omega MIN:MAX:COUNT] [-o FILE.png]
    tethercs statespace CASE --plane P [--elements N] [--input U ...] [--output Y ...]
                 [--order K] [-o MODEL.mat|MODEL.npz]   lumped state-space model

``CASE`` is a packaged case name (``tethercs cases``) or the path of a TOML case file. The
analysis commands take ``--set PATH=VALUE`` (repeatable) to change one field of the case, e.g.
``--set environment.wind_speed="30 ft/s"``. Bad input (a case that does not load, a field out of
range, a case with no equilibrium, an output file that cannot be written) ends with a single
line ``tethercs: error: ...`` on stderr and exit status 2, before any work when the input can
be checked first; an interrupt (Ctrl-C) prints one line and exits with 130, a command that
runs out of its ``--time-limit`` (default one hour) with 124; success is 0.

Units: a plain number is in SI units, as in case files (m, m/s, s, N, rad; rad/s for
frequencies and roots); a string with a unit (``"30 ft/s"``, ``'0:60:31 ft/s'``) is always
accepted. Every printed value carries its unit.

Files: every output is checked before the work starts, written under a temporary name and
renamed into place (an interrupt never leaves half a file), never through a symbolic link; an
existing file is replaced and the command says so.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import re
import sys
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import __version__
from .errors import TethercsError
from .files import FIGURE_FORMATS
from .model import PLANES, Curve
from .report import GRID_LABELS, REPORT_FILES, point_text
from .text_report import (REPORT_TEXT_FILES, case_summary, new_figure, next_steps,
                          roots_section, save_plot, to_json, write_report_files)
from .theories import theory_for
from .validation import field_path

__all__ = ["main", "build_parser"]

EXIT_OK = 0
EXIT_ERROR = 2  # bad input and usage errors alike, as argparse does
EXIT_UNCERTIFIED = 3  # roots: a result whose certificate or tolerance failed (see its notes)
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it
EXIT_TIME_LIMIT = 124  # as timeout(1) reports it
DEFAULT_TIME_LIMIT = 3600.0  # seconds of wall time of one command (--time-limit)
_MAX_MESSAGE = 1000  # characters of the one error line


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
        Exit status: 0 on success, 2 on bad input or a usage error, 124 when the
        ``--time-limit`` passed, 130 after an interrupt.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors: argparse has printed
        return exc.code if isinstance(exc.code, int) else EXIT_ERROR
    # numpy's and scipy's warnings are about intermediate numerics that the results already
    # judge (certificates, error estimates): not printed, so that an error stays one line
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            with _wall_time_limit(getattr(args, "time_limit", None)):
                return args.run(args)
        except _TimeLimit as exc:  # like an interrupt: no partial output is left
            print(f"tethercs: error: {exc}", file=sys.stderr)
            return EXIT_TIME_LIMIT
        except KeyboardInterrupt:  # the files' context managers have removed partial output
            print("tethercs: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except BrokenPipeError:  # the reader went away (``| head``): stop quietly
            _silence_stdout()
            return 1
        except (TethercsError, OSError) as exc:
            return _report_error(exc)


class _TimeLimit(BaseException):
    """The command's wall-time limit passed (a BaseException, as KeyboardInterrupt is, so that
    no library handler takes it for a numerical failure)."""


@contextlib.contextmanager
def _wall_time_limit(seconds):
    """Raise :class:`_TimeLimit` after ``seconds`` of wall time (SIGALRM: in the main thread
    of a POSIX system; elsewhere, or with 0, no limit)."""
    import signal
    import threading

    if (not seconds or not hasattr(signal, "setitimer")
            or threading.current_thread() is not threading.main_thread()):
        yield
        return

    def expire(number, frame):
        raise _TimeLimit(f"the command ran out of its time limit of {seconds:g} s; give "
                         "--time-limit SECONDS (0: none) or a smaller task")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def _time_limit(text):
    """argparse type of --time-limit: seconds >= 0 (0: no limit)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0.0 <= value <= 1e7):
        raise argparse.ArgumentTypeError(f"{text!r}: seconds from 0 (no limit) to 1e7")
    return value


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
    message = " ".join(message.split())
    if len(message) > _MAX_MESSAGE:  # a huge value echoed by an option's own check
        message = message[:_MAX_MESSAGE] + f"... ({len(message)} characters)"
    print("tethercs: error: " + message, file=sys.stderr)
    return EXIT_ERROR


UNITS_RULE = ("Units: a plain number is SI, as in case files (m, m/s, s, N, rad; rad/s for "
              "frequencies and roots); a value with a unit ('30 ft/s', '0:60:31 ft/s') is "
              "always accepted. Printed values carry their units. Output files are checked "
              "before the work, written atomically, never through a symbolic link; an "
              "existing file is replaced and the command says so.")


class _SuggestingParser(argparse.ArgumentParser):
    """An argument parser whose usage errors suggest the nearest command or option, and which
    reads negative numbers in exponent form (``--region -1e-3 0 0 1``) as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        import difflib

        choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if choice:
            options = re.findall(r"'([^']*)'", choice.group(2))
            word = choice.group(1)
        else:
            unknown = re.search(r"unrecognized arguments: (\S+)", message)
            options = _option_strings(self)
            word = unknown.group(1) if unknown else ""
        owners = _commands_with_option(self, word) if word in options else []
        close = difflib.get_close_matches(word[:100], options, n=1) if word else []
        if owners:  # a real option, of another command: suggesting it back would not help
            message += f" ({word} is an option of {', '.join(owners)})"
        elif close:
            message += f" (did you mean {close[0]!r}?)"
        super().error(message)


_NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")


def _option_strings(parser):
    """The options of a parser and of its subcommands."""
    options = []
    for action in parser._actions:
        options += action.option_strings
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                options += [o for o in _option_strings(sub) if o not in options]
    return options


def _commands_with_option(parser, option):
    """The subcommands of ``parser`` that take ``option``."""
    return [name for action in parser._actions
            if isinstance(action, argparse._SubParsersAction)
            for name, sub in action.choices.items() if option in _option_strings(sub)]


def build_parser():
    """The argument parser of the ``tethercs`` command.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = _SuggestingParser(
        prog="tethercs",
        description="Linear stability of tethered bodies (DeLaurier 1972 theory).",
        epilog="CASE is a packaged case name (see 'tethercs cases') or a TOML file. "
        + UNITS_RULE)
    parser.add_argument("--version", action="version", version=f"tethercs {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    case_options = argparse.ArgumentParser(add_help=False)
    case_options.add_argument("case", metavar="CASE", help="packaged case name or TOML file")
    case_options.add_argument(
        "--set", action="append", default=[], metavar="PATH=VALUE", dest="overrides",
        help='change one field, e.g. environment.wind_speed="30 ft/s" or cable.length=1200 '
        "(a plain number is SI; repeatable)")
    case_options.add_argument("-q", "--quiet", action="store_true",
                              help="no progress bars (they are shown on a terminal only)")
    case_options.add_argument(
        "--time-limit", type=_time_limit, default=DEFAULT_TIME_LIMIT, metavar="SECONDS",
        help=f"stop after this wall time with exit status {EXIT_TIME_LIMIT} (default "
        f"{DEFAULT_TIME_LIMIT:g}; 0: no limit)")

    def command(name, run, help, parents=(case_options,)):
        sub = commands.add_parser(name, parents=list(parents), help=help, epilog=UNITS_RULE)
        sub.set_defaults(run=run)
        return sub

    command("cases", cmd_cases, "list the packaged cases", parents=())

    eq = command("equilibrium", cmd_equilibrium,
                 "static equilibrium: tensions, cable shape, trim")
    eq.add_argument("--json", action="store_true", help="print the results as JSON (SI)")
    eq.add_argument("--plot", metavar="FILE.png",
                    help=f"save a plot of the cable profile ({_listed(FIGURE_FORMATS)})")

    roots = command("roots", cmd_roots, "characteristic roots (stability) of one or both planes")
    roots.add_argument("--plane", choices=PLANES + ("both",), default="both")
    roots.add_argument("--region", nargs=4, metavar=("RE_MIN", "RE_MAX", "IM_MIN", "IM_MAX"),
                       help="rectangle of the complex plane to search [rad/s]")
    roots.add_argument("--json", action="store_true", help="print the results as JSON")

    loop = command("feedback", cmd_feedback, "close a controller around one plane: certified "
                   "closed-loop roots and the exact loop's margins")
    loop.add_argument("--controller", required=True, metavar="CONTROLLER.toml",
                      help="the controller: a [controller] table (docs: feedback)")
    loop.add_argument("--region", nargs=4, metavar=("RE_MIN", "RE_MAX", "IM_MIN", "IM_MAX"),
                      help="rectangle of the complex plane to search [rad/s]")
    loop.add_argument("--omega-limits", nargs=2, type=float, metavar=("MIN", "MAX"),
                      help="frequencies searched for the margins [rad/s] (default: from the "
                      "slowest physical or controller rate to the fastest)")
    loop.add_argument("--json", action="store_true", help="print the results as JSON")

    report = command("report", cmd_report, "everything about one case (the main job)")
    report.add_argument("-o", "--output", metavar="DIR",
                        help="also write " + ", ".join(REPORT_DIRECTORY_FILES) + " into DIR "
                        "(created if missing; nothing else is touched)")
    report.add_argument("--wind", metavar="START:STOP:COUNT",
                        help="wind speeds of the report's maps (as for 'tethercs map')")
    report.add_argument("--length", metavar="START:STOP:COUNT",
                        help="cable lengths of the report's maps (as for 'tethercs map')")
    report.add_argument("--mass", metavar="START:STOP:COUNT",
                        help="a free system's lower-body masses of the report's maps (as for "
                        "'tethercs map')")

    maps = command("map", cmd_map, "stability and frequency maps over wind speed and length "
                   "(a free system's over its line's length and its lower body's mass)")
    maps.add_argument("--wind", metavar="START:STOP:COUNT",
                      help="wind speeds in m/s, or with a unit, e.g. 0:18:31 or "
                      "'0:60:31 ft/s' (default: calm to 3 U, 13 values)")
    maps.add_argument("--length", metavar="START:STOP:COUNT",
                      help="cable lengths in m, or with a unit, e.g. 300:2400:15 or "
                      "'1000:8000:15 ft' (default: L/4 to 2 L, 6 values)")
    maps.add_argument("--mass", metavar="START:STOP:COUNT",
                      help="a free system's lower-body masses in kg, or with a unit, e.g. "
                      "1000:3000:5 or '2000:6000:5 lb' (default: M/2 to 2 M, 4 values)")
    maps.add_argument("--workers", type=int, default=1, metavar="N",
                      help="processes to run the map on (default 1: this process)")
    maps.add_argument("--cadence", type=int, default=None, metavar="K",
                      help="certified root search every K points along a line (default: "
                      "a quarter of the line, from 4 to 25 points)")
    maps.add_argument("-o", "--output", metavar="MAP.png", default="map.png",
                      help="the figure of the stability and frequency maps, or their data "
                      f"({_listed(FIGURE_FORMATS + MAP_DATA_FORMATS)}; default map.png)")
    maps.add_argument("--data", metavar="MAP.npz",
                      help=f"also save the map's data ({_listed(MAP_DATA_FORMATS)})")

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
        sub = command(name, run, f"{what} of the exact frequency response U -> Y",
                      parents=(signal,))
        sub.add_argument("-o", "--file", metavar="FILE.png", default=f"{name}.png",
                         help=f"the {what}, or the response as a table "
                         f"({_listed(FIGURE_FORMATS + ('.csv',))}; default {name}.png)")

    space = command("statespace", cmd_statespace,
                    "lumped-mass state-space model, saved for MATLAB, numpy or as JSON")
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
                       help="file to write: .mat (MATLAB), .npz (numpy) or .json (matrices, "
                       "signal names and units) (default model.mat)")

    design = command("design", cmd_design, "optimise fins, attachment point and a controller's "
                     "gains for stability")
    design.add_argument("--spec", required=True, metavar="DESIGN.toml",
                        help="design variables, operating points and limits (TOML)")
    design.add_argument("--json", action="store_true",
                        help="print the results as JSON (SI, with a map of the units)")
    design.add_argument("--save", metavar="CASE.toml", help="write the designed case (.toml)")

    sim = command("simulate", cmd_simulate,
                  "nonlinear time simulation (lumped-mass cable, 6-DOF body)")
    sim.add_argument("--gust", nargs=3, default=("0", "0", "0"), metavar=("U", "V", "W"),
                     help="gust velocity in the flight frame (x upwind, y starboard, z down) "
                     "in m/s, or with a unit, e.g. --gust 0 '3 ft/s' 0")
    sim.add_argument("--rise", default="10",
                     help="gust rise time in s, or with a unit (default 10)")
    sim.add_argument("--duration", default="100",
                     help="simulated time in s, or with a unit, e.g. '5 min' (default 100)")
    sim.add_argument("--elements", type=int, default=10, help="cable links (default 10)")
    sim.add_argument("--rtol", type=float, default=None,
                     help="integrator relative tolerance (default: chosen by the links' "
                     "stiffness, 1e-5 or less)")
    sim.add_argument("-o", "--file", required=True, metavar="FILE.png",
                     help="the time histories as a figure or a table "
                     f"({_listed(FIGURE_FORMATS + SIMULATION_DATA_FORMATS)})")
    sim.add_argument("--turbulence", choices=("light", "moderate", "severe"),
                     help="add MIL-F-8785C Dryden turbulence (a seeded record)")
    sim.add_argument("--seed", type=int, default=0, help="turbulence record seed (default 0)")

    turb = command("turbulence", cmd_turbulence,
                   "RMS motion and tension, extremes in MIL-F-8785C turbulence")
    turb.add_argument("--intensity", required=True, choices=("light", "moderate", "severe"))
    turb.add_argument("--spectrum", default="dryden", choices=("dryden", "karman"))
    turb.add_argument("--spatial", default="coherent", choices=("coherent", "body"),
                      help="gust over body and cable (default) or the body only")
    turb.add_argument("--exposure", default="3600",
                      help="exposure time of the expected extremes in s, or with a unit, "
                      "e.g. '1 h' (default 3600)")
    turb.add_argument("--json", action="store_true", help="print JSON")
    turb.add_argument("-o", "--file", metavar="FILE.png",
                      help=f"write the output PSDs plot ({_listed(FIGURE_FORMATS)})")
    return parser


def _listed(formats):
    return ", ".join(formats)


# -- output files ----------------------------------------------------------------------------

# The formats are checked before any work.
MAP_DATA_FORMATS = (".csv", ".npz", ".nc")
SIMULATION_DATA_FORMATS = (".csv", ".npz")
CASE_FORMATS = (".toml",)
# what ``report -o DIR`` writes: the text report and its data, then the HTML report's files
REPORT_DIRECTORY_FILES = REPORT_TEXT_FILES + REPORT_FILES


class PlannedOutput(NamedTuple):
    """An output file checked before the work: where, and whether it replaces a file."""

    path: Path
    replaces: bool

    @property
    def suffix(self):
        return self.path.suffix.lower()

    def written(self, what):
        """"<what> written to <path>", saying when an existing file was replaced."""
        note = " (replaced the existing file)" if self.replaces else ""
        return f"{what} written to {self.path}{note}"


def planned_output(path, option, formats):
    """Check an output path before any work: a one-line error now rather than after the run.

    Parameters
    ----------
    path : str
    option : str
        The option that gave it, for the message.
    formats : sequence of str
        Allowed extensions.

    Returns
    -------
    PlannedOutput
    """
    from .files import check_output

    replaces = check_output(path, formats, option=option)
    if Path(path).suffix.lower() == ".nc":
        import importlib.util

        if importlib.util.find_spec("xarray") is None:
            raise CommandLineError(f"{option} {path!r}: .nc needs xarray (pip install "
                                   "'tethercs[xarray]'); .npz and .csv need nothing")
    return PlannedOutput(Path(path), replaces)


def save_figure(fig, output, dpi=110):
    """Save a figure to a planned output, atomically, in the format its extension names."""
    from .files import save_figure as save

    save(fig, output.path, dpi=dpi)


def write_table(output, names, units, columns):
    """Write named columns as CSV (a header row ``name [unit]``) or as ``.npz`` arrays.

    The ``.npz`` file holds each column under its name, and ``names`` and ``units``.
    """
    from .files import atomic_open

    columns = [np.asarray(c) for c in columns]
    if output.suffix == ".npz":
        with atomic_open(output.path) as handle:
            np.savez(handle, names=np.array(names, dtype=str), units=np.array(units, dtype=str),
                     **dict(zip(names, columns)))
        return
    import csv

    with atomic_open(output.path, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow([f"{n} [{u}]" if u else n for n, u in zip(names, units)])
        writer.writerows(zip(*(c.tolist() for c in columns)))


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
    plot = None if args.plot is None else planned_output(args.plot, "--plot", FIGURE_FORMATS)
    system = load_system(args.case, args.overrides)
    eq = system.equilibrium()
    if args.json:
        print(to_json(eq.to_dict()))
    else:
        print(str(eq))
    if plot is not None:
        save_plot(eq, plot.path)
        note(plot.written("Cable profile plot"), args.json)
    return EXIT_OK


def note(text, json_output):
    """A closing note: after a blank line on stdout, or on stderr beside JSON on stdout."""
    print(text if json_output else "\n" + text, file=sys.stderr if json_output else sys.stdout)


def cmd_roots(args):
    """``tethercs roots CASE``: the characteristic roots of the chosen planes."""
    from .roots import roots as find_roots

    region = parse_region(args.region)
    system = load_system(args.case, args.overrides)
    planes = PLANES if args.plane == "both" else (args.plane,)
    results = {plane: find_roots(system, plane, region=region) for plane in planes}
    extra = _axial_motion(system, args.plane)
    if args.json:
        print(to_json({plane: rs.to_dict() for plane, rs in results.items()}
                      | {k: v.to_dict() for k, v in extra.items()}))
    else:
        print("\n\n".join(str(rs) for rs in [*results.values(), *extra.values()]))
    return EXIT_OK if all(_trustworthy(rs) for rs in results.values()) else EXIT_UNCERTIFIED


def _axial_motion(system, plane):
    """A free system's axial motion beside both horizontal planes' roots ({} otherwise; on
    a glide path the motion along it is in the longitudinal plane)."""
    from .free_glide import glide_field

    if plane != "both" or not getattr(system, "is_free", False) or glide_field(system):
        return {}
    from .free_axial import free_axial_motion

    return {"axial": free_axial_motion(system)}


def cmd_feedback(args):
    """``tethercs feedback CASE --controller FILE``: the closed loop's certified roots and
    margins on the exact plant."""
    from .controllers import feedback_summary, load_controller
    from .feedback import feedback
    from .margins import disk_margins, loop_margins

    region = parse_region(args.region)
    controller, options = load_controller(args.controller)
    system = load_system(args.case, args.overrides)
    loop = feedback(system, controller, **options)
    rs = loop.roots(region)
    limits = args.omega_limits
    classic = loop_margins(loop, omega_limits=limits) if len(loop.inputs) == 1 else None
    text, data = feedback_summary(loop, rs, (classic, disk_margins(loop, omega_limits=limits)))
    print(to_json(data) if args.json else text)
    return EXIT_OK if _trustworthy(rs) else EXIT_UNCERTIFIED


def _trustworthy(rs):
    """Certified complete, and the tolerance met (or the sections fixed by the user)."""
    return rs.certified and (rs.convergence.met or rs.convergence.fixed)


def cmd_report(args):
    """``tethercs report CASE``: case summary, equilibrium, roots and what to run next."""
    from .files import check_directory, staged_directory

    names = REPORT_DIRECTORY_FILES
    replaced = [] if args.output is None else check_directory(args.output, names,
                                                              option="-o")
    system = load_system(args.case, args.overrides)
    grid = map_parameters(system, args)
    progress = show_progress(args)
    with progress_bar(progress, total=3, desc="report") as bar:
        eq = system.equilibrium()
        bar.update()
        roots = roots_section(system, bar)
    free = getattr(system, "is_free", False)
    text = "\n\n".join([case_summary(system), str(eq), roots, next_steps(args.case, free)])
    print(text, flush=True)
    if args.output is None:
        return EXIT_OK
    with staged_directory(args.output, names) as staging:
        written = write_report_files(staging, text, eq)
        from .report import build_report

        written += build_report(system, staging, parameters=grid, progress=progress)
    directory = Path(args.output)
    print("\nWritten: " + ", ".join(str(directory / p.name) for p in written)
          + (f" (replaced the existing {', '.join(replaced)})" if replaced else ""))
    return EXIT_OK


def cmd_map(args):
    """``tethercs map CASE``: stability and frequency maps over wind speed and cable length
    (a free system's over its line's length and its lower body's mass)."""
    from .sweep import sweep

    figure = planned_output(args.output, "-o", FIGURE_FORMATS + MAP_DATA_FORMATS)
    data = None if args.data is None else planned_output(args.data, "--data",
                                                         MAP_DATA_FORMATS)
    if args.workers < 1:
        raise CommandLineError(f"--workers {args.workers}: expected a positive integer")
    cadence = args.cadence
    if cadence is not None and cadence < 1:
        raise CommandLineError(f"--cadence {cadence}: expected a positive integer")
    system = load_system(args.case, args.overrides)
    parameters = map_parameters(system, args)
    with map_executor(args.workers) as executor:
        result = sweep(system, parameters, executor=executor, progress=show_progress(args),
                       certify_every=cadence)
    if figure.suffix in MAP_DATA_FORMATS:
        result.save(figure.path)
    else:
        save_map_figure(result, figure)
    print(map_summary(result))
    print("\n" + figure.written("Map data" if figure.suffix in MAP_DATA_FORMATS
                                else "Map figure"))
    if data is not None:
        result.save(data.path)
        print(data.written("Map data"))
    return EXIT_OK


@contextlib.contextmanager
def map_executor(workers):
    """None for one worker, else a process pool whose workers leave Ctrl-C to this process."""
    if workers == 1:
        yield None
        return
    import signal
    from concurrent.futures import ProcessPoolExecutor

    executor = ProcessPoolExecutor(workers, initializer=signal.signal,
                                   initargs=(signal.SIGINT, signal.SIG_IGN))
    try:
        yield executor
    except BaseException:  # an interrupt or an error: stop the workers' chunks now
        stop = getattr(executor, "terminate_workers", None)  # Python 3.14
        if stop is not None:
            stop()
        else:
            for process in list((getattr(executor, "_processes", None) or {}).values()):
                process.terminate()
        executor.shutdown(wait=False, cancel_futures=True)
        raise
    executor.shutdown()


def map_parameters(system, args):
    """The map's grid: wind speed and cable length, or a free system's line length and
    lower-body mass (``--mass``; a free system has no wind: its force balance finds the
    stream)."""
    if getattr(system, "is_free", False):
        if getattr(args, "wind", None) is not None:
            raise CommandLineError("--wind: a free system (lower_end.kind = 'free') has no "
                                   "wind, its force balance finds the stream; map its "
                                   "--length and --mass")
        from .free_report import default_free_grid

        grid = default_free_grid(system)
        if args.length is not None:
            grid["cable.length"] = parse_range(args.length, "--length", "m", "m")
        if args.mass is not None:
            grid["lower_end.body.mass"] = parse_range(args.mass, "--mass", "kg", "kg")
        return grid
    if getattr(args, "mass", None) is not None:
        raise CommandLineError("--mass: a free system's lower-body mass (lower_end.kind = "
                               "'free'); an anchored system's map is over --wind and --length")
    wind, length = map_grid(system, args)
    return {"environment.wind_speed": wind, "cable.length": length}


def map_grid(system, args):
    """The wind speeds and cable lengths of ``--wind`` and ``--length`` [SI], or the defaults.

    Plain numbers are SI (m/s, m), as everywhere; a unit may follow (``'0:60:31 ft/s'``).
    """
    from .report import default_map_grid

    wind, length = default_map_grid(system)
    if getattr(args, "wind", None) is not None:
        wind = parse_range(args.wind, "--wind", "m/s", "m/s")
    if getattr(args, "length", None) is not None:
        length = parse_range(args.length, "--length", "m", "m")
    return wind, length


def parse_range(text, option, default_unit, si_unit):
    """``START:STOP:COUNT`` (optionally followed by a unit) as an array of SI values.

    Parameters
    ----------
    text : str
        E.g. ``"0:18:31"`` (in ``default_unit``) or ``"0:60:31 ft/s"``.
    option : str
        The option's name, for the message.
    default_unit : str
        Unit of numbers without one.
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
               f"a unit, e.g. {option} 0:60:31 or {option} '0:60:31 {_EXAMPLE_UNIT[si_unit]}'")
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


_EXAMPLE_UNIT = {"m/s": "ft/s", "m": "ft", "s": "min", "kg": "lb"}


def save_map_figure(result, output):
    """The stability maps (top row) and frequency maps (bottom row) of both planes."""
    from .mapplot import plot_maps

    kinds = ("stability", "frequency") + result.mode_names  # a free system's pendulum mode
    save_figure(plot_maps(result, kinds, fig=new_figure((5.8 * len(result.planes),
                                                         4.5 * len(kinds)))), output)


def map_summary(result):
    """A few lines: the grid, the points without a result, each plane's stability range."""
    counts = {s: int(np.sum(result.status == s)) for s in ("ok", "uncertified", "failed")}
    grid = " x ".join(f"{n} {GRID_LABELS.get(p, p)}" for n, p in zip(result.shape,
                                                                        result.parameters))
    lines = [f"Stability map of {result.name or 'the case'}: {grid}; "
             f"{counts['ok']} points ok (how each was obtained: below), "
             f"{counts['uncertified']} uncertified, "
             f"{counts['failed']} without an equilibrium or root; " + (
                 "a free system: its line straight along the stream" if result.is_free
                 else f"in-plane cable model {result.in_plane!r}")]
    lines += [f"{GRID_LABELS.get(p, p)}: {grid_range(c, u, result.display_units)}"
              for p, u, c in zip(result.parameters, result.units, result.coords)]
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
        for mode in pm.modes:
            zeta = pm.mode_damping_ratio(mode)
            zeta = zeta[np.isfinite(zeta)]
            if zeta.size:
                lines.append(f"{'':<12}  {mode} mode: damping ratio from {zeta.min():.4g} to "
                             f"{zeta.max():.4g}")
    failures = result.failures()
    if failures:
        point, reason = failures[0]
        lines.append(f"first point without a result: "
                     f"{point_text(point, result)}: {reason}")
    return "\n".join(lines)


def grid_range(values, unit, display_units):
    """``first..last unit`` in SI, and in US units too for a US case."""
    from .units import format_quantity

    ends = [format_quantity(float(v), unit, "SI") for v in (values[0], values[-1])]
    text = f"{ends[0]} .. {ends[1]}"
    if display_units == "US" and unit:
        us = [format_quantity(float(v), unit, "US") for v in (values[0], values[-1])]
        text += f" ({us[0]} .. {us[1]})"
    return f"{text}, {len(values)} value{'s' if len(values) != 1 else ''}"


def cmd_bode(args):
    """``tethercs bode CASE``: the exact frequency response U -> Y as a Bode plot."""
    from .responseplot import plot_bode

    output = planned_output(args.file, "-o", FIGURE_FORMATS + (".csv",))
    H, line = exact_response(args)
    unit = response_unit(args)
    if output.suffix == ".csv":
        write_response_table(H, output, unit)
    else:
        save_figure(plot_bode(H, line, unit, fig=new_figure((7.0, 6.0))), output)
    print(response_summary(H, args))
    print("\n" + output.written("Bode data" if output.suffix == ".csv" else "Bode plot"))
    return EXIT_OK


def write_response_table(H, output, unit):
    """The frequency response as a table: frequency, magnitude, dB, phase, real and imaginary
    parts."""
    response = np.asarray(H.frdata)[0, 0]
    write_table(output, ["omega", "magnitude", "magnitude_db", "phase", "real", "imag"],
                ["rad/s", unit, "dB", "deg", unit, unit],
                [H.omega, np.abs(response), 20 * np.log10(np.abs(response)),
                 np.degrees(np.unwrap(np.angle(response))), response.real, response.imag])


def cmd_design(args):
    """``tethercs design CASE --spec FILE``: fins, attachment point and a controller's gains
    by optimisation."""
    from .design import load_spec, optimize

    save = None if args.save is None else planned_output(args.save, "--save", CASE_FORMATS)
    system = load_system(args.case, args.overrides)
    result = optimize(system, **load_spec(args.spec, system), progress=show_progress(args))
    if save is not None:
        result.save(save.path)  # the case, headed by the record of the fins folded into it
    if args.json:
        print(to_json(dict(variables=result.variables,
                           initial_abscissa=result.initial_abscissa,
                           final_abscissa=result.final_abscissa, certified=result.certified,
                           active_constraints=result.active_constraints,
                           dominant={f"{k} {plane}": rs.dominant
                                     for (k, plane), rs in result.roots_after.items()},
                           stats={k: v for k, v in result.stats.items() if k != "tracked"},
                           **_codesign_json(result), units=design_units(result))))
    else:
        print(result)
    if save is not None:
        note(save.written("Designed case"), args.json)
    return EXIT_OK


def _codesign_json(result):
    """The co-design's part of ``design --json``: feasibility and the exact loops' margins."""
    if result.controller is None:
        return {}
    return dict(feasible=result.feasible, margins={
        str(k): {n: getattr(m, n) for n in ("gm", "pm", "sm", "wpc", "wgc", "wms")}
        if hasattr(m, "sm") else {n: getattr(m, n) for n in ("DM", "DGM", "DPM", "omega")}
        for k, m in result.margins.items()})


def design_units(result):
    """The units map of ``design --json`` (dotted keys, as in ``equilibrium --json``)."""
    units = {f"variables.{name}": result.unit(name) for name in result.variables}
    units.update(initial_abscissa="1/s", final_abscissa="1/s", dominant="rad/s",
                 **{"stats.time": "s"})
    if result.controller is not None:
        units.update({"margins.pm": "deg", "margins.wpc": "rad/s", "margins.wgc": "rad/s",
                      "margins.wms": "rad/s", "margins.DGM": "dB", "margins.DPM": "deg",
                      "margins.omega": "rad/s"})
    return units


SIMULATED = ("x_cm", "y_cm", "z_cm", "theta", "psi", "tension_A")


def output_unit(name):
    """The SI unit of a nonlinear model's output."""
    from .signals import _OUTPUT_UNITS

    return _OUTPUT_UNITS.get(name, "")


def cmd_simulate(args):
    """``tethercs simulate CASE --gust U V W -o FILE``: nonlinear response to a gust."""
    from .nonlinear import NonlinearModel
    from .responseplot import plot_simulation
    from .signals import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS

    output = planned_output(args.file, "-o", FIGURE_FORMATS + SIMULATION_DATA_FORMATS)
    gust = np.array([option_quantity(v, "--gust", "m/s") for v in args.gust])
    rise = option_quantity(args.rise, "--rise", "s")
    duration = option_quantity(args.duration, "--duration", "s")
    if duration <= 0 or rise < 0 or args.elements < 2:
        raise CommandLineError(f"--duration = {args.duration}, --rise = {args.rise}, "
                               f"--elements = {args.elements}: need a positive duration, a "
                               "rise time >= 0 and at least 2 elements")
    if args.rtol is not None and not 1e-12 <= args.rtol <= 0.1:
        raise CommandLineError(f"--rtol = {args.rtol}: a relative tolerance from 1e-12 to 0.1")
    model = NonlinearModel(load_system(args.case, args.overrides), args.elements)

    t = np.linspace(0.0, duration, 400)
    # a smooth (1 - cos) rise to the gust, then constant
    ramp = 0.5 * (1.0 - np.cos(np.pi * np.minimum(t, rise) / max(rise, 1e-9)))
    table = np.zeros((len(NONLINEAR_INPUTS), t.size))
    table[:3] = gust[:, None] * ramp
    if args.turbulence:  # a seeded Dryden record (u, v, w) on top of the steady gust
        from .spectra import gust_spectrum

        table[:3] += gust_spectrum(model.system, args.turbulence).time_series(t, seed=args.seed)
    y = simulate_with_progress(model, t, table, show_progress(args), args.rtol)
    units = [output_unit(name) for name in NONLINEAR_OUTPUTS]
    if output.suffix in SIMULATION_DATA_FORMATS:
        write_table(output, ["t", *NONLINEAR_OUTPUTS], ["s", *units], [t, *y.T])
    else:
        save_figure(plot_simulation(t, y, SIMULATED, f"{model.system.name or 'case'}: "
                                    "nonlinear gust response", fig=new_figure((7.0, 9.0))),
                    output)
    for name in SIMULATED:
        k = NONLINEAR_OUTPUTS.index(name)
        print(f"{name:10s} final {y[-1, k]: .4g} {units[k]}")
    print("\n" + output.written("Time response"))
    return EXIT_OK


def simulate_with_progress(model, t, table, progress, rtol=None, chunks=20):
    """The outputs over ``t`` (rows), run in equal chunks so that a bar can follow the time.

    Each chunk starts from the state where the previous one ended; the integrator is built
    once for the chunks' common time grid. The run is chunked with or without the bar, so
    the result does not depend on whether stderr is a terminal.
    """
    edges = np.unique(np.linspace(0, t.size - 1, chunks + 1).round().astype(int))
    outputs, state = [], None
    with progress_bar(progress, total=float(t[-1]), desc="simulate",
                      bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s "
                      "simulated [{elapsed}<{remaining}]") as bar:
        for start, stop in zip(edges[:-1], edges[1:]):
            run = model.simulate(t[start:stop + 1], x0=state,
                                 inputs=table[:, start:stop + 1], rtol=rtol)
            outputs.append(run.outputs.T[1 if outputs else 0:])
            state = run.states[:, -1]
            bar.update(float(t[stop] - t[start]))
    return np.vstack(outputs)


def option_quantity(text, option, unit):
    """An option's value: a plain number in ``unit`` (SI) or a string with a unit."""
    from .units import parse_quantity

    number = _as_float(text)
    try:
        return parse_quantity(text if number is None else number, unit, option)
    except TethercsError as exc:
        raise CommandLineError(f"{option} {text!r}: expected a number in {unit} or a value "
                               f"with a unit, e.g. '3 ft/s' ({exc})") from None


def cmd_turbulence(args):
    """``tethercs turbulence CASE --intensity I``: statistics of the response to turbulence."""
    from .spectra import gust_spectrum
    from .turbulence import turbulence_response

    output = None if args.file is None else planned_output(args.file, "-o", FIGURE_FORMATS)
    exposure = option_quantity(args.exposure, "--exposure", "s")
    if not (np.isfinite(exposure) and exposure > 0):
        raise CommandLineError(f"--exposure = {args.exposure}: need a positive time [s]")
    system = load_system(args.case, args.overrides)
    spectrum = gust_spectrum(system, args.intensity, spectrum=args.spectrum)
    result = turbulence_response(system, spectrum, spatial=args.spatial,
                                 exposure=exposure)
    print(to_json(result.to_dict()) if args.json else str(result))
    if output is not None:
        fig = new_figure((7.0, 7.0))
        result.plot(ax=fig.subplots(len(result.psd), 1))
        save_figure(fig, output)
        if not args.json:
            print("\n" + output.written("Output PSDs"))
    return EXIT_OK


def cmd_nyquist(args):
    """``tethercs nyquist CASE``: the exact frequency response U -> Y as a Nyquist plot."""
    from .responseplot import plot_nyquist

    output = planned_output(args.file, "-o", FIGURE_FORMATS + (".csv",))
    H, line = exact_response(args)
    if output.suffix == ".csv":
        write_response_table(H, output, response_unit(args))
    else:
        save_figure(plot_nyquist(H, line, response_unit(args), fig=new_figure((6.5, 6.0))),
                    output)
    response = H.frdata[0, 0]
    k = int(np.argmin(np.abs(1 + response)))
    print(response_summary(H, args))
    print(f"closest approach to -1: |1 + H| = {abs(1 + response[k]):.4g} at "
          f"{H.omega[k]:.4g} rad/s")
    print("\n" + output.written("Nyquist data" if output.suffix == ".csv" else "Nyquist plot"))
    return EXIT_OK


def cmd_statespace(args):
    """``tethercs statespace CASE``: the lumped model, optionally reduced, saved to a file."""
    from .lumped import STATESPACE_FORMATS, balanced_truncation, lumped_ss, save_statespace

    output = planned_output(args.file, "-o", STATESPACE_FORMATS)
    system = load_system(args.case, args.overrides)
    G = lumped_ss(system, args.plane, elements=args.elements, inputs=args.input,
                  outputs=args.output)
    special = theory_for(system, args.plane).lumped_label
    print(f"Lumped model of {system.name or 'the case'}, {args.plane} plane"
          + (f" ({special})" if special else "") + f": {args.elements} cable elements, "
          f"{G.nstates} states")
    print(f"inputs:  {', '.join(G.input_labels)}")
    print(f"outputs: {', '.join(G.output_labels)}")
    if args.order is not None:
        reduced = balanced_truncation(G, args.order)
        G = reduced.system
        print(str(reduced))
    save_statespace(G, output.path, case=system.name or "", plane=args.plane,
                    elements=args.elements, units="SI")
    print("\n" + output.written("State-space model (A, B, C, D and the signal names, SI)"))
    return EXIT_OK


def exact_response(args):
    """The exact FRD of ``--input`` to ``--output`` on ``--omega`` and a title for it."""
    from .exact import physical_scales
    from .frequency import frequency_response

    omega = None if args.omega is None else parse_omega(args.omega)
    system = load_system(args.case, args.overrides)
    from .free_exact import plane_scales
    from .free_linear import free_linearize
    from .linear import linearize

    free = getattr(system, "is_free", False)
    model = free_linearize(system) if free else linearize(system)
    if omega is None:
        scales = plane_scales(model, args.plane) if free else physical_scales(
            model.plane(args.plane))
        omega = np.logspace(math.log10(scales["pendulum"] / 30),
                            math.log10(3 * scales["frequency_top"]), 1000)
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


def response_unit(args):
    """The unit of the response ``--output`` per ``--input``, e.g. ``m per m/s``."""
    from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS

    units = {s.name: s.unit for s in INPUT_SIGNALS[args.plane] + OUTPUT_SIGNALS[args.plane]}
    # a free system's attachment and the line's angle; a point body's normal displacement
    units.update(x_A="m", slope="rad", zeta="m")

    def unit(name):  # a body's signal: its name, an underscore, the quantity's name
        found = [units[name[i + 1:]] for i, c in enumerate(name) if c == "_"
                 and name[i + 1:] in units]  # (a body's name may hold underscores)
        return units.get(name, found[0] if found else "?")

    return f"{unit(args.output)} per {unit(args.input)}"


def response_summary(H, args):
    """The signals with their units, the frequency range, the low-frequency and peak gains."""
    unit = response_unit(args)
    magnitude = np.abs(H.frdata[0, 0])
    k = int(np.argmax(magnitude))
    return "\n".join([
        f"Exact frequency response {args.output} / {args.input} ({args.plane}), "
        f"{H.omega.size} frequencies {H.omega[0]:.4g}..{H.omega[-1]:.4g} rad/s",
        f"gain at {H.omega[0]:.4g} rad/s: {magnitude[0]:.6g} {unit}",
        f"peak gain: {magnitude[k]:.6g} {unit} at {H.omega[k]:.6g} rad/s"])


# -- progress ---------------------------------------------------------------------------------

def show_progress(args):
    """Progress bars on stderr: on a terminal, unless ``--quiet``."""
    return not getattr(args, "quiet", False) and sys.stderr.isatty()


def progress_bar(enabled, **kwargs):
    """A tqdm bar on stderr that stays when done (disabled: a bar that draws nothing)."""
    from tqdm.auto import tqdm

    return tqdm(disable=not enabled, file=sys.stderr, leave=True, **kwargs)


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
    changes = {}
    for item in overrides:  # all at once: fields that depend on each other change together
        path, value = parse_override(item)
        changes[path] = _typed_value(system, path, value)
    return system.replace(changes) if changes else system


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

    if not many:  # a plain number is in rad, as in a case file
        return parse_quantity(text if _as_float(text) is None else _as_float(text), unit, path)
    parts = [part.strip() for part in text.strip("[]()").split(",") if part.strip()]
    return tuple(parse_quantity(_as_float(part) if _as_float(part) is not None else part,
                                unit, f"{path}[{k}]") for k, part in enumerate(parts))


def _field_at(obj, path):
    """(owner class, dataclass field, current value) at a dotted path, or Nones if absent."""
    steps = field_path(obj, path)
    return steps[-1] if len(steps) == path.count(".") + 1 else (None, None, None)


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


