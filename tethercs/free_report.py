"""The sections of a free system's HTML report (``lower_end.kind = "free"``).

A free system has no anchor and no wind: its steady flight, found by its force balance, is
what the anchored report's equilibrium is, and its sections say so. In the report's order:

* the case as its file states it, its summary and the assumptions (the moving frame);
* the steady flight: terminal speed, climb or descent rate (a glide path's angle and glide
  ratio), tensions, each body's loads and trim, the line in the moving frame with the stream;
* the certified roots of both horizontal planes, the rigid-body root (the position), the
  drag-damped translation and the pendulum mode named;
* the pendulum mode and the payload's pointing: its frequency, damping and period, and the
  lower body's swing and pointing per unit disturbance at that frequency (the exact
  frequency response of each body's signals), with a Bode plot of the pointing;
* the axial motion (the heave and its position root).

Each section calls the library's public functions; where one refuses the system (an analysis
not built for a glide path, say) the section shows the refusal's reason as a note. The maps
over the line's length and the lower body's mass follow, as in the anchored report
(:mod:`tethercs.report`).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError, TethercsError
from .free_exact import free_scales
from .model import PLANES
from .report_html import (ReportKind, case_rows, escape, figure, find_roots, note,
                          roots_section, section, table)
from .text_report import case_summary
from .units import ARCSECOND

__all__ = ["FreeReport", "default_free_grid", "pendulum_motions"]

_MAP_POINTS = (6, 4)  # line lengths x lower-body masses of the default map
_BODE_POINTS = 300


def default_free_grid(sys):
    """A free system's map grid: line lengths from L/4 to 2 L, lower-body masses from M/2 to
    2 M.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"``.

    Returns
    -------
    dict
        ``{"cable.length": 6 values [m], "lower_end.body.mass": 4 values [kg]}``.
    """
    length, mass = sys.cable.length, sys.lower_end.body.mass
    return {"cable.length": np.linspace(0.25 * length, 2.0 * length, _MAP_POINTS[0]),
            "lower_end.body.mass": np.linspace(0.5 * mass, 2.0 * mass, _MAP_POINTS[1])}


class FreeReport(ReportKind):
    """The sections of a free system's report (a :class:`~tethercs.report_html.ReportKind`):
    the steady flight, both planes' roots with their motions named, the pendulum and the
    payload's pointing, the axial motion; the maps over the line's length and the lower
    body's mass."""

    @staticmethod
    def map_note(sys):
        """What the maps follow: the pendulum mode at each point."""
        return ("<p>Each point's steady flight and certified roots, the pendulum mode followed "
                "at each (the two bodies swinging against each other).</p>")

    @staticmethod
    def map_parameters(sys, wind_speed=None, cable_length=None, mass=None):
        """The map's grid (:func:`default_free_grid` where not given); a free system has no
        wind to map."""
        if wind_speed is not None:
            raise CaseError("wind_speed", wind_speed, "none for a free system (lower_end.kind "
                            "= 'free': its force balance finds the stream); its map is over "
                            "cable_length and mass (the lower body's)")
        grid = default_free_grid(sys)
        if cable_length is not None:
            grid["cable.length"] = cable_length
        if mass is not None:
            grid["lower_end.body.mass"] = mass
        return grid

    @staticmethod
    def steps(sys, eq):
        """The sections after the inputs, as (what, build) pairs."""
        model = _linear_model(eq)
        found = {}

        def plane_roots(plane):  # each plane's roots once, for its section and the pendulum's
            if plane not in found:
                found[plane] = find_roots(sys, plane)
            return found[plane]

        def motions(plane):  # the vertical path's plane model names more than the position
            try:
                plane_model = model.plane(plane)
            except (TethercsError, AttributeError):  # a refusal, or no model
                plane_model = None
            return lambda rs: pendulum_motions(rs, plane_model, eq)

        steps = [("steady flight", lambda: steady_flight_section(eq))]
        steps += [(f"{plane} roots", lambda plane=plane: roots_section(
            plane, plane_roots(plane), motions(plane))) for plane in PLANES]
        steps.append(("pendulum and pointing",
                      lambda: pointing_section(sys, model, plane_roots)))
        steps.append(("axial motion", lambda: axial_section(eq)))
        return steps

    @staticmethod
    def inputs_section(sys):
        """The case as its file states it, its summary and the assumptions."""
        analysis = sys.analysis
        env = sys.environment
        fluid = ("the ICAO standard atmosphere at the altitude of each part"
                 if env.fluid == "isa" else f"constant density {env.density:g} kg/m^3")
        assumptions = [
            "Linear (first-order) stability about the steady flight, in the frame moving with "
            "the system (inertial in steady flight): small perturbations.",
            "No wind and no ground: the stream relative to the system is its flight's, found "
            "by the force balance (the loads depend only on the velocity relative to the "
            "fluid).",
            f"Fluid: {fluid}; the lower body at {sys.lower_end.altitude:g} m above sea level.",
            "The line: straight along the stream on a vertical path (where DeLaurier's cable "
            "theory and the curvature-coupled one agree), curved on a glide path; its "
            "integration with Magnus order 4, sections chosen for a relative root accuracy of "
            f"{analysis.tolerance:.0e}.",
            "Bodies: drag along the stream through the centre of buoyancy (on a glide path, "
            "their static curves at the trim); the top body's added mass, the spin about the "
            "stream and the line's stretch are not modelled.",
            "Not in this report: gust responses and turbulence (no gust inputs for a free "
            "system).",
        ]
        items = "\n".join(f"<li>{escape(a)}</li>" for a in assumptions)
        return section("Inputs and assumptions",
                       f"<pre>{escape(case_summary(sys))}</pre>",
                       f"<p>Values as in the case, in its own units "
                       f"({escape(sys.display_units)}).</p>",
                       table(("field", "value"), case_rows(sys), "inputs"),
                       f"<h3>Assumptions</h3>\n<ul>\n{items}\n</ul>", anchor="inputs")


