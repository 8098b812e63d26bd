"""The seeded case-file fuzzer shared by the fuzz test and the warnings test.

Mutations of every key of the packaged cases (and of every key the schema allows), and the
exercise of one mutated case (read, solve its equilibrium and characteristic function, or the
command line): see tests/test_fuzz_cases.py.
"""

import math

import numpy as np
import tomli_w

import tethercs as tc
from tethercs.case import _CURVE_KEYS, _keys, case_from_dict

CASES = 500
SEED = 20  # the number: any seed must pass; a fixed one keeps CI reproducible
PER_CASE_SECONDS = 10.0  # far above a normal case (0.01-1 s): a bound, not a benchmark
TOTAL_SECONDS = 60.0
PLAUSIBLE_SHARE = 0.35  # of the cases: numbers scaled within physics, the rest hostile


def _schema(cls, path=""):
    """(dotted path, kind, unit) of every key the reader accepts, from the model classes."""
    if cls is tc.Curve:
        return [(f"{path}.{key}", "curve", None) for key in _CURVE_KEYS]
    out = []
    for name, key in _keys(cls).items():
        full = f"{path}.{name}" if path else name
        if key.kind == "section":
            out.append((full, "section", None))
            out += _schema(key.cls, full)
        else:
            out.append((full, key.kind, key.meta.get("unit")))
    return out


SCHEMA = _schema(tc.TetheredSystem)


def _mutations(rng, kind, unit, current):
    """Candidate hostile values for a key of ``kind`` (one is drawn)."""
    number = current if isinstance(current, (int, float)) and not isinstance(current, bool) \
        and abs(current) < 1e300 else 1.0  # not an earlier mutation's 10**400
    hostile = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, 10**400, -number,
               0, True, "", "abc", [1, 2], {"a": 1}, "1e999 m", "nan", "3 fet", "4000 ft",
               "1 " + "m*" * 80 + "m", "x" * 5000,
               float(rng.normal() * 10.0 ** rng.integers(-6, 9))]
    # plausible changes, so that many cases reach the solvers
    hostile += [float(number * 10.0 ** rng.uniform(-2, 2)) for _ in range(len(hostile) // 2)]
    if unit:
        hostile += [f"{number} {unit}", f"{number}", f"{number} s", f"{number} deg"]
    if kind == "curve":
        hostile += [[1e300], [math.nan], [1.0] * 2000, ["3 deg", "1 deg"], [True], [1 + 0j]]
    if kind == "section":
        hostile += [{"unknown": 1}, [], 5.0, {}]
    return hostile


def _set(data, path, value):
    parts = path.split(".")
    table = data
    for name in parts[:-1]:
        nxt = table.get(name)
        if not isinstance(nxt, dict):
            nxt = table[name] = {}
        table = nxt
    table[parts[-1]] = value


def _get(data, path):
    for name in path.split("."):
        if not isinstance(data, dict) or name not in data:
            return None
        data = data[name]
    return data


def _delete(data, path):
    parts = path.split(".")
    table = _get(data, ".".join(parts[:-1])) if len(parts) > 1 else data
    if isinstance(table, dict):
        table.pop(parts[-1], None)


def _mutated(rng, base):
    """A deep copy of ``base`` with one to three hostile changes."""
    import copy

    data = copy.deepcopy(base)
    if rng.random() < PLAUSIBLE_SHARE:
        return _plausibly_changed(rng, data)
    for _ in range(int(rng.integers(1, 4))):
        path, kind, unit = SCHEMA[int(rng.integers(len(SCHEMA)))]
        action = rng.random()
        if action < 0.08:
            _delete(data, path)
        elif action < 0.14:
            _set(data, path + "_typo", 1.0)
        else:
            candidates = _mutations(rng, kind, unit, _get(data, path))
            _set(data, path, candidates[int(rng.integers(len(candidates)))])
    return data


def _plausibly_changed(rng, data):
    """``data`` with a few numbers scaled by up to 100 either way: cases that reach solvers."""
    numeric = [path for path, kind, _ in SCHEMA if kind == "quantity"
               and isinstance(_get(data, path), (int, float)) and _get(data, path) != 0]
    for _ in range(int(rng.integers(1, 4))):
        path = numeric[int(rng.integers(len(numeric)))]
        _set(data, path, float(_get(data, path) * 10.0 ** rng.uniform(-2, 2)))
    return data


def _exercise(data, via_text, tmp_path, index):
    """Read and solve one case; the kind of outcome, or raise what is not allowed."""
    try:
        if via_text:
            path = tmp_path / f"case{index}.toml"
            path.write_text(tomli_w.dumps(data), encoding="utf-8")
            sys = tc.load_case(path)
        else:
            sys = case_from_dict(data, name="fuzz")
    except (tc.TethercsError, TypeError, ValueError) as exc:
        # tomli_w itself refuses some Python values (sets, complex): the fuzzer's, not ours
        if via_text and not isinstance(exc, tc.TethercsError):
            return "unwritable"
        if not isinstance(exc, tc.TethercsError):
            raise
        return "case error"
    try:
        eq = sys.equilibrium()
        f = tc.characteristic(sys, ("longitudinal", "lateral")[index % 2])
        value = f(np.array([0.1j, -0.05 + 0.2j]))
        # a valid result is a finite one: NaN is never an answer
        assert math.isfinite(eq.tension_top) and math.isfinite(eq.altitude), eq
        assert value.shape == (2,) and np.all(np.isfinite(value)), value
        assert math.isfinite(f.convergence.estimated_error), f.convergence
    except tc.TethercsError:
        return "no result"
    return "ok"


def _command_line(data, tmp_path, index, capsys):
    """``tethercs equilibrium`` on the case as a file: exit 0, or 2 with one line."""
    from tethercs.cli import main

    path = tmp_path / f"cli{index}.toml"
    try:
        path.write_text(tomli_w.dumps(data), encoding="utf-8")
    except (TypeError, ValueError):
        return
    code = main(["equilibrium", str(path)])
    _, err = capsys.readouterr()
    assert code in (0, 2), (code, err)
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
