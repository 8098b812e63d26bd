"""The curvature-coupled in-plane cable theory (``analysis.in_plane = "coupled"``).

Normal and tangential motion and the tension perturbation on the curved cable, the body in
``(zeta_A, u_A, theta)``: the chain and characteristic function are :mod:`tethercs.coupled`'s,
the exact transfer :mod:`tethercs.coupled_response`'s. This module owns the theory's binding
(:class:`CoupledTheory`), its batch evaluation for sweeps (:class:`CoupledBatch`), its chi as a
CasADi function for design (:func:`chi_function`) and its lumped model (:func:`lumped`, the
linearised nonlinear lumped-mass model).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import coupled_polynomial
from ..coupled import (PAIRS, CoupledChain, CoupledCharacteristicFunction, _more_segments,
                       coupled_basis, coupled_body_matrices)
from ..coupled_junction_response import coupled_junction_transfer
from ..coupled_junctions import CoupledJunctionFunction, coupled_design_pieces
from ..junctions import POLYNOMIAL_DEGREE
from ..linear import plane_signals
from ..coupled_polynomial import EXPONENT_PATTERN
from ..coupled_response import coupled_transfer
from ..errors import TethercsError
from ..nonlinear import NonlinearModel
from ..realpair import RealPair
from ..regions import paper_seeded_region, widened_region
from ..signals import (INPUT_SIGNALS, NONLINEAR_INPUTS, NONLINEAR_OUTPUTS, OUTPUT_SIGNALS,
                       _signal_indices, _system_name)
from .base import CableTheory, FunctionBatch, has_bodies

__all__ = ["CoupledTheory", "CoupledBatch", "lumped", "chain_theta", "chi_function"]


_PAPER_FIRST = [0, 2, 1]  # (zeta_A, u_A, theta) <-> (zeta_A, theta, u_A), its own inverse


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
    figure_label = "coupled"

    def function(self, plane_model, segments, order, convergence=None, time_scale=None):
        if getattr(plane_model.cable.equilibrium, "bodies", ()):  # junctions in the chain
            return CoupledJunctionFunction(plane_model, segments, order, convergence,
                                           time_scale)
        return CoupledCharacteristicFunction(plane_model, segments, order, convergence,
                                             time_scale)

    def next_segments(self, n, error, tolerance, order):
        """The count the error's ``n^-order`` law puts at the tolerance (see
        :func:`tethercs.coupled._more_segments`): sections cost in proportion, and the coupled
        model is often just short of the tolerance at a power of 2."""
        return _more_segments(n, error, tolerance, order)

    def transfer(self, model, plane, inputs, outputs, tolerance, segments, order, name):
        if model.equilibrium.system.cable.bodies:  # junctions in the imbedding
            return coupled_junction_transfer(model, inputs, outputs, name,
                                             tolerance=tolerance, segments=segments,
                                             order=order)
        return coupled_transfer(model, inputs, outputs, name, tolerance=tolerance,
                                segments=segments, order=order)

    def lumped(self, model, plane, elements, inputs, outputs, name):
        # a point body is a node of the lumped chain, a rigid one a 6-DOF body between links
        return lumped(model.equilibrium.system, elements, inputs, outputs, name)

    def batch(self, plane_models, segments, order):
        if any(has_bodies(pm) for pm in plane_models):
            return FunctionBatch(self, plane_models, segments, order)
        return CoupledBatch(plane_models, segments, order)

    def search_region(self, region, roots):
        """The paper's default region widened around ``roots``: the coupled model's roots can
        lie beyond the region sized from the paper's body modes."""
        return widened_region(region, roots)

    def covering_region(self, function, region):
        """The default region widened to hold the roots the paper's certified roots seed (on
        a strongly curved cable an unstable pitch mode can grow twice as fast)."""
        system = function.model.cable.equilibrium.system
        if any(b.is_rigid for b in system.cable.bodies):  # the paper has no such junction
            return region
        return paper_seeded_region(function, region)

    def design_dofs(self, plane_model):
        return 3  # (zeta_A, u_A, theta)

    def design_section_size(self):
        return exponent_entries() + 1

    def design_block_size(self, n, dofs, bodies):
        # each piece of cable between the bodies on n sections, each body's transfer
        return (self.design_section_size() * n * (bodies + 1) + _JUNCTION_SIZE * bodies
                + 3 * dofs**2 + 1)

    def design_signals(self, model, plane):
        # the coordinate outputs are numbered as the paper's (zeta_A, theta, then u_A): the
        # maps are formed so and put back in the order of coupled_body_matrices
        sig = plane_signals(model, plane, coupled_basis(model.plane(plane))[:, _PAPER_FIRST],
                            tangential=True)
        return dataclasses.replace(sig, body_load=sig.body_load[_PAPER_FIRST],
                                   output_state=sig.output_state[:, :, _PAPER_FIRST],
                                   winch_load=sig.winch_load[:, _PAPER_FIRST])

    def design_theta(self, plane_model, n):
        matrices = coupled_body_matrices(plane_model)
        if has_bodies(plane_model):
            chains, polynomials = coupled_design_pieces(plane_model.cable, n)
            return ([x for chain in chains for x in _chain_entries(chain)]
                    + [float(x) for P in polynomials for x in P.ravel()]), matrices
        return chain_theta(plane_model.cable, n), matrices

    def design_chi(self, plane, plane_model, n, dofs, ring):
        if has_bodies(plane_model):
            chains, junctions = coupled_design_pieces(plane_model.cable, n)
            squarings = [k for c in chains for k in coupled_polynomial.squarings_for(c, ring)]
            return squarings, chi_function(plane, n, max(squarings), len(junctions))
        chain = CoupledChain.from_line(plane_model.cable, n, 4)
        squarings = coupled_polynomial.squarings_for(chain, ring)
        return squarings, chi_function(plane, n, max(squarings))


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
        unique = {id(pm): CoupledCharacteristicFunction(pm, segments, order)
                  for pm in plane_models}  # candidates share their line's function
        self.functions = [unique[id(pm)] for pm in plane_models]

    def log_derivative(self, z, rows):
        """chi'/chi at z[i] for the models ``rows`` [s/rad]."""
        return np.array([self.functions[r].log_derivative_at(x)
                         for r, x in zip(rows.tolist(), z.tolist())], dtype=complex)


