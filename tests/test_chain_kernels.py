"""The compiled chain kernels (optional extra ``tethercs[fast]``) against the numpy paths.

Reference: the numpy march, tree product and plain-Python loop of tethercs.cable, which the
kernels replace where numba is installed; all carry the same state by the same propagators,
so they agree to rounding (measured 1e-14 relative to the state's size, 1e-12 allowed).
"""

import numpy as np
import pytest

import tethercs as tc
from tethercs.cable import compiled_kernels
from tethercs.roots import default_region

kernels = compiled_kernels()
pytestmark = pytest.mark.skipif(kernels is None, reason="numba is not installed")


def _points(pm, count, stretch=1.0, seed=3):
    x0, x1, y0, y1 = default_region(pm)
    rng = np.random.default_rng(seed)
    return stretch * (x0 + (x1 - x0) * rng.random(count)
                      + 1j * (y0 + (y1 - y0) * rng.random(count)))


def _agree(a, b):
    """Two (y, y', dy, dy', log_scale) results, each divided by its own positive factor."""
    ratio = np.exp(np.asarray(a[4]) - np.asarray(b[4]))
    for k in (0, 2):
        size = np.abs(b[k]) + np.abs(b[k + 1])
        for j in (k, k + 1):
            assert np.max(np.abs(np.asarray(a[j]) * ratio - b[j]) / size) < 1e-12


@pytest.mark.parametrize("case, stretch", [("delaurier1972", 1.0), ("windy300", 1.0),
                                           ("windy300", 6.0)])
def test_bulk_kernel_matches_the_numpy_march(case, stretch):
    # 6x the windy300 region puts sections beyond the series (the exponential branch)
    lin = tc.linearize(tc.load_case(case))
    chain = tc.characteristic(lin, "longitudinal", in_plane="delaurier").chain
    z = _points(lin.longitudinal, 700, stretch)
    _agree(kernels.paper_top_state(chain, z, True), chain._top_state_long(z, True))
    _agree(kernels.paper_top_state(chain, z[:40], True), chain._top_state_wide(z[:40]))
    value = kernels.paper_top_state(chain, z, False)
    assert value[2] is None and value[3] is None
    assert np.array_equal(value[0], kernels.paper_top_state(chain, z, True)[0])


def test_point_kernel_matches_the_python_loop():
    lin = tc.linearize(tc.load_case("windy300"))
    chain = tc.characteristic(lin, "lateral").chain
    for x in _points(lin.lateral, 5, 3.0):
        _agree(kernels.paper_point(chain, complex(x)), chain._top_state_python(complex(x)))


def test_long_chains_stay_finite():
    # 4096 sections at high |s|: the renormalisation keeps the state finite, as in numpy
    lin = tc.linearize(tc.load_case("windy300"))
    f = tc.characteristic(lin, "longitudinal", in_plane="delaurier", segments=4096)
    z = np.array([-1.0 + 300.0j, 0.5 + 20.0j, 1e-4j])
    _agree(kernels.paper_top_state(f.chain, z, True), f.chain._top_state_long(z, True))


@pytest.mark.parametrize("case, stretch", [("delaurier1972", 1.0), ("windy300", 1.0),
                                           ("windy300", 3.0)])
def test_coupled_kernel_matches_the_compound_reference(case, stretch):
    # Few points take the compiled series march; the reference exponentiates every section's
    # 6x6 compound (tests/test_coupled.py): exp(Omega) both, to rounding
    from tethercs.coupled import CoupledCharacteristicFunction

    lin = tc.linearize(tc.load_case(case))
    chain = CoupledCharacteristicFunction(lin.longitudinal, 64, 4).chain
    for z in (_points(lin.longitudinal, 12, stretch), _points(lin.longitudinal, 1, stretch)):
        p, dp, scale = chain.top_state(z, True)
        q, dq, ref = chain._top_state_reference(z)
        ratio = np.exp(ref - scale)
        for a, b in ((p, q), (dp, dq)):
            assert (np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)).max() < 1e-11
        value, none, _ = chain.top_state(z, False)
        assert none is None and np.allclose(value, p, rtol=0, atol=1e-13)


@pytest.mark.parametrize("case, stretch, segments", [("delaurier1972", 1.0, 64),
                                                     ("windy300", 1.0, 64),
                                                     ("windy300", 3.0, 256)])
