"""Checks of the analysis options shared by every analysis: one rule and one bound each.

Planes, tolerances, in-plane cable theories, section counts, Magnus orders and element counts
are checked here and nowhere else, so that :func:`tethercs.characteristic`,
:func:`tethercs.transfer`, :func:`tethercs.lumped_ss`, sweeps and design accept the same
values. :func:`field_path` walks a dotted case path (``"body.attachment.x"``) for every module
that addresses a case field by name.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .errors import CaseError, RootFindingError
from .model import PLANES

__all__ = ["check_plane", "check_planes", "check_tolerance", "check_in_plane", "check_order",
           "check_segments", "check_elements", "field_path", "IN_PLANE_MODELS",
           "MAX_SEGMENTS", "MAX_ADAPTIVE_SEGMENTS", "MAX_ELEMENTS"]

IN_PLANE_MODELS = ("delaurier", "coupled")
MAX_SEGMENTS = 100_000  # a fixed section count (analysis.segments) at most
MAX_ADAPTIVE_SEGMENTS = 4096  # sections an accuracy loop chooses for a tolerance at most
MAX_ELEMENTS = 20_000  # lumped elements at most: the lumped matrices are dense


def _is_integer(value):
    return not isinstance(value, bool) and isinstance(value, (int, np.integer))


def check_plane(plane):
    """Validate a plane name."""
    if plane not in PLANES:
        raise CaseError("plane", plane, "one of 'longitudinal', 'lateral'")
    return plane


def check_planes(planes, field="planes"):
    """Validate one plane name or a sequence of distinct ones; returns a tuple."""
    planes = (planes,) if isinstance(planes, str) else tuple(planes)
    if not planes or any(p not in PLANES for p in planes) or len(set(planes)) != len(planes):
        raise CaseError(field, planes, "one or both of 'longitudinal', 'lateral'")
    return planes


def check_tolerance(tolerance):
    """Validate a relative tolerance."""
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not (
            1e-13 <= float(tolerance) <= 1e-2):
        raise RootFindingError(f"tolerance = {tolerance!r}: a relative tolerance from 1e-13 "
                               "to 1e-2")
    return float(tolerance)


def check_in_plane(in_plane, where="in_plane"):
    """Validate the name of an in-plane cable theory."""
    if in_plane not in IN_PLANE_MODELS:
        raise CaseError(where, in_plane, "'delaurier' (the paper's theory) or 'coupled'")
    return in_plane


def check_order(order):
    """Validate a Magnus order (2 or 4)."""
    if isinstance(order, bool) or order not in (2, 4):
        raise CaseError("order", order, "2 or 4")
    return int(order)


def check_segments(segments):
    """Validate a fixed number of cable sections; None (choose them) passes."""
    if segments is None:
        return None
    if not _is_integer(segments) or not 1 <= segments <= MAX_SEGMENTS:
        raise CaseError("segments", segments, f"an integer from 1 to {MAX_SEGMENTS}")
    return int(segments)


def check_elements(elements):
    """Validate a number of lumped cable elements."""
    if not _is_integer(elements) or not 2 <= elements <= MAX_ELEMENTS:
        raise CaseError("elements", elements, f"an integer from 2 to {MAX_ELEMENTS}")
    return int(elements)


def field_path(obj, path):
    """The dataclass fields along a dotted path: a list of (owner class, field, value).

    The walk stops at the first name that is not a field (the list is then shorter than the
    path), so callers decide whether an unknown path is an error.
    """
    steps = []
    for name in path.split("."):
        named = _named_body(obj, name)
        if named is not None:  # cable.bodies.<name>: a body along the cable by its name
            steps.append((type(obj), _NamedItem(name), named))
            obj = named
            continue
        fields = {f.name: f for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(
            obj) else {}
        if name not in fields:
            break
        steps.append((type(obj), fields[name], getattr(obj, name)))
        obj = steps[-1][2]
    return steps


@dataclasses.dataclass(frozen=True)
class _NamedItem:
    """The step of a path into a tuple of named bodies (it stands where a field would)."""

    name: str
    metadata: dict = dataclasses.field(default_factory=lambda: {"kind": "section"})


def _named_body(obj, name):
    if isinstance(obj, tuple) and all(getattr(b, "along_cable", False) for b in obj):
        return next((b for b in obj if b.name == name), None)
    return None
