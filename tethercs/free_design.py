"""Design on a free system: the line length (or any quantity of the case) that best damps a
named mode, the payload's pendulum swing (:func:`tethercs.design.optimize` of a system with
``lower_end.kind = "free"`` comes here).

The objective is the mode's damping ratio (maximised) or its real part (minimised), the worst
over the operating points and planes. At each trial design the mode is found by Newton's
method on the exact characteristic function (its sections chosen by the accuracy loop) from
the two bodies' swing on a massless string (:func:`tethercs.free_sweep.pendulum_seed`, as the
sweeps follow it); the bounded optimiser is scipy's: Brent's method on one variable, Powell's
on several (the objective has no derivative formula here: the free chain has no CasADi form).
A fresh certified search at the optimum (:func:`tethercs.roots.free_roots`) certifies the
result: every root set complete, and the optimised mode one of its roots.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .design_spec import Variable, _is_number, check_bounds
from .display import Table, rich_display
from .errors import CaseError, DesignError, TethercsError
from .free_exact import free_characteristic
from .free_linear import free_linearize
from .free_sweep import pendulum_root
from .model import PLANES
from .validation import check_plane, field_path

__all__ = ["FreeDesignResult", "free_optimize", "FREE_OBJECTIVES", "FREE_MODES"]

FREE_OBJECTIVES = ("damping_ratio", "abscissa")
FREE_MODES = ("pendulum",)


@rich_display
@dataclass
class FreeDesignResult:
    """The outcome of the design of a free system (:func:`free_optimize`).

    Attributes
    ----------
    system : TetheredSystem
        The designed system.
    variables : dict
        Name -> optimal value (SI).
    mode : str
        The designed mode ("pendulum").
    objective : str
    initial_abscissa, final_abscissa : float
        The mode's largest real part [1/s] over the operating points and planes, before and
        after (a free system's spectral abscissa is 0: its cable modes' decay tends to 0).
    initial_damping_ratio, final_damping_ratio : float
        The mode's least damping ratio.
    mode_before, mode_after : dict
        (operating point index, plane) -> the mode's root [rad/s].
    roots_before, roots_after : dict
        (operating point index, plane) -> FreeRootSet of certified searches.
    certified : bool
        True when every final search is certified and holds the optimised mode's root.
    active_constraints : list of str
        The bounds the optimum sits on.
    stats : dict
        ``status``, ``success``, ``evaluations``, ``time`` [s].
    operating_points : list of dict
    notes : tuple of str
    """

    system: object
    variables: dict
    mode: str
    objective: str
    initial_abscissa: float
    final_abscissa: float
    initial_damping_ratio: float
    final_damping_ratio: float
    mode_before: dict
    mode_after: dict
    roots_before: dict
    roots_after: dict
    certified: bool
    active_constraints: list
    stats: dict
    operating_points: list
    notes: tuple = ()

    def provenance(self):
        """What the designed case was made from, as comment lines for its case file."""
        lines = [f"designed by tethercs.design.optimize from the case "
                 f"{self.system.name or '(unnamed)'}: the {self.mode} mode's "
                 f"{self.objective.replace('_', ' ')}",
                 "variables (SI): " + ", ".join(f"{n} = {v:.12g}"
                                                for n, v in self.variables.items())]
        lines += [f"operating point {k}: " + (", ".join(f"{n} = {v}" for n, v in p.items())
                                              or "the case as given")
                  for k, p in enumerate(self.operating_points)]
        lines.append(f"{self.mode} mode damping ratio {self.initial_damping_ratio:.6g} -> "
                     f"{self.final_damping_ratio:.6g} "
                     f"({'certified' if self.certified else 'NOT certified'})")
        return lines

    def save(self, path):
        """Write the designed case with its provenance as TOML comments."""
        from .case import save_case

        return save_case(self.system, path, comments=self.provenance())

    def plot(self, ax=None, window=None):
        """Roots before (open) and after (filled), one panel per plane
        (:func:`tethercs.studyplot.plot_design`)."""
        from .studyplot import plot_design

        return plot_design(self, ax=ax, window=window)

    def _headline(self):
        """What the objective changed: the mode's damping ratio, or its real part."""
        what, before, after, unit = (
            ("damping ratio", self.initial_damping_ratio, self.final_damping_ratio, "")
            if self.objective == "damping_ratio" else
            ("real part", self.initial_abscissa, self.final_abscissa, " 1/s"))
        return (f"{what} of the {self.mode} mode {before:.6g} -> {after:.6g}{unit} "
                f"({'certified' if self.certified else 'NOT certified'})")

    def _summary(self):
        return (f"{self.system.name or 'case'}: {self._headline()}; "
                + (", ".join(self.variables) or "no variables"))

    def _table(self):
        rows = [("variable", name, f"{value:.6g}") for name, value in self.variables.items()]
        rows += [(f"point {k} {plane}", f"{self.mode} root [rad/s]",
                  f"{self.mode_before[k, plane]:.6g} -> {root:.6g}")
                 for (k, plane), root in self.mode_after.items()]
        notes = ("active: " + (", ".join(self.active_constraints) or "none"),) + self.notes
        return Table(f"Design of {self.system.name or 'the case'}: {self._headline()}",
                     ("", "name", "value"), rows, notes)

    def __str__(self):
        lines = [f"design: {self._headline()}"]
        lines += [f"  {name} = {value:.6g}" for name, value in self.variables.items()]
        lines.append("  active: " + (", ".join(self.active_constraints) or "none"))
        lines += [f"  point {k} {plane}: {self.mode} {self.mode_before[k, plane]:.6g} -> "
                  f"{root:.6g} rad/s" for (k, plane), root in self.mode_after.items()]
        lines += [f"  note: {note}" for note in self.notes]
        s = self.stats
        lines.append(f"  solver: {s['status']}, {s['evaluations']} analyses, "
                     f"{s['time']:.1f} s")
        return "\n".join(lines)


