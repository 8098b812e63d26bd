"""A free system's points in a sweep (:func:`tethercs.sweep` with ``lower_end.kind = "free"``).

The sweep engine (:mod:`tethercs.sweep`) holds the kind of its system's points behind one
interface (:class:`tethercs.sweep.AnchoredPoints`); this is the free system's: its steady
flight (:func:`tethercs.free_statics.free_equilibrium`), its linear model, the free end
condition of its chain and its certified roots (:func:`tethercs.roots.free_roots`, the
position root left out of the dominant root and the verdict). The same continuation,
certification, chunks and files as an anchored system's map follow.

Beside the dominant root each plane follows the **pendulum mode**, the two bodies swinging
against each other: at each point, Newton's method on the exact function from the swing of
the two bodies on a massless string (:func:`pendulum_seed`, an eigenvalue of
:func:`tethercs.free_linear.massless_eigenvalues`; :func:`pendulum_root`). It is
the mode that spoils a payload's pointing; a map of its damping over the line's length or the
payload's mass is what a flight-train designer reads.
"""

from __future__ import annotations

import numpy as np

from .errors import TethercsError
from .free_exact import FreeCharacteristicFunction, free_region
from .free_linear import free_linearize, massless_eigenvalues, pendulum_rate
from .free_statics import free_equilibrium
from .sweep_results import _FREE_EQUILIBRIUM_FIELDS
from .theories.base import FunctionBatch

__all__ = ["FreePoints", "FREE_POINTS", "pendulum_seed", "pendulum_root"]


def pendulum_seed(plane_model):
    """The pendulum mode of the two bodies on a massless string [rad/s]: its eigenvalue
    (upper half-plane or real, the position root left out) whose modulus is nearest, in
    ratio, the undamped swing ``sqrt(k (1/m1 + 1/m2))``. A pendulum that the drags overdamp
    (a light drogue) is a pair of real roots whose product is about the swing's square: one
    of them is picked; the drag-damped translation, far slower, is not."""
    rate = pendulum_rate(plane_model)
    guess = massless_eigenvalues(plane_model)
    guess = guess[np.isfinite(guess) & (guess.imag >= 0) & (np.abs(guess) > 1e-9 * rate)]
    if not guess.size:
        return 1j * rate
    return complex(guess[np.argmin(np.abs(np.log(np.abs(guess) / rate)))])


def pendulum_root(function, plane_model, iterations=40, step=1e-12):
    """The pendulum mode's root [rad/s] (upper half-plane or real): Newton's method on a
    plane's exact characteristic ``function`` from :func:`pendulum_seed`, to a relative
    ``step``; None where it does not converge."""
    z = pendulum_seed(plane_model)
    for _ in range(iterations):
        dz = 1.0 / function.log_derivative_at(z)
        if not np.isfinite(dz):
            return None
        z -= dz
        if abs(dz) <= step * abs(z):
            return complex(z.real, abs(z.imag))
    return None


class _FreeTheory:
    """The free system's chain for the sweep's Newton steps: each point's own
    :class:`~tethercs.free_exact.FreeCharacteristicFunction` (the lower body's end condition
    at the chain's start), evaluated row by row."""

    @staticmethod
    def function(plane_model, segments, order, convergence=None, time_scale=None):
        return FreeCharacteristicFunction(plane_model, segments, order, convergence,
                                          time_scale)

    def batch(self, plane_models, segments, order):
        return FunctionBatch(self, plane_models, segments, order)

    @staticmethod
    def search_region(region, roots):
        return region


class FreePoints:
    """A free system's points in a sweep (the interface of
    :class:`tethercs.sweep.AnchoredPoints`)."""

    lower_end = "free"
    fields = _FREE_EQUILIBRIUM_FIELDS
    modes = ("pendulum",)
    # every point is searched (cadence 1): the position root, which continuation does not
    # follow, would fail a count of the continued roots anyway
    counted_checks = False
    _theory = _FreeTheory()

    @staticmethod
    def equilibria(systems):
        """Each system's steady flight, or the error saying why it has none."""
        out = []
        for system in systems:
            try:
                out.append(free_equilibrium(system))
            except (TethercsError, ArithmeticError, ValueError) as exc:
                out.append(exc)
        return out

    @staticmethod
    def linearize(eq):
        return free_linearize(eq)

    def theory(self, system, plane):
        """One theory for both planes: the line is straight along the stream, where the
        paper's and the coupled theory agree."""
        return self._theory

    @staticmethod
    def roots(lin, plane, region, tolerance):
        from .roots import free_roots

        return free_roots(lin, plane, region, tolerance=tolerance)

    @staticmethod
    def check_region(theory, plane_model, root):
        """The default region of a free plane (:func:`tethercs.free_exact.free_region`)."""
        return free_region(FreeCharacteristicFunction(plane_model, 1, 2))

    @staticmethod
    def asymptote(plane_model):
        """NaN: the axial stream's chain tends to the axis (decay -> 0 with the frequency),
        left out of the verdict as by :class:`tethercs.roots.FreeRootSet`."""
        return np.nan

    @staticmethod
    def cadence(points):
        """1: every point certified. The cable modes' decay tends to 0 with their frequency
        (an axial stream does not damp the line), so the dominant root is the highest cable
        mode in the point's region, and a longer line brings a new one into it between
        points, where continuation cannot see it."""
        return 1

    @staticmethod
    def mode_root(plane_model, mode, segments, order):
        """A named mode's root (``"pendulum"``) on the exact function of ``segments``
        sections (:func:`pendulum_root`); NaN where Newton's method does not converge."""
        root = pendulum_root(FreeCharacteristicFunction(plane_model, segments, order),
                             plane_model)
        return complex(np.nan, np.nan) if root is None else root


FREE_POINTS = FreePoints()
