"""The documentation renders its mathematics offline and links to the libraries it builds on,
and the lists of files that ``report -o`` writes agree between the command's help, the
library's docstring and the docs."""

import ast
import re
from pathlib import Path

from cli_helpers import run

import tethercs as tc
from tethercs import cli
from tethercs.report import REPORT_FILES

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _conf():
    """The assignments of docs/conf.py that are plain literals (without importing Sphinx)."""
    tree = ast.parse((DOCS / "conf.py").read_text(encoding="utf-8"))
    values = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            try:
                values[node.targets[0].id] = ast.literal_eval(node.value)
            except ValueError:
                pass
    return values


def test_mathjax_is_bundled_with_its_fonts():
    conf = _conf()
    script = DOCS / "_static" / conf["mathjax_path"]
    assert "_static" in conf["html_static_path"] and not conf["mathjax_path"].startswith("http")
    assert script.stat().st_size > 500_000 and b"MathJax" in script.read_bytes()
    fonts = script.parent / "output" / "chtml" / "fonts" / "woff-v2"
    assert len(list(fonts.glob("MathJax_*.woff"))) >= 20
    assert "Apache License" in (script.parent / "LICENSE").read_text()


def test_intersphinx_reaches_the_libraries_tethercs_builds_on():
    mapping = _conf()["intersphinx_mapping"]
    assert {"control", "numpy", "scipy"} <= set(mapping)
    assert "python-control" in mapping["control"][0]


def test_report_files_agree_between_help_docstring_and_docs(capsys):
    code, out, _ = run(capsys, "report", "--help")
    assert code == 0
    help_text = " ".join(out.split())
    cli_page = (DOCS / "cli.rst").read_text(encoding="utf-8")
    for name in cli.REPORT_DIRECTORY_FILES:
        assert name in help_text
        assert re.search(rf"^    ``{re.escape(name)}``$", cli_page, re.M), name
    documented = set(re.findall(r"``(\w+\.\w+)``", tc.report.__doc__.split("Returns")[0]))
    assert set(REPORT_FILES) <= documented
    assert set(REPORT_FILES) <= set(cli.REPORT_DIRECTORY_FILES)
