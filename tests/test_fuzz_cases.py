"""A seeded fuzzer over the case-file schema: clean error or valid result, in bounded time.

Every key of the packaged cases (and every key the schema allows) is mutated: wrong types,
signs, NaN, infinities, 1e300, tiny values, integers beyond the float range, wrong or unknown
units, unknown keys, missing keys. Each mutated case is read (from the dict, or from TOML text
for a share of them), and a case that reads is solved for its equilibrium and its exact
characteristic function (the section growth of the cable theories). Each outcome must be a
result or a :class:`tethercs.TethercsError`: never another exception, never longer than a bound.
"""

import time

import numpy as np
import pytest
from fuzzing import (CASES, PER_CASE_SECONDS, SEED, TOTAL_SECONDS, _command_line, _exercise,
                     _mutated)

import tethercs as tc
from tethercs.case import case_to_dict


def test_fuzzed_cases_end_cleanly_in_bounded_time(tmp_path, capsys):
    rng = np.random.default_rng(SEED)
    bases = [case_to_dict(tc.load_case(name)) for name in ("delaurier1972", "windy300")]
    outcomes, slowest, start = {}, (0.0, None), time.monotonic()
    for index in range(CASES):
        data = _mutated(rng, bases[index % 2])
        began = time.monotonic()
        try:
            outcome = _exercise(data, index % 5 == 0, tmp_path, index)
        except Exception as exc:  # noqa: BLE001 - the point: name the case that escaped
            pytest.fail(f"case {index} raised {type(exc).__name__}: {exc}\n{data!r:.2000}")
        if index % 10 == 3:
            _command_line(data, tmp_path, index, capsys)
        elapsed = time.monotonic() - began
        assert elapsed < PER_CASE_SECONDS, (index, elapsed, repr(data)[:2000])
        slowest = max(slowest, (elapsed, index))
        outcomes[outcome] = outcomes.get(outcome, 0) + 1
    total = time.monotonic() - start
    assert total < TOTAL_SECONDS, (total, outcomes, slowest)
    # the fuzzer is not trivial: it reaches the solvers as well as the validation
    assert outcomes.get("case error", 0) > CASES / 3
    assert outcomes.get("ok", 0) + outcomes.get("no result", 0) > CASES / 4, outcomes
