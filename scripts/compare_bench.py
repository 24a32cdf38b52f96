"""Compare two `flexifly bench tasks --json` documents apart from their wall-clock fields.

Usage: python scripts/compare_bench.py A.json B.json  (exit 0 when equal, 1 with the differing paths listed).
The fields skipped are the benchmark's own list of those measured on this machine's clock rather than the simulated
one (``flexifly.bench.tasks.WALL_CLOCK_FIELDS``: wall and CPU time, model time, the times that add model time to the
simulated flight) and ``outputs`` (file paths); everything else must be equal.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from flexifly.bench.tasks import WALL_CLOCK_FIELDS

WALL_CLOCK = WALL_CLOCK_FIELDS | {"outputs"}


def diff(a: Any, b: Any, path: str = "") -> list[str]:
    """Paths where ``a`` and ``b`` differ, skipping the wall-clock keys (and whatever lies under them)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[str] = []
        for k in sorted(set(a) | set(b)):
            if k in WALL_CLOCK:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
            else:
                out += diff(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in diff(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        sys.stderr.write("usage: compare_bench.py A.json B.json\n")
        return 2
    docs = [json.loads(Path(p).read_text()) for p in argv]
    found = diff(*docs)
    for line in found[:200]:
        print(line)
    print(f"{len(found)} differences (wall-clock fields {', '.join(sorted(WALL_CLOCK))} skipped)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
