"""Tests go through the public API: no test reads or writes a private member (`obj._name`)
of the project's objects, or imports a private name from the project's packages."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("perception", "policies", "transgrasp", "transgrasp_env")


def _private_names(tree: ast.AST) -> set[str]:
    """`_names` a module defines: functions, classes, attributes set on `self` or a class."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, (ast.AnnAssign, ast.Assign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(t.id for t in targets if isinstance(t, ast.Name))
    return {n for n in names if n.startswith("_") and not n.startswith("__")}


def test_no_test_touches_a_private_member_of_the_project() -> None:
    project = set()
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            project |= _private_names(ast.parse(path.read_text(encoding="utf-8")))
    found = []
    for path in sorted((ROOT / "tests").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        own = _private_names(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr in project - own:
                found.append(f"{path.name}:{node.lineno}: .{node.attr}")
            if (isinstance(node, ast.ImportFrom) and node.module
                    and node.module.split(".")[0] in PACKAGES):
                found += [f"{path.name}:{node.lineno}: import {a.name}" for a in node.names
                          if a.name.startswith("_")]
    assert not found, "tests reach into private members:\n" + "\n".join(found)