def _linear_model(eq):
    """The free linear model, or the refusal saying why there is none."""
    from .free_linear import free_linearize

    try:
        return free_linearize(eq)
    except TethercsError as exc:
        return exc


# -- the steady flight ---------------------------------------------------------------------

def flight_text(eq):
    """The steady flight in words: speed, climb (descent) rate or path angle and glide ratio,
    tensions."""
    speed, gamma = eq.stream_speed, eq.path_angle
    if eq.is_glide:
        ratio = abs(1.0 / math.tan(gamma)) if math.sin(gamma) else math.inf
        way = (f"a glide path at {math.degrees(gamma):+.2f} deg "
               f"({'climbing' if gamma > 0 else 'descending'} {abs(eq.climb_rate):.4g} m/s; "
               f"glide ratio {ratio:.4g})")
    else:
        way = (f"a vertical {'ascent' if eq.ascending else 'descent'} "
               f"({'climb' if eq.ascending else 'descent'} rate {abs(eq.climb_rate):.4g} m/s)")
    stream = (f"back along the path, {'sinking' if gamma > 0 else 'rising'} at "
              f"{abs(math.degrees(gamma)):.2f} deg" if eq.is_glide else
              f"{'down' if eq.ascending else 'up'} past it")
    return (f"The system flies {way} at the terminal speed U = {speed:.6g} m/s: in the frame "
            f"moving with it the air streams {stream}. Line tension {eq.tension_top:.6g} N at "
            f"the top body, {eq.tension_bottom:.6g} N at the lower body; the lower body at "
            f"{eq.altitude_bottom:.6g} m, the top one at {eq.altitude_top:.6g} m.")


