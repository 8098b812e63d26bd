"""The generated case-file reference covers every key that the case reader accepts.

The reference (docs/case_reference.py) is generated from the model metadata; these tests check it
against the model classes' fields and, independently, against the keys the case reader itself
lists when it rejects an unknown key.
"""

import copy
import dataclasses
import importlib.util
import os
import re
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import pytest

import tethercs
from tethercs import model

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _load_reference():
    spec = importlib.util.spec_from_file_location("case_reference", DOCS / "case_reference.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it loads
    spec.loader.exec_module(module)
    return module


reference = _load_reference()
TABLES = reference.case_tables()


def model_dataclasses():
    return [getattr(model, name) for name in model.__all__
            if dataclasses.is_dataclass(getattr(model, name))]


def test_every_field_of_every_model_class_is_documented():
    documented = {}
    for table in TABLES:
        documented.setdefault(table.cls, set()).update(row.key for row in table.rows)
    for cls in model_dataclasses():
        expected = {f.name for f in dataclasses.fields(cls)
                    if (cls, f.name) not in reference.INTERNAL_FIELDS}
        assert cls in documented, f"{cls.__name__} has no table in the case-file reference"
        assert documented[cls] == expected, cls.__name__


def test_the_tables_named_in_the_design_are_present():
    paths = {path for table in TABLES for path in table.paths}
    assert paths >= {"", "environment", "cable", "body", "body.inertia", "body.attachment",
                     "body.center_of_buoyancy", "body.aerodynamics", "body.aerodynamics.lift",
                     "body.aerodynamics.drag", "body.aerodynamics.pitching_moment",
                     "body.derivatives", "analysis"}


def test_every_row_has_unit_default_and_allowed_values():
    rst = reference.case_reference_rst()
    cable = next(t for t in TABLES if t.paths == ("cable",))
    length = next(r for r in cable.rows if r.key == "length")
    assert (length.unit, length.default, length.allowed) == ("``m``", "required",
                                                             "0 < value ≤ 1e+06")
    fluid = next(r for r in next(t for t in TABLES if t.paths == ("environment",)).rows
                 if r.key == "fluid")
    assert '``"isa"``' in fluid.allowed and '``"constant"``' in fluid.allowed
    for table in TABLES:
        for row in table.rows:
            assert row.doc and row.default and row.allowed, (table.paths, row)
            assert f"``{row.key}``" in rst


def _allowed_keys_reported_by_the_reader(data, path, rigid=False):
    """Insert an unknown key at ``path`` and read the allowed keys from the CaseError."""
    data = copy.deepcopy(data)
    table = data
    parts = list(filter(None, path.split(".")))
    if parts[:2] == ["cable", "bodies"]:  # an array of tables: one body of the table's kind
        body = {"name": "probe", "position": 1.0}
        if rigid or parts[2:]:  # complete, so that the reader gets to the sub-table
            body.update(mass=1.0, inertia={"xx": 1.0, "yy": 1.0, "zz": 1.0},
                        lower_attachment={}, upper_attachment={})
        data["cable"]["bodies"] = [body]
        table, parts = body, parts[2:]
    if parts[:2] == ["lower_end", "body"] and (rigid or parts[2:]):
        data["lower_end"] = {"body": {"mass": 1.0, "attachment": {},
                                      "inertia": {"xx": 1.0, "yy": 1.0, "zz": 1.0}}}
    for part in parts:
        table = table.setdefault(part, {})
    table["no_such_key"] = 1.0
    with pytest.raises(tethercs.CaseError) as info:
        tethercs.case.case_from_dict(data)
    match = re.search(r"one of (.*)$", str(info.value))
    return {key.strip() for key in match.group(1).split(",")}


def test_documented_keys_are_exactly_those_the_case_reader_accepts():
    text = (resources.files("tethercs") / "cases" / "delaurier1972.toml").read_text()
    data = tomllib.loads(text)
    for table in TABLES:
        documented = {row.key for row in table.rows}
        for path in table.paths:
            rigid = table.cls in (tethercs.RigidBody, tethercs.FreeRigidBody)
            assert _allowed_keys_reported_by_the_reader(data, path, rigid) == documented, path


def test_the_documentation_builds_without_warnings(tmp_path):
    """The Sphinx build (skipped where the docs extras are not installed, e.g. a test-only CI)."""
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-q", "-W", "-b", "html", str(DOCS),
                           str(tmp_path / "html")], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "TETHERCS_DOCS_OFFLINE": "1"})  # no network
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "html" / "case-files.html").read_text().count("<table") == len(TABLES)


def test_the_performance_page_includes_every_benchmark():
    """Every benchmarks/bench_<name>.py has its numbers file, included by docs/performance.rst,
    and the runner knows exactly these benchmarks (its quick arguments name no other)."""
    benchmarks = DOCS.parent / "benchmarks"
    names = {p.stem[len("bench_"):] for p in benchmarks.glob("bench_*.py")}
    page = (DOCS / "performance.rst").read_text()
    assert set(re.findall(r"_static/(\w+)_benchmark\.txt", page)) == names
    for name in names:
        assert (DOCS / "_static" / f"{name}_benchmark.txt").read_text().strip(), name
    spec = importlib.util.spec_from_file_location("run_all", benchmarks / "run_all.py")
    run_all = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(run_all)
    assert set(run_all.names()) == names and set(run_all.QUICK) <= names
    with pytest.raises(SystemExit, match="unknown benchmarks"):
        run_all.main(["no_such_benchmark"])
