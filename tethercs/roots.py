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
import math
from dataclasses import dataclass, field

import numpy as np

from .display import Table, rich_display
from .errors import RootFindingError
from .exact import (_MAX_SEGMENTS, CharacteristicFunction, Convergence, accurate_function,
                    characteristic, check_plane, check_tolerance, default_probes,
                    physical_scales, refined_function)

__all__ = ["roots", "RootSet", "track_root", "default_region", "winding_number"]

_GRID = 48  # cells along each side of the first map of a region
_SUBGRID = 6  # cells along each side when a cell is mapped again
_MAX_DEPTH = 12
_NEWTON_ITERATIONS = 60
_CLUSTER = 1e-6  # roots closer than this (times the pendulum frequency) are one multiple root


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
        """-Re sigma / |sigma| (1 for a stable real root, negative when unstable)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.natural_frequency > 0,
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
    def dominant(self):
        """The root with the largest real part (the upper one of a conjugate pair)."""
        if not len(self.roots):
            return None
        top = self.roots.real.max()
        near = self.roots[np.isclose(self.roots.real, top, rtol=0, atol=1e-12 * max(
            1.0, abs(top)))]
        return complex(near[np.argmax(near.imag)])

    @property
    def spectral_abscissa(self):
        """max(Re of the roots, asymptote of the cable-mode chain) [1/s]."""
        top = self.roots.real.max() if len(self.roots) else -np.inf
        return float(max(top, self.asymptote))

    @property
    def stable(self):
        """True when the spectral abscissa is negative by more than the roots' error."""
        margin = float(self.errors.max()) if len(self.errors) else 0.0
        return self.spectral_abscissa < -margin

    @property
    def stability(self):
        """"stable", "unstable" or "neutral" (the abscissa is zero within the roots' error)."""
        margin = float(self.errors.max()) if len(self.errors) else 0.0
        if self.spectral_abscissa < -margin:
            return "stable"
        return "unstable" if self.spectral_abscissa > margin else "neutral"

    def to_dict(self):
        """JSON-friendly summary."""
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
            asymptote=self.asymptote,
            spectral_abscissa=self.spectral_abscissa,
            time_scale=self.time_scale,
            segments=self.convergence.segments,
            order=self.convergence.order,
            estimated_error=self.convergence.estimated_error,
            units=dict(roots="rad/s", frequency="rad/s", errors="rad/s", region="rad/s",
                       asymptote="1/s", time_scale="s"),
        )

    def _model_label(self):
        """The longitudinal plane's cable model, as the summary names it."""
        if self.plane != "longitudinal":
            return ""
        return (" (DeLaurier's cable theory)" if type(self.function) is CharacteristicFunction
                else " (curvature-coupled cable)")

    def _summary(self):
        dominant = "none" if self.dominant is None else f"{self.dominant:.6g}"
        return (f"{self.plane}{self._model_label()}: {len(self.roots)} roots, "
                f"{'certified' if self.certified else 'NOT certified'}, dominant {dominant} "
                f"rad/s, {self.stability}")

    def _head(self):
        r = self.region
        return [f"{self.plane} roots{self._model_label()} in Re [{r[0]:.4g}, {r[1]:.4g}], "
                f"Im [{r[2]:.4g}, {r[3]:.4g}] rad/s",
                f"count by argument principle {self.count}, found {int(self.multiplicity.sum())}"
                f": {'certified' if self.certified else 'NOT certified'}",
                f"{self.convergence}"] + [f"note: {n}" for n in self.notes]

    def _tail(self):
        return (f"dominant {self.dominant}, chain asymptote {self.asymptote:.4g} 1/s, "
                f"spectral abscissa {self.spectral_abscissa:.4g} 1/s ({self.stability})")

    def _root_rows(self):
        """One row of strings per root, one per conjugate pair (written with ±)."""
        sig = self.sigma_hat
        rows = []
        for k, root in enumerate(self.roots):
            paired = abs(root.imag) > 1e-12 * max(1.0, abs(root)) and np.any(np.isclose(
                self.roots, root.conjugate(), rtol=1e-9, atol=1e-14))
            if paired and root.imag < 0:
                continue  # one line per conjugate pair, with +-
            im = f"{'±' if paired else ''}{abs(root.imag) if paired else root.imag:.6g}"
            shat = "" if sig is None else f"{sig[k].real:.4g}"
            mult = f" (x{self.multiplicity[k]})" if self.multiplicity[k] > 1 else ""
            rows.append((f"{root.real:.6g}", im, f"{self.damping_ratio[k]:.4g}",
                         f"{self.period[k]:.4g}", shat, f"{self.errors[k]:.1e}{mult}"))
        return rows

    _HEADER = ("Re [1/s]", "Im [rad/s]", "zeta", "period [s]", "sigma t*", "error")

    def _table(self):
        head = self._head()
        return Table(head[0], self._HEADER, self._root_rows(),
                     notes=tuple(head[1:]) + (self._tail(),))

    def __str__(self):
        rows = ["  {:>12} {:>12} {:>10} {:>10} {:>10} {:>9}".format(*row)
                for row in [self._HEADER] + self._root_rows()]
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
    """The default region, widened where needed to hold the roots the paper's theory seeds.

    The default region is sized from the body modes of the paper's theory. A model that moves
    roots further (the curvature-coupled one: on a strongly curved cable an unstable pitch mode
    can grow twice as fast) is seeded with the paper's certified roots; every seed that
    converges by Newton's method on ``f`` must lie inside, with a margin.
    """
    region = default_region(f.model)
    if type(f) is CharacteristicFunction:
        return region
    paper = accurate_function(f.model, 1e-6, 4, default_probes(f.model), f.time_scale)
    seeds = roots(paper, f.plane, region).roots
    seeds = seeds[seeds.imag >= 0]
    if not seeds.size:
        return region
    scale = f.scales["pendulum"]
    z, steps = _newton(f, seeds, scale)
    inside = np.isfinite(z) & (steps <= 1e-8 * np.maximum(np.abs(z), scale))
    z = z[inside]
    if not z.size:
        return region
    return widened_region(region, z)


