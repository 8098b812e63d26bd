"""Certified root finding for the exact characteristic functions.

The method is DeLaurier's roots-locus plot, automated and made complete:

1. **Certificate.** The argument principle on the region's boundary counts the roots inside:
   the boundary is sampled until every step's phase change is small and agrees with the one
   predicted by the logarithmic derivative chi'/chi, so no turn of the phase is missed; a root on
   or very near the boundary shows as a step that cannot be resolved, and is reported.
2. **Mapping.** chi is evaluated on a grid over the region (one vectorised call). The phase
   steps along the grid's edges give each cell's winding number, i.e. how many roots it holds:
   the cells where the zero-contours of Re chi and Im chi cross.
3. **Polishing.** Newton's method, vectorised over all cells that hold a root, started at each
   cell's centre; a root must land in its own cell. Cells holding several roots, or whose Newton
   iteration leaves the cell, are mapped again on a finer grid, recursively; a cluster that does
   not separate down to a tiny cell is a multiple root and is reported with its multiplicity.
4. **Accuracy.** The roots are polished again with the cable integrated on twice as many
   sections; the change estimates the discretisation error, and sections are doubled until it
   meets the tolerance.

The roots found, counted with multiplicity, must equal the boundary's count: then the set is
certified complete for the region.
"""

from __future__ import annotations

import cmath
import copy
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .errors import RootFindingError
from .entry_points import characteristic, refined_function
from .exact import (_MAX_SEGMENTS, CharacteristicFunction, Convergence, check_plane,
                    check_tolerance, conjugate_pairs, default_probes, physical_scales)
from .regions import (_NEWTON_ITERATIONS, _newton, paper_seeded_region,  # noqa: F401
                      widened_region)
from .free_exact import FreeCharacteristicFunction, free_characteristic, free_region
from .theories import theory_of

__all__ = ["roots", "RootSet", "track_root", "default_region", "winding_number",
           "covers_unstable_roots", "disc_windings", "certify_cluster", "uncertainty",
           "free_roots"]

_GRID = 48  # cells along each side of the first map of a region
_SUBGRID = 6  # cells along each side when a cell is mapped again
_MAX_DEPTH = 12
_CLUSTER = 1e-6  # cells holding several roots are not mapped below this (times the pendulum
# frequency): their roots are left to the small-disc certificate of multiplicities


