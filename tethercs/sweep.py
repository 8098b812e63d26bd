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
  tracked one between checks), on the part of the region to the right of the tracked root:
  where the argument principle on its boundary counts exactly the roots continued into it
  (and the tracked root stays put on twice the sections), they are all its roots and the
  tracked one is the rightmost, the certificate a search would give; otherwise a certified
  search of that part confirms it or hands over to the root that overtook it;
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

This module owns the engine; the results and their files are :mod:`tethercs.sweep_results`,
their figures :mod:`tethercs.mapplot` (the names stay importable from here).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError, TethercsError
from .free_sweep import FREE_POINTS
from .exact import check_in_plane, check_planes
from .theories import PAPER, theory_for
from .theories.coupled import CoupledBatch
from .theories.paper import PaperBatch
from .validation import field_path
from .model import PLANES, TetheredSystem
from .mapplot import plot_frequency_map, plot_stability_map  # noqa: F401 (their old home)
from .sweep_results import (_EQUILIBRIUM_FIELDS, _STATUSES, SAVE_FORMATS, PlaneMap,  # noqa: F401
                            SweepResult, load_sweep)
from .lower_end import is_free

__all__ = ["sweep", "stability_map", "SweepResult", "PlaneMap", "load_sweep"]

CERTIFY_EVERY = 25  # longest default cadence of certified searches along a line
_TARGET_CHUNKS = 6  # a grid is cut into about this many chunks (tasks)
_JUMP = 0.5  # relative move of a tracked root beyond which continuation is in doubt
_MIRROR = 0.75  # fraction of the distance to the mirror image beyond which it is in doubt
_NEWTON_ITERATIONS = 40
_NEWTON_STEP = 1e-7  # relative Newton step at which a root is converged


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
    if is_free(sys):
        raise CaseError("environment.wind_speed", wind_speed, "no wind map for a free system "
                        "(lower_end.kind = 'free': its force balance finds the stream); map "
                        "its fields with tc.sweep, e.g. {'cable.length': [...], "
                        "'lower_end.body.mass': [...]}")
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
        The base case: anchored, or free (``lower_end.kind = "free"``: its steady flight,
        the free end condition and its certified roots, the position root left out of the
        dominant root and the verdict, and the pendulum mode in ``PlaneMap.modes``).
    parameters : dict
        Dotted field path -> values, e.g. ``{"environment.wind_speed": [5, 10, 15],
        "cable.length": ["2000 ft", "4000 ft"]}`` or, for a free system,
        ``{"cable.length": [40, 80, 120], "lower_end.body.mass": ["1 t", "2 t"]}``; values
        in SI or strings with units. The grid is their outer product, in this order; lines of
        continuation run along the first.
    planes : sequence of {"longitudinal", "lateral"}
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the chunks; serial in this process when None.
    progress : bool
        Show a progress bar (tqdm) over the points.
    certify_every : int, optional
        Cadence of the certified searches along a line (see the module notes); 1 certifies
        every point. Default: a quarter of the points of a line, from 4 to 25; 1 for a free
        system (see :class:`tethercs.free_sweep.FreePoints`).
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
    kind = points_for(sys)
    planes = check_planes(planes)
    if certify_every is not None:
        certify_every = _check_count("certify_every", certify_every)
    tolerance = _check_tolerance(sys, tolerance)
    base = _with_in_plane(_fresh(sys), in_plane)
    paths, units, coords = _grid_coordinates(base, parameters)
    if certify_every is None:
        certify_every = kind.cadence(len(coords[0]))
    shape = tuple(len(c) for c in coords)
    lines = _lines(shape)
    ends = np.cumsum(_chunk_sizes(len(lines), chunk_lines))
    tasks = [_ChunkTask(base, paths, coords, lines[i:j], planes, certify_every, tolerance)
             for i, j in zip(np.concatenate([[0], ends[:-1]]), ends)]
    data, seconds = _empty_data(shape, planes, kind), {}
    for task, result in _execute(tasks, executor, progress, int(np.prod(shape))):
        _store(data, task.lines, result, seconds)
    return SweepResult(name=sys.name, parameters=paths, units=units, coords=coords,
                       planes=planes, data=data, display_units=sys.display_units,
                       options=dict(certify_every=certify_every, tolerance=tolerance,
                                    chunk_lines=len(tasks[0].lines),
                                    in_plane=base.analysis.in_plane,
                                    lower_end=kind.lower_end, modes=",".join(kind.modes)),
                       seconds=seconds)


# ---------------------------------------------------------------------------------------------
# The kinds of system a sweep solves
# ---------------------------------------------------------------------------------------------

