"""Cable theories as types: the :class:`CableTheory` interface, one module per theory, and
:func:`theory_for`, the one place a plane's theory is chosen.

To add a theory: implement :class:`CableTheory` in a module of this package, register an
instance in :data:`THEORIES` under its ``analysis.in_plane`` name, and run the contract battery
(``tests/test_theories.py``), which is parametrised over :data:`THEORIES`.
"""

from __future__ import annotations

from ..validation import IN_PLANE_MODELS, check_in_plane
from .base import CableTheory
from .coupled import CoupledTheory
from .paper import PAPER, PaperTheory

__all__ = ["CableTheory", "PaperTheory", "CoupledTheory", "THEORIES", "theory_for",
           "theory_named", "theory_of"]

THEORIES = {theory.name: theory for theory in (PAPER, CoupledTheory())}
assert tuple(THEORIES) == IN_PLANE_MODELS

assert THEORIES["delaurier"] is PAPER


def theory_named(in_plane, where="in_plane"):
    """The theory registered under an ``analysis.in_plane`` name."""
    return THEORIES[check_in_plane(in_plane, where)]


def theory_for(model, plane, in_plane=None):
    """The cable theory of one plane of a system.

    The lateral plane always uses the paper's theory (it has no curvature coupling); the
    longitudinal plane uses ``in_plane``, else the case's ``analysis.in_plane``.

    Parameters
    ----------
    model : TetheredSystem, LinearModel or Analysis
    plane : {"longitudinal", "lateral"}
    in_plane : {"delaurier", "coupled"}, optional

    Returns
    -------
    CableTheory
    """
    if plane == "lateral":
        return PAPER
    if in_plane is None:
        in_plane = _analysis(model).in_plane
    return theory_named(in_plane)


def theory_of(function):
    """The theory a characteristic function belongs to."""
    return theory_named(function.in_plane)


def _analysis(model):
    for path in (("equilibrium", "system", "analysis"), ("analysis",)):
        obj = model
        for name in path:
            obj = getattr(obj, name, None)
        if obj is not None:
            return obj
    return model
