"""The exact frequency response of a free system, each body's signals (paper's theory).

In one horizontal plane the cable's displacement is ``y = alpha u + beta v``, ``u`` and ``v``
the solutions started at the foot from ``(1, 0)`` and ``(0, 1)``; with the top body's
coordinates ``(x_A, theta)`` four linear equations hold at each ``sigma``:

* the lower body: ``Z alpha - T(0) beta = F_lower`` (its force balance, ``y(0) = alpha``,
  ``y'(0) = beta``);
* the attachment: ``alpha u(L) + beta v(L) = x_A``;
* the top body: ``B(sigma) q + T0 y'(L) e1 = Q``, ``Q`` the generalised forces of a force at
  its mass centre ``(F, -k a F)`` and of a moment ``(0, M)``.

Signals (longitudinal; lateral with y, phi, M_x): inputs ``F_x``, ``M_y`` (top body) and
``<lower>_F_x`` (the lower body's name); outputs ``x_cm``, ``theta``, ``x_A`` (the top
body) and ``<lower>_x_cm``, ``<lower>_slope``: the lower body's displacement and the line's
angle at it (a gondola hung from the line points with it).
"""

from __future__ import annotations

import numpy as np

from .errors import CaseError
from .free_exact import free_characteristic
from .free_glide_linear import GlideLinearModel
from .free_linear import FreeLinearModel, free_linearize, plane_sign
from .frequency import _check_omega
from .signals import _system_name
from .validation import check_order, check_plane

__all__ = ["free_frequency_response", "free_signals", "free_response_matrix", "glide_signals",
           "glide_response_matrix"]

_NAMES = {"longitudinal": ("F_x", "M_y", "x_cm", "theta", "x_A", "x"),
          "lateral": ("F_y", "M_x", "y_cm", "phi", "y_A", "y")}


def free_signals(plane_model):
    """(input names, output names) of one plane of a free system; a rigid lower body adds its
    moment and its rotation (``<lower>_M_y``, ``<lower>_theta``: the payload's pointing)."""
    force, moment, cm, rotation, attach, axis = _NAMES[plane_model.plane]
    low = plane_model.lower.name
    inputs = (force, moment, f"{low}_F_{axis}")
    outputs = (cm, rotation, attach, f"{low}_{axis}_cm", f"{low}_slope")
    if plane_model.lower.is_rigid:
        inputs, outputs = inputs + (f"{low}_{moment}",), outputs + (f"{low}_{rotation}",)
    return inputs, outputs


def free_response_matrix(function, sigma):
    """The transfer matrix at complex ``sigma``: shape ``sigma.shape + (outputs, inputs)``
    in the order of :func:`free_signals`."""
    pm = function.model
    sigma = np.atleast_1d(np.asarray(sigma, dtype=complex)).ravel()
    (a, b, c, d), log_scale = function.chain.propagator(sigma)
    scale = np.exp(log_scale)
    k, arm = plane_sign(pm.plane), pm.attachment_depth
    low, T0 = pm.lower, pm.tension_top
    rigid = int(low.is_rigid)
    x = sigma[:, None, None]
    B, BL = ((m.M * x + m.C) * x + m.K for m in (pm, low))
    # unknowns: (alpha, beta) * scale, x_A, theta, (the lower body's rotation * scale)
    A = np.zeros((sigma.size, 4 + rigid, 4 + rigid), complex)
    A[:, 0, 0], A[:, 0, 1] = BL[:, 0, 0], -low.tension  # the lower body's force balance
    A[:, 1, 0], A[:, 1, 1], A[:, 1, 2] = a, b, -1.0  # the attachment: y(L) = x_A
    A[:, 2, 0], A[:, 2, 1] = T0 * c, T0 * d  # the top body, the cable's pull T0 y'(L)
    A[:, 2:4, 2:4] = B
    R = np.zeros((sigma.size, 4 + rigid, 3 + rigid), complex)
    R[:, 2, 0], R[:, 3, 0], R[:, 3, 1] = 1.0, -k * arm, 1.0  # F at the top's centre, M
    R[:, 0, 2] = scale  # F at the lower body (its centre)
    if rigid:  # its rotation's row and column, and its moment
        A[:, 0, 4], A[:, 4, 0], A[:, 4, 4] = BL[:, 0, 1], BL[:, 1, 0], BL[:, 1, 1]
        R[:, 4, 2], R[:, 4, 3] = -k * low.attachment_depth * scale, scale
    X = np.linalg.solve(A, R)
    alpha, beta = X[:, 0] / scale[:, None], X[:, 1] / scale[:, None]
    x_A, theta = X[:, 2], X[:, 3]
    rows = [x_A - k * arm * theta, theta, x_A, alpha, beta]
    if rigid:
        turn = X[:, 4] / scale[:, None]
        rows[3] = alpha - k * low.attachment_depth * turn
        rows.append(turn)
    return np.stack(rows, axis=1)