@rich_display
@dataclass(frozen=True)
class RootSet:
    """All characteristic roots of one plane in a rectangle of the complex plane.

    Attributes
    ----------
    plane : str
    roots : complex ndarray
        Roots [rad/s], sorted by decreasing real part, then increasing imaginary part.
    multiplicity : int ndarray
        Multiplicity of each root (1 unless a multiple root was found).
    errors : float ndarray
        Estimated absolute error of each root [rad/s]: the larger of the last Newton step and
        the change when the cable sections are halved.
    region : tuple
        (re_min, re_max, im_min, im_max) [rad/s].
    count : int
        Number of roots in the region by the argument principle on its boundary.
    certified : bool
        True when the boundary count was resolved and equals the roots found (with
        multiplicity): no root of ``function`` in the region is missing. Whether the roots
        meet the tolerance is ``convergence.met``.
    notes : tuple of str
        What the certificate found doubtful (root near the boundary, multiple roots, ...).
    asymptote : float
        Real part [1/s] approached by the high-frequency chain of cable modes.
    time_scale : float or None
        t* = b/(2U) of the derivatives (None in calm air or without a reference length).
    convergence : Convergence
    function : CharacteristicFunction
    covers : bool
        True when the region holds every root that can lie right of the imaginary axis (the
        default region, or one containing its right part): only then does a stable or
        neutral verdict speak for the system (see :attr:`stability`).
    rigid_body : bool ndarray or None
        Which roots are the rigid-body roots of a free system (its position, exactly 0 by
        the translation invariance): reported, but left out of :attr:`dominant` and the
        verdict, which speak for the motions (None: no rigid-body root).
    """

    plane: str
    roots: np.ndarray
    multiplicity: np.ndarray
    errors: np.ndarray
    region: tuple
    count: int
    certified: bool
    notes: tuple
    asymptote: float
    time_scale: float | None
    convergence: Convergence
    function: CharacteristicFunction = field(repr=False, compare=False)
    covers: bool = True
    rigid_body: np.ndarray | None = None

    def __len__(self):
        return len(self.roots)

    @property
    def frequency(self):
        """Damped natural frequency |Im sigma| [rad/s]."""
        return np.abs(self.roots.imag)

    @property
    def natural_frequency(self):
        """Undamped natural frequency |sigma| [rad/s]."""
        return np.abs(self.roots)

    @property
    def damping_ratio(self):
        """-Re sigma / |sigma| (1 for a stable real root, negative when unstable; 0 for a
        root at the origin within its error, such as a neutral yaw's double root)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.natural_frequency > self.errors,
                            -self.roots.real / self.natural_frequency, 0.0)

    @property
    def period(self):
        """Period 2 pi/|Im sigma| [s] (inf for a real root)."""
        with np.errstate(divide="ignore"):
            return 2 * np.pi / self.frequency

    @property
    def sigma_hat(self):
        """The paper's nondimensional roots sigma t* (None without a time scale)."""
        return None if self.time_scale is None else self.roots * self.time_scale

    @property
    def rigid_body_roots(self):
        """The rigid-body roots [rad/s] (a free system's position: 0), empty otherwise."""
        return self.roots[self._rigid_mask()]

    def _rigid_mask(self):
        if self.rigid_body is None:
            return np.zeros(len(self.roots), bool)
        return np.asarray(self.rigid_body, bool)

    def _motion(self):
        """(roots, errors) of the motions: every root but the rigid-body ones."""
        keep = ~self._rigid_mask()
        return self.roots[keep], self.errors[keep]

    @property
    def dominant(self):
        """The rightmost root of the motions (not the rigid-body roots): of the roots whose
        real parts tie with the largest within their errors (calm air puts every mode on the
        imaginary axis), the slowest, in the upper half-plane."""
        roots, errors = self._motion()
        i = dominant_index(roots, errors)
        return None if i is None else complex(roots[i])

    @property
    def spectral_abscissa(self):
        """max(Re of the motions' roots, asymptote of the cable-mode chain) [1/s]."""
        roots = self._motion()[0]
        top = roots.real.max() if len(roots) else -np.inf
        return float(max(top, self.asymptote))

    def _abscissa_bounds(self):
        """(lowest, highest) spectral abscissa the motions' roots allow, each within its own
        error."""
        roots, errors = self._motion()
        if not len(roots):
            return self.asymptote, self.asymptote
        return (float(max(np.max(roots.real - errors), self.asymptote)),
                float(max(np.max(roots.real + errors), self.asymptote)))

    @property
    def stable(self):
        """True when the system is stable: every root found is left of the imaginary axis by
        more than its own error, the set is certified and the region holds every root that
        could be unstable (:attr:`covers`)."""
        return self.stability == "stable"

    @property
    def stability(self):
        """The verdict the roots support.

        "unstable" when a root is right of the axis by more than its error (that root
        exists, whatever the region). Otherwise, for a certified set in a region that
        :attr:`covers` the unstable roots, "stable" (every root left by more than its own
        error) or "neutral" (a root on the axis within its error: a yaw without stiffness).
        Without that support, the verdict holds for the roots found only: "stable in this
        region" / "neutral in this region" (a region that does not cover), or "stable (not
        certified)" / "neutral (not certified)".
        """
        lowest, highest = self._abscissa_bounds()
        if lowest > 0.0:
            return "unstable"
        verdict = "stable" if highest < 0.0 else "neutral"
        if not self.covers:
            return f"{verdict} in this region"
        if not self.certified:
            return f"{verdict} (not certified)"
        return verdict

    def to_dict(self):
        """JSON-friendly summary (with bodies along the cable, ``moves_most``: per root the
        body with the largest share of the mode's kinetic energy, and that share)."""
        extra = {} if self.mode_bodies is None else dict(
            moves_most=[[name, share] for name, share in self.mode_bodies])
        return dict(
            plane=self.plane,
            roots=[[float(r.real), float(r.imag)] for r in self.roots],
            multiplicity=[int(m) for m in self.multiplicity],
            errors=[float(e) for e in self.errors],
            frequency=[float(v) for v in self.frequency],
            damping_ratio=[float(v) for v in self.damping_ratio],
            region=[float(v) for v in self.region],
            count=int(self.count),
            certified=bool(self.certified),
            notes=list(self.notes),
            dominant=None if self.dominant is None else [self.dominant.real, self.dominant.imag],
            rigid_body=[bool(v) for v in self._rigid_mask()],
            asymptote=self.asymptote,
            spectral_abscissa=self.spectral_abscissa,
            stability=self.stability,
            covers=self.covers,
            time_scale=self.time_scale,
            segments=self.convergence.segments,
            order=self.convergence.order,
            estimated_error=self.convergence.estimated_error,
            units=dict(roots="rad/s", frequency="rad/s", errors="rad/s", region="rad/s",
                       asymptote="1/s", time_scale="s"),
            **extra,
        )

    def _model_label(self):
        """The longitudinal plane's cable model, as the summary names it."""
        if self.plane != "longitudinal":
            return ""
        return f" ({theory_of(self.function).label})"

    def _loop_label(self):
        """The controller and loop signals of a closed loop's roots, else None."""
        return getattr(self.function, "loop_label", None)

    def _subject(self):
        """``longitudinal`` or, for a closed loop's roots, ``longitudinal closed-loop``."""
        return self.plane + (" closed-loop" if self._loop_label() else "")

    def _summary(self):
        dominant = "none" if self.dominant is None else f"{self.dominant:.6g}"
        loop = self._loop_label()
        return (f"{self._subject()}{self._model_label()}{f' ({loop})' if loop else ''}: "
                f"{len(self.roots)} roots, "
                f"{'certified' if self.certified else 'NOT certified'}, dominant {dominant} "
                f"rad/s, {self.stability}")

    def _head(self):
        r = self.region
        loop = self._loop_label()
        return [f"{self._subject()} roots{self._model_label()} in Re [{r[0]:.4g}, "
                f"{r[1]:.4g}], Im [{r[2]:.4g}, {r[3]:.4g}] rad/s"] + (
                [f"closed loop: {loop}"] if loop else []) + [
                f"count by argument principle {self.count}, found {int(self.multiplicity.sum())}"
                f": {'certified' if self.certified else 'NOT certified'}",
                f"{self.convergence}"] + [f"note: {n}" for n in self.notes]

    def _tail(self):
        if self.covers:
            return (f"dominant {self.dominant}, chain asymptote {self.asymptote:.4g} 1/s, "
                    f"spectral abscissa {self.spectral_abscissa:.4g} 1/s ({self.stability})")
        return (f"rightmost root in this region {self.dominant}, chain asymptote "
                f"{self.asymptote:.4g} 1/s ({self.stability}): the region does not hold "
                "every root that could be unstable, so this is no verdict on the system "
                "(search the default region for one)")

    @functools.cached_property
    def mode_bodies(self):
        """Per root, ``(name, share)``: the body with the largest share of its mode's kinetic
        energy (:func:`tethercs.mode_shapes.body_energy_shares`; the top body is ``"top"``),
        or None for a system without bodies along the cable and for a closed loop (whose
        modes the open loop's response does not show)."""
        eq = getattr(getattr(getattr(self.function, "model", None), "cable", None),
                     "equilibrium", None)
        system = getattr(eq, "system", None)
        if (not getattr(getattr(system, "cable", None), "bodies", ()) or not len(self.roots)
                or getattr(self.function, "loop", None) is not None):
            return None
        from .mode_shapes import body_energy_shares

        names, shares = body_energy_shares(system, self.plane, self.roots,
                                           in_plane=theory_of(self.function).name)
        return [(names[k], float(row[k])) for row, k in zip(shares, shares.argmax(axis=1))]

    def _root_rows(self):
        """One row of strings per root, one per conjugate pair (written with ±); a rigid-body
        root is named instead of its error; with bodies along the cable the mode's dominant
        body and its share of the bodies' kinetic energy."""
        sig = self.sigma_hat
        bodies = self.mode_bodies
        rigid = self._rigid_mask()
        rows = []
        for k, root in enumerate(self.roots):
            paired = abs(root.imag) > 1e-12 * max(1.0, abs(root)) and np.any(np.isclose(
                self.roots, root.conjugate(), rtol=1e-9, atol=1e-14))
            if paired and root.imag < 0:
                continue  # one line per conjugate pair, with +-
            im = f"{'±' if paired else ''}{abs(root.imag) if paired else root.imag:.6g}"
            shat = "" if sig is None else f"{sig[k].real:.4g}"
            mult = f" (x{self.multiplicity[k]})" if self.multiplicity[k] > 1 else ""
            error = "position (rigid-body)" if rigid[k] else f"{self.errors[k]:.1e}"
            row = (f"{root.real:.6g}", im, f"{self.damping_ratio[k]:.4g}",
                   f"{self.period[k]:.4g}", shat, f"{error}{mult}")
            if bodies is not None:
                row += (f"{bodies[k][0]} {100.0 * bodies[k][1]:.0f}%",)
            rows.append(row)
        return rows

    _HEADER = ("Re [1/s]", "Im [rad/s]", "zeta", "period [s]", "sigma t*", "error")
    _BODY = "moves most"  # the column with bodies along the cable

    def _header(self):
        return self._HEADER + ((self._BODY,) if self.mode_bodies is not None else ())

    def _table(self):
        head = self._head()
        return Table(head[0], self._header(), self._root_rows(),
                     notes=tuple(head[1:]) + (self._tail(),))

    def __str__(self):
        header = self._header()
        line = "  {:>12} {:>12} {:>10} {:>10} {:>10} {:>9}" + (
            "  {:<}" if len(header) > len(self._HEADER) else "")
        rows = [line.format(*row) for row in [header] + self._root_rows()]
        head = self._head()
        return "\n".join([head[0]] + ["  " + h for h in head[1:]] + rows
                         + ["  " + self._tail()])

    def plot(self, ax=None, grid=200):
        """The roots-locus plot (the paper's Figs 3-4): zero-contours of Re and Im of chi.

        Parameters
        ----------
        ax : matplotlib Axes, optional
        grid : int
            Points along each side of the evaluation grid.

        Returns
        -------
        matplotlib Axes
        """
        from .plot import plot_root_locus

        return plot_root_locus(self, ax=ax, grid=grid)


@rich_display
@dataclass(frozen=True)
class FreeRootSet(RootSet):
    """The roots of one plane of a free system: its rigid-body root (the position, exactly 0)
    named in :attr:`rigid_body`, the verdict on the motions.

    The chain of cable modes approaches the imaginary axis from the left (an axial stream
    does not damp the line's waves; the bodies' drag does, ever less as their inertia grows
    with the frequency): a decay that tends to 0, not a neutral mode, so the asymptote (0)
    does not make the verdict neutral. The spectral abscissa stays 0: no uniform decay rate.
    """

    def _abscissa_bounds(self):
        roots, errors = self._motion()
        if not len(roots):
            return self.asymptote, self.asymptote
        return float(np.max(roots.real - errors)), float(np.max(roots.real + errors))

    @property
    def rigid_body_roots(self):
        """The rigid-body roots [rad/s], each as often as its multiplicity: ``[0]`` on the
        vertical path (the position), ``[0, 0]`` in each plane of a glide path (the double
        root: both translations, or the translation and the heading)."""
        mask = self._rigid_mask()
        return np.repeat(self.roots[mask], self.multiplicity[mask])

    def _tail(self):
        if not self.covers:
            return super()._tail()
        rigid = int(self.multiplicity[self._rigid_mask()].sum())
        which = {0: "roots near 0 are not marked rigid-body (see the notes) and none is",
                 1: "rigid-body position root at 0 (the free system's translation) is"}.get(
            rigid, f"{rigid} rigid-body roots at 0 (the free system's translations, or "
            "translation and heading) are")
        tail = ("0 with their frequency" if self.asymptote == 0
                else "that rate with their frequency")
        return (f"dominant root of the motions {self.dominant} ({self.stability}); the "
                f"{which} left out of the verdict; chain asymptote {self.asymptote:.4g} 1/s: "
                f"the cable modes' decay tends to {tail}")