def widened_region(region, points):
    """``region`` widened to hold ``points`` with a margin of about 30 % (the factors are
    irregular so that a widened edge does not fall on a root by construction)."""
    points = np.asarray(points, dtype=complex)
    re_min, re_max, im_min, im_max = region
    right = max(re_max, 1.3091 * float(points.real.max()))
    left = min(re_min, 1.3137 * float(points.real.min()))
    top = max(im_max, 1.3073 * float(np.abs(points.imag).max()))
    return (left, right, -top, top)


def roots(sys, plane, region=None, *, tolerance=None, in_plane=None):
    """All characteristic roots of one plane in a region, certified complete.

    Parameters
    ----------
    sys : TetheredSystem, LinearModel or CharacteristicFunction
    plane : {"longitudinal", "lateral"}
    region : tuple, optional
        (re_min, re_max, im_min, im_max) in rad/s. Default: :func:`default_region`.
    tolerance : float, optional
        Relative accuracy of the roots (default ``sys.analysis.tolerance``).
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable model (default ``sys.analysis.in_plane``); see
        :func:`tethercs.characteristic`.

    Returns
    -------
    RootSet

    Examples
    --------
    >>> import tethercs as tc
    >>> rs = tc.roots(tc.load_case("delaurier1972"), "longitudinal")
    >>> rs.certified
    True
    """
    check_plane(plane)
    f, tol, given = _mapping_function(sys, plane, tolerance, in_plane)
    if region is None:
        region = _covering_region(f)
    else:
        region = check_region(region)
    scale = f.scales["pendulum"]
    count, notes = winding_number(f, region)
    found, mult, steps, more = _find_in(f, region, scale)
    notes += more
    if not given:
        f, count, found, steps = _polish_and_recount(f, region, count, found, mult, steps, tol,
                                                     notes)
    found, mult, steps, more = _merge_clusters(found, mult, steps, scale)
    notes += more
    return _root_set(f, region, count, found, mult, steps, notes)


def _polish_and_recount(f, region, count, found, mult, steps, tol, notes):
    """Polish the mapped roots to the tolerance and certify the function that is returned."""
    mapped = f
    if len(found):
        found, mult, steps, f = _refine(f, found, mult, steps, tol, f.scales["pendulum"])
    else:
        f = refined_function(f, tol)
    if count is not None:
        recount, more = winding_number(f, region)
        notes += more
        if recount != count:
            notes.append(f"the count changed from {count} to {recount} when the cable "
                         f"integration was refined from {mapped.segments} to {f.segments} "
                         "sections: a root is close to the boundary")
        count = recount
    return f, count, found, steps


