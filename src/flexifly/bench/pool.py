"""Worker processes for the benchmarks: forked where the platform can (spawn elsewhere), after the compiled kernels
are loaded in the parent so that every worker inherits them instead of compiling or loading its own."""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing.pool import Pool


def process_pool(workers: int) -> Pool:
    """A pool of ``workers`` processes (use as a context manager)."""
    from flexifly.cameras import render
    from flexifly.vision import felzenszwalb
    from flexifly.world import field_kernels

    felzenszwalb.warm()
    render.warm()
    field_kernels.warm()
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    return mp.get_context(method).Pool(workers)