def dominant_index(roots, errors):
    """Index of the dominant root: the slowest of those tied with the rightmost within their
    errors (upper half-plane); None without roots.

    A root ties when its real part plus its error reaches the largest real part minus that
    root's error: each root's own accuracy decides, not the worst error of the set.
    """
    roots, errors = np.asarray(roots, dtype=complex), np.asarray(errors, dtype=float)
    if not roots.size:
        return None
    i = int(np.argmax(roots.real))
    lead = roots.real + errors >= roots.real[i] - errors[i]
    lead &= roots.imag >= 0
    if not lead.any():
        return i
    candidates = np.flatnonzero(lead)
    return int(candidates[np.argmin(np.abs(roots.imag[candidates]))])


def check_region(region):
    """Validate a region (re_min, re_max, im_min, im_max) in rad/s."""
    try:
        values = tuple(float(v) for v in region)
    except (TypeError, ValueError):
        raise RootFindingError(f"region = {region!r}: four numbers (re_min, re_max, im_min, "
                               "im_max) in rad/s") from None
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise RootFindingError(f"region = {region!r}: four finite numbers (re_min, re_max, "
                               "im_min, im_max) in rad/s")
    if not (values[0] < values[1] and values[2] < values[3]):
        raise RootFindingError(f"region = {region!r}: an empty or inverted rectangle; need "
                               "re_min < re_max and im_min < im_max")
    return values


def default_region(plane_model):
    """The region the physics points to: body modes, the pendulum mode, first cable modes.

    Symmetric about the real axis; it reaches left past the cable-mode chain and right far
    enough to hold any body mode made unstable.
    """
    sc = physical_scales(plane_model)
    top = sc["frequency_top"]
    body = sc["body"][np.isfinite(sc["body"])]
    slow = body[np.abs(body) <= top]
    re_body = slow.real if slow.size else np.zeros(1)
    left = max(2.0 * abs(sc["asymptote"]), 0.5 * sc["pendulum"], 1.3 * abs(min(re_body.min(),
                                                                                  0.0)))
    left = min(left, 2.0 * top)
    right = max(0.25 * sc["pendulum"], 1.3 * max(re_body.max(), 0.0), 0.1 * left)
    # Odd fractions keep the boundary off the symmetric places where roots like to sit.
    return (-left * 1.0137, right * 1.0091, -top * 1.0073, top * 1.0073)


def _covering_region(f):
    """The default region, widened where needed to hold the body modes another theory moves.

    The default region is sized from the body modes of the paper's theory. A model that moves
    roots further (the curvature-coupled one: on a strongly curved cable an unstable pitch mode
    can grow twice as fast) is seeded with the paper's body modes; every seed that converges
    by Newton's method on ``f`` must lie inside, with a margin.
    """
    region = default_region(f.model)
    _check_default_work(f, region)
    return theory_of(f).covering_region(f, region)


def _judged_cover(f, region):
    """Whether a given region holds every possibly unstable root; False (no system verdict)
    where the default region that decides it is too large to search."""
    try:
        return covers_unstable_roots(region, _covering_region(f))
    except RootFindingError:
        return False


def roots(sys, plane=None, region=None, *, tolerance=None, in_plane=None):
    """All characteristic roots of one plane in a region, certified complete.

    Parameters
    ----------
    sys : TetheredSystem, LinearModel, CharacteristicFunction or ClosedLoop
        A closed loop (:func:`tethercs.feedback`) gives its closed-loop roots; a free system
        (``lower_end.kind = "free"``) the roots of its horizontal planes (:func:`free_roots`).
    plane : {"longitudinal", "lateral"}
        Required except for a closed loop (its own plane).
    region : tuple, optional
        (re_min, re_max, im_min, im_max) in rad/s. Default: :func:`default_region`. An edge
        that runs through a root is moved slightly outward (the notes say so); a region
        holding more than about 2000 cable modes is refused (:class:`RootFindingError`).
    tolerance : float, optional
        Relative accuracy of the roots (default ``sys.analysis.tolerance``).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable model (default ``sys.analysis.in_plane``); see
        :func:`tethercs.characteristic`.

    Returns
    -------
    RootSet
        Multiplicities certified by small-disc winding numbers; ``stability`` speaks for the
        system only when the region holds every possibly unstable root (``covers``); an
        uncertified set's notes say why and what would certify it.

    Examples
    --------
    >>> import tethercs as tc
    >>> rs = tc.roots(tc.load_case("delaurier1972"), "longitudinal")
    >>> rs.certified
    True
    """
    if hasattr(sys, "closed_loop_roots"):  # a tethercs.feedback.ClosedLoop
        return sys.closed_loop_roots(plane, region, tolerance=tolerance, in_plane=in_plane)
    if getattr(sys, "is_free", False) or isinstance(sys, FreeCharacteristicFunction):
        return free_roots(sys, plane, region, tolerance=tolerance, in_plane=in_plane)
    return certified_roots(sys, plane, region, tolerance=tolerance, in_plane=in_plane)


def certified_roots(sys, plane, region=None, *, tolerance=None, in_plane=None,
                    judge_cover=True):
    """:func:`roots`; without ``judge_cover`` a given region is not tested for holding every
    possibly unstable root (for a coupled function that test costs a search of the paper's
    theory) and the set gives no system verdict (``covers`` False).

    Sweeps use it for their checks right of a tracked root, which read the roots only.
    """
    check_plane(plane)
    custom = None if region is None else check_region(region)
    f, tol, given = _mapping_function(sys, plane, tolerance, in_plane, custom)
    region = _covering_region(f) if custom is None else custom
    _check_work(f, region)
    scale = f.scales["pendulum"]
    count, region, notes, samples = _counted_region(f, region)
    found, mult, steps, more = _find_in(f, region, scale)
    notes += more
    if not given:
        f, count, found, steps = _polish_and_recount(f, region, (count, samples), found, mult,
                                                     steps, tol, notes)
        if count is not None and int(mult.sum()) != count:
            # the map's coarse sections misplaced roots: map again on the polished function
            found, mult, steps, more = _find_in(f, region, scale)
            notes.append(f"mapped again on {f.segments} sections: the map on fewer sections "
                         "had misplaced roots")
            notes += more
    found, mult, steps, more = _certify_multiplicities(f, found, mult, steps, scale)
    notes += more
    covers = custom is None or (judge_cover and _judged_cover(f, region))
    return _root_set(f, region, count, found, mult, steps, notes, covers)


def covers_unstable_roots(region, default):
    """Whether ``region`` holds every root that can lie right of the imaginary axis.

    The default region does (MODEL.md section 4): no body mode is faster than its height or
    further right than its right edge, and above it the roots follow the chain of cable modes
    toward its asymptote, left of the axis. By conjugate symmetry a region needs the upper
    (or lower) half of that only, from the imaginary axis (inclusive) to the right edge.
    """
    x0, x1, y0, y1 = region
    height = default[3]
    upper = y0 <= 0.0 and y1 >= height
    lower = y1 >= 0.0 and y0 <= -height
    return bool(x0 < 0.0 and x1 >= default[1] and (upper or lower))


def _check_work(f, region):
    """Refuse, before any evaluation, a region holding more cable modes than a search maps.

    The cable's modes are spaced by about pi over its wave travel time along the imaginary
    axis (MODEL.md section 4), so their number follows from the region's height.
    """
    expected = (region[3] - region[2]) * f.model.cable.travel_time / math.pi
    if expected > _MAX_ROOTS:
        raise RootFindingError(
            f"region = {tuple(float(f'{v:.6g}') for v in region)}: it holds about "
            f"{expected:.0f} cable modes, more than the {_MAX_ROOTS} a search maps; make the "
            f"region smaller (an imaginary extent below "
            f"{_MAX_ROOTS * math.pi / f.model.cable.travel_time:.4g} rad/s)")