def test_coupled_kernel_matches_the_numpy_series(case, stretch, segments):
    # The same series plan marched by numpy (matrix products over the points) and by the
    # compiled kernel (points innermost): the same sums in another order, so equal to rounding
    # (measured 1e-14 relative to each point's largest coordinate); 300 points are not a
    # multiple of the kernel's block of points, 3 fill part of one
    from tethercs.chain_numerics import _SERIES_GROWTH
    from tethercs.coupled import CoupledCharacteristicFunction

    lin = tc.linearize(tc.load_case(case))
    chain = CoupledCharacteristicFunction(lin.longitudinal, segments, 4).chain
    z = _points(lin.longitudinal, 300, stretch)
    z = z[np.argsort(np.abs(z))]
    split, plan, weight = chain._series_for(z, bucketed=False)
    for derivative, z in ((False, z), (True, z), (True, z[-3:])):
        p, dp, scale = kernels.coupled_series(split, z, derivative, plan, weight,
                                              _SERIES_GROWTH)
        q, dq, ref = split._top_state_series(z, derivative, *plan)
        ratio = np.exp(scale - ref)
        pairs = ((p, q), (dp, dq)) if derivative else ((p, q),)
        for a, b in pairs:
            assert (np.abs(a * ratio - b).max(axis=0) / np.abs(b).max(axis=0)).max() < 1e-12
        assert (dp is None) == (not derivative)


