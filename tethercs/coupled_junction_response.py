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

import numpy as np

from .coupled import coupled_basis
from .coupled_junctions import coupled_junctions_of
from .coupled_response import (_CHUNK, _ORDER, _X, _Y, CoupledCable, CoupledTransfer,
                               _augmented_exponents, _propagators, imbedding_step)
from .frequency import ExactTransfer
from .junction_response import BodyTransfer, junction_loads
from .signals import body_signals
from .junctions import pieces_of, section_counts
from .linear import plane_signals

__all__ = ["JunctionCable", "CoupledBodyTransfer", "coupled_junction_transfer"]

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
        self.pieces = pieces_of(line)
        self.junctions = coupled_junctions_of(line)

    def exponents(self, segments):
        """Each piece's augmented Magnus exponents (:meth:`CoupledCable.exponents`)."""
        if segments not in self._exponents:
            counts = section_counts([p.length for p in self.pieces], segments)
            self._exponents[segments] = [_augmented_exponents(p, n, self.magnus_order)
                                         for p, n in zip(self.pieces, counts)]
        return self._exponents[segments]

    def _imbedding(self, segments, sigma, forced):
        """The imbedding at the top with the gust and anchor columns (section counts)."""
        loads = junction_loads(self.junctions, _GUSTS, forced, own=False)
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
            Per junction, its loads per forcing column
            (:func:`tethercs.junction_response.junction_loads`).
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
        self.size_bands(np.unique(bands))
        groups = [(band, np.nonzero(bands == band)[0]) for band in np.unique(bands).tolist()]
        return _gathered(sigma.size, len(stations), (
            (index, self.march(self.band_segments(band), sigma[index], forced, loads, stations))
            for band, index in groups))

    def march(self, segments, sigma, forced, loads, stations):
        """:meth:`solve` at one section count, in chunks of similar ``|s|``."""
        exponents = [W if forced else W[:, :, :4, :4] for W in self.exponents(segments)]
        order = np.argsort(np.abs(sigma))
        step = max(1, _CHUNK // segments)
        chunks = (order[start:start + step] for start in range(0, sigma.size, step))
        return _gathered(sigma.size, len(stations), (
            (index, self._march(exponents, sigma[index], loads, stations)) for index in chunks))

    def _march(self, exponents, sigma, loads, stations):
        P, c = sigma.size, loads[0].shape[1] if loads else _GUSTS + 1
        R = np.zeros((P, 2, 2), complex)
        xi = np.zeros((P, 2, c), complex)
        xi[:, 0, _ANCHOR] = 1.0  # the anchor moves along its normal: zeta(0) = 1, u(0) = 0
        carried = [(_eye(P), np.zeros((P, 2, c), complex))]  # the anchor's (Q, eta)
        kept = {}
        for k, W in enumerate(exponents):
            E, = _propagators(W, sigma)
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


def _gathered(size, stations, parts):
    """The results ``(R, xi, Q, eta, at)`` of groups of points, ``parts`` of (indices,
    result), put together in the points' order."""
    out = None
    for index, (R, xi, Q, eta, at) in parts:
        arrays = [R, xi, Q, eta] + [a for station in at for a in station]
        if out is None:
            out = [np.empty((size,) + a.shape[1:], a.dtype) for a in arrays]
        for target, value in zip(out, arrays):
            target[index] = value
    return (*out[:4], [tuple(out[4 + 6 * k:10 + 6 * k]) for k in range(stations)])


class CoupledBodyTransfer(BodyTransfer, CoupledTransfer):
    """The coupled theory's longitudinal transfer with bodies along the cable (every signal
    of :class:`tethercs.junction_response.BodyTransfer`), on :class:`JunctionCable`."""

    # the plain cable's derivative does not see the junctions: the Cauchy formula's
    _evaluate_derivative = ExactTransfer._evaluate_derivative

    def _solve(self, s):
        L = self._loading
        R, xi, Q, eta, at = self._engine.solve(s, self._forced, self._loads, self._stations)
        q, top = self._top_solution(s, R, xi @ L, self._body_load)[:2]
        bodies = {}
        for k, (Rk, xik, Qk, etak, D, G) in zip(self._stations, at):
            y = Qk @ top + etak @ L  # the cable's loads below the junction
            x = Rk @ y + xik @ L
            v = np.stack([x[:, 0], y[:, 0], x[:, 1], y[:, 1]], axis=1)
            bodies[k] = D @ v + G @ L
        return q, (Q @ top + eta @ L)[:, 0], top[:, 0], bodies


def coupled_junction_transfer(lin, inputs=None, outputs=None, name="tethercs_longitudinal", *,
                              tolerance=1e-8, segments=None, order=4):
    """The coupled theory's longitudinal transfer with bodies along the cable.

    Parameters and returns as :func:`tethercs.coupled_response.coupled_transfer`; the
    signals are the top body's and each body's (:func:`tethercs.signals.body_signals`).
    """
    pm = lin.longitudinal
    full = plane_signals(lin, "longitudinal", coupled_basis(pm)[:, _ORDER])
    line = pm.cable
    body_in, body_out = body_signals(line.equilibrium.system, line.equilibrium.bodies,
                                     "longitudinal")
    engine = JunctionCable(line, tolerance, segments, order)
    return CoupledBodyTransfer(engine, pm, full, body_in, body_out, inputs, outputs, name)
