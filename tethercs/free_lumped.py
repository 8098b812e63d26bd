"""The lumped-mass state-space model of a free system (both ends free, paper's theory).

The line is cut into ``N`` equal links; node 0 is the lower body, node ``N`` the top body's
attachment. Each link carries its tension (the statics at its middle) and its skin friction
``f h`` along itself; each node half of the line's mass on either side. In one horizontal plane
node ``j`` obeys

    m_j x_j'' = T_j (x_{j+1} - x_j)/h - T_{j-1} (x_j - x_{j-1})/h
                + f_j (x_{j+1} - x_j)/2 + f_{j-1} (x_j - x_{j-1})/2,

the discrete ``m y_tt = (T y_s)_s + f y_s`` of :mod:`tethercs.free_linear`; the lower body
adds its mass and drag damping at node 0, the top body its ``M, C, K`` on ``(x_A, theta)``.
Roots and responses converge to the exact ones at second order in ``1/N``.

On a glide path the motion along the path joins the longitudinal plane (the lift's speed
derivatives, the stream's turn, the curved line's tension): the longitudinal lumped model is
then the linearisation of the nonlinear lumped-mass model (:mod:`tethercs.free_nonlinear`)
at its steady glide, the nodes moving along and across the path, the bodies' static curves
differentiated exactly (the complex step).
"""

from __future__ import annotations

import numpy as np

from .errors import CaseError
from .free_glide import glide_field
from .free_linear import FreeLinearModel, free_linearize, plane_sign
from .free_nonlinear import FreeFlightModel
from .free_response import _selected, free_signals
from .signals import _system_name
from .validation import check_plane

__all__ = ["free_lumped_ss", "free_lumped_matrices", "glide_lumped_ss"]

GLIDE_STRETCH = 1e-7  # the glide's lumped links: inextensible to the roots' 1e-7


def free_lumped_matrices(plane_model, elements):
    """``M, C, K`` on ``(x_0 .. x_{N-1}, x_A, theta)`` and the line's link length."""
    pm, n = plane_model, int(elements)
    h = pm.cable.length / n
    mid = (np.arange(n) + 0.5) * h
    tension, _, mass, _ = pm.cable.coefficients(mid)
    friction = pm.cable.friction(mid)
    low = pm.lower
    size = n + 2 + int(low.is_rigid)  # a rigid lower body's rotation last
    M, C, K = (np.zeros((size, size)) for _ in range(3))
    node_mass = np.zeros(n + 1)
    node_mass[:-1] += 0.5 * mass * h
    node_mass[1:] += 0.5 * mass * h
    M[np.arange(n), np.arange(n)] = node_mass[:-1]
    dofs = [0, n + 2][:low.M.shape[0]]  # the lower body's attachment (node 0), rotation
    top, lower = np.ix_([n, n + 1], [n, n + 1]), np.ix_(dofs, dofs)
    for matrix, body, part in ((M, pm.M, top), (C, pm.C, top), (K, pm.K, top),
                               (M, low.M, lower), (C, low.C, lower), (K, low.K, lower)):
        matrix[part] += body
    M[n, n] += node_mass[-1]  # the last half link moves with the attachment
    links = np.arange(n)  # link j between nodes j and j + 1 (node n is x_A)
    stiff, turn = tension / h, 0.5 * friction  # turn: each node's half of f (x_{j+1} - x_j)
    np.add.at(K, (links, links), stiff + turn)
    np.add.at(K, (links, links + 1), -stiff - turn)
    np.add.at(K, (links + 1, links), -stiff + turn)
    np.add.at(K, (links + 1, links + 1), stiff - turn)
    return M, C, K, h


