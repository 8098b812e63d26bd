"""Design of fins, attachment point and controller gains by constrained optimisation on the
characteristic roots.

The problem, over the design variables p (fin sizes, the attachment point, any quantity of the
case) and a bound t, with the tracked roots sigma_j(p) = a_j + i b_j of every operating point
and plane::

    minimise    t                               (objective "abscissa")
    where       chi_k(sigma_j; theta_k(p)) = 0   defines each tracked root (Newton, implicit
                                                 function theorem for its derivatives)
    subject to  a_j <= t
                statics limits on theta_k(p)    trim angle of attack, cable angles, tensions
                fin area budget                 linear in p
                bounds on p

or, for the objective "damping_ratio", maximise z subject to -a_j >= z |sigma_j|.

theta_k(p) is the linear model of operating point k for the design p: the cable chain's section
coefficients (at a section count fixed from the initial design's certified analysis), the body
matrices M, C, K, the top tension and the equilibrium quantities. It comes from the numpy analysis
itself (statics solved, then linearised) through a CasADi callback, so the equilibrium follows the
design; the callback's Jacobian is formed by central differences of that analysis. chi_k is
:func:`tethercs.exact.polynomial_characteristic`, the same recurrence the analysis evaluates,
built here on CasADi expressions with real and imaginary parts carried separately, so its
derivatives are exact. With ``analysis.in_plane = "coupled"`` the longitudinal plane's chi is
:func:`tethercs.coupled_polynomial.polynomial_characteristic` instead (4x4 section exponentials,
their minors on the exterior product, the 3-DOF body), and theta carries its exponent
coefficients and the 3x3 body matrices. IPOPT solves the problem with a limited-memory Hessian.

With a :class:`~tethercs.design_spec.Controller` (co-design), its gains are variables that
theta does not depend on, and its plane's chi is the closed loop's: the static gains ``D``
from the measured outputs ``y = O(s) q`` to the body loads ``B u`` add ``-sign B D O(s)`` to the
body's M, C and K (their maps ride in theta, so they follow the equilibrium), and an integral
gain is one rank-one term whose coefficient chi is affine in (:meth:`DesignProblem._closed_chi`).
The certified searches are then those of :func:`tethercs.feedback` loops, and the exact loop's
margins are computed after the solve.

Tracked roots are an active set: after each solve a certified search of every operating point
and plane (:func:`tethercs.roots.roots`) checks that no untracked root is as far right as the
tracked ones; any that is gets tracked and the problem is solved again.

This module owns the problem and the optimiser; the specification (design variables,
constraints, specification files) is :mod:`tethercs.design_spec`, whose names stay importable
from here.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .errors import CaseError, DesignError, EquilibriumError
from .exact import check_planes
from .theories import theory_for
from .theories.coupled import chi_function as _coupled_chi_function  # noqa: F401 (its tests)
from .validation import field_path
from .fins import FIN_VARIABLES, FinGeometry, apply_fins
from .free_design import free_optimize
from .model import PLANES
from .design_spec import (GAIN_PREFIX, Constraints, Controller, Variable, _is_number,
                          _variable_unit, check_bounds, load_spec)

__all__ = ["Variable", "Controller", "Constraints", "DesignResult", "DesignError",
           "DesignProblem", "optimize", "design_system", "load_spec"]

OBJECTIVES = ("abscissa", "damping_ratio", "fin_area")
_EQUILIBRIUM_FIELDS = ("angle_of_attack", "angle_top", "angle_anchor", "tension_top",
                       "tension_anchor")
# Relative step of the central differences of theta: the equilibrium carries noise of ~1e-11
# relative (its shooting and integration tolerances), so the best step is ~(1e-11)^(1/3);
# measured: root gradients agree with differences of the root tracker to 3e-9 at 1e-3, and to
# only 4e-5 at 1e-4 and 1e-5, where the noise dominates.
_STEP = 1e-3
# Trial designs without an equilibrium that IPOPT may cut its step back from, per solve, before
# the solve stops (an optimum on the equilibrium's frontier needs a statics limit instead).
_MAX_FAILURES = 10


def design_system(sys, variables, values, fins=None):
    """The system with the design variables set to ``values``.

    Parameters
    ----------
    sys : TetheredSystem
    variables : sequence of Variable
    values : sequence of float
    fins : FinGeometry, optional
        Used when fin sizes are among the variables.

    Returns
    -------
    TetheredSystem
        The controller's gains (``controller.*``) are not a part of the case: they are
        skipped.
    """
    paths, sizes = {}, {}
    for var, value in zip(variables, values):
        if not _is_gain(var.name):
            (sizes if var.name in FIN_VARIABLES else paths)[var.name] = float(value)
    out = sys.replace(paths) if paths else sys
    if not sizes:
        return out
    fins = fins or FinGeometry()
    sizes.setdefault("horizontal_fin_arm", fins.horizontal_arm)
    sizes.setdefault("vertical_fin_arm", fins.vertical_arm)
    return apply_fins(out, fins, **sizes)


def _is_gain(name):
    return isinstance(name, str) and name.startswith(GAIN_PREFIX)


def _current_value(sys, name):
    if name in FIN_VARIABLES or _is_gain(name):
        return 0.0
    steps = field_path(sys, name)
    return steps[-1][2] if len(steps) == name.count(".") + 1 else None


def _check_variables(sys, variables, controller):
    if not variables:
        raise CaseError("design.variables", variables, "at least one design variable")
    names = [v.name for v in variables]
    gains = controller.gain_names if controller is not None else []
    for name in gains:
        if name not in names:
            raise CaseError("design.variables", name, "a variable for each of the controller's "
                            "gains (" + ", ".join(gains) + ")")
    for i, var in enumerate(variables):
        where = f"design.variables[{i}]"
        if names.count(var.name) > 1:
            raise CaseError(f"{where}.name", var.name, "each variable once")
        if _is_gain(var.name) and var.name not in gains:
            raise CaseError(f"{where}.name", var.name, "a gain of the design's controller ("
                            + (", ".join(gains) or "none: give controller=") + ")")
        current = _current_value(sys, var.name) if isinstance(var.name, str) else None
        if not _is_number(current):
            raise CaseError(f"{where}.name", var.name,
                            "a fin size (" + ", ".join(FIN_VARIABLES) + ") or the dotted path "
                            "of a quantity of the case, e.g. 'body.attachment.x'")
        check_bounds(var, where)
        if var.name not in FIN_VARIABLES and not _is_gain(var.name):
            sys.replace(var.name, float(np.clip(current, var.lower, var.upper)))  # validates


def _check_points(sys, operating_points):
    points = [{}] if not operating_points else list(operating_points)
    systems = []
    for i, point in enumerate(points):
        if not isinstance(point, dict):
            raise CaseError(f"design.operating_points[{i}]", point,
                            "a table of case paths and values")
        systems.append(sys.replace(point) if point else sys)
    return points, systems


# --------------------------------------------------------------------------------------------
# theta(p): the numpy analysis of the designed system at every operating point
# --------------------------------------------------------------------------------------------

@dataclass
class _Layout:
    """Where each part of one operating point's theta vector sits."""

    sections: dict  # plane -> section count
    dofs: dict  # plane -> body degrees of freedom
    theories: dict = field(default_factory=dict)  # plane -> its CableTheory
    bodies: int = 0  # bodies along the cable
    controller: Controller | None = None
    offsets: dict = field(default_factory=dict)  # plane -> start of its block; "loop"
    size: int = 0

    def __post_init__(self):
        # equilibrium quantities, then each plane's cable-mode asymptote, then the planes'
        # blocks, then the controller's loop maps
        at = len(_EQUILIBRIUM_FIELDS) + len(self.sections)
        for plane in self.sections:
            self.offsets[plane] = at
            at += self.block_size(plane)
        self.offsets["loop"] = at
        self.size = at + self.loop_size

    @property
    def loop_size(self):
        """The controller's loop maps: per (driven, measured) pair, the M, C, K entries of
        one unit of its gain (:func:`_loop_entries`)."""
        c = self.controller
        return 0 if c is None else (len(c.inputs) * len(c.outputs) * 3
                                    * self.dofs[c.plane] ** 2)

    def section_size(self, plane):
        """theta entries per cable section: 8 (paper), or the coupled exponent's and its log
        factor."""
        return self.theories[plane].design_section_size()

    def block_size(self, plane):
        """Chain coefficients (bodies along the cable included), M, C, K and T0 of one
        plane."""
        return self.theories[plane].design_block_size(self.sections[plane], self.dofs[plane],
                                                      self.bodies)


