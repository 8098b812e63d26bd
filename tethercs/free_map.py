"""Deprecated: :func:`free_map`, a free system's pendulum mode over a grid; use
:func:`tethercs.sweep`, which takes a free system and follows its pendulum mode
(``result[plane].modes["pendulum"]``) through the same machinery as an anchored map."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import CaseError
from .lower_end import is_free
from .sweep import sweep
from .validation import check_plane

__all__ = ["FreeMap", "free_map"]


@dataclass(frozen=True, eq=False)
class FreeMap:
    """Deprecated: the pendulum mode of a free system over a grid (:func:`free_map`), a view
    of the :class:`~tethercs.sweep_results.SweepResult` in :attr:`result`.

    Attributes
    ----------
    parameters : tuple of str
    values : tuple of ndarray
    plane : str
    roots : complex ndarray
        The pendulum root at each grid point [rad/s] (upper half-plane).
    certified : bool ndarray
    result : SweepResult
    """

    parameters: tuple
    values: tuple
    plane: str
    roots: np.ndarray
    certified: np.ndarray
    result: object = field(repr=False)

    @property
    def frequency(self):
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
        return self.result.plot("pendulum", self.plane, ax=ax)


def free_map(sys, parameters, plane="longitudinal"):
    """Deprecated alias of ``tc.sweep(sys, parameters, planes=[plane])`` for a free system,
    its pendulum mode as a :class:`FreeMap`.

    Parameters
    ----------
    sys : TetheredSystem
        With ``lower_end.kind = "free"``.
    parameters : dict
        Field path -> values (one or two paths).
    plane : {"longitudinal", "lateral"}

    Returns
    -------
    FreeMap
    """
    warnings.warn("tethercs.free_map is deprecated: tethercs.sweep takes a free system (its "
                  "pendulum mode in result[plane].modes['pendulum'])", DeprecationWarning,
                  stacklevel=2)
    check_plane(plane)
    if not is_free(sys):
        raise CaseError("lower_end.kind", "anchor", "'free' for a free system's map (an "
                        "anchored system's: tc.sweep, tc.stability_map)")
    result = sweep(sys, parameters, planes=(plane,), progress=False)
    pm = result[plane]
    return FreeMap(result.parameters, result.coords, plane, pm.modes["pendulum"],
                   pm.certified, result)
