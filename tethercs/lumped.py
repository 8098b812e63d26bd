"""Lumped models as python-control StateSpace objects: the entry point and what serves them.

:func:`lumped_ss` asks the plane's cable theory for its lumped reduction: the paper's theory
gives the string of masses of :mod:`tethercs.string_lumped` (finite volumes of the same line
equation the exact model integrates, converging to it at second order in the element length),
the curvature-coupled theory the linearised nonlinear lumped-mass model. Beside it: the
equilibrium state of a lumped model under static loads (:func:`static_state`), balanced
truncation to a few states (:func:`balanced_truncation`), and StateSpace files
(:func:`save_statespace`, :func:`load_statespace`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .display import Table, rich_display
from .errors import CaseError, TethercsError
from .string_lumped import string_lumped  # noqa: F401  (its old home)
from .free_lumped import free_lumped_ss
from .theories import theory_for
from .validation import check_elements, check_plane

__all__ = ["lumped_ss", "balanced_truncation", "BalancedTruncation", "save_statespace",
           "load_statespace", "static_state"]


def lumped_ss(sys, plane, elements=40, *, inputs=None, outputs=None, name=None, in_plane=None):
    """The lumped-mass state-space model of one plane.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
        A free system (``lower_end.kind = "free"``) gives its own string of masses with both
        ends free (:func:`tethercs.free_lumped.free_lumped_ss`).
    plane : {"longitudinal", "lateral"}
    elements : int
        Number N of cable elements (>= 2). Eigenvalues and responses converge to the exact
        model at second order in 1/N.
    inputs, outputs : str or list of str, optional
        Signal names (default all); the same names as :func:`tethercs.frequency_response`.
    name : str, optional
        System name (default ``<case name>_<plane>_lumped<N>``).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable theory of the longitudinal plane (default ``sys.analysis.in_plane``):
        the paper's string of masses, or the linearised nonlinear lumped-mass model (normal
        and tangential motion of each node).

    Returns
    -------
    control.StateSpace
        With named inputs, outputs and states: ``2 (N - 1 + n)`` states for the ``n`` body
        coordinates of the plane (the paper's string of masses; a rigid body along the cable
        replaces its node by its own coordinates). With bodies along the cable, each body's
        own inputs and outputs follow the top body's (named as in the exact response).

    Raises
    ------
    CaseError
        For a bad plane, element count or signal name.

    Notes
    -----
    Do not compute stability margins on a loop around the full model:
    ``control.stability_margins`` converts it to a transfer function whose polynomials (degree
    80 for 40 elements) overflow. For a PID on ``theta`` through ``M_y`` with 40 elements it
    returned gain margin 0.92 and phase margin 5.6 deg, against inf and 26.34 deg on the exact
    FRD. Use the exact FRD (:func:`tethercs.frequency_response`), this model's
    ``control.frequency_response(G, omega)``, or :func:`balanced_truncation` to about ten
    states, which all agree to 2e-4.

    Examples
    --------
    >>> import tethercs as tc
    >>> G = tc.lumped_ss(tc.load_case("delaurier1972"), "longitudinal", elements=20)
    >>> G.nstates, G.input_labels[:2]
    (42, ['u_gust', 'w_gust'])
    """
    from .frequency import _linear_model

    check_plane(plane)
    N = check_elements(elements)
    if getattr(sys, "is_free", False):  # both ends free: its own string of masses (the
        # line is straight: the theories agree in its horizontal planes)
        return free_lumped_ss(sys, plane, N, inputs=inputs, outputs=outputs, name=name)
    model = _linear_model(sys)
    return theory_for(model, plane, in_plane).lumped(model, plane, N, inputs, outputs, name)


def static_state(G, **displacements):
    """A state of a lumped model at rest with given body coordinates, the cable in its static
    deflected shape (the initial condition of a release from a displaced position).

    Parameters
    ----------
    G : control.StateSpace
        A model from :func:`lumped_ss` (its state names are used).
    **displacements : float
        Body coordinates by name, e.g. ``zeta_A=1.0`` [m], ``theta=0.01`` [rad]; the others
        are zero.

    Returns
    -------
    ndarray, shape (G.nstates,)

    Raises
    ------
    CaseError
        For a name that is not a body coordinate of the model.
    """
    names = list(G.state_labels)
    size = len(names) // 2
    if len(names) % 2 or names[size:] != [f"{s}_dot" for s in names[:size]]:
        raise CaseError("G", getattr(G, "name", G), "a model from lumped_ss (states: "
                        "positions, then their rates named ..._dot)")
    nodes = [k for k, s in enumerate(names[:size]) if s.rsplit("_", 1)[-1].isdigit()]
    coordinates = [k for k in range(size) if k not in set(nodes)]  # bodies' (along the cable
    body = [names[k] for k in coordinates]                          # too) and the top body's
    for key in displacements:
        if key not in body:
            raise CaseError(key, displacements[key], f"a body coordinate: {', '.join(body)}")
    q = np.array([float(displacements.get(s, 0.0)) for s in body])
    # At rest, the cable rows of dv/dt = -Mz^-1 Kz z vanish: K_cc y_c = -K_cb q.
    stiffness = -np.asarray(G.A)[size + np.array(nodes, dtype=int), :size]
    y = np.linalg.solve(stiffness[:, nodes], -stiffness[:, coordinates] @ q)
    x = np.zeros(len(names))
    x[nodes] = y
    x[coordinates] = q
    return x


@rich_display
@dataclass(frozen=True)
class BalancedTruncation:
    """A balanced truncation of a stable state-space model.

    Attributes
    ----------
    system : control.StateSpace
        The reduced model, same inputs and outputs, states ``balanced_1`` ...
    hankel_singular_values : ndarray
        All Hankel singular values of the full model, decreasing.
    error_bound : float
        Twice the sum of the discarded Hankel singular values: a bound on the largest gain
        (H-infinity norm) of the difference between the full and the reduced model, in the
        units of the outputs per unit input.
    order : int
    """

    system: object
    hankel_singular_values: np.ndarray
    error_bound: float
    order: int

    def _summary(self):
        return (f"{self.order} of {self.hankel_singular_values.size} states, H-infinity "
                f"error <= {self.error_bound:.3e}")

    def _table(self):
        hsv = self.hankel_singular_values
        rows = [(str(k + 1), f"{v:.4e}", "kept" if k < self.order else "discarded")
                for k, v in enumerate(hsv[:self.order + 10])]
        return Table(str(self), ("state", "Hankel singular value", ""), rows)

    def __str__(self):
        hsv = self.hankel_singular_values
        return (f"balanced truncation to {self.order} states of {hsv.size}: H-infinity error "
                f"<= {self.error_bound:.3e} (largest discarded Hankel singular value "
                f"{hsv[self.order] if self.order < hsv.size else 0.0:.3e})")


def _gramian_factor(A, BB):
    """A square root L of the Gramian X (A X + X A^T + BB = 0), X = L L^T."""
    from scipy.linalg import solve_continuous_lyapunov

    X = solve_continuous_lyapunov(A, -BB)
    w, V = np.linalg.eigh(0.5 * (X + X.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def balanced_truncation(G, order):
    """Balanced truncation of a stable model to ``order`` states, with its error bound.

    The square-root method: Gramians from Lyapunov equations (scipy), balanced by the singular
    value decomposition of the product of their square roots, and truncated. The reduced
    model keeps the input and output names.

    Parameters
    ----------
    G : control.StateSpace
        A stable continuous-time model (e.g. from :func:`lumped_ss`).
    order : int
        Number of states kept, from 1 to the number of states.

    Returns
    -------
    BalancedTruncation

    Raises
    ------
    TethercsError
        When the model is not stable (balanced truncation needs finite Gramians).
    CaseError
        For a bad order.
    """
    import control

    from .signals import _system_name

    A, B, C, D = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not (
            1 <= order <= A.shape[0]):
        raise CaseError("order", order, f"an integer from 1 to {A.shape[0]}")
    abscissa = float(np.linalg.eigvals(A).real.max())
    if abscissa >= 0.0:
        raise TethercsError(f"balanced truncation needs a stable model; this one has an "
                            f"eigenvalue with real part {abscissa:.4g} 1/s")
    Lc = _gramian_factor(A, B @ B.T)
    Lo = _gramian_factor(A.T, C.T @ C)
    U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
    r = int(order)
    scale = 1.0 / np.sqrt(hsv[:r])
    right = Lc @ Vt[:r].T * scale
    left = Lo @ U[:, :r] * scale
    reduced = control.StateSpace(left.T @ A @ right, left.T @ B, C @ right, D,
                                 inputs=list(G.input_labels), outputs=list(G.output_labels),
                                 states=[f"balanced_{k}" for k in range(1, r + 1)],
                                 name=_system_name(f"{G.name}_balanced{r}"))
    return BalancedTruncation(reduced, hsv, float(2.0 * hsv[r:].sum()), r)


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------

STATESPACE_FORMATS = (".mat", ".npz", ".json")


def _suffix(path):
    suffix = Path(path).suffix.lower()
    if suffix not in STATESPACE_FORMATS:
        raise CaseError("path", str(path), "a file name ending in .mat (MATLAB), .npz "
                        "(numpy) or .json")
    return suffix


def save_statespace(G, path, **metadata):
    """Write a state-space model to a MATLAB ``.mat``, a numpy ``.npz`` or a ``.json`` file.

    The file holds ``A``, ``B``, ``C``, ``D`` (SI), the names ``inputs``, ``outputs``,
    ``states``, the system ``name`` and any ``metadata`` given as text or numbers; the JSON
    file also maps each input and output to its SI unit (``units``) and keeps the metadata
    under ``metadata``. The ``.npz`` file loads
    with ``numpy.load(path, allow_pickle=False)``. The file is written under a temporary name
    and renamed into place.

    Parameters
    ----------
    G : control.StateSpace
    path : str or Path
        Ending in ``.mat``, ``.npz`` or ``.json``.
    **metadata : str or number
        Extra fields, e.g. ``case="delaurier1972"``, ``plane="lateral"``.

    Returns
    -------
    Path
    """
    path = Path(path)
    suffix = _suffix(path)
    data = {k: np.asarray(getattr(G, k), dtype=float) for k in ("A", "B", "C", "D")}
    names = {"inputs": list(G.input_labels), "outputs": list(G.output_labels),
             "states": list(G.state_labels)}
    extra = {}
    for key, value in metadata.items():
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            raise CaseError(key, value, "text or a number")
        extra[key] = value
    from .files import atomic_open

    with atomic_open(path, "wb") as handle:
        if suffix == ".npz":
            np.savez(handle, **data, **{k: np.array(v, dtype=str) for k, v in names.items()},
                     name=np.array(str(G.name)), **{k: np.array(v) for k, v in extra.items()})
        elif suffix == ".json":
            handle.write(_statespace_json(data, names, str(G.name), extra).encode("utf-8"))
        else:
            from scipy.io import savemat

            cells = {k: np.array(v, dtype=object) for k, v in names.items()}
            savemat(handle, {**data, **cells, "name": str(G.name), **extra})
    return path


def _statespace_json(matrices, names, name, extra):
    """JSON text of a model: matrices as nested lists, names, and the signals' SI units."""
    import json

    from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS

    known = {s.name: s.unit for table in (INPUT_SIGNALS, OUTPUT_SIGNALS)
             for signals in table.values() for s in signals}
    def unit(name):  # a body along the cable's signal: its name, "_", the top body's
        parts = name.split("_")
        return next((known[q] for q in ("_".join(parts[k:]) for k in range(len(parts)))
                     if q in known), "")

    units = {n: unit(n) for n in names["inputs"] + names["outputs"]}
    return json.dumps({"name": name, **{k: v.tolist() for k, v in matrices.items()}, **names,
                       "units": units, "metadata": extra}, indent=1) + "\n"


