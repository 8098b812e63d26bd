"""The exact frequency response of the top body with bodies along the cable (paper's theory).

The cable below the top body, junctions included, presents the dynamic stiffness
``T0 W(sigma)``, ``W = y'(L)/y(L)`` of the anchor solution carried through every body along
the cable (:class:`tethercs.junctions.JunctionChain`): the body's coordinates follow from the
same end condition as without bodies. This gives the transfer from the top body's force and
moment inputs to all its outputs; the cable's slope at the anchor needs the physical anchor
solution (``y'(0) = 1``), which the point junctions' constant factors give (a rigid body's
factor depends on sigma: that output is refused with one).

Each point body's own signals (:func:`body_signals`): a force on the body, projected on the
normal the theory moves it along (the junction's bisector ``n``, or y laterally), jumps the
slope, ``T+ y'+ = T- y'- + Z y - F_n``; its displacement is the line's ``y`` at the body. The
forced solution is the anchor solution ``a u`` plus the particular solution ``w`` started above
the body from ``(0, -F_n/T+)``, marched up through the pieces and junctions above: the top body
sees it as a slope residual ``w'(L) - W w(L)`` (as an anchor motion without bodies), and
``a = (zeta_A - w(L))/u(L)``; the bodies above see ``a u + w``, those below ``a u``. Gusts,
which load the cable and the bodies along it, the moving anchor, and a rigid body's own signals
are not built yet: they are refused by name.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import CaseError
from .exact import plane_function
from .frequency import PaperTransfer, _outputs, _solve
from .signals import Signal
from .validation import check_order, check_tolerance

__all__ = ["junction_transfer", "body_signals"]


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


_REFUSED_INPUTS = ("gust", "anchor", "winch")


def body_signals(system, states, plane):
    """The inputs and outputs of the point bodies along the cable in one plane, with the
    bodies' equilibrium states (``line.equilibrium.bodies``).

    Names are the body's name, an underscore and the top body's name of the same quantity
    (``payload_F_x``, ``payload_z_cm``; python-control refuses dots). In the plane the
    paper's theory moves a point body only along its normal ``n = (sin phi, 0, -cos phi)``
    (``phi`` the mean of the cable's elevations below and above it): a force enters by its
    component along ``n``, the displacement ``<body>_zeta`` along ``n`` has the components
    ``<body>_x_cm = n_x zeta`` and ``<body>_z_cm = n_z zeta``. Laterally: ``<body>_F_y`` and
    ``<body>_y_cm``. Rigid bodies along the cable have none yet (and with one along it the
    point bodies' signals are refused: the march would need its sigma-dependent factor).

    Returns
    -------
    inputs, outputs : list of (Signal, body index, coefficient)
    """
    return _body_signals(system, states, plane)


def _body_signals(system, states, plane):
    from .junctions import _normal

    ins, outs = [], []
    for k, (body, state) in enumerate(zip(system.cable.bodies, states)):
        if body.is_rigid:
            continue
        b = body.name
        if plane == "lateral":
            ins.append((Signal(f"{b}_F_y", "N", f"external force on the body {b!r} along the "
                               "cable along y (starboard)"), k, 1.0))
            outs.append((Signal(f"{b}_y_cm", "m", f"displacement of the body {b!r} along y "
                                "(starboard)"), k, 1.0))
            continue
        angle = _normal(state)[0]
        nx, nz = math.sin(angle), -math.cos(angle)
        where = f"the body {b!r} along the cable"
        ins += [(Signal(f"{b}_F_x", "N", f"external force on {where} along x (forward); the "
                        "paper's theory takes its component along the body's normal n"), k, nx),
                (Signal(f"{b}_F_z", "N", f"external force on {where} along z (down); its "
                        "component along n"), k, nz)]
        outs += [(Signal(f"{b}_x_cm", "m", f"displacement of {where} along x (forward): "
                         "n_x times its normal displacement"), k, nx),
                 (Signal(f"{b}_z_cm", "m", f"displacement of {where} along z (down): n_z times "
                         "its normal displacement"), k, nz),
                 (Signal(f"{b}_zeta", "m", f"displacement of {where} along its normal n "
                         "(upwind and up)"), k, 1.0)]
    return ins, outs



class BodyTransfer(PaperTransfer):
    """The exact transfer with bodies along the cable: the top body's signals and each point
    body's own (:func:`body_signals`)."""

    def __init__(self, engine, plane_model, full, top_in, top_out, body_in, body_out, name,
                 pieces=None, junctions=None, order=None):
        self._full, self._top_in, self._top_out = full, top_in, top_out
        self._body_in, self._body_out = body_in, body_out
        self._pieces, self._junctions = pieces, junctions
        self._engine = engine
        self._plane_model = plane_model
        self.plane = plane_model.plane
        self.name = name
        inputs = tuple(full.inputs[i] for i in top_in) + tuple(s for s, _, _ in body_in)
        outputs = tuple(full.outputs[i] for i in top_out) + tuple(s for s, _, _ in body_out)
        # evaluated top body first, shown in the order asked for
        self._order = order or (list(range(len(inputs))), list(range(len(outputs))))
        self.inputs = tuple(inputs[i] for i in self._order[0])
        self.outputs = tuple(outputs[i] for i in self._order[1])
        self.input_labels = [s.name for s in self.inputs]
        self.output_labels = [s.name for s in self.outputs]
        self.ninputs, self.noutputs = len(self.inputs), len(self.outputs)
        self._M, self._C, self._K = self._body_matrices(plane_model)
        self._T0 = float(plane_model.tension_top)
        self._signals = full

    def select(self, inputs=None, outputs=None):
        """The transfer matrix from some inputs to some outputs (sharing the caches)."""
        ins = [self._order[0][i] for i in _pick(inputs, self.input_labels, "inputs",
                                                 self.plane)]
        outs = [self._order[1][i] for i in _pick(outputs, self.output_labels, "outputs",
                                                  self.plane)]
        return _split(self._engine, self._plane_model, self._full,
                      self._top_in, self._top_out, self._body_in, self._body_out, ins, outs,
                      self.name, self._pieces, self._junctions)

    def _march(self, x):
        """The anchor solution at each body and the top, and each forced body's particular
        solution at the bodies above it and the top, all physical (junctions' factors out)."""
        from .junctions import _propagate

        pieces, junctions = self._pieces, self._junctions
        wanted = sorted({k for _, k, _ in self._body_in})

        def march(start_piece, state):
            """(y at each junction at or above start_piece, (y, y') at the top), as
            complex values (scale restored)."""
            y, p = state
            log = np.zeros(x.shape)
            at = {}
            for k in range(start_piece, len(pieces)):
                (y, p, _, _), lp = _propagate(pieces[k], x, [y, p, 0 * y, 0 * y])
                log = log + lp
                if k < len(junctions):
                    at[k] = y * np.exp(log)
                    j = junctions[k]
                    Z = (j.mass * x + j.damping) * x + j.stiffness
                    y, p = y, (Z * y + j.below * p) / j.above
                scale = np.maximum(np.abs(y), np.abs(p))
                scale = np.where(scale > 0, scale, 1.0)
                y, p, log = y / scale, p / scale, log + np.log(scale)
            e = np.exp(log)
            return at, (y * e, p * e)

        one, zero = np.ones(x.shape, complex), np.zeros(x.shape, complex)
        u_at, u_top = march(0, (zero, one))
        forced = {}
        for j in wanted:
            jun = junctions[j]
            start = -one / jun.above  # the slope's jump per unit normal force
            at, top = march(j + 1, (zero, start))
            forced[j] = (at, top)
        return u_at, u_top, forced

    def _evaluate(self, s):
        H = self._evaluate_natural(s)
        return H[:, self._order[1], :][:, :, self._order[0]]

    def _evaluate_natural(self, s):
        full, ti, to = self._full, self._top_in, self._top_out
        P, nt, nb = s.size, len(ti), len(self._body_in)
        W, rho0, rho, inv_u1, kappa, chi = self._engine.port_values(s, False)
        needs_march = nb or self._body_out
        if needs_march:
            u_at, u_top, forced = self._march(s)
            W = u_top[1] / u_top[0]
        T0 = self._T0
        n = self._M.shape[0]
        top = np.zeros((P, nt + nb), complex)
        w_top = np.zeros((P, nt + nb), complex)
        for c, (_, j, coef) in enumerate(self._body_in):
            wy, wp = forced[j][1]
            top[:, nt + c] = coef * (wp - W * wy)
            w_top[:, nt + c] = coef * wy
        x = s[:, None, None]
        A = (self._M * x + self._C) * x + self._K + 0j
        A[:, 0, 0] += T0 * W
        rhs = np.zeros((P, n, nt + nb), complex)
        rhs[:, :, :nt] = full.body_load[:, ti]
        rhs[:, 0, :] -= T0 * top
        q = _solve(A, rhs, s)
        q0 = q[:, 0, :]
        slope_top = W[:, None] * q0 + top
        slope_anchor = inv_u1[:, None] * (q0 - w_top)
        view = _View(full, ti, to, nb)
        Y = _outputs(view, s, q, slope_anchor, slope_top) if to else np.zeros((P, 0, nt + nb))
        if not self._body_out:
            return Y
        rows = []
        amplitude = (q0 - w_top) / u_top[0][:, None]  # a per input
        for _, k, coef in self._body_out:
            zeta = amplitude * u_at[k][:, None]
            for c, (_, j, cin) in enumerate(self._body_in):
                if j < k:  # the particular solution of a body below reaches this one
                    zeta[:, nt + c] += cin * forced[j][0][k]
            rows.append(coef * zeta)
        B = np.stack(rows, axis=1)
        if not np.all(np.isfinite(B)):
            return _outputs(view, s, q, slope_anchor * np.nan, slope_top)
        return np.concatenate([Y, B], axis=1)


def _split(engine, plane_model, full, top_in, top_out, body_in, body_out, ins, outs, name,
           pieces, junctions):
    """A BodyTransfer on the signals ``ins``/``outs`` (indices into the natural order: the
    top body's ``top_in``/``top_out`` first, then the bodies'), in that order."""
    nt_in, nt_out = len(top_in), len(top_out)
    t_in, b_in = [i for i in ins if i < nt_in], [i for i in ins if i >= nt_in]
    t_out, b_out = [i for i in outs if i < nt_out], [i for i in outs if i >= nt_out]
    natural_in, natural_out = t_in + b_in, t_out + b_out
    order = ([natural_in.index(i) for i in ins], [natural_out.index(i) for i in outs])
    return BodyTransfer(engine, plane_model, full, [top_in[i] for i in t_in],
                        [top_out[i] for i in t_out], [body_in[i - nt_in] for i in b_in],
                        [body_out[i - nt_out] for i in b_out], name, pieces, junctions, order)


class _View:
    """The top body's output maps on the selected top inputs, zero for the bodies' inputs."""

    def __init__(self, full, ti, to, nb):
        self.output_state = full.output_state[:, to, :]
        self.output_slope = full.output_slope[to]
        self.output_input = np.concatenate(
            [full.output_input[np.ix_(to, ti)], np.zeros((len(to), nb))], axis=1)


def _pick(names, allowed, field_name, plane):
    from .signals import _signal_indices

    return _signal_indices(names, allowed, field_name, plane)


_REFUSED_INPUTS = ("gust", "anchor", "winch")


def junction_transfer(model, plane, inputs, outputs, tolerance, segments, order, name, theory):
    """The exact transfer of the top body's and the point bodies' inputs and outputs with
    bodies along the cable; ``theory`` is the paper's
    (:class:`~tethercs.theories.paper.PaperTheory`, passing itself)."""
    from .signals import _signal_indices

    signals = model.signals(plane)
    system = model.equilibrium.system
    allowed = [n for n in signals.input_names if not any(w in n for w in _REFUSED_INPUTS)]
    body_in, body_out = body_signals_of(model, plane)
    in_names = allowed + [s.name for s, _, _ in body_in]
    out_names = list(signals.output_names) + [s.name for s, _, _ in body_out]
    for name_ in [] if inputs is None else [inputs] if isinstance(inputs, str) else inputs:
        if name_ in signals.input_names and name_ not in allowed:
            raise CaseError("inputs", name_, "with bodies along the cable, one of "
                            + ", ".join(in_names) + " (gusts and the anchor's motion load the "
                            "cable and its bodies, the winch moves them: not built yet)")
    rigid = [b.name for b in system.cable.bodies if b.is_rigid]
    if rigid:  # by default the top body's signals only (the bodies' are refused with one)
        inputs = allowed if inputs is None else inputs
        outputs = list(signals.output_names) if outputs is None else outputs
    ins = _signal_indices(inputs, in_names, "inputs", plane)
    outs = _signal_indices(outputs, out_names, "outputs", plane)
    top_index = {n: i for i, n in enumerate(signals.input_names)}
    top_in = [top_index[n] for n in allowed]
    top_out = list(range(len(signals.output_names)))
    asked = [n for n in (in_names[i] for i in ins) if n not in allowed] + \
        [n for n in (out_names[i] for i in outs) if n not in signals.output_names]
    if rigid and asked:
        raise CaseError(f"cable.bodies.{rigid[0]}", "a rigid body", "point bodies only for "
                        f"the bodies' own signals ({', '.join(asked)}): the response through a "
                        "rigid body along the cable carries only the top body's signals yet")
    f = plane_function(model, plane, theory, check_tolerance(tolerance), segments,
                       check_order(order), None)
    engine = _JunctionEngine(f)
    if "cable_angle_anchor" in [out_names[i] for i in outs] and not np.isfinite(engine._factor):
        raise CaseError("outputs", "cable_angle_anchor", "outputs of the top body: the "
                        "cable's slope at the anchor is not built with a rigid body along it")
    return _split(engine, model.plane(plane), signals, top_in, top_out, body_in, body_out,
                  ins, outs, name, f.chain.pieces, f.chain.junctions)


def body_signals_of(model, plane):
    """:func:`body_signals` of a linear model's plane."""
    line = model.plane(plane).cable
    return _body_signals(line.equilibrium.system, line.equilibrium.bodies, plane)
