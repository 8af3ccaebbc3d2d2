"""Results cards side by side: `transgrasp compare` lines two runs' figures up and marks
where they differ; every experiment's card names its machine."""

from __future__ import annotations

import json

from transgrasp.cli import main
from transgrasp.compare import compare, flatten
from transgrasp.machine import machine


def test_two_cards_compare_line_by_line(tmp_path, capsys) -> None:
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"methods": {"x": {"recall": 0.9, "seconds": 1.0}},
                             "config": {"methods": ["x"], "seed_start": 9000}}))
    b.write_text(json.dumps({"methods": {"x": {"recall": 0.8}, "y": {"recall": 0.5}},
                             "config": {"methods": ["x", "y"], "seed_start": 9000}}))
    assert flatten(json.loads(b.read_text()))["config.methods"] == "x, y"
    assert main(["compare", str(a), str(b)]) == 0
    table = capsys.readouterr().out
    assert "| methods.x.recall * | 0.9 | 0.8 |" in table
    assert "| methods.y.recall * | — | 0.5 |" in table
    assert "| config.seed_start | 9000 | 9000 |" in table  # the same: not marked
    assert compare([a]).count("\n") == 2 + 4  # header, four figures


def test_a_card_names_its_machine() -> None:
    here = machine()
    assert here["cores"] >= 1 and here["packages"]["numpy"] != "not installed"
    assert here["python"].count(".") == 2