def steady_flight_section(eq):
    """Terminal speed, path, tensions, each body's loads and trim, the line's figure."""
    from matplotlib.figure import Figure

    rows = [(b.name, f"{b.altitude:.6g}", f"{b.density:.5g}", f"{b.weight:.6g}",
             f"{b.buoyancy:.6g}", f"{b.drag:.6g}", f"{b.drag_area:.5g}", f"{b.lift:.6g}",
             f"{math.degrees(b.angle_of_attack):.3f}", f"{math.degrees(b.trim_pitch):.3f}",
             f"{b.cable_force:.6g}") for b in eq.bodies]
    header = ("body", "altitude [m]", "density [kg/m^3]", "weight [N]", "buoyancy [N]",
              "drag [N]", "drag area [m^2]", "lift [N]", "angle of attack [deg]",
              "trim pitch [deg]", "cable pull up [N]")
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    eq.plot(ax=fig.add_subplot())
    return section("Steady flight", f"<p>{escape(flight_text(eq))}</p>",
                   table(header, rows, "flight"),
                   note(f"The top body first, then the lower body; {eq.profile.note}."),
                   figure(fig, "flight", "the line and the bodies in the frame moving with the "
                          "system, with the relative stream"), anchor="flight")


# -- the roots' motions ----------------------------------------------------------------------

def pendulum_motions(rs, plane_model, eq):
    """Names of the rigid-body, translation and pendulum roots of a free plane's root set.

    The position is the root set's rigid-body root(s); with the vertical path's
    ``plane_model`` (None: the rigid-body roots only), the drag-damped translation is the
    real root nearest the bodies' drag over the moving mass, ``-(D_1 + D_2) / (U M)``, and the
    pendulum the root Newton's method reaches from the two bodies' swing on a massless string
    (:func:`tethercs.free_sweep.pendulum_root`), and its conjugate.

    Returns
    -------
    dict
        Root index to name.
    """
    roots = rs.roots
    rigid = np.zeros(len(roots), bool) if rs.rigid_body is None else np.asarray(rs.rigid_body)
    named = {int(k): "position (rigid-body)" for k in np.flatnonzero(rigid)}
    if plane_model is None:
        return named
    real = np.flatnonzero(~rigid & (roots.imag == 0))
    if real.size and eq.stream_speed > 0:
        named[int(real[np.argmin(np.abs(roots[real] - _translation_rate(eq)))])] = \
            "drag-damped translation"
    pendulum = pendulum_mode(rs, plane_model)
    if pendulum is None:
        return named
    same = np.isclose(roots, pendulum) | np.isclose(roots, pendulum.conjugate())
    if not pendulum.imag:  # overdamped: a real pair, the other one too
        partner = _overdamped_partner(rs, plane_model, named, pendulum)
        same |= np.arange(len(roots)) == partner
    for k in np.flatnonzero(same):
        named.setdefault(int(k), "pendulum" if pendulum.imag else "pendulum (overdamped)")
    return named


def _overdamped_partner(rs, plane_model, named, pendulum):
    """The index of the other real root of an overdamped pendulum, or -1: on a massless
    string its two roots are the real eigenvalues nearest the swing's rate
    (:func:`tethercs.free_linear.pendulum_rate`) in ratio, but for the position and the
    translation; the exact root nearest the one the pendulum's root did not come from."""
    from .free_linear import massless_eigenvalues, pendulum_rate

    guess = massless_eigenvalues(plane_model)
    guess = guess[np.isfinite(guess) & (guess.imag == 0)].real
    rate = pendulum_rate(plane_model)
    pair = guess[np.argsort(np.abs(np.log(np.maximum(np.abs(guess), 1e-300) / rate)))[:2]]
    if pair.size < 2:
        return -1
    other = pair[np.argmax(np.abs(pair - pendulum.real))]
    free = [k for k in range(len(rs.roots)) if k not in named and not rs.roots[k].imag
            and not np.isclose(rs.roots[k], pendulum)]
    return min(free, key=lambda k: abs(rs.roots[k] - other), default=-1)


def _translation_rate(eq):
    """``-(D_top + D_lower)/(U M)``: the whole system drifting against the bodies' drag [1/s]."""
    system = eq.system
    low = system.lower_end.body
    mass = (system.body.mass + low.mass + getattr(low, "added_mass", 0.0)
            + system.cable.mass_per_length * system.cable.length)
    return -sum(b.drag for b in eq.bodies) / (eq.stream_speed * mass)


