"""Longitudinal transfer matrix of the curvature-coupled in-plane model, for loads on the body.

With the coupled model the body keeps three in-plane degrees of freedom; ordered here as
q = (zeta_A, theta, u_A) so that the paper's coordinates come first,

    (M3 s^2 + C3 s + K3 + E Kc(s) E^T) q = J3^T f_ext u,

where Kc is the cable's 2x2 dynamic stiffness on (zeta_A, u_A)
(:meth:`tethercs.coupled.CoupledCharacteristicFunction.cable_stiffness`) and f_ext the 6-DOF load
per unit input. The outputs are read off q as in the paper's theory (the tension perturbation
at A from the body's momentum balance along the cable). Inputs that load the cable itself
(gusts, anchor motion) and outputs that need the cable's slope are not available yet: they
need the forced solutions of the 4-state chain.
"""

from __future__ import annotations

import numpy as np

from .coupled import coupled_basis, coupled_body_matrices
from .errors import CaseError
from .frequency import ExactTransfer, _solve
from .linear import plane_signals

__all__ = ["COUPLED_INPUTS", "COUPLED_OUTPUTS", "coupled_transfer", "CoupledTransfer"]

COUPLED_INPUTS = ("F_x", "F_z", "M_y")
COUPLED_OUTPUTS = ("x_cm", "z_cm", "theta", "q", "zeta_A", "tension_A")
_ORDER = [0, 2, 1]  # (zeta_A, u_A, theta) of tethercs.coupled -> (zeta_A, theta, u_A)


def coupled_transfer(lin, function, inputs=None, outputs=None, name="tethercs_longitudinal"):
    """The coupled model's transfer matrix from body loads to body outputs.

    Parameters
    ----------
    lin : LinearModel
    function : CoupledCharacteristicFunction
        Gives the cable's dynamic stiffness (its sections set the accuracy).
    inputs, outputs : str or sequence of str, optional
        Among :data:`COUPLED_INPUTS` and :data:`COUPLED_OUTPUTS` (default all of them).
    name : str

    Returns
    -------
    CoupledTransfer
        An ExactTransfer: callable on complex s, with ``frequency_response``.
    """
    inputs = COUPLED_INPUTS if inputs is None else inputs
    outputs = COUPLED_OUTPUTS if outputs is None else outputs
    basis = coupled_basis(lin.longitudinal)[:, _ORDER]
    signals = plane_signals(lin, "longitudinal", basis).select(inputs, outputs)
    for kind, chosen, allowed in (("inputs", signals.input_names, COUPLED_INPUTS),
                                  ("outputs", signals.output_names, COUPLED_OUTPUTS)):
        extra = [n for n in chosen if n not in allowed]
        if extra:
            raise CaseError(kind, extra, "with analysis.in_plane = 'coupled', so far one of "
                            + ", ".join(allowed) + " (the others need the coupled cable's "
                            "forced solutions)")
    return CoupledTransfer(function, lin.longitudinal, signals, name)


class CoupledTransfer(ExactTransfer):
    """The longitudinal transfer matrix of the coupled model (body loads and outputs)."""

    def __init__(self, function, plane_model, signals, name):
        super().__init__(None, plane_model, signals, name)
        self._function = function
        self._M, self._C, self._K = (np.asarray(a, float)[np.ix_(_ORDER, _ORDER)]
                                     for a in coupled_body_matrices(plane_model))

    @property
    def estimated_error(self):
        return self._function.convergence.estimated_error

    @property
    def tolerance(self):
        return self._function.convergence.tolerance

    def select(self, inputs=None, outputs=None):
        return CoupledTransfer(self._function, self._plane_model,
                               self._signals.select(inputs, outputs), self.name)

    def cable_port(self, s):
        raise CaseError("cable_port", "coupled", "the paper's in-plane theory (its port "
                        "functions are those of the 2x2 chain)")

    def _evaluate(self, s):
        sig = self._signals
        x = s[:, None, None]
        A = (self._M * x + self._C) * x + self._K + 0j
        stiffness = self._function.cable_stiffness(s)  # on (zeta_A, u_A): rows/columns 0, 2
        for i, row in enumerate((0, 2)):
            for j, col in enumerate((0, 2)):
                A[:, row, col] += stiffness[:, i, j]
        rhs = np.broadcast_to(sig.body_load.astype(complex), (s.size,) + sig.body_load.shape)
        q = _solve(A, rhs.copy(), s)
        O0, O1, O2 = sig.output_state
        return ((O2 * x + O1) * x + O0) @ q + sig.output_input
