"""DeLaurier's first-order cable theory (``analysis.in_plane = "delaurier"``).

The cable's normal displacement y and slope from the anchor (:mod:`tethercs.cable`),
terminated by the body's plane matrices (:mod:`tethercs.exact`); the lateral plane always uses
it. The exact transfer is :mod:`tethercs.frequency`'s engine, the lumped model
:mod:`tethercs.lumped`'s string of masses.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .base import CableTheory

__all__ = ["PaperTheory", "PaperBatch"]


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
        return PaperBatch(plane_models, segments, order)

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


class PaperBatch:
    """The characteristic functions of several plane models, evaluated in one call.

    Row i holds the cable chain (``segments`` sections of the given Magnus order) and the body
    matrices of plane model i; :meth:`log_derivative` evaluates chi'/chi of every row at its own
    point, exactly as :class:`tethercs.exact.CharacteristicFunction` does for one model.
    """

    def __init__(self, plane_models, segments, order):
        from ..cable import discretize

        unique = {id(pm): pm for pm in plane_models}  # candidates share their line's model
        chains = {key: discretize(pm.cable, segments, order) for key, pm in unique.items()}
        each = [chains[id(pm)] for pm in plane_models]
        self.order = order
        self.arrays = {f.name: np.stack([getattr(c, f.name) for c in each])
                       for f in dataclasses.fields(each[0]) if f.name != "order"}
        self.M, self.C, self.K = (np.stack([np.asarray(getattr(pm, a), float)
                                            for pm in plane_models]) for a in "MCK")
        self.T0 = np.array([pm.tension_top for pm in plane_models])

    def log_derivative(self, z, rows):
        """chi'/chi at z[i] for the models ``rows`` [s/rad]."""
        from ..cable import CableChain
        from ..exact import body_determinants

        # a chain whose arrays have one row per model: each row meets its own point of z
        chain = CableChain(**{k: v[rows] for k, v in self.arrays.items()}, order=self.order)
        y, yp, dy, dyp, _ = chain._top_state_wide(z)
        stacks = (np.moveaxis(a[rows], 0, -1) for a in (self.M, self.C, self.K))  # [i][j] rows
        det, ddet, minor, dminor = body_determinants(*stacks, z)
        T0 = self.T0[rows]
        value = y * det + T0 * yp * minor
        dvalue = dy * det + y * ddet + T0 * (dyp * minor + yp * dminor)
        with np.errstate(divide="ignore", invalid="ignore"):
            return dvalue / value
