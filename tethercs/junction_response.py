"""The exact frequency response with bodies along the cable.

Every input at once: the top body's forces, moments and control, the gusts (on the cable, the
top body and every body along it), the anchor's motion, and each body's own forces and moments
(:func:`tethercs.signals.body_signals`); every output: the top body's and each body's
displacements.

The cable below the top body is carried from the anchor up in an **imbedding**: the
displacements at ``s`` are a linear function of the loads there plus a particular part,
``x = R y + xi``, one column of ``xi`` per forcing (the anchor's motion, a gust component, a
unit load on a body), and the loads at a station below follow from those at ``s`` as
``y(station) = Q y(s) + eta``. Only ratios of the growing waves are carried, so nothing large is
subtracted. A junction (:meth:`tethercs.junctions.Junction.response`,
:meth:`tethercs.coupled_junctions.CoupledJunction.response`) is the physical transfer
``v+ = P v- + F l`` of the state across its body, with the forcing of the loads ``l`` on it:
one more step of the imbedding. At the top the body's end condition is the plain cable's, and
each body's displacement is ``D v- + G l`` with ``v-`` from the imbedding kept at its junction
and a ``(Q, eta)`` started there.

Paper's theory: the state is ``v = (y, y')``, ``x = y``, ``y = y'`` (1x1 blocks); each piece
of cable between two bodies is a line of its own on :class:`tethercs.frequency._Engine` (its
sections per band of ``|s|`` meeting the tolerance), entering the imbedding through its port
quantities: with ``u0 = (1, 0)``, ``u1 = (0, 1)`` and the gust's particular solution ``y_p``
started at its foot, ``kappa = u0/u1``, ``rho0 = u0' - W u0``, ``chi = y_p/u1``,
``rho = y_p' - W y_p`` at its top and ``a = rho0/u1 + W kappa``,

    R <- (kappa R + 1)/den,    den = a R + W,
    xi <- (-rho0 xi + rho0 R chi g - (kappa R + 1) rho g)/den,
    Q <- Q/(u1 den),           eta <- eta - Q u1 (a xi + (rho/u1 + W chi) g),

the products of growing and decaying factors cancelled by hand (``kappa W - a = -rho0/u1``).
The curvature-coupled theory: :mod:`tethercs.coupled_junction_response`.
"""

from __future__ import annotations

import numpy as np

from .frequency import ExactTransfer, _Engine, _outputs, _solve, check_finite
from .junctions import junctions_of, pieces_of, section_counts
from .signals import _signal_indices, body_signals
from .validation import check_order, check_segments, check_tolerance

__all__ = ["junction_transfer", "BodyTransfer", "junction_loads"]

def junction_loads(junctions, gusts, forced, own=True):
    """Each junction's loads (3, c) per forcing column.

    The columns: ``gusts`` gust components, the anchor's motion, then (with ``own``) a unit
    load in each of the three rows of every junction in turn. A junction's gust columns hold
    the gust's loads on its body (when ``forced``).
    """
    c = gusts + 1 + (3 * len(junctions) if own else 0)
    out = []
    for k, junction in enumerate(junctions):
        loads = np.zeros((3, c))
        if forced:
            loads[:, :gusts] = junction.gust_loads()
        if own:
            loads[:, gusts + 1 + 3 * k:gusts + 4 + 3 * k] = np.eye(3)
        out.append(loads)
    return out


