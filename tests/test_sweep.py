"""Sweeps and stability maps: point-by-point agreement with the certified root finder, no mode
jumps, failed points with their reasons, executors, saving and the batched solvers."""

import concurrent.futures
import re

import matplotlib
import numpy as np
import pytest

import tethercs as tc
from tethercs.equilibrium import solve_equilibria, solve_equilibrium
from tethercs.exact import characteristic
from tethercs.linear import linearize
from tethercs.sweep import SweepResult, _ChainStack, load_sweep, stability_map, sweep

matplotlib.use("Agg")

FT = 0.3048
WIND = np.linspace(10.0, 55.0, 6) * FT  # off calm air, where every mode is neutral
LENGTH = np.array([2000.0, 4000.0]) * FT


@pytest.fixture(scope="module")
def small_map(delaurier):
    return stability_map(delaurier, wind_speed=WIND, cable_length=LENGTH, progress=False)


def modified(sys, wind, length):
    return sys.replace({"environment.wind_speed": wind, "cable.length": length})


def test_small_map_reproduces_the_certified_roots_point_by_point(delaurier, small_map):
    # Reference: tc.roots (certified search of the whole default region) and sys.equilibrium()
    # (scalar DOP853 shooting) on the same modified systems. Both sides meet the case's
    # tolerance 1e-8 on the roots, with their own section counts: 1e-6 relative leaves room
    # for that and for the equilibria agreeing to the shooting tolerance (1e-9 L).
    assert small_map.shape == (6, 2) and np.all(small_map.status == "ok")
    for i, wind in enumerate(WIND):
        for j, length in enumerate(LENGTH):
            system = modified(delaurier, wind, length)
            eq = system.equilibrium()
            assert small_map.data["tension_top"][i, j] == pytest.approx(eq.tension_top,
                                                                        rel=1e-8)
            assert small_map.data["height"][i, j] == pytest.approx(eq.height, rel=1e-8)
            for plane in small_map.planes:
                rs = tc.roots(system, plane)
                pm = small_map[plane]
                assert abs(pm.root[i, j] - rs.dominant) <= 1e-6 * abs(rs.dominant)
                assert pm.spectral_abscissa[i, j] == pytest.approx(rs.spectral_abscissa,
                                                                   rel=1e-6)
                assert pm.frequency[i, j] == pytest.approx(abs(rs.dominant.imag), rel=1e-6)


def test_most_points_come_from_continuation(small_map):
    # Lines run from the strongest wind down: a certified search at the start of each line and
    # plane, the other points by continuation unless it was in doubt (near the collision of
    # the longitudinal pair on the real axis) - so the test above does exercise continuation.
    for plane in small_map.planes:
        method = small_map[plane].method
        assert np.all(np.isin(method[-1], ("search", "checked")))
        assert np.mean(method[:-1] == "continuation") >= 0.8


def test_continuation_does_not_jump_modes(delaurier):
    # Continuation only (cadence longer than the line) against a certified search at every
    # point (cadence 1): the same dominant root everywhere, over a range where the
    # longitudinal root collides on the real axis (about 48 ft/s at 4000 ft): continuation
    # must notice the collision and search again.
    wind = np.linspace(5.0, 60.0, 12) * FT
    args = dict(wind_speed=wind, cable_length=[4000 * FT], progress=False)
    followed = stability_map(delaurier, certify_every=1000, **args)
    checked = stability_map(delaurier, certify_every=1, **args)
    assert np.sum(followed["longitudinal"].method == "continuation") >= 8
    assert np.all(checked["lateral"].method[:-1] == "checked")  # every point confirmed
    for plane in followed.planes:
        a, b = followed[plane].root, checked[plane].root
        # both at the tolerance 1e-8 with the same section counts: agree to 1e-7 relative
        np.testing.assert_allclose(a, b, rtol=1e-7)


def test_failed_points_keep_their_reason_and_the_rest_is_intact(delaurier):
    # With the completed paper data the balloon cannot lift 9000 ft of cable (its buoyancy
    # falls with the ISA density while its mass does not): those points fail with the
    # equilibrium's reason; the 4000 ft points are unaffected.
    m = stability_map(delaurier, wind_speed=[15 * FT, 30 * FT], cable_length=[4000 * FT,
                                                                          9000 * FT],
                      progress=False)
    assert np.all(m.status[:, 0] == "ok") and np.all(m.status[:, 1] == "failed")
    assert all("no equilibrium" in r for r in m.reason[:, 1])
    for plane in m.planes:
        assert np.all(np.isnan(m[plane].root[:, 1]))
        assert all(r.startswith("no equilibrium") for r in m[plane].reason[:, 1])
        assert np.all(np.isfinite(m[plane].root[:, 0]))
    failures = m.failures()
    assert len(failures) == 2 and failures[0][0]["cable.length"] == pytest.approx(9000 * FT)
    reference = solve_equilibrium(modified(delaurier, 15 * FT, 4000 * FT))
    assert m.data["tension_top"][0, 0] == pytest.approx(reference.tension_top, rel=1e-8)


def test_same_map_serially_through_processes_and_on_a_dask_cluster(delaurier):
    # One line per chunk so that the chunks really go to different workers; the chunking is
    # fixed by the grid, so the numbers must be identical, not merely close.
    args = dict(wind_speed=[20 * FT, 35 * FT, 50 * FT], cable_length=[2500 * FT, 4000 * FT],
                progress=False, chunk_lines=1)
    serial = stability_map(delaurier, **args)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        processes = stability_map(delaurier, executor=pool, **args)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = stability_map(delaurier, executor=client, **args)
    assert serial.equals(processes) and serial.equals(on_dask)
    assert np.all(serial.status == "ok")


