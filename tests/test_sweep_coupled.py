"""Sweeps and stability maps with the curvature-coupled in-plane model: point-by-point agreement
with the coupled certified root finder, a visible difference from the paper's theory on the
curved DeLaurier cable, the lateral plane left to the paper's theory, Newton batches whose rows
do not see each other, executors, and saving the in-plane model with the map."""

import concurrent.futures

import numpy as np
import pytest

import tethercs as tc
from tethercs.coupled import CoupledCharacteristicFunction
from tethercs.linear import linearize
from tethercs.theories import theory_named
from tethercs.sweep import load_sweep, stability_map, _CoupledStack, _track_batch

FT = 0.3048
# From 45 ft/s down to 15 ft/s at 4000 ft: the coupled pendulum pair collides on the real axis
# near 25 ft/s, so the line has continued points on both sides and a search in doubt between.
WIND = np.linspace(15.0, 45.0, 5) * FT
LENGTH = [4000 * FT]


@pytest.fixture(scope="module")
def coupled_case(delaurier):
    return delaurier.replace("analysis.in_plane", "coupled")


@pytest.fixture(scope="module")
def coupled_map(coupled_case):
    return stability_map(coupled_case, wind_speed=WIND, cable_length=LENGTH, progress=False)


@pytest.fixture(scope="module")
def paper_map(delaurier):
    return stability_map(delaurier, wind_speed=WIND, cable_length=LENGTH, progress=False)


def test_coupled_map_reproduces_the_coupled_certified_roots_point_by_point(coupled_case,
                                                                           coupled_map):
    # Reference: tc.roots(..., in_plane="coupled"), a certified search of the whole (widened)
    # region on each modified case, polished to the case's tolerance 1e-8 with its own section
    # count. Tracked points meet the same tolerance with the line's sections: 1e-6 relative
    # leaves room for both and for the equilibria agreeing to the shooting tolerance.
    # Measured: at most 4e-12.
    longitudinal = coupled_map["longitudinal"]
    assert np.all(coupled_map.status == "ok")
    assert np.sum(longitudinal.method == "continuation") >= 2  # the coupled Newton path ran
    for i, wind in enumerate(WIND):
        rs = tc.roots(coupled_case.replace("environment.wind_speed", wind), "longitudinal",
                      in_plane="coupled")
        assert rs.certified
        assert abs(longitudinal.root[i, 0] - rs.dominant) <= 1e-6 * abs(rs.dominant)
        assert longitudinal.segments[i, 0] >= 1


def test_coupled_map_differs_from_the_paper_map_on_the_curved_cable(coupled_map, paper_map):
    # The 4000 ft cable turns by more than 10 degrees at these winds, where the coupling moves
    # the dominant longitudinal root by 1.6 % (15 ft/s) up to 93 % (45 ft/s, where the coupled
    # pair has already collided on the real axis): far beyond the 1e-6 agreement above, so a
    # sweep that silently used the paper's theory would fail here.
    turn = coupled_map.data["angle_top"] - coupled_map.data["angle_anchor"]
    assert np.all(np.abs(turn) > np.radians(10.0))
    a, b = coupled_map["longitudinal"].root, paper_map["longitudinal"].root
    assert np.all(np.abs(a - b) > 1e-3 * np.abs(b))
    # The lateral plane has no curvature coupling: the paper's theory, the same arithmetic.
    np.testing.assert_array_equal(coupled_map["lateral"].root, paper_map["lateral"].root)


def test_in_plane_keyword_selects_the_model_and_is_recorded(delaurier, coupled_map):
    one = stability_map(delaurier, wind_speed=WIND[-1:], cable_length=LENGTH, progress=False,
                        planes="longitudinal", in_plane="coupled")
    assert one.in_plane == "coupled" and one.options["in_plane"] == "coupled"
    # the same certified search at the line's first point as the coupled case's own map; the
    # equilibria of a chunk are solved as one batch, whose rounding (1e-15 relative) depends on
    # the batch: 1e-12 relative
    a, b = one["longitudinal"].root[0, 0], coupled_map["longitudinal"].root[-1, 0]
    assert abs(a - b) <= 1e-12 * abs(b)
    assert coupled_map.in_plane == "coupled" and "in-plane coupled" in repr(coupled_map)
    with pytest.raises(tc.CaseError, match="in_plane"):
        stability_map(delaurier, wind_speed=[5.0], progress=False, in_plane="straight")


