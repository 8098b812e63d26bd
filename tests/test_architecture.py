"""The package's import graph: no loops, and the layers keep their order.

The graph is read from the source (an AST walk of tethercs/), with the imports inside
functions as well as the module-level ones: a deferred import is a dependency too.
"""

import ast
import pathlib

import pytest

import tethercs

ROOT = pathlib.Path(tethercs.__file__).parent

# Lowest first. A module imports only from its own layer or below.
LAYERS = [
    {"errors", "realpair", "plot", "mapplot", "responseplot", "files", "display", "units",
     "atmosphere", "gas", "spectra", "cable", "chain_numerics", "chain_kernels", "signals"},
    {"model", "bodies", "equilibrium", "junction_statics", "case", "fins", "linear",
     "validation", "studyplot", "lower_end", "free_glide", "free_statics", "free_glide_linear",
     "free_linear",
     "free_axial"},
    {"junctions", "coupled_junctions", "theories", "theories.base", "theories.paper",
     "theories.coupled", "exact", "coupled", "junction_response", "coupled_junction_response",
     "coupled_polynomial", "frequency", "coupled_response", "regions", "string_lumped",
     "nonlinear", "free_exact", "free_response", "free_lumped", "free_nonlinear"},
    {"entry_points"},
    {"roots", "mode_shapes", "lumped", "free_map", "free_sweep", "free_design",
     "limit_cycles", "sweep", "sweep_results",
     "design", "design_spec", "turbulence", "feedback", "margins", "controllers", "tuning"},
    {"report", "report_html", "free_report", "text_report", "cli", "__main__"},
]


def _name(path, root):
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _targets(module, node, is_package, modules):
    """The package modules an ``import``/``from ... import`` node names."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
        return [n[len("tethercs."):] for n in names if n.startswith("tethercs.")
                and n[len("tethercs."):] in modules]
    if not node.level:
        if not (node.module or "").startswith("tethercs"):
            return []
        base = (node.module or "")[len("tethercs."):]
    else:
        here = module.split(".") if module else []
        package = here if is_package else here[:-1]
        package = package[:len(package) - (node.level - 1)]
        base = ".".join(package + ([node.module] if node.module else []))
    found = [base] if base in modules and base else []
    found += [f"{base}.{a.name}".strip(".") for a in node.names
              if f"{base}.{a.name}".strip(".") in modules]
    return found


def import_graph(root=ROOT):
    """{module: {(imported module, deferred)}} for the modules under ``root``."""
    paths = {_name(p, root): p for p in root.rglob("*.py")}
    graph = {}
    for module, path in paths.items():
        tree = ast.parse(path.read_text())
        top = {id(n) for n in tree.body}
        edges = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _targets(module, node, path.name == "__init__.py", paths):
                    if target and target != module:  # "" is the package itself
                        edges.add((target, id(node) not in top))
        graph[module] = edges
    return graph


def every_edge(graph):
    """{module: {imported module}}: every edge, deferred or not."""
    return {m: {t for t, _ in edges} for m, edges in graph.items()}


_LEVEL = {m: k for k, layer in enumerate(LAYERS) for m in layer}


def dependencies(graph):
    return every_edge(graph)


def find_cycle(deps):
    """One import cycle as a list of modules, or None (depth-first search)."""
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in sorted(deps.get(m, ())):
            if state.get(t) == "open":
                return stack[stack.index(t):] + [t]
            if t not in state:
                found = visit(t)
                if found:
                    return found
        state[m] = "done"
        stack.pop()
        return None

    for m in sorted(deps):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_loop(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from . import b\n")
    (pkg / "b.py").write_text("def f():\n    from .a import g\n")
    (pkg / "c.py").write_text("from .a import x\n")
    cycle = find_cycle(dependencies(import_graph(pkg)))
    assert cycle in (["a", "b", "a"], ["b", "a", "b"])
    (pkg / "b.py").write_text("x = 1\n")
    assert find_cycle(dependencies(import_graph(pkg))) is None


@pytest.fixture(scope="module")
def package_graph():
    """The package's import graph, read once for the tests below."""
    return import_graph()


def test_no_import_loops(package_graph):
    cycle = find_cycle(dependencies(package_graph))
    assert cycle is None, "import loop: " + " -> ".join(cycle)


def test_no_module_level_import_loops(package_graph):
    top = {m: {t for t, deferred in edges if not deferred} for m, edges in package_graph.items()}
    cycle = find_cycle(top)
    assert cycle is None, "import loop at import time: " + " -> ".join(cycle)


