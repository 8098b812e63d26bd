"""The paper's lumped reduction: a string of masses and the body as a python-control StateSpace.

The cable of each plane is cut into N elements of length h = L/N with nodes at s_i = i h; node
N is the attachment point, whose displacement is the body's first coordinate. Node i carries the
cable of its cell [s_i - h/2, s_i + h/2] (mass per length including added mass, cross-flow drag
damping, the gust load), the elements carry the tension at their midpoints, and the
non-conservative part of the slope coefficient, ``(G - T') y'`` (the aerodynamic slope term and
the friction share of the tension gradient), acts at the nodes as a central difference. This is a
finite-volume form of the same line equation ``T y'' + G y' - (m s^2 + c s) y = -f`` that the
exact model integrates, so the two converge to each other: eigenvalues and responses at
second order in h. The top half cell joins the body, whose matrices M, C, K and input and output
maps come from the same LinearModel. A point body along the cable is a node (the links split
so that one sits there) with the junction's mass, damping and stiffness; a rigid one is refused.

States are the node displacements (``zeta_1`` ... or ``y_1`` ...), the body's coordinates
(``zeta_A``, ``theta`` or ``y_A``, ``phi``, ``psi``) and their rates (``..._dot``).

The winch input ``winch_l`` moves the body along the cable (the paper's theory), a load on the
body in ``l``, its rate and its acceleration: ``M z'' + C z' + K z = B0 u + B1 u' + B2 u''``.
The states are then shifted by the input, ``z = w + P u`` with ``P = M^-1 B2`` and
``w' = v + E u`` with ``E = M^-1 (B1 - C P)``, which leaves ``(w, v)`` a first-order system
in ``u`` alone (:func:`_realise`); the states so named are the coordinates less these shifts.
The tension's response to the winch has a term in ``u''`` and the pitch rate's one in ``u'``
(the inextensible cable drags the body along it): such pairs are refused, and ``winch_l`` is
an input only when asked for (:func:`tethercs.lumped_ss` ``inputs=``).

:func:`tethercs.lumped_ss` reaches it through the paper's theory
(:class:`tethercs.theories.paper.PaperTheory`); it lives below the theories, which it serves.
"""

from __future__ import annotations

import numpy as np

from .cable import altitude_stiffness
from .errors import CaseError

__all__ = ["string_lumped"]

_NODE_NAME = {"longitudinal": "zeta", "lateral": "y"}


def _cable_matrices(line, elements, signals):
    """Mass, damping and stiffness of the cable nodes and the top half cell, and the loads.

    Returns
    -------
    dict with
        mass, damping : (N,) node values (the last one is the top half cell)
        lower, diagonal, upper : (N-1,) stiffness of interior node i on nodes i-1, i, i+1
        top : float, stiffness of the top half cell on (y_N - y_(N-1))
        load : (N, n_in) node loads per unit input (the last one the top half cell)
        anchor : (n_in,) force on node 1 per unit input (the moving anchor)
    """
    N = elements
    h = line.length / N
    nodes = h * np.arange(1, N + 1)
    mids = h * (np.arange(1, N + 1) - 0.5)
    T_mid = np.asarray(line.coefficients(mids)[0], dtype=float)
    T, G, m, c = (np.asarray(a, dtype=float) for a in line.coefficients(nodes))
    e = altitude_stiffness(line, nodes)  # the altitude loads' stiffness per length
    cell = np.full(N, h)
    cell[-1] = 0.5 * h
    # (G - T') y' over an interior cell, T' from the neighbouring element tensions.
    slope = h * G[:-1] - (T_mid[1:] - T_mid[:-1])
    lower = -T_mid[:-1] / h + slope / (2 * h)
    diagonal = (T_mid[:-1] + T_mid[1:]) / h + h * e[:-1]
    upper = -T_mid[1:] / h - slope / (2 * h)
    # Top half cell: T0 y'(L) = (T_N - h G_N / 2)(y_N - y_(N-1))/h + h/2 (k y_N - f).
    top = (T[-1] - 0.5 * h * G[-1]) / h
    top_cell = 0.5 * h * e[-1]  # the top half cell's own altitude stiffness, on y_N
    load = (cell[:, None] * signals.cable_load(nodes).T) if signals.has_gust else np.zeros(
        (N, len(signals.inputs)))
    anchor = -lower[0] * signals.anchor
    return dict(h=h, mass=cell * m, damping=cell * c, lower=lower, diagonal=diagonal,
                upper=upper, top=top, top_cell=top_cell, load=load, anchor=anchor)


