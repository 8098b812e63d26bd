"""The building blocks of the HTML report: escaped text, sections, tables, embedded figures,
the roots of a plane and the page.

Every report section, an anchored system's (:mod:`tethercs.report`) or a free system's
(:mod:`tethercs.free_report`), is built from these, so that all of them escape the case's text
the same way and embed their figures as PNG images (the page needs no network).
"""

from __future__ import annotations

import abc
import base64
import datetime
import html
import io
import math

from .errors import TethercsError

__all__ = ["ReportKind", "escape", "section", "table", "figure", "note", "case_rows", "find_roots",
           "roots_section", "wind_description", "page"]


class ReportKind(abc.ABC):
    """The sections of one kind of system's report (:func:`tethercs.report.report_kind`):
    :class:`tethercs.report.AnchoredReport`, :class:`tethercs.free_report.FreeReport`. The
    page, the maps and the files are the report's own (:func:`tethercs.report.build_report`).
    """

    @staticmethod
    @abc.abstractmethod
    def map_parameters(sys, wind_speed=None, cable_length=None, mass=None):
        """The map's grid, ``{field path: values}``: the kind's defaults where not given; a
        CaseError for a dimension the kind does not have."""

    @staticmethod
    @abc.abstractmethod
    def inputs_section(sys):
        """The first section: the case as its file states it and the assumptions."""

    @staticmethod
    @abc.abstractmethod
    def steps(sys, eq):
        """The sections between the inputs and the maps, as (what, build) pairs: the progress
        bar names ``what``, ``build()`` gives the section's HTML."""

    @staticmethod
    @abc.abstractmethod
    def map_note(sys):
        """HTML said above the maps."""


def escape(value):
    """Escaped text of anything that may come from the case."""
    return html.escape(str(value), quote=True)


def section(title, *parts, anchor):
    """A titled ``<section>`` of HTML parts (already escaped)."""
    return (f'<section id="{anchor}">\n<h2>{escape(title)}</h2>\n' + "\n".join(parts)
            + "\n</section>")


def table(header, rows, css="data"):
    """A table of escaped cells."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "\n".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row) + "</tr>"
                     for row in rows)
    return (f'<table class="{css}">\n<thead><tr>{head}</tr></thead>\n'
            f"<tbody>\n{body}\n</tbody>\n</table>")


def note(text, prefix=""):
    """A paragraph saying what the report leaves out and why (e.g. an analysis' refusal,
    ``text``, after ``prefix``)."""
    return f'<p class="note">{escape(prefix)}{escape(text)}</p>'


def figure(fig, name, caption):
    """A matplotlib figure embedded as a PNG image, with its caption."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return (f'<figure id="fig-{escape(name)}"><img alt="{escape(caption)}" '
            f'src="data:image/png;base64,{data}">\n<figcaption>{escape(caption)}</figcaption>'
            "</figure>")


def wind_description(env):
    """The wind profile in words (SI), e.g. ``"power law 5.5 m/s at 10 m, exponent 0.2"``."""
    kind, speed, height = env.wind_profile, env.wind_speed, env.reference_height
    text = {"uniform": f"uniform {speed:g} m/s",
            "power": f"power law, {speed:g} m/s at {height:g} m, exponent "
                     f"{env.power_exponent:g}",
            "logarithmic": f"logarithmic, {speed:g} m/s at {height:g} m, roughness length "
                           f"{env.roughness_length:g} m",
            "table": f"table of {len(env.wind_heights or ())} heights from "
                     f"{(env.wind_heights or (0,))[0]:g} to {(env.wind_heights or (0,))[-1]:g} m, "
                     f"{speed:g} m/s at {height:g} m"}[kind]
    if env.anchor_height:
        text += f"; anchor {env.anchor_height:g} m above the ground"
    return text


def _flatten(data, prefix=""):
    for key, value in data.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            yield from _flatten(value, path)
        else:
            yield path, value


def case_rows(sys):
    """(field path, value) of every field the case states, but its name and description."""
    from .case import case_to_dict

    return [(path, ", ".join(map(str, v)) if isinstance(v, (list, tuple)) else v)
            for path, v in _flatten(case_to_dict(sys)) if path not in ("name", "description")]


def find_roots(sys, plane):
    """The certified roots of a plane (:func:`tethercs.roots`), or the error saying why there
    are none (an analysis that refuses the system)."""
    from .roots import roots

    try:
        return roots(sys, plane)
    except TethercsError as exc:
        return exc


def roots_section(plane, rs, motions=None):
    """The certified roots of one plane: the verdict, a table, the text and the roots locus.

    Parameters
    ----------
    plane : str
    rs : RootSet or TethercsError
        As :func:`find_roots` gives it: an error becomes a note with its reason.
    motions : callable, optional
        ``motions(rs)`` gives ``{index: what}``, names of some of the roots (a free system's
        rigid-body root, translation, pendulum) shown in a column of their own.

    Returns
    -------
    str
    """
    title = f"{plane.capitalize()} roots"
    if isinstance(rs, TethercsError):
        return section(title, note(rs, "No roots: "), anchor=f"roots-{plane}")
    named = motions(rs) if motions is not None else {}
    data = rs.to_dict()
    rows = [(f"{re_:.6g}", f"{im:.6g}", f"{f:.5g}", f"{z:.4g}",
             f"{2 * math.pi / f:.4g}" if f > 0 else "inf", f"{err:.1e}")
            + ((named.get(k, ""),) if named else ())
            for k, ((re_, im), f, z, err) in enumerate(zip(
                data["roots"], data["frequency"], data["damping_ratio"], data["errors"]))]
    header = ("Re [1/s]", "Im [rad/s]", "frequency [rad/s]", "damping ratio", "period [s]",
              "error [rad/s]") + (("motion",) if named else ())
    dominant = f"{rs.dominant:.6g}" if rs.dominant is not None else "none"
    parts = [f"<p>Verdict: <strong>{escape(rs.stability)}</strong>; dominant root "
             f"{escape(dominant)} rad/s; "
             f"{'certified' if rs.certified else 'NOT certified'}.</p>",
             table(header, rows, f"roots roots-{plane}"), f"<pre>{escape(rs)}</pre>",
             _root_locus_figure(rs, plane)]
    return section(title, *parts, anchor=f"roots-{plane}")


def _root_locus_figure(rs, plane):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    rs.plot(ax=fig.add_subplot(), grid=120)
    return figure(fig, f"root-locus-{plane}", f"{plane} roots locus")


_STYLE = """
body { font-family: sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
figure { margin: 1em 0; } img { max-width: 100%; }
p.note { color: #555; font-style: italic; }
"""


def page(sys, sections):
    """The whole page: the case's name and description, the version, the sections."""
    from . import __version__

    title = f"Stability report: {sys.name or 'case'}"
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    description = f"<p>{escape(sys.description)}</p>" if sys.description else ""
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{escape(title)}</h1>\n{description}\n"
            f"<p>tethercs {escape(__version__)}, {escape(stamp)}.</p>\n" + "\n".join(sections)
            + "\n</body>\n</html>\n")
