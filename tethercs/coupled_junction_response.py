"""The curvature-coupled theory's exact frequency response with bodies along the cable.

The imbedding of :mod:`tethercs.coupled_response` (``x = R y + xi`` from the anchor up, the
anchor's loads ``y(0) = Q y(s) + eta``) is carried through the junctions as through any
section: a junction (:meth:`tethercs.coupled_junctions.CoupledJunction.response`) is the
physical transfer ``v+ = P v- + F l``, with the forcing ``F l`` of the loads ``l`` on its body
(its force and moment inputs, and its drag or aerodynamics in a gust), one more propagator with
the blocks ``[[Bxx, Bxy, fx], [Byx, Byy, fy]]``. Every forcing has a column of its own, so one
march gives every input: the gust on the cable and on every body, the anchor's motion, and the
loads on each body.

The top body's end condition is the plain cable's (:class:`CoupledTransfer`). Each body's own
outputs need the cable's state at its junction: ``y- = Q_k y(L) + eta_k`` by a ``(Q, eta)``
started at the junction (as the anchor's is at the anchor), ``x- = R_k y- + xi_k`` by the
imbedding recorded there, and the body's displacement ``D v- + G l``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from .coupled import coupled_basis
from .coupled_junctions import coupled_junctions_of
from .coupled_response import (_CHUNK, _ORDER, _X, _Y, CoupledCable, CoupledTransfer,
                               _augmented_exponents, _propagators, imbedding_step)
from .frequency import _outputs, check_finite
from .junctions import Piece, _normal, section_counts
from .linear import plane_signals
from .signals import Signal, _signal_indices

__all__ = ["JunctionCable", "CoupledBodyTransfer", "coupled_body_signals",
           "coupled_junction_transfer"]

_GUSTS, _ANCHOR = 2, 2  # forcing columns: u_gust, w_gust, the anchor, then the bodies' loads


class JunctionCable(CoupledCable):
    """:class:`CoupledCable` of a line with bodies along it: each piece on its share of the
    sections, the junctions between the pieces.

    Parameters
    ----------
    line : tethercs.linear.CableLine
        The longitudinal line, with bodies along it.
    tolerance, segments, order
        As :class:`CoupledCable` (``segments`` counts the sections of all pieces).
    """

    def __init__(self, line, tolerance, segments=None, order=4):
        super().__init__(line, tolerance, segments, order)
        stations = [0.0] + [b.position for b in line.equilibrium.bodies] + [float(line.length)]
        self.pieces = [Piece(line, a, b) for a, b in zip(stations[:-1], stations[1:])]
        self.junctions = coupled_junctions_of(line)

    def exponents(self, segments):
        """Each piece's augmented Magnus exponents (:meth:`CoupledCable.exponents`)."""
        if segments not in self._exponents:
            counts = section_counts([p.length for p in self.pieces], segments)
            self._exponents[segments] = [_augmented_exponents(p, n, self.order)
                                         for p, n in zip(self.pieces, counts)]
        return self._exponents[segments]

    def _imbedding(self, segments, sigma, forced):
        """The imbedding at the top with the gust and anchor columns (section counts)."""
        loads = junction_loads(self.junctions, forced, own=False)
        R, xi, Q, eta, _ = self.march(segments, sigma, forced, loads, ())
        return R, xi, Q, eta

    def solve(self, sigma, forced, loads, stations):
        """The imbedding at the top and at the junctions ``stations``, per band of ``|s|``.

        Parameters
        ----------
        sigma : complex ndarray, shape (P,)
        forced : bool
            Carry the gusts (on the cable and the bodies).
        loads : list of ndarray, shape (3, c) each
            Per junction, its loads per forcing column (:func:`junction_loads`).
        stations : sequence of int
            The junctions whose bodies' displacements are wanted.

        Returns
        -------
        R, xi, Q, eta : complex ndarray
            At the top (xi and eta with c columns).
        at : list of tuple
            Per station ``(R_k, xi_k, Q_k, eta_k, D_k, G_k)``.
        """
        bands = self.band_of(np.abs(sigma))
        out = None
        for band in np.unique(bands).tolist():
            index = np.nonzero(bands == band)[0]
            part = _flatten(self.march(self.band_segments(band), sigma[index], forced, loads,
                                       stations))
            if out is None:
                out = [np.empty((sigma.size,) + a.shape[1:], a.dtype) for a in part]
            for target, value in zip(out, part):
                target[index] = value
        return _unflatten(out, len(stations))

    def march(self, segments, sigma, forced, loads, stations):
        """:meth:`solve` at one section count, in chunks of similar ``|s|``."""
        exponents = [W if forced else W[:, :, :4, :4] for W in self.exponents(segments)]
        order = np.argsort(np.abs(sigma))
        step = max(1, _CHUNK // segments)
        out = None
        for start in range(0, sigma.size, step):
            index = order[start:start + step]
            part = _flatten(self._march(exponents, sigma[index], loads, stations))
            if out is None:
                out = [np.empty((sigma.size,) + a.shape[1:], a.dtype) for a in part]
            for target, value in zip(out, part):
                target[index] = value
        return _unflatten(out, len(stations))

    def _march(self, exponents, sigma, loads, stations):
        P, c = sigma.size, loads[0].shape[1] if loads else _GUSTS + 1
        R = np.zeros((P, 2, 2), complex)
        xi = np.zeros((P, 2, c), complex)
        xi[:, 0, _ANCHOR] = 1.0  # the anchor moves along its normal: zeta(0) = 1, u(0) = 0
        carried = [(_eye(P), np.zeros((P, 2, c), complex))]  # the anchor's (Q, eta)
        kept = {}
        for k, W in enumerate(exponents):
            E = _propagators(W, sigma)
            f = np.zeros(E.shape[:2] + (4, c), complex)
            f[..., :E.shape[-1] - 4] = E[..., :4, 4:]  # the gust on the cable
            for g in range(E.shape[1]):
                R, xi, carried = _step(R, xi, carried, E[:, g, :4, :4], f[:, g])
            if k == len(self.junctions):
                break
            Pj, Fj, D, G = self.junctions[k].response(sigma, loads[k])
            if k in stations:  # the loads below the junction from those at the top
                kept[k] = (R, xi, len(carried), D, G)
                carried.append((_eye(P), np.zeros((P, 2, c), complex)))
            R, xi, carried = _step(R, xi, carried, Pj, Fj)
        at = [kept[k][:2] + carried[kept[k][2]] + kept[k][3:] for k in stations]
        return R, xi, *carried[0], at


def _step(R, xi, carried, E, f):
    """:func:`imbedding_step` through the propagator ``v+ = E v- + f``."""
    return imbedding_step(R, xi, carried, E[:, _X][:, :, _X], E[:, _X][:, :, _Y],
                          E[:, _Y][:, :, _X], E[:, _Y][:, :, _Y], f[:, _X], f[:, _Y])


def _eye(P):
    return np.broadcast_to(np.eye(2, dtype=complex), (P, 2, 2)).copy()


def _flatten(result):
    R, xi, Q, eta, at = result
    return [R, xi, Q, eta] + [a for station in at for a in station]


def _unflatten(arrays, stations):
    return (*arrays[:4], [tuple(arrays[4 + 6 * k:10 + 6 * k]) for k in range(stations)])


def junction_loads(junctions, forced, own=True):
    """Each junction's loads (3, c) per forcing column: the gust's on its body in the gust
    columns (when ``forced``), and with ``own`` a unit force and moment ``(F_x, F_z, M_y)`` in
    three columns of its own (``_GUSTS + 1 + 3 k``...)."""
    c = _GUSTS + 1 + (3 * len(junctions) if own else 0)
    out = []
    for k, junction in enumerate(junctions):
        loads = np.zeros((3, c))
        if forced:
            loads[:, :_GUSTS] = junction.gust_loads()
        if own:
            loads[:, _GUSTS + 1 + 3 * k:_GUSTS + 4 + 3 * k] = np.eye(3)
        out.append(loads)
    return out


# ---------------------------------------------------------------------------------------------
# Signals
# ---------------------------------------------------------------------------------------------

def coupled_body_signals(system, states):
    """The inputs and outputs of the bodies along the cable in the coupled theory's plane.

    Names are the body's name, an underscore and the top body's name of the quantity. A point
    body: ``<b>_F_x``, ``<b>_F_z`` -> ``<b>_x_cm``, ``<b>_z_cm`` and ``<b>_zeta`` (along the
    bisector normal of the kink, as in the paper's theory); a rigid body also ``<b>_M_y`` ->
    ``<b>_theta`` (of its mass centre, about it).

    Returns
    -------
    inputs : list of (Signal, body index, load row)
        Load rows (F_x, F_z, M_y) of :meth:`CoupledJunction.response`.
    outputs : list of (Signal, body index, ndarray (3,))
        The output per displacement ``(x, z, theta)`` of the body.
    """
    ins, outs = [], []
    for k, (body, state) in enumerate(zip(system.cable.bodies, states)):
        b = body.name
        where = f"the body {b!r} along the cable"
        point = "" if body.is_rigid else " (a point body)"
        ins += [(Signal(f"{b}_F_x", "N", f"external force on {where} along x (forward)"
                        f"{point}"), k, 0),
                (Signal(f"{b}_F_z", "N", f"external force on {where} along z (down)"), k, 1)]
        outs += [(Signal(f"{b}_x_cm", "m", f"displacement of {where} along x (forward)"
                         f"{point}"), k, np.array([1.0, 0.0, 0.0])),
                 (Signal(f"{b}_z_cm", "m", f"displacement of {where} along z (down)"), k,
                  np.array([0.0, 1.0, 0.0]))]
        if body.is_rigid:
            ins.append((Signal(f"{b}_M_y", "N m", f"external pitching moment on {where} "
                               "about its mass centre (nose up)"), k, 2))
            outs.append((Signal(f"{b}_theta", "rad", f"pitch of {where} (nose up)"), k,
                         np.array([0.0, 0.0, 1.0])))
        else:
            angle = _normal(state)[0]
            outs.append((Signal(f"{b}_zeta", "m", f"displacement of {where} along the "
                                "bisector of its kink's normals (upwind and up)"), k,
                         np.array([math.sin(angle), -math.cos(angle), 0.0])))
    return ins, outs


# ---------------------------------------------------------------------------------------------
# The transfer
# ---------------------------------------------------------------------------------------------

class CoupledBodyTransfer(CoupledTransfer):
    """The coupled theory's longitudinal transfer with bodies along the cable: the top body's
    signals (all of them: gusts and the anchor's motion load the cable and every body) and
    each body's own (:func:`coupled_body_signals`), on the engine :class:`JunctionCable`.

    Parameters
    ----------
    engine : JunctionCable
    plane_model : PlaneModel
    full : PlaneSignals
        The top body's signals on the coupled coordinates.
    body_in, body_out : list
        The bodies' signals (:func:`coupled_body_signals`).
    inputs, outputs : str or sequence of str or None
        The signals asked for, in their order (None: the top body's, then the bodies').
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
        self._view = SimpleNamespace(  # the top body's outputs, zero for the bodies' inputs
            output_state=full.output_state[:, top_out, :],
            output_slope=full.output_slope[top_out],
            output_input=self._direct(full, top_out, ins, nt_in))
        natural = top_out + [i for i in outs if i >= nt_out]
        self._row_order = [natural.index(i) for i in outs]

    def _columns(self, full, body_in, ins, nt_in):
        """Per input asked: the forcing columns (gusts, anchor, the bodies' loads) and the
        top body's load."""
        junctions = self._engine.junctions
        self._loading = np.zeros((_GUSTS + 1 + 3 * len(junctions), len(ins)))
        self._body_load = np.zeros((full.body_load.shape[0], len(ins)))
        for c, i in enumerate(ins):
            if i < nt_in:
                self._loading[:_GUSTS, c] = full.gust[:, i]
                self._loading[_ANCHOR, c] = full.anchor[i]
                self._body_load[:, c] = full.body_load[:, i]
            else:
                _, k, row = body_in[i - nt_in]
                self._loading[_GUSTS + 1 + 3 * k + row, c] = 1.0
        self._forced = bool(np.any(self._loading[:_GUSTS]))
        self._loads = junction_loads(junctions, self._forced)

    @staticmethod
    def _direct(full, top_out, ins, nt_in):
        direct = np.zeros((len(top_out), len(ins)))
        for c, i in enumerate(ins):
            if i < nt_in:
                direct[:, c] = full.output_input[top_out, i]
        return direct

    def select(self, inputs=None, outputs=None):
        """The transfer matrix from some inputs to some outputs (sharing the caches)."""
        inputs = self.input_labels if inputs is None else inputs
        outputs = self.output_labels if outputs is None else outputs
        for names, allowed, kind in ((inputs, self.input_labels, "inputs"),
                                     (outputs, self.output_labels, "outputs")):
            _signal_indices(names, allowed, kind, self.plane)
        return CoupledBodyTransfer(self._engine, self._plane_model, *self._parts, inputs,
                                   outputs, self.name)

    def _evaluate(self, s):
        L = self._loading
        R, xi, Q, eta, at = self._engine.solve(s, self._forced, self._loads, self._stations)
        q, top = self._top_solution(s, R, xi @ L, self._body_load)
        slope_anchor = (Q @ top + eta @ L)[:, 0]
        rows = [_outputs(self._view, s, q, slope_anchor, top[:, 0])]
        for k, weights in self._body_rows:
            Rk, xik, Qk, etak, D, G = at[self._stations.index(k)]
            y = Qk @ top + etak @ L  # the cable's loads below the junction
            x = Rk @ y + xik @ L
            v = np.stack([x[:, 0], y[:, 0], x[:, 1], y[:, 1]], axis=1)
            rows.append(np.einsum("i,nij->nj", weights, D @ v + G @ L)[:, None, :])
        return check_finite(np.concatenate(rows, axis=1), s)[:, self._row_order, :]


def coupled_junction_transfer(lin, inputs=None, outputs=None, name="tethercs_longitudinal", *,
                              tolerance=1e-8, segments=None, order=4):
    """The coupled theory's longitudinal transfer with bodies along the cable.

    Parameters and returns as :func:`tethercs.coupled_response.coupled_transfer`; the
    signals are the top body's and each body's (:func:`coupled_body_signals`).
    """
    pm = lin.longitudinal
    full = plane_signals(lin, "longitudinal", coupled_basis(pm)[:, _ORDER])
    line = pm.cable
    body_in, body_out = coupled_body_signals(line.equilibrium.system, line.equilibrium.bodies)
    engine = JunctionCable(line, tolerance, segments, order)
    return CoupledBodyTransfer(engine, pm, full, body_in, body_out, inputs, outputs, name)
