"""Which body a mode moves: the bodies' shares of a mode's kinetic energy.

Near a root ``sigma_r`` the exact transfer is dominated by its pole, ``H(s) ~ phi psi^T /
(s - sigma_r)``: the response of every body's displacement and rotation to any input that
excites the mode is its mode shape ``phi``, up to a factor. The transfer with bodies along the
cable (:mod:`tethercs.junction_response`) gives each body's displacement ``X_k`` (its mass
centre and rotation in the plane); each body's kinetic energy is ``|sigma|^2 X_k^H M_k X_k/2``
with its mass matrix ``M_k`` (added mass included: a balloon's air is half its inertia). The
shares name the mode's **dominant body** in the roots tables of systems with bodies along the
cable (the cable's own energy is not counted: for the cable's modes the body that moves most
is named).
"""

from __future__ import annotations

import numpy as np

from .entry_points import transfer
from .junctions import rigid_parts

__all__ = ["body_energy_shares", "TOP_BODY"]

TOP_BODY = "top"  # the name the tables give the top body
_DOFS = {"longitudinal": [0, 2, 4], "lateral": [1, 3, 5]}
_SIGNALS = {"longitudinal": (("F_x", "x_cm"), ("F_z", "z_cm"), ("M_y", "theta")),
            "lateral": (("F_y", "y_cm"), ("M_x", "phi"), ("M_z", "psi"))}
_OFFSET = 1e-7  # relative distance from the root where the transfer is evaluated


def body_energy_shares(system, plane, roots, in_plane=None):
    """Each body's share of the kinetic energy of the modes of ``roots``.

    Parameters
    ----------
    system : TetheredSystem
        With bodies along the cable.
    plane : {"longitudinal", "lateral"}
    roots : complex array_like
        Characteristic roots of the plane [rad/s] (of the theory ``in_plane``).
    in_plane : str, optional
        The longitudinal theory (default the case's).

    Returns
    -------
    names : list of str
        :data:`TOP_BODY`, then the bodies along the cable from the anchor up.
    shares : ndarray, shape (len(roots), len(names))
        Each row sums to 1.
    """
    roots = np.atleast_1d(np.asarray(roots, dtype=complex))
    bodies = system.cable.bodies
    names = [TOP_BODY] + [b.name for b in bodies]
    inputs, outputs = [], []
    for prefix, body in [("", None)] + [(f"{b.name}_", b) for b in bodies]:
        count = 3 if body is None or body.is_rigid else (2 if plane == "longitudinal" else 1)
        inputs += [prefix + f for f, _ in _SIGNALS[plane][:count]]
        outputs += [prefix + o for _, o in _SIGNALS[plane][:count]]
    G = transfer(system, plane, inputs=inputs, outputs=outputs, in_plane=in_plane)
    masses = _mass_matrices(system, plane)
    H = np.moveaxis(np.atleast_3d(G(roots * (1.0 + _OFFSET * 1j) + _OFFSET)), -1, 0)
    shape = H[np.arange(roots.size), :, np.argmax(np.linalg.norm(H, axis=1), axis=1)]
    energy, start = [], 0
    for M in masses:
        X = shape[:, start:start + M.shape[0]]
        energy.append(np.einsum("pi,ij,pj->p", X.conj(), M, X).real)
        start += M.shape[0]
    energy = np.maximum(np.array(energy).T, 0.0)
    return names, energy / np.maximum(energy.sum(axis=1, keepdims=True), 1e-300)


def _mass_matrices(system, plane):
    """Each body's mass matrix on its displacement outputs (added mass included)."""
    from .linear import linearize

    dofs = _DOFS[plane]
    model = linearize(system)
    out = [np.asarray(model.plane(plane).M6, float)[np.ix_(dofs, dofs)]]
    eq = model.equilibrium
    for body, state in zip(system.cable.bodies, eq.bodies):
        if body.is_rigid:
            out.append(rigid_parts(body, state, system)[0][0][np.ix_(dofs, dofs)])
        else:
            count = 2 if plane == "longitudinal" else 1
            out.append((body.mass + body.added_mass) * np.eye(count))
    return out