def pendulum_mode(rs, plane_model):
    """The pendulum root (upper half-plane or real) as the root set holds it, or None.

    Newton's method on the root set's own function from the two bodies' swing on a massless
    string (:func:`tethercs.free_sweep.pendulum_root`); the root set's nearest root when it
    is the same root (1e-6 relative), so that the report quotes one number.
    """
    from .free_sweep import pendulum_root

    root = pendulum_root(rs.function, plane_model)
    if root is None or not len(rs.roots):
        return root
    nearest = complex(rs.roots[np.argmin(np.abs(rs.roots - root))])
    return complex(nearest.real, abs(nearest.imag)) if abs(nearest - root) <= 1e-6 * abs(
        root) else root


# -- the pendulum and the payload's pointing ---------------------------------------------------

def pointing_section(sys, model, plane_roots):
    """Each plane's pendulum mode and the lower body's swing and pointing per unit
    disturbance at its frequency, and a Bode plot of the pointing in both planes
    (``plane_roots(plane)`` gives a plane's root set, or the error saying why it has none)."""
    title = "Pendulum mode and the payload's pointing"
    if isinstance(model, TethercsError):
        return section(title, note(model, "Not built for this system: "), anchor="pendulum")
    parts, responses = [], []
    for plane in PLANES:
        parts.append(f"<h3>{escape(plane.capitalize())} plane</h3>")
        try:
            text, response = _plane_pointing(model, plane, plane_roots(plane))
        except TethercsError as exc:
            text, response = [note(exc, "Not built for this system: ")], None
        parts += text
        responses += [response] if response is not None else []
    if responses:
        parts.append(_pointing_bode(sys, responses))
    return section(title, *parts, anchor="pendulum")


def _plane_pointing(model, plane, rs):
    """The pendulum's text, the table of the responses at its frequency, and the response of
    the lower body's pointing to a force on it (a control.FrequencyResponseData, or None
    without a pendulum mode)."""
    import control

    from .free_response import free_frequency_response, free_signals

    if isinstance(rs, TethercsError):
        raise rs
    plane_model = model.plane(plane)
    named = pendulum_motions(rs, plane_model, model.equilibrium)
    pendulum = np.array([rs.roots[k] for k, what in named.items()
                         if what.startswith("pendulum") and rs.roots[k].imag >= 0])
    if not pendulum.size:
        return [note("Newton's method from the two bodies' swing on a massless string did "
                     "not converge: no pendulum mode named.")], None
    inputs, outputs = free_signals(plane_model)
    low = plane_model.lower.name
    # in free_signals' order: the lower body's displacement, its pointing (a rigid body's
    # rotation, else the line's angle at it), the force on it
    swing, pointing, push = outputs[3], outputs[-1], inputs[2]
    omega_n = natural_frequency(pendulum)
    scales = free_scales(plane_model)
    omega = np.union1d(np.logspace(math.log10(scales["pendulum"] / 30),
                                   math.log10(3 * scales["frequency_top"]), _BODE_POINTS),
                       [omega_n])
    H = free_frequency_response(model, omega, plane).frdata  # every signal, one evaluation
    at = np.abs(H[:, :, np.searchsorted(omega, omega_n)])
    of = dict(zip(outputs, at))
    shown = [name for name in outputs if name.startswith(f"{low}_")]
    units = dict(zip(inputs, ("N", "N m", "N", "N m")))
    rows = [(name, units[name]) + tuple(f"{of[out][j]:.4g}" for out in shown)
            + (f"{of[pointing][j] / ARCSECOND:.4g}",) for j, name in enumerate(inputs)]
    header = (("disturbance", "unit")
              + tuple(f"|{out}| [{'m' if out == swing else 'rad'} per unit]" for out in shown)
              + (f"|{pointing}| [arcsec per unit]",))
    force = inputs.index(push)
    response = control.FrequencyResponseData(
        H[outputs.index(pointing), force], omega, inputs=[push], outputs=[pointing],
        name=plane)
    meaning = pointing_text(low, pointing, omega_n, of[swing][force], of[pointing][force])
    return [f"<p>{escape(pendulum_text(pendulum, low))}</p>", f"<p>{escape(meaning)}</p>",
            table(header, rows, f"pointing pointing-{plane}")], response