def _junction_cable_matrices(line, lengths, body_nodes, junctions, signals):
    """:func:`_cable_matrices` on the piecewise-even nodes of a cable with point bodies.

    A body is a node (:func:`tethercs.junctions.link_lengths`): it adds its mass ``m + m_a``,
    drag damping and altitude stiffness (the junction's ``Z``). Its half cells take the
    coefficients of their own side, and the slope term ``(G - T') y'`` of each half cell is
    its own side's, by one-sided differences: the slope ``y'`` is discontinuous at the body and
    a central difference across it would leave an error of first order in h. The tension's
    jump ``T+ - T-`` at the body is the junction's, not part of ``T'``.
    """
    h = np.asarray(lengths, dtype=float)
    N = h.size
    nodes = np.cumsum(h)
    mids = nodes - 0.5 * h
    T_mid = np.asarray(line.coefficients(mids)[0], dtype=float)
    delta = 1e-9 * line.length
    below, above = nodes.copy(), nodes.copy()
    below[body_nodes] -= delta
    above[body_nodes] += delta
    Tb, Gb, mb, cb = (np.asarray(a, float) for a in line.coefficients(below))
    Ta, Ga, ma, ca = (np.asarray(a, float) for a in line.coefficients(above))
    eb, ea = altitude_stiffness(line, below), altitude_stiffness(line, above)
    hb, ha = 0.5 * h, 0.5 * np.append(h[1:], 0.0)  # each node's half cells below and above
    mass, damping, stiffness = hb * mb + ha * ma, hb * cb + ha * ca, hb * eb + ha * ea
    # interior nodes: (G - T') y' by the central difference
    slope = (hb + ha)[:-1] * Gb[:-1] - (T_mid[1:] - T_mid[:-1])
    span = h[:-1] + h[1:]
    lower = -T_mid[:-1] / h[:-1] + slope / span
    diagonal = T_mid[:-1] / h[:-1] + T_mid[1:] / h[1:] + stiffness[:-1]
    upper = -T_mid[1:] / h[1:] - slope / span
    for j, junction in zip(body_nodes, junctions):
        # each half cell's own slope term, one-sided: a y' with a = h/2 G - (T change over it)
        a_below = hb[j] * Gb[j] - (Tb[j] - T_mid[j])
        a_above = ha[j] * Ga[j] - (T_mid[j + 1] - Ta[j])
        lower[j] = -T_mid[j] / h[j] + a_below / h[j]
        upper[j] = -T_mid[j + 1] / h[j + 1] - a_above / h[j + 1]
        diagonal[j] += -a_below / h[j] + a_above / h[j + 1] + junction.stiffness
        mass[j] += junction.mass
        damping[j] += junction.damping
    top = (Tb[-1] - 0.5 * h[-1] * Gb[-1]) / h[-1]
    top_cell = 0.5 * h[-1] * eb[-1]
    load = np.zeros((N, len(signals.inputs)))  # gusts with bodies are refused upstream
    anchor = -lower[0] * signals.anchor
    return dict(h=(h[0], h[-1]), mass=mass, damping=damping, lower=lower, diagonal=diagonal,
                upper=upper, top=top, top_cell=top_cell, load=load, anchor=anchor)


