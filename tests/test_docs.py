"""The docs stay true to the code: docs/env.md is the env's docstring, the README is short
and carries the two set-up commands that CI runs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SETUP = "python3 -m venv .venv && .venv/bin/pip install -q '.[test]' && "
COMMANDS = (SETUP + ".venv/bin/transgrasp demo --seed 1 --out runs/demo",
            SETUP + ".venv/bin/python -m pytest -q")


def _make_env_docs():
    spec = importlib.util.spec_from_file_location("make_env_docs",
                                                  ROOT / "docs" / "make_env_docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_env_page_is_the_env_docstring() -> None:
    page = (ROOT / "docs" / "env.md").read_text(encoding="utf-8")
    assert page == _make_env_docs().env_page(), (
        "docs/env.md is out of date: run python docs/make_env_docs.py")


def test_readme_is_short_and_holds_both_setup_commands() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines, at most 250"
    setup_lines = [line for line in lines if line.startswith(SETUP)]
    for command in COMMANDS:
        assert command in setup_lines, f"README.md lacks the set-up command {command!r}"