class _ModelMap:
    """p -> theta (all operating points), memoised, with its central-difference Jacobian."""

    def __init__(self, problem):
        self.problem = problem
        self._cache = {}
        self._heights = None  # attachment heights of the first design: shooting guesses
        self.evaluations = 0
        self.failure, self.failures = None, 0

    @property
    def size(self):
        return sum(lay.size for lay in self.problem.layouts)

    def forget(self):
        """Drop the memoised theta (after the layout changed)."""
        self._cache.clear()

    def theta(self, p, strict=True):
        """theta of the design p.

        Where an operating point has no equilibrium: DesignError, or with ``strict=False`` (in
        the optimiser's callbacks) NaN, which makes IPOPT cut its step back.
        """
        value = self.thetas([p])[0]
        if isinstance(value, DesignError):
            self.failure = value
            self.failures += 1
            if strict or self.failures > _MAX_FAILURES:  # raising stops IPOPT (see _solve)
                raise value
            return np.full(self.size, np.nan)
        return value

    def thetas(self, ps):
        """theta of several designs (or the DesignError of a design without equilibrium); the
        equilibria not yet known are solved in one batch."""
        keys = [self.problem.physical(p).tobytes() for p in ps]
        todo = [i for i, key in enumerate(keys) if key not in self._cache]
        if todo:
            if len(self._cache) > 256:
                self._cache.clear()
            for i, theta in zip(todo, self._compute([ps[i] for i in todo])):
                self._cache[keys[i]] = theta
        return [self._cache[key] for key in keys]

    def _compute(self, ps):
        from .equilibrium import solve_equilibria
        from .linear import linearize

        problem = self.problem
        systems = [design_system(base, problem.variables, p, problem.fins)
                   for p in ps for base in problem.point_systems]
        guesses = self._heights * len(ps) if self._heights else None
        equilibria = solve_equilibria(systems, height_guesses=guesses)
        self.evaluations += len(ps)
        npoints = len(problem.point_systems)
        out = []
        for j in range(len(ps)):
            failed = [(k, eq) for k, eq in enumerate(equilibria[j * npoints:(j + 1) * npoints])
                      if isinstance(eq, Exception)]
            if failed:
                k, eq = failed[0]
                out.append(DesignError(
                    f"operating point {k} ({problem.points[k] or 'the case'}) at the design "
                    f"{[float(x) for x in ps[j]]}: {eq}; a statics limit (e.g. "
                    "constraints.angle_anchor_min) keeps the design away from it"))
                continue
            out.append(np.concatenate([_theta_of(linearize(equilibria[j * npoints + k]),
                                                 problem.layouts[k]) for k in range(npoints)]))
        if not self._heights and not isinstance(out[0], DesignError):
            self._heights = [equilibria[k].height for k in range(npoints)]
        return out

    def jacobian(self, p):
        """Central differences of theta, all perturbed designs analysed in one batch."""
        p = np.asarray(p, dtype=float)
        steps, designs = [], []
        physical = [i for i, v in enumerate(self.problem.variables) if not _is_gain(v.name)]
        for i in physical:  # theta does not depend on the gains: their columns are zero
            var = self.problem.variables[i]
            h = _STEP * max(abs(p[i]), var.upper - var.lower, 1e-3)
            for sign in (1.0, -1.0):
                q = p.copy()
                q[i] += sign * h
                designs.append(q)
            steps.append(h)
        values = self.thetas(designs)
        centre = None
        columns = []
        for i, h in enumerate(steps):
            up, down = values[2 * i], values[2 * i + 1]
            if isinstance(up, DesignError) or isinstance(down, DesignError):
                # one side of the stencil has no equilibrium: a one-sided difference
                centre = self.theta(p, strict=False) if centre is None else centre
                if isinstance(up, DesignError) and isinstance(down, DesignError):
                    self.failure = up
                    centre = up = down = np.full(self.size, np.nan)
                up, down, h = ((centre, down, h / 2) if isinstance(up, DesignError)
                               else (up, centre, h / 2))
            columns.append((up - down) / (2.0 * h))
        out = np.zeros((self.size, p.size))
        if physical:
            out[:, physical] = np.stack(columns, axis=1)
        return out


def _theta_of(lin, layout):
    eq = lin.equilibrium
    out = [float(getattr(eq, name)) for name in _EQUILIBRIUM_FIELDS]
    out += [lin.plane(plane).cable.asymptote for plane in layout.sections]
    for plane, n in layout.sections.items():
        pm = lin.plane(plane)
        chain, matrices = layout.theories[plane].design_theta(pm, n)
        out += chain
        out += [x for a in matrices for x in np.asarray(a, float).ravel()]
        out.append(float(pm.tension_top))
    if layout.controller is not None:
        c = layout.controller
        out += _loop_entries(lin, c, layout.theories[c.plane])
    return np.array(out)


def _loop_maps(lin, controller, theory):
    """The generalised forces ``B`` of the controller's driven inputs and the maps
    ``(O0, O1, O2)`` of its measured outputs on the theory's body coordinates (a body loop
    only)."""
    where = "design.controller"
    if "winch_l" in controller.outputs:
        raise CaseError(f"{where}.outputs", "winch_l", "a body input: the winch pays out cable "
                        "at the anchor, not a load on the body (tune a winch loop on the exact "
                        "plant with tethercs.tune)")
    sig = theory.design_signals(lin, controller.plane)
    missing = [n for n in controller.outputs + controller.inputs
               if n not in sig.input_names + sig.output_names]
    if missing:
        raise CaseError(where, missing[0], "a signal of this system's "
                        f"{controller.plane} plane")
    sig = sig.select(list(controller.outputs), list(controller.inputs))
    for i, name in enumerate(controller.outputs):
        if np.any(sig.gust[:, i]) or sig.anchor[i] or sig.winch[i]:
            raise CaseError(f"{where}.outputs", name, "a body input (a force, a moment or a "
                            "control surface): it loads the cable")
    for j, name in enumerate(controller.inputs):
        if (np.any(sig.output_slope[j]) or np.any(sig.output_input[j])
                or sig.output_anchor_tension[j]):
            raise CaseError(f"{where}.inputs", name, "a body output (a coordinate, rate or "
                            "displacement of the body): it reads the cable or the inputs")
    return sig.body_load, sig.output_state


def _loop_entries(lin, controller, theory):
    """Per (driven i, measured j) pair, ``b_i o_j^T`` for M, C and K (from ``O2, O1, O0``):
    a unit gain ``u_i = y_j`` adds ``-sign`` times these to the body's matrices."""
    B, O = _loop_maps(lin, controller, theory)
    return [x for i in range(B.shape[1]) for j in range(O.shape[1]) for order in (2, 1, 0)
            for x in np.outer(B[:, i], O[order, j]).ravel()]


