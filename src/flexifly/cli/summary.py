"""A benchmark's JSON document as text a person reads (``flexifly bench NAME`` without ``--json``).

Numbers keep four significant digits, a group of records with the same fields becomes a table, a long list is
counted with its range, and what is nested too deep is counted: ``--json`` prints everything.
"""

from __future__ import annotations

import math
from typing import Any

Scalar = str | int | float | bool | None

LIST_SHOWN = 8
"""Longest list of numbers printed in full."""
MAX_DEPTH = 4
"""Nesting levels printed; deeper groups are counted."""
MAX_COLUMNS = 10
"""Widest table; a group with more fields is printed as nested lines."""


def number_text(value: Scalar) -> str:
    """``0.9444``, ``36.8``, ``12``, ``yes``; four significant digits, never ``26.955632322834976``."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None:
        return "–"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "–"
        if value == int(value) and abs(value) < 1e6:
            return str(int(value))
        return f"{value:.4g}"
    return str(value)


def _scalar(v: Any) -> bool:
    return v is None or isinstance(v, str | int | float | bool)


def _records(v: Any) -> bool:
    """A dict or list of at least two dicts of scalars sharing most fields: a table."""
    rows = list(v.values()) if isinstance(v, dict) else v if isinstance(v, list) else []
    if len(rows) < 2 or not all(
        isinstance(r, dict) and r and all(_scalar(x) for x in r.values()) for r in rows
    ):
        return False
    return len({k for r in rows for k in r}) <= MAX_COLUMNS


def table(rows: dict[str, dict[str, Scalar]] | list[dict[str, Scalar]], indent: str = "") -> list[str]:
    """Aligned columns: one row per record (named by its key when ``rows`` is a dict), one column per field."""
    named = list(rows.items()) if isinstance(rows, dict) else [("", r) for r in rows]
    columns: list[str] = []
    for _, r in named:
        columns += [k for k in r if k not in columns]
    head = ["" if isinstance(rows, dict) else "#", *columns]
    body = [
        [name if isinstance(rows, dict) else str(i + 1), *(number_text(r.get(c)) for c in columns)]
        for i, (name, r) in enumerate(named)
    ]
    widths = [max(len(line[j]) for line in [head, *body]) for j in range(len(head))]
    out = []
    for line in [head, *body]:
        cells = [line[0].ljust(widths[0])] + [
            cell.rjust(w) for cell, w in zip(line[1:], widths[1:], strict=True)
        ]
        out.append(indent + "  ".join(cells).rstrip())
    return out


def _list_text(values: list[Any]) -> str:
    if len(values) <= LIST_SHOWN:
        return ", ".join(number_text(v) for v in values) or "none"
    nums = [v for v in values if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)]
    if len(nums) == len(values):
        return f"{len(values)} values from {number_text(min(nums))} to {number_text(max(nums))}"
    return f"{len(values)} entries"


def lines(doc: dict[str, Any], indent: str = "", depth: int = 0) -> list[str]:
    """``doc`` as indented lines: ``key: value``, tables for groups of records, counts past :data:`MAX_DEPTH`."""
    out: list[str] = []
    for key, value in doc.items():
        label = str(key).replace("_", " ")
        if _scalar(value):
            out.append(f"{indent}{label}: {number_text(value)}")
        elif _records(value):
            out.append(f"{indent}{label}:")
            out += table(value, indent + "  ")
        elif isinstance(value, list) and all(_scalar(v) for v in value):
            out.append(f"{indent}{label}: {_list_text(value)}")
        elif isinstance(value, list) and all(isinstance(v, list) and all(map(_scalar, v)) for v in value):
            shown = "; ".join(_list_text(v) for v in value[:LIST_SHOWN])
            out.append(f"{indent}{label}: {shown}" + ("; …" if len(value) > LIST_SHOWN else ""))
        elif isinstance(value, dict) and depth < MAX_DEPTH:
            out.append(f"{indent}{label}:")
            out += lines(value, indent + "  ", depth + 1)
        elif isinstance(value, list) and depth < MAX_DEPTH and len(value) <= LIST_SHOWN:
            out.append(f"{indent}{label}:")
            for i, item in enumerate(value):
                if isinstance(item, dict):
                    out += lines({str(i + 1): item}, indent + "  ", depth + 1)
                else:
                    out.append(f"{indent}  {i + 1}: {number_text(item) if _scalar(item) else '…'}")
        else:
            size = len(value) if isinstance(value, dict | list) else 1
            out.append(f"{indent}{label}: {size} entries (--json prints them)")
    return out


def summary(doc: dict[str, Any]) -> str:
    """The whole document as text (see the module doc)."""
    return "\n".join(lines(doc))