def free_optimize(sys, variables, *, operating_points=None, planes=PLANES,
                  objective="damping_ratio", constraints=None, fins=None, track=None,
                  tolerance=None, options=None):
    """Choose quantities of a free system that best damp its pendulum mode.

    :func:`tethercs.design.optimize` of a free system (``lower_end.kind = "free"``); its
    arguments, with these differences: the designed mode is the pendulum mode (the two
    bodies swinging against each other); ``objective`` is "damping_ratio" (maximise its
    least damping ratio over the operating points and planes) or "abscissa" (minimise its
    largest real part); no fin sizes, constraints or tracked roots (bound the variables
    instead; ``fins`` is unused).

    Parameters
    ----------
    sys : TetheredSystem
    variables : sequence of Variable
        Quantities of the case by dotted path: ``"cable.length"``,
        ``"lower_end.body.mass"``, ``"lower_end.body.attachment.z"``, ...
    operating_points : sequence of dict, optional
    planes : sequence of {"longitudinal", "lateral"}
    objective : {"damping_ratio", "abscissa"}
    tolerance : float, optional
        Relative accuracy of the roots (default ``analysis.tolerance``).
    options : dict, optional
        scipy options: ``xatol`` (the variables' accuracy relative to their range, default
        1e-6), ``maxiter``.

    Returns
    -------
    FreeDesignResult

    Raises
    ------
    CaseError
        For a variable that is not a quantity of the free system (a fin size, the wind
        speed), bad bounds, an unknown objective, constraints or tracked roots.
    DesignError
        When an operating point has no steady flight at the initial design.
    """
    del fins  # no fin variables on a free system (a fin size is no quantity of its case)
    _refuse_unsupported(objective, constraints, track)
    planes = tuple(check_plane(p) for p in planes)
    variables = _checked_variables(sys, variables)
    points = [dict(p) for p in (operating_points or [{}])]
    start = time.perf_counter()
    problem = _Problem(sys, variables, points, planes, tolerance)
    x0 = np.array([v.initial if v.initial is not None else
                   float(np.clip(_value(sys, v.name), v.lower, v.upper)) for v in variables])
    x, status, success = problem.solve(x0, objective, options or {})
    before, after = (problem.certified(problem.design(p)) for p in (x0, x))
    mode_before, mode_after = (_mode_roots(rs, problem.modes(p)) for rs, p in ((before, x0),
                                                                              (after, x)))
    certified, notes = _certificate(after, problem.modes(x), problem.tolerance)
    span = np.array([v.upper - v.lower for v in variables])
    active = [f"{v.name} {side}" for v, value, s in zip(variables, x, span)
              for side, bound in (("lower", v.lower), ("upper", v.upper))
              if abs(value - bound) <= 1e-4 * s]
    return FreeDesignResult(
        system=problem.design(x), variables={v.name: float(xi) for v, xi in zip(variables, x)},
        mode="pendulum", objective=objective,
        initial_abscissa=max(r.real for r in mode_before.values()),
        final_abscissa=max(r.real for r in mode_after.values()),
        initial_damping_ratio=min(_zeta(r) for r in mode_before.values()),
        final_damping_ratio=min(_zeta(r) for r in mode_after.values()),
        mode_before=mode_before, mode_after=mode_after, roots_before=before,
        roots_after=after, certified=certified, active_constraints=active,
        stats=dict(status=status, success=success, evaluations=problem.evaluations,
                   time=time.perf_counter() - start),
        operating_points=points, notes=tuple(notes))