def test_save_and_load_npz_without_pickle(small_map, tmp_path):
    path = small_map.save(tmp_path / "map.npz")
    with np.load(path, allow_pickle=False) as f:  # plain arrays only
        assert f["data_status"].dtype.kind == "U" and f["data_longitudinal_reason"].dtype.kind == "U"
    loaded = load_sweep(path)
    assert isinstance(loaded, SweepResult) and loaded.equals(small_map)
    assert loaded.parameters == ("environment.wind_speed", "cable.length")
    assert loaded.options == small_map.options


def test_general_sweep_takes_units_and_checks_fields(delaurier):
    m = sweep(delaurier, {"body.mass": ["380 slug", "390 slug"]}, planes="lateral",
              progress=False)
    np.testing.assert_allclose(m.coordinate("body.mass"), np.array([380, 390]) * 14.593902937,
                               rtol=1e-9)
    assert m.planes == ("lateral",) and np.all(m.status == "ok")
    with pytest.raises(tc.CaseError, match="no field 'wind'"):
        sweep(delaurier, {"environment.wind": [1.0]})
    with pytest.raises(tc.CaseError, match="numeric field"):
        sweep(delaurier, {"environment.fluid": ["isa"]})
    with pytest.raises(tc.CaseError, match="cable.length"):
        sweep(delaurier, {"cable.length": [-1.0]})
    with pytest.raises(tc.CaseError, match="planes"):
        sweep(delaurier, {"cable.length": [1000.0]}, planes=("vertical",))


def test_batched_characteristic_equals_the_exact_function(delaurier):
    # The sweep evaluates several plane models in one call; it must be chi'/chi of each.
    models = [linearize(modified(delaurier, u, 4000 * FT)) for u in (10 * FT, 30 * FT)]
    for plane in ("longitudinal", "lateral"):
        planes = [lin.plane(plane) for lin in models]
        stack = _ChainStack(planes, 64, 4)
        z = np.array([-0.01 + 0.02j, -0.2 + 0.5j])
        got = stack.log_derivative(z, np.arange(2))
        for k, lin in enumerate(models):
            f = characteristic(lin, plane, segments=64, order=4)
            # same arithmetic in another arrangement: rounding only
            np.testing.assert_allclose(got[k], f.log_derivative(z[k:k + 1])[0], rtol=1e-10)


def test_batched_equilibria_agree_with_the_scalar_solver(delaurier):
    # Reference: solve_equilibrium (DOP853 at rtol 1e-11, altitude shooting to 1e-9 L); the
    # Chebyshev-Picard batch meets the same shooting tolerance: 1e-8 relative.
    systems = [modified(delaurier, u, length) for u in (0.0, 6 * FT, 30 * FT)
               for length in (1000 * FT, 4000 * FT, 9000 * FT)]
    batch = solve_equilibria(systems)
    for sys, got in zip(systems, batch):
        try:
            ref = solve_equilibrium(sys)
        except tc.EquilibriumError as exc:
            assert isinstance(got, tc.EquilibriumError)
            # the same reason; a ground contact located to the 4 digits the batch prints
            assert str(got).split(" at ")[0] == str(exc).split(" at ")[0]
            where = [float(re.search(r"at s = (\S+) m", str(e)).group(1)) for e in (got, exc)
                     if "at s =" in str(e)]
            if len(where) == 2:
                assert where[0] == pytest.approx(where[1], rel=1e-3)
            continue
        assert got.tension_top == pytest.approx(ref.tension_top, rel=1e-8)
        assert got.tension_anchor == pytest.approx(ref.tension_anchor, rel=1e-8)
        assert got.height == pytest.approx(ref.height, rel=1e-8)
        s = np.linspace(0.0, sys.cable.length, 17)
        np.testing.assert_allclose(got.profile.cable_state(s)[0], ref.profile.cable_state(s)[0],
                                   rtol=1e-8)


def test_plots_draw_both_kinds(small_map):
    axes = small_map.plot("stability")
    assert len(axes) == 2 and axes[0].get_xlabel().startswith("wind speed U [ft/s]")
    ax = small_map.plot("frequency", "lateral")
    assert len(ax.get_lines()) >= 2  # one line per cable length
    with pytest.raises(tc.CaseError):
        small_map.plot("bode")


def test_a_neutral_double_root_stays_neutral_along_continuation():
    # The drag-only balloon of windy300 has no yaw stiffness: a double root at the origin,
    # which rounding splits to about +-6e-8. The certified search sees its multiplicity (error
    # 1.8e-7) and calls it neutral; Newton's steps along the line do not see the spread, so the
    # continued points keep the search's error and stay neutral instead of "unstable".
    case = tc.load_case("windy300")
    m = tc.sweep(case, {"environment.wind_speed": [4.0, 4.5, 5.0, 5.5]}, planes=["lateral"],
                 progress=False)
    lateral = m["lateral"]
    assert list(lateral.method).count("continuation") >= 2
    assert np.all(np.abs(lateral.spectral_abscissa) < 1e-6)
    assert np.all(lateral.stability == "neutral"), lateral.stability