def free_frequency_response(sys, omega, plane, inputs=None, outputs=None, *, tolerance=None,
                            segments=None, order=None, name=None):
    """The exact frequency response of one horizontal plane of a free system.

    Parameters
    ----------
    sys : TetheredSystem or FreeLinearModel
        With ``lower_end.kind = "free"``.
    omega : array_like
        Frequencies [rad/s], finite and >= 0.
    plane : {"longitudinal", "lateral"}
    inputs, outputs : str or list of str, optional
        Signal names (default all; see :func:`free_signals`).
    tolerance, segments, order
        The cable integration (see :func:`tethercs.free_characteristic`); the highest
        frequency is among the accuracy probes.
    name : str, optional

    Returns
    -------
    control.FrequencyResponseData
        Forces in N, moments in N m, displacements in m, angles in rad.
    """
    import control

    check_plane(plane)
    omega = _check_omega(omega)
    if not np.all(omega > 0):
        raise CaseError("omega", 0.0, "frequencies > 0 for a free system: its position is a "
                        "root at zero, so a steady force moves it without bound")
    lin = sys if isinstance(sys, (FreeLinearModel, GlideLinearModel)) else free_linearize(sys)
    f = free_characteristic(lin, plane, tolerance=tolerance, segments=segments,
                            order=4 if order is None else check_order(order),
                            probes=[1j * float(omega.max())])
    glide = getattr(lin, "is_glide", False)
    names_in, names_out = (glide_signals if glide else free_signals)(f.model)
    rows, cols = _selected(outputs, names_out, "outputs"), _selected(inputs, names_in,
                                                                      "inputs")
    H = (glide_response_matrix if glide else free_response_matrix)(f, 1j * omega)
    H = H[:, rows][:, :, cols]
    return control.FrequencyResponseData(
        np.moveaxis(H, 0, -1), omega, inputs=[names_in[i] for i in cols],
        outputs=[names_out[i] for i in rows],
        name=None if name is None else _system_name(name))


def _selected(given, names, what):
    if given is None:
        return list(range(len(names)))
    given = [given] if isinstance(given, str) else list(given)
    for g in given:
        if g not in names:
            raise CaseError(what, g, f"signals of this plane: {', '.join(names)}")
    return [names.index(g) for g in given]


# -- the glide path ---------------------------------------------------------------------
# Flight-frame components (x forward, y starboard, z down) of each body's force rows and
# rotations, with the signs of the signals' axes (z up, as the statics' profile).
_GLIDE_FORCES = {"longitudinal": (("F_x", 0, 1.0), ("F_z", 2, -1.0)),
                 "lateral": (("F_y", 1, 1.0),)}
_GLIDE_MOMENTS = {"longitudinal": (("M_y", 4, 1.0),), "lateral": (("M_x", 3, 1.0),
                                                                   ("M_z", 5, 1.0))}
_GLIDE_TURNS = {"M_x": "phi", "M_y": "theta", "M_z": "psi"}


def _glide_channels(plane_model):
    """Per body (top, lower): its prefix, (name, flight-frame component, sign) of its forces
    and its moments (a point body has none)."""
    plane = plane_model.plane
    out = []
    for (end, _, _), prefix in zip(plane_model.ends, ("", f"{plane_model.ends[1][0].name}_")):
        moments = _GLIDE_MOMENTS[plane] if end.rigid else ()
        out.append((prefix, _GLIDE_FORCES[plane], moments))
    return out


def glide_signals(plane_model):
    """(input names, output names) of one plane of a gliding free system.

    Inputs: forces on each body at its mass centre and moments on a rigid one (``F_x``,
    ``F_z`` up, ``M_y`` nose up in the plane of the path; ``F_y`` to starboard, ``M_x``,
    ``M_z`` across it), the lower body's prefixed with its name. Outputs: each body's mass
    centre (``x_cm``, ``z_cm`` up; ``y_cm``) and rotation (``theta``; ``phi``, ``psi``), the
    top attachment (``x_A``, ``z_A``; ``y_A``) and the line's angle at the lower body
    (``<lower>_slope``: ``zeta'(0)`` or ``y'(0)``).
    """
    inputs, outputs = [], []
    for k, (prefix, forces, moments) in enumerate(_glide_channels(plane_model)):
        inputs += [prefix + name for name, *_ in forces + moments]
        outputs += [f"{prefix}{name[-1]}_cm" for name, *_ in forces]
        outputs += [prefix + _GLIDE_TURNS[name] for name, *_ in moments]
        if k == 0:
            outputs += [f"{name[-1]}_A" for name, *_ in forces]
    lower = plane_model.ends[1][0].name
    return tuple(inputs), tuple(outputs + [f"{lower}_slope"])


def glide_response_matrix(function, sigma):
    """The transfer matrix of a gliding system's plane at complex ``sigma``: shape
    ``sigma.shape + (outputs, inputs)`` in the order of :func:`glide_signals` (the plane's
    matrix solved for each body's forces and moments)."""
    pm = function.model
    sigma = np.atleast_1d(np.asarray(sigma, dtype=complex)).ravel()
    A, _, _, size = function.scaled_matrix(function.chain.top_state(sigma, False), sigma)
    channels = _glide_channels(pm)
    R = np.zeros((len(pm.rows), sum(len(f) + len(m) for _, f, m in channels)))
    column = 0
    for who, (_, forces, moments) in zip(("top", "lower"), channels):
        for _, k, sign in forces + moments:
            R[pm.rows.index(f"{who} {k}"), column] = sign
            column += 1
    X = np.linalg.solve(A, R[None] / size[:, :, None])  # (points, unknowns, inputs)
    X = np.moveaxis(X, 1, -1)  # unknowns last
    outputs = []
    for who, (prefix, forces, moments) in zip(("top", "lower"), channels):
        end = pm.ends[0 if who == "top" else 1][0]
        d, eps = pm.motion(X, who)
        centre = d + eps @ end.Q[3:].T  # r = d + S eps
        outputs += [sign * centre[..., k] for _, k, sign in forces]
        outputs += [eps[..., k - 3] for _, k, _ in moments]
        if who == "top":
            outputs += [sign * d[..., k] for _, k, sign in forces]
    q = "zeta' lower" if pm.plane == "longitudinal" else "y' lower"
    outputs.append(X[..., pm.unknowns.index(q)])
    return np.stack(outputs, axis=1)
