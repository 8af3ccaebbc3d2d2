"""The layers import one way: perception ← transgrasp_env ← policies ← transgrasp.

Every import of every module (at the top or inside a function) is read with `ast`; an
import of a higher layer, or a chain of imports that comes back to where it started,
fails. `perception` runs without the simulator: it never imports mujoco.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LAYERS = ("perception", "transgrasp_env", "policies", "transgrasp")  # bottom to top
SIMULATOR_PACKAGES = ("mujoco", "mink", "gymnasium")


def _modules() -> dict[str, Path]:
    modules = {}
    for package in LAYERS:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


MODULES = _modules()


def _imported_names(path: Path) -> list[tuple[str, int]]:
    """(dotted name, line) of everything `path` imports; `from a import b` gives a.b when
    a.b is one of our modules, else a."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                full = f"{node.module}.{alias.name}"
                names.append((full if full in MODULES else node.module, node.lineno))
    return names


def _layer(name: str) -> int | None:
    top = name.split(".")[0]
    return LAYERS.index(top) if top in LAYERS else None


def _graph() -> dict[str, set[str]]:
    return {module: {name for name, _ in _imported_names(path) if name in MODULES
                     and name != module}
            for module, path in MODULES.items()}


def test_no_module_imports_a_higher_layer() -> None:
    upward = []
    for module, path in MODULES.items():
        own = _layer(module)
        for name, line in _imported_names(path):
            other = _layer(name)
            if other is not None and other > own:
                upward.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    assert not upward, "imports that go up a layer:\n" + "\n".join(upward)


def test_perception_never_imports_the_simulator() -> None:
    found = [f"{path.relative_to(ROOT)}:{line} imports {name}"
             for module, path in MODULES.items() if module.startswith("perception")
             for name, line in _imported_names(path)
             if name.split(".")[0] in SIMULATOR_PACKAGES]
    assert not found, "\n".join(found)
    code = ("import sys, perception, perception.detection; "
            "assert 'mujoco' not in sys.modules and 'transgrasp_env' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for successor in sorted(graph[node]):
            if successor not in index:
                visit(successor)
                low[node] = min(low[node], low[successor])
            elif successor in on_stack:
                low[node] = min(low[node], index[successor])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return components


def test_no_import_goes_round_a_circle() -> None:
    assert _cycles(_graph()) == []


def test_the_checks_catch_a_circle_and_an_upward_import() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]
    assert _layer("transgrasp.cli") > _layer("policies.oracle") > _layer("transgrasp_env.scene")
    assert _layer("numpy") is None
