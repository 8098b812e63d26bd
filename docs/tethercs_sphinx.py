"""A small Sphinx extension for the tethercs documentation.

Directives
----------
``.. tethercs-case-reference::``
    The case-file reference, generated from the model metadata by :mod:`case_reference`.
``.. tethercs-api::``
    Autodoc entries for every public name in ``tethercs.__all__``, grouped by module, so the
    API page follows the package as modules are added.
``.. tethercs-packaged-case:: NAME``
    The text of a packaged case file, as a TOML code block.
"""

import inspect
import re

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

import case_reference

_MODULE_TITLES = {
    "tethercs.errors": "Errors",
    "tethercs.model": "Model objects",
    "tethercs.case": "Case files",
    "tethercs.units": "Units",
    "tethercs.gas": "Lifting gas and mass properties",
    "tethercs.equilibrium": "Equilibrium",
    "tethercs.linear": "Linear model",
    "tethercs.exact": "Exact characteristic function",
    "tethercs.roots": "Roots",
}


class _RstDirective(SphinxDirective):
    """A directive whose body is generated reStructuredText."""

    has_content = False

    def generated_rst(self):
        raise NotImplementedError

    def run(self):
        container = nodes.section()
        container.document = self.state.document
        lines = StringList(self.generated_rst().splitlines(), source=self.get_source_info()[0])
        nested_parse_with_titles(self.state, lines, container)
        return container.children


class CaseReference(_RstDirective):
    """Insert the generated case-file reference."""

    def generated_rst(self):
        return case_reference.case_reference_rst()


class PublicApi(_RstDirective):
    """Insert autodoc entries for the names in ``tethercs.__all__``."""

    def generated_rst(self):
        import tethercs

        groups = {}
        for name in tethercs.__all__:
            obj = getattr(tethercs, name)
            module = getattr(obj, "__module__", None) if _documentable(obj) else None
            groups.setdefault(module or "constants", []).append((name, obj))
        lines = []
        for module, entries in sorted(groups.items(), key=_group_order):
            title = _MODULE_TITLES.get(module, module.replace("tethercs.", "").capitalize())
            if module != "constants":
                title += f" (``{module}``)"
            lines += [title, "-" * len(title), ""]
            for name, obj in entries:
                lines += [f".. {_directive(obj)}:: tethercs.{name}"]
                if inspect.isclass(obj) and not issubclass(obj, BaseException):
                    lines += ["   :members:"]
                lines += [""]
        return "\n".join(lines)


class PackagedCase(_RstDirective):
    """Insert the text of a packaged case file."""

    required_arguments = 1

    def generated_rst(self):
        from importlib import resources

        path = resources.files("tethercs") / "cases" / f"{self.arguments[0]}.toml"
        if not path.is_file():
            return f"*The case* ``{self.arguments[0]}`` *is not packaged in this build.*"
        text = path.read_text(encoding="utf-8")
        return "\n".join([".. code-block:: toml", ""] + ["   " + line for line in
                                                         text.splitlines()])


def _documentable(obj):
    return inspect.isclass(obj) or inspect.isfunction(obj)


def _directive(obj):
    if inspect.isclass(obj):
        return "autoexception" if issubclass(obj, BaseException) else "autoclass"
    if inspect.isfunction(obj):
        return "autofunction"
    return "autodata"


def _group_order(item):
    order = list(_MODULE_TITLES)
    module = item[0]
    return (order.index(module) if module in order else len(order), module)


# Plain-text absolute values in docstrings, "|Im sigma|", would read as substitutions.
_ABSOLUTE_VALUE = re.compile(r"(?<![`\\|])\|(?=\S)([^|`\n]+?)(?<=\S)\|(?![`_|])")


def escape_absolute_values(app, what, name, obj, options, lines):
    """Escape ``|x|`` written as plain text in docstrings (not at a line start: line blocks)."""
    for i, line in enumerate(lines):
        head = len(line) - len(line.lstrip())
        body = line[head:]
        start = 1 if body.startswith("| ") else 0
        lines[i] = line[:head + start] + _ABSOLUTE_VALUE.sub(r"\\|\1\\|", body[start:])


def setup(app):
    app.connect("autodoc-process-docstring", escape_absolute_values)
    app.add_directive("tethercs-case-reference", CaseReference)
    app.add_directive("tethercs-api", PublicApi)
    app.add_directive("tethercs-packaged-case", PackagedCase)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