def _root_set(f, region, count, found, mult, steps, notes):
    """Errors, ordering and the completeness certificate of the roots found."""
    conv, scale = f.convergence, f.scales["pendulum"]
    errors = np.maximum(steps, conv.estimated_error * np.maximum(np.abs(found), scale))
    # A root of multiplicity k is determined only to about eps^(1/k) of the scale.
    errors = np.maximum(errors, np.where(mult > 1, 2.2e-16 ** (1.0 / mult) * scale, 0.0))
    found = np.where(np.abs(found.imag) <= errors, found.real + 0j, found)  # real roots
    order = np.lexsort((found.imag, -np.round(found.real, 12)))
    found, mult, errors = found[order], mult[order], errors[order]
    # Completeness: every root of the returned function in the region has been found.
    certified = (count is not None and int(mult.sum()) == count
                 and not any(n.startswith("boundary") for n in notes))
    if count is not None and int(mult.sum()) != count:
        notes.append(f"found {int(mult.sum())} roots but the boundary counts {count}")
    if conv.fixed:
        notes.append(f"fixed discretisation ({conv.segments} sections, order {conv.order}): "
                     f"estimated relative error {conv.estimated_error:.1e}")
    elif not conv.met:
        notes.append(f"tolerance {conv.tolerance:.0e} not met: estimated error "
                     f"{conv.estimated_error:.1e}")
    return RootSet(f.plane, found, mult, errors, region, -1 if count is None else count,
                   bool(certified), tuple(notes), float(f.model.cable.asymptote), f.time_scale,
                   conv, f)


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


def _mapping_function(sys, plane, tolerance, in_plane=None):
    """A cheap function to map the region with, and the tolerance the roots must meet.

    Mapping needs the roots only to a fraction of a cell; the accuracy comes from polishing.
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
    return characteristic(lin, plane, tolerance=max(tol, _MAP_TOLERANCE),
                          in_plane=in_plane), tol, False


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
    x0, x1, y0, y1 = region
    corners = np.array([x0 + 1j * y0, x1 + 1j * y0, x1 + 1j * y1, x0 + 1j * y1])
    za, zb = corners, np.roll(corners, -1)
    t = np.linspace(0.0, 1.0, pieces + 1)
    pts = za[:, None] + t[None, :] * (zb - za)[:, None]
    v, logd, _ = f.evaluate(pts)
    phase, ok = _edge_phases(f, pts[:, :-1].ravel(), pts[:, 1:].ravel(), v[:, :-1].ravel(),
                             v[:, 1:].ravel(), logd[:, :-1].ravel(), logd[:, 1:].ravel())
    if not ok.all():
        where = 0.5 * (pts[:, :-1].ravel() + pts[:, 1:].ravel())[~ok][0]
        return None, [f"boundary: a root lies on or very near the region's edge near "
                      f"{where:.6g} rad/s; move the region"]
    total = phase.sum() / (2 * np.pi)
    count = int(round(total))
    if abs(total - count) > 1e-6:
        return None, [f"boundary: winding {total:.6f} is not an integer"]
    return count, []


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


def _edge_phases(f, za, zb, va, vb, la, lb, max_rounds=60):
    """Total phase change of f along straight edges za -> zb, resolved by bisection.

    All edges are refined together (one evaluation per round for every unresolved piece).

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
        bad = ~good
        stuck = bad & (np.abs(zb - za) < tiny)
        ok[ids[stuck]] = False
        bad &= ~stuck
        if not bad.any():
            break
        za, zb, va, vb, la, lb, ids = (a[bad] for a in (za, zb, va, vb, la, lb, ids))
        zm = 0.5 * (za + zb)
        vm, lm, _ = f.evaluate(zm)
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
    since Newton's method is erratic there.
    """
    pending = [(region, 0)]
    found, mult, steps, notes = [], [], [], []
    cluster = _CLUSTER * scale
    while pending:
        batch, pending = pending, []
        seeds, cells = [], []
        for rect, depth in batch:
            for cell, k in _map(f, rect, _GRID if depth == 0 else _SUBGRID, notes):
                centre = 0.5 * (cell[0] + cell[1]) + 0.5j * (cell[2] + cell[3])
                size = max(cell[1] - cell[0], cell[3] - cell[2])
                if k == 1:
                    seeds.append(centre)
                    cells.append((cell, depth))
                elif k > 1 and (size < cluster or depth >= _MAX_DEPTH):
                    found.append(centre)
                    mult.append(k)
                    steps.append(size)
                    notes.append(f"a root of multiplicity {k} at {centre:.8g} (or roots closer "
                                 f"than {size:.1e} rad/s)")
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
    """
    x0, x1, y0, y1 = rect
    # Near-square cells; odd counts keep grid lines off the axes of a symmetric region.
    aspect = (y1 - y0) / (x1 - x0)
    nx = int(np.clip(round(n / np.sqrt(aspect)), 2, 8 * n)) | 1
    ny = int(np.clip(round(n * np.sqrt(aspect)), 2, 8 * n)) | 1
    x = np.linspace(x0, x1, nx + 1)
    y = np.linspace(y0, y1, ny + 1)
    z = x[None, :] + 1j * y[:, None]
    v, logd, _ = f.evaluate(z)
    h = [a[:, :-1].ravel() for a in (z, v, logd)] + [a[:, 1:].ravel() for a in (z, v, logd)]
    u = [a[:-1, :].ravel() for a in (z, v, logd)] + [a[1:, :].ravel() for a in (z, v, logd)]
    dh, okh = _edge_phases(f, h[0], h[3], h[1], h[4], h[2], h[5])
    dv, okv = _edge_phases(f, u[0], u[3], u[1], u[4], u[2], u[5])
    dh, okh = dh.reshape(ny + 1, nx), okh.reshape(ny + 1, nx)
    dv, okv = dv.reshape(ny, nx + 1), okv.reshape(ny, nx + 1)
    w = (dh[:-1, :] + dv[:, 1:] - dh[1:, :] - dv[:, :-1]) / (2 * np.pi)
    resolved = okh[:-1, :] & okh[1:, :] & okv[:, 1:] & okv[:, :-1]
    k = np.rint(w).astype(int)
    out = []
    for i, j in zip(*np.nonzero(~resolved | (k != 0))):
        out.append(((x[j], x[j + 1], y[i], y[i + 1]), int(k[i, j]) if resolved[i, j] else None))
    return out, bool(resolved.all())