def _assemble(pm, cab, signals):
    """Second-order matrices Mz, Cz, Kz and input matrix Bz on z = (y_1..y_(N-1), q)."""
    n = pm.M.shape[0]
    N = cab["mass"].size
    nc = N - 1
    size = nc + n
    Mz, Cz, Kz = (np.zeros((size, size)) for _ in range(3))
    idx = np.arange(nc)
    Mz[idx, idx] = cab["mass"][:-1]
    Cz[idx, idx] = cab["damping"][:-1]
    Kz[idx, idx] = cab["diagonal"]
    Kz[idx[1:], idx[:-1]] = cab["lower"][1:]
    Kz[idx, idx + 1] = cab["upper"]  # node N-1 couples to y_N = q_0 (index nc)
    body = slice(nc, size)
    Mz[body, body] = pm.M
    Cz[body, body] = pm.C
    Kz[body, body] = pm.K
    Mz[nc, nc] += cab["mass"][-1]
    Cz[nc, nc] += cab["damping"][-1]
    Kz[nc, nc] += cab["top"] + cab["top_cell"]
    Kz[nc, nc - 1] -= cab["top"]
    Bz = np.zeros((size, len(signals.inputs)))
    Bz[:nc] = cab["load"][:-1]
    Bz[0] += cab["anchor"]
    Bz[body] = signals.body_load
    Bz[nc] += cab["load"][-1]
    return Mz, Cz, Kz, Bz


def _winch_inputs(Bz, n, signals):
    """(B0, B1, B2): the inputs' loads on z per unit input, its rate and its acceleration,
    with the winch's load on the body (the last n rows) added to ``Bz``."""
    B = np.stack([Bz, 0 * Bz, 0 * Bz])
    B[:, -n:] += signals.winch_load[:, :, None] * signals.winch  # the body moved by the winch
    return B


def _output_matrices(signals, nc, n, h):
    """Output maps on z, dz/dt, d2z/dt2 and on the inputs, their rates and accelerations
    (slopes by second-order differences)."""
    size = nc + n
    h_anchor, h = (h, h) if np.ndim(h) == 0 else h  # the first and the last link
    O0, O1, O2 = (np.zeros((len(signals.outputs), size)) for _ in range(3))
    O0[:, nc:], O1[:, nc:], O2[:, nc:] = signals.output_state
    D = np.array(signals.output_input, dtype=float)
    at_anchor, at_top = signals.output_slope[:, 0], signals.output_slope[:, 1]
    # y'(0) = (-3 y_0 + 4 y_1 - y_2)/(2h) with y_0 the anchor; y'(L) = (3 y_N - 4 y_N-1 +
    # y_N-2)/(2h), where y_N = q_0 and y_N-2 is the anchor when N = 2.
    second = 1 if nc > 1 else nc  # index of y_2 (q_0 when N = 2)
    O0[:, 0] += at_anchor * 4 / (2 * h_anchor)
    O0[:, second] -= at_anchor / (2 * h_anchor)
    D -= np.outer(at_anchor * 3 / (2 * h_anchor), signals.anchor)
    O0[:, nc] += at_top * 3 / (2 * h)
    O0[:, nc - 1] -= at_top * 4 / (2 * h)
    if nc > 1:
        O0[:, nc - 2] += at_top / (2 * h)
    else:
        D += np.outer(at_top / (2 * h), signals.anchor)
    D = signals.winch_output[:, :, None] * signals.winch + np.stack([D, 0 * D, 0 * D])
    return O0, O1, O2, D


def _realise(Mz, Cz, Kz, Bz, outputs, nc, signals):
    """State-space matrices of ``Mz z'' + Cz z' + Kz z = B0 u + B1 u' + B2 u''`` with the
    outputs ``O0 z + O1 z' + O2 z'' + D0 u + D1 u' + D2 u''`` (the module docstring's shift);
    a CaseError for an output that responds to an input's rate or acceleration."""
    O0, O1, O2, D = outputs
    MK, MC = (_solve_mass(Mz, nc, X) for X in (Kz, Cz))
    MB0, MB1, MB2 = (_solve_mass(Mz, nc, X) for X in Bz)
    P = MB2
    E = MB1 - MC @ P
    rate = O1 @ P + O2 @ E + D[1]
    acceleration = O2 @ P + D[2]
    scale = max(np.abs(O0).max(), np.abs(O1).max(), np.abs(O2).max(), 1.0)
    bad = np.argwhere((np.abs(rate) > 1e-9 * scale) | (np.abs(acceleration) > 1e-9 * scale))
    if bad.size:
        out, inp = (signals.output_names[bad[0][0]], signals.input_names[bad[0][1]])
        raise CaseError("outputs", out, f"an output that does not follow the rate of {inp}: "
                        f"the paper's lumped model holds the cable inextensible, so {out} "
                        "follows the winch's speed or acceleration (an improper transfer); "
                        "choose other outputs, in_plane='coupled' (elastic links) or the "
                        "exact response")
    size = Mz.shape[0]
    A = np.zeros((2 * size, 2 * size))
    A[:size, size:] = np.eye(size)
    A[size:, :size] = -MK
    A[size:, size:] = -MC
    B = np.vstack([E, MB0 - MK @ P - MC @ E])
    C = np.hstack([O0 - O2 @ MK, O1 - O2 @ MC])
    D = D[0] + O0 @ P + O1 @ E + O2 @ (MB0 - MC @ E - MK @ P)
    return A, B, C, D


