"""The case-file reference, generated from the model's field metadata.

The model classes of :mod:`tethercs.model` declare, for every field, its unit, description,
default and allowed range or options. This module walks the tree of model classes from
:class:`~tethercs.TetheredSystem` down and turns that metadata into one table per TOML table of a
case file, so the reference cannot drift from what the case reader accepts. It needs no Sphinx:
the documentation build and the tests both call :func:`case_tables` and
:func:`case_reference_rst`.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import types
import typing
from dataclasses import dataclass

from tethercs import bodies, lower_end, model

__all__ = ["KeyRow", "Table", "case_tables", "case_reference_rst", "model_classes",
           "INTERNAL_FIELDS"]

# Fields of model classes that are not case-file keys.
INTERNAL_FIELDS = {
    (model.Curve, "name"): "the curve's dotted path, set by the reader for error messages",
    (model.Body, "derivative_function"): "a Python callable, not a case-file key",
    (model.Body, "aerodynamics_function"): "a Python callable, not a case-file key",
}

# Descriptions of the fields declared without metadata (plain dataclasses): key -> (unit, doc).
_PLAIN_FIELDS = {
    (model.TetheredSystem, "name"): ("", "short name of the case, shown in reports"),
    (model.TetheredSystem, "description"): ("", "one-line description, shown by "
                                                "``tethercs cases`` and in reports"),
    (model.TetheredSystem, "display_units"): (
        "", "units in which reports show results besides SI"),
    (model.TetheredSystem, "cable"): ("", "the tether"),
    (bodies.PointBody, "name"): ("", "the point body's name: it names the body "
                                     "in errors and field paths (``cable.bodies.payload.mass``)"),
    (bodies.RigidBody, "name"): ("", "the rigid body's name: it names the body "
                                     "in errors and field paths (``cable.bodies.lower.mass``)"),
    (model.TetheredSystem, "body"): ("", "the body on the tether"),
    (lower_end.FreePointBody, "name"): ("", "the free lower body's name: it names its signals "
                                            "and errors"),
    (lower_end.FreeRigidBody, "name"): ("", "the free lower body's name: it names its signals "
                                            "and errors"),
    (model.TetheredSystem, "environment"): ("", "fluid and wind"),
    (model.TetheredSystem, "analysis"): ("", "accuracy and model options"),
    (model.StaticAerodynamics, "lift"): ("", "lift coefficient C_L(alpha) on S"),
    (model.StaticAerodynamics, "drag"): ("", "drag coefficient C_D(alpha) on S"),
    (model.StaticAerodynamics, "pitching_moment"): (
        "", "pitching-moment coefficient C_m(alpha) about the mass centre on S b, nose up "
            "positive"),
    (model.Curve, "coefficients"): (
        "1/rad^k", "polynomial coefficients in increasing powers of (alpha - alpha_ref), "
                   "alpha in radians"),
    (model.Curve, "alpha_ref"): ("rad", "reference angle of the polynomial"),
    (model.Curve, "alpha"): ("rad", "angles of attack of a table, strictly increasing "
                                    "(interpolated by PCHIP)"),
    (model.Curve, "values"): ("", "coefficient values of the table, one per angle"),
}

_ALLOWED_PLAIN = {
    (bodies.PointBody, "name"): "letters, digits and ``_``, starting with a letter; unique",
    (bodies.RigidBody, "name"): "letters, digits and ``_``, starting with a letter; unique",
    (lower_end.FreePointBody, "name"): "letters, digits and ``_``, starting with a letter",
    (lower_end.FreeRigidBody, "name"): "letters, digits and ``_``, starting with a letter",
    (model.TetheredSystem, "name"): "any string",
    (model.TetheredSystem, "description"): "any string",
    (model.TetheredSystem, "display_units"): "``\"SI\"``, ``\"US\"``",
    (model.Curve, "alpha_ref"): "an angle from -180 deg to 180 deg, e.g. ``\"3.91 deg\"``",
    (model.Curve, "coefficients"): (
        f"at most {model.MAX_POLYNOMIAL_TERMS} finite numbers, the first of magnitude "
        f"≤ {model.MAX_COEFFICIENT:g}, the others ≤ {model.MAX_DERIVATIVE:g}; not together "
        "with a table"),
    (model.Curve, "alpha"): (
        f"2 to {model.MAX_CURVE_POINTS} angles from -180 deg to 180 deg, strictly increasing; "
        "not together with coefficients"),
    (model.Curve, "values"): f"as many as ``alpha``, of magnitude ≤ {model.MAX_COEFFICIENT:g}",
}

# Defaults that the case reader supplies rather than the model.
_DEFAULT_PLAIN = {
    (model.TetheredSystem, "name"): "the file name without ``.toml``",
    (model.TetheredSystem, "display_units"): "inferred: ``\"US\"`` when most quantities are "
                                             "written in US units",
}

# Sibling tables of these classes share one reference table (their keys are identical).
_MERGED = (model.Curve,)


@dataclass(frozen=True)
class KeyRow:
    """One key of a case-file table."""

    key: str
    unit: str
    default: str
    allowed: str
    doc: str


@dataclass(frozen=True)
class Table:
    """One TOML table of a case file (``paths`` has several entries for merged siblings)."""

    paths: tuple
    cls: type
    doc: str
    rows: tuple


def model_classes():
    """The model classes that make up a case, in the order the reference walks them.

    Returns
    -------
    list of type
    """
    seen = []
    for table in case_tables():
        if table.cls not in seen:
            seen.append(table.cls)
    return seen


def case_tables():
    """All tables of a case file, from the top level down.

    Returns
    -------
    list of Table
        The top-level keys first (``paths == ("",)``), then ``environment``, ``cable``,
        ``body`` and its sub-tables, ``analysis``.
    """
    tables = list(_walk(model.TetheredSystem, ""))
    return _merge_siblings(tables)


def _walk(cls, path):
    rows, children = [], []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if (cls, f.name) in INTERNAL_FIELDS:
            continue
        sub = _section_class(hints.get(f.name))
        key_path = f"{path}.{f.name}" if path else f.name
        rows.append(_row(cls, f, sub, key_path))
        if sub is not None:
            children.append((sub, key_path))
        if f.metadata.get("kind") == "bodies":  # [[cable.bodies]]: a point or a rigid body
            children += [(kind, key_path) for kind in (bodies.PointBody, bodies.RigidBody)]
        if f.metadata.get("kind") == "lower_end":  # [lower_end]
            children.append((lower_end.LowerEnd, key_path))
        if f.metadata.get("kind") == "free_body":  # [lower_end.body]: a point or a rigid body
            children += [(kind, key_path) for kind in (lower_end.FreePointBody,
                                                        lower_end.FreeRigidBody)]
    # Plain values first, then sub-tables: the order of a TOML file.
    rows.sort(key=lambda row: row.allowed == "a table")
    yield Table((path,), cls, _first_paragraph(cls), tuple(rows))
    for sub, key_path in _top_level_order(children, path):
        yield from _walk(sub, key_path)


def _top_level_order(children, path):
    if path:
        return children
    order = {"environment": 0, "cable": 1, "body": 2, "lower_end": 3, "analysis": 4}
    return sorted(children, key=lambda item: order.get(item[1], len(order)))


def _section_class(hint):
    """The model class behind a type hint (``Point``, ``Curve | None``), else None."""
    candidates = typing.get_args(hint) if _is_union(hint) else (hint,)
    for candidate in candidates:
        if inspect.isclass(candidate) and dataclasses.is_dataclass(candidate):
            return candidate
    return None


def _is_union(hint):
    return typing.get_origin(hint) is typing.Union or isinstance(hint, types.UnionType)


def _merge_siblings(tables):
    merged = []
    for table in tables:
        prev = merged[-1] if merged else None
        if (prev is not None and table.cls in _MERGED and prev.cls is table.cls
                and _parent(prev.paths[0]) == _parent(table.paths[0])):
            merged[-1] = dataclasses.replace(prev, paths=prev.paths + table.paths)
        else:
            merged.append(table)
    return merged


def _parent(path):
    return path.rpartition(".")[0]


def _row(cls, f, sub, key_path):
    meta = f.metadata
    if meta.get("kind") is None and (cls, f.name) not in _PLAIN_FIELDS:
        raise KeyError(f"{cls.__name__}.{f.name} has neither field metadata nor a description "
                       "in docs/case_reference.py")
    unit, doc = _PLAIN_FIELDS.get((cls, f.name), (meta.get("unit", ""), meta.get("doc", "")))
    if sub is not None:
        doc = f"{doc}; table ``[{key_path}]``"
        allowed = "a table"
    else:
        allowed = _ALLOWED_PLAIN.get((cls, f.name)) or _allowed(meta)
    default = _DEFAULT_PLAIN.get((cls, f.name)) or _default_text(f, sub)
    return KeyRow(f.name, _unit_text(unit), default, allowed, doc)


def _unit_text(unit):
    return f"``{unit}``" if unit else "--"


def _default_text(f, sub):
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
        return "required"
    if f.default_factory is not dataclasses.MISSING or dataclasses.is_dataclass(f.default):
        return "all keys at their defaults" if sub is not None else "empty"
    value = f.default
    if value is None:
        return "none" if sub is None else "absent"
    if isinstance(value, str):
        return f'``"{value}"``' if value else '``""``'
    if isinstance(value, tuple):
        return "empty" if not value else ", ".join(f"{v:g}" for v in value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _allowed(meta):
    kind = meta.get("kind")
    if kind == "choice" or (kind == "integer" and meta.get("options")):
        return ", ".join(_literal(o) for o in meta["options"])
    if kind == "integer":
        return f"integer from {meta['minimum']} to {meta['maximum']}"
    if kind == "quantity":
        return _range_text(meta)
    if kind == "quantities":
        return "a list of numbers or strings with units; optional"
    if kind == "grid":
        return "rows (one per wind speed) of numbers (one per altitude); optional"
    if kind == "bodies":
        return "an array of tables ``[[cable.bodies]]``: point or rigid bodies; optional"
    if kind == "lower_end":
        return "a table ``[lower_end]``; optional (default: the anchor)"
    if kind == "free_body":
        return ("a table ``[lower_end.body]``: a point body, or a rigid one with ``inertia``; "
                "required with ``kind = \"free\"``")
    return ""


def _literal(option):
    return f'``"{option}"``' if isinstance(option, str) else f"``{option}``"


def _range_text(meta):
    lo, hi, exclusive = meta.get("minimum"), meta.get("maximum"), meta.get("exclusive")
    if lo is None and hi is None:
        text = "any finite number"
    elif hi is None:
        text = f"{'>' if exclusive else '≥'} {_number(lo)}"
    elif lo is None:
        text = f"≤ {_number(hi)}"
    else:
        text = f"{_number(lo)} {'<' if exclusive else '≤'} value ≤ {_number(hi)}"
    return text + ("; optional" if meta.get("optional") else "")


def _number(value):
    return f"{value:g}" if isinstance(value, float) and not math.isinf(value) else str(value)


def _first_paragraph(cls):
    doc = inspect.getdoc(cls) or ""
    return " ".join(doc.split("\n\n")[0].split())


# -- reStructuredText -------------------------------------------------------------------------

_HEADER = ("Key", "Unit (SI)", "Default", "Allowed", "Meaning")


def case_reference_rst():
    """The case-file reference as reStructuredText (one section per table).

    Returns
    -------
    str
    """
    parts = []
    for table in case_tables():
        parts.append(_table_rst(table))
    return "\n".join(parts)


def _table_rst(table):
    title = ", ".join(f"[{p}]" for p in table.paths) if table.paths[0] else "Top level"
    lines = [title, "~" * len(title), "", _escape(table.doc), ""]
    lines += [".. list-table::", "   :header-rows: 1", "   :widths: 18 10 12 22 38", ""]
    for cells in [_HEADER] + [(f"``{r.key}``", r.unit, r.default, r.allowed, _escape(r.doc))
                              for r in table.rows]:
        lines.append(f"   * - {cells[0]}")
        lines += [f"     - {cell or '--'}" for cell in cells[1:]]
    lines.append("")
    return "\n".join(lines)


def _escape(text):
    """Escape the characters reStructuredText reads as markup, outside ````literal```` spans."""
    chunks = text.split("``")
    if len(chunks) % 2 == 0:  # an unpaired ``: treat everything as plain text
        chunks = [text]
    return "``".join(chunk if i % 2 else _escape_plain(chunk) for i, chunk in enumerate(chunks))


def _escape_plain(text):
    for char in ("\\", "*", "_", "|", "`"):
        text = text.replace(char, "\\" + char)
    return text