def _merge_clusters(found, mult, steps, scale):
    """Roots closer than rounding can separate are one multiple root.

    A double root of chi appears numerically as two simple roots about sqrt(eps) apart.
    """
    cluster = _CLUSTER * scale
    order = np.argsort(found.real)
    found, mult, steps = found[order], mult[order], steps[order]
    keep = np.ones(len(found), bool)
    notes = []
    for i in range(len(found)):
        if not keep[i]:
            continue
        near = keep & (np.abs(found - found[i]) < cluster)
        near[i] = False
        if near.any():
            group = np.flatnonzero(near)
            weights = np.concatenate([[mult[i]], mult[group]])
            found[i] = np.average(np.concatenate([[found[i]], found[group]]), weights=weights)
            mult[i] = weights.sum()
            steps[i] = max(steps[i], *steps[group], np.abs(found[group] - found[i]).max())
            keep[group] = False
            notes.append(f"a root of multiplicity {mult[i]} at {found[i]:.8g} (roots closer "
                         f"than {cluster:.1e} rad/s are merged)")
    return found[keep], mult[keep], steps[keep], notes


def _inside(z, rect, margin):
    return (rect[0] - margin <= z.real <= rect[1] + margin
            and rect[2] - margin <= z.imag <= rect[3] + margin)


def _newton(f, z, scale, multiplicity=None, accuracy=1e-14):
    """Vectorised Newton iteration (times the multiplicity for multiple roots).

    Stops where the last step is below ``accuracy`` (relative to max(|z|, scale)), or where the
    iteration is visibly quadratic and the error it predicts after the last step,
    step^2/previous step, is below that: this saves the final evaluation.

    Returns
    -------
    z : complex ndarray
    error : float ndarray
        The last step, or the predicted error when the iteration stopped on it.
    """
    z = z.astype(complex).copy()
    mult = np.ones(z.shape) if multiplicity is None else multiplicity.astype(float)
    error = np.full(z.shape, np.inf)
    previous = np.full(z.shape, np.inf)
    active = np.ones(z.shape, bool)
    for _ in range(_NEWTON_ITERATIONS):
        if not active.any():
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            dz = mult[active] / f.evaluate(z[active])[1]
        dz = np.where(np.isfinite(dz), dz, 0.0)
        z[active] -= dz
        step = np.abs(dz)
        with np.errstate(divide="ignore", invalid="ignore"):
            before = previous[active]
            predicted = np.where(np.isfinite(before) & (step < 0.1 * before),
                                 step**2 / before, np.inf)
        bound = accuracy * np.maximum(np.abs(z[active]), scale)
        done = (step <= bound) | (predicted <= bound)
        error[active] = np.where(step <= bound, step, np.minimum(predicted, step))
        previous[active] = step
        active[active] = ~done
    return z, error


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
