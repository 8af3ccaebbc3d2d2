"""`transgrasp compare CARD…`: the results cards (summary JSONs) of runs side by side, one
row per figure, so that two methods', settings' or machines' runs compare line by line."""

from __future__ import annotations

import json
import math
from pathlib import Path

SKIPPED = ("seeds", "skipped_seeds", "thesis_table_6_1", "MSSD_recall", "MSPD_recall")


def flatten(value, prefix: str = "") -> dict[str, object]:
    """Every number and string of a card, by its dotted path (lists of scalars joined)."""
    out: dict[str, object] = {}
    if isinstance(value, dict):
        for key, item in value.items():
            if key not in SKIPPED:
                out.update(flatten(item, f"{prefix}{key}."))
    elif isinstance(value, list):
        if all(not isinstance(v, (dict, list)) for v in value) and len(value) <= 8:
            out[prefix[:-1]] = ", ".join(map(str, value))
    elif value is not None:
        out[prefix[:-1]] = value
    return out


def _cell(value: object) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def compare(paths: list[Path]) -> str:
    """A markdown table: one column per card, one row per figure any of them holds (the
    rows where the cards differ marked *)."""
    cards = []
    for path in paths:
        try:
            cards.append(flatten(json.loads(Path(path).read_text())))
        except (OSError, json.JSONDecodeError) as error:
            raise ValueError(f"{path}: not a results card ({error})") from error
    keys = list(dict.fromkeys(k for card in cards for k in card))
    lines = ["| figure | " + " | ".join(Path(p).name for p in paths) + " |",
             "| --- |" + " ---: |" * len(paths)]
    for key in keys:
        cells = [_cell(card[key]) if key in card else "—" for card in cards]
        mark = " *" if len(set(cells)) > 1 else ""
        lines.append(f"| {key}{mark} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
