"""The exact frequency response of the top body with bodies along the cable (paper's theory).

The cable below the top body, junctions included, presents the dynamic stiffness
``T0 W(sigma)``, ``W = y'(L)/y(L)`` of the anchor solution carried through every body along
the cable (:class:`tethercs.junctions.JunctionChain`): the body's coordinates follow from the
same end condition as without bodies. This gives the transfer from the top body's force and
moment inputs to all its outputs; the cable's slope at the anchor needs the physical anchor
solution (``y'(0) = 1``), which the point junctions' constant factors give (a rigid body's
factor depends on sigma: that output is refused with one). Gusts, which load the cable and the
bodies along it, the moving anchor, and the bodies' own inputs and outputs are not built yet:
they are refused by name.
"""

from __future__ import annotations

import numpy as np

from .errors import CaseError
from .frequency import PaperTransfer

__all__ = ["junction_transfer"]


class _JunctionEngine:
    """The port quantities of :class:`tethercs.frequency._Engine` from the junction chain (no
    gust or anchor terms: their inputs are refused)."""

    def __init__(self, function):
        self.function, self.tolerance = function, function.convergence.tolerance
        self.tension_top = float(function.model.tension_top)
        self.estimated_error = function.convergence.estimated_error
        self._factor = _physical_factor(function.chain.junctions)

    def port_values(self, sigma, with_gust):
        y, yp, _, _, log_scale = self.function.chain.top_state(sigma, derivative=False)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            W = yp / y
            # 1/y(L) for y'(0) = 1; with a rigid junction unknown and unused (its output,
            # cable_angle_anchor, is refused): zero keeps the other outputs finite
            factor = self._factor if np.isfinite(self._factor) else 0.0
            inv_u1 = factor * np.exp(-log_scale) / y
        zero = np.zeros(sigma.shape, complex)
        gust = np.zeros(sigma.shape + (0,), complex)
        return W, zero, gust, inv_u1, zero, gust


def _physical_factor(junctions):
    """The product of the point junctions' constant factors (``T+`` each); NaN with a rigid
    junction, whose factor depends on sigma."""
    factor = 1.0
    for junction in junctions:
        factor *= getattr(junction, "above", float("nan"))
    return factor


_REFUSED_INPUTS = ("gust", "anchor")


def junction_transfer(model, plane, inputs, outputs, tolerance, segments, order, name):
    """The exact transfer of the top body's inputs and outputs with bodies along the cable."""
    from .exact import characteristic

    signals = model.signals(plane)
    allowed = [n for n in signals.input_names if not any(w in n for w in _REFUSED_INPUTS)]
    if inputs is None:
        inputs = allowed
    for name_ in [inputs] if isinstance(inputs, str) else inputs:
        if name_ in signals.input_names and name_ not in allowed:
            raise CaseError("inputs", name_, "with bodies along the cable, one of "
                            + ", ".join(allowed) + " (gusts and the anchor's motion load the "
                            "cable and its bodies: not built yet)")
    selected = signals.select(inputs, outputs)
    f = characteristic(model, plane, tolerance=tolerance, segments=segments, order=order,
                       in_plane="delaurier")
    engine = _JunctionEngine(f)
    if "cable_angle_anchor" in selected.output_names and not np.isfinite(engine._factor):
        raise CaseError("outputs", "cable_angle_anchor", "outputs of the top body: the "
                        "cable's slope at the anchor is not built with a rigid body along it")
    return PaperTransfer(engine, model.plane(plane), selected, name)