_MAX_DEFAULT_MODES = 300  # cable modes a default region may hold (minutes of mapping beyond)
_SUGGESTED_MODES = 100  # cable modes of the region the refusal suggests (seconds to a minute)


def _check_default_work(f, region):
    """Refuse, before any evaluation, a default region with more than
    :data:`_MAX_DEFAULT_MODES` cable modes: a body mode so fast that the region reaching it
    would take many minutes to map, naming that mode and what to change."""
    travel = f.model.cable.travel_time
    expected = (region[3] - region[2]) * travel / math.pi
    if expected <= _MAX_DEFAULT_MODES:
        return
    body = physical_scales(f.model)["body"]
    body = body[np.isfinite(body)]
    fastest = f"{float(np.abs(body).max()):.4g} rad/s" if body.size else "unknown"
    height = _SUGGESTED_MODES * math.pi / (2.0 * travel)
    raise RootFindingError(
        f"the default region reaches {region[3]:.4g} rad/s to hold the body's fastest mode "
        f"({fastest} on a massless string) and would hold about {expected:.0f} cable modes, "
        f"more than the {_MAX_DEFAULT_MODES} a default search maps: give a region, e.g. "
        f"region=({region[0]:.4g}, {region[1]:.4g}, {-height:.4g}, {height:.4g}) "
        "(--region on the command line), or make that body mode slower (the body's "
        "derivatives, inertia or attachment)")


_NUDGES = 3  # times an edge with a root on it is moved outward before giving up


def _counted_region(f, region):
    """The boundary count, with the edges that pass through a root moved slightly outward.

    A region whose edge runs along the real axis meets every real root there (a neutral yaw
    at the origin); its edge is moved outward by 0.37 % of the region's size (then 0.74 %,
    ...), which changes which roots are inside only by the root on the edge.

    Returns
    -------
    count : int or None
    region : tuple
        The region counted (moved edges included).
    notes : list of str
    """
    moved = region
    for attempt in range(_NUDGES + 1):
        count, notes, edges, samples = _boundary_count(f, moved)
        if count is not None or attempt == _NUDGES:
            break
        moved = _nudged(moved, edges, 0.0037 * (attempt + 1))
    if moved != region and count is not None:
        notes.append(f"the region's edge ran through a root; region moved to "
                     f"{tuple(float(f'{v:.6g}') for v in moved)} rad/s")
    return count, moved, notes, samples


def _nudged(region, edges, fraction):
    """``region`` with the given edges (0 bottom, 1 right, 2 top, 3 left) moved outward."""
    x0, x1, y0, y1 = region
    dx, dy = fraction * (x1 - x0), fraction * (y1 - y0)
    return (x0 - dx if 3 in edges else x0, x1 + dx if 1 in edges else x1,
            y0 - dy if 0 in edges else y0, y1 + dy if 2 in edges else y1)


def _polish_and_recount(f, region, counted, found, mult, steps, tol, notes):
    """Polish the mapped roots to the tolerance and certify the function that is returned.

    ``counted`` is the mapping function's (count, boundary samples): the recount starts from
    those samples (:func:`_boundary_count`).
    """
    count, samples = counted
    mapped = f
    if len(found):
        found, mult, steps, f = _refine(f, found, mult, steps, tol, f.scales["pendulum"])
    else:
        f = refined_function(f, tol)
    if count is not None:
        recount, more, _, _ = _boundary_count(f, region, samples=samples)
        notes += more
        if recount != count:
            notes.append(f"the count changed from {count} to {recount} when the cable "
                         f"integration was refined from {mapped.segments} to {f.segments} "
                         "sections: a root is close to the boundary")
        count = recount
    return f, count, found, steps


def _root_set(f, region, count, found, mult, steps, notes, covers=True):
    """Errors, ordering and the completeness certificate of the roots found."""
    conv, scale = f.convergence, f.scales["pendulum"]
    errors = np.maximum(steps, conv.estimated_error * np.maximum(np.abs(found), scale))
    found = np.where(np.abs(found.imag) <= errors, found.real + 0j, found)  # real roots
    order = np.lexsort((found.imag, -np.round(found.real, 12)))
    found, mult, errors = found[order], mult[order], errors[order]
    # Completeness: every root of the returned function in the region has been found.
    doubtful = ("boundary", "multiplicity not certified", "mapping stopped")
    certified = (count is not None and int(mult.sum()) == count
                 and not any(n.startswith(doubtful) for n in notes))
    if count is not None and int(mult.sum()) != count:
        notes.append(f"found {int(mult.sum())} roots but the boundary counts {count}")
    if conv.fixed:
        notes.append(f"fixed discretisation ({conv.segments} sections, order {conv.order}): "
                     f"estimated relative error {conv.estimated_error:.1e}")
    elif not conv.met:
        notes.append(f"tolerance {conv.tolerance:.0e} not met: estimated error "
                     f"{conv.estimated_error:.1e}")
    if not certified or not (conv.met or conv.fixed):
        notes.append(_advice(region, count, conv, notes))
    return RootSet(f.plane, found, mult, errors, region, -1 if count is None else count,
                   bool(certified), tuple(notes), float(f.model.cable.asymptote), f.time_scale,
                   conv, f, bool(covers))


def _advice(region, count, conv, notes):
    """What would certify an uncertified result, from what failed."""
    x0, x1, y0, y1 = region
    if any(n.startswith("boundary") for n in notes):
        return ("to certify: move the edge the note names off the root (a root on the edge "
                "cannot be counted)")
    if conv.segments * 2 > _MAX_SEGMENTS and not conv.met:
        return (f"to certify: a smaller region (the cable needs more than {_MAX_SEGMENTS} "
                f"sections up to Im {max(abs(y0), abs(y1)):.4g} rad/s), or a looser "
                "analysis.tolerance")
    middle = y0 + 0.4863 * (y1 - y0)  # off the real axis, where real roots sit
    split = (f"split the region (e.g. Im [{y0:.4g}, {middle:.4g}] and [{middle:.4g}, "
             f"{y1:.4g}] rad/s)")
    if any(n.startswith("mapping stopped") for n in notes):
        return f"to certify: {split}: smaller regions hold fewer roots to map"
    return (f"to certify: {split}, or fix analysis.segments above {conv.segments} to "
            "integrate the cable more finely")


def track_root(sys, plane, root, *, tolerance=None, in_plane=None):
    """Follow one root to a modified system by Newton's method from its old position.

    Parameters
    ----------
    sys : TetheredSystem, LinearModel or CharacteristicFunction
        The modified system (e.g. the next point of a sweep). For a system, the cable is
        integrated to the tolerance at the root's own frequency (few sections for a slow mode).
    plane : {"longitudinal", "lateral"}
    root : complex
        The root of the neighbouring system.
    tolerance : float, optional
        Relative accuracy (default ``sys.analysis.tolerance``).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable model (default ``sys.analysis.in_plane``).

    Returns
    -------
    root : complex
    converged : bool
        False when Newton's method did not converge or moved further than the distance to
        the root's mirror image (a sign of a mode jump); certify with :func:`roots` then.
    """
    root = complex(root)
    if isinstance(sys, CharacteristicFunction):
        f = _function(sys, plane, tolerance)
    else:
        if tolerance is not None:
            check_tolerance(tolerance)
        f = characteristic(sys, plane, tolerance=tolerance, probes=[root], in_plane=in_plane)
    scale = f.scales["pendulum"]
    accuracy = 1e-3 * f.convergence.tolerance if f.convergence else 1e-14
    z, error = _newton_scalar(f, root, scale, accuracy)
    ok = bool(np.isfinite(z) and error <= accuracy * max(abs(z), scale)
              and (abs(root.imag) < 1e-12 or abs(z - root) < abs(root.imag)))
    return z, ok