def _statics_callback(model_map, n_in, n_out):
    """CasADi functions theta(p) and its Jacobian, evaluated by the numpy analysis."""
    import casadi as ca

    class Jacobian(ca.Callback):
        def __init__(self, name, opts):
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self):
            return 2

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(n_in, 1) if i == 0 else ca.Sparsity.dense(n_out, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(n_out, n_in)

        def eval(self, arg):
            return [ca.DM(model_map.jacobian(np.array(arg[0]).ravel()))]  # NaN: see theta

    class Statics(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("statics", {})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(n_in, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(n_out, 1)

        def eval(self, arg):
            return [ca.DM(model_map.theta(np.array(arg[0]).ravel(), strict=False))]

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            self._jacobian = Jacobian(name, opts)  # CasADi does not own Python callbacks
            return self._jacobian

    return Statics()


# --------------------------------------------------------------------------------------------
# The problem
# --------------------------------------------------------------------------------------------

_DESIGN_TOLERANCE = 1e-6  # loosest relative error of the tracked roots inside the optimiser
# The stability margin the optimiser imposes at its frequencies, over the limit: the design's
# chi differs from the exact loop's by ~_DESIGN_TOLERANCE and IPOPT ends within ~1e-6 of its
# constraints, so the exact margin of a converged design lands above the limit.
_MARGIN_SLACK = 1e-4
# Log-spaced frequencies per decade, one decade either side of each local minimum of
# |1 + L| of the initial loop, where the margin constraint starts.
_MARGIN_GRID = 4


def _design_sections(root_set, tracked):
    """Sections of a plane's chain in the optimiser: the fewest (from 8, doubling) whose
    estimated error at the tracked roots meets the root set's tolerance or
    :data:`_DESIGN_TOLERANCE`, whichever is looser, and at most the analysis' count.

    The analysis chooses its sections at probes that span the cable modes; the design follows
    only its tracked roots, which are slow, and the optimiser's cost grows with the sections.
    1e-6 is below what moves an optimum the certified result can see: the objective is flat
    there, so a root error e shifts its value by about e^2, and the certified searches after
    each solve keep the analysis' sections and tolerance.
    """
    from .exact import _state_change
    from .theories import theory_of

    f, conv = root_set.function, root_set.convergence
    if not tracked:
        return conv.segments
    probes = np.array(tracked, dtype=complex)
    n = 8
    while n < conv.segments:
        error = _state_change(f.model, n, conv.order, probes, theory_of(f))
        if error <= max(conv.tolerance, _DESIGN_TOLERANCE):
            return n
        n *= 2
    return conv.segments


@dataclass
class _Track:
    """One tracked root: operating point, plane, start value and its residual scale."""

    point: int
    plane: str
    root: complex
    scale: float = 1.0

    @property
    def real(self):
        return abs(self.root.imag) <= 1e-9 * max(abs(self.root), 1e-300)


class DesignProblem:
    """The design problem: variables, operating points, tracked roots and their CasADi model.

    Parameters
    ----------
    sys : TetheredSystem
    variables : sequence of Variable
    operating_points : sequence of dict, optional
        Case paths and values for each operating point (default: the case itself).
    planes : sequence of str
    constraints : Constraints, optional
    fins : FinGeometry, optional
    tolerance : float, optional
        Relative accuracy of the certified root searches (default the case's).
    controller : Controller, optional
        A controller whose gains are among the variables: the roots are the closed loop's.
    """

    def __init__(self, sys, variables, operating_points=None, planes=PLANES, constraints=None,
                 fins=None, tolerance=None, controller=None):
        self.base = sys
        self.variables = tuple(variables)
        if controller is not None and not isinstance(controller, Controller):
            raise CaseError("design.controller", controller, "a tethercs.design.Controller")
        self.controller = controller
        _check_variables(sys, self.variables, controller)
        self.points, self.point_systems = _check_points(sys, operating_points)
        self.planes = check_planes(planes, "design.planes")
        if controller is not None and controller.plane not in self.planes:
            raise CaseError("design.planes", list(self.planes), f"the controller's plane "
                            f"{controller.plane!r} among them")
        # the in-plane cable model of each operating point (the lateral plane has one only)
        self.in_plane = [s.analysis.in_plane for s in self.point_systems]
        self.theories = [{pl: theory_for(s, pl) for pl in self.planes}
                         for s in self.point_systems]
        self.constraints = constraints or Constraints()
        self.fins = fins or FinGeometry()
        self.tolerance = tolerance
        self.lower = np.array([v.lower for v in self.variables])
        self.upper = np.array([v.upper for v in self.variables])
        self.initial = np.array([float(np.clip(
            _current_value(sys, v.name) if v.initial is None else v.initial, v.lower, v.upper))
            for v in self.variables])
        self._check_fin_budget()
        self._check_controller_limits()
        self.gains = [i for i, v in enumerate(self.variables) if _is_gain(v.name)]
        self.layouts, self.squarings, self.pendulum = [], {}, {}
        self.loops = {}  # point -> the certified ClosedLoop of the last design searched
        self.margin_cuts = []  # (point, omega, followed): where the optimiser imposes the margin
        self._margins = {}  # point -> |1 + L|^2 (margin_function) of the current layout
        self.map = _ModelMap(self)

    def _check_controller_limits(self):
        limits = self.constraints
        for name in ("gain_max", "stability_margin_min"):
            if getattr(limits, name) is not None and self.controller is None:
                raise CaseError(f"design.constraints.{name}", getattr(limits, name),
                                "a controller to limit (give controller=)")
        if limits.stability_margin_min is not None and len(self.controller.outputs) != 1:
            raise CaseError("design.constraints.stability_margin_min",
                            limits.stability_margin_min, "a controller with one driven input "
                            "(the margin |1 + L| of one loop)")

    def physical(self, p):
        """The design ``p`` with the gains zeroed: what the case and theta depend on."""
        q = np.array(p, dtype=float)
        q[self.gains] = 0.0
        return q

    def controller_system(self, p):
        """The controller (``control.StateSpace``) of the design ``p``, or None."""
        if self.controller is None:
            return None
        return self.controller.system({v.name: float(x) for v, x in zip(self.variables, p)})

    def _check_fin_budget(self):
        budget = self.constraints.fin_area_max
        areas = [i for i, v in enumerate(self.variables) if v.name.endswith("fin_area")]
        if budget is not None and areas and self.lower[areas].sum() > budget:
            raise CaseError("design.constraints.fin_area_max", budget,
                            f"at least the sum of the fin areas' lower bounds "
                            f"({self.lower[areas].sum():g} m^2): the constraints contradict")

    def system(self, p, point=None):
        """The designed system (at an operating point, or the base case)."""
        base = self.base if point is None else self.point_systems[point]
        return design_system(base, self.variables, p, self.fins)

    def linear_model(self, base, p):
        from .linear import linearize

        return linearize(design_system(base, self.variables, p, self.fins))

    def certified_roots(self, p):
        """Certified root sets {(point, plane): RootSet} of the design ``p``."""
        from .roots import roots

        out = {}
        for k in range(len(self.points)):
            try:
                lin = self.linear_model(self.point_systems[k], p)
            except EquilibriumError as exc:
                raise DesignError(f"operating point {k} ({self.points[k] or 'the case'}): "
                                  f"{exc}") from exc
            for plane in self.planes:
                if self.controller is not None and plane == self.controller.plane:
                    out[k, plane] = self._closed_loop(k, lin, p).roots()
                    continue
                out[k, plane] = roots(lin, plane, tolerance=self.tolerance,
                                      in_plane=self.in_plane[k])
        return out

    def _closed_loop(self, k, lin, p):
        """The controller of the design ``p`` closed around point k's exact plant."""
        from .feedback import feedback

        _loop_maps(lin, self.controller, self.theories[k][self.controller.plane])  # or why not
        c = self.controller
        self.loops[k] = feedback(lin, self.controller_system(p), plane=c.plane, sign=c.sign,
                                 tolerance=self.tolerance, in_plane=self.in_plane[k])
        return self.loops[k]

    def prepare(self, root_sets, tracks):
        """Fix section counts and squarings from the root sets; scale the tracked roots."""
        self.layouts = [_Layout({pl: _design_sections(root_sets[k, pl], [
                                    t.root for t in tracks if t.point == k and t.plane == pl])
                                 for pl in self.planes},
                                {pl: self.theories[k][pl].design_dofs(
                                    root_sets[k, pl].function.model) for pl in self.planes},
                                self.theories[k], len(self.point_systems[k].cable.bodies),
                                self.controller)
                        for k in range(len(self.points))]
        self._functions = {}
        self.map.forget()  # the layout (section counts) may have changed
        for (k, plane), rs in root_sets.items():
            f = rs.function
            n = self.layouts[k].sections[plane]
            extent = max(4.0 * max(abs(t.root) for t in tracks if t.point == k) if any(
                t.point == k for t in tracks) else 0.0, 2.0 * f.scales["pendulum"])
            ring = extent * np.exp(2j * np.pi * np.arange(16) / 16)
            self.pendulum[k, plane] = f.scales["pendulum"]
            self.squarings[k, plane], self._functions[k, plane] = self.theories[k][
                plane].design_chi(plane, f.model, n, self.layouts[k].dofs[plane], ring)
        theta = self.map.theta(self.initial)
        if self.controller is not None:
            for k in range(len(self.points)):
                self._functions[k, self.controller.plane] = self._closed_chi(k, theta)
            if self.constraints.stability_margin_min is not None:
                self._margins = {k: self.margin_function(k) for k in range(len(self.points))}
        for t in tracks:
            t.scale = self._residual_scale(t, theta, self.initial)

    def _point_start(self, k):
        return sum(lay.size for lay in self.layouts[:k])

    def _plane_slice(self, k, plane):
        """Where the chain and body block of point k and plane sits in theta."""
        lay = self.layouts[k]
        start = self._point_start(k) + lay.offsets[plane]
        return slice(start, start + lay.block_size(plane))

    def _block(self, theta, k, plane, p):
        """What point k's chi of ``plane`` reads: the plane's block of theta, and with the
        controller's plane its loop maps and the gains (numpy, or CasADi expressions)."""
        block = theta[self._plane_slice(k, plane)]
        if self.controller is None or plane != self.controller.plane:
            return block
        lay = self.layouts[k]
        start = self._point_start(k) + lay.offsets["loop"]
        maps = theta[start:start + lay.loop_size]
        gains = [p[i] for i in self.gains]
        if isinstance(block, np.ndarray):
            return np.concatenate([block, maps, np.asarray(gains, float)])
        import casadi as ca

        return ca.vertcat(block, maps, *gains)

    def _block_jacobian(self, p, k, plane):
        """d (:meth:`_block`)/d p: theta's central differences, the gains' identity."""
        d_theta = self.map.jacobian(p)
        rows = [d_theta[self._plane_slice(k, plane)]]
        if self.controller is not None and plane == self.controller.plane:
            lay = self.layouts[k]
            start = self._point_start(k) + lay.offsets["loop"]
            rows += [d_theta[start:start + lay.loop_size], np.eye(p.size)[self.gains]]
        return np.vstack(rows)

    def _closed_chi(self, k, theta):
        """chi of the closed loop at point k as a CasADi function (re, im, block) of
        :meth:`_block`'s vector, from the open loop's chi of the plane's block.

        The driven inputs ``u = sign (D y + n/d y_j)`` and the measured ``y = O(s) q`` make
        the body's end condition ``A - sign B D O(s)``: its M, C, K (the last entries of the
        block before T0, in every theory's layout) gain ``-sign`` times the gains times the
        loop maps. The controller's state (a PID's integral, a lead-lag's pole) adds one
        rank-one term ``(n/d) E``: chi is affine in its coefficient t (the matrix determinant
        lemma), so ``d chi(A + (n/d) E) = d chi(A) + n (chi(A + h E) - chi(A))/h`` for any h,
        taken where ``h E`` is the size of the body's stiffness (no cancellation). That is
        ClosedLoop's chi_cl with the controller's denominator d.
        """
        import casadi as ca

        c, lay = self.controller, self.layouts[k]
        plane, f = c.plane, self._functions[k, c.plane]
        dofs, size = lay.dofs[plane], lay.block_size(plane)
        unit = 3 * dofs * dofs
        pair_count = len(c.inputs)
        vector = ca.MX.sym("block", size + lay.loop_size + len(self.gains))
        re, im = ca.MX.sym("re"), ca.MX.sym("im")
        block, maps = vector[:size], vector[size:size + lay.loop_size]
        gains = {self.variables[i].name: vector[size + lay.loop_size + n]
                 for n, i in enumerate(self.gains)}

        def pair(ij):
            at = (ij[0] * pair_count + ij[1]) * unit
            return -c.sign * maps[at:at + unit]

        def with_body(update):
            body = size - unit - 1
            return ca.vertcat(block[:body], block[body:body + unit] + update, block[size - 1:])

        direct = sum(gain * pair(ij) for ij, gain in c.direct(gains).items())
        vr, vi = f(re, im, with_body(direct))
        dynamic = c.dynamic(gains)
        if dynamic is not None:  # d(s) chi(A) + n(s) (chi(A + h E) - chi(A))/h
            ij, num, den = dynamic
            h = self._dynamic_step(theta, k, ij)
            br, bi = f(re, im, with_body(direct + h * pair(ij)))
            nr, ni = _polynomial(num, re, im)
            dr, di = _polynomial(den, re, im)
            er, ei = (br - vr) / h, (bi - vi) / h
            vr, vi = dr * vr - di * vi + nr * er - ni * ei, dr * vi + di * vr + nr * ei + ni * er
        return ca.Function(f"chi_closed_{plane}_{k}", [re, im, vector], [vr, vi])

    def margin_function(self, k):
        """``|1 + L(i omega)|^2`` of point k's loop as a CasADi function (omega, vector) of
        :meth:`_block`'s vector.

        ``1 + L = det(I - sign K G) = chi_cl / (d_K chi_ol)``: the closed loop's chi over
        the same chi with the gains zeroed, which is the open loop's chi times the
        controller's denominator d_K (a lead-lag keeps its pole, ``d_K = s + pole``).
        """
        import casadi as ca

        f = self._functions[k, self.controller.plane]
        vector, omega = ca.MX.sym("block", f.size1_in(2)), ca.MX.sym("omega")
        start = vector.numel() - len(self.gains)
        opened = [vector[start + n] if self.variables[i].name == GAIN_PREFIX + "pole" else 0.0
                  for n, i in enumerate(self.gains)]
        cr, ci = f(0.0, omega, vector)
        orr, oi = f(0.0, omega, ca.vertcat(vector[:start], *opened))
        return ca.Function(f"margin_{k}", [omega, vector],
                           [(cr * cr + ci * ci) / (orr * orr + oi * oi)])

    def _dynamic_step(self, theta, k, ij):
        """h of :meth:`_closed_chi`: ``h E`` as large as the body's own M, C or K at the
        initial design, in the matrix where E is largest relative to it."""
        lay, c = self.layouts[k], self.controller
        n2, size = lay.dofs[c.plane] ** 2, lay.block_size(c.plane)
        body = theta[self._plane_slice(k, c.plane)][size - 3 * n2 - 1:size - 1]
        at = self._point_start(k) + lay.offsets["loop"] + (ij[0] * len(c.inputs) + ij[1]) * 3 * n2
        E = theta[at:at + 3 * n2]
        ratios = [np.linalg.norm(body[r:r + n2]) / np.linalg.norm(E[r:r + n2])
                  for r in range(0, 3 * n2, n2) if np.any(E[r:r + n2])]
        return float(min(ratios, default=1.0))  # E = 0: a driven input that does nothing

    def _equilibrium_values(self, theta, k):
        start = self._point_start(k)
        return theta[start:start + len(_EQUILIBRIUM_FIELDS)]

    def asymptote(self, theta, k, plane):
        """The cable-mode chain's abscissa [1/s] of point k and plane, from theta."""
        return theta[self._point_start(k) + len(_EQUILIBRIUM_FIELDS)
                     + self.planes.index(plane)]

    def _residual_scale(self, track, theta, p):
        """|d chi/d sigma| times the pendulum rate: residuals then read as relative root moves."""
        import casadi as ca

        f = self._functions[track.point, track.plane]
        re, im = ca.MX.sym("re"), ca.MX.sym("im")
        block = self._block(theta, track.point, track.plane, p)
        out = f(re, im, ca.DM(block))
        jac = ca.Function("j", [re, im], [ca.jacobian(ca.vertcat(*out), re)])
        d = np.array(jac(track.root.real, track.root.imag)).ravel()
        return float(np.hypot(*d)) * self.pendulum[track.point, track.plane] or 1.0

    def root_function(self, track, index):
        """CasADi function (guess, theta block) -> the tracked root scaled by the pendulum rate.

        Newton's method on (Re chi, Im chi), or on chi alone for a real root; its derivatives
        follow from the implicit function theorem. The guess is in rad/s.
        """
        import casadi as ca

        f = self._functions[track.point, track.plane]
        w = self.pendulum[track.point, track.plane]
        size = f.size1_in(2)
        theta = ca.MX.sym("theta", size)
        z = ca.MX.sym("z", 1 if track.real else 2)
        re, im = f(z[0] * w, 0.0 if track.real else z[1] * w, theta)
        residual = re / track.scale if track.real else ca.vertcat(re, im) / track.scale
        newton = ca.rootfinder(f"root_{index}", "newton",
                               ca.Function(f"chi_{index}", [z, theta], [residual]),
                               {"abstol": 1e-12, "max_iter": 30, "show_eval_warnings": False})
        guess = ca.MX.sym("guess", z.numel())
        block = ca.MX.sym("block", size)
        return ca.Function(f"track_{index}", [guess, block], [newton(guess / w, block)])

    def root_gradient(self, track, p, root):
        """d sigma/d p of a root of the design p (implicit function theorem on chi = 0).

        Parameters
        ----------
        track : _Track
        p : array_like
        root : complex
            The root at p.

        Returns
        -------
        complex ndarray, shape (len(variables),)
        """
        import casadi as ca

        p = np.asarray(p, dtype=float)
        theta = self.map.theta(p)
        block = self._block(theta, track.point, track.plane, p)
        f = self._functions[track.point, track.plane]
        re, im = ca.MX.sym("re"), ca.MX.sym("im")
        th = ca.MX.sym("th", block.size)
        value = ca.vertcat(*f(re, im, th))
        jac = ca.Function("j", [re, im, th], [ca.jacobian(value, ca.vertcat(re, im)),
                                              ca.jacobian(value, th)])
        d_sigma, d_theta = (np.array(a) for a in jac(root.real, root.imag, block))
        d_theta_p = self._block_jacobian(p, track.point, track.plane)
        move = -np.linalg.solve(d_sigma, d_theta @ d_theta_p)  # rows: Re, Im
        return move[0] + 1j * move[1]


# --------------------------------------------------------------------------------------------
# The optimisation
# --------------------------------------------------------------------------------------------

@rich_display
@dataclass
class DesignResult:
    """The outcome of :func:`optimize`.

    Attributes
    ----------
    system : TetheredSystem
        The designed system (the base case with the optimal variables).
    variables : dict
        Name -> optimal value (SI).
    initial_abscissa, final_abscissa : float
        Spectral abscissa [1/s] over all operating points and planes, from certified root
        searches of the initial and the final design (including the cable-mode asymptote).
    certified : bool
        True when every final root search is certified and no untracked root lies as far right
        as the objective.
    roots_before, roots_after : dict
        (operating point index, plane) -> RootSet.
    active_constraints : list of str
        Bounds and limits that hold with equality at the optimum.
    stats : dict
        Solver statistics: ``status``, ``success``, ``iterations``, ``rounds``,
        ``evaluations`` (analyses of the design), ``time`` [s], ``tracked`` roots,
        ``margin_frequencies`` ((point, omega [rad/s], followed) where the stability margin
        was imposed; followed: the cut moves with its local minimum of ``|1 + L|``).
    operating_points : list of dict
    notes : tuple of str
    fins : FinGeometry or None
        The fin properties the fin variables were sized with.
    controller : control.StateSpace or None
        The designed controller (its gains are also in ``variables``).
    loops : dict
        Operating point index -> the designed controller's :class:`~tethercs.ClosedLoop`.
    margins : dict
        Operating point index -> the margins of its exact loop
        (:class:`~tethercs.margins.LoopMargins`; :class:`~tethercs.margins.DiskMargins` with
        several driven inputs).
    feasible : bool
        Certified, and the limits checked after the solve hold (the stability margin on the
        exact loop, the actuator gain); ``notes`` says which does not.
    gain_units : dict
        The SI unit of each of the controller's gains, by variable name.
    """

    system: object
    variables: dict
    initial_abscissa: float
    final_abscissa: float
    certified: bool
    roots_before: dict
    roots_after: dict
    active_constraints: list
    stats: dict
    operating_points: list
    notes: tuple = ()
    fins: object = None
    controller: object = None
    loops: dict = field(default_factory=dict)
    margins: dict = field(default_factory=dict)
    feasible: bool = True
    gain_units: dict = field(default_factory=dict)

    def unit(self, name):
        """The SI unit of a design variable."""
        return self.gain_units.get(name) or _variable_unit(name, self.system)

    def provenance(self):
        """What the designed case was made from, as comment lines for its case file.

        The fins are not a part of the case: their increments are folded into the body's
        derivatives and static curves. These lines keep the record (the fin sizes and
        geometry, the other variables, the operating points and the result), so that the
        case is not given the same fins twice.

        Returns
        -------
        list of str
        """
        from .fins import FIN_VARIABLES

        lines = ["designed by tethercs.design.optimize from the case "
                 f"{self.system.name or '(unnamed)'}; its fins are already folded into the body's",
                 "derivatives and static curves: do not add them again."]
        fins = {n: v for n, v in self.variables.items() if n in FIN_VARIABLES}
        if fins:
            geometry = self.fins or FinGeometry()
            lines.append("fins: " + ", ".join(f"{n} = {v:.12g} {FIN_VARIABLES[n]}"
                                              for n, v in fins.items()))
            lines.append("fin geometry: " + ", ".join(
                f"{f.name} = {getattr(geometry, f.name)!r}" for f in dataclasses.fields(geometry)))
        others = {n: v for n, v in self.variables.items()
                  if n not in FIN_VARIABLES and not _is_gain(n)}
        gains = {n: v for n, v in self.variables.items() if _is_gain(n)}
        if gains:
            lines.append("designed with a controller (not a part of the case): "
                         + ", ".join(f"{n} = {v:.12g}" for n, v in gains.items()))
        if others:
            lines.append("variables (SI): " + ", ".join(f"{n} = {v:.12g}" for n, v in
                                                       others.items()))
        for k, point in enumerate(self.operating_points):
            lines.append(f"operating point {k}: " + (", ".join(
                f"{n} = {v}" for n, v in point.items()) or "the case as given"))
        lines.append(f"spectral abscissa {self.initial_abscissa:.6g} -> "
                     f"{self.final_abscissa:.6g} 1/s "
                     f"({'certified' if self.certified else 'NOT certified'})")
        for (k, plane), rs in self.roots_after.items():
            lines.append(f"point {k} {plane}: dominant root "
                         f"{self.roots_before[k, plane].dominant:.6g} -> {rs.dominant:.6g} rad/s")
        return lines

    def save(self, path):
        """Write the designed case (:func:`tethercs.save_case`) with its provenance.

        The record of :meth:`provenance` heads the file as TOML comments, which
        :func:`tethercs.load_case` ignores.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
        """
        from .case import save_case

        return save_case(self.system, path, comments=self.provenance())

    def plot(self, ax=None, window=None):
        """Roots before (open) and after (filled) the design, one panel per plane.

        Parameters
        ----------
        ax : sequence of matplotlib Axes, optional
            One per plane.
        window : (re_min, re_max, im_min, im_max), optional
            Axis limits [rad/s]; default around the dominant roots.

        Returns
        -------
        ndarray of matplotlib Axes
        """
        from .studyplot import plot_design

        return plot_design(self, ax=ax, window=window)

    def _summary(self):
        names = ", ".join(self.variables) or "no variables"
        return (f"{self.system.name or 'case'}: spectral abscissa "
                f"{self.initial_abscissa:.6g} -> {self.final_abscissa:.6g} 1/s "
                f"({'certified' if self.certified else 'NOT certified'}); {names}")

    def _table(self):
        rows = [("variable", name, f"{value:.6g}") for name, value in self.variables.items()]
        for (k, plane), rs in self.roots_after.items():
            before = self.roots_before[k, plane].dominant
            rows.append((f"point {k} {plane}", "dominant root [rad/s]",
                         f"{before:.6g} -> {rs.dominant:.6g}"))
        notes = ("active: " + (", ".join(self.active_constraints) or "none"),) + tuple(
            f"point {k}: margins of the exact loop: {m}" for k, m in self.margins.items()
        ) + tuple(self.notes)
        return Table(f"Design of {self.system.name or 'the case'}: spectral abscissa "
                     f"{self.initial_abscissa:.6g} -> {self.final_abscissa:.6g} 1/s "
                     f"({'certified' if self.certified else 'NOT certified'})",
                     ("", "name", "value"), rows, notes)

    def __str__(self):
        lines = [f"design: spectral abscissa {self.initial_abscissa:.6g} -> "
                 f"{self.final_abscissa:.6g} 1/s "
                 f"({'certified' if self.certified else 'NOT certified'})"]
        lines += [f"  {name} = {value:.6g} {self.unit(name)}".rstrip()
                  for name, value in self.variables.items()]
        lines.append("  active: " + (", ".join(self.active_constraints) or "none"))
        for (k, plane), rs in self.roots_after.items():
            before = self.roots_before[k, plane].dominant
            lines.append(f"  point {k} {plane}: dominant {before:.6g} -> {rs.dominant:.6g} "
                         "rad/s")
        lines += [f"  point {k}: margins of the exact loop: {m}" for k, m in self.margins.items()]
        if self.controller is not None:
            lines.append(f"  controller: {'feasible' if self.feasible else 'NOT feasible'}")
        lines += [f"  note: {note}" for note in self.notes]
        s = self.stats
        lines.append(f"  solver: {s['status']}, {s['iterations']} iterations in "
                     f"{s['rounds']} round(s), {s['evaluations']} analyses, {s['time']:.1f} s")
        return "\n".join(lines)


def _abscissa(root_sets):
    return max(rs.spectral_abscissa for rs in root_sets.values())


def _pick_tracks(root_sets, tracked):
    """The ``tracked`` rightmost roots (upper half plane) of every point and plane."""
    out = []
    for (k, plane), rs in root_sets.items():
        upper = sorted((r for r in rs.roots if r.imag >= -1e-12), key=lambda r: -r.real)
        out += [_Track(k, plane, complex(r.real, max(r.imag, 0.0))) for r in upper[:tracked]]
    return out


def _score(root_sets, objective):
    """The certified objective of a design (lower is better; None: not comparable by roots)."""
    if objective == "abscissa":
        return _abscissa(root_sets)
    if objective == "fin_area":
        return None
    return -min(-rs.dominant.real / abs(rs.dominant) for rs in root_sets.values())


def _untracked(root_sets, tracks, level):
    """Certified roots right of ``level`` that no track follows."""
    found = []
    for (k, plane), rs in root_sets.items():
        mine = [t.root for t in tracks if t.point == k and t.plane == plane]
        tol = 1e-6 * rs.function.scales["pendulum"]
        for r in rs.roots:
            if r.imag < -1e-12 or r.real < level:
                continue
            if all(abs(r - m) > max(tol, 1e-4 * abs(r)) for m in mine):
                found.append(_Track(k, plane, complex(r.real, max(r.imag, 0.0))))
    return found


def optimize(sys, variables, *, operating_points=None, planes=PLANES, objective="abscissa",
             constraints=None, fins=None, controller=None, tracked=2, track=None, max_rounds=4,
             tolerance=None, options=None, progress=False):
    """Choose design variables that maximise the damping of the dominant characteristic root.

    Parameters
    ----------
    sys : TetheredSystem
    variables : sequence of Variable
    operating_points : sequence of dict, optional
        Case changes defining each operating point, e.g.
        ``[{"environment.wind_speed": 2.0}, {"environment.wind_speed": 4.0}]``; all are
        designed for at once. Default: the case itself.
    planes : sequence of {"longitudinal", "lateral"}
    objective : {"abscissa", "damping_ratio", "fin_area"}
        Minimise the largest real part of the tracked roots, maximise their least damping
        ratio, or minimise the total fin area (with ``constraints.abscissa_max`` or
        ``damping_ratio_min`` saying how stable the design must be).
    constraints : Constraints, optional
    fins : FinGeometry, optional
        Properties of the fins whose sizes are variables.
    controller : Controller, optional
        A controller from body outputs to body inputs whose gains are among the variables
        (``"controller.kp"``, ...): co-design. The roots are then the closed loop's in its
        plane (certified searches of :func:`tethercs.feedback` loops), ``constraints.gain_max``
        bounds its actuator gain in the problem, and ``constraints.stability_margin_min`` its
        stability margin: imposed at frequencies of the initial loop's crossover region, then
        checked after each solve on the exact loop (:func:`tethercs.loop_margins`); where the
        exact margin misses the limit its frequency joins the problem and the design is solved
        again (an exchange loop within ``max_rounds``).
    tracked : int
        Rightmost roots (upper half plane) tracked per operating point and plane at the start.
    track : sequence of (point, plane, root), optional
        Roots to track instead (the certificate adds any dominant root left out).
    max_rounds : int
        Solves at most; each adds the untracked roots the certificate finds and the
        frequencies where the exact margin misses its limit.
    tolerance : float, optional
        Relative accuracy of the certified root searches.
    options : dict, optional
        IPOPT options (e.g. ``{"max_iter": 100}``).
    progress : bool
        A progress bar (tqdm, on stderr) over the solver's rounds, naming the current phase.

    Returns
    -------
    DesignResult

    Raises
    ------
    CaseError
        For bad variables, bounds, operating points or constraints.
    DesignError
        When an operating point has no equilibrium at the initial design, or the solver finds
        the constraints infeasible.
    """
    if getattr(sys, "is_free", False):  # a free system: its pendulum mode (free_design)
        return free_optimize(sys, variables, operating_points=operating_points, planes=planes,
                             objective=objective, constraints=constraints, fins=fins,
                             track=track, tolerance=tolerance, options=options)
    if objective not in OBJECTIVES:
        raise CaseError("design.objective", objective, "one of " + ", ".join(map(repr,
                                                                                  OBJECTIVES)))
    if objective == "fin_area" and not any(v.name.endswith("fin_area") for v in variables):
        raise CaseError("design.objective", objective,
                        "a fin-area variable to minimise (horizontal_fin_area, vertical_fin_area)")
    if isinstance(tracked, bool) or not isinstance(tracked, int) or tracked < 1:
        raise CaseError("design.tracked", tracked, "a positive integer")
    start = time.perf_counter()
    bar = _progress_bar(progress, max_rounds)
    problem = DesignProblem(sys, variables, operating_points, planes, constraints, fins,
                            tolerance, controller)
    before = problem.certified_roots(problem.initial)
    tracks = (_pick_tracks(before, tracked) if track is None
              else [_Track(int(k), pl, complex(r)) for k, pl, r in track])
    problem.prepare(before, tracks)
    chains = []  # (point, plane) whose cable-mode asymptote bounds the abscissa
    p, iterations, rounds, after, status, success = problem.initial, 0, 0, before, "", False
    loops = dict(problem.loops)
    margins = {k: _loop_margins(loop) for k, loop in loops.items()}
    if problem.constraints.stability_margin_min is not None:
        problem.margin_cuts = _initial_cuts(margins)
    # the best round: the margin limit met (or missed the least), then the best score
    best = ((_shortfall(problem, margins), _score(before, objective)), p, before, loops,
            margins)
    while rounds < max_rounds:
        rounds += 1
        bar.set_postfix_str(f"round {rounds}: IPOPT, then certified roots")
        p, solved = _solve(problem, tracks, chains, p, objective, options or {})
        iterations += solved["iterations"]
        status, success = solved["status"], solved["success"]
        if solved["infeasible"]:
            raise DesignError(f"the design constraints are infeasible (IPOPT: {status}); "
                              "relax the bounds or limits")
        try:
            after = problem.certified_roots(p)
        except DesignError as exc:  # IPOPT ended where an operating point has no equilibrium
            p, after, loops, margins = best[1:]
            status, success = f"ended without equilibrium ({exc}); kept the best design", False
            break
        loops = dict(problem.loops)
        margins = {k: _loop_margins(loop) for k, loop in loops.items()}
        key = (_shortfall(problem, margins), _score(after, objective))
        if objective != "fin_area" and key < best[0]:
            best = (key, p, after, loops, margins)
        bar.update()
        _update_tracks(tracks, after)
        level = max(t_root.root.real for t_root in tracks)
        missing = _untracked(after, tracks, level - 1e-3 * abs(level))
        bounded = objective == "abscissa" or problem.constraints.abscissa_max is not None
        new_chains = [key for key, rs in after.items() if key not in chains and bounded
                      and rs.asymptote >= level - 1e-3 * abs(level)]
        cuts = _margin_cuts(problem, margins)  # the exchange: where the exact margin misses
        if not missing and not new_chains and not cuts:
            break
        tracks += missing
        chains += new_chains
        problem.margin_cuts += cuts
        problem.prepare(after, tracks)
    if objective != "fin_area" and (_shortfall(problem, margins), _score(after, objective)) \
            > best[0]:  # keep the best round
        p, after, loops, margins = best[1:]
        _update_tracks(tracks, after)
    bar.total = rounds  # the rounds it took: the bar ends full
    bar.set_postfix_str("done")
    bar.close()
    final = _abscissa(after)
    notes = _notes(after, tracks, chains, status, success)
    certified = all(rs.certified for rs in after.values()) and not _untracked(
        after, tracks, max(t.root.real for t in tracks) - 1e-3 * abs(final))
    unmet = _unmet_limits(problem, p, margins) + _unstable_loops(problem, after)
    return DesignResult(
        system=problem.system(p), variables={v.name: float(x) for v, x in
                                             zip(problem.variables, p)},
        initial_abscissa=_abscissa(before), final_abscissa=final, certified=bool(certified),
        roots_before=before, roots_after=after,
        active_constraints=_active(problem, p),
        stats=dict(status=status, success=success, iterations=iterations, rounds=rounds,
                   evaluations=problem.map.evaluations, time=time.perf_counter() - start,
                   tracked=[(t.point, t.plane, t.root) for t in tracks], chains=chains,
                   margin_frequencies=list(problem.margin_cuts)),
        operating_points=problem.points, notes=tuple(notes + unmet), fins=problem.fins,
        controller=problem.controller_system(p), loops=loops, margins=margins,
        feasible=bool(certified and not unmet),
        gain_units={n: problem.controller.gain_unit(n) for n in problem.controller.gain_names}
        if problem.controller else {})


def _loop_margins(loop):
    """The margins of the exact loop: gain, phase and stability margins of one driven input,
    else the disk margins."""
    from .margins import disk_margins, loop_margins

    return loop_margins(loop) if len(loop.inputs) == 1 else disk_margins(loop)


def _unmet_limits(problem, p, margins):
    """Why the design misses a limit checked after the solve (the loop's stability margin on
    the exact loop, the actuator gain), one note each."""
    limits, out = problem.constraints, []
    if limits.stability_margin_min is not None:
        out += [f"point {k}: stability margin {m.sm:.6g} below the limit "
                f"{limits.stability_margin_min:g} (exact loop): not feasible"
                for k, m in margins.items() if not m.sm >= limits.stability_margin_min]
    if limits.gain_max is not None:
        out += [f"{name} gain {gain:.6g} above the limit {limits.gain_max:g}: not feasible"
                for name, gain in zip(problem.controller.outputs, actuator_gains(problem, p))
                if gain > limits.gain_max * (1 + 1e-6)]
    return out


def _unstable_loops(problem, root_sets):
    """A stability margin limit presumes a stable closed loop (|1 + L| says how far the loop
    is from losing its stability): one note per point whose closed loop is unstable or
    neutral (an uncertified verdict is the ``certified`` flag's)."""
    if problem.constraints.stability_margin_min is None:
        return []
    plane = problem.controller.plane
    return [f"point {k}: the closed loop is {root_sets[k, plane].stability} (abscissa "
            f"{root_sets[k, plane].spectral_abscissa:.6g} 1/s): its stability margin is no "
            "margin, not feasible" for k in range(len(problem.points))
            if not root_sets[k, plane].stability.startswith("stable")]


def _progress_bar(enabled, rounds):
    """A bar over the solver's rounds (at most ``rounds``; it stops early when certified)."""
    from tqdm.auto import tqdm

    return tqdm(total=rounds, desc="design", unit="round", disable=not enabled, leave=True,
                postfix="certified roots of the initial design")


def _notes(root_sets, tracks, chains, status, success):
    """What the result's reader must know: a dominant cable-mode chain, a solver that stopped."""
    notes = []
    level = max(t.root.real for t in tracks)
    for (k, plane), rs in root_sets.items():
        if (k, plane) in chains or rs.asymptote >= level:
            notes.append(f"point {k} {plane}: the cable-mode chain's asymptote "
                         f"{rs.asymptote:.6g} 1/s bounds the abscissa (the cable's drag "
                         "damping; the design moves it only through the cable's shape)")
        if not rs.certified:
            notes.append(f"point {k} {plane}: root search not certified ({'; '.join(rs.notes)})")
    if not success:
        notes.append(f"IPOPT stopped with {status}")
    return notes


def _update_tracks(tracks, root_sets):
    """Move each track to the nearest certified root of its point and plane."""
    for t in tracks:
        roots = root_sets[t.point, t.plane].roots
        upper = roots[roots.imag >= -1e-12]
        if upper.size:
            r = upper[np.argmin(np.abs(upper - t.root))]
            t.root = complex(r.real, max(r.imag, 0.0))


def _solve(problem, tracks, chains, p0, objective, options):
    """One IPOPT solve with the given tracked roots; returns the design and solver stats.

    The problem is posed in the design variables alone: each tracked root is a function of
    theta(p) through a Newton root finder on chi (CasADi's ``rootfinder``, differentiated by the
    implicit function theorem). Carrying the roots as unknowns with chi = 0 as equality
    constraints instead leaves IPOPT's limited-memory Hessian a poor model of the curvature
    along the constraints: it crept in steps of 1e-4 and stopped at the iteration limit.
    """
    import casadi as ca

    n_p = len(problem.variables)
    width = problem.upper - problem.lower
    statics = _statics_callback(problem.map, n_p, problem.map.theta(p0).size)
    u = ca.MX.sym("u", n_p)  # design variables scaled to [0, 1]
    p = problem.lower + width * u
    theta = statics(p)
    real_parts, sizes = [], []
    unit = max(problem.pendulum.values())  # t is the abscissa in units of the fastest pendulum
    for j, t in enumerate(tracks):
        w = problem.pendulum[t.point, t.plane]
        z = problem.root_function(t, j)(_guess(t), problem._block(theta, t.point, t.plane, p))
        a, b = (z, 0.0) if t.real else (z[0], z[1])  # the root over its own pendulum rate
        real_parts.append(a * (w / unit))
        sizes.append(ca.sqrt(a * a + b * b) * (w / unit))
    bound = ca.MX.sym("t")
    scaled = [t.root / unit for t in tracks]
    if objective == "abscissa":
        start = max([r.real for r in scaled]
                    + [problem.asymptote(problem.map.theta(p0), k, pl) / unit
                       for k, pl in chains])
        g = [a - bound for a in real_parts]
        g += [problem.asymptote(theta, k, pl) / unit - bound for k, pl in chains]
        cost = bound
    elif objective == "damping_ratio":
        start = min(-r.real / abs(r) for r in scaled)
        g = [a + bound * r for a, r in zip(real_parts, sizes)]  # z <= -a/|sigma|
        cost = -bound
    else:  # "fin_area": the bound is the total fin area over its budget scale
        areas = [i for i, v in enumerate(problem.variables) if v.name.endswith("fin_area")]
        size = max(float(problem.upper[areas].sum()), 1e-6)
        start = float(p0[areas].sum()) / size
        g = [sum(p[i] for i in areas) / size - bound]
        cost = bound
    start += 1e-3 * abs(start) * (-1.0 if objective == "damping_ratio" else 1.0)  # feasible
    limits = problem.constraints
    if limits.abscissa_max is not None:
        g += [a - limits.abscissa_max / unit for a in real_parts]
        g += [problem.asymptote(theta, k, pl) / unit - limits.abscissa_max / unit
              for k, pl in chains]
    if limits.damping_ratio_min is not None:
        g += [a + limits.damping_ratio_min * r for a, r in zip(real_parts, sizes)]
    lbg, ubg = [-ca.inf] * len(g), [0.0] * len(g)
    for expr, lo, hi in _limit_expressions(problem, theta, p) + _margin_expressions(
            problem, theta, p):
        g.append(expr)
        lbg.append(lo)
        ubg.append(hi)
    nlp = {"x": ca.vertcat(u, bound), "f": cost, "g": ca.vertcat(*g)}
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.print_level": 0,
            "ipopt.sb": "yes", "print_time": False, "ipopt.max_iter": 200,
            "ipopt.max_wall_time": 300.0,  # per solve: line searches at a steep frontier
            "show_eval_warnings": False,  # NaN where a trial design has no equilibrium
            # theta's Jacobian is a central difference of an equilibrium solved to ~1e-11:
            # good to ~1e-8, with the objective scaled by the pendulum rate to O(0.1)
            "ipopt.tol": 1e-7, "ipopt.acceptable_tol": 1e-3, "ipopt.acceptable_iter": 5,
            # ... and stop when five steps in a row improve the objective by less than 1e-6
            # of itself: a flat objective (a cable-mode asymptote the body barely moves) would
            # otherwise creep at the limited-memory Hessian's initial scale to the iteration limit
            "ipopt.acceptable_obj_change_tol": 1e-6}
    opts.update({f"ipopt.{k}": v for k, v in options.items()})
    solver = ca.nlpsol("design", "ipopt", nlp, opts)
    guess = list((p0 - problem.lower) / width) + [start]
    problem.map.failure, problem.map.failures = None, 0
    try:
        out = solver(x0=guess, lbx=[0.0] * n_p + [-ca.inf], ubx=[1.0] * n_p + [ca.inf],
                     lbg=lbg, ubg=ubg)
    except RuntimeError:
        if problem.map.failure is None:
            raise
        # IPOPT stepped where an operating point has no equilibrium and could not recover:
        # keep this round's start, say why
        return p0, dict(status=f"stopped: {problem.map.failure}", success=False,
                        iterations=int(solver.stats().get("iter_count", 0)), infeasible=False)
    stats = solver.stats()
    x = np.array(out["x"]).ravel()
    p_opt = problem.lower + width * np.clip(x[:n_p], 0.0, 1.0)
    status = stats.get("return_status", "")
    return p_opt, dict(status=status, success=bool(stats.get("success")),
                       iterations=int(stats.get("iter_count", 0)),
                       infeasible="Infeasible" in status)


def _guess(track):
    """A tracked root's start value, scaled by the pendulum rate (see root_function)."""
    return [track.root.real] if track.real else [track.root.real, track.root.imag]


def _limit_expressions(problem, theta, p):
    """(expression, lower, upper) of the statics limits and the fin budget, scaled to O(1)."""
    out = []
    for k, base in enumerate(problem.point_systems):
        values = problem._equilibrium_values(theta, k)
        initial = problem._equilibrium_values(problem.map.theta(problem.initial), k)
        reference = max(float(initial[_EQUILIBRIUM_FIELDS.index("tension_top")]), 1.0)
        for name, sign, limit in problem.constraints.statics():
            value = values[_EQUILIBRIUM_FIELDS.index(name)]
            scale = reference if name.startswith("tension") else 1.0
            out.append(((value - limit) * sign / scale, -np.inf, 0.0))
    budget = problem.constraints.fin_area_max
    areas = [i for i, v in enumerate(problem.variables) if v.name.endswith("fin_area")]
    if budget is not None and areas:
        total = sum(p[i] for i in areas)
        out.append(((total - budget) / max(budget, 1.0), -np.inf, 0.0))
    limit = problem.constraints.gain_max
    if limit is not None:
        out += [(square / limit**2 - 1.0, -np.inf, 0.0)
                for _, square in _squared_gains(problem, p)]
    return out


def _margin_expressions(problem, theta, p):
    """(expression, lower, upper) of the stability margin at the frequencies of
    ``problem.margin_cuts``: ``1 - |1 + L(i omega)|^2 / sm^2 <= 0``, sm the limit raised by
    ``_MARGIN_SLACK`` (the form ``|chi_cl|^2 >= sm^2 |d_K chi_ol|^2`` of
    :meth:`DesignProblem.margin_function` over ``|d_K chi_ol|^2``, nonzero on the axis for a
    plant with no undamped mode)."""
    limit = problem.constraints.stability_margin_min
    if limit is None:
        return []
    target = (limit * (1.0 + _MARGIN_SLACK)) ** 2
    plane = problem.controller.plane
    out = []
    for k, w, follow in problem.margin_cuts:
        block = problem._block(theta, k, plane, p)
        w = _local_minimum(problem._margins[k], w)(block) if follow else w
        out.append((1.0 - problem._margins[k](w, block) / target, -np.inf, 0.0))
    return out


def _local_minimum(margin, omega):
    """CasADi function (block) -> the frequency of the local minimum of ``margin`` next to
    ``omega``: Newton's method on its slope in log-frequency (differentiated by the implicit
    function theorem), so the cut follows a resonant dip of |1 + L| as the design moves it.
    """
    import casadi as ca

    x, block = ca.MX.sym("x"), ca.MX.sym("block", margin.size1_in(1))
    slope = ca.gradient(margin(omega * ca.exp(x), block), x)
    newton = ca.rootfinder("dip", "newton", ca.Function("slope", [x, block], [slope]),
                           {"abstol": 1e-12, "max_iter": 30, "show_eval_warnings": False})
    v = ca.MX.sym("v", block.numel())
    return ca.Function("dip_omega", [v], [omega * ca.exp(newton(0.0, v))])


def _initial_cuts(margins):
    """(point, omega, False): the fixed frequencies where the margin constraint starts, each
    local minimum of |1 + L| on the initial loop's adaptive grid (the crossover region) with
    a log grid of _MARGIN_GRID points per decade one decade either side."""
    out = []
    for k, m in margins.items():
        distance = np.abs(1.0 + m.loop)
        inner = 1 + np.flatnonzero((distance[1:-1] <= distance[:-2])
                                   & (distance[1:-1] <= distance[2:]))
        centres = np.unique(np.concatenate([m.omega[inner], [m.wms]]))
        steps = np.logspace(-1.0, 1.0, 2 * _MARGIN_GRID + 1)
        out += [(k, float(w), False) for w in np.unique(np.outer(centres, steps))]
    return out


def _margin_cuts(problem, margins):
    """(point, omega, followed) of each loop whose exact margin misses the limit: its
    minimum's frequency, the cut the next solve adds; one inside the grid is a dip the cut
    follows (:func:`_local_minimum`), one at the grid's end stays there."""
    limit = problem.constraints.stability_margin_min
    if limit is None:
        return []
    return [(k, float(m.wms), bool(m.omega[0] < m.wms < m.omega[-1]))
            for k, m in margins.items() if not m.sm >= limit]


def _shortfall(problem, margins):
    """How far the exact margins fall below the limit (0 when met or unlimited)."""
    limit = problem.constraints.stability_margin_min
    if limit is None or not margins:
        return 0.0
    return max(0.0, limit - min(m.sm for m in margins.values()))


def _squared_gains(problem, p):
    """(driven index, squared gain) of :meth:`Controller.actuator_gains_squared` at p."""
    return problem.controller.actuator_gains_squared(
        {v.name: p[i] for i, v in enumerate(problem.variables)})


def actuator_gains(problem, p):
    """Each driven input's actuator gain (the largest that ``gain_max`` bounds), or []."""
    if problem.controller is None:
        return []
    squares = _squared_gains(problem, p)
    return [math.sqrt(max(float(v) for i, v in squares if i == row))
            for row in range(len(problem.controller.outputs))]


def _polynomial(coefficients, re, im):
    """(Re, Im) of a polynomial at s = re + i im, by Horner's rule (descending powers)."""
    vr, vi = 0.0, 0.0
    for a in coefficients:
        vr, vi = vr * re - vi * im + a, vr * im + vi * re
    return vr, vi


def _active(problem, p):
    """Names of the bounds and limits that hold with equality (within 1e-6 relative)."""
    out = []
    for var, x in zip(problem.variables, p):
        width = var.upper - var.lower
        if x <= var.lower + 1e-6 * width:
            out.append(f"{var.name} >= {var.lower:g}")
        elif x >= var.upper - 1e-6 * width:
            out.append(f"{var.name} <= {var.upper:g}")
    theta = problem.map.theta(p)
    for k in range(len(problem.points)):
        values = problem._equilibrium_values(theta, k)
        for name, sign, limit in problem.constraints.statics():
            value = values[_EQUILIBRIUM_FIELDS.index(name)]
            if abs(value - limit) <= 1e-6 * max(abs(limit), 1.0):
                out.append(f"point {k}: {name} {'<=' if sign > 0 else '>='} {limit:g}")
    budget = problem.constraints.fin_area_max
    areas = [i for i, v in enumerate(problem.variables) if v.name.endswith("fin_area")]
    if budget is not None and areas and sum(p[i] for i in areas) >= budget * (1 - 1e-6):
        out.append(f"fin area <= {budget:g}")
    limit = problem.constraints.gain_max
    for name, gain in zip(problem.controller.outputs if problem.controller else (),
                          actuator_gains(problem, p)):
        if limit is not None and gain >= limit * (1 - 1e-6):
            out.append(f"{name} gain <= {limit:g}")
    return out
