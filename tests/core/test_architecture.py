"""The layout the README's Architecture section draws, held by tests.

* The intra-package import graph (every import: module-level and inside functions, relative ones
  resolved) of core/, plugin/ and the root ``__init__``/``__main__`` has no circle.
* The plugin never imports the command line: both are adapters over the core API.
* No shipped line points to a document or a ticket the user does not have.
* No shipped module is over 900 lines.
* The flat public API imports, names only what exists, and solves the textbook example.
"""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "resect"
MAX_LINES = 900


# ----------------------------------------------------------------------------- the import graph
def _module_files():
    """{dotted module name: path} of the package's own code: core/, plugin/, __init__, __main__."""
    files = {PACKAGE: ROOT / "__init__.py", f"{PACKAGE}.__main__": ROOT / "__main__.py"}
    for top in ("core", "plugin"):
        for path in sorted((ROOT / top).rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            files[".".join([PACKAGE, *parts])] = path
    return files


MODULES = _module_files()


def _resolve(module, path, node):
    """The dotted names a ``from … import …`` node brings in (modules where they are modules)."""
    if node.level:
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        for _ in range(node.level - 1):
            package = package.rpartition(".")[0]
        base = f"{package}.{node.module}" if node.module else package
    else:
        base = node.module
    targets = []
    for alias in node.names:
        sub = f"{base}.{alias.name}"
        # ``from . import x`` with x a module imports x; a name defined in base imports base
        targets.append(sub if sub in MODULES else base)
    return targets


def imports_of(module, path):
    """Every module of the package that ``module`` imports anywhere in its source."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                name = alias.name
                # ``import a.b.c`` binds the deepest package module that exists
                while name and name not in MODULES:
                    name = name.rpartition(".")[0]
                if name:
                    found.add(name)
        elif isinstance(node, ast.ImportFrom):
            found.update(t for t in _resolve(module, path, node) if t in MODULES)
    found.discard(module)
    return found


def import_graph():
    return {m: imports_of(m, p) for m, p in MODULES.items()}


def find_cycle(graph):
    """One import circle as [a, b, …, a], or None (iterative depth-first search)."""
    state = {}  # 1 = on the current path, 2 = done
    for start in sorted(graph):
        if start in state:
            continue
        path, stack = [start], [iter(sorted(graph[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph.get(nxt, ()))))
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_the_graph_sees_relative_function_level_and_module_imports():
    """The parser resolves what the graph test relies on (checked on the solver and root package)."""
    graph = import_graph()
    assert f"{PACKAGE}.core.solver" in graph[f"{PACKAGE}.core"]  # from .solver import solve
    # ``from . import collinearity, …`` names modules: edges to each of them
    assert {f"{PACKAGE}.core.collinearity", f"{PACKAGE}.core.pyramid"} <= graph[f"{PACKAGE}.core.solver"]
    # the root classFactory imports the plugin inside the function
    assert any(m.startswith(f"{PACKAGE}.plugin") for m in graph[PACKAGE])
    assert len(MODULES) > 40


def test_no_import_circle():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle)


def _within(name, package):
    return name == package or name.startswith(package + ".")


def test_plugin_does_not_import_the_command_line():
    cli = f"{PACKAGE}.core.cli"
    offenders = sorted(f"{m} imports {t}" for m, targets in import_graph().items()
                       if _within(m, f"{PACKAGE}.plugin") for t in targets if _within(t, cli))
    assert not offenders, offenders


def test_imports_go_one_way():
    """plugin → core, the command line → the core API: the core imports neither of them."""
    cli, plugin = f"{PACKAGE}.core.cli", f"{PACKAGE}.plugin"
    offenders = sorted(f"{m} imports {t}" for m, targets in import_graph().items()
                       if _within(m, f"{PACKAGE}.core") and not _within(m, cli)
                       for t in targets if _within(t, cli) or _within(t, plugin))
    assert not offenders, offenders


def _closure(graph, module):
    seen, todo = set(), [module]
    while todo:
        for t in graph[todo.pop()]:
            if t not in seen:
                seen.add(t)
                todo.append(t)
    return seen


def test_leaf_modules():
    """The error type, the shared thresholds and the version import nothing of the package; the
    result types reach none of the modules that build or read results."""
    graph = import_graph()
    core = f"{PACKAGE}.core"
    for leaf in ("errors", "thresholds", "version"):
        assert graph[f"{core}.{leaf}"] == set(), (leaf, graph[f"{core}.{leaf}"])
    users = {m for m, targets in graph.items() if f"{core}.results" in targets}
    assert f"{core}.solver" in users
    assert not _closure(graph, f"{core}.results") & users


# ----------------------------------------------------------------------------- shipped text
# a pointer to the team's design notes or to a ticket number; "#" list items and other
# numbers are not matched
REFERENCE = re.compile(r"DESIGN\.md|\bissues?\s?#?\d+|\bissue-\d+", re.IGNORECASE)
TEXT_SUFFIXES = {".py", ".md", ".txt", ".ts", ".json", ".html", ".ui", ".cfg", ".toml"}


def shipped_files():
    files = [ROOT / "__init__.py", ROOT / "__main__.py", ROOT / "README.md", ROOT / "metadata.txt"]
    for top in ("core", "plugin", "bench"):
        files += [p for p in (ROOT / top).rglob("*") if p.suffix in TEXT_SUFFIXES]
    files += [p for p in (ROOT / "resources").rglob("*") if p.suffix in (".py", ".ts")]
    return sorted(p for p in files if p.is_file() and "__pycache__" not in p.parts)


def test_the_reference_pattern():
    for text in ("see DESIGN.md", "(issue 3)", "Issue 12 end to end", "the issue-8 ratio", "issues #4"):
        assert REFERENCE.search(text), text
    for text in ("# 2. the centre", "tissue 3", "the issue: 8 points", "- 3 issues", "#1 point"):
        assert not REFERENCE.search(text), text


def test_no_shipped_line_names_the_design_notes_or_an_issue():
    hits = []
    for path in shipped_files():
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if REFERENCE.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_no_shipped_module_is_over_900_lines():
    long = []
    for path in shipped_files():
        if path.suffix == ".py":
            n = len(path.read_text(encoding="utf-8").splitlines())
            if n > MAX_LINES:
                long.append(f"{path.relative_to(ROOT)}: {n} lines")
    assert not long, long


# ----------------------------------------------------------------------------- the flat API
def test_the_flat_api():
    import resect.core
    from resect.core import (  # noqa: F401 - the import is the test
        BatchResult,
        Camera,
        ControlPoints,
        Note,
        ResectError,
        Resection,
        read_csv,
        solve,
        solve_batch,
    )

    missing = [name for name in resect.core.__all__ if not hasattr(resect.core, name)]
    assert not missing, missing
    assert len(set(resect.core.__all__)) == len(resect.core.__all__)
    assert callable(solve) and callable(solve_batch) and issubclass(ResectError, ValueError)


def test_the_textbook_through_the_flat_api():
    from resect.core import Camera, Resection, read_csv, solve

    example = ROOT / "resources" / "examples" / "textbook"
    result = solve(read_csv(example / "gcps.csv"), Camera.from_json(example / "camera.json"))
    assert isinstance(result, Resection)
    assert result.position == pytest.approx([39795.45, 27476.46, 7572.69], abs=0.01)