def _mapping_function(sys, plane, tolerance, in_plane=None, region=None):
    """A cheap function to map the region with, and the tolerance the roots must meet.

    Mapping needs the roots only to a fraction of a cell; the accuracy comes from polishing.
    A region given by the user is probed too: at high frequency the sections chosen for the
    body modes leave the roots too far from their place to be polished (a whole mode spacing).
    """
    if isinstance(sys, CharacteristicFunction):
        if tolerance is not None:
            raise RootFindingError("tolerance: a CharacteristicFunction fixes its own accuracy; "
                                   "give the system instead to choose a tolerance")
        return _function(sys, plane, None), sys.convergence.tolerance, True
    from .linear import LinearModel, linearize

    lin = sys if isinstance(sys, LinearModel) else linearize(sys)
    tol = lin.equilibrium.system.analysis.tolerance if tolerance is None else tolerance
    tol = check_tolerance(tol)
    if lin.equilibrium.system.analysis.segments is not None:
        return characteristic(lin, plane, tolerance=tol, in_plane=in_plane), tol, True
    probes = None if region is None else region_probes(lin.plane(plane), region)
    return characteristic(lin, plane, tolerance=max(tol, _MAP_TOLERANCE), probes=probes,
                          in_plane=in_plane), tol, False


def region_probes(plane_model, region):
    """The default probes and points spanning ``region`` (its corners and centre) [rad/s]."""
    x0, x1, y0, y1 = region
    corners = np.array([x0 + 1j * y0, x1 + 1j * y0, x1 + 1j * y1, x0 + 1j * y1,
                        0.5 * (x0 + x1) + 0.5j * (y0 + y1)])
    return np.concatenate([default_probes(plane_model), corners])


_MAP_TOLERANCE = 1e-5


def _function(sys, plane, tolerance):
    if isinstance(sys, CharacteristicFunction):
        if sys.plane != plane:
            raise RootFindingError(f"plane = {plane!r}: the characteristic function given is "
                                   f"for the {sys.plane} plane")
        return sys
    if tolerance is not None:
        check_tolerance(tolerance)
    return characteristic(sys, plane, tolerance=tolerance)


def winding_number(f, region, pieces=64):
    """Number of roots of f inside the rectangle, by the argument principle on its boundary.

    Returns
    -------
    count : int or None
        None when the boundary could not be resolved (a root on or very near it).
    notes : list of str
    """
    count, notes, _, _ = _boundary_count(f, region, pieces)
    return count, notes


def _boundary_count(f, region, pieces=64, samples=None):
    """:func:`winding_number`, the edges (0 bottom, 1 right, 2 top, 3 left) that could not be
    resolved, and the boundary's resolved samples.

    ``samples`` (the last value of an earlier count on the same region) start the sampling
    where that count ended: a function that differs little (more cable sections) is resolved
    there in one evaluation, and bisected only where it is not.

    Returns
    -------
    count, notes, edges
    samples : (points, sides) or None
        The start points of the resolved pieces in order around the boundary, and the side
        each lies on; None when the count failed.
    """
    if samples is None:
        za, sides = _boundary_points(region, pieces)
    else:
        za, sides = samples
    v, logd, _ = f.evaluate_pairs(za)
    zb, vb, lb = (np.roll(a, -1) for a in (za, v, logd))
    starts = []
    phase, ok = _edge_phases(f, za, zb, v, vb, logd, lb, starts=starts)
    if not ok.all():
        where = 0.5 * (za + zb)[~ok][0]
        return None, [f"boundary: a root lies on or very near the region's edge near "
                      f"{where:.6g} rad/s; move that edge"], set(sides[~ok].tolist()), None
    total = phase.sum() / (2 * np.pi)
    count = int(round(total))
    if abs(total - count) > 1e-6:
        return None, [f"boundary: winding {total:.6f} is not an integer"], {0, 1, 2, 3}, None
    if count > _MAX_ROOTS:
        raise RootFindingError(
            f"region = {tuple(float(f'{v:.6g}') for v in region)}: it holds {count} roots by "
            f"the argument principle, more than the {_MAX_ROOTS} a search maps; make the "
            "region smaller (a lower im_max)")
    return count, [], set(), _ordered_samples(za, zb, sides, starts)


def _boundary_points(region, pieces):
    """``pieces`` points along each side of the rectangle, counterclockwise from its lower
    left corner, and the side of each: a region symmetric about the real axis gets points
    that are exact conjugates of one another (evaluated once each pair)."""
    x0, x1, y0, y1 = region
    x = _grid_line(x0, x1, pieces)
    y = _grid_line(y0, y1, pieces)
    za = np.concatenate([x[:-1] + 1j * y0, x1 + 1j * y[:-1], x[:0:-1] + 1j * y1,
                         x0 + 1j * y[:0:-1]])
    return za, np.repeat(np.arange(4), pieces)


def _grid_line(a, b, n):
    """``n + 1`` equally spaced values from a to b, exactly antisymmetric when ``a = -b``
    (``linspace`` is so only to rounding)."""
    t = np.linspace(a, b, n + 1)
    return 0.5 * (t - t[::-1]) if a == -b else t


def _ordered_samples(za, zb, sides, starts):
    """The start points of the resolved pieces of the edges ``za -> zb`` in order along
    them, with their sides (see :func:`_boundary_count`)."""
    ids = np.concatenate([i for i, _ in starts])
    points = np.concatenate([z for _, z in starts])
    along = np.abs(points - za[ids]) / np.abs(zb - za)[ids]
    order = np.lexsort((along, ids))
    return points[order], sides[ids[order]]


_MAX_MAPS = 20_000  # cells of a region mapped again (a work bound)
_MAX_ROOTS = 2000  # roots one search maps (a work bound: a region of 50 rad/s holds ~170)
_MAX_PIECES = 200_000  # pieces of edge refined at once by bisection (a work bound)
def _phase_steps(v, logd, dz):
    """Phase change along edges and whether each is resolved.

    A step is trusted when it is small, agrees with the trapezoidal integral of chi'/chi along
    it, and is short against the distance to the nearest root as chi'/chi at its ends measures
    it (|dz chi'/chi| < 1). The last test catches a step whose ends sit symmetrically about a
    nearby root, where the phase turns by a whole 2 pi and the first two tests see nothing.
    """
    step = np.angle(v[1] / v[0])
    predicted = (0.5 * (logd[1] + logd[0]) * dz).imag
    reach = np.abs(dz) * np.maximum(np.abs(logd[0]), np.abs(logd[1]))
    ok = ((np.abs(step) < _MAX_STEP) & (np.abs(step - predicted) < _MAX_MISMATCH)
          & (reach < _MAX_REACH))
    return step, ok & np.isfinite(step)


_MAX_STEP = 0.8  # rad of phase per sampling step
_MAX_MISMATCH = 0.15  # rad between the measured and the predicted phase step
_MAX_REACH = 1.0  # step length over the distance to the nearest root, |dz chi'/chi|


def _edge_phases(f, za, zb, va, vb, la, lb, max_rounds=60, starts=None):
    """Total phase change of f along straight edges za -> zb, resolved by bisection.

    All edges are refined together (one evaluation per round for every unresolved piece).
    ``starts``, a list, receives (edge indices, start points) of the resolved pieces.

    Returns
    -------
    phase : float ndarray
        Phase change along each edge [rad].
    ok : bool ndarray
        False where a piece could not be resolved down to a tiny length (a root on the edge).
    """
    n = za.size
    ids = np.arange(n)
    phase, ok = np.zeros(n), np.ones(n, bool)
    tiny = 1e-13 * (np.abs(za).max() + np.abs(zb).max() + 1e-300)
    for _ in range(max_rounds):
        step, good = _phase_steps((va, vb), (la, lb), zb - za)
        np.add.at(phase, ids[good], step[good])
        if starts is not None:
            starts.append((ids[good], za[good]))
        bad = ~good
        stuck = bad & (np.abs(zb - za) < tiny)
        ok[ids[stuck]] = False
        bad &= ~stuck
        if not bad.any():
            break
        za, zb, va, vb, la, lb, ids = (a[bad] for a in (za, zb, va, vb, la, lb, ids))
        if za.size > _MAX_PIECES:  # phase noise everywhere: give up rather than double on
            ok[ids] = False
            break
        zm = 0.5 * (za + zb)  # conjugate pieces have conjugate midpoints
        vm, lm, _ = f.evaluate_pairs(zm)
        za, zb = np.concatenate([za, zm]), np.concatenate([zm, zb])
        va, vb = np.concatenate([va, vm]), np.concatenate([vm, vb])
        la, lb = np.concatenate([la, lm]), np.concatenate([lm, lb])
        ids = np.concatenate([ids, ids])
    else:
        ok[ids] = False
    return phase, ok


