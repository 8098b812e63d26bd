"""DeLaurier's first-order cable theory (``analysis.in_plane = "delaurier"``).

The cable's normal displacement y and slope from the anchor (:mod:`tethercs.cable`),
terminated by the body's plane matrices (:mod:`tethercs.exact`); the lateral plane always uses
it. The exact transfer is :mod:`tethercs.frequency`'s engine, the lumped model
:mod:`tethercs.lumped`'s string of masses.
"""

from __future__ import annotations

from .base import CableTheory

__all__ = ["PaperTheory"]


class PaperTheory(CableTheory):
    """The paper's theory: first-order cable, body in the plane's 2 (or 1) coordinates."""

    name = "delaurier"
    label = "DeLaurier's cable theory"

    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        from ..exact import CharacteristicFunction

        return CharacteristicFunction(plane_model, segments, order, convergence, time_scale)

    def transfer(self, model, plane, inputs, outputs, tolerance, segments, order, name):
        from ..frequency import paper_transfer

        return paper_transfer(model, plane, inputs, outputs, tolerance, segments, order, name)

    def lumped(self, model, plane, elements, inputs, outputs, name):
        from ..lumped import string_lumped

        return string_lumped(model, plane, elements, inputs, outputs, name)

    def batch(self, plane_models, segments, order):
        from ..sweep import _ChainStack

        return _ChainStack(plane_models, segments, order)