# The polynomial form of chi for CasADi (tethercs.design)

def exponent_entries():
    """Per section of the coupled chain: the possibly non-zero exponent entries (theta carries
    them, then the log factor, like the paper's half_trace: chi leaves out that positive
    constant)."""
    return sum(len(p) for p in EXPONENT_PATTERN)


def chain_theta(line, n):
    """The coupled chain's exponent entries, entry by entry over the sections (the layout
    :func:`chi_function` reads), then the log factors."""
    return _chain_entries(CoupledChain.from_line(line, n, 4))


def _chain_entries(chain):
    return (coupled_polynomial.exponent_entries(chain).T.ravel().tolist()
            + chain.log_factor.tolist())


def chi_function(plane, n, halvings, bodies=0):
    """CasADi function (re, im, theta_plane) -> (Re chi, Im chi) of the coupled in-plane model.

    One section of :func:`tethercs.coupled_polynomial.polynomial_top_state` (the 4x4
    exponential's minors applied to the exterior product) is a small CasADi function folded over
    the n sections; the body's 3x3 determinants terminate it. With ``bodies`` point bodies
    along the cable, each of the ``bodies + 1`` pieces is folded over its own n sections and
    each body's transfer ``P0 + s P1 + s^2 P2`` (its minors) carries the product between them.
    """
    import casadi as ca

    m = exponent_entries()
    c, state = ca.SX.sym("c", m), ca.SX.sym("state", 12)
    xr, xi = ca.SX.sym("xr"), ca.SX.sym("xi")
    x = RealPair(xr, xi)
    p = [RealPair(state[2 * k], state[2 * k + 1]) for k in range(6)]
    out = coupled_polynomial.polynomial_section(
        coupled_polynomial.exponent_matrices([c[i] for i in range(m)]), x, x * x, p, halvings)
    section = ca.Function("section", [state, c, xr, xi],
                          [ca.vertcat(*[part for q in out for part in (q.re, q.im)])])
    chain = section.mapaccum("chain", n)

    pieces = bodies + 1
    junctions_at = (m + 1) * n * pieces
    theta = ca.MX.sym("theta", junctions_at + _JUNCTION_SIZE * bodies + 3 * 9 + 1)
    re, im = ca.MX.sym("re"), ca.MX.sym("im")
    s = RealPair(re, im)
    start = np.zeros(12)
    start[2 * PAIRS.index((1, 3))] = 1.0  # the unit beta and unit tau anchor states
    top = ca.DM(start)
    for k in range(pieces):
        first = (m + 1) * n * k
        top = chain(top, ca.reshape(theta[first:first + m * n], n, m).T, ca.repmat(re, 1, n),
                    ca.repmat(im, 1, n))[:, n - 1]
        if k < bodies:
            top = _through_junction(theta, junctions_at + _JUNCTION_SIZE * k, s, top)
    at = junctions_at + _JUNCTION_SIZE * bodies
    mats = []
    for _ in range(3):
        mats.append([[theta[at + 3 * i + j] for j in range(3)] for i in range(3)])
        at += 9
    coefficients = coupled_polynomial.body_coefficients(*mats, theta[at], s)
    value = s * 0.0
    for k, ck in enumerate(coefficients):
        value = value + ck * RealPair(top[2 * k], top[2 * k + 1])
    # Not expanded: with ~3,200 operations per section the scalar graph of 128 sections made
    # building the root finders and the NLP 2 s slower and the solve no faster (measured on
    # DeLaurier's case at 4 m/s).
    return ca.Function(f"chi_{plane}", [re, im, theta], [value.re, value.im])


