"""Parameter sweeps and stability maps (the paper's Figs 8-11 for any case).

A sweep solves a tethered system on a grid of parameter values: at every point it re-solves the
static equilibrium, linearises it and finds the dominant (rightmost) characteristic root of each
plane. The result is a :class:`SweepResult`: labelled arrays over the grid that plot as frequency
maps and stability maps and save to ``.npz`` without pickle.

Continuation and certification
------------------------------
The grid is cut into *lines* along its first parameter (for a stability map: along the wind
speed, one line per cable length). Along a line the dominant root of each plane is followed by
Newton's method from its neighbour's position (linearly extrapolated from the two previous
points), which costs a few evaluations of the exact characteristic function instead of a search
of the whole region. A certified search (:func:`tethercs.roots`) is made

* at the first point of every line, and after a point without a result;
* every ``certify_every`` points along a line (the *cadence*; default a quarter of the line,
  from 4 to 25 points, since a mode that continuation does not follow can overtake the
  tracked one between checks): a certified search
  of the part of the region to the right of the tracked root confirms that it is still the
  rightmost root (or hands over to the root that overtook it);
* wherever continuation is in doubt: Newton's method did not converge, the root moved by more
  than half its modulus, or by more than 3/4 of the distance to its mirror image (a sign of a
  collision on the real axis or a jump to another mode).

The number of cable sections of a line is the one the last certified search needed to meet the
tolerance; tracked points use it.

In-plane cable model
--------------------
The longitudinal plane uses the case's ``analysis.in_plane`` (or the ``in_plane=`` keyword):
the paper's first-order theory, or the curvature-coupled model (:mod:`tethercs.coupled`), for
the certified searches and the Newton steps alike. The lateral plane has no curvature coupling
and always uses the paper's theory, which is exact there. The result records the model
(``options["in_plane"]``, saved with it).

Scaling out
-----------
Lines are grouped into chunks; a chunk is one task, so any :class:`concurrent.futures.Executor`
(or a ``dask.distributed.Client``) runs the sweep. Within a chunk the lines are advanced in
lockstep, so each Newton step evaluates the characteristic functions of all its lines in one
vectorised call (with the coupled model, one call per candidate: see :class:`_CoupledStack`).
The chunking depends on the grid only, never on the executor, and no point's Newton steps
depend on the other points in its chunk: the same sweep gives the same numbers serially,
through processes or on a cluster. (The equilibria of a chunk are solved as one batch, whose
rounding, about 1e-15 relative, does depend on the chunk's points.)
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .display import Table, rich_display
from .errors import CaseError, TethercsError
from .exact import check_in_plane, check_planes
from .theories import PAPER, theory_for
from .theories.coupled import CoupledBatch
from .theories.paper import PaperBatch
from .validation import field_path
from .model import PLANES, TetheredSystem

__all__ = ["sweep", "stability_map", "SweepResult", "PlaneMap", "load_sweep"]

CERTIFY_EVERY = 25  # longest default cadence of certified searches along a line
_TARGET_CHUNKS = 6  # a grid is cut into about this many chunks (tasks)
_JUMP = 0.5  # relative move of a tracked root beyond which continuation is in doubt
_MIRROR = 0.75  # fraction of the distance to the mirror image beyond which it is in doubt
_NEWTON_ITERATIONS = 40
_NEWTON_STEP = 1e-7  # relative Newton step at which a root is converged
_STATUSES = ("ok", "uncertified", "failed")
_EQUILIBRIUM_FIELDS = (
    ("tension_top", "N", "cable tension at the body"),
    ("tension_anchor", "N", "cable tension at the anchor"),
    ("angle_top", "rad", "cable elevation at the body"),
    ("angle_anchor", "rad", "cable elevation at the anchor"),
    ("height", "m", "height of the attachment above the anchor"),
    ("offset", "m", "downwind offset of the attachment"),
    ("trim_pitch", "rad", "trim pitch (nose up +)"),
    ("altitude", "m", "altitude of the attachment"),
    ("mass", "kg", "body mass (a gas body's with its ballonet air)"),
    ("ballonet_fill", "", "ballonet volume / hull volume (NaN without body.gas)"),
    ("pressure_ceiling", "m", "pressure ceiling (NaN without body.gas)"),
)
_PLANE_FIELDS = ("root", "asymptote", "error", "segments", "certified", "method", "status",
                 "reason")
_FORMAT = "tethercs-sweep-2"  # 2: text options (the in-plane model)
_FORMATS = ("tethercs-sweep-1", _FORMAT)  # readable; version 1 maps are all the paper's theory
_PAPER = "delaurier"


# ---------------------------------------------------------------------------------------------
# Public entry points
# ---------------------------------------------------------------------------------------------

def stability_map(sys, wind_speed=None, cable_length=None, planes=PLANES, executor=None,
                  progress=True, **options):
    """The dominant root of each plane over a grid of wind speeds and cable lengths.

    The paper's Figs 8-11: frequency and stability of the dominant mode against the wind speed,
    one line per cable length. See :func:`sweep` for the method and the options.

    Parameters
    ----------
    sys : TetheredSystem
        The case; its other fields stay as they are.
    wind_speed, cable_length : array_like of float or str, optional
        Values in SI (m/s, m) or strings with units (``"20 ft/s"``, ``"4000 ft"``); the case's
        own value when omitted.
    planes : sequence of {"longitudinal", "lateral"}
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the chunks of the grid; serial in this process when None.
    progress : bool
        Show a progress bar (tqdm).
    **options
        ``certify_every``, ``tolerance``, ``chunk_lines``, ``in_plane``: see :func:`sweep`.

    Returns
    -------
    SweepResult
        Dimensions ``("environment.wind_speed", "cable.length")``.

    Examples
    --------
    >>> import tethercs as tc
    >>> m = tc.stability_map(tc.load_case("delaurier1972"), wind_speed=["10 ft/s", "20 ft/s"],
    ...                      cable_length=["4000 ft"], progress=False)
    >>> m.shape
    (2, 1)
    """
    parameters = {
        "environment.wind_speed": (sys.environment.wind_speed if wind_speed is None
                                   else wind_speed),
        "cable.length": sys.cable.length if cable_length is None else cable_length,
    }
    return sweep(sys, parameters, planes=planes, executor=executor, progress=progress,
                 **options)


def sweep(sys, parameters, *, planes=PLANES, executor=None, progress=True,
          certify_every=None, tolerance=None, chunk_lines=None, in_plane=None):
    """Solve a system over a grid of parameter values: equilibrium and dominant roots.

    Parameters
    ----------
    sys : TetheredSystem
        The base case.
    parameters : dict
        Dotted field path -> values, e.g. ``{"environment.wind_speed": [5, 10, 15],
        "cable.length": ["2000 ft", "4000 ft"]}``; values in SI or strings with units. The grid
        is their outer product, in this order; lines of continuation run along the first.
    planes : sequence of {"longitudinal", "lateral"}
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the chunks; serial in this process when None.
    progress : bool
        Show a progress bar (tqdm) over the points.
    certify_every : int, optional
        Cadence of the certified searches along a line (see the module notes); 1 certifies
        every point. Default: a quarter of the points of a line, from 4 to 25.
    tolerance : float, optional
        Relative accuracy of the roots (default: the case's ``analysis.tolerance``).
    chunk_lines : int, optional
        Lines per chunk (task); by default the grid is cut into about six chunks.
    in_plane : {"delaurier", "coupled"}, optional
        In-plane cable model of the longitudinal plane (default: the case's
        ``analysis.in_plane``): the paper's first-order theory or the curvature-coupled model.
        The lateral plane always uses the paper's theory (exact there).

    Returns
    -------
    SweepResult
        ``options["in_plane"]`` (and :attr:`SweepResult.in_plane`) names the in-plane model.

    Raises
    ------
    CaseError
        For an unknown field, a non-numeric field, a value out of its range, or an unknown
        in-plane model.
    """
    if not isinstance(sys, TetheredSystem):
        raise TypeError(f"sweep() needs a TetheredSystem, not {type(sys).__name__}")
    planes = check_planes(planes)
    if certify_every is not None:
        certify_every = _check_count("certify_every", certify_every)
    tolerance = _check_tolerance(sys, tolerance)
    base = _with_in_plane(_fresh(sys), in_plane)
    paths, units, coords = _grid_coordinates(base, parameters)
    if certify_every is None:
        certify_every = default_cadence(len(coords[0]))
    shape = tuple(len(c) for c in coords)
    lines = _lines(shape)
    per_chunk = _chunk_size(len(lines), chunk_lines)
    tasks = [_ChunkTask(base, paths, coords, lines[i:i + per_chunk], planes, certify_every,
                        tolerance) for i in range(0, len(lines), per_chunk)]
    data, seconds = _empty_data(shape, planes), {}
    for task, result in _execute(tasks, executor, progress, int(np.prod(shape))):
        _store(data, task.lines, result, seconds)
    return SweepResult(name=sys.name, parameters=paths, units=units, coords=coords,
                       planes=planes, data=data, display_units=sys.display_units,
                       options=dict(certify_every=certify_every, tolerance=tolerance,
                                    chunk_lines=per_chunk, in_plane=base.analysis.in_plane),
                       seconds=seconds)


def load_sweep(path):
    """Read a sweep saved by :meth:`SweepResult.save` (``.npz``, or ``.nc`` with xarray).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    SweepResult
    """
    return SweepResult.load(path)


# ---------------------------------------------------------------------------------------------
# Input checking and the grid
# ---------------------------------------------------------------------------------------------

def default_cadence(points):
    """Certified checks every quarter of a line of ``points`` points (4 to 25 points apart)."""
    return int(min(CERTIFY_EVERY, max(4, points // 4)))


def _check_count(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise CaseError(name, value, "a positive integer")
    return int(value)


def _check_tolerance(sys, tolerance):
    from .exact import check_tolerance

    return check_tolerance(sys.analysis.tolerance if tolerance is None else tolerance)


def _fresh(sys):
    """A copy of the system without cached results (cheap to send to other processes)."""
    return dataclasses.replace(sys)


def _with_in_plane(sys, in_plane):
    """The system with the in-plane model asked for (its own when None): every point's
    system inherits it, so the certified searches and the Newton steps use the same model."""
    if in_plane is None or in_plane == sys.analysis.in_plane:
        return sys
    return sys.replace("analysis.in_plane", check_in_plane(in_plane))


def _field_meta(sys, path):
    """Field metadata at a dotted path, or a CaseError naming the path."""
    steps = field_path(sys, path)
    names = path.split(".")
    if len(steps) < len(names):
        raise CaseError(path, None, f"a field of the case: no field {names[len(steps)]!r}")
    _, field_, obj = steps[-1]
    meta = field_.metadata
    if meta.get("kind") not in ("quantity", "integer"):
        raise CaseError(path, obj, "a numeric field (a quantity or an integer) to sweep")
    return meta


def _grid_coordinates(sys, parameters):
    """(paths, SI units, coordinate arrays) of the grid, each value checked by the model."""
    from .units import parse_quantity

    if not isinstance(parameters, dict) or not parameters:
        raise CaseError("parameters", parameters, "a dict of field path -> values")
    paths, units, coords = [], [], []
    for path, values in parameters.items():
        meta = _field_meta(sys, path)
        unit = meta.get("unit", "")
        values = [values] if isinstance(values, (str, int, float, np.number)) else list(
            np.ravel(np.asarray(values, dtype=object)))
        if not values:
            raise CaseError(path, values, "at least one value")
        si = [int(v) if meta["kind"] == "integer" else parse_quantity(v, unit, path)
              for v in values]
        for v in si:  # the model validates each value (range, type)
            sys.replace(path, v)
        paths.append(path)
        units.append(unit)
        coords.append(np.asarray(si, dtype=float))
    if len(set(paths)) != len(paths):
        raise CaseError("parameters", paths, "each field once")
    return tuple(paths), tuple(units), tuple(coords)


def _lines(shape):
    """Index tuples of the lines of the grid: all indices of the axes after the first."""
    return list(np.ndindex(*shape[1:])) if len(shape) > 1 else [()]


def _chunk_size(n_lines, chunk_lines):
    if chunk_lines is None:
        return max(1, math.ceil(n_lines / _TARGET_CHUNKS))
    return _check_count("chunk_lines", chunk_lines)


# ---------------------------------------------------------------------------------------------
# Running chunks
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _ChunkTask:
    """One task: a few lines of the grid, advanced together."""

    system: TetheredSystem
    paths: tuple
    coords: tuple
    lines: list
    planes: tuple
    certify_every: int
    tolerance: float

    def __len__(self):
        return len(self.lines) * len(self.coords[0])


def _execute(tasks, executor, progress, total):
    """Yield (task, result) pairs, serially or through the executor, with a progress bar."""
    from tqdm.auto import tqdm

    # the bar stays when done: the count and the time it took remain visible
    bar = tqdm(total=total, disable=not progress, desc="sweep", unit="pt", leave=True)
    try:
        if executor is None:
            for task in tasks:
                yield task, run_chunk(task)
                bar.update(len(task))
            return
        executor = _as_executor(executor)
        futures = {executor.submit(run_chunk, task): task for task in tasks}
        for future in concurrent.futures.as_completed(futures):
            yield futures[future], future.result()
            bar.update(len(futures[future]))
    finally:
        bar.close()


def _as_executor(executor):
    """A concurrent.futures executor: a dask Client gives its own."""
    if isinstance(executor, concurrent.futures.Executor):
        return executor
    if hasattr(executor, "get_executor") and hasattr(executor, "submit"):
        return executor.get_executor()
    raise TypeError(f"executor = {executor!r}: a concurrent.futures.Executor or a "
                    "dask.distributed.Client")


def run_chunk(task):
    """Solve the points of one chunk (the unit of work sent to an executor).

    Parameters
    ----------
    task : _ChunkTask

    Returns
    -------
    dict
        Arrays of shape (lines, points per line) for each data variable.
    """
    return _Chunk(task).run()


def _empty_data(shape, planes):
    data = {"status": np.full(shape, "failed", dtype="<U11"),
            "reason": np.full(shape, "not computed", dtype=object)}
    for name, _, _ in _EQUILIBRIUM_FIELDS:
        data[name] = np.full(shape, np.nan)
    for plane in planes:
        data[f"{plane}_root"] = np.full(shape, complex(np.nan, np.nan))
        data[f"{plane}_asymptote"] = np.full(shape, np.nan)
        data[f"{plane}_error"] = np.full(shape, np.nan)
        data[f"{plane}_segments"] = np.zeros(shape, dtype=int)
        data[f"{plane}_certified"] = np.zeros(shape, dtype=bool)
        data[f"{plane}_method"] = np.full(shape, "", dtype="<U12")
        data[f"{plane}_status"] = np.full(shape, "failed", dtype="<U11")
        data[f"{plane}_reason"] = np.full(shape, "not computed", dtype=object)
    return data


def _store(data, lines, result, seconds):
    """Place a chunk's (lines, steps) arrays into the grid arrays; add up its CPU times."""
    for phase, value in result.pop("_seconds", {}).items():
        seconds[phase] = seconds.get(phase, 0.0) + value
    for k, line in enumerate(lines):
        index = (slice(None),) + tuple(line)
        for name, values in result.items():
            data[name][index] = values[k]


# ---------------------------------------------------------------------------------------------
# One chunk: lines advanced in lockstep
# ---------------------------------------------------------------------------------------------

@dataclass
class _Track:
    """What continuation knows about one plane on one line.

    ``roots`` holds the candidates for the dominant root at the last point (the dominant one
    first) and ``previous`` the same candidates one point before (for extrapolation), at the
    coordinates ``coordinates``.
    """

    coordinates: list = field(default_factory=list)
    roots: list = field(default_factory=list)
    previous: list = field(default_factory=list)
    segments: int = 0
    since_check: int = 0
    # (multiplicity, disc radius) of a multiple dominant root, else None: Newton's method and
    # chi'/chi are inaccurate there, so each point certifies it by a small disc instead
    cluster: tuple = None

    def reset(self):
        self.coordinates, self.roots, self.previous, self.since_check = [], [], [], 0
        self.cluster = None

    def seeds(self, x):
        """The candidates predicted at coordinate x: linear extrapolation from the last two."""
        roots = np.array(self.roots, dtype=complex)
        if len(self.coordinates) < 2 or len(self.previous) != len(self.roots):
            return roots
        x0, x1 = self.coordinates
        if x1 == x0:
            return roots
        return roots + (roots - np.array(self.previous)) * (x - x1) / (x1 - x0)

    def accept(self, x, roots, segments, continued, previous=None):
        """Move to a new point; ``continued``: the candidates are the old ones followed, and
        ``previous`` their positions at the last point, in the order of ``roots`` (ranking
        may reorder them: extrapolating from a mismatched pair walks up the chain of cable
        modes by a whole mode spacing per point)."""
        self.previous = list(self.roots if previous is None else previous) if continued else []
        self.coordinates = (self.coordinates + [x])[-2:] if continued else [x]
        self.roots = list(roots)
        self.segments = segments


class _Chunk:
    """The points of a few lines; every step advances all lines by one point."""

    def __init__(self, task):
        self.task = task
        self.n_lines, self.n_steps = len(task.lines), len(task.coords[0])
        self.out = _empty_data((self.n_lines, self.n_steps), task.planes)
        self.tracks = {p: [_Track() for _ in task.lines] for p in task.planes}
        self.seconds = {}

    def run(self):
        self.equilibria = self._timed("equilibrium", self._equilibria)
        # Lines are followed from the end of the first axis: for a stability map from the
        # strongest wind, where the modes are well damped and apart, toward calm air.
        for step in reversed(range(self.n_steps)):
            models = [self._linear_model(k, step) for k in range(self.n_lines)]
            for plane in self.task.planes:
                self._advance(plane, step, models)
            self._finish_step(step)
        self.out["reason"] = self.out["reason"].astype(str)
        for plane in self.task.planes:
            self.out[f"{plane}_reason"] = self.out[f"{plane}_reason"].astype(str)
        return dict(self.out, _seconds=dict(self.seconds))

    def _timed(self, phase, fn, *args):
        """Call fn, adding its CPU time to the phase (for the benchmark's cost split)."""
        start = time.process_time()
        try:
            return fn(*args)
        finally:
            self.seconds[phase] = self.seconds.get(phase, 0.0) + time.process_time() - start

    def _point_system(self, k, step):
        task = self.task
        values = [task.coords[0][step]] + [c[i] for c, i in zip(task.coords[1:],
                                                                   task.lines[k])]
        return task.system.replace({p: _typed(task.system, p, v)
                                    for p, v in zip(task.paths, values)})

    def _equilibria(self):
        """The equilibria of all points of the chunk, solved together (line-major order)."""
        from .equilibrium import solve_equilibria

        systems, errors = [], {}
        for k in range(self.n_lines):
            for step in range(self.n_steps):
                try:
                    systems.append(self._point_system(k, step))
                except _POINT_ERRORS as exc:
                    errors[(k, step)] = exc
                    systems.append(None)
        solved = iter(solve_equilibria([s for s in systems if s is not None]))
        results = [next(solved) if s is not None else None for s in systems]
        return {(k, step): errors.get((k, step), results[k * self.n_steps + step])
                for k in range(self.n_lines) for step in range(self.n_steps)}

    def _linear_model(self, k, step):
        """The linear model of point (k, step), or None with the reason recorded."""
        from .linear import linearize

        eq = self.equilibria.pop((k, step))
        try:
            if isinstance(eq, Exception):
                raise eq
            lin = self._timed("linear model", linearize, eq)
        except _POINT_ERRORS as exc:
            self.out["reason"][k, step] = _reason(exc)
            for plane in self.task.planes:
                self.tracks[plane][k].reset()
                self._fail(plane, k, step, _reason(exc))
            return None
        for name, _, _ in _EQUILIBRIUM_FIELDS:
            value = getattr(eq, name)
            self.out[name][k, step] = np.nan if value is None else value
        return lin

    def _fail(self, plane, k, step, reason):
        self.out[f"{plane}_status"][k, step] = "failed"
        self.out[f"{plane}_reason"][k, step] = reason

    def _finish_step(self, step):
        """Overall status of each point: the worst of its planes."""
        for k in range(self.n_lines):
            statuses = [self.out[f"{p}_status"][k, step] for p in self.task.planes]
            worst = max(statuses, key=_STATUSES.index)
            self.out["status"][k, step] = worst
            if worst == "ok":
                self.out["reason"][k, step] = ""
            elif not np.isfinite(self.out["tension_top"][k, step]):
                pass  # the equilibrium's reason is already there
            else:
                self.out["reason"][k, step] = "; ".join(
                    f"{p}: {self.out[f'{p}_reason'][k, step]}" for p in self.task.planes
                    if self.out[f"{p}_status"][k, step] != "ok")

    # -- roots of one plane at one step ---------------------------------------------------------

    def _advance(self, plane, step, models):
        x = self.task.coords[0][step]
        tracks = self.tracks[plane]
        tracked = [k for k, lin in enumerate(models) if lin is not None and tracks[k].roots]
        search = [k for k, lin in enumerate(models) if lin is not None and not tracks[k].roots]
        doubtful = self._continue(plane, step, models, tracked, x)
        for k in doubtful:
            tracks[k].reset()
        for k in sorted(search + doubtful):
            if not self._start_from_neighbour(plane, step, k, models[k], x, k in doubtful):
                self._search(plane, step, k, models[k], x)

    def _start_from_neighbour(self, plane, step, k, lin, x, doubtful):
        """Start a line from the roots of the neighbouring line at the same point.

        Newton's method from the neighbour's candidates, then the certified search right of
        the dominant one (as at the cadence). False when there is no neighbour with roots here
        or it does not work out (then the whole region is searched).
        """
        if doubtful:
            return False
        for other in (k - 1, k + 1):
            track = self.tracks[plane][other] if 0 <= other < self.n_lines else None
            if track is None or not track.roots or track.coordinates[-1] != x:
                continue
            pm = lin.plane(plane)
            found, ok = self._timed("continuation", _track_batch, [pm] * len(track.roots),
                                    track.segments, self._order(lin), np.array(track.roots),
                                    self._in_plane(plane))
            if not ok[0]:
                return False
            self.tracks[plane][k].segments = track.segments
            return self._check(plane, step, k, lin, _ranked(_distinct(found[ok]),
                                                            _pendulum(pm)), x)
        return False

    def _continue(self, plane, step, models, tracked, x):
        """Newton continuation of the tracked lines' candidates; returns the lines in doubt.

        The candidates of all lines with the same section count go through Newton's method
        together. A line is in doubt when its dominant candidate is; a secondary candidate in
        doubt is dropped (the next certified search restores the candidates).
        """
        tracks = self.tracks[plane]
        doubtful, by_segments = [], {}
        for k in tracked:
            by_segments.setdefault(tracks[k].segments, []).append(k)
        for segments, ids in sorted(by_segments.items()):
            rows = [(k, seed) for k in ids for seed in tracks[k].seeds(x)]
            lines = np.array([k for k, _ in rows])
            anchors = np.array([r for k in ids for r in tracks[k].roots], dtype=complex)
            found, ok, steps = self._timed(
                "continuation", _track_batch, [models[k].plane(plane) for k, _ in rows],
                segments, self._order(models[ids[0]]), np.array([s for _, s in rows]),
                self._in_plane(plane), True, anchors)
            for k in ids:
                mine = lines == k
                roots, good, errors = found[mine], ok[mine], steps[mine]
                if tracks[k].cluster is not None:
                    disc = self._recertify_cluster(plane, models[k], tracks[k], segments)
                    if disc is None:
                        doubtful.append(k)
                        continue
                    roots, good, errors = roots.copy(), good.copy(), errors.copy()
                    roots[0], good[0], errors[0] = tracks[k].roots[0], True, disc
                if not good[0]:
                    doubtful.append(k)
                    continue
                self._continued(plane, step, k, models[k], roots[good], good, errors[good],
                                segments, x, doubtful)
        return doubtful

    def _recertify_cluster(self, plane, lin, track, segments):
        """The radius of a disc around the tracked multiple root on which the winding number
        still counts its multiplicity (None when none does: search again)."""
        from .roots import certify_cluster

        multiplicity, radius = track.cluster
        f = _function(lin.plane(plane), segments, self._order(lin), self._in_plane(plane))
        disc = self._timed("continuation", certify_cluster, f, track.roots[0], multiplicity,
                           radius)
        if disc is not None:
            track.cluster = (multiplicity, disc)
        return disc

    def _continued(self, plane, step, k, lin, roots, good, errors, segments, x, doubtful):
        """Record a line's continued candidates, or certify them when the cadence says so.

        A continued root's error is the larger of its last Newton step and the tolerance
        (relative to max(|root|, pendulum frequency)) that the line's sections were chosen
        for; a multiple root's is the radius of its certifying disc.
        """
        track = self.tracks[plane][k]
        if not good.all():  # keep the extrapolation consistent with the candidates kept
            track.roots = list(np.array(track.roots)[good])
            track.previous = list(np.array(track.previous)[good]) if track.previous else []
        scale = _pendulum(lin.plane(plane))
        cluster = track.roots[0] if track.cluster is not None else None
        continued_roots = np.where(roots.imag < 0, roots.conjugate(), roots)
        old_roots = np.array(track.roots, dtype=complex)  # aligned with continued_roots
        roots = _ranked(_distinct(roots), scale)
        origin = [int(np.argmin(np.abs(continued_roots - r))) for r in roots]
        newton = float(errors[np.argmin(np.abs(continued_roots - roots[0]))])
        if cluster is not None and roots[0] == cluster:
            error = newton  # the disc's radius
        else:
            track.cluster = None  # another root overtook the multiple one
            error = max(newton, self.task.tolerance * max(abs(roots[0]), scale))
        track.since_check += 1
        # A simple root neutral within its error (calm air: every mode is on the axis) ties
        # with roots continuation does not follow: certify which one is dominant.
        tied = track.cluster is None and abs(roots[0].real) <= error
        if track.since_check >= self.task.certify_every or tied:
            if not self._check(plane, step, k, lin, roots, x):
                doubtful.append(k)
            return
        continued = len(roots) == len(track.roots)
        self._record(plane, k, step, lin, roots[0], segments, "continuation", certified=False,
                     error=error)
        track.accept(x, roots, segments, continued, previous=old_roots[origin])

    @staticmethod
    def _order(lin):
        return lin.equilibrium.system.analysis.order

    def _in_plane(self, plane):
        """The cable theory of a plane (:func:`tethercs.theories.theory_for`)."""
        return theory_for(self.task.system, plane)

    def _check_region(self, plane, lin, root):
        """The region whose part right of ``root`` a cadence check searches.

        The default region is sized from the paper's body modes; the coupled model's roots
        can lie beyond it (:func:`tethercs.roots` then widens its region to hold the roots the
        paper's seeds converge to), so for it the region is widened around the tracked root
        by the same margins.
        """
        from .roots import default_region

        return self._in_plane(plane).search_region(default_region(lin.plane(plane)), [root])

    def _check(self, plane, step, k, lin, candidates, x):
        """Certified search right of the tracked root; False when a full search is needed."""
        root = candidates[0]
        region = self._check_region(plane, lin, root)
        left = root.real - max(0.3 * abs(root), 1e-9)
        if not (region[0] < left and root.real < region[1] and abs(root.imag) < region[3]):
            return False
        strip = (left, region[1], -0.0131 * abs(root), region[3])
        rs = self._roots(plane, step, k, lin, strip)
        if rs is None or not rs.certified or not len(rs.roots):
            return False
        ranked = _ranked_rootset(rs)
        same = abs(ranked[0] - root) <= 1e-6 * max(abs(root), _pendulum(lin.plane(plane)))
        others = [c for c in candidates[1:] if c.real < left]  # secondary roots left of it
        self._accept_search(plane, step, k, lin, rs, x, "checked" if same else "search",
                            extra=others)
        return True

    def _search(self, plane, step, k, lin, x):
        """Certified search of the default region."""
        rs = self._roots(plane, step, k, lin, None)
        if rs is None:
            return
        if not len(rs.roots):
            self._fail(plane, k, step, "no characteristic root in the region searched "
                       f"{tuple(round(v, 6) for v in rs.region)} rad/s")
            return
        self._accept_search(plane, step, k, lin, rs, x, "search")

    def _roots(self, plane, step, k, lin, region):
        from .roots import certified_roots

        try:
            return self._timed("certified search", lambda: certified_roots(
                lin, plane, region=region, tolerance=self.task.tolerance, judge_cover=False))
        except _POINT_ERRORS as exc:
            self.tracks[plane][k].reset()
            self._fail(plane, k, step, "root finding failed: " + _reason(exc))
            return None

    def _accept_search(self, plane, step, k, lin, rs, x, method, extra=()):
        ranked = _ranked_rootset(rs)
        i = int(np.argmin(np.abs(rs.roots - ranked[0])))
        segments = rs.convergence.segments
        self._record(plane, k, step, lin, ranked[0], segments, method, certified=rs.certified,
                     error=float(rs.errors[i]), notes=rs.notes)
        track = self.tracks[plane][k]
        track.since_check = 0
        # Newton's method cannot follow a multiple root (a neutral yaw's double root at the
        # origin): continuation certifies it on a small disc at every point instead
        track.cluster = ((int(rs.multiplicity[i]), float(rs.errors[i]))
                         if rs.multiplicity[i] > 1 else None)
        candidates = _distinct(np.concatenate([ranked, np.asarray(extra, complex)]))
        track.accept(x, candidates[:_CANDIDATES], segments, continued=False)

    def _record(self, plane, k, step, lin, root, segments, method, certified, error=None,
                notes=()):
        out = self.out
        pm = lin.plane(plane)
        out[f"{plane}_root"][k, step] = root
        out[f"{plane}_asymptote"][k, step] = self._timed("linear model",
                                                         lambda: pm.cable.asymptote)
        out[f"{plane}_error"][k, step] = np.nan if error is None else error
        out[f"{plane}_segments"][k, step] = segments
        out[f"{plane}_certified"][k, step] = certified
        out[f"{plane}_method"][k, step] = method
        searched = method != "continuation"
        if searched and not certified:
            out[f"{plane}_status"][k, step] = "uncertified"
            out[f"{plane}_reason"][k, step] = "; ".join(notes) or "the search was not certified"
        else:
            out[f"{plane}_status"][k, step] = "ok"
            out[f"{plane}_reason"][k, step] = ""


_CANDIDATES = 2  # roots followed per plane and line: the dominant one and the next ones


def _ranked(roots, scale, tie=None):
    """Upper-half-plane roots by decreasing real part; near-ties by increasing frequency.

    Roots whose real parts are within ``tie`` of the largest count as equally damped (calm
    air puts every mode on the imaginary axis); of those the slowest comes first, so that the
    dominant mode is the pendulum mode rather than an arbitrary cable mode.
    """
    roots = np.asarray(roots, dtype=complex)
    roots = np.where(roots.imag < 0, roots.conjugate(), roots)
    if not roots.size:
        return roots
    tie = 1e-9 * scale if tie is None else tie
    top = roots.real.max()
    lead = np.abs(roots.real - top) <= tie
    first = roots[lead][np.argsort(roots[lead].imag, kind="stable")]
    rest = roots[~lead][np.argsort(-roots[~lead].real, kind="stable")]
    return np.concatenate([first, rest])


def _ranked_rootset(rs):
    """The roots of a RootSet in the upper half-plane: its dominant root first (the slowest
    of those tied with the rightmost within their own errors, :attr:`RootSet.dominant`),
    then the others by decreasing real part."""
    upper = rs.roots[rs.roots.imag >= 0]
    if not upper.size:
        return upper
    first = int(np.argmin(np.abs(upper - rs.dominant)))
    rest = np.delete(upper, first)
    return np.concatenate([upper[first:first + 1], rest[np.argsort(-rest.real,
                                                                    kind="stable")]])


def _distinct(roots, rtol=1e-7):
    """The roots without repeats (two candidates that converged to the same root)."""
    out = []
    for r in np.asarray(roots, dtype=complex):
        if all(abs(r - o) > rtol * max(abs(r), abs(o), 1e-300) for o in out):
            out.append(r)
    return np.array(out, dtype=complex)


_POINT_ERRORS = (TethercsError, ArithmeticError, ValueError, np.linalg.LinAlgError)


def _reason(exc):
    text = " ".join(str(exc).split())
    return text if isinstance(exc, TethercsError) else f"{type(exc).__name__}: {text}"


def _typed(system, path, value):
    """The coordinate value as the field expects it (an int for integer fields)."""
    return int(value) if _field_meta(system, path)["kind"] == "integer" else float(value)


# ---------------------------------------------------------------------------------------------
# Batched characteristic functions and Newton's method
# ---------------------------------------------------------------------------------------------

# The batch evaluations of the theories, by the names sweeps gave them before.
_ChainStack, _CoupledStack = PaperBatch, CoupledBatch


def _function(plane_model, segments, order, theory):
    """The characteristic function of one plane model on the given sections."""
    return theory.function(plane_model, segments, order)


def _track_batch(plane_models, segments, order, seeds, theory=PAPER, with_steps=False,
                 anchors=None):
    """Newton's method on each model from its seed; (roots, trustworthy) arrays.

    ``theory`` is the plane's :class:`~tethercs.theories.CableTheory` (its batch
    evaluation). A result is trusted when Newton's method converged, the root moved by less
    than ``_JUMP`` of its modulus and less than ``_MIRROR`` of the distance to its mirror
    image (a complex root stays off the real axis), both measured from ``anchors`` (the roots
    at the last point; default the seeds), not from the extrapolated seeds. Roots are returned
    in the upper half-plane; ``with_steps`` also returns the last Newton steps [rad/s].
    """
    stack = theory.batch(plane_models, segments, order)
    scale = np.array([_pendulum(pm) for pm in plane_models])
    z = seeds.astype(complex).copy()
    step = np.full(z.shape, np.inf)
    active = np.ones(z.shape, bool)
    for _ in range(_NEWTON_ITERATIONS):
        rows = np.nonzero(active)[0]
        if not rows.size:
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            dz = 1.0 / stack.log_derivative(z[rows], rows)
        dz = np.where(np.isfinite(dz), dz, np.nan)
        z[rows] -= dz
        step[rows] = np.abs(dz)
        # Newton's error after a step is about the square of the step (relative): a step of
        # 1e-7 leaves ~1e-14, below any tolerance the roots are asked for.
        active[rows] = np.isfinite(dz) & (np.abs(dz) > _NEWTON_STEP * np.maximum(
            np.abs(z[rows]), scale[rows]))
    converged = np.isfinite(z) & (step <= _NEWTON_STEP * np.maximum(np.abs(z), scale))
    z = np.where(z.imag < 0, z.conjugate(), z)
    start = seeds if anchors is None else np.where(anchors.imag < 0, anchors.conjugate(),
                                                     anchors)
    moved = np.abs(z - start)
    near_axis = np.abs(start.imag) <= 1e-9 * np.maximum(np.abs(start), scale)
    ok = (converged & (moved <= _JUMP * np.maximum(np.abs(start), scale))
          & (near_axis | (moved <= _MIRROR * np.abs(start.imag))))
    return (z, ok, step) if with_steps else (z, ok)


def _pendulum(plane_model):
    """sqrt(T0/(m L)): the rate below which root differences count absolutely [rad/s]."""
    m = max(float(plane_model.M[0, 0]), 1e-300)
    return math.sqrt(plane_model.tension_top / (m * plane_model.cable.length))


# ---------------------------------------------------------------------------------------------
# The result
# ---------------------------------------------------------------------------------------------

@rich_display
@dataclass(frozen=True, eq=False)
class PlaneMap:
    """The dominant root of one plane over the grid of a sweep.

    Attributes
    ----------
    plane : str
    root : complex ndarray
        Dominant root [rad/s], in the upper half-plane; NaN where ``status`` is "failed".
    asymptote : ndarray
        Abscissa of the chain of high-frequency cable modes [1/s].
    error : ndarray
        Estimated error of a searched root [rad/s] (NaN for tracked points).
    segments : int ndarray
        Cable sections used.
    certified : bool ndarray
        True where a certified search found or confirmed the root at this point.
    method : str ndarray
        "search" (certified search of the default region), "checked" (tracked and confirmed
        by a certified search right of it), "continuation" (Newton from the neighbour) or ""
        (failed).
    status : str ndarray
        "ok", "uncertified" (a search whose certificate failed; the value is kept) or
        "failed".
    reason : str ndarray
        Why a point is not "ok" ("" where it is).
    """

    plane: str
    root: np.ndarray
    asymptote: np.ndarray
    error: np.ndarray
    segments: np.ndarray
    certified: np.ndarray
    method: np.ndarray
    status: np.ndarray
    reason: np.ndarray
    tolerance: float = 1e-8

    @property
    def frequency(self):
        """Damped frequency |Im sigma| of the dominant root [rad/s]."""
        return np.abs(self.root.imag)

    @property
    def damping_ratio(self):
        """-Re sigma / |sigma| of the dominant root (negative when unstable; 0 for a root at
        the origin within its error)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            at_origin = np.abs(self.root) <= np.nan_to_num(self.error)
            return np.where((np.abs(self.root) > 0) & ~at_origin,
                            -self.root.real / np.abs(self.root), 0.0)

    @property
    def spectral_abscissa(self):
        """max(Re of the dominant root, asymptote of the cable modes) [1/s]; > 0: unstable."""
        return np.fmax(self.root.real, self.asymptote) + np.where(
            np.isnan(self.root.real), np.nan, 0.0)

    @property
    def stability(self):
        """"stable", "unstable", "neutral" (the abscissa is zero within the point's error:
        ``tolerance`` times the root's modulus, or the root's own error) or "" (failed).

        A point whose search was not certified may miss a root: its "stable" or "neutral"
        reads "stable (not certified)" / "neutral (not certified)" ("unstable" stands: the
        root found exists).
        """
        abscissa = self.spectral_abscissa
        with np.errstate(invalid="ignore"):
            band = np.fmax(self.tolerance * np.abs(self.root), np.nan_to_num(self.error))
            out = np.where(abscissa > band, "unstable", np.where(abscissa < -band, "stable",
                                                                   "neutral"))
        doubtful = (self.status == "uncertified") & (out != "unstable")
        out = np.where(doubtful, np.char.add(out, " (not certified)"), out)
        return np.where(self.status == "failed", "", out)

    @property
    def stable(self):
        """True where the point is stable (False where neutral, unstable or failed)."""
        return self.stability == "stable"

    def provenance(self):
        """How the points were obtained: a line per method with its count and error.

        Returns
        -------
        list of str
            E.g. "3 by a certified search, error up to 2.1e-10 rad/s", "191 continued from
            a neighbour (not certified complete), error up to 4.0e-10 rad/s",
            "2 uncertified", "1 failed".
        """
        names = {"search": "by a certified search", "checked": "continued and confirmed by "
                 "a certified search", "continuation": "continued from a neighbour (not "
                 "certified complete)"}
        lines = []
        ok = self.status == "ok"
        for method, name in names.items():
            where = ok & (self.method == method)
            if where.any():
                lines.append(f"{int(where.sum())} {name}, error up to "
                             f"{np.nanmax(self.error[where]):.1e} rad/s")
        for status in ("uncertified", "failed"):
            count = int(np.sum(self.status == status))
            if count:
                lines.append(f"{count} {status}")
        return lines

    def _counts(self):
        stability = self.stability
        return {kind or "failed": int(np.sum(stability == kind))
                for kind in ("stable", "neutral", "unstable", "")}

    def _summary(self):
        counts = ", ".join(f"{n} {kind}" for kind, n in self._counts().items())
        return f"{self.plane}, grid {self.root.shape}: {counts}"

    def _table(self):
        finite = self.spectral_abscissa[np.isfinite(self.spectral_abscissa)]
        rows = [(kind, str(n)) for kind, n in self._counts().items()]
        if finite.size:
            rows.append(("spectral abscissa [1/s]", f"{finite.min():.4g} to {finite.max():.4g}"))
        return Table(f"{self.plane} stability over a grid {self.root.shape}", ("", "points"),
                     rows)


@rich_display
@dataclass(frozen=True, eq=False)
class SweepResult:
    """Equilibrium and dominant roots over a grid of parameter values.

    Attributes
    ----------
    name : str
        The case's name.
    parameters : tuple of str
        Dotted field paths of the grid's axes (dimensions), in order.
    units : tuple of str
        SI unit of each parameter.
    coords : tuple of ndarray
        The values of each parameter [SI].
    planes : tuple of str
    data : dict of ndarray
        Every variable over the grid (shape :attr:`shape`): ``status`` and ``reason`` of each
        point (the worst of its planes, or the equilibrium's failure); the equilibrium summary
        ``tension_top``, ``tension_anchor`` [N], ``angle_top``, ``angle_anchor``,
        ``trim_pitch`` [rad], ``height``, ``offset`` [m]; per plane ``<plane>_root``,
        ``_asymptote``, ``_error``, ``_segments``, ``_certified``, ``_method``, ``_status``,
        ``_reason`` (see :class:`PlaneMap`).
    display_units : str
        "SI" or "US": the units of the plots.
    options : dict
        The sweep's options: ``certify_every`` (cadence), ``tolerance``, ``chunk_lines``
        (lines per chunk) and ``in_plane`` (the longitudinal plane's cable theory).
    seconds : dict
        CPU time spent in each phase, summed over the chunks: ``equilibrium``, ``linear
        model`` (linearisation and cable sampling), ``continuation`` (Newton's method on the
        tracked roots) and ``certified search``; not saved, not compared.
    """

    name: str
    parameters: tuple
    units: tuple
    coords: tuple
    planes: tuple
    data: dict
    display_units: str = "SI"
    options: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict, compare=False)

    # -- access ------------------------------------------------------------------------------

    @property
    def shape(self):
        return tuple(len(c) for c in self.coords)

    @property
    def status(self):
        return self.data["status"]

    @property
    def reason(self):
        return self.data["reason"]

    @property
    def ok(self):
        """True where every plane has a root (certified or tracked)."""
        return self.status == "ok"

    @property
    def in_plane(self):
        """The longitudinal plane's cable theory: "delaurier" (the paper's first-order
        theory) or "coupled" (curvature-coupled); the lateral plane is always the paper's."""
        return str(self.options.get("in_plane", _PAPER))

    def coordinate(self, path):
        """The values of one parameter [SI]."""
        return self.coords[self._axis(path)]

    def _axis(self, path):
        if path not in self.parameters:
            raise CaseError("parameter", path, "one of " + ", ".join(self.parameters))
        return self.parameters.index(path)

    def __getitem__(self, plane):
        """The :class:`PlaneMap` of ``plane``."""
        if plane not in self.planes:
            raise CaseError("plane", plane, "one of " + ", ".join(map(repr, self.planes)))
        return PlaneMap(plane, *(self.data[f"{plane}_{name}"] for name in _PLANE_FIELDS),
                        tolerance=float(self.options.get("tolerance", 1e-8)))

    @property
    def longitudinal(self):
        return self["longitudinal"]

    @property
    def lateral(self):
        return self["lateral"]

    def equilibrium(self, name):
        """One equilibrium variable over the grid (see ``data``)."""
        if name not in {n for n, _, _ in _EQUILIBRIUM_FIELDS}:
            raise CaseError("name", name, "one of " + ", ".join(
                n for n, _, _ in _EQUILIBRIUM_FIELDS))
        return self.data[name]

    def failures(self):
        """(coordinates, reason) of every point that is not "ok", in grid order."""
        out = []
        for index in zip(*np.nonzero(~self.ok)):
            point = {p: float(c[i]) for p, c, i in zip(self.parameters, self.coords, index)}
            out.append((point, str(self.reason[index])))
        return out

    def equals(self, other):
        """True when both sweeps hold the same grid and exactly the same values."""
        if not isinstance(other, SweepResult):
            return False
        same = (self.parameters == other.parameters and self.planes == other.planes
                and self.units == other.units and self.in_plane == other.in_plane
                and set(self.data) == set(other.data)
                and all(np.array_equal(a, b) for a, b in zip(self.coords, other.coords)))
        return same and all(_same_values(self.data[k], other.data[k]) for k in self.data)

    def _summary(self):
        dims = ", ".join(f"{p}: {len(c)}" for p, c in zip(self.parameters, self.coords))
        counts = {s: int(np.sum(self.status == s)) for s in _STATUSES}
        return (f"{self.name or 'case'} ({dims}); planes {', '.join(self.planes)};"
                f" in-plane {self.in_plane}; {counts['ok']} ok, {counts['uncertified']} "
                f"uncertified, {counts['failed']} failed")

    def _table(self):
        rows = [(p, u, f"{c.min():.6g} to {c.max():.6g}" if len(c) else "", str(len(c)))
                for p, u, c in zip(self.parameters, self.units, self.coords)]
        notes = [f"{plane}: {self[plane]._summary().split(': ', 1)[1]}"
                 for plane in self.planes]
        notes += [f"{n} points {s}" for s in _STATUSES
                  if (n := int(np.sum(self.status == s))) and s != "ok"]
        return Table(f"Sweep of {self.name or 'the case'} (in-plane {self.in_plane})",
                     ("parameter", "unit", "range", "values"), rows, tuple(notes))

    # -- saving ------------------------------------------------------------------------------

    def save(self, path):
        """Write the sweep to ``.npz`` (always available), ``.nc`` (needs xarray) or ``.csv``.

        The ``.npz`` file holds plain arrays only (strings as fixed-width unicode) and loads
        with ``allow_pickle=False``; the options, the in-plane model among them, are saved.
        The ``.csv`` file is a table for spreadsheets (one row per point, SI units in the
        header, see :meth:`to_csv`); :meth:`load` reads ``.npz`` and ``.nc``. The file is
        written under a temporary name and renamed: an interrupted save leaves an existing
        file as it was.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
        """
        from .files import atomic_open, atomic_path, check_output

        path = Path(path)
        check_output(path, SAVE_FORMATS)
        if path.suffix.lower() == ".nc":
            dataset = self.to_xarray()
            with atomic_path(path) as temporary:
                dataset.to_netcdf(temporary)
            return path
        if path.suffix.lower() == ".csv":
            with atomic_open(path, "w", encoding="utf-8", newline="") as handle:
                handle.write(self.to_csv())
            return path
        arrays = {"format": np.array(_FORMAT), "name": np.array(self.name),
                  "parameters": np.array(self.parameters, dtype=str),
                  "units": np.array(self.units, dtype=str),
                  "planes": np.array(self.planes, dtype=str),
                  "display_units": np.array(self.display_units),
                  **_option_arrays(self.options)}
        for i, c in enumerate(self.coords):
            arrays[f"coord_{i}"] = np.asarray(c, dtype=float)
        for name, values in self.data.items():
            arrays[f"data_{name}"] = (values.astype(str) if values.dtype.kind in "OU"
                                      else values)
        with atomic_open(path) as handle:
            np.savez_compressed(handle, **arrays)
        return path

    def to_csv(self):
        """The sweep as CSV text: one row per grid point, the units in the header (SI).

        Columns: the parameters; the point's ``status`` and ``reason``; the equilibrium
        summary; per plane its verdict, spectral abscissa, dominant root (real and imaginary
        parts), frequency, damping ratio, error, how the root was obtained and status.

        Returns
        -------
        str
        """
        import csv
        import io

        columns = {f"{p} [{u}]" if u else p: c for p, u, c in zip(
            self.parameters, self.units, np.meshgrid(*self.coords, indexing="ij"))}
        columns.update(status=self.status, reason=self.reason)
        columns.update({f"{k} [{u or '1'}]": self.data[k]  # [1]: a dimensionless ratio
                        for k, u in _EQUILIBRIUM_UNITS.items() if k in self.data})
        for plane in self.planes:
            pm = self[plane]
            columns.update({
                f"{plane} stability": pm.stability,
                f"{plane} spectral abscissa [1/s]": pm.spectral_abscissa,
                f"{plane} root real [1/s]": pm.root.real,
                f"{plane} root imag [rad/s]": pm.root.imag,
                f"{plane} frequency [rad/s]": pm.frequency,
                f"{plane} damping ratio": pm.damping_ratio,
                f"{plane} error [rad/s]": pm.error,
                f"{plane} method": pm.method, f"{plane} status": pm.status})
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(columns)
        writer.writerows(zip(*(np.broadcast_to(v, self.shape).ravel().tolist()
                               for v in columns.values())))
        return buffer.getvalue()

    @classmethod
    def load(cls, path):
        """Read a sweep written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        SweepResult
        """
        path = Path(path)
        if path.suffix == ".nc":
            return cls.from_xarray(_xarray().open_dataset(path))
        with np.load(path, allow_pickle=False) as f:
            if "format" not in f or str(f["format"]) not in _FORMATS:
                raise CaseError("path", str(path), f"a sweep saved by tethercs ({_FORMAT})")
            parameters = tuple(str(p) for p in f["parameters"])
            options = _options_from_arrays(f)
            return cls(name=str(f["name"]), parameters=parameters,
                       units=tuple(str(u) for u in f["units"]),
                       coords=tuple(f[f"coord_{i}"] for i in range(len(parameters))),
                       planes=tuple(str(p) for p in f["planes"]),
                       data={k[len("data_"):]: f[k] for k in f.files if k.startswith("data_")},
                       display_units=str(f["display_units"]), options=options)

    def to_xarray(self):
        """The sweep as an ``xarray.Dataset`` (needs xarray; complex roots split in two)."""
        xr = _xarray()
        dims = [p.replace(".", "__") for p in self.parameters]
        variables = {}
        for name, values in self.data.items():
            if values.dtype.kind == "c":
                variables[name + "_real"] = (dims, values.real)
                variables[name + "_imag"] = (dims, values.imag)
            else:
                variables[name] = (dims, values.astype(str) if values.dtype.kind in "OU"
                                   else values)
        coords = {d: (d, c, {"units": u, "field": p})
                  for d, c, u, p in zip(dims, self.coords, self.units, self.parameters)}
        attrs = dict(format=_FORMAT, name=self.name, planes=",".join(self.planes),
                     display_units=self.display_units,
                     **{f"option_{k}": v for k, v in self.options.items()})
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    @classmethod
    def from_xarray(cls, dataset):
        """The inverse of :meth:`to_xarray`."""
        dims = list(dataset.sizes)
        paths = tuple(str(dataset[d].attrs.get("field", d.replace("__", "."))) for d in
                      dataset.coords)
        data = {}
        for name in dataset.data_vars:
            values = dataset[name].values
            if name.endswith("_real"):
                data[name[:-5]] = values + 1j * dataset[name[:-5] + "_imag"].values
            elif not name.endswith("_imag"):
                data[name] = values.astype(str) if values.dtype.kind in "OU" else values
        attrs = dataset.attrs
        options = {k[len("option_"):]: (str(v) if isinstance(v, str) else v.item()
                                        if hasattr(v, "item") else v)
                   for k, v in attrs.items() if k.startswith("option_")}
        options.setdefault("in_plane", _PAPER)  # maps saved before the option are the paper's
        del dims
        return cls(name=str(attrs.get("name", "")), parameters=paths,
                   units=tuple(str(dataset[d].attrs.get("units", "")) for d in dataset.coords),
                   coords=tuple(np.asarray(dataset[d].values, float) for d in dataset.coords),
                   planes=tuple(str(attrs["planes"]).split(",")), data=data,
                   display_units=str(attrs.get("display_units", "SI")), options=options)

    # -- plotting ----------------------------------------------------------------------------

    def plot(self, kind="stability", plane=None, *, quantity="spectral_abscissa", lines=8,
             ax=None):
        """Frequency maps (Figs 8-9) or stability maps with the neutral boundary (Figs 10-11).

        Parameters
        ----------
        kind : {"stability", "frequency"}
            "frequency": the dominant frequency against the first parameter, one line per
            value of the second; "stability": filled contours of ``quantity`` over the first
            two parameters with its zero contour (the neutral boundary) drawn bold, or a curve
            for a one-parameter sweep.
        plane : str, optional
            One plane; all the sweep's planes side by side by default.
        quantity : {"spectral_abscissa", "damping_ratio"}
            What a stability map shows.
        lines : int
            At most this many lines in a frequency map (evenly chosen values of the second
            parameter).
        ax : matplotlib.axes.Axes, optional
            Axes to draw one plane on.

        Returns
        -------
        matplotlib.axes.Axes or list of Axes
        """
        if kind not in ("stability", "frequency"):
            raise CaseError("kind", kind, "'stability' or 'frequency'")
        if quantity not in ("spectral_abscissa", "damping_ratio"):
            raise CaseError("quantity", quantity, "'spectral_abscissa' or 'damping_ratio'")
        planes = self.planes if plane is None else (self[plane].plane,)
        if ax is not None and len(planes) > 1:
            raise CaseError("ax", ax, "one Axes per plane: give plane= with ax=")
        if ax is None:
            axes = _new_axes(len(planes))
        else:
            axes = [ax]
        for a, p in zip(axes, planes):
            if kind == "frequency":
                plot_frequency_map(self, p, ax=a, lines=lines)
            else:
                plot_stability_map(self, p, ax=a, quantity=quantity)
        return axes[0] if len(axes) == 1 else axes

    def plot_equilibrium(self, name="mass", *, lines=8, ax=None):
        """An equilibrium variable (``"mass"``, ``"ballonet_fill"``, ``"altitude"``, ...)
        against the first parameter, one line per value of the second (in SI units).

        Returns
        -------
        matplotlib.axes.Axes
        """
        values = self.equilibrium(name)
        if ax is None:
            ax = _new_axes(1)[0]
        x = self.coords[0]
        columns = values.reshape(len(x), -1)
        picks = np.unique(np.linspace(0, columns.shape[1] - 1, min(lines, columns.shape[1]))
                          .round().astype(int))
        for j in picks:
            label = (f"{self.parameters[1]} = {self.coords[1][j]:.6g} {self.units[1]}"
                     if len(self.parameters) > 1 else None)
            ax.plot(x, columns[:, j], marker=".", label=label)
        unit = _EQUILIBRIUM_UNITS[name]
        ax.set(xlabel=f"{self.parameters[0]} [{self.units[0]}]",
               ylabel=f"{name} [{unit}]" if unit else name)
        if len(self.parameters) > 1:
            ax.legend(fontsize="small")
        return ax


SAVE_FORMATS = (".npz", ".nc", ".csv")
_EQUILIBRIUM_UNITS = {name: unit for name, unit, _ in _EQUILIBRIUM_FIELDS}


def _option_arrays(options):
    """The options as plain arrays: numbers and texts apart (no object arrays)."""
    numbers = {k: v for k, v in options.items() if not isinstance(v, str)}
    texts = {k: v for k, v in options.items() if isinstance(v, str)}
    return {"options_keys": np.array(list(numbers), dtype=str),
            "options_values": np.array([float(v) for v in numbers.values()]),
            "text_options_keys": np.array(list(texts), dtype=str),
            "text_options_values": np.array(list(texts.values()), dtype=str)}


def _options_from_arrays(f):
    """The inverse of :func:`_option_arrays` (a version 1 file has no text options: its
    longitudinal plane is the paper's theory, the only one sweeps then had)."""
    keys = [str(k) for k in f["options_keys"]]
    values = [float(v) for v in f["options_values"]]
    options = {k: (int(v) if v.is_integer() and k != "tolerance" else v)
               for k, v in zip(keys, values)}
    if "text_options_keys" in f:
        options.update(zip((str(k) for k in f["text_options_keys"]),
                           (str(v) for v in f["text_options_values"])))
    options.setdefault("in_plane", _PAPER)
    return options


def _same_values(a, b):
    if a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" and b.dtype.kind in "fc":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a.astype(str) if a.dtype.kind == "O" else a,
                               b.astype(str) if b.dtype.kind == "O" else b))


