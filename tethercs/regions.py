"""The sizing of search regions and the Newton polish it uses, below the theories.

A theory widens the default region where its roots may lie beyond it
(:meth:`tethercs.theories.CableTheory.search_region`, ``covering_region``): around given points
(:func:`widened_region`) or around the roots the paper's body modes seed
(:func:`paper_seeded_region`). The root finder (:mod:`tethercs.roots`) uses the same Newton
iteration (:func:`_newton`) and names these functions as before.
"""

from __future__ import annotations

import numpy as np

from .exact import CharacteristicFunction, physical_scales

__all__ = ["widened_region", "paper_seeded_region"]

_NEWTON_ITERATIONS = 60


def widened_region(region, points):
    """``region`` widened to hold ``points`` with a margin of about 30 % (the factors are
    irregular so that a widened edge does not fall on a root by construction)."""
    points = np.asarray(points, dtype=complex)
    re_min, re_max, im_min, im_max = region
    right = max(re_max, 1.3091 * float(points.real.max()))
    left = min(re_min, 1.3137 * float(points.real.min()))
    top = max(im_max, 1.3073 * float(np.abs(points.imag).max()))
    return (left, right, -top, top)


def paper_seeded_region(f, region):
    """``region`` widened to hold the roots of ``f`` that the paper's body modes seed.

    The seeds are the body's modes on a massless string (the default region's own sizing),
    polished by Newton's method on the paper's function on ``f``'s sections, then on ``f``:
    a few dozen evaluations instead of a certified search of the paper's theory. Only body
    modes need the margin: the cable modes stay near the chain of the paper's, left of the
    axis.
    """
    seeds = physical_scales(f.model)["body"]
    seeds = seeds[np.isfinite(seeds) & (seeds.imag >= 0)]
    if not seeds.size:
        return region
    scale = f.scales["pendulum"]
    paper = CharacteristicFunction(f.model, f.segments, f.order)  # the paper's theory
    z, _ = _newton(paper, seeds, scale)
    z, steps = _newton(f, z[np.isfinite(z)], scale)
    inside = np.isfinite(z) & (steps <= 1e-8 * np.maximum(np.abs(z), scale))
    z = z[inside]
    if not z.size:
        return region
    return widened_region(region, z)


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
            dz = mult[active] / f.evaluate_pairs(z[active])[1]  # conjugate seeds stay so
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
