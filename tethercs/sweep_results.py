"""Sweep results and their files: what :func:`tethercs.sweep` returns, saves and reads back.

This module owns :class:`SweepResult` (labelled arrays over the grid: coordinates, each plane's
:class:`PlaneMap`, the equilibrium variables, the options), its files (``.npz`` without
pickle, ``.nc`` through xarray, ``.csv`` text: the ``tethercs-sweep-2`` format, which reads
``tethercs-sweep-1`` too) and :func:`load_sweep`. The sweep engine is :mod:`tethercs.sweep`
(where these names stay importable); the figures are :mod:`tethercs.mapplot`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .display import Table, rich_display
from .errors import CaseError
from .mapplot import _new_axes, plot_frequency_map, plot_mode_map, plot_stability_map

__all__ = ["SweepResult", "PlaneMap", "load_sweep", "SAVE_FORMATS"]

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
# a free system's steady flight (lower_end.kind = "free": no anchor, no trim in a wind)
_FREE_EQUILIBRIUM_FIELDS = (
    ("tension_top", "N", "cable tension at the top body"),
    ("tension_bottom", "N", "cable tension at the lower body"),
    ("stream_speed", "m/s", "terminal speed: the stream relative to the system"),
    ("path_angle", "rad", "flight-path angle above the horizontal"),
    ("altitude_top", "m", "altitude of the top of the cable"),
    ("altitude_bottom", "m", "altitude of the lower body"),
)
_PLANE_FIELDS = ("root", "asymptote", "error", "segments", "certified", "method", "status",
                 "reason")
_FORMAT = "tethercs-sweep-2"  # 2: text options (the in-plane model)
_FORMATS = ("tethercs-sweep-1", _FORMAT)  # readable; version 1 maps are all the paper's theory
_PAPER = "delaurier"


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
    modes : dict
        Named modes followed beside the dominant root: name -> root [rad/s] at each point
        (upper half-plane; NaN where it was not found). A free system's sweep has
        ``"pendulum"``, the two bodies swinging against each other.

    A free system's (``lower_end.kind = "free"``) ``asymptote`` is NaN: its cable modes'
    decay tends to 0 with their frequency, and its verdict reads the dominant root of the
    motions (the rigid-body position root left out), as :class:`tethercs.roots.FreeRootSet`.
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
    modes: dict = field(default_factory=dict)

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

    def mode_damping_ratio(self, name):
        """-Re sigma / |sigma| of a named mode (see :attr:`modes`) over the grid."""
        if name not in self.modes:
            raise CaseError("mode", name, "one of the sweep's modes: " + (
                ", ".join(self.modes) or "none (a free system's sweep has 'pendulum')"))
        root = self.modes[name]
        with np.errstate(divide="ignore", invalid="ignore"):
            return -root.real / np.abs(root)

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
        ``_reason`` (see :class:`PlaneMap`). A free system's sweep has the steady flight
        instead (``tension_top``, ``tension_bottom`` [N], ``stream_speed`` [m/s],
        ``path_angle`` [rad], ``altitude_top``, ``altitude_bottom`` [m]) and each named mode
        (``<plane>_pendulum``).
    display_units : str
        "SI" or "US": the units of the plots.
    options : dict
        The sweep's options: ``certify_every`` (cadence), ``tolerance``, ``chunk_lines``
        (lines per chunk), ``in_plane`` (the longitudinal plane's cable theory),
        ``lower_end`` ("anchor" or "free") and ``modes`` (the named modes, comma-separated).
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
    def is_free(self):
        """True for a sweep of a free system (``lower_end.kind = "free"``)."""
        return self.options.get("lower_end") == "free"

    @property
    def mode_names(self):
        """The named modes followed beside the dominant roots (see :attr:`PlaneMap.modes`)."""
        text = str(self.options.get("modes", ""))
        return tuple(text.split(",")) if text else ()

    @property
    def in_plane(self):
        """The longitudinal plane's cable theory: "delaurier" (the paper's first-order
        theory) or "coupled" (curvature-coupled); the lateral plane is always the paper's."""
        return str(self.options.get("in_plane", _PAPER))

    def theory(self, plane):
        """The cable theory of one plane (a :class:`tethercs.theories.CableTheory`)."""
        from .theories import theory_for

        return theory_for(None, plane, self.in_plane)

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
                        tolerance=float(self.options.get("tolerance", 1e-8)),
                        modes={m: self.data[f"{plane}_{m}"] for m in self.mode_names})

    @property
    def longitudinal(self):
        return self["longitudinal"]

    @property
    def lateral(self):
        return self["lateral"]

    def equilibrium(self, name):
        """One equilibrium variable over the grid (see ``data``)."""
        names = [n for n, _, _ in equilibrium_fields(self.is_free)]
        if name not in names:
            raise CaseError("name", name, "one of " + ", ".join(names))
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
                f" {'a free system' if self.is_free else 'in-plane ' + self.in_plane};"
                f" {counts['ok']} ok, {counts['uncertified']} "
                f"uncertified, {counts['failed']} failed")

    def _table(self):
        rows = [(p, u, f"{c.min():.6g} to {c.max():.6g}" if len(c) else "", str(len(c)))
                for p, u, c in zip(self.parameters, self.units, self.coords)]
        notes = [f"{plane}: {self[plane]._summary().split(': ', 1)[1]}"
                 for plane in self.planes]
        notes += [f"{n} points {s}" for s in _STATUSES
                  if (n := int(np.sum(self.status == s))) and s != "ok"]
        model = "a free system" if self.is_free else f"in-plane {self.in_plane}"
        return Table(f"Sweep of {self.name or 'the case'} ({model})",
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
                        for k, u, _ in equilibrium_fields(self.is_free) if k in self.data})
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
            for mode, root in pm.modes.items():
                columns.update({f"{plane} {mode} real [1/s]": root.real,
                                f"{plane} {mode} imag [rad/s]": root.imag,
                                f"{plane} {mode} damping ratio": pm.mode_damping_ratio(mode)})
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
        kind : {"stability", "frequency"} or a mode's name
            "frequency": the dominant frequency against the first parameter, one line per
            value of the second; "stability": filled contours of ``quantity`` over the first
            two parameters with its zero contour (the neutral boundary) drawn bold, or a curve
            for a one-parameter sweep; a named mode (``"pendulum"`` of a free system, see
            :attr:`mode_names`): its damping ratio and frequency against the first
            parameter, one line per value of the second.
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
        if kind not in ("stability", "frequency") + self.mode_names:
            raise CaseError("kind", kind, "'stability', 'frequency'" + "".join(
                f" or {m!r}" for m in self.mode_names))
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
            elif kind in self.mode_names:
                plot_mode_map(self, p, kind, ax=a, lines=lines)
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
        from .mapplot import plot_equilibrium_map

        units = {n: u for n, u, _ in equilibrium_fields(self.is_free)}
        return plot_equilibrium_map(self, name=name, lines=lines, ax=ax,
                                    unit=units.get(name, ""))


SAVE_FORMATS = (".npz", ".nc", ".csv")


def equilibrium_fields(free):
    """(name, SI unit, meaning) of the equilibrium variables a sweep records: an anchored
    system's, or a free system's steady flight."""
    return _FREE_EQUILIBRIUM_FIELDS if free else _EQUILIBRIUM_FIELDS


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