def test_coupled_newton_rows_are_independent_of_each_other(coupled_case):
    # The coupled chain chooses its Taylor degree from the largest |s| of a call; the sweep
    # evaluates each row alone, so a row's numbers must be bit-for-bit the same whether it is
    # batched with a faster point of another line or not (serial = chunked = processes).
    models = [linearize(coupled_case.replace("environment.wind_speed", u)).plane("longitudinal")
              for u in (20 * FT, 40 * FT)]
    slow, fast = np.array([-0.017 + 0.018j]), np.array([-0.25 + 0.5j])
    together = _CoupledStack(models, 128, 4).log_derivative(np.concatenate([slow, fast]),
                                                            np.arange(2))
    alone = _CoupledStack(models[:1], 128, 4).log_derivative(slow, np.arange(1))
    assert together[0] == alone[0]
    # ... and it is chi'/chi of the coupled function (same arithmetic, other arrangement of
    # the body's coefficients: rounding only)
    for k, z in enumerate((slow, fast)):
        _, reference, _ = CoupledCharacteristicFunction(models[k], 128, 4).evaluate(z)
        np.testing.assert_allclose(together[k], reference[0], rtol=1e-10)
    # Newton's method in the batch lands on the certified coupled root from a 1 % offset seed.
    rs = tc.roots(coupled_case.replace("environment.wind_speed", 20 * FT), "longitudinal")
    roots, ok = _track_batch(models, rs.convergence.segments, 4,
                             np.array([1.01 * rs.dominant, -0.15 + 0.09j]),
                             theory_named("coupled"))
    assert ok[0]
    # the tolerance 1e-8 of the search; Newton converges to its step limit 1e-7 squared
    assert abs(roots[0] - rs.dominant) <= 1e-8 * abs(rs.dominant)


def test_same_coupled_map_serially_and_through_processes(coupled_case):
    # One line per chunk so that the chunks go to different workers; the chunking is fixed by
    # the grid and no point's arithmetic depends on another's: identical numbers, not close.
    args = dict(wind_speed=[20 * FT, 30 * FT, 40 * FT], cable_length=[2500 * FT, 4000 * FT],
                progress=False, chunk_lines=1)
    serial = stability_map(coupled_case, **args)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        processes = stability_map(coupled_case, executor=pool, **args)
    assert serial.equals(processes) and np.all(serial.status == "ok")
    assert processes.in_plane == "coupled"


def test_save_and_load_keep_the_in_plane_model(coupled_map, paper_map, tmp_path):
    path = coupled_map.save(tmp_path / "coupled.npz")
    with np.load(path, allow_pickle=False) as f:  # plain arrays only
        assert f["text_options_values"].dtype.kind == "U"
    loaded = load_sweep(path)
    assert loaded.in_plane == "coupled" and loaded.options == coupled_map.options
    assert loaded.equals(coupled_map)
    paper = load_sweep(paper_map.save(tmp_path / "paper.npz"))
    assert paper.in_plane == "delaurier" and paper.equals(paper_map)
    # same values under another model's name are not the same map
    renamed = type(loaded)(**{**loaded.__dict__, "options": dict(loaded.options,
                                                                 in_plane="delaurier")})
    assert not renamed.equals(coupled_map)


def test_a_map_saved_before_the_in_plane_option_loads_as_the_paper_theory(paper_map, tmp_path):
    # Version 1 files had numeric options only; sweeps then refused the coupled model.
    path = paper_map.save(tmp_path / "new.npz")
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files if not k.startswith("text_options")}
    arrays["format"] = np.array("tethercs-sweep-1")
    old = tmp_path / "old.npz"
    np.savez(old, **arrays)
    loaded = load_sweep(old)
    assert loaded.in_plane == "delaurier" and loaded.equals(paper_map)


def test_netcdf_round_trip_keeps_the_in_plane_model(coupled_map, tmp_path):
    pytest.importorskip("xarray")
    loaded = load_sweep(coupled_map.save(tmp_path / "coupled.nc"))
    assert loaded.in_plane == "coupled" and loaded.equals(coupled_map)


def test_plot_titles_name_the_coupled_model(coupled_map):
    import matplotlib

    matplotlib.use("Agg")
    ax = coupled_map.plot("frequency", "longitudinal")
    assert "coupled" in ax.get_title()
    assert "coupled" not in coupled_map.plot("stability", "lateral").get_title()