def _xarray():
    try:
        import xarray
    except ModuleNotFoundError:
        raise CaseError("path", ".nc", "xarray installed to use netCDF; save to .npz "
                        "instead (always available)") from None
    return xarray


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------

def _new_axes(n):
    """A new pyplot figure of ``n`` panels (``plt.show()`` and Jupyter display it)."""
    import matplotlib.pyplot as plt

    _, axes = plt.subplots(1, n, figsize=(5.6 * n, 4.4), layout="constrained", squeeze=False)
    return list(axes[0])


_LABELS = {"environment.wind_speed": "wind speed U", "cable.length": "cable length L"}


def _display(result, axis):
    """(values in display units, axis label) of one parameter."""
    from .units import display_unit, parse_quantity

    path, unit = result.parameters[axis], result.units[axis]
    shown = display_unit(unit, result.display_units) if unit else ""
    factor = parse_quantity(f"1 {shown}", unit, path) if shown else 1.0
    label = _LABELS.get(path, path)
    return result.coords[axis] / factor, f"{label} [{shown}]" if shown else label


def _title(result, plane, what):
    """"<plane> <what>: <case>", naming the coupled model where the plane uses it."""
    model = " (coupled)" if plane == "longitudinal" and result.in_plane != _PAPER else ""
    from .plot import plain_text

    return f"{plane}{model} {what}{': ' + plain_text(result.name) if result.name else ''}"