def free_lumped_ss(sys, plane, elements=40, *, inputs=None, outputs=None, name=None):
    """The lumped-mass state-space model of one horizontal plane of a free system.

    Parameters
    ----------
    sys : TetheredSystem or FreeLinearModel
        With ``lower_end.kind = "free"``.
    plane : {"longitudinal", "lateral"}
    elements : int
        Links N of the line (>= 2).
    inputs, outputs : str or list of str, optional
        The names of :func:`tethercs.free_response.free_signals`; ``<lower>_slope`` is the
        first link's angle.
    name : str, optional

    Returns
    -------
    control.StateSpace
        ``2 (N + 2)`` states (one more pair for a rigid lower body's rotation): the nodes' and
        the bodies' displacements, then their rates. On a glide path the longitudinal plane
        is :func:`glide_lumped_ss`.
    """
    import control

    check_plane(plane)
    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) \
            or not 2 <= elements <= 5000:
        raise CaseError("elements", elements, "an integer from 2 to 5000")
    system = getattr(getattr(sys, "equilibrium", None), "system", sys)
    if glide_field(system) is not None:
        return glide_lumped_ss(system, plane, elements, inputs=inputs, outputs=outputs,
                               name=name)
    lin = sys if isinstance(sys, FreeLinearModel) else free_linearize(sys)
    pm = lin.plane(plane)
    n = int(elements)
    M, C, K, h = free_lumped_matrices(pm, n)
    size = M.shape[0]
    k, arm = plane_sign(plane), pm.attachment_depth
    names_in, names_out = free_signals(pm)
    loads = np.zeros((size, len(names_in)))  # F, M at the top; F (and M) on the lower body
    loads[n, 0], loads[n + 1, 0], loads[n + 1, 1], loads[0, 2] = 1.0, -k * arm, 1.0, 1.0
    reads = np.zeros((len(names_out), size))  # x_cm, rotation, x_A, lower x, slope, (turn)
    reads[0, n], reads[0, n + 1] = 1.0, -k * arm
    reads[1, n + 1], reads[2, n], reads[3, 0] = 1.0, 1.0, 1.0
    reads[4, :3] = np.array([-3.0, 4.0, -1.0]) / (2.0 * h)  # second order at the foot
    if pm.lower.is_rigid:
        depth = pm.lower.attachment_depth
        loads[n + 2, 2], loads[n + 2, 3] = -k * depth, 1.0
        reads[3, n + 2], reads[5, n + 2] = -k * depth, 1.0
    A = np.block([[np.zeros((size, size)), np.eye(size)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    B = np.vstack([np.zeros(loads.shape), np.linalg.solve(M, loads)])
    Cm = np.hstack([reads, np.zeros((len(names_out), size))])
    rows, cols = _selected(outputs, names_out, "outputs"), _selected(inputs, names_in,
                                                                      "inputs")
    coords = [f"x{j}" for j in range(n)] + list(pm.coordinates)
    coords += [f"{pm.lower.name}_{pm.coordinates[1]}"] if pm.lower.is_rigid else []
    states = coords + [f"{c}_dot" for c in coords]
    return control.ss(A, B[:, cols], Cm[rows], np.zeros((len(rows), len(cols))),
                      inputs=[names_in[i] for i in cols], outputs=[names_out[i] for i in rows],
                      states=states,
                      name=_system_name(name) if name else f"free_{plane}_lumped{n}")


def glide_lumped_ss(sys, plane="longitudinal", elements=40, *, inputs=None, outputs=None,
                    name=None):
    """The lumped-mass state-space model of a free system's longitudinal plane on a glide
    path: the nonlinear lumped-mass model linearised at its steady glide.

    Parameters
    ----------
    sys : TetheredSystem
        A free system that glides (:func:`tethercs.free_glide.glide_field`).
    plane : {"longitudinal"}
        The plane of the path and the lift (the lateral plane's lumped model is not built).
    elements : int
        Links N of the line (2 to 2000).
    inputs, outputs : str or list of str, optional
        Of :class:`tethercs.free_nonlinear.FreeFlightModel`'s names: ``F_x, F_z, M_y``
        (top body), ``<lower>_F_x, <lower>_F_z`` (a rigid lower body ``<lower>_M_y`` too);
        ``x_cm, z_cm, theta, x_A, <lower>_x_cm, <lower>_z_cm, <lower>_slope`` (a rigid lower
        body ``<lower>_theta``), ``x`` forward along the path's horizontal, ``z`` up.
    name : str, optional

    Returns
    -------
    control.StateSpace
        ``2 (2 N + 3)`` states (a point lower body; a rigid one 2 (2 N + 5)): the nodes'
        forward positions and heights, the bodies' ``X, Z, theta``, then their rates. Its
        links stretch by 1e-7 at the largest tension, so the state matrix holds their fast
        axial modes (4e7 rad/s with 40 links on ``parafoil_payload``'s 6 m riser): for its
        roots take ``FreeFlightModel(sys, N, stretch=1e-7).eigenvalues()``, which solves them
        accurately; for a small model, :func:`tethercs.lumped.balanced_truncation`.
    """
    import control

    if plane != "longitudinal":
        check_plane(plane)
        raise CaseError("plane", plane, "'longitudinal' for the lumped model of a glide "
                        "path (the plane of the path and the lift; the lateral plane's lumped "
                        "model is not built yet)")
    model = FreeFlightModel(sys, int(elements), GLIDE_STRETCH)
    rows = _selected(outputs, model.output_names, "outputs")
    cols = _selected(inputs, model.input_names, "inputs")
    A, B, C, D = model.jacobians()
    return control.ss(A, B[:, cols], C[rows], D[np.ix_(rows, cols)],
                      inputs=[model.input_names[i] for i in cols],
                      outputs=[model.output_names[i] for i in rows], states=model.state_names,
                      name=_system_name(name) if name else f"free_{plane}_glide_lumped{model.n}")
