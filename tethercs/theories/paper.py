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
    summary = ("DeLaurier's first-order theory: no curvature coupling of the tension "
               "perturbation")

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

    def design_dofs(self, plane_model):
        return plane_model.M.shape[0]

    def design_section_size(self):
        from ..design import _CHAIN_FIELDS

        return len(_CHAIN_FIELDS)

    def design_theta(self, plane_model, n):
        from ..design import _paper_chain_theta

        return (_paper_chain_theta(plane_model.cable, n),
                (plane_model.M, plane_model.C, plane_model.K))

    def design_chi(self, plane, plane_model, n, dofs, ring):
        from ..cable import discretize, squarings_for
        from ..design import _chi_function

        squarings = squarings_for(discretize(plane_model.cable, n, 4), ring)
        return squarings, _chi_function(plane, n, dofs, max(squarings))