def _find_in(f, region, scale):
    """Roots in a region: map on a grid, Newton per cell, recurse into unresolved cells.

    A cell still holding several roots when it is smaller than the cluster size is a multiple
    root (or roots rounding cannot separate): its centre is reported with the multiplicity,
    since Newton's method is erratic there, and certified by :func:`_certify_multiplicities`.
    At most ``_MAX_MAPS`` cells are mapped again (a work bound).
    """
    pending = [(region, 0)]
    found, mult, steps, notes = [], [], [], []
    cluster = _CLUSTER * scale
    maps = 0
    while pending:
        batch, pending = pending, []
        maps += len(batch)
        if maps > _MAX_MAPS:
            notes.append(f"mapping stopped after {_MAX_MAPS} cells: {len(batch)} cells left "
                         "unmapped; make the region smaller")
            break
        seeds, cells = [], []
        for rect, depth in batch:
            for cell, k in _map(f, rect, _GRID if depth == 0 else _SUBGRID, notes):
                centre = 0.5 * (cell[0] + cell[1]) + 0.5j * (cell[2] + cell[3])
                size = max(cell[1] - cell[0], cell[3] - cell[2])
                if k == 1:
                    seeds.append(centre)
                    cells.append((cell, depth))
                elif k > 1 and (size < cluster or depth >= _MAX_DEPTH):
                    found.append(centre)  # certified later (_certify_multiplicities)
                    mult.append(k)
                    steps.append(size)
                elif k > 1:
                    pending.append((cell, depth + 1))
        if not seeds:
            continue
        z, step = _newton(f, np.array(seeds), scale)
        for zi, si, (cell, depth) in zip(z, step, cells):
            if np.isfinite(zi) and _inside(zi, cell, 1e-9 * max(abs(zi), scale)):
                found.append(zi)
                mult.append(1)
                steps.append(si)
            elif depth < _MAX_DEPTH:
                pending.append((cell, depth + 1))
            else:
                notes.append(f"Newton's method did not converge in the cell at {zi:.4g}")
    return (np.array(found, dtype=complex), np.array(mult, dtype=int),
            np.array(steps, dtype=float), notes)


def _map(f, rect, n, notes):
    """Cells of rect holding roots, with a grid whose lines miss every root.

    A root on a grid line leaves an edge unresolved; another cell count moves the lines.
    """
    for tries in range(4):
        cells, clean = _cell_windings(f, rect, n + tries)
        if clean:
            return cells
    notes.append(f"the phase could not be resolved inside {rect}")
    return [c for c in cells if c[1] is not None]


def _cell_windings(f, rect, n):
    """(cell, winding) of the cells of a grid over rect that hold roots, and whether all
    edges were resolved (the winding is None for a cell with an unresolved edge: a root on a
    grid line).

    The columns are counted first, on the vertical grid lines and the grid's bottom and top
    edges; the horizontal lines inside are sampled only across the columns that hold roots
    (a chain of cable modes is one column wide: across an empty column the inner lines would
    cost as much as the rest of the map, more the wider the region).
    """
    x0, x1, y0, y1 = rect
    # Near-square cells; odd counts keep grid lines off the axes of a symmetric region.
    aspect = (y1 - y0) / (x1 - x0)
    nx = int(np.clip(round(n / np.sqrt(aspect)), 2, 8 * n)) | 1
    ny = int(np.clip(round(n * np.sqrt(aspect)), 2, 8 * n)) | 1
    x = np.linspace(x0, x1, nx + 1)
    y = _grid_line(y0, y1, ny)
    z = x[None, :] + 1j * y[:, None]
    grid = f.evaluate_pairs(z)[:2]
    rows, columns = np.arange(ny + 1)[:, None], np.arange(nx)[None, :]
    dv, okv = _grid_phases(f, z, grid, rows[:-1], np.arange(nx + 1)[None, :], vertical=True)
    dh, okh = np.zeros((ny + 1, nx)), np.ones((ny + 1, nx), bool)
    ends = np.array([[0], [ny]])
    dh[ends, columns], okh[ends, columns] = _grid_phases(f, z, grid, ends, columns, False)
    winding = (dh[0] + dv[:, 1:].sum(axis=0) - dh[ny] - dv[:, :-1].sum(axis=0)) / (2 * np.pi)
    busy = ((np.abs(winding - np.rint(winding)) > 1e-6) | (np.rint(winding) != 0)
            | ~(okv[:, 1:].all(axis=0) & okv[:, :-1].all(axis=0) & okh[0] & okh[ny]))
    inner = np.flatnonzero(busy)[None, :]
    if inner.size:  # the inner lines across the columns that hold roots
        dh[rows[1:-1], inner], okh[rows[1:-1], inner] = _grid_phases(f, z, grid, rows[1:-1],
                                                                     inner, False)
    w = (dh[:-1, :] + dv[:, 1:] - dh[1:, :] - dv[:, :-1]) / (2 * np.pi)
    resolved = okh[:-1, :] & okh[1:, :] & okv[:, 1:] & okv[:, :-1]
    k = np.where(busy[None, :], np.rint(w), 0).astype(int)  # an empty column holds none
    out = []
    for i, j in zip(*np.nonzero(~resolved | (k != 0))):
        out.append(((x[j], x[j + 1], y[i], y[i + 1]), int(k[i, j]) if resolved[i, j] else None))
    return out, bool(resolved.all())


def _grid_phases(f, z, grid, rows, columns, vertical):
    """Phase changes along the grid's edges from the nodes ``(rows, columns)`` (broadcast)
    up (``vertical``) or to the right, and whether each was resolved; ``grid`` holds chi and
    chi'/chi at the nodes ``z``."""
    a = tuple(np.broadcast_arrays(rows, columns))
    b = (a[0] + 1, a[1]) if vertical else (a[0], a[1] + 1)
    phase, ok = _edge_phases(f, z[a].ravel(), z[b].ravel(), grid[0][a].ravel(),
                             grid[0][b].ravel(), grid[1][a].ravel(), grid[1][b].ravel())
    return phase.reshape(a[0].shape), ok.reshape(a[0].shape)


_RESOLVED = 8.0  # |chi| above this many times its uncertainty is resolved
_SIDES = 16  # sides of the polygon a small disc's winding number is taken on
_ETA = 4 * np.finfo(float).eps  # relative rounding of the body matrices' entries


def uncertainty(f, s):
    """How much chi(s) is uncertain by rounding: the change under perturbations of the model.

    The body matrices are built from terms much larger than some of their entries (a yaw
    stiffness that vanishes exactly is computed as 1e-12 N m); each entry is perturbed by a
    few units of rounding of its row's and column's scale, and the tension at the top, which
    weighs the cable's term against the body's, by a few units relative. Three fixed
    perturbations bound the change of chi (in the function's own scaling).

    Parameters
    ----------
    f : CharacteristicFunction
    s : complex ndarray

    Returns
    -------
    float ndarray
        An estimate of |delta chi(s)|, scaled as ``f.evaluate(s)[0]``.
    """
    s = np.asarray(s, dtype=complex)
    points, inverse, _ = conjugate_pairs(s)  # |delta chi| is the same at conjugate points
    state = f.chain.top_state(points, False)  # the cable's part, shared by perturbed bodies
    value = _terminated(f, state, points)
    rng = np.random.default_rng(20261216)
    change = np.zeros(points.shape)
    for _ in range(3):
        change = np.maximum(change, np.abs(_terminated(_perturbed(f, rng), state, points)
                                           - value))
    return (change + _ETA * np.abs(value))[inverse].reshape(s.shape)


def _terminated(f, state, s):
    """chi(s), scaled as ``f.evaluate``, from the cable's top state and f's body."""
    return f.from_top_state(state, s)


