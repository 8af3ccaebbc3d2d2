"""The docs stay true to the code: docs/env.md is the env's docstring, the README is short
and carries the two set-up commands that CI runs."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SETUP = "python3 -m venv .venv && .venv/bin/pip install -q '.[test]' && "
LIBLLVM = "sh tools/install-libllvm.sh && "  # the ray-traced Kinect's tests need libLLVM ≥ 16
COMMANDS = (SETUP + ".venv/bin/transgrasp demo --seed 1 --out runs/demo",
            LIBLLVM + SETUP + ".venv/bin/python -m pytest -q")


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
    setup_lines = [line for line in lines if line.startswith((SETUP, LIBLLVM + SETUP))]
    for command in COMMANDS:
        assert command in setup_lines, f"README.md lacks the set-up command {command!r}"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert LIBLLVM.strip(" &") in ci, ".ci/run must install libLLVM the way the README does"


GUIDES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
JOURNAL = re.compile(r"20\d\d-\d\d-\d\d|\b\d\d:\d\d\b|\bUTC\b|slow phase|the code before"
                     r"|\b(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def test_guides_state_what_is_true_now_not_a_journal() -> None:
    """Dates, clock times, commit hashes and 'the code before' belong in CHANGELOG.md."""
    found = [f"{path.relative_to(ROOT)}:{n}: {match.group(0)}"
             for path in GUIDES if path.name != "CHANGELOG.md"
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             for match in [JOURNAL.search(line)] if match]
    assert not found, "journal lines in the guides:\n" + "\n".join(found)


def test_every_guide_is_short() -> None:
    long = [f"{p.relative_to(ROOT)} ({n} lines)" for p in GUIDES if p.name != "env.md"
            for n in [len(p.read_text(encoding="utf-8").splitlines())] if n > 250]
    assert not long, f"guides over 250 lines: {long}"


def test_links_resolve_and_every_result_is_cited() -> None:
    cited: set[Path] = set()
    broken = []
    for path in GUIDES:
        for target in LINK.findall(path.read_text(encoding="utf-8")):
            if "://" in target or target.startswith("mailto:"):
                continue
            resolved = (path.parent / target).resolve()
            cited.add(resolved)
            if not resolved.exists():
                broken.append(f"{path.relative_to(ROOT)} -> {target}")
    assert not broken, f"links that do not resolve: {broken}"
    uncited = sorted(p.name for p in (ROOT / "docs" / "results").iterdir()
                     if p.resolve() not in cited)
    assert not uncited, f"docs/results files no guide links: {uncited}"
