"""DeLaurier's first-order cable theory (``analysis.in_plane = "delaurier"``).

The cable's normal displacement y and slope from the anchor (:mod:`tethercs.cable`),
terminated by the body's plane matrices (:class:`tethercs.exact.CharacteristicFunction`); the
lateral plane always uses it. This module owns the theory's binding (:class:`PaperTheory`), its
batch evaluation for sweeps (:class:`PaperBatch`) and its chi as a CasADi function for design
(:func:`chi_function`); the exact transfer is :mod:`tethercs.frequency`'s engine, the lumped
model :func:`tethercs.string_lumped.string_lumped`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..cable import CableChain, compiled_kernels, discretize, polynomial_section, squarings_for
from ..exact import CharacteristicFunction, body_determinants, cable_chain, combination, terminated
from ..frequency import paper_transfer
from ..junction_response import junction_transfer
from ..junctions import (POLYNOMIAL_DEGREE, design_pieces, paper_transfer_matrix,
                         transfer_polynomial)
from ..realpair import RealPair
from ..string_lumped import string_lumped
from .base import CableTheory, FunctionBatch, has_bodies

__all__ = ["PaperTheory", "PaperBatch", "chain_theta", "chi_function"]

CHAIN_FIELDS = ("alpha2", "alpha1", "alpha0", "beta", "gamma2", "gamma1", "gamma0",
                "half_trace")
_EXPONENT_FIELDS = len(CHAIN_FIELDS) - 1  # all but the trace


class PaperTheory(CableTheory):
    """The paper's theory: first-order cable, body in the plane's 2 (or 1) coordinates."""

    name = "delaurier"
    label = "DeLaurier's cable theory"
    summary = ("DeLaurier's first-order theory: no curvature coupling of the tension "
               "perturbation")

    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        return CharacteristicFunction(plane_model, segments, order, convergence, time_scale)

    def transfer(self, model, plane, inputs, outputs, tolerance, segments, order, name):
        if model.equilibrium.system.cable.bodies:  # the top body's signals, junctions in W
            return junction_transfer(model, plane, inputs, outputs, tolerance, segments, order,
                                     name, self)
        return paper_transfer(model, plane, inputs, outputs, tolerance, segments, order, name)

    def lumped(self, model, plane, elements, inputs, outputs, name):
        # a node at each point body; a rigid one's coordinates laterally (refused in the plane)
        return string_lumped(model, plane, elements, inputs, outputs, name)

    def batch(self, plane_models, segments, order):
        if any(has_bodies(pm) for pm in plane_models):
            return FunctionBatch(self, plane_models, segments, order)
        return PaperBatch(plane_models, segments, order)

    def design_dofs(self, plane_model):
        return plane_model.M.shape[0]

    def design_section_size(self):
        return len(CHAIN_FIELDS)

    def design_block_size(self, n, dofs, bodies):
        # each piece of cable between the bodies on n sections, each body's transfer
        return (len(CHAIN_FIELDS) * n * (bodies + 1) + _JUNCTION_SIZE * bodies
                + 3 * dofs**2 + 1)

    def design_theta(self, plane_model, n):
        matrices = (plane_model.M, plane_model.C, plane_model.K)
        if has_bodies(plane_model):
            return junction_chain_theta(plane_model.cable, n), matrices
        return chain_theta(plane_model.cable, n), matrices

    def design_chi(self, plane, plane_model, n, dofs, ring):
        if has_bodies(plane_model):
            chains, junctions = design_pieces(plane_model.cable, n)
            squarings = [k for chain in chains for k in squarings_for(chain, ring)]
            return squarings, junction_chi_function(plane, n, len(junctions), dofs,
                                                    max(squarings))
        squarings = squarings_for(discretize(plane_model.cable, n, 4), ring)
        return squarings, chi_function(plane, n, dofs, max(squarings))



PAPER = PaperTheory()  # the one instance (THEORIES["delaurier"])

class PaperBatch:
    """The characteristic functions of several plane models, evaluated in one call.

    Row i holds the cable chain (``segments`` sections of the given Magnus order) and the body
    matrices of plane model i; :meth:`log_derivative` evaluates chi'/chi of every row at its own
    point, exactly as :class:`tethercs.exact.CharacteristicFunction` does for one model.
    """

    def __init__(self, plane_models, segments, order):
        unique = {id(pm): pm for pm in plane_models}  # candidates share their line's model
        # the chain kept on the line: a certified search at the same point and section count
        # (a sweep's check) reuses it instead of sampling the equilibrium again
        chains = {key: cable_chain(pm.cable, segments, order) for key, pm in unique.items()}
        each = [chains[id(pm)] for pm in plane_models]
        self.chains = each
        self.order = order
        self.arrays = {f.name: np.stack([getattr(c, f.name) for c in each])
                       for f in dataclasses.fields(each[0]) if f.name != "order"}
        self.M, self.C, self.K = (np.stack([np.asarray(getattr(pm, a), float)
                                            for pm in plane_models]) for a in "MCK")
        self.T0 = np.array([pm.tension_top for pm in plane_models])

    def log_derivative(self, z, rows):
        """chi'/chi at z[i] for the models ``rows`` [s/rad]."""
        kernels = compiled_kernels()
        if kernels is not None:  # each row's chain marched at its own point (compiled)
            tops = [kernels.paper_point(self.chains[r], complex(x))
                    for r, x in zip(np.asarray(rows).tolist(), np.asarray(z).tolist())]
            y, yp, dy, dyp = (np.array(a, dtype=complex) for a in list(zip(*tops))[:4])
        else:
            # a chain whose arrays have one row per model: each row meets its own point of z
            chain = CableChain(**{k: v[rows] for k, v in self.arrays.items()},
                               order=self.order)
            y, yp, dy, dyp, _ = chain._top_state_wide(z)
        stacks = (np.moveaxis(a[rows], 0, -1) for a in (self.M, self.C, self.K))  # [i][j] rows
        det, ddet, minor, dminor = body_determinants(*stacks, z)
        T0 = self.T0[rows]
        c, dc, p, dp = (det, T0 * minor), (ddet, T0 * dminor), (y, yp), (dy, dyp)
        with np.errstate(divide="ignore", invalid="ignore"):  # as CharacteristicFunction
            return (combination(dc, p) + combination(c, dp)) / combination(c, p)