class BodyTransfer(ExactTransfer):
    """An exact transfer with bodies along the cable: the top body's signals and each body's
    (:func:`tethercs.signals.body_signals`), in the order asked for. A theory's subclass solves
    the cable (:meth:`_solve`).

    Parameters
    ----------
    engine
        The theory's cable with junctions (``solve``, ``junctions``, ``gust_count``).
    plane_model : PlaneModel
    full : PlaneSignals
        The top body's signals on the theory's coordinates.
    body_in, body_out : list
        :func:`tethercs.signals.body_signals`.
    inputs, outputs : str or sequence of str or None
        The signals asked for (None: the top body's, then the bodies').
    name : str
    """

    def __init__(self, engine, plane_model, full, body_in, body_out, inputs, outputs, name):
        self._engine, self._plane_model = engine, plane_model
        self._parts = (full, body_in, body_out)
        self.plane, self.name = plane_model.plane, name
        nt_in, nt_out = len(full.inputs), len(full.outputs)
        in_all = list(full.inputs) + [s for s, _, _ in body_in]
        out_all = list(full.outputs) + [s for s, _, _ in body_out]
        ins = _signal_indices(inputs, [s.name for s in in_all], "inputs", self.plane)
        outs = _signal_indices(outputs, [s.name for s in out_all], "outputs", self.plane)
        self.inputs = tuple(in_all[i] for i in ins)
        self.outputs = tuple(out_all[i] for i in outs)
        self.input_labels = [s.name for s in self.inputs]
        self.output_labels = [s.name for s in self.outputs]
        self.ninputs, self.noutputs = len(self.inputs), len(self.outputs)
        self._M, self._C, self._K = self._body_matrices(plane_model)
        self._T0 = float(plane_model.tension_top)
        self._columns(full, body_in, ins, nt_in)
        top_out = [i for i in outs if i < nt_out]
        self._body_rows = [body_out[i - nt_out][1:] for i in outs if i >= nt_out]
        self._stations = sorted({k for k, _ in self._body_rows})
        direct = np.zeros((len(top_out), len(ins)))
        for c, i in enumerate(ins):
            if i < nt_in:
                direct[:, c] = full.output_input[top_out, i]
        self._view = _TopOutputs(full.output_state[:, top_out, :], full.output_slope[top_out],
                                 direct)
        natural = top_out + [i for i in outs if i >= nt_out]
        self._row_order = [natural.index(i) for i in outs]

    def _columns(self, full, body_in, ins, nt_in):
        """Per input asked: its forcing columns (gusts, anchor, the bodies' loads) and the
        top body's load."""
        junctions, gusts = self._engine.junctions, full.gust.shape[0]
        self._loading = np.zeros((gusts + 1 + 3 * len(junctions), len(ins)))
        self._body_load = np.zeros((full.body_load.shape[0], len(ins)))
        for c, i in enumerate(ins):
            if i < nt_in:
                self._loading[:gusts, c] = full.gust[:, i]
                self._loading[gusts, c] = full.anchor[i]
                self._body_load[:, c] = full.body_load[:, i]
            else:
                _, k, row = body_in[i - nt_in]
                self._loading[gusts + 1 + 3 * k + row, c] = 1.0
        self._forced = bool(np.any(self._loading[:gusts]))
        self._loads = junction_loads(junctions, gusts, self._forced)

    def select(self, inputs=None, outputs=None):
        """The transfer matrix from some inputs to some outputs (sharing the caches)."""
        inputs = self.input_labels if inputs is None else inputs
        outputs = self.output_labels if outputs is None else outputs
        _signal_indices(inputs, self.input_labels, "inputs", self.plane)
        _signal_indices(outputs, self.output_labels, "outputs", self.plane)
        return type(self)(self._engine, self._plane_model, *self._parts, inputs, outputs,
                          self.name)

    def _solve(self, s):
        """``(q, slope_anchor, slope_top, bodies)`` per input: the top body's coordinates,
        the cable's slopes at its ends, and each wanted body's displacement (P, 3, n_in)."""
        raise NotImplementedError

    def _evaluate(self, s):
        q, slope_anchor, slope_top, bodies = self._solve(s)
        rows = [_outputs(self._view, s, q, slope_anchor, slope_top)]
        for k, weights in self._body_rows:
            rows.append(np.einsum("i,nij->nj", weights, bodies[k])[:, None, :])
        return check_finite(np.concatenate(rows, axis=1), s)[:, self._row_order, :]


class _TopOutputs:
    """The top body's output maps on the inputs asked for (zero for the bodies' inputs)."""

    def __init__(self, output_state, output_slope, output_input):
        self.output_state, self.output_slope = output_state, output_slope
        self.output_input = output_input


# ---------------------------------------------------------------------------------------------
# The paper's theory
# ---------------------------------------------------------------------------------------------

class PieceCable:
    """The paper's cable with bodies along it: each piece on its own port engine, the
    junctions between (the module docstring's imbedding, 1x1).

    Parameters
    ----------
    line : tethercs.linear.CableLine
    tolerance, segments, order
        As :class:`tethercs.frequency._Engine` (``segments`` shared among the pieces).
    """

    def __init__(self, line, tolerance, segments, order):
        pieces = pieces_of(line)
        counts = (section_counts([p.length for p in pieces], segments) if segments
                  else [None] * len(pieces))
        self.engines = [_Engine(p, line.tension_top, tolerance, n, order)
                        for p, n in zip(pieces, counts)]
        self.junctions = junctions_of(line)
        self.tolerance = tolerance
        self.tension_top = float(line.tension_top)

    @property
    def estimated_error(self):
        return max(e.estimated_error for e in self.engines)

    def solve(self, sigma, forced, loads, stations):
        """``(R, xi, Q, eta, at)``: the imbedding at the top (R, Q of shape (P,), xi, eta
        (P, c)) and per station ``(R_k, xi_k, Q_k, eta_k, D_k, G_k)``."""
        P, c = sigma.size, loads[0].shape[1]
        R = np.zeros(P, complex)
        xi = np.zeros((P, c), complex)
        gusts = self.engines[0].gust_count
        xi[:, gusts] = 1.0  # the anchor's unit displacement
        carried = [(np.ones(P, complex), np.zeros((P, c), complex))]
        kept = {}
        for k, engine in enumerate(self.engines):
            R, xi, carried = _through_piece(engine, sigma, forced, R, xi, carried)
            if k == len(self.junctions):
                break
            Pj, Fj, D, G = self.junctions[k].response(sigma, loads[k])
            if k in stations:
                kept[k] = (R, xi, len(carried), D, G)
                carried.append((np.ones(P, complex), np.zeros((P, c), complex)))
            R, xi, carried = _through_junction(Pj, Fj, R, xi, carried)
        at = [kept[k][:2] + carried[kept[k][2]] + kept[k][3:] for k in stations]
        return R, xi, *carried[0], at


