"""The examples in the docstrings run, and give what they show."""

import doctest
import importlib
import pkgutil

import pytest

import tethercs

MODULES = sorted(m.name for m in pkgutil.walk_packages(tethercs.__path__, "tethercs.")
                 if m.name != "tethercs.__main__")


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             verbose=False, report=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_examples_are_found():
    # the examples exist where the API reference shows them
    found = doctest.DocTestFinder().find(importlib.import_module("tethercs.entry_points"))
    assert any(t.examples for t in found)