# The polynomial form of chi for CasADi (tethercs.design)

def chain_theta(line, n):
    """The paper's chain coefficients, field by field over the sections (the layout
    :func:`chi_function` reads)."""
    chain = discretize(line, n, 4)
    return [x for name in CHAIN_FIELDS for x in getattr(chain, name)]


class _Section:
    """One section's exponent coefficients as CasADi scalars, shaped like a one-section chain."""

    def __init__(self, c):
        for i, name in enumerate(CHAIN_FIELDS[:_EXPONENT_FIELDS]):
            setattr(self, name, [c[i]])


def chi_function(plane, n, dofs, halvings):
    """CasADi function (re, im, theta_plane) -> (Re chi, Im chi) of one plane's block.

    The section step of :func:`tethercs.cable.polynomial_top_state` becomes one small CasADi
    function, folded over the n sections (``mapaccum``): the Python-level expression is built
    once per section type instead of once per section.
    """
    import casadi as ca

    chain = _section_chain(n, halvings)

    fields = len(CHAIN_FIELDS)
    theta = ca.MX.sym("theta", fields * n + 3 * dofs**2 + 1)
    re, im = ca.MX.sym("re"), ca.MX.sym("im")
    # rows alpha2 ... gamma0, one column each
    coefficients = ca.reshape(theta[:_EXPONENT_FIELDS * n], n, _EXPONENT_FIELDS).T
    states = chain(ca.DM([0.0, 0.0, 1.0, 0.0]), coefficients, ca.repmat(re, 1, n),
                   ca.repmat(im, 1, n))
    top = states[:, n - 1]
    at = fields * n
    mats = []
    for _ in range(3):
        mats.append([[theta[at + i * dofs + j] for j in range(dofs)] for i in range(dofs)])
        at += dofs * dofs
    value = terminated(RealPair(top[0], top[1]), RealPair(top[2], top[3]), *mats, theta[at],
                       RealPair(re, im))
    # Expanded to scalar operations once built: evaluating it in the root finders is then ~4x
    # faster than through the MX graph (measured on benchmarks/bench_design.py).
    return ca.Function(f"chi_{plane}", [re, im, theta], [value.re, value.im]).expand()