def _through_piece(engine, sigma, forced, R, xi, carried):
    """The imbedding carried up a piece by its port quantities (the module docstring)."""
    W, rho0, rho, inv_u1, kappa, chi = engine.port_values(sigma, forced)
    gust_rho, gust_chi = (np.zeros(xi.shape, complex) for _ in range(2))
    gust_rho[:, :rho.shape[1]], gust_chi[:, :chi.shape[1]] = rho, chi
    a = rho0 * inv_u1 + W * kappa
    den = a * R + W
    up = kappa * R + 1.0
    r = R[:, None]
    new_xi = (-rho0[:, None] * xi + rho0[:, None] * r * gust_chi
              - up[:, None] * gust_rho) / den[:, None]
    scale = inv_u1 / den
    offset = -(a[:, None] * xi + gust_rho * inv_u1[:, None] + W[:, None] * gust_chi) \
        / den[:, None]
    carried = [(Q * scale, eta + Q[:, None] * offset) for Q, eta in carried]
    return up / den, new_xi, carried


def _through_junction(P, F, R, xi, carried):
    """The imbedding across a junction ``v+ = P v- + F l`` (1x1 blocks)."""
    den = P[:, 1, 0] * R + P[:, 1, 1]
    g = P[:, 1, 0, None] * xi + F[:, 1]
    R = (P[:, 0, 0] * R + P[:, 0, 1]) / den
    xi = P[:, 0, 0, None] * xi + F[:, 0] - R[:, None] * g
    out = []
    for Q, eta in carried:
        Q = Q / den
        out.append((Q, eta - Q[:, None] * g))
    return R, xi, out


class PaperBodyTransfer(BodyTransfer):
    """The paper's theory's exact transfer with bodies along the cable (:class:`PieceCable`)."""

    def _solve(self, s):
        L = self._loading
        R, xi, Q, eta, at = self._engine.solve(s, self._forced, self._loads, self._stations)
        W = 1.0 / R  # y'(L)/y(L) of a fixed anchor, the cable's dynamic stiffness / T0
        top = -W[:, None] * (xi @ L)  # the slope residual: y'(L) = W y(L) + top
        x = s[:, None, None]
        A = (self._M * x + self._C) * x + self._K + 0j
        A[:, 0, 0] += self._T0 * W
        rhs = np.broadcast_to(self._body_load.astype(complex), (s.size,)
                              + self._body_load.shape).copy()
        rhs[:, 0, :] -= self._T0 * top
        q = _solve(A, rhs, s)
        slope_top = W[:, None] * q[:, 0, :] + top
        slope_anchor = Q[:, None] * slope_top + eta @ L
        bodies = {}
        for k, (Rk, xik, Qk, etak, D, G) in zip(self._stations, at):
            slope = Qk[:, None] * slope_top + etak @ L  # y'- per input
            v = np.stack([Rk[:, None] * slope + xik @ L, slope], axis=1)
            bodies[k] = D @ v + G @ L
        return q, slope_anchor, slope_top, bodies


def junction_transfer(model, plane, inputs, outputs, tolerance, segments, order, name,
                      theory=None):
    """The paper's theory's exact transfer of a plane with bodies along the cable: every
    input and output of the top body and of each body
    (:func:`tethercs.signals.body_signals`)."""
    pm = model.plane(plane)
    line = pm.cable
    body_in, body_out = body_signals(line.equilibrium.system, line.equilibrium.bodies, plane)
    engine = PieceCable(line, check_tolerance(tolerance), check_segments(segments),
                        check_order(order))
    return PaperBodyTransfer(engine, pm, model.signals(plane), body_in, body_out, inputs,
                             outputs, name)


def body_signals_of(model, plane):
    """:func:`tethercs.signals.body_signals` of a linear model's plane."""
    line = model.plane(plane).cable
    return body_signals(line.equilibrium.system, line.equilibrium.bodies, plane)
