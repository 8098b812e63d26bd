"""The interface every in-plane cable theory implements.

A theory is the cable's side of one plane: the chain of sections and its top state, the body
coordinates and matrices it terminates with, and from those the characteristic function, the
exact transfer, the batch evaluation of sweeps and the lumped reduction. The analyses
(:mod:`tethercs.exact`, :mod:`tethercs.frequency`, :mod:`tethercs.lumped`,
:mod:`tethercs.sweep`, :mod:`tethercs.roots`) hold a theory and call these methods; none of
them asks which theory it holds.
"""

from __future__ import annotations

import abc

import numpy as np

__all__ = ["CableTheory", "FunctionBatch", "has_bodies"]


def has_bodies(plane_model):
    """Whether a plane model's cable has bodies along it (junctions in its chain)."""
    return bool(getattr(getattr(plane_model.cable, "equilibrium", None), "bodies", ()))


class FunctionBatch:
    """A batch evaluated row by row, each with its model's own characteristic function: for
    models whose chains the vectorised batches cannot stack (bodies along the cable)."""

    def __init__(self, theory, plane_models, segments, order):
        unique = {id(pm): pm for pm in plane_models}
        functions = {key: theory.function(pm, segments, order) for key, pm in unique.items()}
        self.functions = [functions[id(pm)] for pm in plane_models]

    def log_derivative(self, z, rows):
        """chi'/chi at z[i] for the models ``rows`` [s/rad]."""
        return np.array([self.functions[r].log_derivative_at(complex(x))
                         for x, r in zip(np.atleast_1d(z), np.atleast_1d(rows))], complex)


class CableTheory(abc.ABC):
    """One cable theory of one plane.

    Attributes
    ----------
    name : str
        The value of ``analysis.in_plane`` that selects it.
    label : str
        How summaries name it.
    """

    name: str = ""
    label: str = ""
    summary: str = ""  # the report's one-sentence statement of the theory
    note: str = ""  # the report's note on where it is used (HTML), if any
    lumped_label: str = ""  # how the statespace command names its lumped model, if specially
    figure_label: str = ""  # how figure titles (the maps) name it, if at all

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}>"

    @abc.abstractmethod
    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        """The characteristic function of a plane model on ``segments`` sections.

        Returns
        -------
        tethercs.exact.CharacteristicFunction
            Or an object with its interface (``evaluate``, ``log_derivative_at``,
            ``newton_step``, ``resized``, ``from_top_state``, ``chain``).
        """

    def next_segments(self, n, error, tolerance, order):
        """The section count the accuracy loop tries after ``n`` gave ``error``: twice ``n``."""
        return 2 * n

    @abc.abstractmethod
    def transfer(self, model, plane, inputs, outputs, tolerance, segments, order, name):
        """The exact transfer (an :class:`tethercs.frequency.ExactTransfer`) of a plane."""

    @abc.abstractmethod
    def lumped(self, model, plane, elements, inputs, outputs, name):
        """The lumped ``control.StateSpace`` of a plane on ``elements`` cable elements."""

    @abc.abstractmethod
    def batch(self, plane_models, segments, order):
        """Several plane models' functions for Newton's method in sweeps.

        Returns
        -------
        object
            With ``log_derivative(z, rows)``: chi'/chi of model ``rows[i]`` at ``z[i]``,
            each row's numbers independent of the other rows.
        """

    def search_region(self, region, roots):
        """The region a sweep's certified search around tracked ``roots`` uses, from the
        default region (sized from the paper's body modes)."""
        return region

    def covering_region(self, function, region):
        """The region :func:`tethercs.roots` searches by default for ``function``: the
        default ``region``, widened where this theory's roots may lie beyond it."""
        return region

    # The polynomial form of chi for CasADi (tethercs.design): the chain's coefficients and
    # the body's matrices are the parameters theta, chi(s; theta) a CasADi function.

    @abc.abstractmethod
    def design_dofs(self, plane_model):
        """The body's degrees of freedom in this theory's coordinates."""

    @abc.abstractmethod
    def design_section_size(self):
        """theta entries per cable section."""

    def design_block_size(self, n, dofs, bodies):
        """theta entries of one plane: its chain on n sections, M, C, K and T0 (a theory that
        takes ``bodies`` along the cable in its design adds their entries)."""
        return self.design_section_size() * n + 3 * dofs**2 + 1

    def design_signals(self, model, plane):
        """The plane's named inputs and outputs (:class:`tethercs.linear.PlaneSignals`) on the
        body coordinates of :meth:`design_theta`'s matrices: the plane model's own."""
        return model.signals(plane)

    @abc.abstractmethod
    def design_theta(self, plane_model, n):
        """(chain entries, (M, C, K)) of a plane model on n sections: its part of theta."""

    @abc.abstractmethod
    def design_chi(self, plane, plane_model, n, dofs, ring):
        """(squarings per section, CasADi function (re, im, theta) -> (Re chi, Im chi)) on n
        sections, the squarings chosen for the points ``ring``."""