def _pointing_bode(sys, responses):
    from matplotlib.figure import Figure

    from .responseplot import plot_bode

    what = ", ".join(f"{H.output_labels[0]} / {H.input_labels[0]}" for H in responses)
    fig = plot_bode(responses, f"{sys.name or 'case'}: the lower body's pointing", "rad per N",
                    Figure(figsize=(7.0, 5.6), layout="constrained"), wrap_phase=True)
    return figure(fig, "bode-pointing", "Bode plot of the lower body's pointing per "
                  f"horizontal force on it ({what}; exact frequency response)")


def natural_frequency(pendulum):
    """``|sigma|`` of an oscillating pendulum's root; ``sqrt(sigma_1 sigma_2)`` of an
    overdamped one's two real roots (the undamped rate of the pair) [rad/s]."""
    return float(np.sqrt(np.abs(np.prod(pendulum)))) if len(pendulum) == 2 else float(
        abs(pendulum[0]))


def pendulum_text(pendulum, lower):
    """The pendulum mode in words: its root, frequency, damping ratio and period (or its
    overdamped real roots and time constants). ``pendulum``: its root in the upper
    half-plane, or its one or two real roots."""
    omega_n = natural_frequency(pendulum)
    root = complex(pendulum[0])
    if root.imag:
        zeta = -root.real / omega_n
        text = (f"Pendulum mode ({lower!r} swinging against the top body): root "
                f"{root.real:.6g} ± {root.imag:.6g}i rad/s, natural frequency {omega_n:.6g} "
                f"rad/s, damping ratio {zeta:.4g}, period {2 * math.pi / root.imag:.4g} s")
        return text + (f"; a swing decays to a tenth in {math.log(10) / -root.real:.4g} s."
                       if root.real < 0 else ": NOT damped.")
    rates = sorted(-pendulum.real)
    zeta = sum(rates) / (2.0 * omega_n) if len(rates) == 2 else 1.0
    return (f"Pendulum mode ({lower!r} against the top body): overdamped, the drags return a "
            "swing without oscillation: real root" + ("s " if len(rates) == 2 else " ")
            + " and ".join(f"{-r:.6g}" for r in rates) + " 1/s (time constant"
            + ("s " if len(rates) == 2 else " ") + " and ".join(f"{1 / r:.4g}" for r in rates)
            + f" s), natural frequency {omega_n:.6g} rad/s, damping ratio {zeta:.4g}.")


def pointing_text(lower, pointing, omega, swing, turn):
    """What the response at the pendulum's frequency means for the payload."""
    return (f"At the pendulum's frequency ({omega:.4g} rad/s) a horizontal force of 1 N on "
            f"{lower!r} swings it by {swing:.4g} m and turns its pointing ({pointing}) by "
            f"{turn:.4g} rad ({turn / ARCSECOND:.4g} arcsec); the table gives each disturbance's "
            "effect (exact frequency response, magnitudes).")


# -- the axial motion ------------------------------------------------------------------------

def axial_section(eq):
    """The rigid heave along the stream and its position root."""
    from .free_axial import free_axial_motion

    title = "Axial motion"
    try:
        ax = free_axial_motion(eq)
    except TethercsError as exc:
        return section(title, note(exc, "Not built for this system: "), anchor="axial")
    rows = [("0", "position along the path (rigid-body)"),
            (f"{ax.heave_root:.6g}", f"heave, time constant {ax.time_constant:.4g} s")]
    text = (f"The bodies and the inextensible line move along the stream as one body of "
            f"{ax.mass:.6g} kg, its climb (descent) speed damped by the drags' growth with the "
            f"speed ({ax.damping:.6g} N s/m): {ax.stability}. A change of the free lift "
            f"settles in about {3 * ax.time_constant:.3g} s (three time constants).")
    return section(title, f"<p>{escape(text)}</p>", table(("root [1/s]", "motion"), rows,
                                                         "axial"), anchor="axial")