_JUNCTION_SIZE = (POLYNOMIAL_DEGREE + 1) * 16  # a body's transfer: 4x4 per power of sigma


def _through_junction(theta, at, s, top):
    """The exterior product ``top`` (12 reals) carried by a body's transfer, the 4x4
    coefficients of its powers of sigma at ``theta[at:]`` (Horner's rule)."""
    import casadi as ca

    E = [[None] * 4 for _ in range(4)]
    for k in range(POLYNOMIAL_DEGREE, -1, -1):
        for i in range(4):
            for j in range(4):
                c = theta[at + 16 * k + 4 * i + j]
                E[i][j] = s * 0.0 + c if E[i][j] is None else s * E[i][j] + c
    p = [RealPair(top[2 * k], top[2 * k + 1]) for k in range(6)]
    out = coupled_polynomial.compound_apply(E, p, s * 0.0)
    return ca.vertcat(*[part for q in out for part in (q.re, q.im)])


# The lumped reduction

def lumped(system, elements, inputs, outputs, name):
    """The longitudinal plane of the linearised nonlinear lumped-mass model.

    It carries the coupled physics (normal and tangential motion of each node, the tension
    through the links); inextensibility is the links' stiffness (a stretch of 1e-6 under the
    top tension), so it has fast axial modes besides the slow ones. Each body along the cable
    has its own inputs and outputs (:func:`_body_signal_maps`).
    """
    import control

    nonlinear = NonlinearModel(system, elements)
    full = nonlinear.linearize()
    keep = nonlinear.plane_states("longitudinal")
    A, B, C, D = (np.asarray(m) for m in (full.A, full.B, full.C, full.D))
    top_in = [s.name for s in INPUT_SIGNALS["longitudinal"]]
    top_out = [s.name for s in OUTPUT_SIGNALS["longitudinal"]]
    body_in, body_out = _body_signal_maps(nonlinear)
    B = np.hstack([B[:, [NONLINEAR_INPUTS.index(n) for n in top_in]]]
                  + [column[:, None] for _, column in body_in])
    C = np.vstack([C[[NONLINEAR_OUTPUTS.index(n) for n in top_out]]]
                  + [row[None, :] for _, row in body_out])
    D = np.vstack([D[np.ix_([NONLINEAR_OUTPUTS.index(n) for n in top_out],
                            [NONLINEAR_INPUTS.index(n) for n in top_in])],
                   np.zeros((len(body_out), len(top_in)))])
    D = np.hstack([D, np.zeros((D.shape[0], len(body_in)))])
    names = top_in + [n for n, _ in body_in]
    out_names = top_out + [n for n, _ in body_out]
    i = _signal_indices(inputs, names, "inputs", "longitudinal")
    o = _signal_indices(outputs, out_names, "outputs", "longitudinal")
    keep, states = _positions_then_rates(nonlinear, keep, A)
    if name is None:
        name = f"{system.name or 'tethercs'}_longitudinal_coupled{elements}"
    return control.ss(A[np.ix_(keep, keep)], B[np.ix_(keep, i)], C[np.ix_(o, keep)],
                      D[np.ix_(o, i)], inputs=[names[k] for k in i],
                      outputs=[out_names[k] for k in o], states=states,
                      name=_system_name(name))


