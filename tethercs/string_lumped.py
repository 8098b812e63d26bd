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
so that one sits there) with the junction's mass, damping and stiffness. A rigid body (the
lateral plane: the paper's theory takes none in the plane) replaces its node by its own
coordinates: the half cell below moves with its lower attachment, the half cell above with its
upper one, and its equations are the junction's Newton-Euler equations with both cables'
forces, each half cell's row carried to the body by its attachment's map.

States are the node displacements (``zeta_1`` ... or ``y_1`` ..., numbered by station: none at
a rigid body), a rigid body's coordinates (``<name>_y_cm``, ``<name>_phi``, ``<name>_psi``: its
mass centre's displacement and its small rotation), the top body's coordinates (``zeta_A``,
``theta`` or ``y_A``, ``phi``, ``psi``) and their rates (``..._dot``). Each body along the
cable has its own inputs and outputs, named as in the exact response
(:func:`tethercs.signals.body_signals`).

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

import math

import numpy as np

from .cable import altitude_stiffness
from .errors import CaseError
from .junctions import RigidJunction, junctions_of, link_lengths
from .signals import kink_bisector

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
    """:func:`_cable_matrices` on the piecewise-even nodes of a cable with bodies.

    A body is a node (:func:`tethercs.junctions.link_lengths`): it adds its mass ``m + m_a``,
    drag damping and altitude stiffness (the junction's ``Z``) and its gust load (the
    junction's, along the node's normal). Its half cells take the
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
    # the gust's loads on each half cell, on its own side of a body (none at the top's upper)
    load_below, load_above = (signals.cable_load(x).T if signals.has_gust
                              else np.zeros((N, len(signals.inputs))) for x in (below, above))
    load = hb[:, None] * load_below + ha[:, None] * load_above
    halves, own_loads = {}, {}
    for j, junction in zip(body_nodes, junctions):
        # each half cell's own slope term, one-sided: a y' with a = h/2 G - (T change over it)
        a_below = hb[j] * Gb[j] - (Tb[j] - T_mid[j])
        a_above = ha[j] * Ga[j] - (T_mid[j + 1] - Ta[j])
        lower[j] = -T_mid[j] / h[j] + a_below / h[j]
        upper[j] = -T_mid[j + 1] / h[j + 1] - a_above / h[j + 1]
        gust = junction.gust_loads() @ signals.gust  # the body's own loads (3, n_in)
        if isinstance(junction, RigidJunction):  # each half cell moves with its attachment
            halves[j] = ((-lower[j], hb[j] * mb[j], hb[j] * cb[j], hb[j] * eb[j],
                          hb[j] * load_below[j]),
                         (-upper[j], ha[j] * ma[j], ha[j] * ca[j], ha[j] * ea[j],
                          ha[j] * load_above[j]))
            own_loads[j] = gust
            continue
        load[j] += junction._direction @ gust
        diagonal[j] += -a_below / h[j] + a_above / h[j + 1] + junction.stiffness
        mass[j] += junction.mass
        damping[j] += junction.damping
    top = (Tb[-1] - 0.5 * h[-1] * Gb[-1]) / h[-1]
    top_cell = 0.5 * h[-1] * eb[-1]
    anchor = -lower[0] * signals.anchor
    return dict(h=(h[0], h[-1]), mass=mass, damping=damping, lower=lower, diagonal=diagonal,
                upper=upper, top=top, top_cell=top_cell, load=load, anchor=anchor,
                halves=halves, own_loads=own_loads)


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


def _realise(Cz, Kz, Bz, outputs, solve, in_names, out_names):
    """State-space matrices of ``Mz z'' + Cz z' + Kz z = B0 u + B1 u' + B2 u''`` with the
    outputs ``O0 z + O1 z' + O2 z'' + D0 u + D1 u' + D2 u''`` (the module docstring's shift;
    ``solve`` applies ``Mz^-1``); a CaseError for an output that responds to an input's rate
    or acceleration."""
    O0, O1, O2, D = outputs
    Bz, D = (X if X.ndim == 3 else np.stack([X, 0 * X, 0 * X]) for X in (np.asarray(Bz),
                                                                            np.asarray(D)))
    MK, MC = solve(Kz), solve(Cz)
    MB0, MB1, MB2 = (solve(X) for X in Bz)
    P = MB2
    E = MB1 - MC @ P
    rate = O1 @ P + O2 @ E + D[1]
    acceleration = O2 @ P + D[2]
    scale = max(np.abs(O0).max(), np.abs(O1).max(), np.abs(O2).max(), 1.0)
    bad = np.argwhere((np.abs(rate) > 1e-9 * scale) | (np.abs(acceleration) > 1e-9 * scale))
    if bad.size:
        out, inp = out_names[bad[0][0]], in_names[bad[0][1]]
        raise CaseError("outputs", out, f"an output that does not follow the rate of {inp}: "
                        f"the paper's lumped model holds the cable inextensible, so {out} "
                        "follows the winch's speed or acceleration (an improper transfer); "
                        "choose other outputs, in_plane='coupled' (elastic links) or the "
                        "exact response")
    size = MK.shape[0]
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

    parts = _chain_lumped if model.equilibrium.system.cable.bodies else _plain_lumped
    Mz, Cz, Kz, Bz, outputs_, coords, in_names, out_names, solve = parts(
        model, plane, N, inputs, outputs)
    A, B, C, D = _realise(Cz, Kz, Bz, outputs_, solve, in_names, out_names)
    states = coords + [f"{c}_dot" for c in coords]
    if name is None:
        name = f"{model.equilibrium.system.name or 'tethercs'}_{plane}_lumped{N}"
    return control.StateSpace(A, B, C, D, inputs=list(in_names), outputs=list(out_names),
                              states=states, name=_system_name(name))


def _plain_lumped(model, plane, N, inputs, outputs):
    """The second-order matrices, output maps, names and mass solve of a plain cable."""
    pm = model.plane(plane)
    signals = model.signals(plane)
    if inputs is None:  # the winch only when asked for: some outputs follow its rate
        inputs = [n for n in signals.input_names if n != "winch_l"]
    signals = signals.select(inputs, outputs)
    cab = _cable_matrices(pm.cable, N, signals)
    Mz, Cz, Kz, Bz = _assemble(pm, cab, signals)
    nc, n = N - 1, pm.M.shape[0]
    coords = [f"{_NODE_NAME[plane]}_{i}" for i in range(1, N)] + list(pm.coordinates)

    def solve(X):
        return _solve_mass(Mz, nc, X)

    return (Mz, Cz, Kz, _winch_inputs(Bz, n, signals), _output_matrices(signals, nc, n, cab["h"]),
            coords, signals.input_names, signals.output_names, solve)


class _Layout:
    """The coordinates z of a lumped chain with bodies along it, from the anchor up: each
    station's node (a point body's too) or a rigid body's coordinates, then the top body's.

    ``lower[i]`` and ``upper[i]`` map z to the displacement at station i (0: the anchor, which
    does not move here; N: the attachment point A) as the cable below and above it sees it:
    one node's, or a rigid body's attachment (``y = attachment map . q``).
    """

    def __init__(self, N, rigid, n_top):
        self.index, count = [], 0
        for j in range(N - 1):
            size = rigid[j].M.shape[0] if j in rigid else 1
            self.index.append(slice(count, count + size) if j in rigid else count)
            count += size
        self.top, self.size = count, count + n_top
        self.free = np.array([j for j in range(N - 1) if j not in rigid], dtype=int)
        self.rows = np.array([self.index[j] for j in self.free], dtype=int)
        self.lower, self.upper = np.zeros((N + 1, self.size)), np.zeros((N + 1, self.size))
        self.lower[self.free + 1, self.rows] = self.upper[self.free + 1, self.rows] = 1.0
        for j, junction in rigid.items():
            self.lower[j + 1, self.index[j]] = junction._lower
            self.upper[j + 1, self.index[j]] = junction._upper
        self.lower[N, self.top] = self.upper[N, self.top] = 1.0


def _assemble_chain(pm, cab, signals, layout, rigid):
    """:func:`_assemble` on the coordinates of a :class:`_Layout`: free nodes' rows by their
    neighbours' displacements as the cable sees them, a rigid body's rows its Newton-Euler
    equations plus each half cell's row carried by its attachment's map."""
    L, U, size = layout.lower, layout.upper, layout.size
    Mz, Cz, Kz = (np.zeros((size, size)) for _ in range(3))
    Bz = np.zeros((size, len(signals.inputs)))
    f, rows = layout.free, layout.rows
    Bz[rows] = cab["load"][f]
    Mz[rows, rows] = cab["mass"][f]
    Cz[rows, rows] = cab["damping"][f]
    Kz[rows] = (cab["lower"][f, None] * U[f] + cab["diagonal"][f, None] * L[f + 1]
                + cab["upper"][f, None] * L[f + 2])
    for j, junction in rigid.items():
        q = layout.index[j]
        for (coef, mass, damping, stiffness, load), own, other, arm in (
                (cab["halves"][j][0], L[j + 1], U[j], junction._lower),
                (cab["halves"][j][1], U[j + 1], L[j + 2], junction._upper)):
            Mz[q] += mass * np.outer(arm, own)
            Cz[q] += damping * np.outer(arm, own)
            Kz[q] += np.outer(arm, coef * (own - other) + stiffness * own)
            Bz[q] += np.outer(arm, load)
        Bz[q] += cab["own_loads"][j]
        Mz[q, q] += junction.M
        Cz[q, q] += junction.C
        Kz[q, q] += junction.K
    t, N = layout.top, L.shape[0] - 1
    body = slice(t, size)
    Mz[body, body] += pm.M
    Cz[body, body] += pm.C
    Kz[body, body] += pm.K
    Mz[t, t] += cab["mass"][-1]
    Cz[t, t] += cab["damping"][-1]
    Kz[t] += cab["top"] * (L[N] - U[N - 1]) + cab["top_cell"] * L[N]
    Bz[body] += signals.body_load
    Bz[t] += cab["load"][-1]
    # the moving anchor pulls the first station, a node or a rigid body's lower attachment
    first = rigid[0]._lower[:, None] if 0 in rigid else 1.0
    Bz[layout.index[0]] += first * cab["anchor"]
    return Mz, Cz, Kz, Bz


def _chain_output_matrices(signals, layout, h):
    """:func:`_output_matrices` on a :class:`_Layout`'s coordinates (the slopes at the ends
    from the displacements the end links see)."""
    L, U, t = layout.lower, layout.upper, layout.top
    N = L.shape[0] - 1
    O0, O1, O2 = (np.zeros((len(signals.outputs), layout.size)) for _ in range(3))
    O0[:, t:], O1[:, t:], O2[:, t:] = signals.output_state
    D = np.array(signals.output_input, dtype=float)
    at_anchor, at_top = signals.output_slope[:, 0], signals.output_slope[:, 1]
    O0 += np.outer(at_anchor, 4 * L[1] - L[2]) / (2 * h[0])
    D -= np.outer(at_anchor * 3 / (2 * h[0]), signals.anchor)
    O0 += np.outer(at_top, 3 * L[N] - 4 * U[N - 1] + U[N - 2]) / (2 * h[1])
    if N == 2:  # U[0] is the anchor
        D += np.outer(at_top / (2 * h[1]), signals.anchor)
    return O0, O1, O2, D


def _chain_lumped(model, plane, N, inputs, outputs):
    """The second-order matrices, output maps and names of a plane with bodies along the
    cable: the top body's signals and each body's own."""
    system = model.equilibrium.system
    line = model.plane(plane).cable
    junctions = junctions_of(line)
    lengths, stations = link_lengths(system.cable, N)
    rigid = {int(j): jn for j, jn in zip(stations, junctions) if isinstance(jn, RigidJunction)}
    top, bodies_in, bodies_out = _chain_signals(model, plane, inputs, outputs)
    cab = _junction_cable_matrices(line, lengths, stations, junctions, top)
    pm = model.plane(plane)
    layout = _Layout(N, rigid, pm.M.shape[0])
    Mz, Cz, Kz, Bz = _assemble_chain(pm, cab, top, layout, rigid)
    O0, O1, O2, D = _chain_output_matrices(top, layout, cab["h"])
    # the bodies' own: a force on a body's node (its component along the normal) or on a
    # rigid body's coordinates; a node's displacement (times the normal's component) or a
    # rigid body's coordinate
    Bb, Ob = np.zeros((layout.size, len(bodies_in))), np.zeros((len(bodies_out), layout.size))
    for c, (_, k, coef, part) in enumerate(bodies_in):
        Bb[_coordinate(layout, stations[k], part), c] = coef
    for r, (_, k, coef, part) in enumerate(bodies_out):
        Ob[r, _coordinate(layout, stations[k], part)] = coef
    zeros = np.zeros((len(bodies_out), layout.size))
    maps = (np.vstack([O0, Ob]), np.vstack([O1, zeros]), np.vstack([O2, zeros]),
            np.block([[D, np.zeros((D.shape[0], len(bodies_in)))],
                      [np.zeros((len(bodies_out), D.shape[1] + len(bodies_in)))]]))
    coords = _chain_coordinates(system, plane, layout, stations, pm)
    in_names = list(top.input_names) + [s.name for s, *_ in bodies_in]
    out_names = list(top.output_names) + [s.name for s, *_ in bodies_out]
    order_in, order_out = _asked_order(inputs, in_names), _asked_order(outputs, out_names)
    Bz = np.hstack([Bz, Bb])[:, order_in]
    maps = (maps[0][order_out], maps[1][order_out], maps[2][order_out],
            maps[3][np.ix_(order_out, order_in)])
    def solve(X):  # a rigid body's block among the nodes: dense (bodies are few)
        return np.linalg.solve(Mz, X) if rigid else _solve_mass(Mz, layout.top, X)

    return (Mz, Cz, Kz, Bz, maps, coords, [in_names[i] for i in order_in],
            [out_names[i] for i in order_out], solve)


def _coordinate(layout, station, part):
    """The coordinate of a body's node (``part`` None) or of a rigid body's ``part``."""
    index = layout.index[station]
    return index if part is None else index.start + part


def _chain_coordinates(system, plane, layout, stations, pm):
    """Coordinate names: nodes by station, a rigid body's by its name, the top body's."""
    var = _NODE_NAME[plane]
    names = [f"{var}_{j + 1}" for j in range(len(layout.index))]
    for body, j in zip(system.cable.bodies, stations):
        if body.is_rigid:
            names[j] = [f"{body.name}_{c}" for c in _RIGID_COORDINATES[plane]]
    flat = [n for item in names for n in ([item] if isinstance(item, str) else item)]
    return flat + list(pm.coordinates)


_RIGID_COORDINATES = {"lateral": ("y_cm", "phi", "psi")}


def _node_normal(state, plane):
    """A point body's node direction on its displacement (x, z, theta) or (y, phi, psi)."""
    if plane == "lateral":
        return np.eye(3)[0]
    angle = kink_bisector(state)
    return np.array([math.sin(angle), -math.cos(angle), 0.0])