def test_every_module_has_a_layer(package_graph):
    placed = set().union(*LAYERS)
    modules = set(package_graph) - {""}
    assert modules - placed == set(), "place new modules in a layer of LAYERS"
    assert placed - modules == set()


def test_layers_keep_their_order(package_graph):
    level = _LEVEL
    upward = sorted(f"{m} -> {t}" for m, targets in every_edge(package_graph).items()
                    if m in level for t in targets if level.get(t, -1) > level[m])
    assert upward == []


@pytest.mark.parametrize("consumer", ["exact", "frequency", "lumped", "roots", "sweep",
                                      "design", "report", "text_report", "cli"])
def test_consumers_never_test_which_theory_they_hold(consumer):
    # The theory classes and their function types are named only inside tethercs/theories and
    # the theories' own modules; a consumer holds a CableTheory.
    source = (ROOT / f"{consumer}.py").read_text()
    for name in ("CoupledCharacteristicFunction", "PaperTheory", "CoupledTheory",
                 '== "coupled"', "== 'coupled'", '== "delaurier"', "_body_coefficients"):
        assert name not in source, f"{consumer}.py names {name}"


def test_every_subpackage_is_installed():
    """A non-editable install ships only the packages pyproject.toml lists."""
    import tomllib

    checkout = pathlib.Path(__file__).resolve().parents[1]
    pyproject = checkout / "pyproject.toml"
    listed = set(tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["packages"])
    source = checkout / "tethercs"
    found = {".".join(("tethercs",) + p.parent.relative_to(source).parts)
             for p in source.rglob("__init__.py")}
    assert "tethercs.theories" in found
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"


# Names that moved to a module of their own stay importable from where docs and users name them.
MOVED = [
    ("nonlinear", "limit_cycles", ("limit_cycle", "LimitCycleStudy", "LimitCycleRun")),
    ("sweep", "sweep_results", ("SweepResult", "PlaneMap", "load_sweep", "SAVE_FORMATS")),
    ("sweep", "mapplot", ("plot_frequency_map", "plot_stability_map")),
    ("design", "design_spec", ("Variable", "Constraints", "load_spec")),
    ("linear", "signals", ("Signal", "INPUT_SIGNALS", "OUTPUT_SIGNALS")),
    ("nonlinear", "signals", ("NONLINEAR_INPUTS", "NONLINEAR_OUTPUTS")),
    ("lumped", "string_lumped", ("string_lumped",)),
    ("roots", "regions", ("widened_region", "paper_seeded_region")),
    ("exact", "entry_points", ("characteristic", "refined_function", "accurate_function")),
    ("frequency", "entry_points", ("transfer", "frequency_response")),
    ("coupled", "entry_points", ("coupled_characteristic",)),
]


@pytest.mark.parametrize("old, new, names", MOVED, ids=[f"{o}->{n}" for o, n, _ in MOVED])
def test_moved_names_stay_importable_from_their_old_module(old, new, names):
    import importlib

    before, after = (importlib.import_module(f"tethercs.{m}") for m in (old, new))
    for name in names:
        assert getattr(before, name) is getattr(after, name), name
        assert name in after.__all__


def test_tests_share_systems_through_helper_modules():
    # Shared systems and checks live in tests/systems.py, tests/cli_helpers.py and
    # tests/fuzzing.py: no test module imports from another test module or from conftest.
    tests = pathlib.Path(__file__).parent
    found = []
    for path in sorted(tests.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            found += [f"{path.name}: {n}" for n in names
                      if n.split(".")[0].startswith("test_") or n.split(".")[0] == "conftest"]
    assert found == []


def test_no_module_outside_the_theories_branches_on_a_theory_name():
    """A comparison with a theory's name (``in_plane == "coupled"``) belongs to the theories;
    elsewhere the names are only parsed (validation) and displayed."""
    from tethercs.theories import THEORIES

    allowed = {"validation", "coupled", "coupled_response", "coupled_polynomial"}
    found = []
    for path in ROOT.rglob("*.py"):
        module = _name(path, ROOT)
        if module in allowed or module.startswith("theories"):
            continue
        tree = ast.parse(path.read_text())
        # names bound to a theory's name at module level (_PAPER = "delaurier") count too
        aliases = {t.id for node in tree.body if isinstance(node, ast.Assign)
                   and isinstance(node.value, ast.Constant) and node.value.value in THEORIES
                   for t in node.targets if isinstance(t, ast.Name)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Compare):
                operands = [n for o in [node.left, *node.comparators] for n in ast.walk(o)]
                if any(isinstance(n, ast.Constant) and n.value in THEORIES
                       or isinstance(n, ast.Name) and n.id in aliases for n in operands):
                    found.append(f"{module}:{node.lineno}")
    assert found == []