def test_coupled_plan_kernels_match_numpy(monkeypatch):
    # The series plans' building blocks compiled against numpy: every section's sigma-series
    # of exp(N(sigma)) and the truncated products that make the groups (the same sums in
    # another order; measured 2e-16 of the largest coefficient), and the plan search's
    # majorant bounds (measured 8e-16). The groups of 3h sections
    # (a group of 2h times one of h) against the definition, the truncated product of the
    # group's section series one after another; 37 sections leave short last groups.
    import tethercs.coupled as coupled

    lin = tc.linearize(tc.load_case("windy300"))
    chain = coupled.CoupledCharacteristicFunction(lin.longitudinal, 37, 4).chain
    compiled = {d: chain._section_series(d) for d in (24, 48)}
    groups = {g: chain._group_series(g, 24) for g in (2, 3, 6, 12)}
    for g, r in ((1, 100.0), (3, 30.0), (12, 1.0)):  # the plan search's bounds
        _, magnitude, peaks = chain._series_bounds(g, 48)
        powers = r ** np.arange(49.0)
        for a, b in zip(kernels.majorant_bounds(magnitude, peaks, powers),
                        coupled._majorant_bounds(magnitude, peaks, powers)):
            assert np.abs(a - b).max() < 1e-14 * np.abs(b).max()
    monkeypatch.setattr(coupled, "compiled_kernels", lambda: None)
    numpy_chain = coupled.CoupledChain(*(getattr(chain, f) for f in (
        "exponent", "compound", "log_factor", "norms", "norms2", "order", "magnitude")))
    for d, series in compiled.items():
        reference = numpy_chain._section_series(d)
        assert np.abs(series - reference).max() < 1e-15 * np.abs(reference).max()
    sections = numpy_chain._section_series(24)
    for g, series in groups.items():
        reference = numpy_chain._group_series(g, 24)
        assert np.abs(series - reference).max() < 1e-15 * np.abs(reference).max()
        assert series.shape[0] == -(-37 // g)
        for i in range(series.shape[0]):
            product = sections[i * g]
            for j in range(i * g + 1, min(37, (i + 1) * g)):
                product = coupled._series_product(sections[j][None], product[None], 24)[0]
            assert np.abs(series[i] - product).max() < 1e-14 * np.abs(product).max()


def test_numpy_paths_find_the_same_roots(monkeypatch):
    # The whole search on the numpy paths (as without numba) against the compiled one
    import tethercs.cable
    import tethercs.coupled

    system = tc.load_case("delaurier1972")
    compiled = {plane: tc.roots(system, plane) for plane in tc.PLANES}
    for module in (tethercs.cable, tethercs.coupled):
        monkeypatch.setattr(module, "compiled_kernels", lambda: None)
    for plane in tc.PLANES:
        rs = tc.roots(system, plane)
        assert rs.certified and rs.count == compiled[plane].count
        assert np.allclose(rs.roots, compiled[plane].roots, rtol=1e-9, atol=1e-12)


# ------------------------------------------------------------ bodies along the cable

def _bodied(in_plane):
    """The DeLaurier case with two point bodies, one massive and draggy."""
    base = tc.load_case("delaurier1972").replace("analysis.in_plane", in_plane)
    length = base.cable.length
    bodies = [tc.PointBody(name="lower", position=0.3 * length, mass=40.0, drag_area=2.0),
              tc.PointBody(name="upper", position=0.7 * length, mass=10.0)]
    return tc.linearize(base.replace("cable.bodies", tuple(bodies)))


def _state(out):
    state, log = out
    return (*state, log)


@pytest.mark.parametrize("plane, stretch", [("lateral", 1.0), ("longitudinal", 1.0),
                                            ("longitudinal", 6.0)])
def test_junction_kernel_matches_the_numpy_paths(plane, stretch):
    # each piece on the plain chain's kernel, junctions between: the numpy march, the tree
    # product and the plain-Python loop carry the same state through the same factors
    lin = _bodied("delaurier")
    chain = tc.characteristic(lin, plane, in_plane="delaurier").chain
    assert len(chain.junctions) == 2
    z = _points(lin.plane(plane), 700, stretch)
    _agree(kernels.junction_top_state(chain, z, True), _state(chain._top_state_long(z)))
    wide = _state(chain._top_state_wide(z[:40]))
    _agree(kernels.junction_top_state(chain, z[:40], True), wide)
    _agree(chain.top_state(z[:40]), wide)
    value = kernels.junction_top_state(chain, z, False)
    assert value[2] is None and np.array_equal(value[0], chain.top_state(z)[0])
    for x in z[:5]:
        _agree(chain._top_state_scalar(complex(x)), chain._top_state_python(complex(x)))


@pytest.mark.parametrize("count", [1, 12, 40, 300])
def test_coupled_junction_kernel_matches_the_numpy_paths(count):
    from tethercs.coupled_junctions import coupled_junction_chain

    lin = _bodied("coupled")
    chain = coupled_junction_chain(lin.longitudinal.cable, 64, 4)
    z = _points(lin.longitudinal, count)
    p, dp, scale = chain.top_state(z, True)
    for q, dq, ref in (chain._block(z), chain._pair_block(z), chain._series_block(z, True)):
        ratio = np.exp(ref - scale)
        for a, b in ((p, q), (dp, dq)):
            assert (np.abs(a - b * ratio).max(axis=0) / np.abs(a).max(axis=0)).max() < 1e-11
    value, none, _ = chain.top_state(z, False)
    assert none is None and np.allclose(value, p, rtol=0, atol=1e-13)
    at, d_at = chain.top_state_at(complex(z[0]))  # its own plan: another positive factor
    factor = np.linalg.norm(at) / np.linalg.norm(p[:, 0])
    for a, b in ((at, p[:, 0]), (d_at, dp[:, 0])):
        assert np.abs(np.asarray(a) - factor * b).max() < 1e-11 * np.abs(a).max()


def test_numpy_paths_find_the_same_roots_with_bodies(monkeypatch):
    import tethercs.cable
    import tethercs.coupled
    import tethercs.coupled_junctions
    import tethercs.junctions

    systems = {in_plane: _bodied(in_plane) for in_plane in ("delaurier", "coupled")}
    cases = [("delaurier", "lateral"), ("delaurier", "longitudinal"),
             ("coupled", "longitudinal")]
    compiled = {c: tc.roots(systems[c[0]], c[1]) for c in cases}
    for module in (tethercs.cable, tethercs.coupled, tethercs.junctions,
                   tethercs.coupled_junctions):
        monkeypatch.setattr(module, "compiled_kernels", lambda: None)
    for c in cases:
        rs = tc.roots(_bodied(c[0]), c[1])
        assert rs.certified and rs.count == compiled[c].count
        assert np.allclose(rs.roots, compiled[c].roots, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("plane", ["longitudinal", "lateral"])
def test_rigid_junction_as_polynomial_finds_the_numpy_roots(monkeypatch, plane):
    # the tandem aerostat's lower hull (coupled theory in the plane, the paper's laterally):
    # its Cramer determinants as degree-6 polynomials in the kernels (and the coupled series
    # march), against its values in the numpy paths
    import tethercs.cable
    import tethercs.coupled
    import tethercs.coupled_junctions
    import tethercs.junctions
    from tethercs.junctions import paper_transfer_matrix

    sys = tc.load_case("tandem_aerostat")
    compiled = tc.roots(sys, plane)
    chain = tc.characteristic(sys, plane).chain
    junction = chain.junctions[0]
    z = np.array([0.02 + 0.1j, -0.3 + 1.7j, 4.0j])
    fitted = sum(c[None] * z[:, None, None] ** k for k, c in enumerate(junction.polynomial))
    values = (junction.transfer(z)[0] if plane == "longitudinal"
              else paper_transfer_matrix(junction)(z))
    assert np.abs(fitted - values).max() <= 1e-10 * np.abs(values).max()
    for module in (tethercs.cable, tethercs.coupled, tethercs.junctions,
                   tethercs.coupled_junctions):
        monkeypatch.setattr(module, "compiled_kernels", lambda: None)
    rs = tc.roots(tc.load_case("tandem_aerostat"), plane)
    assert rs.certified and rs.count == compiled.count
    assert np.allclose(rs.roots, compiled.roots, rtol=1e-9, atol=1e-12)