def _refuse_unsupported(objective, constraints, track):
    if objective not in FREE_OBJECTIVES:
        raise CaseError("design.objective", objective, "for a free system, one of "
                        + ", ".join(map(repr, FREE_OBJECTIVES)) + " (of its pendulum mode)")
    limits = constraints is not None and any(getattr(constraints, f) is not None
                                             for f in constraints.__dataclass_fields__)
    for name, value, given in (("constraints", constraints, limits),
                               ("track", track, track is not None)):
        if given:
            raise CaseError(f"design.{name}", value, "none for a free system: its design "
                            "bounds the variables and follows the pendulum mode")


def _value(sys, path):
    steps = field_path(sys, path)
    return steps[-1][2] if len(steps) == path.count(".") + 1 else None


def _checked_variables(sys, variables):
    """The variables, each a quantity of the free system with sound bounds."""
    if not variables:
        raise CaseError("design.variables", variables, "at least one design variable")
    names = [getattr(v, "name", None) for v in variables]
    for i, var in enumerate(variables):
        where = f"design.variables[{i}]"
        if not isinstance(var, Variable):
            raise CaseError(where, var, "a tethercs.design.Variable")
        if names.count(var.name) > 1:
            raise CaseError(f"{where}.name", var.name, "each variable once")
        steps = field_path(sys, var.name) if isinstance(var.name, str) else []
        if (not steps or len(steps) != var.name.count(".") + 1
                or steps[-1][1].metadata.get("kind") != "quantity"
                or not _is_number(steps[-1][2]) or var.name.startswith("environment.wind")):
            raise CaseError(f"{where}.name", var.name, "a quantity of the free system by its "
                            "dotted path, e.g. 'cable.length', 'lower_end.body.mass' or "
                            "'lower_end.body.attachment.z' (no fins, no wind speed)")
        check_bounds(var, where)
        for bound in (var.lower, var.upper):
            sys.replace(var.name, float(bound))  # the model checks the field's range
    return list(variables)


