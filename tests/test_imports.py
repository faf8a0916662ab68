"""The package's import graph, read from its source: no module imports itself through others."""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "lipm_push_env"


def _module_name(path: Path, package_dir: Path) -> str:
    parts = [package_dir.name, *path.relative_to(package_dir).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _named(node: ast.Import | ast.ImportFrom, importer: str, is_package: bool, modules: set[str]) -> list[str]:
    """The dotted names an import statement loads: ``from pkg.m import f`` is pkg.m, ``from pkg import m`` pkg.m."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if node.level == 0:
        base = node.module
    else:
        package = importer.split(".") if is_package else importer.split(".")[:-1]
        base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else []))
    return [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names]


def import_graph(package_dir: Path) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports, at the top or inside a function."""
    paths = {_module_name(path, package_dir): path for path in package_dir.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for dotted in _named(node, name, path.name == "__init__.py", set(paths)):
                    parts = dotted.split(".")
                    # the deepest module of the package that the name starts with
                    prefixes = (".".join(parts[:i]) for i in range(len(parts), 0, -1))
                    targets.add(next((p for p in prefixes if p in paths), None))
        graph[name] = targets - {None, name}
    return graph


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (its first module repeated at the end), or None."""
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as error:
        return error.args[1]
    return None


def test_the_package_has_no_import_cycle():
    graph = import_graph(PACKAGE_DIR)
    # The graph holds relative, absolute and function-level imports.
    assert "lipm_push_env.results" in graph["lipm_push_env.episodes"]  # from .results import ...
    assert "lipm_push_env.stats" in graph["lipm_push_env.report"]  # from lipm_push_env.stats import (...)
    assert "lipm_push_env.lipm" in graph["lipm_push_env.report"]  # from lipm_push_env import lipm
    assert "lipm_push_env.training" in graph["lipm_push_env.episodes"]  # inside trained_policy
    assert "lipm_push_env.report" in graph["lipm_push_env.evaluation_cli"]  # inside run
    found = cycle(graph)
    assert found is None, "import cycle: " + " -> ".join(found)


def test_the_report_reads_results_and_does_not_run_them():
    runners = {"lipm_push_env.evaluation", "lipm_push_env.evaluation_cli", "lipm_push_env.episodes"}
    assert not import_graph(PACKAGE_DIR)["lipm_push_env.report"] & runners


@pytest.mark.parametrize(
    ("b_imports", "c_imports", "cycle_through"),
    [
        ("def f():\n    from pkg import a\n", "", {"pkg.a", "pkg.b"}),
        ("def f():\n    from . import a\n", "", {"pkg.a", "pkg.b"}),
        ("import pkg.a\n", "", {"pkg.a", "pkg.b"}),
        ("from .sub.c import g\n", "from ..a import f\n", {"pkg.a", "pkg.b", "pkg.sub.c"}),
        ("from .sub import c\nimport os\n", "from .. import sub\nimport numpy\n", None),
    ],
)
def test_a_cycle_through_any_form_of_import_is_found(tmp_path, b_imports, c_imports, cycle_through):
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text("")
    (package / "a.py").write_text("from .b import f\n")
    (package / "b.py").write_text(b_imports)
    (package / "sub" / "c.py").write_text(c_imports)
    graph = import_graph(package)
    assert graph["pkg.a"] == {"pkg.b"}
    found = cycle(graph)
    assert (found is None) if cycle_through is None else set(found) == cycle_through