def _chain_signals(model, plane, inputs, outputs):
    """The top body's signals and each body's
    own (:func:`tethercs.signals.body_signals`): (Signal, body index, coefficient, rigid
    coordinate or None). A point body's node moves along the normal of its kink's bisector
    (or along y): a force enters, and a displacement is read, by its component along it."""
    from .signals import _signal_indices, body_signals

    system = model.equilibrium.system
    signals = model.signals(plane)
    body_in, body_out = body_signals(system, model.equilibrium.bodies, plane)
    normal = [_node_normal(state, plane) for state in model.equilibrium.bodies]
    bodies_in, bodies_out = [], []
    for signal, k, row in body_in:
        rigid = system.cable.bodies[k].is_rigid
        bodies_in.append((signal, k, 1.0 if rigid else normal[k][row], row if rigid else None))
    for signal, k, weights in body_out:
        rigid = system.cable.bodies[k].is_rigid
        bodies_out.append((signal, k, 1.0 if rigid else float(weights @ normal[k]),
                           int(np.argmax(weights)) if rigid else None))
    names = list(signals.input_names) + [s.name for s, *_ in bodies_in]
    _signal_indices(inputs, names, "inputs", plane)  # a clear error for an unknown name
    _signal_indices(outputs, list(signals.output_names) + [s.name for s, *_ in bodies_out],
                    "outputs", plane)
    return signals, bodies_in, bodies_out


def _asked_order(asked, names):
    """Indices of the signals asked for (all by default) in ``names``."""
    if asked is None:
        return list(range(len(names)))
    return [names.index(n) for n in ([asked] if isinstance(asked, str) else asked)]
