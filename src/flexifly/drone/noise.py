"""Standard normal draws handed out one float at a time from blocks drawn by a numpy generator.

The simulators need a handful of scalar normals per 20 ms step; one ``Generator.normal`` call costs about a
microsecond of overhead each, a block of 1024 costs about as much as two. Same generator, same seed: same run.
"""

from __future__ import annotations

import numpy as np

BLOCK = 1024


class NormalStream:
    """Callable returning the next N(0, 1) float from ``rng``, drawn ``block`` at a time."""

    __slots__ = ("_block", "_buf", "_rng")

    def __init__(self, rng: np.random.Generator, block: int = BLOCK) -> None:
        self._rng = rng
        self._block = block
        self._buf: list[float] = []

    def __call__(self) -> float:
        buf = self._buf
        if not buf:
            buf.extend(self._rng.standard_normal(self._block).tolist())
        return buf.pop()