class _Problem:
    """The designs and the mode's roots at each: what the optimiser evaluates."""

    def __init__(self, sys, variables, points, planes, tolerance):
        self.system, self.variables, self.points, self.planes = sys, variables, points, planes
        self.tolerance = sys.analysis.tolerance if tolerance is None else tolerance
        self.evaluations = 0
        self._cache = {}

    def design(self, x):
        return self.system.replace({v.name: float(xi) for v, xi in zip(self.variables, x)})

    def modes(self, x):
        """(point, plane) -> the pendulum root at design ``x`` (Newton from the massless
        string's swing, on the exact function of the accuracy loop's sections)."""
        key = tuple(float(v) for v in x)
        if key not in self._cache:
            self.evaluations += 1
            design = self.design(x)
            self._cache[key] = {(k, plane): _pendulum_root(lin, plane, self.tolerance)
                                for k, lin in enumerate(self._models(design))
                                for plane in self.planes}
        return self._cache[key]

    def _models(self, design):
        for k, point in enumerate(self.points):
            try:
                yield free_linearize(design.replace(point) if point else design)
            except TethercsError as exc:
                raise DesignError(f"operating point {k} has no steady flight at "
                                  f"{self._named(design)}: {exc}") from None

    def _named(self, design):
        return ", ".join(f"{v.name} = {_value(design, v.name):.6g}" for v in self.variables)

    def score(self, x, objective):
        """What the optimiser minimises: minus the least damping ratio, or the largest real
        part."""
        roots = list(self.modes(x).values())
        if objective == "damping_ratio":
            return -min(_zeta(r) for r in roots)
        return max(r.real for r in roots)

    def solve(self, x0, objective, options):
        from scipy.optimize import minimize, minimize_scalar

        self.modes(x0)  # an initial design without a steady flight is the user's error
        lower = np.array([v.lower for v in self.variables])
        upper = np.array([v.upper for v in self.variables])
        xatol = float(options.get("xatol", 1e-6))
        maxiter = int(options.get("maxiter", 200))
        try:
            if len(self.variables) == 1:
                out = minimize_scalar(lambda t: self.score([t], objective), method="bounded",
                                      bounds=(lower[0], upper[0]),
                                      options=dict(xatol=xatol * (upper[0] - lower[0]),
                                                   maxiter=maxiter))
                x = np.array([out.x])
            else:
                out = minimize(lambda p: self.score(p, objective), x0, method="Powell",
                               bounds=list(zip(lower, upper)),
                               options=dict(xtol=xatol, maxiter=maxiter))
                x = np.clip(out.x, lower, upper)
        except DesignError as exc:
            raise DesignError(f"the optimiser reached a design without a steady flight "
                              f"({exc}); narrow the variables' bounds") from None
        if self.score(x, objective) > self.score(x0, objective):
            return x0, f"{out.message} (kept the initial design: no better one found)", False
        return x, str(out.message), bool(out.success)

    def certified(self, design):
        """(point, plane) -> FreeRootSet of a certified search of the default region."""
        from .roots import free_roots

        return {(k, plane): free_roots(lin, plane, tolerance=self.tolerance)
                for k, lin in enumerate(self._models(design)) for plane in self.planes}


def _pendulum_root(lin, plane, tolerance):
    root = pendulum_root(free_characteristic(lin, plane, tolerance=tolerance),
                         lin.plane(plane))
    if root is None:
        raise DesignError(f"the pendulum mode of the {plane} plane: Newton's method did not "
                          "converge from the massless string's swing")
    return root


def _zeta(root):
    return -root.real / abs(root)


def _mode_roots(root_sets, modes):
    """(point, plane) -> the certified root nearest the mode's (upper half-plane or real,
    not the position root)."""
    out = {}
    for key, rs in root_sets.items():
        upper = rs.roots[(rs.roots.imag >= 0) & ~np.asarray(rs.rigid_body, bool)]
        out[key] = complex(upper[np.argmin(np.abs(upper - modes[key]))])
    return out


def _certificate(root_sets, modes, tolerance):
    """Whether every search is certified and holds the optimised mode; notes where not."""
    notes = []
    for (k, plane), rs in root_sets.items():
        if not rs.certified:
            notes.append(f"point {k} {plane}: the search at the optimum was not certified")
        nearest = np.min(np.abs(rs.roots - modes[k, plane]))
        if nearest > tolerance * abs(modes[k, plane]) + rs.errors.max():
            notes.append(f"point {k} {plane}: the optimised mode {modes[k, plane]:.6g} is "
                         f"not a root of the certified search (nearest {nearest:.3g} away)")
    return not notes, notes