def plot_frequency_map(result, plane, ax=None, lines=8):
    """The dominant frequency against the first parameter, one line per second-axis value.

    Points without a result leave gaps and are marked by crosses along the bottom of the
    axes ("no result" in the legend); the legend sits outside the axes.

    Parameters
    ----------
    result : SweepResult
    plane : str
    ax : matplotlib.axes.Axes, optional
    lines : int
        At most this many lines.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib

    ax = _new_axes(1)[0] if ax is None else ax
    pm = result[plane]
    x, xlabel = _display(result, 0)
    freq = pm.frequency.reshape(len(x), -1)
    failed = (pm.status == "failed").reshape(len(x), -1)
    bottom = ax.get_xaxis_transform()  # x in data, y in axes fraction: always visible
    if len(result.coords) > 1:
        values, vlabel = _display(result, 1)
        count = freq.shape[1]
        columns = np.unique(np.linspace(0, count - 1, min(lines, count)).round().astype(int))
        cmap = matplotlib.colormaps["viridis"]
        for n, j in enumerate(columns):
            color = cmap(n / max(len(columns) - 1, 1))
            ax.plot(x, freq[:, j], "-o", ms=2.5, color=color,
                    label=f"{vlabel.split(' [')[0].split()[-1]} = {values[j]:.4g}")
            ax.plot(x[failed[:, j]], np.full(failed[:, j].sum(), 0.03), "x", color=color,
                    transform=bottom)
        title = vlabel
    else:
        ax.plot(x, freq[:, 0], "-o", ms=2.5)
        ax.plot(x[failed[:, 0]], np.full(failed[:, 0].sum(), 0.03), "x", color="C3",
                transform=bottom)
        title = None
    if failed.any():
        ax.plot([], [], "x", color="0.3", label="no result (see the reasons)")
    if ax.get_legend_handles_labels()[0]:  # below the axes, off the data
        ax.legend(fontsize="x-small", title=title, title_fontsize="x-small", ncol=3,
                  loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("frequency of the dominant mode |Im σ| [rad/s]")
    ax.set_title(_title(result, plane, "frequency"))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    return ax


def _shown_values(pm, quantity):
    """The map's values with the points that are neutral within their error set to 0.

    A neutral root's abscissa is rounding (+-1e-7 around a yaw without stiffness); drawn as
    it is, it paints red and blue islands on an all-neutral map.
    """
    values = np.array(getattr(pm, quantity), dtype=float)
    values[pm.stability == "neutral"] = 0.0
    values[pm.status == "failed"] = np.nan
    return values


_MISSING = dict(facecolor="0.82", hatch="///", edgecolor="0.45")  # points without a result


def plot_stability_map(result, plane, ax=None, quantity="spectral_abscissa"):
    """Filled contours of the spectral abscissa (or damping ratio) with the neutral boundary.

    Over the first two parameters of the sweep. Points neutral within their error are drawn
    as exactly neutral (white, the centre of the colour scale); the neutral boundary (the
    zero contour) is drawn bold and named in the legend; points without a result are
    hatched grey, also in the legend, so white means neutral only. A sweep of one parameter
    gives a curve with the zero line and the missing points marked.

    Parameters
    ----------
    result : SweepResult
    plane : str
    ax : matplotlib.axes.Axes, optional
    quantity : {"spectral_abscissa", "damping_ratio"}

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax = _new_axes(1)[0] if ax is None else ax
    pm = result[plane]
    values = _shown_values(pm, quantity)
    label = {"spectral_abscissa": "spectral abscissa [1/s]",
             "damping_ratio": "damping ratio ζ"}[quantity]
    x, xlabel = _display(result, 0)
    failed = pm.status == "failed"
    title = _title(result, plane, "stability")
    if len(result.coords) < 2 or min(result.shape[:2]) < 2:
        flat = values.reshape(len(x), -1)[:, 0]
        missing = failed.reshape(len(x), -1)[:, 0]
        ax.plot(x, flat, "-o", ms=3)
        ax.axhline(0.0, color="k", lw=1.5)
        if missing.any():
            ax.plot(x[missing], np.full(missing.sum(), 0.03), "x", color="C3",
                    transform=ax.get_xaxis_transform(),
                    label="no result (see the reasons)")
            ax.legend(fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, -0.14),
                      frameon=False)
        ax.set(xlabel=xlabel, ylabel=label, title=title)
        return ax
    y, ylabel = _display(result, 1)
    grid = values.reshape(len(x), len(y), -1)[:, :, 0].T
    bad = failed.reshape(len(x), len(y), -1)[:, :, 0].T
    handles = []
    finite = grid[np.isfinite(grid)]
    if finite.size and not finite.any():  # all neutral: one white field, no colour scale
        ax.contourf(x, y, np.where(np.isfinite(grid), 0.0, np.nan), levels=[-1.0, 1.0],
                    colors=["white"])
        handles.append(Patch(facecolor="white", edgecolor="0.5",
                             label="neutral within the roots' errors"))
    elif finite.size:
        sign = 1.0 if quantity == "spectral_abscissa" else -1.0  # positive = unstable side
        lo, hi = float(finite.min()), float(finite.max())
        span = max(abs(lo), abs(hi), 1e-12)
        norm = TwoSlopeNorm(0.0, vmin=min(lo, -1e-3 * span), vmax=max(hi, 1e-3 * span))
        cs = ax.contourf(x, y, grid, levels=21, cmap="RdBu_r" if sign > 0 else "RdBu",
                         norm=norm)
        ax.figure.colorbar(cs, ax=ax, label=label)
        if lo < 0.0 < hi:
            ax.contour(x, y, grid, levels=[0.0], colors="k", linewidths=2.5)
            handles.append(Line2D([], [], color="k", lw=2.5, label="neutral boundary"))
    # what the contours leave unpainted has no result: hatched grey, never white
    ax.patch.set(facecolor=_MISSING["facecolor"], hatch=_MISSING["hatch"],
                 edgecolor=_MISSING["edgecolor"])
    if bad.any():
        handles.append(Patch(**_MISSING, label="no result (see the reasons)"))
    if handles:
        ax.legend(handles=handles, fontsize="x-small", loc="upper center",
                  bbox_to_anchor=(0.5, -0.14), ncol=len(handles), frameon=False)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    return ax
