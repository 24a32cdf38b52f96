"""Worker processes for the benchmarks: forked where the platform can (spawn elsewhere), after the compiled kernels
are loaded in the parent, and the scipy modules the trials import on first use (the settling rule's t quantile, the
field's error functions: about a second each time), so that every worker inherits them instead of loading its own."""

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
    import scipy.special
    import scipy.stats  # noqa: F401  (imported for the workers to inherit)

    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    return mp.get_context(method).Pool(workers)
