"""Sphinx configuration of the tethercs documentation."""

import os
import sys

sys.path.insert(0, os.path.abspath("."))  # the docs' own extension and the reference generator

import tethercs  # noqa: E402

project = "tethercs"
author = "The tethercs developers"
copyright = "2026, The tethercs developers"
release = tethercs.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "tethercs_sphinx",
]

exclude_patterns = ["_build"]
templates_path = []
html_theme = "alabaster"
html_static_path = ["_static"]

# MathJax is bundled (docs/_static/mathjax, Apache 2.0): the pages render their mathematics
# offline. The full TeX component loads no extension on demand; its fonts lie beside it.
mathjax_path = "mathjax/tex-chtml-full.js"

# Links into the libraries whose objects tethercs takes and returns. The inventories are
# fetched when the docs are built; without a network the build warns (set
# TETHERCS_DOCS_OFFLINE=1 to leave them out) and keeps plain text.
intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "control": ("https://python-control.readthedocs.io/en/latest", None),
    "numpy": ("https://numpy.org/doc/stable", None),
    "scipy": ("https://docs.scipy.org/doc/scipy", None),
    "matplotlib": ("https://matplotlib.org/stable", None),
    "xarray": ("https://docs.xarray.dev/en/stable", None),
}
if os.environ.get("TETHERCS_DOCS_OFFLINE"):  # a build without a network: no inventories
    intersphinx_mapping = {}
# CasADi's Python API pages are not built with Sphinx and publish no inventory: the pages
# link to them by address (the target ``CasADi``_ of every page) instead.
rst_epilog = ".. _CasADi: https://web.casadi.org/python-api/\n"
html_theme_options = {"description": "Linear stability of tethered bodies for python-control"}

autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