def _perturbed(f, rng):
    """A shallow copy of ``f`` with its body matrices and top tension perturbed by rounding."""
    g = copy.copy(f)
    for name in ("_M", "_C", "_K"):
        A = np.asarray(getattr(f, name), dtype=float)
        size = np.sqrt(np.outer(np.abs(A).max(axis=1), np.abs(A).max(axis=0)))
        setattr(g, name, A + _ETA * size * rng.choice([-1.0, 1.0], size=A.shape))
    g._T0 = f._T0 * (1.0 + _ETA * rng.choice([-1.0, 1.0]))
    for cached in ("_lists", "_body_lists"):  # plain-list copies of the matrices
        g.__dict__.pop(cached, None)
    return g


def disc_windings(f, centres, radii):
    """Winding numbers of f on small circles (polygons of 16 sides), and whether each holds.

    A circle *holds* when every phase step along it is resolved and |chi| exceeds its
    uncertainty (:func:`uncertainty`) by a factor 8 at every vertex: by Rouché's theorem any
    function within the uncertainty of chi then has the same number of roots inside.

    Returns
    -------
    winding : int ndarray
    holds : bool ndarray
    """
    centres = np.atleast_1d(np.asarray(centres, dtype=complex))
    radii = np.atleast_1d(np.asarray(radii, dtype=float))
    angles = np.exp(2j * np.pi * (np.arange(_SIDES + 1) + 0.37) / _SIDES)
    # below the real axis the mirror image of the polygon above (counterclockwise too), so
    # that conjugate centres share their evaluations
    turns = np.where((centres.imag < 0)[:, None], angles[::-1].conj(), angles)
    pts = centres[:, None] + radii[:, None] * turns
    v, logd, _ = f.evaluate_pairs(pts)
    resolved = np.all(np.abs(v) > _RESOLVED * uncertainty(f, pts), axis=1)
    phase, ok = _edge_phases(f, pts[:, :-1].ravel(), pts[:, 1:].ravel(), v[:, :-1].ravel(),
                             v[:, 1:].ravel(), logd[:, :-1].ravel(), logd[:, 1:].ravel())
    total = phase.reshape(len(centres), _SIDES).sum(axis=1) / (2 * np.pi)
    ok = ok.reshape(len(centres), _SIDES).all(axis=1)
    winding = np.rint(np.nan_to_num(total)).astype(int)
    holds = resolved & ok & (np.abs(total - winding) < 1e-6)
    return winding, holds


def certify_cluster(f, centre, multiplicity, radius, growth=64.0):
    """The smallest disc around ``centre`` whose winding number holds and counts
    ``multiplicity`` roots, from ``radius / 4`` up to ``growth`` times ``radius``.

    Follows a multiple root (a neutral yaw's double root at the origin) from one system to a
    neighbouring one, where Newton's method cannot.

    Returns
    -------
    float or None
        The disc's radius [rad/s] (the error of the multiple root), or None when no disc
        in that range holds with that count.
    """
    radii = 0.25 * radius * 2.0 ** np.arange(int(np.log2(4 * growth)) + 1)
    winding, holds = disc_windings(f, np.full(radii.shape, complex(centre)), radii)
    good = np.flatnonzero(holds & (winding == multiplicity))
    return float(radii[good[0]]) if good.size else None


def _conditioning(f, z):
    """The distance a root moves under the uncertainty of chi: |delta chi| / |chi'| [rad/s]."""
    v, logd, _ = f.evaluate_pairs(z)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = uncertainty(f, z) / np.abs(v * logd)
    return np.where(np.isfinite(e), e, np.inf)


def _clusters(f, found):
    """Groups of found roots that chi cannot tell apart (labels, one per root).

    Two nearest neighbours are one cluster when chi halfway between them is within its
    uncertainty: rounding of the model could merge them. A double root split by rounding
    into two simple roots (a yaw without stiffness: +-1e-6 at the origin) is one cluster;
    two close but distinct roots are not, however close.
    """
    n = len(found)
    labels = np.arange(n)
    if n < 2:
        return labels
    distance = np.abs(found[:, None] - found[None, :])
    np.fill_diagonal(distance, np.inf)
    nearest = np.argmin(distance, axis=1)
    middle = 0.5 * (found + found[nearest])
    value = np.abs(f.evaluate_pairs(middle, derivative=False)[0])
    merged = value <= _RESOLVED * uncertainty(f, middle)
    for i in np.flatnonzero(merged):  # union of the two groups
        a, b = labels[i], labels[nearest[i]]
        labels[labels == max(a, b)] = min(a, b)
    return labels


def _certify_multiplicities(f, found, mult, steps, scale):
    """Multiplicities and errors of the roots, certified by winding numbers on small discs.

    Roots chi cannot tell apart (:func:`_clusters`) are one cluster; every cluster and every
    simple root gets the smallest disc, growing by factors of 2, on which the winding number
    holds against rounding (:func:`disc_windings`). The winding number is the multiplicity
    (a duplicate, two cells whose Newton iterations found the same root, counts once); the
    error of a cluster is its disc's radius, since Newton's method and chi'/chi, inaccurate
    there, cannot place its roots better. A simple root's error includes its conditioning.

    Returns
    -------
    found, mult, errors : ndarrays
    notes : list of str
    """
    notes = []
    if not len(found):
        return found, mult, steps, notes
    labels = _clusters(f, found)
    groups = [np.flatnonzero(labels == g) for g in np.unique(labels)]
    centres = np.array([np.average(found[g], weights=mult[g]) for g in groups])
    spread = np.array([np.abs(found[g] - c).max() for g, c in zip(groups, centres)])
    weight = np.array([int(mult[g].sum()) for g in groups])
    floor = 1e-11 * np.maximum(np.abs(centres), scale)
    newton = np.array([2.0 * steps[g].max() for g in groups])
    # chi'/chi is meaningless at a cluster's centre: only a simple root has a conditioning
    single = weight == 1
    conditioning = np.zeros(len(groups))
    conditioning[single] = _conditioning(f, centres[single])
    radius = np.maximum.reduce([2.0 * spread, 16.0 * conditioning, newton, floor])
    radius = np.where(np.isfinite(radius), radius, floor)
    others = np.abs(centres[:, None] - centres[None, :])
    np.fill_diagonal(others, np.inf)
    cap = 0.45 * others.min(axis=1) if len(centres) > 1 else np.full(1, np.inf)
    cap = np.minimum(cap, 1e-2 * np.maximum(np.abs(centres), scale))
    winding = weight.copy()
    holds = np.zeros(len(groups), bool)
    todo = np.flatnonzero(radius <= cap)
    while todo.size:
        w, h = disc_windings(f, centres[todo], radius[todo])
        winding[todo[h]], holds[todo[h]] = w[h], True
        radius[todo[~h]] *= 2.0
        todo = todo[~h & (radius[todo] <= cap[todo])]
    errors, keep = np.empty(len(groups)), np.ones(len(groups), bool)
    for i, g in enumerate(groups):
        where = f"{centres[i]:.8g} rad/s"
        if not holds[i]:
            winding[i] = weight[i]
            radius[i] = max(spread[i], steps[g].max())
            notes.append(f"multiplicity not certified at {where}: no disc around it resolves "
                         "chi against its rounding")
        elif winding[i] == 0:
            keep[i] = False
            notes.append(f"no root at {where} (a disc of radius {radius[i]:.1e} rad/s holds "
                         "none): dropped")
        elif winding[i] != weight[i]:
            notes.append(f"{weight[i]} roots found within {radius[i]:.1e} rad/s of {where}, "
                         f"where the winding number counts {winding[i]}")
        if winding[i] > 1:
            notes.append(f"a root of multiplicity {winding[i]} at {where} (certified on a "
                         f"disc of radius {radius[i]:.1e} rad/s)")
        errors[i] = radius[i] if winding[i] > 1 or len(g) > 1 else max(
            steps[g[0]], radius[i] / 16.0)
    return centres[keep], winding[keep], errors[keep], notes


