"""How result objects show themselves: a short ``repr``, the full text table for IPython's
pretty printer, and an HTML table for Jupyter.

A result class provides ``_summary()`` (one line, without the class name) and ``_table()`` (a
:class:`Table`), and is decorated with :func:`rich_display`. Every text reaching the HTML is
escaped: names and descriptions come from case files.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field

__all__ = ["Table", "rich_display"]

_MAX_ROWS = 60  # rows of an HTML table before the middle is elided


@dataclass(frozen=True)
class Table:
    """A titled table of strings.

    Attributes
    ----------
    title : str
    header : tuple of str
    rows : list of tuple of str
    notes : tuple of str
        Lines shown under the table.
    """

    title: str
    header: tuple
    rows: list
    notes: tuple = field(default=())

    def text(self):
        """The table as aligned plain text."""
        cells = [tuple(self.header)] + [tuple(r) for r in self.rows]
        widths = [max(len(str(row[k])) for row in cells) for k in range(len(self.header))]
        lines = [self.title, "-" * len(self.title)]
        for row in cells:
            lines.append("  ".join(f"{str(c):<{w}}" for c, w in zip(row, widths)).rstrip())
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)

    def html(self):
        """The table as an escaped HTML fragment."""
        esc = html.escape
        rows = list(self.rows)
        if len(rows) > _MAX_ROWS:
            half = _MAX_ROWS // 2
            gap = (f"... {len(rows) - 2 * half} more rows ...",) + ("",) * (len(self.header) - 1)
            rows = rows[:half] + [gap] + rows[-half:]
        head = "".join(f"<th>{esc(str(h))}</th>" for h in self.header)
        body = "".join("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in row) + "</tr>"
                       for row in rows)
        notes = "".join(f"<p>{esc(n)}</p>" for n in self.notes)
        return (f"<div><strong>{esc(self.title)}</strong><table><thead><tr>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table>{notes}</div>")


def rich_display(cls):
    """Give a result class its ``__repr__``, ``_repr_pretty_`` and ``_repr_html_``.

    ``repr`` is ``<ClassName summary>``; IPython's pretty printer shows ``str(obj)`` (the
    class's own ``__str__``, or the text of its table); Jupyter shows the HTML table. Apply it
    above ``@dataclass`` so that the dataclass's field dump does not stay the repr.
    """

    def __repr__(self):
        return f"<{type(self).__name__} {self._summary()}>"

    def _repr_pretty_(self, printer, cycle):
        printer.text(repr(self) if cycle else str(self))

    def _repr_html_(self):
        return self._table().html()

    cls.__repr__ = __repr__
    cls._repr_pretty_ = _repr_pretty_
    cls._repr_html_ = _repr_html_
    if "__str__" not in cls.__dict__:
        cls.__str__ = lambda self: self._table().text()
    return cls