def _section_chain(n, halvings):
    """The section step of :func:`tethercs.cable.polynomial_top_state` as one small CasADi
    function, folded over n sections (``mapaccum``): (state, coefficients, re, im) -> states."""
    import casadi as ca

    c, state = ca.SX.sym("c", _EXPONENT_FIELDS), ca.SX.sym("state", 4)
    xr, xi = ca.SX.sym("xr"), ca.SX.sym("xi")
    x = RealPair(xr, xi)
    y, p = polynomial_section(_Section(c), 0, x, x * x, RealPair(state[0], state[1]),
                              RealPair(state[2], state[3]), halvings)
    section = ca.Function("section", [state, c, xr, xi], [ca.vertcat(y.re, y.im, p.re, p.im)])
    return section.mapaccum("chain", n)


# The design with point bodies along the cable

_JUNCTION_SIZE = (POLYNOMIAL_DEGREE + 1) * 4  # a body's transfer: 2x2 per power of sigma


def junction_chain_theta(line, n):
    """Each piece's chain coefficients on n sections (the layout of :func:`chain_theta`),
    then each body's transfer, the 2x2 coefficient of each power of sigma
    (:func:`tethercs.junctions.transfer_polynomial`)."""
    chains, junctions = design_pieces(line, n)
    return ([x for chain in chains for name in CHAIN_FIELDS for x in getattr(chain, name)]
            + [float(x) for j in junctions
               for x in transfer_polynomial(j, paper_transfer_matrix(j), 2).ravel()])


def junction_chi_function(plane, n, bodies, dofs, halvings):
    """:func:`chi_function` through the bodies along the cable: each piece's n sections
    folded as there, each body's transfer ``P(s) = sum_k s^k P_k`` (2x2, entire: a point
    body's ``[[T+, 0], [Z, T-]]``, a rigid body's Cramer determinants) between the pieces."""
    import casadi as ca

    chain = _section_chain(n, halvings)

    fields, pieces = len(CHAIN_FIELDS), bodies + 1
    junction_at = fields * n * pieces
    theta = ca.MX.sym("theta", junction_at + _JUNCTION_SIZE * bodies + 3 * dofs**2 + 1)
    re, im = ca.MX.sym("re"), ca.MX.sym("im")
    s = RealPair(re, im)
    top = ca.DM([0.0, 0.0, 1.0, 0.0])
    for k in range(pieces):
        start = fields * n * k
        coefficients = ca.reshape(theta[start:start + _EXPONENT_FIELDS * n], n,
                                  _EXPONENT_FIELDS).T
        top = chain(top, coefficients, ca.repmat(re, 1, n), ca.repmat(im, 1, n))[:, n - 1]
        y, p = RealPair(top[0], top[1]), RealPair(top[2], top[3])
        if k < bodies:
            y, p = _through_junction(theta, junction_at + _JUNCTION_SIZE * k, s, y, p)
            top = ca.vertcat(y.re, y.im, p.re, p.im)
    at = junction_at + _JUNCTION_SIZE * bodies
    mats = []
    for _ in range(3):
        mats.append([[theta[at + i * dofs + j] for j in range(dofs)] for i in range(dofs)])
        at += dofs * dofs
    value = terminated(y, p, *mats, theta[at], s)
    return ca.Function(f"chi_{plane}_bodies", [re, im, theta], [value.re, value.im]).expand()


def _through_junction(theta, at, s, y, p):
    """(y, y') carried by a body's transfer, its powers' 2x2 coefficients at ``theta[at:]``
    (Horner's rule from the highest power)."""
    rows = [[None, None], [None, None]]
    for k in range(POLYNOMIAL_DEGREE, -1, -1):
        for i in range(2):
            for j in range(2):
                c = theta[at + 4 * k + 2 * i + j]
                rows[i][j] = s * 0.0 + c if rows[i][j] is None else s * rows[i][j] + c
    return rows[0][0] * y + rows[0][1] * p, rows[1][0] * y + rows[1][1] * p