def _inside(z, rect, margin):
    return (rect[0] - margin <= z.real <= rect[1] + margin
            and rect[2] - margin <= z.imag <= rect[3] + margin)


def _newton_scalar(f, z, scale, accuracy):
    """:func:`_newton` for one root in plain Python arithmetic (continuation)."""
    previous, error = math.inf, math.inf
    for _ in range(_NEWTON_ITERATIONS):
        logd = f.log_derivative_at(z)
        if not cmath.isfinite(logd) or logd == 0:
            return z, math.inf
        dz = 1.0 / logd
        z -= dz
        step = abs(dz)
        bound = accuracy * max(abs(z), scale)
        quadratic = math.isfinite(previous) and step < 0.1 * previous
        predicted = step * step / previous if quadratic else math.inf
        error = step if step <= bound else min(predicted, step)
        if error <= bound:
            break
        previous = step
    return z, error


def _refine(f, found, mult, steps, tol, scale):
    """Polish on twice the sections until the roots change by less than the tolerance.

    Multiple roots keep the centre of their cluster (Newton's method cannot improve it).
    """
    p = 2 ** f.order - 1  # Richardson: error of the finer ~ change / (2^order - 1)
    probes = f.convergence.probes
    simple = mult == 1
    found, steps = found.copy(), steps.copy()
    while True:
        g = f.resized(2 * f.segments)
        z, s = _newton(g, found[simple], scale)
        change = np.abs(z - found[simple]) / np.maximum(np.abs(z), scale)
        error = float(change.max()) / p if change.size else 0.0
        f = g
        found[simple], steps[simple] = z, s
        if error <= tol or 2 * g.segments > _MAX_SEGMENTS:
            break
    f.convergence = Convergence(f.segments, f.order, tol, error, probes)
    return found, mult, steps, f


def free_roots(sys, plane, region=None, *, tolerance=None, in_plane=None):
    """All roots of one plane of a free system in a region, certified complete.

    The free system's own position is a root at exactly zero, the rigid-body root
    (:attr:`FreeRootSet.rigid_body`), left out of the verdict; on a glide path a double root
    at zero in each plane (both translations in the plane of the path; across it the
    translation and the heading). The default region
    (:func:`tethercs.free_exact.free_region`) holds it inside, with the drag-damped
    translation, the pendulum and body modes and the first cable modes. On the vertical path
    weight, buoyancy and tension are conservative and drag dissipative; only the skin
    friction's turning part (a follower load) can feed a motion, and the region reaches right
    past the bound on that (:attr:`tethercs.free_linear.FreeLine.follower_rate`): the default
    region speaks for the system. On a glide path it reaches past the bodies' modes on a
    massless line as well (lift can feed a motion).

    Parameters
    ----------
    sys : TetheredSystem, FreeLinearModel or FreeCharacteristicFunction
        With ``lower_end.kind = "free"``.
    plane : {"longitudinal", "lateral"}
    region : tuple, optional
        (re_min, re_max, im_min, im_max) in rad/s.
    tolerance : float, optional
    in_plane : {"delaurier"}, optional
        A straight line (the vertical path): the theories agree in its horizontal planes and
        this changes nothing; a glide path takes the paper's theory only
        (:func:`tethercs.free_characteristic`).

    Returns
    -------
    FreeRootSet
    """
    check_plane(plane)
    if isinstance(sys, FreeCharacteristicFunction):
        if tolerance is not None:
            raise RootFindingError("tolerance: a characteristic function fixes its own "
                                   "accuracy; give the system instead to choose a tolerance")
        f = _function(sys, plane, None)
    else:
        f = free_characteristic(sys, plane, tolerance=tolerance and check_tolerance(tolerance),
                                in_plane=in_plane)
    custom = region is not None
    region = check_region(region) if custom else free_region(f)
    _check_work(f, region)
    scale = f.scales["pendulum"]
    count, region, notes, _ = _counted_region(f, region)
    found, mult, steps, more = _find_in_free(f, region, scale)
    found, mult, steps, rigid_notes = _position_root(f, found, mult, steps, region)
    found, mult, steps, last = _certify_multiplicities(f, found, mult, steps, scale)
    rs = _root_set(f, region, count, found, mult, steps, notes + more + rigid_notes + last,
                   not custom or covers_unstable_roots(region, free_region(f)))
    # only the rigid-body roots are exactly 0 with their multiplicity (set so above)
    rigid = (rs.roots == 0) & (rs.multiplicity == getattr(f.model, "rigid_roots", 1))
    fields = {k: getattr(rs, k) for k in rs.__dataclass_fields__}
    fields.update(errors=np.where(rigid, 0.0, rs.errors), rigid_body=rigid)
    return FreeRootSet(**fields)


_RIGID_DISC = 1e-5  # the square counting a glide path's roots at zero, per pendulum rate


def _find_in_free(f, region, scale):
    """:func:`_find_in`; on a glide path the square of half-side ``_RIGID_DISC`` times the
    pendulum rate around 0 is counted on its boundary instead of mapped, the region around
    it mapped in four rectangles. Its roots (the rigid-body double root, and a neutral motion
    beside it, such as a drag-only body's yaw about its attachment) become one root at exactly
    0 of that multiplicity: a zero of multiplicity 3 or more is beyond the map's resolution
    (chi ~ sigma^n sinks below its rounding there) and Newton's method. Without such a count
    (the square's edge unresolved, or fewer roots than the rigid-body ones), the plain map."""
    x0, x1, y0, y1 = region
    r = _RIGID_DISC * scale
    if getattr(f.model, "rigid_roots", 1) < 2 or not (x0 < -r < r < x1 and y0 < -r < r < y1):
        return _find_in(f, region, scale)
    count = _boundary_count(f, (-r, r, -r, r))[0]
    if count is None or count < f.model.rigid_roots:
        return _find_in(f, region, scale)
    pieces = [(x0, x1, r, y1), (x0, x1, y0, -r), (x0, -r, -r, r), (r, x1, -r, r)]
    parts = [_find_in(f, piece, scale) for piece in pieces]
    found, mult, steps = (np.concatenate([p[k] for p in parts] + [extra])
                          for k, extra in ((0, [0j]), (1, [count]), (2, [r])))
    return found, mult.astype(int), steps, [n for p in parts for n in p[3]]


def _position_root(f, found, mult, steps, region):
    """The free system's rigid-body roots set to exactly 0, by construction, not by a
    tolerance, and a note where more roots lie there.

    On the vertical path, at sigma = 0 the cable's state (T, 0) is constant and the top
    body's ``det B(0)`` vanishes (no horizontal stiffness: the translation invariance), so
    chi(0) = 0 exactly and the root there is the rigid-body position; the search's nearest
    root is its approximation. On a glide path (``f.model.rigid_roots`` = 2) chi has a double
    zero at 0 by the theory's symmetries (both translations in the plane of the path; across
    it the translation and the heading, whose drift is its Jordan partner), but its
    discretised chi and chi' vanish there only to rounding (and, across the path, to the
    line's integration error, which splits the double root by as much): so the search counts
    the roots in a small square around 0 on its boundary (:func:`_find_in_free`) and reports
    them as one root at exactly 0. When that count is the double root's, it is the rigid-body
    root; more roots there are a neutral motion besides them (noted; none is marked rigid).
    Outside the region, or if chi(0) or the count fail, nothing is set.
    """
    x0, x1, y0, y1 = region
    if not (found.size and x0 < 0 < x1 and y0 < 0 < y1):
        return found, mult, steps, []
    expected = getattr(f.model, "rigid_roots", 1)
    if expected == 1:
        if f(np.array([0j]))[0] != 0:
            return found, mult, steps, []
        found = found.copy()
        found[np.argmin(np.abs(found))] = 0j
        return found, mult, steps, []
    at_zero = int(mult[found == 0].sum())
    if at_zero in (0, expected):
        return found, mult, steps, []
    return found, mult, steps, [
        f"{at_zero} roots at 0 (within {_RIGID_DISC * f.scales['pendulum']:.1e} rad/s, "
        f"counted on a square's boundary), where the rigid-body roots are {expected}: a "
        "neutral motion besides them (none is marked rigid)"]