def _solve_mass(Mz, nc, rhs):
    """Mz^-1 rhs for the block-diagonal mass (diagonal cable, small body block)."""
    out = np.empty_like(rhs)
    diag = np.diag(Mz)[:nc]
    out[:nc] = rhs[:nc] / diag[:, None]
    out[nc:] = np.linalg.solve(Mz[nc:, nc:], rhs[nc:])
    return out


def string_lumped(model, plane, N, inputs, outputs, name):
    """The paper's theory lumped: N - 1 cable nodes moving normal to the cable, and the body."""
    import control

    from .signals import _system_name

    pm = model.plane(plane)
    if model.equilibrium.system.cable.bodies:
        signals, cab = _with_bodies(model, plane, N, inputs, outputs)
    else:
        signals = model.signals(plane)
        if inputs is None:  # the winch only when asked for: some outputs follow its rate
            inputs = [n for n in signals.input_names if n != "winch_l"]
        signals = signals.select(inputs, outputs)
        cab = _cable_matrices(pm.cable, N, signals)
    Mz, Cz, Kz, Bz = _assemble(pm, cab, signals)
    nc, n = N - 1, pm.M.shape[0]
    A, B, C, D = _realise(Mz, Cz, Kz, _winch_inputs(Bz, n, signals),
                          _output_matrices(signals, nc, n, cab["h"]), nc, signals)
    var = _NODE_NAME[plane]
    coords = [f"{var}_{i}" for i in range(1, N)] + list(pm.coordinates)
    states = coords + [f"{c}_dot" for c in coords]
    if name is None:
        name = f"{model.equilibrium.system.name or 'tethercs'}_{plane}_lumped{N}"
    return control.StateSpace(A, B, C, D, inputs=list(signals.input_names),
                              outputs=list(signals.output_names), states=states,
                              name=_system_name(name))


def _with_bodies(model, plane, N, inputs, outputs):
    """The signals and the cable's matrices of a plane with point bodies along the cable (the
    top body's inputs and outputs, as the exact response with bodies has them)."""
    from .junction_response import _REFUSED_INPUTS
    from .junctions import junctions_of, link_lengths

    system = model.equilibrium.system
    for body in system.cable.bodies:
        if body.is_rigid:
            raise CaseError(f"cable.bodies.{body.name}", "a rigid body",
                            "point bodies (tethercs.PointBody) only: the lumped model does "
                            "not support rigid bodies along the cable yet")
    signals = model.signals(plane)
    allowed = [n for n in signals.input_names if not any(w in n for w in _REFUSED_INPUTS)]
    if inputs is None:
        inputs = allowed
    for name in [inputs] if isinstance(inputs, str) else inputs:
        if name in signals.input_names and name not in allowed:
            raise CaseError("inputs", name, "with bodies along the cable, one of "
                            + ", ".join(allowed) + " (gusts and the anchor's motion load the "
                            "cable and its bodies: not built yet in the paper's lumped model)")
    signals = signals.select(inputs, outputs)
    lengths, nodes = link_lengths(system.cable, N)
    line = model.plane(plane).cable
    return signals, _junction_cable_matrices(line, lengths, nodes, junctions_of(line), signals)
