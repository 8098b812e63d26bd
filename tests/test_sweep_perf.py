"""The map's cheaper paths against independent references: the counted cadence check
against fresh certified searches, the chunks' sizes, and the batched equilibria (their
profile evaluation against Clenshaw's rule, shared trims and per-system Picard iteration
against the scalar solver)."""

import importlib
import re

import numpy as np
import pytest

import tethercs as tc
from tethercs.equilibrium import solve_equilibria

sweep_module = importlib.import_module("tethercs.sweep")

FT = 0.3048


def test_counted_checks_confirm_the_certified_dominant_root(delaurier, monkeypatch):
    # Reference: tc.roots, a certified search of the whole default region, at every point a
    # cadence check confirmed by the boundary count alone (no search of the strip). Both
    # meet the tolerance 1e-8 with their own sections: 1e-6 relative as in test_sweep.
    searches = []
    strip_search = sweep_module._Chunk._check
    monkeypatch.setattr(sweep_module._Chunk, "_check", lambda self, *a: searches.append(a[1])
                        or strip_search(self, *a))
    wind = np.linspace(20.0, 50.0, 7) * FT
    length = [3000.0 * FT]
    m = sweep_module.stability_map(delaurier, wind_speed=wind, cable_length=length,
                                   certify_every=2, planes=["lateral"], progress=False)
    pm = m["lateral"]
    checked = np.nonzero(pm.method[:, 0] == "checked")[0]
    counted = [i for i in checked if i not in searches]
    assert len(counted) >= 2  # the cadence (every 2nd point) mostly went without a search
    for i in counted:
        system = delaurier.replace({"environment.wind_speed": wind[i],
                                    "cable.length": length[0]})
        rs = tc.roots(system, "lateral")
        assert pm.certified[i, 0]
        assert abs(pm.root[i, 0] - rs.dominant) <= 1e-6 * abs(rs.dominant)


def test_a_root_the_continued_ones_miss_fails_the_count(delaurier):
    # The count is the certificate: with the dominant root left out of the known roots, the
    # argument principle on the strip still counts it, so the check goes to a search.
    lin = tc.linear.linearize(delaurier.equilibrium())
    rs = tc.roots(lin, "lateral")
    ranked = sorted(rs.roots[rs.roots.imag >= 0], key=lambda r: -r.real)
    task = sweep_module._ChunkTask(delaurier, ("environment.wind_speed",),
                                   (np.array([delaurier.environment.wind_speed]),), [()],
                                   ("lateral",), 1, 1e-8)
    chunk = sweep_module._Chunk(task)
    segments = rs.convergence.segments
    both = np.array(ranked[:2])
    assert chunk._counted("lateral", lin, both, segments) is not None
    assert chunk._counted("lateral", lin, both[1:], segments) is None


@pytest.mark.parametrize("lines", [1, 2, 5, 6, 7, 50, 101])
def test_chunks_cover_the_grid_largest_first(lines):
    sizes = sweep_module._chunk_sizes(lines, None)
    assert sum(sizes) == lines and min(sizes) >= 1
    assert sizes[0] == max(sizes) and len(sizes) <= sweep_module._TARGET_CHUNKS
    assert sizes[-1] <= sizes[0] // 2 + 1  # the last tasks are short
    assert sweep_module._chunk_sizes(lines, 3) == [3] * (lines // 3) + (
        [lines % 3] if lines % 3 else [])


def test_profile_evaluation_equals_clenshaw_piece_by_piece(delaurier):
    # Reference: numpy's Chebyshev series (Clenshaw's rule) on each point's own piece.
    eq = solve_equilibria([delaurier])[0]
    dense = eq.profile._state
    length = eq.profile.length
    s = np.linspace(0.0, length, 301)
    pieces = dense.coefficients.shape[1]
    sigma = (1.0 - s / length) * pieces
    piece = np.clip(np.floor(sigma).astype(int), 0, pieces - 1)
    t = 2.0 * (sigma - piece) - 1.0
    expected = np.array([[np.polynomial.chebyshev.chebval(t[i], dense.coefficients[k, piece[i]])
                          for i in range(s.size)] for k in range(4)])
    scale = np.max(np.abs(expected), axis=1, keepdims=True)
    assert np.max(np.abs(dense(s) - expected) / scale) < 1e-14
    assert np.max(np.abs(dense.component(s, 1) - expected[1])) < 1e-14 * scale[1, 0]


def test_batch_with_grounded_and_slack_cables_matches_the_scalar_solver(delaurier):
    # Reference: solve_equilibrium (DOP853 shooting) on each system alone. A batch whose
    # systems share their body (one trim grid, copied) and mix cables that settle with
    # others that reach the ground or go slack (which iterate longer, each on its own) gives
    # every system the scalar solver's equilibrium (to the shooting tolerance, 1e-9 L, on the
    # top height; 1e-8 on the tensions) or its kind of verdict.
    cases = [(20.0, 4000.0), (2.0, 7000.0), (0.0, 6000.0), (45.0, 8000.0), (6.0, 6500.0),
             (30.0, 1000.0)]
    systems = [delaurier.replace({"environment.wind_speed": u * FT, "cable.length": L * FT})
               for u, L in cases]
    batch = solve_equilibria(systems)
    kinds = set()
    for system, got in zip(systems, batch):
        try:
            want = tc.solve_equilibrium(system)
        except tc.EquilibriumError as exc:
            assert isinstance(got, tc.EquilibriumError)
            (kind, where), (got_kind, got_where) = (_verdict(e) for e in (exc, got))
            assert got_kind == kind  # on the ground, too heavy, or no net lift (the text)
            if where is not None:
                assert got_where == pytest.approx(where, rel=6e-4)  # the batch prints 4 digits
            kinds.add(kind)
            continue
        assert got.height == pytest.approx(want.height, rel=1e-8)
        assert got.tension_top == pytest.approx(want.tension_top, rel=1e-8)
        assert got.trim_pitch == pytest.approx(want.trim_pitch, rel=1e-8, abs=1e-12)
        kinds.add("ok")
    assert {"ok", "the cable is blown down / on the ground"} <= kinds


def _verdict(error):
    """(what happened, the arc length where) of a no-equilibrium message; a message
    without a place is its own kind (None where)."""
    found = re.search(r"no equilibrium: (.+?) at s = ([0-9.e+-]+) m", str(error))
    return (found.group(1), float(found.group(2))) if found else (str(error), None)
