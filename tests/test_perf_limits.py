"""Section placement on the atmosphere's knots, the CLI's wall-time limit, and no numpy
warnings on valid fuzzed cases."""

import dataclasses
import warnings

import numpy as np
import pytest

import tethercs as tc
import tethercs.cable as cable
from tethercs.case import case_to_dict

TABLE = dict(wind_profile="table", wind_heights=(0.0, 20.0, 80.0, 200.0, 400.0),
             wind_speeds=(2.0, 5.0, 7.0, 8.5, 9.0))
POWER = dict(wind_profile="power", power_exponent=0.2)


def _case(**wind):
    base = tc.load_case("windy300")
    env = dataclasses.replace(base.environment, fluid="isa", density=None,
                              ground_altitude=1000.0, anchor_height=2.0, **wind)
    return dataclasses.replace(base, environment=env)


def _line(sys_):
    return tc.linearize(sys_).longitudinal.cable


def test_section_edges_fall_on_the_table_knots():
    sys_ = _case(**TABLE)
    line = _line(sys_)
    knots = cable._knots(line)
    profile = sys_.equilibrium().profile
    # the knots inside the cable: 20, 80 and 200 m above the ground, the anchor at 2 m
    heights = profile.cable_state(knots)[3] + 2.0
    assert np.allclose(heights, [20.0, 80.0, 200.0], rtol=0, atol=1e-9)
    for n in (128, 256, 1024):
        edges = cable.section_edges(line, n)
        assert edges.size == n + 1 and edges[0] == 0.0 and edges[-1] == line.length
        assert np.all(np.diff(edges) > 0)
        assert np.min(np.abs(edges[:, None] - knots[None, :]), axis=0).max() < 1e-9
        # doubling the count halves every section (what the Richardson estimates assume)
        assert np.allclose(cable.section_edges(line, 2 * n)[::2], edges, rtol=0, atol=1e-9)


def test_uniform_wind_sections_stay_equal():
    line = _line(_case())
    assert np.allclose(cable.section_edges(line, 64), np.linspace(0.0, line.length, 65),
                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("wind", [TABLE, POWER], ids=["table", "power"])
def test_placed_sections_keep_accuracy_with_far_fewer_sections(wind, monkeypatch):
    """The default response (knots and grading) against equal sections, 4096 of them (the
    slow convergence that placing restores), and the section counts the estimator picks."""
    sys_ = _case(**wind)
    omega = np.logspace(-2, 0.5, 12)
    G = tc.transfer(sys_, "longitudinal")
    H = G(1j * omega)
    assert max(n for n, _ in G._engine.bands.values()) <= 256  # was 512 (power), 4096 (table)
    monkeypatch.setattr(cable, "_knots", lambda line: np.zeros(0))
    monkeypatch.setattr(cable, "_anchor_singularity", lambda line: None)
    reference = tc.transfer(sys_, "longitudinal", segments=4096)(1j * omega)
    scale = np.abs(reference).max(axis=-1, keepdims=True) + 1e-300
    assert (np.abs(H - reference) / scale).max() < 2e-8  # measured 1.6e-9 and 3.9e-9


def test_time_limit_ends_in_one_line_and_its_own_status(capsys):
    from tethercs.cli import EXIT_TIME_LIMIT, main

    code = main(["roots", "windy300", "--time-limit", "0.05"])
    _, err = capsys.readouterr()
    assert code == EXIT_TIME_LIMIT == 124
    assert len(err.strip().splitlines()) == 1 and "time limit of 0.05 s" in err
    code = main(["roots", "windy300", "--time-limit", "-1"])
    assert code == 2 and "--time-limit" in capsys.readouterr().err


def test_valid_fuzzed_cases_raise_no_numpy_warnings(tmp_path):
    """Issue 20: the fuzz test's valid cases, with every warning an error."""
    import fuzzing as fuzz

    rng = np.random.default_rng(fuzz.SEED)
    bases = [case_to_dict(tc.load_case(name)) for name in ("delaurier1972", "windy300")]
    valid = 0
    for index in range(fuzz.CASES):
        data = fuzz._mutated(rng, bases[index % 2])
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            valid += fuzz._exercise(data, False, tmp_path, index) == "ok"
    assert valid > fuzz.CASES / 4
