"""Maps of a free system's pendulum mode over its fields (line length, payload mass, ...).

At each point of a grid of case fields (any dotted path :meth:`TetheredSystem.replace`
takes) the certified roots of one horizontal plane are found and the **pendulum mode** picked:
the root nearest the two bodies' swing on a massless string (the complex eigenvalue of
:func:`tethercs.free_linear.massless_eigenvalues` nearest ``i sqrt(k (1/m1 + 1/m2))``). The
map's best point (the largest damping ratio) is the line length, or the payload mass, that
best damps the payload's swing over the grid.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError
from .free_linear import free_linearize, massless_eigenvalues, pendulum_rate
from .roots import free_roots
from .validation import check_plane

__all__ = ["FreeMap", "free_map"]

_MAX_POINTS = 400  # certified searches one map runs (a work bound)


@dataclass(frozen=True, eq=False)
class FreeMap:
    """The pendulum mode of a free system over a grid (:func:`free_map`).

    Attributes
    ----------
    parameters : tuple of str
        The field paths, one per axis.
    values : tuple of ndarray
        Each axis's values (SI).
    plane : str
    roots : complex ndarray
        The pendulum root at each grid point [rad/s] (upper half-plane), shape of the grid.
    certified : bool ndarray
        Whether each point's root set was certified complete.
    """

    parameters: tuple
    values: tuple
    plane: str
    roots: np.ndarray
    certified: np.ndarray
    system: object = field(repr=False)

    @property
    def frequency(self):
        """Damped frequency of the pendulum mode [rad/s]."""
        return self.roots.imag

    @property
    def damping_ratio(self):
        return -self.roots.real / np.abs(self.roots)

    def best(self):
        """The grid point with the largest damping ratio: ({path: value}, root)."""
        index = np.unravel_index(int(np.argmax(self.damping_ratio)), self.roots.shape)
        return ({p: float(v[i]) for p, v, i in zip(self.parameters, self.values, index)},
                complex(self.roots[index]))

    def plot(self, ax=None):
        """The damping ratio against the first parameter, one line per value of the second;
        see :func:`tethercs.mapplot.plot_free_map`."""
        from .mapplot import plot_free_map

        return plot_free_map(self, ax=ax)


def free_map(sys, parameters, plane="longitudinal"):
    """The pendulum mode of a free system over a grid of its fields.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"``.
    parameters : dict
        Field path -> values (numbers in SI or strings with units), e.g.
        ``{"cable.length": [40, 80, 120], "lower_end.body.mass": ["1 t", "2 t"]}``; one or
        two paths.
    plane : {"longitudinal", "lateral"}

    Returns
    -------
    FreeMap

    Examples
    --------
    >>> import tethercs as tc
    >>> m = tc.free_map(tc.load_case("balloon_flight_train"), {"cable.length": [60, 100]})
    >>> m.roots.shape
    (2,)
    """
    check_plane(plane)
    if not getattr(sys, "is_free", False):
        raise CaseError("lower_end.kind", "anchor", "'free' for a free system's map (an "
                        "anchored system's: tc.sweep, tc.stability_map)")
    if not isinstance(parameters, dict) or not 1 <= len(parameters) <= 2:
        raise CaseError("parameters", parameters, "a dict of one or two field paths to lists "
                        "of values, e.g. {'cable.length': [40, 80, 120]}")
    paths = tuple(parameters)
    grids = [list(np.atleast_1d(np.asarray(parameters[p], dtype=object))) for p in paths]
    shape = tuple(len(g) for g in grids)
    if int(np.prod(shape)) > _MAX_POINTS:
        raise CaseError("parameters", f"{int(np.prod(shape))} points",
                        f"at most {_MAX_POINTS} grid points (each a certified root search)")
    roots = np.empty(shape, complex)
    certified = np.empty(shape, bool)
    values = [np.empty(n) for n in shape]
    for index in itertools.product(*(range(n) for n in shape)):
        point = sys.replace({p: g[i] for p, g, i in zip(paths, grids, index)})
        for axis, (p, i) in enumerate(zip(paths, index)):
            values[axis][i] = _field(point, p)
        rs = free_roots(point, plane)
        roots[index], certified[index] = _pendulum(point, plane, rs.roots), rs.certified
    return FreeMap(paths, tuple(values), plane, roots, certified, sys)


def _field(system, path):
    obj = system
    for name in path.split("."):
        obj = getattr(obj, name)
    return float(obj)


def _pendulum(system, plane, roots):
    """The root nearest the two bodies' swing on a massless string."""
    pm = free_linearize(system).plane(plane)
    guess = massless_eigenvalues(pm)
    guess = guess[np.isfinite(guess) & (guess.imag > 0)]
    target = 1j * pendulum_rate(pm)
    if guess.size:
        target = guess[np.argmin(np.abs(guess - target))]
    upper = roots[roots.imag > 0]
    return complex(upper[np.argmin(np.abs(upper - target))]) if upper.size else complex("nan")
