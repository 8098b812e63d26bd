"""The curvature-coupled in-plane cable theory (``analysis.in_plane = "coupled"``).

Normal and tangential motion and the tension perturbation on the curved cable
(:mod:`tethercs.coupled`), the body in ``(zeta_A, u_A, theta)``; the exact transfer by
:mod:`tethercs.coupled_response`, the lumped model the linearised nonlinear one.
"""

from __future__ import annotations

import numpy as np

from .base import CableTheory

__all__ = ["CoupledTheory", "CoupledBatch"]


class CoupledTheory(CableTheory):
    """The curvature-coupled theory of the longitudinal plane."""

    name = "coupled"
    label = "curvature-coupled cable"
    summary = ("curvature-coupled: the tangential motion and the tension perturbation on the "
               "curved cable, docs/theory/coupled")
    note = ("<p>The case asks for the curvature-coupled in-plane model "
            "(<code>analysis.in_plane = \"coupled\"</code>): the longitudinal roots, "
            "responses and maps use it; the lateral plane has no curvature coupling and uses "
            "the paper's theory, which is exact there.</p>")
    lumped_label = "curvature-coupled: the linearised lumped-mass model, stiff links"

    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        from ..coupled import CoupledCharacteristicFunction

        return CoupledCharacteristicFunction(plane_model, segments, order, convergence,
                                             time_scale)

    def next_segments(self, n, error, tolerance, order):
        """The count the error's ``n^-order`` law puts at the tolerance (see
        :func:`tethercs.coupled._more_segments`): sections cost in proportion, and the coupled
        model is often just short of the tolerance at a power of 2."""
        from ..coupled import _more_segments

        return _more_segments(n, error, tolerance, order)

    def transfer(self, model, plane, inputs, outputs, tolerance, segments, order, name):
        from ..coupled_response import coupled_transfer

        return coupled_transfer(model, inputs, outputs, name, tolerance=tolerance,
                                segments=segments, order=order)

    def lumped(self, model, plane, elements, inputs, outputs, name):
        from ..lumped import _coupled_lumped

        return _coupled_lumped(model.equilibrium.system, elements, inputs, outputs, name)

    def batch(self, plane_models, segments, order):
        return CoupledBatch(plane_models, segments, order)

    def search_region(self, region, roots):
        """The paper's default region widened around ``roots``: the coupled model's roots can
        lie beyond the region sized from the paper's body modes."""
        from ..roots import widened_region

        return widened_region(region, roots)

    def covering_region(self, function, region):
        """The default region widened to hold the roots the paper's certified roots seed (on
        a strongly curved cable an unstable pitch mode can grow twice as fast)."""
        from ..roots import paper_seeded_region

        return paper_seeded_region(function, region)

    def design_dofs(self, plane_model):
        return 3  # (zeta_A, u_A, theta)

    def design_section_size(self):
        from ..design import _COUPLED_ENTRIES

        return _COUPLED_ENTRIES + 1

    def design_theta(self, plane_model, n):
        from ..coupled import coupled_body_matrices
        from ..design import _coupled_chain_theta

        return _coupled_chain_theta(plane_model.cable, n), coupled_body_matrices(plane_model)

    def design_chi(self, plane, plane_model, n, dofs, ring):
        from .. import coupled_polynomial
        from ..coupled import CoupledChain
        from ..design import _coupled_chi_function

        chain = CoupledChain.from_line(plane_model.cable, n, 4)
        squarings = coupled_polynomial.squarings_for(chain, ring)
        return squarings, _coupled_chi_function(plane, n, max(squarings))


class CoupledBatch:
    """The curvature-coupled characteristic functions of several longitudinal plane models.

    Same interface as :class:`~tethercs.theories.paper.PaperBatch`. Each row is evaluated at
    its own point by
    :meth:`tethercs.coupled.CoupledCharacteristicFunction.log_derivative_at`, one call per
    row: the coupled chain chooses its Taylor degree and squarings from the largest ``|s|`` of
    a call, so evaluating the rows together would make a point's rounding depend on the other
    points of its chunk. The rows are the candidates of a chunk's lines (a few), and each call
    is vectorised over the cable sections.
    """

    def __init__(self, plane_models, segments, order):
        from ..coupled import CoupledCharacteristicFunction

        unique = {id(pm): CoupledCharacteristicFunction(pm, segments, order)
                  for pm in plane_models}  # candidates share their line's function
        self.functions = [unique[id(pm)] for pm in plane_models]

    def log_derivative(self, z, rows):
        """chi'/chi at z[i] for the models ``rows`` [s/rad]."""
        return np.array([self.functions[r].log_derivative_at(x)
                         for r, x in zip(rows.tolist(), z.tolist())], dtype=complex)