def load_statespace(path):
    """Read a state-space model written by :func:`save_statespace`.

    Parameters
    ----------
    path : str or Path
        A ``.mat``, ``.npz`` or ``.json`` file.

    Returns
    -------
    control.StateSpace
        With the stored names.
    """
    import control

    path = Path(path)
    suffix = _suffix(path)
    if suffix == ".json":
        import json

        data = json.loads(path.read_text(encoding="utf-8"))
        names = {k: [str(v) for v in data[k]] for k in ("inputs", "outputs", "states")}
        sysname = str(data["name"])
    elif suffix == ".npz":
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
        names = {k: [str(v) for v in data[k].ravel()] for k in ("inputs", "outputs", "states")}
        sysname = str(data["name"])
    else:
        from scipy.io import loadmat

        data = loadmat(path)
        names = {k: [str(np.asarray(v).ravel()[0]) for v in np.asarray(data[k]).ravel()]
                 for k in ("inputs", "outputs", "states")}
        sysname = str(np.asarray(data["name"]).ravel()[0])
    A, B, C, D = (np.atleast_2d(np.asarray(data[k], dtype=float)) for k in "ABCD")
    return control.StateSpace(A, B, C, D, inputs=names["inputs"], outputs=names["outputs"],
                              states=names["states"], name=sysname)