def _body_signal_maps(nonlinear):
    """Each body along the cable's in-plane inputs (name, column of B) and outputs (name, row
    of C), named as in the exact response: a point body's force ``F_x``, ``F_z`` in F (whole:
    the coupled theory moves the node both ways) and its displacement ``x_cm``, ``z_cm`` and
    ``zeta`` (along the normal of the statics' kink bisector); a rigid body's ``F_x``, ``F_z``,
    ``M_y`` and ``x_cm``, ``z_cm``, ``theta`` (:func:`tethercs.signals.body_signals`).
    """
    from ..signals import body_signals

    system = nonlinear.system
    loads, slots = nonlinear.body_load_matrix() if system.cable.bodies else (None, {})
    body_in, body_out = body_signals(system, nonlinear.reference.bodies, "longitudinal")
    load_slot, state_slot = (0, 2, 4), (0, 2, 7)  # F_x, F_z, M_y and x, z, theta
    ins = [(signal.name, loads[:, slots[system.cable.bodies[k].name].start + load_slot[row]])
           for signal, k, row in body_in]
    outs = []
    for signal, k, weights in body_out:
        where = nonlinear.body_states(system.cable.bodies[k].name)
        row = np.zeros(nonlinear.nstates)
        for slot, weight in zip(state_slot, weights):
            if weight:
                row[where[slot]] = weight
        outs.append((signal.name, row))
    return ins, outs


def _positions_then_rates(nonlinear, keep, A):
    """The nonlinear model's in-plane states ordered as :func:`tethercs.lumped_ss` orders its
    own (positions, then their rates named ``<position>_dot``), so that
    :func:`tethercs.lumped.static_state` and the reductions read both models alike; checks
    that each rate is its position's derivative in the linearisation."""
    names = nonlinear.state_names
    chosen = [names[k] for k in keep]
    rates_of = nonlinear.position_rates
    positions = [n for n in chosen if n in rates_of]
    rates = [rates_of[n] for n in positions]
    order = [names.index(n) for n in positions + rates]
    if sorted(order) != sorted(keep):
        raise TethercsError(f"unexpected states of the nonlinear model's plane: {chosen}")
    size = len(positions)
    block = A[np.ix_(order[:size], order)]
    if not (np.array_equal(block[:, :size], np.zeros((size, size)))
            and np.array_equal(block[:, size:], np.eye(size))):
        raise TethercsError("the nonlinear model's rates are not its positions' derivatives")
    return order, positions + [f"{n}_dot" for n in positions]
