"""Closed loops on the exact plant: a python-control controller around one plane.

:func:`feedback` closes a linear controller ``K`` (a ``control.TransferFunction`` or
``control.StateSpace``, continuous time) from some outputs of a plane to some of its inputs,
as ``control.feedback`` does: the plant's input is ``e + sign K y``, ``e`` the external input.
The result, a :class:`ClosedLoop`, offers what the open loop does:

* the exact closed-loop characteristic function
  ``chi_cl(s) = chi(s) det(s I - A_K) det(I - sign K(s) G(s))``, written as
  ``chi(s) det [[s I - A_K, -B_K G], [-sign C_K, I - sign D_K G]]`` (a Schur complement), so
  that no controller pole is divided out and none is lost; its certified roots come from
  :func:`tethercs.roots` (the argument principle of :mod:`tethercs.roots` on this function);
* the exact closed-loop frequency response (a ``control.FrequencyResponseData``);
* the lumped closed loop (a ``control.StateSpace``);
* the margins of the exact loop (:func:`tethercs.margins.loop_margins`).

The plant ``G`` comes from the plane's exact transfer (:func:`tethercs.transfer`), which
integrates the cable to a hundredth of the root tolerance: chi and G are two integrations of
the same cable, so each open-loop root leaves a zero-pole pair in chi_cl whose halves lie a
hundredth of the tolerance apart, far inside any cell of the root finder's map (the pair's
winding is zero and seeds no Newton iteration).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .errors import CaseError, TethercsError
from .exact import CharacteristicFunction
from .validation import check_plane, check_tolerance

__all__ = ["feedback", "ClosedLoop", "ClosedLoopFunction", "controller_response",
           "as_controller"]

_TRANSFER_MARGIN = 1e-2  # the plant's integration tolerance relative to the roots'
_POLE_FRACTION = 0.1  # the Cauchy circle of G' over the distance to G's nearest pole
_ABOVE = 400  # frequencies sampled above the region for the loop-gain check


# --------------------------------------------------------------------------------------------
# Controllers
# --------------------------------------------------------------------------------------------

def as_controller(controller, name="controller"):
    """A proper, continuous-time ``control.StateSpace`` of a python-control LTI controller.

    Parameters
    ----------
    controller : control.TransferFunction or control.StateSpace
        Continuous time (``dt`` 0), proper (a PID needs its derivative filter).
    name : str
        The argument's name in error messages.

    Returns
    -------
    control.StateSpace
        With the controller's signal names.

    Raises
    ------
    CaseError
        For anything else, naming what is allowed.
    """
    import control

    if not isinstance(controller, (control.TransferFunction, control.StateSpace)):
        raise CaseError(name, type(controller).__name__, "a control.TransferFunction or "
                        "control.StateSpace (continuous time)")
    if controller.dt not in (0, None):
        raise CaseError(f"{name}.dt", controller.dt, "0: a continuous-time controller "
                        "(tethercs's plants are continuous)")
    if isinstance(controller, control.TransferFunction):
        for i in range(controller.noutputs):
            for j in range(controller.ninputs):
                num, den = (np.trim_zeros(np.atleast_1d(np.asarray(a, float)), "f")
                            for a in (controller.num[i][j], controller.den[i][j]))
                if num.size > den.size:
                    raise CaseError(name, f"the entry ({i}, {j}) of degree {num.size - 1} "
                                    f"over {den.size - 1}", "a proper controller (a PID's "
                                    "derivative needs a filter, kd s / (1 + s tf))")
        A, B, C, D = _realisation(controller)
        ss = control.ss(A, B, C, D, inputs=list(controller.input_labels),
                        outputs=list(controller.output_labels), name=controller.name)
    else:
        ss = controller
    for matrix in (ss.A, ss.B, ss.C, ss.D):
        if not np.all(np.isfinite(matrix)):
            raise CaseError(name, "a matrix with non-finite entries", "finite matrices")
    return ss


def _realisation(tf):
    """(A, B, C, D) of a transfer function; a MIMO one entry by entry (python-control needs
    slycot for a minimal MIMO realisation): every entry's denominator then becomes a
    controller pole, so repeated denominators are repeated closed-loop roots."""
    import control
    from scipy.linalg import block_diag

    if tf.ninputs == tf.noutputs == 1:
        ss = control.ss(tf)
        return ss.A, ss.B, ss.C, ss.D
    parts, B, C = [], [], []
    D = np.zeros((tf.noutputs, tf.ninputs))
    for i in range(tf.noutputs):
        for j in range(tf.ninputs):
            ss = control.ss(control.tf(tf.num[i][j], tf.den[i][j]))
            D[i, j] = float(np.asarray(ss.D).ravel()[0])
            n = ss.A.shape[0]
            if not n:
                continue
            parts.append(np.asarray(ss.A))
            b = np.zeros((n, tf.ninputs))
            b[:, j] = np.asarray(ss.B).ravel()
            c = np.zeros((tf.noutputs, n))
            c[i] = np.asarray(ss.C).ravel()
            B.append(b)
            C.append(c)
    if not parts:
        return np.zeros((0, 0)), np.zeros((0, tf.ninputs)), np.zeros((tf.noutputs, 0)), D
    return block_diag(*parts), np.vstack(B), np.hstack(C), D


def controller_response(K, s):
    """``K(s)`` of a state-space controller at complex ``s`` (flat), shape (P, n_u, n_y)."""
    s = np.asarray(s, dtype=complex).ravel()
    A, B, C, D = (np.asarray(m, float) for m in (K.A, K.B, K.C, K.D))
    out = np.broadcast_to(D.astype(complex), (s.size,) + D.shape).copy()
    if A.shape[0]:
        pencil = s[:, None, None] * np.eye(A.shape[0]) - A
        out += C @ np.linalg.solve(pencil, np.broadcast_to(B, (s.size,) + B.shape))
    return out


# --------------------------------------------------------------------------------------------
# The closed-loop characteristic function
# --------------------------------------------------------------------------------------------

class ClosedLoopFunction(CharacteristicFunction):
    """The closed-loop characteristic function of one plane, with the interface of
    :class:`tethercs.exact.CharacteristicFunction` (what :func:`tethercs.roots` reads).

    ``chi_cl(s) = chi(s) det N(s)``, ``N = [[s I - A_K, -B_K G], [-sign C_K, I - sign D_K G]]``,
    scaled as chi is. chi_cl'/chi_cl adds ``tr(N^-1 N')`` to chi'/chi. The coupled theory's
    plant carries G' through its integration (one evaluation a point); the others take it by
    the 4-point Cauchy formula on a circle of radius 1e-4 max(|s|, pendulum frequency), shrunk
    near an open-loop root (a pole of G) to a tenth of its distance, which ``1/|chi'/chi|``
    measures (error of order (radius/distance)^4: Newton's steps and the phase checks need
    only a few digits of it; a circle around the pole would give a wrong G', and a
    closed-loop root the loop barely moves, close to its open-loop root, would be missed).

    Parameters
    ----------
    open_function : CharacteristicFunction
        The open loop's, at the roots' tolerance.
    loop : ClosedLoop
    """

    def __init__(self, open_function, loop):
        self.open = open_function
        self.loop = loop
        for name in ("model", "time_scale", "plane", "segments", "order", "convergence",
                     "chain", "in_plane", "_M", "_C", "_K", "_T0"):
            setattr(self, name, getattr(open_function, name))

    def __repr__(self):
        return (f"<ClosedLoopFunction {self.plane}: {self.loop.controller_name} from "
                f"{self.loop.outputs} to {self.loop.inputs}>")

    @property
    def scales(self):
        return self.open.scales

    @property
    def loop_label(self):
        """The controller and the loop's signals, as the closed loop's RootSet prints them."""
        loop = self.loop
        name = loop.controller_name
        who = "controller" if name == "controller" else f"controller {name}"
        return (f"{who} from {', '.join(loop.outputs)} to {', '.join(loop.inputs)}, "
                f"sign {loop.sign:+d}")

    def resized(self, segments):
        raise TethercsError("a closed-loop function fixes its own accuracy: build it again "
                            "with tc.feedback(..., tolerance=...)")

    def __call__(self, s):
        return self.evaluate(s, derivative=False)[0]

    def evaluate(self, s, derivative=True):
        """Scaled value, logarithmic derivative and logarithm of the scale (as chi's)."""
        s = np.asarray(s, dtype=complex)
        value, logd, log_scale = self.open.evaluate(s, derivative)
        det, dlog = self.loop._loop_determinant(
            s.ravel(), derivative, None if logd is None else np.ravel(logd))
        value = value * det.reshape(s.shape)
        if derivative:
            logd = logd + dlog.reshape(s.shape)
        return value, logd, log_scale

    def log_derivative(self, s):
        return self.evaluate(s)[1]

    def log_derivative_at(self, s):
        return complex(self.evaluate(np.array([complex(s)]))[1][0])

    def newton_step(self, s):
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / self.evaluate(s)[1]

    def from_top_state(self, state, s):
        """chi_cl from the cable's top state (the root finder perturbs the body alone)."""
        g = self.open
        if any(getattr(self, n) is not getattr(g, n) for n in ("_M", "_C", "_K", "_T0")):
            import copy

            g = copy.copy(g)
            for name in ("_M", "_C", "_K", "_T0"):
                setattr(g, name, getattr(self, name))
            for cached in ("_lists", "_body_lists"):
                g.__dict__.pop(cached, None)
        s = np.asarray(s, dtype=complex)
        return g.from_top_state(state, s) * self.loop._loop_determinant(
            s.ravel(), False)[0].reshape(s.shape)


# --------------------------------------------------------------------------------------------
# The closed loop
# --------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True, eq=False)
class ClosedLoop:
    """A controller closed around one plane of a tethered system (see :func:`feedback`).

    Attributes
    ----------
    plane : str
    inputs : list of str
        The plant inputs the controller drives (its outputs).
    outputs : list of str
        The plant outputs it measures (its inputs).
    controller : control.StateSpace
    sign : {-1, 1}
        The plant's input is ``e + sign K y``.
    tolerance : float
        Relative accuracy of the roots.
    plant : ExactTransfer
        The open loop's exact transfer, all the plane's signals.
    model : LinearModel
    in_plane : str or None
    name : str
    """

    plane: str
    inputs: list
    outputs: list
    controller: object = dataclasses.field(repr=False)
    sign: int
    tolerance: float
    plant: object = dataclasses.field(repr=False)
    model: object = dataclasses.field(repr=False)
    in_plane: str | None
    name: str

    @property
    def controller_name(self):
        return self.controller.name or "controller"

    @property
    def input_labels(self):
        return list(self.plant.input_labels)

    @property
    def output_labels(self):
        return list(self.plant.output_labels)

    def _indices(self):
        u = [self.plant.input_labels.index(n) for n in self.inputs]
        y = [self.plant.output_labels.index(n) for n in self.outputs]
        return u, y

    def _plant(self, s, radius=None):
        """The full exact transfer at flat ``s``, shape (P, n_out, n_in), and with ``radius``
        (the Cauchy circles of a plant that does not carry its derivative) its derivative in
        s after it. A point on an open-loop root (a mode the loop neither sees nor moves is a
        closed-loop root there) is moved by 1e-11 of the frequency scale, far below any
        tolerance."""
        def at(points):
            if radius is None:
                return self.plant._evaluate(points)
            return self.plant._evaluate_derivative(points, radius)

        try:
            return at(s)
        except TethercsError:
            return at(s + 1e-11 * np.maximum(np.abs(s), self._scale) * np.exp(0.7j))

    @property
    def _scale(self):
        from .exact import physical_scales

        cached = self.__dict__.get("_scale_cache")
        if cached is None:
            cached = physical_scales(self.model.plane(self.plane))["pendulum"]
            object.__setattr__(self, "_scale_cache", cached)
        return cached

    def loop_plant(self, s, radius=None):
        """``G(s)``: the measured outputs per driven input, shape (P, n_y, n_u); with
        ``radius`` (see :meth:`_plant`), ``(G, dG/ds)``."""
        u, y = self._indices()
        if radius is None:
            return self._plant(np.asarray(s, complex).ravel())[:, y][:, :, u]
        return tuple(G[:, y][:, :, u] for G in self._plant(np.asarray(s, complex).ravel(),
                                                           radius))

    def loop_transfer(self, s):
        """The loop transfer broken at the plant's inputs, ``L(s) = -sign K(s) G(s)``, with
        python-control's convention that the loop is closed by negative feedback of L:
        shape (P, n_u, n_u) over flat ``s``."""
        s = np.asarray(s, complex).ravel()
        return -self.sign * controller_response(self.controller, s) @ self.loop_plant(s)

    def _schur(self, s, G):
        K = self.controller
        A, B, C, D = (np.asarray(m, float) for m in (K.A, K.B, K.C, K.D))
        n, m = A.shape[0], D.shape[0]
        N = np.zeros((s.size, n + m, n + m), complex)
        N[:, :n, :n] = s[:, None, None] * np.eye(n) - A
        N[:, :n, n:] = -B @ G
        N[:, n:, :n] = -self.sign * C
        N[:, n:, n:] = np.eye(m) - self.sign * D @ G
        return N

    def _loop_determinant(self, s, derivative, open_logd=None):
        """det N(s) and, with ``derivative``, d log det N / ds, over flat ``s``: G' from the
        plant's own derivative (the coupled theory's carries it through the integration), else
        the Cauchy formula on a circle that ``open_logd``, the open loop's chi'/chi there,
        places."""
        if not derivative:
            return np.linalg.det(self._schur(s, self.loop_plant(s))), None
        G, dG = self.loop_plant(s, self._cauchy_radius(s, open_logd))
        N = self._schur(s, G)
        det = np.linalg.det(N)
        K = self.controller
        B, D = np.asarray(K.B, float), np.asarray(K.D, float)
        n = K.A.shape[0]
        dN = np.zeros_like(N)
        dN[:, :n, :n] = np.eye(n)
        dN[:, :n, n:] = -B @ dG
        dN[:, n:, n:] = -self.sign * D @ dG
        # Jacobi's formula column by column: d det N = sum_j det(N with column j of N'),
        # finite on a closed-loop root, where N is singular
        ddet = np.zeros_like(det)
        for j in range(N.shape[-1]):
            Nj = N.copy()
            Nj[:, :, j] = dN[:, :, j]
            ddet += np.linalg.det(Nj)
        with np.errstate(all="ignore"):
            return det, ddet / det

    def _cauchy_radius(self, s, open_logd):
        """Radius of the circle G' is taken on: 1e-4 of the frequency scale, and below a
        tenth of the distance to the nearest open-loop root (G's poles are chi's roots, and
        near one ``|chi'/chi|`` is the inverse distance), so that no pole of G lies on or
        inside it. The floor, 1e-12 of the scale, keeps rounding out of G' at a root."""
        scale = np.maximum(np.abs(s), self._scale)
        radius = 1e-4 * scale
        if open_logd is None:
            return radius
        with np.errstate(divide="ignore", invalid="ignore"):
            near = _POLE_FRACTION / np.abs(open_logd)
        near = np.where(np.isfinite(near), near, 0.0)
        return np.minimum(radius, np.maximum(near, 1e-12 * scale))

    # ---------------------------------------------------------------- the characteristic

    def characteristic(self, probes=None):
        """The exact closed-loop characteristic function (:class:`ClosedLoopFunction`).

        Parameters
        ----------
        probes : complex array_like, optional
            Frequencies where the open loop's chi is integrated to the tolerance (default:
            its physical scales and the lumped closed loop's slow eigenvalues).
        """
        from .entry_points import characteristic
        from .exact import default_probes

        cached = self.__dict__.get("_function")
        if cached is not None and probes is None:
            return cached
        if probes is None:
            pm = self.model.plane(self.plane)
            slow = self._lumped_poles()
            top = abs(default_probes(pm)).max()
            slow = slow[(np.abs(slow) <= 1.2 * top) & (slow.imag >= 0)]
            probes = np.concatenate([default_probes(pm), slow])
        f = ClosedLoopFunction(characteristic(self.model, self.plane, tolerance=self.tolerance,
                                              probes=probes, in_plane=self.in_plane), self)
        object.__setattr__(self, "_function", f)
        return f

    def _lumped_poles(self, elements=24):
        cached = self.__dict__.get("_poles")
        if cached is None:
            cached = np.linalg.eigvals(self.lumped_ss(elements).A)
            object.__setattr__(self, "_poles", cached)
        return cached

    def default_region(self):
        """The open loop's default region, widened to hold the lumped closed loop's roots
        there and right of it (24 cable elements; faster cable modes of the lumped model are
        not trusted, and a fast, stable controller pole far left is left out)."""
        from .roots import _covering_region, widened_region

        region = _covering_region(self.characteristic().open)  # refuses too large a one
        poles = self._lumped_poles()
        near = poles[(np.abs(poles.imag) <= 1.5 * region[3]) & (poles.real >= 1.5 * region[0])]
        return widened_region(region, near) if near.size else region

    def closed_loop_roots(self, plane=None, region=None, *, tolerance=None, in_plane=None):
        """:meth:`roots`, as :func:`tethercs.roots` calls it on a closed loop: ``plane`` (if
        given) must be the loop's; the tolerance and the cable theory are the loop's own."""
        if plane is not None and plane != self.plane:
            raise CaseError("plane", plane, f"{self.plane!r}, the plane of the closed loop")
        for field, value in (("tolerance", tolerance), ("in_plane", in_plane)):
            if value is not None:
                raise CaseError(field, value, "None: a closed loop fixes its own (give it to "
                                "tc.feedback)")
        return self.roots(region)

    def roots(self, region=None):
        """The certified closed-loop roots in a region (default :meth:`default_region`).

        Returns
        -------
        RootSet
            ``covers`` (and so a stability verdict) when the region holds the default one and
            the loop gain stays below 1 above it (sampled; see :meth:`covers`).
        """
        from .roots import certified_roots, check_region, covers_unstable_roots

        default = self.default_region()
        region = default if region is None else check_region(region)
        rs = certified_roots(self.characteristic(), self.plane, region, judge_cover=False)
        covers, why = self.covers(region)
        covers = covers and covers_unstable_roots(region, default)
        notes = rs.notes + ((why,) if why else ())
        return dataclasses.replace(rs, covers=bool(covers), notes=notes)

    def covers(self, region):
        """Whether no closed-loop root can lie right of the imaginary axis above ``region``.

        A root there needs ``det(I + L(s)) = 0``, so ``|L(s)| >= 1`` somewhere in the right
        half plane above the region; with no open-loop or controller pole there, the largest
        singular value of L is largest on the boundary of that quarter plane. It is sampled
        on the imaginary axis from the region's top to 30 times it, and along the top edge
        from the axis to 30 times the region's right edge.

        Returns
        -------
        covers : bool
        note : str
            Empty when it covers; otherwise why not.
        """
        top, right = max(abs(region[2]), abs(region[3])), max(region[1], 1e-12)
        poles = np.linalg.eigvals(np.asarray(self.controller.A, float)) if \
            self.controller.nstates else np.zeros(0)
        outside = poles[(poles.real >= 0) & (np.abs(poles.imag) > top)]
        if outside.size:
            return False, (f"a controller pole at {outside[0]:.4g} rad/s lies right of the "
                           "axis above the region")
        axis = 1j * top * np.logspace(0, math.log10(30.0), _ABOVE)
        edge = 1j * top + right * np.logspace(-3, math.log10(30.0), _ABOVE // 4)
        points = np.concatenate([axis, edge])
        gain = np.linalg.norm(self.loop_transfer(points), ord=2, axis=(1, 2))
        worst = int(np.argmax(gain))
        if gain[worst] >= 1.0:
            return False, (f"the loop gain reaches {gain[worst]:.3g} at s = "
                           f"{points[worst]:.4g} rad/s, above the region: closed-loop roots "
                           "may lie right of the axis there; give a taller region")
        return True, ""

    # ---------------------------------------------------------------- responses

    def transfer(self, s, inputs=None, outputs=None):
        """The exact closed-loop transfer at complex ``s`` (flat), shape (P, n_out, n_in):
        ``H + H S_u (I - sign K G)^-1 sign K S_y H``, from the external inputs (every input of
        the plane, the driven ones as disturbances at the actuator) to the plane's outputs."""
        from .signals import _signal_indices

        s = np.asarray(s, complex).ravel()
        H = self._plant(s)
        u, y = self._indices()
        K = self.sign * controller_response(self.controller, s)
        G = H[:, y][:, :, u]
        eye = np.eye(len(u))
        closed = H + H[:, :, u] @ np.linalg.solve(eye - K @ G, K @ H[:, y, :])
        i = _signal_indices(inputs, self.plant.input_labels, "inputs", self.plane)
        o = _signal_indices(outputs, self.plant.output_labels, "outputs", self.plane)
        return closed[:, o][:, :, i]

    def frequency_response(self, omega, *, inputs=None, outputs=None, name=None):
        """The exact closed-loop frequency response.

        Parameters
        ----------
        omega : array_like
            Frequencies [rad/s], finite and >= 0.
        inputs, outputs : str or list of str, optional
            Signal names of the plane (default all).
        name : str, optional

        Returns
        -------
        control.FrequencyResponseData
        """
        import control

        from .frequency import _check_omega
        from .signals import _signal_indices

        omega = _check_omega(omega)
        H = self.transfer(1j * omega, inputs, outputs)
        i = _signal_indices(inputs, self.plant.input_labels, "inputs", self.plane)
        o = _signal_indices(outputs, self.plant.output_labels, "outputs", self.plane)
        return control.FrequencyResponseData(
            np.moveaxis(H, 0, -1), omega, inputs=[self.plant.input_labels[k] for k in i],
            outputs=[self.plant.output_labels[k] for k in o], name=name or self.name)

    def loop_frequency_response(self, omega, *, name=None):
        """The loop transfer ``L(i omega)`` broken at the plant's inputs as a
        ``control.FrequencyResponseData`` (negative-feedback convention, as
        ``control.stability_margins`` reads it)."""
        import control

        from .frequency import _check_omega

        omega = _check_omega(omega)
        L = self.loop_transfer(1j * omega)
        return control.FrequencyResponseData(
            np.moveaxis(L, 0, -1), omega, inputs=list(self.inputs), outputs=list(self.inputs),
            name=name or f"{self.name}_loop")

    def lumped_ss(self, elements=40):
        """The lumped closed loop: the plane's :func:`tethercs.lumped_ss` with the controller
        closed around it (``control.feedback``), states the plant's then the controller's.

        Returns
        -------
        control.StateSpace
            Inputs and outputs all the plane's signals, as :meth:`frequency_response`.
        """
        import control

        from .lumped import lumped_ss

        P = lumped_ss(self.model, self.plane, elements=elements, in_plane=self.in_plane)
        missing = [n for n in self.inputs if n not in P.input_labels]
        if missing:  # the paper's lumped model has the winch only when asked for
            P = lumped_ss(self.model, self.plane, elements=elements, in_plane=self.in_plane,
                          inputs=list(P.input_labels) + missing)
        K = self.controller
        u = [list(P.input_labels).index(n) for n in self.inputs]
        y = [list(P.output_labels).index(n) for n in self.outputs]
        Su = np.zeros((P.ninputs, len(u)))
        Su[u, range(len(u))] = 1.0
        Sy = np.zeros((len(y), P.noutputs))
        Sy[range(len(y)), y] = 1.0
        padded = control.ss(K.A, np.asarray(K.B) @ Sy, Su @ np.asarray(K.C),
                            Su @ np.asarray(K.D) @ Sy)
        closed = control.feedback(P, padded, sign=self.sign)
        states = list(P.state_labels) + [f"{self.controller_name}_x{k}"
                                         for k in range(K.nstates)]
        return control.ss(closed.A, closed.B, closed.C, closed.D, inputs=list(P.input_labels),
                          outputs=list(P.output_labels), states=states,
                          name=f"{self.name}_lumped{elements}")

    def nonlinear_response(self, timepts, inputs=None, *, elements=8, rtol=None):
        """The closed loop on the nonlinear lumped-mass model: a time simulation.

        The controller reads the measured outputs of :class:`tethercs.NonlinearModel`
        (perturbations from its equilibrium) and drives its inputs; CVODES integrates the
        compiled equations of the cable and the body with the controller's states
        (:meth:`tethercs.NonlinearModel.simulate`'s integrator, with the loop closed inside).

        Parameters
        ----------
        timepts : array_like
            Increasing times [s] from 0.
        inputs : dict, optional
            External inputs ``{name: value or array over timepts}`` of the nonlinear model
            (:data:`tethercs.nonlinear.NONLINEAR_INPUTS`), added to the controller's.
        elements : int
            Cable links of the nonlinear model.
        rtol : float, optional

        Returns
        -------
        control.TimeResponseData
            The nonlinear model's outputs, then the controller's outputs (the driven inputs
            it commands, named ``<input>_command``); ``.plot()`` works.
        """
        from .nonlinear import NonlinearModel

        return _nonlinear_closed_loop(self, NonlinearModel(self.model.equilibrium.system,
                                                           elements), timepts, inputs, rtol)

    def margins(self, omega_limits=None):
        """Margins of the exact loop; see :func:`tethercs.margins.loop_margins`."""
        from .margins import loop_margins

        return loop_margins(self, omega_limits=omega_limits)

    def __repr__(self):
        return (f"<ClosedLoop {self.name}: {self.plane}, {self.controller_name} from "
                f"{self.outputs} to {self.inputs}, sign {self.sign:+d}>")


def _signal_lists(controller, inputs, outputs, G):
    """The driven inputs and the measured outputs, from the keywords or the controller's own
    signal names, checked against the plane's and the controller's sizes."""
    def names(given, labels, field, allowed, size):
        if given is None:
            given = list(labels)
            if not all(n in allowed for n in given):
                raise CaseError(field, given, "names of the plane's signals "
                                f"({', '.join(allowed)}): name the controller's signals so, "
                                f"or give {field}=")
        given = [given] if isinstance(given, str) else list(given)
        for n in given:
            if n not in allowed:
                raise CaseError(field, n, f"one of {', '.join(allowed)}")
        if len(given) != size or len(set(given)) != len(given):
            raise CaseError(field, given, f"{size} distinct signal names (the controller's "
                            f"{'outputs' if field == 'inputs' else 'inputs'})")
        return given

    u = names(inputs, controller.output_labels, "inputs", G.input_labels, controller.noutputs)
    y = names(outputs, controller.input_labels, "outputs", G.output_labels, controller.ninputs)
    return u, y


def feedback(sys, controller, inputs=None, outputs=None, plane=None, *, sign=-1,
             tolerance=None, in_plane=None, name=None):
    """Close a linear controller around one plane of a tethered system, on the exact plant.

    As ``control.feedback(G, K, sign)``: the plant's driven inputs are ``e + sign K y``, with
    ``y`` the measured outputs and ``e`` an external input at the actuators.

    Parameters
    ----------
    sys : TetheredSystem or LinearModel
    controller : control.TransferFunction or control.StateSpace
        Continuous time and proper. Its inputs are the measured outputs, its outputs the
        driven inputs: by its signal names (e.g. ``control.tf(..., inputs="theta",
        outputs="M_y")``), or by ``inputs``/``outputs``.
    inputs : str or list of str, optional
        The plant inputs the controller drives (default: the controller's output names).
    outputs : str or list of str, optional
        The plant outputs it measures (default: the controller's input names).
    plane : {"longitudinal", "lateral"}
        Default: the plane that has all the signals named.
    sign : {-1, 1}
        -1 (default) for negative feedback, as python-control.
    tolerance : float, optional
        Relative accuracy of the closed-loop roots (default ``sys.analysis.tolerance``).
    in_plane : {"delaurier", "coupled"}, optional
        Longitudinal cable theory (default ``sys.analysis.in_plane``).
    name : str, optional
        System name (default ``<case>_<plane>_closed``).

    Returns
    -------
    ClosedLoop
        ``tc.roots(cl)``: certified closed-loop roots; ``cl.frequency_response(omega)``;
        ``cl.lumped_ss(elements)``; ``cl.margins()``.

    Raises
    ------
    CaseError
        For a controller that is not proper, continuous and LTI, signal names that are not
        the plane's, or sizes that do not match.

    Examples
    --------
    >>> import control, tethercs as tc
    >>> K = control.tf([-2e5, -1e4], [1.0, 1.0], inputs="theta", outputs="M_y")
    >>> cl = tc.feedback(tc.load_case("delaurier1972"), K)
    >>> cl.plane, cl.inputs, cl.outputs
    ('longitudinal', ['M_y'], ['theta'])
    """
    from .entry_points import transfer
    from .frequency import _linear_model
    from .signals import _system_name
    from .signals import INPUT_SIGNALS, OUTPUT_SIGNALS

    K = as_controller(controller)
    if sign not in (-1, 1):
        raise CaseError("sign", sign, "-1 (negative feedback) or 1")
    model = _linear_model(sys)
    if plane is None:
        plane = _plane_of(K, inputs, outputs, INPUT_SIGNALS, OUTPUT_SIGNALS)
    check_plane(plane)
    analysis = model.equilibrium.system.analysis
    tol = check_tolerance(analysis.tolerance if tolerance is None else tolerance)
    base = name or f"{model.equilibrium.system.name or 'tethercs'}_{plane}_closed"
    G = transfer(model, plane, tolerance=max(_TRANSFER_MARGIN * tol, 1e-13),
                 in_plane=in_plane)
    u, y = _signal_lists(K, inputs, outputs, G)
    return ClosedLoop(plane=plane, inputs=u, outputs=y, controller=K, sign=int(sign),
                      tolerance=tol, plant=G, model=model, in_plane=in_plane,
                      name=_system_name(base))


def _plane_of(K, inputs, outputs, input_signals, output_signals):
    """The plane whose signals include every name given (or the controller's names)."""
    wanted_u = [inputs] if isinstance(inputs, str) else list(
        K.output_labels if inputs is None else inputs)
    wanted_y = [outputs] if isinstance(outputs, str) else list(
        K.input_labels if outputs is None else outputs)
    for plane in ("longitudinal", "lateral"):
        ins = {s.name for s in input_signals[plane]}
        outs = {s.name for s in output_signals[plane]}
        if set(wanted_u) <= ins and set(wanted_y) <= outs:
            return plane
    raise CaseError("plane", None, f"a plane with inputs {wanted_u} and outputs {wanted_y}: "
                    "name the controller's signals as the plane's (e.g. inputs 'theta', "
                    "outputs 'M_y'), or give plane=, inputs= and outputs=")


def _nonlinear_closed_loop(loop, model, timepts, inputs, rtol):
    """CVODES on the nonlinear model's departure from equilibrium and the controller's
    states, the controller's commands added to the external inputs."""
    import casadi as ca
    import control

    from .nonlinear import _check_timepts, _cvodes_reason
    from .signals import NONLINEAR_INPUTS, NONLINEAR_OUTPUTS

    missing = [n for n in loop.inputs + loop.outputs
               if n not in NONLINEAR_INPUTS + NONLINEAR_OUTPUTS]
    if missing:
        raise CaseError("inputs/outputs", missing, "signals the nonlinear model has: "
                        + ", ".join(NONLINEAR_INPUTS + NONLINEAR_OUTPUTS))
    timepts = _check_timepts(timepts)
    table = model._input_table(inputs, timepts)
    rtol = model.default_rtol() if rtol is None else rtol
    scale = model._tolerance_scale(rtol, None)
    eq = model.equilibrium()
    K = loop.controller
    A, B, C, D = (ca.DM(np.asarray(m, float)) for m in (K.A, K.B, K.C, K.D))
    nk, count = K.nstates, len(NONLINEAR_INPUTS)
    xi, xk, time = ca.SX.sym("xi", model.nstates), ca.SX.sym("xk", nk), ca.SX.sym("t")
    grid = tuple(timepts - timepts[0])
    values = ca.SX.sym("inputs", count * len(grid))
    external = ca.interpolant("inputs", "linear", [grid], count)(time, values)
    state = ca.DM(eq.state) + ca.DM(scale) * xi
    offset = ca.DM(np.asarray(model._raw_outputs(eq.state, eq.inputs), float).ravel())

    def driven(command):  # the external inputs with the controller's commands added
        return ca.vertcat(*(external[k] + (command[loop.inputs.index(n)] if n in loop.inputs
                                           else 0) for k, n in enumerate(NONLINEAR_INPUTS)))

    # the outputs see the states' commands (the winch moves the anchor, and so the tension
    # measured there, at once); a feedthrough D_K y is left out of them (no algebraic loop)
    by_states = loop.sign * (ca.mtimes(C, xk) if nk else ca.DM.zeros(len(loop.inputs), 1))
    measured = model._symbolic_outputs(state, driven(by_states)) - offset
    y = ca.vertcat(*(measured[NONLINEAR_OUTPUTS.index(n)] for n in loop.outputs))
    u = driven(by_states + loop.sign * ca.mtimes(D, y))
    rate = ca.vertcat(model.compiled(state, u) / ca.DM(scale),
                      ca.mtimes(A, xk) + ca.mtimes(B, y) if nk else ca.SX(0, 1))
    options = dict(reltol=rtol, abstol=rtol, max_order=2, max_num_steps=100_000,
                   linear_solver="csparse")
    integrator = ca.integrator("closed", "cvodes",
                               dict(x=ca.vertcat(xi, xk), p=values, t=time, ode=rate),
                               0.0, list(grid[1:]), options)
    parameters = table.T.ravel()
    try:
        final = np.array(integrator(x0=np.zeros(model.nstates + nk), p=parameters)["xf"])
    except RuntimeError as exc:
        raise TethercsError("the integrator stopped: " + _cvodes_reason(exc)) from None
    z = np.hstack([np.zeros((model.nstates + nk, 1)), final])
    states = eq.state[:, None] + scale[:, None] * z[:model.nstates]
    columns = [NONLINEAR_INPUTS.index(n) for n in loop.inputs]

    def outputs_with(command):
        applied = table.copy()
        applied[columns] += command
        return model.outputs(states.T, applied.T).T

    by_states = loop.sign * (np.asarray(K.C, float) @ z[model.nstates:])
    y_val = outputs_with(by_states)[[NONLINEAR_OUTPUTS.index(n) for n in loop.outputs]]
    commands = by_states + loop.sign * (np.asarray(K.D, float) @ y_val)
    outputs = outputs_with(commands)
    return control.TimeResponseData(
        timepts, np.vstack([outputs, commands]), np.vstack([states, z[model.nstates:]]), table,
        output_labels=list(NONLINEAR_OUTPUTS) + [f"{n}_command" for n in loop.inputs],
        state_labels=list(model.state_names) + [f"{loop.controller_name}_x{k}"
                                                for k in range(nk)],
        input_labels=list(NONLINEAR_INPUTS), sysname=loop.name,
        title=f"Nonlinear closed loop of {loop.name} ({model.elements} links)")