class AnchoredPoints:
    """An anchored system's points in a sweep: its statics (solved as a batch), linear model,
    cable theories and certified roots. A free system's are
    :class:`tethercs.free_sweep.FreePoints` (the same interface)."""

    lower_end = "anchor"
    fields = _EQUILIBRIUM_FIELDS  # the equilibrium variables recorded
    modes = ()  # named modes followed beside the dominant roots
    counted_checks = True  # a cadence check may certify the continued roots by their count

    @staticmethod
    def equilibria(systems):
        from .equilibrium import solve_equilibria

        return solve_equilibria(systems)

    @staticmethod
    def linearize(eq):
        from .linear import linearize

        return linearize(eq)

    @staticmethod
    def theory(system, plane):
        return theory_for(system, plane)

    @staticmethod
    def roots(lin, plane, region, tolerance):
        from .roots import certified_roots

        return certified_roots(lin, plane, region=region, tolerance=tolerance,
                               judge_cover=False)

    @staticmethod
    def check_region(theory, plane_model, root):
        """The region a check right of ``root`` searches part of: the default one (sized
        from the paper's body modes), widened by the theory where its roots may lie beyond."""
        from .roots import default_region

        return theory.search_region(default_region(plane_model), [root])

    @staticmethod
    def asymptote(plane_model):
        return plane_model.cable.asymptote

    @staticmethod
    def cadence(points):
        """The default cadence of certified checks on a line of ``points`` points."""
        return default_cadence(points)


ANCHORED_POINTS = AnchoredPoints()


def points_for(system):
    """The kind of points a system's sweep solves: anchored, or free (no anchor)."""
    return FREE_POINTS if is_free(system) else ANCHORED_POINTS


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


def _chunk_sizes(n_lines, chunk_lines):
    """The number of lines of each chunk, in the order the chunks are submitted.

    ``chunk_lines`` lines each when given. By default about :data:`_TARGET_CHUNKS` chunks
    whose sizes fall in proportion 6:5:4:3:2:1 (guided self-scheduling): the large chunks
    keep the batches large, and the short ones at the end go to the processes that finish
    first, so that the processes end together whatever the points cost (a 50-line map's
    chunks of 9 lines left a process idle for 1.3 s, a twelfth of the run, on two
    processes). The sizes depend on the grid only.
    """
    if chunk_lines is not None:
        size = _check_count("chunk_lines", chunk_lines)
        return [min(size, n_lines - i) for i in range(0, n_lines, size)]
    weights = np.arange(_TARGET_CHUNKS, 0, -1)
    ends = np.round(np.cumsum(weights) / weights.sum() * n_lines).astype(int)
    sizes = np.diff(np.concatenate([[0], ends]))
    return sorted((int(n) for n in sizes if n > 0), reverse=True)  # rounding may swap two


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


def _empty_data(shape, planes, kind):
    data = {"status": np.full(shape, "failed", dtype="<U11"),
            "reason": np.full(shape, "not computed", dtype=object)}
    for name, _, _ in kind.fields:
        data[name] = np.full(shape, np.nan)
    for plane in planes:
        for mode in kind.modes:
            data[f"{plane}_{mode}"] = np.full(shape, complex(np.nan, np.nan))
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
        self.kind = points_for(task.system)
        self.out = _empty_data((self.n_lines, self.n_steps), task.planes, self.kind)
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
                for mode in self.kind.modes:
                    self._follow_mode(plane, step, models, mode)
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
        systems, errors = [], {}
        for k in range(self.n_lines):
            for step in range(self.n_steps):
                try:
                    systems.append(self._point_system(k, step))
                except _POINT_ERRORS as exc:
                    errors[(k, step)] = exc
                    systems.append(None)
        solved = iter(self.kind.equilibria([s for s in systems if s is not None]))
        results = [next(solved) if s is not None else None for s in systems]
        return {(k, step): errors.get((k, step), results[k * self.n_steps + step])
                for k in range(self.n_lines) for step in range(self.n_steps)}

    def _linear_model(self, k, step):
        """The linear model of point (k, step), or None with the reason recorded."""
        eq = self.equilibria.pop((k, step))
        try:
            if isinstance(eq, Exception):
                raise eq
            lin = self._timed("linear model", self.kind.linearize, eq)
        except _POINT_ERRORS as exc:
            self.out["reason"][k, step] = _reason(exc)
            for plane in self.task.planes:
                self.tracks[plane][k].reset()
                self._fail(plane, k, step, _reason(exc))
            return None
        for name, _, _ in self.kind.fields:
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
        continued = len(roots) == len(track.roots)
        method, certified = "continuation", False
        if track.since_check >= self.task.certify_every or tied:
            counted = (None if tied or track.cluster is not None or not
                       self.kind.counted_checks else self._counted(plane, lin, roots, segments))
            if counted is None:  # the certified search of the strip decides
                if not self._check(plane, step, k, lin, roots, x):
                    doubtful.append(k)
                return
            (segments, roots[0]), method, certified = counted, "checked", True
            track.since_check = 0
        self._record(plane, k, step, lin, roots[0], segments, method, certified=certified,
                     error=error)
        track.accept(x, roots, segments, continued, previous=old_roots[origin])

    def _counted(self, plane, lin, roots, segments):
        """The cadence check without a search: (sections, dominant root) where the continued
        roots are certified as a search certifies its roots, else None.

        The argument principle on the boundary of the check's strip (:meth:`_strip`) must
        count exactly the continued roots inside it (so there is no other there, and the
        rightmost of them is the dominant root: the search's certificate, the count equal
        to the roots found), and the root must move by less than the tolerance on twice the
        sections (the accuracy loop's test; where it moves by more than a sixteenth of it,
        the line goes on with the doubled sections). Where either fails the certified search
        of the strip decides: it hands over to a root that overtook, or chooses the sections
        again.
        """
        from .roots import winding_number

        root, pm = roots[0], lin.plane(plane)
        strip = self._strip(plane, lin, root)
        if strip is None:
            return None
        known = _distinct(np.concatenate([roots, roots.conjugate()]))
        x0, x1, y0, y1 = strip
        inside = ((known.real > x0) & (known.real < x1) & (known.imag > y0)
                  & (known.imag < y1))
        theory, order = self._in_plane(plane), self._order(lin)
        f = _function(pm, segments, order, theory)
        count = self._timed("certified search", lambda: winding_number(f, strip)[0])
        if count != int(inside.sum()):
            return None
        refined, ok = self._timed("certified search", _track_batch, [pm], 2 * segments, order,
                                  np.array([root]), theory)
        change = abs(refined[0] - root) / (self.task.tolerance * max(abs(root), _pendulum(pm)))
        if not ok[0] or change > 1.0:
            return None
        # the error on the sections is about the change (16/15 of it at the fourth order)
        return (segments, root) if change <= 1.0 / 16.0 else (2 * segments, refined[0])

    def _strip(self, plane, lin, root):
        """The part of the check region right of ``root`` (less a margin of 0.3 |root|) that
        a check certifies, or None where the root is not inside the region."""
        region = self._check_region(plane, lin, root)
        left = root.real - max(0.3 * abs(root), 1e-9)
        if not (region[0] < left and root.real < region[1] and abs(root.imag) < region[3]):
            return None
        return (left, region[1], -0.0131 * abs(root), region[3])

    @staticmethod
    def _order(lin):
        return lin.equilibrium.system.analysis.order

    def _follow_mode(self, plane, step, models, mode):
        """A named mode at each line's point (:meth:`~tethercs.free_sweep.FreePoints.
        mode_root`), on the sections of the line's last certified search."""
        for k, lin in enumerate(models):
            segments = self.tracks[plane][k].segments
            if lin is not None and segments:
                self.out[f"{plane}_{mode}"][k, step] = self._timed(
                    "continuation", self.kind.mode_root, lin.plane(plane), mode, segments,
                    self._order(lin))

    def _in_plane(self, plane):
        """The cable theory of a plane (:func:`tethercs.theories.theory_for`)."""
        return self.kind.theory(self.task.system, plane)

    def _check_region(self, plane, lin, root):
        """The region whose part right of ``root`` a cadence check searches.

        The default region is sized from the paper's body modes; the coupled model's roots
        can lie beyond it (:func:`tethercs.roots` then widens its region to hold the roots the
        paper's seeds converge to), so for it the region is widened around the tracked root
        by the same margins.
        """
        return self.kind.check_region(self._in_plane(plane), lin.plane(plane), root)

    def _check(self, plane, step, k, lin, candidates, x):
        """Certified search right of the tracked root; False when a full search is needed."""
        root = candidates[0]
        strip = self._strip(plane, lin, root)
        if strip is None:
            return False
        left = strip[0]
        rs = self._roots(plane, step, k, lin, strip)
        ranked = _ranked_rootset(rs) if rs is not None else ()
        if rs is None or not rs.certified or not len(ranked):
            return False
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
        if not len(_ranked_rootset(rs)):
            self._fail(plane, k, step, "no characteristic root in the region searched "
                       f"{tuple(round(v, 6) for v in rs.region)} rad/s")
            return
        self._accept_search(plane, step, k, lin, rs, x, "search")

    def _roots(self, plane, step, k, lin, region):
        try:
            return self._timed("certified search", self.kind.roots, lin, plane, region,
                               self.task.tolerance)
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
        out[f"{plane}_asymptote"][k, step] = self._timed("linear model", self.kind.asymptote,
                                                         pm)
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
    then the others by decreasing real part. A free system's rigid-body root (its position,
    exactly 0) is no candidate: the dominant root is the motions'."""
    motion = rs.roots if rs.rigid_body is None else rs.roots[~np.asarray(rs.rigid_body, bool)]
    upper = motion[motion.imag >= 0]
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
